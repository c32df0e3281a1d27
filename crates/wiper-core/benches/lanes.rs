//! Could SIMD lanes across runs pay (issue 9)? The model is generic over its scalar, so a
//! 4-lane scalar gives the right-hand side of 4 runs at once; this times it against 4 scalar
//! evaluations, side by side. `cargo bench -p wiper-core --bench lanes`. Runs in lanes drift
//! apart in their discrete states; `lanes_x4_mixed` times 4 lanes of which some stick and some
//! slip: both branches are evaluated on all lanes and each lane keeps its own (the friction
//! branch decides the linear system, so it cannot be a per-lane constant as the contact branch
//! could). `lanes_x4_unified` is the best mixed design: the rows once, both branches' systems
//! assembled, each lane's picked, one 4-lane solve. Against `scalar_x4_mixed`, 2 runs in each
//! state. Measured side by side (fastest, this 2-core machine): same state 1.6-1.7×, mixed
//! 0.85×, unified 1.23×; MODEL.md ("Lanes across runs") has why that does not pay.
use std::ops::{Add, Div, Mul, Neg, Sub};

use wiper_core::model::blade::Model;
use wiper_core::numeric::real::Real;
use wiper_core::{Contact, Mode, Params, Tip};

/// Four lanes of f64.
#[derive(Clone, Copy, Debug, PartialEq)]
struct X4([f64; 4]);

macro_rules! op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for X4 {
            type Output = X4;
            #[inline(always)]
            fn $f(self, o: X4) -> X4 {
                X4([self.0[0] $op o.0[0], self.0[1] $op o.0[1], self.0[2] $op o.0[2], self.0[3] $op o.0[3]])
            }
        }
    };
}
op!(Add, add, +);
op!(Sub, sub, -);
op!(Mul, mul, *);
op!(Div, div, /);
impl Neg for X4 {
    type Output = X4;
    #[inline(always)]
    fn neg(self) -> X4 {
        X4(self.0.map(|v| -v))
    }
}
impl Real for X4 {
    #[inline(always)]
    fn c(v: f64) -> Self {
        X4([v; 4])
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.0[0]
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let sc = self.0.map(libm::sincos);
        (X4(sc.map(|p| p.0)), X4(sc.map(|p| p.1)))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        X4(self.0.map(f64::exp))
    }
    fn spow(self, n: f64) -> Self {
        X4(self.0.map(|x| x.spow(n)))
    }
    fn sqrt(self) -> Self {
        X4(self.0.map(f64::sqrt))
    }
}

fn states() -> ([[f64; 4]; 4], [f64; 4]) {
    (
        [[0.1, 3.0, -0.2, 20.0], [-0.3, -5.0, 0.4, 8.0], [0.05, 1.0, 0.1, -30.0], [0.2, -2.0, -0.5, 12.0]],
        [0.1, 0.7, 1.3, 2.1],
    )
}

fn main() {
    divan::main();
}

#[divan::bench(args = ["slip", "stick"])]
fn scalar_x4(b: divan::Bencher, state: &str) {
    let m = Model::new(&Params::table1());
    let tip = if state == "slip" { Tip::Slip { dir: 1 } } else { Tip::Stick { alpha: 0.0 } };
    let mode = Mode { tip, contact: Contact::Free };
    let (xs, ts) = states();
    b.bench(|| {
        let mut acc = 0.0;
        for k in 0..4 {
            acc += m.eval(mode, divan::black_box(ts[k]), &divan::black_box(xs[k])).map_or(0.0, |e| e.n);
        }
        acc
    });
}

#[divan::bench(args = ["slip", "stick"])]
fn lanes_x4(b: divan::Bencher, state: &str) {
    let m = Model::new(&Params::table1());
    let tip = if state == "slip" { Tip::Slip { dir: 1 } } else { Tip::Stick { alpha: 0.0 } };
    let mode = Mode { tip, contact: Contact::Free };
    let (xs, ts) = states();
    let x: [X4; 4] = std::array::from_fn(|i| X4([xs[0][i], xs[1][i], xs[2][i], xs[3][i]]));
    let t = X4(ts);
    b.bench(|| m.eval(mode, divan::black_box(t), &divan::black_box(x)).map_or(0.0, |e| e.n.0[0]));
}

