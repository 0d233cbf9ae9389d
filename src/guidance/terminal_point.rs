//! A terminal-point controller on a computed reference (the kind MSL's entry guidance is:
//! Mendeck and Carman's entry terminal point controller, whose final phase is Apollo's; Moseley,
//! "The Apollo Entry Guidance: A Review of the Mathematical Development and its Operational
//! Characteristics", TRW 69-FMT-791, 1969): a reference trajectory stored against velocity and
//! a closed-form range prediction from the deviations in drag and altitude rate. No trajectory
//! is predicted in flight; a cycle is a table lookup and a few products. Unlike Apollo's flown
//! program ([`super::apollo`]), its reference is not a fixed table but computed by the tool for
//! each vehicle, nominal entry and target.
//!
//! - **Reference** ([`TerminalPointReference::build`]): computed by the tool for a vehicle, a
//!   nominal entry and a target range. A planar flight over a spherical Earth (its rotation
//!   terms held at the entry's latitude and heading) in the onboard atmosphere, at the initial
//!   bank to the activation load and then at a constant
//!   bank σ_ref, chosen by bisection so that the range to drogue deploy (Mach 1), plus the
//!   drogue descent to the mains, equals the target's range. The influence (adjoint)
//!   equations λ̇ = −Aᵀλ are integrated backwards along it from the stopping condition
//!   V = V_f, giving at each velocity
//!   F1 = ∂R/∂D = λ_h / (∂D/∂h), F2 = ∂R/∂ṙ = λ_γ / (V cos γ), F3 = ∂R/∂(L/D) = ∫ λ_γ D/V dt.
//! - **Final phase** (Moseley's equations for Apollo's final phase):
//!   R_p = R_ref + F1 (D − D_ref) + F2 (ṙ − ṙ_ref),
//!   (L/D)_c = (L/D)_ref + K (R_togo − R_p) / F3 with Apollo's overcontrol gain K = 4, and
//!   |σ| = acos((L/D)_c / (L/D)), its sign from the lateral logic (the predictor-corrector's,
//!   with a corridor narrowing as V²).
//! - **Upcontrol and Kepler phase**, for a target beyond the longest direct reference: after
//!   the pull-out of the first dip, the flight-path angle is steered to the exit angle γ*
//!   whose vacuum (Kepler) arc, a conic in the inertial frame with the ground turning under
//!   it, plus the reference's range from the same speed reaches the target; below 0.2 g
//!   (Apollo's Q7) the command is held through the arc; when the load comes back, the final
//!   phase takes the second dip.
//! - **Load limiter**: in a descent with the load past half the limit (Apollo's G-limiter
//!   condition), the lift that slows the fall to the drag peak's sink rate ṙ* = 2 D_lim H / V
//!   (where the density's growth meets the speed's decay) by the time the load meets the
//!   limit, ṙ² − ṙ*² = 2 H a_up ln(D_lim / D) with a_up = (L/D)_v D − (g − V²/r), is flown
//!   when it is more than the command (the load comes first).
//!
//! The law sees the state, the sensed drag and the nominal vehicle and atmosphere, as on board.

use crate::dynamics::entry::{EntryState, Planet, GAMMA, H, LAT, LON, PSI, V};
use crate::kernel::control::{BankControl, Sensed};
use crate::kernel::{EntryInterface, EntryVehicle};
use crate::physics::constants::G0_M_S2;
use crate::physics::density::DensityModel;

use super::canopy::{predicted_miss_m, verdict, Correction};
use super::geo::central_angle;
use super::lateral::{
    lift_frame, load_limit_m_s2, next_cycle, steer_in_lift_frame, Corridor, Lateral,
};
use super::predictor_corrector::{GuidanceSettings, GuidanceStatus, Target};

/// Apollo's overcontrol gain K3 in (L/D)_c = (L/D)_ref + K (R_togo − R_p)/F3: the correction
/// asked for is four times what the linear prediction says closes the error, so that it is
/// closed early in the remaining flight (Moseley, final phase).
pub(crate) const OVERCONTROL_GAIN: f64 = 4.0;

/// Below this sensed load, g, a capsule past its pull-out is in its Kepler arc (Apollo's Q7,
/// 6 ft/s² = 0.19 g).
pub(crate) const KEPLER_G: f64 = 0.2;

/// The upcontrol phase brings γ to the wanted exit angle with this time constant, s.
const UPCONTROL_TAU_S: f64 = 20.0;

/// The steepest exit angle upcontrol asks for, rad (15°: a skip to thousands of km).
const MAX_EXIT_GAMMA: f64 = 0.26;

/// A planned skip's reference is flown this much above the bank at which the planar
/// reference starts to skip out, rad (0.5°): at the edge itself its range is unbounded.
const SKIP_MARGIN: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// The final phase's correction meets its target when the predicted range error,
/// R_togo − R_p, is within this, m (the case's status is judged at drogue deploy:
/// [`super::canopy::verdict`]).
const CONVERGED_M: f64 = 2_000.0;

/// Rows of the velocity table.
pub const REFERENCE_ROWS: usize = 256;

/// Integration step of the reference and its adjoint, s. The reference is flown by its own
/// fixed-step RK4, not `integrate::driver`: the adjoint equations run backwards over the same
/// uniform grid of stored states, and the stops (activation, Mach 1) are tests on a step.
const STEP_S: f64 = 0.25;

/// A reference flight longer than this has left, s.
const MAX_FLIGHT_S: f64 = 4_000.0;

