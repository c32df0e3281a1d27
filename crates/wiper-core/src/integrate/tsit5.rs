//! Tsitouras 5(4), "Tsit5" (Ch. Tsitouras, "Runge–Kutta pairs of order 5(4) satisfying only the
//! first column simplifying assumption", *Computers & Mathematics with Applications* 62 (2011)
//! 770–775, doi:10.1016/j.camwa.2011.06.002): 7 stages, first same as last, with the free
//! 4th-order interpolant of the paper (no extra stages).
//!
//! Coefficients: the high-precision (`BigFloat`) branch of OrdinaryDiffEq.jl,
//! `lib/OrdinaryDiffEqTsit5/src/tsit_tableaus.jl` (`Tsit5ConstantCacheActual` for c, A and
//! `btilde`; `Tsit5Interp` for the interpolant, used as in `interpolants.jl`), repository
//! SciML/OrdinaryDiffEq.jl at commit b211787f7b18d3c5391121bd8c9e2d5fee54efee. The digits are
//! those of the source, exact rationals where it gives them (c_2, c_3, c_4, a_21, a_72, b̂_7); the
//! nodes here are numbered by stage (the source's c1..c6 are the nodes of stages 2..7).
//!
//! Sign of the error weights: the solution is propagated with the last row of A
//! (`u = uprev + dt*(a71*k1 + … + a76*k6)` in `tsit_perform_step.jl`), which satisfies all 17
//! order conditions of order ≤ 5: that is b. The source also lists, commented out, the weights
//! "b1 … b7" with b7 = 1//66; they satisfy the conditions of order ≤ 4 only, so they are the
//! embedded b̂ (with b̂_7 = 1/66 on the FSAL stage), and `btilde_i` = b̂_i − b_i to all the digits
//! given (e.g. btilde7 = +1//66 = b̂_7 − 0). Hence e = b − b̂ = −`btilde`; the test
//! `embedded_weights` checks this against the commented b̂ digits. (The order conditions alone
//! cannot fix the sign: they are linear in the weights, so b ± (b̂ − b) are both 4th order; the
//! sign follows from which weights are b̂.)

#![allow(clippy::excessive_precision)] // the source's digits, deliberately beyond f64

use super::rk::Tableau;

// Nodes c_i of stages 2..5 (OrdinaryDiffEq's c1..c4; c_6 = c_7 = 1).
const C2: f64 = 161.0 / 1000.0;
const C3: f64 = 327.0 / 1000.0;
const C4: f64 = 9.0 / 10.0;
const C5: f64 = 0.9800255409045096857298102862870245954942137979563024768854764293221195950761080302604;

// Coupling coefficients a_ij, stage i from stages j < i (1-based, as in the source).
const A21: f64 = 161.0 / 1000.0;
const A31: f64 = -0.8480655492356988544426874250230774675121177393430391537369234245294192976164141156943e-2;
const A32: f64 = 0.3354806554923569885444268742502307746751211773934303915373692342452941929761641411569;
const A41: f64 = 2.897153057105493432130432594192938764924887287701866490314866693455023795137503079289;
const A42: f64 = -6.359448489975074843148159912383825625952700647415626703305928850207288721235210244366;
const A43: f64 = 4.362295432869581411017727318190886861027813359713760212991062156752264926097707165077;
const A51: f64 = 5.325864828439256604428877920840511317836476253097040101202360397727981648835607691791;
const A52: f64 = -11.74888356406282787774717033978577296188744178259862899288666928009020615663593781589;
const A53: f64 = 7.495539342889836208304604784564358155658679161518186721010132816213648793440552049753;
const A54: f64 = -0.9249506636175524925650207933207191611349983406029535244034750452930469056411389539635e-1;
const A61: f64 = 5.861455442946420028659251486982647890394337666164814434818157239052507339770711679748;
const A62: f64 = -12.92096931784710929170611868178335939541780751955743459166312250439928519268343184452;
const A63: f64 = 8.159367898576158643180400794539253485181918321135053305748355423955009222648673734986;
const A64: f64 = -0.7158497328140099722453054252582973869127213147363544882721139659546372402303777878835e-1;
const A65: f64 = -0.2826905039406838290900305721271224146717633626879770007617876201276764571291579142206e-1;
const A71: f64 = 0.9646076681806522951816731316512876333711995238157997181903319145764851595234062815396e-1;
const A72: f64 = 1.0 / 100.0;
const A73: f64 = 0.4798896504144995747752495322905965199130404621990332488332634944254542060153074523509;
const A74: f64 = 1.379008574103741893192274821856872770756462643091360525934940067397245698027561293331;
const A75: f64 = -3.290069515436080679901047585711363850115683290894936158531296799594813811049925401677;
const A76: f64 = 2.324710524099773982415355918398765796109060233222962411944060046314465391054716027841;

/// OrdinaryDiffEq's `btilde` = b̂ − b (see the module documentation), verbatim.
const BTILDE: [f64; 7] = [
    -1.780011052225771443378550607539534775944678804333659557637450799792588061629796e-03,
    -8.164344596567469032236360633546862401862537590159047610940604670770447527463931e-04,
    7.880878010261996010314727672526304238628733777103128603258129604952959142646516e-03,
    -1.44711007173262907537165147972635116720922712343167677619514233896760819649515e-01,
    5.823571654525552250199376106520421794260781239567387797673045438803694038950012e-01,
    -4.580821059291869466616365188325542974428047279788398179474684434732070620889539e-01,
    1.0 / 66.0,
];

