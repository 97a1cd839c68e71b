//! Madgwick's gradient-descent filter, MARG form (Madgwick, Harrison and
//! Vaidyanathan, 2011): the gyroscope's rate plus a fixed-magnitude step
//! down the gradient of the mismatch between the measured and predicted
//! directions of gravity and of the field.
//!
//! In vector form: with `a` and `m` the measured unit vectors (body frame),
//! the field's direction in the earth frame re-estimated every sample as
//! `b = (√(hx² + hy²), 0, hz)` from `h = q m` (so the dip does not matter),
//! and `p_g = q⁻¹ z`, `p_b = q⁻¹ b` the predicted ones, the gradient of
//! `½|p − s|²` with respect to a body-frame rotation is `v = Σ p × s`; the
//! filter turns at `ω − 2β v/|v|`. Its earth frame has z up and the field's
//! horizontal part along x.

use nalgebra::{UnitQuaternion, Vector3};

use super::{strapdown_step, Estimator, References, Sample, Setting, Tunable};
use crate::attitude::from_rotation_vector;

/// Settings of the Madgwick filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MadgwickSettings {
    /// β, the gain: the gyroscope's error the correction can follow, in
    /// rad/s (the filter turns towards the vectors at 2β). Default 0.1, the
    /// value the authors recommend for MARG sensors like this one.
    pub beta_rad_s: f64,
}

impl Default for MadgwickSettings {
    fn default() -> Self {
        MadgwickSettings { beta_rad_s: 0.1 }
    }
}

impl Tunable for MadgwickSettings {
    const SETTINGS: &'static [Setting<Self>] = &[Setting {
        name: "beta_rad_s",
        doc: "gain β, rad/s: the filter turns towards the vectors at 2β",
        min: 0.0,
        max: 10.0,
        get: |s| s.beta_rad_s,
        set: |s, v| s.beta_rad_s = v,
    }];
}

/// The Madgwick filter's state.
#[derive(Debug, Clone)]
pub struct Madgwick {
    settings: MadgwickSettings,
    /// Body → the filter's earth frame.
    attitude: Option<UnitQuaternion<f64>>,
    previous_rate: Vector3<f64>,
    to_reference: UnitQuaternion<f64>,
    steps: u64,
}

impl Madgwick {
    /// The filter; it starts from the first sample's TRIAD attitude.
    pub fn new(settings: MadgwickSettings, references: References) -> Self {
        Madgwick { settings, attitude: None, previous_rate: Vector3::zeros(), to_reference: references.from_earth(Vector3::x()), steps: 0 }
    }

    /// The gradient direction `v/|v|` (body frame), or zero without usable vectors.
    fn gradient(attitude: &UnitQuaternion<f64>, sample: &Sample) -> Vector3<f64> {
        let (Some(a), Some(m)) = (sample.accelerometer.try_normalize(1e-12), sample.magnetometer.try_normalize(1e-12)) else {
            return Vector3::zeros();
        };
        let h = attitude * m;
        let b = Vector3::new(h.xy().norm(), 0.0, h.z);
        let to_body = attitude.inverse();
        let v = (to_body * Vector3::z()).cross(&a) + (to_body * b).cross(&m);
        v.try_normalize(1e-12).unwrap_or_else(Vector3::zeros)
    }
}

impl Estimator for Madgwick {
    fn update(&mut self, sample: &Sample) {
        let Some(attitude) = self.attitude else {
            let start = crate::attitude::triad(&sample.accelerometer, &sample.magnetometer, &Vector3::z_axis(), &Vector3::x_axis())
                .map(|r| UnitQuaternion::from_rotation_matrix(&r));
            self.attitude = Some(start.unwrap_or_else(UnitQuaternion::identity));
            self.previous_rate = sample.gyroscope;
            return;
        };
        let predicted = strapdown_step(&attitude, &self.previous_rate, &sample.gyroscope, sample.interval_s);
        let step = -2.0 * self.settings.beta_rad_s * Self::gradient(&predicted, sample) * sample.interval_s;
        let mut next = predicted * from_rotation_vector(&step);
        self.steps += 1;
        if self.steps % 64 == 0 {
            next.renormalize();
        }
        self.attitude = Some(next);
        self.previous_rate = sample.gyroscope;
    }

    fn attitude(&self) -> UnitQuaternion<f64> {
        self.to_reference * self.attitude.unwrap_or_else(UnitQuaternion::identity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(q: &UnitQuaternion<f64>, rate: Vector3<f64>, interval_s: f64) -> Sample {
        let field = Vector3::new(0.5, 0.0, -0.8);
        Sample { gyroscope: rate, accelerometer: q.inverse() * Vector3::z(), magnetometer: q.inverse() * field, interval_s }
    }

    #[test]
    fn each_step_turns_by_two_beta_and_the_error_goes_away() {
        // Level and still, but started 20° off in heading: the normalised
        // gradient makes every correction exactly 2β·Δt, until it converges.
        let mut filter = Madgwick::new(MadgwickSettings::default(), References::level());
        filter.update(&sample(&UnitQuaternion::identity(), Vector3::zeros(), 0.0));
        let start = UnitQuaternion::from_euler_angles(0.0, 0.0, 20f64.to_radians());
        filter.attitude = Some(start);
        filter.update(&sample(&UnitQuaternion::identity(), Vector3::zeros(), 0.01));
        let turned = filter.attitude.map(|q| q.angle_to(&start)).unwrap_or(f64::NAN);
        assert!((turned - 2.0 * 0.1 * 0.01).abs() < 1e-12, "{turned}");
        for _ in 0..3000 {
            filter.update(&sample(&UnitQuaternion::identity(), Vector3::zeros(), 0.01));
        }
        let left = filter.attitude.map(|q| q.angle().to_degrees()).unwrap_or(f64::NAN);
        assert!(left < 0.5, "{left}");
    }

    #[test]
    fn consistent_measurements_leave_the_gyroscope_alone() {
        let rate = Vector3::new(0.4, -0.3, 0.7);
        let mut filter = Madgwick::new(MadgwickSettings::default(), References::level());
        let mut worst: f64 = 0.0;
        for k in 0..=1000 {
            let truth = UnitQuaternion::from_scaled_axis(rate * (k as f64 * 0.01));
            filter.update(&sample(&truth, rate, if k == 0 { 0.0 } else { 0.01 }));
            let estimate = filter.attitude.unwrap_or_else(UnitQuaternion::identity);
            worst = worst.max(estimate.angle_to(&truth));
        }
        assert!(worst < 1e-6, "{worst}");
    }
}
