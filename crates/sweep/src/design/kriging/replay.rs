//! The surrogate replayed against the stored runs: the nominal, the rays' bisections batch by
//! batch, and when to stop ([`super`]).

use std::collections::HashMap;

use super::scan::{Ray, Scan, Walked};
use super::settings::{Kriging, KrigingEstimate, KrigingReplay, Pick, R_MAX, STEPS, SURE};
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
            Some(Some(g)) if g <= 0.0 => {
                // The first round asked for the initial directions' ends beside the nominal:
                // they count as used.
                let ends = (0..self.n)
                    .filter(|&m| look(&self.direction(m).iter().map(|x| R_MAX * x).collect::<Vec<_>>()).is_some());
                return self.nominal_jumps(1 + ends.count());
            }
            Some(g) => w.count(&origin, g.is_none()),
        }
        let pop: Vec<Vec<f64>> = (0..self.population).map(|m| self.direction(m)).collect();
        let mut members: Vec<usize> = (0..self.n).collect();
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
            if w.runs >= self.max_runs {
                return self.finish(&pop, &w, batch - 1, false);
            }
            // A batch stored at every position is taken as asked.
            let at: Vec<Option<usize>> = (0..self.batch)
                .map(|pos| stored.iter().find(|p| p.batch == batch && p.position == pos).map(|p| p.member))
                .collect();
            if let Some(known) =
                at.iter().copied().collect::<Option<Vec<usize>>>().filter(|k| k.iter().all(|&m| m < self.population))
            {
                members = known;
                continue;
            }
            match self.scan(&pop, &w) {
                None => return self.finish(&pop, &w, batch - 1, false),
                // Every direction of the population has run: nothing is left to learn.
                Some((None, scan)) => return self.done(&scan, &w, batch - 1, scan.sure(), Vec::new()),
                Some((Some(gp), scan)) if scan.sure() && self.stable(&pop, &w, &members, &scan, batch) => {
                    return self.done(&scan, &w, batch - 1, true, gp.length.clone());
                }
                Some((Some(gp), scan)) => members = self.pick(&pop, &scan, &gp),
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

    fn nominal_jumps(&self, runs: usize) -> KrigingReplay {
        KrigingReplay::Done(Box::new(KrigingEstimate {
            p: 1.0,
            cov: 0.0,
            ci_low: 0.0,
            ci_high: 1.0,
            runs,
            failed: 0,
            directions: 0,
            rounds: 0,
            surrogate_low: 0.0,
            surrogate_high: 1.0,
            converged: false,
            nominal_jumps: true,
            population: self.population,
            length: Vec::new(),
        }))
    }
}
