//! `reentry plot`: a campaign's figures, drawn from its `cases` table alone (no case is
//! re-flown), as PNG or SVG, with the font embedded in the binary
//! ([`crate::output::fonts::ensure_fonts`]), so it works on a headless machine
//! without system fonts.
//!
//! Figures (file names in `FIGDIR`, default `DIR/figures/`):
//!
//! | file | what |
//! |---|---|
//! | `tps-map-<vehicle>.{png,svg}` | the paper's Figs. 8–10: α against γ, one point per case, coloured by TPS mass fraction (survivable cases), black over the g limit, hollow grey for skip-outs, the best survivable case ringed and described above the map; titled "Fig. N, reproduced" only for the paper's study ([`crate::output::study`]) |
//! | `tps-map-combined.*` | the vehicles side by side on one colour scale |
//! | `corridor.*` | the entry corridor of each vehicle: g-limit and skip-out boundaries in (α, γ) |
//! | `hist-heat-load.*`, `hist-g-max-entry.*`, `hist-tps.*` | histograms per vehicle (dispersed campaigns) |
//! | `splash.*` | splashdown points per vehicle, law and target, with 1σ, 2σ, 3σ dispersion ellipses per design point ([`splash_groups`]: none when the design varies from case to case) (dispersed campaigns) |
//! | `footprint.*`, `hist-miss.*` | guided splashdowns about their targets, and the miss distance, scaled to the bulk of the cases with those beyond clipped at the edge and counted ([`RobustAxis`]) (guided campaigns) |
//! | `bank.*` | the bank commanded against the bank flown, and the altitude, of a stored guided time history (a skip's when one is stored) |
//! | `ground-track.*` | ground tracks, crossrange and altitude of the stored guided skip entries against the distance along the entry-to-target great circle, with their targets |
//! | `laws.*` | the guidance laws side by side (campaigns flying several): distributions of the miss, the peak entry load, the heat load and the TPS fraction per law and target |
//!
//! Groups (vehicle × law × target) are told apart by colour, then by marker shape or dash
//! (`style::group_style`: 32 distinct), and every legend is sized to the rows it needs.
//!
//! A mission directory (`reentry mission`) gets its own figures ([`plot_mission`]), in the
//! same style: `lunar-fig6.*`, `lunar-fig7.*` (with a sweep) and `lunar-fig11.*`.
//!
//! The maps and the corridor need cases at more than one (α, γ); a campaign that flies one
//! design point only gets the histograms and the splashdown figure. "Dispersed" means a
//! sampling design or any dispersion in the spec. The classification
//! of a case: survivable (the table's `survivable`: landed, `g_max_entry` below the limit);
//! over the limit (`g_max_entry ≥ g_limit`, whatever the status); skip-out; time limit or
//! failed. The limit is the spec's `limits.g_limit` (9 g by default).

mod corridor;
mod dispersion;
mod ellipse;
mod footprint;
mod guided;
mod laws;
mod maps;
mod mission;
mod style;

use std::fs;
use std::path::{Path, PathBuf};

pub(crate) use crate::output::error::PlotResult;
use crate::output::error::{OutputError, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

pub use corridor::{corridor_boundaries, BoundaryPoint};
pub use dispersion::{splash_groups, Splash, SplashGroup, MAX_ELLIPSES, MIN_ELLIPSE_CASES};
pub use ellipse::{ellipse_coverage, DispersionEllipse};
pub use footprint::{footprint_axis, miss_axes, RobustAxis};
pub use mission::plot_mission;

use super::fonts::ensure_fonts;
use crate::campaign::dispersion::Base;
use crate::campaign::spec::{Factor, FactorName};
use crate::kernel::Status;
use crate::store::cases::{CaseRecord, CasesTable};

/// Output image format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }
}

/// One figure written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Written {
    pub path: PathBuf,
    pub width: u32,
    pub height: u32,
    /// What it shows, one line.
    pub what: String,
}

/// How a case is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// Landed, `g_max_entry` below the limit: coloured by TPS mass fraction.
    Survivable,
    /// `g_max_entry ≥ g_limit`: black.
    OverLimit,
    /// Climbed out of the atmosphere: hollow grey.
    SkipOut,
    /// Time limit, failed, or otherwise neither (red cross).
    Other,
}

impl Class {
    pub fn of(r: &CaseRecord, g_limit: f64) -> Self {
        if r.survivable {
            Class::Survivable
        } else if r.g_max_entry >= g_limit {
            Class::OverLimit
        } else if r.status == Status::SkipOut {
            Class::SkipOut
        } else {
            Class::Other
        }
    }
}

