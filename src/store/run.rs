//! A campaign run (or resumed) on its output directory: lock, identity, verification of what
//! is on disk, quarantine of what is damaged or out of place, the pending batches flown
//! ([`crate::campaign::runner::fly_batches`]) into parts and journal, and the best-case
//! time histories once the whole campaign is verified.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::error::{Context, Result, StoreError};

use super::cases::CaseRecord;
use super::fsio::{self, temp_target, Kind};
use super::identity::{
    identity_path, read_identity, write_identity, CampaignIdentity, IdentityProblem,
};
use super::journal::{
    batch_file_name, batch_of_file, best_record_path, cases_dir, manifests_dir, read_journals,
    trajectories_dir, write_best_record, BatchRecord, BestRecord, Journal,
};
use super::parquet::{write_cases_part, write_trajectories_part, CasesWriterOptions};
use super::status::{self, inspect, ProblemKind, Verdict};
use super::verify::{BestCase, Damage, Tally};
use super::{identity_for, part_metadata};
use crate::campaign::expand::Expansion;
use crate::campaign::row::CaseRow;
use crate::campaign::runner::{
    fly_batches, fly_case, BatchSink, FlownBatch, History, RunError, Watch,
};
use crate::campaign::shard::Shard;
use crate::campaign::spec::CampaignSpec;
use crate::kernel::TrajectorySample;

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub output_dir: PathBuf,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    pub shard: Shard,
    /// Discard what the directory holds and start over.
    pub fresh: bool,
    /// How progress is shown (and whether an observer may stop the run).
    pub watch: Watch,
}

/// What a run did and what the shard's part of the campaign now holds.
#[derive(Clone, Debug)]
pub struct RunSummary {
    pub shard: Shard,
    pub output_dir: PathBuf,
    /// Cases of this shard, all batches.
    pub shard_cases: u64,
    pub computed_now: u64,
    pub already_done: u64,
    /// Over all verified batches of this shard, in the order of [`crate::kernel::Status::ALL`].
    pub status_counts: [u64; 4],
    pub survivable: u64,
    pub wall_s: f64,
    /// Of the cases computed in this run.
    pub cases_per_s: f64,
    /// Best survivable case per vehicle among this shard's batches.
    pub best: Vec<(String, BestCase)>,
    /// What `reentry status` says of the whole directory now.
    pub verdict: Verdict,
    pub batches_missing: u64,
    /// Files repaired or moved to quarantine before the run, one line each.
    pub repairs: Vec<String>,
    /// The terminal-point references, when a law is that one.
    pub references: Option<ReferencesUsed>,
}

/// The terminal-point references of a run: how many, and whether they were read back from the
/// verified `guidance-reference.parquet` or computed (in `seconds`, included in `wall_s`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferencesUsed {
    pub count: u64,
    pub reused: bool,
    pub seconds: f64,
}

impl RunSummary {
    pub fn failed(&self) -> u64 {
        self.status_counts[3]
    }
}

