//! A cislunar flight as a flight of the driver (`integrate::driver`): steps of the shared
//! Dormand–Prince integrator on [`CislunarDynamics`], with burns switched on and off at
//! control updates (the integrator restarts at each, as the entry kernel does at its phase
//! changes) and events located on the step's dense output: descent through a burn's trigger altitude, the entry interface,
//! impact on the Moon, perigee passage, and the 100,000 km mark of Fig. 6.
//!
//! Nothing is allocated per step: samples go to a caller's sink, which the searches leave
//! empty (`()`).

use nalgebra::Vector3;

use crate::dynamics::cislunar::{
    position, velocity, Body, CislunarDynamics, CislunarState, Steering, Thrust, MASS, N,
};
use crate::integrate::driver::{offer, propagate, Earliest, Flight, Next, Sink};
use crate::integrate::events::{locate_zero, Direction};
use crate::integrate::{AdaptiveSettings, DormandPrince54, State, Step};
use crate::physics::ephemeris::HermiteTable;
use crate::physics::gravity::{EarthMoonGravity, MOON_RADIUS_M};

/// Events are located to this precision in time, s.
const EVENT_TIME_TOL_S: f64 = 1e-6;
/// Radius of the Moon's sphere of influence, m (Laplace: a (m_M/m_E)^(2/5) ≈ 66,100 km).
/// Perigee passages are only counted outside it (inside, the Earth distance oscillates with
/// the lunar orbit).
pub(crate) const MOON_SOI_M: f64 = 66.1e6;
/// The Fig. 6 mark: 100,000 km from the Earth's surface.
pub(crate) const FIG6_ALTITUDE_M: f64 = 1.0e8;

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

/// A flight of the spacecraft as a [`Flight`] of the driver: its burns (started by time or
/// altitude, ended by time: control updates), its events and its samples.
struct CisFlight<'a, S> {
    env: &'a Environment<'a>,
    burns: &'a [BurnPlan],
    stop: StopAt,
    sample_interval_s: f64,
    sink: S,
    sys: CislunarDynamics<'a, HermiteTable>,
    phase: CisPhase,
    /// The next planned burn.
    next: usize,
    /// The burn on: (index, end time, thrust).
    active: Option<(usize, f64, Thrust)>,
    last_sample: f64,
    sink_stop: Option<String>,
    end: FlightEnd,
}

impl<S: Sink<CisSample>> CisFlight<'_, S> {
    fn record(&mut self, t: f64, y: &CislunarState) {
        let (env, phase) = (self.env, self.phase);
        offer(&mut self.sink, &mut self.sink_stop, "sample sink", || {
            CisSample {
                t,
                y: *y,
                phase,
                moon: env.moon_state(t).0,
            }
        });
    }

    fn stopped_by_sink(&mut self) -> bool {
        let Some(why) = self.sink_stop.take() else {
            return false;
        };
        self.end.status = FlightStatus::Failed;
        self.end.message = Some(why);
        true
    }

    /// Ignites the next burn at `(t, y)`: its thrust is on until its end time (a burn of no
    /// duration is recorded at once).
    fn ignite(&mut self, t: f64, y: &CislunarState) {
        let i = self.next;
        self.next += 1;
        self.end.ignitions.push((t, *y));
        let plan = &self.burns[i];
        let thrust = plan.thrust();
        let dt = thrust.duration_for_dv(y[MASS], plan.dv_m_s);
        if dt <= 0.0 {
            self.end.burns.push(BurnRecord {
                kind: plan.kind,
                t_start: t,
                t_end: t,
                y_start: *y,
                y_end: *y,
                dv_m_s: plan.dv_m_s,
                propellant_kg: 0.0,
            });
            self.active = None;
            self.phase = CisPhase::after_burn(plan.kind);
        } else {
            self.active = Some((i, t + dt, thrust));
            self.phase = CisPhase::during_burn(plan.kind);
        }
        self.sys = self.env.dynamics(self.active.map(|a| a.2));
    }

    fn moon_distance(&self, t: f64, step: &Step<N>) -> f64 {
        (pos_at(step, t) - self.env.moon_state(t).0).norm()
    }
}

impl<'a, S: Sink<CisSample>> Flight<N> for CisFlight<'a, S> {
    type System = CislunarDynamics<'a, HermiteTable>;
    type Event = Ev;

