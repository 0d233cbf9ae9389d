//! Three-degree-of-freedom point-mass entry over a rotating spherical Earth (Eqs. 7–12).
//!
//! State (SI): Earth-relative speed V, flight-path angle γ (negative below the local horizon),
//! heading ψ (measured north from east), altitude h, longitude θ, latitude φ, and the
//! stagnation heat loads Q = ∫ q̇ dt (J/m²), convective and radiative, integrated with the
//! trajectory so that they are as accurate as the trajectory itself.
//!
//! Bank angle σ tilts the lift vector: L cos σ enters the γ equation and L sin σ the ψ
//! equation. Positive σ banks to the right, turning the velocity clockwise seen from above,
//! which *decreases* ψ because ψ is measured counter-clockwise (north from east). With ψ
//! measured from north instead, Eq. 9 is Vinh's heading equation with the signs flipped.

use super::bank::BankProfile;
use crate::integrate::{OdeSystem, State};
use crate::physics::constants::{EARTH_MU_M3_S2, EARTH_OMEGA_RAD_S, EARTH_RADIUS_M, G0_M_S2};
use crate::physics::density::DensityModel;
use crate::physics::heating::Radiative;
use crate::physics::trig::sin_cos;
use crate::physics::vehicle::inflation_fraction;

pub const N: usize = 8;
pub const V: usize = 0;
pub const GAMMA: usize = 1;
pub const PSI: usize = 2;
pub const H: usize = 3;
pub const LON: usize = 4;
pub const LAT: usize = 5;
/// Convective heat load, J/m².
pub(crate) const HEAT: usize = 6;
/// Radiative heat load, J/m² (identically zero without a radiative model).
pub(crate) const HEAT_RAD: usize = 7;

pub type EntryState = State<N>;

/// The central body: a sphere with an inverse-square field, optionally rotating.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planet {
    pub radius_m: f64,
    pub mu_m3_s2: f64,
    pub omega_rad_s: f64,
}

impl Planet {
    /// The paper's Earth; `rotating = false` gives the planar non-rotating reference model.
    pub fn earth(rotating: bool) -> Self {
        Self {
            radius_m: EARTH_RADIUS_M,
            mu_m3_s2: EARTH_MU_M3_S2,
            omega_rad_s: if rotating { EARTH_OMEGA_RAD_S } else { 0.0 },
        }
    }
}

/// A canopy opening at `deploy_time_s`, its drag area C_D·A growing to `cd_area_m2` over
/// `fill_time_s` (0 = the paper's instantaneous switch).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Canopy {
    pub deploy_time_s: f64,
    pub cd_area_m2: f64,
    pub fill_time_s: f64,
}

impl Canopy {
    #[inline]
    pub fn drag_area_m2(&self, t: f64) -> f64 {
        self.cd_area_m2 * inflation_fraction(t - self.deploy_time_s, self.fill_time_s)
    }
}

/// What the vehicle presents to the flow during one flight phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroConfig {
    /// Drag area that does not change within the phase (capsule, fully open canopies), m².
    pub cd_area_m2: f64,
    /// Lift area C_L·A, m² (zero once the drogues are out).
    pub cl_area_m2: f64,
    /// The bank angle σ(t) flown.
    pub bank: BankProfile,
    /// A canopy still filling in this phase.
    pub canopy: Option<Canopy>,
}

impl AeroConfig {
    #[inline]
    pub fn drag_area_m2(&self, t: f64) -> f64 {
        match &self.canopy {
            Some(c) => self.cd_area_m2 + c.drag_area_m2(t),
            None => self.cd_area_m2,
        }
    }
}

/// Eqs. 7–12 plus dQ/dt = q̇ (Eq. 14) for one vehicle in one phase.
pub struct EntryDynamics<'a, D: DensityModel> {
    pub planet: Planet,
    pub density: &'a D,
    pub mass_kg: f64,
    pub aero: AeroConfig,
    /// K / √r_n of Eq. 14.
    pub heat_coeff: f64,
    pub radiative: Radiative,
}