/// One row of the reference table: the reference at a velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ReferenceRow {
    pub velocity_m_s: f64,
    pub time_s: f64,
    pub altitude_m: f64,
    /// Range to go from here to the end of the reference (the mains' deploy), m.
    pub range_to_go_m: f64,
    pub drag_m_s2: f64,
    pub altitude_rate_m_s: f64,
    /// ∂R/∂D, m per m/s² (negative: more drag, less range).
    pub f1_m_per_m_s2: f64,
    /// ∂R/∂ṙ, m per m/s.
    pub f2_m_per_m_s: f64,
    /// ∂R/∂(L/D), m: the range a unit of vertical L/D held from here on would add.
    pub f3_m: f64,
}

/// Why no reference could be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    #[error("the planar reference skips out even at full lift down: nothing lands")]
    NothingLands,
    #[error("the reference flight gave no finite state")]
    NotFinite,
}

/// The reference trajectory of one (vehicle, nominal entry, target range), with its
/// sensitivities, tabulated against velocity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TerminalPointReference {
    /// The reference's constant bank, rad, and its vertical L/D = (L/D) cos σ_ref.
    pub bank_rad: f64,
    pub lift_drag_ref: f64,
    /// The range the law is built for (entry interface to target), and the reference's own
    /// (they differ when the target is out of the direct references' reach), m.
    pub target_range_m: f64,
    pub reference_range_m: f64,
    /// The target is beyond the longest direct reference: the law plans a skip (upcontrol).
    pub skip: bool,
    /// Rows at evenly spaced velocities, ascending.
    pub rows: Vec<ReferenceRow>,
}

/// The planar equations of the reference: x = [h, V, γ, θ] (θ the range angle), vertical
/// lift-to-drag ratio `lod`, ballistic coefficient `beta`; the kernel's Eqs. 7–8 with the
/// Earth's rotation terms at the entry's latitude and heading, held (exact for an equatorial
/// entry, whose great circle keeps both). The Coriolis term alone is 16 % of gravity's on γ̇
/// at 11 km/s due east: a reference without it would be 500 km long at 3,000 km.
struct Planar<'a, D> {
    air: &'a D,
    mu: f64,
    re: f64,
    beta: f64,
    lod: f64,
    /// ω, and cos φ, sin φ, cos ψ, sin ψ at the entry.
    w: f64,
    cf: f64,
    sf: f64,
    cp: f64,
    sp: f64,
}

type X = [f64; 4];

impl<D: DensityModel> Planar<'_, D> {
    fn drag(&self, h: f64, v: f64) -> f64 {
        0.5 * self.air.density(h) * v * v / self.beta
    }

    /// ∂ρ/∂h by a central difference over ±5 m (the table's own resolution is coarser).
    fn drag_h(&self, h: f64, v: f64) -> f64 {
        let d = 5.0;
        (self.drag(h + d, v) - self.drag(h - d, v)) / (2.0 * d)
    }

    fn f(&self, x: &X) -> X {
        let [h, v, g_, _] = *x;
        let r = self.re + h;
        let g = self.mu / (r * r);
        let d = self.drag(h, v);
        let (s, c) = g_.sin_cos();
        let (cf, sf, sp) = (self.cf, self.sf, self.sp);
        let wwr = self.w * self.w * r;
        [
            v * s,
            -d - g * s + wwr * cf * (s * cf - c * sf * sp),
            (self.lod * d - (g - v * v / r) * c) / v
                + 2.0 * self.w * cf * self.cp
                + wwr / v * cf * (c * cf + s * sf * sp),
            v * c / r,
        ]
    }

    /// A = ∂f/∂x.
    fn jacobian(&self, x: &X) -> [X; 4] {
        let [h, v, g_, _] = *x;
        let r = self.re + h;
        let g = self.mu / (r * r);
        let g_h = -2.0 * g / r;
        let d = self.drag(h, v);
        let d_h = self.drag_h(h, v);
        let d_v = 2.0 * d / v;
        let (s, c) = g_.sin_cos();
        let (cf, sf, sp) = (self.cf, self.sf, self.sp);
        let ww = self.w * self.w;
        // The rotation terms' parts: ω² r cos φ · (a along V̇, b along γ̇ · V).
        let a = cf * (s * cf - c * sf * sp);
        let b = cf * (c * cf + s * sf * sp);
        let b_g = cf * (-s * cf + c * sf * sp);
        [
            [0.0, s, v * c, 0.0],
            [-d_h - g_h * s + ww * a, -d_v, -g * c + ww * r * b, 0.0],
            [
                self.lod * d_h / v - (g_h / v + v / (r * r)) * c + ww / v * b,
                self.lod * d / (v * v) + (g / (v * v) + 1.0 / r) * c - ww * r / (v * v) * b,
                (g / v - v / r) * s + ww * r / v * b_g,
                0.0,
            ],
            [-v * c / (r * r), c / r, -v * s / r, 0.0],
        ]
    }

    fn rk4(&self, x: &X, dt: f64) -> X {
        let add = |a: &X, k: &X, s: f64| {
            [
                a[0] + s * k[0],
                a[1] + s * k[1],
                a[2] + s * k[2],
                a[3] + s * k[3],
            ]
        };
        let k1 = self.f(x);
        let k2 = self.f(&add(x, &k1, 0.5 * dt));
        let k3 = self.f(&add(x, &k2, 0.5 * dt));
        let k4 = self.f(&add(x, &k3, dt));
        std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }
}

/// How a planar flight ended.
enum Flown {
    /// At the stop, with the samples (t, x) every step when kept.
    Stopped {
        x: X,
        samples: Vec<(f64, X)>,
    },
    Escaped,
}

/// The inputs of a reference, in SI units.
#[derive(Clone, Copy, Debug)]
pub struct ReferenceInputs<'a, D> {
    pub vehicle: &'a EntryVehicle,
    pub entry: &'a EntryInterface,
    pub initial_bank_rad: f64,
    pub target_range_m: f64,
    pub activation_g: f64,
    pub planet: Planet,
    pub air: &'a D,
}

