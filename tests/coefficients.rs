//! The generated coefficients against the independent inertial-frame path, and
//! the limits and symmetries they must obey.

mod support;

use fishturn::gait::{self, GaitSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use support::reference::{self, Body, Config, Tail};

const DEG: f64 = std::f64::consts::PI / 180.0;

fn values(g: &GaitSpec, set: &[(&str, f64)]) -> Vec<f64> {
    let mut v = g.preset("tan2010-sim").unwrap();
    for (k, x) in set {
        let i = g.index(k).unwrap_or_else(|| panic!("{k}"));
        v[i] = *x;
    }
    v
}

fn body_of(g: &GaitSpec, v: &[f64]) -> Body {
    let p = |k: &str| v[g.index(k).unwrap()];
    Body { b: p("b"), c: p("c"), cd: p("Cd"), rho: p("rho"), s: p("S"), gamma: p("gamma"), f: p("f") }
}

/// Largest |difference| relative to the mixed scale, per coefficient, and the worst.
fn compare(gen: &[f64; 12], refc: &[f64; 12]) -> (f64, String) {
    let mut worst = 0.0f64;
    let mut report = String::new();
    for eq in 0..2 {
        let s = &refc[eq * 6..eq * 6 + 6];
        let scale = s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for k in 0..6 {
            let (g, r) = (gen[eq * 6 + k], refc[eq * 6 + k]);
            let d = (g - r).abs();
            // relative where the coefficient is not (numerically) zero; else relative to the equation scale
            let e = if g == 0.0 || r.abs() < 1e-2 * scale { d / (1e-14 * scale) } else { d / (1e-12 * r.abs()) };
            worst = worst.max(e);
            report.push_str(&format!(
                "{}{k}: gen {g:+.16e} ref {r:+.16e} err {e:.2e}\n",
                if eq == 0 { "a" } else { "A" }
            ));
        }
    }
    (worst, report)
}

/// Tolerances of the agreement check (see README, "Accuracy"): a coefficient
/// that the generator found identically zero must be zero in the reference to
/// 1e-14 of its equation's largest coefficient; every other coefficient must
/// agree to 1e-12 relative, or, where it is itself smaller than 1e-2 of the
/// equation scale (near-cancelling odd coefficients at small bias), to 1e-14 of
/// the equation scale.
fn check(label: &str, gen: &[f64; 12], refc: &[f64; 12]) -> f64 {
    let (worst, report) = compare(gen, refc);
    assert!(worst <= 1.0, "{label}: worst normalised error {worst:.2e} > 1\n{report}");
    worst
}

/// [`check`] where the reference itself is noisy (travelling waves: the reference
/// integrates the tangent twice, through the nested inner rule, inside its jets):
/// every coefficient must agree to 1e-12
/// relative or to 2e-14 of its equation's scale, whichever is larger, or to four
/// times the reference's disagreement with `other` (the same reference by other
/// rules), which must itself stay below 1e-13 of the scale. The 2e-14
/// is measured: at zero bias, where symmetry makes `A3` exactly zero (the generated
/// value is 1.2e-17), the reference gives 2.0e-16 and 1.6e-16 by the two
/// configurations, 1.4e-14 of the scale.
fn check_noisy(label: &str, gen: &[f64; 12], refc: &[f64; 12], other: &[f64; 12]) -> f64 {
    let mut worst = 0.0f64;
    let (_, report) = compare(gen, refc);
    for eq in 0..2 {
        let scale = refc[eq * 6..eq * 6 + 6].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for k in 0..6 {
            let i = eq * 6 + k;
            let (g, r) = (gen[i], refc[i]);
            let d = (g - r).abs();
            let noise = (r - other[i]).abs();
            assert!(
                noise <= 1e-13 * scale,
                "{label}: the reference disagrees with itself by {noise:.2e} at {i}\n{report}"
            );
            let e = d / (1e-12 * r.abs()).max(2e-14 * scale).max(4.0 * noise);
            worst = worst.max(e);
        }
    }
    assert!(worst <= 1.0, "{label}: worst normalised error {worst:.2e} > 1\n{report}");
    worst
}

fn sample(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.gen::<f64>()
}

fn random_body(rng: &mut ChaCha8Rng) -> [(&'static str, f64); 7] {
    [
        ("b", sample(rng, 0.005, 0.05)),
        ("c", sample(rng, 0.02, 0.15)),
        ("Cd", sample(rng, 0.0, 0.5)),
        ("rho", sample(rng, 900.0, 1100.0)),
        ("S", sample(rng, 0.001, 0.05)),
        ("gamma", sample(rng, 0.0, 1e-3)),
        ("f", sample(rng, 0.1, 10.0)),
    ]
}

#[test]
fn rigid_matches_the_inertial_frame_reference_across_the_box() {
    let g = gait::find("rigid").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0001);
    let cfg = Config { nt: 64, na: 24, ninner: 4, w1: 0.37 };
    let mut cases: Vec<(f64, f64)> =
        vec![(0.0, 0.0), (0.0, 60.0), (60.0, 60.0), (-60.0, 0.0), (-60.0, 60.0), (1e-6, 10.0)];
    for _ in 0..40 {
        cases.push((sample(&mut rng, -60.0, 60.0), sample(&mut rng, 0.0, 60.0)));
    }
    let mut worst = 0.0f64;
    for (tb, t0) in cases {
        let mut set = random_body(&mut rng).to_vec();
        let l = sample(&mut rng, 0.02, 0.2);
        set.extend([("L", l), ("theta_b", tb * DEG), ("theta_0", t0 * DEG)]);
        let v = values(g, &set);
        let gen = (g.coefficients)(&v);
        let tail = Tail::Rigid { l, theta_b: tb * DEG, theta_0: t0 * DEG };
        let r = reference::coefficients(&tail, &body_of(g, &v), &cfg);
        worst = worst.max(check(&format!("rigid theta_b={tb}deg theta_0={t0}deg {set:?}"), &gen, &r));
    }
    println!("rigid: worst error as a fraction of the tolerance: {worst:.2e}");
}

#[test]
fn curvature_matches_the_inertial_frame_reference_across_the_box_and_through_zero() {
    let g = gait::find("curvature").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0002);
    let cfg = Config { nt: 128, na: 40, ninner: 40, w1: 0.37 };
    // corners, kappa touching zero (|kappa_b| = |kappa_0|), kappa crossing zero, exactly zero
    let mut cases: Vec<(f64, f64)> = vec![
        (0.0, 0.0),
        (50.0, 50.0),
        (-50.0, 50.0),
        (50.0, -50.0),
        (8.7266, 8.7266),
        (1e-9, 4.36),
        (0.0, 50.0),
        (50.0, 0.0),
        (-3.0, 0.0),
    ];
    for _ in 0..16 {
        cases.push((sample(&mut rng, -50.0, 50.0), sample(&mut rng, -50.0, 50.0)));
    }
    let mut worst = 0.0f64;
    for (kb, k0) in cases {
        let mut set = random_body(&mut rng).to_vec();
        set.extend([("kappa_b", kb), ("kappa_0", k0)]);
        let v = values(g, &set);
        let gen = (g.coefficients)(&v);
        let tail = Tail::Curvature { l: v[g.index("L").unwrap()], kappa_b: kb, kappa_0: k0 };
        let r = reference::coefficients(&tail, &body_of(g, &v), &cfg);
        worst = worst.max(check(&format!("curvature kappa_b={kb} kappa_0={k0} {set:?}"), &gen, &r));
    }
    println!("curvature: worst error as a fraction of the tolerance: {worst:.2e}");
}

