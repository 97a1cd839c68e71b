//! Per-sample results as CSV text, with units in the column names.
//!
//! They are written as they are formatted, a block of rows at a time, so a
//! million-row results file never sits in memory whole; natively, two
//! threads format alternate blocks (formatting numbers is most of the work).

use std::fmt::Write as _;
use std::io;

use crate::presets::corrected::{CorrectedAnalysis, Method};
use crate::presets::report::{ReportAnalysis, REPORT_COLUMNS};

/// Rows formatted at a time: a few MB of text even with every method.
const BLOCK_ROWS: usize = 4096;

/// The report preset's results: `t_s,triad_theta_deg,…,quat_q4`, the report's
/// own angle names and quaternion components (not converted to degrees).
pub fn report_csv(analysis: &ReportAnalysis) -> String {
    as_text(|out| write_report_csv(analysis, out))
}

/// [`report_csv`], written to `out` as it is formatted.
pub fn write_report_csv(analysis: &ReportAnalysis, out: &mut (dyn io::Write + Send)) -> io::Result<()> {
    let header = REPORT_COLUMNS.join(",");
    write_rows(out, &header, analysis.samples.len(), &|i, text| {
        let s = &analysis.samples[i];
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
    })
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
    as_text(|out| write_corrected_csv(analysis, out))
}

/// [`corrected_csv`], written to `out` as it is formatted.
pub fn write_corrected_csv(analysis: &CorrectedAnalysis, out: &mut (dyn io::Write + Send)) -> io::Result<()> {
    let run: Vec<Method> = analysis.methods.iter().map(|m| m.method).collect();
    let header = corrected_columns(&run).join(",");
    write_rows(out, &header, analysis.time_s.len(), &|i, text| {
        let _ = write!(text, "{}", analysis.time_s[i]);
        for result in &analysis.methods {
            let q = &result.attitudes[i];
            let [roll, pitch, yaw] = result.angles(i, analysis.settings.euler_sequence).unwrap_or_default().degrees();
            let _ = write!(text, ",{},{},{},{},{roll},{pitch},{yaw}", q.w, q.i, q.j, q.k);
        }
        text.push('\n');
    })
}

/// What a writer given to `write` wrote, as text (it writes only text).
fn as_text(write: impl FnOnce(&mut (dyn io::Write + Send)) -> io::Result<()>) -> String {
    let mut bytes = Vec::new();
    // Writing to memory cannot fail.
    let _ = write(&mut bytes);
    String::from_utf8(bytes).unwrap_or_else(|error| String::from_utf8_lossy(error.as_bytes()).into_owned())
}

/// Writes `header`, then each of `rows` rows as `row` formats it (a whole
/// line), in order, a block at a time.
fn write_rows(out: &mut (dyn io::Write + Send), header: &str, rows: usize, row: &(dyn Fn(usize, &mut String) + Sync)) -> io::Result<()> {
    out.write_all(header.as_bytes())?;
    out.write_all(b"\n")?;
    let block = |k: usize| {
        let mut text = String::new();
        (k * BLOCK_ROWS..((k + 1) * BLOCK_ROWS).min(rows)).for_each(|i| row(i, &mut text));
        text
    };
    let blocks = rows.div_ceil(BLOCK_ROWS);
    #[cfg(not(target_arch = "wasm32"))]
    {
        // A second thread formats the odd blocks, at most two ahead; this
        // one formats the even ones and writes them all in order.
        let (send, formatted) = std::sync::mpsc::sync_channel::<String>(2);
        std::thread::scope(|scope| {
            let helper = scope.spawn(move || {
                for k in (1..blocks).step_by(2) {
                    // The writer stopped (an error): so does this.
                    if send.send(block(k)).is_err() {
                        break;
                    }
                }
            });
            let written = (|| {
                for k in (0..blocks).step_by(2) {
                    out.write_all(block(k).as_bytes())?;
                    if k + 1 < blocks {
                        // Only a panic in the helper ends it early; it surfaces below.
                        let Ok(next) = formatted.recv() else { break };
                        out.write_all(next.as_bytes())?;
                    }
                }
                Ok(())
            })();
            drop(formatted);
            // A panic in formatting is a bug; it surfaces as one here.
            helper.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            written
        })
    }
    #[cfg(target_arch = "wasm32")]
    {
        (0..blocks).try_for_each(|k| out.write_all(block(k).as_bytes()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numbered(i: usize, text: &mut String) {
        let _ = writeln!(text, "{i},{}", i * i);
    }

    #[test]
    fn rows_come_out_whole_and_in_order_across_blocks() {
        for rows in [0, 1, BLOCK_ROWS - 1, BLOCK_ROWS, 2 * BLOCK_ROWS + 1, 5 * BLOCK_ROWS + 17] {
            let mut out = Vec::new();
            write_rows(&mut out, "i,square", rows, &numbered).unwrap();
            let expected: String = std::iter::once("i,square\n".to_string()).chain((0..rows).map(|i| format!("{i},{}\n", i * i))).collect();
            assert!(out == expected.as_bytes(), "{rows} rows");
        }
    }

    /// Takes `left` bytes, then fails.
    struct Full {
        left: usize,
    }

    impl io::Write for Full {
        fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
            if self.left == 0 {
                return Err(io::Error::other("disk full"));
            }
            let taken = bytes.len().min(self.left);
            self.left -= taken;
            Ok(taken)
        }

        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_failing_writer_stops_the_rows_with_its_error() {
        for left in [0, 5, 40_000, 200_000] {
            let error = write_rows(&mut Full { left }, "i,square", 20 * BLOCK_ROWS, &numbered).unwrap_err();
            assert_eq!(error.to_string(), "disk full", "after {left} bytes");
        }
    }
}
