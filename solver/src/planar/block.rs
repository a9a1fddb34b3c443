//! Starts from a block-triangular structure hidden by a mix of the equations.
//!
//! Where the four coefficients of one unknown's monomials (`x_v`, `x_v²` and
//! `x_v x_w` for the two others) form a matrix of rank one across the three
//! equations, two combinations of the equations are free of `x_v`: a conic pair in
//! the other two unknowns. Its real intersections (the conic solver) lift to
//! solutions through the third equation, a quadratic in `x_v` alone at each. The
//! system is then two conics and a quadratic, as a sum or difference of equations
//! shows, while each equation on its own has every monomial: elimination in the
//! original equations loses digits to cancellation (the eliminant of a case of
//! four close pairs lost five of its eight degrees to rounding), and the
//! intersections of the conics are what Newton's method needs to reach every one
//! of a close pair.
//!
//! The combinations are rounded, so their solutions are only starts: every point
//! is proved on the original equations ([`super::bezout`]), like any other start.

use nalgebra::{Complex, Matrix3x4};

use super::polish::System;
use super::{others, LIN, QUAD};
use crate::{solve, Quadratic};
/// Second singular value of the unknown's columns (rows at unit size) below which
/// they have rank one: the rounding of a combination, not a structure of the data.
const RANK_ONE: f64 = 1e-12;

/// The real solutions of every block structure of `eqs` (none where there is none),
/// as complex starts for the Bézout proof.
pub(super) fn starts(eqs: &System) -> Vec<[Complex<f64>; 3]> {
    let mut out = Vec::new();
    for v in 0..3 {
        block(eqs, v, &mut out);
    }
    out
}

/// The solutions of the block structure in unknown `v`, if it has one.
fn block(eqs: &System, v: usize, out: &mut Vec<[Complex<f64>; 3]>) {
    let columns = [LIN[v], QUAD[v][0], QUAD[v][1], QUAD[v][2]];
    let rows: [[f64; 10]; 3] = std::array::from_fn(|i| {
        let m = eqs[i].max_abs();
        std::array::from_fn(|k| if m > 0.0 { eqs[i].0[k] / m } else { 0.0 })
    });
    let m = Matrix3x4::from_fn(|i, k| rows[i][columns[k]]);
    let svd = m.svd(true, false);
    let Some(u) = svd.u else { return };
    // singular values in descending order, with their left vectors (sorted here:
    // nalgebra documents `svd` as sorted, but its issue #1215 reports a 3 × 3 case
    // that was not)
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let s = svd.singular_values;
    let largest = s[order[0]];
    // (the largest zero: the unknown is in no equation, a verdict's case, not this)
    if largest.is_nan() || largest <= 0.0 || s[order[1]] > RANK_ONE * largest {
        return;
    }
    // two combinations free of x_v, and the equation that holds it most
    let combine = |k: usize| -> [f64; 10] {
        let c = u.column(order[k]);
        let mut q: [f64; 10] = std::array::from_fn(|j| (0..3).map(|i| c[i] * rows[i][j]).sum());
        for &j in &columns {
            q[j] = 0.0;
        }
        q
    };
    let [a, b] = [combine(1), combine(2)];
    let lead = u.column(order[0]);
    let third = (0..3).max_by(|&i, &j| lead[i].abs().total_cmp(&lead[j].abs())).unwrap_or(0);
    let [w1, w2] = others(v);
    // the conic in (x_w1, x_w2): c0 + c1 x + c2 x² + c3 y + c4 x y + c5 y²
    let conic =
        |q: &[f64; 10]| Quadratic([q[0], q[LIN[w1]], q[QUAD[w1][w1]], q[LIN[w2]], q[QUAD[w1][w2]], q[QUAD[w2][w2]]]);
    let Ok(pair) = solve(&conic(&a), &conic(&b)) else { return };
    let p = &eqs[third].0;
    for r in &pair.roots {
        let mut x = [0.0; 3];
        x[w1] = r.x;
        x[w2] = r.y;
        // the third equation in x_v: alpha x_v² + beta x_v + gamma
        let alpha = p[QUAD[v][v]];
        let beta = p[LIN[v]] + p[QUAD[v][w1]] * r.x + p[QUAD[v][w2]] * r.y;
        let mut y = x;
        y[v] = 0.0;
        let gamma = eqs[third].eval(y);
        for root in quadratic_roots(alpha, beta, gamma) {
            let mut z = x.map(Complex::from);
            z[v] = root;
            out.push(z);
        }
    }
}

