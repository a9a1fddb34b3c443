//! Criterion benchmarks: generated coefficients per gait point, one solve, one
//! full gait point (coefficients + every root + classification).
//!
//! Run with `cargo bench --bench fishturn`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fishturn::coefficients::coefficients;
use fishturn::gait;
use fishturn::turns::steady_turns;
use fishturn_solver::{solve, Quadratic};

fn bench(c: &mut Criterion) {
    for g in gait::gaits() {
        let v = g.preset("tan2010-sim").unwrap();
        c.bench_function(&format!("coefficients/{}", g.name), |b| b.iter(|| coefficients(g, black_box(&v))));
        c.bench_function(&format!("gait_point/{}", g.name), |b| {
            b.iter(|| {
                let k = coefficients(g, black_box(&v));
                steady_turns(&k, 1.0).unwrap()
            })
        });
    }
    let g = gait::find("rigid").unwrap();
    let k = coefficients(g, &g.preset("tan2010-exp").unwrap());
    let (p, q) = (Quadratic(k.a), Quadratic(k.big_a));
    c.bench_function("solve/tan2010-exp (4 real roots)", |b| b.iter(|| solve(black_box(&p), black_box(&q)).unwrap()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
