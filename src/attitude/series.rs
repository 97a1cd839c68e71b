//! A method's attitude at every sample, kept as the method gives it.

use nalgebra::{Quaternion, UnitQuaternion};

use super::EulerAngles;
use crate::Shared;

/// A unit quaternion kept in 12 bytes instead of 32: its largest
/// component left out, the other three (in turn after it, `w, i, j, k`
/// round) each a 32-bit integer in steps of
/// 2⁻³⁰ (about 9.3·10⁻¹⁰), and the one left out found again from the unit
/// norm when read, `√(1 − a² − b² − c²)`. Three bits say which component
/// that is and its sign, so the quaternion reads back with its own sign.
/// The three kept are at most 1/√2 in size (none is larger than the one
/// left out), so each fits 31 bits with a bit to spare, and the one found
/// again is at least ½, where the square root is well conditioned.
///
/// The attitude read back is within about 4·10⁻⁹ rad (2·10⁻⁷ °) of the
/// method's own, fifty times finer than single precision and a million
/// times finer than the board's gyroscope resolves in a sample; it takes a
/// third of the memory of every method's attitudes (6 × 12 MB at a million
/// rows). The same attitude packs to the same integers, so a method run
/// here or in another worker reads back the same to the bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PackedQuaternion([i32; 3]);

/// Steps per unit of a packed component: 2³⁰, so ±1/√2 fits in 31 bits.
const STEPS_PER_UNIT: f64 = (1u32 << 30) as f64;

/// The largest size of a kept component, in steps: one step short of 2³⁰,
/// so that −2³⁰ is free to mark a quaternion that is not a number.
const LARGEST_STEPS: f64 = ((1u32 << 30) - 1) as f64;

/// A kept component's value (its word but for its low bit) for a
/// quaternion that is not a number.
const LOST: i32 = -(1 << 30);

/// `component` in steps, rounded to the nearest (a tie to the even one),
/// clamped so that a quaternion a little off unit norm stays in range.
/// Adding and taking away 1.5·2⁵² rounds so, in the default rounding mode,
/// for anything smaller than 2⁵¹: two additions, where `round_ties_even`
/// is a call to the C library's `rint` on x86-64 without SSE 4.1.
fn steps(component: f64) -> i32 {
    const ROUNDS: f64 = 6_755_399_441_055_744.0;
    let steps = (component * STEPS_PER_UNIT).clamp(-LARGEST_STEPS, LARGEST_STEPS);
    ((steps + ROUNDS) - ROUNDS) as i32
}

impl Default for PackedQuaternion {
    /// A quaternion that is not a number, until one is written there.
    fn default() -> Self {
        PackedQuaternion([LOST << 1; 3])
    }
}

impl PackedQuaternion {
    /// Bytes a packed quaternion takes, kept or written out.
    pub const BYTES: usize = 12;

    /// `q` packed: the largest of its components `w, i, j, k` (the first
    /// of equals) left out, the others rounded to the nearest step (a tie
    /// to the even one). A quaternion with a component that is not a
    /// finite number packs as one that reads back as not a number.
    pub fn new(q: &UnitQuaternion<f64>) -> PackedQuaternion {
        let components = [q.w, q.i, q.j, q.k];
        let size = components.map(f64::abs);
        if !(size[0] + size[1] + size[2] + size[3]).is_finite() {
            return PackedQuaternion::default();
        }
        let (first, first_at) = if size[1] > size[0] { (size[1], 1) } else { (size[0], 0) };
        let (second, second_at) = if size[3] > size[2] { (size[3], 3) } else { (size[2], 2) };
        let largest = if second > first { second_at } else { first_at };
        // The one left out first, then the three kept in turn after it, `w, i, j, k` round.
        let turned = rotated(largest, components);
        // Bits 0–1: which component is left out; bit 2: whether it is negative.
        let tag = largest as i32 | i32::from(turned[0] < 0.0) << 2;
        PackedQuaternion(std::array::from_fn(|slot| steps(turned[slot + 1]) << 1 | (tag >> slot & 1)))
    }

    /// Its three words, as they are kept, for writing out.
    pub fn to_integers(self) -> [i32; 3] {
        self.0
    }

    /// A packed quaternion from the words [`PackedQuaternion::to_integers`] gave.
    pub fn from_integers(integers: [i32; 3]) -> PackedQuaternion {
        PackedQuaternion(integers)
    }

