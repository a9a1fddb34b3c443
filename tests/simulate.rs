//! The time-domain model (`fishturn::simulate`): its pieces against independent
//! computations, and what it must show about the averaged model.

mod support;

use fishturn::gait;
use fishturn::simulate::{self, Body, Drag, Forcing, Options, Sideslip};
use fishturn::turns::{gait_turns, Stability, Turn};
use support::random::Stream;
use support::reference::{self, Tail};
use support::timedomain::{reference_accelerations, reference_accelerations_slipping, reference_rigid, rk4, Lateral};

/// The worst error of a tabulated forcing's interpolant against the generated
/// instantaneous coefficients (`pick`ed) evaluated directly, at 50 random phases,
/// relative to the scale over the beat of each group of `group` coefficients (one
/// group per equation); asserts 1e-13 at every coefficient.
fn interpolant_error<const W: usize>(
    g: &gait::GaitSpec,
    preset: &str,
    forcing: &Forcing<W>,
    pick: impl Fn(&[f64; gait::INSTANT_LEN]) -> [f64; W],
    group: usize,
    rng: &mut Stream,
) -> f64 {
    let v = g.preset(preset).unwrap();
    let tail = g.tail_rule(&v);
    let direct = |s: f64| pick(&(g.instantaneous_with)(&v, &simulate::at_phase(s).as_rule(), &tail.as_rule()));
    let mut scale = vec![0.0f64; W / group];
    for j in 0..64 {
        let c = direct(std::f64::consts::TAU * j as f64 / 64.0);
        for (k, x) in c.iter().enumerate() {
            scale[k / group] = scale[k / group].max(x.abs());
        }
    }
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let s = std::f64::consts::TAU * rng.next();
        let (a, b) = (forcing.at(s), direct(s));
        for k in 0..W {
            let e = (a[k] - b[k]).abs() / scale[k / group];
            worst = worst.max(e);
            // (the fin's shape converges algebraically in its harmonics: the drag's kink)
            let tolerance = if g.name == "fin" { 1e-12 } else { 1e-13 };
            assert!(e <= tolerance, "{} {preset} s={s}: coefficient {k}: {} vs {} ({e:.1e})", g.name, a[k], b[k]);
        }
    }
    worst
}

/// The tabulated forcing's trigonometric interpolant against the generated
/// instantaneous coefficients evaluated directly at the phase, for every gait at
/// both presets: 1e-13 of each coefficient group's scale over the beat.
#[test]
fn the_forcing_interpolant_matches_the_direct_evaluation_at_any_phase() {
    let mut rng = Stream(0xf0);
    for g in gait::gaits() {
        for preset in ["tan2010-sim", "tan2010-exp"] {
            let forcing = Forcing::new(g, &g.preset(preset).unwrap());
            let worst = interpolant_error(g, preset, &forcing, simulate::without_sideslip, 8, &mut rng);
            println!(
                "{} {preset}: {} phases, {} harmonics kept, worst {worst:.1e}",
                g.name,
                forcing.nodes,
                forcing.harmonics()
            );
        }
    }
}

/// The same for the sideslip model's forcing: all 39 coefficients (force, moment,
/// lateral force; each with the lateral-velocity terms) of every gait at both
/// presets, 1e-13 of each group's scale over the beat; and its projection on the
/// 16 of a body without sideslip (what the sideslip run's averaged classes use) is
/// the plain forcing at every phase.
#[test]
fn the_sideslip_forcing_interpolant_matches_the_direct_evaluation_at_any_phase() {
    use fishturn::gait::INSTANT_TERMS;
    let mut rng = Stream(0xf1);
    for g in gait::gaits() {
        for preset in ["tan2010-sim", "tan2010-exp"] {
            let v = g.preset(preset).unwrap();
            let forcing = Forcing::with_sideslip(g, &v);
            interpolant_error(g, preset, &forcing, |all| *all, INSTANT_TERMS, &mut rng);
            let (projected, plain) = (forcing.without_sideslip(), Forcing::new(g, &v));
            assert_eq!(projected.nodes, plain.nodes, "{} {preset}", g.name);
            assert_eq!(projected.mean(), plain.mean(), "{} {preset}", g.name);
            for j in 0..16 {
                let s = std::f64::consts::TAU * j as f64 / 16.0 + 0.1;
                let (a, b) = (projected.at(s), plain.at(s));
                for k in 0..16 {
                    // (the plain tabulation may drop harmonics below 2e-16 of a coefficient's scale)
                    let group = b[k / 8 * 8..k / 8 * 8 + 8].iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    assert!(
                        (a[k] - b[k]).abs() <= 1e-14 * group,
                        "{} {preset} s={s} k={k}: {} vs {}",
                        g.name,
                        a[k],
                        b[k]
                    );
                }
            }
        }
    }
}

