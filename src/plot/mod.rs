//! Charts over any plotters backend.
//!
//! Every chart function takes a `&DrawingArea<DB, Shift>` and never builds a
//! backend itself: the page hands it a canvas, the tests an SVG string. Long
//! captures are decimated (each bucket keeps its minimum and maximum, so
//! spikes survive) before drawing, through per-block extremes computed once
//! ([`BlockExtremes`]) where a series has them.
//!
//! Time charts are built as [`Panel`]s for a time range (`None`: the whole
//! capture) at full detail within it, so a zoom is drawn from the data, not
//! stretched; drawing returns each panel's [`PanelFrame`] (where its plot
//! lies in pixels, and the times its x axis spans), from which a page maps a
//! pointer to a time; [`readings`] reads each line at a time. [`draw_board`]
//! draws the board in 3D at one instant.

mod allan;
mod board;
mod comparison;
mod extremes;
mod interference;
mod live;
mod methods;
mod sensors;

pub use allan::draw_allan;
pub use board::{board_mount, draw_board, BoardCamera, BoardPose};
pub use comparison::{comparison_panels, draw_comparison, draw_report_comparison, report_comparison_panels};
pub use extremes::{reads_every_sample, reduce_with, BlockExtremes, BLOCK};
pub use interference::draw_interference;
pub use live::{draw_live_attitude, draw_live_board, draw_live_sensors};
pub use methods::{draw_method, draw_report_method, draw_truth_errors, method_panel, report_method_panel, truth_error_panel, ReportMethod};
pub use sensors::{draw_sensors, sensor_panels};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};

/// Sizes for one drawing surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartStyle {
    /// Device pixels per CSS pixel (the page's `devicePixelRatio`). Default 1.
    pub scale: f64,
    /// At most this many points per line after decimation. Default 2000.
    pub max_points: usize,
}

impl Default for ChartStyle {
    fn default() -> Self {
        ChartStyle { scale: 1.0, max_points: 2000 }
    }
}

/// A span of time `(start, end)`, in s, with `start < end`.
pub type TimeRange = (f64, f64);

/// Where one panel of a drawn chart lies and what it spans, so that a page
/// can map a pointer to a time and place a cursor: the plotting area in
/// device pixels of the whole drawing (x to the right, y down) and the time
/// range its x axis covers, in s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelFrame {
    /// Left edge of the plotting area, in device pixels.
    pub left: i32,
    /// Right edge, in device pixels.
    pub right: i32,
    /// Top edge, in device pixels.
    pub top: i32,
    /// Bottom edge, in device pixels.
    pub bottom: i32,
    /// Time at the left edge, in s.
    pub start_s: f64,
    /// Time at the right edge, in s.
    pub end_s: f64,
}

/// The indices of the samples a chart of `range` draws: those inside it and
/// one more on each side (so lines run to the edges), by binary search on
/// `time` (`time(i)` of sample `i` of `count`). Times that step back (a
/// glitch) only blur the edges by a sample. `None` is every sample.
pub fn indices_in(count: usize, time: impl Fn(usize) -> f64, range: Option<TimeRange>) -> std::ops::Range<usize> {
    let Some((start, end)) = range else { return 0..count };
    // First index whose time is at least `bound` (assuming times rise).
    let first_at = |bound: f64| {
        let (mut low, mut high) = (0, count);
        while low < high {
            let middle = low + (high - low) / 2;
            if time(middle) < bound {
                low = middle + 1;
            } else {
                high = middle;
            }
        }
        low
    };
    let first = first_at(start).saturating_sub(1);
    let last = (first_at(end) + 1).min(count);
    first..last.max(first)
}

impl ChartStyle {
    fn px(&self, css_pixels: f64) -> u32 {
        (css_pixels * self.scale).round().max(1.0) as u32
    }