    /// The unit quaternion it holds.
    pub fn unpack(self) -> UnitQuaternion<f64> {
        let [a, b, c] = self.0;
        if a >> 1 == LOST {
            return UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, f64::NAN, f64::NAN, f64::NAN));
        }
        let tag = (a & 1) | (b & 1) << 1 | (c & 1) << 2;
        let kept = [a, b, c].map(|word| f64::from(word >> 1) / STEPS_PER_UNIT);
        let squares = kept[0] * kept[0] + kept[1] * kept[1] + kept[2] * kept[2];
        if squares > 1.0 {
            return from_too_large(tag, kept);
        }
        let left_out = (1.0 - squares).sqrt();
        let left_out = if tag & 4 == 0 { left_out } else { -left_out };
        let [w, i, j, k] = rotated((4 - (tag & 3)) as usize, [left_out, kept[0], kept[1], kept[2]]);
        // Of unit norm to rounding already: the left-out component made it so.
        UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k))
    }
}

/// The quaternion of words no packing gave, whose three kept components
/// are too large for a unit quaternion: the one left out is 0, the rest
/// normalised.
#[cold]
fn from_too_large(tag: i32, kept: [f64; 3]) -> UnitQuaternion<f64> {
    let [w, i, j, k] = rotated((4 - (tag & 3)) as usize, [0.0, kept[0], kept[1], kept[2]]);
    UnitQuaternion::new_normalize(Quaternion::new(w, i, j, k))
}

/// `values` turned left by `by` places (0 to 4): element `by` first. By
/// two choices of halves rather than an index, so that it compiles to
/// selects, with no copy through memory.
#[inline(always)]
fn rotated(by: usize, [a, b, c, d]: [f64; 4]) -> [f64; 4] {
    let [a, b, c, d] = if by & 2 == 0 { [a, b, c, d] } else { [c, d, a, b] };
    if by & 1 == 0 {
        [a, b, c, d]
    } else {
        [b, c, d, a]
    }
}

/// A method's attitude body → reference at every sample, shared.
///
/// Most methods give a quaternion a sample, kept packed (12 B, see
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
        assert!(kept.iter().zip(&quaternions).all(|(read, given)| read.angle_to(given) < 4e-9));
        assert_eq!(from_angles.get(49), Some(quaternions[49]));
        assert_eq!((from_angles.get(50), kept.get(50)), (None, None));
        assert_eq!(from_angles.own_angles().map(|a| a.as_slice()), Some(angles.as_slice()));
        assert!(kept.own_angles().is_none());
        assert!(from_angles.shares(&from_angles.clone()) && !kept.shares(&Attitudes::from(quaternions.as_slice())));
        assert!(Attitudes::default().is_empty());
    }

    #[test]
    fn a_packed_quaternion_reads_back_within_four_nanoradians_with_its_sign_and_packs_again_the_same() {
        // Attitudes spread over the sphere of rotations, both signs of
        // every component, and the identity, half turns and equal
        // components, which sit on steps or tie for the largest.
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
        given.extend([
            UnitQuaternion::identity(),
            UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
            UnitQuaternion::new_unchecked(Quaternion::new(-0.5, 0.5, -0.5, 0.5)),
            UnitQuaternion::new_unchecked(Quaternion::new(0.0, 0.0, 0.0, -1.0)),
        ]);
        let mut left_out = [0; 4];
        for q in &given {
            let packed = PackedQuaternion::new(q);
            let read = packed.unpack();
            assert!((read.norm() - 1.0).abs() < 1e-15);
            // Component by component, so with the quaternion's own sign.
            let apart = (read.coords - q.coords).norm();
            assert!(apart < 2e-9, "{q:?} read as {read:?}");
            worst = worst.max(read.angle_to(q));
            let mut sizes = q.coords.map(f64::abs).as_slice().to_vec();
            let largest = (0..4).fold(0, |m, k| if sizes[k] > sizes[m] { k } else { m });
            left_out[largest] += 1;
            // The kept components read back on their steps, so packing the
            // attitude read gives the same words, but where the largest two
            // components tie to within the packing's error.
            sizes.sort_by(|a, b| b.total_cmp(a));
            if sizes[0] - sizes[1] > 1e-8 {
                assert_eq!(PackedQuaternion::new(&read), packed, "{q:?}");
            }
            assert_eq!(PackedQuaternion::from_integers(packed.to_integers()), packed);
        }
        assert!(worst < 4e-9 && worst > 1e-11, "worst {worst} rad");
        assert!(left_out.iter().all(|&n| n > 1000), "each component left out in turn: {left_out:?}");
        assert_eq!(PackedQuaternion::new(&UnitQuaternion::identity()).to_integers(), [0, 0, 0]);
        // A method gone to NaN stays NaN, not a made-up attitude, and so
        // does a place no attitude was written to yet.
        let lost = UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 1.0));
        assert!(PackedQuaternion::new(&lost).unpack().coords.iter().all(|c| c.is_nan()));
        assert!(PackedQuaternion::default().unpack().w.is_nan());
        // Words from elsewhere that do not make a unit quaternion still read as one.
        let far = PackedQuaternion::from_integers([i32::MAX, i32::MAX, i32::MAX]).unpack();
        assert!((far.norm() - 1.0).abs() < 1e-15);
    }
}
