//! Closed-loop bank control as the kernel sees it: a flight computer ([`BankControl`]) asked
//! for a bank command at the times it chooses, and the bank actuator of the truth model
//! ([`Actuator`]), which follows the command within a rate and an acceleration limit.
//!
//! The flight computer gets the state and the sensed aerodynamic acceleration, nothing of the
//! case's dispersions: what it knows of the vehicle and the air it brings itself (nominal
//! models), as a guidance law on board does.

/// What the flight computer's sensors tell it: the aerodynamic acceleration, split into its
/// drag (along −V) and lift parts, m/s² (accelerometers), and the bank angle and roll rate
/// the vehicle has (attitude: the law needs them to predict a slew in progress).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sensed {
    pub drag_m_s2: f64,
    pub lift_m_s2: f64,
    pub bank_rad: f64,
    pub bank_rate_rad_s: f64,
}

/// A guidance law flown by the kernel.
pub trait BankControl {
    /// The next time, at or after `t`, at which the law runs (`f64::INFINITY`: never again).
    fn next_time(&self, t: f64) -> f64;

    /// Runs the law at `t` on the state `y` (as [`crate::dynamics::entry::EntryState`]) and
    /// what is sensed; returns the bank command, rad (σ > 0 banks right).
    fn update(&mut self, t: f64, y: &crate::dynamics::entry::EntryState, sensed: Sensed) -> f64;

    /// Told once when guidance ends at drogue deploy, at `(t, y)`: lift is gone, nothing the
    /// law does from here steers (a law checks there where it is taking the capsule).
    fn finish(&mut self, _t: f64, _y: &crate::dynamics::entry::EntryState) {}
}

impl<T: BankControl + ?Sized> BankControl for &mut T {
    #[inline(always)]
    fn next_time(&self, t: f64) -> f64 {
        (**self).next_time(t)
    }

    fn update(&mut self, t: f64, y: &crate::dynamics::entry::EntryState, sensed: Sensed) -> f64 {
        (**self).update(t, y, sensed)
    }

    fn finish(&mut self, t: f64, y: &crate::dynamics::entry::EntryState) {
        (**self).finish(t, y)
    }
}

/// No guidance: the case flies its constant bank (the paper's open-loop entry).
pub(crate) struct NoControl;

impl BankControl for NoControl {
    #[inline(always)]
    fn next_time(&self, _t: f64) -> f64 {
        f64::INFINITY
    }

    fn update(&mut self, _t: f64, _y: &crate::dynamics::entry::EntryState, _s: Sensed) -> f64 {
        unreachable!("never scheduled")
    }
}

/// The bank actuator's limits and update interval.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ActuatorLimits {
    /// Largest roll rate, rad/s. Default 20°/s: Apollo's and Orion's reaction-control roll
    /// rates are of this order (Apollo's entry DAP limited roll to 20°/s).
    pub rate_rad_s: f64,
    /// Largest roll acceleration, rad/s². Default 10°/s²: a reversal of 180° then takes
    /// about 11 s, the order flown.
    pub accel_rad_s2: f64,
    /// The actuator's update interval, s: between updates the bank is held (10 Hz).
    pub tick_s: f64,
}

impl Default for ActuatorLimits {
    fn default() -> Self {
        Self {
            rate_rad_s: 20f64.to_radians(),
            accel_rad_s2: 10f64.to_radians(),
            tick_s: 0.1,
        }
    }
}

/// The truth model's bank: it slews toward the command as fast as the limits allow (the
/// time-optimal rate for the remaining angle, √(2 a |Δσ|), capped by the rate limit, reached
/// within the acceleration limit), updated every tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    pub limits: ActuatorLimits,
    pub bank_rad: f64,
    pub rate_rad_s: f64,
    pub command_rad: f64,
}

impl Actuator {
    pub fn new(limits: ActuatorLimits, bank_rad: f64) -> Self {
        Self {
            limits,
            bank_rad,
            rate_rad_s: 0.0,
            command_rad: bank_rad,
        }
    }

    /// Whether the bank still has to move.
    pub(crate) fn slewing(&self) -> bool {
        self.rate_rad_s != 0.0 || self.bank_rad != self.command_rad
    }

