//! What a campaign output directory holds, for `reentry status` and for every command that
//! reads a campaign: which batches are verified (see [`super::verify`]), per shard of every
//! split found in the journals, which case ids are missing, the counts per status and the ids
//! of `failed` cases, and every file that is damaged, foreign or out of place.
//!
//! The verdict is `complete` only when the tables, read as a user reads them (DuckDB's
//! `cases/*.parquet`, pandas' `read_parquet("cases")`), are exactly the campaign: every batch
//! verified, nothing else in `cases/` or `trajectories/`, and the best-case time histories
//! written if the spec asks for them.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::ops::Range;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use super::error::{Result, StoreError};
use super::fsio::{self, temp_target};
use super::identity::{identity_path, read_identity, CampaignIdentity, IdentityProblem};
use super::journal::{
    batch_file_name, batch_of_file, cases_dir, read_best_record, read_journals, trajectories_dir,
    BestRecord, Journals,
};
use super::parquet::read_part_footer;
use super::verify::{verify_batch, BestCase, Damage, Tally, VerifiedBatch};
use crate::campaign::spec::parse_spec;
use crate::kernel::Status;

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
    pub(crate) fn from_array(a: [u64; 4]) -> Self {
        Self {
            landed: a[0],
            skip_out: a[1],
            time_limit: a[2],
            failed: a[3],
        }
    }

    /// Counts one more case of status `s`.
    pub fn add(&mut self, s: Status) {
        match s {
            Status::Landed => self.landed += 1,
            Status::SkipOut => self.skip_out += 1,
            Status::TimeLimit => self.time_limit += 1,
            Status::Failed => self.failed += 1,
        }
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
    /// Something that is not a regular file (a symlink, FIFO, directory) has a table's name.
    NotAFile,
    /// Not a complete Parquet file (cut short, overwritten, not Parquet at all).
    Unreadable,
    /// A complete part of the wrong table or row count.
    WrongShape,
    /// A part written for another spec (its spec hash is not campaign.json's).
    ForeignSpec,
    /// A part whose bytes no journal recorded.
    Unrecorded,
    /// A part whose bytes differ from those its journal recorded.
    ContentChanged,
    /// A part that does not hold exactly its batch's cases.
    Coverage,
    /// A batch's time-history part is missing or damaged.
    Trajectories,
    /// A part named after a batch the campaign does not have.
    NoSuchBatch,
    /// A visible file in `cases/` or `trajectories/` that is not part of the campaign: every
    /// glob and dataset scan of the directory would read it.
    StrayFile,
    /// `trajectories/best.parquet` is missing, damaged or not of the best cases.
    BestTrajectories,
    /// `guidance-reference.parquet` (the terminal-point references) is missing, not a regular file, or
    /// not the file its record names.
    GuidanceReference,
    /// `campaign.json` is damaged; the identity was rebuilt from the spec stored in the parts.
    DamagedIdentity,
    /// A journal of another spec, or one that is not a regular file; its records are ignored.
    ForeignJournal,
    /// A hidden temporary file: a file being written now, or left by a killed writer.
    TempFile,
}

impl ProblemKind {
    /// Whether the problem makes a batch count as missing.
    pub fn loses_a_batch(self) -> bool {
        matches!(
            self,
            ProblemKind::NotAFile
                | ProblemKind::Unreadable
                | ProblemKind::WrongShape
                | ProblemKind::ForeignSpec
                | ProblemKind::Unrecorded
                | ProblemKind::ContentChanged
                | ProblemKind::Coverage
                | ProblemKind::Trajectories
        )
    }

    /// Whether the directory cannot be complete while the problem stands.
    pub(crate) fn blocks_completion(self) -> bool {
        !matches!(self, ProblemKind::ForeignJournal | ProblemKind::TempFile)
    }

