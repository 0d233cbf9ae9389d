//! Dispersion ellipses: the splashdown points of a vehicle are projected to local east/north
//! kilometres about their mean (an equirectangular projection on the kernel's sphere,
//! R = 6378.137 km); the sample covariance Σ of those gives the curves
//! dᵀ Σ⁻¹ d = k² (Mahalanobis distance k = 1, 2, 3), drawn back in latitude and longitude.
//! For a 2-D normal the probability inside distance k is 1 − exp(−k²/2): 39.3 %, 86.5 %,
//! 98.9 % ([`ellipse_coverage`]). Statistics only; the figures are in `dispersion`.

use std::f64::consts::PI;

/// Earth radius of the kernel's spherical Earth, km.
const R_KM: f64 = 6378.137;

/// Probability that a 2-D normal falls within Mahalanobis distance `k` of its mean.
pub fn ellipse_coverage(k: f64) -> f64 {
    1.0 - (-0.5 * k * k).exp()
}

/// The sample mean and covariance of splashdown points, in local km.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DispersionEllipse {
    pub n: usize,
    pub mean_latitude_deg: f64,
    pub mean_longitude_deg: f64,
    /// Covariance of (east, north), km².
    pub cov_ee: f64,
    pub cov_en: f64,
    pub cov_nn: f64,
}

/// `x` wrapped into (−180, 180].
pub(super) fn wrap180(x: f64) -> f64 {
    let y = (x + 180.0).rem_euclid(360.0) - 180.0;
    if y == -180.0 {
        180.0
    } else {
        y
    }
}

impl DispersionEllipse {
    /// From (latitude, longitude) points in degrees; None for fewer than 3 points.
    /// Longitudes are unwrapped about the first point, so a footprint across ±180° works.
    pub fn fit(points: &[(f64, f64)]) -> Option<Self> {
        let n = points.len();
        if n < 3 {
            return None;
        }
        let lon_ref = points[0].1;
        let mean_lat = points.iter().map(|p| p.0).sum::<f64>() / n as f64;
        let mean_dlon = points.iter().map(|p| wrap180(p.1 - lon_ref)).sum::<f64>() / n as f64;
        let mean_lon = wrap180(lon_ref + mean_dlon);
        let e = Self {
            n,
            mean_latitude_deg: mean_lat,
            mean_longitude_deg: mean_lon,
            cov_ee: 0.0,
            cov_en: 0.0,
            cov_nn: 0.0,
        };
        let (mut see, mut sen, mut snn) = (0.0, 0.0, 0.0);
        for &(lat, lon) in points {
            let (x, y) = e.to_local(lat, lon);
            see += x * x;
            sen += x * y;
            snn += y * y;
        }
        let m = (n - 1) as f64;
        Some(Self {
            cov_ee: see / m,
            cov_en: sen / m,
            cov_nn: snn / m,
            ..e
        })
    }

    /// (east, north) km of a point about the mean.
    pub fn to_local(&self, lat: f64, lon: f64) -> (f64, f64) {
        let k = PI / 180.0 * R_KM;
        (
            k * self.mean_latitude_deg.to_radians().cos() * wrap180(lon - self.mean_longitude_deg),
            k * (lat - self.mean_latitude_deg),
        )
    }

    /// (latitude, longitude) of a local (east, north) km offset, longitude continuous about
    /// the mean (not wrapped).
    pub fn from_local(&self, x: f64, y: f64) -> (f64, f64) {
        let k = PI / 180.0 * R_KM;
        (
            self.mean_latitude_deg + y / k,
            self.mean_longitude_deg + x / (k * self.mean_latitude_deg.to_radians().cos()),
        )
    }

    /// Semi-major and semi-minor axes of the 1σ ellipse (km) and the major axis' angle
    /// from east towards north (rad).
    pub fn axes(&self) -> (f64, f64, f64) {
        let (a, b, c) = (self.cov_ee, self.cov_en, self.cov_nn);
        let mid = 0.5 * (a + c);
        let r = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        let (l1, l2) = (mid + r, (mid - r).max(0.0));
        (l1.sqrt(), l2.sqrt(), 0.5 * (2.0 * b).atan2(a - c))
    }

    /// Squared Mahalanobis distance of a point from the mean (None if Σ is singular).
    pub(crate) fn mahalanobis2(&self, lat: f64, lon: f64) -> Option<f64> {
        let (x, y) = self.to_local(lat, lon);
        let det = self.cov_ee * self.cov_nn - self.cov_en * self.cov_en;
        if det <= 0.0 || !det.is_finite() {
            return None;
        }
        Some((self.cov_nn * x * x - 2.0 * self.cov_en * x * y + self.cov_ee * y * y) / det)
    }

