//! The jump margin: positive without a jump, negative with one, and continuous across an onset
//! (it goes to 0 from both sides as the bracket around the onset shrinks).

use wiper_core::{Params, SolverOptions, Status, simulate};

fn summary(theta0: f64, h_d: f64) -> wiper_core::Summary {
    let mut p = Params::table1();
    (p.theta0_deg, p.h_d) = (theta0, h_d);
    simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary
}

#[test]
fn the_margin_has_the_sign_of_the_outcome() {
    let s = summary(8.0, 0.005);
    let m = s.jump_margin.unwrap();
    assert!(s.status == Status::NoJump && m > 0.0 && m <= s.n_min, "{s:?}");
    let s = summary(10.0, 0.005);
    assert!(s.status == Status::Jumped && s.jump_margin.unwrap() < -0.1, "{s:?}");
    // A failed run (Painlevé, MODEL.md) has none.
    let s = summary(19.0, 0.002);
    assert!(s.status == Status::Failed && s.jump_margin.is_none(), "{s:?}");
}

#[test]
fn the_margin_goes_to_zero_from_both_sides_of_an_onset() {
    let (mut lo, mut hi) = (8.8, 9.0);
    let (mut m_lo, mut m_hi) = (summary(lo, 0.005).jump_margin.unwrap(), summary(hi, 0.005).jump_margin.unwrap());
    assert!(m_lo > 0.0 && m_hi < 0.0);
    for _ in 0..34 {
        let mid = 0.5 * (lo + hi);
        let s = summary(mid, 0.005);
        let m = s.jump_margin.unwrap();
        // The sign follows the outcome: a no-jump run whose cubic of N dips below 0 between
        // step ends, where the model's N stays positive, must not report a negative margin.
        assert_eq!(m > 0.0, s.status == Status::NoJump, "{s:?}");
        if m > 0.0 { (lo, m_lo) = (mid, m) } else { (hi, m_hi) = (mid, m) }
    }
    // A bracket of 0.2° / 2^34 ≈ 1.2e-11°: both margins within 1e-5 N of 0 (measured 1.7e-7 and
    // −4.9e-7 N); a margin with a gap at the onset (as N_min alone, or NaN on one side) fails.
    eprintln!("onset in [{lo}, {hi}]: margins {m_lo:e}, {m_hi:e} N");
    assert!(m_lo < 1e-5 && m_hi > -1e-5, "margins {m_lo:e}, {m_hi:e} N at [{lo}, {hi}]");
}
