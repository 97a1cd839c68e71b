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
    // `count` reads a channel's counts, `per_unit` the counts per unit.
    let line = |name: &'static str, axis: usize, channel: usize, per_unit: f64, count: &dyn Fn(&RawSample, usize) -> f64| {
        let time = |i: usize| time_s[i];
        match extremes {
            // The blocks hold counts: the line is reduced in counts and the
            // points kept are scaled (a positive scale keeps which samples
            // are the extremes), so every point is what the samples read whole give.
            Some(extremes) => {
                let counts = |i: usize| count(&sample(i), axis);
                let points = reduce_with(indices.clone(), &time, &counts, &extremes[channel], LINE_POINTS);
                Line::from_points(name, AXIS_COLORS[axis], points.into_iter().map(|(t, c)| (t, c / per_unit)).collect())
            }
            None => Line::over(name, AXIS_COLORS[axis], indices.clone(), time, |i| count(&sample(i), axis) / per_unit),
        }
    };
    let panel =
        |sensor: usize, quantity: &str, quantity_label: &str, unit: &str, per_unit: f64, count: &dyn Fn(&RawSample, usize) -> f64| Panel {
            title: format!("{label} — {quantity}"),
            quantity: quantity.to_string(),
            y_label: format!("{quantity_label} ({unit})"),
            unit: unit.to_string(),
            lines: ["x", "y", "z"].iter().enumerate().map(|(axis, name)| line(name, axis, 3 * sensor + axis, per_unit, count)).collect(),
            shading: Vec::new(),
            y_range: None,
            x_range: range,
        };
    [
        panel(0, "accelerometer", "specific force", "g", model.accelerometer_lsb_per_g, &|s, a| s.accelerometer[a]),
        panel(1, "magnetometer", "field", "gauss", model.magnetometer_lsb_per_gauss, &|s, a| s.magnetometer[a]),
        panel(2, "gyroscope", "rate", "°/s", model.gyroscope_lsb_per_deg_s, &|s, a| s.gyroscope[a]),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capture::{parse, ParseOptions};
    use crate::simulate::{simulate, Scenario, SimulatorSettings};

    /// The per-block extremes of a capture's raw channels, as the workspace keeps them.
    fn raw_extremes(capture: &Capture) -> [BlockExtremes; 9] {
        let samples = &capture.samples;
        match samples.integer_counts() {
            Some(counts) => BlockExtremes::of_integer_channels(counts),
            None => BlockExtremes::of_channels(samples.len(), |i| samples.at(i).channels()),
        }
    }

    #[test]
    fn a_long_capture_reduced_by_its_blocks_draws_the_scaled_values_its_samples_give() {
        // Long enough that the whole capture and a part of it are reduced by
        // blocks; counts rounded (integer blocks) and not (float blocks).
        for quantise in [true, false] {
            let settings = SimulatorSettings { samples: 200_000, quantise, ..Default::default() };
            let text = simulate(Scenario::Motion, 3, &settings).lab_format();
            let capture = parse("long.csv", text.as_bytes(), ParseOptions::default()).unwrap();
            assert_eq!(capture.samples.integer_counts().is_some(), quantise);
            let model = SensorModel::default();
            let extremes = raw_extremes(&capture);
            let t = &capture.time_s;
            for range in [None, Some((t[20_000] + 0.01, t[170_000] - 0.01))] {
                let indices = indices_in(t.len(), |i| t[i], range);
                assert!(!crate::plot::reads_every_sample(&indices, &extremes[0], LINE_POINTS));
                let by_blocks = sensor_panels(&capture, &model, range, Some(&extremes));
                // Each line is the scaled series reduced by its own blocks
                // (which the reduction's own tests hold to reading every sample).
                let per_unit = [model.accelerometer_lsb_per_g, model.magnetometer_lsb_per_gauss, model.gyroscope_lsb_per_deg_s];
                for (channel, per_unit) in (0..9).zip(per_unit.iter().flat_map(|&p| [p; 3])) {
                    let scaled = |i: usize| capture.samples.at(i).channels()[channel] / per_unit;
                    let own = BlockExtremes::new(t.len(), scaled);
                    let expected = reduce_with(indices.clone(), &|i| t[i], &scaled, &own, LINE_POINTS);
                    let line = &by_blocks[channel / 3].lines[channel % 3];
                    assert_eq!(line.points, expected, "channel {channel} (quantised {quantise}, range {range:?})");
                    assert!(line.points.len() <= LINE_POINTS + 4);
                }
                // Independently: the accelerometer's highest point is its highest sample in g.
                let highest =
                    indices.map(|i| capture.samples.at(i).accelerometer.z / model.accelerometer_lsb_per_g).fold(f64::MIN, f64::max);
                let drawn = by_blocks[0].lines[2].points.iter().map(|p| p.1).fold(f64::MIN, f64::max);
                assert_eq!(drawn, highest);
                assert!(highest > 0.5 && highest < 4.0, "{highest} g");
            }
        }
    }
}
