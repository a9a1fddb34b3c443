//! `fishturn::track` on synthetic arcs: exact circles, noise (coverage of the
//! reported standard error), outliers, straight lines, and the simulator's own
//! trajectory.

#[path = "support/random.rs"]
mod random;
use fishturn::track::{track, HeadingZero, Loss, Options, Trajectory};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use random::gauss;

/// `n` points of a turn of radius `r` (signed: > 0 counter-clockwise) centred at
/// `(cx, cy)`, sweeping `arc` radians in `duration` seconds, with noise `sigma`.
fn arc(r: f64, centre: [f64; 2], arc: f64, duration: f64, n: usize, sigma: f64, rng: &mut ChaCha8Rng) -> Trajectory {
    let w = arc / duration * r.signum();
    let mut traj = Trajectory::default();
    let mut heading = Vec::new();
    for i in 0..n {
        let t = duration * i as f64 / (n - 1) as f64;
        let a = 0.3 + w * t;
        traj.t.push(t);
        traj.x.push(centre[0] + r.abs() * a.cos() + sigma * gauss(rng));
        traj.y.push(centre[1] + r.abs() * a.sin() + sigma * gauss(rng));
        heading.push(a + r.signum() * std::f64::consts::FRAC_PI_2);
    }
    traj.heading = Some(heading);
    traj
}

#[test]
fn exact_circles_are_recovered_on_any_arc() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for frac in [0.05, 0.2, 0.5, 1.0, 2.5] {
        for r in [0.3, -0.3, 2.0, -40.0] {
            let mut traj = arc(r, [1.0, -2.0], frac * std::f64::consts::TAU, 30.0, 200, 0.0, &mut rng);
            let with_heading = track(&traj, &Options::default()).unwrap();
            traj.heading = None;
            let swept = track(&traj, &Options::default()).unwrap();
            for (rep, name) in [(&with_heading, "heading"), (&swept, "swept")] {
                assert!(!rep.straight, "{frac} {r} {name}");
                let rr = rep.radius.unwrap();
                assert!(((rr - r) / r).abs() < 1e-9, "{frac} {r} {name}: R {rr}");
                let c = rep.centre.unwrap();
                assert!((c[0] - 1.0).abs() < 1e-9 * r.abs() && (c[1] + 2.0).abs() < 1e-9 * r.abs(), "{c:?}");
                let w = frac * std::f64::consts::TAU / 30.0 * r.signum();
                assert!(((rep.omega1 - w) / w).abs() < 1e-9, "{frac} {r} {name}: omega1 {}", rep.omega1);
                assert!(((rep.period.unwrap() - 30.0 / frac) / (30.0 / frac)).abs() < 1e-9);
            }
            assert_eq!(with_heading.rate_from, "heading");
            assert_eq!(swept.rate_from, "swept_angle");
        }
    }
}

/// Over many noise seeds about 68 % of the radii fall within one reported
/// standard error of the truth, on short arcs (5 % of the circle) as on whole
/// circles: 400 seeds give a binomial spread of 2.3 %, the bounds [0.60, 0.76]
/// are 3.5 spreads wide.
#[test]
fn the_standard_error_of_the_radius_covers_the_truth() {
    for (frac, sigma) in [(0.05, 2e-4), (0.25, 2e-3), (1.0, 5e-3)] {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut inside, mut n) = (0, 0);
        for _ in 0..400 {
            let mut traj = arc(0.5, [0.2, 0.1], frac * std::f64::consts::TAU, 40.0, 120, sigma, &mut rng);
            traj.heading = None;
            let rep = track(&traj, &Options::default()).unwrap();
            assert!(!rep.straight, "arc {frac}: reported straight ({}σ)", rep.curvature_sigma);
            n += 1;
            inside += usize::from((rep.radius.unwrap() - 0.5).abs() <= rep.se_radius.unwrap());
        }
        let cover = inside as f64 / n as f64;
        assert!((0.60..=0.76).contains(&cover), "arc {frac}, noise {sigma}: coverage {cover}");
    }
}

