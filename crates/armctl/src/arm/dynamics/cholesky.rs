//! In-place Cholesky factorisation `A = L·Lᵀ` of a small symmetric positive-definite matrix
//! held row-major in a fixed buffer, and the solve with its factor: the mass-matrix route to
//! forward dynamics.

use super::DynamicsError;

/// Factor the leading `n×n` block of `a` (row stride `stride`) in place: on return its lower
/// triangle holds `L`. Reads only the lower triangle. `Singular` names the first joint whose
/// pivot is not positive.
#[inline]
pub(crate) fn factor(a: &mut [f64], n: usize, stride: usize) -> Result<(), DynamicsError> {
    for j in 0..n {
        let mut d = a[j * stride + j];
        for k in 0..j {
            let l = a[j * stride + k];
            d -= l * l;
        }
        let scale = 1e-12 * (1.0 + a[j * stride + j].abs());
        // Written so that a NaN pivot is refused too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d > scale) {
            return Err(DynamicsError::Singular { joint: j });
        }
        let ljj = d.sqrt();
        a[j * stride + j] = ljj;
        let inv = 1.0 / ljj;
        for i in (j + 1)..n {
            let mut s = a[i * stride + j];
            for k in 0..j {
                s -= a[i * stride + k] * a[j * stride + k];
            }
            a[i * stride + j] = s * inv;
        }
    }
    Ok(())
}

/// Solve `L·Lᵀ x = b` in place in `b[..n]`, with `L` from [`factor`].
#[inline]
pub(crate) fn solve(l: &[f64], n: usize, stride: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * stride + k] * b[k];
        }
        b[i] = s / l[i * stride + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[k * stride + i] * b[k];
        }
        b[i] = s / l[i * stride + i];
    }
}