/// The roots of `a x² + b x + c` (one where `a` is zero, none where all are),
/// complex where the discriminant is negative (the starts of complex solutions;
/// `crate::univariate::quadratic_roots` gives the real ones only); without
/// cancellation.
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<Complex<f64>> {
    if a == 0.0 {
        return if b == 0.0 { vec![] } else { vec![Complex::from(-c / b)] };
    }
    let d = Complex::from(b * b - 4.0 * a * c).sqrt();
    // q = -(b + sign(b) sqrt(d)) / 2, roots q / a and c / q
    let q = if b >= 0.0 { -(Complex::from(b) + d) / 2.0 } else { -(Complex::from(b) - d) / 2.0 };
    if q.norm() == 0.0 {
        return vec![Complex::from(0.0); 2];
    }
    vec![q / a, Complex::from(c) / q]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planar::Quadric;

    /// `(l0 + l·x)(m0 + m·x)` as a quadric.
    fn product(l: [f64; 4], m: [f64; 4]) -> [f64; 10] {
        let mut q = [0.0; 10];
        q[0] = l[0] * m[0];
        for r in 0..3 {
            q[LIN[r]] += l[0] * m[r + 1] + m[0] * l[r + 1];
            for s in 0..3 {
                q[QUAD[r][s]] += l[r + 1] * m[s + 1];
            }
        }
        q
    }

    /// Two conics in `(x, z)` and a quadric in all three, each a product of linear
    /// factors (the eight solutions known in closed form), mixed by `w`.
    fn mixed(w: [[f64; 3]; 3]) -> (System, Vec<[f64; 3]>) {
        let (x1, x2) = (0.5, -1.25);
        let (z1, z2, c1, c2) = (2.0, -0.75, 0.5, -1.5);
        let (y1, y2, d1, d2) = (1.5, -3.0, 0.25, 2.0);
        let a = product([-x1, 1.0, 0.0, 0.0], [-x2, 1.0, 0.0, 0.0]);
        let b = product([-z1, -c1, 0.0, 1.0], [-z2, -c2, 0.0, 1.0]);
        let c = product([-y1, 0.0, 1.0, -d1], [-y2, 0.0, 1.0, -d2]);
        let base = [a, b, c];
        let eqs = std::array::from_fn(|i| Quadric(std::array::from_fn(|k| (0..3).map(|j| w[i][j] * base[j][k]).sum())));
        let mut solutions = Vec::new();
        for x in [x1, x2] {
            for (z0, c) in [(z1, c1), (z2, c2)] {
                let z = z0 + c * x;
                for (y0, d) in [(y1, d1), (y2, d2)] {
                    solutions.push([x, y0 + d * z, z]);
                }
            }
        }
        (eqs, solutions)
    }

    #[test]
    fn a_hidden_block_structure_gives_every_solution() {
        let w = [[1.0, -0.3, 2.0], [-1.0, 0.7, -2.0], [0.5, 1.1, 0.25]];
        let (eqs, solutions) = mixed(w);
        let starts = starts(&eqs);
        for s in &solutions {
            let hit = starts.iter().any(|z| (0..3).all(|k| (z[k].re - s[k]).abs() < 1e-12 && z[k].im.abs() < 1e-12));
            assert!(hit, "solution {s:?} not among the starts {starts:?}");
        }
        // each start a solution of the original equations
        for z in &starts {
            let x = z.map(|c| c.re);
            for e in &eqs {
                assert!(e.eval(x).abs() <= 1e-12 * e.magnitude(x), "{x:?}: {}", e.eval(x));
            }
        }
    }

    #[test]
    fn no_block_structure_no_starts() {
        // the same equations, with y in the first conic too: no unknown's columns of rank one
        let w = [[1.0, -0.3, 2.0], [-1.0, 0.7, -2.0], [0.5, 1.1, 0.25]];
        let (mut eqs, _) = mixed(w);
        eqs[0].0[5] += 0.375;
        eqs[1].0[3] -= 1.5;
        assert!(starts(&eqs).is_empty());
    }
}
