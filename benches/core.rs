//! `cargo bench`: how long the core takes on the sizes the app promises
//! (a 100 000-row capture; a stream at thousands of lines per second).
//! Prints the median of a few runs; not part of the tests.

use std::time::Instant;

use attitude_lab::allan::allan_deviation;
use attitude_lab::analysis::{analyze, Settings};
use attitude_lab::attitude::EulerSequence;
use attitude_lab::calibration::{rest_windows, MagnetometerCalibration, RestDetection};
use attitude_lab::capture::{parse, ParseOptions};
use attitude_lab::compare::compare_attitudes;
use attitude_lab::estimators::{median_interval_s, Inputs, Method, Series};
use attitude_lab::live::{LiveSettings, LiveStream};
use attitude_lab::plot::{draw_sensors, ChartStyle};
use attitude_lab::presets::corrected::with_sequence;
use attitude_lab::sensor::SensorModel;
use attitude_lab::serial::{FramerSettings, LineFramer};
use attitude_lab::simulate::{simulate, Scenario, SimulatorSettings};
use attitude_lab::truth::{score_methods, Truth};
use plotters::prelude::*;

fn median_ms(runs: usize, mut work: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            work();
            start.elapsed().as_secs_f64() * 1000.0
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

fn main() {
    let rows = 100_000;
    let motion = simulate(Scenario::Motion, 1, &SimulatorSettings { samples: rows, ..Default::default() });
    let rest = simulate(Scenario::Rest, 1, &SimulatorSettings::default());
    let text = motion.lab_format();
    println!("capture: {rows} rows, {} bytes", text.len());

    let parse_ms = median_ms(5, || {
        parse("bench.csv", text.as_bytes(), ParseOptions::default()).unwrap();
    });
    println!("parse                          {parse_ms:8.1} ms  ({:.0} rows/ms)", rows as f64 / parse_ms);

    let analysis_ms = median_ms(3, || {
        analyze(&motion.capture, Some(&rest.capture), &Settings::default()).unwrap();
    });
    println!("both presets + alignment check {analysis_ms:8.1} ms");

    // Each method on its own, over the calibrated body series.
    let analysis = analyze(&motion.capture, Some(&rest.capture), &Settings::default()).unwrap();
    let corrected = &analysis.corrected;
    let body = corrected.calibrated_body(&motion.capture).unwrap();
    let windows = rest_windows(&body, &RestDetection::default());
    let inputs = Inputs {
        body: (&body).into(),
        references: corrected.references(),
        nominal_interval_s: median_interval_s(&body),
        rest_windows: &windows,
    };
    // Reading the calibrated series, as the methods do: held, or computed
    // from the capture's counts sample by sample (natively, the analysis's way).
    let from_counts = Series::FromCounts { counts: corrected.counts(&motion.capture), time_s: &body.time_s };
    for (name, series) in [("held", inputs.body), ("from the counts", from_counts)] {
        let ms = median_ms(5, || {
            let sum = series.samples_from(0).fold(0.0, |sum, s| sum + s.gyroscope.x + s.accelerometer.y + s.magnetometer.z);
            std::hint::black_box(sum);
        });
        println!("the series read, {name:<15}{ms:8.1} ms  ({:.1} ns/sample)", ms * 1e6 / rows as f64);
    }
    for &method in Method::all() {
        let ms = median_ms(3, || {
            method.run(&inputs, &Default::default());
        });
        println!("method {:<23} {ms:8.1} ms  ({:.0} ns/sample)", method.key(), ms * 1e6 / rows as f64);
    }
    // The metrics: every method's angles and errors against the reference
    // method, as the analysis reads them, once per sequence.
    let other = match corrected.settings.euler_sequence {
        EulerSequence::ZyxYawPitchRoll => EulerSequence::XyzRollPitchYaw,
        EulerSequence::XyzRollPitchYaw => EulerSequence::ZyxYawPitchRoll,
    };
    let reading_ms = median_ms(3, || {
        with_sequence(corrected.clone(), other, &mut |_, _| {});
    });
    println!("every method's angles again    {reading_ms:8.1} ms  (another Euler sequence, the rotation errors kept)");
    let reference = corrected.method(corrected.reference_method()).attitudes.to_vec();
    let estimate = corrected.method(Method::all()[1]).attitudes.to_vec();
    let vertical = nalgebra::Vector3::z_axis();
    let compare_ms = median_ms(5, || {
        compare_attitudes(&estimate, &reference, other, &vertical);
    });
    println!(
        "metrics of one method          {compare_ms:8.1} ms  ({:.0} ns/sample: both series' angles, every error)",
        compare_ms * 1e6 / rows as f64
    );
    let calibration_ms = median_ms(5, || {
        MagnetometerCalibration::default().fit(&body.magnetometer).ok();
        rest_windows(&body, &RestDetection::default());
    });
    println!("calibration (fit, rest windows) {calibration_ms:7.1} ms");
    let truth =
        Truth { name: "truth".into(), attitudes: motion.truth_from_start().into_iter().map(Some).collect(), movement: vec![true; rows] };
    let score_ms = median_ms(5, || {
        score_methods(corrected, &truth).unwrap();
    });
    println!("score every method vs truth    {score_ms:8.1} ms");
    let allan_ms = median_ms(3, || {
        allan_deviation(&motion.capture, &SensorModel::default()).unwrap();
    });
    println!("Allan deviation, six axes      {allan_ms:8.1} ms");

    let chart_ms = median_ms(5, || {
        let mut svg = String::new();
        let area = SVGBackend::with_string(&mut svg, (1200, 700)).into_drawing_area();
        draw_sensors(&area, &motion.capture, &SensorModel::default(), &ChartStyle::default()).unwrap();
    });
    println!("sensors chart (SVG, decimated) {chart_ms:8.1} ms");

    let framing_ms = median_ms(5, || {
        let mut framer = LineFramer::new(FramerSettings::default());
        let mut frames = Vec::new();
        for chunk in text.as_bytes().chunks(64) {
            framer.push(chunk, &mut frames);
            frames.clear();
        }
    });
    println!("framing in 64-byte chunks      {framing_ms:8.1} ms  ({:.0} lines/s)", rows as f64 / framing_ms * 1000.0);

    let live_ms = median_ms(5, || {
        let mut live = LiveStream::new(LiveSettings::default());
        for (i, chunk) in text.as_bytes().chunks(64).enumerate() {
            live.feed(chunk, i as f64);
        }
    });
    println!("live feed (TRIAD + VQF)        {live_ms:8.1} ms  ({:.0} lines/s)", rows as f64 / live_ms * 1000.0);
}
