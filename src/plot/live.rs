//! The live plots: the rolling window of raw sensors, and the live attitude.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::comparison::method_color;
use super::sensors::raw_sensor_panels;
use super::{board_mount, draw_board, draw_stacked, BoardCamera, BoardPose, ChartStyle, Line, Panel};
use crate::attitude::{EulerAngles, EulerSequence};
use crate::capture::RawSample;
use crate::error::Result;
use crate::live::LiveStream;
use crate::presets::corrected::Method;

/// Draws the last seconds of accelerometer (g), magnetometer (gauss) and gyroscope (°/s).
pub fn draw_live_sensors<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, live: &LiveStream, style: &ChartStyle) -> Result<()> {
    let time: Vec<f64> = live.points().map(|p| p.time_s).collect();
    let samples: Vec<RawSample> = live.points().map(|p| p.raw).collect();
    draw_stacked(area, &raw_sensor_panels("live", &time, &|i| samples[i], &live.settings().sensor, None, None), style).map(drop)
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
            quantity: name.to_string(),
            y_label: format!("{name} (°)"),
            unit: "°".to_string(),
            lines: [Method::triad(), live_method]
                .iter()
                .map(|&m| Line { label: m.label().to_string(), color: method_color(m), dashed: false, points: series(m, axis) })
                .collect(),
            shading: Vec::new(),
            y_range: None,
            x_range: None,
        })
        .collect();
    draw_stacked(area, &panels, style).map(drop)
}

/// Draws the board as the latest live sample has it: by the live method
/// and by TRIAD, side by side, seen from the pose while settling.
pub fn draw_live_board<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, live: &LiveStream, style: &ChartStyle) -> Result<()> {
    let Some((up, field)) = live.reference_directions() else {
        return draw_board(area, &[], &BoardCamera::new(nalgebra::Vector3::z(), nalgebra::Vector3::x()), &Default::default(), style);
    };
    let camera = BoardCamera::new(up, field);
    let latest = live.points().last();
    let live_method = live.settings().method;
    let mut shown = vec![(live_method, latest.and_then(|p| p.estimate))];
    if live_method != Method::triad() {
        shown.push((Method::triad(), latest.and_then(|p| p.triad)));
    }
    let poses: Vec<BoardPose> = shown
        .into_iter()
        .filter_map(|(method, attitude)| {
            let attitude = attitude?;
            let [roll, pitch, yaw] = EulerAngles::from_quaternion(&attitude, EulerSequence::ZyxYawPitchRoll).degrees();
            let time = latest.map_or(0.0, |p| p.time_s);
            Some(BoardPose {
                label: format!("{} (live)", method.label()),
                attitude,
                detail: format!("t = {time:.2} s: roll {roll:.1}°, pitch {pitch:.1}°, yaw {yaw:.1}°"),
            })
        })
        .collect();
    draw_board(area, &poses, &camera, &board_mount(&live.settings().maps.accelerometer), style)
}
