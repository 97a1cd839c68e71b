//! The offline estimator: an error-state Kalman filter over the whole
//! capture, forward, then a Rauch–Tung–Striebel smoother backward.
//!
//! **State.** Nominal attitude `q` (body → reference) and gyroscope bias
//! `b` (rad/s); the error state is `x = [δθ, δb]` with the true attitude
//! `q ⊗ exp(δθ)` (δθ a rotation vector in the body frame) and true bias
//! `b + δb`.
//!
//! **Prediction** with the bias-corrected rate `ω̂ = ω − b`: the strapdown
//! step for `q`, and for the error `F = [[exp(−[ω̂Δt]×), −IΔt], [0, I]]`,
//! `Q = diag(σ_g²Δt·I, σ_b²Δt·I)`.
//!
//! **Corrections.**
//! - Accelerometer: its direction `s = a/|a|` against the predicted "up"
//!   `p = q⁻¹·up`; residual `s − p`, `H = [[p]×, 0]`. Its noise grows with
//!   how far `|a|` is from 1 g and with the rate of turn, and a sample whose
//!   residual is implausible (a Mahalanobis test) is left out, so
//!   accelerations of the board do not tilt the estimate.
//! - Magnetometer: its direction `m/|m|` against the predicted field
//!   `q⁻¹·f` (f the reference field's direction), `H = [[q⁻¹f]×, 0]`, with a
//!   larger noise than the accelerometer's, so that it mostly sets heading.
//!   The whole vector rather than its horizontal part: with the field
//!   dipping steeply (about 65° here) a small tilt error would turn into a
//!   large heading error in the projection, while the filter weighs the two
//!   by their covariances. A field whose norm or dip (against the estimated
//!   vertical, not the accelerating accelerometer's) departs from the
//!   capture's median is a disturbance and is not used, so a magnet can turn
//!   neither tilt nor heading.
//! - At rest (the rest windows the preset found, looking both ways in time)
//!   the rate is zero: residual `ω − b`, `H = [0, I]`, which learns the bias.
//!
//! **Smoothing.** From the last sample back, the correction of sample k is
//! `e_k = C_k (e_{k+1} + d_{k+1})`, `C_k = P_{k|k} Fᵀ P_{k+1|k}⁻¹`, where
//! `d_{k+1}` is the correction the forward pass applied at k+1. The attitude
//! at each sample then draws on the measurements before and after it: a
//! disturbance is bridged from both sides and the bias learned at a later
//! rest corrects the motion before it.

use std::ops::Range;

use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

use super::{strapdown_turn, Estimate, Flags, References, Sample, Series, Setting, Tunable};
use crate::attitude::{from_rotation_vector, PackedQuaternion};

type Matrix6 = SMatrix<f64, 6, 6>;
type Vector6 = SVector<f64, 6>;

/// Settings of the smoother.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmootherSettings {
    /// Gyroscope noise density, in rad/s/√Hz. Default 0.005 (0.3 °/s at
    /// 100 Hz, about what the ITG-3200 and the BROAD IMU show at rest).
    pub gyroscope_noise: f64,
    /// Gyroscope-bias random walk, in rad/s²/√Hz. Default 0.0002 (the bias
    /// may wander by 0.1 °/s over a few minutes).
    pub bias_random_walk: f64,
    /// Noise of the accelerometer's direction at rest, in rad. Default 0.03.
    pub accelerometer_noise_rad: f64,
    /// Extra accelerometer noise per g of |a| away from 1 g, in rad.
    /// Default 10: a 0.1 g push makes a sample worth a hundredth of one at rest.
    pub acceleration_noise_rad_per_g: f64,
    /// Extra accelerometer noise per rad/s of rotation rate, in rad. Default
    /// 0.05 (a turning hand also accelerates the board).
    pub rotation_noise_rad_per_rad_s: f64,
    /// Squared Mahalanobis distance beyond which an accelerometer sample is
    /// left out. Default 100: only the grossly implausible (taps, knocks);
    /// the noise model handles ordinary accelerations.
    pub accelerometer_gate: f64,
    /// Noise of the magnetometer's direction, in rad. Default 0.25: the
    /// field indoors is bent by a few degrees from place to place, and the
    /// error is correlated over time, so each sample is worth little.
    pub magnetometer_noise_rad: f64,
    /// Largest relative departure of |m| from the capture's median for the
    /// field to count as undisturbed. Default 0.02: a clean field holds its
    /// magnitude within 1–1.5 %; an offline estimator can afford to be
    /// strict, as it bridges the gaps from both sides.
    pub magnetic_norm_tolerance: f64,
    /// Largest departure of the field's dip from the capture's median, in °. Default 8.
    pub magnetic_dip_tolerance_deg: f64,
    /// Noise of the zero-rate measurement at rest, in rad/s. Default 0.02
    /// (rest windows allow a 0.5 °/s spread, and a hand-held pause trembles).
    pub rest_rate_noise: f64,
    /// Initial uncertainty of the attitude, in rad. Default 0.05.
    pub initial_attitude_sigma_rad: f64,
    /// Initial uncertainty of the residual bias, in rad/s. Default 0.01.
    pub initial_bias_sigma: f64,
}

