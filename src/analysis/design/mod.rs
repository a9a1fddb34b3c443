//! Inverse design: every gait that gives a wanted steady turn. With one free
//! parameter, every value in its range where a forward-swimming branch has the
//! target radius or period; with two free parameters and one target, every
//! curve segment of such values; with two free parameters and two targets
//! (R and T1), every point. Found by scanning the range with branch tracking
//! (`sweep`), bracketing every sign change of (turn − target) along each
//! forward branch, and refining by bisection on that branch — not one local
//! answer. Method in `docs/calibration.md`.

mod optimum;

pub use optimum::{optimise, Candidate, Objective, OptimumReport, Where};

use std::collections::BTreeMap;

use serde::Serialize;

use crate::gait::OutputSpec;
use crate::model::Model;
use crate::periodic::{Exact, PeriodicTurn, Setup};
use crate::sweep::{self, Row, Vary};
use crate::turns::Turn;

/// A wanted property of the steady turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Target {
    /// Signed radius R (m): its sign is the turn's side, as `roots` prints it.
    R(f64),
    /// |R| (m): either side.
    AbsR(f64),
    /// Period T1 (s).
    T1(f64),
}

impl Target {
    /// The target's value.
    pub fn value(self) -> f64 {
        match self {
            Target::R(x) | Target::AbsR(x) | Target::T1(x) => x,
        }
    }

    /// The turn's value of this quantity (`None`: straight swimming).
    pub fn of(self, t: &Turn) -> Option<f64> {
        match self {
            Target::R(_) => t.radius,
            Target::AbsR(_) => t.radius.map(f64::abs),
            Target::T1(_) => t.period,
        }
    }

    /// Its name as written on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Target::R(_) => "R",
            Target::AbsR(_) => "|R|",
            Target::T1(_) => "T1",
        }
    }

    fn residual(self, t: &Turn) -> Option<f64> {
        self.of(t).map(|q| (q - self.value()) / self.value().abs())
    }
}

/// A free parameter with the part of its range to search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Free {
    /// Parameter index.
    pub index: usize,
    /// Lower end (SI).
    pub lo: f64,
    /// Upper end (SI).
    pub hi: f64,
}

/// One design: the free parameters' values and the turn they give.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// Values of the free parameters (SI), in the order given.
    pub values: Vec<f64>,
    /// The steady turn there: the averaged root, or (designing on the periodic
    /// turns) the periodic turn's cycle means and Floquet stability.
    pub turn: Turn,
    /// Branch id of the scan (the same id is the same branch).
    pub branch: usize,
    /// Largest relative difference of the turn from the targets.
    pub error: f64,
    /// Designing on the periodic turns: the periodic turn.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub periodic: Option<PeriodicTurn>,
    /// Designing on the periodic turns: the averaged root it continues.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub averaged: Option<Turn>,
    /// With limits ([`apply_limits`]): the limited outputs of the gait at the design.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub outputs: BTreeMap<&'static str, f64>,
}

/// A turn as a design judges it: the averaged root (which the branch is followed
/// by) and, on the periodic turns, its periodic turn.
#[derive(Debug, Clone)]
struct Judged {
    /// The turn the targets are met by (the periodic turn's, when there is one).
    turn: Turn,
    /// The averaged root.
    root: Turn,
    periodic: Option<PeriodicTurn>,
}

impl Judged {
    fn design(self, values: Vec<f64>, branch: usize, error: f64) -> Design {
        let averaged = self.periodic.is_some().then_some(self.root);
        Design { values, turn: self.turn, branch, error, periodic: self.periodic, averaged, outputs: BTreeMap::new() }
    }
}

/// Where the designs are judged: the model, the other parameters, the free ones,
/// and the periodic turns' setup when the targets are for them.
struct Judge<'a> {
    gait: &'a Model,
    base: &'a [f64],
    free: &'a [Free],
    periodic: Option<&'a Setup>,
}