/// The integrator on equations with known solutions: two oscillators, a
/// logistic growth and `y' = y cos t` (so `exp(sin t)`), over 10 units of time.
/// The end point and the continuous extension between steps agree with the exact
/// solution to a small multiple of the tolerance, and tightening the tolerance 100
/// times shrinks the error at least 10 times (a working error control of order 5).
#[test]
fn dormand_prince_meets_its_tolerance_on_known_solutions() {
    let rate =
        |t: f64, y: &simulate::State| [y[1], -y[0], 3.0 * y[3], -3.0 * y[2], y[4] * (1.0 - y[4]), y[5] * t.cos()];
    let exact = |t: f64| {
        let l = 1.0 / (1.0 + 9.0 * (-t).exp());
        [t.cos(), -t.sin(), (3.0 * t).sin(), (3.0 * t).cos(), l, t.sin().exp()]
    };
    let run = |tol: f64| {
        let mut worst_dense = 0.0f64;
        let mut y_end = [0.0; 6];
        simulate::integrate(
            rate,
            exact(0.0),
            10.0,
            1.0,
            (tol, [1.0; 6]),
            |st| {
                for k in 1..4 {
                    let t = st.t + st.h * k as f64 / 4.0;
                    let (y, e) = (st.at(t), exact(t));
                    for i in 0..6 {
                        worst_dense = worst_dense.max((y[i] - e[i]).abs());
                    }
                }
            },
            |beat, t, y| {
                assert!((t - beat as f64).abs() < 1e-12, "landed at {t}, not on beat {beat}");
                if beat == 10 {
                    y_end = *y;
                }
            },
        );
        let e = exact(10.0);
        let end = (0..6).map(|i| (y_end[i] - e[i]).abs()).fold(0.0, f64::max);
        (end, worst_dense)
    };
    let (end_a, dense_a) = run(1e-8);
    let (end_b, dense_b) = run(1e-10);
    println!("tol 1e-8: end {end_a:.1e}, dense {dense_a:.1e}; tol 1e-10: end {end_b:.1e}, dense {dense_b:.1e}");
    assert!(end_a <= 1e-6 && end_b <= 1e-8, "end errors {end_a:.1e}, {end_b:.1e}");
    assert!(dense_a <= 1e-6 && dense_b <= 1e-8, "dense errors {dense_a:.1e}, {dense_b:.1e}");
    assert!(end_b <= 0.1 * end_a, "the error does not follow the tolerance: {end_a:.1e} -> {end_b:.1e}");
}

/// An independent time-domain path: the reference's inertial-frame kinematics
/// and forces (no generated coefficients, no tabulated forcing), integrated by
/// classical Runge–Kutta at 800 and 1600 steps per beat with Richardson
/// extrapolation, against `simulate` along 3 beats of the tan2010-sim rigid tail
/// started on its forward turn: v and ω1 agree to 1e-8 relative to their largest
/// values along the trajectory.
#[test]
fn simulate_agrees_with_an_independent_time_domain_path() {
    let g = gait::find("rigid").unwrap();
    let v = g.preset("tan2010-sim").unwrap();
    let p = |k: &str| v[g.index(k).unwrap()];
    let body =
        reference::Body { b: p("b"), c: p("c"), cd: p("Cd"), rho: p("rho"), s: p("S"), gamma: p("gamma"), f: p("f") };
    let tail = Tail::Rigid { l: p("L"), theta_b: p("theta_b"), theta_0: p("theta_0") };
    let fish = Body { mass: 0.3, inertia: 1e-3 };
    let root = simulate::nearest_root(g, &v, -0.11, 0.077, None).unwrap().root;
    let beat = 1.0 / body.f;
    let opts = Options {
        body: fish,
        initial: (root.v, root.omega1),
        duration: 3.0 * beat,
        sample: beat / 4.0,
        drag: Drag::Abs,
        tolerance: 1e-12,
        sideslip: None,
    };
    let sim = simulate::simulate(g, &v, &opts).unwrap();
    let acc = |t: f64, [sv, w1]: [f64; 2]| reference_accelerations(&tail, &body, fish, t, sv, w1);
    let coarse = rk4(&acc, [root.v, root.omega1], beat, 3, 800);
    let fine = rk4(&acc, [root.v, root.omega1], beat, 3, 1600);
    assert_eq!(fine.len(), sim.samples.len());
    let vmax = sim.samples.iter().fold(0.0f64, |a, s| a.max(s.v.abs()));
    let wmax = sim.samples.iter().fold(0.0f64, |a, s| a.max(s.omega1.abs()));
    let mut worst = [0.0f64; 3];
    for ((c, f), s) in coarse.iter().zip(&fine).zip(&sim.samples) {
        let extrapolated = [f[0] + (f[0] - c[0]) / 15.0, f[1] + (f[1] - c[1]) / 15.0];
        worst[0] = worst[0].max((s.v - extrapolated[0]).abs() / vmax);
        worst[1] = worst[1].max((s.omega1 - extrapolated[1]).abs() / wmax);
        worst[2] = worst[2].max((f[1] - c[1]).abs() / wmax);
    }
    println!(
        "v: {:.1e}, omega1: {:.1e} (the reference's own RK4 refinement moved omega1 by {:.1e})",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] <= 1e-8 && worst[1] <= 1e-8, "simulate vs the independent path: {worst:?}");
}

/// The independent path for a body that slips sideways against `sim`, a run of 3
/// beats sampled at quarter beats from `y0 = (u, v, ω1)`: the largest difference
/// of u, v and ω1 relative to their largest values along the run.
fn against_the_independent_path(
    tail: &Tail,
    body: &reference::Body,
    fish: Body,
    lateral: Lateral,
    y0: [f64; 3],
    sim: &simulate::Simulation,
) -> [f64; 3] {
    let beat = 1.0 / body.f;
    let acc = |t: f64, y: [f64; 3]| reference_accelerations_slipping(tail, body, fish, lateral, t, y);
    let coarse = rk4(&acc, y0, beat, 3, 800);
    let fine = rk4(&acc, y0, beat, 3, 1600);
    assert_eq!(fine.len(), sim.samples.len());
    let got = |s: &simulate::Sample| [s.u.expect("a sideslip run reports u"), s.v, s.omega1];
    let mut max = [0.0f64; 3];
    for s in &sim.samples {
        for (m, x) in max.iter_mut().zip(got(s)) {
            *m = m.max(x.abs());
        }
    }
    let mut worst = [0.0f64; 3];
    for ((c, f), s) in coarse.iter().zip(&fine).zip(&sim.samples) {
        for j in 0..3 {
            let extrapolated = f[j] + (f[j] - c[j]) / 15.0;
            worst[j] = worst[j].max((got(s)[j] - extrapolated).abs() / max[j]);
        }
    }
    // the body does slip: u changes along the run by more than a tenth of its start
    let du = sim.samples.iter().fold(0.0f64, |a, s| a.max((s.u.unwrap() - y0[0]).abs()));
    assert!(du > 0.1 * y0[0].abs(), "u hardly moved ({du:.1e}): the check would not see the lateral equation");
    worst
}

