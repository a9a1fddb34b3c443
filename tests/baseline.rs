//! The benchmark baseline computes the same balance functions as the generated
//! coefficients, and its Newton iteration lands on one of the enumerated roots.

use fishturn::baseline::{Baseline, Body, Tail};
use fishturn::coefficients::coefficients;
use fishturn::gait;
use fishturn::turns::steady_turns;

fn setup(name: &str) -> (Baseline, fishturn::coefficients::Coefficients) {
    let g = gait::find(name).unwrap();
    let v = g.preset("tan2010-sim").unwrap();
    let p = |k: &str| v[g.index(k).unwrap()];
    let body =
        Body { l: p("L"), b: p("b"), c: p("c"), cd: p("Cd"), rho: p("rho"), s: p("S"), gamma: p("gamma"), f: p("f") };
    let tail = match name {
        "rigid" => Tail::Rigid { theta_b: p("theta_b"), theta_0: p("theta_0") },
        _ => Tail::Curvature { kappa_b: p("kappa_b"), kappa_0: p("kappa_0") },
    };
    (Baseline::new(tail, body, 40, 16), coefficients(g, &v))
}

#[test]
fn baseline_balances_equal_the_generated_quadratics() {
    for name in ["rigid", "curvature"] {
        let (b, c) = setup(name);
        for (w, v) in [(-0.1, 0.07), (0.6, -0.1), (1.3, 0.2), (-2.0, 0.01)] {
            let (f, g) = b.balance(w, v);
            let scale_f = c.a.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let scale_g = c.big_a.iter().map(|x| x.abs()).fold(0.0, f64::max);
            assert!((f - c.force(w, v)).abs() < 1e-11 * scale_f, "{name} F at ({w}, {v}): {f} vs {}", c.force(w, v));
            assert!((g - c.moment(w, v)).abs() < 1e-11 * scale_g, "{name} G at ({w}, {v}): {g} vs {}", c.moment(w, v));
        }
        let (w, v) = b.solve_from(-0.1, 0.05).expect("Newton converges from a nearby guess");
        let roots = steady_turns(&c, 1.0, None).unwrap();
        assert!(
            roots.roots.iter().any(|t| (t.omega1 - w).abs() < 1e-9 * w.abs() && (t.v - v).abs() < 1e-9 * v.abs()),
            "{name}"
        );
    }
}
