//! The `reentry` command line. Parsing and dispatch only: every command is a thin shell over
//! the library.

mod case;
mod mission;
mod plot;
mod progress;
mod report;
mod run;
mod shard;
mod status;

use clap::{Parser, Subcommand, ValueEnum};

/// Exit codes, the same for the same condition in every command: 0 success, 1 a run-time
/// failure (I/O, …), 2 bad input (a flag, a spec, a directory that is not what the command
/// needs, a lock held), 3 the work completed but some cases failed (or, for `mission`, did
/// not land), 4 (`status`) the campaign is incomplete.
pub use reentry::exit::{FAILURE as EXIT_FAILURE, OK as EXIT_OK, USAGE as EXIT_USAGE};

/// A problem with what the user gave us (exit code 2), as opposed to a failure while working.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
}

/// The image format of `plot` and `mission`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Bitmap images (the default).
    Png,
    /// Vector images.
    Svg,
}

impl From<FormatArg> for reentry::output::plot::Format {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Png => Self::Png,
            FormatArg::Svg => Self::Svg,
        }
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "reentry",
    version,
    about = "Batch Monte Carlo engine for atmospheric-entry trajectory analysis"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Fly one entry case from the entry interface to splashdown and print its results.
    Case(Box<case::CaseArgs>),
    /// Run (or resume) a campaign: expand its spec into cases, fly them in parallel, write Parquet.
    Run(run::RunArgs),
    /// Check a campaign spec and print its plan (cases per vehicle, factor ranges) without running.
    Validate(run::ValidateArgs),
    /// Report which shards and cases of a campaign directory are done, missing or failed.
    Status(status::StatusArgs),
    /// Summarise a campaign's tables: per-vehicle statistics, best cases, ranking.
    Report(report::ReportArgs),
    /// Draw a campaign's figures from its tables.
    Plot(plot::PlotArgs),
    /// Fly the whole mission: lunar orbit, escape, coast, correction, entry, splashdown.
    Mission(mission::MissionArgs),
}

pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { EXIT_USAGE } else { EXIT_OK };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Case(args) => case::run(*args),
        Command::Run(args) => run::run(args),
        Command::Validate(args) => run::validate(args),
        Command::Status(args) => status::run(args),
        Command::Report(args) => report::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Mission(args) => mission::run(args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            match remedy(&err) {
                Some(r) => eprintln!("error: {err:#}; {r}"),
                None => eprintln!("error: {err:#}"),
            }
            exit_code(&err)
        }
    }
}

/// What to do about an error, in this command line's flags (the library's messages name none).
fn remedy(err: &anyhow::Error) -> Option<String> {
    use reentry::store::error::Remedy;
    let r = err.chain().find_map(|c| {
        c.downcast_ref::<reentry::store::StoreError>()
            .and_then(|e| e.remedy())
            .or_else(|| {
                c.downcast_ref::<reentry::output::OutputError>()
                    .and_then(|e| e.remedy())
            })
    })?;
    Some(match r {
        Remedy::Rerun { dir, mission } => {
            let command = if mission { "mission" } else { "run SPEC" };
            let dir = dir.display();
            if mission {
                format!("rerun `reentry {command} SPEC --output {dir}`")
            } else {
                format!("rerun `reentry {command} --output {dir}` to repair it")
            }
        }
        Remedy::FreshOrElsewhere => {
            "rerun with --fresh to discard them, or choose another --output".into()
        }
        Remedy::WaitOrElsewhere => "wait for it to finish or choose another --output".into(),
        Remedy::StatusOrAllowIncomplete { dir } => format!(
            "`reentry status {}` names what is missing; pass --allow-incomplete to summarise \
             the verified parts only",
            dir.display()
        ),
    })
}

/// The documented exit code of an error, from the typed error at its root.
fn exit_code(err: &anyhow::Error) -> i32 {
    for cause in err.chain() {
        if cause.is::<UsageError>() {
            return EXIT_USAGE;
        }
        if let Some(e) = cause.downcast_ref::<reentry::campaign::spec::SpecError>() {
            return e.exit_code();
        }
        if let Some(e) = cause.downcast_ref::<reentry::output::OutputError>() {
            return e.exit_code();
        }
        if let Some(e) = cause.downcast_ref::<reentry::store::StoreError>() {
            return e.exit_code();
        }
        if let Some(e) = cause.downcast_ref::<reentry::mission::MissionError>() {
            return e.exit_code();
        }
    }
    EXIT_FAILURE
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use reentry::integrate::{AdaptiveSettings, DEFAULT_RK4_DT_S};

    /// `--from` excludes exactly the flags that describe a case: every one of them is a flag
    /// of `reentry case`, and every flag of `reentry case` is one of them, or one that
    /// applies with `--from` too.
    #[test]
    fn from_conflicts_with_every_case_flag() {
        let mut cli = super::Cli::command();
        let case = cli.find_subcommand_mut("case").expect("case subcommand");
        let ids: Vec<String> = case
            .get_arguments()
            .map(|a| a.get_id().to_string())
            .collect();
        for f in super::case::CASE_FLAGS {
            assert!(
                ids.iter().any(|i| i == f),
                "{f} is not a flag of reentry case"
            );
        }
        let with_from = [
            "from",
            "case_id",
            "trajectory",
            "trajectory_interval_s",
            "json",
            "help",
        ];
        for id in &ids {
            assert!(
                super::case::CASE_FLAGS.contains(&id.as_str()) || with_from.contains(&id.as_str()),
                "--{id} is neither a case flag nor one that applies with --from"
            );
        }
    }

    /// Defaults that clap cannot show itself (options refused with the other integrator) are
    /// written in the help text; they must be the ones the code uses.
    #[test]
    fn case_help_states_the_integrators_defaults() {
        let mut cli = super::Cli::command();
        let help = cli
            .find_subcommand_mut("case")
            .expect("case subcommand")
            .render_long_help()
            .to_string();
        for default in [
            format!("default {DEFAULT_RK4_DT_S}"),
            format!("default {:e}", AdaptiveSettings::default().rtol),
        ] {
            assert!(help.contains(&default), "`{default}` not in:\n{help}");
        }
    }
}
