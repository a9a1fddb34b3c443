//! Conic pairs whose real intersections are known exactly.
//!
//! Every point coordinate is a short dyadic number (a few mantissa bits times a
//! power of two) and every coefficient is computed with operations that are
//! checked to be exact (an FMA for products, TwoSum for sums): a case whose
//! construction would round is rejected and drawn again. So the constructed
//! points are exactly the real intersections of the two conics as stored — the
//! expected answer is exact, not a construction accurate to 1e-12.
//!
//! Both conics are members of one pencil through the points:
//!
//! * four simple points `A, B, C, D`: the pencil of `L_AB·L_CD` and `L_AC·L_BD`
//!   (`L_XY` the line through `X` and `Y`); two distinct members meet exactly in
//!   the four points;
//! * a tangential (double) point `A` with tangent line `T`, and simple points `B, C`:
//!   the pencil of `T·L_BC` and `L_AB·L_AC`; every member is tangent to `T` at `A`.
//!
//! Classes ([`Class`]) reproduce the situations in which roots were lost: shared
//! coordinates, magnitudes from 1e-4 to 1e3 within a case, coefficients spanning
//! ten orders of magnitude, tangential double roots with simple ones, and the
//! mirror-symmetric structure of a zero-bias gait.

#![allow(dead_code)]

use fishturn_solver::{describe, Quadratic, Solution};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A family of constructed cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Four points with coordinates from 1e-3 to 1e3.
    General,
    /// Two points share a coordinate (equal ω1 or equal v), or two pairs do, or a grid;
    /// magnitudes from ~1e-5 to ~1e2.
    Shared,
    /// One coordinate near 1e-4, the other up to 1e3 (or each coordinate on its own scale).
    Spread,
    /// Fish-like roots (|ω1| from 1e-3 to 1e3, v from 1e-2 to 1) and each equation scaled
    /// so that its coefficients span about 1e-13 to 1e-3.
    Coefficients,
    /// One tangential double root and two simple ones, with shared coordinates and
    /// spread magnitudes mixed in.
    Tangent,
    /// The zero-bias structure: `(0, v1), (0, v2), (w, v3), (−w, v3)`.
    Mirror,
    /// The zero-bias structure with the unknowns swapped, `(v1, 0), (v2, 0), (v3, w),
    /// (v3, −w)`: the straight solutions on the `x`-axis, where the closed form for a
    /// conic through the `y`-axis (a fish's moment at zero bias) does not apply, so
    /// that the general elimination, with its fallbacks, meets the structure.
    Transposed,
}

/// Every class, in order.
pub const CLASSES: [Class; 7] = [
    Class::General,
    Class::Shared,
    Class::Spread,
    Class::Coefficients,
    Class::Tangent,
    Class::Mirror,
    Class::Transposed,
];

impl Class {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Class::General => "general",
            Class::Shared => "shared",
            Class::Spread => "spread",
            Class::Coefficients => "coefficients",
            Class::Tangent => "tangent",
            Class::Mirror => "mirror",
            Class::Transposed => "transposed",
        }
    }
}

/// A constructed pair with its exact real intersections.
#[derive(Debug, Clone)]
pub struct Case {
    /// First conic.
    pub p: Quadratic,
    /// Second conic.
    pub q: Quadratic,
    /// Transversal intersections.
    pub simple: Vec<(f64, f64)>,
    /// Tangential (double) intersections.
    pub tangent: Vec<(f64, f64)>,
}

fn mul(a: f64, b: f64) -> Option<f64> {
    let p = a * b;
    let underflow = p == 0.0 && a != 0.0 && b != 0.0;
    (p.is_finite() && !underflow && (p == 0.0 || p.is_normal()) && a.mul_add(b, -p) == 0.0).then_some(p)
}

fn add(a: f64, b: f64) -> Option<f64> {
    // TwoSum: the rounding error of a + b, exactly
    let s = a + b;
    let bv = s - a;
    let err = (a - (s - bv)) + (b - bv);
    (s.is_finite() && err == 0.0).then_some(s)
}

/// `[l0, l1, l2]` of the line `l0 + l1 x + l2 y = 0` through two points.
fn line(a: (f64, f64), b: (f64, f64)) -> Option<[f64; 3]> {
    let l0 = add(mul(b.0, a.1)?, -mul(a.0, b.1)?)?;
    Some([l0, add(b.1, -a.1)?, add(a.0, -b.0)?])
}

/// The line through `a` with direction `d`.
fn line_along(a: (f64, f64), d: (f64, f64)) -> Option<[f64; 3]> {
    // d_y (x − a_x) − d_x (y − a_y)
    Some([add(mul(d.0, a.1)?, -mul(d.1, a.0)?)?, d.1, -d.0])
}

