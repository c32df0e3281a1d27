//! Property tests of the hybrid loop over random parameter sets (a fixed seed):
//!
//! 1. every run ends with a status and, if it failed, a reason and a kind;
//! 2. no crossing is missed: every guard of the current state, scanned by brute force at many
//!    points of every step, stays below its surface until the event that ends the step. The scan
//!    runs on the integrator's dense output; a step where that shows a problem is scanned again
//!    on the trajectory re-integrated from the step's start with fine fixed steps, and only the
//!    trajectory counts (see [`run_scanned`]);
//! 3. in stick |f| ≤ μ_max N; in slip f = −μ_d N with the tip moving its way (d v̇3 ≥ 0), so
//!    friction opposes sliding (on the trajectory, as in 2);
//! 4. the default method's interpolant shows no crossing or breach the trajectory does not;
//! 5. the event sequence at the defaults equals the one at 100× tighter tolerances, and that one
//!    the one at 10,000× tighter, up to where two events lie within [`COINCIDENT`] of each other
//!    (their order is then a matter of tolerance). Some draws do not converge that fast: near the
//!    stroke's reversal the tip slips slowly, v̇3 is then no larger than the accuracy of the rates,
//!    and looser tolerances show spurious stick-slip pairs there (run 0 of the draw, with DP5,
//!    has 62, 52, 46 events at rtol 1e-6, 1e-7, 1e-8, and 36 from 1e-9 on). Those counts are
//!    held as a ratchet ([`DIFFER_AT_DEFAULTS`], [`DIFFER_TIGHT`]) that may only go down.
//!
//! Mechanical parameters are drawn within a factor 3 of Table 1; friction, preload, attack
//! angle, θ_c and β across their whole documented ranges (`sweep params`), and the attack
//! angle's swing along the stroke in [−20°, 20°]. The ignored test
//! draws every parameter across its whole range, with more runs; there 4 and 5 are only
//! reported. In both, a finding of 2 or 3 counts unless its run fails where it is (within
//! [`AT_FAILURE`] steps): a run that fails reports no sequence past the failure.
//!
//! `WIPER_PROPERTIES_METHOD` (dp5, tsit5, vern6, dop853) and `WIPER_PROPERTIES_RTOL` (atol is
//! rtol/10) run the same tests with another method or tolerance, measuring only: the figures
//! behind MODEL.md, "Choosing the integrator". `WIPER_PROPERTIES_DUMP=FILE` writes every
//! finding to FILE; `WIPER_PROPERTIES_ONLY=K,…` runs only those draws (measuring only).

use wiper_core::events::{functions::Inputs, guard::Guard};
use wiper_core::integrate::dop853::DOP853;
use wiper_core::model::blade::Model;
use wiper_core::{
    AfterJump, EventKind, MethodName, PARAMS, Params, Run, SolveError, SolverOptions, Span, Start, Status, StepView,
    Tip, simulate_observed,
};

mod common;
use common::Rng;

/// Points of the brute-force scan inside each step.
const SCAN: usize = 24;
/// A guard above this fraction of its scale is past its surface. The guards themselves are
/// accurate to about 3e-5 of aω (v̇3), 1e-7 rad (θ) and 1e-6 of k0 h_d (N, f) at the default
/// tolerances, so a crossing smaller than this is below what the solution resolves.
const PAST: f64 = 1e-6;
/// Events closer than this (s) may swap order between tolerances.
const COINCIDENT: f64 = 1e-5;
/// Draws of the default test whose sequences differ at the defaults vs 100× tighter, and at
/// 100× vs 10,000× tighter, as measured: they may not grow. (4 at the defaults until detection
/// sampled guards near their surfaces on the interpolant: draw 72 then shows, at the defaults, a
/// stick-slip pair at 1.2393 s that the looser detection missed and 100× tighter tolerances do
/// not have, the slow slip near the stroke's reversal of the module docs.)
const DIFFER_AT_DEFAULTS: usize = 5;
const DIFFER_TIGHT: usize = 3;

