//! Inverse design: every gait that gives a wanted steady turn. With one free
//! parameter, every value in its range where a forward-swimming branch has the
//! target radius or period; with two free parameters and one target, every
//! curve segment of such values; with two free parameters and two targets
//! (R and T1), every point. Found by scanning the range with branch tracking
//! (`sweep`), bracketing every sign change of (turn − target) along each
//! forward branch, and refining by bisection on that branch — not one local
//! answer. Method in `docs/calibration.md`.

use serde::Serialize;

use crate::model::Model;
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
    /// The steady turn there.
    pub turn: Turn,
    /// Branch id of the scan (the same id is the same branch).
    pub branch: usize,
    /// Largest relative difference of the turn from the targets.
    pub error: f64,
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
    let mut scan = sweep::Collected::default();
    // (the collecting observer cannot fail)
    let _ = sweep::run(gait, base, &varies, &mut scan);
    let target = targets[0];
    let mut reachable: Option<(f64, f64)> = None;
    for r in scan.rows.iter().filter(|r| r.turn.physical) {
        if let Some(q) = target.of(&r.turn) {
            reachable = Some(reachable.map_or((q, q), |(a, b)| (a.min(q), b.max(q))));
        }
    }
    // rows per scan line (y) and branch, in x order
    let mut by_line: std::collections::BTreeMap<u64, std::collections::BTreeMap<usize, Vec<&Row>>> = Default::default();
    for r in &scan.rows {
        by_line.entry(r.y.unwrap_or(0.0).to_bits()).or_default().entry(r.branch).or_default().push(r);
    }
    let mut per_line: Vec<(Option<f64>, Vec<Design>)> = Vec::new();
    let mut lines_sorted: Vec<(f64, &std::collections::BTreeMap<usize, Vec<&Row>>)> =
        by_line.iter().map(|(k, v)| (f64::from_bits(*k), v)).collect();
    lines_sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (y, branches) in lines_sorted {
        let y = (free.len() == 2).then_some(y);
        let mut found = Vec::new();
        for (&branch, rows) in branches {
            for w in rows.windows(2) {
                let (a, b) = (w[0], w[1]);
                if !(a.turn.physical && b.turn.physical) {
                    continue;
                }
                let (Some(ga), Some(gb)) = (target.residual(&a.turn), target.residual(&b.turn)) else { continue };
                if ga == 0.0 {
                    found.push(Design { values: point(a.x, y), turn: a.turn, branch, error: 0.0 });
                    continue;
                }
                if ga.signum() == gb.signum() {
                    continue;
                }
                if let Some((x, t)) = bisect(gait, base, free, y, a, b, target) {
                    if let Some(err) = target.residual(&t).map(f64::abs).filter(|e| *e <= 1e-9) {
                        found.push(Design { values: point(x, y), turn: t, branch, error: err });
                    }
                }
            }
            // the last point of the branch on the target
            if let Some(last) = rows.last() {
                if last.turn.physical && target.residual(&last.turn) == Some(0.0) {
                    found.push(Design { values: point(last.x, y), turn: last.turn, branch, error: 0.0 });
                }
            }
        }
        found.sort_by(|a, b| a.values[0].total_cmp(&b.values[0]));
        per_line.push((y, found));
    }
    let scanned = n * lines;
    if free.len() == 1 {
        let designs = per_line.into_iter().flat_map(|(_, d)| d).collect();
        return Ok(DesignReport { designs, curves: Vec::new(), reachable, scanned });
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
        return Ok(DesignReport { designs: Vec::new(), curves, reachable, scanned });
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
            let state = (
                w[0].turn.omega1 + s * (w[1].turn.omega1 - w[0].turn.omega1),
                w[0].turn.v + s * (w[1].turn.v - w[0].turn.v),
            );
            if let Some(d) = newton2(gait, base, free, targets, guess, state, w[0].branch) {
                if !designs.iter().any(|e: &Design| {
                    e.values.iter().zip(&d.values).all(|(a, b)| (a - b).abs() <= 1e-9 * (1.0 + b.abs()))
                }) {
                    designs.push(d);
                }
            }
        }
    }
    Ok(DesignReport { designs, curves, reachable, scanned })
}

