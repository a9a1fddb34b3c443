//! Quadrature rules used by the generated coefficient code.
//!
//! * Time: the equispaced periodic (trapezoid) rule on one period. For a
//!   smooth periodic integrand it converges geometrically and it is the Gauss
//!   rule for trigonometric polynomials: `N` nodes integrate every
//!   trigonometric polynomial of degree `< N` exactly.
//! * Time, folded: for an integrand symmetric about the quarter period,
//!   `f(π − s) = f(s)`, the nodes `s_j` and `π − s_j` of the `N`-node periodic
//!   rule carry equal values; [`periodic_folded`] keeps one of each pair (the
//!   half period with `cos s ≥ 0`) with the pair's weight. Same result as the
//!   full rule, on `⌊N/2⌋ + 1` nodes at most.
//! * Tail: Gauss–Legendre on `[0, 1]` (scaled to `[0, L]` by the caller).
//!
//! The generator computes the rules once and emits them as constants; the same
//! functions build rules of any size at run time for convergence studies.
//! This file is shared verbatim by the generator crate (`#[path]` include), so
//! it must depend on nothing but `std`.

/// Borrowed periodic rule on the phase `s ∈ [0, 2π)`: nodes `s_j = 2πj/N` with
/// weights summing to 1 (each `1/N`, or pairs folded into one node).
#[derive(Debug, Clone, Copy)]
pub struct PeriodicRule<'a> {
    /// Phases `s_j`.
    pub phase: &'a [f64],
    /// `sin(s_j)`.
    pub sin: &'a [f64],
    /// `cos(s_j)`.
    pub cos: &'a [f64],
    /// Weights, summing to 1.
    pub weight: &'a [f64],
}

/// Borrowed Gauss–Legendre rule on `[0, 1]`.
#[derive(Debug, Clone, Copy)]
pub struct GaussRule<'a> {
    /// Nodes in `(0, 1)`.
    pub node: &'a [f64],
    /// Weights, summing to 1.
    pub weight: &'a [f64],
}

/// An owned periodic rule.
#[derive(Debug, Clone, PartialEq)]
pub struct OwnedPeriodicRule {
    /// Phases.
    pub phase: Vec<f64>,
    /// Sines of the phases.
    pub sin: Vec<f64>,
    /// Cosines of the phases.
    pub cos: Vec<f64>,
    /// Weights.
    pub weight: Vec<f64>,
}

impl OwnedPeriodicRule {
    /// Borrow as a [`PeriodicRule`].
    pub fn as_rule(&self) -> PeriodicRule<'_> {
        PeriodicRule { phase: &self.phase, sin: &self.sin, cos: &self.cos, weight: &self.weight }
    }
}

/// An owned Gauss–Legendre rule on `[0, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct OwnedGaussRule {
    /// Nodes.
    pub node: Vec<f64>,
    /// Weights.
    pub weight: Vec<f64>,
}

impl OwnedGaussRule {
    /// Borrow as a [`GaussRule`].
    pub fn as_rule(&self) -> GaussRule<'_> {
        GaussRule { node: &self.node, weight: &self.weight }
    }
}

