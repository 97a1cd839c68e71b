//! Helpers shared by the native integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use attitude_lab::capture::{parse, Capture, ParseOptions};

/// The folder of the lab's real captures, beside the project.
pub fn real_data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ufabc-lab4")
}

/// A real capture by file name, or `None` (with a message saying the test is
/// skipped) when the shared data folder is absent.
pub fn real_capture(file: &str) -> Option<Capture> {
    let path = real_data_dir().join(file);
    match std::fs::read(&path) {
        Ok(bytes) => Some(parse(file, &bytes, ParseOptions::default()).expect("the real captures parse")),
        Err(_) => {
            eprintln!("SKIPPED: {} is absent, so this test checks nothing here", path.display());
            None
        }
    }
}
