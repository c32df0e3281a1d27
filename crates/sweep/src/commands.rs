//! The bodies of the subcommands; `main.rs` only parses arguments and maps errors to exit codes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use wiper_core::{AfterJump, PARAMS, Params, SolverOptions};

use crate::columns::{RunRow, to_json};
use crate::dataset::compact::{self, CompactReport};
use crate::dataset::lock::{WriterCommand, WriterInfo};
use crate::dataset::recover::Recovery;
use crate::dataset::status::{self, DatasetStatus};
use crate::dataset::study::Study;
use crate::dataset::{Dataset, Open};
use crate::error::SweepError;
use crate::execute::{RunArgs, RunReport, run_sweep};
use crate::plan::{Plan, describe};
use crate::runner::execute;
use crate::shard::Shard;
use crate::spec::Spec;

/// `sweep params`: every parameter with unit, default and range, in aligned columns.
pub fn params() -> String {
    let rows: Vec<[String; 5]> = PARAMS
        .iter()
        .map(|p| {
            let doc = p.doc.split(" (").next().unwrap_or(p.doc);
            [
                p.name.to_string(),
                p.unit.to_string(),
                wiper_core::params::shown(p.default),
                p.range.to_string(),
                doc.to_string(),
            ]
        })
        .collect();
    let head = ["name", "unit", "default", "range", "meaning"].map(String::from);
    let w: Vec<usize> = (0..4)
        .map(|c| rows.iter().chain(std::iter::once(&head)).map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut s = String::new();
    for r in std::iter::once(&head).chain(&rows) {
        let _ = writeln!(
            s,
            "{:<a$}  {:<b$}  {:>c$}  {:<d$}  {}",
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            a = w[0],
            b = w[1],
            c = w[2],
            d = w[3]
        );
    }
    s
}

/// Span of `simulate`: seconds, round trips, or one round trip.
pub fn span(p: &Params, t_end: Option<f64>, cycles: Option<f64>) -> Result<f64, SweepError> {
    let positive = |name: &str, v: f64| {
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(SweepError::Usage(format!("{name} must be a positive number, got {v}")))
        }
    };
    Ok(match (t_end, cycles) {
        (Some(t), _) => positive("--t-end", t)?,
        (None, Some(c)) => positive("--cycles", c)? * p.period(),
        (None, None) => p.period(),
    })
}

/// What `sweep simulate` runs: parameter overrides, the span, the trace, the solver.
pub struct SimulateArgs<'a> {
    pub sets: &'a [String],
    pub profile: Option<&'a str>,
    pub t_end: Option<f64>,
    pub cycles: Option<f64>,
    pub after_jump: AfterJump,
    pub trace: Option<&'a Path>,
    pub dt: f64,
    pub opts: SolverOptions,
}

/// `sweep simulate`: one run; the summary as pretty JSON, and the trace if asked.
pub fn simulate(a: SimulateArgs<'_>) -> Result<String, SweepError> {
    Ok(simulate_into(a, false)?.0)
}

/// A trace in memory: its schema (with the run's summary in the metadata) and record batches.
pub type TraceTable = (Arc<arrow_schema::Schema>, Vec<arrow_array::RecordBatch>);

/// [`simulate`] with the trace as Arrow record batches in memory (`a.trace` is not used).
pub fn simulate_traced(a: SimulateArgs<'_>) -> Result<(String, TraceTable), SweepError> {
    let (json, table) = simulate_into(a, true)?;
    Ok((json, table.expect("traced in memory")))
}

