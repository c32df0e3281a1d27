//! States and the engine's answers for an independent re-implementation of the lip's law.
use wiper_core::contact::limit::lip_limit;
use wiper_core::model::blade::Model;
use wiper_core::*;
fn uniform(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}
fn arr(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", "))
}
fn rows_json(rw: &wiper_core::model::flight::FlightRows<f64>) -> String {
    format!(
        "{{\"M\": [{}, {}, {}], \"R\": {}, \"G\": {}, \"T\": {}, \"gap\": {:e}, \"gap_dot\": {:e}, \"gap_acc_rest\": {:e}, \"v3\": {:e}, \"v3d\": {:e}, \"v3_acc_rest\": {:e}}}",
        arr(&rw.m[0]),
        arr(&rw.m[1]),
        arr(&rw.m[2]),
        arr(&rw.rhs),
        arr(&rw.g),
        arr(&rw.tng),
        rw.gap,
        rw.gap_dot,
        rw.gap_acc_rest,
        rw.v3,
        rw.v3d,
        rw.v3_acc_rest
    )
}
fn main() {
    let mut seed = 0x1234_5678_9abc_def1u64;
    let u = &mut seed;
    // 1. The lip's equations: z, mode -> zdot, N, f, release guard.
    for (law, k) in [(ContactLaw::KelvinVoigt, 2e4), (ContactLaw::KelvinVoigt, 1e7), (ContactLaw::HuntCrossley, 6e6)] {
        for i in 0..100 {
            let mut p = Params::table1();
            (p.theta0_deg, p.contact, p.contact_stiffness) = (20.0 * uniform(u), law, k);
            (p.contact_damping_ratio, p.contact_exponent, p.contact_dissipation) =
                (0.5 + 0.45 * uniform(u), 1.5 + 0.4 * uniform(u), 2.0 + 1.5 * uniform(u));
            (p.mu_a, p.mu_b, p.mu_e) = (0.5 + 0.4 * uniform(u), 5.0 + 4.0 * uniform(u), 0.3 + 0.2 * uniform(u));
            let m = Model::new(&p);
            let lip = m.lip.unwrap();
            let t = 1.2 * (1.0 + uniform(u));
            let x = [0.5 * uniform(u), 20.0 * uniform(u), 0.5 * uniform(u), 20.0 * uniform(u)];
            let mut z = m.lift(t, &x);
            z[4] += (1.5 + uniform(u)) * lip.depth_ref / m.c0;
            z[5] += 0.05 * uniform(u);
            let contact = Contact::of(x[0] + m.attack_angle(t), m.theta_c);
            let rw = m.flight_rows(contact, m.holder(t), &z);
            let tip = match i % 3 {
                0 => Tip::Slip { dir: 1 },
                1 => Tip::Slip { dir: -1 },
                _ => Tip::Stick { alpha: rw.v3 - 1e-7 * uniform(u) },
            };
            let e = m.lip_eval(Mode { tip, contact }, t, &z).unwrap();
            let tipj = match tip {
                Tip::Slip { dir } => format!("{{\"slip\": {dir}}}"),
                Tip::Stick { alpha } => format!("{{\"stick\": {alpha:e}}}"),
                _ => unreachable!(),
            };
            println!(
                "{{\"kind\": \"lip\", \"law\": \"{}\", \"k\": {k:e}, \"zeta\": {:e}, \"n_exp\": {:e}, \"d\": {:e}, \"A\": {:e}, \"B\": {:e}, \"E\": {:e}, \"beta1_si\": {:e}, \"beta2_si\": {:e}, \"t\": {t:e}, \"z\": {}, \"tip\": {tipj}, \"rows\": {}, \"zdot\": {}, \"N\": {:e}, \"f\": {:e}, \"release\": {:e}, \"w_nn\": {:e}}}",
                law.as_str(),
                p.contact_damping_ratio,
                p.contact_exponent,
                p.contact_dissipation,
                p.mu_a,
                p.mu_b,
                p.mu_e,
                m.beta1_si,
                m.beta2_si,
                arr(&z),
                rows_json(&rw),
                arr(&e.zdot),
                e.n,
                e.f,
                e.release,
                e.w_nn
            );
        }
    }
    // 2. The stiff limit's impact: z approaching the glass (tip just touching), mode flight.
    for i in 0..200 {
        let mut p = Params::table1();
        p.theta0_deg = 20.0 * uniform(u);
        (p.mu_a, p.mu_b, p.mu_e) = (0.6 + 0.5 * uniform(u), 5.0 + 4.0 * uniform(u), 0.35 + 0.25 * uniform(u));
        let zeta = if i % 2 == 0 { 0.15 } else { 0.6 + 0.5 * uniform(u) };
        let m = Model::new(&p);
        let t = 1.2 * (1.0 + uniform(u));
        let x = [0.4 * uniform(u), 5.0 * uniform(u), 0.4 * uniform(u), 5.0 * uniform(u)];
        let mut z = m.lift(t, &x);
        z[5] += 0.1 + 0.2 * uniform(u).abs();
        let contact = Contact::of(x[0] + m.attack_angle(t), m.theta_c);
        let mode = Mode { tip: Tip::Flight, contact };
        let rw = m.flight_rows(contact, m.holder(t), &z);
        if rw.gap_dot >= 0.0 {
            continue;
        }
        let Ok(im) = lip_limit(&m, mode, t, &z, zeta, false) else { continue };
        println!(
            "{{\"kind\": \"limit\", \"zeta\": {zeta:e}, \"A\": {:e}, \"B\": {:e}, \"E\": {:e}, \"mu_max\": {:e}, \"t\": {t:e}, \"z\": {}, \"rows\": {}, \"after\": {}, \"P_N\": {:e}, \"P_T\": {:e}, \"sticks\": {}, \"gap_dot_after\": {:e}, \"v3d_after\": {:e}}}",
            p.mu_a,
            p.mu_b,
            p.mu_e,
            m.mu_max,
            arr(&z),
            rows_json(&rw),
            arr(&im.after),
            im.normal,
            im.tangential,
            im.sticks,
            im.gap_dot_after,
            im.v3d_after
        );
    }
}
