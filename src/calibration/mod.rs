//! Calibration from the data itself: rest windows and gyroscope bias, and the
//! magnetometer's hard and soft iron by an ellipsoid or sphere fit. (The report's own
//! "ideal − mean" offsets live with the report preset.)

mod magnetometer;
mod rest;
mod sphere;

pub use magnetometer::{fit_ellipsoid, FitModel, MagnetometerCalibration, MagnetometerFit};
pub use rest::{mean_over, rest_windows, rest_windows_at, RestDetection};
pub use sphere::{fit_sphere, SphereFit};
