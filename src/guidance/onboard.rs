//! The flight computer's own model of its flight, for its predictions: the kernel's 3-DOF
//! physics (Eqs. 7–12 over the rotating Earth, point-mass gravity, drag along and lift across
//! the Earth-relative velocity) written in Cartesian Earth-fixed coordinates, so that a
//! right-hand side needs no trigonometry (about a third of the spherical one's cost), flown by
//! fixed RK4 steps sized by the flight itself:
//!
//! - in the air, each step removes at most 1/20 of the energy the prediction has to shed
//!   (short steps where drag is strong, long ones where it is weak), at most
//!   [`MAX_AIR_STEP_S`];
//! - out of it (a skip's arc), [`MAX_COAST_STEP_S`];
//! - under the canopies, one drag time constant V/D, at the step's end as well as its start
//!   (a filling canopy's drag grows within the step): the descent is drag-dominated, and RK4
//!   on it is stable to about 1.4 V/D.
//!
//! The kernel stays the truth: `tests` pin this model against it on open-loop entries. Not
//! flown by `integrate::driver`: a prediction is the flight computer's own integrator (fixed
//! steps on a trigonometry-free state are its cost), with two stops, each interpolated in its
//! last step, and no events to locate.

use crate::dynamics::entry::{Canopy, EntryState, Planet, GAMMA, H, LAT, LON, PSI, V};
use crate::physics::density::DensityModel;

/// Longest step in the sensible atmosphere, s.
/// (4 s and 8 s land within 0.05 km of each other on open-loop entries, 8 s in ~40 % fewer
/// steps; 12–16 s lose up to 0.7 km.)
pub const MAX_AIR_STEP_S: f64 = 8.0;
/// Longest step out of it (a near-Keplerian arc), s.
pub const MAX_COAST_STEP_S: f64 = 20.0;
/// Out of the air, falling toward it, a step ends at most this far below [`AIR_TOP_M`], m,
/// so that the arc meets the air within a step or two.
pub(crate) const COAST_CLIMB_M: f64 = 3_000.0;
/// Where the air the predictions care about starts, m.
pub(crate) const AIR_TOP_M: f64 = 130_000.0;
/// In the air, the most a step may climb or fall, m: half a scale height.
pub(crate) const ALTITUDE_STEP_M: f64 = 3_500.0;
/// Share of the energy to shed that one step in the air may remove.
pub(crate) const ENERGY_STEP: f64 = 1.0 / 20.0;
/// Steps under the canopies, in drag time constants V/D (0.6 and 1.0 land within 5 m of each
/// other; 1.3 is 90 m off, near RK4's stability limit).
pub(crate) const TAIL_STEP_TAUS: f64 = 1.0;

type V3 = [f64; 3];

#[inline(always)]
fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Position and Earth-relative velocity in the Earth-fixed frame (z the rotation axis), m and
/// m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cart {
    pub r: V3,
    pub v: V3,
}

impl Cart {
    /// The kernel's state (V, γ, ψ, h, longitude, latitude) in these coordinates.
    pub(crate) fn from_state(y: &EntryState, planet: &Planet) -> Self {
        let (sf, cf) = y[LAT].sin_cos();
        let (sl, cl) = y[LON].sin_cos();
        let up = [cf * cl, cf * sl, sf];
        let east = [-sl, cl, 0.0];
        let north = [-sf * cl, -sf * sl, cf];
        let (sg, cg) = y[GAMMA].sin_cos();
        let (sp, cp) = y[PSI].sin_cos();
        let (ve, vn, vu) = (y[V] * cg * cp, y[V] * cg * sp, y[V] * sg);
        let r = planet.radius_m + y[H];
        Self {
            r: std::array::from_fn(|i| r * up[i]),
            v: std::array::from_fn(|i| ve * east[i] + vn * north[i] + vu * up[i]),
        }
    }

    pub fn radius(&self) -> f64 {
        dot(&self.r, &self.r).sqrt()
    }

    pub fn speed(&self) -> f64 {
        dot(&self.v, &self.v).sqrt()
    }

