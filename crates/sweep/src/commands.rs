//! The bodies of the subcommands; `main.rs` only parses arguments and maps errors to exit codes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use wiper_core::{PARAMS, Params, SolverOptions};

use crate::columns::{RunRow, to_json};
use crate::error::SweepError;
use crate::plan::{Plan, describe};
use crate::runner::execute;
use crate::spec::Spec;
use crate::sweep::{Report, RunArgs, run_sweep};

/// `sweep params`: every parameter with unit, default and range.
pub fn params() -> String {
    let mut s = format!("{:<12} {:<10} {:>13}  {:<12} meaning\n", "name", "unit", "default", "range");
    for p in PARAMS {
        let d = format!("{:.6e}", p.default);
        let doc = p.doc.split(" (").next().unwrap_or(p.doc);
        let _ = writeln!(s, "{:<12} {:<10} {:>13}  {:<12} {}", p.name, p.unit, d, p.range.to_string(), doc);
    }
    s
}

/// Span of `simulate`: seconds, round trips, or one round trip.
pub fn span(p: &Params, t_end: Option<f64>, cycles: Option<f64>) -> f64 {
    match (t_end, cycles) {
        (Some(t), _) => t,
        (None, Some(c)) => c * p.period(),
        (None, None) => p.period(),
    }
}

/// `sweep simulate`: one run; the summary as pretty JSON, and the trace if asked.
pub fn simulate(
    sets: &[String],
    t_end: Option<f64>,
    cycles: Option<f64>,
    trace: Option<&Path>,
    dt: f64,
    opts: SolverOptions,
) -> Result<String, SweepError> {
    let mut p = Params::table1();
    crate::overrides::apply(&mut p, sets)?;
    p.validate()?;
    let t_end = span(&p, t_end, cycles);
    let run = wiper_core::simulate(&p, &opts, t_end, trace.map(|_| dt))?;
    let row = RunRow {
        run_id: crate::output::run_id(&p, &opts, t_end),
        index: 0,
        params: p,
        options: opts,
        summary: run.summary.clone(),
    };
    let json = to_json(&row);
    if let Some(path) = trace {
        crate::trace::write_trace(&run, path, json.to_string())?;
    }
    Ok(serde_json::to_string_pretty(&json).expect("JSON of plain values") + "\n")
}

/// `sweep plan`: run count, axes, first runs and a time estimate from a few sample runs.
pub fn plan(spec_path: &Path, force: bool, jobs: Option<usize>) -> Result<String, SweepError> {
    let spec = Spec::load(spec_path)?;
    let plan = Plan::build(spec, force)?;
    let mut s = String::new();
    let _ = writeln!(s, "sweep `{}`: {} run{}", plan.spec.name, plan.len, if plan.len == 1 { "" } else { "s" });
    if !plan.spec.description.is_empty() {
        let _ = writeln!(s, "  {}", plan.spec.description);
    }
    for d in &plan.dims {
        for (n, v) in d.names.iter().zip(&d.values) {
            let shown: Vec<String> = v.iter().take(8).map(|x| format!("{x}")).collect();
            let more = if v.len() > 8 { format!(", … ({} values)", v.len()) } else { String::new() };
            let zipped =
                if d.names.len() > 1 { format!(" (zipped with {})", d.names.join(", ")) } else { String::new() };
            let _ = writeln!(s, "  axis {n}: [{}{more}]{zipped}", shown.join(", "));
        }
    }
    for r in (0..plan.len.min(5)).map(|i| plan.run(i)) {
        let _ = writeln!(
            s,
            "  run {:>5} {}  t_end = {:.4} s  id {}",
            r.index,
            describe(&r.params, &plan.dims),
            r.t_end,
            r.run_id
        );
    }
    if plan.len > 5 {
        let _ = writeln!(s, "  …");
    }
    // Estimate from up to 3 runs spread over the plan.
    let n = plan.len;
    let samples: Vec<usize> =
        [0, n / 2, n.saturating_sub(1)].into_iter().collect::<std::collections::BTreeSet<_>>().into_iter().collect();
    let t0 = Instant::now();
    for &i in &samples {
        execute(&plan.run(i), &plan.spec.solver);
    }
    let per_run = t0.elapsed().as_secs_f64() / samples.len() as f64;
    let threads = jobs.unwrap_or_else(rayon::current_num_threads);
    let _ = writeln!(
        s,
        "estimate: {:.1} s on {threads} thread(s) ({:.1} ms per run, timed on {} sample run(s))",
        per_run * n as f64 / threads as f64,
        per_run * 1e3,
        samples.len()
    );
    Ok(s)
}

