//! `reentry._reentry`: the engine's entry points for the Python package (reentry/ wraps them
//! with docstrings and pyarrow). Nothing here computes: options are read into the library's
//! [`CaseOptions`], cases are checked and flown by `reentry::campaign::single`, campaigns are
//! run and read by `reentry::store`, reports built by `reentry::output`. What crosses the
//! boundary is JSON text (one case, a plan, a report) and Parquet bytes (many cases), so the
//! Python side reads them with the same tools it reads the store with.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyList, PyTuple};

use reentry::campaign::expand::Expansion;
use reentry::campaign::progress::Observer;
use reentry::campaign::row::DENSITY_PROFILE_NODES;
use reentry::campaign::runner::Watch;
use reentry::campaign::shard::Shard;
use reentry::campaign::single::{fly_rows, CaseError, CaseOptions, Naming, PreparedCase};
use reentry::campaign::spec::{load_spec, CampaignSpec, SpecError};
use reentry::output::error::OutputError;
use reentry::output::report::build_report;
use reentry::store::cases::CasesTable;
use reentry::store::error::StoreError;
use reentry::store::parquet::cases_parquet_bytes;
use reentry::store::run::{run as run_campaign, RunOptions};

/// The keywords of `fly` (and of `fly_many`, for every row), in the order `reentry case`
/// lists its flags, then the dispersions a campaign draws.
const OPTION_KEYS: &[&str] = &[
    "vehicle",
    "alpha_deg",
    "gamma_deg",
    "velocity_m_s",
    "altitude_m",
    "heading_deg",
    "latitude_deg",
    "longitude_deg",
    "mass_kg",
    "bank_deg",
    "integrator",
    "dt_s",
    "rtol",
    "full_descent",
    "no_rotation",
    "heating_k",
    "radiative",
    "guidance",
    "target_downrange_km",
    "target_crossrange_km",
    "target_latitude_deg",
    "target_longitude_deg",
    "guidance_cycle_s",
    "final_bank_deg",
    "g_limiter_fraction",
    "bank_rate_deg_s",
    "bank_accel_deg_s2",
    "g_limit",
    "cd",
    "cl",
    "area_m2",
    "nose_radius_m",
    "density_scale",
    "d_mass_pct",
    "d_cd_pct",
    "d_cl_pct",
    "d_gamma_deg",
    "d_velocity_m_s",
    "d_heading_deg",
    "d_parachute_cd_pct",
    "density_perturbation",
];

/// Columns of `fly_many` that are not options: the ids its rows carry.
const ID_COLUMNS: &[&str] = &["case_id", "design_index"];

/// Most worker threads (as `reentry run --threads`).
const MAX_THREADS: usize = 1024;

/// One option's value, from a keyword or from a row of a column.
enum Value {
    Null,
    Num(f64),
    Str(String),
    Bool(bool),
    Profile(Box<[f32; DENSITY_PROFILE_NODES]>),
}

impl Value {
    fn describe(&self) -> &'static str {
        match self {
            Value::Null => "None",
            Value::Num(_) => "a number",
            Value::Str(_) => "a string",
            Value::Bool(_) => "a bool",
            Value::Profile(_) => "a density profile",
        }
    }
}

/// Why an option could not be set: the message, for the exception the caller picks.
struct Refused(String);

fn wrong(key: &str, want: &str, got: &Value) -> Refused {
    Refused(format!("{key}: expected {want}, got {}", got.describe()))
}

fn num(key: &str, v: Value) -> Result<f64, Refused> {
    match v {
        Value::Num(x) => Ok(x),
        other => Err(wrong(key, "a number", &other)),
    }
}

fn opt_num(key: &str, v: Value) -> Result<Option<f64>, Refused> {
    match v {
        Value::Null => Ok(None),
        other => num(key, other).map(Some),
    }
}

