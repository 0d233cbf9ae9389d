//! What every law shares: the lateral logic (the bank's sign, its reversals), the frame of a
//! negative-lift trim, the load its limiter holds, and its cycle.

use crate::dynamics::entry::{EntryState, Planet, LAT, LON, PSI, V};
use crate::kernel::control::Sensed;
use crate::kernel::EntryVehicle;
use crate::physics::constants::G0_M_S2;

use super::geo::{bearing, central_angle, wrap_pi};
use super::onboard::Cart;
use super::predictor_corrector::{GuidanceSettings, Target};

/// The lateral logic: the bank's sign. The crossrange is the target's angular distance from
/// the great circle the velocity points along, χ = asin(sin d · sin Δψ) (d the range to go,
/// Δψ the heading error); σ's sign flips (a bank reversal) when |χ| leaves a deadband that
/// narrows linearly with speed, from `deadband_high_rad` at 11 km/s to `deadband_low_rad` at
/// the end speed, in the shape of the law's [`Corridor`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Lateral {
    pub sign: f64,
    pub reversals: u32,
    corridor: Corridor,
}

/// How the deadband narrows between entry speed and the end speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Corridor {
    /// Linearly in speed: the predictor-corrector's, whose predictions fly the reversals.
    Linear,
    /// As the square of speed, as Apollo's corridor (a constant times V² plus a bias): its
    /// banks stay near the reference's 80°, whose lift is mostly sideways, so a linear
    /// corridor leaves its last reversal too late to null the crossrange (5.6 km at
    /// 4,500 km, against 0.9 km with this one).
    Quadratic,
}

impl Lateral {
    /// Starting with the sign of `bank_rad`.
    pub fn new(bank_rad: f64, corridor: Corridor) -> Self {
        Self {
            sign: if bank_rad < 0.0 { -1.0 } else { 1.0 },
            reversals: 0,
            corridor,
        }
    }

    /// The sign for the instantaneous crossrange: the target against the great circle of the
    /// Earth-relative velocity.
    pub fn update(&mut self, s: &GuidanceSettings, target: &Target, y: &EntryState) {
        self.steer_on(s, y, relative_crossrange(target, y));
    }

    /// The sign for the crossrange of the target where it will be when the capsule gets there:
    /// above [`INERTIAL_MIN_SPEED_M_S`] of inertial speed, the target rotated with the Earth
    /// over the predicted time to go `t_go_s` against the plane of the inertial velocity (which
    /// a vacuum arc keeps, while the Earth turns under it); below, the instantaneous one.
    /// Apollo's flight program did the same (TARGETNG: the target vector advanced by the Earth's
    /// rate over the time to go, LATANG = RT · UNI, relative velocity below VMIN).
    pub(crate) fn update_predicted(
        &mut self,
        s: &GuidanceSettings,
        target: &Target,
        y: &EntryState,
        planet: &Planet,
        t_go_s: f64,
    ) {
        let chi = predicted_crossrange(target, y, planet, t_go_s)
            .unwrap_or_else(|| relative_crossrange(target, y));
        self.steer_on(s, y, chi);
    }

    fn steer_on(&mut self, s: &GuidanceSettings, y: &EntryState, chi: f64) {
        let frac = ((y[V] - s.end_speed_m_s) / (11_000.0 - s.end_speed_m_s)).clamp(0.0, 1.0);
        let frac = match self.corridor {
            Corridor::Linear => frac,
            Corridor::Quadratic => frac * frac,
        };
        let deadband = s.deadband_low_rad + (s.deadband_high_rad - s.deadband_low_rad) * frac;
        // σ > 0 turns right (toward larger bearings).
        let want = if chi > deadband {
            1.0
        } else if chi < -deadband {
            -1.0
        } else {
            self.sign
        };
        if want != self.sign {
            self.sign = want;
            self.reversals += 1;
        }
    }
}

/// Above this inertial speed the lateral logic works in the inertial frame, m/s (Apollo's VMIN,
/// half the circular speed: below it the Earth's ω r is too large a part of the inertial
/// velocity for its plane to say where the capsule is going over the ground).
pub(super) const INERTIAL_MIN_SPEED_M_S: f64 = 3_927.0;

