//! Cases found by the property tests when run with many more cases than the
//! suite does (`cases: 20_000`), kept as fixed tests.

mod common;

use common::{combo, conics_through};
use fishturn_solver::solve;

/// Roots four orders of magnitude apart in both coordinates, where the eliminant
/// is ill-conditioned at every root of the resultant and each root gives four
/// candidates: 28 in all, of which a fixed list of 16 kept only the first (the root
/// at (0.025, 782.5) was silently dropped).
#[test]
fn every_candidate_is_kept_when_the_eliminant_is_ill_conditioned_everywhere() {
    let pts = [
        (0.025454970913915572, 782.5027854016436),
        (616.4166747755804, 0.01),
        (0.001, 715.293956848168),
        (557.2291518681423, 0.001),
    ];
    let b = conics_through(&pts, &[]);
    let (p, q) = (combo(&b, 0.2, 1.7793550048387494), combo(&b, 0.23526236861066868, 0.2));
    let sol = solve(&p, &q).unwrap();
    assert_eq!(sol.roots.len(), 4, "{:?}", sol.roots);
    for &(x, y) in &pts {
        let size = x.abs().max(y.abs());
        assert!(
            sol.roots.iter().any(|r| (r.x - x).abs() <= 1e-6 * (x.abs() + 1e-4 * size)
                && (r.y - y).abs() <= 1e-6 * (y.abs() + 1e-4 * size)),
            "({x}, {y}) missing: {:?}",
            sol.roots
        );
    }
}
