//! Checking the accelerometer and magnetometer axis maps against the
//! gyroscope.
//!
//! On a capture that turns the board, TRIAD (from the mapped accelerometer and
//! magnetometer) and the integrated gyroscope must describe the same motion.
//! Wrong maps make them disagree by tens of degrees. The check scores the
//! configured maps and searches every signed permutation for the best pair.

use std::ops::Range;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use crate::attitude::{triad_frame, triad_to};
use crate::calibration::mean_over;
use crate::capture::Capture;
use crate::sensor::{AxisMap, AxisMaps, SensorModel};

/// How well one pair of maps agrees with the gyroscope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignmentScore {
    /// The accelerometer map scored.
    pub accelerometer: AxisMap,
    /// The magnetometer map scored.
    pub magnetometer: AxisMap,
    /// Median angle between TRIAD and the gyroscope-integrated attitude, in °.
    pub median_deg: f64,
    /// 95th percentile of that angle, in °.
    pub p95_deg: f64,
}

/// The result of the alignment check.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignmentCheck {
    /// The configured maps' score, over every sample (up to 20 000 evenly spaced ones).
    pub configured: AlignmentScore,
    /// The best-scoring pairs, best first (each map up to flipping all its
    /// signs, which does not change TRIAD with measured references).
    pub best: Vec<AlignmentScore>,
    /// Largest angular rate in the capture, in °/s.
    pub peak_rate_deg_s: f64,
    /// Whether the capture turns enough for the check to mean anything.
    pub moving: bool,
    /// Whether the configured maps are as good as the best found.
    pub configured_is_best: bool,
}

impl AlignmentCheck {
    /// A one-line verdict for the user.
    pub fn verdict(&self) -> String {
        if !self.moving {
            return format!(
                "Not checked: the capture barely turns (peak rate {:.1} °/s); check the maps on a capture that rotates the board.",
                self.peak_rate_deg_s
            );
        }
        let configured = &self.configured;
        if self.configured_is_best {
            format!(
                "The axis maps agree with the gyroscope: TRIAD and the integrated gyroscope differ by a median {:.1}° (95th percentile {:.1}°).",
                configured.median_deg, configured.p95_deg
            )
        } else {
            let best = &self.best[0];
            format!(
                "The axis maps disagree with the gyroscope (median {:.1}°, 95th percentile {:.1}°); accelerometer {} with magnetometer {} agree best (median {:.1}°).",
                configured.median_deg, configured.p95_deg, best.accelerometer, best.magnetometer, best.median_deg
            )
        }
    }
}

/// A peak rate below this (°/s) means the capture does not turn enough to
/// tell maps apart: the lab's motions reach 50–100 °/s, rest stays under 1 °/s.
pub const MIN_PEAK_RATE_DEG_S: f64 = 20.0;

/// At most this many evenly spaced samples are used per candidate in the search.
const SEARCH_SAMPLES: usize = 600;

/// At most this many evenly spaced samples score the configured maps and
/// the winners: a median and a 95th percentile over 20 000 samples are
/// within a small fraction of a degree of those over all, and the check's
/// cost stops growing with the capture.
const SCORE_SAMPLES: usize = 20_000;

/// A capture's accelerometer (g) and magnetometer (gauss, hard iron removed)
/// in the sensors' own axes at the samples used, with their means over the
/// reference window.
struct SensorVectors {
    accelerometer: Vec<Vector3<f64>>,
    magnetometer: Vec<Vector3<f64>>,
    /// The capture's sample index of each entry.
    indices: Vec<usize>,
    /// The gyroscope attitude there, as a rotation matrix.
    gyroscope: Vec<Matrix3<f64>>,
    reference_accelerometer: Vector3<f64>,
    reference_magnetometer: Vector3<f64>,
}

/// The samples of a capture of `len` samples that the check scores: at most
/// 20 000, evenly spaced, from the first.
pub fn scored_samples(len: usize) -> Vec<usize> {
    (0..len).step_by(len.div_ceil(SCORE_SAMPLES).max(1)).collect()
}

