//! The output layer: `cases` and `trajectories` part files written, read back and checked
//! column by column; the atomic-write protocol; and (ignored, run on demand) the fixture for
//! the Python interop checker `tests/python/check_cases.py`.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type, Int32Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::{DataType, Schema};
use parquet::arrow::parquet_to_arrow_schema;
use parquet::file::metadata::ParquetMetaDataReader;
use serde_json::{json, Value};

use reentry::campaign::row::{CaseInputs, CaseRow, DENSITY_PROFILE_NODES};
use reentry::kernel::{CaseResult, Phase, Status, TrajectorySample};
use reentry::store::parquet::{
    cases_batch, read_parquet, read_part_footer, write_cases_part, write_trajectories_part,
    CasesWriterOptions, MAX_ROW_GROUP_ROWS,
};
use reentry::store::schema::{
    cases_schema, column_names, dictionary_utf8, trajectories_schema, InputF64, ResultF64,
    ResultOptF64, CASES_TABLE, SCHEMA_VERSION, SCHEMA_VERSION_KEY, TABLE_KEY, TRAJECTORIES_TABLE,
};

// ---------------------------------------------------------------------------------------
// Fixtures

/// A fresh, empty directory under cargo's per-target scratch dir.
fn scratch_dir(name: &str) -> PathBuf {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "output-{name}-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn vehicle_names() -> Vec<String> {
    vec!["Apollo CM".to_owned(), "Orion-like".to_owned()]
}

/// Inputs with every field distinct, derived from `case_id` and `k`.
fn inputs(case_id: u64, vehicle_index: u16, k: f64) -> CaseInputs {
    let mut density_perturbation = [0.0f32; DENSITY_PROFILE_NODES];
    for (i, x) in density_perturbation.iter_mut().enumerate() {
        *x = (0.01 * k) as f32 * (i as f32 * 0.37).sin();
    }
    CaseInputs {
        case_id,
        vehicle_index,
        design_index: case_id % 7,
        alpha_deg: 150.0 + k,
        gamma_deg: -6.0 - 0.1 * k,
        bank_deg: 45.0 * k,
        entry_altitude_m: 121_920.0 + k,
        entry_velocity_m_s: 11_032.0 + 0.5 * k,
        entry_gamma_deg: -6.02 - 0.1 * k,
        entry_heading_deg: 60.0 + k / 3.0,
        entry_latitude_deg: -10.0 + k / 7.0,
        entry_longitude_deg: 170.0 - k / 9.0,
        mass_kg: 5_500.0 + 0.1 * k,
        c_d: 1.3 + 1e-3 * k,
        c_l: 0.35 - 1e-4 * k,
        ballistic_coefficient_kg_m2: 350.0 + k / 11.0,
        dispersions: [
            1.0 + 1e-3 * k,
            0.1 * k,
            -0.2 * k,
            0.3 * k,
            0.01 * k,
            0.5 * k,
            -0.05 * k,
            0.7 * k,
        ],
        density_perturbation,
        guidance_law: Default::default(),
        target_downrange_km: None,
        target_crossrange_km: None,
    }
}

fn landed(k: f64, g_max_entry: f64) -> CaseResult {
    CaseResult {
        status: Status::Landed,
        message: None,
        g_max_entry,
        g_max: g_max_entry + 0.5,
        survivable: g_max_entry < 9.0,
        peak_heat_rate_w_cm2: 400.0 + k,
        heat_load_j_cm2: 30_000.0 + 1.0 / (1.0 + k),
        tps_fraction_pct: 12.0 + k / 13.0,
        g_max_entry_time_s: 80.0 + k,
        peak_heat_rate_time_s: 70.0 + k,
        drogue_time_s: Some(400.0 + k),
        drogue_altitude_m: Some(7_300.0 + k),
        main_time_s: Some(450.0 + k),
        main_altitude_m: Some(3_000.0 + k),
        splash_time_s: Some(700.0 + k),
        splash_latitude_deg: Some(-5.0 + k / 17.0),
        splash_longitude_deg: Some(-179.5 + k / 19.0),
        splash_speed_m_s: Some(8.5 + k / 100.0),
        downrange_km: Some(2_500.0 + k),
        final_time_s: 700.0 + k,
        steps: 1_000 + k as u64,
        rhs_evals: 7_000 + 7 * k as u64,
        peak_convective_w_cm2: 300.0 + k,
        peak_radiative_w_cm2: 150.0 + k / 3.0,
        heat_load_convective_j_cm2: 20_000.0 + k,
        heat_load_radiative_j_cm2: 10_000.0 + 1.0 / (1.0 + k),
        heating_extrapolated: k > 2.0,
        skip_apogee_km: None,
        q_max_pa: 40_000.0 + k,
        q_max_time_s: 75.0 + k,
        mach_drogue: Some(0.7 + k / 100.0),
        q_drogue_pa: Some(5_000.0 + k),
        drogue_in_envelope: (k > 1.5).then_some(k < 2.5),
    }
}

