//! Verification of one batch, the same wherever it happens (`run` before resuming, `status`,
//! `report`, `plot`). A batch is done when:
//!
//! 1. `cases/batch-N.parquet` is a regular file (never followed through a symlink) whose
//!    footer is intact, says table `cases`, holds the batch's row count and this campaign's
//!    spec hash;
//! 2. its bytes are exactly those a journal recorded when the part was written (size and
//!    XXH3-64), so a flipped bit, a truncation, a copy of another batch or a rewrite by another
//!    tool is caught — a part no journal recorded is not trusted;
//! 3. it holds exactly the case ids of batch N, once each, every one under its vehicle;
//! 4. its time histories, if the batch keeps any, are the `trajectories/batch-N.parquet` the
//!    same record names, byte for byte, holding exactly the cases kept.
//!
//! The counts a summary needs (status, survivable, best case, failed ids) are tallied from
//! the part in the same pass, so every command counts from the verified table.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::cases::{scan_case_ids, scan_part, CaseRecord, SPEC_HASH_KEY, SPEC_PATH_KEY};
use super::error::table_err;
use super::fsio::{self, Digest};
use super::identity::CampaignIdentity;
use super::journal::{batch_file_name, cases_dir, trajectories_dir, BatchRecord};
use super::parquet::read_part_footer;
use super::schema::{CASES_TABLE, SCHEMA_VERSION, SCHEMA_VERSION_KEY, TABLE_KEY};
use crate::kernel::Status;

/// The best survivable case seen for one vehicle (lowest TPS fraction).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestCase {
    pub vehicle_index: u16,
    pub case_id: u64,
    pub alpha_deg: f64,
    pub gamma_deg: f64,
    pub tps_fraction_pct: f64,
    pub heat_load_j_cm2: f64,
    pub g_max_entry: f64,
}

/// Lower TPS fraction wins; ties go to the lower case_id so the answer is order-independent.
pub fn better(a: &BestCase, b: &BestCase) -> bool {
    (a.tps_fraction_pct, a.case_id) < (b.tps_fraction_pct, b.case_id)
}

/// Counts of a set of cases: the one tally every summary is built from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tally {
    pub rows: u64,
    /// In the order of [`Status::ALL`].
    pub status_counts: [u64; 4],
    pub survivable: u64,
    /// Per vehicle index (None: no survivable case).
    pub best: Vec<Option<BestCase>>,
    pub failed_ids: Vec<u64>,
}

impl Tally {
    pub fn add(&mut self, r: &CaseRecord) {
        self.rows += 1;
        let si = Status::ALL.iter().position(|s| *s == r.status).unwrap_or(3);
        self.status_counts[si] += 1;
        if r.status == Status::Failed {
            self.failed_ids.push(r.case_id);
        }
        if !r.survivable {
            return;
        }
        self.survivable += 1;
        let cand = BestCase {
            vehicle_index: r.vehicle,
            case_id: r.case_id,
            alpha_deg: r.alpha_deg,
            gamma_deg: r.gamma_deg,
            tps_fraction_pct: r.tps_fraction_pct,
            heat_load_j_cm2: r.heat_load_j_cm2,
            g_max_entry: r.g_max_entry,
        };
        self.offer_best(cand);
    }

    fn offer_best(&mut self, cand: BestCase) {
        let i = usize::from(cand.vehicle_index);
        if self.best.len() <= i {
            self.best.resize(i + 1, None);
        }
        if self.best[i].is_none_or(|b| better(&cand, &b)) {
            self.best[i] = Some(cand);
        }
    }

    pub(crate) fn merge(&mut self, o: &Tally) {
        self.rows += o.rows;
        for (a, b) in self.status_counts.iter_mut().zip(o.status_counts) {
            *a += b;
        }
        self.survivable += o.survivable;
        for c in o.best.iter().flatten() {
            self.offer_best(*c);
        }
        self.failed_ids.extend_from_slice(&o.failed_ids);
    }

    pub fn failed(&self) -> u64 {
        self.status_counts[3]
    }
}

/// A batch that passed verification.
#[derive(Clone, Debug)]
pub struct VerifiedBatch {
    pub batch: u64,
    pub tally: Tally,
    /// The journal record its files match.
    pub record: BatchRecord,
    /// The spec file the part was run from (`reentry.spec_path`).
    pub spec_path: Option<String>,
}

