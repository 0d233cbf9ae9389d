//! `DIR/guidance-reference.parquet`: the references of a campaign flying `terminal-point`, and
//! its record `DIR/manifests/guidance-reference.json` (the spec's hash, the number of
//! references, the file's size and XXH3 digest).
//!
//! The references are a pure function of the spec, so the file is verified like every part:
//! `status` names it when its bytes are not those recorded (exit 4), `report` and `plot`
//! refuse the directory, and `run` moves whatever is there to `quarantine/` and writes it
//! again. A verified file is read back instead of computing the references again (20–25 s per
//! 1,000 targets): its flight columns are in SI units, so the tables read back are the ones
//! computed, bit for bit, and a resumed or sharded run flies exactly the cases of a single one.
//!
//! Shards of one array job prepare the file one at a time (an exclusive lock,
//! `locks/guidance-reference`), so the file and its record are always written together.

use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, StringBuilder, UInt32Builder, UInt64Builder,
};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field};
use serde::{Deserialize, Serialize};

use super::columns::Table;
use super::error::{Result, StoreError};
use super::fsio::{self, Digest, Kind};
use super::identity::CampaignIdentity;
use super::journal::manifests_dir;
use super::parquet::{read_part_footer, table_metadata, write_parquet};
use super::schema::TABLE_KEY;
use crate::campaign::expand::Expansion;
use crate::campaign::progress::Cancel;
use crate::campaign::references::{ReferenceTable, References};
use crate::campaign::spec::CampaignSpec;
use crate::guidance::terminal_point::{ReferenceError, ReferenceRow};
use crate::guidance::TerminalPointReference;

/// File name of the terminal-point references of a campaign, in its output directory.
pub const REFERENCE_FILE: &str = "guidance-reference.parquet";
/// Table name of [`REFERENCE_FILE`].
pub(crate) const REFERENCE_TABLE: &str = "guidance_reference";
/// The record is a few hundred bytes; anything much larger is not ours.
const MAX_RECORD_BYTES: u64 = 1 << 16;

/// The per-velocity columns of [`REFERENCE_FILE`], in SI units (the law flies them as read).
pub(crate) const REFERENCE_ROW_COLUMNS: [&str; 9] = [
    "velocity_m_s",
    "time_s",
    "altitude_m",
    "range_to_go_m",
    "drag_m_s2",
    "altitude_rate_m_s",
    "f1_m_per_m_s2",
    "f2_m_per_m_s",
    "f3_m",
];

/// What [`REFERENCE_FILE`] holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceRecord {
    pub spec_hash: String,
    pub references: u64,
    pub file: Digest,
}

pub(crate) fn reference_path(dir: &Path) -> PathBuf {
    dir.join(REFERENCE_FILE)
}

pub(crate) fn record_path(dir: &Path) -> PathBuf {
    manifests_dir(dir).join("guidance-reference.json")
}

/// Whether [`REFERENCE_FILE`] is the one recorded for this campaign: Ok, or why not.
pub fn check(dir: &Path, id: &CampaignIdentity) -> std::result::Result<ReferenceRecord, String> {
    let rp = record_path(dir);
    let rec: ReferenceRecord =
        match fsio::read_small(&rp, MAX_RECORD_BYTES) {
            Ok(Some(bytes)) => fsio::from_checksummed_json(&bytes)
                .map_err(|e| format!("its record manifests/guidance-reference.json: {e}"))?,
            Ok(None) => return Err(
                "no record of it (manifests/guidance-reference.json): not written yet, or by a \
                 run killed before it finished"
                    .into(),
            ),
            Err(e) => return Err(format!("its record manifests/guidance-reference.json: {e}")),
        };
    if rec.spec_hash != id.spec_hash {
        return Err("its record belongs to another spec".into());
    }
    let path = reference_path(dir);
    let file = match fsio::open_regular(&path) {
        Ok(Some(f)) => f,
        Ok(None) => return Err("missing".into()),
        Err(e) => return Err(e.to_string()),
    };
    let got = fsio::digest_file(&file).map_err(|e| e.to_string())?;
    if got.bytes != rec.file.bytes {
        return Err(format!(
            "{} bytes, {} recorded when it was written",
            got.bytes, rec.file.bytes
        ));
    }
    if got != rec.file {
        return Err("its bytes are not those recorded when it was written".into());
    }
    Ok(rec)
}