#[test]
fn a_robust_loss_resists_outliers() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut traj = arc(0.5, [0.0, 0.0], 1.5, 30.0, 200, 1e-3, &mut rng);
    traj.heading = None;
    // 10 % of the points thrown 5 cm off
    for i in (0..200).step_by(10) {
        traj.x[i] += 0.05;
        traj.y[i] -= 0.03;
    }
    let plain = track(&traj, &Options::default()).unwrap();
    for loss in [Loss::Huber, Loss::Cauchy] {
        let rep = track(&traj, &Options { skip: 0.0, loss, ..Options::default() }).unwrap();
        let err = (rep.radius.unwrap() - 0.5).abs();
        assert!(err < 4.0 * rep.se_radius.unwrap() && err < 0.01, "{loss:?}: R {:?} ± {:?}", rep.radius, rep.se_radius);
        assert!(err < (plain.radius.unwrap() - 0.5).abs() / 3.0, "{loss:?} no better than plain least squares");
        assert!(rep.outliers >= 15, "{loss:?}: {} outliers", rep.outliers);
    }
}

#[test]
fn straight_paths_are_reported_as_straight() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut straight = 0;
    for _ in 0..100 {
        let mut traj = Trajectory::default();
        for i in 0..150 {
            let t = i as f64 * 0.2;
            traj.t.push(t);
            traj.x.push(0.05 * t + 2e-3 * gauss(&mut rng));
            traj.y.push(1.0 - 0.02 * t + 2e-3 * gauss(&mut rng));
        }
        let rep = track(&traj, &Options::default()).unwrap();
        if rep.straight {
            straight += 1;
            assert!(rep.radius.is_none() && rep.period.is_none());
            let v = 0.05f64.hypot(0.02);
            assert!((rep.speed - v).abs() < 5.0 * rep.se_speed + 1e-12, "speed {} ± {}", rep.speed, rep.se_speed);
        }
    }
    // a 3σ test: almost all noise-only paths pass as straight
    assert!(straight >= 97, "{straight} of 100 straight paths reported straight");
    // and a gentle turn well above the noise is not
    let mut traj = arc(20.0, [0.0, 0.0], 0.1, 30.0, 150, 2e-3, &mut rng);
    traj.heading = None;
    let rep = track(&traj, &Options::default()).unwrap();
    assert!(!rep.straight && rep.curvature_sigma > 3.0, "{rep:?}");
}

#[test]
fn skip_drops_the_transient_and_too_few_points_are_refused() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut traj = arc(0.5, [0.0, 0.0], 3.0, 30.0, 100, 0.0, &mut rng);
    // a start-up transient far off the circle
    for i in 0..20 {
        traj.x[i] += 0.3;
    }
    traj.heading = None;
    let rep = track(&traj, &Options { skip: 6.1, ..Options::default() }).unwrap();
    assert_eq!(rep.points, 79);
    assert!((rep.radius.unwrap() - 0.5).abs() < 1e-9);
    assert!(track(&traj, &Options { skip: 29.8, ..Options::default() }).is_err());
}

/// A turn whose body axis is turned by `beta` from its velocity (towards x′:
/// the heading is the velocity's direction plus beta), the heading measured from
/// the x-axis with noise `sigma_h`, the positions with noise `sigma`.
fn drifting(r: f64, beta: f64, sigma: f64, sigma_h: f64, rng: &mut ChaCha8Rng) -> Trajectory {
    let mut traj = arc(r, [0.4, -0.2], 1.2 * std::f64::consts::TAU, 60.0, 240, sigma, rng);
    let h = traj.heading.take().unwrap();
    traj.heading = Some(h.iter().map(|a| a + beta + sigma_h * gauss(rng)).collect());
    traj
}