/// A case as the figures need it (compact: a million of them fit in 40 MB).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pt {
    pub alpha: f64,
    pub gamma: f64,
    pub tps: f32,
    pub g: f32,
    pub heat: f32,
    pub class: Class,
    pub landed: bool,
    /// Splashdown point, NaN unless landed.
    pub lat: f32,
    pub lon: f32,
    /// Index into [`CampaignData::groups`]: the case's vehicle, law and target.
    pub group: u16,
}

/// The cases of one vehicle.
#[derive(Clone, Debug)]
pub struct VehicleData {
    pub name: String,
    pub points: Vec<Pt>,
    /// Best survivable case: lowest TPS, ties to the lower case_id.
    pub best: Option<CaseRecord>,
}

impl VehicleData {
    pub fn count(&self, class: Class) -> usize {
        self.points.iter().filter(|p| p.class == class).count()
    }
}

/// The cases of one vehicle flown under one law to one target (unguided: one group per
/// vehicle): what the figures draw in one colour and summarise together.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub vehicle: String,
    pub law: crate::guidance::GuidanceLaw,
    /// The target's label ([`crate::output::guidance_report::target_label`]), None unguided.
    pub target: Option<String>,
    /// How the figures name it: the vehicle, then the target and the law when they vary.
    pub label: String,
}

/// One group's guided misses, as (crossrange, downrange) km of its landed cases.
#[derive(Clone, Debug, PartialEq)]
pub struct MissGroup {
    /// Index into [`CampaignData::groups`] (and its style).
    pub group: usize,
    pub vehicle: String,
    pub label: String,
    pub points: Vec<(f32, f32)>,
}

/// Everything the figures draw.
#[derive(Clone, Debug)]
pub struct CampaignData {
    pub name: String,
    pub g_limit: f64,
    pub grid: bool,
    pub dispersed: bool,
    /// Levels of α and γ of a grid design (sorted), empty otherwise.
    pub alpha_levels: Vec<f64>,
    pub gamma_levels: Vec<f64>,
    /// Nominal entry speed, when it is the same for every case.
    pub entry_velocity_m_s: Option<f64>,
    pub rows: u64,
    pub vehicles: Vec<VehicleData>,
    /// The groups of cases: vehicle × law × target, by vehicle (in the campaign's order),
    /// then target (along-track downrange, then crossrange, then label), then law.
    pub groups: Vec<Group>,
    /// Guided cases' misses per group (the guided groups, in the groups' order).
    pub misses: Vec<MissGroup>,
    /// Design factors besides α, γ and the target that vary from case to case (their spec
    /// keys); `unknown` when the spec could not be read.
    pub design_varies: Vec<&'static str>,
    /// What the campaign is with respect to the paper's study (titles follow it).
    pub study: crate::output::study::PaperStudy,
    /// Stored time histories of guided cases (the first twelve stored).
    pub tracks: Vec<guided::Track>,
    /// The landed guided cases per vehicle, target and law, when the campaign flies several
    /// laws (empty otherwise).
    pub law_groups: Vec<laws::LawGroup>,
    /// What is missing or damaged, when drawn with `allow_incomplete` from verified parts only.
    pub missing: Option<String>,
}

