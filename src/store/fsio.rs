//! File primitives of the store: atomic writes that also digest what they write, opening only
//! regular files (never through a symlink, never blocking on a FIFO), digests of files on
//! disk, and quarantine of files that must leave the tables' directories.
//!
//! Atomic write: the bytes go to `<dir>/.<name>.tmp-<pid>-<nonce>` (a hidden name that no
//! `*.parquet` glob and no pyarrow/pandas dataset scan picks up), created exclusively; then
//! fsync, rename to `<dir>/<name>` (replacing a file of that name), fsync of the directory.
//! A file under its final name is therefore complete and durable, and a writer killed
//! half-way leaves at most a hidden temporary file.

use std::fs::{self, File, OpenOptions};
use std::hash::Hasher;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};
use twox_hash::XxHash3_64;

use super::error::{Context, Result as StoreResult, StoreError};

/// Size and content hash of a file as written: what the journal records and verification
/// compares. XXH3-64 is a fast non-cryptographic hash: it catches damage, not forgery.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Digest {
    pub bytes: u64,
    /// XXH3-64 (seed 0) of the file's bytes, 16 hex digits.
    #[serde(with = "hex_u64")]
    pub xxh3: u64,
}

mod hex_u64 {
    use serde::{Deserialize, Deserializer, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{v:016x}"))
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        let s = String::deserialize(d)?;
        if s.len() != 16 {
            return Err(serde::de::Error::custom("expected 16 hex digits"));
        }
        u64::from_str_radix(&s, 16).map_err(serde::de::Error::custom)
    }
}

/// XXH3-64 of `bytes`.
pub(crate) fn hash_bytes(bytes: &[u8]) -> u64 {
    XxHash3_64::oneshot(bytes)
}

/// A writer that hashes and counts what passes through it.
pub struct DigestWriter<W> {
    inner: W,
    hasher: XxHash3_64,
    bytes: u64,
}

impl<W: Write> DigestWriter<W> {
    pub fn new(inner: W) -> Self {
        Self {
            inner,
            hasher: XxHash3_64::with_seed(0),
            bytes: 0,
        }
    }

    pub fn digest(&self) -> Digest {
        Digest {
            bytes: self.bytes,
            xxh3: self.hasher.finish(),
        }
    }
}

impl<W: Write> Write for DigestWriter<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hasher.write(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// Writes `<dir>/<file_name>` atomically (see the module docs) through `write`, and returns
/// its path and the digest of the bytes written. The temporary file is removed if anything
/// fails before the rename.
pub fn write_atomically(
    dir: &Path,
    file_name: &str,
    write: impl FnOnce(&mut DigestWriter<&File>) -> StoreResult<()>,
) -> StoreResult<(PathBuf, Digest)> {
    check_file_name(file_name)?;
    let final_path = dir.join(file_name);
    let tmp_path = dir.join(format!(
        ".{file_name}.tmp-{}-{:x}",
        std::process::id(),
        nonce()
    ));
    let context = || format!("writing {}", final_path.display());
    let file = File::options()
        .write(true)
        .create_new(true)
        .open(&tmp_path)
        .map_err(|e| StoreError::io("creating", &tmp_path, e))
        .with_context(context)?;
    let guard = RemoveOnDrop(Some(tmp_path.clone()));
    let mut w = DigestWriter::new(&file);
    write(&mut w)
        .and_then(|()| {
            w.flush()
                .map_err(|e| StoreError::io("writing", &tmp_path, e))
        })
        .and_then(|()| {
            file.sync_all()
                .map_err(|e| StoreError::io("syncing", &tmp_path, e))
        })
        .with_context(context)?;
    let digest = w.digest();
    drop(file);
    fs::rename(&tmp_path, &final_path)
        .map_err(|e| StoreError::io("renaming its temporary file onto", &final_path, e))
        .with_context(context)?;
    guard.disarm();
    sync_dir(dir)
        .map_err(|e| StoreError::io("syncing directory", dir, e))
        .with_context(context)?;
    Ok((final_path, digest))
}

/// Writes `bytes` to `path` atomically.
pub(crate) fn write_file_atomically(path: &Path, bytes: &[u8]) -> StoreResult<Digest> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| StoreError::BadRequest(format!("{} has no file name", path.display())))?;
    let written = write_atomically(dir, name, |f| {
        f.write_all(bytes)
            .map_err(|e| StoreError::io("writing", path, e))
    })?;
    Ok(written.1)
}