/// The same independent path for a body that slips sideways (`--sideslip`): the
/// reference's free body with lateral velocity and acceleration, its own 3 × 3
/// solve, RK4 with Richardson extrapolation, against `simulate` with sideslip along
/// 3 beats from the forward turn (where the body starts to slip): u, v and ω1
/// agree to 1e-8 relative to their largest values.
#[test]
fn simulate_with_sideslip_agrees_with_an_independent_time_domain_path() {
    let g = gait::find("rigid").unwrap();
    let v = g.preset("tan2010-sim").unwrap();
    let (body, tail) = reference_rigid(g, &v);
    let fish = Body { mass: 0.3, inertia: 1e-3 };
    let lateral = Lateral::drag(0.01, 1.0);
    let root = simulate::nearest_root(g, &v, -0.11, 0.077, None).unwrap().root;
    let beat = 1.0 / body.f;
    let u0 = -0.004;
    let opts = Options {
        body: fish,
        initial: (root.v, root.omega1),
        duration: 3.0 * beat,
        sample: beat / 4.0,
        drag: Drag::Abs,
        tolerance: 1e-12,
        sideslip: Some(Sideslip {
            area: lateral.area,
            coefficient: lateral.c_lat,
            initial_u: u0,
            ..Default::default()
        }),
    };
    let sim = simulate::simulate(g, &v, &opts).unwrap();
    let worst = against_the_independent_path(&tail, &body, fish, lateral, [u0, root.v, root.omega1], &sim);
    println!("u: {:.1e}, v: {:.1e}, omega1: {:.1e}", worst[0], worst[1], worst[2]);
    assert!(worst.iter().all(|&e| e <= 1e-8), "simulate with sideslip vs the independent path: {worst:?}");
}

/// The whole planar body (`--body planar`: the body's added masses, lift, Munk
/// moment and a quadratic yaw damping) against the independent path, from a point
/// off its steady turn: u, v and ω1 agree to 1e-8 relative to their largest values.
#[test]
fn the_planar_body_agrees_with_an_independent_time_domain_path() {
    let g = gait::find("rigid").unwrap();
    let model = fishturn::Model::planar(g);
    let mut values = model.point("tan2010-sim", None).unwrap();
    // a quadratic yaw damping too, so that every term of the body is exercised
    model.set(&mut values, "C_M=2e-4").unwrap();
    let n = g.parameters.len();
    let b = model.body_of(&values).unwrap();
    let (body, tail) = reference_rigid(g, &values[..n]);
    let fish = Body { mass: b.mass, inertia: b.inertia };
    let lateral = Lateral { area: b.s_lat, c_lat: b.c_lat, c_l: b.c_l, added: [b.m_x, b.m_z, b.j_a], c_m: b.c_m };
    let y0 = [-0.006, 0.07, -0.15];
    let beat = 1.0 / body.f;
    let opts = Options {
        body: fish,
        initial: (y0[1], y0[2]),
        duration: 3.0 * beat,
        sample: beat / 4.0,
        drag: Drag::Abs,
        tolerance: 1e-12,
        sideslip: Some(Sideslip::of(&b, y0[0])),
    };
    let sim = simulate::simulate(g, &values[..n], &opts).unwrap();
    let worst = against_the_independent_path(&tail, &body, fish, lateral, y0, &sim);
    println!("u: {:.1e}, v: {:.1e}, omega1: {:.1e}", worst[0], worst[1], worst[2]);
    assert!(worst.iter().all(|&e| e <= 1e-8), "the planar body vs the independent path: {worst:?}");
}

