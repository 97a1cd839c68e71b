//! One chart per attitude method.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::comparison::method_color;
use super::{
    draw_stacked, indices_in, reads_every_sample, reduce_with, spans, ChartStyle, Line, Panel, PanelFrame, Shading, TimeRange, AXIS_COLORS,
    LINE_POINTS,
};
use crate::error::Result;
use crate::estimators::EULER;
use crate::presets::corrected::{CorrectedAnalysis, Method, MethodResult};
use crate::presets::report::ReportAnalysis;
use crate::truth::Score;

/// Draws one corrected-preset method: roll, pitch and yaw (°) over time,
/// with the spans near gimbal lock shaded.
pub fn draw_method<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &CorrectedAnalysis,
    method: Method,
    style: &ChartStyle,
) -> Result<Vec<PanelFrame>> {
    draw_stacked(area, &[method_panel(analysis, method, None)], style)
}

/// One method's roll, pitch and yaw (its own angles for the trapezoid) in °
/// over `range` (`None`: the whole capture), each reduced to the screen
/// through the per-block extremes computed once at analysis.
pub(super) fn angle_points(analysis: &CorrectedAnalysis, method: Method, range: Option<TimeRange>) -> [Vec<(f64, f64)>; 3] {
    let result = analysis.method(method);
    let sequence = analysis.settings.euler_sequence;
    let t = &analysis.time_s;
    let indices = indices_in(t.len().min(result.attitudes.len()), |i| t[i], range);
    let extremes = &result.reading.extremes;
    let degrees = |i: usize| result.angles(i, sequence).map_or([f64::NAN; 3], |angles| angles.degrees());
    // A span short enough to be read sample by sample: each sample's angles
    // once for the three lines, not once a line.
    let read: Option<Vec<[f64; 3]>> =
        reads_every_sample(&indices, &extremes[0], LINE_POINTS).then(|| indices.clone().map(degrees).collect());
    [0, 1, 2].map(|axis| {
        // Otherwise samples are read (from the attitudes) only where a block is cut.
        let angle = |i: usize| read.as_ref().map_or_else(|| degrees(i)[axis], |read| read[i - indices.start][axis]);
        reduce_with(indices.clone(), &|i| t[i], &angle, &extremes[axis], LINE_POINTS)
    })
}

/// The panel of one corrected-preset method over `range`.
pub fn method_panel(analysis: &CorrectedAnalysis, method: Method, range: Option<TimeRange>) -> Panel {
    let result = analysis.method(method);
    let info = method.info();
    let names = info.angle_names;
    // A method with angles of its own (the trapezoid) says what they are,
    // briefly: the title is one line across the chart.
    let title = if names == EULER {
        format!("{} — {} ({} Euler angles)", analysis.capture_name, method.label(), analysis.settings.euler_sequence)
    } else {
        format!("{} — {} (integrated rates, not Euler angles)", analysis.capture_name, method.label())
    };
    Panel {
        title,
        quantity: String::new(),
        y_label: "angle (°)".to_string(),
        unit: "°".to_string(),
        lines: angle_points(analysis, method, range)
            .into_iter()
            .enumerate()
            .map(|(k, points)| Line::from_points(names[k], AXIS_COLORS[k], points))
            .collect(),
        shading: method_shading(result),
        y_range: None,
        x_range: range,
    }
}

/// Gimbal lock and the method's own flags as shaded spans (computed once,
/// at analysis).
fn method_shading(result: &MethodResult) -> Vec<Shading> {
    let [rest, magnetic, rejected] = &*result.flag_spans;
    let flag = |label: &str, color: RGBColor, spans: &[TimeRange]| Shading { label: label.to_string(), color, spans: spans.to_vec() };
    vec![
        Shading::gimbal_lock(result.reading.gimbal_spans.to_vec()),
        flag("rest detected", RGBColor(44, 160, 44), rest),
        flag("magnetic disturbance", RGBColor(148, 103, 189), magnetic),
        flag("accelerometer rejected", RGBColor(127, 127, 127), rejected),
    ]
    .into_iter()
    .filter(|s| !s.spans.is_empty())
    .collect()
}

