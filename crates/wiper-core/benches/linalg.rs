//! The 3×3 solve of every right-hand side evaluation: the hand-written equilibrated Cramer's rule
//! (`linalg::solve3`) against nalgebra's LU with partial pivoting, side by side on the same
//! systems (slip-like scaling: accelerations and a force); and the stage sums of a Runge-Kutta
//! step, y + h Σ a_ij k_j over Tsitouras' 7 stages, on `[f64; 4]` arrays (as `integrate::rk`
//! does) against nalgebra's `SVector<f64, 4>`. `cargo bench -p wiper-core --bench linalg`.
use nalgebra::{Matrix3, SVector, Vector3};
use wiper_core::numeric::linalg::solve3;

fn systems() -> Vec<([[f64; 3]; 3], [f64; 3])> {
    (0..64)
        .map(|k| {
            let s = 1.0 + 0.01 * k as f64;
            (
                [[4.2e-11 * s, 1.1e-12, -2.9e-3 * s], [1.1e-12, 1.3e-12 * s, 6.0e-4], [-0.5 * s, 0.2, 1.0]],
                [1.0e-4 * s, -3.0e-6, 0.05 * s],
            )
        })
        .collect()
}

fn main() {
    divan::main();
}

#[divan::bench]
fn cramer_solve3(b: divan::Bencher) {
    let sys = systems();
    b.bench(|| sys.iter().map(|(a, r)| solve3(divan::black_box(*a), divan::black_box(*r)).unwrap()[2]).sum::<f64>());
}

#[divan::bench]
fn nalgebra_lu(b: divan::Bencher) {
    let sys = systems();
    b.bench(|| {
        sys.iter()
            .map(|(a, r)| {
                let m = Matrix3::from_fn(|i, j| divan::black_box(a[i][j]));
                m.lu().solve(&Vector3::from(divan::black_box(*r))).unwrap()[2]
            })
            .sum::<f64>()
    });
}

/// A lower-triangular 7-stage coupling matrix and stage values (Tsitouras-like sizes).
fn stages() -> ([[f64; 7]; 7], [[f64; 4]; 7]) {
    let a = std::array::from_fn(|i| std::array::from_fn(|j| if j < i { 0.1 + 0.01 * (i * 7 + j) as f64 } else { 0.0 }));
    let k = std::array::from_fn(|j| std::array::from_fn(|c| 1.0 + 0.3 * j as f64 - 0.2 * c as f64));
    (a, k)
}

#[divan::bench]
fn stage_sums_arrays(b: divan::Bencher) {
    let (a, k) = stages();
    let y = [0.1, 2.0, -0.3, 15.0];
    b.bench(|| {
        let (a, k, h) = (divan::black_box(&a), divan::black_box(&k), divan::black_box(1e-5));
        (1..7)
            .map(|s| {
                let ys: [f64; 4] = std::array::from_fn(|i| y[i] + h * (0..s).map(|j| a[s][j] * k[j][i]).sum::<f64>());
                ys[3]
            })
            .sum::<f64>()
    });
}

#[divan::bench]
fn stage_sums_nalgebra(b: divan::Bencher) {
    let (a, k) = stages();
    let y = SVector::<f64, 4>::new(0.1, 2.0, -0.3, 15.0);
    let k: [SVector<f64, 4>; 7] = k.map(SVector::from);
    b.bench(|| {
        let (a, k, h) = (divan::black_box(&a), divan::black_box(&k), divan::black_box(1e-5));
        (1..7)
            .map(|s| {
                let sum = (0..s).fold(SVector::<f64, 4>::zeros(), |acc, j| acc + k[j] * a[s][j]);
                (y + sum * h)[3]
            })
            .sum::<f64>()
    });
}
