//! `wiperjump._wiperjump`: the engine's commands for the `wiperjump` Python package
//! (`python/wiperjump/__init__.py` wraps them). Each takes and returns plain values or JSON
//! text, runs with the GIL released, and stops cleanly on Ctrl-C: the command runs in a thread
//! whose stop flag is raised when Python sees a signal.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyCapsule;
use sweep::SweepError;
use sweep::commands::{self, Request, SimulateArgs};
use wiper_core::{AfterJump, MethodName, PARAMS, SolverOptions};

pyo3::create_exception!(
    _wiperjump,
    WiperJumpError,
    PyOSError,
    "A dataset or file the engine cannot read or write (its message names the path)."
);

/// Bad input (a spec, a parameter, an option) is a ValueError, with the CLI's message; the rest
/// (files, datasets, locks) a WiperJumpError; an interruption a KeyboardInterrupt.
fn to_py(e: SweepError) -> PyErr {
    match e {
        SweepError::Param(_) | SweepError::Spec { .. } | SweepError::Usage(_) => PyValueError::new_err(e.to_string()),
        SweepError::Interrupted | SweepError::LockWaitInterrupted { .. } => PyKeyboardInterrupt::new_err(e.to_string()),
        e => WiperJumpError::new_err(e.to_string()),
    }
}

/// Runs `f` in a thread with the GIL released, looking at Python's signals every 50 ms. A
/// command that can stop (`stoppable`: a sweep) gets its stop flag raised at the first Ctrl-C,
/// finishes and stores its runs in flight (as the CLI does on SIGINT), and KeyboardInterrupt is
/// raised; a second Ctrl-C stops waiting for it. A command that cannot (one run, a status) is
/// left to finish in the background and KeyboardInterrupt is raised at once.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    stoppable: bool,
    f: impl FnOnce(Arc<AtomicBool>) -> Result<T, SweepError> + Send + 'static,
) -> PyResult<T> {
    let stop = Arc::new(AtomicBool::new(false));
    let handle = {
        let stop = stop.clone();
        std::thread::spawn(move || f(stop))
    };
    let mut interrupted = None;
    while !handle.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(50)));
        if let Err(e) = py.check_signals() {
            if !stoppable || interrupted.is_some() {
                return Err(e);
            }
            stop.store(true, Ordering::Relaxed);
            interrupted = Some(e);
        }
    }
    let out = py.detach(|| handle.join()).map_err(|p| {
        let why = p
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| p.downcast_ref::<&str>().copied())
            .unwrap_or("no message");
        WiperJumpError::new_err(format!("the engine panicked: {why}"))
    })?;
    match (out, interrupted) {
        (_, Some(e)) => Err(e),
        (r, None) => r.map_err(to_py),
    }
}

/// Every parameter as JSON: name, unit, default, range (min, max, inclusive ends), meaning.
#[pyfunction]
fn params_json() -> String {
    let v: Vec<serde_json::Value> = PARAMS
        .iter()
        .map(|p| {
            serde_json::json!({
                "name": p.name, "unit": p.unit, "default": p.default,
                "min": p.range.min, "max": p.range.max,
                "min_inclusive": p.range.min_inclusive, "max_inclusive": p.range.max_inclusive,
                "range": p.range.to_string(), "doc": p.doc.trim(),
            })
        })
        .collect();
    serde_json::Value::Array(v).to_string()
}

/// One run, as `sweep simulate` runs it; returns its summary as JSON text (the CLI's output),
/// and writes its trace to `trace` if given.
#[pyfunction]
#[pyo3(signature = (sets, profile=None, t_end=None, cycles=None, after_jump="stop", method=None, rtol=None, atol=None, trace=None, dt=1e-3, solver=Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn simulate_json(
    py: Python<'_>,
    sets: Vec<String>,
    profile: Option<String>,
    t_end: Option<f64>,
    cycles: Option<f64>,
    after_jump: &str,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    trace: Option<PathBuf>,
    dt: f64,
    solver: Vec<String>,
) -> PyResult<String> {
    let (after_jump, opts) = run_options(after_jump, method, rtol, atol, &solver)?;
    interruptible(py, false, move |_| {
        commands::simulate(SimulateArgs {
            sets: &sets,
            profile: profile.as_deref(),
            t_end,
            cycles,
            after_jump,
            trace: trace.as_deref(),
            dt,
            opts,
        })
    })
}

/// The span's mode and the solver options from Python's arguments (`solver`: `NAME=VALUE`
/// texts, as the CLI's `--solver`).
fn run_options(
    after_jump: &str,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    solver: &[String],
) -> PyResult<(AfterJump, SolverOptions)> {
    let after_jump = AfterJump::parse(after_jump).ok_or_else(|| {
        PyValueError::new_err(format!("after_jump must be \"stop\" or \"continue\", got {after_jump:?}"))
    })?;
    let mut opts = SolverOptions::default();
    if let Some(m) = method {
        let names: Vec<&str> = MethodName::ALL.iter().map(|m| m.as_str()).collect();
        opts.method = MethodName::parse(&m)
            .ok_or_else(|| PyValueError::new_err(format!("method must be one of {}, got {m:?}", names.join(", "))))?;
    }
    opts.rtol = rtol.unwrap_or(opts.rtol);
    opts.atol = atol.unwrap_or(opts.atol);
    let opts = commands::solver_options(opts, solver).map_err(to_py)?;
    Ok((after_jump, opts))
}

