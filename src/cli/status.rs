//! `reentry status`: what a campaign directory holds, shard by shard, and whether the union
//! of the shards is the whole campaign. The finishing step of an array job.

use std::path::PathBuf;

use clap::Args;

use super::run::EXIT_CASES_FAILED;
use super::EXIT_OK;
use reentry::kernel::Status;
use reentry::store::status::{
    inspect, CampaignStatus, CaseRange, ProblemKind, SplitSource, Verdict,
};

/// Some batches of the campaign are missing or damaged, or files are out of place: rerun.
pub const EXIT_INCOMPLETE: i32 = reentry::exit::INCOMPLETE;

/// Most items of a list printed in full (the JSON output has them all).
const SHOW_RANGES: usize = 10;
const SHOW_SHARD_RANGES: usize = 3;
const SHOW_FAILED: usize = 20;
const SHOW_PROBLEMS: usize = 20;

#[derive(Args, Debug)]
#[command(
    after_help = "Exit codes: 0 the union of the shards is the whole campaign and no case \
    failed; 3 complete, but some cases ended `failed`; 4 incomplete (batches missing or \
    damaged, files out of place); 2 not a campaign directory or a bad flag; 1 an I/O failure."
)]
pub struct StatusArgs {
    /// Campaign output directory.
    dir: PathBuf,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    json: bool,
    /// Show the split into N shards (default: the splits named by the journals in manifests/).
    #[arg(long)]
    shards: Option<u64>,
}

pub fn run(a: StatusArgs) -> anyhow::Result<i32> {
    if a.shards == Some(0) {
        return Err(super::usage("--shards 0: must be at least 1"));
    }
    let st = inspect(&a.dir, a.shards)?;
    let code = match st.verdict {
        Verdict::Complete => EXIT_OK,
        Verdict::CompleteWithFailures => EXIT_CASES_FAILED,
        Verdict::Incomplete => EXIT_INCOMPLETE,
    };
    if a.json {
        let mut v = serde_json::to_value(&st)?;
        v["exit_code"] = code.into();
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print_report(&st);
    }
    Ok(code)
}

fn list<T: ToString>(items: &[T], show: usize) -> String {
    let mut s: Vec<String> = items.iter().take(show).map(|x| x.to_string()).collect();
    if items.len() > show {
        s.push(format!("… ({} more)", items.len() - show));
    }
    s.join(", ")
}

fn ranges(r: &[CaseRange], show: usize) -> String {
    if r.is_empty() {
        "-".into()
    } else {
        list(r, show)
    }
}

fn print_report(st: &CampaignStatus) {
    let id = &st.campaign;
    println!(
        "campaign    {}: {} cases in {} batches of {}, {} vehicles (spec hash {}, reentry {})",
        id.name,
        id.total_cases,
        id.batch_count,
        id.batch_size,
        id.vehicles.len(),
        id.spec_hash,
        id.tool_version
    );
    println!("directory   {}", st.dir.display());
    for split in &st.splits {
        let from = match split.source {
            SplitSource::Journals => "named by the journals",
            SplitSource::Requested => "as asked with --shards",
            SplitSource::Whole => "no shard journal yet",
        };
        println!("shards      {} ({from})", split.shards);
        println!(
            "  {:<9} {:<7} {:>9} {:>13} {:>7} {:>8} {:>10} {:>6}  missing case ids",
            "shard", "started", "batches", "cases", "landed", "skip_out", "time_limit", "failed"
        );
        for s in &split.shard {
            println!(
                "  {:<9} {:<7} {:>9} {:>13} {:>7} {:>8} {:>10} {:>6}  {}",
                format!("{}/{}", s.index, s.count),
                if s.journal { "yes" } else { "no" },
                format!("{}/{}", s.batches_done, s.batches_total),
                format!("{}/{}", s.cases_done, s.cases_total),
                s.status_counts.landed,
                s.status_counts.skip_out,
                s.status_counts.time_limit,
                s.status_counts.failed,
                ranges(&s.missing_cases, SHOW_SHARD_RANGES)
            );
        }
    }
    let counts: Vec<String> = Status::ALL
        .iter()
        .map(|s| format!("{s} {}", st.status_counts.get(*s)))
        .collect();
    println!(
        "cases       {}/{} verified ({}/{} batches); {}; survivable {}",
        st.cases_done,
        id.total_cases,
        st.batches_done,
        id.batch_count,
        counts.join(", "),
        st.survivable
    );
    if st.missing_cases.is_empty() {
        println!("missing     none");
    } else {
        println!(
            "missing     {} cases in {} batches: {}",
            st.cases_missing(),
            st.missing_batches.len(),
            ranges(&st.missing_cases, SHOW_RANGES)
        );
    }
    if st.failed_case_ids.is_empty() {
        println!("failed      none");
    } else {
        println!(
            "failed      {} cases: {}",
            st.failed_case_ids.len(),
            list(&st.failed_case_ids, SHOW_FAILED)
        );
    }
    for p in st.problems.iter().take(SHOW_PROBLEMS) {
        let effect = if p.kind.loses_a_batch() {
            "; counted as missing, its shard's next run recomputes it"
        } else {
            ""
        };
        let label = match p.kind {
            ProblemKind::TempFile => "note",
            _ => "problem",
        };
        println!("{label:<11} {}: {}{effect}", p.file, p.detail);
    }
    if st.problems.len() > SHOW_PROBLEMS {
        println!(
            "problem     … and {} more (see --json)",
            st.problems.len() - SHOW_PROBLEMS
        );
    }
    println!("verdict     {}", verdict(st));
}

fn verdict(st: &CampaignStatus) -> String {
    let dir = st.dir.display();
    match st.verdict {
        Verdict::Complete => format!(
            "complete: the shards together hold the whole campaign, {} of {} cases, none failed",
            st.cases_done, st.campaign.total_cases
        ),
        Verdict::CompleteWithFailures => format!(
            "complete, but {} cases ended `failed`; why: SELECT case_id, message \
             FROM '{dir}/cases/*.parquet' WHERE status = 'failed'",
            st.failed_case_ids.len()
        ),
        Verdict::Incomplete => {
            let missing = format!("incomplete: {}", st.missing_summary());
            let spec = st.spec_path.as_deref().unwrap_or("SPEC");
            // The hint names the shards of the finest split shown (normally the array's).
            let Some(split) = st.splits.last() else {
                return missing;
            };
            let n = split.shards;
            let todo = split.incomplete_shards();
            if n == 1 || todo.is_empty() {
                return format!("{missing}; rerun: reentry run {spec} --output {dir}");
            }
            let indices: Vec<String> = todo.iter().map(|i| i.to_string()).collect();
            let (which, run) = if let [i] = todo[..] {
                (format!("shard {i}/{n}"), format!("--shard {i}/{n}"))
            } else {
                (
                    format!("shards {} of {n}", indices.join(", ")),
                    format!("--shard I/{n} for I in {}", indices.join(" ")),
                )
            };
            format!(
                "{missing}, in {which}; rerun: reentry run {spec} --output {dir} {run} \
                 (Slurm: scripts/slurm/submit.sh {spec} {dir} --tasks {n} --only {})",
                indices.join(",")
            )
        }
    }
}
