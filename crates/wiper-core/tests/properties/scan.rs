//! The brute-force scan of a run's steps (guards past their surfaces, the friction law), on the
//! dense output and, where that shows a problem, on the trajectory re-integrated; and the
//! comparison of two runs' event sequences.

use wiper_core::events::{functions::Inputs, guard::Guard};
use wiper_core::integrate::dop853::DOP853;
use wiper_core::model::blade::Model;
use wiper_core::{Params, Run, SolveError, SolverOptions, Span, Start, Status, StepView, Tip, simulate_observed};

use super::{COINCIDENT, PAST, SCAN};

/// What the scan of one run found.
#[derive(Default, Debug)]
pub struct Scan {
    pub steps: usize,
    pub samples: usize,
    /// Points past a guard's surface before the event that ends their step, on the trajectory.
    pub missed: Vec<String>,
    /// Points breaking the friction law (stick bound, slip direction), on the trajectory.
    pub friction: Vec<String>,
    /// Steps whose dense output shows a crossing or a breach that the trajectory re-integrated
    /// from the step's start does not: the interpolant's error, not the detection's.
    pub interpolant: usize,
    /// The largest error of the dense output in such a guard, as a fraction of its scale.
    pub interpolant_err: f64,
    /// Steps in flight.
    pub flight_steps: usize,
    /// h ρ of every step (ρ the estimated spectral radius), and of the steps with a finding.
    pub stiffness: Vec<f64>,
    pub stiffness_missed: Vec<f64>,
    /// The number of the last step with a finding (steps counted from 1).
    pub last_finding_step: usize,
}

/// A run's findings are reported by its own failure when it fails within this many steps after
/// the last of them (the failure is where they are: a guard the detection saw but could not
/// locate, say); only the others are silent.
const AT_FAILURE: usize = 2;

/// The findings of all runs: the silent ones, and those a failure reports.
#[derive(Default)]
pub struct Findings {
    pub missed: Vec<String>,
    pub friction: Vec<String>,
    pub runs: std::collections::BTreeSet<usize>,
    pub at_failure: std::collections::BTreeSet<usize>,
}

impl Findings {
    /// Takes the findings of the scan of run `k` (`label`: how it ran).
    pub fn add(&mut self, k: usize, label: &str, r: &Run, scan: &mut Scan) {
        if scan.missed.is_empty() && scan.friction.is_empty() {
            return;
        }
        if r.summary.status == Status::Failed && scan.steps - scan.last_finding_step < AT_FAILURE {
            self.at_failure.insert(k);
            return;
        }
        self.runs.insert(k);
        self.missed.extend(scan.missed.drain(..).map(|m| format!("run {k}{label}: {m}")));
        self.friction.extend(scan.friction.drain(..).map(|m| format!("run {k}{label}: {m}")));
    }
}

/// Fine fixed substeps per scan interval of the reference re-integration.
const SUBSTEPS: usize = 8;

