//! Every export of `src/web`, from the wasm build, in headless Chromium.
#![cfg(target_arch = "wasm32")]

use attitude_lab::estimators::Method;
use attitude_lab::web::{HelperJob, Session};
use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;
use web_sys::{OffscreenCanvas, OffscreenCanvasRenderingContext2d};

wasm_bindgen_test_configure!(run_in_browser);

const LAB_LINES: &str = "-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,32\n-19,-6,275,308,-8,-139,-41,41,8,32\n";

fn get(value: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(value, &JsValue::from_str(key)).unwrap()
}

fn text(value: &JsValue, key: &str) -> String {
    get(value, key).as_string().unwrap_or_default()
}

fn message(error: wasm_bindgen::JsError) -> String {
    JsValue::from(error).dyn_into::<js_sys::Error>().unwrap().message().into()
}

fn sample() -> Session {
    let mut session = Session::new();
    assert_eq!(session.load_sample(1), 0);
    session
}

/// The results file, its parts gathered as the page gathers them.
/// Capture `index` in the lab's format, as text (`captureCsv` gives its UTF-8 bytes).
fn capture_text(session: &Session, index: usize) -> String {
    String::from_utf8(session.capture_csv(index).unwrap()).unwrap()
}

fn results_text(session: &mut Session) -> String {
    let mut bytes = Vec::new();
    let mut part = 0;
    while let Some(piece) = session.results_csv_part(part).unwrap() {
        bytes.extend(piece.to_vec());
        part += 1;
    }
    String::from_utf8(bytes).unwrap()
}

/// A hand-off that takes every job offered (as the page's second worker
/// would), and the jobs it took.
fn job_keeper() -> (js_sys::Array, Closure<dyn Fn(js_sys::Uint8Array) -> bool>) {
    let jobs = js_sys::Array::new();
    let keep = Closure::<dyn Fn(js_sys::Uint8Array) -> bool>::new({
        let jobs = jobs.clone();
        move |job: js_sys::Uint8Array| {
            jobs.push(&job);
            true
        }
    });
    (jobs, keep)
}

/// An offscreen canvas, as the page's worker draws on.
fn canvas(width: u32, height: u32) -> OffscreenCanvas {
    OffscreenCanvas::new(width, height).unwrap()
}

/// RGBA pixels of the canvas.
fn pixels(canvas: &OffscreenCanvas) -> Vec<u8> {
    let context: OffscreenCanvasRenderingContext2d = canvas.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    context.get_image_data(0.0, 0.0, canvas.width() as f64, canvas.height() as f64).unwrap().data().0
}

/// Pixels within `tolerance` of a colour (anti-aliasing blends line edges).
fn count_near(pixels: &[u8], color: (u8, u8, u8), tolerance: i32) -> usize {
    pixels
        .chunks(4)
        .filter(|p| {
            (p[0] as i32 - color.0 as i32).abs() <= tolerance
                && (p[1] as i32 - color.1 as i32).abs() <= tolerance
                && (p[2] as i32 - color.2 as i32).abs() <= tolerance
        })
        .count()
}

#[wasm_bindgen_test]
fn the_sample_loads_four_captures_with_roles() {
    let session = sample();
    assert_eq!(session.capture_count(), 4);
    let captures = session.captures();
    let names: Vec<String> = captures.iter().map(|c| text(&c, "name")).collect();
    assert_eq!(names, ["sim_rest.csv", "sim_phone.csv", "sim_clap.csv", "sim_motion.csv"]);
    let roles: Vec<String> = captures.iter().map(|c| text(&c, "role")).collect();
    assert_eq!(roles, ["rest", "interference", "interference", "motion"]);
    assert_eq!(get(&captures.get(3), "analysed"), JsValue::TRUE);
    assert_eq!(get(&captures.get(0), "calibration"), JsValue::TRUE);
    assert_eq!(get(&captures.get(3), "rows").as_f64(), Some(1000.0));
    assert_eq!(text(&captures.get(3), "timeColumn"), "interval");
    assert_eq!(session.capture_name(0).unwrap(), "sim_rest.csv");
}

