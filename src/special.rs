//! Numerically stable special functions used by the generated code.
//!
//! For a tail whose tangent angle is affine in arc length, `phi = phi0 + x*σ`
//! along the tail (`x = phi1*a`, `σ ∈ [0, 1]`), position and velocity need the
//! moments
//!
//! ```text
//! C_k(x) = ∫_0^1 σ^k cos(xσ) dσ,   S_k(x) = ∫_0^1 σ^k sin(xσ) dσ,   k = 0, 1,
//! ```
//!
//! i.e. `C0 = sin x/x`, `S0 = (1 - cos x)/x`, `C1 = (x sin x + cos x - 1)/x²`,
//! `S1 = (sin x - x cos x)/x²`. Their closed forms cancel catastrophically near
//! `x = 0` (the curvature crossing zero), so for `|x| < 1` they are summed from
//! their Taylor series, whose terms all have the same sign pattern and no
//! cancellation; for `|x| ≥ 1` the closed forms lose at most a factor ~3.

/// `sin x`, `cos x` and the moments `C0, S0, C1, S1` at one `x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chord {
    /// `sin x`.
    pub sin: f64,
    /// `cos x`.
    pub cos: f64,
    /// `∫_0^1 cos(xσ) dσ`.
    pub c0: f64,
    /// `∫_0^1 sin(xσ) dσ`.
    pub s0: f64,
    /// `∫_0^1 σ cos(xσ) dσ`.
    pub c1: f64,
    /// `∫_0^1 σ sin(xσ) dσ`.
    pub s1: f64,
}

/// Series cut-off: below it the Taylor series are used.
const SERIES_BELOW: f64 = 1.0;

/// Evaluate [`Chord`] at `x`, accurate to a few ulps for every finite `x`.
#[inline]
pub fn chord(x: f64) -> Chord {
    let (sin, cos) = x.sin_cos();
    if x.abs() < SERIES_BELOW {
        // Horner in y = x², terms (-1)^k y^k / d_k; 11 terms reach 1/23! < 4e-23 at |x| = 1.
        let y = x * x;
        let mut c0 = 0.0;
        let mut s0 = 0.0;
        let mut c1 = 0.0;
        let mut s1 = 0.0;
        for k in (0..11).rev() {
            let kf = k as f64;
            // C0: 1/(2k+1)!, S0: 1/(2k+2)!, C1: 1/((2k)!(2k+2)), S1: 1/((2k+1)!(2k+3))
            c0 = INV_FACT[2 * k + 1] - y * c0;
            s0 = INV_FACT[2 * k + 2] - y * s0;
            c1 = INV_FACT[2 * k] / (2.0 * kf + 2.0) - y * c1;
            s1 = INV_FACT[2 * k + 1] / (2.0 * kf + 3.0) - y * s1;
        }
        Chord { sin, cos, c0, s0: x * s0, c1, s1: x * s1 }
    } else {
        let inv = 1.0 / x;
        // 1 - cos x = 2 sin²(x/2) has no cancellation
        let h = (0.5 * x).sin();
        Chord {
            sin,
            cos,
            c0: sin * inv,
            s0: 2.0 * h * h * inv,
            c1: (x * sin - 2.0 * h * h) * inv * inv,
            s1: (sin - x * cos) * inv * inv,
        }
    }
}

/// `1/n!` for `n = 0..=23`.
const INV_FACT: [f64; 24] = {
    let mut t = [0.0; 24];
    let mut f = 1.0f64;
    let mut n = 0;
    while n < 24 {
        if n > 0 {
            f *= n as f64;
        }
        t[n] = 1.0 / f;
        n += 1;
    }
    t
};

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference by a 64-point Gauss–Legendre rule of the defining integrals
    /// (independent of both branches above).
    fn reference(x: f64) -> [f64; 4] {
        let g = crate::quadrature::gauss_legendre(64);
        let mut r = [0.0; 4];
        for (&s, &w) in g.node.iter().zip(&g.weight) {
            r[0] += w * (x * s).cos();
            r[1] += w * (x * s).sin();
            r[2] += w * s * (x * s).cos();
            r[3] += w * s * (x * s).sin();
        }
        r
    }

    #[test]
    fn chord_matches_its_defining_integrals_across_zero() {
        let mut x = -12.0;
        while x <= 12.0 {
            let c = chord(x);
            let r = reference(x);
            for (got, want) in [c.c0, c.s0, c.c1, c.s1].iter().zip(r) {
                let tol = 1e-15 * (1.0 + want.abs()) + 4e-16 * x.abs() * 0.0;
                assert!((got - want).abs() <= tol.max(2e-15 * want.abs()), "x={x}: {got} vs {want}");
            }
            x += 0.0173;
        }
    }

    #[test]
    fn chord_is_smooth_through_the_series_switch_and_zero() {
        for &x in &[0.0, 1e-300, -1e-12, 1e-8, 0.5, 0.999_999_999, 1.0, -1.0, 1.000_000_001] {
            let c = chord(x);
            let r = reference(x);
            for (got, want) in [c.c0, c.s0, c.c1, c.s1].iter().zip(r) {
                assert!((got - want).abs() <= 2e-16 + 2e-15 * want.abs(), "x={x}: {got} vs {want}");
            }
        }
        assert_eq!(chord(0.0).c0, 1.0);
        assert_eq!(chord(0.0).s0, 0.0);
        assert_eq!(chord(0.0).c1, 0.5);
    }
}
