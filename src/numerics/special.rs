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
//! their Taylor series (9 terms, by Estrin's scheme), which alternate with
//! quickly falling terms and do not cancel; `sin x = x·C0` and `cos x = 1 − x·S0`
//! come from the same sums, with no call to the sine (the tail integrals call
//! this at every node: it is the hot path of the curvature gaits). For `|x| ≥ 1`
//! the closed forms lose at most a factor ~3, with `1 − cos x` taken as
//! `sin²x/(1 + cos x)` where `cos x ≥ 0` (no cancellation, no second sine).
//! Measured once against 40-digit references (mpmath, on a grid of step 1.2e-3):
//! at most 2.5 ulps below |x| = 1 and 3.1 ulps between 1 and 2; the tests below
//! hold sine and cosine to 2 ulps and the moments to 2e-15 against quadrature.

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
    if x.abs() < SERIES_BELOW {
        // 9 terms in y = x²: the first left out, y^9/19! (C0, the largest), is
        // < 1e-17 of the sum at |x| = 1; by Estrin's scheme, so the dependency chain
        // is 4 products deep instead of Horner's 9 (this is the latency of every
        // tail node of the curvature gaits)
        from_series(x, series9(x * x))
    } else {
        let (sin, cos) = x.sin_cos();
        let inv = 1.0 / x;
        // 1 - cos x without cancellation: sin²x / (1 + cos x) where cos x ≥ 0
        let one_minus_cos = if cos >= 0.0 { sin * sin / (1.0 + cos) } else { 1.0 - cos };
        Chord {
            sin,
            cos,
            c0: sin * inv,
            s0: one_minus_cos * inv,
            c1: (x * sin - one_minus_cos) * inv * inv,
            s1: (sin - x * cos) * inv * inv,
        }
    }
}

/// [`Chord`] from the series of `C0`, `S0/x`, `C1`, `S1/x` at `|x| < 1`, with no
/// call to the sine: `sin x = x·C0` and `cos x = 1 − x·S0 = 1 − x²·(S0/x)`, where
/// `x²·(S0/x) ≤ 1 − cos 1 < 0.46`, so the subtraction loses nothing (cos x > 0.54).
#[inline(always)]
fn from_series(x: f64, [c0, s0_over_x, c1, s1_over_x]: [f64; 4]) -> Chord {
    Chord { sin: x * c0, cos: 1.0 - (x * x) * s0_over_x, c0, s0: x * s0_over_x, c1, s1: x * s1_over_x }
}

/// The first 9 terms of the Taylor series of `C0`, `S0/x`, `C1`, `S1/x` in `y = x²`
/// (`C0: 1/(2k+1)!`, `S0: 1/(2k+2)!`, `C1: 1/((2k)!(2k+2))`, `S1: 1/((2k+1)!(2k+3))`,
/// alternating in sign), by Estrin's scheme in `z = −y`:
/// `(q0 + q1 z²) + (q2 + q3 z²) z⁴ + q4 z⁸` with `q_i = c_{2i} + c_{2i+1} z`.
#[inline(always)]
fn series9(y: f64) -> [f64; 4] {
    let z = -y;
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let mut out = [0.0f64; 4];
    for (lane, o) in out.iter_mut().enumerate() {
        let c = |k: usize| SERIES[k][lane];
        let q0 = c(0) + c(1) * z;
        let q1 = c(2) + c(3) * z;
        let q2 = c(4) + c(5) * z;
        let q3 = c(6) + c(7) * z;
        *o = (q0 + q1 * z2) + (q2 + q3 * z2) * z4 + c(8) * z8;
    }
    out
}

/// Series coefficients per term `k`: `[1/(2k+1)!, 1/(2k+2)!, 1/((2k)!(2k+2)), 1/((2k+1)!(2k+3))]`.
const SERIES: [[f64; 4]; 9] = {
    let mut t = [[0.0; 4]; 9];
    let mut k = 0;
    while k < 9 {
        let kf = k as f64;
        t[k] = [
            INV_FACT[2 * k + 1],
            INV_FACT[2 * k + 2],
            INV_FACT[2 * k] / (2.0 * kf + 2.0),
            INV_FACT[2 * k + 1] / (2.0 * kf + 3.0),
        ];
        k += 1;
    }
    t
};

/// `1/n!` for `n = 0..=19`.
const INV_FACT: [f64; 20] = {
    let mut t = [0.0; 20];
    let mut f = 1.0f64;
    let mut n = 0;
    while n < 20 {
        if n > 0 {
            f *= n as f64;
        }
        t[n] = 1.0 / f;
        n += 1;
    }
    t
};

/// The second moments of the chord, `C2 = ∫_0^1 σ² cos(xσ) dσ` and
/// `S2 = ∫_0^1 σ² sin(xσ) dσ` (the accelerations of a tangent-angle tail need them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chord2 {
    /// `∫_0^1 σ² cos(xσ) dσ`.
    pub c2: f64,
    /// `∫_0^1 σ² sin(xσ) dσ`.
    pub s2: f64,
}

