//! Gravity of the Earth–Moon system on a spacecraft, in an Earth-centred inertial frame
//! (Section IV.A.1, Eqs. 4–6).
//!
//! - Earth: point mass plus the J2 zonal term (Eq. 4), z along the Earth's rotation axis
//!   (the ICRF z axis; the 0.15° the pole has moved since J2000 changes the J2 acceleration by
//!   a few parts in 10³ of itself, ~1e-8 of the central term, and is left out).
//! - Moon: a point mass. In an Earth-centred frame the frame itself is accelerated by the Moon,
//!   so the acceleration of the spacecraft relative to the Earth is the *difference* of the
//!   Moon's pull on the spacecraft and on the Earth:
//!
//!   ```text
//!   a_M = μ_M [ (r_M − r)/|r_M − r|³ − r_M/|r_M|³ ]          (direct + indirect term)
//!   ```
//!
//!   The paper's Eq. 5 keeps only the direct term, −μ_M r_ms/|r_ms|³ (reading its |r| as the
//!   distance from the Moon, |r_ms|: with the Earth distance the Moon could not hold a lunar
//!   orbit). The missing indirect term is μ_M/|r_M|² ≈ 3.3e-5 m/s² near the Earth — over a
//!   four-day return that is ~2000 km of displacement. [`ThirdBody::Paper`] keeps the printed
//!   form for comparison.

use nalgebra::Vector3;

use super::constants::{EARTH_MU_M3_S2, EARTH_RADIUS_M};

/// Earth's J2 (Section IV.A.1).
pub(crate) const EARTH_J2: f64 = 1.08263e-3;
/// The Moon's gravitational parameter, m³/s² (Section IV.A.1).
pub(crate) const MOON_MU_M3_S2: f64 = 4.9028e12;
/// The Moon's mean radius, m.
pub const MOON_RADIUS_M: f64 = 1_737_400.0;

/// Point-mass acceleration towards the origin, −μ r/|r|³.
#[inline]
pub(crate) fn point_mass(mu: f64, r: &Vector3<f64>) -> Vector3<f64> {
    let r2 = r.norm_squared();
    let r1 = r2.sqrt();
    r * (-mu / (r2 * r1))
}

/// The J2 perturbation of Eq. 4 (without the central term).
#[inline]
pub(crate) fn j2(mu: f64, j2: f64, radius_m: f64, r: &Vector3<f64>) -> Vector3<f64> {
    let r2 = r.norm_squared();
    let rn = r2.sqrt();
    let zr2 = r.z * r.z / r2;
    let k = -1.5 * j2 * (mu / r2) * (radius_m * radius_m / r2) / rn;
    Vector3::new(
        k * (1.0 - 5.0 * zr2) * r.x,
        k * (1.0 - 5.0 * zr2) * r.y,
        k * (3.0 - 5.0 * zr2) * r.z,
    )
}

named_enum! {
    /// Which form of the Moon's acceleration is used.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
    pub enum ThirdBody {
        /// Direct and indirect terms: the acceleration relative to the (accelerated) Earth.
        #[default]
        Correct = "correct",
        /// Eq. 5 as printed: the direct term only.
        Paper = "paper",
    }
}

/// Acceleration of a spacecraft at `r` (Earth-centred) by a body of parameter `mu` at `r_body`.
#[inline]
pub fn third_body(
    mu: f64,
    r: &Vector3<f64>,
    r_body: &Vector3<f64>,
    form: ThirdBody,
) -> Vector3<f64> {
    let d = r_body - r;
    let d2 = d.norm_squared();
    let direct = d * (mu / (d2 * d2.sqrt()));
    match form {
        ThirdBody::Paper => direct,
        ThirdBody::Correct => {
            let b2 = r_body.norm_squared();
            direct - r_body * (mu / (b2 * b2.sqrt()))
        }
    }
}

/// The Earth–Moon field of Eq. 6.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EarthMoonGravity {
    pub earth_mu: f64,
    pub earth_radius_m: f64,
    /// 0 turns the oblateness off.
    pub earth_j2: f64,
    /// 0 turns the Moon off.
    pub moon_mu: f64,
    pub third_body: ThirdBody,
}

