//! The 3×3 solve of every right-hand side evaluation: the hand-written equilibrated Cramer's rule
//! (`linalg::solve3`) against nalgebra's LU with partial pivoting, side by side on the same
//! systems (slip-like scaling: accelerations and a force). `cargo bench -p wiper-core --bench linalg`.
use nalgebra::{Matrix3, Vector3};
use wiper_core::linalg::solve3;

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
