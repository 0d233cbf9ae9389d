//! `reentry report DIR [--json] [--allow-incomplete]`: per-vehicle summary of a campaign's
//! verified tables.
use std::path::PathBuf;

use clap::Args;

use crate::output::report::build_report;

use super::EXIT_OK;

#[derive(Args, Debug)]
#[command(
    after_help = "A directory that `reentry status` would not call complete (batches missing or \
    damaged, files out of place) is refused with exit code 2 unless --allow-incomplete, which \
    summarises the verified parts only and says what is missing."
)]
pub struct ReportArgs {
    /// Campaign output directory (holding campaign.json and cases/).
    dir: PathBuf,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    json: bool,
    /// Summarise the verified parts of an incomplete campaign (and say what is missing).
    #[arg(long)]
    allow_incomplete: bool,
}

pub fn run(a: ReportArgs) -> anyhow::Result<i32> {
    let report = build_report(&a.dir, a.allow_incomplete)?;
    if let Some(m) = &report.missing {
        eprintln!(
            "warning: {} is incomplete ({m}); only its verified parts are summarised",
            a.dir.display()
        );
    }
    if a.json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.to_text());
    }
    Ok(EXIT_OK)
}