#[wasm_bindgen_test]
fn warming_up_leaves_the_workspace_as_it_was_and_offers_one_job_that_runs() {
    let session = sample();
    let before = session.save_workspace().map_err(message).unwrap();
    session.warm_up(2000, None, None).unwrap();
    assert_eq!(session.capture_count(), 4);
    assert_eq!(session.save_workspace().map_err(message).unwrap(), before);

    // With a second worker: the offline method's job over the warm-up's
    // rows is offered once, and it runs there.
    let (jobs, keep) = job_keeper();
    let (estimates, keep_estimates) = job_keeper();
    let function = |keeper: &Closure<dyn Fn(js_sys::Uint8Array) -> bool>| keeper.as_ref().unchecked_ref::<js_sys::Function>().clone();
    session.warm_up(2000, Some(function(&keep)), Some(function(&keep_estimates))).unwrap();
    assert_eq!(jobs.length(), 1);
    assert_eq!(estimates.length(), 1, "the share's estimates are sent as an analysis sends them");
    let mut job = HelperJob::new(&js_sys::Uint8Array::from(jobs.get(0)).to_vec()).unwrap();
    let answer = job.answer();
    let message = attitude_lab::estimators::handoff::Message { source: &mut &answer[..], length: answer.len() };
    assert_eq!(attitude_lab::estimators::handoff::read_estimate(message, 2000).unwrap().attitudes.len(), 2000);
    // Its share of the angles too, the simpler two thirds of the online methods:
    // of the estimates sent, the same readings as of those methods run there.
    let readings = job.readings(Some(js_sys::Uint8Array::from(estimates.get(0))));
    assert_eq!(readings, job.readings(None));
    let message = attitude_lab::estimators::handoff::Message { source: &mut &readings[..], length: readings.len() };
    let shared: Vec<Method> = ["complementary", "strapdown", "triad", "trapz"].map(|k| k.parse().unwrap()).into();
    assert_eq!(attitude_lab::presets::shared::read_readings(message, &shared, 2000).unwrap().len(), 4);
    assert_eq!(session.save_workspace().map_err(self::message).unwrap(), before);
}

#[wasm_bindgen_test]
fn the_wasm_build_gives_the_same_summary_as_the_native_core() {
    let mut session = Session::new();
    session.load_sample(7);
    let lab = attitude_lab::simulate::simulate_lab(7, &Default::default());
    let native = attitude_lab::analysis::analyze(&lab[3].capture, Some(&lab[0].capture), &Default::default()).unwrap();
    assert_eq!(session.summary().unwrap(), native.summary(&lab[3].capture, Some(&lab[0].capture)));
}

#[wasm_bindgen_test]
fn a_bad_file_is_refused_and_the_others_stay() {
    let mut session = Session::new();
    assert_eq!(session.add_capture("bench.csv", LAB_LINES.as_bytes()).ok(), Some(0));
    let bad = format!("{LAB_LINES}1,2,3,4,5,6,7,8,nine,33\n");
    let error = session.add_capture("broken.csv", bad.as_bytes()).expect_err("refused");
    assert_eq!(message(error), "broken.csv: line 4, column 9 (gz): expected a number, found `nine`");
    assert_eq!(session.capture_count(), 1);
    assert!(session.select(5).is_err());
    assert!(session.remove_capture(5).is_err());
}

