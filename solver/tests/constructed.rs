//! Constructed pairs of conics with known root sets.

mod common;

use common::{assert_roots, combo, conics_through};
use fishturn_solver::{solve, Quadratic, SolveError, Verdict};

fn q(c: [f64; 6]) -> Quadratic {
    Quadratic(c)
}

#[test]
fn four_real_points_through_chosen_points() {
    let pts = [(1.0, 2.0), (-0.5, 0.25), (3.0, -1.0), (0.1, -2.0)];
    let b = conics_through(&pts, &[]);
    let sol = solve(&combo(&b, 1.0, 0.3), &combo(&b, -0.7, 1.1)).unwrap();
    assert_roots(&sol, &pts, 1e-9);
    assert_eq!(sol.verdict, Verdict::Isolated { at_infinity: 0 });
    assert!(sol.roots.iter().all(|r| !r.multiple && r.residual[0] < 1e-14 && r.residual[1] < 1e-14));
}

#[test]
fn circle_and_hyperbola_meet_in_four_points() {
    // x² + y² = 4, xy = 1
    let sol = solve(&q([-4.0, 0.0, 1.0, 0.0, 0.0, 1.0]), &q([-1.0, 0.0, 0.0, 0.0, 1.0, 0.0])).unwrap();
    let a = ((4.0 + 12f64.sqrt()) / 2.0).sqrt();
    let b = ((4.0 - 12f64.sqrt()) / 2.0).sqrt();
    assert_roots(&sol, &[(a, 1.0 / a), (-a, -1.0 / a), (b, 1.0 / b), (-b, -1.0 / b)], 1e-12);
}

#[test]
fn two_real_roots_and_a_complex_pair() {
    // x² + y² = 1 and y = x²: x⁴ + x² - 1 = 0 has x² = (√5 - 1)/2 and a negative x²
    let sol = solve(&q([-1.0, 0.0, 1.0, 0.0, 0.0, 1.0]), &q([0.0, 0.0, 1.0, -1.0, 0.0, 0.0])).unwrap();
    let u = (5f64.sqrt() - 1.0) / 2.0;
    assert_roots(&sol, &[(u.sqrt(), u), (-u.sqrt(), u)], 1e-12);
    assert_eq!(sol.verdict, Verdict::Isolated { at_infinity: 0 });
}

#[test]
fn disjoint_circles_have_no_real_root_and_meet_at_the_circular_points() {
    let sol = solve(&q([-1.0, 0.0, 1.0, 0.0, 0.0, 1.0]), &q([8.0, -6.0, 1.0, 0.0, 0.0, 1.0])).unwrap();
    assert!(sol.roots.is_empty(), "{:?}", sol.roots);
    assert_eq!(sol.verdict, Verdict::Isolated { at_infinity: 2 });
}

#[test]
fn tangential_double_root_is_found_once_and_flagged() {
    // x² + y² = 1 and y = x² - 1: tangent at (0, -1), crossing at (±1, 0)
    let sol = solve(&q([-1.0, 0.0, 1.0, 0.0, 0.0, 1.0]), &q([-1.0, 0.0, 1.0, -1.0, 0.0, 0.0])).unwrap();
    assert_roots(&sol, &[(0.0, -1.0), (1.0, 0.0), (-1.0, 0.0)], 1e-7);
    let double = sol.roots.iter().find(|r| r.y < -0.5).unwrap();
    assert!(double.multiple && double.crossing < 1e-6, "{double:?}");
    assert!(sol.roots.iter().filter(|r| r.y > -0.5).all(|r| !r.multiple));
}

#[test]
fn two_lines_times_two_lines() {
    // (x - 1)(x + 2) = 0 and (y - 3)(y + 0.5) = 0
    let sol = solve(&q([-2.0, 1.0, 1.0, 0.0, 0.0, 0.0]), &q([-1.5, 0.0, 0.0, -2.5, 0.0, 1.0])).unwrap();
    assert_roots(&sol, &[(1.0, 3.0), (1.0, -0.5), (-2.0, 3.0), (-2.0, -0.5)], 1e-12);
}

#[test]
fn parallel_lines_meet_at_infinity() {
    // (x - 1)(x - 2) = 0 and (x - 3)(y - 1) = 0: (1, 1), (2, 1); x = 1, 2 ∥ x = 3
    let sol = solve(&q([2.0, -3.0, 1.0, 0.0, 0.0, 0.0]), &q([3.0, -1.0, 0.0, -3.0, 1.0, 0.0])).unwrap();
    assert_roots(&sol, &[(1.0, 1.0), (2.0, 1.0)], 1e-12);
    assert_eq!(sol.verdict, Verdict::Isolated { at_infinity: 2 });
    // two parallel lines in each equation: no finite solution at all
    let sol = solve(&q([2.0, -3.0, 1.0, 0.0, 0.0, 0.0]), &q([-15.0, 2.0, 1.0, 0.0, 0.0, 0.0])).unwrap();
    assert!(sol.roots.is_empty());
    assert_eq!(sol.verdict, Verdict::Isolated { at_infinity: 4 });
    // two parallel lines (degree one)
    let sol = solve(&q([1.0, 1.0, 0.0, 1.0, 0.0, 0.0]), &q([-2.0, 2.0, 0.0, 2.0, 0.0, 0.0])).unwrap();
    assert!(sol.roots.is_empty());
    assert_eq!(sol.verdict, Verdict::Isolated { at_infinity: 1 });
}

