//! What the draws of the property test add up to, and one draw run and checked.

use wiper_core::{AfterJump, EventKind, Params, SolverOptions, Span, Start, Status, simulate_observed};

use super::scan::{Findings, run_scanned, sequence_mismatch};

/// What the runs of the property test add up to.
#[derive(Default)]
pub struct Tally {
    pub steps: usize,
    pub samples: usize,
    pub events: usize,
    pub ran: usize,
    pub interpolant: usize,
    pub interpolant_err: f64,
    pub by_status: std::collections::BTreeMap<&'static str, usize>,
    pub by_status_continued: std::collections::BTreeMap<&'static str, usize>,
    pub stiffness: Vec<f64>,
    pub stiffness_missed: Vec<(usize, f64)>,
    pub lift_offs: u64,
    pub flight_steps: usize,
    pub landings: usize,
    pub order: Vec<String>,
    pub found: Findings,
    pub at_defaults: usize,
}

impl Tally {
    /// Adds the tally of later draws.
    pub fn merge(&mut self, o: Tally) {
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
pub fn one_draw(k: usize, p: &Params, [default, tight, tightest]: [&SolverOptions; 3], t: &mut Tally) {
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
