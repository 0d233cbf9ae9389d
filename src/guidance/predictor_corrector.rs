//! The numerical predictor-corrector (FNPEG-style; see the module docs of [`super`]).
//!
//! - **Profile**: |σ|(e) = σ₀ + (σ_f − σ₀)·(e₀ − e)/(e₀ − e_f), linear in the specific energy
//!   e = V²/2 − μ/r from the present energy e₀ to the energy e_f at the end of guidance, and
//!   σ_f after it; σ₀ is the one unknown.
//! - **Predictor**: the 3-DOF equations over the rotating Earth (the kernel's dynamics) with
//!   the onboard models, fixed-step RK4, from the present state through any exo-atmospheric
//!   arc (a skip) to drogue deploy at Mach 1, then with the drogues' drag and no lift to
//!   Mach 0.5; the splashdown is taken there (what is left is a near-vertical descent under
//!   the mains of a few hundred metres of drift).
//! - **Corrector**: the secant method on σ₀ for zero range error (the predicted point's
//!   along-track distance past the target), warm-started from the last cycle, at most
//!   `max_predictions` predictions a cycle, σ₀ kept in [0, π]; a σ₀ held at a bound with the
//!   error still of one sign is reported as saturated.
//! - **Lateral logic**: σ's sign flips (a bank reversal) when the heading error to the target
//!   leaves a deadband that narrows linearly with speed.
//! - **Density estimator**: the ratio of sensed to predicted drag, low-pass filtered, scales
//!   the onboard atmosphere of the predictor.
//! - **Load limiter**: when the coming load peak (to the bottom of the present dip) predicted
//!   under the corrector's profile passes a share of the g limit, σ₀ is lowered (more lift
//!   up) until the predicted peak meets it, or to 0° when even full lift up cannot: the load
//!   has priority over the range.
//!
//! State knowledge is perfect (no navigation error); the vehicle model is the nominal one.

use crate::dynamics::entry::{EntryState, Planet, H, LAT, LON, V};
use crate::kernel::control::{Actuator, ActuatorLimits, BankControl, Sensed};
use crate::kernel::EntryVehicle;
use crate::physics::constants::G0_M_S2;
use crate::physics::density::DensityModel;
use crate::physics::heating::SUTTON_GRAVES_K_EARTH;

use super::canopy::{onboard_tail, predicted_miss_m, verdict, Correction};
use super::geo::{central_angle, wrap_pi};
use super::lateral::{
    lift_frame, load_limit_m_s2, next_cycle, steer_in_lift_frame, Corridor, Lateral,
};
use super::onboard::{
    Cart, Model, TailMemo, AIR_TOP_M, ALTITUDE_STEP_M, COAST_CLIMB_M, ENERGY_STEP, MAX_COAST_STEP_S,
};

/// The range error given to a prediction that leaves for good, rad: longer than any target.
const ESCAPED: f64 = 1.0;

/// In a later dip the predictor flies lift up from this share of the limiter's load: the
/// limiter acts on the predicted peak, so in flight it starts lifting while the load is still
/// well below the limit (at 3.7 g for an 8.55 g limit in a skip's re-entry, for one).
/// Without this the law plans skips whose re-entry it cannot fly within the limit.
const LATER_DIP_LIFT_UP: f64 = 0.7;

/// A corrector step below this, rad (3°), is taken on the remembered slope without a second
/// prediction, for at most `SLOPE_AGE` cycles after the slope was measured.
const TRACK_STEP: f64 = 0.05;
const SLOPE_AGE: u32 = 8;

/// The limiter needs no prediction of its own when a trial of the cycle this close to the
/// corrector's σ₀, rad, predicted a path ratio below this share of the limit.
const NEAR_TRIAL_RAD: f64 = 0.05;
const NEAR_TRIAL_PEAK: f64 = 0.85;

/// Above this speed a plan is made every `REPLAN_EVERY` cycles, below it every
/// `REPLAN_EVERY_SLOW`, and while a skip lies ahead every `REPLAN_EVERY_SKIP` (see `steer`).
/// Every 2nd cycle below 5 km/s: 15 % fewer instructions to 3,000 km with the footprint
/// unchanged (median 0.62 km either way on 300 dispersed cases; p95 1.04 against 1.06 km).
/// Every 2nd with a skip ahead (it was every cycle): 33 % fewer to 8,000 km, 400 dispersed
/// cases each to 8,000 and 11,000 km from 30° S on a 300° heading within sampling noise
/// (median 0.63 / 0.65 km against 0.61 / 0.67; 83 % against 80 % within 5 km at 11,000 km,
/// the edge of reach). Every 4th there breaks long skips (a first dip decides the skip).
const REPLAN_HOLD_SPEED_M_S: f64 = 5_000.0;
const REPLAN_EVERY: u32 = 4;
const REPLAN_EVERY_SLOW: u32 = 2;
const REPLAN_EVERY_SKIP: u32 = 2;

/// Predictions of a cycle whose peak loads are remembered for the limiter.
const TRIALS: usize = 8;

/// Where the capsule is to land.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    pub latitude_rad: f64,
    pub longitude_rad: f64,
}

