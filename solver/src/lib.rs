//! Every real intersection of two real plane conics.
//!
//! Given two bivariate quadratics
//!
//! ```text
//! P(x, y) = p0 + p1 x + p2 x² + p3 y + p4 x y + p5 y²
//! Q(x, y) = q0 + q1 x + q2 x² + q3 y + q4 x y + q5 y²
//! ```
//!
//! [`solve`] returns every isolated real solution of `P = Q = 0`, each polished
//! by Newton's method and verified, with its residuals and a conditioning
//! indicator, together with a [`Verdict`] for the degenerate cases: a curve of
//! solutions (proportional equations, or an equation that is identically zero),
//! a shared line, lower degree, and solutions at infinity.
//!
//! # Method
//!
//! 1. **Normalisation.** Each equation is divided by its largest coefficient and
//!    the unknowns are rescaled by powers of two chosen by a least-squares
//!    balance of the coefficient magnitudes (so that multiplying an equation by
//!    `10^k` or rescaling an unknown changes nothing but rounding).
//! 2. **Generic position.** A fixed shear `x = u + t·v, y = v` makes the
//!    coefficient of `v²` non-zero in both equations (`t` is chosen from a
//!    short list to maximise the smaller of the two).
//! 3. **Elimination.** With `P = a₁v² + b₁(u)v + c₁(u)` and
//!    `Q = a₂v² + b₂(u)v + c₂(u)`, the Sylvester resultant
//!    `R(u) = (a₁c₂ − a₂c₁)² − (a₁b₂ − a₂b₁)(b₁c₂ − b₂c₁)` has degree ≤ 4;
//!    its degree deficit is the number of intersections at infinity (Bézout).
//!    `R ≡ 0` means a common component.
//! 4. **Roots.** The real roots of `R`, isolated between the real roots of its
//!    derivative (recursively down to a quadratic; Fujiwara's bound closes the
//!    outer intervals): on each interval `R` is monotone, so a sign change holds
//!    one root, found by Newton's method safeguarded by bisection. A critical
//!    point where `R` is within rounding of zero is kept as a (near-)double root.
//! 5. **Back-substitution.** At a root `u` the two quadratics in `v` share a
//!    root; eliminating `v²` gives it: `(a₂b₁ − a₁b₂) v = a₁c₂ − a₂c₁`. Where that
//!    equation is degenerate (both roots shared, i.e. two points with the same
//!    `u`), every real root `v` of `P(u, ·)` and of `Q(u, ·)` is a candidate.
//! 6. **Polishing and verification.** Newton's method on the 2×2 system (at most
//!    60 steps), then acceptance only if both residuals are below `1e-9` of the
//!    sum of the absolute values of the terms; duplicates are merged. A
//!    coordinate that is zero within rounding is reported as exactly zero.
//!
//! The conditioning indicator of a root is the sine of the angle between the
//! gradients of `P` and `Q` there (1: transversal crossing; 0: tangency, i.e. a
//! multiple root); a root at a singular point of either conic (a line pair's
//! crossing, a point conic) is flagged multiple too.
//!
//! Tested by constructed cases with known root sets (`tests/constructed.rs`),
//! property tests over conics built through random points across six orders of
//! magnitude (20 000 cases each: recall, scale invariance, agreement with a
//! brute-force multistart Newton) and the cases they once found (`tests/regression.rs`).
//!
//! Every loop is bounded; no input of finite numbers panics; NaN or infinite
//! input is an error.

#![warn(missing_docs)]

/// A bivariate quadratic `c0 + c1 x + c2 x² + c3 y + c4 x y + c5 y²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadratic(pub [f64; 6]);

