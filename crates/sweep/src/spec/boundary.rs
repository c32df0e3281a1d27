//! The `boundary` section: the axis searched along, its coarse scan, the tolerance and how many
//! lines share one scan.

use serde_json::Value;

use super::axes::{Axis, AxisValues};
use super::read::{SpecResult, check_keys, check_value, count, err, num, object, param_name};
use crate::error::SweepError;

/// The boundary-search section (see the `boundary` module). When the search axis is also an
/// axis of the spec, the coarse scan is that axis's values (the runs of `sweep run` are reused)
/// unless `min`, `max` are given; otherwise it is `coarse` points from `min` to `max`.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundarySpec {
    /// The parameter searched along (default `theta0_deg`).
    pub axis: &'static str,
    /// The coarse scan.
    pub coarse: Vec<f64>,
    /// Bisection stops when a bracket is narrower than this.
    pub tol: f64,
    /// Lines along the last outer axis are searched in blocks of at most `scan_every`: the
    /// middle line of each gets the coarse scan, the others are searched by continuation from
    /// their neighbours. 1 scans every line: the default where the coarse scan is the spec's
    /// own grid, whose runs `sweep run` makes anyway (so the scan costs no run more, finds every
    /// transition the grid resolves, and every line bisects at once: the default map's boundary
    /// step takes 3.3 s instead of 4.4 s on 2 cores, with the same runs and brackets).
    pub scan_every: usize,
}

/// The default of `boundary.scan_every` where the coarse scan is not the spec's own grid, and
/// the largest value allowed.
pub const SCAN_EVERY: usize = 16;
pub const MAX_SCAN_EVERY: usize = 1_000_000;

pub(super) fn parse_boundary(
    v: &Value,
    path: &str,
    axes: &[Axis],
    zip: &[Vec<&'static str>],
    exact: bool,
) -> SpecResult<BoundarySpec> {
    let m = object(v, path)?;
    check_keys(m, path, &["axis", "min", "max", "coarse", "tol", "scan_every"])?;
    let axis = match m.get("axis") {
        None => "theta0_deg",
        Some(Value::String(s)) => param_name(s, &format!("{path}.axis"))?,
        Some(x) => return err(&format!("{path}.axis"), format!("must be a parameter name, got {x}")),
    };
    if zip.iter().any(|g| g.contains(&axis)) {
        return err(
            &format!("{path}.axis"),
            format!("names `{axis}`, which is zipped with other axes; search along an axis of its own"),
        );
    }
    let grid = axes.iter().find(|a| a.name == axis);
    let get = |k: &str| m.get(k).map(|x| num(x, &format!("{path}.{k}"))).transpose();
    // Whether the coarse scan is the spec's own grid along the axis (`sweep run` runs it).
    let own_grid = matches!((m.get("min"), m.get("max"), grid), (None, None, Some(_)));
    let coarse = match (get("min")?, get("max")?, grid) {
        (None, None, Some(a)) => {
            if m.contains_key("coarse") {
                return err(
                    &format!("{path}.coarse"),
                    "must not be given when the scan is the axis's own values; give min and max too",
                );
            }
            a.values.expand_as(exact)
        }
        (Some(min), Some(max), _) => {
            if min >= max {
                return err(&format!("{path}.max"), format!("must be > min = {min}, got {max}"));
            }
            check_value(axis, min, &format!("{path}.min"))?;
            check_value(axis, max, &format!("{path}.max"))?;
            let n = match m.get("coarse") {
                None => 11,
                Some(x) => count(x, &format!("{path}.coarse"))?,
            };
            if n < 2 {
                return err(&format!("{path}.coarse"), format!("must be ≥ 2, got {n}"));
            }
            AxisValues::Linspace { start: min, stop: max, num: n }.expand()
        }
        (None, None, None) => return err(path, format!("needs min and max (`{axis}` is not an axis of the spec)")),
        _ => return err(path, "needs both min and max, or neither"),
    };
    if coarse.len() < 2 {
        return err(path, "needs a coarse scan of at least two points");
    }
    let span =
        coarse.iter().copied().fold(f64::NEG_INFINITY, f64::max) - coarse.iter().copied().fold(f64::INFINITY, f64::min);
    let tol = num(
        m.get("tol").ok_or_else(|| SweepError::spec(format!("{path}.tol"), "is required"))?,
        &format!("{path}.tol"),
    )?;
    if tol <= 0.0 || tol >= span {
        return err(&format!("{path}.tol"), format!("must be in (0, {span}) (the width of the scan), got {tol}"));
    }
    let scan_every = match m.get("scan_every") {
        None if own_grid => 1,
        None => SCAN_EVERY,
        Some(x) => match count(x, path) {
            Ok(k) if k <= MAX_SCAN_EVERY => k,
            _ => {
                return err(
                    &format!("{path}.scan_every"),
                    format!("must be a whole number in [1, {MAX_SCAN_EVERY}], got {x}"),
                );
            }
        },
    };
    Ok(BoundarySpec { axis, coarse, tol, scan_every })
}
