//! The session state behind the page, natively.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use approx::assert_relative_eq;
use attitude_lab::capture::ParseOptions;
use attitude_lab::plot::ChartStyle;
use attitude_lab::presets::corrected::BiasSource;
use attitude_lab::presets::Preset;
use attitude_lab::simulate::{simulate, simulate_lab, BoardErrors, Scenario, SimulatorSettings};
use attitude_lab::workspace::{Added, CalibrationChoice, Chart, IncomingFile, Role, Workspace};
use nalgebra::Vector3;
use plotters::prelude::*;

/// Sample `k` of a method's angles in °: its own (the trapezoid's), else its
/// attitude read in the analysis' Euler sequence.
fn angles_deg(
    analysis: &attitude_lab::presets::corrected::CorrectedAnalysis,
    method: attitude_lab::estimators::Method,
    k: usize,
) -> [f64; 3] {
    let result = analysis.method(method);
    match result.attitudes.own_angles() {
        Some(own) => own[k].degrees(),
        None => attitude_lab::attitude::EulerAngles::from_quaternion(&result.attitudes.at(k), analysis.settings.euler_sequence).degrees(),
    }
}

/// `chart` of `workspace` drawn into an SVG of `size` pixels, and where its panels lie.
fn drawn(workspace: &mut Workspace, chart: Chart, size: (u32, u32)) -> (String, Vec<attitude_lab::plot::PanelFrame>) {
    let mut svg = String::new();
    let frames = {
        let area = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        workspace.draw(chart, &area, &ChartStyle::default()).unwrap()
    };
    (svg, frames)
}

/// The page's sample: the simulator's four captures for seed 1.
fn sample() -> Workspace {
    let mut workspace = Workspace::new();
    assert_eq!(workspace.load_sample(1), 0);
    workspace
}

#[test]
fn roles_are_guessed_and_the_motion_capture_is_analysed_on_the_rest_one() {
    let workspace = sample();
    let roles: Vec<Role> = workspace.captures().iter().map(|c| c.role).collect();
    assert_eq!(roles, [Role::Rest, Role::Interference, Role::Interference, Role::Motion]);
    assert_eq!(workspace.selected(), Some(3));
    assert_eq!(workspace.calibration(), Some(0));
    assert_eq!(
        workspace.interference_captures().iter().map(|c| c.name.as_str()).collect::<Vec<_>>(),
        ["sim_rest.csv", "sim_phone.csv", "sim_clap.csv"]
    );
}

#[test]
fn captures_dropped_after_the_sample_calibrate_each_other() {
    let mut workspace = sample();
    for file in ["data_parada.txt", "data_cel.txt", "data_palmas.txt", "data_mov.txt"] {
        let Some(capture) = common::real_capture(file) else { return };
        workspace.add(capture);
    }
    let name = |i: Option<usize>| i.map(|i| workspace.captures()[i].capture.name.clone());
    assert_eq!(name(workspace.selected()).as_deref(), Some("data_mov.txt"));
    assert_eq!(name(workspace.calibration()).as_deref(), Some("data_parada.txt"));
    let study: Vec<&str> = workspace.interference_captures().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(study, ["data_parada.txt", "data_cel.txt", "data_palmas.txt"]);
}

#[test]
fn a_capture_of_another_board_dropped_on_the_sample_calibrates_itself_not_by_the_samples_rest_capture() {
    // Another board: its gyroscope's zero-rate offset is not the sample's.
    let errors = BoardErrors { gyroscope_bias: Vector3::new(30.0, -25.0, 50.0), ..BoardErrors::default() };
    let settings = SimulatorSettings { errors, ..SimulatorSettings::default() };
    let theirs = |scenario, name: &str| {
        let mut capture = simulate(scenario, 5, &settings).capture;
        capture.name = name.to_string();
        capture
    };
    let mut workspace = sample();
    assert!(workspace.captures().iter().all(|c| c.is_sample()));
    let motion = workspace.add(theirs(Scenario::Motion, "my_motion.csv"));
    assert!(!workspace.captures()[motion].is_sample());
    assert_eq!(workspace.selected(), Some(motion));
    assert_eq!(workspace.calibration(), None, "the sample's rest capture is another board's");
    // Nor are the sample's rest and interference captures this board's noise and study.
    assert!(workspace.rest_capture().is_none());
    assert!(workspace.interference_captures().is_empty());
    let ids: Vec<String> = workspace.tables().unwrap().iter().map(|t| t.id.to_string()).collect();
    assert!(!ids.iter().any(|id| id.starts_with("interference") || id.starts_with("allan")), "{ids:?}");
    assert!(!workspace.charts().iter().any(|c| matches!(c, Chart::Interference | Chart::Allan)));
    let report = attitude_lab::report::lab_report_html(&mut workspace, &[]).unwrap();
    assert!(report.contains("<td>the analysed capture itself (auto: no rest capture from its source)</td>"), "{report}");
    let bias = workspace.analysis().unwrap().corrected.gyroscope_bias.map(f64::to_degrees);
    // The bias comes from the capture's own rest at its start: its board's.
    assert_relative_eq!(bias, errors.gyroscope_bias / 14.375, epsilon = 0.05);
    let alone = {
        let mut alone = Workspace::new();
        alone.add(theirs(Scenario::Motion, "my_motion.csv"));
        alone.analysis().unwrap().corrected.gyroscope_bias
    };
    assert_eq!(workspace.analysis().unwrap().corrected.gyroscope_bias, alone);

    // Their own rest capture calibrates it; the sample's motion keeps the sample's.
    let rest = workspace.add(theirs(Scenario::Rest, "my_rest.csv"));
    assert_eq!(workspace.captures()[rest].role, Role::Rest);
    assert_eq!(workspace.calibration(), Some(rest));
    let study = |w: &Workspace| w.interference_captures().iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    assert_eq!(study(&workspace), ["my_rest.csv"]);
    workspace.select(3).unwrap();
    assert_eq!(workspace.calibration(), Some(0));
    assert_eq!(study(&workspace), ["sim_rest.csv", "sim_phone.csv", "sim_clap.csv"]);
    let BiasSource::Calibration { capture, .. } = &workspace.analysis().unwrap().corrected.bias_source else { panic!() };
    assert_eq!(capture, "sim_rest.csv");

    // A saved workspace says which captures are the sample's.
    let loaded = attitude_lab::saved::load("saved.attitudelab", attitude_lab::saved::save(&workspace).as_bytes()).unwrap();
    let samples = |w: &Workspace| w.captures().iter().map(|c| c.is_sample()).collect::<Vec<_>>();
    assert_eq!(samples(&loaded), [true, true, true, true, false, false]);
    assert_eq!(loaded.calibration(), Some(0));
    let mut loaded = loaded;
    loaded.select(motion).unwrap();
    assert_eq!(loaded.calibration(), Some(rest));
}

#[test]
fn the_users_first_capture_dropped_on_the_sample_is_analysed_whatever_its_role() {
    let mut workspace = sample();
    assert_eq!(workspace.selected(), Some(3));
    let mut rest = simulate(Scenario::Rest, 2, &SimulatorSettings::default()).capture;
    rest.name = "my_rest.csv".to_string();
    let index = workspace.add(rest.clone());
    assert_eq!(workspace.captures()[index].role, Role::Rest);
    assert_eq!(workspace.selected(), Some(index));
    assert_eq!(workspace.calibration(), None, "no other rest capture of the user's");
    // Then as before: another rest capture of theirs stays beside it, their motion is analysed.
    rest.name = "my_rest_2.csv".to_string();
    workspace.add(rest);
    assert_eq!(workspace.selected(), Some(index));
    let mut motion = simulate(Scenario::Motion, 2, &SimulatorSettings::default()).capture;
    motion.name = "my_motion.csv".to_string();
    let motion = workspace.add(motion);
    assert_eq!(workspace.selected(), Some(motion));
    assert_eq!(workspace.calibration(), Some(index + 1));
}

