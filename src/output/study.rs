//! Whether a campaign is the paper's study: the one rule behind `reentry report`'s "the paper
//! beside ours" and the figures' "Fig. N, reproduced" titles ([`paper_study`]).
//!
//! The paper's headline numbers answer one question: over the α–γ plane, flown unguided at a
//! constant full-lift-up bank from 120 km at 11 km/s, which of its three vehicles needs the
//! least heat shield while staying under 9 g, and what does its flown entry (α −3.52°,
//! γ −6.13°) cost. Our numbers stand beside them only where they answer the same question:
//!
//! - **the α–γ map** ([`PaperStudy::Map`]): unguided; the three built-in vehicles flown
//!   (others may be flown beside them); α and γ both varied over ranges that contain the
//!   flown entry; entry at 120 km and 11 km/s ± 200 m/s (the speed sensitivity studies'
//!   range) with no bank, the built-in masses; the 9 g criterion; and no random dispersion,
//!   because with draws a case's TPS mixes its design point and its luck, so the lowest TPS
//!   is the luckiest draw, not the map's minimum. A density scale held fixed (a dispersion
//!   narrower than [`FIXED_SCALE_WIDTH_PCT`], as the density sensitivity specs write it) is a
//!   variation, not a dispersion.
//! - **dispersions about the flown entry** ([`PaperStudy::FlownEntry`]): the same, but α and
//!   γ fixed at the flown entry (within the tolerances below), with any dispersions: only the
//!   flown entry is compared (the best case and the ranking are the map's, which such a
//!   campaign does not fly).
//!
//! A variation the project studies (entry speed in that range, heading, latitude, longitude,
//! a fixed density scale, Earth rotation off, radiative heating, another Sutton–Graves K,
//! further vehicles) keeps the comparison and is named beside it; anything else (guidance,
//! a vehicle missing, an α–γ design away from the flown entry, another g limit, a varied
//! bank or mass, another entry altitude or speed, dispersions over a varied design) makes
//! the campaign not the paper's study, and the report says why instead of comparing.
//!
//! "Near" the flown entry means within half a step of our reproduction of the paper's grid
//! (`campaigns/paper-figs-8-10.toml`: 40 levels over α −10..0°, γ −7.5..−5.5°) in each of α
//! and γ: no nearer than the paper's own grid resolves. A case further away is not offered as
//! the flown entry's counterpart.

use serde::Serialize;

use crate::campaign::dispersion::DENSITY_SCALE;
use crate::campaign::sampling::dist::support;
use crate::campaign::spec::{CampaignSpec, Distribution, Factor, FactorName};
use crate::guidance::GuidanceLaw;
use crate::physics::heating::{RadiativeModel, SUTTON_GRAVES_K_EARTH};
use crate::physics::vehicle::builtin;

/// The paper's headline results (Section VI.B), printed beside ours.
pub mod paper {
    /// Best survivable TPS mass fraction of the truncated sphere (Fig. 10), %.
    pub(crate) const BEST_TRUNCATED_SPHERE_TPS_PCT: f64 = 14.65;
    /// The vehicles from best (lowest best TPS) to worst.
    pub(crate) const RANKING: [&str; 3] = ["truncated-sphere", "sphere-cone-60", "sphere-cone-45"];
    /// The entry flown after the selection ("moved 0.1 degree into the safe region").
    pub(crate) const FLOWN_ALPHA_DEG: f64 = -3.52;
    pub(crate) const FLOWN_GAMMA_DEG: f64 = -6.13;
    /// TPS mass fraction of the flown entry, %.
    pub(crate) const FLOWN_TPS_PCT: f64 = 15.19;
    /// Splashdown of the flown entry.
    pub(crate) const FLOWN_SPLASH_LATITUDE_DEG: f64 = 5.74;
    pub(crate) const FLOWN_SPLASH_LONGITUDE_DEG: f64 = 148.44;
    /// The vehicle the paper flew.
    pub(crate) const FLOWN_VEHICLE: &str = "truncated-sphere";
    /// The entry interface of the study: 120 km, 11 km/s (Section VI.A).
    pub(crate) const ENTRY_ALTITUDE_M: f64 = 120_000.0;
    pub(crate) const ENTRY_VELOCITY_M_S: f64 = 11_000.0;
    /// The survivability criterion on the peak entry load, g.
    pub(crate) const G_LIMIT: f64 = 9.0;
}

