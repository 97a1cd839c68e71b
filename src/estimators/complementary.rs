//! A complementary filter: the gyroscope's integration, pulled slowly
//! towards what the accelerometer and magnetometer say (the explicit
//! complementary filter on SO(3) of Mahony, Hamel and Pflimlin, 2008).
//!
//! The gyroscope is trusted over short times (no noise from the vector
//! sensors), the vectors over long ones (no drift from a residual bias).
//! The magnetometer corrects heading only, so a magnetic disturbance cannot
//! tilt the estimate, and accelerometer samples whose magnitude is off by
//! more than a margin (the board accelerating, a clap) are not used.

use nalgebra::{UnitQuaternion, Vector3};

use super::{strapdown_step, Estimator, Flags, References, Sample, Setting, Tunable};
use crate::attitude::from_rotation_vector;

/// Settings of the complementary filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplementarySettings {
    /// Correction gain in rad/s per unit of vector error: errors decay with a
    /// time constant of 1/gain s. Default 0.2 (5 s): long enough to average
    /// TRIAD's noise, short enough to hold a residual bias of 0.1 °/s to
    /// about 0.5°.
    pub gain: f64,
    /// Largest relative deviation of |a| from its reference magnitude for a
    /// sample to correct tilt. Default 0.1 (10 %).
    pub accelerometer_rejection: f64,
    /// Weight of the heading correction from the magnetometer, relative to
    /// the accelerometer's. Default 1.
    pub magnetometer_weight: f64,
    /// Integral gain in rad/s² per unit of vector error: the filter learns a
    /// residual gyroscope bias, so it decays instead of holding an error of
    /// bias/gain. Default 0.01 (= gain²/4: critically damped).
    pub bias_gain: f64,
}

impl Default for ComplementarySettings {
    fn default() -> Self {
        ComplementarySettings { gain: 0.2, accelerometer_rejection: 0.1, magnetometer_weight: 1.0, bias_gain: 0.01 }
    }
}

impl Tunable for ComplementarySettings {
    const SETTINGS: &'static [Setting<Self>] = &[
        Setting {
            name: "gain_per_s",
            doc: "correction gain, 1/s: errors decay with a time constant of 1/gain",
            min: 0.0,
            max: 10.0,
            get: |s| s.gain,
            set: |s, v| s.gain = v,
        },
        Setting {
            name: "accelerometer_rejection",
            doc: "largest relative deviation of |a| from 1 g for a sample to correct tilt (fraction)",
            min: 0.0,
            max: 10.0,
            get: |s| s.accelerometer_rejection,
            set: |s, v| s.accelerometer_rejection = v,
        },
        Setting {
            name: "magnetometer_weight",
            doc: "weight of the magnetometer's heading correction relative to the accelerometer's",
            min: 0.0,
            max: 10.0,
            get: |s| s.magnetometer_weight,
            set: |s, v| s.magnetometer_weight = v,
        },
        Setting {
            name: "bias_gain_per_s2",
            doc: "integral gain, 1/s²: how fast a residual gyroscope bias is learned",
            min: 0.0,
            max: 10.0,
            get: |s| s.bias_gain,
            set: |s, v| s.bias_gain = v,
        },
    ];
}

/// Below this squared horizontal fraction of the field (a dip within about
/// 13° of vertical) the magnetometer gives no heading.
const MIN_HORIZONTAL_SQUARED: f64 = 0.05;

/// The complementary filter's state.
#[derive(Debug, Clone)]
pub struct Complementary {
    settings: ComplementarySettings,
    references: References,
    attitude: UnitQuaternion<f64>,
    bias: Vector3<f64>,
    previous_rate: Option<Vector3<f64>>,
    flags: Flags,
    steps: u64,
}

impl Complementary {
    /// Starts at `initial` (body → reference) with no bias learned.
    pub fn new(settings: ComplementarySettings, references: References, initial: UnitQuaternion<f64>) -> Self {
        Complementary {
            settings,
            references,
            attitude: initial,
            bias: Vector3::zeros(),
            previous_rate: None,
            flags: Flags::default(),
            steps: 0,
        }
    }

