//! One chart per attitude method.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::comparison::method_color;
use super::{draw_stacked, spans, ChartStyle, Line, Panel, Shading, AXIS_COLORS};
use crate::error::Result;
use crate::estimators::Flags;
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
) -> Result<()> {
    let result = analysis.method(method);
    let t = &analysis.body.time_s;
    let info = method.info();
    let names = info.angle_names;
    // A method with angles of its own (the trapezoid) says what they are.
    let title = if names == EULER {
        format!("{} — {} ({} Euler angles)", analysis.capture_name, method.label(), analysis.settings.euler_sequence)
    } else {
        format!("{} — {} ({})", analysis.capture_name, method.label(), info.description)
    };
    let panel = Panel {
        title,
        y_label: "angle (°)".to_string(),
        lines: (0..3).map(|k| Line::from_points(names[k], AXIS_COLORS[k], result.outline[k].clone())).collect(),
        shading: method_shading(t, result),
        y_range: None,
    };
    draw_stacked(area, &[panel], style)
}

/// Gimbal lock and the method's own flags as shaded spans.
fn method_shading(t: &[f64], result: &MethodResult) -> Vec<Shading> {
    let flag = |label: &str, color: RGBColor, pick: fn(&Flags) -> bool| Shading {
        label: label.to_string(),
        color,
        spans: spans(t, &result.flags.iter().map(pick).collect::<Vec<bool>>()),
    };
    vec![
        Shading::gimbal_lock(spans(t, &result.gimbal_lock)),
        flag("rest detected", RGBColor(44, 160, 44), |f| f.rest),
        flag("magnetic disturbance", RGBColor(148, 103, 189), |f| f.magnetic_disturbance),
        flag("accelerometer rejected", RGBColor(127, 127, 127), |f| f.accelerometer_rejected),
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
) -> Result<()> {
    let t = &analysis.body.time_s;
    let mut shading = method_shading(t, analysis.method(method));
    shading.retain(|s| s.label != "near gimbal lock");
    let panel = Panel {
        title: format!("{} — {} against the truth: RMSE {:.2}°", analysis.capture_name, method.label(), score.rmse_deg),
        y_label: "error (°)".to_string(),
        lines: vec![
            Line::new("total", method_color(method), t, score.errors_deg.iter().copied()),
            Line::new("heading part", RGBColor(90, 90, 90), t, score.heading_deg.iter().copied()).dashed(),
        ],
        shading,
        y_range: None,
    };
    draw_stacked(area, &[panel], style)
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
pub(super) fn report_gimbal_spans(analysis: &ReportAnalysis, margin_deg: f64) -> Vec<(f64, f64)> {
    let t: Vec<f64> = analysis.samples.iter().map(|s| s.time_s).collect();
    let flags: Vec<bool> = analysis.samples.iter().map(|s| s.triad_deg[1].abs() >= 90.0 - margin_deg).collect();
    spans(&t, &flags)
}

/// Draws one of the report's methods as the report plotted it: theta, phi and
/// psi in °, or the quaternion's four components.
pub fn draw_report_method<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &ReportAnalysis,
    method: ReportMethod,
    style: &ChartStyle,
) -> Result<()> {
    let t: Vec<f64> = analysis.samples.iter().map(|s| s.time_s).collect();
    let angle_names = ["theta", "phi", "psi"];
    let panel = match method {
        ReportMethod::Triad | ReportMethod::Trapezoid => {
            let (label, pick): (&str, fn(&crate::presets::report::ReportSample) -> [f64; 3]) = match method {
                ReportMethod::Triad => ("TRIAD (report: BT·NTᵀ, asin angles)", |s| s.triad_deg),
                _ => ("trapezoid (report)", |s| s.trapezoid_deg),
            };
            Panel {
                title: format!("{} — {label}", analysis.capture_name),
                y_label: "angle (°)".to_string(),
                lines: (0..3).map(|k| Line::new(angle_names[k], AXIS_COLORS[k], &t, analysis.samples.iter().map(|s| pick(s)[k]))).collect(),
                shading: vec![Shading::gimbal_lock(if method == ReportMethod::Triad {
                    report_gimbal_spans(analysis, 10.0)
                } else {
                    Vec::new()
                })],
                y_range: None,
            }
        }
        ReportMethod::Quaternion => Panel {
            title: format!("{} — quaternion (report's formula; not unit length)", analysis.capture_name),
            y_label: "component".to_string(),
            lines: ["q1", "q2", "q3", "q4"]
                .iter()
                .enumerate()
                .map(|(k, name)| {
                    let color = if k < 3 { AXIS_COLORS[k] } else { RGBColor(90, 90, 90) };
                    Line::new(*name, color, &t, analysis.samples.iter().map(|s| s.quaternion[k]))
                })
                .collect(),
            shading: Vec::new(),
            y_range: None,
        },
    };
    draw_stacked(area, &[panel], style)
}
