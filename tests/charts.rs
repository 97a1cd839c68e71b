//! Every chart function drawn into an SVG string: titles, axes with units,
//! legends, the data lines in their colours, gimbal-lock shading.
#![cfg(not(target_arch = "wasm32"))]

use attitude_lab::plot::{
    draw_comparison, draw_interference, draw_method, draw_report_comparison, draw_report_method, draw_sensors, ChartStyle, ReportMethod,
};
use attitude_lab::presets::corrected::{self, CorrectedSettings, Method};
use attitude_lab::presets::report::{self, ReportSettings};
use attitude_lab::sensor::SensorModel;
use attitude_lab::simulate::{simulate_lab, SimulatedCapture, SimulatorSettings};
use plotters::prelude::*;

fn svg<T>(draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> T) -> String {
    let mut text = String::new();
    {
        let area = SVGBackend::with_string(&mut text, (1000, 700)).into_drawing_area();
        draw(&area);
        area.present().unwrap();
    }
    text
}

fn lab() -> Vec<SimulatedCapture> {
    simulate_lab(1, &SimulatorSettings::default())
}

/// Polylines with at least two points drawn in this colour (plotters writes upper-case hex).
fn lines_in(svg: &str, color: &str) -> usize {
    let stroke = format!("stroke=\"{color}\"");
    svg.split("<polyline")
        .skip(1)
        .map(|element| element.split("/>").next().unwrap_or(""))
        .filter(|element| element.contains(&stroke))
        .filter(|element| element.split("points=\"").nth(1).is_some_and(|p| p.split(' ').count() >= 2))
        .count()
}

fn assert_axes(svg: &str) {
    assert!(svg.contains("time (s)"), "no time axis");
    assert!(svg.matches("<text").count() > 10, "too few labels");
}

#[test]
fn sensors_chart_has_three_panels_with_units_and_xyz_lines() {
    let lab = lab();
    let svg = svg(|area| draw_sensors(area, &lab[3].capture, &SensorModel::default(), &ChartStyle::default()).unwrap());
    assert_axes(&svg);
    for text in [
        "sim_motion.csv — accelerometer",
        "sim_motion.csv — magnetometer",
        "sim_motion.csv — gyroscope",
        "specific force (g)",
        "field (gauss)",
        "rate (°/s)",
    ] {
        assert!(svg.contains(text), "missing {text}");
    }
    // x, y and z in each of the three panels (plus the legend samples).
    for color in ["#D62728", "#2CA02C", "#1F77B4"] {
        assert!(lines_in(&svg, color) >= 3, "{color}: {}", lines_in(&svg, color));
    }
}

