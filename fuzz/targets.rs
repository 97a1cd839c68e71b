//! The fuzz targets' bodies, shared by `cargo fuzz` (fuzz_targets/) and by
//! the deterministic pass over the seed corpora in the test suite
//! (tests/fuzz_corpus.rs). Each takes arbitrary bytes, must never panic,
//! and checks what must hold for any input.

use attitude_lab::analysis::{analyze, Settings};
use attitude_lab::capture::{parse, CaptureReader, ParseOptions};
use attitude_lab::live::{LiveSettings, LiveStream};
use attitude_lab::plot::ChartStyle;
use attitude_lab::saved;
use attitude_lab::serial::{FramerSettings, LineFramer};
use attitude_lab::simulate::{simulate, Scenario, SimulatorSettings};
use attitude_lab::truth::parse_truth;
use attitude_lab::workspace::{IncomingFile, Workspace};

/// Captures longer than this are not analysed by the targets: a fuzzer's
/// time goes to many small inputs, not a few long analyses.
const ANALYSED_ROWS: usize = 400;

/// Bytes → capture: an error or a capture whose times are finite and in
/// order; and the same answer when the bytes come in chunks.
pub fn capture_parser(data: &[u8]) {
    let whole = parse("fuzz.csv", data, ParseOptions::default());
    for size in [1, 7, data.len() / 3 + 1] {
        let mut reader = CaptureReader::new("fuzz.csv", ParseOptions::default(), data.len() as u64);
        let fed = data.chunks(size).try_for_each(|chunk| reader.feed(chunk));
        let chunked = fed.and_then(|()| reader.finish());
        assert_eq!(chunked, whole, "in chunks of {size} bytes");
    }
    // With a memory limit (the page's, scaled down), the same answer or the
    // refusal that names the limit; the first byte picks the limit.
    let limit = usize::from(data.first().copied().unwrap_or(0)) * data.len() / 4;
    let mut reader = CaptureReader::new("fuzz.csv", ParseOptions::default(), data.len() as u64).with_memory_limit(limit);
    let limited = data.chunks(4096).try_for_each(|chunk| reader.feed(chunk)).and_then(|()| reader.finish());
    match &limited {
        Err(error) if error.to_string().contains("this page can hold for its captures") => {}
        _ => assert_eq!(limited, whole, "with a limit of {limit} bytes"),
    }
    if let Ok(capture) = whole {
        assert_eq!(capture.samples.len(), capture.time_s.len());
        assert_eq!(capture.samples.len(), capture.lines.len());
        assert!(capture.time_s.iter().all(|t| t.is_finite()));
        assert!(capture.time_s.windows(2).all(|w| w[1] >= w[0]));
        let lines: Vec<u64> = capture.lines.iter().collect();
        assert!(lines.windows(2).all(|w| w[1] > w[0]));
    }
}

/// A byte stream in chunks cut where the data says: never fatal, and every
/// byte counted once.
pub fn serial_framer(data: &[u8]) {
    let settings = FramerSettings { max_line_bytes: 256, max_comment_bytes: 512 };
    let mut framer = LineFramer::new(settings);
    let mut frames = Vec::new();
    // The first byte picks the chunk size; the rest is the stream.
    let (size, stream) = match data.split_first() {
        Some((size, stream)) => (usize::from(*size % 64) + 1, stream),
        None => return,
    };
    for chunk in stream.chunks(size) {
        framer.push(chunk, &mut frames);
    }
    let counts = framer.counts();
    assert_eq!(counts.bytes, stream.len() as u64);
    assert!(counts.samples + counts.comments + counts.invalid <= counts.lines);
    assert!(framer.pending_bytes() <= stream.len());
}