/// Skip-out: no parachutes, no splash; a message. Failed: the same plus the failure text.
fn not_landed(status: Status, k: f64, message: &str) -> CaseResult {
    CaseResult {
        status,
        message: Some(message.to_owned().into()),
        survivable: false,
        drogue_time_s: None,
        drogue_altitude_m: None,
        main_time_s: None,
        main_altitude_m: None,
        splash_time_s: None,
        splash_latitude_deg: None,
        splash_longitude_deg: None,
        splash_speed_m_s: None,
        downrange_km: None,
        mach_drogue: None,
        q_drogue_pa: None,
        drogue_in_envelope: None,
        ..landed(k, 3.0 + k)
    }
}

/// Four hand-made rows: landed survivable, landed over the limit, skip-out, failed (the
/// last with only the drogue event). Case ids straddle i64::MAX.
fn sample_rows() -> Vec<CaseRow> {
    let mut failed = not_landed(
        Status::Failed,
        4.0,
        "step-size underflow at t = 123.4 s — \"h\" < 1e-12",
    );
    failed.drogue_time_s = Some(401.5);
    failed.drogue_altitude_m = Some(7_100.25);
    failed.mach_drogue = Some(0.75);
    failed.drogue_in_envelope = Some(false);
    failed.q_drogue_pa = Some(4_321.5);
    failed.g_max_entry = f64::MAX;
    failed.final_time_s = 123.4;
    vec![
        CaseRow {
            input: inputs(3, 0, 1.0),
            result: landed(1.0, 6.5),
            guidance: None,
        },
        CaseRow {
            input: inputs(1, 1, 2.0),
            result: landed(2.0, 11.25),
            guidance: None,
        },
        CaseRow {
            input: inputs(1 << 63, 0, 3.0),
            result: not_landed(Status::SkipOut, 3.0, "skipped out at h = 150 km"),
            guidance: None,
        },
        CaseRow {
            input: inputs((1 << 63) + 9, 1, 4.0),
            result: failed,
            guidance: None,
        },
    ]
}

fn user_metadata() -> Vec<(String, String)> {
    vec![
        (
            "spec".to_owned(),
            "[campaign]\nname = \"test\"\n# ünïcode\n".to_owned(),
        ),
        ("spec_hash".to_owned(), "0123abcd".to_owned()),
        ("tool_version".to_owned(), "reentry 0.1.0".to_owned()),
    ]
}

fn opts(density_profile: bool) -> CasesWriterOptions {
    CasesWriterOptions {
        density_profile,
        metadata: user_metadata(),
    }
}

fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

fn one_batch(path: &Path) -> RecordBatch {
    let batches = read_parquet(path).unwrap();
    assert_eq!(batches.len(), 1, "one batch expected");
    batches.into_iter().next().unwrap()
}

// ---------------------------------------------------------------------------------------
// Column checks

fn col<'a>(batch: &'a RecordBatch, name: &str) -> &'a dyn Array {
    batch
        .column_by_name(name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .as_ref()
}

fn u64s(batch: &RecordBatch, name: &str) -> Vec<u64> {
    let a = col(batch, name).as_primitive::<UInt64Type>();
    assert_eq!(a.null_count(), 0, "{name}");
    a.values().to_vec()
}

fn f64s(batch: &RecordBatch, name: &str) -> Vec<f64> {
    let a = col(batch, name).as_primitive::<Float64Type>();
    assert_eq!(a.null_count(), 0, "{name}");
    a.values().to_vec()
}

fn opt_f64s(batch: &RecordBatch, name: &str) -> Vec<Option<f64>> {
    col(batch, name)
        .as_primitive::<Float64Type>()
        .iter()
        .collect()
}

fn dict_strings(batch: &RecordBatch, name: &str) -> Vec<String> {
    let a = col(batch, name).as_dictionary::<Int32Type>();
    assert_eq!(a.null_count(), 0, "{name}");
    let values = a.values().as_string::<i32>();
    a.keys()
        .values()
        .iter()
        .map(|&k| values.value(k as usize).to_owned())
        .collect()
}

