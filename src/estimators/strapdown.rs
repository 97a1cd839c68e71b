//! Strapdown integration of the gyroscope: the one integration step every
//! gyroscope-based method uses.

use nalgebra::{UnitQuaternion, Vector3};

use super::{Estimator, Sample};
use crate::attitude::from_rotation_vector;

/// One strapdown step with the trapezoid-average rate:
/// `q ← q ⊗ exp(½ ω̄ Δt)`, `ω̄ = ½(ω_previous + ω)` (rates in rad/s, body
/// frame; `interval_s` in s). Exact for a constant rate about a fixed axis.
pub fn strapdown_step(
    attitude: &UnitQuaternion<f64>,
    previous_rate: &Vector3<f64>,
    rate: &Vector3<f64>,
    interval_s: f64,
) -> UnitQuaternion<f64> {
    attitude * strapdown_turn(previous_rate, rate, interval_s)
}

/// The body's turn over one [`strapdown_step`], `exp(½ ω̄ Δt)`.
pub fn strapdown_turn(previous_rate: &Vector3<f64>, rate: &Vector3<f64>, interval_s: f64) -> UnitQuaternion<f64> {
    let mean_rate = 0.5 * (previous_rate + rate);
    from_rotation_vector(&(mean_rate * interval_s))
}

/// Strapdown integration from the identity (the board's attitude at the
/// first sample defines the reference frame). No settings: the preset has
/// already removed the gyroscope bias it measured at rest.
#[derive(Debug, Clone)]
pub struct Strapdown {
    attitude: UnitQuaternion<f64>,
    previous_rate: Option<Vector3<f64>>,
    steps: u64,
}

impl Strapdown {
    /// Starts at `initial` (body → reference).
    pub fn new(initial: UnitQuaternion<f64>) -> Self {
        Strapdown { attitude: initial, previous_rate: None, steps: 0 }
    }
}

impl Estimator for Strapdown {
    fn update(&mut self, sample: &Sample) {
        if let Some(previous) = self.previous_rate {
            self.attitude = strapdown_step(&self.attitude, &previous, &sample.gyroscope, sample.interval_s);
            self.steps += 1;
            // Renormalise now and then so rounding cannot drift off the unit sphere.
            if self.steps % 64 == 0 {
                self.attitude.renormalize();
            }
        }
        self.previous_rate = Some(sample.gyroscope);
    }

    fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn a_constant_rate_about_a_fixed_axis_is_integrated_exactly() {
        let rate = Vector3::new(0.3, -0.2, 0.9);
        let mut strapdown = Strapdown::new(UnitQuaternion::identity());
        for k in 0..=1000 {
            let interval_s = if k == 0 { 0.0 } else { 0.01 };
            strapdown.update(&Sample { gyroscope: rate, accelerometer: Vector3::z(), magnetometer: Vector3::x(), interval_s });
        }
        let expected = UnitQuaternion::from_scaled_axis(rate * 10.0);
        assert_relative_eq!(strapdown.attitude().angle_to(&expected), 0.0, epsilon = 1e-10);
    }
}
