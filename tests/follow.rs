//! Closed-loop runs (`fishturn::follow`): the checks of docs/control.md, on the
//! tan2010-exp rigid tail with M = 0.3 kg, J = 1e-3 kg·m².

use std::f64::consts::FRAC_PI_2;

use fishturn::follow::{follow, Follow, FollowOptions, Gains, SpeedHold, Task};
use fishturn::gait::GaitSpec;
use fishturn::simulate::{self, Body, Drag, Options, Segment, Sideslip, DEFAULT_TOLERANCE};

fn setup() -> (&'static GaitSpec, Vec<f64>, usize) {
    let g = fishturn::gait::find("rigid").unwrap();
    let mut values = g.preset("tan2010-exp").unwrap();
    let i = g.index("theta_b").unwrap();
    values[i] = 0.0;
    (g, values, i)
}

/// Straight swimming at the averaged model's speed, as `fishturn follow` starts by default.
fn plant(duration: f64, sideslip: bool) -> Options {
    let (g, values, _) = setup();
    let r = fishturn::turns::gait_turns(g, &values).unwrap();
    let v0 = r.roots.iter().find(|t| t.settles()).unwrap().v;
    Options {
        body: Body { mass: 0.3, inertia: 1e-3 },
        initial: (v0, 0.0),
        duration,
        sample: 1.0 / 16.0,
        drag: Drag::Abs,
        tolerance: DEFAULT_TOLERANCE,
        sideslip: sideslip.then(|| Sideslip { area: 0.004, coefficient: 1.2, ..Default::default() }),
    }
}

fn options(task: Task, feedforward: bool) -> FollowOptions {
    let (g, _, i) = setup();
    let p = &g.parameters[i];
    FollowOptions { feedforward, ..FollowOptions::new(task, i, (p.min, p.max)) }
}

fn run(task: Task, feedforward: bool, duration: f64, sideslip: bool) -> Follow {
    let (g, values, _) = setup();
    follow(g, &values, &plant(duration, sideslip), &options(task, feedforward)).unwrap()
}

/// A closed-loop run's commands as a gait schedule: one stretch per beat at the
/// parameter `i` and the frequency the controller chose for it.
fn replay(r: &Follow, values: &[f64], i: usize) -> Vec<Segment> {
    let fi = fishturn::gait::find("rigid").unwrap().index("f").unwrap();
    r.beats
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let mut v = values.to_vec();
            v[i] = b.command;
            v[fi] = b.frequency;
            Segment { start: b.t, beats: (k + 1 < r.beats.len()).then_some(1), values: v }
        })
        .collect()
}

#[test]
fn a_closed_loop_run_is_the_schedule_of_its_own_commands() {
    // the commands the controller chose, replayed through `simulate`'s schedules
    // (another code path: segments, re-tabulation, restarts), give the same trajectory
    let (g, values, i) = setup();
    for sideslip in [false, true] {
        let p = plant(30.0, sideslip);
        let r = follow(g, &values, &p, &options(Task::Heading(FRAC_PI_2), true)).unwrap();
        let segs = replay(&r, &values, i);
        let sim = simulate::simulate_segments(g, &segs, &p).unwrap();
        assert_eq!(sim.samples.len(), r.samples.len());
        let mut worst: f64 = 0.0;
        for (a, b) in sim.samples.iter().zip(&r.samples) {
            assert_eq!(a.t, b.t);
            for (x, y, scale) in [(a.x, b.x, 1.0), (a.z, b.z, 1.0), (a.heading, b.heading, 1.0), (a.v, b.v, 0.1)] {
                worst = worst.max((x - y).abs() / scale);
            }
            assert_eq!(b.command, sim.values_at(b.t)[i], "t = {}", b.t);
        }
        assert!(worst <= 1e-9, "sideslip {sideslip}: the replay differs by {worst:e}");
    }
}

