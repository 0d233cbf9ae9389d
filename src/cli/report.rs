//! `reentry report` (being written).
use std::path::PathBuf;

use clap::Args;

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Campaign output directory.
    dir: PathBuf,
}

pub fn run(_a: ReportArgs) -> anyhow::Result<i32> {
    anyhow::bail!("reentry report is not available in this build")
}
