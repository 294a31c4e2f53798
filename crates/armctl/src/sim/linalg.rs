//! Dense symmetric positive-definite linear algebra on small fixed-size arrays (row-major,
//! `MAX_DOF` stride), allocation-free, for the plant's inner loop.

use crate::MAX_DOF;

/// A square matrix of at most `MAX_DOF` rows, row-major with stride `MAX_DOF`.
pub(crate) type Mat = [f64; MAX_DOF * MAX_DOF];

/// Index of element (r, c).
#[inline(always)]
pub(crate) const fn ix(r: usize, c: usize) -> usize {
    r * MAX_DOF + c
}

/// In-place Cholesky factorisation `A = L·Lᵀ` of the leading `n×n` block; the lower triangle
/// of `a` becomes `L`. Returns false (leaving `a` partly overwritten) if `A` is not positive
/// definite (a pivot ≤ 0 or not finite).
pub(crate) fn cholesky(a: &mut Mat, n: usize) -> bool {
    for j in 0..n {
        let mut d = a[ix(j, j)];
        for k in 0..j {
            d -= a[ix(j, k)] * a[ix(j, k)];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[ix(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[ix(i, j)];
            for k in 0..j {
                s -= a[ix(i, k)] * a[ix(j, k)];
            }
            a[ix(i, j)] = s / d;
        }
    }
    true
}

/// Solve `L·Lᵀ·x = b` in place (`b` becomes `x`) with the factor from [`cholesky`].
pub(crate) fn cholesky_solve(l: &Mat, n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[ix(i, k)] * b[k];
        }
        b[i] = s / l[ix(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[ix(k, i)] * b[k];
        }
        b[i] = s / l[ix(i, i)];
    }
}

/// The inverse of an SPD matrix, from its Cholesky factor `l`, into `inv` (full, symmetric):
/// `A⁻¹ = L⁻ᵀ·L⁻¹`, with `L⁻¹` by forward substitution (about n³/3 multiply-adds in all).
/// `li` is work space (its lower triangle becomes `L⁻¹`); nothing in it is read before it is
/// written, so it needs no clearing.
pub(crate) fn cholesky_inverse(l: &Mat, n: usize, inv: &mut Mat, li: &mut Mat) {
    for c in 0..n {
        li[ix(c, c)] = 1.0 / l[ix(c, c)];
        for r in c + 1..n {
            let mut s = 0.0;
            for k in c..r {
                s -= l[ix(r, k)] * li[ix(k, c)];
            }
            li[ix(r, c)] = s / l[ix(r, r)];
        }
    }
    // (L⁻ᵀ·L⁻¹)_rc = Σ_{k ≥ max(r, c)} L⁻¹_kr · L⁻¹_kc; computed once per pair, mirrored, so the
    // result is exactly symmetric.
    for r in 0..n {
        for c in r..n {
            let mut s = 0.0;
            for k in c..n {
                s += li[ix(k, r)] * li[ix(k, c)];
            }
            inv[ix(r, c)] = s;
            inv[ix(c, r)] = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_of_an_spd_matrix() {
        let n = 4;
        let mut a: Mat = [0.0; MAX_DOF * MAX_DOF];
        let b = [[4.0, 1.0, 0.5, 0.2], [1.0, 3.0, 0.3, 0.1], [0.5, 0.3, 2.0, 0.4], [0.2, 0.1, 0.4, 1.5]];
        for r in 0..n {
            for c in 0..n {
                a[ix(r, c)] = b[r][c];
            }
        }
        let mut l = a;
        assert!(cholesky(&mut l, n));
        let mut inv = [0.0; MAX_DOF * MAX_DOF];
        let mut li = [f64::NAN; MAX_DOF * MAX_DOF];
        cholesky_inverse(&l, n, &mut inv, &mut li);
        for r in 0..n {
            for c in 0..n {
                let p: f64 = (0..n).map(|k| b[r][k] * inv[ix(k, c)]).sum();
                let e = if r == c { 1.0 } else { 0.0 };
                assert!((p - e).abs() < 1e-13);
            }
        }
        let mut bad = a;
        bad[ix(2, 2)] = -1.0;
        assert!(!cholesky(&mut bad, n));
    }
}
