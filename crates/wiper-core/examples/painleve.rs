//! At a state, N and v̈3 as functions of a prescribed friction force f (rows of Eqs. 2-4 with f
//! given): the slopes dN/df and dv̈3/df decide whether the friction problem has a solution
//! (Painlevé-type inconsistency when 1 − μ_max dN/df < 0 or dv̈3/df < 0).
use wiper_core::model::blade::Model;
use wiper_core::numeric::linalg::solve3;
use wiper_core::*;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let mut p = Params::table1();
    p.theta0_deg = a[0];
    p.h_d = a[1];
    let (t, x) = (a[2], [a[3], a[4], a[5], a[6]]);
    let m = Model::new(&p);
    let wiper_core::model::glass::Terms { rows: rw, b4: [b41, b42], tip } = m.rows(Contact::Free, t, &x);
    let rest = tip.v3dd_rest;
    let at = |f: f64| {
        let aa: [[f64; 3]; 3] = std::array::from_fn(|i| [rw.a[i][0], rw.a[i][1], -rw.n[i]]);
        let r: [f64; 3] = std::array::from_fn(|i| rw.r[i] + rw.q[i] * f);
        let [thdd, phdd, n] = solve3(aa, r).unwrap();
        (n, b41 * thdd + b42 * phdd + rest)
    };
    let (n0, v0) = at(0.0);
    let (n1, v1) = at(1e-3);
    let (dn, dv) = ((n1 - n0) / 1e-3, (v1 - v0) / 1e-3);
    println!(
        "N(0) = {n0:.5} N, dN/df = {dn:.4}, dv3dd/df = {dv:.4e} (m/s^2)/N, 1 - mu_max dN/df = {:.4}, 1 + mu_max dN/df = {:.4}",
        1.0 - p.mu_max() * dn,
        1.0 + p.mu_max() * dn
    );
}
