//! Every method overlaid, one panel per axis.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::methods::report_gimbal_spans;
use super::{draw_stacked, spans, ChartStyle, Line, Panel};
use crate::error::Result;
use crate::presets::corrected::{CorrectedAnalysis, Method};
use crate::presets::report::ReportAnalysis;

/// A method's colour in comparisons.
pub fn method_color(method: Method) -> RGBColor {
    match method {
        Method::Triad => RGBColor(31, 119, 180),
        Method::Trapezoid => RGBColor(255, 127, 14),
        Method::Quaternion => RGBColor(44, 160, 44),
        Method::Strapdown => RGBColor(40, 40, 40),
        Method::Complementary => RGBColor(148, 103, 189),
    }
}

/// Draws roll, pitch and yaw (°) of each method in `shown`, overlaid, with
/// the spans where strapdown is near gimbal lock shaded.
pub fn draw_comparison<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &CorrectedAnalysis,
    shown: &[Method],
    style: &ChartStyle,
) -> Result<()> {
    let t = &analysis.body.time_s;
    let locked = spans(t, &analysis.method(Method::Strapdown).gimbal_lock);
    let panels: Vec<Panel> = ["roll", "pitch", "yaw"]
        .iter()
        .enumerate()
        .map(|(k, axis)| Panel {
            title: format!("{} — {axis}, every method", analysis.capture_name),
            y_label: format!("{axis} (°)"),
            lines: shown
                .iter()
                .map(|&method| {
                    let line =
                        Line::new(method.label(), method_color(method), t, analysis.method(method).euler.iter().map(|e| e.degrees()[k]));
                    // The quaternion is TRIAD's matrix converted: dash it so both show.
                    if method == Method::Quaternion {
                        line.dashed()
                    } else {
                        line
                    }
                })
                .collect(),
            gimbal_lock: locked.clone(),
            y_range: None,
        })
        .collect();
    draw_stacked(area, &panels, style)
}

/// Draws the report's comparison: theta, phi and psi of TRIAD, trapezoid and
/// `rad2deg(q1, q2, q3)`, as the report compared them.
pub fn draw_report_comparison<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    analysis: &ReportAnalysis,
    style: &ChartStyle,
) -> Result<()> {
    let t: Vec<f64> = analysis.samples.iter().map(|s| s.time_s).collect();
    let locked = report_gimbal_spans(analysis, 10.0);
    let panels: Vec<Panel> = ["theta", "phi", "psi"]
        .iter()
        .enumerate()
        .map(|(k, angle)| Panel {
            title: format!("{} — {angle}: TRIAD, trapezoid, rad2deg(q{}) (report)", analysis.capture_name, k + 1),
            y_label: format!("{angle} (°)"),
            lines: vec![
                Line::new("TRIAD", method_color(Method::Triad), &t, analysis.samples.iter().map(|s| s.triad_deg[k])),
                Line::new("trapezoid", method_color(Method::Trapezoid), &t, analysis.samples.iter().map(|s| s.trapezoid_deg[k])),
                Line::new(
                    format!("rad2deg(q{})", k + 1),
                    method_color(Method::Quaternion),
                    &t,
                    analysis.samples.iter().map(|s| s.quaternion[k].to_degrees()),
                ),
            ],
            gimbal_lock: locked.clone(),
            y_range: None,
        })
        .collect();
    draw_stacked(area, &panels, style)
}
