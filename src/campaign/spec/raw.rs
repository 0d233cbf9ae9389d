//! The campaign spec's shape: what may be written where, and of which type, as serde structs
//! (the first stage of [`parse_spec`](super::parse_spec); the domain rules follow in
//! `parse.rs`).
//!
//! Every key is optional here, so that a missing one is reported by the validation pass with
//! what it is for. Fixed tables refuse unknown keys (`deny_unknown_fields`); the tables whose
//! keys depend on a value in them (a factor's or dispersion's `distribution`, a target's
//! kind) are flat structs whose keys the validation pass checks against that value. Integers
//! are read as `i128` so that a negative or oversized one is reported as such, not as a type
//! error. Tagged or untagged serde enums are not used: they buffer the value, which loses the
//! spans of the keys inside it and gives "did not match any variant" instead of the key.

use std::fmt;

use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer};

use super::document::{table, tables, OneOrMany};
use super::vehicle::VehicleDef;
use crate::campaign::dispersion::{COUNT, DISPERSIONS};
use crate::guidance::options::SETTINGS;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCampaign {
    pub name: Option<String>,
    pub description: Option<String>,
    pub seed: Option<i128>,
    pub vehicles: Option<Vec<String>>,
    #[serde(default, deserialize_with = "tables")]
    pub vehicle: Option<Vec<VehicleDef>>,
    #[serde(default, deserialize_with = "table")]
    pub entry: Option<RawEntry>,
    #[serde(default, deserialize_with = "table")]
    pub design: Option<RawDesign>,
    #[serde(default, deserialize_with = "table")]
    pub factors: Option<RawFactors>,
    #[serde(default, deserialize_with = "table")]
    pub dispersions: Option<RawDispersions>,
    #[serde(default, deserialize_with = "table")]
    pub integrator: Option<RawIntegrator>,
    #[serde(default, deserialize_with = "table")]
    pub limits: Option<RawLimits>,
    #[serde(default, deserialize_with = "table")]
    pub physics: Option<RawPhysics>,
    #[serde(default, deserialize_with = "table")]
    pub guidance: Option<RawGuidance>,
    #[serde(default, deserialize_with = "table")]
    pub output: Option<RawOutput>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEntry {
    pub altitude_km: Option<f64>,
    pub velocity_m_s: Option<f64>,
    pub heading_deg: Option<f64>,
    pub latitude_deg: Option<f64>,
    pub longitude_deg: Option<f64>,
    pub bank_deg: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDesign {
    pub kind: Option<String>,
    pub samples: Option<i128>,
}

/// `[factors]`, in [`FactorName::ALL`](super::FactorName::ALL) order.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFactors {
    pub alpha_deg: Option<RawFactor>,
    pub gamma_deg: Option<RawFactor>,
    pub bank_deg: Option<RawFactor>,
    pub velocity_m_s: Option<RawFactor>,
    pub altitude_km: Option<RawFactor>,
    pub heading_deg: Option<RawFactor>,
    pub latitude_deg: Option<RawFactor>,
    pub longitude_deg: Option<RawFactor>,
    pub mass_kg: Option<RawFactor>,
    pub target_downrange_km: Option<RawFactor>,
    pub target_crossrange_km: Option<RawFactor>,
}

/// The words for a factor's forms, in messages.
pub(crate) const FACTOR_FORMS: &str = "a number (fixed), a list of numbers, a grid range { start, \
                                stop, count } or a distribution { distribution = \"...\", ... }";

/// One factor: a fixed value, a list of values, or a table (a grid range or a distribution).
#[derive(Debug)]
pub(crate) enum RawFactor {
    Fixed(f64),
    List(Vec<f64>),
    Table(RawDistribution),
}

impl<'de> Deserialize<'de> for RawFactor {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawFactor;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(FACTOR_FORMS)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawFactor, E> {
                Ok(RawFactor::Fixed(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawFactor, E> {
                Ok(RawFactor::Fixed(v as f64))
            }
            fn visit_i128<E: de::Error>(self, v: i128) -> Result<RawFactor, E> {
                Ok(RawFactor::Fixed(v as f64))
            }
            fn visit_u128<E: de::Error>(self, v: u128) -> Result<RawFactor, E> {
                Ok(RawFactor::Fixed(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawFactor, E> {
                Ok(RawFactor::Fixed(v))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawFactor, A::Error> {
                let mut values = Vec::new();
                while let Some(v) = seq.next_element()? {
                    values.push(v);
                }
                Ok(RawFactor::List(values))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<RawFactor, A::Error> {
                RawDistribution::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(RawFactor::Table)
            }
        }
        d.deserialize_any(V)
    }
}

/// A distribution table, or (in `[factors]`) a grid range: every key either may have; the
/// validation pass refuses those that do not belong to the table's kind.
#[derive(Debug, Default, Deserialize)]
pub(crate) struct RawDistribution {
    pub distribution: Option<String>,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub start: Option<f64>,
    pub stop: Option<f64>,
    pub count: Option<i128>,
}

/// `[dispersions]`: the density profile and the scalar dispersions of
/// [`DISPERSIONS`](crate::campaign::dispersion::DISPERSIONS), each a distribution table. Read
/// as a derived struct with `deny_unknown_fields` would read it (the same keys, in the same
/// order, the same messages), from the one table of dispersions.
#[derive(Debug, Default)]
pub(crate) struct RawDispersions {
    pub density_profile: Option<RawProfile>,
    pub scalars: [Option<RawDistribution>; COUNT],
    /// `correlation = [["cd_pct", "cl_pct", 0.8], …]`.
    pub correlation: Option<Vec<(String, String, f64)>>,
}

/// The keys of `[dispersions]`: the density scale, the profile, the other scalars (the order
/// of the struct this replaced, which messages list), then the correlations.
static DISPERSION_KEYS: [&str; COUNT + 2] = {
    let mut keys = [""; COUNT + 2];
    keys[0] = DISPERSIONS[0].key;
    keys[1] = "density_profile";
    let mut i = 1;
    while i < COUNT {
        keys[i + 1] = DISPERSIONS[i].key;
        i += 1;
    }
    keys[COUNT + 1] = "correlation";
    keys
};

/// A key of `[dispersions]`: the profile, or the position of a scalar.
enum DispersionKey {
    Profile,
    Correlation,
    Scalar(usize),
}

impl<'de> Deserialize<'de> for DispersionKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = DispersionKey;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("field identifier")
            }
            fn visit_str<E: de::Error>(self, key: &str) -> Result<DispersionKey, E> {
                if key == "density_profile" {
                    return Ok(DispersionKey::Profile);
                }
                if key == "correlation" {
                    return Ok(DispersionKey::Correlation);
                }
                match DISPERSIONS.iter().position(|d| d.key == key) {
                    Some(i) => Ok(DispersionKey::Scalar(i)),
                    None => Err(de::Error::unknown_field(key, &DISPERSION_KEYS)),
                }
            }
        }
        d.deserialize_identifier(V)
    }
}

/// A value that must be a table, never an array, as `deserialize_with = "table"` reads a
/// field: for the hand-written visitors of `[dispersions]` and `[guidance]`.
struct Table<T>(Option<T>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Table<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        table(d).map(Table)
    }
}

impl<'de> Deserialize<'de> for RawDispersions {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawDispersions;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("struct RawDispersions")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawDispersions, A::Error> {
                let mut r = RawDispersions::default();
                while let Some(key) = map.next_key::<DispersionKey>()? {
                    let name = match key {
                        DispersionKey::Profile => "density_profile",
                        DispersionKey::Correlation => "correlation",
                        DispersionKey::Scalar(i) => DISPERSIONS[i].key,
                    };
                    let duplicate = match key {
                        DispersionKey::Profile => r.density_profile.is_some(),
                        DispersionKey::Correlation => r.correlation.is_some(),
                        DispersionKey::Scalar(i) => r.scalars[i].is_some(),
                    };
                    if duplicate {
                        return Err(de::Error::duplicate_field(name));
                    }
                    match key {
                        DispersionKey::Profile => r.density_profile = Some(map.next_value()?),
                        DispersionKey::Correlation => r.correlation = Some(map.next_value()?),
                        DispersionKey::Scalar(i) => r.scalars[i] = map.next_value::<Table<_>>()?.0,
                    }
                }
                Ok(r)
            }
        }
        d.deserialize_struct("RawDispersions", &DISPERSION_KEYS, V)
    }
}