fn product(l: [f64; 3], m: [f64; 3]) -> Option<[f64; 6]> {
    Some([
        mul(l[0], m[0])?,
        add(mul(l[0], m[1])?, mul(l[1], m[0])?)?,
        mul(l[1], m[1])?,
        add(mul(l[0], m[2])?, mul(l[2], m[0])?)?,
        add(mul(l[1], m[2])?, mul(l[2], m[1])?)?,
        mul(l[2], m[2])?,
    ])
}

fn combine(s: f64, a: &[f64; 6], t: f64, b: &[f64; 6]) -> Option<Quadratic> {
    let mut c = [0.0; 6];
    for k in 0..6 {
        c[k] = add(mul(s, a[k])?, mul(t, b[k])?)?;
    }
    Some(Quadratic(c))
}

/// `±m·2^e` with `m` an integer of at most `bits` bits.
fn dyadic(rng: &mut ChaCha8Rng, e: std::ops::RangeInclusive<i32>, bits: u32) -> f64 {
    let m = rng.gen_range(1..(1u64 << bits)) as f64;
    let x = m * 2f64.powi(rng.gen_range(e));
    if rng.gen_bool(0.5) {
        -x
    } else {
        x
    }
}

fn bits(rng: &mut ChaCha8Rng) -> u32 {
    rng.gen_range(1..=5)
}

/// Pencil weights: short dyadic numbers.
fn weight(rng: &mut ChaCha8Rng) -> f64 {
    const W: [f64; 12] = [1.0, -1.0, 0.5, -0.5, 0.75, -0.75, 1.25, -1.5, 2.0, -3.0, 0.375, 0.0];
    W[rng.gen_range(0..W.len())]
}

/// Sine of the smaller angle at `a` of the triangle `a, b, c` (0: collinear).
fn turn(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    let (u, v) = ((b.0 - a.0, b.1 - a.1), (c.0 - a.0, c.1 - a.1));
    (u.0 * v.1 - u.1 * v.0).abs() / (u.0.hypot(u.1) * v.0.hypot(v.1))
}

/// Power of two near the largest modulus (1 if all are zero).
fn axis_scale(xs: impl Iterator<Item = f64>) -> f64 {
    let m = xs.fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 {
        1.0
    } else {
        2f64.powi(m.log2().round() as i32)
    }
}

/// At the tangential point `w` of `p` and `q` (coordinates as given): the
/// difference of the two curves' curvatures there times the distance of `w` from
/// the origin, `|κ_P − κ_Q|·|w|` (0: osculating; `None` at a singular point of
/// either conic, where there is no tangent to compare).
pub fn curvature_gap(p: &Quadratic, q: &Quadratic, w: (f64, f64)) -> Option<f64> {
    let (gp, gq) = (p.grad(w.0, w.1), q.grad(w.0, w.1));
    let (n, m) = (gp.0.hypot(gp.1), gq.0.hypot(gq.1));
    let size = |c: &[f64; 6]| c.iter().fold(0.0f64, |a, x| a.max(x.abs())) * (1.0 + w.0.abs() + w.1.abs());
    if n <= 1e-9 * size(&p.0) || m <= 1e-9 * size(&q.0) {
        return None;
    }
    let (nx, ny) = (gp.0 / n, gp.1 / n);
    let (dx, dy) = (-ny, nx);
    // curvature of e = 0 along the common tangent: dᵀ H d / (∇e · n)
    let kappa = |e: &Quadratic, g: (f64, f64)| {
        let c = &e.0;
        (2.0 * c[2] * dx * dx + 2.0 * c[4] * dx * dy + 2.0 * c[5] * dy * dy) / (g.0 * nx + g.1 * ny)
    };
    Some((kappa(p, gp) - kappa(q, gq)).abs() * w.0.hypot(w.1))
}

/// How far from the exact double root `w` (scaled frame) a backward-stable answer
/// may lie: the half-length of the sliver on which both curves stay within
/// residuals of `64 ε` of their terms, `√(2·64ε·max(M/|∇|)/Δκ)` with `M` the size of
/// an equation's terms, `∇` its gradient and `Δκ` the curvature difference there.
/// `None` at a singular point of either conic (a line pair through the point),
/// where the double root is regular for the refinement.
fn double_root_error(p: &Quadratic, q: &Quadratic, w: (f64, f64)) -> Option<f64> {
    let gap = curvature_gap(p, q, w)? / w.0.hypot(w.1);
    let ratio = |e: &Quadratic| {
        let (gx, gy) = e.grad(w.0, w.1);
        e.magnitude(w.0, w.1) / gx.hypot(gy)
    };
    Some((2.0 * 64.0 * f64::EPSILON * ratio(p).max(ratio(q)) / gap).sqrt())
}

