//! The campaign runner: pending batches of this shard, in parallel, each flown, written and
//! journalled as a unit.
//!
//! Work is parallel over batches and, inside a batch, over cases (rayon's work stealing keeps
//! both cores busy for a one-batch campaign and for a million-case one alike). A batch's rows
//! live only until its file is written, so memory does not grow with the campaign.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use anyhow::{Context, Result};
use rayon::prelude::*;

use super::checkpoint::{
    self, batch_file_name, better, BatchRecord, BestCase, CampaignIdentity, Journal, OutputLock,
    TOOL_VERSION,
};
use super::expand::Expansion;
use super::row::{CaseRow, DENSITY_PROFILE_STEP_KM};
use super::shard::Shard;
use super::spec::CampaignSpec;
use crate::kernel::{simulate, simulate_recorded, Status, TrajectoryRecorder, TrajectorySample};
use crate::output::parquet::{
    read_parquet, write_cases_part, write_trajectories_part, CasesWriterOptions,
};
use crate::physics::atmosphere::standard_table;
use crate::physics::density::DispersedAtmosphere;

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub output_dir: PathBuf,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    pub shard: Shard,
    /// Discard what the directory holds and start over.
    pub fresh: bool,
    /// No progress output.
    pub quiet: bool,
}

/// A refusal to touch an output directory that holds another campaign (bad input: exit 2).
#[derive(Debug, thiserror::Error)]
pub enum Refusal {
    #[error(
        "{dir} holds results of a different spec (hash {found}, this spec {expected}); \
         rerun with --fresh to discard them, or choose another --output"
    )]
    SpecChanged {
        dir: String,
        found: String,
        expected: String,
    },
    #[error(
        "{dir} was written by reentry {found}, this is {expected}; results could differ, so \
         rerun with --fresh to start over, or use reentry {found}"
    )]
    VersionChanged {
        dir: String,
        found: String,
        expected: String,
    },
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
    /// Over all finished batches of this shard, in the order of [`Status::ALL`].
    pub status_counts: [u64; 4],
    pub survivable: u64,
    pub wall_s: f64,
    /// Of the cases computed in this run.
    pub cases_per_s: f64,
    /// Best survivable case per vehicle among this shard's finished batches.
    pub best: Vec<(String, BestCase)>,
    /// Whether every batch of the campaign (all shards) is now on disk.
    pub campaign_complete: bool,
    pub batches_missing: u64,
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
    let hash = spec.spec_hash();
    let id = CampaignIdentity::new(
        &spec.name,
        &hash,
        exp.total_cases(),
        spec.output.batch_size,
        exp.vehicle_names().to_vec(),
    );
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating output directory {}", dir.display()))?;
    let _lock = OutputLock::acquire(dir, if opts.fresh { Shard::WHOLE } else { opts.shard })?;
    prepare_directory(dir, &id, opts.fresh)?;

    let cases_dir = checkpoint::cases_dir(dir);
    std::fs::create_dir_all(&cases_dir)?;
    let mine = |b: u64| opts.shard.owns_batch(b);
    let on_disk = checkpoint::finished_batches(dir, &id, mine, true)?;
    let mut journalled = checkpoint::read_journals(dir)?;
    let mut journal = Journal::open(dir, opts.shard, &id)?;
    // Batches on disk but not journalled (crash between rename and append, or another split).
    for &b in &on_disk {
        if let std::collections::btree_map::Entry::Vacant(slot) = journalled.entry(b) {
            let rec =
                record_from_part(&cases_dir.join(batch_file_name(b)), b, exp.vehicle_names())?;
            journal.append(&rec)?;
            slot.insert(rec);
        }
    }

    let shard_batches: Vec<u64> = (0..id.batch_count).filter(|&b| mine(b)).collect();
    let pending: Vec<u64> = shard_batches
        .iter()
        .copied()
        .filter(|b| !on_disk.contains(b))
        .collect();
    let shard_cases: u64 = shard_batches
        .iter()
        .map(|&b| id.batch_range(b).count() as u64)
        .sum();
    let todo: u64 = pending
        .iter()
        .map(|&b| id.batch_range(b).count() as u64)
        .sum();

    let progress = super::progress::Progress::new(todo, opts.quiet);
    let journal = Mutex::new(journal);
    let computed = AtomicU64::new(0);
    let metadata = part_metadata(spec, &hash);
    let writer_opts = CasesWriterOptions {
        density_profile: spec.dispersions.density_profile.is_some(),
        metadata,
    };
    let ctx = BatchContext {
        spec,
        exp: &exp,
        id: &id,
        dir,
        writer_opts: &writer_opts,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let result: Result<Vec<BatchRecord>> = pool.install(|| {
        pending
            .par_iter()
            .map(|&b| {
                let rec = ctx.run_batch(b)?;
                journal.lock().expect("journal lock").append(&rec)?;
                computed.fetch_add(rec.rows, Ordering::Relaxed);
                progress.add(rec.rows, rec.status_counts[3]);
                Ok(rec)
            })
            .collect()
    });
    progress.finish();
    for rec in result? {
        journalled.insert(rec.batch, rec);
    }

    let wall_s = progress.elapsed().as_secs_f64();
    let mut status_counts = [0u64; 4];
    let mut survivable = 0;
    let mut best: Vec<Option<BestCase>> = vec![None; spec.vehicles.len()];
    for b in &shard_batches {
        let Some(rec) = journalled.get(b) else {
            continue;
        };
        for (t, c) in status_counts.iter_mut().zip(rec.status_counts) {
            *t += c;
        }
        survivable += rec.survivable;
        for c in &rec.best {
            let slot = &mut best[c.vehicle_index as usize];
            if slot.is_none_or(|s| better(c, &s)) {
                *slot = Some(*c);
            }
        }
    }
    let all_on_disk = checkpoint::finished_batches(dir, &id, |_| true, false)?;
    let complete = all_on_disk.len() as u64 == id.batch_count;
    if complete && spec.output.trajectories.as_ref().is_some_and(|t| t.best) {
        write_best_trajectories(spec, &exp, &id, dir, &writer_opts.metadata)?;
    }
    let computed_now = computed.load(Ordering::Relaxed);
    let summary = RunSummary {
        shard: opts.shard,
        output_dir: dir.clone(),
        shard_cases,
        computed_now,
        already_done: shard_cases - todo,
        status_counts,
        survivable,
        wall_s,
        cases_per_s: computed_now as f64 / wall_s.max(1e-9),
        best: best
            .into_iter()
            .enumerate()
            .filter_map(|(i, b)| b.map(|b| (exp.vehicle_names()[i].clone(), b)))
            .collect(),
        campaign_complete: complete,
        batches_missing: id.batch_count - all_on_disk.len() as u64,
    };
    Ok(summary)
}

