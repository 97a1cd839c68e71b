//! The live plots: the rolling window of raw sensors, and the live attitude.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::comparison::method_color;
use super::sensors::raw_sensor_panels;
use super::{draw_stacked, ChartStyle, Line, Panel};
use crate::attitude::{EulerAngles, EulerSequence};
use crate::capture::RawSample;
use crate::error::Result;
use crate::live::LiveStream;
use crate::presets::corrected::Method;

/// Draws the last seconds of accelerometer (g), magnetometer (gauss) and gyroscope (°/s).
pub fn draw_live_sensors<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, live: &LiveStream, style: &ChartStyle) -> Result<()> {
    let time: Vec<f64> = live.points().map(|p| p.time_s).collect();
    let samples: Vec<RawSample> = live.points().map(|p| p.raw).collect();
    draw_stacked(area, &raw_sensor_panels("live", &time, &samples, &live.settings().sensor), style)
}

/// Draws the live roll, pitch and yaw (3-2-1, °) by TRIAD and the live
/// method, relative to the attitude while settling.
pub fn draw_live_attitude<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, live: &LiveStream, style: &ChartStyle) -> Result<()> {
    let sequence = EulerSequence::ZyxYawPitchRoll;
    let live_method = live.settings().method;
    let series = |method: Method, axis: usize| -> Vec<(f64, f64)> {
        live.points()
            .filter_map(|p| {
                let q = if method == live_method { p.estimate } else { p.triad }?;
                Some((p.time_s, EulerAngles::from_quaternion(&q, sequence).degrees()[axis]))
            })
            .collect()
    };
    let panels: Vec<Panel> = ["roll", "pitch", "yaw"]
        .iter()
        .enumerate()
        .map(|(axis, name)| Panel {
            title: format!("live — {name} (TRIAD and {}, from the attitude at connection)", live_method.label()),
            y_label: format!("{name} (°)"),
            lines: [Method::triad(), live_method]
                .iter()
                .map(|&m| Line { label: m.label().to_string(), color: method_color(m), dashed: false, points: series(m, axis) })
                .collect(),
            shading: Vec::new(),
            y_range: None,
        })
        .collect();
    draw_stacked(area, &panels, style)
}
