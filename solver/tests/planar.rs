//! The three-quadric solver on constructed systems whose real solutions are known
//! exactly (`common::exact3`): every class as a run of seeded cases in the suite
//! (1 000 each), and 10⁶ each in the exhaustive tier
//! (`cargo test -p fishturn-solver --release --test planar -- --include-ignored`;
//! `PLANAR_CASES` sets the count, `PLANAR_FIRST` the first seed after 2³², `PLANAR_CLASS`
//! one class). Every case must be certified and exact; the
//! certificates used are counted.

mod common;

use common::exact3::{self, Class, CLASSES};
use fishturn_solver::planar::{describe3, solve3, solve3_in, Quadric};
use fishturn_solver::Certificate;

/// Conditioning (the determinant of the unit gradients, [`Root3::conditioning`])
/// below which a solution is numerically singular: within a hundred roundings of a
/// double solution, whose neighbourhood is within rounding of two solutions or
/// none (the declared degenerate class's are exactly double).
///
/// [`Root3::conditioning`]: fishturn_solver::planar::Root3::conditioning
const SINGULAR: f64 = 1e-14;

/// Whether one of the case's exact solutions is numerically singular ([`SINGULAR`]).
fn numerically_singular(case: &exact3::Case) -> bool {
    case.simple.iter().chain(case.double.iter()).any(|w| describe3(&case.eqs, *w).conditioning < SINGULAR)
}

/// What a run of cases gave.
struct Census {
    /// Certified but not the case's roots: seed and what was wrong.
    wrong: Vec<(u64, String)>,
    /// Not certified.
    uncertified: usize,
    /// Not certified, with a numerically singular solution ([`SINGULAR`]).
    singular: usize,
    /// The seeds of the others: not certified, without a numerically singular solution.
    lost: Vec<u64>,
    /// How many cases each certificate certified (in the order of [`Certificate`]).
    how: [usize; 7],
}

/// Runs `n` cases of `class` from seed `first`.
fn run(class: Class, first: u64, n: u64) -> Census {
    let mut census = Census { wrong: Vec::new(), uncertified: 0, singular: 0, lost: Vec::new(), how: [0; 7] };
    for seed in first..first + n {
        let case = exact3::case(class, seed);
        let sol = solve3(&case.eqs).unwrap();
        census.how[sol.certificate as usize] += 1;
        if !sol.certified() {
            census.uncertified += 1;
            if numerically_singular(&case) {
                census.singular += 1;
            } else {
                // at once, for a long run to be looked into while it goes on
                let cond = case
                    .simple
                    .iter()
                    .chain(case.double.iter())
                    .map(|w| describe3(&case.eqs, *w).conditioning)
                    .fold(f64::INFINITY, f64::min);
                eprintln!(
                    "{}: seed {seed} uncertified, not numerically singular (conditioning {cond:.1e})",
                    class.name()
                );
                census.lost.push(seed);
            }
        } else if let Err(e) = exact3::check(&case, &sol) {
            census.wrong.push((seed, format!("{e} [{:?}]", sol.certificate)));
        }
    }
    census
}

/// The share of uncertified cases without a numerically singular solution
/// ([`SINGULAR`]) each class is held to: measured none at 10⁵ cases per class
/// (docs/solver.md), with a margin of a case or two in the quick tier's 700. The declared degenerate class (a
/// double root at every solution: the Bézout and exact certificates need simple
/// solutions, the clusters' parity a found double root) is numerically singular
/// throughout.
fn ceiling(class: Class) -> f64 {
    match class {
        Class::Spread => 0.003,
        Class::Double => 1.0,
        // three solutions within 7e-15 … 0.5 of their size: the solver alone (which
        // knows nothing of the line the straight one lies on) separates most but not
        // all; a fish's steady turns find the straight one on its own (docs/solver.md):
        // 7.70 % at 10⁵ cases, the quick tier's first 300 at 9.7 %
        Class::Pitchfork => 0.1,
        _ => 0.002,
    }
}

