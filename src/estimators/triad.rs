//! TRIAD as an estimator: each sample on its own, no memory.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::{Estimator, References, Sample};

/// Below this angle between the two measured directions, in °, the second
/// one is mostly noise: TRIAD keeps its previous attitude.
pub const MIN_ANGLE_DEG: f64 = 10.0;

/// Whether two measured directions are at least [`MIN_ANGLE_DEG`] from
/// parallel (either way round), and neither is zero: what TRIAD needs.
/// The sine of the angle is `|a × m| / (|a| |m|)`: no inverse trigonometry per sample.
pub fn far_enough_apart(a: &Vector3<f64>, m: &Vector3<f64>) -> bool {
    apart(a.norm() * m.norm(), a.cross(m).norm())
}

/// [`far_enough_apart`] from `|a| |m|` and `|a × m|`.
fn apart(scale: f64, cross_norm: f64) -> bool {
    scale > 0.0 && cross_norm >= MIN_ANGLE_DEG.to_radians().sin() * scale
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

/// [`crate::attitude::triad_to`] where [`far_enough_apart`] holds, else
/// `None`: the same rotation, with each norm computed once for both (three
/// square roots a sample instead of seven).
pub fn triad_if_apart(reference: &Matrix3<f64>, a: &Vector3<f64>, m: &Vector3<f64>) -> Option<Rotation3<f64>> {
    let (a_norm, m_norm) = (a.norm(), m.norm());
    let cross = a.cross(m);
    let cross_norm = cross.norm();
    if !apart(a_norm * m_norm, cross_norm) {
        return None;
    }
    let body = crate::attitude::triad_frame_from(a, &cross, a_norm, m_norm, cross_norm)?;
    Some(crate::attitude::triad_between(reference, &body))
}

impl Estimator for Triad {
    fn update(&mut self, sample: &Sample) {
        let Some(reference) = &self.reference else { return };
        if let Some(rotation) = triad_if_apart(reference, &sample.accelerometer, &sample.magnetometer) {
            self.attitude = UnitQuaternion::from_rotation_matrix(&rotation);
        }
    }

    fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sharing_the_norms_gives_the_same_rotation_and_the_same_refusals() {
        let reference = crate::attitude::triad_frame(&Vector3::z(), &Vector3::new(0.3, 0.0, -0.8)).unwrap();
        let mut state = 99u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut vectors: Vec<Vector3<f64>> = (0..2000).map(|_| Vector3::new(next(), next(), next()) * 10f64.powf(3.0 * next())).collect();
        vectors.extend([Vector3::zeros(), Vector3::new(f64::NAN, 0.0, 1.0), Vector3::new(1e-300, 0.0, 0.0), Vector3::x()]);
        let (mut kept, mut refused) = (0, 0);
        for (k, a) in vectors.iter().enumerate() {
            // Some pairs near parallel, some at the 10° edge, most at random.
            let m = match k % 4 {
                0 => a * 2.0 + Vector3::new(1e-9, 0.0, 0.0),
                1 => nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), 0.17453) * a,
                _ => vectors[(k * 7 + 3) % vectors.len()],
            };
            let shared = triad_if_apart(&reference, a, &m);
            let apart = crate::attitude::triad_to(&reference, a, &m).filter(|_| far_enough_apart(a, &m));
            let bits = |r: Option<Rotation3<f64>>| r.map(|r| r.matrix().map(f64::to_bits));
            assert_eq!(bits(shared), bits(apart), "{a:?}, {m:?}");
            if shared.is_some() {
                kept += 1
            } else {
                refused += 1
            }
        }
        assert!(kept > 800 && refused > 800, "{kept} kept, {refused} refused");
    }
}
