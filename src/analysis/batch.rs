//! Many gait points at once, for campaigns (sensitivity, Monte Carlo, design
//! spaces): the steady turn a fish settles into at each row of a sample matrix,
//! or the summary of a time-domain run from each row. Rows are independent and
//! evaluated in parallel (the current rayon pool); the output is the same for any
//! number of threads. The Python package's `sensitivity` and `campaign` call these.

use rayon::prelude::*;
use serde::Serialize;

use crate::model::Model;
use crate::simulate::{self, Options};

/// Why a batch cannot run: the message names the row (from 0) and the parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct BatchError(pub String);

/// A sample matrix: parameter indices (columns) and rows of values, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples<'a> {
    /// Parameter indices of the columns.
    pub columns: &'a [usize],
    /// `rows × columns.len()` values, row-major (SI units).
    pub values: &'a [f64],
}

impl Samples<'_> {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.values.len().checked_div(self.columns.len()).unwrap_or(0)
    }

    /// Check the shape and every value against its parameter's range, before any work.
    pub fn check(&self, model: &Model) -> Result<(), BatchError> {
        if self.columns.is_empty() {
            return Err(BatchError("no parameter columns".into()));
        }
        if !self.values.len().is_multiple_of(self.columns.len()) {
            return Err(BatchError(format!(
                "{} values do not make rows of {} parameters",
                self.values.len(),
                self.columns.len()
            )));
        }
        let n = self.columns.len();
        for (k, x) in self.values.iter().enumerate() {
            let i = self.columns[k % n];
            model.check(i, *x).map_err(|e| BatchError(format!("row {}: {e}", k / n)))?;
        }
        Ok(())
    }

    /// The parameter vector of row `r`: `base` with the row's values.
    fn apply(&self, base: &[f64], r: usize, v: &mut Vec<f64>) {
        v.clear();
        v.extend_from_slice(base);
        let n = self.columns.len();
        for (k, &i) in self.columns.iter().enumerate() {
            v[i] = self.values[r * n + k];
        }
    }
}

/// The steady turn a fish settles into at one row: the first of the roots that
/// are forward, stable and valid (the fastest), NaN everywhere when there is none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Steady {
    /// Whether the row has a turn the fish settles into.
    pub found: bool,
    /// How many such turns the row has (more than one: the fastest is reported).
    pub settling: usize,
    /// Whether the row's roots are certified complete.
    pub certified: bool,
    /// Turn rate (rad/s).
    pub omega1: f64,
    /// Surge speed (m/s).
    pub v: f64,
    /// Signed radius (m; NaN when straight).
    #[serde(rename = "R")]
    pub radius: f64,
    /// Period (s; NaN when straight).
    #[serde(rename = "T1")]
    pub period: f64,
    /// Sway (m/s; planar body, else 0).
    pub u: f64,
    /// Drift angle (rad; planar body, else 0).
    pub beta: f64,
    /// Speed of O′ (m/s).
    pub speed: f64,
}

impl Steady {
    const NONE: Steady = Steady {
        found: false,
        settling: 0,
        certified: true,
        omega1: f64::NAN,
        v: f64::NAN,
        radius: f64::NAN,
        period: f64::NAN,
        u: f64::NAN,
        beta: f64::NAN,
        speed: f64::NAN,
    };
}

/// The settling steady turn of `report` and the root it comes from: the roots are
/// ordered with the turns a fish settles into first, the fastest leading.
fn settling(report: &crate::turns::Report) -> (Steady, Option<&crate::turns::Turn>) {
    let settling = report.roots.iter().filter(|t| t.settles()).count();
    match report.roots.first().filter(|t| t.settles()) {
        None => (Steady { certified: report.certified, ..Steady::NONE }, None),
        Some(t) => (
            Steady {
                found: true,
                settling,
                certified: report.certified,
                omega1: t.omega1,
                v: t.v,
                radius: t.radius.unwrap_or(f64::NAN),
                period: t.period.unwrap_or(f64::NAN),
                u: t.planar.map_or(0.0, |p| p.u),
                beta: t.planar.map_or(0.0, |p| p.beta),
                speed: t.planar.map_or(t.v.abs(), |p| p.speed),
            },
            Some(t),
        ),
    }
}