impl CampaignData {
    /// Reads the campaign's cases table (one pass).
    pub fn load(dir: &Path, allow_incomplete: bool) -> Result<Self> {
        let table = CasesTable::open(dir, allow_incomplete)?;
        let g_limit = table.g_limit();
        let mut vehicles: Vec<VehicleData> = Vec::new();
        // Only a guided campaign's time histories are read (they can be large).
        let guided_spec = table.spec.as_ref().is_some_and(|s| s.guidance.guided());
        let several_laws = table
            .spec
            .as_ref()
            .is_some_and(|s| s.guidance.law.len() > 1);
        let mut law_groups: Vec<laws::LawGroup> = Vec::new();
        let mut tracks = if guided_spec {
            guided::read_tracks(&table.status.verified_trajectory_parts())?
        } else {
            Vec::new()
        };
        // Groups as first met, with their sort key; renumbered in order after the scan.
        type Key = (u16, f64, f64, String, crate::guidance::GuidanceLaw);
        let mut keys: Vec<Key> = Vec::new();
        let mut first_met: Vec<Group> = Vec::new();
        let mut miss_points: Vec<Vec<(f32, f32)>> = Vec::new();
        let stats = table.scan(true, |rows, names| {
            while vehicles.len() < names.len() {
                vehicles.push(VehicleData {
                    name: names[vehicles.len()].clone(),
                    points: Vec::new(),
                    best: None,
                });
            }
            for r in rows {
                let name = &names[usize::from(r.vehicle)];
                let (law, target) = match &r.guided {
                    Some(g) => (g.law, Some(crate::output::guidance_report::target_label(g))),
                    None => (crate::guidance::GuidanceLaw::None, None),
                };
                let key: Key = (
                    r.vehicle,
                    r.guided
                        .and_then(|g| g.target_downrange_km)
                        .unwrap_or(f64::INFINITY),
                    r.guided.and_then(|g| g.target_crossrange_km).unwrap_or(0.0),
                    target.clone().unwrap_or_default(),
                    law,
                );
                let group = match keys.iter().position(|k| *k == key) {
                    Some(i) => i,
                    None => {
                        keys.push(key);
                        first_met.push(Group {
                            vehicle: name.to_string(),
                            law,
                            target: target.clone(),
                            label: String::new(),
                        });
                        miss_points.push(Vec::new());
                        keys.len() - 1
                    }
                };
                if let Some(g) = &r.guided {
                    if let Some(t) = tracks.iter_mut().find(|t| t.case_id == r.case_id) {
                        t.target = Some((g.target_latitude_deg, g.target_longitude_deg));
                    }
                    let target = target.clone().unwrap_or_default();
                    if several_laws && g.miss_km.is_some() {
                        add_to_law_group(&mut law_groups, name, &target, g, r);
                    }
                    if let (Some(d), Some(c)) = (g.miss_downrange_km, g.miss_crossrange_km) {
                        miss_points[group].push((c as f32, d as f32));
                    }
                }
                let v = &mut vehicles[usize::from(r.vehicle)];
                let (lat, lon) = match (r.splash_latitude_deg, r.splash_longitude_deg) {
                    (Some(a), Some(b)) => (a as f32, b as f32),
                    _ => (f32::NAN, f32::NAN),
                };
                v.points.push(Pt {
                    alpha: r.alpha_deg,
                    gamma: r.gamma_deg,
                    tps: r.tps_fraction_pct as f32,
                    g: r.g_max_entry as f32,
                    heat: r.heat_load_j_cm2 as f32,
                    class: Class::of(r, g_limit),
                    landed: r.status == Status::Landed,
                    lat,
                    lon,
                    group: group.min(usize::from(u16::MAX)) as u16,
                });
                if r.survivable
                    && v.best.is_none_or(|b| {
                        (r.tps_fraction_pct, r.case_id) < (b.tps_fraction_pct, b.case_id)
                    })
                {
                    v.best = Some(*r);
                }
            }
            Ok(())
        })?;
        let (order, rank) = group_order(&keys);
        for p in vehicles.iter_mut().flat_map(|v| v.points.iter_mut()) {
            p.group = rank[usize::from(p.group)];
        }
        label_groups(&mut first_met);
        let groups: Vec<Group> = order.iter().map(|&i| first_met[i].clone()).collect();
        let misses: Vec<MissGroup> = order
            .iter()
            .enumerate()
            .filter(|(_, &old)| groups_guided(&first_met[old]))
            .map(|(new, &old)| MissGroup {
                group: new,
                vehicle: first_met[old].vehicle.clone(),
                label: first_met[old].label.clone(),
                points: std::mem::take(&mut miss_points[old]),
            })
            .collect();
        vehicles.retain(|v| !v.points.is_empty());
        tracks.retain(|t| t.target.is_some() && !t.time_s.is_empty());
        let grid = table.is_grid();
        let spec = table.spec.as_ref();
        let (alpha_levels, gamma_levels) = if grid {
            (
                factor_levels(spec, FactorName::AlphaDeg),
                factor_levels(spec, FactorName::GammaDeg),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        let entry_velocity_m_s = spec.and_then(fixed_entry_velocity);
        Ok(Self {
            name: table.campaign_name(),
            g_limit,
            grid,
            dispersed: table.is_dispersed(),
            alpha_levels,
            gamma_levels,
            entry_velocity_m_s,
            rows: stats.rows,
            vehicles,
            groups,
            misses,
            design_varies: design_varies(table.spec.as_ref()),
            study: crate::output::study::paper_study(table.spec.as_ref()),
            tracks,
            law_groups,
            missing: (table.status.verdict == crate::store::status::Verdict::Incomplete)
                .then(|| table.status.missing_summary()),
        })
    }

    /// Whether the campaign is the paper's α–γ study (or a variation): its maps are then
    /// the paper's Figs. 8–10 and show the paper's flown entry.
    pub(crate) fn is_paper_map(&self) -> bool {
        matches!(self.study, crate::output::study::PaperStudy::Map { .. })
    }

    /// The (α, γ) axis ranges shared by every map of the campaign: the cases' extent, padded
    /// by half a grid step (or 2 %).
    pub(crate) fn axis_ranges(&self) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
        let mut a = (f64::INFINITY, f64::NEG_INFINITY);
        let mut g = (f64::INFINITY, f64::NEG_INFINITY);
        for p in self.vehicles.iter().flat_map(|v| &v.points) {
            a = (a.0.min(p.alpha), a.1.max(p.alpha));
            g = (g.0.min(p.gamma), g.1.max(p.gamma));
        }
        if a.0 > a.1 {
            return (-1.0..1.0, -1.0..1.0);
        }
        let pad = |(lo, hi): (f64, f64), levels: usize| {
            let span = hi - lo;
            if span <= 1e-9 {
                return (lo - 0.5)..(hi + 0.5);
            }
            let p = if levels > 1 {
                0.5 * span / (levels - 1) as f64
            } else {
                0.02 * span
            };
            (lo - p)..(hi + p)
        };
        (
            pad(a, self.alpha_levels.len()),
            pad(g, self.gamma_levels.len()),
        )
    }

    /// False when every case has the same design α and γ: the maps and the corridor would
    /// be a single point, so they are not drawn.
    pub(crate) fn varies_alpha_or_gamma(&self) -> bool {
        let mut points = self.vehicles.iter().flat_map(|v| &v.points);
        let Some(first) = points.next() else {
            return false;
        };
        points.any(|p| p.alpha != first.alpha || p.gamma != first.gamma)
    }

    /// A line saying what the campaign is, for subtitles.
    pub fn describe(&self) -> String {
        let per_vehicle = self.vehicles.first().map_or(0, |v| v.points.len());
        let first = self.vehicles.first().and_then(|v| v.points.first());
        let design = match first {
            Some(p) if !self.varies_alpha_or_gamma() => format!(
                "all at α = {}°, γ = {}°",
                style::signed(p.alpha, 2),
                style::signed(p.gamma, 2)
            ),
            _ if self.grid => format!(
                "{} × {} grid",
                self.alpha_levels.len(),
                self.gamma_levels.len()
            ),
            _ => "sampled α and γ".into(),
        };
        let design = if self.dispersed && !self.grid {
            format!("{design}, dispersed")
        } else if self.dispersed {
            format!("{design}, with dispersions")
        } else {
            design
        };
        let mut s = format!(
            "campaign {}: {} cases per vehicle ({design})",
            self.name, per_vehicle
        );
        if let Some(v) = self.entry_velocity_m_s {
            s.push_str(&format!(", entry {:.2} km/s at 120 km", v / 1000.0));
        }
        s
    }
}

/// Names each group by what tells it from the others: the vehicle, the target and the law,
/// each only when it varies (the vehicle when nothing does), and a target's crossrange only
/// when some target has one.
fn label_groups(groups: &mut [Group]) {
    let varies = |f: &dyn Fn(&Group) -> String| groups.iter().any(|g| f(g) != f(&groups[0]));
    let (vehicles, targets, laws) = (
        varies(&|g| g.vehicle.clone()),
        varies(&|g| g.target.clone().unwrap_or_default()),
        varies(&|g| g.law.to_string()),
    );
    let no_crossrange = groups.iter().all(|g| {
        g.target
            .as_ref()
            .is_none_or(|t| t.ends_with(", crossrange 0 km"))
    });
    for g in groups.iter_mut() {
        let mut parts = Vec::new();
        if vehicles || !(targets || laws) {
            parts.push(style::display_name(&g.vehicle));
        }
        if let (true, Some(t)) = (targets, &g.target) {
            let t = if no_crossrange {
                t.trim_end_matches(", crossrange 0 km")
            } else {
                t
            };
            parts.push(t.to_string());
        }
        if laws {
            parts.push(g.law.to_string());
        }
        g.label = parts.join(", ");
    }
}

fn groups_guided(g: &Group) -> bool {
    g.target.is_some()
}

/// A guided row into its law's group (vehicle, target, law) for the law-comparison figures.
fn add_to_law_group(
    law_groups: &mut Vec<laws::LawGroup>,
    name: &str,
    target: &str,
    g: &crate::store::cases::GuidedRecord,
    r: &CaseRecord,
) {
    let at = law_groups
        .iter()
        .position(|x| x.vehicle == *name && x.target == target && x.law == g.law);
    let at = at.unwrap_or_else(|| {
        law_groups.push(laws::LawGroup {
            vehicle: name.to_string(),
            target: target.to_string(),
            law: g.law,
            ..Default::default()
        });
        law_groups.len() - 1
    });
    let lg = &mut law_groups[at];
    lg.miss_km.push(g.miss_km.unwrap_or(0.0) as f32);
    lg.g_max_entry.push(r.g_max_entry as f32);
    lg.heat_load_j_cm2.push(r.heat_load_j_cm2 as f32);
    lg.tps_fraction_pct.push(r.tps_fraction_pct as f32);
}

/// The levels of a design factor, sorted and distinct (empty: not a grid or list factor).
fn factor_levels(spec: Option<&crate::campaign::spec::CampaignSpec>, name: FactorName) -> Vec<f64> {
    let mut l: Vec<f64> = match spec.and_then(|s| {
        s.factors
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, f)| f.clone())
    }) {
        Some(Factor::Grid { start, stop, count }) => (0..count)
            .map(|i| {
                if count == 1 {
                    start
                } else {
                    start + (stop - start) * i as f64 / (count - 1) as f64
                }
            })
            .collect(),
        Some(Factor::Values(v)) => v,
        Some(Factor::Fixed(v)) => vec![v],
        _ => Vec::new(),
    };
    l.sort_by(f64::total_cmp);
    l.dedup();
    l
}

