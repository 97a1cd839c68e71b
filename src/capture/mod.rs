//! Raw captures in the lab's format: `ax,ay,az,mx,my,mz,gx,gy,gz,dt`.
//!
//! A [`Capture`] holds the raw sensor counts exactly as the board printed
//! them, the time of each sample in seconds, and where each sample came from
//! in the file, so that later errors can still name a line.

mod comments;
mod lines;
pub(crate) mod parse;
mod reader;
mod samples;
mod time;
mod write;

pub use comments::Comments;
pub use lines::LineNumbers;
pub(crate) use parse::check_line_length;
pub use parse::{parse, ParseOptions, MAX_WARNINGS_KEPT};
pub use reader::CaptureReader;
pub(crate) use reader::{check_bytes, reserve_told_size, too_big};
pub use samples::Samples;
pub use time::{Gap, TimeColumn, TimingDiagnostics, MAX_GAPS_KEPT, MAX_GAP_FACTOR, MAX_INTERVAL_S, MIN_GAP_S};
pub(crate) use write::estimated_text_bytes;
pub use write::{lab_format_bytes, to_lab_format, write_lab_format};

use nalgebra::Vector3;

/// The ten fields of one line, in file order.
pub const FIELD_NAMES: [&str; 10] = ["ax", "ay", "az", "mx", "my", "mz", "gx", "gy", "gz", "dt"];

/// One line of a capture, in raw sensor counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawSample {
    /// Accelerometer counts (ADXL345 axes as mounted), 256 LSB/g by default.
    pub accelerometer: Vector3<f64>,
    /// Magnetometer counts (HMC5883L axes as mounted), 1090 LSB/gauss by default.
    pub magnetometer: Vector3<f64>,
    /// Gyroscope counts (ITG-3200 axes, the body frame), 14.375 LSB per °/s by default.
    pub gyroscope: Vector3<f64>,
    /// The time column as written: ms since the previous sample, or a timestamp in ms.
    pub time_value: f64,
}

impl RawSample {
    /// Its nine counts in the file's order: `ax, ay, az, mx, my, mz, gx, gy, gz`.
    pub fn channels(&self) -> [f64; 9] {
        let (a, m, g) = (self.accelerometer, self.magnetometer, self.gyroscope);
        [a.x, a.y, a.z, m.x, m.y, m.z, g.x, g.y, g.z]
    }
}

/// A parsed capture.
#[derive(Debug, Clone, PartialEq)]
pub struct Capture {
    /// The name the capture was loaded under (usually its file name).
    pub name: String,
    /// The samples in file order (see [`Samples`] for how they are kept).
    pub samples: Samples,
    /// Time of each sample in s: the running sum of the intervals, or the
    /// timestamp; it never steps back (a step back is read as one median interval).
    /// Shared with the series and analyses made from the capture.
    pub time_s: crate::Shared<f64>,
    /// How the time column was read.
    pub time_column: TimeColumn,
    /// The 1-based file line of each sample.
    pub lines: LineNumbers,
    /// The header row, when the file had one.
    pub header: Option<Vec<String>>,
    /// Comment lines (starting with `#`), without the `#`, in file order.
    pub comments: Comments,
    /// What was read but looked wrong and was handled, by line: the first
    /// [`MAX_WARNINGS_KEPT`](parse::MAX_WARNINGS_KEPT) found.
    pub warnings: Vec<Warning>,
    /// How many more warnings there were, not kept.
    pub warnings_not_kept: usize,
}

/// Something in a capture that was handled rather than refused: a
/// magnetometer overflow, a break in time. Each names its line.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The 1-based file line.
    pub line: u64,
    /// What was found and what was done about it.
    pub message: String,
}

/// What each chip can output, in counts: a value outside is not a reading.
pub mod limits {
    /// ADXL345 at full resolution: 13 bits at ±16 g, ±4096 counts.
    pub const ACCELEROMETER: f64 = 4096.0;
    /// HMC5883L: −2048 to 2047 counts per axis.
    pub const MAGNETOMETER_MIN: f64 = -2048.0;
    /// HMC5883L: −2048 to 2047 counts per axis.
    pub const MAGNETOMETER_MAX: f64 = 2047.0;
    /// HMC5883L's overflow marker: the axis saturated.
    pub const MAGNETOMETER_OVERFLOW: f64 = -4096.0;
    /// ITG-3200: 16-bit signed.
    pub const GYROSCOPE_MIN: f64 = -32768.0;
    /// ITG-3200: 16-bit signed.
    pub const GYROSCOPE_MAX: f64 = 32767.0;
}

impl Capture {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// The memory its samples and their times, their line numbers and its
    /// comments hold, in bytes (what a page counts against its room for
    /// captures).
    pub fn held_bytes(&self) -> usize {
        self.samples.held_bytes_with_times() + self.lines.held_bytes() + self.comments.held_bytes()
    }

    /// Whether the capture has no samples (never true for a parsed capture).
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Duration from the first to the last sample, in s.
    pub fn duration_s(&self) -> f64 {
        match (self.time_s.first(), self.time_s.last()) {
            (Some(first), Some(last)) => last - first,
            _ => 0.0,
        }
    }

    /// The warnings as `name: line N: message`, at most `limit` of them, then
    /// one line saying how many more there are.
    pub fn warning_lines(&self, limit: usize) -> Vec<String> {
        let mut lines: Vec<String> =
            self.warnings.iter().take(limit).map(|w| format!("{}: line {}: {}", self.name, w.line, w.message)).collect();
        let more = self.warnings.len().saturating_sub(limit) + self.warnings_not_kept;
        if more > 0 {
            lines.push(format!("{}: {more} more warnings like these", self.name));
        }
        lines
    }

    /// Sampling diagnostics: rate, interval statistics and gaps.
    pub fn timing(&self) -> TimingDiagnostics {
        TimingDiagnostics::from_times(&self.time_s, &self.lines)
    }
}
