//! Line framing for the board's byte stream: bytes arrive in chunks split
//! anywhere; lines come out whole. Pure and testable natively.
//!
//! Never fatal: a line that is not ten numbers, has bytes that are not text,
//! or runs past the length limit is counted and skipped, and framing goes
//! on at the next line end.

use nalgebra::Vector3;

use crate::capture::parse::{check_range, parse_number};
use crate::capture::{RawSample, FIELD_NAMES};

/// Settings of the framer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FramerSettings {
    /// Longest line kept, in bytes, line end excluded. Default 160: a lab line
    /// of ten 16-bit counts is at most 70 bytes, the sketch's header about 300,
    /// so comments get [`FramerSettings::max_comment_bytes`] instead.
    pub max_line_bytes: usize,
    /// Longest comment line kept, in bytes. Default 512.
    pub max_comment_bytes: usize,
}

impl Default for FramerSettings {
    fn default() -> Self {
        FramerSettings { max_line_bytes: 160, max_comment_bytes: 512 }
    }
}

/// One framed line.
#[derive(Debug, Clone, PartialEq)]
pub enum Frame {
    /// A sample line, with its text as received (line end removed).
    Sample {
        /// The values.
        sample: RawSample,
        /// The line's text.
        text: String,
    },
    /// A `#` comment line, without the `#`.
    Comment(String),
    /// A line that was skipped, and why.
    Invalid(String),
}

/// Running counts of what the framer saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FrameCounts {
    /// Bytes received.
    pub bytes: u64,
    /// Non-empty lines ended (samples, comments and invalid ones).
    pub lines: u64,
    /// Valid sample lines.
    pub samples: u64,
    /// Comment lines.
    pub comments: u64,
    /// Lines skipped as invalid (overlong ones included).
    pub invalid: u64,
    /// Of those, lines longer than the limit.
    pub overlong: u64,
}

/// Splits a byte stream into lines and reads each.
#[derive(Debug, Clone, Default)]
pub struct LineFramer {
    settings: FramerSettings,
    pending: Vec<u8>,
    overlong: bool,
    counts: FrameCounts,
}

impl LineFramer {
    /// A framer with the given settings.
    pub fn new(settings: FramerSettings) -> Self {
        LineFramer { settings, ..LineFramer::default() }
    }

    /// The counts so far.
    pub fn counts(&self) -> FrameCounts {
        self.counts
    }

    /// Feeds one chunk; appends every line it completes to `frames`.
    pub fn push(&mut self, chunk: &[u8], frames: &mut Vec<Frame>) {
        self.counts.bytes += chunk.len() as u64;
        let mut rest = chunk;
        while let Some(end) = rest.iter().position(|&b| b == b'\n') {
            let (head, tail) = rest.split_at(end);
            self.absorb(head);
            self.end_line(frames);
            rest = &tail[1..];
        }
        self.absorb(rest);
    }

    /// Bytes held for a line not yet ended.
    pub fn pending_bytes(&self) -> usize {
        self.pending.len()
    }

    fn limit(&self) -> usize {
        if self.pending.first() == Some(&b'#') {
            self.settings.max_comment_bytes
        } else {
            self.settings.max_line_bytes
        }
    }

    fn absorb(&mut self, bytes: &[u8]) {
        if self.overlong {
            return;
        }
        self.pending.extend_from_slice(bytes);
        // +1 leaves room for the '\r' of a CRLF line end.
        if self.pending.len() > self.limit() + 1 {
            self.overlong = true;
            self.pending.clear();
        }
    }

    fn end_line(&mut self, frames: &mut Vec<Frame>) {
        if std::mem::take(&mut self.overlong) {
            self.counts.lines += 1;
            self.counts.invalid += 1;
            self.counts.overlong += 1;
            frames.push(Frame::Invalid(format!("a line longer than {} bytes was skipped", self.settings.max_line_bytes)));
            return;
        }
        let line = std::mem::take(&mut self.pending);
        let Some(frame) = read_line(&line) else { return };
        self.counts.lines += 1;
        match &frame {
            Frame::Sample { .. } => self.counts.samples += 1,
            Frame::Comment(_) => self.counts.comments += 1,
            Frame::Invalid(_) => self.counts.invalid += 1,
        }
        frames.push(frame);
    }
}

