//! Cislunar flight in an Earth-centred inertial frame (ICRF axes): Earth point mass + J2, the
//! Moon as a point mass at its ephemeris position (Eqs. 4–6, with the third-body form chosen in
//! [`EarthMoonGravity`]), and a finite burn when one is on.
//!
//! State (SI): position x, y, z (m), velocity vx, vy, vz (m/s), mass m (kg). Time is mission
//! time in seconds after the epoch; the Moon is looked up at TDB `epoch_tdb_s + t`.
//!
//! A burn pushes with force T along a unit vector given by its steering law and burns
//! propellant at ṁ = −T / (Isp g0).

use nalgebra::Vector3;

use crate::integrate::{OdeSystem, State};
use crate::physics::constants::G0_M_S2;
use crate::physics::ephemeris::MoonEphemeris;
use crate::physics::gravity::EarthMoonGravity;

pub const N: usize = 7;
pub(crate) const MASS: usize = 6;

pub(crate) type CislunarState = State<N>;

/// Position of a state.
#[inline]
pub fn position(y: &CislunarState) -> Vector3<f64> {
    Vector3::new(y[0], y[1], y[2])
}

/// Velocity of a state.
#[inline]
pub fn velocity(y: &CislunarState) -> Vector3<f64> {
    Vector3::new(y[3], y[4], y[5])
}

/// A state from position, velocity and mass.
pub fn state(r: &Vector3<f64>, v: &Vector3<f64>, mass_kg: f64) -> CislunarState {
    CislunarState::from([r.x, r.y, r.z, v.x, v.y, v.z, mass_kg])
}

named_enum! {
    /// The body a velocity-pointing burn is steered relative to.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Body {
        Earth = "earth",
        Moon = "moon",
    }
}

/// Where the thrust points during a burn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Steering {
    /// Along (`sign` = +1) or against (−1) the instantaneous velocity relative to a body.
    Velocity { relative_to: Body, sign: f64 },
    /// A fixed inertial unit vector (ICRF).
    Inertial(Vector3<f64>),
}

/// A burn in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thrust {
    pub force_n: f64,
    pub isp_s: f64,
    pub steering: Steering,
}

impl Thrust {
    /// Propellant flow, kg/s (positive).
    pub(crate) fn mass_flow_kg_s(&self) -> f64 {
        self.force_n / (self.isp_s * G0_M_S2)
    }

    /// Burn time that gives the ideal (rocket-equation) velocity change `dv` from mass `m0`:
    /// t = (m0 / ṁ) (1 − exp(−Δv / (Isp g0))).
    pub(crate) fn duration_for_dv(&self, m0: f64, dv: f64) -> f64 {
        let ve = self.isp_s * G0_M_S2;
        m0 / self.mass_flow_kg_s() * (1.0 - (-dv.abs() / ve).exp())
    }
}

/// Eqs. 4–6 (with the chosen third-body form) plus an optional burn.
pub struct CislunarDynamics<'a, E: MoonEphemeris + ?Sized> {
    pub gravity: EarthMoonGravity,
    pub moon: &'a E,
    /// TDB seconds since J2000 at mission time 0.
    pub epoch_tdb_s: f64,
    pub thrust: Option<Thrust>,
}

impl<E: MoonEphemeris + ?Sized> CislunarDynamics<'_, E> {
    /// Unit thrust direction at `(t, y)`.
    #[inline]
    pub(crate) fn thrust_direction(
        &self,
        steering: &Steering,
        t: f64,
        y: &CislunarState,
    ) -> Vector3<f64> {
        match *steering {
            Steering::Inertial(u) => u,
            Steering::Velocity { relative_to, sign } => {
                let v = velocity(y);
                let rel = match relative_to {
                    Body::Earth => v,
                    Body::Moon => v - self.moon.state(self.epoch_tdb_s + t).velocity_m_s,
                };
                rel * (sign / rel.norm())
            }
        }
    }

    /// The Moon's geocentric position at mission time `t`.
    #[inline]
    pub(crate) fn moon_position(&self, t: f64) -> Vector3<f64> {
        self.moon.position(self.epoch_tdb_s + t)
    }
}

impl<E: MoonEphemeris + ?Sized> OdeSystem<N> for CislunarDynamics<'_, E> {
    #[inline]
    fn rhs(&self, t: f64, y: &CislunarState) -> CislunarState {
        let r = position(y);
        let r_moon = self.moon_position(t);
        let mut a = self.gravity.acceleration(&r, &r_moon);
        let mut dm = 0.0;
        if let Some(th) = &self.thrust {
            let u = self.thrust_direction(&th.steering, t, y);
            a += u * (th.force_n / y[MASS]);
            dm = -th.mass_flow_kg_s();
        }
        CislunarState::from([y[3], y[4], y[5], a.x, a.y, a.z, dm])
    }
}
