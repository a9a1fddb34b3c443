//! The free-fin study's points one at a time (`paper --free-fin`, docs/fin.md):
//! each point's periodic turn of the free fin, its time, Newton iterations and
//! beats. `free_fin_points [INDEX]` (0–4: Fig. 11's θ0 = 10–50°, 5–10: Fig. 12's
//! f = 0.5–3 Hz); `RAYON_NUM_THREADS=1` for one thread. A diagnostic: θ0 = 50°,
//! the largest deflection, is the dearest point (9 s on one thread, one-off).

use fishturn::fin_swim;
use fishturn::gait;
use fishturn::simulate::{self, Body, Drag, Sideslip};
use fishturn::Model;

fn main() {
    let deg = std::f64::consts::PI / 180.0;
    let film = Model::planar(gait::find("fin").unwrap());
    let mut jobs: Vec<(&str, f64)> = (0..5).map(|k| ("theta_0", (10.0 + 10.0 * k as f64) * deg)).collect();
    jobs.extend((1..=6).map(|k| ("f", 0.5 * k as f64)));
    let only: Option<usize> = std::env::args().nth(1).and_then(|s| s.parse().ok());
    for (i, (key, x)) in jobs.into_iter().enumerate() {
        if only.is_some_and(|o| o != i) {
            continue;
        }
        let mut v = film.point("tan2010-exp", None).unwrap();
        v[film.gait.index("theta_b").unwrap()] = 20.0 * deg;
        if key == "theta_0" {
            v[film.gait.index("f").unwrap()] = 2.0;
        } else {
            v[film.gait.index("theta_0").unwrap()] = 22.5 * deg;
        }
        v[film.gait.index(key).unwrap()] = x;
        let report = film.turns(&v).unwrap();
        let Some(r) = report.roots.iter().find(|t| t.settles()) else {
            println!("{key}={x}: no root");
            continue;
        };
        let body = film.body_of(&v).unwrap();
        let opts = simulate::Options {
            body: Body { mass: body.mass, inertia: body.inertia },
            initial: (0.0, 0.0),
            duration: 1.0,
            sample: 1.0,
            drag: Drag::Abs,
            tolerance: simulate::DEFAULT_TOLERANCE,
            sideslip: Some(Sideslip::of(&body, 0.0)),
        };
        let t0 = std::time::Instant::now();
        let out = fin_swim::periodic_turn(
            film.gait_values(&v),
            &opts,
            (r.v, r.omega1, r.planar.map_or(0.0, |p| p.u)),
            fin_swim::DEFAULT_STEPS_PER_BEAT,
        );
        let s = match &out {
            Ok(t) => format!("ok it {} beats {} T1 {:?}", t.iterations, t.beats, t.period),
            Err(e) => format!("err {e}"),
        };
        println!("{i} {key}={x:.4}: {:.1} s {s}", t0.elapsed().as_secs_f64());
    }
}
