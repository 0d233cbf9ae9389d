//! Checkpointing of a campaign's output directory.
//!
//! ```text
//! DIR/campaign.json                     identity: spec hash, tool version, case and batch counts
//! DIR/cases/batch-00000042.parquet      one finished batch (written to a temp name, fsynced, renamed)
//! DIR/manifests/shard-0000-of-0004.jsonl journal of one shard: a header, then one line per batch
//! DIR/locks/…                           advisory locks (flock), released by the kernel on any exit
//! ```
//!
//! The part files are the ground truth: a batch is done when its file exists, its footer is
//! intact, its row count is right and its metadata carries the current spec hash. The journal
//! records what each shard finished with per-batch aggregates, so summaries need not reread the
//! tables; a batch found on disk but missing from the journal (a crash between rename and
//! append, or a batch written under another shard split) is read back and journalled again.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use super::shard::Shard;
use crate::kernel::Status;

pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");
const FORMAT: u32 = 1;

/// What an output directory holds; written once, checked on every later run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignIdentity {
    pub format: u32,
    pub name: String,
    pub spec_hash: String,
    pub tool_version: String,
    pub total_cases: u64,
    pub batch_size: u64,
    pub batch_count: u64,
    pub vehicles: Vec<String>,
}

impl CampaignIdentity {
    pub fn new(
        name: &str,
        spec_hash: &str,
        total_cases: u64,
        batch_size: u64,
        vehicles: Vec<String>,
    ) -> Self {
        Self {
            format: FORMAT,
            name: name.to_string(),
            spec_hash: spec_hash.to_string(),
            tool_version: TOOL_VERSION.to_string(),
            total_cases,
            batch_size,
            batch_count: total_cases.div_ceil(batch_size),
            vehicles,
        }
    }

    /// Case ids of batch `b`.
    pub fn batch_range(&self, b: u64) -> std::ops::Range<u64> {
        let start = b * self.batch_size;
        start..(start + self.batch_size).min(self.total_cases)
    }
}

pub fn identity_path(dir: &Path) -> PathBuf {
    dir.join("campaign.json")
}

pub fn cases_dir(dir: &Path) -> PathBuf {
    dir.join("cases")
}

pub fn trajectories_dir(dir: &Path) -> PathBuf {
    dir.join("trajectories")
}

pub fn manifests_dir(dir: &Path) -> PathBuf {
    dir.join("manifests")
}

pub fn batch_file_name(b: u64) -> String {
    format!("batch-{b:08}.parquet")
}

/// Parses a batch number back from a part file name.
pub fn batch_of_file(name: &str) -> Option<u64> {
    name.strip_prefix("batch-")?
        .strip_suffix(".parquet")?
        .parse()
        .ok()
}

pub fn read_identity(dir: &Path) -> Result<Option<CampaignIdentity>> {
    let p = identity_path(dir);
    match fs::read_to_string(&p) {
        Ok(text) => Ok(Some(serde_json::from_str(&text).with_context(|| {
            format!("{} is not a campaign identity file", p.display())
        })?)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e).with_context(|| format!("reading {}", p.display())),
    }
}

/// Writes `bytes` to `path` so that a reader sees the old file or the new one, never a part
/// (the same temp file, fsync, rename, fsync protocol as the Parquet parts).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .context("a file name")?;
    crate::output::parquet::write_part_atomically(dir, name, |f| Ok(f.write_all(bytes)?))?;
    Ok(())
}

/// Makes a rename durable. Best effort: some file systems refuse to open directories.
pub fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Advisory locks on an output directory, held for the life of the run.
///
/// A whole-campaign run takes `DIR/locks/campaign` exclusively; a shard takes it shared plus
/// its own shard lock exclusively. So shards of one array job run side by side, while a second
/// copy of the same shard, or a whole run next to shards, is refused. flock locks vanish with
/// the process, so a killed run leaves no stale lock.
pub struct OutputLock {
    _files: Vec<File>,
}

