//! Comparing attitude series: the report's relative-error study, and
//! attitude errors in degrees.

use std::f64::consts::FRAC_1_SQRT_2;

use nalgebra::{Unit, UnitQuaternion, Vector3};

use crate::attitude::{EulerAngles, EulerSequence};
use crate::stats;

/// The report's error statistic for one angle: `e_i = |x_i − b_i| / |b_i|`
/// (0 where `b_i = 0`), its mean and its MATLAB mode. Ratios, not percent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeError {
    /// Mean of `e` (a ratio; the report prints it with a "%").
    pub mean: f64,
    /// MATLAB `mode(e)`: the most frequent value, ties to the smallest.
    pub mode: f64,
}

/// The report's relative-error study of `estimate` against `reference`.
pub fn relative_error(estimate: &[f64], reference: &[f64]) -> RelativeError {
    relative_error_of(estimate.iter().copied().zip(reference.iter().copied()))
}

/// [`relative_error`] over `(estimate, reference)` pairs as they come.
pub fn relative_error_of(pairs: impl Iterator<Item = (f64, f64)>) -> RelativeError {
    let mut errors: Vec<f64> = pairs.map(|(x, b)| if b == 0.0 { 0.0 } else { (x - b).abs() / b.abs() }).collect();
    let mean = stats::mean(&errors);
    RelativeError { mean, mode: stats::matlab_mode_in_place(&mut errors).unwrap_or(0.0) }
}

/// An angle in degrees wrapped to (−180, 180].
pub fn wrap_degrees(angle: f64) -> f64 {
    // A difference of two wrapped angles is at most one turn away: no
    // division (a remainder is a slow library call in wasm).
    let wrapped = if angle > -180.0 && angle <= 180.0 {
        angle
    } else if angle > 180.0 && angle <= 540.0 {
        angle - 360.0
    } else if angle <= -180.0 && angle > -540.0 {
        angle + 360.0
    } else {
        (angle + 180.0).rem_euclid(360.0) - 180.0
    };
    if wrapped == -180.0 {
        180.0
    } else {
        wrapped
    }
}

/// Error statistics of one Euler angle, in degrees, after wrapping.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisError {
    /// Mean absolute error, in °.
    pub mean_absolute_deg: f64,
    /// Root-mean-square error, in °.
    pub rmse_deg: f64,
    /// Largest absolute error, in °.
    pub max_deg: f64,
}

/// Statistics of a non-negative angle series, in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AngleStats {
    /// Mean, in °.
    pub mean_deg: f64,
    /// Root mean square, in °.
    pub rms_deg: f64,
    /// Median, in °.
    pub median_deg: f64,
    /// 95th percentile, in °.
    pub p95_deg: f64,
    /// Maximum, in °.
    pub max_deg: f64,
}

/// Angles given in rad, gathered in degrees for [`AngleStats`]: their sum,
/// sum of squares and largest kept as they come (in double precision, from
/// each angle as computed), so that finishing reads them again only to find
/// the quantiles (by selection, O(n)). For those the angles are kept in
/// single precision: a pass compares a million samples three ways, and 12
/// MB instead of 24 is much of what bounds a page's memory then. A median
/// or 95th percentile moves by at most 6·10⁻⁸ of itself (10⁻⁷ ° at 2°),
/// what the packed attitudes carry, and far below what the tables print.
/// (Each is kept as the integer that orders as it does, which selection
/// compares faster.)
#[derive(Debug)]
struct AngleSeries {
    degrees: Vec<stats::OrderedF32>,
    sum: f64,
    squares: f64,
    max: f64,
}

impl AngleSeries {
    fn with_capacity(samples: usize) -> Self {
        AngleSeries { degrees: Vec::with_capacity(samples), sum: 0.0, squares: 0.0, max: f64::NEG_INFINITY }
    }

    fn push(&mut self, radians: f64) {
        let degrees = radians.to_degrees();
        self.sum += degrees;
        self.squares += degrees * degrees;
        // A comparison rather than `f64::max`, a library call in wasm (a
        // NaN is passed over either way).
        if degrees > self.max {
            self.max = degrees;
        }
        self.degrees.push(stats::OrderedF32::from(degrees as f32));
    }

    fn finish(mut self) -> AngleStats {
        if self.degrees.is_empty() {
            return AngleStats::default();
        }
        let n = self.degrees.len() as f64;
        let [median_deg, p95_deg] = stats::percentiles_in_place(&mut self.degrees, [50.0, 95.0]);
        AngleStats { mean_deg: self.sum / n, rms_deg: (self.squares / n).sqrt(), median_deg, p95_deg, max_deg: self.max }
    }
}

