//! Cases found by the property tests or reported in issues, kept as fixed tests.

mod common;

use common::{combo, conics_through};
use fishturn_solver::{solve, Certificate, Quadratic};

/// Roots four orders of magnitude apart in both coordinates, where the eliminant
/// is ill-conditioned at every root of the resultant and each root gives four
/// candidates: 28 in all, of which a fixed list of 16 kept only the first (the root
/// at (0.025, 782.5) was silently dropped).
#[test]
fn every_candidate_is_kept_when_the_eliminant_is_ill_conditioned_everywhere() {
    let pts = [
        (0.025454970913915572, 782.5027854016436),
        (616.4166747755804, 0.01),
        (0.001, 715.293956848168),
        (557.2291518681423, 0.001),
    ];
    let b = conics_through(&pts, &[]);
    let (p, q) = (combo(&b, 0.2, 1.7793550048387494), combo(&b, 0.23526236861066868, 0.2));
    let sol = solve(&p, &q).unwrap();
    assert_eq!(sol.roots.len(), 4, "{:?}", sol.roots);
    for &(x, y) in &pts {
        let size = x.abs().max(y.abs());
        assert!(
            sol.roots.iter().any(|r| (r.x - x).abs() <= 1e-6 * (x.abs() + 1e-4 * size)
                && (r.y - y).abs() <= 1e-6 * (y.abs() + 1e-4 * size)),
            "({x}, {y}) missing: {:?}",
            sol.roots
        );
    }
}

/// The example of issue 15: exact coefficients, four exact simple roots, two of
/// them sharing ω1 = −0.00054931640625 with v = ±0.0001220703125. Both linear
/// coefficients in v cancel there, so the eliminant is 0/0 — it was judged well
/// conditioned against its own cancelled products, gave v = 2.5, and Newton's method
/// polished that onto the other root of the pair: one root was silently lost.
#[test]
fn two_roots_sharing_a_coordinate_are_both_found() {
    let p = Quadratic([
        -5.401790126313699e-13,
        -1.7298589227721095e-09,
        -1.3560056686401367e-06,
        6.548361852765083e-11,
        1.1920928955078125e-07,
        -5.960464477539063e-08,
    ]);
    let q = Quadratic([
        4.1156056340696523e-10,
        1.4365650713443756e-06,
        0.001255035400390625,
        8.381903171539307e-08,
        0.000152587890625,
        -7.62939453125e-05,
    ]);
    let expected = [
        (-0.00067138671875, -0.00054931640625),
        (-0.00067138671875, 0.00030517578125),
        (-0.00054931640625, -0.0001220703125),
        (-0.00054931640625, 0.0001220703125),
    ];
    for &(x, y) in &expected {
        assert_eq!((p.eval(x, y), q.eval(x, y)), (0.0, 0.0), "the example's roots are exact");
    }
    let sol = solve(&p, &q).unwrap();
    assert_eq!(sol.certificate, Certificate::Direct);
    assert_eq!(sol.roots.len(), 4, "{:?}", sol.roots);
    for &(x, y) in &expected {
        // within 16 ulps of the exact doubles (crossings 0.59 to 1)
        let ulps = 16.0 * f64::EPSILON;
        let r = sol.roots.iter().find(|r| (r.x - x).abs() <= ulps * x.abs() && (r.y - y).abs() <= ulps * y.abs());
        assert!(r.is_some_and(|r| !r.multiple), "({x}, {y}) missing or flagged multiple: {:?}", sol.roots);
    }
}

/// A pair that cannot be certified in floating point: two nearly proportional
/// conics, `P = A + εB` and `Q = A + 2εB + ε²C` with `ε = 2⁻³⁶` (A, B line pairs),
/// whose intersections the coefficients fix only to about 1e-5. It is reported
/// as not certified, and every root it lists is verified.
#[test]
fn a_pair_that_cannot_be_certified_is_reported_as_such() {
    let e = 2f64.powi(-36);
    let s = 1.5;
    let a = [-(1.0 + s) * 2.0, 2.0 - (1.0 + s), 1.0, 0.0, 0.0, 0.0];
    let b = [-0.5 * (1.5 + s), 0.0, 0.0, (1.5 + s) - 0.5, 0.0, 1.0];
    let c = [0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
    let p = Quadratic(std::array::from_fn(|i| a[i] + e * b[i]));
    let q = Quadratic(std::array::from_fn(|i| a[i] + 2.0 * e * b[i] + e * e * c[i]));
    let sol = solve(&p, &q).unwrap();
    assert_eq!(sol.certificate, Certificate::Uncertified, "{sol:?}");
    assert!(!sol.certified());
    assert!(!sol.roots.is_empty());
    for r in &sol.roots {
        assert!(r.residual[0] <= fishturn_solver::ACCEPT && r.residual[1] <= fishturn_solver::ACCEPT, "{r:?}");
    }
}

/// Found by the construction property at 200 000 cases: three of the four roots
/// are ill-conditioned (crossings 1e-5), so the copies Newton's method makes of each
/// differ by ~1e-10 — beyond a deduplication at rounding level, they filled the
/// list of accepted points and the fourth, well-conditioned root (crossing 0.003)
/// did not fit (reported uncertified, but missing).
#[test]
fn copies_of_ill_conditioned_roots_leave_room_for_the_others() {
    let pts = [
        (1.0, 768.9103670437989),
        (-100.0, 652.2681115699396),
        (302.5293006449148, 724.6368365529019),
        (-579.4186988396073, 862.3044510568457),
    ];
    let b = conics_through(&pts, &[]);
    let (p, q) =
        (combo(&b, 0.9108800271298426, -0.2623528358650617), combo(&b, -1.0362414937864493, 0.6388233792251451));
    let sol = solve(&p, &q).unwrap();
    assert!(sol.certified(), "{:?}", sol.certificate);
    assert_eq!(sol.roots.len(), 4, "{:?}", sol.roots);
    for &(x, y) in &pts {
        assert!(
            sol.roots
                .iter()
                .any(|r| (r.x - x).abs() <= 1e-6 * (1.0 + x.abs()) && (r.y - y).abs() <= 1e-6 * (1.0 + y.abs())),
            "({x}, {y}) missing: {:?}",
            sol.roots
        );
    }
}