impl<D: DensityModel> ReferenceInputs<'_, D> {
    fn planar(&self, lod: f64, extra_cd_area: f64) -> Planar<'_, D> {
        let v = self.vehicle;
        Planar {
            air: self.air,
            mu: self.planet.mu_m3_s2,
            re: self.planet.radius_m,
            beta: v.mass_kg / (v.c_d * v.reference_area_m2 + extra_cd_area),
            lod,
            w: self.planet.omega_rad_s,
            cf: self.entry.latitude_rad.cos(),
            sf: self.entry.latitude_rad.sin(),
            cp: self.entry.heading_rad.cos(),
            sp: self.entry.heading_rad.sin(),
        }
    }

    fn lift_drag(&self) -> f64 {
        (self.vehicle.c_l / self.vehicle.c_d).abs()
    }

    /// The planar flight from the entry interface: the initial bank to the activation load,
    /// then the vertical L/D `lod`, to drogue deploy (Mach 1).
    fn fly(&self, lod: f64, keep: bool) -> Result<Flown, ReferenceError> {
        let e = self.entry;
        let mut x: X = [e.altitude_m, e.velocity_m_s, e.gamma_rad, 0.0];
        let hold = self.planar(self.lift_drag() * self.initial_bank_rad.cos(), 0.0);
        let sys = self.planar(lod, 0.0);
        let load = (1.0 + self.lift_drag().powi(2)).sqrt();
        let activation = self.activation_g * G0_M_S2;
        let mut active = false;
        let mut samples = Vec::new();
        let mut t = 0.0;
        let top = e.altitude_m.max(1.0e5) + 1.0e4;
        loop {
            if keep && active {
                samples.push((t, x));
            }
            let aero = hold.drag(x[0], x[1]) * load;
            if active && aero < activation && x[2] > 0.0 {
                // Out of the sensible atmosphere again: a skip, not a direct reference.
                return Ok(Flown::Escaped);
            }
            active |= aero >= activation;
            let next = if active {
                sys.rk4(&x, STEP_S)
            } else {
                hold.rk4(&x, STEP_S)
            };
            if !next.iter().all(|v| v.is_finite()) {
                return Err(ReferenceError::NotFinite);
            }
            let (_, a) = self.air.density_and_sound_speed(next[0]);
            let deploy = self.vehicle.drogue.deploy_mach * a;
            let stop = next[1] <= deploy;
            if stop || next[0] <= 0.0 {
                // The stop by linear interpolation in V (or h) within the step.
                let (a0, a1) = if stop {
                    (x[1] - deploy, next[1] - deploy)
                } else {
                    (x[0], next[0])
                };
                let w = (a0 / (a0 - a1)).clamp(0.0, 1.0);
                let end: X = std::array::from_fn(|i| x[i] + w * (next[i] - x[i]));
                if keep {
                    samples.push((t + w * STEP_S, end));
                }
                return Ok(Flown::Stopped { x: end, samples });
            }
            x = next;
            t += STEP_S;
            if t > MAX_FLIGHT_S || x[0] > top {
                return Ok(Flown::Escaped);
            }
        }
    }

    /// The range past Mach 1: under the drogues, no lift, to the mains' deploy Mach, m.
    fn tail(&self, x: &X) -> f64 {
        let sys = self.planar(0.0, self.vehicle.drogue.cd_area_m2);
        let mut x = *x;
        let theta0 = x[3];
        let mut t = 0.0;
        while x[0] > 0.0 && t < 2_000.0 {
            let (_, a) = self.air.density_and_sound_speed(x[0]);
            if x[1] <= self.vehicle.main.deploy_mach * a {
                break;
            }
            x = sys.rk4(&x, STEP_S);
            t += STEP_S;
        }
        (x[3] - theta0) * self.planet.radius_m
    }

    /// Range to drogue deploy plus the tail at vertical L/D `lod`; None when it skips out.
    fn range(&self, lod: f64) -> Result<Option<f64>, ReferenceError> {
        Ok(match self.fly(lod, false)? {
            Flown::Stopped { x, .. } => Some(x[3] * self.planet.radius_m + self.tail(&x)),
            Flown::Escaped => None,
        })
    }
}