    /// Fractions of `points` within Mahalanobis distance 1, 2 and 3.
    pub(crate) fn fractions_inside(&self, points: &[(f64, f64)]) -> Option<[f64; 3]> {
        let mut inside = [0usize; 3];
        for &(lat, lon) in points {
            let d2 = self.mahalanobis2(lat, lon)?;
            for (k, n) in inside.iter_mut().enumerate() {
                let r = (k + 1) as f64;
                if d2 <= r * r {
                    *n += 1;
                }
            }
        }
        let n = points.len().max(1) as f64;
        Some(inside.map(|c| c as f64 / n))
    }

    /// The k-σ ellipse as `n` (latitude, longitude) points (closed).
    pub(crate) fn outline(&self, k: f64, n: usize) -> Vec<(f64, f64)> {
        let (s1, s2, th) = self.axes();
        (0..=n)
            .map(|i| {
                let t = 2.0 * PI * i as f64 / n as f64;
                let (u, v) = (k * s1 * t.cos(), k * s2 * t.sin());
                let x = u * th.cos() - v * th.sin();
                let y = u * th.sin() + v * th.cos();
                self.from_local(x, y)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_of_the_2d_normal() {
        // 1 − e^(−1/2), 1 − e^(−2), 1 − e^(−9/2), by hand.
        assert!((ellipse_coverage(1.0) - 0.393_469).abs() < 1e-6);
        assert!((ellipse_coverage(2.0) - 0.864_665).abs() < 1e-6);
        assert!((ellipse_coverage(3.0) - 0.988_891).abs() < 1e-6);
    }

    #[test]
    fn axes_of_a_known_covariance() {
        let mut e = DispersionEllipse {
            n: 10,
            mean_latitude_deg: 0.0,
            mean_longitude_deg: 0.0,
            cov_ee: 4.0,
            cov_en: 0.0,
            cov_nn: 1.0,
        };
        let (a, b, th) = e.axes();
        assert!((a - 2.0).abs() < 1e-12 && (b - 1.0).abs() < 1e-12 && th.abs() < 1e-12);
        // [[2, 1], [1, 2]]: eigenvalues 3 and 1, major axis at 45°.
        (e.cov_ee, e.cov_en, e.cov_nn) = (2.0, 1.0, 2.0);
        let (a, b, th) = e.axes();
        assert!((a - 3f64.sqrt()).abs() < 1e-12);
        assert!((b - 1.0).abs() < 1e-12);
        assert!((th.to_degrees() - 45.0).abs() < 1e-9);
    }

    #[test]
    fn fit_of_four_points_by_hand() {
        // At the equator 1 deg = 111.3195 km (π/180 · 6378.137). Points ±1 deg east and
        // ±0.5 deg north of (0, 10): mean (0, 10); east variance (2 · 111.3195²)/3,
        // north variance (2 · 55.6597²)/3, no correlation.
        let pts = [(0.0, 11.0), (0.0, 9.0), (0.5, 10.0), (-0.5, 10.0)];
        let e = DispersionEllipse::fit(&pts).unwrap();
        let k = PI / 180.0 * 6378.137;
        assert!(e.mean_latitude_deg.abs() < 1e-12);
        assert!((e.mean_longitude_deg - 10.0).abs() < 1e-12);
        assert!((e.cov_ee - 2.0 * k * k / 3.0).abs() < 1e-6);
        assert!((e.cov_nn - 2.0 * (0.5 * k).powi(2) / 3.0).abs() < 1e-6);
        assert!(e.cov_en.abs() < 1e-9);
        // The 1σ outline passes through the mean ± one σ along east.
        let ring = e.outline(1.0, 4);
        let sd_deg = (2.0f64 / 3.0).sqrt();
        assert!((ring[0].1 - (10.0 + sd_deg)).abs() < 1e-9);
        assert!(ring[0].0.abs() < 1e-9);
    }

    #[test]
    fn footprint_across_the_date_line() {
        let pts = [(0.0, 179.5), (0.0, -179.5), (0.1, 180.0), (-0.1, 180.0)];
        let e = DispersionEllipse::fit(&pts).unwrap();
        assert!((wrap180(e.mean_longitude_deg) - 180.0).abs() < 1e-9);
        let k = PI / 180.0 * 6378.137;
        assert!((e.cov_ee - 2.0 * (0.5 * k).powi(2) / 3.0).abs() < 1e-6);
    }

    #[test]
    fn mahalanobis_by_hand() {
        let e = DispersionEllipse {
            n: 10,
            mean_latitude_deg: 0.0,
            mean_longitude_deg: 0.0,
            cov_ee: 4.0,
            cov_en: 0.0,
            cov_nn: 1.0,
        };
        let k = PI / 180.0 * 6378.137;
        // 2 km east is one σ east; 1 km north one σ north: d² = 1 + 1.
        let d2 = e.mahalanobis2(1.0 / k, 2.0 / k).unwrap();
        assert!((d2 - 2.0).abs() < 1e-9);
    }

    #[test]
    fn wraps() {
        assert_eq!(wrap180(190.0), -170.0);
        assert_eq!(wrap180(-180.0), 180.0);
        assert_eq!(wrap180(45.0), 45.0);
    }
}
