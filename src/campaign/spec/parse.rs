//! TOML text → validated [`CampaignSpec`].
//!
//! The text is parsed once into toml's spanned document tree ([`toml::de::DeTable`]), which keeps
//! the byte range of every key and value, and the tree is then walked by hand: every value is
//! type-checked, range-checked and converted where it is read, so that an error can name the
//! file, the line and column, the dotted field path and what would have been accepted. Only the
//! `[[vehicle]]` tables go through serde ([`VehicleDef`]), from the same spanned tree.
//!
//! The first problem found is reported; the walk follows the document's sections in a fixed
//! order (top-level keys, `name`, `description`, `seed`, `[[vehicle]]`, `vehicles`, `[entry]`,
//! `[design]`, `[factors]`, `[dispersions]`, `[integrator]`, `[limits]`, `[physics]`,
//! `[output]`, then the sizes, which span several sections).

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::IntoDeserializer;
use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::file::read_spec_file;
use super::limits::{
    MAX_ALTITUDE_KM, MAX_APOLLO_DESIGN_POINTS, MAX_BATCHES, MAX_BATCH_SIZE, MAX_DISPERSION_PCT,
    MAX_HEATING_K, MAX_LIST_LEN, MAX_MASS_KG, MAX_RK4_DT_S, MAX_SIGMA_PCT, MAX_TOTAL_CASES,
    MAX_VEHICLES, MAX_VELOCITY_M_S, Z_MAX,
};
use super::model::{
    CampaignSpec, DensityProfileSpec, Design, Dispersions, Distribution, Factor, FactorName,
    GuidanceSpec, Laws, NominalEntry, OutputSpec, TargetSpec, TrajectorySpec,
};
use super::names::{check_name, check_text, printable};
use super::vehicle::{VehicleDef, VehicleError};
use crate::campaign::sampling::dist::support;
use crate::campaign::sampling::gauss_markov::{DEFAULT_CORRELATION_KM, DEFAULT_SIGMA_PCT};
use crate::campaign::sampling::sobol::MAX_POINTS as MAX_SOBOL_POINTS;
use crate::guidance::GuidanceLaw;
use crate::integrate::{AdaptiveSettings, IntegratorChoice};
use crate::kernel::{Descent, KernelSettings};
use crate::physics::heating::{ConvectiveModel, RadiativeModel};
use crate::physics::vehicle::{builtin, Vehicle, BUILTIN_NAMES};

// ---------------------------------------------------------------------------------------------
// Public API
// ---------------------------------------------------------------------------------------------

