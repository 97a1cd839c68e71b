//! The corrected preset: against the simulator's truth, with bounds derived
//! from its sensor model, and on the real captures.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use approx::assert_relative_eq;
use attitude_lab::attitude::{EulerAngles, EulerSequence};
use attitude_lab::compare::{compare_attitudes, AttitudeComparison};
use attitude_lab::presets::corrected::{analyze, BiasSource, CorrectedAnalysis, CorrectedSettings, Method};
use attitude_lab::sensor::AxisMaps;
use attitude_lab::simulate::{simulate, simulate_lab, BoardErrors, Scenario, SimulatorSettings};
use nalgebra::Vector3;

const SEEDS: [u64; 4] = [1, 2, 3, 4];

/// Each method against the truth (relative to the start, the frame the preset
/// measures), on the simulated motion capture calibrated by the rest capture.
///
/// Bounds, from the default board (`BoardErrors::default`):
/// - TRIAD / quaternion: the accelerometer offset (−8, −5, 10) counts = 0.054 g
///   does not turn with the board, so a 90° turn can tilt TRIAD by up to
///   atan(2·0.054) ≈ 6.2°; noise of 3–4.5 counts adds about 1° rms. So RMS ≤ 4°,
///   95th percentile ≤ 6.5°, maximum ≤ 10°.
/// - strapdown / trapezoid (single-axis turns, where both are exact): scale
///   errors of up to 2 % on a 90° swing give 1.8°; the trapezoid rule at 30 Hz
///   on these swings adds about 0.3°; the residual bias is under 0.01 °/s.
///   So maximum ≤ 2.5°, RMS ≤ 1.2°.
/// - complementary filter: it follows the gyroscope (the strapdown bound)
///   and is pulled towards TRIAD with a 5 s time constant, so TRIAD's
///   offset errors during the 2 s swings come through attenuated to about a
///   quarter: RMS ≤ 1.5°, 95th percentile ≤ 2.5°, maximum ≤ 3° — well under
///   TRIAD's own.
/// - smoother, VQF, Madgwick: they too weigh TRIAD in over seconds (the
///   smoother from both sides in time, so it does best): bounds between the
///   two groups above, from their errors on seeds 1–4 with about a fifth
///   (smoother) to a third of margin.
#[test]
fn every_method_stays_within_its_error_bound_against_truth() {
    for seed in SEEDS {
        let lab = simulate_lab(seed, &SimulatorSettings::default());
        let (rest, motion) = (&lab[0], &lab[3]);
        let analysis = analyze(&motion.capture, Some(&rest.capture), &CorrectedSettings::default()).unwrap();
        let truth = motion.truth_from_start();
        let vertical = analysis.reference.accelerometer;
        for &method in Method::all() {
            let error = compare_attitudes(&analysis.method(method).attitudes.to_vec(), &truth, Default::default(), &vertical).total;
            let (rms, p95, max) = match method.key() {
                "triad" | "quat" => (4.0, 6.5, 10.0),
                "strapdown" | "trapz" => (1.2, 2.5, 2.5),
                "complementary" => (1.5, 2.5, 3.0),
                // Filters that weigh TRIAD in over seconds: between the two.
                "smoother" => (1.0, 2.2, 2.6),
                "vqf" => (2.5, 4.0, 5.0),
                // Madgwick's fixed-size gradient step jitters by 2β·Δt.
                "madgwick" => (2.5, 4.5, 6.0),
                // A method added later must at least do what TRIAD does.
                _ => (4.0, 6.5, 10.0),
            };
            assert!(
                error.rms_deg <= rms && error.p95_deg <= p95 && error.max_deg <= max,
                "seed {seed}, {method}: rms {:.2}°, p95 {:.2}°, max {:.2}°",
                error.rms_deg,
                error.p95_deg,
                error.max_deg
            );
        }
    }
}

