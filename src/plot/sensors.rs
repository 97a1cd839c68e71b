//! The raw sensors of one capture over time.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{draw_stacked, ChartStyle, Line, Panel, AXIS_COLORS};
use crate::capture::Capture;
use crate::error::Result;
use crate::sensor::SensorModel;

/// The three panels of a capture: accelerometer (g), magnetometer (gauss),
/// gyroscope (°/s), each in the chip's own axes, scaled but not calibrated.
pub fn sensor_panels(capture: &Capture, model: &SensorModel) -> [Panel; 3] {
    let t = &capture.time_s;
    let panel = |title: &str, unit: &str, pick: &dyn Fn(usize, usize) -> f64| Panel {
        title: format!("{} — {title}", capture.name),
        y_label: unit.to_string(),
        lines: ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(axis, name)| Line::new(*name, AXIS_COLORS[axis], t, (0..capture.len()).map(|i| pick(i, axis))))
            .collect(),
        gimbal_lock: Vec::new(),
        y_range: None,
    };
    let s = &capture.samples;
    [
        panel("accelerometer", "specific force (g)", &|i, a| s[i].accelerometer[a] / model.accelerometer_lsb_per_g),
        panel("magnetometer", "field (gauss)", &|i, a| s[i].magnetometer[a] / model.magnetometer_lsb_per_gauss),
        panel("gyroscope", "rate (°/s)", &|i, a| s[i].gyroscope[a] / model.gyroscope_lsb_per_deg_s),
    ]
}

/// Draws the accelerometer, magnetometer and gyroscope of `capture`, stacked.
pub fn draw_sensors<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    capture: &Capture,
    model: &SensorModel,
    style: &ChartStyle,
) -> Result<()> {
    draw_stacked(area, &sensor_panels(capture, model), style)
}
