//! Polishing a candidate into a root: Newton's method on the pair, the refinement
//! of a double root, zero snapping, the conditioning of a root, and the list of
//! accepted points with its merging rules.

use crate::few::Few;
use crate::{Quadratic, Root, ACCEPT};
/// Rounding floor of the relative residuals: a point within it satisfies the
/// equations as well as floating point can tell.
pub(crate) const RESIDUAL_FLOOR: f64 = 8.0 * f64::EPSILON;

/// A coordinate that is zero within rounding is reported as exactly zero: if
/// setting it to zero keeps both relative residuals within the rounding floor (and
/// no worse than the root's own), the root is moved there. Newton's method creeps
/// towards a multiple root at the origin and stops at values like 1e-308; the
/// test is relative to each equation's terms, so a root whose natural scale is
/// tiny (the problem scaled that way) keeps its value. In the balanced coordinates
/// the solver works in, only a coordinate below `1e-6` of the larger of 1 and the
/// other one is tried (the others cannot pass).
pub(crate) fn snap_zeros(p: &Quadratic, q: &Quadratic, mut r: Root) -> Root {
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

/// Crossing below which a point is nearly tangential: tried as a double root
/// ([`tangency`]), and, near a refined double root, taken as a copy of it (Newton's
/// method leaves such copies about the square root of the rounding error away, where
/// the crossing is still of that order).
pub(crate) const TANGENTIAL: f64 = 1e-4;

/// The accepted points of every candidate polished so far (duplicates merged).
#[derive(Default)]
pub(crate) struct Found {
    pub(crate) points: Few<Root, 8>,
    /// A distinct point did not fit: the set is not known complete.
    pub(crate) overflow: bool,
}

impl Found {
    /// Polish a candidate and keep it if it is a root (the better of two copies).
    pub(crate) fn polish(&mut self, p: &Quadratic, q: &Quadratic, (x0, y0): (f64, f64)) {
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

/// Whether `r` is a copy of the double root `s` that Newton's method left on the
/// sliver where nearly osculating curves stay within rounding of each other: nearly
/// tangent there (crossing below `1e-4`) and within `1e-3` of its size.
pub(crate) fn copy_of_double(s: &Root, r: &Root) -> bool {
    let size = s.x.abs().max(s.y.abs()).max(f64::MIN_POSITIVE);
    s.multiple && r.crossing < TANGENTIAL && (r.x - s.x).abs().max((r.y - s.y).abs()) <= 1e-3 * size
}

/// Whether two accepted points (balanced coordinates) are the same root: within
/// `1e-7` of their size, or `1e-6` where one is a double root (the copies Newton's
/// method leaves around a double root lie up to ~1e-8 away; the root itself is refined).
pub(crate) fn same(a: &Root, b: &Root) -> bool {
    let size = 1.0 + a.x.abs().max(b.x.abs()) + a.y.abs().max(b.y.abs());
    let tol = if a.multiple || b.multiple { 1e-6 * size } else { 1e-7 * size };
    (a.x - b.x).abs() <= tol && (a.y - b.y).abs() <= tol
}

/// Newton's method on `(P, Q)`, at most 60 steps; `None` if it leaves the finite numbers.
/// Returns the point of smallest relative residual met, with its two relative residuals.
pub(crate) fn newton(p: &Quadratic, q: &Quadratic, mut x: f64, mut y: f64) -> Option<(f64, f64, [f64; 2])> {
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
pub(crate) fn tangency(p: &Quadratic, q: &Quadratic, r: &Root) -> Option<Root> {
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
pub(crate) fn conditioning(p: &Quadratic, q: &Quadratic, x: f64, y: f64, [rp, rq]: [f64; 2]) -> Root {
    let (px, py) = p.grad(x, y);
    let (qx, qy) = q.grad(x, y);
    let norm2 = (px * px + py * py) * (qx * qx + qy * qy);
    let denominator = if norm2.is_normal() { norm2.sqrt() } else { px.hypot(py) * qx.hypot(qy) };
    let crossing = if denominator == 0.0 { 0.0 } else { ((px * qy - py * qx) / denominator).abs().min(1.0) };
    let multiple = crossing < TANGENTIAL || p.singular_at(x, y, (px, py)) || q.singular_at(x, y, (qx, qy));
    Root { x, y, residual: [rp, rq], crossing, multiple }
}
