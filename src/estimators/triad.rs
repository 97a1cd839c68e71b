//! TRIAD as an estimator: each sample on its own, no memory.

use nalgebra::UnitQuaternion;

use super::{Estimator, References, Sample};

/// TRIAD from the accelerometer (primary) and the magnetometer, as a unit
/// quaternion (Shepperd's method, by nalgebra). Where the two vectors are
/// parallel or zero TRIAD is undefined and the previous attitude is kept.
#[derive(Debug, Clone)]
pub struct Triad {
    references: References,
    attitude: UnitQuaternion<f64>,
}

impl Triad {
    /// TRIAD against the measured references.
    pub fn new(references: References) -> Self {
        Triad { references, attitude: UnitQuaternion::identity() }
    }
}

impl Estimator for Triad {
    fn update(&mut self, sample: &Sample) {
        let r = &self.references;
        if let Some(rotation) = crate::attitude::triad(&sample.accelerometer, &sample.magnetometer, &r.up, &r.field) {
            self.attitude = UnitQuaternion::from_rotation_matrix(&rotation);
        }
    }

    fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }
}
