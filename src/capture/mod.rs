//! Raw captures in the lab's format: `ax,ay,az,mx,my,mz,gx,gy,gz,dt`.
//!
//! A [`Capture`] holds the raw sensor counts exactly as the board printed
//! them, the time of each sample in seconds, and where each sample came from
//! in the file, so that later errors can still name a line.

pub(crate) mod parse;
mod time;
mod write;

pub use parse::{parse, ParseOptions};
pub use time::{Gap, TimeColumn, TimingDiagnostics};
pub use write::to_lab_format;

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

/// A parsed capture.
#[derive(Debug, Clone, PartialEq)]
pub struct Capture {
    /// The name the capture was loaded under (usually its file name).
    pub name: String,
    /// The samples in file order.
    pub samples: Vec<RawSample>,
    /// Time of each sample in s: the running sum of the intervals, or the timestamp.
    pub time_s: Vec<f64>,
    /// How the time column was read.
    pub time_column: TimeColumn,
    /// The 1-based file line of each sample.
    pub lines: Vec<u64>,
    /// The header row, when the file had one.
    pub header: Option<Vec<String>>,
    /// Comment lines (starting with `#`), without the `#`, in file order.
    pub comments: Vec<String>,
}

impl Capture {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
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

    /// Sampling diagnostics: rate, interval statistics and gaps.
    pub fn timing(&self) -> TimingDiagnostics {
        TimingDiagnostics::from_times(&self.time_s, &self.lines)
    }
}
