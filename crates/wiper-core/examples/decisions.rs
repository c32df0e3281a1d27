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

fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let runs = a.first().copied().unwrap_or(2.0) as usize;
    let zeta = a.get(1).copied().unwrap_or(Params::table1().contact_damping_ratio);
    let cases: Vec<(f64, f64)> = vec![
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
        let span = Span { t_end: p.period(), after_jump: AfterJump::Continue };
        let rigid = simulate(&p, &SolverOptions::default(), span, None).unwrap();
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
        // The rigid states at the probes' starts and ends, from the run's dense output.
        let model = Model::new(&p);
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
                        let z = f(t);
                        d.apex = d.apex.max(model.flight_rows(v.mode.contact, model.holder(t), &z).gap);
                    }
                }
                if d.end >= v.t0 && d.end < v.t1 && d.rigid_after.is_none() {
                    d.rigid_after = Some(v.mode.tip);
                    d.rigid_gap = v.flight.map_or(0.0, |f| {
                        let z = f(d.end);
                        model.flight_rows(v.mode.contact, model.holder(d.end), &z).gap
                    });
                }
            }
        };
        let again = simulate_observed(&p, &SolverOptions::default(), span, None, Start::Equilibrium, &mut obs).unwrap();
        assert_eq!(again.events.len(), rigid.events.len());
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
        let (mut agree, mut total, mut unresolved, mut jams) = ([0usize; 4], [0usize; 4], [0usize; 4], [0usize; 4]);
        let mut same_gap = [0usize; 4];
        // The gap extrapolated to k → ∞ from 1e8 and 1e9 at the rate 1/√k (tests/lip.rs): as
        // high as the rigid tip's, of how many in flight both.
        let (mut extrapolated, mut both_flying) = (0usize, 0usize);
        for d in &decisions {
            let (Some(z), Some(rigid_after)) = (d.z, d.rigid_after) else { continue };
            // How near Painlevé's singularity the tip slides at the probe's start.
            let near_singular = {
                let contact = Contact::of(z[0] + model.attack_angle(d.start), model.theta_c);
                let rw = model.flight_rows(contact, model.holder(d.start), &z);
                let un = wiper_core::numeric::linalg::solve3(rw.m, rw.g).unwrap();
                let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                let (wnn, wnt) = (dot(&rw.g, &un), dot(&rw.tng, &un));
                let sigma = rw.v3d.signum();
                let mu = wiper_core::model::friction::mu_dynamic(&p, if sigma > 0.0 { 1 } else { -1 }, rw.v3d).abs();
                (wnn - sigma * mu * wnt).abs() < NEAR_SINGULAR * wnn
            };
            let mut line =
                format!("{:.6} {:>7}: rigid {:>6} {:+.2e}", d.t, d.kind.as_str(), tip_class(rigid_after), d.rigid_gap);
            let mut gaps = [f64::NAN; 4];
            for (i, k) in STIFFNESSES.into_iter().enumerate() {
                let mut q = p.clone();
                q.contact = ContactLaw::KelvinVoigt;
                q.contact_stiffness = k;
                q.contact_damping_ratio = zeta;
                // On the glass: sink the tip into the lip by the depth that carries the rigid N.
                let mut z = z;
                let tip = if d.glass {
                    rigid_tip_before(&again, d.start).unwrap_or(Tip::Stick { alpha: 0.0 })
                } else {
                    Tip::Flight
                };
                if d.glass {
                    let n = rigid_n(&model, tip, d.start, &z);
                    z[4] += n / k / model.c0;
                }
                let o = SolverOptions { method: MethodName::Rodas4, ..SolverOptions::default() };
                // The lip's state at the probe's end, from the dense output of the step that holds it.
                let lip_model = Model::new(&q);
                let mut end: Option<(Tip, f64)> = None;
                let mut at_end = |v: &StepView<'_>| {
                    if d.end > v.t0 && d.end <= v.t1 {
                        let z = v.flight.map_or_else(|| lip_model.lift(d.end, &(v.dense)(d.end)), |f| f(d.end));
                        end = Some((v.mode.tip, lip_model.flight_rows(v.mode.contact, lip_model.holder(d.end), &z).gap));
                    }
                };
                let span = Span { t_end: d.end, after_jump: AfterJump::Continue };
                let r = simulate_observed(&q, &o, span, None, Start::At { t: d.start, z, tip }, &mut at_end);
                let mut gap = f64::NAN;
                let after = match r {
                    Ok(r) if r.summary.status != Status::Failed => {
                        let (tip, g) = end.expect("a step holds the probe's end");
                        gap = g;
                        tip_class(tip)
                    }
                    Ok(r) => {
                        eprintln!("  failed: {:?}", r.summary.error);
                        "failed"
                    }
                    Err(e) => {
                        eprintln!("  {e}");
                        "error"
                    }
                };
                // A rigid flight lower than ten times the lip's indentation under the preload is not
                // resolved by the lip of that stiffness: counted apart.
                let depth = p.k0 * p.h_d / k;
                let resolved = tip_class(rigid_after) != "flight" || d.apex > 10.0 * depth;
                let ok = (after == "flight") == (tip_class(rigid_after) == "flight");
                // In flight both: as high as the rigid tip (a rebound is not a lift-off from rest).
                let close = after != "flight"
                    || (gap - d.rigid_gap).abs() <= GAP_SHARE * gap.abs().max(d.rigid_gap.abs()) + 10.0 * depth;
                if !resolved {
                    unresolved[i] += 1;
                } else {
                    total[i] += 1;
                    agree[i] += usize::from(ok);
                    same_gap[i] += usize::from(ok && close);
                    gaps[i] = if after == "flight" { gap } else { f64::NAN };
                    jams[i] += usize::from(!ok && near_singular);
                }
                line.push_str(&format!(" | k {k:.0e}: {after:>6} {gap:+.2e}{}", if !ok { " ✗" } else if !close { " ≠" } else { "" }));
            }
            if tip_class(rigid_after) == "flight" && gaps[2].is_finite() && gaps[3].is_finite() {
                let limit = gaps[3] - (gaps[2] - gaps[3]) / (10f64.sqrt() - 1.0);
                both_flying += 1;
                let near = (limit - d.rigid_gap).abs() <= GAP_SHARE * limit.abs().max(d.rigid_gap.abs());
                extrapolated += usize::from(near);
                line.push_str(&format!(" | ∞: {limit:+.2e}{}", if near { "" } else { " ≠" }));
            }
            if std::env::var("VERBOSE").is_ok() || line.contains('✗') || line.contains('≠') {
                println!("{line}");
            }
        }
        println!(
            "# agreement (on or off the glass) with the rigid rule at k = 1e6, 1e7, 1e8, 1e9: {agree:?}, and in the gap too {same_gap:?}, of {total:?} resolved; the gap extrapolated from 1e8 and 1e9: {extrapolated} of {both_flying} ({unresolved:?} flights lower than 10 indentations not counted; of the disagreements {jams:?} near Painlevé's singularity)"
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
