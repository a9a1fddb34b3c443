//! Convergence study of the quadrature rules in the generated code: the node
//! counts in `gaits/*.toml` ([quadrature]) are justified here. At the corners
//! of each gait's accuracy box, the error of the built-in rule (against a rule
//! four times larger) must be below 1e-14 of each equation's largest coefficient.

#[path = "support/random.rs"]
mod random;
use fishturn::gait::{self, GaitSpec};
use fishturn::quadrature::{composite_gauss_legendre, gauss_legendre, nested_size};
use random::Stream;

/// The common body parameters, listed first in every gait.
const BODY: usize = 7;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn point(g: &GaitSpec, set: &[(&str, f64)]) -> Vec<f64> {
    let mut v = g.preset("tan2010-sim").unwrap();
    for (k, x) in set {
        v[g.index(k).unwrap()] = *x;
    }
    v
}

/// Worst error of `c` against `exact`, relative to each equation's largest coefficient.
fn err(c: &[f64; 12], exact: &[f64; 12]) -> f64 {
    let mut worst = 0.0f64;
    for eq in 0..2 {
        let s = (0..6).map(|k| exact[eq * 6 + k].abs()).fold(0.0, f64::max);
        for k in 0..6 {
            worst = worst.max((c[eq * 6 + k] - exact[eq * 6 + k]).abs() / s);
        }
    }
    worst
}

/// Corners of the accuracy box of each gait.
fn corners(name: &str) -> Vec<Vec<(&'static str, f64)>> {
    match name {
        "rigid" => {
            let mut out = Vec::new();
            for tb in [-60.0, 0.0, 60.0] {
                for t0 in [0.0, 30.0, 60.0] {
                    out.push(vec![("theta_b", tb * DEG), ("theta_0", t0 * DEG)]);
                }
            }
            out
        }
        "curvature" => {
            let mut out = Vec::new();
            for kb in [-50.0, 0.0, 50.0] {
                for k0 in [-50.0, 0.0, 25.0, 50.0] {
                    out.push(vec![("kappa_b", kb), ("kappa_0", k0)]);
                }
            }
            out
        }
        "harmonic" => {
            let mut out = Vec::new();
            for t0 in [0.0, 60.0] {
                for t2 in [-30.0, 0.0, 30.0] {
                    for p2 in [0.0, 90.0] {
                        out.push(vec![
                            ("theta_b", 60.0 * DEG),
                            ("theta_0", t0 * DEG),
                            ("theta_2", t2 * DEG),
                            ("phi_2", p2 * DEG),
                        ]);
                    }
                }
            }
            out
        }
        "composite" => {
            let mut out = Vec::new();
            for tb in [-60.0, 60.0] {
                for t0 in [0.0, 60.0] {
                    for (kb, k0) in [(-50.0, 50.0), (50.0, 50.0), (0.0, 0.0), (50.0, -50.0)] {
                        out.push(vec![
                            ("L", 0.08),
                            ("theta_b", tb * DEG),
                            ("theta_0", t0 * DEG),
                            ("kappa_b", kb),
                            ("kappa_0", k0),
                            ("psi", 1.0),
                        ]);
                    }
                }
            }
            out
        }
        "twolink" => {
            let mut out = Vec::new();
            for t1 in [0.0, 60.0] {
                for t2 in [0.0, 60.0] {
                    for p in [0.0, 180.0] {
                        out.push(vec![
                            ("theta1_b", 60.0 * DEG),
                            ("theta1_0", t1 * DEG),
                            ("theta2_0", t2 * DEG),
                            ("phi_2", p * DEG),
                        ]);
                    }
                }
            }
            out
        }
        "wave" => {
            let mut out = Vec::new();
            for tb in [-60.0, 60.0] {
                for (kb, k0) in [(0.0, 0.0), (-20.0, 20.0), (20.0, -20.0), (20.0, 20.0)] {
                    for k in [1e-3, 40.0, 80.0] {
                        out.push(vec![("L", 0.08), ("theta_b", tb * DEG), ("kappa_b", kb), ("kappa_0", k0), ("k", k)]);
                    }
                }
            }
            out
        }
        "carangiform" => {
            let mut out = Vec::new();
            for tb in [-60.0, 60.0] {
                for (ab, at) in [(0.0, 0.0), (0.0, 30.0), (10.0, -30.0), (10.0, 30.0)] {
                    for k in [0.0, 40.0, 80.0] {
                        out.push(vec![
                            ("L", 0.08),
                            ("theta_b", tb * DEG),
                            ("alpha_b", ab * DEG),
                            ("alpha_t", at * DEG),
                            ("k", k),
                        ]);
                    }
                }
            }
            out
        }
        other => panic!("no accuracy box declared for gait `{other}`"),
    }
}

