//! The free-swimming fin (`fishturn::fin_swim`, `simulate --gait fin`) in its
//! limits: a fin of 1e20 Pa swims as `simulate --gait rigid` (the generated rigid
//! tail's closed-form path, integrated by Dormand–Prince: another method on
//! another path), and a fin on a held body beats as `fishturn fin` (the periodic
//! state found by Fourier collocation, not by integrating).

use fishturn::fin_gait::{fin_params, SPEC};
use fishturn::fin_swim::{simulate_segments, FinLoads, SwimError};
use fishturn::gait;
use fishturn::simulate::{self, Body, Drag, Options, Segment, Sideslip};

fn fin_point(preset: &str, settings: &[&str]) -> Vec<f64> {
    let mut v = SPEC.preset(preset).unwrap();
    for s in settings {
        SPEC.set(&mut v, s).unwrap();
    }
    v
}

fn options(body: Body, duration: f64, sideslip: Option<Sideslip>) -> Options {
    Options { body, initial: (0.0, 0.0), duration, sample: 0.01, drag: Drag::Abs, tolerance: 1e-10, sideslip }
}

fn default_nodes() -> usize {
    fishturn::fin::FinAccuracy::default().time_nodes
}

fn one(values: &[f64]) -> Vec<Segment> {
    vec![Segment { start: 0.0, beats: None, values: values.to_vec() }]
}

#[test]
fn a_fin_as_stiff_as_1e20_pa_swims_as_the_rigid_tail() {
    let rigid = gait::find("rigid").unwrap();
    let planar = fishturn::body::preset("tan2010-exp").unwrap().body;
    let body = Body { mass: planar.mass, inertia: planar.inertia };
    for (settings, sideslip) in [
        (&["E=1e20", "f=2", "theta_b=20deg", "theta_0=22.5deg"][..], None),
        (&["E=1e20", "f=1.5", "theta_b=-10deg", "theta_0=30deg"][..], Some(Sideslip::of(&planar, 0.0))),
    ] {
        let v = fin_point("tan2010-exp", settings);
        let mut r = rigid.preset("tan2010-exp").unwrap();
        for name in ["b", "c", "Cd", "rho", "S", "gamma", "f", "L", "theta_b", "theta_0"] {
            r[rigid.index(name).unwrap()] = v[SPEC.index(name).unwrap()];
        }
        let f = v[SPEC.index("f").unwrap()];
        let o = options(body, 4.0 / f, sideslip);
        let reference = simulate::simulate(rigid, &r, &o).unwrap();
        // a rigid fin's shape is the shaft's whatever loads it
        for loads in [FinLoads::Strip, FinLoads::Lighthill] {
            let free = simulate_segments(&one(&v), &o, 256, loads).unwrap().simulation;
            let c = v[SPEC.index("c").unwrap()];
            let states = |s: &[simulate::Sample]| -> Vec<[f64; 6]> {
                s.iter().map(|s| [s.x, s.z, s.heading, s.v, s.omega1, s.u.unwrap_or(0.0)]).collect()
            };
            let worst = super::worst_gap(&states(&free.samples), &states(&reference.samples), c, f);
            assert!(worst < 1e-8, "{settings:?}, {loads:?}: {worst:e} of scale from the rigid tail's run");
            let (sa, sb) = (&free.summary, &reference.summary);
            assert!((sa.mean_omega1 - sb.mean_omega1).abs() < 1e-8 * f, "{sa:?} against {sb:?}");
        }
    }
}

