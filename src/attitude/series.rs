//! A method's attitude at every sample, kept as the method gives it.

use nalgebra::{Quaternion, UnitQuaternion};

use super::EulerAngles;
use crate::Shared;

/// A unit quaternion kept in 16 bytes instead of 32: each component a
/// 32-bit integer in steps of 2⁻³⁰ (about 9.3·10⁻¹⁰), normalised again when
/// read. The attitude read back is within about 2·10⁻⁹ rad (10⁻⁷ °) of the
/// method's own, a hundred times finer than single precision and a million
/// times finer than the board's gyroscope resolves in a sample; it halves
/// the memory of every method's attitudes (6 × 16 MB at a million rows).
/// The same attitude packs to the same integers, so a method run here or
/// in another worker reads back the same to the bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PackedQuaternion([i32; 4]);

/// Steps per unit of a packed component: 2³⁰, so ±1 (and a little more)
/// fits an `i32`.
const STEPS_PER_UNIT: f64 = (1u32 << 30) as f64;

impl PackedQuaternion {
    /// `q` packed: its components `w, i, j, k` rounded to the nearest step
    /// (a tie to the even one: in wasm, a single instruction).
    /// A component that is not a number packs as 0, so a quaternion of
    /// them reads back as one (0/0).
    pub fn new(q: &UnitQuaternion<f64>) -> PackedQuaternion {
        // `as` saturates and maps NaN to 0; unit components never reach ±2.
        PackedQuaternion([q.w, q.i, q.j, q.k].map(|c| (c * STEPS_PER_UNIT).round_ties_even() as i32))
    }

    /// Its components `[w, i, j, k]` as integers, for writing out.
    pub fn to_integers(self) -> [i32; 4] {
        self.0
    }

    /// A packed quaternion from the integers [`PackedQuaternion::to_integers`] gave.
    pub fn from_integers(integers: [i32; 4]) -> PackedQuaternion {
        PackedQuaternion(integers)
    }

    /// The unit quaternion it holds.
    pub fn unpack(self) -> UnitQuaternion<f64> {
        let [w, i, j, k] = self.0.map(|c| c as f64 / STEPS_PER_UNIT);
        UnitQuaternion::new_normalize(Quaternion::new(w, i, j, k))
    }
}

/// A method's attitude body → reference at every sample, shared.
///
/// Most methods give a quaternion a sample, kept packed (16 B, see
/// [`PackedQuaternion`]). A method whose attitude
/// follows from angles of its own, the lab's per-axis trapezoid, keeps only
/// those (24 B a sample): each attitude is composed from them when it is
/// read, `R_z(yaw)·R_y(pitch)·R_x(roll)` (nalgebra's
/// `UnitQuaternion::from_euler_angles`), as the method itself composes it,
/// so the numbers are the same to the bit, and no quaternion of its own is
/// kept, most of all while the methods run, when the body-frame series is
/// held too.
#[derive(Debug, Clone, PartialEq)]
pub enum Attitudes {
    /// One unit quaternion a sample, packed.
    Quaternions(Shared<PackedQuaternion>),
    /// The method's own angles (rad), the attitudes composed from them.
    FromAngles(Shared<EulerAngles>),
}

impl Default for Attitudes {
    fn default() -> Self {
        Attitudes::Quaternions(Shared::default())
    }
}

impl From<Vec<PackedQuaternion>> for Attitudes {
    fn from(quaternions: Vec<PackedQuaternion>) -> Self {
        Attitudes::Quaternions(Shared::new(quaternions))
    }
}

impl From<&[UnitQuaternion<f64>]> for Attitudes {
    fn from(quaternions: &[UnitQuaternion<f64>]) -> Self {
        Attitudes::from(quaternions.iter().map(PackedQuaternion::new).collect::<Vec<_>>())
    }
}

/// The attitude a method with angles of its own has at `angles` (rad).
pub fn from_own_angles(angles: &EulerAngles) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(angles.roll, angles.pitch, angles.yaw)
}

