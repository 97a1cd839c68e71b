//! Integrating angular rates over a whole series: batch forms of the
//! [`Strapdown`] and [`Trapezoid`] estimators, for callers that have only
//! times and rates.

use nalgebra::{UnitQuaternion, Vector3};

use crate::estimators::{Estimator, Sample, Strapdown, Trapezoid};

fn rate_samples<'a>(time_s: &'a [f64], rates: &'a [Vector3<f64>]) -> impl Iterator<Item = Sample> + 'a {
    let n = time_s.len().min(rates.len());
    (0..n).map(move |k| Sample {
        gyroscope: rates[k],
        accelerometer: Vector3::zeros(),
        magnetometer: Vector3::zeros(),
        interval_s: if k == 0 { 0.0 } else { time_s[k] - time_s[k - 1] },
    })
}

/// Strapdown attitude integration with the trapezoid-average rate
/// (README, "The methods"): `q_{k+1} = q_k ⊗ exp(½ ω̄ Δt)`, `ω̄ = ½(ω_k + ω_{k+1})`.
///
/// `time_s` in s, `gyroscope` in rad/s (body frame), `initial` the attitude
/// body → reference at the first sample. Exact for a constant rate about a
/// fixed axis, and right for any motion as Δt → 0.
///
/// ```
/// use approx::assert_relative_eq;
/// use attitude_lab::attitude::strapdown;
/// use nalgebra::{UnitQuaternion, Vector3};
/// let time: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
/// let rate = vec![Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2); time.len()];
/// let attitude = strapdown(UnitQuaternion::identity(), &time, &rate);
/// assert_relative_eq!(attitude[100].angle(), std::f64::consts::FRAC_PI_2, epsilon = 1e-12);
/// ```
pub fn strapdown(initial: UnitQuaternion<f64>, time_s: &[f64], gyroscope: &[Vector3<f64>]) -> Vec<UnitQuaternion<f64>> {
    let mut estimator = Strapdown::new(initial);
    rate_samples(time_s, gyroscope)
        .map(|sample| {
            estimator.update(&sample);
            estimator.attitude()
        })
        .collect()
}

/// Per-axis trapezoid integration (the lab report's method): each axis's
/// rate integrated on its own, `θ_k = θ_{k−1} + ½(ω_k + ω_{k−1})(t_k − t_{k−1})`,
/// starting at 0.
///
/// Angles come out in the rates' unit times s (rad for rad/s, ° for °/s).
/// It is the attitude only for rotations about one fixed axis: a small-angle
/// approximation otherwise.
pub fn trapezoid_per_axis(time_s: &[f64], rates: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let mut estimator = Trapezoid::default();
    rate_samples(time_s, rates)
        .map(|sample| {
            estimator.update(&sample);
            estimator.angles().unwrap_or_else(Vector3::zeros)
        })
        .collect()
}