/// `sin` and `cos` of `2π j / n`, computed from the octant-reduced angle so that
/// symmetric nodes get exactly symmetric values.
fn sin_cos_turn(j: usize, n: usize) -> (f64, f64) {
    // angle = 2π j/n; reduce j/n to [0, 1/8] by symmetries, exactly in integers.
    let (num, den) = (8 * j, n); // 8 j / n in octants
    let octant = num / den;
    let rem = num % den; // angle within octant = (rem/den) * π/4
    let x = |r: usize| (r as f64 / den as f64) * std::f64::consts::FRAC_PI_4;
    // base values for the angle within the octant, or its complement for odd octants
    let (s, c) = if octant % 2 == 0 {
        let t = x(rem);
        (t.sin(), t.cos())
    } else {
        let t = x(den - rem); // π/4 - within
        (t.cos(), t.sin())
    };
    // rotate by quarter turns
    match (octant / 2) % 4 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// The periodic rule with `n` nodes.
pub fn periodic(n: usize) -> OwnedPeriodicRule {
    let mut r = OwnedPeriodicRule { phase: vec![], sin: vec![], cos: vec![], weight: vec![] };
    for j in 0..n {
        let (s, c) = sin_cos_turn(j, n);
        r.phase.push(std::f64::consts::TAU * j as f64 / n as f64);
        r.sin.push(s);
        r.cos.push(c);
        r.weight.push(1.0 / n as f64);
    }
    r
}

/// The `n`-node periodic rule folded about the quarter period: valid only for
/// integrands with `f(π − s) = f(s)`, for which it equals [`periodic`]`(n)`.
/// Node `j` and node `n/2 − j` (mod `n`) are one node of double weight; a node
/// with `cos s_j = 0` (exactly, by the octant reduction) is its own partner.
pub fn periodic_folded(n: usize) -> OwnedPeriodicRule {
    let mut r = OwnedPeriodicRule { phase: vec![], sin: vec![], cos: vec![], weight: vec![] };
    for j in 0..n {
        let (s, c) = sin_cos_turn(j, n);
        // the partner of j is (n/2 - j) mod n, when n is even; for odd n the
        // reflection s -> π - s maps no node onto a node, so nothing folds
        let partner = if n.is_multiple_of(2) { (n / 2 + n - j) % n } else { usize::MAX };
        let keep = partner == usize::MAX || c > 0.0 || partner == j;
        if !keep {
            continue;
        }
        let w = if partner == usize::MAX || partner == j { 1.0 } else { 2.0 };
        r.phase.push(std::f64::consts::TAU * j as f64 / n as f64);
        r.sin.push(s);
        r.cos.push(c);
        r.weight.push(w / n as f64);
    }
    r
}

/// Relative error the size-adaptive rules aim at (below the rounding of the sums).
pub const ADAPTIVE_TOLERANCE: f64 = 1e-17;

/// Sizes of the periodic rules the adaptive selection chooses from (even, so that
/// folding pairs every node).
pub const PERIODIC_SIZES: [usize; 44] = [
    8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 36, 40, 44, 48, 52, 56, 60, 64, 72, 80, 88, 96, 104, 112, 128,
    144, 160, 176, 192, 224, 256, 288, 320, 352, 384, 448, 512, 576, 640, 768, 1024,
];

/// Sizes of the Gauss–Legendre rules the adaptive selection chooses from.
pub const GAUSS_SIZES: [usize; 40] = [
    6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 18, 20, 22, 24, 26, 28, 30, 32, 36, 40, 44, 48, 52, 56, 64, 72, 80, 88, 96,
    112, 128, 144, 160, 192, 224, 256, 320, 384, 512,
];

/// Multiplier of the time bandwidth in the error model of the periodic rule.
pub const TIME_MULTIPLICITY: f64 = 3.0;
/// Degree of the trigonometric factors (the squared rates) in the time error model.
pub const TIME_DEGREE: usize = 2;
/// Multiplier of the tail bandwidth in the error model of the Gauss rule.
pub const ARC_MULTIPLICITY: f64 = 2.0;
/// Shift of the tail bandwidth (the powers of `a`) in the error model of the Gauss rule.
pub const ARC_SHIFT: f64 = 0.5;

/// `ln Γ(n + 1) = ln n!`, exactly summed (n ≤ a few thousand).
fn ln_factorial(n: usize) -> f64 {
    (2..=n).map(|k| (k as f64).ln()).sum()
}

/// Error model of the `n`-node periodic rule for a time integrand of time bandwidth
/// `b` (the largest `|∂φ/∂s|` of the tail's angle over a beat): its error is the
/// aliased Fourier coefficient, `≈ 2 J_ν(X)` for `e^{iX sin s}` with
/// `X = TIME_MULTIPLICITY·b` and `ν = n − TIME_DEGREE`, bounded by
/// `|J_ν(X)| ≤ (X/2)^ν / ν!`. Returns the natural logarithm of the bound.
pub fn periodic_error_model(n: usize, bandwidth: f64) -> f64 {
    let nu = n.saturating_sub(TIME_DEGREE);
    let x = (TIME_MULTIPLICITY * bandwidth).max(1e-300);
    std::f64::consts::LN_2 + nu as f64 * (0.5 * x).ln() - ln_factorial(nu)
}

/// Error model of the `n`-point Gauss–Legendre rule on `[0, 1]` for a tail
/// integrand of bandwidth `b` (the largest `|∂φ/∂a|·L` over a beat): the
/// remainder `(n!)⁴ / ((2n+1) ((2n)!)³) · ω^{2n}` of `e^{iωξ}` with
/// `ω = ARC_MULTIPLICITY·b + ARC_SHIFT`. Returns its natural logarithm.
pub fn gauss_error_model(n: usize, bandwidth: f64) -> f64 {
    let w = ARC_MULTIPLICITY * bandwidth + ARC_SHIFT;
    4.0 * ln_factorial(n) - ((2 * n + 1) as f64).ln() - 3.0 * ln_factorial(2 * n) + 2.0 * n as f64 * w.ln()
}

/// Largest bandwidth each ladder size resolves to [`ADAPTIVE_TOLERANCE`], by bisection on the model.
fn thresholds(sizes: &[usize], model: fn(usize, f64) -> f64) -> Vec<f64> {
    let target = ADAPTIVE_TOLERANCE.ln();
    sizes
        .iter()
        .map(|&n| {
            let (mut lo, mut hi) = (0.0f64, 1e4f64);
            if model(n, lo) > target {
                return 0.0;
            }
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if model(n, mid) <= target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        })
        .collect()
}

/// Index in the ladder of the first size whose limit covers `bandwidth` (the last beyond the ladder).
fn pick(limits: &[f64], bandwidth: f64) -> usize {
    limits.iter().position(|&l| bandwidth <= l).unwrap_or(limits.len() - 1)
}

fn periodic_index(bandwidth: f64) -> usize {
    pick(PERIODIC_LIMITS.get_or_init(|| thresholds(&PERIODIC_SIZES, periodic_error_model)), bandwidth)
}

fn gauss_index(bandwidth: f64) -> usize {
    pick(GAUSS_LIMITS.get_or_init(|| thresholds(&GAUSS_SIZES, gauss_error_model)), bandwidth)
}

static PERIODIC_LIMITS: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
static GAUSS_LIMITS: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();

/// Size of the periodic rule for time bandwidth `b`: the smallest of
/// [`PERIODIC_SIZES`] whose error model is below [`ADAPTIVE_TOLERANCE`]
/// (the largest size beyond the ladder).
pub fn periodic_size(bandwidth: f64) -> usize {
    PERIODIC_SIZES[periodic_index(bandwidth)]
}

/// Size of the Gauss–Legendre rule for tail bandwidth `b`, like [`periodic_size`].
pub fn gauss_size(bandwidth: f64) -> usize {
    GAUSS_SIZES[gauss_index(bandwidth)]
}

type Cache<T, const N: usize> = [std::sync::OnceLock<T>; N];

const NP: usize = PERIODIC_SIZES.len();
const NG: usize = GAUSS_SIZES.len();
static PERIODIC_CACHE: Cache<OwnedPeriodicRule, NP> = [const { std::sync::OnceLock::new() }; NP];
static FOLDED_CACHE: Cache<OwnedPeriodicRule, NP> = [const { std::sync::OnceLock::new() }; NP];
static GAUSS_CACHE: Cache<OwnedGaussRule, NG> = [const { std::sync::OnceLock::new() }; NG];

/// The periodic rule (folded if `folded`) for time bandwidth `b`, built once per size and kept.
pub fn periodic_for(bandwidth: f64, folded: bool) -> &'static OwnedPeriodicRule {
    let i = periodic_index(bandwidth);
    let n = PERIODIC_SIZES[i];
    if folded {
        FOLDED_CACHE[i].get_or_init(|| periodic_folded(n))
    } else {
        PERIODIC_CACHE[i].get_or_init(|| periodic(n))
    }
}

