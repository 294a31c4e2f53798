//! Dense linear algebra on small matrices held row-major in fixed buffers, for the inner loops
//! of the dynamics and the plant: the one Cholesky factorisation of the crate, its solve and
//! the inverse it gives. Allocation-free; every function reads and writes only the leading
//! `n×n` block of a matrix stored with row stride `stride` (element `(r, c)` at
//! `r·stride + c`).

use crate::MAX_DOF;

/// A square matrix of at most [`MAX_DOF`] rows, row-major with stride [`MAX_DOF`].
pub(crate) type Mat = [f64; MAX_DOF * MAX_DOF];

/// Index of element `(r, c)` of a [`Mat`].
#[inline(always)]
pub(crate) const fn ix(r: usize, c: usize) -> usize {
    r * MAX_DOF + c
}

/// Smallest pivot accepted, relative to the diagonal entry it comes from: below it the
/// matrix is taken as singular (the row is, to rounding, a combination of the rows before it).
pub(crate) const PIVOT_TOLERANCE: f64 = 1e-12;

/// The factorisation broke down: the matrix is not (numerically) positive definite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NotPositiveDefinite {
    /// Row (0-based) whose pivot failed: what is left of its diagonal after the rows before it
    /// are taken out is not above [`PIVOT_TOLERANCE`] times the diagonal entry.
    pub pivot: usize,
    /// That remainder (NaN when the matrix holds a NaN).
    pub value: f64,
}

/// Factor the leading `n×n` block of the symmetric `a` (row stride `stride`) in place as
/// `A = L·Lᵀ`: on success its lower triangle holds `L` (the upper triangle is not read or
/// written). On failure `a` is partly overwritten and the error names the first pivot that is
/// not positive (NaN and infinite entries fail too).
#[inline]
pub(crate) fn cholesky(a: &mut [f64], n: usize, stride: usize) -> Result<(), NotPositiveDefinite> {
    for j in 0..n {
        let diagonal = a[j * stride + j];
        let mut d = diagonal;
        for k in 0..j {
            let l = a[j * stride + k];
            d -= l * l;
        }
        // Written so that a NaN pivot is refused too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d > PIVOT_TOLERANCE * diagonal.abs()) || !d.is_finite() {
            return Err(NotPositiveDefinite { pivot: j, value: d });
        }
        let d = d.sqrt();
        a[j * stride + j] = d;
        for i in j + 1..n {
            let mut s = a[i * stride + j];
            for k in 0..j {
                s -= a[i * stride + k] * a[j * stride + k];
            }
            a[i * stride + j] = s / d;
        }
    }
    Ok(())
}

/// Solve `L·Lᵀ·x = b` in place in `b[..n]` (`b` becomes `x`), with `l` the factor from
/// [`cholesky`] (same stride).
#[inline]
pub(crate) fn cholesky_solve(l: &[f64], n: usize, stride: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * stride + k] * b[k];
        }
        b[i] = s / l[i * stride + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * stride + i] * b[k];
        }
        b[i] = s / l[i * stride + i];
    }
}

/// The inverse of a symmetric positive-definite matrix from its Cholesky factor `l`, into
/// `inv` (full and exactly symmetric): `A⁻¹ = L⁻ᵀ·L⁻¹`, with `L⁻¹` by forward substitution
/// (about n³/3 multiply-adds in all). `li` is work space (its lower triangle becomes `L⁻¹`);
/// nothing in it is read before it is written, so it needs no clearing. All three share the
/// stride [`MAX_DOF`].
#[inline]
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

    const B: [[f64; 4]; 4] = [
        [4.0, 1.0, 0.5, 0.2],
        [1.0, 3.0, 0.3, 0.1],
        [0.5, 0.3, 2.0, 0.4],
        [0.2, 0.1, 0.4, 1.5],
    ];

    fn mat(rows: &[[f64; 4]]) -> Mat {
        let mut a: Mat = [0.0; MAX_DOF * MAX_DOF];
        for (r, row) in rows.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                a[ix(r, c)] = *v;
            }
        }
        a
    }

    #[test]
    fn factor_solve_and_inverse_of_an_spd_matrix() {
        let n = 4;
        let a = mat(&B);
        let mut l = a;
        cholesky(&mut l, n, MAX_DOF).unwrap();
        // L·Lᵀ rebuilds A.
        for r in 0..n {
            for c in 0..=r {
                let p: f64 = (0..=c).map(|k| l[ix(r, k)] * l[ix(c, k)]).sum();
                assert!((p - B[r][c]).abs() < 1e-14, "({r}, {c}): {p}");
            }
        }
        let mut inv = [0.0; MAX_DOF * MAX_DOF];
        let mut li = [f64::NAN; MAX_DOF * MAX_DOF];
        cholesky_inverse(&l, n, &mut inv, &mut li);
        for (r, row) in B.iter().enumerate() {
            for c in 0..n {
                let p: f64 = row.iter().enumerate().map(|(k, b)| b * inv[ix(k, c)]).sum();
                let e = if r == c { 1.0 } else { 0.0 };
                assert!((p - e).abs() < 1e-13);
            }
        }
        let x0 = [1.0, -2.0, 0.5, 3.0];
        let mut b: Vec<f64> = (0..n)
            .map(|r| (0..n).map(|c| B[r][c] * x0[c]).sum())
            .collect();
        cholesky_solve(&l, n, MAX_DOF, &mut b);
        for (x, e) in b.iter().zip(x0) {
            assert!((x - e).abs() < 1e-14, "{x} vs {e}");
        }
        // Any stride: the same factor from a packed 4×4.
        let mut packed: Vec<f64> = B.iter().flatten().copied().collect();
        cholesky(&mut packed, n, n).unwrap();
        for r in 0..n {
            for c in 0..=r {
                assert_eq!(packed[r * n + c], l[ix(r, c)]);
            }
        }
    }

    #[test]
    fn the_failing_pivot_is_named_not_the_first_non_positive_diagonal() {
        // Row 2 = row 0 + row 1 in a matrix with a positive diagonal throughout: the first two
        // pivots are fine, the third has nothing left.
        let rows = [
            [2.0, 1.0, 3.0, 0.0],
            [1.0, 2.0, 3.0, 0.0],
            [3.0, 3.0, 6.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        let mut a = mat(&rows);
        let e = cholesky(&mut a, 4, MAX_DOF).unwrap_err();
        assert_eq!(e.pivot, 2);
        assert!(e.value.abs() < 1e-12, "{}", e.value);
        // A negative diagonal fails where it is; a NaN fails too.
        let mut a = mat(&B);
        a[ix(1, 1)] = -1.0;
        assert_eq!(cholesky(&mut a, 4, MAX_DOF).unwrap_err().pivot, 1);
        let mut a = mat(&B);
        a[ix(3, 2)] = f64::NAN;
        assert_eq!(cholesky(&mut a, 4, MAX_DOF).unwrap_err().pivot, 3);
        // A pivot that rounding leaves barely positive is refused, relative to its row's scale:
        // the same singular matrix scaled by 1e-9 still fails at row 2.
        let scaled: Vec<[f64; 4]> = rows.iter().map(|r| r.map(|v| v * 1e-9)).collect();
        let mut a = mat(&scaled);
        assert_eq!(cholesky(&mut a, 4, MAX_DOF).unwrap_err().pivot, 2);
        // While a tiny but well-conditioned matrix is accepted.
        let tiny: Vec<[f64; 4]> = B.iter().map(|r| r.map(|v| v * 1e-15)).collect();
        let mut a = mat(&tiny);
        cholesky(&mut a, 4, MAX_DOF).unwrap();
    }
}
