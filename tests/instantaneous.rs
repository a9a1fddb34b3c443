//! The instantaneous force and moment that the generator emits next to the
//! averaged balance (for the time-domain model, `fishturn simulate`): averaged
//! over a beat at constant (w1, v) they must be the steady balance coefficients.
//! The averaged coefficients drop exact time derivatives and fold the time rule
//! where the symmetry allows; the instantaneous ones keep everything, so this is a
//! check of both against each other, gait by gait.

mod support;

use fishturn::gait::{self, GaitSpec, INSTANT_TERMS};
use fishturn::quadrature::{
    composite_gauss_legendre, gauss_legendre, nested_size, periodic, OwnedGaussRule, OwnedPeriodicRule,
};
use support::random::Stream;
use support::reference::{self, Body, Config, Tail};

/// A tail rule larger than the one `coefficients` picks at `v`.
fn big_tail_rule(g: &GaitSpec, v: &[f64]) -> OwnedGaussRule {
    if g.nested {
        let (m, panels) = nested_size((g.bandwidths.unwrap())(v)[1]);
        composite_gauss_legendre((m + 8).min(40), 2 * panels)
    } else {
        let (_, na) = g.rule_sizes(v);
        gauss_legendre(2 * na.max(4) + 8)
    }
}

#[test]
fn the_instantaneous_force_and_moment_average_to_the_steady_balance_for_every_gait() {
    let mut rng = Stream(0x1257);
    let mut checked = 0;
    for g in gait::gaits() {
        // the gait fin's tabulated angle has no reference kinematics here: its generated
        // functions are checked through the same tables against rigid's and composite's
        // generated paths (tests/fin/gait.rs), its shape in docs/fin.md's checks
        if g.name == "fin" {
            continue;
        }
        let mut points = vec![g.preset("tan2010-sim").unwrap(), g.preset("tan2010-exp").unwrap()];
        for _ in 0..6 {
            // random points of the box, the tail kept below 0.3 m (curled tails far from
            // the centre of mass only add rounding here)
            points.push(
                g.parameters
                    .iter()
                    .map(|p| {
                        let hi = if p.name == "L" || p.name.starts_with('L') { p.max.min(0.3) } else { p.max };
                        p.min + rng.next() * (hi - p.min)
                    })
                    .collect(),
            );
        }
        let mut worst = 0.0f64;
        for v in points {
            let (nt, _) = g.rule_sizes(&v);
            let time = periodic(4 * nt + 16);
            let tail = big_tail_rule(g, &v);
            let steady = (g.coefficients_with)(&v, &time.as_rule(), &tail.as_rule());
            let inst = (g.instantaneous_with)(&v, &time.as_rule(), &tail.as_rule());
            let m = std::f64::consts::PI * v[3] * v[0] * v[0] / 4.0;
            for eq in 0..2 {
                let s = &steady[eq * 6..eq * 6 + 6];
                let scale = s.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                for k in 0..6 {
                    // the steady equations carry the body's drag (a5) and damping (A1)
                    let constant = match (eq, k) {
                        (0, 5) => -v[2] * v[3] * v[4] / m,
                        (1, 1) => -2.0 * v[5] / m,
                        _ => 0.0,
                    };
                    let e = (inst[eq * INSTANT_TERMS + k] + constant - s[k]).abs() / scale;
                    worst = worst.max(e);
                    assert!(
                        e <= 1e-13,
                        "{} at {v:?}: {}{k}: averaged instantaneous {} vs steady {} ({e:.1e} of the scale)",
                        g.name,
                        if eq == 0 { "a" } else { "A" },
                        inst[eq * INSTANT_TERMS + k] + constant,
                        s[k]
                    );
                }
            }
            checked += 1;
        }
        println!("{}: worst {worst:.1e} of the equation scale", g.name);
    }
    assert_eq!(checked, 8 * (gait::gaits().len() - 1));
}

