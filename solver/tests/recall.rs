//! Recall on constructed cases with exactly known roots (`common::exact`): each
//! class as a property of 20 000 cases in the suite, a fixed range of seeds that
//! must exercise every fallback of the certificate, and (`--ignored`) many more
//! cases for the README's one-off figures:
//! `RECALL_CASES=1000000 cargo test --release -p fishturn-solver --test recall -- --ignored --nocapture`
//! (`RECALL_SEED` sets the first seed, default 2⁴⁰).

mod common;

use common::exact::{self, Class, CLASSES};
use fishturn_solver::{solve, Certificate};
use proptest::prelude::*;

/// Runs `n` cases of `class` from seeds `first..first + n`; returns the failures
/// (seed and message), the counts of expected roots and of roots matched, and how
/// many cases each certificate certified (in the order of [`Certificate`]).
fn run(class: Class, first: u64, n: u64) -> (Vec<(u64, String)>, usize, usize, [usize; 5]) {
    let mut failures = Vec::new();
    let (mut expected, mut found) = (0, 0);
    let mut how = [0; 5];
    for seed in first..first + n {
        let case = exact::case(class, seed);
        let sol = solve(&case.p, &case.q).unwrap();
        how[sol.certificate as usize] += 1;
        expected += case.points().len();
        match exact::check(&case, &sol) {
            Ok(()) => found += case.points().len(),
            Err(e) => failures.push((seed, e)),
        }
    }
    (failures, expected, found, how)
}

fn property(class: Class, seed: u64) -> Result<(), TestCaseError> {
    let case = exact::case(class, seed);
    let sol = solve(&case.p, &case.q).unwrap();
    exact::check(&case, &sol).map_err(|e| TestCaseError::fail(format!("{e}\n{case:?}\n{sol:?}")))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, ..ProptestConfig::default() })]

    #[test]
    fn general_positions(seed in any::<u64>()) { property(Class::General, seed)?; }

    #[test]
    fn roots_sharing_a_coordinate(seed in any::<u64>()) { property(Class::Shared, seed)?; }

    #[test]
    fn magnitudes_spread_within_a_case(seed in any::<u64>()) { property(Class::Spread, seed)?; }

    #[test]
    fn coefficients_spanning_ten_orders(seed in any::<u64>()) { property(Class::Coefficients, seed)?; }

    #[test]
    fn a_tangential_double_root_with_simple_ones(seed in any::<u64>()) { property(Class::Tangent, seed)?; }

    #[test]
    fn the_zero_bias_structure(seed in any::<u64>()) { property(Class::Mirror, seed)?; }

    #[test]
    fn the_zero_bias_structure_with_the_unknowns_swapped(seed in any::<u64>()) { property(Class::Transposed, seed)?; }
}

/// Every fallback of the certificate is needed somewhere in a fixed range of seeds
/// (about 1 tangent case in 10⁴ needs the extended precision), so each is tested;
/// every case on the way certified and exact.
#[test]
fn every_fallback_is_exercised() {
    let wanted = [Certificate::Exhaustive, Certificate::SecondElimination, Certificate::ExtendedPrecision];
    let mut seen = [0usize; 5];
    for (i, seed) in (1u64 << 40..).take(300_000).enumerate() {
        let class = if i % 4 == 3 { Class::Transposed } else { Class::Tangent };
        let case = exact::case(class, seed);
        let sol = solve(&case.p, &case.q).unwrap();
        exact::check(&case, &sol).unwrap_or_else(|e| panic!("{class:?} seed {seed}: {e}"));
        seen[sol.certificate as usize] += 1;
        if wanted.iter().all(|&c| seen[c as usize] >= 2) {
            return;
        }
    }
    panic!("not every fallback was needed in 300 000 cases: {seen:?}");
}

#[test]
#[ignore]
fn many_cases_per_class() {
    let n: u64 = std::env::var("RECALL_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let first: u64 = std::env::var("RECALL_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1 << 40);
    let mut bad = 0;
    for class in CLASSES {
        let t = std::time::Instant::now();
        let (failures, expected, found, how) = run(class, first, n);
        println!(
            "{:<13} {n} cases: {} failed; roots expected {expected}, found {found}; \
             certified direct/exhaustive/second/extended {:?}, uncertified {} ({:.1} s)",
            class.name(),
            failures.len(),
            &how[..4],
            how[4],
            t.elapsed().as_secs_f64()
        );
        for (seed, e) in failures.iter().take(5) {
            println!("    seed {seed}: {e}");
        }
        bad += failures.len();
    }
    assert_eq!(bad, 0);
}
