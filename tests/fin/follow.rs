//! `follow --gait fin` with the fin free (`fishturn::follow::follow_free_fin`):
//! the closed loop replayed as `simulate`'s schedule of its own commands (the
//! free fin's stretches, each built afresh, the fin's state carried by the
//! schedule), and a fin of 1e20 Pa steered as the rigid tail is (the generated
//! rigid tail's closed-form path, integrated by Dormand–Prince).

use std::f64::consts::FRAC_PI_2;

use fishturn::fin_gait::SPEC;
use fishturn::fin_swim::{simulate_segments, FinLoads, FreeFin, DEFAULT_STEPS_PER_BEAT};
use fishturn::follow::{follow, follow_free_fin, Follow, FollowOptions, Task};
use fishturn::gait::GaitSpec;
use fishturn::simulate::{Body, Drag, Options, Segment, Sideslip, DEFAULT_TOLERANCE};

/// The robot's planar body, its sideslip included.
fn plant(duration: f64, v0: f64) -> Options {
    let b = fishturn::body::preset("tan2010-exp").unwrap().body;
    Options {
        body: Body { mass: b.mass, inertia: b.inertia },
        initial: (v0, 0.0),
        duration,
        sample: 1.0 / 32.0,
        drag: Drag::Abs,
        tolerance: DEFAULT_TOLERANCE,
        sideslip: Some(Sideslip::of(&b, 0.0)),
    }
}

fn options(g: &GaitSpec, task: Task) -> FollowOptions {
    let i = g.index("theta_b").unwrap();
    FollowOptions::new(task, i, (-40f64.to_radians(), 40f64.to_radians()))
}

fn film(settings: &[&str]) -> Vec<f64> {
    let mut v = SPEC.preset("tan2010-exp").unwrap();
    for s in settings {
        SPEC.set(&mut v, s).unwrap();
    }
    v
}

/// The largest difference of two runs' samples, in units of the fin's offset `c`
/// and the frequency.
fn worst(a: &[fishturn::follow::Sample], b: &[fishturn::follow::Sample], c: f64, f: f64) -> f64 {
    let states = |s: &[fishturn::follow::Sample]| -> Vec<[f64; 6]> {
        s.iter().map(|s| [s.x, s.z, s.heading, s.v, s.omega1, s.u.unwrap_or(0.0)]).collect()
    };
    super::worst_gap(&states(a), &states(b), c, f)
}

fn run(values: &[f64], duration: f64, steps: usize, loads: FinLoads) -> (Follow, Options) {
    let p = plant(duration, 0.05);
    (follow_free_fin(values, &p, &options(&SPEC, Task::Heading(FRAC_PI_2)), steps, loads).unwrap(), p)
}

#[test]
fn the_free_fin_in_closed_loop_is_the_schedule_of_its_own_commands() {
    // with either loads: the loop keeps them through every new command
    let v = film(&["theta_b=0", "f=2"]);
    let strip = replay(&v, FinLoads::Strip, 4.0);
    let lighthill = replay(&v, FinLoads::Lighthill, 4.0);
    // the loads change the run
    let c = v[SPEC.index("c").unwrap()];
    let d = worst(&strip.samples, &lighthill.samples, c, 2.0);
    assert!(d > 1e-4, "Lighthill's loads change the closed loop by only {d:e} of scale");
}

/// The closed loop of the free fin loaded by `loads` for `duration` s at 2 Hz,
/// checked against the schedule of its commands.
fn replay(v: &[f64], loads: FinLoads, duration: f64) -> Follow {
    let f = 2.0;
    let (r, p) = run(v, duration, DEFAULT_STEPS_PER_BEAT, loads);
    assert_eq!(r.beats.len(), (duration * f).round() as usize);
    // the controller steered: its commands differ from beat to beat
    let i = SPEC.index("theta_b").unwrap();
    let (lo, hi) = r.summary.command_range;
    assert!(hi - lo > 5f64.to_radians(), "commands {lo} to {hi}");
    // the schedule of those commands, each stretch's fin built afresh from its own
    // held response (here the same modes: its state carries over)
    let first = FreeFin::new(v, &p).unwrap();
    let segs: Vec<Segment> = r
        .beats
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let mut x = v.to_vec();
            x[i] = b.command;
            assert_eq!(FreeFin::new(&x, &p).unwrap().modes(), first.modes(), "beat {k}");
            Segment { start: b.t, beats: (k + 1 < r.beats.len()).then_some(1), values: x }
        })
        .collect();
    let sim = simulate_segments(&segs, &p, DEFAULT_STEPS_PER_BEAT, loads).unwrap().simulation;
    let samples: Vec<fishturn::follow::Sample> = sim
        .samples
        .iter()
        .map(|s| fishturn::follow::Sample {
            t: s.t,
            x: s.x,
            z: s.z,
            heading: s.heading,
            v: s.v,
            omega1: s.omega1,
            u: s.u,
            command: 0.0,
            reference: 0.0,
            frequency: None,
            cross_track: None,
        })
        .collect();
    let c = v[SPEC.index("c").unwrap()];
    let w = worst(&samples, &r.samples, c, f);
    // (measured 3.7e-14)
    assert!(w < 1e-9, "{loads:?}: the replay differs by {w:e} of scale");
    r
}

#[test]
fn a_fin_as_stiff_as_1e20_pa_is_steered_as_the_rigid_tail() {
    let rigid = fishturn::gait::find("rigid").unwrap();
    let v = film(&["E=1e20", "theta_b=0", "f=2"]);
    let mut r = rigid.preset("tan2010-exp").unwrap();
    for name in ["b", "c", "Cd", "rho", "S", "gamma", "f", "L", "theta_b", "theta_0"] {
        r[rigid.index(name).unwrap()] = v[SPEC.index(name).unwrap()];
    }
    // (256 steps per beat, as simulate's test of the limit: measured 1.4e-9 of
    // scale, 7.8e-9 at the default 128)
    let (free, p) = run(&v, 3.0, 256, FinLoads::Strip);
    let reference = follow(rigid, &r, &p, &options(rigid, Task::Heading(FRAC_PI_2))).unwrap();
    let (a, b) = (&free.summary.command_range, &reference.summary.command_range);
    assert!((a.0 - b.0).abs() < 1e-8 && (a.1 - b.1).abs() < 1e-8, "commands {a:?} against {b:?}");
    let c = v[SPEC.index("c").unwrap()];
    let w = worst(&free.samples, &reference.samples, c, 2.0);
    assert!(w < 1e-8, "{w:e} of scale from the rigid tail's closed loop");
}

#[test]
fn steps_per_beat_out_of_range_are_refused() {
    let v = film(&[]);
    let p = plant(1.0, 0.05);
    let o = options(&SPEC, Task::Heading(FRAC_PI_2));
    for steps in [8, 10_000] {
        let e = follow_free_fin(&v, &p, &o, steps, FinLoads::Strip).unwrap_err();
        assert!(e.to_string().contains(&format!("{steps} steps per beat: expected 16 to 8192")), "{e}");
    }
}