/// Reads one line (line end removed); `None` for a blank line.
pub fn read_line(line: &[u8]) -> Option<Frame> {
    let line = line.trim_ascii();
    if line.is_empty() {
        return None;
    }
    let Ok(text) = std::str::from_utf8(line) else {
        return Some(Frame::Invalid("bytes that are not text".to_string()));
    };
    if let Some(comment) = text.strip_prefix('#') {
        return Some(Frame::Comment(comment.to_string()));
    }
    let fields: Vec<&str> = text.split(',').map(str::trim).collect();
    if fields.len() != FIELD_NAMES.len() {
        return Some(Frame::Invalid(format!("expected {} fields, found {}", FIELD_NAMES.len(), fields.len())));
    }
    let mut values = [0.0f64; 10];
    for (column, field) in fields.iter().enumerate() {
        let checked = parse_number(field.as_bytes(), false).and_then(|value| check_range(column, value, field).map(|()| value));
        match checked {
            Ok(value) => values[column] = value,
            Err(message) => return Some(Frame::Invalid(format!("column {} ({}): {message}", column + 1, FIELD_NAMES[column]))),
        }
    }
    if values[3..6].contains(&crate::capture::limits::MAGNETOMETER_OVERFLOW) {
        return Some(Frame::Invalid("the HMC5883L reported an overflow (−4096 counts): no field in this sample".to_string()));
    }
    if values[9] < 0.0 {
        return Some(Frame::Invalid(format!("column 10 (dt): a negative interval, {}", values[9])));
    }
    Some(Frame::Sample {
        sample: RawSample {
            accelerometer: Vector3::new(values[0], values[1], values[2]),
            magnetometer: Vector3::new(values[3], values[4], values[5]),
            gyroscope: Vector3::new(values[6], values[7], values[8]),
            time_value: values[9],
        },
        text: fields.join(","),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_all(chunks: &[&[u8]]) -> (Vec<Frame>, FrameCounts) {
        let mut framer = LineFramer::new(FramerSettings::default());
        let mut frames = Vec::new();
        for chunk in chunks {
            framer.push(chunk, &mut frames);
        }
        (frames, framer.counts())
    }

    #[test]
    fn a_line_split_across_chunks_comes_out_whole() {
        let (frames, counts) = frame_all(&[b"-26,-18,2", b"78,308,-8,-139,-42,39,6,5\r", b"\n"]);
        assert_eq!(counts.samples, 1);
        let Frame::Sample { sample, text } = &frames[0] else { panic!("{frames:?}") };
        assert_eq!(text, "-26,-18,278,308,-8,-139,-42,39,6,5");
        assert_eq!(sample.time_value, 5.0);
    }

    #[test]
    fn comments_garbage_and_overlong_lines_are_counted_not_fatal() {
        let long = vec![b'7'; 400];
        let (frames, counts) =
            frame_all(&[b"# attitude-lab stream v1 rate_hz=30\n\xff\xfe\x00garbage\n", &long, b"\n1,2,3\n\n1,2,3,4,5,6,7,8,9,10\n"]);
        assert_eq!(counts, FrameCounts { bytes: counts.bytes, lines: 5, samples: 1, comments: 1, invalid: 3, overlong: 1 });
        assert_eq!(frames[0], Frame::Comment(" attitude-lab stream v1 rate_hz=30".to_string()));
        assert!(matches!(frames.last(), Some(Frame::Sample { .. })));
    }

    #[test]
    fn impossible_counts_and_overflows_are_invalid_lines() {
        let (frames, counts) = frame_all(&[b"1,2147483648,3,4,5,6,7,8,9,10\n1,2,3,-4096,5,6,7,8,9,10\n1,2,3,4,5,6,7,8,9,10\n"]);
        assert_eq!((counts.samples, counts.invalid), (1, 2));
        assert!(matches!(&frames[0], Frame::Invalid(reason) if reason.contains("ADXL345")), "{:?}", frames[0]);
        assert!(matches!(&frames[1], Frame::Invalid(reason) if reason.contains("overflow")), "{:?}", frames[1]);
    }
}