/// The reference's independent kinematics of each gait at the parameter vector `v`.
fn reference_tail(g: &GaitSpec, v: &[f64]) -> Tail {
    let p = |k: &str| v[g.index(k).unwrap()];
    match g.name {
        "rigid" => Tail::Rigid { l: p("L"), theta_b: p("theta_b"), theta_0: p("theta_0") },
        "curvature" => Tail::Curvature { l: p("L"), kappa_b: p("kappa_b"), kappa_0: p("kappa_0") },
        "harmonic" => Tail::Harmonic {
            l: p("L"),
            theta_b: p("theta_b"),
            theta_0: p("theta_0"),
            theta_2: p("theta_2"),
            phi_2: p("phi_2"),
        },
        "composite" => Tail::Composite {
            l: p("L"),
            theta_b: p("theta_b"),
            theta_0: p("theta_0"),
            kappa_b: p("kappa_b"),
            kappa_0: p("kappa_0"),
            psi: p("psi"),
        },
        "twolink" => Tail::TwoLink {
            l1: p("L1"),
            l2: p("L2"),
            link1: [p("theta1_b"), p("theta1_0"), p("phi_1")],
            link2: [p("theta2_b"), p("theta2_0"), p("phi_2")],
        },
        "wave" => Tail::Angle {
            l: p("L"),
            phi: reference::wave_angle,
            p: [p("theta_b"), p("kappa_b"), p("kappa_0"), p("k"), 0.0, 0.0],
        },
        "carangiform" => Tail::Angle {
            l: p("L"),
            phi: reference::carangiform_angle,
            p: [p("theta_b"), p("alpha_b"), p("alpha_t"), p("k"), p("L"), 0.0],
        },
        other => panic!("no reference kinematics for gait `{other}`"),
    }
}

/// A time rule of one node of weight 1 at phase `s`: the instantaneous values.
fn at_phase(s: f64) -> OwnedPeriodicRule {
    OwnedPeriodicRule { phase: vec![s], sin: vec![s.sin()], cos: vec![s.cos()], weight: vec![1.0] }
}

/// The instantaneous force and moment at constant (w1, v), phase by phase,
/// against the inertial-frame reference on the circle of eq. 5 (which knows
/// nothing of exact derivatives or averages): the coefficients of 1, w1, w1², v,
/// w1 v, v² at eight phases of the presets of every gait, to 1e-13 of the
/// equation's scale at that phase.
#[test]
fn the_instantaneous_force_and_moment_match_the_inertial_frame_reference_at_every_phase() {
    for g in gait::gaits() {
        // the gait fin's tabulated angle has no reference kinematics here: its generated
        // functions are checked through the same tables against rigid's and composite's
        // generated paths (tests/fin/gait.rs), its shape in docs/fin.md's checks
        if g.name == "fin" {
            continue;
        }
        for preset in ["tan2010-sim", "tan2010-exp"] {
            let v = g.preset(preset).unwrap();
            let p = |k: &str| v[g.index(k).unwrap()];
            let body =
                Body { b: p("b"), c: p("c"), cd: p("Cd"), rho: p("rho"), s: p("S"), gamma: p("gamma"), f: p("f") };
            let tail = reference_tail(g, &v);
            let cfg = Config { nt: 1, na: 48, ninner: 48, w1: 0.37 };
            let rule = big_tail_rule(g, &v);
            let mut worst = 0.0f64;
            for j in 0..8 {
                let t = (j as f64 + 0.3) / 8.0 / body.f;
                let s = std::f64::consts::TAU * body.f * t;
                let got = (g.instantaneous_with)(&v, &at_phase(s).as_rule(), &rule.as_rule());
                let want = reference::instantaneous(&tail, &body, &cfg, t);
                for eq in 0..2 {
                    let scale = (0..6).map(|k| want[eq * 6 + k].abs()).fold(0.0f64, f64::max);
                    for k in 0..6 {
                        let e = (got[eq * INSTANT_TERMS + k] - want[eq * 6 + k]).abs() / scale;
                        worst = worst.max(e);
                        assert!(
                            e <= 1e-13,
                            "{} {preset} s={s:.3}: {}{k}: generated {} vs reference {} ({e:.1e} of the scale)",
                            g.name,
                            if eq == 0 { "c" } else { "C" },
                            got[eq * INSTANT_TERMS + k],
                            want[eq * 6 + k]
                        );
                    }
                }
            }
            println!("{} {preset}: worst {worst:.1e} of the scale", g.name);
        }
    }
}