/// The problems of the state `x` at `t` in the step `v`: a guard past its surface, or a breach
/// of the friction law; and the largest guard value (fraction of its scale).
fn check(m: &Model, p: &Params, v: &StepView<'_>, t: f64, x: &[f64; 4]) -> (Vec<String>, Vec<String>, f64) {
    let (mut missed, mut friction, mut top) = (Vec::new(), Vec::new(), f64::NEG_INFINITY);
    let Ok(e) = m.eval(v.mode, t, x) else { return (missed, friction, top) };
    let inputs =
        Inputs { theta: x[0], theta0: m.attack_angle(t), v3d: e.v3d, forces: Some((e.n, e.f)), gap: 0.0, lift: None };
    let guards = Guard::active(v.mode);
    for &g in guards.as_slice() {
        let sc = g.scale(m);
        let band = v.armed.filter(|a| a.guard == g).map_or(0.0, |a| a.band / sc);
        let r = g.value(m, v.mode, &inputs) / sc;
        top = top.max(r - band);
        if r > PAST + band {
            missed.push(format!(
                "{g:?} = {r:e} of its scale at t = {t} in {} (step {}..{}, armed {:?}, ends with {:?})",
                v.mode,
                v.t0,
                v.t1,
                v.armed.map(|a| a.band / sc),
                v.event
            ));
        }
    }
    match v.mode.tip {
        Tip::Stick { .. } if e.f.abs() > m.mu_max * e.n * (1.0 + PAST) + PAST * p.k0 * p.h_d => {
            friction.push(format!("stick |f| = {:e} > μ_max N = {:e} at t = {t}", e.f.abs(), m.mu_max * e.n))
        }
        Tip::Slip { dir } => {
            let d = f64::from(dir);
            let mu_d = d * (p.mu_a * (-p.mu_b * d * e.v3d).exp() + p.mu_e);
            if (e.f + mu_d * e.n).abs() > 1e-12 * e.n.abs() || d * e.f > PAST * p.k0 * p.h_d && e.n > 0.0 {
                friction.push(format!("slip f = {:e}, μ_d N = {:e} (dir {dir}) at t = {t}", e.f, mu_d * e.n));
            }
        }
        _ => {}
    }
    (missed, friction, top)
}

/// The problems in flight of the state `z` at `t` in the step `v`: a guard (the landing, the
/// shoulder's) past its surface; and the largest guard value (fraction of its scale).
fn check_flight(m: &Model, v: &StepView<'_>, t: f64, z: &[f64; 6]) -> (Vec<String>, Vec<String>, f64) {
    let (mut missed, mut top) = (Vec::new(), f64::NEG_INFINITY);
    let gap = m.flight_rows(v.mode.contact, m.holder(t), z).gap;
    let inputs = Inputs { theta: z[0], theta0: m.attack_angle(t), v3d: 0.0, forces: None, gap, lift: None };
    for &g in Guard::active(v.mode).as_slice() {
        let r = g.value(m, v.mode, &inputs) / g.scale(m);
        top = top.max(r);
        if r > PAST {
            missed.push(format!("{g:?} = {r:e} of its scale at t = {t} in {} (step {}..{})", v.mode, v.t0, v.t1));
        }
    }
    (missed, Vec::new(), top)
}

/// Scans every guard at [`SCAN`] points of every step on the dense output, on the glass and in
/// flight. A step where that finds a problem is scanned again on the trajectory itself,
/// re-integrated from the step's start in the step's mode with fixed DOP853 substeps
/// [`SUBSTEPS`] times finer than the scan: only what that shows counts. (Over a step that leaves
/// a fast, decaying lip oscillation unresolved, as explicit methods may where it is stable, the
/// interpolant can be off by far more than the tolerance although the step's end is not.)
pub fn run_scanned(p: &Params, o: &SolverOptions, span: impl Into<Span>) -> (Run, Scan) {
    let m = Model::new(p);
    let mut scan = Scan::default();
    let mut observe = |v: &StepView<'_>| {
        scan.steps += 1;
        if v.t1 == v.t0 {
            return; // a switch at an instant: no time to scan
        }
        // Up to the step's end, or up to the event's root on the dense output: beyond it the
        // state is the re-integrated trajectory the event is landed on.
        let t_stop = v.t_dense.map_or(v.t1, |t| t.min(v.t1));
        // Interior points, and the step's end when no event ends it.
        let times: Vec<f64> = (1..=SCAN)
            .map(|k| {
                if k == SCAN && v.event.is_none() {
                    v.t1
                } else {
                    v.t0 + k as f64 / (SCAN + 1) as f64 * (t_stop - v.t0)
                }
            })
            .collect();
        scan.stiffness.push(v.stiffness);
        let before = scan.missed.len() + scan.friction.len();
        match v.flight {
            None => {
                let f = |t: f64, x: &[f64; 4]| m.eval(v.mode, t, x).map(|e| e.xdot);
                scan_step(&mut scan, &times, v.t0, v.dense, f, |t, x| check(&m, p, v, t, x));
            }
            Some(dense) => {
                scan.flight_steps += 1;
                let f = |t: f64, z: &[f64; 6]| m.flight_eval(v.mode, t, z).map(|e| e.zdot);
                scan_step(&mut scan, &times, v.t0, dense, f, |t, z| check_flight(&m, v, t, z));
            }
        }
        if scan.missed.len() + scan.friction.len() > before {
            scan.stiffness_missed.push(v.stiffness);
            scan.last_finding_step = scan.steps;
        }
    };
    let r = simulate_observed(p, o, span, None, Start::Equilibrium, &mut observe).unwrap();
    (r, scan)
}

