//! Per-sample results as CSV text, with units in the column names.

use std::fmt::Write;

use crate::presets::corrected::{CorrectedAnalysis, Method};
use crate::presets::report::{ReportAnalysis, REPORT_COLUMNS};

/// The report preset's results: `t_s,triad_theta_deg,…,quat_q4`, the report's
/// own angle names and quaternion components (not converted to degrees).
pub fn report_csv(analysis: &ReportAnalysis) -> String {
    let mut text = REPORT_COLUMNS.join(",");
    text.push('\n');
    for s in &analysis.samples {
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{},{},{},{},{}",
            s.time_s,
            s.triad_deg[0],
            s.triad_deg[1],
            s.triad_deg[2],
            s.trapezoid_deg[0],
            s.trapezoid_deg[1],
            s.trapezoid_deg[2],
            s.quaternion[0],
            s.quaternion[1],
            s.quaternion[2],
            s.quaternion[3]
        );
    }
    text
}

/// The corrected preset's column names: `t_s`, then per method
/// `<method>_qw,_qx,_qy,_qz` (attitude body → reference) and
/// `<method>_roll_deg,_pitch_deg,_yaw_deg` (the settings' Euler sequence;
/// for `trapz`, its per-axis angles).
pub fn corrected_columns(methods: &[Method]) -> Vec<String> {
    let mut columns = vec!["t_s".to_string()];
    for method in methods {
        for suffix in ["qw", "qx", "qy", "qz", "roll_deg", "pitch_deg", "yaw_deg"] {
            columns.push(format!("{}_{suffix}", method.key()));
        }
    }
    columns
}

/// The corrected preset's results, one row per sample.
pub fn corrected_csv(analysis: &CorrectedAnalysis) -> String {
    let run: Vec<Method> = analysis.methods.iter().map(|m| m.method).collect();
    let mut text = corrected_columns(&run).join(",");
    text.push('\n');
    for (i, t) in analysis.time_s.iter().enumerate() {
        let _ = write!(text, "{t}");
        for result in &analysis.methods {
            let q = &result.attitudes[i];
            let [roll, pitch, yaw] = result.angles(i, analysis.settings.euler_sequence).unwrap_or_default().degrees();
            let _ = write!(text, ",{},{},{},{},{roll},{pitch},{yaw}", q.w, q.i, q.j, q.k);
        }
        text.push('\n');
    }
    text
}
