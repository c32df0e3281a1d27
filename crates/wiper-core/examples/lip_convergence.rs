//! Convergence of a Kelvin-Voigt lip to rigid glass as its stiffness grows (MODEL.md, "A compliant
//! lip"): for Table 1 and five other points, t_jump and N(t) before the first lift-off (at the
//! trace's points from 1 ms on, every 1 ms) on the lip (RODAS4) against the rigid run, for
//! k = 1e3 … 1e9 N/m. Prints one line per point and stiffness.
//! Run: `cargo run --release -p wiper-core --example lip_convergence`.
use wiper_core::model::lip::ContactLaw;
use wiper_core::*;

fn main() {
    let points: [(&str, f64, f64, f64, f64); 6] = [
        ("Table 1, 10°", 10.0, 0.005, 0.4, 5.0),
        ("5° (no jump)", 5.0, 0.005, 0.4, 5.0),
        ("15°", 15.0, 0.005, 0.4, 5.0),
        ("12°, h_d 4 mm", 12.0, 0.004, 0.4, 5.0),
        ("10°, h_d 6 mm", 10.0, 0.006, 0.4, 5.0),
        ("9°, B 10", 9.0, 0.005, 0.4, 10.0),
    ];
    let dt = 1e-3;
    for (label, theta0, h_d, a, b) in points {
        let mut p = Params::table1();
        (p.theta0_deg, p.h_d, p.mu_a, p.mu_b) = (theta0, h_d, a, b);
        let o = SolverOptions::default();
        let rigid = simulate(&p, &o, p.period(), Some(dt)).unwrap();
        let t_stop = rigid.summary.t_jump.unwrap_or(p.period());
        println!("# {label}: rigid {} t_jump {:?}", rigid.summary.status.as_str(), rigid.summary.t_jump);
        for k in [1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9] {
            let mut q = p.clone();
            (q.contact, q.contact_stiffness) = (ContactLaw::KelvinVoigt, k);
            let clock = std::time::Instant::now();
            let lip =
                simulate(&q, &SolverOptions { method: MethodName::Rodas4, ..o.clone() }, p.period(), Some(dt)).unwrap();
            let t_end = lip.summary.t_jump.unwrap_or(p.period()).min(t_stop);
            // N at the trace's points, away (by `AWAY` s) from every event of either run, where N
            // of the rigid glass jumps (stick and slip have different N) and the lip's follows
            // within its contact time.
            const AWAY: f64 = 2e-3;
            let events: Vec<f64> = rigid.events.iter().chain(&lip.events).map(|e| e.t).collect();
            let quiet = |t: f64| events.iter().all(|e| (e - t).abs() > AWAY);
            let grid = |run: &Run| {
                run.trace.iter().filter(|q| !q.event && q.t >= 1e-3 && q.t < t_end).copied().collect::<Vec<_>>()
            };
            let mut diffs: Vec<(f64, f64)> = grid(&rigid)
                .iter()
                .zip(&grid(&lip))
                .filter(|(r, _)| quiet(r.t))
                .map(|(r, l)| {
                    assert_eq!(r.t, l.t);
                    ((r.n - l.n).abs(), r.t)
                })
                .collect();
            diffs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (worst, at) = diffs.last().copied().unwrap_or((f64::NAN, 0.0));
            let median = diffs.get(diffs.len() / 2).map_or(f64::NAN, |d| d.0);
            let dtj = match (rigid.summary.t_jump, lip.summary.t_jump) {
                (Some(a), Some(b)) => format!("{:+.3e}", b - a),
                (a, b) => format!("{a:?}/{b:?}"),
            };
            println!(
                "{label:>16} k {k:.0e}: {:8} Δt_jump {dtj:>12} |ΔN| median {median:.3e} max {worst:.3e} N (at {at:.3} s, {} points) steps {} {:.0} ms",
                lip.summary.status.as_str(),
                diffs.len(),
                lip.summary.steps_accepted + lip.summary.steps_rejected,
                clock.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}
