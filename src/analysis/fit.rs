//! Calibration on measured turns: weighted nonlinear least squares of any gait
//! parameters on measured radii and periods (Levenberg–Marquardt, the
//! `levenberg-marquardt` crate), from several starts inside the parameters'
//! declared ranges. Method and a worked example in `docs/calibration.md`.
//!
//! Each experiment (one data row) sets some gait parameters and gives a measured
//! `R` and/or `T1`; the model's prediction is the forward-swimming steady turn
//! nearest to the measurement (a gait can have several). Residuals are
//! `(model − measured)/σ`: with the data's `sigma_R`, `sigma_T1`, the standard
//! errors are those of the stated noise; without them every value weighs with
//! its own size (relative residuals) and the covariance is scaled by χ²/dof
//! (the noise estimated from the scatter).

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use serde::Serialize;

use crate::model::Model;
use crate::turns::Turn;

/// One experiment: the parameters it sets and what was measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Line of the data file (for messages; 0 when built in code).
    pub line: usize,
    /// `(parameter index, value)` set by this experiment.
    pub set: Vec<(usize, f64)>,
    /// Measured signed radius R (m).
    pub radius: Option<f64>,
    /// Measured period T1 (s).
    pub period: Option<f64>,
    /// Standard deviation of the measured R (m).
    pub sigma_radius: Option<f64>,
    /// Standard deviation of the measured T1 (s).
    pub sigma_period: Option<f64>,
}

/// A calibration problem.
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    /// The gait and its body.
    pub gait: &'a Model,
    /// The fixed parameter values (and the start of the free ones).
    pub base: Vec<f64>,
    /// Indices of the free parameters.
    pub free: Vec<usize>,
    /// The experiments.
    pub rows: Vec<Experiment>,
    /// Number of starts (the base values first, then a Halton sequence over the
    /// declared ranges, log-spaced where a range spans decades).
    pub starts: usize,
    /// Fit on the periodic turns of the time-domain model with this setup's body
    /// instead of the averaged roots: the prediction is then the periodic turn
    /// nearest to the measurement among those of the forward-swimming roots.
    pub periodic: Option<crate::periodic::Setup>,
}

/// Why a fit is refused or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer measured values than free parameters.
    #[error("underdetermined: {data} measured value(s) for {free} free parameter(s)")]
    Underdetermined {
        /// Measured values.
        data: usize,
        /// Free parameters.
        free: usize,
    },
    /// A free parameter that no measured value depends on.
    #[error("free parameter `{0}` does not affect the data (its derivative is zero at every measured value)")]
    NoEffect(String),
    /// The free parameters are not determined separately (the data constrain a combination only).
    #[error("the free parameters are not determined separately by these data (singular normal matrix): {0}")]
    Degenerate(String),
    /// A free parameter is also a data column.
    #[error("`{0}` is both free and set by the data")]
    FreeAndSet(String),
    /// An experiment where the model has no forward-swimming turn at the start values.
    #[error("line {line}: the model has no forward-swimming turn for this experiment (at the start values {at})")]
    NoForwardTurn {
        /// Data line.
        line: usize,
        /// The start values.
        at: String,
    },
    /// No start converged.
    #[error("no start converged: {0}")]
    NotConverged(String),
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Name.
    pub name: String,
    /// Best value (SI).
    pub value: f64,
    /// Standard error (`None` without degrees of freedom and without stated sigmas).
    pub se: Option<f64>,
}

/// The fit at one experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RowFit {
    /// Data line.
    pub line: usize,
    /// Measured and fitted R, and the normalised residual.
    #[serde(rename = "R")]
    pub radius: Option<[f64; 3]>,
    /// Measured and fitted T1, and the normalised residual.
    #[serde(rename = "T1")]
    pub period: Option<[f64; 3]>,
    /// The fitted turn (fitting on the periodic turns: the periodic turn's cycle
    /// means and Floquet stability).
    pub turn: Option<Turn>,
    /// Fitting on the periodic turns: the periodic turn.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub periodic: Option<crate::periodic::PeriodicTurn>,
}