/// Half a step of the 40-level α grid over −10..0°: a case this near in α is at the flown
/// entry as far as the paper's grid can tell.
pub(crate) const NEAR_ALPHA_DEG: f64 = 0.5 * 10.0 / 39.0;
/// Half a step of the 40-level γ grid over −7.5..−5.5°.
pub(crate) const NEAR_GAMMA_DEG: f64 = 0.5 * 2.0 / 39.0;
/// Entry speeds the comparison accepts: the paper's 11 km/s ± this (the sensitivity
/// studies fly 10.8 to 11.2 km/s), m/s.
pub(crate) const SPEED_RANGE_M_S: f64 = 200.0;
/// A density-scale dispersion narrower than this (percentage points, its support's width)
/// is a fixed scale (`sensitivity-density-*.toml` write ±10 % as 0.002 points wide).
pub const FIXED_SCALE_WIDTH_PCT: f64 = 0.01;

/// Whether `(alpha, gamma)` is near the paper's flown entry (see the module docs).
pub fn near_flown_entry(alpha_deg: f64, gamma_deg: f64) -> bool {
    (alpha_deg - paper::FLOWN_ALPHA_DEG).abs() <= NEAR_ALPHA_DEG
        && (gamma_deg - paper::FLOWN_GAMMA_DEG).abs() <= NEAR_GAMMA_DEG
}

/// What a campaign is, with respect to the paper's study.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum PaperStudy {
    /// The paper's α–γ study (Figs. 8–10), or a variation of it (the variations named).
    Map { variations: Vec<String> },
    /// Dispersions about the paper's flown entry (the variations named).
    FlownEntry { variations: Vec<String> },
    /// Not the paper's study, and why.
    Other { reason: String },
}

impl PaperStudy {
    /// The variations of a paper study (empty for the paper's own, and for [`Other`]).
    ///
    /// [`Other`]: PaperStudy::Other
    pub fn variations(&self) -> &[String] {
        match self {
            PaperStudy::Map { variations } | PaperStudy::FlownEntry { variations } => variations,
            PaperStudy::Other { .. } => &[],
        }
    }

    pub fn is_paper(&self) -> bool {
        !matches!(self, PaperStudy::Other { .. })
    }

    /// The title prefix of a map of the paper's figure `fig`: "Fig. 10, reproduced" for the
    /// paper's own study, "Fig. 10, varied (entry 10.80 km/s)" for a variation, None otherwise.
    pub(crate) fn figure_prefix(&self, fig: &str) -> Option<String> {
        match self {
            PaperStudy::Map { variations } if variations.is_empty() => {
                Some(format!("{fig}, reproduced"))
            }
            PaperStudy::Map { variations } => {
                Some(format!("{fig}, varied ({})", variations.join(", ")))
            }
            _ => None,
        }
    }
}

/// The design value of `name`: its factor, else the nominal entry's value (None when the
/// factor varies). Altitude in km.
fn fixed_value(spec: &CampaignSpec, name: FactorName) -> Option<Option<f64>> {
    if let Some((_, f)) = spec.factors.iter().find(|(n, _)| *n == name) {
        return Some(match f {
            Factor::Fixed(v) => Some(*v),
            Factor::Values(v) if v.len() == 1 => Some(v[0]),
            _ => None,
        });
    }
    let e = &spec.entry;
    match name {
        FactorName::AltitudeKm => Some(Some(e.altitude_m / 1e3)),
        FactorName::VelocityMS => Some(Some(e.velocity_m_s)),
        FactorName::HeadingDeg => Some(Some(e.heading_deg)),
        FactorName::LatitudeDeg => Some(Some(e.latitude_deg)),
        FactorName::LongitudeDeg => Some(Some(e.longitude_deg)),
        FactorName::BankDeg => Some(Some(e.bank_deg)),
        _ => None,
    }
}