fn point(x: f64, y: Option<f64>) -> Vec<f64> {
    let mut v = vec![x];
    v.extend(y);
    v
}

/// The forward root at the free values nearest (relatively) to the state `(ω1, v)`.
fn nearest_at(gait: &Model, base: &[f64], free: &[Free], values: &[f64], state: (f64, f64)) -> Option<Turn> {
    let mut v = base.to_vec();
    for (f, x) in free.iter().zip(values) {
        v[f.index] = *x;
    }
    let rep = gait.turns(&v).ok()?;
    let d = |t: &Turn| {
        ((t.omega1 - state.0) / state.0.abs().max(1e-12)).powi(2) + ((t.v - state.1) / state.1.abs().max(1e-12)).powi(2)
    };
    rep.roots.iter().filter(|t| t.physical).min_by(|a, b| d(a).total_cmp(&d(b))).copied()
}

/// Bisection on the branch between scan rows `a` and `b` (target residual of
/// opposite signs), following the branch by the nearest root to the
/// interpolated state.
fn bisect(
    gait: &Model,
    base: &[f64],
    free: &[Free],
    y: Option<f64>,
    a: &Row,
    b: &Row,
    target: Target,
) -> Option<(f64, Turn)> {
    let (mut lo, mut hi) = (a.x, b.x);
    let (mut tlo, mut thi) = (a.turn, b.turn);
    let mut glo = target.residual(&tlo)?;
    for _ in 0..200 {
        let mid = (0.5 * (lo + hi)).clamp(free[0].lo, free[0].hi);
        if mid <= lo.min(hi) || mid >= lo.max(hi) {
            break;
        }
        let s = (mid - lo) / (hi - lo);
        let state = (tlo.omega1 + s * (thi.omega1 - tlo.omega1), tlo.v + s * (thi.v - tlo.v));
        let t = nearest_at(gait, base, free, &point(mid, y), state)?;
        let g = target.residual(&t)?;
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
    let (gl, gh) = (target.residual(&tlo)?.abs(), target.residual(&thi)?.abs());
    Some(if gl <= gh { (lo, tlo) } else { (hi, thi) })
}

/// Newton's method on both targets in both free parameters (central
/// differences), following the branch from `state`.
fn newton2(
    gait: &Model,
    base: &[f64],
    free: &[Free],
    targets: &[Target],
    mut x: Vec<f64>,
    mut state: (f64, f64),
    branch: usize,
) -> Option<Design> {
    let res = |t: &Turn| -> Option<[f64; 2]> { Some([targets[0].residual(t)?, targets[1].residual(t)?]) };
    for _ in 0..50 {
        let t = nearest_at(gait, base, free, &x, state)?;
        let r = res(&t)?;
        let err = r[0].abs().max(r[1].abs());
        if err <= 1e-12 {
            return Some(Design { values: x, turn: t, branch, error: err });
        }
        state = (t.omega1, t.v);
        let mut j = [[0.0; 2]; 2];
        for k in 0..2 {
            let h = 1e-7 * (free[k].hi - free[k].lo);
            let mut xp = x.clone();
            xp[k] += h;
            let mut xm = x.clone();
            xm[k] -= h;
            let (rp, rm) =
                (res(&nearest_at(gait, base, free, &xp, state)?)?, res(&nearest_at(gait, base, free, &xm, state)?)?);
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
    let t = nearest_at(gait, base, free, &x, state)?;
    let r = res(&t)?;
    let err = r[0].abs().max(r[1].abs());
    (err <= 1e-9).then_some(Design { values: x, turn: t, branch, error: err })
}
