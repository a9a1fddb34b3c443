//! How sure a prediction is: the covariance of a calibration ([`crate::fit`])
//! carried through to every steady turn by the delta method. Method and checks in
//! `docs/campaigns.md`.
//!
//! # Method
//!
//! A steady turn `x = (ω1, v)` (the paper's body) or `x = (ω1, v, u)` (the planar
//! body) solves the balances `F(x; θ) = 0`. By the implicit-function theorem its
//! derivatives with respect to the parameters are
//!
//! ```text
//! ∂x/∂θ = −(∂F/∂x)⁻¹ ∂F/∂θ
//! ```
//!
//! with `∂F/∂x` the balances' exact Jacobian at the root (they are quadrics) and
//! `∂F/∂θ` the derivative of the balances *at the fixed root* with respect to each
//! fitted parameter: a fourth-order central difference of the generated
//! coefficients (smooth in every parameter; the root is not solved again). The
//! derivatives of R, T1, β and the speed follow by the chain rule, and each
//! quantity `q` gets the standard error `√(∇q·Σ·∇q)` with `Σ` the fit's
//! covariance and the 95 % band `q ± 1.96·se` (the normal approximation).
//!
//! The checks (tests/uncertainty.rs): the derivatives against finite differences
//! of the roots themselves, and the standard errors against Monte Carlo sampling
//! of the covariance.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::model::Model;
use crate::turns::Turn;
use fishturn_solver::planar::Quadric;

/// The normal quantile of a two-sided 95 % band.
pub const Z95: f64 = 1.959_963_984_540_054;

/// A calibration as `fit --json` (or Python's `fishturn.fit`) writes it: which
/// model and preset it was fitted on, the estimates and their covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// Where it was read from (for messages).
    pub source: String,
    /// Gait name.
    pub gait: String,
    /// Body model (`paper`, `planar`).
    pub body: String,
    /// Gait preset the fit started from.
    pub preset: String,
    /// The planar body's preset (`None`: the paper's body).
    pub body_preset: Option<String>,
    /// The fitted parameters' names.
    pub names: Vec<String>,
    /// Their estimates (SI).
    pub estimates: Vec<f64>,
    /// Their covariance (SI).
    pub covariance: Vec<Vec<f64>>,
}

/// A calibration that cannot be used: the message names the file and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct UncertaintyError {
    /// Where the calibration was read from.
    pub file: String,
    /// What is wrong.
    pub message: String,
}

