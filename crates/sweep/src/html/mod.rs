//! `sweep report`: one self-contained HTML page of a study (as Nextflow's `-with-report` or
//! Snakemake's `--report` give one): its status and plans, the specs, the map of outcomes with
//! the boundary, the summary of sampled designs, the failures by kind, and the runs per second
//! and wall time per run over the sweep. Inline CSS and SVG only: no script, no external file.

mod data;
mod svg;
mod timeline;

use std::collections::BTreeMap;
use std::fmt::Write;

pub use data::{Shown, read};
use svg::{Axis, Chart, esc, num, ramp};
use wiper_core::{PARAMS, Status};

const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:980px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}\
th{background:#f0f0f0}pre{background:#f6f6f6;padding:.6em;overflow-x:auto;font-size:12px}\
figure{margin:1em 0}figcaption{font-size:13px;color:#444;max-width:640px}.key span{display:inline-block;width:1em;height:1em;vertical-align:middle;margin:0 .3em 0 1em}";

/// The colours of the map: a run without a jump, a failed run; jumps are coloured by t_jump.
const NO_JUMP: &str = "#c8c8c8";
const FAILED: &str = "#d62728";

/// The page of `s`; `status_text` and `summary_text` are the reports of `sweep status` and
/// `sweep summary` (none without sampled plans); `now` the Unix time it is made at.
pub fn page(s: &Shown, status_text: &str, summary_text: Option<&str>, now: f64) -> String {
    let mut names: Vec<&str> = s.study.plans.iter().map(|p| p.name.as_str()).collect();
    names.dedup();
    let mut h = String::new();
    let title = format!("wiper-jump study report: {}", names.join(", "));
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body><h1>{}</h1>",
        esc(&title),
        esc(&title)
    );
    let complete = s.status.exit_code() == 0;
    let _ = write!(
        h,
        "<p>Dataset <code>{}</code>: {} runs stored of {} expected, {} failed, {}. Made {} by wiper-jump {} (commit {}).</p>",
        esc(&s.out.display().to_string()),
        s.status.total.stored,
        s.status.total.expected,
        s.status.total.failed,
        if complete {
            "complete and verified"
        } else {
            "<strong>not complete, or not verified</strong> (see the status)"
        },
        utc(now),
        env!("CARGO_PKG_VERSION"),
        env!("WIPER_GIT_COMMIT"),
    );
    h += "<h2 id=\"status\">Status</h2>";
    let _ = write!(h, "<pre>{}</pre>", esc(status_text));
    h += "<h2 id=\"plans\">Plans and specs</h2><table><tr><th>command</th><th>spec</th><th>shards</th></tr>";
    for p in &s.study.plans {
        let _ = write!(h, "<tr><td>{}</td><td>{}</td><td>{}</td></tr>", p.command, esc(&p.name), p.shards);
    }
    h += "</table>";
    for p in &s.study.plans {
        let spec = serde_json::to_string_pretty(&p.spec).unwrap_or_default();
        let _ = write!(
            h,
            "<details><summary>spec of {} ({})</summary><pre>{}</pre></details>",
            esc(&p.name),
            p.command,
            esc(&spec)
        );
    }
    h += "<h2 id=\"map\">Map</h2>";
    h += &map(s);
    if let Some(t) = summary_text {
        let _ = write!(h, "<h2 id=\"summary\">Summary of the sampled plans</h2><pre>{}</pre>", esc(t));
    }
    h += "<h2 id=\"failures\">Failures by kind</h2>";
    h += &failures(s);
    h += "<h2 id=\"timing\">Runs per second and wall time per run</h2>";
    h += &timeline::section(&s.timings, s.rows.len());
    h += "</body></html>\n";
    h
}

/// The parameters that vary over the runs, the plans' axes first (in their spec's order).
fn varying(s: &Shown) -> Vec<&'static str> {
    let mut order: Vec<&'static str> = Vec::new();
    for p in &s.study.plans {
        if let Some(axes) = p.spec.get("axes").and_then(|a| a.as_object()) {
            order.extend(axes.keys().filter_map(|k| wiper_core::param_info(k).map(|i| i.name)));
        }
        if let Some(b) = p.spec.get("boundary").and_then(|b| b.get("axis")).and_then(|a| a.as_str()) {
            order.retain(|n| *n != b);
            order.insert(0, wiper_core::param_info(b).map_or("", |i| i.name));
        }
    }
    order.extend(PARAMS.iter().map(|p| p.name));
    let mut seen = std::collections::HashSet::new();
    order
        .into_iter()
        .filter(|n| seen.insert(*n))
        .filter(|n| {
            let v = |r: &crate::columns::RunRow| r.params.get(n).unwrap_or(f64::NAN);
            s.rows.first().is_some_and(|r0| s.rows.iter().any(|r| v(r).to_bits() != v(r0).to_bits()))
        })
        .collect()
}

