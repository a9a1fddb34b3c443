//! The best gait in one parameter: the value of a free parameter that gives the
//! fastest (smallest T1) or the tightest (smallest |R|) turn a fish settles into,
//! within limits on the gait's outputs (the fin's servo torque). Every forward,
//! stable, valid branch of the scan is searched: each interior minimum of the
//! objective along a branch is refined by golden-section search on that branch,
//! each place where a limit cuts a branch by bisection on the limit, and the ends
//! of the range and of the branches count too; the best of these candidates is
//! the optimum (method in `docs/calibration.md`).

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use super::{limited, scan, Design, DesignError, Free, Judge, Judged, Limit, Scanned};
use crate::gait::OutputSpec;
use crate::model::Model;
use crate::periodic::Setup;
use crate::sweep::Vary;
use crate::turns::Turn;

/// What to make smallest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The fastest turn: the smallest period T1.
    T1,
    /// The tightest turn: the smallest |R|.
    AbsR,
}

impl Objective {
    /// Its name as written on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Objective::T1 => "T1",
            Objective::AbsR => "|R|",
        }
    }

    /// The turn's value of it (`None`: straight swimming).
    pub fn of(self, t: &Turn) -> Option<f64> {
        match self {
            Objective::T1 => t.period,
            Objective::AbsR => t.radius.map(f64::abs),
        }
    }
}

/// Why a candidate is where it is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Where {
    /// An interior minimum of the objective along its branch.
    Minimum,
    /// Where the named limit cuts the branch (the limit is active).
    Limit(&'static str),
    /// An end of the searched range.
    RangeEnd,
    /// Where the branch stops being one a fish settles into (a fold, a change of
    /// stability, the beat's limit) — the last scan point before it.
    BranchEnd,
}

/// A candidate optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    /// The design there (with the limited outputs).
    pub design: Design,
    /// The objective's value.
    pub objective: f64,
    /// Why it is a candidate.
    pub at: Where,
}

/// What [`optimise`] found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimumReport {
    /// What was made smallest.
    pub objective: Objective,
    /// The best candidate (`None`: no turn a fish settles into within the limits).
    pub best: Option<Candidate>,
    /// Every candidate, best first.
    pub candidates: Vec<Candidate>,
    /// Gait points scanned.
    pub scanned: usize,
    /// Scan points whose turns settle but exceed a limit.
    pub over_limit: usize,
}

/// A point of the search along one branch.
struct Probe {
    x: f64,
    judged: Judged,
    q: f64,
}

/// The smallest `objective` over the turns a fish settles into, as the free
/// parameter `free` varies over its range (`points` scan points, at least 16),
/// the gait's outputs within `limits`, on the averaged roots or (with
/// `periodic`) the periodic turns.
pub fn optimise(
    gait: &Model,
    base: &[f64],
    free: Free,
    objective: Objective,
    limits: &[Limit],
    points: usize,
    periodic: Option<&Setup>,
) -> Result<OptimumReport, DesignError> {
    if free.lo.is_nan() || free.hi.is_nan() || free.lo >= free.hi {
        return Err(DesignError::Shape(format!(
            "`{}`: empty range [{}, {}]",
            gait.parameters[free.index].name, free.lo, free.hi
        )));
    }
    let specs = limits.iter().map(|l| Ok((l.output(gait)?, l.max))).collect::<Result<Vec<_>, DesignError>>()?;
    let n = points.max(16);
    let varies = [Vary {
        key: gait.parameters[free.index].name.into(),
        index: free.index,
        start: free.lo,
        step: (free.hi - free.lo) / (n - 1) as f64,
        count: n,
        values: None,
    }];
    let frees = [free];
    let judge = Judge { gait, base, free: &frees, periodic };
    let rows = scan(&judge, &varies);
    let within = |x: f64| limited(gait, base, &frees, &specs, &[x]).is_some_and(|(_, ok)| ok);
    let mut by: BTreeMap<usize, Vec<&Scanned>> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.turn.settles() && objective.of(&r.turn).is_some()) {
        by.entry(r.branch).or_default().push(r);
    }
    let mut over_limit = 0;
    let mut found: Vec<(f64, Judged, Where, usize)> = Vec::new();
    for (&branch, list) in &by {
        // (the gait's outputs may be costly, as the fin's response: in parallel)
        let feasible: Vec<bool> = list.par_iter().map(|r| within(r.x)).collect();
        over_limit += feasible.iter().filter(|f| !**f).count();
        let q = |r: &Scanned| objective.of(&r.turn).unwrap_or(f64::INFINITY);
        for (i, r) in list.iter().enumerate() {
            let prev = (i > 0 && list[i - 1].k + 1 == r.k).then(|| (list[i - 1], feasible[i - 1]));
            let next = list.get(i + 1).filter(|n| n.k == r.k + 1).map(|n| (*n, feasible[i + 1]));
            if !feasible[i] {
                continue;
            }
            // an interior minimum along the branch
            if let (Some((a, true)), Some((b, true))) = (prev, next) {
                if q(r) <= q(a) && q(r) <= q(b) && (q(r) < q(a) || q(r) < q(b)) {
                    if let Some(p) = golden(&judge, objective, a, r, b) {
                        found.push((p.x, p.judged, Where::Minimum, branch));
                    }
                }
            }
            // the ends of the feasible run
            for (neighbour, last_k) in [(prev, 0), (next, n - 1)] {
                match neighbour {
                    Some((_, true)) => {}
                    Some((o, false)) => {
                        if let Some((x, j, name)) = cut(&judge, &specs, r, o) {
                            found.push((x, j, Where::Limit(name), branch));
                        }
                    }
                    None => {
                        let at = if r.k == last_k { Where::RangeEnd } else { Where::BranchEnd };
                        found.push((r.x, r.judged(), at, branch));
                    }
                }
            }
        }
    }
    let mut candidates: Vec<Candidate> = found
        .into_iter()
        .filter_map(|(x, j, at, branch)| {
            let objective = objective.of(&j.turn)?;
            let mut design = j.design(vec![x], branch, 0.0);
            design.outputs = limited(gait, base, &frees, &specs, &[x]).map(|o| o.0).unwrap_or_default();
            Some(Candidate { design, objective, at })
        })
        .collect();
    candidates.sort_by(|a, b| a.objective.total_cmp(&b.objective));
    // the same place found twice (an end of the range that is also where a limit cuts)
    candidates.dedup_by(|a, b| {
        a.design.branch == b.design.branch
            && (a.design.values[0] - b.design.values[0]).abs() <= 1e-12 * (free.hi - free.lo)
    });
    Ok(OptimumReport { objective, best: candidates.first().cloned(), candidates, scanned: n, over_limit })
}

