//! TRIAD: attitude from two vector observations.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// The rotation body → reference that maps the body triad onto the
/// reference triad (standard TRIAD).
///
/// The primary pair (usually gravity) is matched exactly; the secondary pair
/// (usually the magnetic field) fixes the rotation about it. Vectors need not
/// be unit length. Returns `None` when a pair is parallel or a vector is zero.
///
/// ```
/// use approx::assert_relative_eq;
/// use attitude_lab::attitude::triad;
/// use nalgebra::{Rotation3, Vector3};
/// let truth = Rotation3::from_euler_angles(0.1, -0.4, 2.0);
/// let (gravity, field) = (Vector3::new(0.0, 0.0, -1.0), Vector3::new(0.0, 0.8, -0.5));
/// let estimate = triad(&(truth.inverse() * gravity), &(truth.inverse() * field), &gravity, &field).unwrap();
/// assert_relative_eq!(estimate, truth, epsilon = 1e-12);
/// ```
pub fn triad(
    body_primary: &Vector3<f64>,
    body_secondary: &Vector3<f64>,
    reference_primary: &Vector3<f64>,
    reference_secondary: &Vector3<f64>,
) -> Option<Rotation3<f64>> {
    triad_to(&triad_frame(reference_primary, reference_secondary)?, body_primary, body_secondary)
}

/// [`triad`] against a reference triad computed once by [`triad_frame`],
/// as an estimator does for every sample.
pub fn triad_to(reference: &Matrix3<f64>, body_primary: &Vector3<f64>, body_secondary: &Vector3<f64>) -> Option<Rotation3<f64>> {
    Some(triad_between(reference, &triad_frame(body_primary, body_secondary)?))
}

/// The rotation body → reference that maps the `body` triad onto the
/// `reference` triad (both from [`triad_frame`] or [`triad_frame_from`]).
pub fn triad_between(reference: &Matrix3<f64>, body: &Matrix3<f64>) -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(reference * body.transpose())
}

/// The orthonormal triad `[t1 t2 t3]` as columns; `None` when the pair is
/// parallel or a vector is zero.
pub fn triad_frame(primary: &Vector3<f64>, secondary: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let cross = primary.cross(secondary);
    triad_frame_from(primary, &cross, primary.norm(), secondary.norm(), cross.norm())
}

/// [`triad_frame`] from the primary vector, its cross product with the
/// secondary and the three norms (`|primary|`, `|secondary|`,
/// `|primary × secondary|`), for a caller that needs them too: the same
/// frame, bit for bit.
pub fn triad_frame_from(
    primary: &Vector3<f64>,
    cross: &Vector3<f64>,
    primary_norm: f64,
    secondary_norm: f64,
    cross_norm: f64,
) -> Option<Matrix3<f64>> {
    // As nalgebra's `try_normalize` tests and divides.
    if primary_norm <= f64::EPSILON || cross_norm <= 1e-12 * primary_norm * secondary_norm {
        return None;
    }
    let t1 = primary.unscale(primary_norm);
    let t2 = cross.unscale(cross_norm);
    let t3 = t1.cross(&t2);
    Some(Matrix3::from_columns(&[t1, t2, t3]))
}
