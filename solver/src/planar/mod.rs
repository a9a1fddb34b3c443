//! Every real solution of three real quadrics in three unknowns, with a
//! certificate that none is missing.
//!
//! Given three trivariate quadratics
//!
//! ```text
//! P_i(x, y, z) = c0 + c1 x + c2 x² + c3 y + c4 x y + c5 y² + c6 z + c7 x z + c8 y z + c9 z²
//! ```
//!
//! [`solve3`] returns every isolated real solution of `P_1 = P_2 = P_3 = 0`, each
//! polished by Newton's method and verified, with its residuals and a conditioning
//! indicator, a [`Verdict3`] for what has no finite isolated solutions (a curve or a
//! surface of solutions, solutions at infinity, no solution) and a
//! [`Certificate`] saying how completeness was established — or that it could not be.
//! The method is the conic solver's (the crate documentation), one dimension up.
//!
//! # Method
//!
//! 1. **Normalisation.** Each equation is divided by a power of two near its
//!    largest coefficient, the unknowns are rescaled by powers of two from a
//!    least-squares balance of the coefficient magnitudes (exact).
//! 2. **Frame.** One unknown is the *hidden* one, `t`; the other two `(p, q)` are
//!    sheared into it: `x_a = t + s₁p + s₂q`, `x_b = p`, `x_c = q`, with dyadic
//!    shears (exact products) from a short list, chosen so that the 3 × 3 matrix `C`
//!    of the coefficients of `p², pq, q²` is best conditioned. A shear also separates
//!    solutions that share the hidden coordinate (the zero-bias structure of the
//!    fish, where two straight-swimming solutions have `ω1 = u = 0`).
//! 3. **Normal form.** `C⁻¹` applied to the equations gives, for every fixed `t`,
//!    `g₁ = p² + A₁p + B₁q + C₁`, `g₂ = pq + A₂p + B₂q + C₂`, `g₃ = q² + A₃p + B₃q + C₃`
//!    with `A_j, B_j` of degree 1 and `C_j` of degree 2 in `t`.
//! 4. **Eliminant.** The syzygies `q·g₁ − p·g₂` and `q·g₂ − p·g₃`, reduced by the
//!    normal form, are linear in `(p, q)`: `L₁ = p₁p + q₁q + r₁`, `L₂ = p₂p + q₂q + r₂`,
//!    and so is `q·L₁` reduced, `L₃`. At a solution `(p, q, 1)` is in the kernel
//!    of the 3 × 3 matrix of their coefficients, whose determinant `E(t)` has degree
//!    8 in `t` — Bézout's number — and vanishes exactly at the `t` of the solutions:
//!    it is the resultant (up to a constant factor; checked against an exact
//!    elimination in the tests). Its degree deficit is the number of solutions at
//!    infinity. The same computation on the absolute values of the terms, with the
//!    conditioning of `C⁻¹` added, bounds the rounding error of `E` at every `t`.
//! 5. **Root structure** of `E` by the conic solver's knots (critical points,
//!    recursively, and Fujiwara's bound): simple roots between knots of certain
//!    sign, clusters where the sign is uncertain.
//! 6. **Candidates.** At a simple root the kernel of the three linear forms gives
//!    `(p, q)` (the best-conditioned pair of them); where that is ill-conditioned (two
//!    solutions share `t`), and at every abscissa of a cluster, every real
//!    intersection of two of the conics `P_i(t, ·, ·)` (the conic solver) is a candidate.
//! 7. **Polishing.** Newton's method on the 3 × 3 system in the balanced
//!    coordinates, acceptance if every relative residual is below [`crate::ACCEPT`]; a
//!    nearly singular point is refined to a double root where there is one
//!    (Gauss–Newton on `P₁ = P₂ = P₃ = det J = 0`), a coordinate zero within rounding
//!    is reported as exactly zero.
//! 8. **Certificate** as for the conics: each accepted point is assigned by its `t`
//!    to the simple root or cluster it lies in; certified when every simple root
//!    has its point and every cluster's count (a double root counting twice) has the
//!    cluster's parity and is not zero. Otherwise: every candidate at every root and
//!    critical point ([`Certificate::Exhaustive`]), another hidden unknown
//!    ([`Certificate::SecondElimination`]), the system moved to the centre of the
//!    points found and scaled to their spread (solutions far from the origin
//!    against their spread make the eliminant's coefficients cancel; its first
//!    elimination's candidates; also [`Certificate::SecondElimination`]), the
//!    first eliminant in double-double arithmetic
//!    ([`Certificate::ExtendedPrecision`]), and last a certificate
//!    independent of the eliminant's rounding: all eight complex solutions, each
//!    proved by Newton–Kantorovich in a ball of its own ([`Certificate::Bezout`];
//!    the starts are the eliminants' companion eigenvalues, every verified point,
//!    and both sides of every nearly singular one, where a close pair of solutions
//!    met Newton's method as one point; where some are still unreached, Newton's
//!    method on the system deflated of the proved ones; proved solutions are never
//!    merged);
//!    then an exact count: a frame's eliminant in integer arithmetic, whose real
//!    roots where they count are simple and (Sturm's theorem) as many as the real
//!    solutions proved in disjoint balls ([`Certificate::ExactCount`]; it holds
//!    whatever lies at infinity); then the centred system once more, with every
//!    fallback of its own (close pairs far from the origin are well apart about
//!    their centre, where its Bézout proves them), and both certificates again;
//!    else [`Certificate::Uncertified`] with every root found. An eliminant
//!    whose every coefficient is within double rounding is computed in
//!    double-double before the elimination is given up; where every
//!    hidden unknown's is, the lost eliminants still give the Bézout starts.
//!
//! **Degenerate cases.** Equations that are all proportional: a surface of
//! solutions ([`Verdict3::Surface`]); two proportional: a curve ([`Verdict3::Curve`]).
//! When a combination of the equations has no quadratic part (it is a plane, or
//! a constant), the plane is substituted into the other two and the conic solver
//! finishes (its certificate is the answer's). An eliminant that vanishes
//! identically in every frame is a common component of positive dimension:
//! [`Verdict3::Curve`], not certified, no roots listed.
//!
//! Every loop is bounded; finite input never panics; NaN or infinite input is an error.