#[test]
fn a_saved_workspace_opened_while_the_board_streams_keeps_the_stream_and_the_recording_in_progress() {
    let mut workspace = Workspace::new();
    workspace.live_start();
    let lines: Vec<String> = (0..40).map(|i| format!("-26,-18,278,308,-8,-139,-42,39,{},33", 6 + i % 3)).collect();
    let chunk = |from: usize, to: usize| lines[from..to].iter().map(|l| format!("{l}\r\n")).collect::<String>();
    workspace.live_record(Some(30), Role::Rest).unwrap();
    assert_eq!(workspace.live_feed(chunk(0, 12).as_bytes(), 100.0).unwrap(), None);
    let saved = attitude_lab::saved::save(&sample());
    assert!(matches!(workspace.add_file("sample.attitudelab", saved.as_bytes(), ParseOptions::default()).unwrap(), Added::Workspace));
    assert_eq!(workspace.captures().len(), 4, "the workspace opened");
    let index = workspace.live_feed(chunk(12, 40).as_bytes(), 200.0).unwrap().expect("the recording went on to its 30 samples");
    let recorded = &workspace.captures()[index];
    assert_eq!((recorded.capture.name.as_str(), recorded.role), ("live_rest_1.csv", Role::Rest));
    let mut text = String::new();
    attitude_lab::capture::write_lab_format(&recorded.capture, &mut text);
    let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows, lines[..30].iter().map(String::as_str).collect::<Vec<_>>());
    assert!(workspace.live().is_some(), "still streaming");

    // A recording is never named as a capture here is (this one read back from a file).
    let mut copy = recorded.capture.clone();
    copy.name = "live_rest_2.csv".to_string();
    workspace.add(copy);
    workspace.live_record(Some(5), Role::Rest).unwrap();
    let index = workspace.live_feed(chunk(0, 6).as_bytes(), 300.0).unwrap().expect("5 samples");
    assert_eq!(workspace.captures()[index].capture.name, "live_rest_3.csv");
}

#[test]
fn real_captures_get_their_roles_from_motion_and_names() {
    let mut workspace = Workspace::new();
    for file in ["data_parada.txt", "data_cel.txt", "data_palmas.txt", "data_mov.txt"] {
        let Some(capture) = common::real_capture(file) else { return };
        workspace.add(capture);
    }
    let roles: Vec<Role> = workspace.captures().iter().map(|c| c.role).collect();
    assert_eq!(roles, [Role::Rest, Role::Interference, Role::Interference, Role::Motion]);
}

#[test]
fn removing_captures_keeps_the_choices_pointing_at_the_same_captures() {
    let mut workspace = sample();
    workspace.set_calibration(CalibrationChoice::Capture(0)).unwrap();
    workspace.remove(1).unwrap();
    assert_eq!(workspace.selected(), Some(2));
    assert_eq!(workspace.calibration(), Some(0));
    workspace.remove(0).unwrap();
    assert_eq!(workspace.calibration_choice(), CalibrationChoice::Auto);
    assert_eq!(workspace.calibration(), None, "no rest capture left");
    workspace.remove(1).unwrap();
    assert_eq!(workspace.selected(), Some(0));
    assert!(workspace.remove(5).is_err());
}

#[test]
fn refused_settings_change_nothing() {
    let mut workspace = sample();
    let before = workspace.settings().clone();
    for (name, value) in [
        ("accelerometer-map", "x,x,z"),
        ("gyroscope-scale", "0"),
        ("gyroscope-scale", "fast"),
        ("euler", "2-1-3"),
        ("preset", "best"),
        ("warp", "9"),
        ("show-kalman", "true"),
    ] {
        let error = workspace.set_setting(name, value).unwrap_err().to_string();
        assert!(!error.is_empty(), "{name}={value}");
        assert_eq!(*workspace.settings(), before, "{name}={value}");
    }
    // A value or a name of ten million characters (a link's): refused, quoted short.
    let long = "9".repeat(10_000_000);
    for (name, value) in [("view", long.as_str()), ("cursor", &long), ("gyroscope-scale", &long), ("vqf.tau_acc", &long), (&long, "1")] {
        let error = workspace.set_setting(name, value).unwrap_err().to_string();
        assert!(error.len() < 200 && error.contains("(10000000 characters)"), "{}", &error[..error.len().min(200)]);
        assert_eq!(*workspace.settings(), before);
    }
    workspace.set_setting("gyroscope-scale", "14,375").unwrap();
    workspace.set_setting("preset", "report").unwrap();
    assert_eq!(workspace.settings().preset, Preset::Report);
    // Maps apply to the current preset.
    workspace.set_setting("accelerometer-map", "x,-y,-z").unwrap();
    assert_eq!(workspace.settings().report.maps.accelerometer.to_string(), "(x, -y, -z)");
    workspace.set_setting("show-trapz", "false").unwrap();
    assert!(!workspace.shown_methods().iter().any(|m| m.key() == "trapz"));
}

#[test]
fn a_setting_change_reruns_the_analysis() {
    let mut workspace = sample();
    let before = workspace.analysis().unwrap().corrected.alignment.clone().unwrap();
    workspace.set_setting("accelerometer-map", "x,-y,z").unwrap();
    let after = workspace.analysis().unwrap().corrected.alignment.clone().unwrap();
    assert!(before.configured_is_best && !after.configured_is_best);
}

#[test]
fn every_chart_of_both_presets_draws() {
    let mut workspace = sample();
    // Sensors, each method (the report has three), comparison, the board
    // (corrected only), interference, Allan.
    let methods = attitude_lab::estimators::Method::all().len();
    for (preset, count) in [("corrected", 5 + methods), ("report", 7)] {
        workspace.set_setting("preset", preset).unwrap();
        let charts = workspace.charts();
        assert_eq!(charts.len(), count, "{preset}: {charts:?}");
        for chart in charts {
            let (svg, _) = drawn(&mut workspace, chart, (900, 600));
            assert!(svg.contains("<polyline"), "{preset} {}", chart.key());
            assert_eq!(chart.key().parse::<Chart>().unwrap(), chart);
        }
    }
}

#[test]
fn tables_cover_timing_report_metrics_alignment_and_interference() {
    let mut workspace = sample();
    let tables = workspace.tables().unwrap();
    let ids: Vec<&str> = tables.iter().map(|t| t.id).collect();
    assert_eq!(
        ids,
        [
            "timing",
            "report-triad",
            "report-quaternion",
            "report-offsets",
            "calibration",
            "alignment",
            "metrics",
            "allan",
            "allan-figures",
            "interference-channels",
            "interference-summary"
        ]
    );
    for table in &tables {
        assert!(table.rows.iter().all(|row| row.len() == table.columns.len()), "{}", table.id);
    }
    let timing = &tables[0];
    assert_eq!(timing.rows.len(), 4);
    assert_eq!(timing.rows[3][0], "sim_motion.csv");
    let table = |id: &str| tables.iter().find(|t| t.id == id).unwrap();
    // Three captures by nine channels, each cell the mean ± std of its scaled channel.
    let channels = table("interference-channels");
    assert_eq!((channels.rows.len(), channels.columns.len()), (3, 10));
    let rest = &workspace.captures()[0].capture;
    let az: Vec<f64> = rest.samples.iter().map(|s| s.accelerometer.z / 256.0).collect();
    let mean = az.iter().sum::<f64>() / az.len() as f64;
    let std = (az.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / az.len() as f64).sqrt();
    assert_eq!(channels.rows[0][0], rest.name);
    assert_eq!(channels.rows[0][3], format!("{mean:.4} ± {std:.4}"));
    // The rest capture's 1000 samples: averaging times of 1 to 256 samples.
    assert_eq!(table("allan").rows.len(), 9);
    assert!(table("allan").title.contains("sim_rest.csv"));
    // The simulated phone turns TRIAD's heading; at rest only noise moves it.
    let heading_spread = |row: usize| table("interference-summary").rows[row][6].parse::<f64>().unwrap();
    assert!(heading_spread(1) > 2.0 * heading_spread(0), "{} vs {}", heading_spread(1), heading_spread(0));
}

