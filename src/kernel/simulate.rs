//! One case as a flight of the driver (`integrate::driver`): its events on each step's dense
//! output (canopy deploy Mach numbers, splashdown, skip-out), its peaks refined over each
//! step flown, its phase changes, until splashdown or another ending.

use std::borrow::Cow;

use super::case::{Descent, EntryCase, KernelSettings};
use super::control::{Actuator, ActuatorLimits, BankControl, NoControl, Sensed};
use super::descent;
use super::peak::PeakTracker;
use super::result::{CaseResult, Status};
use super::trajectory::{Phase, TrajectorySample};
use crate::dynamics::bank::{BankProfile, MAX_TICKS};
use crate::dynamics::entry::{
    AeroConfig, Canopy, EntryDynamics, EntryState, Observables, Planet, GAMMA, H, HEAT, HEAT_RAD,
    LAT, LON, N, PSI, V,
};
use crate::integrate::driver::{offer, propagate, Earliest, Flight, Next, Sink};
use crate::integrate::events::{locate_zero, Direction};
use crate::integrate::{DormandPrince54, IntegratorChoice, Propagator, Rk4, State, Stats, Step};
use crate::physics::constants::G0_M_S2;
use crate::physics::density::DensityModel;
use crate::physics::geo::central_angle;
use crate::physics::heating::{tps_mass_fraction_pct, Radiative, RadiativeModel, J_M2_PER_J_CM2};

/// Events are located to this precision in time, s (the requirement is 1 ms).
const EVENT_TIME_TOL_S: f64 = 1e-7;
/// What the kernel calls its sink in messages.
const SINK: &str = "trajectory sink";
/// Step budget of the fixed-step method (the adaptive one has its own setting).
const RK4_MAX_STEPS: u64 = 10_000_000;
/// A row is `heating_extrapolated` when the heat load taken from a correlation outside its fit
/// range is at least this share of the row's heat load.
pub const EXTRAPOLATED_SHARE: f64 = 0.01;
/// An altitude maximum after the first entry is a skip's apogee when the aerodynamic load
/// there is below this, g: the vehicle has left the sensible atmosphere (the guidance's
/// default activation threshold; Apollo's Kepler phase began below 0.2 g).
pub const SKIP_LOAD_G: f64 = 0.05;

/// Flies one case and returns its results.
pub fn simulate<D: DensityModel>(
    case: &EntryCase,
    settings: &KernelSettings,
    air: &D,
) -> CaseResult {
    simulate_recorded(case, settings, air, &mut ())
}

/// Flies one case, offering samples of its time history to `sink`.
pub fn simulate_recorded<D: DensityModel, S: Sink<TrajectorySample>>(
    case: &EntryCase,
    settings: &KernelSettings,
    air: &D,
    sink: &mut S,
) -> CaseResult {
    simulate_controlled(
        case,
        settings,
        air,
        sink,
        NoControl,
        ActuatorLimits::default(),
    )
}

/// Flies one case under the bank commands of `control` (its bank starts at the case's and
/// moves within `limits`), offering samples to `sink`.
pub fn simulate_controlled<D: DensityModel, S: Sink<TrajectorySample>, C: BankControl>(
    case: &EntryCase,
    settings: &KernelSettings,
    air: &D,
    sink: &mut S,
    control: C,
    limits: ActuatorLimits,
) -> CaseResult {
    match settings.integrator {
        IntegratorChoice::Adaptive(a) => {
            let atol = abs_tolerance(a.rtol, Phase::Entry, radiates(settings));
            let prop = DormandPrince54::new(a, atol);
            fly(prop, case, settings, air, sink, control, limits)
        }
        IntegratorChoice::Rk4 { dt_s } => fly(
            Rk4::new(dt_s, RK4_MAX_STEPS),
            case,
            settings,
            air,
            sink,
            control,
            limits,
        ),
    }
}

/// Per-component absolute tolerance: rtol times the size at which each component's error
/// starts to matter. Under the canopies the speed is tens of m/s and the flight turns vertical:
/// γ and ψ barely move the splash point and 1e-3 m/s of speed is far below what the loads
/// need, so the scales there give (at the default rtol) 1 mm/s, 3 mrad, 1 cm, 6 mm of
/// position and 1e-2 J/cm² of heat load.
/// The radiative load, when there is radiation, on the scale of the whole heat load (1e4
/// J/cm²: it matters as a part of the total); without radiation not at all, so that such a
/// campaign flies exactly the steps it always did.
fn abs_tolerance(rtol: f64, phase: Phase, radiative: bool) -> State<N> {
    // V (m/s), γ, ψ (rad), h (m), θ, φ (rad), Q, Q_rad (J/m²)
    let scale = match phase {
        Phase::Entry => [1.0e3, 1.0, 1.0, 1.0e4, 1.0, 1.0, 1.0e6, 1.0e8],
        Phase::Drogue | Phase::Main => [3.0e4, 1.0e4, 1.0e9, 3.0e4, 3.0e-3, 3.0e-3, 3.0e8, 3.0e8],
    };
    let mut atol = State::<N>::from(scale) * rtol;
    if !radiative {
        atol[HEAT_RAD] = f64::INFINITY;
    }
    atol
}