/// The Gauss–Legendre rule for tail bandwidth `b`, built once per size and kept.
pub fn gauss_for(bandwidth: f64) -> &'static OwnedGaussRule {
    let i = gauss_index(bandwidth);
    GAUSS_CACHE[i].get_or_init(|| gauss_legendre(GAUSS_SIZES[i]))
}

/// Legendre polynomial `P_n(x)` and its derivative, by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

/// The `n`-point Gauss–Legendre rule on `[0, 1]` (Newton's method on `P_n`
/// from Tricomi's initial guesses; nodes symmetric about 1/2 by construction).
pub fn gauss_legendre(n: usize) -> OwnedGaussRule {
    assert!(n >= 1, "a Gauss rule needs at least one node");
    let mut xs = vec![0.0; n];
    let mut ws = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // i-th root of P_n in decreasing order
        let theta = std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5);
        let mut x = (1.0 - (nf - 1.0) / (8.0 * nf * nf * nf)) * theta.cos();
        for _ in 0..100 {
            let (p, dp) = legendre(n, x);
            let dx = p / dp;
            x -= dx;
            if dx.abs() <= 1e-17 {
                break;
            }
        }
        if n % 2 == 1 && i == n / 2 {
            x = 0.0;
        }
        let (_, dp) = legendre(n, x);
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        // map [-1, 1] -> [0, 1]: node (1 ± x)/2, weight w/2
        xs[i] = (1.0 - x) / 2.0;
        xs[n - 1 - i] = (1.0 + x) / 2.0;
        ws[i] = w / 2.0;
        ws[n - 1 - i] = w / 2.0;
    }
    OwnedGaussRule { node: xs, weight: ws }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_integrates_polynomials_exactly() {
        for n in 1..40 {
            let r = gauss_legendre(n);
            for k in 0..(2 * n) {
                let q: f64 = r.node.iter().zip(&r.weight).map(|(x, w)| w * x.powi(k as i32)).sum();
                let exact = 1.0 / (k as f64 + 1.0);
                assert!((q - exact).abs() < 4e-15 * (n as f64), "n={n} k={k}: {q} vs {exact}");
            }
        }
    }

    #[test]
    fn periodic_rule_is_exact_for_trig_polynomials() {
        for n in 1..50 {
            let r = periodic(n);
            for k in 0..n {
                let c: f64 = r.phase.iter().map(|s| (k as f64 * s).cos()).sum::<f64>() / n as f64;
                let exact = if k == 0 { 1.0 } else { 0.0 };
                assert!((c - exact).abs() < 1e-14, "n={n} k={k}: {c}");
            }
            assert!(r.weight.iter().all(|&w| w == 1.0 / n as f64));
            for (j, s) in r.phase.iter().enumerate() {
                assert!((r.sin[j] - s.sin()).abs() < 4e-15 && (r.cos[j] - s.cos()).abs() < 4e-15, "n={n} j={j}");
            }
        }
    }

    #[test]
    fn folded_rule_equals_the_full_rule_on_symmetric_integrands() {
        for n in 1..60 {
            let full = periodic(n);
            let folded = periodic_folded(n);
            assert!((folded.weight.iter().sum::<f64>() - 1.0).abs() < 1e-14, "n={n}");
            if n.is_multiple_of(2) {
                assert_eq!(folded.phase.len(), n / 2 + usize::from(n.is_multiple_of(4)), "n={n}");
            }
            // symmetric about π/2: functions of sin s, and even powers of cos s
            let f = |s: f64, c: f64| (1.3 * s).exp() * (0.7 + c * c) + (2.0 * s).sin() * c * c;
            let sum = |r: &OwnedPeriodicRule| -> f64 {
                (0..r.phase.len()).map(|j| r.weight[j] * f(r.sin[j], r.cos[j])).sum()
            };
            let (a, b) = (sum(&full), sum(&folded));
            assert!((a - b).abs() <= 4e-15 * a.abs(), "n={n}: {a} vs {b}");
        }
    }
}
