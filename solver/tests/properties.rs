//! Property tests: conic pairs built through known real points across many
//! magnitudes, invariance under scaling, and agreement with brute-force
//! multistart Newton on random pairs.

mod common;

use common::{combo, conics_through};
use fishturn_solver::{solve, Quadratic};
use proptest::prelude::*;

fn magnitude() -> impl Strategy<Value = f64> {
    (prop::bool::ANY, -3.0f64..3.0, 1.0f64..9.99).prop_map(|(neg, e, m)| {
        if neg {
            -m * 10f64.powf(e.floor())
        } else {
            m * 10f64.powf(e.floor())
        }
    })
}

fn point() -> impl Strategy<Value = (f64, f64)> {
    (magnitude(), magnitude())
}

fn well_separated(p: &[(f64, f64)]) -> bool {
    // distinct, and no three (nearly) collinear in the scaled sense
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d = ((p[i].0 - p[j].0) / (1.0 + p[i].0.abs().max(p[j].0.abs()))).abs()
                + ((p[i].1 - p[j].1) / (1.0 + p[i].1.abs().max(p[j].1.abs()))).abs();
            if d < 1e-2 {
                return false;
            }
            for k in j + 1..p.len() {
                let (a, b, c) = (p[i], p[j], p[k]);
                let cross = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
                let scale = ((b.0 - a.0).hypot(b.1 - a.1)) * ((c.0 - a.0).hypot(c.1 - a.1));
                if cross.abs() < 1e-2 * scale {
                    return false;
                }
            }
        }
    }
    true
}

fn matches(found: &[(f64, f64)], want: &[(f64, f64)], tol: f64) -> Result<(), String> {
    matches_within(found, want, &vec![0.0; want.len()], tol)
}