/// Why a batch is not done.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Damage {
    /// No part file: never run, or not yet.
    Missing,
    /// Something that is not a regular file has the part's name.
    NotAFile(String),
    /// Not a complete Parquet file (cut short, overwritten, not Parquet).
    Unreadable(String),
    /// A complete part of the wrong table or row count.
    WrongShape(String),
    /// A part written for another spec (its spec hash is not campaign.json's).
    ForeignSpec(String),
    /// A part whose bytes no journal recorded: crash between write and journal, or journals lost.
    Unrecorded,
    /// A part whose bytes differ from what the journal recorded: damaged, copied, rewritten.
    ContentChanged(String),
    /// The rows are not the batch's cases (ids missing, duplicated, foreign; wrong vehicle;
    /// unreadable column).
    Coverage(String),
    /// The batch's time histories are missing or damaged.
    Trajectories(String),
}

impl Damage {
    /// Whether the damage lies in the cases part itself (rather than in its trajectories).
    pub(crate) fn in_cases_part(&self) -> bool {
        !matches!(self, Damage::Missing | Damage::Trajectories(_))
    }
}

impl std::fmt::Display for Damage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Damage::Missing => write!(f, "missing"),
            Damage::NotAFile(k) => write!(f, "is {k}"),
            Damage::Unreadable(why) => write!(f, "not a complete Parquet file ({why})"),
            Damage::WrongShape(why) => write!(f, "{why}"),
            Damage::ForeignSpec(why) => write!(f, "belongs to another spec ({why})"),
            Damage::Unrecorded => write!(
                f,
                "no journal recorded these bytes (written by a run killed before its journal \
                 line, or the journals were lost): not trusted"
            ),
            Damage::ContentChanged(why) => write!(f, "{why}"),
            Damage::Coverage(why) => write!(f, "does not hold the batch's cases: {why}"),
            Damage::Trajectories(why) => write!(f, "the batch's time histories: {why}"),
        }
    }
}

/// Verifies batch `b` of the campaign `id` in `dir` against the journal records of that batch.
pub(crate) fn verify_batch(
    dir: &Path,
    id: &CampaignIdentity,
    b: u64,
    records: &[BatchRecord],
) -> Result<VerifiedBatch, Damage> {
    let path = cases_dir(dir).join(batch_file_name(b));
    let file = match fsio::open_regular(&path) {
        Ok(Some(f)) => f,
        Ok(None) => return Err(Damage::Missing),
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            return Err(Damage::NotAFile(e.to_string()))
        }
        Err(e) => return Err(Damage::Unreadable(e.to_string())),
    };
    let digest = fsio::digest_file(&file).map_err(|e| Damage::Unreadable(e.to_string()))?;
    drop(file);
    let footer = read_part_footer(&path).map_err(|e| Damage::Unreadable(e.root_cause()))?;
    let rows = id.batch_rows(b);
    // Another campaign's part is named as such; any other difference from what was written
    // is a change of content, whoever made it.
    if let Some(h) = footer.metadata.get(SPEC_HASH_KEY) {
        if *h != id.spec_hash {
            return Err(Damage::ForeignSpec(format!(
                "hash {h}; campaign.json has {}",
                id.spec_hash
            )));
        }
    }
    let Some(record) = records
        .iter()
        .rev()
        .find(|r| r.cases == digest && r.rows == rows)
    else {
        if records.is_empty() {
            return Err(Damage::Unrecorded);
        }
        let by = footer
            .created_by
            .filter(|c| !c.starts_with("reentry "))
            .map(|c| format!(", rewritten by `{c}`"))
            .unwrap_or_default();
        let last = &records[records.len() - 1].cases;
        return Err(Damage::ContentChanged(format!(
            "its bytes are not those its journal recorded ({} bytes, xxh3 {:016x}; the journal \
             has {} bytes, xxh3 {:016x}){by}: damaged, copied from another batch, or rewritten",
            digest.bytes, digest.xxh3, last.bytes, last.xxh3
        )));
    };
    if footer.metadata.get(TABLE_KEY).map(String::as_str) != Some(CASES_TABLE)
        || !footer.metadata.contains_key(SPEC_HASH_KEY)
    {
        return Err(Damage::WrongShape(
            "is not a part of this campaign's cases table".into(),
        ));
    }
    // A part of an older schema (written by an earlier build of the same version) has other
    // columns: mixed into the table it would break every reader, so it is flown again.
    let version = footer.metadata.get(SCHEMA_VERSION_KEY).map(String::as_str);
    if version != Some(SCHEMA_VERSION) {
        return Err(Damage::WrongShape(format!(
            "holds the columns of schema version {} (this build writes {SCHEMA_VERSION})",
            version.unwrap_or("none")
        )));
    }
    if footer.num_rows != rows {
        return Err(Damage::WrongShape(format!(
            "has {} rows, batch {b} has {rows}",
            footer.num_rows
        )));
    }

    let tally = tally_part(&path, id, b).map_err(Damage::Coverage)?;
    check_trajectories(dir, id, b, record.trajectories)?;
    Ok(VerifiedBatch {
        batch: b,
        tally,
        record: record.clone(),
        spec_path: footer.metadata.get(SPEC_PATH_KEY).cloned(),
    })
}

