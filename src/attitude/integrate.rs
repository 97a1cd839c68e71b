//! Integrating angular rates over time.

use nalgebra::{UnitQuaternion, Vector3};

/// Strapdown attitude integration with the trapezoid-average rate
/// (METHOD.md §3.4): `q_{k+1} = q_k ⊗ exp(½ ω̄ Δt)`, `ω̄ = ½(ω_k + ω_{k+1})`.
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
    let n = time_s.len().min(gyroscope.len());
    let mut attitudes = Vec::with_capacity(n);
    if n == 0 {
        return attitudes;
    }
    let mut attitude = initial;
    attitudes.push(attitude);
    for k in 1..n {
        let interval = time_s[k] - time_s[k - 1];
        let mean_rate = 0.5 * (gyroscope[k - 1] + gyroscope[k]);
        attitude *= UnitQuaternion::from_scaled_axis(mean_rate * interval);
        // Renormalise now and then so rounding cannot drift off the unit sphere.
        if k % 64 == 0 {
            attitude.renormalize();
        }
        attitudes.push(attitude);
    }
    attitudes
}

/// Per-axis trapezoid integration (the lab report's method): each axis's
/// rate integrated on its own, `θ_k = θ_{k−1} + ½(ω_k + ω_{k−1})(t_k − t_{k−1})`,
/// starting at 0.
///
/// Angles come out in the rates' unit times s (rad for rad/s, ° for °/s).
/// It is the attitude only for rotations about one fixed axis: a small-angle
/// approximation otherwise.
pub fn trapezoid_per_axis(time_s: &[f64], rates: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = time_s.len().min(rates.len());
    let mut angles = Vec::with_capacity(n);
    let mut angle = Vector3::zeros();
    for k in 0..n {
        if k > 0 {
            angle += 0.5 * (rates[k] + rates[k - 1]) * (time_s[k] - time_s[k - 1]);
        }
        angles.push(angle);
    }
    angles
}
