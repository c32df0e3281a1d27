//! Dense solve of the small linear systems of the slip (3×3) and stick (4×4) states.

use crate::real::Real;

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
