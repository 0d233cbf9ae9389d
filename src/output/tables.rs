//! A streaming reader of a campaign's `cases` table, for the commands that summarise or draw
//! a finished campaign (`reentry report`, `reentry plot`) from its Parquet files alone.
//!
//! [`CasesTable::open`] lists the part files of `DIR/cases/` (complete `*.parquet` parts only;
//! the hidden temporary files of a writer in progress are skipped) and reads the campaign's
//! spec from the first part's metadata (key `reentry.spec`), which gives the survivability
//! limit and the design. [`CasesTable::scan`] then reads the parts one at a time, row group by
//! row group, decoding only the columns it needs, and hands each chunk of rows to the caller
//! as plain [`CaseRecord`]s; nothing of the table is kept between chunks. Memory is one
//! chunk ([`CHUNK_ROWS`] rows of a dozen columns, a few MB) whatever the table's size.
//!
//! String columns are read whether they are dictionary-encoded (as `reentry run` writes
//! them) or plain strings (as other tools that rewrite the tables may).

use std::collections::{BTreeMap, HashMap};
use std::fs::{self, File};
use std::path::{Path, PathBuf};

use ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use ::parquet::arrow::ProjectionMask;
use anyhow::{anyhow, bail, ensure, Context, Result};
use arrow_array::cast::AsArray;
use arrow_array::types::{Int32Type, UInt64Type};
use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, UInt64Array};
use arrow_schema::DataType;

use super::parquet::read_part_footer;
use super::schema::STATUS_VALUES;
use crate::campaign::checkpoint::{cases_dir, read_identity, CampaignIdentity};
use crate::campaign::spec::{parse_spec, CampaignSpec, Design};
use crate::kernel::Status;

/// Rows per chunk handed to a scan's callback (the writer's row-group size).
pub const CHUNK_ROWS: usize = 65_536;

/// Metadata key holding the campaign spec's text in every part.
pub const SPEC_KEY: &str = "reentry.spec";
/// Metadata key holding the spec's path (as given to `reentry run`).
pub const SPEC_PATH_KEY: &str = "reentry.spec_path";
/// Metadata key holding the spec hash.
pub const SPEC_HASH_KEY: &str = "reentry.spec_hash";
/// Metadata key holding the campaign name.
pub const CAMPAIGN_KEY: &str = "reentry.campaign";

/// The survivability limit when neither the spec nor anything else gives one (the paper's).
pub const DEFAULT_G_LIMIT: f64 = 9.0;

/// The columns every scan reads.
const BASE_COLUMNS: [&str; 11] = [
    "case_id",
    "vehicle",
    "alpha_deg",
    "gamma_deg",
    "status",
    "survivable",
    "g_max_entry",
    "peak_heat_rate_w_cm2",
    "heat_load_j_cm2",
    "tps_fraction_pct",
    "entry_gamma_deg",
];
/// The splashdown columns, read when a scan asks for them.
const SPLASH_COLUMNS: [&str; 2] = ["splash_latitude_deg", "splash_longitude_deg"];

/// One case, as much of it as reports and figures need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseRecord {
    pub case_id: u64,
    /// Index into [`CasesTable::vehicles`].
    pub vehicle: u16,
    pub alpha_deg: f64,
    pub gamma_deg: f64,
    pub entry_gamma_deg: f64,
    pub status: Status,
    pub survivable: bool,
    pub g_max_entry: f64,
    pub peak_heat_rate_w_cm2: f64,
    pub heat_load_j_cm2: f64,
    pub tps_fraction_pct: f64,
    /// Splashdown point (None unless landed, or when the scan did not ask for it).
    pub splash_latitude_deg: Option<f64>,
    pub splash_longitude_deg: Option<f64>,
}

/// A campaign's `cases` table on disk, opened for scanning.
#[derive(Debug)]
pub struct CasesTable {
    pub dir: PathBuf,
    /// The complete part files, sorted by name.
    pub parts: Vec<PathBuf>,
    /// Key-value metadata of the first part.
    pub metadata: BTreeMap<String, String>,
    /// The spec the campaign was run with, parsed from the metadata (None if absent or no
    /// longer valid).
    pub spec: Option<CampaignSpec>,
    /// Why the spec could not be used, if it could not.
    pub spec_problem: Option<String>,
    /// `DIR/campaign.json`, if present (expected case count, vehicle order).
    pub identity: Option<CampaignIdentity>,
    /// Vehicle names: the spec's order first, then any other name in order of appearance.
    pub vehicles: Vec<String>,
}