/// Parameters drawn as the module docs say; `wide` draws the mechanical ones over their
/// whole documented range too.
fn draw(rng: &mut Rng, wide: bool) -> Params {
    let mut p = Params::table1();
    for info in PARAMS {
        let v = match info.name {
            "A" | "E" => rng.range(0.02, 1.0),
            "B" => rng.log_range(0.1, 100.0),
            "beta1" | "beta2" => rng.log_range(1e-3, 1.0),
            "theta0_deg" => rng.range(-25.0, 25.0),
            "theta_c_deg" => rng.range(5.0, 40.0),
            "h_d" => rng.range(1e-3, 1e-2),
            // From a side stream, so that the other draws are the ones the ratchets were set on.
            "theta0_swing_deg" => Rng(rng.0 ^ 0x0053_5749_4e47).range(-20.0, 20.0),
            // Acts only after a lift-off; drawn apart by the flight tests (no draw consumed here).
            "restitution" => continue,
            // A compliant lip's: these runs are on rigid glass (no draw consumed).
            name if name.starts_with("contact_") => continue,
            "omega" | "amplitude" if !wide => info.default,
            _ if wide => rng.log_range(info.range.min, info.range.max),
            _ => info.default * rng.log_range(1.0 / 3.0, 3.0),
        };
        p.set(info.name, v).unwrap();
    }
    // Keep the relations of `Params::validate`.
    p.l_g1 = p.l_g1.min(p.l1);
    p.l_g2 = p.l_g2.min(p.l2);
    p.h_d = p.h_d.min(0.5 * p.l0);
    p
}

/// What the scan of one run found.
#[derive(Default, Debug)]
struct Scan {
    steps: usize,
    samples: usize,
    /// Points past a guard's surface before the event that ends their step, on the trajectory.
    missed: Vec<String>,
    /// Points breaking the friction law (stick bound, slip direction), on the trajectory.
    friction: Vec<String>,
    /// Steps whose dense output shows a crossing or a breach that the trajectory re-integrated
    /// from the step's start does not: the interpolant's error, not the detection's.
    interpolant: usize,
    /// The largest error of the dense output in such a guard, as a fraction of its scale.
    interpolant_err: f64,
    /// Steps in flight.
    flight_steps: usize,
    /// h ρ of every step (ρ the estimated spectral radius), and of the steps with a finding.
    stiffness: Vec<f64>,
    stiffness_missed: Vec<f64>,
    /// The number of the last step with a finding (steps counted from 1).
    last_finding_step: usize,
}

/// A run's findings are reported by its own failure when it fails within this many steps after
/// the last of them (the failure is where they are: a guard the detection saw but could not
/// locate, say); only the others are silent.
const AT_FAILURE: usize = 2;

/// The findings of all runs: the silent ones, and those a failure reports.
#[derive(Default)]
struct Findings {
    missed: Vec<String>,
    friction: Vec<String>,
    runs: std::collections::BTreeSet<usize>,
    at_failure: std::collections::BTreeSet<usize>,
}