    /// The radial velocity ṙ (positive climbing), m/s.
    pub(crate) fn radial_speed(&self) -> f64 {
        dot(&self.r, &self.v) / self.radius()
    }

    /// Latitude and longitude, rad.
    pub(crate) fn lat_lon(&self) -> (f64, f64) {
        let r = self.radius();
        (
            (self.r[2] / r).clamp(-1.0, 1.0).asin(),
            self.r[1].atan2(self.r[0]),
        )
    }

    pub fn is_finite(&self) -> bool {
        self.r.iter().chain(&self.v).all(|x| x.is_finite())
    }
}

/// The vehicle the flight computer knows, in one flight phase: its mass, drag and lift areas
/// (a canopy filling as the kernel's does), the bank, and the air it believes in.
pub struct Model<'a, D> {
    pub planet: Planet,
    pub air: &'a D,
    pub mass_kg: f64,
    pub cd_area_m2: f64,
    pub cl_area_m2: f64,
    pub canopy: Option<Canopy>,
    pub cos_bank: f64,
    pub sin_bank: f64,
}

impl<D: DensityModel> Model<'_, D> {
    #[inline(always)]
    fn drag_area(&self, t: f64) -> f64 {
        match &self.canopy {
            Some(c) => self.cd_area_m2 + c.drag_area_m2(t),
            None => self.cd_area_m2,
        }
    }

    /// The acceleration in the rotating frame: gravity, Coriolis, centrifugal, drag against
    /// the Earth-relative velocity, lift across it banked by σ (σ > 0 turns right).
    #[inline(always)]
    fn accel(&self, t: f64, r: &V3, v: &V3) -> V3 {
        let rho = self.air.density(dot(r, r).sqrt() - self.planet.radius_m);
        self.accel_in(t, r, v, rho)
    }

    /// [`Self::accel`] in air of density `rho` (the caller's lookup at `r`).
    #[inline(always)]
    fn accel_in(&self, t: f64, r: &V3, v: &V3, rho: f64) -> V3 {
        let p = &self.planet;
        let rr = dot(r, r);
        let rn = rr.sqrt();
        let inv_r = 1.0 / rn;
        let g = p.mu_m3_s2 * inv_r / rr;
        let w = p.omega_rad_s;
        let vv = dot(v, v);
        let speed = vv.sqrt();
        let q_over_m = 0.5 * rho * vv / self.mass_kg;
        let drag = q_over_m * self.drag_area(t) / speed.max(1e-9);
        // −g r̂ − 2 ω×v − ω×(ω×r), ω along z.
        let mut a = [
            -g * r[0] + 2.0 * w * v[1] + w * w * r[0],
            -g * r[1] - 2.0 * w * v[0] + w * w * r[1],
            -g * r[2],
        ];
        for i in 0..3 {
            a[i] -= drag * v[i];
        }
        if self.cl_area_m2 != 0.0 && speed > 0.0 {
            // Lift up: the part of r̂ across v; right: v̂ × up.
            let vr = dot(v, r) * inv_r / speed;
            let inv_v = 1.0 / speed;
            let up: V3 = std::array::from_fn(|i| r[i] * inv_r - vr * v[i] * inv_v);
            let nu = dot(&up, &up).sqrt();
            if nu > 0.0 {
                let up: V3 = up.map(|x| x / nu);
                let vh: V3 = v.map(|x| x * inv_v);
                let right = cross(&vh, &up);
                let lift = q_over_m * self.cl_area_m2;
                for i in 0..3 {
                    a[i] += lift * (self.cos_bank * up[i] + self.sin_bank * right[i]);
                }
            }
        }
        a
    }

    /// One RK4 step of `dt` from `(t, s)`.
    pub fn step(&self, t: f64, s: &Cart, dt: f64) -> Cart {
        let rho = self.air.density(s.radius() - self.planet.radius_m);
        self.step_in(t, s, dt, rho)
    }

    /// [`Self::step`] with the density at `s` given (a caller that looked it up already
    /// saves one of the step's four lookups).
    #[inline]
    pub(crate) fn step_in(&self, t: f64, s: &Cart, dt: f64, rho: f64) -> Cart {
        let h2 = 0.5 * dt;
        let add = |x: &V3, k: &V3, f: f64| -> V3 { std::array::from_fn(|i| x[i] + f * k[i]) };
        let a1 = self.accel_in(t, &s.r, &s.v, rho);
        let (r2, v2) = (add(&s.r, &s.v, h2), add(&s.v, &a1, h2));
        let a2 = self.accel(t + h2, &r2, &v2);
        let (r3, v3) = (add(&s.r, &v2, h2), add(&s.v, &a2, h2));
        let a3 = self.accel(t + h2, &r3, &v3);
        let (r4, v4) = (add(&s.r, &v3, dt), add(&s.v, &a3, dt));
        let a4 = self.accel(t + dt, &r4, &v4);
        let r =
            std::array::from_fn(|i| s.r[i] + dt / 6.0 * (s.v[i] + 2.0 * (v2[i] + v3[i]) + v4[i]));
        let v =
            std::array::from_fn(|i| s.v[i] + dt / 6.0 * (a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i]));
        Cart { r, v }
    }

    /// The drag deceleration at `(t, s)`, m/s².
    pub fn drag(&self, t: f64, s: &Cart) -> f64 {
        let rho = self.air.density(s.radius() - self.planet.radius_m);
        let vv = dot(&s.v, &s.v);
        0.5 * rho * vv * self.drag_area(t) / self.mass_kg
    }
}

