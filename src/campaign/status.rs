//! What a campaign output directory holds, for `reentry status`: which batches are on disk
//! and valid, per shard of every split found in the journals, which case ids are missing, the
//! counts per status and the ids of `failed` cases.
//!
//! The part files are the ground truth, as for the runner (see [`super::checkpoint`]): a batch
//! is done when its part's footer is intact, its row count is that of the batch and its
//! metadata carries the spec hash of `campaign.json`. Only footers are read, plus, for the few
//! batches that need it, the `case_id` and `status` columns: those whose journal record counts
//! `failed` cases (to list their ids) and those on disk but in no journal (to count them).

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File};
use std::io::{BufRead, BufReader};
use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;

use super::checkpoint::{self, BatchRecord, CampaignIdentity};
use crate::kernel::Status;

/// A directory that cannot be inspected at all (bad input rather than an incomplete campaign).
#[derive(Debug, thiserror::Error)]
pub enum NotACampaign {
    #[error("{dir} does not exist")]
    NoDirectory { dir: String },
    #[error(
        "{dir} has no campaign.json{parts}: it is not the output directory of a reentry run, \
         or no shard has started yet (the first one to start writes it)"
    )]
    NoIdentity { dir: String, parts: String },
    #[error("{path} is not a readable campaign identity: {why}")]
    BadIdentity { path: String, why: String },
}

/// Case ids `first..=last`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct CaseRange {
    pub first: u64,
    pub last: u64,
}

impl CaseRange {
    /// How many case ids the range holds (at least one).
    pub fn count(&self) -> u64 {
        self.last - self.first + 1
    }
}

impl std::fmt::Display for CaseRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.first == self.last {
            write!(f, "{}", self.first)
        } else {
            write!(f, "{}-{}", self.first, self.last)
        }
    }
}

/// Counts per status, in the order of [`Status::ALL`], with their names in JSON.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct StatusCounts {
    pub landed: u64,
    pub skip_out: u64,
    pub time_limit: u64,
    pub failed: u64,
}

impl StatusCounts {
    fn from_array(a: [u64; 4]) -> Self {
        Self {
            landed: a[0],
            skip_out: a[1],
            time_limit: a[2],
            failed: a[3],
        }
    }

    fn add(&mut self, o: &StatusCounts) {
        self.landed += o.landed;
        self.skip_out += o.skip_out;
        self.time_limit += o.time_limit;
        self.failed += o.failed;
    }

    pub fn get(&self, s: Status) -> u64 {
        match s {
            Status::Landed => self.landed,
            Status::SkipOut => self.skip_out,
            Status::TimeLimit => self.time_limit,
            Status::Failed => self.failed,
        }
    }
}

/// What is wrong with one file of the directory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ProblemKind {
    /// Not a complete Parquet file (cut short, overwritten, not Parquet at all).
    Unreadable,
    /// A complete part whose row count is not that of its batch.
    WrongRowCount,
    /// A part written for another spec (its spec hash is not campaign.json's).
    ForeignSpec,
    /// A part without a spec hash in its metadata.
    NoSpecHash,
    /// A part named after a batch the campaign does not have.
    NoSuchBatch,
    /// A journal written for another spec; its records are ignored.
    ForeignJournal,
    /// A journal record that disagrees with the part on disk; the part wins.
    StaleJournalRecord,
    /// A hidden temporary file: a batch being written now, or left by a killed writer.
    TempFile,
}