#[test]
fn method_charts_shade_gimbal_lock_during_the_pitch_swing() {
    let lab = lab();
    let analysis = corrected::analyze(&lab[3].capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
    for &method in Method::all() {
        let svg = svg(|area| draw_method(area, &analysis, method, &ChartStyle::default()).unwrap());
        assert_axes(&svg);
        assert!(svg.contains("angle (°)"));
        assert!(svg.contains("roll") && svg.contains("pitch") && svg.contains("yaw"), "{method}");
        assert!(lines_in(&svg, "#2CA02C") >= 1, "{method}");
        if method.key() != "trapz" {
            assert!(svg.contains("near gimbal lock"), "{method}");
            assert!(svg.contains("fill=\"#FFAA00\""), "{method}: no shading");
        }
    }
}

#[test]
fn a_rest_capture_has_no_gimbal_lock_shading() {
    let lab = lab();
    let analysis = corrected::analyze(&lab[0].capture, None, &CorrectedSettings::default()).unwrap();
    let svg = svg(|area| draw_method(area, &analysis, method("strapdown"), &ChartStyle::default()).unwrap());
    assert!(!svg.contains("near gimbal lock"));
}

#[test]
fn comparison_overlays_the_shown_methods_per_axis() {
    let lab = lab();
    let analysis = corrected::analyze(&lab[3].capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
    let svg = svg(|area| draw_comparison(area, &analysis, Method::all(), &ChartStyle::default()).unwrap());
    for text in ["roll, every method", "pitch, every method", "yaw, every method", "TRIAD", "Strapdown", "Trapezoid (per axis)"] {
        assert!(svg.contains(text), "missing {text}");
    }
    // Strapdown's dark line in each of three panels; the quaternion dashed.
    assert!(lines_in(&svg, "#282828") >= 3);
    assert!(svg.contains("#2CA02C"));
    let only = svg_only(&analysis);
    assert!(!only.contains("Strapdown") && only.contains("TRIAD"));
}

fn svg_only(analysis: &corrected::CorrectedAnalysis) -> String {
    svg(|area| draw_comparison(area, analysis, &[method("triad")], &ChartStyle::default()).unwrap())
}

#[test]
fn report_charts_use_the_reports_names() {
    let lab = lab();
    let analysis = report::analyze(&lab[3].capture, None, &ReportSettings::default()).unwrap();
    for (method, expected) in [
        (ReportMethod::Triad, "TRIAD (report"),
        (ReportMethod::Trapezoid, "trapezoid (report)"),
        (ReportMethod::Quaternion, "quaternion (report"),
    ] {
        let svg = svg(|area| draw_report_method(area, &analysis, method, &ChartStyle::default()).unwrap());
        assert_axes(&svg);
        assert!(svg.contains(expected), "{expected}");
    }
    let comparison = svg(|area| draw_report_comparison(area, &analysis, &ChartStyle::default()).unwrap());
    for text in ["theta", "phi", "psi", "rad2deg(q1)", "rad2deg(q3)"] {
        assert!(comparison.contains(text), "missing {text}");
    }
}

#[test]
fn interference_grid_shows_every_capture_for_every_sensor() {
    let lab = lab();
    let captures = [&lab[0].capture, &lab[1].capture, &lab[2].capture];
    let svg = svg(|area| draw_interference(area, &captures, &SensorModel::default(), &ChartStyle::default()).unwrap());
    for name in ["sim_rest.csv", "sim_phone.csv", "sim_clap.csv"] {
        for sensor in ["accelerometer", "magnetometer", "gyroscope"] {
            assert!(svg.contains(&format!("{name} — {sensor}")), "missing {name} {sensor}");
        }
    }
}

#[test]
fn a_long_capture_is_drawn_decimated() {
    let settings = SimulatorSettings { samples: 100_000, ..Default::default() };
    let long = attitude_lab::simulate::simulate(attitude_lab::simulate::Scenario::Rest, 1, &settings);
    let svg = svg(|area| draw_sensors(area, &long.capture, &SensorModel::default(), &ChartStyle::default()).unwrap());
    // Nine lines of at most 2000 points each, not 900 000.
    let points: usize = svg.split("points=\"").skip(1).map(|rest| rest.split('"').next().unwrap().split(' ').count()).sum();
    assert!(points < 9 * 2100, "{points}");
}

/// The method with this key.
fn method(key: &str) -> Method {
    Method::from_key(key).unwrap_or_else(|| panic!("no method {key}"))
}

#[test]
fn the_live_board_follows_the_latest_attitude_by_the_live_method_and_triad() {
    use attitude_lab::attitude::{EulerAngles, EulerSequence};
    use attitude_lab::live::{LiveSettings, LiveStream};
    use attitude_lab::plot::draw_live_board;
    use attitude_lab::simulate::{simulate, Scenario};
    let simulated = simulate(Scenario::Motion, 3, &SimulatorSettings::default());
    let text = simulated.lab_format();
    let lines: Vec<&str> = text.lines().collect();
    let mut live = LiveStream::new(LiveSettings::default());
    // Before it settles there is nothing to show but a blank view.
    let blank = svg(|area| draw_live_board(area, &live, &ChartStyle::default()).unwrap());
    assert!(!blank.contains("<polygon"));
    let mut details = Vec::new();
    for part in [&lines[..300], &lines[300..500]] {
        live.feed(format!("{}\n", part.join("\n")).as_bytes(), 0.0);
        let svg = svg(|area| draw_live_board(area, &live, &ChartStyle::default()).unwrap()).replace('\n', "");
        let latest = live.points().last().unwrap();
        for (label, attitude) in
            [(live.settings().method.label(), latest.estimate.unwrap()), (Method::triad().label(), latest.triad.unwrap())]
        {
            let [roll, pitch, yaw] = EulerAngles::from_quaternion(&attitude, EulerSequence::ZyxYawPitchRoll).degrees();
            let detail = format!("t = {:.2} s: roll {roll:.1}°, pitch {pitch:.1}°, yaw {yaw:.1}°", latest.time_s);
            assert!(svg.contains(&format!(">{label} (live)</text>")), "{label}");
            assert!(svg.contains(&detail), "{detail}");
            details.push(detail);
        }
        assert!(svg.matches("<polygon").count() >= 8);
    }
    // Later samples, another pose.
    assert_ne!(details[0], details[2]);
}