impl Judge<'_> {
    /// The parameter vector at the free values `values`.
    fn at_values(&self, values: &[f64]) -> Vec<f64> {
        let mut v = self.base.to_vec();
        for (f, x) in self.free.iter().zip(values) {
            v[f.index] = *x;
        }
        v
    }

    /// The root at the free values nearest (relatively) to the averaged state
    /// `(ω1, v)` — a forward one for the averaged model — and, on the periodic
    /// turns, its periodic turn continued from `from` (the same branch nearby).
    fn at(&self, values: &[f64], state: (f64, f64), from: Option<&PeriodicTurn>) -> Option<Judged> {
        let v = self.at_values(values);
        let rep = self.gait.turns(&v).ok()?;
        let d = |t: &Turn| {
            ((t.omega1 - state.0) / state.0.abs().max(1e-12)).powi(2)
                + ((t.v - state.1) / state.1.abs().max(1e-12)).powi(2)
        };
        let forward_only = self.periodic.is_none();
        let (index, root) = rep
            .roots
            .iter()
            .enumerate()
            .filter(|(_, t)| t.physical || !forward_only)
            .min_by(|a, b| d(a.1).total_cmp(&d(b.1)))?;
        let Some(setup) = self.periodic else {
            return Some(Judged { turn: *root, root: *root, periodic: None });
        };
        let exact = Exact::new(self.gait, &v, setup).ok()?;
        let p = exact.follow(root, index, from, sweep::CONTINUATION_GUARD, &setup.options).ok()?;
        Some(Judged { turn: p.as_turn(root), root: *root, periodic: Some(p) })
    }
}

/// What a design search found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignReport {
    /// Isolated designs (one free parameter, or two free with two targets).
    pub designs: Vec<Design>,
    /// Curve segments (two free parameters, one target): each a run of designs
    /// along the second parameter's scan lines.
    pub curves: Vec<Vec<Design>>,
    /// The range of the (first) target quantity over the forward turns scanned,
    /// to say how far an unreachable target is.
    pub reachable: Option<(f64, f64)>,
    /// Gait points scanned.
    pub scanned: usize,
    /// With limits ([`apply_limits`]): the designs (and curve points) that give the
    /// turn but exceed a limit.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub excluded: Vec<Design>,
}

/// Why a design search cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// Targets and free parameters do not match.
    #[error("{0}")]
    Shape(String),
    /// A target that no turn can have.
    #[error("{0}")]
    BadTarget(String),
}

/// Check the targets' values: finite, a radius non-zero, |R| and a period positive.
pub fn check_targets(targets: &[Target]) -> Result<(), DesignError> {
    for t in targets {
        let v = t.value();
        if !v.is_finite() || v == 0.0 || (matches!(t, Target::T1(_) | Target::AbsR(_)) && v < 0.0) {
            return Err(DesignError::BadTarget(format!(
                "{}={v}: expected a {} finite number",
                t.name(),
                if matches!(t, Target::R(_)) { "non-zero" } else { "positive" }
            )));
        }
    }
    Ok(())
}

/// Search the design of `gait` (other parameters at `base`) for `targets`,
/// varying `free` over their ranges with `points` scan points per parameter
/// (at least 16).
pub fn design(
    gait: &Model,
    base: &[f64],
    free: &[Free],
    targets: &[Target],
    points: usize,
) -> Result<DesignReport, DesignError> {
    design_with(gait, base, free, targets, points, None)
}