impl ProblemKind {
    /// Whether the problem makes a batch count as missing (the others are informational).
    pub fn loses_a_batch(self) -> bool {
        matches!(
            self,
            ProblemKind::Unreadable
                | ProblemKind::WrongRowCount
                | ProblemKind::ForeignSpec
                | ProblemKind::NoSpecHash
        )
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Problem {
    /// Relative to the campaign directory.
    pub file: String,
    pub batch: Option<u64>,
    pub kind: ProblemKind,
    pub detail: String,
}

/// One shard of one split.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShardStatus {
    pub index: u64,
    pub count: u64,
    /// Whether this shard's journal exists (it has started at least once).
    pub journal: bool,
    pub batches_total: u64,
    pub batches_done: u64,
    pub cases_total: u64,
    pub cases_done: u64,
    /// Over the shard's batches on disk.
    pub status_counts: StatusCounts,
    pub survivable: u64,
    pub missing_batches: Vec<u64>,
    pub missing_cases: Vec<CaseRange>,
    pub failed_case_ids: Vec<u64>,
}

impl ShardStatus {
    pub fn complete(&self) -> bool {
        self.batches_done == self.batches_total
    }
}

/// Where a split shown comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SplitSource {
    /// A journal `shard-IIII-of-NNNN.jsonl` names it.
    Journals,
    /// Asked for with `--shards N`.
    Requested,
    /// No journal and no request: the directory as one shard.
    Whole,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SplitStatus {
    pub shards: u64,
    pub source: SplitSource,
    pub shard: Vec<ShardStatus>,
}

impl SplitStatus {
    pub fn incomplete_shards(&self) -> Vec<u64> {
        self.shard
            .iter()
            .filter(|s| !s.complete())
            .map(|s| s.index)
            .collect()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every batch is on disk and no case failed.
    Complete,
    /// Every batch is on disk, but some cases ended `failed`.
    CompleteWithFailures,
    /// Some batches are missing (never run, killed, or damaged).
    Incomplete,
}

/// The state of a campaign directory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignStatus {
    pub dir: PathBuf,
    pub campaign: CampaignIdentity,
    /// The spec file the parts were run from (their `reentry.spec_path`), if any part is valid.
    pub spec_path: Option<String>,
    pub batches_done: u64,
    pub cases_done: u64,
    pub status_counts: StatusCounts,
    pub survivable: u64,
    pub missing_batches: Vec<u64>,
    pub missing_cases: Vec<CaseRange>,
    pub failed_case_ids: Vec<u64>,
    /// Valid parts in no journal, whose counts were read from the table.
    pub unjournalled_batches: Vec<u64>,
    pub splits: Vec<SplitStatus>,
    pub problems: Vec<Problem>,
    pub verdict: Verdict,
}

impl CampaignStatus {
    pub fn cases_missing(&self) -> u64 {
        self.campaign.total_cases - self.cases_done
    }
}

/// What is known of one valid batch on disk.
struct DoneBatch {
    counts: StatusCounts,
    survivable: u64,
    failed_ids: Vec<u64>,
}

/// Inspects `dir`. `shards`: show this split instead of those found in the journals.
pub fn inspect(dir: &Path, shards: Option<u64>) -> Result<CampaignStatus> {
    if !dir.is_dir() {
        return Err(NotACampaign::NoDirectory {
            dir: dir.display().to_string(),
        }
        .into());
    }
    let id = match checkpoint::read_identity(dir) {
        Ok(Some(id)) => id,
        Ok(None) => {
            let n = count_parts(dir);
            let parts = if n > 0 {
                format!(" (yet {n} part files in cases/; was campaign.json removed?)")
            } else {
                String::new()
            };
            return Err(NotACampaign::NoIdentity {
                dir: dir.display().to_string(),
                parts,
            }
            .into());
        }
        Err(e) => {
            return Err(NotACampaign::BadIdentity {
                path: checkpoint::identity_path(dir).display().to_string(),
                why: format!("{e:#}"),
            }
            .into())
        }
    };
    if id.batch_size == 0 || id.batch_count != id.total_cases.div_ceil(id.batch_size) {
        return Err(NotACampaign::BadIdentity {
            path: checkpoint::identity_path(dir).display().to_string(),
            why: format!(
                "{} cases in batches of {} do not make {} batches",
                id.total_cases, id.batch_size, id.batch_count
            ),
        }
        .into());
    }

    let mut problems = Vec::new();
    let journals = read_journals(dir, &id, &mut problems)?;
    let (valid, spec_path) = check_parts(dir, &id, &mut problems)?;

    // Counts of every valid batch: from its journal record when it agrees with the part,
    // otherwise from the table; failed ids from the table when there are any.
    let mut records: BTreeMap<u64, &BatchRecord> = BTreeMap::new();
    for j in &journals {
        for r in &j.records {
            records.entry(r.batch).or_insert(r);
        }
    }
    let cases_dir = checkpoint::cases_dir(dir);
    let mut done: BTreeMap<u64, DoneBatch> = BTreeMap::new();
    let mut unjournalled = Vec::new();
    for (&b, &rows) in &valid {
        let path = cases_dir.join(checkpoint::batch_file_name(b));
        let rec = match records.get(&b) {
            Some(r) if r.rows == rows => Some(*r),
            Some(r) => {
                problems.push(Problem {
                    file: rel(dir, &path),
                    batch: Some(b),
                    kind: ProblemKind::StaleJournalRecord,
                    detail: format!(
                        "the journal says {} rows, the part has {rows}; counted from the part",
                        r.rows
                    ),
                });
                None
            }
            None => None,
        };
        let entry = match rec {
            Some(r) if r.status_counts[3] == 0 => DoneBatch {
                counts: StatusCounts::from_array(r.status_counts),
                survivable: r.survivable,
                failed_ids: Vec::new(),
            },
            _ => {
                if rec.is_none() {
                    unjournalled.push(b);
                }
                let t = read_status_column(&path)?;
                DoneBatch {
                    counts: t.counts,
                    survivable: rec.map_or(t.survivable, |r| r.survivable),
                    failed_ids: t.failed_ids,
                }
            }
        };
        done.insert(b, entry);
    }

    // Splits: those of the journals (of this spec), or the one asked for.
    let mut counts: BTreeSet<u64> = journals.iter().map(|j| j.count).collect();
    let source = match shards {
        Some(n) => {
            counts = BTreeSet::from([n]);
            SplitSource::Requested
        }
        None if counts.is_empty() => {
            counts.insert(1);
            SplitSource::Whole
        }
        None => SplitSource::Journals,
    };
    let started: BTreeSet<(u64, u64)> = journals.iter().map(|j| (j.index, j.count)).collect();
    let splits = counts
        .iter()
        .map(|&n| SplitStatus {
            shards: n,
            source,
            shard: (0..n)
                .map(|i| {
                    let mut s = shard_status(&id, &done, |b| b % n == i);
                    s.index = i;
                    s.count = n;
                    s.journal = started.contains(&(i, n));
                    s
                })
                .collect(),
        })
        .collect();

    let all = shard_status(&id, &done, |_| true);
    let verdict = if !all.complete() {
        Verdict::Incomplete
    } else if all.status_counts.failed > 0 {
        Verdict::CompleteWithFailures
    } else {
        Verdict::Complete
    };
    Ok(CampaignStatus {
        dir: dir.to_path_buf(),
        campaign: id,
        spec_path,
        batches_done: all.batches_done,
        cases_done: all.cases_done,
        status_counts: all.status_counts,
        survivable: all.survivable,
        missing_batches: all.missing_batches,
        missing_cases: all.missing_cases,
        failed_case_ids: all.failed_case_ids,
        unjournalled_batches: unjournalled,
        splits,
        problems,
        verdict,
    })
}

/// The batches `owned` of the campaign, against those done.
fn shard_status(
    id: &CampaignIdentity,
    done: &BTreeMap<u64, DoneBatch>,
    owned: impl Fn(u64) -> bool,
) -> ShardStatus {
    let mut s = ShardStatus {
        index: 0,
        count: 1,
        journal: false,
        batches_total: 0,
        batches_done: 0,
        cases_total: 0,
        cases_done: 0,
        status_counts: StatusCounts::default(),
        survivable: 0,
        missing_batches: Vec::new(),
        missing_cases: Vec::new(),
        failed_case_ids: Vec::new(),
    };
    for b in (0..id.batch_count).filter(|&b| owned(b)) {
        let range = id.batch_range(b);
        let n = range.end - range.start;
        s.batches_total += 1;
        s.cases_total += n;
        match done.get(&b) {
            Some(d) => {
                s.batches_done += 1;
                s.cases_done += n;
                s.status_counts.add(&d.counts);
                s.survivable += d.survivable;
                s.failed_case_ids.extend(&d.failed_ids);
            }
            None => {
                s.missing_batches.push(b);
                push_range(&mut s.missing_cases, range);
            }
        }
    }
    s.failed_case_ids.sort_unstable();
    s
}

/// Appends `r` to sorted ranges, merging it with the last one when they touch.
fn push_range(ranges: &mut Vec<CaseRange>, r: Range<u64>) {
    if r.is_empty() {
        return;
    }
    match ranges.last_mut() {
        Some(last) if last.last + 1 == r.start => last.last = r.end - 1,
        _ => ranges.push(CaseRange {
            first: r.start,
            last: r.end - 1,
        }),
    }
}

fn rel(dir: &Path, p: &Path) -> String {
    p.strip_prefix(dir).unwrap_or(p).display().to_string()
}

fn count_parts(dir: &Path) -> usize {
    fs::read_dir(checkpoint::cases_dir(dir)).map_or(0, |d| {
        d.filter_map(|e| e.ok())
            .filter(|e| {
                e.file_name()
                    .to_str()
                    .is_some_and(|n| checkpoint::batch_of_file(n).is_some())
            })
            .count()
    })
}

struct JournalFile {
    index: u64,
    count: u64,
    records: Vec<BatchRecord>,
}

/// Parses `shard-IIII-of-NNNN.jsonl`.
fn journal_shard(name: &str) -> Option<(u64, u64)> {
    let (i, n) = name
        .strip_prefix("shard-")?
        .strip_suffix(".jsonl")?
        .split_once("-of-")?;
    let (i, n) = (i.parse().ok()?, n.parse().ok()?);
    (n > 0 && i < n).then_some((i, n))
}

/// The journals of this spec, with their records (torn lines skipped); journals of another
/// spec are reported and left out.
fn read_journals(
    dir: &Path,
    id: &CampaignIdentity,
    problems: &mut Vec<Problem>,
) -> Result<Vec<JournalFile>> {
    let md = checkpoint::manifests_dir(dir);
    let Ok(entries) = fs::read_dir(&md) else {
        return Ok(Vec::new());
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    let mut out = Vec::new();
    for p in paths {
        let Some((index, count)) = p
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(journal_shard)
        else {
            continue;
        };
        let f = File::open(&p).with_context(|| format!("opening {}", p.display()))?;
        let mut lines = BufReader::new(f).lines();
        let header = match lines.next() {
            Some(Ok(h)) => h,
            _ => continue, // empty: created, nothing written yet
        };
        let hash = serde_json::from_str::<serde_json::Value>(&header)
            .ok()
            .and_then(|v| v.get("spec_hash")?.as_str().map(str::to_string));
        if hash.as_deref() != Some(id.spec_hash.as_str()) {
            problems.push(Problem {
                file: rel(dir, &p),
                batch: None,
                kind: ProblemKind::ForeignJournal,
                detail: match hash {
                    Some(h) => format!("written for another spec (hash {h}); ignored"),
                    None => "has no journal header; ignored".into(),
                },
            });
            continue;
        }
        let records = lines
            .map_while(|l| l.ok())
            .filter_map(|l| serde_json::from_str::<BatchRecord>(&l).ok())
            .collect();
        out.push(JournalFile {
            index,
            count,
            records,
        });
    }
    Ok(out)
}

/// Valid parts (batch → rows) and the spec path of the first; invalid ones go to `problems`.
fn check_parts(
    dir: &Path,
    id: &CampaignIdentity,
    problems: &mut Vec<Problem>,
) -> Result<(BTreeMap<u64, u64>, Option<String>)> {
    let cases = checkpoint::cases_dir(dir);
    let mut valid = BTreeMap::new();
    let mut spec_path = None;
    let Ok(entries) = fs::read_dir(&cases) else {
        return Ok((valid, spec_path));
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .collect();
    names.sort();
    for name in names {
        let path = cases.join(&name);
        let mut problem = |batch, kind, detail: String| {
            problems.push(Problem {
                file: rel(dir, &path),
                batch,
                kind,
                detail,
            })
        };
        let Some(b) = checkpoint::batch_of_file(&name) else {
            if name.starts_with(".batch-") && name.contains(".tmp-") {
                problem(
                    None,
                    ProblemKind::TempFile,
                    "a batch being written now, or left by a killed run (its shard's next run removes it)".into(),
                );
            }
            continue;
        };
        if b >= id.batch_count {
            problem(
                Some(b),
                ProblemKind::NoSuchBatch,
                format!("the campaign has batches 0 to {}", id.batch_count - 1),
            );
            continue;
        }
        let footer = match crate::output::parquet::read_part_footer(&path) {
            Ok(f) => f,
            Err(e) => {
                problem(
                    Some(b),
                    ProblemKind::Unreadable,
                    format!("not a complete Parquet file ({:#})", e.root_cause()),
                );
                continue;
            }
        };
        let range = id.batch_range(b);
        let want = range.end - range.start;
        if footer.num_rows != want {
            problem(
                Some(b),
                ProblemKind::WrongRowCount,
                format!("has {} rows, batch {b} has {want}", footer.num_rows),
            );
            continue;
        }
        match footer.metadata.get("reentry.spec_hash") {
            Some(h) if *h == id.spec_hash => {
                valid.insert(b, footer.num_rows);
                if spec_path.is_none() {
                    spec_path = footer.metadata.get("reentry.spec_path").cloned();
                }
            }
            Some(h) => problem(
                Some(b),
                ProblemKind::ForeignSpec,
                format!(
                    "belongs to another spec (hash {h}; campaign.json has {})",
                    id.spec_hash
                ),
            ),
            None => problem(
                Some(b),
                ProblemKind::NoSpecHash,
                "has no reentry.spec_hash in its metadata".into(),
            ),
        }
    }
    Ok((valid, spec_path))
}

struct TableCounts {
    counts: StatusCounts,
    survivable: u64,
    failed_ids: Vec<u64>,
}

/// Reads the `case_id`, `status` and `survivable` columns of one part.
fn read_status_column(path: &Path) -> Result<TableCounts> {
    use ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use ::parquet::arrow::ProjectionMask;
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Int32Type, UInt64Type};
    use arrow_array::Array;
    use arrow_schema::DataType;

    let read = || -> Result<TableCounts> {
        let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(path)?)?;
        let mask = ProjectionMask::columns(
            builder.parquet_schema(),
            ["case_id", "status", "survivable"],
        );
        let reader = builder.with_projection(mask).build()?;
        let mut out = TableCounts {
            counts: StatusCounts::default(),
            survivable: 0,
            failed_ids: Vec::new(),
        };
        let mut per = [0u64; 4];
        for batch in reader {
            let batch = batch?;
            let col = |name: &str| {
                batch
                    .column_by_name(name)
                    .with_context(|| format!("no column {name}"))
            };
            let ids = col("case_id")?.as_primitive::<UInt64Type>().clone();
            let st = col("status")?;
            let names: Vec<&str> = match st.data_type() {
                DataType::Dictionary(_, _) => {
                    let d = st.as_dictionary::<Int32Type>();
                    let v = d.values().as_string::<i32>();
                    (0..d.len())
                        .map(|i| v.value(d.keys().value(i) as usize))
                        .collect()
                }
                _ => {
                    let s = st.as_string::<i32>();
                    (0..s.len()).map(|i| s.value(i)).collect()
                }
            };
            let surv = col("survivable")?.as_boolean().clone();
            for (i, name) in names.into_iter().enumerate() {
                let k = Status::ALL
                    .iter()
                    .position(|s| s.as_str() == name)
                    .with_context(|| format!("unknown status {name:?}"))?;
                per[k] += 1;
                if Status::ALL[k] == Status::Failed {
                    out.failed_ids.push(ids.value(i));
                }
                if surv.value(i) {
                    out.survivable += 1;
                }
            }
        }
        out.counts = StatusCounts::from_array(per);
        Ok(out)
    };
    read().with_context(|| format!("reading the status column of {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_merge_when_adjacent() {
        let mut r = Vec::new();
        push_range(&mut r, 0..100);
        push_range(&mut r, 100..200);
        push_range(&mut r, 300..350);
        assert_eq!(
            r,
            vec![
                CaseRange {
                    first: 0,
                    last: 199
                },
                CaseRange {
                    first: 300,
                    last: 349
                }
            ]
        );
        assert_eq!(r[1].to_string(), "300-349");
        assert_eq!(r[0].count(), 200);
    }

    #[test]
    fn journal_names() {
        assert_eq!(journal_shard("shard-0003-of-0004.jsonl"), Some((3, 4)));
        assert_eq!(journal_shard("shard-0004-of-0004.jsonl"), None);
        assert_eq!(journal_shard("shard-0000-of-0000.jsonl"), None);
        assert_eq!(journal_shard("notes.jsonl"), None);
    }
}
