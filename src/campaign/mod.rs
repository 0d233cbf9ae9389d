//! Campaign layer: spec → cases → kernel → rows, in memory. Files are the store's
//! ([`crate::store`]).

pub mod dispersion;
pub mod estimate;
pub mod expand;
pub mod plan;
pub mod progress;
pub mod references;
pub mod row;
pub mod runner;
pub mod sampling;
pub mod shard;
pub mod single;
pub mod spec;