impl Calibration {
    /// From the JSON of `fit --json` (the report under `fit`, the model at the top)
    /// or of Python's `fishturn.fit` (everything at the top).
    pub fn from_json(text: &str, source: &str) -> Result<Calibration, UncertaintyError> {
        let bad = |message: String| UncertaintyError { file: source.into(), message };
        let v: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| bad(format!("not a fit's JSON ({e}); expected `fit --json` output")))?;
        Calibration::from_value(&v, source)
    }

    /// From a parsed JSON value (see [`Calibration::from_json`]).
    pub fn from_value(v: &serde_json::Value, source: &str) -> Result<Calibration, UncertaintyError> {
        let bad = |message: String| UncertaintyError { file: source.into(), message };
        let report = v.get("fit").unwrap_or(v);
        let text = |key: &str| -> Result<String, UncertaintyError> {
            v.get(key).and_then(|x| x.as_str()).map(String::from).ok_or_else(|| {
                bad(format!(
                    "no `{key}` recorded: expected the output of `fit --json` (or fishturn.fit) of this version"
                ))
            })
        };
        let (gait, body, preset) = (text("gait")?, text("body")?, text("preset")?);
        let body_preset = v.get("body_preset").and_then(|x| x.as_str()).map(String::from);
        let estimates = report
            .get("estimates")
            .and_then(|e| e.as_array())
            .ok_or_else(|| bad("no `estimates`: expected the output of `fit --json`".into()))?;
        let mut names = Vec::new();
        let mut values = Vec::new();
        for (k, e) in estimates.iter().enumerate() {
            let name =
                e.get("name").and_then(|x| x.as_str()).ok_or_else(|| bad(format!("estimates[{k}]: no `name`")))?;
            let value = e
                .get("value")
                .and_then(|x| x.as_f64())
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("estimate `{name}`: no finite `value`")))?;
            names.push(name.to_string());
            values.push(value);
        }
        if names.is_empty() {
            return Err(bad("no estimates".into()));
        }
        let n = names.len();
        let rows = report.get("covariance").and_then(|c| c.as_array());
        let mut covariance = vec![vec![f64::NAN; n]; n];
        for (a, name) in names.iter().enumerate() {
            let row = rows.and_then(|r| r.get(a)).and_then(|r| r.as_array());
            for (b, cell) in covariance[a].iter_mut().enumerate() {
                let x = row.and_then(|r| r.get(b)).and_then(|x| x.as_f64());
                match x {
                    Some(x) if x.is_finite() => *cell = x,
                    _ => {
                        return Err(bad(format!(
                            "parameter `{name}` has no covariance entry (covariance[{a}][{b}] is {}); a fit without \
                             degrees of freedom and without stated sigmas has no covariance",
                            row.and_then(|r| r.get(b)).map_or("missing".to_string(), |x| x.to_string())
                        )))
                    }
                }
            }
        }
        for a in 0..n {
            if covariance[a][a] < 0.0 {
                return Err(bad(format!("parameter `{}`: negative variance {}", names[a], covariance[a][a])));
            }
            for b in 0..a {
                let (x, y) = (covariance[a][b], covariance[b][a]);
                if (x - y).abs() > 1e-9 * (covariance[a][a] * covariance[b][b]).sqrt().max(f64::MIN_POSITIVE) {
                    return Err(bad(format!("the covariance of `{}` and `{}` is not symmetric", names[a], names[b])));
                }
            }
        }
        let eig = DMatrix::from_fn(n, n, |a, b| covariance[a][b]).symmetric_eigen();
        let top = eig.eigenvalues.iter().cloned().fold(0.0f64, f64::max);
        if eig.eigenvalues.iter().any(|&e| e < -1e-9 * top) {
            return Err(bad("the covariance is not positive semi-definite".into()));
        }
        Ok(Calibration { source: source.into(), gait, body, preset, body_preset, names, estimates: values, covariance })
    }

    /// Bind to the model a command works with: the same gait, body, preset (and
    /// body preset), and every fitted parameter one of the model's, its estimate
    /// within the declared range.
    pub fn bind(&self, model: &Model, preset: &str, body_preset: Option<&str>) -> Result<Bound, UncertaintyError> {
        let bad = |message: String| UncertaintyError { file: self.source.clone(), message };
        if self.gait != model.gait.name {
            return Err(bad(format!("a fit of gait `{}`, not of `{}` (--gait)", self.gait, model.gait.name)));
        }
        if self.body != model.body.as_str() {
            return Err(bad(format!(
                "a fit with the {} body, not the {} body (--body)",
                self.body,
                model.body.as_str()
            )));
        }
        if self.preset != preset {
            return Err(bad(format!("a fit from preset `{}`, not `{preset}` (--preset)", self.preset)));
        }
        if model.is_planar() {
            let mine = body_preset.unwrap_or(preset);
            let theirs = self.body_preset.as_deref().unwrap_or(&self.preset);
            if mine != theirs {
                return Err(bad(format!("a fit with body preset `{theirs}`, not `{mine}` (--body-preset)")));
            }
        }
        let mut indices = Vec::new();
        for (name, &x) in self.names.iter().zip(&self.estimates) {
            let i = model.index(name).ok_or_else(|| {
                bad(format!(
                    "fitted parameter `{name}` is not a parameter of this model ({})",
                    model.parameters.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                ))
            })?;
            if indices.contains(&i) {
                return Err(bad(format!("parameter `{name}` is listed twice")));
            }
            model.check(i, x).map_err(|e| bad(format!("estimate of {e}")))?;
            indices.push(i);
        }
        let n = indices.len();
        Ok(Bound {
            names: self.names.clone(),
            indices,
            estimates: self.estimates.clone(),
            covariance: DMatrix::from_fn(n, n, |a, b| self.covariance[a][b]),
        })
    }
}

/// A calibration bound to a model: parameter indices, estimates, covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// Names of the fitted parameters.
    pub names: Vec<String>,
    /// Their indices in the model's parameter vector.
    pub indices: Vec<usize>,
    /// Their estimates.
    pub estimates: Vec<f64>,
    /// Their covariance.
    pub covariance: DMatrix<f64>,
}

