//! Arrow schemas of the campaign tables. Column names carry their units and are a contract
//! with every reader (DuckDB queries, pandas notebooks, `reentry report`): renaming,
//! reordering or retyping a column is a breaking change and bumps [`SCHEMA_VERSION`].
//!
//! # `cases`: one row per case
//!
//! Strings are dictionary-encoded (`Dictionary<Int32, Utf8>`: VARCHAR in DuckDB, `category`
//! in pandas). All columns are non-null except where "nullable" is written; a nullable event
//! column is null when the event did not happen (never NaN).
//!
//! | # | column | type | unit | meaning |
//! |---|---|---|---|---|
//! | 1 | `case_id` | UInt64 | – | campaign-wide case number, unique |
//! | 2 | `vehicle` | Dictionary<Int32, Utf8> | – | vehicle name |
//! | 3 | `design_index` | UInt64 | – | design point within its vehicle (shared by all vehicles) |
//! | 4 | `alpha_deg` | Float64 | deg | design angle of attack |
//! | 5 | `gamma_deg` | Float64 | deg | design entry flight-path angle |
//! | 6 | `bank_deg` | Float64 | deg | design bank angle |
//! | 7 | `entry_altitude_m` | Float64 | m | entry-interface altitude as flown |
//! | 8 | `entry_velocity_m_s` | Float64 | m/s | entry velocity as flown |
//! | 9 | `entry_gamma_deg` | Float64 | deg | entry flight-path angle as flown (design + dispersion) |
//! | 10 | `entry_heading_deg` | Float64 | deg | entry heading as flown |
//! | 11 | `entry_latitude_deg` | Float64 | deg | entry-interface latitude |
//! | 12 | `entry_longitude_deg` | Float64 | deg | entry-interface longitude |
//! | 13 | `mass_kg` | Float64 | kg | vehicle mass as flown |
//! | 14 | `c_d` | Float64 | – | drag coefficient as flown |
//! | 15 | `c_l` | Float64 | – | lift coefficient as flown |
//! | 16 | `ballistic_coefficient_kg_m2` | Float64 | kg/m² | m / (C_D S) as flown |
//! | 17–24 | the scalar dispersions' columns | Float64 | in the name | each drawn dispersion, in the order of [`DISPERSIONS`] (`density_scale`, then `d_<key>`: 0 when not dispersed, a factor 1) |
//! | (25) | `density_perturbation` | FixedSizeList<Float32, 76> | – (ln ρ) | ln-density perturbation at altitude nodes 0, 2, …, 150 km; **present only when the campaign enables the density profile** |
//! | 25 | `status` | Dictionary<Int32, Utf8> | – | how the case ended: `landed`, `skip_out`, `time_limit`, `failed` |
//! | 26 | `message` | Utf8, nullable | – | why a case did not land (null when it did) |
//! | 27 | `g_max_entry` | Float64 | g0 | peak aerodynamic load before drogue deploy (the survivability criterion) |
//! | 28 | `g_max` | Float64 | g0 | peak load over the whole flight, parachute openings included |
//! | 29 | `survivable` | Boolean | – | landed with `g_max_entry` below the limit |
//! | 30 | `peak_heat_rate_w_cm2` | Float64 | W/cm² | peak stagnation heat rate, convective + radiative |
//! | 31 | `heat_load_j_cm2` | Float64 | J/cm² | ∫ q̇ dt over the whole flight, convective + radiative |
//! | 32 | `tps_fraction_pct` | Float64 | % | heat-shield mass fraction from the heat load |
//! | 33 | `g_max_entry_time_s` | Float64 | s | time of `g_max_entry` |
//! | 34 | `peak_heat_rate_time_s` | Float64 | s | time of `peak_heat_rate_w_cm2` |
//! | 35 | `drogue_time_s` | Float64, nullable | s | drogue deploy time |
//! | 36 | `drogue_altitude_m` | Float64, nullable | m | drogue deploy altitude |
//! | 37 | `main_time_s` | Float64, nullable | s | main parachute deploy time |
//! | 38 | `main_altitude_m` | Float64, nullable | m | main parachute deploy altitude |
//! | 39 | `splash_time_s` | Float64, nullable | s | splashdown time |
//! | 40 | `splash_latitude_deg` | Float64, nullable | deg | splashdown latitude |
//! | 41 | `splash_longitude_deg` | Float64, nullable | deg | splashdown longitude |
//! | 42 | `splash_speed_m_s` | Float64, nullable | m/s | speed at splashdown |
//! | 43 | `downrange_km` | Float64, nullable | km | great-circle distance entry interface → splashdown |
//! | 44 | `final_time_s` | Float64 | s | flight time at the end of the case |
//! | 45 | `steps` | UInt64 | – | accepted integrator steps |
//! | 46 | `rhs_evals` | UInt64 | – | right-hand-side evaluations |
//! | 47 | `peak_convective_w_cm2` | Float64 | W/cm² | peak convective heat rate (= `peak_heat_rate_w_cm2` without radiation) |
//! | 48 | `peak_radiative_w_cm2` | Float64 | W/cm² | peak radiative heat rate (0 without radiation) |
//! | 49 | `heat_load_convective_j_cm2` | Float64 | J/cm² | convective heat load |
//! | 50 | `heat_load_radiative_j_cm2` | Float64 | J/cm² | radiative heat load (0 without radiation) |
//! | 51 | `heating_extrapolated` | Boolean | – | ≥ 1 % of the heat load came from a correlation outside its fit range |
//! | 52 | `skip_apogee_km` | Float64, nullable | km | highest apogee of a skip (an altitude maximum after the first entry with the load below 0.05 g); null when the flight did not skip |
//! | 53 | `guidance_law` | Dictionary<Int32, Utf8> | – | bank guidance flown: `none` (the case's constant bank), `predictor-corrector`, `apollo` or `terminal-point` |
//! | 54 | `target_downrange_km` | Float64, nullable | km | design target along the entry track (null: unguided, or a point target) |
//! | 55 | `target_crossrange_km` | Float64, nullable | km | design target to the right of the track at its end |
//! | 56 | `target_latitude_deg` | Float64, nullable | deg | target latitude (null when unguided) |
//! | 57 | `target_longitude_deg` | Float64, nullable | deg | target longitude |
//! | 58 | `miss_km` | Float64, nullable | km | great-circle distance splashdown–target (null unless guided and landed) |
//! | 59 | `miss_downrange_km` | Float64, nullable | km | miss along the entry-point-to-target great circle, positive long |
//! | 60 | `miss_crossrange_km` | Float64, nullable | km | miss across it, positive to the right |
//! | 61 | `bank_reversals` | UInt32, nullable | – | bank reversals commanded by the lateral logic |
//! | 62 | `guidance_status` | Dictionary<Int32, Utf8>, nullable | – | how the law ended, judged at drogue deploy: `inactive`, `converged`, `saturated`, `no_solution`, `not_converged` (docs/guidance.md) |
//! | 63 | `guidance_predictions` | UInt64, nullable | – | predictor runs the law made (its cost) |
//! | 64 | `limited_load_s` | Float64, nullable | s | time the predictor-corrector's path limiter held its command for the load limit (0 for Apollo's law) |
//! | 65 | `limited_heat_rate_s` | Float64, nullable | s | the same for the heat-rate limit |
//! | 66 | `limited_dynamic_pressure_s` | Float64, nullable | s | the same for the dynamic-pressure limit |
//! | 67 | `q_max_pa` | Float64 | Pa | peak dynamic pressure ½ρV² over the whole flight (Earth-relative speed) |
//! | 68 | `q_max_time_s` | Float64 | s | time of `q_max_pa` |
//! | 69 | `mach_drogue` | Float64, nullable | – | Mach number at drogue deploy (null: no deploy) |
//! | 70 | `q_drogue_pa` | Float64, nullable | Pa | dynamic pressure at drogue deploy |
//! | 71 | `drogue_in_envelope` | Boolean, nullable | – | the drogue deployed within the Mach and dynamic-pressure envelope its vehicle states (null: no deploy, or no envelope stated) |
//!
//! Times are from the entry interface. Numbers are those of the case with the density
//! profile off; with it on, every column from `status` on moves one place to the right.
//!
//! # `trajectories`: one row per kept time-history sample
//!
//! | # | column | type | unit | meaning |
//! |---|---|---|---|---|
//! | 1 | `case_id` | UInt64 | – | case the sample belongs to (joins `cases.case_id`) |
//! | 2 | `vehicle` | Dictionary<Int32, Utf8> | – | vehicle name |
//! | 3 | `time_s` | Float64 | s | time from the entry interface |
//! | 4 | `phase` | Dictionary<Int32, Utf8> | – | flight phase: `entry`, `drogue`, `main` |
//! | 5 | `altitude_m` | Float64 | m | geometric altitude |
//! | 6 | `velocity_m_s` | Float64 | m/s | speed relative to the atmosphere |
//! | 7 | `gamma_deg` | Float64 | deg | flight-path angle |
//! | 8 | `heading_deg` | Float64 | deg | heading |
//! | 9 | `latitude_deg` | Float64 | deg | latitude |
//! | 10 | `longitude_deg` | Float64 | deg | longitude |
//! | 11 | `mach` | Float64 | – | Mach number |
//! | 12 | `load_factor_g` | Float64 | g0 | aerodynamic load factor |
//! | 13 | `heat_rate_w_cm2` | Float64 | W/cm² | stagnation heat rate, convective + radiative |
//! | 14 | `heat_load_j_cm2` | Float64 | J/cm² | heat load accumulated so far |
//! | 15 | `bank_deg` | Float64 | deg | bank angle flown (the actuator's) |
//! | 16 | `bank_command_deg` | Float64 | deg | bank angle commanded (= `bank_deg` without guidance) |
//! | 17 | `dynamic_pressure_pa` | Float64 | Pa | dynamic pressure ½ρV² |
//!
//! All `trajectories` columns are non-null. Samples are every `interval_s` of flight time
//! (0, Δ, 2Δ, …, from the integrator's dense output), plus the first of each phase (at the
//! canopy deploy events) and the last (splashdown, or where the flight ended).
//!
//! # Metadata
//!
//! Both tables carry the caller's key-value pairs (spec text, spec hash, tool version, …) in
//! the Parquet file's key-value metadata *and* in the Arrow schema metadata (the only place
//! pyarrow/pandas show), plus [`TABLE_KEY`] and [`SCHEMA_VERSION_KEY`] added by the writers.

