//! Criterion benchmarks (`cargo bench --bench fishturn`): generated coefficients
//! per gait point for every built-in gait, one solve, one full gait point
//! (coefficients + every root + classification), the same with the free planar
//! body (its averages, every root, the certificate, the stability), the baseline without code
//! generation on the same points, and a 10⁵-point sweep, serial and parallel
//! (with the same points solved by a plain parallel map, for the scaling ceiling).

mod support;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fishturn::baseline::{self, Baseline};
use fishturn::coefficients::coefficients;
use fishturn::gait;
use fishturn::sweep::{self, Vary};
use fishturn::turns::{gait_turns, steady_turns};
use fishturn_solver::{solve, Quadratic};
use rayon::prelude::*;

fn generated(c: &mut Criterion) {
    for g in gait::gaits() {
        let v = g.preset("tan2010-sim").unwrap();
        c.bench_function(&format!("coefficients/{}", g.name), |b| b.iter(|| coefficients(g, black_box(&v))));
    }
    for name in ["rigid", "curvature", "wave", "carangiform"] {
        let g = gait::find(name).unwrap();
        let v = g.preset("tan2010-sim").unwrap();
        c.bench_function(&format!("gait_point/{name}"), |b| {
            b.iter(|| {
                let k = coefficients(g, black_box(&v));
                steady_turns(&k, 1.0, None).unwrap()
            })
        });
    }
    // the free planar body: 39 averages, every root of each orthant's three quadrics,
    // the certificate and the 3 x 3 stability
    for name in ["rigid", "curvature"] {
        let g = gait::find(name).unwrap();
        let model = fishturn::Model::planar(g);
        let v = model.point("tan2010-sim", None).unwrap();
        c.bench_function(&format!("gait_point_planar/{name}"), |b| b.iter(|| model.turns(black_box(&v)).unwrap()));
        let (gv, body) = (model.gait_values(&v).to_vec(), model.body_of(&v).unwrap());
        c.bench_function(&format!("planar_averages/{name}"), |b| b.iter(|| (g.planar)(black_box(&gv))));
        let balance = fishturn::planar::Balance::new(g, &gv, body);
        c.bench_function(&format!("planar_solve/{name}"), |b| {
            b.iter(|| fishturn::planar::steady_turns(black_box(&balance), 1.0, None).unwrap())
        });
    }
    let g = gait::find("rigid").unwrap();
    let k = coefficients(g, &g.preset("tan2010-exp").unwrap());
    let (p, q) = (Quadratic(k.a), Quadratic(k.big_a));
    c.bench_function("solve/tan2010-exp (4 real roots)", |b| b.iter(|| solve(black_box(&p), black_box(&q)).unwrap()));
}

fn baselines(c: &mut Criterion) {
    let mut group = c.benchmark_group("baseline_gait_point");
    group.sample_size(20);
    for name in ["rigid", "curvature"] {
        let g = gait::find(name).unwrap();
        let v = g.preset("tan2010-sim").unwrap();
        let p = |k: &str| v[g.index(k).unwrap()];
        let body = baseline::Body {
            l: p("L"),
            b: p("b"),
            c: p("c"),
            cd: p("Cd"),
            rho: p("rho"),
            s: p("S"),
            gamma: p("gamma"),
            f: p("f"),
        };
        let tail = match name {
            "rigid" => baseline::Tail::Rigid { theta_b: p("theta_b"), theta_0: p("theta_0") },
            _ => baseline::Tail::Curvature { kappa_b: p("kappa_b"), kappa_0: p("kappa_0") },
        };
        // the box-wide rule of the convergence study, as a fixed-rule script would use:
        // (time nodes, Gauss nodes)
        let b = Baseline::new(tail, body, g.time_nodes, g.arc_nodes.max(8));
        group.bench_function(name, |bch| bch.iter(|| b.solve_from(black_box(-0.1), black_box(0.05)).unwrap()));
        // and the rule sizes the generated code picks at this point (the baseline's
        // integrand in the inertial frame has no quarter-period symmetry to fold)
        let (nt, na) = g.rule_sizes(&v);
        if (nt, na) != (g.time_nodes, g.arc_nodes) {
            let b = Baseline::new(tail, body, nt, na.max(8));
            group.bench_function(format!("{name}_sized_rules"), |bch| {
                bch.iter(|| b.solve_from(black_box(-0.1), black_box(0.05)).unwrap())
            });
        }
    }
    group.finish();
}