impl Bound {
    /// Put the estimates into a parameter vector.
    pub fn apply(&self, values: &mut [f64]) {
        for (&i, &x) in self.indices.iter().zip(&self.estimates) {
            values[i] = x;
        }
    }

    /// Whether parameter `i` is one of the fitted ones.
    pub fn fits(&self, i: usize) -> bool {
        self.indices.contains(&i)
    }

    /// The standard error `√(g·Σ·g)` of a quantity with gradient `g`.
    pub fn se(&self, g: &[f64]) -> f64 {
        let g = DVector::from_column_slice(g);
        (g.dot(&(&self.covariance * &g))).max(0.0).sqrt()
    }

    /// The covariance `g1·Σ·g2` of two quantities.
    pub fn cov(&self, g1: &[f64], g2: &[f64]) -> f64 {
        DVector::from_column_slice(g1).dot(&(&self.covariance * DVector::from_column_slice(g2)))
    }
}

/// A quantity's standard error and 95 % band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Band {
    /// Standard error.
    pub se: f64,
    /// Lower end of the 95 % band, `value − 1.96·se`.
    pub lo: f64,
    /// Upper end, `value + 1.96·se`.
    pub hi: f64,
}

impl Band {
    fn of(value: f64, se: f64) -> Band {
        Band { se, lo: value - Z95 * se, hi: value + Z95 * se }
    }
}

/// The derivatives of a steady turn's quantities with respect to the fitted
/// parameters (in the calibration's order).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Derivatives {
    /// ∂ω1/∂θ.
    pub omega1: Vec<f64>,
    /// ∂v/∂θ.
    pub v: Vec<f64>,
    /// ∂R/∂θ (`None`: straight).
    #[serde(rename = "R")]
    pub radius: Option<Vec<f64>>,
    /// ∂T1/∂θ (`None`: straight).
    #[serde(rename = "T1")]
    pub period: Option<Vec<f64>>,
    /// ∂u/∂θ (planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<Vec<f64>>,
    /// ∂β/∂θ (planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<Vec<f64>>,
    /// ∂speed/∂θ (planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<Vec<f64>>,
}

/// A steady turn's uncertainty: each quantity's standard error and 95 % band, and
/// the derivatives they come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurnUncertainty {
    /// Turn rate.
    pub omega1: Band,
    /// Surge speed.
    pub v: Band,
    /// Signed radius.
    #[serde(rename = "R")]
    pub radius: Option<Band>,
    /// Period.
    #[serde(rename = "T1")]
    pub period: Option<Band>,
    /// Sway (planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<Band>,
    /// Drift angle (planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<Band>,
    /// Speed of O′ (planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<Band>,
    /// The derivatives.
    pub derivatives: Derivatives,
}

/// The balances of one model at one parameter vector: the paper's coefficients or
/// the planar body's averages, whose quadrics in `(ω1, v, u)` depend on the orthant.
enum Balances {
    Paper(crate::coefficients::Coefficients),
    Planar(Box<crate::planar::Balance>),
}

impl Balances {
    fn new(model: &Model, values: &[f64]) -> Balances {
        let g = model.gait_values(values);
        match model.body_of(values) {
            None => Balances::Paper(crate::coefficients::coefficients(model.gait, g)),
            Some(body) => Balances::Planar(Box::new(crate::planar::Balance::new(model.gait, g, body))),
        }
    }

    /// The quadrics on the orthant of `signs` (the paper's: two, without `u`).
    fn system(&self, signs: [f64; 3]) -> Vec<Quadric> {
        match self {
            Balances::Paper(c) => {
                let q = |a: [f64; 6]| Quadric([a[0], a[1], a[2], a[3], a[4], a[5], 0.0, 0.0, 0.0, 0.0]);
                vec![q(c.a), q(c.big_a)]
            }
            Balances::Planar(b) => b.system(signs).to_vec(),
        }
    }
}

/// The derivatives of the steady turns at one gait point with respect to the
/// fitted parameters: the balances at the point and at the four perturbed values
/// of each parameter, computed once for all the point's turns.
pub struct PointDerivatives<'a> {
    bound: &'a Bound,
    nominal: Balances,
    /// For each fitted parameter: its step and the balances at −2h, −h, +h, +2h.
    steps: Vec<(f64, [Balances; 4])>,
}