/// `name=value` lines as settings: each refused with a message or
/// applied, never a panic, and what is applied is always valid. (What the
/// analysis does with any settings is the pipeline target's business.)
pub fn settings_text(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let mut workspace = Workspace::new();
    for line in text.lines().take(16) {
        let (name, value) = line.split_once('=').unwrap_or((line, ""));
        if let Err(error) = workspace.set_setting(name, value) {
            assert!(!error.to_string().is_empty());
        }
    }
    let settings = workspace.settings();
    assert!(settings.corrected.sensor.validate().is_ok());
    for (method, name, value) in settings.corrected.methods.changes() {
        let info = attitude_lab::estimators::Method::from_key(method).and_then(|m| m.settings().into_iter().find(|s| s.name == name));
        let info = info.expect("only a known setting is stored");
        assert!(value >= info.min && value <= info.max);
    }
}

/// Bytes → capture → both presets → tables, summary and results: an error
/// naming what is wrong, never a panic, and finite attitudes.
pub fn pipeline(data: &[u8]) {
    let Ok(capture) = parse("fuzz.csv", data, ParseOptions::default()) else { return };
    if capture.len() > ANALYSED_ROWS {
        return;
    }
    let Ok(analysis) = analyze(&capture, None, &Settings::default()) else { return };
    for method in &analysis.corrected.methods {
        assert!(method.attitudes.iter().all(|q| q.coords.iter().all(|v| v.is_finite())), "{:?}", method.method);
    }
    let _ = analysis.summary(&capture, None);
    let _ = analysis.results_csv();
    let mut workspace = Workspace::new();
    workspace.add(capture);
    let _ = workspace.tables();
}

/// Bytes → saved workspace: an error naming the file and line, or a
/// workspace that saves to a file which loads back to the same file (what
/// a user saves is what they get back); small ones are analysed and
/// every chart's panels computed, without a panic.
pub fn saved_workspace(data: &[u8]) {
    let Ok(mut workspace) = saved::load("fuzz.attitude-lab", data) else { return };
    let text = saved::save(&workspace);
    let again = saved::load("again.attitude-lab", text.as_bytes()).expect("a saved workspace loads");
    assert_eq!(saved::save(&again), text, "saved, loaded and saved again");
    if workspace.captures().iter().any(|loaded| loaded.capture.len() > ANALYSED_ROWS) {
        return;
    }
    let _ = workspace.tables();
    let _ = workspace.truth_scores();
    let _ = workspace.results_command();
    for chart in workspace.charts() {
        let _ = workspace.panels(chart, None);
    }
}

/// Bytes → truth file: an error naming the line, or one row per capture
/// row, each attitude a unit quaternion; attached to a capture of as many
/// rows, its scores are finite where they exist.
pub fn truth_file(data: &[u8]) {
    let Ok(truth) = parse_truth("fuzz.truth.csv", data) else { return };
    assert_eq!(truth.attitudes.len(), truth.movement.len());
    assert!(truth.attitudes.iter().flatten().all(|q| (q.norm() - 1.0).abs() < 1e-9));
    let rows = truth.attitudes.len();
    // A truth without one finite row is refused when attached: nothing to score.
    if rows == 0 || rows > ANALYSED_ROWS || truth.attitudes.iter().all(Option::is_none) {
        return;
    }
    let simulated = simulate(Scenario::Motion, 1, &SimulatorSettings { samples: rows, ..SimulatorSettings::default() });
    let mut workspace = Workspace::new();
    let index = workspace.add(simulated.capture);
    workspace.attach_truth(index, "fuzz.truth.csv", data).expect("a truth file that parses attaches to as many rows");
    if let Ok(Some(scores)) = workspace.truth_scores() {
        for (method, score) in scores {
            assert!(score.samples == 0 || score.rmse_deg.is_finite(), "{method:?}: {score:?}");
        }
    }
}

