//! A certificate that does not depend on the eliminant's rounding: every one of
//! Bézout's eight complex solutions, each proved to exist, alone, in a ball.
//!
//! Starts: the complex roots of the eliminant (the eigenvalues of its companion
//! matrix; an eliminant whose signs are lost to rounding still places its roots well
//! enough to start from), each lifted to `(p, q)` by the kernel of the linear forms,
//! then Newton's method in complex arithmetic on the balanced system. Where those
//! reach fewer than eight, Newton's method on the system deflated of the solutions
//! proved so far ([`deflation_starts`]) looks for the rest.
//!
//! Proof at a point `x₀` (Newton–Kantorovich, the affine-invariant form for the
//! preconditioned map `G = Y F` with `Y ≈ J(x₀)⁻¹`): with `ε ≥ ‖I − Y J(x₀)‖ < 1`,
//! `η ≥ ‖Y F(x₀)‖/(1 − ε)`, `K ≥ ‖Y‖ L/(1 − ε)` where `L` bounds the constant second
//! derivative of `F` (`‖F''(u, v)‖ ≤ L ‖u‖ ‖v‖`, max norms), `h = K η ≤ 1/2` gives a
//! unique solution in the ball of radius `r₀ = (1 − √(1 − 2h))/K` about `x₀`, and none
//! other within `r₁ = (1 + √(1 − 2h))/K` (`r₀` computed as `2η/(1 + √(1 − 2h))`, which
//! does not cancel). Every norm is bounded with the rounding of its computation
//! added (a few `ε` of the magnitudes, doubled); at a real point `F(x₀)` is evaluated
//! in double-double after Newton's refinement in the same arithmetic. Balls whose
//! centres are farther apart than the sum of their radii hold distinct solutions; a
//! ball inside another's uniqueness ball holds the same one; overlapping balls that
//! are neither withdraw the proof.
//! A ball about a real point holds its solution's conjugate too, so that solution
//! is real; a ball farther from the real space than its radius holds a non-real one.
//! Eight distinct solutions so proved are all of them (a zero-dimensional system has
//! at most eight): the real ones are every real solution. (With solutions at
//! infinity there are fewer than eight finite ones, and this certificate does not
//! apply: an eliminant coefficient that is small against its scale does not tell a
//! solution at infinity from a finite one.)

#![allow(clippy::needless_range_loop)]

use nalgebra::Complex;

use super::polish::System;
use super::Quadric;

type C = Complex<f64>;

fn eval(e: &Quadric, x: &[C; 3]) -> C {
    let c = &e.0;
    let [a, b, z] = *x;
    C::from(c[0])
        + a * (C::from(c[1]) + a * c[2] + b * c[4] + z * c[7])
        + b * (C::from(c[3]) + b * c[5] + z * c[8])
        + z * (C::from(c[6]) + z * c[9])
}

fn grad(e: &Quadric, x: &[C; 3]) -> [C; 3] {
    let c = &e.0;
    let [a, b, z] = *x;
    [
        C::from(c[1]) + a * (2.0 * c[2]) + b * c[4] + z * c[7],
        C::from(c[3]) + a * c[4] + b * (2.0 * c[5]) + z * c[8],
        C::from(c[6]) + a * c[7] + b * c[8] + z * (2.0 * c[9]),
    ]
}

/// `|terms|` of the value at `x` (the rounding scale of [`eval`]).
fn magnitude(e: &Quadric, x: &[C; 3]) -> f64 {
    let m = [x[0].norm(), x[1].norm(), x[2].norm()];
    e.magnitude(m)
}

/// The value at a real point in double-double arithmetic, rounded, with a bound
/// on its error (the double-double evaluation's, `1e-29` of the terms — a few
/// hundred times its unit roundoff —, and the final rounding).
fn eval_precise(e: &Quadric, x: [f64; 3]) -> (f64, f64) {
    use twofloat::TwoFloat;
    let c = e.0.map(TwoFloat::from);
    let [a, b, z] = x;
    let v =
        c[0] + (c[1] + c[2] * a + c[4] * b + c[7] * z) * a + (c[3] + c[5] * b + c[8] * z) * b + (c[6] + c[9] * z) * z;
    let f = v.hi() + v.lo();
    (f, 1e-29 * e.magnitude(x) + f64::EPSILON * f.abs())
}

