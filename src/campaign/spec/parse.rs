//! TOML text → validated [`CampaignSpec`], in two stages through the one spec front-end
//! ([`Document`]):
//!
//! 1. shape and types: the text is parsed into toml's spanned tree and deserialized into the
//!    serde structs of `raw.rs` (unknown keys, wrong types);
//! 2. the domain rules, by hand, below: ranges, what a key's presence requires or excludes,
//!    and the rules across sections (sizes, what the dispersions do to the design values).
//!
//! Every error names the file, the line and column, the dotted field path and what would have
//! been accepted. The first problem found is reported: stage 1 in document order, then stage
//! 2 in a fixed order (`name`, `description`, `seed`, `[[vehicle]]`, `vehicles`, `[entry]`,
//! `[design]`, `[factors]`, `[dispersions]`, `[integrator]`, `[limits]`, `[physics]`,
//! `[guidance]`, `[output]`, then the sizes, which span several sections).

use std::path::Path;

use super::document::{
    backticked, fields_of, quoted, suggestion, Document, OneOrMany, SpecError, Vocabulary,
};
use super::file::read_spec_file;
use super::limits::{
    MAX_ALTITUDE_KM, MAX_BATCHES, MAX_BATCH_SIZE, MAX_DISPERSION_PCT, MAX_HEATING_K, MAX_LIST_LEN,
    MAX_MASS_KG, MAX_RK4_DT_S, MAX_SIGMA_PCT, MAX_TARGET_CROSSRANGE_KM, MAX_TARGET_DOWNRANGE_KM,
    MAX_TERMINAL_POINT_DESIGN_POINTS, MAX_TOTAL_CASES, MAX_VEHICLES, MAX_VELOCITY_M_S, Z_MAX,
};
use super::model::{
    CampaignSpec, Correlation, DensityProfileSpec, Design, Dispersions, Distribution, Factor,
    FactorName, GuidanceSpec, Laws, NominalEntry, OutputSpec, TargetSpec, TrajectorySpec,
};
use super::names::{check_name, check_text, printable};
use super::raw::{
    RawCampaign, RawDesign, RawDispersions, RawDistribution, RawEntry, RawFactor, RawFactors,
    RawGuidance, RawIntegrator, RawLimits, RawOutput, RawPhysics, RawProfile, RawTarget,
    RawTrajectories, FACTOR_FORMS,
};
use super::vehicle::{VehicleDef, VehicleError};
use crate::campaign::dispersion::{Base, Form, DISPERSIONS};
use crate::campaign::sampling::copula::{Copula, NotPositiveDefinite};
use crate::campaign::sampling::dist::support;
use crate::campaign::sampling::gauss_markov::{DEFAULT_CORRELATION_KM, DEFAULT_SIGMA_PCT};
use crate::campaign::sampling::sobol::MAX_POINTS as MAX_SOBOL_POINTS;
use crate::guidance::options::{deadbands_crossed, SETTINGS};
use crate::guidance::GuidanceLaw;
use crate::integrate::{AdaptiveSettings, IntegratorChoice};
use crate::kernel::{Descent, KernelSettings};
use crate::physics::heating::{RadiativeModel, CONVECTIVE_MODEL};
use crate::physics::vehicle::{builtin, Vehicle, BUILTIN_NAMES};

// ---------------------------------------------------------------------------------------------
// Public API
// ---------------------------------------------------------------------------------------------

/// Reads ([`read_spec_file`]) and validates the campaign spec at `path`. A file that cannot be
/// read, is not a regular file, is over 1 MiB or is not UTF-8 is a [`SpecError`] too (without
/// a field).
pub fn load_spec(path: &Path) -> Result<CampaignSpec, SpecError> {
    let text = read_spec_file(path)?;
    parse_spec(&text, path)
}

/// Parses and validates the campaign spec `text`; `path` is where it came from (used in error
/// messages and stored in the result, never read).
pub fn parse_spec(text: &str, path: &Path) -> Result<CampaignSpec, SpecError> {
    let doc = Document::parse(text, path, &CampaignWords)?;
    Check {
        doc: &doc,
        factors: true,
    }
    .campaign()
}

/// The words the campaign spec's messages add: where a misplaced key belongs, and what a
/// value of the wrong type should be.
pub struct CampaignWords;

impl Vocabulary for CampaignWords {
    fn hint(&self, table: &str, key: &str) -> Option<String> {
        Some(match (table, key) {
            ("", "vehicle_defs" | "vehicle_def") => "define vehicles with [[vehicle]]".into(),
            ("", "sampling" | "doe") => "the design of experiments goes in [design]".into(),
            ("entry", "gamma_deg" | "alpha_deg" | "mass_kg") => format!(
                "`{key}` is not part of the nominal entry; give it in [factors] (a fixed value \
                 is fine)"
            ),
            ("factors", _) if fields_of::<RawDispersions>().contains(&key) => {
                format!("`{key}` is a dispersion, not a factor; give it in [dispersions]")
            }
            ("dispersions", _) if FactorName::from_key(key).is_some() => {
                format!("`{key}` cannot be dispersed; vary it as a factor in [factors] instead")
            }
            ("physics", "convective" | "radiative") => {
                format!("`{key}` goes in the heating table: heating = {{ {key} = \"...\" }}")
            }
            _ => return None,
        })
    }

    fn home(&self, key: &str) -> Option<&'static str> {
        if FactorName::from_key(key).is_some() && !fields_of::<RawEntry>().contains(&key) {
            return Some("[factors]");
        }
        let sections: [(&[&str], &'static str); 8] = [
            (
                fields_of::<RawEntry>(),
                "[entry] for a nominal value or [factors] to vary it",
            ),
            (fields_of::<RawDesign>(), "[design]"),
            (fields_of::<RawDispersions>(), "[dispersions]"),
            (fields_of::<RawIntegrator>(), "[integrator]"),
            (fields_of::<RawLimits>(), "[limits]"),
            (fields_of::<RawPhysics>(), "[physics]"),
            (fields_of::<RawOutput>(), "[output]"),
            (
                fields_of::<RawCampaign>(),
                "the top level, before any [table]",
            ),
        ];
        sections
            .iter()
            .find(|(keys, _)| keys.contains(&key))
            .map(|(_, home)| *home)
    }

    fn expected(&self, field: &str) -> Option<String> {
        // Array indices do not change what is expected.
        let mut f = String::with_capacity(field.len());
        let mut in_index = false;
        for c in field.chars() {
            match c {
                '[' => {
                    in_index = true;
                    f.push_str("[]");
                }
                ']' => in_index = false,
                c if !in_index => f.push(c),
                _ => {}
            }
        }
        let words = match f.as_str() {
            "seed" => "a non-negative integer",
            "vehicles" => {
                "an array of vehicle names, e.g. vehicles = [\"sphere-cone-45\"] (define your own \
                 vehicles with [[vehicle]], singular)"
            }
            "vehicle" => "an array of tables `[[vehicle]]` (double brackets, one per vehicle)",
            "vehicle[]" => "a vehicle table (`[[vehicle]]` or an inline table)",
            "design.samples" | "output.batch_size" | "guidance.max_predictions" => "an integer ≥ 1",
            "output.trajectories.every" => "a non-negative integer (0 = none)",
            "output.trajectories" => "a table { every = ..., best = ..., interval_s = ... }",
            "physics.heating" => {
                "a table, e.g. heating = { convective = \"sutton-graves\", radiative = \
                 \"tauber-sutton\" }"
            }
            "guidance.law" | "guidance.law[]" => "a string",
            "guidance.target" => TARGET_EXAMPLE,
            "dispersions.density_profile.sigma_pct" => "an array of [altitude_km, sigma_pct] pairs",
            "dispersions.density_profile.sigma_pct[]" => "an [altitude_km, sigma_pct] pair",
            f if f.starts_with("factors.") && f.ends_with(".count") => "an integer ≥ 1",
            f if f.starts_with("dispersions.")
                && f != "dispersions.density_profile"
                && f.matches('.').count() == 1 =>
            {
                "a distribution table, e.g. { distribution = \"normal\", sd = 1.0 }"
            }
            f if fields_of::<RawCampaign>().contains(&f)
                && !["name", "description"].contains(&f) =>
            {
                return Some(format!("a table `[{f}]`"));
            }
            _ => return None,
        };
        Some(words.to_string())
    }
}

/// Validates the `[guidance]` section of any spec (a mission's entry takes the same section as
/// a campaign, without the campaign's factors); the default (unguided) when it is absent.
pub fn check_guidance(
    doc: &Document<'_>,
    raw: Option<&RawGuidance>,
) -> Result<GuidanceSpec, SpecError> {
    Check {
        doc,
        factors: false,
    }
    .guidance(raw, &[])
}

impl CampaignSpec {
    /// A stable 128-bit digest (32 lowercase hex digits) of what the spec *means*: the seed, the
    /// resolved vehicles, the nominal entry, the design, the factors, the dispersions, the kernel
    /// settings and the output settings. The name, the description, the file's path and its
    /// layout (comments, whitespace, key order, `120` vs `120.0`) do not enter it; any change of
    /// a value that reaches the run does.
    ///
    /// The digest is 128-bit FNV-1a over a canonical serialisation of those parts (JSON in
    /// field order, numbers in their shortest round-trip form), so it changes only when a
    /// value does, not when a type's `Debug` output does. It is a change detector (to
    /// recognise that a campaign's outputs belong to this spec), not a cryptographic hash.
    pub fn spec_hash(&self) -> String {
        #[derive(serde::Serialize)]
        struct Meaning<'a> {
            seed: u64,
            vehicles: &'a [Vehicle],
            entry: &'a NominalEntry,
            design: &'a Design,
            factors: &'a [(FactorName, Factor)],
            dispersions: &'a Dispersions,
            kernel: &'a KernelSettings,
            // Absent while unguided, so that the specs of the open-loop study keep their hash.
            #[serde(skip_serializing_if = "GuidanceSpec::is_default")]
            guidance: &'a GuidanceSpec,
            output: &'a OutputSpec,
        }
        let meaning = Meaning {
            seed: self.seed,
            vehicles: &self.vehicles,
            entry: &self.entry,
            design: &self.design,
            factors: &self.factors,
            dispersions: &self.dispersions,
            kernel: &self.kernel,
            guidance: &self.guidance,
            output: &self.output,
        };
        // Plain data with string keys only: serialising cannot fail (the `Debug` rendering
        // stands in should it ever).
        let canonical = serde_json::to_string(&meaning).unwrap_or_else(|e| {
            format!(
                "{e}: {:?}",
                (self.seed, &self.vehicles, &self.entry, &self.factors)
            )
        });
        format!("{:032x}", fnv1a_128(canonical.as_bytes()))
    }
}

/// 128-bit FNV-1a (Fowler–Noll–Vo), with the standard offset basis and prime.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET_BASIS: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    bytes.iter().fold(OFFSET_BASIS, |h, &b| {
        (h ^ u128::from(b)).wrapping_mul(PRIME)
    })
}

// ---------------------------------------------------------------------------------------------