/// A live stream in chunks cut where the data says, recorded from the
/// start: never a panic, the window's times finite and in order, every
/// sample line recorded, and the recording an error or a capture of it.
pub fn live_stream(data: &[u8]) {
    let (size, stream) = match data.split_first() {
        Some((size, stream)) => (usize::from(*size % 64) + 1, stream),
        None => return,
    };
    let mut live = LiveStream::new(LiveSettings { settle_samples: 4, ..LiveSettings::default() });
    live.start_recording(None);
    for (k, chunk) in stream.chunks(size).enumerate() {
        assert!(live.feed(chunk, k as f64 * 10.0).is_none(), "a recording without a target ends only when stopped");
        let status = live.status();
        assert!(status.sample_rate_hz.is_finite() && status.lines_per_second.is_finite(), "{status:?}");
        assert!(status.recorded.is_some_and(|recorded| recorded as u64 <= status.counts.samples));
    }
    let times: Vec<f64> = live.points().map(|point| point.time_s).collect();
    assert!(times.iter().all(|t| t.is_finite()) && times.windows(2).all(|w| w[1] >= w[0]), "{times:?}");
    let lines = live.stop_recording().expect("recording");
    if let Ok(capture) = live.to_capture("live.csv", &lines) {
        assert!(capture.len() <= lines.len());
    }
}

/// Bytes as a dropped file: added as they come in chunks (as the page reads
/// a file from disk), the same outcome and the same workspace as added whole
/// (as the CLI reads it), beside a capture a truth file could belong to.
pub fn incoming_file(data: &[u8]) {
    let simulated = simulate(Scenario::Rest, 2, &SimulatorSettings { samples: 20, ..SimulatorSettings::default() });
    let start = || {
        let mut workspace = Workspace::new();
        workspace.add(simulated.capture.clone());
        workspace
    };
    let mut whole = start();
    let added = whole.add_file("fuzz.csv", data, ParseOptions::default()).map_err(|error| error.to_string());
    for size in [1, 64, data.len() / 3 + 1] {
        let mut chunked = start();
        let mut file = IncomingFile::new("fuzz.csv", ParseOptions::default(), data.len() as u64);
        let fed = data.chunks(size).try_for_each(|chunk| file.feed(chunk));
        let outcome = fed.and_then(|()| chunked.add_incoming(file)).map_err(|error| error.to_string());
        assert_eq!(outcome, added, "in chunks of {size} bytes");
        assert_eq!(saved::save(&chunked), saved::save(&whole), "in chunks of {size} bytes");
    }
}

/// Bytes → capture → every chart of the workspace drawn into SVG, on a
/// surface the first bytes size (down to a few pixels, as a narrow window
/// gives), whole, zoomed and with the cursor set: an error or a drawing,
/// never a panic.
pub fn charts(data: &[u8]) {
    use plotters::prelude::{IntoDrawingArea, SVGBackend};
    let [width, height, scale, view, rest @ ..] = data else { return };
    let size = (4 + u32::from(*width) * 6, 4 + u32::from(*height) * 4);
    let style = ChartStyle { scale: [1.0, 1.5, 2.0, 3.0][usize::from(scale % 4)], ..ChartStyle::default() };
    let Ok(capture) = parse("fuzz.csv", rest, ParseOptions::default()) else { return };
    if capture.len() > ANALYSED_ROWS {
        return;
    }
    let mut workspace = Workspace::new();
    workspace.add(capture);
    let draw_all = |workspace: &mut Workspace| {
        for chart in workspace.charts() {
            let mut svg = String::new();
            let area = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            let _ = workspace.draw(chart, &area, &style);
        }
    };
    draw_all(&mut workspace);
    if let Some((start, end)) = workspace.time_span() {
        // A range within the capture, at its edge or past it, by the byte.
        let fraction = f64::from(*view) / 255.0;
        let zoom = format!("{}..{}", start + (end - start) * fraction, end + (end - start) * (fraction - 0.5));
        let cursor = format!("{}", start + (end - start) * (1.0 - fraction));
        if workspace.set_setting("view", &zoom).is_ok() && workspace.set_setting("cursor", &cursor).is_ok() {
            draw_all(&mut workspace);
        }
    }
}
