//! The board's sensor errors: offsets, scale errors, noise and rounding.

use nalgebra::Vector3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::SimulatorSettings;

/// The Earth's magnetic field at the bench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagneticField {
    /// Total intensity in gauss. Default 0.30 (|m| ≈ 330 counts at 1090 LSB/G, as measured).
    pub strength_gauss: f64,
    /// Inclination in °, positive downwards. Default −30: in the lab's
    /// southern latitudes the field points up out of the bench.
    pub inclination_deg: f64,
}

impl Default for MagneticField {
    fn default() -> Self {
        MagneticField { strength_gauss: 0.30, inclination_deg: -30.0 }
    }
}

impl MagneticField {
    /// The field in NED (x north, y east, z down), in gauss.
    pub fn ned(&self) -> Vector3<f64> {
        let inclination = self.inclination_deg.to_radians();
        self.strength_gauss * Vector3::new(inclination.cos(), 0.0, inclination.sin())
    }
}

/// Sensor errors of one board, in each chip's raw axes and counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardErrors {
    /// Accelerometer zero-g offset in counts. Default (−8, −5, 10): within the
    /// ADXL345's ±150 mg (x, y) / ±250 mg (z).
    pub accelerometer_offset: Vector3<f64>,
    /// Accelerometer scale error, as a fraction. Default (0.01, −0.01, 0.005).
    pub accelerometer_scale_error: Vector3<f64>,
    /// Accelerometer noise in counts rms. Default (3, 4, 4.5): the 3–5 LSB measured.
    pub accelerometer_noise: Vector3<f64>,
    /// Gyroscope zero-rate offset in counts. Default (−41, 39, 8) ≈ (−2.9, 2.7, 0.6) °/s, as measured.
    pub gyroscope_bias: Vector3<f64>,
    /// Gyroscope scale error, as a fraction. Default (0.02, −0.015, 0.01): within the ITG-3200's ±6 %.
    pub gyroscope_scale_error: Vector3<f64>,
    /// Gyroscope noise in counts rms. Default 0.8 per axis (≈ 0.06 °/s, as measured).
    pub gyroscope_noise: Vector3<f64>,
    /// Magnetometer hard-iron offset in gauss. Default (0.02, −0.03, 0.015).
    pub magnetometer_offset: Vector3<f64>,
    /// Magnetometer noise in counts rms. Default 4 per axis (3–5 measured).
    pub magnetometer_noise: Vector3<f64>,
}

impl Default for BoardErrors {
    fn default() -> Self {
        BoardErrors {
            accelerometer_offset: Vector3::new(-8.0, -5.0, 10.0),
            accelerometer_scale_error: Vector3::new(0.01, -0.01, 0.005),
            accelerometer_noise: Vector3::new(3.0, 4.0, 4.5),
            gyroscope_bias: Vector3::new(-41.0, 39.0, 8.0),
            gyroscope_scale_error: Vector3::new(0.02, -0.015, 0.01),
            gyroscope_noise: Vector3::repeat(0.8),
            magnetometer_offset: Vector3::new(0.02, -0.03, 0.015),
            magnetometer_noise: Vector3::repeat(4.0),
        }
    }
}

impl BoardErrors {
    /// A perfect board.
    pub fn none() -> Self {
        BoardErrors {
            accelerometer_offset: Vector3::zeros(),
            accelerometer_scale_error: Vector3::zeros(),
            accelerometer_noise: Vector3::zeros(),
            gyroscope_bias: Vector3::zeros(),
            gyroscope_scale_error: Vector3::zeros(),
            gyroscope_noise: Vector3::zeros(),
            magnetometer_offset: Vector3::zeros(),
            magnetometer_noise: Vector3::zeros(),
        }
    }
}

/// Independent normal noise with the given standard deviation per axis.
pub(super) fn gaussian(sigma: &Vector3<f64>, rng: &mut impl Rng) -> Vector3<f64> {
    sigma.map(|s| {
        let z: f64 = StandardNormal.sample(rng);
        s * z
    })
}

fn finish(counts: Vector3<f64>, quantise: bool) -> Vector3<f64> {
    if quantise {
        counts.map(f64::round)
    } else {
        counts
    }
}

/// Raw accelerometer counts for a body-frame specific force in g.
pub(super) fn accelerometer_counts(specific_force: &Vector3<f64>, settings: &SimulatorSettings, rng: &mut impl Rng) -> Vector3<f64> {
    let errors = &settings.errors;
    let sensor = settings.mounting.accelerometer.inverse().apply(specific_force);
    let counts = (sensor * settings.sensor.accelerometer_lsb_per_g).component_mul(&errors.accelerometer_scale_error.add_scalar(1.0))
        + errors.accelerometer_offset
        + gaussian(&errors.accelerometer_noise, rng);
    finish(counts, settings.quantise)
}

/// Raw gyroscope counts for a body-frame rate in rad/s.
pub(super) fn gyroscope_counts(rate: &Vector3<f64>, settings: &SimulatorSettings, rng: &mut impl Rng) -> Vector3<f64> {
    let errors = &settings.errors;
    let sensor = settings.mounting.gyroscope.inverse().apply(&rate.map(f64::to_degrees));
    let counts = (sensor * settings.sensor.gyroscope_lsb_per_deg_s).component_mul(&errors.gyroscope_scale_error.add_scalar(1.0))
        + errors.gyroscope_bias
        + gaussian(&errors.gyroscope_noise, rng);
    finish(counts, settings.quantise)
}

/// Raw magnetometer counts for a body-frame field in gauss.
pub(super) fn magnetometer_counts(field: &Vector3<f64>, settings: &SimulatorSettings, rng: &mut impl Rng) -> Vector3<f64> {
    let errors = &settings.errors;
    let sensor = settings.mounting.magnetometer.inverse().apply(field) + errors.magnetometer_offset;
    let counts = sensor * settings.sensor.magnetometer_lsb_per_gauss + gaussian(&errors.magnetometer_noise, rng);
    finish(counts, settings.quantise)
}