#[test]
fn a_broken_interference_capture_keeps_the_other_tables() {
    // The simulator's captures as the user's files, with a broken one of theirs.
    let mut workspace = Workspace::new();
    for simulated in simulate_lab(1, &SimulatorSettings::default()) {
        workspace.add(simulated.capture);
    }
    let dead = "0,0,0,308,-8,-139,-42,39,6,5\n0,0,0,308,-8,-139,-41,39,7,32\n0,0,0,308,-8,-139,-41,39,7,32\n";
    let index = workspace.add(attitude_lab::capture::parse("dead_accelerometer.csv", dead.as_bytes(), Default::default()).unwrap());
    workspace.set_role(index, Role::Interference).unwrap();
    let tables = workspace.tables().unwrap();
    let summary = tables.iter().find(|t| t.id == "interference-summary").unwrap();
    let row = summary.rows.iter().find(|r| r[0] == "dead_accelerometer.csv").unwrap();
    assert_eq!(row[5], "n/a");
    assert!(summary.note.as_ref().unwrap().contains("No heading for dead_accelerometer.csv"), "{:?}", summary.note);
    assert!(summary.rows.iter().any(|r| r[0] == "sim_clap.csv" && r[5] != "n/a"));
}

#[test]
fn results_are_named_after_the_capture_and_preset() {
    let mut workspace = sample();
    let (name, csv) = workspace.results_csv().unwrap();
    assert_eq!(name, "sim_motion_corrected_results.csv");
    let first = attitude_lab::estimators::Method::best().key();
    assert!(csv.starts_with(&format!("t_s,{first}_qw")), "{}", &csv[..40]);
    workspace.set_setting("preset", "report").unwrap();
    let (name, csv) = workspace.results_csv().unwrap();
    assert_eq!(name, "sim_motion_report_results.csv");
    assert!(csv.starts_with("t_s,triad_theta_deg"));
    assert!(Workspace::new().results_csv().is_err());
}

#[test]
fn the_results_in_parts_are_the_whole_file_for_either_preset() {
    use attitude_lab::workspace::RESULTS_PART_ROWS;
    // More rows than two parts hold, and the lab's rest capture for the report preset.
    let settings = SimulatorSettings { samples: 2 * RESULTS_PART_ROWS + 100, ..SimulatorSettings::default() };
    let mut workspace = Workspace::new();
    for simulated in simulate_lab(3, &settings) {
        workspace.add(simulated.capture);
    }
    for preset in ["corrected", "report"] {
        workspace.set_setting("preset", preset).unwrap();
        let (_, whole) = workspace.results_csv().unwrap();
        let mut parts = Vec::new();
        while let Some(part) = workspace.results_csv_part(parts.len()).unwrap() {
            parts.push(part);
        }
        assert_eq!(parts.len(), 3, "{preset}");
        assert_eq!(workspace.results_parts().unwrap(), parts.len(), "{preset}");
        assert!(String::from_utf8(parts[0].clone()).unwrap().starts_with("t_s,"), "{preset}: the header comes first");
        assert_eq!(String::from_utf8(parts.concat()).unwrap(), whole, "{preset}");
        assert_eq!(whole.lines().count(), settings.samples + 1, "{preset}");
    }
}

#[test]
fn a_saved_workspace_loads_back_to_the_same_tables_and_settings() {
    use attitude_lab::saved::{load, save};
    let mut workspace = Workspace::new();
    let lab = simulate_lab(1, &SimulatorSettings::default());
    let truth = lab[3].truth_csv();
    for simulated in lab {
        workspace.add(simulated.capture);
    }
    workspace.attach_truth(3, "sim_motion.truth.csv", truth.as_bytes()).unwrap();
    for (name, value) in [("euler", "1-2-3"), ("smoother.gyroscope_noise", "0.004"), ("show-trapz", "false"), ("live-method", "madgwick")] {
        workspace.set_setting(name, value).unwrap();
    }
    workspace.set_role(2, Role::Motion).unwrap();
    workspace.set_calibration(CalibrationChoice::Capture(0)).unwrap();
    let saved = save(&workspace);

    let mut loaded = load("lab.attitudelab", saved.as_bytes()).unwrap();
    assert_eq!(loaded.tables().unwrap(), workspace.tables().unwrap());
    assert_eq!(loaded.setting_pairs(), workspace.setting_pairs());
    assert_eq!(loaded.selected(), workspace.selected());
    let roles = |w: &Workspace| w.captures().iter().map(|c| (c.capture.name.clone(), c.role, c.truth.is_some())).collect::<Vec<_>>();
    assert_eq!(roles(&loaded), roles(&workspace));
    // Saved again and loaded again, nothing drifts: the captures are written
    // exactly as read, and so is the truth (normalised when first read, and
    // left as it is when it already is a unit quaternion).
    let again = save(&loaded);
    assert_eq!(again, saved);
    let mut twice = load("lab.attitudelab", again.as_bytes()).unwrap();
    assert_eq!(twice.tables().unwrap(), workspace.tables().unwrap());

    // A damaged file is refused whole, naming the line.
    let cut = &saved.as_bytes()[..saved.len() / 2];
    let error = load("cut.attitudelab", cut).unwrap_err().to_string();
    assert!(error.starts_with("cut.attitudelab: line "), "{error}");
    let odd = format!("{saved}frobnicate 1\n");
    let error = load("odd.attitudelab", odd.as_bytes()).unwrap_err().to_string();
    // The line as an editor counts it, the captures' lines among them.
    let last_line = saved.lines().count();
    assert!(error.contains(&format!("line {}: unknown record `frobnicate 1`", last_line + 1)), "{error}");
    // A setting line with nothing after it (a fuzzer's find: it panicked).
    let bare = format!("{saved}setting\n");
    let error = load("bare.attitudelab", bare.as_bytes()).unwrap_err().to_string();
    assert!(error.contains(&format!("line {}: expected `setting name=value`, found `setting`", last_line + 1)), "{error}");
    // A line of ten million spaces, and a setting line as long: refused,
    // the message short.
    for (line, found) in
        [(" ".repeat(10_000_000), "unknown record"), (format!("setting {}", "x".repeat(10_000_000)), "expected `setting name=value`")]
    {
        let long = format!("{saved}{line}\n");
        let error = load("long.attitudelab", long.as_bytes()).unwrap_err().to_string();
        assert!(error.contains(&format!("line {}: {found}", last_line + 1)) && error.len() < 300, "{}", &error[..error.len().min(300)]);
    }
    assert!(load("other.csv", b"1,2,3").is_err());
    // A byte count past any file's end, even past the largest number.
    let header = saved.lines().nth(1).unwrap();
    assert!(header.starts_with("capture "), "{header}");
    let (start, _) = header.rsplit_once(' ').unwrap();
    let huge = saved.replacen(header, &format!("{start} {}", usize::MAX), 1);
    let error = load("huge.attitudelab", huge.as_bytes()).unwrap_err().to_string();
    assert!(error.contains(&format!("line 2: the file ends before the {} bytes", usize::MAX)), "{error}");
}

/// The index of the first sample at or after `time_s`.
fn first_at(time: &[f64], time_s: f64) -> usize {
    time.iter().position(|&t| t >= time_s).unwrap()
}