    fn of(d: &Damage) -> Self {
        match d {
            Damage::Missing => ProblemKind::Unreadable,
            Damage::NotAFile(_) => ProblemKind::NotAFile,
            Damage::Unreadable(_) => ProblemKind::Unreadable,
            Damage::WrongShape(_) => ProblemKind::WrongShape,
            Damage::ForeignSpec(_) => ProblemKind::ForeignSpec,
            Damage::Unrecorded => ProblemKind::Unrecorded,
            Damage::ContentChanged(_) => ProblemKind::ContentChanged,
            Damage::Coverage(_) => ProblemKind::Coverage,
            Damage::Trajectories(_) => ProblemKind::Trajectories,
        }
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
    /// Over the shard's verified batches.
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
    /// Asked for (a split other than the journals').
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
    /// Every batch is verified, nothing is out of place, and no case failed.
    Complete,
    /// As complete, but some cases ended `failed`.
    CompleteWithFailures,
    /// Some batches are missing or damaged, or files are out of place.
    Incomplete,
}

/// The state of a campaign directory.
#[derive(Clone, Debug, Serialize)]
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
    pub splits: Vec<SplitStatus>,
    pub problems: Vec<Problem>,
    pub verdict: Verdict,
    /// The verified batches, for the commands that read them.
    #[serde(skip)]
    pub verified: BTreeMap<u64, VerifiedBatch>,
    /// The best survivable case of each vehicle over the verified batches.
    #[serde(skip)]
    pub best: Vec<Option<BestCase>>,
}

impl CampaignStatus {
    pub fn cases_missing(&self) -> u64 {
        self.campaign.total_cases - self.cases_done
    }

    /// The verified `cases` parts, in batch order.
    pub fn verified_parts(&self) -> Vec<PathBuf> {
        let cases = cases_dir(&self.dir);
        self.verified
            .keys()
            .map(|&b| cases.join(batch_file_name(b)))
            .collect()
    }

    /// The time-history parts (`trajectories/batch-N.parquet`) of the verified batches that
    /// keep any, in batch order: verified with their batch.
    pub(crate) fn verified_trajectory_parts(&self) -> Vec<PathBuf> {
        let dir = trajectories_dir(&self.dir);
        self.verified
            .iter()
            .filter(|(_, v)| v.record.trajectories.is_some())
            .map(|(&b, _)| dir.join(batch_file_name(b)))
            .collect()
    }

    /// One line: what keeps the directory from being complete.
    pub fn missing_summary(&self) -> String {
        let mut s = Vec::new();
        if self.cases_missing() > 0 {
            s.push(format!(
                "{} of {} cases missing or damaged, in {} batches",
                self.cases_missing(),
                self.campaign.total_cases,
                self.missing_batches.len()
            ));
        }
        let other = self
            .problems
            .iter()
            .filter(|p| p.kind.blocks_completion() && !p.kind.loses_a_batch())
            .count();
        if other > 0 {
            s.push(format!("{other} files out of place"));
        }
        if s.is_empty() {
            "complete".into()
        } else {
            s.join("; ")
        }
    }
}

/// The identity of `dir`: campaign.json, or, when that is damaged, the one the spec stored in
/// the parts implies (with the damage in `problems`).
pub(crate) fn campaign_identity(
    dir: &Path,
    problems: &mut Vec<Problem>,
) -> Result<CampaignIdentity> {
    match fsio::Kind::at(dir)? {
        fsio::Kind::Missing => return Err(StoreError::NoDirectory(dir.to_path_buf())),
        fsio::Kind::Dir => {}
        fsio::Kind::Symlink if dir.is_dir() => {}
        _ => return Err(StoreError::NotADirectory(dir.to_path_buf())),
    }
    let ip = identity_path(dir);
    let found = read_identity(dir).map_err(|e| StoreError::io("reading", &ip, e))?;
    let why = match found {
        Ok(id) => return Ok(id),
        Err(IdentityProblem::Missing) => {
            let n = count_parts(dir);
            let hint = if super::mission::is_mission_dir(dir) {
                " (it holds a mission's outputs: `reentry plot` draws their figures)".to_string()
            } else if n > 0 {
                format!(" (yet {n} part files in cases/; was campaign.json removed?)")
            } else {
                String::new()
            };
            return Err(StoreError::NotACampaign {
                dir: dir.to_path_buf(),
                file: "campaign.json",
                what: "campaign",
                hint,
            });
        }
        Err(IdentityProblem::OtherVersion(v)) => {
            return Err(StoreError::VersionChanged {
                dir: dir.to_path_buf(),
                found: v,
                expected: super::identity::TOOL_VERSION.into(),
            })
        }
        Err(IdentityProblem::Damaged(why)) => why,
    };
    let Some(id) = identity_from_parts(dir) else {
        return Err(StoreError::IdentityLost {
            path: ip,
            dir: dir.to_path_buf(),
            why,
        });
    };
    problems.push(Problem {
        file: "campaign.json".into(),
        batch: None,
        kind: ProblemKind::DamagedIdentity,
        detail: format!(
            "{why}; the identity was rebuilt from the spec stored in the parts, and the next \
             `reentry run` rewrites it"
        ),
    });
    Ok(id)
}

