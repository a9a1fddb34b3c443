//! Issue 14's output target as a ratio, measured robustly on a noisy machine:
//! the end-to-end CSV sweep of 10^6 rigid points (the CLI's formatter, into a
//! sink) against the same sweep without output, in interleaved pairs, so that a
//! slow spell of the machine affects both sides of a pair alike.
//!
//! `cargo bench --bench csv_ratio [-- THREADS [PAIRS]]` (default 1 thread, 10
//! pairs). Prints the best and median times of each side, the ratio of the best
//! times and the median of the pairs' ratios (target: ≤ 1.3 on one thread). The
//! criterion benches `sweep_1e6_rigid/*` measure the same two sweeps one after
//! the other.

mod support;

use std::time::Instant;

fn main() {
    // `cargo bench` passes `--bench`; the numbers are ours
    let numbers: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let threads = numbers.first().copied().unwrap_or(1);
    let pairs = numbers.get(1).copied().unwrap_or(10).max(1);
    let million = support::Million::new();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    let (mut plain, mut csv) = (Vec::new(), Vec::new());
    for _ in 0..pairs {
        let t = Instant::now();
        pool.install(|| million.no_output());
        plain.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        pool.install(|| million.csv());
        csv.push(t.elapsed().as_secs_f64());
    }
    let ratios: Vec<f64> = plain.iter().zip(&csv).map(|(p, c)| c / p).collect();
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "sweep of 10^6 rigid points, {threads} thread(s), {pairs} interleaved pairs:\n  \
         no output: best {:.3} s, median {:.3} s\n  CSV:       best {:.3} s, median {:.3} s\n  \
         ratio of the best times {:.3}, median of the pairs' ratios {:.3} (target <= 1.3 on one thread)",
        best(&plain),
        median(&plain),
        best(&csv),
        median(&csv),
        best(&csv) / best(&plain),
        median(&ratios)
    );
}