/// Newton's method at a real point with residuals in double-double (iterative
/// refinement): the solution to the precision of its coordinates, however
/// ill-conditioned the Jacobian, where plain residuals stall at rounding noise.
pub(crate) fn refine_real(eqs: &System, mut x: [f64; 3]) -> [f64; 3] {
    // (up to 64 steps: near a pair of close solutions Newton's method only halves
    // the error until it is within the pair's separation)
    let mut last = f64::INFINITY;
    for _ in 0..64 {
        let f = eqs.map(|e| eval_precise(&e, x).0);
        let j = eqs.map(|e| e.grad(x));
        let Some(d) = super::polish::solve_3x3(&j, f) else { break };
        let step = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !step.is_finite() || step >= last {
            break;
        }
        x = std::array::from_fn(|k| x[k] - d[k]);
        last = step;
        let size = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if step <= f64::EPSILON * size {
            break;
        }
    }
    x
}

fn det3(m: &[[C; 3]; 3]) -> C {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The inverse by the adjugate.
fn inverse(m: &[[C; 3]; 3]) -> Option<[[C; 3]; 3]> {
    let d = det3(m);
    if d.norm() == 0.0 || !d.re.is_finite() || !d.im.is_finite() {
        return None;
    }
    let cof = |r: usize, c: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
        m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1]
    };
    let mut inv = [[C::from(0.0); 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            inv[c][r] = cof(r, c) / d;
        }
    }
    Some(inv)
}

fn newton(eqs: &System, mut x: [C; 3]) -> Option<[C; 3]> {
    for _ in 0..40 {
        let f = [eval(&eqs[0], &x), eval(&eqs[1], &x), eval(&eqs[2], &x)];
        let j = [grad(&eqs[0], &x), grad(&eqs[1], &x), grad(&eqs[2], &x)];
        let y = inverse(&j)?;
        let mut step = 0.0f64;
        let mut next = x;
        for r in 0..3 {
            let d = y[r][0] * f[0] + y[r][1] * f[1] + y[r][2] * f[2];
            next[r] = x[r] - d;
            step = step.max(d.norm());
        }
        x = next;
        let size = x.iter().fold(0.0f64, |m, v| m.max(v.norm()));
        if !size.is_finite() {
            return None;
        }
        if step <= 1e-15 * size.max(f64::MIN_POSITIVE) {
            break;
        }
    }
    Some(x)
}

