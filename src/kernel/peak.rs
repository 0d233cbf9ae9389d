//! Running maximum of a smooth quantity along a trajectory, refined on the dense output.
//!
//! A local maximum lies between the last rising step and the first falling one, so each
//! rise-to-fall turn is refined by golden-section search over those two steps. Step-end values
//! are always candidates too (a maximum at a deploy event is an end value).

use crate::dynamics::entry::N;
use crate::integrate::{events, Step};

/// Peak times are found to this precision, s.
// A peak's value is flat to second order: 1e-4 s off a peak 10 s wide changes it by ~1e-10.
const PEAK_TIME_TOL_S: f64 = 1e-4;

#[derive(Clone, Copy, Debug)]
pub struct PeakTracker {
    pub value: f64,
    pub time_s: f64,
    rising: bool,
}

impl Default for PeakTracker {
    fn default() -> Self {
        Self {
            value: 0.0,
            time_s: 0.0,
            rising: false,
        }
    }
}

impl PeakTracker {
    /// A new phase starts: the quantity may jump, so forget the trend.
    pub fn begin_phase(&mut self) {
        self.rising = false;
    }

    fn offer(&mut self, t: f64, v: f64) {
        if v > self.value {
            self.value = v;
            self.time_s = t;
        }
    }

    /// Observes the part `[step.t0, t_end]` of `step`, whose quantity values at the ends are
    /// `v0`, `v1`; `prev` is the step before it in the same phase. `f` evaluates the quantity
    /// on a state.
    pub fn observe<F: Fn(f64, &crate::integrate::State<N>) -> f64>(
        &mut self,
        prev: Option<&Step<N>>,
        step: &Step<N>,
        t_end: f64,
        v0: f64,
        v1: f64,
        f: F,
    ) {
        self.offer(step.t0, v0);
        self.offer(t_end, v1);
        // Refine only at a turn (or on a phase's first step, whose start may be a jump).
        if v1 < v0 && (self.rising || prev.is_none()) {
            let start = match prev {
                Some(p) if self.rising => p.t0,
                _ => step.t0,
            };
            let eval = |t: f64| {
                let s = match prev {
                    Some(p) if t < step.t0 => p,
                    _ => step,
                };
                f(t, &s.eval(t))
            };
            let (t, v) = events::maximize(eval, start, t_end, PEAK_TIME_TOL_S);
            self.offer(t, v);
        }
        self.rising = v1 > v0;
    }
}
