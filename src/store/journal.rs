//! The journals: per shard, an append-only record of the batches it finished, each with the
//! digests of the part files it wrote. A part is trusted only when its bytes are those a
//! journal recorded (see [`super::verify`]); the journals hold no counts, so nothing in them
//! can disagree with the tables.
//!
//! ```text
//! DIR/manifests/shard-0000-of-0004.jsonl   a header line, then one line per finished batch
//! DIR/manifests/best-trajectories.json     what trajectories/best.parquet holds, and its digest
//! ```

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::error::{Result, StoreError};
use serde::{Deserialize, Serialize};

use super::fsio::{self, Digest, Kind};
use super::identity::{CampaignIdentity, FORMAT};
use crate::campaign::shard::Shard;

/// Longest journal line read; ours are about 150 bytes.
const MAX_LINE: usize = 4096;
/// best-trajectories.json lists one case per vehicle.
const MAX_BEST_RECORD_BYTES: u64 = 4 << 20;

pub(crate) fn cases_dir(dir: &Path) -> PathBuf {
    dir.join("cases")
}

pub(crate) fn trajectories_dir(dir: &Path) -> PathBuf {
    dir.join("trajectories")
}

pub(crate) fn manifests_dir(dir: &Path) -> PathBuf {
    dir.join("manifests")
}

pub fn batch_file_name(b: u64) -> String {
    format!("batch-{b:08}.parquet")
}

