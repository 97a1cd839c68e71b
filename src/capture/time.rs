//! The time column: intervals or timestamps, and sampling diagnostics.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};

/// How the last column of a capture is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeColumn {
    /// Milliseconds since the previous sample (the lab's files); time is the running sum.
    Interval,
    /// Milliseconds since some fixed start; time is the value itself.
    Timestamp,
}

impl TimeColumn {
    /// Guesses the kind from the values: a column that grows at most steps
    /// and falls at almost none is a timestamp; anything else is intervals.
    ///
    /// Intervals jitter (32, 33, 32, …: they fall at a third or more of the
    /// steps) or repeat (33, 33, …: they never grow), so they fail one of the
    /// two tests. A timestamp column passes both even with a few steps back
    /// (a glitch, reported when the times are read) and many repeats (a
    /// millisecond clock read twice).
    pub fn detect(values: impl IntoIterator<Item = f64>) -> TimeColumn {
        let mut values = values.into_iter();
        let Some(mut previous) = values.next() else { return TimeColumn::Interval };
        let (mut increasing, mut decreasing, mut steps) = (0usize, 0usize, 0usize);
        for value in values {
            if value > previous {
                increasing += 1;
            } else if value < previous {
                decreasing += 1;
            }
            steps += 1;
            previous = value;
        }
        if steps < 2 {
            return TimeColumn::Interval;
        }
        let steps = steps as f64;
        if increasing as f64 >= 0.6 * steps && (decreasing as f64) <= (0.01 * steps).max(1.0) {
            TimeColumn::Timestamp
        } else {
            TimeColumn::Interval
        }
    }

    /// A short lower-case name: `interval` or `timestamp`.
    pub fn name(self) -> &'static str {
        match self {
            TimeColumn::Interval => "interval",
            TimeColumn::Timestamp => "timestamp",
        }
    }
}

impl fmt::Display for TimeColumn {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TimeColumn::Interval => "interval (ms since the previous sample)",
            TimeColumn::Timestamp => "timestamp (ms)",
        })
    }
}

impl FromStr for TimeColumn {
    type Err = Error;
    fn from_str(text: &str) -> Result<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "interval" | "dt" => Ok(TimeColumn::Interval),
            "timestamp" | "time" => Ok(TimeColumn::Timestamp),
            other => Err(Error::setting("time column", format!("expected `interval` or `timestamp`, found `{other}`"))),
        }
    }
}

/// Intervals longer than this many median intervals are breaks in the log
/// (see the parser), not time with the board unobserved.
pub const MAX_GAP_FACTOR: f64 = 100.0;

/// ... and longer than this, in s: a slow log's pause is not a break.
pub const MIN_GAP_S: f64 = 1.0;

/// An interval longer than this, in s, is a break whatever the median (a
/// capture too short to have a trustworthy median must not pass a value
/// like 10^60 ms on to the estimators).
pub const MAX_INTERVAL_S: f64 = 3600.0;

/// An interval longer than three median intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Index of the sample that ends the gap.
    pub index: usize,
    /// The file line of that sample.
    pub line: u64,
    /// The interval in ms.
    pub interval_ms: f64,
}

/// Sampling statistics of a capture.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingDiagnostics {
    /// Number of samples.
    pub samples: usize,
    /// Duration from the first to the last sample, in s.
    pub duration_s: f64,
    /// Mean sample rate in Hz: intervals per second of duration (0 when undefined).
    pub mean_rate_hz: f64,
    /// Shortest interval between consecutive samples, in ms.
    pub interval_min_ms: f64,
    /// Median interval, in ms.
    pub interval_median_ms: f64,
    /// Longest interval, in ms.
    pub interval_max_ms: f64,
    /// Intervals longer than three median intervals: the first
    /// [`MAX_GAPS_KEPT`], in order.
    pub gaps: Vec<Gap>,
    /// How many such intervals there are in all.
    pub gap_count: usize,
}

/// The most gaps [`TimingDiagnostics`] keeps (each 24 bytes): up to half a
/// capture's intervals can be gaps, and a page keeps each capture's
/// diagnostics (a bursty log of 35 million rows would have kept 400 MB).
pub const MAX_GAPS_KEPT: usize = 1000;

impl TimingDiagnostics {
    /// Computes the statistics from sample times in s and their file lines.
    pub fn from_times(time_s: &[f64], lines: &super::LineNumbers) -> TimingDiagnostics {
        // In ms, rounded to the nanosecond so that whole-ms intervals read back
        // whole (ties to even: one instruction in wasm, a library call otherwise).
        let intervals: Vec<f64> = time_s.windows(2).map(|w| ((w[1] - w[0]) * 1e9).round_ties_even() / 1e6).collect();
        let duration_s = match (time_s.first(), time_s.last()) {
            (Some(first), Some(last)) => last - first,
            _ => 0.0,
        };
        if intervals.is_empty() {
            return TimingDiagnostics {
                samples: time_s.len(),
                duration_s,
                mean_rate_hz: 0.0,
                interval_min_ms: 0.0,
                interval_median_ms: 0.0,
                interval_max_ms: 0.0,
                gaps: Vec::new(),
                gap_count: 0,
            };
        }
        let median = crate::stats::median(&intervals);
        let (interval_min_ms, interval_max_ms) = crate::stats::min_max(&intervals);
        let (mut gaps, mut gap_count) = (Vec::new(), 0);
        for (i, &interval_ms) in intervals.iter().enumerate().filter(|(_, &interval)| interval > 3.0 * median) {
            gap_count += 1;
            if gaps.len() < MAX_GAPS_KEPT {
                gaps.push(Gap { index: i + 1, line: lines.get(i + 1).unwrap_or(0), interval_ms });
            }
        }
        TimingDiagnostics {
            samples: time_s.len(),
            duration_s,
            mean_rate_hz: if duration_s > 0.0 { intervals.len() as f64 / duration_s } else { 0.0 },
            interval_min_ms,
            interval_median_ms: median,
            interval_max_ms,
            gaps,
            gap_count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jittery_intervals_are_intervals() {
        assert_eq!(TimeColumn::detect([5.0, 33.0, 32.0, 34.0, 33.0]), TimeColumn::Interval);
    }

    #[test]
    fn constant_intervals_are_intervals() {
        assert_eq!(TimeColumn::detect([33.0; 10]), TimeColumn::Interval);
    }

    #[test]
    fn increasing_values_are_timestamps() {
        assert_eq!(TimeColumn::detect([1000.0, 1033.0, 1066.0, 1099.0]), TimeColumn::Timestamp);
    }

    #[test]
    fn gaps_are_intervals_over_three_medians() {
        let times = [0.0, 0.033, 0.066, 0.300, 0.333];
        let diagnostics = TimingDiagnostics::from_times(&times, &(1..=5).collect());
        assert_eq!(diagnostics.gaps.len(), 1);
        assert_eq!(diagnostics.gaps[0].line, 4);
        approx::assert_relative_eq!(diagnostics.gaps[0].interval_ms, 234.0, epsilon = 1e-9);
        approx::assert_relative_eq!(diagnostics.mean_rate_hz, 4.0 / 0.333, epsilon = 1e-9);
        approx::assert_relative_eq!(diagnostics.interval_median_ms, 33.0, epsilon = 1e-9);
    }
}