/// Default output directory of a spec: `results/<name>`.
pub fn default_out(spec: &Spec) -> PathBuf {
    PathBuf::from("results").join(&spec.name)
}

/// Options shared by `sweep run` and `sweep boundary`, as given on the command line.
#[derive(Clone, Debug, Default)]
pub struct Request {
    /// Output directory (default: `results/<name>`).
    pub out: Option<PathBuf>,
    pub jobs: Option<usize>,
    pub resume: bool,
    /// `K/N`, 1-based.
    pub shard: Option<String>,
    pub quiet: bool,
    pub force: bool,
}

impl Request {
    /// Checks the options and resolves them against the spec.
    pub fn resolve(&self, spec: &Spec) -> Result<RunArgs, SweepError> {
        let shard = self.shard.as_deref().map(crate::sweep::parse_shard).transpose()?.unwrap_or((0, 1));
        if self.jobs == Some(0) {
            return Err(SweepError::Usage("--jobs must be ≥ 1".into()));
        }
        let out = self.out.clone().unwrap_or_else(|| default_out(spec));
        Ok(RunArgs { out, jobs: self.jobs, resume: self.resume, shard, quiet: self.quiet })
    }
}

/// `sweep run`.
pub fn run(spec_path: &Path, req: &Request, stop: &AtomicBool) -> Result<Report, SweepError> {
    let spec = Spec::load(spec_path)?;
    let args = req.resolve(&spec)?;
    let plan = Plan::build(spec, req.force)?;
    run_sweep(&plan, &args, stop)
}

/// `sweep boundary`.
pub fn boundary(
    spec_path: &Path,
    req: &Request,
    stop: &AtomicBool,
) -> Result<crate::boundary::BoundaryReport, SweepError> {
    let spec = Spec::load(spec_path)?;
    if req.shard.is_some() {
        return Err(SweepError::Usage(
            "sweep boundary does not take --shard; shard the outer grid with separate specs".into(),
        ));
    }
    let args = req.resolve(&spec)?;
    crate::boundary::run_boundary(&spec, &args, stop)
}

/// The report of a boundary search.
pub fn boundary_text(r: &crate::boundary::BoundaryReport) -> String {
    let s = format!(
        "{}: {} transition(s) over {} outer point(s), {} unresolved; {} runs used ({} reused from {}); a dense grid at the same resolution needs {} runs ({:.1}x more)",
        r.boundary_file.display(),
        r.transitions,
        r.outer_points,
        r.unresolved,
        r.runs_used,
        r.runs_reused,
        r.dataset.display(),
        r.dense_equivalent,
        r.dense_equivalent as f64 / r.runs_used.max(1) as f64
    );
    s + interrupted_hint(r.interrupted)
}

/// The one-paragraph report of a sweep.
pub fn report_text(r: &Report) -> String {
    let s = format!(
        "{}: {} runs in this shard; {} already done, {} recovered from journals, {} run now ({} jumped, {} failed); {} part file(s) written",
        r.dataset.display(),
        r.planned,
        r.already_done,
        r.recovered,
        r.ran,
        r.jumped,
        r.failed,
        r.parts
    );
    s + interrupted_hint(r.interrupted)
}

/// The line that tells an interrupted user how to finish.
fn interrupted_hint(interrupted: bool) -> &'static str {
    if interrupted {
        "\ninterrupted: the runs so far are stored; run the same command with --resume to finish"
    } else {
        ""
    }
}
