//! `fishturn::design`: every design found gives the target (round trip through
//! the solver), none is missed against a ten-times finer scan, mirror gaits
//! give mirrored designs, and the shapes of targets and free parameters.

use fishturn::design::{design, Design, DesignError, Free, Target};
use fishturn::gait::{self, GaitSpec};
use fishturn::turns::gait_turns;

fn rigid() -> (&'static GaitSpec, Vec<f64>) {
    let g = gait::find("rigid").unwrap();
    (g, g.preset("tan2010-exp").unwrap())
}

fn free(g: &GaitSpec, name: &str) -> Free {
    let i = g.index(name).unwrap();
    Free { index: i, lo: g.parameters[i].min, hi: g.parameters[i].max }
}

/// Some forward root at the design's values has every target to 1e-9 relative.
fn round_trips(g: &GaitSpec, base: &[f64], free: &[Free], targets: &[Target], d: &Design) {
    let mut v = base.to_vec();
    for (f, x) in free.iter().zip(&d.values) {
        v[f.index] = *x;
    }
    let rep = gait_turns(g, &v).unwrap();
    let ok = rep
        .roots
        .iter()
        .filter(|t| t.physical)
        .any(|t| targets.iter().all(|tg| tg.of(t).is_some_and(|q| ((q - tg.value()) / tg.value()).abs() <= 1e-9)));
    assert!(ok, "{targets:?} at {:?}: roots {:?}", d.values, rep.roots);
}

#[test]
fn one_free_parameter_round_trips_and_misses_nothing() {
    let (g, base) = rigid();
    let fb = [free(g, "theta_b")];
    for target in
        [Target::R(-0.3), Target::R(0.3), Target::AbsR(0.3), Target::AbsR(0.0205), Target::T1(20.0), Target::T1(0.05)]
    {
        let coarse = design(&fishturn::Model::paper(g), &base, &fb, &[target], 801).unwrap();
        let fine = design(&fishturn::Model::paper(g), &base, &fb, &[target], 8001).unwrap();
        assert!(!coarse.designs.is_empty(), "{target:?}: nothing found");
        assert_eq!(
            coarse.designs.len(),
            fine.designs.len(),
            "{target:?}: coarse {:?} fine {:?}",
            coarse.designs,
            fine.designs
        );
        for (a, b) in coarse.designs.iter().zip(&fine.designs) {
            assert!((a.values[0] - b.values[0]).abs() < 1e-9, "{target:?}: {} vs {}", a.values[0], b.values[0]);
        }
        for d in &coarse.designs {
            assert!(d.turn.physical);
            round_trips(g, &base, &fb, &[target], d);
        }
    }
    // |R| = 0.3: the two sides, mirror images in the bias
    let both = design(&fishturn::Model::paper(g), &base, &fb, &[Target::AbsR(0.3)], 801).unwrap().designs;
    assert_eq!(both.len(), 2, "{both:?}");
    assert!((both[0].values[0] + both[1].values[0]).abs() < 1e-9, "{both:?}");
    // the spinning forward branch reaches |R| = 0.0205 on both sides, outside the model
    let spin = design(&fishturn::Model::paper(g), &base, &fb, &[Target::AbsR(0.0205)], 801).unwrap().designs;
    assert!(spin.iter().all(|d| d.turn.valid == Some(false)), "{spin:?}");
}

#[test]
fn an_unreachable_target_gives_no_design_and_the_reachable_range() {
    let (g, base) = rigid();
    let rep = design(&fishturn::Model::paper(g), &base, &[free(g, "theta_b")], &[Target::AbsR(1e-3)], 801).unwrap();
    assert!(rep.designs.is_empty());
    let (lo, hi) = rep.reachable.unwrap();
    assert!(lo > 1e-3 && hi > lo, "{lo} {hi}");
}

#[test]
fn two_free_parameters_give_curves_and_points() {
    let (g, base) = rigid();
    let fs = [
        Free { index: g.index("theta_b").unwrap(), lo: 5f64.to_radians(), hi: 40f64.to_radians() },
        Free { index: g.index("f").unwrap(), lo: 1.0, hi: 3.0 },
    ];
    let curves = design(&fishturn::Model::paper(g), &base, &fs, &[Target::R(-0.3)], 200).unwrap().curves;
    assert!(!curves.is_empty());
    for c in &curves {
        for d in c {
            round_trips(g, &base, &fs, &[Target::R(-0.3)], d);
        }
    }
    let targets = [Target::R(-0.3), Target::T1(30.0)];
    let points = design(&fishturn::Model::paper(g), &base, &fs, &targets, 200).unwrap().designs;
    assert!(!points.is_empty());
    for d in &points {
        round_trips(g, &base, &fs, &targets, d);
    }
}

#[test]
fn targets_and_free_parameters_must_match() {
    let (g, base) = rigid();
    let fb = free(g, "theta_b");
    let ff = free(g, "f");
    let shape = |f: &[Free], t: &[Target]| {
        matches!(design(&fishturn::Model::paper(g), &base, f, t, 100), Err(DesignError::Shape(_)))
    };
    assert!(shape(&[fb], &[Target::R(0.3), Target::T1(20.0)]));
    assert!(shape(&[fb, ff], &[Target::R(0.3), Target::AbsR(0.3)]));
    assert!(shape(&[fb, fb], &[Target::R(0.3)]));
    let bad = |t: Target| {
        matches!(design(&fishturn::Model::paper(g), &base, &[fb], &[t], 100), Err(DesignError::BadTarget(_)))
    };
    assert!(bad(Target::R(0.0)) && bad(Target::T1(-1.0)) && bad(Target::AbsR(-0.3)) && bad(Target::R(f64::NAN)));
}
