//! Solves of the small linear systems of the slip (3×3) and stick (4×4) states: a direct 3×3
//! solve for the hot path, and Gaussian elimination with pivoting for the general case.

use crate::numeric::real::Real;

/// Solves `a x = b` by Gaussian elimination with row equilibration and partial pivoting.
/// Returns `None` when a pivot is below `1e-13` of its row scale (numerically singular).
pub fn solve<T: Real, const K: usize>(mut a: [[T; K]; K], mut b: [T; K]) -> Option<[T; K]> {
    // Equilibrate: the rows mix forces (N), moments (N m) and lengths, of very different size.
    for i in 0..K {
        let s = a[i].iter().fold(0.0f64, |m, v| m.max(v.re().abs()));
        if s == 0.0 || !s.is_finite() {
            return None;
        }
        let inv = T::c(1.0 / s);
        for v in a[i].iter_mut() {
            *v = *v * inv;
        }
        b[i] = b[i] * inv;
    }
    for col in 0..K {
        let piv = (col..K).max_by(|&i, &j| a[i][col].re().abs().total_cmp(&a[j][col].re().abs()))?;
        if a[piv][col].re().abs() < 1e-13 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..K {
            let m = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (v, pv) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *v = *v - m * *pv;
            }
            b[row] = b[row] - m * b[col];
        }
    }
    let mut x = b;
    for row in (0..K).rev() {
        let mut s = x[row];
        for k in row + 1..K {
            s = s - a[row][k] * x[k];
        }
        x[row] = s / a[row][row];
    }
    Some(x)
}

/// Solves the 3×3 system `a x = b` by Cramer's rule, which is invariant to the scaling of rows
/// and columns (the unknowns mix accelerations and forces of very different size). `None` when
/// the determinant of the row- and column-equilibrated matrix is below 1e-13 (numerically singular).
/// Hand-written rather than nalgebra's LU because it is twice as fast (1.06 µs against 2.1-2.8 µs
/// per 64 systems, `benches/linalg.rs`) and generic over the dual numbers of the guards' rates.
/// Always inlined: the 5° round trip takes 36.0 ms against 38.8 ms with a call (side by side).
#[inline(always)]
pub fn solve3<T: Real>(a: [[T; 3]; 3], b: [T; 3]) -> Option<[T; 3]> {
    let row_max = |r: &[T; 3]| r[0].re().abs().max(r[1].re().abs()).max(r[2].re().abs());
    let r = [row_max(&a[0]), row_max(&a[1]), row_max(&a[2])];
    let c0 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
    let c1 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
    let c2 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
    let det = a[0][0] * c0 + a[0][1] * c1 + a[0][2] * c2;
    // The equilibrated columns' maxima are at most 1, so a scaled determinant of at least 1e-13
    // passes the test below without it: the fast path of nearly every call. Skipping the test's
    // divisions and maxima there makes the 5° round trip 5% faster (52.1 → 49.6 ms side by side),
    // with the same results bit for bit.
    let prod = r[0] * r[1] * r[2];
    // Normal magnitudes only: a subnormal row maximum, or a product so small that 1e-13 of it
    // underflows, is left to the full test (an adversarial fuzz found those differ otherwise).
    let threshold = 1e-13 * prod;
    let clearly_regular = threshold.is_normal() && r.iter().all(|v| v.is_normal()) && det.re().abs() >= threshold;
    if !clearly_regular && singular(&a, &r, det.re()) {
        return None;
    }
    let inv = T::c(1.0) / det;
    let x0 =
        (b[0] * c0 + a[0][1] * (a[1][2] * b[2] - b[1] * a[2][2]) + a[0][2] * (b[1] * a[2][1] - a[1][1] * b[2])) * inv;
    let x1 =
        (a[0][0] * (b[1] * a[2][2] - a[1][2] * b[2]) + b[0] * c1 + a[0][2] * (a[1][0] * b[2] - b[1] * a[2][0])) * inv;
    let x2 =
        (a[0][0] * (a[1][1] * b[2] - b[1] * a[2][1]) + a[0][1] * (b[1] * a[2][0] - a[1][0] * b[2]) + b[0] * c2) * inv;
    Some([x0, x1, x2])
}

/// Whether the row- and column-equilibrated determinant of `a` (row maxima `r`, determinant
/// `det`) is below 1e-13 of the product of its columns' maxima, or a row is zero or not finite.
#[cold]
fn singular<T: Real>(a: &[[T; 3]; 3], r: &[f64; 3], det: f64) -> bool {
    let inv_r = r.map(|v| 1.0 / v);
    if !inv_r.iter().all(|v| v.is_finite()) {
        return true;
    }
    let col_max = |j: usize| {
        (a[0][j].re().abs() * inv_r[0]).max(a[1][j].re().abs() * inv_r[1]).max(a[2][j].re().abs() * inv_r[2])
    };
    let scaled_det = det.abs() * inv_r[0] * inv_r[1] * inv_r[2];
    scaled_det.is_nan() || scaled_det < 1e-13 * col_max(0) * col_max(1) * col_max(2)
}

