//! The `sweep` command line: parses arguments, dispatches, maps errors to exit codes
//! (0 done, 1 interrupted or incomplete, 2 bad input or the work could not be done, 3 a run
//! stored twice).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use sweep::commands::{self, Output, Told};
use sweep::{SweepError, exit};

#[derive(Parser)]
#[command(
    name = "sweep",
    version = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("WIPER_GIT_COMMIT"), ")"),
    about = "Wiper-blade jump analysis: single runs, parameter sweeps to Parquet, jump boundaries"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run one simulation and print its summary as one JSON object.
    Simulate {
        #[command(flatten)]
        args: commands::Simulate,
    },
    /// List every parameter with its unit, default and allowed range.
    Params,
    /// Show what a sweep spec would run: count, axes, first runs, time estimate.
    Plan {
        /// Sweep spec (JSON), e.g. sweeps/default.json.
        spec: PathBuf,
        /// Allow plans above the run cap.
        #[arg(long)]
        force: bool,
        /// Threads assumed for the estimate (default: all cores).
        #[arg(long, value_parser = commands::parse_jobs, allow_hyphen_values = true)]
        jobs: Option<usize>,
    },
    /// Run a sweep spec into a Parquet dataset (OUT/runs/part-*.parquet).
    Run {
        /// Sweep spec (JSON), e.g. sweeps/default.json.
        spec: PathBuf,
        #[command(flatten)]
        data: commands::Request,
    },
    /// Find the jump boundary along the spec's `boundary.axis` for every point of its other axes
    /// (OUT/boundary.parquet; the runs go to OUT/runs/).
    Boundary {
        /// Sweep spec (JSON), e.g. sweeps/default.json.
        spec: PathBuf,
        #[command(flatten)]
        data: commands::Request,
    },
    /// Check a dataset against its own study: expected, stored, missing, duplicated and failed
    /// runs, per shard and in total. Exit status 0 when complete, 1 when not, 3 when a run is
    /// stored twice.
    Status {
        /// Output directory (holding runs/) or the runs dataset directory.
        dir: PathBuf,
        /// Print the status as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Summarise the sampled plans of a dataset per grid point: the probability of a jump with
    /// its 95% Wilson interval, quantiles of t_jump, jump_margin and n_min, and for Saltelli
    /// designs first-order and total Sobol indices. Also writes summary.parquet (and
    /// sensitivity.parquet) beside runs/.
    Summary {
        /// Output directory (holding runs/) or the runs dataset directory.
        dir: PathBuf,
        /// Print the summary as JSON (a list of objects, one per grid point).
        #[arg(long)]
        json: bool,
        /// A further numeric column whose Sobol indices to compute (repeatable).
        #[arg(long = "output", value_name = "COLUMN")]
        outputs: Vec<String>,
    },
    /// Write one self-contained HTML page of a dataset (OUT/report.html): status, plans and
    /// specs, the map of outcomes with the boundary, the summary of sampled plans, failures by
    /// kind, runs per second and wall time per run. Exit status 1 if the dataset is not complete.
    Report {
        /// Output directory (holding runs/) or the runs dataset directory.
        dir: PathBuf,
        /// Where to write the page (default: OUT/report.html).
        #[arg(long, short = 'o', value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// Rewrite a dataset's part files into a few large ones, dropping duplicate runs; atomic.
    Compact {
        /// Output directory (holding runs/) or the runs dataset directory.
        dir: PathBuf,
        /// Largest number of rows per part file (at least 1).
        #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..))]
        max_rows: u64,
    },
    /// Write a dataset's damaged (or missing) study file anew from the specs, commands and shards
    /// its parts carry in their metadata; the damaged file is kept beside it.
    RebuildStudy {
        /// Output directory (holding runs/) or the runs dataset directory.
        dir: PathBuf,
    },
    /// Merge datasets written in separate directories (e.g. one per shard) into one.
    Merge {
        /// The dataset to merge into (created if missing).
        into: PathBuf,
        /// The datasets to merge from (left unchanged).
        #[arg(required = true)]
        sources: Vec<PathBuf>,
        /// Largest number of rows per new part file (at least 1).
        #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..))]
        max_rows: u64,
    },
}

/// Ctrl-C or SIGTERM: finish the runs in flight, write the last part, exit 1; whatever is still
/// running a second later is cut (exit 130), as by a second signal: the journals keep the runs,
/// `--resume` recovers them. Neither cuts a compaction's swap of its parts.
fn stop_on_signal(stop: Arc<AtomicBool>) -> Result<(), SweepError> {
    ctrlc::set_handler(move || {
        stop.store(true, Ordering::SeqCst);
        if sweep::signals::interrupt() {
            eprintln!("interrupted twice: exiting now; run again with --resume to recover the journalled runs");
            sweep::signals::exit_after_critical(exit::CUT.into());
        }
        eprintln!("interrupted: finishing the runs in flight (interrupt again to exit at once)");
        std::thread::spawn(|| {
            std::thread::sleep(GRACE);
            eprintln!(
                "interrupted: still running after {} s, exiting now; run again with --resume to recover the journalled runs",
                GRACE.as_secs()
            );
            sweep::signals::exit_after_critical(exit::CUT.into());
        });
    })
    .map_err(|e| SweepError::Usage(format!("cannot install the signal handler: {e}")))
}

/// Ctrl-C or SIGTERM for a command that writes no runs (`simulate`, `plan`, `status`, `summary`,
/// `report`, `rebuild-study`, `params`): exit 130 at once, after any critical section (a compaction `status`
/// completes), removing the file being written under a temporary name (a trace, a summary).
fn exit_on_signal() -> Result<(), SweepError> {
    ctrlc::set_handler(|| {
        eprintln!("interrupted");
        sweep::signals::exit_after_critical(exit::CUT.into());
    })
    .map_err(|e| SweepError::Usage(format!("cannot install the signal handler: {e}")))
}

/// How long an interrupted command may take to stop.
const GRACE: std::time::Duration = std::time::Duration::from_secs(1);

/// Where a spec holds what `sweep simulate`'s flag `flag` sets for one run.
fn spec_home(flag: &str) -> Option<&'static str> {
    Some(match flag {
        "--after-jump" => "the spec's `span.after_jump` (\"continue\" or \"stop\")",
        "--t-end" => "the spec's `span.seconds`",
        "--cycles" => "the spec's `span.cycles`",
        "--rtol" => "the spec's `solver.rtol`",
        "--atol" => "the spec's `solver.atol`",
        "--method" => "the spec's `solver.method`",
        "--solver" => "the spec's `solver` section",
        "--contact" => "the spec's `contact`",
        "--set" => "the spec's `base` (or an axis)",
        "--profile" => "the spec's `base.profile`",
        _ => return None,
    })
}