/// Draws a method's error against a truth file over time (°): the total
/// and its heading part, with the method's flags shaded.
pub fn draw_truth_errors<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &CorrectedAnalysis,
    method: Method,
    score: &Score,
    style: &ChartStyle,
) -> Result<Vec<PanelFrame>> {
    draw_stacked(area, &[truth_error_panel(analysis, method, score, None)], style)
}

/// The panel of a method's error against a truth file over `range`.
pub fn truth_error_panel(analysis: &CorrectedAnalysis, method: Method, score: &Score, range: Option<TimeRange>) -> Panel {
    let t = &analysis.time_s;
    let mut shading = method_shading(analysis.method(method));
    shading.retain(|s| s.label != "near gimbal lock");
    let count = t.len().min(score.errors_deg.len()).min(score.heading_deg.len());
    let indices = indices_in(count, |i| t[i], range);
    Panel {
        title: format!("{} — {} against the truth: RMSE {:.2}°", analysis.capture_name, method.label(), score.rmse_deg),
        quantity: "error".to_string(),
        y_label: "error (°)".to_string(),
        unit: "°".to_string(),
        lines: vec![
            Line::over("total", method_color(method), indices.clone(), |i| t[i], |i| score.errors_deg[i]),
            Line::over("heading part", RGBColor(90, 90, 90), indices, |i| t[i], |i| score.heading_deg[i]).dashed(),
        ],
        shading,
        y_range: None,
        x_range: range,
    }
}

/// The report preset's three methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReportMethod {
    /// TRIAD with the report's asin angles.
    Triad,
    /// Per-axis trapezoid.
    Trapezoid,
    /// The report's quaternion components.
    Quaternion,
}

/// Where the report's middle angle (phi = asin R31) is within `margin_deg` of ±90°.
pub(super) fn report_gimbal_spans(analysis: &ReportAnalysis, margin_deg: f64) -> Vec<TimeRange> {
    spans(&analysis.time_s, analysis.samples.triad_deg.iter().map(|a| a[1].abs() >= 90.0 - margin_deg))
}

/// Draws one of the report's methods as the report plotted it: theta, phi and
/// psi in °, or the quaternion's four components.
pub fn draw_report_method<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &ReportAnalysis,
    method: ReportMethod,
    style: &ChartStyle,
) -> Result<Vec<PanelFrame>> {
    draw_stacked(area, &[report_method_panel(analysis, method, None)], style)
}

/// The panel of one of the report's methods over `range`.
pub fn report_method_panel(analysis: &ReportAnalysis, method: ReportMethod, range: Option<TimeRange>) -> Panel {
    let (samples, t) = (&analysis.samples, &analysis.time_s);
    let indices = indices_in(samples.len(), |i| t[i], range);
    let time = |i: usize| t[i];
    let angle_names = ["theta", "phi", "psi"];
    match method {
        ReportMethod::Triad | ReportMethod::Trapezoid => {
            let (label, angles) = match method {
                ReportMethod::Triad => ("TRIAD (report: BT·NTᵀ, asin angles)", &samples.triad_deg),
                _ => ("trapezoid (report)", &samples.trapezoid_deg),
            };
            Panel {
                title: format!("{} — {label}", analysis.capture_name),
                quantity: String::new(),
                y_label: "angle (°)".to_string(),
                unit: "°".to_string(),
                lines: (0..3).map(|k| Line::over(angle_names[k], AXIS_COLORS[k], indices.clone(), time, |i| angles[i][k])).collect(),
                shading: vec![Shading::gimbal_lock(if method == ReportMethod::Triad {
                    report_gimbal_spans(analysis, 10.0)
                } else {
                    Vec::new()
                })],
                y_range: None,
                x_range: range,
            }
        }
        ReportMethod::Quaternion => Panel {
            title: format!("{} — quaternion (report's formula; not unit length)", analysis.capture_name),
            quantity: "quaternion".to_string(),
            y_label: "component".to_string(),
            unit: String::new(),
            lines: ["q1", "q2", "q3", "q4"]
                .iter()
                .enumerate()
                .map(|(k, name)| {
                    let color = if k < 3 { AXIS_COLORS[k] } else { RGBColor(90, 90, 90) };
                    Line::over(*name, color, indices.clone(), time, |i| samples.quaternion[i][k])
                })
                .collect(),
            shading: Vec::new(),
            y_range: None,
            x_range: range,
        },
    }
}
