//! Terminal descent under the mains, as a quasi-steady model.
//!
//! Under the open mains the drag time constant is about half a second while the descent lasts
//! twenty minutes: an explicit integrator of Eqs. 7–12 is held to ~1.5 s steps by stability
//! alone (about 800 steps). Physically the capsule falls at its local terminal speed and
//! drifts horizontally at the speed where drag balances the Coriolis and centrifugal forces, so
//! the descent is integrated with altitude as the independent variable:
//!
//! - vertical: V_t = √(2 m g_eff / (ρ C_D A)), g_eff = g − ω² r cos²φ, plus the first-order lag
//!   of a body descending into denser air, V = V_t (1 + V_t² / (4 g_eff H)), H = −1 / (d ln ρ/dh);
//! - horizontal: drift v = a τ_h with τ_h = V / g_eff (drag on a small horizontal velocity) and
//!   a = (2ω V cos φ eastward, −ω² r sin φ cos φ northward);
//! - dt/dh, dθ/dh, dφ/dh, dQ/dh follow; a smooth, non-stiff system of four states.
//!
//! The switch from the full equations happens once the canopy is open and the transient has
//! died away (see [`ready`]); its error against the full integration is measured in
//! `tests/suite/descent.rs` and `docs/performance.md`.

use crate::dynamics::entry::{EntryDynamics, EntryState, GAMMA, H, HEAT, LAT, LON, V};
use crate::integrate::events::locate_zero;
use crate::integrate::{
    AdaptiveSettings, DormandPrince54, IntegrationError, OdeSystem, Propagator, State, Stats,
};
use crate::physics::density::DensityModel;

/// Seconds after full inflation before the switch is considered (several drag time constants).
pub const SETTLE_S: f64 = 3.0;
/// Largest relative departure of the speed from the quasi-steady speed at the switch. What is
/// left of the transient decays within a drag time constant τ, so it moves the capsule by
/// about δV·τ: millimetres.
pub const SPEED_TOLERANCE: f64 = 1e-2;
/// Largest horizontal speed at the switch, m/s (it would carry the capsule ~ v·τ further).
pub const HORIZONTAL_SPEED_M_S: f64 = 0.05;

/// The descent state as a function of altitude: t, θ, φ, Q.
const N: usize = 4;

struct QuasiSteady<'a, 'b, D: DensityModel> {
    dyn_: &'a EntryDynamics<'b, D>,
    /// Altitude at the switch; the independent variable is s = h0 − h.
    h0: f64,
    /// Time (canopy fully open: the drag area is constant).
    t_ref: f64,
}

/// Quasi-steady descent speed and horizontal drift (east, north) at altitude `h`, latitude
/// `lat`, in m/s.
pub fn quasi_steady_velocity<D: DensityModel>(
    dyn_: &EntryDynamics<'_, D>,
    t: f64,
    h: f64,
    lat: f64,
) -> (f64, f64, f64) {
    let p = &dyn_.planet;
    let r = p.radius_m + h;
    let w = p.omega_rad_s;
    let (sf, cf) = lat.sin_cos();
    let g = p.mu_m3_s2 / (r * r) - w * w * r * cf * cf;
    let rho = dyn_.density.density(h);
    let cda = dyn_.aero.drag_area_m2(t);
    let vt = (2.0 * dyn_.mass_kg * g / (rho * cda)).sqrt();
    let dlnrho = (dyn_.density.density(h + 1.0) / dyn_.density.density(h - 1.0)).ln() / 2.0;
    let v = vt * (1.0 - vt * vt * dlnrho / (4.0 * g));
    let tau = v / g;
    let east = 2.0 * w * v * cf * tau;
    let north = -w * w * r * sf * cf * tau;
    (v, east, north)
}

impl<D: DensityModel> OdeSystem<N> for QuasiSteady<'_, '_, D> {
    fn rhs(&self, s: f64, y: &State<N>) -> State<N> {
        let h = self.h0 - s;
        let lat = y[2];
        let (v, ve, vn) = quasi_steady_velocity(self.dyn_, self.t_ref, h, lat);
        let r = self.dyn_.planet.radius_m + h;
        let rho = self.dyn_.density.density(h);
        let speed = (v * v + ve * ve + vn * vn).sqrt();
        // Radiation is nil at these speeds (every correlation's floor is ~9 km/s).
        let qdot = self.dyn_.convective_rate(rho, speed);
        State::<N>::from([1.0 / v, ve / (r * lat.cos() * v), vn / (r * v), qdot / v])
    }
}