fn simulate_into(a: SimulateArgs<'_>, memory: bool) -> Result<(String, Option<TraceTable>), SweepError> {
    let SimulateArgs { sets, profile, t_end, cycles, after_jump, trace, dt, opts } = a;
    let trace = if memory { None } else { trace };
    let mut p = Params::table1();
    crate::overrides::apply(&mut p, sets)?;
    if let Some(text) = profile {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            SweepError::Usage(format!("--profile must be JSON like '{{\"points\": [[0, 0], [1, 5]]}}': {e}"))
        })?;
        p.profile = crate::spec::parse_profile(&v, "--profile")?;
    }
    p.validate()?;
    if p.restitution != 0.0 && after_jump == AfterJump::Stop {
        return Err(SweepError::Usage("restitution acts only after a lift-off: add --after-jump continue".into()));
    }
    if let Some(path) = trace {
        crate::trace::output_path(path)?;
    }
    let t_end = span(&p, t_end, cycles)?;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SweepError::Usage(format!("--dt must be a positive number, got {dt}")));
    }
    let span = wiper_core::Span { t_end, after_jump };
    // The trace streams to disk as the run makes it (memory stays flat), or into record
    // batches, within a size limit.
    if memory || trace.is_some() {
        crate::trace::check_size(t_end, dt)?;
    }
    let mut writer = trace.map(crate::trace::TraceWriter::create).transpose()?;
    let mut batches = memory.then(crate::trace::TraceBatches::default);
    let run = match (&mut writer, &mut batches) {
        (Some(w), _) => wiper_core::simulate_streamed(&p, &opts, span, dt, &mut |point| w.push(point))?,
        (_, Some(b)) => wiper_core::simulate_streamed(&p, &opts, span, dt, &mut |point| b.push(point))?,
        _ => wiper_core::simulate(&p, &opts, span, None)?,
    };
    let row = RunRow {
        run_id: crate::id::run_id(&p, &opts, span),
        index: 0,
        params: p,
        options: opts,
        after_jump,
        summary: run.summary,
    };
    let json = to_json(&row);
    if let Some(w) = writer {
        w.finish(json.to_string())?;
    }
    let table = batches.map(|b| b.finish(json.to_string())).transpose()?;
    Ok((serde_json::to_string_pretty(&json).expect("JSON of plain values") + "\n", table))
}

/// `sweep plan`: run count, axes, first runs and a time estimate from a few sample runs.
pub fn plan(spec_path: &Path, force: bool, jobs: Option<usize>, stop: &AtomicBool) -> Result<String, SweepError> {
    let spec = Spec::load(spec_path)?;
    let plan = Plan::build(spec, force, stop)?;
    let mut s = String::new();
    let _ = writeln!(s, "sweep `{}`: {} run{}", plan.spec.name, plan.len, if plan.len == 1 { "" } else { "s" });
    if plan.spec.sample.is_some() && plan.distinct() < plan.len {
        let _ =
            writeln!(s, "  {} distinct: the samples draw some runs more than once (each runs once)", plan.distinct());
    }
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
    if let Some(d) = &plan.spec.sample {
        let per = if d.method == crate::design::Method::Saltelli {
            format!("{} base points × {} rows (A, AB_1..AB_{}, B)", d.n, d.params.len() + 2, d.params.len())
        } else {
            format!("{} points", d.n)
        };
        let names: Vec<&str> = d.params.iter().map(|p| p.0).collect();
        let _ = writeln!(
            s,
            "  sample: {per} of `{}` (seed {}) at each of {} grid point(s), over {}",
            d.method.as_str(),
            d.seed,
            plan.len / plan.per_point,
            names.join(", ")
        );
        if let Some(t) = d.target_ci {
            let _ = writeln!(
                s,
                "  in rounds: {} samples per grid point, doubled while p_jump's 95% interval is wider than ±{t} (the {} runs above are the most)",
                d.n0, plan.len
            );
        }
    }
    for r in (0..plan.len.min(5)).map(|i| plan.run(i)) {
        let what = match &plan.spec.sample {
            None => describe(&r.params, &plan.dims),
            Some(d) => {
                let vals: Vec<String> =
                    d.params.iter().map(|(n, _)| format!("{n}={:.6}", r.params.get(n).expect("a parameter"))).collect();
                format!(
                    "grid point {} sample {}: {}",
                    r.index as usize / plan.per_point,
                    r.index as usize % plan.per_point,
                    vals.join(", ")
                )
            }
        };
        let _ = writeln!(s, "  run {:>5} {}  t_end = {:.4} s  id {}", r.index, what, r.span.t_end, r.run_id);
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
        "estimate: {} on {threads} thread(s) ({:.1} ms per run, timed on {} sample run(s))",
        duration(per_run * n as f64 / threads as f64),
        per_run * 1e3,
        samples.len()
    );
    Ok(s)
}

/// A duration for people: seconds, minutes, hours or days.
fn duration(secs: f64) -> String {
    match secs {
        s if s < 120.0 => format!("{s:.1} s"),
        s if s < 7200.0 => format!("{:.1} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.1} days", s / 86_400.0),
    }
}

/// Most worker threads (`--jobs`).
pub const MAX_JOBS: usize = 1024;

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
        let shard = self.shard.as_deref().map(Shard::parse).transpose()?.unwrap_or(Shard::ALL);
        if let Some(j) = self.jobs.filter(|&j| j == 0 || j > MAX_JOBS) {
            return Err(SweepError::Usage(format!("--jobs must be between 1 and {MAX_JOBS}, got {j}")));
        }
        let out = self.out.clone().unwrap_or_else(|| default_out(spec));
        Ok(RunArgs { out, jobs: self.jobs, resume: self.resume, shard, quiet: self.quiet })
    }
}

