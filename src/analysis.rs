//! One capture through both presets: what the CLI prints and the page shows.

use crate::attitude::EulerSequence;
use crate::capture::Capture;
use crate::error::{Error, Result};
use crate::presets::corrected::{self, CorrectedAnalysis, CorrectedSettings};
use crate::presets::report::{self, ReportAnalysis, ReportSettings};
use crate::presets::Preset;
use crate::sensor::AxisMap;
use crate::{results, summary};

/// Settings of a whole analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Which preset's per-sample results to export. Default corrected.
    pub preset: Preset,
    /// Whether to run the report preset beside the corrected one. Default
    /// true; the CLI leaves it out when `--methods` chooses corrected
    /// methods and the report preset is not the one exported.
    pub run_report: bool,
    /// Whether the report preset keeps its per-sample results (for its
    /// charts and its results file) rather than only its tables. Default
    /// true; the CLI keeps them only when it writes them (a million rows:
    /// 80 bytes a sample, 76 MiB less at the peak without them).
    pub keep_report_samples: bool,
    /// The report preset's settings.
    pub report: ReportSettings,
    /// The corrected preset's settings.
    pub corrected: CorrectedSettings,
}

/// The names [`Settings::set`] takes besides `<method>.<setting>`.
pub const SETTING_NAMES: [&str; 8] = [
    "preset",
    "accelerometer-map",
    "magnetometer-map",
    "gyroscope-map",
    "accelerometer-scale",
    "magnetometer-scale",
    "gyroscope-scale",
    "euler",
];

/// The longest setting name or value, in bytes: none comes near it (the
/// longest value, the board view's two methods, takes some 30), and an
/// error echoes what it was given (a link's 10 MB value made a 10 MB message).
pub const MAX_SETTING_TEXT: usize = 256;

/// Refuses a setting `name` or `value` longer than [`MAX_SETTING_TEXT`],
/// each quoted short: the one check of every path that sets a setting by name.
pub(crate) fn check_setting_text(name: &str, value: &str) -> Result<()> {
    if name.len() > MAX_SETTING_TEXT {
        return Err(Error::Analysis(format!("no setting is named {}: a name that long is none's", crate::capture::parse::quote(name))));
    }
    if value.len() > MAX_SETTING_TEXT {
        return Err(Error::setting(
            name,
            format!("{} is longer than any setting's value ({MAX_SETTING_TEXT} bytes at most)", crate::capture::parse::quote(value)),
        ));
    }
    Ok(())
}

impl Settings {
    /// The axis maps of the preset in effect.
    pub fn maps(&self) -> crate::sensor::AxisMaps {
        match self.preset {
            Preset::Corrected => self.corrected.maps,
            Preset::Report => self.report.maps,
        }
    }

    /// The axis maps of the preset in effect, to change.
    fn maps_mut(&mut self) -> &mut crate::sensor::AxisMaps {
        match self.preset {
            Preset::Corrected => &mut self.corrected.maps,
            Preset::Report => &mut self.report.maps,
        }
    }

    /// Setting `name` (one of [`SETTING_NAMES`]) as text [`Settings::set`]
    /// takes back, a map as the CLI's options write it (`x,-y,-z`); `None`
    /// for another name.
    pub fn value(&self, name: &str) -> Option<String> {
        let (maps, sensor) = (self.maps(), &self.corrected.sensor);
        let map = |map: AxisMap| map.to_string().replace(['(', ')', ' '], "");
        Some(match name {
            "preset" => self.preset.name().to_string(),
            "accelerometer-map" => map(maps.accelerometer),
            "magnetometer-map" => map(maps.magnetometer),
            "gyroscope-map" => map(maps.gyroscope),
            "accelerometer-scale" => sensor.accelerometer_lsb_per_g.to_string(),
            "magnetometer-scale" => sensor.magnetometer_lsb_per_gauss.to_string(),
            "gyroscope-scale" => sensor.gyroscope_lsb_per_deg_s.to_string(),
            "euler" => self.corrected.euler_sequence.name().to_string(),
            _ => return None,
        })
    }