fn sweeps(c: &mut Criterion) {
    let g = gait::find("rigid").unwrap();
    let base = g.preset("tan2010-sim").unwrap();
    let vary = vec![Vary {
        key: "theta_b".into(),
        index: g.index("theta_b").unwrap(),
        start: 0.0,
        step: 0.7 / 1e5,
        count: 100_000,
        values: None,
    }];
    let mut group = c.benchmark_group("sweep_1e5_rigid");
    group.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        group.bench_function(format!("{threads}_thread"), |b| {
            b.iter(|| {
                let mut n = 0usize;
                pool.install(|| sweep::run(&fishturn::Model::paper(g), &base, &vary, &mut support::Count(&mut n)))
                    .unwrap();
                n
            })
        });
        // the same points solved by a plain parallel map, without tracking or
        // ordering: the scaling ceiling of this machine for this work
        group.bench_function(format!("points_only_{threads}_thread"), |b| {
            b.iter(|| {
                pool.install(|| {
                    (0..vary[0].count)
                        .into_par_iter()
                        .map(|k| {
                            let mut v = base.clone();
                            v[vary[0].index] = vary[0].value(k);
                            gait_turns(g, &v).map_or(0, |r| r.roots.len())
                        })
                        .sum::<usize>()
                })
            })
        });
    }
    group.finish();
}

/// 400 s of the time-domain model from rest (400 beats at the presets' 1 Hz), at
/// the default tolerance, the trajectory sampled every 1/8 beat: the issue's
/// targets are 20 ms (rigid) and 100 ms (curvature).
fn simulations(c: &mut Criterion) {
    use fishturn::simulate::{simulate, Body, Drag, Options, Sideslip, DEFAULT_TOLERANCE};
    let mut group = c.benchmark_group("simulate_400s");
    group.sample_size(20);
    for label in ["rigid", "curvature", "wave", "rigid_sideslip"] {
        let name = label.trim_end_matches("_sideslip");
        let g = gait::find(name).unwrap();
        let v = g.preset("tan2010-sim").unwrap();
        let opts = Options {
            body: Body { mass: 0.3, inertia: 1e-3 },
            initial: (0.0, 0.0),
            duration: 400.0,
            sample: 1.0 / 8.0,
            drag: Drag::Abs,
            tolerance: DEFAULT_TOLERANCE,
            // an ordinary lateral drag of a 0.2 m × 5 cm body (docs/simulation.md)
            sideslip: (label != name).then_some(Sideslip {
                area: 0.01,
                coefficient: 1.0,
                initial_u: 0.0,
                ..Default::default()
            }),
        };
        group.bench_function(label, |b| b.iter(|| simulate(g, black_box(&v), &opts).unwrap().summary.mean_omega1));
    }
    group.finish();
}

