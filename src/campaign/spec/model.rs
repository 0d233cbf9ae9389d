//! The campaign spec as the rest of the program sees it: validated, typed, SI where the
//! kernel needs SI. Parsing and validation live in `parse.rs`; this file is only the model.

use std::path::PathBuf;

use crate::campaign::dispersion::{position, Base, COUNT, DENSITY_SCALE, DISPERSIONS};
use crate::campaign::sampling::copula::Copula;
use crate::guidance::{GuidanceLaw, GuidanceSettings};
use crate::kernel::control::ActuatorLimits;
use crate::kernel::{EntryInterface, KernelSettings};
use crate::physics::vehicle::Vehicle;

/// A probability distribution over one scalar, in the unit of the quantity it describes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum Distribution {
    Uniform {
        min: f64,
        max: f64,
    },
    Normal {
        mean: f64,
        sd: f64,
    },
    /// A normal restricted to [min, max] (renormalised, not clipped).
    TruncatedNormal {
        mean: f64,
        sd: f64,
        min: f64,
        max: f64,
    },
}

/// How one factor varies across the cases of a design.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum Factor {
    /// One value for every case.
    Fixed(f64),
    /// Explicit levels (grid design) or equally likely choices (sampling designs).
    Values(Vec<f64>),
    /// `count` evenly spaced levels from `start` to `stop` inclusive (grid design only).
    Grid { start: f64, stop: f64, count: usize },
    /// Drawn per case (sampling designs only).
    Distribution(Distribution),
}

impl Factor {
    /// The lowest and highest value the factor takes (a distribution's
    /// [`support`](crate::campaign::sampling::dist::support)).
    pub fn range(&self) -> (f64, f64) {
        match self {
            Factor::Fixed(v) => (*v, *v),
            Factor::Values(v) => v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                }),
            Factor::Grid { start, stop, .. } => (start.min(*stop), start.max(*stop)),
            Factor::Distribution(d) => crate::campaign::sampling::dist::support(d),
        }
    }
}

/// The case inputs a factor can vary. Values are in the unit of the factor's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub enum FactorName {
    AlphaDeg,
    GammaDeg,
    BankDeg,
    VelocityMS,
    AltitudeKm,
    HeadingDeg,
    LatitudeDeg,
    LongitudeDeg,
    MassKg,
    /// Guided cases: the target along and across the design point's entry track.
    TargetDownrangeKm,
    TargetCrossrangeKm,
}

impl FactorName {
    pub const ALL: [FactorName; 11] = [
        FactorName::AlphaDeg,
        FactorName::GammaDeg,
        FactorName::BankDeg,
        FactorName::VelocityMS,
        FactorName::AltitudeKm,
        FactorName::HeadingDeg,
        FactorName::LatitudeDeg,
        FactorName::LongitudeDeg,
        FactorName::MassKg,
        FactorName::TargetDownrangeKm,
        FactorName::TargetCrossrangeKm,
    ];

    /// The key in the spec's `[factors]` (and `[entry]`) table.
    pub fn key(self) -> &'static str {
        match self {
            FactorName::AlphaDeg => "alpha_deg",
            FactorName::GammaDeg => "gamma_deg",
            FactorName::BankDeg => "bank_deg",
            FactorName::VelocityMS => "velocity_m_s",
            FactorName::AltitudeKm => "altitude_km",
            FactorName::HeadingDeg => "heading_deg",
            FactorName::LatitudeDeg => "latitude_deg",
            FactorName::LongitudeDeg => "longitude_deg",
            FactorName::MassKg => "mass_kg",
            FactorName::TargetDownrangeKm => "target_downrange_km",
            FactorName::TargetCrossrangeKm => "target_crossrange_km",
        }
    }

    pub(crate) fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.key() == key)
    }
}

/// How the factor space is covered, per vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Design {
    /// Full factorial over every factor's levels.
    Grid,
    /// `samples` independent draws.
    MonteCarlo { samples: u64 },
    /// `samples` stratified draws, one per stratum of every factor.
    LatinHypercube { samples: u64 },
    /// The first `samples` points of a scrambled Sobol sequence.
    Sobol { samples: u64 },
}