    /// Mahony's error `Σ wᵢ vᵢ × v̂ᵢ` (measured × predicted, body frame): the
    /// rotation rate that turns the estimate towards the measurements. Tilt
    /// comes from the accelerometer; heading from the field's horizontal
    /// direction, measured (tilt-compensated by the measured "up") against
    /// predicted, so that a tilt error does not leak into heading.
    fn vector_error(&mut self, sample: &Sample) -> Vector3<f64> {
        let to_body = self.attitude.inverse();
        let references = &self.references;
        let predicted_up = to_body * references.up.into_inner();
        let mut error = Vector3::zeros();
        let force = sample.accelerometer;
        let magnitude = force.norm();
        let trusted_up = (magnitude > 0.0
            && ((magnitude / references.up_magnitude_g) - 1.0).abs() <= self.settings.accelerometer_rejection)
            .then(|| force / magnitude);
        self.flags.accelerometer_rejected = trusted_up.is_none();
        if let Some(measured_up) = trusted_up {
            error += measured_up.cross(&predicted_up);
        }
        let horizontal = |field: Vector3<f64>, up: Vector3<f64>| {
            let part = field - field.dot(&up) * up;
            (part.norm_squared() > MIN_HORIZONTAL_SQUARED * field.norm_squared()).then(|| part.normalize())
        };
        let measured = horizontal(sample.magnetometer, trusted_up.unwrap_or(predicted_up));
        let predicted = horizontal(to_body * references.field.into_inner(), predicted_up);
        if let (Some(measured), Some(predicted)) = (measured, predicted) {
            error += self.settings.magnetometer_weight * measured.cross(&predicted).dot(&predicted_up) * predicted_up;
        }
        error
    }
}

impl Estimator for Complementary {
    fn update(&mut self, sample: &Sample) {
        let Some(previous) = self.previous_rate.replace(sample.gyroscope) else {
            return;
        };
        // Predict with the gyroscope, then correct against this sample's
        // vectors (comparing with the previous estimate would lag a step).
        let interval = sample.interval_s;
        self.attitude = strapdown_step(&self.attitude, &(previous - self.bias), &(sample.gyroscope - self.bias), interval);
        let correction = self.vector_error(sample);
        self.attitude *= from_rotation_vector(&(self.settings.gain * correction * interval));
        self.bias -= self.settings.bias_gain * correction * interval;
        self.steps += 1;
        if self.steps % 64 == 0 {
            self.attitude.renormalize();
        }
    }

    fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }

    fn flags(&self) -> Flags {
        self.flags
    }

    fn bias(&self) -> Vector3<f64> {
        self.bias
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    /// The vectors of a test run, as the batch run below takes them.
    struct VectorReferences<'a> {
        accelerometer: &'a [Vector3<f64>],
        magnetometer: &'a [Vector3<f64>],
        up: Unit<Vector3<f64>>,
        field: Unit<Vector3<f64>>,
        up_magnitude: f64,
    }

    /// Runs the filter over a series, one update per sample.
    fn complementary(
        initial: UnitQuaternion<f64>,
        time_s: &[f64],
        gyroscope: &[Vector3<f64>],
        vectors: &VectorReferences,
        settings: &ComplementarySettings,
    ) -> Vec<UnitQuaternion<f64>> {
        let references = References { up: vectors.up, field: vectors.field, up_magnitude_g: vectors.up_magnitude };
        let mut filter = Complementary::new(*settings, references, initial);
        (0..time_s.len())
            .map(|k| {
                let interval_s = if k == 0 { 0.0 } else { time_s[k] - time_s[k - 1] };
                let sample = Sample {
                    gyroscope: gyroscope[k],
                    accelerometer: vectors.accelerometer[k],
                    magnetometer: vectors.magnetometer[k],
                    interval_s,
                };
                filter.update(&sample);
                filter.attitude()
            })
            .collect()
    }

    fn constant(v: Vector3<f64>, n: usize) -> Vec<Vector3<f64>> {
        vec![v; n]
    }

    /// Board at rest at the identity, vectors exact, gyroscope still.
    fn at_rest(n: usize, start: UnitQuaternion<f64>, bias: Vector3<f64>, gain: f64) -> Vec<UnitQuaternion<f64>> {
        at_rest_with(n, start, bias, ComplementarySettings { gain, ..Default::default() })
    }

    fn at_rest_with(n: usize, start: UnitQuaternion<f64>, bias: Vector3<f64>, settings: ComplementarySettings) -> Vec<UnitQuaternion<f64>> {
        let time: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
        let up = Vector3::z_axis();
        let field = Unit::new_normalize(Vector3::new(0.8, 0.0, -0.5));
        let vectors = VectorReferences {
            accelerometer: &constant(up.into_inner(), n),
            magnetometer: &constant(field.into_inner(), n),
            up,
            field,
            up_magnitude: 1.0,
        };
        complementary(start, &time, &constant(bias, n), &vectors, &settings)
    }

    #[test]
    fn tilt_and_heading_errors_decay_with_the_time_constant_one_over_gain() {
        for (label, start) in [
            ("tilt", UnitQuaternion::from_euler_angles(3f64.to_radians(), 0.0, 0.0)),
            ("heading", UnitQuaternion::from_euler_angles(0.0, 0.0, 3f64.to_radians())),
        ] {
            // Without the integral term the error dynamics are first order.
            let attitudes =
                at_rest_with(301, start, Vector3::zeros(), ComplementarySettings { gain: 1.0, bias_gain: 0.0, ..Default::default() });
            // Small errors decay as e^(−gain·t): after 1 s about e⁻¹ is left.
            let ratio = attitudes[200].angle() / attitudes[100].angle();
            assert!((ratio - (-1.0f64).exp()).abs() < 0.01, "{label}: {ratio}");
        }
        // Large errors converge too.
        let proportional = ComplementarySettings { gain: 1.0, bias_gain: 0.0, ..Default::default() };
        let attitudes = at_rest_with(3001, UnitQuaternion::from_euler_angles(0.6, -0.4, 1.5), Vector3::zeros(), proportional);
        assert!(attitudes[3000].angle().to_degrees() < 0.01);
    }

    #[test]
    fn a_residual_bias_is_learned_where_strapdown_drifts() {
        // At rest with a bias of 1 °/s about x and about z: strapdown drifts
        // 42° in 30 s. Proportional correction alone holds bias/gain = 5° per
        // axis; the integral term peaks below that and then learns the bias.
        let bias = Vector3::new(1f64.to_radians(), 0.0, 1f64.to_radians());
        let attitudes = at_rest(12001, UnitQuaternion::identity(), bias, 0.2);
        let worst = attitudes.iter().map(|q| q.angle().to_degrees()).fold(0.0, f64::max);
        assert!(worst < 5.0 * 2f64.sqrt(), "{worst}");
        assert!(attitudes[12000].angle().to_degrees() < 0.1, "{}", attitudes[12000].angle().to_degrees());
        let time: Vec<f64> = (0..3001).map(|k| k as f64 * 0.01).collect();
        let strapdown = complementary(
            UnitQuaternion::identity(),
            &time,
            &constant(bias, 3001),
            &VectorReferences {
                accelerometer: &constant(Vector3::z(), 3001),
                magnetometer: &constant(Vector3::x(), 3001),
                up: Vector3::z_axis(),
                field: Vector3::x_axis(),
                up_magnitude: 1.0,
            },
            &ComplementarySettings { gain: 0.0, bias_gain: 0.0, ..Default::default() },
        );
        assert!(strapdown[3000].angle().to_degrees() > 40.0);
    }

    #[test]
    fn consistent_measurements_leave_the_gyroscope_alone() {
        // A constant turn about an oblique axis, exact gyroscope and vectors:
        // no correction, so the filter is exact like strapdown.
        let n = 2001;
        let time: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
        let rate = Vector3::new(0.3, -0.5, 0.8);
        let up = Vector3::z_axis();
        let field = Unit::new_normalize(Vector3::new(0.8, 0.0, -0.5));
        let truth: Vec<UnitQuaternion<f64>> = time.iter().map(|t| UnitQuaternion::from_scaled_axis(rate * *t)).collect();
        let accelerometer: Vec<Vector3<f64>> = truth.iter().map(|q| q.inverse() * up.into_inner()).collect();
        let magnetometer: Vec<Vector3<f64>> = truth.iter().map(|q| q.inverse() * field.into_inner()).collect();
        let vectors = VectorReferences { accelerometer: &accelerometer, magnetometer: &magnetometer, up, field, up_magnitude: 1.0 };
        let attitudes = complementary(UnitQuaternion::identity(), &time, &constant(rate, n), &vectors, &ComplementarySettings::default());
        let worst = attitudes.iter().zip(&truth).map(|(a, b)| a.angle_to(b)).fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst}");
    }

    #[test]
    fn accelerating_samples_do_not_tilt_it() {
        // At rest at the identity, but every sample's accelerometer shows a
        // 0.5 g push sideways: rejected, so the estimate stays level.
        let n = 1001;
        let time: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
        let up = Vector3::z_axis();
        let field = Unit::new_normalize(Vector3::new(0.8, 0.0, -0.5));
        let pushed = constant(Vector3::new(0.5, 0.0, 1.0), n);
        let vectors =
            VectorReferences { accelerometer: &pushed, magnetometer: &constant(field.into_inner(), n), up, field, up_magnitude: 1.0 };
        let attitudes =
            complementary(UnitQuaternion::identity(), &time, &constant(Vector3::zeros(), n), &vectors, &ComplementarySettings::default());
        assert!(attitudes[n - 1].angle().to_degrees() < 1e-9);
    }

    #[test]
    fn a_magnetic_disturbance_turns_heading_but_never_tilt() {
        let n = 2001;
        let time: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
        let up = Vector3::z_axis();
        let field = Unit::new_normalize(Vector3::new(0.8, 0.0, -0.5));
        // A disturbed field: rotated about x, which a full-vector filter would read as tilt.
        let disturbed = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.5) * field.into_inner();
        let vectors = VectorReferences {
            accelerometer: &constant(up.into_inner(), n),
            magnetometer: &constant(disturbed, n),
            up,
            field,
            up_magnitude: 1.0,
        };
        let attitudes =
            complementary(UnitQuaternion::identity(), &time, &constant(Vector3::zeros(), n), &vectors, &ComplementarySettings::default());
        let tilt = (attitudes[n - 1] * up.into_inner()).angle(&up).to_degrees();
        assert!(tilt < 0.01, "{tilt}");
    }
}