#[test]
fn a_right_angle_heading_change_settles_within_2_degrees_and_the_map_earns_its_keep() {
    let with = run(Task::Heading(FRAC_PI_2), true, 60.0, false);
    let without = run(Task::Heading(FRAC_PI_2), false, 60.0, false);
    let (s, n) = (&with.summary, &without.summary);
    // measured: 18 beats (9.0 s), overshoot 0.01 % (of the beats' mean headings)
    assert!(s.settling_beats.unwrap() <= 20, "{s:?}");
    assert!(s.overshoot.unwrap() < 0.10 && s.final_error.unwrap().abs() < 1e-6, "{s:?}");
    // without the feedforward the same feedback follows the reference three times worse
    // (RMS 3.4° against 1.1°) and overshoots a hundred times more (0.99 %; settling: 16
    // beats, about as fast)
    assert!(n.rms_error.unwrap() > 2.5 * s.rms_error.unwrap(), "{:?} vs {:?}", n.rms_error, s.rms_error);
    assert!(n.overshoot.unwrap() > 3.0 * s.overshoot.unwrap(), "{n:?}");
    // turning the other way (against the start-up's yaw kick) the feedback alone also
    // settles later: measured 27 beats against 16
    let with = run(Task::Heading(-FRAC_PI_2), true, 60.0, false).summary;
    let without = run(Task::Heading(-FRAC_PI_2), false, 60.0, false).summary;
    assert!(with.settling_beats.unwrap() <= 20 && with.overshoot.unwrap() < 0.10, "{with:?}");
    assert!(without.settling_beats.unwrap() >= with.settling_beats.unwrap() + 6, "{without:?} vs {with:?}");
    // a held turn rate: the feedforward reaches it within 2 % in 6 s, the feedback alone in 9 s
    let with = run(Task::TurnRate(-0.3), true, 60.0, false);
    let without = run(Task::TurnRate(-0.3), false, 60.0, false);
    let (a, b) = (with.summary.rate_settling_time.unwrap(), without.summary.rate_settling_time.unwrap());
    assert!(b >= a + 2.0, "{a} s with the feedforward, {b} s without");
    assert!(with.summary.rate_error.unwrap().abs() < 1e-6);
}

#[test]
fn plants_that_slip_sideways_still_settle_on_the_heading() {
    // the controller knows only the paper's model; measured: 19 beats with the lateral
    // drag alone, 28 with the whole planar body (its own M, J and added masses)
    let r = run(Task::Heading(FRAC_PI_2), true, 60.0, true);
    let s = &r.summary;
    assert!(s.settling_beats.unwrap() <= 25 && s.overshoot.unwrap() < 0.10, "{s:?}");
    let (g, values, _) = setup();
    let b = fishturn::body::preset("tan2010-exp").unwrap().body;
    let mut p = plant(60.0, false);
    p.body = Body { mass: b.mass, inertia: b.inertia };
    p.sideslip = Some(Sideslip::of(&b, 0.0));
    let r = follow(g, &values, &p, &options(Task::Heading(FRAC_PI_2), true)).unwrap();
    let s = &r.summary;
    assert!(s.settling_beats.unwrap() <= 32 && s.overshoot.unwrap() < 0.10, "{s:?}");
    // its head wobbles by more than the band: settling is judged on the beats' means
    assert!(s.wobble.unwrap() > 1.0f64.to_radians(), "{s:?}");
}

#[test]
fn an_orbit_keeps_its_radius_with_and_without_sideslip() {
    for (radius, sideslip) in [(0.5, false), (0.5, true), (-1.0, false), (-1.0, true)] {
        let r = run(Task::Circle { radius, centre: None }, true, 300.0, sideslip);
        let s = &r.summary;
        assert!(s.radius_error.unwrap().abs() < 0.05, "R = {radius}, sideslip {sideslip}: {s:?}");
        assert!(!s.blew_up && s.infeasible.is_none());
    }
}

#[test]
fn a_square_of_two_metres_is_followed_without_missing_a_waypoint() {
    let square = vec![(0.0, 2.0), (-2.0, 2.0), (-2.0, 0.0), (0.0, 0.0)];
    let r = run(Task::Waypoints(square.clone()), true, 400.0, false);
    let s = &r.summary;
    assert!(s.waypoints.iter().all(|w| w.reached.is_some() && !w.missed), "{s:?}");
    // measured: RMS 0.033 m, largest 0.195 m (the corners, cut at the acceptance radius)
    assert!(s.rms_cross_track.unwrap() < 0.05 && s.max_cross_track.unwrap() < 0.25, "{s:?}");
    // the run ends at the last waypoint
    assert!(s.duration < 400.0);
    let r = run(Task::Waypoints(square), true, 600.0, true);
    assert!(r.summary.waypoints.iter().all(|w| w.reached.is_some()), "{:?}", r.summary);
}

