//! `fishturn::uncertainty`: the delta method's derivatives of the steady turns
//! against finite differences of re-solved roots (a second method: the balances
//! solved again at perturbed parameters), its standard errors against Monte Carlo
//! sampling of a calibration's covariance, and the design probability against
//! the fraction of samples within the tolerance.

#[path = "support/random.rs"]
mod random;

use fishturn::design::{Design, Free, Target};
use fishturn::gait;
use fishturn::turns::Turn;
use fishturn::uncertainty::{self, Bound, Calibration, PointDerivatives};
use fishturn::Model;
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A bound on every parameter `names` of `model` at `values`, with a diagonal covariance.
fn bound(model: &Model, values: &[f64], names: &[&str]) -> Bound {
    let indices: Vec<usize> = names.iter().map(|n| model.index(n).unwrap()).collect();
    let n = indices.len();
    Bound {
        names: names.iter().map(|s| s.to_string()).collect(),
        estimates: indices.iter().map(|&i| values[i]).collect(),
        indices,
        covariance: DMatrix::identity(n, n),
    }
}

/// The root of `model` at `values` nearest to `t` (scaled by its size).
fn nearest(model: &Model, values: &[f64], t: &Turn) -> Turn {
    let rep = model.turns(values).unwrap();
    let d = |a: &Turn| {
        let du = a.planar.zip(t.planar).map_or(0.0, |(a, b)| (a.u - b.u) / (t.v.abs() + 1e-300));
        ((a.omega1 - t.omega1) / t.omega1.abs()).powi(2) + ((a.v - t.v) / t.v.abs()).powi(2) + du * du
    };
    *rep.roots.iter().min_by(|a, b| d(a).total_cmp(&d(b))).unwrap()
}

/// Central differences (h = 1e-6 relative) of the re-solved root against the
/// implicit-function derivatives, for every parameter in `names` and every
/// forward root with a radius.
fn check_against_resolved(model: &Model, values: &[f64], names: &[&str]) -> usize {
    let b = bound(model, values, names);
    let rep = model.turns(values).unwrap();
    let pd = PointDerivatives::new(model, values, &b);
    let mut checked = 0;
    for t in rep.roots.iter().filter(|t| t.physical && t.radius.is_some() && t.crossing > 1e-3) {
        let d = pd.derivatives(t).expect("derivatives at a transversal root");
        for (k, &i) in b.indices.iter().enumerate() {
            let p = &model.parameters[i];
            // (a parameter at zero: a step on the scale of its range)
            let size_of = if values[i] != 0.0 { values[i].abs() } else { (p.max - p.min).min(1.0) };
            let h = 1e-6 * size_of;
            let at = |s: f64| {
                let mut v = values.to_vec();
                v[i] += s * h;
                nearest(model, &v, t)
            };
            // central differences, or second-order forward ones at the range's lower end
            let forward = values[i] - h < p.min;
            let (a, c) = if forward { (at(1.0), at(2.0)) } else { (at(1.0), at(-1.0)) };
            let fd = |f: &dyn Fn(&Turn) -> f64| {
                if forward {
                    (-3.0 * f(t) + 4.0 * f(&a) - f(&c)) / (2.0 * h)
                } else {
                    (f(&a) - f(&c)) / (2.0 * h)
                }
            };
            let mut pairs = vec![
                ("omega1", fd(&|x| x.omega1), d.omega1[k], t.omega1),
                ("v", fd(&|x| x.v), d.v[k], t.v),
                ("R", fd(&|x| x.radius.unwrap()), d.radius.as_ref().unwrap()[k], t.radius.unwrap()),
                ("T1", fd(&|x| x.period.unwrap()), d.period.as_ref().unwrap()[k], t.period.unwrap()),
            ];
            if let Some(pl) = t.planar {
                pairs.push(("u", fd(&|x| x.planar.unwrap().u), d.u.as_ref().unwrap()[k], pl.u));
                pairs.push(("beta", fd(&|x| x.planar.unwrap().beta), d.beta.as_ref().unwrap()[k], 1.0));
            }
            for (q, numeric, exact, size) in pairs {
                // relative to the quantity's change over a 1 % change of the parameter,
                // floored by the quantity's own size (a derivative that is nearly zero)
                let scale = exact.abs().max(1e-6 * size.abs() / size_of);
                let err = (numeric - exact).abs() / scale;
                assert!(
                    err < 2e-5,
                    "{} {:?}: ∂{q}/∂{} = {exact:e} (implicit function) vs {numeric:e} (re-solved), rel. {err:.1e}",
                    model.gait.name,
                    model.body,
                    p.name
                );
            }
            checked += 1;
        }
    }
    checked
}