/// The law's parameters. Defaults are those of the docs (`docs/guidance.md`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct GuidanceSettings {
    /// Guidance cycle, s.
    pub cycle_s: f64,
    /// Sensed aerodynamic acceleration at which guidance starts, g; before it the initial bank
    /// is held.
    pub activation_g: f64,
    /// Bank magnitude at the end of the profile, rad.
    pub final_bank_rad: f64,
    /// Speed at the end of the profile (e_f), m/s, and below which the last command is held
    /// (the range left is too short to steer).
    pub end_speed_m_s: f64,
    /// The predictor's longest step in the sensible atmosphere, s (its steps are sized by the
    /// energy they remove: [`super::onboard`]).
    pub predictor_step_s: f64,
    /// Predictions per cycle at most.
    pub max_predictions: u32,
    /// Crossrange deadband of the lateral logic at 11 km/s and at the end speed, rad of
    /// central angle (0.8° is 89 km, 0.005° 0.56 km).
    pub deadband_high_rad: f64,
    pub deadband_low_rad: f64,
    /// Weight of a new sensed-to-predicted drag ratio in the density estimate (0: off).
    pub estimator_gain: f64,
    /// The load limiter holds the sensed load below this share of the g limit (0: off).
    pub g_limiter_fraction: f64,
    /// The corrector's bank stays this far from full lift up and full lift down, rad: a
    /// reserve of sideways lift for the lateral logic (Apollo's 15°, L/DCMINR = LAD cos 15°).
    /// The load limiter may use the reserve (the load has priority).
    pub min_bank_rad: f64,
    /// Path limits beside the load, held the way the load limit is (infinite: none): the
    /// stagnation heat rate of the onboard Sutton–Graves model, W/m², and the dynamic
    /// pressure ½ρV², Pa.
    pub heat_rate_limit_w_m2: f64,
    pub dynamic_pressure_limit_pa: f64,
}

impl Default for GuidanceSettings {
    fn default() -> Self {
        Self {
            cycle_s: 1.0,
            activation_g: 0.05,
            final_bank_rad: 50f64.to_radians(),
            end_speed_m_s: 800.0,
            predictor_step_s: super::onboard::MAX_AIR_STEP_S,
            max_predictions: 4,
            deadband_high_rad: 0.8f64.to_radians(),
            deadband_low_rad: 0.005f64.to_radians(),
            estimator_gain: 0.1,
            g_limiter_fraction: 0.95,
            min_bank_rad: 15f64.to_radians(),
            heat_rate_limit_w_m2: f64::INFINITY,
            dynamic_pressure_limit_pa: f64::INFINITY,
        }
    }
}

named_enum! {
    /// A path limit of the limiter.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum PathLimit {
        Load = "load",
        HeatRate = "heat_rate",
        DynamicPressure = "dynamic_pressure",
    }
}

named_enum! {
    /// How the law ended, judged at the end of guidance (drogue deploy) by
    /// [`super::canopy::verdict`].
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum GuidanceStatus {
        /// Never activated (the air never got thick enough, or the case began below the
        /// drogue deploy speed), or not guided.
        Inactive = "inactive",
        /// The splashdown predicted on board at drogue deploy is within
        /// [`super::canopy::CONVERGED_M`] of the target.
        Converged = "converged",
        /// Not converged, with the command held at a bound of its authority at the last
        /// correction: full lift up still short, full lift down still long, no lift.
        Saturated = "saturated",
        /// Not converged, the last correction having no usable prediction (or, for Apollo's
        /// law, no reference).
        NoSolution = "no_solution",
        /// Not converged otherwise: the corrections did not keep up (too long a cycle, too
        /// few predictions, the load limiter overriding them), or the flight ended before
        /// drogue deploy so that no end-of-guidance check was made.
        NotConverged = "not_converged",
    }
}

/// What a prediction ends with: the splashdown, or leaving for good (a skip that does not
/// come back within the prediction's span).
enum Predicted {
    /// `coast`: the flight leaves the sensible atmosphere on its way (a skip lies ahead).
    Splash {
        lat: f64,
        lon: f64,
        t_s: f64,
        coast: bool,
    },
    Escaped,
}

/// The onboard atmosphere: the nominal one scaled by the density estimate.
struct Scaled<'a, D> {
    air: &'a D,
    gain: f64,
}

impl<D: DensityModel> DensityModel for Scaled<'_, D> {
    #[inline]
    fn density(&self, h: f64) -> f64 {
        self.gain * self.air.density(h)
    }
    #[inline]
    fn density_and_sound_speed(&self, h: f64) -> (f64, f64) {
        let (r, a) = self.air.density_and_sound_speed(h);
        (self.gain * r, a)
    }
}