/// What the no-sideslip assumption costs, and that it is the limit: as the lateral
/// drag grows (C_lat ×10, ×100) the settled cycle means approach those without
/// sideslip, the gap shrinking like C_lat^(−1/2) (the mean lateral velocity that
/// balances the centripetal force against a drag quadratic in u), and a body with
/// an ordinary lateral drag turns much more slowly than the averaged model says.
#[test]
fn sideslip_costs_turn_rate_and_vanishes_as_the_lateral_drag_grows() {
    let g = gait::find("rigid").unwrap();
    let v = g.preset("tan2010-sim").unwrap();
    let root = stable_forward(g, &v);
    let run = |lateral: Option<f64>| {
        let opts = Options {
            body: Body { mass: 0.3, inertia: 1e-3 },
            initial: (root.v, root.omega1),
            duration: 600.0,
            sample: 1.0,
            drag: Drag::Square,
            tolerance: simulate::DEFAULT_TOLERANCE,
            sideslip: lateral.map(|c| Sideslip { area: 0.01, coefficient: c, initial_u: 0.0, ..Default::default() }),
        };
        let s = simulate::simulate(g, &v, &opts).unwrap().summary;
        assert!(s.settled, "C_lat {lateral:?}: not settled ({:.1e})", s.last_change);
        s
    };
    let plain = run(None);
    assert!(plain.sideslip.is_none());
    let mut gaps = Vec::new();
    for c in [1.0, 1e3, 1e4, 1e5] {
        let s = run(Some(c));
        let slip = s.sideslip.unwrap();
        // the body slips outward of the turn (towards −x′ for a turn to the right, ω1 < 0)
        assert!(slip.mean_u * s.mean_omega1 > 0.0, "C_lat {c}: mean u {} on the wrong side", slip.mean_u);
        let gap = ((s.mean_omega1 - plain.mean_omega1) / plain.mean_omega1).abs();
        println!("C_lat {c:e}: omega1 {:.6e} (gap {gap:.3e}), mean u {:.3e}", s.mean_omega1, slip.mean_u);
        gaps.push((c, gap));
    }
    assert!(gaps[0].1 > 0.3, "an ordinary lateral drag should cost a large part of the turn rate: {:?}", gaps[0]);
    for w in gaps[1..].windows(2) {
        let slope = (w[1].1 / w[0].1).ln() / (w[1].0 / w[0].0).ln();
        assert!((-0.6..=-0.4).contains(&slope), "gap slope {slope:.3} between C_lat {} and {}", w[0].0, w[1].0);
    }
    assert!(gaps[3].1 < 0.01, "at C_lat 1e5 the sideslip runs should be within 1 % of the plain one: {:?}", gaps[3]);
}

/// Mirror symmetry of the sideslip model: the tail mirrored (θb, θ0 → −θb, −θ0)
/// and the start mirrored (u, ω1 → −u, −ω1) give the mirrored run — x, heading,
/// ω1 and u change sign, z and v stay — sample by sample, to rounding.
#[test]
fn the_sideslip_model_is_mirror_symmetric() {
    let g = gait::find("rigid").unwrap();
    let v = g.preset("tan2010-sim").unwrap();
    let (ib, i0) = (g.index("theta_b").unwrap(), g.index("theta_0").unwrap());
    let mut mirrored = v.clone();
    mirrored[ib] = -v[ib];
    mirrored[i0] = -v[i0];
    let opts = |sign: f64| Options {
        body: Body { mass: 0.3, inertia: 1e-3 },
        initial: (0.03, sign * -0.05),
        duration: 20.0,
        sample: 0.25,
        drag: Drag::Abs,
        tolerance: simulate::DEFAULT_TOLERANCE,
        sideslip: Some(Sideslip { area: 0.01, coefficient: 1.0, initial_u: sign * -0.004, ..Default::default() }),
    };
    let a = simulate::simulate(g, &v, &opts(1.0)).unwrap();
    let b = simulate::simulate(g, &mirrored, &opts(-1.0)).unwrap();
    type Field = fn(&simulate::Sample) -> f64;
    let scale = |f: Field| a.samples.iter().fold(0.0f64, |m, s| m.max(f(s).abs()));
    let fields: [(&str, f64, Field); 6] = [
        ("x", -1.0, |s| s.x),
        ("z", 1.0, |s| s.z),
        ("heading", -1.0, |s| s.heading),
        ("v", 1.0, |s| s.v),
        ("omega1", -1.0, |s| s.omega1),
        ("u", -1.0, |s| s.u.unwrap()),
    ];
    for (name, sign, f) in fields {
        let sc = scale(f);
        assert!(sc > 0.0, "{name} is zero along the run");
        for (sa, sb) in a.samples.iter().zip(&b.samples) {
            assert!((f(sa) - sign * f(sb)).abs() <= 1e-12 * sc, "{name} at t = {}: {} vs {}", sa.t, f(sa), f(sb));
        }
    }
    assert!(a.summary.sideslip.unwrap().mean_u * b.summary.sideslip.unwrap().mean_u < 0.0);
}

/// The stable forward root of a gait point (the one a fish settles into).
fn stable_forward(g: &gait::GaitSpec, v: &[f64]) -> Turn {
    let report = gait_turns(g, v).unwrap();
    *report.roots.iter().find(|r| r.physical && r.stability == Stability::Stable).expect("a stable forward turn")
}

/// The averaging limit: with the body's mass and inertia scaled up together, the
/// settled cycle means approach the averaged root, the difference shrinking in
/// proportion to 1/M (the body's response to the tail's oscillating force is what
/// averaging drops, and it is inversely proportional to the body's inertia).
#[test]
fn the_cycle_means_approach_the_averaged_root_as_the_body_grows() {
    let g = gait::find("rigid").unwrap();
    let v = g.preset("tan2010-sim").unwrap();
    let root = stable_forward(g, &v);
    let f = v[g.index("f").unwrap()];
    let mut rows = Vec::new();
    for k in [1.0, 3.0, 10.0, 30.0] {
        let opts = Options {
            body: Body { mass: 0.3 * k, inertia: 1e-3 * k },
            initial: (root.v, root.omega1),
            // the relaxation time grows with the body: simulate long enough to settle
            duration: 600.0 * k / f,
            sample: 100.0 / f,
            drag: Drag::Square,
            tolerance: simulate::DEFAULT_TOLERANCE,
            sideslip: None,
        };
        let s = simulate::simulate(g, &v, &opts).unwrap().summary;
        assert!(s.settled && !s.blew_up, "x{k}: not settled ({:e})", s.last_change);
        let (dw, dv) = ((s.mean_omega1 - root.omega1) / root.omega1, (s.mean_v - root.v) / root.v);
        rows.push((k, dw.abs(), dv.abs()));
    }
    for w in rows.windows(2) {
        let ((k0, w0, v0), (k1, w1, v1)) = (w[0], w[1]);
        let slope = |a: f64, b: f64| (b / a).ln() / (k1 / k0).ln();
        for (name, s) in [("omega1", slope(w0, w1)), ("v", slope(v0, v1))] {
            assert!((-1.15..=-0.85).contains(&s), "{name}: x{k0} -> x{k1}: slope {s} (rows {rows:?})");
        }
    }
    let (_, w30, v30) = rows[3];
    assert!(w30 < 5e-3 && v30 < 5e-3, "x30: {w30:e}, {v30:e}");
    // and the difference at the real body is not negligible: what the simulator is for
    assert!(rows[0].1 > 1e-2, "x1: {:e}", rows[0].1);
}