impl Attitudes {
    /// How many samples.
    pub fn len(&self) -> usize {
        match self {
            Attitudes::Quaternions(quaternions) => quaternions.len(),
            Attitudes::FromAngles(angles) => angles.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The attitude at sample `index`, `None` past the end.
    pub fn get(&self, index: usize) -> Option<UnitQuaternion<f64>> {
        match self {
            Attitudes::Quaternions(quaternions) => quaternions.get(index).map(|q| q.unpack()),
            Attitudes::FromAngles(angles) => angles.get(index).map(from_own_angles),
        }
    }

    /// The attitude at sample `index`; panics past the end, as indexing a
    /// slice does (for loops over `0..len()`).
    pub fn at(&self, index: usize) -> UnitQuaternion<f64> {
        match self {
            Attitudes::Quaternions(quaternions) => quaternions[index].unpack(),
            Attitudes::FromAngles(angles) => from_own_angles(&angles[index]),
        }
    }

    /// Every attitude in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = UnitQuaternion<f64>> + '_ {
        (0..self.len()).map(|i| self.at(i))
    }

    /// Every attitude, as quaternions of their own.
    pub fn to_vec(&self) -> Vec<UnitQuaternion<f64>> {
        self.iter().collect()
    }

    /// The method's own angles (rad), when its attitudes come from them.
    pub fn own_angles(&self) -> Option<&Shared<EulerAngles>> {
        match self {
            Attitudes::Quaternions(_) => None,
            Attitudes::FromAngles(angles) => Some(angles),
        }
    }

    /// Whether both are the same series in memory (one shared, not a copy).
    pub fn shares(&self, other: &Attitudes) -> bool {
        match (self, other) {
            (Attitudes::Quaternions(a), Attitudes::Quaternions(b)) => Shared::ptr_eq(a, b),
            (Attitudes::FromAngles(a), Attitudes::FromAngles(b)) => Shared::ptr_eq(a, b),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attitudes_from_angles_read_as_the_quaternions_composed_from_them() {
        let angles: Vec<EulerAngles> =
            (0..50).map(|i| EulerAngles { roll: 0.1 * i as f64, pitch: -0.07 * i as f64, yaw: 4.0 - 0.2 * i as f64 }).collect();
        let quaternions: Vec<UnitQuaternion<f64>> =
            angles.iter().map(|a| UnitQuaternion::from_euler_angles(a.roll, a.pitch, a.yaw)).collect();
        let from_angles = Attitudes::FromAngles(Shared::new(angles.clone()));
        let kept = Attitudes::from(quaternions.as_slice());
        assert_eq!((from_angles.len(), kept.len()), (50, 50));
        assert_eq!(from_angles.to_vec(), quaternions);
        // Packed: within the packing's bound of the quaternions kept.
        assert!(kept.iter().zip(&quaternions).all(|(read, given)| read.angle_to(given) < 2e-9));
        assert_eq!(from_angles.get(49), Some(quaternions[49]));
        assert_eq!((from_angles.get(50), kept.get(50)), (None, None));
        assert_eq!(from_angles.own_angles().map(|a| a.as_slice()), Some(angles.as_slice()));
        assert!(kept.own_angles().is_none());
        assert!(from_angles.shares(&from_angles.clone()) && !kept.shares(&Attitudes::from(quaternions.as_slice())));
        assert!(Attitudes::default().is_empty());
    }

    #[test]
    fn a_packed_quaternion_reads_back_within_two_nanoradians_and_packs_again_within_a_step() {
        // Attitudes spread over the sphere of rotations, both signs of w,
        // and the identity and half turns, whose components sit on steps.
        let mut worst = 0.0f64;
        let mut given: Vec<UnitQuaternion<f64>> = (0..20_000)
            .map(|k| {
                let t = k as f64;
                UnitQuaternion::from_quaternion(Quaternion::new(
                    (0.37 * t).sin(),
                    (1.13 * t).cos(),
                    (0.71 * t).sin() - 0.2,
                    (2.9 * t).cos(),
                ))
            })
            .collect();
        given.extend([UnitQuaternion::identity(), UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0)]);
        for q in &given {
            let packed = PackedQuaternion::new(q);
            let read = packed.unpack();
            assert!((read.norm() - 1.0).abs() < 1e-15);
            worst = worst.max(read.angle_to(q));
            // Normalised again when read, it may pack one step away, no more.
            let again = PackedQuaternion::new(&read).to_integers();
            assert!(again.iter().zip(packed.to_integers()).all(|(a, b)| (a - b).abs() <= 1), "{q:?}");
            assert_eq!(PackedQuaternion::from_integers(packed.to_integers()), packed);
        }
        assert!(worst < 2e-9 && worst > 1e-11, "worst {worst} rad");
        assert_eq!(PackedQuaternion::new(&UnitQuaternion::identity()).to_integers(), [1 << 30, 0, 0, 0]);
        // A method gone to NaN stays NaN, not a made-up attitude.
        let lost = UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, f64::NAN, f64::NAN, f64::NAN));
        assert!(PackedQuaternion::new(&lost).unpack().w.is_nan());
    }
}
