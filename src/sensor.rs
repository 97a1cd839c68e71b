//! The sensor model: scale factors and axis maps from raw counts to the body
//! frame (the gyroscope's axes).

use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix3, Vector3};

use crate::capture::{Capture, RawSample, Samples};
use crate::error::{Error, Result};

/// Scale factors of the three chips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// Accelerometer counts per g. Default 256 (ADXL345, full resolution).
    pub accelerometer_lsb_per_g: f64,
    /// Magnetometer counts per gauss. Default 1090 (HMC5883L, default gain).
    pub magnetometer_lsb_per_gauss: f64,
    /// Gyroscope counts per °/s. Default 14.375 (ITG-3200).
    pub gyroscope_lsb_per_deg_s: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        SensorModel { accelerometer_lsb_per_g: 256.0, magnetometer_lsb_per_gauss: 1090.0, gyroscope_lsb_per_deg_s: 14.375 }
    }
}

impl SensorModel {
    /// Checks that every scale factor is a positive finite number.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("accelerometer scale (LSB/g)", self.accelerometer_lsb_per_g),
            ("magnetometer scale (LSB/gauss)", self.magnetometer_lsb_per_gauss),
            ("gyroscope scale (LSB per °/s)", self.gyroscope_lsb_per_deg_s),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::setting(name, format!("expected a positive number, found {value}")));
            }
        }
        Ok(())
    }
}

/// A signed permutation of axes: `body[i] = sign[i] · sensor[axis[i]]`.
///
/// Written as the body axes in terms of the sensor's: `(x, -y, -z)` means
/// body x = sensor x, body y = −sensor y, body z = −sensor z.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AxisMap {
    axis: [usize; 3],
    negative: [bool; 3],
}

impl AxisMap {
    /// The identity map `(x, y, z)`.
    pub const IDENTITY: AxisMap = AxisMap { axis: [0, 1, 2], negative: [false; 3] };

    /// A map from the sensor axis index (0 = x, 1 = y, 2 = z) and sign of each body axis.
    pub fn try_new(axis: [usize; 3], negative: [bool; 3]) -> Result<AxisMap> {
        let mut seen = [false; 3];
        for &a in &axis {
            if a > 2 || seen[a] {
                return Err(Error::setting("axis map", "each of x, y and z must appear exactly once"));
            }
            seen[a] = true;
        }
        Ok(AxisMap { axis, negative })
    }

    /// Applies the map to a sensor-frame vector.
    #[inline(always)]
    pub fn apply(&self, sensor: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|i, _| if self.negative[i] { -sensor[self.axis[i]] } else { sensor[self.axis[i]] })
    }

    /// The inverse map, body → sensor axes.
    pub fn inverse(&self) -> AxisMap {
        let mut axis = [0; 3];
        let mut negative = [false; 3];
        for i in 0..3 {
            axis[self.axis[i]] = i;
            negative[self.axis[i]] = self.negative[i];
        }
        AxisMap { axis, negative }
    }

    /// The map as a matrix `M` with `body = M · sensor`.
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|row, column| match (self.axis[row] == column, self.negative[row]) {
            (true, false) => 1.0,
            (true, true) => -1.0,
            _ => 0.0,
        })
    }

    /// For each body axis, the sensor axis it reads (0 = x, 1 = y, 2 = z)
    /// and its sign (±1): `body[i] = sign[i] · sensor[axis[i]]`.
    pub fn signed_axes(&self) -> ([usize; 3], [f64; 3]) {
        (self.axis, self.negative.map(|n| if n { -1.0 } else { 1.0 }))
    }

    /// +1 for a rotation, −1 for a reflection.
    pub fn determinant(&self) -> f64 {
        self.matrix().determinant()
    }

    /// The same axes with every sign flipped.
    pub fn negated(&self) -> AxisMap {
        AxisMap { axis: self.axis, negative: self.negative.map(|n| !n) }
    }

    /// All 48 signed permutations.
    pub fn all() -> Vec<AxisMap> {
        const PERMUTATIONS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
        let mut maps = Vec::with_capacity(48);
        for axis in PERMUTATIONS {
            for signs in 0..8u8 {
                maps.push(AxisMap { axis, negative: [signs & 1 != 0, signs & 2 != 0, signs & 4 != 0] });
            }
        }
        maps
    }

    /// The 24 signed permutations that are rotations (determinant +1).
    pub fn rotations() -> Vec<AxisMap> {
        AxisMap::all().into_iter().filter(|map| map.determinant() > 0.0).collect()
    }
}

impl fmt::Display for AxisMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const NAMES: [&str; 3] = ["x", "y", "z"];
        write!(f, "(")?;
        for i in 0..3 {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{}{}", if self.negative[i] { "-" } else { "" }, NAMES[self.axis[i]])?;
        }
        write!(f, ")")
    }
}

impl FromStr for AxisMap {
    type Err = Error;

    /// Reads `x,-y,-z`, `(x, -y, -z)` or `x -y -z`.
    fn from_str(text: &str) -> Result<AxisMap> {
        let invalid = || Error::setting("axis map", format!("expected three signed axes such as `x,-y,-z`, found `{text}`"));
        let cleaned: String = text.chars().map(|c| if c == '−' { '-' } else { c }).collect();
        let parts: Vec<&str> = cleaned
            .trim()
            .trim_start_matches('(')
            .trim_end_matches(')')
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|part| !part.is_empty())
            .collect();
        if parts.len() != 3 {
            return Err(invalid());
        }
        let mut axis = [0; 3];
        let mut negative = [false; 3];
        for (i, part) in parts.iter().enumerate() {
            let (sign, name) = match part.strip_prefix('-') {
                Some(rest) => (true, rest),
                None => (false, part.strip_prefix('+').unwrap_or(part)),
            };
            axis[i] = match name.to_ascii_lowercase().as_str() {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                _ => return Err(invalid()),
            };
            negative[i] = sign;
        }
        AxisMap::try_new(axis, negative).map_err(|_| invalid())
    }
}

