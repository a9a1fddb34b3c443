//! Steady turns from the generated coefficients.

use fishturn::coefficients::{coefficients, Coefficients};
use fishturn::gait;
use fishturn::turns::{gait_turns, stability, steady_turns, Direction, Stability};

const DEG: f64 = std::f64::consts::PI / 180.0;

fn rigid_at(theta_b: f64) -> Coefficients {
    let g = gait::find("rigid").unwrap();
    let mut v = g.preset("tan2010-sim").unwrap();
    v[g.index("theta_b").unwrap()] = theta_b;
    coefficients(g, &v)
}

#[test]
fn the_rigid_tails_forward_turn_tightens_with_bias() {
    let mut last = f64::INFINITY;
    for deg in (2..=40).step_by(2) {
        let c = rigid_at(deg as f64 * DEG);
        let report = steady_turns(&c, 1.0, None).unwrap();
        let forward: Vec<_> = report.roots.iter().filter(|t| t.physical).collect();
        assert_eq!(forward.len(), 1, "bias {deg}°: {:?}", report.roots);
        let t = forward[0];
        let r = t.radius.unwrap().abs();
        assert!(r < last, "bias {deg}°: |R| = {r} does not decrease (previous {last})");
        assert_eq!(t.direction, Direction::TowardBias);
        assert_eq!(t.stability, Stability::Stable);
        assert!(t.residual < 1e-14);
        // it is a root of both balance equations
        assert!(c.force(t.omega1, t.v).abs() < 1e-15 && c.moment(t.omega1, t.v).abs() < 1e-15);
        last = r;
    }
}

#[test]
fn zero_bias_gives_straight_swimming_at_the_lighthill_speed() {
    let c = rigid_at(0.0);
    let report = steady_turns(&c, 0.0, None).unwrap();
    // the moment equation factors as ω1 (A1 + A4 v) = 0: on ω1 = 0 the force balance gives v = ±U
    let u = (-c.a[0] / c.a[5]).sqrt();
    let straight: Vec<_> = report.roots.iter().filter(|t| t.direction == Direction::Straight).collect();
    assert_eq!(straight.len(), 2, "{:?}", report.roots);
    assert!(straight
        .iter()
        .any(|t| t.physical && (t.v - u).abs() < 1e-14 * u && t.radius.is_none() && t.period.is_none()));
    assert!(straight.iter().any(|t| !t.physical && (t.v + u).abs() < 1e-14 * u));
    // the other factor, v = -A1/A4, meets the force conic where a0 + a2 ω² + a5 v² = 0
    let vs = -c.big_a[1] / c.big_a[4];
    let w2 = -(c.a[0] + c.a[5] * vs * vs) / c.a[2];
    let spinning: Vec<_> = report.roots.iter().filter(|t| t.direction != Direction::Straight).collect();
    if w2 > 0.0 {
        assert_eq!(spinning.len(), 2, "{:?}", report.roots);
    } else {
        assert!(spinning.is_empty(), "{:?}", report.roots);
    }
}

#[test]
fn zero_bias_spinning_solutions_are_reported_and_classified() {
    // a longer, faster tail on a light, undamped body: the spinning branch v = -A1/A4 is real
    let g = gait::find("rigid").unwrap();
    let mut v = g.preset("tan2010-sim").unwrap();
    for (k, x) in [("theta_b", 0.0), ("theta_0", 40.0 * DEG), ("gamma", 2.5e-3), ("Cd", 0.5)] {
        v[g.index(k).unwrap()] = x;
    }
    let c = coefficients(g, &v);
    let report = steady_turns(&c, 0.0, None).unwrap();
    let vs = -c.big_a[1] / c.big_a[4];
    let w2 = -(c.a[0] + c.a[5] * vs * vs) / c.a[2];
    assert!(w2 > 0.0, "the test point should have real spinning solutions");
    let spinning: Vec<_> = report.roots.iter().filter(|t| t.direction != Direction::Straight).collect();
    assert_eq!(spinning.len(), 2, "{:?}", report.roots);
    for t in spinning {
        assert!((t.omega1.abs() - w2.sqrt()).abs() < 1e-12 * w2.sqrt() && (t.v - vs).abs() < 1e-12 * vs.abs());
        assert_eq!(t.stability, stability(&c, t.omega1, t.v));
    }
}