// ---------------------------------------------------------------------------------------------
// Vocabulary
// ---------------------------------------------------------------------------------------------

/// Top-level keys of a mission spec (`mission::spec`) that a campaign spec never has.
const MISSION_ONLY_KEYS: &[&str] = &[
    "epoch",
    "ephemeris",
    "gravity",
    "lunar_orbit",
    "engines",
    "escape",
    "correction",
    "sweep",
];

const DESIGN_KINDS: &[&str] = &["grid", "monte-carlo", "latin-hypercube", "sobol"];
const DISTRIBUTIONS: &[&str] = &["uniform", "normal", "truncated-normal"];
const GRID_KEYS: &[&str] = &["start", "stop", "count"];
const INTEGRATOR_METHODS: &[&str] = &["adaptive", "rk4"];
const ALONG_TRACK_KEYS: &[&str] = &["downrange_km", "crossrange_km"];
const GEOGRAPHIC_KEYS: &[&str] = &["latitude_deg", "longitude_deg"];
const TARGET_EXAMPLE: &str = "a table, e.g. target = { downrange_km = 3000.0, crossrange_km = \
                              0.0 } or target = { latitude_deg = -10.0, longitude_deg = 27.0 }";
const WHY_DOWNRANGE: &str = "half the Earth's circumference";

fn is_sampling(design: Design) -> bool {
    !matches!(design, Design::Grid)
}

fn design_kind(design: Design) -> &'static str {
    match design {
        Design::Grid => "grid",
        Design::MonteCarlo { .. } => "monte-carlo",
        Design::LatinHypercube { .. } => "latin-hypercube",
        Design::Sobol { .. } => "sobol",
    }
}

/// The number of levels of a grid-design factor.
fn levels(f: &Factor) -> u64 {
    match f {
        Factor::Fixed(_) | Factor::Distribution(_) => 1,
        Factor::Values(v) => v.len() as u64,
        Factor::Grid { count, .. } => *count as u64,
    }
}

/// Points per vehicle of a grid design: the product of the level counts (None on overflow).
fn grid_levels(factors: &[(FactorName, Factor)]) -> Option<u64> {
    factors
        .iter()
        .try_fold(1u64, |acc, (_, f)| acc.checked_mul(levels(f)))
}

/// The set of values a quantity may take (always finite).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Domain {
    /// Any finite number.
    Any,
    /// Strictly between −90 and 90 (degrees).
    Angle90,
    /// Strictly positive.
    Positive,
    /// Strictly positive and at most the bound (in the quantity's unit), for the reason given.
    PositiveUpTo(f64, &'static str),
    /// A percent departure from a positive nominal: above −100, at most MAX_DISPERSION_PCT.
    Percent,
    /// A signed percent departure: between ±MAX_DISPERSION_PCT.
    SignedPercent,
    /// Between the two bounds, both included.
    Between(f64, f64),
}

const WHY_VELOCITY: &str = "above any solar-system entry: meteoroids arrive at 72 km/s at most";
const WHY_ALTITUDE: &str = "the air there is 3e-15 of sea level: no entry starts higher";
const WHY_MASS: &str = "ten times the heaviest vehicle ever to enter";
const WHY_PERCENT: &str = "eleven times the nominal, far beyond a dispersion";

/// One end of a domain: the value and whether it is excluded.
#[derive(Clone, Copy)]
struct End {
    at: f64,
    open: bool,
}

impl Domain {
    /// The lower and upper ends.
    fn ends(self) -> (End, End) {
        let open = |at| End { at, open: true };
        let closed = |at| End { at, open: false };
        match self {
            Domain::Any => (closed(f64::MIN), closed(f64::MAX)),
            Domain::Angle90 => (open(-90.0), open(90.0)),
            Domain::Positive => (open(0.0), closed(f64::MAX)),
            Domain::PositiveUpTo(max, _) => (open(0.0), closed(max)),
            Domain::Percent => (open(-100.0), closed(MAX_DISPERSION_PCT)),
            Domain::SignedPercent => (closed(-MAX_DISPERSION_PCT), closed(MAX_DISPERSION_PCT)),
            Domain::Between(lo, hi) => (closed(lo), closed(hi)),
        }
    }

    fn above_lower(self, v: f64) -> bool {
        let (lo, _) = self.ends();
        if lo.open {
            v > lo.at
        } else {
            v >= lo.at
        }
    }

    fn below_upper(self, v: f64) -> bool {
        let (_, hi) = self.ends();
        if hi.open {
            v < hi.at
        } else {
            v <= hi.at
        }
    }

    fn contains(self, v: f64) -> bool {
        self.above_lower(v) && self.below_upper(v)
    }

    /// The whole domain, for messages: "strictly between -90 and 90 degrees".
    fn describe(self, unit: &str) -> String {
        match self {
            Domain::Any => "a finite number".to_string(),
            Domain::Angle90 => "strictly between -90 and 90 degrees".to_string(),
            Domain::Positive => format!("greater than 0{unit}"),
            Domain::PositiveUpTo(max, _) => format!("greater than 0{unit} and at most {max}{unit}"),
            Domain::Percent => format!("greater than -100 % and at most {MAX_DISPERSION_PCT} %"),
            Domain::SignedPercent => {
                format!("between -{MAX_DISPERSION_PCT} % and {MAX_DISPERSION_PCT} %")
            }
            Domain::Between(lo, hi) => format!("between {}{unit} and {}{unit}", show(lo), show(hi)),
        }
    }

    /// What `v` (outside the domain) violates: "must be greater than 0 m/s, got -1".
    fn violation(self, v: f64, unit: &str) -> String {
        let rule = match self {
            Domain::PositiveUpTo(max, why) if self.above_lower(v) => {
                format!("at most {max}{unit} ({why})")
            }
            Domain::Percent if self.above_lower(v) => {
                format!("at most {MAX_DISPERSION_PCT} % ({WHY_PERCENT})")
            }
            Domain::Percent => {
                "greater than -100 % (a departure of -100 % or less leaves nothing)".to_string()
            }
            Domain::SignedPercent => format!("{} ({WHY_PERCENT})", self.describe(unit)),
            Domain::PositiveUpTo(..) => Domain::Positive.describe(unit),
            _ => self.describe(unit),
        };
        format!("must be {rule}, got {}", show(v))
    }
}

/// A number as given, for a message: the shortest form that reads back to it, with an
/// exponent when it is very large or small (1e300, not 301 digits).
fn show(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-6..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A derived number for a message, to 6 significant digits (94.6, not 94.60000000000001).
fn num(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return show(x);
    }
    format!("{x:.5e}")
        .parse::<f64>()
        .map_or_else(|_| show(x), show)
}

/// `x` > 0 rounded down to 3 significant digits (strictly below x), for a suggested limit.
fn round_down(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let scale = 10f64.powi(x.log10().floor() as i32 - 2);
    let r = (x / scale).floor() * scale;
    if r >= x {
        ((x / scale).floor() - 1.0) * scale
    } else {
        r
    }
}

/// What the draws of a distribution must satisfy: the domain (and unit) of the quantity they
/// make and, for a dispersion of a design value, how it combines with that value.
struct Draws<'u> {
    domain: Domain,
    unit: &'u str,
    flown: Option<Flown>,
}

impl<'u> Draws<'u> {
    /// Draws that are the quantity itself.
    fn own(domain: Domain, unit: &'u str) -> Self {
        Self {
            domain,
            unit,
            flown: None,
        }
    }
}

/// The design values a dispersion applies to, and how.
struct Flown {
    /// The flown quantity, for messages.
    what: &'static str,
    /// The lowest and highest design value.
    lo: f64,
    hi: f64,
    /// Where the design values come from, for messages.
    from: String,
    op: Op,
}

#[derive(Clone, Copy)]
enum Op {
    /// design + draw
    Add,
    /// design × (1 + draw/100)
    Scale,
}

impl Op {
    /// Exactly as the expansion forms the flown value (so the extremes checked are the ones
    /// flown: both forms are monotone in each argument).
    fn apply(self, base: f64, x: f64) -> f64 {
        match self {
            Op::Add => base + x,
            Op::Scale => base * (1.0 + x / 100.0),
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Op::Add => "added to",
            Op::Scale => "as a percent change of",
        }
    }
}

/// The design values the additive and scaling dispersions apply to.
struct Bases {
    gamma: Draws<'static>,
    velocity: Draws<'static>,
    heading: Draws<'static>,
    mass: Draws<'static>,
}

impl Bases {
    fn of(&self, base: Base) -> &Draws<'static> {
        match base {
            Base::Gamma => &self.gamma,
            Base::Velocity => &self.velocity,
            Base::Heading => &self.heading,
            Base::Mass => &self.mass,
        }
    }

    fn new(entry: &EntryRead, factors: &[(FactorName, Factor)], vehicles: &[Vehicle]) -> Self {
        let given = |key: &str| entry.given.iter().any(|k| k == key);
        // A factor's range, or the nominal value of [entry] (or its default).
        let design = |name: FactorName, nominal: f64| -> (f64, f64, String) {
            match factors.iter().find(|(f, ..)| *f == name) {
                Some((_, f)) => {
                    let (lo, hi) = f.range();
                    (
                        lo,
                        hi,
                        format!("the design value of `factors.{}`", name.key()),
                    )
                }
                None if given(name.key()) => (
                    nominal,
                    nominal,
                    format!("the nominal `entry.{}`", name.key()),
                ),
                None => (
                    nominal,
                    nominal,
                    format!("the default `entry.{}`", name.key()),
                ),
            }
        };
        let draws = |what, (lo, hi, from), op, domain, unit| Draws {
            domain,
            unit,
            flown: Some(Flown {
                what,
                lo,
                hi,
                from,
                op,
            }),
        };
        let e = &entry.entry;
        let mass = match factors.iter().find(|(f, ..)| *f == FactorName::MassKg) {
            Some(_) => design(FactorName::MassKg, 0.0),
            None => {
                let lo = vehicles
                    .iter()
                    .map(|v| v.mass_kg)
                    .fold(f64::INFINITY, f64::min);
                let hi = vehicles.iter().map(|v| v.mass_kg).fold(0.0, f64::max);
                (lo, hi, "the vehicles' masses".to_string())
            }
        };
        Self {
            gamma: draws(
                "the flown entry flight-path angle",
                design(FactorName::GammaDeg, 0.0),
                Op::Add,
                Domain::Angle90,
                " deg",
            ),
            velocity: draws(
                "the flown entry velocity",
                design(FactorName::VelocityMS, e.velocity_m_s),
                Op::Add,
                Domain::PositiveUpTo(MAX_VELOCITY_M_S, WHY_VELOCITY),
                " m/s",
            ),
            heading: draws(
                "the flown heading",
                design(FactorName::HeadingDeg, e.heading_deg),
                Op::Add,
                Domain::Any,
                " deg",
            ),
            mass: draws("the flown mass", mass, Op::Scale, Domain::Positive, " kg"),
        }
    }
}

