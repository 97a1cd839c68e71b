//! Line framing against random chunk boundaries: every valid line is
//! recovered in order, every invalid one counted.
#![cfg(not(target_arch = "wasm32"))]

use attitude_lab::serial::{Frame, FramerSettings, LineFramer};
use attitude_lab::simulate::{simulate, Scenario, SimulatorSettings};
use rand::{Rng, SeedableRng};

/// A simulated capture as the board would send it, with CRLF line ends,
/// the stream header, and invalid lines of every kind mixed in.
fn stream(seed: u64) -> (Vec<u8>, Vec<String>, u64) {
    let capture = simulate(Scenario::Motion, seed, &SimulatorSettings::default());
    let valid: Vec<String> = capture.lab_format().lines().map(str::to_string).collect();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut bytes = b"# attitude-lab stream v1 rate_hz=30 baud=115200\r\n".to_vec();
    let mut invalid = 0;
    let junk: [&[u8]; 6] = [
        b"\xff\xfe\x00\x13",                    // bytes that are not text
        b"-26,-18,278,308",                     // a line cut short by a reset
        b"1,2,3,4,5,6,7,8,9,x",                 // a corrupted field
        b"1,2,3,4,5,6,7,8,9,10,11",             // too many fields
        b"???????????????????????????????????", // noise
        b"1,2,3,4,5,6,7,8,9,-4",                // a negative interval
    ];
    for line in &valid {
        if rng.random_bool(0.02) {
            bytes.extend_from_slice(junk[rng.random_range(0..junk.len())]);
            bytes.extend_from_slice(b"\r\n");
            invalid += 1;
        }
        if rng.random_bool(0.005) {
            // A line far past the limit (a baud-rate mismatch spews like this).
            bytes.extend(std::iter::repeat_n(b'5', 1000));
            bytes.extend_from_slice(b"\n");
            invalid += 1;
        }
        if rng.random_bool(0.01) {
            bytes.extend_from_slice(b"\r\n"); // blank lines are ignored
        }
        bytes.extend_from_slice(line.as_bytes());
        bytes.extend_from_slice(if rng.random_bool(0.5) { b"\r\n" } else { b"\n" });
    }
    (bytes, valid, invalid)
}

#[test]
fn every_valid_line_survives_any_chunking_and_invalid_ones_are_counted() {
    for seed in 0..20 {
        let (bytes, valid, invalid) = stream(seed);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1000 + seed);
        let mut framer = LineFramer::new(FramerSettings::default());
        let mut frames = Vec::new();
        let mut rest = bytes.as_slice();
        while !rest.is_empty() {
            // Chunks of 1 to 300 bytes, split anywhere (inside CRLF too).
            let size = rng.random_range(1..=300).min(rest.len());
            let (chunk, tail) = rest.split_at(size);
            framer.push(chunk, &mut frames);
            rest = tail;
        }
        let recovered: Vec<&str> = frames
            .iter()
            .filter_map(|f| match f {
                Frame::Sample { text, .. } => Some(text.as_str()),
                _ => None,
            })
            .collect();
        assert_eq!(recovered, valid.iter().map(String::as_str).collect::<Vec<_>>(), "seed {seed}");
        let counts = framer.counts();
        assert_eq!(counts.invalid, invalid, "seed {seed}");
        assert_eq!(counts.comments, 1, "seed {seed}");
        assert_eq!(counts.lines, valid.len() as u64 + invalid + 1, "seed {seed}");
        assert_eq!(counts.bytes, bytes.len() as u64);
        assert_eq!(framer.pending_bytes(), 0);
    }
}

#[test]
fn one_byte_at_a_time_gives_the_same_lines() {
    let (bytes, valid, invalid) = stream(99);
    let mut framer = LineFramer::new(FramerSettings::default());
    let mut frames = Vec::new();
    for byte in &bytes {
        framer.push(std::slice::from_ref(byte), &mut frames);
    }
    assert_eq!(framer.counts().samples, valid.len() as u64);
    assert_eq!(framer.counts().invalid, invalid);
}