/// Parses a batch number back from a part file name (`batch-NNNNNNNN.parquet`, 8 or more
/// digits).
pub(crate) fn batch_of_file(name: &str) -> Option<u64> {
    let digits = name.strip_prefix("batch-")?.strip_suffix(".parquet")?;
    if digits.len() < 8 || !digits.bytes().all(|c| c.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// One finished batch: which files it wrote, byte for byte.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatchRecord {
    pub batch: u64,
    pub rows: u64,
    /// `cases/batch-N.parquet`.
    pub cases: Digest,
    /// `trajectories/batch-N.parquet`, when the batch keeps time histories.
    pub trajectories: Option<Digest>,
}

#[derive(Serialize, Deserialize)]
struct JournalHeader {
    journal: String,
    format: u32,
    spec_hash: String,
    tool_version: String,
    shard: String,
    batch_size: u64,
}

const JOURNAL_TAG: &str = "reentry batch journal";

pub(crate) fn journal_path(dir: &Path, shard: Shard) -> PathBuf {
    manifests_dir(dir).join(format!(
        "shard-{:04}-of-{:04}.jsonl",
        shard.index, shard.count
    ))
}

/// Parses `shard-IIII-of-NNNN.jsonl`.
pub(crate) fn journal_shard(name: &str) -> Option<(u64, u64)> {
    let (i, n) = name
        .strip_prefix("shard-")?
        .strip_suffix(".jsonl")?
        .split_once("-of-")?;
    let (i, n) = (i.parse().ok()?, n.parse().ok()?);
    (n > 0 && i < n).then_some((i, n))
}

/// The open journal of one shard.
pub(crate) struct Journal {
    file: File,
    path: PathBuf,
}

impl Journal {
    /// Opens (creating with a header) the journal of `shard`. A journal that is not a regular
    /// file (a symlink is never written through), has no header of this spec, or cannot be
    /// read is moved to quarantine and started anew; `warn` hears why.
    pub fn open(
        dir: &Path,
        shard: Shard,
        id: &CampaignIdentity,
        warn: &mut dyn FnMut(String),
    ) -> Result<Self> {
        let p = journal_path(dir, shard);
        let md = manifests_dir(dir);
        fs::create_dir_all(&md).map_err(|e| StoreError::io("creating", &md, e))?;
        let kind = Kind::at(&p)?;
        let mut bad = match kind {
            Kind::Missing | Kind::File => None,
            other => Some(other.describe().to_string()),
        };
        if kind == Kind::File && bad.is_none() {
            bad = match read_header(&p) {
                Ok(None) => None,
                Ok(Some(h)) if h.spec_hash == id.spec_hash && h.format == FORMAT => None,
                Ok(Some(h)) => Some(format!("written for another spec (hash {})", h.spec_hash)),
                Err(why) => Some(why),
            };
        }
        if let Some(why) = bad {
            let to = fsio::quarantine(dir, &p, "journal")?;
            warn(format!(
                "{} is {why}; moved to {} and started anew",
                p.display(),
                to.display()
            ));
        }
        let mut o = OpenOptions::new();
        o.create(true).read(true).append(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            o.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
        }
        let mut file = o.open(&p).map_err(|e| StoreError::io("opening", &p, e))?;
        let io = |e| StoreError::io("writing", &p, e);
        let len = file.metadata().map_err(io)?.len();
        if len == 0 {
            let h = JournalHeader {
                journal: JOURNAL_TAG.into(),
                format: FORMAT,
                spec_hash: id.spec_hash.clone(),
                tool_version: id.tool_version.clone(),
                shard: shard.to_string(),
                batch_size: id.batch_size,
            };
            let line = serde_json::to_string(&h).expect("a journal header serialises");
            writeln!(file, "{line}").map_err(io)?;
            file.sync_all().map_err(io)?;
        } else {
            // A torn last line (a crash mid-append) must not swallow the next record.
            let mut last = [0u8; 1];
            file.seek(SeekFrom::Start(len - 1)).map_err(io)?;
            file.read_exact(&mut last).map_err(io)?;
            if last[0] != b'\n' {
                file.write_all(b"\n").map_err(io)?;
                file.sync_data().map_err(io)?;
            }
        }
        Ok(Self { file, path: p })
    }

    /// Appends one finished batch and makes it durable.
    pub fn append(&mut self, rec: &BatchRecord) -> Result<()> {
        let line = serde_json::to_string(rec).expect("a batch record serialises") + "\n";
        let io = |e| StoreError::io("appending to", &self.path, e);
        // One write call per line: a crash leaves at most one torn last line, which readers skip.
        self.file.write_all(line.as_bytes()).map_err(io)?;
        self.file.sync_data().map_err(io)?;
        Ok(())
    }
}

/// The header of a journal file, `Ok(None)` for an empty one.
fn read_header(p: &Path) -> std::result::Result<Option<JournalHeader>, String> {
    let file = fsio::open_regular(p)
        .map_err(|e| e.to_string())?
        .ok_or("missing")?;
    let mut lines = Lines::new(file);
    match lines.next_line() {
        Ok(None) => Ok(None),
        Ok(Some(Some(line))) => match serde_json::from_slice::<JournalHeader>(&line) {
            Ok(h) if h.journal == JOURNAL_TAG => Ok(Some(h)),
            _ => Err("not a reentry journal (no header)".into()),
        },
        Ok(Some(None)) => Err("not a reentry journal (no header)".into()),
        Err(e) => Err(e.to_string()),
    }
}

/// Lines of a file, each at most [`MAX_LINE`] bytes (`Some(None)` for a longer one, skipped).
struct Lines {
    r: BufReader<File>,
}

impl Lines {
    fn new(f: File) -> Self {
        Self {
            r: BufReader::new(f),
        }
    }

    fn next_line(&mut self) -> std::io::Result<Option<Option<Vec<u8>>>> {
        let mut line = Vec::new();
        let mut too_long = false;
        loop {
            let buf = self.r.fill_buf()?;
            if buf.is_empty() {
                return Ok(if line.is_empty() && !too_long {
                    None
                } else if too_long {
                    Some(None)
                } else {
                    // A last line without its newline is torn: skip it.
                    Some(None)
                });
            }
            let (chunk, done) = match buf.iter().position(|&c| c == b'\n') {
                Some(i) => (&buf[..i], Some(i + 1)),
                None => (buf, None),
            };
            if !too_long {
                if line.len() + chunk.len() > MAX_LINE {
                    too_long = true;
                    line.clear();
                } else {
                    line.extend_from_slice(chunk);
                }
            }
            let used = done.unwrap_or(buf.len());
            self.r.consume(used);
            if done.is_some() {
                return Ok(Some(if too_long { None } else { Some(line) }));
            }
        }
    }
}

/// One journal file of this spec.
#[derive(Clone, Debug)]
pub struct JournalFile {
    pub path: PathBuf,
    pub index: u64,
    pub count: u64,
}

/// A journal (or other file of `manifests/`) that was not read.
#[derive(Clone, Debug)]
pub struct JournalProblem {
    pub path: PathBuf,
    pub detail: String,
}

/// What the journals of a directory say.
#[derive(Clone, Debug, Default)]
pub struct Journals {
    /// Every record of every journal of this spec, per batch, in file order.
    pub records: BTreeMap<u64, Vec<BatchRecord>>,
    pub files: Vec<JournalFile>,
    pub problems: Vec<JournalProblem>,
}

impl Journals {
    /// The records of batch `b`.
    pub fn of(&self, b: u64) -> &[BatchRecord] {
        self.records.get(&b).map_or(&[], Vec::as_slice)
    }
}

/// Reads every journal of `dir` written for `id`'s spec. Journals of another spec, symlinks,
/// FIFOs and unreadable files are listed as problems and not read; torn, overlong or foreign
/// lines are skipped.
pub(crate) fn read_journals(dir: &Path, id: &CampaignIdentity) -> Result<Journals> {
    let mut out = Journals::default();
    let md = manifests_dir(dir);
    let Ok(entries) = fs::read_dir(&md) else {
        return Ok(out);
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        let Some((index, count)) = p
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(journal_shard)
        else {
            continue;
        };
        let problem = |detail: String| JournalProblem {
            path: p.clone(),
            detail,
        };
        let file = match fsio::open_regular(&p) {
            Ok(Some(f)) => f,
            Ok(None) => continue,
            Err(e) => {
                out.problems.push(problem(format!("{e}; not read")));
                continue;
            }
        };
        let mut lines = Lines::new(file);
        let header = match lines.next_line() {
            Ok(None) => continue, // created, nothing written yet
            Ok(Some(Some(h))) => serde_json::from_slice::<JournalHeader>(&h).ok(),
            Ok(Some(None)) => None,
            Err(e) => {
                out.problems
                    .push(problem(format!("unreadable ({e}); not read")));
                continue;
            }
        };
        match header {
            Some(h) if h.journal == JOURNAL_TAG && h.spec_hash == id.spec_hash => {}
            Some(h) if h.journal == JOURNAL_TAG => {
                out.problems.push(problem(format!(
                    "written for another spec (hash {}); ignored",
                    h.spec_hash
                )));
                continue;
            }
            _ => {
                out.problems
                    .push(problem("has no journal header; ignored".into()));
                continue;
            }
        }
        loop {
            match lines.next_line() {
                Ok(None) => break,
                Ok(Some(Some(line))) => {
                    if let Ok(rec) = serde_json::from_slice::<BatchRecord>(&line) {
                        if rec.batch < id.batch_count {
                            out.records.entry(rec.batch).or_default().push(rec);
                        }
                    }
                }
                Ok(Some(None)) => {}
                Err(e) => {
                    out.problems
                        .push(problem(format!("read stopped early ({e})")));
                    break;
                }
            }
        }
        out.files.push(JournalFile {
            path: p.clone(),
            index,
            count,
        });
    }
    Ok(out)
}

/// What `trajectories/best.parquet` holds: the best survivable case of each vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct BestRecord {
    pub spec_hash: String,
    /// In vehicle order; empty when no case was survivable (then there is no file).
    pub case_ids: Vec<u64>,
    pub file: Option<Digest>,
}

