//! The live plots: the rolling window of raw sensors, and the live attitude.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::comparison::method_color;
use super::{draw_stacked, ChartStyle, Line, Panel, AXIS_COLORS};
use crate::attitude::{EulerAngles, EulerSequence};
use crate::error::Result;
use crate::live::LiveStream;
use crate::presets::corrected::Method;

/// Draws the last seconds of accelerometer (g), magnetometer (gauss) and gyroscope (°/s).
pub fn draw_live_sensors<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, live: &LiveStream, style: &ChartStyle) -> Result<()> {
    let model = live.settings().sensor;
    let t: Vec<f64> = live.points().map(|p| p.time_s).collect();
    let panel = |title: &str, unit: &str, pick: &dyn Fn(&crate::capture::RawSample, usize) -> f64| Panel {
        title: format!("live — {title}"),
        y_label: unit.to_string(),
        lines: ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(axis, name)| Line::new(*name, AXIS_COLORS[axis], &t, live.points().map(|p| pick(&p.raw, axis))))
            .collect(),
        gimbal_lock: Vec::new(),
        y_range: None,
    };
    let panels = [
        panel("accelerometer", "specific force (g)", &|s, a| s.accelerometer[a] / model.accelerometer_lsb_per_g),
        panel("magnetometer", "field (gauss)", &|s, a| s.magnetometer[a] / model.magnetometer_lsb_per_gauss),
        panel("gyroscope", "rate (°/s)", &|s, a| s.gyroscope[a] / model.gyroscope_lsb_per_deg_s),
    ];
    draw_stacked(area, &panels, style)
}

/// Draws the live roll, pitch and yaw (3-2-1, °) by TRIAD and strapdown,
/// relative to the attitude while settling.
pub fn draw_live_attitude<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, live: &LiveStream, style: &ChartStyle) -> Result<()> {
    let sequence = EulerSequence::ZyxYawPitchRoll;
    let series = |method: Method, axis: usize| -> Vec<(f64, f64)> {
        live.points()
            .filter_map(|p| {
                let q = if method == Method::Triad { p.triad } else { p.strapdown }?;
                Some((p.time_s, EulerAngles::from_quaternion(&q, sequence).degrees()[axis]))
            })
            .collect()
    };
    let panels: Vec<Panel> = ["roll", "pitch", "yaw"]
        .iter()
        .enumerate()
        .map(|(axis, name)| Panel {
            title: format!("live — {name} (TRIAD and strapdown, from the attitude at connection)"),
            y_label: format!("{name} (°)"),
            lines: [Method::Triad, Method::Strapdown]
                .iter()
                .map(|&m| Line { label: m.label().to_string(), color: method_color(m), dashed: false, points: series(m, axis) })
                .collect(),
            gimbal_lock: Vec::new(),
            y_range: None,
        })
        .collect();
    draw_stacked(area, &panels, style)
}
