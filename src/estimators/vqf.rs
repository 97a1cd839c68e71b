//! VQF (Laidig and Seel, 2023) through the `vqf-rs` crate, a port of the
//! authors' C++: gyroscope strapdown in a quasi-inertial frame, inclination
//! from the accelerometer low-pass filtered in that frame (so linear
//! accelerations average out), heading from the magnetometer with
//! magnetic-disturbance rejection (a field whose norm or dip departs from the
//! learned reference is not used), rest detection, and gyroscope-bias
//! estimation at rest and in motion.
//!
//! VQF's own frame is east-north-up: z up, the field's horizontal part
//! along y. Its attitude is reported in the preset's reference frame.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use vqf_rs::{Params, VQF};

use super::{Estimator, Flags, References, Sample, Setting, Tunable};

/// Standard gravity, m/s² per g: VQF takes the accelerometer in m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Microtesla per gauss: VQF's magnetometer thresholds are relative, but the
/// authors feed µT.
pub const MICROTESLA_PER_GAUSS: f64 = 100.0;

/// Settings of VQF: the authors' defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VqfSettings {
    /// Time constant of the inclination correction (accelerometer), in s. Default 3.
    pub tau_accelerometer_s: f64,
    /// Time constant of the heading correction (magnetometer), in s. Default 9.
    pub tau_magnetometer_s: f64,
    /// Rest detection: largest low-passed gyroscope deviation, in °/s. Default 2.
    pub rest_gyroscope_deg_s: f64,
    /// Rest detection: largest low-passed accelerometer deviation, in m/s². Default 0.5.
    pub rest_accelerometer_m_s2: f64,
    /// Rest detection: shortest rest, in s. Default 1.5.
    pub rest_min_s: f64,
    /// Initial uncertainty of the bias estimate, in °/s. Default 0.5.
    pub bias_sigma_initial_deg_s: f64,
    /// Whether magnetic disturbances are rejected (1) or not (0). Default 1.
    pub magnetic_rejection: bool,
}

impl Default for VqfSettings {
    fn default() -> Self {
        let params = Params::default();
        VqfSettings {
            tau_accelerometer_s: params.tau_acc,
            tau_magnetometer_s: params.tau_mag,
            rest_gyroscope_deg_s: params.rest_th_gyr,
            rest_accelerometer_m_s2: params.rest_th_acc,
            rest_min_s: params.rest_min_t,
            bias_sigma_initial_deg_s: params.bias_sigma_init,
            magnetic_rejection: params.mag_dist_rejection_enabled,
        }
    }
}

impl Tunable for VqfSettings {
    const SETTINGS: &'static [Setting<Self>] = &[
        Setting {
            name: "tau_accelerometer_s",
            doc: "time constant of the inclination correction from the accelerometer, s",
            min: 0.0,
            max: 1000.0,
            get: |s| s.tau_accelerometer_s,
            set: |s, v| s.tau_accelerometer_s = v,
        },
        Setting {
            name: "tau_magnetometer_s",
            doc: "time constant of the heading correction from the magnetometer, s",
            min: 0.0,
            max: 1000.0,
            get: |s| s.tau_magnetometer_s,
            set: |s, v| s.tau_magnetometer_s = v,
        },
        Setting {
            name: "rest_gyroscope_deg_s",
            doc: "rest detection: largest gyroscope deviation, °/s",
            min: 0.0,
            max: 100.0,
            get: |s| s.rest_gyroscope_deg_s,
            set: |s, v| s.rest_gyroscope_deg_s = v,
        },
        Setting {
            name: "rest_accelerometer_m_s2",
            doc: "rest detection: largest accelerometer deviation, m/s²",
            min: 0.0,
            max: 100.0,
            get: |s| s.rest_accelerometer_m_s2,
            set: |s, v| s.rest_accelerometer_m_s2 = v,
        },
        Setting {
            name: "rest_min_s",
            doc: "rest detection: shortest rest, s",
            min: 0.0,
            max: 100.0,
            get: |s| s.rest_min_s,
            set: |s, v| s.rest_min_s = v,
        },
        Setting {
            name: "bias_sigma_initial_deg_s",
            doc: "initial uncertainty of the gyroscope-bias estimate, °/s",
            min: 0.0,
            max: 100.0,
            get: |s| s.bias_sigma_initial_deg_s,
            set: |s, v| s.bias_sigma_initial_deg_s = v,
        },
        Setting {
            name: "magnetic_rejection",
            doc: "reject magnetic disturbances: 1 yes, 0 no",
            min: 0.0,
            max: 1.0,
            get: |s| if s.magnetic_rejection { 1.0 } else { 0.0 },
            set: |s, v| s.magnetic_rejection = v >= 0.5,
        },
    ];
}

