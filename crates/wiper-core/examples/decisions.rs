//! What a stiff lip does where the rigid rules decide (MODEL.md, "What the stiff limit decides"):
//! every landing and lift-off of rigid continued runs, each taken up on a Kelvin-Voigt lip from
//! the rigid state just before it, for a sequence of stiffnesses at a fixed damping ratio, and the
//! tip's state a little later compared with the rigid run's.
//! Run: `cargo run --release -p wiper-core --example decisions -- [RUNS [ZETA]]`.
use wiper_core::model::blade::Model;
use wiper_core::model::lip::ContactLaw;
use wiper_core::*;

/// A decision whose sliding tip has |w_NN − σ μ_d w_NT| below this share of w_NN is near
/// Painlevé's singularity, where the lip's normal time scale 1/√(k |D|) is no longer short
/// (the dynamic jam of Génot & Brogliato): the limit is reached only at far higher stiffness.
const NEAR_SINGULAR: f64 = 0.05;

/// Two tips off the glass at the probe's end are as high as each other within this share of the
/// higher gap (and ten of the lip's indentations under the preload).
const GAP_SHARE: f64 = 0.25;

/// The lips each decision is taken up on (N/m).
const STIFFNESSES: [f64; 4] = [1e6, 1e7, 1e8, 1e9];

/// A decision of a rigid run: when, what, and the rigid state at its probe's start and end.
struct Decision {
    t: f64,
    kind: EventKind,
    start: f64,
    z: Option<[f64; 6]>,
    glass: bool,
    end: f64,
    rigid_after: Option<Tip>,
    rigid_gap: f64,
    /// The largest gap of the rigid run from the decision to the probe's end (m).
    apex: f64,
}

fn tip_class(t: Tip) -> &'static str {
    match t {
        Tip::Flight => "flight",
        Tip::Stick { .. } => "stick",
        Tip::Slip { dir } if dir > 0 => "slip+",
        Tip::Slip { .. } => "slip-",
    }
}

/// The rigid continued run of `p`, and its decisions with the rigid states at their probes'
/// starts and ends (from the run's dense output).
fn rigid_decisions(p: &Params) -> (Run, Vec<Decision>) {
    let span = Span { t_end: p.period(), after_jump: AfterJump::Continue };
    let rigid = simulate(p, &SolverOptions::default(), span, None).unwrap();
    let evs: Vec<&Event> = rigid
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Jump | EventKind::Landing | EventKind::Bounce))
        .collect();
    let mut decisions: Vec<Decision> = evs
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let prev = if i > 0 { evs[i - 1].t } else { 0.0 };
            let next = evs.get(i + 1).map_or(p.period(), |n| n.t);
            Decision {
                t: e.t,
                kind: e.kind,
                start: e.t - (1e-4f64).min(0.5 * (e.t - prev)),
                z: None,
                glass: false,
                end: e.t + (2e-4f64).min(0.5 * (next - e.t)),
                rigid_after: None,
                rigid_gap: 0.0,
                apex: 0.0,
            }
        })
        .collect();
    let model = Model::new(p);
    let gap_at = |v: &StepView<'_>, f: &dyn Fn(f64) -> [f64; 6], t: f64| {
        model.flight_rows(v.mode.contact, model.holder(t), &f(t)).gap
    };
    let mut obs = |v: &StepView<'_>| {
        for d in decisions.iter_mut() {
            if d.start >= v.t0 && d.start < v.t1 && d.z.is_none() {
                (d.z, d.glass) = match v.flight {
                    Some(f) => (Some(f(d.start)), false),
                    None => (Some(model.lift(d.start, &(v.dense)(d.start))), true),
                };
            }
            if let Some(f) = v.flight
                && v.t1 > d.t
                && v.t0 < d.end
            {
                for j in 0..=8 {
                    let t = (v.t0.max(d.t) + (v.t1.min(d.end) - v.t0.max(d.t)) * j as f64 / 8.0).min(v.t1);
                    d.apex = d.apex.max(gap_at(v, f, t));
                }
            }
            if d.end >= v.t0 && d.end < v.t1 && d.rigid_after.is_none() {
                d.rigid_after = Some(v.mode.tip);
                d.rigid_gap = v.flight.map_or(0.0, |f| gap_at(v, f, d.end));
            }
        }
    };
    let again = simulate_observed(p, &SolverOptions::default(), span, None, Start::Equilibrium, &mut obs).unwrap();
    assert_eq!(again.events.len(), rigid.events.len());
    (rigid, decisions)
}

