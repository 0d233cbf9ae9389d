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

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDispersions {
    #[serde(default, deserialize_with = "table")]
    pub density_scale_pct: Option<RawDistribution>,
    pub density_profile: Option<RawProfile>,
    #[serde(default, deserialize_with = "table")]
    pub mass_pct: Option<RawDistribution>,
    #[serde(default, deserialize_with = "table")]
    pub cd_pct: Option<RawDistribution>,
    #[serde(default, deserialize_with = "table")]
    pub cl_pct: Option<RawDistribution>,
    #[serde(default, deserialize_with = "table")]
    pub gamma_deg: Option<RawDistribution>,
    #[serde(default, deserialize_with = "table")]
    pub velocity_m_s: Option<RawDistribution>,
    #[serde(default, deserialize_with = "table")]
    pub heading_deg: Option<RawDistribution>,
    #[serde(default, deserialize_with = "table")]
    pub parachute_cd_pct: Option<RawDistribution>,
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

/// `[guidance]`, of a campaign or of a mission's entry.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGuidance {
    pub law: Option<OneOrMany<String>>,
    #[serde(default, deserialize_with = "table")]
    pub target: Option<RawTarget>,
    pub cycle_s: Option<f64>,
    pub activation_g: Option<f64>,
    pub final_bank_deg: Option<f64>,
    pub end_speed_m_s: Option<f64>,
    pub predictor_step_s: Option<f64>,
    pub max_predictions: Option<i128>,
    pub deadband_high_deg: Option<f64>,
    pub deadband_low_deg: Option<f64>,
    pub estimator_gain: Option<f64>,
    pub g_limiter_fraction: Option<f64>,
    pub bank_rate_deg_s: Option<f64>,
    pub bank_accel_deg_s2: Option<f64>,
    pub min_bank_deg: Option<f64>,
    pub heat_rate_limit_w_cm2: Option<f64>,
    pub q_limit_pa: Option<f64>,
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