/// Every column of `batch` against `rows`, bit for bit.
fn check_cases_columns(batch: &RecordBatch, rows: &[CaseRow], names: &[String], profile: bool) {
    assert_eq!(batch.num_rows(), rows.len());
    let inp = |f: fn(&CaseInputs) -> f64| rows.iter().map(|r| f(&r.input)).collect::<Vec<_>>();
    let res = |f: fn(&CaseResult) -> f64| rows.iter().map(|r| f(&r.result)).collect::<Vec<_>>();
    let opt =
        |f: fn(&CaseResult) -> Option<f64>| rows.iter().map(|r| f(&r.result)).collect::<Vec<_>>();

    let ids: Vec<u64> = rows.iter().map(|r| r.input.case_id).collect();
    assert_eq!(u64s(batch, "case_id"), ids);
    let vehicles: Vec<String> = rows
        .iter()
        .map(|r| names[r.input.vehicle_index as usize].clone())
        .collect();
    assert_eq!(dict_strings(batch, "vehicle"), vehicles);
    let design: Vec<u64> = rows.iter().map(|r| r.input.design_index).collect();
    assert_eq!(u64s(batch, "design_index"), design);

    let inputs: [(&str, InputF64); 21] = [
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
        ("density_scale", |i| i.dispersions[0]),
        ("d_mass_pct", |i| i.dispersions[1]),
        ("d_cd_pct", |i| i.dispersions[2]),
        ("d_cl_pct", |i| i.dispersions[3]),
        ("d_gamma_deg", |i| i.dispersions[4]),
        ("d_velocity_m_s", |i| i.dispersions[5]),
        ("d_heading_deg", |i| i.dispersions[6]),
        ("d_parachute_cd_pct", |i| i.dispersions[7]),
    ];
    for (name, f) in inputs {
        assert_eq!(bits(&f64s(batch, name)), bits(&inp(f)), "{name}");
    }

    if profile {
        let list = col(batch, "density_perturbation").as_fixed_size_list();
        assert_eq!(list.null_count(), 0);
        assert_eq!(list.value_length(), DENSITY_PROFILE_NODES as i32);
        let values = list.values().as_primitive::<Float32Type>();
        assert_eq!(values.null_count(), 0);
        let expected: Vec<u32> = rows
            .iter()
            .flat_map(|r| r.input.density_perturbation)
            .map(f32::to_bits)
            .collect();
        let got: Vec<u32> = values.values().iter().map(|x| x.to_bits()).collect();
        assert_eq!(got, expected);
    } else {
        assert!(batch.column_by_name("density_perturbation").is_none());
    }

    let statuses: Vec<String> = rows.iter().map(|r| r.result.status.to_string()).collect();
    assert_eq!(dict_strings(batch, "status"), statuses);
    let messages: Vec<Option<String>> = col(batch, "message")
        .as_string::<i32>()
        .iter()
        .map(|m| m.map(str::to_owned))
        .collect();
    let expected: Vec<Option<String>> = rows
        .iter()
        .map(|r| r.result.message.as_ref().map(|m| m.to_string()))
        .collect();
    assert_eq!(messages, expected);

    let survivable: Vec<bool> = col(batch, "survivable")
        .as_boolean()
        .iter()
        .map(Option::unwrap)
        .collect();
    let expected: Vec<bool> = rows.iter().map(|r| r.result.survivable).collect();
    assert_eq!(survivable, expected);

    let results: [(&str, ResultF64); 14] = [
        ("g_max_entry", |r| r.g_max_entry),
        ("g_max", |r| r.g_max),
        ("peak_heat_rate_w_cm2", |r| r.peak_heat_rate_w_cm2),
        ("heat_load_j_cm2", |r| r.heat_load_j_cm2),
        ("tps_fraction_pct", |r| r.tps_fraction_pct),
        ("g_max_entry_time_s", |r| r.g_max_entry_time_s),
        ("peak_heat_rate_time_s", |r| r.peak_heat_rate_time_s),
        ("final_time_s", |r| r.final_time_s),
        ("peak_convective_w_cm2", |r| r.peak_convective_w_cm2),
        ("peak_radiative_w_cm2", |r| r.peak_radiative_w_cm2),
        ("heat_load_convective_j_cm2", |r| {
            r.heat_load_convective_j_cm2
        }),
        ("heat_load_radiative_j_cm2", |r| r.heat_load_radiative_j_cm2),
        ("q_max_pa", |r| r.q_max_pa),
        ("q_max_time_s", |r| r.q_max_time_s),
    ];
    for (name, f) in results {
        assert_eq!(bits(&f64s(batch, name)), bits(&res(f)), "{name}");
    }
    let events: [(&str, ResultOptF64); 11] = [
        ("drogue_time_s", |r| r.drogue_time_s),
        ("drogue_altitude_m", |r| r.drogue_altitude_m),
        ("main_time_s", |r| r.main_time_s),
        ("main_altitude_m", |r| r.main_altitude_m),
        ("splash_time_s", |r| r.splash_time_s),
        ("splash_latitude_deg", |r| r.splash_latitude_deg),
        ("splash_longitude_deg", |r| r.splash_longitude_deg),
        ("splash_speed_m_s", |r| r.splash_speed_m_s),
        ("downrange_km", |r| r.downrange_km),
        ("mach_drogue", |r| r.mach_drogue),
        ("q_drogue_pa", |r| r.q_drogue_pa),
    ];
    for (name, f) in events {
        assert_eq!(opt_f64s(batch, name), opt(f), "{name}");
    }
    let steps: Vec<u64> = rows.iter().map(|r| r.result.steps).collect();
    assert_eq!(u64s(batch, "steps"), steps);
    let evals: Vec<u64> = rows.iter().map(|r| r.result.rhs_evals).collect();
    assert_eq!(u64s(batch, "rhs_evals"), evals);
    let flags: Vec<bool> = col(batch, "heating_extrapolated")
        .as_boolean()
        .iter()
        .map(Option::unwrap)
        .collect();
    let expected: Vec<bool> = rows.iter().map(|r| r.result.heating_extrapolated).collect();
    assert_eq!(flags, expected);
    let envelope: Vec<Option<bool>> = col(batch, "drogue_in_envelope")
        .as_boolean()
        .iter()
        .collect();
    let expected: Vec<Option<bool>> = rows.iter().map(|r| r.result.drogue_in_envelope).collect();
    assert_eq!(envelope, expected);
}

