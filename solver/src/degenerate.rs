//! The degenerate cases solved in closed form: two lines, proportional
//! equations, a shared line.

use crate::polish::{describe, newton};
use crate::univariate::quadratic_roots;
use crate::{Certificate, Quadratic, Root, Solution, Verdict, ACCEPT};
/// Two lines.
pub(crate) fn lines(p: &Quadratic, q: &Quadratic) -> Solution {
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

pub(crate) fn proportional(p: &Quadratic, q: &Quadratic) -> bool {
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

/// `R ≡ 0` without proportional equations: the conics share a line. Find it,
/// divide it out of both, and intersect the remaining lines.
pub(crate) fn shared_line(p: &Quadratic, q: &Quadratic) -> Solution {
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
pub(crate) fn along(e: &Quadratic, x0: f64, y0: f64, dx: f64, dy: f64) -> (f64, f64, f64) {
    let c = &e.0;
    let c0 = e.eval(x0, y0);
    let (gx, gy) = e.grad(x0, y0);
    let c1 = gx * dx + gy * dy;
    let c2 = c[2] * dx * dx + c[4] * dx * dy + c[5] * dy * dy;
    (c0, c1, c2)
}

/// The sum of products `Σ a_i·b_i·c_i` in double-double arithmetic (each product of
/// three doubles to about 1e-32 of itself), rounded.
fn dot3(terms: &[(f64, f64, f64)]) -> f64 {
    use twofloat::TwoFloat;
    let mut s = TwoFloat::from(0.0);
    for &(a, b, c) in terms {
        s += TwoFloat::from(a) * TwoFloat::from(b) * TwoFloat::from(c);
    }
    s.hi() + s.lo()
}

/// A conic through the `y`-axis (`c0 = c3 = c5 = 0`: `Q = x·ℓ(x, y)`, as a fish's
/// moment at zero bias is `ω1·(A1 + A4 v)`) meets the other conic on the axis and on
/// the line `ℓ = 0`: both are quadratics in one unknown, their coefficients exact in
/// double-double, so the roots on each are found on their own however close the two
/// lines' roots come (a pitchfork: a mirror pair born from a root on the axis).
/// `None` where neither conic has the form, or one of the lines lies on the other
/// conic (a common component: the general path says so), or either is empty (`ℓ`
/// constant).
pub(crate) fn through_axis(p: &Quadratic, q: &Quadratic) -> Option<Solution> {
    let on_axis = |e: &Quadratic| e.0[0] == 0.0 && e.0[3] == 0.0 && e.0[5] == 0.0;
    let (other, axis) = if on_axis(q) {
        (p, q)
    } else if on_axis(p) {
        (q, p)
    } else {
        return None;
    };
    let [_, c1, c2, _, c4, _] = axis.0;
    let [p0, p1, p2, p3, p4, p5] = other.0;
    if c1 == 0.0 && c2 == 0.0 && c4 == 0.0 {
        return None;
    }
    let mut pts: Vec<(f64, f64)> = Vec::new();
    let mut finite = 0usize;
    // on the axis x = 0: p0 + p3 y + p5 y²
    if p0 == 0.0 && p3 == 0.0 && p5 == 0.0 {
        return None;
    }
    finite += if p5 != 0.0 { 2 } else { usize::from(p3 != 0.0) };
    for y in roots_of(p5, p3, p0) {
        pts.push((0.0, y));
    }
    // on ℓ = c1 + c2 x + c4 y = 0
    if c4 != 0.0 {
        // c4² P(x, −(c1 + c2 x)/c4) = k0 + k1 x + k2 x²
        let k0 = dot3(&[(p0, c4, c4), (-p3, c4, c1), (p5, c1, c1)]);
        let k1 = dot3(&[(p1, c4, c4), (-p3, c4, c2), (-p4, c4, c1), (2.0 * p5, c1, c2)]);
        let k2 = dot3(&[(p2, c4, c4), (-p4, c4, c2), (p5, c2, c2)]);
        if k0 == 0.0 && k1 == 0.0 && k2 == 0.0 {
            return None;
        }
        finite += if k2 != 0.0 { 2 } else { usize::from(k1 != 0.0) };
        for x in roots_of(k2, k1, k0) {
            // y on the line, the product in double-double
            let y = -(c1 + c2 * x) / c4;
            pts.push((x, y));
        }
    } else if c2 != 0.0 {
        // ℓ = c1 + c2 x: the line x = −c1/c2; c2² P = k0 + k1 y + k2 y²
        let k0 = dot3(&[(p0, c2, c2), (-p1, c1, c2), (p2, c1, c1)]);
        let k1 = dot3(&[(p3, c2, c2), (-p4, c1, c2)]);
        let k2 = p5 * c2 * c2;
        if k0 == 0.0 && k1 == 0.0 && k2 == 0.0 {
            return None;
        }
        finite += if k2 != 0.0 { 2 } else { usize::from(k1 != 0.0) };
        let x = -c1 / c2;
        for y in roots_of(k2, k1, k0) {
            pts.push((x, y));
        }
    } else {
        // ℓ a non-zero constant: Q = c1 x, the axis alone (degree one)
        let roots = pts.iter().map(|&(x, y)| Root { multiple: false, ..describe(p, q, x, y) }).collect();
        let at_infinity = (p.degree() * q.degree()).saturating_sub(finite);
        return Some(Solution { roots, verdict: Verdict::Isolated { at_infinity }, certificate: Certificate::Direct });
    }
    // a root of both lines (where they cross, on the other conic) is found twice: a
    // double root
    let mut roots: Vec<Root> = Vec::new();
    for (x, y) in pts {
        let r = describe(p, q, x, y);
        match roots.iter_mut().find(|s| s.x == x && s.y == y) {
            Some(s) => s.multiple = true,
            None => roots.push(Root { multiple: r.multiple && r.crossing == 0.0, ..r }),
        }
    }
    let at_infinity = (p.degree() * q.degree()).saturating_sub(finite);
    Some(Solution { roots, verdict: Verdict::Isolated { at_infinity }, certificate: Certificate::Direct })
}

/// The real roots of `a t² + b t + c` (`a` may be zero), each polished by one Newton
/// step with the value in double-double; a double root once.
fn roots_of(a: f64, b: f64, c: f64) -> Vec<f64> {
    use twofloat::TwoFloat;
    let polish = |t: f64| {
        let v = TwoFloat::from(c) + (TwoFloat::from(b) + TwoFloat::from(a) * TwoFloat::from(t)) * TwoFloat::from(t);
        let d = b + 2.0 * a * t;
        if d != 0.0 {
            t - (v.hi() + v.lo()) / d
        } else {
            t
        }
    };
    if a == 0.0 {
        return if b != 0.0 { vec![polish(-c / b)] } else { Vec::new() };
    }
    // the discriminant in double-double: a pair born from a double root is told apart
    let disc = {
        let (ta, tb, tc) = (TwoFloat::from(a), TwoFloat::from(b), TwoFloat::from(c));
        let d = tb * tb - TwoFloat::from(4.0) * ta * tc;
        d.hi() + d.lo()
    };
    if disc < 0.0 {
        return Vec::new();
    }
    if disc == 0.0 {
        return vec![-b / (2.0 * a)];
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let mut out = if q == 0.0 { vec![0.0] } else { vec![polish(q / a), polish(c / q)] };
    out.dedup();
    out
}