impl TerminalPointReference {
    /// Computes the reference for `inp` (see the module docs).
    pub fn build<D: DensityModel>(inp: &ReferenceInputs<'_, D>) -> Result<Self, ReferenceError> {
        use std::f64::consts::PI;
        let ld = inp.lift_drag();
        let lod = |sigma: f64| ld * sigma.cos();
        if inp.range(lod(PI))?.is_none() {
            return Err(ReferenceError::NothingLands);
        }
        // The smallest bank that does not skip out (bisection; 0 when lift up lands).
        let skip_edge = if inp.range(lod(0.0))?.is_some() {
            0.0
        } else {
            let (mut lo, mut hi) = (0.0, PI);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if inp.range(lod(mid))?.is_some() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            hi
        };
        let longest = if skip_edge > 0.0 {
            (skip_edge + SKIP_MARGIN).min(PI)
        } else {
            0.0
        };
        let want = inp.target_range_m;
        let range_at = |s: f64| -> Result<f64, ReferenceError> {
            // Past the edge a bank can still skip (ranges are not quite monotone there):
            // such a bank counts as longer than any target.
            Ok(inp.range(lod(s))?.unwrap_or(f64::INFINITY))
        };
        let r_long = range_at(longest)?;
        let r_short = range_at(PI)?;
        // A skip is planned past the longest range that does not skip: the edge's. Below it
        // the reference meets the target's range exactly.
        let r_edge = if skip_edge > 0.0 {
            range_at(skip_edge)?
        } else {
            r_long
        };
        let (sigma, skip) = if skip_edge > 0.0 && want > r_edge {
            (longest, true)
        } else if want <= r_short {
            (PI, false)
        } else if skip_edge == 0.0 && want >= r_long {
            (0.0, false)
        } else {
            // The range falls as the bank grows: bisection to 1e-9 rad.
            let (mut lo, mut hi) = (skip_edge, PI);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if range_at(mid)? > want {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            (0.5 * (lo + hi), false)
        };
        Self::along(inp, sigma, skip)
    }

    /// The reference flown at the constant bank `sigma`, with its sensitivities.
    fn along<D: DensityModel>(
        inp: &ReferenceInputs<'_, D>,
        sigma: f64,
        skip: bool,
    ) -> Result<Self, ReferenceError> {
        let ld = inp.lift_drag();
        let lod = ld * sigma.cos();
        let Flown::Stopped { x: end, samples } = inp.fly(lod, true)? else {
            return Err(ReferenceError::NothingLands);
        };
        let tail = inp.tail(&end);
        let re = inp.planet.radius_m;
        let sys = inp.planar(lod, 0.0);
        // Adjoint, backwards from V = V_f: dJ = δθ + θ̇ δt_f with δV + V̇ δt_f = 0.
        let fe = sys.f(&end);
        let mut lam: X = [0.0, -fe[3] / fe[1], 0.0, 1.0];
        let mut f3 = 0.0;
        let rhs = |x: &X, l: &X| -> (X, f64) {
            let a = sys.jacobian(x);
            // dλ/dt = −Aᵀλ; dF3/dt = −λ_γ D / V (F3 grows backwards).
            let dl = std::array::from_fn(|j| -(0..4).map(|i| a[i][j] * l[i]).sum::<f64>());
            (dl, -l[2] * sys.drag(x[0], x[1]) / x[1])
        };
        // Per sample (time, state, λ, F3), from the end back.
        let mut back: Vec<(f64, X, X, f64)> = Vec::with_capacity(samples.len());
        back.push((samples.last().map_or(0.0, |s| s.0), end, lam, f3));
        for w in samples.windows(2).rev() {
            let ((t0, x0), (t1, x1)) = (w[0], w[1]);
            let dt = t0 - t1; // negative
            let mid: X = std::array::from_fn(|i| 0.5 * (x0[i] + x1[i]));
            let add = |l: &X, k: &X, s: f64| -> X { std::array::from_fn(|i| l[i] + s * k[i]) };
            let (k1, q1) = rhs(&x1, &lam);
            let (k2, q2) = rhs(&mid, &add(&lam, &k1, 0.5 * dt));
            let (k3, q3) = rhs(&mid, &add(&lam, &k2, 0.5 * dt));
            let (k4, q4) = rhs(&x0, &add(&lam, &k3, dt));
            lam = std::array::from_fn(|i| {
                lam[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            f3 += dt / 6.0 * (q1 + 2.0 * q2 + 2.0 * q3 + q4);
            back.push((t0, x0, lam, f3));
            if !lam.iter().all(|v| v.is_finite()) {
                return Err(ReferenceError::NotFinite);
            }
        }
        back.reverse();
        // The table from the velocity peak on (V falls monotonically after it).
        let peak = back
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1[1].total_cmp(&b.1 .1[1]))
            .map_or(0, |(i, _)| i);
        let theta_end = end[3];
        let mut pts: Vec<ReferenceRow> = Vec::new();
        for (t, x, l, f3) in &back[peak..] {
            let (h, v, g) = (x[0], x[1], x[2]);
            if pts.last().is_some_and(|p| v >= p.velocity_m_s) {
                continue;
            }
            pts.push(ReferenceRow {
                velocity_m_s: v,
                time_s: *t,
                altitude_m: h,
                range_to_go_m: (theta_end - x[3]) * re + tail,
                drag_m_s2: sys.drag(h, v),
                altitude_rate_m_s: v * g.sin(),
                f1_m_per_m_s2: l[0] * re / sys.drag_h(h, v),
                f2_m_per_m_s: l[2] * re / (v * g.cos()),
                f3_m: f3 * re,
            });
        }
        if pts.len() < 2 {
            return Err(ReferenceError::NotFinite);
        }
        pts.reverse(); // ascending in V
        let (v0, v1) = (pts[0].velocity_m_s, pts[pts.len() - 1].velocity_m_s);
        let mut j = 0;
        let rows = (0..REFERENCE_ROWS)
            .map(|k| {
                let v = v0 + (v1 - v0) * k as f64 / (REFERENCE_ROWS - 1) as f64;
                while j + 2 < pts.len() && pts[j + 1].velocity_m_s < v {
                    j += 1;
                }
                lerp_row(&pts[j], &pts[j + 1], v)
            })
            .collect();
        Ok(Self {
            bank_rad: sigma,
            lift_drag_ref: lod,
            target_range_m: inp.target_range_m,
            reference_range_m: theta_end * re + tail,
            skip,
            rows,
        })
    }

    /// The reference at velocity `v` (held at the table's ends).
    pub fn at(&self, v: f64) -> ReferenceRow {
        let n = self.rows.len();
        let (v0, v1) = (self.rows[0].velocity_m_s, self.rows[n - 1].velocity_m_s);
        if v <= v0 {
            return self.rows[0];
        }
        if v >= v1 {
            return self.rows[n - 1];
        }
        let u = (v - v0) / (v1 - v0) * (n - 1) as f64;
        let i = (u as usize).min(n - 2);
        lerp_row(&self.rows[i], &self.rows[i + 1], v)
    }

    /// The top of the table: the reference's velocity peak, m/s.
    pub(crate) fn top_speed(&self) -> f64 {
        self.rows[self.rows.len() - 1].velocity_m_s
    }
}

fn lerp_row(a: &ReferenceRow, b: &ReferenceRow, v: f64) -> ReferenceRow {
    let w = ((v - a.velocity_m_s) / (b.velocity_m_s - a.velocity_m_s)).clamp(0.0, 1.0);
    let l = |p: f64, q: f64| p + w * (q - p);
    ReferenceRow {
        velocity_m_s: v,
        time_s: l(a.time_s, b.time_s),
        altitude_m: l(a.altitude_m, b.altitude_m),
        range_to_go_m: l(a.range_to_go_m, b.range_to_go_m),
        drag_m_s2: l(a.drag_m_s2, b.drag_m_s2),
        altitude_rate_m_s: l(a.altitude_rate_m_s, b.altitude_rate_m_s),
        f1_m_per_m_s2: l(a.f1_m_per_m_s2, b.f1_m_per_m_s2),
        f2_m_per_m_s: l(a.f2_m_per_m_s, b.f2_m_per_m_s),
        f3_m: l(a.f3_m, b.f3_m),
    }
}

/// The range angle of a vacuum arc leaving radius `r` at speed `v` and flight-path angle
/// `gamma` and coming back to the same radius: Φ = 2 atan(ν sin γ cos γ / (1 − ν cos² γ)),
/// ν = v² r / μ (a conic's symmetric arc); π past escape.
pub(crate) fn kepler_range_angle(v: f64, r: f64, gamma: f64, mu: f64) -> f64 {
    let nu = v * v * r / mu;
    let (s, c) = gamma.sin_cos();
    let phi = 2.0 * (nu * s * c).atan2(1.0 - nu * c * c);
    if phi < 0.0 {
        std::f64::consts::PI
    } else {
        phi
    }
}

/// The flight time of that arc, s, by Kepler's equation on its ellipse (infinite past escape).
pub(crate) fn kepler_arc_time(v: f64, r: f64, gamma: f64, mu: f64) -> f64 {
    use std::f64::consts::PI;
    let a = 1.0 / (2.0 / r - v * v / mu);
    if a.is_nan() || a <= 0.0 {
        return f64::INFINITY;
    }
    let h = r * v * gamma.cos();
    let p = h * h / mu;
    let e = (1.0 - p / a).max(0.0).sqrt();
    let mean_motion = (mu / a.powi(3)).sqrt();
    if e < 1e-12 {
        return kepler_range_angle(v, r, gamma, mu) / mean_motion;
    }
    // The exit's true anomaly f (climbing: 0 < f < π); the arc runs from f to 2π − f.
    let f = ((p / r - 1.0) / e).clamp(-1.0, 1.0).acos();
    let ecc = 2.0 * (((1.0 - e) / (1.0 + e)).sqrt() * (0.5 * f).tan()).atan();
    let m = ecc - e * ecc.sin();
    2.0 * (PI - m) / mean_motion
}

/// The phases of the law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Before the activation load: the initial bank is held.
    Hold,
    /// From activation to the velocity peak: the reference bank.
    Initial,
    /// Reference tracking.
    Final,
    /// A planned skip, after the pull-out: γ steered to the exit angle.
    Upcontrol,
    /// A skip's vacuum arc: the command is held.
    Kepler,
    /// Below the end speed: the reference's bank is flown, its sign from the lateral logic.
    Done,
}

/// The terminal-point law, flying one case on a shared reference.
pub struct TerminalPoint<'a, D: DensityModel> {
    pub settings: GuidanceSettings,
    pub target: Target,
    reference: &'a TerminalPointReference,
    vehicle: EntryVehicle,
    planet: Planet,
    air: &'a D,
    roll: f64,
    lateral: Lateral,
    command: f64,
    peak_speed: f64,
    /// A skip has been flown (one is planned at most).
    skipped: bool,
    /// R_togo − R_p of the last final-phase cycle, m.
    range_error_m: f64,
    last_run: f64,
    load_limit_m_s2: f64,
    pub phase: Phase,
    /// What the last cycle's correction found, and the miss predicted at drogue deploy (m).
    correction: Correction,
    check_m: Option<f64>,
}

impl<'a, D: DensityModel> TerminalPoint<'a, D> {
    /// The law for the nominal `vehicle` in the nominal atmosphere `air`, on `reference`,
    /// starting from the bank `initial_bank_rad`.
    pub fn new(
        settings: GuidanceSettings,
        target: Target,
        reference: &'a TerminalPointReference,
        mut vehicle: EntryVehicle,
        planet: Planet,
        air: &'a D,
        initial_bank_rad: f64,
    ) -> Self {
        let roll = lift_frame(&mut vehicle);
        let bank = super::geo::wrap_pi(initial_bank_rad - roll);
        Self {
            settings,
            target,
            reference,
            vehicle,
            planet,
            air,
            roll,
            lateral: Lateral::new(bank, Corridor::Quadratic),
            command: bank,
            peak_speed: 0.0,
            skipped: false,
            range_error_m: f64::INFINITY,
            last_run: f64::NEG_INFINITY,
            load_limit_m_s2: f64::INFINITY,
            phase: Phase::Hold,
            correction: Correction::None,
            check_m: None,
        }
    }