/// The exact steady turns (docs/periodic.md): one periodic turn from its averaged
/// root, the continuation in the body's inertia included, at the default accuracy
/// (1e-10 on the beat map), one thread — the forward stable turn of the paper's
/// body (0.3 kg, tan2010-sim and tan2010-exp) and of the planar body (its presets):
/// the target is 2 ms; and a 100-point `sweep --periodic` of the bias
/// (each point continued from its neighbour), target 0.3 s.
fn periodic(c: &mut Criterion) {
    use fishturn::periodic::{Exact, Options, Setup};
    use fishturn::periodic_sweep::{self, PeriodicObserver};
    use fishturn::simulate::Body;
    let g = gait::find("rigid").unwrap();
    let mut group = c.benchmark_group("periodic_turn");
    let opts = Options::default();
    for (label, body, preset) in [
        ("paper/tan2010-sim", Some(Body { mass: 0.3, inertia: 1e-3 }), "tan2010-sim"),
        ("paper/tan2010-exp", Some(Body { mass: 0.3, inertia: 1e-3 }), "tan2010-exp"),
        ("planar/tan2010-sim", None, "tan2010-sim"),
        ("planar/tan2010-exp", None, "tan2010-exp"),
    ] {
        let model = if body.is_some() { fishturn::Model::paper(g) } else { fishturn::Model::planar(g) };
        let v = model.point(preset, None).unwrap();
        let root = model.turns(&v).unwrap().roots[0];
        let exact = Exact::new(&model, &v, &Setup::new(body)).unwrap();
        group.bench_function(label, |b| b.iter(|| exact.turn(black_box(&root), 0, &opts).unwrap().omega1));
    }
    group.finish();
    struct Count(usize);
    impl PeriodicObserver for Count {
        fn row(&mut self, _r: &sweep::Row, o: &fishturn::periodic::Outcome) -> std::io::Result<()> {
            self.0 += usize::from(o.is_ok());
            Ok(())
        }
    }
    let mut group = c.benchmark_group("sweep_periodic_100");
    group.sample_size(10);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    for (label, planar) in [("paper_1_thread", false), ("planar_1_thread", true)] {
        let model = if planar { fishturn::Model::planar(g) } else { fishturn::Model::paper(g) };
        let base = model.point("tan2010-sim", None).unwrap();
        let setup = Setup::new((!planar).then_some(Body { mass: 0.3, inertia: 1e-3 }));
        let i = g.index("theta_b").unwrap();
        // θb from 10° to 40° in 100 points: the forward stable branch and the others
        let vary = vec![sweep::Vary {
            key: "theta_b".into(),
            index: i,
            start: 10f64.to_radians(),
            step: (30.0 / 99.0f64).to_radians(),
            count: 100,
            values: None,
        }];
        group.bench_function(label, |b| {
            b.iter(|| {
                let mut n = Count(0);
                one.install(|| periodic_sweep::run(&model, black_box(&base), &vary, &setup, &mut n)).unwrap();
                n.0
            })
        });
    }
    group.finish();
}

/// 600 s of closed loop (`fishturn follow`) on the tan2010-exp rigid tail (2 Hz:
/// 1200 beats, the forcing re-tabulated at every one), M = 0.3 kg, J = 1e-3
/// kg·m², the trajectory sampled every 1/8 beat: a 90° heading change and the
/// 2-m square of waypoints, repeated around (the target: 100 ms).
fn closed_loop(c: &mut Criterion) {
    use fishturn::follow::{follow, FollowOptions, Task};
    use fishturn::simulate::{Body, Drag, Options, DEFAULT_TOLERANCE};
    let g = gait::find("rigid").unwrap();
    let mut v = g.preset("tan2010-exp").unwrap();
    let i = g.index("theta_b").unwrap();
    v[i] = 0.0;
    let p = &g.parameters[i];
    let plant = Options {
        body: Body { mass: 0.3, inertia: 1e-3 },
        initial: (0.0644, 0.0),
        duration: 600.0,
        sample: 1.0 / 16.0,
        drag: Drag::Abs,
        tolerance: DEFAULT_TOLERANCE,
        sideslip: None,
    };
    let mut group = c.benchmark_group("follow_600s");
    group.sample_size(20);
    let square: Vec<(f64, f64)> = (0..8).flat_map(|_| [(0.0, 2.0), (-2.0, 2.0), (-2.0, 0.0), (0.0, 0.0)]).collect();
    for (label, task) in
        [("rigid_heading", Task::Heading(std::f64::consts::FRAC_PI_2)), ("rigid_square", Task::Waypoints(square))]
    {
        let opts = FollowOptions::new(task, i, (p.min, p.max));
        group.bench_function(label, |b| b.iter(|| follow(g, black_box(&v), &plant, &opts).unwrap().summary.beats));
    }
    group.finish();
}

/// The end-to-end CSV sweep of 10^6 rigid points (the CLI's formatter, into an
/// in-memory sink) against the same sweep without output, on 1 and 2 threads.
fn sweep_output(c: &mut Criterion) {
    let million = support::Million::new();
    let mut group = c.benchmark_group("sweep_1e6_rigid");
    group.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        group
            .bench_function(format!("no_output_{threads}_thread"), |b| b.iter(|| pool.install(|| million.no_output())));
        group.bench_function(format!("csv_{threads}_thread"), |b| b.iter(|| pool.install(|| million.csv())));
    }
    group.finish();
}

