//! Calibration from the data itself: rest windows and gyroscope bias, and the
//! magnetometer's hard and soft iron by an ellipsoid or sphere fit. (The report's own
//! "ideal − mean" offsets live with the report preset.)

mod magnetometer;
mod rest;
mod sphere;

pub use magnetometer::{corrected_field, fit_ellipsoid, FitModel, MagnetometerCalibration, MagnetometerFit};
pub use rest::{mean_over, rest_windows, rest_windows_at, RestDetection};
pub use sphere::{fit_sphere, SphereFit};

use nalgebra::{Matrix3, Vector3};

use crate::sensor::BodySeries;

/// Removes the gyroscope bias (rad/s) from `body` and applies the
/// magnetometer calibration, hard iron (gauss) and soft iron (see
/// [`corrected_field`]), when there is one: the calibrated series the
/// methods run on.
pub fn calibrate(body: &mut BodySeries, gyroscope_bias: &Vector3<f64>, magnetometer: Option<(&Vector3<f64>, &Matrix3<f64>)>) {
    body.gyroscope.iter_mut().for_each(|w| *w -= gyroscope_bias);
    if let Some((hard, soft)) = magnetometer {
        body.magnetometer.iter_mut().for_each(|m| *m = corrected_field(m, hard, soft));
    }
}