pub(crate) fn best_record_path(dir: &Path) -> PathBuf {
    manifests_dir(dir).join("best-trajectories.json")
}

pub(crate) fn read_best_record(dir: &Path) -> std::result::Result<Option<BestRecord>, String> {
    let p = best_record_path(dir);
    match fsio::read_small(&p, MAX_BEST_RECORD_BYTES) {
        Ok(None) => Ok(None),
        Ok(Some(bytes)) => serde_json::from_slice(&bytes)
            .map(Some)
            .map_err(|e| format!("not a best-trajectories record: {e}")),
        Err(e) => Err(e.to_string()),
    }
}

pub(crate) fn write_best_record(dir: &Path, rec: &BestRecord) -> Result<()> {
    let md = manifests_dir(dir);
    fs::create_dir_all(&md).map_err(|e| StoreError::io("creating", &md, e))?;
    let text = serde_json::to_string_pretty(rec).expect("a best record serialises") + "\n";
    fsio::write_file_atomically(&best_record_path(dir), text.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn journal_names() {
        assert_eq!(journal_shard("shard-0003-of-0004.jsonl"), Some((3, 4)));
        assert_eq!(journal_shard("shard-0004-of-0004.jsonl"), None);
        assert_eq!(journal_shard("shard-0000-of-0000.jsonl"), None);
        assert_eq!(journal_shard("notes.jsonl"), None);
    }

    #[test]
    fn part_names() {
        assert_eq!(batch_of_file("batch-00000042.parquet"), Some(42));
        assert_eq!(batch_of_file("batch-123456789.parquet"), Some(123_456_789));
        assert_eq!(batch_of_file("batch-42.parquet"), None);
        assert_eq!(batch_of_file("batch-+0000042.parquet"), None);
        assert_eq!(batch_of_file("batch-99999999999999999999.parquet"), None);
        assert_eq!(batch_of_file(&batch_file_name(7)), Some(7));
    }
}