/// One axis map per chip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisMaps {
    /// Accelerometer → body. Default `(x, -y, -z)`.
    pub accelerometer: AxisMap,
    /// Magnetometer → body. Default `(-y, x, z)`.
    pub magnetometer: AxisMap,
    /// Gyroscope → body. Default identity: the body frame is the gyroscope's.
    pub gyroscope: AxisMap,
}

impl Default for AxisMaps {
    /// The corrected maps, which agree with the gyroscope (the alignment check shows it).
    fn default() -> Self {
        AxisMaps {
            accelerometer: AxisMap { axis: [0, 1, 2], negative: [false, true, true] },
            magnetometer: AxisMap { axis: [1, 0, 2], negative: [true, false, false] },
            gyroscope: AxisMap::IDENTITY,
        }
    }
}

impl AxisMaps {
    /// The lab report's maps: accelerometer `(x, -y, z)` (a reflection),
    /// magnetometer `(y, -x, z)`.
    pub fn report() -> Self {
        AxisMaps {
            accelerometer: AxisMap { axis: [0, 1, 2], negative: [false, true, false] },
            magnetometer: AxisMap { axis: [1, 0, 2], negative: [false, true, false] },
            gyroscope: AxisMap::IDENTITY,
        }
    }
}

/// A capture in physical units in the body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySeries {
    /// Time of each sample, in s: the capture's, shared rather than copied.
    pub time_s: crate::Shared<f64>,
    /// Specific force in g, body frame.
    pub accelerometer: Vec<Vector3<f64>>,
    /// Magnetic field in gauss, body frame.
    pub magnetometer: Vec<Vector3<f64>>,
    /// Angular rate in rad/s, body frame.
    pub gyroscope: Vec<Vector3<f64>>,
}

/// One sample's counts in physical units in the body frame: specific force
/// in g, magnetic field in gauss, angular rate in rad/s.
#[inline(always)]
pub fn body_sample(sample: &RawSample, model: &SensorModel, maps: &AxisMaps) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    (
        maps.accelerometer.apply(&(sample.accelerometer / model.accelerometer_lsb_per_g)),
        maps.magnetometer.apply(&(sample.magnetometer / model.magnetometer_lsb_per_gauss)),
        maps.gyroscope.apply(&(sample.gyroscope * (1.0f64.to_radians() / model.gyroscope_lsb_per_deg_s))),
    )
}

impl BodySeries {
    /// Scales a capture's counts and maps every sensor into the body frame.
    pub fn from_capture(capture: &Capture, model: &SensorModel, maps: &AxisMaps) -> Result<BodySeries> {
        BodySeries::from_samples(&capture.samples, capture.time_s.clone(), model, maps)
    }

    /// [`BodySeries::from_capture`] from a capture's samples and times (s).
    pub fn from_samples(samples: &Samples, time_s: crate::Shared<f64>, model: &SensorModel, maps: &AxisMaps) -> Result<BodySeries> {
        model.validate()?;
        let mut series = BodySeries {
            time_s,
            accelerometer: Vec::with_capacity(samples.len()),
            magnetometer: Vec::with_capacity(samples.len()),
            gyroscope: Vec::with_capacity(samples.len()),
        };
        // The counts alone: the times are given.
        for i in 0..samples.len() {
            let (accelerometer, magnetometer, gyroscope) = body_sample(&samples.sensors_at(i), model, maps);
            series.accelerometer.push(accelerometer);
            series.magnetometer.push(magnetometer);
            series.gyroscope.push(gyroscope);
        }
        Ok(series)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_parse_and_print() {
        let map: AxisMap = "(-y, x, z)".parse().unwrap();
        assert_eq!(map, AxisMaps::default().magnetometer);
        assert_eq!(map.to_string(), "(-y, x, z)");
        assert_eq!("x -y -z".parse::<AxisMap>().unwrap(), AxisMaps::default().accelerometer);
        assert!("x,x,z".parse::<AxisMap>().is_err());
        assert!("x,y".parse::<AxisMap>().is_err());
        assert!("x,y,w".parse::<AxisMap>().is_err());
    }

    #[test]
    fn report_accelerometer_map_is_a_reflection() {
        assert_eq!(AxisMaps::report().accelerometer.determinant(), -1.0);
        assert_eq!(AxisMaps::report().magnetometer.determinant(), 1.0);
        assert_eq!(AxisMaps::default().accelerometer.determinant(), 1.0);
        assert_eq!(AxisMaps::default().magnetometer.determinant(), 1.0);
    }

    #[test]
    fn map_matrix_inverse_and_counts() {
        let v = Vector3::new(1.0, 2.0, 3.0);
        for map in AxisMap::all() {
            assert_eq!(map.matrix() * v, map.apply(&v));
            assert_eq!(map.inverse().apply(&map.apply(&v)), v);
        }
        assert_eq!(AxisMap::all().len(), 48);
        assert_eq!(AxisMap::rotations().len(), 24);
        let map: AxisMap = "(-y, x, z)".parse().unwrap();
        assert_eq!(map.apply(&v), Vector3::new(-2.0, 1.0, 3.0));
    }
}