/// The predictor-corrector law, with its onboard models.
pub struct PredictorCorrector<'a, D: DensityModel> {
    pub settings: GuidanceSettings,
    pub target: Target,
    vehicle: EntryVehicle,
    planet: Planet,
    air: &'a D,
    /// The bank actuator's limits, and its state at the present cycle (the slew a prediction
    /// starts from).
    limits: ActuatorLimits,
    bank_now: Actuator,
    /// The solution of the last cycle, rad.
    sigma0: f64,
    /// d(range error)/dσ₀ as last measured (NaN before one is), and the cycles since.
    slope: f64,
    slope_age: u32,
    lateral: Lateral,
    command: f64,
    density_gain: f64,
    /// The sensed L/D over the onboard vehicle's, filtered as the density estimate is.
    lift_gain: f64,
    /// The lateral reserve on the lift-up side was given up for the range.
    reserve_spent: bool,
    /// The last plan (a cycle that predicted): its σ₀ as flown, the energy it started from
    /// and ended at, whether the limiter set it, and the cycles since.
    plan_sigma0: f64,
    plan_energy: f64,
    plan_end_energy: f64,
    plan_limited: Option<PathLimit>,
    since_plan: u32,
    active_before: bool,
    active: bool,
    last_run: f64,
    /// The vehicle's bank minus the law's: π for a negative-lift trim, else 0.
    roll: f64,
    /// The load the limiter holds to, m/s² (infinite: no limiter).
    load_limit_m_s2: f64,
    /// The peak of the last prediction's path ratio (the largest of load, heat rate and dynamic
    /// pressure over their limits), and which of them it was.
    last_peak: f64,
    last_binding: PathLimit,
    /// Time the limiter held the command, per path limit, s.
    pub limited_s: [f64; 3],
    /// The (σ₀, predicted peak load) of this cycle's latest predictions.
    trials: [(f64, f64); TRIALS],
    /// Which limit bound in each of them.
    bindings: [(f64, PathLimit); TRIALS],
    trial: usize,
    /// The limiter's σ₀ of the last cycle (NaN: it did not act).
    limited_sigma0: f64,
    /// When the last prediction arrived under the canopies (NaN before one), s: the time to
    /// go the lateral logic advances the target by.
    arrival_s: f64,
    /// The last prediction leaves the sensible atmosphere on its way: a skip lies ahead.
    coast_ahead: bool,
    /// The last tail flown, for predictions arriving under the canopies as it did.
    tail_memo: TailMemo,
    /// What the last correction found, and the miss predicted at drogue deploy (m).
    correction: Correction,
    check_m: Option<f64>,
    pub predictions: u64,
    pub cycles: u64,
}

impl<'a, D: DensityModel> PredictorCorrector<'a, D> {
    /// A law for the nominal `vehicle` (the onboard model) over `planet` in the nominal
    /// atmosphere `air`, starting from the bank `initial_bank_rad`.
    ///
    /// A vehicle trimmed with negative lift (C_L < 0) is steered in the frame of its lift
    /// vector: the law's bank is the vehicle's plus 180°, so that 0° is lift up for it too.
    pub fn new(
        settings: GuidanceSettings,
        target: Target,
        mut vehicle: EntryVehicle,
        planet: Planet,
        air: &'a D,
        limits: ActuatorLimits,
        initial_bank_rad: f64,
    ) -> Self {
        let roll = lift_frame(&mut vehicle);
        let initial_bank_rad = wrap_pi(initial_bank_rad - roll);
        Self {
            roll,
            settings,
            target,
            vehicle,
            planet,
            air,
            limits,
            bank_now: Actuator::new(limits, initial_bank_rad),
            sigma0: initial_bank_rad.abs().clamp(0.0, std::f64::consts::PI),
            slope: f64::NAN,
            slope_age: 0,
            lateral: Lateral::new(initial_bank_rad, Corridor::Linear),
            command: initial_bank_rad,
            density_gain: 1.0,
            lift_gain: 1.0,
            reserve_spent: false,
            plan_sigma0: 0.0,
            plan_energy: 0.0,
            plan_end_energy: 0.0,
            plan_limited: None,
            since_plan: 0,
            active_before: false,
            active: false,
            last_run: f64::NEG_INFINITY,
            load_limit_m_s2: f64::INFINITY,
            last_peak: 0.0,
            last_binding: PathLimit::Load,
            limited_s: [0.0; 3],
            trials: [(f64::NAN, 0.0); TRIALS],
            bindings: [(f64::NAN, PathLimit::Load); TRIALS],
            trial: 0,
            limited_sigma0: f64::NAN,
            arrival_s: f64::NAN,
            coast_ahead: false,
            tail_memo: TailMemo::default(),
            correction: Correction::None,
            check_m: None,
            predictions: 0,
            cycles: 0,
        }
    }

    /// The law with its load limiter holding `g_limit_g` (the campaign's g limit) times
    /// `g_limiter_fraction`.
    pub fn with_load_limit(mut self, g_limit_g: f64) -> Self {
        self.load_limit_m_s2 = load_limit_m_s2(&self.settings, g_limit_g);
        self
    }

