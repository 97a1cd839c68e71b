//! The interference study: rest, phone and clap captures side by side.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::sensors::sensor_panels;
use super::{chart_error, draw_panel, ChartStyle, PanelFrame};
use crate::capture::Capture;
use crate::error::Result;
use crate::sensor::SensorModel;

/// Draws a grid: one row per sensor (accelerometer, magnetometer, gyroscope),
/// one column per capture, each column on the same scales as its row.
pub fn draw_interference<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    captures: &[&Capture],
    model: &SensorModel,
    style: &ChartStyle,
) -> Result<Vec<PanelFrame>> {
    area.fill(&WHITE).map_err(chart_error)?;
    if captures.is_empty() {
        return Ok(Vec::new());
    }
    let mut columns: Vec<[super::Panel; 3]> = captures.iter().map(|c| sensor_panels(c, model, None, None)).collect();
    for row in 0..3 {
        let shared = columns.iter().filter_map(|panels| panels[row].value_bounds()).reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
        for panels in &mut columns {
            panels[row].y_range = shared;
        }
    }
    // Each capture has its own time axis: the cells are not one time span.
    let cells = area.split_evenly((3, captures.len()));
    let mut frames = Vec::new();
    for row in 0..3 {
        for (column, panels) in columns.iter().enumerate() {
            frames.push(draw_panel(&cells[row * captures.len() + column], &panels[row], style)?);
        }
    }
    Ok(frames)
}