    /// The law with its load limiter holding `g_limit_g` times `g_limiter_fraction`.
    pub fn with_load_limit(mut self, g_limit_g: f64) -> Self {
        self.load_limit_m_s2 = load_limit_m_s2(&self.settings, g_limit_g);
        self
    }

    pub fn bank_reversals(&self) -> u32 {
        self.lateral.reversals
    }

    /// How the law ended (see [`GuidanceStatus`]).
    pub fn status(&self) -> GuidanceStatus {
        verdict(self.correction, self.check_m)
    }

    fn lift_drag(&self) -> f64 {
        self.vehicle.c_l / self.vehicle.c_d
    }

    /// g − V²/r: what lift must hold against in level flight, m/s².
    fn net_gravity(&self, y: &EntryState) -> f64 {
        let r = self.planet.radius_m + y[H];
        self.planet.mu_m3_s2 / (r * r) - y[V] * y[V] / r
    }

    /// The final phase's vertical L/D (Moseley): the reference's plus the overcontrolled
    /// correction of the predicted range error.
    fn final_phase(&mut self, y: &EntryState, drag: f64, range_to_go: f64) -> f64 {
        let r = self.reference.at(y[V]);
        let rdot = y[V] * y[GAMMA].sin();
        let predicted = r.range_to_go_m
            + r.f1_m_per_m_s2 * (drag - r.drag_m_s2)
            + r.f2_m_per_m_s * (rdot - r.altitude_rate_m_s);
        self.range_error_m = range_to_go - predicted;
        if r.f3_m <= 0.0 {
            return self.reference.lift_drag_ref;
        }
        self.reference.lift_drag_ref + OVERCONTROL_GAIN * self.range_error_m / r.f3_m
    }