/// A cell's colour and tooltip.
fn look(r: &crate::columns::RunRow) -> (String, String) {
    let su = &r.summary;
    match su.status {
        Status::Failed => (FAILED.into(), format!("failed: {}", su.error_kind.map(|k| k.as_str()).unwrap_or("?"))),
        _ => match su.t_jump {
            Some(t) => (ramp(t / su.t_end.max(f64::MIN_POSITIVE)), format!("jumped at t = {} s", num(t))),
            None => (NO_JUMP.into(), "no jump".into()),
        },
    }
}

/// The map of outcomes over the first two varying parameters (one row if only one varies),
/// with the boundary table's critical points.
fn map(s: &Shown) -> String {
    let vary = varying(s);
    let Some(&xn) = vary.first() else {
        return "<p>No parameter varies over the stored runs: no map.</p>".into();
    };
    let yn = vary.get(1).copied();
    let get = |r: &crate::columns::RunRow, n: &str| r.params.get(n).unwrap_or(f64::NAN);
    let sampled = s.study.plans.iter().any(|p| p.spec.get("sample").is_some());
    // Runs of the plans' grids (a search's runs count from 2^40), the other axes held at the
    // first run's values.
    let held: Vec<&str> = vary.iter().skip(2).copied().collect();
    let first = s.rows.first();
    let rows: Vec<&crate::columns::RunRow> = s
        .rows
        .iter()
        .filter(|r| sampled || r.index < 1 << 40)
        .filter(|r| held.iter().all(|n| first.is_some_and(|f| get(r, n).to_bits() == get(f, n).to_bits())))
        .collect();
    let y = |r: &crate::columns::RunRow| yn.map_or(0.0, |n| get(r, n));
    let xs: Vec<f64> = rows.iter().map(|r| get(r, xn)).collect();
    let ys: Vec<f64> = rows.iter().map(|r| y(r)).collect();
    let tip = |r: &crate::columns::RunRow, what: &str| match yn {
        Some(n) => format!("{xn} = {}, {n} = {}: {what}", num(get(r, xn)), num(y(r))),
        None => format!("{xn} = {}: {what}", num(get(r, xn))),
    };
    // Each run's cell (a grid) or point (a sampled design), and the axes that hold them all.
    let (ux, uy) = (uniq(&xs), uniq(&ys));
    let cells: Vec<((f64, f64), (f64, f64))> = rows
        .iter()
        .map(|r| {
            let (x0, x1) = if sampled { (get(r, xn), get(r, xn)) } else { half_ways(&ux, get(r, xn)) };
            let (y0, y1) = match (sampled, yn) {
                (true, _) => (y(r), y(r)),
                (false, Some(_)) => half_ways(&uy, y(r)),
                (false, None) => (-0.5, 0.5),
            };
            ((x0, y0), (x1, y1))
        })
        .collect();
    let pad = if sampled { 0.04 } else { 0.0 };
    let xa = Axis::over(cells.iter().flat_map(|c| [c.0.0, c.1.0]), pad);
    let ya = Axis::over(cells.iter().flat_map(|c| [c.0.1, c.1.1]), pad);
    let mut c = Chart::new(xa, ya, &format!("outcome over {xn} and {}", yn.unwrap_or("run")));
    c.y_ticks = yn.is_some();
    for (r, cell) in rows.iter().zip(&cells) {
        let (fill, what) = look(r);
        if sampled {
            c.point(cell.0, &fill, 2.5, &tip(r, &what));
        } else {
            c.rect(cell.0, cell.1, &fill, &tip(r, &what));
        }
    }
    let mut crit: Vec<(f64, f64)> = s
        .boundary
        .iter()
        .filter(|(_, axis, _)| axis == xn)
        .filter_map(|(at, _, x)| match yn {
            Some(n) => at.iter().find(|(k, _)| k == n).map(|(_, v)| (*x, *v)),
            None => Some((*x, 0.0)),
        })
        .collect();
    crit.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    c.line(&crit, FAILED, 2.0);
    c.points(&crit, FAILED, 3.0);
    let unit = |n: &str| wiper_core::param_info(n).map_or(String::new(), |i| format!(" [{}]", i.unit));
    let svg =
        c.finish(&format!("{xn}{}", unit(xn)), &yn.map_or("(one row)".to_string(), |n| format!("{n}{}", unit(n))));
    let mut cap =
        format!("{} runs; grey: no jump, red: failed, the blue-to-yellow ramp: t_jump / t_end from 0 to 1", rows.len());
    if !crit.is_empty() {
        let _ = write!(cap, "; the red line: the boundary table's {} critical point(s) along {xn}", crit.len());
    }
    if !held.is_empty() {
        let at: Vec<String> = held.iter().map(|n| format!("{n} = {}", first.map_or(f64::NAN, |f| get(f, n)))).collect();
        let _ = write!(cap, "; other varying parameters held at {}", at.join(", "));
    }
    format!(
        "<figure id=\"fig-map\">{svg}<figcaption>{}. <span class=\"key\"><span style=\"background:{NO_JUMP}\"></span>no jump<span style=\"background:{FAILED}\"></span>failed<span style=\"background:{}\"></span>early jump<span style=\"background:{}\"></span>late jump</span></figcaption></figure>",
        esc(&cap),
        ramp(0.0),
        ramp(1.0)
    )
}