impl Default for SmootherSettings {
    fn default() -> Self {
        SmootherSettings {
            gyroscope_noise: 0.005,
            bias_random_walk: 0.0002,
            accelerometer_noise_rad: 0.03,
            acceleration_noise_rad_per_g: 10.0,
            rotation_noise_rad_per_rad_s: 0.05,
            accelerometer_gate: 100.0,
            magnetometer_noise_rad: 0.25,
            magnetic_norm_tolerance: 0.02,
            magnetic_dip_tolerance_deg: 8.0,
            rest_rate_noise: 0.02,
            initial_attitude_sigma_rad: 0.05,
            initial_bias_sigma: 0.01,
        }
    }
}

macro_rules! setting {
    ($field:ident, $doc:expr, $min:expr, $max:expr) => {
        Setting { name: stringify!($field), doc: $doc, min: $min, max: $max, get: |s| s.$field, set: |s, v| s.$field = v }
    };
}

impl Tunable for SmootherSettings {
    const SETTINGS: &'static [Setting<Self>] = &[
        setting!(gyroscope_noise, "gyroscope noise density, rad/s/√Hz", 1e-6, 1.0),
        setting!(bias_random_walk, "gyroscope-bias random walk, rad/s²/√Hz", 0.0, 1.0),
        setting!(accelerometer_noise_rad, "noise of the accelerometer's direction at rest, rad", 1e-4, 10.0),
        setting!(acceleration_noise_rad_per_g, "extra accelerometer noise per g of |a| away from 1 g, rad", 0.0, 1000.0),
        setting!(rotation_noise_rad_per_rad_s, "extra accelerometer noise per rad/s of rotation rate, rad", 0.0, 100.0),
        setting!(accelerometer_gate, "squared Mahalanobis distance beyond which an accelerometer sample is left out", 1.0, 1e9),
        setting!(magnetometer_noise_rad, "noise of the magnetometer's direction, rad", 1e-4, 10.0),
        setting!(magnetic_norm_tolerance, "largest relative departure of |m| from its median before the field is disturbed", 0.0, 10.0),
        setting!(magnetic_dip_tolerance_deg, "largest departure of the dip from its median before the field is disturbed, °", 0.0, 90.0),
        setting!(rest_rate_noise, "noise of the zero-rate measurement at rest, rad/s", 1e-6, 1.0),
        setting!(initial_attitude_sigma_rad, "initial uncertainty of the attitude, rad", 1e-6, 10.0),
        setting!(initial_bias_sigma, "initial uncertainty of the residual gyroscope bias, rad/s", 1e-6, 1.0),
    ];
}

/// The smoother: settings and the reference frame.
#[derive(Debug, Clone)]
pub struct Smoother {
    settings: SmootherSettings,
    references: References,
}

/// What the forward pass keeps of each step for the backward pass.
struct Step {
    /// `C_k`, the smoother gain from sample k+1 back to k.
    gain: Matrix6,
    /// The correction the forward pass applied at sample k+1.
    correction: Vector6,
}

/// The forward filter's state before a sample.
#[derive(Debug, Clone, Copy)]
struct Filter {
    attitude: UnitQuaternion<f64>,
    bias: Vector3<f64>,
    covariance: Matrix6,
}

