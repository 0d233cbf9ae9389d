//! `reentry report`: a campaign's per-vehicle summary from its `cases` table alone.
//!
//! One pass over the parts ([`CasesTable::scan`]), one small accumulator per vehicle: case
//! and status counts, survivable and over-limit counts, the best survivable case (lowest
//! `tps_fraction_pct`, ties to the lower `case_id`), the survivable TPS mean and maximum,
//! and the case nearest to the paper's flown entry. Memory does not grow with the table.
//!
//! Beside our numbers the report prints the paper's headline: the truncated sphere is best
//! at 14.65 % TPS mass fraction, the ranking is truncated sphere < 60° cone < 45° cone, and
//! the entry flown was α = −3.52°, γ = −6.13°, ending at 15.19 % (splashdown 5.74° N,
//! 148.44° E). The ranking we print is computed from the table, never assumed.
//!
//! It does so only for a campaign that is the paper's study or a variation of it, by the rule
//! of [`crate::output::study`] (unguided, the three vehicles, an α–γ design containing the
//! flown entry, the paper's entry and 9 g criterion, no dispersions but about the flown entry).
//! For any other campaign `paper_study` says why not, and the JSON's `paper`, `ours` and every
//! vehicle's `nearest_to_paper_flown_case` are null. The case nearest the flown entry is
//! offered only when it is within half a step of the paper's grid of it in α and in γ
//! ([`study::near_flown_entry`]); else `ours.nearest_offset` says how far the nearest is.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::output::error::Result;
use serde::Serialize;

use super::guidance_report::{GuidanceAcc, TargetSummary, WITHIN_KM};
use super::study::{self, PaperStudy};
use crate::campaign::spec::Design;
use crate::store::cases::{CaseRecord, CasesTable};
use crate::store::status::{StatusCounts, Verdict};

pub use super::study::paper;

/// One case as the report shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseSummary {
    pub case_id: u64,
    pub alpha_deg: f64,
    pub gamma_deg: f64,
    pub status: &'static str,
    pub survivable: bool,
    pub tps_fraction_pct: f64,
    pub heat_load_j_cm2: f64,
    pub g_max_entry: f64,
    pub peak_heat_rate_w_cm2: f64,
}

impl CaseSummary {
    fn of(r: &CaseRecord) -> Self {
        Self {
            case_id: r.case_id,
            alpha_deg: r.alpha_deg,
            gamma_deg: r.gamma_deg,
            status: r.status.as_str(),
            survivable: r.survivable,
            tps_fraction_pct: r.tps_fraction_pct,
            heat_load_j_cm2: r.heat_load_j_cm2,
            g_max_entry: r.g_max_entry,
            peak_heat_rate_w_cm2: r.peak_heat_rate_w_cm2,
        }
    }
}

/// The summary of one vehicle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VehicleSummary {
    pub vehicle: String,
    pub cases: u64,
    pub status_counts: StatusCounts,
    /// Landed with `g_max_entry` below the limit (the table's `survivable` column).
    pub survivable: u64,
    /// `g_max_entry >= g_limit`, whatever the status.
    pub over_g_limit: u64,
    /// Lowest `tps_fraction_pct` among survivable cases (ties: lower case_id).
    pub best: Option<CaseSummary>,
    /// Mean and largest `tps_fraction_pct` over the survivable cases.
    pub survivable_tps_mean_pct: Option<f64>,
    pub survivable_tps_max_pct: Option<f64>,
    /// The case whose design (α, γ) is nearest (in degrees) to the paper's flown entry
    /// α = −3.52°, γ = −6.13° (ties: lower case_id; on a grid the nearest level of each), for
    /// the paper's α–γ study only and only when near it ([`study::near_flown_entry`]).
    pub nearest_to_paper_flown_case: Option<CaseSummary>,
}

/// One place of the ranking.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RankEntry {
    pub rank: usize,
    pub vehicle: String,
    pub best_tps_fraction_pct: f64,
}

/// The paper's headline numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperHeadline {
    pub best_truncated_sphere_tps_pct: f64,
    pub ranking: Vec<String>,
    pub flown_vehicle: String,
    pub flown_alpha_deg: f64,
    pub flown_gamma_deg: f64,
    pub flown_tps_pct: f64,
    pub flown_splash_latitude_deg: f64,
    pub flown_splash_longitude_deg: f64,
}