/// Checks (or, for a new or `--fresh` directory, writes) the directory's identity.
fn prepare_directory(dir: &Path, id: &CampaignIdentity, fresh: bool) -> Result<()> {
    if fresh {
        checkpoint::wipe(dir)?;
    }
    match checkpoint::read_identity(dir)? {
        Some(found) => {
            if found.spec_hash != id.spec_hash {
                return Err(Refusal::SpecChanged {
                    dir: dir.display().to_string(),
                    found: found.spec_hash,
                    expected: id.spec_hash.clone(),
                }
                .into());
            }
            if found.tool_version != id.tool_version {
                return Err(Refusal::VersionChanged {
                    dir: dir.display().to_string(),
                    found: found.tool_version,
                    expected: id.tool_version.clone(),
                }
                .into());
            }
            Ok(())
        }
        None => checkpoint::write_atomic(
            &checkpoint::identity_path(dir),
            serde_json::to_string_pretty(id)?.as_bytes(),
        ),
    }
}

/// Key-value metadata of every part file: enough to know what produced it.
pub fn part_metadata(spec: &CampaignSpec, hash: &str) -> Vec<(String, String)> {
    vec![
        ("reentry.campaign".into(), spec.name.clone()),
        ("reentry.spec_hash".into(), hash.to_string()),
        ("reentry.tool_version".into(), TOOL_VERSION.to_string()),
        (
            "reentry.spec_path".into(),
            spec.source_path.display().to_string(),
        ),
        ("reentry.spec".into(), spec.source_text.clone()),
        (
            "reentry.density_perturbation_grid_km".into(),
            format!(
                "0:{DENSITY_PROFILE_STEP_KM}:{}",
                DENSITY_PROFILE_STEP_KM * (super::row::DENSITY_PROFILE_NODES - 1) as f64
            ),
        ),
    ]
}

