use wiper_core::*;
fn main() {
    let rtol: f64 = std::env::args().nth(1).map(|a| a.parse().unwrap()).unwrap_or(1e-6);
    for th in [5.0, 10.0] {
        let mut p = Params::table1();
        p.theta0_deg = th;
        let atol: f64 = std::env::args().nth(2).map(|a| a.parse().unwrap()).unwrap_or(1e-10);
        let o = SolverOptions { rtol, atol, ..Default::default() };
        let mut best = f64::INFINITY;
        let mut s = None;
        for _ in 0..15 {
            let t0 = std::time::Instant::now();
            let r = simulate(&p, &o, p.period(), None).unwrap();
            best = best.min(t0.elapsed().as_secs_f64());
            s = Some(r.summary);
        }
        let s = s.unwrap();
        println!(
            "theta0={th} min {:.2} ms steps {}/{} rhs {} dual {} t_jump {:?}",
            best * 1e3,
            s.steps_accepted,
            s.steps_rejected,
            s.rhs_evals,
            s.dual_evals,
            s.t_jump
        );
    }
}
