//! Exact steady turns (`fishturn::periodic`): the periodic orbits of the
//! time-domain model continued from the averaged roots, checked against
//! independent computations — an independent beat map (the reference's forces,
//! classical Runge–Kutta), long `simulate` runs, finite differences of
//! `simulate` for the Floquet multipliers — and the heavy-body limit.

mod support;

use fishturn::periodic::{Exact, Failure, Options, PeriodicTurn, Setup};
use fishturn::simulate::{self, Body, Drag, Sideslip};
use fishturn::turns::{Stability, Turn};
use fishturn::{gait, Model};
use support::timedomain::{
    beat_map, monodromy, reference_accelerations_slipping, reference_accelerations_with, reference_rigid, Lateral,
};

/// The paper's model of the rigid tail at `preset`, with its averaged roots.
fn paper(preset: &str) -> (Model, Vec<f64>, Vec<Turn>) {
    let model = Model::paper(gait::find("rigid").unwrap());
    let values = model.point(preset, None).unwrap();
    let roots = model.turns(&values).unwrap().roots;
    (model, values, roots)
}

/// The planar body of the rigid tail at `preset` (its own body preset).
fn planar(preset: &str) -> (Model, Vec<f64>, Vec<Turn>) {
    let model = Model::planar(gait::find("rigid").unwrap());
    let values = model.point(preset, None).unwrap();
    let roots = model.turns(&values).unwrap().roots;
    (model, values, roots)
}

fn exact(model: &Model, values: &[f64], body: Option<Body>) -> Exact {
    Exact::new(model, values, &Setup::new(body)).unwrap()
}

fn accurate(accuracy: f64) -> Options {
    Options { accuracy, ..Options::default() }
}

/// A gait point with its averaged roots and the body of its time-domain model
/// (`body` for the paper's; the planar body's own).
struct Case {
    model: Model,
    values: Vec<f64>,
    roots: Vec<Turn>,
    body: Option<Body>,
}

impl Case {
    fn paper(preset: &str, body: Body) -> Case {
        let (model, values, roots) = paper(preset);
        Case { model, values, roots, body: Some(body) }
    }

    fn planar(preset: &str) -> Case {
        let (model, values, roots) = planar(preset);
        Case { model, values, roots, body: None }
    }

    fn exact(&self) -> Exact {
        exact(&self.model, &self.values, self.body)
    }

    fn beat(&self) -> f64 {
        1.0 / self.values[self.model.index("f").unwrap()]
    }

    /// `simulate` of this body from `y0` for `beats` beats, sampled at the beat
    /// boundaries (the paper's body with the v² drag of its averages).
    fn simulate(&self, y0: &[f64], beats: f64, tolerance: f64) -> simulate::Simulation {
        let n = self.model.gait.parameters.len();
        let (fish, slip, drag) = match self.model.body_of(&self.values) {
            Some(b) => (Body { mass: b.mass, inertia: b.inertia }, Some(Sideslip::of(&b, 0.0)), Drag::Abs),
            None => (self.body.unwrap(), None, Drag::Square),
        };
        let mut o = options(fish, y0, beats, self.beat(), slip, tolerance);
        o.drag = drag;
        simulate::simulate(self.model.gait, &self.values[..n], &o).unwrap()
    }
}

/// Eigenvalue moduli of a small matrix by nalgebra's Schur decomposition (not the
/// library's closed forms), largest first.
fn moduli<const N: usize>(a: &[[f64; N]; N]) -> Vec<f64> {
    let m = nalgebra::DMatrix::<f64>::from_fn(N, N, |i, j| a[i][j]);
    let mut r: Vec<f64> = m.complex_eigenvalues().iter().map(|z| z.norm()).collect();
    r.sort_by(|a, b| b.total_cmp(a));
    r
}

fn multiplier_moduli(p: &PeriodicTurn) -> Vec<f64> {
    p.multipliers.iter().map(|m| m[0].hypot(m[1])).collect()
}