/// One sample as a step of the filter reads it.
#[derive(Clone, Copy)]
struct At<'a> {
    /// Its index.
    k: usize,
    /// Its measurements.
    sample: &'a Sample,
    /// The rate of the sample before, rad/s (none for the first).
    previous_gyroscope: Option<Vector3<f64>>,
    /// Whether the field is disturbed there, when known already.
    known_disturbance: Option<bool>,
}

/// What every step of one run reads besides its sample.
#[derive(Clone, Copy)]
struct Pass<'a> {
    rest: &'a [bool],
    field: &'a FieldReference,
    up: Vector3<f64>,
}

/// Captures up to this many samples keep every smoother gain from the
/// forward pass (about 110 MB at most).
const STORED_STEPS: usize = 1 << 18;

/// Longer ones recompute the gains this many samples at a time.
const SEGMENT: usize = 4096;

/// The undisturbed field, as the capture's medians describe it.
struct FieldReference {
    norm: f64,
    dip_rad: f64,
}

impl Smoother {
    /// The smoother for a capture whose reference frame is `references`.
    pub fn new(settings: SmootherSettings, references: References) -> Self {
        Smoother { settings, references }
    }

    /// Runs it over the whole series: forward filter, backward smoother.
    /// `rest_windows` are the series' rest windows, where the rate is zero.
    pub fn run<'a>(&self, body: impl Into<Series<'a>>, rest_windows: &[Range<usize>]) -> Estimate {
        let body = body.into();
        let segment = if body.len() <= STORED_STEPS { body.len() } else { SEGMENT };
        self.run_in_segments(body, rest_windows, segment)
    }

    /// [`Smoother::run`] recomputing the smoother gains `segment` samples at
    /// a time on the way back (all kept from the forward pass when
    /// `segment` is the series' length).
    fn run_in_segments(&self, body: Series, rest_windows: &[Range<usize>], segment: usize) -> Estimate {
        let n = body.len();
        if n == 0 {
            return Estimate::default();
        }
        let s = &self.settings;
        let up = self.references.up.into_inner();
        let rest = rest_flags(body.len(), rest_windows);
        let field = self.field_reference(body);

        let mut filter = Filter { attitude: UnitQuaternion::identity(), bias: Vector3::zeros(), covariance: Matrix6::zeros() };
        filter.covariance.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(s.initial_attitude_sigma_rad.powi(2));
        filter.covariance.fixed_view_mut::<3, 3>(3, 3).fill_diagonal(s.initial_bias_sigma.powi(2));
        let pass = Pass { rest: &rest, field: &field, up };

        // Forward: the filter, keeping its state at the start of each
        // segment. A short capture is one segment whose smoother gains and
        // attitudes are kept as they come; a long one keeps neither and
        // recomputes them a segment at a time on the way back (the same
        // arithmetic, so the same numbers), so memory stays bounded: a gain
        // is 288 bytes, an attitude 32 (the smoothed ones are kept packed,
        // 12).
        let segment = segment.clamp(1, n);
        let whole = segment == n;
        let mut forward = Vec::with_capacity(if whole { n } else { segment });
        let mut flags = Vec::with_capacity(n);
        let mut checkpoints = Vec::with_capacity(n.div_ceil(segment));
        let mut steps: Vec<Step> = Vec::with_capacity(segment);
        let mut previous = None;
        for (k, sample) in body.samples_from(0).enumerate() {
            if k % segment == 0 {
                checkpoints.push(filter);
            }
            let at = At { k, sample: &sample, previous_gyroscope: previous, known_disturbance: None };
            let flag = self.step(&pass, at, &mut filter, whole.then_some(&mut steps));
            previous = Some(sample.gyroscope);
            if whole {
                forward.push(filter.attitude);
            }
            flags.push(flag);
        }

        // Backward: corrections from the future, one sample at a time; the
        // step of sample j corrects sample j − 1, so a segment's first step
        // corrects the last sample of the segment before it, which is
        // smoothed once that segment's attitudes are at hand. The last
        // sample has nothing after it and keeps the filter's attitude.
        let mut smoothed = vec![PackedQuaternion::default(); n];
        let mut error = Vector6::zeros();
        for (index, checkpoint) in checkpoints.iter().enumerate().rev() {
            let start = index * segment;
            let end = (start + segment).min(n);
            if !whole {
                steps.clear();
                forward.clear();
                let mut filter = *checkpoint;
                // From the sample before the segment, for its rate.
                let mut samples = body.samples_from(start.saturating_sub(1));
                let mut previous = if start > 0 { samples.next().map(|s| s.gyroscope) } else { None };
                for (k, sample) in (start..end).zip(samples) {
                    // The field's verdict as the first pass found it (the same
                    // sums on the same numbers), rather than its dip again.
                    let known_disturbance = Some(flags[k].magnetic_disturbance);
                    let at = At { k, sample: &sample, previous_gyroscope: previous, known_disturbance };
                    self.step(&pass, at, &mut filter, Some(&mut steps));
                    previous = Some(sample.gyroscope);
                    forward.push(filter.attitude);
                }
            }
            // A segment's last sample was corrected by the segment after it, if any.
            let last = end - 1;
            smoothed[last] = PackedQuaternion::new(&if end < n { apply(&forward[last - start], &error) } else { forward[last - start] });
            // `steps` holds samples max(start, 1)..end, in order.
            for (offset, step) in steps.iter().enumerate().rev() {
                let sample = start.max(1) + offset - 1;
                error = step.gain * (error + step.correction);
                if sample >= start && sample < last {
                    smoothed[sample] = PackedQuaternion::new(&apply(&forward[sample - start], &error));
                }
            }
        }
        Estimate { attitudes: smoothed.into(), flags }
    }

    /// One sample of the forward filter: predicts `filter` to sample
    /// `at.k` and updates it with that sample's measurements. Returns the
    /// sample's flags; when `k > 0`, adds what the backward pass needs to
    /// `steps`, if given.
    fn step(&self, pass: &Pass, at: At, filter: &mut Filter, steps: Option<&mut Vec<Step>>) -> Flags {
        let s = &self.settings;
        let Pass { rest, field, up } = *pass;
        let At { k, sample, previous_gyroscope, known_disturbance } = at;
        let at_rest = rest[k];
        let (mut attitude, mut bias) = (filter.attitude, filter.bias);
        let mut flag = Flags { rest: at_rest, ..Flags::default() };
        // The predicted covariance, and F P for F = [[turn, −Δt·I], [0, I]]
        // (the identity at the first sample), each built where it is kept:
        // a covariance is 288 bytes, and copies of them took some 8 % of the
        // smoother's time.
        let (predicted_covariance, forward) = match previous_gyroscope {
            Some(previous_gyroscope) => {
                let interval = sample.interval_s;
                let interval = if interval.is_finite() && interval > 0.0 { interval } else { 0.0 };
                let previous_rate = previous_gyroscope - bias;
                let rate = sample.gyroscope - bias;
                // The strapdown step, and the error's turn over it, its inverse.
                let turn = strapdown_turn(&previous_rate, &rate, interval);
                attitude *= turn;
                let turn_matrix = *turn.inverse().to_rotation_matrix().matrix();
                let forward = blocks::transition_times(&filter.covariance, &turn_matrix, interval);
                let predicted = blocks::predict(
                    &forward,
                    &turn_matrix,
                    interval,
                    s.gyroscope_noise.powi(2) * interval,
                    s.bias_random_walk.powi(2) * interval,
                );
                (predicted, forward)
            }
            None => (filter.covariance, filter.covariance),
        };

        let mut state = Vector6::zeros();
        // The covariance updated in place, measurement by measurement.
        filter.covariance = predicted_covariance;
        let updated = &mut filter.covariance;

        // Accelerometer: tilt.
        let force = sample.accelerometer;
        let magnitude = force.norm();
        if magnitude > 0.0 && magnitude.is_finite() {
            let measured = force / magnitude;
            let predicted = attitude.inverse() * up;
            let departure = (magnitude / self.references.up_magnitude_g - 1.0).abs();
            let rate = sample.gyroscope.norm();
            let sigma = if at_rest {
                s.accelerometer_noise_rad
            } else {
                s.accelerometer_noise_rad + s.acceleration_noise_rad_per_g * departure + s.rotation_noise_rad_per_rad_s * rate
            };
            let residual = measured - predicted;
            // The residual along `predicted` is second order: keep the
            // innovation covariance invertible with the full noise.
            let (innovation, covariance_ht) = blocks::direction_innovation(updated, &predicted, sigma.powi(2));
            if let Some(inverse) = innovation.try_inverse() {
                let distance = (residual.transpose() * inverse * residual)[0];
                if distance <= s.accelerometer_gate || at_rest {
                    let gain = covariance_ht * inverse;
                    state += gain * residual;
                    blocks::update(updated, &gain, &covariance_ht);
                } else {
                    flag.accelerometer_rejected = true;
                }
            }
        }

        // Magnetometer, when the field is undisturbed.
        let m = sample.magnetometer;
        let corrected = apply(&attitude, &state);
        // The dip against the estimated vertical: the accelerometer's
        // own would read every acceleration as a disturbance.
        let disturbed = known_disturbance.unwrap_or_else(|| !field.undisturbed(&m, &(corrected.inverse() * up), s));
        flag.magnetic_disturbance = disturbed;
        if !disturbed {
            let measured = m.normalize();
            let predicted = corrected.inverse() * self.references.field.into_inner();
            // The residual about the state corrected so far.
            let residual = measured - predicted;
            let noise = s.magnetometer_noise_rad.powi(2);
            let (innovation, covariance_ht) = blocks::direction_innovation(updated, &predicted, noise);
            if let Some(inverse) = innovation.try_inverse() {
                let gain = covariance_ht * inverse;
                state += gain * residual;
                blocks::update(updated, &gain, &covariance_ht);
            }
        }

        // At rest the true rate is zero: the gyroscope reads the bias.
        if at_rest {
            // H = [0, I]: H P Hᵀ is P's bias block, P Hᵀ its last three columns.
            let noise = s.rest_rate_noise.powi(2);
            let residual = sample.gyroscope - bias - Vector3::new(state[3], state[4], state[5]);
            let innovation = Matrix3::from_fn(|i, j| updated[(i + 3, j + 3)]) + Matrix3::identity() * noise;
            if let Some(inverse) = innovation.try_inverse() {
                let covariance_ht = blocks::Gain::from_fn(|i, j| updated[(i, j + 3)]);
                let gain = covariance_ht * inverse;
                state += gain * residual;
                blocks::update(updated, &gain, &covariance_ht);
            }
        }

        attitude = apply(&attitude, &state);
        bias += Vector3::new(state[3], state[4], state[5]);
        if k % 64 == 0 {
            attitude.renormalize();
        }
        if let Some(steps) = steps.filter(|_| k > 0) {
            // C = P Fᵀ P_pred⁻¹, as Cᵀ = P_pred⁻¹ (F P) (both symmetric),
            // solved by blocks.
            let smoother_gain = blocks::smoother_gain(&predicted_covariance, &forward)
                .unwrap_or_else(|| forward.transpose() * predicted_covariance.pseudo_inverse(1e-30).unwrap_or_default());
            steps.push(Step { gain: smoother_gain, correction: state });
        }
        filter.attitude = attitude;
        filter.bias = bias;
        flag
    }

    /// The undisturbed field's norm and dip: medians over the capture (an
    /// offline estimator may look at all of it).
    fn field_reference(&self, body: Series) -> FieldReference {
        let mut norms = Vec::with_capacity(body.len());
        let mut dips = Vec::with_capacity(body.len());
        for sample in body.samples_from(0) {
            if let Some(dip) = dip(&sample.magnetometer, &sample.accelerometer) {
                norms.push(sample.magnetometer.norm());
                dips.push(dip);
            }
        }
        FieldReference { norm: crate::stats::median_in_place(&mut norms), dip_rad: crate::stats::median_in_place(&mut dips) }
    }
}

