//! A method's attitudes read as Euler angles.
//!
//! Angles follow from the attitudes (for every method but the trapezoid,
//! whose per-axis angles are its own), so they are not kept per sample:
//! one pass per method reads each attitude in the chosen sequence and keeps
//! what the charts and tables show of them — the lowest and highest angle
//! per block of samples, the gimbal-lock spans, and the errors against the
//! reference method. The other sequence is read the same way, while the
//! page is idle or the first time it is asked for, and then kept beside it,
//! so going back and forth costs nothing; a chart or an export reads the
//! angles of the samples it shows from the attitudes. A pass can stop after
//! any block and go on later, so reading ahead never holds the page up.

use std::sync::Arc;

use nalgebra::{Unit, UnitQuaternion, Vector3};

use crate::attitude::{Attitudes, EulerAngles, EulerSequence, GimbalLockTest, ORDER_KEY_TOLERANCE};
use crate::compare::{error_angles, AttitudeComparison, ComparisonSums};
use crate::plot::{spans, BlockExtremes, TimeRange, BLOCK};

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
    attitudes: Attitudes,
    angles: Vec<EulerAngles>,
    sequence: EulerSequence,
}

impl Reference {
    /// The reference method's attitudes (shared with its result), to be
    /// read in `sequence`: none is read yet, [`Reference::extend`] reads them.
    pub fn begin(attitudes: Attitudes, sequence: EulerSequence) -> Reference {
        Reference { angles: Vec::with_capacity(attitudes.len()), attitudes, sequence }
    }

    /// Reads the angles up to sample `until` (or the last): natively, a
    /// long run in two halves at once (each angle is its sample's alone).
    pub fn extend(&mut self, until: usize) {
        let (sequence, start) = (self.sequence, self.angles.len());
        let end = until.min(self.attitudes.len()).max(start);
        let attitudes = &self.attitudes;
        let read = |range: std::ops::Range<usize>| range.map(move |i| EulerAngles::from_quaternion(&attitudes.at(i), sequence));
        let middle = if cfg!(target_arch = "wasm32") || end - start < 1 << 16 { end } else { start + (end - start) / 2 };
        let ((), later) = super::beside(|| self.angles.extend(read(start..middle)), || read(middle..end).collect::<Vec<_>>());
        self.angles.extend(later);
    }

    /// Whether every angle is read.
    pub fn is_complete(&self) -> bool {
        self.angles.len() == self.attitudes.len()
    }

    /// How many angles are read.
    pub fn read_so_far(&self) -> usize {
        self.angles.len()
    }

    /// The sequence its angles are read in.
    pub fn sequence(&self) -> EulerSequence {
        self.sequence
    }
}

/// One method's attitudes read in one sequence, in one pass over the
/// samples that can stop and go on (a run of whole blocks at a time, see
/// [`Pass::read`]): the chart's extremes per block (of the method's own
/// angles when it has them), the gimbal lock (a pitch within the margin of
/// ±90°), and the comparison with the reference method (in the same
/// sequence) when there is one. The comparison's rotation errors (total,
/// heading and inclination, split about the vertical) are computed when the
/// vertical is given, else left at zero: they do not depend on the
/// sequence, so a caller that has them already keeps its own.
#[derive(Debug)]
pub struct Pass {
    count: usize,
    /// The samples compared with the reference: those both have.
    compared: usize,
    locked: Vec<bool>,
    sums: Option<ComparisonSums>,
    extremes: [BlockExtremes; 3],
    /// The method's own angles (rad), when it has them.
    own: Option<Arc<Vec<EulerAngles>>>,
}

/// A sample's angles (rad) and, when they are kept, its rotation errors
/// against the reference (total, heading, inclination; rad).
type Measured = (EulerAngles, Option<(f64, f64, f64)>);

/// Samples a spread pass computes at once, in two halves, before adding
/// them up: whole blocks, 1.8 MB of angles and errors.
const SPREAD_RUN: usize = BLOCK * 512;