impl<'a> PointDerivatives<'a> {
    /// At `values` (the estimates already applied, see [`Bound::apply`]).
    pub fn new(model: &Model, values: &[f64], bound: &'a Bound) -> PointDerivatives<'a> {
        let steps = bound
            .indices
            .iter()
            .map(|&i| {
                let p = &model.parameters[i];
                // h ≈ ε^(1/5) relative: the fourth-order difference's truncation and
                // rounding errors balance there
                // (a parameter at zero: a step on the scale of its range, at most 1e-3)
                let scale = if values[i] != 0.0 { values[i].abs() } else { 1e-3 * (p.max - p.min).abs().min(1.0) };
                let h = 1e-3 * scale.max(1e-12);
                let at = |k: f64| {
                    let mut v = values.to_vec();
                    v[i] += k * h;
                    Balances::new(model, &v)
                };
                (h, [at(-2.0), at(-1.0), at(1.0), at(2.0)])
            })
            .collect();
        PointDerivatives { bound, nominal: Balances::new(model, values), steps }
    }

    /// The derivatives of `turn` (one of the point's steady turns); `None` when the
    /// balances' Jacobian is singular there (a fold: a double root).
    pub fn derivatives(&self, turn: &Turn) -> Option<Derivatives> {
        let planar = turn.planar.map(|p| p.u);
        let x = [turn.omega1, turn.v, planar.unwrap_or(0.0)];
        let signs = x.map(|c| if c < 0.0 { -1.0 } else { 1.0 });
        let nominal = self.nominal.system(signs);
        let n = nominal.len();
        let jac = DMatrix::from_fn(n, n, |r, c| nominal[r].grad(x)[c]);
        let lu = jac.lu();
        let mut dx: Vec<[f64; 3]> = Vec::with_capacity(self.steps.len());
        for (h, at) in &self.steps {
            let f: Vec<Vec<f64>> = at.iter().map(|b| b.system(signs).iter().map(|q| q.eval(x)).collect()).collect();
            // (f(−2h) − 8 f(−h) + 8 f(h) − f(2h)) / 12h
            let df = DVector::from_fn(n, |r, _| (f[0][r] - 8.0 * f[1][r] + 8.0 * f[2][r] - f[3][r]) / (12.0 * h));
            let d = lu.solve(&(-df))?;
            if d.iter().any(|c| !c.is_finite()) {
                return None;
            }
            dx.push([d[0], d[1], if n == 3 { d[2] } else { 0.0 }]);
        }
        let [w, v, u] = x;
        let col = |k: usize| dx.iter().map(|d| d[k]).collect::<Vec<f64>>();
        let (dw, dv, du) = (col(0), col(1), col(2));
        let map = |f: &dyn Fn(usize) -> f64| (0..dx.len()).map(f).collect::<Vec<f64>>();
        let straight = turn.radius.is_none();
        let period = (!straight).then(|| map(&|k| -std::f64::consts::TAU * w.signum() * dw[k] / (w * w)));
        let (radius, extra) = match planar {
            None => ((!straight).then(|| map(&|k| (dv[k] * w - v * dw[k]) / (w * w))), None),
            Some(_) => {
                let speed = v.hypot(u);
                let ds = map(&|k| (u * du[k] + v * dv[k]) / speed);
                let sign = if v * w < 0.0 { -1.0 } else { 1.0 };
                let radius =
                    (!straight).then(|| map(&|k| sign * (ds[k] / w.abs() - speed * w.signum() * dw[k] / (w * w))));
                let beta = map(&|k| (v * du[k] - u * dv[k]) / (speed * speed));
                (radius, Some((du.clone(), beta, ds)))
            }
        };
        let (u_d, beta_d, speed_d) = match extra {
            Some((a, b, c)) => (Some(a), Some(b), Some(c)),
            None => (None, None, None),
        };
        Some(Derivatives { omega1: dw, v: dv, radius, period, u: u_d, beta: beta_d, speed: speed_d })
    }

    /// The uncertainty of `turn`: standard errors and 95 % bands from the
    /// calibration's covariance (`None` where [`PointDerivatives::derivatives`] is).
    pub fn uncertainty(&self, turn: &Turn) -> Option<TurnUncertainty> {
        let d = self.derivatives(turn)?;
        let b = |value: f64, g: &[f64]| Band::of(value, self.bound.se(g));
        let p = turn.planar;
        Some(TurnUncertainty {
            omega1: b(turn.omega1, &d.omega1),
            v: b(turn.v, &d.v),
            radius: turn.radius.zip(d.radius.as_ref()).map(|(r, g)| b(r, g)),
            period: turn.period.zip(d.period.as_ref()).map(|(t, g)| b(t, g)),
            u: p.zip(d.u.as_ref()).map(|(p, g)| b(p.u, g)),
            beta: p.zip(d.beta.as_ref()).map(|(p, g)| b(p.beta, g)),
            speed: p.zip(d.speed.as_ref()).map(|(p, g)| b(p.speed, g)),
            derivatives: d,
        })
    }
}

/// The uncertainty of every turn of `report` at `values` (estimates applied).
pub fn report_uncertainty(
    model: &Model,
    values: &[f64],
    bound: &Bound,
    report: &crate::turns::Report,
) -> Vec<Option<TurnUncertainty>> {
    let d = PointDerivatives::new(model, values, bound);
    report.roots.iter().map(|t| d.uncertainty(t)).collect()
}

/// The standard normal distribution function `Φ(x)`.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// The probability that normal quantities with means `mean`, standard errors from
/// gradients `grads` and the calibration's covariance lie within `[lo, hi]` each
/// (one or two quantities; the pair's correlation from the gradients).
pub fn probability_within(bound: &Bound, mean: &[f64], grads: &[&[f64]], lo: &[f64], hi: &[f64]) -> f64 {
    let se: Vec<f64> = grads.iter().map(|g| bound.se(g)).collect();
    let interval = |k: usize| -> (f64, f64) {
        if se[k] == 0.0 {
            let inside = mean[k] >= lo[k] && mean[k] <= hi[k];
            return if inside { (f64::NEG_INFINITY, f64::INFINITY) } else { (0.0, 0.0) };
        }
        ((lo[k] - mean[k]) / se[k], (hi[k] - mean[k]) / se[k])
    };
    let one = |(a, b): (f64, f64)| if a >= b { 0.0 } else { normal_cdf(b) - normal_cdf(a) };
    match mean.len() {
        1 => one(interval(0)),
        _ => {
            let (i1, i2) = (interval(0), interval(1));
            if se[0] == 0.0 || se[1] == 0.0 {
                return one(i1) * one(i2);
            }
            let rho = (bound.cov(grads[0], grads[1]) / (se[0] * se[1])).clamp(-1.0, 1.0);
            let s = (1.0 - rho * rho).max(0.0).sqrt();
            let (a, b) = (i1.0.max(-9.0), i1.1.min(9.0));
            if a >= b {
                return 0.0;
            }
            // ∫_a^b φ(x) P(i2 | x) dx, composite Simpson (the integrand is smooth
            // unless |ρ| → 1, where the conditional interval is a step: many panels)
            let cond = |x: f64| {
                if s < 1e-12 {
                    let y = rho * x;
                    f64::from(u8::from(y >= i2.0 && y <= i2.1))
                } else {
                    one(((i2.0 - rho * x) / s, (i2.1 - rho * x) / s))
                }
            };
            let f = |x: f64| (-0.5 * x * x).exp() / (std::f64::consts::TAU).sqrt() * cond(x);
            let n = 4000;
            let h = (b - a) / n as f64;
            let mut sum = f(a) + f(b);
            for k in 1..n {
                sum += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
            }
            (sum * h / 3.0).clamp(0.0, 1.0)
        }
    }
}

/// The JSON of a report with its uncertainty: each root gets an `uncertainty`
/// (its bands and derivatives, `null` at a fold), and the report a `calibration`
/// (the file, the parameters, their estimates and standard errors).
pub fn annotate(
    report: &crate::turns::Report,
    bands: &[Option<TurnUncertainty>],
    bound: &Bound,
    source: &str,
    events: &[Event],
) -> serde_json::Value {
    let mut v = serde_json::to_value(report).unwrap_or(serde_json::Value::Null);
    if let Some(roots) = v.get_mut("roots").and_then(|r| r.as_array_mut()) {
        for ((r, b), t) in roots.iter_mut().zip(bands).zip(&report.roots) {
            if let Some(obj) = r.as_object_mut() {
                let mut u = serde_json::to_value(b).unwrap_or(serde_json::Value::Null);
                if let (Some(b), Some(uo)) = (b, u.as_object_mut()) {
                    if !events.is_empty() {
                        let p: serde_json::Map<String, serde_json::Value> = events
                            .iter()
                            .map(|e| (e.text.clone(), serde_json::json!(e.probability(t, b, bound))))
                            .collect();
                        uo.insert("probability".into(), p.into());
                    }
                }
                obj.insert("uncertainty".into(), u);
            }
        }
    }
    if let Some(obj) = v.as_object_mut() {
        obj.insert("calibration".into(), calibration_json(bound, source));
    }
    v
}

/// The calibration as the outputs describe it: file, parameters, estimates, standard errors.
pub fn calibration_json(bound: &Bound, source: &str) -> serde_json::Value {
    let se: Vec<f64> = (0..bound.names.len()).map(|k| bound.covariance[(k, k)].max(0.0).sqrt()).collect();
    serde_json::json!({
        "file": source,
        "parameters": bound.names,
        "estimates": bound.estimates,
        "se": se,
        "method": "delta",
    })
}

/// The uncertainty of a report's roots as lines below its table.
pub fn table(
    report: &crate::turns::Report,
    bands: &[Option<TurnUncertainty>],
    bound: &Bound,
    source: &str,
    events: &[Event],
) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let fitted: Vec<String> = (0..bound.names.len())
        .map(|k| format!("{} = {:.6e} ± {:.2e}", bound.names[k], bound.estimates[k], bound.covariance[(k, k)].sqrt()))
        .collect();
    let _ =
        writeln!(s, "uncertainty from {source} ({}): standard errors and 95 % bands (delta method)", fitted.join(", "));
    let band = |name: &str, value: Option<f64>, b: Option<&Band>, scale: f64, unit: &str| match (value, b) {
        (Some(x), Some(b)) if name == "R" => format!(
            "{name} = {:+.6e} ± {:.2e} {unit} [{:+.6e}, {:+.6e}]",
            x * scale,
            b.se * scale,
            b.lo * scale,
            b.hi * scale
        ),
        (Some(x), Some(b)) => format!(
            "{name} = {:.6e} ± {:.2e} {unit} [{:.6e}, {:.6e}]",
            x * scale,
            b.se * scale,
            b.lo * scale,
            b.hi * scale
        ),
        _ => format!("{name} = -"),
    };
    for (k, (t, b)) in report.roots.iter().zip(bands).enumerate() {
        let what = format!("{}, {}", if t.physical { "forward" } else { "backward" }, t.stability.as_str());
        match b {
            None => {
                let _ = writeln!(s, "  root {k} ({what}): no band (the balances' Jacobian is singular there: a fold)");
            }
            Some(b) => {
                let _ = write!(
                    s,
                    "  root {k} ({what}): {}  {}",
                    band("R", t.radius, b.radius.as_ref(), 1.0, "m"),
                    band("T1", t.period, b.period.as_ref(), 1.0, "s")
                );
                if let Some(p) = t.planar {
                    let deg = 180.0 / std::f64::consts::PI;
                    let _ = write!(s, "  {}", band("beta", Some(p.beta), b.beta.as_ref(), deg, "deg"));
                }
                s.push('\n');
                for e in events {
                    if let Some(p) = e.probability(t, b, bound) {
                        let _ = writeln!(s, "      P({}) = {p:.4}", e.text);
                    }
                }
            }
        }
    }
    s
}

