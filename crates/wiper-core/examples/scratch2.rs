use wiper_core::*;
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let mut p = Params::table1();
    p.theta0_deg = args[0];
    let mut o = SolverOptions::default();
    if args.len() > 1 {
        o.rtol = args[1];
    }
    let r = simulate(&p, &o, p.period(), None).unwrap();
    println!("{:?} {:?} {:?}", r.summary.status, r.summary.t_jump, r.summary.error);
    for e in r.events.iter().rev().take(6).rev() {
        println!(
            "{:>10} t={:.15} {} -> {} res={:.1e} it={} tdense-t={:.1e} x={:?}",
            e.kind.as_str(),
            e.t,
            e.before,
            e.after,
            e.residual,
            e.slack_iterations,
            e.t_dense - e.t,
            e.x
        );
    }
}
