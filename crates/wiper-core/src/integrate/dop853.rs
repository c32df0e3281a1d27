//! DOP853, the explicit Runge–Kutta method "of order 8(5,3) due to Dormand & Prince (with stepsize
//! control and dense output)" of Hairer & Wanner's Fortran code `dop853.f` (version of October 11,
//! 2009), described in E. Hairer, S. P. Nørsett & G. Wanner, *Solving Ordinary Differential
//! Equations I. Nonstiff Problems*, 2nd ed., Springer 1993: order 8, error estimators of orders 5
//! and 3, and a dense output of order 7.
//!
//! Layout: 12 main stages; f1 = f(t + h, y1) is entry 12 of the stage array (dop853.f evaluates it
//! as its 13th stage, which the error estimators and the dense output use; it is the first stage
//! of the next step, but the tableau is not first-same-as-last in this layout because b_13 = 0 and
//! f1 is not needed for y1); then the 3 extra stages 14..16 of the dense output, computed by
//! [`Step::prepare_dense`](super::rk::Step::prepare_dense). S = 12 + 1 + 3 = 16.
//!
//! Coefficients: SciPy's `scipy/integrate/_ivp/dop853_coefficients.py` (repository scipy/scipy at
//! commit 3dbf660a919b1479cdf30d533176053b428d08d3; the file was last changed in 6d576be2), digits
//! unchanged (30 significant digits, as in dop853.f; the nodes and most coefficients are irrational,
//! involving √6, so no exact rationals are given). All 154 values were compared, digit for digit,
//! with the Fortran constants of jacobwilliams/dop853 `src/dop853_module.F90` (commit
//! ccb2f3e8d0947d247e76d3eabd8a0433b608e94a, a modern port of dop853.f): identical. Names follow
//! dop853.f (1-based: a_ij = SciPy's `A[i-1, j-1]`, er_i = `E5[i-1]`, d_ri = `D[r-4, i-1]`).
//! When this was written, all order conditions (rooted trees) were checked for these digits in
//! 40-digit arithmetic: b has order 8, b − E5 order 5, b − E3 order 3 and the dense output
//! order 7 for every θ (to ≈ 1e-28).
//!
//! Error estimate: dop853.f uses two, err5 = h Σ er_i k_i (5th order: b − er is a 5th-order method,
//! so err5 = O(h⁶)) and err3 = h Σ (b_i − bhh_i) k_i (3rd order, O(h⁴)), combined in the norm as
//! err5² / sqrt(err5² + 0.01 err3²) ([`combined_error_norm`]), which is O(h⁸). `e` holds the 5th-order
//! weights (SciPy's `E5`) so that [`Step::err`](super::rk::Step::err) is err5; [`E3`] holds the
//! 3rd-order weights. The sign of `e` is dop853.f's (err = Σ er_i k_i): since b̂5 is defined only
//! through er, e = b − b̂5 with b̂5 := b − er (b + er is a 5th-order method too: the order conditions
//! are linear in the weights); the norm squares it anyway. E3 = b − bhh is b − b̂3 with dop853.f's
//! explicit 3rd-order weights bhh (on stages 1, 9, 12), as in SciPy.
//!
//! `error_order` is 7, the effective order of the combined estimate (dop853.f's controller
//! exponent is 1/8, `expo1 = 1/8 − 0.2 β`). A controller fed with err5 alone (`Step::err`) sees an
//! O(h⁶) estimate, for which 1/6 would be the matching exponent; with 1/8 it is merely damped
//! (it corrects 6/8 of a deviation per step instead of all of it), while a 1/6 exponent applied to
//! the O(h⁸) combined norm would overshoot (8/6) and oscillate. So 7 is right with Hairer's norm,
//! and safe, if conservative, without it.

#![allow(clippy::excessive_precision)] // the source's 30 digits, deliberately beyond f64

use super::rk::Tableau;

// Nodes c_i of stages 2..16 (dop853.f's c2..c16; c_12 = c_13 = 1).
const C2: f64 = 0.526001519587677318785587544488e-01;
const C3: f64 = 0.789002279381515978178381316732e-01;
const C4: f64 = 0.118350341907227396726757197510;
const C5: f64 = 0.281649658092772603273242802490;
const C6: f64 = 0.333333333333333333333333333333;
const C7: f64 = 0.25;
const C8: f64 = 0.307692307692307692307692307692;
const C9: f64 = 0.651282051282051282051282051282;
const C10: f64 = 0.6;
const C11: f64 = 0.857142857142857142857142857142;
const C14: f64 = 0.1;
const C15: f64 = 0.2;
const C16: f64 = 0.777777777777777777777777777778;