fn bits(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}

/// The contract column list without the density profile, independent of the schema module.
const CASES_COLUMNS: [&str; 71] = [
    "case_id",
    "vehicle",
    "design_index",
    "alpha_deg",
    "gamma_deg",
    "bank_deg",
    "entry_altitude_m",
    "entry_velocity_m_s",
    "entry_gamma_deg",
    "entry_heading_deg",
    "entry_latitude_deg",
    "entry_longitude_deg",
    "mass_kg",
    "c_d",
    "c_l",
    "ballistic_coefficient_kg_m2",
    "density_scale",
    "d_mass_pct",
    "d_cd_pct",
    "d_cl_pct",
    "d_gamma_deg",
    "d_velocity_m_s",
    "d_heading_deg",
    "d_parachute_cd_pct",
    "status",
    "message",
    "g_max_entry",
    "g_max",
    "survivable",
    "peak_heat_rate_w_cm2",
    "heat_load_j_cm2",
    "tps_fraction_pct",
    "g_max_entry_time_s",
    "peak_heat_rate_time_s",
    "drogue_time_s",
    "drogue_altitude_m",
    "main_time_s",
    "main_altitude_m",
    "splash_time_s",
    "splash_latitude_deg",
    "splash_longitude_deg",
    "splash_speed_m_s",
    "downrange_km",
    "final_time_s",
    "steps",
    "rhs_evals",
    "peak_convective_w_cm2",
    "peak_radiative_w_cm2",
    "heat_load_convective_j_cm2",
    "heat_load_radiative_j_cm2",
    "heating_extrapolated",
    "skip_apogee_km",
    "guidance_law",
    "target_downrange_km",
    "target_crossrange_km",
    "target_latitude_deg",
    "target_longitude_deg",
    "miss_km",
    "miss_downrange_km",
    "miss_crossrange_km",
    "bank_reversals",
    "guidance_status",
    "guidance_predictions",
    "limited_load_s",
    "limited_heat_rate_s",
    "limited_dynamic_pressure_s",
    "q_max_pa",
    "q_max_time_s",
    "mach_drogue",
    "q_drogue_pa",
    "drogue_in_envelope",
];

/// The contract column list; the profile column goes after the inputs.
fn expected_cases_columns(profile: bool) -> Vec<&'static str> {
    let mut names: Vec<&str> = CASES_COLUMNS.to_vec();
    if profile {
        names.insert(24, "density_perturbation");
    }
    names
}

/// Name → (type, nullable) of the contract.
fn expected_type(name: &str) -> (DataType, bool) {
    match name {
        "case_id" | "design_index" | "steps" | "rhs_evals" => (DataType::UInt64, false),
        "vehicle" | "status" | "guidance_law" => (dictionary_utf8(), false),
        "guidance_status" => (dictionary_utf8(), true),
        "bank_reversals" => (DataType::UInt32, true),
        "guidance_predictions" => (DataType::UInt64, true),
        "drogue_in_envelope" => (DataType::Boolean, true),
        "message" => (DataType::Utf8, true),
        "survivable" | "heating_extrapolated" => (DataType::Boolean, false),
        "density_perturbation" => (
            DataType::FixedSizeList(
                std::sync::Arc::new(arrow_schema::Field::new("item", DataType::Float32, false)),
                76,
            ),
            false,
        ),
        "drogue_time_s"
        | "drogue_altitude_m"
        | "main_time_s"
        | "main_altitude_m"
        | "splash_time_s"
        | "splash_latitude_deg"
        | "splash_longitude_deg"
        | "splash_speed_m_s"
        | "downrange_km"
        | "skip_apogee_km"
        | "target_downrange_km"
        | "target_crossrange_km"
        | "target_latitude_deg"
        | "target_longitude_deg"
        | "miss_km"
        | "miss_downrange_km"
        | "miss_crossrange_km"
        | "limited_load_s"
        | "limited_heat_rate_s"
        | "limited_dynamic_pressure_s"
        | "mach_drogue"
        | "q_drogue_pa" => (DataType::Float64, true),
        _ => (DataType::Float64, false),
    }
}

fn check_cases_schema(schema: &Schema, profile: bool) {
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(names, expected_cases_columns(profile));
    for field in schema.fields() {
        let (ty, nullable) = expected_type(field.name());
        assert_eq!(field.data_type(), &ty, "type of {}", field.name());
        assert_eq!(
            field.is_nullable(),
            nullable,
            "nullability of {}",
            field.name()
        );
    }
}