    /// Sets one setting of the analysis from text, by the name the page's
    /// controls and the CLI's `--set` both use: `preset` (corrected |
    /// report), `accelerometer-map`, `magnetometer-map`, `gyroscope-map`
    /// (e.g. `x,-y,-z`; the preset in effect's), `accelerometer-scale`
    /// (LSB/g), `magnetometer-scale` (LSB/gauss), `gyroscope-scale` (LSB per
    /// °/s; a comma may stand for the decimal point), `euler` (3-2-1 |
    /// 1-2-3), and `<method>.<setting>` (a number, see
    /// [`crate::estimators::MethodSettings::set_by_name`]). Nothing changes
    /// when the value is refused; the sensor model is both presets'.
    pub fn set(&mut self, name: &str, value: &str) -> Result<()> {
        check_setting_text(name, value)?;
        let mut settings = self.clone();
        let number = || -> Result<f64> {
            value.trim().replace(',', ".").parse().map_err(|_| Error::setting(name, format!("expected a number, found `{value}`")))
        };
        match name {
            "preset" => settings.preset = value.parse()?,
            "accelerometer-map" => settings.maps_mut().accelerometer = value.parse::<AxisMap>()?,
            "magnetometer-map" => settings.maps_mut().magnetometer = value.parse::<AxisMap>()?,
            "gyroscope-map" => settings.maps_mut().gyroscope = value.parse::<AxisMap>()?,
            "accelerometer-scale" => settings.corrected.sensor.accelerometer_lsb_per_g = number()?,
            "magnetometer-scale" => settings.corrected.sensor.magnetometer_lsb_per_gauss = number()?,
            "gyroscope-scale" => settings.corrected.sensor.gyroscope_lsb_per_deg_s = number()?,
            "euler" => settings.corrected.euler_sequence = value.parse::<EulerSequence>()?,
            _ if name.contains('.') => settings.corrected.methods.set_by_name(name, value)?,
            _ => return Err(Error::setting(name, "no such setting")),
        }
        settings.corrected.sensor.validate()?;
        settings.report.sensor = settings.corrected.sensor;
        *self = settings;
        Ok(())
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            preset: Preset::default(),
            run_report: true,
            keep_report_samples: true,
            report: ReportSettings::default(),
            corrected: CorrectedSettings::default(),
        }
    }
}

/// Both presets' results for one capture.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The settings used.
    pub settings: Settings,
    /// The report preset's results, when it was run.
    pub report: Option<ReportAnalysis>,
    /// The corrected preset's results.
    pub corrected: CorrectedAnalysis,
}

/// Analyses `capture` by both presets, with `calibration` as the rest
/// capture (the report's offsets, the corrected gyroscope bias) when given.
///
/// Natively the two presets run at once, on two threads.
pub fn analyze(capture: &Capture, calibration: Option<&Capture>, settings: &Settings) -> Result<Analysis> {
    analyze_with_progress(capture, calibration, settings, &mut |_, _| {})
}

/// About how many bytes an analysis of a capture of `samples` samples
/// holds at its peak, with the capture itself: per sample, the capture (30
/// bytes: counts in 16 bits, the time column, the time), the body-frame
/// series (72), each method run (24: its attitude packed, 12, or the
/// trapezoid's angles, 24, and its flags while it runs; nothing for a
/// method that shares its twin's series), the report preset's samples (80)
/// and what reading the angles and comparing them holds for a while (60:
/// the reference's angles, the rotation errors kept for their quantiles,
/// the extremes); and the smoother's gains (340) when it keeps them all (up
/// to 2^18 samples). Measured: 1 000 000 samples with every method take 261
/// bytes a sample of a page's memory (283 with 16-byte attitudes), and this
/// says 410: the body-frame
/// series is freed once the methods have run, before the peak, but counting
/// it keeps the estimate on the safe side of what the page can hold.
pub fn estimated_bytes(samples: usize, settings: &Settings) -> u64 {
    use crate::estimators::Method;
    let chosen: Vec<Method> = if settings.corrected.only.is_empty() { Method::all().to_vec() } else { settings.corrected.only.clone() };
    let distinct = chosen.iter().filter(|m| m.info().same_as.is_none()).count();
    let smoother = chosen.iter().any(|m| m.key() == "smoother") && samples <= 1 << 18;
    let per_sample = 30 + 72 + 24 * distinct + if settings.run_report { 80 } else { 0 } + 60 + if smoother { 340 } else { 0 };
    // In u64: past 4 GiB a wasm32 usize would saturate, and the page's
    // refusal would understate what is needed.
    samples as u64 * per_sample as u64
}

/// About the most memory, in bytes, an analysis takes for a calibration
/// capture of `samples`: its body-frame series (72 bytes a sample), read
/// for its rest windows and gyroscope bias, and room to spare.
pub fn estimated_calibration_bytes(samples: usize) -> u64 {
    samples as u64 * 100
}