/// Scores the configured maps and searches all pairs of signed permutations.
///
/// `gyroscope_attitude` is the strapdown attitude at each of the
/// [`scored_samples`] (starting at the identity over `reference_window`),
/// `hard_iron_body` the magnetometer offset in gauss in the body frame of
/// the configured map, `peak_rate_deg_s` the capture's largest rotation
/// rate ([`peak_rate_deg_s`]).
pub fn check_alignment(
    capture: &Capture,
    sensor: &SensorModel,
    maps: &AxisMaps,
    hard_iron_body: Option<Vector3<f64>>,
    gyroscope_attitude: &[UnitQuaternion<f64>],
    peak_rate_deg_s: f64,
    reference_window: Range<usize>,
) -> AlignmentCheck {
    let hard_iron_sensor = hard_iron_body.map(|c| maps.magnetometer.inverse().apply(&c)).unwrap_or_else(Vector3::zeros);
    let accelerometer_at = |i: usize| capture.samples.at(i).accelerometer / sensor.accelerometer_lsb_per_g;
    let magnetometer_at = |i: usize| capture.samples.at(i).magnetometer / sensor.magnetometer_lsb_per_gauss - hard_iron_sensor;
    let window = reference_window.start.min(capture.len())..reference_window.end.min(capture.len());
    let indices = scored_samples(capture.len());
    let vectors = SensorVectors {
        reference_accelerometer: mean_over(&window.clone().map(accelerometer_at).collect::<Vec<_>>(), 0..window.len()),
        reference_magnetometer: mean_over(&window.clone().map(magnetometer_at).collect::<Vec<_>>(), 0..window.len()),
        accelerometer: indices.iter().map(|&i| accelerometer_at(i)).collect(),
        magnetometer: indices.iter().map(|&i| magnetometer_at(i)).collect(),
        gyroscope: gyroscope_attitude.iter().map(|q| q.to_rotation_matrix().into_inner()).collect(),
        indices,
    };
    // Positions into the scored samples: all of them, and an evenly spaced subset for the search.
    let all: Vec<usize> = (0..vectors.indices.len()).collect();
    let subset: Vec<usize> = all.iter().copied().step_by(all.len().div_ceil(SEARCH_SAMPLES).max(1)).collect();

    let score = |accelerometer: AxisMap, magnetometer: AxisMap, indices: &[usize]| -> AlignmentScore {
        let (median_deg, p95_deg) = disagreement(&vectors, accelerometer, magnetometer, indices);
        AlignmentScore { accelerometer, magnetometer, median_deg, p95_deg }
    };

    let configured = score(maps.accelerometer, maps.magnetometer, &all);
    // The three best of the search, in order (the earlier of equals
    // first, as a stable sort would leave them).
    let mut candidates: Vec<AlignmentScore> = Vec::with_capacity(4);
    for candidate in search(&vectors, &subset) {
        let at = candidates.partition_point(|kept| kept.median_deg.total_cmp(&candidate.median_deg).is_le());
        if at < 3 {
            candidates.insert(at, candidate);
            candidates.truncate(3);
        }
    }
    // Rescore the winners on every sample, so they compare fairly with the configured maps.
    let mut best: Vec<AlignmentScore> = candidates.iter().map(|c| score(c.accelerometer, c.magnetometer, &all)).collect();
    crate::stats::sort_few_by(&mut best, |a, b| a.median_deg.total_cmp(&b.median_deg).is_lt());

    let same_class = |a: AxisMap, b: AxisMap| a == b || a == b.negated();
    let configured_is_best = best.first().is_some_and(|top| {
        (same_class(top.accelerometer, configured.accelerometer) && same_class(top.magnetometer, configured.magnetometer))
            || configured.median_deg <= top.median_deg + 0.5
    });
    AlignmentCheck { configured, best, peak_rate_deg_s, moving: peak_rate_deg_s >= MIN_PEAK_RATE_DEG_S, configured_is_best }
}

/// The largest of `rates` (rad/s), in °/s: whether the capture moved
/// enough for [`check_alignment`] to judge the maps.
pub fn peak_rate_deg_s(rates: &[Vector3<f64>]) -> f64 {
    rates.iter().map(|w| w.norm().to_degrees()).fold(0.0, f64::max)
}