    /// Upcontrol: the exit angle whose Kepler arc plus the reference's range from this
    /// speed reaches the target, and the vertical L/D that turns γ to it; None when no skip
    /// is needed any more (the direct range reaches). Above circular speed a skip would go
    /// round the Earth: the flight is held level (γ* = 0) until drag has brought the speed
    /// below it, as Apollo's constant-drag phase before its upcontrol.
    fn upcontrol(&self, y: &EntryState, drag: f64, range_to_go: f64) -> Option<f64> {
        let r = self.planet.radius_m + y[H];
        let mu = self.planet.mu_m3_s2;
        let direct = self.reference.at(y[V]).range_to_go_m;
        if direct >= range_to_go {
            return None;
        }
        // Drag keeps slowing the capsule on its way out: climbing at ṙ through air of scale
        // height H it loses about D H / ṙ more (Apollo's exit-velocity prediction plays this
        // part). The arc is flown at the exit speed, and so is the direct range after it.
        let scale = self.scale_height(y[H]);
        let w = self.planet.omega_rad_s;
        let (sp, cp) = y[PSI].sin_cos();
        let cf = y[LAT].cos();
        // The arc is a conic in the inertial frame: the Earth-relative speed plus the
        // ground's eastward ω r cos φ (at 7 km/s due east, 470 m/s: the arc twice as long),
        // and the ground turns under it for the arc's flight time.
        let inertial = |v: f64, g: f64| {
            let (sg, cg) = g.sin_cos();
            let east = v * cg * cp + w * r * cf;
            let north = v * cg * sp;
            let up = v * sg;
            let speed = (east * east + north * north + up * up).sqrt();
            (speed, (up / speed).asin(), north.atan2(east))
        };
        let reach = |g: f64| {
            let loss = drag * scale / (y[V] * g.sin()).max(1.0);
            let v_exit = (y[V] - loss).max(0.5 * y[V]);
            let (vi, gi, heading) = inertial(v_exit, g);
            let arc = kepler_range_angle(vi, r, gi, mu)
                - w * kepler_arc_time(vi, r, gi, mu) * cf * heading.cos();
            arc.max(0.0) * self.planet.radius_m + self.reference.at(v_exit).range_to_go_m
        };
        let (v_now, _, _) = inertial(y[V], y[GAMMA]);
        let want = if v_now * v_now * r >= mu {
            0.0
        } else if reach(MAX_EXIT_GAMMA) <= range_to_go {
            MAX_EXIT_GAMMA
        } else {
            // The arc grows with γ below circular speed (up to 45°).
            let (mut lo, mut hi) = (0.0, MAX_EXIT_GAMMA);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if reach(mid) < range_to_go {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let gamma_rate = (want - y[GAMMA]) / UPCONTROL_TAU_S;
        Some((y[V] * gamma_rate + self.net_gravity(y) * y[GAMMA].cos()) / drag.max(1e-3))
    }

    /// The onboard atmosphere's density scale height at `h`, m.
    fn scale_height(&self, h: f64) -> f64 {
        let (r0, r1) = (self.air.density(h - 50.0), self.air.density(h + 50.0));
        if r1 > 0.0 && r0 > r1 {
            100.0 / (r0 / r1).ln()
        } else {
            7_000.0
        }
    }

    /// The load limiter's vertical L/D: enough lift to stop the descent where the load meets
    /// the limit (see the module docs); None when the limiter has nothing to do.
    fn limit(&self, y: &EntryState, load: f64, drag: f64) -> Option<f64> {
        let rdot = y[V] * y[GAMMA].sin();
        if !self.load_limit_m_s2.is_finite() || rdot >= 0.0 || drag <= 0.0 {
            return None;
        }
        // Apollo's limiter looks at loads past half the limit: below, the fall it would arrest
        // is the slow descent of the final phase, not a dip heading for a peak.
        if load < 0.5 * self.load_limit_m_s2 {
            return None;
        }
        let share = self.load_limit_m_s2 / load;
        if share <= 1.0 {
            return Some(self.lift_drag());
        }
        let scale = self.scale_height(y[H]);
        // The drag peaks where the density's growth meets the speed's decay,
        // −ṙ/H = 2D/V: at the limit, at a sink rate of 2 D_lim H / V. The lift needed brings
        // ṙ there over the height left before the limit, H ln(D_lim / D).
        let peak_rate = 2.0 * drag * share * scale / y[V];
        if -rdot <= peak_rate {
            return None;
        }
        let a_up = (rdot * rdot - peak_rate * peak_rate) / (2.0 * scale * share.ln());
        Some((a_up + self.net_gravity(y)) / drag)
    }

    /// One cycle in the law's frame (0°: lift up).
    fn steer(&mut self, y: &EntryState, sensed: Sensed) -> f64 {
        let load = sensed.drag_m_s2.hypot(sensed.lift_m_s2);
        let drag = sensed.drag_m_s2;
        let ld = self.lift_drag();
        if ld.is_nan() || ld <= 1e-6 {
            // No lift to steer with (α 0° on an axisymmetric capsule): the bank is held.
            if load >= self.settings.activation_g * G0_M_S2 {
                self.correction = Correction::AtBound;
            }
            return self.command;
        }
        self.peak_speed = self.peak_speed.max(y[V]);
        let range_to_go = central_angle(
            y[LAT],
            y[LON],
            self.target.latitude_rad,
            self.target.longitude_rad,
        ) * self.planet.radius_m;
        let falling = self.peak_speed - y[V] > 1.0 || y[V] < self.reference.top_speed();
        self.phase = match self.phase {
            Phase::Hold if load >= self.settings.activation_g * G0_M_S2 => Phase::Initial,
            Phase::Initial if falling => Phase::Final,
            Phase::Final if self.reference.skip && !self.skipped && y[GAMMA] > 0.0 => {
                Phase::Upcontrol
            }
            Phase::Upcontrol if load < KEPLER_G * G0_M_S2 => {
                self.skipped = true;
                Phase::Kepler
            }
            Phase::Kepler if load > KEPLER_G * G0_M_S2 => Phase::Final,
            p => p,
        };
        if y[V] < self.settings.end_speed_m_s && self.phase != Phase::Hold {
            self.phase = Phase::Done;
        }
        let lod = match self.phase {
            Phase::Hold | Phase::Kepler => return self.command,
            Phase::Done => {
                // The sign still follows the crossrange.
                self.lateral.update(&self.settings, &self.target, y);
                // The reference's bank, which the predictions assumed for the rest of the
                // flight (holding the last command instead lands 1 to 3 km long).
                let m = (self.reference.lift_drag_ref / ld).clamp(-1.0, 1.0).acos();
                self.command = self.lateral.sign * m;
                return self.command;
            }
            Phase::Initial => self.reference.lift_drag_ref,
            Phase::Final => self.final_phase(y, drag, range_to_go),
            Phase::Upcontrol => match self.upcontrol(y, drag, range_to_go) {
                Some(l) => l,
                None => {
                    // The direct range reaches after all: no skip (this dip is the last).
                    self.skipped = true;
                    self.phase = Phase::Final;
                    self.final_phase(y, drag, range_to_go)
                }
            },
        };
        let lod = match self.limit(y, load, drag) {
            Some(l) if l > lod => l,
            _ => lod,
        };
        let c = lod / ld;
        self.correction = if !(-1.0..=1.0).contains(&c) {
            Correction::AtBound
        } else if self.range_error_m.abs() < CONVERGED_M {
            Correction::Met
        } else {
            Correction::Unmet
        };
        self.lateral.update(&self.settings, &self.target, y);
        // A non-finite command (a sensed drag of 0 in upcontrol, say) keeps the last one.
        if c.is_finite() {
            self.command = self.lateral.sign * c.clamp(-1.0, 1.0).acos();
        }
        self.command
    }
}

impl<D: DensityModel> BankControl for TerminalPoint<'_, D> {
    fn next_time(&self, t: f64) -> f64 {
        next_cycle(self.last_run, self.settings.cycle_s, t)
    }

    fn update(&mut self, t: f64, y: &EntryState, sensed: Sensed) -> f64 {
        self.last_run = t;
        steer_in_lift_frame(self.roll, sensed, |s| self.steer(y, s))
    }

    fn finish(&mut self, t: f64, y: &EntryState) {
        if self.correction != Correction::None {
            let (v, p) = (&self.vehicle, self.planet);
            self.check_m = predicted_miss_m(v, p, self.air, &self.target, t, y);
        }
    }
}

impl<'a, D: DensityModel> ReferenceInputs<'a, D> {
    /// The inputs of the reference for a case entering at `entry` (its nominal, undispersed
    /// state) with the onboard `vehicle` and the initial bank `initial_bank_rad`, to land on
    /// `target`: its range is the great-circle distance from the entry point.
    pub fn for_target(
        vehicle: &'a EntryVehicle,
        entry: &'a EntryInterface,
        initial_bank_rad: f64,
        target: &Target,
        settings: &GuidanceSettings,
        planet: Planet,
        air: &'a D,
    ) -> Self {
        let angle = central_angle(
            entry.latitude_rad,
            entry.longitude_rad,
            target.latitude_rad,
            target.longitude_rad,
        );
        Self {
            vehicle,
            entry,
            initial_bank_rad,
            target_range_m: angle * planet.radius_m,
            activation_g: settings.activation_g,
            planet,
            air,
        }
    }

