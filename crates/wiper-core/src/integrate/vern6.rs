//! Verner's "most efficient" 6(5) pair, "Vern6" (J. H. Verner, "Numerically optimal Runge–Kutta
//! pairs with interpolants", *Numerical Algorithms* 53 (2010) 383–396; coefficients from Verner's
//! website): 9 stages, first same as last (stage 9 is f1), with a 6th-order interpolant that needs
//! 3 extra stages (10..12, OrdinaryDiffEq's lazy stages k10..k12, computed by
//! [`Step::prepare_dense`](super::rk::Step::prepare_dense)). S = 9 + 3 = 12.
//!
//! Coefficients: the exact rational branch of OrdinaryDiffEq.jl,
//! `lib/OrdinaryDiffEqVerner/src/verner_tableaus.jl` (`Vern6Tableau` for c, A and `btilde`,
//! `Vern6ExtraStages`, `Vern6InterpolationCoefficients`; the interpolant as in `interpolants.jl`,
//! the stages as in `verner_rk_perform_step.jl`), repository SciML/OrdinaryDiffEq.jl at commit
//! b211787f7b18d3c5391121bd8c9e2d5fee54efee. A rational whose numerator and denominator are both
//! exact in f64 is written `n.0 / d.0` (one rounding); a larger one is written as its correctly
//! rounded value, with the rational in a comment: the quotient of the two rounded integers would be
//! off by up to ~1.5 ulp, which in the row of stage 12 (entries ≈ ±3800 that cancel to c_12 = 0.28)
//! leaves a row-sum error of 4e-13. The nodes are numbered by stage (the source's c1..c6 are the
//! nodes of stages 2..7). The interpolant is rewritten exactly as w_i(θ) = θ (b_i + (θ − 1) p_i(θ)),
//! so that w(0) = 0 and w(1) = b hold exactly in floating point: the source's expanded form
//! Σ_q r_iq θ^q has coefficients up to 1.2e5 that cancel to b_i at θ = 1 only to ~7e-12; the
//! test `interpolant_matches_source` compares the two forms.
//!
//! Besides the generic `check_tableau`, all order conditions (rooted trees) were checked when this
//! was written: in rational arithmetic, the source's b satisfies those of order ≤ 6, b̂ those of
//! order ≤ 5 and w(θ) those of order ≤ 6 for every θ (none satisfies all of the next order); the
//! f64 values here (identical to the correctly rounded source values) satisfy them only to 6.5e-12
//! (order 2) … 3.3e-11 (order 6), because rows 6–8 of A (entries up to ±207) and b_7, b_8 ≈ ∓175
//! magnify the rounding of the coefficients. The resulting error floor, about 1e-11 h relative per
//! unit time, is inherent in this tableau in double precision (OrdinaryDiffEq's Float64 constants
//! give 6.7e-12 at order 2) and far below any tolerance in use.
//!
//! Measured orders: on a linear problem such as the oscillator of the tests, the global order
//! measured in double precision is 7, not 6 (see `measured_orders_of_step_and_dense_output`); on
//! nonlinear problems it is ≈ 6.7 down to the round-off level (the principal error coefficients
//! of Verner's pair are small), which exact-arithmetic integrations confirm.
//!
//! Sign of the error weights: the solution is propagated with the row of stage 9
//! (`u = uprev + dt*(a91*k1 + a94*k4 + … + a98*k8)`), the 6th-order b. The source lists, commented
//! out, the weights "b1 … b9" with b9 = 1//30: these are the embedded 5th-order b̂ (they use the
//! FSAL stage 9, and satisfy the order conditions of order ≤ 5 only), and `btilde_i` = b̂_i − b_i
//! exactly (checked in rational arithmetic; e.g. btilde9 = +1//30 = b̂_9 − 0). Hence
//! e = b − b̂ = −`btilde`; the test `embedded_weights` checks this against b̂.

#![allow(clippy::excessive_precision)] // the correctly rounded values, printed with all their digits

use super::rk::Tableau;

// Nodes c_i of stages 2..7 (the source's c1..c6; c_8 = c_9 = 1).
const C2: f64 = 3.0 / 50.0;
const C3: f64 = 1439.0 / 15000.0;
const C4: f64 = 1439.0 / 10000.0;
const C5: f64 = 4973.0 / 10000.0;
const C6: f64 = 389.0 / 400.0;
const C7: f64 = 1999.0 / 2000.0;