/// Runs (or resumes) the shard `opts.shard` of `spec` into `opts.output_dir`.
pub fn run(spec: &CampaignSpec, opts: &RunOptions) -> Result<RunSummary> {
    let dir = &opts.output_dir;
    let exp = Expansion::new(spec);
    let id = identity_for(spec);
    match Kind::at(dir)? {
        Kind::Missing | Kind::Dir => {}
        Kind::Symlink if dir.is_dir() => {}
        _ => return Err(StoreError::NotADirectory(dir.clone())),
    }
    fs::create_dir_all(dir).map_err(|e| StoreError::io("creating output directory", dir, e))?;
    let shard = opts.shard;
    let _lock =
        super::lock::OutputLock::acquire(dir, if opts.fresh { Shard::WHOLE } else { shard })?;
    let mut repairs = Vec::new();
    if opts.fresh {
        wipe(dir)?;
    }
    let writer = CampaignWriter::open(dir, spec, shard, &mut repairs)?;
    let journals = read_journals(dir, &id)?;
    let owned = |b: u64| shard.owns_batch(b);

    // What this shard already has, verified; everything of its own that fails is moved aside.
    let mut problems = Vec::new();
    let listed = status::list_cases(dir, &id, &mut problems);
    let mine: BTreeSet<u64> = listed.iter().copied().filter(|&b| owned(b)).collect();
    let (verified, damaged) = status::verify_listed(dir, &id, &journals, &mine);
    for (b, d) in &damaged {
        repairs.push(format!(
            "redoing batch {b}: {}",
            status::damage_problem(*b, d).detail
        ));
        quarantine_batch(dir, *b, d)?;
    }
    clean_cases_dir(dir, shard, &problems, &mut repairs)?;
    clean_trajectories_dir(dir, &id, shard, &verified, &mut repairs)?;
    if shard.count == 1 {
        remove_temps(&manifests_dir(dir), |_| true)?;
        remove_temps(dir, |name| name == "campaign.json")?;
    }
    let warn = |r: &String| {
        if let Some(o) = &opts.watch.observer {
            o.warning(r);
        }
    };
    repairs.iter().for_each(warn);

    let pending: Vec<(u64, std::ops::Range<u64>)> = (0..id.batch_count)
        .filter(|&b| owned(b) && !verified.contains_key(&b))
        .map(|b| (b, id.batch_range(b)))
        .collect();
    let todo: u64 = pending.iter().map(|(_, r)| r.end - r.start).sum();
    // The terminal-point references, before any case flies them: read back when the stored file
    // verifies, else computed (a cancel stops that too) and stored for the analyst and the
    // next run.
    let metadata = super::part_metadata(spec, &id.spec_hash);
    let mut moved = Vec::new();
    let started = std::time::Instant::now();
    let prepared = super::references::prepare(
        dir,
        spec,
        &id,
        &exp,
        &metadata,
        &opts.watch.cancel,
        &mut moved,
    );
    moved.iter().for_each(warn);
    let Some(reused) = prepared? else {
        return Err(StoreError::Interrupted {
            done: 0,
            total: todo,
        });
    };
    let references = id.guidance_reference.then(|| ReferencesUsed {
        count: exp.references().tables.len() as u64,
        reused,
        seconds: started.elapsed().as_secs_f64(),
    });
    repairs.extend(moved);

    let flown = fly_batches(spec, &exp, &pending, opts.threads, &opts.watch, &writer).map_err(
        |e| match e {
            RunError::Sink(e) => e,
            RunError::Threads(e) => StoreError::Threads(e.to_string()),
            RunError::Interrupted { done, total } => StoreError::Interrupted { done, total },
        },
    )?;

    let mut tally = Tally::default();
    for v in verified.values() {
        tally.merge(&v.tally);
    }
    tally.merge(&writer.tally());

    // Other shards' batches are first looked for cheaply (a part of a journalled size): a shard
    // of a large array that finishes while others run must not read the whole campaign. Once
    // everything seems there, the whole directory is verified as `status` sees it, and the
    // best-case histories are written.
    let others_missing = batches_not_seen(dir, &id, shard)?;
    let (verdict, batches_missing) = if others_missing > 0 {
        (Verdict::Incomplete, others_missing)
    } else {
        let mut st = inspect(dir, None)?;
        let best_pending = st.batches_done == id.batch_count
            && st
                .problems
                .iter()
                .any(|p| p.kind == ProblemKind::BestTrajectories);
        if best_pending {
            write_best_trajectories(spec, &exp, &id, dir, &writer.opts.metadata, &st.best)?;
            st = inspect(dir, None)?;
        }
        (st.verdict, id.batch_count - st.batches_done)
    };

    let shard_cases: u64 = (0..id.batch_count)
        .filter(|&b| owned(b))
        .map(|b| id.batch_rows(b))
        .sum();
    Ok(RunSummary {
        shard,
        output_dir: dir.clone(),
        shard_cases,
        computed_now: flown.cases,
        already_done: shard_cases - todo,
        status_counts: tally.status_counts,
        survivable: tally.survivable,
        // The references are part of the run's work (tens of seconds per 1,000 targets).
        wall_s: flown.wall_s + references.as_ref().map_or(0.0, |r| r.seconds),
        cases_per_s: flown.cases as f64
            / (flown.wall_s + references.as_ref().map_or(0.0, |r| r.seconds)).max(1e-9),
        references,
        best: tally
            .best
            .iter()
            .enumerate()
            .filter_map(|(i, b)| b.map(|b| (id.vehicles[i].clone(), b)))
            .collect(),
        verdict,
        batches_missing,
        repairs,
    })
}