fn radiates(settings: &KernelSettings) -> bool {
    settings.heating.radiative != RadiativeModel::None
}

#[derive(Clone, Copy, PartialEq)]
enum Event {
    Deploy,
    Splash,
    SkipOut,
}

/// One case as a [`Flight`] of the driver: its phases (entry, drogues, mains), its events
/// (canopy deploy Mach numbers, splashdown, skip-out), its peaks and its samples.
struct EntryFlight<'a, D: DensityModel, S, C> {
    case: &'a EntryCase,
    settings: &'a KernelSettings,
    air: &'a D,
    sink: S,
    dyn_: EntryDynamics<'a, D>,
    capsule_cd_area: f64,
    phase: Phase,
    g_entry: PeakTracker,
    /// Loads under the canopies; g_max is the larger of this and g_max_entry (one tracker per
    /// phase, so the entry's peak is not searched twice).
    g_canopy: PeakTracker,
    /// Total heat rate; with radiation, the convective and radiative rates on their own too.
    heat: PeakTracker,
    /// The highest dynamic pressure at a step end under the canopies, and its time (before
    /// them it is the load's peak: see `q_max`).
    q_canopy: (f64, f64),
    heat_convective: PeakTracker,
    heat_radiative: PeakTracker,
    /// Radiative heat load taken outside the correlation's fit range, J/m² (trapezoids over
    /// the steps: a flag's threshold, not a result).
    radiative_outside_j_m2: f64,
    /// Observables at the current point (carried from the end of the last step).
    here: Observables,
    /// Observables at the end of the step just located, and whether an event cut it short.
    at_t1: Observables,
    cut: bool,
    /// Work of the quasi-steady descent, when it is used.
    extra: Stats,
    /// Why the sink ended the flight, if it did.
    sink_stop: Option<String>,
    r: CaseResult,
    /// The guidance law, its next run, and the truth bank it commands (its state at the end
    /// of the profile flown, `dyn_.aero.bank`, which runs out at `next_plan` while the bank
    /// still moves). Without guidance both times stay infinite and nothing here runs.
    control: C,
    next_guidance: f64,
    next_plan: f64,
    actuator: Actuator,
    /// A guided flight: a climb through the skip-out altitude on an arc that comes back
    /// within the time limit is a skip, not a skip-out.
    guided: bool,
    /// The highest skip apogee so far, m.
    skip_apogee_m: Option<f64>,
}

impl<'a, D: DensityModel, S: Sink<TrajectorySample>, C: BankControl> EntryFlight<'a, D, S, C> {
    /// What the sensors report at `(t, y)`: the aerodynamic acceleration, m/s², and the
    /// bank and roll rate flown.
    fn sensed(&self, t: f64, y: &EntryState) -> Sensed {
        let rho = self.air.density(y[H]);
        let q_over_m = 0.5 * rho * y[V] * y[V] / self.dyn_.mass_kg;
        let (bank_rad, bank_rate_rad_s) = self.dyn_.aero.bank.angle_and_rate(t);
        Sensed {
            drag_m_s2: q_over_m * self.dyn_.aero.drag_area_m2(0.0),
            lift_m_s2: q_over_m * self.dyn_.aero.cl_area_m2,
            bank_rad,
            bank_rate_rad_s,
        }
    }

    /// Runs what is due at `t`: the guidance law, then the actuator's slew worked out up to
    /// the next guidance cycle (its command is constant until then). The new profile starts
    /// from the bank and rate the old one has at `t`, so the right-hand side is continuous
    /// there and the step's carried derivative stays valid: no restart.
    fn control_update(&mut self, t: f64, y: &EntryState) {
        let (bank, rate) = self.dyn_.aero.bank.angle_and_rate(t);
        self.actuator.bank_rad = bank;
        self.actuator.rate_rad_s = rate;
        if t >= self.next_guidance {
            let sensed = self.sensed(t, y);
            self.actuator.command_rad = self.control.update(t, y, sensed);
            self.next_guidance = self.control.next_time(t);
        }
        let dt = self.actuator.limits.tick_s;
        // Ticks up to the next cycle; a law that never runs again gets a full profile.
        let ticks = ((self.next_guidance - t) / dt).ceil().min(MAX_TICKS as f64) as usize;
        let a = &mut self.actuator;
        self.dyn_.aero.bank = if a.slewing() {
            BankProfile::slew(t, dt, bank, rate, ticks.max(1), || {
                a.slewing().then(|| {
                    a.tick(dt);
                    (a.bank_rad, a.rate_rad_s)
                })
            })
        } else {
            BankProfile::constant(bank)
        };
        self.next_plan = self.dyn_.aero.bank.end_s();
    }