/// The words for `density_profile`'s forms, in messages.
pub(crate) const PROFILE_FORMS: &str =
    "true (the default profile), false, or a table { sigma_pct = \
                                 [[km, %], ...], correlation_km = ... }";

/// `density_profile`: `true`, `false` or a table.
#[derive(Debug)]
pub(crate) enum RawProfile {
    Flag(bool),
    Table(RawProfileTable),
}

impl<'de> Deserialize<'de> for RawProfile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawProfile;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(PROFILE_FORMS)
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<RawProfile, E> {
                Ok(RawProfile::Flag(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<RawProfile, A::Error> {
                RawProfileTable::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(RawProfile::Table)
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawProfileTable {
    pub sigma_pct: Option<Vec<Vec<f64>>>,
    pub correlation_km: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawIntegrator {
    pub method: Option<String>,
    pub rtol: Option<f64>,
    pub dt_s: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLimits {
    pub g_limit: Option<f64>,
    pub max_time_s: Option<f64>,
    pub skip_out_altitude_km: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPhysics {
    pub rotating_earth: Option<bool>,
    pub heating_k: Option<f64>,
    pub descent: Option<String>,
    #[serde(default, deserialize_with = "table")]
    pub heating: Option<RawHeating>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawHeating {
    pub convective: Option<String>,
    pub radiative: Option<String>,
}

/// `[guidance]`, of a campaign or of a mission's entry: the law, the target, and the settings
/// of [`SETTINGS`] by their position there. Read as a derived struct with
/// `deny_unknown_fields` would read it (the same keys in the same order, the same messages).
#[derive(Debug, Default)]
pub struct RawGuidance {
    pub law: Option<OneOrMany<String>>,
    pub target: Option<RawTarget>,
    /// A number setting as given (None for an integer one).
    pub numbers: [Option<f64>; SETTINGS.len()],
    /// A whole-number setting as given, read as i128 so that a negative or oversized one is
    /// reported as such.
    pub integers: [Option<i128>; SETTINGS.len()],
}

impl RawGuidance {
    /// Whether the setting with spec key `key` is given.
    pub fn given(&self, key: &str) -> bool {
        SETTINGS
            .iter()
            .position(|s| s.key == key)
            .is_some_and(|i| self.numbers[i].is_some() || self.integers[i].is_some())
    }
}

/// The keys of `[guidance]`: the law, the target, then the settings.
static GUIDANCE_KEYS: [&str; SETTINGS.len() + 2] = {
    let mut keys = [""; SETTINGS.len() + 2];
    keys[0] = "law";
    keys[1] = "target";
    let mut i = 0;
    while i < SETTINGS.len() {
        keys[i + 2] = SETTINGS[i].key;
        i += 1;
    }
    keys
};

/// A key of `[guidance]`: its position in [`GUIDANCE_KEYS`].
struct GuidanceKey(usize);

impl<'de> Deserialize<'de> for GuidanceKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = GuidanceKey;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("field identifier")
            }
            fn visit_str<E: de::Error>(self, key: &str) -> Result<GuidanceKey, E> {
                match GUIDANCE_KEYS.iter().position(|k| *k == key) {
                    Some(i) => Ok(GuidanceKey(i)),
                    None => Err(de::Error::unknown_field(key, &GUIDANCE_KEYS)),
                }
            }
        }
        d.deserialize_identifier(V)
    }
}

impl<'de> Deserialize<'de> for RawGuidance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawGuidance;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("struct RawGuidance")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawGuidance, A::Error> {
                let mut r = RawGuidance::default();
                let mut seen = [false; SETTINGS.len() + 2];
                while let Some(GuidanceKey(i)) = map.next_key()? {
                    if std::mem::replace(&mut seen[i], true) {
                        return Err(de::Error::duplicate_field(GUIDANCE_KEYS[i]));
                    }
                    match i {
                        0 => r.law = map.next_value()?,
                        1 => r.target = map.next_value::<Table<_>>()?.0,
                        _ if SETTINGS[i - 2].integer => r.integers[i - 2] = map.next_value()?,
                        _ => r.numbers[i - 2] = map.next_value()?,
                    }
                }
                Ok(r)
            }
        }
        d.deserialize_struct("RawGuidance", &GUIDANCE_KEYS, V)
    }
}

/// A target along the entry track or a point: the validation pass checks which.
#[derive(Debug, Default, Deserialize)]
pub struct RawTarget {
    pub downrange_km: Option<f64>,
    pub crossrange_km: Option<f64>,
    pub latitude_deg: Option<f64>,
    pub longitude_deg: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOutput {
    pub batch_size: Option<i128>,
    #[serde(default, deserialize_with = "table")]
    pub trajectories: Option<RawTrajectories>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTrajectories {
    pub every: Option<i128>,
    pub best: Option<bool>,
    pub interval_s: Option<f64>,
}
