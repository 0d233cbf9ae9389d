//! `reentry plot` (being written).
use std::path::PathBuf;

use clap::Args;

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Campaign output directory.
    dir: PathBuf,
}

pub fn run(_a: PlotArgs) -> anyhow::Result<i32> {
    anyhow::bail!("reentry plot is not available in this build")
}
