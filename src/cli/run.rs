//! `reentry run` and `reentry validate`.

use std::path::PathBuf;

use clap::Args;

use super::progress::{fmt_duration, Shown};
use super::{usage, EXIT_OK};
use reentry::campaign::dispersion::{DENSITY_SCALE, DISPERSIONS};
use reentry::campaign::expand::Expansion;
use reentry::campaign::plan::Plan;
use reentry::campaign::runner::Watch;
use reentry::campaign::shard::Shard;
use reentry::campaign::spec::{load_spec, CampaignSpec, Design, Factor, TargetSpec};
use reentry::integrate::IntegratorChoice;
use reentry::kernel::Status;
use reentry::output::guidance_report::{miss_table, TargetSummary};
use reentry::output::report::build_report;
use reentry::store::run::{self as runner, RunOptions, RunSummary};
use reentry::store::status::Verdict;

/// Most worker threads: far beyond any core count, a guard against a typo that would spend
/// the run starting threads.
pub const MAX_THREADS: usize = 1024;

/// Some cases ended `failed` (every case has its row; the campaign itself completed).
pub const EXIT_CASES_FAILED: i32 = reentry::exit::NOT_ALL_SUCCEEDED;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Campaign spec (TOML).
    spec: PathBuf,
    /// Output directory (default: outputs/NAME).
    #[arg(long)]
    output: Option<PathBuf>,
    /// Worker threads (default: all cores; at most 1024, a warning beyond the core count).
    #[arg(long)]
    threads: Option<usize>,
    /// Run one shard: I/N, or `auto` to take it from the array job's environment
    /// (Slurm, Kubernetes Indexed Job with --shards, AWS Batch).
    #[arg(long)]
    shard: Option<String>,
    /// Shard count for --shard auto where the environment does not give it.
    #[arg(long)]
    shards: Option<u64>,
    /// Discard what the output directory holds and start over.
    #[arg(long)]
    fresh: bool,
    /// No progress output (the summary is still printed).
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Campaign spec (TOML).
    spec: PathBuf,
}

fn load(path: &std::path::Path) -> anyhow::Result<CampaignSpec> {
    load_spec(path).map_err(|e| usage(e.to_string()))
}

pub fn validate(a: ValidateArgs) -> anyhow::Result<i32> {
    let spec = load(&a.spec)?;
    print_plan(&spec);
    print_estimate(&reentry::campaign::estimate::estimate(&spec), cores());
    Ok(EXIT_OK)
}