#[test]
fn a_zoomed_time_chart_draws_every_sample_of_its_range_and_the_range_is_shared() {
    use attitude_lab::estimators::Method;
    let mut workspace = sample();
    let (start, end) = workspace.time_span().unwrap();
    assert!(start < 1.0 && end > 20.0, "{start}..{end}");
    let stamps = |w: &Workspace| w.charts().into_iter().map(|c| (c, w.chart_stamp(c))).collect::<Vec<_>>();
    let before = stamps(&workspace);
    workspace.set_setting("view", "10..12").unwrap();
    assert_eq!(workspace.view(), Some((10.0, 12.0)));
    // Time charts change their stamp; the others do not.
    for ((chart, old), (_, new)) in before.iter().zip(stamps(&workspace)) {
        assert_eq!(old != &new, chart.is_time(), "{}", chart.key());
    }

    // Every sample in the range, one more on each side, at full detail.
    let capture = workspace.captures()[3].capture.clone();
    let t = &capture.time_s;
    let (first, last) = (first_at(t, 10.0) - 1, first_at(t, 12.0));
    let panels = workspace.panels(Chart::Sensors, workspace.view()).unwrap();
    let lsb = workspace.settings().corrected.sensor.accelerometer_lsb_per_g;
    let expected: Vec<(f64, f64)> = (first..=last).map(|i| (t[i], capture.samples.at(i).accelerometer[0] / lsb)).collect();
    assert_eq!(panels[0].lines[0].points, expected);
    assert_eq!(panels[0].x_range, Some((10.0, 12.0)));

    // A method's angles come from its full series.
    let panels = workspace.panels(Chart::Comparison, workspace.view()).unwrap();
    let analysis = workspace.analysis().unwrap().corrected.clone();
    let line = panels[2].lines.iter().find(|l| l.label == Method::triad().label()).unwrap();
    let yaw: Vec<(f64, f64)> = (first..=last).map(|i| (analysis.time_s[i], angles_deg(&analysis, Method::triad(), i)[2])).collect();
    assert_eq!(line.points, yaw);

    // Drawn, each panel spans exactly the range, its lines cut at the frame.
    let (svg, frames) = drawn(&mut workspace, Chart::Sensors, (900, 600));
    assert_eq!(frames.len(), 3);
    for (i, frame) in frames.iter().enumerate() {
        assert_eq!((frame.start_s, frame.end_s), (10.0, 12.0));
        assert!(frame.left > 40 && frame.right < 900 && frame.left < frame.right, "{frame:?}");
        assert!(frame.top >= 200 * i as i32 && frame.bottom <= 200 * (i as i32 + 1), "{frame:?}");
    }
    let xs: Vec<f64> = svg
        .split("<polyline")
        .skip(1)
        .filter(|e| e.contains("stroke=\"#D62728\""))
        .flat_map(|e| {
            e.split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .split(' ')
                .filter(|p| !p.is_empty())
                .map(|p| p.split(',').next().unwrap().parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(!xs.is_empty());
    let (left, right) = (frames[0].left as f64, frames[0].right as f64);
    assert!(xs.iter().all(|&x| x >= left - 1.0 && x <= right + 1.0), "a line runs past its frame");

    // The whole capture again.
    workspace.set_setting("view", "all").unwrap();
    assert_eq!(workspace.view(), None);
    assert_eq!(stamps(&workspace), before);
}

#[test]
fn the_readout_gives_each_series_at_the_nearest_sample_with_its_unit() {
    use attitude_lab::estimators::Method;
    let mut workspace = sample();
    let capture = workspace.captures()[3].capture.clone();
    let k = first_at(&capture.time_s, 7.0);
    let time_s = capture.time_s[k] + 0.2 * (capture.time_s[k + 1] - capture.time_s[k]);
    let readings = workspace.readout(Chart::Sensors, time_s).unwrap();
    assert_eq!(readings.len(), 9);
    let model = workspace.settings().corrected.sensor;
    for (i, reading) in readings.iter().enumerate() {
        let (sensor, axis) = (i / 3, i % 3);
        let (quantity, unit, value) = match sensor {
            0 => ("accelerometer", "g", capture.samples.at(k).accelerometer[axis] / model.accelerometer_lsb_per_g),
            1 => ("magnetometer", "gauss", capture.samples.at(k).magnetometer[axis] / model.magnetometer_lsb_per_gauss),
            _ => ("gyroscope", "°/s", capture.samples.at(k).gyroscope[axis] / model.gyroscope_lsb_per_deg_s),
        };
        assert_eq!((reading.quantity.as_str(), reading.series.as_str(), reading.unit.as_str()), (quantity, ["x", "y", "z"][axis], unit));
        assert_eq!((reading.time_s, reading.value), (capture.time_s[k], value));
    }

    // The comparison reads each method's Euler angles at that sample.
    let readings = workspace.readout(Chart::Comparison, time_s).unwrap();
    let analysis = workspace.analysis().unwrap().corrected.clone();
    assert_eq!(readings.len(), 3 * Method::all().len());
    for reading in &readings {
        let method = Method::all().iter().copied().find(|m| m.label() == reading.series).unwrap();
        let axis = ["roll", "pitch", "yaw"].iter().position(|a| *a == reading.quantity).unwrap();
        assert_eq!(reading.value, angles_deg(&analysis, method, k)[axis], "{reading:?}");
        assert_eq!(reading.unit, "°");
    }
    // Before the start and after the end: the first and the last sample.
    let first = workspace.readout(Chart::Sensors, -5.0).unwrap();
    assert_eq!(first[0].time_s, capture.time_s[0]);
    let last = workspace.readout(Chart::Sensors, 1e6).unwrap();
    assert_eq!(last[0].time_s, *capture.time_s.last().unwrap());
    assert!(workspace.readout(Chart::Allan, 1.0).is_err());
    assert!(workspace.readout(Chart::Sensors, f64::NAN).is_err());
}

#[test]
fn the_range_cursor_and_board_methods_survive_settings_and_saving_but_not_another_capture() {
    use attitude_lab::saved::{load, save};
    let mut workspace = sample();
    for (name, value) in [("view", "3.5..9.25"), ("cursor", "4.5"), ("board", "madgwick,triad")] {
        workspace.set_setting(name, value).unwrap();
    }
    workspace.set_setting("euler", "1-2-3").unwrap();
    workspace.set_setting("preset", "report").unwrap();
    workspace.set_setting("preset", "corrected").unwrap();
    assert_eq!((workspace.view(), workspace.cursor()), (Some((3.5, 9.25)), Some(4.5)));
    let loaded = load("lab.attitudelab", save(&workspace).as_bytes()).unwrap();
    assert_eq!((loaded.view(), loaded.cursor()), (Some((3.5, 9.25)), Some(4.5)));
    assert_eq!(loaded.board_methods().iter().map(|m| m.key()).collect::<Vec<_>>(), ["madgwick", "triad"]);
    assert_eq!(loaded.setting_pairs(), workspace.setting_pairs());

    // Refused values name the setting and change nothing.
    for (name, value, why) in [
        ("view", "9..3", "the end must come after the start"),
        ("view", "3", "no `..`"),
        ("view", "a..b", "must be numbers"),
        ("cursor", "soon", "expected a time"),
        ("board", "triad,madgwick,vqf", "one or two methods"),
        ("board", "pie", "pie"),
    ] {
        let error = workspace.set_setting(name, value).unwrap_err().to_string();
        assert!(error.contains(name) && error.contains(why), "{name}={value}: {error}");
    }
    assert_eq!((workspace.view(), workspace.cursor()), (Some((3.5, 9.25)), Some(4.5)));

    // Another capture analysed: the range and the cursor were of the old one.
    workspace.select(0).unwrap();
    assert_eq!((workspace.view(), workspace.cursor()), (None, None));
    // So too when the analysed capture is removed; not when another one is.
    workspace.select(3).unwrap();
    workspace.set_setting("view", "1..2").unwrap();
    workspace.set_setting("cursor", "1.5").unwrap();
    workspace.remove(1).unwrap();
    assert_eq!((workspace.view(), workspace.cursor()), (Some((1.0, 2.0)), Some(1.5)));
    workspace.remove(2).unwrap();
    assert_eq!((workspace.view(), workspace.cursor()), (None, None));
}

#[test]
fn the_board_view_shows_the_chosen_methods_at_the_cursor() {
    use attitude_lab::estimators::Method;
    let mut workspace = sample();
    // The SVG backend writes each text on a line of its own.
    let draw = |workspace: &mut Workspace| drawn(workspace, Chart::Board, (900, 400)).0.replace('\n', "");
    workspace.set_setting("cursor", "8.0").unwrap();
    let svg = draw(&mut workspace);
    let analysis = workspace.analysis().unwrap().corrected.clone();
    let t = &analysis.time_s;
    let k = (0..t.len()).min_by(|&a, &b| (t[a] - 8.0).abs().total_cmp(&(t[b] - 8.0).abs())).unwrap();
    for method in [Method::best(), Method::triad()] {
        let [roll, ..] = angles_deg(&analysis, method, k);
        assert!(svg.contains(&format!(">{}</text>", method.label())), "{}", method.label());
        assert!(svg.contains(&format!("t = {:.2} s: roll {roll:.1}°", t[k])), "{svg}");
    }
    // The reference axes and the body axes, and the board's faces.
    for label in ["x₀", "y₀", "z₀", ">x<", ">y<", ">z<"] {
        assert!(svg.contains(label), "{label}");
    }
    assert!(svg.matches("<polygon").count() >= 8);
    workspace.set_setting("board", "madgwick").unwrap();
    let one = draw(&mut workspace);
    let madgwick: Method = "madgwick".parse().unwrap();
    assert!(one.contains(&format!(">{}</text>", madgwick.label())));
    assert!(!one.contains(&format!(">{}</text>", Method::triad().label())));
}

#[test]
fn an_analysis_too_big_for_the_memory_allowed_is_refused_before_it_starts_and_nothing_is_lost() {
    let mut workspace = sample();
    let rows = workspace.captures()[3].capture.len();
    // The capture's analysis and its calibration capture's series (sim_rest.csv).
    let rest = attitude_lab::analysis::estimated_calibration_bytes(workspace.captures()[0].capture.len());
    let needed = attitude_lab::analysis::estimated_bytes(rows, workspace.settings()) + rest;
    workspace.set_memory_budget(Some(needed as usize - 1));
    let error = workspace.analysis().unwrap_err().to_string();
    assert!(error.contains(&format!("sim_motion.csv has {rows} samples")), "{error}");
    assert!(error.contains(&format!("MB of them for the calibration capture sim_rest.csv, of {} samples)", 1000)), "{error}");
    // The parts it suggests are the longest the budget allows.
    let parts: usize = error.rsplit_once("in parts of at most ").unwrap().1.strip_suffix(" samples").unwrap().parse().unwrap();
    let estimate = |rows| attitude_lab::analysis::estimated_bytes(rows, workspace.settings()) + rest;
    assert!(estimate(parts) < needed && estimate(parts + 1) >= needed, "{parts}: {error}");
    // A budget the calibration capture alone passes: a shorter one is the way.
    workspace.set_memory_budget(Some(rest as usize - 1));
    let error = workspace.analysis().unwrap_err().to_string();
    assert!(error.ends_with("or with a shorter rest capture as its calibration"), "{error}");
    assert!(error.contains(&format!("(`{}`, with", workspace.results_command().unwrap())), "{error}");
    assert!(error.contains("attitude-lab analyze sim_motion.csv --calibration sim_rest.csv"), "{error}");
    // The captures stay, their sensors still draw, and the workspace saves whole.
    let (svg, _) = drawn(&mut workspace, Chart::Sensors, (600, 400));
    assert!(svg.contains("<polyline"));
    assert_eq!(attitude_lab::saved::load("w.attitudelab", attitude_lab::saved::save(&workspace).as_bytes()).unwrap().captures().len(), 4);
    // The budget stays when a saved workspace replaces the workspace (the
    // page moves its workspace into a fresh worker so).
    workspace.set_memory_budget(Some(needed as usize - 1));
    let saved = attitude_lab::saved::save(&workspace);
    assert_eq!(workspace.add_file("w.attitudelab", saved.as_bytes(), ParseOptions::default()).unwrap(), Added::Workspace);
    assert!(workspace.analysis().unwrap_err().to_string().contains("more than the"), "the budget was lost");
    // Enough memory: it runs.
    workspace.set_memory_budget(Some(needed as usize));
    assert!(workspace.analysis().is_ok());
    // The estimate follows the methods run: fewer methods, less memory.
    let mut fewer = workspace.settings().clone();
    fewer.corrected.only = vec!["triad".parse().unwrap()];
    fewer.run_report = false;
    assert!(attitude_lab::analysis::estimated_bytes(rows, &fewer) < needed / 2);
}

#[test]
fn display_settings_say_so_and_recompute_nothing() {
    use attitude_lab::workspace::Effect;
    let mut workspace = sample();
    workspace.analysis().unwrap();
    let stamps = |w: &Workspace| w.charts().into_iter().map(|c| (c.key(), w.chart_stamp(c))).collect::<Vec<_>>();
    let before = stamps(&workspace);
    for (name, value) in [("show-trapz", "false"), ("view", "2..4"), ("cursor", "3"), ("board", "vqf"), ("live-method", "madgwick")] {
        assert_eq!(workspace.set_setting(name, value).unwrap(), Effect::Display, "{name}");
    }
    // Only the charts that show those changed their stamps.
    for ((key, old), (_, new)) in before.iter().zip(stamps(&workspace)) {
        let chart: Chart = key.parse().unwrap();
        let shows_them = chart.is_time() || chart == Chart::Board || chart == Chart::Comparison;
        assert_eq!(old != &new, shows_them, "{key}");
    }
    // Another Euler sequence: the charts that show the corrected preset's
    // angles change; the others keep their stamps, and do draw the same.
    let svg = |w: &mut Workspace, chart: Chart| drawn(w, chart, (800, 600)).0;
    let displayed = stamps(&workspace);
    let unchanged = [Chart::Sensors, Chart::Interference, Chart::Allan];
    let drawn: Vec<String> = unchanged.iter().map(|&chart| svg(&mut workspace, chart)).collect();
    assert_eq!(workspace.set_setting("euler", "1-2-3").unwrap(), Effect::Angles);
    for ((key, old), (_, new)) in displayed.iter().zip(stamps(&workspace)) {
        let chart: Chart = key.parse().unwrap();
        assert_eq!(old != &new, !unchanged.contains(&chart), "{key}");
    }
    for (&chart, before) in unchanged.iter().zip(&drawn) {
        assert_eq!(&svg(&mut workspace, chart), before, "{chart:?}");
    }
}

#[test]
fn the_report_presets_charts_zoom_too() {
    use attitude_lab::plot::ReportMethod;
    let mut workspace = sample();
    workspace.set_setting("preset", "report").unwrap();
    workspace.set_setting("view", "5..6").unwrap();
    for chart in [Chart::ReportMethod(ReportMethod::Triad), Chart::ReportMethod(ReportMethod::Quaternion), Chart::Comparison] {
        let panels = workspace.panels(chart, workspace.view()).unwrap();
        for panel in &panels {
            assert_eq!(panel.x_range, Some((5.0, 6.0)));
            for line in &panel.lines {
                // About 30 samples a second: the second's samples and one on each side.
                assert!((30..=34).contains(&line.points.len()), "{}: {} points", line.label, line.points.len());
                assert!(line.points.iter().all(|p| p.0 > 4.9 && p.0 < 6.1), "{}", line.label);
            }
        }
        assert!(!workspace.readout(chart, 5.5).unwrap().is_empty());
    }
}

#[test]
fn a_new_euler_sequence_reads_the_same_attitudes_again_and_equals_a_fresh_analysis() {
    for sequence in ["1-2-3", "3-2-1"] {
        let mut changed = sample();
        let first_sequence = if sequence == "1-2-3" { "3-2-1" } else { "1-2-3" };
        changed.set_setting("euler", first_sequence).unwrap();
        let attitudes = changed.analysis().unwrap().corrected.methods[0].attitudes.clone();
        let stamp = changed.chart_stamp(Chart::Comparison);
        changed.set_setting("euler", sequence).unwrap();
        assert_ne!(changed.chart_stamp(Chart::Comparison), stamp, "the charts must be drawn again");
        // The attitudes were not computed again: the very same series.
        assert!(attitudes.shares(&changed.analysis().unwrap().corrected.methods[0].attitudes));
        let mut fresh = sample();
        fresh.set_setting("euler", sequence).unwrap();
        // Everything a fresh analysis holds, to the bit, and every table; the
        // changed one keeps its reading in the sequence it came from beside.
        let in_sequence = |analysis: &attitude_lab::analysis::Analysis| {
            let mut analysis = analysis.clone();
            for result in &mut analysis.corrected.methods {
                result.other_reading = None;
            }
            analysis.corrected.other_comparisons = None;
            analysis
        };
        let first = changed.analysis().unwrap().clone();
        assert!(first.corrected.methods.iter().all(|m| m.other_reading.is_some()) && first.corrected.other_comparisons.is_some());
        assert_eq!(in_sequence(&first), in_sequence(fresh.analysis().unwrap()));
        assert_eq!(changed.tables().unwrap(), fresh.tables().unwrap());
        // Back to the first sequence: what it read then, and its tables.
        let mut before = sample();
        before.set_setting("euler", first_sequence).unwrap();
        changed.set_setting("euler", first_sequence).unwrap();
        assert_eq!(in_sequence(changed.analysis().unwrap()), in_sequence(before.analysis().unwrap()));
        assert_eq!(changed.tables().unwrap(), before.tables().unwrap());
    }
}

#[test]
fn the_other_euler_sequence_read_ahead_is_what_a_switch_would_read() {
    for sequence in ["1-2-3", "3-2-1"] {
        let first_sequence = if sequence == "1-2-3" { "3-2-1" } else { "1-2-3" };
        let mut switched = sample();
        switched.set_setting("euler", first_sequence).unwrap();
        switched.analysis().unwrap();
        switched.set_setting("euler", sequence).unwrap();
        let expected = switched.analysis().unwrap().clone();

        let mut ahead = sample();
        ahead.set_setting("euler", first_sequence).unwrap();
        let before = ahead.analysis().unwrap().clone();
        // One step for the reference's angles, then one per method read (a
        // twin shares its method's reading), then nothing more to read.
        let distinct = before.corrected.methods.iter().filter(|m| m.method.info().same_as.is_none()).count();
        let mut steps = 0;
        while ahead.read_ahead() {
            steps += 1;
            assert!(steps <= distinct + 1, "read ahead without end");
        }
        assert_eq!(steps, distinct);
        assert!(!ahead.read_ahead());
        // Reading ahead changes nothing the page shows now.
        let now = ahead.analysis().unwrap().clone();
        assert_eq!(now.corrected.comparisons, before.corrected.comparisons);
        assert!(now.corrected.methods.iter().zip(&before.corrected.methods).all(|(a, b)| a.reading == b.reading));

        // The switch then reads nothing, and gives what reading would have.
        ahead.set_setting("euler", sequence).unwrap();
        let mut heard = Vec::new();
        let after = ahead.analysis_with_progress(&mut |stage, _| heard.push(stage.to_string())).unwrap().clone();
        assert!(heard.is_empty(), "{heard:?}");
        assert_eq!(after, expected);
        assert_eq!(ahead.tables().unwrap(), switched.tables().unwrap());
    }
}

#[test]
fn a_chart_drawn_ahead_is_what_the_switch_draws_and_the_workspace_is_left_as_it_was() {
    let svg = |w: &mut Workspace, chart: Chart| drawn(w, chart, (800, 600));
    let ahead = |w: &mut Workspace, chart: Chart| {
        let mut svg = String::new();
        let drawn = {
            let area = SVGBackend::with_string(&mut svg, (800, 600)).into_drawing_area();
            w.draw_ahead(chart, &area, &ChartStyle::default()).unwrap()
        };
        drawn.map(|(stamp, frames)| (stamp, svg, frames))
    };
    let mut workspace = sample();
    workspace.set_setting("cursor", "3").unwrap();
    workspace.set_setting("view", "1..5").unwrap();
    workspace.analysis().unwrap();
    let angles = [Chart::Method("vqf".parse().unwrap()), Chart::Method("trapz".parse().unwrap()), Chart::Comparison, Chart::Board];
    // Not before the other sequence is read, nor for a chart without angles.
    assert!(workspace.stamp_ahead(Chart::Comparison).is_none() && ahead(&mut workspace, Chart::Comparison).is_none());
    while workspace.read_ahead() {}
    for chart in [Chart::Sensors, Chart::Interference] {
        assert!(workspace.stamp_ahead(chart).is_none() && ahead(&mut workspace, chart).is_none(), "{chart:?}");
    }
    for sequence in ["1-2-3", "3-2-1"] {
        let stamps: Vec<String> = angles.iter().map(|&chart| workspace.chart_stamp(chart)).collect();
        let now: Vec<_> = angles.iter().map(|&chart| svg(&mut workspace, chart)).collect();
        let drawn: Vec<_> = angles.iter().map(|&chart| ahead(&mut workspace, chart).expect("drawn ahead")).collect();
        // Left as it was: the same stamps and charts, and no reading to do.
        for (k, &chart) in angles.iter().enumerate() {
            // Its stamp known without drawing it.
            assert_eq!(workspace.stamp_ahead(chart).as_ref(), Some(&drawn[k].0), "{chart:?}");
            assert_eq!(workspace.chart_stamp(chart), stamps[k], "{chart:?}");
            assert_eq!(svg(&mut workspace, chart), now[k], "{chart:?}");
            // (The trapezoid's own angles are in no sequence: only its shading could change.)
            if k != 1 {
                assert_ne!(drawn[k].1, now[k].0, "{chart:?}: drawn ahead as it is now");
            }
        }
        assert!(!workspace.read_ahead());
        // The switch reads nothing, and shows what was drawn ahead, by stamp.
        workspace.set_setting("euler", sequence).unwrap();
        let mut heard = Vec::new();
        workspace.analysis_with_progress(&mut |stage, _| heard.push(stage.to_string())).unwrap();
        assert!(heard.is_empty(), "{heard:?}");
        for (&chart, (stamp, drawn_svg, frames)) in angles.iter().zip(&drawn) {
            assert_eq!(&workspace.chart_stamp(chart), stamp, "{chart:?}");
            assert_eq!(&svg(&mut workspace, chart), &(drawn_svg.clone(), frames.clone()), "{chart:?}");
        }
    }
    // A fresh analysis in that sequence draws the same.
    let mut fresh = sample();
    for (name, value) in [("cursor", "3"), ("view", "1..5"), ("euler", "3-2-1")] {
        fresh.set_setting(name, value).unwrap();
    }
    for &chart in &angles {
        assert_eq!(svg(&mut fresh, chart), svg(&mut workspace, chart), "{chart:?}");
    }
}

#[test]
fn reading_ahead_stops_at_any_change_and_waits_for_an_analysis() {
    let mut workspace = sample();
    assert!(!workspace.read_ahead(), "nothing analysed yet");
    workspace.analysis().unwrap();
    assert!(workspace.read_ahead() && workspace.read_ahead());
    // A change forgets what was read ahead with the analysis.
    workspace.set_setting("smoother.gyroscope_noise", "0.008").unwrap();
    assert!(!workspace.read_ahead());
    let fresh = workspace.analysis().unwrap().clone();
    assert!(fresh.corrected.other_comparisons.is_none());
    while workspace.read_ahead() {}
    assert!(workspace.analysis().unwrap().corrected.other_comparisons.is_some());
}

/// Adds `bytes` as `name` in chunks of `size` bytes, or says why not.
fn add_in_chunks(workspace: &mut Workspace, name: &str, bytes: &[u8], size: usize) -> attitude_lab::error::Result<Added> {
    let mut file = IncomingFile::new(name, ParseOptions::default(), bytes.len() as u64);
    bytes.chunks(size).try_for_each(|chunk| file.feed(chunk))?;
    workspace.add_incoming(file)
}

#[test]
fn a_file_added_in_chunks_is_what_it_is_added_whole() {
    use attitude_lab::saved::save;
    let lab = simulate_lab(1, &SimulatorSettings::default());
    let truth = lab[3].truth_csv();
    let motion = lab[3].lab_format();
    assert!(motion.len() > 20_000 && truth.len() > 20_000, "{} and {} bytes", motion.len(), truth.len());
    let mut broken = motion.clone();
    let at = broken.len() * 2 / 3;
    broken.insert_str(at + broken[at..].find('\n').unwrap() + 1, "1,2,3\n");
    let saved = save(&sample());
    let files: [(&str, &[u8]); 5] = [
        ("lab.attitudelab", saved.as_bytes()),
        ("sim_motion.csv", motion.as_bytes()),
        ("sim_motion.truth.csv", truth.as_bytes()),
        ("broken.csv", broken.as_bytes()),
        ("short.csv", b"1,2,3,4,5,6,7,8,9,5\n"),
    ];
    for size in [1000, 65_536, usize::MAX] {
        let (mut whole, mut chunked) = (Workspace::new(), Workspace::new());
        for (name, bytes) in files {
            let expected = whole.add_file(name, bytes, ParseOptions::default());
            assert_eq!(add_in_chunks(&mut chunked, name, bytes, size), expected, "{name} in chunks of {size} bytes");
        }
        let state = |w: &Workspace| w.captures().iter().map(|c| (c.capture.clone(), c.role, c.truth.clone())).collect::<Vec<_>>();
        assert_eq!(state(&chunked), state(&whole));
        assert!(whole.captures().iter().any(|c| c.truth.is_some()) && whole.captures().len() == 6);
    }
}

#[test]
fn a_long_capture_is_written_into_room_made_once() {
    use attitude_lab::capture::{lab_format_bytes, to_lab_format};
    use attitude_lab::simulate::{simulate, Scenario};
    // A string that doubles when full holds its old and new room at once: a
    // page saving thirty million rows ran out of memory that way.
    let settings = SimulatorSettings { samples: 50_000, ..Default::default() };
    let simulated = simulate(Scenario::Motion, 2, &settings);
    let text = to_lab_format(&simulated.capture);
    assert_eq!(text.capacity() as u64, lab_format_bytes(&simulated.capture), "reserved once, never grown");
    assert!(
        text.len() * 9 / 8 + 1024 >= text.capacity() && text.len() * 16 / 17 < text.capacity(),
        "{} in {}",
        text.len(),
        text.capacity()
    );
    // Timestamps that gain digits as they go (a day's log): measured over
    // the whole capture, not its start (five million rows of such a log
    // outgrew the room made from their first rows).
    let stamps: String = (0..60_000u64).map(|k| format!("1,-2,250,30,-40,50,-6,7,8,{}\n", k * k * 20)).collect();
    let stamped = attitude_lab::capture::parse("day.csv", stamps.as_bytes(), ParseOptions::default()).unwrap();
    let text = to_lab_format(&stamped);
    assert_eq!(text, stamps);
    assert_eq!(text.capacity() as u64, lab_format_bytes(&stamped), "reserved once, never grown");
    let mut workspace = sample();
    let index = workspace.add(simulated.capture.clone());
    workspace.attach_truth(index, "long.truth.csv", simulated.truth_csv().as_bytes()).unwrap();
    workspace.add(stamped);
    let saved = attitude_lab::saved::save(&workspace);
    assert!(saved.capacity() < saved.len() * 6 / 5, "{} bytes in {}", saved.len(), saved.capacity());
    assert_eq!(attitude_lab::saved::save(&attitude_lab::saved::load("w.attitudelab", saved.as_bytes()).unwrap()), saved);
}

#[test]
fn a_file_too_big_for_its_memory_limit_is_refused_as_it_comes_and_nothing_of_it_is_added() {
    let lab = simulate_lab(1, &SimulatorSettings::default());
    let (motion, truth) = (lab[3].lab_format(), lab[3].truth_csv());
    let mut workspace = Workspace::new();
    workspace.add_file("sim_motion.csv", motion.as_bytes(), ParseOptions::default()).unwrap();
    let before = attitude_lab::saved::save(&workspace);
    // A truth file is kept whole until it is added: refused past the limit.
    let mut file = IncomingFile::new("sim_motion.truth.csv", ParseOptions::default(), truth.len() as u64).with_memory_limit(10_000);
    let error = truth.as_bytes().chunks(4096).find_map(|chunk| file.feed(chunk).err()).expect("refused").to_string();
    let start =
        "sim_motion.truth.csv: kept whole to be read at its end, its first 12288 bytes take as much memory, more than the 10000 bytes";
    assert!(error.starts_with(start), "{error}");
    assert!(error.ends_with("`attitude-lab evaluate CAPTURE --truth sim_motion.truth.csv`"), "{error}");
    // A capture, by the room its samples would take: at its first chunk.
    let capture = workspace.captures()[0].capture.clone();
    let mut file = IncomingFile::new("again.csv", ParseOptions::default(), motion.len() as u64).with_memory_limit(capture.held_bytes() / 2);
    let error = file.feed(&motion.as_bytes()[..8192]).unwrap_err().to_string();
    assert!(error.starts_with("again.csv: its ") && error.contains(" bytes hold about 10"), "{error}");
    assert!(error.ends_with("`attitude-lab analyze again.csv`"), "{error}");
    // With room, the same capture as added whole.
    let mut file = IncomingFile::new("again.csv", ParseOptions::default(), motion.len() as u64).with_memory_limit(capture.held_bytes() * 2);
    file.feed(motion.as_bytes()).unwrap();
    workspace.add_incoming(file).unwrap();
    assert_eq!(workspace.captures()[1].capture.samples, capture.samples);
    assert!(before.len() < attitude_lab::saved::save(&workspace).len());
}

#[test]
fn every_time_chart_of_a_long_capture_draws_its_series_reduced_in_its_units() {
    use attitude_lab::attitude::EulerSequence;
    use attitude_lab::plot::{reduce_with, BlockExtremes, LINE_POINTS};
    use attitude_lab::simulate::{simulate, Scenario};
    // Long enough that the whole capture and the zoomed part are reduced by
    // blocks of samples, which the workspace keeps per capture and method.
    let settings = SimulatorSettings { samples: 150_000, ..Default::default() };
    let text = simulate(Scenario::Motion, 5, &settings).lab_format();
    let mut workspace = Workspace::new();
    let Added::Capture(index) = workspace.add_file("long.csv", text.as_bytes(), ParseOptions::default()).unwrap() else {
        panic!("not a capture")
    };
    workspace.select(index).unwrap();
    let capture = workspace.captures()[index].capture.clone();
    let t = capture.time_s.clone();
    // A series reduced by its own blocks, as the reduction's tests hold it to reading every sample.
    let reduced = |range: Option<(f64, f64)>, value: &dyn Fn(usize) -> f64| {
        let indices = attitude_lab::plot::indices_in(t.len(), |i| t[i], range);
        let own = BlockExtremes::new(t.len(), value);
        reduce_with(indices, &|i| t[i], &|i| value(i), &own, LINE_POINTS)
    };
    let model = workspace.settings().corrected.sensor;
    let per_unit = [model.accelerometer_lsb_per_g, model.magnetometer_lsb_per_gauss, model.gyroscope_lsb_per_deg_s];
    for (name, sequence) in [("3-2-1", EulerSequence::ZyxYawPitchRoll), ("1-2-3", EulerSequence::XyzRollPitchYaw)] {
        workspace.set_setting("euler", name).unwrap();
        assert_eq!(workspace.settings().corrected.euler_sequence, sequence);
        for range in [None, Some((t[10_000], t[140_000]))] {
            let panels = workspace.panels(Chart::Sensors, range).unwrap();
            for channel in 0..9 {
                let scaled = |i: usize| capture.samples.at(i).channels()[channel] / per_unit[channel / 3];
                assert_eq!(panels[channel / 3].lines[channel % 3].points, reduced(range, &scaled), "sensor channel {channel}");
            }
            let analysis = workspace.analysis().unwrap().corrected.clone();
            for &method in attitude_lab::estimators::Method::all() {
                let panels = workspace.panels(Chart::Method(method), range).unwrap();
                let result = analysis.method(method);
                for axis in 0..3 {
                    let angle = |i: usize| result.angles(i, sequence).map_or(f64::NAN, |a| a.degrees()[axis]);
                    assert_eq!(panels[0].lines[axis].points, reduced(range, &angle), "{} axis {axis}, {sequence}", method.key());
                }
            }
        }
    }
}

#[test]
fn a_truth_that_would_pass_the_memory_limit_is_refused_before_it_is_read_and_one_row_too_many_at_its_line() {
    let mut workspace = Workspace::new();
    let lab = simulate_lab(1, &SimulatorSettings::default());
    let truth = lab[3].truth_csv();
    for simulated in lab {
        workspace.add(simulated.capture);
    }
    let rows = workspace.captures()[3].capture.len();
    let needed = rows * attitude_lab::truth::TRUTH_BYTES_A_ROW + truth.len();
    let error = workspace.attach_truth_within(3, "sim_motion.truth.csv", truth.as_bytes(), Some(needed - 1)).unwrap_err().to_string();
    assert!(
        error.starts_with(&format!("sim_motion.truth.csv: a truth for {rows} rows, read from 0 MB, would take about 0 MB, more than the")),
        "{error}"
    );
    assert!(error.contains("attitude-lab evaluate CAPTURE --truth sim_motion.truth.csv"), "{error}");
    assert!(workspace.captures()[3].truth.is_none());
    workspace.attach_truth_within(3, "sim_motion.truth.csv", truth.as_bytes(), Some(needed)).unwrap();
    assert_eq!(workspace.captures()[3].truth.as_ref().unwrap().attitudes.len(), rows);
    // A row past the capture's: refused at its line, the truth attached before kept.
    let longer = format!("{truth}{}", truth.lines().last().unwrap());
    let error = workspace.attach_truth(3, "more.truth.csv", longer.as_bytes()).unwrap_err().to_string();
    assert!(error.starts_with(&format!("more.truth.csv: line {}: a truth row past the capture's {rows} rows", rows + 2)), "{error}");
    assert_eq!(workspace.captures()[3].truth.as_ref().unwrap().name, "sim_motion.truth.csv");
}

#[test]
fn a_methods_error_against_the_truth_is_not_redrawn_for_other_methods_shown_or_another_sequence() {
    use attitude_lab::estimators::Method;
    let mut workspace = Workspace::new();
    let lab = simulate_lab(1, &SimulatorSettings::default());
    let truth = lab[3].truth_csv();
    for simulated in lab {
        workspace.add(simulated.capture);
    }
    workspace.select(3).unwrap();
    workspace.attach_truth(3, "sim_motion.truth.csv", truth.as_bytes()).unwrap();
    workspace.analysis().unwrap();
    let truth_charts = |w: &Workspace| w.charts().into_iter().filter(|c| matches!(c, Chart::TruthErrors(_))).collect::<Vec<_>>();
    let stamps = |w: &Workspace| truth_charts(w).into_iter().map(|c| (c, w.chart_stamp(c))).collect::<Vec<_>>();
    let svg = |w: &mut Workspace, chart: Chart| drawn(w, chart, (800, 400)).0;
    let before = stamps(&workspace);
    assert_eq!(before.len(), Method::all().len());
    let vqf = Chart::TruthErrors(Method::from_key("vqf").unwrap());
    let drawn = svg(&mut workspace, vqf);
    // Hiding another method removes its chart and leaves the others as they were.
    workspace.set_setting("show-madgwick", "false").unwrap();
    let hidden = stamps(&workspace);
    assert_eq!(hidden.len(), before.len() - 1);
    assert!(hidden.iter().all(|kept| before.contains(kept)), "{hidden:?}");
    // Another Euler sequence: the same rotation errors, the same drawing.
    workspace.set_setting("euler", "1-2-3").unwrap();
    assert_eq!(stamps(&workspace), hidden);
    assert_eq!(svg(&mut workspace, vqf), drawn);
    // A zoom, or a method's setting, draws them anew.
    workspace.set_setting("view", "5..10").unwrap();
    assert!(stamps(&workspace).iter().all(|stamp| !hidden.contains(stamp)));
    let zoomed = stamps(&workspace);
    workspace.set_setting("vqf.tau_accelerometer_s", "30").unwrap();
    assert!(stamps(&workspace).iter().all(|stamp| !zoomed.contains(stamp)));
}

#[test]
fn a_workspace_takes_a_thousand_captures_from_files_and_refuses_more_by_name() {
    use attitude_lab::saved::{load, save};
    use attitude_lab::workspace::MAX_CAPTURES;
    let row = b"-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,32\n";
    let mut workspace = Workspace::new();
    for i in 0..MAX_CAPTURES {
        workspace.add_file(&format!("c{i}.csv"), row, ParseOptions::default()).unwrap();
    }
    let error = workspace.add_file("one_more.csv", row, ParseOptions::default()).unwrap_err().to_string();
    assert_eq!(
        error,
        format!("one_more.csv: not added: the workspace holds {MAX_CAPTURES} captures, as many as it may; remove some first")
    );
    assert_eq!(workspace.captures().len(), MAX_CAPTURES);
    // Saved and loaded, the thousand come back; a saved workspace of one more is refused at its line.
    let saved = save(&workspace);
    assert_eq!(load("many.attitudelab", saved.as_bytes()).unwrap().captures().len(), MAX_CAPTURES);
    let record = format!("capture motion 12 {}\none_more.csv{}", row.len(), String::from_utf8_lossy(row));
    let more = saved.replacen("\ncapture ", &format!("\n{record}capture "), 1);
    let error = load("more.attitudelab", more.as_bytes()).unwrap_err().to_string();
    assert!(error.contains("not added: the workspace holds 1000 captures"), "{error}");
    assert!(error.starts_with("more.attitudelab: line "), "{error}");
}