/// The identity implied by the spec stored in the first part that holds a parsable one.
pub(crate) fn identity_from_parts(dir: &Path) -> Option<CampaignIdentity> {
    let mut names: Vec<String> = fs::read_dir(cases_dir(dir))
        .ok()?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| batch_of_file(n).is_some())
        .collect();
    names.sort();
    names.into_iter().take(16).find_map(|n| {
        let path = cases_dir(dir).join(n);
        fsio::open_regular(&path).ok()??;
        let footer = read_part_footer(&path).ok()?;
        let text = footer.metadata.get(super::cases::SPEC_KEY)?;
        // A spec is at most 1 MiB; a larger "spec" is not one of ours.
        if text.len() > 1 << 20 {
            return None;
        }
        let spec_path = footer
            .metadata
            .get(super::cases::SPEC_PATH_KEY)
            .map_or_else(|| PathBuf::from("spec.toml"), PathBuf::from);
        let spec = parse_spec(text, &spec_path).ok()?;
        Some(super::identity_for(&spec))
    })
}

/// Inspects `dir`. `shards`: show this split instead of those found in the journals.
pub fn inspect(dir: &Path, shards: Option<u64>) -> Result<CampaignStatus> {
    let mut problems = Vec::new();
    let id = campaign_identity(dir, &mut problems)?;
    if let Some(n) = shards {
        if n == 0 || n > id.batch_count.max(1) {
            return Err(StoreError::BadRequest(format!(
                "a split into {n} shards: the campaign has {} batches, so 1 to {} shards",
                id.batch_count,
                id.batch_count.max(1)
            )));
        }
    }
    let journals =
        read_journals(dir, &id).map_err(|e| StoreError::format(dir, format!("{e:#}")))?;
    for p in &journals.problems {
        problems.push(Problem {
            file: rel(dir, &p.path),
            batch: None,
            kind: ProblemKind::ForeignJournal,
            detail: p.detail.clone(),
        });
    }
    let listed = list_cases(dir, &id, &mut problems);
    let (verified, damaged) = verify_listed(dir, &id, &journals, &listed);
    for (b, d) in damaged {
        problems.push(damage_problem(b, &d));
    }
    check_trajectories_dir(dir, &id, &verified, &mut problems);

    let mut all = Tally::default();
    for v in verified.values() {
        all.merge(&v.tally);
    }
    if id.trajectories_best && verified.len() as u64 == id.batch_count {
        if let Err(why) = check_best(dir, &id, &all.best) {
            problems.push(Problem {
                file: "trajectories/best.parquet".into(),
                batch: None,
                kind: ProblemKind::BestTrajectories,
                detail: why,
            });
        }
    }
    if id.guidance_reference {
        if let Err(why) = super::references::check(dir, &id) {
            problems.push(Problem {
                file: super::references::REFERENCE_FILE.into(),
                batch: None,
                kind: ProblemKind::GuidanceReference,
                detail: format!("{why}; the next `reentry run` computes it again"),
            });
        }
    }
    problems.sort_by(|a, b| (a.batch, &a.file).cmp(&(b.batch, &b.file)));

    let mut counts: BTreeSet<u64> = journals.files.iter().map(|j| j.count).collect();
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
    let started: BTreeSet<(u64, u64)> = journals.files.iter().map(|j| (j.index, j.count)).collect();
    let splits = counts
        .iter()
        .map(|&n| SplitStatus {
            shards: n,
            source,
            shard: (0..n)
                .map(|i| {
                    let mut s = shard_status(&id, &verified, |b| b % n == i);
                    s.index = i;
                    s.count = n;
                    s.journal = started.contains(&(i, n));
                    s
                })
                .collect(),
        })
        .collect();

    let whole = shard_status(&id, &verified, |_| true);
    let blocked = problems.iter().any(|p| p.kind.blocks_completion());
    let verdict = if !whole.complete() || blocked {
        Verdict::Incomplete
    } else if whole.status_counts.failed > 0 {
        Verdict::CompleteWithFailures
    } else {
        Verdict::Complete
    };
    let spec_path = verified.values().find_map(|v| v.spec_path.clone());
    Ok(CampaignStatus {
        dir: dir.to_path_buf(),
        campaign: id,
        spec_path,
        batches_done: whole.batches_done,
        cases_done: whole.cases_done,
        status_counts: whole.status_counts,
        survivable: whole.survivable,
        missing_batches: whole.missing_batches,
        missing_cases: whole.missing_cases,
        failed_case_ids: whole.failed_case_ids,
        splits,
        problems,
        verdict,
        verified,
        best: all.best,
    })
}