#[wasm_bindgen_test]
fn a_file_fed_in_chunks_is_added_as_the_whole_file_is_and_an_error_names_its_line() {
    let lab = attitude_lab::simulate::simulate_lab(3, &Default::default());
    let motion = lab[3].lab_format();
    let (mut whole, mut chunked) = (Session::new(), Session::new());
    let added = whole.add_file("motion.csv", motion.as_bytes()).unwrap();
    chunked.begin_file("motion.csv", motion.len() as f64);
    for chunk in motion.as_bytes().chunks(10_000) {
        chunked.feed_file(chunk).unwrap();
    }
    let ended = chunked.end_file().unwrap();
    assert_eq!((text(&ended, "kind"), get(&ended, "index").as_f64()), (text(&added, "kind"), get(&added, "index").as_f64()));
    assert_eq!(capture_text(&chunked, 0), capture_text(&whole, 0));
    assert!(chunked.end_file().is_err(), "one file begun, one ended");

    // A bad line far into the file: its chunk says so, as the whole file would.
    let lines: Vec<&str> = motion.lines().collect();
    let bad = format!("{}\n1,2,3,4,5,6,7,8,nine,33\n{}\n", lines[..lines.len() - 10].join("\n"), lines[lines.len() - 10..].join("\n"));
    let expected = message(whole.add_file("broken.csv", bad.as_bytes()).unwrap_err());
    assert!(expected.starts_with(&format!("broken.csv: line {}, column 9 (gz)", lines.len() - 9)), "{expected}");
    chunked.begin_file("broken.csv", bad.len() as f64);
    let failed = bad.as_bytes().chunks(10_000).find_map(|chunk| chunked.feed_file(chunk).err()).expect("refused");
    assert_eq!(message(failed), expected);
    chunked.drop_file();
    assert!(chunked.feed_file(b"1,2,3").is_err(), "nothing begun");
    assert_eq!(chunked.capture_count(), 1);

    // A file too big for the page's memory (5 GB of such lines) is refused
    // at its first chunk, and the page goes on with what it has.
    chunked.begin_file("day.csv", 5e9);
    let refused = message(chunked.feed_file(&motion.as_bytes()[..10_000]).unwrap_err());
    assert!(refused.starts_with("day.csv: its 4769 MB hold about 1") && refused.contains("`attitude-lab analyze day.csv`"), "{refused}");
    chunked.drop_file();
    assert_eq!(chunked.capture_count(), 1);
    // What an analysis of 30 million samples needs is past what a wasm32
    // usize holds; the refusal says how much (it said 4096 MB) and the
    // longest parts that fit.
    let settings = attitude_lab::analysis::Settings::default();
    let estimate = |rows| attitude_lab::analysis::estimated_bytes(rows, &settings);
    assert!(estimate(30_000_000) > 1 << 32 && estimate(30_000_000) == 30 * estimate(1_000_000));
    chunked.begin_file("again.csv", motion.len() as f64);
    chunked.feed_file(motion.as_bytes()).unwrap();
    chunked.end_file().unwrap();
    assert_eq!(capture_text(&chunked, 1), capture_text(&whole, 0));
}

#[wasm_bindgen_test]
fn roles_selection_calibration_and_removal() {
    let mut session = sample();
    session.set_role(1, "rest").unwrap();
    assert!(session.set_role(1, "sleeping").is_err());
    session.set_calibration("1").unwrap();
    assert_eq!(session.calibration_choice(), "1");
    assert_eq!(get(&session.captures().get(1), "calibration"), JsValue::TRUE);
    assert!(session.set_calibration("nine").is_err());
    session.set_calibration("itself").unwrap();
    assert!(session.summary().unwrap().contains("Offsets from sim_motion.csv"));
    session.remove_capture(0).unwrap();
    assert_eq!(session.capture_count(), 3);
    assert_eq!(get(&session.captures().get(2), "analysed"), JsValue::TRUE);
    session.select(0).unwrap();
    assert_eq!(get(&session.captures().get(0), "analysed"), JsValue::TRUE);
}

#[wasm_bindgen_test]
fn settings_are_read_and_refused_values_keep_the_old_ones() {
    let mut session = sample();
    let settings = session.settings();
    assert_eq!(text(&settings, "preset"), "corrected");
    assert_eq!(text(&settings, "accelerometerMap"), "(x, -y, -z)");
    assert_eq!(get(&settings, "gyroscopeScale").as_f64(), Some(14.375));
    assert_eq!(text(&settings, "euler"), "3-2-1");
    let error = session.set_setting("magnetometer-map", "y,y,z").err().unwrap();
    assert!(message(error).contains("axis map"));
    assert_eq!(text(&session.settings(), "magnetometerMap"), "(-y, x, z)");
    session.set_setting("preset", "report").unwrap();
    assert_eq!(text(&session.settings(), "accelerometerMap"), "(x, -y, z)");
    session.set_setting("show-quat", "false").unwrap();
    let methods = attitude_lab::estimators::Method::all().len() as u32;
    assert_eq!(js_sys::Array::from(&get(&session.settings(), "shown")).length(), methods - 1);
}

