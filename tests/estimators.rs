//! The estimators against reference files: VQF against the authors' own
//! implementation, the score against the benchmark's published numbers, and
//! every method's mean score over the shared BROAD trials.

mod common;

use std::path::PathBuf;

use attitude_lab::capture::{parse, Capture, ParseOptions};
use attitude_lab::estimators::{samples, Estimator, References, Vqf, VqfSettings};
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
        let result = score(&reference.quaternions(prefix), &truth, &attitude_lab::truth::z_up()).unwrap();
        assert!((result.rmse_deg - published).abs() <= 0.005, "{prefix}: {:.4}", result.rmse_deg);
        assert!(result.median_deg < result.rmse_deg * 1.5 && result.max_deg > result.rmse_deg);
    }
}