    fn font(&self, css_pixels: f64) -> (FontFamily<'static>, f64) {
        // The family itself, not its name: plotters lowercases a name to
        // look it up, which put Unicode's case tables in the page's module.
        (FontFamily::SansSerif, css_pixels * self.scale)
    }
}

/// Colours of the x, y and z axes (roll, pitch, yaw).
pub const AXIS_COLORS: [RGBColor; 3] = [RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(31, 119, 180)];

/// One line of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Drawn dashed (for a line that may lie on top of another).
    pub dashed: bool,
    /// Points (time in s, value).
    pub points: Vec<(f64, f64)>,
}

impl Line {
    /// A solid line of samples `range` (see [`indices_in`]): the time and
    /// value of sample `i` are `time(i)` and `value(i)`; non-finite ones (no
    /// data there) are left out. A long span is reduced as it is read, to
    /// the minimum and maximum of each of [`LINE_POINTS`]` / 2` buckets, so a
    /// chart of a million samples never holds them all (its cost follows the
    /// screen, not the capture), and a zoomed chart shows every sample once
    /// the span holds fewer than [`LINE_POINTS`].
    pub fn over(
        label: impl Into<String>,
        color: RGBColor,
        range: std::ops::Range<usize>,
        time: impl Fn(usize) -> f64,
        value: impl Fn(usize) -> f64,
    ) -> Line {
        let count = range.len();
        let points = range.map(|i| (time(i), value(i))).filter(|(t, v)| t.is_finite() && v.is_finite());
        Line { label: label.into(), color, dashed: false, points: decimate_stream(points, count, LINE_POINTS) }
    }

    /// A solid line through points already reduced (see [`decimate_stream`]).
    pub fn from_points(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Line {
        Line { label: label.into(), color, dashed: false, points }
    }

    /// The same line, dashed.
    pub fn dashed(mut self) -> Line {
        self.dashed = true;
        self
    }
}

/// A value axis' tick label, as plotters writes it, but "0.0" where a tick a
/// rounding below zero would read "-0.0".
fn tick_label(value: f64) -> String {
    let label = <plotters::coord::types::RangedCoordf64 as plotters::coord::ranged1d::ValueFormatter<f64>>::format(&value);
    match label.strip_prefix('-') {
        Some(zero) if zero.bytes().all(|b| b == b'0' || b == b'.') => zero.to_string(),
        _ => label,
    }
}

/// Time spans shaded in a panel, with a legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Shading {
    /// Legend text.
    pub label: String,
    /// Colour (drawn translucent).
    pub color: RGBColor,
    /// Time spans `(start, end)` in s.
    pub spans: Vec<(f64, f64)>,
}

impl Shading {
    /// Spans near gimbal lock (orange).
    pub fn gimbal_lock(spans: Vec<(f64, f64)>) -> Shading {
        Shading { label: "near gimbal lock".to_string(), color: RGBColor(255, 170, 0), spans }
    }
}

/// One panel: a titled time chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// What the panel shows, in a word or two (`accelerometer`, `roll`), for
    /// a readout of its values; empty when the lines' labels say it.
    pub quantity: String,
    /// The y axis' description, with its unit.
    pub y_label: String,
    /// The unit of the values (`g`, `°`, `°/s`), for a readout.
    pub unit: String,
    /// The lines.
    pub lines: Vec<Line>,
    /// Shaded time spans: near gimbal lock, a method's flags.
    pub shading: Vec<Shading>,
    /// A fixed y range, to share scales between panels; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// The time span of the x axis; `None` fits the data.
    pub x_range: Option<TimeRange>,
}

/// One series' value at a time, for a chart's readout.
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// The panel's quantity (see [`Panel::quantity`]).
    pub quantity: String,
    /// The series' label.
    pub series: String,
    /// The time of the sample read, in s: the one nearest the time asked.
    pub time_s: f64,
    /// Its value, in `unit`.
    pub value: f64,
    /// The unit.
    pub unit: String,
}