    /// The samples the sink wants inside the part of `step` flown (up to `t_end`), from its
    /// dense output. Nothing for a sink that wants none between step ends (the unit sink).
    #[inline(always)]
    fn record_between(&mut self, step: &Step<N>, t_end: f64) {
        let mut tw = self.sink.next_time();
        while tw < t_end && self.sink_stop.is_none() {
            if tw >= step.t0 {
                let y = step.eval(tw);
                self.record(tw, &y);
            }
            let next = self.sink.next_time();
            if next <= tw {
                break;
            }
            tw = next;
        }
    }

    #[inline]
    fn record(&mut self, t: f64, y: &EntryState) {
        let (dyn_, phase, command) = (&self.dyn_, self.phase, self.actuator.command_rad);
        offer(&mut self.sink, &mut self.sink_stop, SINK, || {
            sample(dyn_, phase, command, t, y)
        });
    }

    /// Opens the next canopy at `(t, y)` and starts the new phase. Lift is gone: guidance
    /// has nothing left to steer, whether the canopy opens on a Mach crossing or at once (a
    /// case that starts below the deploy Mach number).
    fn deploy(&mut self, t: f64, y: &EntryState) {
        if self.phase == Phase::Entry && self.guided {
            self.control.finish(t, y);
        }
        self.next_guidance = f64::INFINITY;
        self.next_plan = f64::INFINITY;
        // The bank stops where it is (lift is gone: only the histories still show it).
        self.dyn_.aero.bank = BankProfile::constant(self.dyn_.aero.bank.angle(t));
        self.phase = deploy(
            self.phase,
            t,
            y,
            self.case,
            self.capsule_cd_area,
            &mut self.dyn_,
            &mut self.r,
        );
        self.here = self.dyn_.observe(t, y);
        for p in [
            &mut self.g_entry,
            &mut self.g_canopy,
            &mut self.heat,
            &mut self.heat_convective,
            &mut self.heat_radiative,
        ] {
            p.begin_phase();
        }
    }

    /// An altitude maximum in `step` (γ falls through zero before `t_end`): a skip's apogee
    /// when it lies out of the sensible atmosphere after the first entry.
    #[cold]
    fn apogee(&mut self, step: &Step<N>, t_end: f64, y_end: &EntryState) {
        if self.g_entry.value < SKIP_LOAD_G {
            return;
        }
        let g = |t: f64| step.eval_component(t, GAMMA);
        let ta = locate_zero(g, step.t0, t_end, step.y0[GAMMA], y_end[GAMMA], 1e-3);
        let ya = step.eval(ta);
        if self.dyn_.load_factor(ta, &ya) < SKIP_LOAD_G {
            self.skip_apogee_m = Some(self.skip_apogee_m.map_or(ya[H], |h| h.max(ya[H])));
        }
    }

    /// The flight-time limit reached at `y`: one rule for the full equations and the
    /// quasi-steady descent alike.
    fn time_limit(&mut self, y: &EntryState) {
        if y[H] > self.case.entry.altitude_m {
            self.r.status = Status::SkipOut;
            self.r.message = Some("still above the entry interface at the time limit".into());
        } else {
            self.r.status = Status::TimeLimit;
            self.r.message = Some("flight-time limit reached inside the atmosphere".into());
        }
    }

    /// The sink's verdict, once it has one: the flight ends, and says why.
    #[inline]
    fn stopped_by_sink(&mut self) -> bool {
        let Some(why) = self.sink_stop.take() else {
            return false;
        };
        self.r.status = Status::Failed;
        self.r.message = Some(Cow::Owned(why));
        true
    }
}

