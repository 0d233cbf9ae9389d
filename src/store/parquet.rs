//! Parquet part files of the campaign tables: writers and a footer reader.
//!
//! A campaign writes each table as many *part* files in one directory (`DIR/cases/*.parquet`,
//! `DIR/trajectories/*.parquet`), each written whole by one call through
//! [`fsio::write_atomically`] (temporary hidden name, fsync, rename, fsync of the directory),
//! which also returns the digest of the bytes written, for the journal.
//!
//! Encoding: zstd level [`ZSTD_LEVEL`], Parquet dictionary encoding for the columns in
//! [`super::schema::DICTIONARY_ENCODED_COLUMNS`] (plain for the
//! rest), page-level statistics on every column, at most [`MAX_ROW_GROUP_ROWS`] rows per row
//! group (one row group per part below that). The caller's metadata goes into both the
//! Parquet key-value metadata and the Arrow schema metadata (pyarrow shows only the latter),
//! together with [`TABLE_KEY`] and [`SCHEMA_VERSION_KEY`]. Reading also accepts Snappy, the
//! codec of pandas and pyarrow, so files those tools write back can be examined.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::error::{ensure_table as ensure, Context, Result, StoreError};
use ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use ::parquet::arrow::ArrowWriter;
use ::parquet::basic::{Compression, ZstdLevel};
use ::parquet::file::metadata::{KeyValue, ParquetMetaDataReader};
use ::parquet::file::properties::{EnabledStatistics, WriterProperties};
use ::parquet::file::statistics::Statistics;
use ::parquet::schema::types::ColumnPath;
use arrow_array::builder::{
    BooleanBuilder, Float32Builder, Float64Builder, Int32Builder, StringBuilder, UInt32Builder,
    UInt64Builder,
};
use arrow_array::{ArrayRef, DictionaryArray, FixedSizeListArray, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, SchemaRef};

use super::fsio::{self, Digest};
use super::schema::{
    cases_schema, guidance_law_key, guidance_status_key, phase_key, status_key,
    trajectories_schema, CASES_DEPLOY_F64, CASES_DYNAMIC_F64, CASES_EVENT_F64, CASES_HEATING_F64,
    CASES_INPUT_F64, CASES_LIMITED_F64, CASES_LOAD_F64, CASES_MISS_F64, CASES_PEAK_F64,
    CASES_TABLE, CASES_TARGET_F64, DICTIONARY_ENCODED_COLUMNS, SCHEMA_VERSION, SCHEMA_VERSION_KEY,
    TABLE_KEY, TRAJECTORIES_TABLE, TRAJECTORY_F64,
};
use crate::campaign::dispersion::DISPERSIONS;
use crate::campaign::row::{CaseRow, DENSITY_PROFILE_NODES};
use crate::guidance::{GuidanceLaw, GuidanceStatus};
use crate::kernel::{Phase, Status, TrajectorySample};

/// Most rows in one row group; a part with more rows gets several row groups.
pub const MAX_ROW_GROUP_ROWS: usize = 65_536;
/// zstd compression level of every column.
pub const ZSTD_LEVEL: i32 = 3;
/// Key under which the Arrow writer stores the encoded Arrow schema; never a user key.
const ARROW_SCHEMA_KEY: &str = "ARROW:schema";

/// Options of [`write_cases_part`].
#[derive(Clone, Debug, Default)]
pub struct CasesWriterOptions {
    /// Write the `density_perturbation` column (only when the campaign draws the profile).
    pub density_profile: bool,
    /// Key-value pairs stored in the file (spec text, spec hash, tool version, …). Keys must
    /// be unique, non-empty, and not [`TABLE_KEY`], [`SCHEMA_VERSION_KEY`] or `ARROW:*`.
    pub metadata: Vec<(String, String)>,
}

/// What a part's footer says, read without touching the data pages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PartFooter {
    pub num_rows: u64,
    pub num_row_groups: usize,
    /// The file's key-value metadata (the encoded Arrow schema left out), including
    /// [`TABLE_KEY`] and [`SCHEMA_VERSION_KEY`].
    pub metadata: BTreeMap<String, String>,
    /// The writer's `created_by` string (another tool's name when a part was rewritten).
    pub created_by: Option<String>,
    /// Smallest and largest `case_id`, from the row-group statistics; `None` when the part
    /// is empty, has no `case_id` column, or a row group lacks statistics.
    pub min_case_id: Option<u64>,
    pub max_case_id: Option<u64>,
}