/// The sorted distinct values of `v`.
fn uniq(v: &[f64]) -> Vec<f64> {
    let mut u: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    u.sort_by(f64::total_cmp);
    u.dedup();
    u
}

/// The cell of `x` among the sorted values `u`: half-way to each neighbour.
fn half_ways(u: &[f64], x: f64) -> (f64, f64) {
    let i = u.partition_point(|v| *v < x);
    let d = if u.len() > 1 { (u[u.len() - 1] - u[0]) / (u.len() - 1) as f64 } else { x.abs().max(1.0) * 0.1 };
    let lo = if i > 0 { (u[i - 1] + x) / 2.0 } else { x - d / 2.0 };
    let hi = if i + 1 < u.len() { (u[i + 1] + x) / 2.0 } else { x + d / 2.0 };
    (lo, hi)
}

/// The failed runs by kind: count, an example run and its message.
fn failures(s: &Shown) -> String {
    let mut by: BTreeMap<&str, (usize, &crate::columns::RunRow)> = BTreeMap::new();
    for r in s.rows.iter().filter(|r| r.summary.status == Status::Failed) {
        let k = r.summary.error_kind.map(|k| k.as_str()).unwrap_or("unknown");
        by.entry(k).or_insert((0, r)).0 += 1;
    }
    if by.is_empty() {
        return format!("<p>None of the {} stored runs failed.</p>", s.rows.len());
    }
    let mut h = "<table><tr><th>error_kind</th><th>runs</th><th>example run_id</th><th>its error</th></tr>".to_string();
    for (k, (n, r)) in by {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{n}</td><td><code>{}</code></td><td>{}</td></tr>",
            esc(k),
            r.run_id,
            esc(r.summary.error.as_deref().unwrap_or(""))
        );
    }
    h + "</table><p>MODEL.md says what each kind means.</p>"
}

/// `t` (Unix time, s) as `YYYY-MM-DD HH:MM UTC`.
fn utc(t: f64) -> String {
    let secs = t.max(0.0) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Howard Hinnant's civil_from_days.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", rem / 3600, rem % 3600 / 60)
}

#[cfg(test)]
mod tests {
    #[test]
    fn dates_and_cells() {
        assert_eq!(super::utc(0.0), "1970-01-01 00:00 UTC");
        assert_eq!(super::utc(1_798_000_000.0), "2026-12-23 04:26 UTC");
        assert_eq!(super::half_ways(&[0.0, 1.0, 3.0], 1.0), (0.5, 2.0));
        assert_eq!(super::half_ways(&[0.0, 1.0, 3.0], 0.0), (-0.75, 0.5));
    }
}