/// How far one attitude series is from another.
#[derive(Debug, Clone, PartialEq)]
pub struct AttitudeComparison {
    /// Per Euler angle (roll, pitch, yaw) in the chosen sequence, wrapped.
    pub axes: [AxisError; 3],
    /// The total rotation angle between the two attitudes.
    pub total: AngleStats,
    /// The part of the error about the vertical (heading).
    pub heading: AngleStats,
    /// The rest of the error (inclination: tilt of the vertical).
    pub inclination: AngleStats,
}

/// The angle of the rotation between two attitudes, in rad, in [0, π].
pub fn total_angle(estimate: &UnitQuaternion<f64>, reference: &UnitQuaternion<f64>) -> f64 {
    error_angles(estimate, reference, &Vector3::z_axis()).0
}

/// Splits the error between two body → reference attitudes into heading
/// (about `vertical`, a reference-frame direction) and inclination, as the
/// BROAD benchmark does: with the error rotation `q_e = estimate ⊗ reference⁻¹`
/// written in the reference frame, heading = `2·atan2(|q_e·v|, |w|)` and
/// inclination = `2·acos(√(w² + (q_e·v)²))`. Both in rad.
pub fn heading_inclination(estimate: &UnitQuaternion<f64>, reference: &UnitQuaternion<f64>, vertical: &Unit<Vector3<f64>>) -> (f64, f64) {
    let (_, heading, inclination) = error_angles(estimate, reference, vertical);
    (heading, inclination)
}

/// The total error angle `2·atan2(|q_e.xyz|, |w|)` with its heading and
/// inclination parts (see [`heading_inclination`]), from one error
/// rotation; in rad.
///
/// Each is computed as `2·asin` of its half-angle's sine where that is at
/// most √½ (an angle up to 90°, where asin is well conditioned and costs
/// two thirds of an atan2 in the page's module, a third natively), else by
/// the formula above: for the unit error
/// quaternion `sin(total/2) = |v|`, `sin(heading/2) = |v·u| / √(w² + (v·u)²)`
/// and `sin(inclination/2) = |v − (v·u)u|`, the part of `v` across the
/// vertical `u` (which also keeps a small inclination exact, where
/// `acos(√(w² + (v·u)²))` of a number near 1 would not).
pub fn error_angles(estimate: &UnitQuaternion<f64>, reference: &UnitQuaternion<f64>, vertical: &Unit<Vector3<f64>>) -> (f64, f64, f64) {
    let error = estimate * reference.inverse();
    let w = error.scalar().abs();
    let vector = error.vector();
    let along = vector.dot(vertical);
    let length = vector.norm();
    let total = twice_asin_or(length, || 2.0 * length.atan2(w));
    let heading = twice_asin_or(along.abs() / (w * w + along * along).sqrt(), || 2.0 * along.abs().atan2(w));
    let across = (vector - vertical.into_inner() * along).norm();
    let inclination = twice_asin_or(across, || 2.0 * (w * w + along * along).sqrt().min(1.0).acos());
    (total, heading, inclination)
}

/// `2·asin(sine)` for a sine up to √½, else (NaN included) `otherwise`.
fn twice_asin_or(sine: f64, otherwise: impl Fn() -> f64) -> f64 {
    if sine <= FRAC_1_SQRT_2 {
        2.0 * sine.asin()
    } else {
        otherwise()
    }
}

impl AttitudeComparison {
    /// A series compared with itself (a method sharing the reference's
    /// series): every error zero. Computing them would give only the
    /// rounding of `q ⊗ q⁻¹`, some 10⁻¹⁴ °, at the cost of a comparison.
    pub fn identical() -> AttitudeComparison {
        let zero = AngleStats::default();
        AttitudeComparison { axes: [AxisError::default(); 3], total: zero, heading: zero, inclination: zero }
    }
}

/// Compares two attitude series sample by sample. Both must have the same length.
pub fn compare_attitudes(
    estimate: &[UnitQuaternion<f64>],
    reference: &[UnitQuaternion<f64>],
    sequence: EulerSequence,
    vertical: &Unit<Vector3<f64>>,
) -> AttitudeComparison {
    let euler = |series: &[UnitQuaternion<f64>]| series.iter().map(|q| EulerAngles::from_quaternion(q, sequence)).collect::<Vec<_>>();
    compare_series(estimate, &euler(estimate), reference, &euler(reference), vertical)
}

