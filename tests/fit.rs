//! `fishturn::fit`: recovery of known parameters from synthetic measurements
//! made with other values, the coverage of the reported standard errors, and
//! the refusals.

#[path = "support/random.rs"]
mod random;
use fishturn::fit::{Experiment, FitError, Problem};
use fishturn::gait::{self, GaitSpec};
use fishturn::turns::gait_turns;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use random::gauss;

/// Synthetic experiments of the tan2010-exp rigid tail with Cd = 0.2, γ = 4e-4:
/// bias 10°…35° at 1.5 and 2 Hz, R and T1 of the turn the fish settles into,
/// with relative noise `noise` (and the stated sigmas).
fn experiments(g: &GaitSpec, noise: f64, rng: &mut ChaCha8Rng) -> Vec<Experiment> {
    let mut truth = g.preset("tan2010-exp").unwrap();
    truth[g.index("Cd").unwrap()] = 0.2;
    truth[g.index("gamma").unwrap()] = 4e-4;
    let (ib, iff) = (g.index("theta_b").unwrap(), g.index("f").unwrap());
    let mut rows = Vec::new();
    for (k, deg) in [10.0, 15.0, 20.0, 25.0, 30.0, 35.0f64].iter().enumerate() {
        for f in [1.5, 2.0] {
            let mut v = truth.clone();
            v[ib] = deg.to_radians();
            v[iff] = f;
            let t = gait_turns(g, &v).unwrap().roots[0];
            assert!(t.settles());
            let (r, t1) = (t.radius.unwrap(), t.period.unwrap());
            rows.push(Experiment {
                line: k + 2,
                set: vec![(ib, v[ib]), (iff, f)],
                radius: Some(r * (1.0 + noise * gauss(rng))),
                period: Some(t1 * (1.0 + noise * gauss(rng))),
                sigma_radius: (noise > 0.0).then_some(noise * r.abs()),
                sigma_period: (noise > 0.0).then_some(noise * t1),
            });
        }
    }
    rows
}

fn problem(g: &'static GaitSpec, rows: Vec<Experiment>, starts: usize) -> Problem<'static> {
    // (a model for the whole test: the problem borrows it)
    let model: &'static fishturn::Model = Box::leak(Box::new(fishturn::Model::paper(g)));
    Problem {
        gait: model,
        base: g.preset("tan2010-exp").unwrap(),
        free: vec![g.index("Cd").unwrap(), g.index("gamma").unwrap()],
        rows,
        starts,
        periodic: None,
    }
}

#[test]
fn noiseless_data_give_the_parameters_to_1e_8() {
    let g = gait::find("rigid").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let p = problem(g, experiments(g, 0.0, &mut rng), 8);
    let rep = p.fit().unwrap();
    let (cd, gamma) = (rep.estimates[0].value, rep.estimates[1].value);
    assert!(((cd - 0.2) / 0.2).abs() < 1e-8, "Cd {cd}");
    assert!(((gamma - 4e-4) / 4e-4).abs() < 1e-8, "gamma {gamma}");
    assert!(rep.chi2 < 1e-14, "chi2 {}", rep.chi2);
    assert!(rep.agreeing_starts >= 2, "{} of {} starts agree", rep.agreeing_starts, rep.starts);
    assert_eq!(rep.dof, 24 - 2);
}

/// Over 200 noise seeds (2 % noise on R and T1, stated), about 68 % of the
/// estimates lie within one reported standard error of the truth: binomial
/// spread 3.3 %, bounds [0.58, 0.78]. χ²/dof averages about 1.
#[test]
fn the_standard_errors_cover_the_truth() {
    let g = gait::find("rigid").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut in_cd, mut in_gamma, mut chi) = (0, 0, 0.0);
    let n = 200;
    for _ in 0..n {
        let p = problem(g, experiments(g, 0.02, &mut rng), 2);
        let rep = p.fit().unwrap();
        let (cd, gm) = (&rep.estimates[0], &rep.estimates[1]);
        in_cd += usize::from((cd.value - 0.2).abs() <= cd.se.unwrap());
        in_gamma += usize::from((gm.value - 4e-4).abs() <= gm.se.unwrap());
        chi += rep.chi2_dof.unwrap() / n as f64;
    }
    let (a, b) = (in_cd as f64 / n as f64, in_gamma as f64 / n as f64);
    assert!((0.58..=0.78).contains(&a), "Cd coverage {a}");
    assert!((0.58..=0.78).contains(&b), "gamma coverage {b}");
    assert!((0.8..1.2).contains(&chi), "mean chi2/dof {chi}");
}