impl Default for PaperHeadline {
    fn default() -> Self {
        Self {
            best_truncated_sphere_tps_pct: paper::BEST_TRUNCATED_SPHERE_TPS_PCT,
            ranking: paper::RANKING.iter().map(|s| s.to_string()).collect(),
            flown_vehicle: paper::FLOWN_VEHICLE.into(),
            flown_alpha_deg: paper::FLOWN_ALPHA_DEG,
            flown_gamma_deg: paper::FLOWN_GAMMA_DEG,
            flown_tps_pct: paper::FLOWN_TPS_PCT,
            flown_splash_latitude_deg: paper::FLOWN_SPLASH_LATITUDE_DEG,
            flown_splash_longitude_deg: paper::FLOWN_SPLASH_LONGITUDE_DEG,
        }
    }
}

/// Our numbers for the paper's headline (a campaign that is the paper's study only).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Our best survivable truncated-sphere TPS (None without a survivable case, and for
    /// dispersions about the flown entry, which fly no α–γ map to find a best on).
    pub best_truncated_sphere_tps_pct: Option<f64>,
    /// Our ranking of the paper's vehicles (those with a survivable case, best first; empty
    /// for dispersions about the flown entry).
    pub ranking_of_paper_vehicles: Vec<String>,
    /// Whether that ranking is the paper's (None unless all three have a survivable case).
    pub ranking_matches_paper: Option<bool>,
    /// Our case nearest to the paper's flown entry, for the paper's vehicle, when near it.
    pub nearest_to_paper_flown_case: Option<CaseSummary>,
    /// How far the nearest design point is from the flown entry (the α–γ map).
    pub nearest_offset: Option<Offset>,
    /// The paper's vehicle's cases dispersed about the flown entry (that form only).
    pub dispersed_at_flown_entry: Option<DispersedSummary>,
}

/// A design point's distance from the paper's flown entry, in each angle, deg.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Offset {
    pub alpha_deg: f64,
    pub gamma_deg: f64,
}

/// The flown vehicle's cases of a campaign dispersed about the flown entry.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DispersedSummary {
    pub cases: u64,
    pub landed: u64,
    pub survivable: u64,
    pub over_g_limit: u64,
    pub survivable_tps_mean_pct: Option<f64>,
    pub survivable_tps_max_pct: Option<f64>,
}

/// The whole report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    pub campaign: String,
    pub dir: PathBuf,
    pub spec_hash: Option<String>,
    pub design: Option<&'static str>,
    pub g_limit: f64,
    pub parts: usize,
    pub rows: u64,
    /// From `campaign.json`.
    pub expected_rows: Option<u64>,
    /// Whether `reentry status` calls the directory complete (every batch verified, nothing
    /// out of place).
    pub complete: Option<bool>,
    /// What is missing or damaged, when the report was asked for with `--allow-incomplete`
    /// (only verified parts are summarised).
    pub missing: Option<String>,
    pub vehicles: Vec<VehicleSummary>,
    /// Vehicles with a survivable case, by best TPS (lowest first; ties by name).
    pub ranking: Vec<RankEntry>,
    pub no_survivable_case: Vec<String>,
    /// The guided cases per vehicle and target (empty when no case was guided).
    pub guidance: Vec<TargetSummary>,
    /// Whether the campaign is the paper's study, in which form and with which variations,
    /// or why not ([`study::paper_study`]).
    pub paper_study: PaperStudy,
    /// The paper's headline and ours beside it: null unless the campaign is the paper's study.
    pub paper: Option<PaperHeadline>,
    pub ours: Option<Comparison>,
    /// Wall time of the scan, s (not part of the JSON).
    #[serde(skip)]
    pub scan_seconds: f64,
}

#[derive(Default)]
struct Acc {
    cases: u64,
    status: StatusCounts,
    survivable: u64,
    over_g: u64,
    best: Option<CaseRecord>,
    tps_sum: f64,
    tps_max: f64,
    nearest: Option<(f64, CaseRecord)>,
}