impl Case {
    /// Every expected point.
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.simple.iter().chain(&self.tangent).copied().collect()
    }

    /// Powers of two near the largest |x| and |y| of the expected points.
    pub fn scales(&self) -> (f64, f64) {
        let pts = self.points();
        (axis_scale(pts.iter().map(|p| p.0)), axis_scale(pts.iter().map(|p| p.1)))
    }

    /// The conics in coordinates scaled by [`Case::scales`] (`x = sx X`, `y = sy Y`):
    /// the frame in which distances and crossing angles are judged.
    fn scaled(&self) -> (Quadratic, Quadratic, f64, f64) {
        let (sx, sy) = self.scales();
        let sc = |e: &Quadratic| {
            let c = &e.0;
            let q = Quadratic([c[0], c[1] * sx, c[2] * sx * sx, c[3] * sy, c[4] * sx * sy, c[5] * sy * sy]);
            let m = q.0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            Quadratic(q.0.map(|x| x / m))
        };
        (sc(&self.p), sc(&self.q), sx, sy)
    }

    /// Whether the case is fit for exact checking: points separated and not
    /// (nearly) collinear in the scaled frame, simple points transversal there.
    fn well_posed(&self) -> bool {
        let (p, q, sx, sy) = self.scaled();
        let pts: Vec<(f64, f64)> = self.points().iter().map(|&(x, y)| (x / sx, y / sy)).collect();
        for i in 0..pts.len() {
            for j in i + 1..pts.len() {
                if (pts[i].0 - pts[j].0).abs().max((pts[i].1 - pts[j].1).abs()) < 1e-3 {
                    return false;
                }
                for k in j + 1..pts.len() {
                    if turn(pts[i], pts[j], pts[k]) < 1e-3
                        || turn(pts[j], pts[k], pts[i]) < 1e-3
                        || turn(pts[k], pts[i], pts[j]) < 1e-3
                    {
                        return false;
                    }
                }
            }
        }
        // simple points transversal, and determined to 1e-10 of their size by
        // backward-stable answers (nearly proportional conics are not)
        let n = self.simple.len();
        pts[..n].iter().all(|&(x, y)| describe(&p, &q, x, y).crossing > 1e-3)
            && self.simple.iter().all(|&w| {
                let (ex, ey) = stable_error(self, w);
                let size = (w.0 / sx).abs().max((w.1 / sy).abs());
                ex / sx <= 1e-10 * size && ey / sy <= 1e-10 * size
            })
            // and double roots of a second-order contact, located to 1e-4 of their
            // size (nearly osculating curves stay within rounding over a long sliver)
            && pts[n..].iter().all(|&w| double_root_error(&p, &q, w).is_none_or(|e| e <= 1e-4 * w.0.abs().max(w.1.abs())))
    }

    /// The tolerance `(x, y)` on a tangential point `w` (caller's units): the double
    /// root's error bound (`double_root_error`, times 4) but at most `1e-9` of its size
    /// — the refinement does better than the bound (measured: 2e-11 at worst in 10⁵
    /// cases), and Newton's method alone, stalling near 1e-8, must not pass — and at
    /// least `1e-12`; `1e-9` at a singular point of either conic.
    fn tangent_tolerance(&self, w: (f64, f64)) -> (f64, f64) {
        let (p, q, sx, sy) = self.scaled();
        let ws = (w.0 / sx, w.1 / sy);
        let size = ws.0.abs().max(ws.1.abs());
        let tol = double_root_error(&p, &q, ws).map_or(1e-9 * size, |e| (4.0 * e).clamp(1e-12 * size, 1e-9 * size));
        (tol * sx, tol * sy)
    }
}

/// Two distinct members of the pencil of `e` and `f`.
fn members(rng: &mut ChaCha8Rng, e: &[f64; 6], f: &[f64; 6]) -> Option<(Quadratic, Quadratic)> {
    let (s1, t1, s2, t2) = (weight(rng), weight(rng), weight(rng), weight(rng));
    let det = s1 * t2 - s2 * t1;
    if det.abs() < 0.2 * (s1.abs().max(t1.abs()) * s2.abs().max(t2.abs())) || det == 0.0 {
        return None;
    }
    Some((combine(s1, e, t1, f)?, combine(s2, e, t2, f)?))
}