impl FieldReference {
    fn undisturbed(&self, m: &Vector3<f64>, a: &Vector3<f64>, settings: &SmootherSettings) -> bool {
        let Some(dip) = dip(m, a) else { return false };
        (m.norm() / self.norm - 1.0).abs() <= settings.magnetic_norm_tolerance
            && (dip - self.dip_rad).abs() <= settings.magnetic_dip_tolerance_deg.to_radians()
    }
}

/// The field's dip below the horizontal, from the accelerometer's "up", in rad.
fn dip(m: &Vector3<f64>, a: &Vector3<f64>) -> Option<f64> {
    let (m_unit, a_unit) = (m.try_normalize(1e-12)?, a.try_normalize(1e-12)?);
    Some((-m_unit.dot(&a_unit)).clamp(-1.0, 1.0).asin())
}

/// The attitude corrected by an error state's rotation part.
fn apply(attitude: &UnitQuaternion<f64>, error: &Vector6) -> UnitQuaternion<f64> {
    attitude * from_rotation_vector(&Vector3::new(error[0], error[1], error[2]))
}

/// The covariance algebra of the filter by its 3×3 blocks: the error state
/// is (attitude, bias), `F`'s and every `H`'s blocks are identities, zeros
/// or 3×3 matrices, so each product is a few 3×3 ones instead of 6×6 ones
/// (the same sums but for the terms that are exactly zero).
mod blocks {
    use super::Matrix6;
    use nalgebra::{SMatrix, Vector3};

