//! `summary.parquet` and `sensitivity.parquet`, the summary's tables beside `runs/`.

use std::path::Path;

use super::point::PointSummary;
use crate::error::SweepError;
use crate::stats::Indices;

/// Writes the summary as `summary.parquet` (one row per grid point; `stopped` null for a fixed n) and, for Saltelli designs,
/// `sensitivity.parquet` (one row per grid point, output and parameter) into `out`, beside
/// `runs/`; each replaced atomically. The grid point's values are columns named after the axes
/// (null where a plan has no such axis).
pub fn write_tables(out: &Path, points: &[PointSummary]) -> Result<(), SweepError> {
    use std::sync::Arc;

    use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
    use arrow_schema::{DataType, Field, Schema};

    let mut axes: Vec<&str> = Vec::new();
    for p in points {
        for (n, _) in &p.point {
            if !axes.contains(n) {
                axes.push(n);
            }
        }
    }
    let axis_of = |p: &PointSummary, a: &str| p.point.iter().find(|(n, _)| *n == a).map(|x| x.1);
    let batch = |cols: Vec<(String, ArrayRef)>| -> Result<RecordBatch, SweepError> {
        let fields: Vec<Field> = cols.iter().map(|(n, a)| Field::new(n, a.data_type().clone(), true)).collect();
        RecordBatch::try_new(Arc::new(Schema::new(fields)), cols.into_iter().map(|c| c.1).collect())
            .map_err(crate::error::SweepError::file(&out.join("summary.parquet")))
    };
    let f = |v: Vec<Option<f64>>| Arc::new(Float64Array::from(v)) as ArrayRef;
    let u = |v: Vec<u64>| Arc::new(UInt64Array::from(v)) as ArrayRef;
    let s = |v: Vec<String>| Arc::new(StringArray::from(v)) as ArrayRef;
    let mut cols = vec![
        ("plan".to_string(), s(points.iter().map(|p| p.plan.clone()).collect())),
        ("spec_hash".to_string(), s(points.iter().map(|p| p.spec_hash.clone()).collect())),
        ("grid_point".to_string(), u(points.iter().map(|p| p.grid_point as u64).collect())),
    ];
    for a in &axes {
        cols.push((a.to_string(), f(points.iter().map(|p| axis_of(p, a)).collect())));
    }
    cols.push(("method".into(), s(points.iter().map(|p| p.method.as_str().to_string()).collect())));
    for (name, get) in [
        ("n", (|p: &PointSummary| p.n) as fn(&PointSummary) -> usize),
        ("missing", |p| p.missing),
        ("failed", |p| p.failed),
        ("jumps", |p| p.jumps),
    ] {
        cols.push((name.into(), u(points.iter().map(|p| get(p) as u64).collect())));
    }
    cols.push((
        "stopped".into(),
        Arc::new(arrow_array::BooleanArray::from(points.iter().map(|p| p.stopped).collect::<Vec<_>>())) as ArrayRef,
    ));
    cols.push(("p_jump".into(), f(points.iter().map(|p| p.p_jump).collect())));
    cols.push(("ci_low".into(), f(points.iter().map(|p| Some(p.ci_low)).collect())));
    cols.push(("ci_high".into(), f(points.iter().map(|p| Some(p.ci_high)).collect())));
    cols.extend(subset_columns(points));
    for (metric, get) in [
        ("t_jump", (|p: &PointSummary| &p.t_jump) as fn(&PointSummary) -> &Vec<super::point::Quantile>),
        ("jump_margin", |p| &p.jump_margin),
        ("n_min", |p| &p.n_min),
    ] {
        for (qi, q) in ["q05", "q50", "q95"].iter().enumerate() {
            cols.push((format!("{metric}_{q}"), f(points.iter().map(|p| get(p)[qi].value).collect())));
            cols.push((format!("{metric}_{q}_low"), f(points.iter().map(|p| get(p)[qi].low).collect())));
            cols.push((format!("{metric}_{q}_high"), f(points.iter().map(|p| get(p)[qi].high).collect())));
        }
    }
    let meta = crate::parquet_io::base_metadata();
    crate::parquet_io::write_file(out, "summary.parquet", &batch(cols)?, meta.clone())?;
    let rows: Vec<(&PointSummary, &str, &str, &Indices)> = points
        .iter()
        .flat_map(|p| p.sobol.iter().flat_map(move |(o, ps)| ps.iter().map(move |(n, i)| (p, o.as_str(), *n, i))))
        .collect();
    let sens = out.join("sensitivity.parquet");
    if rows.is_empty() {
        return match std::fs::remove_file(&sens) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SweepError::io(&sens)(e)),
            _ => Ok(()),
        };
    }
    let fin = |x: f64| x.is_finite().then_some(x);
    let mut cols = vec![
        ("plan".to_string(), s(rows.iter().map(|r| r.0.plan.clone()).collect())),
        ("spec_hash".to_string(), s(rows.iter().map(|r| r.0.spec_hash.clone()).collect())),
        ("grid_point".to_string(), u(rows.iter().map(|r| r.0.grid_point as u64).collect())),
    ];
    for a in &axes {
        cols.push((a.to_string(), f(rows.iter().map(|r| axis_of(r.0, a)).collect())));
    }
    cols.push(("output".into(), s(rows.iter().map(|r| r.1.to_string()).collect())));
    cols.push(("param".into(), s(rows.iter().map(|r| r.2.to_string()).collect())));
    cols.push(("s1".into(), f(rows.iter().map(|r| fin(r.3.first)).collect())));
    cols.push(("s1_conf".into(), f(rows.iter().map(|r| fin(r.3.first_conf)).collect())));
    cols.push(("st".into(), f(rows.iter().map(|r| fin(r.3.total)).collect())));
    cols.push(("st_conf".into(), f(rows.iter().map(|r| fin(r.3.total_conf)).collect())));
    cols.push(("sobol_n".into(), u(rows.iter().map(|r| r.0.sobol_n as u64).collect())));
    crate::parquet_io::write_file(out, "sensitivity.parquet", &batch(cols)?, meta)?;
    let _ = DataType::Float64;
    Ok(())
}