/// Whether the tip at (t, z) slides within [`NEAR_SINGULAR`] of Painlevé's singularity.
fn near_singular(model: &Model, t: f64, z: &[f64; 6]) -> bool {
    let contact = Contact::of(z[0] + model.attack_angle(t), model.theta_c);
    let rw = model.flight_rows(contact, model.holder(t), z);
    let un = wiper_core::numeric::linalg::solve3(rw.m, rw.g).unwrap();
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (wnn, wnt) = (dot(&rw.g, &un), dot(&rw.tng, &un));
    let sigma = rw.v3d.signum();
    let mu = wiper_core::model::friction::mu_dynamic(&model.p, if sigma > 0.0 { 1 } else { -1 }, rw.v3d).abs();
    (wnn - sigma * mu * wnt).abs() < NEAR_SINGULAR * wnn
}

/// Decision `d` of the rigid run `rigid` (of `p`) taken up on a Kelvin-Voigt lip of stiffness
/// `k`: the lip's tip state and gap at the probe's end, from the dense output of the step that
/// holds it ("failed" and NaN where the probe fails).
fn probe(p: &Params, rigid: &Run, d: &Decision, z: [f64; 6], k: f64) -> (&'static str, f64) {
    let mut q = p.clone();
    (q.contact, q.contact_stiffness) = (ContactLaw::KelvinVoigt, k);
    let model = Model::new(p);
    // On the glass: sink the tip into the lip by the depth that carries the rigid N.
    let mut z = z;
    let tip = if d.glass { rigid_tip_before(rigid, d.start).unwrap_or(Tip::Stick { alpha: 0.0 }) } else { Tip::Flight };
    if d.glass {
        z[4] += rigid_n(&model, tip, d.start, &z) / k / model.c0;
    }
    let o = SolverOptions { method: MethodName::Rodas4, ..SolverOptions::default() };
    let lip = Model::new(&q);
    let mut end: Option<(Tip, f64)> = None;
    let mut at_end = |v: &StepView<'_>| {
        if d.end > v.t0 && d.end <= v.t1 {
            let z = v.flight.map_or_else(|| lip.lift(d.end, &(v.dense)(d.end)), |f| f(d.end));
            end = Some((v.mode.tip, lip.flight_rows(v.mode.contact, lip.holder(d.end), &z).gap));
        }
    };
    let span = Span { t_end: d.end, after_jump: AfterJump::Continue };
    match simulate_observed(&q, &o, span, None, Start::At { t: d.start, z, tip }, &mut at_end) {
        Ok(r) if r.summary.status != Status::Failed => {
            let (tip, gap) = end.expect("a step holds the probe's end");
            (tip_class(tip), gap)
        }
        Ok(r) => {
            eprintln!("  failed: {:?}", r.summary.error);
            ("failed", f64::NAN)
        }
        Err(e) => {
            eprintln!("  {e}");
            ("error", f64::NAN)
        }
    }
}

/// The agreement of one run's decisions with the lips, by stiffness.
#[derive(Default)]
struct Tally {
    agree: [usize; 4],
    same_gap: [usize; 4],
    total: [usize; 4],
    unresolved: [usize; 4],
    near_singular: [usize; 4],
    /// The gap extrapolated to k → ∞ from 1e8 and 1e9 at the rate 1/√k (tests/lip.rs) as high
    /// as the rigid tip's, of how many decisions the rigid tip and both lips fly.
    extrapolated: usize,
    both_flying: usize,
}

