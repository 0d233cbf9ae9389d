//! The cislunar propagation loop: steps of the shared Dormand–Prince integrator on
//! [`CislunarDynamics`], with burns switched on and off between steps (the integrator is
//! restarted at each switch, as the entry kernel does at its phase changes) and events located
//! on the step's dense output: descent through a burn's trigger altitude, the entry interface,
//! impact on the Moon, perigee passage, and the 100,000 km mark of Fig. 6.
//!
//! Nothing is allocated per step: samples go to a caller's sink, which the searches leave
//! empty (`()`).

use nalgebra::Vector3;

use crate::dynamics::cislunar::{
    position, velocity, Body, CislunarDynamics, CislunarState, Steering, Thrust, MASS, N,
};
use crate::integrate::events::locate_zero;
use crate::integrate::{AdaptiveSettings, DormandPrince54, Propagator, State, Step};
use crate::physics::ephemeris::HermiteTable;
use crate::physics::gravity::{EarthMoonGravity, MOON_RADIUS_M};

/// Events are located to this precision in time, s.
const EVENT_TIME_TOL_S: f64 = 1e-6;
/// Radius of the Moon's sphere of influence, m (Laplace: a (m_M/m_E)^(2/5) ≈ 66,100 km).
/// Perigee passages are only counted outside it (inside, the Earth distance oscillates with
/// the lunar orbit).
pub const MOON_SOI_M: f64 = 66.1e6;
/// The Fig. 6 mark: 100,000 km from the Earth's surface.
pub const FIG6_ALTITUDE_M: f64 = 1.0e8;

/// Everything a flight shares with every other flight of the mission.
pub struct Environment<'a> {
    pub gravity: EarthMoonGravity,
    pub moon: &'a HermiteTable,
    /// TDB seconds since J2000 at mission time 0.
    pub epoch_tdb_s: f64,
    pub integrator: AdaptiveSettings,
    /// Radius of the entry interface, m.
    pub entry_radius_m: f64,
    /// Mission time limit, s.
    pub max_time_s: f64,
}

impl Environment<'_> {
    fn atol(&self) -> State<N> {
        // Position 1 mm, velocity 1 µm/s, mass 1 g — times rtol's share is set by rtol itself.
        State::<N>::from([1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6, 1e-3])
    }

    fn dynamics(&self, thrust: Option<Thrust>) -> CislunarDynamics<'_, HermiteTable> {
        CislunarDynamics {
            gravity: self.gravity,
            moon: self.moon,
            epoch_tdb_s: self.epoch_tdb_s,
            thrust,
        }
    }

    /// The Moon's geocentric position and velocity at mission time `t`.
    pub fn moon_state(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let s = self.moon.eval(self.epoch_tdb_s + t);
        (s.position_m, s.velocity_m_s)
    }
}

/// When a burn starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Trigger {
    /// At this mission time, s.
    Time(f64),
    /// When the spacecraft descends through this altitude above the Earth's surface, m.
    AltitudeBelow(f64),
}

/// Where a burn points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pointing {
    /// Along the velocity relative to a body (`sign` −1: against it).
    Velocity { relative_to: Body, sign: f64 },
    /// A fixed inertial (ICRF) unit vector.
    Inertial(Vector3<f64>),
}

/// An engine: thrust and specific impulse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Engine {
    pub thrust_n: f64,
    pub isp_s: f64,
}

/// Which burn of the mission.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BurnKind {
    Escape,
    Correction,
}

/// A planned finite burn: ideal velocity change `dv_m_s` (a negative value reverses the
/// pointing), burnt for the rocket-equation duration from the mass at ignition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BurnPlan {
    pub kind: BurnKind,
    pub trigger: Trigger,
    pub engine: Engine,
    pub pointing: Pointing,
    pub dv_m_s: f64,
}

impl BurnPlan {
    fn thrust(&self) -> Thrust {
        let flip = if self.dv_m_s < 0.0 { -1.0 } else { 1.0 };
        let steering = match self.pointing {
            Pointing::Velocity { relative_to, sign } => Steering::Velocity {
                relative_to,
                sign: sign * flip,
            },
            Pointing::Inertial(u) => Steering::Inertial(u.normalize() * flip),
        };
        Thrust {
            force_n: self.engine.thrust_n,
            isp_s: self.engine.isp_s,
            steering,
        }
    }
}

/// What a burn did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BurnRecord {
    pub kind: BurnKind,
    pub t_start: f64,
    pub t_end: f64,
    pub y_start: CislunarState,
    pub y_end: CislunarState,
    /// The planned ideal Δv (signed as planned).
    pub dv_m_s: f64,
    pub propellant_kg: f64,
}