use std::sync::Arc;

use arrow_schema::{DataType, Field, Schema};

use crate::campaign::dispersion::DISPERSIONS;
use crate::campaign::row::{CaseInputs, CaseRow, DENSITY_PROFILE_NODES};
use crate::guidance::{GuidanceLaw, GuidanceStatus};
use crate::kernel::{CaseResult, Phase, Status, TrajectorySample};

/// Metadata key naming the table of a part file: `cases` or `trajectories`.
pub const TABLE_KEY: &str = "reentry.table";
/// Metadata key holding [`SCHEMA_VERSION`].
pub const SCHEMA_VERSION_KEY: &str = "reentry.schema_version";
/// Version of the column contract described in this module.
pub const SCHEMA_VERSION: &str = "4";

/// Value of [`TABLE_KEY`] in `cases` parts.
pub const CASES_TABLE: &str = "cases";
/// Value of [`TABLE_KEY`] in `trajectories` parts.
pub const TRAJECTORIES_TABLE: &str = "trajectories";

/// Name of the optional density-profile column of `cases`.
pub(crate) const DENSITY_PERTURBATION: &str = "density_perturbation";

/// Key of `status` in the `cases.status` dictionary, whose values are [`Status::NAMES`].
pub const fn status_key(status: Status) -> i32 {
    status as i32
}