impl<'a, D: DensityModel, S: Sink<TrajectorySample>, C: BankControl> Flight<N>
    for EntryFlight<'a, D, S, C>
{
    type System = EntryDynamics<'a, D>;
    type Event = Event;

    #[inline]
    fn system(&self) -> &Self::System {
        &self.dyn_
    }

    #[inline]
    fn abs_tolerance(&self) -> Option<State<N>> {
        Some(abs_tolerance(
            rtol_of(self.settings),
            self.phase,
            radiates(self.settings),
        ))
    }

    #[inline(always)]
    fn before_step(&mut self, t: f64, y: &EntryState) -> Next {
        if self.stopped_by_sink() {
            return Next::Stop;
        }
        // A deploy condition already met when a phase starts (e.g. a case that begins
        // subsonic) fires at once rather than never.
        if let Some(m) = deploy_mach(self.phase, self.case) {
            if self.here.mach <= m {
                self.deploy(t, y);
                return Next::Restart;
            }
        }
        if t >= self.settings.max_time_s {
            self.time_limit(y);
            return Next::Stop;
        }
        Next::Continue
    }

    #[inline]
    fn step_limit(&self, _t: f64) -> f64 {
        self.settings
            .max_time_s
            .min(self.next_guidance)
            .min(self.next_plan)
    }

    #[inline(always)]
    fn locate(&mut self, step: &Step<N>) -> Option<(f64, Event)> {
        let (y0, y1) = (&step.y0, &step.y1);
        let (t0, t1) = (step.t0, step.t1());
        let mut event = Earliest::default();
        if Direction::Falling.crosses(y0[H], y1[H]) {
            let h = |t| step.eval_component(t, H);
            let te = locate_zero(h, t0, t1, y0[H], y1[H], EVENT_TIME_TOL_S);
            event.consider(te, Event::Splash);
        }
        let skip = self.settings.skip_out_altitude_m;
        let (g0, g1) = (y0[H] - skip, y1[H] - skip);
        if Direction::Rising.crosses(g0, g1) {
            let g = |t: f64| step.eval_component(t, H) - skip;
            event.consider(
                locate_zero(g, t0, t1, g0, g1, EVENT_TIME_TOL_S),
                Event::SkipOut,
            );
        }
        self.at_t1 = self.dyn_.observe(t1, y1);
        if let Some(m) = deploy_mach(self.phase, self.case) {
            let (g0, g1) = (self.here.mach - m, self.at_t1.mach - m);
            if Direction::Falling.crosses(g0, g1) {
                let g = |t: f64| self.dyn_.mach(&step.eval(t)) - m;
                event.consider(
                    locate_zero(g, t0, t1, g0, g1, EVENT_TIME_TOL_S),
                    Event::Deploy,
                );
            }
        }
        self.cut = event.time().is_some();
        event.get()
    }

    #[inline(always)]
    fn flown(&mut self, prev: Option<&Step<N>>, step: &Step<N>, t_end: f64, y_end: &EntryState) {
        let at_end = if self.cut {
            self.dyn_.observe(t_end, y_end)
        } else {
            self.at_t1
        };
        // Peaks over the part of the step actually flown in this phase.
        let kinks = self.air.kinks_m();
        let air = self.air;
        let dyn_ = &self.dyn_;
        let load = |t: f64, s: &EntryState| dyn_.load_factor(t, s);
        let loads = (self.here.load_factor, at_end.load_factor);
        let tracker = if self.phase == Phase::Entry {
            &mut self.g_entry
        } else {
            &mut self.g_canopy
        };
        tracker.observe(prev, step, t_end, loads, kinks, load);
        let qdot = |_t: f64, s: &EntryState| {
            let (c, r) = dyn_.heat_rates(s);
            c + r
        };
        let rates = (self.here.heat_rate, at_end.heat_rate);
        self.heat.observe(prev, step, t_end, rates, kinks, qdot);
        if self.phase != Phase::Entry && at_end.dynamic_pressure > self.q_canopy.0 {
            self.q_canopy = (at_end.dynamic_pressure, t_end);
        }
        if radiates(self.settings) {
            let (a, b) = (&self.here, &at_end);
            let conv = |_t: f64, s: &EntryState| dyn_.convective_rate(air.density(s[H]), s[V]);
            let rates = (a.convective, b.convective);
            self.heat_convective
                .observe(prev, step, t_end, rates, kinks, conv);
            let rad = |_t: f64, s: &EntryState| dyn_.radiative.rate_w_m2(air.density(s[H]), s[V]);
            let rates = (a.radiative, b.radiative);
            self.heat_radiative
                .observe(prev, step, t_end, rates, kinks, rad);
            let outside = |o: &Observables| {
                if o.radiative_in_range {
                    0.0
                } else {
                    o.radiative
                }
            };
            self.radiative_outside_j_m2 += 0.5 * (outside(a) + outside(b)) * (t_end - step.t0);
        }
        if self.phase == Phase::Entry && step.y0[GAMMA] > 0.0 && y_end[GAMMA] <= 0.0 {
            self.apogee(step, t_end, y_end);
        }
        self.here = at_end;
        self.record_between(step, t_end);
        self.record(t_end, y_end);
    }

    #[inline(always)]
    fn after(&mut self, event: Option<Event>, t: &mut f64, y: &mut EntryState) -> Next {
        if self.stopped_by_sink() {
            return Next::Stop;
        }
        let e = &self.case.entry;
        match event {
            None => {
                if self.phase == Phase::Entry && (*t >= self.next_guidance || *t >= self.next_plan)
                {
                    self.control_update(*t, y);
                }
                if self.phase == Phase::Main
                    && self.settings.descent == Descent::QuasiSteady
                    && descent::ready(&self.dyn_, *t, y)
                {
                    let rtol = rtol_of(self.settings);
                    let (dyn_, phase, command) =
                        (&self.dyn_, self.phase, self.actuator.command_rad);
                    let (sink, sink_stop) = (&mut self.sink, &mut self.sink_stop);
                    let limit = self.settings.max_time_s;
                    let first = sink.next_time();
                    let done = descent::descend(dyn_, *t, y, rtol, limit, first, |ts, ys| {
                        offer(sink, sink_stop, SINK, || {
                            sample(dyn_, phase, command, ts, ys)
                        });
                        sink.next_time()
                    });
                    match done {
                        Ok(s) => {
                            self.extra = s.stats;
                            *t = s.time_s;
                            *y = s.state;
                            if s.landed {
                                land(&mut self.r, *t, y, e, self.dyn_.planet.radius_m);
                            } else {
                                self.time_limit(y);
                            }
                        }
                        Err(err) => {
                            self.r.status = Status::Failed;
                            self.r.message =
                                Some(Cow::Owned(format!("quasi-steady descent failed: {err}")));
                        }
                    }
                    self.stopped_by_sink();
                    return Next::Stop;
                }
                Next::Continue
            }
            Some(Event::Splash) => {
                land(&mut self.r, *t, y, e, self.dyn_.planet.radius_m);
                Next::Stop
            }
            Some(Event::SkipOut) => {
                if self.guided {
                    let left = self.settings.max_time_s - *t;
                    match kepler_return(&self.dyn_.planet, y, self.case.entry.altitude_m) {
                        Some(back) if back <= left => return Next::Continue,
                        Some(_) => {
                            self.r.status = Status::SkipOut;
                            self.r.message = Some(
                                "climbed through the skip-out altitude on an arc that comes \
                                 back after the time limit"
                                    .into(),
                            );
                            return Next::Stop;
                        }
                        None => {}
                    }
                }
                self.r.status = Status::SkipOut;
                self.r.message = Some("climbed through the skip-out altitude".into());
                Next::Stop
            }
            Some(Event::Deploy) => {
                self.deploy(*t, y);
                self.record(*t, y);
                Next::Restart
            }
        }
    }
}

