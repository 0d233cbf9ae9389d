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

use crate::dynamics::entry::{Canopy, EntryState, Planet};
use crate::kernel::EntryVehicle;
use crate::physics::density::DensityModel;

use super::geo::central_angle;
use super::onboard::{fly_tail, Cart, Tail};
use super::predictor_corrector::{GuidanceStatus, Target};

/// A law is `converged` when the splashdown it predicts at drogue deploy is within this of its
/// target, m. The guided footprint's own spread is ~0.6 km median; what the prediction cannot
/// see from there (the dispersed canopies' drift, the descent under the open mains) is a few
/// hundred metres, so a case on target predicts well inside this and a 5 km miss never does.
pub const CONVERGED_M: f64 = 2_000.0;

/// The onboard vehicle under its canopies, as [`super::onboard::fly_tail`] flies it: the
/// flight computer's nominal vehicle in its atmosphere `air`.
pub(crate) fn onboard_tail<'a, D: DensityModel>(
    vehicle: &EntryVehicle,
    planet: Planet,
    air: &'a D,
) -> Tail<'a, D> {
    Tail {
        planet,
        air,
        mass_kg: vehicle.mass_kg,
        capsule_cd_area_m2: vehicle.c_d * vehicle.reference_area_m2,
        drogue: Canopy {
            deploy_time_s: 0.0,
            cd_area_m2: vehicle.drogue.cd_area_m2,
            fill_time_s: vehicle.drogue.fill_time_s,
        },
        main: Canopy {
            deploy_time_s: 0.0,
            cd_area_m2: vehicle.main.cd_area_m2,
            fill_time_s: vehicle.main.fill_time_s,
        },
        main_deploy_mach: vehicle.main.deploy_mach,
        release_drogues_at_main: vehicle.release_drogues_at_main,
    }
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
pub(crate) fn predicted_miss_m<D: DensityModel>(
    vehicle: &EntryVehicle,
    planet: Planet,
    air: &D,
    target: &Target,
    t: f64,
    y: &EntryState,
) -> Option<f64> {
    let tail = onboard_tail(vehicle, planet, air);
    let (lat, lon, _) = fly_tail(&tail, t, &Cart::from_state(y, &planet))?;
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
