//! The gait fin's coefficients against the sizes of its coefficient rules (the
//! time rule's phases, Gauss nodes per panel) at its presets; the fin's own
//! discretisation is fixed at its default. For docs/fin.md.
//!
//! `cargo run --release --example fin_gait_rules`
use fishturn::fin_gait::{coefficients_with, SPEC};
use fishturn::quadrature::{gauss_legendre, periodic};

fn main() {
    for (preset, settings) in [("tan2010-exp", vec![]), ("tan2010-exp", vec!["shaft=0.02", "L=0.04", "f=1"])] {
        let mut v = SPEC.preset(preset).expect("a preset of the gait");
        for s in &settings {
            SPEC.set(&mut v, s).expect("a setting of the gait");
        }
        let reference = coefficients_with(&v, &periodic(384).as_rule(), &gauss_legendre(64).as_rule());
        let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (nt, na) in [(48, 16), (96, 32), (192, 32), (96, 48)] {
            let c = coefficients_with(&v, &periodic(nt).as_rule(), &gauss_legendre(na).as_rule());
            let worst = c.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
            println!(
                "{preset} {settings:?}: {nt} phases, {na} nodes per panel: {worst:.1e} of the coefficients' scale"
            );
        }
    }
}