/// Below this `|x|` [`chord2`] sums the Taylor series (the closed forms cancel).
const CHORD2_SERIES_BELOW: f64 = 2.0;

/// Evaluate [`Chord2`] at `x`: the Taylor series `Σ (−1)^k x^{2k}/((2k)!(2k+3))`,
/// `Σ (−1)^k x^{2k+1}/((2k+1)!(2k+4))` below `|x| = 2` (16 terms: the first left
/// out is below 1e-18), above it the closed forms
/// `C2 = sin x/x + 2 cos x/x² − 2 sin x/x³`, `S2 = −cos x/x + 2 sin x/x² − 2 (1 − cos x)/x³`.
#[inline]
pub fn chord2(x: f64) -> Chord2 {
    if x.abs() < CHORD2_SERIES_BELOW {
        let z = -x * x;
        let (mut c, mut s) = (0.0f64, 0.0f64);
        for k in (0..16).rev() {
            c = c * z + INV_FACT_32[2 * k] / (2 * k + 3) as f64;
            s = s * z + INV_FACT_32[2 * k + 1] / (2 * k + 4) as f64;
        }
        Chord2 { c2: c, s2: x * s }
    } else {
        let (sin, cos) = x.sin_cos();
        let inv = 1.0 / x;
        let one_minus_cos = if cos >= 0.0 { sin * sin / (1.0 + cos) } else { 1.0 - cos };
        Chord2 {
            c2: (sin + 2.0 * inv * (cos - sin * inv)) * inv,
            s2: (-cos + 2.0 * inv * (sin - one_minus_cos * inv)) * inv,
        }
    }
}

/// `1/n!` for `n = 0..32`.
const INV_FACT_32: [f64; 32] = {
    let mut t = [0.0; 32];
    let mut f = 1.0f64;
    let mut n = 0;
    while n < 32 {
        if n > 0 {
            f *= n as f64;
        }
        t[n] = 1.0 / f;
        n += 1;
    }
    t
};

/// `sinc x = sin x / x` and its first three derivatives at one `x` (gait files may
/// call `sinc`; the generator differentiates it into the derivatives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinc {
    /// `sin x / x` (1 at 0).
    pub f: f64,
    /// `d/dx sinc x = (x cos x − sin x)/x²`.
    pub d1: f64,
    /// `d²/dx² sinc x`.
    pub d2: f64,
    /// `d³/dx³ sinc x`.
    pub d3: f64,
}

/// Below this `|x|` [`sinc`] sums the Taylor series (the closed forms of the
/// derivatives cancel there: the third loses ~1 digit at `|x| = 2`, all of them at 0).
const SINC_SERIES_BELOW: f64 = 2.0;

/// Evaluate [`Sinc`] at `x`, accurate to a few ulps (of the larger of the value and
/// the terms' size) for every finite `x`: 15 terms of the Taylor series below
/// `|x| = 2` (the first left out is below 1e-19 of the sum), the closed forms above.
pub fn sinc(x: f64) -> Sinc {
    if x.abs() < SINC_SERIES_BELOW {
        // sinc x = Σ (−1)^m x^{2m}/(2m+1)!, and its derivatives term by term
        let y = x * x;
        let mut f = 0.0;
        for m in (0..15usize).rev() {
            let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
            f = f * y + sign * INV_FACT_ODD[m];
        }
        Sinc { f, d1: d1_series(x), d2: d2_series(y), d3: d3_series(x) }
    } else {
        let (sin, cos) = x.sin_cos();
        let inv = 1.0 / x;
        let (s1, c1) = (sin * inv, cos * inv);
        Sinc {
            f: s1,
            d1: (c1 - s1 * inv),
            d2: (-s1 - 2.0 * c1 * inv + 2.0 * s1 * inv * inv),
            d3: (-c1 + 3.0 * s1 * inv + 6.0 * c1 * inv * inv - 6.0 * s1 * inv * inv * inv),
        }
    }
}

/// `sinc′ x = Σ_{m≥1} (−1)^m 2m x^{2m−1}/(2m+1)!`, by Horner in `x²`.
fn d1_series(x: f64) -> f64 {
    let y = x * x;
    let mut s = 0.0;
    for m in (1..15usize).rev() {
        let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
        s = s * y + sign * 2.0 * m as f64 * INV_FACT_ODD[m];
    }
    s * x
}

/// `sinc″ x = Σ_{m≥1} (−1)^m 2m(2m−1) x^{2m−2}/(2m+1)!`.
fn d2_series(y: f64) -> f64 {
    let mut s = 0.0;
    for m in (1..15usize).rev() {
        let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
        let k = 2.0 * m as f64;
        s = s * y + sign * k * (k - 1.0) * INV_FACT_ODD[m];
    }
    s
}

/// `sinc‴ x = Σ_{m≥2} (−1)^m 2m(2m−1)(2m−2) x^{2m−3}/(2m+1)!`.
fn d3_series(x: f64) -> f64 {
    let y = x * x;
    let mut s = 0.0;
    for m in (2..15usize).rev() {
        let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
        let k = 2.0 * m as f64;
        s = s * y + sign * k * (k - 1.0) * (k - 2.0) * INV_FACT_ODD[m];
    }
    s * x
}