/// The scan of one step (see [`run_scanned`]) in a regime with N states: `f` its right-hand
/// side, `check` the problems at a point.
fn scan_step<const N: usize>(
    scan: &mut Scan,
    times: &[f64],
    t0: f64,
    dense: &dyn Fn(f64) -> [f64; N],
    f: impl Fn(f64, &[f64; N]) -> Result<[f64; N], SolveError>,
    check: impl Fn(f64, &[f64; N]) -> (Vec<String>, Vec<String>, f64),
) {
    let (mut on_dense, mut top_dense) = ((Vec::new(), Vec::new()), f64::NEG_INFINITY);
    for &t in times {
        let (a, b, top) = check(t, &dense(t));
        scan.samples += 1;
        on_dense.0.extend(a);
        on_dense.1.extend(b);
        top_dense = top_dense.max(top);
    }
    if on_dense.0.is_empty() && on_dense.1.is_empty() {
        return;
    }
    // Where the trajectory cannot be re-integrated, what the dense output shows counts.
    let fallback = |scan: &mut Scan, on_dense: (Vec<String>, Vec<String>)| {
        scan.missed.extend(on_dense.0);
        scan.friction.extend(on_dense.1);
    };
    let (mut t, mut x) = (t0, dense(t0));
    let mut top_true = f64::NEG_INFINITY;
    let (mut missed, mut friction) = (Vec::new(), Vec::new());
    for &t_next in times {
        let h = (t_next - t) / SUBSTEPS as f64;
        for _ in 0..SUBSTEPS {
            let Ok(k1) = f(t, &x) else { return fallback(scan, on_dense) };
            let Ok(st) = DOP853.step(&mut |t, x: &[f64; N]| f(t, x), t, &x, &k1, h) else {
                return fallback(scan, on_dense);
            };
            (t, x) = (t + h, st.y1);
        }
        t = t_next;
        let (a, b, top) = check(t, &x);
        missed.extend(a);
        friction.extend(b);
        top_true = top_true.max(top);
    }
    if missed.is_empty() && friction.is_empty() {
        scan.interpolant += 1;
        scan.interpolant_err = scan.interpolant_err.max(top_dense - top_true);
    }
    scan.missed.extend(missed);
    scan.friction.extend(friction);
}

/// The first index where the event kinds differ, unless the two events there (or their
/// neighbours) lie within [`COINCIDENT`] of each other.
pub fn sequence_mismatch(a: &Run, b: &Run) -> Option<String> {
    let (ea, eb) = (&a.events, &b.events);
    let i = ea.iter().zip(eb).position(|(x, y)| x.kind != y.kind)?;
    let near = |ev: &[wiper_core::Event], i: usize| {
        ev.get(i + 1).is_some_and(|n| n.t - ev[i].t < COINCIDENT) || (i > 0 && ev[i].t - ev[i - 1].t < COINCIDENT)
    };
    if near(ea, i) || near(eb, i) || (ea[i].t - eb[i].t).abs() < COINCIDENT {
        return None;
    }
    let show = |ev: &[wiper_core::Event]| {
        ev[i.saturating_sub(2)..(i + 3).min(ev.len())]
            .iter()
            .map(|e| format!("{:?} {:.9} (rate {:.2e})", e.kind, e.t, e.rate))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Some(format!("event {i}:\n    default: {}\n    tight:   {}", show(ea), show(eb)))
}
