//! Calibration from the data itself: rest windows and gyroscope bias, and the
//! magnetometer's hard-iron offset by a sphere fit. (The report's own
//! "ideal − mean" offsets live with the report preset.)

mod rest;
mod sphere;

pub use rest::{mean_over, rest_windows, RestDetection};
pub use sphere::{fit_sphere, SphereFit};