/// Whether `name` is a temporary file of [`write_atomically`] for the final name `final_name`.
pub(crate) fn is_temp_of(name: &str, final_name: &str) -> bool {
    name.strip_prefix('.')
        .and_then(|n| n.strip_prefix(final_name))
        .is_some_and(|rest| rest.starts_with(".tmp-"))
}

/// The final name a temporary file of [`write_atomically`] stands for, if it is one.
pub(crate) fn temp_target(name: &str) -> Option<&str> {
    let rest = name.strip_prefix('.')?;
    let i = rest.find(".tmp-")?;
    Some(&rest[..i])
}

fn check_file_name(file_name: &str) -> StoreResult<()> {
    let plain = !file_name.is_empty()
        && !file_name.starts_with('.')
        && !file_name.contains(['/', '\\', '\0'])
        && Path::new(file_name).file_name() == Some(file_name.as_ref());
    if plain {
        Ok(())
    } else {
        Err(StoreError::BadRequest(format!(
            "file name {file_name:?} must be a plain, non-hidden file name"
        )))
    }
}

/// Distinct per call within the process, and unlikely to repeat across processes.
fn nonce() -> u64 {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let count = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    nanos.rotate_left(16) ^ count
}

/// Makes a rename in `dir` durable.
pub(crate) fn sync_dir(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// Removes a temporary file when dropped, unless disarmed.
struct RemoveOnDrop(Option<PathBuf>);

impl RemoveOnDrop {
    fn disarm(mut self) {
        self.0 = None;
    }
}

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        if let Some(path) = self.0.take() {
            let _ = fs::remove_file(path);
        }
    }
}

/// What a path names, without following a symlink.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Missing,
    File,
    Dir,
    Symlink,
    /// FIFO, socket, device.
    Special,
}

impl Kind {
    /// What is at `path`, without following a symlink.
    pub fn at(path: &Path) -> StoreResult<Kind> {
        Kind::of(path).map_err(|e| StoreError::io("inspecting", path, e))
    }

    fn of(path: &Path) -> io::Result<Kind> {
        match fs::symlink_metadata(path) {
            Ok(m) => {
                let t = m.file_type();
                Ok(if t.is_symlink() {
                    Kind::Symlink
                } else if t.is_file() {
                    Kind::File
                } else if t.is_dir() {
                    Kind::Dir
                } else {
                    Kind::Special
                })
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(Kind::Missing),
            Err(e) => Err(e),
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            Kind::Missing => "missing",
            Kind::File => "a regular file",
            Kind::Dir => "a directory",
            Kind::Symlink => "a symbolic link (never followed)",
            Kind::Special => "not a regular file (a FIFO, socket or device)",
        }
    }
}

/// Opens `path` for reading only if it is a regular file: a symlink is not followed and a FIFO
/// does not block the open. `Ok(None)` if it does not exist; an error of kind `InvalidData`
/// (with [`Kind::describe`]) if it is something else.
pub(crate) fn open_regular(path: &Path) -> io::Result<Option<File>> {
    let mut opts = OpenOptions::new();
    opts.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        opts.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    }
    let file = match opts.open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            // O_NOFOLLOW on a symlink fails with ELOOP: name it as what it is.
            let kind = Kind::of(path)?;
            if kind != Kind::File {
                return Err(io::Error::new(io::ErrorKind::InvalidData, kind.describe()));
            }
            return Err(e);
        }
    };
    let t = file.metadata()?.file_type();
    if !t.is_file() {
        let kind = if t.is_dir() { Kind::Dir } else { Kind::Special };
        return Err(io::Error::new(io::ErrorKind::InvalidData, kind.describe()));
    }
    Ok(Some(file))
}

/// Reads a small regular file whole, refusing one larger than `limit` bytes.
pub(crate) fn read_small(path: &Path, limit: u64) -> io::Result<Option<Vec<u8>>> {
    let Some(file) = open_regular(path)? else {
        return Ok(None);
    };
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("larger than {limit} bytes"),
        ));
    }
    Ok(Some(bytes))
}