    /// The splashdown predicted from `(t, y)` under the profile starting at `sigma0`, flown
    /// by the onboard model ([`super::onboard`]): the profile's bank through the actuator to
    /// drogue deploy (the Mach 1 crossing located in its step), then the canopies.
    fn predict(&mut self, t: f64, y: &EntryState, sigma0: f64) -> Option<Predicted> {
        self.predictions += 1;
        let s = &self.settings;
        let air = Scaled {
            air: self.air,
            gain: self.density_gain,
        };
        let v = &self.vehicle;
        let (cd, cl) = (
            v.c_d * v.reference_area_m2,
            v.c_l * v.reference_area_m2 * self.lift_gain,
        );
        let planet = self.planet;
        let (mu, re) = (planet.mu_m3_s2, planet.radius_m);
        let energy = |c: &Cart, speed: f64| 0.5 * speed * speed - mu / c.radius();
        let mut c = Cart::from_state(y, &planet);
        let e0 = energy(&c, y[V]);
        let r_f = re + 20_000.0;
        let e_f = 0.5 * s.end_speed_m_s * s.end_speed_m_s - mu / r_f;
        let span = (e0 - e_f).max(1.0);
        let mut t = t;
        let t_end = t + 5_000.0;
        // The bank follows the profile through the actuator, from the slew it is in now.
        let mut bank = self.bank_now;
        let coast = s.activation_g * G0_M_S2;
        let lift_drag = (cd * cd + cl * cl).sqrt() / v.mass_kg;
        self.last_peak = 0.0;
        // The limiter's window: the present dip, to its bottom. A later dip (the re-entry
        // after a skip) flies a bank the later cycles choose, not this profile's, so its
        // predicted load says little: it is limited when it comes.
        let mut in_window = true;
        // Whether the flight has been in the sensible atmosphere, and leaves it after that.
        let (mut entered, mut coast_ahead) = (false, false);
        let mut model = Model {
            planet,
            air: &air,
            mass_kg: v.mass_kg,
            cd_area_m2: cd,
            cl_area_m2: cl,
            canopy: None,
            cos_bank: 1.0,
            sin_bank: 0.0,
        };
        // The gap to Mach 1, and the density, from one lookup.
        let mach_gap = |c: &Cart| {
            let (rho, a) = air.density_and_sound_speed(c.radius() - re);
            (c.speed() - v.drogue.deploy_mach * a, rho)
        };
        // Hypersonic flight under the profile, to Mach 1 (the gap to it and the density
        // carried from the end of one step to the start of the next).
        let (mut gap, mut rho_here) = mach_gap(&c);
        loop {
            let speed = c.speed();
            let h = c.radius() - re;
            let e = energy(&c, speed);
            // Below the end speed the flight computer commands σ_f: so does the prediction.
            let frac = if speed < s.end_speed_m_s {
                1.0
            } else {
                ((e0 - e) / span).clamp(0.0, 1.0)
            };
            let rho = rho_here;
            let aero = 0.5 * rho * speed * speed * lift_drag;
            let (ratio, which) = self.path_ratio(aero, rho, speed);
            let falling = c.radial_speed() < 0.0;
            let mut mag = sigma0 + (s.final_bank_rad - sigma0) * frac;
            if in_window {
                if ratio > self.last_peak {
                    (self.last_peak, self.last_binding) = (ratio, which);
                }
                in_window = falling;
            } else if falling && ratio > LATER_DIP_LIFT_UP {
                // A later dip (after a skip) heading for the limit: the limiter will fly it
                // lift up, and the range this prediction promises must allow for that.
                mag = 0.0;
            }
            bank.command_rad = self.lateral.sign * mag;
            if aero >= coast {
                entered = true;
            } else if entered {
                coast_ahead = true;
            }
            // The step: 1/20 of the energy to shed at the present drag power (D V), within
            // the bounds of the air and of the vacuum.
            let drag = 0.5 * rho * speed * speed * cd / v.mass_kg;
            let dt = if aero < coast {
                coast_step_s(&c, h)
            } else {
                air_step_s(&c, span, drag * speed, s.predictor_step_s)
            };
            let sigma = if aero < coast {
                // Out of the sensible atmosphere (a skip's arc, or before entry) the flight
                // is near Keplerian and the bank has time to settle.
                bank.bank_rad = bank.command_rad;
                bank.rate_rad_s = 0.0;
                bank.command_rad
            } else {
                mean_bank(&mut bank, dt, self.limits.tick_s)
            };
            (model.sin_bank, model.cos_bank) = crate::physics::trig::sin_cos(sigma);
            let g0 = gap;
            let next = model.step_in(t, &c, dt, rho);
            if !next.is_finite() {
                return None;
            }
            let (g1, rho1) = mach_gap(&next);
            if g1 <= 0.0 && g0 > 0.0 {
                // Mach 1 within the step: flown to the crossing.
                let f = (g0 / (g0 - g1)).clamp(0.0, 1.0);
                c = model.step_in(t, &c, f * dt, rho);
                t += f * dt;
                break;
            }
            c = next;
            t += dt;
            (gap, rho_here) = (g1, rho1);
            let h = c.radius() - re;
            if t >= t_end || h > 1.0e6 {
                return Some(Predicted::Escaped);
            }
            if h <= 0.0 || g1 <= 0.0 {
                break;
            }
        }
        // Under the canopies: the flight computer's one model of them.
        let tail = onboard_tail(v, planet, &air);
        let gain = self.density_gain;
        self.tail_memo
            .splash(&tail, t, &c, gain)
            .map(|(lat, lon, t_s)| Predicted::Splash {
                lat,
                lon,
                t_s,
                coast: coast_ahead,
            })
    }

    /// Range error of a prediction, as a central angle (positive: long; leaving for good
    /// counts as [`ESCAPED`] long).
    fn range_error(&self, y: &EntryState, p: &Predicted) -> f64 {
        let Predicted::Splash { lat, lon, .. } = *p else {
            return ESCAPED;
        };
        let (tl, tn) = (self.target.latitude_rad, self.target.longitude_rad);
        // Range flown against range to go, both from here (FNPEG's range error): blind to
        // the crossrange, which the lateral logic takes care of.
        central_angle(y[LAT], y[LON], lat, lon) - central_angle(y[LAT], y[LON], tl, tn)
    }

