//! `reentry status` (being written).
use std::path::PathBuf;

use clap::Args;

#[derive(Args, Debug)]
pub struct StatusArgs {
    /// Campaign output directory.
    dir: PathBuf,
}

pub fn run(_a: StatusArgs) -> anyhow::Result<i32> {
    anyhow::bail!("reentry status is not available in this build")
}
