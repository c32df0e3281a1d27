//! The `sweep` command line: parses arguments, dispatches, maps errors to exit codes.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use sweep::SweepError;
use sweep::columns::{RunRow, to_json};
use wiper_core::{PARAMS, Params, SolverOptions};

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
        /// Absolute tolerance on the angles (rad).
        #[arg(long, default_value_t = SolverOptions::default().atol)]
        atol: f64,
    },
    /// List every parameter with its unit, default and allowed range.
    Params,
}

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
        Cmd::Params => {
            let mut s = format!("{:<12} {:<10} {:>13}  {:<12} meaning\n", "name", "unit", "default", "range");
            for p in PARAMS {
                let d = format!("{:.6e}", p.default);
                s += &format!("{:<12} {:<10} {:>13}  {:<12} {}\n", p.name, p.unit, d, p.range.to_string(), p.doc);
            }
            print_out(&s)
        }
        Cmd::Simulate { set, t_end, cycles, trace, dt, rtol, atol } => {
            let mut p = Params::table1();
            sweep::overrides::apply(&mut p, &set)?;
            p.validate()?;
            let opts = SolverOptions { rtol, atol, ..SolverOptions::default() };
            let t_end = match (t_end, cycles) {
                (Some(t), _) => t,
                (None, Some(c)) => c * p.period(),
                (None, None) => p.period(),
            };
            let run = wiper_core::simulate(&p, &opts, t_end, trace.as_ref().map(|_| dt))?;
            let row = RunRow {
                run_id: sweep::output::run_id(&p, &opts, t_end),
                index: 0,
                params: p,
                options: opts,
                summary: run.summary.clone(),
            };
            let json = to_json(&row);
            if let Some(path) = &trace {
                sweep::trace::write_trace(&run, path, json.to_string())?;
            }
            print_out(&(serde_json::to_string_pretty(&json).expect("JSON of plain values") + "\n"))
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