/// Key of `guidance_law` in its dictionary, whose values are [`GuidanceLaw::NAMES`].
pub const fn guidance_law_key(law: GuidanceLaw) -> i32 {
    law as i32
}

/// Key of `guidance_status` in its dictionary, whose values are [`GuidanceStatus::NAMES`].
pub const fn guidance_status_key(status: GuidanceStatus) -> i32 {
    status as i32
}

/// Key of `phase` in the `trajectories.phase` dictionary, whose values are [`Phase::NAMES`].
pub const fn phase_key(phase: Phase) -> i32 {
    phase as i32
}

/// Reads one Float64 input column of `cases` from a row's inputs.
pub type InputF64 = fn(&CaseInputs) -> f64;
/// Reads one Float64 result column of `cases` from a row's results.
pub type ResultF64 = fn(&CaseResult) -> f64;
/// Reads one nullable Float64 result column of `cases` from a row's results.
pub type ResultOptF64 = fn(&CaseResult) -> Option<f64>;
/// Reads one nullable Float64 column of `cases` from a whole row.
pub(crate) type RowOptF64 = fn(&CaseRow) -> Option<f64>;
/// Reads one Float64 column of `trajectories` from a sample.
pub(crate) type SampleF64 = fn(&TrajectorySample) -> f64;