/// Every pair of rotations (accelerometer, magnetometer) scored as
/// [`disagreement`] scores it over `indices`, TRIAD computed 24 times a
/// sample rather than 576. For rotations `A` (accelerometer) and `M`
/// (magnetometer), `B = Aᵀ·M`: TRIAD's triad of `(A·a, M·m)` is `A` times
/// that of `(a, B·m)` (a rotation carries cross products and norms with
/// it), so TRIAD with the pair is `A·C·Aᵀ` with `C` TRIAD with `(I, B)`,
/// from the same reference means. As the maps permute axes and flip
/// signs, `A·C·Aᵀ` is `C`'s entries moved and negated, exactly; the triads
/// themselves differ from the pair's own by rounding only (norms summed in
/// another order), which the search's ranking cannot feel, and the
/// winners are scored again by [`disagreement`].
fn search(vectors: &SensorVectors, indices: &[usize]) -> Vec<AlignmentScore> {
    let rotations = AxisMap::rotations();
    // TRIAD with the accelerometer as it is and the magnetometer under each rotation.
    let relative: Vec<Vec<Option<Matrix3<f64>>>> = rotations
        .iter()
        .map(|b| {
            let reference = triad_frame(&vectors.reference_accelerometer, &b.apply(&vectors.reference_magnetometer));
            indices
                .iter()
                .map(|&k| {
                    let reference = reference.as_ref()?;
                    triad_to(reference, &vectors.accelerometer[k], &b.apply(&vectors.magnetometer[k])).map(|r| r.into_inner())
                })
                .collect()
        })
        .collect();
    let matrices: Vec<Matrix3<f64>> = rotations.iter().map(AxisMap::matrix).collect();
    let mut scores = Vec::with_capacity(rotations.len() * rotations.len());
    for (accelerometer, a) in rotations.iter().zip(&matrices) {
        // Row i of A holds its one ±1 in column `axis[i]`, so that
        // (A·C·Aᵀ)ᵢⱼ = sᵢ·sⱼ·C[axis[i], axis[j]]: entries moved and negated, exact.
        let (axis, sign) = accelerometer.signed_axes();
        let moved = |c: &Matrix3<f64>| Matrix3::from_fn(|i, j| sign[i] * sign[j] * c[(axis[i], axis[j])]);
        for (magnetometer, m) in rotations.iter().zip(&matrices) {
            // A product of two of the rotations is one of them.
            let b = a.transpose() * m;
            let Some(triads) = matrices.iter().position(|r| *r == b).map(|i| &relative[i]) else { continue };
            let mut negated: Vec<f64> =
                triads.iter().zip(indices).map(|(c, &k)| negated_trace(c.as_ref().map(moved), &vectors.gyroscope[k])).collect();
            let (median_deg, p95_deg) = angle_quantiles(&mut negated);
            scores.push(AlignmentScore { accelerometer: *accelerometer, magnetometer: *magnetometer, median_deg, p95_deg });
        }
    }
    scores
}

/// `−tr(RᵀG)` for TRIAD's `rotation` `R` and the gyroscope's attitude `G`,
/// which grows with the angle between them; +∞ (read as 180°) where there
/// is no TRIAD, or where the trace is not a number (finite readings never
/// give one), so that the order stays the angles'.
fn negated_trace(rotation: Option<Matrix3<f64>>, gyroscope: &Matrix3<f64>) -> f64 {
    match rotation.map(|r| -r.component_mul(gyroscope).sum()) {
        Some(value) if !value.is_nan() => value,
        _ => f64::INFINITY,
    }
}

/// Median and 95th percentile (°) of the angles of `negated` traces (see
/// [`angle_percentile`]).
fn angle_quantiles(negated: &mut [f64]) -> (f64, f64) {
    (angle_percentile(negated, 50.0), angle_percentile(negated, 95.0))
}

/// The angle (°) between two rotations from their `−tr(RᵀG)`,
/// `acos((tr − 1)/2)`; 180° for +∞ (no TRIAD).
fn angle_deg(negated_trace: f64) -> f64 {
    if negated_trace == f64::INFINITY {
        180.0
    } else {
        (0.5 * (-negated_trace - 1.0)).clamp(-1.0, 1.0).acos().to_degrees()
    }
}

/// The `p`-th percentile of the angles of `negated` traces (see
/// [`angle_deg`]) as [`crate::stats::percentile_in_place`] gives it for the
/// angles themselves (the same interpolation between ranks), with the acos
/// taken of the two ranks it interpolates between rather than of every
/// sample: the angle grows with the negated trace, so their ranks are the
/// same. Reorders `negated`.
fn angle_percentile(negated: &mut [f64], p: f64) -> f64 {
    match negated.len() {
        0 => 0.0,
        1 => angle_deg(negated[0]),
        n => crate::stats::interpolated(n, p, |below| {
            let (low, high) = crate::stats::adjacent_ranks(negated, below);
            (angle_deg(low), angle_deg(high))
        }),
    }
}

