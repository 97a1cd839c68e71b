//! The estimators against reference files: VQF against the authors' own
//! implementation, the score against the benchmark's published numbers, and
//! every method's mean score over the shared BROAD trials.

mod common;

use std::path::PathBuf;

use attitude_lab::benchmark::TrialScores;
use attitude_lab::calibration::MagnetometerCalibration;
use attitude_lab::capture::{parse, Capture, ParseOptions};
use attitude_lab::estimators::{samples, Estimator, Method, References, Vqf, VqfSettings};
use attitude_lab::presets::corrected::CorrectedSettings;
use attitude_lab::sensor::{AxisMaps, BodySeries, SensorModel};
use attitude_lab::truth::{parse_truth, score, Truth};
use nalgebra::{Quaternion, UnitQuaternion};

const REFERENCE_TRIAL: &str = "05_undisturbed_slow_rotation_with_breaks_B";

fn broad_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/broad-lab")
}

/// A BROAD trial's capture and truth, or `None` (saying so) without the shared folder.
fn trial(name: &str) -> Option<(Capture, Truth)> {
    let dir = broad_dir();
    let capture = std::fs::read(dir.join(format!("{name}.csv"))).ok();
    let truth = std::fs::read(dir.join(format!("{name}.truth.csv"))).ok();
    match (capture, truth) {
        (Some(capture), Some(truth)) => Some((
            parse(&format!("{name}.csv"), &capture, ParseOptions::default()).unwrap(),
            parse_truth(&format!("{name}.truth.csv"), &truth).unwrap(),
        )),
        _ => {
            eprintln!("SKIPPED: {} is absent, so this test checks nothing here", dir.display());
            None
        }
    }
}

/// The reference output: one row of numbers per capture row, by column name.
struct ReferenceOutput {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl ReferenceOutput {
    fn read() -> Option<ReferenceOutput> {
        let text = std::fs::read_to_string(broad_dir().join(format!("reference/{REFERENCE_TRIAL}.vqf.csv"))).ok()?;
        let mut lines = text.lines();
        let columns = lines.next()?.split(',').map(str::to_string).collect();
        let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        Some(ReferenceOutput { columns, rows })
    }

    fn column(&self, name: &str) -> usize {
        self.columns.iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name}"))
    }

    fn quaternions(&self, prefix: &str) -> Vec<UnitQuaternion<f64>> {
        let c = ["qw", "qx", "qy", "qz"].map(|s| self.column(&format!("{prefix}_{s}")));
        self.rows.iter().map(|r| UnitQuaternion::new_unchecked(Quaternion::new(r[c[0]], r[c[1]], r[c[2]], r[c[3]]))).collect()
    }
}

/// The largest difference between two quaternion series (as 4-vectors, either sign).
fn largest_difference(a: &[UnitQuaternion<f64>], b: &[UnitQuaternion<f64>]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p.coords - q.coords).norm().min((p.coords + q.coords).norm())).fold(0.0, f64::max)
}

#[test]
fn vqf_equals_the_authors_implementation_on_the_reference_trial() {
    let (Some((capture, _)), Some(reference)) = (trial(REFERENCE_TRIAL), ReferenceOutput::read()) else {
        return;
    };
    // The reference's inputs: the corrected preset's maps and the chips'
    // scale factors, nothing removed, at 0.028 s.
    let body = BodySeries::from_capture(&capture, &SensorModel::default(), &AxisMaps::default()).unwrap();
    assert_eq!(body.len(), reference.rows.len());
    let mut vqf = Vqf::new(VqfSettings::default(), References::level(), 0.028);
    let (mut online9d, mut online6d) = (Vec::new(), Vec::new());
    let (bias, rest, disturbed) = (reference.column("bias_x_rad_s"), reference.column("rest"), reference.column("mag_dist"));
    for (i, sample) in samples(&body).enumerate() {
        vqf.update(&sample);
        online9d.push(vqf.earth_attitude(true));
        online6d.push(vqf.earth_attitude(false));
        let row = &reference.rows[i];
        let estimate = vqf.bias();
        for axis in 0..3 {
            assert!((estimate[axis] - row[bias + axis]).abs() < 1e-9, "row {i}: bias {estimate:?}");
        }
        let flags = vqf.flags();
        assert_eq!(flags.rest, row[rest] == 1.0, "row {i}: rest");
        assert_eq!(flags.magnetic_disturbance, row[disturbed] == 1.0, "row {i}: magnetic disturbance");
    }
    let nine = largest_difference(&online9d, &reference.quaternions("online9d"));
    let six = largest_difference(&online6d, &reference.quaternions("online6d"));
    assert!(nine < 1e-9 && six < 1e-9, "9D {nine:e}, 6D {six:e}");
}