fn string(key: &str, v: Value) -> Result<String, Refused> {
    match v {
        Value::Str(s) => Ok(s),
        other => Err(wrong(key, "a string", &other)),
    }
}

fn flag(key: &str, v: Value) -> Result<bool, Refused> {
    match v {
        Value::Bool(b) => Ok(b),
        other => Err(wrong(key, "True or False", &other)),
    }
}

/// A " (did you mean `x`?)" hint for an unknown `key`, as the spec front-end gives one.
fn suggestion(key: &str, known: &[&str]) -> String {
    reentry::campaign::spec::suggestion(key, known)
        .map_or_else(String::new, |k| format!(" (did you mean `{k}`?)"))
}

/// Sets option `key` of `o` to `v`.
fn set_option(o: &mut CaseOptions, key: &str, v: Value) -> Result<(), Refused> {
    let d = &mut o.draws;
    match key {
        "vehicle" => o.vehicle = string(key, v)?,
        "alpha_deg" => o.alpha_deg = num(key, v)?,
        "gamma_deg" => o.gamma_deg = num(key, v)?,
        "velocity_m_s" => o.velocity_m_s = num(key, v)?,
        "altitude_m" => o.altitude_m = num(key, v)?,
        "heading_deg" => o.heading_deg = num(key, v)?,
        "latitude_deg" => o.latitude_deg = num(key, v)?,
        "longitude_deg" => o.longitude_deg = num(key, v)?,
        "mass_kg" => o.mass_kg = opt_num(key, v)?,
        "bank_deg" => o.bank_deg = num(key, v)?,
        "integrator" => o.integrator = string(key, v)?,
        "dt_s" => o.dt_s = opt_num(key, v)?,
        "rtol" => o.rtol = opt_num(key, v)?,
        "full_descent" => o.full_descent = flag(key, v)?,
        "no_rotation" => o.no_rotation = flag(key, v)?,
        "heating_k" => o.heating_k = num(key, v)?,
        "radiative" => o.radiative = string(key, v)?,
        "guidance" => o.guidance = string(key, v)?,
        "target_downrange_km" => o.target_downrange_km = opt_num(key, v)?,
        "target_crossrange_km" => o.target_crossrange_km = opt_num(key, v)?,
        "target_latitude_deg" => o.target_latitude_deg = opt_num(key, v)?,
        "target_longitude_deg" => o.target_longitude_deg = opt_num(key, v)?,
        "guidance_cycle_s" => o.guidance_cycle_s = opt_num(key, v)?,
        "final_bank_deg" => o.final_bank_deg = opt_num(key, v)?,
        "g_limiter_fraction" => o.g_limiter_fraction = opt_num(key, v)?,
        "bank_rate_deg_s" => o.bank_rate_deg_s = opt_num(key, v)?,
        "bank_accel_deg_s2" => o.bank_accel_deg_s2 = opt_num(key, v)?,
        "g_limit" => o.g_limit = num(key, v)?,
        "cd" => o.cd = opt_num(key, v)?,
        "cl" => o.cl = opt_num(key, v)?,
        "area_m2" => o.area_m2 = opt_num(key, v)?,
        "nose_radius_m" => o.nose_radius_m = opt_num(key, v)?,
        "density_scale" => d.density_scale = num(key, v)?,
        "d_mass_pct" => d.d_mass_pct = num(key, v)?,
        "d_cd_pct" => d.d_cd_pct = num(key, v)?,
        "d_cl_pct" => d.d_cl_pct = num(key, v)?,
        "d_gamma_deg" => d.d_gamma_deg = num(key, v)?,
        "d_velocity_m_s" => d.d_velocity_m_s = num(key, v)?,
        "d_heading_deg" => d.d_heading_deg = num(key, v)?,
        "d_parachute_cd_pct" => d.d_parachute_cd_pct = num(key, v)?,
        "density_perturbation" => {
            d.density_perturbation = match v {
                Value::Null => None,
                Value::Profile(p) => Some(*p),
                other => {
                    return Err(wrong(
                        key,
                        &format!("{DENSITY_PROFILE_NODES} ln-density values"),
                        &other,
                    ))
                }
            }
        }
        _ => {
            return Err(Refused(format!(
                "unknown option `{key}`{}",
                suggestion(key, OPTION_KEYS)
            )))
        }
    }
    Ok(())
}