/// `cases` input columns that are non-null Float64, in table order (after `design_index`),
/// each with the field it is read from; the scalar dispersions follow, from [`DISPERSIONS`].
/// The schema and the writer are both built from these tables, so a name cannot drift from
/// its value.
pub(crate) const CASES_INPUT_F64: [(&str, InputF64); 13] = [
    ("alpha_deg", |i| i.alpha_deg),
    ("gamma_deg", |i| i.gamma_deg),
    ("bank_deg", |i| i.bank_deg),
    ("entry_altitude_m", |i| i.entry_altitude_m),
    ("entry_velocity_m_s", |i| i.entry_velocity_m_s),
    ("entry_gamma_deg", |i| i.entry_gamma_deg),
    ("entry_heading_deg", |i| i.entry_heading_deg),
    ("entry_latitude_deg", |i| i.entry_latitude_deg),
    ("entry_longitude_deg", |i| i.entry_longitude_deg),
    ("mass_kg", |i| i.mass_kg),
    ("c_d", |i| i.c_d),
    ("c_l", |i| i.c_l),
    ("ballistic_coefficient_kg_m2", |i| {
        i.ballistic_coefficient_kg_m2
    }),
];

/// `cases` Float64 result columns between `message` and `survivable`.
pub(crate) const CASES_LOAD_F64: [(&str, ResultF64); 2] =
    [("g_max_entry", |r| r.g_max_entry), ("g_max", |r| r.g_max)];

/// `cases` Float64 result columns between `survivable` and the event columns.
pub(crate) const CASES_PEAK_F64: [(&str, ResultF64); 5] = [
    ("peak_heat_rate_w_cm2", |r| r.peak_heat_rate_w_cm2),
    ("heat_load_j_cm2", |r| r.heat_load_j_cm2),
    ("tps_fraction_pct", |r| r.tps_fraction_pct),
    ("g_max_entry_time_s", |r| r.g_max_entry_time_s),
    ("peak_heat_rate_time_s", |r| r.peak_heat_rate_time_s),
];

/// `cases` Float64 heating columns after `rhs_evals` (schema version 2).
pub(crate) const CASES_HEATING_F64: [(&str, ResultF64); 4] = [
    ("peak_convective_w_cm2", |r| r.peak_convective_w_cm2),
    ("peak_radiative_w_cm2", |r| r.peak_radiative_w_cm2),
    ("heat_load_convective_j_cm2", |r| {
        r.heat_load_convective_j_cm2
    }),
    ("heat_load_radiative_j_cm2", |r| r.heat_load_radiative_j_cm2),
];

/// `cases` nullable Float64 event columns (null: the event did not happen).
pub(crate) const CASES_EVENT_F64: [(&str, ResultOptF64); 9] = [
    ("drogue_time_s", |r| r.drogue_time_s),
    ("drogue_altitude_m", |r| r.drogue_altitude_m),
    ("main_time_s", |r| r.main_time_s),
    ("main_altitude_m", |r| r.main_altitude_m),
    ("splash_time_s", |r| r.splash_time_s),
    ("splash_latitude_deg", |r| r.splash_latitude_deg),
    ("splash_longitude_deg", |r| r.splash_longitude_deg),
    ("splash_speed_m_s", |r| r.splash_speed_m_s),
    ("downrange_km", |r| r.downrange_km),
];