impl Quadratic {
    /// Value at `(x, y)`.
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let c = &self.0;
        c[0] + x * (c[1] + c[2] * x + c[4] * y) + y * (c[3] + c[5] * y)
    }

    /// Gradient at `(x, y)`.
    pub fn grad(&self, x: f64, y: f64) -> (f64, f64) {
        let c = &self.0;
        (c[1] + 2.0 * c[2] * x + c[4] * y, c[3] + c[4] * x + 2.0 * c[5] * y)
    }

    /// Sum of the absolute values of the terms at `(x, y)`: the scale of rounding errors in [`Self::eval`].
    pub fn magnitude(&self, x: f64, y: f64) -> f64 {
        let c = &self.0;
        c[0].abs()
            + (c[1] * x).abs()
            + (c[2] * x * x).abs()
            + (c[3] * y).abs()
            + (c[4] * x * y).abs()
            + (c[5] * y * y).abs()
    }

    /// `|value|` at `(x, y)` relative to [`Self::magnitude`] there: 0 on the curve,
    /// rounding-level (~1e-16) for a point that is on it as far as floating point can tell.
    pub fn relative_residual(&self, x: f64, y: f64) -> f64 {
        self.eval(x, y).abs() / self.magnitude(x, y).max(f64::MIN_POSITIVE)
    }

    /// Whether `(x, y)`, where the gradient is `(gx, gy)`, is (within 1e-6 of the
    /// gradient's own terms) a singular point of the conic — both partial
    /// derivatives vanish, as at the crossing of a line pair or a point conic. A
    /// root there is a multiple intersection whatever the other curve does, though
    /// the two gradients' directions, tiny and dominated by the root's error, need
    /// not look parallel.
    fn singular_at(&self, x: f64, y: f64, (gx, gy): (f64, f64)) -> bool {
        let c = &self.0;
        let sx = c[1].abs() + (2.0 * c[2] * x).abs() + (c[4] * y).abs();
        let sy = c[3].abs() + (c[4] * x).abs() + (2.0 * c[5] * y).abs();
        gx.abs() <= 1e-6 * sx && gy.abs() <= 1e-6 * sy
    }

    fn max_abs(&self) -> f64 {
        self.0.iter().fold(0.0f64, |m, c| m.max(c.abs()))
    }

    fn is_zero(&self) -> bool {
        self.0.iter().all(|&c| c == 0.0)
    }

    fn degree(&self) -> usize {
        if self.0[2] != 0.0 || self.0[4] != 0.0 || self.0[5] != 0.0 {
            2
        } else if self.0[1] != 0.0 || self.0[3] != 0.0 {
            1
        } else {
            0
        }
    }

    /// Substitute `x = sx·X, y = sy·Y`.
    fn scaled(&self, sx: f64, sy: f64) -> Quadratic {
        let c = &self.0;
        Quadratic([c[0], c[1] * sx, c[2] * sx * sx, c[3] * sy, c[4] * sx * sy, c[5] * sy * sy])
    }

    /// Substitute `x = u + t v, y = v`.
    fn sheared(&self, t: f64) -> Quadratic {
        let c = &self.0;
        Quadratic([c[0], c[1], c[2], c[3] + c[1] * t, c[4] + 2.0 * c[2] * t, c[5] + c[4] * t + c[2] * t * t])
    }
}

/// One isolated real solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// First unknown.
    pub x: f64,
    /// Second unknown.
    pub y: f64,
    /// `|P|` and `|Q|` at the root, each relative to the sum of the absolute values of its terms.
    pub residual: [f64; 2],
    /// Sine of the angle between the gradients of `P` and `Q` (1 transversal, 0 tangential).
    pub crossing: f64,
    /// Whether the root is multiple: a tangential intersection (`crossing < 1e-6`), or a
    /// singular point of either conic (both of its partial derivatives vanish there).
    pub multiple: bool,
}

/// What the solution set looks like beyond its isolated points.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Finitely many solutions; `at_infinity` more are at infinity (counted with multiplicity, Bézout).
    Isolated {
        /// Intersections at infinity.
        at_infinity: usize,
    },
    /// The equations are proportional (or one is identically zero): a curve of solutions.
    Curve,
    /// The conics share the line `l0 + l1 x + l2 y = 0`: every point of it is a solution; the
    /// reported roots are the isolated solutions off the line.
    SharedLine {
        /// Line coefficients `[l0, l1, l2]`, normalised to unit `(l1, l2)`.
        line: [f64; 3],
    },
    /// Neither equation involves the unknowns and they are not both zero: no solution.
    Inconsistent,
}

/// Roots and verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Isolated real roots, sorted by `x` then `y`; a coordinate that is zero
    /// within rounding is exactly zero.
    pub roots: Vec<Root>,
    /// Degenerate structure, if any.
    pub verdict: Verdict,
}