    /// The reference of these inputs ([`TerminalPointReference::build`]).
    pub fn build(&self) -> Result<TerminalPointReference, ReferenceError> {
        TerminalPointReference::build(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::atmosphere::standard_table;
    use crate::physics::vehicle::builtin;

    fn vehicle() -> EntryVehicle {
        EntryVehicle::at_alpha(&builtin("truncated-sphere").unwrap(), (-20f64).to_radians())
    }

    /// The planar flight from `x` at the vertical L/D `lod` to the speed `stop`: its range, m.
    fn glide<D: DensityModel>(inp: &ReferenceInputs<'_, D>, x: X, lod: f64, stop: f64) -> f64 {
        let sys = inp.planar(lod, 0.0);
        let mut x = x;
        loop {
            let next = sys.rk4(&x, STEP_S);
            if next[1] <= stop {
                let w = (x[1] - stop) / (x[1] - next[1]);
                return (x[3] + w * (next[3] - x[3])) * inp.planet.radius_m;
            }
            x = next;
        }
    }

    /// The adjoint's F1, F2, F3 against central differences of the planar flight they are of
    /// (perturbed in altitude, flight-path angle and L/D at the reference's state at each
    /// velocity, flown at the reference's L/D to its end speed).
    #[test]
    fn sensitivities_agree_with_finite_differences_of_the_flown_model() {
        let v = vehicle();
        let entry = EntryInterface::default();
        let target = Target {
            latitude_rad: 0.0,
            longitude_rad: 3.0e6 / crate::physics::constants::EARTH_RADIUS_M,
        };
        let gs = GuidanceSettings::default();
        let inp = ReferenceInputs::for_target(
            &v,
            &entry,
            0.0,
            &target,
            &gs,
            Planet::earth(true),
            standard_table(),
        );
        let r = inp.build().unwrap();
        assert!(!r.skip);
        // The reference meets its range (bisection to 1e-9 rad of bank).
        assert!(
            (r.reference_range_m - 3.0e6).abs() < 1.0,
            "{}",
            r.reference_range_m
        );
        let stop = r.rows[0].velocity_m_s;
        let sys = inp.planar(r.lift_drag_ref, 0.0);
        // Below 10.5 km/s, and over the whole table.
        let (mut worst_low, mut worst) = ([0f64; 3], [0f64; 3]);
        // Over the velocity range, from 2 km/s to the top of the table.
        for k in 0..12 {
            let vel = 2_000.0 + (r.top_speed() - 2_100.0) * k as f64 / 11.0;
            let row = r.at(vel);
            let gamma = (row.altitude_rate_m_s / vel).asin();
            let x: X = [row.altitude_m, vel, gamma, 0.0];
            let range = |x: X, lod: f64| glide(&inp, x, lod, stop);
            let (dh, dg, dl) = (20.0, 1e-4, 2e-3);
            let up = |i: usize, d: f64| {
                let mut p = x;
                p[i] += d;
                p
            };
            let d_drag = sys.drag(x[0] + dh, vel) - sys.drag(x[0] - dh, vel);
            let f1 =
                (range(up(0, dh), r.lift_drag_ref) - range(up(0, -dh), r.lift_drag_ref)) / d_drag;
            let d_rdot = vel * ((gamma + dg).sin() - (gamma - dg).sin());
            let f2 =
                (range(up(2, dg), r.lift_drag_ref) - range(up(2, -dg), r.lift_drag_ref)) / d_rdot;
            let f3 = (range(x, r.lift_drag_ref + dl) - range(x, r.lift_drag_ref - dl)) / (2.0 * dl);
            for (i, (fd, adj)) in [
                (f1, row.f1_m_per_m_s2),
                (f2, row.f2_m_per_m_s),
                (f3, row.f3_m),
            ]
            .into_iter()
            .enumerate()
            {
                let rel = (adj - fd).abs() / fd.abs();
                println!(
                    "V {vel:.0}: F{} adjoint {adj:.1} difference {fd:.1} ({rel:.4})",
                    i + 1
                );
                worst[i] = worst[i].max(rel);
                if vel < 10_500.0 {
                    worst_low[i] = worst_low[i].max(rel);
                }
            }
        }
        // Measured: at most 0.04 %, 0.02 % and 0.13 % below 10.5 km/s; 1.3 %, 0.7 % and 1.0 %
        // at 10.9 km/s, next to the velocity peak, where the table's interpolated state
        // departs most from the reference flight's.
        for i in 0..3 {
            assert!(worst_low[i] < 0.005, "F{}: {}", i + 1, worst_low[i]);
            assert!(worst[i] < 0.03, "F{}: {}", i + 1, worst[i]);
        }
    }

    /// Φ and the arc's flight time against a two-body flight integrated from the same state
    /// back to its radius.
    #[test]
    fn the_kepler_arc_matches_a_two_body_flight() {
        let mu = crate::physics::constants::EARTH_MU_M3_S2;
        let r0 = 6.478e6;
        for (v, gamma_deg) in [(7_000.0, 3.0), (7_400.0, 8.0), (6_000.0, 20.0)] {
            let gamma = f64::to_radians(gamma_deg);
            // Polar coordinates: r, ṙ, θ, θ̇ (θ̇ r² conserved).
            let (mut r, mut rdot, mut theta) = (r0, v * gamma.sin(), 0.0);
            let mut elapsed = 0.0;
            let h = r0 * v * gamma.cos();
            let dt = 0.01;
            let f = |r: f64, rdot: f64| (rdot, h * h / r.powi(3) - mu / (r * r), h / (r * r));
            loop {
                let (a1, b1, c1) = f(r, rdot);
                let (a2, b2, c2) = f(r + 0.5 * dt * a1, rdot + 0.5 * dt * b1);
                let (a3, b3, c3) = f(r + 0.5 * dt * a2, rdot + 0.5 * dt * b2);
                let (a4, b4, c4) = f(r + dt * a3, rdot + dt * b3);
                let rn = r + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
                let tn = theta + dt / 6.0 * (c1 + 2.0 * c2 + 2.0 * c3 + c4);
                rdot += dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
                if rn < r0 && rdot < 0.0 {
                    let w = (r - r0) / (r - rn);
                    theta += w * (tn - theta);
                    elapsed += w * dt;
                    break;
                }
                (r, theta) = (rn, tn);
                elapsed += dt;
            }
            let phi = kepler_range_angle(v, r0, gamma, mu);
            assert!(
                (phi - theta).abs() < 1e-6,
                "{v} {gamma_deg}: {phi} vs {theta}"
            );
            // The flight time, to the step's resolution.
            let t = kepler_arc_time(v, r0, gamma, mu);
            assert!(
                (t - elapsed).abs() < 2.0 * dt,
                "{v} {gamma_deg}: {t} vs {elapsed} s"
            );
        }
    }
}