/// Each line's sample nearest `time_s` in `panels` (built for a span
/// around `time_s`, so their lines hold the samples there, not a reduction).
pub fn readings(panels: &[Panel], time_s: f64) -> Vec<Reading> {
    let mut result = Vec::new();
    for panel in panels {
        for line in &panel.lines {
            let nearest = line.points.iter().min_by(|a, b| (a.0 - time_s).abs().total_cmp(&(b.0 - time_s).abs()));
            if let Some(&(t, value)) = nearest {
                result.push(Reading {
                    quantity: panel.quantity.clone(),
                    series: line.label.clone(),
                    time_s: t,
                    value,
                    unit: panel.unit.clone(),
                });
            }
        }
    }
    result
}

/// The part of `points` (in time order) inside `start..=end`, with the
/// lines to the samples just outside cut at the edges: a zoomed line runs
/// to the frame and not past it.
fn clip_points(points: &[(f64, f64)], (start, end): TimeRange) -> Vec<(f64, f64)> {
    let mut kept = Vec::with_capacity(points.len());
    let cut = |a: (f64, f64), b: (f64, f64), t: f64| (t, a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0));
    for (i, &p) in points.iter().enumerate() {
        if p.0 >= start && p.0 <= end {
            if let Some(&before) = i.checked_sub(1).and_then(|j| points.get(j)) {
                if before.0 < start && kept.is_empty() {
                    kept.push(cut(before, p, start));
                }
            }
            kept.push(p);
        } else if p.0 > end {
            if let Some(&last) = i.checked_sub(1).and_then(|j| points.get(j)) {
                if last.0 >= start && last.0 <= end {
                    kept.push(cut(last, p, end));
                } else if last.0 < start {
                    // Both neighbours outside: the span lies between two samples.
                    kept.push(cut(last, p, start));
                    kept.push(cut(last, p, end));
                }
            }
            break;
        }
    }
    kept
}

impl Panel {
    /// The smallest and largest finite value of the panel's lines.
    pub fn value_bounds(&self) -> Option<(f64, f64)> {
        let values = self.lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)).filter(|v| v.is_finite());
        values.fold(None, |bounds, v| match bounds {
            None => Some((v, v)),
            Some((low, high)) => Some((low.min(v), high.max(v))),
        })
    }
}

/// The most points a [`Line`] keeps: two per pixel column of a canvas 2000
/// device pixels wide.
pub const LINE_POINTS: usize = 4000;

/// [`decimate`] over an iterator of about `count` points, without collecting
/// them first.
pub fn decimate_stream(points: impl Iterator<Item = (f64, f64)>, count: usize, max_points: usize) -> Vec<(f64, f64)> {
    if count <= max_points.max(2) {
        return points.collect();
    }
    let buckets = (max_points / 2).max(1);
    let size = count.div_ceil(buckets);
    let mut kept = Vec::with_capacity(2 * buckets + 2);
    // Per bucket: (index, point) of its lowest and highest value, and how
    // many points it still takes (a countdown: no division per point).
    // A point with its index in the series.
    type Indexed = (usize, (f64, f64));
    let mut push = |low: Indexed, high: Indexed| {
        let (first, second) = if low.0 <= high.0 { (low, high) } else { (high, low) };
        kept.push(first.1);
        if second.0 != first.0 {
            kept.push(second.1);
        }
    };
    let mut bucket: Option<(Indexed, Indexed)> = None;
    let mut left = 0;
    for (i, point) in points.enumerate() {
        match &mut bucket {
            Some((low, high)) if left > 0 => {
                if point.1 < low.1 .1 {
                    *low = (i, point);
                }
                if point.1 > high.1 .1 {
                    *high = (i, point);
                }
            }
            _ => {
                if let Some((low, high)) = bucket {
                    push(low, high);
                }
                bucket = Some(((i, point), (i, point)));
                left = size;
            }
        }
        left -= 1;
    }
    if let Some((low, high)) = bucket {
        push(low, high);
    }
    kept
}