/// The altitude-correlated density perturbation profile (first-order Gauss–Markov in altitude).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DensityProfileSpec {
    /// 1σ of ln ρ (as percent) at altitudes (km), linearly interpolated, held beyond the ends.
    pub sigma_pct: Vec<(f64, f64)>,
    /// Correlation length of the Gauss–Markov process, km.
    pub correlation_km: f64,
}

/// Per-case random departures from the nominal case. `None` = not dispersed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dispersions {
    /// The scalar dispersions, in the order of [`DISPERSIONS`] (percent, or additive in the
    /// unit of the key).
    pub scalars: [Option<Distribution>; COUNT],
    pub density_profile: Option<DensityProfileSpec>,
    /// Correlations between scalar dispersions (a Gaussian copula; None: independent).
    pub correlation: Option<Correlation>,
}

/// `[dispersions] correlation`: the pairs as given, and the copula they make.
#[derive(Clone, Debug, PartialEq)]
pub struct Correlation {
    /// (key, key, correlation of the normal scores), in the spec's order.
    pub pairs: Vec<(&'static str, &'static str, f64)>,
    pub copula: Copula,
}

impl Dispersions {
    pub fn any(&self) -> bool {
        *self != Dispersions::default()
    }

    /// The distribution of the dispersion with `key`, if dispersed.
    pub fn get(&self, key: &str) -> Option<&Distribution> {
        position(key).and_then(|i| self.scalars[i].as_ref())
    }

    /// Whether a dispersion is added to or scales `base`.
    pub fn varies(&self, base: Base) -> bool {
        DISPERSIONS
            .iter()
            .zip(&self.scalars)
            .any(|(d, s)| d.base == Some(base) && s.is_some())
    }
}

/// Number of the scalar dispersions the spec hash has always named (absent ones as null);
/// one added later is named only when given, so that older specs keep their hash.
const HASHED_ALWAYS: usize = 8;

impl serde::Serialize for Dispersions {
    /// As the struct of named fields this replaced: the density scale, the profile, the rest.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let given = (HASHED_ALWAYS..COUNT)
            .filter(|&i| self.scalars[i].is_some())
            .count();
        let correlated = usize::from(self.correlation.is_some());
        let mut st = s.serialize_struct("Dispersions", HASHED_ALWAYS + 1 + given + correlated)?;
        for (i, (d, v)) in DISPERSIONS.iter().zip(&self.scalars).enumerate() {
            if i < HASHED_ALWAYS || v.is_some() {
                st.serialize_field(d.key, v)?;
            }
            if i == DENSITY_SCALE {
                st.serialize_field("density_profile", &self.density_profile)?;
            }
        }
        // Named only when given, so that independent dispersions keep their hash.
        if let Some(c) = &self.correlation {
            st.serialize_field("correlation", &c.pairs)?;
        }
        st.end()
    }
}

/// Which time histories to keep.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TrajectorySpec {
    /// Every k-th case (by case_id), 0 = none.
    pub every: u64,
    /// The best survivable case of each vehicle (re-flown after the campaign).
    pub best: bool,
    /// Minimum spacing of the kept samples, s.
    pub interval_s: f64,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OutputSpec {
    /// Cases per batch: the unit of parallel work, of checkpointing, and of a Parquet part file.
    pub batch_size: u64,
    pub trajectories: Option<TrajectorySpec>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            batch_size: 4096,
            trajectories: None,
        }
    }
}

/// The nominal entry interface and attitude. Angles stay in the degrees the user gave (rows
/// report them as given; the expansion reduces and converts what is flown).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NominalEntry {
    pub altitude_m: f64,
    pub velocity_m_s: f64,
    pub heading_deg: f64,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub bank_deg: f64,
}