/// [`compare_attitudes`] with both series' Euler angles (rad, one sequence)
/// already computed, as the preset has them.
pub fn compare_series(
    estimate: &[UnitQuaternion<f64>],
    estimate_euler: &[EulerAngles],
    reference: &[UnitQuaternion<f64>],
    reference_euler: &[EulerAngles],
    vertical: &Unit<Vector3<f64>>,
) -> AttitudeComparison {
    let mut sums = ComparisonSums::with_capacity(estimate.len().min(reference.len()), Some(vertical));
    for (((a, b), ea), eb) in estimate.iter().zip(reference).zip(estimate_euler).zip(reference_euler) {
        sums.add(a, ea, b, eb);
    }
    sums.finish()
}

/// An [`AttitudeComparison`] built one sample at a time: the per-axis Euler
/// errors as running sums, and the rotation errors (total, heading and
/// inclination, split about `vertical`) kept for their quantiles, when a
/// vertical is given (else left at zero).
#[derive(Debug)]
pub(crate) struct ComparisonSums {
    axes: [AxisSums; 3],
    vertical: Option<Unit<Vector3<f64>>>,
    totals: AngleSeries,
    headings: AngleSeries,
    inclinations: AngleSeries,
}

impl ComparisonSums {
    /// Room for `samples` samples.
    pub(crate) fn with_capacity(samples: usize, vertical: Option<&Unit<Vector3<f64>>>) -> Self {
        let room = if vertical.is_some() { samples } else { 0 };
        ComparisonSums {
            axes: [AxisSums::default(); 3],
            vertical: vertical.copied(),
            totals: AngleSeries::with_capacity(room),
            headings: AngleSeries::with_capacity(room),
            inclinations: AngleSeries::with_capacity(room),
        }
    }

    /// One sample: the estimate and the reference, as attitudes and as
    /// Euler angles (rad, one sequence).
    pub(crate) fn add(
        &mut self,
        estimate: &UnitQuaternion<f64>,
        estimate_euler: &EulerAngles,
        reference: &UnitQuaternion<f64>,
        reference_euler: &EulerAngles,
    ) {
        let errors = self.vertical().map(|vertical| error_angles(estimate, reference, &vertical));
        self.add_measured(estimate_euler, reference_euler, errors);
    }

    /// The vertical the rotation errors are split about, when they are kept.
    pub(crate) fn vertical(&self) -> Option<Unit<Vector3<f64>>> {
        self.vertical
    }

    /// [`ComparisonSums::add`] with the sample's rotation errors already
    /// computed by [`error_angles`] about [`ComparisonSums::vertical`]
    /// (`None` when there is none), as a pass computing many samples at
    /// once gives them: the same sums, added in the same order.
    pub(crate) fn add_measured(&mut self, estimate_euler: &EulerAngles, reference_euler: &EulerAngles, errors: Option<(f64, f64, f64)>) {
        let (ea, eb) = (estimate_euler.degrees(), reference_euler.degrees());
        for (axis, sums) in self.axes.iter_mut().enumerate() {
            sums.add(wrap_degrees(ea[axis] - eb[axis]));
        }
        if let Some((total, heading, inclination)) = errors {
            self.totals.push(total);
            self.headings.push(heading);
            self.inclinations.push(inclination);
        }
    }

    pub(crate) fn finish(self) -> AttitudeComparison {
        AttitudeComparison {
            axes: self.axes.map(AxisSums::finish),
            total: self.totals.finish(),
            heading: self.headings.finish(),
            inclination: self.inclinations.finish(),
        }
    }
}

/// Running sums of one axis' errors, in °, for [`AxisError`].
#[derive(Debug, Clone, Copy, Default)]
struct AxisSums {
    count: usize,
    absolute: f64,
    squares: f64,
    max: f64,
}

impl AxisSums {
    fn add(&mut self, error_deg: f64) {
        let size = error_deg.abs();
        self.count += 1;
        self.absolute += size;
        self.squares += error_deg * error_deg;
        if size > self.max {
            self.max = size;
        }
    }