/// Why a spec was rejected: where (file, 1-based line and column, dotted field path) and what is
/// wrong, including what would be allowed.
///
/// Displayed as `path:line:column: `field`: message`, leaving out the parts that are unknown.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecError {
    /// The spec file.
    pub path: PathBuf,
    /// 1-based line of the offending key or value, if known.
    pub line: Option<usize>,
    /// 1-based column (in characters) of the offending key or value, if known.
    pub column: Option<usize>,
    /// Dotted path of the offending field, e.g. `factors.alpha_deg.count` or `vehicles[2]`.
    pub field: Option<String>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl SpecError {
    /// The documented exit code: a spec that does not validate is bad input.
    pub fn exit_code(&self) -> i32 {
        crate::exit::USAGE
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        f.write_str(": ")?;
        if let Some(field) = &self.field {
            write!(f, "`{field}`: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for SpecError {}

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
    let cx = Cx {
        path,
        text,
        factors: true,
    };
    let root = DeTable::parse(text).map_err(|e| cx.syntax_error(&e))?;
    cx.campaign(&root)
}

/// Parses and validates the `[guidance]` section of any spec `text` (the mission spec's entry
/// takes the same section as a campaign); the default (unguided) when it is absent.
pub fn parse_guidance_section(text: &str, path: &Path) -> Result<GuidanceSpec, SpecError> {
    let cx = Cx {
        path,
        text,
        factors: false,
    };
    let root = DeTable::parse(text).map_err(|e| cx.syntax_error(&e))?;
    let top = Tbl {
        field: String::new(),
        span: root.span(),
        map: root.get_ref(),
    };
    cx.guidance(&top, &[])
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

const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "seed",
    "vehicles",
    "vehicle",
    "entry",
    "design",
    "factors",
    "dispersions",
    "integrator",
    "limits",
    "physics",
    "guidance",
    "output",
];
const ENTRY_KEYS: &[&str] = &[
    "altitude_km",
    "velocity_m_s",
    "heading_deg",
    "latitude_deg",
    "longitude_deg",
    "bank_deg",
];
const DESIGN_KEYS: &[&str] = &["kind", "samples"];
const DESIGN_KINDS: &[&str] = &["grid", "monte-carlo", "latin-hypercube", "sobol"];
const DISPERSION_KEYS: &[&str] = &[
    "density_scale_pct",
    "density_profile",
    "mass_pct",
    "cd_pct",
    "cl_pct",
    "gamma_deg",
    "velocity_m_s",
    "heading_deg",
    "parachute_cd_pct",
];
const DISTRIBUTIONS: &[&str] = &["uniform", "normal", "truncated-normal"];
const GRID_KEYS: &[&str] = &["start", "stop", "count"];
const DENSITY_PROFILE_KEYS: &[&str] = &["sigma_pct", "correlation_km"];
const INTEGRATOR_KEYS: &[&str] = &["method", "rtol", "dt_s"];
const INTEGRATOR_METHODS: &[&str] = &["adaptive", "rk4"];
const LIMITS_KEYS: &[&str] = &["g_limit", "max_time_s", "skip_out_altitude_km"];
const PHYSICS_KEYS: &[&str] = &["rotating_earth", "heating_k", "descent", "heating"];
const HEATING_KEYS: &[&str] = &["convective", "radiative"];
const OUTPUT_KEYS: &[&str] = &["batch_size", "trajectories"];
const GUIDANCE_KEYS: &[&str] = &[
    "law",
    "target",
    "cycle_s",
    "activation_g",
    "final_bank_deg",
    "end_speed_m_s",
    "predictor_step_s",
    "max_predictions",
    "deadband_high_deg",
    "deadband_low_deg",
    "estimator_gain",
    "g_limiter_fraction",
    "bank_rate_deg_s",
    "bank_accel_deg_s2",
];
const ALONG_TRACK_KEYS: &[&str] = &["downrange_km", "crossrange_km"];
const GEOGRAPHIC_KEYS: &[&str] = &["latitude_deg", "longitude_deg"];
/// Target ranges: half the Earth's circumference (beyond it the short way round is the other
/// way), and crossranges far beyond what a capsule's lift reaches.
const MAX_TARGET_DOWNRANGE_KM: f64 = 20_000.0;
const MAX_TARGET_CROSSRANGE_KM: f64 = 5_000.0;
const WHY_DOWNRANGE: &str = "half the Earth's circumference";
const TRAJECTORY_KEYS: &[&str] = &["every", "best", "interval_s"];

fn backticked(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Where a key that is not allowed in one table belongs instead, if it is a key of another.
fn home_of(key: &str) -> Option<&'static str> {
    if FactorName::from_key(key).is_some() && !ENTRY_KEYS.contains(&key) {
        return Some("[factors]");
    }
    let sections: [(&[&str], &'static str); 8] = [
        (
            ENTRY_KEYS,
            "[entry] for a nominal value or [factors] to vary it",
        ),
        (DESIGN_KEYS, "[design]"),
        (DISPERSION_KEYS, "[dispersions]"),
        (INTEGRATOR_KEYS, "[integrator]"),
        (LIMITS_KEYS, "[limits]"),
        (PHYSICS_KEYS, "[physics]"),
        (OUTPUT_KEYS, "[output]"),
        (TOP_KEYS, "the top level, before any [table]"),
    ];
    sections
        .iter()
        .find(|(keys, _)| keys.contains(&key))
        .map(|(_, home)| *home)
}

/// The closest of `allowed` to `given`, if it is close enough to be a likely typo.
pub fn suggestion<'n>(given: &str, allowed: &[&'n str]) -> Option<&'n str> {
    let limit = (given.chars().count() / 3).clamp(1, 3);
    allowed
        .iter()
        // Optimal string alignment: a swap of two neighbours counts as one edit.
        .map(|a| (strsim::osa_distance(given, a), *a))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a)
}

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
fn grid_levels(factors: &[(FactorName, Factor, Range<usize>)]) -> Option<u64> {
    factors
        .iter()
        .try_fold(1u64, |acc, (_, f, _)| acc.checked_mul(levels(f)))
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
struct Draws {
    domain: Domain,
    unit: &'static str,
    flown: Option<Flown>,
}

impl Draws {
    /// Draws that are the quantity itself.
    fn own(domain: Domain, unit: &'static str) -> Self {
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
    gamma: Draws,
    velocity: Draws,
    heading: Draws,
    mass: Draws,
}

impl Bases {
    fn new(
        entry: &EntryRead,
        factors: &[(FactorName, Factor, Range<usize>)],
        vehicles: &[Vehicle],
    ) -> Self {
        let given = |key: &str| entry.given.iter().any(|(k, _)| k == key);
        // A factor's range, or the nominal value of [entry] (or its default).
        let design = |name: FactorName, nominal: f64| -> (f64, f64, String) {
            match factors.iter().find(|(f, ..)| *f == name) {
                Some((_, f, _)) => {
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
// Spanned tree access
// ---------------------------------------------------------------------------------------------

type Val<'i> = Spanned<DeValue<'i>>;

/// A value in the document with its dotted path and the span of its key.
#[derive(Clone)]
struct Node<'a, 'i> {
    field: String,
    key: Range<usize>,
    val: &'a Val<'i>,
}

impl<'a, 'i> Node<'a, 'i> {
    fn span(&self) -> Range<usize> {
        self.val.span()
    }

    fn value(&self) -> &'a DeValue<'i> {
        self.val.get_ref()
    }

    /// The `index`-th element of an array value.
    fn element(&self, index: usize, val: &'a Val<'i>) -> Node<'a, 'i> {
        Node {
            field: format!("{}[{index}]", self.field),
            key: val.span(),
            val,
        }
    }
}

/// A table in the document with its dotted path and the span of its header (or inline braces).
struct Tbl<'a, 'i> {
    field: String,
    span: Range<usize>,
    map: &'a DeTable<'i>,
}

impl<'a, 'i> Tbl<'a, 'i> {
    fn path(&self, key: &str) -> String {
        if self.field.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.field)
        }
    }

    fn get(&self, key: &str) -> Option<Node<'a, 'i>> {
        self.map.get_key_value(key).map(|(k, v)| Node {
            field: self.path(key),
            key: k.span(),
            val: v,
        })
    }

    fn has(&self, key: &str) -> bool {
        self.map.get(key).is_some()
    }

    /// The entries in document order.
    fn nodes(&self) -> Vec<(&'a str, Node<'a, 'i>)> {
        let mut nodes: Vec<_> = self
            .map
            .iter()
            .map(|(k, v)| {
                (
                    k.get_ref().as_ref(),
                    Node {
                        field: self.path(k.get_ref()),
                        key: k.span(),
                        val: v,
                    },
                )
            })
            .collect();
        nodes.sort_by_key(|(_, n)| n.key.start);
        nodes
    }
}

/// The path (dotted keys and `[index]`es, each with its leading separator) of the deepest key
/// or value inside `val` whose span contains `offset`; empty if there is none.
fn path_at(val: &Val<'_>, offset: usize) -> String {
    fn hit(span: Range<usize>, offset: usize) -> bool {
        span.start <= offset && offset < span.end.max(span.start + 1)
    }
    // Depth first, children before their parent: the tables of `[a.b]` headers and the
    // elements of `[[a]]` arrays span only their headers, not the keys inside them.
    fn walk(val: &Val<'_>, offset: usize, path: &mut String) -> bool {
        let len = path.len();
        match val.get_ref() {
            DeValue::Table(t) => {
                for (k, v) in t.iter() {
                    path.push('.');
                    path.push_str(k.get_ref());
                    if walk(v, offset, path) || hit(k.span(), offset) || hit(v.span(), offset) {
                        return true;
                    }
                    path.truncate(len);
                }
            }
            DeValue::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    path.push_str(&format!("[{i}]"));
                    if walk(v, offset, path) || hit(v.span(), offset) {
                        return true;
                    }
                    path.truncate(len);
                }
            }
            _ => {}
        }
        false
    }
    let mut path = String::new();
    walk(val, offset, &mut path);
    path
}

/// The key span of the dotted `path` (keys only) inside the table value `val`.
fn key_span_of(val: &Val<'_>, path: &str) -> Option<Range<usize>> {
    let mut cur = val;
    let mut span = None;
    for seg in path.split('.') {
        let DeValue::Table(t) = cur.get_ref() else {
            return None;
        };
        let (k, v) = t.get_key_value(seg)?;
        span = Some(k.span());
        cur = v;
    }
    span
}

// ---------------------------------------------------------------------------------------------
// Error context and value readers
// ---------------------------------------------------------------------------------------------

type Res<T> = std::result::Result<T, SpecError>;

struct Cx<'a> {
    path: &'a Path,
    text: &'a str,
    /// A campaign spec, with its design factors (a mission spec's `[guidance]` has none: its
    /// messages do not offer them).
    factors: bool,
}

impl<'a> Cx<'a> {
    /// 1-based line and column (in characters) of a byte offset.
    fn line_col(&self, offset: usize) -> (usize, usize) {
        super::file::line_column(self.text, offset)
    }

    fn err(&self, span: Range<usize>, field: &str, message: impl Into<String>) -> SpecError {
        let (line, column) = self.line_col(span.start);
        SpecError {
            path: self.path.to_path_buf(),
            line: Some(line),
            column: Some(column),
            field: (!field.is_empty()).then(|| field.to_string()),
            message: message.into(),
        }
    }

    fn syntax_error(&self, e: &toml::de::Error) -> SpecError {
        let span = e.span().unwrap_or(0..0);
        let mut err = self.err(
            span.clone(),
            "",
            format!("TOML syntax error: {}", printable(e.message())),
        );
        if e.message() == "duplicate key" {
            if let Some(key) = self.text.get(span.clone()) {
                // The tables around the duplicate, from a best-effort parse.
                let (tree, _) = DeTable::parse_recoverable(self.text);
                let root = Spanned::new(0..self.text.len(), DeValue::Table(tree.into_inner()));
                let outer = path_at(&root, span.start);
                let key_name = key.trim_matches(['"', '\'']);
                let outer = outer.strip_prefix('.').unwrap_or(&outer);
                // The best-effort tree may hold the duplicate itself.
                let last = outer.rsplit('.').next().unwrap_or("");
                err.field = Some(if outer.is_empty() {
                    key_name.to_string()
                } else if last == key_name {
                    outer.to_string()
                } else {
                    format!("{outer}.{key_name}")
                });
                err.message = format!(
                    "TOML syntax error: duplicate key `{}`; each key (and each [table]) may \
                     appear only once",
                    printable(key)
                );
                err.field = err.field.as_deref().map(printable);
            }
        }
        err
    }

    /// A short rendering of the source text of `span` for messages.
    fn snippet(&self, span: Range<usize>) -> String {
        let raw = self.text.get(span).unwrap_or("");
        let first_line = raw.lines().next().unwrap_or("");
        let mut s: String = first_line.chars().take(40).collect();
        if s.len() < raw.len() {
            s.push('…');
        }
        printable(&s)
    }

    fn type_err(&self, n: &Node<'_, '_>, expected: &str) -> SpecError {
        let found = n.value().type_str();
        let article = if found == "integer" || found == "array" {
            "an"
        } else {
            "a"
        };
        self.err(
            n.span(),
            &n.field,
            format!(
                "wrong type: expected {expected}, found {article} {found} `{}`",
                self.snippet(n.span())
            ),
        )
    }

    fn missing(&self, t: &Tbl<'_, '_>, key: &str, message: impl Into<String>) -> SpecError {
        self.err(t.span.clone(), &t.path(key), message)
    }

    /// Rejects every key of `t` that is not in `allowed`.
    fn check_keys(&self, t: &Tbl<'_, '_>, allowed: &[&str]) -> Res<()> {
        self.check_keys_with(t, allowed, |_| None)
    }

    /// As [`Cx::check_keys`], with a table-specific hint for a rejected key.
    fn check_keys_with(
        &self,
        t: &Tbl<'_, '_>,
        allowed: &[&str],
        hint: impl Fn(&str) -> Option<String>,
    ) -> Res<()> {
        for (key, n) in t.nodes() {
            if allowed.contains(&key) {
                continue;
            }
            let mut message = format!("unknown field `{}`", printable(key));
            if let Some(h) = hint(key) {
                message.push_str("; ");
                message.push_str(&h);
            } else if let Some(s) = suggestion(key, allowed) {
                message.push_str(&format!(" (did you mean `{s}`?)"));
            } else if let Some(home) = home_of(key) {
                message.push_str(&format!(" (it belongs in {home})"));
            }
            let place = if t.field.is_empty() {
                "at the top level".to_string()
            } else {
                format!("in `{}`", t.field)
            };
            message.push_str(&format!("; allowed {place}: {}", backticked(allowed)));
            return Err(self.err(n.key.clone(), &printable(&n.field), message));
        }
        Ok(())
    }

    fn table<'b, 'i>(&self, n: &Node<'b, 'i>, expected: &str) -> Res<Tbl<'b, 'i>> {
        match n.value() {
            DeValue::Table(map) => Ok(Tbl {
                field: n.field.clone(),
                span: n.span(),
                map,
            }),
            _ => Err(self.type_err(n, expected)),
        }
    }

    fn optional_table<'b, 'i>(&self, parent: &Tbl<'b, 'i>, key: &str) -> Res<Option<Tbl<'b, 'i>>> {
        parent
            .get(key)
            .map(|n| self.table(&n, &format!("a table `[{}]`", n.field)))
            .transpose()
    }

    fn array<'b, 'i>(&self, n: &Node<'b, 'i>, expected: &str) -> Res<&'b [Val<'i>]> {
        match n.value() {
            DeValue::Array(a) => Ok(a),
            _ => Err(self.type_err(n, expected)),
        }
    }

    fn string<'b>(&self, n: &Node<'b, '_>) -> Res<&'b str> {
        match n.value() {
            DeValue::String(s) => Ok(s.as_ref()),
            _ => Err(self.type_err(n, "a string")),
        }
    }

    fn boolean(&self, n: &Node<'_, '_>) -> Res<bool> {
        match n.value() {
            DeValue::Boolean(b) => Ok(*b),
            _ => Err(self.type_err(n, "a boolean (true or false)")),
        }
    }

    /// An integer or float, finite; `-0.0` is read as `0.0`.
    fn number(&self, n: &Node<'_, '_>) -> Res<f64> {
        let v = match n.value() {
            DeValue::Float(f) => f.as_str().parse::<f64>().unwrap_or(f64::NAN),
            DeValue::Integer(i) => i128::from_str_radix(i.as_str(), i.radix())
                .map(|v| v as f64)
                .unwrap_or(f64::NAN),
            _ => return Err(self.type_err(n, "a number")),
        };
        if !v.is_finite() {
            return Err(self.err(
                n.span(),
                &n.field,
                format!("must be a finite number, got `{}`", self.snippet(n.span())),
            ));
        }
        Ok(v + 0.0)
    }

    /// A number in `domain`.
    fn number_in(&self, n: &Node<'_, '_>, domain: Domain, unit: &str) -> Res<f64> {
        let v = self.number(n)?;
        if !domain.contains(v) {
            return Err(self.err(n.span(), &n.field, domain.violation(v, unit)));
        }
        Ok(v)
    }

    /// An integer that fits a `u64`; `what` describes it in the message for a negative value.
    fn unsigned(&self, n: &Node<'_, '_>, what: &str) -> Res<u64> {
        let DeValue::Integer(i) = n.value() else {
            return Err(self.type_err(n, what));
        };
        match i128::from_str_radix(i.as_str(), i.radix()) {
            Ok(v) if v < 0 => Err(self.err(n.span(), &n.field, format!("must be {what}, got {v}"))),
            Ok(v) if v <= i128::from(u64::MAX) => Ok(v as u64),
            _ => Err(self.err(
                n.span(),
                &n.field,
                format!(
                    "must be {what} no larger than {}, got {}",
                    u64::MAX,
                    self.snippet(n.span())
                ),
            )),
        }
    }

    /// An integer ≥ `min` (signed input is reported as such, not as a type error).
    fn integer_at_least(&self, n: &Node<'_, '_>, min: u64) -> Res<u64> {
        let DeValue::Integer(i) = n.value() else {
            return Err(self.type_err(n, &format!("an integer ≥ {min}")));
        };
        match i128::from_str_radix(i.as_str(), i.radix()) {
            Ok(v) if v < i128::from(min) => Err(self.err(
                n.span(),
                &n.field,
                format!("must be at least {min}, got {v}"),
            )),
            _ => self.unsigned(n, "a non-negative integer"),
        }
    }

    /// A string from `allowed`.
    fn choice<'n>(&self, n: &Node<'_, '_>, allowed: &[&'n str]) -> Res<&'n str> {
        let s = self.string(n)?;
        allowed.iter().find(|a| **a == s).copied().ok_or_else(|| {
            let hint = suggestion(s, allowed)
                .map(|a| format!(" (did you mean \"{a}\"?)"))
                .unwrap_or_default();
            self.err(
                n.span(),
                &n.field,
                format!(
                    "unknown value \"{}\"{hint}; allowed: {}",
                    printable(s),
                    quoted(allowed)
                ),
            )
        })
    }
}