/// The entry speed every case flies, when no factor or dispersion varies it.
fn fixed_entry_velocity(s: &crate::campaign::spec::CampaignSpec) -> Option<f64> {
    let varied = s
        .factors
        .iter()
        .any(|(n, f)| *n == FactorName::VelocityMS && !matches!(f, Factor::Fixed(_)))
        || s.dispersions.varies(Base::Velocity);
    (!varied).then_some(
        s.factors
            .iter()
            .find_map(|(n, f)| match (n, f) {
                (FactorName::VelocityMS, Factor::Fixed(v)) => Some(*v),
                _ => None,
            })
            .unwrap_or(s.entry.velocity_m_s),
    )
}

/// Groups in order (vehicle, downrange, crossrange, label, law): the old indices in the new
/// order, and each old index's new rank.
fn group_order(
    keys: &[(u16, f64, f64, String, crate::guidance::GuidanceLaw)],
) -> (Vec<usize>, Vec<u16>) {
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (&keys[i], &keys[j]);
        a.0.cmp(&b.0)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.total_cmp(&b.2))
            .then(a.3.cmp(&b.3))
            .then(a.4.cmp(&b.4))
    });
    let mut rank = vec![0u16; keys.len()];
    for (new, &old) in order.iter().enumerate() {
        rank[old] = new.min(usize::from(u16::MAX)) as u16;
    }
    (order, rank)
}