fn study(name: &str) -> (String, f64) {
    let g = gait::find(name).unwrap();
    let mut table = format!("gait {name}: built-in {} time nodes, {} tail nodes\n", g.time_nodes, g.arc_nodes);
    let big_t = g.time_rule(4 * g.time_nodes);
    let big_a = gauss_legendre((4 * g.arc_nodes).max(8));
    let mut worst_builtin = 0.0f64;
    let sizes_t = [4usize, 8, 12, 16, 20, 24, 28, 32, 40, 48, 56, 64];
    let mut row_t = vec![0.0f64; sizes_t.len()];
    let sizes_a = [4usize, 6, 8, 10, 12, 14, 16, 20, 24, 28, 32];
    let mut row_a = vec![0.0f64; sizes_a.len()];
    for c in corners(name) {
        let v = point(g, &c);
        let exact = (g.coefficients_with)(&v, &big_t.as_rule(), &big_a.as_rule());
        worst_builtin = worst_builtin.max(err(&(g.coefficients)(&v), &exact));
        for (i, &n) in sizes_t.iter().enumerate() {
            let r = g.time_rule(n);
            row_t[i] = row_t[i].max(err(&(g.coefficients_with)(&v, &r.as_rule(), &big_a.as_rule()), &exact));
        }
        if g.arc_nodes > 0 {
            for (i, &n) in sizes_a.iter().enumerate() {
                let r = gauss_legendre(n);
                row_a[i] = row_a[i].max(err(&(g.coefficients_with)(&v, &big_t.as_rule(), &r.as_rule()), &exact));
            }
        }
    }
    table.push_str("time nodes | worst error over the box corners (relative to equation scale)\n");
    for (n, e) in sizes_t.iter().zip(&row_t) {
        table.push_str(&format!("{n:>10} | {e:.1e}\n"));
    }
    if g.arc_nodes > 0 {
        table.push_str("tail nodes | worst error\n");
        for (n, e) in sizes_a.iter().zip(&row_a) {
            table.push_str(&format!("{n:>10} | {e:.1e}\n"));
        }
    }
    table.push_str(&format!("built-in rules: worst error {worst_builtin:.1e}\n"));
    (table, worst_builtin)
}

#[test]
fn built_in_rules_are_converged_over_the_accuracy_box() {
    for g in gait::gaits() {
        // the gait fin's rules are its shape's discretisation (docs/fin.md)
        if g.name == "fin" {
            continue;
        }
        let (table, worst) = study(g.name);
        println!("{table}");
        assert!(worst <= 1e-14, "{table}");
    }
}

