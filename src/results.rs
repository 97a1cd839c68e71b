//! Per-sample results as CSV text, with units in the column names.
//!
//! They are written as they are formatted, a block of rows at a time, so a
//! million-row results file never sits in memory whole; natively, two
//! threads format alternate blocks (formatting numbers is most of the work).

use std::io::{self, Write as _};
use std::ops::Range;

use crate::presets::corrected::{CorrectedAnalysis, Method};
use crate::presets::report::{ReportAnalysis, REPORT_COLUMNS};

/// Rows formatted at a time: a few MB of text even with every method.
const BLOCK_ROWS: usize = 4096;

/// Rows `rows` of the report preset's results (the header first when they
/// start at 0), written to `out` as they are formatted:
/// `t_s,triad_theta_deg,…,quat_q4`, the report's own angle names and
/// quaternion components (not converted to degrees), a row per sample.
pub fn write_report_csv(analysis: &ReportAnalysis, rows: Range<usize>, out: &mut (dyn io::Write + Send)) -> io::Result<()> {
    let header = REPORT_COLUMNS.join(",");
    write_rows(out, &header, rows.start..rows.end.min(analysis.samples.len()), &|i, text| {
        let s = &analysis.samples;
        let mut digits = ryu::Buffer::new();
        push_number(text, &mut digits, analysis.time_s[i]);
        for &value in s.triad_deg[i].iter().chain(&s.trapezoid_deg[i]).chain(&s.quaternion[i]) {
            text.push(b',');
            push_number(text, &mut digits, value);
        }
        text.push(b'\n');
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

/// Rows `rows` of the corrected preset's results (the header first when
/// they start at 0, see [`corrected_columns`]), written to `out` as they
/// are formatted, a row per sample.
pub fn write_corrected_csv(analysis: &CorrectedAnalysis, rows: Range<usize>, out: &mut (dyn io::Write + Send)) -> io::Result<()> {
    let run: Vec<Method> = analysis.methods.iter().map(|m| m.method).collect();
    let header = corrected_columns(&run).join(",");
    write_rows(out, &header, rows.start..rows.end.min(analysis.time_s.len()), &|i, text| {
        let mut digits = ryu::Buffer::new();
        push_number(text, &mut digits, analysis.time_s[i]);
        for result in &analysis.methods {
            let q = result.attitudes.at(i);
            let [roll, pitch, yaw] = result.angles(i, analysis.settings.euler_sequence).unwrap_or_default().degrees();
            for value in [q.w, q.i, q.j, q.k, roll, pitch, yaw] {
                text.push(b',');
                push_number(text, &mut digits, value);
            }
        }
        text.push(b'\n');
    })
}

/// Appends `value` as `{}` lays it out (the shortest digits that read back
/// as the same number, never an exponent; `-0`, `NaN`, `inf`), several times
/// faster: the digits come from `ryu`, laid out here. Most of a results file
/// is these numbers. Where two shortest forms are equally near (a 16- or
/// 17-digit number exactly halfway, such as 1658206780088562.25), `ryu`
/// takes the even last digit and `{}` the larger; either reads back as the
/// same number.
fn push_number(text: &mut Vec<u8>, digits: &mut ryu::Buffer, value: f64) {
    if !value.is_finite() {
        let _ = write!(text, "{value}");
        return;
    }
    let shortest = digits.format_finite(value).as_bytes();
    // Without an exponent, ryu's layout is already `{}`'s but for a whole
    // number's `.0`.
    if !shortest.contains(&b'e') {
        text.extend_from_slice(shortest.strip_suffix(b".0").unwrap_or(shortest));
        return;
    }
    // With one, `[-]d[.ddd]e±k`: its digits, gathered without the point,
    // make the value with a point `point` places in (none or negative:
    // zeros come before them).
    let (negative, shortest) = match shortest.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, shortest),
    };
    let (mantissa, exponent) = match shortest.iter().position(|&b| b == b'e') {
        Some(at) => (&shortest[..at], std::str::from_utf8(&shortest[at + 1..]).ok().and_then(|e| e.parse::<i64>().ok()).unwrap_or(0)),
        None => (shortest, 0),
    };
    let mut all = [0u8; 32];
    let (mut count, mut point) = (0, None);
    for &byte in mantissa {
        if byte == b'.' {
            point = Some(count);
        } else if count < all.len() {
            all[count] = byte;
            count += 1;
        }
    }
    let leading = all[..count].iter().take_while(|&&b| b == b'0').count();
    let significant = &all[leading..count];
    let significant = &significant[..significant.iter().rposition(|&b| b != b'0').map_or(0, |last| last + 1)];
    if negative {
        text.push(b'-');
    }
    if significant.is_empty() {
        text.push(b'0');
        return;
    }
    let point = point.unwrap_or(count) as i64 + exponent - leading as i64;
    if point <= 0 {
        text.extend_from_slice(b"0.");
        text.resize(text.len() + point.unsigned_abs() as usize, b'0');
        text.extend_from_slice(significant);
    } else if (point as usize) < significant.len() {
        let (before, after) = significant.split_at(point as usize);
        text.extend_from_slice(before);
        text.push(b'.');
        text.extend_from_slice(after);
    } else {
        text.extend_from_slice(significant);
        text.resize(text.len() + point as usize - significant.len(), b'0');
    }
}

/// What a writer given to `write` wrote, as text (it writes only text).
pub(crate) fn as_text(write: impl FnOnce(&mut (dyn io::Write + Send)) -> io::Result<()>) -> String {
    let mut bytes = Vec::new();
    // Writing to memory cannot fail.
    let _ = write(&mut bytes);
    String::from_utf8(bytes).unwrap_or_else(|error| String::from_utf8_lossy(error.as_bytes()).into_owned())
}

/// Writes `header` when `rows` start at 0, then each of `rows` as `row`
/// formats it (a whole line), in order, a block at a time.
fn write_rows(
    out: &mut (dyn io::Write + Send),
    header: &str,
    rows: Range<usize>,
    row: &(dyn Fn(usize, &mut Vec<u8>) + Sync),
) -> io::Result<()> {
    if rows.start == 0 {
        out.write_all(header.as_bytes())?;
        out.write_all(b"\n")?;
    }
    let block = |k: usize| {
        let mut text = Vec::new();
        let first = rows.start + k * BLOCK_ROWS;
        (first..(first + BLOCK_ROWS).min(rows.end)).for_each(|i| row(i, &mut text));
        text
    };
    let blocks = rows.len().div_ceil(BLOCK_ROWS);
    #[cfg(not(target_arch = "wasm32"))]
    {
        // A second thread formats the odd blocks, at most two ahead; this
        // one formats the even ones and writes them all in order.
        let (send, formatted) = std::sync::mpsc::sync_channel::<Vec<u8>>(2);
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
                    out.write_all(&block(k))?;
                    if k + 1 < blocks {
                        // Only a panic in the helper ends it early; it surfaces below.
                        let Ok(next) = formatted.recv() else { break };
                        out.write_all(&next)?;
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
        (0..blocks).try_for_each(|k| out.write_all(&block(k)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numbered(i: usize, text: &mut Vec<u8>) {
        let _ = writeln!(text, "{i},{}", i * i);
    }

    #[test]
    fn numbers_are_written_as_display_writes_them() {
        let mut values = vec![0.0, -0.0, 1.0, -1.0, 0.1, 0.3, 1.5, 100.0, 1e15, 1e16, 1e17, 1e21, 1e22, 1e23, 1e-5, 1e-6, 1e-7, 123.456];
        values.extend([f64::MAX, f64::MIN, f64::MIN_POSITIVE, f64::EPSILON, 5e-324, -5e-324, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        values.extend((-330..=310).map(|k| 10f64.powi(k)));
        values.extend((-330..=310).map(|k| -1.2345678901234567 * 10f64.powi(k)));
        values.extend((0..2000).map(|i| i as f64 / 1000.0));
        // Every exponent, and the lab's own kind of numbers (angles, quaternion parts).
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..300_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            values.push(f64::from_bits(state));
            values.push((state >> 11) as f64 / (1u64 << 53) as f64 * 360.0 - 180.0);
        }
        let (mut digits, mut ties) = (ryu::Buffer::new(), 0);
        for value in values {
            let mut bytes = Vec::new();
            push_number(&mut bytes, &mut digits, value);
            let text = String::from_utf8(bytes).unwrap();
            let display = format!("{value}");
            if text != display {
                // Only the other of two equally near shortest forms: as long, and the same number.
                assert_eq!(text.len(), display.len(), "{display}: {text}");
                assert_eq!(text.parse::<f64>().map(f64::to_bits), Ok(value.to_bits()), "{display}: {text}");
                ties += 1;
            }
        }
        assert!(ties < 100, "{ties} ties");
    }

    #[test]
    fn rows_come_out_whole_and_in_order_across_blocks() {
        for rows in [0, 1, BLOCK_ROWS - 1, BLOCK_ROWS, 2 * BLOCK_ROWS + 1, 5 * BLOCK_ROWS + 17] {
            let mut out = Vec::new();
            write_rows(&mut out, "i,square", 0..rows, &numbered).unwrap();
            let expected: String = std::iter::once("i,square\n".to_string()).chain((0..rows).map(|i| format!("{i},{}\n", i * i))).collect();
            assert!(out == expected.as_bytes(), "{rows} rows");
            // In parts, the header only with the first: the same file.
            let mut parts = Vec::new();
            for start in (0..rows.max(1)).step_by(BLOCK_ROWS + 7) {
                write_rows(&mut parts, "i,square", start..(start + BLOCK_ROWS + 7).min(rows), &numbered).unwrap();
            }
            assert!(parts == expected.as_bytes(), "{rows} rows in parts");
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
            let error = write_rows(&mut Full { left }, "i,square", 0..20 * BLOCK_ROWS, &numbered).unwrap_err();
            assert_eq!(error.to_string(), "disk full", "after {left} bytes");
        }
    }
}
