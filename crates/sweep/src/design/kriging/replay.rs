//! The surrogate replayed against the stored runs: the nominal, the rays' bisections batch by
//! batch, and when to stop ([`super`]).

use std::collections::HashMap;

use super::scan::{Ray, Scan, Walked};
use super::settings::{Kriging, KrigingEstimate, KrigingReplay, MAX_BATCHES, Pick, R_MAX, STEPS, SURE};
use crate::design::ask::G;

impl Kriging {
    /// Walks the bisection of direction `m`: its end, or the next point to run (its step).
    fn walk(
        &self,
        a: &[f64],
        look: &mut impl FnMut(&[f64]) -> Option<G>,
        w: &mut Walked,
    ) -> Result<Ray, (usize, Vec<f64>)> {
        let at = |r: f64| a.iter().map(|x| r * x).collect::<Vec<f64>>();
        let (mut lo, mut hi) = (0.0, R_MAX);
        for step in 0..=STEPS {
            let r = if step == 0 { R_MAX } else { 0.5 * (lo + hi) };
            let z = at(r);
            let Some(g) = look(&z) else { return Err((step, z)) };
            w.count(&z, g.is_none());
            match g {
                None => return Ok(Ray::Failed { lo, hi, jump_at_hi: step > 0 }),
                Some(g) if step == 0 && g > 0.0 => return Ok(Ray::Safe),
                Some(g) if g <= 0.0 => hi = r,
                Some(_) => lo = r,
            }
        }
        Ok(Ray::Found { lo, hi })
    }

    /// Runs the algorithm against the stored outcomes `look(z)` (None: not stored) and the
    /// picks of batches ≥ 1 stored (`stored`, from the run indices), to the first runs to do.
    pub fn replay(&self, look: &mut impl FnMut(&[f64]) -> Option<G>, stored: &[Pick]) -> KrigingReplay {
        let origin = vec![0.0; self.dims];
        let nominal = Pick { batch: 0, step: 0, position: 0, member: usize::MAX };
        let mut w = Walked { rays: HashMap::new(), seen: Default::default(), runs: 0, failed: 0 };
        match look(&origin) {
            None => {
                // The nominal and the initial directions' ends at once (one dimension's repeated
                // directions once).
                let mut ask = vec![(nominal, origin)];
                for m in 0..self.n {
                    let z: Vec<f64> = self.direction(m).iter().map(|x| R_MAX * x).collect();
                    if ask.iter().all(|(_, a)| *a != z) {
                        ask.push((Pick { batch: 0, step: 0, position: m, member: m }, z));
                    }
                }
                return KrigingReplay::Ask(ask);
            }
            Some(g) if g.is_none_or(|g| g <= 0.0) => {
                // The nominal jumps (or failed): directional simulation does not apply. The first
                // round asked for the initial directions' ends beside it: they count as used.
                w.count(&origin, g.is_none());
                for m in 0..self.n {
                    let z: Vec<f64> = self.direction(m).iter().map(|x| R_MAX * x).collect();
                    if let Some(e) = look(&z) {
                        w.count(&z, e.is_none());
                    }
                }
                return self.nominal_jumps(&w, g.is_some());
            }
            Some(_) => w.count(&origin, false),
        }
        let pop: Vec<Vec<f64>> = (0..self.members()).map(|m| self.direction(m)).collect();
        let mut members: Vec<usize> = (0..self.n.min(self.members())).collect();
        let mut batch = 0;
        loop {
            let mut ask = Vec::new();
            // Rays along one direction (in one dimension) ask for a point once.
            let mut asked = std::collections::HashSet::new();
            for (position, &m) in members.iter().enumerate() {
                match self.walk(&pop[m], look, &mut w) {
                    Ok(ray) => {
                        w.rays.insert(m, ray);
                    }
                    Err((step, z)) => {
                        if asked.insert(z.iter().map(|x| x.to_bits()).collect::<Vec<u64>>()) {
                            ask.push((Pick { batch, step, position, member: m }, z));
                        }
                    }
                }
            }
            if !ask.is_empty() {
                return KrigingReplay::Ask(ask);
            }
            batch += 1;
            if w.runs >= self.max_runs || batch > MAX_BATCHES {
                return self.finish(&pop, &w, batch - 1, false);
            }
            // A batch stored at every position is taken as asked.
            let at: Vec<Option<usize>> = (0..self.batch)
                .map(|pos| stored.iter().find(|p| p.batch == batch && p.position == pos).map(|p| p.member))
                .collect();
            if let Some(known) =
                at.iter().copied().collect::<Option<Vec<usize>>>().filter(|k| k.iter().all(|&m| m < self.members()))
            {
                members = known;
                continue;
            }
            if !w.rays.values().any(Ray::found) {
                // No jump found yet: nothing for a process to learn from; explore the next
                // directions of the population.
                members = self.averaged().filter(|m| !w.rays.contains_key(m)).take(self.batch).collect();
                if members.is_empty() {
                    return self.finish(&pop, &w, batch - 1, false);
                }
                continue;
            }
            match self.scan(&pop, &w) {
                None => return self.finish(&pop, &w, batch - 1, false),
                // Every direction of the population has run: nothing is left to learn.
                Some((None, scan)) => return self.done(&pop, &scan, &w, (batch - 1, scan.sure()), Vec::new()),
                Some((Some(gp), scan)) if scan.sure() && self.stable(&pop, &w, &members, &scan, batch) => {
                    return self.done(&pop, &scan, &w, (batch - 1, true), gp.length.clone());
                }
                Some((Some(gp), scan)) => {
                    // Where the process is sure of every member not run, more runs cannot narrow
                    // the bounds of those that ran (failed rays, brackets): stop.
                    let open =
                        (0..scan.unsure.len()).any(|i| scan.unsure[i] > 0.0 && !w.rays.contains_key(&(i + scan.first)));
                    members = if open { self.pick(&pop, &scan, &w, &gp.length) } else { Vec::new() };
                    if members.is_empty() {
                        return self.done(&pop, &scan, &w, (batch - 1, false), gp.length.clone());
                    }
                }
            }
        }
    }

