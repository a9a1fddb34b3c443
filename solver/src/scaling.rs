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
    let e = approx_log2(x).round().clamp(-1000.0, 1000.0);
    2f64.powi(e as i32)
}

pub(crate) fn normalise(p: &Quadratic) -> Quadratic {
    let m = p.max_abs();
    if m == 0.0 {
        return *p;
    }
    let s = pow2_near(m);
    Quadratic(p.0.map(|c| c / s))
}

/// Powers of two `(sx, sy)` that balance the coefficient magnitudes: least
/// squares on `log2|c_ij| + i·log2 sx + j·log2 sy ≈ k_eq` over the non-zero
/// coefficients, with a small ridge that keeps the system regular when an
/// unknown is absent. The offsets `k_eq` are eliminated exactly (each is the
/// ridge-damped mean of its equation's rows), leaving a 2 × 2 system in
/// `(log2 sx, log2 sy)`.
pub(crate) fn balance(p: &Quadratic, q: &Quadratic) -> (f64, f64) {
    const DEG: [(f64, f64); 6] = [(0., 0.), (1., 0.), (2., 0.), (0., 1.), (1., 1.), (0., 2.)];
    const RIDGE: f64 = 1e-6;
    // normal equations of rows (i, j | -1 for the row's equation), right side b = -log2|c|
    let mut a = nalgebra::Matrix2::<f64>::identity() * RIDGE;
    let mut rhs = nalgebra::Vector2::<f64>::zeros();
    let mut rows = 0;
    for eq in [p, q] {
        // per equation: count, Σ(i, j), Σ b, Σ(i, j)(i, j)ᵀ, Σ(i, j) b
        let (mut n, mut s, mut sb) = (0.0, nalgebra::Vector2::<f64>::zeros(), 0.0);
        let (mut ss, mut sib) = (nalgebra::Matrix2::<f64>::zeros(), nalgebra::Vector2::<f64>::zeros());
        for (k, &c) in eq.0.iter().enumerate() {
            if c == 0.0 {
                continue;
            }
            let d = nalgebra::Vector2::new(DEG[k].0, DEG[k].1);
            let b = -approx_log2(c);
            n += 1.0;
            s += d;
            sb += b;
            ss += d * d.transpose();
            sib += d * b;
            rows += 1;
        }
        // k_eq = (sᵀ l − sb) / (n + ridge), substituted into the (i, j) equations
        let damp = 1.0 / (n + RIDGE);
        a += ss - s * s.transpose() * damp;
        rhs += sib - s * (sb * damp);
    }
    if rows == 0 {
        return (1.0, 1.0);
    }
    match a.try_inverse().map(|inv| inv * rhs) {
        Some(l) if l[0].is_finite() && l[1].is_finite() => {
            let clamp = |l: f64| 2f64.powi(l.round().clamp(-300.0, 300.0) as i32);
            (clamp(l[0]), clamp(l[1]))
        }
        _ => (1.0, 1.0),
    }
}