/// The eigenvalues' real parts of a 2 × 2 matrix, largest first.
fn real_parts(a: [[f64; 2]; 2]) -> (f64, f64) {
    let tr = a[0][0] + a[1][1];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        (tr / 2.0 + disc.sqrt(), tr / 2.0 - disc.sqrt())
    } else {
        (tr / 2.0, tr / 2.0)
    }
}

/// Start 1 % off `root` and simulate long enough for the linearisation's slowest
/// (stable) or fastest (unstable) mode to act 8 e-folds; the largest relative
/// distance from the root at the end, or infinity if the motion blew up.
fn distance_after_start_near(g: &gait::GaitSpec, v: &[f64], body: Body, root: &Turn) -> (f64, Stability) {
    let model = simulate::Model::new(g, v, body, Drag::Square);
    let class = model.body_class(root.v, root.omega1, true);
    let (hi, lo) = real_parts(model.linearisation(root.v, root.omega1, true));
    let rate = if class == Stability::Stable { lo.abs() } else { hi.abs() };
    let f = v[g.index("f").unwrap()];
    let opts = Options {
        body,
        initial: (root.v * 1.01, root.omega1 * 0.99),
        duration: (8.0 / rate).max(20.0 / f),
        sample: 1e3,
        drag: Drag::Square,
        tolerance: 1e-9,
        sideslip: None,
    };
    let s = simulate::simulate(g, v, &opts).unwrap().summary;
    if s.blew_up {
        return (f64::INFINITY, class);
    }
    let d = ((s.mean_omega1 - root.omega1) / root.omega1).abs().max(((s.mean_v - root.v) / root.v).abs());
    (d, class)
}