impl Default for EarthMoonGravity {
    fn default() -> Self {
        Self {
            earth_mu: EARTH_MU_M3_S2,
            earth_radius_m: EARTH_RADIUS_M,
            earth_j2: EARTH_J2,
            moon_mu: MOON_MU_M3_S2,
            third_body: ThirdBody::Correct,
        }
    }
}

impl EarthMoonGravity {
    /// Acceleration at `r` with the Moon at `r_moon` (both Earth-centred, m).
    #[inline]
    pub fn acceleration(&self, r: &Vector3<f64>, r_moon: &Vector3<f64>) -> Vector3<f64> {
        let mut a = point_mass(self.earth_mu, r);
        if self.earth_j2 != 0.0 {
            a += j2(self.earth_mu, self.earth_j2, self.earth_radius_m, r);
        }
        if self.moon_mu != 0.0 {
            a += third_body(self.moon_mu, r, r_moon, self.third_body);
        }
        a
    }

    /// Potential energy per unit mass of the Earth's field alone (point mass + J2), J/kg, so that
    /// v²/2 + U is conserved in the Earth-only problem.
    pub fn earth_potential(&self, r: &Vector3<f64>) -> f64 {
        let rn = r.norm();
        let sin_lat = r.z / rn;
        let p2 = 0.5 * (3.0 * sin_lat * sin_lat - 1.0);
        -self.earth_mu / rn * (1.0 - self.earth_j2 * (self.earth_radius_m / rn).powi(2) * p2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn j2_is_the_gradient_of_its_potential() {
        let g = EarthMoonGravity {
            moon_mu: 0.0,
            ..Default::default()
        };
        let r = Vector3::new(4.1e6, -3.3e6, 4.4e6);
        let h = 1.0;
        let mut grad = Vector3::zeros();
        for i in 0..3 {
            let mut e = Vector3::zeros();
            e[i] = h;
            grad[i] = -(g.earth_potential(&(r + e)) - g.earth_potential(&(r - e))) / (2.0 * h);
        }
        let a = g.acceleration(&r, &Vector3::zeros());
        assert!((a - grad).norm() < 1e-8 * a.norm(), "{a} {grad}");
    }

    #[test]
    fn j2_on_the_equator_and_at_the_pole() {
        // Hand values from Eq. 4 with k = 1.5 J2 μ R²/r⁴: on the equator (z = 0) a_x = −k, an
        // extra pull towards the Earth; over the pole a_z = −k (3 − 5) = +2k, a weaker pull.
        let r: f64 = 7.0e6;
        let k = 1.5 * EARTH_J2 * EARTH_MU_M3_S2 * EARTH_RADIUS_M.powi(2) / r.powi(4);
        let eq = j2(
            EARTH_MU_M3_S2,
            EARTH_J2,
            EARTH_RADIUS_M,
            &Vector3::new(r, 0.0, 0.0),
        );
        assert!((eq.x + k).abs() < 1e-12 * k);
        let pole = j2(
            EARTH_MU_M3_S2,
            EARTH_J2,
            EARTH_RADIUS_M,
            &Vector3::new(0.0, 0.0, r),
        );
        assert!((pole.z - 2.0 * k).abs() < 1e-12 * k);
    }

    #[test]
    fn the_indirect_term_vanishes_at_the_earth_and_cancels_at_the_moon_distance() {
        let rm = Vector3::new(3.844e8, 0.0, 0.0);
        // At the Earth's centre the correct form gives zero: the Earth falls with the frame.
        let a0 = third_body(MOON_MU_M3_S2, &Vector3::zeros(), &rm, ThirdBody::Correct);
        assert!(a0.norm() < 1e-20);
        // The paper's form gives the Moon's full pull there, μ_M/r_M² ≈ 3.318e-5 m/s².
        let p0 = third_body(MOON_MU_M3_S2, &Vector3::zeros(), &rm, ThirdBody::Paper);
        assert!((p0.norm() - 4.9028e12 / 3.844e8f64.powi(2)).abs() < 1e-15);
    }
}