#[wasm_bindgen_test]
fn the_method_table_and_its_settings_reach_the_page() {
    let mut session = sample();
    let methods = session.methods();
    let keys: Vec<String> = methods.iter().map(|m| text(&m, "key")).collect();
    let core: Vec<&str> = attitude_lab::estimators::Method::all().iter().map(|m| m.key()).collect();
    assert_eq!(keys, core);
    let madgwick = methods.iter().find(|m| text(m, "key") == "madgwick").unwrap();
    let beta = js_sys::Array::from(&get(&madgwick, "settings")).get(0);
    assert_eq!(text(&beta, "name"), "beta_rad_s");
    assert_eq!(get(&beta, "value").as_f64(), Some(0.1));
    session.set_setting("madgwick.beta_rad_s", "0,05").unwrap();
    let madgwick = session.methods().iter().find(|m| text(m, "key") == "madgwick").unwrap();
    assert_eq!(get(&js_sys::Array::from(&get(&madgwick, "settings")).get(0), "value").as_f64(), Some(0.05));
    assert!(session.set_setting("madgwick.beta_rad_s", "-3").is_err());
    assert!(session.set_setting("madgwick.gamma", "1").is_err());
    // Live capture runs online methods only.
    assert!(session.set_setting("live-method", "madgwick").is_ok());
    assert_eq!(text(&session.settings(), "liveMethod"), "madgwick");
    assert!(session.set_setting("live-method", "smoother").is_err());
}

#[wasm_bindgen_test]
fn a_truth_file_attaches_to_its_capture_and_adds_its_table_and_charts() {
    let mut session = sample();
    let rows = capture_text(&session, 3).lines().count();
    let mut truth = String::from("t_s,qw,qx,qy,qz,movement\n");
    for _ in 0..rows {
        truth.push_str("0,1,0,0,0,1\n");
    }
    let added = session.add_file("sim_motion.truth.csv", truth.as_bytes()).unwrap();
    assert_eq!(text(&added, "kind"), "truth");
    assert_eq!(get(&added, "index").as_f64(), Some(3.0));
    assert_eq!(text(&session.captures().get(3), "truth"), "sim_motion.truth.csv");
    let tables = session.tables().unwrap();
    assert!(tables.iter().any(|t| text(&t, "id") == "truth"));
    let keys: Vec<String> = session.charts().iter().map(|c| text(&c, "key")).collect();
    assert!(keys.contains(&"truth-smoother".to_string()), "{keys:?}");
    session.draw_chart("truth-smoother", &canvas(600, 300), 1.0).unwrap();
    // A truth file of the wrong length is refused, naming both files.
    let short = message(session.attach_truth(0, "short.truth.csv", b"qw,qx,qy,qz\n1,0,0,0\n").err().unwrap());
    assert!(short.contains("short.truth.csv") && short.contains("sim_rest.csv"), "{short}");
    session.remove_truth(3).unwrap();
    assert!(session.captures().get(3).is_object() && get(&session.captures().get(3), "truth").is_null());
}

#[wasm_bindgen_test]
fn tables_and_exports() {
    let mut session = sample();
    let tables = session.tables().unwrap();
    let ids: Vec<String> = tables.iter().map(|t| text(&t, "id")).collect();
    assert!(ids.contains(&"report-triad".to_string()) && ids.contains(&"metrics".to_string()), "{ids:?}");
    let triad = tables.iter().find(|t| text(t, "id") == "report-triad").unwrap();
    let rows = js_sys::Array::from(&get(&triad, "rows"));
    assert_eq!(rows.length(), 3);
    let first = js_sys::Array::from(&rows.get(0));
    assert_eq!(first.get(0).as_string().unwrap(), "θ (theta)");
    assert!(first.get(1).as_string().unwrap().parse::<f64>().is_ok());

    assert_eq!(session.results_name().unwrap(), "sim_motion_corrected_results.csv");
    let results = results_text(&mut session);
    let best = attitude_lab::estimators::Method::best().key();
    assert!(results.starts_with(&format!("t_s,{best}_qw,")));
    assert_eq!(results.lines().count(), 1001);
    assert!(session.results_csv_part(1).unwrap().is_none(), "1000 rows are one part");
    let capture = capture_text(&session, 0);
    assert_eq!(capture.lines().count(), 1000);
    assert!(capture.lines().next().unwrap().ends_with(",5"));
    assert!(session.capture_csv(9).is_err());
}

