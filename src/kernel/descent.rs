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
use crate::physics::trig::sin_cos;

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
pub(crate) fn quasi_steady_velocity<D: DensityModel>(
    dyn_: &EntryDynamics<'_, D>,
    t: f64,
    h: f64,
    lat: f64,
) -> (f64, f64, f64) {
    let (v, east, north, _) = quasi_steady(dyn_, t, h, sin_cos(lat));
    (v, east, north)
}

/// [`quasi_steady_velocity`] from the latitude's (sin, cos), with the density at `h`.
#[inline]
fn quasi_steady<D: DensityModel>(
    dyn_: &EntryDynamics<'_, D>,
    t: f64,
    h: f64,
    (sf, cf): (f64, f64),
) -> (f64, f64, f64, f64) {
    let p = &dyn_.planet;
    let r = p.radius_m + h;
    let w = p.omega_rad_s;
    let g = p.mu_m3_s2 / (r * r) - w * w * r * cf * cf;
    let (above, below) = (dyn_.density.density(h + 1.0), dyn_.density.density(h - 1.0));
    let dlnrho = ln_ratio(above, below) / 2.0;
    // ρ(h) as the geometric mean of its neighbours, one lookup fewer: exact where ln ρ is
    // linear over the 2 m, within ½ (d² ln ρ/dh²)·(1 m)² ≈ 1e-10 relative elsewhere, and
    // within a metre of a layer's kink off by at most half its slope jump times 1 m (< 1e-5).
    let rho = (above * below).sqrt();
    let cda = dyn_.aero.drag_area_m2(t);
    let vt = (2.0 * dyn_.mass_kg * g / (rho * cda)).sqrt();
    let v = vt * (1.0 - vt * vt * dlnrho / (4.0 * g));
    let tau = v / g;
    let east = 2.0 * w * v * cf * tau;
    let north = -w * w * r * sf * cf * tau;
    (v, east, north, rho)
}

/// ln(a / b) for positive a, b. Over the 2 m span above the ratio is within 1e-3 of 1, where
/// ln(a/b) = 2 artanh(x), x = (a − b)/(a + b), and four terms of the series are exact to
/// rounding (the first left out is below 1e-24 of the sum); that saves a libm `ln` per
/// right-hand side.
#[inline]
fn ln_ratio(a: f64, b: f64) -> f64 {
    let x = (a - b) / (a + b);
    if x.abs() < 1e-3 {
        let x2 = x * x;
        2.0 * x * (1.0 + x2 * (1.0 / 3.0 + x2 * (1.0 / 5.0 + x2 * (1.0 / 7.0))))
    } else {
        ((a - b) / b).ln_1p()
    }
}

impl<D: DensityModel> OdeSystem<N> for QuasiSteady<'_, '_, D> {
    fn rhs(&self, s: f64, y: &State<N>) -> State<N> {
        let h = self.h0 - s;
        let (sf, cf) = sin_cos(y[2]);
        let (v, ve, vn, rho) = quasi_steady(self.dyn_, self.t_ref, h, (sf, cf));
        let r = self.dyn_.planet.radius_m + h;
        let speed = (v * v + ve * ve + vn * vn).sqrt();
        // Radiation is nil at these speeds (every correlation's floor is ~9 km/s).
        let qdot = self.dyn_.convective_rate(rho, speed);
        State::<N>::from([1.0 / v, ve / (r * cf * v), vn / (r * v), qdot / v])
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
pub(crate) fn descend<D: DensityModel>(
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

#[cfg(test)]
mod tests {
    use super::ln_ratio;

    #[test]
    fn ln_ratio_is_ln_to_rounding() {
        // Near 1 (the series) and beyond its switch (libm), against ln_1p of the exact
        // difference (Sterbenz: a − b is exact for b/2 ≤ a ≤ 2b); ln(a/b) itself would
        // carry the quotient's rounding, 4e-13 relative at these ratios.
        for r in [
            1.0f64,
            1.0 + 1e-12,
            1.000_285,
            0.999_7,
            1.001_9,
            1.002_1,
            0.5,
            1.9,
        ] {
            let (a, b) = (2.5e-3 * r, 2.5e-3);
            let exact = ((a - b) / b).ln_1p();
            assert!(
                (ln_ratio(a, b) - exact).abs() <= 4.0 * f64::EPSILON * exact.abs().max(1e-300),
                "r = {r}: {} against {exact}",
                ln_ratio(a, b)
            );
        }
    }
}
