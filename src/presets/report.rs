//! The lab report's pipeline, reproduced exactly, mistakes
//! included. Use it to check the report's numbers; use the corrected preset
//! for attitudes.

use nalgebra::{Matrix3, Vector3};

use crate::capture::Capture;
use crate::compare::{relative_error_of, RelativeError};
use crate::error::{Error, Location, Result};
use crate::sensor::{AxisMaps, SensorModel};
use crate::Shared;

/// Settings of the report preset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportSettings {
    /// Scale factors. Default: the report's (256 LSB/g, 14.375 LSB per °/s; the magnetometer is normalised per sample).
    pub sensor: SensorModel,
    /// Axis maps applied after calibration. Default: the report's, [`AxisMaps::report`].
    pub maps: AxisMaps,
}

impl Default for ReportSettings {
    fn default() -> Self {
        ReportSettings { sensor: SensorModel::default(), maps: AxisMaps::report() }
    }
}

/// One sample scaled as the report does: the accelerometer in g, the
/// magnetometer normalised to unit length, the gyroscope in °/s; an error
/// naming the line where the magnetometer reads zero.
fn scaled(capture: &Capture, i: usize, sensor: &SensorModel) -> Result<[Vector3<f64>; 3]> {
    let sample = capture.samples.at(i);
    let magnitude = sample.magnetometer.norm();
    if magnitude == 0.0 {
        return Err(Error::Parse {
            location: Location { file: capture.name.clone(), line: capture.lines.at(i), column: Some(4), field: Some("mx") },
            message: "the magnetometer reads (0, 0, 0), which cannot be normalised".to_string(),
        });
    }
    Ok([
        sample.accelerometer / sensor.accelerometer_lsb_per_g,
        sample.magnetometer / magnitude,
        sample.gyroscope / sensor.gyroscope_lsb_per_deg_s,
    ])
}

/// The means of every scaled sample of `capture` (each sensor), checking each.
fn scaled_means(capture: &Capture, sensor: &SensorModel) -> Result<[Vector3<f64>; 3]> {
    let mut sums = [Vector3::zeros(); 3];
    for i in 0..capture.len() {
        let values = scaled(capture, i, sensor)?;
        for (sum, value) in sums.iter_mut().zip(values) {
            *sum += value;
        }
    }
    Ok(sums.map(|sum| sum / capture.len() as f64))
}

/// The report's results per sample, a column each. Kept apart, no one
/// allocation is as large as the three together (80 B a sample), so after
/// the body-frame series is freed (three columns of 24 B a sample) its
/// room serves them instead of the page's memory growing by all of it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReportSamples {
    /// TRIAD angles by the report's `triad_angle` (asin), in °: theta, phi, psi.
    pub triad_deg: Vec<[f64; 3]>,
    /// Per-axis trapezoid angles, in °: theta (∫gy), phi (∫gx), psi (∫gz).
    pub trapezoid_deg: Vec<[f64; 3]>,
    /// The report's "quaternion" `[q1, q2, q3, q4]` (real parts; not unit length).
    pub quaternion: Vec<[f64; 4]>,
}

impl ReportSamples {
    /// None yet, with room for `count`.
    fn with_capacity(count: usize) -> ReportSamples {
        // The largest first, while the largest room is free.
        let quaternion = Vec::with_capacity(count);
        ReportSamples { triad_deg: Vec::with_capacity(count), trapezoid_deg: Vec::with_capacity(count), quaternion }
    }

    /// How many samples.
    pub fn len(&self) -> usize {
        self.triad_deg.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.triad_deg.is_empty()
    }
}

/// The report's error tables: TRIAD and `rad2deg(q1..q3)` against the
/// trapezoid angles, per angle theta, phi, psi.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportErrors {
    /// Table 4.1: TRIAD theta/phi/psi against trapezoid theta/phi/psi.
    pub triad: [RelativeError; 3],
    /// Table 4.2: `rad2deg(q1, q2, q3)` against trapezoid theta/phi/psi.
    pub quaternion: [RelativeError; 3],
}

/// The report preset's analysis of one capture.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportAnalysis {
    /// The analysed capture's name.
    pub capture_name: String,
    /// The capture whose means gave the offsets.
    pub calibration_name: String,
    /// The offsets applied, `ideal − mean` over the calibration capture.
    pub offsets: ReportOffsets,
    /// Time of each sample in s, the running sum of `dt` / 1000: the
    /// capture's own times, shared with it.
    pub time_s: Shared<f64>,
    /// Per-sample results.
    pub samples: ReportSamples,
    /// The error tables.
    pub errors: ReportErrors,
}