#[test]
fn a_fin_on_a_held_body_beats_as_fishturn_fin() {
    let held = Body { mass: 1e12, inertia: 1e12 };
    for settings in [
        &["f=2", "theta_b=20deg", "theta_0=22.5deg"][..],
        &["f=1", "theta_0=40deg", "shaft=0.01", "eta=0.002"],
        &["f=2.5", "thickness=0.0002", "C_D=1.2"],
    ] {
        let v = fin_point("tan2010-exp", settings);
        let p = fin_params(&v);
        let f = p.f;
        // samples at the collocation's phases, where its values are its own
        let mut o = options(held, 3.0 / f, None);
        o.sample = 1.0 / (f * default_nodes() as f64);
        let run = simulate_segments(&one(&v), &o, 256, FinLoads::Strip).unwrap();
        let default = fishturn::fin::periodic_response(&p).unwrap();
        let response = default;
        let modes = response.interpolant();
        let amplitude = response.curvature().amplitude;
        let mut worst = 0.0f64;
        for (s, k) in run.simulation.samples.iter().zip(&run.fin.samples) {
            let phase = std::f64::consts::TAU * f * s.t;
            worst = worst.max((k - modes.at(phase).0[0]).abs() / amplitude);
        }
        // fishturn fin to its own accuracy: its 96 phases are 1.6e-6, 2.2e-6 and
        // 4.1e-6 of the amplitude from those of 384 at these settings, its amplitude
        // 1.1e-6 at the last (its convergence in time is algebraic where the drag
        // changes sign); the run's figures are converged in its steps to 1e-9
        assert!(worst < 5e-6, "{settings:?}: κ̄ {worst:e} of its amplitude from fishturn fin's");
        // the same model: against fishturn fin in the run's discretisation along the
        // fin (its modes and nodes) with 192 phases (1.5e-7 from 384 at the film's
        // default, docs/fin.md), the run is the periodic state to 1e-6
        let acc = fishturn::fin::FinAccuracy { time_nodes: 192, ..response.accuracy };
        let fine = fishturn::fin::periodic_response_from(&p, &acc, None, fishturn::fin::Tolerance::default()).unwrap();
        assert_eq!(fine.accuracy, acc, "{settings:?}: the same modes");
        let fine_modes = fine.interpolant();
        let mut worst = [0.0f64; 3];
        for (s, k) in run.simulation.samples.iter().zip(&run.fin.samples) {
            let phase = std::f64::consts::TAU * f * s.t;
            let beat = ((s.t * f) as usize).min(2);
            worst[beat] = worst[beat].max((k - fine_modes.at(phase).0[0]).abs() / amplitude);
        }
        // (the first beat starts from the 96 phases' state, 1.7e-6 off at the film's
        // default, and decays: the last beat's)
        let worst = worst[2];
        assert!(worst < 1e-6, "{settings:?}: κ̄ {worst:e} of its amplitude from fishturn fin's at 192 phases");
        let (a, b) = (run.fin.curvature, fine.curvature());
        for (x, y) in [(a.amplitude, b.amplitude), (a.bias, b.bias)] {
            assert!((x - y).abs() < 1e-6 * b.amplitude, "{settings:?}: {a:?} against 192 phases' {b:?}");
        }
        // (the run's extremes come from the interpolant of its last beat's steps)
        for (x, y) in [(a.max, b.max), (a.min, b.min)] {
            assert!((x - y).abs() < 2e-6 * b.amplitude, "{settings:?}: {a:?} against 192 phases' {b:?}");
        }
        assert!((a.phase - b.phase).abs() < 1e-6, "{settings:?}: {a:?} against 192 phases' {b:?}");
        let (a, b) = (run.fin.curvature, run.fin.held_curvature);
        assert_eq!(b, response.curvature(), "the held curvature is fishturn fin's");
        for (x, y) in [(a.amplitude, b.amplitude), (a.bias, b.bias), (a.max, b.max), (a.min, b.min)] {
            assert!((x - y).abs() < 2e-6 * b.amplitude, "{settings:?}: {a:?} against {b:?}");
        }
        assert!((a.phase - b.phase).abs() < 2e-6, "{settings:?}: {a:?} against {b:?}");
        // the body did not move
        assert!(run.simulation.samples.iter().all(|s| s.v.abs() < 1e-9 && s.omega1.abs() < 1e-9));
    }
}

#[test]
fn steps_per_beat_out_of_range_are_refused() {
    let v = fin_point("tan2010-exp", &[]);
    let o = options(Body { mass: 0.1, inertia: 1e-4 }, 1.0, None);
    for steps in [0, 15, 8193] {
        assert_eq!(simulate_segments(&one(&v), &o, steps, FinLoads::Strip).unwrap_err(), SwimError::Steps(steps));
    }
}

/// The robot's planar body, the film at 2 Hz, θb = 20°, θ0 = 22.5°: the gait's
/// values, the options and the averaged root to start from.
fn robot() -> (Vec<f64>, Options, (f64, f64, f64)) {
    let v = fin_point("tan2010-exp", &["f=2", "theta_b=20deg", "theta_0=22.5deg"]);
    let planar = fishturn::body::preset("tan2010-exp").unwrap().body;
    let body = Body { mass: planar.mass, inertia: planar.inertia };
    let r = fishturn::planar::gait_turns(&SPEC, &v, &planar).unwrap().roots[0];
    let o = options(body, 1.0, Some(Sideslip::of(&planar, 0.0)));
    (v, o, (r.v, r.omega1, r.planar.map_or(0.0, |p| p.u)))
}

