//! Systems of three quadrics whose real solutions are known exactly.
//!
//! Every root coordinate is a short dyadic number and every coefficient is
//! computed with operations checked to be exact (an FMA for products, TwoSum for
//! sums): a case whose construction would round is drawn again. So the constructed
//! points are exactly the real solutions of the system as stored.
//!
//! Construction: in coordinates `(X, Y, Z) = M·(x, y, z) + o` (`M` an integer
//! matrix of determinant ±1, so that its inverse is exact too), the triangular
//! system
//!
//! * `F₁ = (X − x₁)(X − x₂)`,
//! * `F₂ = (Y − α₁ − β₁X)(Y − α₂ − β₂X)`,
//! * `F₃ = (Z − γ₁ − δ₁X − ε₁Y)(Z − γ₂ − δ₂X − ε₂Y)`
//!
//! has the eight solutions of its factors; the equations are then mixed by an
//! integer matrix. Variants: a double root of `F₁` (four double solutions), and
//! `F₂ + (X − x₁)(κ + μY)`, whose `Y`-roots at `X = x₂` are complex (four real
//! solutions, four complex). The zero-bias structure of a fish is built apart
//! ([`Class::Mirror`]).

#![allow(dead_code, clippy::needless_range_loop)]

use fishturn_solver::planar::{Quadric, Solution3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A family of constructed cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Eight real solutions in general position, coordinates from 1e-2 to 1e2.
    General,
    /// `M` a permutation: the solutions share coordinates in fours and twos.
    Shared,
    /// Coordinates from 1e-4 to 1e3 within a case.
    Spread,
    /// The equations and unknowns rescaled so that the coefficients span ten orders.
    Coefficients,
    /// Four double solutions.
    Double,
    /// Four real solutions and four complex ones.
    Mixed,
    /// The zero-bias structure: two equations odd in `(x, z)` vanish on the line
    /// `x = z = 0`; six real solutions, two of them on that line, two mirror pairs.
    Mirror,
    /// The zero-bias structure near a pitchfork of the straight solution: one mirror
    /// pair `(±s, y0 + d, 0)` close to the solution `(0, y0, 0)` on the line, `s` from
    /// 2⁻⁴⁷ (7e-15) to 2⁻¹ of `|y0|` and `d` of the order of `s` or `s²/|y0|`.
    Pitchfork,
}

/// Every class, in order.
pub const CLASSES: [Class; 8] = [
    Class::General,
    Class::Shared,
    Class::Spread,
    Class::Coefficients,
    Class::Double,
    Class::Mixed,
    Class::Mirror,
    Class::Pitchfork,
];

impl Class {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Class::General => "general",
            Class::Shared => "shared",
            Class::Spread => "spread",
            Class::Coefficients => "coefficients",
            Class::Double => "double",
            Class::Mixed => "mixed",
            Class::Mirror => "mirror",
            Class::Pitchfork => "pitchfork",
        }
    }
}

/// A constructed system with its exact real solutions.
#[derive(Debug, Clone)]
pub struct Case {
    /// The equations.
    pub eqs: [Quadric; 3],
    /// Simple real solutions.
    pub simple: Vec<[f64; 3]>,
    /// Double real solutions.
    pub double: Vec<[f64; 3]>,
}

fn mul(a: f64, b: f64) -> Option<f64> {
    let p = a * b;
    (p.is_finite() && a.mul_add(b, -p) == 0.0).then_some(p)
}

fn add(a: f64, b: f64) -> Option<f64> {
    let s = a + b;
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    (s.is_finite() && err == 0.0).then_some(s)
}

/// An affine form `c0 + c1 x + c2 y + c3 z`.
type Affine = [f64; 4];

fn affine_sub(a: &Affine, b: &Affine, k: f64) -> Option<Affine> {
    // a − k b
    let mut out = [0.0; 4];
    for i in 0..4 {
        out[i] = add(a[i], -mul(k, b[i])?)?;
    }
    Some(out)
}

fn product(a: &Affine, b: &Affine) -> Option<[f64; 10]> {
    let m = |i: usize, j: usize| mul(a[i], b[j]);
    let s = |i: usize, j: usize| add(m(i, j)?, m(j, i)?);
    Some([m(0, 0)?, s(0, 1)?, m(1, 1)?, s(0, 2)?, s(1, 2)?, m(2, 2)?, s(0, 3)?, s(1, 3)?, s(2, 3)?, m(3, 3)?])
}