// ---------------------------------------------------------------------------------------------
// The walk
// ---------------------------------------------------------------------------------------------

/// Values of `[entry]` with the spans needed by later cross-checks.
struct EntryRead {
    entry: NominalEntry,
    altitude_km: f64,
    /// Key, key span of every key given in `[entry]`.
    given: Vec<(String, Range<usize>)>,
    altitude_span: Option<Range<usize>>,
}

impl<'a> Cx<'a> {
    fn campaign(&self, root: &Spanned<DeTable<'_>>) -> Res<CampaignSpec> {
        let top = Tbl {
            field: String::new(),
            span: root.span(),
            map: root.get_ref(),
        };
        if top.map.is_empty() {
            return Err(self.err(
                0..0,
                "",
                "the spec is empty; a campaign needs at least `name`, `seed`, `vehicles`, a \
                 [design] table and a [factors] table with alpha_deg and gamma_deg",
            ));
        }
        // Keys only a mission spec has: say which command reads it instead of naming the
        // first unknown key.
        if !top.map.contains_key("design") {
            if let Some((key, _)) = top
                .map
                .iter()
                .filter(|(k, _)| MISSION_ONLY_KEYS.contains(&k.get_ref().as_ref()))
                .min_by_key(|(k, _)| k.span().start)
            {
                return Err(self.err(
                    key.span(),
                    key.get_ref(),
                    format!(
                        "this is a mission spec (it has `{}` and no [design]): use `reentry \
                         mission {}`",
                        key.get_ref(),
                        printable(&self.path.display().to_string())
                    ),
                ));
            }
        }
        self.check_keys_with(&top, TOP_KEYS, |key| match key {
            "vehicle_defs" | "vehicle_def" => Some("define vehicles with [[vehicle]]".into()),
            "sampling" | "doe" => Some("the design of experiments goes in [design]".into()),
            _ => None,
        })?;

        let name = self.name(&top)?;
        let description = match top.get("description") {
            Some(n) => {
                let text = self.string(&n)?;
                check_text(text).map_err(|m| self.err(n.span(), &n.field, m))?;
                text.to_string()
            }
            None => String::new(),
        };
        let seed = match top.get("seed") {
            Some(n) => self.unsigned(&n, "a non-negative integer")?,
            None => {
                return Err(self.missing(
                    &top,
                    "seed",
                    "missing required key `seed` (a non-negative integer, the root of every \
                     random draw of the campaign)",
                ))
            }
        };
        let defined = self.vehicle_defs(&top)?;
        let vehicles = self.vehicles(&top, &defined)?;
        let entry = self.entry(&top)?;
        let design = self.design(&top)?;
        let factors = self.factors(&top, design, &entry)?;
        let dispersions = self.dispersions(&top, &Bases::new(&entry, &factors, &vehicles))?;
        let integrator = self.integrator(&top)?;
        let mut kernel = KernelSettings {
            integrator,
            ..KernelSettings::default()
        };
        self.limits(&top, &mut kernel, &entry, &factors)?;
        self.physics(&top, &mut kernel)?;
        let guidance = self.guidance(&top, &factors)?;
        let output = self.output(&top)?;
        self.sizes(
            &top,
            design,
            &factors,
            vehicles.len(),
            guidance.law.len(),
            &output,
        )?;
        self.apollo_points(&top, &guidance, design, &factors, vehicles.len())?;

        Ok(CampaignSpec {
            name,
            description,
            seed,
            source_path: self.path.to_path_buf(),
            source_text: self.text.to_string(),
            vehicles,
            entry: entry.entry,
            design,
            factors: factors
                .into_iter()
                .map(|(f, factor, _)| (f, factor))
                .collect(),
            dispersions,
            kernel,
            guidance,
            output,
        })
    }

    fn name(&self, top: &Tbl<'_, '_>) -> Res<String> {
        let Some(n) = top.get("name") else {
            return Err(self.missing(
                top,
                "name",
                "missing required key `name` (letters, digits, `.`, `_` and `-`; it names the \
                 output directory)",
            ));
        };
        let name = self.string(&n)?;
        check_name("campaign", name).map_err(|m| self.err(n.span(), &n.field, m))?;
        Ok(name.to_string())
    }

    /// Apollo guidance computes a reference per design point: at most
    /// [`MAX_APOLLO_DESIGN_POINTS`] of them.
    fn apollo_points(
        &self,
        top: &Tbl<'_, '_>,
        guidance: &GuidanceSpec,
        design: Design,
        factors: &[(FactorName, Factor, Range<usize>)],
        n_vehicles: usize,
    ) -> Res<()> {
        if !guidance.law.as_slice().contains(&GuidanceLaw::Apollo) {
            return Ok(());
        }
        let per_vehicle = match design {
            Design::MonteCarlo { samples }
            | Design::LatinHypercube { samples }
            | Design::Sobol { samples } => {
                // Only the factors' draws make design points differ: all fixed, one point.
                let varies = factors
                    .iter()
                    .any(|(_, f, _)| !matches!(f, Factor::Fixed(_)));
                if varies {
                    samples
                } else {
                    1
                }
            }
            Design::Grid => grid_levels(factors).unwrap_or(u64::MAX),
        };
        let points = per_vehicle.saturating_mul(n_vehicles as u64);
        if points <= MAX_APOLLO_DESIGN_POINTS {
            return Ok(());
        }
        let n = top
            .get("guidance")
            .and_then(|g| self.table(&g, "").ok())
            .and_then(|t| t.get("law"));
        let (span, field) = n.map_or((0..0, "guidance.law".to_string()), |n| (n.span(), n.field));
        Err(self.err(
            span,
            &field,
            format!(
                "apollo guidance computes a reference trajectory for each design point, and \
                 this campaign has up to {points}; at most {MAX_APOLLO_DESIGN_POINTS} are \
                 allowed (fix the factors that need not vary, or draw them as dispersions, \
                 which share their design point's reference)"
            ),
        ))
    }

