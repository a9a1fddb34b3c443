//! Helpers for the solver tests: conics through chosen points.

#![allow(dead_code)]

use fishturn_solver::{Quadratic, Solution};
use nalgebra::DMatrix;

/// Monomials 1, x, x², y, xy, y² at a point.
pub fn row(x: f64, y: f64) -> [f64; 6] {
    [1.0, x, x * x, y, x * y, y * y]
}

/// A basis of the conics through the given points (and satisfying the extra
/// linear constraints), from the null space of the constraint matrix.
pub fn conics_through(points: &[(f64, f64)], extra: &[[f64; 6]]) -> Vec<[f64; 6]> {
    // scale each row to unit norm for conditioning
    let mut rows: Vec<[f64; 6]> = points.iter().map(|&(x, y)| row(x, y)).collect();
    rows.extend_from_slice(extra);
    let m = DMatrix::from_fn(6, 6, |i, j| {
        if i < rows.len() {
            let n = rows[i].iter().map(|v| v * v).sum::<f64>().sqrt();
            rows[i][j] / n
        } else {
            0.0
        }
    });
    let svd = m.svd(false, true);
    let vt = svd.v_t.expect("v_t");
    let k = 6 - rows.len();
    // the smallest singular values' right vectors span the null space
    let mut idx: Vec<usize> = (0..6).collect();
    idx.sort_by(|&a, &b| svd.singular_values[a].partial_cmp(&svd.singular_values[b]).unwrap());
    idx[..k].iter().map(|&i| [vt[(i, 0)], vt[(i, 1)], vt[(i, 2)], vt[(i, 3)], vt[(i, 4)], vt[(i, 5)]]).collect()
}

/// A combination `s·b0 + t·b1` of two basis conics.
pub fn combo(b: &[[f64; 6]], s: f64, t: f64) -> Quadratic {
    let mut c = [0.0; 6];
    for k in 0..6 {
        c[k] = s * b[0][k] + t * b[1][k];
    }
    Quadratic(c)
}

/// Whether the solution's roots are exactly `expected` (each within `tol` relative).
pub fn assert_roots(sol: &Solution, expected: &[(f64, f64)], tol: f64) {
    let found: Vec<(f64, f64)> = sol.roots.iter().map(|r| (r.x, r.y)).collect();
    let close = |a: (f64, f64), b: (f64, f64)| {
        (a.0 - b.0).abs() <= tol * (1.0 + b.0.abs()) && (a.1 - b.1).abs() <= tol * (1.0 + b.1.abs())
    };
    for e in expected {
        assert!(found.iter().any(|f| close(*f, *e)), "root {e:?} not found; found {found:?}");
    }
    for f in &found {
        assert!(expected.iter().any(|e| close(*f, *e)), "extra root {f:?}; expected {expected:?}");
    }
}

pub mod exact;
pub mod exact3;