mod bezout;
mod block;
mod eliminant;
mod exact;
mod polish;

use crate::scaling::{balance_n, pow2_near};
use crate::{Certificate, SolveError};

pub use polish::describe3;

/// Newton's method from `x` with the residuals in double-double arithmetic
/// (iterative refinement): the root `x` converges to, to the precision of its
/// coordinates however ill-conditioned the Jacobian (a point off by rounding from a
/// root converges to it; a root stays). Where Newton's method does not converge, the
/// last point before it stopped contracting.
pub fn refine3(eqs: &[Quadric; 3], x: [f64; 3]) -> [f64; 3] {
    bezout::refine_real(eqs, x)
}

/// Index of the coefficient of `x_r x_s` in a [`Quadric`].
const QUAD: [[usize; 3]; 3] = [[2, 4, 7], [4, 5, 8], [7, 8, 9]];
/// Index of the coefficient of `x_r`.
const LIN: [usize; 3] = [1, 3, 6];

/// The two unknowns other than `axis`, in order.
fn others(axis: usize) -> [usize; 2] {
    match axis {
        0 => [1, 2],
        1 => [0, 2],
        _ => [0, 1],
    }
}

/// A trivariate quadratic `c0 + c1 x + c2 x² + c3 y + c4 x y + c5 y² + c6 z + c7 x z + c8 y z + c9 z²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadric(pub [f64; 10]);

/// Exponents `(i, j, k)` of `x^i y^j z^k` of each coefficient of a [`Quadric`].
pub const EXPONENTS: [[u8; 3]; 10] =
    [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1], [0, 0, 2]];

impl Quadric {
    /// Value at `(x, y, z)`.
    #[inline]
    pub fn eval(&self, [x, y, z]: [f64; 3]) -> f64 {
        let c = &self.0;
        c[0] + x * (c[1] + c[2] * x + c[4] * y + c[7] * z) + y * (c[3] + c[5] * y + c[8] * z) + z * (c[6] + c[9] * z)
    }

    /// Gradient at `(x, y, z)`.
    #[inline]
    pub fn grad(&self, [x, y, z]: [f64; 3]) -> [f64; 3] {
        let c = &self.0;
        [
            c[1] + 2.0 * c[2] * x + c[4] * y + c[7] * z,
            c[3] + c[4] * x + 2.0 * c[5] * y + c[8] * z,
            c[6] + c[7] * x + c[8] * y + 2.0 * c[9] * z,
        ]
    }