/// Keeps at most about `max_points` points: the minimum and maximum of each
/// bucket, in time order, so the envelope and every spike survive.
pub fn decimate(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    let buckets = (max_points / 2).max(1);
    if points.len() <= max_points.max(2) {
        return points.to_vec();
    }
    let size = points.len().div_ceil(buckets);
    let mut kept = Vec::with_capacity(2 * buckets);
    for bucket in points.chunks(size) {
        let (mut low, mut high) = (0, 0);
        for (i, p) in bucket.iter().enumerate() {
            if p.1 < bucket[low].1 {
                low = i;
            }
            if p.1 > bucket[high].1 {
                high = i;
            }
        }
        let (first, second) = if low <= high { (low, high) } else { (high, low) };
        kept.push(bucket[first]);
        if second != first {
            kept.push(bucket[second]);
        }
    }
    kept
}

/// Contiguous runs of `true` as time spans `(start, end)` in s, the flags
/// one a sample as they come (no list of them need be built first).
pub fn spans(time_s: &[f64], flags: impl IntoIterator<Item = bool>) -> Vec<(f64, f64)> {
    let mut result = Vec::new();
    let mut start: Option<usize> = None;
    let mut count = 0;
    for (i, flag) in flags.into_iter().enumerate() {
        match (flag, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                result.push((time_s[s], time_s[i - 1]));
                start = None;
            }
            _ => {}
        }
        count = i + 1;
    }
    if let Some(s) = start {
        result.push((time_s[s], time_s[count - 1]));
    }
    result
}

pub(crate) fn chart_error(error: impl std::fmt::Display) -> Error {
    Error::Chart(error.to_string())
}

fn padded_range(low: f64, high: f64) -> std::ops::Range<f64> {
    if !(low.is_finite() && high.is_finite()) {
        return -1.0..1.0;
    }
    if high - low < 1e-9 {
        return (low - 1.0)..(high + 1.0);
    }
    let pad = 0.05 * (high - low);
    (low - pad)..(high + pad)
}

/// The spans that show within `range` across `width` pixel columns, each
/// widened to whole columns and those that then touch merged: at most one
/// rectangle a column, not one a span (a flag that comes and goes every few
/// samples of a million made tens of thousands), and a span shorter than a
/// column still shows.
fn spans_on_screen(spans: &[TimeRange], range: &std::ops::Range<f64>, width: i32) -> Vec<TimeRange> {
    let width = f64::from(width.max(1));
    let per_column = (range.end - range.start) / width;
    let column = |t: f64| ((t - range.start) / per_column).clamp(0.0, width);
    let mut shown: Vec<(f64, f64)> = Vec::new();
    for &(start, end) in spans.iter().filter(|&&(start, end)| end >= range.start && start <= range.end) {
        let first = column(start).floor().min(width - 1.0);
        let last = column(end).ceil().max(first + 1.0);
        match shown.last_mut() {
            Some(previous) if first <= previous.1 => previous.1 = previous.1.max(last),
            _ => shown.push((first, last)),
        }
    }
    shown.into_iter().map(|(first, last)| (range.start + first * per_column, (range.start + last * per_column).min(range.end))).collect()
}

/// Draws one panel on `area`: title, axes with units, legend, lines, and
/// shaded spans.
pub fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel, style: &ChartStyle) -> Result<PanelFrame> {
    let prepared = Prepared::new(area, panel, style);
    let margins = (prepared.value_label_area(area, style), prepared.right_margin(area, style));
    draw_prepared(area, panel, prepared, margins, style)
}

/// A panel's lines as drawn (clipped and decimated) and its axes' ranges.
struct Prepared<'a> {
    lines: Vec<(&'a Line, Vec<(f64, f64)>)>,
    x_range: std::ops::Range<f64>,
    y_range: std::ops::Range<f64>,
}

