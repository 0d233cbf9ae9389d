//! The one propagation driver: every flight (the entry kernel's case, a cislunar flight) is
//! flown by [`propagate`], as nyx's `until_event` flies a spacecraft.
//!
//! A flight says what it is made of through [`Flight`]: the system it flies now, the latest
//! time a step may reach (a scheduled **control update** or timed action, where a step must
//! end because the right-hand side changes there), the events it watches (conditions with a
//! [`Direction`](super::events::Direction), located on each step's continuous extension, the
//! earliest winning) and what each event or scheduled time does: go on, **restart** (a phase
//! change or a control update: the propagator forgets its carried derivative, and takes the
//! new phase's tolerances), or **stop**. The driver owns the loop; the flight owns its state.
//!
//! Samples leave a flight through one [`Sink`] trait, in the style of ripgrep's: `Ok(true)` to
//! go on, `Ok(false)` to end the flight there, `Err` to fail it; `&mut S` is a sink too.

use super::{IntegrationError, OdeSystem, Propagator, State, Step};

/// What a flight does next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// Fly on.
    Continue,
    /// Fly on from a discontinuity: the phase or the control input changed.
    Restart,
    /// The flight is over.
    Stop,
}

/// A flight as the driver sees it.
pub trait Flight<const N: usize> {
    type System: OdeSystem<N>;
    type Event: Copy;

    /// The system flown by the next step (its phase and control input of the moment).
    fn system(&self) -> &Self::System;

    /// Before each step, and again after a restart there: a condition already met at
    /// `(t, y)` (a deploy Mach number reached as a phase begins), the time limit.
    fn before_step(&mut self, t: f64, y: &State<N>) -> Next;

    /// The latest time the next step may reach: the next control update or timed action, or
    /// the time limit.
    fn step_limit(&self, t: f64) -> f64;

    /// The earliest event in `(t0, t1]` of `step`, if any.
    fn locate(&mut self, step: &Step<N>) -> Option<(f64, Self::Event)>;

    /// `step` was flown up to `t_end` (its end, or the event's time), reaching `y_end`: peaks,
    /// samples. `prev` is the step before it since the last restart (a peak may straddle the
    /// two).
    fn flown(&mut self, prev: Option<&Step<N>>, step: &Step<N>, t_end: f64, y_end: &State<N>);

    /// After a step: its event, or (`None`) a scheduled action due at `t`. The flight may
    /// move `(t, y)` (a closed-form segment to the end).
    fn after(&mut self, event: Option<Self::Event>, t: &mut f64, y: &mut State<N>) -> Next;

    /// The absolute tolerance after a restart, if the new phase wants another one.
    fn abs_tolerance(&self) -> Option<State<N>> {
        None
    }
}

/// Flies `flight` from `(t, y)` with `prop` until it stops; `(t, y)` is then where it stopped.
/// A propagator failure ends the flight with the error, `(t, y)` at the last good point.
// Inlined into each flight's caller, so that a step stays where the propagator put it (moving
// it into `prev` is free there, and a copy per step otherwise).
#[inline(always)]
pub fn propagate<const N: usize, F: Flight<N>, P: Propagator<N>>(
    flight: &mut F,
    prop: &mut P,
    t: &mut f64,
    y: &mut State<N>,
) -> Result<(), IntegrationError> {
    let restart = |prop: &mut P, flight: &F| {
        prop.restart();
        if let Some(atol) = flight.abs_tolerance() {
            prop.set_abs_tolerance(atol);
        }
    };
    // Two slots, used in turn: the step just flown becomes the previous one without being
    // copied (a step is some 60 numbers).
    let mut slots = [Step::default(), Step::default()];
    let mut k = 0;
    // Whether the other slot holds the step before this one since the last restart.
    let mut have_prev = false;
    loop {
        match flight.before_step(*t, y) {
            Next::Continue => {}
            Next::Restart => {
                restart(prop, flight);
                have_prev = false;
                continue;
            }
            Next::Stop => return Ok(()),
        }
        let limit = flight.step_limit(*t);
        let (a, b) = slots.split_at_mut(1);
        let (step, prev) = if k == 0 {
            (&mut a[0], &b[0])
        } else {
            (&mut b[0], &a[0])
        };
        prop.step_into(flight.system(), *t, y, limit, step)?;
        let step = &*step;
        let event = flight.locate(step);
        let (t_end, y_end) = match event {
            Some((te, _)) => (te, step.eval(te)),
            None => (step.t1(), step.y1),
        };
        flight.flown(have_prev.then_some(prev), step, t_end, &y_end);
        k = 1 - k;
        have_prev = true;
        *t = t_end;
        *y = y_end;
        match flight.after(event.map(|(_, e)| e), t, y) {
            Next::Continue => {}
            Next::Restart => {
                restart(prop, flight);
                have_prev = false;
            }
            Next::Stop => return Ok(()),
        }
    }
}

