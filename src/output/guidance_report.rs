//! The guidance part of `reentry report`: per vehicle, target and law, the miss statistics,
//! the loads, heat loads and TPS fractions, the bank reversals, the law's cost (predictions)
//! and its statuses. A campaign comparing laws has one group per law for each target, side
//! by side, on the same dispersed cases.
//!
//! Percentiles need every value of a group: they are kept as f32 (16 bytes a guided case,
//! 16 MB for a million), the only part of the report that grows with the table.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::guidance::{GuidanceLaw, GuidanceStatus};
use crate::store::cases::{CaseRecord, GuidedRecord};

/// Miss radii whose shares are reported, km.
pub const WITHIN_KM: [f64; 4] = [1.0, 2.0, 5.0, 10.0];
/// The radius whose share `reentry run` shows (one of [`WITHIN_KM`]), km.
pub const RUN_WITHIN_KM: f64 = WITHIN_KM[2];

/// One vehicle's cases flown to one target under one law.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetSummary {
    pub vehicle: String,
    pub guidance_law: GuidanceLaw,
    /// How the spec gave the target: "downrange 3000 km, crossrange 0 km" or "lat …, lon …".
    pub target: String,
    pub target_latitude_deg: f64,
    pub target_longitude_deg: f64,
    pub cases: u64,
    /// Cases with a miss (landed).
    pub landed: u64,
    pub miss_median_km: Option<f64>,
    pub miss_p95_km: Option<f64>,
    pub miss_p99_km: Option<f64>,
    pub miss_max_km: Option<f64>,
    /// Share of all the group's cases (landed or not) within each of [`WITHIN_KM`], %.
    pub within_pct: BTreeMap<String, f64>,
    pub bank_reversals_median: f64,
    pub bank_reversals_max: u64,
    /// Of the landed cases: peak entry load, g; heat load, J/cm²; TPS fraction, %.
    pub g_max_entry_median: Option<f64>,
    pub g_max_entry_p99: Option<f64>,
    pub g_max_entry_max: Option<f64>,
    pub heat_load_median_j_cm2: Option<f64>,
    pub heat_load_p99_j_cm2: Option<f64>,
    pub tps_fraction_median_pct: Option<f64>,
    pub tps_fraction_p99_pct: Option<f64>,
    /// Predictions per case, on average (the law's cost beyond the flight).
    pub predictions_mean: f64,
    /// Cases per guidance status.
    pub guidance_status: BTreeMap<&'static str, u64>,
}

/// Accumulates the guided cases of a scan.
#[derive(Default)]
pub(crate) struct GuidanceAcc {
    groups: BTreeMap<(u16, String, GuidanceLaw), Group>,
}

#[derive(Default)]
struct Group {
    latitude_deg: f64,
    longitude_deg: f64,
    cases: u64,
    misses: Vec<f32>,
    g_max: Vec<f32>,
    heat: Vec<f32>,
    tps: Vec<f32>,
    predictions: u64,
    reversals: Vec<u32>,
    status: [u64; GuidanceStatus::ALL.len()],
}

/// How a guided case's target reads in the report and the figures: "downrange 3000 km,
/// crossrange 0 km" for an along-track target, "lat …, lon …" for a point.
pub fn target_label(g: &GuidedRecord) -> String {
    match g.target_downrange_km {
        Some(d) => format!(
            "downrange {} km, crossrange {} km",
            d,
            g.target_crossrange_km.unwrap_or(0.0)
        ),
        None => format!(
            "lat {:.4} deg, lon {:.4} deg",
            g.target_latitude_deg, g.target_longitude_deg
        ),
    }
}

impl GuidanceAcc {
    pub fn add(&mut self, r: &CaseRecord) {
        let Some(g) = r.guided else { return };
        let key = target_label(&g);
        let group = self.groups.entry((r.vehicle, key, g.law)).or_default();
        group.latitude_deg = g.target_latitude_deg;
        group.longitude_deg = g.target_longitude_deg;
        group.cases += 1;
        group.predictions = group.predictions.saturating_add(g.predictions);
        if let Some(m) = g.miss_km {
            group.misses.push(m as f32);
            group.g_max.push(r.g_max_entry as f32);
            group.heat.push(r.heat_load_j_cm2 as f32);
            group.tps.push(r.tps_fraction_pct as f32);
        }
        group
            .reversals
            .push(g.bank_reversals.min(u64::from(u32::MAX)) as u32);
        group.status[g.status as usize] += 1;
    }