/// Size-adaptive rules (tangent-angle tails): at every corner of each gait's own
/// (tail) parameter box, the body at a random point, and at 64 random points of the
/// whole declared box, the rules that `coefficients` picks agree with rules four
/// times as large to 1e-14 of each equation's largest coefficient, or to ten times
/// the rounding floor where that is higher (the largest spread among rules 2, 3 and
/// 4 times as large: at extreme points — a tail curled several turns, far from the
/// centre of mass — the integrands cancel and rounding alone moves the sums by
/// ~1e-14). A too-small rule for any bandwidth would show as truncation error far
/// above either. Nested tails (travelling waves) are refined in panels: the
/// references have 2, 3 and 4 times the panels of 8 more nodes each (at most 40).
#[test]
fn adaptive_rules_are_converged_over_the_declared_parameter_box() {
    let mut checked = Vec::new();
    for g in gait::gaits().iter().filter(|g| g.bandwidths.is_some()) {
        assert_eq!(g.parameters[BODY - 1].name, "f", "the body's parameters come first");
        let own = g.parameters.len() - BODY;
        let corners = 1usize << own;
        let mut rng = Stream(0x5eed ^ g.name.len() as u64);
        // the points first (the random stream in order), then checked in parallel
        let points: Vec<Vec<f64>> = (0..corners + 64)
            .map(|k| {
                g.parameters
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        let u = if k < corners && i >= BODY { ((k >> (i - BODY)) & 1) as f64 } else { rng.next() };
                        p.min + u * (p.max - p.min)
                    })
                    .collect()
            })
            .collect();
        let ratio = |v: &Vec<f64>| -> f64 {
            let (nt, na) = g.rule_sizes(v);
            let nested = g.nested.then(|| nested_size((g.bandwidths.unwrap())(v)[1]));
            let with = |k: usize| {
                let t = g.time_rule(k * nt + 8 * k);
                let a = match nested {
                    Some((m, panels)) => composite_gauss_legendre((m + 8).min(40), k * panels),
                    None => gauss_legendre(k * na + 4 * k),
                };
                (g.coefficients_with)(v, &t.as_rule(), &a.as_rule())
            };
            let refs = [with(2), with(3), with(4)];
            // where the integrands cancel heavily, rounding alone moves the sums by
            // more than 1e-14: the spread of three converged references measures that floor
            let floor = err(&refs[0], &refs[1]).max(err(&refs[0], &refs[2])).max(err(&refs[1], &refs[2]));
            let e = err(&(g.coefficients)(v), &refs[2]);
            let tolerance = 1e-14f64.max(10.0 * floor);
            e / tolerance
        };
        use rayon::prelude::*;
        let ratios: Vec<f64> = points.par_iter().map(ratio).collect();
        let worst =
            ratios.iter().zip(&points).fold((0.0f64, vec![]), |w, (r, v)| if *r > w.0 { (*r, v.clone()) } else { w });
        println!(
            "gait {}: {corners} corners and 64 random points, worst error of the adaptive rules {:.2} of the tolerance at {:?}",
            g.name, worst.0, worst.1
        );
        assert!(worst.0 <= 1.0, "gait {}: {:.2} of the tolerance at {:?}", g.name, worst.0, worst.1);
        checked.push(g.name);
    }
    checked.sort();
    assert_eq!(checked, ["carangiform", "composite", "curvature", "wave"], "every tangent-angle gait is adaptive");
}

/// The sized rules at the points of the table in `docs/convergence.md`: the
/// sizes picked are at least the smallest ladder sizes that reach 1e-15 of the
/// equation scale against a rule four times larger (the other dimension held
/// large); the table's "needed" column is what this prints.
#[test]
fn sized_rules_cover_the_measured_need_at_the_documented_points() {
    let g = gait::find("curvature").unwrap();
    let points: [&[(&str, f64)]; 3] = [&[], &[("L", 0.2)], &[("kappa_b", 50.0), ("kappa_0", 50.0)]];
    for set in points {
        let v = point(g, set);
        let (nt, na) = g.rule_sizes(&v);
        let (big_t, big_a) = (g.time_rule(4 * nt), gauss_legendre(4 * na));
        let exact = (g.coefficients_with)(&v, &big_t.as_rule(), &big_a.as_rule());
        let need_t = (4..=nt.max(4))
            .step_by(2)
            .find(|&n| err(&(g.coefficients_with)(&v, &g.time_rule(n).as_rule(), &big_a.as_rule()), &exact) <= 1e-15);
        let need_a = (2..=na.max(2)).find(|&n| {
            err(&(g.coefficients_with)(&v, &big_t.as_rule(), &gauss_legendre(n).as_rule()), &exact) <= 1e-15
        });
        let bw = (g.bandwidths.unwrap())(&v);
        println!("{set:?}: bandwidths {bw:.3?}, picked {nt} x {na}, needed {need_t:?} x {need_a:?}");
        assert!(need_t.is_some() && need_a.is_some(), "{set:?}: the picked rule {nt} x {na} does not reach 1e-15");
    }
    let c = gait::find("composite").unwrap();
    let v = c.preset("tan2010-sim").unwrap();
    println!("composite at tan2010-sim: picked {:?} (README performance table)", c.rule_sizes(&v));
}

