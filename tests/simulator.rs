//! The simulator: determinism, the lab's file format, and the statistics its
//! sensor model promises.
#![cfg(not(target_arch = "wasm32"))]

use approx::assert_relative_eq;
use attitude_lab::capture::{parse, ParseOptions, TimeColumn};
use attitude_lab::sensor::{AxisMaps, BodySeries, SensorModel};
use attitude_lab::simulate::{simulate, simulate_lab, BoardErrors, MagneticField, Scenario, SimulatorSettings};
use attitude_lab::stats;
use nalgebra::Vector3;

#[test]
fn the_same_seed_gives_the_same_captures_and_another_seed_others() {
    let a = simulate_lab(5, &SimulatorSettings::default());
    let b = simulate_lab(5, &SimulatorSettings::default());
    let c = simulate_lab(6, &SimulatorSettings::default());
    for i in 0..4 {
        assert_eq!(a[i].lab_format(), b[i].lab_format());
        assert_ne!(a[i].lab_format(), c[i].lab_format());
    }
    // The four captures of one seed are not copies of each other.
    assert_ne!(a[0].lab_format(), a[1].lab_format());
}

#[test]
fn captures_are_in_the_labs_exact_format() {
    for simulated in simulate_lab(1, &SimulatorSettings::default()) {
        let text = simulated.lab_format();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 1000);
        for line in &lines {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), 10, "{line}");
            assert!(fields.iter().all(|f| f.parse::<i64>().is_ok()), "not integer counts: {line}");
        }
        assert!(lines[0].ends_with(",5"), "the first interval is 5 ms: {}", lines[0]);
        let parsed = parse(simulated.scenario.file_name(), text.as_bytes(), ParseOptions::default()).unwrap();
        assert_eq!(parsed, simulated.capture);
        assert_eq!(parsed.time_column, TimeColumn::Interval);
        let timing = parsed.timing();
        assert!((29.0..31.5).contains(&timing.mean_rate_hz), "{}", timing.mean_rate_hz);
        assert!(timing.gaps.is_empty());
        assert_eq!(simulated.truth.len(), 1000);
        assert_eq!(simulated.truth_csv().lines().count(), 1001);
    }
}

#[test]
fn about_43_percent_of_rows_repeat_the_previous_magnetometer_triple() {
    let capture = simulate(Scenario::Rest, 2, &SimulatorSettings::default()).capture;
    let repeats = capture.samples.iter().zip(capture.samples.iter().skip(1)).filter(|(a, b)| a.magnetometer == b.magnetometer).count();
    let share = repeats as f64 / (capture.len() - 1) as f64;
    assert!((0.38..0.48).contains(&share), "{share}");
}

#[test]
fn rest_statistics_match_the_sensor_model() {
    let capture = simulate(Scenario::Rest, 3, &SimulatorSettings::default()).capture;
    let errors = BoardErrors::default();
    let channel = |f: &dyn Fn(&attitude_lab::capture::RawSample) -> f64| capture.samples.iter().map(|s| f(&s)).collect::<Vec<f64>>();
    let gyroscope = [channel(&|s| s.gyroscope.x), channel(&|s| s.gyroscope.y), channel(&|s| s.gyroscope.z)];
    for (channel, bias) in gyroscope.iter().zip(errors.gyroscope_bias.iter()) {
        assert_relative_eq!(stats::mean(channel), *bias, epsilon = 0.15);
        // Rounding adds 1/12 LSB² to the 0.8² noise variance.
        let expected = (0.8f64.powi(2) + 1.0 / 12.0).sqrt();
        assert_relative_eq!(stats::standard_deviation(channel), expected, epsilon = 0.1);
    }
    // Level board, z down: the accelerometer's own z reads +1 g plus its offset.
    let accelerometer_z = channel(&|s| s.accelerometer.z);
    assert_relative_eq!(stats::mean(&accelerometer_z), 256.0 * 1.005 + 10.0, epsilon = 0.6);
    assert_relative_eq!(stats::standard_deviation(&accelerometer_z), 4.5, epsilon = 0.5);
    // The magnetometer sees the Earth's field plus its hard-iron offset: |m| ≈ 330 counts.
    let magnitude: Vec<f64> = capture.samples.iter().map(|s| s.magnetometer.norm()).collect();
    assert!((300.0..360.0).contains(&stats::mean(&magnitude)), "{}", stats::mean(&magnitude));
}