/// `sweep run`.
pub fn run(spec_path: &Path, req: &Request, stop: Arc<AtomicBool>) -> Result<RunReport, SweepError> {
    let spec = Spec::load(spec_path)?;
    let args = req.resolve(&spec)?;
    let plan = Plan::build(spec, req.force, &stop)?;
    run_sweep(&plan, &args, stop)
}

/// `sweep boundary`.
pub fn boundary(
    spec_path: &Path,
    req: &Request,
    stop: Arc<AtomicBool>,
) -> Result<crate::boundary::BoundaryReport, SweepError> {
    let spec = Spec::load(spec_path)?;
    let args = req.resolve(&spec)?;
    crate::boundary::run_boundary(&spec, &args, req.force, stop)
}

/// The output directory and runs dataset directory named by `p`: either the output directory
/// (holding `runs/`) or the runs directory itself.
pub fn dataset_dirs(p: &Path) -> (PathBuf, PathBuf) {
    use crate::dataset::names;
    let has_study = names::state_dir(p).join(names::STUDY).exists() || p.join(names::OLD_STUDY).exists();
    if has_study || p.file_name().is_some_and(|n| n == "runs") {
        let out = p.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
        (out, p.to_path_buf())
    } else {
        (p.to_path_buf(), p.join("runs"))
    }
}

/// `p` with links and `.`/`..` resolved: the deepest existing ancestor made canonical, the rest
/// appended (a destination may not exist yet).
fn resolved(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let mut head = abs.as_path();
    let mut tail = Vec::new();
    loop {
        if let Ok(c) = std::fs::canonicalize(head) {
            return tail.iter().rev().fold(c, |acc: PathBuf, n| acc.join(n));
        }
        match (head.parent(), head.file_name()) {
            (Some(parent), Some(name)) => {
                tail.push(name.to_os_string());
                head = parent;
            }
            _ => return abs,
        }
    }
}

/// `sweep status`.
pub fn status(p: &Path) -> Result<DatasetStatus, SweepError> {
    let (out, dir) = dataset_dirs(p);
    status::status(&dir, &|spec, n, version| crate::boundary::table_status(&out, spec, n, version))
}

/// Opens the existing dataset `dir` for a maintenance command, recovering dead writers. Its
/// parts carry the study's specs (one, or a list), solver options and the command.
fn open_existing(dir: &Path, command: WriterCommand, study: &Study) -> Result<crate::dataset::Opened, SweepError> {
    use parquet::file::metadata::KeyValue;
    let mut meta = crate::parquet_io::base_metadata();
    let specs: Vec<&serde_json::Value> = study.plans.iter().map(|p| &p.spec).collect();
    let spec = if specs.len() == 1 { specs[0].to_string() } else { serde_json::json!(specs).to_string() };
    meta.push(KeyValue::new("wiper_jump.spec".to_string(), spec));
    meta.push(KeyValue::new(
        "wiper_jump.solver".to_string(),
        serde_json::to_string(&study.solver).expect("plain values"),
    ));
    meta.push(KeyValue::new("wiper_jump.command".to_string(), command.to_string()));
    meta.push(KeyValue::new("wiper_jump.shard".to_string(), "all".to_string()));
    Dataset::open(
        dir,
        Open {
            study,
            info: WriterInfo::new(command, "", "", Shard::ALL),
            resume: true,
            meta,
            wanted: &Default::default(),
        },
    )
}

/// `sweep compact`.
pub fn compact(p: &Path, max_rows: usize, stop: &AtomicBool) -> Result<CompactReport, SweepError> {
    let (_, dir) = dataset_dirs(p);
    let study = Study::require(&dir)?;
    let opened = open_existing(&dir, WriterCommand::Compact, &study)?;
    let _held = opened.ds.lock.exclusive()?;
    let mut r = compact::compact(&dir, &study, &opened.ds.namer, &opened.ds.meta, max_rows, stop)?;
    r.recovery = opened.recovery;
    Ok(r)
}