/// The uncertainty of a sweep's rows: the derivatives of the point a row is at,
/// computed once per point (a point's rows come together).
pub struct RowBands<'a> {
    model: &'a Model,
    base: Vec<f64>,
    varies: &'a [crate::sweep::Vary],
    bound: &'a Bound,
    last: Option<((u64, Option<u64>), PointDerivatives<'a>)>,
}

impl<'a> RowBands<'a> {
    /// For a sweep of `model` about `base` (estimates applied) over `varies`.
    pub fn new(model: &'a Model, base: &[f64], varies: &'a [crate::sweep::Vary], bound: &'a Bound) -> RowBands<'a> {
        RowBands { model, base: base.to_vec(), varies, bound, last: None }
    }

    /// The uncertainty of `row`'s turn.
    pub fn of(&mut self, row: &crate::sweep::Row) -> Option<TurnUncertainty> {
        let key = (row.x.to_bits(), row.y.map(f64::to_bits));
        if self.last.as_ref().is_none_or(|(k, _)| *k != key) {
            let mut v = self.base.clone();
            v[self.varies[0].index] = row.x;
            if let (Some(y), Some(second)) = (row.y, self.varies.get(1)) {
                v[second.index] = y;
            }
            self.last = Some((key, PointDerivatives::new(self.model, &v, self.bound)));
        }
        self.last.as_ref().and_then(|(_, d)| d.uncertainty(&row.turn))
    }
}

/// The CSV columns a sweep with uncertainty appends (`planar`: also β's).
pub fn csv_header(planar: bool) -> &'static str {
    if planar {
        ",se_R,R_lo,R_hi,se_T1,T1_lo,T1_hi,se_u,se_beta,beta_lo,beta_hi"
    } else {
        ",se_R,R_lo,R_hi,se_T1,T1_lo,T1_hi"
    }
}

