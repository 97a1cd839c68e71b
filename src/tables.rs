//! The results as tables of formatted cells: the page renders them as HTML,
//! the CLI as text, so every number is formatted in one place.

use std::fmt::Write;

use nalgebra::{UnitQuaternion, Vector3};

use crate::alignment::AlignmentCheck;
use crate::capture::{Capture, TimingDiagnostics};
use crate::compare::heading_inclination;
use crate::error::Result;
use crate::presets::corrected::{self, BiasSource, CorrectedAnalysis, CorrectedSettings, Method};
use crate::presets::report::ReportAnalysis;
use crate::sensor::SensorModel;
use crate::stats;

/// A titled table of text cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// A stable identifier (`report-triad`, `metrics`, …) for pages and tests.
    pub id: &'static str,
    /// The caption.
    pub title: String,
    /// Column headings.
    pub columns: Vec<String>,
    /// Rows of cells, as many as there are columns.
    pub rows: Vec<Vec<String>>,
    /// A sentence under the table, when it needs one.
    pub note: Option<String>,
    /// The key of the page section it belongs to (see [`SECTIONS`]).
    pub section: &'static str,
}

/// The sections of the results, in page order, as `(key, title)`: each
/// chart and table belongs to one, and the page links to each.
pub const SECTIONS: [(&str, &str); 8] = [
    ("sensors", "Sensors"),
    ("board", "3D view"),
    ("methods", "Methods"),
    ("comparison", "Comparison"),
    ("interference", "Interference"),
    ("calibration", "Calibration and alignment"),
    ("allan", "Allan deviation"),
    ("tables", "Capture timing"),
];

/// The section of the table `id`.
fn section_of(id: &str) -> &'static str {
    match id {
        "metrics" | "truth" | "report-triad" | "report-quaternion" => "comparison",
        "calibration" | "report-offsets" | "alignment" => "calibration",
        "interference-channels" | "interference-summary" => "interference",
        "allan" | "allan-figures" => "allan",
        _ => "tables",
    }
}

impl Table {
    /// A table with its rows, of the section its id names.
    pub(crate) fn from_rows(id: &'static str, title: impl Into<String>, columns: &[&str], rows: Vec<Vec<String>>) -> Table {
        Table { rows, ..Table::new(id, title, columns) }
    }