#[test]
fn without_a_bias_estimate_the_complementary_filter_holds_where_strapdown_drifts() {
    // Rest detection off and no calibration capture: the gyroscope bias
    // (−2.9, 2.7, 0.6) °/s, 4 °/s in all, stays in the rates.
    let lab = simulate_lab(6, &SimulatorSettings::default());
    let settings = CorrectedSettings {
        rest: attitude_lab::calibration::RestDetection { gyroscope_std_max_deg_s: 0.0, ..Default::default() },
        ..Default::default()
    };
    let analysis = analyze(&lab[3].capture, None, &settings).unwrap();
    assert_eq!(analysis.bias_source, BiasSource::None);
    let truth = lab[3].truth_from_start();
    let error = |method| {
        compare_attitudes(&analysis.method(method).attitudes.to_vec(), &truth, Default::default(), &analysis.reference.accelerometer).total
    };
    let (strapdown, filter) = (error(method("strapdown")), error(method("complementary")));
    // Strapdown drifts by about 4 °/s × 33 s; the filter's proportional part
    // alone would hold bias/gain = 20°, and its integral term learns the bias.
    assert!(strapdown.max_deg > 80.0, "{strapdown:?}");
    assert!(filter.max_deg < 20.0 && filter.max_deg < strapdown.max_deg / 5.0, "{filter:?}");
}

#[test]
fn a_perfect_board_gives_triad_and_strapdown_within_integration_error() {
    let simulated = simulate(Scenario::Motion, 5, &SimulatorSettings::ideal());
    let analysis = analyze(&simulated.capture, None, &CorrectedSettings::default()).unwrap();
    let truth = simulated.truth_from_start();
    let vertical = analysis.reference.accelerometer;
    let triad = compare_attitudes(&analysis.method(method("triad")).attitudes.to_vec(), &truth, Default::default(), &vertical);
    let strapdown = compare_attitudes(&analysis.method(method("strapdown")).attitudes.to_vec(), &truth, Default::default(), &vertical);
    // TRIAD only errs by the reference window catching the first instant of motion.
    assert!(triad.total.max_deg < 0.01, "{:?}", triad.total);
    // The trapezoid-average rate at 30 Hz on 70 °/s half-cosine swings.
    assert!(strapdown.total.max_deg < 0.4, "{:?}", strapdown.total);
    assert!(analysis.magnetometer.unwrap().hard_iron.norm() < 1e-9);
}