/// The earliest of the events considered on one step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Earliest<E>(Option<(f64, E)>);

impl<E: Copy> Default for Earliest<E> {
    fn default() -> Self {
        Self(None)
    }
}

impl<E: Copy> Earliest<E> {
    /// Keeps `(t, event)` if it comes before what is kept (the first considered wins a tie).
    #[inline]
    pub(crate) fn consider(&mut self, t: f64, event: E) {
        if self.0.is_none_or(|(tb, _)| t < tb) {
            self.0 = Some((t, event));
        }
    }

    /// The time kept so far, if any.
    #[inline]
    pub fn time(&self) -> Option<f64> {
        self.0.map(|(t, _)| t)
    }

    #[inline]
    pub fn get(self) -> Option<(f64, E)> {
        self.0
    }
}

/// Where a flight's samples go.
pub trait Sink<T> {
    type Error: std::fmt::Display;

    /// Whether samples are wanted at all: a flight builds none for a sink that says no.
    fn wants_samples(&self) -> bool {
        true
    }

    /// Takes one sample: `Ok(true)` to go on, `Ok(false)` to end the flight here, `Err` to
    /// fail it.
    fn record(&mut self, sample: T) -> Result<bool, Self::Error>;

    /// The next time at which the sink wants a sample between the flight's own (a flight
    /// that can builds it from its steps' dense output); infinite: the flight's own samples
    /// only (step ends and events).
    fn next_time(&self) -> f64 {
        f64::INFINITY
    }
}

impl<T, S: Sink<T> + ?Sized> Sink<T> for &mut S {
    type Error = S::Error;

    #[inline]
    fn wants_samples(&self) -> bool {
        (**self).wants_samples()
    }

    #[inline]
    fn record(&mut self, sample: T) -> Result<bool, S::Error> {
        (**self).record(sample)
    }

    #[inline]
    fn next_time(&self) -> f64 {
        (**self).next_time()
    }
}

/// Offers the sample `make` builds to `sink`, unless `verdict` already holds why the flight
/// must end (samples are built only for a sink that wants them). A sink that ends or fails
/// the flight leaves its reason in `verdict`, for the flight to stop on.
#[inline]
pub(crate) fn offer<T, S: Sink<T>>(
    sink: &mut S,
    verdict: &mut Option<String>,
    what: &str,
    make: impl FnOnce() -> T,
) {
    if verdict.is_none() && sink.wants_samples() {
        *verdict = match sink.record(make()) {
            Ok(true) => None,
            Ok(false) => Some(format!("the {what} ended the flight")),
            Err(e) => Some(format!("the {what} failed: {e}")),
        };
    }
}

/// The sink that keeps nothing and costs nothing.
impl<T> Sink<T> for () {
    type Error = std::convert::Infallible;

    #[inline]
    fn wants_samples(&self) -> bool {
        false
    }

    #[inline]
    fn record(&mut self, _sample: T) -> Result<bool, Self::Error> {
        Ok(true)
    }
}

/// Keeps every sample.
impl<T> Sink<T> for Vec<T> {
    type Error = std::convert::Infallible;