/// The LU factors of a K×K matrix with partial pivoting (row permutation `perm`): a stiff
/// method's iteration matrix, factored once per step and solved against each of its stages.
#[derive(Clone, Copy, Debug)]
pub struct Lu<const K: usize> {
    lu: [[f64; K]; K],
    perm: [usize; K],
}

impl<const K: usize> Lu<K> {
    /// Factors `a`; `None` when a pivot is below `1e-14` of the largest entry of its column
    /// (numerically singular) or not finite.
    pub fn factor(mut a: [[f64; K]; K]) -> Option<Lu<K>> {
        let mut perm: [usize; K] = std::array::from_fn(|i| i);
        for col in 0..K {
            let scale = (0..K).fold(0.0f64, |m, r| m.max(a[r][col].abs()));
            let piv = (col..K).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
            let pivot = a[piv][col];
            if pivot.is_nan() || pivot.abs() <= 1e-14 * scale || !pivot.is_finite() {
                return None;
            }
            a.swap(col, piv);
            perm.swap(col, piv);
            let pivot_row = a[col];
            for row in a.iter_mut().skip(col + 1) {
                let m = row[col] / pivot_row[col];
                row[col] = m;
                for (v, p) in row[col + 1..].iter_mut().zip(&pivot_row[col + 1..]) {
                    *v -= m * p;
                }
            }
        }
        Some(Lu { lu: a, perm })
    }

    /// Solves `a x = b` with the factors of `a`.
    pub fn solve(&self, b: &[f64; K]) -> [f64; K] {
        let mut x: [f64; K] = std::array::from_fn(|i| b[self.perm[i]]);
        for row in 0..K {
            for k in 0..row {
                x[row] -= self.lu[row][k] * x[k];
            }
        }
        for row in (0..K).rev() {
            for k in row + 1..K {
                x[row] -= self.lu[row][k] * x[k];
            }
            x[row] /= self.lu[row][row];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direct_3x3_agrees_with_elimination() {
        let a = [[2.0, -1.0, 0.5], [1e-4, 3e-4, -2e-4], [7.0, 0.0, 1.0]];
        let b = [1.0, -2e-4, 3.0];
        let (x, y) = (solve3(a, b).unwrap(), solve(a, b).unwrap());
        for i in 0..3 {
            assert!((x[i] - y[i]).abs() < 1e-14 * y[i].abs().max(1.0), "{x:?} vs {y:?}");
        }
        assert!(solve3([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]], [1.0, 2.0, 3.0]).is_none());
        // Singular with tiny rows, where 1e-13 of the row maxima's product underflows to 0 and the
        // fast path alone would take a zero determinant for regular (an adversarial fuzz's case).
        let tiny = [[1e-250, 0.0, 0.0], [0.0, 1e-31, 1e-31], [0.0, 1e-31, 1e-31]];
        assert!(solve3(tiny, [1.0, 1.0, 1.0]).is_none());
        // A regular system with a subnormal row is left to the full test, which rejects it.
        assert!(solve3([[1e-310, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [1.0; 3]).is_none());
    }

    #[test]
    fn solves_badly_scaled_system_and_detects_singular() {
        let a = [[1e-6, 2e-6, 0.0], [3.0, 1.0, 1.0], [0.0, 1e3, 4e3]];
        let x = [0.5, -2.0, 3.0];
        let b: [f64; 3] = std::array::from_fn(|i| (0..3).map(|k| a[i][k] * x[k]).sum());
        let s = solve(a, b).unwrap();
        for i in 0..3 {
            assert!((s[i] - x[i]).abs() < 1e-12, "{s:?}");
        }
        assert!(solve([[1.0, 2.0], [2.0, 4.0]], [1.0, 2.0]).is_none());
    }

    #[test]
    fn lu_solves_what_it_factors_and_refuses_a_singular_matrix() {
        let a = [[4.0, -2.0, 1.0, 0.5], [1e-3, 3.0, -1.0, 2.0], [2.0, 1.0, 1e-8, -1.0], [0.0, 5.0, 1.0, 1.0]];
        let x = [1.0, -2.0, 0.5, 3.0];
        let b: [f64; 4] = std::array::from_fn(|i| (0..4).map(|j| a[i][j] * x[j]).sum());
        let y = Lu::factor(a).unwrap().solve(&b);
        assert!(x.iter().zip(&y).all(|(p, q)| (p - q).abs() < 1e-13), "{y:?}");
        assert!(Lu::factor([[1.0, 2.0], [2.0, 4.0]]).is_none() && Lu::factor([[f64::NAN, 0.0], [0.0, 1.0]]).is_none());
    }
}
