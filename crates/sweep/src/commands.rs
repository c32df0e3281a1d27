//! The bodies of the subcommands; `main.rs` only parses arguments and maps errors to exit codes.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use wiper_core::{AfterJump, Params, SolverOptions};

use crate::columns::{RunRow, to_json};
use crate::dataset::compact::{self, CompactReport};
use crate::dataset::lock::{WriterCommand, WriterInfo};
use crate::dataset::status::{self, DatasetStatus};
use crate::dataset::study::Study;
use crate::dataset::{Dataset, Open};
use crate::error::SweepError;
use crate::execute::{RunReport, run_sweep};
use crate::plan::Plan;
use crate::runner::{RunArgs, execute};
use crate::shard::Shard;
use crate::spec::Spec;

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

/// `base` with the solver options `NAME=VALUE` set ([`wiper_core::OPTIONS`]), each checked.
pub fn solver_options(base: SolverOptions, sets: &[String]) -> Result<SolverOptions, SweepError> {
    let mut o = base;
    for s in sets {
        let names: Vec<&str> = wiper_core::OPTIONS.iter().map(|o| o.name).collect();
        let usage = |why: String| SweepError::Usage(format!("--solver {s}: {why}"));
        let (name, value) = s.split_once('=').ok_or_else(|| usage("expected NAME=VALUE".into()))?;
        let info = wiper_core::option_info(name.trim())
            .ok_or_else(|| usage(format!("no solver option `{name}` (one of {})", names.join(", "))))?;
        let v = info.parse(value).map_err(|why| usage(format!("{why}, got {value:?}")))?;
        info.set(&mut o, v).expect("a value of the option's kind");
    }
    o.validate()?;
    Ok(o)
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
    // Timed on up to 3 runs spread over the plan.
    let n = plan.len;
    let samples: std::collections::BTreeSet<usize> = [0, n / 2, n.saturating_sub(1)].into_iter().collect();
    let t0 = Instant::now();
    for &i in &samples {
        execute(&plan.run(i), &plan.spec.solver);
    }
    let estimate = crate::report::Estimate {
        per_run: t0.elapsed().as_secs_f64() / samples.len() as f64,
        threads: jobs.unwrap_or_else(rayon::current_num_threads),
        samples: samples.len(),
    };
    Ok(crate::report::plan(&plan, &estimate))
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
    let meta = crate::dataset::meta::of_study(study, command);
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
    refuse_overlaps(into, &dir, sources)?;
    let (study, srcs) = merged_study(&dir, sources)?;
    let created = !dir.exists();
    let merged = (|| {
        let opened = open_existing(&dir, WriterCommand::Merge, &study)?;
        let _held = opened.ds.lock.exclusive()?;
        let src_dirs: Vec<compact::MergeSource<'_>> =
            srcs.iter().map(|s| compact::MergeSource { runs: &s.runs, study: &s.study }).collect();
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
    let src_outs: Vec<&Path> = srcs.iter().map(|s| s.out.as_path()).collect();
    crate::boundary::merge_tables(&out, &src_outs, &study)?;
    Ok(r)
}

/// A source that is the destination `dir`, or holds it, or lies in it, would wait on its own
/// lock or copy into itself: refused at once, paths and links resolved; so is a source given twice.
fn refuse_overlaps(into: &Path, dir: &Path, sources: &[PathBuf]) -> Result<(), SweepError> {
    let (dst_real, mut seen) = (resolved(dir), Vec::new());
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
    Ok(())
}

/// One source of a merge.
struct Source {
    /// Its output directory (holding `boundary/`).
    out: PathBuf,
    /// Its runs dataset.
    runs: PathBuf,
    study: Study,
}

/// The study of the merged dataset (the destination's, if any, extended by every source's) and
/// the sources, each checked before anything is written: finished (no journals to recover, no
/// live writer), every part and run id readable, and of the same study.
fn merged_study(dir: &Path, sources: &[PathBuf]) -> Result<(Study, Vec<Source>), SweepError> {
    let mut study = Study::load(dir)?;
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
        srcs.push(Source { out: src_out, runs: src, study: st });
    }
    let study = study.ok_or_else(|| SweepError::Usage("sweep merge needs at least one source".into()))?;
    Ok((study, srcs))
}