/// The references the file holds, if it verifies and is this campaign's: per reference, the
/// (vehicle index, design index) of its first design point and its table.
fn read_verified(
    dir: &Path,
    id: &CampaignIdentity,
) -> std::result::Result<Vec<(u16, u64, ReferenceTable)>, String> {
    let rec = check(dir, id)?;
    let path = reference_path(dir);
    let footer = read_part_footer(&path).map_err(|e| e.to_string())?;
    let table = footer.metadata.get(TABLE_KEY).map(String::as_str);
    if table != Some(REFERENCE_TABLE) {
        return Err(format!("it is not a {REFERENCE_TABLE} table ({table:?})"));
    }
    let stored = decode(&path, &id.vehicles).map_err(|e| e.to_string())?;
    if stored.len() as u64 != rec.references {
        return Err(format!(
            "it holds {} references, its record {}",
            stored.len(),
            rec.references
        ));
    }
    Ok(stored)
}

fn decode(path: &Path, vehicles: &[String]) -> Result<Vec<(u16, u64, ReferenceTable)>> {
    let t = Table::read(path)?;
    let bad = |why: String| StoreError::format(path, why);
    let ids = t.u64s("reference_id")?;
    let names = t.strings("vehicle")?;
    let design = t.u64s("design_index")?;
    let head: Vec<Vec<Option<f64>>> = ["bank_ref_deg", "lift_drag_ref", "target_range_m"]
        .iter()
        .chain(&["reference_range_m"])
        .map(|c| t.f64s(c))
        .collect::<Result<_>>()?;
    let skip = t.opt_bools("skip_planned")?;
    let message = t.opt_strings("message")?;
    let cols: Vec<Vec<Option<f64>>> = REFERENCE_ROW_COLUMNS
        .iter()
        .map(|c| t.f64s(c))
        .collect::<Result<_>>()?;
    let mut out: Vec<(u16, u64, ReferenceTable)> = Vec::new();
    for i in 0..ids.len() {
        let rid = ids[i];
        let vehicle = vehicles
            .iter()
            .position(|v| *v == names[i])
            .ok_or_else(|| {
                bad(format!(
                    "row {i}: vehicle `{}` is not the campaign's",
                    names[i]
                ))
            })?;
        if rid != out.len() as u64 && rid + 1 != out.len() as u64 {
            return Err(bad(format!("row {i}: reference {rid} out of order")));
        }
        if rid == out.len() as u64 {
            let table = match &message[i] {
                Some(m) => Err(reference_error(m)
                    .ok_or_else(|| bad(format!("row {i}: unknown reference error `{m}`")))?),
                None => {
                    let h = |k: usize| {
                        head[k][i].ok_or_else(|| bad(format!("row {i}: a null reference")))
                    };
                    Ok(TerminalPointReference {
                        bank_rad: h(0)?.to_radians(),
                        lift_drag_ref: h(1)?,
                        target_range_m: h(2)?,
                        reference_range_m: h(3)?,
                        skip: skip[i].ok_or_else(|| bad(format!("row {i}: null skip_planned")))?,
                        rows: Vec::new(),
                    })
                }
            };
            out.push((vehicle as u16, design[i], table));
        }
        let (v, d, table) = out.last_mut().expect("pushed above");
        if (*v, *d) != (vehicle as u16, design[i]) {
            return Err(bad(format!(
                "row {i}: reference {rid} changes its design point"
            )));
        }
        if let Ok(r) = table {
            let c = |k: usize| cols[k][i].ok_or_else(|| bad(format!("row {i}: a null value")));
            r.rows.push(ReferenceRow {
                velocity_m_s: c(0)?,
                time_s: c(1)?,
                altitude_m: c(2)?,
                range_to_go_m: c(3)?,
                drag_m_s2: c(4)?,
                altitude_rate_m_s: c(5)?,
                f1_m_per_m_s2: c(6)?,
                f2_m_per_m_s: c(7)?,
                f3_m: c(8)?,
            });
        }
    }
    Ok(out)
}

