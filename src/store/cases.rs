//! The one typed reader of the `cases` table, for verification and for the commands that
//! summarise or draw a campaign (`reentry report`, `reentry plot`).
//!
//! [`scan_part`] reads one part row group by row group, decoding only the columns asked for,
//! and hands each chunk to the caller as plain [`CaseRecord`]s. [`CasesTable::open`] goes
//! through the store's verification ([`super::status::inspect`]) and keeps only the verified
//! parts: a summary of a directory that `reentry status` would not call complete is refused
//! unless asked for explicitly. Memory is one chunk ([`CHUNK_ROWS`] rows) whatever the size.
//!
//! Columns are read whatever encoding another tool gave them: strings as dictionaries with
//! any integer key or as plain (large, view) strings, integers as UInt64 or non-negative
//! Int64. A column of another type is an error naming it, never a panic.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use ::parquet::arrow::ProjectionMask;
use arrow_array::{Array, Float64Array, RecordBatch};

use super::columns::{
    bool_column, column, f64_column, has_null_type, map_nullable_strings, map_strings,
    nullable_f64_column, nullable_u64_values, u64_values,
};
use super::error::{ensure_table as ensure, table_err, Context, Result, StoreError};
use super::fsio;
use super::identity::CampaignIdentity;
use super::parquet::read_part_footer;
use super::status::{inspect, CampaignStatus, Verdict};
use crate::campaign::spec::{parse_spec, CampaignSpec, Design};
use crate::guidance::{GuidanceLaw, GuidanceStatus};
use crate::kernel::{KernelSettings, Status};

/// Rows per chunk handed to a scan's callback (the writer's row-group size).
pub const CHUNK_ROWS: usize = 65_536;

/// Metadata key holding the campaign spec's text in every part.
pub(crate) const SPEC_KEY: &str = "reentry.spec";
/// Metadata key holding the spec's path (as given to `reentry run`).
pub(crate) const SPEC_PATH_KEY: &str = "reentry.spec_path";
/// Metadata key holding the spec hash.
pub(crate) const SPEC_HASH_KEY: &str = "reentry.spec_hash";
/// Metadata key holding the campaign name.
pub(crate) const CAMPAIGN_KEY: &str = "reentry.campaign";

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
/// The guidance columns (schema version 3), read by every scan: the nullable Float64 ones,
/// then the rest.
const GUIDANCE_F64: [&str; 7] = [
    "target_downrange_km",
    "target_crossrange_km",
    "target_latitude_deg",
    "target_longitude_deg",
    "miss_km",
    "miss_downrange_km",
    "miss_crossrange_km",
];
const GUIDANCE_OTHER: [&str; 4] = [
    "bank_reversals",
    "guidance_status",
    "guidance_law",
    "guidance_predictions",
];
/// The splashdown columns, read when a scan asks for them.
const SPLASH_COLUMNS: [&str; 2] = ["splash_latitude_deg", "splash_longitude_deg"];

/// One case, as much of it as verification, reports and figures need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseRecord {
    pub case_id: u64,
    /// Index into the campaign's vehicle list.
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
    /// What a guided case adds (None when unguided).
    pub guided: Option<GuidedRecord>,
}

/// A guided case's target and miss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidedRecord {
    /// Design target along the entry track (None for a point target).
    pub target_downrange_km: Option<f64>,
    pub target_crossrange_km: Option<f64>,
    pub target_latitude_deg: f64,
    pub target_longitude_deg: f64,
    /// None unless landed; the miss along (positive long) and across (positive right) the
    /// entry-to-target track.
    pub miss_km: Option<f64>,
    pub miss_downrange_km: Option<f64>,
    pub miss_crossrange_km: Option<f64>,
    pub bank_reversals: u64,
    pub status: GuidanceStatus,
    pub law: GuidanceLaw,
    /// Predictions the law made (its cost beyond the flight; 0 for apollo and terminal-point).
    pub predictions: u64,
}