/// A Python keyword value as an option value.
fn value_of(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if v.is_none() {
        return Ok(Value::Null);
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(v.extract()?));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(Value::Str(s));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Value::Num(x));
    }
    if key == "density_perturbation" {
        let xs: Vec<f32> = v.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "density_perturbation: expected {DENSITY_PROFILE_NODES} numbers"
            ))
        })?;
        return profile(key, &xs).map_err(|Refused(m)| PyValueError::new_err(m));
    }
    Err(PyTypeError::new_err(format!(
        "{key}: expected a number, a string or a bool, got {}",
        v.get_type().name()?
    )))
}

fn profile(key: &str, xs: &[f32]) -> Result<Value, Refused> {
    let p: [f32; DENSITY_PROFILE_NODES] = xs.try_into().map_err(|_| {
        Refused(format!(
            "{key}: expected {DENSITY_PROFILE_NODES} values (nodes 0, 2, …, 150 km), got {}",
            xs.len()
        ))
    })?;
    Ok(Value::Profile(Box::new(p)))
}

/// The options of `kwargs` over `base` (type errors as TypeError, unknown names too).
fn options_from(
    kwargs: Option<&Bound<'_, PyDict>>,
    mut base: CaseOptions,
    function: &str,
) -> PyResult<CaseOptions> {
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let value = value_of(&key, &v)?;
            set_option(&mut base, &key, value)
                .map_err(|Refused(m)| PyTypeError::new_err(format!("{function}(): {m}")))?;
        }
    }
    Ok(base)
}

fn errors_module(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("reentry.errors")
}

/// A bad option as `reentry.OptionError` (a ValueError) naming it (and the row of a table).
fn option_error(e: &CaseError, row: Option<u64>) -> PyErr {
    Python::attach(|py| {
        let message = match row {
            Some(r) => format!("row {r}: {}", e.message),
            None => e.message.clone(),
        };
        match errors_module(py).and_then(|m| {
            m.getattr("OptionError")?
                .call1((message.clone(), e.option, row))
        }) {
            Ok(exc) => PyErr::from_value(exc),
            Err(err) => err,
        }
    })
}

/// A spec that does not validate as `reentry.SpecError` with its path, line, column, field.
fn spec_error(e: &SpecError) -> PyErr {
    Python::attach(|py| {
        match errors_module(py).and_then(|m| {
            m.getattr("SpecError")?.call1((
                e.to_string(),
                e.path.display().to_string(),
                e.line,
                e.column,
                e.field.clone(),
                e.message.clone(),
            ))
        }) {
            Ok(exc) => PyErr::from_value(exc),
            Err(err) => err,
        }
    })
}

/// A store or report problem as `reentry.CampaignError` with the directory and exit code.
fn campaign_error(message: String, dir: &Path, exit_code: i32) -> PyErr {
    Python::attach(|py| {
        match errors_module(py).and_then(|m| {
            m.getattr("CampaignError")?
                .call1((message, dir.display().to_string(), exit_code))
        }) {
            Ok(exc) => PyErr::from_value(exc),
            Err(err) => err,
        }
    })
}

fn store_error(e: &StoreError, dir: &Path) -> PyErr {
    if let StoreError::Interrupted { .. } = e {
        return PyKeyboardInterrupt::new_err(e.to_string());
    }
    campaign_error(e.to_string(), dir, e.exit_code())
}

fn output_error(e: &OutputError, dir: &Path) -> PyErr {
    campaign_error(e.to_string(), dir, e.exit_code())
}