/// The stability classes of the averaged model in the averaging regime (a body 100
/// times the robot's): a start 1 % off a stable root ends near it, a start off a
/// saddle or unstable one leaves it; for a root whose class depends on the
/// inertias, both behaviours at two inertia ratios, as the body's linearisation
/// (with the tail's added mass) predicts.
#[test]
fn starts_near_each_root_stay_or_leave_as_its_stability_says() {
    let g = gait::find("rigid").unwrap();
    let mut seen = std::collections::BTreeSet::new();
    let body = Body { mass: 30.0, inertia: 0.1 };
    for deg in [10.0, 20.0, 30.0] {
        let mut v = g.preset("tan2010-exp").unwrap();
        v[g.index("theta_b").unwrap()] = deg * std::f64::consts::PI / 180.0;
        let report = gait_turns(g, &v).unwrap();
        for (i, root) in report.roots.iter().enumerate() {
            if root.stability == Stability::DependsOnInertia {
                // the critical inertia, where the body's linearisation changes class
                let class_at = |j: f64| {
                    let b = Body { mass: body.mass, inertia: j };
                    simulate::Model::new(g, &v, b, Drag::Square).body_class(root.v, root.omega1, true)
                };
                let (mut lo, mut hi) = (1e-6, 1e3);
                assert_ne!(class_at(lo), class_at(hi), "{deg} deg root {i}: one class at every inertia");
                for _ in 0..60 {
                    let mid = (lo * hi).sqrt();
                    if class_at(mid) == class_at(lo) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                for j in [lo / 4.0, hi * 4.0] {
                    let (d, class) = distance_after_start_near(g, &v, Body { mass: body.mass, inertia: j }, root);
                    seen.insert(format!("depends_on_inertia:{}", class.as_str()));
                    check_behaviour(deg, i, class, d);
                }
            } else {
                let (d, class) = distance_after_start_near(g, &v, body, root);
                assert_eq!(class, root.stability, "{deg} deg root {i}: the body's class differs from the balance's");
                seen.insert(class.as_str().to_string());
                check_behaviour(deg, i, class, d);
            }
        }
    }
    for class in ["stable", "saddle", "unstable", "depends_on_inertia:stable", "depends_on_inertia:unstable"] {
        assert!(seen.contains(class), "no {class} root among {seen:?}");
    }
}

fn check_behaviour(deg: f64, i: usize, class: Stability, d: f64) {
    match class {
        // (the averaging's own error at this body: below 2 % even on the fast spin)
        Stability::Stable => assert!(d < 3e-2, "{deg} deg root {i}: stable, but ended {d:e} away"),
        Stability::Saddle | Stability::Unstable => {
            assert!(d > 0.1, "{deg} deg root {i}: {}, but ended only {d:e} away", class.as_str())
        }
        other => panic!("{deg} deg root {i}: unexpected class {}", other.as_str()),
    }
}

/// Away from a stable turn the quadratic balance can blow up in finite time: the
/// run stops there and says so, instead of shrinking its step for ever.
#[test]
fn a_run_that_blows_up_stops_and_says_so() {
    let g = gait::find("rigid").unwrap();
    let mut v = g.preset("tan2010-exp").unwrap();
    v[g.index("theta_b").unwrap()] = 27f64.to_radians();
    let report = gait_turns(g, &v).unwrap();
    let spin = report.roots.iter().find(|r| r.physical && r.stability == Stability::Saddle).unwrap();
    let opts = Options {
        body: Body { mass: 0.3, inertia: 1e-3 },
        initial: (spin.v, spin.omega1),
        duration: 10.0,
        sample: 0.01,
        drag: Drag::Square,
        tolerance: simulate::DEFAULT_TOLERANCE,
        sideslip: None,
    };
    let sim = simulate::simulate(g, &v, &opts).unwrap();
    assert!(sim.summary.blew_up && sim.summary.duration < 10.0, "{:?}", sim.summary);
    let last = sim.samples.last().unwrap();
    assert!(last.t <= sim.summary.duration && sim.samples.iter().all(|s| s.v.is_finite()));
}

/// The tail's added mass is the Gram matrix `m ∫ (n·e_z′, p′×n)ᵀ (n·e_z′, p′×n) da`:
/// symmetric and positive semi-definite at every phase, for every gait (so the
/// body's mass matrix stays invertible however light the body).
#[test]
fn the_added_mass_is_symmetric_and_positive_at_every_phase() {
    for g in gait::gaits() {
        for preset in ["tan2010-sim", "tan2010-exp"] {
            let v = g.preset(preset).unwrap();
            let forcing = Forcing::new(g, &v);
            for j in 0..97 {
                let c = forcing.at(std::f64::consts::TAU * j as f64 / 97.0);
                // (2/m)·F = … + c6 v̇ + c7 ω̇1, (2/m)·τ = … + C6 v̇ + C7 ω̇1: added mass −(m/2)(c6 c7; C6 C7)
                let (a, b, b2, d) = (-c[6], -c[7], -c[14], -c[15]);
                let scale = a.abs() + d.abs();
                assert!(
                    (b - b2).abs() <= 1e-14 * scale,
                    "{} {preset}: not symmetric at phase {j}: {b:e} vs {b2:e}",
                    g.name
                );
                assert!(
                    a >= 0.0 && d >= 0.0 && a * d - b * b2 >= -1e-14 * scale * scale,
                    "{} {preset} phase {j}",
                    g.name
                );
            }
        }
    }
}

/// With sideslip the tail's added mass is the 3 × 3 Gram matrix
/// `m ∫ g gᵀ da`, `g = (n·e_x′, n·e_z′, p′×n)`: symmetric and positive
/// semi-definite at every phase, for every gait (its leading principal minors and
/// its determinant non-negative to rounding), and its surge–yaw block the 2 × 2
/// matrix of the body without sideslip.
#[test]
fn the_added_mass_with_sideslip_is_a_gram_matrix_at_every_phase() {
    use fishturn::gait::INSTANT_TERMS as N;
    for g in gait::gaits() {
        for preset in ["tan2010-sim", "tan2010-exp"] {
            let v = g.preset(preset).unwrap();
            let all = Forcing::with_sideslip(g, &v);
            let plain = Forcing::new(g, &v);
            for j in 0..97 {
                let s = std::f64::consts::TAU * j as f64 / 97.0;
                let c = all.at(s);
                // rows (lateral, force, moment), columns (u̇, v̇, ω̇1): slots 12, 6, 7
                let row = |eq: usize| [-c[eq * N + 12], -c[eq * N + 6], -c[eq * N + 7]];
                let a = [row(2), row(0), row(1)];
                let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
                for (i, k) in [(1, 0), (2, 0), (2, 1)] {
                    assert!(
                        (a[i][k] - a[k][i]).abs() <= 1e-14 * scale,
                        "{} {preset} phase {j}: not symmetric ({i},{k}): {:e} vs {:e}",
                        g.name,
                        a[i][k],
                        a[k][i]
                    );
                }
                let m2 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
                let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                    - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                    + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
                assert!(
                    a[0][0] >= 0.0 && m2 >= -1e-14 * scale * scale && det >= -1e-14 * scale.powi(3),
                    "{} {preset} phase {j}: not positive semi-definite: {a:?}",
                    g.name
                );
                let p = plain.at(s);
                let block = [[-p[6], -p[7]], [-p[14], -p[15]]];
                for (i, k) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    assert!((block[i][k] - a[i + 1][k + 1]).abs() <= 1e-14 * scale, "{} {preset} phase {j}", g.name);
                }
            }
        }
    }
}

