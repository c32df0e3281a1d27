//! The outer points of a boundary search, and how its runs map to the plan's indices.

use super::line::Line;
use crate::error::SweepError;
use crate::id::short_hash;
use crate::plan::{Dim, dims, product_len};
use crate::spec::Spec;

/// Index of a point of the full product over `all` given its index in every dimension.
pub(super) fn flat_index(all: &[Dim], idx: &[usize]) -> usize {
    all.iter().zip(idx).fold(0, |acc, (d, &i)| acc * d.len() + i)
}

/// The index in every dimension of point `o` of the product over `dims`.
pub(super) fn unflatten(dims: &[Dim], mut o: usize) -> Vec<usize> {
    let mut idx = vec![0; dims.len()];
    for (k, d) in dims.iter().enumerate().rev() {
        idx[k] = o % d.len();
        o /= d.len();
    }
    idx
}

/// The search of a spec: its outer points and how they map to runs.
pub struct Layout<'a> {
    pub(super) spec: &'a Spec,
    pub(super) all: Vec<Dim>,
    pub(super) axis_dim: Option<usize>,
    pub outer: Vec<Dim>,
    pub n_outer: usize,
}

impl<'a> Layout<'a> {
    /// The layout of `spec`'s boundary search (its `boundary` section is required).
    pub fn new(spec: &'a Spec) -> Result<Layout<'a>, SweepError> {
        let b = spec
            .boundary
            .as_ref()
            .ok_or_else(|| SweepError::spec("boundary", "is missing: this spec has no boundary section"))?;
        let all = dims(spec);
        product_len(&all, "axes")?;
        let axis_dim = all.iter().position(|d| d.names.contains(&b.axis));
        let outer: Vec<Dim> = all.iter().filter(|d| !d.names.contains(&b.axis)).cloned().collect();
        let n_outer = product_len(&outer, "axes")?;
        Ok(Layout { spec, all, axis_dim, outer, n_outer })
    }

    /// The key of the search: what makes two searches the same (study, base, outer points,
    /// boundary section). Boundary parts and tables carry it.
    pub fn key(&self) -> String {
        self.key_of(wiper_core::RESULTS_VERSION)
    }

    /// [`Layout::key`] as it was at results version `version` (a stored study's).
    pub fn key_of(&self, version: u32) -> String {
        let b = self.spec.boundary.as_ref().expect("checked in new");
        // The parameters of the version (the lip's came with 14, and with them the contact).
        let base: Vec<(String, f64)> =
            crate::id::params_of(version).map(|p| (p.name.to_string(), p.get(&self.spec.base))).collect();
        let outer: Vec<(Vec<&str>, &Vec<Vec<f64>>)> = self.outer.iter().map(|d| (d.names.clone(), &d.values)).collect();
        let mut text = serde_json::json!({
            "results_version": version,
            "span": self.spec.span,
            "solver": crate::dataset::study::SolverRecord::from(&self.spec.solver),
            "base": base,
            "profile": self.spec.base.profile.points(),
            "outer": outer,
            "axis": b.axis,
            "coarse": b.coarse,
            "tol": b.tol,
            "scan_every": b.scan_every,
        });
        if version >= 14 {
            text["contact"] = self.spec.base.contact.as_str().into();
        }
        short_hash(&text.to_string())
    }

    /// The grid index of a coarse point that is also a point of `sweep run`'s plan.
    pub(super) fn grid_index(&self, line: &Line, x: f64) -> Option<u64> {
        let k = self.axis_dim?;
        let j = self.all[k].values[0].iter().position(|&v| v == x)?;
        let mut idx = line.outer_idx.clone();
        idx.insert(k, j);
        Some(flat_index(&self.all, &idx) as u64)
    }
}