    fn new(id: &'static str, title: impl Into<String>, columns: &[&str]) -> Table {
        Table {
            id,
            title: title.into(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
            note: None,
            section: section_of(id),
        }
    }

    /// The table as aligned plain text, indented by `indent` spaces.
    pub fn to_text(&self, indent: usize) -> String {
        let mut widths: Vec<usize> = self.columns.iter().map(|c| c.chars().count()).collect();
        for row in &self.rows {
            for (width, cell) in widths.iter_mut().zip(row) {
                *width = (*width).max(cell.chars().count());
            }
        }
        let pad = " ".repeat(indent);
        let mut text = format!("{pad}{}\n", self.title);
        let line = |cells: &[String]| {
            let mut out = format!("{pad}  ");
            for (i, (cell, width)) in cells.iter().zip(&widths).enumerate() {
                let fill = width - cell.chars().count();
                if i == 0 {
                    out.push_str(cell);
                    out.push_str(&" ".repeat(fill));
                } else {
                    out.push_str("  ");
                    out.push_str(&" ".repeat(fill));
                    out.push_str(cell);
                }
            }
            out.trim_end().to_string() + "\n"
        };
        text.push_str(&line(&self.columns));
        for row in &self.rows {
            text.push_str(&line(row));
        }
        if let Some(note) = &self.note {
            let _ = writeln!(text, "{pad}  {note}");
        }
        text
    }
}

fn vector(v: &Vector3<f64>, decimals: usize) -> String {
    format!("({:.d$}, {:.d$}, {:.d$})", v.x, v.y, v.z, d = decimals)
}

/// Timing of each capture: samples, duration, rate, time column, intervals,
/// gaps; each capture with its [`Capture::timing`].
pub fn timing_table(captures: &[(&Capture, &TimingDiagnostics)]) -> Table {
    let mut table = Table::new(
        "timing",
        "Timing diagnostics",
        &[
            "capture",
            "samples",
            "duration (s)",
            "mean rate (Hz)",
            "time column",
            "dt min (ms)",
            "dt median (ms)",
            "dt max (ms)",
            "gaps > 3 median dt",
        ],
    );
    for &(capture, timing) in captures {
        let gaps = if timing.gaps.is_empty() {
            "none".to_string()
        } else {
            let lines: Vec<String> = timing.gaps.iter().take(3).map(|g| format!("line {} ({:.0} ms)", g.line, g.interval_ms)).collect();
            let more = if timing.gap_count > 3 { format!(" +{}", timing.gap_count - 3) } else { String::new() };
            format!("{}{more}", lines.join(", "))
        };
        table.rows.push(vec![
            capture.name.clone(),
            timing.samples.to_string(),
            format!("{:.2}", timing.duration_s),
            format!("{:.1}", timing.mean_rate_hz),
            capture.time_column.name().to_string(),
            format!("{:.0}", timing.interval_min_ms),
            format!("{:.0}", timing.interval_median_ms),
            format!("{:.0}", timing.interval_max_ms),
            gaps,
        ]);
    }
    table
}

/// The report's Tables 4.1 (TRIAD vs trapezoid) and 4.2 (quaternion vs trapezoid).
pub fn report_error_tables(report: &ReportAnalysis) -> [Table; 2] {
    let columns = ["angle", "absolute error (mean)", "absolute error (mode)"];
    let build = |id, title: &str, rows: &[crate::compare::RelativeError; 3]| {
        let mut table = Table::new(id, title, &columns);
        for (name, error) in ["θ (theta)", "φ (phi)", "ψ (psi)"].iter().zip(rows) {
            table.rows.push(vec![name.to_string(), format!("{:.6}", error.mean), format!("{}", error.mode)]);
        }
        table.note = Some(format!(
            "e = |x − b| / |b| against the trapezoid angles b, mean and MATLAB mode over {} samples; a ratio, which the report prints with \"%\". Offsets from {}.",
            report.time_s.len(),
            report.calibration_name
        ));
        table
    };
    [
        build("report-triad", "Table 4.1  TRIAD vs trapezoid (report preset)", &report.errors.triad),
        build("report-quaternion", "Table 4.2  rad2deg(quaternion) vs trapezoid (report preset)", &report.errors.quaternion),
    ]
}

/// The report preset's offsets, `ideal − mean`.
pub fn report_offsets_table(report: &ReportAnalysis) -> Table {
    let mut table = Table::new(
        "report-offsets",
        format!("Report offsets (ideal − mean over {})", report.calibration_name),
        &["sensor", "x", "y", "z", "unit"],
    );
    let offsets = &report.offsets;
    for (name, v, unit) in [
        ("accelerometer", offsets.accelerometer, "g"),
        ("magnetometer", offsets.magnetometer, "normalised"),
        ("gyroscope", offsets.gyroscope, "°/s"),
    ] {
        table.rows.push(vec![name.to_string(), format!("{:.4}", v.x), format!("{:.4}", v.y), format!("{:.4}", v.z), unit.to_string()]);
    }
    table
}

/// The corrected preset's calibration: maps, gyroscope bias, hard iron, reference.
pub fn calibration_table(analysis: &CorrectedAnalysis) -> Table {
    let mut table = Table::new("calibration", "Calibration (corrected preset)", &["quantity", "value", "source"]);
    let maps = &analysis.settings.maps;
    table.rows.push(vec![
        "axis maps".to_string(),
        format!("accelerometer {}, magnetometer {}, gyroscope {}", maps.accelerometer, maps.magnetometer, maps.gyroscope),
        "settings".to_string(),
    ]);
    let source = match &analysis.bias_source {
        BiasSource::Calibration { capture, window, at_rest: true } => {
            format!("rest samples {}–{} of {capture}", window.start + 1, window.end)
        }
        BiasSource::Calibration { capture, window, at_rest: false } => {
            format!("mean of all samples {}–{} of {capture}: it has no stretch at rest", window.start + 1, window.end)
        }
        BiasSource::RestWindow(window) => format!("rest samples {}–{} of this capture", window.start + 1, window.end),
        BiasSource::None => "nothing: not removed".to_string(),
    };
    table.rows.push(vec!["gyroscope bias (°/s)".to_string(), vector(&analysis.gyroscope_bias.map(f64::to_degrees), 3), source]);
    match &analysis.magnetometer {
        Ok(fit) => {
            let model = match fit.model {
                crate::calibration::FitModel::Sphere => "sphere fit (hard iron only)",
                crate::calibration::FitModel::Ellipsoid => "ellipsoid fit (hard and soft iron)",
            };
            table.rows.push(vec![
                "magnetometer hard iron (mG, body frame)".to_string(),
                vector(&(fit.hard_iron * 1000.0), 1),
                format!(
                    "{model}: field {:.0} mG, residual {:.1} mG rms ({:.1} %), spread {:.2}",
                    fit.radius * 1000.0,
                    fit.residual_rms * 1000.0,
                    100.0 * fit.residual_rms / fit.radius,
                    fit.spread
                ),
            ]);
            if fit.model == crate::calibration::FitModel::Ellipsoid {
                let s = &fit.soft_iron;
                table.rows.push(vec![
                    "magnetometer soft iron (rows)".to_string(),
                    format!(
                        "({:.3}, {:.3}, {:.3}) ({:.3}, {:.3}, {:.3}) ({:.3}, {:.3}, {:.3})",
                        s[(0, 0)],
                        s[(0, 1)],
                        s[(0, 2)],
                        s[(1, 0)],
                        s[(1, 1)],
                        s[(1, 2)],
                        s[(2, 0)],
                        s[(2, 1)],
                        s[(2, 2)]
                    ),
                    "m' = W (m − hard iron)".to_string(),
                ]);
            }
        }
        Err(reason) => table.rows.push(vec!["magnetometer calibration".to_string(), "not applied".to_string(), reason.clone()]),
    }
    let reference = &analysis.reference;
    table.rows.push(vec![
        "reference up / field (unit)".to_string(),
        format!("{} / {}", vector(&reference.accelerometer, 3), vector(&reference.magnetometer, 3)),
        format!(
            "mean of samples {}–{} ({})",
            reference.window.start + 1,
            reference.window.end,
            if reference.at_rest { "at rest" } else { "not at rest" }
        ),
    ]);
    if !analysis.notes.is_empty() {
        table.note = Some(analysis.notes.join(" "));
    }
    table
}

/// Errors of each method against the reference method, in degrees.
pub fn metrics_table(analysis: &CorrectedAnalysis) -> Table {
    let sequence = analysis.settings.euler_sequence;
    let mut table = Table::new(
        "metrics",
        format!("Errors against {}, in ° (corrected preset, {sequence} Euler angles)", analysis.reference_method().label()),
        &[
            "method",
            "roll MAE",
            "roll RMSE",
            "roll max",
            "pitch MAE",
            "pitch RMSE",
            "pitch max",
            "yaw MAE",
            "yaw RMSE",
            "yaw max",
            "total mean",
            "total RMSE",
            "total p95",
            "total max",
            "heading RMSE",
            "inclination RMSE",
        ],
    );
    for (method, comparison) in &analysis.comparisons {
        let mut row = vec![method.label().to_string()];
        for axis in &comparison.axes {
            row.extend([format!("{:.2}", axis.mean_absolute_deg), format!("{:.2}", axis.rmse_deg), format!("{:.1}", axis.max_deg)]);
        }
        let total = &comparison.total;
        row.extend([
            format!("{:.2}", total.mean_deg),
            format!("{:.2}", total.rms_deg),
            format!("{:.2}", total.p95_deg),
            format!("{:.1}", total.max_deg),
            format!("{:.2}", comparison.heading.rms_deg),
            format!("{:.2}", comparison.inclination.rms_deg),
        ]);
        table.rows.push(row);
    }
    let locked = analysis.method(analysis.reference_method()).reading.gimbal_samples;
    let mut note = "Euler errors wrapped to ±180°; total = rotation angle between the attitudes, split into heading (about the measured vertical) and inclination as in the BROAD benchmark.".to_string();
    if locked > 0 {
        let _ = write!(
            note,
            " {locked} samples are within {}° of ±90° pitch (gimbal lock): roll and yaw are undefined there, so trust the total angle.",
            analysis.settings.gimbal_lock_margin_deg
        );
    }
    table.note = Some(note);
    table
}

/// The alignment check: configured maps and the best found, with the verdict as note.
pub fn alignment_table(check: &AlignmentCheck, analysis: &CorrectedAnalysis) -> Table {
    let mut table = Table::new(
        "alignment",
        "Alignment check: TRIAD against the integrated gyroscope",
        &["maps", "accelerometer", "magnetometer", "median (°)", "p95 (°)"],
    );
    let row = |label: &str, score: &crate::alignment::AlignmentScore| {
        vec![
            label.to_string(),
            score.accelerometer.to_string(),
            score.magnetometer.to_string(),
            format!("{:.1}", score.median_deg),
            format!("{:.1}", score.p95_deg),
        ]
    };
    if check.moving {
        table.rows.push(row("configured", &check.configured));
        for (i, score) in check.best.iter().enumerate() {
            table.rows.push(row(&format!("best #{}", i + 1), score));
        }
    }
    let mut verdict = check.verdict();
    // Where TRIAD could not separate the two directions, the check could not either.
    for note in analysis.notes.iter().filter(|n| n.contains("TRIAD cannot separate")) {
        verdict.push(' ');
        verdict.push_str(note);
    }
    table.note = Some(verdict);
    table
}

/// Per-channel statistics of the rest and interference captures, and per
/// capture the |a| and |m| deviations and the heading change.
pub fn interference_tables(captures: &[&Capture], model: &SensorModel, settings: &CorrectedSettings) -> [Table; 2] {
    let mut channels = Table::new(
        "interference-channels",
        "Interference study: each channel's mean ± standard deviation (scaled, in the chip's own axes)",
        &["capture", "ax (g)", "ay (g)", "az (g)", "mx (mG)", "my (mG)", "mz (mG)", "gx (°/s)", "gy (°/s)", "gz (°/s)"],
    );
    let mut summary = Table::new(
        "interference-summary",
        "Interference study: magnitudes and heading",
        &["capture", "|a| − 1 g, mean (g)", "|a| std (g)", "|m| mean (mG)", "|m| std (mG)", "heading change, max (°)", "heading std (°)"],
    );
    let mut failures = Vec::new();
    for capture in captures {
        let scaled = |sample: &crate::capture::RawSample, sensor: usize| match sensor {
            0 => sample.accelerometer / model.accelerometer_lsb_per_g,
            1 => sample.magnetometer * 1000.0 / model.magnetometer_lsb_per_gauss,
            _ => sample.gyroscope / model.gyroscope_lsb_per_deg_s,
        };
        let mut row = vec![capture.name.clone()];
        for k in 0..9 {
            let (sensor, axis) = (k / 3, k % 3);
            let values: Vec<f64> = capture.samples.iter().map(|sample| scaled(&sample, sensor)[axis]).collect();
            row.push(format!("{:.4} ± {:.4}", stats::mean(&values), stats::standard_deviation(&values)));
        }
        channels.rows.push(row);
        let force: Vec<f64> = capture.samples.iter().map(|s| s.accelerometer.norm() / model.accelerometer_lsb_per_g).collect();
        let field: Vec<f64> = capture.samples.iter().map(|s| 1000.0 * s.magnetometer.norm() / model.magnetometer_lsb_per_gauss).collect();
        // One capture without a heading must not hide the others' statistics.
        let (heading_max, heading_std) = match heading_change(capture, model, settings) {
            Ok(headings) => {
                (format!("{:.2}", headings.iter().copied().fold(0.0, f64::max)), format!("{:.2}", stats::standard_deviation(&headings)))
            }
            Err(error) => {
                failures.push(error.to_string());
                ("n/a".to_string(), "n/a".to_string())
            }
        };
        summary.rows.push(vec![
            capture.name.clone(),
            format!("{:.4}", stats::mean(&force) - 1.0),
            format!("{:.4}", stats::standard_deviation(&force)),
            format!("{:.1}", stats::mean(&field)),
            format!("{:.2}", stats::standard_deviation(&field)),
            heading_max,
            heading_std,
        ]);
    }
    let mut note =
        "Heading: TRIAD's rotation about the vertical from the capture's own start, so a steady magnetic disturbance shows as a heading change."
            .to_string();
    for failure in failures {
        let _ = write!(note, " No heading for {failure}.");
    }
    summary.note = Some(note);
    [channels, summary]
}

/// TRIAD's heading change (°) at each sample from the capture's own start.
fn heading_change(capture: &Capture, model: &SensorModel, settings: &CorrectedSettings) -> Result<Vec<f64>> {
    // TRIAD alone: the other methods would cost seconds here and give nothing.
    let only = vec![Method::triad()];
    let analysis =
        corrected::analyze(capture, None, &CorrectedSettings { check_alignment: false, sensor: *model, only, ..settings.clone() })?;
    let vertical = analysis.reference.accelerometer;
    Ok(analysis
        .method(Method::triad())
        .attitudes
        .iter()
        .map(|q| heading_inclination(&q, &UnitQuaternion::identity(), &vertical).0.to_degrees())
        .collect())
}

/// Each method's score against a truth file, in degrees.
pub fn score_table(truth_name: &str, scores: &[(Method, crate::truth::Score)]) -> Table {
    let mut table = Table::new(
        "truth",
        format!("Errors against the truth in {truth_name}, in ° (movement phase)"),
        &["method", "RMSE", "median", "max", "heading RMSE", "inclination RMSE", "samples"],
    );
    for (method, score) in scores {
        table.rows.push(vec![
            method.label().to_string(),
            format!("{:.2}", score.rmse_deg),
            format!("{:.2}", score.median_deg),
            format!("{:.1}", score.max_deg),
            format!("{:.2}", score.heading_rmse_deg),
            format!("{:.2}", score.inclination_rmse_deg),
            score.samples.to_string(),
        ]);
    }
    table.note = Some(
        "Both series re-based at the first row with truth; error = rotation angle between them, RMSE over the movement phase; heading = the part about the vertical."
            .to_string(),
    );
    table
}

/// The Allan deviation per averaging time, and what it says of each axis.
pub fn allan_tables(capture_name: &str, points: &[crate::allan::AllanPoint]) -> [Table; 2] {
    let mut curve = Table::new(
        "allan",
        format!("Overlapping Allan deviation of {capture_name} (the chips' own axes)"),
        &["τ (s)", "samples", "gx (°/s)", "gy (°/s)", "gz (°/s)", "ax (g)", "ay (g)", "az (g)"],
    );
    for p in points {
        let mut row = vec![format!("{:.3}", p.tau_s), p.samples.to_string()];
        row.extend(p.deviation.iter().map(|d| format!("{d:.3e}")));
        curve.rows.push(row);
    }
    let mut figures =
        Table::new("allan-figures", "Noise figures from the Allan deviation", &["axis", "random walk", "bias instability", "at τ (s)"]);
    for (axis, (name, walk_unit, unit)) in
        [("gx", "°/√s", "°/s"), ("gy", "°/√s", "°/s"), ("gz", "°/√s", "°/s"), ("ax", "g·√s", "g"), ("ay", "g·√s", "g"), ("az", "g·√s", "g")]
            .iter()
            .enumerate()
    {
        if let Some(f) = crate::allan::noise_figures(points, axis) {
            figures.rows.push(vec![
                name.to_string(),
                format!("{:.3e} {walk_unit}", f.random_walk),
                format!("{:.3e} {unit}", f.bias_instability),
                format!("{:.2}", f.bias_instability_tau_s),
            ]);
        }
    }
    figures.note = Some(
        "Random walk: the τ^-1/2 line through the shortest τ, read at τ = 1 s (angle random walk for the gyroscope, velocity random walk for the accelerometer). Bias instability: the curve's minimum, as read (no 0.664 factor).".to_string(),
    );
    [curve, figures]
}