/// The added mass and the sideslip: with the body accelerating, slipping sideways
/// and turning ever faster, the instantaneous force, moment and lateral force (all
/// 39 coefficients: of the accelerations, of the lateral velocity `u` and its
/// products) against the reference's free body, whose inertial trajectory has
/// those velocities and accelerations (eqs. 1–2 straight, no coefficients): random
/// states and phases of the presets of every gait, to 1e-12 of the largest term;
/// the states without sideslip (`u = u̇ = 0`) among them.
#[test]
fn the_added_mass_and_sideslip_terms_match_a_free_body_in_the_inertial_frame() {
    let mut rng = Stream(0xadd);
    for g in gait::gaits() {
        // the gait fin's tabulated angle has no reference kinematics here: its generated
        // functions are checked through the same tables against rigid's and composite's
        // generated paths (tests/fin/gait.rs), its shape in docs/fin.md's checks
        if g.name == "fin" {
            continue;
        }
        let v = g.preset("tan2010-sim").unwrap();
        let p = |k: &str| v[g.index(k).unwrap()];
        let body = Body { b: p("b"), c: p("c"), cd: p("Cd"), rho: p("rho"), s: p("S"), gamma: p("gamma"), f: p("f") };
        let tail = reference_tail(g, &v);
        let cfg = Config { nt: 1, na: 48, ninner: 48, w1: 0.37 };
        let rule = big_tail_rule(g, &v);
        for case in 0..16 {
            let t = rng.next() / body.f;
            let s = std::f64::consts::TAU * body.f * t;
            let mut state = [
                rng.next() * 0.2 - 0.1,
                rng.next() * 0.4 - 0.1,
                rng.next() * 4.0 - 2.0,
                rng.next() * 2.0 - 1.0,
                rng.next() * 2.0 - 1.0,
                rng.next() * 20.0 - 10.0,
            ];
            if case % 4 == 0 {
                // no sideslip: the simulator's plain model
                state[0] = 0.0;
                state[3] = 0.0;
            }
            let c = (g.instantaneous_with)(&v, &at_phase(s).as_rule(), &rule.as_rule());
            let [u, sp, w1, udot, vdot, w1dot] = state;
            let monomials = [1.0, w1, w1 * w1, sp, w1 * sp, sp * sp, vdot, w1dot, u, w1 * u, sp * u, u * u, udot];
            let want = reference::free_body_slipping(&tail, &body, &cfg, t, state);
            if case % 4 == 0 {
                let plain = reference::free_body(&tail, &body, &cfg, t, [sp, w1, vdot, w1dot]);
                assert_eq!(plain, [want[0], want[1]]);
            }
            for eq in 0..3 {
                let terms: Vec<f64> = (0..INSTANT_TERMS).map(|k| c[eq * INSTANT_TERMS + k] * monomials[k]).collect();
                let got: f64 = terms.iter().sum();
                let scale = terms.iter().fold(want[eq].abs(), |a, x| a.max(x.abs()));
                assert!(
                    (got - want[eq]).abs() <= 1e-12 * scale,
                    "{} s={s:.3} state {state:?}: {} generated {got} vs free body {} (scale {scale:.2e})",
                    g.name,
                    ["force", "moment", "lateral force"][eq],
                    want[eq]
                );
            }
        }
    }
}