#[test]
fn derivatives_agree_with_differences_of_resolved_roots_for_every_parameter() {
    let mut checked = 0;
    for (gait, preset, set) in [
        ("rigid", "tan2010-exp", vec![("theta_b", 25f64.to_radians())]),
        ("rigid", "tan2010-sim", vec![("theta_b", 10f64.to_radians())]),
        ("curvature", "tan2010-exp", vec![]),
        ("wave", "tan2010-sim", vec![]),
    ] {
        let g = gait::find(gait).unwrap();
        let model = Model::paper(g);
        let mut values = model.point(preset, None).unwrap();
        for (k, x) in set {
            values[model.index(k).unwrap()] = x;
        }
        // every parameter of the gait
        let names: Vec<&str> = g.parameters.iter().map(|p| p.name).collect();
        checked += check_against_resolved(&model, &values, &names);
    }
    // the planar body: the gait's and the body's parameters
    let g = gait::find("rigid").unwrap();
    let model = Model::planar(g);
    let mut values = model.point("tan2010-exp", None).unwrap();
    values[model.index("theta_b").unwrap()] = 20f64.to_radians();
    let names: Vec<&str> = model.parameters.iter().map(|p| p.name).collect();
    checked += check_against_resolved(&model, &values, &names);
    eprintln!("{checked} (root, parameter) pairs checked");
    assert!(checked >= 40, "only {checked} derivatives checked");
}

/// A standard normal vector of size `n`.
fn normals(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| random::gauss(rng)).collect()
}

/// Monte Carlo: `n` parameter vectors drawn from `b`'s covariance about `values`
/// (the fitted parameters only), each solved again; the root nearest to `t` of each.
fn draws(model: &Model, values: &[f64], b: &Bound, t: &Turn, n: usize, seed: u64) -> Vec<Turn> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let chol = b.covariance.clone().cholesky().unwrap().l();
    (0..n)
        .map(|_| {
            let dx = &chol * nalgebra::DVector::from_vec(normals(&mut rng, b.indices.len()));
            let mut w = values.to_vec();
            for (k, &i) in b.indices.iter().enumerate() {
                w[i] += dx[k];
            }
            nearest(model, &w, t)
        })
        .collect()
}

/// A covariance in the shape a fit of Cd and γ on noisy turns gives (2 % and
/// 1.5 % relative standard errors, correlation 0.45).
fn calibration(values: &[f64], model: &Model) -> Bound {
    let (cd, gamma) = (values[model.index("Cd").unwrap()], values[model.index("gamma").unwrap()]);
    let (s1, s2, rho) = (0.02 * cd, 0.015 * gamma, 0.45);
    let json = serde_json::json!({
        "gait": model.gait.name, "body": model.body.as_str(), "preset": "tan2010-exp",
        "body_preset": if model.is_planar() { Some("tan2010-exp") } else { None },
        "fit": {
            "estimates": [{"name": "Cd", "value": cd}, {"name": "gamma", "value": gamma}],
            "covariance": [[s1 * s1, rho * s1 * s2], [rho * s1 * s2, s2 * s2]],
        }
    });
    Calibration::from_value(&json, "test.json").unwrap().bind(model, "tan2010-exp", None).unwrap()
}

