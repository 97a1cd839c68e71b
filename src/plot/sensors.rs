//! The raw sensors of one capture over time.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    draw_stacked, indices_in, reduce_with, BlockExtremes, ChartStyle, Line, Panel, PanelFrame, TimeRange, AXIS_COLORS, LINE_POINTS,
};
use crate::capture::{Capture, RawSample};
use crate::error::Result;
use crate::sensor::SensorModel;

/// The three panels of a capture over `range` (`None`: all of it):
/// accelerometer (g), magnetometer (gauss), gyroscope (°/s), each in the
/// chip's own axes, scaled but not calibrated. `extremes`, the raw
/// channels' per-block extremes (accelerometer x, y, z, magnetometer …),
/// spares reading every sample of a long span.
pub fn sensor_panels(
    capture: &Capture,
    model: &SensorModel,
    range: Option<TimeRange>,
    extremes: Option<&[BlockExtremes; 9]>,
) -> [Panel; 3] {
    raw_sensor_panels(&capture.name, &capture.time_s, &|i| capture.samples.at(i), model, range, extremes)
}

/// The three raw-sensor panels of the samples at `time_s` (`sample(i)`
/// is the one at `time_s[i]`) over `range`, titled `label — sensor`.
pub(super) fn raw_sensor_panels(
    label: &str,
    time_s: &[f64],
    sample: &dyn Fn(usize) -> RawSample,
    model: &SensorModel,
    range: Option<TimeRange>,
    extremes: Option<&[BlockExtremes; 9]>,
) -> [Panel; 3] {
    let indices = indices_in(time_s.len(), |i| time_s[i], range);
    let line = |name: &'static str, axis: usize, channel: usize, pick: &dyn Fn(&RawSample, usize) -> f64| {
        let (time, value) = (|i: usize| time_s[i], |i: usize| pick(&sample(i), axis));
        match extremes {
            Some(extremes) => {
                Line::from_points(name, AXIS_COLORS[axis], reduce_with(indices.clone(), &time, &value, &extremes[channel], LINE_POINTS))
            }
            None => Line::over(name, AXIS_COLORS[axis], indices.clone(), time, value),
        }
    };
    let panel = |sensor: usize, quantity: &str, quantity_label: &str, unit: &str, pick: &dyn Fn(&RawSample, usize) -> f64| Panel {
        title: format!("{label} — {quantity}"),
        quantity: quantity.to_string(),
        y_label: format!("{quantity_label} ({unit})"),
        unit: unit.to_string(),
        lines: ["x", "y", "z"].iter().enumerate().map(|(axis, name)| line(name, axis, 3 * sensor + axis, pick)).collect(),
        shading: Vec::new(),
        y_range: None,
        x_range: range,
    };
    [
        panel(0, "accelerometer", "specific force", "g", &|s, a| s.accelerometer[a] / model.accelerometer_lsb_per_g),
        panel(1, "magnetometer", "field", "gauss", &|s, a| s.magnetometer[a] / model.magnetometer_lsb_per_gauss),
        panel(2, "gyroscope", "rate", "°/s", &|s, a| s.gyroscope[a] / model.gyroscope_lsb_per_deg_s),
    ]
}

/// Draws the accelerometer, magnetometer and gyroscope of `capture`,
/// stacked, over the whole capture.
pub fn draw_sensors<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    capture: &Capture,
    model: &SensorModel,
    style: &ChartStyle,
) -> Result<Vec<PanelFrame>> {
    draw_stacked(area, &sensor_panels(capture, model, None, None), style)
}
