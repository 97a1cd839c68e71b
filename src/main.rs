//! `attitude-lab`: the command-line face of the core.
//!
//! ```text
//! attitude-lab analyze CAPTURE [--calibration REST_CAPTURE] [--preset report|corrected] [--out results.csv]
//! attitude-lab simulate --out DIR [--seed N]
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use attitude_lab::analysis::{analyze, Settings};
use attitude_lab::attitude::EulerSequence;
use attitude_lab::capture::{parse, Capture, ParseOptions, TimeColumn};
use attitude_lab::presets::Preset;
use attitude_lab::sensor::AxisMap;
use attitude_lab::simulate::{simulate_lab, SimulatorSettings};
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
        Some("simulate") => run_simulate(&arguments[1..]),
        Some(other) => Err(Failure::Usage(format!("unknown command `{other}`"))),
    }
}

fn read_capture(path: &str, options: ParseOptions) -> Result<Capture> {
    let bytes = std::fs::read(path).map_err(|error| Error::Io { path: path.to_string(), message: error.to_string() })?;
    let name = Path::new(path).file_name().map_or(path.to_string(), |n| n.to_string_lossy().into_owned());
    parse(&name, &bytes, options)
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|error| Error::Io { path: path.display().to_string(), message: error.to_string() })
}

fn run_analyze(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options =
        Options::parse(arguments, &["calibration", "preset", "out", "time-column", "accelerometer-map", "magnetometer-map", "euler"])?;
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