/// The Newton–Kantorovich proof at `x0` (module documentation): the radii
/// `(r₀, r₁)` of existence and uniqueness, if it holds.
fn kantorovich(eqs: &System, x0: &[C; 3], lipschitz: f64) -> Option<(f64, f64)> {
    const U: f64 = f64::EPSILON;
    // F(x₀) and a bound on its error: in double-double at a real point, else the
    // rounding of the plain evaluation
    let real = x0.iter().all(|v| v.im == 0.0);
    let (f, ferr): ([C; 3], [f64; 3]) = if real {
        let p = eqs.map(|e| eval_precise(&e, x0.map(|v| v.re)));
        (p.map(|(v, _)| C::from(v)), p.map(|(_, err)| err))
    } else {
        let f = [eval(&eqs[0], x0), eval(&eqs[1], x0), eval(&eqs[2], x0)];
        (f, std::array::from_fn(|k| 8.0 * U * magnitude(&eqs[k], x0)))
    };
    let j = [grad(&eqs[0], x0), grad(&eqs[1], x0), grad(&eqs[2], x0)];
    let y = inverse(&j)?;
    // |J| entries' rounding scale: the gradient's terms
    let jm: [[f64; 3]; 3] = std::array::from_fn(|i| {
        let c = &eqs[i].0;
        let m = [x0[0].norm(), x0[1].norm(), x0[2].norm()];
        [
            c[1].abs() + (2.0 * c[2] * m[0]).abs() + (c[4] * m[1]).abs() + (c[7] * m[2]).abs(),
            c[3].abs() + (c[4] * m[0]).abs() + (2.0 * c[5] * m[1]).abs() + (c[8] * m[2]).abs(),
            c[6].abs() + (c[7] * m[0]).abs() + (c[8] * m[1]).abs() + (2.0 * c[9] * m[2]).abs(),
        ]
    });
    let (mut eps, mut ynorm, mut eta) = (0.0f64, 0.0f64, 0.0f64);
    for r in 0..3 {
        let mut row_eps = 0.0;
        let mut row_y = 0.0;
        for c in 0..3 {
            let mut prod = C::from(if r == c { -1.0 } else { 0.0 });
            let mut mag = 0.0;
            for k in 0..3 {
                prod += y[r][k] * j[k][c];
                mag += y[r][k].norm() * jm[k][c];
            }
            // I − Y J, with its rounding and that of J's entries (a few ε each)
            row_eps += prod.norm() + 16.0 * U * mag;
            row_y += y[r][c].norm();
        }
        eps = eps.max(row_eps);
        ynorm = ynorm.max(row_y);
        let g: C = (0..3).map(|k| y[r][k] * f[k]).sum();
        // |Y F(x₀)| ≤ |fl(Y F)| + the product's rounding (a few ε of |Y||F|) + |Y| times
        // F's own error (not |Y||F|: F is small along the directions Y magnifies)
        let rounding: f64 = (0..3).map(|k| y[r][k].norm() * (8.0 * U * f[k].norm() + ferr[k])).sum();
        eta = eta.max((g.norm() + rounding) * (1.0 + 8.0 * U));
    }
    if eps.is_nan() || eps >= 0.5 {
        return None;
    }
    let k = ynorm * lipschitz / (1.0 - eps) * (1.0 + 1e-12);
    let eta = eta / (1.0 - eps);
    let h = k * eta;
    if !h.is_finite() || h > 0.49 {
        return None;
    }
    let s = (1.0 - 2.0 * h).sqrt();
    if k == 0.0 {
        return Some((eta, f64::INFINITY));
    }
    // r₀ = (1 − s)/K = 2η/(1 + s): the second form, since 1 − s cancels to zero in
    // floating point for a small h (a ball of radius zero about a point that is
    // not exactly a solution)
    Some((2.0 * eta / (1.0 + s) * (1.0 + 1e-12), (1.0 + s) / k * (1.0 - 1e-12)))
}

/// `L`: the largest sum of `|Hessian|` entries over the equations, a bound on the
/// constant second derivative (max norms).
fn lipschitz(eqs: &System) -> f64 {
    eqs.iter().map(|e| e.hessian().iter().flatten().map(|h| h.abs()).sum::<f64>()).fold(0.0f64, f64::max)
}

/// A solution proved to exist, alone, in the ball of `radius` (max norm) about
/// `centre`; `real` if the solution is real.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ball {
    pub(crate) centre: [C; 3],
    pub(crate) radius: f64,
    /// No other solution within this radius.
    pub(crate) unique: f64,
    pub(crate) real: bool,
}

/// Every solution proved by Newton's method from `starts` and the Kantorovich
/// theorem, in disjoint balls (a non-real one with its conjugate); `None` if two
/// balls overlap about distinct points (not provably distinct).
#[cfg(test)]
pub(crate) fn prove(eqs: &System, starts: &[[C; 3]]) -> Option<Vec<Ball>> {
    let mut prover = Prover::new(eqs);
    prover.add(eqs, starts);
    prover.balls().map(<[Ball]>::to_vec)
}

/// [`prove`] start by start, so that a list of starts can grow: the balls of a
/// list and then more starts are those of the longer list, each start's Newton
/// run and proof done once.
#[derive(Clone)]
pub(crate) struct Prover {
    lipschitz: f64,
    proved: Vec<Ball>,
    /// Two balls overlapped about distinct points: nothing is proved, whatever follows.
    failed: bool,
}

impl Prover {
    pub(crate) fn new(eqs: &System) -> Prover {
        Prover { lipschitz: lipschitz(eqs), proved: Vec::new(), failed: false }
    }

    /// The balls so far; `None` after an overlap.
    pub(crate) fn balls(&self) -> Option<&[Ball]> {
        (!self.failed).then_some(&self.proved[..])
    }

