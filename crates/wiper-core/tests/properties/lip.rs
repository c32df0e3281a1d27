//! The property test on a compliant lip (MODEL.md, "A compliant lip"): random lips (both laws,
//! stiffness and damping across a decade and more) on random blades, each run continued after
//! its jump through a round trip's first 0.7 (at most 200,000 steps: a run that needs more fails
//! as `too_many_steps`, a status like any other) and scanned at [`SCAN`] points of every step on
//! the dense output: no guard of the state past its surface before the event that ends the step
//! (the lip's release and the landing on its relaxing surface included; in slip the slip→stick
//! guard: the tip moving its way), N ≥ 0 on the lip, in stick |f| ≤ μ_max N, in slip f = −μ_d N;
//! every event located.

use wiper_core::events::{functions::Inputs, guard::Guard};
use wiper_core::model::blade::Model;
use wiper_core::{AfterJump, ContactLaw, MethodName, Params, SolverOptions, Span, Start, Status, StepView, Tip};

use super::PAST;
use super::common::Rng;

/// Points of the scan inside each step (fewer than the rigid runs' 24: a lip's runs take many
/// more steps).
const SCAN: usize = 8;

/// A release below this share of the lip's reference depth leaves no surface (the engine's).
const SURFACE: f64 = 1e-10;

/// A random blade on a random lip, and the method its stiffness needs.
fn draw(rng: &mut Rng, k: usize) -> (Params, SolverOptions) {
    let mut p = Params::table1();
    (p.theta0_deg, p.h_d) = (rng.range(6.0, 22.0), rng.range(3e-3, 7e-3));
    (p.mu_a, p.mu_b, p.mu_e) = (rng.range(0.1, 0.7), rng.log_range(1.0, 30.0), rng.range(0.1, 0.6));
    let n_ref = p.k0 * p.h_d;
    // The penetration under the preload, from 0.3 to 30 µm.
    let depth = rng.log_range(3e-7, 3e-5);
    if k.is_multiple_of(2) {
        p.contact = ContactLaw::KelvinVoigt;
        (p.contact_stiffness, p.contact_damping_ratio) = (n_ref / depth, rng.range(0.05, 1.0));
    } else {
        p.contact = ContactLaw::HuntCrossley;
        p.contact_exponent = rng.range(1.2, 2.0);
        (p.contact_stiffness, p.contact_dissipation) =
            (n_ref / depth.powf(p.contact_exponent), rng.log_range(0.3, 10.0));
    }
    let method = if n_ref / depth > 2e5 { MethodName::Rodas4 } else { MethodName::Tsit5 };
    (p, SolverOptions { method, max_steps: 200_000, ..SolverOptions::default() })
}

/// The findings of one run's scan: guards past their surfaces, breaches of N ≥ 0 and the friction
/// law, and the points scanned.
#[derive(Default)]
struct Found {
    past: Vec<String>,
    law: Vec<String>,
    points: usize,
}

