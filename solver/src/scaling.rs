//! Exact normalisation: equations divided by powers of two, unknowns rescaled by
//! powers of two from a least-squares balance of the coefficient magnitudes.

use crate::Quadratic;
/// `log2|x|` to within 0.09 (exponent plus the linear interpolant of the
/// mantissa), for the scaling heuristics; `x` finite and non-zero.
pub(crate) fn approx_log2(x: f64) -> f64 {
    let bits = x.abs().to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i64;
    if exp == 0 {
        // subnormal: exact logarithm, rare
        return x.abs().log2();
    }
    let mantissa = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52)); // in [1, 2)
    (exp - 1023) as f64 + (mantissa - 1.0)
}

pub(crate) fn pow2_near(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return 1.0;
    }
    let e = round(approx_log2(x)).clamp(-1000.0, 1000.0);
    pow2(e as i32)
}

/// `x.round()` (half away from zero) for `|x| < 2⁶²` without the library call that
/// `f64::round` is on x86-64 without SSE4.1: `x − trunc(x)` is exact.
#[inline]
fn round(x: f64) -> f64 {
    let t = x as i64 as f64;
    let d = x - t;
    if d >= 0.5 {
        t + 1.0
    } else if d <= -0.5 {
        t - 1.0
    } else {
        t
    }
}

/// `2^e` for `|e| ≤ 1022`, from the exponent bits (`powi` is a loop of products).
#[inline]
pub(crate) fn pow2(e: i32) -> f64 {
    debug_assert!(e.abs() <= 1022);
    f64::from_bits(((e + 1023) as u64) << 52)
}

pub(crate) fn normalise(p: &Quadratic) -> Quadratic {
    let m = p.max_abs();
    if m == 0.0 {
        return *p;
    }
    let s = pow2_near(m);
    Quadratic(p.0.map(|c| c / s))
}

/// Powers of two `(sx, sy)` that balance the coefficient magnitudes of two conics
/// ([`balance_n`] with two unknowns).
pub(crate) fn balance(p: &Quadratic, q: &Quadratic) -> (f64, f64) {
    const DEG: [[f64; 2]; 6] = [[0., 0.], [1., 0.], [2., 0.], [0., 1.], [1., 1.], [0., 2.]];
    let [sx, sy] = balance_n(&[&p.0, &q.0], &DEG);
    (sx, sy)
}

/// Powers of two, one per unknown, that balance the coefficient magnitudes: least
/// squares on `log2|c_m| + Σ_u deg_m[u]·log2 s_u ≈ k_eq` over the non-zero
/// coefficients `c_m` of every equation (`deg[m]` the exponents of monomial `m`),
/// with a small ridge that keeps the system regular when an unknown is absent. The
/// offsets `k_eq` are eliminated exactly (each is the ridge-damped mean of its
/// equation's rows), leaving a `U × U` system in the `log2 s_u`.
pub(crate) fn balance_n<const U: usize>(eqs: &[&[f64]], deg: &[[f64; U]]) -> [f64; U] {
    type M<const U: usize> = nalgebra::SMatrix<f64, U, U>;
    type V<const U: usize> = nalgebra::SVector<f64, U>;
    const RIDGE: f64 = 1e-6;
    // normal equations of rows (deg | -1 for the row's equation), right side b = -log2|c|
    let mut a = M::<U>::identity() * RIDGE;
    let mut rhs = V::<U>::zeros();
    let mut rows = 0;
    for eq in eqs {
        // per equation: count, Σ deg, Σ b, Σ deg degᵀ, Σ deg b
        let (mut n, mut s, mut sb) = (0.0, V::<U>::zeros(), 0.0);
        let (mut ss, mut sib) = (M::<U>::zeros(), V::<U>::zeros());
        for (k, &c) in eq.iter().enumerate() {
            if c == 0.0 {
                continue;
            }
            let d = V::<U>::from(deg[k]);
            let b = -approx_log2(c);
            n += 1.0;
            s += d;
            sb += b;
            ss += d * d.transpose();
            sib += d * b;
            rows += 1;
        }
        // k_eq = (sᵀ l − sb) / (n + ridge), substituted into the unknowns' equations
        let damp = 1.0 / (n + RIDGE);
        a += ss - s * s.transpose() * damp;
        rhs += sib - s * (sb * damp);
    }
    if rows == 0 {
        return [1.0; U];
    }
    match a.try_inverse().map(|inv| inv * rhs) {
        Some(l) if l.iter().all(|x| x.is_finite()) => {
            std::array::from_fn(|u| pow2(round(l[u].clamp(-300.0, 300.0)) as i32))
        }
        _ => [1.0; U],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_is_f64_round() {
        let mut xs = vec![0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0.49999999999999994, -0.49999999999999994];
        xs.extend([999.5, -999.5, 1e15 + 0.5, -(1e15 + 0.5), 4503599627370495.5, 4503599627370497.0]);
        // and a spread of values with every kind of fraction
        let mut x = 0.123_456_789f64;
        for _ in 0..10_000 {
            x = (x * 1.618_033_988_749_895 + 0.271_828) % 2048.0;
            xs.extend([x - 1024.0, (x - 1024.0) / 7.0]);
        }
        for x in xs {
            assert_eq!(round(x).to_bits() & !(1 << 63), x.round().to_bits() & !(1 << 63), "{x}");
            assert_eq!(round(x), x.round(), "{x}");
        }
    }

    #[test]
    fn pow2_is_powi() {
        for e in -1022..=1022 {
            assert_eq!(pow2(e), 2f64.powi(e), "{e}");
        }
    }
}
