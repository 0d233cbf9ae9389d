//! Running maximum of a smooth quantity along a trajectory, refined on the dense output.
//!
//! A local maximum lies where the quantity turns from rising to falling. At each step that ends
//! lower than it starts, the slope is probed just off its start, on both sides, and each side
//! that holds a maximum is refined by Brent's method on that step's dense output. Step-end
//! values are always candidates too (a maximum at a deploy event is an end value).

use crate::dynamics::entry::{H, N};
use crate::integrate::{events, Step};

/// Peak times are found to this precision, s.
// A peak's value is flat to second order: 1e-4 s off a peak 10 s wide changes it by ~1e-10.
const PEAK_TIME_TOL_S: f64 = 1e-4;

/// A falling step after a falling one is probed for a rise at its start only when it starts
/// within this fraction of the running maximum (elsewhere a rise could not reach the maximum).
const NEAR_PEAK: f64 = 0.95;
/// How far off a step end the slope probes look, as a fraction of the step.
// Wide enough to reach past the few metres by which a step cut at a kink overshoots it.
const SLOPE_PROBE: f64 = 1e-2;

#[derive(Clone, Copy, Debug)]
pub(crate) struct PeakTracker {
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
    pub(crate) fn begin_phase(&mut self) {
        self.rising = false;
    }

    fn offer(&mut self, t: f64, v: f64) {
        if v > self.value {
            self.value = v;
            self.time_s = t;
        }
    }

    /// Observes the part `[step.t0, t_end]` of `step`, whose quantity values at the ends are
    /// `(v0, v1)`; `prev` is the step before it in the same phase. `f` evaluates the quantity
    /// on a state; `kinks_m` are the altitudes (ascending) where its slope may jump.
    pub(crate) fn observe<F: Fn(f64, &crate::integrate::State<N>) -> f64>(
        &mut self,
        prev: Option<&Step<N>>,
        step: &Step<N>,
        t_end: f64,
        (v0, v1): (f64, f64),
        kinks_m: &[f64],
        f: F,
    ) {
        self.offer(step.t0, v0);
        self.offer(t_end, v1);
        if v1 < v0 {
            // The step ends lower than it starts. A maximum lies in the previous step if the
            // quantity rose through it and is still falling into this one's start, and in this
            // step if it rises out of its start: after a rise that turns right at the step
            // end, at a phase's start (a jump), or where the slope jumps up at a kink of the
            // atmosphere (the stratopause makes a second g maximum in steep entries). Each
            // side is probed just off the shared end and searched on its own, so that two
            // maxima with a kink between them are never mixed in one search. A side that
            // crosses a kink is searched whatever its probe says: a step cut at a kink ends a
            // few metres past it, where the probe may see the rise after the kink.
            let t0 = step.t0;
            let probe = SLOPE_PROBE * (t_end - t0);
            if let Some(p) = prev.filter(|_| self.rising) {
                let t = t0 - SLOPE_PROBE * (t0 - p.t0);
                if crosses_kink(p, t0, kinks_m) || f(t, &p.eval(t)) > v0 {
                    let (t, v) =
                        events::maximize_smooth(|t| f(t, &p.eval(t)), p.t0, t0, PEAK_TIME_TOL_S);
                    self.offer(t, v);
                }
            }
            let near = prev.is_none() || self.rising || v0 >= NEAR_PEAK * self.value;
            if near
                && (crosses_kink(step, t_end, kinks_m)
                    || f(t0 + probe, &step.eval(t0 + probe)) > v0)
            {
                let (t, v) =
                    events::maximize_smooth(|t| f(t, &step.eval(t)), t0, t_end, PEAK_TIME_TOL_S);
                self.offer(t, v);
            }
        }
        self.rising = v1 > v0;
    }
}

/// Whether the altitude passes one of `kinks_m` on `[step.t0, t_end]` (judged from the ends).
fn crosses_kink(step: &Step<N>, t_end: f64, kinks_m: &[f64]) -> bool {
    let z0 = step.y0[H];
    let z1 = if t_end >= step.t1() {
        step.y1[H]
    } else {
        step.eval_component(t_end, H)
    };
    let (lo, hi) = (z0.min(z1), z0.max(z1));
    let i = kinks_m.partition_point(|&k| k < lo);
    i < kinks_m.len() && kinks_m[i] <= hi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::State;

    /// A step on which component 0 is the cubic Hermite of the given end values and slopes and
    /// the altitude falls linearly from `z0` to `z1`.
    fn step(t0: f64, h: f64, q: [f64; 4], z: [f64; 2]) -> Step<N> {
        let (mut y0, mut y1, mut f0, mut f1) = (
            State::zeros(),
            State::zeros(),
            State::zeros(),
            State::zeros(),
        );
        (y0[0], f0[0], y1[0], f1[0]) = (q[0], q[1], q[2], q[3]);
        (y0[H], y1[H]) = (z[0], z[1]);
        let vz = (z[1] - z[0]) / h;
        (f0[H], f1[H]) = (vz, vz);
        Step::hermite(t0, h, y0, y1, f0, f1)
    }

    fn track(kinks_m: &[f64]) -> PeakTracker {
        // A: q = 3t − 2.5t² + 0.625t³ on [0, 2] (q(0) = 0, q'(0) = 3, q(2) = 1, q'(2) = 0.5):
        // a maximum, a minimum, and a rise into the end, as when a step ends just past a
        // kink where the slope jumps up. B: q(2) = 1, q'(2) = 0.1, q(4) = 0.5, q'(4) = −1, whose
        // own maximum (1.048) is lower than A's. The kink is at 100 m, inside A.
        let a = step(0.0, 2.0, [0.0, 3.0, 1.0, 0.5], [110.0, 99.0]);
        let b = step(2.0, 2.0, [1.0, 0.1, 0.5, -1.0], [99.0, 88.0]);
        let f = |_t: f64, s: &State<N>| s[0];
        let mut p = PeakTracker::default();
        p.observe(None, &a, a.t1(), (0.0, 1.0), kinks_m, f);
        p.observe(Some(&a), &b, b.t1(), (1.0, 0.5), kinks_m, f);
        p
    }

    #[test]
    fn a_maximum_before_a_kink_is_found_in_a_step_that_ends_rising() {
        // Hand calculation: q' = 3 − 5t + 1.875t² = 0 at t = (5 − √2.5) / 3.75.
        let t_max = (5.0 - 2.5f64.sqrt()) / 3.75;
        let q_max = 3.0 * t_max - 2.5 * t_max * t_max + 0.625 * t_max.powi(3);
        let p = track(&[100.0]);
        assert!((p.time_s - t_max).abs() < 1e-3, "t = {}", p.time_s);
        assert!((p.value - q_max).abs() < 1e-6, "{} vs {q_max}", p.value);
        // Told of no kink, the probe just before t = 2 sees the rise and A is not searched:
        // only B's lower maximum is found.
        let blind = track(&[]);
        assert!(blind.value < q_max - 0.05, "{}", blind.value);
    }
}
