//! t_jump and θ0 at the jump as the attack-angle swing shrinks: `cargo run --release -p
//! wiper-core --example profile_scan -- [theta0] [h_d]`.
use wiper_core::{Params, SolverOptions, simulate};

fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let mut p = Params::table1();
    p.theta0_deg = a.first().copied().unwrap_or(10.0);
    p.h_d = a.get(1).copied().unwrap_or(0.005);
    for swing in [0.0, 10.0, 1.0, 0.1, 0.01, 0.001, 1e-4, -1e-4, -10.0] {
        p.theta0_swing_deg = swing;
        let s = simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary;
        println!(
            "swing {swing:>8}: {:8} t_jump {:?} theta0_jump {:?} margin {:?} steps {}",
            s.status.as_str(),
            s.t_jump,
            s.theta0_jump_deg,
            s.jump_margin,
            s.steps_accepted
        );
    }
}