impl OutputLock {
    pub fn acquire(dir: &Path, shard: Shard) -> Result<Self> {
        let locks = dir.join("locks");
        fs::create_dir_all(&locks).with_context(|| format!("creating {}", locks.display()))?;
        let open = |p: PathBuf| -> Result<File> {
            OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&p)
                .with_context(|| format!("opening lock file {}", p.display()))
        };
        let campaign = open(locks.join("campaign"))?;
        let busy = |what: &str| {
            anyhow::anyhow!(
                "{} is in use by another reentry run ({what}); wait for it to finish or choose another --output",
                dir.display()
            )
        };
        if shard.count == 1 {
            campaign
                .try_lock()
                .map_err(|_| busy("a run or shard holds its lock"))?;
            Ok(Self {
                _files: vec![campaign],
            })
        } else {
            campaign
                .try_lock_shared()
                .map_err(|_| busy("a whole-campaign run holds its lock"))?;
            let own = open(locks.join(format!("shard-{:04}-of-{:04}", shard.index, shard.count)))?;
            own.try_lock()
                .map_err(|_| busy(&format!("shard {shard} is already running")))?;
            Ok(Self {
                _files: vec![campaign, own],
            })
        }
    }
}

/// The best survivable case seen in a batch for one vehicle (lowest TPS fraction).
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

/// Aggregates of one finished batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatchRecord {
    pub batch: u64,
    pub rows: u64,
    /// Counts in the order of [`Status::ALL`].
    pub status_counts: [u64; 4],
    pub survivable: u64,
    pub best: Vec<BestCase>,
}

impl BatchRecord {
    pub fn new(batch: u64) -> Self {
        Self {
            batch,
            rows: 0,
            status_counts: [0; 4],
            survivable: 0,
            best: Vec::new(),
        }
    }

    /// Adds one case.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        vehicle_index: u16,
        case_id: u64,
        status: Status,
        survivable: bool,
        alpha_deg: f64,
        gamma_deg: f64,
        tps: f64,
        heat: f64,
        g: f64,
    ) {
        self.rows += 1;
        let si = Status::ALL
            .iter()
            .position(|s| *s == status)
            .expect("status listed");
        self.status_counts[si] += 1;
        if !survivable {
            return;
        }
        self.survivable += 1;
        let cand = BestCase {
            vehicle_index,
            case_id,
            alpha_deg,
            gamma_deg,
            tps_fraction_pct: tps,
            heat_load_j_cm2: heat,
            g_max_entry: g,
        };
        match self
            .best
            .iter_mut()
            .find(|b| b.vehicle_index == vehicle_index)
        {
            Some(b) => {
                if better(&cand, b) {
                    *b = cand;
                }
            }
            None => self.best.push(cand),
        }
    }
}

/// Lower TPS fraction wins; ties go to the lower case_id so the answer is order-independent.
pub fn better(a: &BestCase, b: &BestCase) -> bool {
    (a.tps_fraction_pct, a.case_id) < (b.tps_fraction_pct, b.case_id)
}

#[derive(Serialize, Deserialize)]
struct JournalHeader {
    journal: String,
    spec_hash: String,
    tool_version: String,
    shard: String,
    batch_size: u64,
}

/// Append-only record of the batches one shard finished (one JSON object per line).
pub struct Journal {
    file: File,
}

pub fn journal_path(dir: &Path, shard: Shard) -> PathBuf {
    manifests_dir(dir).join(format!(
        "shard-{:04}-of-{:04}.jsonl",
        shard.index, shard.count
    ))
}

impl Journal {
    /// Opens (creating with a header) the journal of `shard`.
    pub fn open(dir: &Path, shard: Shard, id: &CampaignIdentity) -> Result<Self> {
        let p = journal_path(dir, shard);
        fs::create_dir_all(manifests_dir(dir))?;
        let fresh = !p.exists() || fs::metadata(&p)?.len() == 0;
        let mut file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&p)
            .with_context(|| format!("opening {}", p.display()))?;
        if fresh {
            let h = JournalHeader {
                journal: "reentry batch journal".into(),
                spec_hash: id.spec_hash.clone(),
                tool_version: id.tool_version.clone(),
                shard: shard.to_string(),
                batch_size: id.batch_size,
            };
            writeln!(file, "{}", serde_json::to_string(&h)?)?;
            file.sync_all()?;
        }
        Ok(Self { file })
    }

    /// Appends one finished batch and makes it durable.
    pub fn append(&mut self, rec: &BatchRecord) -> Result<()> {
        let line = serde_json::to_string(rec)?;
        // One write call per line: a crash leaves at most one torn last line, which readers skip.
        self.file.write_all(format!("{line}\n").as_bytes())?;
        self.file.sync_data()?;
        Ok(())
    }
}

