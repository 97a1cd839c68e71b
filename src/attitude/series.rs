//! A method's attitude at every sample, kept as the method gives it.

use nalgebra::UnitQuaternion;

use super::EulerAngles;
use crate::Shared;

/// A method's attitude body → reference at every sample, shared.
///
/// Most methods give a quaternion a sample (32 B). A method whose attitude
/// follows from angles of its own, the lab's per-axis trapezoid, keeps only
/// those (24 B a sample): each attitude is composed from them when it is
/// read, `R_z(yaw)·R_y(pitch)·R_x(roll)` (nalgebra's
/// `UnitQuaternion::from_euler_angles`), as the method itself composes it,
/// so the numbers are the same to the bit. It saves 32 B a
/// sample of the trapezoid, most of all while the methods run, when the
/// body-frame series is held too.
#[derive(Debug, Clone, PartialEq)]
pub enum Attitudes {
    /// One unit quaternion a sample.
    Quaternions(Shared<UnitQuaternion<f64>>),
    /// The method's own angles (rad), the attitudes composed from them.
    FromAngles(Shared<EulerAngles>),
}

impl Default for Attitudes {
    fn default() -> Self {
        Attitudes::Quaternions(Shared::default())
    }
}

impl From<Vec<UnitQuaternion<f64>>> for Attitudes {
    fn from(quaternions: Vec<UnitQuaternion<f64>>) -> Self {
        Attitudes::Quaternions(Shared::new(quaternions))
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
            Attitudes::Quaternions(quaternions) => quaternions.get(index).copied(),
            Attitudes::FromAngles(angles) => angles.get(index).map(from_own_angles),
        }
    }

    /// The attitude at sample `index`; panics past the end, as indexing a
    /// slice does (for loops over `0..len()`).
    pub fn at(&self, index: usize) -> UnitQuaternion<f64> {
        match self {
            Attitudes::Quaternions(quaternions) => quaternions[index],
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
        let kept = Attitudes::from(quaternions.clone());
        assert_eq!((from_angles.len(), kept.len()), (50, 50));
        assert_eq!(from_angles.to_vec(), quaternions);
        assert_eq!(kept.to_vec(), quaternions);
        assert_eq!(from_angles.get(49), Some(quaternions[49]));
        assert_eq!((from_angles.get(50), kept.get(50)), (None, None));
        assert_eq!(from_angles.own_angles().map(|a| a.as_slice()), Some(angles.as_slice()));
        assert!(kept.own_angles().is_none());
        assert!(from_angles.shares(&from_angles.clone()) && !kept.shares(&Attitudes::from(quaternions)));
        assert!(Attitudes::default().is_empty());
    }
}
