//! A constant attack-angle profile (`theta0_swing_deg` = 0, the default) reproduces the results
//! of the model before the profile existed, bit for bit: these values were recorded from it.

use wiper_core::{Params, SolverOptions, simulate};

/// The values that tell a run apart, as bits: t_reached, n_min, n_max, jump margin, the largest
/// |θ| and |φ|, and the step and evaluation counts.
fn key(theta0: f64, h_d: f64, theta_c: f64) -> [u64; 9] {
    let mut p = Params::table1();
    (p.theta0_deg, p.h_d, p.theta_c_deg) = (theta0, h_d, theta_c);
    let s = simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary;
    [
        s.t_reached.to_bits(),
        s.n_min.to_bits(),
        s.n_max.to_bits(),
        s.jump_margin.unwrap_or(f64::NAN).to_bits(),
        s.max_abs_theta_deg.to_bits(),
        s.max_abs_phi_deg.to_bits(),
        s.steps_accepted,
        s.rhs_evals,
        s.slip_to_stick + 1000 * s.stick_to_slip + 1_000_000 * s.contact_on,
    ]
}

const CASES: [(f64, f64, f64); 4] = [(5.0, 0.005, 20.0), (10.0, 0.005, 20.0), (2.0, 0.0025, 15.0), (-8.0, 0.007, 10.0)];

#[test]
fn a_constant_profile_reproduces_the_fixed_angle_model_bit_for_bit() {
    let got: Vec<[u64; 9]> = CASES.iter().map(|&(a, h, c)| key(a, h, c)).collect();
    assert_eq!(got, RECORDED);
}

/// Recorded at results version 11 (detection also samples guards near their surfaces on the
/// interpolant); before, at version 9 (sin and cos from the `libm` crate, the margin from the
/// model's N at the cubic's dips). Until then these were the values of version 7, from before
/// the attack-angle profile, reproduced bit for bit.
const RECORDED: [[u64; 9]; 4] = [
    [
        4612811918334230528,
        4586856016573013704,
        4600140134858909853,
        4586855995827327028,
        4628689256048312162,
        4632468475962738461,
        37380,
        251540,
        73179179,
    ],
    [
        4610370219301511115,
        13581560454047587448,
        4600457710210886367,
        13831410441983229132,
        4629961497318374656,
        4633498829934008339,
        23010,
        157199,
        44105104,
    ],
    [
        4610288374301495219,
        4351547072051502570,
        4597430670779596038,
        13822394668666413552,
        4625954058492057857,
        4629447258596913589,
        19653,
        131275,
        57088087,
    ],
    [
        4596141637427409443,
        13578734377862279281,
        4603398925236394182,
        13823257222612811555,
        4625875537825983125,
        4627161755050244889,
        2474,
        18634,
        3045044,
    ],
];