/// One case: the fields of `reentry case --json`, as JSON text.
#[pyfunction]
#[pyo3(signature = (vehicle, alpha_deg, gamma_deg, repeat = 1, **options))]
fn fly(
    py: Python<'_>,
    vehicle: String,
    alpha_deg: f64,
    gamma_deg: f64,
    repeat: u32,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let o = options_from(
        options,
        CaseOptions::new(vehicle, alpha_deg, gamma_deg),
        "fly",
    )?;
    let case = o
        .prepare(Naming::Keyword)
        .map_err(|e| option_error(&e, None))?;
    if repeat == 0 {
        return Err(PyValueError::new_err("repeat 0: must be at least 1"));
    }
    py.detach(|| {
        let reference = case.reference();
        let fly = || case.fly(std::hint::black_box(reference.as_ref()));
        let mut row = fly();
        let m = if repeat > 1 {
            let mut times = Vec::with_capacity(repeat as usize);
            for _ in 0..repeat {
                let t0 = std::time::Instant::now();
                row = fly();
                times.push(t0.elapsed().as_secs_f64());
            }
            times.sort_by(f64::total_cmp);
            let mut m = case.json(&row);
            m.insert(
                "median_time_per_trajectory_us".into(),
                (times[times.len() / 2] * 1e6).into(),
            );
            m.insert("repeat".into(), repeat.into());
            m
        } else {
            case.json(&row)
        };
        serde_json::to_string(&m).map_err(|e| PyValueError::new_err(e.to_string()))
    })
}

/// One column of `fly_many`, as the Python side hands it over (see `reentry._columns`).
enum Column {
    /// Float64 values (little-endian bytes) and, if any are null, a validity byte per row.
    F64(Vec<f64>, Option<Vec<u8>>),
    /// Strings (None: null).
    Str(Vec<Option<String>>),
    /// Float32 profiles, `DENSITY_PROFILE_NODES` per row, and validity.
    Profile(Vec<f32>, Option<Vec<u8>>),
    /// Bools (None: null).
    Bool(Vec<Option<bool>>),
}

impl Column {
    fn from_py(name: &str, v: &Bound<'_, PyAny>, rows: usize) -> PyResult<Column> {
        let t = v.cast::<PyTuple>()?;
        let kind: String = t.get_item(0)?.extract()?;
        let mask = |i: usize| -> PyResult<Option<Vec<u8>>> {
            let m = t.get_item(i)?;
            if m.is_none() {
                Ok(None)
            } else {
                Ok(Some(m.cast::<PyBytes>()?.as_bytes().to_vec()))
            }
        };
        let bytes = |i: usize| -> PyResult<Vec<u8>> {
            Ok(t.get_item(i)?.cast::<PyBytes>()?.as_bytes().to_vec())
        };
        let col = match kind.as_str() {
            "f64" => Column::F64(
                bytes(1)?
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
                    .collect(),
                mask(2)?,
            ),
            "profile" => Column::Profile(
                bytes(1)?
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect(),
                mask(2)?,
            ),
            "str" => Column::Str(t.get_item(1)?.cast::<PyList>()?.extract()?),
            "bool" => Column::Bool(t.get_item(1)?.cast::<PyList>()?.extract()?),
            other => {
                return Err(PyTypeError::new_err(format!(
                    "column `{name}`: unsupported kind {other}"
                )))
            }
        };
        let (len, mask_len) = match &col {
            Column::F64(x, m) => (x.len(), m.as_ref().map(Vec::len)),
            Column::Profile(x, m) => (x.len() / DENSITY_PROFILE_NODES, m.as_ref().map(Vec::len)),
            Column::Str(x) => (x.len(), None),
            Column::Bool(x) => (x.len(), None),
        };
        if len != rows || mask_len.is_some_and(|m| m != rows) {
            return Err(PyValueError::new_err(format!(
                "column `{name}` has {len} rows, the others {rows}"
            )));
        }
        Ok(col)
    }

