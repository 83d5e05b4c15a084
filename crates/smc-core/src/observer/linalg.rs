//! Small dense linear algebra in `f64` for the observers' construction:
//! the matrix exponential (exact discretisation) and observer pole
//! placement. Run once, when an observer is built, never per step; always
//! in `f64`, so that an `f32` observer gets the same gains, rounded once,
//! on the host and on a microcontroller.

/// An `N x N` matrix, row-major.
pub(crate) type Mat<const N: usize> = [[f64; N]; N];

// Every function is a `const fn` (so that an observer can be built by the
// compiler, see `crate::const_build`), hence `while` loops instead of `for`:
// the same operations in the same order either way, so a run-time and a
// compile-time construction agree bit for bit.

pub(crate) const fn identity<const N: usize>() -> Mat<N> {
    let mut m = [[0.0; N]; N];
    let mut i = 0;
    while i < N {
        m[i][i] = 1.0;
        i += 1;
    }
    m
}

pub(crate) const fn mul<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    let mut c = [[0.0; N]; N];
    let mut i = 0;
    while i < N {
        let mut j = 0;
        while j < N {
            let mut s = 0.0;
            let mut k = 0;
            while k < N {
                s += a[i][k] * b[k][j];
                k += 1;
            }
            c[i][j] = s;
            j += 1;
        }
        i += 1;
    }
    c
}

pub(crate) const fn mul_vec<const N: usize>(a: &Mat<N>, x: &[f64; N]) -> [f64; N] {
    let mut y = [0.0; N];
    let mut i = 0;
    while i < N {
        let mut s = 0.0;
        let mut k = 0;
        while k < N {
            s += a[i][k] * x[k];
            k += 1;
        }
        y[i] = s;
        i += 1;
    }
    y
}

const fn norm1<const N: usize>(a: &Mat<N>) -> f64 {
    let mut best = 0.0;
    let mut j = 0;
    while j < N {
        let mut s = 0.0;
        let mut i = 0;
        while i < N {
            s += a[i][j].abs();
            i += 1;
        }
        if s > best {
            best = s;
        }
        j += 1;
    }
    best
}

const fn all_finite<const N: usize>(v: &[f64; N]) -> bool {
    let mut i = 0;
    while i < N {
        if !v[i].is_finite() {
            return false;
        }
        i += 1;
    }
    true
}

/// `exp(A)` by scaling and squaring: `A` is halved until `||A||_1 <= 1/2`,
/// the Taylor series is summed to 20 terms (truncation below `1e-30`
/// relative for that norm), and the result squared back. `None` for a
/// non-finite matrix or one so large that the squaring would overflow.
pub(crate) const fn expm<const N: usize>(a: &Mat<N>) -> Option<Mat<N>> {
    let n1 = norm1(a);
    if !n1.is_finite() || n1 > 1e6 {
        return None;
    }
    let mut squarings = 0u32;
    let mut scale = 1.0;
    while n1 * scale > 0.5 {
        scale *= 0.5;
        squarings += 1;
    }
    let mut x = *a;
    let mut i = 0;
    while i < N {
        let mut j = 0;
        while j < N {
            x[i][j] *= scale;
            j += 1;
        }
        i += 1;
    }
    let mut sum = identity::<N>();
    let mut term = identity::<N>();
    let mut k = 1;
    while k <= 20 {
        term = mul(&term, &x);
        let inv = 1.0 / (k as f64);
        let mut i = 0;
        while i < N {
            let mut j = 0;
            while j < N {
                term[i][j] *= inv;
                sum[i][j] += term[i][j];
                j += 1;
            }
            i += 1;
        }
        k += 1;
    }
    while squarings > 0 {
        sum = mul(&sum, &sum);
        squarings -= 1;
    }
    let mut i = 0;
    while i < N {
        if !all_finite(&sum[i]) {
            return None;
        }
        i += 1;
    }
    Some(sum)
}

/// Solves `A x = b` by Gaussian elimination with partial pivoting; `None`
/// when `A` is singular to working precision.
pub(crate) const fn solve<const N: usize>(a: &Mat<N>, b: &[f64; N]) -> Option<[f64; N]> {
    let mut m = *a;
    let mut x = *b;
    let scale = norm1(a);
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let mut col = 0;
    while col < N {
        let mut piv = col;
        let mut r = col + 1;
        while r < N {
            if m[r][col].abs() > m[piv][col].abs() {
                piv = r;
            }
            r += 1;
        }
        if m[piv][col].abs() <= 1e-14 * scale {
            return None;
        }
        let row = m[col];
        m[col] = m[piv];
        m[piv] = row;
        let v = x[col];
        x[col] = x[piv];
        x[piv] = v;
        let mut r = col + 1;
        while r < N {
            let f = m[r][col] / m[col][col];
            let mut c = col;
            while c < N {
                m[r][c] -= f * m[col][c];
                c += 1;
            }
            x[r] -= f * x[col];
            r += 1;
        }
        col += 1;
    }
    let mut col = N;
    while col > 0 {
        col -= 1;
        let mut s = x[col];
        let mut c = col + 1;
        while c < N {
            s -= m[col][c] * x[c];
            c += 1;
        }
        x[col] = s / m[col][col];
    }
    if all_finite(&x) { Some(x) } else { None }
}

