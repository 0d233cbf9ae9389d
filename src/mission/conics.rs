//! Patched conics of the lunar escape (Section IV.A, Eqs. 2–3) and the initial polar orbit.
//!
//! Three conics: the circular lunar orbit (radius r₀ = R_M + h), the hyperbola that leaves the
//! Moon, and the Earth-return ellipse with its apogee at the Moon's distance R_EM and its
//! perigee at the entry interface r_p = R_E + 120 km. At apogee the ellipse's speed is
//!
//! ```text
//! v_a = √(2 μ_E r_p / (R_EM (R_EM + r_p)))
//! ```
//!
//! and the Moon moves at its circular speed v_M = √(μ_E / R_EM) in the same direction, so the
//! spacecraft must leave the Moon backwards with hyperbolic excess v_∞ = v_M − v_a. At the
//! periselene of the hyperbola (the burn point on the circular orbit)
//!
//! ```text
//! v_hyp = √(v_∞² + 2 μ_M / r₀),   v_circ = √(μ_M / r₀),   ΔV = v_hyp − v_circ      (Eq. 2)
//! ```
//!
//! and the burn time at constant mass is t = 1000 ΔV[km/s] m / T (Eq. 3).

use nalgebra::Vector3;

use crate::physics::constants::{EARTH_MU_M3_S2, EARTH_RADIUS_M};
use crate::physics::gravity::{MOON_MU_M3_S2, MOON_RADIUS_M};

/// Mean Earth–Moon distance used for the patched conics when no other is given, m (the
/// semi-major axis of the lunar orbit, 384,400 km).
pub(crate) const MEAN_EARTH_MOON_DISTANCE_M: f64 = 384_400e3;

/// Inputs of the patched-conic estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatchedConicInputs {
    pub earth_mu: f64,
    pub moon_mu: f64,
    pub earth_radius_m: f64,
    pub moon_radius_m: f64,
    pub lunar_orbit_altitude_m: f64,
    pub entry_altitude_m: f64,
    pub earth_moon_distance_m: f64,
}

impl Default for PatchedConicInputs {
    /// The paper's constants: 100 km lunar orbit, 120 km entry interface, the mean distance.
    fn default() -> Self {
        Self {
            earth_mu: EARTH_MU_M3_S2,
            moon_mu: MOON_MU_M3_S2,
            earth_radius_m: EARTH_RADIUS_M,
            moon_radius_m: MOON_RADIUS_M,
            lunar_orbit_altitude_m: 100e3,
            entry_altitude_m: 120e3,
            earth_moon_distance_m: MEAN_EARTH_MOON_DISTANCE_M,
        }
    }
}

/// The patched-conic escape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatchedConic {
    /// Speed at apogee of the Earth-return ellipse, m/s.
    pub apogee_speed_m_s: f64,
    /// The Moon's circular speed about the Earth, m/s.
    pub moon_speed_m_s: f64,
    /// Hyperbolic excess speed relative to the Moon, m/s.
    pub v_infinity_m_s: f64,
    /// Circular speed in the lunar orbit, m/s.
    pub circular_speed_m_s: f64,
    /// Speed at periselene of the escape hyperbola, m/s.
    pub hyperbolic_speed_m_s: f64,
    /// Eq. 2, m/s.
    pub dv_m_s: f64,
    /// Eccentricity of the escape hyperbola.
    pub hyperbola_eccentricity: f64,
    /// Angle from periselene to the outgoing asymptote, rad (acos(−1/e)).
    pub asymptote_true_anomaly_rad: f64,
    /// Period of the circular lunar orbit, s.
    pub lunar_orbit_period_s: f64,
}

impl PatchedConicInputs {
    pub fn solve(&self) -> PatchedConic {
        let rp = self.earth_radius_m + self.entry_altitude_m;
        let ra = self.earth_moon_distance_m;
        let va = (2.0 * self.earth_mu * rp / (ra * (ra + rp))).sqrt();
        let vm = (self.earth_mu / ra).sqrt();
        let vinf = vm - va;
        let r0 = self.moon_radius_m + self.lunar_orbit_altitude_m;
        let vc = (self.moon_mu / r0).sqrt();
        let vh = (vinf * vinf + 2.0 * self.moon_mu / r0).sqrt();
        let e = 1.0 + r0 * vinf * vinf / self.moon_mu;
        PatchedConic {
            apogee_speed_m_s: va,
            moon_speed_m_s: vm,
            v_infinity_m_s: vinf,
            circular_speed_m_s: vc,
            hyperbolic_speed_m_s: vh,
            dv_m_s: vh - vc,
            hyperbola_eccentricity: e,
            asymptote_true_anomaly_rad: (-1.0 / e).acos(),
            lunar_orbit_period_s: std::f64::consts::TAU * (r0 * r0 * r0 / self.moon_mu).sqrt(),
        }
    }
}

/// Eq. 3: burn time at constant mass, s: t = 1000 ΔV m / T with ΔV in km/s (= ΔV[m/s] m / T).
pub fn eq3_burn_time_s(dv_m_s: f64, mass_kg: f64, thrust_n: f64) -> f64 {
    1000.0 * (dv_m_s / 1000.0) * mass_kg / thrust_n
}

/// The axes of the initial polar lunar orbit (Section IV.A): its angular momentum points away
/// from the Earth, along the Earth→Moon unit vector ĥ; ê₁ is the Moon's along-track direction
/// (perpendicular to ĥ in the Moon's orbital plane) and ê₂ = ĥ × ê₁ the normal of the Moon's
/// orbital plane ("north"). The orbit, perpendicular to the Earth–Moon line, contains the
/// Moon's orbit normal, so it is polar, and its velocity is always perpendicular to the
/// Earth–Moon line: a burn along it is tangent to that line, as the paper intends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LunarOrbitFrame {
    pub h: Vector3<f64>,
    pub e1: Vector3<f64>,
    pub e2: Vector3<f64>,
}

impl LunarOrbitFrame {
    pub fn new(moon_r: &Vector3<f64>, moon_v: &Vector3<f64>) -> Self {
        let h = moon_r.normalize();
        let along = (moon_v - h * h.dot(moon_v)).normalize();
        Self {
            h,
            e1: along,
            e2: h.cross(&along),
        }
    }

    /// Moon-relative position and velocity on the circular orbit of radius `r0` at argument
    /// of latitude `u` (from ê₁ towards ê₂: u = 0 ahead of the Moon moving north, u = 90° over
    /// the north pole moving backwards along the Moon's track).
    pub fn state(&self, r0: f64, mu: f64, u: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (s, c) = u.sin_cos();
        let v = (mu / r0).sqrt();
        (
            (self.e1 * c + self.e2 * s) * r0,
            (self.e1 * (-s) + self.e2 * c) * v,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_frame_is_right_handed_and_the_orbit_is_polar() {
        let rm = Vector3::new(3.0e8, 2.0e8, 1.0e8);
        let vm = Vector3::new(-600.0, 700.0, 300.0);
        let f = LunarOrbitFrame::new(&rm, &vm);
        assert!((f.e1.cross(&f.e2) - f.h).norm() < 1e-15);
        let n = rm.cross(&vm).normalize();
        assert!(
            (f.e2 - n).norm() < 1e-12,
            "the orbit plane holds the Moon's orbit normal"
        );
        let (r, v) = f.state(1.8374e6, MOON_MU_M3_S2, 0.7);
        assert!(r.cross(&v).normalize().dot(&f.h) > 1.0 - 1e-15);
    }
}
