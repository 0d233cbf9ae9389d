//! `reentry._reentry`: the engine's entry points for the Python package (reentry/ wraps them
//! with docstrings and pyarrow). Nothing here computes: options are read into the library's
//! [`CaseOptions`], cases are checked and flown by `reentry::campaign::single`, campaigns are
//! run and read by `reentry::store`, reports built by `reentry::output`. What crosses the
//! boundary is JSON text (one case, a plan, a report) and Arrow IPC bytes (many cases), which
//! pyarrow reads without a copy. The long calls work on threads of their own while the
//! calling thread answers Ctrl-C ([`watched`]).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, RecvTimeoutError, SyncSender};
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::{
    PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyList, PyTuple};

use reentry::campaign::dispersion::DISPERSIONS;
use reentry::campaign::expand::ExpandedCase;
use reentry::campaign::progress::{Cancel, Observer, Report};
use reentry::campaign::row::{CaseRow, DENSITY_PROFILE_NODES};
use reentry::campaign::runner::Watch;
use reentry::campaign::shard::Shard;
use reentry::campaign::single::{
    fly_rows, CaseError, CaseOptions, Naming, PreparedCase, SLICE_ROWS,
};
use reentry::campaign::spec::{load_spec, CampaignSpec, SpecError};
use reentry::output::error::OutputError;
use reentry::output::report::build_report;
use reentry::store::cases::CasesTable;
use reentry::store::error::{Remedy, StoreError};
use reentry::store::parquet::cases_batch;
use reentry::store::run::{run as run_campaign, RunOptions};
use reentry::store::schema::{
    cases_schema, CASES_TABLE, SCHEMA_VERSION, SCHEMA_VERSION_KEY, TABLE_KEY, TRAJECTORIES_TABLE,
};

/// The keywords of `fly` (and of `fly_many`, for every row): the library's case options.
const OPTION_KEYS: &[&str] = &reentry::campaign::single::OPTION_KEYS;

/// Columns of `fly_many` that are not options: the ids its rows carry.
const ID_COLUMNS: &[&str] = &["case_id", "design_index"];

/// Most worker threads (as `reentry run --threads`).
const MAX_THREADS: usize = 1024;

/// How often the thread holding the GIL looks for Ctrl-C (and shows progress) while the work
/// runs on other threads: with the work's own stop (within one case), Ctrl-C is answered in
/// a few tenths of a second.
const POLL: Duration = Duration::from_millis(100);

/// Encoded parts of `fly_many` waiting for the thread that turns them into Arrow tables.
const PARTS_IN_FLIGHT: usize = 2;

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
            Value::Num(x) if x.is_nan() => "NaN",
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
    // The guidance settings, from their table (reentry::guidance::options).
    if let Some(slot) = o.guidance_setting_mut(key) {
        *slot = opt_num(key, v)?;
        return Ok(());
    }
    // The scalar dispersions, from theirs (reentry::campaign::dispersion::DISPERSIONS).
    if let Some(i) = DISPERSIONS.iter().position(|d| d.column == key) {
        o.draws.values[i] = num(key, v)?;
        return Ok(());
    }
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
        "g_limit" => o.g_limit = num(key, v)?,
        "cd" => o.cd = opt_num(key, v)?,
        "cl" => o.cl = opt_num(key, v)?,
        "area_m2" => o.area_m2 = opt_num(key, v)?,
        "nose_radius_m" => o.nose_radius_m = opt_num(key, v)?,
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
    campaign_error(with_remedy(e.to_string(), e.remedy()), dir, e.exit_code())
}

fn output_error(e: &OutputError, dir: &Path) -> PyErr {
    campaign_error(with_remedy(e.to_string(), e.remedy()), dir, e.exit_code())
}

/// The message with what to do about it, in this module's keywords (the library's messages
/// name no front-end's options).
fn with_remedy(message: String, remedy: Option<Remedy>) -> String {
    let Some(r) = remedy else {
        return message;
    };
    let what = match r {
        Remedy::Rerun {
            dir,
            mission: false,
        } => format!(
            "rerun reentry.run(spec, output={:?}) to repair it",
            dir.display().to_string()
        ),
        Remedy::Rerun { dir, mission: true } => {
            format!("rerun `reentry mission SPEC --output {}`", dir.display())
        }
        Remedy::FreshOrElsewhere => {
            "run again with fresh=True to discard them, or choose another output".into()
        }
        Remedy::WaitOrElsewhere => "wait for it to finish or choose another output".into(),
        Remedy::StatusOrAllowIncomplete { .. } => {
            "pass allow_incomplete=True to read the verified parts only".into()
        }
    };
    format!("{message}; {what}")
}