    type Matrix3 = nalgebra::Matrix3<f64>;

    /// A 6×6 gain, state by measurement.
    pub type Gain = SMatrix<f64, 6, 3>;

    // Blocks are copied element by element (`from_fn`): a view's
    // `into_owned` and `Matrix6::zeros` go through a generic iterator that
    // the wasm build did not inline (an eighth of the smoother's time there).

    /// `P = [[A, B], [Bᵀ, C]]`: (A, B, C).
    fn split(p: &Matrix6) -> (Matrix3, Matrix3, Matrix3) {
        let block = |row: usize, column: usize| Matrix3::from_fn(|i, j| p[(row + i, column + j)]);
        (block(0, 0), block(0, 3), block(3, 3))
    }

    /// `[[a, b], [c, d]]`.
    fn join(a: &Matrix3, b: &Matrix3, c: &Matrix3, d: &Matrix3) -> Matrix6 {
        Matrix6::from_fn(|i, j| match (i < 3, j < 3) {
            (true, true) => a[(i, j)],
            (true, false) => b[(i, j - 3)],
            (false, true) => c[(i - 3, j)],
            (false, false) => d[(i - 3, j - 3)],
        })
    }

    /// `F P` for `F = [[R, −Δt·I], [0, I]]`.
    pub fn transition_times(p: &Matrix6, r: &Matrix3, dt: f64) -> Matrix6 {
        let (a, b, c) = split(p);
        join(&(r * a - b.transpose() * dt), &(r * b - c * dt), &b.transpose(), &c)
    }

