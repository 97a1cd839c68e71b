//! The lab report's per-axis trapezoid integration, kept for comparison.

use nalgebra::{UnitQuaternion, Vector3};

use super::{Estimator, Sample};

/// Each axis's rate integrated on its own,
/// `θ_k = θ_{k−1} + ½(ω_k + ω_{k−1})(t_k − t_{k−1})` (rad), read as roll,
/// pitch and yaw. It is the attitude only for rotations about one fixed
/// axis: a small-angle approximation otherwise. Its attitude is those angles
/// taken as 3-2-1 Euler angles.
#[derive(Debug, Clone, Default)]
pub struct Trapezoid {
    angles: Vector3<f64>,
    previous_rate: Option<Vector3<f64>>,
}

impl Estimator for Trapezoid {
    fn update(&mut self, sample: &Sample) {
        if let Some(previous) = self.previous_rate {
            self.angles += 0.5 * (previous + sample.gyroscope) * sample.interval_s;
        }
        self.previous_rate = Some(sample.gyroscope);
    }

    fn attitude(&self) -> UnitQuaternion<f64> {
        crate::attitude::from_own_angles(&crate::attitude::EulerAngles { roll: self.angles.x, pitch: self.angles.y, yaw: self.angles.z })
    }

    fn angles(&self) -> Option<Vector3<f64>> {
        Some(self.angles)
    }
}
