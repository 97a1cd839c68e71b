//! Euler angles by atan2 (roll, yaw) and asin (pitch) in the 3-2-1 and 1-2-3 sequences.

use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use crate::error::{Error, Result};

/// Which Euler sequence to read an attitude in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EulerSequence {
    /// 3-2-1 (z-y-x): `R = Rz(yaw) · Ry(pitch) · Rx(roll)`. The default.
    #[default]
    ZyxYawPitchRoll,
    /// 1-2-3 (x-y-z), the report's sequence: `R = Rx(roll) · Ry(pitch) · Rz(yaw)`.
    XyzRollPitchYaw,
}

impl EulerSequence {
    /// `3-2-1` or `1-2-3`.
    pub fn name(self) -> &'static str {
        match self {
            EulerSequence::ZyxYawPitchRoll => "3-2-1",
            EulerSequence::XyzRollPitchYaw => "1-2-3",
        }
    }

    /// The other sequence of the two.
    pub fn other(self) -> EulerSequence {
        match self {
            EulerSequence::ZyxYawPitchRoll => EulerSequence::XyzRollPitchYaw,
            EulerSequence::XyzRollPitchYaw => EulerSequence::ZyxYawPitchRoll,
        }
    }
}

impl fmt::Display for EulerSequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for EulerSequence {
    type Err = Error;
    fn from_str(text: &str) -> Result<Self> {
        match text.trim().to_ascii_lowercase().replace('-', "").as_str() {
            "321" | "zyx" => Ok(EulerSequence::ZyxYawPitchRoll),
            "123" | "xyz" => Ok(EulerSequence::XyzRollPitchYaw),
            other => Err(Error::setting("Euler sequence", format!("expected `3-2-1` or `1-2-3`, found `{other}`"))),
        }
    }
}

/// How far apart two [`EulerAngles::order_keys`] must be for them to order
/// their angles: far more than the rounding of either, and far less than
/// the angles of nearby samples differ by, so that few are computed.
pub const ORDER_KEY_TOLERANCE: f64 = 1e-9;

/// What each angle of a rotation is read from in `sequence`: roll's and
/// yaw's atan2 arguments `(y, x)`, and the pitch's sine (not yet clamped).
fn arguments(r: &Matrix3<f64>, sequence: EulerSequence) -> ((f64, f64), f64, (f64, f64)) {
    match sequence {
        EulerSequence::ZyxYawPitchRoll => ((r[(2, 1)], r[(2, 2)]), -r[(2, 0)], (r[(1, 0)], r[(0, 0)])),
        EulerSequence::XyzRollPitchYaw => ((-r[(1, 2)], r[(2, 2)]), r[(0, 2)], (-r[(0, 1)], r[(0, 0)])),
    }
}

/// Angle `axis` (0 roll, 1 pitch, 2 yaw), in rad, from what [`arguments`]
/// read: atan2 for roll and yaw, asin of the clamped sine for the pitch.
#[inline(always)]
fn angle_from(&((roll_y, roll_x), pitch_sine, (yaw_y, yaw_x)): &((f64, f64), f64, (f64, f64)), axis: usize) -> f64 {
    match axis {
        0 => roll_y.atan2(roll_x),
        1 => pitch_sine.clamp(-1.0, 1.0).asin(),
        _ => yaw_y.atan2(yaw_x),
    }
}

/// The diamond angle of `(y, x)` in [−2, 2], rising with `atan2(y, x)` and
/// matching it at the signed zeros (see [`EulerAngles::order_keys`]).
fn diamond((y, x): (f64, f64)) -> f64 {
    let sum = x.abs() + y.abs();
    if !sum.is_finite() {
        return f64::NAN;
    }
    if sum == 0.0 {
        // atan2 of two zeros is ±0 or, for x = −0, ±π.
        return if x.is_sign_negative() { 2f64.copysign(y) } else { y };
    }
    let t = y / sum;
    match (x.is_sign_negative(), y.is_sign_negative()) {
        (false, _) => t,
        (true, false) => 2.0 - t,
        (true, true) => -2.0 - t,
    }
}

/// [`EulerAngles::near_gimbal_lock`] told from the pitch's sine (its
/// [`EulerAngles::order_keys`] key) where that is certain, from its asin
/// where the sine is within [`ORDER_KEY_TOLERANCE`] of the limit's.
#[derive(Debug, Clone, Copy)]
pub struct GimbalLockTest {
    margin: f64,
    /// The sine of the pitch limit, when that limit lies in [0, π/2] (a
    /// sine beyond it by more than the tolerance is then certainly past
    /// the limit, one short of it by as much certainly not).
    limit_sine: Option<f64>,
}