struct BatchContext<'a> {
    spec: &'a CampaignSpec,
    exp: &'a Expansion<'a>,
    id: &'a CampaignIdentity,
    dir: &'a Path,
    writer_opts: &'a CasesWriterOptions,
}

impl BatchContext<'_> {
    /// Flies, writes and summarises batch `b`. Trajectories go out before the cases part, so a
    /// batch whose cases are on disk has its trajectories too.
    fn run_batch(&self, b: u64) -> Result<BatchRecord> {
        let every = self
            .spec
            .output
            .trajectories
            .as_ref()
            .map_or(0, |t| t.every);
        let interval = self
            .spec
            .output
            .trajectories
            .as_ref()
            .map_or(1.0, |t| t.interval_s);
        // Rows go straight into their vector (no second pass copying them), the few recorded
        // histories into another.
        let (rows, histories): (Vec<CaseRow>, Vec<Option<Vec<TrajectorySample>>>) = self
            .id
            .batch_range(b)
            .into_par_iter()
            .map(|case_id| {
                fly_case(
                    self.exp,
                    self.spec,
                    case_id,
                    every > 0 && case_id % every == 0,
                    interval,
                )
            })
            .unzip();
        let names = self.exp.vehicle_names();
        let mut traj: Vec<(u64, &str, TrajectorySample)> = Vec::new();
        for (row, samples) in rows.iter().zip(histories) {
            if let Some(s) = samples {
                let v = names[row.input.vehicle_index as usize].as_str();
                traj.extend(s.into_iter().map(|x| (row.input.case_id, v, x)));
            }
        }
        if !traj.is_empty() {
            let tdir = checkpoint::trajectories_dir(self.dir);
            std::fs::create_dir_all(&tdir)?;
            write_trajectories_part(
                &tdir,
                &batch_file_name(b),
                &traj,
                &self.writer_opts.metadata,
            )?;
        }
        write_cases_part(
            &checkpoint::cases_dir(self.dir),
            &batch_file_name(b),
            &rows,
            names,
            self.writer_opts,
        )
        .with_context(|| format!("writing batch {b}"))?;
        let mut rec = BatchRecord::new(b);
        for r in &rows {
            let (i, o) = (&r.input, &r.result);
            rec.add(
                i.vehicle_index,
                i.case_id,
                o.status,
                o.survivable,
                i.alpha_deg,
                i.gamma_deg,
                o.tps_fraction_pct,
                o.heat_load_j_cm2,
                o.g_max_entry,
            );
        }
        Ok(rec)
    }
}

/// Expands and flies one case (recording its time history when asked).
pub fn fly_case(
    exp: &Expansion<'_>,
    spec: &CampaignSpec,
    case_id: u64,
    record: bool,
    interval_s: f64,
) -> (CaseRow, Option<Vec<TrajectorySample>>) {
    let x = exp.case(case_id);
    let air = DispersedAtmosphere::new(
        standard_table(),
        x.density_scale,
        x.density_profile.as_ref().map(|p| &p[..]),
        DENSITY_PROFILE_STEP_KM * 1e3,
    );
    let (result, samples) = if record {
        let mut rec = TrajectoryRecorder::new(interval_s);
        let r = simulate_recorded(&x.case, &spec.kernel, &air, &mut rec);
        (r, Some(rec.samples))
    } else {
        (simulate(&x.case, &spec.kernel, &air), None)
    };
    (
        CaseRow {
            input: x.inputs,
            result,
        },
        samples,
    )
}