    /// The cases per vehicle and in all, checked against [`MAX_TOTAL_CASES`], and the batches
    /// they make, checked against [`MAX_BATCHES`]. Counts are multiplied with overflow checks.
    fn sizes(
        &self,
        top: &Tbl<'_, '_>,
        design: Design,
        factors: &[(FactorName, Factor, Range<usize>)],
        n_vehicles: usize,
        n_laws: usize,
        output: &OutputSpec,
    ) -> Res<()> {
        // Where the size comes from: `design.samples`, or the [factors] of a grid.
        let (span, field, per_vehicle, what) = match design {
            Design::MonteCarlo { samples }
            | Design::LatinHypercube { samples }
            | Design::Sobol { samples } => {
                let n = self
                    .optional_table(top, "design")?
                    .and_then(|t| t.get("samples"));
                let span = n.map_or(0..0, |n| n.span());
                (
                    span,
                    "design.samples",
                    samples,
                    format!("{samples} samples"),
                )
            }
            Design::Grid => {
                let span = top.get("factors").map_or(0..0, |n| n.key.clone());
                let levels = grid_levels(factors).unwrap_or(u64::MAX);
                (span, "factors", levels, format!("{levels} grid points"))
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
                self.err(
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
            let given = self
                .optional_table(top, "output")?
                .and_then(|t| t.get("batch_size"));
            let (span, how) = match given {
                Some(n) => (n.span(), ""),
                None => (span, " (the default)"),
            };
            return Err(self.err(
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

    /// The `[[vehicle]]` definitions, validated, in document order.
    fn vehicle_defs(&self, top: &Tbl<'_, '_>) -> Res<Vec<(Vehicle, Range<usize>)>> {
        let Some(n) = top.get("vehicle") else {
            return Ok(Vec::new());
        };
        let items = match n.value() {
            DeValue::Array(a) => a,
            _ => {
                return Err(self.err(
                    n.key.clone(),
                    &n.field,
                    format!(
                        "wrong type: expected an array of tables `[[vehicle]]` (double \
                         brackets, one per vehicle), found a {}",
                        n.value().type_str()
                    ),
                ))
            }
        };
        let mut out: Vec<(Vehicle, Range<usize>)> = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let node = n.element(i, item);
            self.table(&node, "a vehicle table (`[[vehicle]]` or an inline table)")?;
            let def = VehicleDef::deserialize(item.clone().into_deserializer()).map_err(|e| {
                let span = e.span().unwrap_or_else(|| item.span());
                let field = format!("{}{}", node.field, path_at(item, span.start));
                self.err(
                    span,
                    &printable(&field),
                    format!("invalid vehicle: {}", printable(e.message())),
                )
            })?;
            let vehicle = def
                .to_vehicle()
                .map_err(|e| self.vehicle_error(&node, item, &e))?;
            let name_span = key_span_of(item, "name")
                .or_else(|| key_span_of(item, "base"))
                .unwrap_or_else(|| item.span());
            check_name("vehicle", &vehicle.name)
                .map_err(|m| self.err(name_span.clone(), &format!("{}.name", node.field), m))?;
            if vehicle.mass_kg > MAX_MASS_KG {
                return Err(self.err(
                    key_span_of(item, "mass_kg").unwrap_or_else(|| item.span()),
                    &format!("{}.mass_kg", node.field),
                    Domain::PositiveUpTo(MAX_MASS_KG, WHY_MASS).violation(vehicle.mass_kg, " kg"),
                ));
            }
            if BUILTIN_NAMES.contains(&vehicle.name.as_str()) {
                return Err(self.err(
                    name_span,
                    &format!("{}.name", node.field),
                    format!(
                        "\"{}\" is the name of a built-in vehicle; a [[vehicle]] needs a name of \
                         its own (built-in names: {})",
                        vehicle.name,
                        quoted(&BUILTIN_NAMES)
                    ),
                ));
            }
            if let Some((_, first)) = out.iter().find(|(v, _)| v.name == vehicle.name) {
                let (line, _) = self.line_col(first.start);
                return Err(self.err(
                    name_span,
                    &format!("{}.name", node.field),
                    format!(
                        "vehicle \"{}\" is already defined by the [[vehicle]] at line {line}; \
                         names must be unique",
                        vehicle.name
                    ),
                ));
            }
            out.push((vehicle, item.span()));
        }
        Ok(out)
    }

    fn vehicle_error(&self, node: &Node<'_, '_>, item: &Val<'_>, e: &VehicleError) -> SpecError {
        match e.field() {
            Some(f) => {
                let span = key_span_of(item, f).unwrap_or_else(|| item.span());
                self.err(
                    span,
                    &format!("{}.{f}", node.field),
                    printable(&e.to_string()),
                )
            }
            None => self.err(item.span(), &node.field, printable(&e.to_string())),
        }
    }

    fn vehicles(
        &self,
        top: &Tbl<'_, '_>,
        defined: &[(Vehicle, Range<usize>)],
    ) -> Res<Vec<Vehicle>> {
        let Some(n) = top.get("vehicles") else {
            return Err(self.missing(
                top,
                "vehicles",
                format!(
                    "missing required key `vehicles` (a list of vehicle names: built-in {} or \
                     names defined in [[vehicle]])",
                    quoted(&BUILTIN_NAMES)
                ),
            ));
        };
        let expected = "an array of vehicle names, e.g. vehicles = [\"sphere-cone-45\"] (define \
                        your own vehicles with [[vehicle]], singular)";
        let items = self.array(&n, expected)?;
        if items.is_empty() {
            return Err(self.err(
                n.span(),
                &n.field,
                format!(
                    "must list at least one vehicle; allowed: {}",
                    self.allowed_vehicles(defined)
                ),
            ));
        }
        if items.len() > MAX_VEHICLES {
            return Err(self.err(
                n.span(),
                &n.field,
                format!(
                    "lists {} vehicles; at most {MAX_VEHICLES} are allowed",
                    items.len()
                ),
            ));
        }
        let mut out: Vec<Vehicle> = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let e = n.element(i, item);
            let name = self.string(&e)?;
            if let Some(j) = out.iter().position(|v| v.name == name) {
                return Err(self.err(
                    e.span(),
                    &e.field,
                    format!(
                        "duplicate vehicle \"{}\" (already vehicles[{j}]); list each vehicle once",
                        printable(name)
                    ),
                ));
            }
            let vehicle = defined
                .iter()
                .find(|(v, _)| v.name == name)
                .map(|(v, _)| v.clone())
                .or_else(|| builtin(name));
            match vehicle {
                Some(v) => out.push(v),
                None => {
                    let names: Vec<&str> = BUILTIN_NAMES
                        .iter()
                        .copied()
                        .chain(defined.iter().map(|(v, _)| v.name.as_str()))
                        .collect();
                    let hint = suggestion(name, &names)
                        .map(|s| format!(" (did you mean \"{s}\"?)"))
                        .unwrap_or_default();
                    return Err(self.err(
                        e.span(),
                        &e.field,
                        format!(
                            "unknown vehicle \"{}\"{hint}; allowed: {}",
                            printable(name),
                            self.allowed_vehicles(defined)
                        ),
                    ));
                }
            }
        }
        Ok(out)
    }

    fn allowed_vehicles(&self, defined: &[(Vehicle, Range<usize>)]) -> String {
        let mut s = format!("built-in {}", quoted(&BUILTIN_NAMES));
        if defined.is_empty() {
            s.push_str(", or a vehicle defined with [[vehicle]]");
        } else {
            let names: Vec<&str> = defined.iter().map(|(v, _)| v.name.as_str()).collect();
            s.push_str(&format!(", or defined in [[vehicle]]: {}", quoted(&names)));
        }
        s
    }

    fn entry(&self, top: &Tbl<'_, '_>) -> Res<EntryRead> {
        let mut read = EntryRead {
            entry: NominalEntry::default(),
            altitude_km: NominalEntry::default().altitude_m / 1000.0,
            given: Vec::new(),
            altitude_span: None,
        };
        let Some(t) = self.optional_table(top, "entry")? else {
            return Ok(read);
        };
        self.check_keys_with(&t, ENTRY_KEYS, |key| match key {
            "gamma_deg" | "alpha_deg" | "mass_kg" => Some(format!(
                "`{key}` is not part of the nominal entry; give it in [factors] (a fixed value \
                 is fine)"
            )),
            _ => None,
        })?;
        for (key, n) in t.nodes() {
            read.given.push((key.to_string(), n.key.clone()));
            if key == "altitude_km" {
                let (domain, unit) = factor_domain(FactorName::AltitudeKm);
                read.altitude_km = self.number_in(&n, domain, unit)?;
                read.altitude_span = Some(n.span());
                read.entry.altitude_m = read.altitude_km * 1000.0;
                continue;
            }
            let e = &mut read.entry;
            match key {
                "velocity_m_s" => {
                    let (domain, unit) = factor_domain(FactorName::VelocityMS);
                    e.velocity_m_s = self.number_in(&n, domain, unit)?;
                }
                "heading_deg" => e.heading_deg = self.number(&n)?,
                "latitude_deg" => e.latitude_deg = self.number_in(&n, Domain::Angle90, " deg")?,
                "longitude_deg" => e.longitude_deg = self.number(&n)?,
                "bank_deg" => e.bank_deg = self.number(&n)?,
                _ => unreachable!("keys were checked"),
            }
        }
        Ok(read)
    }

    fn design(&self, top: &Tbl<'_, '_>) -> Res<Design> {
        let Some(t) = self.optional_table(top, "design")? else {
            return Err(self.missing(
                top,
                "design",
                format!(
                    "missing required table [design] (with kind = one of {})",
                    quoted(DESIGN_KINDS)
                ),
            ));
        };
        self.check_keys(&t, DESIGN_KEYS)?;
        let Some(kind_node) = t.get("kind") else {
            return Err(self.missing(
                &t,
                "kind",
                format!(
                    "missing required key `kind`; allowed: {}",
                    quoted(DESIGN_KINDS)
                ),
            ));
        };
        let kind = self.choice(&kind_node, DESIGN_KINDS)?;
        let samples = t.get("samples");
        if kind == "grid" {
            if let Some(n) = samples {
                return Err(self.err(
                    n.key.clone(),
                    &n.field,
                    "not applicable to kind = \"grid\": a grid's size is the product of its \
                     factors' level counts; remove `samples` or choose a sampling kind \
                     (\"monte-carlo\", \"latin-hypercube\", \"sobol\")",
                ));
            }
            return Ok(Design::Grid);
        }
        let Some(n) = samples else {
            return Err(self.missing(
                &t,
                "samples",
                format!(
                    "missing: kind = \"{kind}\" needs `samples`, the number of cases per \
                     vehicle (an integer ≥ 1)"
                ),
            ));
        };
        let samples = self.integer_at_least(&n, 1)?;
        if samples > MAX_TOTAL_CASES {
            return Err(self.err(
                n.span(),
                &n.field,
                format!(
                    "must be at most {MAX_TOTAL_CASES}, the most cases a campaign may have, got \
                     {samples}"
                ),
            ));
        }
        if kind == "sobol" && samples > MAX_SOBOL_POINTS {
            return Err(self.err(
                n.span(),
                &n.field,
                format!(
                    "kind = \"sobol\" supports at most {MAX_SOBOL_POINTS} samples (2^32), got \
                     {samples}; use \"monte-carlo\" or \"latin-hypercube\" for more"
                ),
            ));
        }
        Ok(match kind {
            "monte-carlo" => Design::MonteCarlo { samples },
            "latin-hypercube" => Design::LatinHypercube { samples },
            "sobol" => Design::Sobol { samples },
            _ => unreachable!("kind was checked"),
        })
    }

    /// The factors in [`FactorName::ALL`] order, each with the span of its key.
    fn factors(
        &self,
        top: &Tbl<'_, '_>,
        design: Design,
        entry: &EntryRead,
    ) -> Res<Vec<(FactorName, Factor, Range<usize>)>> {
        let Some(t) = self.optional_table(top, "factors")? else {
            return Err(self.missing(
                top,
                "factors",
                "missing required table [factors] (alpha_deg and gamma_deg at least)",
            ));
        };
        let keys: Vec<&str> = FactorName::ALL.iter().map(|f| f.key()).collect();
        self.check_keys_with(&t, &keys, |key| {
            DISPERSION_KEYS
                .contains(&key)
                .then(|| format!("`{key}` is a dispersion, not a factor; give it in [dispersions]"))
        })?;

        let mut out = Vec::new();
        for name in FactorName::ALL {
            let Some(n) = t.get(name.key()) else {
                if matches!(name, FactorName::AlphaDeg | FactorName::GammaDeg) {
                    return Err(self.missing(
                        &t,
                        name.key(),
                        format!(
                            "missing required factor `{}`; every design needs alpha_deg and \
                             gamma_deg (a fixed value such as {} = -5.0 is fine)",
                            name.key(),
                            name.key()
                        ),
                    ));
                }
                continue;
            };
            if let Some((_, span)) = entry.given.iter().find(|(k, _)| k == name.key()) {
                let (line, _) = self.line_col(span.start);
                return Err(self.err(
                    n.key.clone(),
                    &n.field,
                    format!(
                        "`{key}` is given both in [entry] (`entry.{key}`, line {line}) and in \
                         [factors] (`factors.{key}`); give it in one place: [entry] for the \
                         nominal value, [factors] to vary it",
                        key = name.key()
                    ),
                ));
            }
            let factor = self.factor(&n, name, design)?;
            out.push((name, factor, n.key.clone()));
        }

        if design == Design::Grid {
            let counts: Vec<String> = out.iter().map(|(_, f, _)| levels(f).to_string()).collect();
            let product = match grid_levels(&out) {
                Some(n) if n <= MAX_TOTAL_CASES => None,
                Some(n) => Some(n.to_string()),
                None => Some(format!("more than {}", u64::MAX)),
            };
            if let Some(product) = product {
                return Err(self.err(
                    t.span.clone(),
                    &t.field,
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

    fn factor(&self, n: &Node<'_, '_>, name: FactorName, design: Design) -> Res<Factor> {
        let (domain, unit) = factor_domain(name);
        let forms = "a number (fixed), a list of numbers, a grid range { start, stop, count } or \
                     a distribution { distribution = \"...\", ... }";
        match n.value() {
            DeValue::Integer(_) | DeValue::Float(_) => {
                Ok(Factor::Fixed(self.number_in(n, domain, unit)?))
            }
            DeValue::Array(items) => {
                if items.is_empty() {
                    return Err(self.err(
                        n.span(),
                        &n.field,
                        "the list of values is empty; give at least one value",
                    ));
                }
                if items.len() > MAX_LIST_LEN {
                    return Err(self.err(
                        n.span(),
                        &n.field,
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
                    .map(|(i, v)| self.number_in(&n.element(i, v), domain, unit))
                    .collect::<Res<Vec<f64>>>()?;
                Ok(Factor::Values(values))
            }
            DeValue::Table(_) => {
                let t = self.table(n, forms)?;
                if t.has("distribution") {
                    if !is_sampling(design) {
                        return Err(self.err(
                            n.span(),
                            &n.field,
                            "a distribution needs a sampling design (kind = \"monte-carlo\", \
                             \"latin-hypercube\" or \"sobol\"); kind = \"grid\" needs values (a \
                             list), a grid range { start, stop, count } or a fixed value",
                        ));
                    }
                    let d = self.distribution(&t, None, domain, unit)?;
                    Ok(Factor::Distribution(d))
                } else if GRID_KEYS.iter().any(|k| t.has(k)) {
                    if is_sampling(design) {
                        return Err(self.err(
                            n.span(),
                            &n.field,
                            format!(
                                "a grid range {{ start, stop, count }} needs kind = \"grid\"; in \
                                 a sampling design (kind = \"{}\") use distribution = \
                                 \"uniform\" with min and max (or a list of values)",
                                design_kind(design)
                            ),
                        ));
                    }
                    self.grid(&t, domain, unit)
                } else {
                    Err(self.err(
                        n.span(),
                        &n.field,
                        format!(
                            "a factor table needs `distribution` or `start`/`stop`/`count`; a \
                             factor is {forms}"
                        ),
                    ))
                }
            }
            _ => Err(self.type_err(n, forms)),
        }
    }

    fn grid(&self, t: &Tbl<'_, '_>, domain: Domain, unit: &str) -> Res<Factor> {
        self.check_keys(t, GRID_KEYS)?;
        let get = |key: &str| {
            t.get(key).ok_or_else(|| {
                self.missing(
                    t,
                    key,
                    format!("missing `{key}`; a grid range needs start, stop and count"),
                )
            })
        };
        let (start_n, stop_n, count_n) = (get("start")?, get("stop")?, get("count")?);
        let start = self.number_in(&start_n, domain, unit)?;
        let stop = self.number_in(&stop_n, domain, unit)?;
        let count = self.integer_at_least(&count_n, 1)?;
        if count > MAX_TOTAL_CASES {
            return Err(self.err(
                count_n.span(),
                &count_n.field,
                format!(
                    "must be at most {MAX_TOTAL_CASES}, the most cases a campaign may have, got \
                     {count}"
                ),
            ));
        }
        let (start_s, stop_s) = (show(start), show(stop));
        if start > stop {
            return Err(self.err(
                start_n.span(),
                &start_n.field,
                format!(
                    "the range is reversed: start = {start_s} is greater than stop = {stop_s}; a \
                     grid range runs upward (swap start and stop)"
                ),
            ));
        }
        if start == stop && count > 1 {
            return Err(self.err(
                count_n.span(),
                &count_n.field,
                format!(
                    "start = stop = {start_s} gives a single level, but count = {count}; use \
                     count = 1 (or a fixed value), or widen the range"
                ),
            ));
        }
        if start < stop && count == 1 {
            return Err(self.err(
                count_n.span(),
                &count_n.field,
                format!(
                    "count = 1 cannot span start = {start_s} to stop = {stop_s}; use count ≥ 2, or a \
                     fixed value for a single level"
                ),
            ));
        }
        let count = usize::try_from(count).map_err(|_| {
            self.err(
                count_n.span(),
                &count_n.field,
                "is too large for this platform",
            )
        })?;
        Ok(Factor::Grid { start, stop, count })
    }

    /// A distribution table. `mean_default`: the mean when `mean` is left out (`None` = the
    /// mean is required). Every value it can draw must lie in `domain`: the bounds (`min`,
    /// `max`) of a uniform or truncated normal, and mean ± Z_MAX·sd of a normal.
    fn distribution(
        &self,
        t: &Tbl<'_, '_>,
        mean_default: Option<f64>,
        domain: Domain,
        unit: &'static str,
    ) -> Res<Distribution> {
        let Some(kind_node) = t.get("distribution") else {
            return Err(self.missing(
                t,
                "distribution",
                format!(
                    "missing `distribution`; a distribution table is e.g. {{ distribution = \
                     \"normal\", sd = 1.0 }}; allowed distributions: {}",
                    quoted(DISTRIBUTIONS)
                ),
            ));
        };
        let kind = self.choice(&kind_node, DISTRIBUTIONS)?;
        let keys: &[&str] = match kind {
            "uniform" => &["distribution", "min", "max"],
            "normal" => &["distribution", "mean", "sd"],
            _ => &["distribution", "mean", "sd", "min", "max"],
        };
        self.check_keys_with(t, keys, |key| {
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

        let missing = |key: &str| {
            self.missing(
                t,
                key,
                format!(
                    "missing `{key}`; distribution = \"{kind}\" takes {}",
                    backticked(&keys[1..])
                ),
            )
        };
        let required = |key: &str| t.get(key).ok_or_else(|| missing(key));
        let bounds = || -> Res<(f64, f64)> {
            let (min_n, max_n) = (required("min")?, required("max")?);
            let min = self.number_in(&min_n, domain, unit)?;
            let max = self.number_in(&max_n, domain, unit)?;
            if min >= max {
                return Err(self.err(
                    min_n.span(),
                    &min_n.field,
                    format!("min = {} must be less than max = {}", show(min), show(max)),
                ));
            }
            Ok((min, max))
        };
        let mean_sd = || -> Res<(f64, f64)> {
            let mean = match (t.get("mean"), mean_default) {
                (Some(n), _) => self.number(&n)?,
                (None, Some(m)) => m,
                (None, None) => return Err(missing("mean")),
            };
            let sd_n = required("sd")?;
            let sd = self.number(&sd_n)?;
            if sd <= 0.0 {
                return Err(self.err(
                    sd_n.span(),
                    &sd_n.field,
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
                self.check_draws(t, &d, &Draws::own(domain, unit))?;
                d
            }
            _ => {
                let (mean, sd) = mean_sd()?;
                let (min, max) = bounds()?;
                Distribution::TruncatedNormal { mean, sd, min, max }
            }
        })
    }

    fn dispersions(&self, top: &Tbl<'_, '_>, bases: &Bases) -> Res<Dispersions> {
        let mut d = Dispersions::default();
        let Some(t) = self.optional_table(top, "dispersions")? else {
            return Ok(d);
        };
        self.check_keys_with(&t, DISPERSION_KEYS, |key| {
            FactorName::from_key(key).map(|_| {
                format!("`{key}` cannot be dispersed; vary it as a factor in [factors] instead")
            })
        })?;
        for (key, n) in t.nodes() {
            if key == "density_profile" {
                d.density_profile = self.density_profile(&n)?;
                continue;
            }
            let (domain, unit) = match key {
                "density_scale_pct" | "mass_pct" | "cd_pct" | "parachute_cd_pct" => {
                    (Domain::Percent, " %")
                }
                "cl_pct" => (Domain::SignedPercent, " %"),
                "gamma_deg" | "heading_deg" => (Domain::Any, " deg"),
                "velocity_m_s" => (Domain::Any, " m/s"),
                _ => unreachable!("keys were checked"),
            };
            let table = self.table(
                &n,
                "a distribution table, e.g. { distribution = \"normal\", sd = 1.0 }",
            )?;
            let dist = self.distribution(&table, Some(0.0), domain, unit)?;
            // What the dispersion is added to or scales must stay physical as flown.
            let flown = match key {
                "gamma_deg" => Some(&bases.gamma),
                "velocity_m_s" => Some(&bases.velocity),
                "heading_deg" => Some(&bases.heading),
                "mass_pct" => Some(&bases.mass),
                _ => None,
            };
            if let Some(f) = flown {
                self.check_draws(&table, &dist, f)?;
            }
            let dist = Some(dist);
            match key {
                "density_scale_pct" => d.density_scale_pct = dist,
                "mass_pct" => d.mass_pct = dist,
                "cd_pct" => d.cd_pct = dist,
                "cl_pct" => d.cl_pct = dist,
                "gamma_deg" => d.gamma_deg = dist,
                "velocity_m_s" => d.velocity_m_s = dist,
                "heading_deg" => d.heading_deg = dist,
                "parachute_cd_pct" => d.parachute_cd_pct = dist,
                _ => unreachable!("keys were checked"),
            }
        }
        Ok(d)
    }

    /// Refuses the distribution of table `t` if a value it can draw ([`support`]: a uniform's
    /// or truncated normal's bounds, mean ± Z_MAX·sd for a normal), taken alone or combined with
    /// the design values it applies to, leaves the domain. The error points at the parameter
    /// to change and says which distributions would fit.
    fn check_draws(&self, t: &Tbl<'_, '_>, d: &Distribution, w: &Draws) -> Res<()> {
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
        let (span, field) = match t.get(key) {
            Some(n) => (n.span(), n.field),
            None => (t.span.clone(), t.path(key)),
        };
        let message = match &w.flown {
            None => format!(
                "{draws}, but `{}` must be {}; {advice}",
                t.field,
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
        Err(self.err(span, &field, message))
    }

    fn density_profile(&self, n: &Node<'_, '_>) -> Res<Option<DensityProfileSpec>> {
        let mut profile = DensityProfileSpec {
            sigma_pct: DEFAULT_SIGMA_PCT.to_vec(),
            correlation_km: DEFAULT_CORRELATION_KM,
        };
        let t = match n.value() {
            DeValue::Boolean(true) => return Ok(Some(profile)),
            DeValue::Boolean(false) => return Ok(None),
            DeValue::Table(_) => self.table(n, "")?,
            _ => {
                return Err(self.type_err(
                    n,
                    "true (the default profile), false, or a table { sigma_pct = [[km, %], \
                     ...], correlation_km = ... }",
                ))
            }
        };
        self.check_keys(&t, DENSITY_PROFILE_KEYS)?;
        if let Some(s) = t.get("sigma_pct") {
            let rows = self.array(&s, "an array of [altitude_km, sigma_pct] pairs")?;
            if rows.is_empty() {
                return Err(self.err(
                    s.span(),
                    &s.field,
                    "the table is empty; give at least one [altitude_km, sigma_pct] row",
                ));
            }
            if rows.len() > MAX_LIST_LEN {
                return Err(self.err(
                    s.span(),
                    &s.field,
                    format!(
                        "has {} rows; at most {MAX_LIST_LEN} are allowed",
                        rows.len()
                    ),
                ));
            }
            let mut table: Vec<(f64, f64)> = Vec::with_capacity(rows.len());
            for (i, row) in rows.iter().enumerate() {
                let r = s.element(i, row);
                let pair = self.array(&r, "an [altitude_km, sigma_pct] pair")?;
                if pair.len() != 2 {
                    return Err(self.err(
                        r.span(),
                        &r.field,
                        format!(
                            "expected an [altitude_km, sigma_pct] pair, found {} numbers",
                            pair.len()
                        ),
                    ));
                }
                let alt_n = r.element(0, &pair[0]);
                let sig_n = r.element(1, &pair[1]);
                let alt = self.number(&alt_n)?;
                if alt < 0.0 {
                    return Err(self.err(
                        alt_n.span(),
                        &alt_n.field,
                        format!("altitudes must be ≥ 0 km, got {}", show(alt)),
                    ));
                }
                let sigma = self.number(&sig_n)?;
                if sigma < 0.0 {
                    return Err(self.err(
                        sig_n.span(),
                        &sig_n.field,
                        format!("sigma must be ≥ 0 %, got {}", show(sigma)),
                    ));
                }
                if sigma > MAX_SIGMA_PCT {
                    return Err(self.err(
                        sig_n.span(),
                        &sig_n.field,
                        format!(
                            "sigma must be at most {MAX_SIGMA_PCT} % (1σ of ln ρ = 1, a factor e: \
                             beyond any atmosphere model's perturbations), got {}",
                            show(sigma)
                        ),
                    ));
                }
                if let Some(&(prev, _)) = table.last() {
                    if alt <= prev {
                        return Err(self.err(
                            alt_n.span(),
                            &alt_n.field,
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
        if let Some(c) = t.get("correlation_km") {
            profile.correlation_km = self.number_in(&c, Domain::Positive, " km")?;
        }
        Ok(Some(profile))
    }

    fn integrator(&self, top: &Tbl<'_, '_>) -> Res<IntegratorChoice> {
        let Some(t) = self.optional_table(top, "integrator")? else {
            return Ok(KernelSettings::default().integrator);
        };
        self.check_keys(&t, INTEGRATOR_KEYS)?;
        let method = match t.get("method") {
            Some(n) => self.choice(&n, INTEGRATOR_METHODS)?,
            None => "adaptive",
        };
        let how = if t.has("method") {
            ""
        } else {
            " (the default)"
        };
        match method {
            "adaptive" => {
                if let Some(n) = t.get("dt_s") {
                    return Err(self.err(
                        n.key.clone(),
                        &n.field,
                        format!(
                            "not applicable: `dt_s` is the step of method = \"rk4\", and the \
                             method is \"adaptive\"{how}; remove it, or set method = \"rk4\""
                        ),
                    ));
                }
                let mut settings = match KernelSettings::default().integrator {
                    IntegratorChoice::Adaptive(a) => a,
                    IntegratorChoice::Rk4 { .. } => AdaptiveSettings::default(),
                };
                if let Some(n) = t.get("rtol") {
                    let rtol = self.number(&n)?;
                    if !(rtol > 0.0 && rtol < 1.0) {
                        return Err(self.err(
                            n.span(),
                            &n.field,
                            format!(
                                "must be between 0 and 1, both excluded (e.g. 3e-7), got {}",
                                show(rtol)
                            ),
                        ));
                    }
                    settings.rtol = rtol;
                }
                Ok(IntegratorChoice::Adaptive(settings))
            }
            _ => {
                if let Some(n) = t.get("rtol") {
                    return Err(self.err(
                        n.key.clone(),
                        &n.field,
                        "not applicable: `rtol` is the tolerance of method = \"adaptive\", and \
                         the method is \"rk4\"; give the fixed step `dt_s` instead",
                    ));
                }
                let dt_s = match t.get("dt_s") {
                    Some(n) => {
                        let dt = self.number(&n)?;
                        if !(dt > 0.0 && dt <= MAX_RK4_DT_S) {
                            return Err(self.err(
                                n.span(),
                                &n.field,
                                format!(
                                    "must be greater than 0 and at most {MAX_RK4_DT_S} s (longer \
                                     steps go unstable under the parachutes and turn landed \
                                     cases into skip-outs), got {}",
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
        }
    }

    fn limits(
        &self,
        top: &Tbl<'_, '_>,
        kernel: &mut KernelSettings,
        entry: &EntryRead,
        factors: &[(FactorName, Factor, Range<usize>)],
    ) -> Res<()> {
        let mut skip_node = None;
        if let Some(t) = self.optional_table(top, "limits")? {
            self.check_keys(&t, LIMITS_KEYS)?;
            if let Some(n) = t.get("g_limit") {
                kernel.g_limit = self.number_in(&n, Domain::Positive, " g")?;
            }
            if let Some(n) = t.get("max_time_s") {
                kernel.max_time_s = self.number_in(&n, Domain::Positive, " s")?;
            }
            if let Some(n) = t.get("skip_out_altitude_km") {
                kernel.skip_out_altitude_m = self.number_in(&n, Domain::Positive, " km")? * 1000.0;
                skip_node = Some(n);
            }
        }

        // The highest entry altitude of any case.
        let altitude_factor = factors.iter().find(|(f, ..)| *f == FactorName::AltitudeKm);
        let (top_km, what, field, span) = match altitude_factor {
            Some((_, factor, span)) => {
                let (_, max) = factor.range();
                (
                    max,
                    "the largest entry altitude of `factors.altitude_km`",
                    "factors.altitude_km",
                    span.clone(),
                )
            }
            None => (
                entry.altitude_km,
                if entry.altitude_span.is_some() {
                    "the entry altitude `entry.altitude_km`"
                } else {
                    "the default entry altitude"
                },
                "entry.altitude_km",
                entry.altitude_span.clone().unwrap_or(0..0),
            ),
        };
        let skip_km = kernel.skip_out_altitude_m / 1000.0;
        if skip_km <= top_km {
            let (top_km, skip_km) = (show(top_km), show(skip_km));
            return Err(match skip_node {
                Some(n) => self.err(
                    n.span(),
                    &n.field,
                    format!("must be above {what} ({top_km} km), got {skip_km} km"),
                ),
                None => self.err(
                    span,
                    field,
                    format!(
                        "{top_km} km is not below the skip-out altitude, {skip_km} km (the \
                         default of `limits.skip_out_altitude_km`); set [limits] \
                         skip_out_altitude_km above it"
                    ),
                ),
            });
        }
        Ok(())
    }

    fn physics(&self, top: &Tbl<'_, '_>, kernel: &mut KernelSettings) -> Res<()> {
        let Some(t) = self.optional_table(top, "physics")? else {
            return Ok(());
        };
        self.check_keys_with(&t, PHYSICS_KEYS, |key| {
            HEATING_KEYS.contains(&key).then(|| {
                format!("`{key}` goes in the heating table: heating = {{ {key} = \"...\" }}")
            })
        })?;
        if let Some(n) = t.get("rotating_earth") {
            kernel.rotating_earth = self.boolean(&n)?;
        }
        if let Some(n) = t.get("heating_k") {
            kernel.heating_k = self.number_in(
                &n,
                Domain::PositiveUpTo(
                    MAX_HEATING_K,
                    "the constants of planetary atmospheres are of order 1e-4",
                ),
                " SI",
            )?;
        }
        if let Some(n) = t.get("descent") {
            kernel.descent = match self.choice(&n, &["quasi-steady", "full"])? {
                "full" => Descent::Full,
                _ => Descent::QuasiSteady,
            };
        }
        if let Some(n) = t.get("heating") {
            let h = self.table(
                &n,
                "a table, e.g. heating = { convective = \"sutton-graves\", radiative = \
                 \"tauber-sutton\" }",
            )?;
            self.check_keys(&h, HEATING_KEYS)?;
            if let Some(n) = h.get("convective") {
                let name = self.choice(&n, &ConvectiveModel::NAMES)?;
                kernel.heating.convective = name.parse().expect("a listed name parses");
            }
            if let Some(n) = h.get("radiative") {
                let name = self.choice(&n, &RadiativeModel::NAMES)?;
                kernel.heating.radiative = name.parse().expect("a listed name parses");
            }
        }
        Ok(())
    }

    /// The `[guidance]` section, checked against the target factors of `[factors]`.
    fn guidance(
        &self,
        top: &Tbl<'_, '_>,
        factors: &[(FactorName, Factor, Range<usize>)],
    ) -> Res<GuidanceSpec> {
        let mut g = GuidanceSpec::default();
        let target_factor = factors.iter().find(|(f, ..)| {
            matches!(
                f,
                FactorName::TargetDownrangeKm | FactorName::TargetCrossrangeKm
            )
        });
        let t = self.optional_table(top, "guidance")?;
        if let Some(t) = &t {
            self.check_keys(t, GUIDANCE_KEYS)?;
            if let Some(n) = t.get("law") {
                g.law = self.laws(&n)?;
            }
        }
        let t = match t {
            Some(t) if g.guided() => t,
            t => {
                // Unguided: nothing else may be given.
                return self.unguided(t.as_ref(), target_factor).map(|()| g);
            }
        };
        let varies_downrange = factors
            .iter()
            .any(|(f, ..)| *f == FactorName::TargetDownrangeKm);
        g.target = Some(self.target(&t, target_factor, varies_downrange)?);
        let s = &mut g.settings;
        let deg = |v: f64| v.to_radians();
        for (key, domain, unit) in [
            ("cycle_s", Domain::Between(0.1, 60.0), " s"),
            ("activation_g", Domain::Between(0.001, 1.0), " g"),
            ("final_bank_deg", Domain::Between(0.0, 180.0), " deg"),
            ("end_speed_m_s", Domain::Between(100.0, 5000.0), " m/s"),
            ("predictor_step_s", Domain::Between(0.05, 30.0), " s"),
            ("deadband_high_deg", Domain::Between(0.0, 30.0), " deg"),
            ("deadband_low_deg", Domain::Between(0.0, 30.0), " deg"),
            ("estimator_gain", Domain::Between(0.0, 1.0), ""),
            ("g_limiter_fraction", Domain::Between(0.0, 1.0), ""),
            ("bank_rate_deg_s", Domain::Between(0.1, 360.0), " deg/s"),
            ("bank_accel_deg_s2", Domain::Between(0.1, 3600.0), " deg/s²"),
        ] {
            let Some(n) = t.get(key) else { continue };
            let v = self.number_in(&n, domain, unit)?;
            match key {
                "cycle_s" => s.cycle_s = v,
                "activation_g" => s.activation_g = v,
                "final_bank_deg" => s.final_bank_rad = deg(v),
                "end_speed_m_s" => s.end_speed_m_s = v,
                "predictor_step_s" => s.predictor_step_s = v,
                "deadband_high_deg" => s.deadband_high_rad = deg(v),
                "deadband_low_deg" => s.deadband_low_rad = deg(v),
                "estimator_gain" => s.estimator_gain = v,
                "g_limiter_fraction" => s.g_limiter_fraction = v,
                "bank_rate_deg_s" => g.limits.rate_rad_s = deg(v),
                _ => g.limits.accel_rad_s2 = deg(v),
            }
        }
        if let Some(n) = t.get("max_predictions") {
            let m = self.integer_at_least(&n, 1)?;
            if m > 100 {
                return Err(self.err(
                    n.span(),
                    &n.field,
                    format!("must be at most 100 predictions a cycle, got {m}"),
                ));
            }
            s.max_predictions = m as u32;
        }
        if s.deadband_low_rad > s.deadband_high_rad {
            let n = t
                .get("deadband_low_deg")
                .or_else(|| t.get("deadband_high_deg"))
                .expect("a default pair is ordered");
            return Err(self.err(
                n.span(),
                &n.field,
                format!(
                    "the deadband at the end speed ({} deg) must not be wider than the one at                      entry speed, deadband_high_deg ({} deg)",
                    show(s.deadband_low_rad.to_degrees()),
                    show(s.deadband_high_rad.to_degrees())
                ),
            ));
        }
        Ok(g)
    }

    /// `law`: one law's name, or (in a campaign) a list of guiding laws to compare.
    fn laws(&self, n: &Node<'_, '_>) -> Res<Laws> {
        let name = |n: &Node<'_, '_>| -> Res<GuidanceLaw> {
            Ok(self
                .choice(n, &GuidanceLaw::NAMES)?
                .parse()
                .expect("a listed name parses"))
        };
        let DeValue::Array(items) = n.value() else {
            return Ok(Laws::one(name(n)?));
        };
        if !self.factors {
            return Err(self.err(
                n.span(),
                &n.field,
                "a mission flies one law: give its name, e.g. law = \"apollo\" (lists of \
                 laws compare them in a campaign)",
            ));
        }
        let mut laws = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let e = n.element(i, item);
            let law = name(&e)?;
            if law == GuidanceLaw::None {
                return Err(self.err(
                    e.span(),
                    &e.field,
                    "a list of laws compares guidance laws on one target; \"none\" flies no \
                     target (run the open-loop cases in a campaign of their own)",
                ));
            }
            if let Some(j) = laws.iter().position(|l| *l == law) {
                return Err(self.err(
                    e.span(),
                    &e.field,
                    format!("duplicate law \"{law}\" (already law[{j}]); list each law once"),
                ));
            }
            laws.push(law);
        }
        Laws::from_slice(&laws).ok_or_else(|| {
            self.err(
                n.span(),
                &n.field,
                format!(
                    "must list at least one law; allowed: {}",
                    quoted(&GuidanceLaw::NAMES[1..])
                ),
            )
        })
    }

    /// An unguided campaign gives no guidance parameter and no target factor.
    fn unguided(
        &self,
        t: Option<&Tbl<'_, '_>>,
        target_factor: Option<&(FactorName, Factor, Range<usize>)>,
    ) -> Res<()> {
        let stray = t.and_then(|t| {
            t.nodes()
                .into_iter()
                .find(|(k, _)| *k != "law")
                .map(|(_, n)| (n.key.clone(), n.field))
        });
        let stray = stray.or_else(|| {
            target_factor.map(|(f, _, span)| (span.clone(), format!("factors.{}", f.key())))
        });
        match stray {
            Some((span, field)) => Err(self.err(
                span,
                &field,
                "applies to guided cases only; set [guidance] law = \"predictor-corrector\"",
            )),
            None => Ok(()),
        }
    }

    /// The guided cases' target: `target = { downrange_km, crossrange_km }` or
    /// `{ latitude_deg, longitude_deg }`, or the target factors.
    fn target(
        &self,
        t: &Tbl<'_, '_>,
        factor: Option<&(FactorName, Factor, Range<usize>)>,
        varies_downrange: bool,
    ) -> Res<TargetSpec> {
        let example = "a table, e.g. target = { downrange_km = 3000.0, crossrange_km = 0.0 } or \
                       target = { latitude_deg = -10.0, longitude_deg = 27.0 }";
        let or_factor = if self.factors {
            ", or factors.target_downrange_km"
        } else {
            ""
        };
        let need_downrange = |span: Range<usize>, field: &str| {
            let why = if self.factors {
                "an along-track target needs `downrange_km` (here, or as \
                 factors.target_downrange_km)"
            } else {
                "an along-track target needs `downrange_km`"
            };
            self.err(span, field, why)
        };
        let Some(n) = t.get("target") else {
            if factor.is_none() {
                return Err(self.missing(
                    t,
                    "target",
                    format!("guided cases need a target: {example}{or_factor}"),
                ));
            }
            if !varies_downrange {
                return Err(need_downrange(t.span.clone(), &t.path("target")));
            }
            return Ok(TargetSpec::AlongTrack {
                downrange_km: None,
                crossrange_km: 0.0,
            });
        };
        let tt = self.table(&n, example)?;
        let geographic = GEOGRAPHIC_KEYS.iter().any(|k| tt.has(k));
        let along = ALONG_TRACK_KEYS.iter().any(|k| tt.has(k));
        if geographic && along {
            return Err(self.err(
                tt.span.clone(),
                &tt.field,
                "give the target either along the entry track (downrange_km, crossrange_km) or \
                 as a point (latitude_deg, longitude_deg), not both",
            ));
        }
        if geographic {
            self.check_keys(&tt, GEOGRAPHIC_KEYS)?;
            if let Some((f, _, span)) = factor {
                return Err(self.err(
                    span.clone(),
                    &format!("factors.{}", f.key()),
                    "varies a target along the entry track, but `guidance.target` is a fixed \
                     point (latitude_deg, longitude_deg); give one or the other",
                ));
            }
            let get = |key: &str, domain: Domain| -> Res<f64> {
                match tt.get(key) {
                    Some(n) => self.number_in(&n, domain, " deg"),
                    None => Err(self.missing(
                        &tt,
                        key,
                        format!(
                            "missing `{key}`: a point target needs latitude_deg and \
                             longitude_deg"
                        ),
                    )),
                }
            };
            return Ok(TargetSpec::Geographic {
                latitude_deg: get("latitude_deg", Domain::Between(-90.0, 90.0))?,
                longitude_deg: get("longitude_deg", Domain::Any)?,
            });
        }
        self.check_keys(&tt, ALONG_TRACK_KEYS)?;
        let mut downrange_km = None;
        let mut crossrange_km = 0.0;
        for (key, name) in [
            ("downrange_km", FactorName::TargetDownrangeKm),
            ("crossrange_km", FactorName::TargetCrossrangeKm),
        ] {
            let Some(n) = tt.get(key) else { continue };
            if let Some((_, _, span)) = factor.filter(|(f, ..)| *f == name) {
                let (line, _) = self.line_col(span.start);
                return Err(self.err(
                    n.key.clone(),
                    &n.field,
                    format!(
                        "is given both here and as `factors.{}` (line {line}); give it in one \
                         place: here for one target, in [factors] to vary it",
                        name.key()
                    ),
                ));
            }
            let (domain, unit) = factor_domain(name);
            let v = self.number_in(&n, domain, unit)?;
            if key == "downrange_km" {
                downrange_km = Some(v);
            } else {
                crossrange_km = v;
            }
        }
        if downrange_km.is_none() && !varies_downrange {
            return Err(need_downrange(tt.span.clone(), &tt.field));
        }
        Ok(TargetSpec::AlongTrack {
            downrange_km,
            crossrange_km,
        })
    }

    fn output(&self, top: &Tbl<'_, '_>) -> Res<OutputSpec> {
        let mut out = OutputSpec::default();
        let Some(t) = self.optional_table(top, "output")? else {
            return Ok(out);
        };
        self.check_keys(&t, OUTPUT_KEYS)?;
        if let Some(n) = t.get("batch_size") {
            let b = self.integer_at_least(&n, 1)?;
            if b > MAX_BATCH_SIZE {
                return Err(self.err(
                    n.span(),
                    &n.field,
                    format!("must be at most {MAX_BATCH_SIZE}, got {b}"),
                ));
            }
            out.batch_size = b;
        }
        if let Some(n) = t.get("trajectories") {
            let tt = self.table(&n, "a table { every = ..., best = ..., interval_s = ... }")?;
            self.check_keys(&tt, TRAJECTORY_KEYS)?;
            let mut spec = TrajectorySpec {
                every: 0,
                best: false,
                interval_s: 1.0,
            };
            if let Some(e) = tt.get("every") {
                spec.every = self.unsigned(&e, "a non-negative integer (0 = none)")?;
            }
            if let Some(b) = tt.get("best") {
                spec.best = self.boolean(&b)?;
            }
            if let Some(i) = tt.get("interval_s") {
                spec.interval_s = self.number_in(&i, Domain::Positive, " s")?;
            }
            out.trajectories = (spec.every > 0 || spec.best).then_some(spec);
        }
        Ok(out)
    }
}

// ---------------------------------------------------------------------------------------------
// Unit tests
// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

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
    fn line_and_column_are_one_based_in_characters() {
        let cx = Cx {
            path: Path::new("x"),
            text: "ab\nμx = 1\n",
            factors: true,
        };
        assert_eq!(cx.line_col(0), (1, 1));
        assert_eq!(cx.line_col(3), (2, 1));
        assert_eq!(cx.line_col(5), (2, 2)); // after the two-byte μ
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
        assert_eq!(suggestion("sede", TOP_KEYS), Some("seed"));
        assert_eq!(suggestion("zzzzzz", TOP_KEYS), None);
        // A long key costs time linear in its length, not a table of its square.
        assert_eq!(suggestion(&"x".repeat(100_000), TOP_KEYS), None);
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
    fn path_at_finds_nested_keys() {
        let root =
            DeTable::parse("[[vehicle]]\nname = \"a\"\n[vehicle.parachutes.main]\nc_d = \"x\"\n")
                .unwrap();
        let v = &root.get_ref().get("vehicle").unwrap();
        let DeValue::Array(items) = v.get_ref() else {
            panic!()
        };
        let offset = "[[vehicle]]\nname = \"a\"\n[vehicle.parachutes.main]\nc_d = ".len();
        assert_eq!(path_at(&items[0], offset), ".parachutes.main.c_d");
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
