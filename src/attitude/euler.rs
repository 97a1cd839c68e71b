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
        let r: &Matrix3<f64> = rotation.matrix();
        // The pitch from its sine alone: an asin costs less than half of an
        // atan2 with its hypot, and loses only near ±90° (an error of ε/cos θ:
        // 10⁻¹⁴ rad at 1° from gimbal lock, where roll and yaw are flagged).
        let pitch = |sine: f64| sine.clamp(-1.0, 1.0).asin();
        match sequence {
            EulerSequence::ZyxYawPitchRoll => {
                EulerAngles { roll: r[(2, 1)].atan2(r[(2, 2)]), pitch: pitch(-r[(2, 0)]), yaw: r[(1, 0)].atan2(r[(0, 0)]) }
            }
            EulerSequence::XyzRollPitchYaw => {
                EulerAngles { roll: (-r[(1, 2)]).atan2(r[(2, 2)]), pitch: pitch(r[(0, 2)]), yaw: (-r[(0, 1)]).atan2(r[(0, 0)]) }
            }
        }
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