    /// Newton's method and the proof from each of `starts`, in order.
    pub(crate) fn add(&mut self, eqs: &System, starts: &[[C; 3]]) {
        if self.failed {
            return;
        }
        let lipschitz = self.lipschitz;
        let proved = &mut self.proved;
        let dist = |a: &[C; 3], b: &[C; 3]| (0..3).map(|k| (a[k] - b[k]).norm()).fold(0.0f64, f64::max);
        for s in starts {
            let Some(x) = newton(eqs, *s) else { continue };
            // well inside a solution's uniqueness ball already: that solution (skipping
            // a start loses a proof at worst, never soundness)
            if proved.iter().any(|b| dist(&b.centre, &x) < 0.25 * b.unique) {
                continue;
            }
            let size = x.iter().fold(0.0f64, |m, v| m.max(v.norm()));
            let imag = x.iter().fold(0.0f64, |m, v| m.max(v.im.abs()));
            // nearly real: prove it at the real point (then it is real)
            let (centre, real) = if imag <= 1e-8 * size.max(1e-300) {
                (refine_real(eqs, x.map(|v| v.re)).map(C::from), true)
            } else {
                (x, false)
            };
            let Some((r0, r1)) = kantorovich(eqs, &centre, lipschitz) else { continue };
            // any radius from r₀ to r₁ holds the one solution: at least a few units in the
            // last place of the centre, so that two starts refined to neighbouring doubles
            // of one solution give overlapping balls, not two disjoint ones
            let r0 = r0.max((8.0 * f64::EPSILON * size).min(0.5 * r1));
            if !real && imag <= r0 {
                // a ball about a non-real point that reaches the real space: undecided
                continue;
            }
            let ball = Ball { centre, radius: r0, unique: r1, real };
            // the same solution: one ball inside the other's uniqueness ball
            let same = |b: &Ball, c: &Ball| {
                let d = dist(&b.centre, &c.centre) * (1.0 + 4.0 * f64::EPSILON);
                d + c.radius <= b.unique || d + b.radius <= c.unique
            };
            let overlap =
                |b: &Ball, c: &Ball| dist(&b.centre, &c.centre) <= (b.radius + c.radius) * (1.0 + 4.0 * f64::EPSILON);
            if proved.iter().any(|b| same(b, &ball)) {
                continue;
            }
            if proved.iter().any(|b| overlap(b, &ball)) {
                // balls that overlap, neither inside the other's uniqueness ball: not
                // provably distinct
                self.failed = true;
                return;
            }
            proved.push(ball);
            // and its conjugate, a solution of a real system
            if !real {
                let conj = Ball { centre: centre.map(|v| v.conj()), ..ball };
                if !proved.iter().any(|b| same(b, &conj)) {
                    if proved.iter().any(|b| overlap(b, &conj)) {
                        self.failed = true;
                        return;
                    }
                    proved.push(conj);
                }
            }
        }
    }
}

/// Starts about a nearly singular real point `x`: a pair of close solutions meets
/// Newton's method as one nearly double root (four, a cluster whose Jacobian has
/// two small singular values), and a start at the middle reaches none of them.
/// Along the Jacobian's near-null directions `n` the system is nearly a quadratic,
/// from which Newton's method goes to the solution on the start's side whatever
/// the step; so `x ± δ n` (and `x ± δ n₁ ± δ n₂` for two such directions) for a few
/// `δ` relative to `x`'s size. Only starts: what they reach is proved like any
/// other point.
pub(crate) fn split_starts(eqs: &System, x: [f64; 3]) -> Vec<[C; 3]> {
    let j = nalgebra::Matrix3::from_fn(|i, k| eqs[i].grad(x)[k]);
    let svd = j.svd(false, true);
    let Some(v_t) = svd.v_t else { return Vec::new() };
    let sigma = svd.singular_values;
    let largest = sigma.max();
    if !(largest > 0.0 && largest.is_finite()) {
        return Vec::new();
    }
    // the directions of the singular values below 1e-3 of the largest (at least the
    // smallest one)
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| sigma[a].total_cmp(&sigma[b]));
    let dirs: Vec<[f64; 3]> = order
        .iter()
        .enumerate()
        .filter(|&(i, &k)| i == 0 || (i == 1 && sigma[k] < 1e-3 * largest))
        .map(|(_, &k)| [v_t[(k, 0)], v_t[(k, 1)], v_t[(k, 2)]])
        .collect();
    let mut steps: Vec<[f64; 3]> = Vec::new();
    for sign in [1.0, -1.0] {
        for d in &dirs {
            steps.push(d.map(|c| sign * c));
        }
        if let [a, b] = dirs.as_slice() {
            for other in [1.0, -1.0] {
                steps.push(std::array::from_fn(|k| sign * a[k] + other * b[k]));
            }
        }
    }
    let size = x.iter().fold(f64::MIN_POSITIVE, |m, c| m.max(c.abs()));
    let mut out = Vec::new();
    for delta in [1e-8, 1e-5, 1e-3] {
        for n in &steps {
            out.push(std::array::from_fn(|k| C::from(x[k] + delta * size * n[k])));
        }
    }
    out
}