/// Runs `n` cases of `class` from seed 2³² + `first` and holds them to the rules.
fn assert_class(class: Class, first: u64, n: u64) {
    let start = std::time::Instant::now();
    let Census { wrong, uncertified, singular, lost, how } = run(class, (1 << 32) + first, n);
    let share = lost.len() as f64 / n as f64;
    println!(
        "{}: {n} cases from 2^32 + {first}, certificates {how:?}, uncertified {uncertified} ({singular} numerically \
         singular; the others {:.4} %, seeds {lost:?}) ({:.1} s)",
        class.name(),
        100.0 * share,
        start.elapsed().as_secs_f64()
    );
    assert!(
        wrong.is_empty(),
        "{}: {} of {n} certified wrongly, first: {:?}",
        class.name(),
        wrong.len(),
        &wrong[..wrong.len().min(3)]
    );
    assert!(
        share <= ceiling(class),
        "{}: {:.3} % uncertified without a numerically singular solution (held to {:.3} %)",
        class.name(),
        100.0 * share,
        100.0 * ceiling(class)
    );
}

/// No constructed case is ever certified with a wrong answer (every real root,
/// within the error a backward-stable answer allows, nothing else, double roots
/// flagged), and each class stays within its measured share of uncertified cases.
#[test]
fn no_case_is_certified_wrongly_and_each_class_keeps_its_certification_rate() {
    for class in CLASSES {
        // (the declared degenerate class, the slowest — it goes through every
        // fallback —, on a quarter, the pitchfork's clusters on a third; the
        // exhaustive tier runs them in full)
        let n = match class {
            Class::Double => 250,
            Class::Pitchfork => 300,
            _ => 700,
        };
        assert_class(class, 0, n);
    }
}

#[test]
#[ignore = "exhaustive tier: 10^6 cases per class (PLANAR_CASES, PLANAR_FIRST, PLANAR_CLASS to change)"]
fn a_million_cases_per_class() {
    let var = |name: &str| std::env::var(name).ok();
    let n = var("PLANAR_CASES").and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    // a slice of the census (for two cores, or to find a case again): the seeds from
    // 2³² + PLANAR_FIRST, of the class PLANAR_CLASS only
    let first = var("PLANAR_FIRST").and_then(|s| s.parse().ok()).unwrap_or(0);
    let only = var("PLANAR_CLASS");
    if let Some(name) = &only {
        assert!(CLASSES.iter().any(|c| c.name() == name), "PLANAR_CLASS={name}: not a class");
    }
    for class in CLASSES.into_iter().filter(|c| only.as_ref().is_none_or(|name| c.name() == name)) {
        assert_class(class, first, n);
    }
}

/// Three constructed pitchforks once certified with roots lost (the straight root
/// or the pair, three roots within 2e-10 of their size seen as one): the
/// double-double eliminant's `C⁻¹` was only double-accurate, and its isolation
/// trusted it to 1e-26 of its scale. Whatever they are certified with now is right.
#[test]
fn pitchforks_once_certified_wrongly_are_not() {
    for seed in [4294988251, 4294993840, 4295016196] {
        let case = exact3::case(Class::Pitchfork, seed);
        let sol = solve3(&case.eqs).unwrap();
        if sol.certified() {
            exact3::check(&case, &sol).unwrap_or_else(|e| panic!("seed {seed}: {e} [{:?}]", sol.certificate));
        }
    }
}