#[test]
fn delta_method_standard_errors_agree_with_monte_carlo_at_three_gait_points() {
    const N: usize = 10_000;
    let g = gait::find("rigid").unwrap();
    for (body, deg) in [("paper", 10.0f64), ("paper", 30.0), ("planar", 20.0)] {
        let model = Model::new(g, fishturn::BodyModel::parse(body).unwrap());
        let mut values = model.point("tan2010-exp", None).unwrap();
        values[model.index("theta_b").unwrap()] = deg.to_radians();
        let b = calibration(&values, &model);
        let rep = model.turns(&values).unwrap();
        let t = rep.roots[0];
        assert!(t.settles());
        let u = PointDerivatives::new(&model, &values, &b).uncertainty(&t).unwrap();
        let samples: Vec<[f64; 3]> = draws(&model, &values, &b, &t, N, 23 + deg as u64)
            .iter()
            .map(|s| [s.radius.unwrap(), s.period.unwrap(), s.planar.map_or(0.0, |p| p.beta)])
            .collect();
        let mut quantities = vec![("R", 0, u.radius.unwrap().se), ("T1", 1, u.period.unwrap().se)];
        if let Some(beta) = u.beta {
            quantities.push(("beta", 2, beta.se));
        }
        for (name, k, se) in quantities {
            let mean = samples.iter().map(|s| s[k]).sum::<f64>() / N as f64;
            let sd = (samples.iter().map(|s| (s[k] - mean).powi(2)).sum::<f64>() / (N - 1) as f64).sqrt();
            // the sample standard deviation's own standard error is sd/√(2(N−1))
            let mc_error = sd / (2.0 * (N - 1) as f64).sqrt();
            assert!(
                (sd - se).abs() < 3.0 * mc_error,
                "{body} θb = {deg}°: se({name}) = {se:e} (delta) vs {sd:e} ± {mc_error:.1e} (Monte Carlo)"
            );
            // and the band's coverage: 95 % of the samples inside ±1.96 se (binomial error 0.22 %)
            let value = match k {
                0 => t.radius.unwrap(),
                1 => t.period.unwrap(),
                _ => t.planar.unwrap().beta,
            };
            let inside = samples.iter().filter(|s| (s[k] - value).abs() <= uncertainty::Z95 * se).count();
            let frac = inside as f64 / N as f64;
            assert!(
                (frac - 0.95).abs() < 0.01,
                "{body} θb = {deg}°: {name}'s 95 % band holds {frac:.4} of the samples"
            );
        }
    }
}

#[test]
fn design_probability_agrees_with_the_fraction_of_samples_within_the_tolerance() {
    const N: usize = 10_000;
    let g = gait::find("rigid").unwrap();
    let model = Model::paper(g);
    let base = model.point("tan2010-exp", None).unwrap();
    let b = calibration(&base, &model);
    let (ib, iff) = (model.index("theta_b").unwrap(), model.index("f").unwrap());
    for (targets, tol) in
        [(vec![Target::R(-0.3)], vec![0.002]), (vec![Target::AbsR(0.3), Target::T1(38.0)], vec![0.002, 0.2])]
    {
        let mut free = vec![Free { index: ib, lo: 5f64.to_radians(), hi: 40f64.to_radians() }];
        if targets.len() == 2 {
            free.push(Free { index: iff, lo: 1.0, hi: 3.0 });
        }
        let rep = fishturn::design::design(&model, &base, &free, &targets, 101).unwrap();
        let d: &Design = &rep.designs[0];
        let mut v = base.clone();
        for (f, x) in free.iter().zip(&d.values) {
            v[f.index] = *x;
        }
        let t = d.turn;
        let (p, _) = uncertainty::design_probability(&model, &base, &free, d, &targets, &tol, &b).unwrap();
        let hits = draws(&model, &v, &b, &t, N, 7 + targets.len() as u64)
            .iter()
            .filter(|s| targets.iter().zip(&tol).all(|(q, e)| (q.of(s).unwrap() - q.value()).abs() <= *e))
            .count();
        let frac = hits as f64 / N as f64;
        let err = (p * (1.0 - p) / N as f64).sqrt();
        assert!(p > 0.05 && p < 0.95, "a probability away from 0 and 1 tests something: {p}");
        assert!((frac - p).abs() < 4.0 * err + 2e-3, "P = {p:.4} (delta) vs {frac:.4} (Monte Carlo), ±{err:.4}");
    }
}

