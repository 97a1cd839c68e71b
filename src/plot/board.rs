//! The board in 3D at one instant: the Arduino UNO with the Sensor Stick on
//! it, turned by an attitude, with its body axes and the reference frame's.
//!
//! The model is schematic, in mm, in a board frame: the UNO's board
//! (68.6 × 53.3 mm) lies in the x-y plane with its long side along x and its
//! USB socket and power jack on the −x edge; the stick (35 × 9.7 mm, long
//! side along x) stands 10 mm above it on its headers, chips up (+z). The
//! accelerometer chip lies flat on the stick, face up, so the board frame is
//! the accelerometer chip's x and z axes as the axis map puts them in the body
//! frame (the gyroscope's axes; with the default map the chips face the
//! body's −z). The view is orthographic, from above the reference frame's
//! south-east: "up" is the reference direction of the specific force at rest
//! and "north" the horizontal part of the magnetic field, so the board is
//! seen as it stood on the bench at the start.

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{chart_error, ChartStyle, AXIS_COLORS};
use crate::error::Result;

/// One attitude to show.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardPose {
    /// The method's name, shown above its view.
    pub label: String,
    /// Body → reference.
    pub attitude: UnitQuaternion<f64>,
    /// A line under the label (the time and angles), or empty.
    pub detail: String,
}

/// The board frame (see the module's doc) in the body frame, from the
/// accelerometer's axis map: its chip's x and z axes as the map puts them,
/// completed to a rotation (a map that mirrors keeps z, the side the chips face).
pub fn board_mount(accelerometer: &crate::sensor::AxisMap) -> Rotation3<f64> {
    let x = accelerometer.apply(&Vector3::x());
    let z = accelerometer.apply(&Vector3::z());
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, z.cross(&x), z]))
}

/// Where the viewer stands, in the reference frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardCamera {
    /// Screen right, unit.
    right: Vector3<f64>,
    /// Screen up, unit.
    up: Vector3<f64>,
    /// Towards the viewer, unit: a point nearer the viewer has a larger
    /// component along it.
    toward_viewer: Vector3<f64>,
}

impl BoardCamera {
    /// A view from above the south-east of the frame whose physical up is
    /// `up` (the specific force at rest) and whose magnetic field is `field`
    /// (both in the reference frame). Falls back to z up and x north when
    /// the two are parallel or zero.
    pub fn new(up: Vector3<f64>, field: Vector3<f64>) -> BoardCamera {
        let up = Unit::try_new(up, 1e-9).unwrap_or_else(Vector3::z_axis);
        let horizontal = field - up.into_inner() * field.dot(&up);
        let north = Unit::try_new(horizontal, 1e-9)
            .or_else(|| Unit::try_new(Vector3::x() - up.into_inner() * up.x, 1e-9))
            .unwrap_or_else(Vector3::y_axis);
        let east = north.cross(&up);
        // South-east and 35° above the horizon.
        let toward_viewer =
            (-north.into_inner() * 0.8 + east * 0.6).normalize() * 35f64.to_radians().cos() + up.into_inner() * 35f64.to_radians().sin();
        let right = up.cross(&toward_viewer).normalize();
        let screen_up = toward_viewer.cross(&right);
        BoardCamera { right, up: screen_up, toward_viewer }
    }

    /// A reference-frame point on the screen: (right, up) and its depth
    /// (larger is nearer the viewer).
    pub fn project(&self, point: &Vector3<f64>) -> (f64, f64, f64) {
        (point.dot(&self.right), point.dot(&self.up), point.dot(&self.toward_viewer))
    }
}

/// A box of the model: its corners' ranges (mm, body frame) and colour.
struct Block {
    low: Vector3<f64>,
    high: Vector3<f64>,
    color: RGBColor,
}

/// The UNO, its sockets and the stick with its chips, in mm, body frame.
fn model() -> Vec<Block> {
    let block = |low: [f64; 3], high: [f64; 3], color: RGBColor| Block { low: Vector3::from(low), high: Vector3::from(high), color };
    vec![
        // The UNO's board, and its USB socket and power jack on the −x edge.
        block([-34.3, -26.65, -1.6], [34.3, 26.65, 0.0], RGBColor(0, 120, 140)),
        block([-40.6, 6.0, 0.0], [-24.6, 18.0, 11.0], RGBColor(190, 190, 195)),
        block([-36.6, -21.0, 0.0], [-22.6, -12.0, 11.0], RGBColor(40, 40, 40)),
        // The headers the stick stands on.
        block([-15.0, -1.3, 0.0], [15.0, 1.3, 10.0], RGBColor(30, 30, 30)),
        // The stick, and its three chips.
        block([-17.5, -4.85, 10.0], [17.5, 4.85, 11.6], RGBColor(200, 30, 40)),
        block([-13.0, -2.0, 11.6], [-8.0, 2.0, 12.6], RGBColor(25, 25, 25)),
        block([-2.0, -2.0, 11.6], [2.0, 2.0, 12.6], RGBColor(25, 25, 25)),
        block([8.0, -2.0, 11.6], [12.0, 2.0, 12.6], RGBColor(25, 25, 25)),
    ]
}