/// The error a failed reference's message names.
fn reference_error(message: &str) -> Option<ReferenceError> {
    [ReferenceError::NothingLands, ReferenceError::NotFinite]
        .into_iter()
        .find(|e| e.to_string() == message)
}

/// Gives `exp` the references stored in `dir` when the file verifies and is this campaign's
/// (true); reads only, whatever the file's state.
pub fn load(dir: &Path, spec: &CampaignSpec, id: &CampaignIdentity, exp: &Expansion<'_>) -> bool {
    if !id.guidance_reference {
        return false;
    }
    match read_verified(dir, id)
        .ok()
        .and_then(|stored| References::from_stored(spec, exp, stored))
    {
        Some(refs) => exp.provide_references(refs),
        None => false,
    }
}

/// Makes `dir`'s references those of `spec` and gives them to `exp`: the stored file when it
/// verifies (returns `Some(true)`), else computed, with whatever stood in the file's place
/// moved to `quarantine/` and the file and its record written anew (`Some(false)`; `repairs`
/// hears what was moved). None when `cancel` was set while they were computed (nothing is
/// moved or written then). Nothing to do when no law is the terminal-point law.
pub fn prepare(
    dir: &Path,
    spec: &CampaignSpec,
    id: &CampaignIdentity,
    exp: &Expansion<'_>,
    metadata: &[(String, String)],
    cancel: &Cancel,
    repairs: &mut Vec<String>,
) -> Result<Option<bool>> {
    if !id.guidance_reference {
        return Ok(Some(false));
    }
    let _lock = ReferenceLock::acquire(dir)?;
    // Under the lock, a temporary file of the references is a killed writer's.
    remove_temps(dir);
    let why = match read_verified(dir, id) {
        Ok(stored) => match References::from_stored(spec, exp, stored) {
            Some(refs) => {
                exp.provide_references(refs);
                return Ok(Some(true));
            }
            None => "it holds the references of other design points".to_string(),
        },
        Err(why) => why,
    };
    // Computed before anything is moved or written: a cancel leaves the directory as it was.
    let Some(refs) = exp.references_unless(cancel) else {
        return Ok(None);
    };
    let path = reference_path(dir);
    if Kind::at(&path)? != Kind::Missing {
        let to = fsio::quarantine(dir, &path, "damaged")?;
        repairs.push(format!(
            "{} was not this campaign's ({why}): moved to {}, computed again",
            path.display(),
            to.display()
        ));
    }
    let (_, digest) = write_table(dir, refs, &id.vehicles, metadata)?;
    let rec = ReferenceRecord {
        spec_hash: id.spec_hash.clone(),
        references: refs.tables.len() as u64,
        file: digest,
    };
    let md = manifests_dir(dir);
    fs::create_dir_all(&md).map_err(|e| StoreError::io("creating", &md, e))?;
    fsio::write_file_atomically(&record_path(dir), fsio::checksummed_json(&rec).as_bytes())?;
    Ok(Some(false))
}