#[test]
fn a_shared_line_is_reported_with_the_isolated_point_off_it() {
    // P = (x - y)(x + 1), Q = (x - y)(y - 2)
    let p = q([0.0, 1.0, 1.0, -1.0, -1.0, 0.0]);
    let qq = q([0.0, -2.0, 0.0, 2.0, 1.0, -1.0]);
    let sol = solve(&p, &qq).unwrap();
    let Verdict::SharedLine { line } = sol.verdict else { panic!("{:?}", sol.verdict) };
    // the line x - y = 0: l0 = 0, (l1, l2) ∝ (1, -1)
    assert!(line[0].abs() < 1e-12 && (line[1] + line[2]).abs() < 1e-12, "{line:?}");
    assert_roots(&sol, &[(-1.0, 2.0)], 1e-12);
}

#[test]
fn proportional_equations_are_a_curve() {
    let p = q([-1.0, 0.5, 1.0, 0.2, -0.3, 1.0]);
    let qq = Quadratic(p.0.map(|c| -3.7 * c));
    let sol = solve(&p, &qq).unwrap();
    assert_eq!(sol.verdict, Verdict::Curve);
    assert!(sol.roots.is_empty());
    assert_eq!(solve(&p, &q([0.0; 6])).unwrap().verdict, Verdict::Curve);
    assert_eq!(solve(&q([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]), &p).unwrap().verdict, Verdict::Inconsistent);
}

#[test]
fn without_y_squared_terms_one_intersection_is_at_infinity() {
    // a5 = A5 = 0: both conics pass through the point at infinity of the y axis
    let pts = [(1.0, 2.0), (-2.0, 0.5), (0.5, -3.0)];
    let b = conics_through(&pts, &[[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]]);
    assert_eq!(b.len(), 2);
    // the null space has y² coefficients of rounding size: make them exactly zero
    let (mut p, mut qq) = (combo(&b, 1.0, 0.4), combo(&b, -0.3, 1.0));
    p.0[5] = 0.0;
    qq.0[5] = 0.0;
    let sol = solve(&p, &qq).unwrap();
    assert_roots(&sol, &pts, 1e-10);
    assert_eq!(sol.verdict, Verdict::Isolated { at_infinity: 1 });
}

#[test]
fn non_finite_input_is_an_error() {
    let good = q([1.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    assert!(matches!(
        solve(&q([f64::NAN, 0.0, 0.0, 0.0, 0.0, 1.0]), &good),
        Err(SolveError::NonFinite { equation: 0, index: 0, .. })
    ));
    assert!(matches!(
        solve(&good, &q([0.0, 0.0, f64::INFINITY, 0.0, 0.0, 1.0])),
        Err(SolveError::NonFinite { equation: 1, index: 2, .. })
    ));
}

#[test]
fn roots_spread_over_six_orders_of_magnitude() {
    let pts = [(1e-3, 2e-3), (-4e2, 1.5e-2), (2e3, -7e-1), (-3e-2, -5e1)];
    let b = conics_through(&pts, &[]);
    let sol = solve(&combo(&b, 1.0, 0.3), &combo(&b, -0.7, 1.1)).unwrap();
    assert_roots(&sol, &pts, 1e-8);
}

#[test]
fn point_conics_meet_in_their_common_point_reported_exactly() {
    // x² + y² = 0 and x² + 2y² = 0: each conic's real locus is the origin (a shared
    // point component of multiplicity four); Newton creeps towards it and stops at
    // values like 1e-308, which must come out as exactly zero
    let sol = solve(&q([0.0, 0.0, 1.0, 0.0, 0.0, 1.0]), &q([0.0, 0.0, 1.0, 0.0, 0.0, 2.0])).unwrap();
    assert_eq!(sol.roots.len(), 1, "{:?}", sol.roots);
    let r = sol.roots[0];
    assert_eq!((r.x, r.y), (0.0, 0.0), "{r:?}");
    assert!(r.multiple, "{r:?}");
    // shifted to (1, -2), the same pair keeps its single root there, to the accuracy a
    // fourfold root allows, flagged multiple: a singular point of both conics (both
    // gradients vanish there, so the crossing angle means nothing)
    let shifted = |a: f64| q([1.0 + 4.0 * a, -2.0, 1.0, 4.0 * a, 0.0, a]);
    let sol = solve(&shifted(1.0), &shifted(2.0)).unwrap();
    assert_eq!(sol.roots.len(), 1, "{:?}", sol.roots);
    let r = sol.roots[0];
    assert!((r.x - 1.0).abs() < 1e-6 && (r.y + 2.0).abs() < 1e-6, "{r:?}");
    assert!(r.multiple, "{r:?}");
    assert!(sol.certified(), "{:?}", sol.certificate);
}

#[test]
fn a_small_root_on_its_own_scale_is_not_taken_for_zero() {
    // x = 1e-200·(1 + y) and y² = 4: roots (3e-200, 2) and (-1e-200, -2); the tiny x
    // is the problem's own scale, not rounding noise
    let sol = solve(&q([-1e-200, 1.0, 0.0, -1e-200, 0.0, 0.0]), &q([-4.0, 0.0, 0.0, 0.0, 0.0, 1.0])).unwrap();
    assert_roots(&sol, &[(3e-200, 2.0), (-1e-200, -2.0)], 1e-9);
    assert!(sol.roots.iter().all(|r| r.x != 0.0), "{:?}", sol.roots);
}
