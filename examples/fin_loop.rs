//! A loop of fin responses for profiling and instruction counts (docs/fin.md,
//! "Speed"):
//!
//! ```sh
//! cargo build --release --no-default-features --example fin_loop
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/fin_loop 5
//! target/release/examples/fin_loop 1 curve
//! ```
//!
//! `COUNT` periodic responses of the film preset (2 Hz) from rest, or with `curve`
//! `COUNT` frequency responses of the benchmark (100 points, 0.2–4 Hz), with each
//! point's Newton iterations and modes.

use std::process::ExitCode;

use fishturn::fin::{periodic_response_from, FinParams, Tolerance};

fn main() -> ExitCode {
    let n = match std::env::args().nth(1).map(|s| s.parse::<usize>()) {
        Some(Ok(n)) => n,
        _ => {
            eprintln!("usage: fin_loop COUNT [curve]");
            return ExitCode::from(2);
        }
    };
    let p = FinParams::preset("film").expect("the film preset is built in");
    // FIN_ACC=N,nodes,M: another discretisation than the default
    let acc = match std::env::var("FIN_ACC") {
        Ok(a) => {
            let v: Vec<usize> = a.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            if v.len() != 3 {
                eprintln!("FIN_ACC: expected N,nodes,M");
                return ExitCode::from(2);
            }
            fishturn::fin::FinAccuracy { modes: v[0], arc_nodes: v[1], time_nodes: v[2] }
        }
        Err(_) => fishturn::fin::FinAccuracy::default(),
    };
    if std::env::args().nth(2).as_deref() == Some("curve") {
        let f = FinParams::index("f").expect("f is a fin parameter");
        let values: Vec<f64> = (0..100).map(|k| 0.2 + 3.8 * k as f64 / 99.0).collect();
        let start = std::time::Instant::now();
        for _ in 0..n {
            match fishturn::fin::response_curve(&p, &acc, f, &values) {
                Ok(c) => {
                    let its: Vec<usize> = c.iter().map(|r| r.iterations).collect();
                    let modes: Vec<usize> = c.iter().map(|r| r.accuracy.modes).collect();
                    println!("iterations {its:?}\nmodes {modes:?}");
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::FAILURE;
                }
            }
        }
        println!("{:.1} ms per curve", 1e3 * start.elapsed().as_secs_f64() / n as f64);
        return ExitCode::SUCCESS;
    }
    let start = std::time::Instant::now();
    let mut iterations = 0;
    for _ in 0..n {
        match periodic_response_from(std::hint::black_box(&p), &acc, None, Tolerance::default()) {
            Ok(r) => iterations += r.iterations,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let each = start.elapsed().as_secs_f64() / n as f64;
    println!("{n} responses, {:.1} ms each, {} Newton iterations each", 1e3 * each, iterations / n);
    ExitCode::SUCCESS
}