/// The independent beat map's residual at the periodic turn of root `i` of `case`
/// (the reference's forces, RK4 at `n` and `2n` steps, Richardson) relative to the
/// state's scale, and the moduli of its Floquet multipliers, ours and the
/// independent map's (central differences of step `delta` of the state's scale,
/// RK4 at `n_fd`, nalgebra's eigenvalues).
fn against_the_independent_map(case: &Case, i: usize, n: usize, n_fd: usize, delta: f64) -> (f64, Vec<f64>, Vec<f64>) {
    let g = case.model.gait;
    let k = g.parameters.len();
    let (body, tail) = reference_rigid(g, &case.values[..k]);
    let beat = 1.0 / body.f;
    let p = case.exact().turn(&case.roots[i], i, &accurate(1e-12)).unwrap();
    let ours = multiplier_moduli(&p);
    match case.model.body_of(&case.values) {
        None => {
            let fish = case.body.unwrap();
            let acc =
                |t: f64, y: [f64; 2]| reference_accelerations_with(&tail, &body, fish, Drag::Square, t, y[0], y[1]);
            let y0 = [p.start[0], p.start[1]];
            let end = beat_map(&acc, y0, beat, n);
            let scale = [p.v.abs(), p.omega1.abs()];
            let residual = (0..2).map(|j| (end[j] - y0[j]).abs() / scale[j]).fold(0.0, f64::max);
            let phi = monodromy(&acc, y0, beat, n_fd, scale.map(|s| delta * s));
            (residual, ours, moduli(&phi))
        }
        Some(b) => {
            let fish = Body { mass: b.mass, inertia: b.inertia };
            let lateral =
                Lateral { area: b.s_lat, c_lat: b.c_lat, c_l: b.c_l, added: [b.m_x, b.m_z, b.j_a], c_m: b.c_m };
            let acc = |t: f64, y: [f64; 3]| reference_accelerations_slipping(&tail, &body, fish, lateral, t, y);
            let y0 = [p.start[0], p.start[1], p.start[2]];
            let end = beat_map(&acc, y0, beat, n);
            let speed = p.v.hypot(p.u.unwrap());
            let scale = [speed, speed, p.omega1.abs()];
            let residual = (0..3).map(|j| (end[j] - y0[j]).abs() / scale[j]).fold(0.0, f64::max);
            let phi = monodromy(&acc, y0, beat, n_fd, scale.map(|s| delta * s));
            (residual, ours, moduli(&phi))
        }
    }
}

/// Holds a periodic turn to the independent beat map: residual within 1e-9 of the
/// state's scale, multipliers within `tol`.
fn hold(case: &Case, i: usize, n: usize, n_fd: usize, delta: f64, tol: f64) {
    let (residual, ours, reference) = against_the_independent_map(case, i, n, n_fd, delta);
    println!("{} root {i}: residual {residual:.1e}, |mu| {ours:?} vs {reference:?}", case.model.body.as_str());
    assert!(residual <= 1e-9, "root {i}: the independent beat map moves the orbit by {residual:.1e}");
    for (a, b) in ours.iter().zip(&reference) {
        assert!((a - b).abs() <= tol * b.max(1.0), "root {i}: multipliers {ours:?} vs {reference:?}");
    }
}

/// The orbit is a fixed point of an independent beat map: the reference's
/// inertial-frame forces (no generated coefficients, no tabulated forcing), the
/// body's equations written out by hand, classical Runge–Kutta with Richardson
/// extrapolation — an unstable turn of the paper's body (v² drag, tan2010-sim) and
/// the stable turn of the planar body (tan2010-exp): the residual within 1e-9 of the
/// state's scale, the Floquet multipliers (finite differences of that map) within
/// 1e-5. The exhaustive tier checks every root of both bodies at both robots.
#[test]
fn the_periodic_turns_are_fixed_points_of_an_independent_beat_map() {
    let fish = Body { mass: 0.3, inertia: 1e-3 };
    let paper = Case::paper("tan2010-sim", fish);
    assert_eq!(paper.roots[1].stability, Stability::Unstable);
    hold(&paper, 1, 200, 100, 1e-4, 1e-5);
    hold(&Case::planar("tan2010-exp"), 0, 200, 100, 1e-4, 1e-5);
}

#[test]
#[ignore = "exhaustive tier: every root of the paper's and the planar body at both robots against the independent beat map (~1 min in release)"]
fn every_periodic_turn_is_a_fixed_point_of_an_independent_beat_map() {
    let fish = Body { mass: 0.3, inertia: 1e-3 };
    for preset in ["tan2010-sim", "tan2010-exp"] {
        for case in [Case::paper(preset, fish), Case::planar(preset)] {
            for i in 0..case.roots.len() {
                hold(&case, i, 400, 400, 1e-6, 1e-5);
            }
        }
    }
}

/// The start state of a simulation from `y0` (`(v, ω1)` or `(u, v, ω1)`).
fn options(fish: Body, y0: &[f64], beats: f64, beat: f64, slip: Option<Sideslip>, tolerance: f64) -> simulate::Options {
    let (v, w1) = if y0.len() == 3 { (y0[1], y0[2]) } else { (y0[0], y0[1]) };
    simulate::Options {
        body: fish,
        initial: (v, w1),
        duration: beats * beat,
        sample: beat,
        drag: Drag::Square,
        tolerance,
        sideslip: slip.map(|s| Sideslip { initial_u: if y0.len() == 3 { y0[0] } else { 0.0 }, ..s }),
    }
}

