//! Hard-iron magnetometer calibration: a least-squares sphere fit.

use nalgebra::{Matrix3, Matrix4, SMatrix, SVector, Vector3, Vector4};

use crate::error::{Error, Result};

/// A sphere fitted to magnetometer samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereFit {
    /// The hard-iron offset: the sphere's centre, in the samples' unit.
    pub center: Vector3<f64>,
    /// The field magnitude: the sphere's radius, in the samples' unit.
    pub radius: f64,
    /// Root-mean-square distance of the samples from the sphere, in the samples' unit.
    pub residual_rms: f64,
    /// Spread of the samples along their thinnest direction (standard
    /// deviation), as a fraction of their mean magnitude: how well the
    /// rotation covered the sphere. (Not of the fitted radius: a blob of
    /// noise at rest fits a tiny sphere and would look well covered.)
    pub spread: f64,
    /// The samples' mean magnitude, in their unit.
    pub mean_magnitude: f64,
}

/// Adds `row · rowᵀ` to the upper triangle of `normal` (the lower one is
/// left for [`nalgebra::Matrix::fill_lower_triangle_with_upper_triangle`] once every
/// row is in): the same sums, each product computed once instead of twice
/// (the magnetometer's fits over a million samples are on the way to the
/// page's first charts).
pub(crate) fn add_outer_product<const N: usize>(normal: &mut SMatrix<f64, N, N>, row: &SVector<f64, N>) {
    for i in 0..N {
        for j in i..N {
            normal[(i, j)] += row[i] * row[j];
        }
    }
}

/// Fits `|p − c|² = r²` by linear least squares (`|p|² = 2 p·c + (r² − |c|²)`).
///
/// Needs samples from many directions: `min_spread` is the smallest
/// accepted spread (see [`SphereFit::spread`]); a capture at rest is refused.
pub fn fit_sphere(points: &[Vector3<f64>], min_spread: f64) -> Result<SphereFit> {
    if points.len() < 10 {
        return Err(Error::Analysis(format!("a hard-iron sphere fit needs at least 10 magnetometer samples, found {}", points.len())));
    }
    let n = points.len() as f64;
    let mean = points.iter().sum::<Vector3<f64>>() / n;

    // Centre the points first: it keeps the normal equations well conditioned.
    let mut normal = Matrix4::zeros();
    let mut rhs = Vector4::zeros();
    let mut scatter = Matrix3::zeros();
    let mut magnitudes = 0.0;
    for p in points {
        magnitudes += p.norm();
        let d = p - mean;
        let row = Vector4::new(2.0 * d.x, 2.0 * d.y, 2.0 * d.z, 1.0);
        add_outer_product(&mut normal, &row);
        rhs += row * d.norm_squared();
        add_outer_product(&mut scatter, &d);
    }
    normal.fill_lower_triangle_with_upper_triangle();
    scatter.fill_lower_triangle_with_upper_triangle();
    let solution =
        normal.lu().solve(&rhs).ok_or_else(|| Error::Analysis("the magnetometer samples do not determine a sphere".to_string()))?;
    let center_offset = Vector3::new(solution[0], solution[1], solution[2]);
    let radius_squared = solution[3] + center_offset.norm_squared();
    if !(radius_squared.is_finite() && radius_squared > 0.0) {
        return Err(Error::Analysis("the magnetometer samples do not determine a sphere".to_string()));
    }
    let radius = radius_squared.sqrt();
    let center = mean + center_offset;
    let thinnest = (scatter / n).symmetric_eigenvalues().min().max(0.0).sqrt();
    let mean_magnitude = magnitudes / n;
    let spread = if mean_magnitude > 0.0 { thinnest / mean_magnitude } else { 0.0 };
    if spread < min_spread {
        return Err(Error::Analysis(format!(
            "the magnetometer samples cover too few directions for a hard-iron fit \
             (spread {spread:.3} of the field magnitude, at least {min_spread:.3} needed): use a capture that turns the board about every axis"
        )));
    }
    let residual_rms = (points.iter().map(|p| ((p - center).norm() - radius).powi(2)).sum::<f64>() / n).sqrt();
    Ok(SphereFit { center, radius, residual_rms, spread, mean_magnitude })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn recovers_centre_and_radius_of_points_on_a_sphere() {
        let center = Vector3::new(0.02, -0.07, 0.013);
        let points: Vec<Vector3<f64>> = (0..400)
            .map(|k| {
                // A spiral over the whole sphere.
                let z = -1.0 + 2.0 * (k as f64 + 0.5) / 400.0;
                let angle = k as f64 * 2.399_963;
                let r = (1.0 - z * z).sqrt();
                center + 0.3 * Vector3::new(r * angle.cos(), r * angle.sin(), z)
            })
            .collect();
        let fit = fit_sphere(&points, 0.1).unwrap();
        assert_relative_eq!(fit.center, center, epsilon = 1e-12);
        assert_relative_eq!(fit.radius, 0.3, epsilon = 1e-12);
        assert!(fit.residual_rms < 1e-12);
    }

    #[test]
    fn refuses_a_blob_of_points_at_rest() {
        let points: Vec<Vector3<f64>> =
            (0..100).map(|k| Vector3::new(0.3 + 1e-3 * (k as f64).sin(), 1e-3 * (k as f64 * 1.7).cos(), 0.1)).collect();
        assert!(fit_sphere(&points, 0.1).is_err());
        assert!(fit_sphere(&points[..5], 0.1).is_err());
    }
}