/// The target's angular distance from the great circle of the Earth-relative velocity,
/// positive to the right, rad.
fn relative_crossrange(target: &Target, y: &EntryState) -> f64 {
    let (tl, tn) = (target.latitude_rad, target.longitude_rad);
    let to_target = bearing(y[LAT], y[LON], tl, tn);
    // ψ is measured from east toward north; a bearing from north toward east.
    let heading = std::f64::consts::FRAC_PI_2 - y[PSI];
    let d = central_angle(y[LAT], y[LON], tl, tn);
    (d.sin() * wrap_pi(to_target - heading).sin()).asin()
}

/// The angular distance of the target, advanced with the Earth's rotation by `t_go_s`, from
/// the plane of the inertial velocity, positive to the right, rad; None below
/// [`INERTIAL_MIN_SPEED_M_S`]. Vectors in the Earth-fixed frame of this instant (z the axis).
fn predicted_crossrange(
    target: &Target,
    y: &EntryState,
    planet: &Planet,
    t_go_s: f64,
) -> Option<f64> {
    let c = Cart::from_state(y, planet);
    // The inertial velocity: the Earth-relative one plus the ground's ω × r.
    let w = planet.omega_rad_s;
    let v = [c.v[0] - w * c.r[1], c.v[1] + w * c.r[0], c.v[2]];
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if speed.is_nan() || speed < INERTIAL_MIN_SPEED_M_S {
        return None;
    }
    // The plane's normal r × v points to the left of the motion.
    let r = c.r;
    let n = [
        r[1] * v[2] - r[2] * v[1],
        r[2] * v[0] - r[0] * v[2],
        r[0] * v[1] - r[1] * v[0],
    ];
    let nn = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let lon = target.longitude_rad + planet.omega_rad_s * t_go_s.max(0.0);
    let (st, ct) = target.latitude_rad.sin_cos();
    let (so, co) = lon.sin_cos();
    let t = [ct * co, ct * so, st];
    let left = (t[0] * n[0] + t[1] * n[1] + t[2] * n[2]) / nn;
    Some(-left.clamp(-1.0, 1.0).asin())
}

/// A vehicle trimmed with negative lift (C_L < 0) is steered in the frame of its lift vector:
/// the law's bank is the vehicle's plus `roll` = 180°, so that 0° is lift up for it too.
/// Returns `roll` (0 for a positive trim) and makes `vehicle`'s C_L positive.
pub(super) fn lift_frame(vehicle: &mut EntryVehicle) -> f64 {
    let roll = if vehicle.c_l < 0.0 {
        std::f64::consts::PI
    } else {
        0.0
    };
    vehicle.c_l = vehicle.c_l.abs();
    roll
}

/// Runs `steer` (a law's cycle in its own frame) and returns the vehicle's bank command: the
/// one nearest its present bank, so that a reversal rolls through lift up, the short way.
pub(super) fn steer_in_lift_frame(
    roll: f64,
    sensed: Sensed,
    steer: impl FnOnce(Sensed) -> f64,
) -> f64 {
    if roll == 0.0 {
        return steer(sensed);
    }
    let now = sensed.bank_rad;
    let law = steer(Sensed {
        bank_rad: wrap_pi(now - roll),
        ..sensed
    });
    now + wrap_pi(law + roll - now)
}

/// The load a law's limiter holds, m/s²: `g_limiter_fraction` of the campaign's g limit
/// `g_limit_g` (infinite, no limiter, when the share is 0 or the limit is infinite).
pub(super) fn load_limit_m_s2(settings: &GuidanceSettings, g_limit_g: f64) -> f64 {
    let share = settings.g_limiter_fraction;
    if share > 0.0 && g_limit_g.is_finite() {
        share * g_limit_g * G0_M_S2
    } else {
        f64::INFINITY
    }
}

/// When a law that last ran at `last_run` (−∞: never) runs next, at or after `t`: every
/// `cycle_s`, the first one a cycle after it is first asked.
pub(super) fn next_cycle(last_run: f64, cycle_s: f64, t: f64) -> f64 {
    if last_run.is_finite() {
        (last_run + cycle_s).max(t)
    } else {
        t + cycle_s
    }
}