/// Starts for the solutions no other start reached: Newton's method on the
/// deflated system ([`deflated_newton`]: the known solutions removed) from points
/// about each known real solution along its Jacobian's near-null directions (the
/// partner of a close pair, as [`split_starts`]), then about each known solution and
/// the origin in fixed complex directions at a few distances relative to its size;
/// each new point joins the deflation. Only starts: what they reach is proved like
/// any other point. `known` are the proved balls; at most `bezout` solutions are
/// sought.
pub(crate) fn deflation_starts(eqs: &System, known: &[Ball], bezout: usize) -> Vec<[C; 3]> {
    const DIRECTIONS: [[C; 3]; 4] = [
        [C::new(0.6, 0.3), C::new(-0.2, 0.7), C::new(0.5, -0.4)],
        [C::new(-0.8, 0.1), C::new(0.4, -0.3), C::new(0.1, 0.9)],
        [C::new(0.2, -0.9), C::new(-0.7, -0.2), C::new(-0.3, 0.4)],
        [C::new(0.9, 0.5), C::new(0.6, 0.6), C::new(-0.8, -0.1)],
    ];
    let norm = |x: &[C; 3]| x.iter().fold(0.0f64, |m, v| m.max(v.norm()));
    let mut roots: Vec<[C; 3]> = known.iter().map(|b| b.centre).collect();
    let scale = roots.iter().map(norm).fold(1.0f64, f64::max);
    let mut starts: Vec<[C; 3]> = Vec::new();
    for b in known.iter().filter(|b| b.real) {
        starts.extend(split_starts(eqs, b.centre.map(|v| v.re)));
    }
    let origin = [C::from(0.0); 3];
    for centre in roots.iter().copied().chain(std::iter::once(origin)) {
        let size = if centre == origin { scale } else { norm(&centre) };
        for delta in [1e-3, 3e-2, 1.0] {
            for dir in &DIRECTIONS {
                starts.push(std::array::from_fn(|k| centre[k] + dir[k] * (delta * size)));
            }
        }
    }
    let mut out = Vec::new();
    for start in starts {
        if roots.len() >= bezout {
            break;
        }
        let Some(x) = deflated_newton(eqs, start, &roots, scale, 1e3 * scale).and_then(|x| newton(eqs, x)) else {
            continue;
        };
        let size = norm(&x).max(f64::MIN_POSITIVE);
        if roots.iter().any(|r| (0..3).all(|k| (r[k] - x[k]).norm() <= 1e-8 * size)) {
            continue;
        }
        let residual = (0..3)
            .map(|i| eval(&eqs[i], &x).norm() / magnitude(&eqs[i], &x).max(f64::MIN_POSITIVE))
            .fold(0.0f64, f64::max);
        if residual > 1e-10 {
            continue;
        }
        // a solution of a real system comes with its conjugate
        let conj = x.map(|v| v.conj());
        out.push(x);
        roots.push(x);
        if (0..3).any(|k| (conj[k] - x[k]).norm() > 1e-8 * size) {
            out.push(conj);
            roots.push(conj);
        }
    }
    out
}