impl<'a> Prepared<'a> {
    fn new<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &'a Panel, style: &ChartStyle) -> Prepared<'a> {
        // Two points (a column's lowest and highest) per device pixel of width
        // are all a line can show.
        let width_px = area.dim_in_pixel().0 as usize;
        let max_points = style.max_points.min(2 * width_px).max(2);
        let lines: Vec<(&Line, Vec<(f64, f64)>)> = panel
            .lines
            .iter()
            .map(|line| {
                let points = match panel.x_range {
                    Some(range) => clip_points(&line.points, range),
                    None => line.points.clone(),
                };
                (line, decimate(&points, max_points))
            })
            .collect();
        let (mut t0, mut t1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (_, points) in &lines {
            for &(t, y) in points {
                if t.is_finite() && y.is_finite() {
                    t0 = t0.min(t);
                    t1 = t1.max(t);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
        }
        let x_range = match panel.x_range {
            Some((start, end)) if end > start => start..end,
            _ if t0.is_finite() && t1 > t0 => t0..t1,
            _ => 0.0..1.0,
        };
        let (y0, y1) = panel.y_range.unwrap_or((y0, y1));
        Prepared { lines, x_range, y_range: padded_range(y0, y1) }
    }

    /// The width of the value axis' label area, in device pixels: room for
    /// its widest tick label (measured by the backend, as the ticks plotters
    /// will draw) beside the axis' name; at least the usual 58 px.
    fn value_label_area<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, style: &ChartStyle) -> u32 {
        use plotters::coord::ranged1d::Ranged;
        let font = style.font(11.0).into_text_style(area);
        let ticks = plotters::coord::types::RangedCoordf64::from(self.y_range.clone()).key_points(Y_LABELS);
        let widest = ticks.iter().map(|&v| area.estimate_text_size(&tick_label(v), &font).map_or(0, |size| size.0)).max().unwrap_or(0);
        style.px(58.0).max(widest + style.px(26.0))
    }

    /// The margin right of the plotting area, in device pixels: half the
    /// widest time label (a label is centred on its tick, and the last tick
    /// can fall on the right edge), at least the usual 6 px.
    fn right_margin<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, style: &ChartStyle) -> u32 {
        use plotters::coord::ranged1d::Ranged;
        let font = style.font(11.0).into_text_style(area);
        let ticks = plotters::coord::types::RangedCoordf64::from(self.x_range.clone()).key_points(X_LABELS);
        let widest = ticks.iter().map(|&v| area.estimate_text_size(&time_label(v), &font).map_or(0, |size| size.0)).max().unwrap_or(0);
        style.px(6.0).max(widest.div_ceil(2) + style.px(2.0))
    }
}

/// How many time labels a panel asks for.
const X_LABELS: usize = 8;

/// A time axis' tick label, as plotters writes it.
fn time_label(value: f64) -> String {
    <plotters::coord::types::RangedCoordf64 as plotters::coord::ranged1d::ValueFormatter<f64>>::format(&value)
}

/// How many value labels a panel asks for.
const Y_LABELS: usize = 6;

/// Draws `panel`, prepared, with a value label area `label_area` px wide.
fn draw_prepared<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    prepared: Prepared,
    (label_area, right_margin): (u32, u32),
    style: &ChartStyle,
) -> Result<PanelFrame> {
    let width_px = area.dim_in_pixel().0 as usize;
    let Prepared { lines, x_range, y_range } = prepared;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, style.font(15.0))
        .margin(style.px(6.0))
        .margin_right(right_margin)
        .x_label_area_size(style.px(34.0))
        .y_label_area_size(label_area)
        .build_cartesian_2d(x_range.clone(), y_range.clone())
        .map_err(chart_error)?;
    let (columns, rows) = chart.plotting_area().get_pixel_range();
    let frame = PanelFrame {
        left: columns.start,
        right: columns.end,
        top: rows.start,
        bottom: rows.end,
        start_s: x_range.start,
        end_s: x_range.end,
    };
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(panel.y_label.as_str())
        .label_style(style.font(11.0))
        .axis_desc_style(style.font(12.0))
        .light_line_style(RGBColor(235, 235, 235))
        .x_labels(X_LABELS)
        .y_labels(Y_LABELS)
        .y_label_formatter(&|v| tick_label(*v))
        .draw()
        .map_err(chart_error)?;

    let mut legend = Vec::new();
    for shading in &panel.shading {
        let shade = shading.color.mix(0.22);
        chart
            .draw_series(
                spans_on_screen(&shading.spans, &x_range, columns.end - columns.start)
                    .into_iter()
                    .map(|(start, end)| Rectangle::new([(start, y_range.start), (end, y_range.end)], shade.filled())),
            )
            .map_err(chart_error)?;
        if !shading.spans.is_empty() {
            legend.push(LegendEntry { label: &shading.label, color: shade, filled: true });
        }
    }

    for (line, points) in lines {
        // Half again as many points as pixel columns draw an envelope (a
        // lowest and a highest per column): one device pixel wide it looks
        // the same, and a canvas strokes a dense zigzag ten times faster
        // than a wider line.
        let width = if 2 * points.len() >= 3 * width_px { 1 } else { style.px(1.5) };
        let stroke = line.color.stroke_width(width);
        if line.dashed && points.len() > width_px / 4 {
            // Dense: dashes along the path would be thousands of strokes
            // up and down the envelope; dashes along the time axis show the
            // line beneath as well, in a few dozen.
            let period = (x_range.end - x_range.start) * f64::from(style.px(10.0)) / width_px.max(1) as f64;
            for piece in dashes_in_time(&points, x_range.start, period) {
                chart.draw_series(LineSeries::new(piece, stroke)).map_err(chart_error)?;
            }
        } else if line.dashed {
            chart.draw_series(DashedLineSeries::new(points, style.px(6.0), style.px(4.0), stroke)).map_err(chart_error)?;
        } else {
            chart.draw_series(LineSeries::new(points, stroke)).map_err(chart_error)?;
        }
        legend.push(LegendEntry { label: &line.label, color: line.color.to_rgba(), filled: false });
    }
    draw_legend(&chart.plotting_area().strip_coord_spec(), &legend, style)?;
    Ok(frame)
}