/// In a sign region the solver returns exactly the roots in it (the boundary
/// included) wherever both answers are certified, whichever unknowns are restricted.
#[test]
fn regions_keep_exactly_their_roots() {
    let regions: Vec<[i8; 3]> =
        (0..27).map(|k| [(k % 3) as i8 - 1, (k / 3 % 3) as i8 - 1, (k / 9) as i8 - 1]).collect();
    let mut compared = 0;
    for class in CLASSES {
        for seed in 0..25 {
            let case = exact3::case(class, 7_000 + seed);
            let all = solve3(&case.eqs).unwrap();
            if !all.certified() {
                continue;
            }
            for &region in &regions {
                let sol = solve3_in(&case.eqs, region).unwrap();
                if !sol.certified() {
                    continue;
                }
                compared += 1;
                // the boundary as the solver has it: a coordinate of the wrong sign within
                // 1e-13 of the root's size is on it (a zero coordinate computed as 1e-15)
                let inside = |x: [f64; 3]| {
                    let size = x.iter().fold(0.0f64, |m, c| m.max(c.abs()));
                    (0..3).all(|k| region[k] == 0 || x[k] * f64::from(region[k]) >= -1e-13 * size)
                };
                let want = all.roots.iter().filter(|r| inside(r.point())).count();
                assert_eq!(sol.roots.len(), want, "{} seed {seed} region {region:?}", class.name());
            }
        }
    }
    assert!(compared > 2_500, "only {compared} certified region answers compared");
}

/// The share of uncertified orthant solves each class is held to (measured on the
/// exhaustive tier's 2 000 seeds × 8 orthants, 2026-12-20, after the splitting of
/// nearly singular points: none uncertified but in `mixed`, 0.25 %, whose
/// uncertified cases have numerically singular solutions, and the declared
/// degenerate class; with a margin). Before an orthant took the whole space's
/// certified answer when its own failed, 1.2–1.7 % of the orthants were
/// uncertified in the general classes and 70 % in the zero-bias structure, whose
/// two straight-swimming solutions lie on the boundary of every orthant; every one
/// of them had found its roots.
fn orthant_ceiling(class: Class) -> f64 {
    match class {
        Class::Mixed => 0.01,
        Class::Double => 1.0,
        // the straight solution on the boundary of every orthant with its pair near
        // it: 27.6 % on 100 seeds × 8 orthants (2026-12-23), none wrong
        Class::Pitchfork => 0.35,
        _ => 0.005,
    }
}

/// In each of the eight orthants (every unknown restricted: the first
/// elimination's half-line, where the eliminant is isolated by Descartes' rule when
/// it can be) a certified answer is exactly the constructed roots in it, the
/// boundary included; and the orthants' answers are as often certified as
/// [`orthant_ceiling`] allows. `n` seeds per class from `first`. (An orthant
/// whose own certificate fails takes the whole space's: this checks both.)
fn orthant_census(n: u64, first: u64) {
    for class in CLASSES {
        let start = std::time::Instant::now();
        let (mut solved, mut uncertified) = (0usize, 0usize);
        // (the declared degenerate class on a quarter of the seeds: every fallback
        // runs in every orthant, and it certifies next to nothing; the pitchfork's
        // clusters too)
        let n = match class {
            Class::Double | Class::Pitchfork => n.div_ceil(4),
            _ => n,
        };
        for seed in first..first + n {
            let case = exact3::case(class, seed);
            for k in 0..8 {
                let region = [1 - 2 * (k & 1) as i8, 1 - 2 * (k >> 1 & 1) as i8, 1 - 2 * (k >> 2 & 1) as i8];
                let inside = |x: &[f64; 3]| (0..3).all(|j| x[j] * f64::from(region[j]) >= 0.0);
                let here = exact3::Case {
                    eqs: case.eqs,
                    simple: case.simple.iter().filter(|x| inside(x)).copied().collect(),
                    double: case.double.iter().filter(|x| inside(x)).copied().collect(),
                };
                let sol = solve3_in(&case.eqs, region).unwrap();
                solved += 1;
                if !sol.certified() {
                    uncertified += 1;
                    continue;
                }
                if let Err(e) = exact3::check(&here, &sol) {
                    panic!("{} seed {seed} region {region:?}: {e} [{:?}]", class.name(), sol.certificate);
                }
            }
        }
        let share = uncertified as f64 / solved as f64;
        println!(
            "{}: {solved} orthant solves, uncertified {:.2} % ({:.1} s)",
            class.name(),
            100.0 * share,
            start.elapsed().as_secs_f64()
        );
        assert!(share <= orthant_ceiling(class), "{}: {:.2} % of orthants uncertified", class.name(), 100.0 * share);
    }
}

