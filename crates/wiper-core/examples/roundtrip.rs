//! One Table 1 round trip at θ0 (first argument, default 5°), repeated (second argument, default
//! 1): for profiling (`perf record … --example roundtrip`).
fn main() {
    let mut a = std::env::args().skip(1).map(|x| x.parse::<f64>().unwrap());
    let mut p = wiper_core::Params::table1();
    p.theta0_deg = a.next().unwrap_or(5.0);
    let n = a.next().unwrap_or(1.0) as usize;
    for _ in 0..n {
        let r = wiper_core::simulate(&p, &wiper_core::SolverOptions::default(), p.period(), None).unwrap();
        std::hint::black_box(r);
    }
}
