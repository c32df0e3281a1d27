//! `wiperjump._wiperjump`: the engine's commands for the `wiperjump` Python package
//! (`python/wiperjump/__init__.py` wraps them), through `sweep::commands`, as the CLI runs them.
//!
//! Each takes and returns plain values or JSON text, runs with the GIL released, and stops
//! cleanly on Ctrl-C: the command runs in a thread whose stop flag is raised when Python sees a
//! signal.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyCapsule;
use sweep::SweepError;
use sweep::commands::{self, Output, Request, Simulate};
use wiper_core::{AfterJump, ContactLaw, MethodName};

pyo3::create_exception!(
    _wiperjump,
    WiperJumpError,
    PyOSError,
    "A dataset or file the engine cannot read or write (its message names the path)."
);

/// Bad input (a spec, a parameter, an option) is a ValueError, with the CLI's message; the rest
/// (files, datasets, locks) a WiperJumpError; an interruption a KeyboardInterrupt.
fn to_py(e: SweepError) -> PyErr {
    if e.bad_input() {
        PyValueError::new_err(e.to_string())
    } else if e.interrupted() {
        PyKeyboardInterrupt::new_err(e.to_string())
    } else {
        WiperJumpError::new_err(e.to_string())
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
    commands::params(Output::Json)
}

/// One run, as `sweep simulate` runs it: its summary as JSON text (the CLI's output); with
/// `memory`, also its trace as an Arrow C stream (a PyCapsule named `arrow_array_stream`, the
/// Arrow PyCapsule interface) whose record batches pyarrow takes over without a copy; else its
/// trace is written to `trace` if given. `solver`: `NAME=VALUE` texts, as the CLI's `--solver`;
/// `contact`: a law's name, as the CLI's `--contact`.
#[pyfunction]
#[pyo3(signature = (sets, profile=None, t_end=None, cycles=None, after_jump="stop", method=None, rtol=None, atol=None, trace=None, dt=1e-3, solver=Vec::new(), memory=false, contact="rigid"))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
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
    memory: bool,
    contact: &str,
) -> PyResult<(String, Option<Bound<'py, PyCapsule>>)> {
    use arrow_array::ffi_stream::FFI_ArrowArrayStream;
    let after_jump = AfterJump::parse(after_jump).ok_or_else(|| {
        PyValueError::new_err(format!("after_jump must be \"stop\" or \"continue\", got {after_jump:?}"))
    })?;
    let d = Simulate::default();
    let method = match method {
        None => d.method,
        Some(m) => MethodName::parse(&m).ok_or_else(|| {
            let names: Vec<&str> = MethodName::ALL.iter().map(|m| m.as_str()).collect();
            PyValueError::new_err(format!("method must be one of {}, got {m:?}", names.join(", ")))
        })?,
    };
    let contact = ContactLaw::parse(contact).ok_or_else(|| {
        PyValueError::new_err(format!("contact must be one of {}, got {contact:?}", sweep::spec::law_names()))
    })?;
    let (rtol, atol) = (rtol.unwrap_or(d.rtol), atol.unwrap_or(d.atol));
    let a = Simulate { set: sets, profile, t_end, cycles, after_jump, contact, trace, dt, rtol, atol, method, solver };
    if !memory {
        return Ok((interruptible(py, false, move |_| commands::simulate(&a))?, None));
    }
    let (json, (schema, batches)) = interruptible(py, false, move |_| commands::simulate_traced(&a))?;
    let reader = arrow_array::RecordBatchIterator::new(batches.into_iter().map(Ok), schema);
    let stream = FFI_ArrowArrayStream::new(Box::new(reader));
    // The capsule points at the stream; pyarrow moves it out (its release then null), and the
    // capsule releases a stream never taken.
    let capsule = PyCapsule::new_with_value(py, stream, c"arrow_array_stream")?;
    Ok((json, Some(capsule)))
}

/// `sweep run SPEC` or `sweep boundary SPEC` (`command`): returns the CLI's report. `resume`
/// `None` resumes where the output dataset exists already (a notebook cell run again returns
/// the runs the first run stored, computing only what is missing); the CLI's flags in messages
/// are named as the Python keywords.
#[pyfunction]
#[pyo3(signature = (command, spec, out=None, jobs=None, shard=None, resume=None, force=false))]
#[allow(clippy::too_many_arguments)]
fn write(
    py: Python<'_>,
    command: &str,
    spec: PathBuf,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    shard: Option<String>,
    resume: Option<bool>,
    force: bool,
) -> PyResult<String> {
    let write = match command {
        "run" => commands::run,
        "boundary" => commands::boundary,
        _ => return Err(PyValueError::new_err(format!("command must be \"run\" or \"boundary\", got {command:?}"))),
    };
    let resume = match resume {
        Some(r) => r,
        None => {
            let parsed = sweep::spec::Spec::load(&spec).map_err(to_py)?;
            let out = out.clone().unwrap_or_else(|| commands::default_out(&parsed));
            let runs = sweep::dataset::names::runs_dir(&out);
            sweep::dataset::names::state_dir(&runs).join(sweep::dataset::names::STUDY).exists()
        }
    };
    let req = Request { out, jobs, resume, shard, quiet: true, force };
    interruptible(py, true, move |stop| write(&spec, &req, stop).map(|told| told.text)).map_err(python_words)
}

