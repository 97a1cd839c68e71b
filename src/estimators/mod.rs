//! Attitude estimators, all of one shape.
//!
//! An estimator has settings (a struct with a documented `Default`, every
//! field in physical units), a state, and a per-sample
//! [`Estimator::update`] taking one [`Sample`] (gyroscope in rad/s,
//! accelerometer in g, magnetometer in gauss, all in the body frame, and the
//! interval since the previous sample in s). After each update it reports its
//! attitude (body → reference, the frame measured at the start, see
//! [`References`]), its [`Flags`] and its gyroscope-bias estimate.
//! [`run_online`] is the batch wrapper over the per-sample update. Offline
//! estimators, which need the whole capture, produce the same [`Estimate`].
//!
//! [`Method`] is one row of the method table (`table.rs`): key, label,
//! colour, settings with ranges, and how to run it. The corrected preset,
//! the CLI, the page and live capture all go through that table.

mod complementary;
pub mod handoff;
mod madgwick;
mod settings;
mod smoother;
mod strapdown;
mod table;
mod trapezoid;
mod triad;
mod vqf;

pub use complementary::{Complementary, ComplementarySettings};
pub use madgwick::{Madgwick, MadgwickSettings};
pub use settings::{MethodSettings, Setting, SettingInfo, Tunable};
pub use smoother::{Smoother, SmootherSettings};
pub use strapdown::{strapdown_step, strapdown_turn, Strapdown};
pub use table::{Context, Inputs, Method, MethodInfo, Online, Run, EULER};
pub use trapezoid::Trapezoid;
pub use triad::{far_enough_apart, Triad, MIN_ANGLE_DEG as TRIAD_MIN_ANGLE_DEG};
pub use vqf::{Vqf, VqfSettings};

use nalgebra::{Unit, UnitQuaternion, Vector3};

use crate::attitude::{Attitudes, EulerAngles, PackedQuaternion};
use crate::sensor::BodySeries;
use crate::Shared;

/// One sample of the three sensors in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Angular rate, in rad/s.
    pub gyroscope: Vector3<f64>,
    /// Specific force, in g.
    pub accelerometer: Vector3<f64>,
    /// Magnetic field, in gauss.
    pub magnetometer: Vector3<f64>,
    /// Time since the previous sample, in s (0 for the first).
    pub interval_s: f64,
}

/// What an estimator noticed at a sample. Each is `false` for methods that
/// never look.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Flags {
    /// The board is at rest (the bias estimate is being refined).
    pub rest: bool,
    /// The magnetic field is disturbed: the magnetometer is not trusted.
    pub magnetic_disturbance: bool,
    /// The accelerometer was left out (the board accelerating).
    pub accelerometer_rejected: bool,
}

/// The reference frame: "up" and the magnetic field measured in it, as the
/// corrected preset measures them over a window at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct References {
    /// Direction of the specific force at rest ("up"), unit, reference frame.
    pub up: Unit<Vector3<f64>>,
    /// Direction of the magnetic field, unit, reference frame.
    pub field: Unit<Vector3<f64>>,
    /// Magnitude of the specific force at rest, in g.
    pub up_magnitude_g: f64,
}

impl References {
    /// The frame of a board lying flat with its x axis towards magnetic
    /// north: up = z, field = (cos 60°, 0, −sin 60°).
    pub fn level() -> Self {
        References { up: Vector3::z_axis(), field: Unit::new_normalize(Vector3::new(0.5, 0.0, -(3f64.sqrt()) / 2.0)), up_magnitude_g: 1.0 }
    }

    /// The rotation from an earth frame whose up is z and whose horizontal
    /// field direction is `north` (a unit vector in the x-y plane) to this
    /// reference frame. Estimators that work in such a frame (VQF, Madgwick)
    /// report `to_reference(north) ⊗ q` so that every method shares one
    /// reference frame.
    pub fn from_earth(&self, north: Vector3<f64>) -> UnitQuaternion<f64> {
        crate::attitude::triad(&Vector3::z(), &north, &self.up, &self.field)
            .map(|rotation| UnitQuaternion::from_rotation_matrix(&rotation))
            .unwrap_or_else(UnitQuaternion::identity)
    }
}