/// Batches of other shards without a cases part of a size some journal recorded for it: a
/// lower bound of what is missing, from file sizes alone (no part is read).
fn batches_not_seen(dir: &Path, id: &CampaignIdentity, shard: Shard) -> Result<u64> {
    if shard.count == 1 {
        return Ok(0);
    }
    let journals = read_journals(dir, id)?;
    let cases = cases_dir(dir);
    let mut missing = 0;
    for b in (0..id.batch_count).filter(|&b| !shard.owns_batch(b)) {
        let size = fs::symlink_metadata(cases.join(batch_file_name(b)))
            .ok()
            .filter(|m| m.file_type().is_file())
            .map(|m| m.len());
        if !size.is_some_and(|n| journals.of(b).iter().any(|r| r.cases.bytes == n)) {
            missing += 1;
        }
    }
    Ok(missing)
}

/// Checks (or, for a new directory, writes) the directory's identity. A damaged one is
/// rewritten from the spec when the parts do not say it belonged to another spec.
fn prepare_identity(dir: &Path, id: &CampaignIdentity, repairs: &mut Vec<String>) -> Result<()> {
    let ip = identity_path(dir);
    match read_identity(dir).map_err(|e| StoreError::io("reading", &ip, e))? {
        Ok(found) if found == *id => Ok(()),
        Ok(found) if found.spec_hash != id.spec_hash => Err(StoreError::SpecChanged {
            dir: dir.to_path_buf(),
            found: found.spec_hash,
            expected: id.spec_hash.clone(),
        }),
        Ok(_) => {
            repairs.push(format!(
                "{} disagreed with the spec of the same hash; rewritten",
                ip.display()
            ));
            write_identity(dir, id)
        }
        Err(IdentityProblem::Missing) => write_identity(dir, id),
        Err(IdentityProblem::OtherVersion(v)) => Err(StoreError::VersionChanged {
            dir: dir.to_path_buf(),
            found: v,
            expected: id.tool_version.clone(),
        }),
        Err(IdentityProblem::Damaged(why)) => {
            if let Some(other) = status::identity_from_parts(dir) {
                if other.spec_hash != id.spec_hash {
                    return Err(StoreError::SpecChanged {
                        dir: dir.to_path_buf(),
                        found: other.spec_hash,
                        expected: id.spec_hash.clone(),
                    });
                }
            }
            let to = if Kind::at(&ip)? == Kind::Missing {
                None
            } else {
                Some(fsio::quarantine(dir, &ip, "damaged")?)
            };
            repairs.push(format!(
                "{} was damaged ({why}){}; rewritten from the spec",
                ip.display(),
                to.map(|t| format!(", moved to {}", t.display()))
                    .unwrap_or_default()
            ));
            write_identity(dir, id)
        }
    }
}

/// Moves the damaged files of batch `b` to quarantine (the batch is then flown again).
fn quarantine_batch(dir: &Path, b: u64, d: &Damage) -> Result<()> {
    let name = batch_file_name(b);
    let cases = cases_dir(dir).join(&name);
    if d.in_cases_part() && Kind::at(&cases)? != Kind::Missing {
        fsio::quarantine(dir, &cases, "damaged")?;
    }
    // The time histories are rewritten with the batch; only damaged ones, or something a
    // rename cannot replace, are moved aside.
    let traj = trajectories_dir(dir).join(&name);
    let kind = Kind::at(&traj)?;
    if kind != Kind::Missing && (matches!(d, Damage::Trajectories(_)) || kind != Kind::File) {
        fsio::quarantine(dir, &traj, "damaged")?;
    }
    Ok(())
}

/// Moves what does not belong in `cases/` to quarantine and removes the shard's stale
/// temporary files. Batch-named files go only through their owner, so shards running side by
/// side never move each other's work.
fn clean_cases_dir(
    dir: &Path,
    shard: Shard,
    problems: &[status::Problem],
    repairs: &mut Vec<String>,
) -> Result<()> {
    for p in problems {
        let path = dir.join(&p.file);
        match p.kind {
            ProblemKind::NoSuchBatch if p.batch.is_some_and(|b| shard.owns_batch(b)) => {
                quarantine_if_present(dir, &path, "no-such-batch", repairs)?
            }
            ProblemKind::StrayFile => quarantine_if_present(dir, &path, "stray", repairs)?,
            ProblemKind::TempFile if p.batch.is_some_and(|b| shard.owns_batch(b)) => {
                let _ = fs::remove_file(&path);
            }
            _ => {}
        }
    }
    Ok(())
}

