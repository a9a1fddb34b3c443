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

/// Borrowed Gauss–Legendre rule on `[0, 1]`, or a composite one: `panels` equal
/// panels with the same number of nodes each, in order.
#[derive(Debug, Clone, Copy)]
pub struct GaussRule<'a> {
    /// Nodes in `(0, 1)`.
    pub node: &'a [f64],
    /// Weights, summing to 1.
    pub weight: &'a [f64],
    /// Number of panels (1: a plain Gauss–Legendre rule).
    pub panels: usize,
}

/// A tail whose tangent angle is tabulated at run time (a gait with
/// `tabulated = true`, such as the flexible fin's): a rule on `[0, 1]` of the
/// tail's length with its integration matrix, and the angle `φ`, `∂φ/∂s` and
/// `∂²φ/∂s²` (`s = ω0 t` the phase) at every time node × tail node of the time
/// rule it is used with (time-major: `[j·n + i]`), and `φ` at the tip per time node.
#[derive(Debug, Clone, Copy)]
pub struct TabulatedTail<'a> {
    /// Nodes in `[0, 1]`.
    pub node: &'a [f64],
    /// Weights, summing to 1.
    pub weight: &'a [f64],
    /// The integration matrix, column-major: `columns[j·n + i] = ∫_0^{node_i} ℓ_j`
    /// (ℓ_j the rule's cardinal functions), in fractions of the length.
    pub columns: &'a [f64],
    /// `φ` at `[j·n + i]`.
    pub phi: &'a [f64],
    /// `∂φ/∂s` at `[j·n + i]`.
    pub phis: &'a [f64],
    /// `∂²φ/∂s²` at `[j·n + i]`.
    pub phiss: &'a [f64],
    /// `φ` at the tip, per time node.
    pub phi_tip: &'a [f64],
}

impl TabulatedTail<'_> {
    /// The cumulative integrals from the base of `K` integrands at the nodes:
    /// `out[k][i] = length · Σ_j columns[j·n + i] f[k][j]`, blocks of `n`.
    #[inline]
    pub fn cumulate<const K: usize>(&self, f: &[f64], out: &mut [f64], length: f64) {
        let n = self.node.len();
        for k in 0..K {
            let (fk, ok) = (&f[k * n..(k + 1) * n], &mut out[k * n..(k + 1) * n]);
            ok.fill(0.0);
            for (j, &fj) in fk.iter().enumerate() {
                let scaled = length * fj;
                for (o, &w) in ok.iter_mut().zip(&self.columns[j * n..(j + 1) * n]) {
                    *o += w * scaled;
                }
            }
        }
    }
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

/// An owned Gauss–Legendre rule on `[0, 1]` (composite if `panels > 1`).
#[derive(Debug, Clone, PartialEq)]
pub struct OwnedGaussRule {
    /// Nodes.
    pub node: Vec<f64>,
    /// Weights.
    pub weight: Vec<f64>,
    /// Number of equal panels.
    pub panels: usize,
}

impl OwnedGaussRule {
    /// Borrow as a [`GaussRule`].
    pub fn as_rule(&self) -> GaussRule<'_> {
        GaussRule { node: &self.node, weight: &self.weight, panels: self.panels }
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

#[cfg(test)]
mod nested_model_tests {
    use super::*;