fn factor(spec: &CampaignSpec, name: FactorName) -> Option<&Factor> {
    spec.factors
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, f)| f)
}

fn width(d: &Distribution) -> f64 {
    let (lo, hi) = support(d);
    hi - lo
}

/// Decides what `spec` is with respect to the paper's study (see the module docs). `None`
/// (the stored spec could not be read) is not the paper's study.
pub fn paper_study(spec: Option<&CampaignSpec>) -> PaperStudy {
    let Some(spec) = spec else {
        return other("the campaign's spec could not be read, so what it flew is unknown");
    };
    match classify(spec) {
        Ok(s) => s,
        Err(reason) => PaperStudy::Other { reason },
    }
}

fn other(reason: &str) -> PaperStudy {
    PaperStudy::Other {
        reason: reason.into(),
    }
}

fn classify(spec: &CampaignSpec) -> Result<PaperStudy, String> {
    let mut variations = Vec::new();
    if spec.guidance.law.as_slice() != [GuidanceLaw::None] {
        return Err(format!(
            "its cases are guided ({}); the paper flies a constant bank, full lift up",
            spec.guidance.law
        ));
    }
    for name in paper::RANKING {
        match spec.vehicles.iter().find(|v| v.name == name) {
            None => return Err(format!("it does not fly the paper's {name}")),
            Some(v) if Some(v) != builtin(name).as_ref() => {
                return Err(format!("its {name} is not the paper's"))
            }
            Some(_) => {}
        }
    }
    let extra: Vec<&str> = spec
        .vehicles
        .iter()
        .map(|v| v.name.as_str())
        .filter(|n| !paper::RANKING.contains(n))
        .collect();
    if !extra.is_empty() {
        variations.push(format!("also flies {}", extra.join(", ")));
    }

    // The design in α and γ.
    let (alpha, gamma) = (
        factor(spec, FactorName::AlphaDeg),
        factor(spec, FactorName::GammaDeg),
    );
    let (Some(alpha), Some(gamma)) = (alpha, gamma) else {
        return Err("its design has no α or γ".into());
    };
    let (a, g) = (alpha.range(), gamma.range());
    let fixed = |f: &Factor, r: (f64, f64)| matches!(f, Factor::Fixed(_)) || r.0 == r.1;
    let flown_point = fixed(alpha, a) && fixed(gamma, g);
    if flown_point {
        if !near_flown_entry(a.0, g.0) {
            return Err(format!(
                "it flies α {}°, γ {}° only, not the paper's flown entry (α {}°, γ {}°)",
                a.0,
                g.0,
                paper::FLOWN_ALPHA_DEG,
                paper::FLOWN_GAMMA_DEG
            ));
        }
    } else {
        let covers = |(lo, hi): (f64, f64), v: f64| lo <= v && v <= hi;
        if fixed(alpha, a) || fixed(gamma, g) {
            return Err("it varies only one of α and γ; the paper's study is the α–γ plane".into());
        }
        if !covers(a, paper::FLOWN_ALPHA_DEG) || !covers(g, paper::FLOWN_GAMMA_DEG) {
            return Err(format!(
                "its design (α {} to {}°, γ {} to {}°) does not contain the paper's flown \
                 entry (α {}°, γ {}°)",
                a.0,
                a.1,
                g.0,
                g.1,
                paper::FLOWN_ALPHA_DEG,
                paper::FLOWN_GAMMA_DEG
            ));
        }
    }

    entry_variations(spec, &mut variations)?;
    physics_variations(spec, &mut variations)?;
    let random = drawn(spec, &mut variations);
    if flown_point {
        return Ok(PaperStudy::FlownEntry { variations });
    }
    if random {
        return Err(
            "it draws dispersions over a design that varies α and γ: a case's TPS then mixes \
             its design point with its draw, so the lowest is the luckiest draw, not the \
             map's minimum"
                .into(),
        );
    }
    Ok(PaperStudy::Map { variations })
}

