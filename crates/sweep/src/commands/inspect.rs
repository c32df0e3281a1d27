//! The commands that read: `sweep status` (a dataset against its study), `sweep summary` (also
//! writing its tables) and `sweep params`.

use std::path::Path;

use wiper_core::PARAMS;

use super::output::{Output, Told, pretty};
use crate::dataset::names::dataset_dirs;
use crate::dataset::status::{self, DatasetStatus};
use crate::error::SweepError;

/// The dataset named by `p` (see [`dataset_dirs`]) checked against its study, boundary tables
/// included: the body of `sweep status`.
pub fn dataset_status(p: &Path) -> Result<DatasetStatus, SweepError> {
    let (out, dir) = dataset_dirs(p);
    status::status(&dir, &|spec, n, version| crate::boundary::table_status(&out, spec, n, version))
}

/// `sweep status`: the status as text or JSON, and its exit status.
pub fn status(p: &Path, how: Output) -> Result<Told, SweepError> {
    let s = dataset_status(p)?;
    let text = match how {
        Output::Json => pretty(&s),
        Output::Text => crate::report::status(&s),
    };
    Ok(Told { text, status: s.exit_code() })
}

/// `sweep summary`: the sampled plans of the dataset named by `p` per grid point (`outputs`:
/// further columns whose Sobol indices to compute), as text or JSON; also writes its tables
/// beside `runs/`.
/// Exit status 1 (incomplete) where a grid point's runs are not all stored yet; the text then
/// ends by saying how many and that `sweep run ... --resume` completes them.
pub fn summary(p: &Path, outputs: &[String], how: Output) -> Result<Told, SweepError> {
    let (out, runs) = dataset_dirs(p);
    let points = crate::summary::summarise(&runs, outputs)?;
    crate::summary::write_tables(&out, &points)?;
    let missing: usize = points.iter().map(|p| p.missing).sum();
    let mut text = match how {
        Output::Json => pretty(&crate::summary::to_json(&points)),
        Output::Text => crate::report::summary(&points),
    };
    if missing > 0 && how == Output::Text {
        let at = points.iter().filter(|p| p.missing > 0).count();
        text.push_str(&format!(
            "\nincomplete: {missing} run(s) at {at} grid point(s) not stored yet; `sweep run SPEC --out {} --resume` completes them (and recovers the runs a killed writer journalled)\n",
            out.display()
        ));
    }
    Ok(Told { text, status: if missing > 0 { crate::exit::INCOMPLETE } else { crate::exit::SUCCESS } })
}

/// `sweep params`: every parameter with its unit, default and range; as JSON, each with name,
/// unit, default, range (min, max, inclusive ends, and as text) and meaning.
pub fn params(how: Output) -> String {
    match how {
        Output::Text => crate::report::params(),
        Output::Json => {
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
            pretty(&serde_json::Value::Array(v))
        }
    }
}

/// `sweep report`: writes one self-contained HTML page of the dataset named by `p` to `to`
/// (default `OUT/report.html`, written under a temporary name and renamed into place); tells
/// where, and exits 0 (1 if the dataset is not complete or not verified: the page says so).
pub fn report(p: &Path, to: Option<&Path>) -> Result<Told, SweepError> {
    let status = dataset_status(p)?;
    let status_text = crate::report::status(&status);
    let code = status.exit_code();
    let shown = crate::html::read(p, status)?;
    let sampled = shown.study.plans.iter().any(|p| p.spec.get("sample").is_some());
    let summary_text = if sampled {
        let (_, runs) = dataset_dirs(p);
        Some(crate::report::summary(&crate::summary::summarise(&runs, &[])?))
    } else {
        None
    };
    let page = crate::html::page(&shown, &status_text, summary_text.as_deref(), crate::dataset::timing::now());
    let dest = destination(to.map_or_else(|| shown.out.join("report.html"), Path::to_path_buf), p)?;
    let regular = std::fs::metadata(&dest).map_or(true, |m| m.is_file());
    if !regular {
        // A device or a pipe (`-o /dev/stdout`): written to as it is.
        std::fs::write(&dest, page.as_bytes()).map_err(SweepError::io(&dest))?;
    } else {
        let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "report.html".into());
        let tmp = dest.with_file_name(crate::parquet_io::temp_name(&name));
        crate::signals::track_temp(&tmp);
        let written = std::fs::write(&tmp, page.as_bytes()).and_then(|()| std::fs::rename(&tmp, &dest));
        if written.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        crate::signals::untrack_temp(&tmp);
        written.map_err(SweepError::io(&dest))?;
    }
    // A dataset not complete or not verified still gets its page (exit 1; 2 is an error).
    let code = if code == 0 { 0 } else { crate::exit::INCOMPLETE };
    let what = if code == 0 { "" } else { " (the dataset is not complete or not verified: the page says so)" };
    Ok(Told { text: format!("report written: {}{what}", dest.display()), status: code })
}

/// Where `sweep report` writes: through a symbolic link to its target, never inside the
/// dataset's `runs/` or `runs.state/` (a file there would not be a part: the dataset would fail
/// to verify); `-` is refused, naming `/dev/stdout`.
fn destination(dest: std::path::PathBuf, p: &Path) -> Result<std::path::PathBuf, SweepError> {
    if dest.as_os_str() == "-" {
        return Err(SweepError::Usage("-o -: give a file, or /dev/stdout for the standard output".into()));
    }
    let dest = match std::fs::symlink_metadata(&dest) {
        // A link to a device or a pipe (`/dev/stdout`): written to through the link.
        Ok(m) if m.file_type().is_symlink() && std::fs::metadata(&dest).is_ok_and(|t| !t.is_file()) => dest,
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(&dest).map_err(|e| {
            SweepError::Usage(format!("-o {}: a symbolic link whose target cannot be reached ({e})", dest.display()))
        })?,
        _ => dest,
    };
    let (_, runs) = dataset_dirs(p);
    let parent = dest.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if let Ok(at) = std::fs::canonicalize(parent) {
        for inside in [runs.clone(), crate::dataset::names::state_dir(&runs)] {
            if std::fs::canonicalize(&inside).is_ok_and(|d| at.starts_with(d)) {
                return Err(SweepError::Usage(format!(
                    "-o {}: inside the dataset's {} (a file there is not a part, and the dataset would fail to verify); write the page beside runs/",
                    dest.display(),
                    inside.display()
                )));
            }
        }
    }
    Ok(dest)
}
