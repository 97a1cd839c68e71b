//! The `attitude-lab` binary as a user runs it.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(arguments: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_attitude-lab")).args(arguments).output().expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A scratch folder of its own for one test, removed when the test is done
/// with it (kept when the test fails, to look at).
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("attitude-lab-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

/// A scratch folder holding the simulator's four captures.
fn simulated(name: &str) -> Scratch {
    let dir = scratch(name);
    assert!(run(&["simulate", "--out", dir.to_str().unwrap()]).status.success());
    dir
}

#[test]
fn simulate_writes_the_four_captures_and_their_truth() {
    let dir = scratch("simulate");
    let output = run(&["simulate", "--out", dir.to_str().unwrap(), "--seed", "3"]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    for key in ["rest", "phone", "clap", "motion"] {
        let capture = std::fs::read_to_string(dir.join(format!("sim_{key}.csv"))).unwrap();
        assert_eq!(capture.lines().count(), 1000);
        let truth = std::fs::read_to_string(dir.join(format!("sim_{key}_truth.csv"))).unwrap();
        assert!(truth.starts_with("t_s,qw,qx,qy,qz,roll_deg,pitch_deg,yaw_deg\n"));
    }
    // The same seed writes the same bytes.
    let again = scratch("simulate-again");
    assert!(run(&["simulate", "--out", again.to_str().unwrap(), "--seed", "3"]).status.success());
    assert_eq!(std::fs::read(dir.join("sim_motion.csv")).unwrap(), std::fs::read(again.join("sim_motion.csv")).unwrap());
    // Again into the same folder: the same files, nothing lost.
    assert!(run(&["simulate", "--out", dir.to_str().unwrap(), "--seed", "3"]).status.success());
    // Another seed would replace them: refused, nothing written.
    let before: Vec<Vec<u8>> = ["sim_rest.csv", "sim_motion_truth.csv"].iter().map(|name| std::fs::read(dir.join(name)).unwrap()).collect();
    let output = run(&["simulate", "--out", dir.to_str().unwrap(), "--seed", "4"]);
    assert_eq!(output.status.code(), Some(1));
    let error = text(&output.stderr);
    assert!(
        error.contains(dir.to_str().unwrap())
            && error.contains("already holds sim_rest.csv, sim_rest_truth.csv")
            && error.contains("nothing was written"),
        "{error}"
    );
    assert!(output.stdout.is_empty(), "{}", text(&output.stdout));
    let after: Vec<Vec<u8>> = ["sim_rest.csv", "sim_motion_truth.csv"].iter().map(|name| std::fs::read(dir.join(name)).unwrap()).collect();
    assert_eq!(before, after);
    // A user's own file of that name is never written over, and the others are not written either.
    let mine = scratch("simulate-mine");
    std::fs::write(mine.join("sim_clap.csv"), "my own capture\n").unwrap();
    let output = run(&["simulate", "--out", mine.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output.stderr).contains("already holds sim_clap.csv with other contents"), "{}", text(&output.stderr));
    assert_eq!(std::fs::read_to_string(mine.join("sim_clap.csv")).unwrap(), "my own capture\n");
    assert_eq!(std::fs::read_dir(&*mine).unwrap().count(), 1);
}

#[test]
fn analyze_prints_both_presets_and_writes_the_chosen_results() {
    let dir = simulated("analyze");
    let motion = dir.join("sim_motion.csv");
    let rest = dir.join("sim_rest.csv");
    let report_out = dir.join("report.csv");
    let output = run(&[
        "analyze",
        motion.to_str().unwrap(),
        "--calibration",
        rest.to_str().unwrap(),
        "--preset",
        "report",
        "--out",
        report_out.to_str().unwrap(),
    ]);
    let stdout = text(&output.stdout);
    assert!(output.status.success(), "{}", text(&output.stderr));
    for expected in ["Timing diagnostics", "sim_motion.csv", "Table 4.1", "Table 4.2", "The axis maps agree", "gyroscope bias (°/s)"] {
        assert!(stdout.contains(expected), "missing `{expected}` in\n{stdout}");
    }
    let results = std::fs::read_to_string(&report_out).unwrap();
    let mut lines = results.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t_s,triad_theta_deg,triad_phi_deg,triad_psi_deg,trapz_theta_deg,trapz_phi_deg,trapz_psi_deg,quat_q1,quat_q2,quat_q3,quat_q4"
    );
    assert_eq!(lines.count(), 1000);

    let corrected_out = dir.join("corrected.csv");
    let output = run(&["analyze", motion.to_str().unwrap(), "--out", corrected_out.to_str().unwrap()]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let results = std::fs::read_to_string(&corrected_out).unwrap();
    let header: Vec<&str> = results.lines().next().unwrap().split(',').collect();
    let methods = attitude_lab::estimators::Method::all();
    assert_eq!(header.len(), 1 + methods.len() * 7);
    assert_eq!(header[0], "t_s");
    for method in methods.iter().map(|m| m.key()) {
        for suffix in ["qw", "qx", "qy", "qz", "roll_deg", "pitch_deg", "yaw_deg"] {
            assert!(header.contains(&format!("{method}_{suffix}").as_str()), "{method}_{suffix}");
        }
    }
    // Each row's quaternions are unit length.
    for line in results.lines().skip(1).take(50) {
        let values: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        for m in 0..methods.len() {
            let q = &values[1 + 7 * m..5 + 7 * m];
            let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-9, "{line}");
        }
    }
}

#[test]
fn analyze_prints_the_report_tables_on_the_real_captures() {
    let dir = common::real_data_dir();
    if !dir.exists() {
        eprintln!("SKIPPED: {} is absent", dir.display());
        return;
    }
    let output =
        run(&["analyze", dir.join("data_mov.txt").to_str().unwrap(), "--calibration", dir.join("data_parada.txt").to_str().unwrap()]);
    let stdout = text(&output.stdout);
    assert!(output.status.success(), "{}", text(&output.stderr));
    // The lab report's values, calibrated on data_parada.txt: 2.38202 / 5.06805 / 3.49655 and 7.31751 / 2.39856 / 1.53.
    for value in ["2.382019", "5.068051", "3.496546", "7.317512", "2.398556", "1.530001"] {
        assert!(stdout.contains(value), "missing {value} in\n{stdout}");
    }
    assert!(stdout.contains("The axis maps agree with the gyroscope"), "{stdout}");
    assert!(stdout.contains("Errors against Smoother (offline)"), "{stdout}");
}

#[test]
fn bad_input_names_file_line_and_field_without_panicking() {
    let dir = scratch("bad");
    let bad = dir.join("broken.csv");
    std::fs::write(&bad, "1,2,3,4,5,6,7,8,9,33\n1,2,3,4,five,6,7,8,9,33\n").unwrap();
    let output = run(&["analyze", bad.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(stderr.contains("broken.csv: line 2, column 5 (my): expected a number, found `five`"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");

    let missing = run(&["analyze", dir.join("nope.csv").to_str().unwrap()]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(text(&missing.stderr).contains("nope.csv"), "{}", text(&missing.stderr));
}

#[test]
fn bad_usage_exits_2_with_the_usage() {
    for arguments in [
        vec!["frobnicate"],
        vec!["analyze"],
        vec!["analyze", "a.csv", "--preset", "best"],
        vec!["analyze", "a.csv", "--accelerometer-map", "x,x,z"],
        vec!["analyze", "a.csv", "--bogus", "1"],
        vec!["simulate"],
        vec!["simulate", "--out", "d", "--seed", "-1"],
    ] {
        let output = run(&arguments);
        assert_eq!(output.status.code(), Some(2), "{arguments:?}");
        let stderr = text(&output.stderr);
        assert!(stderr.contains("Usage:") && !stderr.contains("panicked"), "{arguments:?}: {stderr}");
    }
    let help = run(&["--help"]);
    assert!(help.status.success() && text(&help.stdout).contains("attitude-lab analyze CAPTURE"));
}

#[test]
fn every_subcommand_takes_help_and_the_usual_short_options() {
    for command in ["analyze", "evaluate", "benchmark", "methods", "simulate"] {
        for flag in ["--help", "-h"] {
            let output = run(&[command, flag]);
            assert_eq!(output.status.code(), Some(0), "{command} {flag}");
            assert!(text(&output.stdout).contains(&format!("attitude-lab {command}")), "{command} {flag}");
        }
    }
    let dir = scratch("short");
    assert!(run(&["simulate", "-o", dir.to_str().unwrap()]).status.success());
    let out = dir.join("results.csv");
    let motion = dir.join("sim_motion.csv");
    let rest = dir.join("sim_rest.csv");
    let output = run(&["analyze", motion.to_str().unwrap(), "-c", rest.to_str().unwrap(), "-o", out.to_str().unwrap(), "-p", "report"]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("t_s,triad_theta_deg"));
    let unknown = run(&["analyze", motion.to_str().unwrap(), "-x", "1"]);
    assert_eq!(unknown.status.code(), Some(2));
}

#[test]
fn an_output_never_overwrites_an_input_and_a_failed_write_leaves_nothing() {
    let dir = simulated("overwrite");
    let motion = dir.join("sim_motion.csv");
    let rest = dir.join("sim_rest.csv");
    let (motion_before, rest_before) = (std::fs::read(&motion).unwrap(), std::fs::read(&rest).unwrap());
    // The capture itself, the calibration, and the same file by another path.
    let other_path = dir.join(".").join("sim_rest.csv");
    for out in [motion.clone(), rest.clone(), other_path] {
        let output = run(&["analyze", motion.to_str().unwrap(), "--calibration", rest.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(output.status.code(), Some(2), "{}", out.display());
        assert!(text(&output.stderr).contains("is the input"), "{}", text(&output.stderr));
    }
    assert_eq!(std::fs::read(&motion).unwrap(), motion_before);
    assert_eq!(std::fs::read(&rest).unwrap(), rest_before);
    // An output that cannot be written (a folder, in a folder that does not
    // exist) is refused before the analysis (nothing printed) and leaves no
    // partial file.
    let folder = dir.join("taken");
    std::fs::create_dir(&folder).unwrap();
    let missing = dir.join("no such folder").join("results.csv");
    for (out, why) in [(&folder, "is a folder"), (&missing, "does not exist")] {
        let output = run(&["analyze", motion.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(output.status.code(), Some(1));
        assert!(output.stdout.is_empty(), "{}", text(&output.stdout));
        let error = text(&output.stderr);
        assert!(error.contains(out.to_str().unwrap()) && error.contains(why), "{error}");
    }
    // A folder that refuses a new file: one made read-only, which refuses
    // anyone but root; as root (CI), sysfs, which refuses root too.
    let locked = dir.join("locked");
    std::fs::create_dir(&locked).unwrap();
    let mut permissions = std::fs::metadata(&locked).unwrap().permissions();
    permissions.set_readonly(true);
    std::fs::set_permissions(&locked, permissions).unwrap();
    let refuses = |folder: &Path| std::fs::File::create(folder.join("probe")).is_err();
    match [locked.as_path(), Path::new("/sys")].into_iter().find(|folder| folder.is_dir() && refuses(folder)) {
        Some(folder) => {
            let out = folder.join("results.csv");
            let output = run(&["analyze", motion.to_str().unwrap(), "--out", out.to_str().unwrap()]);
            assert_eq!(output.status.code(), Some(1));
            assert!(output.stdout.is_empty(), "{}", text(&output.stdout));
            let error = text(&output.stderr);
            assert!(error.contains(&format!("cannot write into {}", folder.display())), "{error}");
        }
        None => eprintln!("skipped: no folder here refuses a new file (root, and no sysfs)"),
    }
    let _ = std::fs::remove_file(locked.join("probe"));
    let mut permissions = std::fs::metadata(&locked).unwrap().permissions();
    #[allow(clippy::permissions_set_readonly_false)]
    permissions.set_readonly(false);
    std::fs::set_permissions(&locked, permissions).unwrap();
    let leftovers: Vec<String> = std::fs::read_dir(&*dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // An existing results file is replaced as a whole.
    let results = dir.join("results.csv");
    std::fs::write(&results, "old contents that are much longer than nothing").unwrap();
    assert!(run(&["analyze", motion.to_str().unwrap(), "-o", results.to_str().unwrap()]).status.success());
    let written = std::fs::read_to_string(&results).unwrap();
    assert!(written.starts_with("t_s,") && written.lines().count() == 1001);
}

#[test]
fn methods_picks_what_runs_and_writes() {
    let dir = simulated("methods");
    let motion = dir.join("sim_motion.csv");
    let out = dir.join("some.csv");
    let output = run(&["analyze", motion.to_str().unwrap(), "--methods", "trapz,triad,quat", "-o", out.to_str().unwrap()]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let header = std::fs::read_to_string(&out).unwrap().lines().next().unwrap().to_string();
    // In table order, whatever order they were given in.
    assert!(header.starts_with("t_s,triad_qw,") && header.contains(",quat_qw,") && header.contains(",trapz_qw,"), "{header}");
    assert_eq!(header.split(',').count(), 1 + 3 * 7);
    assert!(text(&output.stdout).contains("Errors against TRIAD"), "{}", text(&output.stdout));
    let bad = run(&["analyze", motion.to_str().unwrap(), "-m", "triad,best"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(text(&bad.stderr).contains("expected one of smoother"), "{}", text(&bad.stderr));
}

#[test]
fn allan_writes_the_curve_and_prints_the_noise_figures() {
    let dir = simulated("allan");
    let rest = dir.join("sim_rest.csv");
    let out = dir.join("adev.csv");
    let output = run(&["allan", rest.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    assert!(text(&output.stdout).contains("bias instability"));
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("tau_s,gx_deg_s,gy_deg_s,gz_deg_s,ax_g,ay_g,az_g"));
    // 1000 samples: m = 1, 2, 4, … 256.
    assert_eq!(lines.count(), 9);
    let refused = run(&["allan", rest.to_str().unwrap(), "-o", rest.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2));
}

/// The RMSE of `method`'s row in an evaluate table.
fn rmse_of(table: &str, method: &str) -> f64 {
    let row = table.lines().find(|line| line.trim_start().starts_with(method)).unwrap_or_else(|| panic!("no {method} in {table}"));
    row.trim_start()[method.len()..].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn evaluate_takes_the_axis_maps_and_any_setting_by_the_pages_name() {
    let dir = simulated("evaluate");
    let (motion, truth, rest) = (dir.join("sim_motion.csv"), dir.join("sim_motion_truth.csv"), dir.join("sim_rest.csv"));
    let evaluate = |extra: &[&str]| {
        let mut arguments = vec!["evaluate", motion.to_str().unwrap(), "--truth", truth.to_str().unwrap(), "-c", rest.to_str().unwrap()];
        arguments.extend(extra);
        let output = run(&arguments);
        assert!(output.status.success(), "{extra:?}: {}", text(&output.stderr));
        text(&output.stdout)
    };
    // The simulated board is mounted as the lab's: TRIAD within a few degrees.
    let lab = evaluate(&[]);
    assert!(rmse_of(&lab, "TRIAD") < 5.0, "{lab}");
    // The accelerometer's map of another mounting makes TRIAD and VQF wrong.
    let other = evaluate(&["--accelerometer-map", "x,y,z"]);
    assert!(rmse_of(&other, "TRIAD") > 30.0 && rmse_of(&other, "VQF") > 30.0, "{other}");
    // The same by its setting's name, and the other options as settings.
    assert_eq!(evaluate(&["--set", "accelerometer-map=x,y,z"]), other);
    assert_eq!(evaluate(&["-s", "accelerometer-map=x,-y,-z", "-s", "gyroscope-scale=14.375"]), lab);
    assert_ne!(evaluate(&["--set", "vqf.tau_accelerometer_s=30"]), lab);
    // A refused value is a usage error naming the setting.
    for bad in [["--gyroscope-map", "x,x,z"], ["--set", "gyroscope-scale=0"], ["--set", "no-such=1"]] {
        let mut arguments = vec!["evaluate", motion.to_str().unwrap(), "--truth", truth.to_str().unwrap()];
        arguments.extend(bad);
        let output = run(&arguments);
        assert_eq!(output.status.code(), Some(2), "{bad:?}");
        let stderr = text(&output.stderr);
        assert!(stderr.contains("Usage:") && !stderr.contains("panicked"), "{bad:?}: {stderr}");
    }
}

#[test]
fn the_command_a_workspace_names_for_its_results_writes_the_same_file() {
    use attitude_lab::capture::{parse, ParseOptions};
    use attitude_lab::workspace::Workspace;
    let dir = simulated("results-command");
    let mut workspace = Workspace::new();
    for name in ["sim_rest.csv", "sim_phone.csv", "sim_clap.csv", "sim_motion.csv"] {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        workspace.add(parse(name, &bytes, ParseOptions::default()).unwrap());
    }
    // The defaults name only the files; the rest calibrates the motion.
    assert_eq!(
        workspace.results_command().unwrap(),
        "attitude-lab analyze sim_motion.csv --calibration sim_rest.csv --out sim_motion_corrected_results.csv"
    );
    for (name, value) in [("gyroscope-scale", "14.2"), ("euler", "1-2-3"), ("vqf.tau_accelerometer_s", "5"), ("accelerometer-map", "x,y,z")]
    {
        workspace.set_setting(name, value).unwrap();
    }
    for preset in ["corrected", "report"] {
        workspace.set_setting("preset", preset).unwrap();
        let command = workspace.results_command().unwrap();
        let (name, expected) = workspace.results_csv().unwrap();
        let words: Vec<&str> = command.split(' ').collect();
        assert_eq!(words[..2], ["attitude-lab", "analyze"]);
        assert_eq!(words.last(), Some(&name.as_str()), "{command}");
        let output = Command::new(env!("CARGO_BIN_EXE_attitude-lab")).args(&words[1..]).current_dir(&*dir).output().unwrap();
        assert!(output.status.success(), "{command}: {}", text(&output.stderr));
        assert_eq!(std::fs::read_to_string(dir.join(&name)).unwrap(), expected, "{command}");
    }
    // The report preset's own maps are its defaults: only the scale is set for it.
    assert_eq!(
        workspace.results_command().unwrap(),
        "attitude-lab analyze sim_motion.csv --calibration sim_rest.csv --preset report --set gyroscope-scale=14.2 --set euler=1-2-3 \
         --set vqf.tau_accelerometer_s=5 --out sim_motion_report_results.csv"
    );
}