/// The entry, the attitude and the mass against the paper's: an error where the study is not
/// the paper's, a variation where it varies it.
fn entry_variations(spec: &CampaignSpec, variations: &mut Vec<String>) -> Result<(), String> {
    let value = |name: FactorName| fixed_value(spec, name).flatten();
    let Some(altitude_km) = value(FactorName::AltitudeKm) else {
        return Err("it varies the entry altitude; the paper enters at 120 km".into());
    };
    if (altitude_km * 1e3 - paper::ENTRY_ALTITUDE_M).abs() > 1e-6 {
        return Err(format!(
            "it enters at {altitude_km} km; the paper enters at 120 km"
        ));
    }
    let Some(speed) = value(FactorName::VelocityMS) else {
        return Err(
            "it varies the entry speed over its design; the paper enters at 11 km/s".into(),
        );
    };
    if (speed - paper::ENTRY_VELOCITY_M_S).abs() > SPEED_RANGE_M_S + 1e-9 {
        return Err(format!(
            "it enters at {:.2} km/s, outside the paper's 11 km/s ± {} m/s",
            speed / 1e3,
            SPEED_RANGE_M_S
        ));
    }
    if speed != paper::ENTRY_VELOCITY_M_S {
        variations.push(format!("entry {:.2} km/s", speed / 1e3));
    }
    match value(FactorName::BankDeg) {
        Some(0.0) => {}
        _ => return Err("it flies a bank other than 0° (the paper flies full lift up)".into()),
    }
    if let Some(f) = factor(spec, FactorName::MassKg) {
        let same = matches!(f, Factor::Fixed(m)
            if spec.vehicles.iter().all(|v| (v.mass_kg - m).abs() <= 1e-9 * m));
        if !same {
            return Err("it flies another vehicle mass than the paper's".into());
        }
    }
    for (name, what) in [
        (FactorName::HeadingDeg, "heading"),
        (FactorName::LatitudeDeg, "latitude"),
        (FactorName::LongitudeDeg, "longitude"),
    ] {
        match value(name) {
            None => variations.push(format!("{what} varied")),
            Some(v) if v != 0.0 => variations.push(format!("{what} {v}°")),
            Some(_) => {}
        }
    }

    Ok(())
}

/// The physics and the criterion against the paper's.
fn physics_variations(spec: &CampaignSpec, variations: &mut Vec<String>) -> Result<(), String> {
    let k = &spec.kernel;
    if k.g_limit != paper::G_LIMIT {
        return Err(format!(
            "its g limit is {} g; the paper's criterion is 9 g",
            k.g_limit
        ));
    }
    if !k.rotating_earth {
        variations.push("non-rotating Earth".into());
    }
    if k.heating_k != SUTTON_GRAVES_K_EARTH {
        variations.push(format!("Sutton–Graves K {}", k.heating_k));
    }
    if k.heating.radiative != RadiativeModel::None {
        variations.push(format!("radiative heating {}", k.heating.radiative));
    }

    Ok(())
}