/// Reads the part's rows once: coverage of the batch's case ids and the tally.
fn tally_part(path: &Path, id: &CampaignIdentity, b: u64) -> Result<Tally, String> {
    let range = id.batch_range(b);
    let per_vehicle = id.cases_per_vehicle().max(1);
    let mut seen = vec![false; (range.end - range.start) as usize];
    let mut tally = Tally::default();
    scan_part(path, &id.vehicles, false, |recs| {
        for r in recs {
            if !range.contains(&r.case_id) {
                return Err(table_err!(
                    "case {} is not in batch {b} ({}..{})",
                    r.case_id,
                    range.start,
                    range.end
                ));
            }
            let slot = &mut seen[(r.case_id - range.start) as usize];
            if *slot {
                return Err(table_err!("case {} appears twice", r.case_id));
            }
            *slot = true;
            if u64::from(r.vehicle) != r.case_id / per_vehicle {
                return Err(table_err!(
                    "case {} is under vehicle {}, not {}",
                    r.case_id,
                    id.vehicles[usize::from(r.vehicle)],
                    id.vehicles
                        .get((r.case_id / per_vehicle) as usize)
                        .map_or("?", String::as_str)
                ));
            }
            tally.add(r);
        }
        Ok(())
    })
    .map_err(|e| e.to_string())?;
    if let Some(i) = seen.iter().position(|s| !s) {
        return Err(format!("case {} is missing", range.start + i as u64));
    }
    Ok(tally)
}

/// The time histories of batch `b` are the file `recorded` names and hold the cases kept.
fn check_trajectories(
    dir: &Path,
    id: &CampaignIdentity,
    b: u64,
    recorded: Option<Digest>,
) -> Result<(), Damage> {
    let want = id.batch_has_trajectories(b);
    let recorded = match (want, recorded) {
        (false, None) => return Ok(()),
        (false, Some(_)) => {
            return Err(Damage::Trajectories(
                "the journal names a time-history part the campaign does not keep".into(),
            ))
        }
        (true, None) => {
            return Err(Damage::Trajectories(
                "the journal names no time-history part".into(),
            ))
        }
        (true, Some(d)) => d,
    };
    let path = trajectories_dir(dir).join(batch_file_name(b));
    let t = Damage::Trajectories;
    let file = match fsio::open_regular(&path) {
        Ok(Some(f)) => f,
        Ok(None) => return Err(t("missing".into())),
        Err(e) => return Err(t(e.to_string())),
    };
    let digest = fsio::digest_file(&file).map_err(|e| t(e.to_string()))?;
    if digest != recorded {
        return Err(t(format!(
            "its bytes are not those its journal recorded ({} bytes against {})",
            digest.bytes, recorded.bytes
        )));
    }
    let range = id.batch_range(b);
    let every = id.trajectories_every;
    let first = range.start.div_ceil(every) * every;
    let expected = (range.end - first).div_ceil(every) as usize;
    let mut seen = vec![false; expected];
    scan_case_ids(&path, |ids| {
        for &c in ids {
            if !range.contains(&c) || c % every != 0 {
                return Err(table_err!("holds case {c}, which batch {b} does not keep"));
            }
            seen[((c - first) / every) as usize] = true;
        }
        Ok(())
    })
    .map_err(|e| t(e.to_string()))?;
    if let Some(i) = seen.iter().position(|s| !s) {
        return Err(t(format!(
            "case {} has no samples",
            first + i as u64 * every
        )));
    }
    Ok(())
}