fn remove_temps(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if fsio::is_temp_of(&name, REFERENCE_FILE) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// The exclusive lock under which one process at a time prepares the references.
struct ReferenceLock {
    _file: File,
}

impl ReferenceLock {
    fn acquire(dir: &Path) -> Result<Self> {
        let locks = dir.join("locks");
        fs::create_dir_all(&locks).map_err(|e| StoreError::io("creating", &locks, e))?;
        let p = locks.join("guidance-reference");
        let mut o = OpenOptions::new();
        o.create(true).truncate(false).write(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            o.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
        }
        let f = o
            .open(&p)
            .map_err(|e| StoreError::io("opening lock file", &p, e))?;
        // Another shard computing them: wait (they are the same references).
        f.lock().map_err(|e| StoreError::io("locking", &p, e))?;
        Ok(Self { _file: f })
    }
}

/// Writes the campaign's terminal-point references (one row per table row and reference, long
/// format; a reference that could not be computed is one row with its message and null
/// table columns) to `dir/guidance-reference.parquet`, atomically.
fn write_table(
    dir: &Path,
    refs: &References,
    vehicle_names: &[String],
    metadata: &[(String, String)],
) -> Result<(PathBuf, Digest)> {
    let metadata = table_metadata(REFERENCE_TABLE, metadata)?;
    let f = |name: &str, nullable| Field::new(name, DataType::Float64, nullable);
    let mut fields = vec![
        Field::new("reference_id", DataType::UInt32, false),
        Field::new("vehicle", DataType::Utf8, false),
        Field::new("design_index", DataType::UInt64, false),
        f("bank_ref_deg", true),
        f("lift_drag_ref", true),
        f("target_range_m", true),
        f("reference_range_m", true),
        Field::new("skip_planned", DataType::Boolean, true),
        Field::new("message", DataType::Utf8, true),
    ];
    for name in REFERENCE_ROW_COLUMNS {
        fields.push(f(name, true));
    }
    let schema = Arc::new(arrow_schema::Schema::new(fields).with_metadata(metadata));
    let mut id = UInt32Builder::new();
    let mut vehicle = StringBuilder::new();
    let mut design = UInt64Builder::new();
    let mut head: Vec<Float64Builder> = (0..4).map(|_| Float64Builder::new()).collect();
    let mut skip = BooleanBuilder::new();
    let mut message = StringBuilder::new();
    let mut cols: Vec<Float64Builder> = REFERENCE_ROW_COLUMNS
        .iter()
        .map(|_| Float64Builder::new())
        .collect();
    for (i, r) in refs.tables.iter().enumerate() {
        let name = vehicle_names
            .get(usize::from(r.vehicle_index))
            .map_or("", String::as_str);
        let n = r.table.as_ref().map_or(1, |t| t.rows.len());
        for k in 0..n {
            id.append_value(i as u32);
            vehicle.append_value(name);
            design.append_value(r.design_index);
            match &r.table {
                Ok(t) => {
                    let row = &t.rows[k];
                    for (b, v) in head.iter_mut().zip([
                        t.bank_rad.to_degrees(),
                        t.lift_drag_ref,
                        t.target_range_m,
                        t.reference_range_m,
                    ]) {
                        b.append_value(v);
                    }
                    skip.append_value(t.skip);
                    message.append_null();
                    for (b, v) in cols.iter_mut().zip([
                        row.velocity_m_s,
                        row.time_s,
                        row.altitude_m,
                        row.range_to_go_m,
                        row.drag_m_s2,
                        row.altitude_rate_m_s,
                        row.f1_m_per_m_s2,
                        row.f2_m_per_m_s,
                        row.f3_m,
                    ]) {
                        b.append_value(v);
                    }
                }
                Err(e) => {
                    head.iter_mut().for_each(|b| b.append_null());
                    skip.append_null();
                    message.append_value(e.to_string());
                    cols.iter_mut().for_each(|b| b.append_null());
                }
            }
        }
    }
    let mut columns: Vec<ArrayRef> = vec![
        Arc::new(id.finish()),
        Arc::new(vehicle.finish()),
        Arc::new(design.finish()),
    ];
    columns.extend(head.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
    columns.push(Arc::new(skip.finish()));
    columns.push(Arc::new(message.finish()));
    columns.extend(cols.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
    let batch = RecordBatch::try_new(schema.clone(), columns)?;
    let rows = batch.num_rows();
    write_parquet(dir, REFERENCE_FILE, &schema, [Ok(batch)], rows)
}