#[wasm_bindgen_test]
fn every_chart_draws_axes_and_data_on_a_canvas() {
    let mut session = sample();
    for preset in ["corrected", "report"] {
        session.set_setting("preset", preset).unwrap();
        let charts = session.charts();
        assert!(charts.length() >= 6);
        for chart in charts.iter() {
            let key = text(&chart, "key");
            let canvas = canvas(900, 540);
            session.draw_chart(&key, &canvas, 1.0).unwrap();
            let pixels = pixels(&canvas);
            let total = pixels.len() / 4;
            let white = count_near(&pixels, (255, 255, 255), 0);
            // Axes, tick labels and captions are black.
            let black = count_near(&pixels, (0, 0, 0), 40);
            assert!(black > 500, "{preset} {key}: {black} dark pixels");
            // Data lines: each chart uses at least one of the axis or method colours.
            let data: usize = [(214, 39, 40), (44, 160, 44), (31, 119, 180), (255, 127, 14), (40, 40, 40)]
                .iter()
                .map(|&c| count_near(&pixels, c, 30))
                .sum();
            assert!(data > 300, "{preset} {key}: {data} data pixels");
            assert!(white < total, "{preset} {key}: blank");
        }
    }
    let canvas = canvas(100, 100);
    assert!(session.draw_chart("pie", &canvas, 1.0).is_err());
    assert!(session.draw_chart("sensors", &canvas, 0.0).is_err());
}

#[wasm_bindgen_test]
fn charts_without_captures_say_what_is_missing() {
    let mut session = Session::new();
    let error = session.draw_chart("method-triad", &canvas(200, 100), 1.0).err().unwrap();
    assert!(message(error).contains("no capture loaded"));
    assert!(session.tables().is_err());
}

#[wasm_bindgen_test]
fn live_streaming_recording_and_drawing() {
    let mut session = sample();
    assert!(session.live_status(0.0).is_null());
    assert!(session.live_feed(b"1,2\n", 0.0).is_err(), "no stream started");
    session.live_start();
    let source = capture_text(&session, 3);
    let stream = format!("# attitude-lab stream v1 rate_hz=30\r\n\u{0}\u{7f}noise\r\n{}", source.replace('\n', "\r\n"));
    session.live_record(500, "rest").unwrap();
    assert!(session.live_record(500, "asleep").is_err());
    let mut added = None;
    for (i, chunk) in stream.as_bytes().chunks(53).enumerate() {
        if let Some(index) = session.live_feed(chunk, i as f64 * 2.0).unwrap() {
            added = Some(index);
        }
    }
    let index = added.expect("the 500-sample recording finished");
    assert_eq!(session.capture_name(index).unwrap(), "live_rest_1.csv");
    assert_eq!(text(&session.captures().get(index as u32), "role"), "rest");
    let recorded = capture_text(&session, index);
    let rows: Vec<&str> = recorded.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows, source.lines().take(500).collect::<Vec<_>>());

    let status = session.live_status(0.0);
    assert_eq!(get(&status, "samples").as_f64(), Some(1000.0));
    assert_eq!(get(&status, "invalid").as_f64(), Some(1.0));
    assert_eq!(get(&status, "comments").as_f64(), Some(1.0));
    assert_eq!(text(&status, "header"), "attitude-lab stream v1 rate_hz=30");
    assert_eq!(get(&status, "settled"), JsValue::TRUE);
    assert!(get(&status, "recorded").is_null());
    assert!((get(&status, "sampleRateHz").as_f64().unwrap() - 30.0).abs() < 2.0);

    for key in ["live-sensors", "live-attitude", "live-board"] {
        let canvas = canvas(800, 600);
        session.live_draw(key, &canvas, 1.0).unwrap();
        let pixels = pixels(&canvas);
        assert!(count_near(&pixels, (0, 0, 0), 40) > 500, "{key}: no axes");
        let data: usize = [(214, 39, 40), (44, 160, 44), (31, 119, 180), (40, 40, 40)].iter().map(|&c| count_near(&pixels, c, 30)).sum();
        assert!(data > 300, "{key}: {data} data pixels");
    }
    assert!(session.live_draw("live-pie", &canvas(10, 10), 1.0).is_err());
    session.live_rezero().unwrap();
    assert_eq!(get(&session.live_status(0.0), "settled"), JsValue::FALSE);

    // Until Stop, or until the page's room for captures is full (1 GiB,
    // 160 bytes a recorded sample, less what the captures loaded hold: 88
    // bytes a sample at most, counts and times kept as read); a count past
    // that room is refused and the recording goes on.
    session.live_record(0, "motion").unwrap();
    let room = get(&session.live_status(0.0), "recordTarget").as_f64().unwrap();
    let held: f64 = (0..session.capture_count()).map(|i| capture_text(&session, i).lines().count() as f64 * 88.0).sum();
    assert!(room < f64::from(1 << 30) / 160.0 && room > (f64::from(1 << 30) - held) / 160.0 - 1.0, "{room}");
    let refused = message(session.live_record(room as usize + 1, "motion").unwrap_err());
    assert!(refused.starts_with(&format!("the page has room for {room} more recorded samples")), "{refused}");
    assert_eq!(get(&session.live_status(0.0), "recordTarget").as_f64(), Some(room));
    // Stop with nothing recorded adds nothing; a disconnect keeps a partial recording.
    assert_eq!(session.live_stop_recording().unwrap(), None);
    session.live_record(0, "motion").unwrap();
    session.live_feed(source.lines().take(40).collect::<Vec<_>>().join("\n").as_bytes(), 5000.0).unwrap();
    session.live_feed(b"\n", 5001.0).unwrap();
    let kept = session.live_disconnect().unwrap().expect("kept");
    assert_eq!(session.capture_name(kept).unwrap(), "live_motion_2.csv");
    assert_eq!(capture_text(&session, kept).lines().filter(|l| !l.starts_with('#')).count(), 40);
}