/// `own` angles when there is one a sample of `count`: those a pass reads
/// as it goes (others are charted from a pass of their own).
fn own_in_pass(own: &Option<Arc<Vec<EulerAngles>>>, count: usize) -> Option<&[EulerAngles]> {
    own.as_deref().map(Vec::as_slice).filter(|own| own.len() == count)
}

impl Pass {
    /// A pass over `count` samples of a method with `own` angles (rad) or
    /// none, compared with `reference` (rotation errors about the vertical
    /// when it is given) when there is one.
    pub fn new(count: usize, reference: Option<(&Reference, Option<&Unit<Vector3<f64>>>)>, own: Option<Arc<Vec<EulerAngles>>>) -> Pass {
        let compared = reference.map_or(0, |(r, _)| count.min(r.attitudes.len()));
        Pass {
            count,
            compared,
            locked: Vec::with_capacity(count),
            sums: reference.map(|(_, vertical)| ComparisonSums::with_capacity(compared, vertical)),
            extremes: std::array::from_fn(|_| BlockExtremes::with_room(count)),
            own,
        }
    }

    /// A pass over the reference method itself (with `own` angles or none),
    /// compared with nothing: a method sharing its series is compared with
    /// it by [`AttitudeComparison::identical`].
    pub fn itself(reference: &Reference, own: Option<Arc<Vec<EulerAngles>>>) -> Pass {
        Pass::new(reference.attitudes.len(), None, own)
    }

    /// Whether every sample is read.
    pub fn is_complete(&self) -> bool {
        self.locked.len() >= self.count
    }

    /// How many samples are read.
    pub fn read_so_far(&self) -> usize {
        self.locked.len()
    }

    /// Reads `attitudes` in `sequence` up to the block that holds sample
    /// `until` (the reference's angles read that far already). With
    /// `spread`, natively, the angles and errors of each run of samples are
    /// computed in two halves at once (for a pass that would otherwise
    /// leave a core idle), then added up in order as without: the same
    /// result to the bit.
    pub fn read(
        &mut self,
        until: usize,
        attitudes: &Attitudes,
        sequence: EulerSequence,
        margin_rad: f64,
        reference: Option<&Reference>,
        spread: bool,
    ) {
        if self.sums.is_none() && own_in_pass(&self.own, self.count).is_none() {
            self.read_extremes(until, attitudes, sequence, margin_rad);
        } else {
            let attitude = |i| attitudes.at(i);
            self.advance(until, attitude, |q, _| EulerAngles::from_quaternion(q, sequence), margin_rad, reference, spread);
        }
    }

    /// [`Pass::read`] with nothing to compare, where only the extremes and
    /// the gimbal lock are wanted: found from keys that order the angles
    /// (see [`EulerAngles::order_keys`]), the angles computed only for a
    /// few samples a block, with the same result as reading every angle
    /// (TRIAD's first chart at a million rows waited for three inverse
    /// trigonometric functions a sample).
    fn read_extremes(&mut self, until: usize, attitudes: &Attitudes, sequence: EulerSequence, margin_rad: f64) {
        let Pass { count, locked, extremes, .. } = self;
        let lock = GimbalLockTest::new(margin_rad);
        let keys = |i| {
            let keys = EulerAngles::order_keys(&attitudes.at(i).to_rotation_matrix(), sequence);
            locked.push(lock.is_near(keys[1]));
            keys
        };
        let degrees = |i, channel| EulerAngles::angle_from_rotation(&attitudes.at(i).to_rotation_matrix(), sequence, channel).to_degrees();
        BlockExtremes::extend_channels_keyed(extremes, *count, until, ORDER_KEY_TOLERANCE, keys, degrees);
    }

    /// [`Pass::read`] of the reference method itself, whose angles it has.
    pub fn read_itself(&mut self, until: usize, reference: &Reference, margin_rad: f64) {
        self.advance(until, |i| reference.attitudes.at(i), |_, i| reference.angles[i], margin_rad, Some(reference), false);
    }

