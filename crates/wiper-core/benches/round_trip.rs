//! One Table 1 round trip (2.5 s) at θ0 = 5° (no jump) and 10° (jump at 1.708 s), at the default
//! tolerances and 100× tighter, at 10° continued after the jump, and at 5° with each method at the tolerances of the
//! work-precision study (MODEL.md, "Choosing the integrator"), side by side in one process. Run:
//! `cargo bench -p wiper-core --bench round_trip`. Work counts are printed first.
use wiper_core::{AfterJump, MethodName, Params, SolverOptions, Span, simulate};

fn setup(theta0: f64, tight: bool) -> (Params, SolverOptions) {
    let mut p = Params::table1();
    p.theta0_deg = theta0;
    let d = SolverOptions::default();
    let o = if tight { SolverOptions { rtol: d.rtol * 1e-2, atol: d.atol * 1e-2, ..d } } else { d };
    (p, o)
}

fn main() {
    for (th, tight) in [(5.0, false), (10.0, false), (5.0, true), (10.0, true)] {
        let (p, o) = setup(th, tight);
        let s = simulate(&p, &o, p.period(), None).unwrap().summary;
        println!(
            "theta0 = {th:>4}°, rtol = {:e}: {} (t_jump {:?}), {} steps accepted, {} rejected, {} RHS + {} dual evaluations, {} events",
            o.rtol,
            s.status.as_str(),
            s.t_jump,
            s.steps_accepted,
            s.steps_rejected,
            s.rhs_evals,
            s.dual_evals,
            s.slip_to_stick + s.stick_to_slip + s.contact_on + s.contact_off + s.slip_reversals
        );
    }
    divan::main();
}

/// Each method at a tolerance of the study: `method:rtol`, atol = rtol/10.
const METHODS: &[&str] = &["tsit5:1e-8", "dp5:1e-6", "dp5:1e-8", "vern6:1e-7", "dop853:1e-7"];

#[divan::bench(args = METHODS, sample_count = 10)]
fn round_trip_5deg_by_method(b: divan::Bencher, which: &str) {
    let (m, r) = which.split_once(':').unwrap();
    let (p, d) = setup(5.0, false);
    let rtol: f64 = r.parse().unwrap();
    let o = SolverOptions { method: MethodName::parse(m).unwrap(), rtol, atol: rtol * 0.1, ..d };
    b.bench(|| simulate(&p, &o, p.period(), None).unwrap().summary);
}

#[divan::bench(args = [5.0, 10.0], sample_count = 20)]
fn round_trip_default(theta0: f64) -> wiper_core::Summary {
    let (p, o) = setup(theta0, false);
    simulate(&p, &o, p.period(), None).unwrap().summary
}

/// The round trip continued after the jump (`after_jump: continue`, restitution 0): at 10° the
/// blade jumps at 1.708 s and chatters until the stroke's end.
#[divan::bench(args = [10.0], sample_count = 20)]
fn round_trip_continued(theta0: f64) -> wiper_core::Summary {
    let (p, o) = setup(theta0, false);
    simulate(&p, &o, Span { t_end: p.period(), after_jump: AfterJump::Continue }, None).unwrap().summary
}

#[divan::bench(args = [5.0, 10.0], sample_count = 10)]
fn round_trip_tight_100x(theta0: f64) -> wiper_core::Summary {
    let (p, o) = setup(theta0, true);
    simulate(&p, &o, p.period(), None).unwrap().summary
}