impl GimbalLockTest {
    /// The test for a margin of `margin` rad from ±90°.
    pub fn new(margin: f64) -> GimbalLockTest {
        let limit = std::f64::consts::FRAC_PI_2 - margin;
        GimbalLockTest { margin, limit_sine: (0.0..=std::f64::consts::FRAC_PI_2).contains(&limit).then(|| limit.sin()) }
    }

    /// Whether a pitch of sine `sine` (clamped to [−1, 1]) is near gimbal lock.
    pub fn is_near(&self, sine: f64) -> bool {
        if let Some(limit) = self.limit_sine {
            let size = sine.abs();
            if size > limit + ORDER_KEY_TOLERANCE {
                return true;
            }
            if size < limit - ORDER_KEY_TOLERANCE {
                return false;
            }
        }
        EulerAngles { roll: 0.0, pitch: sine.clamp(-1.0, 1.0).asin(), yaw: 0.0 }.near_gimbal_lock(self.margin)
    }
}

/// Euler angles in rad: roll about x, pitch about y, yaw about z, composed in
/// the order of a [`EulerSequence`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EulerAngles {
    /// Rotation about x, in rad, in (−π, π].
    pub roll: f64,
    /// Rotation about y, in rad, in [−π/2, π/2].
    pub pitch: f64,
    /// Rotation about z, in rad, in (−π, π].
    pub yaw: f64,
}

impl EulerAngles {
    /// Reads a body → reference attitude in the given sequence.
    pub fn from_rotation(rotation: &Rotation3<f64>, sequence: EulerSequence) -> EulerAngles {
        // The pitch from its sine alone: an asin costs less than half of an
        // atan2 with its hypot, and loses only near ±90° (an error of ε/cos θ:
        // 10⁻¹⁴ rad at 1° from gimbal lock, where roll and yaw are flagged).
        let read = arguments(rotation.matrix(), sequence);
        EulerAngles { roll: angle_from(&read, 0), pitch: angle_from(&read, 1), yaw: angle_from(&read, 2) }
    }

    /// One angle of [`EulerAngles::from_rotation`] alone, in rad: `axis` 0
    /// for roll, 1 for pitch, 2 for yaw (one inverse trigonometric function
    /// where a reading of one angle needs no other).
    pub fn angle_from_rotation(rotation: &Rotation3<f64>, sequence: EulerSequence, axis: usize) -> f64 {
        angle_from(&arguments(rotation.matrix(), sequence), axis)
    }

    /// Keys that order each angle (roll, pitch, yaw) of attitudes read in
    /// `sequence` without their inverse trigonometry, for finding the
    /// lowest and highest of many: for roll and yaw the "diamond angle" of
    /// the two elements their atan2 reads, `y / (|x| + |y|)` on the right
    /// half-plane and `±2` less that on the left, which rises with the angle
    /// over (−π, π] and changes by at most as much as it (rad); for the
    /// pitch its sine, which changes by at most as much as its asin. So
    /// keys more than [`ORDER_KEY_TOLERANCE`] apart order their angles,
    /// and the angles' degrees, strictly the same way: both are computed
    /// from the same elements, each within about 10⁻¹⁵. A key is NaN where
    /// it cannot tell (an element NaN or infinite).
    pub fn order_keys(rotation: &Rotation3<f64>, sequence: EulerSequence) -> [f64; 3] {
        let (roll, pitch_sine, yaw) = arguments(rotation.matrix(), sequence);
        [diamond(roll), pitch_sine.clamp(-1.0, 1.0), diamond(yaw)]
    }

    /// Reads a body → reference quaternion in the given sequence.
    pub fn from_quaternion(attitude: &UnitQuaternion<f64>, sequence: EulerSequence) -> EulerAngles {
        EulerAngles::from_rotation(&attitude.to_rotation_matrix(), sequence)
    }