/// One run with its trace in memory: the summary as JSON, and the trace as an Arrow C stream
/// (a PyCapsule named `arrow_array_stream`, the Arrow PyCapsule interface) whose record
/// batches pyarrow takes over without a copy.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn trace_stream<'py>(
    py: Python<'py>,
    sets: Vec<String>,
    profile: Option<String>,
    t_end: Option<f64>,
    cycles: Option<f64>,
    after_jump: &str,
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    dt: f64,
    solver: Vec<String>,
) -> PyResult<(String, Bound<'py, PyCapsule>)> {
    use arrow_array::ffi_stream::FFI_ArrowArrayStream;
    let (after_jump, opts) = run_options(after_jump, method, rtol, atol, &solver)?;
    let (json, (schema, batches)) = interruptible(py, false, move |_| {
        commands::simulate_traced(SimulateArgs {
            sets: &sets,
            profile: profile.as_deref(),
            t_end,
            cycles,
            after_jump,
            trace: None,
            dt,
            opts,
        })
    })?;
    let reader = arrow_array::RecordBatchIterator::new(batches.into_iter().map(Ok), schema);
    let stream = FFI_ArrowArrayStream::new(Box::new(reader));
    // The capsule points at the stream; pyarrow moves it out (its release then null), and the
    // capsule releases a stream never taken.
    let capsule = PyCapsule::new_with_value(py, stream, c"arrow_array_stream")?;
    Ok((json, capsule))
}

fn request(out: Option<PathBuf>, jobs: Option<usize>, shard: Option<String>, resume: bool, force: bool) -> Request {
    Request { out, jobs, resume, shard, quiet: true, force }
}

/// `sweep run SPEC`: returns the CLI's report line.
#[pyfunction]
#[pyo3(signature = (spec, out=None, jobs=None, shard=None, resume=false, force=false))]
fn run(
    py: Python<'_>,
    spec: PathBuf,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    shard: Option<String>,
    resume: bool,
    force: bool,
) -> PyResult<String> {
    let req = request(out, jobs, shard, resume, force);
    interruptible(py, true, move |stop| commands::run(&spec, &req, stop).map(|r| sweep::report::run(&r)))
}

/// `sweep boundary SPEC`: returns the CLI's report.
#[pyfunction]
#[pyo3(signature = (spec, out=None, jobs=None, shard=None, resume=false, force=false))]
fn boundary(
    py: Python<'_>,
    spec: PathBuf,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    shard: Option<String>,
    resume: bool,
    force: bool,
) -> PyResult<String> {
    let req = request(out, jobs, shard, resume, force);
    interruptible(py, true, move |stop| commands::boundary(&spec, &req, stop).map(|r| sweep::report::boundary(&r)))
}

/// `sweep status DIR --json`: the status as JSON text, and the CLI's exit code.
#[pyfunction]
fn status_json(py: Python<'_>, dir: PathBuf) -> PyResult<(String, u8)> {
    interruptible(py, false, move |_| {
        commands::status(&dir).map(|s| (serde_json::to_string(&s).expect("plain values"), s.exit_code()))
    })
}

/// `sweep summary DIR --json` (also writing its tables beside `runs/`).
#[pyfunction]
#[pyo3(signature = (dir, outputs=Vec::new()))]
fn summary_json(py: Python<'_>, dir: PathBuf, outputs: Vec<String>) -> PyResult<String> {
    interruptible(py, false, move |_| {
        let (out, runs) = commands::dataset_dirs(&dir);
        let points = sweep::summary::summarise(&runs, &outputs)?;
        sweep::summary::write_tables(&out, &points)?;
        Ok(sweep::summary::to_json(&points).to_string())
    })
}

/// The runs dataset named by `out` (the output directory or its `runs/`): its runs directory,
/// the study fingerprint that every part carries (`wiper_jump.study` in its metadata), and the
/// study as JSON.
#[pyfunction]
fn study(out: PathBuf) -> PyResult<(PathBuf, String, String)> {
    let (_, dir) = sweep::commands::dataset_dirs(&out);
    let s = sweep::dataset::study::Study::require(&dir).map_err(to_py)?;
    let json = serde_json::to_string(&s).map_err(|e| WiperJumpError::new_err(e.to_string()))?;
    Ok((dir, s.fingerprint(), json))
}

/// The columns of a runs dataset: (name, kind) with kind one of f64, i64, bool, str, cat.
#[pyfunction]
fn runs_columns() -> Vec<(String, String)> {
    use sweep::columns::Kind;
    sweep::columns::columns()
        .iter()
        .map(|c| {
            let k = match c.kind {
                Kind::F64 => "f64",
                Kind::I64 => "i64",
                Kind::Bool => "bool",
                Kind::Str => "str",
                Kind::Cat => "cat",
            };
            (c.name.to_string(), k.to_string())
        })
        .collect()
}

#[pymodule]
fn _wiperjump(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("WiperJumpError", m.py().get_type::<WiperJumpError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("RESULTS_VERSION", wiper_core::RESULTS_VERSION)?;
    m.add_function(wrap_pyfunction!(params_json, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_json, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(boundary, m)?)?;
    m.add_function(wrap_pyfunction!(status_json, m)?)?;
    m.add_function(wrap_pyfunction!(summary_json, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(trace_stream, m)?)?;
    m.add_function(wrap_pyfunction!(runs_columns, m)?)?;
    Ok(())
}