#[test]
fn gyroscope_bias_comes_from_the_rest_capture() {
    let lab = simulate_lab(9, &SimulatorSettings::default());
    let analysis = analyze(&lab[3].capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
    assert!(
        matches!(&analysis.bias_source, BiasSource::Calibration { capture, window, at_rest: true } if capture == "sim_rest.csv" && window.len() == 1000)
    );
    let expected = BoardErrors::default().gyroscope_bias / 14.375;
    assert_relative_eq!(analysis.gyroscope_bias.map(f64::to_degrees), expected, epsilon = 0.02);
}

#[test]
fn without_calibration_the_bias_comes_from_a_rest_window_of_the_capture() {
    let motion = simulate(Scenario::Motion, 9, &SimulatorSettings::default());
    let analysis = analyze(&motion.capture, None, &CorrectedSettings::default()).unwrap();
    let BiasSource::RestWindow(window) = &analysis.bias_source else { panic!("{:?}", analysis.bias_source) };
    // The longest still stretch is the one after the last swing (about 5 s).
    assert!(window.len() > 100, "{window:?}");
    let expected = BoardErrors::default().gyroscope_bias / 14.375;
    assert_relative_eq!(analysis.gyroscope_bias.map(f64::to_degrees), expected, epsilon = 0.05);
    assert!(analysis.reference.at_rest);
}

#[test]
fn the_hard_iron_fit_finds_the_offset_on_motion_and_refuses_rest() {
    let lab = simulate_lab(11, &SimulatorSettings::default());
    let motion = analyze(&lab[3].capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
    let fit = motion.magnetometer.unwrap();
    // The simulated offset, in the magnetometer's axes, mapped to the body frame.
    let expected = AxisMaps::default().magnetometer.apply(&BoardErrors::default().magnetometer_offset);
    assert!((fit.hard_iron - expected).norm() < 0.004, "{:?} vs {expected:?}", fit.hard_iron);
    assert_relative_eq!(fit.radius, 0.30, epsilon = 0.01);
    let rest = analyze(&lab[0].capture, None, &CorrectedSettings::default()).unwrap();
    assert!(rest.magnetometer.unwrap_err().contains("too few directions"));
}

#[test]
fn gimbal_lock_is_flagged_only_around_the_90_degree_pitch_swings() {
    let motion = simulate(Scenario::Motion, 2, &SimulatorSettings::default());
    let analysis = analyze(&motion.capture, None, &CorrectedSettings::default()).unwrap();
    let strapdown = analysis.method(method("strapdown"));
    // Flagged where the pitch (3-2-1, read from the attitudes) is within the margin of ±90°.
    let margin = CorrectedSettings::default().gimbal_lock_margin_deg;
    let flagged: Vec<f64> = strapdown
        .attitudes
        .iter()
        .zip(analysis.time_s.iter())
        .filter(|(q, _)| EulerAngles::from_quaternion(q, EulerSequence::default()).pitch.to_degrees().abs() >= 90.0 - margin)
        .map(|(_, &t)| t)
        .collect();
    assert!(!flagged.is_empty());
    // The y swing peaks at ±90° at 4 s and 8 s (2 s lead-in, 2 s legs).
    assert!(flagged.iter().all(|t| (3.0..5.0).contains(t) || (7.0..9.0).contains(t)), "{flagged:?}");
    // The analysis read its angles in the default sequence.
    let reading = &strapdown.reading;
    assert_eq!(reading.gimbal_samples, flagged.len());
    let spans = &reading.gimbal_spans;
    assert!(flagged.iter().all(|t| spans.iter().any(|(start, end)| (start..=end).contains(&t))), "{spans:?}");
    assert!(spans.iter().all(|(start, end)| flagged.contains(start) && flagged.contains(end)), "{spans:?}");
}

#[test]
fn the_alignment_check_prefers_the_corrected_maps_on_the_simulator() {
    let lab = simulate_lab(4, &SimulatorSettings::default());
    for (maps, agree) in [(AxisMaps::default(), true), (AxisMaps::report(), false)] {
        let settings = CorrectedSettings { maps, ..Default::default() };
        let analysis = analyze(&lab[3].capture, Some(&lab[0].capture), &settings).unwrap();
        let check = analysis.alignment.unwrap();
        assert!(check.moving);
        assert_eq!(check.configured_is_best, agree, "{}", check.verdict());
        assert_eq!(check.best[0].accelerometer.to_string(), "(x, -y, -z)");
        assert_eq!(check.best[0].magnetometer.to_string(), "(-y, x, z)");
    }
}

#[test]
fn the_alignment_check_on_the_real_motion_capture() {
    let (Some(motion), Some(rest)) = (common::real_capture("data_mov.txt"), common::real_capture("data_parada.txt")) else {
        return;
    };
    // The lab's motion capture: about 5° median with the corrected maps; the report's
    // maps disagree by a median 15–36° with a 95th percentile near 150°.
    let corrected = analyze(&motion, Some(&rest), &CorrectedSettings::default()).unwrap().alignment.unwrap();
    assert!(corrected.configured.median_deg < 7.0, "{:?}", corrected.configured);
    assert!(corrected.configured_is_best);
    assert!(corrected.verdict().starts_with("The axis maps agree"));
    let settings = CorrectedSettings { maps: AxisMaps::report(), ..Default::default() };
    let report = analyze(&motion, Some(&rest), &settings).unwrap().alignment.unwrap();
    assert!((15.0..36.0).contains(&report.configured.median_deg), "{:?}", report.configured);
    assert!(report.configured.p95_deg > 120.0, "{:?}", report.configured);
    assert!(!report.configured_is_best);
    assert!(report.verdict().contains("accelerometer (x, -y, -z) with magnetometer (-y, x, z) agree best"), "{}", report.verdict());
}

#[test]
fn real_rest_captures_are_not_alignment_checked_and_keep_a_rest_bias() {
    for file in ["data_parada.txt", "data_cel.txt", "data_palmas.txt"] {
        let Some(capture) = common::real_capture(file) else { return };
        let analysis = analyze(&capture, None, &CorrectedSettings::default()).unwrap();
        assert!(!analysis.alignment.unwrap().moving, "{file}");
        // The lab's rest capture: gyro bias about (−2.9, 2.7, 0.5) °/s.
        let bias = analysis.gyroscope_bias.map(f64::to_degrees);
        assert!((bias - Vector3::new(-2.9, 2.7, 0.5)).norm() < 0.15, "{file}: {bias:?}");
        // At rest every method stays near the identity.
        let triad = &analysis.comparisons[0].1;
        assert!(triad.total.p95_deg < 3.0, "{file}: {:?}", triad.total);
    }
}

#[test]
fn a_twin_of_the_reference_is_compared_as_identical_and_computing_it_gives_only_rounding() {
    let lab = simulate_lab(2, &SimulatorSettings::default());
    // TRIAD first, the tables' reference, as `--methods triad,quat,trapz` makes it.
    let settings = CorrectedSettings { only: vec![method("triad"), method("quat"), method("trapz")], ..Default::default() };
    let analysis = analyze(&lab[3].capture, Some(&lab[0].capture), &settings).unwrap();
    assert_eq!(analysis.methods[0].method.key(), "triad");
    let (twin, comparison) =
        analysis.comparisons.iter().find(|(m, _)| m.key() == "quat").expect("the quaternion view of TRIAD is compared");
    assert_eq!(*comparison, AttitudeComparison::identical(), "{twin}");
    // What comparing the two series sample by sample computes: zero but for
    // the rounding of q ⊗ q⁻¹.
    let (quat, triad) = (analysis.method(method("quat")).attitudes.to_vec(), analysis.method(method("triad")).attitudes.to_vec());
    let computed = compare_attitudes(&quat, &triad, EulerSequence::default(), &analysis.reference.accelerometer);
    assert!(computed.axes.iter().all(|axis| axis.max_deg == 0.0), "{:?}", computed.axes);
    for stats in [computed.total, computed.heading, computed.inclination] {
        assert!(stats.max_deg < 1e-9, "{stats:?}");
    }
}

/// The method with this key.
fn method(key: &str) -> Method {
    Method::from_key(key).unwrap_or_else(|| panic!("no method {key}"))
}

#[test]
fn a_moving_calibration_capture_is_named_as_such_everywhere() {
    // A calibration capture that shakes from start to end: no rest in it.
    let lab = simulate_lab(3, &SimulatorSettings::default());
    let mut shaking = lab[0].capture.clone();
    shaking.samples.update(|k, sample| sample.gyroscope.x += 300.0 * (k as f64 / 3.0).sin());
    let analysis = analyze(&lab[3].capture, Some(&shaking), &CorrectedSettings::default()).unwrap();
    assert!(matches!(analysis.bias_source, BiasSource::Calibration { at_rest: false, .. }), "{:?}", analysis.bias_source);
    let table = attitude_lab::tables::calibration_table(&analysis);
    let bias_row = table.rows.iter().find(|r| r[0].starts_with("gyroscope bias")).unwrap();
    assert!(bias_row[2].contains("no stretch at rest") && !bias_row[2].contains("rest samples"), "{bias_row:?}");
    assert!(table.note.unwrap().contains("no stretch at rest"));
}

#[test]
fn samples_with_the_two_vectors_nearly_parallel_are_flagged_not_fatal() {
    // Tilt the field onto the accelerometer (3° apart) for 100 samples.
    let lab = simulate_lab(3, &SimulatorSettings::default());
    let mut capture = lab[3].capture.clone();
    capture.samples.update(|k, sample| {
        if (400..500).contains(&k) {
            let a = AxisMaps::default().accelerometer.apply(&sample.accelerometer).normalize();
            let tilted = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), 3f64.to_radians()) * a;
            sample.magnetometer = AxisMaps::default().magnetometer.inverse().apply(&(tilted * 300.0));
        }
    });
    let analysis = analyze(&capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
    let note = analysis.notes.iter().find(|n| n.contains("TRIAD cannot separate")).expect("a note on the parallel vectors");
    assert!(note.starts_with("100 samples") && note.contains(&format!("line {}", capture.lines.at(400))), "{note}");
    let verdict = attitude_lab::tables::alignment_table(analysis.alignment.as_ref().unwrap(), &analysis).note.unwrap();
    assert!(verdict.contains("TRIAD cannot separate"), "{verdict}");
    // TRIAD holds across them.
    let triad = analysis.method(method("triad")).attitudes.to_vec();
    assert!(triad[400..500].iter().all(|q| q.angle_to(&triad[399]) < 1e-12));
}

#[test]
fn a_calibration_capture_sampled_differently_is_questioned_in_the_notes() {
    let lab = simulate_lab(3, &SimulatorSettings::default());
    let same = analyze(&lab[3].capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
    assert!(!same.notes.iter().any(|n| n.contains("different boards")), "{:?}", same.notes);
    let mut other = lab[0].capture.clone();
    std::sync::Arc::make_mut(&mut other.time_s).iter_mut().for_each(|t| *t *= 0.6);
    let questioned = analyze(&lab[3].capture, Some(&other), &CorrectedSettings::default()).unwrap();
    assert!(questioned.notes.iter().any(|n| n.contains("different boards")), "{:?}", questioned.notes);
}

#[test]
fn progress_names_every_stage_in_order() {
    let lab = simulate_lab(3, &SimulatorSettings::default());
    let mut heard: Vec<(String, f64)> = Vec::new();
    attitude_lab::presets::corrected::analyze_with_progress(
        &lab[3].capture,
        Some(&lab[0].capture),
        &CorrectedSettings::default(),
        &mut |stage, done| heard.push((stage.to_string(), done)),
    )
    .unwrap();
    assert_eq!(heard.first().map(|h| h.0.as_str()), Some("calibration"));
    assert!(heard.windows(2).all(|w| w[0].1 <= w[1].1) && heard.iter().all(|h| (0.0..=1.0).contains(&h.1)), "{heard:?}");
    // The methods run (natively at once, so only the first is named), then
    // the alignment check, then the angles are read and compared.
    let stage = |name: &str| heard.iter().position(|h| h.0 == name).unwrap_or_else(|| panic!("no stage {name}: {heard:?}"));
    let check = stage("alignment check");
    assert!(stage(Method::all()[0].label()) < check, "{heard:?}");
    let reading = heard.iter().position(|h| h.0.starts_with("angles and comparisons: ")).expect("a reading stage");
    assert!(reading > check && heard[reading].1 >= 0.9, "{heard:?}");
    assert!(heard.last().is_some_and(|h| h.0.starts_with("angles and comparisons: ")), "{heard:?}");
}

/// The lab's simulated motion capture analysed with the default settings,
/// its calibrated series computed again, and the rest windows and nominal
/// interval the methods ran with.
struct AnalysedAgain {
    capture: attitude_lab::capture::Capture,
    analysis: CorrectedAnalysis,
    body: attitude_lab::sensor::BodySeries,
    windows: Vec<std::ops::Range<usize>>,
    interval_s: f64,
}

impl AnalysedAgain {
    fn new(seed: u64) -> Self {
        let lab = simulate_lab(seed, &SimulatorSettings::default());
        let analysis = analyze(&lab[3].capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
        let body = analysis.calibrated_body(&lab[3].capture).unwrap();
        let interval_s = attitude_lab::estimators::median_interval_s(&body);
        let windows = attitude_lab::calibration::rest_windows_at(&body, &CorrectedSettings::default().rest, interval_s);
        AnalysedAgain { capture: lab[3].capture.clone(), analysis, body, windows, interval_s }
    }

    /// What a job computes the series from: the counts and what calibration found.
    fn counts(&self) -> attitude_lab::estimators::handoff::Counts<'_> {
        self.analysis.counts(&self.capture)
    }

    /// What the methods ran over, from the series computed again.
    fn inputs(&self) -> attitude_lab::estimators::Inputs<'_> {
        attitude_lab::estimators::Inputs {
            body: (&self.body).into(),
            references: self.analysis.references(),
            nominal_interval_s: self.interval_s,
            rest_windows: &self.windows,
        }
    }
}

#[test]
fn the_calibrated_series_computed_again_is_the_one_the_methods_ran_on() {
    let again = AnalysedAgain::new(2);
    assert_eq!(again.body.time_s, again.analysis.time_s);
    let settings = CorrectedSettings::default();
    for method in [Method::best(), Method::triad(), Method::strapdown()] {
        let estimate = method.run(&again.inputs(), &settings.methods);
        assert_eq!(estimate.attitudes, again.analysis.method(method).attitudes, "{}", method.key());
    }
}

#[test]
fn the_series_read_from_the_counts_is_the_held_one_to_the_bit_and_every_method_gives_the_same() {
    use attitude_lab::estimators::{samples, Series};
    let again = AnalysedAgain::new(5);
    let from_counts = Series::FromCounts { counts: again.counts(), time_s: &again.body.time_s };
    assert_eq!(from_counts.len(), again.body.len());
    let (mut read, mut held) = (from_counts.samples_from(0), samples(&again.body));
    for i in 0..again.body.len() {
        let (a, b) = (read.next().unwrap(), held.next().unwrap());
        assert_eq!(
            [a.accelerometer, a.magnetometer, a.gyroscope].map(|v| v.map(f64::to_bits)),
            [b.accelerometer, b.magnetometer, b.gyroscope].map(|v| v.map(f64::to_bits)),
            "sample {i}"
        );
        assert_eq!(a.interval_s.to_bits(), b.interval_s.to_bits(), "sample {i}");
    }
    assert!(read.next().is_none() && held.next().is_none());
    // From part way, as the smoother reads a segment again.
    assert_eq!(from_counts.samples_from(700).next().unwrap().gyroscope, again.body.gyroscope[700]);
    assert_eq!(from_counts.samples_from(again.body.len() + 3).count(), 0);
    let settings = CorrectedSettings::default();
    let inputs = attitude_lab::estimators::Inputs { body: from_counts, ..again.inputs() };
    for &method in Method::all() {
        assert_eq!(method.run(&inputs, &settings.methods), method.run(&again.inputs(), &settings.methods), "{}", method.key());
    }
}

#[test]
fn each_online_method_s_batch_for_its_own_type_equals_the_one_through_the_trait_object() {
    use attitude_lab::estimators::{run_online, Context, Run};
    let again = AnalysedAgain::new(6);
    let (settings, inputs) = (CorrectedSettings::default(), again.inputs());
    let mut online = 0;
    for &method in Method::all() {
        let Run::Online(run) = method.info().run else { continue };
        let context = Context {
            references: inputs.references,
            nominal_interval_s: inputs.nominal_interval_s,
            rest_windows: inputs.rest_windows,
            settings: &settings.methods,
            key: method.key(),
        };
        let by_trait_object = run_online((run.start)(&context).as_mut(), inputs.body);
        assert_eq!(method.run(&inputs, &settings.methods), by_trait_object, "{}", method.key());
        online += 1;
    }
    assert_eq!(online, Method::all().iter().filter(|m| m.is_online()).count());
    assert!(online >= 6);
}

#[test]
fn every_method_handed_off_gives_the_estimate_run_here_in_its_own_form() {
    use attitude_lab::attitude::Attitudes;
    use attitude_lab::estimators::handoff::{job, read_estimate, run_job, Message};
    use attitude_lab::estimators::{samples, Estimator, Trapezoid};
    let again = AnalysedAgain::new(3);
    let (settings, inputs) = (CorrectedSettings::default(), again.inputs());
    let read = |answer: &[u8]| read_estimate(Message { source: &mut &answer[..], length: answer.len() }, again.body.len());
    for &method in Method::all() {
        let answer = run_job(&job(method, &inputs, &again.counts(), &settings.methods, None)).unwrap();
        assert_eq!(read(&answer).unwrap(), method.run(&inputs, &settings.methods), "{}", method.key());
    }
    // The trapezoid keeps its own angles, and its attitudes read from them
    // are the ones it gives sample by sample.
    let trapezoid = Method::all().iter().copied().find(|m| m.key() == "trapz").unwrap().run(&inputs, &settings.methods);
    let Attitudes::FromAngles(angles) = &trapezoid.attitudes else { panic!("the trapezoid keeps its angles") };
    let mut stepped = Trapezoid::default();
    for (i, sample) in samples(&again.body).enumerate() {
        stepped.update(&sample);
        let own = stepped.angles().unwrap();
        assert_eq!([angles[i].roll, angles[i].pitch, angles[i].yaw], [own.x, own.y, own.z]);
        assert_eq!(trapezoid.attitudes.at(i), stepped.attitude(), "sample {i}");
    }
    // An answer whose attitudes are in neither form is refused.
    let mut answer = run_job(&job(Method::triad(), &inputs, &again.counts(), &settings.methods, None)).unwrap();
    let form_at = b"attitude-lab estimate 3\n".len() + 16;
    assert_eq!(answer[form_at..form_at + 8], 0u64.to_le_bytes());
    answer[form_at] = 7;
    let error = read(&answer).unwrap_err().to_string();
    assert!(error.contains("its attitudes' form (7) is neither quaternions (0) nor angles (1)"), "{error}");
}

#[test]
fn a_method_run_keeping_some_samples_keeps_its_attitudes_there() {
    let again = AnalysedAgain::new(4);
    assert!(!again.windows.is_empty(), "the methods that use rest windows get some");
    let (settings, inputs, body) = (CorrectedSettings::default(), again.inputs(), &again.body);
    let samples: Vec<usize> = [0, 1, 2, 17, 500, body.len() - 1].into();
    for &method in Method::all() {
        let all = method.run(&inputs, &settings.methods).attitudes;
        let kept = method.run_keeping(&inputs, &settings.methods, &samples);
        assert_eq!(kept, samples.iter().map(|&i| all.at(i)).collect::<Vec<_>>(), "{}", method.key());
    }
    assert!(Method::strapdown().run_keeping(&inputs, &settings.methods, &[]).is_empty());
}

#[test]
fn the_other_sequence_read_ahead_in_short_steps_is_what_a_switch_reads() {
    use attitude_lab::presets::corrected::with_sequence;
    let lab = simulate_lab(6, &SimulatorSettings::default());
    let analysis = analyze(&lab[3].capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
    let switched = with_sequence(analysis.clone(), EulerSequence::XyzRollPitchYaw, &mut |_, _| {});

    // Steps of 100 samples: not whole blocks, so each reads the blocks up to it.
    let mut ahead = analysis;
    let mut state = None;
    let mut steps = 0;
    while ahead.read_ahead(&mut state, 100) {
        steps += 1;
        assert!(steps < 1000, "read ahead without end");
    }
    let n = ahead.time_s.len();
    let distinct = ahead.methods.iter().filter(|m| m.method.info().same_as.is_none()).count();
    // The reference's angles 100 at a time, then each method's a block-rounded 100.
    assert!(steps + 1 >= n.div_ceil(100) + distinct * n.div_ceil(128), "{steps} steps for {n} samples");
    let mut heard = Vec::new();
    let swapped = with_sequence(ahead, EulerSequence::XyzRollPitchYaw, &mut |stage, _| heard.push(stage.to_string()));
    assert!(heard.is_empty(), "{heard:?}");
    assert_eq!(swapped, switched);
}
