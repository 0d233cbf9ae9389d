//! `reentry report DIR [--json] [--allow-incomplete]`: per-vehicle summary of a campaign's
//! verified tables.
use std::path::PathBuf;

use clap::Args;

use reentry::output::report::build_report;

use super::EXIT_OK;

#[derive(Args, Debug)]
#[command(
    after_help = "A directory that `reentry status` would not call complete (batches missing or \
    damaged, files out of place) is refused with exit code 2 unless --allow-incomplete, which \
    summarises the verified parts only and says what is missing.\n\n\
    The paper's headline is set beside ours only for the paper's study or a variation of it: \
    unguided, its three vehicles, an alpha-gamma design containing its flown entry (alpha \
    -3.52, gamma -6.13 deg), entry at 120 km and 11 km/s +- 200 m/s without bank, the 9 g \
    limit, and dispersions only about the flown entry. Otherwise the report says why not, and \
    the JSON's `paper`, `ours` and each vehicle's `nearest_to_paper_flown_case` are null \
    (`paper_study` says what the campaign is). The case nearest the flown entry is offered only \
    within half a step of the paper's 40 x 40 grid (0.128 deg of alpha, 0.026 deg of gamma)."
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