fn quarantine_if_present(
    dir: &Path,
    path: &Path,
    reason: &str,
    repairs: &mut Vec<String>,
) -> Result<()> {
    match fsio::quarantine(dir, path, reason) {
        Ok(to) => {
            repairs.push(format!(
                "{} is not part of the campaign; moved to {}",
                path.display(),
                to.display()
            ));
            Ok(())
        }
        // Another shard moved it first.
        Err(e) if Kind::at(path)? == Kind::Missing => {
            let _ = e;
            Ok(())
        }
        Err(e) => Err(e),
    }
}

/// The same for `trajectories/`: a batch part no verified record names is moved aside by its
/// owner (the batch is flown again), anything else not ours by any shard.
fn clean_trajectories_dir(
    dir: &Path,
    id: &CampaignIdentity,
    shard: Shard,
    verified: &BTreeMap<u64, super::verify::VerifiedBatch>,
    repairs: &mut Vec<String>,
) -> Result<()> {
    let tdir = trajectories_dir(dir);
    let Ok(entries) = fs::read_dir(&tdir) else {
        return Ok(());
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| Some(e.ok()?.file_name().to_string_lossy().into_owned()))
        .collect();
    names.sort();
    for name in names {
        let path = tdir.join(&name);
        if name.starts_with('.') {
            let owner = match temp_target(&name) {
                Some("best.parquet") => shard.count == 1,
                Some(t) => batch_of_file(t).is_some_and(|b| shard.owns_batch(b)),
                None => false,
            };
            if owner {
                let _ = fs::remove_file(&path);
            }
            continue;
        }
        if name == "best.parquet" && id.trajectories_best {
            continue;
        }
        match batch_of_file(&name) {
            Some(b) if b < id.batch_count && id.batch_has_trajectories(b) => {
                // Left by a batch that never finished, it is replaced when the batch is
                // written again, unless it is something a rename cannot replace.
                if shard.owns_batch(b)
                    && !verified.contains_key(&b)
                    && Kind::at(&path)? == Kind::Dir
                {
                    fsio::quarantine(dir, &path, "not-a-file")?;
                }
            }
            Some(b) if !shard.owns_batch(b) => {}
            _ => quarantine_if_present(dir, &path, "stray", repairs)?,
        }
    }
    Ok(())
}

/// Removes hidden temporary files in `dir` whose final name passes `owned`.
fn remove_temps(dir: &Path, owned: impl Fn(&str) -> bool) -> Result<()> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if temp_target(&name).is_some_and(&owned) {
            let _ = fs::remove_file(e.path());
        }
    }
    Ok(())
}

/// Removes everything a run writes, for `--fresh`.
fn wipe(dir: &Path) -> Result<()> {
    for sub in [
        "cases",
        "trajectories",
        "manifests",
        "figures",
        "quarantine",
    ] {
        let p = dir.join(sub);
        match Kind::at(&p)? {
            Kind::Missing => {}
            Kind::Dir => fs::remove_dir_all(&p).map_err(|e| StoreError::io("removing", &p, e))?,
            _ => fs::remove_file(&p).map_err(|e| StoreError::io("removing", &p, e))?,
        }
    }
    // A file of ours; anything else in its place (a directory, a FIFO) is left for the run's
    // preparation of the references to move to quarantine/ (never deleted).
    let p = super::references::reference_path(dir);
    if Kind::at(&p)? == Kind::File {
        fs::remove_file(&p).map_err(|e| StoreError::io("removing", &p, e))?;
    }
    let p = identity_path(dir);
    if Kind::at(&p)? != Kind::Missing {
        fs::remove_file(&p).map_err(|e| StoreError::io("removing", &p, e))?;
    }
    Ok(())
}

/// Writes a campaign's batches into its directory: time histories first, then the cases part,
/// then the journal line with both digests (so a journalled batch has all its files). It is
/// the runner's [`BatchSink`], and usable alone to store rows flown elsewhere.
pub struct CampaignWriter {
    dir: PathBuf,
    id: CampaignIdentity,
    opts: CasesWriterOptions,
    journal: Mutex<Journal>,
    tallies: Mutex<BTreeMap<u64, Tally>>,
}