// Coupling coefficients a_ij of the main stages, stage i from stages j < i (1-based, as in
// the source; the row of stage 9 is b).
const A21: f64 = 3.0 / 50.0;
const A31: f64 = 519479.0 / 27000000.0;
const A32: f64 = 2070721.0 / 27000000.0;
const A41: f64 = 1439.0 / 40000.0;
const A43: f64 = 4317.0 / 40000.0;
const A51: f64 = 109225017611.0 / 82828840000.0;
const A53: f64 = -417627820623.0 / 82828840000.0;
const A54: f64 = 43699198143.0 / 10353605000.0;
const A61: f64 = -41.872591664327516; // = -8036815292643907349452552172369/191934985946683241245914401600
const A63: f64 = 159.4325621631375; // = 246134619571490020064824665/1543816496655405117602368
const A64: f64 = -122.11921356501003; // = -13880495956885686234074067279/113663489566254201783474344
const A65: f64 = 5.531743066200054; // = 755005057777788994734129/136485922925633667082436
const A71: f64 = -54.430156935316504; // = -1663299841566102097180506666498880934230261/30558424506156170307020957791311384232000
const A73: f64 = 207.06725136501848; // = 130838124195285491799043628811093033/631862949514135618861563657970240
const A74: f64 = -158.61081378459; // = -3287100453856023634160618787153901962873/20724314915376755629135711026851409200
const A75: f64 = 6.991816585950242; // = 2771826790140332140865242520369241/396438716042723436917079980147600
const A76: f64 = -0.018597231062203234; // = -1799166916139193/96743806114007800
const A81: f64 = -54.66374178728198; // = -832144750039369683895428386437986853923637763/15222974550069600748763651844667619945204887
const A83: f64 = 207.95280625538936; // = 818622075710363565982285196611368750/3936576237903728151856072395343129
const A84: f64 = -159.2889574744995; // = -9818985165491658464841194581385463434793741875/61642597962658994069869370923196463581866011
const A85: f64 = 7.018743740796944; // = 31796692141848558720425711042548134769375/4530254033500045975557858016006308628092
const A86: f64 = -0.018338785905045722; // = -14064542118843830075/766928748264306853644
const A87: f64 = -0.0005119484997882099; // = -1424670304836288125/2782839104764768088217
const A91: f64 = 382735282417.0 / 11129397249634.0;
const A94: f64 = 0.2582624555633503; // = 5535620703125000/21434089949505429
const A95: f64 = 0.4209371189673537; // = 13867056347656250/32943296570459319
const A96: f64 = 626271188750.0 / 142160006043.0;
const A97: f64 = -51160788125000.0 / 289890548217.0;
const A98: f64 = 163193540017.0 / 946795234.0;

