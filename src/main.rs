//! `attitude-lab`: the command-line face of the core.
//!
//! ```text
//! attitude-lab analyze CAPTURE [--calibration REST_CAPTURE] [--preset report|corrected] [--out results.csv]
//! attitude-lab evaluate CAPTURE --truth TRUTH.csv [--calibration REST_CAPTURE]
//! attitude-lab benchmark DIR
//! attitude-lab simulate --out DIR [--seed N]
//! attitude-lab methods
//! ```

#[cfg(target_os = "linux")]
mod large_pages;

/// Huge pages for large blocks: a fifth of the page faults (see `large_pages`).
#[cfg(target_os = "linux")]
#[global_allocator]
static ALLOCATOR: large_pages::LargePages = large_pages::LargePages;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use attitude_lab::analysis::{analyze_with_progress, Settings};
use attitude_lab::capture::{parse, Capture, ParseOptions, TimeColumn};
use attitude_lab::estimators::Method;
use attitude_lab::presets::corrected::{self, CorrectedSettings};
use attitude_lab::presets::Preset;
use attitude_lab::simulate::{simulate_lab, SimulatorSettings};
use attitude_lab::tables::score_table;
use attitude_lab::truth::{parse_truth, score_methods};
use attitude_lab::{Error, Result};

const HEADER: &str = "attitude-lab: IMU attitude determination for the SparkFun 9DOF Sensor Stick\n";

/// Each subcommand's usage, in the order the overall help lists them.
const COMMANDS: [(&str, &str); 6] = [
    (
        "analyze",
        "
  attitude-lab analyze CAPTURE [options]
      Prints rate, duration, biases, the alignment check and the error tables
      of both presets; writes per-sample results with --out.
      -c, --calibration FILE  rest capture for offsets and gyroscope bias
                              (default: the report preset uses CAPTURE itself,
                              the corrected preset a rest window of it)
      -p, --preset P          report | corrected (default): which results --out writes
      -o, --out FILE          per-sample results CSV (never one of the inputs;
                              an existing file is replaced only once the whole
                              new one is written)
      --time-column K         interval | timestamp (default: detected)
      --accelerometer-map M   corrected preset's map, e.g. x,-y,-z (default)
      --magnetometer-map M    corrected preset's map, e.g. -y,x,z (default)
      --gyroscope-map M       corrected preset's map, e.g. x,y,z (default)
      --euler S               3-2-1 (default) | 1-2-3
      -s, --set NAME=VALUE    a setting, by the page's name: METHOD.NAME (see
                              `attitude-lab methods`), accelerometer-scale
                              (LSB/g), magnetometer-scale (LSB/gauss),
                              gyroscope-scale (LSB per °/s), …; may be repeated
      -m, --methods K,K,...   run only these methods (keys from `attitude-lab
                              methods`, e.g. triad,quat,trapz); the first of
                              them in table order is the tables' reference;
                              the report preset then runs only with -p report
",
    ),
    (
        "evaluate",
        "
  attitude-lab evaluate CAPTURE --truth TRUTH.csv [options]
      Scores every method of the corrected preset against a truth file
      (header with qw,qx,qy,qz and optionally movement, one row per capture
      row): RMSE, median and max of the attitude error in degrees, and its
      heading and inclination parts.
      -t, --truth FILE        the truth file
      -c, --calibration FILE  rest capture for the gyroscope bias
      --time-column K         interval | timestamp (default: detected)
      --accelerometer-map M   the accelerometer's map, e.g. x,-y,-z (default)
      --magnetometer-map M    the magnetometer's map, e.g. -y,x,z (default)
      --gyroscope-map M       the gyroscope's map, e.g. x,y,z (default)
      -s, --set NAME=VALUE    a setting, as for analyze; may be repeated
",
    ),
    (
        "benchmark",
        "
  attitude-lab benchmark DIR [-s NAME=VALUE]...
      Scores every method on each TRIAL.csv of DIR that has a TRIAL.truth.csv
      and prints a table per method and trial with the mean; scores that
      DIR/README.md lists per trial are printed beside them.
",
    ),
    ("methods", "  attitude-lab methods\n      Lists the methods with their settings, defaults and ranges.\n"),
    (
        "allan",
        "
  attitude-lab allan CAPTURE [--out adev.csv]
      The overlapping Allan deviation of each gyroscope (°/s) and
      accelerometer (g) axis of a capture at rest, at averaging times of
      1, 2, 4, … samples up to (N − 1)/2, the sample time being the median
      interval; prints it with the random walks and bias instabilities.
      -o, --out FILE          the curve as CSV: tau_s,gx_deg_s,gy_deg_s,gz_deg_s,ax_g,ay_g,az_g
      --time-column K         interval | timestamp (default: detected)
",
    ),
    (
        "simulate",
        "
  attitude-lab simulate --out DIR [--seed N]
      Writes the lab's four simulated captures (sim_rest.csv, sim_phone.csv,
      sim_clap.csv, sim_motion.csv) and their truth (sim_*_truth.csv).
      -o, --out DIR           the folder (created if missing; files of
                              these names with other contents are never
                              replaced: then nothing is written)
      --seed N                the simulator's seed (default 1)