    /// The closed-form inversion picks exactly what a search of the model would.
    #[test]
    fn nested_size_agrees_with_a_direct_search_of_the_model() {
        let target = ADAPTIVE_TOLERANCE.ln();
        for &b in &[0.0, 0.1, 1.0, 4.25, 10.0, 37.0, 120.0, 300.0, 617.0] {
            let (m, p) = nested_size(b);
            assert!(nested_error_model(m, p, b) <= target, "b={b}: {m} x {p}");
            // no cheaper choice of the ladder fits
            let cost = |m: usize, p: usize| (m * p) as f64 * (m as f64 + NESTED_NODE_COST);
            for &m2 in &NESTED_PANEL_NODES {
                for p2 in 1..=NESTED_MAX_PANELS {
                    if nested_error_model(m2, p2, b) <= target {
                        assert!(cost(m2, p2) >= cost(m, p), "b={b}: {m2} x {p2} is cheaper than {m} x {p}");
                        break;
                    }
                }
            }
        }
    }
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

/// Multiplier of the tail bandwidth in the error model of a nested tail's rule.
pub const NESTED_MULTIPLICITY: f64 = 2.0;
/// Shift of a panel's bandwidth in the error model of a nested tail's rule.
pub const NESTED_SHIFT: f64 = 0.5;
/// Nodes per panel the nested selection chooses from.
pub const NESTED_PANEL_NODES: [usize; 8] = [6, 8, 10, 12, 16, 20, 24, 32];
/// Most panels of a nested tail's rule.
pub const NESTED_MAX_PANELS: usize = 256;
/// Cost of a tail node besides the cumulative integrals, in multiply-adds (the
/// angle, its sine and cosine, the integrands, the density): the selection
/// minimises `nodes · (nodes per panel + this)`.
const NESTED_NODE_COST: f64 = 64.0;

/// Measured constant of the cumulative integrals' error: for `e^{iωξ}` on `[0, 1]`
/// the largest error of `m` nodes' integrals to the nodes is at most
/// `NESTED_CONSTANT/m · (ω/4)^m / m!` (measured for the ladder's sizes over errors
/// from 1e-13 to 1e-6: the ratio to `(ω/4)^m/m!` times `m` is 0.32 at 6 to 12
/// nodes and falls to 0.11 at 32 and with growing `ω`; the classical bound has 2
/// in place of `0.35/m`).
pub const NESTED_CONSTANT: f64 = 0.35;

/// Error model of the cumulative integrals of a nested tail on `panels` equal
/// panels of `m` Gauss–Legendre nodes: in each panel the integrand's interpolant is
/// integrated from the panel's start to each node (exact for degree `< m`, half the
/// degree of the quadrature itself), with error `NESTED_CONSTANT/m · (ω/4)^m / m!`
/// for `e^{iωξ}` on the panel, `ω = NESTED_MULTIPLICITY·b/panels + NESTED_SHIFT`;
/// the panels' errors add up. Returns the natural logarithm of the estimate.
pub fn nested_error_model(m: usize, panels: usize, bandwidth: f64) -> f64 {
    let w = NESTED_MULTIPLICITY * bandwidth / panels as f64 + NESTED_SHIFT;
    (NESTED_CONSTANT / m as f64).ln() + m as f64 * (0.25 * w).ln() - ln_factorial_cached(m) + (panels as f64).ln()
}

/// `ln m!` for `m ≤ 64` from a table built once (the nested sizing runs at every call).
fn ln_factorial_cached(m: usize) -> f64 {
    static TABLE: std::sync::OnceLock<[f64; 65]> = std::sync::OnceLock::new();
    match TABLE.get_or_init(|| std::array::from_fn(ln_factorial)).get(m) {
        Some(&v) => v,
        None => ln_factorial(m),
    }
}

/// The largest tail bandwidth `m`-node panels resolve per panel to
/// [`ADAPTIVE_TOLERANCE`] ([`nested_error_model`] solved for the panel's `ω` with
/// the sum over panels left out), for each of [`NESTED_PANEL_NODES`].
fn nested_panel_limits() -> &'static [f64; NESTED_PANEL_NODES.len()] {
    static LIMITS: std::sync::OnceLock<[f64; NESTED_PANEL_NODES.len()]> = std::sync::OnceLock::new();
    LIMITS.get_or_init(|| {
        let target = ADAPTIVE_TOLERANCE.ln();
        NESTED_PANEL_NODES
            .map(|m| 4.0 * ((target - (NESTED_CONSTANT / m as f64).ln() + ln_factorial_cached(m)) / m as f64).exp())
    })
}

/// The cheapest `(nodes per panel, panels)` whose error model is below
/// [`ADAPTIVE_TOLERANCE`] for tail bandwidth `b` (the most panels of the largest
/// panels if none is): for each panel size the fewest panels (the model inverted in
/// closed form, then the sum over panels accounted by stepping up), the cheapest by
/// `nodes · (nodes per panel + NESTED_NODE_COST)`.
pub fn nested_size(bandwidth: f64) -> (usize, usize) {
    let target = ADAPTIVE_TOLERANCE.ln();
    let limits = nested_panel_limits();
    let mut best: Option<(f64, usize, usize)> = None;
    for (&m, &w) in NESTED_PANEL_NODES.iter().zip(limits) {
        if w <= NESTED_SHIFT {
            continue;
        }
        // ω per panel = A b / P + B ≤ w without the log of the sum over panels
        let mut p = ((NESTED_MULTIPLICITY * bandwidth / (w - NESTED_SHIFT)).ceil() as usize).max(1);
        while p <= NESTED_MAX_PANELS && nested_error_model(m, p, bandwidth) > target {
            p += 1;
        }
        if p > NESTED_MAX_PANELS {
            continue;
        }
        let n = (m * p) as f64;
        let cost = n * (m as f64 + NESTED_NODE_COST);
        if best.is_none_or(|b| cost < b.0) {
            best = Some((cost, m, p));
        }
    }
    best.map_or((NESTED_PANEL_NODES[NESTED_PANEL_NODES.len() - 1], NESTED_MAX_PANELS), |b| (b.1, b.2))
}

static NESTED_CACHE: [[std::sync::OnceLock<OwnedGaussRule>; NESTED_MAX_PANELS]; NESTED_PANEL_NODES.len()] =
    [const { [const { std::sync::OnceLock::new() }; NESTED_MAX_PANELS] }; NESTED_PANEL_NODES.len()];

/// The composite Gauss–Legendre rule of a nested tail for tail bandwidth `b`
/// ([`nested_size`]), built once per size and kept.
pub fn nested_gauss_for(bandwidth: f64) -> &'static OwnedGaussRule {
    let (m, panels) = nested_size(bandwidth);
    let i = NESTED_PANEL_NODES.iter().position(|&k| k == m).expect("a ladder size");
    NESTED_CACHE[i][panels - 1].get_or_init(|| composite_gauss_legendre(m, panels))
}