#[test]
fn ideal_measurements_are_the_references_turned_into_the_body_frame() {
    let simulated = simulate(Scenario::Motion, 4, &SimulatorSettings::default());
    let field = MagneticField::default().ned();
    for (q, ideal) in simulated.truth.iter().zip(&simulated.ideal) {
        assert_relative_eq!(q * ideal.specific_force, Vector3::new(0.0, 0.0, -1.0), epsilon = 1e-12);
        assert_relative_eq!(q * ideal.field, field, epsilon = 1e-12);
    }
    // A perfect board's counts, scaled and mapped, are the ideal measurements.
    let perfect = simulate(Scenario::Motion, 4, &SimulatorSettings::ideal());
    let body = BodySeries::from_capture(&perfect.capture, &SensorModel::default(), &AxisMaps::default()).unwrap();
    for (i, ideal) in perfect.ideal.iter().enumerate() {
        assert_relative_eq!(body.accelerometer[i], ideal.specific_force, epsilon = 1e-12);
        assert_relative_eq!(body.magnetometer[i], ideal.field, epsilon = 1e-12);
        assert_relative_eq!(body.gyroscope[i], ideal.rate, epsilon = 1e-12);
    }
}

#[test]
fn the_motion_turns_about_90_degrees_about_y_then_z_then_x() {
    let simulated = simulate(Scenario::Motion, 1, &SimulatorSettings::default());
    let truth = simulated.truth_from_start();
    let peak_about = |axis: Vector3<f64>, from: f64, to: f64| {
        truth
            .iter()
            .zip(simulated.capture.time_s.iter())
            .filter(|(_, t)| (from..to).contains(*t))
            .map(|(q, _)| q.scaled_axis().dot(&axis).to_degrees())
            .fold(0.0f64, |m, a| if a.abs() > m.abs() { a } else { m })
    };
    // Each swing goes to +90° first, then −90°.
    assert_relative_eq!(peak_about(Vector3::y(), 2.0, 6.0), 90.0, epsilon = 1.0);
    assert_relative_eq!(peak_about(Vector3::y(), 6.0, 10.0), -90.0, epsilon = 1.0);
    assert_relative_eq!(peak_about(Vector3::z(), 11.0, 15.0), 90.0, epsilon = 1.0);
    assert_relative_eq!(peak_about(Vector3::x(), 20.0, 24.0), 90.0, epsilon = 1.0);
    assert!(truth.last().unwrap().angle().to_degrees() < 1e-9);
}

#[test]
fn the_phone_disturbs_the_field_and_the_claps_the_accelerometer() {
    let lab = simulate_lab(8, &SimulatorSettings::default());
    let spread = |capture: &attitude_lab::capture::Capture, f: &dyn Fn(&attitude_lab::capture::RawSample) -> f64| {
        let values: Vec<f64> = capture.samples.iter().map(|s| f(&s)).collect();
        stats::standard_deviation(&values)
    };
    let (rest, phone, clap) = (&lab[0].capture, &lab[1].capture, &lab[2].capture);
    // The disturbance shows in the components (it is partly across the Earth's field).
    let strongest = |c: &attitude_lab::capture::Capture| {
        (0..3).map(|axis| spread(c, &|s: &attitude_lab::capture::RawSample| s.magnetometer[axis])).fold(0.0, f64::max)
    };
    assert!(strongest(phone) > 3.0 * strongest(rest), "{} vs {}", strongest(phone), strongest(rest));
    // Largest deviation of any accelerometer axis from its mean, in counts.
    let force_peak = |c: &attitude_lab::capture::Capture| {
        (0..3)
            .map(|axis| {
                let values: Vec<f64> = c.samples.iter().map(|s| s.accelerometer[axis]).collect();
                let mean = stats::mean(&values);
                values.iter().map(|v| (v - mean).abs()).fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    };
    // Rest noise peaks near 4σ ≈ 18 counts; a clap rings at up to 0.5 g = 128 counts.
    assert!(force_peak(clap) > 2.0 * force_peak(rest), "{} vs {}", force_peak(clap), force_peak(rest));
    // The gyroscope cannot tell the three apart.
    let gyro = |s: &attitude_lab::capture::RawSample| s.gyroscope.x;
    assert_relative_eq!(spread(phone, &gyro), spread(rest, &gyro), epsilon = 0.15);
}
