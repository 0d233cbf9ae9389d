//! Campaign layer: spec → cases → kernel → rows → files.

pub mod row;
pub mod spec;