// The extra stages 10..12 of the interpolant (the source's `Vern6ExtraStages`).
const C10: f64 = 1.0 / 2.0;
const A1001: f64 = 0.016524159013572806; // = 35289331988986254405692535758830683/2135620454874580332949729350544993288
const A1004: f64 = 0.3053128187514179; // = 313937014583068512255490687992212890625/1028247080705354654473994781524199691557
const A1005: f64 = 0.2071200938201979; // = 1309307687253621245836726130885318359375/6321490412177191231557635904400612215708
const A1006: f64 = -1.293879140655123; // = -35295844079877524186147726060781875/27279088881521314684841470427640876
const A1007: f64 = 57.11988411588149; // = 794353492803973228770716697389421875/13906777037439977359946774228636361
const A1008: f64 = -55.87979207510932; // = -15228408956329265381787438679500067/272520859345009876882656783678732
const A1009: f64 = 0.024830028297766014; // = 28587810357600962662801/1151340224617184234295192
const C11: f64 = 207.0 / 250.0;
const A1101: f64 = 0.038150081818627744; // = 2486392061981208591025761263164027224438868971/65173964076983042387381877152862343994140625000
const A1104: f64 = 0.2502358252513705; // = 2330654500023704838558579323179918419669/9313832252765893609365894760182968220625
const A1105: f64 = 0.3249441447817608; // = 5283259505481013273874688940942473187741/16258977397575080328080339260289640472500
const A1106: f64 = 1.8224606658327962; // = 9989685106081485386057729811605187743723/5481427003263510055949691042076757812500
const A1107: f64 = -67.7137233269262; // = -65815640423883764662985178413751186161/971969007022721623945108012714453125
const A1108: f64 = 66.03587911808127; // = 183066350554023250298437927498791289370414247/2772225538584491748887703284492309570312500
const A1109: f64 = -0.0363881087495127; // = -426178927623072052719640507155669/11712038417736656029207275390625000
const A1110: f64 = 3248339841.0 / 30517578125.0;
const C12: f64 = 7.0 / 25.0;
const A1201: f64 = 0.11178168039666012; // = 4676747786898097735038451956075910033997933945857/41838231186922043164464169766109251031526972656250
const A1204: f64 = 0.025757505109345213; // = 1320032412954312695441306548681592444623240/51248457773784347881352490499724836575577977
const A1205: f64 = 3.785140856363646; // = 2087002134582726310861746540254017903014374710/551367099344274428347227263044005314054687829
const A1206: f64 = 92.34088993695727; // = 3432932836484348829479408524345545011748570706/37176735450871998946806722732624135633015625
const A1207: f64 = -3819.461508432344; // = -2316434358511265475362584844804601519943610264/606481922490173339581866127622363581143375
const A1208: f64 = 3732.492711530704; // = 82514605285282414051716141603447021470923168793/22107104196177512751528507591142367597656250
const A1209: f64 = -1.0756940209963033; // = -7560161019374651900153317984708038834/7028170531590816328729091157353515625
const A1210: f64 = -3.231539970732086; // = -21655450552377696842870155771710589332/6701278878958685336695179940732421875
const A1211: f64 = -4.7075390854586345; // = -3194830887993202085244614477336220/678662636676110315314332975245759

/// OrdinaryDiffEq's `btilde` = b̂ − b (see the module documentation), on stages 1..9.
const BTILDE: [f64; 9] = [
    0.008623404282200852, // = 12461131651614938103148389/1445036234394733213298413835
    0.0,
    0.0,
    -0.019434029953152708, // = -21633909117387045317965953125/1113197271463372303940319369579
    0.028450072588037983,  // = 21633909117387045317965953125/760416658004702652949661077764
    -2.109711061065291,    // = -6922850917563854501749105/3281421349740748616670708
    103.45854289996399,    // = 173071272939096362543727625/1672856277382934317688463
    -101.39980461914911,   // = -74791376208282344108625901/737588957781464692067010
    1.0 / 30.0,
];

/// The interpolant in the form w_i(θ) = θ (b_i + (θ − 1) p_i(θ)): coefficients p_im of θ^m
/// (m = 0..4), rows i = 1..12, derived exactly (in rational arithmetic) from the source's
/// expanded coefficients `R` and rounded once to f64.
const P: [[f64; 5]; 12] = [
    [-0.9656104213164296, 6.812983435179145, -20.239455137087955, 25.540734977489024, -11.183042432947357],
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [0.2582624555633503, -16.37383968271641, 69.88199436498981, -101.8510602532798, 47.826380659879696],
    [0.4209371189673537, -26.687413342530224, 113.89934828709973, -166.00512750979195, 77.95131832728772],
    [4.40539646966931, -279.30213617703424, 1192.0350195596313, -1737.357837371808, 815.8141610498723],
    [-176.48311902429865, 11189.029746140535, -47753.717443248934, 69599.71301373081, -32682.059078573824],
    [172.36413340141507, -10927.886057649715, 46639.18095570586, -67975.307128084, 31919.283963225014],
    [0.0, 3.0022825150732126, -11.943839920885571, 15.883114811624717, -5.941557405812358],
    [0.0, 19.610347376201034, -73.52335276888122, 91.82601078536038, -37.91300539268019],
    [0.0, 18.23029074639409, -78.51564374372904, 120.57070599466991, -60.285352997334954],
    [0.0, 13.563796638614157, -77.05758309806701, 126.98757291890571, -63.493786459452856],
];

