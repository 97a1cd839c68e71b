//! Magnetometer calibration: hard iron (an offset) and, where the capture
//! turns the board through enough directions, soft iron (a symmetric
//! matrix), chosen and checked in one place.
//!
//! **Ellipsoid fit.** With the samples centred on their mean, `d = p − p̄`,
//! the quadric `dᵀ M d + 2 vᵀ d = 1` (M symmetric: 9 unknowns) is fitted by
//! linear least squares. Its centre is `c = −M⁻¹ v`, and with
//! `k = 1 + cᵀ M c`, `A = M / k` the samples satisfy `(d − c)ᵀ A (d − c) = 1`.
//! The correction is `W = r·A^{1/2}` with `r = det(A)^{−1/6}` (the sphere of
//! the same volume), so `m' = W (m − p̄ − c)` lies on a sphere of radius r.
//!
//! **Choice.** The ellipsoid needs samples from every direction (its six
//! shape parameters are otherwise ill-determined): it is used when the
//! thinnest spread of the samples reaches [`MagnetometerCalibration::ellipsoid_min_spread`]
//! and its residual is clearly below the sphere's; else the sphere fit
//! (hard iron only) when the spread reaches the sphere's threshold. Either is applied only when its residual is small and
//! explains most of the variation of the field's magnitude (else the samples
//! are calibrated already and a fit only adds its own error): a field
//! that lies on no ellipsoid (a magnet that came and went, a disturbed
//! room) would be distorted by a fit, and the estimators' disturbance
//! rejection handles it better.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::sphere::{fit_sphere, SphereFit};
use crate::error::{Error, Result};

/// Settings of the magnetometer calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagnetometerCalibration {
    /// Whether to calibrate at all. Default true.
    pub enabled: bool,
    /// Smallest spread (see [`SphereFit::spread`]) for the sphere fit.
    /// Default 0.1: the lab's capture turned ±90° about each axis reaches
    /// about 0.2, one at rest about 0.01.
    pub sphere_min_spread: f64,
    /// Smallest spread for the ellipsoid fit. Default 0.35: samples all
    /// round the sphere (a uniform cover has 0.58; the lab's ±90° turns about
    /// each axis about 0.2, too few to pin down six shape parameters).
    pub ellipsoid_min_spread: f64,
    /// The ellipsoid replaces the sphere only when its residual is at most
    /// this fraction of the sphere's. Default 0.8: the six extra parameters
    /// must explain a real distortion, not the noise.
    pub ellipsoid_gain: f64,
    /// Largest RMS residual, as a fraction of the fitted field, for a fit to
    /// be applied. Default 0.03 (clean captures fit within 1.5 %).
    pub max_residual: f64,
    /// Largest ratio of the fit's residual to the RMS spread of the
    /// uncalibrated field's magnitude for the fit to be applied. Default 0.5:
    /// a fit must explain most of the magnitude's variation, or the samples
    /// are already calibrated and a fit would only add its own error.
    pub max_residual_ratio: f64,
}

impl Default for MagnetometerCalibration {
    fn default() -> Self {
        MagnetometerCalibration {
            enabled: true,
            sphere_min_spread: 0.1,
            ellipsoid_min_spread: 0.35,
            ellipsoid_gain: 0.8,
            max_residual: 0.03,
            max_residual_ratio: 0.5,
        }
    }
}

/// Which model a fit used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitModel {
    /// Hard iron only.
    Sphere,
    /// Hard and soft iron.
    Ellipsoid,
}

/// A magnetometer calibration: `m' = soft_iron · (m − hard_iron)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagnetometerFit {
    /// Sphere or ellipsoid.
    pub model: FitModel,
    /// The hard-iron offset, in the samples' unit (gauss), body frame.
    pub hard_iron: Vector3<f64>,
    /// The soft-iron correction (identity for the sphere).
    pub soft_iron: Matrix3<f64>,
    /// The corrected field's magnitude, in gauss.
    pub radius: f64,
    /// RMS distance of the corrected samples from that sphere, in gauss.
    pub residual_rms: f64,
    /// The samples' spread (see [`SphereFit::spread`]).
    pub spread: f64,
}