/// The runs of `points` (in time order) that fall in the first 60 % of each
/// `period` of time from `start`: a dashed line whose dashes follow the
/// time axis.
fn dashes_in_time(points: &[(f64, f64)], start: f64, period: f64) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for &point in points {
        let phase = ((point.0 - start) / period).rem_euclid(1.0);
        let on = period > 0.0 && phase < 0.6;
        match (on, open) {
            (true, true) => pieces.last_mut().into_iter().for_each(|piece| piece.push(point)),
            (true, false) => pieces.push(vec![point]),
            _ => {}
        }
        open = on;
    }
    pieces
}

/// One row of a legend: a short line, or a filled box, and its text.
pub(crate) struct LegendEntry<'a> {
    pub label: &'a str,
    pub color: RGBAColor,
    /// A box (a shaded span) rather than a line.
    pub filled: bool,
}

/// The legend, top right of `area` (a chart's plotting area), on a light
/// box. Text is measured by the backend itself, so this draws the same in a
/// worker's offscreen canvas (which has no document to measure text with)
/// as in SVG.
pub(crate) fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[LegendEntry], style: &ChartStyle) -> Result<()> {
    if entries.is_empty() {
        return Ok(());
    }
    let font = style
        .font(11.0)
        .into_font()
        .color(&BLACK)
        .pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Left, plotters::style::text_anchor::VPos::Center));
    let text_width = entries.iter().map(|e| area.estimate_text_size(e.label, &font).map_or(0, |size| size.0)).max().unwrap_or(0) as i32;
    let (pad, row, sample, gap) = (style.px(6.0) as i32, style.px(15.0) as i32, style.px(18.0) as i32, style.px(5.0) as i32);
    let (area_width, _) = area.dim_in_pixel();
    let box_width = 2 * pad + sample + gap + text_width;
    let left = area_width as i32 - box_width - style.px(8.0) as i32;
    let top = style.px(8.0) as i32;
    let bottom = top + 2 * pad + row * entries.len() as i32 - (row - style.px(11.0) as i32);
    area.draw(&Rectangle::new([(left, top), (left + box_width, bottom)], WHITE.mix(0.85).filled())).map_err(chart_error)?;
    area.draw(&Rectangle::new([(left, top), (left + box_width, bottom)], RGBColor(180, 180, 180).stroke_width(1))).map_err(chart_error)?;
    for (i, entry) in entries.iter().enumerate() {
        let y = top + pad + style.px(5.5) as i32 + row * i as i32;
        let x = left + pad;
        if entry.filled {
            let half = style.px(5.0) as i32;
            area.draw(&Rectangle::new([(x, y - half), (x + sample, y + half)], entry.color.filled())).map_err(chart_error)?;
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + sample, y)], entry.color.stroke_width(style.px(1.5)))).map_err(chart_error)?;
        }
        area.draw(&Text::new(entry.label, (x + sample + gap, y), font.clone())).map_err(chart_error)?;
    }
    Ok(())
}