/// An error whose message names the CLI's flags, with the Python keywords instead.
fn python_words(e: PyErr) -> PyErr {
    Python::attach(|py| {
        let text = e.value(py).to_string();
        let said = [("--resume", "resume=True"), ("--force", "force=True"), ("--jobs", "jobs="), ("--shard", "shard=")]
            .iter()
            .fold(text.clone(), |t, (flag, word)| t.replace(flag, word));
        if said == text {
            return e;
        }
        let ty = e.get_type(py);
        if ty.is(py.get_type::<PyValueError>()) {
            PyValueError::new_err(said)
        } else if ty.is(py.get_type::<PyKeyboardInterrupt>()) {
            PyKeyboardInterrupt::new_err(said)
        } else {
            WiperJumpError::new_err(said)
        }
    })
}

/// `sweep status DIR --json`: the status as JSON text, and the CLI's exit code.
#[pyfunction]
fn status_json(py: Python<'_>, dir: PathBuf) -> PyResult<(String, u8)> {
    interruptible(py, false, move |_| commands::status(&dir, Output::Json).map(|told| (told.text, told.status)))
}

/// `sweep summary DIR --json` (also writing its tables beside `runs/`).
#[pyfunction]
#[pyo3(signature = (dir, outputs=Vec::new()))]
fn summary_json(py: Python<'_>, dir: PathBuf, outputs: Vec<String>) -> PyResult<String> {
    interruptible(py, false, move |_| commands::summary(&dir, &outputs, Output::Json).map(|t| t.text))
}

/// `sweep report DIR [-o FILE]`: the page's path and the exit status.
#[pyfunction]
#[pyo3(signature = (dir, to=None))]
fn report(py: Python<'_>, dir: PathBuf, to: Option<PathBuf>) -> PyResult<(String, u8)> {
    interruptible(py, false, move |_| commands::report(&dir, to.as_deref()).map(|t| (t.text, t.status)))
}

/// The runs dataset named by `out` (the output directory or its `runs/`): its runs directory,
/// the study fingerprint that every part carries (`wiper_jump.study` in its metadata), and the
/// study as JSON.
#[pyfunction]
fn study(out: PathBuf) -> PyResult<(PathBuf, String, String)> {
    let (_, dir) = sweep::dataset::names::dataset_dirs(&out);
    let s = sweep::dataset::study::Study::require(&dir).map_err(to_py)?;
    let json = serde_json::to_string(&s).map_err(|e| WiperJumpError::new_err(e.to_string()))?;
    Ok((dir, s.fingerprint(), json))
}

/// Verifies every part of the runs dataset named by `out` as `sweep status` does (its seal, row
/// checksum, run ids and study), or those of its parts named `names`: each part that fails,
/// with why, and whether a part vanished while it was read (a compaction replaced it: read again).
#[pyfunction]
#[pyo3(signature = (out, names=None))]
fn unverified_parts(out: PathBuf, names: Option<Vec<String>>) -> PyResult<(Vec<String>, bool)> {
    let (_, dir) = sweep::dataset::names::dataset_dirs(&out);
    let s = sweep::dataset::study::Study::require(&dir).map_err(to_py)?;
    let (mut bad, mut vanished) = (Vec::new(), false);
    let names = match names {
        Some(n) => n,
        None => sweep::dataset::parts(&dir).map_err(to_py)?,
    };
    for p in names {
        match sweep::dataset::verify::verified_rows(&dir.join(&p), &s) {
            Ok(_) => {}
            Err(sweep::error::SweepError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
                vanished = true
            }
            Err(e) => bad.push(e.to_string()),
        }
    }
    Ok((bad, vanished))
}

/// The columns of a runs dataset: (name, kind, unit, description) with kind one of f64, i64,
/// bool, str, cat.
#[pyfunction]
fn runs_columns() -> Vec<(String, String, String, String)> {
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
            (c.name.to_string(), k.to_string(), c.unit.to_string(), c.doc.trim().to_string())
        })
        .collect()
}

#[pymodule]
fn _wiperjump(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("WiperJumpError", m.py().get_type::<WiperJumpError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("RESULTS_VERSION", wiper_core::RESULTS_VERSION)?;
    m.add_function(wrap_pyfunction!(params_json, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(write, m)?)?;
    m.add_function(wrap_pyfunction!(status_json, m)?)?;
    m.add_function(wrap_pyfunction!(summary_json, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(runs_columns, m)?)?;
    m.add_function(wrap_pyfunction!(unverified_parts, m)?)?;
    Ok(())
}