/// `sweep merge`: the datasets `sources` into `into`.
pub fn merge(
    into: &Path,
    sources: &[PathBuf],
    max_rows: usize,
    stop: &AtomicBool,
) -> Result<CompactReport, SweepError> {
    let (out, dir) = dataset_dirs(into);
    // A source that is the destination, or holds it, or lies in it, would wait on its own lock
    // or copy into itself: refused at once, paths and links resolved.
    let (dst_real, mut seen) = (resolved(&dir), Vec::new());
    for s in sources {
        let src_real = resolved(&dataset_dirs(s).1);
        let (a, b) = (&src_real, &dst_real);
        if a == b || a.starts_with(b) || b.starts_with(a) {
            return Err(SweepError::Usage(format!(
                "cannot merge {} into {}: the source {} the destination ({} and {}, links resolved)",
                s.display(),
                into.display(),
                if a == b { "is" } else { "overlaps" },
                a.display(),
                b.display()
            )));
        }
        if seen.contains(&src_real) {
            return Err(SweepError::Usage(format!("the source {} is given twice", s.display())));
        }
        seen.push(src_real);
    }
    let mut study = Study::load(&dir)?;
    let mut srcs = Vec::new();
    for s in sources {
        let (src_out, src) = dataset_dirs(s);
        let st = Study::require(&src)?;
        let dead = crate::dataset::recover::dead_journals(&src, "")?;
        if !dead.is_empty() {
            return Err(SweepError::dataset(
                &src,
                format!("holds {} journal(s) of an interrupted writer: finish it with --resume first", dead.len()),
            ));
        }
        for tag in crate::dataset::lock::writer_tags(&src)? {
            if let crate::dataset::lock::Liveness::Alive(w) = crate::dataset::lock::probe(&src, &tag)? {
                return Err(SweepError::dataset(
                    &src,
                    format!(
                        "is still being written by `sweep {}` (pid {} on {}): merge it when that has finished",
                        w.command, w.pid, w.host
                    ),
                ));
            }
        }
        // Every part and run id must be readable before anything is written.
        for p in crate::dataset::parts(&src)? {
            crate::parquet_io::read_ids(&src.join(p), &st.fingerprint())?;
        }
        match &mut study {
            Some(s) => {
                let diffs = s.differences_from(&st, "the source");
                if !diffs.is_empty() {
                    return Err(crate::dataset::study::refusal(&src, &diffs));
                }
                s.extend(&st);
            }
            None => study = Some(st.clone()),
        }
        srcs.push((src_out, src, st));
    }
    let study = study.ok_or_else(|| SweepError::Usage("sweep merge needs at least one source".into()))?;
    let created = !dir.exists();
    let merged = (|| {
        let opened = open_existing(&dir, WriterCommand::Merge, &study)?;
        let _held = opened.ds.lock.exclusive()?;
        let src_dirs: Vec<(PathBuf, Study)> = srcs.iter().map(|s| (s.1.clone(), s.2.clone())).collect();
        let r = compact::merge(&dir, &src_dirs, &opened.ds.namer, &opened.ds.meta, max_rows, stop)?;
        Ok::<_, SweepError>((r, opened.recovery))
    })();
    let r = match merged {
        Ok((mut r, recovery)) => {
            r.recovery = recovery;
            r
        }
        Err(e) => {
            // A dataset this merge created and could not complete is removed again.
            if created {
                let _ = std::fs::remove_dir_all(&dir);
                let _ = std::fs::remove_dir_all(crate::dataset::names::state_dir(&dir));
            }
            return Err(e);
        }
    };
    // Boundary table parts travel too; the table is assembled once all are there.
    let lock = crate::dataset::lock::DatasetLock::open(&dir)?;
    let _held = lock.exclusive()?;
    let bdir = out.join("boundary");
    for (src_out, _, _) in &srcs {
        for name in crate::dataset::list(&src_out.join("boundary"))?.into_iter().filter(|n| n.ends_with(".parquet")) {
            let dst = bdir.join(&name);
            if !dst.exists() {
                std::fs::create_dir_all(&bdir).map_err(SweepError::io(&bdir))?;
                let tmp = bdir.join(crate::parquet_io::temp_name(&name));
                std::fs::copy(src_out.join("boundary").join(&name), &tmp).map_err(SweepError::io(&tmp))?;
                std::fs::rename(&tmp, &dst).map_err(SweepError::io(&dst))?;
            }
        }
    }
    for plan in study.plans.iter().filter(|p| p.command == WriterCommand::Boundary) {
        let spec = Spec::from_value(plan.spec.clone())?;
        crate::boundary::assemble_for(&out, &spec, plan.shards)?;
    }
    Ok(r)
}