/// `panels` equal panels of `[0, 1]` with the `m`-point Gauss–Legendre rule on each.
pub fn composite_gauss_legendre(m: usize, panels: usize) -> OwnedGaussRule {
    assert!(panels >= 1, "a composite rule needs at least one panel");
    let base = gauss_legendre(m);
    let h = 1.0 / panels as f64;
    let mut node = Vec::with_capacity(m * panels);
    let mut weight = Vec::with_capacity(m * panels);
    for p in 0..panels {
        for (&x, &w) in base.node.iter().zip(&base.weight) {
            node.push((p as f64 + x) * h);
            weight.push(w * h);
        }
    }
    OwnedGaussRule { node, weight, panels }
}

/// `Σ a_i b_i` over the shorter of the two (four partial sums: the loop is a
/// throughput-bound reduction, not one long dependency chain).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut s = [0.0f64; 4];
    let chunks = n / 4;
    for c in 0..chunks {
        for l in 0..4 {
            s[l] += a[4 * c + l] * b[4 * c + l];
        }
    }
    let mut tail = 0.0;
    for i in 4 * chunks..n {
        tail += a[i] * b[i];
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

/// The integration matrix of the `n`-point Gauss–Legendre rule on `[0, 1]`
/// ([`gauss_legendre`]`(n)`), row-major: `W[i][j] = ∫_0^{ξ_i} ℓ_j(ξ) dξ` with `ℓ_j`
/// the Lagrange polynomials of the nodes, so that `Σ_j W[i][j] f(ξ_j)` is the
/// integral from 0 to the node `ξ_i` of the interpolant of `f` (exact for
/// polynomials of degree `< n`). Built from the discrete Legendre expansion,
/// `ℓ_j(x) = w_j Σ_{k<n} (k + ½) P_k(x_j) P_k(x)` on `[−1, 1]`, and
/// `∫_{−1}^{x} P_k = (P_{k+1} − P_{k−1})(x)/(2k + 1)`; `O(n³)` once per size.
pub fn cumulative(n: usize) -> Vec<f64> {
    let rule = gauss_legendre(n);
    let x: Vec<f64> = rule.node.iter().map(|&xi| 2.0 * xi - 1.0).collect();
    // P_k(x_j), k = 0..=n, by the recurrence
    let mut p = vec![0.0f64; (n + 1) * n];
    for (j, &xj) in x.iter().enumerate() {
        let (mut p0, mut p1) = (1.0, xj);
        p[j] = 1.0;
        if n >= 1 {
            p[n + j] = xj;
        }
        for k in 2..=n {
            let kf = k as f64;
            let p2 = ((2.0 * kf - 1.0) * xj * p1 - (kf - 1.0) * p0) / kf;
            p[k * n + j] = p2;
            p0 = p1;
            p1 = p2;
        }
    }
    // I_k(x_i) = ∫_{−1}^{x_i} P_k
    let integral = |k: usize, i: usize| {
        if k == 0 {
            x[i] + 1.0
        } else {
            (p[(k + 1) * n + i] - p[(k - 1) * n + i]) / (2.0 * k as f64 + 1.0)
        }
    };
    let mut w = vec![0.0f64; n * n];
    for i in 0..n {
        let ik: Vec<f64> = (0..n).map(|k| integral(k, i)).collect();
        for j in 0..n {
            let mut sum = 0.0;
            for (k, &ik) in ik.iter().enumerate() {
                sum += (k as f64 + 0.5) * p[k * n + j] * ik;
            }
            // weights on [0, 1] are half those on [−1, 1], and so is the integral
            w[i * n + j] = rule.weight[j] * sum;
        }
    }
    w
}

static CUMULATIVE_CACHE: Cache<Vec<f64>, NG> = [const { std::sync::OnceLock::new() }; NG];
static CUMULATIVE_OTHER: std::sync::Mutex<Vec<(usize, &'static [f64])>> = std::sync::Mutex::new(Vec::new());

/// The transpose of [`cumulative`]`(n)` (column-major: `W[i][j]` at `j·n + i`, so
/// that the integrals to every node are a sum of contiguous columns scaled by the
/// integrand's values — updates that vectorise), built once per size and kept (the
/// ladder's sizes without a lock; any other size, as a convergence study uses,
/// behind one).
pub fn cumulative_matrix(n: usize) -> &'static [f64] {
    let transposed = |n: usize| {
        let w = cumulative(n);
        let mut t = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                t[j * n + i] = w[i * n + j];
            }
        }
        t
    };
    if let Some(i) = GAUSS_SIZES.iter().position(|&m| m == n) {
        return CUMULATIVE_CACHE[i].get_or_init(|| transposed(n));
    }
    let mut other = CUMULATIVE_OTHER.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&(_, w)) = other.iter().find(|(m, _)| *m == n) {
        return w;
    }
    let w: &'static [f64] = Vec::leak(transposed(n));
    other.push((n, w));
    w
}