#[divan::bench]
fn scalar_x4_mixed(b: divan::Bencher) {
    let m = Model::new(&Params::table1());
    let (stick, slip) = (Tip::Stick { alpha: 0.0 }, Tip::Slip { dir: 1 });
    let modes = [stick, slip, stick, slip].map(|tip| Mode { tip, contact: Contact::Free });
    let (xs, ts) = states();
    b.bench(|| {
        let mut acc = 0.0;
        for k in 0..4 {
            acc += m.eval(modes[k], divan::black_box(ts[k]), &divan::black_box(xs[k])).map_or(0.0, |e| e.n);
        }
        acc
    });
}

#[divan::bench]
fn lanes_x4_mixed(b: divan::Bencher) {
    let m = Model::new(&Params::table1());
    let stick = Mode { tip: Tip::Stick { alpha: 0.0 }, contact: Contact::Free };
    let slip = Mode { tip: Tip::Slip { dir: 1 }, contact: Contact::Free };
    let in_stick = [true, false, true, false];
    let (xs, ts) = states();
    let x: [X4; 4] = std::array::from_fn(|i| X4([xs[0][i], xs[1][i], xs[2][i], xs[3][i]]));
    let t = X4(ts);
    b.bench(|| {
        let (x, t) = (divan::black_box(x), divan::black_box(t));
        let (a, c) = (m.eval(stick, t, &x), m.eval(slip, t, &x));
        match (a, c) {
            (Ok(a), Ok(c)) => (0..4).map(|k| if in_stick[k] { a.n.0[k] } else { c.n.0[k] }).sum(),
            _ => 0.0,
        }
    });
}

/// The best a lane design can do with mixed states: the rows once for all lanes, both friction
/// branches' 3×3 systems assembled from them, each lane's system chosen by a mask, and one
/// 4-lane solve (the stick system always pivots on b41 here, enough for a cost measure).
#[divan::bench]
fn lanes_x4_unified(b: divan::Bencher) {
    use wiper_core::model::friction::mu_dynamic;
    use wiper_core::numeric::linalg::solve3;
    let m = Model::new(&Params::table1());
    let in_stick = [true, false, true, false];
    let alpha = X4([0.0; 4]);
    let (xs, ts) = states();
    let x: [X4; 4] = std::array::from_fn(|i| X4([xs[0][i], xs[1][i], xs[2][i], xs[3][i]]));
    let t = X4(ts);
    let pick = |s: X4, l: X4| X4(std::array::from_fn(|k| if in_stick[k] { s.0[k] } else { l.0[k] }));
    b.bench(|| {
        let (x, t) = (divan::black_box(x), divan::black_box(t));
        let wiper_core::model::glass::Terms { rows: rw, b4: [b41, b42], tip } = m.rows(Contact::Free, t, &x);
        let (v3, v3d, rest) = (tip.v3, tip.v3d, tip.v3dd_rest);
        // Slip: unknowns θ̈, φ̈, N with f = −μ_d N.
        let mu = mu_dynamic(&m.p, 1, v3d);
        // Stick: θ̈ = cst + lin φ̈ from the constraint row; unknowns φ̈, N, f.
        let q4 = -rest - X4::c(m.beta1_si) * v3d - X4::c(m.beta2_si) * (v3 - alpha);
        let (cst, lin) = (q4 / b41, -b42 / b41);
        let a: [[X4; 3]; 3] = std::array::from_fn(|i| {
            let slip = [rw.a[i][0], rw.a[i][1], -(rw.n[i] - mu * rw.q[i])];
            let stick = [rw.a[i][1] + rw.a[i][0] * lin, -rw.n[i], -rw.q[i]];
            std::array::from_fn(|j| pick(stick[j], slip[j]))
        });
        let r: [X4; 3] = std::array::from_fn(|i| pick(rw.r[i] - rw.a[i][0] * cst, rw.r[i]));
        solve3(a, r).map_or(0.0, |z| z[1].0.iter().sum())
    });
}