    /// `F P Fᵀ + diag(q_attitude·I, q_bias·I)` from `F P` (which the
    /// smoother's gain needs too): with `F P = [[X, Y], [Bᵀ, C]]` it is
    /// `[[X Rᵀ − Δt·Y, Y], [Yᵀ, C]]` plus the noise, the first block's
    /// upper triangle mirrored so that the result is exactly symmetric.
    pub fn predict(forward: &Matrix6, r: &Matrix3, dt: f64, q_attitude: f64, q_bias: f64) -> Matrix6 {
        let (x, y, c) = split(forward);
        let top = x * r.transpose() - y * dt;
        let top = Matrix3::from_fn(|i, j| if i <= j { top[(i, j)] } else { top[(j, i)] }) + Matrix3::identity() * q_attitude;
        join(&top, &y, &y.transpose(), &(c + Matrix3::identity() * q_bias))
    }

    /// The smoother gain `C = P Fᵀ P_pred⁻¹` from `P_pred` and `F P`, as
    /// the transpose of the solution `X` of `P_pred X = F P`, by blocks:
    /// with `P_pred = [[A, B], [Bᵀ, D]]` and `F P` split into its upper and
    /// lower three rows `M₁`, `M₂`, `W = A⁻¹B` and the Schur complement
    /// `S = D − Bᵀ W`, `X₂ = S⁻¹ (M₂ − Wᵀ M₁)` and `X₁ = A⁻¹ M₁ − W X₂`:
    /// two 3×3 inverses and 3×3 products, where a 6×6 Cholesky solve of six
    /// right-hand sides went through generic code that cost the page's
    /// module a sixth of the smoother's time. `None` when `A` or `S` is
    /// not invertible.
    pub fn smoother_gain(predicted: &Matrix6, forward: &Matrix6) -> Option<Matrix6> {
        let (a, b, d) = split(predicted);
        let a_inverse = a.try_inverse()?;
        let w = a_inverse * b;
        let schur_inverse = (d - b.transpose() * w).try_inverse()?;
        let rows = |first: usize| SMatrix::<f64, 3, 6>::from_fn(|i, j| forward[(first + i, j)]);
        let (upper, lower) = (rows(0), rows(3));
        let x2 = schur_inverse * (lower - w.transpose() * upper);
        let x1 = a_inverse * upper - w * x2;
        Some(Matrix6::from_fn(|i, j| if j < 3 { x1[(j, i)] } else { x2[(j - 3, i)] }))
    }