fn combine(terms: &[(f64, &[f64; 10])]) -> Option<[f64; 10]> {
    let mut out = [0.0; 10];
    for (k, q) in terms {
        for i in 0..10 {
            out[i] = add(out[i], mul(*k, q[i])?)?;
        }
    }
    Some(out)
}

/// A dyadic number: `bits` mantissa bits times a power of two in `e`.
fn dyadic(rng: &mut ChaCha8Rng, e: std::ops::RangeInclusive<i32>, bits: u32) -> f64 {
    let m = rng.gen_range(1..(1u64 << bits)) as f64;
    let s = if rng.gen::<bool>() { 1.0 } else { -1.0 };
    s * m * 2f64.powi(rng.gen_range(e) - bits as i32)
}

fn small(rng: &mut ChaCha8Rng) -> f64 {
    [-2.0, -1.0, -0.5, 0.5, 1.0, 2.0][rng.gen_range(0..6)]
}

/// An integer matrix of determinant ±1 (shears and a permutation) and its inverse.
fn unimodular(rng: &mut ChaCha8Rng, permutation_only: bool) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
    let mut m = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut inv = m;
    if !permutation_only {
        for _ in 0..3 {
            let (i, j) = (rng.gen_range(0..3), rng.gen_range(0..3));
            if i == j {
                continue;
            }
            let k = [-2.0, -1.0, 1.0, 2.0][rng.gen_range(0..4)];
            // row_i += k row_j on m; the inverse gets column_j −= k column_i
            for c in 0..3 {
                m[i][c] += k * m[j][c];
            }
            for r in 0..3 {
                inv[r][j] -= k * inv[r][i];
            }
        }
    }
    let p = [[0, 1, 2], [1, 2, 0], [2, 0, 1], [0, 2, 1], [1, 0, 2], [2, 1, 0]][rng.gen_range(0..6)];
    let mp: [[f64; 3]; 3] = std::array::from_fn(|i| m[p[i]]);
    // (P M)⁻¹ = M⁻¹ Pᵀ
    let invp: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| inv[r][p[c]]));
    (mp, invp)
}