fn fly<P: Propagator<N>, D: DensityModel, S: Sink<TrajectorySample>, C: BankControl>(
    mut prop: P,
    case: &EntryCase,
    settings: &KernelSettings,
    air: &D,
    sink: S,
    control: C,
    limits: ActuatorLimits,
) -> CaseResult {
    let v = &case.vehicle;
    let e = &case.entry;
    let capsule_cd_area = v.c_d * v.reference_area_m2;
    let dyn_ = EntryDynamics {
        planet: Planet::earth(settings.rotating_earth),
        density: air,
        mass_kg: v.mass_kg,
        aero: AeroConfig {
            cd_area_m2: capsule_cd_area,
            cl_area_m2: v.c_l * v.reference_area_m2,
            bank: BankProfile::constant(case.bank_rad),
            canopy: None,
        },
        heat_coeff: settings.heating_k / v.nose_radius_m.sqrt(),
        radiative: Radiative::new(settings.heating.radiative, v.nose_radius_m),
    };
    let mut y = e.state();
    let mut t = 0.0;
    let here = dyn_.observe(t, &y);
    let mut f = EntryFlight {
        case,
        settings,
        air,
        sink,
        dyn_,
        capsule_cd_area,
        phase: Phase::Entry,
        g_entry: PeakTracker::default(),
        g_canopy: PeakTracker::default(),
        heat: PeakTracker::default(),
        q_canopy: (0.0, 0.0),
        heat_convective: PeakTracker::default(),
        heat_radiative: PeakTracker::default(),
        radiative_outside_j_m2: 0.0,
        here,
        at_t1: here,
        cut: false,
        extra: Stats::default(),
        sink_stop: None,
        next_guidance: control.next_time(0.0),
        control,
        next_plan: f64::INFINITY,
        actuator: Actuator::new(limits, case.bank_rad),
        guided: false,
        skip_apogee_m: None,
        r: CaseResult {
            status: Status::Failed,
            message: None,
            g_max_entry: 0.0,
            g_max: 0.0,
            survivable: false,
            peak_heat_rate_w_cm2: 0.0,
            heat_load_j_cm2: 0.0,
            tps_fraction_pct: 0.0,
            g_max_entry_time_s: 0.0,
            peak_heat_rate_time_s: 0.0,
            drogue_time_s: None,
            drogue_altitude_m: None,
            main_time_s: None,
            main_altitude_m: None,
            splash_time_s: None,
            splash_latitude_deg: None,
            splash_longitude_deg: None,
            splash_speed_m_s: None,
            downrange_km: None,
            final_time_s: 0.0,
            steps: 0,
            rhs_evals: 0,
            peak_convective_w_cm2: 0.0,
            peak_radiative_w_cm2: 0.0,
            heat_load_convective_j_cm2: 0.0,
            heat_load_radiative_j_cm2: 0.0,
            heating_extrapolated: false,
            skip_apogee_km: None,
            q_max_pa: 0.0,
            q_max_time_s: 0.0,
            mach_drogue: None,
            q_drogue_pa: None,
            drogue_in_envelope: None,
        },
    };
    f.guided = f.next_guidance.is_finite();
    f.record(t, &y);
    if let Err(err) = propagate(&mut f, &mut prop, &mut t, &mut y) {
        f.r.status = Status::Failed;
        f.r.message = Some(Cow::Owned(format!(
            "integration failed in the {} phase: {err}",
            f.phase.as_str()
        )));
    }

    let mut r = f.r;
    let stats = prop.stats();
    r.steps = stats.accepted + f.extra.accepted;
    r.rhs_evals = stats.rhs_evals + f.extra.rhs_evals;
    r.final_time_s = t;
    r.g_max_entry = f.g_entry.value;
    r.g_max_entry_time_s = f.g_entry.time_s;
    r.g_max = f.g_entry.value.max(f.g_canopy.value);
    r.peak_heat_rate_w_cm2 = f.heat.value / J_M2_PER_J_CM2;
    r.peak_heat_rate_time_s = f.heat.time_s;
    (r.q_max_pa, r.q_max_time_s) = q_max(&f.g_entry, f.q_canopy, &case.vehicle);
    r.heat_load_convective_j_cm2 = y[HEAT] / J_M2_PER_J_CM2;
    r.heat_load_radiative_j_cm2 = y[HEAT_RAD] / J_M2_PER_J_CM2;
    r.heat_load_j_cm2 = (y[HEAT] + y[HEAT_RAD]) / J_M2_PER_J_CM2;
    if radiates(settings) {
        r.peak_convective_w_cm2 = f.heat_convective.value / J_M2_PER_J_CM2;
        r.peak_radiative_w_cm2 = f.heat_radiative.value / J_M2_PER_J_CM2;
        r.heating_extrapolated = f.radiative_outside_j_m2
            >= EXTRAPOLATED_SHARE * (y[HEAT] + y[HEAT_RAD])
            && f.radiative_outside_j_m2 > 0.0;
    } else {
        r.peak_convective_w_cm2 = r.peak_heat_rate_w_cm2;
    }
    r.skip_apogee_km = f.skip_apogee_m.map(|h| h / 1e3);
    r.tps_fraction_pct = tps_mass_fraction_pct(r.heat_load_j_cm2);
    r.survivable = r.status == Status::Landed && r.g_max_entry < settings.g_limit;
    sanitize(&mut r);
    r
}