/// The settling steady turn at every row of `samples` (around `base`).
pub fn steady(model: &Model, base: &[f64], samples: &Samples<'_>) -> Result<Vec<Steady>, BatchError> {
    samples.check(model)?;
    Ok((0..samples.rows())
        .into_par_iter()
        .map_init(Vec::new, |v, r| {
            samples.apply(base, r, v);
            model.turns(v).map_or(Steady::NONE, |rep| settling(&rep).0)
        })
        .collect())
}

/// The exact periodic turn of the time-domain model ([`crate::periodic`]) into which
/// a row's settling steady turn is continued, on the planar body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Periodic {
    /// Whether the periodic turn was found, and the fish settles into it (stable,
    /// forward): NaN everywhere otherwise.
    pub found: bool,
    /// Cycle mean of the turn rate (rad/s).
    pub omega1: f64,
    /// Cycle mean of the surge speed (m/s).
    pub v: f64,
    /// Signed radius (m; NaN when straight).
    #[serde(rename = "R")]
    pub radius: f64,
    /// Period (s; NaN when straight).
    #[serde(rename = "T1")]
    pub period: f64,
}

impl Periodic {
    const NONE: Periodic = Periodic { found: false, omega1: f64::NAN, v: f64::NAN, radius: f64::NAN, period: f64::NAN };
}

/// [`steady`] with each row's settling turn continued to its exact periodic turn
/// (the planar body only; the continuation's default accuracy): what the light
/// bodies of the presets settle into, for campaigns on the time-domain model.
pub fn steady_periodic(
    model: &Model,
    base: &[f64],
    samples: &Samples<'_>,
) -> Result<Vec<(Steady, Periodic)>, BatchError> {
    if !model.is_planar() {
        return Err(BatchError("periodic turns: the planar body only (body = \"planar\")".into()));
    }
    samples.check(model)?;
    let setup = crate::periodic::Setup::new(None);
    let opts = crate::periodic::Options::default();
    Ok((0..samples.rows())
        .into_par_iter()
        .map_init(Vec::new, |v, r| {
            samples.apply(base, r, v);
            let Ok(rep) = model.turns(v) else { return (Steady::NONE, Periodic::NONE) };
            let (steady, root) = settling(&rep);
            let periodic = root
                .and_then(|root| {
                    let exact = crate::periodic::Exact::new(model, v, &setup).ok()?;
                    // the settling root leads the list: index 0
                    let t = exact.turn(root, 0, &opts).ok()?.as_turn(root);
                    t.settles().then_some(Periodic {
                        found: true,
                        omega1: t.omega1,
                        v: t.v,
                        radius: t.radius.unwrap_or(f64::NAN),
                        period: t.period.unwrap_or(f64::NAN),
                    })
                })
                .unwrap_or(Periodic::NONE);
            (steady, periodic)
        })
        .collect())
}

/// What a time-domain run of one row gives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Run {
    /// Whether the motion blew up before the duration.
    pub blew_up: bool,
    /// Whether the last two beats' means agree within 1e-6 (a periodic turn).
    pub settled: bool,
    /// Cycle-mean turn rate over the last beats (rad/s).
    pub mean_omega1: f64,
    /// Cycle-mean speed along the heading (m/s).
    pub mean_v: f64,
    /// Radius of the cycle-mean turn (m; NaN when straight).
    #[serde(rename = "R")]
    pub radius: f64,
    /// Period of the cycle-mean turn (s; NaN when straight).
    #[serde(rename = "T1")]
    pub period: f64,
    /// Mean drift angle (rad; with sideslip, else 0).
    pub beta: f64,
    /// Settling time (s): the end of the first beat from which every beat's mean
    /// turn rate is within [`SETTLING_BAND`] of the cycle mean (NaN: never, or blew up).
    pub settling_time: f64,
}

