//! The overlapping Allan deviation: the standard measure of an inertial
//! sensor's noise against averaging time, from a capture at rest.
//!
//! For a rate series `y_k` sampled every `τ0` s, the phase is its running
//! integral `x_0 = 0`, `x_{k+1} = x_k + y_k τ0`. At averaging time `τ = mτ0`
//! (m samples) the overlapping Allan variance is
//! `σ²(τ) = Σ_k (x_{k+2m} − 2x_{k+m} + x_k)² / (2 τ² (N + 1 − 2m))`, the sum
//! over every `k` from 0 to `N − 2m` (N samples, N + 1 phase points), and
//! `σ` is its square root, in the rate's unit. White noise falls as
//! `τ^{-1/2}` (the angle random walk, read at τ = 1 s), a bias that wanders
//! flattens the curve (its minimum is the bias instability), a rate random
//! walk rises as `τ^{1/2}`. `τ0` is the median sample interval.

use std::fmt::Write;

use crate::capture::Capture;
use crate::error::{Error, Result};
use crate::sensor::SensorModel;

/// The deviation at one averaging time, for the six sensor axes.
#[derive(Debug, Clone, PartialEq)]
pub struct AllanPoint {
    /// Averaging time, in s.
    pub tau_s: f64,
    /// Averaging time, in samples.
    pub samples: usize,
    /// Gyroscope x, y, z in °/s, then accelerometer x, y, z in g (the chips' own axes).
    pub deviation: [f64; 6],
    /// Number of terms in the sum.
    pub terms: usize,
}

/// The overlapping Allan deviation of `rates` (any unit) at `m` samples of
/// `tau0_s` s; `None` when the series is too short for it (`2m > N`).
pub fn overlapping_deviation(rates: &[f64], tau0_s: f64, m: usize) -> Option<f64> {
    let n = rates.len();
    if m == 0 || 2 * m > n {
        return None;
    }
    let mut phase = Vec::with_capacity(n + 1);
    let mut x = 0.0;
    phase.push(x);
    for y in rates {
        x += y * tau0_s;
        phase.push(x);
    }
    let terms = n + 1 - 2 * m;
    let sum: f64 = (0..terms).map(|k| (phase[k + 2 * m] - 2.0 * phase[k + m] + phase[k]).powi(2)).sum();
    let tau = m as f64 * tau0_s;
    Some((sum / (2.0 * tau * tau * terms as f64)).sqrt())
}

/// The deviation of every axis at m = 1, 2, 4, … samples, up to (N − 1)/2.
pub fn allan_deviation(capture: &Capture, model: &SensorModel) -> Result<Vec<AllanPoint>> {
    model.validate()?;
    let timing = capture.timing();
    let tau0_s = timing.interval_median_ms / 1000.0;
    let n = capture.len();
    if tau0_s.is_nan() || tau0_s <= 0.0 || n < 3 {
        return Err(Error::Analysis(format!(
            "{}: an Allan deviation needs at least 3 samples with a sample interval; this capture has {n}",
            capture.name
        )));
    }
    let axes: Vec<Vec<f64>> = (0..6)
        .map(|axis| {
            capture
                .samples
                .iter()
                .map(|s| {
                    if axis < 3 {
                        s.gyroscope[axis] / model.gyroscope_lsb_per_deg_s
                    } else {
                        s.accelerometer[axis - 3] / model.accelerometer_lsb_per_g
                    }
                })
                .collect()
        })
        .collect();
    let mut points = Vec::new();
    let mut m = 1;
    while m <= (n - 1) / 2 {
        let mut deviation = [0.0; 6];
        for (slot, values) in deviation.iter_mut().zip(&axes) {
            *slot = overlapping_deviation(values, tau0_s, m).unwrap_or(f64::NAN);
        }
        points.push(AllanPoint { tau_s: m as f64 * tau0_s, samples: m, deviation, terms: n + 1 - 2 * m });
        m *= 2;
    }
    Ok(points)
}

/// The deviations as CSV: `tau_s,gx_deg_s,gy_deg_s,gz_deg_s,ax_g,ay_g,az_g`.
pub fn allan_csv(points: &[AllanPoint]) -> String {
    let mut text = String::from("tau_s,gx_deg_s,gy_deg_s,gz_deg_s,ax_g,ay_g,az_g\n");
    for p in points {
        let _ = write!(text, "{}", p.tau_s);
        for d in p.deviation {
            let _ = write!(text, ",{d}");
        }
        text.push('\n');
    }
    text
}

/// What the curve says of one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseFigures {
    /// The deviation at τ = 1 s on the τ^{-1/2} line through the shortest τ:
    /// angle random walk (°/√s, as °/s·√s) for the gyroscope, velocity
    /// random walk (g·√s) for the accelerometer.
    pub random_walk: f64,
    /// The curve's minimum: bias instability, in the rate's unit.
    pub bias_instability: f64,
    /// Where the minimum is, in s.
    pub bias_instability_tau_s: f64,
}

/// Random walk and bias instability of axis `axis` (0–2 gyroscope, 3–5 accelerometer).
pub fn noise_figures(points: &[AllanPoint], axis: usize) -> Option<NoiseFigures> {
    let first = points.first()?;
    // White noise: σ(τ) = N/√τ, so N = σ(τ0)·√τ0 from the shortest τ.
    let random_walk = first.deviation[axis] * first.tau_s.sqrt();
    let minimum = points.iter().filter(|p| p.deviation[axis].is_finite()).min_by(|a, b| a.deviation[axis].total_cmp(&b.deviation[axis]))?;
    Some(NoiseFigures { random_walk, bias_instability: minimum.deviation[axis], bias_instability_tau_s: minimum.tau_s })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_noise_falls_as_one_over_root_tau() {
        // A deterministic white-ish sequence: the deviation at 4× the time is about half.
        let mut state: u64 = 12345;
        let rates: Vec<f64> = (0..20000)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
            })
            .collect();
        let a = overlapping_deviation(&rates, 0.01, 4).unwrap();
        let b = overlapping_deviation(&rates, 0.01, 16).unwrap();
        assert!((b / a - 0.5).abs() < 0.05, "{}", b / a);
        // A constant rate has no deviation at all.
        assert!(overlapping_deviation(&[3.0; 100], 0.01, 8).unwrap() < 1e-12);
        assert_eq!(overlapping_deviation(&[1.0; 10], 0.01, 6), None);
    }
}
