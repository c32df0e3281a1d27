//! One Table 1 round trip at θ0 (first argument, default 5°), repeated (second argument, default
//! 1): for profiling (`perf record … --example roundtrip`).
fn main() {
    let mut a = std::env::args().skip(1).map(|x| x.parse::<f64>().unwrap());
    let mut p = wiper_core::Params::table1();
    p.theta0_deg = a.next().unwrap_or(5.0);
    let n = a.next().unwrap_or(1.0) as usize;
    let t = std::time::Instant::now();
    let mut last = None;
    for _ in 0..n {
        last = Some(wiper_core::simulate(&p, &wiper_core::SolverOptions::default(), p.period(), None).unwrap().summary);
    }
    let s = last.unwrap();
    println!(
        "θ0 = {}°: {:.2} ms/run, steps {}/{}, {} RHS + {} dual, t_jump {:?}",
        p.theta0_deg,
        t.elapsed().as_secs_f64() * 1e3 / n as f64,
        s.steps_accepted,
        s.steps_rejected,
        s.rhs_evals,
        s.dual_evals,
        s.t_jump
    );
}