#[wasm_bindgen_test]
fn time_charts_draw_for_the_range_set_and_read_out_with_units() {
    let mut session = sample();
    let span = js_sys::Array::from(&session.time_span());
    let (start, end) = (span.get(0).as_f64().unwrap(), span.get(1).as_f64().unwrap());
    assert!(start < 1.0 && end > 30.0, "{start}..{end}");
    assert!(session.view().is_null());
    // A display setting says so; an analysis one too.
    assert_eq!(session.set_setting("view", "10..12").unwrap(), "display");
    assert_eq!(session.set_setting("show-trapz", "false").unwrap(), "display");
    assert_eq!(session.set_setting("euler", "3-2-1").unwrap(), "analysis");
    let view = js_sys::Array::from(&session.view());
    assert_eq!((view.get(0).as_f64(), view.get(1).as_f64()), (Some(10.0), Some(12.0)));
    // Each panel's frame spans the range, inside the canvas.
    let frames = session.draw_chart("sensors", &canvas(800, 600), 1.0).unwrap();
    assert_eq!(frames.length(), 3);
    for frame in frames.iter() {
        let number = |key: &str| get(&frame, key).as_f64().unwrap();
        assert_eq!((number("start"), number("end")), (10.0, 12.0));
        assert!(number("left") > 0.0 && number("right") <= 800.0 && number("left") < number("right"));
        assert!(number("top") >= 0.0 && number("bottom") <= 600.0 && number("top") < number("bottom"));
    }
    // The board is drawn at the cursor and has no time frames.
    session.set_setting("cursor", "11").unwrap();
    assert_eq!(session.draw_chart("board", &canvas(600, 300), 1.0).unwrap().length(), 0);
    // The readout: every series of the chart at the sample nearest the time, with its unit.
    let readings = session.readout("sensors", 11.0).unwrap();
    assert_eq!(readings.length(), 9);
    let units: Vec<String> = readings.iter().map(|r| text(&r, "unit")).collect();
    assert_eq!(units, ["g", "g", "g", "gauss", "gauss", "gauss", "°/s", "°/s", "°/s"]);
    assert!(readings.iter().all(|r| (get(&r, "time").as_f64().unwrap() - 11.0).abs() < 0.05));
    assert!(session.readout("allan", 11.0).is_err());
    // The stamps, in one call, name the charts there are.
    let stamps = session.chart_stamps();
    let keys: Vec<String> = session.charts().iter().map(|c| text(&c, "key")).collect();
    let named: Vec<String> = js_sys::Object::keys(&stamps.into()).iter().map(|k| k.as_string().unwrap()).collect();
    assert_eq!(named, keys);
}