/// The caller's pairs plus the writer's two, in a map.
fn expected_metadata(table: &str) -> BTreeMap<String, String> {
    let mut m: BTreeMap<String, String> = user_metadata().into_iter().collect();
    m.insert(TABLE_KEY.to_owned(), table.to_owned());
    m.insert(SCHEMA_VERSION_KEY.to_owned(), SCHEMA_VERSION.to_owned());
    m
}

/// The metadata as stored in the file: Parquet key-value pairs (without the encoded Arrow
/// schema) and, decoded alone, the embedded Arrow schema's own metadata.
fn stored_metadata(path: &Path) -> (BTreeMap<String, String>, BTreeMap<String, String>) {
    let file = fs::File::open(path).unwrap();
    let meta = ParquetMetaDataReader::new()
        .parse_and_finish(&file)
        .unwrap();
    let kv = meta.file_metadata().key_value_metadata().unwrap();
    let parquet_kv = kv
        .iter()
        .filter(|k| k.key != "ARROW:schema")
        .map(|k| (k.key.clone(), k.value.clone().unwrap()))
        .collect();
    let only_arrow: Vec<_> = kv
        .iter()
        .filter(|k| k.key == "ARROW:schema")
        .cloned()
        .collect();
    assert_eq!(only_arrow.len(), 1, "one encoded Arrow schema");
    let arrow =
        parquet_to_arrow_schema(meta.file_metadata().schema_descr(), Some(&only_arrow)).unwrap();
    let arrow_meta = arrow
        .metadata()
        .iter()
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    (parquet_kv, arrow_meta)
}

// ---------------------------------------------------------------------------------------
// cases

#[test]
fn schema_matches_the_contract() {
    check_cases_schema(&cases_schema(false), false);
    check_cases_schema(&cases_schema(true), true);
    assert_eq!(
        column_names(&cases_schema(false)),
        expected_cases_columns(false)
    );
}

