//! How far each method's dense output is from the exact solution over one step of the damped
//! oscillator y' = λ y (λ = ω(−ζ ± i√(1 − ζ²)), the lip and neck modes of the blade have
//! ζ ≈ 0.1-0.2), against h|λ|: the largest error over the step relative to |y0|, and the error of
//! the step's end. Run: `cargo run --release -p wiper-core --example interpolant`.
use wiper_core::integrate::{dop853::DOP853, dp5::DP5, rk::Tableau, tsit5::TSIT5, vern6::VERN6};

fn errors<const S: usize>(m: &'static Tableau<S>, z: f64, zeta: f64) -> (f64, f64) {
    let (re, im) = (-zeta * z, z * (1.0 - zeta * zeta).sqrt());
    let f = |_: f64, y: &[f64; 2]| -> Result<[f64; 2], ()> { Ok([re * y[0] - im * y[1], im * y[0] + re * y[1]]) };
    let y0 = [1.0, 0.0];
    let k1 = f(0.0, &y0).unwrap();
    let mut st = m.step(&mut |t, y: &[f64; 2]| f(t, y), 0.0, &y0, &k1, 1.0).unwrap();
    st.prepare_dense(&mut |t, y: &[f64; 2]| f(t, y)).unwrap();
    let exact = |s: f64| {
        let (a, b) = ((re * s).exp(), im * s);
        [a * b.cos(), a * b.sin()]
    };
    let err = |y: [f64; 2], e: [f64; 2]| ((y[0] - e[0]).powi(2) + (y[1] - e[1]).powi(2)).sqrt();
    let dense = (1..200).map(|k| k as f64 / 200.0).map(|s| err(st.dense(s), exact(s))).fold(0.0, f64::max);
    (dense, err(st.y1, exact(1.0)))
}

fn main() {
    println!("h|λ|  ζ=0.15: dense / end error for tsit5, dp5, vern6, dop853");
    for z in [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0] {
        let zeta = 0.15;
        let (a, b, c, d) =
            (errors(&TSIT5, z, zeta), errors(&DP5, z, zeta), errors(&VERN6, z, zeta), errors(&DOP853, z, zeta));
        println!(
            "{z:4.2}  {:.1e}/{:.1e}  {:.1e}/{:.1e}  {:.1e}/{:.1e}  {:.1e}/{:.1e}",
            a.0, a.1, b.0, b.1, c.0, c.1, d.0, d.1
        );
    }
}
