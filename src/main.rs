//! `attitude-lab`: the command-line face of the core.
//!
//! ```text
//! attitude-lab analyze CAPTURE [--calibration REST_CAPTURE] [--preset report|corrected] [--out results.csv]
//! attitude-lab evaluate CAPTURE --truth TRUTH.csv [--calibration REST_CAPTURE]
//! attitude-lab benchmark DIR
//! attitude-lab simulate --out DIR [--seed N]
//! attitude-lab methods
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use attitude_lab::analysis::{analyze, Settings};
use attitude_lab::attitude::EulerSequence;
use attitude_lab::capture::{parse, Capture, ParseOptions, TimeColumn};
use attitude_lab::estimators::Method;
use attitude_lab::presets::corrected::{self, CorrectedSettings};
use attitude_lab::presets::Preset;
use attitude_lab::sensor::AxisMap;
use attitude_lab::simulate::{simulate_lab, SimulatorSettings};
use attitude_lab::tables::score_table;
use attitude_lab::truth::{parse_truth, score_methods};
use attitude_lab::{Error, Result};

const USAGE: &str = "\
attitude-lab: IMU attitude determination for the SparkFun 9DOF Sensor Stick

Usage:
  attitude-lab analyze CAPTURE [options]
      Prints rate, duration, biases, the alignment check and the error tables
      of both presets; writes per-sample results with --out.
      --calibration FILE      rest capture for offsets and gyroscope bias
                              (default: the report preset uses CAPTURE itself,
                              the corrected preset a rest window of it)
      --preset P              report | corrected (default): which results --out writes
      --out FILE              per-sample results CSV
      --time-column K         interval | timestamp (default: detected)
      --accelerometer-map M   corrected preset's map, e.g. x,-y,-z (default)
      --magnetometer-map M    corrected preset's map, e.g. -y,x,z (default)
      --euler S               3-2-1 (default) | 1-2-3
      --set METHOD.NAME=VALUE a method's setting (see `attitude-lab methods`);
                              may be repeated
  attitude-lab evaluate CAPTURE --truth TRUTH.csv [options]
      Scores every method of the corrected preset against a truth file
      (header with qw,qx,qy,qz and optionally movement, one row per capture
      row): RMSE, median and max of the attitude error in degrees, and its
      heading and inclination parts. Takes --calibration and --set as above.
  attitude-lab benchmark DIR [--set METHOD.NAME=VALUE]...
      Scores every method on each TRIAL.csv of DIR that has a TRIAL.truth.csv
      and prints a table per method and trial with the mean; scores that
      DIR/README.md lists per trial are printed beside them.
  attitude-lab methods
      Lists the methods with their settings, defaults and ranges.
  attitude-lab simulate --out DIR [--seed N]
      Writes the lab's four simulated captures (sim_rest.csv, sim_phone.csv,
      sim_clap.csv, sim_motion.csv) and their truth (sim_*_truth.csv).
  attitude-lab --help | --version
";

fn main() -> ExitCode {
    let arguments: Vec<String> = std::env::args().skip(1).collect();
    match run(&arguments) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(message)) => {
            eprintln!("attitude-lab: {message}\n\n{USAGE}");
            ExitCode::from(2)
        }
        Err(Failure::Data(error)) => {
            eprintln!("attitude-lab: {error}");
            ExitCode::FAILURE
        }
    }
}

enum Failure {
    Usage(String),
    Data(Error),
}

impl From<Error> for Failure {
    fn from(error: Error) -> Self {
        match error {
            Error::Setting { .. } => Failure::Usage(error.to_string()),
            other => Failure::Data(other),
        }
    }
}

/// Options after the subcommand: `--name value` pairs and positional arguments.
struct Options {
    positional: Vec<String>,
    named: Vec<(String, String)>,
}