/// The triangular construction (module documentation) at magnitudes `e`.
fn triangular(rng: &mut ChaCha8Rng, class: Class) -> Option<Case> {
    let e = match class {
        Class::Spread => -13..=10,
        _ => -6..=7,
    };
    let (m, inv) = unimodular(rng, class == Class::Shared);
    // no offset: the solutions spread about the origin as a fish's do (a cluster far
    // from the origin against its spread is a case for the solver's centring, which
    // the tests of its own exercise)
    let o = [0.0; 3];
    let form = |k: usize| -> Affine { [o[k], m[k][0], m[k][1], m[k][2]] };
    let (fx, fy, fz) = (form(0), form(1), form(2));
    let one: Affine = [1.0, 0.0, 0.0, 0.0];
    let x1 = dyadic(rng, e.clone(), 5);
    let x2 = if class == Class::Double { x1 } else { dyadic(rng, e.clone(), 5) };
    if x1 == x2 && class != Class::Double {
        return None;
    }
    let (a1, a2) = (dyadic(rng, e.clone(), 5), dyadic(rng, e.clone(), 5));
    let (b1, b2) = (small(rng), small(rng));
    let (g1, g2) = (dyadic(rng, e.clone(), 5), dyadic(rng, e.clone(), 5));
    let (d1, d2, e1, e2) = (small(rng), small(rng), small(rng), small(rng));
    let f1 = product(&affine_sub(&fx, &one, x1)?, &affine_sub(&fx, &one, x2)?)?;
    let y_factor = |a: f64, b: f64| affine_sub(&affine_sub(&fy, &one, a)?, &fx, b);
    let (ya, yb) = (y_factor(a1, b1)?, y_factor(a2, b2)?);
    let mut f2 = product(&ya, &yb)?;
    let z_factor = |g: f64, d: f64, ee: f64| affine_sub(&affine_sub(&affine_sub(&fz, &one, g)?, &fx, d)?, &fy, ee);
    let f3 = product(&z_factor(g1, d1, e1)?, &z_factor(g2, d2, e2)?)?;
    // the solutions in (X, Y, Z)
    let mut xs = vec![x1];
    if x2 != x1 {
        xs.push(x2);
    }
    if class == Class::Mixed {
        // F₂ + (X − x1)(κ + μY): unchanged at X = x1, complex Y-roots at X = x2
        let mu = small(rng);
        let y_at = |x: f64| -> Option<(f64, f64)> { Some((add(a1, mul(b1, x)?)?, add(a2, mul(b2, x)?)?)) };
        let (p, q) = y_at(x2)?;
        // at X = x2: Y² − (p + q − μh) Y + pq + κh with h = x2 − x1, complex when
        // κh > ((p + q − μh)² − 4pq)/4: κ a power of two of h's sign, large enough
        let h = add(x2, -x1)?;
        let s = p + q - mu * h;
        let need = (0.25 * s * s - p * q).abs() / h.abs();
        let kappa = h.signum() * 2f64.powi(need.max(1e-200).log2().ceil() as i32 + 1);
        let lin_form = affine_sub(&[kappa, 0.0, 0.0, 0.0], &fy, -mu)?;
        let extra = product(&affine_sub(&fx, &one, x1)?, &lin_form)?;
        f2 = combine(&[(1.0, &f2), (1.0, &extra)])?;
        let (bq, cq) = (-s, p * q + kappa * h);
        if bq * bq - 4.0 * cq >= 0.0 {
            return None;
        }
        xs = vec![x1];
    }
    let mut roots = Vec::new();
    for &x in &xs {
        for (a, b) in [(a1, b1), (a2, b2)] {
            let y = add(a, mul(b, x)?)?;
            for (g, d, ee) in [(g1, d1, e1), (g2, d2, e2)] {
                let z = add(add(g, mul(d, x)?)?, mul(ee, y)?)?;
                // back to (x, y, z): M⁻¹((X, Y, Z) − o)
                let w = [add(x, -o[0])?, add(y, -o[1])?, add(z, -o[2])?];
                let mut p = [0.0; 3];
                for r in 0..3 {
                    let mut acc = 0.0;
                    for c in 0..3 {
                        acc = add(acc, mul(inv[r][c], w[c])?)?;
                    }
                    p[r] = acc;
                }
                roots.push(p);
            }
        }
    }
    // distinct solutions only (a repeated Y or Z root would be a double one)
    for i in 0..roots.len() {
        for j in i + 1..roots.len() {
            if roots[i] == roots[j] {
                return None;
            }
        }
    }
    let w: [[f64; 3]; 3] = loop {
        let w: [[f64; 3]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| small(rng)));
        let det = w[0][0] * (w[1][1] * w[2][2] - w[1][2] * w[2][1]) - w[0][1] * (w[1][0] * w[2][2] - w[1][2] * w[2][0])
            + w[0][2] * (w[1][0] * w[2][1] - w[1][1] * w[2][0]);
        if det.abs() >= 0.5 {
            break w;
        }
    };
    let base = [f1, f2, f3];
    let mut eqs = [Quadric([0.0; 10]); 3];
    for i in 0..3 {
        eqs[i] = Quadric(combine(&[(w[i][0], &base[0]), (w[i][1], &base[1]), (w[i][2], &base[2])])?);
    }
    let (simple, double) = if class == Class::Double { (vec![], roots) } else { (roots, vec![]) };
    Some(Case { eqs, simple, double })
}