/// [`analyze`], telling `progress` what it computes next and the fraction
/// done (0 to 1); see [`corrected::analyze_with_progress`].
pub fn analyze_with_progress(
    capture: &Capture,
    calibration: Option<&Capture>,
    settings: &Settings,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<Analysis> {
    let run_report = settings.run_report || settings.preset == Preset::Report;
    let report = || run_report.then(|| report_preset(capture, calibration, settings)).transpose();
    let corrected =
        |progress: &mut dyn FnMut(&str, f64)| corrected::analyze_with_progress(capture, calibration, &settings.corrected, progress);
    #[cfg(not(target_arch = "wasm32"))]
    let (report, corrected) = std::thread::scope(|scope| {
        let report = scope.spawn(report);
        let corrected = corrected(progress);
        // A panic in the report preset is a bug; it surfaces as one here.
        (report.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)), corrected)
    });
    #[cfg(target_arch = "wasm32")]
    let (report, corrected) = {
        progress("report preset", 0.0);
        (report(), corrected(&mut |stage, fraction| progress(stage, fraction)))
    };
    Ok(Analysis { settings: settings.clone(), report: report?, corrected: corrected? })
}

/// The report preset's analysis, its per-sample results kept or not as
/// `settings` say.
fn report_preset(capture: &Capture, calibration: Option<&Capture>, settings: &Settings) -> Result<ReportAnalysis> {
    let analysis = report::analyze(capture, calibration, &settings.report)?;
    Ok(if settings.keep_report_samples { analysis } else { analysis.tables_only() })
}

/// An analysis whose corrected preset waits for a method handed off (see
/// [`start`]); the report preset, when run, is done.
#[derive(Debug)]
pub struct Waiting {
    settings: Settings,
    report: Option<ReportAnalysis>,
    corrected: corrected::Waiting,
}

