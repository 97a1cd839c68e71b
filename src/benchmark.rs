//! Scoring every method over a folder of trials with truth: the accuracy
//! benchmark (`attitude-lab benchmark DIR`).
//!
//! A trial is `NAME.csv` with `NAME.truth.csv` beside it. When the folder's
//! `README.md` holds a Markdown table whose first column names the trials,
//! its columns (other tools' scores) are printed beside ours.

use std::fmt::Write;
use std::path::Path;

use crate::capture::{parse, ParseOptions};
use crate::error::{Error, Result};
use crate::estimators::Method;
use crate::presets::corrected::{self, CorrectedSettings};
use crate::truth::{parse_truth, score_methods};

/// One trial's scores: RMSE in degrees per method, in the table's order.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialScores {
    /// The trial's name (the capture's file stem).
    pub trial: String,
    /// `(method, RMSE in °)`.
    pub scores: Vec<(Method, f64)>,
}

/// Every trial of `directory`, in name order.
pub fn trials(directory: &Path) -> Result<Vec<String>> {
    let entries = std::fs::read_dir(directory).map_err(|e| Error::Io { path: directory.display().to_string(), message: e.to_string() })?;
    let mut names: Vec<String> = entries
        .filter_map(|entry| entry.ok())
        .filter_map(|entry| entry.file_name().to_str().and_then(|n| n.strip_suffix(".truth.csv")).map(str::to_string))
        .filter(|stem| directory.join(format!("{stem}.csv")).exists())
        .collect();
    names.sort();
    Ok(names)
}

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| Error::Io { path: path.display().to_string(), message: e.to_string() })
}

/// Scores every method on one trial.
pub fn score_trial(directory: &Path, trial: &str, settings: &CorrectedSettings) -> Result<TrialScores> {
    let capture_name = format!("{trial}.csv");
    let capture = parse(&capture_name, &read(&directory.join(&capture_name))?, ParseOptions::default())?;
    let truth_name = format!("{trial}.truth.csv");
    let truth = parse_truth(&truth_name, &read(&directory.join(&truth_name))?)?;
    let analysis = corrected::analyze(&capture, None, settings)?;
    let scores = score_methods(&analysis, &truth)?.into_iter().map(|(method, score)| (method, score.rmse_deg)).collect();
    Ok(TrialScores { trial: trial.to_string(), scores })
}

/// Columns of other tools' scores from a Markdown table: `(heading, value per trial)`.
pub fn anchors(readme: &str, trials: &[String]) -> Vec<(String, Vec<Option<f64>>)> {
    let cells = |line: &str| -> Vec<String> {
        line.trim().trim_matches('|').split('|').map(|c| c.trim().trim_matches('`').trim_matches('*').to_string()).collect()
    };
    let lines: Vec<&str> = readme.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        if !line.trim_start().starts_with('|') {
            continue;
        }
        let header = cells(line);
        let rows: Vec<Vec<String>> = lines[i + 1..].iter().take_while(|l| l.trim_start().starts_with('|')).map(|l| cells(l)).collect();
        if !trials.iter().any(|t| rows.iter().any(|r| r.first() == Some(t))) {
            continue;
        }
        return (1..header.len())
            .map(|column| {
                let values = trials
                    .iter()
                    .map(|t| rows.iter().find(|r| r.first() == Some(t)).and_then(|r| r.get(column)).and_then(|v| v.parse().ok()))
                    .collect();
                (header[column].clone(), values)
            })
            .collect();
    }
    Vec::new()
}

/// Runs every trial of `directory` and formats the table: one row per
/// trial, one column per method (RMSE in °), then the README's columns,
/// and the mean of each column.
pub fn run_directory(directory: &Path, settings: &CorrectedSettings) -> Result<String> {
    let names = trials(directory)?;
    if names.is_empty() {
        return Err(Error::Analysis(format!("{}: no TRIAL.csv with a TRIAL.truth.csv beside it", directory.display())));
    }
    let results: Vec<TrialScores> = names.iter().map(|t| score_trial(directory, t, settings)).collect::<Result<_>>()?;
    let others = std::fs::read_to_string(directory.join("README.md")).map(|r| anchors(&r, &names)).unwrap_or_default();
    Ok(format_table(&results, &others))
}

fn format_table(results: &[TrialScores], others: &[(String, Vec<Option<f64>>)]) -> String {
    let mut columns: Vec<String> = vec!["trial".to_string()];
    columns.extend(results[0].scores.iter().map(|(m, _)| m.key().to_string()));
    columns.extend(others.iter().map(|(heading, _)| format!("[{heading}]")));
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut sums = vec![0.0; columns.len() - 1];
    let mut counts = vec![0usize; columns.len() - 1];
    for (i, result) in results.iter().enumerate() {
        let mut values: Vec<Option<f64>> = result.scores.iter().map(|(_, v)| Some(*v)).collect();
        values.extend(others.iter().map(|(_, column)| column[i]));
        let mut row = vec![result.trial.clone()];
        for (j, value) in values.iter().enumerate() {
            if let Some(v) = value {
                sums[j] += v;
                counts[j] += 1;
            }
            row.push(value.map_or("–".to_string(), |v| format!("{v:.2}")));
        }
        rows.push(row);
    }
    let mut mean = vec![format!("mean of {}", results.len())];
    mean.extend(sums.iter().zip(&counts).map(|(s, &c)| if c > 0 { format!("{:.2}", s / c as f64) } else { "–".into() }));
    rows.push(mean);
    let widths: Vec<usize> = (0..columns.len())
        .map(|j| rows.iter().map(|r| r[j].chars().count()).chain([columns[j].chars().count()]).max().unwrap_or(0))
        .collect();
    let mut text =
        String::from("Attitude error RMSE against the truth, in ° (movement phase); [bracketed] columns are from the folder's README\n");
    for row in std::iter::once(&columns).chain(rows.iter()) {
        for (j, cell) in row.iter().enumerate() {
            let fill = widths[j] - cell.chars().count();
            if j == 0 {
                let _ = write!(text, "{cell}{}", " ".repeat(fill));
            } else {
                let _ = write!(text, "  {}{cell}", " ".repeat(fill));
            }
        }
        text.push('\n');
    }
    text
}