    fn system(&self) -> &Self::System {
        &self.sys
    }

    fn before_step(&mut self, t: f64, _y: &CislunarState) -> Next {
        if self.stopped_by_sink() {
            return Next::Stop;
        }
        if t >= self.env.max_time_s {
            self.end.status = FlightStatus::TimeLimit;
            return Next::Stop;
        }
        Next::Continue
    }

    fn step_limit(&self, t: f64) -> f64 {
        let mut limit = self.env.max_time_s;
        if let Some((_, te, _)) = self.active {
            limit = limit.min(te);
        } else if let Some(plan) = self.burns.get(self.next) {
            if let Trigger::Time(tb) = plan.trigger {
                limit = limit.min(tb.max(t));
            }
        }
        limit
    }

    fn locate(&mut self, step: &Step<N>) -> Option<(f64, Ev)> {
        let (t0, t1) = (step.t0, step.t1());
        let env = self.env;
        let mut event = Earliest::default();
        let mut watch = |g: &dyn Fn(f64) -> f64, direction: Direction, ev: Ev| {
            if let Some(te) = crossing(g, t0, t1, direction) {
                event.consider(te, ev);
            }
        };
        watch(
            &|t| self.moon_distance(t, step) - MOON_RADIUS_M,
            Direction::Falling,
            Ev::MoonImpact,
        );
        if self.stop == StopAt::EntryInterface {
            let g = |t| pos_at(step, t).norm() - env.entry_radius_m;
            watch(&g, Direction::Falling, Ev::EntryInterface);
        }
        // Altitude trigger of the next burn.
        if self.active.is_none() {
            if let Some(plan) = self.burns.get(self.next) {
                if let Trigger::AltitudeBelow(h) = plan.trigger {
                    let rr = env.gravity.earth_radius_m + h;
                    watch(
                        &|t| pos_at(step, t).norm() - rr,
                        Direction::Falling,
                        Ev::Ignite,
                    );
                }
            }
        }
        // Perigee passage (outside the Moon's sphere of influence, no burn on).
        let outside_soi = self.moon_distance(t1, step) > MOON_SOI_M;
        if self.active.is_none() && outside_soi {
            let g = |t| {
                let s = step.eval(t);
                position(&s).dot(&velocity(&s))
            };
            watch(&g, Direction::Rising, Ev::Perigee);
        }
        // The 100,000 km mark (recorded, not a stop).
        if self.end.fig6_mark.is_none() && outside_soi {
            let rr = env.gravity.earth_radius_m + FIG6_ALTITUDE_M;
            let g = |t| pos_at(step, t).norm() - rr;
            if let Some(te) = crossing(&g, t0, t1, Direction::Falling) {
                if event.time().is_none_or(|tb| te <= tb) {
                    self.end.fig6_mark = Some((te, step.eval(te)));
                }
            }
        }
        event.get()
    }

    fn flown(&mut self, _: Option<&Step<N>>, step: &Step<N>, t_end: f64, _: &CislunarState) {
        self.end.steps += 1;
        if self.sink.wants_samples() {
            let mut ts = self.last_sample + self.sample_interval_s;
            while ts < t_end {
                if ts > step.t0 {
                    self.record(ts, &step.eval(ts));
                }
                self.last_sample = ts;
                ts += self.sample_interval_s;
            }
        }
    }