/// [`design`] on the periodic turns of the time-domain model with `periodic`'s
/// body (when given): the scan's branches are the periodic turns along the
/// averaged branches ([`crate::periodic_sweep`]), the targets are met by the
/// periodic turns' cycle means, and the refinement follows each periodic turn
/// from its bracket.
pub fn design_with(
    gait: &Model,
    base: &[f64],
    free: &[Free],
    targets: &[Target],
    points: usize,
    periodic: Option<&Setup>,
) -> Result<DesignReport, DesignError> {
    check_targets(targets)?;
    match (free.len(), targets.len()) {
        (1, 1) | (2, 1) | (2, 2) => {}
        (f, t) => {
            return Err(DesignError::Shape(format!(
                "{t} target(s) with {f} free parameter(s): give one target with one or two free parameters, or two \
                 targets with two"
            )))
        }
    }
    if targets.len() == 2 {
        let names: Vec<&str> = targets.iter().map(|t| t.name()).collect();
        if !(names.contains(&"T1") && (names.contains(&"R") || names.contains(&"|R|"))) {
            return Err(DesignError::Shape(format!(
                "two targets must be a radius and a period (R or |R|, and T1), got {}",
                names.join(" and ")
            )));
        }
    }
    if free.len() == 2 && free[0].index == free[1].index {
        return Err(DesignError::Shape("the two free parameters are the same".into()));
    }
    for f in free {
        if f.lo.is_nan() || f.hi.is_nan() || f.lo >= f.hi {
            return Err(DesignError::Shape(format!(
                "`{}`: empty range [{}, {}]",
                gait.parameters[f.index].name, f.lo, f.hi
            )));
        }
    }
    let n = points.max(16);
    let vary = |f: &Free, count: usize| Vary {
        key: gait.parameters[f.index].name.into(),
        index: f.index,
        start: f.lo,
        step: (f.hi - f.lo) / (count - 1) as f64,
        count,
        values: None,
    };
    let lines = if free.len() == 2 { (n / 4).max(16) } else { 1 };
    let mut varies = vec![vary(&free[0], n)];
    if free.len() == 2 {
        varies.push(vary(&free[1], lines));
    }
    let judge = Judge { gait, base, free, periodic };
    let scan = scan(&judge, &varies);
    let target = targets[0];
    let mut reachable: Option<(f64, f64)> = None;
    for r in scan.iter().filter(|r| r.turn.physical) {
        if let Some(q) = target.of(&r.turn) {
            reachable = Some(reachable.map_or((q, q), |(a, b)| (a.min(q), b.max(q))));
        }
    }
    // rows per scan line (y) and branch, in x order
    type Lines<'r> = std::collections::BTreeMap<u64, std::collections::BTreeMap<usize, Vec<&'r Scanned>>>;
    let mut by_line: Lines = Default::default();
    for r in &scan {
        by_line.entry(r.y.unwrap_or(0.0).to_bits()).or_default().entry(r.branch).or_default().push(r);
    }
    let mut per_line: Vec<(Option<f64>, Vec<Design>)> = Vec::new();
    let mut lines_sorted: Vec<(f64, &std::collections::BTreeMap<usize, Vec<&Scanned>>)> =
        by_line.iter().map(|(k, v)| (f64::from_bits(*k), v)).collect();
    lines_sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (y, branches) in lines_sorted {
        let y = (free.len() == 2).then_some(y);
        let mut found = Vec::new();
        for (&branch, rows) in branches {
            for w in rows.windows(2) {
                let (a, b) = (w[0], w[1]);
                // neighbours on the scan (a periodic branch may have gaps)
                if !(a.turn.physical && b.turn.physical) || b.k != a.k + 1 {
                    continue;
                }
                let (Some(ga), Some(gb)) = (target.residual(&a.turn), target.residual(&b.turn)) else { continue };
                if ga == 0.0 {
                    found.push(a.judged().design(point(a.x, y), branch, 0.0));
                    continue;
                }
                if ga.signum() == gb.signum() {
                    continue;
                }
                if let Some((x, t)) = bisect(&judge, y, a, b, target) {
                    if let Some(err) = target.residual(&t.turn).map(f64::abs).filter(|e| *e <= 1e-9) {
                        found.push(t.design(point(x, y), branch, err));
                    }
                }
            }
            // the last point of the branch on the target
            if let Some(last) = rows.last() {
                if last.turn.physical && target.residual(&last.turn) == Some(0.0) {
                    found.push(last.judged().design(point(last.x, y), branch, 0.0));
                }
            }
        }
        found.sort_by(|a, b| a.values[0].total_cmp(&b.values[0]));
        per_line.push((y, found));
    }
    let scanned = n * lines;
    if free.len() == 1 {
        let designs = per_line.into_iter().flat_map(|(_, d)| d).collect();
        return Ok(DesignReport { designs, curves: Vec::new(), reachable, scanned, excluded: Vec::new() });
    }
    // two free: link the crossings of consecutive lines (same branch, same order along it)
    let mut curves: Vec<Vec<Design>> = Vec::new();
    let mut open: Vec<((usize, usize), usize)> = Vec::new(); // ((branch, k-th crossing), curve index)
    for (_, designs) in &per_line {
        let mut next_open = Vec::new();
        let mut count: std::collections::BTreeMap<usize, usize> = Default::default();
        for d in designs {
            let k = count.entry(d.branch).or_default();
            let key = (d.branch, *k);
            *k += 1;
            let idx = match open.iter().find(|(kk, _)| *kk == key) {
                Some(&(_, c)) => c,
                None => {
                    curves.push(Vec::new());
                    curves.len() - 1
                }
            };
            curves[idx].push(d.clone());
            next_open.push((key, idx));
        }
        open = next_open;
    }
    if targets.len() == 1 {
        return Ok(DesignReport { designs: Vec::new(), curves, reachable, scanned, excluded: Vec::new() });
    }
    // two targets: along each curve of the first, where the second is met
    let second = targets[1];
    let mut designs = Vec::new();
    for c in &curves {
        for w in c.windows(2) {
            let (Some(ga), Some(gb)) = (second.residual(&w[0].turn), second.residual(&w[1].turn)) else { continue };
            if ga.signum() == gb.signum() && ga != 0.0 {
                continue;
            }
            let s = ga / (ga - gb);
            let guess: Vec<f64> = (0..2).map(|k| w[0].values[k] + s * (w[1].values[k] - w[0].values[k])).collect();
            let (r0, r1) = (w[0].averaged.unwrap_or(w[0].turn), w[1].averaged.unwrap_or(w[1].turn));
            let state = (r0.omega1 + s * (r1.omega1 - r0.omega1), r0.v + s * (r1.v - r0.v));
            if let Some(d) = newton2(&judge, targets, guess, state, w[0].periodic.clone(), w[0].branch) {
                if !designs.iter().any(|e: &Design| {
                    e.values.iter().zip(&d.values).all(|(a, b)| (a - b).abs() <= 1e-9 * (1.0 + b.abs()))
                }) {
                    designs.push(d);
                }
            }
        }
    }
    Ok(DesignReport { designs, curves, reachable, scanned, excluded: Vec::new() })
}