/// Re-flies the best survivable case of each vehicle over the whole campaign (all shards) with
/// its time history kept, into `trajectories/best.parquet`. Run by whichever shard completes
/// the campaign; two shards finishing together write the same bytes.
fn write_best_trajectories(
    spec: &CampaignSpec,
    exp: &Expansion<'_>,
    id: &CampaignIdentity,
    dir: &Path,
    metadata: &[(String, String)],
) -> Result<()> {
    let mut records = checkpoint::read_journals(dir)?;
    let cases_dir = checkpoint::cases_dir(dir);
    for b in 0..id.batch_count {
        if let std::collections::btree_map::Entry::Vacant(slot) = records.entry(b) {
            slot.insert(record_from_part(
                &cases_dir.join(batch_file_name(b)),
                b,
                exp.vehicle_names(),
            )?);
        }
    }
    let mut best: Vec<Option<BestCase>> = vec![None; spec.vehicles.len()];
    for c in records.values().flat_map(|r| r.best.iter()) {
        let slot = &mut best[c.vehicle_index as usize];
        if slot.is_none_or(|s| better(c, &s)) {
            *slot = Some(*c);
        }
    }
    let interval = spec
        .output
        .trajectories
        .as_ref()
        .map_or(1.0, |t| t.interval_s);
    let names = exp.vehicle_names();
    let mut samples: Vec<(u64, &str, TrajectorySample)> = Vec::new();
    for b in best.iter().flatten() {
        let (_, s) = fly_case(exp, spec, b.case_id, true, interval);
        let v = names[b.vehicle_index as usize].as_str();
        samples.extend(s.unwrap_or_default().into_iter().map(|x| (b.case_id, v, x)));
    }
    if samples.is_empty() {
        return Ok(());
    }
    let tdir = checkpoint::trajectories_dir(dir);
    std::fs::create_dir_all(&tdir)?;
    write_trajectories_part(&tdir, "best.parquet", &samples, metadata)?;
    Ok(())
}

/// Rebuilds a batch's aggregates from its part file.
fn record_from_part(path: &Path, b: u64, vehicle_names: &[String]) -> Result<BatchRecord> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, Int32Type, UInt64Type};
    let mut rec = BatchRecord::new(b);
    for batch in read_parquet(path)? {
        let col = |name: &str| {
            batch
                .column_by_name(name)
                .with_context(|| format!("{}: no column {name}", path.display()))
        };
        let ids = col("case_id")?.as_primitive::<UInt64Type>();
        let veh = col("vehicle")?.as_dictionary::<Int32Type>();
        let veh_values = veh.values().as_string::<i32>();
        let st = col("status")?.as_dictionary::<Int32Type>();
        let st_values = st.values().as_string::<i32>();
        let surv = col("survivable")?.as_boolean();
        let f = |name: &str| col(name).map(|c| c.as_primitive::<Float64Type>().clone());
        let (alpha, gamma, tps, heat, g) = (
            f("alpha_deg")?,
            f("gamma_deg")?,
            f("tps_fraction_pct")?,
            f("heat_load_j_cm2")?,
            f("g_max_entry")?,
        );
        for i in 0..batch.num_rows() {
            let vname = veh_values.value(veh.keys().value(i) as usize);
            let vi = vehicle_names
                .iter()
                .position(|n| n == vname)
                .with_context(|| format!("{}: unknown vehicle {vname}", path.display()))?;
            let sname = st_values.value(st.keys().value(i) as usize);
            let status = Status::ALL
                .into_iter()
                .find(|s| s.as_str() == sname)
                .with_context(|| format!("{}: unknown status {sname}", path.display()))?;
            rec.add(
                vi as u16,
                ids.value(i),
                status,
                surv.value(i),
                alpha.value(i),
                gamma.value(i),
                tps.value(i),
                heat.value(i),
                g.value(i),
            );
        }
    }
    Ok(rec)
}