#[test]
fn straight_curvature_tail_equals_the_unbent_rigid_tail() {
    let (gc, gr) = (gait::find("curvature").unwrap(), gait::find("rigid").unwrap());
    for (l, f) in [(0.08, 1.0), (0.053, 2.0), (0.3, 7.0)] {
        let c = (gc.coefficients)(&values(gc, &[("L", l), ("f", f), ("kappa_b", 0.0), ("kappa_0", 0.0)]));
        let r = (gr.coefficients)(&values(gr, &[("L", l), ("f", f), ("theta_b", 0.0), ("theta_0", 0.0)]));
        for k in 0..12 {
            assert!((c[k] - r[k]).abs() <= 1e-15 * (1.0 + r[k].abs()), "k={k}: {} vs {}", c[k], r[k]);
        }
    }
}

/// Mirror symmetry: reflecting the gait (theta -> -theta, kappa -> -kappa) flips
/// exactly the coefficients that are odd in the bias. The turn reverses
/// (omega1 -> -omega1) while v is unchanged, so the odd ones are those of
/// odd total degree in omega1 in the force balance and of even degree in the
/// moment balance (whose sign flips with the turn): a1, a4 and A0, A2, A3, A5
/// (A3 vanishes identically for the rigid and curvature tails).
#[test]
fn mirrored_gaits_flip_exactly_the_odd_coefficients() {
    let odd = [false, true, false, false, true, false, true, false, true, true, false, true];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // the parameters that change sign in the mirror image; amplitudes that must
    // stay non-negative are flipped by half a period instead (not here)
    let gaits: [(&str, &[&str]); 4] = [
        ("rigid", &["theta_b", "theta_0"]),
        ("curvature", &["kappa_b", "kappa_0"]),
        ("wave", &["theta_b", "kappa_b", "kappa_0"]),
        ("carangiform", &["theta_b", "alpha_b", "alpha_t"]),
    ];
    for (name, keys) in gaits {
        let g = gait::find(name).unwrap();
        for _ in 0..20 {
            let mut set: Vec<(&str, f64)> = Vec::new();
            for &key in keys {
                let p = &g.parameters[g.index(key).unwrap()];
                let lo = if p.min < 0.0 { p.min } else { 0.0 };
                set.push((key, sample(&mut rng, lo, p.max)));
            }
            if name == "wave" {
                set.push(("k", 10f64.powf(sample(&mut rng, -3.0, 2.3))));
            }
            if name == "carangiform" {
                set.push(("k", sample(&mut rng, 0.0, 200.0)));
            }
            let c = (g.coefficients)(&values(g, &set));
            let flipped: Vec<(&str, f64)> =
                set.iter().map(|&(k, v)| if keys.contains(&k) { (k, -v) } else { (k, v) }).collect();
            let m = (g.coefficients)(&values(g, &flipped));
            let scale = |eq: usize| (0..6).map(|k| c[eq * 6 + k].abs()).fold(0.0, f64::max);
            for k in 0..12 {
                let want = if odd[k] { -c[k] } else { c[k] };
                assert!((m[k] - want).abs() <= 1e-14 * scale(k / 6), "{name} {set:?} k={k}: {} vs {want}", m[k]);
            }
        }
    }
}