impl Options {
    fn parse(arguments: &[String], known: &[&str]) -> std::result::Result<Options, Failure> {
        let mut options = Options { positional: Vec::new(), named: Vec::new() };
        let mut iter = arguments.iter();
        while let Some(argument) = iter.next() {
            if let Some(name) = argument.strip_prefix("--") {
                let (name, inline) = match name.split_once('=') {
                    Some((n, v)) => (n, Some(v.to_string())),
                    None => (name, None),
                };
                if !known.contains(&name) {
                    return Err(Failure::Usage(format!("unknown option --{name}")));
                }
                let value = match inline {
                    Some(v) => v,
                    None => iter.next().cloned().ok_or_else(|| Failure::Usage(format!("--{name} needs a value")))?,
                };
                options.named.push((name.to_string(), value));
            } else {
                options.positional.push(argument.clone());
            }
        }
        Ok(options)
    }

    fn get(&self, name: &str) -> Option<&str> {
        self.named.iter().rev().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }

    fn all<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        self.named.iter().filter(move |(n, _)| n == name).map(|(_, v)| v.as_str())
    }
}

/// Applies every `--set METHOD.NAME=VALUE`.
fn apply_sets(options: &Options, settings: &mut CorrectedSettings) -> Result<()> {
    for assignment in options.all("set") {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| Error::setting("--set", format!("expected METHOD.NAME=VALUE, found `{assignment}`")))?;
        settings.methods.set_by_name(name, value)?;
    }
    Ok(())
}

fn methods_text() -> String {
    let mut text = String::new();
    for method in Method::all() {
        let info = method.info();
        let kind = if method.is_online() { "online: runs live" } else { "offline: needs the whole capture" };
        text.push_str(&format!("{} — {} [{kind}]: {}\n", info.key, info.label, info.description));
        for setting in method.settings() {
            text.push_str(&format!(
                "    {}.{} = {} (from {} to {}): {}\n",
                info.key, setting.name, setting.default, setting.min, setting.max, setting.doc
            ));
        }
    }
    text
}