/// Why [`watched`] stopped its work early.
enum Stop {
    /// A signal's exception (KeyboardInterrupt for Ctrl-C).
    Signal(PyErr),
    /// An exception of the caller's own handling (a progress callback, a table conversion).
    Raised(PyErr),
}

impl Stop {
    fn into_err(self) -> PyErr {
        match self {
            Stop::Signal(e) | Stop::Raised(e) => e,
        }
    }
}

/// Runs `work` on a thread of its own while this thread, holding the GIL only between
/// waits, looks for signals every [`POLL`], hands `on_message` what the work sends it (in
/// order), and calls `on_tick` after each look (`true` the last time, once the work is
/// done). A signal or an error of the handlers sets `cancel`, which the work looks at
/// between cases; once the work has stopped: what it returned (Err: it panicked), and why
/// it was stopped, if it was.
fn watched<'py, R: Send, M: Send>(
    py: Python<'py>,
    cancel: &Cancel,
    work: impl FnOnce(SyncSender<M>) -> R + Send,
    mut on_message: impl FnMut(Python<'py>, M) -> PyResult<()>,
    mut on_tick: impl FnMut(Python<'py>, bool) -> PyResult<()>,
) -> (std::thread::Result<R>, Option<Stop>) {
    let (tx, rx) = sync_channel::<M>(PARTS_IN_FLIGHT);
    std::thread::scope(|s| {
        let worker = s.spawn(move || work(tx));
        let mut rx = rx;
        let mut stop: Option<Stop> = None;
        loop {
            let (back, got) = py.detach(move || {
                let got = rx.recv_timeout(POLL);
                (rx, got)
            });
            rx = back;
            let finished = matches!(got, Err(RecvTimeoutError::Disconnected));
            // Once stopped, what still comes is dropped, so that the work is never blocked.
            if stop.is_none() {
                let step = match got {
                    Ok(m) => on_message(py, m).map_err(Stop::Raised),
                    Err(_) => Ok(()),
                }
                .and_then(|()| py.check_signals().map_err(Stop::Signal))
                .and_then(|()| on_tick(py, finished).map_err(Stop::Raised));
                if let Err(e) = step {
                    cancel.cancel();
                    stop = Some(e);
                }
            }
            if finished {
                break;
            }
        }
        (worker.join(), stop)
    })
}

/// A panic of the engine (a bug) as the exception that says so.
fn panicked(what: &str) -> PyErr {
    PyRuntimeError::new_err(format!("{what} panicked (a bug: please report it)"))
}

/// One case: the fields of `reentry case --json`, as JSON text, and with `trajectory` its
/// time history (the trajectories table, as an Arrow IPC stream) every
/// `trajectory_interval_s` of flight time.
#[pyfunction]
#[pyo3(signature = (vehicle, alpha_deg, gamma_deg, repeat = 1, trajectory = false, trajectory_interval_s = None, **options))]
#[allow(clippy::too_many_arguments)]
fn fly(
    py: Python<'_>,
    vehicle: String,
    alpha_deg: f64,
    gamma_deg: f64,
    repeat: u32,
    trajectory: bool,
    trajectory_interval_s: Option<f64>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<(String, Option<Vec<u8>>)> {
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
    if let Some(dt) = trajectory_interval_s {
        if !trajectory {
            return Err(PyValueError::new_err(
                "trajectory_interval_s applies with trajectory=True only",
            ));
        }
        reentry::kernel::check_interval(dt)
            .map_err(|m| PyValueError::new_err(format!("trajectory_interval_s: {m}")))?;
    }
    if trajectory {
        if repeat != 1 {
            return Err(PyValueError::new_err(
                "trajectory=True flies the case once: leave repeat at 1",
            ));
        }
        let interval = trajectory_interval_s.unwrap_or(1.0);
        let (row, samples) = py.detach(|| case.fly_recorded(case.reference().as_ref(), interval));
        let name = case.vehicle.name.as_str();
        let rows: Vec<(u64, &str, reentry::kernel::TrajectorySample)> = samples
            .iter()
            .map(|s| (row.input.case_id, name, *s))
            .collect();
        let batch = reentry::store::parquet::trajectories_record_batch(&rows)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let bytes = batch_ipc_bytes(batch, TRAJECTORIES_TABLE).map_err(PyValueError::new_err)?;
        let json = serde_json::to_string(&case.json(&row))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        return Ok((json, Some(bytes)));
    }
    let m = if repeat == 1 {
        py.detach(|| case.json(&case.fly(case.reference().as_ref())))
    } else {
        let mut times: Vec<f64> = Vec::new();
        times.try_reserve_exact(repeat as usize).map_err(|_| {
            PyMemoryError::new_err(format!(
                "fly(): repeat {repeat}: no room for {repeat} wall times"
            ))
        })?;
        let cancel = Cancel::default();
        let (flown, stop) = watched(
            py,
            &cancel,
            |_: SyncSender<()>| {
                let reference = case.reference();
                let fly = || case.fly(std::hint::black_box(reference.as_ref()));
                let mut row = fly();
                for _ in 0..repeat {
                    if cancel.is_cancelled() {
                        return None;
                    }
                    let t0 = std::time::Instant::now();
                    row = fly();
                    times.push(t0.elapsed().as_secs_f64());
                }
                Some(row)
            },
            |_, ()| Ok(()),
            |_, _| Ok(()),
        );
        if let Some(stop) = stop {
            return Err(stop.into_err());
        }
        let row = flown
            .map_err(|_| panicked("fly()"))?
            .ok_or_else(|| PyKeyboardInterrupt::new_err("fly() interrupted"))?;
        times.sort_by(f64::total_cmp);
        let mut m = case.json(&row);
        m.insert(
            "median_time_per_trajectory_us".into(),
            (times[times.len() / 2] * 1e6).into(),
        );
        m.insert("repeat".into(), repeat.into());
        m
    };
    let json = serde_json::to_string(&m).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((json, None))
}

/// One column of `fly_many`, as the Python side hands it over (see `reentry._columns`):
/// numbers as little-endian bytes, strings as a dictionary and its indices, each with a
/// validity byte per row when some rows are null. Copied into vectors reserved first, so a
/// column too large for memory is a MemoryError.
enum Column {
    F64(Vec<f64>, Option<Vec<u8>>),
    /// Indices into the names (the distinct values, in order of first appearance).
    Str(Vec<u32>, Option<Vec<u8>>, Vec<String>),
    /// Float32 profiles, `DENSITY_PROFILE_NODES` per row.
    Profile(Vec<f32>, Option<Vec<u8>>),
    Bool(Vec<u8>, Option<Vec<u8>>),
}

/// The little-endian values of `bytes`, `N` bytes each, in a vector reserved first.
fn values_of<T, const N: usize>(
    name: &str,
    bytes: &[u8],
    from: fn([u8; N]) -> T,
) -> PyResult<Vec<T>> {
    let mut out = Vec::new();
    out.try_reserve_exact(bytes.len() / N).map_err(|_| {
        PyMemoryError::new_err(format!(
            "fly_many(): column `{name}`: no room for a copy of its {} bytes",
            bytes.len()
        ))
    })?;
    out.extend(
        bytes
            .chunks_exact(N)
            .map(|c| from(c.try_into().expect("chunks of N bytes"))),
    );
    Ok(out)
}

impl Column {
    fn from_py(name: &str, v: &Bound<'_, PyAny>, rows: usize) -> PyResult<Column> {
        let t = v.cast::<PyTuple>()?;
        let kind: String = t.get_item(0)?.extract()?;
        let bytes = |i: usize| -> PyResult<Bound<'_, PyBytes>> {
            Ok(t.get_item(i)?.cast_into::<PyBytes>()?)
        };
        let mask = |i: usize| -> PyResult<Option<Vec<u8>>> {
            let m = t.get_item(i)?;
            if m.is_none() {
                Ok(None)
            } else {
                values_of(name, m.cast::<PyBytes>()?.as_bytes(), u8::from_le_bytes).map(Some)
            }
        };
        let col = match kind.as_str() {
            "f64" => Column::F64(
                values_of(name, bytes(1)?.as_bytes(), f64::from_le_bytes)?,
                mask(2)?,
            ),
            "profile" => Column::Profile(
                values_of(name, bytes(1)?.as_bytes(), f32::from_le_bytes)?,
                mask(2)?,
            ),
            "str" => Column::Str(
                values_of(name, bytes(1)?.as_bytes(), u32::from_le_bytes)?,
                mask(2)?,
                t.get_item(3)?.cast::<PyList>()?.extract()?,
            ),
            "bool" => Column::Bool(
                values_of(name, bytes(1)?.as_bytes(), u8::from_le_bytes)?,
                mask(2)?,
            ),
            other => {
                return Err(PyTypeError::new_err(format!(
                    "column `{name}`: unsupported kind {other}"
                )))
            }
        };
        let (len, mask_len) = match &col {
            Column::F64(x, m) => (x.len(), m.as_ref().map(Vec::len)),
            Column::Profile(x, m) => (x.len() / DENSITY_PROFILE_NODES, m.as_ref().map(Vec::len)),
            Column::Str(x, m, names) => {
                if let Some(bad) = x.iter().find(|&&k| k as usize >= names.len()) {
                    return Err(PyValueError::new_err(format!(
                        "column `{name}`: index {bad} past its {} names",
                        names.len()
                    )));
                }
                (x.len(), m.as_ref().map(Vec::len))
            }
            Column::Bool(x, m) => (x.len(), m.as_ref().map(Vec::len)),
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
            Column::Str(x, m, names) if valid(m) => Value::Str(names[x[i] as usize].clone()),
            Column::Bool(x, m) if valid(m) => Value::Bool(x[i] != 0),
            _ => Value::Null,
        }
    }

    /// The string of row `i` (None: null, or not a string column).
    fn str_at(&self, i: usize) -> Option<&str> {
        match self {
            Column::Str(x, m, names) if m.as_ref().is_none_or(|m| m[i] != 0) => {
                Some(&names[x[i] as usize])
            }
            _ => None,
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

/// The options every row of `fly_many` needs, from a keyword or its column.
const REQUIRED: [&str; 3] = ["vehicle", "alpha_deg", "gamma_deg"];

/// The rows of `fly_many`: the keywords' options, overridden row by row by the columns.
struct Rows {
    base: CaseOptions,
    /// Which of [`REQUIRED`] a keyword gives.
    keywords: [bool; 3],
    columns: Vec<(String, Column)>,
    ids: [Option<Column>; 2],
    vehicles: Vec<String>,
    density_profile: bool,
}

impl Rows {
    fn prepare(&self, i: usize) -> Result<PreparedCase, RowError> {
        let mut o = self.base.clone();
        let mut given = self.keywords;
        for (name, col) in &self.columns {
            let v = col.value(i);
            if matches!(v, Value::Null) {
                continue;
            }
            if let Some(k) = REQUIRED.iter().position(|r| r == name) {
                given[k] = true;
            }
            set_option(&mut o, name, v).map_err(|Refused(m)| RowError::Type(i, m))?;
        }
        // A NaN is a value (refused by the checks below, naming it); only a null is missing.
        if let Some(k) = given.iter().position(|g| !g) {
            return Err(RowError::Type(
                i,
                format!(
                    "no {}: its column is null in this row, and no keyword gives it (a null \
                     takes the keyword's value)",
                    REQUIRED[k]
                ),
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

/// `n` with a comma every three digits.
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn gb(bytes: f64) -> String {
    format!("{:.2} GB", bytes / 1e9)
}

/// Bytes of a row's `message` that [`table_bytes_per_row`] counts: the longest message a
/// case that did not fail can carry (84 bytes: a skip-out that comes back after the time
/// limit), rounded up. A landed case has none; a failed case's may be longer.
const MESSAGE_BYTES: f64 = 96.0;

/// Bytes a row takes at most in `fly_many`'s table as pyarrow holds it: each column's values
/// (a dictionary column's index, the message's offset and text), and a validity bit where
/// the column may be null.
fn table_bytes_per_row(density_profile: bool) -> f64 {
    use arrow_schema::DataType;
    fn width(t: &DataType) -> f64 {
        match t {
            DataType::Boolean => 0.125,
            DataType::Utf8 => 4.0 + MESSAGE_BYTES,
            DataType::Dictionary(key, _) => width(key),
            DataType::FixedSizeList(item, n) => f64::from(*n) * width(item.data_type()),
            t => t.primitive_width().unwrap_or(8) as f64,
        }
    }
    cases_schema(density_profile)
        .fields()
        .iter()
        .map(|f| width(f.data_type()) + if f.is_nullable() { 0.125 } else { 0.0 })
        .sum()
}

/// What `fly_many` will hold beyond its input, estimated from the row count before anything
/// flies: the table it returns, and in all, with the slices in flight (two slices of rows,
/// and their parts being encoded, queued and read) and, for rows flying the terminal-point
/// law, what they take while their references are built.
struct Footprint {
    per_row: f64,
    table: f64,
    total: f64,
}

impl Footprint {
    fn of(rows: usize, density_profile: bool, reference_rows: usize) -> Self {
        let per_row = table_bytes_per_row(density_profile);
        let table = rows as f64 * per_row;
        let slice = rows.min(SLICE_ROWS) as f64;
        let in_flight = slice
            * (2.0 * std::mem::size_of::<CaseRow>() as f64
                + (PARTS_IN_FLIGHT + 3) as f64 * per_row);
        let references = reference_rows as f64 * (std::mem::size_of::<ExpandedCase>() + 64) as f64;
        Self {
            per_row,
            table,
            total: table + in_flight + references,
        }
    }
}

/// The value of the `key` line of a /proc file (its first number).
fn proc_value(path: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    line[key.len()..].split_whitespace().next()?.parse().ok()
}

/// How many more bytes this process may allocate, where the system tells (Linux): under its
/// address-space limit (`ulimit -v`), less what it has mapped, and in the memory the system
/// has available (MemAvailable and free swap), whichever is less; with what limits it.
fn room() -> Option<(f64, &'static str)> {
    let mapped = proc_value("/proc/self/status", "VmSize:")? as f64 * 1024.0;
    let available = (proc_value("/proc/meminfo", "MemAvailable:")?
        + proc_value("/proc/meminfo", "SwapFree:").unwrap_or(0)) as f64
        * 1024.0;
    let limit = proc_value("/proc/self/limits", "Max address space").map(|l| l as f64);
    match limit {
        Some(l) if l - mapped < available => Some((
            (l - mapped).max(0.0),
            "under its address-space limit (ulimit -v)",
        )),
        _ => Some((available, "in the memory the system has available")),
    }
}

/// Refuses `rows` whose footprint does not fit: more than [`room`] says, or more than a
/// trial reservation of that size (which touches no page) can get.
fn check_room(rows: usize, fp: &Footprint) -> PyResult<()> {
    let reserved = Vec::<u8>::new()
        .try_reserve_exact(fp.total as usize)
        .is_ok();
    let room = room();
    let why = match room {
        Some((r, what)) if fp.total > r => {
            format!("this process can allocate about {} more {what}", gb(r))
        }
        _ if !reserved => "a trial allocation of that size failed".to_string(),
        _ => return Ok(()),
    };
    Err(PyMemoryError::new_err(format!(
        "fly_many(): {} rows make a table of up to {} ({:.0} bytes a row) and need up to {} \
         in all while they fly, but {why}; fly fewer rows at a time, or run them as a \
         campaign (reentry.run writes each batch to disk as it flies)",
        thousands(rows),
        gb(fp.table),
        fp.per_row,
        gb(fp.total),
    )))
}

/// Rows of `fly_many` as an Arrow IPC stream, with the cases table's schema and metadata:
/// bytes pyarrow reads without a copy (the table's buffers are the bytes).
fn ipc_bytes(
    rows: &[CaseRow],
    vehicles: &[String],
    density_profile: bool,
) -> Result<Vec<u8>, String> {
    let batch = cases_batch(rows, vehicles, density_profile).map_err(|e| e.to_string())?;
    batch_ipc_bytes(batch, CASES_TABLE)
}

/// A record batch of the store's `table` as an Arrow IPC stream, with the table's metadata.
fn batch_ipc_bytes(batch: arrow_array::RecordBatch, table: &str) -> Result<Vec<u8>, String> {
    let metadata = [(TABLE_KEY, table), (SCHEMA_VERSION_KEY, SCHEMA_VERSION)]
        .map(|(k, v)| (k.to_string(), v.to_string()));
    let schema = Arc::new(
        batch
            .schema()
            .as_ref()
            .clone()
            .with_metadata(std::collections::HashMap::from(metadata)),
    );
    let batch = batch
        .with_schema(schema.clone())
        .map_err(|e| e.to_string())?;
    let mut w =
        arrow_ipc::writer::StreamWriter::try_new(Vec::new(), &schema).map_err(|e| e.to_string())?;
    w.write(&batch).map_err(|e| e.to_string())?;
    w.into_inner().map_err(|e| e.to_string())
}

/// Many cases, one per row of `columns` (name → column), the `options` applying to every
/// row a column does not give: the `cases` table, as the tables `decode` makes of its parts
/// (Arrow IPC streams), in row order. Each part is handed to `decode` on this thread as soon
/// as it is flown and encoded on the others, so that the rows sit in memory once, as the
/// tables.
#[pyfunction]
#[pyo3(signature = (rows, columns, options, decode, threads = None))]
fn fly_many<'py>(
    py: Python<'py>,
    rows: usize,
    columns: &Bound<'py, PyDict>,
    options: &Bound<'py, PyDict>,
    decode: &Bound<'py, PyAny>,
    threads: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let mut keywords = [false; 3];
    for (k, key) in REQUIRED.iter().enumerate() {
        keywords[k] = options.contains(key)?;
    }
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
    for (key, given) in REQUIRED.iter().zip(keywords) {
        if !given && !cols.iter().any(|(n, _)| n == key) {
            return Err(PyValueError::new_err(format!(
                "fly_many(): no `{key}`: give it as a column or as a keyword"
            )));
        }
    }
    let column = |name: &str| cols.iter().find(|(n, _)| n == name).map(|(_, c)| c);
    let density_profile =
        base.draws.density_perturbation.is_some() || column("density_perturbation").is_some();
    // The vehicle dictionary: the names in order of first appearance.
    let mut vehicles: Vec<String> = Vec::new();
    match column("vehicle") {
        Some(c @ Column::Str(..)) => {
            for i in 0..rows {
                let name = c.str_at(i).unwrap_or(&base.vehicle);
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
    let needs_reference = |law: Option<&str>| law.unwrap_or(&base.guidance) == "terminal-point";
    let reference_rows = match column("guidance") {
        Some(c) => (0..rows).filter(|&i| needs_reference(c.str_at(i))).count(),
        None if needs_reference(None) => rows,
        None => 0,
    };
    check_room(rows, &Footprint::of(rows, density_profile, reference_rows))?;
    let rows_of = Rows {
        base,
        keywords,
        columns: cols,
        ids,
        vehicles,
        density_profile,
    };
    let pool = thread_pool(threads)?;
    let vehicles = &rows_of.vehicles;
    let encode = |rows: &[CaseRow]| ipc_bytes(rows, vehicles, density_profile);
    let mut tables: Vec<Bound<'py, PyAny>> = Vec::new();
    let mut take = |py: Python<'py>, part: Result<Vec<u8>, String>| -> PyResult<()> {
        let part =
            part.map_err(|e| PyValueError::new_err(format!("writing the cases table: {e}")))?;
        let bytes = PyBytes::new_with(py, part.len(), |b| {
            b.copy_from_slice(&part);
            Ok(())
        })?;
        drop(part);
        tables.push(decode.call1((bytes,))?);
        Ok(())
    };
    let cancel = Cancel::default();
    let (flown, stop) = watched(
        py,
        &cancel,
        |tx| {
            fly_rows(
                rows,
                |i| rows_of.prepare(i),
                pool.as_ref(),
                &cancel,
                // A part per slice of rows, encoded while the next slice flies; once
                // this thread stopped taking them, the parts are dropped.
                |slice| {
                    let _ = tx.send(encode(slice));
                },
            )
        },
        &mut take,
        |_, _| Ok(()),
    );
    if let Some(stop) = stop {
        return Err(stop.into_err());
    }
    match flown.map_err(|_| panicked("fly_many()"))? {
        Ok(Some(_)) => {}
        Ok(None) => return Err(PyKeyboardInterrupt::new_err("fly_many() interrupted")),
        Err(e) => return Err(e.into_py()),
    }
    if rows == 0 {
        // No rows: one empty part, for the schema.
        take(py, encode(&[]))?;
    }
    Ok(tables)
}

fn load(path: &Path) -> PyResult<CampaignSpec> {
    load_spec(path).map_err(|e| spec_error(&e))
}

/// The plan of a campaign spec (what `reentry validate` prints), as JSON text.
#[pyfunction]
fn validate(spec: PathBuf) -> PyResult<String> {
    let spec = load(&spec)?;
    serde_json::to_string(&reentry::campaign::plan::Plan::of(&spec))
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Counts a run's progress for the thread that shows it.
#[derive(Default)]
struct Counter {
    done: AtomicU64,
    total: AtomicU64,
    failed: AtomicU64,
}

impl Observer for Counter {
    fn update(&self, r: &Report) {
        self.done.store(r.done, Ordering::Relaxed);
        self.total.store(r.total, Ordering::Relaxed);
        self.failed.store(r.failed, Ordering::Relaxed);
    }

    /// On stderr, where Python prints its own warnings.
    fn warning(&self, message: &str) {
        eprintln!("warning: {message}");
    }
}

/// Refuses an output path that cannot name a directory of its own, before anything is
/// written: empty (the store would take the working directory), blank, or holding a NUL.
fn check_output(o: &Path) -> PyResult<()> {
    let text = o.to_string_lossy();
    let why = if text.is_empty() {
        "is empty"
    } else if text.trim().is_empty() {
        "is blank"
    } else if text.contains('\0') {
        "holds a NUL character, which no file name can"
    } else {
        return Ok(());
    };
    Err(PyValueError::new_err(format!(
        "run(): output {:?} {why}: give the campaign's directory (None: outputs/NAME)",
        text
    )))
}

/// Runs (or resumes) a campaign into `output`: its summary as JSON text. The run goes on a
/// thread of its own while this one shows progress through `progress(done, total, failed)`
/// and watches for Ctrl-C, which stops the run within a case: the batches written are kept,
/// a batch not flown whole is not written.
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
    if let Some(o) = &output {
        check_output(o)?;
    }
    let output_dir = output.unwrap_or_else(|| PathBuf::from("outputs").join(&spec.name));
    let counter = Arc::new(Counter::default());
    let cancel = Cancel::default();
    let opts = RunOptions {
        output_dir: output_dir.clone(),
        threads,
        shard: Shard::WHOLE,
        fresh,
        watch: Watch {
            observer: Some(counter.clone()),
            cancel: cancel.clone(),
        },
    };
    let mut shown = u64::MAX;
    let (result, stop) = watched(
        py,
        &cancel,
        |_: SyncSender<()>| run_campaign(&spec, &opts),
        |_, ()| Ok(()),
        |py, finished| {
            let done = counter.done.load(Ordering::Relaxed);
            match &progress {
                Some(cb) if done != shown || finished => {
                    shown = done;
                    let args = (
                        done,
                        counter.total.load(Ordering::Relaxed),
                        counter.failed.load(Ordering::Relaxed),
                    );
                    // A broken progress display stops the run as Ctrl-C does.
                    cb.call1(py, args).map(drop)
                }
                _ => Ok(()),
            }
        },
    );
    let summary = result.map_err(|_| {
        campaign_error(
            "the campaign run panicked (a bug: please report it)".into(),
            &output_dir,
            reentry::exit::FAILURE,
        )
    })?;
    let summary = match (summary, stop) {
        (Err(StoreError::Interrupted { done, total }), Some(Stop::Signal(_))) => {
            return Err(PyKeyboardInterrupt::new_err(format!(
                "run interrupted after {done} of {total} cases; the flown batches are kept in {} \
                 and run() resumes from them",
                output_dir.display()
            )))
        }
        // Ctrl-C (or a broken display) as the last batch finished: the campaign is
        // complete, and the exception is still the caller's.
        (_, Some(stop)) => return Err(stop.into_err()),
        (Ok(s), None) => s,
        (Err(e), None) => return Err(store_error(&e, &output_dir)),
    };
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
    m.add("RENAMED", reentry::guidance::options::RENAMED.to_vec())?;
    m.add("ID_COLUMNS", ID_COLUMNS.to_vec())?;
    m.add("DENSITY_PROFILE_NODES", DENSITY_PROFILE_NODES)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