    fn finish(self) -> AxisError {
        let n = self.count.max(1) as f64;
        AxisError { mean_absolute_deg: self.absolute / n, rmse_deg: (self.squares / n).sqrt(), max_deg: self.max }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn angle_statistics_kept_as_they_come_match_a_sorted_copy() {
        // Angles in rad, spread and with repeats; their degrees sorted give
        // every statistic independently.
        let radians: Vec<f64> = (0..10_001).map(|i| ((i * 7919) % 1000) as f64 * 1e-3 + (i % 3) as f64 * 0.5).collect();
        let mut series = AngleSeries::with_capacity(radians.len());
        radians.iter().for_each(|&r| series.push(r));
        let stats = series.finish();
        let mut degrees: Vec<f64> = radians.iter().map(|r| r.to_degrees()).collect();
        let n = degrees.len() as f64;
        // The same additions in the same order: equal to the bit.
        assert_eq!(stats.mean_deg, degrees.iter().sum::<f64>() / n);
        assert_eq!(stats.rms_deg, (degrees.iter().map(|d| d * d).sum::<f64>() / n).sqrt());
        degrees.sort_by(f64::total_cmp);
        assert_eq!(stats.max_deg, degrees[degrees.len() - 1]);
        // 10 001 values: the median is the 5001st, the 95th percentile the
        // 9501st, as kept for them (in single precision).
        assert_eq!(stats.median_deg, f64::from(degrees[5000] as f32));
        assert_eq!(stats.p95_deg, f64::from(degrees[9500] as f32));
        assert!((stats.median_deg - degrees[5000]).abs() <= 6e-8 * degrees[5000]);
        assert_eq!(AngleSeries::with_capacity(0).finish(), AngleStats::default());
    }

    #[test]
    fn wrapping_keeps_the_short_way_round() {
        assert_eq!(wrap_degrees(190.0), -170.0);
        assert_eq!(wrap_degrees(-190.0), 170.0);
        assert_eq!(wrap_degrees(180.0), 180.0);
        assert_eq!(wrap_degrees(-180.0), 180.0);
        assert_eq!(wrap_degrees(720.5), 0.5);
        // One turn either way without a division, the same answers.
        assert_eq!(wrap_degrees(539.5), 179.5);
        assert_eq!(wrap_degrees(-539.5), -179.5);
        assert_eq!(wrap_degrees(540.0), 180.0);
        assert_eq!(wrap_degrees(-540.0), 180.0);
        assert_eq!(wrap_degrees(-180.25), 179.75);
        assert!(wrap_degrees(f64::NAN).is_nan());
    }

    #[test]
    fn relative_error_skips_zero_references() {
        let error = relative_error(&[1.0, 3.0, 5.0], &[0.0, 2.0, 4.0]);
        assert_relative_eq!(error.mean, (0.0 + 0.5 + 0.25) / 3.0);
        assert_eq!(error.mode, 0.0);
    }

    #[test]
    fn error_angles_by_asin_agree_with_the_plain_formulas_and_keep_small_tilts() {
        let up = Vector3::z_axis();
        let reference = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0);
        // Errors on both sides of 90° (where each angle leaves asin for the
        // plain formula), about axes from the vertical to the horizontal.
        let right = std::f64::consts::FRAC_PI_2;
        for angle in [1e-6f64, 0.01, 0.5, 1.5, right - 1e-4, right + 1e-4, 2.0, 3.0, std::f64::consts::PI - 1e-5] {
            for axis in [Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.3, -0.4, 0.8), Vector3::new(1.0, 0.5, 0.0)] {
                let estimate: UnitQuaternion<f64> = UnitQuaternion::from_scaled_axis(axis.normalize() * angle) * reference;
                let error = estimate * reference.inverse();
                let (w, v) = (error.scalar().abs(), error.vector());
                let along = v.dot(&up);
                let (total, heading, inclination) = error_angles(&estimate, &reference, &up);
                assert_relative_eq!(total, 2.0 * v.norm().atan2(w), epsilon = 1e-12);
                assert_relative_eq!(heading, 2.0 * along.abs().atan2(w), epsilon = 1e-12);
                // The plain inclination is acos of a number near 1: good to 10⁻⁸ only.
                assert_relative_eq!(inclination, 2.0 * (w * w + along * along).sqrt().min(1.0).acos(), epsilon = 1e-7);
            }
        }
        // A tilt of 10⁻⁹ rad, which acos(√(w² + (v·u)²)) would round away.
        let tilted = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 1e-9) * reference;
        assert_relative_eq!(error_angles(&tilted, &reference, &up).2, 1e-9, max_relative = 1e-6);
    }

    #[test]
    fn heading_and_inclination_split_a_pure_yaw_and_a_pure_tilt() {
        let up = Vector3::z_axis();
        let reference = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0);
        let yawed = UnitQuaternion::from_axis_angle(&up, 0.4) * reference;
        let (heading, inclination) = heading_inclination(&yawed, &reference, &up);
        assert_relative_eq!(heading, 0.4, epsilon = 1e-12);
        assert_relative_eq!(inclination, 0.0, epsilon = 1e-7);
        let tilted = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.25) * reference;
        let (heading, inclination) = heading_inclination(&tilted, &reference, &up);
        assert_relative_eq!(heading, 0.0, epsilon = 1e-12);
        assert_relative_eq!(inclination, 0.25, epsilon = 1e-12);
        assert_relative_eq!(total_angle(&tilted, &reference), 0.25, epsilon = 1e-12);
    }
}