/// What the kernel watches along a trajectory, from one atmosphere lookup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Observables {
    pub mach: f64,
    /// √(L² + D²)/(m g0), g.
    pub load_factor: f64,
    /// ½ ρ V², Pa.
    pub dynamic_pressure: f64,
    /// Stagnation heat rate, convective plus radiative, W/m².
    pub heat_rate: f64,
    /// Convective stagnation heat rate, W/m² (Eq. 14).
    pub convective: f64,
    pub radiative: f64,
    /// The radiative correlation is evaluated inside its fit range here (or gives nothing).
    pub radiative_in_range: bool,
}

impl<D: DensityModel> EntryDynamics<'_, D> {
    /// Mach number, load factor and heat rate at `(t, y)`.
    #[inline]
    pub(crate) fn observe(&self, t: f64, y: &EntryState) -> Observables {
        let (rho, a) = self.density.density_and_sound_speed(y[H]);
        let v = y[V];
        let q = 0.5 * rho * v * v;
        let cd = self.aero.drag_area_m2(t);
        let cl = self.aero.cl_area_m2;
        let convective = self.convective_rate(rho, v);
        let radiative = self.radiative.rate_w_m2(rho, v);
        Observables {
            mach: v / a,
            load_factor: q * (cd * cd + cl * cl).sqrt() / (self.mass_kg * G0_M_S2),
            dynamic_pressure: q,
            heat_rate: convective + radiative,
            convective,
            radiative,
            radiative_in_range: radiative == 0.0 || self.radiative.in_range(v),
        }
    }

    /// Convective stagnation heat rate at density `rho` and speed `v`, W/m² (Eq. 14).
    #[inline]
    pub(crate) fn convective_rate(&self, rho: f64, v: f64) -> f64 {
        self.heat_coeff * rho.sqrt() * v * v * v
    }

    /// Aerodynamic load factor √(L² + D²) / (m g0), in g.
    #[inline]
    pub(crate) fn load_factor(&self, t: f64, y: &EntryState) -> f64 {
        let rho = self.density.density(y[H]);
        let q = 0.5 * rho * y[V] * y[V];
        let cd = self.aero.drag_area_m2(t);
        let cl = self.aero.cl_area_m2;
        q * (cd * cd + cl * cl).sqrt() / (self.mass_kg * G0_M_S2)
    }

    /// Stagnation heat rates (convective, radiative), W/m².
    #[inline]
    pub(crate) fn heat_rates(&self, y: &EntryState) -> (f64, f64) {
        let rho = self.density.density(y[H]);
        let v = y[V];
        (
            self.convective_rate(rho, v),
            self.radiative.rate_w_m2(rho, v),
        )
    }

    /// Mach number (no wind: airspeed = Earth-relative speed).
    #[inline]
    pub fn mach(&self, y: &EntryState) -> f64 {
        let (_, a) = self.density.density_and_sound_speed(y[H]);
        y[V] / a
    }
}

/// A kink predicted within this fraction of either end of a step is left inside it: straddling
/// a kink by a part δ of the step costs an error ∝ δ², which is small there, while cutting would
/// cost a short extra step.
const KINK_MARGIN: f64 = 0.1;
/// A step cut at a predicted altitude kink ends this fraction past the prediction, so that the
/// prediction's own error more often leaves a small straddle than a short step before the kink.
const KINK_OVERSHOOT: f64 = 1e-6;

/// First τ in (0, h] with c + b τ + a τ² = 0, if any.
#[inline]
fn first_crossing(c: f64, b: f64, a: f64, h: f64) -> Option<f64> {
    let roots = if a.abs() * h < 1e-9 * b.abs() {
        [-c / b, f64::NAN]
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return None;
        }
        // Citardauq form for the root that would cancel.
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        [q / a, c / q]
    };
    roots
        .into_iter()
        .filter(|&r| r > 0.0 && r <= h)
        .min_by(f64::total_cmp)
}

/// `h`, or the part of it up to the earliest kink at `tau` (plus `overshoot` of it) when that
/// kink falls well inside the step; kinks close to the start are already behind.
#[inline]
fn cut_at(h: f64, tau: f64, overshoot: f64) -> f64 {
    if tau > KINK_MARGIN * h && tau < (1.0 - KINK_MARGIN) * h {
        tau * (1.0 + overshoot)
    } else {
        h
    }
}