/// The cumulative integrals of `panels` consecutive panels of `m` nodes each, for
/// `K` integrands at once: `out[k][i] = Σ_{panels before} (weights · f[k]) + h·Σ_j W[i][j] f[k][j]`
/// over the node `i`'s own panel, with `columns` the transposed integration matrix
/// ([`cumulative_matrix`]`(m)`), `h` the panel's length and `weight` the composite
/// rule's weights scaled to the whole length. `f` and `out` hold `K` blocks of `m·panels`.
#[inline]
pub fn cumulate<const K: usize>(
    f: &[f64],
    out: &mut [f64],
    columns: &[f64],
    weight: &[f64],
    (m, panels, h, total): (usize, usize, f64, f64),
) {
    let n = m * panels;
    for k in 0..K {
        let (fk, ok) = (&f[k * n..(k + 1) * n], &mut out[k * n..(k + 1) * n]);
        let mut before = 0.0f64;
        for p in 0..panels {
            let (fp, op) = (&fk[p * m..(p + 1) * m], &mut ok[p * m..(p + 1) * m]);
            op.fill(before);
            for (j, &fj) in fp.iter().enumerate() {
                let scaled = h * fj;
                for (o, &w) in op.iter_mut().zip(&columns[j * m..(j + 1) * m]) {
                    *o += w * scaled;
                }
            }
            before += total * dot(&weight[p * m..(p + 1) * m], fp);
        }
    }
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
    OwnedGaussRule { node: xs, weight: ws, panels: 1 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cumulative_matrix_integrates_polynomials_of_degree_below_n_exactly() {
        for n in [1usize, 2, 5, 16, 40, 96] {
            let r = gauss_legendre(n);
            let w = cumulative(n);
            // the transposed, cached form holds the same numbers
            let t = cumulative_matrix(n);
            assert!((0..n).all(|i| (0..n).all(|j| t[j * n + i] == w[i * n + j])), "n={n}");
            for k in 0..n {
                let f: Vec<f64> = r.node.iter().map(|x| x.powi(k as i32)).collect();
                for i in 0..n {
                    let got = dot(&w[i * n..(i + 1) * n], &f);
                    let want = r.node[i].powi(k as i32 + 1) / (k as f64 + 1.0);
                    assert!((got - want).abs() <= 1e-14 * (1.0 + n as f64 / 8.0), "n={n} k={k} i={i}: {got} vs {want}");
                }
            }
        }
    }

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