// Coupling coefficients a_ij, stage i from stages j < i (1-based as in dop853.f, = SciPy's
// A[i-1, j-1]); stage 13 is f1 (its row, SciPy's A[12], is b).
const A21: f64 = 5.26001519587677318785587544488e-2;
const A31: f64 = 1.97250569845378994544595329183e-2;
const A32: f64 = 5.91751709536136983633785987549e-2;
const A41: f64 = 2.95875854768068491816892993775e-2;
const A43: f64 = 8.87627564304205475450678981324e-2;
const A51: f64 = 2.41365134159266685502369798665e-1;
const A53: f64 = -8.84549479328286085344864962717e-1;
const A54: f64 = 9.24834003261792003115737966543e-1;
const A61: f64 = 3.7037037037037037037037037037e-2;
const A64: f64 = 1.70828608729473871279604482173e-1;
const A65: f64 = 1.25467687566822425016691814123e-1;
const A71: f64 = 3.7109375e-2;
const A74: f64 = 1.70252211019544039314978060272e-1;
const A75: f64 = 6.02165389804559606850219397283e-2;
const A76: f64 = -1.7578125e-2;
const A81: f64 = 3.70920001185047927108779319836e-2;
const A84: f64 = 1.70383925712239993810214054705e-1;
const A85: f64 = 1.07262030446373284651809199168e-1;
const A86: f64 = -1.53194377486244017527936158236e-2;
const A87: f64 = 8.27378916381402288758473766002e-3;
const A91: f64 = 6.24110958716075717114429577812e-1;
const A94: f64 = -3.36089262944694129406857109825;
const A95: f64 = -8.68219346841726006818189891453e-1;
const A96: f64 = 2.75920996994467083049415600797e1;
const A97: f64 = 2.01540675504778934086186788979e1;
const A98: f64 = -4.34898841810699588477366255144e1;
const A101: f64 = 4.77662536438264365890433908527e-1;
const A104: f64 = -2.48811461997166764192642586468;
const A105: f64 = -5.90290826836842996371446475743e-1;
const A106: f64 = 2.12300514481811942347288949897e1;
const A107: f64 = 1.52792336328824235832596922938e1;
const A108: f64 = -3.32882109689848629194453265587e1;
const A109: f64 = -2.03312017085086261358222928593e-2;
const A111: f64 = -9.3714243008598732571704021658e-1;
const A114: f64 = 5.18637242884406370830023853209;
const A115: f64 = 1.09143734899672957818500254654;
const A116: f64 = -8.14978701074692612513997267357;
const A117: f64 = -1.85200656599969598641566180701e1;
const A118: f64 = 2.27394870993505042818970056734e1;
const A119: f64 = 2.49360555267965238987089396762;
const A1110: f64 = -3.0467644718982195003823669022;
const A121: f64 = 2.27331014751653820792359768449;
const A124: f64 = -1.05344954667372501984066689879e1;
const A125: f64 = -2.00087205822486249909675718444;
const A126: f64 = -1.79589318631187989172765950534e1;
const A127: f64 = 2.79488845294199600508499808837e1;
const A128: f64 = -2.85899827713502369474065508674;
const A129: f64 = -8.87285693353062954433549289258;
const A1210: f64 = 1.23605671757943030647266201528e1;
const A1211: f64 = 6.43392746015763530355970484046e-1;