#[test]
fn cases_round_trip_every_column() {
    let names = vehicle_names();
    let rows = sample_rows();
    for profile in [false, true] {
        let dir = scratch_dir("round-trip");
        let path = write_cases_part(&dir, "part-000.parquet", &rows, &names, &opts(profile))
            .unwrap()
            .0;
        assert_eq!(path, dir.join("part-000.parquet"));
        let batch = one_batch(&path);
        check_cases_schema(&batch.schema(), profile);
        check_cases_columns(&batch, &rows, &names, profile);

        // The in-memory batch is the same table.
        let mem = cases_batch(&rows, &names, profile).unwrap();
        check_cases_columns(&mem, &rows, &names, profile);
        fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn metadata_in_parquet_kv_and_in_arrow_schema() {
    let dir = scratch_dir("metadata");
    let path = write_cases_part(
        &dir,
        "p.parquet",
        &sample_rows(),
        &vehicle_names(),
        &opts(false),
    )
    .unwrap()
    .0;
    let expected = expected_metadata(CASES_TABLE);
    let (parquet_kv, arrow) = stored_metadata(&path);
    assert_eq!(parquet_kv, expected);
    assert_eq!(arrow, expected);
    assert_eq!(read_part_footer(&path).unwrap().metadata, expected);
    // And what the reader hands back.
    let batch = one_batch(&path);
    assert_eq!(
        batch.schema().metadata().get("spec_hash").unwrap(),
        "0123abcd"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn footer_gives_rows_and_case_id_range() {
    let dir = scratch_dir("footer");
    let rows = sample_rows();
    let path = write_cases_part(&dir, "p.parquet", &rows, &vehicle_names(), &opts(true))
        .unwrap()
        .0;
    let footer = read_part_footer(&path).unwrap();
    assert_eq!(footer.num_rows, 4);
    assert_eq!(footer.num_row_groups, 1);
    // Unsigned ordering: ids above i64::MAX are the largest.
    assert_eq!(footer.min_case_id, Some(1));
    assert_eq!(footer.max_case_id, Some((1 << 63) + 9));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn empty_part_is_valid() {
    let dir = scratch_dir("empty");
    let path = write_cases_part(&dir, "p.parquet", &[], &vehicle_names(), &opts(false))
        .unwrap()
        .0;
    let footer = read_part_footer(&path).unwrap();
    assert_eq!(footer.num_rows, 0);
    assert_eq!(footer.min_case_id, None);
    let rows: usize = read_parquet(&path)
        .unwrap()
        .iter()
        .map(|b| b.num_rows())
        .sum();
    assert_eq!(rows, 0);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn large_parts_split_into_capped_row_groups() {
    let dir = scratch_dir("row-groups");
    let n = MAX_ROW_GROUP_ROWS + 10;
    let template = sample_rows();
    let rows: Vec<CaseRow> = (0..n)
        .map(|i| {
            let mut row = template[i % template.len()].clone();
            row.input.case_id = 1_000 + i as u64;
            row.result.heat_load_j_cm2 = i as f64 * 0.5;
            row
        })
        .collect();
    let path = write_cases_part(&dir, "big.parquet", &rows, &vehicle_names(), &opts(false))
        .unwrap()
        .0;
    let footer = read_part_footer(&path).unwrap();
    assert_eq!(footer.num_rows, n as u64);
    assert_eq!(footer.num_row_groups, 2);
    assert_eq!(footer.min_case_id, Some(1_000));
    assert_eq!(footer.max_case_id, Some(1_000 + n as u64 - 1));
    let batches = read_parquet(&path).unwrap();
    let mut offset = 0;
    for batch in &batches {
        check_cases_columns(
            batch,
            &rows[offset..offset + batch.num_rows()],
            &vehicle_names(),
            false,
        );
        offset += batch.num_rows();
    }
    assert_eq!(offset, n);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn truncated_part_is_rejected() {
    let dir = scratch_dir("truncated");
    let path = write_cases_part(
        &dir,
        "p.parquet",
        &sample_rows(),
        &vehicle_names(),
        &opts(true),
    )
    .unwrap()
    .0;
    let bytes = fs::read(&path).unwrap();
    let cut = dir.join("cut.parquet");
    fs::write(&cut, &bytes[..bytes.len() - 100]).unwrap();
    let err = read_part_footer(&cut).unwrap_err();
    assert!(format!("{err:#}").contains("cut.parquet"), "{err:#}");
    assert!(read_parquet(&cut).is_err());
    // Cut elsewhere too: a file missing only its last byte, or holding only its head.
    fs::write(&cut, &bytes[..bytes.len() - 1]).unwrap();
    assert!(read_part_footer(&cut).is_err());
    fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert!(read_part_footer(&cut).is_err());
    fs::write(&cut, b"").unwrap();
    assert!(read_part_footer(&cut).is_err());
    // The intact file still reads.
    assert_eq!(read_part_footer(&path).unwrap().num_rows, 4);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn no_temporary_file_remains() {
    let dir = scratch_dir("no-temp");
    let names = vehicle_names();
    write_cases_part(&dir, "a.parquet", &sample_rows(), &names, &opts(false)).unwrap();
    write_cases_part(&dir, "b.parquet", &sample_rows(), &names, &opts(true)).unwrap();
    // Rewriting a part replaces it.
    write_cases_part(&dir, "a.parquet", &sample_rows()[..2], &names, &opts(false)).unwrap();
    assert_eq!(
        read_part_footer(&dir.join("a.parquet")).unwrap().num_rows,
        2
    );
    // A failed write (vehicle index out of range) leaves nothing behind either.
    let mut bad = sample_rows();
    bad[2].input.vehicle_index = 5;
    let err = write_cases_part(&dir, "c.parquet", &bad, &names, &opts(false)).unwrap_err();
    assert!(format!("{err:#}").contains("vehicle index 5"), "{err:#}");
    assert_eq!(file_names(&dir), ["a.parquet", "b.parquet"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_directory_error_names_the_path() {
    let parent = scratch_dir("missing");
    let dir = parent.join("does-not-exist");
    let err = write_cases_part(
        &dir,
        "p.parquet",
        &sample_rows(),
        &vehicle_names(),
        &opts(false),
    )
    .unwrap_err();
    let text = format!("{err:#}");
    assert!(text.contains(&dir.display().to_string()), "{text}");
    assert!(!dir.exists());
    fs::remove_dir_all(&parent).unwrap();
}

#[test]
fn bad_names_and_metadata_are_refused() {
    let dir = scratch_dir("refused");
    let names = vehicle_names();
    for file_name in ["", ".hidden.parquet", "sub/p.parquet"] {
        assert!(write_cases_part(&dir, file_name, &sample_rows(), &names, &opts(false)).is_err());
    }
    let mut o = opts(false);
    o.metadata.push((TABLE_KEY.to_owned(), "x".to_owned()));
    assert!(write_cases_part(&dir, "p.parquet", &sample_rows(), &names, &o).is_err());
    let twice = vec!["A".to_owned(), "A".to_owned()];
    assert!(write_cases_part(&dir, "p.parquet", &sample_rows(), &twice, &opts(false)).is_err());
    assert!(file_names(&dir).is_empty());
    fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------
// trajectories

fn samples(n: usize, k: f64) -> Vec<TrajectorySample> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.5 + k;
            TrajectorySample {
                time_s: t,
                phase: match i * 3 / n {
                    0 => Phase::Entry,
                    1 => Phase::Drogue,
                    _ => Phase::Main,
                },
                altitude_m: 120_000.0 - t * 100.0,
                velocity_m_s: 11_000.0 - t,
                gamma_deg: -6.0 + t / 1e3,
                heading_deg: 60.0 + t / 1e4,
                latitude_deg: -10.0 + t / 1e2,
                longitude_deg: 170.0 + t / 1e2,
                mach: 30.0 - t / 10.0,
                load_factor_g: (t / 10.0).sin().abs() * 8.0,
                heat_rate_w_cm2: 300.0 * (-t / 100.0).exp(),
                heat_load_j_cm2: 30.0 * t,
                bank_deg: 30.0,
                bank_command_deg: 30.0 + t / 1e3,
                dynamic_pressure_pa: 1.0e4 * (-t / 50.0).exp(),
            }
        })
        .collect()
}

#[test]
fn trajectories_round_trip() {
    let dir = scratch_dir("trajectories");
    let (a, b) = (samples(7, 0.0), samples(MAX_ROW_GROUP_ROWS, 1.0));
    // Two cases, the second long enough for a second row group; vehicle names are the
    // caller's strings (here not even from one list).
    let orion = String::from("Orion-like");
    let rows: Vec<(u64, &str, TrajectorySample)> = a
        .iter()
        .map(|&s| (42, orion.as_str(), s))
        .chain(b.iter().map(|&s| (43, "Apollo CM", s)))
        .collect();
    let path = write_trajectories_part(&dir, "t.parquet", &rows, &user_metadata())
        .unwrap()
        .0;
    assert_eq!(file_names(&dir), ["t.parquet"]);

    let footer = read_part_footer(&path).unwrap();
    assert_eq!(footer.num_rows, (a.len() + b.len()) as u64);
    assert_eq!(footer.num_row_groups, 2);
    assert_eq!(
        (footer.min_case_id, footer.max_case_id),
        (Some(42), Some(43))
    );
    assert_eq!(footer.metadata, expected_metadata(TRAJECTORIES_TABLE));
    let (_, arrow) = stored_metadata(&path);
    assert_eq!(arrow, expected_metadata(TRAJECTORIES_TABLE));

    let expected = &rows;
    let batches = read_parquet(&path).unwrap();
    let mut i = 0;
    for batch in &batches {
        let schema = batch.schema();
        assert_eq!(schema.fields(), trajectories_schema().fields());
        let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
        assert_eq!(
            names,
            [
                "case_id",
                "vehicle",
                "time_s",
                "phase",
                "altitude_m",
                "velocity_m_s",
                "gamma_deg",
                "heading_deg",
                "latitude_deg",
                "longitude_deg",
                "mach",
                "load_factor_g",
                "heat_rate_w_cm2",
                "heat_load_j_cm2",
                "bank_deg",
                "bank_command_deg",
                "dynamic_pressure_pa"
            ]
        );
        assert!(schema.fields().iter().all(|f| !f.is_nullable()));
        let ids = u64s(batch, "case_id");
        let vehicles = dict_strings(batch, "vehicle");
        let phases = dict_strings(batch, "phase");
        let cols: Vec<Vec<f64>> = [
            "time_s",
            "altitude_m",
            "velocity_m_s",
            "gamma_deg",
            "heading_deg",
            "latitude_deg",
            "longitude_deg",
            "mach",
            "load_factor_g",
            "heat_rate_w_cm2",
            "heat_load_j_cm2",
            "bank_deg",
            "bank_command_deg",
            "dynamic_pressure_pa",
        ]
        .iter()
        .map(|n| f64s(batch, n))
        .collect();
        for r in 0..batch.num_rows() {
            let (id, vehicle, s) = &expected[i];
            let (id, vehicle) = (*id, *vehicle);
            assert_eq!(ids[r], id);
            assert_eq!(vehicles[r], vehicle);
            assert_eq!(phases[r], s.phase.as_str());
            let want = [
                s.time_s,
                s.altitude_m,
                s.velocity_m_s,
                s.gamma_deg,
                s.heading_deg,
                s.latitude_deg,
                s.longitude_deg,
                s.mach,
                s.load_factor_g,
                s.heat_rate_w_cm2,
                s.heat_load_j_cm2,
                s.bank_deg,
                s.bank_command_deg,
                s.dynamic_pressure_pa,
            ];
            for (c, w) in cols.iter().zip(want) {
                assert_eq!(c[r].to_bits(), w.to_bits());
            }
            i += 1;
        }
    }
    assert_eq!(i, expected.len());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn empty_trajectories_part_is_valid() {
    let dir = scratch_dir("trajectories-empty");
    let path = write_trajectories_part(&dir, "t.parquet", &[], &[])
        .unwrap()
        .0;
    let footer = read_part_footer(&path).unwrap();
    assert_eq!(footer.num_rows, 0);
    assert_eq!(footer.metadata[TABLE_KEY], TRAJECTORIES_TABLE);
    assert_eq!(file_names(&dir), ["t.parquet"]);
    fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------
// Interop fixture for tests/python/check_cases.py

/// Small deterministic generator (SplitMix64) for the fixture.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Rows for the fixture: three vehicles (the last never survivable), all four statuses,
/// irrational-looking floats so that exact comparison means something.
fn fixture_rows(n: usize) -> (Vec<CaseRow>, Vec<String>) {
    let names = vec![
        "Apollo CM".to_owned(),
        "Orion-like".to_owned(),
        "ballistic sphere".to_owned(),
    ];
    let mut rng = SplitMix(2024);
    let rows = (0..n)
        .map(|i| {
            let vehicle_index = (i % names.len()) as u16;
            let k = rng.unit() * 10.0;
            let mut input = inputs(10_000 + i as u64, vehicle_index, k);
            input.alpha_deg = [150.0, 155.0, 160.0][i % 3];
            let g = if vehicle_index == 2 {
                9.5 + rng.unit() * 10.0
            } else {
                3.0 + rng.unit() * 9.0
            };
            let mut result = match i % 10 {
                7 => not_landed(Status::SkipOut, k, "skipped out above 150 km"),
                8 => not_landed(Status::TimeLimit, k, "time limit 3600 s"),
                9 => not_landed(Status::Failed, k, "step-size underflow — non-finite state"),
                _ => landed(k, g),
            };
            result.heat_load_j_cm2 = 20_000.0 + rng.unit() * 20_000.0;
            result.tps_fraction_pct = 8.0 + rng.unit() * 8.0;
            result.g_max_entry = g;
            result.survivable = result.status == Status::Landed && g < 9.0;
            CaseRow {
                input,
                result,
                guidance: None,
            }
        })
        .collect();
    (rows, names)
}

/// The expected-results JSON the checker compares against, from the rows themselves.
fn expected_json(
    rows: &[CaseRow],
    names: &[String],
    columns: &[&str],
    metadata: &BTreeMap<String, String>,
) -> Value {
    let mut per_vehicle = serde_json::Map::new();
    for (v, name) in names.iter().enumerate() {
        let mine: Vec<&CaseRow> = rows
            .iter()
            .filter(|r| r.input.vehicle_index as usize == v)
            .collect();
        let survivors: Vec<&&CaseRow> = mine.iter().filter(|r| r.result.survivable).collect();
        let min_tps = survivors
            .iter()
            .map(|r| r.result.tps_fraction_pct)
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.min(x))));
        let sum_heat: f64 = mine.iter().map(|r| r.result.heat_load_j_cm2).sum();
        per_vehicle.insert(
            name.clone(),
            json!({
                "cases": mine.len(),
                "survivable": survivors.len(),
                "min_tps_fraction_pct": min_tps,
                "sum_heat_load_j_cm2": sum_heat,
            }),
        );
    }
    let mut status_counts = BTreeMap::new();
    for r in rows {
        *status_counts
            .entry(r.result.status.as_str())
            .or_insert(0u64) += 1;
    }
    let sample_rows: Vec<Value> = rows
        .iter()
        .step_by(7)
        .map(|r| {
            json!({
                "case_id": r.input.case_id,
                "vehicle": names[r.input.vehicle_index as usize],
                "alpha_deg": r.input.alpha_deg,
                "gamma_deg": r.input.gamma_deg,
                "heat_load_j_cm2": r.result.heat_load_j_cm2,
                "g_max_entry": r.result.g_max_entry,
                "status": r.result.status.as_str(),
                "survivable": r.result.survivable,
                "splash_latitude_deg": r.result.splash_latitude_deg,
            })
        })
        .collect();
    json!({
        "rows": rows.len(),
        "per_vehicle": per_vehicle,
        "status_counts": status_counts,
        "columns": columns,
        "sample_rows": sample_rows,
        "metadata": metadata,
    })
}

/// Writes `$REENTRY_INTEROP_DIR/{plain,profile}/cases/part-*.parquet` (three parts each,
/// without and with the density profile) and `$REENTRY_INTEROP_DIR/{plain,profile}/expected.json`
/// for `python tests/python/check_cases.py $REENTRY_INTEROP_DIR/plain $REENTRY_INTEROP_DIR/plain/expected.json`.
#[test]
#[ignore = "writes the interop fixture to $REENTRY_INTEROP_DIR"]
fn write_interop_fixture() {
    let root =
        PathBuf::from(std::env::var_os("REENTRY_INTEROP_DIR").expect("set REENTRY_INTEROP_DIR"));
    let (rows, names) = fixture_rows(1_000);
    for (sub, profile) in [("plain", false), ("profile", true)] {
        let dir = root.join(sub);
        let cases = dir.join("cases");
        let _ = fs::remove_dir_all(&cases);
        fs::create_dir_all(&cases).unwrap();
        let o = opts(profile);
        for (i, chunk) in rows.chunks(400).enumerate() {
            write_cases_part(&cases, &format!("part-{i:05}.parquet"), chunk, &names, &o).unwrap();
        }
        let columns = expected_cases_columns(profile);
        let expected = expected_json(&rows, &names, &columns, &expected_metadata(CASES_TABLE));
        fs::write(
            dir.join("expected.json"),
            serde_json::to_string_pretty(&expected).unwrap(),
        )
        .unwrap();
        eprintln!("wrote {}", dir.display());
    }
}