/// `cases` nullable Float64 target columns after `guidance_law` (schema version 3).
pub(crate) const CASES_TARGET_F64: [(&str, RowOptF64); 4] = [
    ("target_downrange_km", |r| r.input.target_downrange_km),
    ("target_crossrange_km", |r| r.input.target_crossrange_km),
    ("target_latitude_deg", |r| {
        r.guidance.map(|g| g.target_latitude_deg)
    }),
    ("target_longitude_deg", |r| {
        r.guidance.map(|g| g.target_longitude_deg)
    }),
];

/// `cases` nullable Float64 miss columns after the target's.
pub(crate) const CASES_MISS_F64: [(&str, RowOptF64); 3] = [
    ("miss_km", |r| r.guidance.and_then(|g| g.miss_km)),
    ("miss_downrange_km", |r| {
        r.guidance.and_then(|g| g.miss_downrange_km)
    }),
    ("miss_crossrange_km", |r| {
        r.guidance.and_then(|g| g.miss_crossrange_km)
    }),
];

/// `cases` Float64 dynamic-pressure columns after the limiter's (schema version 4).
pub(crate) const CASES_DYNAMIC_F64: [(&str, ResultF64); 2] = [
    ("q_max_pa", |r| r.q_max_pa),
    ("q_max_time_s", |r| r.q_max_time_s),
];

/// `cases` nullable Float64 drogue-deploy columns, before `drogue_in_envelope` (schema version
/// 4).
pub(crate) const CASES_DEPLOY_F64: [(&str, ResultOptF64); 2] = [
    ("mach_drogue", |r| r.mach_drogue),
    ("q_drogue_pa", |r| r.q_drogue_pa),
];

/// `cases` nullable Float64 columns of the path limiter, after `guidance_predictions`.
pub(crate) const CASES_LIMITED_F64: [(&str, RowOptF64); 3] = [
    ("limited_load_s", |r| r.guidance.map(|g| g.limited_load_s)),
    ("limited_heat_rate_s", |r| {
        r.guidance.map(|g| g.limited_heat_rate_s)
    }),
    ("limited_dynamic_pressure_s", |r| {
        r.guidance.map(|g| g.limited_dynamic_pressure_s)
    }),
];

/// `trajectories` Float64 columns after `phase`, in table order.
pub(crate) const TRAJECTORY_F64: [(&str, SampleF64); 13] = [
    ("altitude_m", |s| s.altitude_m),
    ("velocity_m_s", |s| s.velocity_m_s),
    ("gamma_deg", |s| s.gamma_deg),
    ("heading_deg", |s| s.heading_deg),
    ("latitude_deg", |s| s.latitude_deg),
    ("longitude_deg", |s| s.longitude_deg),
    ("mach", |s| s.mach),
    ("load_factor_g", |s| s.load_factor_g),
    ("heat_rate_w_cm2", |s| s.heat_rate_w_cm2),
    ("heat_load_j_cm2", |s| s.heat_load_j_cm2),
    ("bank_deg", |s| s.bank_deg),
    ("bank_command_deg", |s| s.bank_command_deg),
    ("dynamic_pressure_pa", |s| s.dynamic_pressure_pa),
];

/// Columns written with Parquet dictionary encoding: the strings, plus the design factors,
/// which take a handful of distinct values per campaign. Every other column is plain-encoded
/// (a dictionary over continuous values only costs space and time).
pub const DICTIONARY_ENCODED_COLUMNS: [&str; 10] = [
    "vehicle",
    "status",
    "message",
    "phase",
    "guidance_law",
    "guidance_status",
    "design_index",
    "alpha_deg",
    "gamma_deg",
    "bank_deg",
];

/// `Dictionary<Int32, Utf8>`: the type of every string column with few distinct values.
pub fn dictionary_utf8() -> DataType {
    DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
}

/// `FixedSizeList<Float32 (non-null), 76>`: the type of `density_perturbation`.
pub(crate) fn density_perturbation_type() -> DataType {
    DataType::FixedSizeList(
        Arc::new(Field::new_list_field(DataType::Float32, false)),
        DENSITY_PROFILE_NODES as i32,
    )
}

