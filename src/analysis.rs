//! One capture through both presets: what the CLI prints and the page shows.

use crate::capture::Capture;
use crate::error::Result;
use crate::presets::corrected::{self, CorrectedAnalysis, CorrectedSettings};
use crate::presets::report::{self, ReportAnalysis, ReportSettings};
use crate::presets::Preset;
use crate::{results, summary};

/// Settings of a whole analysis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Settings {
    /// Which preset's per-sample results to export. Default corrected.
    pub preset: Preset,
    /// The report preset's settings.
    pub report: ReportSettings,
    /// The corrected preset's settings.
    pub corrected: CorrectedSettings,
}

/// Both presets' results for one capture.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The settings used.
    pub settings: Settings,
    /// The report preset's results.
    pub report: ReportAnalysis,
    /// The corrected preset's results.
    pub corrected: CorrectedAnalysis,
}

/// Analyses `capture` by both presets, with `calibration` as the rest
/// capture (the report's offsets, the corrected gyroscope bias) when given.
pub fn analyze(capture: &Capture, calibration: Option<&Capture>, settings: &Settings) -> Result<Analysis> {
    Ok(Analysis {
        settings: settings.clone(),
        report: report::analyze(capture, calibration, &settings.report)?,
        corrected: corrected::analyze(capture, calibration, &settings.corrected)?,
    })
}

impl Analysis {
    /// The text summary: both captures' timing, then both presets.
    pub fn summary(&self, capture: &Capture, calibration: Option<&Capture>) -> String {
        let mut captures = vec![capture];
        captures.extend(calibration);
        let mut text = summary::capture_summary(&captures);
        text.push('\n');
        text.push_str(&summary::report_summary(&self.report));
        text.push('\n');
        text.push_str(&summary::corrected_summary(&self.corrected));
        text
    }

    /// The per-sample results of the settings' preset, as CSV.
    pub fn results_csv(&self) -> String {
        match self.settings.preset {
            Preset::Report => results::report_csv(&self.report),
            Preset::Corrected => results::corrected_csv(&self.corrected),
        }
    }
}