    fn value(&self, i: usize) -> Value {
        let valid = |m: &Option<Vec<u8>>| m.as_ref().is_none_or(|m| m[i] != 0);
        match self {
            Column::F64(x, m) if valid(m) => Value::Num(x[i]),
            Column::Profile(x, m) if valid(m) => {
                let s = &x[i * DENSITY_PROFILE_NODES..(i + 1) * DENSITY_PROFILE_NODES];
                Value::Profile(Box::new(s.try_into().expect("node count")))
            }
            Column::Str(x) => x[i].clone().map_or(Value::Null, Value::Str),
            Column::Bool(x) => x[i].map_or(Value::Null, Value::Bool),
            _ => Value::Null,
        }
    }
}

/// The integer id of column `name` at row `i` (a null: the row number).
fn id_at(name: &str, col: Option<&Column>, i: usize) -> Result<u64, String> {
    match col.map(|c| c.value(i)) {
        None | Some(Value::Null) => Ok(i as u64),
        Some(Value::Num(x)) if x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(53) => Ok(x as u64),
        Some(v) => Err(format!(
            "{name}: expected a whole number ≥ 0, got {}",
            match v {
                Value::Num(x) => x.to_string(),
                other => other.describe().to_string(),
            }
        )),
    }
}

/// Why a row of `fly_many` cannot fly.
enum RowError {
    /// A value of the wrong type or an unusable id.
    Type(usize, String),
    /// An option out of range or that does not apply.
    Case(usize, CaseError),
}

impl RowError {
    fn into_py(self) -> PyErr {
        match self {
            RowError::Type(i, m) => PyTypeError::new_err(format!("fly_many(): row {i}: {m}")),
            RowError::Case(i, e) => option_error(&e, Some(i as u64)),
        }
    }
}

/// The rows of `fly_many`: the keywords' options, overridden row by row by the columns.
struct Rows {
    base: CaseOptions,
    columns: Vec<(String, Column)>,
    ids: [Option<Column>; 2],
    vehicles: Vec<String>,
    density_profile: bool,
}

impl Rows {
    fn prepare(&self, i: usize) -> Result<PreparedCase, RowError> {
        let mut o = self.base.clone();
        for (name, col) in &self.columns {
            let v = col.value(i);
            if matches!(v, Value::Null) {
                continue;
            }
            set_option(&mut o, name, v).map_err(|Refused(m)| RowError::Type(i, m))?;
        }
        if o.vehicle.is_empty() || o.alpha_deg.is_nan() || o.gamma_deg.is_nan() {
            return Err(RowError::Type(
                i,
                "vehicle, alpha_deg and gamma_deg must all be given (a null takes the \
                 keyword's value, and there is none)"
                    .into(),
            ));
        }
        let vehicle_index = self
            .vehicles
            .iter()
            .position(|v| *v == o.vehicle)
            .unwrap_or_default();
        o.ids.case_id =
            id_at("case_id", self.ids[0].as_ref(), i).map_err(|m| RowError::Type(i, m))?;
        o.ids.design_index =
            id_at("design_index", self.ids[1].as_ref(), i).map_err(|m| RowError::Type(i, m))?;
        o.ids.vehicle_index = vehicle_index as u16;
        let mut case = o
            .prepare(Naming::Keyword)
            .map_err(|e| RowError::Case(i, e))?;
        if !self.density_profile {
            case.expanded.density_profile = None;
        }
        Ok(case)
    }
}

fn thread_pool(threads: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    match threads {
        None => Ok(None),
        Some(n) if n == 0 || n > MAX_THREADS => Err(PyValueError::new_err(format!(
            "threads {n}: must be in [1, {MAX_THREADS}]"
        ))),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(Some)
            .map_err(|e| PyValueError::new_err(format!("starting {n} worker threads: {e}"))),
    }
}