/// The peak dynamic pressure and its time. Before the drogues the aerodynamic load is
/// q·√(C_D² + C_L²)·A/(m g0) with every factor but q constant, so its refined peak is q's
/// (no second search on the hot path); under the canopies q only falls toward its terminal
/// value, and the highest step end there stands in, in case it is higher.
fn q_max(g_entry: &PeakTracker, canopy: (f64, f64), v: &super::case::EntryVehicle) -> (f64, f64) {
    let per_q =
        (v.c_d * v.c_d + v.c_l * v.c_l).sqrt() * v.reference_area_m2 / (v.mass_kg * G0_M_S2);
    let entry = (g_entry.value / per_q, g_entry.time_s);
    if canopy.0 > entry.0 {
        canopy
    } else {
        entry
    }
}

/// Records splashdown at `(t, y)`.
fn land(
    r: &mut CaseResult,
    t: f64,
    y: &EntryState,
    e: &super::case::EntryInterface,
    radius_m: f64,
) {
    r.status = Status::Landed;
    r.splash_time_s = Some(t);
    r.splash_latitude_deg = Some(y[LAT].to_degrees());
    r.splash_longitude_deg = Some(wrap_deg(y[LON].to_degrees()));
    r.splash_speed_m_s = Some(y[V]);
    r.downrange_km =
        Some(central_angle(e.latitude_rad, e.longitude_rad, y[LAT], y[LON]) * radius_m / 1e3);
}

