//! Shards: deterministic subsets of a campaign for array jobs.
//!
//! Shard `I/N` owns the batches whose index is `I mod N`. Round-robin over batches spreads
//! every vehicle and every region of the design over all shards, so shards take about the
//! same time. A batch's content and file name do not depend on the shard that computed it,
//! so any split (or none) writes the same files. Which shard a process is (an `I/N` flag, an
//! array job's environment) is the front-end's to say.

use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    pub(crate) fn owns_batch(&self, batch: u64) -> bool {
        batch % self.count == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
