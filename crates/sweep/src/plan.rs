//! A plan: the spec's axes expanded into runs (cartesian product, zipped groups varying
//! together, last axis fastest), each run validated and given its stable id before anything runs.
//! Runs are rebuilt from their index on demand, so a plan of any size takes no memory.

use std::sync::atomic::{AtomicBool, Ordering};

use wiper_core::Params;

use crate::error::SweepError;
use crate::id::run_id_of;
use crate::spec::Spec;

/// Largest plan run without `--force`.
pub const MAX_RUNS: usize = 100_000;
/// Runs validated between two looks at the stop flag.
const VALIDATE_CHUNK: usize = 4096;

/// One dimension of the product: a single axis, or a zip group.
#[derive(Clone, Debug)]
pub struct Dim {
    pub names: Vec<&'static str>,
    /// `values[k]` are the values of `names[k]`, all of the same length.
    pub values: Vec<Vec<f64>>,
}

impl Dim {
    pub fn len(&self) -> usize {
        self.values[0].len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One run of the plan.
#[derive(Clone, Debug)]
pub struct PlannedRun {
    pub index: u64,
    pub params: Params,
    /// Its span: end time and what happens after a lift-off.
    pub span: wiper_core::Span,
    pub run_id: crate::id::RunId,
}

/// A plan.
#[derive(Clone, Debug)]
pub struct Plan {
    pub spec: Spec,
    pub dims: Vec<Dim>,
    /// Number of runs.
    pub len: usize,
    /// Runs per grid point: 1, or the rows of the spec's sampled design.
    pub per_point: usize,
    /// A sampled plan's runs that are no repeat of an earlier run of the plan (discrete choices
    /// can draw a run twice); computed when first asked.
    firsts: std::sync::OnceLock<Vec<bool>>,
    /// The results version of its run ids: this wiper-jump's, or a stored study's.
    results_version: u32,
}

/// The dimensions of the product, in the order of the spec's axes.
pub fn dims(spec: &Spec) -> Vec<Dim> {
    let mut out: Vec<Dim> = Vec::new();
    for ax in &spec.axes {
        match spec.zip.iter().find(|g| g.contains(&ax.name)) {
            Some(g) if g[0] != ax.name => {} // added with the first member of its group
            Some(g) => out.push(Dim {
                names: g.clone(),
                values: g
                    .iter()
                    .map(|n| spec.axis(n).expect("zip names are axes").values.expand_as(spec.exact_grid))
                    .collect(),
            }),
            None => out.push(Dim { names: vec![ax.name], values: vec![ax.values.expand_as(spec.exact_grid)] }),
        }
    }
    out
}

/// The number of points of the product over `dims`, or an error naming the path if it
/// does not fit in a machine word.
pub fn product_len(dims: &[Dim], path: &str) -> Result<usize, SweepError> {
    dims.iter().try_fold(1usize, |acc, d| acc.checked_mul(d.len())).ok_or_else(|| {
        let sizes: Vec<String> = dims.iter().map(|d| d.len().to_string()).collect();
        SweepError::spec(path, format!("give a product of {} values, more runs than can be counted", sizes.join(" × ")))
    })
}

/// The refusal of a plan above the run cap without `--force`.
pub fn over_cap(what: &str, len: usize) -> SweepError {
    SweepError::spec(
        "axes",
        format!("give a {what} of {len} runs, more than the cap of {MAX_RUNS}; pass --force to run it anyway"),
    )
}

/// The parameters of point `idx` of the product over `dims`, starting from `base`.
pub fn point(base: &Params, dims: &[Dim], mut idx: usize) -> Params {
    let mut p = base.clone();
    for d in dims.iter().rev() {
        let k = idx % d.len();
        idx /= d.len();
        for (name, vals) in d.names.iter().zip(&d.values) {
            p.set(name, vals[k]).expect("axis names are checked");
        }
    }
    p
}

/// A short description of a run's swept values, for messages.
pub fn describe(p: &Params, dims: &[Dim]) -> String {
    let s = dims
        .iter()
        .flat_map(|d| d.names.iter())
        .map(|n| format!("{n}={}", p.get(n).expect("a parameter")))
        .collect::<Vec<_>>()
        .join(", ");
    if s.is_empty() { "the spec's base".into() } else { s }
}

impl Plan {
    /// The plan of a spec, not validated (see [`Plan::build`]).
    pub fn expand(spec: Spec) -> Result<Plan, SweepError> {
        let dims = dims(&spec);
        let points = product_len(&dims, "axes")?;
        let per_point = spec.sample.as_ref().map_or(1, |d| d.rows());
        let len = points.checked_mul(per_point).ok_or_else(|| {
            SweepError::spec(
                "sample.n",
                format!("gives {per_point} runs at each of {points} grid points, more than can be counted"),
            )
        })?;
        let results_version = wiper_core::RESULTS_VERSION;
        Ok(Plan { spec, dims, len, per_point, firsts: Default::default(), results_version })
    }

    /// The plan with the run ids it had at results version `version` (a stored study's).
    pub fn at_version(mut self, version: u32) -> Plan {
        self.results_version = version;
        self.firsts = Default::default();
        self
    }

    /// Expands and validates the spec, looking at `stop` as it goes. A run is valid when each
    /// parameter is in its range and the relations of `Params::validate` hold, which tie only
    /// the parameters of `wiper_core::RELATED` together: so every value of every axis is checked,
    /// and only the combinations of the axes one relation ties (a 10,000 × 10,000 grid over θ0
    /// and h_d takes 20,000 checks, not 1e8). More than [`MAX_RUNS`] runs need `force`.
    pub fn build(spec: Spec, force: bool, stop: &AtomicBool) -> Result<Plan, SweepError> {
        let plan = Plan::expand(spec)?;
        if plan.len > MAX_RUNS && !force {
            return Err(over_cap("plan", plan.len));
        }
        if plan.spec.sample.is_some() {
            plan.validate_samples(stop)?;
            return Ok(plan);
        }
        let invalid = |i: usize, p: &Params, e: wiper_core::ParamError| {
            if plan.dims.is_empty() {
                SweepError::spec("base", format!("gives an invalid run: {e}"))
            } else {
                SweepError::spec("axes", format!("give an invalid run {i} ({}): {e}", describe(p, &plan.dims)))
            }
        };
        // Every dimension alone, and each group of dimensions that a relation ties together.
        let touches = |d: &Dim, group: &[&str]| d.names.iter().any(|n| group.contains(n));
        let mut groups: Vec<Vec<usize>> = (0..plan.dims.len()).map(|d| vec![d]).collect();
        groups.extend(
            wiper_core::RELATED
                .iter()
                .map(|g| (0..plan.dims.len()).filter(|&d| touches(&plan.dims[d], g)).collect::<Vec<_>>()),
        );
        groups.retain(|g| !g.is_empty());
        groups.push(Vec::new()); // the base itself
        // The stride of each dimension in the run index (the last one varies fastest).
        let mut strides = vec![1usize; plan.dims.len()];
        for d in (0..plan.dims.len().saturating_sub(1)).rev() {
            strides[d] = strides[d + 1] * plan.dims[d + 1].len();
        }
        let mut checked = 0usize;
        for g in groups {
            let combos: usize = g.iter().map(|&d| plan.dims[d].len()).product();
            for mut c in 0..combos {
                checked += 1;
                if checked.is_multiple_of(VALIDATE_CHUNK) && stop.load(Ordering::Relaxed) {
                    return Err(SweepError::Interrupted);
                }
                let mut i = 0;
                for &d in g.iter().rev() {
                    i += (c % plan.dims[d].len()) * strides[d];
                    c /= plan.dims[d].len();
                }
                let p = point(&plan.spec.base, &plan.dims, i);
                p.validate().map_err(|e| invalid(i, &p, e))?;
            }
        }
        Ok(plan)
    }

    /// A sampled plan's every run: each distribution fits its parameter's range at each grid
    /// point, and each run is valid (the samples tie any parameters together).
    fn validate_samples(&self, stop: &AtomicBool) -> Result<(), SweepError> {
        let design = self.spec.sample.as_ref().expect("a sampled plan");
        for g in 0..self.len / self.per_point {
            if stop.load(Ordering::Relaxed) {
                return Err(SweepError::Interrupted);
            }
            let p = point(&self.spec.base, &self.dims, g);
            design.check_at(&p, &describe(&p, &self.dims))?;
            for j in 0..self.per_point {
                let mut q = p.clone();
                design.apply(&mut q, j);
                q.validate().map_err(|e| {
                    SweepError::spec(
                        "sample",
                        format!("gives an invalid run (sample {j} at {}): {e}", describe(&p, &self.dims)),
                    )
                })?;
            }
        }
        Ok(())
    }

    /// The parameters of run `i` of the plan.
    pub fn params(&self, i: usize) -> Params {
        let mut p = point(&self.spec.base, &self.dims, i / self.per_point);
        if let Some(d) = &self.spec.sample {
            d.apply(&mut p, i % self.per_point);
        }
        p
    }

    /// Run `i` of the plan.
    pub fn run(&self, i: usize) -> PlannedRun {
        let p = self.params(i);
        let span = self.spec.span.of(&p);
        let run_id = run_id_of(self.results_version, &p, &self.spec.solver, span);
        PlannedRun { index: i as u64, params: p, span, run_id }
    }

    /// The run of the plan's spec with parameters `p` at `index` (a run that a search adds).
    pub fn run_with(&self, p: Params, index: u64) -> PlannedRun {
        let span = self.spec.span.of(&p);
        let run_id = run_id_of(self.results_version, &p, &self.spec.solver, span);
        PlannedRun { index, params: p, span, run_id }
    }

    /// Whether run `i` is the first of the plan with its run id: always in a grid (its runs
    /// are distinct); in a sampled plan a run drawn again belongs to its first index, and so to
    /// that index's shard.
    pub fn is_first(&self, i: usize) -> bool {
        if self.spec.sample.is_none() {
            return true;
        }
        let firsts = self.firsts.get_or_init(|| {
            let mut seen = std::collections::HashSet::with_capacity(self.len);
            (0..self.len)
                .map(|j| {
                    let p = self.params(j);
                    seen.insert(run_id_of(self.results_version, &p, &self.spec.solver, self.spec.span.of(&p)))
                })
                .collect()
        });
        firsts[i]
    }

    /// The number of distinct runs (fewer than `len` where a sampled plan repeats a run).
    pub fn distinct(&self) -> usize {
        (0..self.len).filter(|&i| self.is_first(i)).count()
    }

    /// The run indices of shard `k` of `n` (0-based): every n-th run starting at k, so that
    /// shards are balanced along every axis, without repeats ([`Plan::is_first`]). The union
    /// over k = 0..n is every distinct run of the plan, each in one shard.
    pub fn shard(&self, k: usize, n: usize) -> impl Iterator<Item = usize> + '_ {
        (k..self.len).step_by(n).filter(|&i| self.is_first(i))
    }
}