impl From<&crate::campaign::row::CaseRow> for CaseRecord {
    fn from(r: &crate::campaign::row::CaseRow) -> Self {
        let (i, o) = (&r.input, &r.result);
        Self {
            case_id: i.case_id,
            vehicle: i.vehicle_index,
            alpha_deg: i.alpha_deg,
            gamma_deg: i.gamma_deg,
            entry_gamma_deg: i.entry_gamma_deg,
            status: o.status,
            survivable: o.survivable,
            g_max_entry: o.g_max_entry,
            peak_heat_rate_w_cm2: o.peak_heat_rate_w_cm2,
            heat_load_j_cm2: o.heat_load_j_cm2,
            tps_fraction_pct: o.tps_fraction_pct,
            splash_latitude_deg: o.splash_latitude_deg,
            splash_longitude_deg: o.splash_longitude_deg,
            guided: r.guidance.map(|g| GuidedRecord {
                target_downrange_km: i.target_downrange_km,
                target_crossrange_km: i.target_crossrange_km,
                target_latitude_deg: g.target_latitude_deg,
                target_longitude_deg: g.target_longitude_deg,
                miss_km: g.miss_km,
                miss_downrange_km: g.miss_downrange_km,
                miss_crossrange_km: g.miss_crossrange_km,
                bank_reversals: u64::from(g.bank_reversals),
                status: g.guidance_status,
                law: i.guidance_law,
                predictions: g.guidance_predictions,
            }),
        }
    }
}

/// Reads the part at `path`, calling `f` with each chunk of at most [`CHUNK_ROWS`] rows.
/// `vehicles` is the campaign's vehicle list; a row naming another vehicle is an error.
/// `splash` also reads the splashdown point. Returns the row count.
pub fn scan_part(
    path: &Path,
    vehicles: &[String],
    splash: bool,
    mut f: impl FnMut(&[CaseRecord]) -> Result<()>,
) -> Result<u64> {
    let mut read = || -> Result<u64> {
        let file = fsio::open_regular(path)
            .map_err(|e| StoreError::io("opening", path, e))?
            .ok_or_else(|| table_err!("missing"))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file)?;
        let schema = builder.schema().clone();
        let mut wanted: Vec<&str> = BASE_COLUMNS.to_vec();
        wanted.extend(GUIDANCE_F64);
        wanted.extend(GUIDANCE_OTHER);
        if splash {
            wanted.extend(SPLASH_COLUMNS);
        }
        let mut roots = Vec::with_capacity(wanted.len());
        for name in &wanted {
            let index = schema
                .index_of(name)
                .map_err(|_| table_err!("no column `{name}`"))?;
            // A column another tool wrote as all-null of type Null (pandas does, for a
            // column with no value): the guidance columns may be all null, so such a one
            // is left out and read as nulls; any other is refused (never handed to the
            // Parquet reader, which cannot decode it).
            if has_null_type(schema.field(index).data_type()) {
                ensure!(
                    GUIDANCE_F64.contains(name) || GUIDANCE_OTHER.contains(name),
                    "column `{name}` has type Null"
                );
                continue;
            }
            roots.push(index);
        }
        let mask = ProjectionMask::roots(builder.parquet_schema(), roots);
        let reader = builder
            .with_projection(mask)
            .with_batch_size(CHUNK_ROWS)
            .build()?;
        let mut records = Vec::with_capacity(CHUNK_ROWS);
        let mut rows = 0u64;
        for batch in reader {
            let batch = batch?;
            records.clear();
            decode(&batch, vehicles, splash, &mut records)?;
            rows += records.len() as u64;
            f(&records)?;
        }
        Ok(rows)
    };
    read().with_context(|| format!("reading {}", path.display()))
}