/// `value` as pretty JSON with a field `checksum` (XXH3-64 of its compact JSON) added, so an
/// edit by hand is recognised when read back with [`from_checksummed_json`].
pub(crate) fn checksummed_json<T: Serialize>(value: &T) -> String {
    let compact = serde_json::to_vec(value).expect("a store record serialises");
    let mut v = serde_json::to_value(value).expect("a store record serialises");
    if let Some(m) = v.as_object_mut() {
        m.insert(
            "checksum".into(),
            format!("{:016x}", hash_bytes(&compact)).into(),
        );
    }
    serde_json::to_string_pretty(&v).expect("a store record serialises") + "\n"
}

/// Parses what [`checksummed_json`] wrote, refusing it if the checksum does not match.
pub(crate) fn from_checksummed_json<T: Serialize + serde::de::DeserializeOwned>(
    bytes: &[u8],
) -> Result<T, String> {
    let mut v: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| e.to_string())?;
    let sum = v
        .as_object_mut()
        .and_then(|m| m.remove("checksum"))
        .and_then(|c| c.as_str().map(str::to_string))
        .ok_or("no checksum")?;
    let value: T = serde_json::from_value(v).map_err(|e| e.to_string())?;
    let compact = serde_json::to_vec(&value).map_err(|e| e.to_string())?;
    if sum != format!("{:016x}", hash_bytes(&compact)) {
        return Err("its checksum does not match its contents (edited by hand?)".into());
    }
    Ok(value)
}

/// Digest of an open file's bytes from its start, read in 1 MiB chunks.
pub(crate) fn digest_file(mut file: &File) -> io::Result<Digest> {
    use std::io::Seek;
    file.seek(io::SeekFrom::Start(0))?;
    let mut hasher = XxHash3_64::with_seed(0);
    let mut buf = vec![0u8; 1 << 20];
    let mut bytes = 0u64;
    loop {
        let n = file.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.write(&buf[..n]);
        bytes += n as u64;
    }
    Ok(Digest {
        bytes,
        xxh3: hasher.finish(),
    })
}

/// Moves `path` (a file, or a symlink itself, never its target) out of the tables into
/// `<root>/quarantine/`, named after where it was and why, so nothing is deleted and no glob of
/// the tables sees it again. Returns the new path.
pub fn quarantine(root: &Path, path: &Path, reason: &str) -> StoreResult<PathBuf> {
    let q = root.join("quarantine");
    fs::create_dir_all(&q).map_err(|e| StoreError::io("creating", &q, e))?;
    let rel = path.strip_prefix(root).unwrap_or(path);
    let flat: String = rel
        .to_string_lossy()
        .chars()
        .map(|c| if c == '/' || c == '\\' { '~' } else { c })
        .collect();
    let reason: String = reason
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    let to = q.join(format!(
        "{}.{reason}.{:x}",
        flat.trim_start_matches('.'),
        nonce()
    ));
    fs::rename(path, &to).map_err(|e| StoreError::io("moving to quarantine", path, e))?;
    let _ = sync_dir(path.parent().unwrap_or(root));
    Ok(to)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names() {
        assert!(check_file_name("part-00001.parquet").is_ok());
        for bad in ["", ".hidden.parquet", "a/b.parquet", "..", "x\\y"] {
            assert!(check_file_name(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn temp_names() {
        let t = ".batch-00000003.parquet.tmp-123-abc";
        assert!(is_temp_of(t, "batch-00000003.parquet"));
        assert!(!is_temp_of(t, "batch-00000004.parquet"));
        assert_eq!(temp_target(t), Some("batch-00000003.parquet"));
        assert_eq!(temp_target("batch-00000003.parquet"), None);
    }

    #[test]
    fn nonces_differ() {
        assert_ne!(nonce(), nonce());
    }

    #[test]
    fn digest_hex_round_trip() {
        let d = Digest {
            bytes: 7,
            xxh3: 0x00ab_cdef_0123_4567,
        };
        let s = serde_json::to_string(&d).unwrap();
        assert_eq!(s, r#"{"bytes":7,"xxh3":"00abcdef01234567"}"#);
        assert_eq!(serde_json::from_str::<Digest>(&s).unwrap(), d);
    }
}
