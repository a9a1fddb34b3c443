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

mod degenerate;
mod double_double;
mod elimination;
mod few;
pub mod planar;
mod polish;
mod resultant;
mod scaling;
mod univariate;

use degenerate::{lines, proportional, shared_line};
use elimination::Elimination;
pub use polish::describe;
use polish::same;
use polish::Found;
use scaling::{balance, normalise};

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
    /// (Three quadrics only.) Every one of Bézout's eight complex solutions found,
    /// each proved by the Newton–Kantorovich theorem in a ball of its own, the balls
    /// disjoint, and each real or not by the symmetry of a real system: the real
    /// ones are all the real solutions. Independent of the eliminant's rounding.
    Bezout,
    /// (Three quadrics only.) The eliminant of a frame computed exactly in integer
    /// arithmetic is squarefree, and as many real solutions are proved in disjoint
    /// Newton–Kantorovich balls as it has real roots where they count (Sturm's
    /// theorem): at most one solution lies over a simple root, so these are all.
    /// Independent of rounding and of solutions at infinity.
    ExactCount,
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
    // a conic through a coordinate axis (a fish's moment at zero bias): in closed form
    if let Some(sol) = degenerate::through_axis(p, q) {
        return sol;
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