/// The choice of the time rule (issue: "Gauss–Legendre or the periodic rule, by
/// measured accuracy per node"): at each gait's `tan2010-sim` point and at the last
/// corner of its accuracy box (largest amplitudes), the n-node periodic (trapezoid) rule over the
/// period against the n-node Gauss–Legendre rule mapped onto [0, 2π), both against a
/// 256-node periodic rule (tail rule held large). The periodic rule converges
/// geometrically on these smooth periodic integrands and reaches 1e-13 of the
/// equation scale with clearly fewer nodes: with as many, Gauss–Legendre (which
/// treats the period as an interval with ends) is still 100 times or more above that.
#[test]
fn the_periodic_time_rule_needs_fewer_nodes_than_gauss_legendre() {
    use fishturn::quadrature::{periodic, OwnedPeriodicRule};
    let gauss_in_time = |n: usize| {
        let g = gauss_legendre(n);
        let phase: Vec<f64> = g.node.iter().map(|x| std::f64::consts::TAU * x).collect();
        OwnedPeriodicRule {
            sin: phase.iter().map(|s| s.sin()).collect(),
            cos: phase.iter().map(|s| s.cos()).collect(),
            phase,
            weight: g.weight.clone(),
        }
    };
    let sizes = [8usize, 12, 16, 20, 24, 32, 40, 48, 64, 80, 96, 128];
    let mut table = String::from("gait, point | n: periodic error / Gauss–Legendre error\n");
    for g in gait::gaits().iter().filter(|g| g.name != "fin") {
        let corner = corners(g.name).pop().expect("a box corner");
        for (label, v) in [("tan2010-sim", point(g, &[])), ("box corner", point(g, &corner))] {
            let (_, na) = g.rule_sizes(&v);
            let arc = gauss_legendre((4 * na).max(8));
            let exact = (g.coefficients_with)(&v, &periodic(256).as_rule(), &arc.as_rule());
            let errors: Vec<(usize, f64, f64)> = sizes
                .iter()
                .map(|&n| {
                    let ep = err(&(g.coefficients_with)(&v, &periodic(n).as_rule(), &arc.as_rule()), &exact);
                    let eg = err(&(g.coefficients_with)(&v, &gauss_in_time(n).as_rule(), &arc.as_rule()), &exact);
                    (n, ep, eg)
                })
                .collect();
            let need = |pick: fn(&(usize, f64, f64)) -> f64| errors.iter().find(|e| pick(e) <= 1e-13).map(|e| e.0);
            let (need_p, need_g) = (need(|e| e.1), need(|e| e.2));
            table.push_str(&format!("{} {label}: ", g.name));
            for (n, ep, eg) in &errors {
                table.push_str(&format!("{n}: {ep:.0e}/{eg:.0e}  "));
            }
            table.push_str(&format!("-> 1e-13 with {need_p:?} periodic, {need_g:?} Gauss nodes\n"));
            let need_p = need_p.unwrap_or_else(|| panic!("{table}\nperiodic rule does not reach 1e-13"));
            // with the nodes the periodic rule needs, Gauss–Legendre is still at least
            // 100 times above the threshold, and it needs more nodes to get there
            let at_need = errors.iter().find(|e| e.0 == need_p).expect("a measured size").2;
            assert!(at_need >= 1e-11, "{table}\nGauss–Legendre {at_need:.0e} with {need_p} nodes");
            assert!(need_g.is_none_or(|ng| ng > need_p), "{table}");
        }
    }
    println!("{table}");
}