/// Whether the cases draw dispersions (a fixed density scale is a variation, not a draw).
fn drawn(spec: &CampaignSpec, variations: &mut Vec<String>) -> bool {
    let d = &spec.dispersions;
    let mut random = d.any();
    if let Some(s) = &d.scalars[DENSITY_SCALE] {
        let mut others = d.clone();
        others.scalars[DENSITY_SCALE] = None;
        if width(s) < FIXED_SCALE_WIDTH_PCT {
            random = others.any();
            let (lo, hi) = support(s);
            let scale = 1.0 + 0.5 * (lo + hi) / 100.0;
            if (scale - 1.0).abs() > 1e-9 {
                variations.push(format!("density ×{scale:.2}"));
            }
        }
    }
    random
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::spec::parse_spec;
    use std::path::Path;

    fn shipped(name: &str) -> PaperStudy {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("campaigns")
            .join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        paper_study(Some(&parse_spec(&text, &path).unwrap()))
    }

    #[test]
    fn the_shipped_specs_by_what_they_are() {
        // The paper's own study: no variation, "Fig. 10, reproduced".
        let s = shipped("paper-figs-8-10.toml");
        assert_eq!(s, PaperStudy::Map { variations: vec![] });
        assert_eq!(
            s.figure_prefix("Fig. 10").as_deref(),
            Some("Fig. 10, reproduced")
        );
        // Its variations, each named by what differs from the paper's setup.
        for (file, variation) in [
            (
                "paper-figs-8-10-radiative.toml",
                "radiative heating tauber-sutton",
            ),
            (
                "paper-figs-8-10-radiative-amat.toml",
                "radiative heating tauber-sutton-amat",
            ),
            (
                "paper-figs-8-10-radiative-brandis-johnston.toml",
                "radiative heating brandis-johnston",
            ),
            ("sensitivity-velocity-10800.toml", "entry 10.80 km/s"),
            ("sensitivity-velocity-10900.toml", "entry 10.90 km/s"),
            ("sensitivity-velocity-11100.toml", "entry 11.10 km/s"),
            ("sensitivity-velocity-11200.toml", "entry 11.20 km/s"),
            ("sensitivity-density-minus-10.toml", "density ×0.90"),
            ("sensitivity-density-plus-10.toml", "density ×1.10"),
            ("sensitivity-heading-north.toml", "heading 90°"),
            ("sensitivity-heading-west.toml", "heading 180°"),
            ("sensitivity-no-rotation.toml", "non-rotating Earth"),
        ] {
            assert_eq!(
                shipped(file),
                PaperStudy::Map {
                    variations: vec![variation.into()]
                },
                "{file}"
            );
        }
        assert_eq!(
            shipped("sensitivity-dispersions.toml"),
            PaperStudy::FlownEntry { variations: vec![] }
        );
        // Not the paper's study, each for its own reason.
        for (file, why) in [
            (
                "smoke.toml",
                "dispersions over a design that varies α and γ",
            ),
            (
                "slurm-test.toml",
                "dispersions over a design that varies α and γ",
            ),
            ("guided-footprint.toml", "guided (predictor-corrector)"),
            (
                "guidance-comparison.toml",
                "guided (predictor-corrector, terminal-point)",
            ),
            (
                "guidance-comparison-stress.toml",
                "guided (predictor-corrector, terminal-point)",
            ),
        ] {
            match shipped(file) {
                PaperStudy::Other { reason } => assert!(reason.contains(why), "{file}: {reason}"),
                s => panic!("{file}: {s:?}"),
            }
            assert_eq!(shipped(file).figure_prefix("Fig. 8"), None);
        }
    }

    fn spec(body: &str) -> PaperStudy {
        let text = format!(
            "name = \"t\"\nseed = 1\nvehicles = [\"sphere-cone-45\", \"sphere-cone-60\", \
             \"truncated-sphere\"]\n{body}"
        );
        paper_study(Some(&parse_spec(&text, Path::new("t.toml")).unwrap()))
    }

    fn reason(s: PaperStudy) -> String {
        match s {
            PaperStudy::Other { reason } => reason,
            s => panic!("the paper's study: {s:?}"),
        }
    }

    #[test]
    fn each_condition_of_the_rule() {
        let grid = "[design]\nkind = \"grid\"\n[factors]\n\
                    alpha_deg = { start = -10.0, stop = 0.0, count = 5 }\n\
                    gamma_deg = { start = -7.5, stop = -5.5, count = 5 }\n";
        assert!(spec(grid).is_paper());
        // A design beside the flown entry: γ −7.5..−6.2 stops short of −6.13.
        let beside = grid.replace("stop = -5.5", "stop = -6.2");
        assert!(reason(spec(&beside)).contains("does not contain"));
        // One of α and γ only.
        let sweep = "[design]\nkind = \"grid\"\n[factors]\nalpha_deg = -3.52\n\
                     gamma_deg = { start = -7.5, stop = -5.5, count = 5 }\n";
        assert!(reason(spec(sweep)).contains("only one of"));
        // Another g limit, bank, altitude, speed.
        assert!(reason(spec(&format!("{grid}[limits]\ng_limit = 8.0\n"))).contains("g limit"));
        assert!(reason(spec(&format!("{grid}[entry]\nbank_deg = 30.0\n"))).contains("bank"));
        assert!(reason(spec(&format!("{grid}[entry]\naltitude_km = 125.0\n"))).contains("125"));
        assert!(
            reason(spec(&format!("{grid}[entry]\nvelocity_m_s = 10500.0\n"))).contains("10.50")
        );
        // 11.2 km/s is inside the range (a variation), 11.21 is not.
        assert!(spec(&format!("{grid}[entry]\nvelocity_m_s = 11200.0\n")).is_paper());
        assert!(!spec(&format!("{grid}[entry]\nvelocity_m_s = 11210.0\n")).is_paper());
        // A vehicle missing.
        let two = "name = \"t\"\nseed = 1\nvehicles = [\"sphere-cone-60\", \"truncated-sphere\"]\n";
        let s = paper_study(Some(
            &parse_spec(&format!("{two}{grid}"), Path::new("t.toml")).unwrap(),
        ));
        assert!(reason(s).contains("sphere-cone-45"));
        // The flown entry itself, fixed: dispersions allowed; 0.2° of α away is not it.
        let at = "[design]\nkind = \"monte-carlo\"\nsamples = 4\n[factors]\n\
                  alpha_deg = -3.52\ngamma_deg = -6.13\n\
                  [dispersions]\ncd_pct = { distribution = \"normal\", sd = 3.0 }\n";
        assert!(matches!(spec(at), PaperStudy::FlownEntry { .. }));
        assert!(reason(spec(&at.replace("-3.52", "-3.72"))).contains("not the paper's flown"));
        // A whole-profile density scale of 1.05 held fixed is a variation; 1 % wide is a
        // dispersion.
        let fixed = format!(
            "{grid}[dispersions]\ndensity_scale_pct = {{ distribution = \"uniform\", min = 4.999, max = 5.001 }}\n"
        );
        assert_eq!(
            spec(&fixed),
            PaperStudy::Map {
                variations: vec!["density ×1.05".into()]
            }
        );
        assert!(!spec(&fixed.replace("4.999", "4.0")).is_paper());
        assert!(!paper_study(None).is_paper());
    }

    #[test]
    fn near_is_half_a_step_of_the_papers_grid() {
        // Our paper grid's node nearest the flown entry: α −10 + 25·10/39 = −3.5897°,
        // γ −7.5 + 27·2/39 = −6.1154°: 0.0697° and 0.0146° away, inside 0.128° and 0.0256°.
        assert!(near_flown_entry(
            -10.0 + 25.0 * 10.0 / 39.0,
            -7.5 + 27.0 * 2.0 / 39.0
        ));
        // A grid of whole degrees and half degrees of γ: (−4, −6.0) is 0.48° and 0.13° away.
        assert!(!near_flown_entry(-4.0, -6.0));
        assert!(!near_flown_entry(-3.52, -6.16));
        assert!(near_flown_entry(-3.40, -6.11));
    }
}
