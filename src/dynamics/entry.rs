//! Three-degree-of-freedom point-mass entry over a rotating spherical Earth (Eqs. 7–12).
//!
//! State (SI): Earth-relative speed V, flight-path angle γ (negative below the local horizon),
//! heading ψ (measured north from east), altitude h, longitude θ, latitude φ, and the
//! stagnation heat load Q = ∫ q̇ dt (J/m²), integrated with the trajectory so that it is as
//! accurate as the trajectory itself.
//!
//! Bank angle σ tilts the lift vector: L cos σ enters the γ equation and L sin σ the ψ
//! equation. Positive σ banks to the right, turning the velocity clockwise seen from above,
//! which *decreases* ψ because ψ is measured counter-clockwise (north from east). With ψ
//! measured from north instead, Eq. 9 is Vinh's heading equation with the signs flipped.

use crate::integrate::{OdeSystem, State};
use crate::physics::constants::{EARTH_MU_M3_S2, EARTH_OMEGA_RAD_S, EARTH_RADIUS_M, G0_M_S2};
use crate::physics::density::DensityModel;
use crate::physics::vehicle::inflation_fraction;

pub const N: usize = 7;
pub const V: usize = 0;
pub const GAMMA: usize = 1;
pub const PSI: usize = 2;
pub const H: usize = 3;
pub const LON: usize = 4;
pub const LAT: usize = 5;
pub const HEAT: usize = 6;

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
    pub cos_bank: f64,
    pub sin_bank: f64,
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
}

/// What the kernel watches along a trajectory, from one atmosphere lookup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observables {
    pub mach: f64,
    /// √(L² + D²)/(m g0), g.
    pub load_factor: f64,
    /// Stagnation heat rate, W/m² (Eq. 14).
    pub heat_rate: f64,
}

impl<D: DensityModel> EntryDynamics<'_, D> {
    /// Mach number, load factor and heat rate at `(t, y)`.
    #[inline]
    pub fn observe(&self, t: f64, y: &EntryState) -> Observables {
        let (rho, a) = self.density.density_and_sound_speed(y[H]);
        let v = y[V];
        let q = 0.5 * rho * v * v;
        let cd = self.aero.drag_area_m2(t);
        let cl = self.aero.cl_area_m2;
        Observables {
            mach: v / a,
            load_factor: q * (cd * cd + cl * cl).sqrt() / (self.mass_kg * G0_M_S2),
            heat_rate: self.heat_coeff * rho.sqrt() * v * v * v,
        }
    }

    /// Aerodynamic load factor √(L² + D²) / (m g0), in g.
    #[inline]
    pub fn load_factor(&self, t: f64, y: &EntryState) -> f64 {
        let rho = self.density.density(y[H]);
        let q = 0.5 * rho * y[V] * y[V];
        let cd = self.aero.drag_area_m2(t);
        let cl = self.aero.cl_area_m2;
        q * (cd * cd + cl * cl).sqrt() / (self.mass_kg * G0_M_S2)
    }

    /// Stagnation heat rate q̇, W/m² (Eq. 14).
    #[inline]
    pub fn heat_rate(&self, y: &EntryState) -> f64 {
        let rho = self.density.density(y[H]);
        let v = y[V];
        self.heat_coeff * rho.sqrt() * v * v * v
    }

    /// Mach number (no wind: airspeed = Earth-relative speed).
    #[inline]
    pub fn mach(&self, y: &EntryState) -> f64 {
        let (_, a) = self.density.density_and_sound_speed(y[H]);
        y[V] / a
    }
}

impl<D: DensityModel> OdeSystem<N> for EntryDynamics<'_, D> {
    #[inline]
    fn rhs(&self, t: f64, y: &EntryState) -> EntryState {
        let v = y[V];
        let h = y[H];
        let (sg, cg) = y[GAMMA].sin_cos();
        let (sp, cp) = y[PSI].sin_cos();
        let (sf, cf) = y[LAT].sin_cos();
        let r = self.planet.radius_m + h;
        let g = self.planet.mu_m3_s2 / (r * r);
        let w = self.planet.omega_rad_s;

        let rho = self.density.density(h);
        let q_over_m = 0.5 * rho * v * v / self.mass_kg;
        let drag = q_over_m * self.aero.drag_area_m2(t); // D/m
        let lift = q_over_m * self.aero.cl_area_m2; // L/m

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
            + lift * self.aero.cos_bank * inv_v
            + 2.0 * w * cf * cp
            + wwr * inv_v * cf * (cg * cf + sg * sf * sp);
        // Eq. 9, with the bank term −L sin σ / (m V cos γ) (see module docs for the sign).
        let dpsi = -lift * self.aero.sin_bank * inv_v * inv_cg - v * cg * cp * tan_f * inv_r
            + 2.0 * w * (sg * inv_cg * cf * sp - sf)
            - wwr * inv_v * inv_cg * sf * cf * cp;
        // Eqs. 10–12.
        let dh = v * sg;
        let vh_r = v * cg * inv_r;
        let dlon = vh_r * cp / cf;
        let dlat = vh_r * sp;
        // Eq. 14: dQ/dt = q̇.
        let dq = self.heat_coeff * rho.sqrt() * v * v * v;
        EntryState::from([dv, dgamma, dpsi, dh, dlon, dlat, dq])
    }
}