/// The spec keys of the design factors besides α, γ and the target that vary between
/// cases.
fn design_varies(spec: Option<&crate::campaign::spec::CampaignSpec>) -> Vec<&'static str> {
    let Some(spec) = spec else {
        return vec!["unknown"];
    };
    spec.factors
        .iter()
        .filter(|(n, _)| {
            !matches!(
                n,
                FactorName::AlphaDeg
                    | FactorName::GammaDeg
                    | FactorName::TargetDownrangeKm
                    | FactorName::TargetCrossrangeKm
            )
        })
        .filter(|(_, f)| {
            let (lo, hi) = f.range();
            lo != hi
        })
        .map(|(n, _)| n.key())
        .collect()
}

/// A figure that can be drawn on any plotters backend.
pub(crate) trait Figure {
    /// File name without extension.
    fn stem(&self) -> String;
    fn size(&self) -> (u32, u32);
    fn what(&self) -> String;
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// The file stems of one `plot` call: each confined to its directory (only `A-Z a-z 0-9 . _ -`,
/// never leading with a dot, whatever a vehicle is called) and distinct, so that no figure
/// overwrites another (a vehicle named `combined` gets `tps-map-combined-vehicle`).
#[derive(Default)]
struct Stems(std::collections::HashSet<String>);

impl Stems {
    /// Reserves the fixed stems of figures drawn later in the same call.
    fn reserve(&mut self, fixed: &[&str]) {
        self.0.extend(fixed.iter().map(|s| s.to_string()));
    }

