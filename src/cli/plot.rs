//! `reentry plot DIR [--out FIGDIR] [--format png|svg]`: a campaign's figures from its tables.
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::{FormatArg, EXIT_OK};
use reentry::output::plot::{plot_campaign, Written};

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Campaign output directory (holding cases/*.parquet).
    dir: PathBuf,
    /// Where to write the figures (default: DIR/figures).
    #[arg(long, value_name = "FIGDIR")]
    out: Option<PathBuf>,
    /// Image format.
    #[arg(long, value_enum, default_value_t = FormatArg::Png)]
    format: FormatArg,
    /// Draw the verified parts of an incomplete campaign (and say what is missing).
    #[arg(long)]
    allow_incomplete: bool,
}

pub fn run(a: PlotArgs) -> anyhow::Result<i32> {
    let format = a.format.into();
    let start = Instant::now();
    // A mission directory (`reentry mission`) gets Figs. 6, 7 and 11 instead.
    if reentry::store::mission::is_mission_dir(&a.dir) {
        reentry::store::mission::verify(&a.dir)?;
        let out = a.out.clone().unwrap_or_else(|| a.dir.join("figures"));

        let written = reentry::output::plot::plot_mission(&a.dir, &out, format)?;
        print_written(&written, start);
        return Ok(EXIT_OK);
    }
    let plotted = plot_campaign(&a.dir, a.out.as_deref(), format, a.allow_incomplete)?;
    if let Some(m) = &plotted.missing {
        eprintln!(
            "warning: {} is incomplete ({m}); only its verified parts are drawn",
            a.dir.display()
        );
    }
    print_written(&plotted.written, start);
    Ok(EXIT_OK)
}

fn print_written(written: &[Written], start: Instant) {
    for w in written {
        println!(
            "wrote       {} ({}×{}): {}",
            w.path.display(),
            w.width,
            w.height,
            w.what
        );
    }
    println!(
        "figures     {} in {:.1} s",
        written.len(),
        start.elapsed().as_secs_f64()
    );
}