/// What a scan saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ScanStats {
    pub parts: usize,
    pub rows: u64,
}

impl CasesTable {
    /// Opens the `cases` table of campaign directory `dir`. Fails if `DIR/cases/` holds no
    /// complete part.
    pub fn open(dir: &Path) -> Result<Self> {
        let cases = cases_dir(dir);
        let entries = fs::read_dir(&cases).with_context(|| {
            format!(
                "{} has no cases table ({} is missing); is it a campaign output directory?",
                dir.display(),
                cases.display()
            )
        })?;
        let mut parts = Vec::new();
        for entry in entries {
            let entry = entry.with_context(|| format!("listing {}", cases.display()))?;
            let name = entry.file_name();
            let Some(name) = name.to_str() else { continue };
            if name.starts_with('.') || !name.ends_with(".parquet") {
                continue;
            }
            if entry.file_type()?.is_file() {
                parts.push(entry.path());
            }
        }
        parts.sort();
        ensure!(
            !parts.is_empty(),
            "{} holds no finished part file (*.parquet): run the campaign first",
            cases.display()
        );
        let metadata = read_part_footer(&parts[0])?.metadata;
        let (spec, spec_problem) = match metadata.get(SPEC_KEY) {
            None => (None, Some(format!("no `{SPEC_KEY}` in the part metadata"))),
            Some(text) => {
                let path = metadata
                    .get(SPEC_PATH_KEY)
                    .map_or_else(|| PathBuf::from("spec.toml"), PathBuf::from);
                match parse_spec(text, &path) {
                    Ok(spec) => (Some(spec), None),
                    Err(e) => (None, Some(format!("the stored spec no longer parses: {e}"))),
                }
            }
        };
        let identity = read_identity(dir).ok().flatten();
        let mut vehicles: Vec<String> = match (&spec, &identity) {
            (Some(s), _) => s.vehicles.iter().map(|v| v.name.clone()).collect(),
            (None, Some(id)) => id.vehicles.clone(),
            (None, None) => Vec::new(),
        };
        vehicles.dedup();
        Ok(Self {
            dir: dir.to_path_buf(),
            parts,
            metadata,
            spec,
            spec_problem,
            identity,
            vehicles,
        })
    }

    /// The survivability limit on `g_max_entry`: the spec's `limits.g_limit`, else 9 g.
    pub fn g_limit(&self) -> f64 {
        self.spec
            .as_ref()
            .map_or(DEFAULT_G_LIMIT, |s| s.kernel.g_limit)
    }

    /// True for a full-factorial grid design (figures then treat the design values as
    /// levels); false for sampling designs or when the spec is unknown.
    pub fn is_grid(&self) -> bool {
        self.spec.as_ref().is_some_and(|s| s.design == Design::Grid)
    }

    /// True when cases are drawn at random: a sampling design, or any dispersion.
    pub fn is_dispersed(&self) -> bool {
        self.spec
            .as_ref()
            .is_none_or(|s| s.design != Design::Grid || s.dispersions.any())
    }

    /// The campaign's name (from the metadata, else the directory's name).
    pub fn campaign_name(&self) -> String {
        self.metadata.get(CAMPAIGN_KEY).cloned().unwrap_or_else(|| {
            self.dir
                .file_name()
                .map_or_else(|| "campaign".into(), |n| n.to_string_lossy().into_owned())
        })
    }