/// What a fit found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    /// The estimates.
    pub estimates: Vec<Estimate>,
    /// Correlation matrix of the estimates.
    pub correlation: Vec<Vec<f64>>,
    /// Covariance matrix of the estimates (SI units).
    pub covariance: Vec<Vec<f64>>,
    /// χ² of the normalised residuals.
    pub chi2: f64,
    /// Degrees of freedom: measured values − free parameters.
    pub dof: usize,
    /// χ²/dof (`None` for dof = 0).
    pub chi2_dof: Option<f64>,
    /// Whether the data stated their sigmas (else relative residuals, covariance scaled by χ²/dof).
    pub sigmas_given: bool,
    /// Per-experiment fit.
    pub rows: Vec<RowFit>,
    /// Starts tried.
    pub starts: usize,
    /// Starts that reached the best estimates (within 1e-6 relative) or χ².
    pub agreeing_starts: usize,
}

/// Penalty residual of an infeasible trial point (outside the ranges, or an
/// experiment without a forward turn): LM rejects the step and shrinks its region.
const INFEASIBLE: f64 = 1e8;

impl Problem<'_> {
    /// Number of measured values.
    pub fn data_count(&self) -> usize {
        self.rows.iter().map(|r| usize::from(r.radius.is_some()) + usize::from(r.period.is_some())).sum()
    }

    fn sigmas_given(&self) -> bool {
        self.rows.iter().all(|r| {
            (r.radius.is_none() || r.sigma_radius.is_some()) && (r.period.is_none() || r.sigma_period.is_some())
        })
    }

    fn values(&self, p: &[f64], row: &Experiment) -> Vec<f64> {
        let mut v = self.base.clone();
        for &(i, x) in &row.set {
            v[i] = x;
        }
        for (k, &i) in self.free.iter().enumerate() {
            v[i] = p[k];
        }
        v
    }

    fn in_range(&self, p: &[f64]) -> bool {
        self.free.iter().zip(p).all(|(&i, &x)| self.gait.check(i, x).is_ok())
    }

    /// The model's forward-swimming turn nearest to experiment `row`'s
    /// measurement at free values `p` (`None`: none there); fitting on the
    /// periodic turns, the periodic turn as a [`Turn`].
    pub fn predict(&self, p: &[f64], row: &Experiment) -> Option<Turn> {
        self.predict_with(p, row).map(|(t, _)| t)
    }

    /// [`Problem::predict`], with the periodic turn itself when fitting on them.
    pub fn predict_with(&self, p: &[f64], row: &Experiment) -> Option<(Turn, Option<crate::periodic::PeriodicTurn>)> {
        let values = self.values(p, row);
        let report = self.gait.turns(&values).ok()?;
        let dist = |t: &Turn| {
            let mut d = 0.0;
            if let (Some(m), Some(r)) = (row.radius, t.radius) {
                d += ((r - m) / m).powi(2);
            }
            if let (Some(m), Some(r)) = (row.period, t.period) {
                d += ((r - m) / m).powi(2);
            }
            d
        };
        let Some(setup) = &self.periodic else {
            return report
                .roots
                .iter()
                .filter(|t| t.physical && t.radius.is_some())
                .min_by(|a, b| dist(a).total_cmp(&dist(b)))
                .map(|t| (*t, None));
        };
        // the periodic turns of the forward roots
        let exact = crate::periodic::Exact::new(self.gait, &values, setup).ok()?;
        report
            .roots
            .iter()
            .enumerate()
            .filter(|(_, t)| t.physical)
            .filter_map(|(i, t)| {
                let pt = exact.turn(t, i, &setup.options).ok()?;
                let as_turn = pt.as_turn(t);
                (as_turn.physical && as_turn.radius.is_some()).then_some((as_turn, Some(pt)))
            })
            .min_by(|a, b| dist(&a.0).total_cmp(&dist(&b.0)))
    }

    /// The normalised residuals at `p`; `None` if infeasible.
    fn residuals(&self, p: &[f64]) -> Option<Vec<f64>> {
        if !self.in_range(p) {
            return None;
        }
        let given = self.sigmas_given();
        let mut out = Vec::with_capacity(self.data_count());
        // the periodic turns cost milliseconds each: the experiments in parallel
        let predicted: Vec<Option<Turn>> = if self.periodic.is_some() {
            use rayon::prelude::*;
            self.rows.par_iter().map(|row| self.predict(p, row)).collect()
        } else {
            self.rows.iter().map(|row| self.predict(p, row)).collect()
        };
        for (row, t) in self.rows.iter().zip(predicted) {
            let t = t?;
            if let Some(m) = row.radius {
                let s = if given { row.sigma_radius.unwrap_or(1.0) } else { m.abs() };
                out.push((t.radius? - m) / s);
            }
            if let Some(m) = row.period {
                let s = if given { row.sigma_period.unwrap_or(1.0) } else { m.abs() };
                out.push((t.period? - m) / s);
            }
        }
        Some(out)
    }

    /// The Jacobian of the residuals with respect to the free parameters (central
    /// differences, one-sided at a range bound), columns scaled by `scale`.
    fn jacobian(&self, p: &[f64], scale: &[f64], base: &[f64]) -> Option<DMatrix<f64>> {
        let m = base.len();
        let mut j = DMatrix::zeros(m, p.len());
        for k in 0..p.len() {
            let h = 1e-6 * scale[k].max(p[k].abs());
            let mut plus = p.to_vec();
            plus[k] += h;
            let mut minus = p.to_vec();
            minus[k] -= h;
            let (rp, rm) = (self.residuals(&plus), self.residuals(&minus));
            let col: Vec<f64> = match (rp, rm) {
                (Some(a), Some(b)) => a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h)).collect(),
                (Some(a), None) => a.iter().zip(base).map(|(a, b)| (a - b) / h).collect(),
                (None, Some(b)) => base.iter().zip(&b).map(|(a, b)| (a - b) / h).collect(),
                (None, None) => return None,
            };
            for (i, c) in col.into_iter().enumerate() {
                j[(i, k)] = c * scale[k];
            }
        }
        Some(j)
    }

    fn starts_list(&self) -> Vec<Vec<f64>> {
        let p0: Vec<f64> = self.free.iter().map(|&i| self.base[i]).collect();
        let mut out = vec![p0];
        const PRIMES: [u64; 8] = [2, 3, 5, 7, 11, 13, 17, 19];
        let halton = |mut i: u64, b: u64| {
            let (mut f, mut r) = (1.0, 0.0);
            while i > 0 {
                f /= b as f64;
                r += f * (i % b) as f64;
                i /= b;
            }
            r
        };
        for s in 1..self.starts.max(1) as u64 {
            let p: Vec<f64> = self
                .free
                .iter()
                .enumerate()
                .map(|(k, &i)| {
                    let par = &self.gait.parameters[i];
                    let u = halton(s, PRIMES[k % PRIMES.len()]);
                    let (lo, hi) = (par.min, par.max);
                    if lo >= 0.0 && hi > 0.0 && hi / lo.max(hi * 1e-6) > 100.0 {
                        // decades: log-spaced over [hi·1e-5, hi]
                        let a = lo.max(hi * 1e-5);
                        a * (hi / a).powf(u)
                    } else {
                        lo + (hi - lo) * u
                    }
                })
                .collect();
            out.push(p);
        }
        out
    }

    /// Fit. Refuses up front what cannot be fitted (see [`FitError`]).
    pub fn fit(&self) -> Result<FitReport, FitError> {
        for &i in &self.free {
            if self.rows.iter().any(|r| r.set.iter().any(|&(j, _)| j == i)) {
                return Err(FitError::FreeAndSet(self.gait.parameters[i].name.into()));
            }
        }
        let data = self.data_count();
        if data < self.free.len() {
            return Err(FitError::Underdetermined { data, free: self.free.len() });
        }
        let starts = self.starts_list();
        let p0 = &starts[0];
        let at = || {
            self.free
                .iter()
                .zip(p0)
                .map(|(&i, x)| format!("{}={x}", self.gait.parameters[i].name))
                .collect::<Vec<_>>()
                .join(", ")
        };
        for row in &self.rows {
            if self.predict(p0, row).is_none() {
                return Err(FitError::NoForwardTurn { line: row.line, at: at() });
            }
        }
        let scale: Vec<f64> = self
            .free
            .iter()
            .zip(p0)
            .map(|(&i, &x)| {
                let par = &self.gait.parameters[i];
                if x != 0.0 {
                    x.abs()
                } else {
                    ((par.max - par.min) * 1e-3).max(1e-12)
                }
            })
            .collect();
        // a parameter that does not affect the data: a zero column at the start
        let r0 = self.residuals(p0).ok_or_else(|| FitError::NoForwardTurn { line: 0, at: at() })?;
        if let Some(j0) = self.jacobian(p0, &scale, &r0) {
            let norms: Vec<f64> = (0..self.free.len()).map(|k| j0.column(k).norm()).collect();
            let top = norms.iter().cloned().fold(0.0, f64::max);
            for (k, n) in norms.iter().enumerate() {
                if *n <= 1e-10 * top || *n == 0.0 {
                    return Err(FitError::NoEffect(self.gait.parameters[self.free[k]].name.into()));
                }
            }
        }
        let mut results: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut last_reason = String::new();
        for start in &starts {
            let Some(r) = self.residuals(start) else { continue };
            let u = DVector::from_iterator(start.len(), start.iter().zip(&scale).map(|(p, s)| p / s));
            let lm = Lm { problem: self, scale: &scale, u, r };
            let (done, report) = LevenbergMarquardt::new()
                .with_ftol(1e-15)
                .with_xtol(1e-15)
                .with_gtol(1e-15)
                .with_patience(200)
                .minimize(lm);
            let ok = report.termination.was_successful()
                || matches!(
                    report.termination,
                    TerminationReason::NoImprovementPossible(_) | TerminationReason::LostPatience
                );
            if !ok {
                last_reason = format!("{:?}", report.termination);
                continue;
            }
            let p: Vec<f64> = done.u.iter().zip(&scale).map(|(u, s)| u * s).collect();
            if let Some(r) = self.residuals(&p) {
                results.push((r.iter().map(|x| x * x).sum(), p));
            }
        }
        let (chi2, best) = results
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .cloned()
            .ok_or_else(|| FitError::NotConverged(last_reason.clone()))?;
        // starts that reached the same estimates (1e-6 relative) or the same χ²
        let agreeing = results
            .iter()
            .filter(|(c, p)| {
                (c - chi2).abs() <= 1e-6 * chi2 || p.iter().zip(&best).all(|(a, b)| (a - b).abs() <= 1e-6 * b.abs())
            })
            .count();

        let r = self.residuals(&best).ok_or_else(|| FitError::NotConverged("the best point is infeasible".into()))?;
        let j = self
            .jacobian(&best, &scale, &r)
            .ok_or_else(|| FitError::NotConverged("no Jacobian at the best point".into()))?;
        let n = self.free.len();
        let jtj = j.transpose() * &j;
        let names = || self.free.iter().map(|&i| self.gait.parameters[i].name).collect::<Vec<_>>().join(", ");
        // the normal matrix in scaled units must be well conditioned
        let eig = jtj.clone().symmetric_eigen();
        let (emin, emax) = eig.eigenvalues.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
        if emin.is_nan() || emin <= 1e-12 * emax {
            return Err(FitError::Degenerate(names()));
        }
        let inv = jtj.try_inverse().ok_or_else(|| FitError::Degenerate(names()))?;
        let dof = data - n;
        let sigmas_given = self.sigmas_given();
        let factor = if sigmas_given {
            Some(1.0)
        } else if dof > 0 {
            Some(chi2 / dof as f64)
        } else {
            None
        };
        let mut cov = vec![vec![f64::NAN; n]; n];
        for a in 0..n {
            for b in 0..n {
                cov[a][b] = inv[(a, b)] * scale[a] * scale[b] * factor.unwrap_or(f64::NAN);
            }
        }
        let corr: Vec<Vec<f64>> =
            (0..n).map(|a| (0..n).map(|b| inv[(a, b)] / (inv[(a, a)] * inv[(b, b)]).sqrt()).collect()).collect();
        let estimates = (0..n)
            .map(|k| Estimate {
                name: self.gait.parameters[self.free[k]].name.into(),
                value: best[k],
                se: factor.map(|_| cov[k][k].sqrt()),
            })
            .collect();
        let given = sigmas_given;
        let rows = self
            .rows
            .iter()
            .map(|row| {
                let (t, periodic) = self.predict_with(&best, row).unzip();
                let periodic = periodic.flatten();
                let norm = |m: f64, f: f64, s: Option<f64>| (f - m) / if given { s.unwrap_or(1.0) } else { m.abs() };
                RowFit {
                    line: row.line,
                    radius: row.radius.zip(t.and_then(|t| t.radius)).map(|(m, f)| [m, f, norm(m, f, row.sigma_radius)]),
                    period: row.period.zip(t.and_then(|t| t.period)).map(|(m, f)| [m, f, norm(m, f, row.sigma_period)]),
                    turn: t,
                    periodic,
                }
            })
            .collect();
        Ok(FitReport {
            estimates,
            correlation: corr,
            covariance: cov,
            chi2,
            dof,
            chi2_dof: (dof > 0).then(|| chi2 / dof as f64),
            sigmas_given,
            rows,
            starts: starts.len(),
            agreeing_starts: agreeing,
        })
    }

    /// The model's prediction of experiment `row` at the estimates, with its
    /// standard error propagated from the covariance (`(R, se_R, T1, se_T1)`).
    pub fn predict_with_error(&self, report: &FitReport, row: &Experiment) -> Option<(f64, f64, f64, f64)> {
        let p: Vec<f64> = report.estimates.iter().map(|e| e.value).collect();
        let t = self.predict(&p, row)?;
        let (r, t1) = (t.radius?, t.period?);
        let n = p.len();
        let mut gr = vec![0.0; n];
        let mut gt = vec![0.0; n];
        for k in 0..n {
            let h = 1e-6 * p[k].abs().max(1e-12);
            let mut a = p.clone();
            a[k] += h;
            let mut b = p.clone();
            b[k] -= h;
            let (ta, tb) = (self.predict(&a, row)?, self.predict(&b, row)?);
            gr[k] = (ta.radius? - tb.radius?) / (2.0 * h);
            gt[k] = (ta.period? - tb.period?) / (2.0 * h);
        }
        let quad = |g: &[f64]| {
            let mut s = 0.0;
            for a in 0..n {
                for b in 0..n {
                    s += g[a] * report.covariance[a][b] * g[b];
                }
            }
            s.max(0.0).sqrt()
        };
        Some((r, quad(&gr), t1, quad(&gt)))
    }
}