    /// The (constant) Hessian.
    pub fn hessian(&self) -> [[f64; 3]; 3] {
        let c = &self.0;
        [[2.0 * c[2], c[4], c[7]], [c[4], 2.0 * c[5], c[8]], [c[7], c[8], 2.0 * c[9]]]
    }

    /// Sum of the absolute values of the terms at `(x, y, z)`: the scale of rounding errors in [`Self::eval`].
    #[inline]
    pub fn magnitude(&self, [x, y, z]: [f64; 3]) -> f64 {
        let c = &self.0;
        c[0].abs()
            + (c[1] * x).abs()
            + (c[2] * x * x).abs()
            + (c[3] * y).abs()
            + (c[4] * x * y).abs()
            + (c[5] * y * y).abs()
            + (c[6] * z).abs()
            + (c[7] * x * z).abs()
            + (c[8] * y * z).abs()
            + (c[9] * z * z).abs()
    }

    /// `|value|` relative to [`Self::magnitude`]: 0 on the surface, about 1e-16 on it
    /// as far as floating point can tell.
    pub fn relative_residual(&self, x: [f64; 3]) -> f64 {
        self.eval(x).abs() / self.magnitude(x).max(f64::MIN_POSITIVE)
    }

    pub(crate) fn max_abs(&self) -> f64 {
        // (a comparison, not `f64::max`, whose NaN rule costs a few instructions more;
        // the coefficients are finite)
        self.0.iter().fold(0.0f64, |m, c| if c.abs() > m { c.abs() } else { m })
    }

    pub(crate) fn is_zero(&self) -> bool {
        self.0.iter().all(|&c| c == 0.0)
    }

    /// Whether the quadric has a term in any unknown.
    pub(crate) fn is_constant(&self) -> bool {
        self.0[1..].iter().all(|&c| c == 0.0)
    }

    /// Substitute `x = sx·X, y = sy·Y, z = sz·Z`.
    pub(crate) fn scaled(&self, [sx, sy, sz]: [f64; 3]) -> Quadric {
        let c = &self.0;
        Quadric([
            c[0],
            c[1] * sx,
            c[2] * sx * sx,
            c[3] * sy,
            c[4] * sx * sy,
            c[5] * sy * sy,
            c[6] * sz,
            c[7] * sx * sz,
            c[8] * sy * sz,
            c[9] * sz * sz,
        ])
    }

    /// The homogeneous symmetric matrix `A` with `P = (1, x, y, z) A (1, x, y, z)ᵀ`.
    pub(crate) fn matrix(&self) -> [[f64; 4]; 4] {
        let c = &self.0;
        let h = |v: f64| 0.5 * v;
        [
            [c[0], h(c[1]), h(c[3]), h(c[6])],
            [h(c[1]), c[2], h(c[4]), h(c[7])],
            [h(c[3]), h(c[4]), c[5], h(c[8])],
            [h(c[6]), h(c[7]), h(c[8]), c[9]],
        ]
    }

    /// The quadric of a homogeneous symmetric matrix.
    pub(crate) fn from_matrix(a: &[[f64; 4]; 4]) -> Quadric {
        Quadric([
            a[0][0],
            2.0 * a[0][1],
            a[1][1],
            2.0 * a[0][2],
            2.0 * a[1][2],
            a[2][2],
            2.0 * a[0][3],
            2.0 * a[1][3],
            2.0 * a[2][3],
            a[3][3],
        ])
    }
}

/// One isolated real solution.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Root3 {
    /// First unknown.
    pub x: f64,
    /// Second unknown.
    pub y: f64,
    /// Third unknown.
    pub z: f64,
    /// `|P_i|` at the root, each relative to the sum of the absolute values of its terms.
    pub residual: [f64; 3],
    /// `|det|` of the three unit gradients in the solver's balanced coordinates (1: the
    /// surfaces cross at right angles; 0: a multiple root); unchanged by rescaling an
    /// unknown or an equation.
    pub conditioning: f64,
    /// Whether the root is multiple: its conditioning is below `1e-4` where the
    /// eliminant has a cluster, or it is a singular point of one of the surfaces.
    pub multiple: bool,
}