    /// Reads every part, one row group at a time, and calls `f` with each chunk of rows (at
    /// most [`CHUNK_ROWS`]). `splash` also reads the splashdown point. Vehicle names not in
    /// [`vehicles`](Self::vehicles) are appended to it as they appear. Fails on a part of
    /// another campaign (different spec hash) or with a missing or mistyped column.
    pub fn scan(
        &mut self,
        splash: bool,
        mut f: impl FnMut(&[CaseRecord], &[String]) -> Result<()>,
    ) -> Result<ScanStats> {
        let mut stats = ScanStats::default();
        let hash = self.metadata.get(SPEC_HASH_KEY).cloned();
        let mut records = Vec::with_capacity(CHUNK_ROWS);
        let parts = self.parts.clone();
        for part in &parts {
            let mut read = || -> Result<()> {
                let file = File::open(part)?;
                let builder = ParquetRecordBatchReaderBuilder::try_new(file)?;
                let part_hash = builder
                    .metadata()
                    .file_metadata()
                    .key_value_metadata()
                    .and_then(|kv| kv.iter().find(|kv| kv.key == SPEC_HASH_KEY))
                    .and_then(|kv| kv.value.clone());
                ensure!(
                    part_hash == hash,
                    "this part belongs to another campaign (spec hash {:?}, the first part's is {:?})",
                    part_hash,
                    hash
                );
                let schema = builder.schema().clone();
                let mut wanted: Vec<&str> = BASE_COLUMNS.to_vec();
                if splash {
                    wanted.extend(SPLASH_COLUMNS);
                }
                let mut roots = Vec::with_capacity(wanted.len());
                for name in &wanted {
                    let index = schema
                        .index_of(name)
                        .map_err(|_| anyhow!("no column `{name}`"))?;
                    roots.push(index);
                }
                let mask = ProjectionMask::roots(builder.parquet_schema(), roots);
                let reader = builder
                    .with_projection(mask)
                    .with_batch_size(CHUNK_ROWS)
                    .build()?;
                for batch in reader {
                    let batch = batch?;
                    records.clear();
                    self.decode(&batch, splash, &mut records)?;
                    stats.rows += records.len() as u64;
                    f(&records, &self.vehicles)?;
                }
                Ok(())
            };
            read().with_context(|| format!("reading {}", part.display()))?;
            stats.parts += 1;
        }
        Ok(stats)
    }

    fn decode(
        &mut self,
        batch: &RecordBatch,
        splash: bool,
        out: &mut Vec<CaseRecord>,
    ) -> Result<()> {
        let n = batch.num_rows();
        let case_id = u64_column(batch, "case_id")?;
        let vehicle = self.vehicle_indices(column(batch, "vehicle")?)?;
        let status = status_codes(column(batch, "status")?)?;
        let survivable = bool_column(batch, "survivable")?;
        let alpha = f64_column(batch, "alpha_deg")?;
        let gamma = f64_column(batch, "gamma_deg")?;
        let entry_gamma = f64_column(batch, "entry_gamma_deg")?;
        let g = f64_column(batch, "g_max_entry")?;
        let q = f64_column(batch, "peak_heat_rate_w_cm2")?;
        let heat = f64_column(batch, "heat_load_j_cm2")?;
        let tps = f64_column(batch, "tps_fraction_pct")?;
        let (lat, lon) = if splash {
            (
                Some(nullable_f64_column(batch, "splash_latitude_deg")?),
                Some(nullable_f64_column(batch, "splash_longitude_deg")?),
            )
        } else {
            (None, None)
        };
        let opt =
            |a: Option<&Float64Array>, i: usize| a.filter(|a| a.is_valid(i)).map(|a| a.value(i));
        out.reserve(n);
        for i in 0..n {
            out.push(CaseRecord {
                case_id: case_id.value(i),
                vehicle: vehicle[i],
                alpha_deg: alpha.value(i),
                gamma_deg: gamma.value(i),
                entry_gamma_deg: entry_gamma.value(i),
                status: status[i],
                survivable: survivable.value(i),
                g_max_entry: g.value(i),
                peak_heat_rate_w_cm2: q.value(i),
                heat_load_j_cm2: heat.value(i),
                tps_fraction_pct: tps.value(i),
                splash_latitude_deg: opt(lat, i),
                splash_longitude_deg: opt(lon, i),
            });
        }
        Ok(())
    }