/// An estimator advanced one sample at a time.
pub trait Estimator {
    /// Takes one sample.
    fn update(&mut self, sample: &Sample);
    /// The attitude after the last update, body → reference.
    fn attitude(&self) -> UnitQuaternion<f64>;
    /// What the estimator noticed at the last update.
    fn flags(&self) -> Flags {
        Flags::default()
    }
    /// The gyroscope-bias estimate, in rad/s, body frame (added to what the
    /// preset already removed).
    fn bias(&self) -> Vector3<f64> {
        Vector3::zeros()
    }
    /// Angles the method reports directly instead of its attitude's Euler
    /// angles (roll, pitch, yaw in rad): only the per-axis trapezoid. A
    /// method that has them at its first update has them at every one, and
    /// its attitude is composed from them ([`crate::attitude::from_own_angles`]):
    /// the batch form keeps only the angles (see [`Attitudes`]).
    fn angles(&self) -> Option<Vector3<f64>> {
        None
    }
}

/// A method's output over a whole capture.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Estimate {
    /// Attitude body → reference at every sample (for a method with angles
    /// of its own, those angles, see [`Estimator::angles`]).
    pub attitudes: Attitudes,
    /// Flags at every sample; empty when the method never raised one.
    /// (A method's gyroscope-bias estimate is read sample by sample, from
    /// [`Estimator::bias`]: nothing shows it per sample, and keeping it
    /// would cost 24 B a sample.)
    pub flags: Vec<Flags>,
}

/// The calibrated body-frame series a method reads: held, or computed from
/// the capture's counts as it is read ([`handoff::Counts::at`]), the same
/// numbers either way. The counts take 72 bytes a sample less to hold than
/// the series, for a few nanoseconds a sample each time they are read.
#[derive(Debug, Clone, Copy)]
pub enum Series<'a> {
    /// The series as computed.
    Held(&'a BodySeries),
    /// The series' counts and calibration, with its times (s).
    FromCounts {
        /// What each sample is computed from.
        counts: handoff::Counts<'a>,
        /// The time of each sample, in s.
        time_s: &'a [f64],
    },
}

impl<'a> From<&'a BodySeries> for Series<'a> {
    fn from(body: &'a BodySeries) -> Self {
        Series::Held(body)
    }
}

impl<'a> Series<'a> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s().len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The time of each sample, in s.
    pub fn time_s(&self) -> &'a [f64] {
        match *self {
            Series::Held(body) => &body.time_s,
            Series::FromCounts { time_s, .. } => time_s,
        }
    }

    /// Sample `index`: specific force (g), magnetic field (gauss) and
    /// angular rate (rad/s), body frame.
    #[inline]
    pub fn at(&self, index: usize) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match self {
            Series::Held(body) => (body.accelerometer[index], body.magnetometer[index], body.gyroscope[index]),
            Series::FromCounts { counts, .. } => counts.at(index),
        }
    }

    /// The samples from `start` on, with intervals from the times.
    pub fn samples_from(self, start: usize) -> impl Iterator<Item = Sample> + 'a {
        let time_s = self.time_s();
        (start.min(time_s.len())..time_s.len()).map(move |i| {
            let (accelerometer, magnetometer, gyroscope) = self.at(i);
            Sample { gyroscope, accelerometer, magnetometer, interval_s: if i == 0 { 0.0 } else { time_s[i] - time_s[i - 1] } }
        })
    }
}

/// The samples of a body series, with intervals from its times.
pub fn samples<'a>(body: impl Into<Series<'a>>) -> impl Iterator<Item = Sample> + 'a {
    body.into().samples_from(0)
}

/// What [`run_online`] keeps of the attitudes as it goes.
enum Kept {
    Quaternions(Vec<PackedQuaternion>),
    Angles(Vec<EulerAngles>),
}