/// The relative tolerance of the case's adaptive pieces. RK4 has none of its own (it ignores
/// absolute tolerances too), so the quasi-steady descent flown after it uses a tight one.
fn rtol_of(settings: &KernelSettings) -> f64 {
    match settings.integrator {
        IntegratorChoice::Adaptive(a) => a.rtol,
        IntegratorChoice::Rk4 { .. } => 1e-9,
    }
}

/// The Mach number that ends `phase`, if a canopy deploys at its end.
fn deploy_mach(phase: Phase, case: &EntryCase) -> Option<f64> {
    match phase {
        Phase::Entry => Some(case.vehicle.drogue.deploy_mach),
        Phase::Drogue => Some(case.vehicle.main.deploy_mach),
        Phase::Main => None,
    }
}

/// Opens the next canopy at `(t, y)`: lift is gone once the drogues are out (Section V.E);
/// the capsule's own drag stays.
fn deploy<D: DensityModel>(
    phase: Phase,
    t: f64,
    y: &EntryState,
    case: &EntryCase,
    capsule_cd_area: f64,
    dyn_: &mut EntryDynamics<'_, D>,
    r: &mut CaseResult,
) -> Phase {
    let v = &case.vehicle;
    match phase {
        Phase::Entry => {
            let at = dyn_.observe(t, y);
            r.drogue_time_s = Some(t);
            r.drogue_altitude_m = Some(y[H]);
            r.mach_drogue = Some(at.mach);
            r.q_drogue_pa = Some(at.dynamic_pressure);
            let (mach, q) = (v.drogue.max_deploy_mach, v.drogue.max_deploy_q_pa);
            r.drogue_in_envelope = (mach.is_some() || q.is_some()).then(|| {
                mach.is_none_or(|m| at.mach <= m) && q.is_none_or(|q| at.dynamic_pressure <= q)
            });
            dyn_.aero.cl_area_m2 = 0.0;
            dyn_.aero.cd_area_m2 = capsule_cd_area;
            dyn_.aero.canopy = Some(Canopy {
                deploy_time_s: t,
                cd_area_m2: v.drogue.cd_area_m2,
                fill_time_s: v.drogue.fill_time_s,
            });
            Phase::Drogue
        }
        Phase::Drogue | Phase::Main => {
            r.main_time_s = Some(t);
            r.main_altitude_m = Some(y[H]);
            dyn_.aero.cd_area_m2 = if v.release_drogues_at_main {
                capsule_cd_area
            } else {
                capsule_cd_area + v.drogue.cd_area_m2
            };
            dyn_.aero.canopy = Some(Canopy {
                deploy_time_s: t,
                cd_area_m2: v.main.cd_area_m2,
                fill_time_s: v.main.fill_time_s,
            });
            Phase::Main
        }
    }
}

fn sample<D: DensityModel>(
    dyn_: &EntryDynamics<'_, D>,
    phase: Phase,
    command_rad: f64,
    t: f64,
    y: &EntryState,
) -> TrajectorySample {
    TrajectorySample {
        time_s: t,
        phase,
        altitude_m: y[H],
        velocity_m_s: y[V],
        gamma_deg: y[GAMMA].to_degrees(),
        heading_deg: y[PSI].to_degrees(),
        latitude_deg: y[LAT].to_degrees(),
        longitude_deg: wrap_deg(y[LON].to_degrees()),
        mach: dyn_.mach(y),
        load_factor_g: dyn_.load_factor(t, y),
        heat_rate_w_cm2: {
            let (c, r) = dyn_.heat_rates(y);
            (c + r) / J_M2_PER_J_CM2
        },
        heat_load_j_cm2: (y[HEAT] + y[HEAT_RAD]) / J_M2_PER_J_CM2,
        // A bank steered the short way round may pass ±180° (a negative-lift trim's lift
        // down): the same attitude, reported in (−180°, 180°].
        bank_deg: wrap_deg(dyn_.aero.bank.angle(t).to_degrees()),
        bank_command_deg: wrap_deg(command_rad.to_degrees()),
        dynamic_pressure_pa: 0.5 * dyn_.density.density(y[H]) * y[V] * y[V],
    }
}

