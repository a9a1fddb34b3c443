//! Polishing a candidate into a root of three quadrics: Newton's method, the
//! refinement of a double root, zero snapping, conditioning, and the list of
//! accepted points with the conic solver's merging rules.

use super::{Quadric, Root3};
use crate::few::Few;
use crate::polish::{RESIDUAL_FLOOR, TANGENTIAL};
use crate::ACCEPT;

pub(crate) type System = [Quadric; 3];

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// `m⁻¹ b` by the adjugate (Cramer's rule); `None` if `m` is singular.
pub(crate) fn solve_3x3(m: &[[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = det3(m);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let mut out = [0.0; 3];
    for (j, o) in out.iter_mut().enumerate() {
        let mut mj = *m;
        for i in 0..3 {
            mj[i][j] = b[i];
        }
        *o = det3(&mj) / det;
    }
    out.iter().all(|x| x.is_finite()).then_some(out)
}

fn relative_residuals(eqs: &System, x: [f64; 3]) -> [f64; 3] {
    [eqs[0].relative_residual(x), eqs[1].relative_residual(x), eqs[2].relative_residual(x)]
}

fn worst(r: &[f64; 3]) -> f64 {
    r[0].max(r[1]).max(r[2])
}

/// Newton's method on the three equations, at most 60 steps; `None` if it leaves the
/// finite numbers. Returns the point of smallest relative residual met, with its
/// relative residuals.
pub(crate) fn newton3(eqs: &System, mut x: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
    let mut best = (x, f64::INFINITY, [f64::INFINITY; 3]);
    let mut stalled = 0;
    for step in 0..=60 {
        let f = [eqs[0].eval(x), eqs[1].eval(x), eqs[2].eval(x)];
        let residual: [f64; 3] = std::array::from_fn(|i| f[i].abs() / eqs[i].magnitude(x).max(f64::MIN_POSITIVE));
        let rel = worst(&residual);
        if rel < best.1 {
            best = (x, rel, residual);
            stalled = 0;
        } else {
            stalled += 1;
        }
        if rel <= 4.0 * f64::EPSILON || (stalled >= 3 && best.1 < 1e-8) || !rel.is_finite() || step == 60 {
            break;
        }
        let j = [eqs[0].grad(x), eqs[1].grad(x), eqs[2].grad(x)];
        let Some(d) = solve_3x3(&j, f) else { break };
        for k in 0..3 {
            x[k] -= d[k];
        }
    }
    best.0.iter().all(|v| v.is_finite()).then_some((best.0, best.2))
}

/// Whether the gradient `g` of `e` at `x` vanishes within `1e-6` of its terms: a
/// singular point of the surface (a cone's vertex, a crossing of two planes).
fn singular_at(e: &Quadric, [x, y, z]: [f64; 3], g: [f64; 3]) -> bool {
    let c = &e.0;
    let s = [
        c[1].abs() + (2.0 * c[2] * x).abs() + (c[4] * y).abs() + (c[7] * z).abs(),
        c[3].abs() + (c[4] * x).abs() + (2.0 * c[5] * y).abs() + (c[8] * z).abs(),
        c[6].abs() + (c[7] * x).abs() + (c[8] * y).abs() + (2.0 * c[9] * z).abs(),
    ];
    (0..3).all(|k| g[k].abs() <= 1e-6 * s[k])
}

/// Residuals and conditioning of a point, in the coordinates given; `multiple` is
/// the local test alone (conditioning below `1e-4`, or a singular point of a surface).
pub fn describe3(eqs: &[Quadric; 3], x: [f64; 3]) -> Root3 {
    conditioning(eqs, x, relative_residuals(eqs, x))
}

fn conditioning(eqs: &System, x: [f64; 3], residual: [f64; 3]) -> Root3 {
    let g = [eqs[0].grad(x), eqs[1].grad(x), eqs[2].grad(x)];
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let n = [norm(&g[0]), norm(&g[1]), norm(&g[2])];
    let conditioning = if n.iter().all(|&v| v > 0.0 && v.is_finite()) {
        let unit: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| g[i][k] / n[i]));
        det3(&unit).abs().min(1.0)
    } else {
        0.0
    };
    let multiple = conditioning < TANGENTIAL || (0..3).any(|i| singular_at(&eqs[i], x, g[i]));
    Root3 { x: x[0], y: x[1], z: x[2], residual, conditioning, multiple }
}