/// Errors of [`solve`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// A coefficient is NaN or infinite.
    #[error("coefficient {index} of equation {equation} is not finite ({value})")]
    NonFinite {
        /// 0 for `P`, 1 for `Q`.
        equation: usize,
        /// Coefficient index 0..6.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// Relative residual below which a polished point is accepted as a root.
pub const ACCEPT: f64 = 1e-9;

/// Solve `P = Q = 0` for every isolated real solution.
pub fn solve(p: &Quadratic, q: &Quadratic) -> Result<Solution, SolveError> {
    for (e, eq) in [p, q].iter().enumerate() {
        for (i, &c) in eq.0.iter().enumerate() {
            if !c.is_finite() {
                return Err(SolveError::NonFinite { equation: e, index: i, value: c });
            }
        }
    }
    // 1. normalise equations by powers of two (exact) and balance the unknowns
    let pn = normalise(p);
    let qn = normalise(q);
    let (sx, sy) = balance(&pn, &qn);
    let ps = pn.scaled(sx, sy);
    let qs = qn.scaled(sx, sy);
    let mut sol = solve_scaled(&ps, &qs);
    // back to the caller's units, re-verified on the caller's equations
    for r in &mut sol.roots {
        *r = snap_zeros(p, q, describe(p, q, r.x * sx, r.y * sy));
    }
    if let Verdict::SharedLine { line } = &mut sol.verdict {
        // l0 + l1 X + l2 Y with X = x/sx, Y = y/sy
        let l = [line[0], line[1] / sx, line[2] / sy];
        let n = (l[1] * l[1] + l[2] * l[2]).sqrt();
        *line = [l[0] / n, l[1] / n, l[2] / n];
    }
    sol.roots.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    Ok(sol)
}

/// Rounding floor of the relative residuals: a point within it satisfies the
/// equations as well as floating point can tell.
const RESIDUAL_FLOOR: f64 = 8.0 * f64::EPSILON;

/// A coordinate that is zero within rounding is reported as exactly zero: if
/// setting it to zero keeps both relative residuals within the rounding floor (and
/// no worse than the root's own), the root is moved there. Newton's method creeps
/// towards a multiple root at the origin and stops at values like 1e-308; the
/// test is relative to each equation's terms, so a root whose natural scale is
/// tiny (the problem scaled that way) keeps its value.
fn snap_zeros(p: &Quadratic, q: &Quadratic, mut r: Root) -> Root {
    for axis in [0, 1] {
        let (x, y) = if axis == 0 { (0.0, r.y) } else { (r.x, 0.0) };
        if (x, y) == (r.x, r.y) {
            continue;
        }
        let worst = p.relative_residual(x, y).max(q.relative_residual(x, y));
        if worst <= RESIDUAL_FLOOR && worst <= r.residual[0].max(r.residual[1]).max(RESIDUAL_FLOOR) {
            r = describe(p, q, x, y);
        }
    }
    r
}

/// `log2|x|` to within 0.09 (exponent plus the linear interpolant of the
/// mantissa), for the scaling heuristics; `x` finite and non-zero.
fn approx_log2(x: f64) -> f64 {
    let bits = x.abs().to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i64;
    if exp == 0 {
        // subnormal: exact logarithm, rare
        return x.abs().log2();
    }
    let mantissa = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52)); // in [1, 2)
    (exp - 1023) as f64 + (mantissa - 1.0)
}

fn pow2_near(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return 1.0;
    }
    let e = approx_log2(x).round().clamp(-1000.0, 1000.0);
    2f64.powi(e as i32)
}