/// Newton's method on the deflated system `m(x) F(x)`, `m = ∏ᵢ (ρ²/‖x − rᵢ‖² + 1)`
/// (Farrell, Birkisson and Funke's shifted deflation, 2015: `m` grows without bound
/// at each known solution `rᵢ` and tends to 1 far from them, so the zeros are those of
/// `F` less the known ones, and none appears at infinity). Its Newton step is
/// Newton's step `δ = −J⁻¹F` times `1/(1 − Dm[δ]/m)` (Sherman–Morrison; `Dm` the
/// real derivative, `‖·‖` Euclidean on ℂ³). `None` where it leaves the ball of
/// radius `far` or does not settle.
fn deflated_newton(eqs: &System, mut x: [C; 3], roots: &[[C; 3]], rho: f64, far: f64) -> Option<[C; 3]> {
    for _ in 0..100 {
        let f = [eval(&eqs[0], &x), eval(&eqs[1], &x), eval(&eqs[2], &x)];
        let j = [grad(&eqs[0], &x), grad(&eqs[1], &x), grad(&eqs[2], &x)];
        let y = inverse(&j)?;
        let delta: [C; 3] = std::array::from_fn(|r| -(y[r][0] * f[0] + y[r][1] * f[1] + y[r][2] * f[2]));
        // Dm[δ]/m = Σᵢ D(log mᵢ)[δ], log mᵢ = log(ρ²/s + 1), s = ‖x − rᵢ‖²
        let mut dlog = 0.0;
        for r in roots {
            let a: [C; 3] = std::array::from_fn(|k| x[k] - r[k]);
            let s2: f64 = a.iter().map(|v| v.norm_sqr()).sum();
            if s2 == 0.0 {
                return None;
            }
            let ds: f64 = 2.0 * (0..3).map(|k| (a[k].conj() * delta[k]).re).sum::<f64>();
            let q = rho * rho / s2;
            dlog += -q / s2 * ds / (q + 1.0);
        }
        let tau = 1.0 / (1.0 - dlog);
        if !tau.is_finite() {
            return None;
        }
        let mut step = 0.0f64;
        for k in 0..3 {
            x[k] += delta[k] * tau;
            step = step.max((delta[k] * tau).norm());
        }
        let size = x.iter().fold(0.0f64, |m, v| m.max(v.norm()));
        if size.is_nan() || size > far {
            return None;
        }
        if step <= 1e-10 * size.max(f64::MIN_POSITIVE) {
            return Some(x);
        }
    }
    None
}

/// The real balls' centres and radii.
pub(crate) fn real(balls: &[Ball]) -> Vec<([f64; 3], f64)> {
    balls.iter().filter(|b| b.real).map(|b| (b.centre.map(|v| v.re), b.radius)).collect()
}