#[test]
fn event_probabilities_agree_with_the_fraction_of_samples() {
    const N: usize = 10_000;
    let g = gait::find("rigid").unwrap();
    let model = Model::paper(g);
    let mut v = model.point("tan2010-exp", None).unwrap();
    v[model.index("theta_b").unwrap()] = 30f64.to_radians();
    let b = calibration(&v, &model);
    let t = model.turns(&v).unwrap().roots[0];
    let u = PointDerivatives::new(&model, &v, &b).uncertainty(&t).unwrap();
    // events near the turn's own values: probabilities away from 0 and 1
    let (r, t1) = (t.radius.unwrap(), t.period.unwrap());
    let events: Vec<uncertainty::Event> =
        [format!("|R|<{}", r.abs() * 1.003), format!("T1>{}", t1 * 0.995), format!("R={}:{}", r * 1.004, r * 0.999)]
            .iter()
            .map(|e| uncertainty::Event::parse(e).unwrap())
            .collect();
    let p: Vec<f64> = events.iter().map(|e| e.probability(&t, &u, &b).unwrap()).collect();
    let mut hits = [0usize; 3];
    for s in draws(&model, &v, &b, &t, N, 11) {
        let (sr, st) = (s.radius.unwrap(), s.period.unwrap());
        for (k, e) in events.iter().enumerate() {
            let q = match e.quantity.as_str() {
                "R" => sr,
                "|R|" => sr.abs(),
                _ => st,
            };
            hits[k] += usize::from(q >= e.lo && q <= e.hi);
        }
    }
    for k in 0..3 {
        let frac = hits[k] as f64 / N as f64;
        let err = (p[k] * (1.0 - p[k]) / N as f64).sqrt();
        assert!(p[k] > 0.05 && p[k] < 0.95, "{}: {}", events[k].text, p[k]);
        assert!((frac - p[k]).abs() < 4.0 * err + 2e-3, "{}: P = {:.4} vs {frac:.4}", events[k].text, p[k]);
    }
    for bad in ["R<", "X<1", "T1=3:2", "R", "|R|=1"] {
        assert!(uncertainty::Event::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn bad_calibrations_are_refused_naming_the_parameter_or_the_mismatch() {
    let g = gait::find("rigid").unwrap();
    let model = Model::paper(g);
    let ok = serde_json::json!({
        "gait": "rigid", "body": "paper", "preset": "tan2010-exp",
        "fit": {"estimates": [{"name": "Cd", "value": 0.2}], "covariance": [[1e-6]]}
    });
    let cal = Calibration::from_value(&ok, "f.json").unwrap();
    assert!(cal.bind(&model, "tan2010-exp", None).is_ok());
    let e = cal.bind(&model, "tan2010-sim", None).unwrap_err().to_string();
    assert!(e.contains("f.json") && e.contains("tan2010-exp") && e.contains("--preset"), "{e}");
    let e = cal.bind(&Model::paper(gait::find("curvature").unwrap()), "tan2010-exp", None).unwrap_err().to_string();
    assert!(e.contains("gait `rigid`") && e.contains("--gait"), "{e}");
    let e = cal.bind(&Model::planar(g), "tan2010-exp", None).unwrap_err().to_string();
    assert!(e.contains("--body"), "{e}");
    // a covariance without the entry (a fit without degrees of freedom: null)
    let mut no_cov = ok.clone();
    no_cov["fit"]["covariance"] = serde_json::json!([[null]]);
    let e = Calibration::from_value(&no_cov, "f.json").unwrap_err().to_string();
    assert!(e.contains("`Cd` has no covariance entry"), "{e}");
    let mut short = ok.clone();
    short["fit"]["estimates"] = serde_json::json!([{"name": "Cd", "value": 0.2}, {"name": "gamma", "value": 4e-4}]);
    let e = Calibration::from_value(&short, "f.json").unwrap_err().to_string();
    assert!(e.contains("`Cd` has no covariance entry") || e.contains("`gamma` has no covariance entry"), "{e}");
    let mut unknown = ok.clone();
    unknown["fit"]["estimates"][0]["name"] = "C_lat".into();
    let e =
        Calibration::from_value(&unknown, "f.json").unwrap().bind(&model, "tan2010-exp", None).unwrap_err().to_string();
    assert!(e.contains("`C_lat` is not a parameter"), "{e}");
    let mut out_of_range = ok.clone();
    out_of_range["fit"]["estimates"][0]["value"] = (-1.0).into();
    let e = Calibration::from_value(&out_of_range, "f.json")
        .unwrap()
        .bind(&model, "tan2010-exp", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("Cd") && e.contains("range"), "{e}");
    let mut negative = ok;
    negative["fit"]["covariance"] = serde_json::json!([[-1e-6]]);
    assert!(Calibration::from_value(&negative, "f.json").unwrap_err().to_string().contains("negative variance"));
    let e = Calibration::from_json("{", "f.json").unwrap_err().to_string();
    assert!(e.contains("f.json") && e.contains("fit --json"), "{e}");
}