#[wasm_bindgen_test]
fn an_analysis_handing_the_smoother_to_another_worker_gives_the_same_results() {
    let expected = results_text(&mut sample());

    let stages = js_sys::Array::new();
    let progress = Closure::<dyn Fn(String, f64)>::new({
        let stages = stages.clone();
        move |stage: String, _: f64| {
            stages.push(&JsValue::from_str(&stage));
        }
    });
    let progress: &js_sys::Function = progress.as_ref().unchecked_ref();
    let (jobs, keep) = job_keeper();
    let keep: js_sys::Function = keep.as_ref().unchecked_ref::<js_sys::Function>().clone();

    // The share's estimates, as the analysis sends them.
    let (shares, keep_share) = job_keeper();
    let share: js_sys::Function = keep_share.as_ref().unchecked_ref::<js_sys::Function>().clone();

    // Job `k` run as the second worker runs it, its answer and then its
    // share's readings (of share `k`, the estimates sent from here) read
    // back from JS byte arrays (or none: it failed after answering).
    let answer_job_reading = |session: &mut Session, k: u32, reads: bool| {
        let mut job = HelperJob::new(&js_sys::Uint8Array::from(jobs.get(k)).to_vec()).unwrap();
        assert!(job.reads_share());
        assert_eq!(shares.length(), k + 1, "one share's estimates a job");
        let estimates = js_sys::Uint8Array::from(shares.get(k));
        let answer = job.answer();
        assert!(session.finish_analysis(Some(js_sys::Uint8Array::from(&answer[..])), progress).unwrap(), "its readings are awaited");
        let readings = reads.then(|| js_sys::Uint8Array::from(&job.readings(Some(estimates))[..]));
        session.complete_analysis(readings, progress).unwrap();
    };
    let answer_job = |session: &mut Session, k: u32| answer_job_reading(session, k, true);
    let mut session = sample();
    assert!(session.analyse(progress, Some(keep.clone()), Some(share.clone())).unwrap());
    assert_eq!(jobs.length(), 1);
    answer_job(&mut session, 0);
    assert_eq!(results_text(&mut session), expected);
    let heard: Vec<String> = stages.iter().filter_map(|s| s.as_string()).collect();
    assert!(heard.iter().any(|s| s == "Smoother (offline) (in a second worker)"), "{heard:?}");
    // Nothing waits any more: analysing again computes nothing.
    assert!(!session.analyse(progress, Some(keep.clone()), Some(share.clone())).unwrap());
    assert_eq!(jobs.length(), 1);

    // Begun with TRIAD alone (its charts can be drawn now, the job handed
    // off once), then gone on with: the same results.
    let mut session = sample();
    let early: Vec<String> = session.analyse_first(progress, Some(keep.clone())).unwrap().iter().filter_map(|k| k.as_string()).collect();
    assert_eq!(early, ["method-triad", "method-quat"]);
    assert_eq!(jobs.length(), 2);
    assert!(session.analyse(progress, Some(keep.clone()), Some(share.clone())).unwrap());
    assert_eq!(jobs.length(), 2);
    answer_job(&mut session, 1);
    assert_eq!(results_text(&mut session), expected);

    // The second worker failed after answering: its share is read here.
    let mut session = sample();
    assert!(session.analyse(progress, Some(keep.clone()), Some(share.clone())).unwrap());
    answer_job_reading(&mut session, 2, false);
    assert_eq!(results_text(&mut session), expected);

    // The second worker failed: the smoother runs here, and every reading.
    let mut session = sample();
    assert!(session.analyse(progress, Some(keep), Some(share.clone())).unwrap());
    assert!(!session.finish_analysis(None, progress).unwrap());
    assert_eq!(results_text(&mut session), expected);
    // A broken job is an error, not a result.
    assert!(message(HelperJob::new(b"attitude-lab method job 3\n").err().unwrap()).contains("ends before the method"));
}

#[wasm_bindgen_test]
fn memory_reserved_is_the_allocators_to_hand_out_again() {
    let size = || core::arch::wasm32::memory_size(0) * 65536;
    let before = size();
    // More than the whole memory holds now, so it must grow for it.
    let bytes = before + (16 << 20);
    attitude_lab::web::reserve_memory(bytes as f64);
    let grown = size();
    assert!(grown > before, "{before} → {grown} bytes");
    // What it wrote is free again: a block of (almost) that size comes
    // from it without growing the memory; without the reservation it
    // would have to grow.
    let block: Vec<u8> = vec![1; bytes - (1 << 20)];
    assert_eq!(size(), grown);
    drop(block);
    // Sizes that are none: nothing.
    attitude_lab::web::reserve_memory(-5.0);
    attitude_lab::web::reserve_memory(f64::NAN);
    assert_eq!(size(), grown);
}
