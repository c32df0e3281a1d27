//! The `sweep` command line: parses arguments, dispatches, maps errors to exit codes
//! (0 done, 1 interrupted, 2 bad input or the sweep could not be done).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use sweep::{SweepError, commands};
use wiper_core::SolverOptions;

#[derive(Parser)]
#[command(
    name = "sweep",
    version,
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
        /// End of the span in seconds (default: one round trip, 2π/ω).
        #[arg(long, conflicts_with = "cycles")]
        t_end: Option<f64>,
        /// Span in holder round trips.
        #[arg(long)]
        cycles: Option<f64>,
        /// Write the trace (every --dt and every event) to this Parquet file.
        #[arg(long, value_name = "FILE.parquet")]
        trace: Option<PathBuf>,
        /// Sampling interval of the trace in seconds.
        #[arg(long, default_value_t = 1e-3)]
        dt: f64,
        /// Relative tolerance of the integrator.
        #[arg(long, default_value_t = SolverOptions::default().rtol)]
        rtol: f64,
        /// Absolute tolerance on the angles (rad); the rates use atol/T.
        #[arg(long, default_value_t = SolverOptions::default().atol)]
        atol: f64,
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
        /// Run shard K of N (1 ≤ K ≤ N): every N-th run starting at the K-th.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Allow plans above the run cap.
        #[arg(long)]
        force: bool,
    },
    /// Find the jump boundary along the spec's `boundary.axis` for every point of its other axes
    /// (OUT/boundary.parquet; the runs go to OUT/runs/).
    Boundary {
        /// Sweep spec (JSON), e.g. sweeps/default.json.
        spec: PathBuf,
        #[command(flatten)]
        data: DatasetArgs,
    },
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
    /// Finish an interrupted sweep: skip the runs already in the dataset (`boundary` always reuses them).
    #[arg(long)]
    resume: bool,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

impl DatasetArgs {
    fn request(self, shard: Option<String>, force: bool) -> commands::Request {
        commands::Request { out: self.out, jobs: self.jobs, resume: self.resume, shard, quiet: self.quiet, force }
    }
}

/// Ctrl-C or SIGTERM: finish the runs in flight, write the last part, exit 1.
fn stop_on_signal() -> Result<(), SweepError> {
    ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst))
        .map_err(|e| SweepError::Usage(format!("cannot install the signal handler: {e}")))
}

static STOP: AtomicBool = AtomicBool::new(false);

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode, SweepError> {
    match cli.cmd {
        Cmd::Params => print_out(&commands::params()),
        Cmd::Simulate { set, t_end, cycles, trace, dt, rtol, atol } => {
            let opts = SolverOptions { rtol, atol, ..SolverOptions::default() };
            print_out(&commands::simulate(&set, t_end, cycles, trace.as_deref(), dt, opts)?)
        }
        Cmd::Plan { spec, force, jobs } => print_out(&commands::plan(&spec, force, jobs)?),
        Cmd::Run { spec, data, shard, force } => {
            stop_on_signal()?;
            let r = commands::run(&spec, &data.request(shard, force), &STOP)?;
            eprintln!("{}", commands::report_text(&r));
            Ok(if r.interrupted { ExitCode::from(1) } else { ExitCode::SUCCESS })
        }
        Cmd::Boundary { spec, data } => {
            stop_on_signal()?;
            let r = commands::boundary(&spec, &data.request(None, false), &STOP)?;
            eprintln!("{}", commands::boundary_text(&r));
            Ok(if r.interrupted { ExitCode::from(1) } else { ExitCode::SUCCESS })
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