impl Acc {
    fn add(&mut self, r: &CaseRecord, g_limit: f64) {
        self.cases += 1;
        self.status.add(r.status);
        if r.g_max_entry >= g_limit {
            self.over_g += 1;
        }
        if r.survivable {
            self.survivable += 1;
            self.tps_sum += r.tps_fraction_pct;
            self.tps_max = if self.survivable == 1 {
                r.tps_fraction_pct
            } else {
                self.tps_max.max(r.tps_fraction_pct)
            };
            if self
                .best
                .is_none_or(|b| (r.tps_fraction_pct, r.case_id) < (b.tps_fraction_pct, b.case_id))
            {
                self.best = Some(*r);
            }
        }
        let d = (r.alpha_deg - paper::FLOWN_ALPHA_DEG).hypot(r.gamma_deg - paper::FLOWN_GAMMA_DEG);
        if self
            .nearest
            .is_none_or(|(bd, b)| (d, r.case_id) < (bd, b.case_id))
        {
            self.nearest = Some((d, *r));
        }
    }
}

fn design_name(d: Design) -> &'static str {
    match d {
        Design::Grid => "grid",
        Design::MonteCarlo { .. } => "monte-carlo",
        Design::LatinHypercube { .. } => "latin-hypercube",
        Design::Sobol { .. } => "sobol",
    }
}

/// Reads the verified campaign in `dir` once and summarises it. A directory `reentry status`
/// would not call complete is refused unless `allow_incomplete`.
pub fn build_report(dir: &Path, allow_incomplete: bool) -> Result<Report> {
    let start = Instant::now();
    let table = CasesTable::open(dir, allow_incomplete)?;
    let g_limit = table.g_limit();
    let mut accs: Vec<Acc> = Vec::new();
    let mut guided = GuidanceAcc::default();
    let stats = table.scan(false, |rows, vehicles| {
        if accs.len() < vehicles.len() {
            accs.resize_with(vehicles.len(), Acc::default);
        }
        for r in rows {
            accs[usize::from(r.vehicle)].add(r, g_limit);
            guided.add(r);
        }
        Ok(())
    })?;
    accs.resize_with(table.vehicles.len(), Acc::default);
    let scan_seconds = start.elapsed().as_secs_f64();

    let paper_study = study::paper_study(table.spec.as_ref());
    let map = matches!(paper_study, PaperStudy::Map { .. });
    let near = |r: &CaseRecord| map && study::near_flown_entry(r.alpha_deg, r.gamma_deg);
    let vehicles: Vec<VehicleSummary> = table
        .vehicles
        .iter()
        .zip(&accs)
        .filter(|(_, a)| a.cases > 0)
        .map(|(name, a)| VehicleSummary {
            vehicle: name.clone(),
            cases: a.cases,
            status_counts: a.status,
            survivable: a.survivable,
            over_g_limit: a.over_g,
            best: a.best.as_ref().map(CaseSummary::of),
            survivable_tps_mean_pct: (a.survivable > 0).then(|| a.tps_sum / a.survivable as f64),
            survivable_tps_max_pct: (a.survivable > 0).then_some(a.tps_max),
            nearest_to_paper_flown_case: a
                .nearest
                .as_ref()
                .filter(|(_, r)| near(r))
                .map(|(_, r)| CaseSummary::of(r)),
        })
        .collect();

    let mut ranked: Vec<&VehicleSummary> = vehicles.iter().filter(|v| v.best.is_some()).collect();
    ranked.sort_by(|a, b| {
        let (ta, tb) = (best_tps(a), best_tps(b));
        ta.total_cmp(&tb).then_with(|| a.vehicle.cmp(&b.vehicle))
    });
    let ranking: Vec<RankEntry> = ranked
        .iter()
        .enumerate()
        .map(|(i, v)| RankEntry {
            rank: i + 1,
            vehicle: v.vehicle.clone(),
            best_tps_fraction_pct: best_tps(v),
        })
        .collect();
    let no_survivable_case = vehicles
        .iter()
        .filter(|v| v.best.is_none())
        .map(|v| v.vehicle.clone())
        .collect();

    let ranking_of_paper_vehicles: Vec<String> = ranking
        .iter()
        .filter(|r| paper::RANKING.contains(&r.vehicle.as_str()))
        .map(|r| r.vehicle.clone())
        .collect();
    let ranking_matches_paper = (ranking_of_paper_vehicles.len() == paper::RANKING.len())
        .then(|| ranking_of_paper_vehicles.iter().eq(paper::RANKING.iter()));
    let flown = vehicles.iter().find(|v| v.vehicle == paper::FLOWN_VEHICLE);
    let flown_acc = table
        .vehicles
        .iter()
        .position(|v| v == paper::FLOWN_VEHICLE)
        .and_then(|i| accs.get(i));
    let ours = match paper_study {
        PaperStudy::Map { .. } => Some(Comparison {
            best_truncated_sphere_tps_pct: flown
                .and_then(|v| v.best.as_ref())
                .map(|b| b.tps_fraction_pct),
            ranking_of_paper_vehicles,
            ranking_matches_paper,
            nearest_to_paper_flown_case: flown.and_then(|v| v.nearest_to_paper_flown_case.clone()),
            nearest_offset: flown_acc.and_then(|a| a.nearest).map(|(_, r)| Offset {
                alpha_deg: (r.alpha_deg - paper::FLOWN_ALPHA_DEG).abs(),
                gamma_deg: (r.gamma_deg - paper::FLOWN_GAMMA_DEG).abs(),
            }),
            dispersed_at_flown_entry: None,
        }),
        PaperStudy::FlownEntry { .. } => Some(Comparison {
            best_truncated_sphere_tps_pct: None,
            ranking_of_paper_vehicles: Vec::new(),
            ranking_matches_paper: None,
            nearest_to_paper_flown_case: None,
            nearest_offset: None,
            dispersed_at_flown_entry: flown.map(|v| DispersedSummary {
                cases: v.cases,
                landed: v.status_counts.landed,
                survivable: v.survivable,
                over_g_limit: v.over_g_limit,
                survivable_tps_mean_pct: v.survivable_tps_mean_pct,
                survivable_tps_max_pct: v.survivable_tps_max_pct,
            }),
        }),
        PaperStudy::Other { .. } => None,
    };

    let expected_rows = Some(table.identity.total_cases);
    let complete = table.status.verdict != Verdict::Incomplete;
    Ok(Report {
        campaign: table.campaign_name(),
        dir: dir.to_path_buf(),
        spec_hash: table
            .metadata
            .get(crate::store::cases::SPEC_HASH_KEY)
            .cloned(),
        design: table.spec.as_ref().map(|s| design_name(s.design)),
        g_limit,
        parts: stats.parts,
        rows: stats.rows,
        expected_rows,
        complete: Some(complete),
        missing: (!complete).then(|| table.status.missing_summary()),
        vehicles,
        ranking,
        no_survivable_case,
        guidance: guided.finish(&table.vehicles),
        paper: ours.is_some().then(PaperHeadline::default),
        paper_study,
        ours,
        scan_seconds,
    })
}