/// The whole planar body in the time domain (its added masses, lift and Munk
/// moment as in `--body planar`) settles onto the planar balance's stable turn in
/// the averaging limit: with every mass and inertia of the body scaled by k (which
/// moves the steady turn too: the centripetal terms grow with the mass), the
/// settled cycle means approach the root of the same body, the largest relative
/// gap of (ω1, v, u) shrinking like 1/k at large k. At the preset's own light body
/// (k = 1) the gap is large: averaging is poor there.
#[test]
fn the_planar_body_settles_onto_its_averaged_turn_as_the_body_grows() {
    let g = gait::find("rigid").unwrap();
    let model = fishturn::Model::planar(g);
    let mut values = model.point("tan2010-sim", None).unwrap();
    model.set(&mut values, "theta_b=20deg").unwrap();
    let n = g.parameters.len();
    let f = values[g.index("f").unwrap()];
    let mut rows = Vec::new();
    for k in [1.0f64, 10.0, 100.0] {
        let mut v = values.clone();
        for name in ["M", "J", "m_x", "m_z", "J_a"] {
            v[model.index(name).unwrap()] *= k;
        }
        let b = model.body_of(&v).unwrap();
        let report = model.turns(&v).unwrap();
        let root = report.roots.iter().find(|t| t.physical && t.stability == Stability::Stable).unwrap();
        let u = root.planar.unwrap().u;
        let opts = Options {
            body: Body { mass: b.mass, inertia: b.inertia },
            initial: (root.v, root.omega1),
            duration: 300.0 * k / f,
            sample: 100.0 / f,
            drag: Drag::Abs,
            tolerance: simulate::DEFAULT_TOLERANCE,
            sideslip: Some(Sideslip::of(&b, u)),
        };
        let s = simulate::simulate(g, &v[..n], &opts).unwrap().summary;
        assert!(s.settled && !s.blew_up, "x{k}: not settled ({:e})", s.last_change);
        let slip = s.sideslip.unwrap();
        let gap = [(s.mean_omega1, root.omega1), (s.mean_v, root.v), (slip.mean_u, u)]
            .iter()
            .map(|(a, b)| ((a - b) / b).abs())
            .fold(0.0f64, f64::max);
        println!(
            "x{k}: root (w1, v, u) = ({:.6}, {:.6}, {:.6}), time domain ({:.6}, {:.6}, {:.6}); largest relative gap {gap:.2e}",
            root.omega1, root.v, u, s.mean_omega1, s.mean_v, slip.mean_u
        );
        rows.push((k, gap));
    }
    assert!(rows[0].1 > 0.1, "at the light preset body averaging should be visibly off: {rows:?}");
    assert!(rows[0].1 > rows[1].1 && rows[1].1 > rows[2].1, "{rows:?}");
    let slope = (rows[2].1 / rows[1].1).ln() / (rows[2].0 / rows[1].0).ln();
    assert!((-1.2..=-0.7).contains(&slope), "x10 -> x100: slope {slope} ({rows:?})");
    assert!(rows[2].1 < 2.5e-2, "{rows:?}");
}

/// The planar body's stability classes (its 3 × 3 linearisation, the tail's mean
/// added mass included) in the time domain, in the averaging regime (every inertia
/// of the tan2010-sim body ×100): a start 1 % off a stable root settles where a
/// start on it does (within 1e-3), near the root (within the averaging's own error,
/// < 6 % here); a start off a saddle or an unstable one leaves it.
#[test]
fn planar_starts_near_each_root_stay_or_leave_as_its_stability_says() {
    let g = gait::find("rigid").unwrap();
    let model = fishturn::Model::planar(g);
    let n = g.parameters.len();
    let mut seen = std::collections::BTreeSet::new();
    for deg in [10.0, 20.0, 30.0] {
        let mut values = model.point("tan2010-sim", None).unwrap();
        model.set(&mut values, &format!("theta_b={deg}deg")).unwrap();
        for name in ["M", "J", "m_x", "m_z", "J_a"] {
            values[model.index(name).unwrap()] *= 100.0;
        }
        let b = model.body_of(&values).unwrap();
        let f = values[g.index("f").unwrap()];
        let report = model.turns(&values).unwrap();
        for (i, root) in report.roots.iter().enumerate() {
            let p = root.planar.unwrap();
            let (lo, hi) = (p.eigenvalues[0][0], p.eigenvalues[2][0]);
            let rate = if root.stability == Stability::Stable { hi.abs() } else { hi };
            let run = |k: f64| {
                let opts = Options {
                    body: Body { mass: b.mass, inertia: b.inertia },
                    initial: (root.v * (1.0 + k), root.omega1 * (1.0 - k)),
                    duration: (8.0 / rate).max(20.0 / f),
                    sample: 1e4,
                    drag: Drag::Abs,
                    tolerance: 1e-9,
                    sideslip: Some(Sideslip::of(&b, p.u * (1.0 + k))),
                };
                let s = simulate::simulate(g, &values[..n], &opts).unwrap().summary;
                (!s.blew_up).then(|| [s.mean_omega1, s.mean_v, s.sideslip.unwrap().mean_u])
            };
            let gap = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| ((a[k] - b[k]) / b[k]).abs()).fold(0.0f64, f64::max);
            let off = run(0.01);
            let d = off.map_or(f64::INFINITY, |x| gap(x, [root.omega1, root.v, p.u]));
            println!("{deg}°: root {i} {:?} (real parts {lo:.2e} .. {hi:.2e}): ended {d:.2e} away", root.stability);
            seen.insert(root.stability.as_str());
            match root.stability {
                Stability::Stable => {
                    let on = run(0.0).expect("a start on a stable root stays bounded");
                    let same = gap(off.expect("a start near a stable root stays bounded"), on);
                    assert!(same < 1e-3, "{deg}° root {i}: stable, but the starts on and off it part by {same:e}");
                    assert!(d < 6e-2, "{deg}° root {i}: stable, but ended {d:e} away");
                }
                Stability::Saddle | Stability::Unstable => {
                    assert!(d > 0.1, "{deg}° root {i}: {:?}, but stayed within {d:e}", root.stability)
                }
                other => panic!("{deg}° root {i}: class {other:?}"),
            }
        }
    }
    assert!(seen.contains("stable") && seen.contains("saddle") && seen.contains("unstable"), "{seen:?}");
}