fn factor_domain(name: FactorName) -> (Domain, &'static str) {
    match name {
        FactorName::AlphaDeg | FactorName::GammaDeg | FactorName::LatitudeDeg => {
            (Domain::Angle90, " deg")
        }
        FactorName::BankDeg | FactorName::HeadingDeg | FactorName::LongitudeDeg => {
            (Domain::Any, " deg")
        }
        FactorName::VelocityMS => (Domain::PositiveUpTo(MAX_VELOCITY_M_S, WHY_VELOCITY), " m/s"),
        FactorName::AltitudeKm => (Domain::PositiveUpTo(MAX_ALTITUDE_KM, WHY_ALTITUDE), " km"),
        FactorName::MassKg => (Domain::PositiveUpTo(MAX_MASS_KG, WHY_MASS), " kg"),
        FactorName::TargetDownrangeKm => (
            Domain::PositiveUpTo(MAX_TARGET_DOWNRANGE_KM, WHY_DOWNRANGE),
            " km",
        ),
        FactorName::TargetCrossrangeKm => (
            Domain::Between(-MAX_TARGET_CROSSRANGE_KM, MAX_TARGET_CROSSRANGE_KM),
            " km",
        ),
    }
}

// ---------------------------------------------------------------------------------------------
// The validation pass
// ---------------------------------------------------------------------------------------------

type Res<T> = std::result::Result<T, SpecError>;

/// Values of `[entry]` the later cross-checks need.
struct EntryRead {
    entry: NominalEntry,
    altitude_km: f64,
    /// The keys given in `[entry]`.
    given: Vec<String>,
}

struct Check<'d> {
    doc: &'d Document<'d>,
    /// A campaign spec, with its design factors (a mission spec's `[guidance]` has none: its
    /// messages do not offer them).
    factors: bool,
}

/// Value rules shared by every section.
impl Check<'_> {
    /// A finite number; `-0.0` is read as `0.0`.
    fn number(&self, field: &str, v: f64) -> Res<f64> {
        if !v.is_finite() {
            return Err(self.doc.at(
                field,
                format!("must be a finite number, got `{}`", self.doc.snippet(field)),
            ));
        }
        Ok(v + 0.0)
    }

    /// A number in `domain`.
    fn number_in(&self, field: &str, v: f64, domain: Domain, unit: &str) -> Res<f64> {
        let v = self.number(field, v)?;
        if !domain.contains(v) {
            return Err(self.doc.at(field, domain.violation(v, unit)));
        }
        Ok(v)
    }

    /// An integer that fits a `u64`; `what` describes it in the message for a negative value.
    fn unsigned(&self, field: &str, v: i128, what: &str) -> Res<u64> {
        match u64::try_from(v) {
            Ok(v) => Ok(v),
            Err(_) if v < 0 => Err(self.doc.at(field, format!("must be {what}, got {v}"))),
            Err(_) => Err(self.doc.at(
                field,
                format!(
                    "must be {what} no larger than {}, got {}",
                    u64::MAX,
                    self.doc.snippet(field)
                ),
            )),
        }
    }

    /// An integer ≥ `min`.
    fn at_least(&self, field: &str, v: i128, min: u64) -> Res<u64> {
        if v < i128::from(min) {
            return Err(self
                .doc
                .at(field, format!("must be at least {min}, got {v}")));
        }
        self.unsigned(field, v, "a non-negative integer")
    }
}