/// Uncertainty and campaigns: a gait point's roots with their delta-method bands
/// (two fitted parameters; the paper's body and the planar one), and 10^4 rows of a
/// sample matrix through `batch::steady` on one thread (the campaign partition's work).
fn campaigns(c: &mut Criterion) {
    use fishturn::uncertainty::{report_uncertainty, Bound};
    let g = gait::find("rigid").unwrap();
    let mut group = c.benchmark_group("uncertainty");
    for model in [fishturn::Model::paper(g), fishturn::Model::planar(g)] {
        let v = model.point("tan2010-exp", None).unwrap();
        let indices = vec![model.index("Cd").unwrap(), model.index("gamma").unwrap()];
        let bound = Bound {
            names: vec!["Cd".into(), "gamma".into()],
            estimates: indices.iter().map(|&i| v[i]).collect(),
            indices,
            covariance: nalgebra::DMatrix::from_row_slice(2, 2, &[1e-5, 3e-9, 3e-9, 5e-12]),
        };
        group.bench_function(format!("roots_with_bands/{}", model.body.as_str()), |b| {
            b.iter(|| {
                let rep = model.turns(black_box(&v)).unwrap();
                report_uncertainty(&model, &v, &bound, &rep).len()
            })
        });
    }
    group.finish();
    let model = fishturn::Model::paper(g);
    let base = model.point("tan2010-exp", None).unwrap();
    let columns = [model.index("theta_b").unwrap(), model.index("f").unwrap()];
    let values: Vec<f64> = (0..10_000)
        .flat_map(|k| [(5.0 + 35.0 * k as f64 / 9999.0).to_radians(), 1.0 + 2.0 * k as f64 / 9999.0])
        .collect();
    let samples = fishturn::batch::Samples { columns: &columns, values: &values };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    group.bench_function("steady_1e4_rigid_1_thread", |b| {
        b.iter(|| pool.install(|| fishturn::batch::steady(&model, &base, black_box(&samples)).unwrap().len()))
    });
    group.finish();
}

/// The flexible fin (docs/fin.md): its periodic response at the default
/// discretisation from rest (the film preset, 2 Hz; the target 20 ms), a
/// gait point of `fin` (the response, the coefficients, the certified roots on the
/// tan2010-exp robot; target 25 ms), and a 100-point frequency response continued
/// point to point (0.2–4 Hz; target 0.5 s).
fn fin(c: &mut Criterion) {
    use fishturn::fin::{periodic_response, response_curve, FinAccuracy, FinParams};
    let p = FinParams::preset("film").unwrap();
    let mut group = c.benchmark_group("fin");
    group.sample_size(10);
    group.bench_function("response/film", |b| b.iter(|| periodic_response(black_box(&p)).unwrap().power));
    let g = gait::find("fin").unwrap();
    let model = fishturn::Model::paper(g);
    let mut v = model.point("tan2010-exp", None).unwrap();
    let theta_0 = model.index("theta_0").unwrap();
    let base = v[theta_0];
    let mut k = 0u64;
    group.bench_function("gait_point/film", |b| {
        b.iter(|| {
            // a new amplitude each time (by 1e-9 of it): the gait caches each
            // thread's last fins
            k += 1;
            v[theta_0] = base * (1.0 + 1e-9 * (k % 1_000_000) as f64);
            model.turns(black_box(&v)).unwrap().roots.len()
        })
    });
    let f = FinParams::index("f").unwrap();
    let values: Vec<f64> = (0..100).map(|k| 0.2 + 3.8 * k as f64 / 99.0).collect();
    group.bench_function("frequency_response_100/film", |b| {
        b.iter(|| response_curve(black_box(&p), &FinAccuracy::default(), f, &values).unwrap().len())
    });
    group.finish();
}

criterion_group!(
    benches,
    generated,
    baselines,
    sweeps,
    simulations,
    periodic,
    closed_loop,
    sweep_output,
    campaigns,
    fin
);
criterion_main!(benches);