/// Decision `d` against the lips: tallied into `t`, and its line (printed where it differs).
fn compare(p: &Params, rigid: &Run, d: &Decision, t: &mut Tally) {
    let (Some(z), Some(rigid_after)) = (d.z, d.rigid_after) else { return };
    let singular = near_singular(&Model::new(p), d.start, &z);
    let rigid_flies = tip_class(rigid_after) == "flight";
    let mut line =
        format!("{:.6} {:>7}: rigid {:>6} {:+.2e}", d.t, d.kind.as_str(), tip_class(rigid_after), d.rigid_gap);
    let mut gaps = [f64::NAN; 4];
    for (i, k) in STIFFNESSES.into_iter().enumerate() {
        let (after, gap) = probe(p, rigid, d, z, k);
        // A rigid flight lower than ten of the lip's indentations under the preload is not
        // resolved by a lip of that stiffness: counted apart.
        let depth = p.k0 * p.h_d / k;
        let ok = (after == "flight") == rigid_flies;
        // In flight both: as high as the rigid tip (a rebound is not a lift-off from rest).
        let close = after != "flight"
            || (gap - d.rigid_gap).abs() <= GAP_SHARE * gap.abs().max(d.rigid_gap.abs()) + 10.0 * depth;
        if rigid_flies && d.apex <= 10.0 * depth {
            t.unresolved[i] += 1;
        } else {
            t.total[i] += 1;
            t.agree[i] += usize::from(ok);
            t.same_gap[i] += usize::from(ok && close);
            t.near_singular[i] += usize::from(!ok && singular);
            gaps[i] = if after == "flight" { gap } else { f64::NAN };
        }
        line.push_str(&format!(
            " | k {k:.0e}: {after:>6} {gap:+.2e}{}",
            if !ok {
                " ✗"
            } else if !close {
                " ≠"
            } else {
                ""
            }
        ));
    }
    if rigid_flies && gaps[2].is_finite() && gaps[3].is_finite() {
        let limit = gaps[3] - (gaps[2] - gaps[3]) / (10f64.sqrt() - 1.0);
        let near = (limit - d.rigid_gap).abs() <= GAP_SHARE * limit.abs().max(d.rigid_gap.abs());
        t.both_flying += 1;
        t.extrapolated += usize::from(near);
        line.push_str(&format!(" | ∞: {limit:+.2e}{}", if near { "" } else { " ≠" }));
    }
    if std::env::var("VERBOSE").is_ok() || line.contains('✗') || line.contains('≠') {
        println!("{line}");
    }
}

fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let runs = a.first().copied().unwrap_or(2.0) as usize;
    let zeta = a.get(1).copied().unwrap_or(Params::table1().contact_damping_ratio);
    let cases: [(f64, f64); 12] = [
        (10.0, 0.005),
        (12.0, 0.004),
        (14.0, 0.005),
        (9.5, 0.006),
        (16.0, 0.003),
        (11.0, 0.0055),
        (13.0, 0.0045),
        (15.0, 0.006),
        (18.0, 0.004),
        (20.0, 0.005),
        (9.0, 0.005),
        (17.0, 0.0035),
    ];
    for &(theta0, h_d) in cases.iter().take(runs) {
        let mut p = Params::table1();
        (p.theta0_deg, p.h_d, p.contact_damping_ratio) = (theta0, h_d, zeta);
        if std::env::var("STRONGE").is_err() {
            p.contact = ContactLaw::StiffLimit;
        }
        let (rigid, decisions) = rigid_decisions(&p);
        let f = rigid.summary.flight.clone().unwrap_or_default();
        println!(
            "# θ0 = {theta0}°, h_d = {h_d}: {} decisions ({} lift-offs, {} without collision, {} indeterminate, {} inconsistent; {:?})",
            decisions.len(),
            f.lift_offs,
            f.without_collision,
            f.indeterminate,
            f.inconsistent,
            rigid.summary.error
        );
        let mut t = Tally::default();
        for d in &decisions {
            compare(&p, &rigid, d, &mut t);
        }
        println!(
            "# agreement (on or off the glass) with the rigid rule at k = 1e6, 1e7, 1e8, 1e9: {:?}, and in the gap too {:?}, of {:?} resolved; the gap extrapolated from 1e8 and 1e9: {} of {} ({:?} flights lower than 10 indentations not counted; of the disagreements {:?} near Painlevé's singularity)",
            t.agree, t.same_gap, t.total, t.extrapolated, t.both_flying, t.unresolved, t.near_singular
        );
    }
}

/// The rigid N at (t, z) on the glass with the tip in state `tip`.
fn rigid_n(m: &Model, tip: Tip, t: f64, z: &[f64; 6]) -> f64 {
    let x = [z[0], z[1], z[2], z[3]];
    let contact = Contact::of(x[0] + m.attack_angle(t), m.theta_c);
    let tip = match tip {
        Tip::Stick { .. } => Tip::Stick { alpha: m.rows(contact, t, &x).tip.v3 },
        t => t,
    };
    m.eval(Mode { tip, contact }, t, &x).map_or(0.0, |e| e.n)
}

/// The tip's state of the rigid run at t (from its events).
fn rigid_tip_before(r: &Run, t: f64) -> Option<Tip> {
    r.events.iter().rev().find(|e| e.t <= t).map(|e| e.after.tip)
}