    fn record(&mut self, sample: T) -> Result<bool, Self::Error> {
        self.push(sample);
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::super::events::{locate_zero, Direction};
    use super::super::{AdaptiveSettings, DormandPrince54, Rk4};
    use super::*;

    /// y'' = −y with a force u switched by control updates: y' = v, v' = −y + u.
    struct Oscillator {
        u: f64,
    }

    impl OdeSystem<2> for Oscillator {
        fn rhs(&self, _t: f64, y: &State<2>) -> State<2> {
            State::<2>::from([y[1], -y[0] + self.u])
        }
    }

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Ev {
        /// y falls through zero.
        Zero,
    }

    /// Flies the oscillator, switching u at every multiple of `cycle` (a control schedule)
    /// and stopping at the `stop_at`-th falling zero of y.
    struct Test {
        sys: Oscillator,
        cycle: f64,
        schedule: Vec<f64>,
        updates: Vec<f64>,
        zeros: Vec<f64>,
        stop_at: usize,
        restarts: usize,
        t_max: f64,
    }

    impl Flight<2> for Test {
        type System = Oscillator;
        type Event = Ev;

        fn system(&self) -> &Oscillator {
            &self.sys
        }

        fn before_step(&mut self, t: f64, _y: &State<2>) -> Next {
            if t >= self.t_max {
                Next::Stop
            } else {
                Next::Continue
            }
        }

        fn step_limit(&self, t: f64) -> f64 {
            let next = ((t / self.cycle).floor() + 1.0) * self.cycle;
            next.min(self.t_max)
        }

        fn locate(&mut self, step: &Step<2>) -> Option<(f64, Ev)> {
            let mut e = Earliest::default();
            let (g0, g1) = (step.y0[0], step.y1[0]);
            if Direction::Falling.crosses(g0, g1) {
                let te = locate_zero(
                    |t| step.eval_component(t, 0),
                    step.t0,
                    step.t1(),
                    g0,
                    g1,
                    1e-12,
                );
                e.consider(te, Ev::Zero);
            }
            e.get()
        }

        fn flown(&mut self, _: Option<&Step<2>>, _: &Step<2>, _: f64, _: &State<2>) {}

        fn after(&mut self, event: Option<Ev>, t: &mut f64, _y: &mut State<2>) -> Next {
            if let Some(Ev::Zero) = event {
                self.zeros.push(*t);
                if self.zeros.len() == self.stop_at {
                    return Next::Stop;
                }
            }
            // A control update is due at every scheduled time reached.
            if self.schedule.first().is_some_and(|&ts| *t >= ts) {
                self.schedule.remove(0);
                self.updates.push(*t);
                self.sys.u = 0.0;
                self.restarts += 1;
                return Next::Restart;
            }
            Next::Continue
        }
    }

    fn test(cycle: f64, schedule: Vec<f64>, stop_at: usize) -> Test {
        Test {
            sys: Oscillator { u: 0.0 },
            cycle,
            schedule,
            updates: Vec::new(),
            zeros: Vec::new(),
            stop_at,
            restarts: 0,
            t_max: 100.0,
        }
    }

    #[test]
    fn events_end_the_flight_at_the_analytic_root() {
        // y = sin t falls through zero at t = π, 3π, …: the driver stops at the second.
        let mut f = test(1e9, Vec::new(), 2);
        let mut prop = DormandPrince54::new(
            AdaptiveSettings {
                rtol: 1e-11,
                ..AdaptiveSettings::default()
            },
            State::<2>::from([1e-13, 1e-13]),
        );
        let (mut t, mut y) = (0.0, State::<2>::from([0.0, 1.0]));
        propagate(&mut f, &mut prop, &mut t, &mut y).unwrap();
        let pi = std::f64::consts::PI;
        assert!((f.zeros[0] - pi).abs() < 1e-9, "{:?}", f.zeros);
        assert!((t - 3.0 * pi).abs() < 1e-9, "{t}");
        assert!(y[0].abs() < 1e-9 && (y[1] + 1.0).abs() < 1e-9, "{y:?}");
    }

    #[test]
    fn steps_end_exactly_at_control_updates() {
        // u = 1 until t = 0.75, then 0. From y = 0, v = 0: y = 1 − cos t up to 0.75, then an
        // unforced oscillation about 0 from (1 − cos 0.75, sin 0.75), so
        // y(t) = (1 − cos 0.75) cos(t − 0.75) + sin 0.75 sin(t − 0.75).
        for cycle in [0.25, 0.75] {
            let mut f = test(cycle, vec![0.75], usize::MAX);
            f.sys.u = 1.0;
            f.t_max = 3.0;
            let mut prop = Rk4::new(1e-3, 1_000_000);
            let (mut t, mut y) = (0.0, State::<2>::from([0.0, 0.0]));
            propagate(&mut f, &mut prop, &mut t, &mut y).unwrap();
            // The update lands on its time exactly, not at the end of the step across it.
            assert_eq!(f.updates, vec![0.75]);
            assert_eq!(f.restarts, 1);
            assert_eq!(t, 3.0);
            let (c, s) = (0.75f64.cos(), 0.75f64.sin());
            let exact = (1.0 - c) * (3.0f64 - 0.75).cos() + s * (3.0f64 - 0.75).sin();
            // RK4 at h = 1e-3: global error of order h⁴ = 1e-12.
            assert!(
                (y[0] - exact).abs() < 1e-10,
                "cycle {cycle}: {} vs {exact}",
                y[0]
            );
        }
    }

    #[test]
    fn sinks_stop_or_go_on() {
        struct UpTo(usize, Vec<u32>);
        impl Sink<u32> for UpTo {
            type Error = String;
            fn record(&mut self, s: u32) -> Result<bool, String> {
                if s == 99 {
                    return Err("no 99".into());
                }
                self.1.push(s);
                Ok(self.1.len() < self.0)
            }
        }
        let mut sink = UpTo(2, Vec::new());
        let by_ref: &mut dyn Sink<u32, Error = String> = &mut sink;
        assert_eq!(by_ref.record(1), Ok(true));
        // Through the blanket impl for `&mut S`.
        let mut r = &mut sink;
        assert_eq!(<&mut UpTo as Sink<u32>>::record(&mut r, 2), Ok(false));
        assert_eq!(
            <&mut UpTo as Sink<u32>>::record(&mut r, 99),
            Err("no 99".to_string())
        );
        assert!(!Sink::<u32>::wants_samples(&()));
        let mut v: Vec<u32> = Vec::new();
        assert_eq!(v.record(7), Ok(true));
        assert_eq!(v, vec![7]);
    }
}
