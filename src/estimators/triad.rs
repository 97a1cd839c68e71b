//! TRIAD as an estimator: each sample on its own, no memory.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::{Estimator, References, Sample};

/// Below this angle between the two measured directions, in °, the second
/// one is mostly noise: TRIAD keeps its previous attitude.
pub const MIN_ANGLE_DEG: f64 = 10.0;

/// Whether two measured directions are at least [`MIN_ANGLE_DEG`] from
/// parallel (either way round), and neither is zero: what TRIAD needs.
/// The sine of the angle is `|a × m| / (|a| |m|)`: no inverse trigonometry per sample.
pub fn far_enough_apart(a: &Vector3<f64>, m: &Vector3<f64>) -> bool {
    let scale = a.norm() * m.norm();
    scale > 0.0 && a.cross(m).norm() >= MIN_ANGLE_DEG.to_radians().sin() * scale
}

/// TRIAD from the accelerometer (primary) and the magnetometer, as a unit
/// quaternion (Shepperd's method, by nalgebra). Where the two vectors are
/// within [`MIN_ANGLE_DEG`] of parallel, or zero, TRIAD is undefined and the
/// previous attitude is kept.
#[derive(Debug, Clone)]
pub struct Triad {
    /// The reference triad, once; `None` when the references are parallel.
    reference: Option<Matrix3<f64>>,
    attitude: UnitQuaternion<f64>,
}

impl Triad {
    /// TRIAD against the measured references.
    pub fn new(references: References) -> Self {
        Triad { reference: crate::attitude::triad_frame(&references.up, &references.field), attitude: UnitQuaternion::identity() }
    }
}

impl Estimator for Triad {
    fn update(&mut self, sample: &Sample) {
        let (a, m) = (&sample.accelerometer, &sample.magnetometer);
        let Some(reference) = &self.reference else { return };
        if let Some(rotation) = crate::attitude::triad_to(reference, a, m).filter(|_| far_enough_apart(a, m)) {
            self.attitude = UnitQuaternion::from_rotation_matrix(&rotation);
        }
    }

    fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }
}