#[test]
fn stability_classes_follow_the_jacobian() {
    // F = -v + 1 - ω², G = -ω: at (0, 1) J = [[-1, 0], [0, -1]]: stable
    let c = Coefficients { a: [1.0, 0.0, -1.0, -1.0, 0.0, 0.0], big_a: [0.0, -1.0, 0.0, 0.0, 0.0, 0.0] };
    assert_eq!(stability(&c, 0.0, 1.0), Stability::Stable);
    let neg = Coefficients { a: c.a.map(|x| -x), big_a: c.big_a.map(|x| -x) };
    assert_eq!(stability(&neg, 0.0, 1.0), Stability::Unstable);
    let saddle = Coefficients { a: c.a, big_a: neg.big_a };
    assert_eq!(stability(&saddle, 0.0, 1.0), Stability::Saddle);
    // J = [[-1, 1], [-3, 1]]: det = 2 > 0, mixed diagonal
    let mixed = Coefficients { a: [0.0, 1.0, 0.0, -1.0, 0.0, 0.0], big_a: [0.0, 1.0, 0.0, -3.0, 0.0, 0.0] };
    assert_eq!(stability(&mixed, 0.0, 0.0), Stability::DependsOnInertia);
}

#[test]
fn output_names_are_the_serialised_names() {
    use Direction::*;
    use Stability::*;
    for d in [Straight, TowardBias, AwayFromBias, Ccw, Cw] {
        assert_eq!(serde_json::to_value(d).unwrap(), d.as_str(), "{d:?}");
    }
    for s in [Stable, Unstable, Saddle, DependsOnInertia, Marginal] {
        assert_eq!(serde_json::to_value(s).unwrap(), s.as_str(), "{s:?}");
    }
}

/// Every point of every built-in gait's declared parameter box gets a certified
/// root list (500 random points per gait), and so does every point straddling a
/// fold of the rigid tail, where two roots meet in a double root: the parameter of
/// the fold found by bisection to the last bit, then points at relative offsets
/// down to 1e-15 on either side.
#[test]
fn roots_are_certified_complete_over_the_boxes_and_through_a_fold() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
    for g in gait::gaits() {
        // (the gait fin solves its fin at every point: 25 points, those where the fin
        // has a periodic response — a fin of 1 kPa is refused before any work)
        let points = if g.name == "fin" { 25 } else { 500 };
        for _ in 0..points {
            let v: Vec<f64> = g.parameters.iter().map(|p| rng.gen_range(p.min..=p.max)).collect();
            if fishturn::Model::paper(g).check_shape(&v).is_err() {
                continue;
            }
            let report = gait_turns(g, &v).unwrap();
            assert!(report.certified, "{} at {v:?}: {}", g.name, report.certificate);
        }
    }
    // the fold of the tan2010-sim rigid tail between 30° (two roots) and 40° (four)
    let count = |theta: f64| steady_turns(&rigid_at(theta), 1.0, None).unwrap().roots.len();
    let (mut lo, mut hi) = (30.0 * DEG, 40.0 * DEG);
    assert_eq!((count(lo), count(hi)), (2, 4));
    loop {
        let m = 0.5 * (lo + hi);
        if m <= lo || m >= hi {
            break;
        }
        if count(m) == 2 {
            lo = m;
        } else {
            hi = m;
        }
    }
    let mut certificates = std::collections::BTreeSet::new();
    for k in -2000i32..=2000 {
        let offset = f64::from(k.signum()) * 10f64.powf(-15.0 + 9.0 * f64::from(k.abs()) / 2000.0);
        let theta = lo * (1.0 + if k == 0 { 0.0 } else { offset });
        let report = steady_turns(&rigid_at(theta), 1.0, None).unwrap();
        assert!(report.certified, "θb = {theta:e} (fold at {lo:e}): {}", report.table());
        certificates.insert(report.certificate);
    }
    // at the fold the first elimination alone does not settle it
    assert!(certificates.len() > 1, "{certificates:?}");
}
