//! The `sweep` command line: parses arguments, dispatches, maps errors to exit codes
//! (0 done, 1 interrupted or incomplete, 2 bad input or the work could not be done, 3 a run
//! stored twice).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use sweep::{SweepError, commands, exit, report};
use wiper_core::SolverOptions;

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
        /// Override a parameter (see `sweep params`), e.g. --set theta0_deg=10. Repeatable.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// A tabulated shape of the attack angle along the stroke, as a spec's `profile`, e.g.
        /// '{"points": [[0, 0], [0.5, 3], [1, 0]]}' (s = y/(2a), Δθ0 in degrees).
        #[arg(long, value_name = "JSON")]
        profile: Option<String>,
        /// End of the span in seconds (default: one round trip, 2π/ω).
        #[arg(long, conflicts_with = "cycles")]
        t_end: Option<f64>,
        /// Span in holder round trips.
        #[arg(long)]
        cycles: Option<f64>,
        /// What happens when the blade lifts off: stop (the paper's mode) or continue (free
        /// flight, landing and chatter, with the parameter `restitution`).
        #[arg(long, default_value = "stop", value_parser = parse_after_jump)]
        after_jump: wiper_core::AfterJump,
        /// Write the trace (every --dt and every event) to this Parquet file.
        #[arg(long, value_name = "FILE.parquet")]
        trace: Option<PathBuf>,
        /// Sampling interval of the trace in seconds.
        #[arg(long, default_value_t = 1e-3)]
        dt: f64,
        /// Relative tolerance of the integrator.
        #[arg(long, default_value = "1e-8")]
        rtol: f64,
        /// Absolute tolerance on the angles (rad); the rates use atol/T.
        #[arg(long, default_value = "1e-9")]
        atol: f64,
        /// The Runge-Kutta pair: dp5, tsit5, vern6 or dop853.
        #[arg(long, default_value = SolverOptions::default().method.as_str(), value_parser = parse_method)]
        method: wiper_core::MethodName,
        /// Any solver option of a spec's `solver` section, e.g. --solver h_max=1e-4 (`none`: the
        /// default period/200), --solver max_steps=100000; over --method, --rtol, --atol. Repeatable.
        #[arg(long = "solver", value_name = "NAME=VALUE")]
        solver: Vec<String>,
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
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Run a sweep spec into a Parquet dataset (OUT/runs/part-*.parquet).
    Run {
        /// Sweep spec (JSON), e.g. sweeps/default.json.
        spec: PathBuf,
        #[command(flatten)]
        data: DatasetArgs,
    },
    /// Find the jump boundary along the spec's `boundary.axis` for every point of its other axes
    /// (OUT/boundary.parquet; the runs go to OUT/runs/).
    Boundary {
        /// Sweep spec (JSON), e.g. sweeps/default.json.
        spec: PathBuf,
        #[command(flatten)]
        data: DatasetArgs,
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
    /// Rewrite a dataset's part files into a few large ones, dropping duplicate runs; atomic.
    Compact {
        /// Output directory (holding runs/) or the runs dataset directory.
        dir: PathBuf,
        /// Largest number of rows per part file (at least 1).
        #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..))]
        max_rows: u64,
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

fn parse_after_jump(s: &str) -> Result<wiper_core::AfterJump, String> {
    wiper_core::AfterJump::parse(s).ok_or_else(|| "not a choice; one of stop, continue".to_string())
}

fn parse_method(s: &str) -> Result<wiper_core::MethodName, String> {
    let names: Vec<&str> = wiper_core::MethodName::ALL.iter().map(|m| m.as_str()).collect();
    wiper_core::MethodName::parse(s).ok_or_else(|| format!("not a method; one of {}", names.join(", ")))
}

/// Options of the commands that write a runs dataset.
#[derive(clap::Args)]
struct DatasetArgs {
    /// Output directory (default: results/<name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Finish an interrupted sweep, or work alongside other writers: skip the runs already stored
    /// and recover the journals of interrupted writers.
    #[arg(long)]
    resume: bool,
    /// Run shard K of N (1 ≤ K ≤ N): every N-th run (for boundary, block of lines) from the K-th.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
    /// Allow plans above the run cap.
    #[arg(long)]
    force: bool,
}

impl DatasetArgs {
    fn request(self) -> commands::Request {
        commands::Request {
            out: self.out,
            jobs: self.jobs,
            resume: self.resume,
            shard: self.shard,
            quiet: self.quiet,
            force: self.force,
        }
    }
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

/// How long an interrupted command may take to stop.
const GRACE: std::time::Duration = std::time::Duration::from_secs(1);

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    sweep::dataset::lock::set_holder(&format!("sweep {}", args.join(" ")));
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(SweepError::Interrupted) => {
            eprintln!("interrupted before anything was written");
            ExitCode::from(exit::INTERRUPTED)
        }
        Err(e @ SweepError::LockWaitInterrupted { .. }) => {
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
    let done = |interrupted: bool| ExitCode::from(if interrupted { exit::INTERRUPTED } else { exit::SUCCESS });
    match cli.cmd {
        Cmd::Params => print_out(&report::params()),
        Cmd::Simulate { set, profile, t_end, cycles, after_jump, trace, dt, rtol, atol, method, solver } => {
            let opts =
                commands::solver_options(SolverOptions { method, rtol, atol, ..SolverOptions::default() }, &solver)?;
            print_out(&commands::simulate(commands::SimulateArgs {
                sets: &set,
                profile: profile.as_deref(),
                t_end,
                cycles,
                after_jump,
                trace: trace.as_deref(),
                dt,
                opts,
            })?)
        }
        Cmd::Plan { spec, force, jobs } => {
            stop_on_signal(stop.clone())?;
            print_out(&commands::plan(&spec, force, jobs, &stop)?)
        }
        Cmd::Run { spec, data } => {
            stop_on_signal(stop.clone())?;
            let r = commands::run(&spec, &data.request(), stop)?;
            eprintln!("{}", report::run(&r));
            Ok(done(r.interrupted))
        }
        Cmd::Boundary { spec, data } => {
            stop_on_signal(stop.clone())?;
            let r = commands::boundary(&spec, &data.request(), stop)?;
            eprintln!("{}", report::boundary(&r));
            Ok(done(r.interrupted))
        }
        Cmd::Status { dir, json } => {
            let s = commands::status(&dir)?;
            if json {
                print_out(&(serde_json::to_string_pretty(&s).expect("plain values") + "\n"))?;
            } else {
                print_out(&report::status(&s))?;
            }
            Ok(ExitCode::from(s.exit_code()))
        }
        Cmd::Summary { dir, json, outputs } => {
            let (out, runs) = commands::dataset_dirs(&dir);
            let points = sweep::summary::summarise(&runs, &outputs)?;
            sweep::summary::write_tables(&out, &points)?;
            if json {
                print_out(
                    &(serde_json::to_string_pretty(&sweep::summary::to_json(&points)).expect("plain values") + "\n"),
                )?;
            } else {
                print_out(&report::summary(&points))?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Compact { dir, max_rows } => {
            stop_on_signal(stop.clone())?;
            let r = commands::compact(&dir, max_rows as usize, &stop)?;
            eprintln!("{}", report::compaction(&dir.display().to_string(), &r));
            Ok(done(r.interrupted))
        }
        Cmd::Merge { into, sources, max_rows } => {
            stop_on_signal(stop.clone())?;
            let r = commands::merge(&into, &sources, max_rows as usize, &stop)?;
            eprintln!("{}", report::compaction(&into.display().to_string(), &r));
            Ok(done(r.interrupted))
        }
    }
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
    /// The defaults written for `--help` are the solver's.
    #[test]
    fn simulate_defaults_are_the_solvers() {
        use clap::Parser;
        let cli = super::Cli::parse_from(["sweep", "simulate"]);
        let super::Cmd::Simulate { rtol, atol, .. } = cli.cmd else { panic!("simulate") };
        let d = super::SolverOptions::default();
        assert_eq!((rtol, atol), (d.rtol, d.atol));
    }
}
