//! Every real intersection of two real plane conics, with a certificate that none is missing.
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
//! indicator, together with a [`Verdict`] for the degenerate cases (a curve of
//! solutions, a shared line, solutions at infinity) and a [`Certificate`] saying
//! how completeness was established — or that it could not be.
//!
//! # Method
//!
//! 1. **Normalisation.** Each equation is divided by a power of two near its
//!    largest coefficient and the unknowns are rescaled by powers of two chosen
//!    by a least-squares balance of the coefficient magnitudes (exact, so that
//!    multiplying an equation by `10^k` or rescaling an unknown changes nothing
//!    but rounding). Everything below happens in these balanced coordinates,
//!    crossing angles included.
//! 2. **Generic position.** A shear `x = u + t·v, y = v` makes the coefficient of
//!    `v²` non-zero in both equations (`t` from a short list, maximising the
//!    smaller of the two).
//! 3. **Elimination.** With `P = a₁v² + b₁(u)v + c₁(u)` and
//!    `Q = a₂v² + b₂(u)v + c₂(u)`, the Sylvester resultant
//!    `R(u) = (a₁c₂ − a₂c₁)² − (a₁b₂ − a₂b₁)(b₁c₂ − b₂c₁)` has degree ≤ 4;
//!    its degree deficit is the number of intersections at infinity (Bézout).
//!    `R ≡ 0` means a common component. The same computation on the absolute
//!    values of the terms bounds the rounding error of `R` at every `u`.
//! 4. **Root structure.** The knots — the real critical points of `R` (found
//!    recursively from its derivatives) and Fujiwara's bound on its roots —
//!    split the real line into intervals on which `R` is monotone. A knot
//!    where `|R|` exceeds `1e-12` of its rounding scale has a *certain* sign.
//!    Between two certain knots `R` has exactly one root if their signs differ
//!    (a **simple root**, found by Newton's method safeguarded by bisection) and
//!    none otherwise. A run of uncertain knots, with the certain knots on either
//!    side, is a **cluster**: an unknown number of roots, near-double or sharing
//!    an abscissa, whose parity is the sign change across it.
//! 5. **Candidates.** At a simple root `u` the two quadratics in `v` share exactly
//!    one root; eliminating `v²` gives it: `(a₂b₁ − a₁b₂) v = a₁c₂ − a₂c₁`, unless
//!    that equation is ill-conditioned against the size of its terms — then every
//!    real root of `P(u, ·)` and of `Q(u, ·)` is a candidate. Clusters, and
//!    critical points where `|R|` is below `1e-10` of its scale, always get every
//!    such root as candidate.
//! 6. **Polishing.** Newton's method on the 2×2 system (at most 60 steps), then
//!    acceptance only if both residuals are below `1e-13` of the sum of the
//!    absolute values of the terms: roots polish to ~1e-16, and a near miss of the
//!    curves (a point where they pass close without meeting) keeps its gap. Where
//!    the curves are nearly tangent there, the point is refined to a **double root**
//!    if there is one — a tangency, or a singular point of one conic on the other:
//!    Gauss–Newton on `P = Q = D = 0`, `D = PₓQᵧ − PᵧQₓ`, a regular system at a
//!    double root, which locates it to full accuracy (Newton on `P = Q = 0` alone
//!    stalls at the square root of the rounding error). A coordinate that is zero
//!    within rounding is reported as exactly zero.
//! 7. **Certificate.** Each accepted point is assigned, by its abscissa
//!    `u = x − t·y`, to the simple root or cluster it lies in (a point where `R`
//!    certainly has no root is dropped). A simple root's interval holds exactly one
//!    intersection, so the points there are one root (never multiple); in a
//!    cluster, points within `1e-7` of their size are one root, and each is
//!    refined to a double root where it is one (then it counts twice). The result is
//!    certified when every simple root has its point and every cluster's count has
//!    the cluster's parity — a cluster without points must moreover be free of real
//!    points of `P` or of `Q` (the discriminant of that quadratic in `v` negative
//!    across it). Otherwise the solver looks again, each time with every root found
//!    so far: every root of both quadratics at every root and critical point of `R`
//!    ([`Certificate::Exhaustive`]); the elimination of the other unknown with its
//!    own shear ([`Certificate::SecondElimination`]); the first elimination's
//!    resultant recomputed in double-double arithmetic (exact shear, coefficients to
//!    ~1e-30 of their scale, signs certain down to `1e-26`:
//!    [`Certificate::ExtendedPrecision`]). A case still not certified is reported
//!    as [`Certificate::Uncertified`], with every root found.
//!
//! A coefficient of `R` below `1e-13` of its rounding scale is taken as zero (an
//! intersection at infinity); the rounding scale keeps its magnitude, so large
//! roots that it could move are never certain.
//!
//! The conditioning indicator of a root is the sine of the angle between the
//! gradients of `P` and `Q` in the balanced coordinates (1: transversal
//! crossing; 0: tangency); a root is flagged multiple where it is a double root
//! in a cluster of `R` (a tangency, or a singular point of either conic — a line
//! pair's crossing, a point conic).
//!
//! Tested by constructed cases with known root sets (`tests/constructed.rs`),
//! property tests over conics built through random points across six orders of
//! magnitude (20 000 cases each: recall, scale invariance, agreement with a
//! brute-force multistart Newton), cases whose roots and coefficients are exact
//! doubles in six classes — shared coordinates, magnitudes spread over seven
//! orders, coefficients over ten, tangential double roots, the zero-bias
//! structure (`tests/recall.rs`, 20 000 each) — and the cases these once found
//! (`tests/regression.rs`).
//!
//! Every loop is bounded; no input of finite numbers panics; NaN or infinite
//! input is an error.

#![warn(missing_docs)]

use std::ops::{Add, Mul, Sub};