/// Many cases, one per row of `columns` (name → column), the `options` applying to every
/// row a column does not give: the `cases` table as Parquet parts (bytes), in row order.
#[pyfunction]
#[pyo3(signature = (rows, columns, options, threads = None))]
fn fly_many<'py>(
    py: Python<'py>,
    rows: usize,
    columns: &Bound<'py, PyDict>,
    options: &Bound<'py, PyDict>,
    threads: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyBytes>>> {
    let base = options_from(
        Some(options),
        CaseOptions::new(String::new(), f64::NAN, f64::NAN),
        "fly_many",
    )?;
    let mut cols: Vec<(String, Column)> = Vec::new();
    let mut ids: [Option<Column>; 2] = [None, None];
    for (k, v) in columns.iter() {
        let name: String = k.extract()?;
        let col = Column::from_py(&name, &v, rows)?;
        if let Some(pos) = ID_COLUMNS.iter().position(|c| *c == name) {
            ids[pos] = Some(col);
        } else if OPTION_KEYS.contains(&name.as_str()) {
            cols.push((name, col));
        } else {
            return Err(PyValueError::new_err(format!(
                "fly_many(): unknown column `{name}`{}; the columns are the options of fly() \
                 and case_id, design_index",
                suggestion(&name, OPTION_KEYS)
            )));
        }
    }
    for (key, missing) in [
        ("vehicle", base.vehicle.is_empty()),
        ("alpha_deg", base.alpha_deg.is_nan()),
        ("gamma_deg", base.gamma_deg.is_nan()),
    ] {
        if missing && !cols.iter().any(|(n, _)| n == key) {
            return Err(PyValueError::new_err(format!(
                "fly_many(): no `{key}`: give it as a column or as a keyword"
            )));
        }
    }
    let density_profile = base.draws.density_perturbation.is_some()
        || cols.iter().any(|(n, _)| n == "density_perturbation");
    // The vehicle dictionary: the names in order of first appearance.
    let mut vehicles: Vec<String> = Vec::new();
    match cols.iter().find(|(n, _)| n == "vehicle") {
        Some((_, Column::Str(names))) => {
            for name in names {
                let name = name.as_deref().unwrap_or(&base.vehicle);
                if !vehicles.iter().any(|v| v == name) {
                    if vehicles.len() == usize::from(u16::MAX) {
                        return Err(PyValueError::new_err(
                            "fly_many(): more than 65,535 vehicle names",
                        ));
                    }
                    vehicles.push(name.to_string());
                }
            }
        }
        _ => vehicles.push(base.vehicle.clone()),
    }
    let rows_of = Rows {
        base,
        columns: cols,
        ids,
        vehicles,
        density_profile,
    };
    let pool = thread_pool(threads)?;
    let mut interrupt: Option<PyErr> = None;
    let vehicles = &rows_of.vehicles;
    // A Parquet part per slice of rows, encoded while the next slice flies.
    let encode = |rows: &[reentry::campaign::row::CaseRow]| {
        cases_parquet_bytes(rows, vehicles, density_profile)
    };
    let flown = py.detach(|| {
        fly_rows(
            rows,
            |i| rows_of.prepare(i),
            pool.as_ref(),
            || {
                Python::attach(|py| match py.check_signals() {
                    Ok(()) => true,
                    Err(e) => {
                        interrupt = Some(e);
                        false
                    }
                })
            },
            encode,
        )
    });
    let mut parts = match flown {
        Ok(Some(parts)) => parts,
        Ok(None) => {
            return Err(interrupt.unwrap_or_else(|| PyKeyboardInterrupt::new_err("interrupted")))
        }
        Err(e) => return Err(e.into_py()),
    };
    if parts.is_empty() {
        // No rows: one empty part, for the schema.
        parts.push(encode(&[]));
    }
    parts
        .into_iter()
        .map(|p| {
            p.map(|b| PyBytes::new(py, &b))
                .map_err(|e| PyValueError::new_err(format!("writing the cases table: {e}")))
        })
        .collect()
}