    fn after(&mut self, event: Option<Ev>, t: &mut f64, y: &mut CislunarState) -> Next {
        let (t, y) = (*t, *y);
        if let Some(ev) = event {
            if self.sink.wants_samples() {
                self.record(t, &y);
                self.last_sample = t;
            }
            if self.stopped_by_sink() {
                return Next::Stop;
            }
            match ev {
                Ev::MoonImpact => self.end.status = FlightStatus::MoonImpact,
                Ev::EntryInterface => self.end.status = FlightStatus::EntryInterface,
                Ev::Perigee => {
                    if self.stop == StopAt::Perigee {
                        self.end.status = FlightStatus::Perigee;
                    } else {
                        self.end.status = FlightStatus::MissedEarth;
                        self.end.message = Some(format!(
                            "perigee at {:.1} km altitude, above the entry interface",
                            (position(&y).norm() - self.env.gravity.earth_radius_m) / 1e3
                        ));
                    }
                }
                Ev::Ignite => {
                    self.ignite(t, &y);
                    return Next::Restart;
                }
            }
            return Next::Stop;
        }

        // Control updates due at the step's end: a burn's end, a timed ignition.
        let mut next = Next::Continue;
        if let Some((i, te, _)) = self.active {
            if t >= te {
                let (ts, ys) = *self
                    .end
                    .ignitions
                    .last()
                    .expect("an active burn has ignited");
                self.end.burns.push(BurnRecord {
                    kind: self.burns[i].kind,
                    t_start: ts,
                    t_end: t,
                    y_start: ys,
                    y_end: y,
                    dv_m_s: self.burns[i].dv_m_s,
                    propellant_kg: ys[MASS] - y[MASS],
                });
                self.active = None;
                self.sys = self.env.dynamics(None);
                self.phase = CisPhase::after_burn(self.burns[i].kind);
                next = Next::Restart;
                if self.sink.wants_samples() {
                    self.record(t, &y);
                    self.last_sample = t;
                }
            }
        }
        if self.active.is_none() {
            if let Some(plan) = self.burns.get(self.next) {
                if let Trigger::Time(tb) = plan.trigger {
                    if t >= tb {
                        self.ignite(t, &y);
                        next = Next::Restart;
                    }
                }
            }
        }
        if self.stopped_by_sink() {
            return Next::Stop;
        }
        next
    }
}

/// Flies from `(t0, y0)` in `phase` through the `burns` (in order) until `stop`, offering a
/// sample every `sample_interval_s` (and at every event) to `sink`.
#[allow(clippy::too_many_arguments)]
pub fn fly<S: Sink<CisSample>>(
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
    let (mut t, mut y) = (t0, y0);
    let mut f = CisFlight {
        env,
        burns,
        stop,
        sample_interval_s,
        sink,
        sys: env.dynamics(None),
        phase: phase0,
        next: 0,
        active: None,
        last_sample: f64::NEG_INFINITY,
        sink_stop: None,
        end: FlightEnd {
            status: FlightStatus::Failed,
            message: None,
            t,
            y,
            burns: Vec::with_capacity(burns.len()),
            fig6_mark: None,
            ignitions: Vec::with_capacity(burns.len()),
            steps: 0,
        },
    };
    if f.sink.wants_samples() {
        f.record(t, &y);
        f.last_sample = t;
    }
    // A burn due at the start.
    if let Some(plan) = burns.first() {
        let due = match plan.trigger {
            Trigger::Time(tb) => tb <= t,
            Trigger::AltitudeBelow(h) => position(&y).norm() <= env.gravity.earth_radius_m + h,
        };
        if due {
            f.ignite(t, &y);
        }
    }
    if let Err(e) = propagate(&mut f, &mut prop, &mut t, &mut y) {
        f.end.status = FlightStatus::Failed;
        f.end.message = Some(e.to_string());
    }
    let mut end = f.end;
    end.t = t;
    end.y = y;
    if f.sink.wants_samples() && f.last_sample < t {
        let s = CisSample {
            t,
            y,
            phase: f.phase,
            moon: env.moon_state(t).0,
        };
        // The flight is over: what the sink says of its last sample changes nothing.
        let _ = f.sink.record(s);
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

#[inline]
fn pos_at(step: &Step<N>, t: f64) -> Vector3<f64> {
    Vector3::new(
        step.eval_component(t, 0),
        step.eval_component(t, 1),
        step.eval_component(t, 2),
    )
}

/// The crossing of `g` in (a, b], if its end values change sign in `direction`. A function
/// that dips through zero and back within the step (a grazing pass) is caught by checking the
/// interpolant's midpoint too.
fn crossing(g: &dyn Fn(f64) -> f64, a: f64, b: f64, direction: Direction) -> Option<f64> {
    let (ga, gb) = (g(a), g(b));
    if direction.crosses(ga, gb) {
        return Some(locate_zero(g, a, b, ga, gb, EVENT_TIME_TOL_S));
    }
    // Grazing within one step: both ends on the "before" side but the middle across.
    let m = 0.5 * (a + b);
    let gm = g(m);
    if direction.crosses(ga, gm) {
        return Some(locate_zero(g, a, m, ga, gm, EVENT_TIME_TOL_S));
    }
    None
}