named_enum! {
    /// Flight phase, for the time history.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum CisPhase {
        LunarOrbit = "lunar_orbit",
        EscapeBurn = "escape_burn",
        Coast = "coast",
        CorrectionBurn = "correction_burn",
        Approach = "approach",
    }
}

impl CisPhase {
    fn after_burn(kind: BurnKind) -> Self {
        match kind {
            BurnKind::Escape => CisPhase::Coast,
            BurnKind::Correction => CisPhase::Approach,
        }
    }

    fn during_burn(kind: BurnKind) -> Self {
        match kind {
            BurnKind::Escape => CisPhase::EscapeBurn,
            BurnKind::Correction => CisPhase::CorrectionBurn,
        }
    }
}

/// One point of the cislunar time history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CisSample {
    pub t: f64,
    pub y: CislunarState,
    pub phase: CisPhase,
    pub moon: Vector3<f64>,
}

/// Receives samples; `()` keeps none.
pub trait CisSink {
    fn wants_samples(&self) -> bool;
    fn record(&mut self, s: CisSample);
}

impl CisSink for () {
    fn wants_samples(&self) -> bool {
        false
    }
    fn record(&mut self, _s: CisSample) {}
}

impl CisSink for Vec<CisSample> {
    fn wants_samples(&self) -> bool {
        true
    }
    fn record(&mut self, s: CisSample) {
        self.push(s);
    }
}

/// Where a flight stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopAt {
    /// At the entry interface (the mission).
    EntryInterface,
    /// At the first perigee passage outside the Moon's sphere of influence, wherever it is
    /// (the escape-phase search: the vacuum perigee).
    Perigee,
}

named_enum! {
    /// How a flight ended.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum FlightStatus {
        /// Reached the entry interface.
        EntryInterface = "entry_interface",
        /// Reached the perigee (in [`StopAt::Perigee`] mode).
        Perigee = "perigee",
        /// Hit the Moon's surface.
        MoonImpact = "moon_impact",
        /// Passed perigee above the entry interface: misses the Earth.
        MissedEarth = "missed_earth",
        /// Mission time limit.
        TimeLimit = "time_limit",
        /// The integration broke down.
        Failed = "failed",
    }
}

/// The end of a flight.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightEnd {
    pub status: FlightStatus,
    pub message: Option<String>,
    pub t: f64,
    pub y: CislunarState,
    pub burns: Vec<BurnRecord>,
    /// Time and state at the 100,000 km mark (first descent through it outside the Moon's
    /// sphere of influence).
    pub fig6_mark: Option<(f64, CislunarState)>,
    /// Time and state at ignition of each planned burn that ignited (for restarts).
    pub ignitions: Vec<(f64, CislunarState)>,
    pub steps: u64,
}

