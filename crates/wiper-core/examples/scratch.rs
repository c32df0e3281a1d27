use wiper_core::*;
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    for &th in &args {
        let mut p = Params::table1();
        p.theta0_deg = th;
        let t0 = std::time::Instant::now();
        let mut o = SolverOptions::default();
        if let Ok(r) = std::env::var("RTOL") {
            o.rtol = r.parse().unwrap();
        }
        let r = simulate(&p, &o, p.period(), None).unwrap();
        let s = &r.summary;
        println!(
            "theta0={th:5} {:?} t_jump={:?} y={:?} dir={:?} th/ph_jump={:?}/{:?} Nmin={:.4} Nmax={:.4} |th|max={:.1} |ph|max={:.1} s2k={} k2s={} rev={} con={} stick={:.3} drift={:.1e} res={:.1e} steps={}/{} rhs={} dual={} {:?} err={:?}",
            s.status,
            s.t_jump,
            s.y_jump,
            s.dir_jump,
            s.theta_jump_deg,
            s.phi_jump_deg,
            s.n_min,
            s.n_max,
            s.max_abs_theta_deg,
            s.max_abs_phi_deg,
            s.slip_to_stick,
            s.stick_to_slip,
            s.slip_reversals,
            s.contact_on,
            s.stick_fraction,
            s.max_stick_drift,
            s.max_event_residual,
            s.steps_accepted,
            s.steps_rejected,
            s.rhs_evals,
            s.dual_evals,
            t0.elapsed(),
            s.error
        );
    }
}