impl ReportAnalysis {
    /// The analysis without its per-sample results: what its tables show
    /// (the offsets, the errors and the sample count, from its times), for a
    /// caller that writes and draws none of them.
    pub fn tables_only(self) -> ReportAnalysis {
        ReportAnalysis { samples: ReportSamples::default(), ..self }
    }
}

/// The report's "desvio" offsets, `ideal − mean`, in the sensors' own axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportOffsets {
    /// Accelerometer offset in g (ideal (0, 0, 1)).
    pub accelerometer: Vector3<f64>,
    /// Offset of the normalised magnetometer, unitless (ideal (1, 0, 0)).
    pub magnetometer: Vector3<f64>,
    /// Gyroscope offset in °/s (ideal (0, 0, 0)).
    pub gyroscope: Vector3<f64>,
}

/// The report's column names of the per-sample results.
pub const REPORT_COLUMNS: [&str; 11] = [
    "t_s",
    "triad_theta_deg",
    "triad_phi_deg",
    "triad_psi_deg",
    "trapz_theta_deg",
    "trapz_phi_deg",
    "trapz_psi_deg",
    "quat_q1",
    "quat_q2",
    "quat_q3",
    "quat_q4",
];

/// Runs the report's steps 1–8 on `capture`, with the offsets taken from
/// `calibration` (or from `capture` itself when `None`, as the report does).
pub fn analyze(capture: &Capture, calibration: Option<&Capture>, settings: &ReportSettings) -> Result<ReportAnalysis> {
    settings.sensor.validate()?;
    // Every sample of the capture is checked first, then the calibration's.
    let own_means = scaled_means(capture, &settings.sensor)?;
    let calibration = calibration.unwrap_or(capture);
    let [accelerometer, magnetometer, gyroscope] =
        if std::ptr::eq(calibration, capture) { own_means } else { scaled_means(calibration, &settings.sensor)? };
    let offsets = ReportOffsets {
        accelerometer: Vector3::new(0.0, 0.0, 1.0) - accelerometer,
        magnetometer: Vector3::new(1.0, 0.0, 0.0) - magnetometer,
        gyroscope: -gyroscope,
    };

    let maps = &settings.maps;
    // The reference triad is the same for every sample: built once.
    let reference = report_reference_triad();
    let mut samples = ReportSamples::with_capacity(capture.len());
    let mut trapezoid = [0.0f64; 3];
    let mut previous = Vector3::zeros();
    for i in 0..capture.len() {
        let [accelerometer, magnetometer, gyroscope] = scaled(capture, i, &settings.sensor)?;
        let accelerometer = maps.accelerometer.apply(&(accelerometer + offsets.accelerometer));
        let magnetometer = maps.magnetometer.apply(&(magnetometer + offsets.magnetometer));
        let gyroscope = maps.gyroscope.apply(&(gyroscope + offsets.gyroscope));

        let rotation = report_triad_rows(&accelerometer, &magnetometer).map(|body| body * reference).ok_or_else(|| {
            Error::Analysis(format!(
                "{}: line {}: the accelerometer and magnetometer are parallel, so TRIAD is undefined",
                capture.name,
                capture.lines.at(i)
            ))
        })?;

        if i > 0 {
            let interval = capture.time_s[i] - capture.time_s[i - 1];
            // theta from y, phi from x, psi from z, as the report names them.
            for (slot, axis) in [(0, 1), (1, 0), (2, 2)] {
                trapezoid[slot] += 0.5 * (gyroscope[axis] + previous[axis]) * interval;
            }
        }
        previous = gyroscope;

        samples.triad_deg.push(report_triad_angles(&rotation));
        samples.trapezoid_deg.push(trapezoid);
        samples.quaternion.push(report_quaternion(&rotation));
    }

    let errors = ReportErrors {
        triad: [0, 1, 2].map(|k| relative_error_of(samples.triad_deg.iter().zip(&samples.trapezoid_deg).map(|(t, z)| (t[k], z[k])))),
        quaternion: [0, 1, 2]
            .map(|k| relative_error_of(samples.quaternion.iter().zip(&samples.trapezoid_deg).map(|(q, z)| (q[k].to_degrees(), z[k])))),
    };

    Ok(ReportAnalysis {
        capture_name: capture.name.clone(),
        calibration_name: calibration.name.clone(),
        offsets,
        time_s: capture.time_s.clone(),
        samples,
        errors,
    })
}

/// The report's TRIAD: `t1 = a` (not normalised), reference vectors
/// `An = (0, 0, 1)`, `Mn = (0, 1, 0)`, and `R = BT · NTᵀ` with the triads as rows.
pub fn report_triad(accelerometer: &Vector3<f64>, magnetometer: &Vector3<f64>) -> Option<Matrix3<f64>> {
    Some(report_triad_rows(accelerometer, magnetometer)? * report_reference_triad())
}