/// Runs `p` and scans it (see the module docs).
fn scanned(p: &Params, o: &SolverOptions) -> (wiper_core::Run, Found) {
    let m = Model::new(p);
    let lip = m.lip.expect("a lip");
    let scale_n = p.k0 * p.h_d;
    let mut found = Found::default();
    // Where the tip last left the lip pressed in: (when, how deep, the lip's relaxation).
    let mut left: Option<(f64, f64, f64)> = None;
    let mut on_lip_before = true;
    let mut observe = |v: &StepView<'_>| {
        let Some(zf) = v.flight else { return };
        let on_lip = !v.mode.tip.is_flight();
        if !on_lip && on_lip_before {
            let z = zf(v.t0);
            let rw = m.flight_rows(v.mode.contact, m.holder(v.t0), &z);
            let u = wiper_core::numeric::linalg::solve3(rw.m, rw.g).expect("regular");
            let w_nn: f64 = (0..3).map(|i| rw.g[i] * u[i]).sum();
            left = (-rw.gap > SURFACE * lip.depth_ref).then_some((v.t0, -rw.gap, lip.relaxation(w_nn)));
        }
        if on_lip {
            left = None;
        }
        on_lip_before = on_lip;
        if v.t1 == v.t0 {
            return;
        }
        let t_stop = v.t_dense.map_or(v.t1, |t| t.min(v.t1));
        for j in 1..=SCAN {
            let t = if j == SCAN && v.event.is_none() {
                v.t1
            } else {
                v.t0 + j as f64 / (SCAN + 1) as f64 * (t_stop - v.t0)
            };
            let z = zf(t);
            let Ok(e) = m.lip_eval(v.mode, t, &z) else { continue };
            found.points += 1;
            let inputs = if on_lip {
                Inputs {
                    theta: z[0],
                    theta0: m.attack_angle(t),
                    v3d: e.v3d,
                    forces: Some((e.n, e.f)),
                    gap: e.gap,
                    lift: Some(e.release),
                }
            } else {
                let surface = left.map_or(0.0, |(t_left, depth, relax)| lip.surface(depth, t - t_left, relax));
                Inputs {
                    theta: z[0],
                    theta0: m.attack_angle(t),
                    v3d: 0.0,
                    forces: None,
                    gap: e.gap + surface,
                    lift: None,
                }
            };
            for &g in Guard::active(v.mode).as_slice() {
                let sc = g.scale(&m);
                let band = v.armed.filter(|a| a.guard == g).map_or(0.0, |a| a.band / sc);
                let r = g.value(&m, v.mode, &inputs) / sc;
                if r > PAST + band {
                    found
                        .past
                        .push(format!("{g:?} = {r:e} of its scale at t = {t} in {} (step {}..{})", v.mode, v.t0, v.t1));
                }
            }
            match v.mode.tip {
                Tip::Flight => {}
                _ if e.n < -PAST * scale_n => found.law.push(format!("N = {:e} at t = {t} in {}", e.n, v.mode)),
                Tip::Stick { .. } if e.f.abs() > m.mu_max * e.n * (1.0 + PAST) + PAST * scale_n => {
                    found.law.push(format!("stick |f| = {:e} > μ_max N = {:e} at t = {t}", e.f.abs(), m.mu_max * e.n))
                }
                Tip::Slip { dir } => {
                    let d = f64::from(dir);
                    let mu_d = d * (p.mu_a * (-p.mu_b * d * e.v3d).exp() + p.mu_e);
                    if (e.f + mu_d * e.n).abs() > 1e-12 * e.n.abs() {
                        found.law.push(format!("slip f = {:e}, μ_d N = {:e} at t = {t}", e.f, mu_d * e.n));
                    }
                }
                _ => {}
            }
        }
    };
    let span = Span { t_end: 0.7 * p.period(), after_jump: AfterJump::Continue };
    let r = wiper_core::simulate_observed(p, o, span, None, Start::Equilibrium, &mut observe).unwrap();
    (r, found)
}

#[test]
fn random_lips_keep_every_guarantee() {
    let mut rng = Rng(0x11b5_0001);
    let (mut points, mut lift_offs, mut statuses) = (0, 0, std::collections::BTreeMap::new());
    for k in 0..12 {
        let (p, o) = draw(&mut rng, k);
        let clock = std::time::Instant::now();
        let (r, found) = scanned(&p, &o);
        let secs = clock.elapsed().as_secs_f64();
        eprintln!(
            "draw {k}: {} {:?} {} steps {secs:.1} s",
            p.contact.as_str(),
            r.summary.status,
            r.summary.steps_accepted
        );
        let s = &r.summary;
        let label = format!("draw {k} ({}, k = {:e}, {})", p.contact.as_str(), p.contact_stiffness, o.method.as_str());
        assert!(
            found.past.is_empty(),
            "{label}: {} points past a surface, e.g. {:?}",
            found.past.len(),
            &found.past[..found.past.len().min(3)]
        );
        assert!(
            found.law.is_empty(),
            "{label}: {} breaches, e.g. {:?}",
            found.law.len(),
            &found.law[..found.law.len().min(3)]
        );
        assert!(s.status != Status::Failed || s.error.is_some(), "{label}: {s:?}");
        assert!(s.max_event_residual < 1e-9, "{label}: an event off its surface by {:e}", s.max_event_residual);
        assert!(r.trace.is_empty());
        points += found.points;
        lift_offs += s.flight.as_ref().map_or(0, |f| f.lift_offs);
        *statuses.entry(s.error_kind.map_or(s.status.as_str(), |e| e.as_str())).or_insert(0) += 1;
    }
    eprintln!("12 lips: {statuses:?}, {lift_offs} lift-offs, {points} points scanned");
    assert!(lift_offs > 12, "the draws leave the lip: {lift_offs} lift-offs");
}