/// The judged turn at `x` on the branch through the probes `a` and `b`
/// (interpolating their averaged states; the periodic turn from the nearer).
fn between(judge: &Judge<'_>, a: &Probe, b: &Probe, x: f64) -> Option<Judged> {
    let s = (x - a.x) / (b.x - a.x);
    let (ra, rb) = (&a.judged.root, &b.judged.root);
    let state = (ra.omega1 + s * (rb.omega1 - ra.omega1), ra.v + s * (rb.v - ra.v));
    let from = if s <= 0.5 { &a.judged } else { &b.judged };
    judge.at(&[x], state, from.periodic.as_ref())
}

/// Golden-section search for the minimum of the objective on the branch through
/// the scan rows `a`, `m`, `b` (`m` the smallest), to 1e-10 of the bracket.
fn golden(judge: &Judge<'_>, objective: Objective, a: &Scanned, m: &Scanned, b: &Scanned) -> Option<Probe> {
    let probe = |r: &Scanned| Some(Probe { x: r.x, judged: r.judged(), q: objective.of(&r.turn)? });
    let (mut lo, mut mid, mut hi) = (probe(a)?, probe(m)?, probe(b)?);
    let ratio = 0.381_966_011_250_105_1; // 2 − φ
    let tol = 1e-10 * (hi.x - lo.x).abs();
    for _ in 0..200 {
        if (hi.x - lo.x).abs() <= tol {
            break;
        }
        // probe the larger side of the bracket
        let left = (mid.x - lo.x).abs() > (hi.x - mid.x).abs();
        let x = if left { mid.x - ratio * (mid.x - lo.x) } else { mid.x + ratio * (hi.x - mid.x) };
        let Some(judged) = (if left { between(judge, &lo, &mid, x) } else { between(judge, &mid, &hi, x) }) else {
            break;
        };
        let Some(q) = objective.of(&judged.turn).filter(|_| judged.turn.settles()) else {
            // the branch stops settling inside the bracket: the best point so far
            break;
        };
        let p = Probe { x, q, judged };
        if p.q < mid.q {
            if left {
                hi = mid;
            } else {
                lo = mid;
            }
            mid = p;
        } else if left {
            lo = p;
        } else {
            hi = p;
        }
    }
    Some(mid)
}

/// Where a limit cuts the branch between the scan rows `inside` (within every
/// limit) and `outside` (over one): the root of the largest relative excess over
/// the limits by the Illinois method (regula falsi that halves a stale end's value)
/// on the limited outputs alone, kept on the inside, to 1e-12 of the limit; then the
/// turn there, with the name of the limit that binds.
fn cut(
    judge: &Judge<'_>,
    limits: &[(&'static OutputSpec, f64)],
    inside: &Scanned,
    outside: &Scanned,
) -> Option<(f64, Judged, &'static str)> {
    // the largest relative excess over the limits and the limit it is of
    let excess = |x: f64| -> Option<(f64, &'static str)> {
        let v = judge.at_values(&[x]);
        let mut worst: Option<(f64, &'static str)> = None;
        for (o, max) in limits {
            let y = (o.value)(judge.gait.gait_values(&v))?;
            let e = (y - max) / max.abs().max(f64::MIN_POSITIVE);
            if worst.is_none_or(|w| e > w.0) {
                worst = Some((e, o.name));
            }
        }
        worst
    };
    let (mut a, mut b) = (inside.x, outside.x);
    let (mut fa, _) = excess(a)?;
    let (mut fb, mut name) = excess(b)?;
    if fa > 0.0 || fb <= 0.0 {
        return None;
    }
    // (`fa`, `fb` the weighted ends of the secant, `ea` the excess itself at `a`)
    let mut ea = fa;
    let mut side = 0;
    for _ in 0..100 {
        if ea >= -1e-12 || (b - a).abs() <= 1e-14 * a.abs().max(b.abs()) {
            break;
        }
        let x = b - fb * (b - a) / (fb - fa);
        let x = if x.is_finite() && (x - a) * (x - b) < 0.0 { x } else { 0.5 * (a + b) };
        let (fx, n) = excess(x)?;
        if fx <= 0.0 {
            (a, fa, ea) = (x, fx, fx);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb, name) = (x, fx, n);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    let pa = Probe { x: inside.x, judged: inside.judged(), q: 0.0 };
    let pb = Probe { x: outside.x, judged: outside.judged(), q: 0.0 };
    let judged = between(judge, &pa, &pb, a)?;
    judged.turn.settles().then_some((a, judged, name))
}
