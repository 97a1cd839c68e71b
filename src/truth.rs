//! Ground truth from a reference system (optical motion capture, a
//! turntable) and the score of an attitude series against it.
//!
//! **Truth file.** CSV with a header naming at least `qw,qx,qy,qz` (the
//! true attitude as a unit quaternion, body → the truth's own frame) and
//! optionally `t_s` and `movement` (1 in the movement phase, 0 at rest;
//! without it every row counts). One row per capture row; rows without truth
//! hold `nan`.
//!
//! **Score** (the BROAD benchmark's): let `i0` be the first row with finite
//! truth; re-base the estimate there, `r_i = q_i0⁻¹ ⊗ q_i`, and the truth
//! likewise, so that a constant offset between the two reference frames
//! cancels. The error of row i is the angle of the rotation between `r_i`
//! and `t_i`, `e_i = 4·asin(min(|r_i − t_i|, |r_i + t_i|)/2)`; the score is
//! the RMSE of `e_i` over the rows in the movement phase with finite truth
//! and estimate. The error splits into heading (about the vertical at `i0`)
//! and inclination as in [`crate::compare::heading_inclination`].

use nalgebra::{Quaternion, Unit, UnitQuaternion, Vector3};

use crate::attitude::Attitudes;
use crate::capture::parse::quote;
use crate::compare::heading_inclination;
use crate::error::{Error, Location, Result};
use crate::estimators::Method;
use crate::presets::corrected::CorrectedAnalysis;
use crate::stats;

/// A truth file, parsed.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// The file's name.
    pub name: String,
    /// The true attitude per row (`None` where the file has `nan`).
    pub attitudes: Vec<Option<UnitQuaternion<f64>>>,
    /// Whether each row is in the movement phase (all true without the column).
    pub movement: Vec<bool>,
}

/// One method's score against the truth, in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct Score {
    /// Root mean square of the error: the benchmark's score.
    pub rmse_deg: f64,
    /// Median error.
    pub median_deg: f64,
    /// Largest error.
    pub max_deg: f64,
    /// RMSE of the heading part (about the vertical).
    pub heading_rmse_deg: f64,
    /// RMSE of the inclination part.
    pub inclination_rmse_deg: f64,
    /// Rows scored.
    pub samples: usize,
    /// The error at every row, NaN where it is not scored.
    pub errors_deg: Vec<f64>,
    /// Its heading part at every row, NaN where it is not scored.
    pub heading_deg: Vec<f64>,
}

/// The bytes of a file's start that [`looks_like_truth`] looks at.
pub const TRUTH_HEAD_BYTES: usize = 4096;

/// Whether `bytes` look like a truth file: the first line that is not a
/// comment (within the first [`TRUTH_HEAD_BYTES`]) names the column `qw`.
pub fn looks_like_truth(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(TRUTH_HEAD_BYTES)];
    let text = String::from_utf8_lossy(head);
    text.lines()
        .map(|l| l.trim_start_matches('\u{feff}').trim())
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .is_some_and(|l| l.split(',').any(|c| c.trim().eq_ignore_ascii_case("qw")))
}

/// The memory a truth holds for each of its rows, in bytes.
pub const TRUTH_BYTES_A_ROW: usize = std::mem::size_of::<Option<UnitQuaternion<f64>>>() + std::mem::size_of::<bool>();

impl Truth {
    /// The memory it holds, room made for more included, in bytes.
    pub fn held_bytes(&self) -> usize {
        self.attitudes.capacity() * std::mem::size_of::<Option<UnitQuaternion<f64>>>() + self.movement.capacity()
    }
}

/// Parses a truth file: header with `qw,qx,qy,qz` (and optionally
/// `movement`), one row per capture row.
pub fn parse_truth(name: &str, bytes: &[u8]) -> Result<Truth> {
    parse_truth_rows(name, bytes, None)
}

