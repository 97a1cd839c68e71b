//! Saved workspaces: every capture (in the lab's format), its role and its
//! truth file, the calibration choice, the capture analysed and every
//! setting, in one text file that loads back into the same page.
//!
//! A `sample` line marks one of the simulated sample's captures, which an
//! automatic calibration pairs only with each other.
//!
//! The format is line-based; a capture's or a truth file's name and text
//! follow their header line as counted bytes, so any name or content
//! survives:
//!
//! ```text
//! attitude-lab workspace 1
//! capture <role> <name bytes> <text bytes>
//! <name><text>
//! truth <capture index> <name bytes> <text bytes>
//! <name><text>
//! sample <capture index>
//! calibration auto | itself | <capture index>
//! selected <capture index>
//! setting <name>=<value>
//! ```

use std::fmt::Write;

use crate::capture::{estimated_text_bytes, lab_format_bytes, parse, write_lab_format, ParseOptions};
use crate::error::{Error, Result};
use crate::truth::Truth;
use crate::workspace::{CalibrationChoice, Role, Workspace};

/// The first line of every saved workspace.
pub const MAGIC: &str = "attitude-lab workspace 1";

/// Whether `bytes` start like a saved workspace.
pub fn looks_like_workspace(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC.as_bytes())
}

/// A truth file written back at the end of `text`: `qw,qx,qy,qz,movement`,
/// `nan` where the truth has none, every number in its shortest exact form.
fn write_truth(truth: &Truth, text: &mut String) {
    text.push_str("qw,qx,qy,qz,movement\n");
    for row in 0..truth_rows(truth) {
        write_truth_row(truth, row, text);
    }
}

/// The rows of `truth`: those with an attitude (or none) and a movement flag.
fn truth_rows(truth: &Truth) -> usize {
    truth.attitudes.len().min(truth.movement.len())
}

/// The truth's row `row`.
fn write_truth_row(truth: &Truth, row: usize, text: &mut String) {
    let movement = u8::from(truth.movement[row]);
    match truth.attitudes[row] {
        Some(q) => {
            let _ = writeln!(text, "{},{},{},{},{movement}", q.w, q.i, q.j, q.k);
        }
        None => {
            let _ = writeln!(text, "nan,nan,nan,nan,{movement}");
        }
    }
}

/// About the bytes [`write_truth`] writes, and a little more, as
/// [`lab_format_bytes`] finds a capture's (see [`estimated_text_bytes`]).
fn truth_bytes(truth: &Truth) -> u64 {
    estimated_text_bytes(truth_rows(truth), |row, text| write_truth_row(truth, row, text))
}

/// About the bytes [`save`] writes for `workspace`, and a little more: the
/// room it makes for them at once.
pub fn saved_bytes(workspace: &Workspace) -> u64 {
    let records: u64 = workspace
        .captures()
        .iter()
        .map(|loaded| {
            let truth = loaded.truth.as_ref().map_or(0, |truth| truth.name.len() as u64 + 64 + truth_bytes(truth));
            loaded.capture.name.len() as u64 + 64 + lab_format_bytes(&loaded.capture) + truth
        })
        .sum();
    MAGIC.len() as u64 + records + 4096
}

/// Writes a record at the end of `out`: `header`, the byte counts, the
/// name, and the text `write` writes (counted once written, the header
/// then put before it).
fn push_record(out: &mut String, header: &str, name: &str, write: impl FnOnce(&mut String)) {
    let start = out.len();
    out.push_str(name);
    write(out);
    let header = format!("{header} {} {}\n", name.len(), out.len() - start - name.len());
    out.insert_str(start, &header);
}

/// The workspace as one text file. Its room is made once, from what each
/// record will take: a long capture's text, written into a string that
/// doubles when full, held its old and new room at once, and a page saving
/// thirty million rows ran out of memory.
pub fn save(workspace: &Workspace) -> String {
    let mut out = String::with_capacity(usize::try_from(saved_bytes(workspace)).unwrap_or(0));
    out.push_str(MAGIC);
    out.push('\n');
    for loaded in workspace.captures() {
        push_record(&mut out, &format!("capture {}", loaded.role.key()), &loaded.capture.name, |out| {
            write_lab_format(&loaded.capture, out)
        });
    }
    for (index, loaded) in workspace.captures().iter().enumerate() {
        if let Some(truth) = &loaded.truth {
            push_record(&mut out, &format!("truth {index}"), &truth.name, |out| write_truth(truth, out));
        }
    }
    for (index, loaded) in workspace.captures().iter().enumerate() {
        if loaded.is_sample() {
            let _ = writeln!(out, "sample {index}");
        }
    }
    let calibration = match workspace.calibration_choice() {
        CalibrationChoice::Auto => "auto".to_string(),
        CalibrationChoice::Itself => "itself".to_string(),
        CalibrationChoice::Capture(index) => index.to_string(),
    };
    let _ = writeln!(out, "calibration {calibration}");
    if let Some(selected) = workspace.selected() {
        let _ = writeln!(out, "selected {selected}");
    }
    for (name, value) in workspace.setting_pairs() {
        let _ = writeln!(out, "setting {name}={value}");
    }
    out
}

