//! The raw sensors of one capture over time.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{draw_stacked, ChartStyle, Line, Panel, AXIS_COLORS};
use crate::capture::{Capture, RawSample};
use crate::error::Result;
use crate::sensor::SensorModel;

/// The three panels of a capture: accelerometer (g), magnetometer (gauss),
/// gyroscope (°/s), each in the chip's own axes, scaled but not calibrated.
pub fn sensor_panels(capture: &Capture, model: &SensorModel) -> [Panel; 3] {
    raw_sensor_panels(&capture.name, &capture.time_s, &capture.samples, model)
}

/// The three raw-sensor panels of `samples` at `time_s`, titled `label — sensor`.
pub(super) fn raw_sensor_panels(label: &str, time_s: &[f64], samples: &[RawSample], model: &SensorModel) -> [Panel; 3] {
    let panel = |title: &str, unit: &str, pick: &dyn Fn(&RawSample, usize) -> f64| Panel {
        title: format!("{label} — {title}"),
        y_label: unit.to_string(),
        lines: ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(axis, name)| Line::new(*name, AXIS_COLORS[axis], time_s, samples.iter().map(|s| pick(s, axis))))
            .collect(),
        shading: Vec::new(),
        y_range: None,
    };
    [
        panel("accelerometer", "specific force (g)", &|s, a| s.accelerometer[a] / model.accelerometer_lsb_per_g),
        panel("magnetometer", "field (gauss)", &|s, a| s.magnetometer[a] / model.magnetometer_lsb_per_gauss),
        panel("gyroscope", "rate (°/s)", &|s, a| s.gyroscope[a] / model.gyroscope_lsb_per_deg_s),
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