impl Default for NominalEntry {
    /// The kernel's entry interface ([`EntryInterface::default`]), flown without bank.
    fn default() -> Self {
        let ei = EntryInterface::default();
        Self {
            altitude_m: ei.altitude_m,
            velocity_m_s: ei.velocity_m_s,
            heading_deg: ei.heading_rad.to_degrees(),
            latitude_deg: ei.latitude_rad.to_degrees(),
            longitude_deg: ei.longitude_rad.to_degrees(),
            bank_deg: 0.0,
        }
    }
}

/// Where guided cases are to land.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum TargetSpec {
    /// Along the great circle that leaves each design point's entry interface on its heading
    /// (before dispersions: a dispersed entry does not move the target), then across it to
    /// the right at its end. `None`: the downrange is `factors.target_downrange_km` (as the
    /// crossrange is `factors.target_crossrange_km` when that factor is given).
    AlongTrack {
        downrange_km: Option<f64>,
        crossrange_km: f64,
    },
    /// A fixed point.
    Geographic {
        latitude_deg: f64,
        longitude_deg: f64,
    },
}

/// The laws a campaign flies, in the order given: one, or several guiding laws compared on the
/// same cases (`law = ["predictor-corrector", "apollo"]`). Every law flies every design point
/// with the same dispersion draws; case ids are law-major (see [`crate::campaign::expand`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Laws {
    list: [GuidanceLaw; GuidanceLaw::ALL.len()],
    len: u8,
}

impl Default for Laws {
    fn default() -> Self {
        Self::one(GuidanceLaw::None)
    }
}

impl Laws {
    pub fn one(law: GuidanceLaw) -> Self {
        Self {
            list: [law; GuidanceLaw::ALL.len()],
            len: 1,
        }
    }

    /// `laws` in order; None when empty, with a repeat, or longer than the laws there are.
    pub fn from_slice(laws: &[GuidanceLaw]) -> Option<Self> {
        let mut out = Self::one(*laws.first()?);
        if laws.len() > out.list.len() {
            return None;
        }
        for (i, l) in laws.iter().enumerate() {
            if laws[..i].contains(l) {
                return None;
            }
            out.list[i] = *l;
        }
        out.len = laws.len() as u8;
        Some(out)
    }

    pub fn as_slice(&self) -> &[GuidanceLaw] {
        &self.list[..usize::from(self.len)]
    }

    /// The first (for one law: the law).
    pub fn first(&self) -> GuidanceLaw {
        self.list[0]
    }

    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl std::fmt::Display for Laws {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, l) in self.as_slice().iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{l}")?;
        }
        Ok(())
    }
}

impl serde::Serialize for Laws {
    /// One law as its name (so a one-law spec keeps the hash it had before lists), several
    /// as a list.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.as_slice() {
            [one] => one.serialize(s),
            all => all.serialize(s),
        }
    }
}

/// The `[guidance]` section: the law every case flies and its parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct GuidanceSpec {
    pub law: Laws,
    /// Present when `law` guides.
    pub target: Option<TargetSpec>,
    pub settings: GuidanceSettings,
    /// The truth model's bank actuator.
    pub limits: ActuatorLimits,
}

impl GuidanceSpec {
    pub(crate) fn is_default(&self) -> bool {
        *self == GuidanceSpec::default()
    }

    pub fn guided(&self) -> bool {
        self.law.first() != GuidanceLaw::None
    }
}

/// A validated campaign.
#[derive(Clone, Debug)]
pub struct CampaignSpec {
    pub name: String,
    pub description: String,
    pub seed: u64,
    /// Where it was read from and its exact text (stored in every output file).
    pub source_path: PathBuf,
    pub source_text: String,
    pub vehicles: Vec<Vehicle>,
    pub entry: NominalEntry,
    pub design: Design,
    /// Factors in the order of [`FactorName::ALL`]; alpha_deg and gamma_deg are always present.
    pub factors: Vec<(FactorName, Factor)>,
    pub dispersions: Dispersions,
    pub kernel: KernelSettings,
    pub guidance: GuidanceSpec,
    pub output: OutputSpec,
}