/// The parsed command line; a flag of `sweep simulate` given to a command that reads a spec is
/// refused naming where the spec holds it (clap's own tip would be `-- --after-jump`).
fn parse(args: &[String]) -> Cli {
    match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::{ContextKind, ContextValue, ErrorKind};
            let flag = match e.get(ContextKind::InvalidArg) {
                Some(ContextValue::String(s)) => s.split(['=', ' ']).next().unwrap_or("").to_string(),
                _ => String::new(),
            };
            let cmd = args.first().map(String::as_str).unwrap_or("");
            match spec_home(&flag) {
                Some(home) if e.kind() == ErrorKind::UnknownArgument && ["run", "boundary", "plan"].contains(&cmd) => {
                    eprintln!(
                        "error: `sweep {cmd}` takes no {flag}: a sweep's runs are set by its spec, so set {home} (docs/spec.md); `sweep simulate {flag}` sets it for one run"
                    );
                    std::process::exit(exit::ERROR.into());
                }
                _ => e.exit(),
            }
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    sweep::dataset::lock::set_holder(&format!("sweep {}", args.join(" ")));
    match run(parse(&args)) {
        Ok(code) => code,
        Err(SweepError::Interrupted) => {
            eprintln!("interrupted before anything was written");
            ExitCode::from(exit::INTERRUPTED)
        }
        Err(e) if e.interrupted() => {
            eprintln!("{e}");
            ExitCode::from(exit::INTERRUPTED)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(exit::ERROR)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode, SweepError> {
    let stop = Arc::new(AtomicBool::new(false));
    match cli.cmd {
        Cmd::Params => {
            exit_on_signal()?;
            print_out(&commands::params(Output::Text))
        }
        Cmd::Simulate { args } => {
            exit_on_signal()?;
            print_out(&commands::simulate(&args)?)
        }
        Cmd::Plan { spec, force, jobs } => {
            exit_on_signal()?;
            print_out(&commands::plan(&spec, force, jobs, &stop)?)
        }
        Cmd::Run { spec, data } => {
            stop_on_signal(stop.clone())?;
            report(commands::run(&spec, &data, stop)?)
        }
        Cmd::Boundary { spec, data } => {
            stop_on_signal(stop.clone())?;
            report(commands::boundary(&spec, &data, stop)?)
        }
        Cmd::Status { dir, json } => {
            exit_on_signal()?;
            let s = commands::status(&dir, Output::json_if(json))?;
            print_out(&s.text)?;
            Ok(ExitCode::from(s.status))
        }
        Cmd::Summary { dir, json, outputs } => {
            exit_on_signal()?;
            let s = commands::summary(&dir, &outputs, Output::json_if(json))?;
            print_out(&s.text)?;
            Ok(ExitCode::from(s.status))
        }
        Cmd::Report { dir, out } => {
            exit_on_signal()?;
            report(commands::report(&dir, out.as_deref())?)
        }
        Cmd::Compact { dir, max_rows } => {
            stop_on_signal(stop.clone())?;
            report(commands::compact(&dir, max_rows as usize, &stop)?)
        }
        Cmd::RebuildStudy { dir } => {
            exit_on_signal()?;
            report(commands::rebuild_study(&dir)?)
        }
        Cmd::Merge { into, sources, max_rows } => {
            stop_on_signal(stop.clone())?;
            report(commands::merge(&into, &sources, max_rows as usize, &stop)?)
        }
    }
}

/// The report of a command that writes a dataset, on stderr; its exit status.
fn report(t: Told) -> Result<ExitCode, SweepError> {
    eprintln!("{}", t.text);
    Ok(ExitCode::from(t.status))
}

/// Writes to stdout; a closed pipe (`| head`) ends quietly instead of panicking.
fn print_out(s: &str) -> Result<ExitCode, SweepError> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(s.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(ExitCode::SUCCESS),
        Err(e) => Err(SweepError::Io { path: "<stdout>".into(), source: e }),
        Ok(()) => Ok(ExitCode::SUCCESS),
    }
}

#[cfg(test)]
mod tests {
    /// The defaults written for `--help` are the solver's, and those the Python package starts
    /// from ([`sweep::commands::Simulate::default`]).
    #[test]
    fn simulate_defaults_are_the_solvers() {
        use clap::Parser;
        let cli = super::Cli::parse_from(["sweep", "simulate"]);
        let super::Cmd::Simulate { args } = cli.cmd else { panic!("simulate") };
        let d = wiper_core::SolverOptions::default();
        assert_eq!((args.rtol, args.atol), (d.rtol, d.atol));
        assert_eq!(args, sweep::commands::Simulate::default());
    }
}