fn normalise(p: &Quadratic) -> Quadratic {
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
fn balance(p: &Quadratic, q: &Quadratic) -> (f64, f64) {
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

fn solve_scaled(p: &Quadratic, q: &Quadratic) -> Solution {
    let (dp, dq) = (p.degree(), q.degree());
    if p.is_zero() || q.is_zero() {
        return if (p.is_zero() && q.is_zero()) || dp.max(dq) > 0 {
            Solution { roots: vec![], verdict: Verdict::Curve }
        } else {
            Solution { roots: vec![], verdict: Verdict::Inconsistent }
        };
    }
    if dp == 0 || dq == 0 {
        // a non-zero constant equation: no solution
        return Solution { roots: vec![], verdict: Verdict::Inconsistent };
    }
    if proportional(p, q) {
        return Solution { roots: vec![], verdict: Verdict::Curve };
    }
    if dp == 1 && dq == 1 {
        return lines(p, q);
    }
    // 2. generic position
    let shears = [0.0, 0.414_213_562_373_095_1, -0.732_050_807_568_877_2, 1.236_067_977_499_79, -1.618_033_988_749_895];
    let mut best = (f64::NEG_INFINITY, 0.0);
    for &t in &shears {
        let mut score = f64::INFINITY;
        for e in [p, q] {
            if e.degree() == 2 {
                let a = e.sheared(t);
                score = score.min(a.0[5].abs() / a.max_abs().max(f64::MIN_POSITIVE));
            }
        }
        if score > best.0 * 1.5 {
            best = (score, t);
        }
    }
    let t = best.1;
    let (ps, qs) = (p.sheared(t), q.sheared(t));

    // 3. resultant in v
    let (res, scale) = resultant(&ps, &qs);
    // a coefficient is zero when it is below the rounding noise of its own computation
    let deg = (0..5).rev().find(|&k| res[k].abs() > 1e-13 * scale[k]);
    let bezout = dp * dq;
    let Some(deg) = deg else {
        // R ≡ 0: a common component that is not the whole conic (not proportional): a line
        return shared_line(p, q);
    };
    // 4. real roots of the resultant, with its near-double roots (tangencies)
    let us = real_roots(&res[..=deg], &scale[..=deg], 1e-10);

    // 5. candidates: at a root u the two quadratics in v share a root; eliminating
    // v² leaves the linear equation  (a2 b1 − a1 b2) v = a1 c2 − a2 c1
    // at most 7 values of u (4 roots and 3 near-double critical points), each giving
    // one candidate or, where the eliminant is ill-conditioned, up to 2 + 2
    let mut candidates: Few<(f64, f64), 32> = Few::new();
    let (pc, qc) = (&ps.0, &qs.0);
    for &u in us.as_slice() {
        let (a1, b1, c1) = (pc[5], pc[3] + pc[4] * u, pc[0] + pc[1] * u + pc[2] * u * u);
        let (a2, b2, c2) = (qc[5], qc[3] + qc[4] * u, qc[0] + qc[1] * u + qc[2] * u * u);
        let den = a2 * b1 - a1 * b2;
        if den.abs() > 1e-6 * ((a2 * b1).abs() + (a1 * b2).abs()) {
            let v = (a1 * c2 - a2 * c1) / den;
            candidates.push((u + t * v, v));
        } else {
            // both roots shared (two points on the same line u = const), or ill-conditioned:
            // every real root of either quadratic is a candidate
            for (a, b, c) in [(a1, b1, c1), (a2, b2, c2)] {
                for &v in quadratic_roots(a, b, c).as_slice() {
                    candidates.push((u + t * v, v));
                }
            }
        }
    }
    // 6. polish, verify, merge
    let mut roots: Vec<Root> = Vec::with_capacity(4);
    for &(x0, y0) in candidates.as_slice() {
        let Some((x, y)) = newton(p, q, x0, y0) else {
            continue;
        };
        let r = describe(p, q, x, y);
        if r.residual[0] > ACCEPT || r.residual[1] > ACCEPT {
            continue;
        }
        if !roots.iter().any(|s| same(s, &r)) {
            roots.push(r);
        }
    }
    let finite_with_multiplicity = deg;
    Solution { roots, verdict: Verdict::Isolated { at_infinity: bezout.saturating_sub(finite_with_multiplicity) } }
}

/// Two lines.
fn lines(p: &Quadratic, q: &Quadratic) -> Solution {
    let (a, b, c) = (p.0[1], p.0[3], p.0[0]);
    let (d, e, f) = (q.0[1], q.0[3], q.0[0]);
    let det = a * e - b * d;
    if det.abs() <= 1e-14 * (a.abs() + b.abs()) * (d.abs() + e.abs()) {
        // parallel and distinct (proportional lines were handled before): they meet at infinity
        return Solution { roots: vec![], verdict: Verdict::Isolated { at_infinity: 1 } };
    }
    let x = (-c * e + b * f) / det;
    let y = (-a * f + c * d) / det;
    let (x, y) = newton(p, q, x, y).unwrap_or((x, y));
    Solution { roots: vec![describe(p, q, x, y)], verdict: Verdict::Isolated { at_infinity: 0 } }
}

fn same(a: &Root, b: &Root) -> bool {
    let tol = 1e-7 * (1.0 + a.x.abs().max(b.x.abs()) + a.y.abs().max(b.y.abs()));
    let tol_mult = if a.multiple || b.multiple { 1e-4 * (1.0 + a.x.abs() + a.y.abs()) } else { tol };
    (a.x - b.x).abs() <= tol_mult && (a.y - b.y).abs() <= tol_mult
}

fn proportional(p: &Quadratic, q: &Quadratic) -> bool {
    let (mp, mq) = (p.max_abs(), q.max_abs());
    for i in 0..6 {
        for j in 0..6 {
            if (p.0[i] * q.0[j] - p.0[j] * q.0[i]).abs() > 1e-13 * mp * mq {
                return false;
            }
        }
    }
    true
}

/// A list of at most `N` values on the stack (the solver allocates only its result).
#[derive(Clone, Copy)]
struct Few<T: Copy + Default, const N: usize> {
    items: [T; N],
    len: usize,
}

impl<T: Copy + Default, const N: usize> Few<T, N> {
    fn new() -> Self {
        Few { items: [T::default(); N], len: 0 }
    }
    fn from_slice(xs: &[T]) -> Self {
        let mut f = Self::new();
        xs.iter().for_each(|&x| f.push(x));
        f
    }
    fn push(&mut self, x: T) {
        // every use is sized for its worst case; a full list would drop a root
        debug_assert!(self.len < N, "Few<_, {N}> is full");
        if self.len < N {
            self.items[self.len] = x;
            self.len += 1;
        }
    }
    fn as_slice(&self) -> &[T] {
        &self.items[..self.len]
    }
}

/// A polynomial in `u` of degree ≤ 4, ascending coefficients (no allocation).
type Poly = [f64; 5];

fn pmul(a: &Poly, b: &Poly) -> Poly {
    let mut out = [0.0; 5];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate().take(5 - i) {
            out[i + j] += x * y;
        }
    }
    out
}

fn pabs(a: &Poly) -> Poly {
    a.map(f64::abs)
}

fn pcomb(a: &Poly, b: &Poly, sign: f64) -> Poly {
    std::array::from_fn(|k| a[k] + sign * b[k])
}

/// Resultant in `v` (coefficients of `u⁰..u⁴`) and the magnitude scale of each
/// coefficient (the same computation on absolute values).
fn resultant(p: &Quadratic, q: &Quadratic) -> (Poly, Poly) {
    let poly = |c: &[f64]| -> Poly { std::array::from_fn(|k| c.get(k).copied().unwrap_or(0.0)) };
    let (a1, b1, c1) = (poly(&[p.0[5]]), poly(&[p.0[3], p.0[4]]), poly(&[p.0[0], p.0[1], p.0[2]]));
    let (a2, b2, c2) = (poly(&[q.0[5]]), poly(&[q.0[3], q.0[4]]), poly(&[q.0[0], q.0[1], q.0[2]]));
    let x = pcomb(&pmul(&a1, &c2), &pmul(&a2, &c1), -1.0);
    let y = pcomb(&pmul(&a1, &b2), &pmul(&a2, &b1), -1.0);
    let z = pcomb(&pmul(&b1, &c2), &pmul(&b2, &c1), -1.0);
    let r = pcomb(&pmul(&x, &x), &pmul(&y, &z), -1.0);
    let m = |u: &Poly, v: &Poly| pmul(&pabs(u), &pabs(v));
    let xa = pcomb(&m(&a1, &c2), &m(&a2, &c1), 1.0);
    let ya = pcomb(&m(&a1, &b2), &m(&a2, &b1), 1.0);
    let za = pcomb(&m(&b1, &c2), &m(&b2, &c1), 1.0);
    let ra = pcomb(&m(&xa, &xa), &m(&ya, &za), 1.0);
    (r, ra)
}

/// `c(x)` and `c'(x)` by Horner's scheme (ascending coefficients).
#[inline]
fn horner(c: &[f64], x: f64) -> (f64, f64) {
    let mut f = 0.0;
    let mut d = 0.0;
    for &ck in c.iter().rev() {
        d = d * x + f;
        f = f * x + ck;
    }
    (f, d)
}

/// Every real root of a polynomial with ascending coefficients `c` (leading
/// coefficient non-zero, degree ≤ 4), sorted, plus its near-double roots.
///
/// Roots are isolated by the real roots of the derivative (recursively): `c` is
/// monotone between consecutive critical points, so each interval with a sign
/// change holds exactly one root, found by Newton's method safeguarded by
/// bisection. A critical point where `|c|` is within `near_double` of the
/// rounding scale `scale(|x|)` is a (near-)double root that rounding may have
/// lifted off zero; it is returned too, for the caller to verify.
fn real_roots(c: &[f64], scale: &[f64], near_double: f64) -> Few<f64, 8> {
    let n = c.len() - 1;
    let mut out = Few::new();
    match n {
        0 => return out,
        1 => {
            out.push(-c[0] / c[1]);
            return out;
        }
        2 => {
            let mut r = quadratic_roots(c[2], c[1], c[0]);
            r.items[..r.len].sort_by(f64::total_cmp);
            r.as_slice().iter().for_each(|&x| out.push(x));
            if r.len == 0 {
                // a vertex just above zero is a near-double root
                let e = -c[1] / (2.0 * c[2]);
                push_near_double(&mut out, c, scale, near_double, e);
            }
            return out;
        }
        _ => {}
    }
    // derivative of the polynomial and of its rounding scale
    let mut d = [0.0; 4];
    let mut ds = [0.0; 4];
    for k in 1..=n {
        d[k - 1] = k as f64 * c[k];
        ds[k - 1] = k as f64 * scale[k];
    }
    let crit = real_roots(&d[..n], &ds[..n], 0.0);
    // Fujiwara's bound on the moduli of the roots
    let lead = c[n].abs();
    let mut bound = 0.0f64;
    for (k, ck) in c.iter().enumerate().take(n) {
        let y = ck.abs() / lead * if k == 0 { 0.5 } else { 1.0 };
        let r = match n - k {
            1 => y,
            2 => y.sqrt(),
            3 => y.cbrt(),
            _ => y.sqrt().sqrt(),
        };
        bound = bound.max(r);
    }
    let mut bound = 2.0 * bound;
    for &e in crit.as_slice() {
        bound = bound.max(2.0 * e.abs());
    }
    let bound = bound.max(f64::MIN_POSITIVE);
    let mut knots: Few<f64, 10> = Few::new();
    knots.push(-bound);
    crit.as_slice().iter().for_each(|&e| knots.push(e));
    knots.push(bound);
    let (knots, nk) = (knots.as_slice(), knots.len);
    let mut f_lo = horner(c, knots[0]).0;
    for w in 1..nk {
        let (lo, hi) = (knots[w - 1], knots[w]);
        let f_hi = horner(c, hi).0;
        if f_lo == 0.0 {
            // a zero at a critical point was taken below, when that knot was the upper end
            if w == 1 {
                out.push(lo);
            }
        } else if f_hi != 0.0 && (f_lo < 0.0) != (f_hi < 0.0) {
            // start from the quadratic model at an adjacent critical point (where c' = 0),
            // preferring the one with the smaller |c|, or else from the centroid of the roots
            let from_crit = |e: f64, fe: f64, toward: f64| {
                let curvature = horner(&d[..n], e).1;
                let h = (-2.0 * fe / curvature).sqrt();
                (h.is_finite(), e + h.copysign(toward - e))
            };
            let lo_crit = w > 1;
            let hi_crit = w < nk - 1;
            let guess = match (lo_crit, hi_crit) {
                (true, true) if f_lo.abs() <= f_hi.abs() => from_crit(lo, f_lo, hi),
                (_, true) => from_crit(hi, f_hi, lo),
                (true, false) => from_crit(lo, f_lo, hi),
                (false, false) => (true, -c[n - 1] / (n as f64 * c[n])),
            };
            let start = if guess.0 && guess.1 > lo && guess.1 < hi { guess.1 } else { 0.5 * (lo + hi) };
            out.push(bracketed_root(c, lo, hi, f_lo, start));
        }
        if w < nk - 1 {
            // knots[w] is a critical point
            if f_hi == 0.0 {
                out.push(hi);
            } else {
                push_near_double(&mut out, c, scale, near_double, hi);
            }
        } else if f_hi == 0.0 {
            out.push(hi);
        }
        f_lo = f_hi;
    }
    out
}

fn push_near_double(out: &mut Few<f64, 8>, c: &[f64], scale: &[f64], near_double: f64, e: f64) {
    if near_double > 0.0 && horner(c, e).0.abs() <= near_double * horner(scale, e.abs()).0 {
        out.push(e);
    }
}

/// The root of `c` in `[lo, hi]`, where `c` is monotone and changes sign
/// (`f_lo = c(lo)`): Newton's method from `start`, with a bisection whenever a step would
/// leave the bracket; at most 200 steps. Once a step is below `1e-10` of the
/// iterate the next error is below rounding, and that step is the last.
fn bracketed_root(c: &[f64], mut lo: f64, mut hi: f64, f_lo: f64, start: f64) -> f64 {
    let neg_lo = f_lo < 0.0;
    let mut x = start;
    for _ in 0..200 {
        let (f, d) = horner(c, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == neg_lo {
            lo = x;
        } else {
            hi = x;
        }
        let step = f / d;
        let next = x - step;
        // quadratic convergence: after a step this small the next error is below rounding
        if step.abs() <= 1e-10 * x.abs() {
            return next.clamp(lo, hi);
        }
        if d != 0.0 && next > lo && next < hi {
            x = next;
        } else {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                return x;
            }
            x = mid;
        }
    }
    x
}

/// Real roots of `a v² + b v + c` (any of `a`, `b` may vanish), computed without cancellation.
fn quadratic_roots(a: f64, b: f64, c: f64) -> Few<f64, 2> {
    let m = a.abs().max(b.abs()).max(c.abs());
    if m == 0.0 {
        return Few::new();
    }
    let (a, b, c) = (a / m, b / m, c / m);
    if a.abs() <= 1e-14 * (b.abs() + c.abs()) {
        return if b != 0.0 { Few::from_slice(&[-c / b]) } else { Few::new() };
    }
    let disc = b * b - 4.0 * a * c;
    let tol = 1e-10 * (b * b + (4.0 * a * c).abs());
    if disc < -tol {
        return Few::new();
    }
    let d = disc.max(0.0).sqrt();
    let qv = -0.5 * (b + b.signum() * d);
    if qv == 0.0 {
        return Few::from_slice(&[0.0]);
    }
    Few::from_slice(&[qv / a, c / qv])
}

/// Newton's method on `(P, Q)`, at most 60 steps; `None` if it leaves the finite numbers.
/// Returns the point of smallest relative residual met.
fn newton(p: &Quadratic, q: &Quadratic, mut x: f64, mut y: f64) -> Option<(f64, f64)> {
    let mut best = (x, y, f64::INFINITY);
    let mut stalled = 0;
    for step in 0..=60 {
        // (the values are needed for the step too: `relative_residual` would evaluate twice)
        let (fp, fq) = (p.eval(x, y), q.eval(x, y));
        let rel = (fp.abs() / p.magnitude(x, y).max(f64::MIN_POSITIVE))
            .max(fq.abs() / q.magnitude(x, y).max(f64::MIN_POSITIVE));
        if rel < best.2 {
            best = (x, y, rel);
            stalled = 0;
        } else {
            stalled += 1;
        }
        // at the rounding floor, or no longer improving, or out of steps: stop
        if rel <= 4.0 * f64::EPSILON || (stalled >= 3 && best.2 < 1e-8) || !rel.is_finite() || step == 60 {
            break;
        }
        let (px, py) = p.grad(x, y);
        let (qx, qy) = q.grad(x, y);
        let det = px * qy - py * qx;
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let (dx, dy) = ((fp * qy - py * fq) / det, (px * fq - fp * qx) / det);
        if !dx.is_finite() || !dy.is_finite() {
            break;
        }
        x -= dx;
        y -= dy;
    }
    (best.0.is_finite() && best.1.is_finite()).then_some((best.0, best.1))
}

/// Residuals and conditioning of a point.
pub fn describe(p: &Quadratic, q: &Quadratic, x: f64, y: f64) -> Root {
    let (rp, rq) = (p.relative_residual(x, y), q.relative_residual(x, y));
    let (px, py) = p.grad(x, y);
    let (qx, qy) = q.grad(x, y);
    let norm2 = (px * px + py * py) * (qx * qx + qy * qy);
    let denominator = if norm2.is_normal() { norm2.sqrt() } else { px.hypot(py) * qx.hypot(qy) };
    let crossing = if denominator == 0.0 { 0.0 } else { ((px * qy - py * qx) / denominator).abs().min(1.0) };
    let multiple = crossing < 1e-6 || p.singular_at(x, y, (px, py)) || q.singular_at(x, y, (qx, qy));
    Root { x, y, residual: [rp, rq], crossing, multiple }
}

/// `R ≡ 0` without proportional equations: the conics share a line. Find it,
/// divide it out of both, and intersect the remaining lines.
fn shared_line(p: &Quadratic, q: &Quadratic) -> Solution {
    // points of P on a few fixed probe lines that also satisfy Q lie on the common component
    let mut pts: Vec<(f64, f64)> = Vec::new();
    let probes = [(0.3, 1.0, 0.7), (-1.1, 0.6, 1.0), (0.5, -0.9, 0.45), (1.7, 0.2, -1.0), (-0.4, -1.3, 0.8)];
    for &(x0, dx, dy) in &probes {
        // P(x0 + s dx, s dy) as a quadratic in s
        let (c0, c1, c2) = along(p, x0, 0.0, dx, dy);
        for &s in quadratic_roots(c2, c1, c0).as_slice() {
            let (x, y) = (x0 + s * dx, s * dy);
            if q.eval(x, y).abs() <= 1e-8 * q.magnitude(x, y).max(1e-300) {
                pts.push((x, y));
            }
        }
    }
    // the line through the two points farthest apart
    let mut line = None;
    let mut far = 0.0;
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            let d = (pts[i].0 - pts[j].0).hypot(pts[i].1 - pts[j].1);
            if d > far {
                far = d;
                line = Some((pts[i], pts[j]));
            }
        }
    }
    let Some(((x1, y1), (x2, y2))) = line else {
        return Solution { roots: vec![], verdict: Verdict::Curve };
    };
    let (l1, l2) = (y2 - y1, x1 - x2);
    let n = l1.hypot(l2);
    let l = [-(l1 * x1 + l2 * y1) / n, l1 / n, l2 / n];
    // divide: P = L · (m0 + m1 x + m2 y), least squares on the 6 coefficients
    let cofactor = |e: &Quadratic| -> [f64; 3] {
        // columns: L·1, L·x, L·y expressed in the monomial basis 1, x, x², y, xy, y²
        let a = nalgebra::Matrix6x3::new(
            l[0], 0.0, 0.0, //
            l[1], l[0], 0.0, //
            0.0, l[1], 0.0, //
            l[2], 0.0, l[0], //
            0.0, l[2], l[1], //
            0.0, 0.0, l[2],
        );
        let b = nalgebra::Vector6::from_column_slice(&e.0);
        let sol = (a.transpose() * a).lu().solve(&(a.transpose() * b)).unwrap_or_else(nalgebra::Vector3::zeros);
        [sol[0], sol[1], sol[2]]
    };
    let (m, k) = (cofactor(p), cofactor(q));
    let mut roots = Vec::new();
    let det = m[1] * k[2] - m[2] * k[1];
    if det.abs() > 1e-12 * (m[1].abs() + m[2].abs()) * (k[1].abs() + k[2].abs()) {
        let x = (-m[0] * k[2] + m[2] * k[0]) / det;
        let y = (-m[1] * k[0] + m[0] * k[1]) / det;
        let on_line = (l[0] + l[1] * x + l[2] * y).abs() <= 1e-9 * (l[0].abs() + (l[1] * x).abs() + (l[2] * y).abs());
        if !on_line {
            if let Some((x, y)) = newton(p, q, x, y) {
                let r = describe(p, q, x, y);
                if r.residual[0] <= ACCEPT && r.residual[1] <= ACCEPT {
                    roots.push(r);
                }
            }
        }
    }
    Solution { roots, verdict: Verdict::SharedLine { line: l } }
}

/// `e(x0 + s dx, y0 + s dy) = c0 + c1 s + c2 s²`.
fn along(e: &Quadratic, x0: f64, y0: f64, dx: f64, dy: f64) -> (f64, f64, f64) {
    let c = &e.0;
    let c0 = e.eval(x0, y0);
    let (gx, gy) = e.grad(x0, y0);
    let c1 = gx * dx + gy * dy;
    let c2 = c[2] * dx * dx + c[4] * dx * dy + c[5] * dy * dy;
    (c0, c1, c2)
}