    /// The corrector: σ₀ for zero range error, from the last solution, within `budget`
    /// predictions. The range falls as σ₀ grows (less lift up). The first trial is a secant
    /// step with the slope of the last cycle (the error changes little from one cycle to the
    /// next, so one or two predictions usually do), further ones secant steps through the
    /// last two trials until the root is bracketed, then the Illinois (modified regula falsi)
    /// method inside the bracket. Steps are at most `STEP` before a bracket.
    fn correct(&mut self, t: f64, y: &EntryState, budget: u32) {
        use std::f64::consts::PI;
        // 1e-5 rad of range is 64 m: well inside the splashdown accuracy wanted.
        const TOL: f64 = 1e-5;
        const STEP: f64 = 0.15;
        let left = std::cell::Cell::new(budget);
        let eval = |law: &mut Self, x: f64| -> Option<f64> {
            left.set(left.get().saturating_sub(1));
            let p = law.predict(t, y, x);
            law.remember(x);
            if let Some(Predicted::Splash { t_s, coast, .. }) = p {
                law.arrival_s = t_s;
                law.coast_ahead = coast;
            }
            Some(law.range_error(y, &p?))
        };
        // The lateral reserve: the bank never comes closer to lift up or down than this, so
        // that a reversal always has sideways lift to work with.
        // The range comes first: a target that even the reserve's bank cannot reach spends it
        // (for the rest of the flight) on the lift-up side.
        let reserve = self.settings.min_bank_rad;
        let mut lo = if self.reserve_spent { 0.0 } else { reserve };
        let hi = PI - reserve;
        let x0 = self.sigma0.clamp(lo, hi);
        let Some(f0) = eval(self, x0) else {
            self.correction = Correction::NoAnswer;
            return;
        };
        if f0.abs() < TOL {
            self.correction = Correction::Met;
            return;
        }
        let usable = |slope: f64| slope.is_finite() && slope < 0.0;
        // Tracking: a small correction with a slope measured lately is taken without a
        // second prediction (the next cycle's prediction checks it), as flight codes run one
        // corrector step a cycle. Every SLOPE_AGE cycles the slope is measured afresh.
        if usable(self.slope) && f0.abs() < ESCAPED && self.slope_age < SLOPE_AGE {
            let dx = -f0 / self.slope;
            if dx.abs() < TRACK_STEP {
                self.slope_age += 1;
                let x = (x0 + dx).clamp(lo, hi);
                self.correction = if x == x0 {
                    Correction::AtBound
                } else {
                    Correction::Met
                };
                self.sigma0 = x;
                return;
            }
        }
        // Long wants more bank, short less.
        let dir = if f0 > 0.0 { 1.0 } else { -1.0 };
        let (mut a, mut fa) = (x0, f0);
        let (mut b, mut fb);
        let mut slope = self.slope;
        loop {
            let dx = if usable(slope) && f0.abs() < ESCAPED {
                (-fa / slope).clamp(-STEP, STEP)
            } else {
                dir * STEP
            };
            // Never back toward the other side of the last trial before a bracket.
            let dx = if dx * dir <= 0.0 { dir * STEP } else { dx };
            b = (a + dx).clamp(lo, hi);
            if b == a && a == lo && lo > 0.0 && dir < 0.0 {
                self.reserve_spent = true;
                lo = 0.0;
                b = (a + dx).clamp(lo, hi);
            }
            if b == a {
                // At a bound with the error still of one sign.
                self.sigma0 = a;
                self.correction = Correction::AtBound;
                return;
            }
            if left.get() == 0 {
                self.sigma0 = a;
                self.correction = Correction::Unmet;
                return;
            }
            let Some(f) = eval(self, b) else {
                self.sigma0 = a;
                self.correction = Correction::NoAnswer;
                return;
            };
            fb = f;
            if fa.abs() < ESCAPED && fb.abs() < ESCAPED {
                slope = (fb - fa) / (b - a);
                if usable(slope) {
                    self.slope = slope;
                    self.slope_age = 0;
                }
            }
            if fb.abs() < TOL {
                self.sigma0 = b;
                self.correction = Correction::Met;
                return;
            }
            if fb.signum() != fa.signum() {
                break;
            }
            (a, fa) = (b, fb);
        }
        // Illinois iterations in [a, b].
        let mut side = 0;
        while left.get() > 0 {
            let c = if fa.abs() >= ESCAPED || fb.abs() >= ESCAPED {
                0.5 * (a + b)
            } else {
                b - fb * (b - a) / (fb - fa)
            };
            let Some(fc) = eval(self, c) else {
                break;
            };
            if fc.abs() < TOL {
                (b, fb) = (c, fc);
                break;
            }
            if fc.signum() == fb.signum() {
                (b, fb) = (c, fc);
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            } else {
                (a, fa) = (b, fb);
                (b, fb) = (c, fc);
                side = -1;
            }
        }
        self.sigma0 = if fa.abs() < fb.abs() { a } else { b };
        self.correction = if fa.abs().min(fb.abs()) < TOL {
            Correction::Met
        } else {
            Correction::Unmet
        };
    }

    /// Keeps the peak load of the prediction just made at σ₀ = `x`.
    fn remember(&mut self, x: f64) {
        self.trials[self.trial % TRIALS] = (x, self.last_peak);
        self.bindings[self.trial % TRIALS] = (x, self.last_binding);
        self.trial += 1;
    }

    /// The predicted peak load at σ₀ = `x`, from this cycle's predictions or a new one.
    fn peak_at(&mut self, t: f64, y: &EntryState, x: f64) -> Option<f64> {
        if let Some(&(_, peak)) = self.trials.iter().find(|(s, _)| *s == x) {
            return Some(peak);
        }
        let p = self.predict(t, y, x);
        self.remember(x);
        p.map(|_| self.last_peak)
    }