/// A bound on one of the gait's outputs ([`crate::gait::GaitSpec::outputs`], as the
/// fin's `shaft_torque_max`): a design must have it at most `max` (`--limit NAME=MAX`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Limit {
    /// The output's name.
    pub name: String,
    /// Its largest allowed value (the output's unit).
    pub max: f64,
}

impl Limit {
    /// The gait's output this limit bounds.
    pub fn output(&self, gait: &Model) -> Result<&'static OutputSpec, DesignError> {
        if !self.max.is_finite() {
            return Err(DesignError::BadTarget(format!("{}={}: expected a finite number", self.name, self.max)));
        }
        gait.gait.output(&self.name).ok_or_else(|| {
            let names: Vec<&str> = gait.gait.outputs.iter().map(|o| o.name).collect();
            DesignError::Shape(if names.is_empty() {
                format!("`{}`: the gait {} has no outputs to limit", self.name, gait.gait.name)
            } else {
                format!(
                    "`{}`: not an output of the gait {} (its outputs: {})",
                    self.name,
                    gait.gait.name,
                    names.join(", ")
                )
            })
        })
    }
}

/// The limited outputs at the free values `values` (other parameters at `base`),
/// and whether all are within their limits (`None`: an output is not defined there).
fn limited(
    gait: &Model,
    base: &[f64],
    free: &[Free],
    limits: &[(&'static OutputSpec, f64)],
    values: &[f64],
) -> Option<(BTreeMap<&'static str, f64>, bool)> {
    let mut v = base.to_vec();
    for (f, x) in free.iter().zip(values) {
        v[f.index] = *x;
    }
    let mut out = BTreeMap::new();
    let mut within = true;
    for (o, max) in limits {
        let y = (o.value)(gait.gait_values(&v))?;
        within &= y <= *max;
        out.insert(o.name, y);
    }
    Some((out, within))
}

/// Keep the designs of `report` whose gait outputs are within `limits`: each design
/// gets the limited outputs' values, and those over a limit (or where an output is
/// not defined) move to [`DesignReport::excluded`]; a curve is cut where its points
/// are excluded.
pub fn apply_limits(
    gait: &Model,
    base: &[f64],
    free: &[Free],
    mut report: DesignReport,
    limits: &[Limit],
) -> Result<DesignReport, DesignError> {
    if limits.is_empty() {
        return Ok(report);
    }
    let specs = limits.iter().map(|l| Ok((l.output(gait)?, l.max))).collect::<Result<Vec<_>, DesignError>>()?;
    let mut excluded = Vec::new();
    let mut keep = |mut d: Design| -> Option<Design> {
        let (outputs, within) = limited(gait, base, free, &specs, &d.values).unwrap_or_default();
        d.outputs = outputs;
        if within {
            Some(d)
        } else {
            excluded.push(d);
            None
        }
    };
    let designs = std::mem::take(&mut report.designs).into_iter().filter_map(&mut keep).collect();
    let mut curves = Vec::new();
    for c in std::mem::take(&mut report.curves) {
        let mut run = Vec::new();
        for d in c {
            match keep(d) {
                Some(d) => run.push(d),
                None if !run.is_empty() => curves.push(std::mem::take(&mut run)),
                None => {}
            }
        }
        if !run.is_empty() {
            curves.push(run);
        }
    }
    report.designs = designs;
    report.curves = curves;
    report.excluded = excluded;
    Ok(report)
}

fn point(x: f64, y: Option<f64>) -> Vec<f64> {
    let mut v = vec![x];
    v.extend(y);
    v
}

/// A row of the design's scan: the judged turn, the averaged root and (on the
/// periodic turns) the periodic turn, with its point's index along the line.
struct Scanned {
    x: f64,
    y: Option<f64>,
    k: usize,
    branch: usize,
    turn: Turn,
    root: Turn,
    periodic: Option<PeriodicTurn>,
}

impl Scanned {
    fn judged(&self) -> Judged {
        Judged { turn: self.turn, root: self.root, periodic: self.periodic.clone() }
    }
}

/// The scan of `varies`: every averaged branch, or the periodic turns along them
/// (rows without a periodic turn left out).
fn scan(judge: &Judge<'_>, varies: &[Vary]) -> Vec<Scanned> {
    let row = |r: &Row, turn: Turn, periodic: Option<PeriodicTurn>| Scanned {
        x: r.x,
        y: r.y,
        // (the design's scans are equispaced)
        k: ((r.x - varies[0].start) / varies[0].step).round() as usize,
        branch: r.branch,
        turn,
        root: r.turn,
        periodic,
    };
    match judge.periodic {
        None => {
            let mut c = sweep::Collected::default();
            // (the collecting observer cannot fail)
            let _ = sweep::run(judge.gait, judge.base, varies, &mut c);
            c.rows.iter().map(|r| row(r, r.turn, None)).collect()
        }
        Some(setup) => {
            #[derive(Default)]
            struct Keep(Vec<(Row, PeriodicTurn)>);
            impl crate::periodic_sweep::PeriodicObserver for Keep {
                fn row(&mut self, r: &Row, o: &crate::periodic::Outcome) -> std::io::Result<()> {
                    if let Ok(p) = o {
                        self.0.push((r.clone(), p.clone()));
                    }
                    Ok(())
                }
            }
            let mut keep = Keep::default();
            let _ = crate::periodic_sweep::run(judge.gait, judge.base, varies, setup, &mut keep);
            keep.0.into_iter().map(|(r, p)| row(&r, p.as_turn(&r.turn), Some(p))).collect()
        }
    }
}

/// Bisection on the branch between scan rows `a` and `b` (target residual of
/// opposite signs), following the branch by the nearest averaged root to the
/// interpolated state (and its periodic turn from the nearer bracket's).
fn bisect(judge: &Judge<'_>, y: Option<f64>, a: &Scanned, b: &Scanned, target: Target) -> Option<(f64, Judged)> {
    let (mut lo, mut hi) = (a.x, b.x);
    let (mut tlo, mut thi) = (a.judged(), b.judged());
    let mut glo = target.residual(&tlo.turn)?;
    let free = judge.free;
    for _ in 0..200 {
        let mid = (0.5 * (lo + hi)).clamp(free[0].lo, free[0].hi);
        if mid <= lo.min(hi) || mid >= lo.max(hi) {
            break;
        }
        let s = (mid - lo) / (hi - lo);
        let state =
            (tlo.root.omega1 + s * (thi.root.omega1 - tlo.root.omega1), tlo.root.v + s * (thi.root.v - tlo.root.v));
        let t = judge.at(&point(mid, y), state, tlo.periodic.as_ref())?;
        let g = target.residual(&t.turn)?;
        if g == 0.0 {
            return Some((mid, t));
        }
        if g.signum() == glo.signum() {
            lo = mid;
            tlo = t;
            glo = g;
        } else {
            hi = mid;
            thi = t;
        }
    }
    // the end nearer the target
    let (gl, gh) = (target.residual(&tlo.turn)?.abs(), target.residual(&thi.turn)?.abs());
    Some(if gl <= gh { (lo, tlo) } else { (hi, thi) })
}

/// Newton's method on both targets in both free parameters (central
/// differences), following the branch from the averaged state `state` (and the
/// periodic turn from `from`).
fn newton2(
    judge: &Judge<'_>,
    targets: &[Target],
    mut x: Vec<f64>,
    mut state: (f64, f64),
    mut from: Option<PeriodicTurn>,
    branch: usize,
) -> Option<Design> {
    let free = judge.free;
    let res = |t: &Turn| -> Option<[f64; 2]> { Some([targets[0].residual(t)?, targets[1].residual(t)?]) };
    for _ in 0..50 {
        let t = judge.at(&x, state, from.as_ref())?;
        let r = res(&t.turn)?;
        let err = r[0].abs().max(r[1].abs());
        // (the periodic turns' cycle means carry the beat map's accuracy)
        let tol = if judge.periodic.is_some() { 1e-9 } else { 1e-12 };
        if err <= tol {
            return Some(t.design(x, branch, err));
        }
        state = (t.root.omega1, t.root.v);
        from = t.periodic.clone();
        let mut j = [[0.0; 2]; 2];
        for k in 0..2 {
            let h = if judge.periodic.is_some() { 1e-5 } else { 1e-7 } * (free[k].hi - free[k].lo);
            let mut xp = x.clone();
            xp[k] += h;
            let mut xm = x.clone();
            xm[k] -= h;
            let (rp, rm) =
                (res(&judge.at(&xp, state, from.as_ref())?.turn)?, res(&judge.at(&xm, state, from.as_ref())?.turn)?);
            for i in 0..2 {
                j[i][k] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let dx = [(r[0] * j[1][1] - j[0][1] * r[1]) / det, (j[0][0] * r[1] - j[1][0] * r[0]) / det];
        for k in 0..2 {
            x[k] = (x[k] - dx[k]).clamp(free[k].lo, free[k].hi);
        }
    }
    let t = judge.at(&x, state, from.as_ref())?;
    let r = res(&t.turn)?;
    let err = r[0].abs().max(r[1].abs());
    (err <= 1e-9).then(|| t.design(x, branch, err))
}