/// The band of the settling time: 2 % of the cycle-mean turn rate.
pub const SETTLING_BAND: f64 = 0.02;

/// How each row's run is set up: the options of [`simulate::simulate`] except the
/// body, which comes from the row (the planar body's own) or is fixed here.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The paper's body's mass and inertia (ignored for the planar body: its own).
    pub body: simulate::Body,
    /// Initial `(v, ω1)`.
    pub initial: (f64, f64),
    /// Simulated time (s).
    pub duration: f64,
    /// Drag law.
    pub drag: simulate::Drag,
    /// Integrator tolerance.
    pub tolerance: f64,
    /// The paper's body slipping against a lateral drag `(S_lat, C_lat)` (ignored for the planar body).
    pub sideslip: Option<(f64, f64)>,
}

/// The settling time of a run: see [`Run::settling_time`].
pub fn settling_time(beats: &[simulate::BeatMean], mean: f64, band: f64) -> f64 {
    if !mean.is_finite() || beats.is_empty() {
        return f64::NAN;
    }
    let tol = band * mean.abs();
    // the last beat outside the band; settled from the end of the beat before the next
    match beats.iter().rposition(|b| (b.omega1 - mean).abs() > tol) {
        None => 0.0,
        Some(k) if k + 1 < beats.len() => beats[k].t,
        Some(_) => f64::NAN,
    }
}

/// A time-domain run of every row of `samples` (around `base`).
pub fn runs(model: &Model, base: &[f64], samples: &Samples<'_>, opts: &RunOptions) -> Result<Vec<Run>, BatchError> {
    samples.check(model)?;
    let g = model.gait;
    let fi = g.index("f").ok_or_else(|| BatchError(format!("gait `{}` has no beat frequency f", g.name)))?;
    // the options of one row; checked on every row before any work
    let options = |v: &[f64]| -> Result<Options, BatchError> {
        let planar = model.body_of(v);
        let o = Options {
            body: planar.map_or(opts.body, |b| simulate::Body { mass: b.mass, inertia: b.inertia }),
            initial: opts.initial,
            duration: opts.duration,
            // one sample per beat: only the beat means are used
            sample: 1.0 / v[fi],
            drag: opts.drag,
            tolerance: opts.tolerance,
            sideslip: match planar {
                Some(b) => Some(simulate::Sideslip::of(&b, 0.0)),
                None => opts.sideslip.map(|(area, coefficient)| simulate::Sideslip {
                    area,
                    coefficient,
                    ..Default::default()
                }),
            },
        };
        o.check(v[fi]).map_err(|e| BatchError(e.to_string()))?;
        Ok(o)
    };
    let mut v = Vec::new();
    for r in 0..samples.rows() {
        samples.apply(base, r, &mut v);
        options(&v).map_err(|e| BatchError(format!("row {r}: {e}")))?;
    }
    (0..samples.rows())
        .into_par_iter()
        .map_init(Vec::new, |v, r| {
            samples.apply(base, r, v);
            let o = options(v)?;
            let sim =
                simulate::simulate(g, model.gait_values(v), &o).map_err(|e| BatchError(format!("row {r}: {e}")))?;
            let s = &sim.summary;
            Ok(Run {
                blew_up: s.blew_up,
                settled: s.settled,
                mean_omega1: s.mean_omega1,
                mean_v: s.mean_v,
                radius: s.radius.unwrap_or(f64::NAN),
                period: s.period.unwrap_or(f64::NAN),
                beta: s.sideslip.map_or(0.0, |p| p.drift_angle),
                settling_time: if s.blew_up {
                    f64::NAN
                } else {
                    settling_time(&sim.beats, s.mean_omega1, SETTLING_BAND)
                },
            })
        })
        .collect()
}
