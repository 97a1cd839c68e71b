//! Attitude methods on analytic cases: identity, ±90° and 180° about each
//! axis, constant rates against the closed form, random rotations against
//! nalgebra.
#![cfg(not(target_arch = "wasm32"))]

use std::f64::consts::{FRAC_PI_2, PI};

use approx::assert_relative_eq;
use attitude_lab::attitude::{strapdown, trapezoid_per_axis, triad, EulerAngles, EulerSequence};
use attitude_lab::simulate::{simulate, Scenario, SimulatorSettings};
use nalgebra::{Rotation3, Unit, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};

/// Specific force ("up" is −z in NED) and a field with a 30° upward dip.
fn references() -> (Vector3<f64>, Vector3<f64>) {
    (Vector3::new(0.0, 0.0, -1.0), Vector3::new(0.26, 0.0, -0.15))
}

/// The special cases: identity, ±90° and 180° about each axis.
fn special_rotations() -> Vec<(&'static str, Rotation3<f64>)> {
    let mut cases = vec![("identity", Rotation3::identity())];
    for (name, axis) in [("x", Vector3::x_axis()), ("y", Vector3::y_axis()), ("z", Vector3::z_axis())] {
        for (label, angle) in [("+90", FRAC_PI_2), ("-90", -FRAC_PI_2), ("180", PI)] {
            cases.push((Box::leak(format!("{label} about {name}").into_boxed_str()), Rotation3::from_axis_angle(&axis, angle)));
        }
    }
    cases
}

#[test]
fn triad_recovers_each_special_rotation() {
    let (gravity, field) = references();
    for (name, truth) in special_rotations() {
        let body_gravity = truth.inverse() * gravity;
        let body_field = truth.inverse() * field;
        let estimate = triad(&body_gravity, &body_field, &gravity, &field).unwrap();
        assert_relative_eq!(estimate, truth, epsilon = 1e-12);
        // The estimate maps body observations back onto the references.
        assert_relative_eq!(estimate * body_gravity, gravity, epsilon = 1e-12);
        let quaternion = UnitQuaternion::from_rotation_matrix(&estimate);
        assert_relative_eq!(quaternion.angle(), truth.angle(), epsilon = 1e-9);
        assert!(estimate.angle_to(&truth) < 1e-12, "{name}");
    }
}

#[test]
fn triad_refuses_parallel_or_zero_vectors() {
    let up = Vector3::new(0.0, 0.0, 1.0);
    assert!(triad(&up, &(2.0 * up), &up, &Vector3::x()).is_none());
    assert!(triad(&Vector3::zeros(), &Vector3::x(), &up, &Vector3::x()).is_none());
    assert!(triad(&up, &Vector3::x(), &up, &(-up)).is_none());
}

#[test]
fn euler_angles_of_the_special_rotations() {
    // (rotation, roll, pitch, yaw) in degrees, for both sequences: single-axis
    // rotations read the same in 3-2-1 and 1-2-3.
    let x90 = Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
    let z_neg90 = Rotation3::from_axis_angle(&Vector3::z_axis(), -FRAC_PI_2);
    let x180 = Rotation3::from_axis_angle(&Vector3::x_axis(), PI);
    let y45 = Rotation3::from_axis_angle(&Vector3::y_axis(), PI / 4.0);
    let table = [
        (Rotation3::identity(), [0.0f64, 0.0, 0.0]),
        (x90, [90.0, 0.0, 0.0]),
        (z_neg90, [0.0, 0.0, -90.0]),
        (x180, [180.0, 0.0, 0.0]),
        (y45, [0.0, 45.0, 0.0]),
    ];
    for sequence in [EulerSequence::ZyxYawPitchRoll, EulerSequence::XyzRollPitchYaw] {
        for (rotation, expected) in &table {
            let angles = EulerAngles::from_rotation(rotation, sequence).degrees();
            for k in 0..3 {
                assert_relative_eq!(angles[k].abs(), expected[k].abs(), epsilon = 1e-9);
                if expected[k].abs() != 180.0 {
                    assert_relative_eq!(angles[k], expected[k], epsilon = 1e-9);
                }
            }
        }
    }
}

#[test]
fn euler_sequences_differ_for_compound_rotations_and_round_trip() {
    let angles = EulerAngles { roll: 0.3, pitch: -0.5, yaw: 1.2 };
    let zyx = angles.to_rotation(EulerSequence::ZyxYawPitchRoll);
    let xyz = angles.to_rotation(EulerSequence::XyzRollPitchYaw);
    // nalgebra's from_euler_angles is the 3-2-1 composition Rz·Ry·Rx.
    assert_relative_eq!(zyx, Rotation3::from_euler_angles(0.3, -0.5, 1.2), epsilon = 1e-12);
    assert!(zyx.angle_to(&xyz) > 0.1);
    for (sequence, rotation) in [(EulerSequence::ZyxYawPitchRoll, zyx), (EulerSequence::XyzRollPitchYaw, xyz)] {
        let back = EulerAngles::from_rotation(&rotation, sequence);
        assert_relative_eq!(back.roll, 0.3, epsilon = 1e-12);
        assert_relative_eq!(back.pitch, -0.5, epsilon = 1e-12);
        assert_relative_eq!(back.yaw, 1.2, epsilon = 1e-12);
    }
    // The 3-2-1 reading agrees with nalgebra's own.
    let (roll, pitch, yaw) = zyx.euler_angles();
    let ours = EulerAngles::from_rotation(&zyx, EulerSequence::ZyxYawPitchRoll);
    assert_relative_eq!([ours.roll, ours.pitch, ours.yaw].as_slice(), [roll, pitch, yaw].as_slice(), epsilon = 1e-12);
}