impl Check<'_> {
    fn campaign(&self) -> Res<CampaignSpec> {
        let doc = self.doc;
        let top = doc.keys("");
        if top.is_empty() {
            return Err(doc.err(
                0..0,
                "",
                "the spec is empty; a campaign needs at least `name`, `seed`, `vehicles`, a \
                 [design] table and a [factors] table with alpha_deg and gamma_deg",
            ));
        }
        // Keys only a mission spec has: say which command reads it instead of naming the
        // first unknown key.
        if !doc.has("design") {
            if let Some((key, span)) = top
                .iter()
                .find(|(k, _)| MISSION_ONLY_KEYS.contains(&k.as_str()))
            {
                return Err(doc.err(
                    span.clone(),
                    key,
                    format!(
                        "this is a mission spec (it has `{key}` and no [design]): use `reentry \
                         mission {}`",
                        printable(&doc.path().display().to_string())
                    ),
                ));
            }
        }
        let raw: RawCampaign = doc.deserialize()?;

        let name = self.name(raw.name.as_deref())?;
        let description = raw.description.unwrap_or_default();
        check_text(&description).map_err(|m| doc.at("description", m))?;
        let seed = match raw.seed {
            Some(v) => self.unsigned("seed", v, "a non-negative integer")?,
            None => {
                return Err(doc.missing(
                    "",
                    "seed",
                    "missing required key `seed` (a non-negative integer, the root of every \
                     random draw of the campaign)",
                ))
            }
        };
        let defined = self.vehicle_defs(raw.vehicle.as_deref().unwrap_or_default())?;
        let vehicles = self.vehicles(raw.vehicles.as_deref(), &defined)?;
        let entry = self.entry(raw.entry.as_ref())?;
        let design = self.design(raw.design.as_ref())?;
        let factors = self.factors(raw.factors.as_ref(), design, &entry)?;
        let dispersions = self.dispersions(
            raw.dispersions.as_ref(),
            &Bases::new(&entry, &factors, &vehicles),
        )?;
        let integrator = self.integrator(raw.integrator.as_ref())?;
        let mut kernel = KernelSettings {
            integrator,
            ..KernelSettings::default()
        };
        self.limits(raw.limits.as_ref(), &mut kernel, &entry, &factors)?;
        self.physics(raw.physics.as_ref(), &mut kernel)?;
        let guidance = self.guidance(raw.guidance.as_ref(), &factors)?;
        let output = self.output(raw.output.as_ref())?;
        self.history_memory(&output, kernel.max_time_s)?;
        self.sizes(
            design,
            &factors,
            vehicles.len(),
            guidance.law.len(),
            &output,
        )?;
        self.terminal_point_points(&guidance, design, &factors, vehicles.len())?;

        Ok(CampaignSpec {
            name,
            description,
            seed,
            source_path: doc.path().to_path_buf(),
            source_text: doc.text().to_string(),
            vehicles,
            entry: entry.entry,
            design,
            factors,
            dispersions,
            kernel,
            guidance,
            output,
        })
    }

    fn name(&self, name: Option<&str>) -> Res<String> {
        let Some(name) = name else {
            return Err(self.doc.missing(
                "",
                "name",
                "missing required key `name` (letters, digits, `.`, `_` and `-`; it names the \
                 output directory)",
            ));
        };
        check_name("campaign", name).map_err(|m| self.doc.at("name", m))?;
        Ok(name.to_string())
    }

    /// Terminal-point guidance computes a reference per design point: at most
    /// [`MAX_TERMINAL_POINT_DESIGN_POINTS`] of them.
    fn terminal_point_points(
        &self,
        guidance: &GuidanceSpec,
        design: Design,
        factors: &[(FactorName, Factor)],
        n_vehicles: usize,
    ) -> Res<()> {
        if !guidance
            .law
            .as_slice()
            .contains(&GuidanceLaw::TerminalPoint)
        {
            return Ok(());
        }
        let per_vehicle = match design {
            Design::MonteCarlo { samples }
            | Design::LatinHypercube { samples }
            | Design::Sobol { samples } => {
                // Only the factors' draws make design points differ: all fixed, one point.
                let varies = factors.iter().any(|(_, f)| !matches!(f, Factor::Fixed(_)));
                if varies {
                    samples
                } else {
                    1
                }
            }
            Design::Grid => grid_levels(factors).unwrap_or(u64::MAX),
        };
        let points = per_vehicle.saturating_mul(n_vehicles as u64);
        if points <= MAX_TERMINAL_POINT_DESIGN_POINTS {
            return Ok(());
        }
        Err(self.doc.at(
            "guidance.law",
            format!(
                "terminal-point guidance computes a reference trajectory for each design point, and \
                 this campaign has up to {points}; at most {MAX_TERMINAL_POINT_DESIGN_POINTS} are \
                 allowed (fix the factors that need not vary, or draw them as dispersions, \
                 which share their design point's reference)"
            ),
        ))
    }

    /// The cases per vehicle and in all, checked against [`MAX_TOTAL_CASES`], and the batches
    /// they make, checked against [`MAX_BATCHES`]. Counts are multiplied with overflow checks.
    fn sizes(
        &self,
        design: Design,
        factors: &[(FactorName, Factor)],
        n_vehicles: usize,
        n_laws: usize,
        output: &OutputSpec,
    ) -> Res<()> {
        let doc = self.doc;
        // Where the size comes from: `design.samples`, or the [factors] of a grid.
        let (span, field, per_vehicle, what) = match design {
            Design::MonteCarlo { samples }
            | Design::LatinHypercube { samples }
            | Design::Sobol { samples } => (
                doc.value_span("design.samples"),
                "design.samples",
                samples,
                format!("{samples} samples"),
            ),
            Design::Grid => {
                let levels = grid_levels(factors).unwrap_or(u64::MAX);
                (
                    doc.key_span("factors"),
                    "factors",
                    levels,
                    format!("{levels} grid points"),
                )
            }
        };
        // Each law flies every vehicle's cases.
        let vehicles = u64::try_from(n_vehicles * n_laws).unwrap_or(u64::MAX);
        let laws = if n_laws > 1 {
            format!(" × {n_laws} laws")
        } else {
            String::new()
        };
        let total = per_vehicle
            .checked_mul(vehicles)
            .filter(|&t| t <= MAX_TOTAL_CASES)
            .ok_or_else(|| {
                let product = match per_vehicle.checked_mul(vehicles) {
                    Some(t) => format!("{t} cases"),
                    None => format!("more than {} cases", u64::MAX),
                };
                doc.err(
                    span.clone(),
                    field,
                    format!(
                        "{what} × {n_vehicles} vehicles{laws} = {product}, more than the \
                         {MAX_TOTAL_CASES} a campaign may have; use fewer cases or vehicles, or \
                         split the campaign"
                    ),
                )
            })?;
        let batches = total.div_ceil(output.batch_size);
        if batches > MAX_BATCHES {
            let (span, how) = if doc.has("output.batch_size") {
                (doc.value_span("output.batch_size"), "")
            } else {
                (span, " (the default)")
            };
            return Err(doc.err(
                span,
                "output.batch_size",
                format!(
                    "{total} cases in batches of {}{how} make {batches} part files, more than \
                     the {MAX_BATCHES} a campaign may have; raise output.batch_size to at least \
                     {}",
                    output.batch_size,
                    total.div_ceil(MAX_BATCHES)
                ),
            ));
        }
        Ok(())
    }

    /// Refuses a history request whose batch would not fit in memory: a batch holds the
    /// histories it keeps until its part file is written. A flight is taken at most
    /// `TYPICAL_FLIGHT_S` long (a lunar return lasts 1,000–2,000 s to splashdown, a skip up
    /// to 3,000 s), not `limits.max_time_s`, so a spec that fits in practice is not refused.
    fn history_memory(&self, output: &OutputSpec, max_time_s: f64) -> Res<()> {
        const TYPICAL_FLIGHT_S: f64 = 3000.0;
        const MAX_BYTES: f64 = 4.0 * (1u64 << 30) as f64;
        let Some(t) = &output.trajectories else {
            return Ok(());
        };
        let kept = if t.every == 0 {
            0
        } else {
            output.batch_size.div_ceil(t.every)
        };
        let samples = max_time_s.min(TYPICAL_FLIGHT_S) / t.interval_s + 2.0;
        let bytes = kept as f64 * samples * crate::kernel::SAMPLE_BYTES as f64;
        if bytes <= MAX_BYTES {
            return Ok(());
        }
        let field = if self.doc.has("output.trajectories.every") {
            "output.trajectories.every"
        } else {
            "output.trajectories"
        };
        Err(self.doc.at(
            field,
            format!(
                "{}, sampled every {} s, in batches of {} cases hold about {:.1} GiB per \
                 batch in memory, more than the 4 GiB allowed; raise \
                 output.trajectories.every or interval_s, or lower output.batch_size",
                if t.every == 1 {
                    "the histories of every case".to_string()
                } else {
                    format!("the histories of 1 case in {}", t.every)
                },
                t.interval_s,
                output.batch_size,
                bytes / (1u64 << 30) as f64
            ),
        ))
    }

    /// The `[[vehicle]]` definitions, validated, in document order.
    fn vehicle_defs(&self, defs: &[VehicleDef]) -> Res<Vec<Vehicle>> {
        let doc = self.doc;
        let mut out: Vec<Vehicle> = Vec::new();
        for (i, def) in defs.iter().enumerate() {
            let item = format!("vehicle[{i}]");
            let vehicle = def
                .to_vehicle()
                .map_err(|e| self.vehicle_error(&item, &e))?;
            let name_field = format!("{item}.name");
            // The vehicle's name is its `name`, or its `base`'s.
            let name_span = if doc.has(&name_field) || !doc.has(&format!("{item}.base")) {
                doc.key_span(&name_field)
            } else {
                doc.key_span(&format!("{item}.base"))
            };
            check_name("vehicle", &vehicle.name)
                .map_err(|m| doc.err(name_span.clone(), &name_field, m))?;
            if vehicle.mass_kg > MAX_MASS_KG {
                return Err(doc.at_key(
                    &format!("{item}.mass_kg"),
                    Domain::PositiveUpTo(MAX_MASS_KG, WHY_MASS).violation(vehicle.mass_kg, " kg"),
                ));
            }
            if BUILTIN_NAMES.contains(&vehicle.name.as_str()) {
                return Err(doc.err(
                    name_span,
                    &name_field,
                    format!(
                        "\"{}\" is the name of a built-in vehicle; a [[vehicle]] needs a name of \
                         its own (built-in names: {})",
                        vehicle.name,
                        quoted(&BUILTIN_NAMES)
                    ),
                ));
            }
            if let Some(j) = out.iter().position(|v| v.name == vehicle.name) {
                return Err(doc.err(
                    name_span,
                    &name_field,
                    format!(
                        "vehicle \"{}\" is already defined by the [[vehicle]] at line {}; \
                         names must be unique",
                        vehicle.name,
                        doc.line_of(&format!("vehicle[{j}]"))
                    ),
                ));
            }
            out.push(vehicle);
        }
        Ok(out)
    }

    fn vehicle_error(&self, item: &str, e: &VehicleError) -> SpecError {
        let message = printable(&e.to_string());
        match e.field() {
            Some(f) => self.doc.at_key(&format!("{item}.{f}"), message),
            None => self.doc.at(item, message),
        }
    }

    fn vehicles(&self, names: Option<&[String]>, defined: &[Vehicle]) -> Res<Vec<Vehicle>> {
        let doc = self.doc;
        let Some(names) = names else {
            return Err(doc.missing(
                "",
                "vehicles",
                format!(
                    "missing required key `vehicles` (a list of vehicle names: built-in {} or \
                     names defined in [[vehicle]])",
                    quoted(&BUILTIN_NAMES)
                ),
            ));
        };
        if names.is_empty() {
            return Err(doc.at(
                "vehicles",
                format!(
                    "must list at least one vehicle; allowed: {}",
                    allowed_vehicles(defined)
                ),
            ));
        }
        if names.len() > MAX_VEHICLES {
            return Err(doc.at(
                "vehicles",
                format!(
                    "lists {} vehicles; at most {MAX_VEHICLES} are allowed",
                    names.len()
                ),
            ));
        }
        let mut out: Vec<Vehicle> = Vec::with_capacity(names.len());
        for (i, name) in names.iter().enumerate() {
            let field = format!("vehicles[{i}]");
            if let Some(j) = out.iter().position(|v| v.name == *name) {
                return Err(doc.at(
                    &field,
                    format!(
                        "duplicate vehicle \"{}\" (already vehicles[{j}]); list each vehicle once",
                        printable(name)
                    ),
                ));
            }
            let vehicle = defined
                .iter()
                .find(|v| v.name == *name)
                .cloned()
                .or_else(|| builtin(name));
            match vehicle {
                Some(v) => out.push(v),
                None => {
                    let names: Vec<&str> = BUILTIN_NAMES
                        .iter()
                        .copied()
                        .chain(defined.iter().map(|v| v.name.as_str()))
                        .collect();
                    let hint = suggestion(name, &names)
                        .map(|s| format!(" (did you mean \"{s}\"?)"))
                        .unwrap_or_default();
                    return Err(doc.at(
                        &field,
                        format!(
                            "unknown vehicle \"{}\"{hint}; allowed: {}",
                            printable(name),
                            allowed_vehicles(defined)
                        ),
                    ));
                }
            }
        }
        Ok(out)
    }

    fn entry(&self, raw: Option<&RawEntry>) -> Res<EntryRead> {
        let mut read = EntryRead {
            entry: NominalEntry::default(),
            altitude_km: NominalEntry::default().altitude_m / 1000.0,
            given: Vec::new(),
        };
        let Some(r) = raw else {
            return Ok(read);
        };
        read.given = self.doc.keys("entry").into_iter().map(|(k, _)| k).collect();
        let e = &mut read.entry;
        if let Some(v) = r.altitude_km {
            let (domain, unit) = factor_domain(FactorName::AltitudeKm);
            read.altitude_km = self.number_in("entry.altitude_km", v, domain, unit)?;
            e.altitude_m = read.altitude_km * 1000.0;
        }
        if let Some(v) = r.velocity_m_s {
            let (domain, unit) = factor_domain(FactorName::VelocityMS);
            e.velocity_m_s = self.number_in("entry.velocity_m_s", v, domain, unit)?;
        }
        if let Some(v) = r.heading_deg {
            e.heading_deg = self.number("entry.heading_deg", v)?;
        }
        if let Some(v) = r.latitude_deg {
            e.latitude_deg = self.number_in("entry.latitude_deg", v, Domain::Angle90, " deg")?;
        }
        if let Some(v) = r.longitude_deg {
            e.longitude_deg = self.number("entry.longitude_deg", v)?;
        }
        if let Some(v) = r.bank_deg {
            e.bank_deg = self.number("entry.bank_deg", v)?;
        }
        Ok(read)
    }

    fn design(&self, raw: Option<&RawDesign>) -> Res<Design> {
        let doc = self.doc;
        let Some(d) = raw else {
            return Err(doc.missing(
                "",
                "design",
                format!(
                    "missing required table [design] (with kind = one of {})",
                    quoted(DESIGN_KINDS)
                ),
            ));
        };
        let Some(kind) = &d.kind else {
            return Err(doc.missing(
                "design",
                "kind",
                format!(
                    "missing required key `kind`; allowed: {}",
                    quoted(DESIGN_KINDS)
                ),
            ));
        };
        let kind = self.doc.choice("design.kind", kind, DESIGN_KINDS)?;
        if kind == "grid" {
            if d.samples.is_some() {
                return Err(doc.at_key(
                    "design.samples",
                    "not applicable to kind = \"grid\": a grid's size is the product of its \
                     factors' level counts; remove `samples` or choose a sampling kind \
                     (\"monte-carlo\", \"latin-hypercube\", \"sobol\")",
                ));
            }
            return Ok(Design::Grid);
        }
        let Some(samples) = d.samples else {
            return Err(doc.missing(
                "design",
                "samples",
                format!(
                    "missing: kind = \"{kind}\" needs `samples`, the number of cases per \
                     vehicle (an integer ≥ 1)"
                ),
            ));
        };
        let samples = self.at_least("design.samples", samples, 1)?;
        if samples > MAX_TOTAL_CASES {
            return Err(doc.at(
                "design.samples",
                format!(
                    "must be at most {MAX_TOTAL_CASES}, the most cases a campaign may have, got \
                     {samples}"
                ),
            ));
        }
        if kind == "sobol" && samples > MAX_SOBOL_POINTS {
            return Err(doc.at(
                "design.samples",
                format!(
                    "kind = \"sobol\" supports at most {MAX_SOBOL_POINTS} samples (2^32), got \
                     {samples}; use \"monte-carlo\" or \"latin-hypercube\" for more"
                ),
            ));
        }
        Ok(match kind {
            "monte-carlo" => Design::MonteCarlo { samples },
            "latin-hypercube" => Design::LatinHypercube { samples },
            _ => Design::Sobol { samples },
        })
    }

    /// The factors in [`FactorName::ALL`] order.
    fn factors(
        &self,
        raw: Option<&RawFactors>,
        design: Design,
        entry: &EntryRead,
    ) -> Res<Vec<(FactorName, Factor)>> {
        let doc = self.doc;
        let Some(r) = raw else {
            return Err(doc.missing(
                "",
                "factors",
                "missing required table [factors] (alpha_deg and gamma_deg at least)",
            ));
        };
        let mut out = Vec::new();
        for name in FactorName::ALL {
            let key = name.key();
            let field = format!("factors.{key}");
            let given = match name {
                FactorName::AlphaDeg => &r.alpha_deg,
                FactorName::GammaDeg => &r.gamma_deg,
                FactorName::BankDeg => &r.bank_deg,
                FactorName::VelocityMS => &r.velocity_m_s,
                FactorName::AltitudeKm => &r.altitude_km,
                FactorName::HeadingDeg => &r.heading_deg,
                FactorName::LatitudeDeg => &r.latitude_deg,
                FactorName::LongitudeDeg => &r.longitude_deg,
                FactorName::MassKg => &r.mass_kg,
                FactorName::TargetDownrangeKm => &r.target_downrange_km,
                FactorName::TargetCrossrangeKm => &r.target_crossrange_km,
            };
            let Some(f) = given else {
                if matches!(name, FactorName::AlphaDeg | FactorName::GammaDeg) {
                    return Err(doc.missing(
                        "factors",
                        key,
                        format!(
                            "missing required factor `{key}`; every design needs alpha_deg and \
                             gamma_deg (a fixed value such as {key} = -5.0 is fine)"
                        ),
                    ));
                }
                continue;
            };
            if entry.given.iter().any(|k| k == key) {
                return Err(doc.at_key(
                    &field,
                    format!(
                        "`{key}` is given both in [entry] (`entry.{key}`, line {}) and in \
                         [factors] (`factors.{key}`); give it in one place: [entry] for the \
                         nominal value, [factors] to vary it",
                        doc.line_of(&format!("entry.{key}"))
                    ),
                ));
            }
            out.push((name, self.factor(&field, f, name, design)?));
        }

        if design == Design::Grid {
            let counts: Vec<String> = out.iter().map(|(_, f)| levels(f).to_string()).collect();
            let product = match grid_levels(&out) {
                Some(n) if n <= MAX_TOTAL_CASES => None,
                Some(n) => Some(n.to_string()),
                None => Some(format!("more than {}", u64::MAX)),
            };
            if let Some(product) = product {
                return Err(doc.at(
                    "factors",
                    format!(
                        "the grid has {} = {product} points per vehicle, more than the \
                         {MAX_TOTAL_CASES} cases a campaign may have; reduce the level counts",
                        counts.join(" × ")
                    ),
                ));
            }
        }
        Ok(out)
    }

    fn factor(&self, field: &str, f: &RawFactor, name: FactorName, design: Design) -> Res<Factor> {
        let doc = self.doc;
        let (domain, unit) = factor_domain(name);
        match f {
            RawFactor::Fixed(v) => Ok(Factor::Fixed(self.number_in(field, *v, domain, unit)?)),
            RawFactor::List(items) => {
                if items.is_empty() {
                    return Err(doc.at(
                        field,
                        "the list of values is empty; give at least one value",
                    ));
                }
                if items.len() > MAX_LIST_LEN {
                    return Err(doc.at(
                        field,
                        format!(
                            "lists {} values; at most {MAX_LIST_LEN} are allowed (use a grid \
                             range {{ start, stop, count }} for evenly spaced levels)",
                            items.len()
                        ),
                    ));
                }
                let values = items
                    .iter()
                    .enumerate()
                    .map(|(i, v)| self.number_in(&format!("{field}[{i}]"), *v, domain, unit))
                    .collect::<Res<Vec<f64>>>()?;
                Ok(Factor::Values(values))
            }
            RawFactor::Table(t) if t.distribution.is_some() => {
                if !is_sampling(design) {
                    return Err(doc.at(
                        field,
                        "a distribution needs a sampling design (kind = \"monte-carlo\", \
                         \"latin-hypercube\" or \"sobol\"); kind = \"grid\" needs values (a \
                         list), a grid range { start, stop, count } or a fixed value",
                    ));
                }
                let d = self.distribution(field, t, None, domain, unit)?;
                Ok(Factor::Distribution(d))
            }
            RawFactor::Table(t) if t.start.is_some() || t.stop.is_some() || t.count.is_some() => {
                if is_sampling(design) {
                    return Err(doc.at(
                        field,
                        format!(
                            "a grid range {{ start, stop, count }} needs kind = \"grid\"; in a \
                             sampling design (kind = \"{}\") use distribution = \"uniform\" \
                             with min and max (or a list of values)",
                            design_kind(design)
                        ),
                    ));
                }
                self.grid(field, t, domain, unit)
            }
            RawFactor::Table(_) => Err(doc.at(
                field,
                format!(
                    "a factor table needs `distribution` or `start`/`stop`/`count`; a factor \
                     is {FACTOR_FORMS}"
                ),
            )),
        }
    }

    fn grid(&self, field: &str, t: &RawDistribution, domain: Domain, unit: &str) -> Res<Factor> {
        let doc = self.doc;
        doc.check_keys(field, GRID_KEYS, |_| None)?;
        let missing = |key: &str| {
            doc.missing(
                field,
                key,
                format!("missing `{key}`; a grid range needs start, stop and count"),
            )
        };
        let start = t.start.ok_or_else(|| missing("start"))?;
        let stop = t.stop.ok_or_else(|| missing("stop"))?;
        let count = t.count.ok_or_else(|| missing("count"))?;
        let (start_f, stop_f, count_f) = (
            format!("{field}.start"),
            format!("{field}.stop"),
            format!("{field}.count"),
        );
        let start = self.number_in(&start_f, start, domain, unit)?;
        let stop = self.number_in(&stop_f, stop, domain, unit)?;
        let count = self.at_least(&count_f, count, 1)?;
        if count > MAX_TOTAL_CASES {
            return Err(doc.at(
                &count_f,
                format!(
                    "must be at most {MAX_TOTAL_CASES}, the most cases a campaign may have, got \
                     {count}"
                ),
            ));
        }
        let (start_s, stop_s) = (show(start), show(stop));
        if start > stop {
            return Err(doc.at(
                &start_f,
                format!(
                    "the range is reversed: start = {start_s} is greater than stop = {stop_s}; a \
                     grid range runs upward (swap start and stop)"
                ),
            ));
        }
        if start == stop && count > 1 {
            return Err(doc.at(
                &count_f,
                format!(
                    "start = stop = {start_s} gives a single level, but count = {count}; use \
                     count = 1 (or a fixed value), or widen the range"
                ),
            ));
        }
        if start < stop && count == 1 {
            return Err(doc.at(
                &count_f,
                format!(
                    "count = 1 cannot span start = {start_s} to stop = {stop_s}; use count ≥ 2, or a \
                     fixed value for a single level"
                ),
            ));
        }
        let count = usize::try_from(count)
            .map_err(|_| doc.at(&count_f, "is too large for this platform"))?;
        Ok(Factor::Grid { start, stop, count })
    }

    /// A distribution table at `field`. `mean_default`: the mean when `mean` is left out
    /// (`None` = the mean is required). Every value it can draw must lie in `domain`: the
    /// bounds (`min`, `max`) of a uniform or truncated normal, and mean ± Z_MAX·sd of a normal.
    fn distribution(
        &self,
        field: &str,
        t: &RawDistribution,
        mean_default: Option<f64>,
        domain: Domain,
        unit: &str,
    ) -> Res<Distribution> {
        let doc = self.doc;
        let Some(kind) = &t.distribution else {
            return Err(doc.missing(
                field,
                "distribution",
                format!(
                    "missing `distribution`; a distribution table is e.g. {{ distribution = \
                     \"normal\", sd = 1.0 }}; allowed distributions: {}",
                    quoted(DISTRIBUTIONS)
                ),
            ));
        };
        let kind = self
            .doc
            .choice(&format!("{field}.distribution"), kind, DISTRIBUTIONS)?;
        let keys: &[&str] = match kind {
            "uniform" => &["distribution", "min", "max"],
            "normal" => &["distribution", "mean", "sd"],
            _ => &["distribution", "mean", "sd", "min", "max"],
        };
        doc.check_keys(field, keys, |key| {
            let hint = match (kind, key) {
                ("normal", "min" | "max") => {
                    "use distribution = \"truncated-normal\" to bound a normal"
                }
                ("uniform", "mean" | "sd") => {
                    "a uniform distribution takes min and max; use \"normal\" or \
                     \"truncated-normal\" for mean and sd"
                }
                _ => return None,
            };
            Some(format!(
                "`{key}` does not apply to distribution = \"{kind}\": {hint}"
            ))
        })?;

        let at = |key: &str| format!("{field}.{key}");
        let missing = |key: &str| {
            doc.missing(
                field,
                key,
                format!(
                    "missing `{key}`; distribution = \"{kind}\" takes {}",
                    backticked(&keys[1..])
                ),
            )
        };
        let bounds = || -> Res<(f64, f64)> {
            let min = t.min.ok_or_else(|| missing("min"))?;
            let max = t.max.ok_or_else(|| missing("max"))?;
            let min = self.number_in(&at("min"), min, domain, unit)?;
            let max = self.number_in(&at("max"), max, domain, unit)?;
            if min >= max {
                return Err(doc.at(
                    &at("min"),
                    format!("min = {} must be less than max = {}", show(min), show(max)),
                ));
            }
            Ok((min, max))
        };
        let mean_sd = || -> Res<(f64, f64)> {
            let mean = match (t.mean, mean_default) {
                (Some(m), _) => self.number(&at("mean"), m)?,
                (None, Some(m)) => m,
                (None, None) => return Err(missing("mean")),
            };
            let sd = t.sd.ok_or_else(|| missing("sd"))?;
            let sd = self.number(&at("sd"), sd)?;
            if sd <= 0.0 {
                return Err(doc.at(
                    &at("sd"),
                    format!(
                        "the standard deviation must be greater than 0, got {} (leave the \
                         quantity out, or give it a fixed value, for no spread)",
                        show(sd)
                    ),
                ));
            }
            Ok((mean, sd))
        };

        Ok(match kind {
            "uniform" => {
                let (min, max) = bounds()?;
                Distribution::Uniform { min, max }
            }
            "normal" => {
                let (mean, sd) = mean_sd()?;
                let d = Distribution::Normal { mean, sd };
                self.check_draws(field, &d, &Draws::own(domain, unit))?;
                d
            }
            _ => {
                let (mean, sd) = mean_sd()?;
                let (min, max) = bounds()?;
                Distribution::TruncatedNormal { mean, sd, min, max }
            }
        })
    }

    fn dispersions(&self, raw: Option<&RawDispersions>, bases: &Bases) -> Res<Dispersions> {
        let mut d = Dispersions::default();
        let Some(r) = raw else {
            return Ok(d);
        };
        // In document order, so that the first problem written is the one reported.
        for (key, _) in self.doc.keys("dispersions") {
            let field = format!("dispersions.{key}");
            if key == "density_profile" {
                d.density_profile = self.density_profile(&field, r.density_profile.as_ref())?;
                continue;
            }
            // Read once every dispersion is (it names them).
            if key == "correlation" {
                continue;
            }
            // Unknown keys are refused when deserializing.
            let Some(i) = DISPERSIONS.iter().position(|k| k.key == key) else {
                continue;
            };
            let Some(t) = &r.scalars[i] else { continue };
            let kind = &DISPERSIONS[i];
            let domain = match kind.form {
                Form::Percent | Form::Factor => Domain::Percent,
                Form::SignedPercent => Domain::SignedPercent,
                Form::Added => Domain::Any,
            };
            let unit = format!(" {}", kind.key_unit());
            let dist = self.distribution(&field, t, Some(0.0), domain, &unit)?;
            // What the dispersion is added to or scales must stay physical as flown.
            if let Some(base) = kind.base {
                self.check_draws(&field, &dist, bases.of(base))?;
            }
            d.scalars[i] = Some(dist);
        }
        if let Some(given) = &r.correlation {
            d.correlation = Some(self.correlation(given, &d)?);
        }
        Ok(d)
    }

    /// `[dispersions] correlation`: pairs of dispersed scalars and the correlation of their
    /// normal scores, making a positive-definite matrix (a Gaussian copula; each marginal
    /// stays as given).
    fn correlation(&self, given: &[(String, String, f64)], d: &Dispersions) -> Res<Correlation> {
        let doc = self.doc;
        let mut pairs: Vec<(usize, usize, f64)> = Vec::with_capacity(given.len());
        for (i, (a, b, r)) in given.iter().enumerate() {
            let field = format!("dispersions.correlation[{i}]");
            let position = |name: &str| -> Res<usize> {
                let keys: Vec<&str> = DISPERSIONS.iter().map(|k| k.key).collect();
                match DISPERSIONS.iter().position(|k| k.key == name) {
                    None => Err(doc.at(
                        &field,
                        format!(
                            "\"{}\" is not a scalar dispersion; correlations are between {}",
                            printable(name),
                            quoted(&keys)
                        ),
                    )),
                    Some(k) if d.scalars[k].is_none() => Err(doc.at(
                        &field,
                        format!(
                            "\"{name}\" is not dispersed: give it a distribution in \
                             [dispersions] to correlate it"
                        ),
                    )),
                    Some(k) => Ok(k),
                }
            };
            let (ka, kb) = (position(a)?, position(b)?);
            if ka == kb {
                return Err(doc.at(
                    &field,
                    format!("\"{a}\" is paired with itself; a correlation names two dispersions"),
                ));
            }
            if !(r.is_finite() && r.abs() <= 1.0) {
                return Err(doc.at(
                    &field,
                    format!("the correlation must be between -1 and 1, got {}", show(*r)),
                ));
            }
            let same = |&(x, y, _): &(usize, usize, f64)| (x, y) == (ka, kb) || (x, y) == (kb, ka);
            if let Some(j) = pairs.iter().position(same) {
                return Err(doc.at(
                    &field,
                    format!("\"{a}\" and \"{b}\" are paired twice (already correlation[{j}]); give each pair once"),
                ));
            }
            pairs.push((ka, kb, *r));
        }
        let mut members: Vec<usize> = pairs.iter().flat_map(|&(a, b, _)| [a, b]).collect();
        members.sort_unstable();
        members.dedup();
        let at = |k: usize| members.iter().position(|&m| m == k).expect("a member");
        let local: Vec<(usize, usize, f64)> =
            pairs.iter().map(|&(a, b, r)| (at(a), at(b), r)).collect();
        let names: Vec<&str> = members.iter().map(|&k| DISPERSIONS[k].key).collect();
        let copula = Copula::new(members.clone(), &local).map_err(|e| {
            let NotPositiveDefinite::Eigen {
                smallest,
                scale_below,
            } = e;
            doc.at(
                "dispersions.correlation",
                format!(
                    "the correlation matrix of {} is not positive definite (its smallest \
                     eigenvalue is {}), so no draws can have these correlations; weaken them: \
                     every correlation multiplied by less than {} gives a valid matrix",
                    quoted(&names),
                    show((smallest * 1e4).round() / 1e4),
                    // Rounded down, so that the factor said is one that works.
                    show((scale_below * 1e4).floor() / 1e4)
                ),
            )
        })?;
        Ok(Correlation {
            pairs: pairs
                .iter()
                .map(|&(a, b, r)| (DISPERSIONS[a].key, DISPERSIONS[b].key, r))
                .collect(),
            copula,
        })
    }

    /// Refuses the distribution at `field` if a value it can draw ([`support`]: a uniform's
    /// or truncated normal's bounds, mean ± Z_MAX·sd for a normal), taken alone or combined with
    /// the design values it applies to, leaves the domain. The error points at the parameter
    /// to change and says which distributions would fit.
    fn check_draws(&self, field: &str, d: &Distribution, w: &Draws) -> Res<()> {
        let (dlo, dhi) = support(d);
        let at = |base: f64, x: f64| match &w.flown {
            None => x,
            Some(f) => f.op.apply(base, x),
        };
        let (base_lo, base_hi) = w.flown.as_ref().map_or((0.0, 0.0), |f| (f.lo, f.hi));
        let (flo, fhi) = (at(base_lo, dlo), at(base_hi, dhi));
        let low_bad = !w.domain.contains(flo);
        if !low_bad && w.domain.contains(fhi) {
            return Ok(());
        }
        let reach = if low_bad { flo } else { fhi };

        // The range a draw must stay in, for the advice.
        let (lo, hi) = w.domain.ends();
        let (a, b) = match &w.flown {
            Some(Flown { op: Op::Add, .. }) => (lo.at - base_lo, hi.at - base_hi),
            Some(Flown { op: Op::Scale, .. }) => (-100.0, MAX_DISPERSION_PCT),
            None => (lo.at, hi.at),
        };
        let allowed = format!(
            "{}{}, {}{}",
            if lo.open { "(" } else { "[" },
            num(a),
            num(b),
            if hi.open { ")" } else { "]" }
        );
        let fits = |x: f64| x > a && x < b;

        let (key, draws, advice) = match *d {
            Distribution::Normal { mean, sd } => {
                let draws = format!(
                    "a normal with mean {} and sd {} draws from mean ± {Z_MAX} sd = [{}, {}] (no \
                     draw goes further)",
                    num(mean),
                    num(sd),
                    num(dlo),
                    num(dhi)
                );
                if fits(mean) {
                    // The widest sd whose draws fit, rounded down, and checked as sampled (at
                    // the scale of rounding, mean ± Z_MAX·sd may still reach an end).
                    let draws_fit = |sd: f64| {
                        let (lo, hi) = support(&Distribution::Normal { mean, sd });
                        w.domain.contains(at(base_lo, lo)) && w.domain.contains(at(base_hi, hi))
                    };
                    let mut sd_max = round_down((mean - a).min(b - mean) / Z_MAX);
                    for _ in 0..60 {
                        if draws_fit(sd_max) {
                            break;
                        }
                        sd_max = round_down(sd_max / 2.0);
                    }
                    let smaller = if draws_fit(sd_max) {
                        format!("use sd ≤ {}, or ", num(sd_max))
                    } else {
                        "use ".to_string()
                    };
                    let advice = format!(
                        "{smaller}distribution = \"truncated-normal\" with min and max inside \
                         {allowed}, or \"uniform\" within it"
                    );
                    ("sd", draws, advice)
                } else {
                    let advice = format!(
                        "the mean itself is outside {allowed}: use a mean inside it, or \
                         distribution = \"truncated-normal\" or \"uniform\" with min and max \
                         inside it"
                    );
                    ("mean", draws, advice)
                }
            }
            _ => (
                if low_bad { "min" } else { "max" },
                format!("the draws run from {} to {}", num(dlo), num(dhi)),
                format!("keep min and max inside {allowed}"),
            ),
        };
        let message = match &w.flown {
            None => format!(
                "{draws}, but `{field}` must be {}; {advice}",
                w.domain.describe(w.unit)
            ),
            Some(f) => {
                let design = if f.lo == f.hi {
                    num(f.lo)
                } else {
                    format!("{} to {}", num(f.lo), num(f.hi))
                };
                format!(
                    "{draws}; {} {} ({design}) that makes {} {}, but it must be {}; {advice}",
                    f.op.describe(),
                    f.from,
                    f.what,
                    num(reach),
                    w.domain.describe(w.unit)
                )
            }
        };
        Err(self.doc.at(&format!("{field}.{key}"), message))
    }

    fn density_profile(
        &self,
        field: &str,
        raw: Option<&RawProfile>,
    ) -> Res<Option<DensityProfileSpec>> {
        let doc = self.doc;
        let mut profile = DensityProfileSpec {
            sigma_pct: DEFAULT_SIGMA_PCT.to_vec(),
            correlation_km: DEFAULT_CORRELATION_KM,
        };
        let t = match raw {
            Some(RawProfile::Flag(true)) => return Ok(Some(profile)),
            Some(RawProfile::Flag(false)) | None => return Ok(None),
            Some(RawProfile::Table(t)) => t,
        };
        if let Some(rows) = &t.sigma_pct {
            let s = format!("{field}.sigma_pct");
            if rows.is_empty() {
                return Err(doc.at(
                    &s,
                    "the table is empty; give at least one [altitude_km, sigma_pct] row",
                ));
            }
            if rows.len() > MAX_LIST_LEN {
                return Err(doc.at(
                    &s,
                    format!(
                        "has {} rows; at most {MAX_LIST_LEN} are allowed",
                        rows.len()
                    ),
                ));
            }
            let mut table: Vec<(f64, f64)> = Vec::with_capacity(rows.len());
            for (i, pair) in rows.iter().enumerate() {
                let r = format!("{s}[{i}]");
                let &[alt, sigma] = pair.as_slice() else {
                    return Err(doc.at(
                        &r,
                        format!(
                            "expected an [altitude_km, sigma_pct] pair, found {} numbers",
                            pair.len()
                        ),
                    ));
                };
                let (alt_f, sig_f) = (format!("{r}[0]"), format!("{r}[1]"));
                let alt = self.number(&alt_f, alt)?;
                if alt < 0.0 {
                    return Err(doc.at(
                        &alt_f,
                        format!("altitudes must be ≥ 0 km, got {}", show(alt)),
                    ));
                }
                let sigma = self.number(&sig_f, sigma)?;
                if sigma < 0.0 {
                    return Err(doc.at(&sig_f, format!("sigma must be ≥ 0 %, got {}", show(sigma))));
                }
                if sigma > MAX_SIGMA_PCT {
                    return Err(doc.at(
                        &sig_f,
                        format!(
                            "sigma must be at most {MAX_SIGMA_PCT} % (1σ of ln ρ = 1, a factor e: \
                             beyond any atmosphere model's perturbations), got {}",
                            show(sigma)
                        ),
                    ));
                }
                if let Some(&(prev, _)) = table.last() {
                    if alt <= prev {
                        return Err(doc.at(
                            &alt_f,
                            format!(
                                "rows not sorted by altitude: {} km follows {} km; list the \
                                 rows by strictly increasing altitude",
                                show(alt),
                                show(prev)
                            ),
                        ));
                    }
                }
                table.push((alt, sigma));
            }
            profile.sigma_pct = table;
        }
        if let Some(c) = t.correlation_km {
            profile.correlation_km = self.number_in(
                &format!("{field}.correlation_km"),
                c,
                Domain::Positive,
                " km",
            )?;
        }
        Ok(Some(profile))
    }

    fn integrator(&self, raw: Option<&RawIntegrator>) -> Res<IntegratorChoice> {
        let doc = self.doc;
        let Some(t) = raw else {
            return Ok(KernelSettings::default().integrator);
        };
        let method = match &t.method {
            Some(m) => self
                .doc
                .choice("integrator.method", m, INTEGRATOR_METHODS)?,
            None => "adaptive",
        };
        let how = if t.method.is_some() {
            ""
        } else {
            " (the default)"
        };
        if method == "adaptive" {
            if t.dt_s.is_some() {
                return Err(doc.at_key(
                    "integrator.dt_s",
                    format!(
                        "not applicable: `dt_s` is the step of method = \"rk4\", and the method \
                         is \"adaptive\"{how}; remove it, or set method = \"rk4\""
                    ),
                ));
            }
            let mut settings = match KernelSettings::default().integrator {
                IntegratorChoice::Adaptive(a) => a,
                IntegratorChoice::Rk4 { .. } => AdaptiveSettings::default(),
            };
            if let Some(rtol) = t.rtol {
                let rtol = self.number("integrator.rtol", rtol)?;
                if !(rtol > 0.0 && rtol < 1.0) {
                    return Err(doc.at(
                        "integrator.rtol",
                        format!(
                            "must be between 0 and 1, both excluded (e.g. 3e-7), got {}",
                            show(rtol)
                        ),
                    ));
                }
                settings.rtol = rtol;
            }
            return Ok(IntegratorChoice::Adaptive(settings));
        }
        if t.rtol.is_some() {
            return Err(doc.at_key(
                "integrator.rtol",
                "not applicable: `rtol` is the tolerance of method = \"adaptive\", and the \
                 method is \"rk4\"; give the fixed step `dt_s` instead",
            ));
        }
        let dt_s = match t.dt_s {
            Some(dt) => {
                let dt = self.number("integrator.dt_s", dt)?;
                if !(dt > 0.0 && dt <= MAX_RK4_DT_S) {
                    return Err(doc.at(
                        "integrator.dt_s",
                        format!(
                            "must be greater than 0 and at most {MAX_RK4_DT_S} s (longer steps \
                             go unstable under the parachutes and turn landed cases into \
                             skip-outs), got {}",
                            show(dt)
                        ),
                    ));
                }
                dt
            }
            None => crate::integrate::DEFAULT_RK4_DT_S,
        };
        Ok(IntegratorChoice::Rk4 { dt_s })
    }

    fn limits(
        &self,
        raw: Option<&RawLimits>,
        kernel: &mut KernelSettings,
        entry: &EntryRead,
        factors: &[(FactorName, Factor)],
    ) -> Res<()> {
        let doc = self.doc;
        let mut skip_given = false;
        if let Some(t) = raw {
            if let Some(v) = t.g_limit {
                kernel.g_limit = self.number_in("limits.g_limit", v, Domain::Positive, " g")?;
            }
            if let Some(v) = t.max_time_s {
                kernel.max_time_s =
                    self.number_in("limits.max_time_s", v, Domain::Positive, " s")?;
            }
            if let Some(v) = t.skip_out_altitude_km {
                kernel.skip_out_altitude_m =
                    self.number_in("limits.skip_out_altitude_km", v, Domain::Positive, " km")?
                        * 1000.0;
                skip_given = true;
            }
        }

        // The highest entry altitude of any case.
        let altitude_factor = factors.iter().find(|(f, _)| *f == FactorName::AltitudeKm);
        let (top_km, what, field) = match altitude_factor {
            Some((_, factor)) => (
                factor.range().1,
                "the largest entry altitude of `factors.altitude_km`",
                "factors.altitude_km",
            ),
            None => (
                entry.altitude_km,
                if doc.has("entry.altitude_km") {
                    "the entry altitude `entry.altitude_km`"
                } else {
                    "the default entry altitude"
                },
                "entry.altitude_km",
            ),
        };
        let skip_km = kernel.skip_out_altitude_m / 1000.0;
        if skip_km <= top_km {
            let (top_km, skip_km) = (show(top_km), show(skip_km));
            if skip_given {
                return Err(doc.at(
                    "limits.skip_out_altitude_km",
                    format!("must be above {what} ({top_km} km), got {skip_km} km"),
                ));
            }
            let message = format!(
                "{top_km} km is not below the skip-out altitude, {skip_km} km (the default of \
                 `limits.skip_out_altitude_km`); set [limits] skip_out_altitude_km above it"
            );
            return Err(if altitude_factor.is_some() {
                doc.at_key(field, message)
            } else {
                doc.at(field, message)
            });
        }
        Ok(())
    }

    fn physics(&self, raw: Option<&RawPhysics>, kernel: &mut KernelSettings) -> Res<()> {
        let Some(t) = raw else {
            return Ok(());
        };
        if let Some(v) = t.rotating_earth {
            kernel.rotating_earth = v;
        }
        if let Some(v) = t.heating_k {
            kernel.heating_k = self.number_in(
                "physics.heating_k",
                v,
                Domain::PositiveUpTo(
                    MAX_HEATING_K,
                    "the constants of planetary atmospheres are of order 1e-4",
                ),
                " SI",
            )?;
        }
        if let Some(d) = &t.descent {
            kernel.descent =
                match self
                    .doc
                    .choice("physics.descent", d, &["quasi-steady", "full"])?
                {
                    "full" => Descent::Full,
                    _ => Descent::QuasiSteady,
                };
        }
        if let Some(h) = &t.heating {
            if let Some(name) = &h.convective {
                // One correlation: the key is checked, and says what is flown.
                self.doc
                    .choice("physics.heating.convective", name, &[CONVECTIVE_MODEL])?;
            }
            if let Some(name) = &h.radiative {
                let name =
                    self.doc
                        .choice("physics.heating.radiative", name, &RadiativeModel::NAMES)?;
                kernel.heating.radiative = name.parse().expect("a listed name parses");
            }
        }
        Ok(())
    }

    /// The `[guidance]` section, checked against the target factors of `[factors]`.
    fn guidance(
        &self,
        raw: Option<&RawGuidance>,
        factors: &[(FactorName, Factor)],
    ) -> Res<GuidanceSpec> {
        let doc = self.doc;
        let mut g = GuidanceSpec::default();
        let target_factors: Vec<FactorName> = factors
            .iter()
            .map(|(f, _)| *f)
            .filter(|f| {
                matches!(
                    f,
                    FactorName::TargetDownrangeKm | FactorName::TargetCrossrangeKm
                )
            })
            .collect();
        if let Some(law) = raw.and_then(|t| t.law.as_ref()) {
            g.law = self.laws(law)?;
        }
        let t = match raw {
            Some(t) if g.guided() => t,
            _ => {
                // Unguided: nothing else may be given.
                return self.unguided(target_factors.first().copied()).map(|()| g);
            }
        };
        g.target = Some(self.target(t.target.as_ref(), &target_factors)?);
        let s = &mut g.settings;
        // The settings table (guidance::options): one domain and unit per setting, shared with
        // the case options; the integer one (max_predictions) is read below.
        for (setting, v) in SETTINGS.iter().zip(&t.numbers) {
            let Some(v) = *v else { continue };
            let field = format!("guidance.{}", setting.key);
            let v = self.number_in(
                &field,
                v,
                Domain::Between(setting.lo, setting.hi),
                setting.unit,
            )?;
            setting.apply(s, &mut g.limits, v);
        }
        let max_predictions = SETTINGS.iter().position(|x| x.key == "max_predictions");
        if let Some(m) = max_predictions.and_then(|i| t.integers[i]) {
            let m = self.at_least("guidance.max_predictions", m, 1)?;
            if m > 100 {
                return Err(doc.at(
                    "guidance.max_predictions",
                    format!("must be at most 100 predictions a cycle, got {m}"),
                ));
            }
            s.max_predictions = m as u32;
        }
        if let Some((low, high)) = deadbands_crossed(s) {
            let field = if t.given("deadband_low_deg") {
                "guidance.deadband_low_deg"
            } else {
                "guidance.deadband_high_deg"
            };
            return Err(doc.at(
                field,
                format!(
                    "the deadband at the end speed ({} deg) must not be wider than the one at \
                     entry speed, deadband_high_deg ({} deg)",
                    show(low),
                    show(high)
                ),
            ));
        }
        Ok(g)
    }

    /// `law`: one law's name, or (in a campaign) a list of guiding laws to compare.
    fn laws(&self, law: &OneOrMany<String>) -> Res<Laws> {
        let doc = self.doc;
        let name = |field: &str, s: &str| -> Res<GuidanceLaw> {
            Ok(doc
                .choice(field, s, &GuidanceLaw::NAMES)?
                .parse()
                .expect("a listed name parses"))
        };
        let items = match law {
            OneOrMany::One(s) => return Ok(Laws::one(name("guidance.law", s)?)),
            OneOrMany::Many(items) => items,
        };
        if !self.factors {
            return Err(doc.at(
                "guidance.law",
                "a mission flies one law: give its name, e.g. law = \"apollo\" (lists of laws \
                 compare them in a campaign)",
            ));
        }
        let mut laws = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let field = format!("guidance.law[{i}]");
            let law = name(&field, item)?;
            if law == GuidanceLaw::None {
                return Err(doc.at(
                    &field,
                    "a list of laws compares guidance laws on one target; \"none\" flies no \
                     target (run the open-loop cases in a campaign of their own)",
                ));
            }
            if let Some(j) = laws.iter().position(|l| *l == law) {
                return Err(doc.at(
                    &field,
                    format!("duplicate law \"{law}\" (already law[{j}]); list each law once"),
                ));
            }
            laws.push(law);
        }
        Laws::from_slice(&laws).ok_or_else(|| {
            doc.at(
                "guidance.law",
                format!(
                    "must list at least one law; allowed: {}",
                    quoted(&GuidanceLaw::NAMES[1..])
                ),
            )
        })
    }

    /// An unguided campaign gives no guidance parameter and no target factor.
    fn unguided(&self, target_factor: Option<FactorName>) -> Res<()> {
        let stray = self
            .doc
            .keys("guidance")
            .into_iter()
            .find(|(k, _)| k != "law")
            .map(|(k, _)| format!("guidance.{k}"))
            .or_else(|| target_factor.map(|f| format!("factors.{}", f.key())));
        match stray {
            Some(field) => Err(self.doc.at_key(
                &field,
                "applies to guided cases only; set [guidance] law = \"predictor-corrector\"",
            )),
            None => Ok(()),
        }
    }

    /// The guided cases' target: `target = { downrange_km, crossrange_km }` or
    /// `{ latitude_deg, longitude_deg }`, or the target factors (`factors`: those given).
    fn target(&self, raw: Option<&RawTarget>, factors: &[FactorName]) -> Res<TargetSpec> {
        let doc = self.doc;
        let varies_downrange = factors.contains(&FactorName::TargetDownrangeKm);
        let or_factor = if self.factors {
            ", or factors.target_downrange_km"
        } else {
            ""
        };
        let need_downrange = || {
            let why = if self.factors {
                "an along-track target needs `downrange_km` (here, or as \
                 factors.target_downrange_km)"
            } else {
                "an along-track target needs `downrange_km`"
            };
            doc.at("guidance.target", why)
        };
        let Some(tt) = raw else {
            if factors.is_empty() {
                return Err(doc.missing(
                    "guidance",
                    "target",
                    format!("guided cases need a target: {TARGET_EXAMPLE}{or_factor}"),
                ));
            }
            if !varies_downrange {
                return Err(need_downrange());
            }
            return Ok(TargetSpec::AlongTrack {
                downrange_km: None,
                crossrange_km: 0.0,
            });
        };
        let geographic = tt.latitude_deg.is_some() || tt.longitude_deg.is_some();
        let along = tt.downrange_km.is_some() || tt.crossrange_km.is_some();
        if geographic && along {
            return Err(doc.at(
                "guidance.target",
                "give the target either along the entry track (downrange_km, crossrange_km) or \
                 as a point (latitude_deg, longitude_deg), not both",
            ));
        }
        if geographic {
            doc.check_keys("guidance.target", GEOGRAPHIC_KEYS, |_| None)?;
            if let Some(f) = factors.first() {
                return Err(doc.at_key(
                    &format!("factors.{}", f.key()),
                    "varies a target along the entry track, but `guidance.target` is a fixed \
                     point (latitude_deg, longitude_deg); give one or the other",
                ));
            }
            let get = |key: &str, value: Option<f64>, domain: Domain| -> Res<f64> {
                match value {
                    Some(v) => self.number_in(&format!("guidance.target.{key}"), v, domain, " deg"),
                    None => Err(doc.missing(
                        "guidance.target",
                        key,
                        format!(
                            "missing `{key}`: a point target needs latitude_deg and \
                             longitude_deg"
                        ),
                    )),
                }
            };
            return Ok(TargetSpec::Geographic {
                latitude_deg: get(
                    "latitude_deg",
                    tt.latitude_deg,
                    Domain::Between(-90.0, 90.0),
                )?,
                longitude_deg: get("longitude_deg", tt.longitude_deg, Domain::Any)?,
            });
        }
        doc.check_keys("guidance.target", ALONG_TRACK_KEYS, |_| None)?;
        let mut downrange_km = None;
        let mut crossrange_km = 0.0;
        for (key, value, name) in [
            (
                "downrange_km",
                tt.downrange_km,
                FactorName::TargetDownrangeKm,
            ),
            (
                "crossrange_km",
                tt.crossrange_km,
                FactorName::TargetCrossrangeKm,
            ),
        ] {
            let Some(v) = value else { continue };
            let field = format!("guidance.target.{key}");
            if factors.contains(&name) {
                return Err(doc.at_key(
                    &field,
                    format!(
                        "is given both here and as `factors.{}` (line {}); give it in one place: \
                         here for one target, in [factors] to vary it",
                        name.key(),
                        doc.line_of(&format!("factors.{}", name.key()))
                    ),
                ));
            }
            let (domain, unit) = factor_domain(name);
            let v = self.number_in(&field, v, domain, unit)?;
            if key == "downrange_km" {
                downrange_km = Some(v);
            } else {
                crossrange_km = v;
            }
        }
        if downrange_km.is_none() && !varies_downrange {
            return Err(need_downrange());
        }
        Ok(TargetSpec::AlongTrack {
            downrange_km,
            crossrange_km,
        })
    }

    fn output(&self, raw: Option<&RawOutput>) -> Res<OutputSpec> {
        let mut out = OutputSpec::default();
        let Some(t) = raw else {
            return Ok(out);
        };
        if let Some(b) = t.batch_size {
            let b = self.at_least("output.batch_size", b, 1)?;
            if b > MAX_BATCH_SIZE {
                return Err(self.doc.at(
                    "output.batch_size",
                    format!("must be at most {MAX_BATCH_SIZE}, got {b}"),
                ));
            }
            out.batch_size = b;
        }
        if let Some(tt) = &t.trajectories {
            out.trajectories = self.trajectories(tt)?;
        }
        Ok(out)
    }

    fn trajectories(&self, t: &RawTrajectories) -> Res<Option<TrajectorySpec>> {
        let mut spec = TrajectorySpec {
            every: 0,
            best: t.best.unwrap_or(false),
            interval_s: 1.0,
        };
        if let Some(e) = t.every {
            spec.every = self.unsigned(
                "output.trajectories.every",
                e,
                "a non-negative integer (0 = none)",
            )?;
        }
        if let Some(i) = t.interval_s {
            let field = "output.trajectories.interval_s";
            spec.interval_s = crate::kernel::check_interval(self.number(field, i)?)
                .map_err(|m| self.doc.at(field, m))?;
        }
        Ok((spec.every > 0 || spec.best).then_some(spec))
    }
}