/// Calls `f` with the `case_id` column of the part at `path`, chunk by chunk.
pub(crate) fn scan_case_ids(path: &Path, mut f: impl FnMut(&[u64]) -> Result<()>) -> Result<()> {
    let mut read = || -> Result<()> {
        let file = fsio::open_regular(path)
            .map_err(|e| StoreError::io("opening", path, e))?
            .ok_or_else(|| table_err!("missing"))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file)?;
        let index = builder
            .schema()
            .index_of("case_id")
            .map_err(|_| table_err!("no column `case_id`"))?;
        let mask = ProjectionMask::roots(builder.parquet_schema(), [index]);
        let reader = builder
            .with_projection(mask)
            .with_batch_size(CHUNK_ROWS)
            .build()?;
        for batch in reader {
            let batch = batch?;
            f(&u64_values(column(&batch, "case_id")?, "case_id")?)?;
        }
        Ok(())
    };
    read().with_context(|| format!("reading {}", path.display()))
}

fn decode(
    batch: &RecordBatch,
    vehicles: &[String],
    splash: bool,
    out: &mut Vec<CaseRecord>,
) -> Result<()> {
    let n = batch.num_rows();
    let case_id = u64_values(column(batch, "case_id")?, "case_id")?;
    let vehicle = map_strings(column(batch, "vehicle")?, "vehicle", &mut |name| {
        vehicles
            .iter()
            .position(|v| v == name)
            .map(|i| i as u16)
            .ok_or_else(|| table_err!("vehicle {name:?} is not one of the campaign's"))
    })?;
    let status = map_strings(column(batch, "status")?, "status", &mut |s| {
        s.parse::<Status>()
            .map_err(|_| table_err!("unknown status {s:?}"))
    })?;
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
    let opt = |a: Option<&Float64Array>, i: usize| a.filter(|a| a.is_valid(i)).map(|a| a.value(i));
    // Guidance columns left out of the read (all-null, see `scan_part`) read as nulls.
    let guidance_status = match batch.column_by_name("guidance_status") {
        Some(c) => map_nullable_strings(c, "guidance_status", &mut |s| {
            s.parse::<GuidanceStatus>()
                .map_err(|_| table_err!("unknown guidance status {s:?}"))
        })?,
        None => vec![None; n],
    };
    let [down, cross, tlat, tlon, miss, miss_down, miss_cross] = GUIDANCE_F64.map(|name| {
        batch
            .column_by_name(name)
            .map(|_| nullable_f64_column(batch, name))
            .transpose()
    });
    let (down, cross, tlat, tlon, miss) = (down?, cross?, tlat?, tlon?, miss?);
    let (miss_down, miss_cross) = (miss_down?, miss_cross?);
    let reversals = match batch.column_by_name("bank_reversals") {
        Some(c) => nullable_u64_values(c, "bank_reversals")?,
        None => vec![None; n],
    };
    let predictions = match batch.column_by_name("guidance_predictions") {
        Some(c) => nullable_u64_values(c, "guidance_predictions")?,
        None => vec![None; n],
    };
    let law = match batch.column_by_name("guidance_law") {
        Some(c) => map_nullable_strings(c, "guidance_law", &mut |s| {
            s.parse::<GuidanceLaw>()
                .map_err(|_| table_err!("unknown guidance law {s:?}"))
        })?,
        None => vec![None; n],
    };
    // NaN where another tool turned a null into one (the store writes none).
    let num = |a: Option<&Float64Array>, i: usize| opt(a, i).filter(|x| !x.is_nan());
    let guided = |i: usize| -> Result<Option<GuidedRecord>> {
        let Some(status) = guidance_status[i] else {
            return Ok(None);
        };
        let (Some(lat), Some(lon)) = (num(tlat, i), num(tlon, i)) else {
            return Err(table_err!("a guided row without its target"));
        };
        Ok(Some(GuidedRecord {
            target_downrange_km: num(down, i),
            target_crossrange_km: num(cross, i),
            target_latitude_deg: lat,
            target_longitude_deg: lon,
            miss_km: num(miss, i),
            miss_downrange_km: num(miss_down, i),
            miss_crossrange_km: num(miss_cross, i),
            bank_reversals: reversals[i].unwrap_or(0),
            status,
            law: law[i].ok_or_else(|| table_err!("a guided row without its law"))?,
            predictions: predictions[i].unwrap_or(0),
        }))
    };
    out.reserve(n);
    for i in 0..n {
        out.push(CaseRecord {
            case_id: case_id[i],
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
            guided: guided(i)?,
        });
    }
    Ok(())
}