fn load(path: &Path) -> PyResult<CampaignSpec> {
    load_spec(path).map_err(|e| spec_error(&e))
}

/// The plan of a campaign spec (what `reentry validate` prints), as JSON text.
#[pyfunction]
fn validate(spec: PathBuf) -> PyResult<String> {
    let spec = load(&spec)?;
    let exp = Expansion::new(&spec);
    let factors: serde_json::Map<String, serde_json::Value> = spec
        .factors
        .iter()
        .enumerate()
        .map(|(pos, (name, f))| {
            let (lo, hi) = exp.factor_range(pos);
            (
                name.key().to_string(),
                serde_json::json!({ "min": lo, "max": hi, "factor": f }),
            )
        })
        .collect();
    let plan = serde_json::json!({
        "spec": spec.source_path.display().to_string(),
        "name": spec.name,
        "description": spec.description.trim(),
        "spec_hash": spec.spec_hash(),
        "design": spec.design,
        "vehicles": exp.vehicle_names(),
        "laws": spec.guidance.law.as_slice().iter().map(|l| l.as_str()).collect::<Vec<_>>(),
        "cases_per_vehicle": exp.cases_per_vehicle(),
        "cases_per_law": exp.cases_per_law(),
        "total_cases": exp.total_cases(),
        "batch_size": spec.output.batch_size,
        "batches": exp.total_cases().div_ceil(spec.output.batch_size),
        "factors": factors,
        "dispersions": spec.dispersions,
        "entry": spec.entry,
        "kernel": spec.kernel,
        "guidance": spec.guidance,
    });
    serde_json::to_string(&plan).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Counts a run's progress for the thread that shows it; says stop once told to.
#[derive(Default)]
struct Counter {
    done: AtomicU64,
    total: AtomicU64,
    failed: AtomicU64,
    stop: AtomicBool,
}

impl Observer for Counter {
    fn update(&self, done: u64, total: u64, failed: u64) -> bool {
        self.done.store(done, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
        self.failed.store(failed, Ordering::Relaxed);
        !self.stop.load(Ordering::Relaxed)
    }
}

/// Runs (or resumes) a campaign into `output`: its summary as JSON text. The run goes on a
/// thread of its own while this one shows progress through `progress(done, total, failed)`
/// and watches for Ctrl-C (which stops the run after the batches in flight, all kept).
#[pyfunction]
#[pyo3(signature = (spec, output = None, threads = None, fresh = false, progress = None))]
fn run(
    py: Python<'_>,
    spec: PathBuf,
    output: Option<PathBuf>,
    threads: Option<usize>,
    fresh: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let spec = load(&spec)?;
    if let Some(n) = threads {
        if n == 0 || n > MAX_THREADS {
            return Err(PyValueError::new_err(format!(
                "threads {n}: must be in [1, {MAX_THREADS}]"
            )));
        }
    }
    let output_dir = output.unwrap_or_else(|| PathBuf::from("outputs").join(&spec.name));
    let counter = Arc::new(Counter::default());
    let opts = RunOptions {
        output_dir: output_dir.clone(),
        threads,
        shard: Shard::WHOLE,
        fresh,
        watch: Watch {
            quiet: true,
            observer: Some(counter.clone()),
        },
    };
    let mut interrupt: Option<PyErr> = None;
    let mut callback_error: Option<PyErr> = None;
    let result = py.detach(|| {
        std::thread::scope(|s| {
            let worker = s.spawn(|| run_campaign(&spec, &opts));
            let mut shown = u64::MAX;
            loop {
                let finished = worker.is_finished();
                Python::attach(|py| {
                    if interrupt.is_none() {
                        if let Err(e) = py.check_signals() {
                            counter.stop.store(true, Ordering::Relaxed);
                            interrupt = Some(e);
                        }
                    }
                    let done = counter.done.load(Ordering::Relaxed);
                    if let (Some(cb), None) = (&progress, &callback_error) {
                        if done != shown || finished {
                            shown = done;
                            let args = (
                                done,
                                counter.total.load(Ordering::Relaxed),
                                counter.failed.load(Ordering::Relaxed),
                            );
                            if let Err(e) = cb.call1(py, args) {
                                // A broken progress display stops the run as Ctrl-C does.
                                counter.stop.store(true, Ordering::Relaxed);
                                callback_error = Some(e);
                            }
                        }
                    }
                });
                if finished {
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            worker.join()
        })
    });
    let summary = match result {
        Ok(r) => r,
        Err(_) => {
            return Err(campaign_error(
                "the campaign run panicked (a bug: please report it)".into(),
                &output_dir,
                reentry::exit::FAILURE,
            ))
        }
    };
    if let Some(e) = callback_error {
        return Err(e);
    }
    let summary = match summary {
        Ok(s) => s,
        Err(StoreError::Interrupted { done, total }) if interrupt.is_some() => {
            return Err(PyKeyboardInterrupt::new_err(format!(
                "run interrupted after {done} of {total} cases; the flown batches are kept in {} \
                 and run() resumes from them",
                output_dir.display()
            )))
        }
        Err(e) => return Err(store_error(&e, &output_dir)),
    };
    if let Some(e) = interrupt {
        // Ctrl-C came as the last batch finished: the campaign is complete, and the
        // interrupt is still the caller's.
        return Err(e);
    }
    let counts: serde_json::Map<String, serde_json::Value> = reentry::kernel::Status::ALL
        .iter()
        .zip(summary.status_counts)
        .map(|(st, n)| (st.to_string(), n.into()))
        .collect();
    let json = serde_json::json!({
        "output": summary.output_dir.display().to_string(),
        "cases": summary.shard_cases,
        "computed_now": summary.computed_now,
        "already_done": summary.already_done,
        "status_counts": counts,
        "survivable": summary.survivable,
        "failed": summary.failed(),
        "wall_s": summary.wall_s,
        "cases_per_s": summary.cases_per_s,
        "repaired": summary.repairs.len(),
    });
    Ok(json.to_string())
}

/// The verified `cases` part files of a campaign directory, in batch order, and what is
/// missing (None when complete). Refuses an incomplete or damaged directory unless
/// `allow_incomplete`.
#[pyfunction]
#[pyo3(signature = (directory, allow_incomplete = false))]
fn verified_parts(
    py: Python<'_>,
    directory: PathBuf,
    allow_incomplete: bool,
) -> PyResult<(Vec<String>, Option<String>)> {
    let table = py
        .detach(|| CasesTable::open(&directory, allow_incomplete))
        .map_err(|e| store_error(&e, &directory))?;
    let missing = (table.status.verdict == reentry::store::status::Verdict::Incomplete)
        .then(|| table.status.missing_summary());
    Ok((
        table
            .parts
            .iter()
            .map(|p| p.display().to_string())
            .collect(),
        missing,
    ))
}

/// `reentry report --json` of a campaign directory, as JSON text.
#[pyfunction]
#[pyo3(signature = (directory, allow_incomplete = false))]
fn report(py: Python<'_>, directory: PathBuf, allow_incomplete: bool) -> PyResult<String> {
    let r = py
        .detach(|| build_report(&directory, allow_incomplete))
        .map_err(|e| output_error(&e, &directory))?;
    Ok(r.to_json())
}

#[pymodule]
fn _reentry(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fly, m)?)?;
    m.add_function(wrap_pyfunction!(fly_many, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(verified_parts, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add("OPTION_KEYS", OPTION_KEYS.to_vec())?;
    m.add("ID_COLUMNS", ID_COLUMNS.to_vec())?;
    m.add("DENSITY_PROFILE_NODES", DENSITY_PROFILE_NODES)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
