//! The report preset reproduces the lab report's values on the real captures.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use approx::assert_relative_eq;
use attitude_lab::presets::report::{analyze, ReportSettings};

/// The lab report's mean relative errors on data_mov.txt, TRIAD then quaternion,
/// each theta, phi, psi.
fn assert_means(calibration_file: Option<&str>, triad: [f64; 3], quaternion: [f64; 3]) {
    let Some(capture) = common::real_capture("data_mov.txt") else { return };
    let calibration = match calibration_file {
        Some(file) => match common::real_capture(file) {
            Some(c) => Some(c),
            None => return,
        },
        None => None,
    };
    let analysis = analyze(&capture, calibration.as_ref(), &ReportSettings::default()).unwrap();
    for axis in 0..3 {
        assert_relative_eq!(analysis.errors.triad[axis].mean, triad[axis], max_relative = 1e-4);
        assert_relative_eq!(analysis.errors.quaternion[axis].mean, quaternion[axis], max_relative = 1e-4);
        assert_eq!(analysis.errors.triad[axis].mode, 0.0);
        assert_eq!(analysis.errors.quaternion[axis].mode, 0.0);
    }
}

#[test]
fn moving_capture_calibrated_on_itself_gives_the_method_table() {
    assert_means(None, [1.92646, 9.84229, 3.8643], [6.57124, 9.11193, 2.41054]);
}

#[test]
fn moving_capture_calibrated_on_the_rest_capture_gives_the_method_values() {
    assert_means(Some("data_parada.txt"), [2.38202, 5.06805, 3.49655], [7.31751, 2.39856, 1.53]);
}

#[test]
fn rest_capture_rows_1_and_500_match_method() {
    let Some(capture) = common::real_capture("data_parada.txt") else { return };
    let analysis = analyze(&capture, None, &ReportSettings::default()).unwrap();
    let expected: [(usize, [f64; 11]); 2] = [
        (0, [0.005, -1.091540643, -1.986298423, 0.181903136, 0.0, 0.0, 0.0, 0.00567123, 0.000813817, 0.000316218, 0.074065247]),
        (
            499,
            [
                16.382,
                1.114834032,
                -1.793259733,
                0.097675115,
                -0.032278122,
                0.05620793,
                0.016336557,
                0.004012111,
                0.000276785,
                -0.000259934,
                0.050290605,
            ],
        ),
    ];
    for (row, values) in expected {
        let (samples, triad, trapezoid, quaternion) =
            (&analysis.samples, analysis.samples.triad_deg[row], analysis.samples.trapezoid_deg[row], analysis.samples.quaternion[row]);
        assert_eq!(samples.len(), analysis.time_s.len());
        let actual = [
            analysis.time_s[row],
            triad[0],
            triad[1],
            triad[2],
            trapezoid[0],
            trapezoid[1],
            trapezoid[2],
            quaternion[0],
            quaternion[1],
            quaternion[2],
            quaternion[3],
        ];
        for (a, e) in actual.iter().zip(values) {
            assert_relative_eq!(*a, e, max_relative = 1e-6, epsilon = 1e-12);
        }
    }
}

#[test]
fn rest_capture_acos_argument_leaves_its_domain_in_about_half_the_rows() {
    let Some(capture) = common::real_capture("data_parada.txt") else { return };
    let analysis = analyze(&capture, None, &ReportSettings::default()).unwrap();
    // Outside [−1, 1] below −1 the report keeps q4 = 0 exactly.
    let outside = analysis.samples.quaternion.iter().filter(|q| q[3] == 0.0).count();
    assert!((300..=700).contains(&outside), "{outside} rows had c < −1");
}

#[test]
fn without_its_per_sample_results_the_report_preset_gives_the_same_summary() {
    use attitude_lab::analysis::Settings;
    let lab = attitude_lab::simulate::simulate_lab(3, &attitude_lab::simulate::SimulatorSettings::default());
    let (capture, rest) = (&lab[3].capture, &lab[0].capture);
    let kept = attitude_lab::analysis::analyze(capture, Some(rest), &Settings::default()).unwrap();
    let lean =
        attitude_lab::analysis::analyze(capture, Some(rest), &Settings { keep_report_samples: false, ..Settings::default() }).unwrap();
    assert_eq!(kept.report.as_ref().unwrap().samples.triad_deg.len(), capture.len());
    let samples = &lean.report.as_ref().unwrap().samples;
    assert!(samples.triad_deg.is_empty() && samples.trapezoid_deg.is_empty() && samples.quaternion.is_empty());
    let summary = lean.summary(capture, Some(rest));
    assert_eq!(summary, kept.summary(capture, Some(rest)));
    assert!(summary.contains(&format!("over {} samples", capture.len())), "{summary}");
}