fn best_tps(v: &VehicleSummary) -> f64 {
    v.best
        .as_ref()
        .map_or(f64::INFINITY, |b| b.tps_fraction_pct)
}

impl Report {
    /// The report as pretty JSON (the `--json` output).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report serialises")
    }

    /// The report as aligned text (the default output).
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = self.write_text(&mut s);
        s
    }

    fn write_guidance(&self, s: &mut String) -> std::fmt::Result {
        writeln!(s, "guided cases per vehicle, target and law (miss in km):")?;
        let within: Vec<String> = WITHIN_KM.iter().map(|r| format!("<={r}")).collect();
        writeln!(
            s,
            "  {:<18} {:<36} {:<20} {:>6} {:>6} {:>7} {:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>6} {:>5}",
            "vehicle",
            "target",
            "law",
            "cases",
            "landed",
            "median",
            "p95",
            "p99",
            "max",
            within[0],
            within[1],
            within[2],
            within[3],
            "revs"
        )?;
        let km = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3}"));
        let num = |x: Option<f64>, d: usize| x.map_or("-".to_string(), |x| format!("{x:.d$}"));
        for g in &self.guidance {
            let w: Vec<String> = WITHIN_KM
                .iter()
                .map(|r| format!("{:.1}%", g.within_pct[&format!("{r} km")]))
                .collect();
            writeln!(
                s,
                "  {:<18} {:<36} {:<20} {:>6} {:>6} {:>7} {:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>6} {:>5}",
                g.vehicle,
                g.target,
                g.guidance_law.as_str(),
                g.cases,
                g.landed,
                km(g.miss_median_km),
                km(g.miss_p95_km),
                km(g.miss_p99_km),
                km(g.miss_max_km),
                w[0],
                w[1],
                w[2],
                w[3],
                g.bank_reversals_median
            )?;
            writeln!(
                s,
                "  {:<18} g_max_entry median {} p99 {} max {} g; heat load median {} p99 {} \
                 J/cm²; TPS median {} p99 {} %; {:.1} predictions a case",
                "",
                num(g.g_max_entry_median, 2),
                num(g.g_max_entry_p99, 2),
                num(g.g_max_entry_max, 2),
                num(g.heat_load_median_j_cm2, 0),
                num(g.heat_load_p99_j_cm2, 0),
                num(g.tps_fraction_median_pct, 2),
                num(g.tps_fraction_p99_pct, 2),
                g.predictions_mean
            )?;
            let statuses: Vec<String> = g
                .guidance_status
                .iter()
                .map(|(k, n)| format!("{k} {n}"))
                .collect();
            writeln!(
                s,
                "  {:<18} guidance status: {}; bank reversals at most {}",
                "",
                statuses.join(", "),
                g.bank_reversals_max
            )?;
        }
        writeln!(s)
    }

    fn write_text(&self, s: &mut String) -> std::fmt::Result {
        writeln!(s, "campaign    {} ({})", self.campaign, self.dir.display())?;
        let completeness = match (self.expected_rows, self.complete, &self.missing) {
            (Some(n), Some(true), _) => format!("complete ({n} cases, every part verified)"),
            (Some(n), _, Some(m)) => format!(
                "INCOMPLETE: {} of {n} cases in verified parts ({m}); only those are summarised",
                self.rows
            ),
            (Some(n), _, None) => format!("INCOMPLETE: {} of {n} cases", self.rows),
            (None, _, _) => "expected case count unknown".into(),
        };
        writeln!(
            s,
            "table       {} rows in {} parts, read in {:.2} s; {completeness}",
            self.rows, self.parts, self.scan_seconds
        )?;
        writeln!(
            s,
            "design      {}; survivable = landed and g_max_entry < {} g",
            self.design.unwrap_or("unknown"),
            self.g_limit
        )?;
        writeln!(s)?;
        writeln!(s, "cases per vehicle and status:")?;
        writeln!(
            s,
            "  {:<20} {:>8} {:>8} {:>8} {:>10} {:>7} {:>10} {:>12}",
            "vehicle",
            "cases",
            "landed",
            "skip_out",
            "time_limit",
            "failed",
            "survivable",
            "over_g_limit"
        )?;
        for v in &self.vehicles {
            let c = v.status_counts;
            writeln!(
                s,
                "  {:<20} {:>8} {:>8} {:>8} {:>10} {:>7} {:>10} {:>12}",
                v.vehicle,
                v.cases,
                c.landed,
                c.skip_out,
                c.time_limit,
                c.failed,
                v.survivable,
                v.over_g_limit
            )?;
        }
        writeln!(s)?;
        if !self.guidance.is_empty() {
            self.write_guidance(s)?;
        }
        writeln!(
            s,
            "best survivable case per vehicle (lowest TPS mass fraction):"
        )?;
        writeln!(
            s,
            "  {:<20} {:>8} {:>9} {:>9} {:>8} {:>12} {:>9} {:>13}",
            "vehicle",
            "case_id",
            "alpha_deg",
            "gamma_deg",
            "tps_pct",
            "heat_J_cm2",
            "g_entry",
            "q_peak_W_cm2"
        )?;
        for v in &self.vehicles {
            match &v.best {
                Some(b) => writeln!(
                    s,
                    "  {:<20} {:>8} {:>9.3} {:>9.3} {:>8.3} {:>12.1} {:>9.3} {:>13.2}",
                    v.vehicle,
                    b.case_id,
                    b.alpha_deg,
                    b.gamma_deg,
                    b.tps_fraction_pct,
                    b.heat_load_j_cm2,
                    b.g_max_entry,
                    b.peak_heat_rate_w_cm2
                )?,
                None => writeln!(s, "  {:<20} no survivable case", v.vehicle)?,
            }
        }
        writeln!(s)?;
        let ranking: Vec<String> = self
            .ranking
            .iter()
            .map(|r| format!("{} ({:.2} %)", r.vehicle, r.best_tps_fraction_pct))
            .collect();
        writeln!(
            s,
            "ranking     {}",
            if ranking.is_empty() {
                "no vehicle has a survivable case".into()
            } else {
                ranking.join(" < ")
            }
        )?;
        if !self.no_survivable_case.is_empty() {
            writeln!(
                s,
                "            no survivable case: {}",
                self.no_survivable_case.join(", ")
            )?;
        }
        writeln!(s)?;
        self.write_paper(s)
    }

    /// "The paper beside ours", for the paper's study only; otherwise why not.
    fn write_paper(&self, s: &mut String) -> std::fmt::Result {
        let (Some(p), Some(o)) = (&self.paper, &self.ours) else {
            if let PaperStudy::Other { reason } = &self.paper_study {
                writeln!(
                    s,
                    "the paper   not compared: not the paper's study ({reason})"
                )?;
            }
            return Ok(());
        };
        let variations = self.paper_study.variations();
        let form = match self.paper_study {
            PaperStudy::FlownEntry { .. } => "dispersions about the paper's flown entry",
            _ if variations.is_empty() => "the paper's study",
            _ => "a variation of the paper's study",
        };
        let varied = if variations.is_empty() {
            String::new()
        } else {
            format!(": {}", variations.join(", "))
        };
        writeln!(s, "the paper beside ours ({form}{varied}):")?;
        let flown_paper = format!(
            "  flown entry                 paper {}: alpha {:.2}, gamma {:.2} deg: TPS {:.2} %, splashdown {:.2} N {:.2} E",
            p.flown_vehicle,
            p.flown_alpha_deg,
            p.flown_gamma_deg,
            p.flown_tps_pct,
            p.flown_splash_latitude_deg,
            p.flown_splash_longitude_deg
        );
        if let PaperStudy::FlownEntry { .. } = self.paper_study {
            writeln!(s, "{flown_paper}")?;
            let ours = o
                .dispersed_at_flown_entry
                .as_ref()
                .map_or("-".to_string(), |d| {
                    format!(
                        "{} dispersed cases at it: {} landed, {} survivable, {} over {} g; \
                         survivable TPS mean {}, max {}",
                        d.cases,
                        d.landed,
                        d.survivable,
                        d.over_g_limit,
                        self.g_limit,
                        pct(d.survivable_tps_mean_pct),
                        pct(d.survivable_tps_max_pct)
                    )
                });
            writeln!(s, "                              ours  {ours}")?;
            return writeln!(
                s,
                "  (the best case and the ranking are not compared: they are the paper's over \
                 its α–γ map, which this campaign does not fly)"
            );
        }
        let ours_best = o
            .best_truncated_sphere_tps_pct
            .map_or("- (no survivable case)".into(), |t| format!("{t:.2} %"));
        writeln!(
            s,
            "  best truncated-sphere TPS   paper {:.2} %",
            p.best_truncated_sphere_tps_pct
        )?;
        writeln!(s, "                              ours  {ours_best}")?;
        let our_rank = if o.ranking_of_paper_vehicles.is_empty() {
            "-".to_string()
        } else {
            o.ranking_of_paper_vehicles.join(" < ")
        };
        let verdict = match o.ranking_matches_paper {
            Some(true) => " (the paper's)",
            Some(false) => " (DIFFERS from the paper's)",
            None => "",
        };
        writeln!(
            s,
            "  ranking                     paper {}",
            p.ranking.join(" < ")
        )?;
        writeln!(s, "                              ours  {our_rank}{verdict}")?;
        writeln!(s, "{flown_paper}")?;
        let ours_flown = match (&o.nearest_to_paper_flown_case, o.nearest_offset) {
            (Some(c), _) => format!(
                "nearest case {}: alpha {:.3}, gamma {:.3} deg: TPS {:.2} %, g_max_entry {:.2} g, {}",
                c.case_id,
                c.alpha_deg,
                c.gamma_deg,
                c.tps_fraction_pct,
                c.g_max_entry,
                if c.survivable {
                    "survivable"
                } else if c.g_max_entry >= self.g_limit {
                    "over the g limit"
                } else {
                    c.status
                }
            ),
            (None, Some(d)) => format!(
                "no case near it (within {:.3} deg of alpha and {:.3} deg of gamma, half a \
                 step of the paper's grid): the nearest design point is {:.3} and {:.3} deg away",
                study::NEAR_ALPHA_DEG,
                study::NEAR_GAMMA_DEG,
                d.alpha_deg,
                d.gamma_deg
            ),
            (None, None) => "-".into(),
        };
        writeln!(s, "                              ours  {ours_flown}")
    }
}

fn pct(x: Option<f64>) -> String {
    x.map_or("-".into(), |x| format!("{x:.2} %"))
}