/// The batch parts listed in `cases/` (valid batch numbers), with everything else there
/// reported.
pub(crate) fn list_cases(
    dir: &Path,
    id: &CampaignIdentity,
    problems: &mut Vec<Problem>,
) -> BTreeSet<u64> {
    let mut out = BTreeSet::new();
    let cases = cases_dir(dir);
    let Ok(entries) = fs::read_dir(&cases) else {
        return out;
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| Some(e.ok()?.file_name().to_string_lossy().into_owned()))
        .collect();
    names.sort();
    for name in names {
        let file = format!("cases/{name}");
        if let Some(b) = batch_of_file(&name) {
            if b < id.batch_count {
                out.insert(b);
            } else {
                problems.push(Problem {
                    file,
                    batch: Some(b),
                    kind: ProblemKind::NoSuchBatch,
                    detail: format!(
                        "the campaign has batches 0 to {}; every glob of cases/ would read it",
                        id.batch_count.saturating_sub(1)
                    ),
                });
            }
        } else if name.starts_with('.') {
            if temp_target(&name).is_some() {
                problems.push(Problem {
                    file,
                    batch: temp_target(&name).and_then(batch_of_file),
                    kind: ProblemKind::TempFile,
                    detail: "a part being written now, or left by a killed run (its shard's \
                             next run removes it)"
                        .into(),
                });
            }
        } else {
            problems.push(stray(file));
        }
    }
    out
}

fn stray(file: String) -> Problem {
    Problem {
        file,
        batch: None,
        kind: ProblemKind::StrayFile,
        detail: "not part of the campaign, yet every glob and dataset scan of the directory \
                 reads it; the next `reentry run` moves it to quarantine/"
            .into(),
    }
}

/// Verifies the listed batches in parallel.
pub(crate) fn verify_listed(
    dir: &Path,
    id: &CampaignIdentity,
    journals: &Journals,
    listed: &BTreeSet<u64>,
) -> (BTreeMap<u64, VerifiedBatch>, Vec<(u64, Damage)>) {
    let results: Vec<(u64, std::result::Result<VerifiedBatch, Damage>)> = listed
        .par_iter()
        .map(|&b| (b, verify_batch(dir, id, b, journals.of(b))))
        .collect();
    let mut ok = BTreeMap::new();
    let mut bad = Vec::new();
    for (b, r) in results {
        match r {
            Ok(v) => {
                ok.insert(b, v);
            }
            Err(Damage::Missing) => {}
            Err(d) => bad.push((b, d)),
        }
    }
    (ok, bad)
}