pub fn run(a: RunArgs) -> anyhow::Result<i32> {
    let spec = load(&a.spec)?;
    let shard = match a.shard.as_deref() {
        None => {
            if a.shards.is_some() {
                return Err(usage("--shards applies to --shard auto only"));
            }
            Shard::WHOLE
        }
        Some("auto") => {
            super::shard::from_env(|k| std::env::var(k).ok(), a.shards).map_err(usage)?
        }
        Some(s) => {
            if a.shards.is_some() {
                return Err(usage("--shards applies to --shard auto only"));
            }
            super::shard::parse(s).map_err(usage)?
        }
    };
    match a.threads {
        Some(0) => return Err(usage("--threads 0: must be at least 1")),
        Some(n) if n > MAX_THREADS => {
            return Err(usage(format!(
                "--threads {n}: at most {MAX_THREADS} (this machine has {} cores)",
                cores()
            )))
        }
        Some(n) if n > cores() => eprintln!(
            "warning: --threads {n} is more than the {} cores of this machine; the extra threads only share them",
            cores()
        ),
        _ => {}
    }
    let output_dir = a
        .output
        .unwrap_or_else(|| PathBuf::from("outputs").join(&spec.name));
    let opts = RunOptions {
        output_dir,
        threads: a.threads,
        shard,
        fresh: a.fresh,
        watch: Watch {
            observer: Some(std::sync::Arc::new(Shown::new(a.quiet))),
            ..Watch::default()
        },
    };
    if !a.quiet {
        let exp = Expansion::new(&spec);
        eprintln!(
            "reentry run: {} ({} cases, {} vehicles) shard {} -> {}",
            spec.name,
            exp.total_cases(),
            spec.vehicles.len(),
            shard,
            opts.output_dir.display()
        );
    }
    let summary = runner::run(&spec, &opts)?;
    // A guided campaign's summary adds its miss statistics, as `reentry report` computes them
    // (from the verified tables, so only once every shard is done).
    let misses = match (spec.guidance.guided(), summary.verdict) {
        (false, _) => Misses::Unguided,
        (true, Verdict::Incomplete) => Misses::Pending,
        (true, _) => match build_report(&opts.output_dir, false) {
            Ok(r) => Misses::Ready(r.guidance),
            Err(e) => Misses::Unreadable(e.to_string()),
        },
    };
    print_summary(
        &summary,
        opts.threads.unwrap_or_else(rayon::current_num_threads),
        &misses,
    );
    Ok(if summary.failed() > 0 {
        EXIT_CASES_FAILED
    } else {
        EXIT_OK
    })
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The miss statistics a run's summary shows.
enum Misses {
    Unguided,
    /// Guided, but other shards' batches are not on disk yet.
    Pending,
    Ready(Vec<TargetSummary>),
    /// The finished tables could not be summarised (the run itself succeeded).
    Unreadable(String),
}

fn print_summary(s: &RunSummary, threads: usize, misses: &Misses) {
    println!("output      {}", s.output_dir.display());
    println!(
        "shard       {}: {} cases ({} computed now, {} already done)",
        s.shard, s.shard_cases, s.computed_now, s.already_done
    );
    let counts: Vec<String> = Status::ALL
        .iter()
        .zip(s.status_counts)
        .map(|(st, n)| format!("{st} {n}"))
        .collect();
    println!(
        "status      {}; survivable {}",
        counts.join(", "),
        s.survivable
    );
    println!(
        "wall        {} ({:.0} cases/s on {threads} thread{})",
        fmt_duration(s.wall_s),
        s.cases_per_s,
        if threads == 1 { "" } else { "s" }
    );
    if let Some(r) = &s.references {
        if r.reused {
            println!(
                "references  {} terminal-point references read back from the verified guidance-reference.parquet",
                r.count
            );
        } else {
            println!(
                "references  {} terminal-point references computed in {} (in the wall time), kept in guidance-reference.parquet",
                r.count,
                fmt_duration(r.seconds)
            );
        }
    }
    if s.best.is_empty() {
        println!("best        no survivable case");
    } else {
        println!("best survivable case per vehicle (lowest TPS mass fraction):");
        println!(
            "  {:<20} {:>9} {:>10} {:>10} {:>17} {:>16} {:>12}",
            "vehicle",
            "case_id",
            "alpha_deg",
            "gamma_deg",
            "tps_fraction_pct",
            "heat_load_j_cm2",
            "g_max_entry"
        );
        for (name, b) in &s.best {
            println!(
                "  {:<20} {:>9} {:>10.3} {:>10.3} {:>17.3} {:>16.1} {:>12.3}",
                name,
                b.case_id,
                b.alpha_deg,
                b.gamma_deg,
                b.tps_fraction_pct,
                b.heat_load_j_cm2,
                b.g_max_entry
            );
        }
    }
    match misses {
        Misses::Unguided => {}
        Misses::Ready(groups) => print!("{}", miss_table(groups)),
        Misses::Pending => println!(
            "miss        once every shard is done: `reentry report {}`",
            s.output_dir.display()
        ),
        Misses::Unreadable(e) => println!("miss        not summarised: {e}"),
    }
    if !s.repairs.is_empty() {
        println!(
            "repaired    {} damaged, foreign or stray files moved to quarantine/ and redone (see the warnings)",
            s.repairs.len()
        );
    }
    match s.verdict {
        Verdict::Complete | Verdict::CompleteWithFailures => {
            println!("complete    every batch of the campaign is on disk and verified");
            println!(
                "query       SELECT vehicle, min(tps_fraction_pct) FROM '{}/cases/*.parquet' WHERE survivable GROUP BY vehicle",
                s.output_dir.display()
            );
        }
        Verdict::Incomplete if s.batches_missing > 0 => println!(
            "incomplete  {} batches of other shards are not on disk yet (`reentry status {}`)",
            s.batches_missing,
            s.output_dir.display()
        ),
        Verdict::Incomplete => println!(
            "incomplete  files out of place: see `reentry status {}`",
            s.output_dir.display()
        ),
    }
}

fn describe_factor(f: &Factor) -> String {
    use reentry::campaign::spec::Distribution as D;
    match f {
        Factor::Fixed(v) => format!("fixed {v}"),
        Factor::Values(v) => format!("{} values", v.len()),
        Factor::Grid { start, stop, count } => format!("grid {start} .. {stop}, {count} levels"),
        Factor::Distribution(D::Uniform { min, max }) => format!("uniform [{min}, {max}]"),
        Factor::Distribution(D::Normal { mean, sd }) => format!("normal mean {mean}, sd {sd}"),
        Factor::Distribution(D::TruncatedNormal { mean, sd, min, max }) => {
            format!("truncated normal mean {mean}, sd {sd}, on [{min}, {max}]")
        }
    }
}

/// What `validate` prints: the plan of the campaign, before anything runs.
/// The run time `validate` measured on the campaign's own cases.
fn print_estimate(e: &reentry::campaign::estimate::Estimate, threads: usize) {
    let ms = |s: f64| {
        if s >= 0.1 {
            format!("{s:.2} s")
        } else if s >= 1e-4 {
            format!("{:.2} ms", s * 1e3)
        } else {
            format!("{:.1} µs", s * 1e6)
        }
    };
    let refs = if e.references > 0 {
        format!(
            "; terminal-point references: {}{} × {}",
            if e.references_exact { "" } else { "up to " },
            e.references,
            ms(e.per_reference_s)
        )
    } else {
        String::new()
    };
    println!(
        "estimate    about {} on {threads} thread{} ({} on one): {} a case, measured on {} of its cases here{refs}",
        fmt_duration(e.wall_s(threads)),
        if threads == 1 { "" } else { "s" },
        fmt_duration(e.total_s),
        ms(e.per_case_s),
        e.sampled
    );
}

pub fn print_plan(spec: &CampaignSpec) {
    let plan = Plan::of(spec);
    println!("spec        {}", plan.spec);
    println!("name        {}", plan.name);
    if !plan.description.is_empty() {
        println!("description {}", plan.description);
    }
    println!("spec hash   {}", plan.spec_hash);
    let design = match spec.design {
        Design::Grid => "full factorial grid".to_string(),
        Design::MonteCarlo { samples } => format!("Monte Carlo, {samples} samples"),
        Design::LatinHypercube { samples } => format!("Latin hypercube, {samples} samples"),
        Design::Sobol { samples } => format!("scrambled Sobol, {samples} points"),
    };
    println!("design      {design}");
    println!("vehicles    {}", plan.vehicles.len());
    let laws = plan.laws.len();
    let per_law = if laws > 1 {
        format!(" under each of {laws} laws (the same draws)")
    } else {
        String::new()
    };
    for v in &plan.vehicles {
        println!("  {v:<20} {} cases{per_law}", plan.cases_per_vehicle);
    }
    println!(
        "total       {} cases in {} batches of up to {}",
        plan.total_cases, plan.batches, plan.batch_size
    );
    println!("factors");
    // In the spec's order (the plan's map is by key).
    for (name, _) in &spec.factors {
        let f = &plan.factors[name.key()];
        println!(
            "  {:<14} {:<44} range [{}, {}]",
            name.key(),
            describe_factor(f.factor),
            f.min,
            f.max
        );
    }
    let d = &spec.dispersions;
    if d.any() {
        println!("dispersions");
        let show = |name: &str, x: &Option<reentry::campaign::spec::Distribution>| {
            if let Some(x) = x {
                println!(
                    "  {:<18} {}",
                    name,
                    describe_factor(&Factor::Distribution(x.clone()))
                );
            }
        };
        for (i, (k, x)) in DISPERSIONS.iter().zip(&d.scalars).enumerate() {
            show(k.key, x);
            // The profile after the density scale, its neighbour.
            if let (DENSITY_SCALE, Some(p)) = (i, &d.density_profile) {
                println!(
                    "  {:<18} Gauss-Markov, correlation {} km, sigma_pct {:?}",
                    "density_profile", p.correlation_km, p.sigma_pct
                );
            }
        }
        if let Some(c) = &d.correlation {
            let pairs: Vec<String> = c
                .pairs
                .iter()
                .map(|(a, b, r)| format!("{a}~{b} {r}"))
                .collect();
            println!(
                "  {:<18} Gaussian copula, normal scores {}",
                "correlation",
                pairs.join(", ")
            );
        }
    } else {
        println!("dispersions none");
    }
    let k = &spec.kernel;
    let integ = match k.integrator {
        IntegratorChoice::Adaptive(a) => format!("adaptive Dormand-Prince 5(4), rtol {}", a.rtol),
        IntegratorChoice::Rk4 { dt_s } => format!("fixed-step RK4, dt {dt_s} s"),
    };
    println!("integrator  {integ}");
    println!(
        "physics     Earth rotation {}, Sutton-Graves K {}, radiative heating {}",
        if k.rotating_earth { "on" } else { "off" },
        k.heating_k,
        k.heating.radiative
    );
    println!(
        "limits      g limit {} g, max time {} s, skip-out above {} km",
        k.g_limit,
        k.max_time_s,
        k.skip_out_altitude_m / 1e3
    );
    let g = &spec.guidance;
    let target = match g.target {
        None => String::new(),
        Some(TargetSpec::AlongTrack {
            downrange_km,
            crossrange_km,
        }) => {
            let down =
                downrange_km.map_or("factors.target_downrange_km".into(), |d| format!("{d} km"));
            format!(", target {down} along the entry track, {crossrange_km} km to its right")
        }
        Some(TargetSpec::Geographic {
            latitude_deg,
            longitude_deg,
        }) => format!(", target lat {latitude_deg} deg, lon {longitude_deg} deg"),
    };
    let s = &g.settings;
    let settings = if g.guided() {
        format!(
            "; cycle {} s, final bank {} deg, bank rate {} deg/s",
            s.cycle_s,
            s.final_bank_rad.to_degrees(),
            g.limits.rate_rad_s.to_degrees()
        )
    } else {
        " (each case flies its constant bank)".into()
    };
    println!("guidance    {}{target}{settings}", g.law);
}