/// Schema of the `cases` table (no metadata). `density_profile` adds the
/// `density_perturbation` column after the inputs.
pub fn cases_schema(density_profile: bool) -> Schema {
    let mut fields = Vec::with_capacity(48);
    fields.push(Field::new("case_id", DataType::UInt64, false));
    fields.push(Field::new("vehicle", dictionary_utf8(), false));
    fields.push(Field::new("design_index", DataType::UInt64, false));
    for name in CASES_INPUT_F64
        .iter()
        .map(|c| c.0)
        .chain(DISPERSIONS.iter().map(|d| d.column))
    {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    if density_profile {
        fields.push(Field::new(
            DENSITY_PERTURBATION,
            density_perturbation_type(),
            false,
        ));
    }
    fields.push(Field::new("status", dictionary_utf8(), false));
    fields.push(Field::new("message", DataType::Utf8, true));
    for (name, _) in CASES_LOAD_F64 {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    fields.push(Field::new("survivable", DataType::Boolean, false));
    for (name, _) in CASES_PEAK_F64 {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    for (name, _) in CASES_EVENT_F64 {
        fields.push(Field::new(name, DataType::Float64, true));
    }
    fields.push(Field::new("final_time_s", DataType::Float64, false));
    fields.push(Field::new("steps", DataType::UInt64, false));
    fields.push(Field::new("rhs_evals", DataType::UInt64, false));
    for (name, _) in CASES_HEATING_F64 {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    fields.push(Field::new("heating_extrapolated", DataType::Boolean, false));
    fields.push(Field::new("skip_apogee_km", DataType::Float64, true));
    fields.push(Field::new("guidance_law", dictionary_utf8(), false));
    for (name, _) in CASES_TARGET_F64.iter().chain(&CASES_MISS_F64) {
        fields.push(Field::new(*name, DataType::Float64, true));
    }
    fields.push(Field::new("bank_reversals", DataType::UInt32, true));
    fields.push(Field::new("guidance_status", dictionary_utf8(), true));
    fields.push(Field::new("guidance_predictions", DataType::UInt64, true));
    for (name, _) in CASES_LIMITED_F64 {
        fields.push(Field::new(name, DataType::Float64, true));
    }
    for (name, _) in CASES_DYNAMIC_F64 {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    for (name, _) in CASES_DEPLOY_F64 {
        fields.push(Field::new(name, DataType::Float64, true));
    }
    fields.push(Field::new("drogue_in_envelope", DataType::Boolean, true));
    Schema::new(fields)
}

/// Schema of the `trajectories` table (no metadata).
pub fn trajectories_schema() -> Schema {
    let mut fields = Vec::with_capacity(4 + TRAJECTORY_F64.len());
    fields.push(Field::new("case_id", DataType::UInt64, false));
    fields.push(Field::new("vehicle", dictionary_utf8(), false));
    fields.push(Field::new("time_s", DataType::Float64, false));
    fields.push(Field::new("phase", dictionary_utf8(), false));
    for (name, _) in TRAJECTORY_F64 {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    Schema::new(fields)
}

/// Column names of `schema`, in order.
pub fn column_names(schema: &Schema) -> Vec<&str> {
    schema.fields().iter().map(|f| f.name().as_str()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dictionary_keys_index_the_names() {
        for status in Status::ALL {
            assert_eq!(Status::NAMES[status_key(status) as usize], status.as_str());
        }
        for phase in Phase::ALL {
            assert_eq!(Phase::NAMES[phase_key(phase) as usize], phase.as_str());
        }
        for law in GuidanceLaw::ALL {
            assert_eq!(
                GuidanceLaw::NAMES[guidance_law_key(law) as usize],
                law.as_str()
            );
        }
        for s in GuidanceStatus::ALL {
            assert_eq!(
                GuidanceStatus::NAMES[guidance_status_key(s) as usize],
                s.as_str()
            );
        }
    }

    #[test]
    fn dictionary_encoded_columns_exist() {
        let cases = cases_schema(true);
        let trajectories = trajectories_schema();
        for name in DICTIONARY_ENCODED_COLUMNS {
            assert!(
                cases.field_with_name(name).is_ok() || trajectories.field_with_name(name).is_ok(),
                "{name}"
            );
        }
    }
}