/// The report of a boundary search.
pub fn boundary_text(r: &crate::boundary::BoundaryReport) -> String {
    let shard = if r.shard.is_split() && r.outer_points == 0 {
        format!(
            " (shard {}: none of the {} outer points; the search has {} block(s) of lines for {} shards: lower boundary.scan_every to share it among more)",
            r.shard, r.outer_total, r.blocks, r.shard.count
        )
    } else if r.shard.is_split() {
        format!(" (shard {}: {} of {} outer points)", r.shard, r.outer_points, r.outer_total)
    } else {
        String::new()
    };
    let mut s = format!(
        "{}: {} transition(s) over {} outer point(s){shard}, {} unresolved; {} runs used ({} reused from {}); a dense grid at the same resolution needs {} runs ({:.1}x more)",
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
    s += &recovery_text(&r.recovery);
    if !r.interrupted {
        if r.assembled {
            s += &format!("\nboundary table written: {}", r.boundary_file.display());
        } else {
            // At most ten named: with thousands of shards the list would be the whole output.
            const NAMED: usize = 10;
            let mut w: Vec<String> =
                r.waiting_for.iter().take(NAMED).map(|k| format!("{k}/{}", r.shard.count)).collect();
            if r.waiting_for.len() > NAMED {
                w.push(format!("and {} more", r.waiting_for.len() - NAMED));
            }
            s += &format!(
                "\nthis shard's table part is written; {} is assembled when shard(s) {} finish",
                r.boundary_file.display(),
                w.join(", ")
            );
        }
    }
    s + interrupted_hint(r.interrupted)
}

/// The one-paragraph report of a sweep.
pub fn report_text(r: &RunReport) -> String {
    let mut s = format!(
        "{}: {} runs in this shard; {} already stored, {} run now ({} jumped, {} failed); {} part file(s) written",
        r.dataset.display(),
        r.planned,
        r.already_done,
        r.ran,
        r.jumped,
        r.failed,
        r.parts
    );
    if r.rounds > 0 {
        s += &format!("; in {} round(s) of sampling", r.rounds);
    }
    if r.stored_elsewhere + r.duplicates_dropped > 0 {
        s += &format!(
            "; other writers stored {} of them meanwhile ({} not started, {} computed twice and dropped)",
            r.stored_elsewhere + r.duplicates_dropped,
            r.stored_elsewhere,
            r.duplicates_dropped
        );
    }
    s += &recovery_text(&r.recovery);
    s + interrupted_hint(r.interrupted)
}

/// What a recovery did, if anything, as lines of a report.
pub fn recovery_text(r: &Recovery) -> String {
    let mut s = String::new();
    if r.journals > 0 {
        s += &format!(
            "\nrecovered {} run(s) from {} journal(s) of {} interrupted writer(s) ({} were stored already)",
            r.rows, r.journals, r.writers, r.duplicates
        );
    }
    for note in &r.skipped {
        s += &format!("\nwarning: {note}");
    }
    if r.temps_removed > 0 {
        s += &format!("\nremoved {} temporary file(s) left by interrupted writers", r.temps_removed);
    }
    if r.compactions_completed > 0 {
        s += &format!("\ncompleted {} compaction(s) of an interrupted `sweep compact`", r.compactions_completed);
    }
    s
}

/// The report of `sweep compact` or `sweep merge`.
pub fn compact_text(what: &str, r: &CompactReport) -> String {
    let s = format!(
        "{what}: {} part file(s) with {} rows → {} part file(s) with {} rows ({} duplicate rows dropped)",
        r.parts_before, r.rows_before, r.parts_after, r.rows_after, r.duplicates
    );
    let swap = match r.swap {
        Some(d) => format!(
            "\nthe new parts replaced the old in {:.0} µs (readers listing the directory then could see runs twice)",
            d.as_secs_f64() * 1e6
        ),
        None => String::new(),
    };
    let stop = if r.interrupted {
        if what_changes_nothing(r) {
            "\ninterrupted: nothing was changed; run the same command again"
        } else {
            "\ninterrupted: the part files written so far are complete and kept; run the same command again to finish"
        }
    } else {
        ""
    };
    s + &swap + &recovery_text(&r.recovery) + stop
}

/// Whether an interrupted compaction or merge left the dataset as it was.
fn what_changes_nothing(r: &CompactReport) -> bool {
    r.parts_after == 0 || r.rows_after == 0
}

/// The line that tells an interrupted user how to finish.
fn interrupted_hint(interrupted: bool) -> &'static str {
    if interrupted {
        "\ninterrupted: the runs so far are stored; run the same command with --resume to finish"
    } else {
        ""
    }
}