/// Writes one finished `cases` part atomically (see the module docs) and returns its final
/// path `<dir>/<file_name>` and the digest of its bytes. `vehicle_names[row.input.vehicle_index]` is each row's vehicle.
/// `dir` must exist; `file_name` must be a plain file name (no separators, not hidden).
pub fn write_cases_part(
    dir: &Path,
    file_name: &str,
    rows: &[CaseRow],
    vehicle_names: &[String],
    opts: &CasesWriterOptions,
) -> Result<(PathBuf, Digest)> {
    let vehicles = vehicle_dictionary_values(vehicle_names)?;
    for row in rows {
        check_vehicle_index(row.input.case_id, row.input.vehicle_index, vehicles.len())?;
    }
    let metadata = table_metadata(CASES_TABLE, &opts.metadata)?;
    let schema = Arc::new(cases_schema(opts.density_profile).with_metadata(metadata));
    let batches = rows
        .chunks(MAX_ROW_GROUP_ROWS)
        .map(|chunk| cases_batch_with_schema(&schema, chunk, &vehicles, opts.density_profile));
    write_parquet(dir, file_name, &schema, batches, rows.len())
}

/// The one Parquet writer of the store: `batches` under `schema` (whose metadata becomes the
/// file's key-value metadata) to `dir/file_name`, atomically, each batch a row group of at
/// most [`MAX_ROW_GROUP_ROWS`] rows; the rows written are checked against `rows`.
pub(super) fn write_parquet(
    dir: &Path,
    file_name: &str,
    schema: &SchemaRef,
    batches: impl IntoIterator<Item = Result<RecordBatch>>,
    rows: usize,
) -> Result<(PathBuf, Digest)> {
    let props = properties(schema.metadata());
    fsio::write_atomically(dir, file_name, |file| {
        let mut writer = ArrowWriter::try_new(file, schema.clone(), Some(props))?;
        for batch in batches {
            writer.write(&batch?)?;
            writer.flush()?;
        }
        let written = writer.close()?;
        ensure!(
            written.file_metadata().num_rows() as u64 == rows as u64,
            "wrote {} rows instead of {rows}",
            written.file_metadata().num_rows(),
        );
        Ok(())
    })
}

/// Time-history samples (case id, vehicle, sample) as one record batch with
/// [`trajectories_schema`] (no metadata), e.g. for in-memory use without a file.
pub fn trajectories_record_batch(samples: &[TrajectoryRow<'_>]) -> Result<RecordBatch> {
    let vehicles = VehicleKeys::of(samples)?;
    let schema = Arc::new(trajectories_schema());
    trajectories_batch(&schema, samples, &vehicles)
}

/// The `cases` rows as one record batch with [`cases_schema`] (no metadata), e.g. for
/// in-memory use without a file.
pub fn cases_batch(
    rows: &[CaseRow],
    vehicle_names: &[String],
    density_profile: bool,
) -> Result<RecordBatch> {
    let vehicles = vehicle_dictionary_values(vehicle_names)?;
    let schema = Arc::new(cases_schema(density_profile));
    cases_batch_with_schema(&schema, rows, &vehicles, density_profile)
}

/// One row of `trajectories`: `(case_id, vehicle name, sample)`.
pub(crate) type TrajectoryRow<'a> = (u64, &'a str, TrajectorySample);