#[test]
fn gimbal_lock_is_flagged_near_plus_minus_90_pitch_in_both_sequences() {
    let margin = 10f64.to_radians();
    for sequence in [EulerSequence::ZyxYawPitchRoll, EulerSequence::XyzRollPitchYaw] {
        for (pitch_deg, locked) in [(0.0, false), (79.0, false), (81.0, true), (90.0, true), (-85.0, true), (-60.0, false)] {
            let rotation = Rotation3::from_axis_angle(&Vector3::y_axis(), f64::to_radians(pitch_deg));
            let angles = EulerAngles::from_rotation(&rotation, sequence);
            assert_eq!(angles.near_gimbal_lock(margin), locked, "{sequence} pitch {pitch_deg}");
        }
    }
}

#[test]
fn strapdown_matches_the_closed_form_for_a_constant_rate() {
    // Constant body rate ω from q0: q(t) = q0 ⊗ exp(ω t / 2), exactly, at any step.
    let q0 = UnitQuaternion::from_euler_angles(0.2, -0.1, 0.7);
    let rate = Vector3::new(0.3, -1.1, 0.6);
    let time: Vec<f64> = (0..=300).map(|k| k as f64 * 0.033).collect();
    let attitudes = strapdown(q0, &time, &vec![rate; time.len()]);
    for (t, q) in time.iter().zip(&attitudes) {
        let expected = q0 * UnitQuaternion::from_scaled_axis(rate * *t);
        assert_relative_eq!(q.angle_to(&expected), 0.0, epsilon = 1e-9);
    }
}

#[test]
fn trapezoid_matches_the_closed_form_for_a_linear_rate() {
    // ω(t) = a + b t integrates to a t + b t²/2, which the trapezoid rule gets exactly.
    let time: Vec<f64> = [0.0, 0.03, 0.07, 0.1, 0.5, 0.52].to_vec();
    let (a, b) = (Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.3, 0.1, -4.0));
    let rates: Vec<Vector3<f64>> = time.iter().map(|t| a + b * *t).collect();
    let angles = trapezoid_per_axis(&time, &rates);
    for (t, angle) in time.iter().zip(&angles) {
        assert_relative_eq!(*angle, a * *t + b * (t * t / 2.0), epsilon = 1e-12);
    }
}

#[test]
fn per_axis_trapezoid_is_wrong_for_rotations_about_two_axes_where_strapdown_is_right() {
    // 90° about x, then 90° about y (body axes): the true attitude is Rx·Ry.
    let dt = 0.001;
    let mut time = Vec::new();
    let mut rates = Vec::new();
    for k in 0..=2000 {
        time.push(k as f64 * dt);
        rates.push(if k < 1000 { Vector3::new(FRAC_PI_2, 0.0, 0.0) } else { Vector3::new(0.0, FRAC_PI_2, 0.0) });
    }
    let truth =
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2) * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2);
    let strapdown_end = *strapdown(UnitQuaternion::identity(), &time, &rates).last().unwrap();
    // The one sample straddling the switch averages the two rates.
    assert!(strapdown_end.angle_to(&truth).to_degrees() < 0.2);
    let angles = *trapezoid_per_axis(&time, &rates).last().unwrap();
    let per_axis = UnitQuaternion::from_euler_angles(angles.x, angles.y, angles.z);
    assert!(per_axis.angle_to(&truth).to_degrees() > 45.0);
}

#[test]
fn triad_recovers_random_rotations_from_the_simulators_noise_free_vectors() {
    // Random attitudes: TRIAD from the ideal body vectors equals nalgebra's rotation.
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(42);
    let (gravity, field) = references();
    for _ in 0..1000 {
        let axis = Unit::new_normalize(Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)));
        let truth = Rotation3::from_axis_angle(&axis, rng.random_range(-PI..PI));
        let estimate = triad(&(truth.inverse() * gravity), &(truth.inverse() * field), &gravity, &field).unwrap();
        assert_relative_eq!(estimate, truth, epsilon = 1e-9);
    }
    // And along the simulated motion capture, from its error-free measurements.
    let simulated = simulate(Scenario::Motion, 3, &SimulatorSettings::ideal());
    let (up, north) = {
        let first = simulated.truth[0];
        (first * simulated.ideal[0].specific_force, first * simulated.ideal[0].field)
    };
    for (truth, ideal) in simulated.truth.iter().zip(&simulated.ideal) {
        let estimate = triad(&ideal.specific_force, &ideal.field, &up, &north).unwrap();
        assert_relative_eq!(UnitQuaternion::from_rotation_matrix(&estimate).angle_to(truth), 0.0, epsilon = 1e-9);
    }
}