/// The onboard vehicle under its canopies: what [`fly_tail`] needs.
pub(crate) struct Tail<'a, D> {
    pub planet: Planet,
    pub air: &'a D,
    pub mass_kg: f64,
    /// The capsule's own drag area, m².
    pub capsule_cd_area_m2: f64,
    pub drogue: Canopy,
    pub main: Canopy,
    pub main_deploy_mach: f64,
    pub release_drogues_at_main: bool,
}

/// Flies the canopies from `(t, s)` at drogue deploy: drogues (their `deploy_time_s` taken as
/// `t`) to the main deploy Mach number, then the mains over their fill; the near-vertical
/// descent after it (a few hundred metres of drift) is left out. Steps of
/// [`TAIL_STEP_TAUS`] drag time constants. Returns (latitude, longitude, time) at the end;
/// None when the flight does not end finite.
pub(crate) fn fly_tail<D: DensityModel>(
    k: &Tail<'_, D>,
    t: f64,
    s: &Cart,
) -> Option<(f64, f64, f64)> {
    let (end, t) = fly_tail_to(k, t, s)?;
    let (lat, lon) = end.lat_lon();
    Some((lat, lon, t))
}

/// [`fly_tail`]'s end state and time.
fn fly_tail_to<D: DensityModel>(k: &Tail<'_, D>, t: f64, s: &Cart) -> Option<(Cart, f64)> {
    let (mut t, mut s) = (t, *s);
    let t_end = t + 5_000.0;
    let model = |cd_area: f64, canopy: Canopy| Model {
        planet: k.planet,
        air: k.air,
        mass_kg: k.mass_kg,
        cd_area_m2: cd_area,
        cl_area_m2: 0.0,
        canopy: Some(canopy),
        cos_bank: 1.0,
        sin_bank: 0.0,
    };
    let altitude = |s: &Cart| s.radius() - k.planet.radius_m;
    // A drag time constant at the step's start, and again at its end (a filling canopy's
    // drag grows within the step: the end's is the one the step must respect).
    let tau_step = |m: &Model<'_, D>, t: f64, s: &Cart| {
        let at = |tt: f64| (TAIL_STEP_TAUS * s.speed() / m.drag(tt, s).max(1e-6)).clamp(0.05, 20.0);
        let dt = at(t);
        dt.min(at(t + dt)).min(at(t + 0.5 * dt))
    };
    // Drogues, to the main deploy Mach number (the crossing interpolated in the last step).
    let drogue = Canopy {
        deploy_time_s: t,
        ..k.drogue
    };
    let m = model(k.capsule_cd_area_m2, drogue);
    while altitude(&s) > 0.0 && t < t_end {
        let mach_gap = |s: &Cart| {
            let (_, a) = k.air.density_and_sound_speed(altitude(s));
            s.speed() - k.main_deploy_mach * a
        };
        let g0 = mach_gap(&s);
        if g0 <= 0.0 {
            break;
        }
        // Within the fill, steps that resolve it.
        let mut dt = tau_step(&m, t, &s);
        if t < drogue.deploy_time_s + drogue.fill_time_s {
            dt = dt.min(0.5 * drogue.fill_time_s.max(0.1));
        }
        let next = m.step(t, &s, dt);
        let g1 = mach_gap(&next);
        if g1 <= 0.0 && g0 > 0.0 {
            let f = (g0 / (g0 - g1)).clamp(0.0, 1.0);
            s = m.step(t, &s, f * dt);
            t += f * dt;
            break;
        }
        s = next;
        t += dt;
    }
    // Mains: their drag area grows over the fill, and the capsule is carried on during it.
    let cd = if k.release_drogues_at_main {
        k.capsule_cd_area_m2
    } else {
        k.capsule_cd_area_m2 + k.drogue.cd_area_m2
    };
    let main = Canopy {
        deploy_time_s: t,
        ..k.main
    };
    let m = model(cd, main);
    let t_open = t + main.fill_time_s;
    while altitude(&s) > 0.0 && t < t_open {
        let dt = tau_step(&m, t, &s).min(t_open - t);
        s = m.step(t, &s, dt);
        t += dt;
    }
    if !s.is_finite() {
        return None;
    }
    Some((s, t))
}