/// As [`matches`], with an absolute allowance `slack[i]` per coordinate of `want[i]`.
fn matches_within(found: &[(f64, f64)], want: &[(f64, f64)], slack: &[f64], tol: f64) -> Result<(), String> {
    // per coordinate relative, except for a coordinate 1e4 times smaller than the
    // other one, whose error is measured against 1e-4 of the point's size
    let close = |a: (f64, f64), b: (f64, f64), slack: f64| {
        let size = b.0.abs().max(b.1.abs());
        (a.0 - b.0).abs() <= tol * (b.0.abs() + 1e-4 * size) + slack
            && (a.1 - b.1).abs() <= tol * (b.1.abs() + 1e-4 * size) + slack
    };
    for (w, &sl) in want.iter().zip(slack) {
        if !found.iter().any(|f| close(*f, *w, sl)) {
            return Err(format!("missing {w:?} (allowance {sl:e}) in {found:?}"));
        }
    }
    for f in found {
        if !want.iter().zip(slack).any(|(w, &sl)| close(*f, *w, sl)) {
            return Err(format!("extra {f:?}; want {want:?}"));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES_OVERRIDE").ok().and_then(|s| s.parse().ok()).unwrap_or(20_000), max_global_rejects: 200_000, ..ProptestConfig::default() })]

    #[test]
    fn every_constructed_root_is_found_and_nothing_else(
        pts in prop::collection::vec(point(), 4),
        s in 0.2f64..2.0, t in -2.0f64..2.0, u in -2.0f64..2.0, w in 0.2f64..2.0,
    ) {
        prop_assume!(well_separated(&pts));
        prop_assume!((s * w - t * u).abs() > 0.1);
        let b = conics_through(&pts, &[]);
        let (p, q) = (combo(&b, s, t), combo(&b, u, w));
        // the construction itself must be accurate for the points to be the roots
        prop_assume!(pts.iter().all(|&(x, y)| p.eval(x, y).abs() < 1e-12 * p.magnitude(x, y) && q.eval(x, y).abs() < 1e-12 * q.magnitude(x, y)));
        let sol = solve(&p, &q).unwrap();
        let found: Vec<(f64, f64)> = sol.roots.iter().map(|r| (r.x, r.y)).collect();
        // the constructed conics pass through the points only to the accuracy of the
        // SVD (relative residual r ≤ 1e-12): where the curves cross at a small angle c
        // the true roots lie up to ~r/c of the point's size away from the points
        let slack: Vec<f64> = pts
            .iter()
            .map(|&(x, y)| {
                let d = fishturn_solver::describe(&p, &q, x, y);
                10.0 * d.residual[0].max(d.residual[1]) / d.crossing.max(1e-12) * x.abs().max(y.abs())
            })
            .collect();
        matches_within(&found, &pts, &slack, 1e-6).map_err(TestCaseError::fail)?;
        prop_assert!(sol.certified(), "not certified: {:?}", sol);
    }

    #[test]
    fn scaling_the_equations_and_the_unknowns_changes_nothing(
        pts in prop::collection::vec(point(), 4),
        kp in -12i32..12, kq in -12i32..12, ex in -4i32..4, ey in -4i32..4,
    ) {
        prop_assume!(well_separated(&pts));
        let b = conics_through(&pts, &[]);
        let (p, q) = (combo(&b, 1.0, 0.37), combo(&b, -0.61, 1.0));
        let base = solve(&p, &q).unwrap();
        let (fp, fq) = (10f64.powi(kp), 10f64.powi(kq));
        let (sx, sy) = (10f64.powi(ex), 10f64.powi(ey));
        // x = sx X, y = sy Y: coefficients of the equations in (X, Y)
        let tr = |e: &Quadratic, f: f64| {
            let c = &e.0;
            Quadratic([f * c[0], f * c[1] * sx, f * c[2] * sx * sx, f * c[3] * sy, f * c[4] * sx * sy, f * c[5] * sy * sy])
        };
        let scaled = solve(&tr(&p, fp), &tr(&q, fq)).unwrap();
        prop_assert_eq!(base.roots.len(), scaled.roots.len());
        let back: Vec<(f64, f64)> = scaled.roots.iter().map(|r| (r.x * sx, r.y * sy)).collect();
        let orig: Vec<(f64, f64)> = base.roots.iter().map(|r| (r.x, r.y)).collect();
        // agreement to rounding, amplified by the root's conditioning (1/crossing)
        let worst_crossing = base.roots.iter().map(|r| r.crossing).fold(1.0, f64::min).max(1e-6);
        matches(&back, &orig, 1e-9 / worst_crossing).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn agrees_with_brute_force_multistart_newton(c in prop::collection::vec(-1.0f64..1.0, 12)) {
        let p = Quadratic([c[0], c[1], c[2], c[3], c[4], c[5]]);
        let q = Quadratic([c[6], c[7], c[8], c[9], c[10], c[11]]);
        let sol = solve(&p, &q).unwrap();
        for r in &sol.roots {
            prop_assert!(r.residual[0] < 1e-9 && r.residual[1] < 1e-9);
        }
        // brute force: Newton from a grid of starts
        let starts = [-30.0, -5.0, -2.0, -1.0, -0.5, -0.1, 0.0, 0.1, 0.5, 1.0, 2.0, 5.0, 30.0];
        for &x0 in &starts {
            for &y0 in &starts {
                let (mut x, mut y) = (x0, y0);
                for _ in 0..100 {
                    let (fp, fq) = (p.eval(x, y), q.eval(x, y));
                    let (px, py) = p.grad(x, y);
                    let (qx, qy) = q.grad(x, y);
                    let det = px * qy - py * qx;
                    if det == 0.0 || !det.is_finite() { break; }
                    x -= (fp * qy - py * fq) / det;
                    y -= (px * fq - fp * qx) / det;
                    if !(x.is_finite() && y.is_finite()) || x.abs() > 1e8 || y.abs() > 1e8 { break; }
                }
                if !(x.is_finite() && y.is_finite()) { continue; }
                let res = (p.eval(x, y).abs() / p.magnitude(x, y)).max(q.eval(x, y).abs() / q.magnitude(x, y));
                let r = fishturn_solver::describe(&p, &q, x, y);
                if res < 1e-13 && r.crossing > 1e-3 {
                    let hit = sol.roots.iter().any(|s| (s.x - x).abs() <= 1e-6 * (1.0 + x.abs()) && (s.y - y).abs() <= 1e-6 * (1.0 + y.abs()));
                    prop_assert!(hit, "brute force found ({x}, {y}) (residual {res:e}); solver found {:?}", sol.roots);
                }
            }
        }
    }
}
