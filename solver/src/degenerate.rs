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