#[test]
fn symmetric_gaits_have_vanishing_odd_coefficients() {
    // zero bias: the gait equals its mirror image half a period later
    let cases: [(&str, &[(&str, f64)]); 4] = [
        ("rigid", &[("theta_b", 0.0), ("theta_0", 30.0 * DEG)]),
        ("curvature", &[("kappa_b", 0.0), ("kappa_0", 20.0)]),
        ("wave", &[("theta_b", 0.0), ("kappa_b", 0.0), ("kappa_0", 20.0), ("k", 60.0)]),
        ("carangiform", &[("theta_b", 0.0), ("alpha_b", 5.0 * DEG), ("alpha_t", 20.0 * DEG), ("k", 60.0)]),
    ];
    for (name, set) in cases {
        let g = gait::find(name).unwrap();
        let c = (g.coefficients)(&values(g, set));
        for (k, eq) in [(1, 0), (4, 0), (6, 1), (8, 1), (9, 1), (11, 1)] {
            let scale = (0..6).map(|j| c[eq * 6 + j].abs()).fold(0.0, f64::max);
            assert!(c[k].abs() <= 1e-14 * scale, "{name}: coefficient {k} = {} should vanish", c[k]);
        }
        assert!(c[0] > 0.0, "{name}: an oscillating tail produces thrust at rest (a0 > 0)");
    }
}

