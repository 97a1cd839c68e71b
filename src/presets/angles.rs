//! A method's attitudes read as Euler angles.
//!
//! Angles follow from the attitudes (for every method but the trapezoid,
//! whose per-axis angles are its own), so they are not kept per sample:
//! one pass per method reads each attitude in the chosen sequence and keeps
//! what the charts and tables show of them — the lowest and highest angle
//! per block of samples, the gimbal-lock spans, and the errors against the
//! reference method. The other sequence is read the same way the first time
//! it is asked for and then kept beside it, so going back and forth costs
//! nothing; a chart or an export reads the angles of the samples it shows
//! from the attitudes.

use std::sync::Arc;

use nalgebra::{Unit, UnitQuaternion, Vector3};

use crate::attitude::{EulerAngles, EulerSequence};
use crate::compare::{AttitudeComparison, ComparisonSums};
use crate::plot::{spans, BlockExtremes, TimeRange};

/// What the charts and tables show of a method's angles in one sequence.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SequenceReading {
    /// The lowest and highest of each angle (°) per block of samples, so a
    /// chart of any span reduces them to the screen without reading every
    /// sample. For a method with angles of its own, of those angles.
    pub extremes: Arc<[BlockExtremes; 3]>,
    /// Where the attitude is within the margin of gimbal lock (pitch near
    /// ±90° in this sequence), as time spans in s.
    pub gimbal_spans: Arc<Vec<TimeRange>>,
    /// How many samples are.
    pub gimbal_samples: usize,
}

/// The reference method's attitudes and their angles in one sequence,
/// computed once for every comparison in it.
#[derive(Debug)]
pub struct Reference {
    attitudes: Arc<Vec<UnitQuaternion<f64>>>,
    angles: Vec<EulerAngles>,
    sequence: EulerSequence,
}

impl Reference {
    /// The reference method's attitudes (shared with its result), read in `sequence`.
    pub fn new(attitudes: Arc<Vec<UnitQuaternion<f64>>>, sequence: EulerSequence) -> Reference {
        let angles = attitudes.iter().map(|q| EulerAngles::from_quaternion(q, sequence)).collect();
        Reference { attitudes, angles, sequence }
    }

    /// The sequence its angles are read in.
    pub fn sequence(&self) -> EulerSequence {
        self.sequence
    }

    /// The reference method's own reading (its angles are already read),
    /// compared with itself when `with_itself` (for a method sharing its
    /// series; the rotation errors about the vertical it holds, if any);
    /// see [`read`].
    pub fn read_itself(
        &self,
        own_angles: Option<&[EulerAngles]>,
        time_s: &[f64],
        margin_rad: f64,
        with_itself: Option<Option<&Unit<Vector3<f64>>>>,
    ) -> (SequenceReading, Option<AttitudeComparison>) {
        read_angles(&self.attitudes, |i| self.angles[i], own_angles, time_s, margin_rad, with_itself.map(|vertical| (self, vertical)))
    }
}

/// One method's angles read in `sequence`: `attitudes` at `time_s`, with
/// its own angles (rad) when it has them; compared with `reference` (in
/// the same sequence) when given. The comparison's rotation errors (total,
/// heading and inclination, split about `vertical`) are computed when
/// `vertical` is given, else left at zero: they do not depend on the
/// sequence, so a caller that has them already keeps its own.
/// Gimbal lock is a pitch within `margin_rad` of ±90°. One pass over the
/// samples.
pub fn read(
    attitudes: &[UnitQuaternion<f64>],
    own_angles: Option<&[EulerAngles]>,
    time_s: &[f64],
    margin_rad: f64,
    sequence: EulerSequence,
    reference: Option<(&Reference, Option<&Unit<Vector3<f64>>>)>,
) -> (SequenceReading, Option<AttitudeComparison>) {
    read_angles(attitudes, |i| EulerAngles::from_quaternion(&attitudes[i], sequence), own_angles, time_s, margin_rad, reference)
}

/// [`read`] with `angle(i)` the attitude `i`'s Euler angles.
fn read_angles(
    attitudes: &[UnitQuaternion<f64>],
    angle: impl Fn(usize) -> EulerAngles,
    own_angles: Option<&[EulerAngles]>,
    time_s: &[f64],
    margin_rad: f64,
    reference: Option<(&Reference, Option<&Unit<Vector3<f64>>>)>,
) -> (SequenceReading, Option<AttitudeComparison>) {
    let n = attitudes.len();
    let mut locked = Vec::with_capacity(n);
    let compared = reference.map(|(reference, _)| n.min(reference.attitudes.len())).unwrap_or(0);
    let mut sums = reference.map(|(_, vertical)| ComparisonSums::with_capacity(compared, vertical));
    let extremes = BlockExtremes::of_channels(n, |i| {
        let angles = angle(i);
        locked.push(angles.near_gimbal_lock(margin_rad));
        if let (Some(sums), Some((reference, _))) = (sums.as_mut(), reference.filter(|_| i < compared)) {
            sums.add(&attitudes[i], &angles, &reference.attitudes[i], &reference.angles[i]);
        }
        angles.degrees()
    });
    // A method's own angles are charted, not its attitudes' Euler angles.
    let extremes = match own_angles {
        Some(own) => BlockExtremes::of_channels(own.len(), |i| own[i].degrees()),
        None => extremes,
    };
    let reading = SequenceReading {
        extremes: Arc::new(extremes),
        gimbal_spans: Arc::new(spans(time_s, &locked)),
        gimbal_samples: locked.iter().filter(|&&f| f).count(),
    };
    (reading, sums.map(ComparisonSums::finish))
}