/// The zero-bias structure (module documentation of [`Class::Mirror`]); with
/// `pitchfork`, the pair `(±sa, ya, 0)` close to `(0, y0, 0)` ([`Class::Pitchfork`]).
fn mirror(rng: &mut ChaCha8Rng, pitchfork: bool) -> Option<Case> {
    let e = -5..=6;
    let (mut ya, yb, y0, y1) =
        (dyadic(rng, e.clone(), 4), dyadic(rng, e.clone(), 4), dyadic(rng, e.clone(), 4), dyadic(rng, e.clone(), 4));
    let (mut sa, sb) = (2f64.powi(rng.gen_range(-4..=5)), 2f64.powi(rng.gen_range(-4..=5)));
    if pitchfork {
        // |y0| = m 2^e0 with a 4-bit m: the pair at 2^-k of it, shifted along the line
        // by 2^-k (a pair sheared off the line) or 2^-2k (the pitchfork's normal form)
        let e0 = y0.abs().log2().floor() as i32;
        let k = rng.gen_range(1..=47);
        sa = 2f64.powi(e0 - k);
        let shift = if rng.gen::<bool>() { k } else { (2 * k).min(47) };
        ya = add(y0, if rng.gen::<bool>() { 1.0 } else { -1.0 } * 2f64.powi(e0 - shift))?;
    }
    if [ya, yb, y0, y1].iter().enumerate().any(|(i, a)| [ya, yb, y0, y1][i + 1..].contains(a)) {
        return None;
    }
    let (c1, d1, c2, d2) = (small(rng), small(rng), small(rng), small(rng));
    if c1 * d2 - c2 * d1 == 0.0 {
        return None;
    }
    // x(y − ya) and z(y − yb): monomials 1, x, x², y, xy, y², z, xz, yz, z²
    let xa = [0.0, -ya, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let zb = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -yb, 0.0, 1.0, 0.0];
    let pa = combine(&[(c1, &xa), (d1, &zb)])?;
    let pb = combine(&[(c2, &xa), (d2, &zb)])?;
    // e (y − y0)(y − y1) + f1 x² + f2 xz + f3 z², vanishing at (±sa, ya, 0), (0, yb, ±sb)
    let ee = small(rng);
    let at = |y: f64| mul(ee, mul(add(y, -y0)?, add(y, -y1)?)?);
    let f1 = -at(ya)? / (sa * sa);
    let f3 = -at(yb)? / (sb * sb);
    mul(f1, sa * sa)?;
    mul(f3, sb * sb)?;
    let f2 = small(rng);
    let pc = [mul(ee, mul(y0, y1)?)?, 0.0, f1, mul(-ee, add(y0, y1)?)?, 0.0, ee, 0.0, f2, 0.0, f3];
    // a change of coordinates keeping the line x = z = 0: (x', z') = N (x, z), y' = y + k x
    let mut roots = vec![[0.0, y0, 0.0], [0.0, y1, 0.0], [sa, ya, 0.0], [-sa, ya, 0.0], [0.0, yb, sb], [0.0, yb, -sb]];
    let (nn, kk) = ([[1.0, small(rng)], [0.0, 1.0]], small(rng));
    // the equations in the new coordinates: x = x' − n01 z', z = z', y = y' − k x
    let t = [[1.0, 0.0, -nn[0][1]], [-kk, 1.0, kk * nn[0][1]], [0.0, 0.0, 1.0]];
    let sub = |q: &[f64; 10]| -> Option<[f64; 10]> {
        // substitute (x, y, z) = T (x', y', z') exactly: products of affine forms
        let f: [Affine; 3] = std::array::from_fn(|r| [0.0, t[r][0], t[r][1], t[r][2]]);
        let one: Affine = [1.0, 0.0, 0.0, 0.0];
        let pairs: [(usize, Affine, Affine); 10] = [
            (0, one, one),
            (1, f[0], one),
            (2, f[0], f[0]),
            (3, f[1], one),
            (4, f[0], f[1]),
            (5, f[1], f[1]),
            (6, f[2], one),
            (7, f[0], f[2]),
            (8, f[1], f[2]),
            (9, f[2], f[2]),
        ];
        let mut out = [0.0; 10];
        for (k, a, b) in pairs {
            if q[k] == 0.0 {
                continue;
            }
            let pr = product(&a, &b)?;
            out = combine(&[(1.0, &out), (q[k], &pr)])?;
        }
        Some(out)
    };
    let (pa, pb, pc) = (sub(&pa)?, sub(&pb)?, sub(&pc)?);
    for r in &mut roots {
        // x' = x + n01 z, y' = y + k x, z' = z
        *r = [add(r[0], mul(nn[0][1], r[2])?)?, add(r[1], mul(kk, r[0])?)?, r[2]];
    }
    // mix the odd equations among themselves, add an odd multiple to the even one
    let (m1, m2) = (small(rng), small(rng));
    let eqs = [
        Quadric(combine(&[(1.0, &pa), (m1, &pb)])?),
        Quadric(combine(&[(m2, &pa), (1.0, &pc)])?),
        Quadric(combine(&[(1.0, &pb)])?),
    ];
    // (m1 must keep the odd pair independent)
    if m1 == 0.0 {
        return None;
    }
    Some(Case { eqs, simple: roots, double: vec![] })
}

fn rescale(case: &mut Case, rng: &mut ChaCha8Rng) {
    // each equation by 2^k, each unknown by 2^j: coefficients over ten orders
    let s: [f64; 3] = std::array::from_fn(|_| 2f64.powi(rng.gen_range(-12..=12)));
    for e in &mut case.eqs {
        let k = 2f64.powi(rng.gen_range(-16..=16));
        let c = &mut e.0;
        let exps = fishturn_solver::planar::EXPONENTS;
        for i in 0..10 {
            let mut f = k;
            for (u, &p) in exps[i].iter().enumerate() {
                f *= s[u].powi(i32::from(p));
            }
            c[i] *= f;
        }
    }
    for r in case.simple.iter_mut().chain(case.double.iter_mut()) {
        for u in 0..3 {
            r[u] /= s[u];
        }
    }
}