    /// The path ratio at a point of a prediction with aerodynamic load `aero` (m/s²) in air
    /// of density `rho` at speed `v`: the largest of load, heat rate and dynamic pressure over
    /// their limits (0 for a limit that is infinite), and which one it is.
    #[inline]
    fn path_ratio(&self, aero: f64, rho: f64, v: f64) -> (f64, PathLimit) {
        let s = &self.settings;
        let mut best = (aero / self.load_limit_m_s2, PathLimit::Load);
        if s.heat_rate_limit_w_m2.is_finite() {
            let qdot =
                SUTTON_GRAVES_K_EARTH * (rho / self.vehicle.nose_radius_m).sqrt() * v * v * v;
            let r = qdot / s.heat_rate_limit_w_m2;
            if r > best.0 {
                best = (r, PathLimit::HeatRate);
            }
        }
        if s.dynamic_pressure_limit_pa.is_finite() {
            let r = 0.5 * rho * v * v / s.dynamic_pressure_limit_pa;
            if r > best.0 {
                best = (r, PathLimit::DynamicPressure);
            }
        }
        best
    }

    /// Whether any path limit is set.
    fn limited(&self) -> bool {
        self.load_limit_m_s2.is_finite()
            || self.settings.heat_rate_limit_w_m2.is_finite()
            || self.settings.dynamic_pressure_limit_pa.is_finite()
    }

    /// The path limiter: σ₀ lowered from the corrector's `sigma0` until the predicted peak of
    /// the path ratio (load, heat rate and dynamic pressure over their limits, the largest)
    /// meets 1 (regula falsi, Illinois, between full lift up and `sigma0`, from the last
    /// cycle's answer), within `budget` predictions: Lu's unified method enforces its path
    /// constraints the same way, on the predicted trajectory. Returns σ₀ and, when it was
    /// lowered, the limit that bound.
    fn limit_path(
        &mut self,
        t: f64,
        y: &EntryState,
        sigma0: f64,
        budget: u32,
    ) -> (f64, Option<PathLimit>) {
        if !self.limited() {
            return (sigma0, None);
        }
        // A trial of this cycle within 3° of σ₀ that predicted well below the limit says
        // enough: the peak moves by less than that between them (and a prediction is the
        // cost of a cycle).
        let near = self.trials.iter().any(|&(x, peak)| {
            x != sigma0 && (x - sigma0).abs() <= NEAR_TRIAL_RAD && peak < NEAR_TRIAL_PEAK
        });
        let known = self.trials.iter().any(|&(x, _)| x == sigma0);
        if near && !known {
            self.limited_sigma0 = f64::NAN;
            return (sigma0, None);
        }
        let Some(peak) = self.peak_at(t, y, sigma0) else {
            return (sigma0, None);
        };
        let binding = self.last_binding_at(sigma0);
        let f_hi = peak - 1.0;
        if f_hi <= 0.0 {
            self.limited_sigma0 = f64::NAN;
            return (sigma0, None);
        }
        // 0.5 % of the limit: the peak's own error (2 s predictor steps) is larger.
        let tol = 5e-3;
        let (mut hi, mut fh) = (sigma0, f_hi);
        let warm = self.limited_sigma0;
        let first = if warm.is_finite() && warm < sigma0 {
            warm
        } else {
            0.0
        };
        let Some(p) = self.peak_at(t, y, first) else {
            return (0.0, binding);
        };
        let (mut lo, mut fl) = (first, p - 1.0);
        if fl > 0.0 {
            if first == 0.0 {
                // Full lift up and still over: the physics does not allow the limit.
                self.limited_sigma0 = 0.0;
                return (0.0, binding);
            }
            (hi, fh) = (lo, fl);
            match self.peak_at(t, y, 0.0) {
                Some(p) if p > 1.0 => {
                    self.limited_sigma0 = 0.0;
                    return (0.0, binding);
                }
                Some(p) => (lo, fl) = (0.0, p - 1.0),
                None => return (0.0, binding),
            }
        }
        let mut side = 0;
        for _ in 0..budget {
            if fl.abs() < tol {
                break;
            }
            let x = hi - fh * (hi - lo) / (fh - fl);
            let Some(p) = self.peak_at(t, y, x) else {
                break;
            };
            let f = p - 1.0;
            if f > 0.0 {
                (hi, fh) = (x, f);
                if side == 1 {
                    fl *= 0.5;
                }
                side = 1;
            } else {
                (lo, fl) = (x, f);
                if side == -1 {
                    fh *= 0.5;
                }
                side = -1;
            }
        }
        // The side that keeps the path below its limits.
        self.limited_sigma0 = lo;
        (lo, binding)
    }

    /// The limit that bound in this cycle's prediction at σ₀ = `x`.
    fn last_binding_at(&self, x: f64) -> Option<PathLimit> {
        self.bindings.iter().find(|(s, _)| *s == x).map(|&(_, b)| b)
    }

    /// Bank reversals commanded so far.
    pub fn bank_reversals(&self) -> u32 {
        self.lateral.reversals
    }

    /// How the law ended (see [`GuidanceStatus`]).
    pub fn status(&self) -> GuidanceStatus {
        verdict(self.correction, self.check_m)
    }

    /// The lateral logic: on the instantaneous crossrange, or, with a skip ahead, on the
    /// target where it will be at arrival (the Earth turns under the vacuum arc, which keeps
    /// its inertial plane: a crossrange the instantaneous one does not see coming), the time
    /// to go from the last prediction, or before one the range to go at the present speed.
    fn update_lateral(&mut self, t: f64, y: &EntryState) {
        if !self.coast_ahead {
            self.lateral.update(&self.settings, &self.target, y);
            return;
        }
        let t_go = if self.arrival_s.is_finite() {
            self.arrival_s - t
        } else {
            let d = central_angle(
                y[LAT],
                y[LON],
                self.target.latitude_rad,
                self.target.longitude_rad,
            );
            d * self.planet.radius_m / y[V].max(1.0)
        };
        self.lateral
            .update_predicted(&self.settings, &self.target, y, &self.planet, t_go);
    }
}