/// [`analyze_with_progress`], one preset after the other, offering the
/// corrected preset's offline method to `hand_off` (see
/// [`corrected::start`]) before anything else runs: a page's second worker
/// then runs it while this one runs the rest, and gets the estimates of its
/// share of the reading through `share` (see [`Begun::go_on`]).
/// [`Waiting::finish`] completes it.
pub fn start(
    capture: &Capture,
    calibration: Option<&Capture>,
    settings: &Settings,
    hand_off: corrected::HandOff,
    share: corrected::ShareOut,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<Waiting> {
    match begin(capture, calibration, settings, hand_off, None, progress) {
        Ok(begun) => begun.go_on(capture, calibration, share, progress),
        // The report preset's error first, as when both run at once.
        Err(error) => finish_start(capture, calibration, settings.clone(), Err(error), progress),
    }
}

/// [`start`] up to the corrected preset's methods, with `first` run alone
/// (see [`corrected::begin`]), for a page to show its chart first.
#[derive(Debug)]
pub struct Begun {
    settings: Settings,
    corrected: corrected::Begun,
}

/// Begins [`start`]: the corrected preset's calibration, its hand-off and
/// `first` (see [`corrected::begin`]). [`Begun::go_on`] does the rest.
pub fn begin(
    capture: &Capture,
    calibration: Option<&Capture>,
    settings: &Settings,
    hand_off: corrected::HandOff,
    first: Option<corrected::Method>,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<Begun> {
    let corrected = corrected::begin(capture, calibration, &settings.corrected, Some(hand_off), first, progress)?;
    Ok(Begun { settings: settings.clone(), corrected })
}

impl Begun {
    /// The method handed off, if one was.
    pub fn handed_off(&self) -> Option<corrected::Method> {
        self.corrected.handed_off()
    }

    /// The first method's chart as the whole analysis will draw it (see [`corrected::Begun::preview`]).
    pub fn preview(&self) -> Option<corrected::CorrectedAnalysis> {
        self.corrected.preview()
    }

    /// The other methods, the alignment check and the report preset, with
    /// `capture` and `calibration` those [`begin`] was given. The share of
    /// the reading the other worker does runs first, and its estimates go
    /// to `share` before the other methods and the report preset run, so
    /// that worker has them when it has answered.
    pub fn go_on(
        self,
        capture: &Capture,
        calibration: Option<&Capture>,
        share: corrected::ShareOut,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<Waiting> {
        let settings = self.settings;
        let corrected = self.corrected.go_on(capture, Some(share), progress);
        finish_start(capture, calibration, settings, corrected, progress)
    }
}

/// The report preset (when run) after the corrected preset's methods, and
/// what both make a [`Waiting`] of.
fn finish_start(
    capture: &Capture,
    calibration: Option<&Capture>,
    settings: Settings,
    corrected: Result<corrected::Waiting>,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<Waiting> {
    let run_report = settings.run_report || settings.preset == Preset::Report;
    // The report preset after the other methods, while the handed-off one still runs.
    let report = run_report
        .then(|| {
            progress("report preset", 0.85);
            report_preset(capture, calibration, &settings)
        })
        .transpose();
    // The report preset's error first, as when both run at once.
    let report = report?;
    let corrected = corrected?;
    // What is left to wait for, while it waits.
    if let Some(method) = corrected.handed_off() {
        progress(&format!("{} (in a second worker)", method.label()), 0.9);
    }
    Ok(Waiting { settings, report, corrected })
}

impl Waiting {
    /// The method the corrected preset handed off, if it did.
    pub fn handed_off(&self) -> Option<corrected::Method> {
        self.corrected.handed_off()
    }

    /// The whole analysis of `capture` (the one [`start`] was given), with
    /// `answer` the handed-off method's estimate, every method read here
    /// (see [`corrected::Waiting::finish`]).
    pub fn finish(
        self,
        capture: &Capture,
        answer: Option<crate::estimators::handoff::Message>,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<Analysis> {
        self.finish_here(capture, answer, progress)?.complete(None, progress)
    }

    /// [`Waiting::finish`] but for the share of the reading the other worker
    /// does (see [`corrected::Waiting::finish_here`]).
    pub fn finish_here(
        self,
        capture: &Capture,
        answer: Option<crate::estimators::handoff::Message>,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<Finishing> {
        Ok(Finishing { settings: self.settings, report: self.report, corrected: self.corrected.finish_here(capture, answer, progress)? })
    }
}

/// An analysis read but for the share the other worker reads (see
/// [`Waiting::finish_here`]).
#[derive(Debug)]
pub struct Finishing {
    settings: Settings,
    report: Option<ReportAnalysis>,
    corrected: corrected::Finishing,
}

impl Finishing {
    /// Whether the other worker reads a share: its readings go to [`Finishing::complete`].
    pub fn awaits_readings(&self) -> bool {
        self.corrected.awaits_readings()
    }

    /// The whole analysis, with the other worker's `readings` (none when it
    /// failed: its share is then read here; see [`corrected::Finishing::complete`]).
    pub fn complete(self, readings: Option<crate::estimators::handoff::Message>, progress: &mut dyn FnMut(&str, f64)) -> Result<Analysis> {
        Ok(Analysis { settings: self.settings, report: self.report, corrected: self.corrected.complete(readings, progress)? })
    }
}

impl Analysis {
    /// The text summary: both captures' timing, then both presets.
    pub fn summary(&self, capture: &Capture, calibration: Option<&Capture>) -> String {
        let mut captures = vec![capture];
        captures.extend(calibration);
        let mut text = summary::capture_summary(&captures);
        text.push('\n');
        match &self.report {
            Some(report) => text.push_str(&summary::report_summary(report)),
            None => text.push_str("Report preset: not run (only the chosen methods of the corrected preset were).\n"),
        }
        text.push('\n');
        text.push_str(&summary::corrected_summary(&self.corrected));
        text
    }

    /// The per-sample results of the settings' preset, as CSV.
    pub fn results_csv(&self) -> String {
        results::as_text(|out| self.write_results_csv(0..self.results_rows(), out))
    }

    /// How many rows [`Analysis::results_csv`] has after its header.
    pub fn results_rows(&self) -> usize {
        // The report preset always runs when it is the one exported.
        match (self.settings.preset, &self.report) {
            (Preset::Report, Some(report)) => report.samples.len(),
            (Preset::Report, None) => 0,
            (Preset::Corrected, _) => self.corrected.time_s.len(),
        }
    }

    /// Rows `rows` of [`Analysis::results_csv`] (the header first when they
    /// start at 0), written to `out` as they are formatted: the whole file
    /// for `0..results_rows()`, or a part of it.
    pub fn write_results_csv(&self, rows: std::ops::Range<usize>, out: &mut (dyn std::io::Write + Send)) -> std::io::Result<()> {
        match (self.settings.preset, &self.report) {
            (Preset::Report, Some(report)) => results::write_report_csv(report, rows, out),
            (Preset::Report, None) => Ok(()),
            (Preset::Corrected, _) => results::write_corrected_csv(&self.corrected, rows, out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_reads_back_as_set_takes_it() {
        let mut settings = Settings::default();
        let changes = [
            ("preset", "report"),
            ("accelerometer-map", "x,y,-z"),
            ("magnetometer-map", "-y,-x,z"),
            ("gyroscope-map", "y,x,-z"),
            ("accelerometer-scale", "250.5"),
            ("magnetometer-scale", "1100"),
            ("gyroscope-scale", "14.2"),
            ("euler", "1-2-3"),
        ];
        assert_eq!(changes.map(|(name, _)| name), SETTING_NAMES);
        for (name, value) in changes {
            settings.set(name, value).unwrap();
            assert_eq!(settings.value(name).as_deref(), Some(value), "{name}");
        }
        // Each value set again leaves the settings as they are.
        for name in SETTING_NAMES {
            let mut again = settings.clone();
            again.set(name, &settings.value(name).unwrap()).unwrap();
            assert_eq!(again, settings, "{name}");
        }
        assert_eq!(settings.value("vqf.tau_accelerometer_s"), None);
    }
}