/// A coordinate that is zero within rounding is reported as exactly zero (as for
/// the conics): one below `1e-6` of the larger of 1 and the others is tried, where
/// the point with it zero is a root to rounding — but only where the coordinate is
/// rounding noise: below `1e-15` of the others, or sent towards zero (by a factor of
/// a thousand) by Newton's method with double-double residuals. A root just off the
/// plane (a mirror pair `1e-10` from the straight solution of a fish near a
/// pitchfork) keeps its coordinate, where the residual alone would have moved it
/// onto its neighbour. The small coordinates are tried together first: on the line
/// where two vanish (straight swimming) neither can be snapped alone, each odd
/// equation's terms all carrying one of them.
fn snap_zeros(eqs: &System, mut r: Root3) -> Root3 {
    let x = r.point();
    let others = |a: usize| (0..3).filter(|&k| k != a).map(|k| x[k].abs()).fold(1.0f64, f64::max);
    let small: Vec<usize> = (0..3).filter(|&a| x[a] != 0.0 && x[a].abs() <= 1e-6 * others(a)).collect();
    if small.is_empty() {
        return r;
    }
    let noise = |a: usize| x[a].abs() <= 1e-15 * others(a);
    let refined = if small.iter().all(|&a| noise(a)) { x } else { super::bezout::refine_real(eqs, x) };
    let zero = |a: usize| noise(a) || refined[a].abs() <= 1e-3 * x[a].abs();
    let accept = |r: &Root3, y: [f64; 3]| {
        let w = worst(&relative_residuals(eqs, y));
        w <= RESIDUAL_FLOOR && w <= worst(&r.residual).max(RESIDUAL_FLOOR)
    };
    if small.len() > 1 && small.iter().all(|&a| zero(a)) {
        let mut y = x;
        for &a in &small {
            y[a] = 0.0;
        }
        if accept(&r, y) {
            return describe3(eqs, y);
        }
    }
    for &axis in &small {
        if !zero(axis) {
            continue;
        }
        let mut y = r.point();
        y[axis] = 0.0;
        if accept(&r, y) {
            r = describe3(eqs, y);
        }
    }
    r
}

/// A double root near `r`: Gauss–Newton on `P₁, P₂, P₃` and `D = det J`, each
/// relative to the size of its terms (a regular system at a double root, which
/// locates it to full accuracy). Returns it if `D` is below `1e-8` of its terms
/// there, the residuals are no worse than `r`'s (or the rounding floor), and it lies
/// within `1e-4` of `r`'s size; `None` where the surfaces cross (a simple root).
pub(crate) fn tangency3(eqs: &System, r: &Root3) -> Option<Root3> {
    let x0 = r.point();
    let allowed = (4.0 * worst(&r.residual)).max(RESIDUAL_FLOOR);
    let h = [eqs[0].hessian(), eqs[1].hessian(), eqs[2].hessian()];
    // D, its gradient and the size of its terms at x
    let jacobian = |x: [f64; 3]| {
        let g = [eqs[0].grad(x), eqs[1].grad(x), eqs[2].grad(x)];
        let d = det3(&g);
        let mut dd = [0.0; 3];
        for (k, ddk) in dd.iter_mut().enumerate() {
            for i in 0..3 {
                let mut m = g;
                m[i] = [h[i][0][k], h[i][1][k], h[i][2][k]];
                *ddk += det3(&m);
            }
        }
        let a: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| g[i][k].abs()));
        let sd = (a[0][0] * (a[1][1] * a[2][2] + a[1][2] * a[2][1])
            + a[0][1] * (a[1][0] * a[2][2] + a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] + a[1][1] * a[2][0]))
            .max(f64::MIN_POSITIVE);
        (g, d, dd, sd)
    };
    let mut x = x0;
    for _ in 0..40 {
        let (g, d, dd, sd) = jacobian(x);
        let mut rows = [[0.0; 4]; 4];
        for i in 0..3 {
            let s = 1.0 / eqs[i].magnitude(x).max(f64::MIN_POSITIVE);
            rows[i] = [eqs[i].eval(x) * s, g[i][0] * s, g[i][1] * s, g[i][2] * s];
        }
        rows[3] = [d / sd, dd[0] / sd, dd[1] / sd, dd[2] / sd];
        // normal equations of the least-squares step
        let mut a = [[0.0; 3]; 3];
        let mut b = [0.0; 3];
        for row in &rows {
            for i in 0..3 {
                b[i] += row[i + 1] * row[0];
                for j in 0..3 {
                    a[i][j] += row[i + 1] * row[j + 1];
                }
            }
        }
        let Some(step) = solve_3x3(&a, b) else { break };
        for k in 0..3 {
            x[k] -= step[k];
        }
        let size = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if step.iter().all(|s| s.abs() <= 1e-15 * size) {
            break;
        }
    }
    if !x.iter().all(|v| v.is_finite()) {
        return None;
    }
    let t = describe3(eqs, x);
    let (_, d, _, sd) = jacobian(x);
    let size = x0.iter().fold(f64::MIN_POSITIVE, |m, v| m.max(v.abs()));
    let close = (0..3).all(|k| (x[k] - x0[k]).abs() <= 1e-4 * size);
    (t.residual.iter().all(|&r| r <= allowed) && d.abs() <= 1e-8 * sd && close).then_some(t)
}