#[test]
fn a_map_built_with_the_wrong_drag_is_corrected_by_the_feedback() {
    let (g, values, _) = setup();
    let cd = g.index("Cd").unwrap();
    for factor in [0.5, 1.5] {
        let mut wrong = values.clone();
        wrong[cd] *= factor;
        let mut o = options(Task::Heading(FRAC_PI_2), true);
        o.map_values = Some(wrong.clone());
        let r = follow(g, &values, &plant(60.0, false), &o).unwrap();
        let s = &r.summary;
        assert!(s.settling_beats.unwrap() <= 30 && s.overshoot.unwrap() < 0.10, "Cd x {factor}: {s:?}");
        let mut o = options(Task::Circle { radius: 0.5, centre: None }, true);
        o.map_values = Some(wrong);
        let r = follow(g, &values, &plant(300.0, false), &o).unwrap();
        assert!(r.summary.radius_error.unwrap().abs() < 0.05, "Cd x {factor}: {:?}", r.summary);
    }
}

#[test]
fn a_turn_tighter_than_the_gait_can_make_is_reported() {
    let r = run(Task::TurnRate(-0.8), true, 30.0, false);
    let why = r.summary.infeasible.as_deref().unwrap();
    assert!(why.contains("-0.8") && why.contains("beyond"), "{why}");
    assert!(r.summary.saturated_beats > 50);
    let r = run(Task::Circle { radius: 0.05, centre: None }, true, 30.0, false);
    assert!(r.summary.infeasible.as_deref().unwrap().contains("tighter"));
}

