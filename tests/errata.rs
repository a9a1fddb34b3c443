//! Evidence for the errata of the paper's printed rigid-tail coefficients
//! (Tan et al., section III): each printed formula, transcribed here and only
//! here, is averaged numerically and compared with the independent
//! inertial-frame reference. The printed formulas are never used by fishturn.

mod support;

use support::reference::{self, Body, Config, Tail};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The paper's printed a0..a5, A0..A5 for θ(t) = θb + θ0 sin(ω0 t), averaged with
/// the periodic rule (exact to rounding for these smooth periodic integrands).
fn printed(l: f64, c: f64, cd_rho_s_over_m: f64, two_gamma_over_m: f64, f: f64, tb: f64, t0: f64) -> [f64; 12] {
    let n = 256;
    let w0 = 2.0 * std::f64::consts::PI * f;
    let mut out = [0.0; 12];
    for j in 0..n {
        let s = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
        let th = tb + t0 * s.sin();
        let thd = t0 * w0 * s.cos();
        let thdd = -t0 * w0 * w0 * s.sin();
        let (sn, cs) = th.sin_cos();
        let s2 = (2.0 * th).sin();
        let terms = [
            -(l * l * sn * thd),
            2.0 * c * l * thd * sn * sn,
            c * c * cs * (1.0 + sn * sn) + c * l * (1.0 - (2.0 * th).cos()),
            2.0 * c * sn.powi(3) - 2.0 * l * thd * s2,
            -(l * s2),
            -(sn * sn * cs),
            -(c * l * l * thdd * cs + 2.0 / 3.0 * l.powi(3) * thdd),
            3.0 * c * l * l * thd * sn + 2.0 * c * c * l * thd * s2,
            2.0 * c * c * l * s2 + 2.0 * c * l * l * sn + c.powi(3) * s2 * cs - c.powi(3) * sn * cs * cs,
            -(3.0 * l * l * thd * cs + 4.0 * c * l * thd * cs * cs),
            -(c * l + 2.0 * l * l * cs + 3.0 * c * l * (2.0 * th).cos() + 2.0 * c * c * cs.powi(3)),
            -((l + c * cs) * s2 - c * sn.powi(3)),
        ];
        for k in 0..12 {
            out[k] += terms[k] / n as f64;
        }
    }
    out[5] -= cd_rho_s_over_m;
    out[7] -= two_gamma_over_m;
    out
}

#[test]
fn printed_rigid_coefficients_a0_a3_a4_and_a5_moment_are_wrong_the_rest_agree() {
    let body = Body { b: 0.015, c: 0.07, cd: 0.01, rho: 1000.0, s: 0.01, gamma: 2.5e-4, f: 1.0 };
    let m = std::f64::consts::PI * body.rho * body.b * body.b / 4.0;
    let (l, tb, t0) = (0.08, 20.0 * DEG, 10.0 * DEG);
    let truth = reference::coefficients(&Tail::Rigid { l, theta_b: tb, theta_0: t0 }, &body, &Config::default());
    let print = printed(l, body.c, body.cd * body.rho * body.s / m, 2.0 * body.gamma / m, body.f, tb, t0);
    let names = ["a0", "a1", "a2", "a3", "a4", "a5", "A0", "A1", "A2", "A3", "A4", "A5"];
    let wrong = ["a0", "a3", "a4", "A5"];
    for k in 0..12 {
        let eq = k / 6;
        let scale = (0..6).map(|j| truth[eq * 6 + j].abs()).fold(0.0, f64::max);
        let diff = (print[k] - truth[k]).abs() / scale;
        println!("{}: printed {:+.6e}  derived {:+.6e}  |diff|/scale {:.1e}", names[k], print[k], truth[k], diff);
        if wrong.contains(&names[k]) {
            assert!(diff > 1e-3, "{} as printed should disagree with the derivation", names[k]);
        } else {
            assert!(
                diff < 1e-12,
                "{} as printed should agree with the derivation (up to exact time derivatives)",
                names[k]
            );
        }
    }
}