#[test]
fn without_sigmas_the_noise_comes_from_the_scatter() {
    let g = gait::find("rigid").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut rows = experiments(g, 0.02, &mut rng);
    let with = problem(g, rows.clone(), 2).fit().unwrap();
    for r in &mut rows {
        r.sigma_radius = None;
        r.sigma_period = None;
    }
    let without = problem(g, rows, 2).fit().unwrap();
    assert!(!without.sigmas_given && with.sigmas_given);
    // relative residuals of 2 % noise: chi2/dof ~ 4e-4; the standard errors agree in size
    let ratio = without.estimates[0].se.unwrap() / with.estimates[0].se.unwrap();
    assert!((0.5..2.0).contains(&ratio), "se ratio {ratio}");
    assert!(((without.estimates[0].value - with.estimates[0].value) / with.estimates[0].value).abs() < 0.05);
}

#[test]
fn fits_that_cannot_be_made_are_refused() {
    let g = gait::find("rigid").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let rows = experiments(g, 0.0, &mut rng);
    // fewer data than free parameters
    let mut one = rows[..1].to_vec();
    one[0].period = None;
    assert!(matches!(problem(g, one, 1).fit(), Err(FitError::Underdetermined { data: 1, free: 2 })));
    // a free parameter the data set
    let mut p = problem(g, rows.clone(), 1);
    p.free.push(g.index("theta_b").unwrap());
    assert!(matches!(p.fit(), Err(FitError::FreeAndSet(name)) if name == "theta_b"));
    // no forward turn without a flapping tail
    let mut still = rows.clone();
    still[3].set.push((g.index("theta_0").unwrap(), 0.0));
    assert!(
        matches!(problem(g, still, 1).fit(), Err(FitError::NoForwardTurn { line: 3, .. })),
        "{:?}",
        problem(g, rows.clone(), 1).fit().err()
    );
    // a parameter without effect: the curvature's phase when its amplitude is zero
    let c = gait::find("composite").unwrap();
    let mut base = c.preset("tan2010-exp").unwrap();
    base[c.index("kappa_0").unwrap()] = 0.0;
    let t = gait_turns(c, &base).unwrap().roots[0];
    let p = Problem {
        gait: &fishturn::Model::paper(c),
        base,
        free: vec![c.index("psi").unwrap()],
        rows: vec![Experiment {
            line: 2,
            set: vec![],
            radius: t.radius,
            period: t.period,
            sigma_radius: None,
            sigma_period: None,
        }],
        starts: 1,
        periodic: None,
    };
    assert!(matches!(p.fit(), Err(FitError::NoEffect(name)) if name == "psi"), "{:?}", p.fit());
}

/// The planar body's parameters are free like any other: the cross-flow drag and
/// the lift slope of the tan2010-exp body recovered from noiseless R and T1 of
/// the planar turns made with C_lat = 3, C_L = 0.6 (started from the preset's 1.2
/// and 1.15).
#[test]
fn the_planar_bodys_drag_and_lift_are_recovered_from_its_turns() {
    let g = gait::find("rigid").unwrap();
    let model: &'static fishturn::Model = Box::leak(Box::new(fishturn::Model::planar(g)));
    let base = model.point("tan2010-exp", None).unwrap();
    let mut truth = base.clone();
    let (ic, il) = (model.index("C_lat").unwrap(), model.index("C_L").unwrap());
    truth[ic] = 3.0;
    truth[il] = 0.6;
    let (ib, iff) = (g.index("theta_b").unwrap(), g.index("f").unwrap());
    let mut rows = Vec::new();
    for (k, deg) in [10.0, 20.0, 30.0f64].iter().enumerate() {
        for f in [1.5, 2.0] {
            let mut v = truth.clone();
            v[ib] = deg.to_radians();
            v[iff] = f;
            let t = *model.turns(&v).unwrap().roots.iter().find(|t| t.settles()).unwrap();
            rows.push(Experiment {
                line: k + 2,
                set: vec![(ib, v[ib]), (iff, f)],
                radius: t.radius,
                period: t.period,
                sigma_radius: None,
                sigma_period: None,
            });
        }
    }
    let p = Problem { gait: model, base, free: vec![ic, il], rows, starts: 8, periodic: None };
    let r = p.fit().unwrap();
    let got: Vec<f64> = r.estimates.iter().map(|e| e.value).collect();
    assert!((got[0] - 3.0).abs() < 1e-6 * 3.0 && (got[1] - 0.6).abs() < 1e-6 * 0.6, "{got:?}");
}