#[test]
#[ignore = "exhaustive tier: 200 beats of the free fin (about 15 s), the multipliers against their decay"]
fn the_periodic_turn_is_where_a_long_run_settles() {
    let (v, o, start) = robot();
    let turn = fishturn::fin_swim::periodic_turn(&v, &o, start, 128).unwrap();
    assert!(turn.stable, "{turn:?}");
    let mut long = o;
    long.duration = 100.0;
    long.initial = (start.0, start.1);
    long.sideslip = long.sideslip.map(|s| Sideslip { initial_u: start.2, ..s });
    // samples at the beat starts
    let f = fin_params(&v).f;
    long.sample = 1.0 / f;
    let run = simulate_segments(&one(&v), &long, 128, FinLoads::Strip).unwrap().simulation;
    let sim = run.summary;
    assert!(sim.settled, "{sim:?}");
    // the Floquet multipliers against the run's decay onto the turn (Prony's
    // method): once the faster modes have died out, the change of ω1 from beat start
    // to beat start, c_k, is that of the largest pair λ, λ̄ alone, so that
    // c_{k+2} = 2 Re λ · c_{k+1} − |λ|² c_k; the two coefficients by least squares
    // from beat 60 (from beat 40 a slower part is still there: 0.8562 ± 0.0134i) to
    // where c_k nears rounding. Measured: 0.85664 ± 0.01444i against the beat map's
    // 0.85666 ± 0.01447i
    let starts: Vec<f64> = run.samples.iter().map(|s| s.omega1).collect();
    let change: Vec<f64> = starts.windows(2).map(|w| w[1] - w[0]).collect();
    let floor = 1e-9 * turn.omega1.abs();
    let end = change.iter().skip(60).position(|c| c.abs() < floor).map_or(change.len(), |p| p + 60);
    assert!(end >= 90, "beats to fit: {change:?}");
    let (mut m, mut r) = ([[0.0f64; 2]; 2], [0.0f64; 2]);
    for k in 60..end - 2 {
        let (x, y, z) = (change[k + 1], change[k], change[k + 2]);
        m[0][0] += x * x;
        m[0][1] += x * y;
        m[1][1] += y * y;
        r[0] += x * z;
        r[1] += y * z;
    }
    let det = m[0][0] * m[1][1] - m[0][1] * m[0][1];
    let (a, b) = ((r[0] * m[1][1] - r[1] * m[0][1]) / det, (m[0][0] * r[1] - m[0][1] * r[0]) / det);
    // z² − a z − b = 0
    let disc = 0.25 * a * a + b;
    let fitted = if disc < 0.0 { [0.5 * a, (-disc).sqrt()] } else { [0.5 * a + disc.sqrt(), 0.0] };
    let largest = turn.multipliers[0];
    assert!(
        (fitted[0] - largest[0]).hypot(fitted[1] - largest[1].abs()) < 5e-4,
        "the run's decay {fitted:?} against the largest multiplier {largest:?}"
    );
    for (a, b) in
        [(turn.omega1, sim.mean_omega1), (turn.v, sim.mean_v), (turn.u.unwrap(), sim.sideslip.unwrap().mean_u)]
    {
        assert!((a - b).abs() < 1e-6 * b.abs(), "periodic {a} against the run's cycle means {b}");
    }
}

#[test]
#[ignore = "exhaustive tier: 200 beats of the free fin with Lighthill's loads (about 15 s)"]
fn with_lighthill_s_loads_the_periodic_turn_is_where_a_long_run_settles() {
    let (v, o, start) = robot();
    let model = fishturn::fin_swim::FreeFin::new(&v, &o).unwrap().with_loads(FinLoads::Lighthill);
    let turn = fishturn::fin_swim::periodic_turn_of(model, start, 128).unwrap();
    assert!(turn.stable, "{turn:?}");
    let strip = fishturn::fin_swim::periodic_turn(&v, &o, start, 128).unwrap();
    assert!((turn.omega1 - strip.omega1).abs() > 1e-3 * strip.omega1.abs(), "{turn:?} against {strip:?}");
    let mut long = o;
    long.duration = 100.0;
    long.initial = (start.0, start.1);
    long.sideslip = long.sideslip.map(|s| Sideslip { initial_u: start.2, ..s });
    long.sample = 1.0 / fin_params(&v).f;
    let sim = simulate_segments(&one(&v), &long, 128, FinLoads::Lighthill).unwrap().simulation.summary;
    assert!(sim.settled, "{sim:?}");
    for (a, b) in
        [(turn.omega1, sim.mean_omega1), (turn.v, sim.mean_v), (turn.u.unwrap(), sim.sideslip.unwrap().mean_u)]
    {
        assert!((a - b).abs() < 1e-6 * b.abs(), "periodic {a} against the run's cycle means {b}");
    }
}

#[test]
#[ignore = "exhaustive tier: the periodic turn at 32 to 1024 steps per beat (about a minute)"]
fn the_free_fin_s_turn_converges_in_the_steps_per_beat() {
    let (v, o, start) = robot();
    let fine = fishturn::fin_swim::periodic_turn(&v, &o, start, 1024).unwrap();
    for steps in [32, 64, 128, 256, 512] {
        let t = fishturn::fin_swim::periodic_turn(&v, &o, start, steps).unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let (dw, dv, dk) =
            (rel(t.omega1, fine.omega1), rel(t.v, fine.v), rel(t.curvature.amplitude, fine.curvature.amplitude));
        eprintln!("| {steps} | {dw:.1e} | {dv:.1e} | {dk:.1e} |");
        if steps == fishturn::fin_swim::DEFAULT_STEPS_PER_BEAT {
            // the default's figures within 1e-6 of the step-converged ones (docs/fin.md)
            assert!(dw.max(dv).max(dk) < 1e-6, "{steps} steps: {dw:e} {dv:e} {dk:e}");
        }
    }
}
