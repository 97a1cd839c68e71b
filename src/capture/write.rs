//! Writing captures back out in the lab's format.

use super::Capture;

/// The capture as the board prints it: ten comma-separated values a line,
/// no header, the last column as it was read (intervals stay intervals,
/// timestamps stay timestamps). Comment lines
/// are kept at the top. Integral counts are written without a decimal point.
pub fn to_lab_format(capture: &Capture) -> String {
    // Past what a usize holds (a page's 4 GiB) no room is made ahead: no
    // string could hold that much there anyway.
    let mut text = String::with_capacity(usize::try_from(lab_format_bytes(capture)).unwrap_or(0));
    write_lab_format(capture, &mut text);
    text
}

/// [`to_lab_format`], written at the end of `text`.
pub fn write_lab_format(capture: &Capture, text: &mut String) {
    for comment in capture.comments.iter() {
        text.push('#');
        text.push_str(comment);
        text.push('\n');
    }
    for index in 0..capture.len() {
        write_row(capture, index, text);
    }
}

/// Row `index`.
fn write_row(capture: &Capture, index: usize, text: &mut String) {
    let sample = capture.samples.at(index);
    let values = sample
        .accelerometer
        .iter()
        .chain(sample.magnetometer.iter())
        .chain(sample.gyroscope.iter())
        .chain(std::iter::once(&sample.time_value));
    for (i, value) in values.enumerate() {
        if i > 0 {
            text.push(',');
        }
        push_number(text, *value);
    }
    text.push('\n');
}

/// Rows whose text [`estimated_text_bytes`] measures.
const MEASURED_ROWS: usize = 4096;

/// About the bytes `rows` rows of text take, and a little more: rows spread
/// evenly over them written by `write_row` and counted (timestamps gain
/// digits as they go), scaled to all of them, with a sixteenth and a
/// kilobyte to spare. A string reserved once keeps its room; one that
/// doubles when full holds its old and its new room at once, which for a
/// long file in a page is more memory than it has. In `u64`: past 4 GiB a
/// wasm32 `usize` would overflow.
pub(crate) fn estimated_text_bytes(rows: usize, mut write_row: impl FnMut(usize, &mut String)) -> u64 {
    let measured = rows.min(MEASURED_ROWS);
    let mut sampled = String::new();
    for k in 0..measured {
        write_row((k as u64 * rows as u64 / measured as u64) as usize, &mut sampled);
    }
    let all = sampled.len() as u64 * rows as u64 / measured.max(1) as u64;
    all + all / 16 + 1024
}

/// About the bytes [`to_lab_format`] writes for `capture`, and a little
/// more (see [`estimated_text_bytes`]).
pub fn lab_format_bytes(capture: &Capture) -> u64 {
    let comments = capture.comments.written_bytes() as u64;
    estimated_text_bytes(capture.len(), |index, text| write_row(capture, index, text)) + comments
}

fn push_number(text: &mut String, value: f64) {
    use std::fmt::Write;
    if value.fract() == 0.0 && value.abs() < 1e15 {
        let _ = write!(text, "{}", value as i64);
    } else {
        let _ = write!(text, "{value}");
    }
}
