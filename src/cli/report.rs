//! `reentry report DIR [--json]`: per-vehicle summary of a campaign's tables.
use std::path::PathBuf;

use clap::Args;

use crate::output::report::build_report;

use super::EXIT_OK;

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Campaign output directory (holding cases/*.parquet).
    dir: PathBuf,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    json: bool,
}

pub fn run(a: ReportArgs) -> anyhow::Result<i32> {
    if !a.dir.is_dir() {
        return Err(super::usage(format!(
            "{} is not a directory",
            a.dir.display()
        )));
    }
    let report = build_report(&a.dir)?;
    if a.json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.to_text());
    }
    Ok(EXIT_OK)
}