#[test]
fn the_drift_angle_is_recovered_with_its_sign_and_side() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for (r, beta) in [(0.5, 0.15), (0.5, -0.15), (-0.8, 0.1), (-0.8, -0.25)] {
        let traj = drifting(r, beta, 0.0, 0.0, &mut rng);
        let opts = Options { heading_zero: HeadingZero::X, ..Options::default() };
        let d = track(&traj, &opts).unwrap().drift.expect("a heading gives the drift angle");
        assert!((d.mean - beta).abs() < 1e-9, "R {r}, beta {beta}: {d:?}");
        // into the turn when the heading is turned from the velocity towards the centre
        assert_eq!(d.into_turn, Some(beta * r > 0.0), "R {r}, beta {beta}");
        // the same heading with its zero along +y (simulate's convention)
        let mut y = traj.clone();
        y.heading = Some(traj.heading.as_ref().unwrap().iter().map(|h| h - std::f64::consts::FRAC_PI_2).collect());
        let dy = track(&y, &Options::default()).unwrap().drift.unwrap();
        assert!((dy.mean - beta).abs() < 1e-9, "{dy:?}");
    }
    // straight swimming: a drift angle, no side
    let mut traj = Trajectory::default();
    let mut h = Vec::new();
    for i in 0..100 {
        let t = i as f64 * 0.1;
        traj.t.push(t);
        traj.x.push(0.05 * t + 1e-4 * gauss(&mut rng));
        traj.y.push(0.02 * t + 1e-4 * gauss(&mut rng));
        h.push(0.02f64.atan2(0.05) + 0.05);
    }
    traj.heading = Some(h);
    let rep = track(&traj, &Options { heading_zero: HeadingZero::X, ..Options::default() }).unwrap();
    assert!(rep.straight);
    let d = rep.drift.unwrap();
    // the line's direction from noisy points: to its error, a few 1e-4 rad
    assert!((d.mean - 0.05).abs() < 2e-3 && d.into_turn.is_none(), "{d:?}");
    // without a heading, no drift angle
    traj.heading = None;
    assert!(track(&traj, &Options::default()).unwrap().drift.is_none());
}

/// The drift angle's standard error (batch means of 10 batches: Student's t with
/// 9 degrees of freedom puts 65.7 % within one) covers the truth over 400 seeds
/// of heading noise; bounds [0.58, 0.74] are 3.4 binomial spreads wide.
#[test]
fn the_standard_error_of_the_drift_angle_covers_the_truth() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (mut inside, n) = (0, 400);
    for _ in 0..n {
        let traj = drifting(0.6, -0.12, 1e-3, 0.02, &mut rng);
        let d = track(&traj, &Options { heading_zero: HeadingZero::X, ..Options::default() }).unwrap().drift.unwrap();
        assert_eq!(d.batches, 10);
        inside += usize::from((d.mean + 0.12).abs() <= d.se);
    }
    let cover = inside as f64 / n as f64;
    assert!((0.58..=0.74).contains(&cover), "coverage {cover}");
}

/// The planar body's simulated trajectory (`simulate --body planar`): the drift
/// angle from its positions and heading is the one of its mean velocities in the
/// body frame, `atan2(mean u, mean v)`, and the body points into the turn.
#[test]
fn the_drift_angle_of_a_simulated_planar_body_matches_its_velocities() {
    use fishturn::simulate::{self, Body, Drag, Sideslip};
    let g = fishturn::gait::find("rigid").unwrap();
    let model = fishturn::Model::planar(g);
    let mut values = model.point("tan2010-sim", None).unwrap();
    model.set(&mut values, "theta_b=20deg").unwrap();
    let b = model.body_of(&values).unwrap();
    let root = *model.turns(&values).unwrap().roots.iter().find(|t| t.physical).unwrap();
    let opts = simulate::Options {
        body: Body { mass: b.mass, inertia: b.inertia },
        initial: (root.v, root.omega1),
        duration: 600.0,
        sample: 0.125,
        drag: Drag::Abs,
        tolerance: simulate::DEFAULT_TOLERANCE,
        sideslip: Some(Sideslip::of(&b, root.planar.unwrap().u)),
    };
    let sim = simulate::simulate(g, model.gait_values(&values), &opts).unwrap();
    let slip = sim.summary.sideslip.unwrap();
    let keep: Vec<_> = sim.samples.iter().filter(|s| s.t >= 300.0).collect();
    let traj = Trajectory {
        t: keep.iter().map(|s| s.t).collect(),
        x: keep.iter().map(|s| s.x).collect(),
        y: keep.iter().map(|s| s.z).collect(),
        heading: Some(keep.iter().map(|s| s.heading).collect()),
    };
    let d = track(&traj, &Options::default()).unwrap().drift.unwrap();
    println!(
        "track: {:.4}° ± {:.4}°, atan2(mean u, mean v) = {:.4}°",
        d.mean.to_degrees(),
        d.se.to_degrees(),
        slip.drift_angle.to_degrees()
    );
    assert!(slip.drift_angle < -0.05, "the body drifts: {slip:?}");
    assert!((d.mean - slip.drift_angle).abs() < 0.01 * slip.drift_angle.abs(), "{d:?} vs {slip:?}");
    assert_eq!(d.into_turn, Some(true));
}