/// A face of a block: its four corners and outward normal, in the body frame.
fn faces(block: &Block) -> [([Vector3<f64>; 4], Vector3<f64>); 6] {
    let corner = |x: bool, y: bool, z: bool| {
        Vector3::new(
            if x { block.high.x } else { block.low.x },
            if y { block.high.y } else { block.low.y },
            if z { block.high.z } else { block.low.z },
        )
    };
    let c = |bits: [u8; 3]| corner(bits[0] == 1, bits[1] == 1, bits[2] == 1);
    [
        ([c([0, 0, 1]), c([1, 0, 1]), c([1, 1, 1]), c([0, 1, 1])], Vector3::z()),
        ([c([0, 0, 0]), c([0, 1, 0]), c([1, 1, 0]), c([1, 0, 0])], -Vector3::z()),
        ([c([1, 0, 0]), c([1, 1, 0]), c([1, 1, 1]), c([1, 0, 1])], Vector3::x()),
        ([c([0, 0, 0]), c([0, 0, 1]), c([0, 1, 1]), c([0, 1, 0])], -Vector3::x()),
        ([c([0, 1, 0]), c([0, 1, 1]), c([1, 1, 1]), c([1, 1, 0])], Vector3::y()),
        ([c([0, 0, 0]), c([1, 0, 0]), c([1, 0, 1]), c([0, 0, 1])], -Vector3::y()),
    ]
}

/// Length of the body axes' arrows, in mm; the reference axes are longer,
/// so their labels stay apart while the two frames agree.
const AXIS_MM: f64 = 46.0;
const REFERENCE_AXIS_MM: f64 = 58.0;

/// Draws each pose side by side (one or two, say the best estimate and
/// TRIAD), each with the reference frame's axes (grey, `x₀ y₀ z₀`) and the
/// board's body axes (red, green, blue: `x y z`).
pub fn draw_board<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    poses: &[BoardPose],
    camera: &BoardCamera,
    mount: &Rotation3<f64>,
    style: &ChartStyle,
) -> Result<()> {
    area.fill(&WHITE).map_err(chart_error)?;
    if poses.is_empty() {
        return Ok(());
    }
    for (part, pose) in area.split_evenly((1, poses.len())).iter().zip(poses) {
        draw_pose(part, pose, camera, mount, style)?;
    }
    Ok(())
}

