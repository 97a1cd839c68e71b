//! Every method overlaid, one panel per axis.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::methods::report_gimbal_spans;
use super::{draw_stacked, spans, ChartStyle, Line, Panel, Shading};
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
) -> Result<()> {
    let t = &analysis.body.time_s;
    let locked = spans(t, &analysis.method(analysis.reference_method()).gimbal_lock);
    let panels: Vec<Panel> = ["roll", "pitch", "yaw"]
        .iter()
        .enumerate()
        .map(|(k, axis)| Panel {
            title: format!("{} — {axis}, every method", analysis.capture_name),
            y_label: format!("{axis} (°)"),
            lines: shown
                .iter()
                .map(|&method| {
                    let line = Line::from_points(method.label(), method_color(method), analysis.method(method).outline[k].clone());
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
                Line::new("TRIAD", REPORT_COLORS[0], &t, analysis.samples.iter().map(|s| s.triad_deg[k])),
                Line::new("trapezoid", REPORT_COLORS[1], &t, analysis.samples.iter().map(|s| s.trapezoid_deg[k])),
                Line::new(
                    format!("rad2deg(q{})", k + 1),
                    REPORT_COLORS[2],
                    &t,
                    analysis.samples.iter().map(|s| s.quaternion[k].to_degrees()),
                ),
            ],
            shading: vec![Shading::gimbal_lock(locked.clone())],
            y_range: None,
        })
        .collect();
    draw_stacked(area, &panels, style)
}