/// The solution proved alone in the ball of radius `r` (max norm) about `x`,
/// polished: Newton's method and zero snapping where they stay in the ball, else
/// the centre. Never merged with another or refined to a double root (the proof
/// says it is simple and distinct from every other proved one), so a pair of close
/// solutions stays two.
pub(crate) fn polish_in_ball(eqs: &System, x: [f64; 3], r: f64) -> Root3 {
    let inside = |y: [f64; 3]| (0..3).all(|k| (y[k] - x[k]).abs() <= r);
    let mut best = describe3(eqs, x);
    if let Some((y, residual)) = newton3(eqs, x) {
        if inside(y) && worst(&residual) <= worst(&best.residual) {
            best = conditioning(eqs, y, residual);
        }
    }
    let snapped = snap_zeros(eqs, best);
    let root = if inside(snapped.point()) { snapped } else { best };
    Root3 { multiple: false, ..root }
}

/// Whether two accepted points (balanced coordinates) are the same root: within
/// `1e-7` of their size, or `1e-6` where one is a double root.
pub(crate) fn same3(a: &Root3, b: &Root3) -> bool {
    let (pa, pb) = (a.point(), b.point());
    let size = 1.0 + (0..3).map(|k| pa[k].abs().max(pb[k].abs())).sum::<f64>();
    let tol = if a.multiple || b.multiple { 1e-6 * size } else { 1e-7 * size };
    (0..3).all(|k| (pa[k] - pb[k]).abs() <= tol)
}

/// Whether `r` is a copy of the double root `s` that Newton's method left nearby:
/// nearly singular there and within `1e-3` of its size.
pub(crate) fn copy_of_double3(s: &Root3, r: &Root3) -> bool {
    let (ps, pr) = (s.point(), r.point());
    let size = ps.iter().fold(f64::MIN_POSITIVE, |m, v| m.max(v.abs()));
    s.multiple && r.conditioning < TANGENTIAL && (0..3).all(|k| (pr[k] - ps[k]).abs() <= 1e-3 * size)
}

/// The accepted points of every candidate polished so far (duplicates merged).
#[derive(Default)]
pub(crate) struct Found3 {
    pub(crate) points: Few<Root3, 16>,
    /// A distinct point did not fit: the set is not known complete.
    pub(crate) overflow: bool,
    /// Nearly singular points at which no double root was found ([`tangency3`]):
    /// the refinement is not tried again from within rounding of them (a cluster's
    /// candidates meet one point hundreds of times; a full list only forgets).
    simple: Few<[f64; 3], 8>,
}

impl Found3 {
    /// Polish a candidate and keep it if it is a root (the better of two copies).
    pub(crate) fn polish(&mut self, eqs: &System, x0: [f64; 3]) {
        let Some((x, residual)) = newton3(eqs, x0) else {
            return;
        };
        let mut r = conditioning(eqs, x, residual);
        if worst(&r.residual) > ACCEPT {
            return;
        }
        if r.multiple {
            // a copy of a double root already found is dropped below whatever its
            // refinement gives (the refined point is within 1e-4 of this one)
            if self.points.as_slice().iter().any(|s| s.multiple && copy_of_double3(s, &r)) {
                return;
            }
            let x = r.point();
            let size = 1.0 + x.iter().map(|v| v.abs()).sum::<f64>();
            let near = |y: &[f64; 3]| (0..3).all(|k| (x[k] - y[k]).abs() <= 1e-9 * size);
            let refined = if self.simple.as_slice().iter().any(near) {
                None
            } else {
                let t = tangency3(eqs, &r);
                if t.is_none() {
                    self.simple.try_push(x);
                }
                t
            };
            r = match refined {
                Some(t) => Root3 { multiple: true, ..t },
                None => Root3 { multiple: false, ..r },
            };
        }
        let r = snap_zeros(eqs, r);
        let n = self.points.len;
        let points = &mut self.points.items[..n];
        if let Some(s) = points.iter_mut().find(|s| !s.multiple && !r.multiple && same3(s, &r)) {
            if worst(&r.residual) < worst(&s.residual) {
                *s = r;
            }
            return;
        }
        if points.iter().any(|s| s.multiple && (same3(s, &r) || copy_of_double3(s, &r))) {
            return;
        }
        if r.multiple {
            let mut kept = 0;
            for i in 0..n {
                let s = self.points.items[i];
                if !(same3(&s, &r) || copy_of_double3(&r, &s)) {
                    self.points.items[kept] = s;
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