impl VqfSettings {
    fn params(&self) -> Params {
        Params {
            tau_acc: self.tau_accelerometer_s,
            tau_mag: self.tau_magnetometer_s,
            rest_th_gyr: self.rest_gyroscope_deg_s,
            rest_th_acc: self.rest_accelerometer_m_s2,
            rest_min_t: self.rest_min_s,
            bias_sigma_init: self.bias_sigma_initial_deg_s,
            mag_dist_rejection_enabled: self.magnetic_rejection,
            ..Params::default()
        }
    }
}

/// VQF's state: the filter and the rotation from its frame to the reference.
pub struct Vqf {
    filter: VQF,
    nominal_interval_s: f64,
    to_reference: UnitQuaternion<f64>,
}

impl std::fmt::Debug for Vqf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Vqf").field("nominal_interval_s", &self.nominal_interval_s).finish_non_exhaustive()
    }
}

impl Vqf {
    /// VQF designed for samples `nominal_interval_s` apart (its filters'
    /// coefficients depend on it); each update integrates the gyroscope over
    /// the sample's own interval.
    pub fn new(settings: VqfSettings, references: References, nominal_interval_s: f64) -> Self {
        let interval = if nominal_interval_s.is_finite() && nominal_interval_s > 0.0 { nominal_interval_s } else { 0.01 };
        Vqf {
            filter: VQF::new(interval, None, None, Some(settings.params())),
            nominal_interval_s: interval,
            to_reference: references.from_earth(Vector3::y()),
        }
    }

    /// The attitude in VQF's own east-north-up frame, with (`true`) or
    /// without the magnetometer, body → that frame.
    pub fn earth_attitude(&self, magnetometer: bool) -> UnitQuaternion<f64> {
        let q = if magnetometer { self.filter.quat_9d() } else { self.filter.quat_6d() };
        UnitQuaternion::from_quaternion(Quaternion::new(q.0, q.1, q.2, q.3))
    }
}

impl Estimator for Vqf {
    fn update(&mut self, sample: &Sample) {
        let nominal = self.nominal_interval_s;
        // Intervals equal to the nominal one up to the rounding of summed
        // times are the nominal one, so a steady capture runs exactly as the
        // authors' fixed-rate filter does.
        let interval = sample.interval_s;
        let interval = if interval > 0.0 && (interval - nominal).abs() > 1e-9 * nominal { interval } else { nominal };
        let gyroscope = sample.gyroscope;
        self.filter.update_gyr_with_ts([gyroscope.x, gyroscope.y, gyroscope.z], interval);
        let a = sample.accelerometer * STANDARD_GRAVITY;
        self.filter.update_acc([a.x, a.y, a.z]);
        let m = sample.magnetometer * MICROTESLA_PER_GAUSS;
        if m.iter().all(|v| v.is_finite()) && m.norm() > 0.0 {
            self.filter.update_mag([m.x, m.y, m.z]);
        }
    }

    fn attitude(&self) -> UnitQuaternion<f64> {
        self.to_reference * self.earth_attitude(true)
    }

    fn flags(&self) -> Flags {
        Flags { rest: self.filter.rest_detected(), magnetic_disturbance: self.filter.mag_dist_detected(), accelerometer_rejected: false }
    }

    fn bias(&self) -> Vector3<f64> {
        Vector3::from(self.filter.bias_estimate().0)
    }
}