fn four_point_case(rng: &mut ChaCha8Rng, pts: [(f64, f64); 4]) -> Option<Case> {
    let [a, b, c, d] = pts;
    let e = product(line(a, b)?, line(c, d)?)?;
    let f = product(line(a, c)?, line(b, d)?)?;
    let (p, q) = members(rng, &e, &f)?;
    Some(Case { p, q, simple: pts.to_vec(), tangent: vec![] })
}

fn tangent_case(rng: &mut ChaCha8Rng, a: (f64, f64), dir: (f64, f64), b: (f64, f64), c: (f64, f64)) -> Option<Case> {
    let t = line_along(a, dir)?;
    // the tangent line must not pass through B or C
    let on_t = |x: (f64, f64)| t[0] + t[1] * x.0 + t[2] * x.1;
    if on_t(b) == 0.0 || on_t(c) == 0.0 || turn(a, (a.0 + dir.0, a.1 + dir.1), b) < 1e-3 {
        return None;
    }
    let e = product(t, line(b, c)?)?;
    let f = product(line(a, b)?, line(a, c)?)?;
    let (p, q) = members(rng, &e, &f)?;
    // a member with no T·L_BC part is the line pair through A, singular there: the
    // contact is then not a tangency of order two; keep both parts present
    if (0..6).all(|k| p.0[k] == 0.0 || q.0[k] == 0.0) {
        return None;
    }
    Some(Case { p, q, simple: vec![b, c], tangent: vec![a] })
}

/// Scale both equations by powers of two so that each one's largest coefficient
/// is near `2^target` (exact).
fn rescale(case: &mut Case, rng: &mut ChaCha8Rng, target: std::ops::RangeInclusive<i32>) {
    for e in [&mut case.p, &mut case.q] {
        let m = e.0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let k = rng.gen_range(target.clone()) - m.log2().round() as i32;
        e.0 = e.0.map(|x| x * 2f64.powi(k));
    }
}

fn draw(class: Class, rng: &mut ChaCha8Rng) -> Option<Case> {
    let v = |rng: &mut ChaCha8Rng, e: std::ops::RangeInclusive<i32>| {
        let b = bits(rng);
        dyadic(rng, e, b)
    };
    match class {
        Class::General => {
            let mut pts = [(0.0, 0.0); 4];
            for p in &mut pts {
                *p = (v(rng, -10..=10), v(rng, -10..=10));
            }
            four_point_case(rng, pts)
        }
        Class::Shared => {
            let e = if rng.gen_bool(0.5) { -16..=-10 } else { -6..=6 };
            let mut c = [0.0; 8];
            for x in &mut c {
                *x = v(rng, e.clone());
            }
            let pts = match rng.gen_range(0..5) {
                // two pairs share ω1 (the example)
                0 => [(c[0], c[1]), (c[0], c[2]), (c[3], c[4]), (c[3], c[5])],
                // a grid: every coordinate shared
                1 => [(c[0], c[1]), (c[0], c[2]), (c[3], c[1]), (c[3], c[2])],
                // one pair shares ω1, the other v
                2 => [(c[0], c[1]), (c[0], c[2]), (c[3], c[4]), (c[5], c[4])],
                // two pairs share v
                3 => [(c[0], c[1]), (c[2], c[1]), (c[3], c[4]), (c[5], c[4])],
                // one pair shares ω1
                _ => [(c[0], c[1]), (c[0], c[2]), (c[3], c[4]), (c[5], c[6])],
            };
            four_point_case(rng, pts)
        }
        Class::Spread => {
            let mut pts = [(0.0, 0.0); 4];
            let mode = rng.gen_range(0..3);
            for p in &mut pts {
                *p = match mode {
                    0 => (v(rng, -14..=-10), v(rng, -7..=10)),
                    1 => (v(rng, -7..=10), v(rng, -14..=-10)),
                    _ => (v(rng, -14..=10), v(rng, -14..=10)),
                };
            }
            if rng.gen_bool(0.3) {
                // and a shared coordinate
                pts[1].0 = pts[0].0;
            }
            four_point_case(rng, pts)
        }
        Class::Coefficients => {
            let mut pts = [(0.0, 0.0); 4];
            for p in &mut pts {
                *p = (v(rng, -10..=10), v(rng, -7..=0));
            }
            if rng.gen_bool(0.3) {
                pts[2].1 = pts[3].1;
            }
            let mut case = four_point_case(rng, pts)?;
            rescale(&mut case, rng, -12..=-8);
            Some(case)
        }
        Class::Tangent => {
            let e = match rng.gen_range(0..3) {
                0 => -6..=6,
                1 => -14..=-8,
                _ => -14..=10,
            };
            let a = (v(rng, e.clone()), v(rng, e.clone()));
            let mut b = (v(rng, e.clone()), v(rng, e.clone()));
            let c = (v(rng, e.clone()), v(rng, e.clone()));
            match rng.gen_range(0..4) {
                0 => b.0 = a.0,
                1 => b.1 = a.1,
                _ => {}
            }
            let dir = if rng.gen_bool(0.2) { (1.0, 0.0) } else { (v(rng, -3..=3), v(rng, -3..=3)) };
            let mut case = tangent_case(rng, a, dir, b, c)?;
            if rng.gen_bool(0.3) {
                rescale(&mut case, rng, -12..=-8);
            }
            Some(case)
        }
        Class::Mirror => {
            let e = if rng.gen_bool(0.5) { -12..=-6 } else { -6..=6 };
            let (v1, v2, v3, w) = (v(rng, e.clone()), v(rng, e.clone()), v(rng, e.clone()), v(rng, e));
            four_point_case(rng, [(0.0, v1), (0.0, v2), (w, v3), (-w, v3)])
        }
        Class::Transposed => {
            let e = if rng.gen_bool(0.5) { -12..=-6 } else { -6..=6 };
            let (v1, v2, v3, w) = (v(rng, e.clone()), v(rng, e.clone()), v(rng, e.clone()), v(rng, e));
            four_point_case(rng, [(v1, 0.0), (v2, 0.0), (v3, w), (v3, -w)])
        }
    }
}