/// The gain `L` of a current (predict, then correct) observer of
/// `x[k+1] = F x[k] + G u[k]`, `z[k] = x_0[k]` (the first state is
/// measured) that puts every eigenvalue of the error dynamics
/// `e[k+1] = (I - L H) F e[k]` at `p`.
///
/// Ackermann's formula for the pair `(F, H F)`:
/// `L = (F - p I)^N O^-1 e_N`, with `O` the observability matrix whose
/// rows are `H F, H F^2, ..., H F^N`. `None` when the pair is not
/// observable.
pub(crate) const fn current_observer_gain<const N: usize>(f: &Mat<N>, p: f64) -> Option<[f64; N]> {
    // Rows of O: H F^j for j = 1..N; H F^j is the first row of F^j.
    let mut o = [[0.0; N]; N];
    let mut fj = *f;
    let mut r = 0;
    while r < N {
        o[r] = fj[0];
        fj = mul(&fj, f);
        r += 1;
    }
    let mut e_n = [0.0; N];
    e_n[N - 1] = 1.0;
    let Some(w) = solve(&o, &e_n) else {
        return None;
    };
    // (F - p I)^N w, applied factor by factor.
    let mut shifted = *f;
    let mut i = 0;
    while i < N {
        shifted[i][i] -= p;
        i += 1;
    }
    let mut l = w;
    let mut k = 0;
    while k < N {
        l = mul_vec(&shifted, &l);
        k += 1;
    }
    if all_finite(&l) { Some(l) } else { None }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_of_a_rotation_and_a_chain() {
        // exp([[0, w], [-w, 0]]) = [[cos w, sin w], [-sin w, cos w]]
        let w = 3.0;
        let e = expm(&[[0.0, w], [-w, 0.0]]).unwrap();
        assert!((e[0][0] - w.cos()).abs() < 1e-14);
        assert!((e[0][1] - w.sin()).abs() < 1e-14);
        assert!((e[1][0] + w.sin()).abs() < 1e-14);
        // the integrator chain: exp of the shift matrix is 1, 1, 1/2
        let e = expm(&[[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]).unwrap();
        assert_eq!(e, [[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]]);
        // a stiff scalar: exp(-40)
        let e = expm(&[[-40.0]]).unwrap();
        assert!((e[0][0] / (-40.0_f64).exp() - 1.0).abs() < 1e-12);
        assert!(expm(&[[f64::NAN]]).is_none());
    }

    #[test]
    fn solve_with_pivoting() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x = solve(&a, &[5.0, 3.0, 6.0]).unwrap();
        // x = (1, 2, 3)... check A x = b
        let b = mul_vec(&a, &x);
        for (got, want) in b.iter().zip([5.0, 3.0, 6.0]) {
            assert!((got - want).abs() < 1e-14);
        }
        assert!(solve(&[[1.0, 2.0], [2.0, 4.0]], &[1.0, 1.0]).is_none());
    }

    /// Every eigenvalue of `(I - L H) F` is `p`: `((I - L H) F - p I)^N`
    /// vanishes (Cayley-Hamilton for the characteristic polynomial
    /// `(z - p)^N`).
    #[test]
    fn pole_placement_is_exact() {
        let f = [[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]];
        for p in [0.0, 0.5, 0.9, 0.99] {
            let l = current_observer_gain(&f, p).unwrap();
            let mut m = f;
            for j in 0..3 {
                for i in 0..3 {
                    m[i][j] = f[i][j] - l[i] * f[0][j];
                }
                m[j][j] -= p;
            }
            let m3 = mul(&mul(&m, &m), &m);
            for v in m3.iter().flatten() {
                assert!(v.abs() < 1e-12, "{m3:?}");
            }
        }
        // p = 0 (deadbeat) for the chain is the classic alpha-beta-gamma
        // filter with gains (1, 3/2, 1): the error vanishes in 3 steps.
        let l = current_observer_gain(&f, 0.0).unwrap();
        for (got, want) in l.iter().zip([1.0, 1.5, 1.0]) {
            assert!((got - want).abs() < 1e-12, "{l:?}");
        }
        // an unobservable pair (the second state never reaches the first)
        assert!(current_observer_gain(&[[1.0, 0.0], [0.0, 1.0]], 0.5).is_none());
    }
}