/// Median and 95th percentile (°) of the angle between TRIAD with these maps
/// and the gyroscope attitude, over `indices`. The maps are linear, so the
/// reference means are mapped once rather than every sample. The angle
/// between rotations `R` and `G` is `acos((tr(RᵀG) − 1)/2)`, and the trace
/// is the sum of their elementwise product: no quaternions per sample, and
/// an acos only for the ranks the quantiles are read from.
fn disagreement(vectors: &SensorVectors, accelerometer_map: AxisMap, magnetometer_map: AxisMap, indices: &[usize]) -> (f64, f64) {
    let reference_accelerometer = accelerometer_map.apply(&vectors.reference_accelerometer);
    let reference_magnetometer = magnetometer_map.apply(&vectors.reference_magnetometer);
    let Some(reference) = triad_frame(&reference_accelerometer, &reference_magnetometer) else {
        return (180.0, 180.0);
    };
    let mut negated: Vec<f64> = indices
        .iter()
        .map(|&k| {
            let accelerometer = accelerometer_map.apply(&vectors.accelerometer[k]);
            let magnetometer = magnetometer_map.apply(&vectors.magnetometer[k]);
            negated_trace(triad_to(&reference, &accelerometer, &magnetometer).map(Rotation3::into_inner), &vectors.gyroscope[k])
        })
        .collect();
    angle_quantiles(&mut negated)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats;

    #[test]
    fn percentiles_of_angles_from_their_traces_are_those_of_the_angles() {
        // Negated traces over the whole range and beyond (clamped), repeats, and no TRIAD.
        let traces: Vec<f64> = (0..997)
            .map(|i| match i % 7 {
                0 => f64::INFINITY,
                1 => -3.0,
                2 => 1.0,
                _ => ((i * 7919) % 1000) as f64 * 0.005 - 3.5,
            })
            .collect();
        for count in [0, 1, 2, 3, 10, 500, 997] {
            for p in [0.0, 12.5, 50.0, 95.0, 100.0] {
                let angles: Vec<f64> = traces[..count].iter().map(|&t| angle_deg(t)).collect();
                let expected = stats::percentile_in_place(&mut angles.clone(), p);
                assert_eq!(angle_percentile(&mut traces[..count].to_vec(), p), expected, "{count} traces, p{p}");
            }
        }
    }

    #[test]
    fn the_search_scores_every_pair_as_triad_with_the_pair_does() {
        // A board turning about every axis, its sensors mounted under two
        // of the maps, with some noise and a degenerate sample.
        let (up, field) = (Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.3, 0.0, -0.9));
        let (accelerometer_map, magnetometer_map) = (AxisMap::rotations()[5], AxisMap::rotations()[17]);
        let samples = 300;
        let attitudes: Vec<Rotation3<f64>> =
            (0..samples).map(|k| Rotation3::from_euler_angles(0.9 * (0.05 * k as f64).sin(), 0.01 * k as f64, 0.02 * k as f64)).collect();
        let noise = |k: usize, axis: usize| 1e-3 * (((k * 7 + axis * 13) % 17) as f64 - 8.0);
        let in_sensor = |map: &AxisMap, v: Vector3<f64>, k: usize| map.inverse().apply(&(v + Vector3::from_fn(|i, _| noise(k, i))));
        let mut vectors = SensorVectors {
            accelerometer: attitudes.iter().enumerate().map(|(k, r)| in_sensor(&accelerometer_map, r.inverse() * up, k)).collect(),
            magnetometer: attitudes.iter().enumerate().map(|(k, r)| in_sensor(&magnetometer_map, r.inverse() * field, k + 5)).collect(),
            indices: (0..samples).collect(),
            gyroscope: attitudes.iter().map(|r| *r.matrix()).collect(),
            reference_accelerometer: accelerometer_map.inverse().apply(&up),
            reference_magnetometer: magnetometer_map.inverse().apply(&field),
        };
        vectors.magnetometer[100] = Vector3::zeros();
        let indices: Vec<usize> = (0..samples).collect();
        let found = search(&vectors, &indices);
        assert_eq!(found.len(), 24 * 24);
        let mut pairs = 0;
        for accelerometer in AxisMap::rotations() {
            for magnetometer in AxisMap::rotations() {
                let score = &found[pairs];
                assert_eq!((score.accelerometer, score.magnetometer), (accelerometer, magnetometer));
                let (median, p95) = disagreement(&vectors, accelerometer, magnetometer, &indices);
                // Rounding only (6·10⁻¹³ ° at most here; an acos near 0° or
                // 180° would turn it into its square root, still far below this).
                let close = (score.median_deg - median).abs() < 1e-6 && (score.p95_deg - p95).abs() < 1e-6;
                assert!(close, "{accelerometer} {magnetometer}: {score:?} against {median} {p95}");
                pairs += 1;
            }
        }
        // The mounting wins, by far: the noise costs it about a degree.
        let mut ranked: Vec<&AlignmentScore> = found.iter().collect();
        ranked.sort_by(|a, b| a.median_deg.total_cmp(&b.median_deg));
        assert_eq!((ranked[0].accelerometer, ranked[0].magnetometer), (accelerometer_map, magnetometer_map));
        assert!(ranked[0].median_deg < 2.0 && ranked[1].median_deg > 10.0, "{:?}", &ranked[..2]);
    }
}
