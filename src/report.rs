//! The lab report: one self-contained HTML file to hand in. It holds the
//! captures and their roles, the settings, the methods with their formulas,
//! and then every section of the results with its charts (as embedded
//! images, which the page passes in) and its tables; it prints on A4.

use std::fmt::Write;

use crate::estimators::Method;
use crate::tables::{Table, SECTIONS};
use crate::workspace::{CalibrationChoice, Workspace};
use crate::Result;

/// Text made safe inside HTML elements and attributes.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// Only images the page drew itself, embedded: nothing is fetched when the
/// report is opened.
fn is_embedded_image(source: &str) -> bool {
    source.starts_with("data:image/png;base64,") && source[22..].bytes().all(|b| b.is_ascii_alphanumeric() || b"+/=".contains(&b))
}

fn push_table(html: &mut String, table: &Table) {
    let _ = write!(html, "<table data-table=\"{}\"><caption>{}</caption><thead><tr>", escape(table.id), escape(&table.title));
    for column in &table.columns {
        let _ = write!(html, "<th scope=\"col\">{}</th>", escape(column));
    }
    html.push_str("</tr></thead><tbody>");
    for row in &table.rows {
        html.push_str("<tr>");
        for (i, cell) in row.iter().enumerate() {
            let tag = if i == 0 { "th scope=\"row\"" } else { "td" };
            let _ = write!(html, "<{tag}>{}</{}>", escape(cell), &tag[..2]);
        }
        html.push_str("</tr>");
    }
    html.push_str("</tbody></table>");
    if let Some(note) = &table.note {
        let _ = write!(html, "<p class=\"note\">{}</p>", escape(note));
    }
}

/// The settings in effect, as a table.
fn settings_table(workspace: &Workspace) -> Table {
    let settings = workspace.settings();
    let maps = settings.maps();
    let sensor = settings.corrected.sensor;
    let calibration = match workspace.calibration_choice() {
        CalibrationChoice::Auto => "auto: the latest rest capture from its source".to_string(),
        CalibrationChoice::Itself => "none: the analysed capture itself".to_string(),
        CalibrationChoice::Capture(_) => "chosen".to_string(),
    };
    let calibration = match workspace.calibration().and_then(|i| workspace.captures().get(i)) {
        Some(loaded) => format!("{} ({calibration})", loaded.capture.name),
        None if workspace.calibration_choice() == CalibrationChoice::Auto => {
            "the analysed capture itself (auto: no rest capture from its source)".to_string()
        }
        None => calibration,
    };
    let mut rows = vec![
        ("preset".to_string(), settings.preset.name().to_string()),
        ("calibration capture".to_string(), calibration),
        ("accelerometer map".to_string(), maps.accelerometer.to_string()),
        ("magnetometer map".to_string(), maps.magnetometer.to_string()),
        ("gyroscope map".to_string(), maps.gyroscope.to_string()),
        ("accelerometer scale (LSB/g)".to_string(), sensor.accelerometer_lsb_per_g.to_string()),
        ("magnetometer scale (LSB/gauss)".to_string(), sensor.magnetometer_lsb_per_gauss.to_string()),
        ("gyroscope scale (LSB per °/s)".to_string(), sensor.gyroscope_lsb_per_deg_s.to_string()),
        ("Euler sequence".to_string(), settings.corrected.euler_sequence.name().to_string()),
        ("methods shown".to_string(), workspace.shown_methods().iter().map(|m| m.label()).collect::<Vec<_>>().join(", ")),
    ];
    rows.extend(settings.corrected.methods.changes().map(|(method, name, value)| (format!("{method}.{name}"), value.to_string())));
    // So that a reader can compute the same results from the same files.
    if let Ok(command) = workspace.results_command() {
        rows.push(("the same results from the command line".to_string(), command));
    }
    Table::from_rows("settings", "Settings", &["setting", "value"], rows.into_iter().map(|(name, value)| vec![name, value]).collect())
}

/// The captures loaded, with their roles and the one analysed.
fn captures_table(workspace: &Workspace) -> Table {
    let selected = workspace.selected();
    let rows = workspace
        .captures()
        .iter()
        .enumerate()
        .map(|(i, loaded)| {
            vec![
                loaded.capture.name.clone(),
                loaded.role.to_string(),
                loaded.capture.len().to_string(),
                format!("{:.2}", loaded.capture.duration_s()),
                if selected == Some(i) { "yes".to_string() } else { String::new() },
                loaded.truth.as_ref().map(|t| t.name.clone()).unwrap_or_default(),
            ]
        })
        .collect();
    Table::from_rows("captures", "Captures", &["capture", "role", "rows", "duration (s)", "analysed", "truth"], rows)
}

/// The methods, each with what it does and its formula.
fn methods_table() -> Table {
    let rows = Method::all()
        .iter()
        .map(|m| {
            let info = m.info();
            vec![info.label.to_string(), info.description.to_string(), info.formula.to_string()]
        })
        .collect();
    Table::from_rows("methods", "Methods", &["method", "what it does", "formula"], rows)
}