/// A campaign's verified `cases` table, opened for scanning.
#[derive(Debug)]
pub struct CasesTable {
    pub dir: PathBuf,
    /// The verified part files, in batch order.
    pub parts: Vec<PathBuf>,
    /// Key-value metadata of the first part.
    pub metadata: BTreeMap<String, String>,
    /// The spec the campaign was run with, parsed from the metadata (None if it no longer
    /// parses).
    pub spec: Option<CampaignSpec>,
    /// Why the spec could not be used, if it could not.
    pub spec_problem: Option<String>,
    pub identity: CampaignIdentity,
    /// The campaign's vehicles, in its order.
    pub vehicles: Vec<String>,
    /// What the store found (the verdict, what is missing).
    pub status: CampaignStatus,
}

/// What a scan saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ScanStats {
    pub parts: usize,
    pub rows: u64,
}

impl CasesTable {
    /// Opens the verified `cases` table of campaign directory `dir`. A directory that
    /// `reentry status` would not call complete is refused ([`StoreError::Incomplete`])
    /// unless `allow_incomplete`, and then only its verified parts are read.
    pub fn open(dir: &Path, allow_incomplete: bool) -> Result<Self> {
        let status = inspect(dir, None)?;
        if status.verdict == Verdict::Incomplete && !allow_incomplete {
            return Err(StoreError::Incomplete {
                dir: dir.to_path_buf(),
                what: status.missing_summary(),
            });
        }
        let parts = status.verified_parts();
        ensure!(
            !parts.is_empty(),
            "{} holds no verified part file: run the campaign first",
            dir.display()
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
        let identity = status.campaign.clone();
        Ok(Self {
            dir: dir.to_path_buf(),
            parts,
            metadata,
            spec,
            spec_problem,
            vehicles: identity.vehicles.clone(),
            identity,
            status,
        })
    }

    /// The survivability limit on `g_max_entry`: the spec's `limits.g_limit`, else the
    /// kernel's default.
    pub fn g_limit(&self) -> f64 {
        self.spec
            .as_ref()
            .map_or(KernelSettings::default().g_limit, |s| s.kernel.g_limit)
    }

    /// True for a full-factorial grid design (figures then treat the design values as
    /// levels); false for sampling designs or when the spec is unknown.
    pub(crate) fn is_grid(&self) -> bool {
        self.spec.as_ref().is_some_and(|s| s.design == Design::Grid)
    }

    /// True when cases are drawn at random: a sampling design, or any dispersion.
    pub(crate) fn is_dispersed(&self) -> bool {
        self.spec
            .as_ref()
            .is_none_or(|s| s.design != Design::Grid || s.dispersions.any())
    }

    /// The campaign's name.
    pub(crate) fn campaign_name(&self) -> String {
        self.identity.name.clone()
    }

    /// Reads every verified part, one row group at a time, and calls `f` with each chunk of
    /// rows and the vehicle names. `splash` also reads the splashdown point.
    pub fn scan(
        &self,
        splash: bool,
        mut f: impl FnMut(&[CaseRecord], &[String]) -> Result<()>,
    ) -> Result<ScanStats> {
        let mut stats = ScanStats::default();
        for part in &self.parts {
            stats.rows += scan_part(part, &self.vehicles, splash, |rows| f(rows, &self.vehicles))?;
            stats.parts += 1;
        }
        Ok(stats)
    }
}
