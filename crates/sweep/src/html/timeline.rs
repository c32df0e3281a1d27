//! The report's timing section, from the parts' timings ([`crate::dataset::timing`]): runs
//! stored against the wall clock, and each run's wall time against when it finished.

use std::fmt::Write;

use super::svg::{Axis, Chart, esc, num};
use crate::dataset::timing::Timing;

/// The section: two figures and their numbers, or why there are none.
pub fn section(timings: &[Timing], stored: usize) -> String {
    let mut runs: Vec<(f64, f64)> =
        timings.iter().flat_map(|t| t.finished.iter().copied().zip(t.seconds.iter().copied())).collect();
    if runs.is_empty() {
        return if stored == 0 {
            "<p>No run is stored yet: no timings.</p>".into()
        } else {
            "<p>The parts hold no timings (runs recovered from journals, or written before wiper-jump recorded them).</p>".into()
        };
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let t0 = runs[0].0 - runs[0].1;
    let span = (runs[runs.len() - 1].0 - t0).max(1e-9);
    let writers: std::collections::BTreeSet<&str> = timings.iter().map(|t| t.writer.as_str()).collect();
    let busy: f64 = runs.iter().map(|r| r.1).sum();
    let mut sorted: Vec<f64> = runs.iter().map(|r| r.1).collect();
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
    let mut h = String::new();
    let _ = write!(
        h,
        "<p>{} of the {stored} stored runs have timings, from {} writer process(es): {:.1} s from the first run's start to the last run's end, {:.2} runs/s on average; wall time per run: median {} s, 90 % {} s, largest {} s; {:.1} thread-seconds in all.</p>",
        runs.len(),
        writers.len(),
        span,
        runs.len() as f64 / span,
        num(q(0.5)),
        num(q(0.9)),
        num(sorted[sorted.len() - 1]),
        busy
    );
    // Runs stored against time.
    let cum: Vec<(f64, f64)> =
        std::iter::once((0.0, 0.0)).chain(runs.iter().enumerate().map(|(i, r)| (r.0 - t0, (i + 1) as f64))).collect();
    let mut c = Chart::new(Axis::over([0.0, span], 0.0), Axis::over([0.0, runs.len() as f64], 0.0), "runs done");
    c.line(&cum, "#1f77b4", 2.0);
    let _ = write!(
        h,
        "<figure id=\"fig-rate\">{}<figcaption>Runs finished against the wall clock, from the first run's start; the slope is the rate (runs/s). Gaps are pauses between writers or resumes.</figcaption></figure>",
        c.finish("time since the first run started [s]", "runs finished")
    );
    // Wall time per run, at most 4000 points.
    let every = runs.len().div_ceil(4000);
    let pts: Vec<(f64, f64)> = runs.iter().step_by(every).map(|r| (r.0 - t0, r.1)).collect();
    let mut c = Chart::new(
        Axis::over([0.0, span], 0.02),
        Axis::over(pts.iter().map(|p| p.1).chain([0.0]), 0.04),
        "wall time per run",
    );
    c.points(&pts, "#ff7f0e", 1.8);
    let _ = write!(
        h,
        "<figure id=\"fig-wall\">{}<figcaption>{}</figcaption></figure>",
        c.finish("finished at, since the first run started [s]", "wall time of the run [s]"),
        esc(&format!(
            "The wall time of each run against when it finished{}.",
            if every > 1 { format!(" (every {every}th run)") } else { String::new() }
        ))
    );
    h
}