// The extra stages 14..16 of the dense output.
const A141: f64 = 5.61675022830479523392909219681e-2;
const A147: f64 = 2.53500210216624811088794765333e-1;
const A148: f64 = -2.46239037470802489917441475441e-1;
const A149: f64 = -1.24191423263816360469010140626e-1;
const A1410: f64 = 1.5329179827876569731206322685e-1;
const A1411: f64 = 8.20105229563468988491666602057e-3;
const A1412: f64 = 7.56789766054569976138603589584e-3;
const A1413: f64 = -8.298e-3;
const A151: f64 = 3.18346481635021405060768473261e-2;
const A156: f64 = 2.83009096723667755288322961402e-2;
const A157: f64 = 5.35419883074385676223797384372e-2;
const A158: f64 = -5.49237485713909884646569340306e-2;
const A1511: f64 = -1.08347328697249322858509316994e-4;
const A1512: f64 = 3.82571090835658412954920192323e-4;
const A1513: f64 = -3.40465008687404560802977114492e-4;
const A1514: f64 = 1.41312443674632500278074618366e-1;
const A161: f64 = -4.28896301583791923408573538692e-1;
const A166: f64 = -4.69762141536116384314449447206;
const A167: f64 = 7.68342119606259904184240953878;
const A168: f64 = 4.06898981839711007970213554331;
const A169: f64 = 3.56727187455281109270669543021e-1;
const A1613: f64 = -1.39902416515901462129418009734e-3;
const A1614: f64 = 2.9475147891527723389556272149;
const A1615: f64 = -9.15095847217987001081870187138;

// 8th-order weights b_i (dop853.f's b1..b12, SciPy's A[12, :12]).
const B1: f64 = 5.42937341165687622380535766363e-2;
const B6: f64 = 4.45031289275240888144113950566;
const B7: f64 = 1.89151789931450038304281599044;
const B8: f64 = -5.8012039600105847814672114227;
const B9: f64 = 3.1116436695781989440891606237e-1;
const B10: f64 = -1.52160949662516078556178806805e-1;
const B11: f64 = 2.01365400804030348374776537501e-1;
const B12: f64 = 4.47106157277725905176885569043e-2;

// Weights b̂3_i of the embedded 3rd-order method (dop853.f's bhh1..bhh3, on stages 1, 9, 12;
// SciPy subtracts them from b to form E3).
const BHH1: f64 = 0.244094488188976377952755905512;
const BHH2: f64 = 0.733846688281611857341361741547;
const BHH3: f64 = 0.220588235294117647058823529412e-1;

// 5th-order error weights (dop853.f's er1..er12, SciPy's E5).
const ER1: f64 = 0.1312004499419488073250102996e-1;
const ER6: f64 = -0.1225156446376204440720569753e+1;
const ER7: f64 = -0.4957589496572501915214079952;
const ER8: f64 = 0.1664377182454986536961530415e+1;
const ER9: f64 = -0.3503288487499736816886487290;
const ER10: f64 = 0.3341791187130174790297318841;
const ER11: f64 = 0.8192320648511571246570742613e-1;
const ER12: f64 = -0.2235530786388629525884427845e-1;

// Dense-output coefficients (dop853.f's d41..d716, SciPy's D[0..4]).
const D41: f64 = -0.84289382761090128651353491142e+1;
const D46: f64 = 0.56671495351937776962531783590;
const D47: f64 = -0.30689499459498916912797304727e+1;
const D48: f64 = 0.23846676565120698287728149680e+1;
const D49: f64 = 0.21170345824450282767155149946e+1;
const D410: f64 = -0.87139158377797299206789907490;
const D411: f64 = 0.22404374302607882758541771650e+1;
const D412: f64 = 0.63157877876946881815570249290;
const D413: f64 = -0.88990336451333310820698117400e-1;
const D414: f64 = 0.18148505520854727256656404962e+2;
const D415: f64 = -0.91946323924783554000451984436e+1;
const D416: f64 = -0.44360363875948939664310572000e+1;
const D51: f64 = 0.10427508642579134603413151009e+2;
const D56: f64 = 0.24228349177525818288430175319e+3;
const D57: f64 = 0.16520045171727028198505394887e+3;
const D58: f64 = -0.37454675472269020279518312152e+3;
const D59: f64 = -0.22113666853125306036270938578e+2;
const D510: f64 = 0.77334326684722638389603898808e+1;
const D511: f64 = -0.30674084731089398182061213626e+2;
const D512: f64 = -0.93321305264302278729567221706e+1;
const D513: f64 = 0.15697238121770843886131091075e+2;
const D514: f64 = -0.31139403219565177677282850411e+2;
const D515: f64 = -0.93529243588444783865713862664e+1;
const D516: f64 = 0.35816841486394083752465898540e+2;
const D61: f64 = 0.19985053242002433820987653617e+2;
const D66: f64 = -0.38703730874935176555105901742e+3;
const D67: f64 = -0.18917813819516756882830838328e+3;
const D68: f64 = 0.52780815920542364900561016686e+3;
const D69: f64 = -0.11573902539959630126141871134e+2;
const D610: f64 = 0.68812326946963000169666922661e+1;
const D611: f64 = -0.10006050966910838403183860980e+1;
const D612: f64 = 0.77771377980534432092869265740;
const D613: f64 = -0.27782057523535084065932004339e+1;
const D614: f64 = -0.60196695231264120758267380846e+2;
const D615: f64 = 0.84320405506677161018159903784e+2;
const D616: f64 = 0.11992291136182789328035130030e+2;
const D71: f64 = -0.25693933462703749003312586129e+2;
const D76: f64 = -0.15418974869023643374053993627e+3;
const D77: f64 = -0.23152937917604549567536039109e+3;
const D78: f64 = 0.35763911791061412378285349910e+3;
const D79: f64 = 0.93405324183624310003907691704e+2;
const D710: f64 = -0.37458323136451633156875139351e+2;
const D711: f64 = 0.10409964950896230045147246184e+3;
const D712: f64 = 0.29840293426660503123344363579e+2;
const D713: f64 = -0.43533456590011143754432175058e+2;
const D714: f64 = 0.96324553959188282948394950600e+2;
const D715: f64 = -0.39177261675615439165231486172e+2;
const D716: f64 = -0.14972683625798562581422125276e+3;

