//! Campaign layer: spec → cases → kernel → rows → files.

pub mod checkpoint;
pub mod expand;
pub mod progress;
pub mod row;
pub mod runner;
pub mod sampling;
pub mod shard;
pub mod spec;
pub mod status;
