//! # Attitude Lab
//!
//! Attitude determination for an Arduino UNO with a SparkFun 9DOF Sensor
//! Stick (ADXL345 accelerometer, HMC5883L magnetometer, ITG-3200 gyroscope),
//! as in the UFABC guidance, navigation and control lab.
//!
//! Data flows one way, each stage knowing nothing of the next:
//! bytes → [`capture::Capture`] → [`sensor::BodySeries`] (physical units, body
//! frame, calibrated) → attitude series per method ([`estimators`], run by
//! [`presets`]) → comparisons ([`compare`], [`alignment`], [`truth`]) → text,
//! tables and charts.
//!
//! ## Frames, units and conventions
//! - **Body frame**: the gyroscope's axes. The accelerometer and magnetometer
//!   are mapped onto it by signed permutations ([`sensor::AxisMap`]).
//! - **Reference frame**: the corrected preset measures it: the mean
//!   accelerometer and magnetometer directions over a window at the start of
//!   the capture, so every method starts at the identity.
//! - **Attitude**: the rotation body → reference (`v_ref = q * v_body`), as
//!   nalgebra's `UnitQuaternion` / `Rotation3`.
//! - **Units**: internally s, g, gauss and rad/s; degrees only at the edges
//!   (Euler angles for display, error tables).
//! - **Euler angles**: roll about x, pitch about y, yaw about z, in the 3-2-1
//!   (default) or 1-2-3 sequence, by atan2 (roll, yaw) and asin (pitch).
//!
//! The lab report's own pipeline, mistakes included, is [`presets::report`].

pub mod alignment;
pub mod allan;
pub mod analysis;
pub mod attitude;
pub mod benchmark;
pub mod calibration;
pub mod capture;
pub mod compare;
pub mod error;
pub mod estimators;
pub mod keyed;
pub mod live;
pub mod plot;
pub mod presets;
pub mod report;
pub mod results;
pub mod saved;
pub mod sensor;
pub mod serial;
pub mod simulate;
pub mod stats;
pub mod summary;
pub mod tables;
pub mod truth;
pub mod workspace;

pub use error::{Error, Result};

/// A per-sample series shared, not copied, between the stages that read it:
/// a capture's times are its body series' and its analysis' times, and the
/// quaternion view of TRIAD is TRIAD's attitudes.
pub type Shared<T> = std::sync::Arc<Vec<T>>;

#[cfg(target_arch = "wasm32")]
pub mod web;