/// The case of `class` drawn from `seed` (deterministic; draws again until the
/// construction is exact and well posed).
pub fn case(class: Class, seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (class as u64) << 56);
    for _ in 0..100_000 {
        if let Some(c) = draw(class, &mut rng) {
            if c.well_posed() {
                return c;
            }
        }
    }
    panic!("no exact {class:?} case from seed {seed}");
}

/// Componentwise bound on the forward error of a backward-stable answer at the
/// exact simple root `w`: residuals of `64 ε` times each equation's terms there,
/// mapped through the inverse Jacobian (first order).
pub fn stable_error(case: &Case, w: (f64, f64)) -> (f64, f64) {
    let (p, q) = (&case.p, &case.q);
    let ((px, py), (qx, qy)) = (p.grad(w.0, w.1), q.grad(w.0, w.1));
    let det = px * qy - py * qx;
    let (mp, mq) = (64.0 * f64::EPSILON * p.magnitude(w.0, w.1), 64.0 * f64::EPSILON * q.magnitude(w.0, w.1));
    // J⁻¹ = [[qy, −py], [−qx, px]] / det
    ((qy.abs() * mp + py.abs() * mq) / det.abs(), (qx.abs() * mp + px.abs() * mq) / det.abs())
}

/// Whether the solution is exactly the case's root set, certified: every simple
/// point found once, not flagged multiple, within [`stable_error`] (plus 4 ulps);
/// every tangential point found once, flagged multiple, within the error a
/// backward-stable answer allows there (`Case::tangent_tolerance`); nothing else.
pub fn check(case: &Case, sol: &Solution) -> Result<(), String> {
    if !sol.certified() {
        return Err(format!("not certified ({:?})", sol.certificate));
    }
    let tolerance = |w: (f64, f64), tangential: bool| {
        if tangential {
            case.tangent_tolerance(w)
        } else {
            let (ex, ey) = stable_error(case, w);
            (ex + 4.0 * f64::EPSILON * w.0.abs(), ey + 4.0 * f64::EPSILON * w.1.abs())
        }
    };
    let mut used = vec![false; sol.roots.len()];
    for (&w, tangential) in case.simple.iter().map(|w| (w, false)).chain(case.tangent.iter().map(|w| (w, true))) {
        let (tx, ty) = tolerance(w, tangential);
        let hits: Vec<usize> = (0..sol.roots.len())
            .filter(|&i| (sol.roots[i].x - w.0).abs() <= tx && (sol.roots[i].y - w.1).abs() <= ty)
            .collect();
        match hits.as_slice() {
            [i] => {
                used[*i] = true;
                if sol.roots[*i].multiple != tangential {
                    return Err(format!("root {w:?}: multiple = {} (expected {tangential})", sol.roots[*i].multiple));
                }
            }
            [] => return Err(format!("missing {w:?} (tangential: {tangential}; tolerance {tx:e}, {ty:e})")),
            _ => return Err(format!("{w:?} found {} times", hits.len())),
        }
    }
    if let Some(i) = used.iter().position(|u| !u) {
        return Err(format!("extra root {:?}", sol.roots[i]));
    }
    Ok(())
}