/// 8th-order weights over the stage array.
const B: [f64; 16] = [B1, 0.0, 0.0, 0.0, 0.0, B6, B7, B8, B9, B10, B11, B12, 0.0, 0.0, 0.0, 0.0];

/// Dense-output coefficient rows d_4 .. d_7 over the stage array (their products with h k are
/// dop853.f's `cont(4..7)`, SciPy's `F[3:]`).
const D: [[f64; 16]; 4] = [
    [D41, 0.0, 0.0, 0.0, 0.0, D46, D47, D48, D49, D410, D411, D412, D413, D414, D415, D416],
    [D51, 0.0, 0.0, 0.0, 0.0, D56, D57, D58, D59, D510, D511, D512, D513, D514, D515, D516],
    [D61, 0.0, 0.0, 0.0, 0.0, D66, D67, D68, D69, D610, D611, D612, D613, D614, D615, D616],
    [D71, 0.0, 0.0, 0.0, 0.0, D76, D77, D78, D79, D710, D711, D712, D713, D714, D715, D716],
];

/// The 3rd-order error weights e3_i = b_i − b̂3_i over the stage array (SciPy's `E3`; dop853.f's
/// `k4 − bhh1 k1 − bhh2 k9 − bhh3 k12` with `k4 = Σ b_i k_i`): err3 = h Σ E3_i k_i, of order
/// h⁴. Together with err5 = [`Step::err`](super::rk::Step::err) (weights `DOP853.e`) it forms
/// Hairer's error norm, [`combined_error_norm`].
pub const E3: [f64; 16] =
    [B1 - BHH1, 0.0, 0.0, 0.0, 0.0, B6, B7, B8, B9 - BHH2, B10, B11, B12 - BHH3, 0.0, 0.0, 0.0, 0.0];

/// Hairer's error norm of DOP853 (dop853.f; SciPy's `DOP853._estimate_error_norm`), from the 5th-
/// and 3rd-order error estimates err5 = h Σ e_i k_i ([`Step::err`](super::rk::Step::err)) and
/// err3 = h Σ [`E3`]_i k_i, scaled componentwise by `scale` (sk_i = atol_i + rtol max(|y0_i|, |y1_i|)):
/// with s5 = Σ (err5_i / sk_i)² and s3 = Σ (err3_i / sk_i)², the norm is s5 / sqrt(N (s5 + 0.01 s3)),
/// i.e. the RMS norm of err5 damped by err5/sqrt(err5² + 0.01 err3²) where the two agree. It is
/// homogeneous of degree 1 in (err5, err3), so the factor h may be in both or in neither. O(h⁸):
/// use it with the controller exponent 1/(`error_order` + 1) = 1/8.
pub fn combined_error_norm<const N: usize>(err5: &[f64; N], err3: &[f64; N], scale: &[f64; N]) -> f64 {
    let s5: f64 = (0..N).map(|i| (err5[i] / scale[i]).powi(2)).sum();
    let s3: f64 = (0..N).map(|i| (err3[i] / scale[i]).powi(2)).sum();
    let deno = s5 + 0.01 * s3;
    if deno > 0.0 { s5 / (N as f64 * deno).sqrt() } else { 0.0 }
}