/// The fields of [`csv_header`] for one row (empty where there is no band).
pub fn csv_fields(u: Option<&TurnUncertainty>, planar: bool) -> String {
    let mut s = String::new();
    let mut put = |x: Option<f64>| {
        s.push(',');
        if let Some(x) = x {
            s.push_str(&format!("{x}"));
        }
    };
    let band = |b: Option<Band>| [b.map(|b| b.se), b.map(|b| b.lo), b.map(|b| b.hi)];
    let r = u.and_then(|u| u.radius);
    let t = u.and_then(|u| u.period);
    for x in band(r).into_iter().chain(band(t)) {
        put(x);
    }
    if planar {
        put(u.and_then(|u| u.u).map(|b| b.se));
        for x in band(u.and_then(|u| u.beta)) {
            put(x);
        }
    }
    s
}

/// How likely a design is to meet its targets: the probability, under the
/// calibration's covariance, that the true turn at the design's gait lies within
/// `tolerance` (absolute, in the target's unit, one per target) of each target, and
/// the turn's bands. `None` where the turn has no derivatives (a fold).
pub fn design_probability(
    model: &Model,
    base: &[f64],
    free: &[crate::design::Free],
    design: &crate::design::Design,
    targets: &[crate::design::Target],
    tolerance: &[f64],
    bound: &Bound,
) -> Option<(f64, TurnUncertainty)> {
    let mut v = base.to_vec();
    for (f, &x) in free.iter().zip(&design.values) {
        v[f.index] = x;
    }
    let u = PointDerivatives::new(model, &v, bound).uncertainty(&design.turn)?;
    let mut mean = Vec::new();
    let mut grads: Vec<Vec<f64>> = Vec::new();
    for t in targets {
        let (q, g) = quantity(&design.turn, &u.derivatives, t.name())?;
        mean.push(q);
        grads.push(g);
    }
    let lo: Vec<f64> = targets.iter().zip(tolerance).map(|(t, e)| t.value() - e).collect();
    let hi: Vec<f64> = targets.iter().zip(tolerance).map(|(t, e)| t.value() + e).collect();
    let g: Vec<&[f64]> = grads.iter().map(Vec::as_slice).collect();
    Some((probability_within(bound, &mean, &g, &lo, &hi), u))
}