/// Whether the full integration may hand over at `(t, y)`: canopy fully open for
/// [`SETTLE_S`], the speed within [`SPEED_TOLERANCE`] of the quasi-steady speed, and the
/// horizontal speed within [`HORIZONTAL_SPEED_M_S`] of the drift.
pub fn ready<D: DensityModel>(dyn_: &EntryDynamics<'_, D>, t: f64, y: &EntryState) -> bool {
    let Some(c) = &dyn_.aero.canopy else {
        return false;
    };
    if t < c.deploy_time_s + c.fill_time_s + SETTLE_S || y[H] <= 0.0 {
        return false;
    }
    let (v, ve, vn) = quasi_steady_velocity(dyn_, t, y[H], y[LAT]);
    let vq = (v * v + ve * ve + vn * vn).sqrt();
    ((y[V] - vq) / vq).abs() < SPEED_TOLERANCE
        && y[V] * y[GAMMA].cos().abs() < HORIZONTAL_SPEED_M_S + (ve * ve + vn * vn).sqrt()
}

/// The end of a descent: its time and state, how it ended, and the work it took.
pub struct Splash {
    pub time_s: f64,
    pub state: EntryState,
    /// True when the water was reached; false when the flight-time limit came first (the
    /// state is then the one at the limit, still in the air).
    pub landed: bool,
    pub stats: Stats,
}

/// Flies the quasi-steady descent from `(t, y)` to h = 0, or to the time `t_limit_s` if that
/// comes first (the flight-time limit holds under the mains as in the full integration).
/// `on_sample` receives (t, state) after each accepted step and at the times a time history
/// wants in between (the first is `wanted_s`; each call returns the next, infinite for none).
pub fn descend<D: DensityModel>(
    dyn_: &EntryDynamics<'_, D>,
    t: f64,
    y: &EntryState,
    rtol: f64,
    t_limit_s: f64,
    wanted_s: f64,
    mut on_sample: impl FnMut(f64, &EntryState) -> f64,
) -> Result<Splash, IntegrationError> {
    let h0 = y[H];
    let sys = QuasiSteady { dyn_, h0, t_ref: t };
    // t (s), θ, φ (rad), Q (J/m²)
    let atol = State::<N>::from([1e-2, 1e-9, 1e-9, 1.0]) * (rtol / 1e-7).min(1.0);
    let mut prop = DormandPrince54::new(
        AdaptiveSettings {
            rtol,
            h_max_s: 2_000.0, // metres of altitude per step
            ..AdaptiveSettings::default()
        },
        atol,
    );
    let mut z = State::<N>::from([t, y[LON], y[LAT], y[HEAT]]);
    let mut s = 0.0;
    if t >= t_limit_s {
        return Ok(Splash {
            time_s: t,
            state: *y,
            landed: false,
            stats: prop.stats(),
        });
    }
    let state_at = |s: f64, z: &State<N>| {
        let h = h0 - s;
        let (v, ve, vn) = quasi_steady_velocity(dyn_, t, h, z[2]);
        let horizontal = (ve * ve + vn * vn).sqrt();
        let mut e = *y;
        e[V] = (v * v + horizontal * horizontal).sqrt();
        e[GAMMA] = -(v.atan2(horizontal));
        e[crate::dynamics::entry::PSI] = vn.atan2(ve);
        e[H] = h;
        e[LON] = z[1];
        e[LAT] = z[2];
        e[HEAT] = z[3];
        e
    };
    let mut wanted = wanted_s;
    while s < h0 {
        let step = prop.step(&sys, s, &z, h0)?;
        // The samples wanted inside the step: the altitude where time reaches each.
        while wanted < step.y1[0].min(t_limit_s) {
            if wanted > step.y0[0] {
                let g = |x: f64| step.eval_component(x, 0) - wanted;
                let (g0, g1) = (step.y0[0] - wanted, step.y1[0] - wanted);
                let at = locate_zero(g, step.t0, step.t1(), g0, g1, 1e-6);
                let mut zw = step.eval(at);
                zw[0] = wanted;
                let next = on_sample(wanted, &state_at(at, &zw));
                if next <= wanted {
                    break;
                }
                wanted = next;
            } else {
                // A time before the step (none is asked for): nothing to interpolate.
                break;
            }
        }
        if step.y1[0] >= t_limit_s {
            // Time grows with the altitude fallen (dt/dh = 1/V > 0): the one crossing of the
            // limit, on the step's dense output.
            let g = |x: f64| step.eval_component(x, 0) - t_limit_s;
            let (g0, g1) = (step.y0[0] - t_limit_s, step.y1[0] - t_limit_s);
            let at = locate_zero(g, step.t0, step.t1(), g0, g1, 1e-6);
            let mut zl = step.eval(at);
            zl[0] = t_limit_s;
            let state = state_at(at, &zl);
            on_sample(t_limit_s, &state);
            return Ok(Splash {
                time_s: t_limit_s,
                state,
                landed: false,
                stats: prop.stats(),
            });
        }
        s = step.t1();
        z = step.y1;
        wanted = wanted.max(on_sample(z[0], &state_at(s, &z)));
    }
    Ok(Splash {
        time_s: z[0],
        state: state_at(h0, &z),
        landed: true,
        stats: prop.stats(),
    })
}