/// Writes one finished `trajectories` part atomically (see the module docs), one row per
/// element of `samples`, in the order given (normally case by case, time-ordered within a
/// case). The `vehicle` dictionary holds the distinct names in order of first appearance.
/// `metadata` as in [`CasesWriterOptions::metadata`].
pub fn write_trajectories_part(
    dir: &Path,
    file_name: &str,
    samples: &[TrajectoryRow<'_>],
    metadata: &[(String, String)],
) -> Result<(PathBuf, Digest)> {
    let vehicles = VehicleKeys::of(samples)?;
    let metadata = table_metadata(TRAJECTORIES_TABLE, metadata)?;
    let schema = Arc::new(trajectories_schema().with_metadata(metadata));
    let batches = samples
        .chunks(MAX_ROW_GROUP_ROWS)
        .map(|chunk| trajectories_batch(&schema, chunk, &vehicles));
    write_parquet(dir, file_name, &schema, batches, samples.len())
}

/// Reads a part's footer only (row count, metadata, `case_id` range). Fails for a file that
/// is not a complete Parquet file, e.g. one cut short by a killed writer.
pub fn read_part_footer(path: &Path) -> Result<PartFooter> {
    read_part_footer_inner(path).with_context(|| format!("reading footer of {}", path.display()))
}

fn read_part_footer_inner(path: &Path) -> Result<PartFooter> {
    let io = |e| StoreError::io("reading", path, e);
    let mut file = fsio::open_regular(path)
        .map_err(io)?
        .ok_or_else(|| StoreError::Table("missing".into()))?;
    let file_len = file.metadata().map_err(io)?.len();
    ensure!(
        file_len >= 12,
        "{file_len} bytes is too short for a Parquet file"
    );
    let mut magic = [0u8; 4];
    file.read_exact(&mut magic).map_err(io)?;
    ensure!(
        &magic == b"PAR1",
        "no Parquet magic at the start of the file"
    );
    let meta = ParquetMetaDataReader::new().parse_and_finish(&file)?;
    let file_meta = meta.file_metadata();
    ensure!(file_meta.num_rows() >= 0, "negative row count in footer");
    let num_rows = file_meta.num_rows() as u64;
    let group_rows: i64 = meta.row_groups().iter().map(|g| g.num_rows()).sum();
    ensure!(
        group_rows as u64 == num_rows,
        "footer says {num_rows} rows but its row groups hold {group_rows}"
    );
    for group in meta.row_groups() {
        for column in group.columns() {
            let (start, len) = column.byte_range();
            ensure!(
                start.checked_add(len).is_some_and(|end| end <= file_len),
                "column chunk {} lies beyond the end of the file",
                column.column_path()
            );
        }
    }

    let metadata = file_meta
        .key_value_metadata()
        .into_iter()
        .flatten()
        .filter(|kv| kv.key != ARROW_SCHEMA_KEY)
        .map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default()))
        .collect();

    let case_id_column = file_meta
        .schema_descr()
        .columns()
        .iter()
        .position(|c| c.path().string() == "case_id");
    let (mut min_case_id, mut max_case_id) = (None, None);
    if let (Some(index), true) = (case_id_column, !meta.row_groups().is_empty()) {
        let mut range: Option<(u64, u64)> = None;
        let mut complete = true;
        for group in meta.row_groups() {
            if group.num_rows() == 0 {
                continue;
            }
            match group.column(index).statistics() {
                Some(Statistics::Int64(s)) => match (s.min_opt(), s.max_opt()) {
                    // UInt64 is stored as INT64 bits with unsigned ordering of the statistics.
                    (Some(&lo), Some(&hi)) => {
                        let (lo, hi) = (lo as u64, hi as u64);
                        range = Some(match range {
                            None => (lo, hi),
                            Some((a, b)) => (a.min(lo), b.max(hi)),
                        });
                    }
                    _ => complete = false,
                },
                _ => complete = false,
            }
        }
        if complete {
            if let Some((lo, hi)) = range {
                min_case_id = Some(lo);
                max_case_id = Some(hi);
            }
        }
    }

    Ok(PartFooter {
        created_by: file_meta.created_by().map(str::to_string),
        num_rows,
        num_row_groups: meta.num_row_groups(),
        metadata,
        min_case_id,
        max_case_id,
    })
}

/// Reads a whole part back as record batches (schema and metadata as written; dictionary
/// columns come back as dictionaries).
pub fn read_parquet(path: &Path) -> Result<Vec<RecordBatch>> {
    let read = || -> Result<Vec<RecordBatch>> {
        let file = fsio::open_regular(path)
            .map_err(|e| StoreError::io("opening", path, e))?
            .ok_or_else(|| StoreError::Table("missing".into()))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file)?;
        // The builder's schema carries the file's metadata; the batches' own does not.
        let schema = builder.schema().clone();
        // An all-null column another tool wrote as type Null is refused here: the Parquet
        // reader cannot decode one (it panics), and the store never writes one.
        if let Some(f) = schema
            .fields()
            .iter()
            .find(|f| super::columns::has_null_type(f.data_type()))
        {
            return Err(StoreError::Table(format!(
                "column `{}` has type Null",
                f.name()
            )));
        }
        let reader = builder.with_batch_size(MAX_ROW_GROUP_ROWS).build()?;
        reader
            .map(|batch| Ok(batch?.with_schema(schema.clone())?))
            .collect()
    };
    read().with_context(|| format!("reading {}", path.display()))
}