    /// [`Pass::read`] with each sample's attitude and its Euler angles
    /// (from the attitude or from the sample) given.
    fn advance(
        &mut self,
        until: usize,
        attitude: impl Fn(usize) -> UnitQuaternion<f64> + Sync,
        angle: impl Fn(&UnitQuaternion<f64>, usize) -> EulerAngles + Sync,
        margin_rad: f64,
        reference: Option<&Reference>,
        spread: bool,
    ) {
        let Pass { count, compared, locked, sums, extremes, own } = self;
        let (count, compared, own, read_so_far) = (*count, *compared, own_in_pass(own, *count), locked.len());
        let vertical = sums.as_ref().and_then(ComparisonSums::vertical);
        let compare = reference.filter(|_| sums.is_some());
        // What a sample costs: its angles and its rotation errors (when kept).
        let measure = |i: usize| -> Measured {
            let q = attitude(i);
            let errors = compare.zip(vertical).filter(|_| i < compared).map(|(r, v)| error_angles(&q, &r.attitudes.at(i), &v));
            (angle(&q, i), errors)
        };
        // What follows from it, in sample order.
        let mut add = |i: usize, (angles, errors): &Measured| {
            locked.push(angles.near_gimbal_lock(margin_rad));
            if let (Some(sums), Some(reference)) = (sums.as_mut(), reference.filter(|_| i < compared)) {
                sums.add_measured(angles, &reference.angles[i], *errors);
            }
            // A method's own angles are charted, not its attitudes' Euler angles.
            own.map_or_else(|| angles.degrees(), |own| own[i].degrees())
        };
        let end = until.min(count).div_ceil(BLOCK).saturating_mul(BLOCK).min(count);
        if !spread || cfg!(target_arch = "wasm32") {
            BlockExtremes::extend_channels(extremes, count, end, |i| add(i, &measure(i)));
            return;
        }
        let mut measured: Vec<Measured> = Vec::new();
        let mut start = read_so_far;
        while start < end {
            let stop = (start + SPREAD_RUN).min(end);
            let middle = start + (stop - start) / 2 / BLOCK * BLOCK;
            measured.clear();
            measured.resize(stop - start, Measured::default());
            let (first, second) = measured.split_at_mut(middle - start);
            let fill = |part: &mut [Measured], from: usize| part.iter_mut().zip(from..).for_each(|(slot, i)| *slot = measure(i));
            super::beside(|| fill(first, start), || fill(second, middle));
            BlockExtremes::extend_channels(extremes, count, stop, |i| add(i, &measured[i - start]));
            start = stop;
        }
    }