impl<D: DensityModel> EntryDynamics<'_, D> {
    /// Time until the altitude first crosses a kink of the atmosphere within `h`, from the
    /// quadratic ḣ, ḧ extrapolation (ḧ from Eqs. 7, 8 and 10); crossings within the first
    /// [`KINK_MARGIN`] of the step are skipped (two kinks can lie metres apart).
    #[inline]
    fn next_altitude_kink(&self, y: &EntryState, f: &EntryState, h: f64) -> Option<f64> {
        let kinks = self.density.kinks_m();
        let (z0, zd) = (y[H], f[H]);
        // sin γ = ḣ / V (Eq. 10), cos γ ≥ 0 on every entry trajectory.
        let sg = (zd / y[V]).clamp(-1.0, 1.0);
        let cg = (1.0 - sg * sg).sqrt();
        let a = 0.5 * (f[V] * sg + y[V] * cg * f[GAMMA]);
        let z1 = z0 + h * (zd + a * h);
        let (mut lo, mut hi) = (z0.min(z1), z0.max(z1));
        let t_vertex = -zd / (2.0 * a);
        if t_vertex > 0.0 && t_vertex < h {
            let zv = z0 + 0.5 * zd * t_vertex;
            lo = lo.min(zv);
            hi = hi.max(zv);
        }
        let i = kinks.partition_point(|&k| k <= lo);
        kinks[i..]
            .iter()
            .take_while(|&&k| k < hi)
            .filter_map(|&k| first_crossing(z0 - k, zd, a, h))
            .filter(|&tau| tau > KINK_MARGIN * h)
            .min_by(f64::total_cmp)
    }
}

impl<D: DensityModel> EntryDynamics<'_, D> {
    /// Time until the radiative correlation's nose-radius exponent reaches its bound within
    /// `h`, from the linear extrapolation of ln a − ln a_max (its rate from V̇, ḣ and the
    /// local density scale height).
    #[inline]
    fn next_exponent_kink(&self, y: &EntryState, f: &EntryState, h: f64) -> Option<f64> {
        let (c, kv, kr, ln_a_max) = self.radiative.exponent_law()?;
        if y[V] <= self.radiative.floor_m_s() {
            return None;
        }
        const DZ: f64 = 50.0;
        let (r0, r1) = (self.density.density(y[H]), self.density.density(y[H] + DZ));
        if !(r0 > 0.0 && r1 > 0.0) {
            return None;
        }
        let ln_r0 = r0.ln();
        let g = c + kv * y[V].ln() + kr * ln_r0 - ln_a_max;
        let dg = kv * f[V] / y[V] + kr * (r1.ln() - ln_r0) / DZ * f[H];
        let tau = -g / dg;
        (tau > KINK_MARGIN * h && tau < h).then_some(tau)
    }

    /// Time until the speed first crosses a kink of the radiative correlation within `h`, from
    /// the linear V̇ extrapolation (the speed changes slowly against the step).
    #[inline]
    fn next_speed_kink(&self, y: &EntryState, f: &EntryState, h: f64) -> Option<f64> {
        let kinks = self.radiative.kinks_m_s();
        if kinks.is_empty() || f[V] == 0.0 {
            return None;
        }
        let (v0, v1) = (y[V], y[V] + h * f[V]);
        let (lo, hi) = (v0.min(v1), v0.max(v1));
        let i = kinks.partition_point(|&k| k <= lo);
        kinks[i..]
            .iter()
            .take_while(|&&k| k < hi)
            .map(|&k| (k - v0) / f[V])
            .filter(|&tau| tau > KINK_MARGIN * h)
            .min_by(f64::total_cmp)
    }
}

