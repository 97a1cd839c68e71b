//! Saved workspaces: every capture (in the lab's format), its role and its
//! truth file, the calibration choice, the capture analysed and every
//! setting, in one text file that loads back into the same page.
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
//! calibration auto | itself | <capture index>
//! selected <capture index>
//! setting <name>=<value>
//! ```

use std::fmt::Write;

use crate::capture::{parse, to_lab_format, ParseOptions};
use crate::error::{Error, Result};
use crate::truth::Truth;
use crate::workspace::{CalibrationChoice, Role, Workspace};

/// The first line of every saved workspace.
pub const MAGIC: &str = "attitude-lab workspace 1";

/// Whether `bytes` start like a saved workspace.
pub fn looks_like_workspace(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC.as_bytes())
}

/// A truth file written back: `qw,qx,qy,qz,movement`, `nan` where the truth
/// has none, every number in its shortest exact form.
fn truth_text(truth: &Truth) -> String {
    let mut text = String::from("qw,qx,qy,qz,movement\n");
    for (attitude, moving) in truth.attitudes.iter().zip(&truth.movement) {
        let movement = u8::from(*moving);
        match attitude {
            Some(q) => {
                let _ = writeln!(text, "{},{},{},{},{movement}", q.w, q.i, q.j, q.k);
            }
            None => {
                let _ = writeln!(text, "nan,nan,nan,nan,{movement}");
            }
        }
    }
    text
}

fn push_record(out: &mut String, header: &str, name: &str, text: &str) {
    let _ = writeln!(out, "{header} {} {}", name.len(), text.len());
    out.push_str(name);
    out.push_str(text);
}

/// The workspace as one text file.
pub fn save(workspace: &Workspace) -> String {
    let mut out = format!("{MAGIC}\n");
    for loaded in workspace.captures() {
        push_record(&mut out, &format!("capture {}", loaded.role.key()), &loaded.capture.name, &to_lab_format(&loaded.capture));
    }
    for (index, loaded) in workspace.captures().iter().enumerate() {
        if let Some(truth) = &loaded.truth {
            push_record(&mut out, &format!("truth {index}"), &truth.name, &truth_text(truth));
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
        let words: Vec<&str> = text.split(' ').collect();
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
                let index = workspace.add(capture);
                workspace.set_role(index, role)?;
            }
            ["truth", index, name_bytes, text_bytes] => {
                let index: usize = index.parse().map_err(|_| fail(line, format!("expected a capture index, found `{index}`")))?;
                let name = String::from_utf8_lossy(take(name_bytes, line)?).into_owned();
                workspace.attach_truth(index, &name, take(text_bytes, line)?)?;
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
                    .ok_or_else(|| fail(line, format!("expected `setting name=value`, found `{text}`")))?;
                workspace.set_setting(name, value).map_err(|e| fail(line, e.to_string()))?;
            }
            [""] => {}
            _ => return Err(fail(line, format!("unknown record {}", crate::capture::parse::quote(text)))),
        }
    }
    Ok(workspace)
}