    fn claim(&mut self, stem: &str, fixed: bool) -> String {
        let mut s: String = stem
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if s.starts_with('.') || s.is_empty() {
            s.insert(0, '_');
        }
        if fixed {
            self.0.insert(s.clone());
            return s;
        }
        let base = s.clone();
        let mut n = 1;
        while self.0.contains(&s) {
            s = if n == 1 {
                format!("{base}-vehicle")
            } else {
                format!("{base}-vehicle-{n}")
            };
            n += 1;
        }
        self.0.insert(s.clone());
        s
    }
}

const FIXED_STEMS: [&str; 11] = [
    "footprint",
    "laws",
    "hist-miss",
    "bank",
    "ground-track",
    "tps-map-combined",
    "corridor",
    "hist-heat-load",
    "hist-g-max-entry",
    "hist-tps",
    "splash",
];

fn save(
    fig: &impl Figure,
    dir: &Path,
    format: Format,
    stems: &mut Stems,
    fixed: bool,
) -> Result<Written> {
    let stem = stems.claim(&fig.stem(), fixed);
    let path = dir.join(format!("{stem}.{}", format.extension()));
    let (width, height) = fig.size();
    let draw = || -> Result<()> {
        match format {
            Format::Png => {
                let root = BitMapBackend::new(&path, (width, height)).into_drawing_area();
                fig.draw(&root)?;
                root.present().plot()?;
            }
            Format::Svg => {
                let root = SVGBackend::new(&path, (width, height)).into_drawing_area();
                fig.draw(&root)?;
                root.present().plot()?;
            }
        }
        Ok(())
    };
    draw().map_err(|e| e.context(format!("writing {}", path.display())))?;
    Ok(Written {
        path,
        width,
        height,
        what: fig.what(),
    })
}

/// What one `plot` call drew.
pub struct Plotted {
    pub written: Vec<Written>,
    /// What is missing, when drawn from the verified parts of an incomplete campaign.
    pub missing: Option<String>,
}

/// Draws every figure of the verified campaign in `dir` into `out` (default `dir/figures`).
pub fn plot_campaign(
    dir: &Path,
    out: Option<&Path>,
    format: Format,
    allow_incomplete: bool,
) -> Result<Plotted> {
    ensure_fonts();
    let data = CampaignData::load(dir, allow_incomplete)?;
    let out = out.map_or_else(|| dir.join("figures"), Path::to_path_buf);
    fs::create_dir_all(&out).map_err(|e| OutputError::io("creating", &out, e))?;
    let mut written = Vec::new();
    let mut stems = Stems::default();
    stems.reserve(&FIXED_STEMS);
    if data.varies_alpha_or_gamma() {
        for (i, _) in data.vehicles.iter().enumerate() {
            let map = maps::VehicleMap::new(&data, i);
            written.push(save(&map, &out, format, &mut stems, false)?);
        }
        let combined = maps::CombinedMap::new(&data);
        written.push(save(&combined, &out, format, &mut stems, true)?);
        let corridor = corridor::CorridorFigure::new(&data);
        written.push(save(&corridor, &out, format, &mut stems, true)?);
    }
    if data.dispersed {
        for q in dispersion::Quantity::ALL {
            let h = dispersion::HistogramFigure::new(&data, q);
            written.push(save(&h, &out, format, &mut stems, true)?);
        }
        let splash = dispersion::SplashFigure::new(&data);
        written.push(save(&splash, &out, format, &mut stems, true)?);
    }
    if data.misses.iter().any(|m| !m.points.is_empty()) {
        let f = footprint::FootprintFigure::new(&data);
        written.push(save(&f, &out, format, &mut stems, true)?);
        let h = footprint::MissHistogram::new(&data);
        written.push(save(&h, &out, format, &mut stems, true)?);
    }
    if let Some(f) = guided::BankFigure::new(&data) {
        written.push(save(&f, &out, format, &mut stems, true)?);
    }
    if let Some(f) = guided::GroundTrackFigure::new(&data) {
        written.push(save(&f, &out, format, &mut stems, true)?);
    }
    if let Some(f) = laws::LawsFigure::new(&data) {
        written.push(save(&f, &out, format, &mut stems, true)?);
    }
    Ok(Plotted {
        written,
        missing: data.missing.clone(),
    })
}