/// The absolute tolerance of each target from a text: `5%` (of the target's
/// value) or an absolute value in the target's unit; one for every target, or one
/// per target comma-separated.
pub fn tolerances(text: &str, targets: &[crate::design::Target]) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 1 && parts.len() != targets.len() {
        return Err(format!("expected one tolerance or one per target ({} targets)", targets.len()));
    }
    targets
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let p = parts[k.min(parts.len() - 1)];
            let bad = || format!("`{p}` is not a positive number or percentage (e.g. 5% or 0.02)");
            let x = match p.strip_suffix('%') {
                Some(pc) => pc.trim().parse::<f64>().map_err(|_| bad())? / 100.0 * t.value().abs(),
                None => p.parse::<f64>().map_err(|_| bad())?,
            };
            if !(x.is_finite() && x > 0.0) {
                return Err(bad());
            }
            Ok(x)
        })
        .collect()
}

/// An event about a steady turn whose probability is asked for: a quantity
/// (`R`, `|R|`, `T1`) within `[lo, hi]` (either end may be infinite), written
/// `|R|<0.3`, `T1>20`, `R=-0.35:-0.25`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// The event as written.
    pub text: String,
    /// The quantity.
    pub quantity: String,
    /// Lower end (SI; −∞ for none).
    pub lo: f64,
    /// Upper end (SI; +∞ for none).
    pub hi: f64,
}