    /// For `H = [X, 0]` with `X = [v]×` (a direction measurement, `v` the
    /// predicted direction) and noise `r·I`: the innovation covariance
    /// `H P Hᵀ + R` and `P Hᵀ`. Products with `X` are cross products with
    /// `v`, each a third cheaper than the product with the matrix and the
    /// same sums (the matrix's zeros add nothing): row `i` of `P Hᵀ` is
    /// `v × (row i of P's first three columns)`, and column `j` of
    /// `X (P Hᵀ)`'s upper block is `v ×` its column `j`.
    pub fn direction_innovation(p: &Matrix6, v: &Vector3<f64>, r: f64) -> (Matrix3, SMatrix<f64, 6, 3>) {
        let mut p_ht = Gain::zeros();
        for i in 0..6 {
            let row = v.cross(&Vector3::new(p[(i, 0)], p[(i, 1)], p[(i, 2)]));
            p_ht[(i, 0)] = row.x;
            p_ht[(i, 1)] = row.y;
            p_ht[(i, 2)] = row.z;
        }
        let mut innovation = Matrix3::identity() * r;
        for j in 0..3 {
            let column = v.cross(&Vector3::new(p_ht[(0, j)], p_ht[(1, j)], p_ht[(2, j)]));
            innovation[(0, j)] += column.x;
            innovation[(1, j)] += column.y;
            innovation[(2, j)] += column.z;
        }
        (innovation, p_ht)
    }

    /// Updates the covariance `P` to `P − K (P Hᵀ)ᵀ` for the gain `K` and
    /// `P Hᵀ` of any measurement: `K (P Hᵀ)ᵀ = P Hᵀ S⁻¹ H P` is symmetric,
    /// so only the upper triangle is computed and then mirrored, which
    /// keeps the covariance exactly symmetric (and each element is read
    /// before it is written, so it can be done in place).
    pub fn update(p: &mut Matrix6, k: &Gain, p_ht: &Gain) {
        for j in 0..6 {
            for i in 0..=j {
                let reduction = k[(i, 0)] * p_ht[(j, 0)] + k[(i, 1)] * p_ht[(j, 1)] + k[(i, 2)] * p_ht[(j, 2)];
                p[(i, j)] -= reduction;
                p[(j, i)] = p[(i, j)];
            }
        }
    }

    #[cfg(test)]
    mod tests {
        use super::*;
        use approx::assert_relative_eq;
        use nalgebra::Rotation3;

        /// A covariance with every block full, from a fixed pseudo-random matrix.
        fn covariance() -> Matrix6 {
            let m = Matrix6::from_fn(|i, j| ((i * 7 + j * 13) % 11) as f64 * 0.01 - 0.05);
            m * m.transpose() + Matrix6::identity() * 1e-3
        }

        #[test]
        fn block_products_equal_the_full_matrices() {
            let p = covariance();
            let r = *Rotation3::from_scaled_axis(Vector3::new(0.02, -0.01, 0.03)).matrix();
            let dt = 0.01;
            let mut f = Matrix6::identity();
            f.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
            f.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-Matrix3::identity() * dt));
            let q = Matrix6::from_diagonal(&nalgebra::SVector::<f64, 6>::from([1e-6, 1e-6, 1e-6, 1e-9, 1e-9, 1e-9]));
            assert_relative_eq!(transition_times(&p, &r, dt), f * p, epsilon = 1e-15);
            let predicted = predict(&transition_times(&p, &r, dt), &r, dt, 1e-6, 1e-9);
            assert_relative_eq!(predicted, f * p * f.transpose() + q, epsilon = 1e-15);
            assert_eq!(predicted, predicted.transpose());
            // The gain against the dense inverse.
            let gain = smoother_gain(&predicted, &transition_times(&p, &r, dt)).unwrap();
            assert_relative_eq!(gain, p * f.transpose() * predicted.try_inverse().unwrap(), epsilon = 1e-13);
            assert!(smoother_gain(&Matrix6::zeros(), &p).is_none());