impl<D: DensityModel> OdeSystem<N> for EntryDynamics<'_, D> {
    /// Ends steps at the end of a canopy fill (known in time) and at the atmosphere's layer
    /// boundaries (predicted in altitude).
    #[inline]
    fn limit_step(&self, t: f64, y: &EntryState, dydt: &EntryState, h: f64) -> f64 {
        let mut h = h;
        if let Some(c) = &self.aero.canopy {
            let end = c.deploy_time_s + c.fill_time_s;
            if end > t {
                h = cut_at(h, end - t, 0.0);
            }
        }
        if let Some(tau) = self.next_speed_kink(y, dydt, h) {
            h = cut_at(h, tau, KINK_OVERSHOOT);
        }
        if let Some(tau) = self.next_exponent_kink(y, dydt, h) {
            h = cut_at(h, tau, KINK_OVERSHOOT);
        }
        match self.next_altitude_kink(y, dydt, h) {
            Some(tau) => cut_at(h, tau, KINK_OVERSHOOT),
            None => h,
        }
    }

    #[inline]
    fn rhs(&self, t: f64, y: &EntryState) -> EntryState {
        let v = y[V];
        let h = y[H];
        // Inline (physics::trig): three libm calls were 40 % of a general-heading RHS.
        let (sg, cg) = sin_cos(y[GAMMA]);
        let (sp, cp) = sin_cos(y[PSI]);
        let (sf, cf) = sin_cos(y[LAT]);
        let r = self.planet.radius_m + h;
        let g = self.planet.mu_m3_s2 / (r * r);
        let w = self.planet.omega_rad_s;

        let rho = self.density.density(h);
        let q_over_m = 0.5 * rho * v * v / self.mass_kg;
        let drag = q_over_m * self.aero.drag_area_m2(t); // D/m
        let lift = q_over_m * self.aero.cl_area_m2; // L/m
        let (cos_bank, sin_bank) = self.aero.bank.cos_sin(t);

        // Reciprocals once: the equations divide by r, V, cos γ and cos φ again and again.
        let inv_r = 1.0 / r;
        let inv_v = 1.0 / v;
        let inv_cg = 1.0 / cg;
        let tan_f = sf / cf;
        let wwr = w * w * r;
        // Eq. 7 (thrust zero during entry).
        let dv = -drag - g * sg + wwr * cf * (sg * cf - cg * sf * sp);
        // Eq. 8, lift term L cos σ / (m V) = ρ V (L/D) cos σ / (2β).
        let dgamma = (v * cg * inv_r - g * cg * inv_v)
            + lift * cos_bank * inv_v
            + 2.0 * w * cf * cp
            + wwr * inv_v * cf * (cg * cf + sg * sf * sp);
        // Eq. 9, with the bank term −L sin σ / (m V cos γ) (see module docs for the sign).
        let dpsi = -lift * sin_bank * inv_v * inv_cg - v * cg * cp * tan_f * inv_r
            + 2.0 * w * (sg * inv_cg * cf * sp - sf)
            - wwr * inv_v * inv_cg * sf * cf * cp;
        // Eqs. 10–12.
        let dh = v * sg;
        let vh_r = v * cg * inv_r;
        let dlon = vh_r * cp / cf;
        let dlat = vh_r * sp;
        // Eq. 14: dQ/dt = q̇, and the same for the radiative load.
        let dq = self.convective_rate(rho, v);
        let dq_rad = self.radiative.rate_w_m2(rho, v);
        EntryState::from([dv, dgamma, dpsi, dh, dlon, dlat, dq, dq_rad])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_crossing_is_the_earliest_root_in_the_step() {
        // 100 − 50τ = 0 at τ = 2 (linear: a = 0).
        assert_eq!(first_crossing(100.0, -50.0, 0.0, 5.0), Some(2.0));
        // 100 − 50τ + 5τ² = 0 at τ = 5 − √5 and 5 + √5; the first is in (0, 5].
        let tau = first_crossing(100.0, -50.0, 5.0, 5.0).unwrap();
        assert!((tau - (5.0 - 5f64.sqrt())).abs() < 1e-12, "{tau}");
        // No real root (the path turns before the kink), or a root past the step.
        assert_eq!(first_crossing(100.0, -10.0, 1.0, 50.0), None);
        assert_eq!(first_crossing(100.0, -50.0, 0.0, 1.5), None);
        // Climbing away from a kink below: the only root is in the past.
        assert_eq!(first_crossing(100.0, 50.0, 0.0, 5.0), None);
    }

    #[test]
    fn steps_are_cut_only_at_kinks_well_inside_them() {
        assert_eq!(cut_at(10.0, 5.0, 0.0), 5.0);
        assert!((cut_at(10.0, 5.0, 1e-6) - 5.000005).abs() < 1e-12);
        // Within the margin of either end the kink is straddled.
        assert_eq!(cut_at(10.0, 0.5, 0.0), 10.0);
        assert_eq!(cut_at(10.0, 9.5, 0.0), 10.0);
    }
}
