//! Plain-text summaries of captures and analyses, for the CLI and the page.

use std::fmt::Write;

use crate::capture::Capture;
use crate::presets::corrected::{BiasSource, CorrectedAnalysis, Method};
use crate::presets::report::ReportAnalysis;

fn vector(v: &nalgebra::Vector3<f64>, decimals: usize) -> String {
    format!("({:.d$}, {:.d$}, {:.d$})", v.x, v.y, v.z, d = decimals)
}

/// Rate, duration, time column and interval statistics of a capture.
pub fn capture_summary(capture: &Capture) -> String {
    let timing = capture.timing();
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{}: {} samples over {:.2} s, {:.1} Hz mean; time column read as {}",
        capture.name,
        timing.samples,
        timing.duration_s,
        timing.mean_rate_hz,
        capture.time_column
    );
    let _ = write!(
        text,
        "  intervals: min {:.0} ms, median {:.0} ms, max {:.0} ms; ",
        timing.interval_min_ms, timing.interval_median_ms, timing.interval_max_ms
    );
    if timing.gaps.is_empty() {
        let _ = writeln!(text, "no gaps longer than 3 median intervals");
    } else {
        let lines: Vec<String> =
            timing.gaps.iter().take(5).map(|g| format!("line {} ({:.0} ms)", g.line, g.interval_ms)).collect();
        let more = if timing.gaps.len() > 5 { format!(" and {} more", timing.gaps.len() - 5) } else { String::new() };
        let _ = writeln!(text, "{} gaps longer than 3 median intervals: {}{more}", timing.gaps.len(), lines.join(", "));
    }
    text
}

/// The report preset's offsets and its Tables 4.1 and 4.2.
pub fn report_summary(analysis: &ReportAnalysis) -> String {
    let mut text = String::new();
    let offsets = &analysis.offsets;
    let _ = writeln!(text, "Report preset: the lab report's computation, reproduced exactly (METHOD.md §2)");
    let _ = writeln!(
        text,
        "  offsets = ideal − mean over {}: accelerometer {} g, magnetometer {} (normalised), gyroscope {} °/s",
        analysis.calibration_name,
        vector(&offsets.accelerometer, 4),
        vector(&offsets.magnetometer, 4),
        vector(&offsets.gyroscope, 3)
    );
    let _ = writeln!(text, "  relative error e = |x − b| / |b| against the trapezoid angles b (a ratio; the report prints it with \"%\")");
    for (title, rows) in [
        ("Table 4.1  TRIAD vs trapezoid", &analysis.errors.triad),
        ("Table 4.2  rad2deg(quaternion) vs trapezoid", &analysis.errors.quaternion),
    ] {
        let _ = writeln!(text, "  {title}\n    angle   mean(e)      mode(e)");
        for (name, error) in ["theta", "phi", "psi"].iter().zip(rows) {
            let _ = writeln!(text, "    {name:<7} {:<12.6} {}", error.mean, error.mode);
        }
    }
    text
}

/// The corrected preset's calibration, alignment check and error tables.
pub fn corrected_summary(analysis: &CorrectedAnalysis) -> String {
    let mut text = String::new();
    let settings = &analysis.settings;
    let _ = writeln!(text, "Corrected preset (METHOD.md §3)");
    let _ = writeln!(
        text,
        "  axis maps: accelerometer {}, magnetometer {}, gyroscope {}",
        settings.maps.accelerometer, settings.maps.magnetometer, settings.maps.gyroscope
    );
    let bias = analysis.gyroscope_bias.map(f64::to_degrees);
    let source = match &analysis.bias_source {
        BiasSource::Calibration { capture, window } => format!("rest samples {}–{} of {capture}", window.start + 1, window.end),
        BiasSource::RestWindow(window) => format!("rest samples {}–{} of this capture", window.start + 1, window.end),
        BiasSource::None => "nothing: not removed".to_string(),
    };
    let _ = writeln!(text, "  gyroscope bias {} °/s, from {source}", vector(&bias, 3));
    match &analysis.hard_iron {
        Ok(fit) => {
            let _ = writeln!(
                text,
                "  magnetometer hard iron {} mG (body frame), field {:.0} mG, fit residual {:.1} mG rms",
                vector(&(fit.center * 1000.0), 1),
                fit.radius * 1000.0,
                fit.residual_rms * 1000.0
            );
        }
        Err(reason) => {
            let _ = writeln!(text, "  magnetometer hard iron not removed: {reason}");
        }
    }
    let reference = &analysis.reference;
    let _ = writeln!(
        text,
        "  reference vectors: mean of samples {}–{} ({}): up {}, field {}",
        reference.window.start + 1,
        reference.window.end,
        if reference.at_rest { "at rest" } else { "not at rest" },
        vector(&reference.accelerometer, 3),
        vector(&reference.magnetometer, 3)
    );

    if let Some(alignment) = &analysis.alignment {
        let _ = writeln!(text, "  alignment check: {}", alignment.verdict());
        if alignment.moving {
            for score in &alignment.best {
                let _ = writeln!(
                    text,
                    "    accelerometer {:<13} magnetometer {:<13} median {:6.1}°  p95 {:6.1}°",
                    score.accelerometer.to_string(),
                    score.magnetometer.to_string(),
                    score.median_deg,
                    score.p95_deg
                );
            }
        }
    }

    let strapdown = analysis.method(Method::Strapdown);
    let locked = strapdown.gimbal_lock.iter().filter(|&&flag| flag).count();
    if locked > 0 {
        let _ = writeln!(
            text,
            "  gimbal lock: {locked} samples within {}° of ±90° pitch (strapdown, {}): roll and yaw are undefined there; use the total angle",
            settings.gimbal_lock_margin_deg, settings.euler_sequence
        );
    }

    let _ = writeln!(
        text,
        "  errors against strapdown, in ° ({} Euler angles wrapped to ±180°; total = rotation angle between the attitudes)",
        settings.euler_sequence
    );
    let _ = writeln!(
        text,
        "    {:<24} {:>22} {:>22} {:>22} {:>30} {:>8} {:>8}",
        "method", "roll MAE/RMSE/max", "pitch MAE/RMSE/max", "yaw MAE/RMSE/max", "total mean/RMSE/p95/max", "heading", "incl."
    );
    for (method, comparison) in &analysis.comparisons {
        let axis = |k: usize| {
            let a = &comparison.axes[k];
            format!("{:.2}/{:.2}/{:.1}", a.mean_absolute_deg, a.rmse_deg, a.max_deg)
        };
        let total = &comparison.total;
        let _ = writeln!(
            text,
            "    {:<24} {:>22} {:>22} {:>22} {:>30} {:>8.2} {:>8.2}",
            method.label(),
            axis(0),
            axis(1),
            axis(2),
            format!("{:.2}/{:.2}/{:.2}/{:.1}", total.mean_deg, total.rms_deg, total.p95_deg, total.max_deg),
            comparison.heading.rms_deg,
            comparison.inclination.rms_deg
        );
    }
    let _ = writeln!(text, "    (heading and inclination columns: RMSE of the BROAD split, about the measured vertical)");
    for note in &analysis.notes {
        let _ = writeln!(text, "  note: {note}");
    }
    text
}