",
    ),
];

/// The overall usage: every subcommand's.
fn usage() -> String {
    let mut text = format!("{HEADER}\nUsage:\n");
    for (_, usage) in COMMANDS {
        text.push_str(usage.trim_start_matches('\n'));
    }
    text.push_str("  attitude-lab --help | --version\n  attitude-lab COMMAND --help\n");
    text
}

/// One subcommand's usage.
fn command_usage(command: &str) -> String {
    let usage = COMMANDS.iter().find(|(name, _)| *name == command).map_or("", |(_, usage)| usage);
    format!("{HEADER}\nUsage:\n{}", usage.trim_start_matches('\n'))
}

/// Short options and the long ones they stand for.
const SHORT: [(&str, &str); 6] =
    [("-o", "out"), ("-c", "calibration"), ("-p", "preset"), ("-t", "truth"), ("-s", "set"), ("-m", "methods")];

/// Asks glibc's allocator to serve every block of 1 MiB or more by its own
/// mapping, given back to the system when freed. By default glibc raises
/// that threshold to the largest block freed so far (up to 32 MiB), after
/// which the analysis's many blocks of a few MiB (each method's attitudes,
/// the readings' buffers) come from heaps that keep what is freed: at a
/// million rows with every method the peak was 265 MiB with glibc's
/// default, 226 MiB with this, in the same time.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn return_large_blocks_when_freed() {
    // glibc's `mallopt` parameter for the mapping threshold (malloc.h).
    const M_MMAP_THRESHOLD: i32 = -3;
    extern "C" {
        fn mallopt(parameter: i32, value: i32) -> i32;
    }
    // SAFETY: called first in `main`, before any other thread exists;
    // `mallopt` only sets the allocator's parameter (it returns 0 if it
    // refuses, which leaves the default: nothing to handle).
    unsafe {
        mallopt(M_MMAP_THRESHOLD, 1 << 20);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn return_large_blocks_when_freed() {}

fn main() -> ExitCode {
    return_large_blocks_when_freed();
    let arguments: Vec<String> = std::env::args().skip(1).collect();
    match run(&arguments) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(message)) => {
            let command = arguments.first().map(String::as_str).unwrap_or("");
            let help = if COMMANDS.iter().any(|(name, _)| *name == command) { command_usage(command) } else { usage() };
            eprintln!("attitude-lab: {message}\n\n{help}");
            ExitCode::from(2)
        }
        Err(Failure::Help(text)) => {
            print!("{text}");
            ExitCode::SUCCESS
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
    /// `--help` after a subcommand: its usage, and a successful exit.
    Help(String),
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
    fn parse(command: &str, arguments: &[String], known: &[&str]) -> std::result::Result<Options, Failure> {
        let mut options = Options { positional: Vec::new(), named: Vec::new() };
        let mut iter = arguments.iter();
        while let Some(argument) = iter.next() {
            if argument == "--help" || argument == "-h" {
                return Err(Failure::Help(command_usage(command)));
            }
            if let Some(&(_, long)) = SHORT.iter().find(|(short, _)| short == argument) {
                if !known.contains(&long) {
                    return Err(Failure::Usage(format!("{command} takes no option {argument}")));
                }
                let value = iter.next().cloned().ok_or_else(|| Failure::Usage(format!("{argument} needs a value")))?;
                options.named.push((long.to_string(), value));
            } else if argument.starts_with('-') && argument.len() == 2 {
                return Err(Failure::Usage(format!("unknown option {argument}")));
            } else if let Some(name) = argument.strip_prefix("--") {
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

/// The options that set one setting of the corrected preset each, under the
/// setting's own name.
const MAP_OPTIONS: [&str; 4] = ["accelerometer-map", "magnetometer-map", "gyroscope-map", "euler"];

/// Applies the corrected preset's options ([`MAP_OPTIONS`]), then every
/// `--set NAME=VALUE`, each through [`Settings::set`], the page's path.
fn apply_settings(options: &Options, settings: &mut Settings) -> Result<()> {
    // The maps options name the corrected preset's maps, whatever --preset says.
    let preset = settings.preset;
    settings.preset = Preset::Corrected;
    for name in MAP_OPTIONS {
        if let Some(value) = options.get(name) {
            settings.set(name, value)?;
        }
    }
    settings.preset = preset;
    for assignment in options.all("set") {
        let (name, value) =
            assignment.split_once('=').ok_or_else(|| Error::setting("--set", format!("expected NAME=VALUE, found `{assignment}`")))?;
        settings.set(name, value)?;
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
            print!("{}", usage());
            Ok(())
        }
        Some("--version" | "-V") => {
            println!("attitude-lab {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        Some("analyze") => run_analyze(&arguments[1..]),
        Some("evaluate") => run_evaluate(&arguments[1..]),
        Some("benchmark") => run_benchmark(&arguments[1..]),
        Some("allan") => run_allan(&arguments[1..]),
        Some("methods") => {
            Options::parse("methods", &arguments[1..], &[])?;
            print!("{}", methods_text());
            Ok(())
        }
        Some("simulate") => run_simulate(&arguments[1..]),
        Some(other) => Err(Failure::Usage(format!("unknown command `{other}`"))),
    }
}

/// A file's bytes and the name it is known by (its file name).
fn read_named(path: &str) -> Result<(String, Vec<u8>)> {
    let bytes = std::fs::read(path).map_err(|error| Error::Io { path: path.to_string(), message: error.to_string() })?;
    let name = Path::new(path).file_name().map_or(path.to_string(), |n| n.to_string_lossy().into_owned());
    Ok((name, bytes))
}

fn read_capture(path: &str, options: ParseOptions) -> Result<Capture> {
    let (name, bytes) = read_named(path)?;
    let capture = parse(&name, &bytes, options)?;
    for line in capture.warning_lines(20) {
        eprintln!("attitude-lab: warning: {line}");
    }
    Ok(capture)
}

/// Writes what `write` writes to `path` as a whole or not at all: into a
/// temporary file beside it (as it is written, through a buffer), then
/// renamed over it, so a full disk or a crash never leaves a cut file and an
/// existing file is replaced only by a complete one. Refuses to write over
/// any of `inputs`.
fn write_file_with(
    path: &Path,
    inputs: &[&str],
    write: impl FnOnce(&mut (dyn std::io::Write + Send)) -> std::io::Result<()>,
) -> Result<()> {
    let io = |error: std::io::Error| Error::Io { path: path.display().to_string(), message: error.to_string() };
    check_output(path, inputs)?;
    let temporary = temporary_path(path)?;
    let written = (|| -> std::io::Result<()> {
        let mut file = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&temporary)?);
        write(&mut file)?;
        let file = file.into_inner().map_err(std::io::IntoInnerError::into_error)?;
        file.sync_all()?;
        std::fs::rename(&temporary, path)
    })();
    if let Err(error) = written {
        let _ = std::fs::remove_file(&temporary);
        return Err(io(error));
    }
    Ok(())
}

/// [`write_file_with`] for a text made whole beforehand.
fn write_file(path: &Path, text: &str, inputs: &[&str]) -> Result<()> {
    write_file_with(path, inputs, |out| out.write_all(text.as_bytes()))
}

/// The temporary file [`write_file_with`] writes beside `path`.
fn temporary_path(path: &Path) -> Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| Error::setting("--out", format!("{} is not a file name", path.display())))?;
    Ok(path.with_file_name(format!(".{}.{}.partial", name.to_string_lossy(), std::process::id())))
}

/// Refuses an output that is one of the inputs, or that cannot be written:
/// a folder, in a folder that does not exist or that refuses a new file.
/// Called before the work, so that a long analysis is not lost to a typo.
fn check_output(path: &Path, inputs: &[&str]) -> Result<()> {
    let same = |input: &str| match (identity(Path::new(input)), identity(path)) {
        (Some(a), Some(b)) => a == b,
        _ => false,
    };
    if let Some(input) = inputs.iter().find(|input| same(input)) {
        return Err(Error::setting("--out", format!("{} is the input {input}: choose another output file", path.display())));
    }
    let refuse = |message: String| Error::Io { path: path.display().to_string(), message };
    if path.is_dir() {
        return Err(refuse("is a folder: --out needs a file's name".to_string()));
    }
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !folder.is_dir() {
        return Err(refuse(format!("the folder {} does not exist", folder.display())));
    }
    // The file it will be written into, made and removed: a folder that
    // refuses it (read-only, not ours) says so now, not after the work.
    let temporary = temporary_path(path)?;
    std::fs::File::create(&temporary).map_err(|error| refuse(format!("cannot write into {}: {error}", folder.display())))?;
    let _ = std::fs::remove_file(&temporary);
    Ok(())
}

/// A path's identity for comparing files: the canonical path of the file, or
/// of its folder joined with its name when it does not exist yet.
fn identity(path: &Path) -> Option<PathBuf> {
    if let Ok(canonical) = path.canonicalize() {
        return Some(canonical);
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Some(parent.canonicalize().ok()?.join(path.file_name()?))
}

fn run_analyze(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse(
        "analyze",
        arguments,
        &[
            "calibration",
            "preset",
            "out",
            "time-column",
            "accelerometer-map",
            "magnetometer-map",
            "gyroscope-map",
            "euler",
            "set",
            "methods",
        ],
    )?;
    let [capture_path] = options.positional.as_slice() else {
        return Err(Failure::Usage("analyze takes exactly one CAPTURE file".to_string()));
    };
    let parse_options = ParseOptions { time_column: options.get("time-column").map(str::parse::<TimeColumn>).transpose()? };

    let mut settings = Settings::default();
    if let Some(preset) = options.get("preset") {
        settings.set("preset", preset)?;
    }
    apply_settings(&options, &mut settings)?;
    if let Some(list) = options.get("methods") {
        settings.corrected.only = list.split(',').map(str::parse::<Method>).collect::<Result<Vec<Method>>>()?;
        // The methods chosen are the corrected preset's; the report preset runs only when exported.
        settings.run_report = false;
    }

    // The report preset's per-sample results only when they are written.
    settings.keep_report_samples = settings.preset == Preset::Report && options.get("out").is_some();

    let mut inputs = vec![capture_path.as_str()];
    inputs.extend(options.get("calibration"));
    if let Some(out) = options.get("out") {
        check_output(Path::new(out), &inputs)?;
    }
    // Shown from the analysis on: the reading is short, and its warnings
    // would run into the line.
    let mut progress = Progress::on_terminal();
    let capture = read_capture(capture_path, parse_options)?;
    let calibration = options.get("calibration").map(|path| read_capture(path, parse_options)).transpose()?;
    let analysis = analyze_with_progress(&capture, calibration.as_ref(), &settings, &mut |stage, fraction| {
        progress.analysing(&capture.name, stage, fraction);
    });
    progress.clear();
    let analysis = analysis?;
    print!("{}", analysis.summary(&capture, calibration.as_ref()));
    if let Some(out) = options.get("out") {
        // In parts, each followed by the share written (a few seconds a
        // million rows).
        let rows = analysis.results_rows();
        let part = rows.div_ceil(100).max(1 << 14);
        let written = write_file_with(Path::new(out), &inputs, |file| {
            let mut start = 0;
            loop {
                let end = (start + part).min(rows);
                analysis.write_results_csv(start..end, file)?;
                progress.show(&format!("writing {out}: {:.0} %", 100.0 * end as f64 / rows.max(1) as f64), Instant::now());
                if end == rows {
                    return Ok(());
                }
                start = end;
            }
        });
        progress.clear();
        written?;
        println!("\nwrote {} results to {out}", settings.preset);
    }
    Ok(())
}

/// How often the progress line may change: often enough to see it move.
const PROGRESS_INTERVAL: Duration = Duration::from_millis(100);

/// One line on standard error saying what a long command is doing, when
/// that is a terminal (never in a pipe or a file, where it would be noise):
/// each report replaces the last, at most every [`PROGRESS_INTERVAL`], and
/// the line is cleared before the command prints its results.
struct Progress<W: Write> {
    /// Where the line goes; `None`: nowhere.
    out: Option<W>,
    /// When the line shown was written, if one is.
    shown: Option<Instant>,
}

impl Progress<std::io::Stderr> {
    /// On standard error, when that is a terminal.
    fn on_terminal() -> Self {
        let error = std::io::stderr();
        Progress::new(error.is_terminal().then_some(error))
    }
}

impl<W: Write> Progress<W> {
    fn new(out: Option<W>) -> Self {
        Progress { out, shown: None }
    }

    /// Shows `text` (as of `now`) in place of the line shown, unless that
    /// was written less than [`PROGRESS_INTERVAL`] ago.
    fn show(&mut self, text: &str, now: Instant) {
        let Some(out) = self.out.as_mut() else { return };
        if self.shown.is_some_and(|shown| now.saturating_duration_since(shown) < PROGRESS_INTERVAL) {
            return;
        }
        self.shown = Some(now);
        // Back to the line's start, the text, the rest of the line erased.
        // A terminal that fails to take it loses only the progress line.
        let _ = write!(out, "\rattitude-lab: {text}\x1b[K");
        let _ = out.flush();
    }

    /// Shows that `capture`'s analysis computes `stage`, `fraction` (0 to 1) of it done.
    fn analysing(&mut self, capture: &str, stage: &str, fraction: f64) {
        self.show(&format!("analysing {capture}: {stage} ({:.0} %)", 100.0 * fraction), Instant::now());
    }

    /// Erases the line shown, if one is.
    fn clear(&mut self) {
        if let (Some(out), Some(_)) = (self.out.as_mut(), self.shown.take()) {
            let _ = write!(out, "\r\x1b[K");
            let _ = out.flush();
        }
    }
}

fn run_simulate(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse("simulate", arguments, &["out", "seed"])?;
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
    let files: Vec<[(PathBuf, String); 2]> = simulate_lab(seed, &SimulatorSettings::default())
        .iter()
        .map(|simulated| {
            [
                (out.join(simulated.scenario.file_name()), simulated.lab_format()),
                (out.join(format!("sim_{}_truth.csv", simulated.scenario.key())), simulated.truth_csv()),
            ]
        })
        .collect();
    refuse_replacing(&out, files.iter().flatten())?;
    std::fs::create_dir_all(&out).map_err(|error| Error::Io { path: out.display().to_string(), message: error.to_string() })?;
    for [(capture_path, capture), (truth_path, truth)] in &files {
        write_file(capture_path, capture, &[])?;
        write_file(truth_path, truth, &[])?;
        println!("wrote {} and {}", capture_path.display(), truth_path.display());
    }
    Ok(())
}

/// Refuses to write `files` (path, text) into `folder` when one of them
/// is there already with other contents: a folder of the user's files is
/// never written over. The same contents (the same seed again) are no loss.
fn refuse_replacing<'a>(folder: &Path, files: impl Iterator<Item = &'a (PathBuf, String)>) -> Result<()> {
    let taken: Vec<String> = files
        .filter(|(path, text)| path.exists() && std::fs::read(path).map_or(true, |held| held != text.as_bytes()))
        .map(|(path, _)| path.file_name().map_or_else(|| path.display().to_string(), |name| name.to_string_lossy().into_owned()))
        .collect();
    if taken.is_empty() {
        return Ok(());
    }
    Err(Error::Io {
        path: folder.display().to_string(),
        message: format!(
            "already holds {} with other contents, which simulate would replace: nothing was written; choose another folder, or move those files first",
            taken.join(", ")
        ),
    })
}

fn run_evaluate(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse(
        "evaluate",
        arguments,
        &["truth", "calibration", "time-column", "accelerometer-map", "magnetometer-map", "gyroscope-map", "set"],
    )?;
    let [capture_path] = options.positional.as_slice() else {
        return Err(Failure::Usage("evaluate takes exactly one CAPTURE file".to_string()));
    };
    let truth_path = options.get("truth").ok_or_else(|| Failure::Usage("evaluate needs --truth TRUTH.csv".to_string()))?;
    let parse_options = ParseOptions { time_column: options.get("time-column").map(str::parse::<TimeColumn>).transpose()? };
    let settings = corrected_settings(&options)?;
    // Shown from the analysis on: the reading is short, and its warnings
    // would run into the line.
    let mut progress = Progress::on_terminal();
    let capture = read_capture(capture_path, parse_options)?;
    let calibration = options.get("calibration").map(|path| read_capture(path, parse_options)).transpose()?;
    let truth = read_truth(truth_path)?;
    let analysis = corrected::analyze_with_progress(&capture, calibration.as_ref(), &settings, &mut |stage, fraction| {
        progress.analysing(&capture.name, stage, fraction);
    });
    progress.clear();
    let analysis = analysis?;
    print!("{}", score_table(&truth.name, &score_methods(&analysis, &truth)?).to_text(0));
    Ok(())
}

/// The corrected preset's settings for scoring against truth: the options
/// applied, without the alignment check (the scores do not need it).
fn corrected_settings(options: &Options) -> Result<CorrectedSettings> {
    let mut settings = Settings::default();
    apply_settings(options, &mut settings)?;
    Ok(CorrectedSettings { check_alignment: false, ..settings.corrected })
}

fn read_truth(path: &str) -> Result<attitude_lab::truth::Truth> {
    let (name, bytes) = read_named(path)?;
    parse_truth(&name, &bytes)
}

fn run_benchmark(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse("benchmark", arguments, &["set"])?;
    let [directory] = options.positional.as_slice() else {
        return Err(Failure::Usage("benchmark takes exactly one DIR".to_string()));
    };
    let settings = corrected_settings(&options)?;
    let report = attitude_lab::benchmark::run_directory(Path::new(directory), &settings)?;
    print!("{report}");
    Ok(())
}

fn run_allan(arguments: &[String]) -> std::result::Result<(), Failure> {
    let options = Options::parse("allan", arguments, &["out", "time-column"])?;
    let [capture_path] = options.positional.as_slice() else {
        return Err(Failure::Usage("allan takes exactly one CAPTURE file".to_string()));
    };
    if let Some(out) = options.get("out") {
        check_output(Path::new(out), &[capture_path.as_str()])?;
    }
    let parse_options = ParseOptions { time_column: options.get("time-column").map(str::parse::<TimeColumn>).transpose()? };
    let capture = read_capture(capture_path, parse_options)?;
    let points = attitude_lab::allan::allan_deviation(&capture, &Default::default())?;
    for table in attitude_lab::tables::allan_tables(&capture.name, &points) {
        print!("{}", table.to_text(0));
    }
    if let Some(out) = options.get("out") {
        write_file(Path::new(out), &attitude_lab::allan::allan_csv(&points), &[capture_path.as_str()])?;
        println!("\nwrote the Allan deviation to {out}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(progress: &Progress<Vec<u8>>) -> String {
        String::from_utf8(progress.out.clone().unwrap()).unwrap()
    }

    #[test]
    fn the_progress_line_replaces_itself_at_most_every_interval_and_is_erased() {
        let start = Instant::now();
        let mut progress = Progress::new(Some(Vec::new()));
        progress.show("reading big.csv…", start);
        // Too soon: not shown.
        progress.show("analysing big.csv: TRIAD (10 %)", start + PROGRESS_INTERVAL / 2);
        progress.show("analysing big.csv: VQF (40 %)", start + PROGRESS_INTERVAL);
        progress.clear();
        // Nothing shown since: nothing to erase.
        progress.clear();
        assert_eq!(text(&progress), "\rattitude-lab: reading big.csv…\x1b[K\rattitude-lab: analysing big.csv: VQF (40 %)\x1b[K\r\x1b[K");
        // After an erased line, the next one shows at once.
        progress.show("writing out.csv: 1 %", start + PROGRESS_INTERVAL + Duration::from_millis(1));
        assert!(text(&progress).ends_with("\rattitude-lab: writing out.csv: 1 %\x1b[K"));
    }

    #[test]
    fn without_a_terminal_the_progress_line_writes_nothing() {
        let mut progress: Progress<Vec<u8>> = Progress::new(None);
        progress.show("reading big.csv…", Instant::now());
        progress.clear();
        assert!(progress.out.is_none());
    }
}