/// Every batch record in every journal of `dir` (first record per batch wins; torn or foreign
/// lines are skipped).
pub fn read_journals(dir: &Path) -> Result<BTreeMap<u64, BatchRecord>> {
    let mut out = BTreeMap::new();
    let md = manifests_dir(dir);
    let Ok(entries) = fs::read_dir(&md) else {
        return Ok(out);
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.extension().and_then(|e| e.to_str()) != Some("jsonl") {
            continue;
        }
        let f = File::open(&p).with_context(|| format!("opening {}", p.display()))?;
        for line in BufReader::new(f).lines() {
            let Ok(line) = line else { break };
            if let Ok(rec) = serde_json::from_str::<BatchRecord>(&line) {
                out.entry(rec.batch).or_insert(rec);
            }
        }
    }
    Ok(out)
}

/// Batches of `dir/cases` whose part file is complete and belongs to this spec. Invalid ones
/// (truncated, wrong row count, another spec) are deleted when `repair` is set, and left out.
pub fn finished_batches(
    dir: &Path,
    id: &CampaignIdentity,
    want: impl Fn(u64) -> bool,
    repair: bool,
) -> Result<BTreeSet<u64>> {
    let cases = cases_dir(dir);
    let mut done = BTreeSet::new();
    let Ok(entries) = fs::read_dir(&cases) else {
        return Ok(done);
    };
    for e in entries {
        let e = e?;
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        if let Some(b) = batch_of_file(name) {
            if !want(b) {
                continue;
            }
            let path = e.path();
            match part_is_valid(&path, id, b) {
                Ok(()) => {
                    done.insert(b);
                }
                Err(why) => {
                    if repair {
                        eprintln!("warning: redoing batch {b}: {} {why:#}", path.display());
                        fs::remove_file(&path)
                            .with_context(|| format!("removing {}", path.display()))?;
                    }
                }
            }
        } else if repair && name.starts_with(".batch-") && name.contains(".tmp-") {
            // A temp file of a batch this run owns was left by a crash: nobody will finish it.
            let b = name
                .trim_start_matches('.')
                .split(".parquet")
                .next()
                .and_then(|s| s.strip_prefix("batch-"))
                .and_then(|s| s.parse::<u64>().ok());
            if b.is_some_and(&want) {
                let _ = fs::remove_file(e.path());
            }
        }
    }
    Ok(done)
}

fn part_is_valid(path: &Path, id: &CampaignIdentity, b: u64) -> Result<()> {
    let footer = crate::output::parquet::read_part_footer(path)?;
    let expected = id.batch_range(b);
    if footer.num_rows != expected.end - expected.start {
        bail!(
            "has {} rows, expected {}",
            footer.num_rows,
            expected.end - expected.start
        );
    }
    match footer.metadata.get("reentry.spec_hash") {
        Some(h) if *h == id.spec_hash => Ok(()),
        Some(h) => bail!("belongs to another spec (hash {h})"),
        None => bail!("has no spec hash in its metadata"),
    }
}

/// Removes everything a run writes, for `--fresh`.
pub fn wipe(dir: &Path) -> Result<()> {
    for sub in [cases_dir(dir), trajectories_dir(dir), manifests_dir(dir)] {
        if sub.exists() {
            fs::remove_dir_all(&sub).with_context(|| format!("removing {}", sub.display()))?;
        }
    }
    let p = identity_path(dir);
    if p.exists() {
        fs::remove_file(&p).with_context(|| format!("removing {}", p.display()))?;
    }
    Ok(())
}