/// Coefficients r_iq of the interpolant's weights w_i(θ) = Σ_q r_iq θ^q (q = 1..4), rows i = 1..7
/// (OrdinaryDiffEq's `Tsit5Interp`, verbatim; its r_11 = 0.99999999999999997428… parses to exactly 1.0,
/// the value consistency Σ_i w_i(θ) = θ requires).
const R: [[f64; 4]; 7] = [
    [
        0.999999999999999974283372471559910888475488471328,
        -2.763706197274825911336735930481400260916070804192,
        2.91325546182191274375068099306808,
        -1.0530884977290216,
    ],
    [0.0, 0.13169999999999999727, -0.22339999999999999818, 0.1017],
    [0.0, 3.93029623689475152850687446709813398, -5.94103387213150473470249202589458001, 2.490627285651252793],
    [
        0.0,
        -12.411077166933676983734381540685453484102414134010752,
        30.3381886302823215981729903691836576,
        -16.54810288924490272,
    ],
    [
        0.0,
        37.50931341651103919496903965334519631242339792120440212,
        -88.1789048947664011014276693541209817,
        47.37952196281928122,
    ],
    [0.0, -27.896526289197287805948263144598643896, 65.09189467479367152629021928716553658, -34.87065786149660974],
    [0.0, 1.5, -4.0, 2.5],
];

/// 5th-order weights b_i: the last row of A (first same as last), b_7 = 0.
const B: [f64; 7] = [A71, A72, A73, A74, A75, A76, 0.0];

/// The free interpolant w_i(θ) = θ (r_i1 + θ (r_i2 + θ (r_i3 + θ r_i4))).
fn dense(theta: f64) -> [f64; 7] {
    std::array::from_fn(|i| {
        let r = &R[i];
        theta * (r[0] + theta * (r[1] + theta * (r[2] + theta * r[3])))
    })
}

/// Tsit5(4).
pub static TSIT5: Tableau<7> = Tableau {
    name: "tsit5",
    order: 5,
    error_order: 4,
    stages: 7,
    c: [0.0, C2, C3, C4, C5, 1.0, 1.0],
    a: [
        [0.0; 7],
        [A21, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A31, A32, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A41, A42, A43, 0.0, 0.0, 0.0, 0.0],
        [A51, A52, A53, A54, 0.0, 0.0, 0.0],
        [A61, A62, A63, A64, A65, 0.0, 0.0],
        [A71, A72, A73, A74, A75, A76, 0.0],
    ],
    b: B,
    e: [-BTILDE[0], -BTILDE[1], -BTILDE[2], -BTILDE[3], -BTILDE[4], -BTILDE[5], -BTILDE[6]],
    e3: None,
    fsal: true,
    dense,
    dense_order: 4,
    rosenbrock: None,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk::tests::{check_tableau, measured_orders};

    #[test]
    fn tableau_is_consistent() {
        check_tableau(&TSIT5);
        // Exactly order 5: the bushy condition of order 6 fails (Σ b c⁵ − 1/6 = −2.2e-4).
        let s: f64 = (0..7).map(|i| B[i] * TSIT5.c[i].powi(5)).sum();
        assert!((s - 1.0 / 6.0).abs() > 1e-5, "Σ b c⁵ = {s}");
        // Consistency of the interpolant: Σ_i w_i(θ) = θ, i.e. Σ_i r_iq = δ_q1.
        for q in 0..4 {
            let s: f64 = R.iter().map(|r| r[q]).sum();
            let want = if q == 0 { 1.0 } else { 0.0 };
            assert!((s - want).abs() < 1e-13, "Σ r_i{}: {s}", q + 1);
        }
    }

    #[test]
    fn embedded_weights() {
        // The embedded 4th-order weights b̂ as OrdinaryDiffEq lists them (commented out, "b1 … b7").
        const B_HAT: [f64; 7] = [
            0.9468075576583945807478876255758922856117527357724631226139574065785592789071067303271e-1,
            0.9183565540343253096776363936645313759813746240984095238905939532922955247253608687270e-2,
            0.4877705284247615707855642599631228241516691959761363774365216240304071651579571959813,
            1.234297566930478985655109673884237654035539930748192848315425833500484878378061439761,
            -2.707712349983525454881109975059321670689605166938197378763992255714444407154902012702,
            1.866628418170587035753719399566211498666255505244122593996591602841258328965767580089,
            1.0 / 66.0,
        ];
        for i in 0..7 {
            assert!((TSIT5.e[i] - (B[i] - B_HAT[i])).abs() < 1e-15, "e_{i} = b − b̂");
        }
        // b is 5th order and b̂ only 4th: Σ b c⁴ = 1/5, Σ b̂ c⁴ ≠ 1/5, Σ b̂ c³ = 1/4.
        let c = &TSIT5.c;
        let moment = |w: &[f64; 7], p: i32| (0..7).map(|i| w[i] * c[i].powi(p)).sum::<f64>();
        assert!((moment(&B, 4) - 0.2).abs() < 1e-14);
        assert!((moment(&B_HAT, 3) - 0.25).abs() < 1e-14);
        assert!((moment(&B_HAT, 4) - 0.2).abs() > 1e-4);
    }

    #[test]
    fn measured_orders_of_step_and_dense_output() {
        let (order, dense_order) = measured_orders(&TSIT5, 20);
        assert!((order - 5.0).abs() < 0.3, "global order {order}");
        // The interpolant is 4th order: its local error scales as h^5, its global error as h^4 or better.
        assert!(dense_order > 3.7, "dense output order {dense_order}");
    }
}
