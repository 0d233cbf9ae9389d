//! `reentry mission` (being written).
use std::path::PathBuf;

use clap::Args;

#[derive(Args, Debug)]
pub struct MissionArgs {
    /// Mission spec (TOML).
    spec: PathBuf,
}

pub fn run(_a: MissionArgs) -> anyhow::Result<i32> {
    anyhow::bail!("reentry mission is not available in this build")
}