/// The case of `class` drawn from `seed`.
pub fn case(class: Class, seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x3a3a_0000 ^ (class as u64) << 56);
    loop {
        let c = match class {
            Class::Mirror => mirror(&mut rng, false),
            Class::Pitchfork => mirror(&mut rng, true),
            _ => triangular(&mut rng, class),
        };
        if let Some(mut c) = c {
            if class == Class::Coefficients {
                rescale(&mut c, &mut rng);
            }
            return c;
        }
    }
}

/// Componentwise bound on the forward error of a backward-stable answer at the
/// exact root `w`: residuals of `r` (at least `64 ε`) times each equation's terms
/// there, mapped through the inverse Jacobian (first order), plus 4 ulps.
pub fn stable_error(case: &Case, w: [f64; 3], r: f64) -> [f64; 3] {
    let j: [[f64; 3]; 3] = std::array::from_fn(|i| case.eqs[i].grad(w));
    let m = nalgebra::Matrix3::from_fn(|i, k| j[i][k]);
    let Some(inv) = m.try_inverse() else { return [f64::INFINITY; 3] };
    let res: [f64; 3] = std::array::from_fn(|i| r.max(64.0 * f64::EPSILON) * case.eqs[i].magnitude(w));
    std::array::from_fn(|k| (0..3).map(|i| inv[(k, i)].abs() * res[i]).sum::<f64>() + 4.0 * f64::EPSILON * w[k].abs())
}

/// Whether the solution is exactly the case's, certified: every simple root found
/// once, within [`stable_error`] (at the residual the solver reports for it),
/// not flagged multiple; every double root found once, within `1e-6` of the case's
/// size (Newton's method stalls at the square root of the rounding error there,
/// and the refinement is checked by the flag), flagged multiple; nothing else.
pub fn check(case: &Case, sol: &Solution3) -> Result<(), String> {
    if !sol.certified() {
        return Err(format!("not certified ({:?})", sol.certificate));
    }
    let all: Vec<[f64; 3]> = case.simple.iter().chain(case.double.iter()).copied().collect();
    let size = all.iter().flatten().fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
    let mut used = vec![false; sol.roots.len()];
    for (w, double) in case.simple.iter().map(|w| (*w, false)).chain(case.double.iter().map(|w| (*w, true))) {
        let hits: Vec<usize> = (0..sol.roots.len())
            .filter(|&i| {
                let s = &sol.roots[i];
                let x = s.point();
                if double {
                    (0..3).all(|k| (x[k] - w[k]).abs() <= 1e-6 * size)
                } else {
                    let r = s.residual.iter().fold(0.0f64, |m, &v| m.max(v));
                    let tol = stable_error(case, w, r);
                    // (a zero coordinate may come back as noise far below the rounding of
                    // the others)
                    (0..3).all(|k| (x[k] - w[k]).abs() <= tol[k].max(1e-200 * size))
                }
            })
            .collect();
        // two exact roots closer than the allowed error both claim the two found near
        // them: each takes the nearest not yet taken (the count is checked by the
        // extra-root test below)
        let dist = |i: usize| {
            let x = sol.roots[i].point();
            (0..3).map(|k| (x[k] - w[k]).abs()).fold(0.0, f64::max)
        };
        let free = hits.iter().copied().filter(|&i| !used[i]).min_by(|&a, &b| dist(a).total_cmp(&dist(b)));
        match (hits.as_slice(), free) {
            (_, Some(i)) => {
                used[i] = true;
                if sol.roots[i].multiple != double {
                    return Err(format!("root {w:?}: multiple = {} (expected {double})", sol.roots[i].multiple));
                }
            }
            ([], _) => {
                let near = sol.roots.iter().map(|s| s.point()).min_by(|a, b| {
                    let d = |x: &[f64; 3]| (0..3).map(|k| (x[k] - w[k]).abs()).fold(0.0, f64::max);
                    d(a).total_cmp(&d(b))
                });
                return Err(format!(
                    "missing {w:?} (nearest found {near:?}, tolerance {:?})",
                    stable_error(case, w, 0.0)
                ));
            }
            _ => return Err(format!("{w:?} found {} times, each taken by another root", hits.len())),
        }
    }
    if let Some(i) = used.iter().position(|u| !u) {
        return Err(format!("extra root {:?}", sol.roots[i]));
    }
    Ok(())
}
