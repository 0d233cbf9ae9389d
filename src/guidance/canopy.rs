//! The flight computer's prediction of the flight under the canopies, from drogue deploy to the
//! open mains, and the verdict every law gives at the end of guidance from it.
//!
//! Once the drogues are out there is no lift to steer with: what the capsule still flies (a few
//! kilometres) is a matter of drag alone, and the onboard models predict it well. So the one
//! honest test of whether a law brought the capsule where it meant to is made there: the
//! splashdown predicted from the state at drogue deploy, against the target. A law's own
//! convergence test earlier in the flight cannot be trusted for this: its last correction may be
//! long before the end (a long guidance cycle), taken without a check (a tracking step), or
//! overridden by the load limiter.

use crate::dynamics::entry::{
    AeroConfig, Canopy, EntryDynamics, EntryState, Planet, H, LAT, LON, V,
};
use crate::integrate::advance;
use crate::kernel::EntryVehicle;
use crate::physics::density::DensityModel;
use crate::physics::heating::Radiative;

use super::geo::central_angle;
use super::predictor_corrector::{GuidanceStatus, Target};

/// A law is `converged` when the splashdown it predicts at drogue deploy is within this of its
/// target, m. The guided footprint's own spread is ~0.6 km median; what the prediction cannot
/// see from there (the dispersed canopies' drift, the descent under the open mains) is a few
/// hundred metres, so a case on target predicts well inside this and a 5 km miss never does.
pub const CONVERGED_M: f64 = 2_000.0;

/// Where the canopies bring the capsule from `(t, y)` at drogue deploy (or later, with the
/// drogues already out): drogues to the main deploy Mach number, then the mains over their fill;
/// the near-vertical descent after it (a few hundred metres of drift) is left out. `air` is the
/// flight computer's atmosphere, `vehicle` its nominal vehicle; RK4 steps of `step_s` under the
/// drogues. Returns (latitude, longitude, time) there; None when the flight does not end
/// finite.
pub fn canopy_splash<D: DensityModel>(
    vehicle: &EntryVehicle,
    planet: Planet,
    air: &D,
    t: f64,
    y: &EntryState,
    step_s: f64,
) -> Option<(f64, f64, f64)> {
    let cd = vehicle.c_d * vehicle.reference_area_m2;
    let dynamics = |cd_area: f64, canopy: Canopy| EntryDynamics {
        planet,
        density: air,
        mass_kg: vehicle.mass_kg,
        aero: AeroConfig {
            cd_area_m2: cd_area,
            cl_area_m2: 0.0,
            cos_bank: 1.0,
            sin_bank: 0.0,
            canopy: Some(canopy),
        },
        heat_coeff: 0.0,
        radiative: Radiative::NONE,
    };
    let (mut t, mut y) = (t, *y);
    let t_end = t + 5_000.0;
    // Drogues: no lift, their drag added over their fill, to the main deploy Mach number.
    let sys = dynamics(
        cd,
        Canopy {
            deploy_time_s: t,
            cd_area_m2: vehicle.drogue.cd_area_m2,
            fill_time_s: vehicle.drogue.fill_time_s,
        },
    );
    while y[H] > 0.0 && t < t_end {
        let (_, a) = air.density_and_sound_speed(y[H]);
        if y[V] <= vehicle.main.deploy_mach * a {
            break;
        }
        y = advance(&sys, t, &y, step_s);
        t += step_s;
    }
    // Mains: their drag area grows over the fill, and the capsule is carried on during it
    // (about half a kilometre at 11 km/s entries); after it the fall is near vertical.
    let cd_mains = if vehicle.release_drogues_at_main {
        cd
    } else {
        cd + vehicle.drogue.cd_area_m2
    };
    let sys = dynamics(
        cd_mains,
        Canopy {
            deploy_time_s: t,
            cd_area_m2: vehicle.main.cd_area_m2,
            fill_time_s: vehicle.main.fill_time_s,
        },
    );
    let t_open = t + vehicle.main.fill_time_s;
    while y[H] > 0.0 && t < t_open {
        let dt = (t_open - t).min(0.2);
        y = advance(&sys, t, &y, dt);
        t += dt;
    }
    y.iter()
        .all(|x| x.is_finite())
        .then_some((y[LAT], y[LON], t))
}

/// What a law's last correction found, before the end-of-guidance check.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Correction {
    /// The law never steered (never activated).
    #[default]
    None,
    /// Its last correction met its own tolerance, or took a step it expected to.
    Met,
    /// Its command was held at a bound of its authority with the error still of one sign:
    /// full lift up still short, full lift down still long, or no lift at all.
    AtBound,
    /// Its predictions gave no usable answer (or it had no reference to fly).
    NoAnswer,
    /// It ran out of predictions with the error still over its tolerance.
    Unmet,
}

/// The end-of-guidance check: the law's prediction at drogue deploy, and what its last
/// correction found. `predicted_miss_m` is None when no check could be made (the flight ended
/// before the drogues: a skip-out, the time limit, a failure).
///
/// - `inactive`: the law never steered;
/// - `converged`: the splashdown predicted at drogue deploy is within [`CONVERGED_M`] of the
///   target;
/// - otherwise `saturated` when the last correction held the command at a bound of its
///   authority, `no_solution` when it had no usable prediction, else `not_converged` (its
///   corrections did not keep up: too long a cycle, too few predictions, the load limiter
///   overriding them, or no check at the end).
pub fn verdict(last: Correction, predicted_miss_m: Option<f64>) -> GuidanceStatus {
    if last == Correction::None {
        return GuidanceStatus::Inactive;
    }
    if predicted_miss_m.is_some_and(|m| m <= CONVERGED_M) {
        return GuidanceStatus::Converged;
    }
    match last {
        Correction::AtBound => GuidanceStatus::Saturated,
        Correction::NoAnswer => GuidanceStatus::NoSolution,
        _ => GuidanceStatus::NotConverged,
    }
}

/// The predicted miss at drogue deploy, m, of a capsule at `(t, y)` for `target`.
pub fn predicted_miss_m<D: DensityModel>(
    vehicle: &EntryVehicle,
    planet: Planet,
    air: &D,
    target: &Target,
    t: f64,
    y: &EntryState,
) -> Option<f64> {
    let (lat, lon, _) = canopy_splash(vehicle, planet, air, t, y, 1.0)?;
    Some(central_angle(lat, lon, target.latitude_rad, target.longitude_rad) * planet.radius_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_verdict_table() {
        use Correction::{AtBound, Met, NoAnswer, Unmet};
        use GuidanceStatus as S;
        let near = Some(0.5 * CONVERGED_M);
        let far = Some(10.0 * CONVERGED_M);
        let rows = [
            (Correction::None, near, S::Inactive),
            (Met, near, S::Converged),
            (Met, far, S::NotConverged),
            (Met, None, S::NotConverged),
            (AtBound, far, S::Saturated),
            (AtBound, near, S::Converged),
            (NoAnswer, far, S::NoSolution),
            (NoAnswer, None, S::NoSolution),
            (Unmet, far, S::NotConverged),
            (Unmet, Some(CONVERGED_M), S::Converged),
        ];
        for (last, miss, want) in rows {
            assert_eq!(verdict(last, miss), want, "{last:?} {miss:?}");
        }
    }
}
