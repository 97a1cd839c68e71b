//! The Allan deviation on log-log axes, one panel per sensor.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{chart_error, draw_legend, ChartStyle, LegendEntry, AXIS_COLORS};
use crate::allan::AllanPoint;
use crate::error::Result;

/// Draws the gyroscope's (°/s) and the accelerometer's (g) Allan deviation
/// against τ (s), log-log, with the τ^-1/2 line of white noise through the
/// shortest τ and the flat line at each axis's minimum (bias instability).
pub fn draw_allan<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, name: &str, points: &[AllanPoint], style: &ChartStyle) -> Result<()> {
    area.fill(&WHITE).map_err(chart_error)?;
    if points.is_empty() {
        return Ok(());
    }
    let panels = area.split_evenly((2, 1));
    for (panel, (sensor, unit, offset)) in panels.iter().zip([("gyroscope", "°/s", 0usize), ("accelerometer", "g", 3)]) {
        let values: Vec<f64> =
            points.iter().flat_map(|p| p.deviation[offset..offset + 3].iter().copied()).filter(|v| v.is_finite() && *v > 0.0).collect();
        let (Some(low), Some(high)) = (values.iter().copied().reduce(f64::min), values.iter().copied().reduce(f64::max)) else { continue };
        let (t0, t1) = (points[0].tau_s, points[points.len() - 1].tau_s.max(points[0].tau_s * 2.0));
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{name} — {sensor} Allan deviation"), style.font(15.0))
            .margin(style.px(6.0))
            .x_label_area_size(style.px(34.0))
            .y_label_area_size(style.px(64.0))
            .build_cartesian_2d((t0 * 0.8..t1 * 1.25).log_scale(), (low * 0.5..high * 2.0).log_scale())
            .map_err(chart_error)?;
        chart
            .configure_mesh()
            .x_desc("τ (s)")
            .y_desc(format!("σ ({unit})"))
            .label_style(style.font(11.0))
            .axis_desc_style(style.font(12.0))
            .y_labels(6)
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(chart_error)?;
        let width = style.px(1.5);
        for (k, color) in AXIS_COLORS.into_iter().enumerate() {
            let line: Vec<(f64, f64)> =
                points.iter().map(|p| (p.tau_s, p.deviation[offset + k])).filter(|(_, v)| v.is_finite() && *v > 0.0).collect();
            chart.draw_series(LineSeries::new(line.clone(), color.stroke_width(width))).map_err(chart_error)?;
            chart.draw_series(line.iter().map(|&p| Circle::new(p, style.px(2.5), color.filled()))).map_err(chart_error)?;
            if let Some(f) = crate::allan::noise_figures(points, offset + k) {
                // Slope −1/2 through the shortest τ; slope 0 at the minimum.
                let white = [(t0, f.random_walk / t0.sqrt()), (t1, f.random_walk / t1.sqrt())];
                chart
                    .draw_series(DashedLineSeries::new(white, style.px(5.0), style.px(4.0), color.mix(0.5).stroke_width(1)))
                    .map_err(chart_error)?;
                let flat = [(f.bias_instability_tau_s / 3.0, f.bias_instability), (f.bias_instability_tau_s * 3.0, f.bias_instability)];
                chart.draw_series(LineSeries::new(flat, color.mix(0.6).stroke_width(style.px(3.0)))).map_err(chart_error)?;
            }
        }
        let legend: Vec<LegendEntry> = ["x", "y", "z"]
            .iter()
            .zip(AXIS_COLORS)
            .map(|(axis, color)| LegendEntry { label: axis, color: color.to_rgba(), filled: false })
            .collect();
        draw_legend(&chart.plotting_area().strip_coord_spec(), &legend, style)?;
    }
    Ok(())
}