/// `NTᵀ`: the transposed triad of the report's reference vectors.
fn report_reference_triad() -> Matrix3<f64> {
    let reference = report_triad_rows(&Vector3::new(0.0, 0.0, 1.0), &Vector3::new(0.0, 1.0, 0.0));
    // Two unit vectors at right angles: their triad always exists.
    reference.unwrap_or_else(Matrix3::identity).transpose()
}

fn report_triad_rows(primary: &Vector3<f64>, secondary: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let t1 = *primary;
    let t2 = primary.cross(secondary).try_normalize(0.0)?;
    let t3 = t1.cross(&t2).try_normalize(0.0)?;
    Some(Matrix3::from_rows(&[t1.transpose(), t2.transpose(), t3.transpose()]))
}

/// MATLAB's `asin` for a real argument, real part only: ±π/2 beyond ±1.
fn real_asin(x: f64) -> f64 {
    x.clamp(-1.0, 1.0).asin()
}

/// The report's `triad_angle` ("Matriz 123"), in °: `[theta, phi, psi]` with
/// `phi = asin(R31)`, `psi = −asin(R32 / cos phi)`, `theta = −asin(R21 / cos phi)`.
pub fn report_triad_angles(r: &Matrix3<f64>) -> [f64; 3] {
    let phi = real_asin(r[(2, 0)]);
    let cos_phi = phi.cos();
    let psi = -real_asin(r[(2, 1)] / cos_phi);
    let theta = -real_asin(r[(1, 0)] / cos_phi);
    [theta.to_degrees(), phi.to_degrees(), psi.to_degrees()]
}

/// The report's quaternion `[q1, q2, q3, q4]` from its TRIAD matrix:
/// `alpha = acos((tr R − 1)/2)`, `v = (R23 − R32, R31 − R13, R12 − R21)·sin(alpha/2)`,
/// `q4 = cos(alpha/2)`, keeping MATLAB's real parts where the acos argument
/// leaves [−1, 1] (as MATLAB's `acos` does).
pub fn report_quaternion(r: &Matrix3<f64>) -> [f64; 4] {
    let c = (r.trace() - 1.0) / 2.0;
    let v = Vector3::new(r[(1, 2)] - r[(2, 1)], r[(2, 0)] - r[(0, 2)], r[(0, 1)] - r[(1, 0)]);
    let (vector_factor, q4) = if c > 1.0 {
        // acos(c) = i·acosh(c): sin(alpha/2) is imaginary, cos(alpha/2) = cosh(acosh(c)/2).
        (0.0, (c.acosh() / 2.0).cosh())
    } else if c < -1.0 {
        // acos(c) = π − i·acosh(−c): sin(alpha/2) = cosh(acosh(−c)/2), cos(alpha/2) is imaginary.
        (((-c).acosh() / 2.0).cosh(), 0.0)
    } else {
        let alpha = c.acos();
        ((alpha / 2.0).sin(), (alpha / 2.0).cos())
    };
    [v.x * vector_factor, v.y * vector_factor, v.z * vector_factor, q4]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn quaternion_keeps_matlab_real_parts_outside_the_acos_domain() {
        // trace 4.2 → c = 1.6 > 1: vector part 0, q4 = cosh(acosh(1.6)/2).
        let above = Matrix3::from_diagonal(&Vector3::new(1.4, 1.4, 1.4));
        let q = report_quaternion(&above);
        assert_eq!(&q[..3], &[0.0, 0.0, 0.0]);
        assert_relative_eq!(q[3], ((1.6f64 + (1.6f64 * 1.6 - 1.0).sqrt()).ln() / 2.0).cosh(), epsilon = 1e-12);
        // trace −1.6 → c = −1.3 < −1: q4 = 0, v scaled by cosh(acosh(1.3)/2).
        let mut below = Matrix3::from_diagonal(&Vector3::new(1.0, -1.3, -1.3));
        below[(1, 2)] = 0.1;
        let q = report_quaternion(&below);
        assert_eq!(q[3], 0.0);
        assert_relative_eq!(q[0], 0.1 * (1.3f64.acosh() / 2.0).cosh(), epsilon = 1e-12);
    }

    #[test]
    fn quaternion_of_identity_has_no_vector_part() {
        assert_eq!(report_quaternion(&Matrix3::identity()), [0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn angles_of_a_level_board_are_zero() {
        // A level board reads a = (0, 0, 1) and m = (0, 1, 0) after the report's
        // alignment: its TRIAD matrix is the identity.
        let r = report_triad(&Vector3::new(0.0, 0.0, 1.0), &Vector3::new(0.0, 1.0, 0.0)).unwrap();
        assert_relative_eq!(r, Matrix3::identity(), epsilon = 1e-15);
        assert_eq!(report_triad_angles(&r), [0.0, 0.0, 0.0]);
    }
}