/// A gait schedule is the concatenation of constant-gait runs: a run whose bias
/// steps twice (the second change asked for between two beat boundaries, taking
/// effect at the next) equals, sample for sample, three separate `simulate` runs,
/// each started from the state the one before ended in (its speed, turn rate and
/// slip), its trajectory rotated by the heading reached and moved to the position
/// reached — the frame invariance of the body's equations, not the schedule's
/// code. With and without sideslip.
#[test]
fn a_scheduled_run_is_the_concatenation_of_constant_gait_runs() {
    let g = gait::find("rigid").unwrap();
    let v = g.preset("tan2010-sim").unwrap();
    let (fi, bi) = (g.index("f").unwrap(), g.index("theta_b").unwrap());
    let beat = 1.0 / v[fi];
    let biases = [v[bi], -0.5 * v[bi], 1.5 * v[bi]];
    // asked at 6 beats (on a boundary) and at 14.3 beats (takes effect at 15)
    let changes = [
        simulate::Change { t: 6.0 * beat, set: vec![(bi, biases[1])] },
        simulate::Change { t: 14.3 * beat, set: vec![(bi, biases[2])] },
    ];
    let starts = [0.0, 6.0 * beat, 15.0 * beat];
    for slip in [None, Some(Sideslip { area: 0.01, coefficient: 1.0, initial_u: 0.0, ..Default::default() })] {
        let opts = Options {
            body: Body { mass: 0.3, inertia: 1e-3 },
            initial: (0.05, 0.0),
            duration: 24.0 * beat,
            sample: beat / 8.0,
            drag: Drag::Abs,
            tolerance: 1e-12,
            sideslip: slip,
        };
        let segs = simulate::segments(g, &v, &changes, opts.duration).unwrap();
        let starts_found: Vec<f64> = segs.iter().map(|s| s.start).collect();
        assert_eq!(segs.len(), 3);
        for (a, b) in starts_found.iter().zip(starts) {
            assert!((a - b).abs() <= 1e-12 * b.max(1.0), "stretch starts {starts_found:?}, expected {starts:?}");
        }
        let scheduled = simulate::simulate_segments(g, &segs, &opts).unwrap();
        // by hand: each stretch a run of its own from the state reached
        let mut state: (f64, f64, f64, f64, f64, f64) = (0.0, 0.0, 0.0, opts.initial.0, opts.initial.1, 0.0);
        let mut expected: Vec<simulate::Sample> = vec![scheduled.samples[0]];
        for k in 0..3 {
            let end = if k < 2 { starts[k + 1] } else { opts.duration };
            let mut values = v.clone();
            values[bi] = biases[k];
            let (x0, z0, psi0, v0, w0, u0) = state;
            let o = Options {
                initial: (v0, w0),
                duration: end - starts[k],
                sideslip: slip.map(|s| Sideslip { initial_u: u0, ..s }),
                ..opts
            };
            let run = simulate::simulate(g, &values, &o).unwrap();
            let (c, s) = (psi0.cos(), psi0.sin());
            let moved: Vec<simulate::Sample> = run
                .samples
                .iter()
                .map(|p| simulate::Sample {
                    t: starts[k] + p.t,
                    x: x0 + p.x * c - p.z * s,
                    z: z0 + p.x * s + p.z * c,
                    heading: psi0 + p.heading,
                    ..*p
                })
                .collect();
            let last = *moved.last().unwrap();
            state = (last.x, last.z, last.heading, last.v, last.omega1, last.u.unwrap_or(0.0));
            expected.extend_from_slice(&moved[1..]);
        }
        assert_eq!(scheduled.samples.len(), expected.len());
        let ell = v[g.index("c").unwrap()];
        let mut worst = 0.0f64;
        for (a, b) in scheduled.samples.iter().zip(&expected) {
            assert!((a.t - b.t).abs() <= 1e-12 * b.t.max(1.0), "sample times {} and {}", a.t, b.t);
            let pairs = [
                (a.x, b.x, ell),
                (a.z, b.z, ell),
                (a.heading, b.heading, 1.0),
                (a.v, b.v, ell * v[fi]),
                (a.omega1, b.omega1, v[fi]),
                (a.u.unwrap_or(0.0), b.u.unwrap_or(0.0), ell * v[fi]),
            ];
            for (p, q, scale) in pairs {
                let d = (p - q).abs() / (q.abs() + scale);
                worst = worst.max(d);
                assert!(d <= 1e-9, "t = {}: {p} against {q} (slip {})", a.t, slip.is_some());
            }
        }
        println!("sideslip {}: largest relative difference {worst:.2e}", slip.is_some());
        // the bias the run ends with is the last stretch's
        assert_eq!(scheduled.segments.last().unwrap().values[bi], biases[2]);
    }
}

/// Bad schedules are refused before any work, naming the change.
#[test]
fn bad_schedules_are_refused() {
    let g = gait::find("rigid").unwrap();
    let v = g.preset("tan2010-sim").unwrap();
    let bi = g.index("theta_b").unwrap();
    let at = |t: f64, x: f64| simulate::Change { t, set: vec![(bi, x)] };
    let e = simulate::segments(g, &v, &[at(2.0, 0.1), at(1.0, 0.1)], 10.0).unwrap_err();
    assert!(matches!(e, simulate::ScheduleError::NotIncreasing(1, _, _)), "{e}");
    let e = simulate::segments(g, &v, &[at(f64::NAN, 0.1)], 10.0).unwrap_err();
    assert!(matches!(e, simulate::ScheduleError::BadTime(0, _)), "{e}");
    let e = simulate::segments(g, &v, &[at(1.0, 100.0)], 10.0).unwrap_err();
    assert!(matches!(e, simulate::ScheduleError::OutOfRange(0, _)), "{e}");
    assert!(e.to_string().contains("theta_b"), "{e}");
    // a change after the end has no effect; one at t = 0 sets the start
    let segs = simulate::segments(g, &v, &[at(0.0, 0.2), at(50.0, 0.3)], 10.0).unwrap();
    assert_eq!(segs.len(), 1);
    assert_eq!(segs[0].values[bi], 0.2);
}