use twofloat::TwoFloat;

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

    /// Exchange the unknowns: `P(y, x)`.
    fn swapped(&self) -> Quadratic {
        let c = &self.0;
        Quadratic([c[0], c[3], c[5], c[1], c[4], c[2]])
    }

    /// Substitute `x = u + t v, y = v`.
    fn sheared(&self, t: f64) -> Quadratic {
        let c = &self.0;
        Quadratic([c[0], c[1], c[2], c[3] + c[1] * t, c[4] + 2.0 * c[2] * t, c[5] + c[4] * t + c[2] * t * t])
    }
}

/// One isolated real solution.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Root {
    /// First unknown.
    pub x: f64,
    /// Second unknown.
    pub y: f64,
    /// `|P|` and `|Q|` at the root, each relative to the sum of the absolute values of its terms.
    pub residual: [f64; 2],
    /// Sine of the angle between the gradients of `P` and `Q` in the solver's balanced
    /// coordinates (1 transversal, 0 tangential); unchanged by rescaling an unknown or an equation.
    pub crossing: f64,
    /// Whether the root is multiple: it lies where the resultant has a cluster of
    /// roots and the curves meet at a crossing below `1e-4`, or it is a singular point
    /// of either conic (both of its partial derivatives vanish there).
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

/// How the completeness of the reported roots was established.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Certificate {
    /// The candidates of the first elimination account for every real root of
    /// its resultant (the common case), or the case is degenerate and solved in
    /// closed form (a curve, no solution, two lines).
    Direct,
    /// Every real root of both quadratics in `v`, at every root and critical point of
    /// the resultant, was needed.
    Exhaustive,
    /// The elimination of the other unknown (with its own shear) was needed.
    SecondElimination,
    /// The first elimination's resultant recomputed in double-double arithmetic was
    /// needed (its signs certain down to `1e-26` of their scale instead of `1e-12`).
    ExtendedPrecision,
    /// Not certified: the roots found do not account for the real roots of
    /// either resultant. The roots listed are every one found (each verified);
    /// one may be missing, typically where two curves almost touch within rounding.
    Uncertified,
}

/// Roots and verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Isolated real roots, sorted by `x` then `y`; a coordinate that is zero
    /// within rounding is exactly zero.
    pub roots: Vec<Root>,
    /// Degenerate structure, if any.
    pub verdict: Verdict,
    /// How completeness was established.
    pub certificate: Certificate,
}