#[test]
fn orthants_find_exactly_the_constructed_roots_in_them() {
    orthant_census(50, 9_000);
}

#[test]
#[ignore = "exhaustive tier: 2 000 cases per class in every orthant (PLANAR_REGION_CASES to change)"]
fn orthants_on_many_cases() {
    let n = std::env::var("PLANAR_REGION_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2_000);
    orthant_census(n, 1 << 33);
}

#[test]
fn degenerate_systems_get_their_verdicts() {
    use fishturn_solver::planar::Verdict3;
    let q = Quadric([1.0, 0.5, -1.0, 0.25, 2.0, 1.0, -0.5, 0.75, 1.5, -2.0]);
    let r = Quadric([0.5, -1.0, 0.25, 2.0, 1.0, -0.5, 0.75, 1.5, -2.0, 1.0]);
    let twice = Quadric(q.0.map(|c| 2.0 * c));
    assert_eq!(solve3(&[q, twice, q]).unwrap().verdict, Verdict3::Surface);
    assert_eq!(solve3(&[q, twice, r]).unwrap().verdict, Verdict3::Curve);
    let constant = Quadric([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(solve3(&[q, r, constant]).unwrap().verdict, Verdict3::Inconsistent);
    // a plane (no quadratic part) and two quadrics: the conic solver finishes
    let plane = Quadric([-1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let sphere = Quadric([-3.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let cyl = Quadric([-1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    let sol = solve3(&[sphere, plane, cyl]).unwrap();
    assert!(sol.certified(), "{sol:?}");
    for root in &sol.roots {
        for e in [sphere, plane, cyl] {
            assert!(e.relative_residual(root.point()) < 1e-13);
        }
    }
    // x + y + z = 1, x² + y² + z² = 3, x² + y² = 1: z = ±√2; at z = √2 the circle
    // meets the line x + y = 1 − √2 twice, at z = −√2 the line x + y = 1 + √2 misses it
    assert_eq!(sol.roots.len(), 2, "{sol:?}");
    assert!(solve3(&[q, r, Quadric([f64::NAN; 10])]).is_err());
}

/// Every certificate of the chain certifies some case here, so each is tested.
#[test]
fn every_fallback_is_exercised() {
    let mut how = [0usize; 7];
    // (100 cases of each class but the double one, the slowest, which only ever
    // reaches the double-double elimination)
    for class in CLASSES.into_iter().filter(|&c| c != Class::Double) {
        how = std::array::from_fn(|k| how[k] + run(class, 1 << 34, 100).how[k]);
    }
    println!("certificates {how:?}");
    for c in [
        Certificate::Direct,
        Certificate::SecondElimination,
        Certificate::ExtendedPrecision,
        Certificate::Bezout,
        Certificate::ExactCount,
    ] {
        assert!(how[c as usize] > 0, "{c:?} never needed: {how:?}");
    }
}

/// Cases the certificate once missed, each for a reason of its own, now
/// certified and exact: two solutions about 1e-7 apart (relative to their size)
/// that Newton's method met as one nearly double point, proved apart from starts
/// on both sides of it and polished each in its own ball (spread); mirror pairs that
/// share the hidden coordinate in every elimination's frame, counted exactly in
/// another shear (zero-bias structure); a first unknown without a regular frame,
/// whose second elimination goes on to the Bézout and exact certificates (general);
/// a cluster of four whose one found point has conditioning 5e-5, split too since
/// the threshold is 1e-3 (general); a normal form spoilt by its leading block, whose
/// eliminant's real roots lift through the sheared conics instead (general); a
/// double complex root of the exact eliminant, which no longer refuses its frame
/// when the real roots are simple (four real, four complex).
#[test]
fn cases_once_uncertified_are_certified() {
    for (class, seed) in [
        (Class::General, 4_294_995_052),
        (Class::General, 4_295_019_881),
        (Class::Mixed, 4_294_980_588),
        (Class::Spread, 4_294_967_329),
        (Class::Spread, 4_294_967_515),
        (Class::Spread, 4_294_967_548),
        (Class::Mirror, 4_294_967_847),
        (Class::Mirror, 4_294_967_871),
        (Class::General, 4_294_968_170),
        (Class::General, 4_294_970_109),
        // the 10⁶ census of 2026-12-21: Bézout's solutions not all reached (every
        // eliminant lost to rounding, or the partner of a close pair), found by deflation
        (Class::Spread, 4_295_153_266),
        (Class::Spread, 4_295_191_425),
        (Class::Spread, 4_295_251_646),
        (Class::Spread, 4_295_270_540),
        (Class::Spread, 4_295_286_334),
        (Class::Mixed, 4_295_444_322),
        // two solutions sharing `t` in each of the exact count's first six frames
        (Class::Mirror, 4_295_814_293),
        // close pairs far from the origin: proved only by a centred solve's own Bézout
        (Class::Spread, 4_295_266_887),
        (Class::Spread, 4_295_940_937),
        // four close pairs, two equations' sum and difference free of one unknown:
        // every start from the conic pair they form (`planar::block`)
        (Class::Spread, 4_295_347_649),
    ] {
        let case = exact3::case(class, seed);
        let sol = solve3(&case.eqs).unwrap();
        if let Err(e) = exact3::check(&case, &sol) {
            panic!("{} seed {seed}: {e}", class.name());
        }
    }
}

#[test]
fn constructed_roots_are_roots() {
    for class in CLASSES {
        for seed in 0..200 {
            let case = exact3::case(class, seed);
            for r in case.simple.iter().chain(case.double.iter()) {
                for e in &case.eqs {
                    assert!(
                        e.eval(*r) == 0.0 || e.relative_residual(*r) < 1e-15,
                        "{} seed {seed}: {r:?} residual {}",
                        class.name(),
                        e.relative_residual(*r)
                    );
                }
            }
        }
    }
}

/// A double-class case (seed 2808) whose eliminant is a near-even sextic: nalgebra's
/// unlimited Schur iteration on its companion matrix ran for 16 s on it (one-off),
/// and cases like it kept the exhaustive tier's double class going for more than
/// 6 minutes (47 s with the iteration limited). Speed is not asserted here (no
/// timed tests; the exhaustive tier's run time shows it): the case's answer must be
/// exact where it is certified, and a watchdog keeps a solve that does not return
/// from hanging the suite.
#[test]
fn a_companion_whose_qr_iteration_stalls_ends() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let case = exact3::case(Class::Double, 2808);
        let sol = solve3(&case.eqs).unwrap();
        let _ = tx.send((sol.certified(), exact3::check(&case, &sol).is_ok()));
    });
    let (certified, exact) =
        rx.recv_timeout(std::time::Duration::from_secs(60)).expect("the solve did not return within 60 s");
    assert!(!certified || exact, "certified but not the case's roots");
}

/// Double-class cases that the exhaustive tier (2·10⁴ cases) found certified
/// wrongly, by the double-double elimination: a double solution was found and
/// verified, but its abscissa of the hidden unknown lay in no bracket and no
/// cluster of the isolation (the double-double eliminant's double root judged of
/// certain sign), and the point was dropped. A verified point outside every
/// bracket and cluster now withdraws the certificate and is kept.
#[test]
fn a_verified_point_the_isolation_did_not_see_withdraws_the_certificate() {
    for seed in [3870u64, 6584, 7388] {
        let wrong = run(Class::Double, (1 << 32) + seed, 1).wrong;
        assert!(wrong.is_empty(), "seed 2^32 + {seed}: {wrong:?}");
    }
}