impl Findings {
    /// Takes the findings of the scan of run `k` (`label`: how it ran).
    fn add(&mut self, k: usize, label: &str, r: &Run, scan: &mut Scan) {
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
fn run_scanned(p: &Params, o: &SolverOptions, span: impl Into<Span>) -> (Run, Scan) {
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
fn sequence_mismatch(a: &Run, b: &Run) -> Option<String> {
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

fn properties(n: usize, seed: u64, wide: bool) {
    let default = SolverOptions { max_steps: 400_000, ..SolverOptions::default() };
    // Another method or tolerance only measures (MODEL.md, "Choosing the integrator").
    let method = std::env::var("WIPER_PROPERTIES_METHOD").ok().map(|m| MethodName::parse(&m).expect("a method name"));
    let rtol = std::env::var("WIPER_PROPERTIES_RTOL").ok().map(|r| r.parse::<f64>().expect("an rtol"));
    let measuring = method.is_some() || rtol.is_some();
    let default = SolverOptions {
        method: method.unwrap_or(default.method),
        rtol: rtol.unwrap_or(default.rtol),
        atol: rtol.map_or(default.atol, |r| r * 0.1),
        ..default
    };
    let tighter = |k: f64| SolverOptions {
        rtol: default.rtol * k,
        atol: default.atol * k,
        max_steps: 4_000_000,
        ..default.clone()
    };
    let (tight, tightest) = (tighter(1e-2), tighter(1e-4));
    // `WIPER_PROPERTIES_ONLY=1,151`: only these draws (the others drawn and skipped), measuring.
    let only: Option<Vec<usize>> = std::env::var("WIPER_PROPERTIES_ONLY")
        .ok()
        .map(|v| v.split(',').map(|k| k.trim().parse().expect("draw numbers")).collect());
    let measuring = measuring || only.is_some();
    // Every draw first (in order, so that each run's parameters do not depend on `only`),
    // then the runs in two halves on two threads, tallied in draw order.
    let mut rng = Rng(seed);
    let draws: Vec<(usize, Params)> = (0..n)
        .map(|k| (k, draw(&mut rng, wide)))
        .filter(|(k, _)| only.as_ref().is_none_or(|o| o.contains(k)))
        .collect();
    let run_all = |d: &[(usize, Params)]| {
        let mut t = Tally::default();
        for (k, p) in d {
            one_draw(*k, p, [&default, &tight, &tightest], &mut t);
        }
        t
    };
    let (first, second) = draws.split_at(draws.len().div_ceil(2));
    let (mut t, rest) = std::thread::scope(|s| {
        let h = s.spawn(|| run_all(second));
        let t = run_all(first);
        (t, h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
    });
    t.merge(rest);
    let Tally {
        steps,
        samples,
        events,
        ran,
        interpolant,
        interpolant_err,
        by_status,
        by_status_continued,
        mut stiffness,
        stiffness_missed,
        lift_offs,
        flight_steps,
        landings,
        order,
        found,
        at_defaults,
    } = t;
    eprintln!(
        "{n} runs with {} at rtol {:e} ({by_status:?}), {steps} steps, {events} events; {samples} scan points × active guards: {} past a surface and {} friction-law breaches on the trajectory, silent, in {} runs {:?}; findings in {} runs {:?} that fail where they are; {interpolant} steps with an interpolant error (up to {interpolant_err:.1e} of a guard's scale); {ran} compared at 100× and 10,000× tighter tolerances: {} sequences differ (at the defaults vs 100× tighter: {at_defaults})",
        default.method.as_str(),
        default.rtol,
        found.missed.len(),
        found.friction.len(),
        found.runs.len(),
        found.runs,
        found.at_failure.len(),
        found.at_failure,
        order.len()
    );
    if std::env::var("WIPER_PROPERTIES_VERBOSE").is_ok() {
        stiffness.sort_by(f64::total_cmp);
        let q = |p: f64| stiffness.get(((stiffness.len() as f64 - 1.0) * p) as usize).copied().unwrap_or(f64::NAN);
        eprintln!(
            "h ρ of the steps: median {:.2}, 99% {:.2}, 99.9% {:.2}, max {:.2}; of the steps with a finding: {stiffness_missed:?}",
            q(0.5),
            q(0.99),
            q(0.999),
            q(1.0)
        );
    }
    eprintln!(
        "continued after the jump: {by_status_continued:?}, {lift_offs} lift-offs, {landings} impacts, {flight_steps} steps in flight"
    );
    if let Ok(path) = std::env::var("WIPER_PROPERTIES_DUMP") {
        std::fs::write(path, [found.missed.join("\n"), found.friction.join("\n"), order.join("\n")].join("\n"))
            .unwrap();
    }
    if measuring {
        return;
    }
    let (missed, friction) = (&found.missed, &found.friction);
    assert!(
        missed.is_empty() && friction.is_empty(),
        "{} crossings missed, {} friction-law breaches, silently, in runs {:?}, e.g.:\n{}",
        missed.len(),
        friction.len(),
        found.runs,
        [&missed[..missed.len().min(3)], &friction[..friction.len().min(3)]].concat().join("\n")
    );
    if wide {
        return;
    }
    assert_eq!(interpolant, 0, "steps with an interpolant error: the default method's interpolant is faithful here");
    assert!(
        order.len() <= DIFFER_TIGHT && at_defaults <= DIFFER_AT_DEFAULTS,
        "more sequences differ than recorded ({} > {DIFFER_TIGHT} at 100× vs 10,000× tighter, or {at_defaults} > {DIFFER_AT_DEFAULTS} at the defaults):\n{}",
        order.len(),
        order[..order.len().min(5)].join("\n")
    );
}

/// What the runs of the property test add up to.
#[derive(Default)]
struct Tally {
    steps: usize,
    samples: usize,
    events: usize,
    ran: usize,
    interpolant: usize,
    interpolant_err: f64,
    by_status: std::collections::BTreeMap<&'static str, usize>,
    by_status_continued: std::collections::BTreeMap<&'static str, usize>,
    stiffness: Vec<f64>,
    stiffness_missed: Vec<(usize, f64)>,
    lift_offs: u64,
    flight_steps: usize,
    landings: usize,
    order: Vec<String>,
    found: Findings,
    at_defaults: usize,
}

impl Tally {
    /// Adds the tally of later draws.
    fn merge(&mut self, o: Tally) {
        (self.steps, self.samples, self.events, self.ran) =
            (self.steps + o.steps, self.samples + o.samples, self.events + o.events, self.ran + o.ran);
        self.interpolant += o.interpolant;
        self.interpolant_err = self.interpolant_err.max(o.interpolant_err);
        for (k, v) in o.by_status {
            *self.by_status.entry(k).or_insert(0) += v;
        }
        for (k, v) in o.by_status_continued {
            *self.by_status_continued.entry(k).or_insert(0) += v;
        }
        self.stiffness.extend(o.stiffness);
        self.stiffness_missed.extend(o.stiffness_missed);
        (self.lift_offs, self.flight_steps, self.landings) =
            (self.lift_offs + o.lift_offs, self.flight_steps + o.flight_steps, self.landings + o.landings);
        self.order.extend(o.order);
        self.found.missed.extend(o.found.missed);
        self.found.friction.extend(o.found.friction);
        self.found.runs.extend(o.found.runs);
        self.found.at_failure.extend(o.found.at_failure);
        self.at_defaults += o.at_defaults;
    }
}

/// Draw `k` (parameters `p`) run and checked at the default, 100× and 10,000× tighter options.
fn one_draw(k: usize, p: &Params, [default, tight, tightest]: [&SolverOptions; 3], t: &mut Tally) {
    let t_end = 0.6 * p.period();
    let (r, mut scan) = run_scanned(p, default, t_end);
    let s = &r.summary;
    // 1. A status, and a reason exactly when it failed.
    let ok = match s.status {
        Status::Failed => s.error.is_some() && s.error_kind.is_some(),
        Status::Jumped => s.error.is_none() && s.t_jump == Some(s.t_reached),
        Status::NoJump => s.error.is_none() && s.t_reached == t_end,
    };
    assert!(ok && s.t_reached.is_finite(), "run {k}: {s:?}");
    let kind = s.error_kind.map_or(s.status.as_str(), |e| e.as_str());
    *t.by_status.entry(kind).or_insert(0) += 1;
    t.steps += scan.steps;
    t.stiffness.extend(scan.stiffness.iter().copied().filter(|v: &f64| v.is_finite()));
    t.stiffness_missed.extend(scan.stiffness_missed.iter().map(|&v| (k, v)));
    t.interpolant += scan.interpolant;
    t.interpolant_err = t.interpolant_err.max(scan.interpolant_err);
    t.samples += scan.samples;
    t.events += r.events.len();
    t.found.add(k, "", &r, &mut scan);
    // 6. After the lift-off (`after_jump: continue`, with restitution 0, 0.3 or 0.8): the
    // same run up to the first lift-off, bit for bit; the guards in flight (landing,
    // shoulder) scanned as in 2; every landing located on the glass; a status and a reason,
    // and whether the run ends on the glass.
    if s.status == Status::Jumped {
        let mut pc = p.clone();
        pc.restitution = [0.0, 0.0, 0.3, 0.8][k % 4];
        let (rc, mut scan_c) = run_scanned(&pc, default, Span { t_end, after_jump: AfterJump::Continue });
        let c = &rc.summary;
        assert_eq!(c.t_jump.map(f64::to_bits), s.t_jump.map(f64::to_bits), "run {k}: the first lift-off moved");
        if c.status == Status::Jumped {
            assert_eq!(c.jump_margin.map(f64::to_bits), s.jump_margin.map(f64::to_bits), "run {k}: the margin moved");
        }
        let f = c.flight.as_ref().expect("flight metrics when continuing");
        // (A run may fail at its first lift-off, where flight is not consistent either.)
        let ok = match c.status {
            Status::Failed => c.error.is_some() && f.ends_in_contact.is_none(),
            Status::Jumped => {
                c.error.is_none() && c.t_reached == t_end && f.ends_in_contact.is_some() && f.airborne_time > 0.0
            }
            Status::NoJump => false,
        };
        assert!(ok && f.lift_offs >= 1, "run {k} continued: {c:?}");
        for e in rc.events.iter().filter(|e| matches!(e.kind, EventKind::Landing | EventKind::Bounce)) {
            assert!(e.slack_iterations == 0 || e.residual < 1e-9, "run {k}: landing off the glass: {e:?}");
            t.landings += 1;
        }
        let kind = c.error_kind.map_or(c.status.as_str(), |e| e.as_str());
        *t.by_status_continued.entry(kind).or_insert(0) += 1;
        if std::env::var("WIPER_PROPERTIES_VERBOSE").is_ok() {
            eprintln!("run {k} continued (e = {}): {kind} {:?} {f:?}\n  {pc:?}", pc.restitution, c.error);
        }
        (t.lift_offs, t.flight_steps) = (t.lift_offs + f.lift_offs, t.flight_steps + scan_c.flight_steps);
        t.steps += scan_c.steps;
        t.samples += scan_c.samples;
        t.found.add(k, " (continued)", &rc, &mut scan_c);
    }
    // 4. The same t.events at 100× and 10,000× tighter tolerances (runs that complete).
    if s.status != Status::Failed {
        let (rt, mut scan_t) = run_scanned(p, tight, t_end);
        t.found.add(k, " (tight)", &rt, &mut scan_t);
        let rtt = simulate_observed(p, tightest, t_end, None, Start::Equilibrium, &mut |_| {}).unwrap();
        if rt.summary.status != Status::Failed && rtt.summary.status != Status::Failed {
            t.ran += 1;
            if let Some(m) = sequence_mismatch(&rt, &rtt) {
                t.order.push(format!("run {k}: {m}"));
            }
            if let Some(m) = sequence_mismatch(&r, &rt) {
                t.at_defaults += 1;
                if std::env::var("WIPER_PROPERTIES_VERBOSE").is_ok() {
                    eprintln!("run {k}, the defaults vs 100× tighter: {m}");
                }
            }
        }
    }
    // A jump ends the run as jumped (or, at t = 0, fails it as `initial_state`).
    let jump_ok = s.status == Status::Jumped || s.error_kind == Some(wiper_core::ErrorKind::InitialState);
    assert!(r.events.iter().all(|e| e.kind != EventKind::Jump || jump_ok), "run {k}: {s:?}");
}

#[test]
fn random_runs_keep_every_guarantee() {
    properties(80, 0x8e57_0001, false);
}

#[test]
#[ignore = "long: 600 runs over every parameter's whole range; run with --ignored"]
fn random_runs_over_the_whole_ranges_keep_every_guarantee() {
    properties(600, 0x8e57_0002, true);
}

/// Prints the parameters of run `WIPER_PROPERTIES_RUN` of the default draw (for debugging).
#[test]
#[ignore = "a debugging aid"]
fn print_a_drawn_run() {
    let Some(k) = std::env::var("WIPER_PROPERTIES_RUN").ok().and_then(|s| s.parse::<usize>().ok()) else { return };
    let mut rng = Rng(0x8e57_0001);
    let mut p = draw(&mut rng, false);
    for _ in 0..k {
        p = draw(&mut rng, false);
    }
    println!("{p:?}");
    for rtol in [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13] {
        let o = SolverOptions { rtol, atol: rtol * 0.1, max_steps: 4_000_000, ..SolverOptions::default() };
        let r = simulate_observed(&p, &o, 0.6 * p.period(), None, Start::Equilibrium, &mut |_| {}).unwrap();
        let near: Vec<String> = r
            .events
            .iter()
            .filter(|e| (1.2430..1.2470).contains(&e.t))
            .map(|e| format!("{:?} {:.6}", e.kind, e.t))
            .collect();
        println!("rtol {rtol:e}: {} events, {:?}; near 1.249: {near:?}", r.events.len(), r.summary.status);
    }
}