// ---------------------------------------------------------------------------------------
// Record batches

fn cases_batch_with_schema(
    schema: &SchemaRef,
    rows: &[CaseRow],
    vehicles: &ArrayRef,
    density_profile: bool,
) -> Result<RecordBatch> {
    let n = rows.len();
    let mut columns: Vec<ArrayRef> = Vec::with_capacity(schema.fields().len());

    let mut case_id = UInt64Builder::with_capacity(n);
    let mut vehicle = Int32Builder::with_capacity(n);
    let mut design_index = UInt64Builder::with_capacity(n);
    for row in rows {
        check_vehicle_index(row.input.case_id, row.input.vehicle_index, vehicles.len())?;
        case_id.append_value(row.input.case_id);
        vehicle.append_value(i32::from(row.input.vehicle_index));
        design_index.append_value(row.input.design_index);
    }
    columns.push(Arc::new(case_id.finish()));
    columns.push(Arc::new(DictionaryArray::try_new(
        vehicle.finish(),
        vehicles.clone(),
    )?));
    columns.push(Arc::new(design_index.finish()));

    for (_, get) in CASES_INPUT_F64 {
        columns.push(f64_column(rows, |r| get(&r.input)));
    }
    for k in 0..DISPERSIONS.len() {
        columns.push(f64_column(rows, |r| r.input.dispersions[k]));
    }

    if density_profile {
        let mut values = Float32Builder::with_capacity(n * DENSITY_PROFILE_NODES);
        for row in rows {
            values.append_slice(&row.input.density_perturbation);
        }
        let item = Arc::new(Field::new_list_field(DataType::Float32, false));
        columns.push(Arc::new(FixedSizeListArray::try_new(
            item,
            DENSITY_PROFILE_NODES as i32,
            Arc::new(values.finish()),
            None,
        )?));
    }

    let mut status = Int32Builder::with_capacity(n);
    let message_bytes = rows
        .iter()
        .map(|r| r.result.message.as_ref().map_or(0, |m| m.len()))
        .sum();
    let mut message = StringBuilder::with_capacity(n, message_bytes);
    for row in rows {
        status.append_value(status_key(row.result.status));
        message.append_option(row.result.message.as_deref());
    }
    let status_values: ArrayRef = Arc::new(StringArray::from_iter_values(Status::NAMES));
    columns.push(Arc::new(DictionaryArray::try_new(
        status.finish(),
        status_values,
    )?));
    columns.push(Arc::new(message.finish()));

    for (_, get) in CASES_LOAD_F64 {
        columns.push(f64_column(rows, |r| get(&r.result)));
    }
    let mut survivable = BooleanBuilder::with_capacity(n);
    for row in rows {
        survivable.append_value(row.result.survivable);
    }
    columns.push(Arc::new(survivable.finish()));
    for (_, get) in CASES_PEAK_F64 {
        columns.push(f64_column(rows, |r| get(&r.result)));
    }
    for (_, get) in CASES_EVENT_F64 {
        columns.push(opt_f64_column(rows, |r| get(&r.result)));
    }
    columns.push(f64_column(rows, |r| r.result.final_time_s));
    let mut steps = UInt64Builder::with_capacity(n);
    let mut rhs_evals = UInt64Builder::with_capacity(n);
    for row in rows {
        steps.append_value(row.result.steps);
        rhs_evals.append_value(row.result.rhs_evals);
    }
    columns.push(Arc::new(steps.finish()));
    columns.push(Arc::new(rhs_evals.finish()));
    for (_, get) in CASES_HEATING_F64 {
        columns.push(f64_column(rows, |r| get(&r.result)));
    }
    let mut extrapolated = BooleanBuilder::with_capacity(n);
    for row in rows {
        extrapolated.append_value(row.result.heating_extrapolated);
    }
    columns.push(Arc::new(extrapolated.finish()));
    let mut apogee = Float64Builder::with_capacity(n);
    let mut law = Int32Builder::with_capacity(n);
    for row in rows {
        apogee.append_option(row.result.skip_apogee_km);
        law.append_value(guidance_law_key(row.input.guidance_law));
    }
    columns.push(Arc::new(apogee.finish()));
    let law_values: ArrayRef = Arc::new(StringArray::from_iter_values(GuidanceLaw::NAMES));
    columns.push(Arc::new(DictionaryArray::try_new(
        law.finish(),
        law_values,
    )?));
    for (_, get) in CASES_TARGET_F64.iter().chain(&CASES_MISS_F64) {
        columns.push(opt_f64_column(rows, get));
    }
    let mut reversals = UInt32Builder::with_capacity(n);
    let mut gstatus = Int32Builder::with_capacity(n);
    let mut predictions = UInt64Builder::with_capacity(n);
    for row in rows {
        reversals.append_option(row.guidance.map(|g| g.bank_reversals));
        gstatus.append_option(row.guidance.map(|g| guidance_status_key(g.guidance_status)));
        predictions.append_option(row.guidance.map(|g| g.guidance_predictions));
    }
    columns.push(Arc::new(reversals.finish()));
    let gstatus_values: ArrayRef = Arc::new(StringArray::from_iter_values(GuidanceStatus::NAMES));
    columns.push(Arc::new(DictionaryArray::try_new(
        gstatus.finish(),
        gstatus_values,
    )?));
    columns.push(Arc::new(predictions.finish()));
    for (_, get) in CASES_LIMITED_F64 {
        columns.push(opt_f64_column(rows, get));
    }
    for (_, get) in CASES_DYNAMIC_F64 {
        columns.push(f64_column(rows, |r| get(&r.result)));
    }
    for (_, get) in CASES_DEPLOY_F64 {
        columns.push(opt_f64_column(rows, |r| get(&r.result)));
    }
    let mut envelope = BooleanBuilder::with_capacity(n);
    for row in rows {
        envelope.append_option(row.result.drogue_in_envelope);
    }
    columns.push(Arc::new(envelope.finish()));

    Ok(RecordBatch::try_new(schema.clone(), columns)?)
}