impl MagnetometerFit {
    /// The corrected field.
    pub fn apply(&self, m: &Vector3<f64>) -> Vector3<f64> {
        corrected_field(m, &self.hard_iron, &self.soft_iron)
    }
}

/// The field `m` corrected for hard iron `hard` (the field's units) and
/// soft iron `soft`: `soft · (m − hard)`, as [`MagnetometerFit::apply`] gives it.
pub fn corrected_field(m: &Vector3<f64>, hard: &Vector3<f64>, soft: &Matrix3<f64>) -> Vector3<f64> {
    soft * (m - hard)
}

impl MagnetometerCalibration {
    /// The calibration for these samples (gauss, body frame), or why there is none.
    pub fn fit(&self, points: &[Vector3<f64>]) -> std::result::Result<MagnetometerFit, String> {
        if !self.enabled {
            return Err("magnetometer calibration is switched off".to_string());
        }
        let sphere = fit_sphere(points, self.sphere_min_spread).map_err(|e| e.to_string())?;
        let from_sphere = |s: &SphereFit| MagnetometerFit {
            model: FitModel::Sphere,
            hard_iron: s.center,
            soft_iron: Matrix3::identity(),
            radius: s.radius,
            residual_rms: s.residual_rms,
            spread: s.spread,
        };
        let ellipsoid = (sphere.spread >= self.ellipsoid_min_spread).then(|| fit_ellipsoid(points, sphere.spread).ok()).flatten();
        let fit = match ellipsoid {
            Some(ellipsoid) if ellipsoid.residual_rms <= self.ellipsoid_gain * sphere.residual_rms => ellipsoid,
            _ => from_sphere(&sphere),
        };
        if fit.residual_rms > self.max_residual * fit.radius {
            let name = if fit.model == FitModel::Sphere { "sphere" } else { "ellipsoid" };
            return Err(format!(
                "not applied: the {name} fit leaves {:.1} % of the field as residual (at most {:.1} % accepted), so the field was disturbed during the capture",
                100.0 * fit.residual_rms / fit.radius,
                100.0 * self.max_residual
            ));
        }
        let n = points.len() as f64;
        let mean_norm = sphere.mean_magnitude;
        let raw_spread = (points.iter().map(|p| (p.norm() - mean_norm).powi(2)).sum::<f64>() / n).sqrt();
        if fit.residual_rms > self.max_residual_ratio * raw_spread {
            return Err(format!(
                "not applied: the field's magnitude varies by only {:.1} mG rms uncalibrated and the fit would leave {:.1} mG: the samples are calibrated already",
                raw_spread * 1000.0,
                fit.residual_rms * 1000.0
            ));
        }
        Ok(fit)
    }
}