impl Root3 {
    /// The coordinates `[x, y, z]`.
    pub fn point(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

/// What the solution set looks like beyond its isolated points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict3 {
    /// Finitely many solutions; `at_infinity` more are at infinity (counted with
    /// multiplicity: the eight of Bézout less the finite ones).
    Isolated {
        /// Solutions at infinity.
        at_infinity: usize,
    },
    /// A curve of solutions: two equations proportional (or one identically zero),
    /// or a common component of positive dimension. The reported roots, if any, are
    /// isolated solutions off it.
    Curve,
    /// A surface of solutions: the three equations proportional (or zero).
    Surface,
    /// No solution: an equation is a non-zero constant.
    Inconsistent,
}

/// Roots and verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution3 {
    /// Isolated real roots, sorted by `x`, then `y`, then `z`; a coordinate that is zero
    /// within rounding is exactly zero.
    pub roots: Vec<Root3>,
    /// Degenerate structure, if any.
    pub verdict: Verdict3,
    /// How completeness was established.
    pub certificate: Certificate,
}

impl Solution3 {
    /// Whether the roots are certified complete.
    pub fn certified(&self) -> bool {
        self.certificate != Certificate::Uncertified
    }
}

/// Powers of two `(sx, sy, sz)` by which [`solve3`] rescales the unknowns: a
/// least-squares balance of the coefficient magnitudes (the conics', with three
/// unknowns), of the equations each divided by a power of two near its largest
/// coefficient. Systems that differ little (the orthants of one problem) may share
/// it ([`solve3_scaled_in`]).
pub fn balance3(eqs: &[Quadric; 3]) -> [f64; 3] {
    let normal = eqs.map(|e| normalise3(&e));
    let deg: [[f64; 3]; 10] = EXPONENTS.map(|e| e.map(f64::from));
    let rows: [&[f64]; 3] = [&normal[0].0, &normal[1].0, &normal[2].0];
    balance_n(&rows, &deg)
}

pub(crate) fn normalise3(p: &Quadric) -> Quadric {
    let m = p.max_abs();
    if m == 0.0 {
        return *p;
    }
    // (a product by the inverse power of two: exact, as the quotient is, and cheaper)
    let inv = 1.0 / pow2_near(m);
    let mut out = *p;
    for c in &mut out.0 {
        *c *= inv;
    }
    out
}

/// Solve `P₁ = P₂ = P₃ = 0` for every isolated real solution.
pub fn solve3(eqs: &[Quadric; 3]) -> Result<Solution3, SolveError> {
    solve3_in(eqs, [0; 3])
}

/// [`solve3`] in a region: `region[k]` the sign the `k`-th unknown must have
/// (`1`, `-1`, or `0` for either), the boundary included. Every root in the region,
/// certified for it; the hidden unknown of the elimination is a restricted one,
/// sheared so that only the half-line of its eliminant matters (and a region that
/// Descartes' rule of signs shows empty costs one eliminant).
pub fn solve3_in(eqs: &[Quadric; 3], region: [i8; 3]) -> Result<Solution3, SolveError> {
    check_finite(eqs)?;
    solve3_scaled_in(eqs, region, balance3(eqs))
}

/// [`solve3_in`] with the unknowns rescaled by the given powers of two (from
/// [`balance3`] of this system or of a similar one; any powers of two are correct,
/// balanced ones make the certificate's work easiest).
pub fn solve3_scaled_in(eqs: &[Quadric; 3], region: [i8; 3], s: [f64; 3]) -> Result<Solution3, SolveError> {
    check_finite(eqs)?;
    let scaled = eqs.map(|e| normalise3(&e).scaled(s));
    let mut sol = eliminant::solve_scaled(&scaled, region);
    for r in &mut sol.roots {
        r.x *= s[0];
        r.y *= s[1];
        r.z *= s[2];
    }
    sol.roots.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)).then(a.z.total_cmp(&b.z)));
    Ok(sol)
}

fn check_finite(eqs: &[Quadric; 3]) -> Result<(), SolveError> {
    for (e, eq) in eqs.iter().enumerate() {
        for (i, &c) in eq.0.iter().enumerate() {
            if !c.is_finite() {
                return Err(SolveError::NonFinite { equation: e, index: i, value: c });
            }
        }
    }
    Ok(())
}