impl<D: DensityModel> BankControl for PredictorCorrector<'_, D> {
    fn next_time(&self, t: f64) -> f64 {
        next_cycle(self.last_run, self.settings.cycle_s, t)
    }

    fn update(&mut self, t: f64, y: &EntryState, sensed: Sensed) -> f64 {
        steer_in_lift_frame(self.roll, sensed, |s| self.steer(t, y, s))
    }

    fn finish(&mut self, t: f64, y: &EntryState) {
        if self.correction == Correction::None {
            return;
        }
        let air = Scaled {
            air: self.air,
            gain: self.density_gain,
        };
        self.check_m = predicted_miss_m(&self.vehicle, self.planet, &air, &self.target, t, y);
    }
}

impl<D: DensityModel> PredictorCorrector<'_, D> {
    /// One cycle of the law, in its own frame (0°: lift up): the bank command.
    fn steer(&mut self, t: f64, y: &EntryState, sensed: Sensed) -> f64 {
        self.last_run = t;
        self.cycles += 1;
        let aero = sensed.drag_m_s2.hypot(sensed.lift_m_s2);
        if aero < self.settings.activation_g * G0_M_S2 {
            // Before the atmosphere, or out of it on a skip (Apollo's Kepler phase): lift
            // cannot steer there, so the command is held and nothing is predicted.
            return self.command;
        }
        if y[V] < self.settings.end_speed_m_s {
            // The profile's end, as the predictions assumed it; the sign still follows the
            // crossrange.
            if self.active {
                self.update_lateral(t, y);
                self.command = self.lateral.sign * self.settings.final_bank_rad;
            }
            return self.command;
        }
        // The density estimate: sensed against predicted drag, filtered.
        let rho = self.air.density(y[H]);
        let v = &self.vehicle;
        let predicted = 0.5 * rho * y[V] * y[V] * v.c_d * v.reference_area_m2 / v.mass_kg;
        if predicted > 0.0 && sensed.drag_m_s2 > 0.0 {
            let ratio = sensed.drag_m_s2 / predicted;
            let k = if self.active {
                self.settings.estimator_gain
            } else {
                1.0
            };
            self.density_gain += k * (ratio - self.density_gain);
            // The lift estimate: the sensed L/D against the onboard vehicle's. With the drag
            // matched through the density estimate, the predictor's lift is then the sensed
            // lift (a C_L error is not a density error: the drag cannot see it).
            let nominal = v.c_l / v.c_d;
            if nominal > 0.0 {
                let ratio = sensed.lift_m_s2.abs() / sensed.drag_m_s2 / nominal;
                self.lift_gain += k * (ratio - self.lift_gain);
            }
        }
        // The first correction starts from a guess and may need a long way: a larger budget.
        let budget = if self.active {
            self.settings.max_predictions
        } else {
            4 * self.settings.max_predictions
        };
        self.active = true;
        self.bank_now = Actuator {
            limits: self.limits,
            bank_rad: sensed.bank_rad,
            rate_rad_s: sensed.bank_rate_rad_s,
            command_rad: self.command,
        };
        // The sign first, so that the predictions fly the reversal it may start.
        let was_active = self.active_before;
        self.active_before = true;
        let sign = self.lateral.sign;
        self.update_lateral(t, y);
        // Between re-plans the last plan's profile is flown as planned (its σ at the present
        // energy): the range error changes little from one cycle to the next, least when
        // fast and far from the end; every other cycle at most while a skip lies ahead (its
        // first dip decides the skip). Never while a reversal starts or the limiter holds
        // the command.
        let e = 0.5 * y[V] * y[V] - self.planet.mu_m3_s2 / (self.planet.radius_m + y[H]);
        let every = if self.coast_ahead {
            REPLAN_EVERY_SKIP
        } else if y[V] > REPLAN_HOLD_SPEED_M_S {
            REPLAN_EVERY
        } else {
            REPLAN_EVERY_SLOW
        };
        let hold = was_active
            && self.since_plan + 1 < every
            && self.lateral.sign == sign
            && self.plan_limited.is_none();
        if hold {
            self.since_plan += 1;
            let span = (self.plan_energy - self.plan_end_energy).max(1.0);
            let frac = ((self.plan_energy - e) / span).clamp(0.0, 1.0);
            let mag = self.plan_sigma0 + (self.settings.final_bank_rad - self.plan_sigma0) * frac;
            self.command = self.lateral.sign * mag;
            return self.command;
        }
        self.since_plan = 0;
        self.trials = [(f64::NAN, 0.0); TRIALS];
        self.bindings = [(f64::NAN, PathLimit::Load); TRIALS];
        self.correct(t, y, budget);
        let (mag, bound) = self.limit_path(t, y, self.sigma0, self.settings.max_predictions);
        if mag < self.sigma0 {
            // The limiter overrides the corrector: full lift up is the bound of what the path
            // allows; anything between leaves the range error unmet.
            self.correction = if mag == 0.0 {
                Correction::AtBound
            } else {
                Correction::Unmet
            };
            if let Some(b) = bound {
                self.limited_s[b as usize] += self.settings.cycle_s;
            }
        }
        self.plan_sigma0 = mag;
        self.plan_energy = e;
        self.plan_end_energy = self.end_energy();
        self.plan_limited = bound.filter(|_| mag < self.sigma0);
        self.command = self.lateral.sign * mag;
        self.command
    }

    /// The energy at the profile's end (e_f: the end speed at 20 km), J/kg.
    fn end_energy(&self) -> f64 {
        let s = &self.settings;
        0.5 * s.end_speed_m_s * s.end_speed_m_s
            - self.planet.mu_m3_s2 / (self.planet.radius_m + 20_000.0)
    }
}