    /// Whether the estimate has settled: after at least one batch past the initial one, the
    /// process fitted without the last batch (`last`) estimates within [`SURE`] of `scan`'s.
    fn stable(&self, pop: &[Vec<f64>], w: &Walked, last: &[usize], scan: &Scan, batch: usize) -> bool {
        if batch < 2 {
            return false;
        }
        let before = Walked {
            rays: w.rays.iter().filter(|(m, _)| !last.contains(m)).map(|(m, r)| (*m, *r)).collect(),
            seen: Default::default(),
            runs: 0,
            failed: 0,
        };
        let now: f64 = scan.mid.iter().sum();
        match self.scan(pop, &before) {
            Some((_, prev)) => (prev.mid.iter().sum::<f64>() - now).abs() <= SURE * now,
            None => false,
        }
    }

    /// The estimate where the nominal itself jumps (p 1) or its run failed (undetermined):
    /// either way the interval is [0, 1].
    fn nominal_jumps(&self, w: &Walked, jumps: bool) -> KrigingReplay {
        KrigingReplay::Done(Box::new(KrigingEstimate {
            p: if jumps { 1.0 } else { 0.0 },
            cov: if jumps { 0.0 } else { f64::INFINITY },
            ci_low: 0.0,
            ci_high: 1.0,
            runs: w.runs,
            failed: w.failed,
            directions: 0,
            rounds: 0,
            surrogate_low: 0.0,
            surrogate_high: 1.0,
            converged: false,
            nominal_jumps: jumps,
            found: jumps,
            population: self.population,
            length: Vec::new(),
            design_point: None,
        }))
    }
}