/// The circle through the last three beat-start positions of a run sampled once a
/// beat: the chord of the last beat and its heading change.
fn chord_radius(sim: &simulate::Simulation) -> f64 {
    let n = sim.samples.len();
    let (a, b) = (&sim.samples[n - 2], &sim.samples[n - 1]);
    let chord = (b.x - a.x).hypot(b.z - a.z);
    let dpsi = b.heading - a.heading;
    let r = chord / (2.0 * (0.5 * dpsi).sin().abs());
    if sim.summary.mean_v * sim.summary.mean_omega1 < 0.0 {
        -r
    } else {
        r
    }
}

/// A stable periodic turn is where a long simulation settles: started on the
/// averaged root, `simulate` (Dormand–Prince at 1e-12, the v² drag) runs until its
/// beats agree; its cycle means of ω1 and v, and the radius of the circle through
/// its beat-start positions, equal the periodic turn's to 1e-9 — the paper's body
/// (tan2010-sim and tan2010-exp robots, 0.3 kg) and the planar body (tan2010-exp).
#[test]
fn a_stable_periodic_turn_is_where_a_long_simulation_settles() {
    let fish = Body { mass: 0.3, inertia: 1e-3 };
    // |mu| < 0.98 per beat: 1500 beats take a 10 % start below 1e-13
    for (case, beats) in [
        (Case::paper("tan2010-sim", fish), 1500.0),
        (Case::paper("tan2010-exp", fish), 400.0),
        (Case::planar("tan2010-exp"), 400.0),
    ] {
        let root = &case.roots[0];
        let p = case.exact().turn(root, 0, &accurate(1e-12)).unwrap();
        assert_eq!(p.stability, Stability::Stable);
        let y0 = match root.planar {
            Some(pl) => vec![pl.u, root.v, root.omega1],
            None => vec![root.v, root.omega1],
        };
        let sim = case.simulate(&y0, beats, 1e-12);
        let s = &sim.summary;
        assert!(s.settled);
        let mut errs = vec![
            (s.mean_omega1 - p.omega1).abs() / p.omega1.abs(),
            (s.mean_v - p.v).abs() / p.v.abs(),
            (chord_radius(&sim) - p.radius.unwrap()).abs() / p.radius.unwrap().abs(),
        ];
        if let (Some(slip), Some(u)) = (s.sideslip, p.u) {
            errs.push((slip.mean_u - u).abs() / u.abs());
        }
        println!("omega1 {} vs {} ({errs:?})", s.mean_omega1, p.omega1);
        assert!(errs.iter().all(|&e| e <= 1e-9), "{errs:?}");
        // and the averaged root is off by percents: the check can tell them apart
        assert!((root.omega1 - p.omega1).abs() > 1e-2 * p.omega1.abs());
    }
}

/// The largest relative distance of the states at the beat boundaries of `sim`
/// from `y0`, per beat.
fn departures(sim: &simulate::Simulation, y0: &[f64], scale: &[f64]) -> Vec<f64> {
    sim.samples
        .iter()
        .map(|s| {
            let y: Vec<f64> = if y0.len() == 3 { vec![s.u.unwrap(), s.v, s.omega1] } else { vec![s.v, s.omega1] };
            (0..y0.len()).map(|j| (y[j] - y0[j]).abs() / scale[j]).fold(0.0, f64::max)
        })
        .collect()
}