/// The source's interpolant, w_i(θ) = Σ_q r_iq θ^q (q = 1..6), rows i = 1..12
/// (`Vern6InterpolationCoefficients`, rational branch; `n.0 / d.0`, to double precision).
#[cfg(test)]
const R: [[f64; 6]; 12] = [
    [
        1.0,
        -940811006205413129.0 / 120948724610397495.0,
        88342864458754360181.0 / 3265615564480732365.0,
        -99667000922033025307.0 / 2177077042987154910.0,
        7995049273203130972.0 / 217707704298715491.0,
        -7303903485456272500.0 / 653123112896146473.0,
    ],
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [
        0.0,
        2214248281250000.0 / 133130993475189.0,
        -49918013252500000000.0 / 578720428636646583.0,
        1440368506953125000.0 / 8387252588936907.0,
        -28873797587500000000.0 / 192906809545548861.0,
        27678103515625000000.0 / 578720428636646583.0,
    ],
    [
        0.0,
        893038428789062500.0 / 32943296570459319.0,
        -125047567320625000000.0 / 889469007402401613.0,
        82988785418183593750.0 / 296489669134133871.0,
        -72330565909375000000.0 / 296489669134133871.0,
        69335281738281250000.0 / 889469007402401613.0,
    ],
    [
        0.0,
        40331864555500.0 / 142160006043.0,
        -5647463071672000.0 / 3838320163161.0,
        3747982556193250.0 / 1279440054387.0,
        -3266630520520000.0 / 1279440054387.0,
        3131355943750000.0 / 3838320163161.0,
    ],
    [
        0.0,
        -143250206750000.0 / 12603936879.0,
        461347522996000000.0 / 7827044801859.0,
        -13312037070125000.0 / 113435431911.0,
        266854670860000000.0 / 2609014933953.0,
        -255803940625000000.0 / 7827044801859.0,
    ],
    [
        0.0,
        3753451420391.0 / 338141155.0,
        -3679035166143248.0 / 63908678295.0,
        4883240297928691.0 / 42605785530.0,
        -425608752364336.0 / 4260578553.0,
        407983850042500.0 / 12781735659.0,
    ],
    [0.0, -69713.0 / 23220.0, 4685161.0 / 313470.0, -135239.0 / 4860.0, 228046.0 / 10449.0, -186250.0 / 31347.0],
    [0.0, -132664.0 / 6765.0, 17011336.0 / 182655.0, -10067296.0 / 60885.0, 1579832.0 / 12177.0, -1385000.0 / 36531.0],
    [
        0.0,
        -2734375000.0 / 149990751.0,
        391796875000.0 / 4049750277.0,
        -6250000000.0 / 31393413.0,
        244140625000.0 / 1349916759.0,
        -244140625000.0 / 4049750277.0,
    ],
    [
        0.0,
        -15453125.0 / 1139292.0,
        1393796875.0 / 15380442.0,
        -2092203125.0 / 10253628.0,
        488281250.0 / 2563407.0,
        -488281250.0 / 7690221.0,
    ],
];

/// 6th-order weights b_i: the row of stage 9 (first same as last), zero on stages 9..12.
const B: [f64; 12] = [A91, 0.0, 0.0, A94, A95, A96, A97, A98, 0.0, 0.0, 0.0, 0.0];

/// The interpolant w_i(θ) = θ (b_i + (θ − 1) p_i(θ)), exact at both ends.
fn dense(theta: f64) -> [f64; 12] {
    std::array::from_fn(|i| {
        let p = &P[i];
        let p_theta = p[0] + theta * (p[1] + theta * (p[2] + theta * (p[3] + theta * p[4])));
        theta * (B[i] + (theta - 1.0) * p_theta)
    })
}