/// The vehicles a spec may list, for messages.
fn allowed_vehicles(defined: &[Vehicle]) -> String {
    let mut s = format!("built-in {}", quoted(&BUILTIN_NAMES));
    if defined.is_empty() {
        s.push_str(", or a vehicle defined with [[vehicle]]");
    } else {
        let names: Vec<&str> = defined.iter().map(|v| v.name.as_str()).collect();
        s.push_str(&format!(", or defined in [[vehicle]]: {}", quoted(&names)));
    }
    s
}

// ---------------------------------------------------------------------------------------------
// Unit tests
// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    const MINIMAL: &str = r#"
name = "t"
seed = 1
vehicles = ["sphere-cone-45"]
[design]
kind = "grid"
[factors]
alpha_deg = -5.0
gamma_deg = [-7.0, -6.0]
"#;

    fn parse(text: &str) -> std::result::Result<CampaignSpec, SpecError> {
        parse_spec(text, Path::new("t.toml"))
    }

    #[test]
    fn fnv1a_128_known_values() {
        // Reference values of the 128-bit FNV-1a test vectors.
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    }

    #[test]
    fn minimal_spec_defaults() {
        let s = parse(MINIMAL).unwrap();
        assert_eq!(s.name, "t");
        assert_eq!(s.description, "");
        assert_eq!(s.entry, NominalEntry::default());
        assert_eq!(s.kernel, KernelSettings::default());
        assert_eq!(s.output, OutputSpec::default());
        assert!(!s.dispersions.any());
        assert_eq!(s.factors.len(), 2);
        assert_eq!(s.factors[0], (FactorName::AlphaDeg, Factor::Fixed(-5.0)));
        assert_eq!(s.source_text, MINIMAL);
        assert_eq!(s.spec_hash().len(), 32);
    }

    #[test]
    fn heating_models_and_the_spec_hash() {
        use crate::physics::heating::RadiativeModel;
        let with = |h: &str| parse(&format!("{MINIMAL}\n[physics]\n{h}\n")).unwrap();
        let ts = with("heating = { radiative = \"tauber-sutton\" }");
        assert_eq!(ts.kernel.heating.radiative, RadiativeModel::TauberSutton);
        // The defaults said out loud are the same campaign; another model is another one.
        let none = with("heating = { convective = \"sutton-graves\", radiative = \"none\" }");
        assert_eq!(none.spec_hash(), parse(MINIMAL).unwrap().spec_hash());
        assert_ne!(ts.spec_hash(), none.spec_hash());
    }

    #[test]
    fn display_omits_unknown_parts() {
        let mut e = SpecError {
            path: PathBuf::from("campaigns/x.toml"),
            line: Some(12),
            column: Some(5),
            field: Some("factors.alpha_deg.count".into()),
            message: "must be at least 1, got 0".into(),
        };
        assert_eq!(
            e.to_string(),
            "campaigns/x.toml:12:5: `factors.alpha_deg.count`: must be at least 1, got 0"
        );
        e.column = None;
        e.field = None;
        assert_eq!(
            e.to_string(),
            "campaigns/x.toml:12: must be at least 1, got 0"
        );
        e.line = None;
        assert_eq!(e.to_string(), "campaigns/x.toml: must be at least 1, got 0");
    }

    #[test]
    fn count_zero_matches_the_documented_message() {
        let text = MINIMAL.replace(
            "alpha_deg = -5.0",
            "alpha_deg = { start = -10, stop = 0, count = 0 }",
        );
        let e = parse(&text).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("factors.alpha_deg.count"));
        assert_eq!(e.message, "must be at least 1, got 0");
        assert_eq!(e.line, Some(8));
    }

    #[test]
    fn suggestions() {
        let top = fields_of::<RawCampaign>();
        assert_eq!(suggestion("sede", top), Some("seed"));
        assert_eq!(suggestion("zzzzzz", top), None);
        // A long key costs time linear in its length, not a table of its square.
        assert_eq!(suggestion(&"x".repeat(100_000), top), None);
    }

    #[test]
    fn negative_zero_is_normalised() {
        let text = MINIMAL.replace("alpha_deg = -5.0", "alpha_deg = -0.0");
        let s = parse(&text).unwrap();
        let Factor::Fixed(a) = s.factors[0].1 else {
            panic!()
        };
        assert!(a.is_sign_positive());
        assert_eq!(
            s.spec_hash(),
            parse(&MINIMAL.replace("alpha_deg = -5.0", "alpha_deg = 0"))
                .unwrap()
                .spec_hash()
        );
    }

    #[test]
    fn integers_are_accepted_where_numbers_are_expected() {
        let text = format!("{MINIMAL}[entry]\naltitude_km = 0x78\nvelocity_m_s = 11_000\n");
        let s = parse(&text).unwrap();
        assert_eq!(s.entry.altitude_m, 120_000.0);
        assert_eq!(s.entry.velocity_m_s, 11_000.0);
    }

    #[test]
    fn trajectories_keeping_nothing_is_none() {
        let text = format!("{MINIMAL}[output]\ntrajectories = {{ every = 0, best = false }}\n");
        assert_eq!(parse(&text).unwrap().output.trajectories, None);
        let text = format!("{MINIMAL}[output]\ntrajectories = {{ every = 10 }}\n");
        assert_eq!(
            parse(&text).unwrap().output.trajectories,
            Some(TrajectorySpec {
                every: 10,
                best: false,
                interval_s: 1.0
            })
        );
    }

    #[test]
    fn duplicate_keys_are_named_with_their_table() {
        let text = format!("{MINIMAL}[output]\ntrajectories = {{ every = 1, every = 2 }}\n");
        let e = parse(&text).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("output.trajectories.every"), "{e}");
        assert_eq!(e.line, Some(11));
        let e = parse(&format!("{MINIMAL}[design]\nkind = \"grid\"\n")).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("design"), "{e}");
    }

    #[test]
    fn seeds_use_the_whole_u64_range() {
        let text = MINIMAL.replace("seed = 1", "seed = 18446744073709551615");
        assert_eq!(parse(&text).unwrap().seed, u64::MAX);
        let text = MINIMAL.replace("seed = 1", "seed = 18446744073709551616");
        assert!(parse(&text).unwrap_err().message.contains("no larger than"));
        let text = MINIMAL.replace("seed = 1", "seed = -1");
        assert_eq!(
            parse(&text).unwrap_err().message,
            "must be a non-negative integer, got -1"
        );
    }

    #[test]
    fn sobol_sample_count_is_bounded() {
        let text = MINIMAL.replace("kind = \"grid\"", "kind = \"sobol\"\nsamples = 4294967297");
        let e = parse(&text).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("design.samples"));
        assert!(e.message.contains("at most 4294967296"), "{e}");
        // 2^32 cases need batches of more than the default 4096 (at most 1e6 part files).
        let text = MINIMAL.replace("kind = \"grid\"", "kind = \"sobol\"\nsamples = 4294967296");
        let e = parse(&text).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("output.batch_size"), "{e}");
        let text = format!("{text}[output]\nbatch_size = 4295\n");
        assert_eq!(
            parse(&text).unwrap().design,
            Design::Sobol { samples: 1 << 32 }
        );
    }
}
