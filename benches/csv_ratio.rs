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

use std::time::Instant;

use fishturn::{gait, sweep};

struct Count(usize);

impl sweep::Observer for Count {
    fn row(&mut self, _: &sweep::Row) -> std::io::Result<()> {
        self.0 += 1;
        Ok(())
    }
}

/// As the CLI: rows kept, formatted in the pool after every chunk, written to a sink.
struct Csv {
    rows: sweep::CsvRows,
    out: std::io::BufWriter<std::io::Sink>,
}

impl sweep::Observer for Csv {
    fn row(&mut self, r: &sweep::Row) -> std::io::Result<()> {
        self.rows.push(r);
        Ok(())
    }
    fn progress(&mut self, _done: u64) -> std::io::Result<()> {
        self.rows.flush(&mut self.out)
    }
}

fn main() {
    // `cargo bench` passes `--bench`; the numbers are ours
    let numbers: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let threads = numbers.first().copied().unwrap_or(1);
    let pairs = numbers.get(1).copied().unwrap_or(10).max(1);
    let g = gait::find("rigid").expect("built-in gait");
    let base = g.preset("tan2010-sim").expect("built-in preset");
    let n = 1_000_000;
    let vary = vec![sweep::Vary {
        key: "theta_b".into(),
        index: g.index("theta_b").expect("rigid has theta_b"),
        start: 0.0,
        step: 0.7 / n as f64,
        count: n,
        values: None,
    }];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    let (mut plain, mut csv) = (Vec::new(), Vec::new());
    for _ in 0..pairs {
        let t = Instant::now();
        let mut count = Count(0);
        pool.install(|| sweep::run(g, &base, &vary, &mut count)).expect("sweep");
        plain.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let mut w = Csv { rows: Default::default(), out: std::io::BufWriter::new(std::io::sink()) };
        pool.install(|| sweep::run(g, &base, &vary, &mut w).and_then(|()| w.rows.flush(&mut w.out))).expect("sweep");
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
