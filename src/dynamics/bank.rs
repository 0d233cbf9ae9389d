//! The bank angle as the right-hand side sees it: constant, or a slew known ahead.
//!
//! The bank actuator updates its rate once a tick (10 Hz) toward a command that is constant
//! over a guidance cycle, so the whole slew over the cycle can be worked out when the cycle
//! starts. Within a tick the rate changes linearly, so σ is quadratic there and continuous
//! (with its rate) across ticks: the integrator steps across the ticks like across any smooth
//! input, instead of ending a step at each one and dropping its carried derivative.

/// The most ticks one profile holds; a slew longer than this is continued by a new profile
/// from where this one ends (the kernel ends a step there). 32 ticks cover a 3.2 s cycle at
/// 10 Hz, and a profile stays a fixed-size value (no allocation per cycle).
pub const MAX_TICKS: usize = 32;

/// σ(t) over `[t0, t0 + n·tick]` from the bank and rate at each tick, then constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BankProfile {
    t0: f64,
    tick_s: f64,
    inv_tick: f64,
    /// From this time on the bank is `angle[n]`, still (−∞ for a constant bank).
    settled_s: f64,
    /// Where the ticks run out while the bank still moves (∞ when it settles within them).
    end_s: f64,
    n: usize,
    angle: [f64; MAX_TICKS + 1],
    rate: [f64; MAX_TICKS + 1],
    cos_end: f64,
    sin_end: f64,
}

impl BankProfile {
    /// A bank held at `bank_rad`.
    pub fn constant(bank_rad: f64) -> Self {
        let (s, c) = bank_rad.sin_cos();
        let mut angle = [0.0; MAX_TICKS + 1];
        angle[0] = bank_rad;
        Self {
            t0: f64::NEG_INFINITY,
            tick_s: 1.0,
            inv_tick: 1.0,
            settled_s: f64::NEG_INFINITY,
            end_s: f64::INFINITY,
            n: 0,
            angle,
            rate: [0.0; MAX_TICKS + 1],
            cos_end: c,
            sin_end: s,
        }
    }

    /// A slew from `bank_rad` at `rate_rad_s` at time `t0` over at most `ticks` ticks (and
    /// [`MAX_TICKS`]) `tick_s` apart, given by `next`: the bank and rate at the end of each
    /// tick in turn, `None` once the bank has settled (its last value is then held).
    pub fn slew(
        t0: f64,
        tick_s: f64,
        bank_rad: f64,
        rate_rad_s: f64,
        ticks: usize,
        mut next: impl FnMut() -> Option<(f64, f64)>,
    ) -> Self {
        let mut p = Self::constant(bank_rad);
        p.t0 = t0;
        p.tick_s = tick_s;
        p.inv_tick = 1.0 / tick_s;
        p.rate[0] = rate_rad_s;
        let mut settled = false;
        while p.n < ticks.min(MAX_TICKS) {
            let Some((a, r)) = next() else {
                settled = true;
                break;
            };
            p.n += 1;
            p.angle[p.n] = a;
            p.rate[p.n] = r;
        }
        let last = p.angle[p.n];
        (p.sin_end, p.cos_end) = last.sin_cos();
        let t_last = t0 + p.n as f64 * tick_s;
        if settled {
            p.settled_s = t_last;
        } else {
            p.settled_s = f64::INFINITY;
            p.end_s = t_last;
        }
        p
    }

    /// The time the profile runs out with the bank still moving (∞: it settles within it).
    #[inline]
    pub(crate) fn end_s(&self) -> f64 {
        self.end_s
    }

    /// The tick holding `t` and the time into it.
    #[inline]
    fn segment(&self, t: f64) -> (usize, f64) {
        let x = ((t - self.t0) * self.inv_tick).max(0.0);
        // `as` saturates: a NaN or huge x lands on the last tick.
        let k = (x as usize).min(self.n - 1);
        // Past the last tick the bank holds where the ticks left it.
        (k, (t - self.t0 - k as f64 * self.tick_s).min(self.tick_s))
    }

    /// σ at `t`, rad: on each tick σ_k + r_k τ + c_k (τ/Δ)², with c_k placing the tick's end on
    /// σ_{k+1} (the actuator's trapezoid, `Actuator::tick`).
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        if t >= self.settled_s || self.n == 0 {
            return self.angle[self.n];
        }
        let (k, tau) = self.segment(t);
        let c = self.angle[k + 1] - self.angle[k] - self.rate[k] * self.tick_s;
        let u = tau * self.inv_tick;
        self.angle[k] + self.rate[k] * tau + c * u * u
    }

    /// σ and its rate at `t`.
    pub(crate) fn angle_and_rate(&self, t: f64) -> (f64, f64) {
        if t >= self.settled_s || self.n == 0 {
            return (self.angle[self.n], 0.0);
        }
        let (k, tau) = self.segment(t);
        let c = self.angle[k + 1] - self.angle[k] - self.rate[k] * self.tick_s;
        let u = tau * self.inv_tick;
        (
            self.angle[k] + self.rate[k] * tau + c * u * u,
            self.rate[k] + 2.0 * c * u * self.inv_tick,
        )
    }

    /// (cos σ, sin σ) at `t`: the settled bank's without any trigonometry.
    #[inline(always)]
    pub(crate) fn cos_sin(&self, t: f64) -> (f64, f64) {
        if t >= self.settled_s {
            return (self.cos_end, self.sin_end);
        }
        let (s, c) = crate::physics::trig::sin_cos(self.angle(t));
        (c, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constant-acceleration slew: σ = ½ a t², exact on the quadratic pieces.
    #[test]
    fn a_uniform_acceleration_is_reproduced_between_the_ticks() {
        let (a, dt) = (0.2, 0.1);
        let mut k = 0;
        let p = BankProfile::slew(5.0, dt, 0.0, 0.0, 100, || {
            k += 1;
            let t = k as f64 * dt;
            (k <= 10).then_some((0.5 * a * t * t, a * t))
        });
        assert_eq!(p.end_s(), f64::INFINITY);
        // Up to the settling time (at it, the profile holds: rate 0).
        for i in 0..100 {
            let t = i as f64 * 0.01;
            let (s, r) = p.angle_and_rate(5.0 + t);
            assert!((s - 0.5 * a * t * t).abs() < 1e-15, "{t}: {s}");
            assert!((r - a * t).abs() < 1e-14, "{t}: {r}");
            assert_eq!(p.angle(5.0 + t), s);
        }
        // Settled after the 10th tick at σ(1 s).
        assert_eq!(p.angle(7.0), 0.5 * a);
        assert_eq!(p.angle_and_rate(7.0).1, 0.0);
        let (c, s) = p.cos_sin(9.0);
        assert_eq!((c, s), (0.1f64.cos(), 0.1f64.sin()));
    }

    #[test]
    fn a_slew_longer_than_the_profile_says_where_it_ends() {
        let p = BankProfile::slew(1.0, 0.5, 0.0, 1.0, 100, || Some((0.0, 1.0)));
        assert_eq!(p.end_s(), 1.0 + MAX_TICKS as f64 * 0.5);
        let p = BankProfile::slew(1.0, 0.5, 0.0, 1.0, 3, || Some((0.0, 1.0)));
        assert_eq!(p.end_s(), 2.5);
        let p = BankProfile::constant(0.3);
        assert_eq!(p.angle(-1e9), 0.3);
        assert_eq!(p.cos_sin(123.0), (0.3f64.cos(), 0.3f64.sin()));
    }
}
