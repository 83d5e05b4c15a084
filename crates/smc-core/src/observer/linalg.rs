//! Small dense linear algebra in `f64` for the observers' construction:
//! the matrix exponential (exact discretisation) and observer pole
//! placement. Run once, when an observer is built, never per step; always
//! in `f64`, so that an `f32` observer gets the same gains, rounded once,
//! on the host and on a microcontroller.

// Matrix code indexes rows and columns by number; iterator chains would
// hide the algebra.
#![allow(clippy::needless_range_loop)]

/// An `N x N` matrix, row-major.
pub(crate) type Mat<const N: usize> = [[f64; N]; N];

pub(crate) fn identity<const N: usize>() -> Mat<N> {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

pub(crate) fn mul<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            let mut s = 0.0;
            for k in 0..N {
                s += a[i][k] * b[k][j];
            }
            c[i][j] = s;
        }
    }
    c
}

pub(crate) fn mul_vec<const N: usize>(a: &Mat<N>, x: &[f64; N]) -> [f64; N] {
    let mut y = [0.0; N];
    for i in 0..N {
        let mut s = 0.0;
        for k in 0..N {
            s += a[i][k] * x[k];
        }
        y[i] = s;
    }
    y
}

fn norm1<const N: usize>(a: &Mat<N>) -> f64 {
    let mut best = 0.0;
    for j in 0..N {
        let mut s = 0.0;
        for row in a {
            s += row[j].abs();
        }
        if s > best {
            best = s;
        }
    }
    best
}

/// `exp(A)` by scaling and squaring: `A` is halved until `||A||_1 <= 1/2`,
/// the Taylor series is summed to 20 terms (truncation below `1e-30`
/// relative for that norm), and the result squared back. `None` for a
/// non-finite matrix or one so large that the squaring would overflow.
pub(crate) fn expm<const N: usize>(a: &Mat<N>) -> Option<Mat<N>> {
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
    for row in x.iter_mut() {
        for v in row.iter_mut() {
            *v *= scale;
        }
    }
    let mut sum = identity::<N>();
    let mut term = identity::<N>();
    for k in 1..=20 {
        term = mul(&term, &x);
        let inv = 1.0 / f64::from(k);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v *= inv;
            }
        }
        for i in 0..N {
            for j in 0..N {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..squarings {
        sum = mul(&sum, &sum);
    }
    let finite = sum.iter().flatten().all(|v| v.is_finite());
    finite.then_some(sum)
}

/// Solves `A x = b` by Gaussian elimination with partial pivoting; `None`
/// when `A` is singular to working precision.
pub(crate) fn solve<const N: usize>(a: &Mat<N>, b: &[f64; N]) -> Option<[f64; N]> {
    let mut m = *a;
    let mut x = *b;
    let scale = norm1(a);
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    for col in 0..N {
        let mut piv = col;
        for r in col + 1..N {
            if m[r][col].abs() > m[piv][col].abs() {
                piv = r;
            }
        }
        if m[piv][col].abs() <= 1e-14 * scale {
            return None;
        }
        m.swap(col, piv);
        x.swap(col, piv);
        for r in col + 1..N {
            let f = m[r][col] / m[col][col];
            for c in col..N {
                m[r][c] -= f * m[col][c];
            }
            x[r] -= f * x[col];
        }
    }
    for col in (0..N).rev() {
        let mut s = x[col];
        for c in col + 1..N {
            s -= m[col][c] * x[c];
        }
        x[col] = s / m[col][col];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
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
pub(crate) fn current_observer_gain<const N: usize>(f: &Mat<N>, p: f64) -> Option<[f64; N]> {
    // Rows of O: H F^j for j = 1..N; H F^j is the first row of F^j.
    let mut o = [[0.0; N]; N];
    let mut fj = *f;
    for row in o.iter_mut() {
        *row = fj[0];
        fj = mul(&fj, f);
    }
    let mut e_n = [0.0; N];
    e_n[N - 1] = 1.0;
    let w = solve(&o, &e_n)?;
    // (F - p I)^N w, applied factor by factor.
    let mut shifted = *f;
    for (i, row) in shifted.iter_mut().enumerate() {
        row[i] -= p;
    }
    let mut l = w;
    for _ in 0..N {
        l = mul_vec(&shifted, &l);
    }
    l.iter().all(|v| v.is_finite()).then_some(l)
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
