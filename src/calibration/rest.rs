//! Finding the stretches where the board lies still.

use std::ops::Range;

use nalgebra::Vector3;

use crate::sensor::BodySeries;

/// Settings for rest-window detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestDetection {
    /// Length of the sliding window, in s. Default 1.0.
    pub window_s: f64,
    /// Largest standard deviation of any gyroscope axis inside a rest window,
    /// in °/s. Default 0.5 (the ITG-3200 at rest shows about 0.06 °/s; the
    /// lab's motions reach tens of °/s).
    pub gyroscope_std_max_deg_s: f64,
    /// Largest standard deviation of any accelerometer axis inside a rest
    /// window, in g. Default 0.05 (noise at rest is 3–5 LSB ≈ 0.015 g). It
    /// catches slow turns at a nearly constant rate, which the gyroscope test
    /// alone would miss.
    pub accelerometer_std_max_g: f64,
}

impl Default for RestDetection {
    fn default() -> Self {
        RestDetection { window_s: 1.0, gyroscope_std_max_deg_s: 0.5, accelerometer_std_max_g: 0.05 }
    }
}

/// Running sums of a vector series, for O(1) window means and variances.
struct RunningSums {
    sum: Vec<Vector3<f64>>,
    sum_of_squares: Vec<Vector3<f64>>,
}

impl RunningSums {
    fn new(values: &[Vector3<f64>]) -> Self {
        let mut sum = vec![Vector3::zeros(); values.len() + 1];
        let mut sum_of_squares = vec![Vector3::zeros(); values.len() + 1];
        for (i, v) in values.iter().enumerate() {
            sum[i + 1] = sum[i] + v;
            sum_of_squares[i + 1] = sum_of_squares[i] + v.component_mul(v);
        }
        RunningSums { sum, sum_of_squares }
    }

    /// Largest per-axis population standard deviation over `range`.
    fn max_std(&self, range: Range<usize>) -> f64 {
        let n = range.len() as f64;
        let mean = (self.sum[range.end] - self.sum[range.start]) / n;
        let mean_square = (self.sum_of_squares[range.end] - self.sum_of_squares[range.start]) / n;
        (mean_square - mean.component_mul(&mean)).map(|v| v.max(0.0).sqrt()).max()
    }
}

/// The stretches of samples at rest, in order: every sample covered by a
/// sliding window whose gyroscope and accelerometer spreads are under the
/// thresholds.
pub fn rest_windows(series: &BodySeries, settings: &RestDetection) -> Vec<Range<usize>> {
    let n = series.len();
    if n < 3 {
        return Vec::new();
    }
    // The rate from the median interval: a gap in the log must not shrink
    // the window for the whole capture.
    let rate = 1.0 / crate::estimators::median_interval_s(series);
    let window = ((settings.window_s * rate).round() as usize).clamp(3, n);
    let gyroscope = RunningSums::new(&series.gyroscope);
    let accelerometer = RunningSums::new(&series.accelerometer);
    let gyroscope_limit = settings.gyroscope_std_max_deg_s.to_radians();

    // Every sample covered by a quiet window: count the windows open at
    // each sample (+1 where one starts, −1 after it ends), in O(n).
    let mut opened = vec![0i64; n + 1];
    for start in 0..=(n - window) {
        let range = start..start + window;
        if gyroscope.max_std(range.clone()) <= gyroscope_limit && accelerometer.max_std(range.clone()) <= settings.accelerometer_std_max_g {
            opened[start] += 1;
            opened[start + window] -= 1;
        }
    }
    let mut open = 0;
    let at_rest: Vec<bool> = opened[..n]
        .iter()
        .map(|delta| {
            open += delta;
            open > 0
        })
        .collect();

    let mut windows = Vec::new();
    let mut start = None;
    for (i, &flag) in at_rest.iter().chain(std::iter::once(&false)).enumerate() {
        match (flag, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                windows.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    windows
}

/// Mean of `values[range]`; zero for an empty range.
pub fn mean_over(values: &[Vector3<f64>], range: Range<usize>) -> Vector3<f64> {
    let n = range.len();
    if n == 0 {
        return Vector3::zeros();
    }
    values[range].iter().sum::<Vector3<f64>>() / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At rest at 30 Hz, with a shake from `shake.start` to `shake.end` and a
    /// gap of `gap_s` after sample 100.
    fn series(n: usize, shake: Range<usize>, gap_s: f64) -> BodySeries {
        let time_s = (0..n).map(|i| i as f64 / 30.0 + if i > 100 { gap_s } else { 0.0 }).collect();
        let gyroscope = (0..n)
            .map(|i| {
                if shake.contains(&i) {
                    Vector3::new(0.5 * (std::f64::consts::TAU * i as f64 / 60.0).sin(), 0.0, 0.0)
                } else {
                    Vector3::new(1e-4 * (i as f64 * 0.7).sin(), 0.0, 0.0)
                }
            })
            .collect();
        BodySeries { time_s, accelerometer: vec![Vector3::z(); n], magnetometer: vec![Vector3::x(); n], gyroscope }
    }

    #[test]
    fn rest_windows_skip_the_motion_and_a_gap_does_not_shrink_them() {
        // A 10-minute gap once made the window 3 samples long for the whole
        // capture, so the slow swing's turning points read as rest.
        for gap_s in [0.0, 600.0] {
            let windows = rest_windows(&series(600, 240..420, gap_s), &RestDetection::default());
            assert_eq!(windows.len(), 2, "gap {gap_s}: {windows:?}");
            assert_eq!(windows[0].start, 0);
            assert!(windows[0].end <= 250 && windows[0].end > 220, "{windows:?}");
            assert!(windows[1].start >= 410 && windows[1].start < 440, "{windows:?}");
            assert_eq!(windows[1].end, 600);
        }
    }
}