/// Reads a saved workspace. Any fault is an error naming the file and the
/// line (or the capture) at fault, and nothing is half loaded: the caller
/// keeps its workspace until this returns one.
pub fn load(file: &str, bytes: &[u8]) -> Result<Workspace> {
    let fail = |line: usize, message: String| Error::Capture { file: file.to_string(), message: format!("line {line}: {message}") };
    if !looks_like_workspace(bytes) {
        return Err(Error::Capture { file: file.to_string(), message: format!("not a saved workspace: it does not start with `{MAGIC}`") });
    }
    let mut workspace = Workspace::new();
    // The file's line a record's header is on: 1 and the line ends before
    // it, the records' counted bytes among them.
    let (mut at, mut line, mut counted) = (0usize, 1usize, 0usize);
    while at < bytes.len() {
        line += bytes[counted..at].iter().filter(|&&b| b == b'\n').count();
        counted = at;
        let end = bytes[at..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| at + i);
        let text = std::str::from_utf8(&bytes[at..end]).map_err(|_| fail(line, "not UTF-8 text".to_string()))?;
        at = (end + 1).min(bytes.len());
        // Five at most: no record has more, and a line of a million spaces is no million words.
        let words: Vec<&str> = text.splitn(5, ' ').collect();
        // A record's name and text, counted in bytes after its header line.
        let mut take = |count_text: &str, line: usize| -> Result<&[u8]> {
            let count: usize = count_text.parse().map_err(|_| fail(line, format!("expected a byte count, found `{count_text}`")))?;
            let end = at.checked_add(count).filter(|&end| end <= bytes.len());
            let end = end.ok_or_else(|| fail(line, format!("the file ends before the {count} bytes this record holds")))?;
            let taken = &bytes[at..end];
            at = end;
            Ok(taken)
        };
        match words.as_slice() {
            _ if line == 1 && text == MAGIC => {}
            ["capture", role, name_bytes, text_bytes] => {
                let role: Role = role.parse().map_err(|e: Error| fail(line, e.to_string()))?;
                let name = String::from_utf8_lossy(take(name_bytes, line)?).into_owned();
                let capture = parse(&name, take(text_bytes, line)?, ParseOptions::default())?;
                let index = workspace.try_add(capture).map_err(|e| fail(line, e.to_string()))?;
                workspace.set_role(index, role)?;
            }
            ["truth", index, name_bytes, text_bytes] => {
                let index: usize = index.parse().map_err(|_| fail(line, format!("expected a capture index, found `{index}`")))?;
                let name = String::from_utf8_lossy(take(name_bytes, line)?).into_owned();
                workspace.attach_truth(index, &name, take(text_bytes, line)?)?;
            }
            ["sample", index] => {
                let index = index.parse().map_err(|_| fail(line, format!("expected a capture index, found `{index}`")))?;
                workspace.mark_sample(index).map_err(|e| fail(line, e.to_string()))?;
            }
            ["calibration", choice] => {
                let choice = match *choice {
                    "auto" => CalibrationChoice::Auto,
                    "itself" => CalibrationChoice::Itself,
                    index => CalibrationChoice::Capture(
                        index.parse().map_err(|_| fail(line, format!("expected auto, itself or a capture index, found `{index}`")))?,
                    ),
                };
                workspace.set_calibration(choice)?;
            }
            ["selected", index] => {
                workspace.select(index.parse().map_err(|_| fail(line, format!("expected a capture index, found `{index}`")))?)?;
            }
            ["setting", ..] => {
                let (name, value) = text
                    .strip_prefix("setting ")
                    .and_then(|setting| setting.split_once('='))
                    .ok_or_else(|| fail(line, format!("expected `setting name=value`, found {}", crate::capture::parse::quote(text))))?;
                workspace.set_setting(name, value).map_err(|e| fail(line, e.to_string()))?;
            }
            [""] => {}
            _ => return Err(fail(line, format!("unknown record {}", crate::capture::parse::quote(text)))),
        }
    }
    Ok(workspace)
}