    /// The reading and comparison, once every sample is read, the gimbal
    /// lock spans over `time_s`.
    pub fn finish(self, time_s: &[f64]) -> (SequenceReading, Option<AttitudeComparison>) {
        // Own angles not one a sample are charted from a pass of their own.
        let extremes = match (&self.own, own_in_pass(&self.own, self.count)) {
            (Some(own), None) => BlockExtremes::of_channels(own.len(), |i| own[i].degrees()),
            _ => self.extremes,
        };
        let reading = SequenceReading {
            extremes: Arc::new(extremes),
            gimbal_spans: Arc::new(spans(time_s, self.locked.iter().copied())),
            gimbal_samples: self.locked.iter().filter(|&&f| f).count(),
        };
        (reading, self.sums.map(ComparisonSums::finish))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extremes_read_by_keys_are_those_of_every_angle() {
        // A tumble through every roll and yaw, across ±180° and up to and
        // past ±90° of pitch, with a run held still (ties), a half turn
        // (elements of exactly zero) and a partial last block.
        let quaternions: Vec<UnitQuaternion<f64>> = (0..5000)
            .map(|i| {
                let t = f64::from(i) * 0.01;
                match i {
                    1000..=1199 => UnitQuaternion::from_euler_angles(0.3, 1.2, -2.0),
                    1200..=1210 => UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
                    1211..=1220 => UnitQuaternion::identity(),
                    _ => UnitQuaternion::from_euler_angles(1.7 * t, 1.58 * (0.9 * t).sin(), -2.3 * t),
                }
            })
            .collect();
        let attitudes = Attitudes::from(&quaternions[..]);
        for sequence in [EulerSequence::ZyxYawPitchRoll, EulerSequence::XyzRollPitchYaw] {
            for margin_deg in [10.0f64, 1.0, 0.0, -1.0] {
                let margin = margin_deg.to_radians();
                let mut keyed = Pass::new(attitudes.len(), None, None);
                // In two runs, the first stopping part-way through a block.
                keyed.read(1500, &attitudes, sequence, margin, None, false);
                keyed.read(usize::MAX, &attitudes, sequence, margin, None, false);
                let mut every = Pass::new(attitudes.len(), None, None);
                every.advance(usize::MAX, |i| attitudes.at(i), |q, _| EulerAngles::from_quaternion(q, sequence), margin, None, false);
                assert_eq!(keyed.locked, every.locked, "{sequence}, {margin_deg}°");
                assert_eq!(keyed.extremes, every.extremes, "{sequence}, {margin_deg}°");
                assert_eq!(every.locked.iter().any(|&l| l), margin_deg > 0.0, "{sequence}, {margin_deg}°");
            }
        }
    }

    #[test]
    fn a_spread_pass_is_the_pass_read_in_order_to_the_bit() {
        // Runs of every length around the spread's: whole ones, a cut last
        // block, and a reference shorter than the method (fewer compared).
        let turning = |n: usize, rate: f64| -> Vec<UnitQuaternion<f64>> {
            (0..n)
                .map(|i| UnitQuaternion::from_euler_angles(rate * i as f64, 1.6 * (1e-4 * i as f64).sin(), -0.7 * rate * i as f64))
                .collect()
        };
        let n = 2 * SPREAD_RUN + 3 * BLOCK + 17;
        let quaternions = turning(n, 3e-4);
        let own: Vec<EulerAngles> = (0..n).map(|i| EulerAngles { roll: 1e-4 * i as f64, pitch: 0.4, yaw: -2e-4 * i as f64 }).collect();
        let methods = [Attitudes::from(&turning(n, 3.1e-4)[..]), Attitudes::FromAngles(crate::Shared::new(own))];
        for sequence in [EulerSequence::ZyxYawPitchRoll, EulerSequence::XyzRollPitchYaw] {
            for reference_rows in [n, n - SPREAD_RUN / 3] {
                let mut reference = Reference::begin(Attitudes::from(&quaternions[..reference_rows]), sequence);
                reference.extend(usize::MAX);
                let vertical = Vector3::z_axis();
                for attitudes in &methods {
                    let read = |spread: bool, about: Option<&Unit<Vector3<f64>>>| {
                        let mut pass = Pass::new(n, Some((&reference, about)), attitudes.own_angles().cloned());
                        // In two runs, the first ending part-way through a spread run.
                        pass.read(SPREAD_RUN + 5 * BLOCK + 3, attitudes, sequence, 0.2, Some(&reference), spread);
                        pass.read(usize::MAX, attitudes, sequence, 0.2, Some(&reference), spread);
                        let locked = pass.locked.clone();
                        (locked, pass.finish(&(0..n).map(|i| i as f64 * 0.01).collect::<Vec<_>>()))
                    };
                    for about in [Some(&vertical), None] {
                        let (in_order, spread) = (read(false, about), read(true, about));
                        assert_eq!(in_order, spread, "{sequence}, {reference_rows} reference rows");
                        assert!(in_order.1 .1.as_ref().is_some_and(|c| c.axes[0].max_deg > 0.0), "{sequence}: something is compared");
                    }
                }
            }
        }
    }
}
