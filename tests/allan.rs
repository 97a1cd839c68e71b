//! The Allan deviation against the reference output of AllanTools on the
//! lab's rest capture.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use attitude_lab::allan::allan_deviation;

#[test]
fn the_gyroscope_deviation_matches_allantools_on_the_rest_capture() {
    let Some(capture) = common::real_capture("data_parada.txt") else { return };
    let reference = common::real_data_dir().join("reference/data_parada.gyro_oadev.csv");
    let Ok(text) = std::fs::read_to_string(&reference) else {
        eprintln!("SKIPPED: {} is absent", reference.display());
        return;
    };
    let points = allan_deviation(&capture, &Default::default()).unwrap();
    let rows: Vec<Vec<f64>> = text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(points.len(), rows.len(), "averaging times 1, 2, 4, … up to (N − 1)/2");
    for (point, row) in points.iter().zip(&rows) {
        assert!((point.tau_s - row[0]).abs() <= 1e-12 * row[0], "τ {} vs {}", point.tau_s, row[0]);
        assert_eq!(point.terms as f64, row[4], "terms at τ {}", row[0]);
        for axis in 0..3 {
            let relative = (point.deviation[axis] - row[1 + axis]).abs() / row[1 + axis];
            assert!(relative <= 1e-9, "τ {}, axis {axis}: {} vs {} ({relative:e})", row[0], point.deviation[axis], row[1 + axis]);
        }
    }
}