/// The time until a vacuum (Kepler) arc from `y` falls back to `interface_m` of altitude, s;
/// `None` when it never does (unbound, or a perigee above it). Two-body about a spherical
/// Earth with the inertial velocity (the Earth-relative one plus the ground's ω × r): the arc
/// above the skip-out altitude is drag-free to better than 1e-9 of sea-level density.
fn kepler_return(planet: &Planet, y: &EntryState, interface_m: f64) -> Option<f64> {
    let mu = planet.mu_m3_s2;
    let r = planet.radius_m + y[H];
    let (sg, cg) = y[GAMMA].sin_cos();
    let (sp, cp) = y[PSI].sin_cos();
    let east = y[V] * cg * cp + planet.omega_rad_s * r * y[LAT].cos();
    let north = y[V] * cg * sp;
    let up = y[V] * sg;
    let v2 = east * east + north * north + up * up;
    let energy = 0.5 * v2 - mu / r;
    if energy >= 0.0 {
        return None;
    }
    let a = -mu / (2.0 * energy);
    let h2 = r * r * (east * east + north * north);
    let e = (1.0 + 2.0 * energy * h2 / (mu * mu)).max(0.0).sqrt();
    let r_back = planet.radius_m + interface_m;
    if a * (1.0 - e) >= r_back || e < 1e-12 {
        return None;
    }
    // Eccentric anomalies of the two radii on the outbound leg; the arc is symmetric about
    // apogee, so the way back to r_back is (π − M_r) + (π − M_back) of mean anomaly.
    let mean = |rr: f64| {
        let ecc = ((1.0 - rr / a) / e).clamp(-1.0, 1.0).acos();
        ecc - e * ecc.sin()
    };
    let n = (mu / (a * a * a)).sqrt();
    let turn = if up >= 0.0 {
        2.0 * std::f64::consts::PI - mean(r) - mean(r_back)
    } else {
        mean(r) - mean(r_back)
    };
    Some(turn.max(0.0) / n)
}

/// Longitude in (−180°, 180°].
pub fn wrap_deg(lon: f64) -> f64 {
    let w = (lon + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 {
        180.0
    } else {
        w
    }
}

/// A result never carries NaN: a failure can leave non-finite values behind, which become 0
/// with the failure already in `status` and `message`.
fn sanitize(r: &mut CaseResult) {
    let mut bad = false;
    for x in [
        &mut r.g_max_entry,
        &mut r.g_max,
        &mut r.peak_heat_rate_w_cm2,
        &mut r.heat_load_j_cm2,
        &mut r.tps_fraction_pct,
        &mut r.g_max_entry_time_s,
        &mut r.peak_heat_rate_time_s,
        &mut r.final_time_s,
        &mut r.peak_convective_w_cm2,
        &mut r.peak_radiative_w_cm2,
        &mut r.heat_load_convective_j_cm2,
        &mut r.heat_load_radiative_j_cm2,
        &mut r.q_max_pa,
        &mut r.q_max_time_s,
    ] {
        if !x.is_finite() {
            *x = 0.0;
            bad = true;
        }
    }
    if bad {
        r.survivable = false;
        if r.status != Status::Failed {
            r.status = Status::Failed;
            r.message = Some("non-finite result".into());
        }
    }
    for x in [
        &mut r.drogue_time_s,
        &mut r.drogue_altitude_m,
        &mut r.main_time_s,
        &mut r.main_altitude_m,
        &mut r.splash_time_s,
        &mut r.splash_latitude_deg,
        &mut r.splash_longitude_deg,
        &mut r.splash_speed_m_s,
        &mut r.downrange_km,
        &mut r.skip_apogee_km,
        &mut r.mach_drogue,
        &mut r.q_drogue_pa,
    ] {
        if x.is_some_and(|v| !v.is_finite()) {
            *x = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A state on a non-rotating Earth at altitude `h` with horizontal speed `v` (γ = 0: an
    /// apsis of its Kepler orbit).
    fn horizontal(h: f64, v: f64) -> EntryState {
        EntryState::from([v, 0.0, 0.0, h, 0.0, 0.0, 0.0, 0.0])
    }

    #[test]
    fn kepler_return_from_apogee_to_the_mean_radius() {
        let p = Planet::earth(false);
        let (mu, re) = (p.mu_m3_s2, p.radius_m);
        // Apogee at 300 km, perigee at 100 km: v at apogee from vis-viva.
        let (ra, rp) = (re + 300e3, re + 100e3);
        let a = 0.5 * (ra + rp);
        let e = (ra - rp) / (ra + rp);
        let v = (mu * (2.0 / ra - 1.0 / a)).sqrt();
        // At r = a the eccentric anomaly is π/2 (r = a(1 − e cos E)), so from apogee (E = π)
        // the mean anomaly swept is π − (π/2 − e) = π/2 + e.
        let back = kepler_return(&p, &horizontal(300e3, v), 200e3).unwrap();
        let expected = (std::f64::consts::FRAC_PI_2 + e) / (mu / (a * a * a)).sqrt();
        assert!(
            (back - expected).abs() < 1e-9 * expected,
            "{back} {expected}"
        );
        // A perigee above the interface never comes back; nor does an escape.
        assert!(kepler_return(&p, &horizontal(300e3, v), 50e3).is_none());
        let escape = (2.0 * mu / ra).sqrt() * 1.01;
        assert!(kepler_return(&p, &horizontal(300e3, escape), 100e3).is_none());
    }
}