#[test]
fn harmonic_composite_and_twolink_match_the_reference_across_their_boxes() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0003);
    let mut worst = 0.0f64;
    for name in ["harmonic", "composite", "twolink"] {
        let g = gait::find(name).unwrap();
        let cases = if name == "composite" { 14 } else { 20 };
        for i in 0..cases {
            let mut set = random_body(&mut rng).to_vec();
            let deg = |r: &mut ChaCha8Rng, lo: f64, hi: f64| sample(r, lo, hi) * DEG;
            let tail = match name {
                "harmonic" => {
                    let (l, tb, t0, t2, p2) = (
                        sample(&mut rng, 0.02, 0.2),
                        deg(&mut rng, -60.0, 60.0),
                        deg(&mut rng, 0.0, 60.0),
                        deg(&mut rng, -30.0, 30.0),
                        deg(&mut rng, -180.0, 180.0),
                    );
                    set.extend([("L", l), ("theta_b", tb), ("theta_0", t0), ("theta_2", t2), ("phi_2", p2)]);
                    Tail::Harmonic { l, theta_b: tb, theta_0: t0, theta_2: t2, phi_2: p2 }
                }
                "composite" => {
                    // include kappa touching and crossing zero
                    let kb = if i < 2 { 0.0 } else { sample(&mut rng, -50.0, 50.0) };
                    let k0 = if i == 1 { kb.abs() + 5.0 } else { sample(&mut rng, -50.0, 50.0) };
                    let (l, tb, t0, psi) =
                        (0.08, deg(&mut rng, -60.0, 60.0), deg(&mut rng, 0.0, 60.0), deg(&mut rng, -180.0, 180.0));
                    set.extend([
                        ("L", l),
                        ("theta_b", tb),
                        ("theta_0", t0),
                        ("kappa_b", kb),
                        ("kappa_0", k0),
                        ("psi", psi),
                    ]);
                    Tail::Composite { l, theta_b: tb, theta_0: t0, kappa_b: kb, kappa_0: k0, psi }
                }
                _ => {
                    let (l1, l2) = (sample(&mut rng, 0.01, 0.1), sample(&mut rng, 0.01, 0.1));
                    let link1 = [deg(&mut rng, -60.0, 60.0), deg(&mut rng, 0.0, 60.0), deg(&mut rng, -180.0, 180.0)];
                    let link2 = [deg(&mut rng, -60.0, 60.0), deg(&mut rng, 0.0, 60.0), deg(&mut rng, -180.0, 180.0)];
                    set.extend([
                        ("L1", l1),
                        ("L2", l2),
                        ("theta1_b", link1[0]),
                        ("theta1_0", link1[1]),
                        ("phi_1", link1[2]),
                        ("theta2_b", link2[0]),
                        ("theta2_0", link2[1]),
                        ("phi_2", link2[2]),
                    ]);
                    Tail::TwoLink { l1, l2, link1, link2 }
                }
            };
            let v = values(g, &set);
            let gen = (g.coefficients)(&v);
            let cfg = if name == "composite" {
                Config { nt: 128, na: 40, ninner: 40, w1: 0.37 }
            } else {
                Config { nt: 96, na: 24, ninner: 4, w1: 0.37 }
            };
            let r = reference::coefficients(&tail, &body_of(g, &v), &cfg);
            worst = worst.max(check(&format!("{name} {set:?}"), &gen, &r));
        }
    }
    println!("harmonic/composite/twolink: worst error as a fraction of the tolerance: {worst:.2e}");
}

fn max_diff(a: &[f64; 12], b: &[f64; 12]) -> f64 {
    let mut worst = 0.0f64;
    for eq in 0..2 {
        let s = (0..6).map(|k| b[eq * 6 + k].abs()).fold(0.0, f64::max);
        for k in 0..6 {
            worst = worst.max((a[eq * 6 + k] - b[eq * 6 + k]).abs() / s);
        }
    }
    worst
}