/// A law's last flight of its tail, kept as a displacement in the frame of the state it
/// started from, and reused while later predictions reach drogue deploy in nearly the same
/// state: late in a flight they all do (successive predictions arrive within tens of metres
/// and a tenth of a degree), and the tail is a third of a prediction's steps.
///
/// Reused within [`TailMemo::ALTITUDE_M`], [`TailMemo::GAMMA_RAD`], [`TailMemo::SPEED_M_S`]
/// and the same density gain (to [`TailMemo::GAIN`]): there the end moves by 15 m at most
/// against the tail flown (a test bounds it), against a predictor error of 20–90 m. Its frame is the state's
/// own (up, the Earth-relative horizontal velocity, across it), so heading, latitude and
/// longitude do not enter the key: they only rotate the frame.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct TailMemo {
    /// (altitude, flight-path angle, speed, density gain) it was flown from.
    key: Option<[f64; 4]>,
    along_m: f64,
    cross_m: f64,
    duration_s: f64,
}

/// The frame of a state: (up, along the horizontal velocity, across it), or None when the
/// flight is vertical.
fn tail_frame(s: &Cart) -> Option<(V3, V3, V3)> {
    let r = s.radius();
    let up: V3 = std::array::from_fn(|i| s.r[i] / r);
    let vr = dot(&s.v, &up);
    let h: V3 = std::array::from_fn(|i| s.v[i] - vr * up[i]);
    let hn = dot(&h, &h).sqrt();
    if hn < 1e-3 * s.speed().max(1.0) {
        return None;
    }
    let along: V3 = std::array::from_fn(|i| h[i] / hn);
    let across = [
        up[1] * along[2] - up[2] * along[1],
        up[2] * along[0] - up[0] * along[2],
        up[0] * along[1] - up[1] * along[0],
    ];
    Some((up, along, across))
}

impl TailMemo {
    pub(crate) const ALTITUDE_M: f64 = 50.0;
    pub(crate) const GAMMA_RAD: f64 = 0.2 * std::f64::consts::PI / 180.0;
    pub(crate) const SPEED_M_S: f64 = 1.0;
    pub(crate) const GAIN: f64 = 2e-3;