/// An unstable periodic turn (which no simulation settles into): integrated by
/// `simulate` from the shooting's state, it comes back after one beat within 1e-12
/// of the state's scale, and a small offset grows by the largest Floquet multiplier
/// per beat (within 1 %) — an unstable turn and a saddle of the paper's body, and a
/// saddle of the planar body.
#[test]
fn an_unstable_periodic_turn_stays_for_a_beat_and_leaves_at_its_multipliers_rate() {
    let fish = Body { mass: 0.3, inertia: 1e-3 };
    for case in [Case::paper("tan2010-sim", fish), Case::paper("tan2010-exp", fish), Case::planar("tan2010-exp")] {
        let i = 1;
        let p = case.exact().turn(&case.roots[i], i, &accurate(1e-13)).unwrap();
        assert_ne!(p.stability, Stability::Stable);
        let scale: Vec<f64> = if p.start.len() == 3 {
            let s = p.v.hypot(p.u.unwrap());
            vec![s, s, p.omega1.abs()]
        } else {
            vec![p.v.abs(), p.omega1.abs()]
        };
        let back = departures(&case.simulate(&p.start, 1.0, 1e-13), &p.start, &scale)[1];
        // a small offset of the start, followed for 60 beats
        let mut off = p.start.clone();
        off[0] += 1e-10 * scale[0];
        let d = departures(&case.simulate(&off, 60.0, 1e-13), &p.start, &scale);
        // the growth per beat once the largest multiplier dominates, before the
        // departure is large enough to feel the nonlinearity
        let window: Vec<usize> = (6..d.len()).filter(|&k| d[k] < 1e-4 && d[k] > 1e-8).collect();
        assert!(window.len() >= 5, "too few beats to measure the growth: {d:?}");
        let (a, b) = (window[0], *window.last().unwrap());
        let rate = (d[b] / d[a]).powf(1.0 / (b - a) as f64);
        let mu = multiplier_moduli(&p)[0];
        println!("{:?} root {i}: back after a beat within {back:.1e}; growth {rate:.5} vs |mu| {mu:.5}", p.stability);
        assert!(back <= 1e-12, "the orbit does not close: {back:.1e}");
        assert!((rate - mu).abs() <= 0.01 * mu, "growth {rate} per beat, largest multiplier {mu}");
    }
}

/// As λ → 0 the orbit tends to the averaged root linearly in λ: the cycle means'
/// differences from the root, divided by λ, at λ = 1e-3, 2e-3, 4e-3 change
/// linearly (Richardson: the successive differences of the slope double), and the
/// extrapolated slope at λ = 0 is finite and of the sign of the averaging error at
/// the body's own inertia.
#[test]
fn the_orbit_tends_to_the_averaged_root_linearly_in_lambda() {
    let fish = Body { mass: 0.3, inertia: 1e-3 };
    let (model, values, roots) = paper("tan2010-sim");
    let (m3, v3, r3) = planar("tan2010-exp");
    for (model, values, root, body) in [(&model, &values, &roots[0], Some(fish)), (&m3, &v3, &r3[0], None)] {
        let ex = exact(model, values, body);
        let lambdas = [1e-3, 2e-3, 4e-3, 1.0];
        let (orbits, failure) = ex.along(root, 0, &lambdas, &accurate(1e-13));
        assert!(failure.is_none(), "{failure:?}");
        for (name, get, at) in [
            ("omega1", (|p: &PeriodicTurn| p.omega1) as fn(&PeriodicTurn) -> f64, root.omega1),
            ("v", |p: &PeriodicTurn| p.v, root.v),
        ] {
            let s: Vec<f64> = orbits[..3].iter().zip(&lambdas).map(|(o, l)| (get(o) - at) / (l * at)).collect();
            let ratio = (s[1] - s[2]) / (s[0] - s[1]);
            let slope0 = 2.0 * s[0] - s[1];
            let at_one = (get(&orbits[3]) - at) / at;
            println!(
                "{name}: slopes {s:?}; difference ratio {ratio:.3}; slope at 0 {slope0:.4}; at lambda 1 {at_one:.4}"
            );
            assert!((ratio - 2.0).abs() <= 0.1, "{name}: not linear in lambda: {s:?}");
            assert!((s[0] - slope0).abs() <= 0.02 * slope0.abs(), "{name}: {s:?}");
            assert!(slope0 * at_one > 0.0);
        }
    }
}

/// The Floquet multipliers against finite differences of `simulate` over one beat
/// (central differences of the start, Dormand–Prince at 1e-13, nalgebra's
/// eigenvalues): every root of the paper's body at two robots and of the planar
/// body, to 1e-6.
#[test]
fn floquet_multipliers_match_finite_differences_of_simulate() {
    let fish = Body { mass: 0.3, inertia: 1e-3 };
    let mut checked = 0;
    for preset in ["tan2010-sim", "tan2010-exp"] {
        for case in [Case::paper(preset, fish), Case::planar(preset)] {
            let ex = case.exact();
            for (i, root) in case.roots.iter().enumerate() {
                let Ok(p) = ex.turn(root, i, &accurate(1e-12)) else { continue };
                let k = p.start.len();
                let end = |y: &[f64]| -> Vec<f64> {
                    let s = case.simulate(y, 1.0, 1e-13);
                    let last = s.samples.last().unwrap();
                    if k == 3 {
                        vec![last.u.unwrap(), last.v, last.omega1]
                    } else {
                        vec![last.v, last.omega1]
                    }
                };
                let mut phi = nalgebra::DMatrix::<f64>::zeros(k, k);
                let h = 1e-6 * p.start.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                for j in 0..k {
                    let (mut a, mut b) = (p.start.clone(), p.start.clone());
                    a[j] += h;
                    b[j] -= h;
                    let (ea, eb) = (end(&a), end(&b));
                    for r in 0..k {
                        phi[(r, j)] = (ea[r] - eb[r]) / (2.0 * h);
                    }
                }
                let mut reference: Vec<f64> = phi.complex_eigenvalues().iter().map(|z| z.norm()).collect();
                reference.sort_by(|a, b| b.total_cmp(a));
                let ours = multiplier_moduli(&p);
                println!("{} root {i}: {ours:?} vs {reference:?}", if k == 3 { "planar" } else { "paper" });
                for (a, b) in ours.iter().zip(&reference) {
                    assert!((a - b).abs() <= 1e-6 * b.max(1.0), "root {i}: {ours:?} vs {reference:?}");
                }
                // and the class they give
                let class = if ours.iter().all(|&m| m < 1.0) {
                    Stability::Stable
                } else if ours.iter().all(|&m| m > 1.0) {
                    Stability::Unstable
                } else {
                    Stability::Saddle
                };
                assert_eq!(p.stability, class);
                checked += 1;
            }
        }
    }
    assert!(checked >= 8, "only {checked} periodic turns checked");
}