impl Event {
    /// Parse `QTY<X`, `QTY>X` or `QTY=LO:HI` with QTY one of `R`, `|R|`, `T1`.
    pub fn parse(text: &str) -> Result<Event, String> {
        let t = text.trim();
        let bad = |why: &str| format!("`{t}`: {why} (expected e.g. |R|<0.3, T1>20 or R=-0.35:-0.25)");
        let (q, lo, hi) = if let Some((q, x)) = t.split_once('<') {
            (q, f64::NEG_INFINITY, x.trim().parse::<f64>().map_err(|_| bad("not a number after <"))?)
        } else if let Some((q, x)) = t.split_once('>') {
            (q, x.trim().parse::<f64>().map_err(|_| bad("not a number after >"))?, f64::INFINITY)
        } else if let Some((q, r)) = t.split_once('=') {
            let (a, b) = r.split_once(':').ok_or_else(|| bad("a range is LO:HI"))?;
            let a = a.trim().parse::<f64>().map_err(|_| bad("LO is not a number"))?;
            let b = b.trim().parse::<f64>().map_err(|_| bad("HI is not a number"))?;
            (q, a, b)
        } else {
            return Err(bad("no <, > or ="));
        };
        let q = q.trim();
        if !["R", "|R|", "T1"].contains(&q) {
            return Err(bad(&format!("unknown quantity `{q}` (R, |R| or T1)")));
        }
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return Err(bad("an empty range"));
        }
        Ok(Event { text: t.to_string(), quantity: q.to_string(), lo, hi })
    }

    /// The probability of the event for `turn`, under `bound`'s covariance
    /// (`None`: the turn has no such quantity, straight, or no derivatives).
    pub fn probability(&self, turn: &Turn, u: &TurnUncertainty, bound: &Bound) -> Option<f64> {
        let (q, g) = quantity(turn, &u.derivatives, &self.quantity)?;
        Some(probability_within(bound, &[q], &[&g], &[self.lo], &[self.hi]))
    }
}

/// A turn's `R`, `|R|` or `T1` (by name, as a target or event writes it) with
/// its gradient with respect to the fitted parameters.
fn quantity(turn: &Turn, d: &Derivatives, name: &str) -> Option<(f64, Vec<f64>)> {
    match name {
        "R" => Some((turn.radius?, d.radius.clone()?)),
        "|R|" => {
            let r = turn.radius?;
            Some((r.abs(), d.radius.as_ref()?.iter().map(|x| x * r.signum()).collect()))
        }
        "T1" => Some((turn.period?, d.period.clone()?)),
        _ => None,
    }
}

/// What `design --uncertainty` adds to a design report: each design's
/// probability of meeting the targets (with its turn's bands), and the
/// probability at every point of every curve.
pub struct DesignChances {
    /// Per design (`None`: no derivatives there, a fold).
    pub designs: Vec<Option<(f64, TurnUncertainty)>>,
    /// Per curve, per point.
    pub curves: Vec<Vec<Option<f64>>>,
}

impl DesignChances {
    /// For every design and curve point of `report`.
    pub fn of(
        model: &Model,
        base: &[f64],
        free: &[crate::design::Free],
        report: &crate::design::DesignReport,
        targets: &[crate::design::Target],
        tolerance: &[f64],
        bound: &Bound,
    ) -> DesignChances {
        let one = |d| design_probability(model, base, free, d, targets, tolerance, bound);
        DesignChances {
            designs: report.designs.iter().map(one).collect(),
            curves: report.curves.iter().map(|c| c.iter().map(|d| one(d).map(|(p, _)| p)).collect()).collect(),
        }
    }

    /// The JSON the outputs carry under `uncertainty`.
    pub fn json(&self, bound: &Bound, source: &str, tolerance: &[f64]) -> serde_json::Value {
        let designs: Vec<serde_json::Value> = self
            .designs
            .iter()
            .map(|c| match c {
                Some((p, u)) => serde_json::json!({ "probability": p, "turn": u }),
                None => serde_json::Value::Null,
            })
            .collect();
        serde_json::json!({
            "calibration": calibration_json(bound, source),
            "tolerance": tolerance,
            "designs": designs,
            "curves": self.curves,
        })
    }
}