    /// Advances the bank by one tick of length `dt`.
    pub fn tick(&mut self, dt: f64) {
        let l = &self.limits;
        let err = self.command_rad - self.bank_rad;
        // Within what one tick at the present rate would cover, and slow enough to stop: land.
        if err.abs() <= l.accel_rad_s2 * dt * dt && self.rate_rad_s.abs() <= l.accel_rad_s2 * dt {
            self.bank_rad = self.command_rad;
            self.rate_rad_s = 0.0;
            return;
        }
        // The fastest rate r' for this tick from which the bank can still stop on the
        // command: this tick covers (r + r')·dt/2 (the trapezoid of a rate changed once a
        // tick), and stopping from r' at the acceleration limit covers r'²/(2a) more, so
        // r'²/(2a) + r'·dt/2 + r·dt/2 ≤ |Δσ| (the discrete form of √(2 a |Δσ|); leaving out
        // the r·dt/2 of the present rate overshoots every command by about 1°).
        let a = l.accel_rad_s2;
        let half = 0.5 * a * dt;
        let toward = self.rate_rad_s * err.signum();
        let room = (half * half + 2.0 * a * err.abs() - a * toward * dt).max(0.0);
        let stoppable = room.sqrt() - half;
        let want = err.signum() * stoppable.max(0.0).min(l.rate_rad_s);
        let dv = (want - self.rate_rad_s).clamp(-l.accel_rad_s2 * dt, l.accel_rad_s2 * dt);
        let new_rate = self.rate_rad_s + dv;
        self.bank_rad += 0.5 * (self.rate_rad_s + new_rate) * dt;
        self.rate_rad_s = new_rate;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reversal_respects_both_limits_and_ends_on_the_command() {
        let limits = ActuatorLimits::default();
        let mut a = Actuator::new(limits, 60f64.to_radians());
        a.command_rad = -60f64.to_radians();
        let (mut t, mut last) = (0.0, a.bank_rad);
        let mut last_rate = 0.0;
        while a.slewing() {
            a.tick(limits.tick_s);
            t += limits.tick_s;
            let rate = (a.bank_rad - last) / limits.tick_s;
            assert!(
                rate.abs() <= limits.rate_rad_s * (1.0 + 1e-12),
                "rate {rate}"
            );
            assert!(
                (a.rate_rad_s - last_rate).abs()
                    <= limits.accel_rad_s2 * limits.tick_s * (1.0 + 1e-12)
            );
            last = a.bank_rad;
            last_rate = a.rate_rad_s;
            assert!(t < 60.0, "never settles");
        }
        assert_eq!(a.bank_rad, a.command_rad);
        // Time-optimal 120° at 20°/s and 10°/s²: 2 s up to speed (20° covered), 4 s at speed
        // (80°), 2 s down (20°): 8 s; rates changed once per 0.1 s tick land within a tick.
        assert!((7.9 - 1e-9..8.1 + 1e-9).contains(&t), "{t}");
    }

    /// The bank never passes its command (a stop within the acceleration limit is always
    /// possible from rest or from a rate toward the command that the law itself reached),
    /// whatever the angle, the direction and the rate it starts with.
    #[test]
    fn no_slew_overshoots_its_command() {
        let limits = ActuatorLimits::default();
        for (from, to, rate) in [
            (0.0, 180.0, 0.0),
            (0.0, -180.0, 0.0),
            (60.0, -60.0, 0.0),
            (-170.0, 180.0, 0.0),
            (10.0, 11.0, 0.0),
            (0.0, 0.5, 0.0),
            (0.0, 90.0, 0.0),
            (30.0, 120.0, 15.0),
            (30.0, 120.0, -20.0),
            (-45.0, 45.0, 5.0),
        ] {
            let mut a = Actuator::new(limits, f64::to_radians(from));
            a.rate_rad_s = f64::to_radians(rate);
            a.command_rad = f64::to_radians(to);
            let sign = (a.command_rad - a.bank_rad).signum();
            let mut ticks = 0;
            while a.slewing() {
                a.tick(limits.tick_s);
                let past = (a.bank_rad - a.command_rad) * sign;
                assert!(
                    past <= 1e-12,
                    "{from}° -> {to}° from {rate}°/s: {past} rad past"
                );
                ticks += 1;
                assert!(ticks < 1000, "never settles");
            }
        }
    }
}