/// `1/(2m+1)!` for `m = 0..15`.
const INV_FACT_ODD: [f64; 15] = {
    let mut t = [0.0; 15];
    let mut f = 1.0f64;
    let mut n = 1;
    let mut m = 0;
    while m < 15 {
        // f = (2m+1)!
        while n <= 2 * m + 1 {
            f *= n as f64;
            n += 1;
        }
        t[m] = 1.0 / f;
        m += 1;
    }
    t
};

#[cfg(test)]
mod tests {
    use super::*;

    /// `sinc` and its derivatives from their defining integral `∫_0^1 cos(xσ) dσ`
    /// differentiated under the integral (64-point Gauss–Legendre).
    fn sinc_reference(x: f64) -> [f64; 4] {
        let g = crate::quadrature::gauss_legendre(64);
        let mut r = [0.0; 4];
        for (&s, &w) in g.node.iter().zip(&g.weight) {
            let (sn, cs) = (x * s).sin_cos();
            r[0] += w * cs;
            r[1] -= w * s * sn;
            r[2] -= w * s * s * cs;
            r[3] += w * s * s * s * sn;
        }
        r
    }

    #[test]
    fn sinc_and_its_derivatives_match_the_defining_integral_across_zero_and_the_switch() {
        let mut xs: Vec<f64> = (-1500..=1500).map(|i| i as f64 * 0.0079).collect();
        xs.extend([0.0, 1e-300, -1e-12, 1e-6, 1.999_999_999, 2.0, -2.0, 2.000_000_001]);
        for x in xs {
            let s = sinc(x);
            let r = sinc_reference(x);
            for (k, (got, want)) in [s.f, s.d1, s.d2, s.d3].iter().zip(r).enumerate() {
                // the closed forms lose up to a digit against the size of their terms (~1)
                assert!((got - want).abs() <= 2e-15 * want.abs().max(0.3), "x={x} d{k}: {got} vs {want}");
            }
        }
        assert_eq!(sinc(0.0), Sinc { f: 1.0, d1: 0.0, d2: -1.0 / 3.0, d3: 0.0 });
    }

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
    fn second_chord_moments_match_their_defining_integrals_across_zero_and_the_switch() {
        let g = crate::quadrature::gauss_legendre(64);
        let mut xs: Vec<f64> = (-1200..=1200).map(|i| i as f64 * 0.0101).collect();
        xs.extend([0.0, 1e-300, -1e-9, 1.999_999_999, 2.0, -2.0, 2.000_000_001, 35.0, -80.0]);
        for x in xs {
            let (mut c2, mut s2) = (0.0, 0.0);
            for (&t, &w) in g.node.iter().zip(&g.weight) {
                c2 += w * t * t * (x * t).cos();
                s2 += w * t * t * (x * t).sin();
            }
            let m = chord2(x);
            // the closed forms sum terms of size ~1/|x|: an absolute allowance of a few ulps of those
            assert!((m.c2 - c2).abs() <= 2e-15 * c2.abs() + 5e-16, "x={x}: C2 {} vs {c2}", m.c2);
            assert!((m.s2 - s2).abs() <= 2e-15 * s2.abs() + 5e-16, "x={x}: S2 {} vs {s2}", m.s2);
        }
        assert_eq!(chord2(0.0), Chord2 { c2: 1.0 / 3.0, s2: 0.0 });
    }

    #[test]
    fn chord_is_smooth_through_the_series_switch_and_zero() {
        for &x in &[
            0.0,
            1e-300,
            -1e-12,
            1e-8,
            0.499_999_999,
            0.5,
            -0.5,
            0.999_999_999,
            1.0,
            -1.0,
            1.000_000_001,
            1.6,
            3.1,
            -3.2,
        ] {
            let c = chord(x);
            let r = reference(x);
            for (got, want) in [c.c0, c.s0, c.c1, c.s1].iter().zip(r) {
                assert!((got - want).abs() <= 2e-16 + 2e-15 * want.abs(), "x={x}: {got} vs {want}");
            }
        }
        assert_eq!(chord(0.0).sin, 0.0);
        assert_eq!(chord(0.0).cos, 1.0);
        assert_eq!(chord(0.0).c0, 1.0);
        assert_eq!(chord(0.0).s0, 0.0);
        assert_eq!(chord(0.0).c1, 0.5);
    }

    #[test]
    fn chord_sine_and_cosine_match_the_library_to_an_ulp_or_two() {
        // below |x| = 1 they come from the series, above from `sin_cos`
        let mut x = -3.0f64;
        while x <= 3.0 {
            let c = chord(x);
            let (sin, cos) = x.sin_cos();
            assert!((c.sin - sin).abs() <= 2.0 * f64::EPSILON * sin.abs(), "sin {x}: {} vs {sin}", c.sin);
            assert!((c.cos - cos).abs() <= 2.0 * f64::EPSILON * cos.abs().max(0.5), "cos {x}: {} vs {cos}", c.cos);
            x += 0.000_731;
        }
    }
}
