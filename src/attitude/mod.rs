//! Attitude methods over body-frame vectors and rates.
//!
//! Convention: an attitude is the rotation **body → reference**, so that a
//! vector measured in the body frame maps into the reference frame as
//! `v_reference = q * v_body`. Quaternions are nalgebra's `UnitQuaternion`
//! (scalar part `w`), matrices `Rotation3`.

mod euler;
mod integrate;
mod rotation;
mod series;
mod triad;

pub use euler::{EulerAngles, EulerSequence, GimbalLockTest, ORDER_KEY_TOLERANCE};
pub use integrate::{strapdown, trapezoid_per_axis};
pub use rotation::from_rotation_vector;
pub use series::{from_own_angles, Attitudes, PackedQuaternion};
pub use triad::{triad, triad_between, triad_frame, triad_frame_from, triad_to};