#[test]
fn new_gaits_reduce_to_the_paper_gaits() {
    let (rigid, curv) = (gait::find("rigid").unwrap(), gait::find("curvature").unwrap());
    let (harm, comp, two) =
        (gait::find("harmonic").unwrap(), gait::find("composite").unwrap(), gait::find("twolink").unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..10 {
        let body = random_body(&mut rng).to_vec();
        let (tb, t0) = (sample(&mut rng, -60.0, 60.0) * DEG, sample(&mut rng, 0.0, 60.0) * DEG);
        let l = sample(&mut rng, 0.02, 0.2);
        let with = |extra: &[(&'static str, f64)]| {
            let mut s = body.clone();
            s.extend_from_slice(extra);
            s
        };
        let r = (rigid.coefficients)(&values(rigid, &with(&[("L", l), ("theta_b", tb), ("theta_0", t0)])));
        // harmonic with theta_2 = 0 is rigid
        let h = (harm.coefficients)(&values(
            harm,
            &with(&[("L", l), ("theta_b", tb), ("theta_0", t0), ("theta_2", 0.0), ("phi_2", 1.0)]),
        ));
        assert!(max_diff(&h, &r) < 1e-14, "harmonic vs rigid: {h:?} {r:?}");
        // composite with kappa = 0 is rigid
        let c = (comp.coefficients)(&values(
            comp,
            &with(&[("L", l), ("theta_b", tb), ("theta_0", t0), ("kappa_b", 0.0), ("kappa_0", 0.0), ("psi", 0.7)]),
        ));
        assert!(max_diff(&c, &r) < 1e-14, "composite vs rigid: {c:?} {r:?}");
        // two equal links are one rigid tail of length L1 + L2
        let l1 = sample(&mut rng, 0.1, 0.9) * l;
        let t = (two.coefficients)(&values(
            two,
            &with(&[
                ("L1", l1),
                ("L2", l - l1),
                ("theta1_b", tb),
                ("theta1_0", t0),
                ("phi_1", 0.0),
                ("theta2_b", tb),
                ("theta2_0", t0),
                ("phi_2", 0.0),
            ]),
        ));
        assert!(max_diff(&t, &r) < 1e-13, "twolink vs rigid: {t:?} {r:?}");
        // composite with a still base (theta = 0, psi = 0) is the curvature tail
        let (kb, k0) = (sample(&mut rng, -50.0, 50.0), sample(&mut rng, -50.0, 50.0));
        let cv = (curv.coefficients)(&values(curv, &with(&[("L", 0.08), ("kappa_b", kb), ("kappa_0", k0)])));
        let cc = (comp.coefficients)(&values(
            comp,
            &with(&[("L", 0.08), ("theta_b", 0.0), ("theta_0", 0.0), ("kappa_b", kb), ("kappa_0", k0), ("psi", 0.0)]),
        ));
        assert!(max_diff(&cc, &cv) < 1e-13, "composite vs curvature: {cc:?} {cv:?}");
    }
}

/// The travelling waves' limits, where they are gaits of the closed-form (chord)
/// path: a different evaluation of the same kinematics (the nested path integrates
/// the tangent numerically, the affine one has the chord in closed form). The two
/// differ by rounding of up to 2e-14 of the equation scale where the tail curls
/// (kappa L up to 15 rad: intermediate sums far larger than the moment), converged
/// in both (measured with rules three times larger), hence 1e-13 as for the other
/// cross-gait identities.
#[test]
fn travelling_waves_reduce_to_the_closed_form_gaits() {
    let (wave, car, comp) =
        (gait::find("wave").unwrap(), gait::find("carangiform").unwrap(), gait::find("composite").unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..8 {
        let body = random_body(&mut rng).to_vec();
        let with = |extra: &[(&'static str, f64)]| {
            let mut s = body.clone();
            s.extend_from_slice(extra);
            s
        };
        let l = sample(&mut rng, 0.02, 0.3);
        let tb = sample(&mut rng, -60.0, 60.0) * DEG;
        let (kb, k0) = (sample(&mut rng, -50.0, 50.0), sample(&mut rng, -50.0, 50.0));
        let composite = |t0: f64, kb: f64, k0: f64| {
            (comp.coefficients)(&values(
                comp,
                &with(&[("L", l), ("theta_b", tb), ("theta_0", t0), ("kappa_b", kb), ("kappa_0", k0), ("psi", 0.0)]),
            ))
        };
        // k -> 0: the wave's curvature is kappa_b + kappa_0 sin(s) all along, the
        // composite gait with a still base. At k = 1e-13 the O(k L) difference is
        // below the tolerance, while the quotient (cos(s - k a) - cos s)/k evaluated
        // as written would be wrong in the second digit.
        let w = (wave.coefficients)(&values(
            wave,
            &with(&[("L", l), ("theta_b", tb), ("kappa_b", kb), ("kappa_0", k0), ("k", 1e-13)]),
        ));
        let c = composite(0.0, kb, k0);
        assert!(max_diff(&w, &c) < 1e-13, "wave at k -> 0 vs composite: {}\n{w:?}\n{c:?}", max_diff(&w, &c));
        // no wave: kappa_0 = 0 at any k
        let k = 10f64.powf(sample(&mut rng, -3.0, 2.3));
        let w = (wave.coefficients)(&values(
            wave,
            &with(&[("L", l), ("theta_b", tb), ("kappa_b", kb), ("kappa_0", 0.0), ("k", k)]),
        ));
        let c = composite(0.0, kb, 0.0);
        assert!(max_diff(&w, &c) < 1e-13, "wave at kappa_0 = 0 vs composite: {}", max_diff(&w, &c));
        // carangiform at k = 0 is a standing wave: theta_0 = alpha_b, kappa_0 = alpha_t / L
        let (ab, at) = (sample(&mut rng, 0.0, 60.0) * DEG, sample(&mut rng, -60.0, 60.0) * DEG);
        let cg = (car.coefficients)(&values(
            car,
            &with(&[("L", l), ("theta_b", tb), ("alpha_b", ab), ("alpha_t", at), ("k", 0.0)]),
        ));
        let c = composite(ab, 0.0, at / l);
        assert!(max_diff(&cg, &c) < 1e-13, "carangiform at k = 0 vs composite: {}\n{cg:?}\n{c:?}", max_diff(&cg, &c));
    }
}

/// The travelling waves against the inertial-frame reference (the tangent
/// integrated numerically there, the wave's quotient by its own integral near
/// k = 0): k from 1e-3 (where `wave` is the composite gait) up, curvatures to the
/// box's limits.
#[test]
fn travelling_waves_match_the_inertial_frame_reference() {
    let worst = travelling_waves_against_the_reference(1);
    println!("travelling waves: worst error as a fraction of the tolerance: {worst:.2e}");
}

#[test]
#[ignore = "exhaustive tier (cargo test -- --include-ignored): 8 random points per travelling wave besides the corners"]
fn travelling_waves_match_the_inertial_frame_reference_at_eight_random_points() {
    let worst = travelling_waves_against_the_reference(8);
    println!("travelling waves: worst error as a fraction of the tolerance: {worst:.2e}");
}

/// The travelling waves' generated coefficients against the reference at the
/// named corners of their boxes and `random` random points per gait; the worst
/// error as a fraction of the tolerance.
fn travelling_waves_against_the_reference(random: usize) -> f64 {
    // The reference integrates the tangent by its own Gauss rule from the base to
    // every tail node, inside jets whose derivatives grow with the wave number; its
    // rounding grows with the radians of wave along the tail (measured: 1e-12 of the
    // scale at 65 rad, carangiform at alpha 55 deg, k = 140 1/m, L = 0.27 m), so it
    // is used up to 15 rad (k L <= 15, amplitudes to 40 deg), where it holds 2e-14 of
    // the scale. The rest of the box (k to 200 1/m, L to 1 m) is held to the
    // generated rules' own convergence, tests/convergence.rs.
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0011);
    let mut worst = 0.0f64;
    for name in ["wave", "carangiform"] {
        let g = gait::find(name).unwrap();
        let mut cases: Vec<[f64; 5]> = if name == "wave" {
            // [L, theta_b, kappa_b, kappa_0, k]
            vec![
                [0.08, 0.0, 8.7266, 4.36, 40.0],
                [0.08, 0.0, 0.0, 20.0, 1e-3],
                [0.08, 20.0 * DEG, -50.0, 50.0, 1e-3],
                [0.15, -30.0 * DEG, 50.0, -50.0, 100.0],
                [0.053, 0.0, 0.0, 0.0, 7.0],
            ]
        } else {
            // [L, theta_b, alpha_b, alpha_t, k]
            vec![
                [0.08, 20.0 * DEG, 2.0 * DEG, 8.0 * DEG, 40.0],
                [0.08, 0.0, 0.0, 30.0 * DEG, 0.0],
                [0.15, -60.0 * DEG, 40.0 * DEG, -40.0 * DEG, 100.0],
            ]
        };
        for _ in 0..random {
            let l = sample(&mut rng, 0.02, 0.15);
            let k_max = 15.0 / l;
            cases.push(if name == "wave" {
                let k = 10f64.powf(sample(&mut rng, -3.0, k_max.log10()));
                [
                    l,
                    sample(&mut rng, -60.0, 60.0) * DEG,
                    sample(&mut rng, -50.0, 50.0),
                    sample(&mut rng, -50.0, 50.0),
                    k,
                ]
            } else {
                let amp = 40.0;
                [
                    l,
                    sample(&mut rng, -60.0, 60.0) * DEG,
                    sample(&mut rng, -amp, amp) * DEG,
                    sample(&mut rng, -amp, amp) * DEG,
                    sample(&mut rng, 0.0, k_max),
                ]
            });
        }
        for c in cases {
            let mut set = random_body(&mut rng).to_vec();
            let keys: [&str; 5] = if name == "wave" {
                ["L", "theta_b", "kappa_b", "kappa_0", "k"]
            } else {
                ["L", "theta_b", "alpha_b", "alpha_t", "k"]
            };
            set.extend(keys.iter().zip(c).map(|(k, v)| (*k, v)));
            let v = values(g, &set);
            let gen = (g.coefficients)(&v);
            let (l, k) = (c[0], c[4]);
            let tail = if name == "wave" {
                Tail::Angle { l, phi: reference::wave_angle, p: [c[1], c[2], c[3], k, 0.0, 0.0] }
            } else {
                Tail::Angle { l, phi: reference::carangiform_angle, p: [c[1], c[2], c[3], k, l, 0.0] }
            };
            // the reference's rules, sized for the radians of angle along the tail
            let rate = if name == "wave" {
                c[2].abs() + c[3].abs() + k
            } else {
                (c[2].abs() + c[3].abs()) * k + c[3].abs() / l + k
            };
            let n = ((rate * l).max(10.0) * 1.3 + 24.0).ceil() as usize;
            let r = reference::coefficients(&tail, &body_of(g, &v), &Config { nt: 64, na: n, ninner: n, w1: 0.37 });
            // the reference's own rounding at this point: the same reference by larger rules
            let other = reference::coefficients(
                &tail,
                &body_of(g, &v),
                &Config { nt: 80, na: n + 12, ninner: n + 12, w1: 0.37 },
            );
            worst = worst.max(check_noisy(&format!("{name} {set:?}"), &gen, &r, &other));
        }
    }
    worst
}

/// A random point of gait `name` with its reference tail and rules (travelling
/// waves within the reference's 15 rad of wave, as above).
fn random_point(name: &str, rng: &mut ChaCha8Rng) -> (Vec<(&'static str, f64)>, Tail, Config) {
    let mut set = random_body(rng).to_vec();
    let deg = |r: &mut ChaCha8Rng, lo: f64, hi: f64| sample(r, lo, hi) * DEG;
    let plain = Config { nt: 96, na: 24, ninner: 4, w1: 0.37 };
    let (tail, cfg) = match name {
        "rigid" => {
            let (l, tb, t0) = (sample(rng, 0.02, 0.2), deg(rng, -60.0, 60.0), deg(rng, 0.0, 60.0));
            set.extend([("L", l), ("theta_b", tb), ("theta_0", t0)]);
            (Tail::Rigid { l, theta_b: tb, theta_0: t0 }, Config { nt: 64, ..plain })
        }
        "curvature" => {
            let (kb, k0) = (sample(rng, -50.0, 50.0), sample(rng, -50.0, 50.0));
            set.extend([("kappa_b", kb), ("kappa_0", k0)]);
            (Tail::Curvature { l: 0.08, kappa_b: kb, kappa_0: k0 }, Config { nt: 128, na: 40, ninner: 40, w1: 0.37 })
        }
        "harmonic" => {
            let (l, tb, t0, t2, p2) = (
                sample(rng, 0.02, 0.2),
                deg(rng, -60.0, 60.0),
                deg(rng, 0.0, 60.0),
                deg(rng, -30.0, 30.0),
                deg(rng, -180.0, 180.0),
            );
            set.extend([("L", l), ("theta_b", tb), ("theta_0", t0), ("theta_2", t2), ("phi_2", p2)]);
            (Tail::Harmonic { l, theta_b: tb, theta_0: t0, theta_2: t2, phi_2: p2 }, plain)
        }
        "composite" => {
            let (kb, k0) = (sample(rng, -50.0, 50.0), sample(rng, -50.0, 50.0));
            let (tb, t0, psi) = (deg(rng, -60.0, 60.0), deg(rng, 0.0, 60.0), deg(rng, -180.0, 180.0));
            set.extend([("L", 0.08), ("theta_b", tb), ("theta_0", t0), ("kappa_b", kb), ("kappa_0", k0), ("psi", psi)]);
            let tail = Tail::Composite { l: 0.08, theta_b: tb, theta_0: t0, kappa_b: kb, kappa_0: k0, psi };
            (tail, Config { nt: 128, na: 40, ninner: 40, w1: 0.37 })
        }
        "twolink" => {
            let (l1, l2) = (sample(rng, 0.01, 0.1), sample(rng, 0.01, 0.1));
            let link1 = [deg(rng, -60.0, 60.0), deg(rng, 0.0, 60.0), deg(rng, -180.0, 180.0)];
            let link2 = [deg(rng, -60.0, 60.0), deg(rng, 0.0, 60.0), deg(rng, -180.0, 180.0)];
            set.extend([
                ("L1", l1),
                ("L2", l2),
                ("theta1_b", link1[0]),
                ("theta1_0", link1[1]),
                ("phi_1", link1[2]),
                ("theta2_b", link2[0]),
                ("theta2_0", link2[1]),
                ("phi_2", link2[2]),
            ]);
            (Tail::TwoLink { l1, l2, link1, link2 }, plain)
        }
        _ => {
            let l = sample(rng, 0.02, 0.15);
            let k = sample(rng, 0.0, 15.0 / l);
            let (tb, a, b) = (deg(rng, -60.0, 60.0), sample(rng, -40.0, 40.0), sample(rng, -40.0, 40.0));
            let (tail, rate) = if name == "wave" {
                set.extend([("L", l), ("theta_b", tb), ("kappa_b", a), ("kappa_0", b), ("k", k)]);
                (Tail::Angle { l, phi: reference::wave_angle, p: [tb, a, b, k, 0.0, 0.0] }, a.abs() + b.abs() + k)
            } else {
                let (ab, at) = (a * DEG, b * DEG);
                set.extend([("L", l), ("theta_b", tb), ("alpha_b", ab), ("alpha_t", at), ("k", k)]);
                let rate = (ab.abs() + at.abs()) * k + at.abs() / l + k;
                (Tail::Angle { l, phi: reference::carangiform_angle, p: [tb, ab, at, k, l, 0.0] }, rate)
            };
            let n = ((rate * l).max(10.0) * 1.3 + 24.0).ceil() as usize;
            (tail, Config { nt: 64, na: n, ninner: n, w1: 0.37 })
        }
    };
    (set, tail, cfg)
}

/// The planar body's 30 averages and 9 mean added-mass coefficients against the
/// reference's steady turn with sideslip, by the tolerance rule of [`check_noisy`]
/// per group of ten (the added mass as a fourth group), the reference's own noise
/// measured by rules 25 % larger; and with `u = 0` the 12 of the paper's model.
fn check_planar(name: &str, points: usize, seed: u64) -> f64 {
    let g = gait::find(name).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut worst = 0.0f64;
    for _ in 0..points {
        let (set, tail, cfg) = random_point(name, &mut rng);
        let v = values(g, &set);
        let gen = (g.planar)(&v);
        let body = body_of(g, &v);
        let r = reference::planar(&tail, &body, &cfg);
        let larger = Config { nt: cfg.nt * 5 / 4, na: cfg.na * 5 / 4, ninner: cfg.ninner * 5 / 4, ..cfg };
        let other = reference::planar(&tail, &body, &larger);
        let label = format!("{name} {set:?}");
        let mut report = String::new();
        for (group, range) in [(0, 0..10), (1, 10..20), (2, 20..30), (3, 30..39)] {
            let scale = r[range.clone()].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for i in range {
                let (gv, rv) = (gen[i], r[i]);
                let noise = (rv - other[i]).abs();
                assert!(noise <= 1e-13 * scale, "{label}: the reference disagrees with itself by {noise:.2e} at {i}");
                let e = (gv - rv).abs() / (1e-12 * rv.abs()).max(2e-14 * scale).max(4.0 * noise);
                report.push_str(&format!("{group}/{i}: gen {gv:+.16e} ref {rv:+.16e} err {e:.2e}\n"));
                worst = worst.max(e);
            }
        }
        assert!(worst <= 1.0, "{label}: worst normalised error {worst:.2e} > 1\n{report}");
        // u = 0: the paper's 12, drag and damping added
        let c = (g.coefficients)(&v);
        let m = std::f64::consts::PI * body.rho * body.b * body.b / 4.0;
        let (drag, damping) = (-body.cd * body.rho * body.s / m, -2.0 * body.gamma / m);
        for eq in 0..2 {
            let scale = (0..6).map(|k| c[6 * eq + k].abs()).fold(0.0, f64::max);
            for k in 0..6 {
                let extra = match (eq, k) {
                    (0, 5) => drag,
                    (1, 1) => damping,
                    _ => 0.0,
                };
                let (p, want) = (gen[10 * eq + k] + extra, c[6 * eq + k]);
                assert!(
                    (p - want).abs() <= 4.0 * f64::EPSILON * scale,
                    "{label}: {eq}/{k}: {p:e} vs the 12's {want:e}"
                );
            }
        }
    }
    worst
}

const ALL_GAITS: [&str; 7] = ["rigid", "curvature", "harmonic", "composite", "twolink", "wave", "carangiform"];

#[test]
fn planar_averages_match_the_reference_with_sideslip() {
    for (i, name) in ALL_GAITS.iter().enumerate() {
        let worst = check_planar(name, if *name == "rigid" { 2 } else { 1 }, 0x5eed_0100 + i as u64);
        println!("{name}: planar averages, worst error as a fraction of the tolerance: {worst:.2e}");
    }
}

#[test]
#[ignore = "exhaustive tier (cargo test -- --include-ignored): 20 points per gait"]
fn planar_averages_match_the_reference_with_sideslip_at_twenty_points_per_gait() {
    for (i, name) in ALL_GAITS.iter().enumerate() {
        let worst = check_planar(name, 20, 0x5eed_0200 + i as u64);
        println!("{name}: planar averages, worst error as a fraction of the tolerance: {worst:.2e}");
    }
}