fn draw_pose<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pose: &BoardPose,
    camera: &BoardCamera,
    mount: &Rotation3<f64>,
    style: &ChartStyle,
) -> Result<()> {
    let (width, height) = area.dim_in_pixel();
    let title = style.font(14.0).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw(&Text::new(pose.label.as_str(), (width as i32 / 2, style.px(6.0) as i32), title)).map_err(chart_error)?;
    let detail = style.font(11.0).into_font().color(&RGBColor(70, 70, 70)).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw(&Text::new(pose.detail.as_str(), (width as i32 / 2, style.px(25.0) as i32), detail)).map_err(chart_error)?;

    let top = style.px(42.0) as f64;
    let (centre_x, centre_y) = (width as f64 / 2.0, top + (height as f64 - top) / 2.0);
    // The axes' reach fits the space left, with room for their labels.
    let reach = ((width as f64).min(height as f64 - top) / 2.0 - style.px(16.0) as f64).max(1.0);
    let scale = reach / (REFERENCE_AXIS_MM * 1.08);
    let screen = |point: &Vector3<f64>| {
        let (x, y, _) = camera.project(point);
        ((centre_x + x * scale).round() as i32, (centre_y - y * scale).round() as i32)
    };
    let label_font = |color: RGBColor| style.font(12.0).into_font().color(&color).pos(Pos::new(HPos::Center, VPos::Center));
    let axis =
        |area: &DrawingArea<DB, Shift>, direction: Vector3<f64>, length: f64, color: RGBColor, width: u32, label: &str| -> Result<()> {
            let tip = direction * length;
            area.draw(&PathElement::new(vec![screen(&Vector3::zeros()), screen(&tip)], color.stroke_width(width))).map_err(chart_error)?;
            area.draw(&Text::new(label.to_string(), screen(&(direction * (length + 6.0))), label_font(color))).map_err(chart_error)?;
            Ok(())
        };

    // The reference frame's axes, behind the board.
    let grey = RGBColor(150, 150, 150);
    for (k, label) in ["x₀", "y₀", "z₀"].iter().enumerate() {
        axis(area, Vector3::ith(k, 1.0), REFERENCE_AXIS_MM, grey, style.px(1.0), label)?;
    }

    // The faces turned towards the viewer, far ones first.
    let light = (camera.toward_viewer * 0.6 + camera.up * 0.8).normalize();
    // Board frame → reference frame.
    let placed = pose.attitude * UnitQuaternion::from_rotation_matrix(mount);
    // (depth, corners on the screen, colour)
    type Face = (f64, Vec<(i32, i32)>, RGBColor);
    let mut visible: Vec<Face> = Vec::new();
    for block in model() {
        for (corners, normal) in faces(&block) {
            let normal = placed * normal;
            if normal.dot(&camera.toward_viewer) <= 1e-9 {
                continue;
            }
            let world: Vec<Vector3<f64>> = corners.iter().map(|c| placed * c).collect();
            let depth = world.iter().map(|p| camera.project(p).2).sum::<f64>() / 4.0;
            let shade = 0.55 + 0.45 * normal.dot(&light).max(0.0);
            let lit = |c: u8| (f64::from(c) * shade).round().clamp(0.0, 255.0) as u8;
            let color = RGBColor(lit(block.color.0), lit(block.color.1), lit(block.color.2));
            visible.push((depth, world.iter().map(&screen).collect(), color));
        }
    }
    crate::stats::sort_few_by(&mut visible, |a, b| a.0.total_cmp(&b.0).is_lt());
    for (_, points, color) in visible {
        area.draw(&Polygon::new(points.clone(), color.filled())).map_err(chart_error)?;
        let mut outline = points;
        outline.push(outline[0]);
        area.draw(&PathElement::new(outline, RGBColor(20, 20, 20).mix(0.35).stroke_width(1))).map_err(chart_error)?;
    }

    // The board's own axes, on top.
    for (k, label) in ["x", "y", "z"].iter().enumerate() {
        axis(area, pose.attitude * Vector3::ith(k, 1.0), AXIS_MM, AXIS_COLORS[k], style.px(2.5), label)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_camera_sees_up_as_up_and_the_body_turns_with_the_attitude() {
        let camera = BoardCamera::new(Vector3::z(), Vector3::new(0.3, 0.0, -0.9));
        // Up is up on the screen, and nearer the viewer than the floor.
        let (x, y, depth) = camera.project(&Vector3::z());
        assert_relative_eq!(x, 0.0, epsilon = 1e-12);
        assert!(y > 0.5 && depth > 0.0);
        // Seen from the south-east, north (x) goes away from the viewer and east (−y here) comes nearer.
        assert!(camera.project(&Vector3::x()).2 < 0.0);
        assert!(camera.project(&-Vector3::y()).2 > 0.0);
        // A quarter turn about up takes the body x axis onto the reference y axis.
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let turned = camera.project(&(turn * Vector3::x()));
        let target = camera.project(&Vector3::y());
        assert_relative_eq!(turned.0, target.0, epsilon = 1e-12);
        assert_relative_eq!(turned.1, target.1, epsilon = 1e-12);
    }

    #[test]
    fn the_chips_face_the_accelerometer_chips_z() {
        let map: crate::sensor::AxisMap = "x,-y,-z".parse().unwrap();
        let mount = board_mount(&map);
        assert_relative_eq!(mount * Vector3::z(), -Vector3::z());
        assert_relative_eq!(mount * Vector3::x(), Vector3::x());
        assert_relative_eq!(mount.matrix().determinant(), 1.0);
        // A mirroring map still gives a rotation, chips on the map's z side.
        let mirrored: crate::sensor::AxisMap = "x,y,-z".parse().unwrap();
        let mount = board_mount(&mirrored);
        assert_relative_eq!(mount * Vector3::z(), -Vector3::z());
        assert_relative_eq!(mount.matrix().determinant(), 1.0);
    }

    #[test]
    fn parallel_references_still_give_a_camera() {
        let camera = BoardCamera::new(Vector3::z(), Vector3::z());
        let (x, y, z) = camera.project(&Vector3::z());
        assert!(x.is_finite() && y > 0.5 && z.is_finite());
    }

    #[test]
    fn every_block_has_outward_normals() {
        for block in model() {
            let centre = (block.low + block.high) / 2.0;
            for (corners, normal) in faces(&block) {
                let face_centre = corners.iter().sum::<Vector3<f64>>() / 4.0;
                assert!((face_centre - centre).dot(&normal) > 0.0);
            }
        }
    }
}