#[test]
fn scoring_the_reference_quaternions_gives_the_published_scores() {
    let (Some((_, truth)), Some(reference)) = (trial(REFERENCE_TRIAL), ReferenceOutput::read()) else {
        return;
    };
    // Published: online 1.69°, offline 1.50°, to two decimals.
    for (prefix, published) in [("online9d", 1.69), ("offline9d", 1.50)] {
        let result = score(&reference.quaternions(prefix).as_slice().into(), &truth, &attitude_lab::truth::z_up()).unwrap();
        assert!((result.rmse_deg - published).abs() <= 0.005, "{prefix}: {:.4}", result.rmse_deg);
        assert!(result.median_deg < result.rmse_deg * 1.5 && result.max_deg > result.rmse_deg);
    }
}

/// The benchmark's scores per trial, by method key (RMSE in °).
fn benchmark(settings: &CorrectedSettings) -> Option<Vec<TrialScores>> {
    let dir = broad_dir();
    let trials = attitude_lab::benchmark::trials(&dir).unwrap_or_default();
    if trials.len() < 14 {
        eprintln!("SKIPPED: the 14 BROAD trials are not in {}, so this test checks nothing here", dir.display());
        return None;
    }
    Some(trials.iter().map(|t| attitude_lab::benchmark::score_trial(&dir, t, settings).unwrap()).collect())
}

fn mean_of(results: &[TrialScores], key: &str) -> f64 {
    let values: Vec<f64> = results.iter().map(|r| r.scores.iter().find(|(m, _)| m.key() == key).unwrap().1).collect();
    values.iter().sum::<f64>() / values.len() as f64
}

/// The authors' offline VQF on each trial, from the shared folder's README.
fn vqf_offline(results: &[TrialScores]) -> Vec<f64> {
    let readme = std::fs::read_to_string(broad_dir().join("README.md")).unwrap();
    let trials: Vec<String> = results.iter().map(|r| r.trial.clone()).collect();
    let columns = attitude_lab::benchmark::anchors(&readme, &trials);
    let (_, values) = columns.iter().find(|(heading, _)| heading == "VQF offline").expect("a VQF offline column");
    values.iter().map(|v| v.expect("a score for every trial")).collect()
}

#[test]
fn the_methods_score_as_measured_on_the_fourteen_trials() {
    let Some(results) = benchmark(&CorrectedSettings { check_alignment: false, ..Default::default() }) else {
        return;
    };
    // Means measured on 2026-12-14 (README), with a margin of 5 % so that a
    // regression fails while rounding across platforms does not.
    for (key, measured) in
        [("smoother", 2.155), ("vqf", 3.311), ("madgwick", 5.27), ("complementary", 10.08), ("strapdown", 9.77), ("triad", 48.4)]
    {
        let mean = mean_of(&results, key);
        assert!(mean <= measured * 1.05, "{key}: mean {mean:.3}° against {measured}° measured");
    }
    // The best method beats the authors' offline VQF on the mean, and stays
    // within 1° of it on every trial.
    assert!(mean_of(&results, "smoother") <= 2.40);
    for (result, anchor) in results.iter().zip(vqf_offline(&results)) {
        let score = result.scores[0].1;
        assert_eq!(result.scores[0].0, Method::best());
        assert!(score <= anchor + 1.0, "{}: {score:.2}° against VQF offline's {anchor}°", result.trial);
    }
}

#[test]
fn on_the_attached_magnet_trials_the_calibration_is_no_worse_than_the_sphere_fit() {
    let dir = broad_dir();
    let sphere_only = CorrectedSettings {
        check_alignment: false,
        magnetometer: MagnetometerCalibration { ellipsoid_min_spread: f64::INFINITY, ..Default::default() },
        ..Default::default()
    };
    let default = CorrectedSettings { check_alignment: false, ..Default::default() };
    for trial in [
        "32_disturbed_attached_magnet_1cm",
        "34_disturbed_attached_magnet_3cm",
        "35_disturbed_attached_magnet_4cm",
        "36_disturbed_attached_magnet_5cm",
    ] {
        if !dir.join(format!("{trial}.csv")).exists() {
            eprintln!("SKIPPED: {trial} is absent");
            return;
        }
        let with_default = attitude_lab::benchmark::score_trial(&dir, trial, &default).unwrap();
        let with_sphere = attitude_lab::benchmark::score_trial(&dir, trial, &sphere_only).unwrap();
        for ((method, a), (_, b)) in with_default.scores.iter().zip(&with_sphere.scores) {
            assert!(*a <= b + 1e-9, "{trial}, {method}: {a:.3}° with the default calibration, {b:.3}° with the sphere fit");
        }
    }
}