    /// The summaries, by vehicle (in the campaign's order), target and law.
    pub fn finish(self, vehicles: &[String]) -> Vec<TargetSummary> {
        self.groups
            .into_iter()
            .map(|((v, target, law), mut g)| {
                for xs in [&mut g.misses, &mut g.g_max, &mut g.heat, &mut g.tps] {
                    xs.sort_by(f32::total_cmp);
                }
                g.reversals.sort_unstable();
                let q = |xs: &[f32], p: f64| nearest_rank(xs, p).map(f64::from);
                let m = &g.misses;
                let pct = |p: f64| nearest_rank(m, p).map(f64::from);
                let within_pct = WITHIN_KM
                    .iter()
                    .map(|&r| {
                        let n = m.iter().filter(|&&x| f64::from(x) <= r).count();
                        (format!("{r} km"), 100.0 * n as f64 / g.cases as f64)
                    })
                    .collect();
                let guidance_status = GuidanceStatus::ALL
                    .iter()
                    .filter(|s| g.status[**s as usize] > 0)
                    .map(|s| (s.as_str(), g.status[*s as usize]))
                    .collect();
                TargetSummary {
                    vehicle: vehicles
                        .get(usize::from(v))
                        .cloned()
                        .unwrap_or_else(|| format!("vehicle {v}")),
                    guidance_law: law,
                    target,
                    target_latitude_deg: g.latitude_deg,
                    target_longitude_deg: g.longitude_deg,
                    cases: g.cases,
                    landed: m.len() as u64,
                    miss_median_km: pct(0.5),
                    miss_p95_km: pct(0.95),
                    miss_p99_km: pct(0.99),
                    miss_max_km: m.last().map(|&x| f64::from(x)),
                    within_pct,
                    bank_reversals_median: nearest_rank(&g.reversals, 0.5).map_or(0.0, f64::from),
                    bank_reversals_max: g.reversals.last().map_or(0, |&r| u64::from(r)),
                    g_max_entry_median: q(&g.g_max, 0.5),
                    g_max_entry_p99: q(&g.g_max, 0.99),
                    g_max_entry_max: g.g_max.last().map(|&x| f64::from(x)),
                    heat_load_median_j_cm2: q(&g.heat, 0.5),
                    heat_load_p99_j_cm2: q(&g.heat, 0.99),
                    tps_fraction_median_pct: q(&g.tps, 0.5),
                    tps_fraction_p99_pct: q(&g.tps, 0.99),
                    predictions_mean: g.predictions as f64 / g.cases.max(1) as f64,
                    guidance_status,
                }
            })
            .collect()
    }
}

/// The miss statistics of `groups` as a table (the `reentry run` summary of a guided
/// campaign): per vehicle, target and law, the cases, those landed, the median, 95th
/// percentile and largest miss, and the share within [`RUN_WITHIN_KM`].
pub fn miss_table(groups: &[TargetSummary]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let km = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3}"));
    let _ = writeln!(
        s,
        "miss per vehicle, target and law (km; within {RUN_WITHIN_KM} km: share of all the \
         group's cases):"
    );
    let _ = writeln!(
        s,
        "  {:<18} {:<36} {:<20} {:>6} {:>6} {:>7} {:>7} {:>7} {:>7}",
        "vehicle",
        "target",
        "law",
        "cases",
        "landed",
        "median",
        "p95",
        "max",
        format!("<={RUN_WITHIN_KM} km")
    );
    for g in groups {
        let within = g
            .within_pct
            .get(&format!("{RUN_WITHIN_KM} km"))
            .map_or("-".into(), |p| format!("{p:.1}%"));
        let _ = writeln!(
            s,
            "  {:<18} {:<36} {:<20} {:>6} {:>6} {:>7} {:>7} {:>7} {:>7}",
            g.vehicle,
            g.target,
            g.guidance_law.as_str(),
            g.cases,
            g.landed,
            km(g.miss_median_km),
            km(g.miss_p95_km),
            km(g.miss_max_km),
            within
        );
    }
    s
}

/// The nearest-rank `p`-quantile of sorted `xs`: the smallest value with at least a share `p`
/// of the values at or below it.
pub(crate) fn nearest_rank<T: Copy>(xs: &[T], p: f64) -> Option<T> {
    if xs.is_empty() {
        return None;
    }
    let rank = (p * xs.len() as f64).ceil().max(1.0) as usize;
    Some(xs[rank.min(xs.len()) - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_by_hand() {
        let xs: Vec<u32> = (1..=100).collect();
        assert_eq!(nearest_rank(&xs, 0.5), Some(50));
        assert_eq!(nearest_rank(&xs, 0.95), Some(95));
        assert_eq!(nearest_rank(&xs, 0.99), Some(99));
        assert_eq!(nearest_rank(&[7u32], 0.99), Some(7));
        assert_eq!(nearest_rank::<u32>(&[], 0.5), None);
        // Four values: the median is the second (50 % at or below it).
        assert_eq!(nearest_rank(&[1u32, 2, 3, 4], 0.5), Some(2));
    }
}