/// A branch that folds back in λ is reported with the λ it reached, not replaced by
/// another orbit: on a very light robot (tan2010-exp, 1 g and 3.3e-6 kg·m²) the
/// stable turn and the backward saddle of the averaged model meet and annihilate at
/// the same λ ≈ 0.435, where their largest multipliers meet at 1.
#[test]
fn a_fold_in_lambda_is_reported_where_the_turns_meet() {
    let (model, values, roots) = paper("tan2010-exp");
    let ex = exact(&model, &values, Some(Body { mass: 1e-3, inertia: 1e-3 / 300.0 }));
    let opts = Options::default();
    let folds: Vec<f64> = (0..2)
        .map(|i| match ex.turn(&roots[i], i, &opts) {
            Err(Failure::Fold { lambda }) => lambda,
            other => panic!("root {i}: expected a fold, got {other:?}"),
        })
        .collect();
    println!("folds at {folds:?}");
    assert!((folds[0] - folds[1]).abs() <= 1e-3 * folds[0], "{folds:?}");
    assert!(folds[0] > 0.1 && folds[0] < 0.9);
    // approaching the fold the two orbits come together, their largest multipliers
    // towards 1 from either side
    let mut last = (f64::INFINITY, f64::INFINITY);
    for gap in [1e-2, 1e-3, 1e-4] {
        let near = (1.0 - gap) * folds[0].min(folds[1]);
        let (a, fa) = ex.along(&roots[0], 0, &[near], &opts);
        let (b, fb) = ex.along(&roots[1], 1, &[near], &opts);
        assert!(fa.is_none() && fb.is_none(), "{fa:?} {fb:?}");
        let (ma, mb) = (multiplier_moduli(&a[0])[0], multiplier_moduli(&b[0])[0]);
        let apart = (a[0].omega1 - b[0].omega1).abs() + (a[0].v - b[0].v).abs() / a[0].v.abs().max(b[0].v.abs());
        println!("at lambda {near}: |mu| {ma} and {mb}; apart {apart:.3e}");
        assert!(ma < 1.0 && mb > 1.0);
        assert!(mb - ma < last.0 && apart < last.1, "not coming together");
        last = (mb - ma, apart);
    }
    // past the fold there is no orbit on the branch
    let (_, f) = ex.along(&roots[0], 0, &[1.01 * folds[0]], &opts);
    assert!(matches!(f, Some(Failure::Fold { .. })), "{f:?}");
}

/// Bad setups are refused before any work.
#[test]
fn bad_setups_are_refused() {
    let (model, values, _) = paper("tan2010-sim");
    assert!(Exact::new(&model, &values, &Setup::new(None)).is_err());
    for (m, j) in [(0.0, 1e-3), (0.3, -1.0), (f64::NAN, 1e-3)] {
        assert!(Exact::new(&model, &values, &Setup::new(Some(Body { mass: m, inertia: j }))).is_err());
    }
    let mut s = Setup::new(Some(Body { mass: 0.3, inertia: 1e-3 }));
    s.options.accuracy = 1e-16;
    assert!(Exact::new(&model, &values, &s).is_err());
    let (model, values, _) = planar("tan2010-sim");
    assert!(Exact::new(&model, &values, &Setup::new(Some(Body { mass: 0.3, inertia: 1e-3 }))).is_err());
    assert!(Exact::new(&model, &values, &Setup::new(None)).is_ok());
}