/// Vern6(5).
pub static VERN6: Tableau<12> = Tableau {
    name: "vern6",
    order: 6,
    error_order: 5,
    stages: 9,
    c: [0.0, C2, C3, C4, C5, C6, C7, 1.0, 1.0, C10, C11, C12],
    a: [
        [0.0; 12],
        [A21, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A31, A32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A41, 0.0, A43, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A51, 0.0, A53, A54, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A61, 0.0, A63, A64, A65, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A71, 0.0, A73, A74, A75, A76, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A81, 0.0, A83, A84, A85, A86, A87, 0.0, 0.0, 0.0, 0.0, 0.0],
        B,
        [A1001, 0.0, 0.0, A1004, A1005, A1006, A1007, A1008, A1009, 0.0, 0.0, 0.0],
        [A1101, 0.0, 0.0, A1104, A1105, A1106, A1107, A1108, A1109, A1110, 0.0, 0.0],
        [A1201, 0.0, 0.0, A1204, A1205, A1206, A1207, A1208, A1209, A1210, A1211, 0.0],
    ],
    b: B,
    e: [
        -BTILDE[0], -BTILDE[1], -BTILDE[2], -BTILDE[3], -BTILDE[4], -BTILDE[5], -BTILDE[6], -BTILDE[7], -BTILDE[8],
        0.0, 0.0, 0.0,
    ],
    e3: None,
    fsal: true,
    dense,
    dense_order: 6,
    rosenbrock: None,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk::tests::{check_tableau, measured_orders};

    #[test]
    fn tableau_is_consistent() {
        check_tableau(&VERN6);
        // f1 is stage 9, at c = 1; the interpolant needs the extra stages.
        assert_eq!(VERN6.f1_index(), 8);
        assert!(VERN6.has_extra_stages());
        // Exactly order 6: the bushy condition of order 7 fails (Σ b c⁶ − 1/7 = −8.1e-7).
        let s: f64 = (0..12).map(|i| B[i] * VERN6.c[i].powi(6)).sum();
        assert!((s - 1.0 / 7.0).abs() > 1e-7, "Σ b c⁶ = {s}");
    }

    #[test]
    fn interpolant_matches_source() {
        for k in 0..=40 {
            let theta = k as f64 / 40.0;
            let w = dense(theta);
            for i in 0..12 {
                let r = &R[i];
                let w_source =
                    theta * (r[0] + theta * (r[1] + theta * (r[2] + theta * (r[3] + theta * (r[4] + theta * r[5])))));
                assert!((w[i] - w_source).abs() < 1e-10, "θ = {theta}, stage {}: {} vs {w_source}", i + 1, w[i]);
            }
        }
    }

    #[test]
    fn embedded_weights() {
        // The embedded 5th-order weights b̂ as OrdinaryDiffEq lists them (commented out, "b1 … b9").
        const B_HAT: [f64; 12] = [
            0.04301298296577121, // = 124310637869885675646798613/2890072468789466426596827670
            0.0,
            0.0,
            0.23882842561019763, // = 265863151737164990361330921875/1113197271463372303940319369579
            0.4493871915553917,  // = 3075493557174030806536302953125/6843749922042323876546949699876
            2.2956854086040193,  // = 67798000008733879813263055/29532792147666737550036372
            -73.02457612433467,  // = -1099436585155390846238326375/15055706496446408859196167
            70.96432878226597,   // = 26171252653086373181571802/368794478890732346033505
            1.0 / 30.0,
            0.0,
            0.0,
            0.0,
        ];
        for i in 0..12 {
            assert!((VERN6.e[i] - (B[i] - B_HAT[i])).abs() < 1e-13, "e_{i} = b − b̂");
        }
        // b is 6th order and b̂ only 5th: Σ b c⁵ = 1/6, Σ b̂ c⁴ = 1/5, Σ b̂ c⁵ ≠ 1/6.
        let c = &VERN6.c;
        let moment = |w: &[f64; 12], p: i32| (0..12).map(|i| w[i] * c[i].powi(p)).sum::<f64>();
        assert!((moment(&B, 5) - 1.0 / 6.0).abs() < 1e-13);
        assert!((moment(&B_HAT, 4) - 0.2).abs() < 1e-13);
        assert!((moment(&B_HAT, 5) - 1.0 / 6.0).abs() > 1e-5);
    }

    #[test]
    fn measured_orders_of_step_and_dense_output() {
        // On the oscillator, a linear problem, only the conditions b A^(q−1) 1 = 1/q! matter, and
        // Vern6 nearly satisfies the one of order 7 as well: b A⁶ 1 = (1 − 0.0018)/7!. Its local
        // error is R(hi) − e^(hi) ≈ −3.7e-7 (hi)⁷ − 5.8e-6 (hi)⁸, so the 6th-order global term
        // dominates only for h < 0.06, where the error is below round-off: in double precision
        // the measured order is 7 (7.0 for n = 4 → 8, 6.97 to 7.04 for n = 2..5). That the
        // method is not of order 7 is checked in `tableau_is_consistent` (Σ b c⁶ ≠ 1/7).
        let (order, dense_order) = measured_orders(&VERN6, 4);
        assert!((order - 7.0).abs() < 0.3, "global order {order}");
        assert!(dense_order > 5.7, "dense output order {dense_order}");
    }
}