/// Draws panels stacked top to bottom, after clearing the area to white;
/// returns where each panel's plotting area lies.
pub fn draw_stacked<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panels: &[Panel], style: &ChartStyle) -> Result<Vec<PanelFrame>> {
    area.fill(&WHITE).map_err(chart_error)?;
    if panels.is_empty() {
        return Ok(Vec::new());
    }
    let parts = area.split_evenly((panels.len(), 1));
    let prepared: Vec<Prepared> = parts.iter().zip(panels).map(|(part, panel)| Prepared::new(part, panel, style)).collect();
    // One label area and right margin for the stack, so that its time axes line up.
    let widest = |margin: &dyn Fn(&DrawingArea<DB, Shift>, &Prepared) -> u32| {
        parts.iter().zip(&prepared).map(|(part, p)| margin(part, p)).max().unwrap_or(0)
    };
    let margins = (widest(&|part, p| p.value_label_area(part, style)), widest(&|part, p| p.right_margin(part, style)));
    parts.iter().zip(panels).zip(prepared).map(|((part, panel), prepared)| draw_prepared(part, panel, prepared, margins, style)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A panel of one line from 0 to `high` over ten seconds.
    fn ramp(high: f64) -> Panel {
        ramp_over(high, 10.0)
    }

    /// A panel of one line from 0 to `high` over `seconds`.
    fn ramp_over(high: f64, seconds: f64) -> Panel {
        let points = (0..=100).map(|i| (i as f64 * seconds / 100.0, high * i as f64 / 100.0)).collect();
        Panel {
            title: format!("up to {high}"),
            quantity: String::new(),
            y_label: "angle (°)".to_string(),
            unit: "°".to_string(),
            lines: vec![Line::from_points("ramp", AXIS_COLORS[0], points)],
            shading: Vec::new(),
            y_range: None,
            x_range: None,
        }
    }

    fn frames_of(panels: &[Panel]) -> Vec<PanelFrame> {
        let mut svg = String::new();
        let area = SVGBackend::with_string(&mut svg, (800, 600)).into_drawing_area();
        draw_stacked(&area, panels, &ChartStyle::default()).unwrap()
    }

    #[test]
    fn long_labels_widen_their_margins_and_a_stack_keeps_its_time_axes_in_line() {
        let usual = frames_of(&[ramp(1.0)])[0];
        let long = frames_of(&[ramp(-23_000.0)])[0];
        // "-20000.0" beside the axis' name needs more than the usual 58 px.
        assert!(long.left > usual.left, "{} against {}", long.left, usual.left);
        let stacked = frames_of(&[ramp(1.0), ramp(-23_000.0), ramp(100.0)]);
        assert!(stacked.iter().all(|frame| frame.left == long.left), "{stacked:?}");
        assert!(stacked.iter().all(|frame| frame.right == long.right));
        // A last time label of "10000.0" on the right edge needs more than the usual margin there.
        let later = frames_of(&[ramp_over(1.0, 9_999.75)])[0];
        assert!(later.right < usual.right, "{} against {}", later.right, usual.right);
        let stacked = frames_of(&[ramp(1.0), ramp_over(1.0, 9_999.75)]);
        assert!(stacked.iter().all(|frame| frame.right == later.right), "{stacked:?}");
    }

    #[test]
    fn a_tick_just_below_zero_reads_zero() {
        // -0.2 + 0.2 in floating point: what a tick at zero can be computed as.
        assert_eq!(tick_label(-1.1e-17), "0.0");
        assert_eq!(tick_label(-0.0), "0.0");
        assert_eq!(tick_label(-0.2), "-0.2");
        assert_eq!(tick_label(-10.0), "-10.0");
        assert_eq!(tick_label(0.25), "0.25");
    }

    #[test]
    fn decimation_keeps_extremes_in_order() {
        let points: Vec<(f64, f64)> = (0..10_000).map(|i| (i as f64, if i == 4321 { 99.0 } else { (i % 7) as f64 })).collect();
        let kept = decimate(&points, 200);
        assert!(kept.len() <= 200);
        assert!(kept.contains(&(4321.0, 99.0)));
        assert!(kept.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(decimate(&points[..100], 200).len(), 100);
        // Reading the points as they come keeps the same ones.
        assert_eq!(decimate_stream(points.iter().copied(), points.len(), 200), kept);
    }

    #[test]
    fn dashes_in_time_keep_the_points_of_each_dash() {
        let points: Vec<(f64, f64)> = (0..100).map(|i| (i as f64 * 0.1 + 0.05, i as f64)).collect();
        let pieces = dashes_in_time(&points, 0.0, 1.0);
        assert_eq!(pieces.len(), 10);
        for (k, piece) in pieces.iter().enumerate() {
            // Times k.0 to k.5: the first 60 % of each second.
            assert_eq!(piece.iter().map(|p| p.1 as usize).collect::<Vec<_>>(), (10 * k..10 * k + 6).collect::<Vec<_>>());
        }
    }

    #[test]
    fn spans_cover_runs_of_flags() {
        let time = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(spans(&time, [false, true, true, false, true, true]), vec![(1.0, 2.0), (4.0, 5.0)]);
        assert!(spans(&time, [false; 6]).is_empty());
    }

    #[test]
    fn spans_are_drawn_a_column_at_most_and_none_is_lost() {
        // 0..10 s across 10 columns: one column a second.
        let range = 0.0..10.0;
        let spans = [(0.1, 0.2), (0.3, 0.4), (5.0, 5.0), (8.5, 20.0), (-3.0, -1.0), (11.0, 12.0)];
        assert_eq!(spans_on_screen(&spans, &range, 10), vec![(0.0, 1.0), (5.0, 6.0), (8.0, 10.0)]);
        // Ten thousand short spans: at most one rectangle a column, each
        // span inside one of them.
        let many: Vec<TimeRange> = (0..10_000).map(|i| (i as f64 * 1e-3, i as f64 * 1e-3 + 2e-4)).collect();
        let shown = spans_on_screen(&many, &range, 10);
        assert!(shown.len() <= 10, "{shown:?}");
        assert!(many.iter().all(|&(start, end)| shown.iter().any(|&(a, b)| a <= start && end <= b)));
    }
}
