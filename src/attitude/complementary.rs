//! A complementary filter: the gyroscope's integration, pulled slowly
//! towards what the accelerometer and magnetometer say (the explicit
//! complementary filter on SO(3) of Mahony, Hamel and Pflimlin, 2008).
//!
//! The gyroscope is trusted over short times (no noise from the vector
//! sensors), the vectors over long ones (no drift from a residual bias).
//! The magnetometer corrects heading only, so a magnetic disturbance cannot
//! tilt the estimate, and accelerometer samples whose magnitude is off by
//! more than a margin (the board accelerating, a clap) are not used.

use nalgebra::{Unit, UnitQuaternion, Vector3};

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

/// Vector observations for the filter, body frame, and their reference directions.
#[derive(Debug, Clone, Copy)]
pub struct VectorReferences<'a> {
    /// Specific force at each sample, in g, body frame.
    pub accelerometer: &'a [Vector3<f64>],
    /// Magnetic field at each sample (any unit), body frame.
    pub magnetometer: &'a [Vector3<f64>],
    /// "Up" (the specific force at rest) in the reference frame.
    pub up: Unit<Vector3<f64>>,
    /// The magnetic field's direction in the reference frame.
    pub field: Unit<Vector3<f64>>,
    /// The specific force's magnitude at rest, in g.
    pub up_magnitude: f64,
}

/// Below this squared horizontal fraction of the field (a dip within about
/// 13° of vertical) the magnetometer gives no heading.
const MIN_HORIZONTAL_SQUARED: f64 = 0.05;

/// Runs the filter from `initial` (body → reference); `time_s` in s,
/// `gyroscope` in rad/s (body frame, bias removed as far as known).
pub fn complementary(
    initial: UnitQuaternion<f64>,
    time_s: &[f64],
    gyroscope: &[Vector3<f64>],
    vectors: &VectorReferences,
    settings: &ComplementarySettings,
) -> Vec<UnitQuaternion<f64>> {
    let n = time_s.len().min(gyroscope.len()).min(vectors.accelerometer.len()).min(vectors.magnetometer.len());
    let mut attitudes = Vec::with_capacity(n);
    if n == 0 {
        return attitudes;
    }
    let mut attitude = initial;
    let mut bias = Vector3::zeros();
    attitudes.push(attitude);
    for k in 1..n {
        let interval = time_s[k] - time_s[k - 1];
        let rate = 0.5 * (gyroscope[k - 1] + gyroscope[k]) - bias;
        // Predict with the gyroscope, then correct against this sample's
        // vectors (comparing with the previous estimate would lag a step).
        attitude *= UnitQuaternion::from_scaled_axis(rate * interval);
        let correction = vector_error(&attitude, k, vectors, settings);
        attitude *= UnitQuaternion::from_scaled_axis(settings.gain * correction * interval);
        bias -= settings.bias_gain * correction * interval;
        if k % 64 == 0 {
            attitude.renormalize();
        }
        attitudes.push(attitude);
    }
    attitudes
}

/// Mahony's error `Σ wᵢ vᵢ × v̂ᵢ` (measured × predicted, body frame): the
/// rotation rate that turns the estimate towards the measurements. Tilt
/// comes from the accelerometer; heading from the field's horizontal
/// direction, measured (tilt-compensated by the measured "up") against
/// predicted, so that a tilt error does not leak into heading.
fn vector_error(attitude: &UnitQuaternion<f64>, k: usize, vectors: &VectorReferences, settings: &ComplementarySettings) -> Vector3<f64> {
    let to_body = attitude.inverse();
    let predicted_up = to_body * vectors.up.into_inner();
    let mut error = Vector3::zeros();
    let force = vectors.accelerometer[k];
    let magnitude = force.norm();
    let trusted_up = (magnitude > 0.0 && ((magnitude / vectors.up_magnitude) - 1.0).abs() <= settings.accelerometer_rejection)
        .then(|| force / magnitude);
    if let Some(measured_up) = trusted_up {
        error += measured_up.cross(&predicted_up);
    }
    let horizontal = |field: Vector3<f64>, up: Vector3<f64>| {
        let part = field - field.dot(&up) * up;
        (part.norm_squared() > MIN_HORIZONTAL_SQUARED * field.norm_squared()).then(|| part.normalize())
    };
    let measured = horizontal(vectors.magnetometer[k], trusted_up.unwrap_or(predicted_up));
    let predicted = horizontal(to_body * vectors.field.into_inner(), predicted_up);
    if let (Some(measured), Some(predicted)) = (measured, predicted) {
        error += settings.magnetometer_weight * measured.cross(&predicted).dot(&predicted_up) * predicted_up;
    }
    error
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let strapdown = crate::attitude::strapdown(UnitQuaternion::identity(), &time, &constant(bias, 3001));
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
