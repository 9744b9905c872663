//! The one small dense solver: the 3×3 (2D) and 4×4 (3D) moment systems of mDBC's ghost nodes
//! (`sph::mdbc`, in f32) and of the open boundaries' ghost interpolation (`zones::ghost`, in f64).
//!
//! Gaussian elimination with partial pivoting (the first row of largest magnitude in the column)
//! on the leading n×n block of a 4×4 array.

use std::ops::{Div, Mul, Neg, SubAssign};

/// The float types the solver runs in.
pub trait Real: Copy + PartialOrd + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self> + SubAssign {
    const ZERO: Self;
    const ONE: Self;
    fn abs(self) -> Self;
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    const ONE: f32 = 1.0;
    #[inline]
    fn abs(self) -> f32 {
        f32::abs(self)
    }
}

impl Real for f64 {
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    #[inline]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
}

/// Solves the leading n×n block of `m`·x = `rhs` (n ≤ 4): x and the determinant, None where a
/// pivot is exactly zero.
#[inline]
pub fn solve<T: Real>(mut m: [[T; 4]; 4], mut rhs: [T; 4], n: usize) -> Option<([T; 4], T)> {
    let mut det = T::ONE;
    for k in 0..n {
        let mut p = k;
        for r in k + 1..n {
            if m[r][k].abs() > m[p][k].abs() {
                p = r;
            }
        }
        if p != k {
            m.swap(p, k);
            rhs.swap(p, k);
            det = -det;
        }
        let piv = m[k][k];
        if piv == T::ZERO {
            return None;
        }
        det = det * piv;
        for r in k + 1..n {
            let f = m[r][k] / piv;
            for c in k..n {
                let d = f * m[k][c];
                m[r][c] -= d;
            }
            let d = f * rhs[k];
            rhs[r] -= d;
        }
    }
    let mut x = [T::ZERO; 4];
    for k in (0..n).rev() {
        let mut s = rhs[k];
        for c in k + 1..n {
            let d = m[k][c] * x[c];
            s -= d;
        }
        x[k] = s / m[k][k];
    }
    Some((x, det))
}

#[cfg(test)]
mod tests {
    use super::solve;

    #[test]
    fn solves_known_systems_in_both_precisions() {
        // 2x + y − z = 8, −3x − y + 2z = −11, −2x + y + 2z = −3: x = (2, 3, −1), det −1.
        let m = [
            [2.0, 1.0, -1.0, 0.0],
            [-3.0, -1.0, 2.0, 0.0],
            [-2.0, 1.0, 2.0, 0.0],
            [0.0; 4],
        ];
        let (x, det) = solve::<f64>(m, [8.0, -11.0, -3.0, 0.0], 3).expect("regular");
        assert!((x[0] - 2.0).abs() < 1e-12 && (x[1] - 3.0).abs() < 1e-12 && (x[2] + 1.0).abs() < 1e-12);
        assert!((det + 1.0).abs() < 1e-12);
        let m32 = m.map(|r| r.map(|v| v as f32));
        let (x32, _) = solve::<f32>(m32, [8.0, -11.0, -3.0, 0.0], 3).expect("regular");
        assert!((x32[0] - 2.0).abs() < 1e-5 && (x32[1] - 3.0).abs() < 1e-5 && (x32[2] + 1.0).abs() < 1e-5);
        assert!(solve::<f64>([[0.0; 4]; 4], [1.0; 4], 2).is_none());
    }
}