    /// Index of each row's vehicle in `self.vehicles` (appending unseen names).
    fn vehicle_indices(&mut self, array: &ArrayRef) -> Result<Vec<u16>> {
        let mut index_of = |name: &str| -> Result<u16> {
            if let Some(i) = self.vehicles.iter().position(|v| v == name) {
                return Ok(i as u16);
            }
            ensure!(
                self.vehicles.len() < usize::from(u16::MAX),
                "too many vehicles"
            );
            self.vehicles.push(name.to_owned());
            Ok((self.vehicles.len() - 1) as u16)
        };
        map_strings(array, "vehicle", &mut index_of)
    }
}

/// Maps every value of a string column (dictionary or plain) through `f`, calling `f` once
/// per distinct dictionary value.
fn map_strings<T: Copy>(
    array: &ArrayRef,
    name: &str,
    f: &mut impl FnMut(&str) -> Result<T>,
) -> Result<Vec<T>> {
    ensure!(array.null_count() == 0, "column `{name}` has nulls");
    match array.data_type() {
        DataType::Dictionary(key, value)
            if **key == DataType::Int32 && **value == DataType::Utf8 =>
        {
            let dict = array.as_dictionary::<Int32Type>();
            let values = dict.values().as_string::<i32>();
            let mapped: Vec<T> = (0..values.len())
                .map(|i| f(values.value(i)))
                .collect::<Result<_>>()?;
            dict.keys()
                .values()
                .iter()
                .map(|&k| {
                    mapped
                        .get(k as usize)
                        .copied()
                        .ok_or_else(|| anyhow!("column `{name}`: dictionary key {k} out of range"))
                })
                .collect()
        }
        DataType::Utf8 => {
            let strings = array.as_string::<i32>();
            let mut cache: HashMap<&str, T> = HashMap::new();
            (0..strings.len())
                .map(|i| {
                    let s = strings.value(i);
                    if let Some(&v) = cache.get(s) {
                        return Ok(v);
                    }
                    let v = f(s)?;
                    cache.insert(s, v);
                    Ok(v)
                })
                .collect()
        }
        DataType::LargeUtf8 => {
            let strings = array.as_string::<i64>();
            (0..strings.len()).map(|i| f(strings.value(i))).collect()
        }
        other => bail!("column `{name}` has type {other}, expected strings"),
    }
}

fn status_codes(array: &ArrayRef) -> Result<Vec<Status>> {
    map_strings(array, "status", &mut |s| {
        let i = STATUS_VALUES
            .iter()
            .position(|v| *v == s)
            .ok_or_else(|| anyhow!("unknown status {s:?}"))?;
        Ok(Status::ALL
            .into_iter()
            .find(|st| st.as_str() == STATUS_VALUES[i])
            .expect("STATUS_VALUES are the kernel's names"))
    })
}

fn column<'a>(batch: &'a RecordBatch, name: &str) -> Result<&'a ArrayRef> {
    batch
        .column_by_name(name)
        .ok_or_else(|| anyhow!("no column `{name}`"))
}

/// A non-null Float64 column.
fn f64_column<'a>(batch: &'a RecordBatch, name: &str) -> Result<&'a Float64Array> {
    let a = nullable_f64_column(batch, name)?;
    ensure!(a.null_count() == 0, "column `{name}` has nulls");
    Ok(a)
}

fn nullable_f64_column<'a>(batch: &'a RecordBatch, name: &str) -> Result<&'a Float64Array> {
    column(batch, name)?
        .as_any()
        .downcast_ref::<Float64Array>()
        .ok_or_else(|| anyhow!("column `{name}` is not Float64"))
}

fn u64_column<'a>(batch: &'a RecordBatch, name: &str) -> Result<&'a UInt64Array> {
    let a = column(batch, name)?;
    ensure!(a.null_count() == 0, "column `{name}` has nulls");
    a.as_primitive_opt::<UInt64Type>()
        .ok_or_else(|| anyhow!("column `{name}` is not UInt64"))
}

fn bool_column<'a>(batch: &'a RecordBatch, name: &str) -> Result<&'a BooleanArray> {
    let a = column(batch, name)?;
    ensure!(a.null_count() == 0, "column `{name}` has nulls");
    a.as_any()
        .downcast_ref::<BooleanArray>()
        .ok_or_else(|| anyhow!("column `{name}` is not Boolean"))
}