fn run(arguments: &[String]) -> std::result::Result<(), Failure> {
    match arguments.first().map(String::as_str) {
        None | Some("--help" | "-h" | "help") => {
            print!("{USAGE}");
            Ok(())
        }
        Some("--version" | "-V") => {
            println!("attitude-lab {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        Some("analyze") => run_analyze(&arguments[1..]),
        Some("evaluate") => run_evaluate(&arguments[1..]),
        Some("benchmark") => run_benchmark(&arguments[1..]),
        Some("methods") => {
            print!("{}", methods_text());
            Ok(())
        }
        Some("simulate") => run_simulate(&arguments[1..]),
        Some(other) => Err(Failure::Usage(format!("unknown command `{other}`"))),
    }
}

fn read_capture(path: &str, options: ParseOptions) -> Result<Capture> {
    let bytes = std::fs::read(path).map_err(|error| Error::Io { path: path.to_string(), message: error.to_string() })?;
    let name = Path::new(path).file_name().map_or(path.to_string(), |n| n.to_string_lossy().into_owned());
    let capture = parse(&name, &bytes, options)?;
    for line in capture.warning_lines(20) {
        eprintln!("attitude-lab: warning: {line}");
    }
    Ok(capture)
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|error| Error::Io { path: path.display().to_string(), message: error.to_string() })
}

fn run_analyze(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse(
        arguments,
        &["calibration", "preset", "out", "time-column", "accelerometer-map", "magnetometer-map", "euler", "set"],
    )?;
    let [capture_path] = options.positional.as_slice() else {
        return Err(Failure::Usage("analyze takes exactly one CAPTURE file".to_string()));
    };
    let parse_options = ParseOptions { time_column: options.get("time-column").map(str::parse::<TimeColumn>).transpose()? };

    let mut settings = Settings::default();
    if let Some(preset) = options.get("preset") {
        settings.preset = preset.parse::<Preset>()?;
    }
    if let Some(map) = options.get("accelerometer-map") {
        settings.corrected.maps.accelerometer = map.parse::<AxisMap>()?;
    }
    if let Some(map) = options.get("magnetometer-map") {
        settings.corrected.maps.magnetometer = map.parse::<AxisMap>()?;
    }
    if let Some(sequence) = options.get("euler") {
        settings.corrected.euler_sequence = sequence.parse::<EulerSequence>()?;
    }
    apply_sets(&options, &mut settings.corrected)?;

    let capture = read_capture(capture_path, parse_options)?;
    let calibration = options.get("calibration").map(|path| read_capture(path, parse_options)).transpose()?;
    let analysis = analyze(&capture, calibration.as_ref(), &settings)?;
    print!("{}", analysis.summary(&capture, calibration.as_ref()));
    if let Some(out) = options.get("out") {
        write_file(Path::new(out), &analysis.results_csv())?;
        println!("\nwrote {} results to {out}", settings.preset);
    }
    Ok(())
}

fn run_simulate(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse(arguments, &["out", "seed"])?;
    if !options.positional.is_empty() {
        return Err(Failure::Usage(format!("simulate takes no file argument, found `{}`", options.positional[0])));
    }
    let out = PathBuf::from(options.get("out").ok_or_else(|| Failure::Usage("simulate needs --out DIR".to_string()))?);
    let seed = match options.get("seed") {
        Some(text) => text
            .parse::<u64>()
            .map_err(|_| Failure::Usage(format!("--seed takes a whole number from 0 to {}, found `{text}`", u64::MAX)))?,
        None => 1,
    };
    std::fs::create_dir_all(&out).map_err(|error| Error::Io { path: out.display().to_string(), message: error.to_string() })?;
    for simulated in simulate_lab(seed, &SimulatorSettings::default()) {
        let capture_path = out.join(simulated.scenario.file_name());
        let truth_path = out.join(format!("sim_{}_truth.csv", simulated.scenario.key()));
        write_file(&capture_path, &simulated.lab_format())?;
        write_file(&truth_path, &simulated.truth_csv())?;
        println!("wrote {} and {}", capture_path.display(), truth_path.display());
    }
    Ok(())
}

fn run_evaluate(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse(arguments, &["truth", "calibration", "time-column", "set"])?;
    let [capture_path] = options.positional.as_slice() else {
        return Err(Failure::Usage("evaluate takes exactly one CAPTURE file".to_string()));
    };
    let truth_path = options.get("truth").ok_or_else(|| Failure::Usage("evaluate needs --truth TRUTH.csv".to_string()))?;
    let parse_options = ParseOptions { time_column: options.get("time-column").map(str::parse::<TimeColumn>).transpose()? };
    let mut settings = CorrectedSettings { check_alignment: false, ..CorrectedSettings::default() };
    apply_sets(&options, &mut settings)?;
    let capture = read_capture(capture_path, parse_options)?;
    let calibration = options.get("calibration").map(|path| read_capture(path, parse_options)).transpose()?;
    let truth = read_truth(truth_path)?;
    let analysis = corrected::analyze(&capture, calibration.as_ref(), &settings)?;
    print!("{}", score_table(&truth.name, &score_methods(&analysis, &truth)?).to_text(0));
    Ok(())
}

fn read_truth(path: &str) -> Result<attitude_lab::truth::Truth> {
    let bytes = std::fs::read(path).map_err(|error| Error::Io { path: path.to_string(), message: error.to_string() })?;
    let name = Path::new(path).file_name().map_or(path.to_string(), |n| n.to_string_lossy().into_owned());
    parse_truth(&name, &bytes)
}

fn run_benchmark(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse(arguments, &["set"])?;
    let [directory] = options.positional.as_slice() else {
        return Err(Failure::Usage("benchmark takes exactly one DIR".to_string()));
    };
    let mut settings = CorrectedSettings { check_alignment: false, ..CorrectedSettings::default() };
    apply_sets(&options, &mut settings)?;
    let report = attitude_lab::benchmark::run_directory(Path::new(directory), &settings)?;
    print!("{report}");
    Ok(())
}