/// The predictor's step on a near-Keplerian arc at altitude `h`: long, but none falling more
/// than a few scale heights into the air below it. (This and the two below are always
/// inlined: called out of line they cost 3 % of a guided case's instructions.)
#[inline(always)]
fn coast_step_s(c: &Cart, h: f64) -> f64 {
    let rdot = c.radial_speed();
    if rdot >= 0.0 {
        MAX_COAST_STEP_S
    } else {
        ((h - AIR_TOP_M).max(COAST_CLIMB_M) / -rdot).clamp(1.0, MAX_COAST_STEP_S)
    }
}

/// The predictor's step in the air: 1/20 of the energy `span` to shed at the present drag
/// power, and no more than half a scale height of altitude (the density the step samples
/// changes by e^(Δh/H)), within [0.25 s, `max_s`].
#[inline(always)]
fn air_step_s(c: &Cart, span: f64, drag_power: f64, max_s: f64) -> f64 {
    let by_energy = ENERGY_STEP * span / drag_power.max(1e-9);
    let by_height = ALTITUDE_STEP_M / c.radial_speed().abs().max(1e-9);
    by_energy.min(by_height).clamp(0.25, max_s)
}

/// The mean bank over a step of `dt`, the actuator ticked as it ticks (every `tick_s`), and
/// left where the step ends.
#[inline(always)]
fn mean_bank(bank: &mut Actuator, dt: f64, tick_s: f64) -> f64 {
    if !bank.slewing() {
        return bank.command_rad;
    }
    let ticks = (dt / tick_s).round().max(1.0) as usize;
    let tick = dt / ticks as f64;
    let mut sum = 0.0;
    for k in 0..ticks {
        if !bank.slewing() {
            // Settled: the ticks left hold it.
            sum += (ticks - k) as f64 * bank.bank_rad;
            break;
        }
        bank.tick(tick);
        sum += bank.bank_rad;
    }
    sum / ticks as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{simulate, EntryCase, EntryInterface, KernelSettings};
    use crate::physics::atmosphere::standard_table;
    use crate::physics::vehicle::builtin;

    /// Predictions from the entry interface under a constant bank (σ₀ = σ_f) against the
    /// kernel flying the same constant bank, over headings, latitudes and banks (direct
    /// entries and a skip): the predictor's own error at its default step.
    #[test]
    fn predictor_agrees_with_the_kernel_on_open_loop_entries() {
        let air = standard_table();
        let vehicle =
            EntryVehicle::at_alpha(&builtin("truncated-sphere").unwrap(), (-20f64).to_radians());
        let mut checked = 0;
        for (lat, lon, heading) in [
            (0.0, 0.0, 0.0),
            (20.0, 10.0, 37.0),
            (-35.0, 150.0, 200.0),
            (61.0, -40.0, 300.0),
        ] {
            for bank in [80.0, 50.0, 25.0] {
                let sigma = f64::to_radians(bank);
                let entry = EntryInterface {
                    latitude_rad: f64::to_radians(lat),
                    longitude_rad: f64::to_radians(lon),
                    heading_rad: f64::to_radians(heading),
                    ..EntryInterface::default()
                };
                let case = EntryCase {
                    vehicle,
                    entry,
                    bank_rad: sigma,
                };
                let r = simulate(&case, &KernelSettings::default(), air);
                let (Some(klat), Some(klon)) = (r.splash_latitude_deg, r.splash_longitude_deg)
                else {
                    // Flown open loop this far from lift down, some of these leave the
                    // atmosphere for good: nothing to compare.
                    continue;
                };
                let gs = GuidanceSettings {
                    final_bank_rad: sigma,
                    ..GuidanceSettings::default()
                };
                let target = Target {
                    latitude_rad: 0.0,
                    longitude_rad: 0.5,
                };
                let mut law = PredictorCorrector::new(
                    gs,
                    target,
                    vehicle,
                    Planet::earth(true),
                    air,
                    ActuatorLimits::default(),
                    sigma,
                );
                let Some(Predicted::Splash {
                    lat: pl, lon: pn, ..
                }) = law.predict(0.0, &entry.state(), sigma)
                else {
                    panic!("({lat}, {lon}) heading {heading} bank {bank}: no splashdown predicted");
                };
                // Measured at the default 8 s: 0.02–0.09 km over these cases (0.03–0.08 at
                // 4 s; at 16 s up to 0.74). What is left is mostly the descent under the
                // open mains, which the predictor leaves out.
                let km = central_angle(klat.to_radians(), klon.to_radians(), pl, pn) * 6378.137;
                assert!(
                    km < 0.25,
                    "({lat}, {lon}) heading {heading} bank {bank}: {km} km"
                );
                checked += 1;
            }
        }
        assert!(checked >= 6, "only {checked} open-loop cases landed");
    }
}