            // A direction measurement, H = [X, 0].
            let v = Vector3::new(0.1, -0.2, 0.97);
            let x = v.cross_matrix();
            let mut h = SMatrix::<f64, 3, 6>::zeros();
            h.fixed_view_mut::<3, 3>(0, 0).copy_from(&x);
            let noise = 0.03f64.powi(2);
            let (innovation, p_ht) = direction_innovation(&p, &v, noise);
            assert_relative_eq!(innovation, h * p * h.transpose() + Matrix3::identity() * noise, epsilon = 1e-15);
            assert_relative_eq!(p_ht, p * h.transpose(), epsilon = 1e-15);
            // The cross products make the same sums as the products with
            // the cross matrix's block, to the bit.
            let by_matrix = Gain::from_fn(|i, j| p[(i, j)]) * x.transpose();
            assert_eq!(p_ht, by_matrix);
            assert_eq!(innovation, x * Matrix3::from_fn(|i, j| by_matrix[(i, j)]) + Matrix3::identity() * noise);
            let k = p_ht * innovation.try_inverse().unwrap();
            // With the optimal gain the short form equals the Joseph form
            // `(I − KH) P (I − KH)ᵀ + K R Kᵀ`, dense.
            let joseph = |h: &SMatrix<f64, 3, 6>, k: &Gain| {
                let a = Matrix6::identity() - k * h;
                a * p * a.transpose() + k * (Matrix3::identity() * noise) * k.transpose()
            };
            let mut short = p;
            update(&mut short, &k, &p_ht);
            assert_relative_eq!(short, joseph(&h, &k), epsilon = 1e-14);
            assert_eq!(short, short.transpose());

            // The rate at rest, H = [0, I].
            let mut h = SMatrix::<f64, 3, 6>::zeros();
            h.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
            let p_ht = p * h.transpose();
            let k = p_ht * (h * p * h.transpose() + Matrix3::identity() * noise).try_inverse().unwrap();
            let mut short = p;
            update(&mut short, &k, &p_ht);
            assert_relative_eq!(short, joseph(&h, &k), epsilon = 1e-14);
            assert_eq!(short, short.transpose());
        }
    }
}

/// Whether each sample lies in a rest window.
fn rest_flags(n: usize, windows: &[Range<usize>]) -> Vec<bool> {
    let mut flags = vec![false; n];
    for window in windows {
        flags[window.start.min(n)..window.end.min(n)].iter_mut().for_each(|f| *f = true);
    }
    flags
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::corrected::{analyze, CorrectedSettings};
    use crate::simulate::{simulate, Scenario, SimulatorSettings};

    #[test]
    fn recomputing_the_gains_by_segments_gives_the_same_numbers() {
        let motion = simulate(Scenario::Motion, 3, &SimulatorSettings { samples: 3000, ..Default::default() });
        let analysis = analyze(&motion.capture, None, &CorrectedSettings { check_alignment: false, ..Default::default() }).unwrap();
        let body = analysis.calibrated_body(&motion.capture).unwrap();
        let windows = crate::calibration::rest_windows(&body, &Default::default());
        let smoother = Smoother::new(SmootherSettings::default(), analysis.references());
        let whole = smoother.run_in_segments((&body).into(), &windows, usize::MAX);
        for segment in [1, 7, 256, 1000, 2999] {
            let parts = smoother.run_in_segments((&body).into(), &windows, segment);
            assert_eq!(parts.attitudes, whole.attitudes, "segment {segment}");
            assert_eq!(parts.flags, whole.flags, "segment {segment}");
        }
        // Read from the counts, segment by segment: the same again.
        let counts = analysis.counts(&motion.capture);
        let parts = smoother.run_in_segments(Series::FromCounts { counts, time_s: &body.time_s }, &windows, 256);
        assert_eq!(parts, whole);
    }
}