/// [`parse_truth`] for a capture of `rows` rows, when known: room for them
/// made once, and a row past them an error naming its line (a file of
/// 300 MB of short rows, read whole, held five times its size and more).
pub fn parse_truth_rows(name: &str, bytes: &[u8], rows: Option<usize>) -> Result<Truth> {
    let text = std::str::from_utf8(bytes).map_err(|error| {
        let line = bytes[..error.valid_up_to()].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        Error::Parse { location: Location { file: name.to_string(), line, column: None, field: None }, message: "not UTF-8 text".into() }
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let at = |line: usize, column: Option<usize>, message: String| Error::Parse {
        location: Location { file: name.to_string(), line: line as u64 + 1, column, field: None },
        message,
    };
    let (header_line, header) = lines.next().ok_or_else(|| at(0, None, "the truth file is empty".into()))?;
    // Before a line is split: a line of a million commas would be a million cells.
    let check_length = |index: usize, line: &str| crate::capture::check_line_length(name, index as u64 + 1, line.len());
    check_length(header_line, header)?;
    let columns: Vec<String> = header.split(',').map(|c| c.trim().to_ascii_lowercase()).collect();
    let find = |wanted: &str| columns.iter().position(|c| c == wanted);
    let mut quaternion = [0usize; 4];
    for (slot, wanted) in quaternion.iter_mut().zip(["qw", "qx", "qy", "qz"]) {
        *slot = find(wanted).ok_or_else(|| {
            at(header_line, None, format!("the header needs columns qw,qx,qy,qz (and optionally movement); found {}", quote(header)))
        })?;
    }
    let movement_column = find("movement");
    let room = rows.unwrap_or(0);
    let mut truth = Truth { name: name.to_string(), attitudes: Vec::with_capacity(room), movement: Vec::with_capacity(room) };
    for (index, line) in lines {
        check_length(index, line)?;
        if rows.is_some_and(|rows| truth.attitudes.len() == rows) {
            return Err(at(index, None, format!("a truth row past the capture's {room} rows: a truth file needs one row per capture row")));
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let number = |column: usize| -> Result<f64> {
            let cell = cells.get(column).ok_or_else(|| at(index, Some(column + 1), format!("expected {} columns", columns.len())))?;
            cell.parse::<f64>()
                .map_err(|_| at(index, Some(column + 1), format!("{} in column {} is not a number", quote(cell), columns[column])))
        };
        let q = quaternion.map(&number);
        let mut values = [0.0; 4];
        for (value, q) in values.iter_mut().zip(q) {
            *value = q?;
        }
        let attitude = if values.iter().all(|v| v.is_finite()) {
            let q = Quaternion::new(values[0], values[1], values[2], values[3]);
            if (q.norm() - 1.0).abs() > 1e-3 {
                return Err(at(index, Some(quaternion[0] + 1), format!("the quaternion's norm is {:.6}, not 1", q.norm())));
            }
            Some(unit(q))
        } else {
            None
        };
        let moving = match movement_column {
            Some(column) => {
                let value = number(column)?;
                value.is_finite() && value != 0.0
            }
            None => true,
        };
        truth.attitudes.push(attitude);
        truth.movement.push(moving);
    }
    Ok(truth)
}

/// `q` (of norm within 10⁻³ of 1) as a unit quaternion: normalised, unless
/// it already is to within rounding. Normalising a normalised quaternion can
/// move its last bit, and a truth written back (in a saved workspace) and
/// read again must give the same numbers each time.
fn unit(q: Quaternion<f64>) -> UnitQuaternion<f64> {
    if (q.norm_squared() - 1.0).abs() <= 4.0 * f64::EPSILON {
        UnitQuaternion::new_unchecked(q)
    } else {
        UnitQuaternion::from_quaternion(q)
    }
}

/// Scores `estimate` (body → its reference frame, one per row) against
/// `truth`; `up` is the vertical in the estimate's reference frame, for the
/// heading / inclination split.
pub fn score(estimate: &Attitudes, truth: &Truth, up: &Unit<Vector3<f64>>) -> Result<Score> {
    if estimate.len() != truth.attitudes.len() {
        return Err(Error::Analysis(format!(
            "{}: {} truth rows for {} capture rows; the truth needs one row per capture row",
            truth.name,
            truth.attitudes.len(),
            estimate.len()
        )));
    }
    let start = truth
        .attitudes
        .iter()
        .position(Option::is_some)
        .ok_or_else(|| Error::Analysis(format!("{}: no row has a finite truth quaternion", truth.name)))?;
    let (truth_start, estimate_start) = (truth.attitudes[start].unwrap_or_default(), estimate.at(start));
    // The vertical in the frame both are re-based to (the body at `start`).
    let vertical = Unit::new_normalize(estimate_start.inverse() * up.into_inner());
    let mut errors_deg = vec![f64::NAN; estimate.len()];
    let mut heading_deg = vec![f64::NAN; estimate.len()];
    let (mut scored, mut headings, mut inclinations) = (Vec::new(), Vec::new(), Vec::new());
    for (i, (q, t)) in estimate.iter().zip(&truth.attitudes).enumerate() {
        let Some(t) = t else { continue };
        let r = estimate_start.inverse() * q;
        let t = truth_start.inverse() * t;
        let (a, b) = (r.into_inner().coords, t.into_inner().coords);
        let distance = (a - b).norm().min((a + b).norm());
        let error = (4.0 * (distance / 2.0).min(1.0).asin()).to_degrees();
        if !error.is_finite() || !truth.movement[i] {
            continue;
        }
        errors_deg[i] = error;
        scored.push(error);
        let (heading, inclination) = heading_inclination(&r, &t, &vertical);
        headings.push(heading.to_degrees());
        heading_deg[i] = heading.to_degrees();
        inclinations.push(inclination.to_degrees());
    }
    if scored.is_empty() {
        return Err(Error::Analysis(format!("{}: no row in the movement phase has both truth and estimate", truth.name)));
    }
    let rms = |values: &[f64]| (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt();
    let rmse_deg = rms(&scored);
    let max_deg = stats::min_max(&scored).1;
    Ok(Score {
        rmse_deg,
        median_deg: stats::median_in_place(&mut scored),
        max_deg,
        heading_rmse_deg: rms(&headings),
        inclination_rmse_deg: rms(&inclinations),
        samples: scored.len(),
        errors_deg,
        heading_deg,
    })
}

/// The reference vertical for [`score`] when the estimate's frame has "up" along z.
pub fn z_up() -> Unit<Vector3<f64>> {
    Vector3::z_axis()
}

/// Every method of a corrected analysis scored against `truth`, in the table's order.
pub fn score_methods(analysis: &CorrectedAnalysis, truth: &Truth) -> Result<Vec<(Method, Score)>> {
    analysis.methods.iter().map(|result| Ok((result.method, score(&result.attitudes, truth, &analysis.reference.accelerometer)?))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn truth_of(attitudes: &[UnitQuaternion<f64>]) -> Truth {
        Truth { name: "t.csv".into(), attitudes: attitudes.iter().map(|q| Some(*q)).collect(), movement: vec![true; attitudes.len()] }
    }

    #[test]
    fn a_constant_frame_offset_cancels_and_a_heading_error_is_measured() {
        let truth: Vec<UnitQuaternion<f64>> = (0..100).map(|k| UnitQuaternion::from_euler_angles(0.01 * k as f64, 0.2, 0.0)).collect();
        let offset = UnitQuaternion::from_euler_angles(0.5, -1.0, 2.0);
        let estimate: Vec<UnitQuaternion<f64>> = truth.iter().map(|q| offset * q).collect();
        let score = score(&estimate.as_slice().into(), &truth_of(&truth), &z_up()).unwrap();
        assert!(score.rmse_deg < 1e-6, "{}", score.rmse_deg);
        // A 3° heading error (about the estimate's vertical) from row 1 on.
        let yawed: Vec<UnitQuaternion<f64>> = truth
            .iter()
            .enumerate()
            .map(|(k, q)| if k == 0 { *q } else { UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 3f64.to_radians()) * q })
            .collect();
        let score = super::score(&yawed.as_slice().into(), &truth_of(&truth), &z_up()).unwrap();
        // Within what keeping the attitudes packed leaves (about 1e-7 °).
        assert_relative_eq!(score.max_deg, 3.0, epsilon = 1e-6);
        assert_relative_eq!(score.heading_rmse_deg, score.rmse_deg, epsilon = 1e-6);
        assert!(score.inclination_rmse_deg < 1e-6);
        assert_relative_eq!(score.rmse_deg, 3.0 * (99.0f64 / 100.0).sqrt(), epsilon = 1e-6);
    }

    #[test]
    fn truth_files_name_the_line_of_a_bad_cell() {
        let text = "t_s,qw,qx,qy,qz,movement\n0,1,0,0,0,0\n0.1,nan,nan,nan,nan,1\n0.2,1,x,0,0,1\n";
        let error = parse_truth("t.csv", text.as_bytes()).unwrap_err().to_string();
        assert!(error.contains("t.csv") && error.contains('4') && error.contains("qx"), "{error}");
        let good = parse_truth("t.csv", b"t_s,qw,qx,qy,qz,movement\n0,1,0,0,0,0\n0.1,nan,nan,nan,nan,1\n").unwrap();
        assert_eq!(good.attitudes.len(), 2);
        assert!(good.attitudes[1].is_none() && !good.movement[0] && good.movement[1]);
    }

    #[test]
    fn a_truth_read_back_as_written_keeps_its_bits_and_an_off_unit_one_is_normalised() {
        let error = parse_truth("t.csv", b"qw,qx,qy,qz\n1,0,0,0\n2,0,0,0\n").unwrap_err().to_string();
        assert!(error.contains("line 3") && error.contains("norm is 2.000000"), "{error}");
        // The row a fuzzer found in a saved workspace: normalised when read,
        // it then moved by a bit each time it was written back and read.
        let first = parse_truth("t.csv", b"qw,qx,qy,qz\n0.7071067818165476,0,0,-0.7071067811865476\n").unwrap();
        let q = first.attitudes[0].unwrap();
        assert_relative_eq!(q.norm(), 1.0, epsilon = 4.0 * f64::EPSILON);
        assert!(q.w < 0.7071067818165476, "normalised");
        let mut written = q.coords;
        for _ in 0..3 {
            let text = format!("qw,qx,qy,qz\n{},{},{},{}\n", written.w, written.x, written.y, written.z);
            let again = parse_truth("t.csv", text.as_bytes()).unwrap().attitudes[0].unwrap();
            assert_eq!(again.coords, q.coords);
            written = again.coords;
        }
    }

    #[test]
    fn a_line_longer_than_a_line_may_take_is_refused_by_its_number() {
        let long = ",".repeat(crate::capture::parse::MAX_LINE_BYTES + 1);
        let refused = |text: String| parse_truth("t.truth.csv", text.as_bytes()).unwrap_err().to_string();
        assert!(refused(format!("# made by hand\nqw,qx,qy,qz{long}\n1,0,0,0\n"))
            .starts_with("t.truth.csv: line 2: the line is longer than the 64 KB"));
        assert!(
            refused(format!("qw,qx,qy,qz\n1,0,0,0\n1,0,0,0{long}\n")).starts_with("t.truth.csv: line 3: the line is longer than the 64 KB")
        );
        // A comment, skipped unread, may be as long as it is.
        assert_eq!(parse_truth("t.truth.csv", format!("#{long}\nqw,qx,qy,qz\n1,0,0,0\n").as_bytes()).unwrap().attitudes.len(), 1);
    }

    #[test]
    fn a_truth_for_a_known_number_of_rows_has_room_for_them_once_and_refuses_a_row_past_them() {
        let text = "# by hand\nqw,qx,qy,qz\n1,0,0,0\n1,0,0,0\n1,0,0,0\n";
        let truth = parse_truth_rows("t.truth.csv", text.as_bytes(), Some(3)).unwrap();
        assert_eq!(truth, parse_truth("t.truth.csv", text.as_bytes()).unwrap());
        assert_eq!((truth.attitudes.capacity(), truth.movement.capacity()), (3, 3));
        assert_eq!(truth.held_bytes(), 3 * TRUTH_BYTES_A_ROW);
        let error = parse_truth_rows("t.truth.csv", text.as_bytes(), Some(2)).unwrap_err().to_string();
        assert_eq!(error, "t.truth.csv: line 5: a truth row past the capture's 2 rows: a truth file needs one row per capture row");
    }
}
