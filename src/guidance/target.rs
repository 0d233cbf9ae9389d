//! Targets and misses: where the capsule is to land, and how far from it it did.

use crate::kernel::{CaseResult, EntryInterface};
use crate::physics::constants::EARTH_RADIUS_M;

use super::geo::{along_cross, bearing, central_angle, destination};
use super::predictor_corrector::{GuidanceStatus, Target};

named_enum! {
    /// The bank guidance a case flies.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
    pub enum GuidanceLaw {
        /// The constant bank of the case (the paper's open-loop entry).
        #[default]
        None = "none",
        /// The numerical predictor-corrector ([`super::PredictorCorrector`]).
        PredictorCorrector = "predictor-corrector",
        /// Apollo's entry guidance as flown ([`super::apollo::Apollo`]).
        Apollo = "apollo",
        /// A terminal-point controller on a computed reference
        /// ([`super::terminal_point::TerminalPoint`]).
        TerminalPoint = "terminal-point",
    }
}

impl Target {
    /// The point `downrange_m` along the great circle leaving `(latitude, longitude)` on the
    /// heading `heading_rad` (from east toward north, as the state's ψ), then `crossrange_m`
    /// to the right of that track at its end (negative: to the left).
    pub fn along_track(
        latitude_rad: f64,
        longitude_rad: f64,
        heading_rad: f64,
        downrange_m: f64,
        crossrange_m: f64,
    ) -> Self {
        // ψ from east toward north; a bearing from north toward east.
        let b0 = std::f64::consts::FRAC_PI_2 - heading_rad;
        let (lat, lon) = destination(
            latitude_rad,
            longitude_rad,
            b0,
            downrange_m / EARTH_RADIUS_M,
        );
        if crossrange_m == 0.0 {
            return Self {
                latitude_rad: lat,
                longitude_rad: lon,
            };
        }
        // The track's bearing at its end, then a right angle to the right.
        let back = bearing(lat, lon, latitude_rad, longitude_rad);
        let b1 = back + std::f64::consts::PI + std::f64::consts::FRAC_PI_2;
        let (lat, lon) = destination(lat, lon, b1, crossrange_m / EARTH_RADIUS_M);
        Self {
            latitude_rad: lat,
            longitude_rad: lon,
        }
    }
}

/// How a guided case ended against its target: the cases table's guidance columns.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Outcome {
    pub target_latitude_deg: f64,
    pub target_longitude_deg: f64,
    /// Great-circle distance splashdown–target (null unless landed).
    pub miss_km: Option<f64>,
    /// In the target's approach frame (the great circle from the entry point to the target):
    /// along it, positive long; across it, positive to the right.
    pub miss_downrange_km: Option<f64>,
    pub miss_crossrange_km: Option<f64>,
    pub bank_reversals: u32,
    pub guidance_status: GuidanceStatus,
    pub guidance_predictions: u64,
    /// Time the law's path limiter held its command for each limit, s (0 for a law that does
    /// not report it).
    pub limited_load_s: f64,
    pub limited_heat_rate_s: f64,
    pub limited_dynamic_pressure_s: f64,
}

impl Outcome {
    /// The outcome of a case entering at `entry` for `target`, from its results and the
    /// law's counts.
    pub fn new(
        target: Target,
        entry: &EntryInterface,
        r: &CaseResult,
        bank_reversals: u32,
        guidance_status: GuidanceStatus,
        guidance_predictions: u64,
    ) -> Self {
        let tgt = (target.latitude_rad, target.longitude_rad);
        let start = (entry.latitude_rad, entry.longitude_rad);
        let splash = r
            .splash_latitude_deg
            .zip(r.splash_longitude_deg)
            .map(|(la, lo)| (la.to_radians(), lo.to_radians()));
        let km = EARTH_RADIUS_M / 1e3;
        let (along, cross) = match splash {
            Some(p) => {
                let (at_p, xt_p) = along_cross(start, tgt, p);
                let (at_t, _) = along_cross(start, tgt, tgt);
                (Some((at_p - at_t) * km), Some(xt_p * km))
            }
            None => (None, None),
        };
        Self {
            target_latitude_deg: target.latitude_rad.to_degrees(),
            target_longitude_deg: crate::kernel::wrap_deg(target.longitude_rad.to_degrees()),
            miss_km: splash.map(|p| central_angle(p.0, p.1, tgt.0, tgt.1) * km),
            miss_downrange_km: along,
            miss_crossrange_km: cross,
            bank_reversals,
            guidance_status,
            guidance_predictions,
            limited_load_s: 0.0,
            limited_heat_rate_s: 0.0,
            limited_dynamic_pressure_s: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_target_along_and_across_the_track() {
        // Due east from (0, 0): 1000 km along the equator, then 100 km to the right (south).
        let r = EARTH_RADIUS_M;
        let t = Target::along_track(0.0, 0.0, 0.0, 1.0e6, 1.0e5);
        assert!((t.longitude_rad - 1.0e6 / r).abs() < 1e-12, "{t:?}");
        assert!((t.latitude_rad + 1.0e5 / r).abs() < 1e-12, "{t:?}");
        // Due north (ψ = 90°) to φ1 = 1000 km / R, then east (the right) by δ = 100 km / R on
        // a great circle: sin φ2 = sin φ1 cos δ (it bends back toward the equator) and
        // tan Δλ = tan δ / cos φ1 (Napier's rules for the right spherical triangle).
        let t = Target::along_track(0.0, 0.0, std::f64::consts::FRAC_PI_2, 1.0e6, 1.0e5);
        let (phi1, delta) = (1.0e6 / r, 1.0e5 / r);
        let phi2 = (phi1.sin() * delta.cos()).asin();
        let dlon = (delta.tan() / phi1.cos()).atan();
        assert!((t.latitude_rad - phi2).abs() < 1e-12, "{t:?} {phi2}");
        assert!((t.longitude_rad - dlon).abs() < 1e-12, "{t:?} {dlon}");
    }
}
