//! The wasm build of the core, called through `src/web` in headless Chromium.
#![cfg(target_arch = "wasm32")]

use attitude_lab::web::Session;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

const LAB_LINES: &str = "-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,32\n-19,-6,275,308,-8,-139,-41,41,8,32\n";

#[wasm_bindgen_test]
fn the_sample_loads_four_captures_and_analyses_the_motion() {
    let mut session = Session::new();
    assert_eq!(session.load_sample(1), 0);
    assert_eq!(session.capture_count(), 4);
    let names: Vec<String> = (0..4).map(|i| session.capture_name(i).unwrap()).collect();
    assert_eq!(names, ["sim_rest.csv", "sim_phone.csv", "sim_clap.csv", "sim_motion.csv"]);
    let summary = session.summary(3, Some(0)).unwrap();
    assert!(summary.contains("Timing diagnostics") && summary.contains("sim_motion.csv"), "{summary}");
    assert!(summary.contains("Table 4.1"), "{summary}");
    assert!(summary.contains("The axis maps agree with the gyroscope"), "{summary}");
}

#[wasm_bindgen_test]
fn the_wasm_build_gives_the_same_summary_as_the_native_core() {
    let mut session = Session::new();
    session.load_sample(7);
    let lab = attitude_lab::simulate::simulate_lab(7, &Default::default());
    let native = attitude_lab::analysis::analyze(&lab[3].capture, Some(&lab[0].capture), &Default::default()).unwrap();
    assert_eq!(session.summary(3, Some(0)).unwrap(), native.summary(&lab[3].capture, Some(&lab[0].capture)));
}

#[wasm_bindgen_test]
fn a_bad_file_is_refused_and_the_others_stay() {
    let mut session = Session::new();
    assert_eq!(session.add_capture("bench.csv", LAB_LINES.as_bytes()).ok(), Some(0));
    let bad = format!("{LAB_LINES}1,2,3,4,5,6,7,8,nine,33\n");
    let error = session.add_capture("broken.csv", bad.as_bytes()).err().expect("refused");
    let message: String = wasm_bindgen::JsValue::from(error).dyn_into::<js_sys::Error>().unwrap().message().into();
    assert_eq!(message, "broken.csv: line 4, column 9 (gz): expected a number, found `nine`");
    assert_eq!(session.capture_count(), 1);
    assert!(session.summary(5, None).is_err());
}