/// The columns of a subset simulation or AK-MCS (null at other points): the estimate's cov,
/// the design point's β and importance sampling's estimate about it (subset simulation).
fn subset_columns(points: &[PointSummary]) -> Vec<(String, arrow_array::ArrayRef)> {
    use std::sync::Arc;
    let f = |v: Vec<Option<f64>>| Arc::new(arrow_array::Float64Array::from(v)) as arrow_array::ArrayRef;
    let mut cols = Vec::new();
    fn sub(p: &PointSummary) -> Option<&crate::design::subset::Estimate> {
        p.subset.as_ref()
    }
    fn is(p: &PointSummary) -> Option<&crate::design::design_point::Importance> {
        sub(p).and_then(|e| e.importance.as_ref())
    }
    let fin = |x: f64| x.is_finite().then_some(x);
    let cov = |p: &PointSummary| sub(p).map(|e| e.cov).or(p.kriging.as_ref().map(|k| k.cov)).and_then(fin);
    cols.push(("cov".into(), f(points.iter().map(cov).collect())));
    cols.push((
        "beta".into(),
        f(points.iter().map(|p| sub(p).and_then(|e| e.design_point.as_ref()).map(|d| d.beta)).collect()),
    ));
    cols.push(("is_p_jump".into(), f(points.iter().map(|p| is(p).map(|i| i.p)).collect())));
    cols.push(("is_ci_low".into(), f(points.iter().map(|p| is(p).map(|i| i.ci_low)).collect())));
    cols.push(("is_ci_high".into(), f(points.iter().map(|p| is(p).map(|i| i.ci_high)).collect())));
    cols
}