/// Flies from `(t0, y0)` in `phase` through the `burns` (in order) until `stop`, offering a
/// sample every `sample_interval_s` (and at every event) to `sink`.
#[allow(clippy::too_many_arguments)]
pub fn fly<S: CisSink>(
    env: &Environment<'_>,
    t0: f64,
    y0: CislunarState,
    phase0: CisPhase,
    burns: &[BurnPlan],
    stop: StopAt,
    sample_interval_s: f64,
    sink: &mut S,
) -> FlightEnd {
    let mut prop = DormandPrince54::new(env.integrator, env.atol());
    let mut t = t0;
    let mut y = y0;
    let mut phase = phase0;
    let mut next = 0usize;
    // Active burn: (index, end time, thrust).
    let mut active: Option<(usize, f64, Thrust)> = None;
    let mut end = FlightEnd {
        status: FlightStatus::Failed,
        message: None,
        t,
        y,
        burns: Vec::with_capacity(burns.len()),
        fig6_mark: None,
        ignitions: Vec::with_capacity(burns.len()),
        steps: 0,
    };
    let mut last_sample = f64::NEG_INFINITY;
    let record = |sink: &mut S, t: f64, y: &CislunarState, phase: CisPhase| {
        sink.record(CisSample {
            t,
            y: *y,
            phase,
            moon: env.moon_state(t).0,
        })
    };
    if sink.wants_samples() {
        record(sink, t, &y, phase);
        last_sample = t;
    }

    // Ignites burn `i` at the current (t, y).
    let ignite = |i: usize,
                  t: f64,
                  y: &CislunarState,
                  end: &mut FlightEnd|
     -> Option<(usize, f64, Thrust)> {
        end.ignitions.push((t, *y));
        let plan = &burns[i];
        let thrust = plan.thrust();
        let dt = thrust.duration_for_dv(y[MASS], plan.dv_m_s);
        if dt <= 0.0 {
            end.burns.push(BurnRecord {
                kind: plan.kind,
                t_start: t,
                t_end: t,
                y_start: *y,
                y_end: *y,
                dv_m_s: plan.dv_m_s,
                propellant_kg: 0.0,
            });
            None
        } else {
            Some((i, t + dt, thrust))
        }
    };

    // A burn due at the start.
    if let Some(plan) = burns.first() {
        let due = match plan.trigger {
            Trigger::Time(tb) => tb <= t,
            Trigger::AltitudeBelow(h) => position(&y).norm() <= env.gravity.earth_radius_m + h,
        };
        if due {
            active = ignite(0, t, &y, &mut end);
            phase = match active {
                Some(_) => CisPhase::during_burn(plan.kind),
                None => CisPhase::after_burn(plan.kind),
            };
            next = 1;
        }
    }

    loop {
        if t >= env.max_time_s {
            end.status = FlightStatus::TimeLimit;
            break;
        }
        let mut t_limit = env.max_time_s;
        if let Some((_, te, _)) = active {
            t_limit = t_limit.min(te);
        } else if let Some(plan) = burns.get(next) {
            if let Trigger::Time(tb) = plan.trigger {
                t_limit = t_limit.min(tb.max(t));
            }
        }
        let dyn_ = env.dynamics(active.map(|a| a.2));
        let step = match prop.step(&dyn_, t, &y, t_limit) {
            Ok(s) => s,
            Err(e) => {
                end.status = FlightStatus::Failed;
                end.message = Some(e.to_string());
                break;
            }
        };
        end.steps += 1;
        let t1 = step.t1();

        // Events within the step; the earliest wins.
        let mut event: Option<(f64, Ev)> = None;
        let mut consider = |te: f64, ev: Ev| {
            if event.is_none_or(|(t_best, _)| te < t_best) {
                event = Some((te, ev));
            }
        };
        let moon_dist = |tt: f64, s: &Step<N>| (pos_at(s, tt) - env.moon_state(tt).0).norm();
        // Moon impact.
        {
            let g = |tt: f64| moon_dist(tt, &step) - MOON_RADIUS_M;
            let (g0, g1) = (g(step.t0), g(t1));
            if let Some(te) = crossing(g, step.t0, t1, g0, g1, Dir::Falling) {
                consider(te, Ev::MoonImpact);
            }
        }
        // Entry interface.
        if stop == StopAt::EntryInterface {
            let g = |tt: f64| pos_at(&step, tt).norm() - env.entry_radius_m;
            let (g0, g1) = (g(step.t0), g(t1));
            if let Some(te) = crossing(g, step.t0, t1, g0, g1, Dir::Falling) {
                consider(te, Ev::EntryInterface);
            }
        }
        // Altitude trigger of the next burn.
        if active.is_none() {
            if let Some(plan) = burns.get(next) {
                if let Trigger::AltitudeBelow(h) = plan.trigger {
                    let rr = env.gravity.earth_radius_m + h;
                    let g = |tt: f64| pos_at(&step, tt).norm() - rr;
                    let (g0, g1) = (g(step.t0), g(t1));
                    if let Some(te) = crossing(g, step.t0, t1, g0, g1, Dir::Falling) {
                        consider(te, Ev::Ignite);
                    }
                }
            }
        }
        // Perigee passage (outside the Moon's sphere of influence, no burn on).
        if active.is_none() && moon_dist(t1, &step) > MOON_SOI_M {
            let g = |tt: f64| {
                let s = step.eval(tt);
                position(&s).dot(&velocity(&s))
            };
            let (g0, g1) = (g(step.t0), g(t1));
            if let Some(te) = crossing(g, step.t0, t1, g0, g1, Dir::Rising) {
                consider(te, Ev::Perigee);
            }
        }
        // The 100,000 km mark (recorded, not a stop).
        if end.fig6_mark.is_none() && moon_dist(t1, &step) > MOON_SOI_M {
            let rr = env.gravity.earth_radius_m + FIG6_ALTITUDE_M;
            let g = |tt: f64| pos_at(&step, tt).norm() - rr;
            let (g0, g1) = (g(step.t0), g(t1));
            if let Some(te) = crossing(g, step.t0, t1, g0, g1, Dir::Falling) {
                let ev_first = event.is_none_or(|(tb, _)| te <= tb);
                if ev_first {
                    end.fig6_mark = Some((te, step.eval(te)));
                }
            }
        }

        let t_new = event.map_or(t1, |(te, _)| te);
        // Samples up to t_new.
        if sink.wants_samples() {
            let mut ts = last_sample + sample_interval_s;
            while ts < t_new {
                if ts > step.t0 {
                    record(sink, ts, &step.eval(ts), phase);
                }
                last_sample = ts;
                ts += sample_interval_s;
            }
        }
        y = if t_new == t1 {
            step.y1
        } else {
            step.eval(t_new)
        };
        t = t_new;

        if let Some((_, ev)) = event {
            prop.restart();
            if sink.wants_samples() {
                record(sink, t, &y, phase);
                last_sample = t;
            }
            match ev {
                Ev::MoonImpact => {
                    end.status = FlightStatus::MoonImpact;
                    break;
                }
                Ev::EntryInterface => {
                    end.status = FlightStatus::EntryInterface;
                    break;
                }
                Ev::Perigee => {
                    if stop == StopAt::Perigee {
                        end.status = FlightStatus::Perigee;
                    } else {
                        end.status = FlightStatus::MissedEarth;
                        end.message = Some(format!(
                            "perigee at {:.1} km altitude, above the entry interface",
                            (position(&y).norm() - env.gravity.earth_radius_m) / 1e3
                        ));
                    }
                    break;
                }
                Ev::Ignite => {
                    let kind = burns[next].kind;
                    active = ignite(next, t, &y, &mut end);
                    phase = match active {
                        Some(_) => CisPhase::during_burn(kind),
                        None => CisPhase::after_burn(kind),
                    };
                    next += 1;
                    continue;
                }
            }
        }

        // Burn end or a timed ignition at the step's end.
        if let Some((i, te, _)) = active {
            if t >= te {
                let (ts, ys) = *end.ignitions.last().expect("an active burn has ignited");
                end.burns.push(BurnRecord {
                    kind: burns[i].kind,
                    t_start: ts,
                    t_end: t,
                    y_start: ys,
                    y_end: y,
                    dv_m_s: burns[i].dv_m_s,
                    propellant_kg: ys[MASS] - y[MASS],
                });
                active = None;
                phase = CisPhase::after_burn(burns[i].kind);
                prop.restart();
                if sink.wants_samples() {
                    record(sink, t, &y, phase);
                    last_sample = t;
                }
            }
        }
        if active.is_none() {
            if let Some(plan) = burns.get(next) {
                if let Trigger::Time(tb) = plan.trigger {
                    if t >= tb {
                        let kind = plan.kind;
                        active = ignite(next, t, &y, &mut end);
                        phase = match active {
                            Some(_) => CisPhase::during_burn(kind),
                            None => CisPhase::after_burn(kind),
                        };
                        next += 1;
                        prop.restart();
                    }
                }
            }
        }
    }
    end.t = t;
    end.y = y;
    if sink.wants_samples() && last_sample < t {
        record(sink, t, &y, phase);
    }
    end
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Ev {
    MoonImpact,
    EntryInterface,
    Ignite,
    Perigee,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Dir {
    Falling,
    Rising,
}

#[inline]
fn pos_at(step: &Step<N>, t: f64) -> Vector3<f64> {
    Vector3::new(
        step.eval_component(t, 0),
        step.eval_component(t, 1),
        step.eval_component(t, 2),
    )
}

/// The crossing of `g` in (a, b], if its end values change sign in direction `dir`. A function
/// that dips through zero and back within the step (a grazing pass) is caught by checking the
/// interpolant's midpoint too.
fn crossing<G: Fn(f64) -> f64>(g: G, a: f64, b: f64, ga: f64, gb: f64, dir: Dir) -> Option<f64> {
    let crosses = |x: f64, y: f64| match dir {
        Dir::Falling => x > 0.0 && y <= 0.0,
        Dir::Rising => x < 0.0 && y >= 0.0,
    };
    if crosses(ga, gb) {
        return Some(locate_zero(&g, a, b, ga, gb, EVENT_TIME_TOL_S));
    }
    // Grazing within one step: both ends on the "before" side but the middle across.
    let m = 0.5 * (a + b);
    let gm = g(m);
    if crosses(ga, gm) {
        return Some(locate_zero(&g, a, m, ga, gm, EVENT_TIME_TOL_S));
    }
    None
}