#[test]
fn bad_tasks_are_refused_before_any_work() {
    let (g, values, _) = setup();
    let p = plant(30.0, false);
    for (task, needle) in [
        (Task::Heading(f64::NAN), "heading"),
        (Task::TurnRate(f64::INFINITY), "turn rate"),
        (Task::Circle { radius: 0.0, centre: None }, "zero"),
        (Task::Waypoints(vec![(0.0, 2.0), (0.0, 2.1)]), "waypoint 1"),
        (Task::Waypoints(vec![]), "no waypoints"),
    ] {
        let e = follow(g, &values, &p, &options(task, true)).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
    let mut o = options(Task::Heading(1.0), true);
    o.limits = (-2.0, 0.5);
    assert!(follow(g, &values, &p, &o).unwrap_err().to_string().contains("lower limit"));
    let mut o = options(Task::Heading(1.0), true);
    o.gains = Some(Gains { kp: -1.0, ki: 0.0, kd: 0.0 });
    assert!(follow(g, &values, &p, &o).unwrap_err().to_string().contains("k_p"));
}

/// The designed gains on the linearised yaw model as the controller meets it —
/// once per beat, the command held, the heading a beat's mean advanced by half a
/// beat: the one-beat map of `(ψ_k, ω_k, ψ_{k−1}, ψ̄_{k−1}, ∫e)` built by
/// integrating `T ω̇ = −ω + K p`, `ψ̇ = ω` with small RK4 steps (not the
/// continuous-time pole placement the gains come from), its eigenvalues inside
/// the unit circle and decaying at least half as fast as the designed `e^{−λh}`.
fn per_beat_spectral_radius(t: f64, k: f64, h: f64, g: Gains) -> f64 {
    let step = |x: [f64; 5]| -> [f64; 5] {
        let [psi, w, psi_before, mean_before, integral] = x;
        let w_bar = (psi - psi_before) / h;
        let measured = mean_before + w_bar * h / 2.0;
        let e = -measured;
        let p = (g.kp * e + g.ki * integral - g.kd * w_bar) / k;
        let n = 2000;
        let dt = h / n as f64;
        let f = |y: [f64; 2]| [y[1], (-y[1] + k * p) / t];
        let (mut y, mut mean) = ([psi, w], 0.0);
        for _ in 0..n {
            let k1 = f(y);
            let k2 = f([y[0] + 0.5 * dt * k1[0], y[1] + 0.5 * dt * k1[1]]);
            let k3 = f([y[0] + 0.5 * dt * k2[0], y[1] + 0.5 * dt * k2[1]]);
            let k4 = f([y[0] + dt * k3[0], y[1] + dt * k3[1]]);
            let next = [
                y[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                y[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ];
            mean += 0.5 * (y[0] + next[0]) * dt / h;
            y = next;
        }
        [y[0], y[1], psi, mean, integral + e * h]
    };
    let mut m = nalgebra::DMatrix::<f64>::zeros(5, 5);
    for j in 0..5 {
        let mut x = [0.0; 5];
        x[j] = 1.0;
        for (i, v) in step(x).iter().enumerate() {
            m[(i, j)] = *v;
        }
    }
    m.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max)
}

#[test]
fn the_designed_gains_hold_once_per_beat() {
    let (g, values, _) = setup();
    let b = fishturn::body::preset("tan2010-exp").unwrap().body;
    let mut light = plant(10.0, false);
    light.body = Body { mass: b.mass, inertia: b.inertia };
    for (what, p, f) in [("M = 0.3 kg, J = 1e-3", plant(10.0, false), 2.0), ("the planar preset's M, J", light, 2.0)] {
        for freq in [f, 0.5, 5.0] {
            let mut v = values.clone();
            v[g.index("f").unwrap()] = freq;
            let d = fishturn::follow::design(g, &v, &p, &options(Task::Heading(1.0), true)).unwrap();
            let h = 1.0 / freq;
            let rho = per_beat_spectral_radius(d.yaw_time_constant, d.slope, h, d.gains);
            let designed = (-d.lambda * h).exp();
            assert!(
                rho < 1.0 && rho <= designed.sqrt(),
                "{what}, f = {freq}: |z| = {rho} against e^(-λh) = {designed}"
            );
        }
    }
}

#[test]
fn the_frequency_holds_the_speed_while_the_bias_steers() {
    let (g, values, i) = setup();
    let fi = g.index("f").unwrap();
    let hold = SpeedHold { target: 0.08, limits: (1.0, 4.0) };
    for sideslip in [false, true] {
        let mut o = options(Task::Heading(FRAC_PI_2), true);
        o.speed = Some(hold);
        let p = plant(60.0, sideslip);
        let r = follow(g, &values, &p, &o).unwrap();
        let s = &r.summary;
        // measured without sideslip: the speed within 2 % from 3.8 s on, 0.006 % off at the
        // end; the heading settles in 9.6 s (26 beats, at up to 4 Hz)
        assert!(s.speed_error.unwrap().abs() < 0.005 && s.speed_settling_time.unwrap() < 15.0, "{s:?}");
        assert!(s.settling_time.unwrap() < 15.0 && s.overshoot.unwrap() < 0.10, "{s:?}");
        let (f_lo, f_hi) = s.frequency_range.unwrap();
        assert!(f_lo >= 1.0 && f_hi <= 4.0 && f_hi > f_lo, "{s:?}");
        // both commands replayed as a schedule give the same run
        let segs = replay(&r, &values, i);
        let sim = simulate::simulate_segments(g, &segs, &p).unwrap();
        for (a, b) in sim.samples.iter().zip(&r.samples) {
            assert!((a.heading - b.heading).abs() <= 1e-9 && (a.x - b.x).abs() <= 1e-9, "t = {}", a.t);
            assert_eq!(b.frequency, Some(sim.values_at(b.t)[fi]));
        }
    }
    // a speed the gait cannot reach within the limits is reported
    let mut o = options(Task::Heading(FRAC_PI_2), true);
    o.speed = Some(SpeedHold { target: 0.5, limits: (1.0, 4.0) });
    let r = follow(g, &values, &plant(20.0, false), &o).unwrap();
    assert!(r.summary.infeasible.as_deref().unwrap().contains("0.5 m/s"), "{:?}", r.summary);
    // the frequency cannot both steer and hold the speed
    let mut o = options(Task::Heading(1.0), true);
    o.actuate = fi;
    o.limits = (1.0, 3.0);
    o.speed = Some(hold);
    assert!(follow(g, &values, &plant(20.0, false), &o).unwrap_err().to_string().contains("both steer"));
}

#[test]
fn a_map_of_the_planar_body_steers_the_planar_body() {
    // the planar body's own steady turns as the map: its forward stable branch ends
    // inside the bias's range (measured: at ±38.5°), and the heading settles (21 beats,
    // against 28 with the paper's map; turning the other way it is slower: 71 against 28)
    let (g, values, _) = setup();
    let b = fishturn::body::preset("tan2010-exp").unwrap().body;
    let mut p = plant(60.0, false);
    p.body = Body { mass: b.mass, inertia: b.inertia };
    p.sideslip = Some(Sideslip::of(&b, 0.0));
    let mut o = options(Task::Heading(FRAC_PI_2), true);
    o.map_body = Some(b);
    let r = follow(g, &values, &p, &o).unwrap();
    let (lo, hi) = r.design.map.range();
    assert!(r.design.map.cut && hi < 40f64.to_radians() && lo > -40f64.to_radians(), "{:?}", r.design.map.range());
    // every node is the planar body's settling root
    let mut v = values.clone();
    let i = g.index("theta_b").unwrap();
    v[i] = r.design.map.param[100];
    let roots = fishturn::planar::gait_turns(g, &v, &b).unwrap().roots;
    let first = roots.iter().find(|t| t.settles()).unwrap();
    assert_eq!(r.design.map.omega1[100], first.omega1);
    let s = &r.summary;
    assert!(s.settling_beats.unwrap() <= 30 && s.overshoot.unwrap() < 0.10, "{s:?}");
}