impl Solution {
    /// Whether the roots are certified complete (every certificate but [`Certificate::Uncertified`]).
    pub fn certified(&self) -> bool {
        self.certificate != Certificate::Uncertified
    }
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

/// Relative residual below which a polished point is accepted as a root: a few
/// hundred times the rounding error of evaluating a quadratic. Roots, simple or
/// double, polish to about `1e-16`; a point where the curves only pass close to
/// each other keeps its gap as residual and is not taken for a root.
pub const ACCEPT: f64 = 1e-13;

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
    // back to the caller's units: the scaling is by powers of two, so the relative
    // residuals are those of the caller's equations, and the crossing is the balanced one
    for r in &mut sol.roots {
        r.x *= sx;
        r.y *= sy;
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
/// tiny (the problem scaled that way) keeps its value. In the balanced coordinates
/// the solver works in, only a coordinate below `1e-6` of the larger of 1 and the
/// other one is tried (the others cannot pass).
fn snap_zeros(p: &Quadratic, q: &Quadratic, mut r: Root) -> Root {
    for axis in [0, 1] {
        let (x, y) = if axis == 0 { (0.0, r.y) } else { (r.x, 0.0) };
        let (this, other) = if axis == 0 { (r.x, r.y) } else { (r.y, r.x) };
        if this == 0.0 || this.abs() > 1e-6 * other.abs().max(1.0) {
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
    let closed = |roots: Vec<Root>, verdict: Verdict| Solution { roots, verdict, certificate: Certificate::Direct };
    if p.is_zero() || q.is_zero() {
        return if (p.is_zero() && q.is_zero()) || dp.max(dq) > 0 {
            closed(vec![], Verdict::Curve)
        } else {
            closed(vec![], Verdict::Inconsistent)
        };
    }
    if dp == 0 || dq == 0 {
        // a non-zero constant equation: no solution
        return closed(vec![], Verdict::Inconsistent);
    }
    if proportional(p, q) {
        return closed(vec![], Verdict::Curve);
    }
    if dp == 1 && dq == 1 {
        return lines(p, q);
    }
    // 2.–4. the first elimination; R ≡ 0 is a common component that is not the whole
    // conic (not proportional): a line
    let Some(first) = Elimination::new(p, q, false) else {
        return shared_line(p, q);
    };
    let verdict = Verdict::Isolated { at_infinity: (dp * dq).saturating_sub(first.degree) };
    let mut found = Found::default();
    // 5.–6. one candidate per simple root, every candidate at the doubtful abscissae
    for b in first.iso.simple.as_slice() {
        match first.eliminant(b.u) {
            Some(v) => found.polish(p, q, first.point(b.u, v)),
            None => first.every_candidate(b.u, |c| found.polish(p, q, c)),
        }
    }
    for &u in first.iso.doubtful.as_slice() {
        first.every_candidate(u, |c| found.polish(p, q, c));
    }
    // 7. certify; look again where the candidates do not account for the resultant
    let (roots, certified) = first.assemble(p, q, &found);
    if certified {
        return Solution { roots, verdict, certificate: Certificate::Direct };
    }
    look_again(p, q, &first, found, verdict, dp * dq)
}

/// The fallbacks of the certificate (module documentation, step 7), each with every
/// root found so far; kept out of line, so that the common path stays compact.
#[cold]
#[inline(never)]
fn look_again(
    p: &Quadratic,
    q: &Quadratic,
    first: &Elimination,
    mut found: Found,
    verdict: Verdict,
    bezout: usize,
) -> Solution {
    first.exhaust(|c| found.polish(p, q, c));
    let (roots, certified) = first.assemble(p, q, &found);
    if certified {
        return Solution { roots, verdict, certificate: Certificate::Exhaustive };
    }
    let Some(second) = Elimination::new(p, q, true) else {
        return Solution { roots, verdict, certificate: Certificate::Uncertified };
    };
    second.exhaust(|c| found.polish(p, q, c));
    for e in [&second, first] {
        let (roots, certified) = e.assemble(p, q, &found);
        if certified {
            return Solution { roots, verdict, certificate: Certificate::SecondElimination };
        }
    }
    // the first elimination in double-double arithmetic: far fewer clusters
    let extended = first.extended();
    if let Some(e) = &extended {
        e.exhaust(|c| found.polish(p, q, c));
        let (roots, certified) = e.assemble(p, q, &found);
        if certified {
            let verdict = Verdict::Isolated { at_infinity: bezout.saturating_sub(e.degree) };
            return Solution { roots, verdict, certificate: Certificate::ExtendedPrecision };
        }
    }
    // not certified: every root an elimination accepts
    let mut roots = Vec::new();
    for e in [Some(first), Some(&second), extended.as_ref()].into_iter().flatten() {
        for r in e.assemble(p, q, &found).0 {
            if !roots.iter().any(|s| same(s, &r)) {
                roots.push(r);
            }
        }
    }
    Solution { roots, verdict, certificate: Certificate::Uncertified }
}

/// `|R|` below this fraction of its rounding scale: the sign of `R` is unknown.
const ROUNDING: f64 = 1e-12;
/// The same in double-double arithmetic (rounding below about `1e-30` of the scale).
const EXTENDED_ROUNDING: f64 = 1e-26;
/// `|R|` below this fraction of its rounding scale at a critical point: a near-double
/// root, whose abscissa gets every candidate.
const NEAR_DOUBLE: f64 = 1e-10;
/// Crossing below which a point is nearly tangential: tried as a double root
/// ([`tangency`]), and, near a refined double root, taken as a copy of it (Newton's
/// method leaves such copies about the square root of the rounding error away, where
/// the crossing is still of that order).
const TANGENTIAL: f64 = 1e-4;

/// The accepted points of every candidate polished so far (duplicates merged).
#[derive(Default)]
struct Found {
    points: Few<Root, 8>,
    /// A distinct point did not fit: the set is not known complete.
    overflow: bool,
}

impl Found {
    /// Polish a candidate and keep it if it is a root (the better of two copies).
    fn polish(&mut self, p: &Quadratic, q: &Quadratic, (x0, y0): (f64, f64)) {
        let Some((x, y, residual)) = newton(p, q, x0, y0) else {
            return;
        };
        let mut r = conditioning(p, q, x, y, residual);
        if r.residual[0] > ACCEPT || r.residual[1] > ACCEPT {
            return;
        }
        // copies of a double root, left by Newton's method wherever it stalled, are
        // refined to the one double root (and only those are then multiple)
        r = match r.multiple.then(|| tangency(p, q, &r)).flatten() {
            Some(t) => Root { multiple: true, ..t },
            None => Root { multiple: false, ..r },
        };
        let r = snap_zeros(p, q, r);
        // copies of one root (within `same`; those of an ill-conditioned root differ far
        // beyond rounding) are one point, the better kept
        let worst = |s: &Root| s.residual[0].max(s.residual[1]);
        let n = self.points.len;
        let points = &mut self.points.items[..n];
        if let Some(s) = points.iter_mut().find(|s| !s.multiple && !r.multiple && same(s, &r)) {
            if worst(&r) < worst(s) {
                *s = r;
            }
            return;
        }
        // a double root refined stands for the copies Newton's method left around it
        if points.iter().any(|s| s.multiple && (same(s, &r) || copy_of_double(s, &r))) {
            return;
        }
        if r.multiple {
            let mut kept = 0;
            for i in 0..n {
                let s = &self.points.items[i];
                if !(same(s, &r) || copy_of_double(&r, s)) {
                    self.points.items[kept] = self.points.items[i];
                    kept += 1;
                }
            }
            self.points.len = kept;
        }
        if self.points.len < self.points.items.len() {
            self.points.push(r);
        } else {
            self.overflow = true;
        }
    }
}

/// A simple root `u` of the resultant, alone in `[lo, hi]`.
#[derive(Debug, Clone, Copy, Default)]
struct Bracket {
    lo: f64,
    hi: f64,
    u: f64,
}

/// An interval `[lo, hi]` around critical points where `|R|` is within rounding of
/// zero: it holds an unknown number of roots, odd or even as `R` changes sign across it.
#[derive(Debug, Clone, Copy, Default)]
struct Cluster {
    lo: f64,
    hi: f64,
    odd: bool,
}

/// The real-root structure of a resultant (see the module documentation, step 4).
#[derive(Debug, Clone, Copy, Default)]
struct Isolation {
    /// Roots between two knots of certain sign.
    simple: Few<Bracket, 4>,
    /// Regions of uncertain sign.
    clusters: Few<Cluster, 4>,
    /// Abscissae that get every candidate: roots and knots in clusters, near-double
    /// critical points.
    doubtful: Few<f64, 10>,
    /// Every real critical point (the exhaustive pass).
    critical: Few<f64, 8>,
    /// The outermost knots' signs are not certain (the resultant is rounding noise
    /// everywhere): nothing is certain.
    unsure: bool,
}

/// Real-root structure of the polynomial `c` (ascending coefficients, degree
/// 1..=4, leading one non-zero), whose accurate value at `u` is `eval(u).0`
/// with an error below `threshold·eval(u).1` (the rounding scale); `scale` is that
/// scale's polynomial in `|u|` (for the derivatives).
fn isolate(c: &[f64], scale: &[f64], eval: impl Fn(f64) -> (f64, f64), threshold: f64) -> Isolation {
    let n = c.len() - 1;
    let mut iso = Isolation::default();
    // knots: critical points (near-double ones of the derivatives included, so that
    // no pair of close critical points is lost) and the bound on the roots
    let mut d = [0.0; 4];
    let mut ds = [0.0; 4];
    for k in 1..=n {
        d[k - 1] = k as f64 * c[k];
        ds[k - 1] = k as f64 * scale[k];
    }
    let crit = if n >= 2 { real_roots(&d[..n], &ds[..n], NEAR_DOUBLE) } else { Few::new() };
    // the outer knots, beyond every root, moved out (a little) until the leading
    // term dominates the rounding there
    let bound = root_bound(c, crit.as_slice());
    let outer = |sign: f64| {
        let mut b = sign * bound;
        for _ in 0..8 {
            let (f, s) = eval(b);
            if f.abs() > threshold * s {
                break;
            }
            b *= 2.0;
        }
        b
    };
    let mut knots: Few<f64, 10> = Few::new();
    knots.push(outer(-1.0));
    crit.as_slice().iter().for_each(|&e| {
        knots.push(e);
        iso.critical.push(e);
    });
    knots.push(outer(1.0));
    let nk = knots.len;
    let k = &knots.items;
    let mut f = [0.0; 10];
    let mut certain = [false; 10];
    let mut near = [false; 10];
    for i in 0..nk {
        let (fi, s) = eval(k[i]);
        f[i] = fi;
        certain[i] = f[i].abs() > threshold * s;
        near[i] = f[i].abs() <= NEAR_DOUBLE * s;
    }
    iso.unsure = !certain[0] || !certain[nk - 1];
    let sign_change = |a: f64, b: f64| a != 0.0 && b != 0.0 && (a < 0.0) != (b < 0.0);
    let root_in = |w: usize| root_between(c, &d[..n], &k[..nk], w, (f[w - 1], f[w]));
    let mut w = 1;
    while w < nk {
        if w < nk - 1 && !certain[w] {
            // a run of uncertain knots w..end, between the certain knots w - 1 and end
            let start = w - 1;
            let mut end = w;
            while end < nk - 1 && !certain[end] {
                end += 1;
            }
            for i in start + 1..=end {
                if sign_change(f[i - 1], f[i]) {
                    iso.doubtful.push(root_in(i));
                }
                if i < end {
                    iso.doubtful.push(k[i]);
                }
            }
            iso.clusters.push(Cluster { lo: k[start], hi: k[end], odd: sign_change(f[start], f[end]) });
            w = end + 1;
        } else {
            if sign_change(f[w - 1], f[w]) {
                iso.simple.push(Bracket { lo: k[w - 1], hi: k[w], u: root_in(w) });
            }
            if w < nk - 1 && near[w] {
                iso.doubtful.push(k[w]);
            }
            w += 1;
        }
    }
    iso
}

/// The root of `c` between the knots `knots[w − 1]` and `knots[w]`, where `c` is
/// monotone and changes sign (`f_lo`, `f_hi` its values there; `d` its derivative):
/// safeguarded Newton from the quadratic model at an adjacent critical point (the
/// one with the smaller `|c|`), or from the centroid of the roots if neither end is one.
fn root_between(c: &[f64], d: &[f64], knots: &[f64], w: usize, (f_lo, f_hi): (f64, f64)) -> f64 {
    let n = c.len() - 1;
    let (lo, hi) = (knots[w - 1], knots[w]);
    let from_crit = |e: f64, fe: f64, toward: f64| {
        let curvature = horner(d, e).1;
        let h = (-2.0 * fe / curvature).sqrt();
        (h.is_finite(), e + h.copysign(toward - e))
    };
    let lo_crit = w > 1;
    let hi_crit = w < knots.len() - 1;
    let guess = match (lo_crit, hi_crit) {
        (true, true) if f_lo.abs() <= f_hi.abs() => from_crit(lo, f_lo, hi),
        (_, true) => from_crit(hi, f_hi, lo),
        (true, false) => from_crit(lo, f_lo, hi),
        (false, false) => (true, -c[n - 1] / (n as f64 * c[n])),
    };
    let start = if guess.0 && guess.1 > lo && guess.1 < hi { guess.1 } else { 0.5 * (lo + hi) };
    bracketed_root(c, lo, hi, f_lo, start)
}

/// Twice Fujiwara's bound on the moduli of the roots of `c`, and at least twice
/// the largest critical point (and `1e-60`): a knot beyond every root.
fn root_bound(c: &[f64], crit: &[f64]) -> f64 {
    let n = c.len() - 1;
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
    for &e in crit {
        bound = bound.max(2.0 * e.abs());
    }
    // (only a polynomial whose lower coefficients vanish has a tiny bound: keep the
    // outer knots where its values are normal numbers)
    bound.max(1e-60)
}

/// Where an accepted point lies in the root structure of an elimination.
enum Region {
    Simple(usize),
    Cluster(usize),
    /// Where the resultant certainly has no root.
    None,
}

/// The conics in sheared coordinates `x = u + t·v, y = v` (the unknowns swapped
/// first for the second elimination), their resultant in `v` and its root structure.
struct Elimination {
    swap: bool,
    t: f64,
    /// The conics before the shear (swapped if `swap`).
    base: (Quadratic, Quadratic),
    ps: Quadratic,
    qs: Quadratic,
    /// Magnitude scale of the resultant's coefficients.
    scale: Poly,
    degree: usize,
    iso: Isolation,
}

impl Elimination {
    /// `None` if the resultant vanishes identically (a common component).
    fn new(p: &Quadratic, q: &Quadratic, swap: bool) -> Option<Elimination> {
        let (p, q) = if swap { (p.swapped(), q.swapped()) } else { (*p, *q) };
        let t = shear(&p, &q);
        let (ps, qs) = (p.sheared(t), q.sheared(t));
        let (res, scale) = resultant(&ps, &qs);
        // a coefficient is zero when it is below the rounding noise of its own computation
        let degree = (0..5).rev().find(|&k| res[k].abs() > 1e-13 * scale[k])?;
        // (the rounding scale keeps the magnitude of a coefficient taken as zero: at
        // large |u| that term is as uncertain as the rounding)
        let r = &res[..=degree];
        let iso = if degree == 0 {
            Isolation::default()
        } else {
            isolate(r, &scale, |u| horner_with_scale(r, &scale, u), ROUNDING)
        };
        Some(Elimination { swap, t, base: (p, q), ps, qs, scale, degree, iso })
    }

    /// The same elimination with the resultant computed in double-double arithmetic
    /// (exact shear, each coefficient to about `1e-30` of its scale), whose signs
    /// are certain down to `EXTENDED_ROUNDING` of the scale; `None` if it vanishes
    /// identically at that accuracy.
    fn extended(&self) -> Option<Elimination> {
        let exact = resultant_extended(&self.base.0, &self.base.1, self.t);
        let degree = (0..5).rev().find(|&k| exact[k].hi().abs() > EXTENDED_ROUNDING * self.scale[k])?;
        let rounded: Poly = std::array::from_fn(|k| exact[k].hi() + exact[k].lo());
        let r = &rounded[..=degree];
        let iso = if degree == 0 {
            Isolation::default()
        } else {
            let scale = |u: f64| horner(&self.scale, u.abs()).0;
            isolate(r, &self.scale, |u| (horner_extended(&exact[..=degree], u), scale(u)), EXTENDED_ROUNDING)
        };
        Some(Elimination { degree, iso, ..*self })
    }

    fn u_of(&self, x: f64, y: f64) -> f64 {
        let (a, b) = if self.swap { (y, x) } else { (x, y) };
        a - self.t * b
    }

    fn point(&self, u: f64, v: f64) -> (f64, f64) {
        let a = u + self.t * v;
        if self.swap {
            (v, a)
        } else {
            (a, v)
        }
    }

    /// `(a, b, c)` of `a v² + b v + c` for each sheared equation at `u`, and the
    /// rounding scale `|e3| + |e4 u|` of each `b`.
    fn in_v(&self, u: f64) -> [(f64, f64, f64, f64); 2] {
        [&self.ps, &self.qs].map(|e| {
            let c = &e.0;
            (c[5], c[3] + c[4] * u, c[0] + c[1] * u + c[2] * u * u, c[3].abs() + (c[4] * u).abs())
        })
    }

    /// The shared root `v` at a simple root `u`, from `(a₂b₁ − a₁b₂) v = a₁c₂ − a₂c₁`,
    /// if that equation is well conditioned: its left side well above the rounding
    /// of its terms (not of their computed values — at two roots sharing `u` the
    /// `b`s cancel to rounding noise and so does the equation).
    fn eliminant(&self, u: f64) -> Option<f64> {
        let [(a1, b1, c1, s1), (a2, b2, c2, s2)] = self.in_v(u);
        let den = a2 * b1 - a1 * b2;
        (den.abs() > 1e-6 * (a2.abs() * s1 + a1.abs() * s2)).then(|| (a1 * c2 - a2 * c1) / den)
    }

    /// Every real root `v` of both quadratics at `u`, as points.
    fn every_candidate(&self, u: f64, mut each: impl FnMut((f64, f64))) {
        for (a, b, c, _) in self.in_v(u) {
            for &v in quadratic_roots(a, b, c).as_slice() {
                each(self.point(u, v));
            }
        }
    }

    /// Every candidate at every root and critical point of the resultant.
    fn exhaust(&self, mut each: impl FnMut((f64, f64))) {
        let iso = &self.iso;
        let us = iso.simple.as_slice().iter().map(|b| b.u).chain(iso.doubtful.as_slice().iter().copied());
        for u in us.chain(iso.critical.as_slice().iter().copied()) {
            self.every_candidate(u, &mut each);
        }
    }

    fn region(&self, x: f64, y: f64) -> Region {
        let u = self.u_of(x, y);
        let within = |lo: f64, hi: f64| lo <= u && u <= hi;
        if let Some(i) = self.iso.simple.as_slice().iter().position(|b| within(b.lo, b.hi)) {
            Region::Simple(i)
        } else if let Some(j) = self.iso.clusters.as_slice().iter().position(|c| within(c.lo, c.hi)) {
            Region::Cluster(j)
        } else {
            Region::None
        }
    }

    /// Whether `P` or `Q` has no real point with `u` in `[lo, hi]`: the discriminant
    /// of its quadratic in `v` is negative, beyond rounding, across the interval.
    fn no_real_points(&self, lo: f64, hi: f64) -> bool {
        [&self.ps, &self.qs].iter().any(|e| {
            let c = &e.0;
            if c[5] == 0.0 {
                return false;
            }
            // D(u) = (c3 + c4 u)² − 4 c5 (c0 + c1 u + c2 u²), and its rounding scale
            let at = |u: f64| {
                let b = c[3] + c[4] * u;
                let s = c[3].abs() + (c[4] * u).abs();
                let r = c[0] + c[1] * u + c[2] * u * u;
                let rs = c[0].abs() + (c[1] * u).abs() + (c[2] * u * u).abs();
                b * b - 4.0 * c[5] * r + ROUNDING * (s * s + 4.0 * c[5].abs() * rs)
            };
            let (d1, d2) = (2.0 * c[3] * c[4] - 4.0 * c[5] * c[1], c[4] * c[4] - 4.0 * c[5] * c[2]);
            let vertex = -d1 / (2.0 * d2);
            let inner = d2 < 0.0 && vertex > lo && vertex < hi;
            at(lo) < 0.0 && at(hi) < 0.0 && (!inner || at(vertex) < 0.0)
        })
    }

    /// The roots among the accepted points, by region (see the module documentation,
    /// step 7), and whether they account for every real root of the resultant.
    fn assemble(&self, p: &Quadratic, q: &Quadratic, found: &Found) -> (Vec<Root>, bool) {
        const NONE: usize = usize::MAX;
        let iso = &self.iso;
        let points = found.points.as_slice();
        let worst = |r: &Root| r.residual[0].max(r.residual[1]);
        // the best point of each simple root (one intersection each: the others are
        // copies), and the cluster of each point
        let mut simple = [NONE; 4];
        let mut cluster_of = [NONE; 8];
        for (i, r) in points.iter().enumerate() {
            match self.region(r.x, r.y) {
                Region::Simple(b) => {
                    if simple[b] == NONE || worst(r) < worst(&points[simple[b]]) {
                        simple[b] = i;
                    }
                }
                Region::Cluster(j) => cluster_of[i] = j,
                Region::None => {}
            }
        }
        let mut certified = !iso.unsure && !found.overflow;
        let mut roots = Vec::with_capacity(4);
        for &i in &simple[..iso.simple.len] {
            match i {
                NONE => certified = false,
                i => roots.push(Root { multiple: false, ..points[i] }),
            }
        }
        for (j, c) in iso.clusters.as_slice().iter().enumerate() {
            let first = roots.len();
            // a near-tangential point is refined to a double root where there is one
            // (then it counts twice); else it is a simple root sharing its abscissa —
            // or a copy of a double root on a sliver of near osculation
            let refined = |r: &Root| match (!r.multiple).then(|| tangency(p, q, r)).flatten() {
                Some(t) => Root { multiple: true, ..t },
                None => *r,
            };
            let mut here: Few<Root, 8> = Few::new();
            points.iter().enumerate().filter(|&(i, _)| cluster_of[i] == j).for_each(|(_, r)| here.push(refined(r)));
            // double roots first, so that they absorb their copies
            here.items[..here.len].sort_by_key(|r| !r.multiple);
            for r in here.as_slice() {
                match roots[first..].iter_mut().find(|s| same(s, r) || copy_of_double(s, r)) {
                    // a double root refined is exact to rounding: keep the first copy
                    Some(s) if !s.multiple && (r.multiple || worst(r) < worst(s)) => *s = *r,
                    Some(_) => {}
                    None => roots.push(*r),
                }
            }
            let count: usize = roots[first..].iter().map(|r| if r.multiple { 2 } else { 1 }).sum();
            if (count % 2 == 1) != c.odd || (count == 0 && !self.no_real_points(c.lo, c.hi)) {
                certified = false;
            }
        }
        (roots, certified)
    }
}

/// The shear `t` from a short list that maximises the smaller relative `v²`
/// coefficient of the two sheared equations (0 unless another is clearly better).
fn shear(p: &Quadratic, q: &Quadratic) -> f64 {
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
    best.1
}

/// Two lines.
fn lines(p: &Quadratic, q: &Quadratic) -> Solution {
    let (a, b, c) = (p.0[1], p.0[3], p.0[0]);
    let (d, e, f) = (q.0[1], q.0[3], q.0[0]);
    let det = a * e - b * d;
    if det.abs() <= 1e-14 * (a.abs() + b.abs()) * (d.abs() + e.abs()) {
        // parallel and distinct (proportional lines were handled before): they meet at infinity
        return Solution {
            roots: vec![],
            verdict: Verdict::Isolated { at_infinity: 1 },
            certificate: Certificate::Direct,
        };
    }
    let x = (-c * e + b * f) / det;
    let y = (-a * f + c * d) / det;
    let (x, y, _) = newton(p, q, x, y).unwrap_or((x, y, [0.0; 2]));
    let root = Root { multiple: false, ..describe(p, q, x, y) };
    Solution { roots: vec![root], verdict: Verdict::Isolated { at_infinity: 0 }, certificate: Certificate::Direct }
}

/// Whether `r` is a copy of the double root `s` that Newton's method left on the
/// sliver where nearly osculating curves stay within rounding of each other: nearly
/// tangent there (crossing below `1e-4`) and within `1e-3` of its size.
fn copy_of_double(s: &Root, r: &Root) -> bool {
    let size = s.x.abs().max(s.y.abs()).max(f64::MIN_POSITIVE);
    s.multiple && r.crossing < TANGENTIAL && (r.x - s.x).abs().max((r.y - s.y).abs()) <= 1e-3 * size
}

/// Whether two accepted points (balanced coordinates) are the same root: within
/// `1e-7` of their size, or `1e-6` where one is a double root (the copies Newton's
/// method leaves around a double root lie up to ~1e-8 away; the root itself is refined).
fn same(a: &Root, b: &Root) -> bool {
    let size = 1.0 + a.x.abs().max(b.x.abs()) + a.y.abs().max(b.y.abs());
    let tol = if a.multiple || b.multiple { 1e-6 * size } else { 1e-7 * size };
    (a.x - b.x).abs() <= tol && (a.y - b.y).abs() <= tol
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
#[derive(Clone, Copy, Debug)]
struct Few<T: Copy + Default, const N: usize> {
    items: [T; N],
    len: usize,
}

impl<T: Copy + Default, const N: usize> Default for Few<T, N> {
    fn default() -> Self {
        Self::new()
    }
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

/// The arithmetic the resultant is computed in: `f64`, or double-double for the
/// extended-precision pass.
trait Ring: Copy + Default + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {}
impl<T: Copy + Default + Add<Output = T> + Sub<Output = T> + Mul<Output = T>> Ring for T {}

fn pmul<T: Ring>(a: &[T; 5], b: &[T; 5]) -> [T; 5] {
    let mut out = [T::default(); 5];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate().take(5 - i) {
            out[i + j] = out[i + j] + x * y;
        }
    }
    out
}

/// The Sylvester resultant in `v` of `P = a₁v² + b₁(u)v + c₁(u)` and
/// `Q = a₂v² + b₂(u)v + c₂(u)` (coefficients in the order of [`Quadratic`]):
/// `(a₁c₂ − a₂c₁)² − (a₁b₂ − a₂b₁)(b₁c₂ − b₂c₁)`, with `minus` for each `−`
/// (`+` on absolute values gives the magnitude of its terms).
fn sylvester<T: Ring>(p: &[T; 6], q: &[T; 6], minus: impl Fn(T, T) -> T + Copy) -> [T; 5] {
    let poly = |c: &[T]| -> [T; 5] { std::array::from_fn(|k| c.get(k).copied().unwrap_or_default()) };
    let comb = |a: [T; 5], b: [T; 5]| -> [T; 5] { std::array::from_fn(|k| minus(a[k], b[k])) };
    let (a1, b1, c1) = (poly(&[p[5]]), poly(&[p[3], p[4]]), poly(&[p[0], p[1], p[2]]));
    let (a2, b2, c2) = (poly(&[q[5]]), poly(&[q[3], q[4]]), poly(&[q[0], q[1], q[2]]));
    let x = comb(pmul(&a1, &c2), pmul(&a2, &c1));
    let y = comb(pmul(&a1, &b2), pmul(&a2, &b1));
    let z = comb(pmul(&b1, &c2), pmul(&b2, &c1));
    comb(pmul(&x, &x), pmul(&y, &z))
}

/// Resultant in `v` (coefficients of `u⁰..u⁴`) and the magnitude scale of each
/// coefficient (the same computation on absolute values).
fn resultant(p: &Quadratic, q: &Quadratic) -> (Poly, Poly) {
    let r = sylvester(&p.0, &q.0, |a, b| a - b);
    let ra = sylvester(&p.0.map(f64::abs), &q.0.map(f64::abs), |a, b| a + b);
    (r, ra)
}

/// The resultant of `p` and `q` sheared by `t`, in double-double arithmetic: the
/// shear is exact there and each coefficient is accurate to about `1e-30` of its
/// magnitude scale.
fn resultant_extended(p: &Quadratic, q: &Quadratic, t: f64) -> [TwoFloat; 5] {
    let shear = |e: &Quadratic| -> [TwoFloat; 6] {
        let c = &e.0;
        let dd = TwoFloat::from;
        [
            dd(c[0]),
            dd(c[1]),
            dd(c[2]),
            TwoFloat::new_mul(c[1], t) + c[3],
            TwoFloat::new_mul(2.0 * c[2], t) + c[4],
            TwoFloat::new_mul(c[2], t) * t + TwoFloat::new_mul(c[4], t) + c[5],
        ]
    };
    sylvester(&shear(p), &shear(q), |a, b| a - b)
}

/// `c(x)` in double-double by Horner's scheme, rounded (its sign is right).
fn horner_extended(c: &[TwoFloat], x: f64) -> f64 {
    let mut f = TwoFloat::from(0.0);
    for &ck in c.iter().rev() {
        f = f * x + ck;
    }
    f.hi() + f.lo()
}

/// `c(x)` and `s(|x|)` by Horner's scheme in one loop (ascending coefficients;
/// `s` may be longer than `c`): a value and its rounding scale, whose two
/// dependency chains then overlap.
#[inline]
fn horner_with_scale(c: &[f64], s: &[f64], x: f64) -> (f64, f64) {
    let ax = x.abs();
    let (mut f, mut m) = (0.0, 0.0);
    for k in (0..s.len()).rev() {
        f = f * x + c.get(k).copied().unwrap_or(0.0);
        m = m * ax + s[k];
    }
    (f, m)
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
/// coefficient non-zero, degree ≤ 4), sorted, plus its near-double roots (for the
/// critical points of the resultant, and recursively of its derivatives).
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
    // near-double roots of the derivative are knots too: a pair of close critical
    // points that rounding turned complex would otherwise break the monotonicity
    let crit = real_roots(&d[..n], &ds[..n], near_double);
    let bound = root_bound(c, crit.as_slice());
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
            out.push(root_between(c, &d[..n], knots, w, (f_lo, f_hi)));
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
    if near_double > 0.0 {
        let (f, s) = horner_with_scale(c, scale, e);
        if f.abs() <= near_double * s {
            out.push(e);
        }
    }
}

/// The root of `c` in `[lo, hi]`, where `c` is monotone and changes sign
/// (`f_lo = c(lo)`): Newton's method from `start`, with a bisection whenever a step would
/// leave the bracket; at most 200 steps. Once a step is below `1e-10` of the
/// iterate the next error is below rounding, and that step is the last. (Critical
/// points need this accuracy too: at a tangency the critical point is the
/// resultant's double root, and where it lies decides what is certain around it.)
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
/// Returns the point of smallest relative residual met, with its two relative residuals.
fn newton(p: &Quadratic, q: &Quadratic, mut x: f64, mut y: f64) -> Option<(f64, f64, [f64; 2])> {
    let mut best = (x, y, f64::INFINITY, [f64::INFINITY; 2]);
    let mut stalled = 0;
    for step in 0..=60 {
        // (the values are needed for the step too: `relative_residual` would evaluate twice)
        let (fp, fq) = (p.eval(x, y), q.eval(x, y));
        let residual =
            [fp.abs() / p.magnitude(x, y).max(f64::MIN_POSITIVE), fq.abs() / q.magnitude(x, y).max(f64::MIN_POSITIVE)];
        let rel = residual[0].max(residual[1]);
        if rel < best.2 {
            best = (x, y, rel, residual);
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
    (best.0.is_finite() && best.1.is_finite()).then_some((best.0, best.1, best.3))
}

/// A double root near the root `r` — a tangency, or a singular point of one conic on
/// the other: Gauss–Newton on `P`, `Q` and `D = Pₓ Qᵧ − Pᵧ Qₓ`, each relative to
/// the size of its terms. At a double root the three vanish together at a regular
/// point of that system, so it is located to full accuracy (Newton on `P = Q = 0`
/// alone stalls at the square root of the rounding error there). Returns the
/// point, described, if `D` is below `1e-8` of its terms there, the residuals are
/// no worse than `r`'s (or the rounding floor), and it lies within `1e-4` of `r`'s
/// size; `None` where the curves cross (a simple root).
fn tangency(p: &Quadratic, q: &Quadratic, r: &Root) -> Option<Root> {
    let (x0, y0) = (r.x, r.y);
    let allowed = (4.0 * r.residual[0].max(r.residual[1])).max(RESIDUAL_FLOOR);
    let (c, e) = (&p.0, &q.0);
    // D and the size of its terms at (x, y)
    let jacobian = |x: f64, y: f64| {
        let ((px, py), (qx, qy)) = (p.grad(x, y), q.grad(x, y));
        let terms = |c: &[f64; 6]| {
            (
                c[1].abs() + (2.0 * c[2] * x).abs() + (c[4] * y).abs(),
                c[3].abs() + (c[4] * x).abs() + (2.0 * c[5] * y).abs(),
            )
        };
        let ((sx, sy), (tx, ty)) = (terms(c), terms(e));
        (px, py, qx, qy, px * qy - py * qx, (sx * ty + sy * tx).max(f64::MIN_POSITIVE))
    };
    let (mut x, mut y) = (x0, y0);
    for _ in 0..40 {
        let (px, py, qx, qy, d, sd) = jacobian(x, y);
        // second derivatives are constant: Pxx = 2c2, Pxy = c4, Pyy = 2c5
        let dx = 2.0 * c[2] * qy + px * e[4] - c[4] * qx - py * 2.0 * e[2];
        let dy = c[4] * qy + px * 2.0 * e[5] - 2.0 * c[5] * qx - py * e[4];
        let (sp, sq) = (1.0 / p.magnitude(x, y).max(f64::MIN_POSITIVE), 1.0 / q.magnitude(x, y).max(f64::MIN_POSITIVE));
        let rows =
            [(p.eval(x, y) * sp, px * sp, py * sp), (q.eval(x, y) * sq, qx * sq, qy * sq), (d / sd, dx / sd, dy / sd)];
        // normal equations of the least-squares step
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (r, jx, jy) in rows {
            a11 += jx * jx;
            a12 += jx * jy;
            a22 += jy * jy;
            b1 += jx * r;
            b2 += jy * r;
        }
        let det = a11 * a22 - a12 * a12;
        if !det.is_normal() {
            break;
        }
        let (sx, sy) = ((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
        if !(sx.is_finite() && sy.is_finite()) {
            return None;
        }
        x -= sx;
        y -= sy;
        let size = x.abs().max(y.abs());
        if sx.abs() <= 1e-15 * size && sy.abs() <= 1e-15 * size {
            break;
        }
    }
    let t = describe(p, q, x, y);
    let (.., d, sd) = jacobian(x, y);
    let size = x0.abs().max(y0.abs()).max(f64::MIN_POSITIVE);
    let close = (x - x0).abs().max((y - y0).abs()) <= 1e-4 * size;
    (t.residual[0] <= allowed && t.residual[1] <= allowed && d.abs() <= 1e-8 * sd && close).then_some(t)
}

/// Residuals and conditioning of a point, in the coordinates given; `multiple` is
/// the local test alone (crossing below `1e-4`, or a singular point of either conic).
pub fn describe(p: &Quadratic, q: &Quadratic, x: f64, y: f64) -> Root {
    conditioning(p, q, x, y, [p.relative_residual(x, y), q.relative_residual(x, y)])
}

/// [`describe`] with the relative residuals already known.
fn conditioning(p: &Quadratic, q: &Quadratic, x: f64, y: f64, [rp, rq]: [f64; 2]) -> Root {
    let (px, py) = p.grad(x, y);
    let (qx, qy) = q.grad(x, y);
    let norm2 = (px * px + py * py) * (qx * qx + qy * qy);
    let denominator = if norm2.is_normal() { norm2.sqrt() } else { px.hypot(py) * qx.hypot(qy) };
    let crossing = if denominator == 0.0 { 0.0 } else { ((px * qy - py * qx) / denominator).abs().min(1.0) };
    let multiple = crossing < TANGENTIAL || p.singular_at(x, y, (px, py)) || q.singular_at(x, y, (qx, qy));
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
        return Solution { roots: vec![], verdict: Verdict::Curve, certificate: Certificate::Uncertified };
    };
    let (l1, l2) = (y2 - y1, x1 - x2);
    let n = l1.hypot(l2);
    let l = [-(l1 * x1 + l2 * y1) / n, l1 / n, l2 / n];
    // divide: P = L · (m0 + m1 x + m2 y), least squares on the 6 coefficients
    let cofactor = |e: &Quadratic| -> ([f64; 3], bool) {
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
        // the division is exact up to rounding when the line is a component
        let exact = (a * sol - b).norm() <= 1e-9 * b.norm();
        ([sol[0], sol[1], sol[2]], exact)
    };
    let ((m, exact_p), (k, exact_q)) = (cofactor(p), cofactor(q));
    let mut roots = Vec::new();
    let det = m[1] * k[2] - m[2] * k[1];
    if det.abs() > 1e-12 * (m[1].abs() + m[2].abs()) * (k[1].abs() + k[2].abs()) {
        let x = (-m[0] * k[2] + m[2] * k[0]) / det;
        let y = (-m[1] * k[0] + m[0] * k[1]) / det;
        let on_line = (l[0] + l[1] * x + l[2] * y).abs() <= 1e-9 * (l[0].abs() + (l[1] * x).abs() + (l[2] * y).abs());
        if !on_line {
            if let Some((x, y, _)) = newton(p, q, x, y) {
                let r = describe(p, q, x, y);
                if r.residual[0] <= ACCEPT && r.residual[1] <= ACCEPT {
                    roots.push(r);
                }
            }
        }
    }
    let certificate = if exact_p && exact_q { Certificate::Direct } else { Certificate::Uncertified };
    Solution { roots, verdict: Verdict::SharedLine { line: l }, certificate }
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
