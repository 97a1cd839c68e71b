//! Writing captures back out in the lab's format.

use super::Capture;

/// The capture as the board prints it: ten comma-separated values a line,
/// no header, the last column as it was read (intervals stay intervals,
/// timestamps stay timestamps). Comment lines
/// are kept at the top. Integral counts are written without a decimal point.
pub fn to_lab_format(capture: &Capture) -> String {
    let mut text = String::with_capacity(capture.len() * 40);
    for comment in &capture.comments {
        text.push('#');
        text.push_str(comment);
        text.push('\n');
    }
    for sample in capture.samples.iter() {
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
            push_number(&mut text, *value);
        }
        text.push('\n');
    }
    text
}

fn push_number(text: &mut String, value: f64) {
    use std::fmt::Write;
    if value.fract() == 0.0 && value.abs() < 1e15 {
        let _ = write!(text, "{}", value as i64);
    } else {
        let _ = write!(text, "{value}");
    }
}