/// Every real solution of the (balanced) system, when `count` (eight) solutions
/// are proved in disjoint balls ([`prove`]); `None` if fewer are.
pub(crate) fn certify(balls: &[Ball], count: usize) -> Option<Vec<([f64; 3], f64)>> {
    (count > 0 && balls.len() >= count).then(|| real(balls))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(x − a₁)(x − a₂)`, `(y − b₁)(y − b₂)`, `(z − c₁)(z − c₂)` mixed by an
    /// integer matrix: eight real solutions, known exactly.
    fn product() -> (System, Vec<[f64; 3]>) {
        // zero coordinates: their neighbouring doubles are as close to zero as one likes
        let (a, b, c) = ([0.0, -1.25], [1.5, 0.375], [0.0, 2.25]);
        let f = [
            Quadric([a[0] * a[1], -(a[0] + a[1]), 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            Quadric([b[0] * b[1], 0.0, 0.0, -(b[0] + b[1]), 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),
            Quadric([c[0] * c[1], 0.0, 0.0, 0.0, 0.0, 0.0, -(c[0] + c[1]), 0.0, 0.0, 1.0]),
        ];
        let m = [[1.0, 2.0, -1.0], [3.0, -1.0, 2.0], [1.0, 1.0, 1.0]];
        let eqs = m.map(|r| Quadric(std::array::from_fn(|k| r[0] * f[0].0[k] + r[1] * f[1].0[k] + r[2] * f[2].0[k])));
        let roots = (0..8).map(|k| [a[k & 1], b[k >> 1 & 1], c[k >> 2 & 1]]).collect();
        (eqs, roots)
    }

    /// The existence radius is never below the distance to the solution, however
    /// close the centre (`1 − √(1 − 2h)` cancels to zero for a small `h`).
    #[test]
    fn the_existence_radius_reaches_the_solution() {
        let (eqs, roots) = product();
        let lipschitz = lipschitz(&eqs);
        for r in &roots {
            for (k, offset) in [1e-300, 1e-30, 1e-17, 1e-12].into_iter().enumerate() {
                let mut x = *r;
                x[k % 3] += offset;
                let (r0, r1) = kantorovich(&eqs, &x.map(C::from), lipschitz).expect("provable");
                let d = (0..3).map(|i| (x[i] - r[i]).abs()).fold(0.0, f64::max);
                assert!(r0 >= d && r0 < r1, "{x:?}: r0 {r0:e}, distance {d:e}");
            }
        }
    }

    /// `(x − 0.75)(x − 0.75 − e)`, `(y − 1)(y + 0.5)`, `(z − 2)(z + 1)` mixed by an
    /// integer matrix: a pair of solutions `e` apart in `x` at `(y, z) = (1, 2)`.
    fn close_pair(e: f64) -> System {
        let f = [
            Quadric([0.75 * (0.75 + e), -(1.5 + e), 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            Quadric([-0.5, 0.0, 0.0, -0.5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),
            Quadric([-2.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0]),
        ];
        let m = [[1.0, 2.0, -1.0], [3.0, -1.0, 2.0], [1.0, 1.0, 1.0]];
        m.map(|r| Quadric(std::array::from_fn(|k| r[0] * f[0].0[k] + r[1] * f[1].0[k] + r[2] * f[2].0[k])))
    }

    /// A solution of a pair 2⁻⁴⁰ apart (a Jacobian conditioned about 10¹²) is proved
    /// from a centre one unit in the last place off: the bound on the Newton step is
    /// `|fl(Y F)|` plus rounding, not `|Y| |F|`, which is the condition number times
    /// larger.
    #[test]
    fn a_solution_of_a_close_pair_is_proved() {
        let e = 2f64.powi(-40);
        let eqs = close_pair(e);
        let lipschitz = lipschitz(&eqs);
        let root = [0.75, 1.0, 2.0];
        // (off along a well-conditioned direction: F(x₀) is then large in every
        // equation, the mixing matrix spreading it, while Y F(x₀) is one unit)
        let x = [0.75, f64::from_bits(1f64.to_bits() + 1), 2.0];
        let (r0, r1) = kantorovich(&eqs, &x.map(C::from), lipschitz).expect("provable");
        assert!(r0 >= (x[1] - root[1]).abs() && r1 < e, "r0 {r0:e}, r1 {r1:e}");
    }

    /// Many starts about each solution, zero coordinates perturbed by tiny amounts:
    /// one ball per solution (refined centres land on distinct doubles near zero,
    /// each with a ball of about its distance from zero, disjoint unless a ball is
    /// at least the centre's precision; they must be recognised as one solution,
    /// never counted twice).
    #[test]
    fn starts_about_one_solution_prove_it_once() {
        let (eqs, roots) = product();
        let mut starts = Vec::new();
        for r in &roots {
            for k in 0..40 {
                let d = (k as f64 - 20.0) * 1e-13;
                let tiny = (k as f64 - 20.0) * 1e-200;
                starts.push([r[0] * (1.0 + d) + tiny, r[1] * (1.0 - d), r[2] * (1.0 + 0.5 * d) - tiny].map(C::from));
            }
        }
        let balls = prove(&eqs, &starts).expect("no overlapping balls");
        assert_eq!(balls.len(), 8, "{balls:?}");
        for r in &roots {
            let inside = balls.iter().filter(|b| (0..3).all(|k| (b.centre[k].re - r[k]).abs() <= b.radius)).count();
            assert_eq!(inside, 1, "{r:?} in {inside} balls");
        }
        assert!(balls.iter().all(|b| b.real));
        assert!(certify(&balls, 8).is_some());
    }

    /// A pair 2⁻²⁴ apart (relative 6e-8): Newton's method from the pair's middle
    /// reaches neither solution, the starts on both sides of it reach both, and each
    /// is proved in a ball that does not hold the other.
    #[test]
    fn the_middle_of_a_close_pair_splits_into_both() {
        let e = 2f64.powi(-24);
        let eqs = close_pair(e);
        let middle = [0.75 + 0.5 * e, 1.0, 2.0];
        let pair = [[0.75, 1.0, 2.0], [0.75 + e, 1.0, 2.0]];
        let from_middle = prove(&eqs, &[middle.map(C::from)]).expect("no overlap");
        assert!(from_middle.is_empty(), "{from_middle:?}");
        let balls = prove(&eqs, &split_starts(&eqs, middle)).expect("no overlap");
        for r in pair {
            let inside = balls.iter().filter(|b| (0..3).all(|k| (b.centre[k].re - r[k]).abs() <= b.radius)).count();
            assert_eq!(inside, 1, "{r:?} in {inside} balls: {balls:?}");
        }
    }
}
