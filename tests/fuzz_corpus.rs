//! A short, deterministic pass of the fuzz targets over their seed corpora
//! (fuzz/corpus/<target>/), on stable: each file, and each of its prefixes
//! cut at a few fixed points and with a few fixed bytes flipped, must go
//! through without a panic. The coverage-guided runs themselves need
//! `cargo fuzz` on nightly (see the README).
#![cfg(not(target_arch = "wasm32"))]

#[path = "../fuzz/targets.rs"]
mod targets;

use std::path::PathBuf;

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| {
            let entry = entry.unwrap();
            (entry.file_name().to_string_lossy().into_owned(), std::fs::read(entry.path()).unwrap())
        })
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} is empty", dir.display());
    files
}

/// The file, some prefixes, and copies with a byte changed, all fixed.
fn variants(bytes: &[u8]) -> Vec<Vec<u8>> {
    let mut all = vec![bytes.to_vec()];
    for fraction in [1, 3, 7] {
        all.push(bytes[..bytes.len() * fraction / 8].to_vec());
    }
    for (k, replacement) in [b'-', b'9', b'\n', b',', b'e', 0u8, b'\r', b'.'].iter().enumerate() {
        if bytes.is_empty() {
            break;
        }
        let mut changed = bytes.to_vec();
        let at = (k * 7919 + 13) % changed.len();
        changed[at] = *replacement;
        all.push(changed);
    }
    all
}

fn run(target: &str, body: fn(&[u8])) {
    let mut count = 0;
    for (name, bytes) in corpus(target) {
        for (k, input) in variants(&bytes).iter().enumerate() {
            let outcome = std::panic::catch_unwind(|| body(input));
            assert!(outcome.is_ok(), "{target}: {name}, variant {k} panicked");
            count += 1;
        }
    }
    eprintln!("{target}: {count} inputs");
}

#[test]
fn the_capture_parser_survives_its_corpus() {
    run("capture_parser", targets::capture_parser);
}

#[test]
fn the_serial_framer_survives_its_corpus() {
    run("serial_framer", targets::serial_framer);
}

#[test]
fn the_settings_text_survives_its_corpus() {
    run("settings_text", targets::settings_text);
}

#[test]
fn the_pipeline_survives_its_corpus() {
    run("pipeline", targets::pipeline);
}

#[test]
fn a_saved_workspace_survives_its_corpus() {
    run("saved_workspace", targets::saved_workspace);
}

#[test]
fn a_truth_file_survives_its_corpus() {
    run("truth_file", targets::truth_file);
}

#[test]
fn the_live_stream_survives_its_corpus() {
    run("live_stream", targets::live_stream);
}

#[test]
fn a_file_added_in_chunks_is_added_as_whole_over_its_corpus() {
    run("incoming_file", targets::incoming_file);
}

#[test]
fn every_chart_draws_over_its_corpus() {
    run("charts", targets::charts);
}
