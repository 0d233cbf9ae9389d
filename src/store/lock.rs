//! Advisory locks on an output directory, held for the life of a run.
//!
//! A whole-campaign run takes `DIR/locks/campaign` exclusively; a shard takes it shared plus
//! its own shard lock exclusively. So shards of one array job run side by side, while a second
//! copy of the same shard, or a whole run next to shards, is refused. flock locks vanish with
//! the process, so a killed run leaves no stale lock.

use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};

use super::error::{Result, StoreError};
use crate::campaign::shard::Shard;

pub struct OutputLock {
    _files: Vec<File>,
}

fn open_lock_file(p: &Path) -> Result<File> {
    let mut o = OpenOptions::new();
    o.create(true).truncate(false).write(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // A lock file planted as a symlink must not make us open (and lock) its target.
        o.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    }
    o.open(p)
        .map_err(|e| StoreError::io("opening lock file", p, e))
}

impl OutputLock {
    pub fn acquire(dir: &Path, shard: Shard) -> Result<Self> {
        let locks = dir.join("locks");
        fs::create_dir_all(&locks).map_err(|e| StoreError::io("creating", &locks, e))?;
        let campaign = open_lock_file(&locks.join("campaign"))?;
        let busy = |what: &str| StoreError::Locked {
            dir: dir.to_path_buf(),
            what: what.to_string(),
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
            let own: PathBuf =
                locks.join(format!("shard-{:04}-of-{:04}", shard.index, shard.count));
            let own = open_lock_file(&own)?;
            own.try_lock()
                .map_err(|_| busy(&format!("shard {shard} is already running")))?;
            Ok(Self {
                _files: vec![campaign, own],
            })
        }
    }
}