pub(crate) fn damage_problem(b: u64, d: &Damage) -> Problem {
    let file = match d {
        Damage::Trajectories(_) => format!("trajectories/{}", batch_file_name(b)),
        _ => format!("cases/{}", batch_file_name(b)),
    };
    Problem {
        file,
        batch: Some(b),
        kind: ProblemKind::of(d),
        detail: d.to_string(),
    }
}

/// Everything in `trajectories/` besides the parts of verified batches and best.parquet.
fn check_trajectories_dir(
    dir: &Path,
    id: &CampaignIdentity,
    verified: &BTreeMap<u64, VerifiedBatch>,
    problems: &mut Vec<Problem>,
) {
    let Ok(entries) = fs::read_dir(trajectories_dir(dir)) else {
        return;
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| Some(e.ok()?.file_name().to_string_lossy().into_owned()))
        .collect();
    names.sort();
    for name in names {
        let file = format!("trajectories/{name}");
        if name.starts_with('.') {
            if temp_target(&name).is_some() {
                problems.push(Problem {
                    file,
                    batch: temp_target(&name).and_then(batch_of_file),
                    kind: ProblemKind::TempFile,
                    detail: "a part being written now, or left by a killed run".into(),
                });
            }
            continue;
        }
        if name == "best.parquet" && id.trajectories_best {
            continue;
        }
        match batch_of_file(&name) {
            Some(b)
                if verified
                    .get(&b)
                    .is_some_and(|v| v.record.trajectories.is_some()) => {}
            // The time histories of a batch not (yet) verified: its batch is missing already.
            Some(b) if b < id.batch_count && id.batch_has_trajectories(b) => {}
            _ => problems.push(stray(file)),
        }
    }
}

/// best.parquet holds the best cases `best`, byte for byte as recorded.
fn check_best(
    dir: &Path,
    id: &CampaignIdentity,
    best: &[Option<BestCase>],
) -> std::result::Result<(), String> {
    let want: Vec<u64> = best.iter().flatten().map(|b| b.case_id).collect();
    let rec: BestRecord = match read_best_record(dir)? {
        Some(r) => r,
        None => {
            return Err("not written yet (the run that completes the campaign writes it)".into())
        }
    };
    if rec.spec_hash != id.spec_hash {
        return Err("its record belongs to another spec".into());
    }
    if rec.case_ids != want {
        return Err(format!(
            "it holds cases {:?}, the best survivable cases are {want:?}",
            rec.case_ids
        ));
    }
    let path = trajectories_dir(dir).join("best.parquet");
    let file = fsio::open_regular(&path).map_err(|e| e.to_string())?;
    match (rec.file, file) {
        (None, None) => Ok(()),
        (None, Some(_)) => Err("there is no survivable case, yet the file exists".into()),
        (Some(_), None) => Err("missing".into()),
        (Some(d), Some(f)) => {
            let got = fsio::digest_file(&f).map_err(|e| e.to_string())?;
            if got == d {
                Ok(())
            } else {
                Err("its bytes are not those recorded when it was written".into())
            }
        }
    }
}

/// The batches `owned` of the campaign, against those verified.
fn shard_status(
    id: &CampaignIdentity,
    done: &BTreeMap<u64, VerifiedBatch>,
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
    let mut tally = Tally::default();
    for b in (0..id.batch_count).filter(|&b| owned(b)) {
        let range = id.batch_range(b);
        let n = range.end - range.start;
        s.batches_total += 1;
        s.cases_total += n;
        match done.get(&b) {
            Some(d) => {
                s.batches_done += 1;
                s.cases_done += n;
                tally.merge(&d.tally);
            }
            None => {
                s.missing_batches.push(b);
                push_range(&mut s.missing_cases, range);
            }
        }
    }
    s.status_counts = StatusCounts::from_array(tally.status_counts);
    s.survivable = tally.survivable;
    s.failed_case_ids = tally.failed_ids;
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
    fs::read_dir(cases_dir(dir)).map_or(0, |d| {
        d.filter_map(|e| e.ok())
            .filter(|e| {
                e.file_name()
                    .to_str()
                    .is_some_and(|n| batch_of_file(n).is_some())
            })
            .count()
    })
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
}
