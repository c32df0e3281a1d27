//! Prints the jump margin along θ0 across an onset (h_d = 5 mm by default): `cargo run --release
//! -p wiper-core --example margin_scan -- [h_d] [from] [to] [n]`.
use wiper_core::{Params, SolverOptions, simulate};

fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let (h_d, from, to, n) = (
        a.first().copied().unwrap_or(0.005),
        a.get(1).copied().unwrap_or(8.8),
        a.get(2).copied().unwrap_or(9.0),
        a.get(3).copied().unwrap_or(21.0) as usize,
    );
    let mut p = Params::table1();
    p.h_d = h_d;
    for k in 0..n {
        p.theta0_deg = from + (to - from) * k as f64 / (n - 1) as f64;
        let s = simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary;
        println!(
            "{:.6} {:8} margin {:?} n_min {:.6e} t_jump {:?}",
            p.theta0_deg,
            s.status.as_str(),
            s.jump_margin,
            s.n_min,
            s.t_jump
        );
    }
}