    /// The attitude these angles describe in the given sequence.
    pub fn to_rotation(&self, sequence: EulerSequence) -> Rotation3<f64> {
        let x = Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), self.roll);
        let y = Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), self.pitch);
        let z = Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), self.yaw);
        match sequence {
            EulerSequence::ZyxYawPitchRoll => z * y * x,
            EulerSequence::XyzRollPitchYaw => x * y * z,
        }
    }

    /// Whether the pitch is within `margin` rad of ±90°, where roll and yaw
    /// are undefined in both sequences (gimbal lock).
    pub fn near_gimbal_lock(&self, margin: f64) -> bool {
        self.pitch.abs() >= std::f64::consts::FRAC_PI_2 - margin
    }

    /// `[roll, pitch, yaw]` in degrees.
    pub fn degrees(&self) -> [f64; 3] {
        [self.roll.to_degrees(), self.pitch.to_degrees(), self.yaw.to_degrees()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn diamond_keys_order_atan2_and_match_it_at_the_signed_zeros() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let zeros = [0.0, -0.0];
        let mut pairs: Vec<(f64, f64)> = (0..4000).map(|_| (rng.random::<f64>() * 2.0 - 1.0, rng.random::<f64>() * 2.0 - 1.0)).collect();
        // Both signed zeros against every sign, the axes, and tiny elements
        // (a rotation near gimbal lock).
        for y in [0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300] {
            for x in [0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300] {
                pairs.push((y, x));
            }
        }
        pairs.extend(zeros.map(|z| (z, 0.5)));
        for &(ya, xa) in &pairs {
            let (ka, va) = (diamond((ya, xa)), ya.atan2(xa));
            assert!((-2.0..=2.0).contains(&ka), "{ka} for ({ya}, {xa})");
            // The key of an angle of ±0 or ±π is that angle's.
            if va == 0.0 || va.abs() == std::f64::consts::PI {
                assert_eq!(ka.to_bits(), (va * 2.0 / std::f64::consts::PI).to_bits(), "({ya}, {xa})");
            }
            for &(yb, xb) in pairs.iter().step_by(7) {
                let (kb, vb) = (diamond((yb, xb)), yb.atan2(xb));
                if ka > kb + ORDER_KEY_TOLERANCE {
                    assert!(va > vb && va.to_degrees() > vb.to_degrees(), "({ya}, {xa}) against ({yb}, {xb})");
                }
            }
        }
        assert!(diamond((f64::NAN, 1.0)).is_nan());
        assert!(diamond((1.0, f64::INFINITY)).is_nan());
    }

    #[test]
    fn order_keys_read_the_elements_the_angles_are_read_from() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(4);
        for sequence in [EulerSequence::ZyxYawPitchRoll, EulerSequence::XyzRollPitchYaw] {
            let rotations: Vec<Rotation3<f64>> = (0..500)
                .map(|_| {
                    Rotation3::from_euler_angles(rng.random_range(-3.2..3.2), rng.random_range(-1.6..1.6), rng.random_range(-3.2..3.2))
                })
                .collect();
            for a in &rotations {
                let (ka, va) = (EulerAngles::order_keys(a, sequence), EulerAngles::from_rotation(a, sequence).degrees());
                for b in rotations.iter().step_by(5) {
                    let (kb, vb) = (EulerAngles::order_keys(b, sequence), EulerAngles::from_rotation(b, sequence).degrees());
                    for axis in 0..3 {
                        if ka[axis] > kb[axis] + ORDER_KEY_TOLERANCE {
                            assert!(va[axis] > vb[axis], "axis {axis}: {ka:?} against {kb:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn gimbal_lock_told_from_the_sine_is_the_asin_test() {
        for margin_deg in [10.0f64, 1.0, 0.0, 90.0, 95.0, -1.0, f64::NAN] {
            let margin = margin_deg.to_radians();
            let test = GimbalLockTest::new(margin);
            let limit = (std::f64::consts::FRAC_PI_2 - margin).sin();
            // Sines across the limit, down to one double either side of it.
            let mut sines: Vec<f64> = (-2000..=2000).map(|i| f64::from(i) / 2000.0).collect();
            for k in -3..=3 {
                let step = f64::from(k) * f64::EPSILON;
                sines.extend([limit + step, limit * (1.0 + step), -limit + step, limit + f64::from(k) * ORDER_KEY_TOLERANCE]);
            }
            sines.extend([1.0 + f64::EPSILON, -1.0 - f64::EPSILON, f64::NAN]);
            for sine in sines {
                let angles = EulerAngles { roll: 0.0, pitch: sine.clamp(-1.0, 1.0).asin(), yaw: 0.0 };
                assert_eq!(test.is_near(sine), angles.near_gimbal_lock(margin), "sine {sine}, margin {margin_deg}°");
            }
        }
    }
}
