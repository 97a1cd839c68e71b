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

/// Sums over a sliding window of a vector series, for O(1) window means
/// and variances without storing a running sum per sample. They are
/// recomputed from the samples once per window length, so rounding cannot
/// build up over a long capture; the cost stays O(n).
struct SlidingSums<'a> {
    values: &'a [Vector3<f64>],
    length: usize,
    sum: Vector3<f64>,
    sum_of_squares: Vector3<f64>,
}

impl<'a> SlidingSums<'a> {
    fn new(values: &'a [Vector3<f64>], length: usize) -> Self {
        let mut sums = SlidingSums { values, length, sum: Vector3::zeros(), sum_of_squares: Vector3::zeros() };
        sums.recompute(0);
        sums
    }

    fn recompute(&mut self, start: usize) {
        let window = &self.values[start..start + self.length];
        self.sum = window.iter().sum();
        self.sum_of_squares = window.iter().map(|v| v.component_mul(v)).sum();
    }

    /// Moves the window from `start - 1` to `start`.
    fn advance(&mut self, start: usize) {
        if start % self.length == 0 {
            self.recompute(start);
        } else {
            let (gone, new) = (&self.values[start - 1], &self.values[start + self.length - 1]);
            self.sum += new - gone;
            self.sum_of_squares += new.component_mul(new) - gone.component_mul(gone);
        }
    }

    /// Whether every axis's standard deviation over the window is within
    /// the limit whose [`variance_limit`] is `variance_limit`: each
    /// variance (a negative one, rounding's, or NaN read as 0) compared
    /// with it, with no square root per axis and sample.
    fn within(&self, variance_limit: f64) -> bool {
        let n = self.length as f64;
        let mean = self.sum / n;
        let variance = self.sum_of_squares / n - mean.component_mul(&mean);
        // A comparison rather than `f64::max`, a library call in wasm.
        variance.iter().all(|&v| (if v > 0.0 { v } else { 0.0 }) <= variance_limit)
    }
}

/// The largest variance whose square root is within `std_limit`:
/// `√v ≤ std_limit` exactly when `v ≤ variance_limit(std_limit)`, as the
/// square root is correctly rounded and never decreases. A negative or NaN
/// limit is its own: no variance (read as at least 0) is within it.
fn variance_limit(std_limit: f64) -> f64 {
    if std_limit < 0.0 || std_limit.is_nan() {
        return std_limit;
    }
    let mut limit = std_limit * std_limit;
    while limit.sqrt() > std_limit {
        limit = neighbour(limit, false);
    }
    loop {
        let above = neighbour(limit, true);
        if !(above.is_finite() && above.sqrt() <= std_limit) {
            return limit;
        }
        limit = above;
    }
}

/// The next double above (`up`) or below a non-negative finite `value`
/// (below only when it is above 0): for non-negative doubles the order of
/// their bits is their order.
fn neighbour(value: f64, up: bool) -> f64 {
    f64::from_bits(if up { value.to_bits() + 1 } else { value.to_bits() - 1 })
}

/// The stretches of samples at rest, in order: every sample covered by a
/// sliding window whose gyroscope and accelerometer spreads are under the
/// thresholds. One pass, O(n) time and O(1) memory beyond the result.
pub fn rest_windows(series: &BodySeries, settings: &RestDetection) -> Vec<Range<usize>> {
    rest_windows_at(series, settings, crate::estimators::median_interval_s(series))
}

/// [`rest_windows`] with the series' median sample interval (s) already
/// known. The window's length comes from it, not from the duration: a gap in
/// the log must not shrink the window for the whole capture.
pub fn rest_windows_at(series: &BodySeries, settings: &RestDetection, interval_s: f64) -> Vec<Range<usize>> {
    let n = series.len();
    if n < 3 {
        return Vec::new();
    }
    let rate = 1.0 / interval_s;
    let length = ((settings.window_s * rate).round() as usize).clamp(3, n);
    let mut gyroscope = SlidingSums::new(&series.gyroscope, length);
    let mut accelerometer = SlidingSums::new(&series.accelerometer, length);
    let gyroscope_limit = variance_limit(settings.gyroscope_std_max_deg_s.to_radians());
    let accelerometer_limit = variance_limit(settings.accelerometer_std_max_g);

    // The union of the quiet windows: a quiet window that starts inside
    // (or right after) the current stretch extends it.
    let mut windows: Vec<Range<usize>> = Vec::new();
    for start in 0..=(n - length) {
        if start > 0 {
            gyroscope.advance(start);
            accelerometer.advance(start);
        }
        if gyroscope.within(gyroscope_limit) && accelerometer.within(accelerometer_limit) {
            match windows.last_mut() {
                Some(last) if start <= last.end => last.end = start + length,
                _ => windows.push(start..start + length),
            }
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

    #[test]
    fn a_variance_is_within_its_limit_exactly_when_its_square_root_is() {
        for limit in [0.0, -0.0, 0.05, 0.5f64.to_radians(), 1e-300, 3.0, 1e150, f64::MAX.sqrt(), -0.5, f64::NAN] {
            let variance = variance_limit(limit);
            let mut values = vec![limit * limit, 0.0, 1e-20, -1e-20, 0.25, f64::NAN];
            if variance >= 0.0 {
                let (below, above) = (if variance > 0.0 { neighbour(variance, false) } else { 0.0 }, neighbour(variance, true));
                assert!(variance.sqrt() <= limit && above.sqrt() > limit, "{limit}: {variance}");
                values.extend([below, variance, above]);
            }
            for v in values {
                assert_eq!((if v > 0.0 { v } else { 0.0 }) <= variance, v.max(0.0).sqrt() <= limit, "{limit}, {v}");
            }
        }
    }

    /// At rest at 30 Hz, with a shake from `shake.start` to `shake.end` and a
    /// gap of `gap_s` after sample 100.
    fn series(n: usize, shake: Range<usize>, gap_s: f64) -> BodySeries {
        let time_s = (0..n).map(|i| i as f64 / 30.0 + if i > 100 { gap_s } else { 0.0 }).collect::<Vec<f64>>().into();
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
