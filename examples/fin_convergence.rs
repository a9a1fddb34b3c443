//! The convergence table of docs/fin.md: the fin's reported figures at growing
//! discretisations (modes N, Gauss nodes along the fin, collocation phases M),
//! for the film preset with any `--set`-style settings given as arguments.
//!
//! `cargo run --release --example fin_convergence -- f=1 theta_0=40deg`
//!
//! `FIN_GRID="10,16,192;10,24,192"` (N,nodes,M;…) replaces the sizes, e.g. to refine
//! one direction at a time.

use fishturn::fin::{periodic_response_from, FinAccuracy, FinParams, Tolerance};

fn main() {
    let mut p = FinParams::preset("film").expect("the film preset");
    for a in std::env::args().skip(1) {
        if let Err(e) = p.set(&a) {
            eprintln!("{a}: {e}");
            std::process::exit(2);
        }
    }
    println!("| N | nodes | M | amplitude [1/m] | phase [rad] | max abs [1/m] | torque [N·m] | power [W] | tip range [m] | s |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let grid: Vec<(usize, usize, usize)> = match std::env::var("FIN_GRID") {
        Ok(g) => g
            .split(';')
            .map(|t| {
                let v: Vec<usize> = t.split(',').map(|x| x.trim().parse().expect("FIN_GRID: n,q,m;…")).collect();
                (v[0], v[1], v[2])
            })
            .collect(),
        Err(_) => vec![(6, 16, 32), (8, 16, 64), (8, 24, 96), (10, 32, 128), (12, 48, 192), (14, 64, 256)],
    };
    for (n, q, m) in grid {
        let acc = FinAccuracy { modes: n, arc_nodes: q, time_nodes: m };
        let start = std::time::Instant::now();
        match periodic_response_from(&p, &acc, None, Tolerance::default()) {
            Ok(r) => {
                let c = r.curvature();
                let tip = r.tip_lateral();
                println!(
                    "| {n} | {q} | {m} | {:.9} | {:.9} | {:.9} | {:.9e} | {:.9e} | {:.9e} | {:.2} |",
                    c.amplitude,
                    c.phase,
                    r.max_curvature(),
                    r.shaft_torque().amplitude,
                    r.power,
                    tip.max - tip.min,
                    start.elapsed().as_secs_f64()
                );
            }
            Err(e) => println!("| {n} | {q} | {m} | {e} |"),
        }
    }
}