/// The report as one HTML file. `images` are the charts the page drew, as
/// `(chart key, PNG data URL)`; a chart without one is named but not shown.
pub fn lab_report_html(workspace: &mut Workspace, images: &[(String, String)]) -> Result<String> {
    let tables = workspace.tables()?;
    let charts = workspace.charts();
    let analysed = workspace.selected().and_then(|i| workspace.captures().get(i)).map(|c| c.capture.name.clone()).unwrap_or_default();
    let mut html = String::new();
    let _ = write!(
        html,
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Attitude Lab report — {name}</title><style>{STYLE}</style></head><body>\
         <h1>Attitude Lab report — {name}</h1><p class=\"lead\">IMU attitude from a SparkFun 9DOF Sensor Stick (ADXL345, HMC5883L, ITG-3200), \
         analysed in the browser by Attitude Lab. Angles in degrees; times in seconds.</p>",
        name = escape(&analysed)
    );
    html.push_str("<section><h2>Captures and settings</h2>");
    push_table(&mut html, &captures_table(workspace));
    push_table(&mut html, &settings_table(workspace));
    push_table(&mut html, &methods_table());
    html.push_str("</section>");
    for (key, title) in SECTIONS {
        let section_charts: Vec<_> = charts.iter().filter(|c| c.section() == key).collect();
        let section_tables: Vec<_> = tables.iter().filter(|t| t.section == key).collect();
        if section_charts.is_empty() && section_tables.is_empty() {
            continue;
        }
        let _ = write!(html, "<section data-section=\"{key}\"><h2>{}</h2>", escape(title));
        for chart in section_charts {
            let chart_key = chart.key();
            let _ = write!(html, "<figure data-chart=\"{}\"><figcaption>{}</figcaption>", escape(&chart_key), escape(&chart.title()));
            match images.iter().find(|(k, _)| *k == chart_key).map(|(_, source)| source) {
                Some(source) if is_embedded_image(source) => {
                    let _ = write!(html, "<img alt=\"{} chart\" src=\"{source}\">", escape(&chart.title()));
                }
                _ => html.push_str("<p class=\"note\">(not drawn)</p>"),
            }
            html.push_str("</figure>");
        }
        for table in section_tables {
            push_table(&mut html, table);
        }
        html.push_str("</section>");
    }
    html.push_str("</body></html>\n");
    Ok(html)
}

/// Screen and A4 print styles: tables shrink to fit a page's width.
const STYLE: &str = "body{font:11pt/1.4 system-ui,sans-serif;color:#111;max-width:60rem;margin:1.5rem auto;padding:0 1rem}\
h1{font-size:17pt;margin:0 0 .3rem}h2{font-size:13pt;margin:1.2rem 0 .4rem;border-bottom:1px solid #ccc}.lead{color:#444;margin:0 0 1rem}\
table{border-collapse:collapse;margin:.4rem 0 .8rem;font-size:9pt;font-variant-numeric:tabular-nums;max-width:100%}\
caption{text-align:left;font-weight:600;padding:.2rem 0}th,td{border:1px solid #ccc;padding:.15rem .4rem;text-align:left;vertical-align:top}\
td{text-align:right}.note{color:#444;font-size:9pt;margin:.2rem 0 .6rem}figure{margin:.5rem 0 1rem}figcaption{font-weight:600;margin-bottom:.2rem}\
img{max-width:100%;height:auto;border:1px solid #ddd}\
table[data-table=methods] td,table[data-table=settings] td,table[data-table=captures] td{text-align:left}\
@page{size:A4;margin:14mm}@media print{body{margin:0;max-width:none;font-size:10pt}table{font-size:8pt}\
figure,table,tr{break-inside:avoid}h2{break-after:avoid}}";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::{simulate_lab, SimulatorSettings};

    #[test]
    fn the_report_holds_every_table_embeds_only_page_images_and_escapes_text() {
        let mut workspace = Workspace::new();
        for simulated in simulate_lab(1, &SimulatorSettings::default()) {
            workspace.add(simulated.capture);
        }
        let mut odd = simulate_lab(2, &SimulatorSettings::default()).remove(0).capture;
        odd.name = "<b>rest & co</b>.csv".to_string();
        workspace.add(odd);
        let png = "data:image/png;base64,iVBORw0KGgo=".to_string();
        let images = vec![("sensors".to_string(), png.clone()), ("comparison".to_string(), "https://example.org/x.png".to_string())];
        let html = lab_report_html(&mut workspace, &images).unwrap();

        for table in workspace.tables().unwrap() {
            assert!(html.contains(&format!("<table data-table=\"{}\">", table.id)), "{}", table.id);
        }
        for id in ["captures", "settings", "methods"] {
            assert!(html.contains(&format!("<table data-table=\"{id}\">")), "{id}");
        }
        for method in Method::all() {
            assert!(html.contains(&escape(method.info().formula)), "{}", method.key());
        }
        assert_eq!(html.matches("<img ").count(), 1);
        assert!(html.contains(&format!("src=\"{png}\"")));
        assert!(!html.contains("example.org"), "an outside address must not be embedded");
        assert!(html.contains("&lt;b&gt;rest &amp; co&lt;/b&gt;.csv") && !html.contains("<b>rest"));
        // The command that computes these results, the odd rest capture
        // (the latest) calibrating, quoted for a shell and escaped here.
        let command = workspace.results_command().unwrap();
        assert_eq!(
            command,
            "attitude-lab analyze sim_motion.csv --calibration '<b>rest & co</b>.csv' --out sim_motion_corrected_results.csv"
        );
        assert!(html.contains(&format!("<td>{}</td>", escape(&command))), "{command}");
        // Every chart of the page is named, drawn or not.
        for chart in workspace.charts() {
            assert!(html.contains(&format!("<figure data-chart=\"{}\">", chart.key())), "{}", chart.key());
        }
    }
}