    /// (latitude, longitude, time) at the tail's end from `(t, s)` at drogue deploy, as
    /// [`fly_tail`] gives it: its remembered displacement when the state matches, else
    /// flown (and remembered). `gain` is the density gain of `k`'s atmosphere.
    pub fn splash<D: DensityModel>(
        &mut self,
        k: &Tail<'_, D>,
        t: f64,
        s: &Cart,
        gain: f64,
    ) -> Option<(f64, f64, f64)> {
        let speed = s.speed();
        let key = [
            s.radius() - k.planet.radius_m,
            (s.radial_speed() / speed.max(1e-9)).clamp(-1.0, 1.0).asin(),
            speed,
            gain,
        ];
        let frame = tail_frame(s);
        if let (Some(old), Some((up, along, across))) = (self.key, frame) {
            if (key[0] - old[0]).abs() <= Self::ALTITUDE_M
                && (key[1] - old[1]).abs() <= Self::GAMMA_RAD
                && (key[2] - old[2]).abs() <= Self::SPEED_M_S
                && (key[3] - old[3]).abs() <= Self::GAIN * old[3]
            {
                let r = s.radius();
                let e: V3 = std::array::from_fn(|i| {
                    up[i] + (self.along_m * along[i] + self.cross_m * across[i]) / r
                });
                let end = Cart { r: e, v: s.v };
                let (lat, lon) = end.lat_lon();
                return Some((lat, lon, t + self.duration_s));
            }
        }
        let (end, t_end) = fly_tail_to(k, t, s)?;
        if let Some((up, along, across)) = frame {
            // The end's direction from the start's, on the start's sphere.
            let (r0, r1) = (s.radius(), end.radius());
            let d: V3 = std::array::from_fn(|i| r0 * (end.r[i] / r1 - up[i]));
            *self = Self {
                key: Some(key),
                along_m: dot(&d, &along),
                cross_m: dot(&d, &across),
                duration_s: t_end - t,
            };
        }
        let (lat, lon) = end.lat_lon();
        Some((lat, lon, t_end))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::entry::{AeroConfig, EntryDynamics};
    use crate::integrate::advance;
    use crate::physics::atmosphere::standard_table;
    use crate::physics::heating::Radiative;

    /// The Cartesian model and the kernel's spherical Eqs. 7–12 are one physics: a lifting,
    /// banked flight from the entry interface over the rotating Earth, in the same small RK4
    /// steps, ends at the same place to rounding.
    #[test]
    fn the_cartesian_model_is_the_kernels_physics() {
        let planet = Planet::earth(true);
        let air = standard_table();
        let (cd, cl, m, sigma) = (27.6, 9.0, 9_230.0, 1.2f64);
        let y0 = EntryState::from([
            11_000.0,
            (-6.13f64).to_radians(),
            0.6,
            120_000.0,
            0.4,
            0.5,
            0.0,
            0.0,
        ]);
        let kernel = EntryDynamics {
            planet,
            density: air,
            mass_kg: m,
            aero: AeroConfig {
                cd_area_m2: cd,
                cl_area_m2: cl,
                bank: crate::dynamics::bank::BankProfile::constant(sigma),
                canopy: None,
            },
            heat_coeff: 0.0,
            radiative: Radiative::NONE,
        };
        let model = Model {
            planet,
            air,
            mass_kg: m,
            cd_area_m2: cd,
            cl_area_m2: cl,
            canopy: None,
            cos_bank: sigma.cos(),
            sin_bank: sigma.sin(),
        };
        let (mut y, mut s, dt) = (y0, Cart::from_state(&y0, &planet), 0.05);
        for k in 0..4_000 {
            let t = k as f64 * dt;
            y = advance(&kernel, t, &y, dt);
            s = model.step(t, &s, dt);
        }
        let c = Cart::from_state(&y, &planet);
        let dr = (0..3)
            .map(|i| (c.r[i] - s.r[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let dv = (0..3)
            .map(|i| (c.v[i] - s.v[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        // Through the dip (the capsule has lost a third of its speed) and climbing out.
        assert!(
            y[H] < 100_000.0 && y[V] < 8_000.0 && y[GAMMA] > 0.0,
            "{y:?}"
        );
        // Measured: 6e-8 m and 8e-10 m/s, the rounding of two formulations.
        assert!(dr < 1e-6 && dv < 1e-8, "{dr} m, {dv} m/s apart after 200 s");
    }

    /// A remembered tail against the tail flown, from drogue deploy states at the edges of
    /// the memo's key and at other headings and latitudes (which only rotate its frame).
    #[test]
    fn a_remembered_tail_lands_where_the_tail_flown_lands() {
        let planet = Planet::earth(true);
        let air = standard_table();
        let vehicle = crate::kernel::EntryVehicle::at_alpha(
            &crate::physics::vehicle::builtin("truncated-sphere").unwrap(),
            (-20f64).to_radians(),
        );
        let tail = crate::guidance::canopy::onboard_tail(&vehicle, planet, air);
        // Drogue deploy as the predictions reach it: Mach 1 near 19.5 km, 45° down.
        let state = |h: f64, v: f64, gamma_deg: f64, heading_deg: f64, lat_deg: f64| {
            let y = EntryState::from([
                v,
                gamma_deg.to_radians(),
                heading_deg.to_radians(),
                h,
                0.3,
                lat_deg.to_radians(),
                0.0,
                0.0,
            ]);
            Cart::from_state(&y, &planet)
        };
        let first = state(19_500.0, 294.0, -45.0, 37.0, 20.0);
        let mut memo = TailMemo::default();
        let (la0, lo0, t0) = memo.splash(&tail, 100.0, &first, 1.0).unwrap();
        // The first call flies it: exactly fly_tail.
        assert_eq!(fly_tail(&tail, 100.0, &first), Some((la0, lo0, t0)));
        for (dh, dv, dg, heading, lat) in [
            (0.0, 0.0, 0.0, 37.0, 20.0),
            (0.0, 0.0, 0.0, 200.0, -50.0),
            (0.0, 0.0, 0.0, 300.0, 65.0),
            (TailMemo::ALTITUDE_M, 0.0, 0.0, 37.0, 20.0),
            (-TailMemo::ALTITUDE_M, TailMemo::SPEED_M_S, 0.19, 120.0, 0.0),
            (
                TailMemo::ALTITUDE_M,
                -TailMemo::SPEED_M_S,
                -0.19,
                37.0,
                20.0,
            ),
        ] {
            let s = state(19_500.0 + dh, 294.0 + dv, -45.0 + dg, heading, lat);
            let mut m = memo;
            let (la, lo, t) = m.splash(&tail, 200.0, &s, 1.0).unwrap();
            let (fa, fo, ft) = fly_tail(&tail, 200.0, &s).unwrap();
            let m_apart = crate::guidance::geo::central_angle(la, lo, fa, fo) * 6_378_137.0;
            // Measured: 0 m for the same state, 5–14 m at other headings and latitudes
            // (Coriolis and gravity differ), up to 15 m at the key's edges, and 0.26 s; the
            // tail itself travels some kilometres.
            assert!(m_apart > 0.0 || (dh, heading) == (0.0, 37.0), "not reused");
            assert!(
                m_apart < 30.0,
                "{dh} {dv} {dg} {heading} {lat}: {m_apart} m"
            );
            assert!((t - ft).abs() < 0.5, "{t} against {ft} s");
        }
        // Outside the key it is flown again.
        let far = state(
            19_500.0 + 2.0 * TailMemo::ALTITUDE_M,
            294.0,
            -45.0,
            37.0,
            20.0,
        );
        let mut m = memo;
        assert_eq!(
            m.splash(&tail, 100.0, &far, 1.0),
            fly_tail(&tail, 100.0, &far)
        );
        let mut m = memo;
        assert_eq!(
            m.splash(&tail, 100.0, &first, 1.01),
            fly_tail(&tail, 100.0, &first)
        );
    }
}