/// Hairer's dense output y0 + θ(Δy + (1−θ)(r2 + θ(r3 + (1−θ)(r4 + θ(r5 + (1−θ)(r6 + θ r7)))))),
/// with Δy = hΣb k, r2 = h k1 − Δy, r3 = 2Δy − h(k1 + f1) and r4..r7 = hΣd_4..7 k (dop853.f's
/// `contd8`), as weights on the stages; f1 is entry 12.
fn dense(theta: f64) -> [f64; 16] {
    let t1 = 1.0 - theta;
    std::array::from_fn(|i| {
        let e1 = if i == 0 { 1.0 } else { 0.0 };
        let e13 = if i == 12 { 1.0 } else { 0.0 };
        let r2 = e1 - B[i];
        let r3 = 2.0 * B[i] - e1 - e13;
        let conpar = D[0][i] + theta * (D[1][i] + t1 * (D[2][i] + theta * D[3][i]));
        theta * (B[i] + t1 * (r2 + theta * (r3 + t1 * conpar)))
    })
}

/// DOP853: order 8, error estimators of orders 5 and 3, dense output of order 7.
pub static DOP853: Tableau<16> = Tableau {
    name: "dop853",
    order: 8,
    error_order: 7,
    stages: 12,
    c: [0.0, C2, C3, C4, C5, C6, C7, C8, C9, C10, C11, 1.0, 1.0, C14, C15, C16],
    a: [
        [0.0; 16],
        [A21, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A31, A32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A41, 0.0, A43, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A51, 0.0, A53, A54, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A61, 0.0, 0.0, A64, A65, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A71, 0.0, 0.0, A74, A75, A76, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A81, 0.0, 0.0, A84, A85, A86, A87, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A91, 0.0, 0.0, A94, A95, A96, A97, A98, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A101, 0.0, 0.0, A104, A105, A106, A107, A108, A109, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A111, 0.0, 0.0, A114, A115, A116, A117, A118, A119, A1110, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A121, 0.0, 0.0, A124, A125, A126, A127, A128, A129, A1210, A1211, 0.0, 0.0, 0.0, 0.0, 0.0],
        B,
        [A141, 0.0, 0.0, 0.0, 0.0, 0.0, A147, A148, A149, A1410, A1411, A1412, A1413, 0.0, 0.0, 0.0],
        [A151, 0.0, 0.0, 0.0, 0.0, A156, A157, A158, 0.0, 0.0, A1511, A1512, A1513, A1514, 0.0, 0.0],
        [A161, 0.0, 0.0, 0.0, 0.0, A166, A167, A168, A169, 0.0, 0.0, 0.0, A1613, A1614, A1615, 0.0],
    ],
    b: B,
    e: [ER1, 0.0, 0.0, 0.0, 0.0, ER6, ER7, ER8, ER9, ER10, ER11, ER12, 0.0, 0.0, 0.0, 0.0],
    e3: Some(E3),
    fsal: false,
    dense,
    dense_order: 7,
    rosenbrock: None,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk::tests::{check_tableau, measured_orders};

    #[test]
    fn tableau_is_consistent() {
        check_tableau(&DOP853);
        assert_eq!(DOP853.f1_index(), 12);
        let c = &DOP853.c;
        let moment = |w: &[f64; 16], p: i32| (0..16).map(|i| w[i] * c[i].powi(p)).sum::<f64>();
        // Exactly order 8: the bushy condition of order 9 fails.
        assert!((moment(&B, 8) - 1.0 / 9.0).abs() > 1e-6);
        // b − E5 is a 5th-order method: Σ e c^(q−1) = 0 for q ≤ 5, not for q = 6.
        for p in 0..5 {
            assert!(moment(&DOP853.e, p).abs() < 1e-13, "Σ e c^{p}");
        }
        assert!(moment(&DOP853.e, 5).abs() > 1e-5);
        // The dense output is exact for a constant derivative: Σ_i w_i(θ) = θ (Σ d_r = 0).
        for r in &D {
            assert!(r.iter().sum::<f64>().abs() < 1e-12);
        }
        for k in 0..=10 {
            let theta = k as f64 / 10.0;
            assert!(((dense)(theta).iter().sum::<f64>() - theta).abs() < 1e-13);
        }
    }

    #[test]
    fn third_order_error_weights() {
        // E3 sums to zero, and b − E3 = b̂3 (weights bhh on stages 1, 9, 12) is a 3rd-order method.
        assert!(E3.iter().sum::<f64>().abs() < 1e-14);
        let bhh: [f64; 16] = std::array::from_fn(|i| B[i] - E3[i]);
        for (i, w) in bhh.iter().enumerate() {
            assert!(matches!(i, 0 | 8 | 11) || w.abs() < 1e-15, "b̂3_{i} = {w}");
        }
        let c = &DOP853.c;
        for q in 1..=3 {
            let s: f64 = (0..16).map(|i| bhh[i] * c[i].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "b̂3: q = {q}");
        }
        let s4: f64 = (0..16).map(|i| bhh[i] * c[i].powi(3)).sum();
        assert!((s4 - 0.25).abs() > 1e-3);
    }

    /// y'' = −y as a first-order system.
    fn osc(_t: f64, y: &[f64; 2]) -> Result<[f64; 2], ()> {
        Ok([y[1], -y[0]])
    }

    /// err5 (`Step::err`), err3 and the combined norm (unit scale) of one step of size h from (0, (1, 0)).
    fn estimates(h: f64) -> (f64, f64, f64) {
        let y0 = [1.0, 0.0];
        let s = DOP853.step(&mut osc, 0.0, &y0, &osc(0.0, &y0).unwrap(), h).unwrap();
        // The stages again, to form err3 (the step keeps them private).
        let mut k = [[0.0; 2]; 13];
        for i in 0..12 {
            let y: [f64; 2] =
                std::array::from_fn(|n| y0[n] + h * (0..i).map(|j| DOP853.a[i][j] * k[j][n]).sum::<f64>());
            k[i] = osc(DOP853.c[i] * h, &y).unwrap();
        }
        k[12] = s.f1;
        let err5: [f64; 2] = std::array::from_fn(|n| h * (0..13).map(|j| DOP853.e[j] * k[j][n]).sum::<f64>());
        let err3: [f64; 2] = std::array::from_fn(|n| h * (0..13).map(|j| E3[j] * k[j][n]).sum::<f64>());
        for (e5, e) in err5.iter().zip(&s.err) {
            assert!((e5 - e).abs() <= 1e-12 * e.abs(), "err5 is Step::err");
        }
        let norm = |e: &[f64; 2]| (e.iter().map(|x| x * x).sum::<f64>() / 2.0).sqrt();
        (norm(&err5), norm(&err3), combined_error_norm(&err5, &err3, &[1.0; 2]))
    }

    #[test]
    fn combined_error_estimate() {
        // Local orders of the estimates from h = 0.4 to 0.2: err5 = O(h⁶), err3 = O(h⁴), and the
        // combined norm O(h⁸), the order the controller exponent 1/(error_order + 1) assumes.
        let (a5, a3, ac) = estimates(0.4);
        let (b5, b3, bc) = estimates(0.2);
        let (o5, o3, oc) = ((a5 / b5).log2(), (a3 / b3).log2(), (ac / bc).log2());
        assert!((o5 - 6.0).abs() < 0.3, "err5 order {o5}");
        assert!((o3 - 4.0).abs() < 0.3, "err3 order {o3}");
        assert!((oc - 8.0).abs() < 0.3, "combined order {oc}");
        // Where err3 ≫ err5 the combined norm is about 10 err5²/err3, far below err5.
        assert!(bc < b5 && (bc - 10.0 * b5 * b5 / b3).abs() < 0.01 * bc);
    }

    #[test]
    fn measured_orders_of_step_and_dense_output() {
        let (order, dense_order) = measured_orders(&DOP853, 4);
        assert!((order - 8.0).abs() < 0.3, "global order {order}");
        assert!(dense_order > 6.7, "dense output order {dense_order}");
    }
}