impl CampaignWriter {
    /// Opens `dir` to write batches of `spec` as `shard`: the identity is written or checked
    /// (a different spec is refused) and the shard's journal opened. The caller holds the
    /// directory's lock ([`super::lock::OutputLock`]); `repairs` hears what was repaired.
    pub fn open(
        dir: &Path,
        spec: &CampaignSpec,
        shard: Shard,
        repairs: &mut Vec<String>,
    ) -> Result<Self> {
        let id = identity_for(spec);
        fs::create_dir_all(dir).map_err(|e| StoreError::io("creating", dir, e))?;
        prepare_identity(dir, &id, repairs)?;
        for sub in [cases_dir(dir), trajectories_dir(dir), manifests_dir(dir)] {
            fs::create_dir_all(&sub).map_err(|e| StoreError::io("creating", &sub, e))?;
        }
        let journal = Journal::open(dir, shard, &id, &mut |w| repairs.push(w))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            opts: CasesWriterOptions {
                density_profile: spec.dispersions.density_profile.is_some(),
                metadata: part_metadata(spec, &id.spec_hash),
            },
            id,
            journal: Mutex::new(journal),
            tallies: Mutex::new(BTreeMap::new()),
        })
    }

    pub fn identity(&self) -> &CampaignIdentity {
        &self.id
    }

    /// Writes batch `b`: `rows` are its cases in case-id order, `histories` the time
    /// histories of those the campaign keeps.
    pub fn write_batch(&self, b: u64, rows: &[CaseRow], histories: &[History]) -> Result<()> {
        let file = batch_file_name(b);
        let names = &self.id.vehicles;
        let trajectories = if histories.is_empty() {
            None
        } else {
            let samples: Vec<(u64, &str, TrajectorySample)> = histories
                .iter()
                .flat_map(|h| {
                    let v = names[usize::from(h.vehicle_index)].as_str();
                    h.samples.iter().map(move |s| (h.case_id, v, *s))
                })
                .collect();
            let (_, d) = write_trajectories_part(
                &trajectories_dir(&self.dir),
                &file,
                &samples,
                &self.opts.metadata,
            )
            .with_context(|| format!("writing the time histories of batch {b}"))?;
            Some(d)
        };
        let (_, cases) = write_cases_part(&cases_dir(&self.dir), &file, rows, names, &self.opts)
            .with_context(|| format!("writing batch {b}"))?;
        self.journal
            .lock()
            .expect("journal lock")
            .append(&BatchRecord {
                batch: b,
                rows: rows.len() as u64,
                cases,
                trajectories,
            })?;
        let mut t = Tally::default();
        for r in rows {
            t.add(&CaseRecord::from(r));
        }
        self.tallies.lock().expect("tally lock").insert(b, t);
        Ok(())
    }

    /// The tally of every batch written so far.
    fn tally(&self) -> Tally {
        let mut t = Tally::default();
        for x in self.tallies.lock().expect("tally lock").values() {
            t.merge(x);
        }
        t
    }
}

impl BatchSink for CampaignWriter {
    type Error = StoreError;
    fn batch(&self, flown: FlownBatch<'_>) -> Result<()> {
        self.write_batch(flown.batch, flown.rows, flown.histories)
    }
}

/// Re-flies the best survivable case of each vehicle over the whole campaign with its time
/// history kept, into `trajectories/best.parquet`, and records it. Run by whichever shard
/// completes the campaign; two shards finishing together write the same bytes.
fn write_best_trajectories(
    spec: &CampaignSpec,
    exp: &Expansion<'_>,
    id: &CampaignIdentity,
    dir: &Path,
    metadata: &[(String, String)],
    best: &[Option<BestCase>],
) -> Result<()> {
    let interval = spec
        .output
        .trajectories
        .as_ref()
        .map_or(1.0, |t| t.interval_s);
    let names = exp.vehicle_names();
    let mut samples: Vec<(u64, &str, TrajectorySample)> = Vec::new();
    let mut case_ids = Vec::new();
    for b in best.iter().flatten() {
        let (_, s) = fly_case(exp, spec, b.case_id, true, interval);
        let v = names[usize::from(b.vehicle_index)].as_str();
        samples.extend(s.unwrap_or_default().into_iter().map(|x| (b.case_id, v, x)));
        case_ids.push(b.case_id);
    }
    let tdir = trajectories_dir(dir);
    let file = if samples.is_empty() {
        None
    } else {
        Some(write_trajectories_part(&tdir, "best.parquet", &samples, metadata)?.1)
    };
    write_best_record(
        dir,
        &BestRecord {
            spec_hash: id.spec_hash.clone(),
            case_ids,
            file,
        },
    )
    .with_context(|| format!("writing {}", best_record_path(dir).display()))
}
