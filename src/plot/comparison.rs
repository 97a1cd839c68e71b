//! Every method overlaid, one panel per axis.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::methods::{angle_points, report_gimbal_spans};
use super::{draw_stacked, indices_in, ChartStyle, Line, Panel, PanelFrame, Shading, TimeRange};
use crate::error::Result;
use crate::presets::corrected::{CorrectedAnalysis, Method};
use crate::presets::report::ReportAnalysis;

/// A method's colour in comparisons.
pub fn method_color(method: Method) -> RGBColor {
    let (r, g, b) = method.info().color;
    RGBColor(r, g, b)
}

/// The report's three methods' colours in its comparison.
const REPORT_COLORS: [RGBColor; 3] = [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44)];

/// Draws roll, pitch and yaw (°) of each method in `shown`, overlaid, with
/// the spans where the reference method is near gimbal lock shaded.
pub fn draw_comparison<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &CorrectedAnalysis,
    shown: &[Method],
    style: &ChartStyle,
) -> Result<Vec<PanelFrame>> {
    draw_stacked(area, &comparison_panels(analysis, shown, None), style)
}

/// The comparison's three panels (roll, pitch, yaw of each method in `shown`) over `range`.
pub fn comparison_panels(analysis: &CorrectedAnalysis, shown: &[Method], range: Option<TimeRange>) -> Vec<Panel> {
    let locked = analysis.method(analysis.reference_method()).reading.gimbal_spans.to_vec();
    // Each method's three angles read together, then one panel per axis.
    let mut points: Vec<[Vec<(f64, f64)>; 3]> = shown.iter().map(|&method| angle_points(analysis, method, range)).collect();
    ["roll", "pitch", "yaw"]
        .iter()
        .enumerate()
        .map(|(k, axis)| Panel {
            title: format!("{} — {axis}, every method", analysis.capture_name),
            quantity: axis.to_string(),
            y_label: format!("{axis} (°)"),
            unit: "°".to_string(),
            lines: shown
                .iter()
                .zip(&mut points)
                .map(|(&method, points)| {
                    let line = Line::from_points(method.label(), method_color(method), std::mem::take(&mut points[k]));
                    // A method that may lie on another (the quaternion is
                    // TRIAD's matrix converted) is dashed so both show.
                    if method.info().dashed {
                        line.dashed()
                    } else {
                        line
                    }
                })
                .collect(),
            shading: vec![Shading::gimbal_lock(locked.clone())],
            y_range: None,
            x_range: range,
        })
        .collect()
}

/// Draws the report's comparison: theta, phi and psi of TRIAD, trapezoid and
/// `rad2deg(q1, q2, q3)`, as the report compared them.
pub fn draw_report_comparison<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &ReportAnalysis,
    style: &ChartStyle,
) -> Result<Vec<PanelFrame>> {
    draw_stacked(area, &report_comparison_panels(analysis, None), style)
}

/// The report comparison's three panels over `range`.
pub fn report_comparison_panels(analysis: &ReportAnalysis, range: Option<TimeRange>) -> Vec<Panel> {
    let (samples, t) = (&analysis.samples, &analysis.time_s);
    let indices = indices_in(samples.len(), |i| t[i], range);
    let time = |i: usize| t[i];
    let locked = report_gimbal_spans(analysis, 10.0);
    ["theta", "phi", "psi"]
        .iter()
        .enumerate()
        .map(|(k, angle)| Panel {
            title: format!("{} — {angle}: TRIAD, trapezoid, rad2deg(q{}) (report)", analysis.capture_name, k + 1),
            quantity: angle.to_string(),
            y_label: format!("{angle} (°)"),
            unit: "°".to_string(),
            lines: vec![
                Line::over("TRIAD", REPORT_COLORS[0], indices.clone(), time, |i| samples.triad_deg[i][k]),
                Line::over("trapezoid", REPORT_COLORS[1], indices.clone(), time, |i| samples.trapezoid_deg[i][k]),
                Line::over(format!("rad2deg(q{})", k + 1), REPORT_COLORS[2], indices.clone(), time, |i| {
                    samples.quaternion[i][k].to_degrees()
                }),
            ],
            shading: vec![Shading::gimbal_lock(locked.clone())],
            y_range: None,
            x_range: range,
        })
        .collect()
}