fn opt_f64_column(rows: &[CaseRow], get: impl Fn(&CaseRow) -> Option<f64>) -> ArrayRef {
    let mut b = Float64Builder::with_capacity(rows.len());
    for row in rows {
        b.append_option(get(row));
    }
    Arc::new(b.finish())
}

fn f64_column(rows: &[CaseRow], get: impl Fn(&CaseRow) -> f64) -> ArrayRef {
    let mut b = Float64Builder::with_capacity(rows.len());
    for row in rows {
        b.append_value(get(row));
    }
    Arc::new(b.finish())
}

/// The distinct vehicle names of a trajectories part and their dictionary keys.
struct VehicleKeys<'a> {
    keys: HashMap<&'a str, i32>,
    values: ArrayRef,
}

impl<'a> VehicleKeys<'a> {
    fn of(samples: &[TrajectoryRow<'a>]) -> Result<Self> {
        let mut keys = HashMap::new();
        let mut names = Vec::new();
        let mut last: Option<&str> = None;
        for &(_, name, _) in samples {
            if last == Some(name) {
                continue;
            }
            last = Some(name);
            if !keys.contains_key(name) {
                let key = i32::try_from(names.len())
                    .map_err(|_| StoreError::Table("too many vehicle names".into()))?;
                keys.insert(name, key);
                names.push(name);
            }
        }
        Ok(Self {
            keys,
            values: Arc::new(StringArray::from_iter_values(names)),
        })
    }

    fn key(&self, name: &str) -> i32 {
        self.keys[name]
    }
}

fn trajectories_batch(
    schema: &SchemaRef,
    samples: &[TrajectoryRow<'_>],
    vehicles: &VehicleKeys<'_>,
) -> Result<RecordBatch> {
    let n = samples.len();
    let mut case_id = UInt64Builder::with_capacity(n);
    let mut vehicle = Int32Builder::with_capacity(n);
    let mut time_s = Float64Builder::with_capacity(n);
    let mut phase = Int32Builder::with_capacity(n);
    let mut last: Option<(&str, i32)> = None;
    for &(id, name, ref sample) in samples {
        let key = match last {
            Some((previous, key)) if previous == name => key,
            _ => vehicles.key(name),
        };
        last = Some((name, key));
        case_id.append_value(id);
        vehicle.append_value(key);
        time_s.append_value(sample.time_s);
        phase.append_value(phase_key(sample.phase));
    }
    let mut columns: Vec<ArrayRef> = Vec::with_capacity(schema.fields().len());
    columns.push(Arc::new(case_id.finish()));
    columns.push(Arc::new(DictionaryArray::try_new(
        vehicle.finish(),
        vehicles.values.clone(),
    )?));
    columns.push(Arc::new(time_s.finish()));
    let phase_values: ArrayRef = Arc::new(StringArray::from_iter_values(Phase::NAMES));
    columns.push(Arc::new(DictionaryArray::try_new(
        phase.finish(),
        phase_values,
    )?));
    for (_, get) in TRAJECTORY_F64 {
        let mut b = Float64Builder::with_capacity(n);
        for (_, _, sample) in samples {
            b.append_value(get(sample));
        }
        columns.push(Arc::new(b.finish()));
    }
    Ok(RecordBatch::try_new(schema.clone(), columns)?)
}

// ---------------------------------------------------------------------------------------
// Validation, metadata and properties

/// The dictionary values of a `vehicle` column: the names, which must be distinct.
fn vehicle_dictionary_values(vehicle_names: &[String]) -> Result<ArrayRef> {
    ensure!(
        vehicle_names.len() <= usize::from(u16::MAX) + 1,
        "{} vehicles: at most {} fit a vehicle index",
        vehicle_names.len(),
        usize::from(u16::MAX) + 1
    );
    let mut seen = HashSet::with_capacity(vehicle_names.len());
    for name in vehicle_names {
        ensure!(
            seen.insert(name.as_str()),
            "vehicle name {name:?} given twice"
        );
    }
    Ok(Arc::new(StringArray::from_iter_values(vehicle_names)))
}

fn check_vehicle_index(case_id: u64, vehicle_index: u16, vehicle_count: usize) -> Result<()> {
    if usize::from(vehicle_index) >= vehicle_count {
        return Err(StoreError::Table(format!(
            "case {case_id}: vehicle index {vehicle_index} out of range ({vehicle_count} vehicles)"
        )));
    }
    Ok(())
}

/// The metadata of a part: the table name and schema version, then the caller's pairs.
pub(super) fn table_metadata(
    table: &str,
    user: &[(String, String)],
) -> Result<HashMap<String, String>> {
    let mut metadata = HashMap::with_capacity(user.len() + 2);
    metadata.insert(TABLE_KEY.to_owned(), table.to_owned());
    metadata.insert(SCHEMA_VERSION_KEY.to_owned(), SCHEMA_VERSION.to_owned());
    for (key, value) in user {
        ensure!(!key.is_empty(), "empty metadata key");
        ensure!(
            !key.starts_with("ARROW:"),
            "metadata key {key:?} is reserved for the Arrow writer"
        );
        ensure!(
            metadata.insert(key.clone(), value.clone()).is_none(),
            "metadata key {key:?} is reserved or given twice"
        );
    }
    Ok(metadata)
}

fn properties(metadata: &arrow_schema::Metadata) -> WriterProperties {
    let mut kv: Vec<KeyValue> = metadata
        .iter()
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    kv.sort_by(|a, b| a.key.cmp(&b.key));
    let zstd = ZstdLevel::try_new(ZSTD_LEVEL).expect("ZSTD_LEVEL is a valid zstd level");
    let mut builder = WriterProperties::builder()
        .set_compression(Compression::ZSTD(zstd))
        .set_statistics_enabled(EnabledStatistics::Page)
        .set_max_row_group_row_count(Some(MAX_ROW_GROUP_ROWS))
        .set_dictionary_enabled(false)
        .set_created_by(format!("reentry {}", env!("CARGO_PKG_VERSION")))
        .set_key_value_metadata(Some(kv));
    for column in DICTIONARY_ENCODED_COLUMNS {
        builder = builder.set_column_dictionary_enabled(ColumnPath::from(column), true);
    }
    builder.build()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reserved_metadata_keys() {
        let pair = |k: &str| vec![(k.to_owned(), "v".to_owned())];
        assert!(table_metadata("cases", &pair("spec_hash")).is_ok());
        assert!(table_metadata("cases", &pair(TABLE_KEY)).is_err());
        assert!(table_metadata("cases", &pair("ARROW:schema")).is_err());
        assert!(table_metadata("cases", &pair("")).is_err());
        let twice = [pair("a"), pair("a")].concat();
        assert!(table_metadata("cases", &twice).is_err());
    }
}
