//! Prints how the jump outcome depends on the values the paper does not give (θ_c, β1, β2)
//! and on the tolerances: the figures quoted in MODEL.md. Run: cargo run --release --example sensitivity
use wiper_core::*;

fn line(label: &str, p: &Params, o: &SolverOptions) {
    let s = simulate(p, o, p.period(), None).unwrap().summary;
    println!(
        "{label:<28} θ0={:>4}°  {:<8} t_jump={:<22} θ,φ at jump={:?}",
        p.theta0_deg,
        s.status.as_str(),
        s.t_jump.map_or("-".into(), |t| format!("{t:.9}")),
        s.theta_jump_deg.zip(s.phi_jump_deg).map(|(a, b)| (format!("{a:.2}"), format!("{b:.2}")))
    );
}

fn main() {
    let o = SolverOptions::default();
    for tc in [10.0, 15.0, 20.0, 25.0] {
        for th in [0.0, 5.0, 10.0] {
            let mut p = Params::table1();
            p.theta_c_deg = tc;
            p.theta0_deg = th;
            line(&format!("theta_c_deg = {tc}"), &p, &o);
        }
    }
    for (b1, b2) in [(0.001, 0.001), (0.1, 0.1), (1.0, 1.0)] {
        let mut p = Params::table1();
        p.theta0_deg = 10.0;
        p.beta1 = b1;
        p.beta2 = b2;
        line(&format!("beta1, beta2 = {b1}, {b2}"), &p, &o);
    }
    for (r, a) in [(1e-5, 1e-7), (1e-6, 1e-8), (1e-7, 1e-9), (1e-8, 1e-10), (1e-10, 1e-12)] {
        let mut p = Params::table1();
        p.theta0_deg = 10.0;
        line(&format!("rtol, atol = {r:e}, {a:e}"), &p, &SolverOptions { rtol: r, atol: a, ..o.clone() });
    }
    // The initial state: the equilibrium angles perturbed by δ (rad), still stuck at rest.
    let mut p = Params::table1();
    p.theta0_deg = 10.0;
    let eq = wiper_core::model::equilibrium::press(&p).unwrap();
    for d in [0.0, 1e-9, 1e-6, 1e-3, 1e-2] {
        let start = Start::Stuck { theta: eq.theta + d, phi: eq.phi + d };
        let s = simulate_from(&p, &o, p.period(), None, start).unwrap().summary;
        println!("initial angles + {d:e} rad      θ0=  10°  {:<8} t_jump={:?}", s.status.as_str(), s.t_jump);
    }
    for th in [6.0, 7.0, 8.0, 9.0] {
        let mut p = Params::table1();
        p.theta0_deg = th;
        line("onset", &p, &o);
    }
}
