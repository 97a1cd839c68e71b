//! The rotation a rotation vector describes, cheaply for the small ones
//! every filter step makes.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Below this squared angle (rad², an angle of 0.1 rad) the series is used.
const SERIES_BELOW: f64 = 0.01;

/// `exp(½ v)`: the rotation by |v| rad about v's direction, as
/// `UnitQuaternion::from_scaled_axis` gives it, but for angles under 0.1
/// rad from the Taylor series of `cos(θ/2)` and `sin(θ/2)/θ` in `θ²`
/// instead of a square root, a sine and a cosine: a filter's step and its
/// corrections are such angles, and sines and cosines were 6 % of the
/// smoother's time in the page's module (and 8.6 % of a CLI run of the
/// smoother alone). With terms up to `θ⁸` the first
/// term left out is below 10⁻¹⁹ of the result there, well under the
/// rounding of the sum itself; larger angles take the library's path.
pub fn from_rotation_vector(v: &Vector3<f64>) -> UnitQuaternion<f64> {
    let squared = v.norm_squared();
    // NaN takes the library's path too.
    if squared >= SERIES_BELOW || squared.is_nan() {
        return UnitQuaternion::from_scaled_axis(*v);
    }
    // h = θ/2, h² = θ²/4; cos h = Σ (−h²)ⁿ/(2n)!, sin h/θ = ½ Σ (−h²)ⁿ/(2n+1)!,
    // by Horner's rule in h².
    let h2 = 0.25 * squared;
    let horner = |c: &[f64; 5]| c[0] + h2 * (c[1] + h2 * (c[2] + h2 * (c[3] + h2 * c[4])));
    UnitQuaternion::new_unchecked(Quaternion::from_parts(horner(&COSINE), v * horner(&SINE_OVER_ANGLE)))
}

/// `cos h`'s coefficients in `h²`, `(−1)ⁿ/(2n)!`. Constants to multiply
/// by: a division by a constant stays a division (its rounding differs
/// from a multiplication's), and a chain of eight of them was most of what
/// a small rotation cost.
const COSINE: [f64; 5] = [1.0, -1.0 / 2.0, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40_320.0];

/// `sin h / θ`'s coefficients in `h²`, `½ (−1)ⁿ/(2n+1)!`.
const SINE_OVER_ANGLE: [f64; 5] = [0.5, -0.5 / 6.0, 0.5 / 120.0, -0.5 / 5_040.0, 0.5 / 362_880.0];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_rotations_match_the_library_to_rounding() {
        assert_eq!(from_rotation_vector(&Vector3::zeros()), UnitQuaternion::identity());
        // Angles from 10⁻¹⁰ rad to just under the series' edge and past it,
        // about axes in every octant.
        let mut angle = 1e-10;
        let mut worst = 0.0f64;
        while angle < 0.3 {
            for axis in [Vector3::new(1.0, 2.0, -3.0), Vector3::new(-0.2, 0.1, 0.05), Vector3::new(0.0, -1.0, 0.0)] {
                let v = axis.normalize() * angle;
                let series = from_rotation_vector(&v);
                let library = UnitQuaternion::from_scaled_axis(v);
                worst = worst.max((series.coords - library.coords).amax());
                assert!((series.norm() - 1.0).abs() <= 4e-16, "|q| − 1 at {angle} rad");
            }
            angle *= 1.07;
        }
        assert!(worst <= 3e-16, "worst component difference {worst:e}");
        assert!(from_rotation_vector(&Vector3::new(f64::NAN, 0.0, 0.0)).coords.iter().any(|c| c.is_nan()));
    }
}
