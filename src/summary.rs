//! Plain-text summaries for the CLI (and the page's text export), rendered
//! from the same [`tables`](mod@crate::tables) the page shows.

use crate::capture::Capture;
use crate::presets::corrected::CorrectedAnalysis;
use crate::presets::report::ReportAnalysis;
use crate::tables;

/// The timing table of the analysed capture and its calibration capture.
pub fn capture_summary(captures: &[&Capture]) -> String {
    let timings: Vec<_> = captures.iter().map(|capture| capture.timing()).collect();
    let rows: Vec<_> = captures.iter().copied().zip(&timings).collect();
    tables::timing_table(&rows).to_text(0)
}

/// The report preset's offsets and its Tables 4.1 and 4.2.
pub fn report_summary(analysis: &ReportAnalysis) -> String {
    let mut text = String::from("Report preset: the lab report's computation, reproduced exactly\n");
    text.push_str(&tables::report_offsets_table(analysis).to_text(2));
    for table in tables::report_error_tables(analysis) {
        text.push_str(&table.to_text(2));
    }
    text
}

/// The corrected preset's calibration, alignment check and error table.
pub fn corrected_summary(analysis: &CorrectedAnalysis) -> String {
    let mut text = String::from("Corrected preset\n");
    text.push_str(&tables::calibration_table(analysis).to_text(2));
    if let Some(check) = &analysis.alignment {
        text.push_str(&tables::alignment_table(check, analysis).to_text(2));
    }
    text.push_str(&tables::metrics_table(analysis).to_text(2));
    text
}