/// The LM problem in scaled parameters `u = p / scale`.
struct Lm<'a, 'b> {
    problem: &'a Problem<'b>,
    scale: &'a [f64],
    u: DVector<f64>,
    r: Vec<f64>,
}

impl Lm<'_, '_> {
    fn p(&self) -> Vec<f64> {
        self.u.iter().zip(self.scale).map(|(u, s)| u * s).collect()
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Lm<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
        let m = self.problem.data_count();
        self.r = self.problem.residuals(&self.p()).unwrap_or_else(|| vec![INFEASIBLE; m]);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(DVector::from_row_slice(&self.r))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        // at an infeasible point there is no Jacobian: a zero one makes LM stop there
        self.problem.jacobian(&self.p(), self.scale, &self.r)
    }
}

/// The experiments of a data table: columns named after parameters of `gait`
/// (values in SI units, angles also with `deg`/`rad`, each within its declared
/// range), and `R`, `T1`, `sigma_R`, `sigma_T1` (empty fields allowed for the
/// measured values where a row gives only one of them).
pub fn experiments_from_table(
    gait: &Model,
    table: &crate::data::Table,
) -> Result<Vec<Experiment>, crate::data::DataError> {
    const MEASURED: [&str; 4] = ["R", "T1", "sigma_R", "sigma_T1"];
    let mut params = Vec::new();
    for (c, name) in table.header.iter().enumerate() {
        if MEASURED.contains(&name.as_str()) {
            continue;
        }
        match gait.index(name) {
            Some(i) => params.push((c, i)),
            None => {
                return Err(crate::data::DataError {
                    path: table.path.clone(),
                    line: None,
                    column: Some(format!("{} ({name})", c + 1)),
                    message: format!(
                        "`{name}` is neither a parameter of gait `{}` ({}) nor one of {}",
                        gait.gait.name,
                        gait.parameters.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
                        MEASURED.join(", ")
                    ),
                })
            }
        }
    }
    let col = |name: &str| table.header.iter().position(|h| h == name);
    let (cr, ct, csr, cst) = (col("R"), col("T1"), col("sigma_R"), col("sigma_T1"));
    if cr.is_none() && ct.is_none() {
        return Err(crate::data::DataError {
            path: table.path.clone(),
            line: None,
            column: None,
            message: format!(
                "no measured column: expected `R` and/or `T1` (the header has: {})",
                table.header.join(", ")
            ),
        });
    }
    let mut rows = Vec::new();
    for r in 0..table.rows.len() {
        let get = |c: Option<usize>| c.map(|c| table.optional_number(r, c)).transpose().map(Option::flatten);
        let mut set = Vec::new();
        for &(c, i) in &params {
            let x = table.number(r, c)?;
            gait.check(i, x).map_err(|e| table.error_at(r, c, e.to_string()))?;
            set.push((i, x));
        }
        let (radius, period) = (get(cr)?, get(ct)?);
        let (sigma_radius, sigma_period) = (get(csr)?, get(cst)?);
        for (s, c) in [(sigma_radius, csr), (sigma_period, cst)] {
            if let (Some(s), Some(c)) = (s, c) {
                if s <= 0.0 {
                    return Err(table.error_at(r, c, format!("sigma {s}: expected a positive standard deviation")));
                }
            }
        }
        if let (Some(t), Some(c)) = (period, ct) {
            if t <= 0.0 {
                return Err(table.error_at(r, c, format!("T1 = {t}: expected a positive period")));
            }
        }
        if let (Some(x), Some(c)) = (radius, cr) {
            if x == 0.0 {
                return Err(table.error_at(r, c, "R = 0: expected a turning radius (signed, non-zero)"));
            }
        }
        if radius.is_none() && period.is_none() {
            let c = cr.or(ct).unwrap_or(0);
            return Err(table.error_at(r, c, "neither R nor T1 given in this row"));
        }
        if radius.is_some() && sigma_radius.is_none() && csr.is_some() {
            return Err(table.error_at(r, csr.unwrap_or(0), "R is given but its sigma_R is empty"));
        }
        if period.is_some() && sigma_period.is_none() && cst.is_some() {
            return Err(table.error_at(r, cst.unwrap_or(0), "T1 is given but its sigma_T1 is empty"));
        }
        rows.push(Experiment { line: table.rows[r].0, set, radius, period, sigma_radius, sigma_period });
    }
    let stated = |has: bool, sig: bool| !has || sig;
    if !(stated(cr.is_some(), csr.is_some()) && stated(ct.is_some(), cst.is_some())) && (csr.is_some() || cst.is_some())
    {
        return Err(crate::data::DataError {
            path: table.path.clone(),
            line: None,
            column: None,
            message: "sigmas are stated for one measured column but not the other: give sigma_R with R and sigma_T1 \
                      with T1, or neither"
                .into(),
        });
    }
    Ok(rows)
}