/// Fits an ellipsoid (hard and soft iron) to `points`; `spread` is recorded as given.
pub fn fit_ellipsoid(points: &[Vector3<f64>], spread: f64) -> Result<MagnetometerFit> {
    let undetermined = || Error::Analysis("the magnetometer samples do not determine an ellipsoid".to_string());
    if points.len() < 20 {
        return Err(undetermined());
    }
    let n = points.len() as f64;
    let mean = points.iter().sum::<Vector3<f64>>() / n;
    let mut normal = SMatrix::<f64, 9, 9>::zeros();
    let mut rhs = SVector::<f64, 9>::zeros();
    for p in points {
        let d = p - mean;
        let row = SVector::<f64, 9>::from_column_slice(&[
            d.x * d.x,
            d.y * d.y,
            d.z * d.z,
            2.0 * d.x * d.y,
            2.0 * d.x * d.z,
            2.0 * d.y * d.z,
            2.0 * d.x,
            2.0 * d.y,
            2.0 * d.z,
        ]);
        super::sphere::add_outer_product(&mut normal, &row);
        rhs += row;
    }
    normal.fill_lower_triangle_with_upper_triangle();
    let u = normal.cholesky().ok_or_else(undetermined)?.solve(&rhs);
    let m = Matrix3::new(u[0], u[3], u[4], u[3], u[1], u[5], u[4], u[5], u[2]);
    let v = Vector3::new(u[6], u[7], u[8]);
    let center = -(m.try_inverse().ok_or_else(undetermined)? * v);
    let k = 1.0 + center.dot(&(m * center));
    if !(k.is_finite() && k > 0.0) {
        return Err(undetermined());
    }
    let eigen = (m / k).symmetric_eigen();
    if eigen.eigenvalues.iter().any(|&l| !(l.is_finite() && l > 0.0)) {
        return Err(undetermined());
    }
    let radius = eigen.eigenvalues.iter().product::<f64>().powf(-1.0 / 6.0);
    let root = eigen.eigenvectors * Matrix3::from_diagonal(&eigen.eigenvalues.map(f64::sqrt)) * eigen.eigenvectors.transpose();
    let soft_iron = root * radius;
    let hard_iron = mean + center;
    let residual_rms = (points.iter().map(|p| ((soft_iron * (p - hard_iron)).norm() - radius).powi(2)).sum::<f64>() / n).sqrt();
    Ok(MagnetometerFit { model: FitModel::Ellipsoid, hard_iron, soft_iron, radius, residual_rms, spread })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn spiral(n: usize) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|k| {
                let z = -1.0 + 2.0 * (k as f64 + 0.5) / n as f64;
                let angle = k as f64 * 2.399_963;
                let r = (1.0 - z * z).sqrt();
                Vector3::new(r * angle.cos(), r * angle.sin(), z)
            })
            .collect()
    }

    #[test]
    fn an_ellipsoid_is_mapped_back_onto_a_sphere() {
        // A field of 0.45 G distorted by a symmetric soft iron and offset.
        let distortion = Matrix3::new(1.2, 0.1, -0.05, 0.1, 0.9, 0.08, -0.05, 0.08, 1.05);
        let offset = Vector3::new(0.05, -0.02, 0.11);
        let points: Vec<Vector3<f64>> = spiral(500).iter().map(|u| distortion * (0.45 * u) + offset).collect();
        let fit = MagnetometerCalibration::default().fit(&points).unwrap();
        assert_eq!(fit.model, FitModel::Ellipsoid);
        assert_relative_eq!(fit.hard_iron, offset, epsilon = 1e-10);
        assert!(fit.residual_rms < 1e-10, "{}", fit.residual_rms);
        // The corrected field is the true one up to a rotation: angles between samples are kept.
        let (a, b) = (fit.apply(&points[10]), fit.apply(&points[300]));
        let cosine = a.dot(&b) / (a.norm() * b.norm());
        assert_relative_eq!(cosine, spiral(500)[10].dot(&spiral(500)[300]), epsilon = 1e-9);
        // The determinant of the distortion is kept: the radius is the same-volume sphere's.
        assert_relative_eq!(fit.radius, 0.45 * distortion.determinant().cbrt(), epsilon = 1e-9);
    }

    #[test]
    fn a_partial_cover_falls_back_to_the_sphere_and_a_disturbed_field_is_refused() {
        // Turns about z with at most ±17° of tilt: too thin for the
        // ellipsoid, enough for the sphere, which finds the offset.
        let offset = Vector3::new(0.03, 0.06, -0.02);
        // 2 mG of noise on the magnitude.
        let points: Vec<Vector3<f64>> = spiral(2000)
            .into_iter()
            .filter(|u| u.z.abs() < 0.3)
            .enumerate()
            .map(|(k, u)| (0.45 + 0.002 * (k as f64 * 1.3).sin()) * u + offset)
            .collect();
        let fit = MagnetometerCalibration::default().fit(&points).unwrap();
        assert_eq!(fit.model, FitModel::Sphere);
        assert!((fit.hard_iron - offset).norm() < 1e-3, "{:?}", fit.hard_iron);
        // Already calibrated: the fit would not improve the magnitude.
        let calibrated: Vec<Vector3<f64>> = points.iter().map(|p| p - offset).collect();
        assert!(MagnetometerCalibration::default().fit(&calibrated).unwrap_err().contains("calibrated already"));
        // Half the samples with a magnet's 0.2 G added: no single fit.
        let disturbed: Vec<Vector3<f64>> = spiral(400)
            .iter()
            .enumerate()
            .map(|(k, u)| 0.45 * u + if k % 2 == 0 { Vector3::new(0.2, 0.0, 0.0) } else { Vector3::zeros() })
            .collect();
        let refused = MagnetometerCalibration::default().fit(&disturbed).unwrap_err();
        assert!(refused.contains("not applied") && refused.contains("residual"), "{refused}");
    }
}