/// Runs a per-sample estimator over a whole series: the batch form.
pub fn run_online<'a, E: Estimator + ?Sized>(estimator: &mut E, body: impl Into<Series<'a>>) -> Estimate {
    let body = body.into();
    let n = body.len();
    let mut flags = Vec::new();
    let mut kept: Option<Kept> = None;
    for (i, sample) in samples(body).enumerate() {
        estimator.update(&sample);
        let own = estimator.angles().map(|a| EulerAngles { roll: a.x, pitch: a.y, yaw: a.z });
        match (
            kept.get_or_insert_with(|| {
                if own.is_some() {
                    Kept::Angles(Vec::with_capacity(n))
                } else {
                    Kept::Quaternions(Vec::with_capacity(n))
                }
            }),
            own,
        ) {
            (Kept::Angles(angles), Some(own)) => angles.push(own),
            (Kept::Quaternions(quaternions), _) => quaternions.push(PackedQuaternion::new(&estimator.attitude())),
            // Angles that stop coming (no method does so): the attitudes
            // from then on as quaternions, those before composed from theirs.
            (Kept::Angles(angles), None) => {
                let mut quaternions = Vec::with_capacity(n);
                quaternions.extend(angles.iter().map(|a| PackedQuaternion::new(&crate::attitude::from_own_angles(a))));
                quaternions.push(PackedQuaternion::new(&estimator.attitude()));
                kept = Some(Kept::Quaternions(quaternions));
            }
        }
        // Flags are kept from the first sample that has any, so a method
        // without them costs no memory for them; then room for all of them
        // at once, rather than growing (and copying) by halves.
        let now = estimator.flags();
        if !flags.is_empty() || now != Flags::default() {
            if flags.is_empty() {
                flags.reserve_exact(n);
            }
            flags.resize(i, Flags::default());
            flags.push(now);
        }
    }
    if !flags.is_empty() {
        flags.resize(n, Flags::default());
    }
    let attitudes = match kept {
        Some(Kept::Angles(angles)) => Attitudes::FromAngles(Shared::new(angles)),
        Some(Kept::Quaternions(quaternions)) => Attitudes::from(quaternions),
        None => Attitudes::default(),
    };
    Estimate { attitudes, flags }
}

/// The median sample interval of a series, in s (0.01 when it has none):
/// the nominal rate for filters designed at a fixed sample time.
pub fn median_interval_s(body: &BodySeries) -> f64 {
    let mut intervals: Vec<f64> = body.time_s.windows(2).map(|w| w[1] - w[0]).filter(|d| d.is_finite() && *d > 0.0).collect();
    if intervals.is_empty() {
        return 0.01;
    }
    crate::stats::median_in_place(&mut intervals)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trapezoid for its first `for_samples` updates, then without angles of its own.
    struct AnglesThatStop {
        trapezoid: Trapezoid,
        updates: usize,
        for_samples: usize,
    }

    impl Estimator for AnglesThatStop {
        fn update(&mut self, sample: &Sample) {
            self.trapezoid.update(sample);
            self.updates += 1;
        }
        fn attitude(&self) -> UnitQuaternion<f64> {
            self.trapezoid.attitude()
        }
        fn angles(&self) -> Option<Vector3<f64>> {
            self.trapezoid.angles().filter(|_| self.updates <= self.for_samples)
        }
    }

    #[test]
    fn the_batch_form_keeps_own_angles_or_quaternions_and_the_same_attitudes_either_way() {
        let n = 40;
        let rate = |k: usize| Vector3::new(0.3, -0.2 * (k as f64 / 5.0).sin(), 0.5);
        let body = BodySeries {
            time_s: Shared::new((0..n).map(|k| 0.01 * k as f64).collect()),
            accelerometer: vec![Vector3::z(); n],
            magnetometer: vec![Vector3::x(); n],
            gyroscope: (0..n).map(rate).collect(),
        };
        // Sample by sample, the attitudes as the method gives them.
        let mut stepped = Trapezoid::default();
        let expected: Vec<UnitQuaternion<f64>> = samples(&body)
            .map(|s| {
                stepped.update(&s);
                stepped.attitude()
            })
            .collect();
        let kept = run_online(&mut Trapezoid::default(), &body);
        assert!(matches!(kept.attitudes, Attitudes::FromAngles(_)));
        assert_eq!(kept.attitudes.to_vec(), expected);
        // Angles that stop coming: quaternions from then on, the same attitudes.
        let stopping = run_online(&mut AnglesThatStop { trapezoid: Trapezoid::default(), updates: 0, for_samples: 17 }, &body);
        assert!(matches!(stopping.attitudes, Attitudes::Quaternions(_)));
        // Kept packed: the same attitudes within the packing's 4 nrad.
        assert!(stopping.attitudes.iter().zip(&expected).all(|(kept, given)| kept.angle_to(given) < 4e-9));
        assert!(stopping.flags.is_empty() && kept.flags.is_empty());
    }
}
