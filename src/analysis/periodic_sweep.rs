//! Periodic turns along the branches of a sweep ([`crate::sweep`]): each row's
//! averaged root gets the periodic turn of the time-domain model
//! ([`crate::periodic`]), continued along the swept parameter from the same
//! branch's periodic turn at the point before (Newton's method from its start),
//! and in the body's inertia from the root where a branch starts, where that
//! fails, or where a bifurcation between the two points makes the neighbour's
//! branch doubtful ([`crate::periodic::Exact::follow`]).
//!
//! Rows are buffered a line at a time (the whole sweep for one `--vary`), the
//! branches of a line continued in parallel, each along its own points, and the
//! rows released in the averaged sweep's order.

use rayon::prelude::*;

use crate::model::Model;
use crate::periodic::{Exact, Outcome, Setup};
use crate::sweep::{self, Fold, Observer, Row, Vary, CONTINUATION_GUARD};

/// What a periodic sweep reports: every row with its periodic outcome, in the
/// averaged sweep's order, and its folds and uncertified points.
pub trait PeriodicObserver {
    /// A finished row and its periodic turn (or why it has none).
    fn row(&mut self, row: &Row, periodic: &Outcome) -> std::io::Result<()>;
    /// A fold of an averaged branch.
    fn fold(&mut self, _fold: &Fold) {}
    /// A point whose averaged roots could not be certified complete.
    fn uncertified(&mut self, _x: f64, _y: Option<f64>) {}
    /// Points of the averaged sweep done so far.
    fn progress(&mut self, _done: u64) -> std::io::Result<()> {
        Ok(())
    }
}

/// The periodic turns of the rows of one line (one value of the second swept
/// parameter), in their order: each branch continued along its points.
pub fn line_outcomes(model: &Model, base: &[f64], varies: &[Vary], setup: &Setup, rows: &[Row]) -> Vec<Outcome> {
    // the rows of each branch, in order along the line
    let mut branches: Vec<(usize, Vec<usize>)> = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        match branches.iter_mut().find(|(id, _)| *id == r.branch) {
            Some((_, ks)) => ks.push(k),
            None => branches.push((r.branch, vec![k])),
        }
    }
    let done: Vec<Vec<(usize, Outcome)>> = branches
        .par_iter()
        .map(|(_, ks)| {
            let mut values = base.to_vec();
            let mut last: Option<crate::periodic::PeriodicTurn> = None;
            ks.iter()
                .map(|&k| {
                    let r = &rows[k];
                    values[varies[0].index] = r.x;
                    if let (Some(y), Some(v)) = (r.y, varies.get(1)) {
                        values[v.index] = y;
                    }
                    let outcome = match Exact::new(model, &values, setup) {
                        Ok(exact) => exact.follow(&r.turn, r.branch, last.as_ref(), CONTINUATION_GUARD, &setup.options),
                        // (the setup was checked at the sweep's base point; a swept body
                        // parameter outside its range is refused before the sweep)
                        Err(_) => Err(crate::periodic::Failure::Singular),
                    };
                    last = outcome.as_ref().ok().cloned();
                    (k, outcome)
                })
                .collect()
        })
        .collect();
    let mut out: Vec<Option<Outcome>> = vec![None; rows.len()];
    for (k, o) in done.into_iter().flatten() {
        out[k] = Some(o);
    }
    out.into_iter().map(|o| o.expect("every row continued")).collect()
}

/// Run a sweep with the periodic turn of every row ([`sweep::run`] for the
/// averaged roots and branches).
pub fn run(
    model: &Model,
    base: &[f64],
    varies: &[Vary],
    setup: &Setup,
    observer: &mut impl PeriodicObserver,
) -> std::io::Result<()> {
    struct Lines<'a, O: PeriodicObserver> {
        model: &'a Model,
        base: &'a [f64],
        varies: &'a [Vary],
        setup: &'a Setup,
        inner: &'a mut O,
        line: Vec<Row>,
    }
    impl<O: PeriodicObserver> Lines<'_, O> {
        fn flush(&mut self) -> std::io::Result<()> {
            let outcomes = line_outcomes(self.model, self.base, self.varies, self.setup, &self.line);
            for (r, o) in self.line.iter().zip(&outcomes) {
                self.inner.row(r, o)?;
            }
            self.line.clear();
            Ok(())
        }
    }
    impl<O: PeriodicObserver> Observer for Lines<'_, O> {
        fn row(&mut self, row: &Row) -> std::io::Result<()> {
            if self.line.first().is_some_and(|r| r.y != row.y) {
                self.flush()?;
            }
            self.line.push(row.clone());
            Ok(())
        }
        fn fold(&mut self, fold: &Fold) {
            self.inner.fold(fold);
        }
        fn uncertified(&mut self, x: f64, y: Option<f64>) {
            self.inner.uncertified(x, y);
        }
        fn progress(&mut self, done: u64) -> std::io::Result<()> {
            self.inner.progress(done)
        }
    }
    let mut lines = Lines { model, base, varies, setup, inner: observer, line: Vec::new() };
    sweep::run(model, base, varies, &mut lines)?;
    lines.flush()
}

/// The CSV columns a periodic sweep adds (after the averaged ones).
pub fn csv_header(planar: bool) -> &'static str {
    if planar {
        ",periodic_omega1,periodic_v,periodic_R,periodic_T1,periodic_stability,periodic_multiplier,periodic_pp_omega1,periodic_reason,periodic_u,periodic_beta"
    } else {
        ",periodic_omega1,periodic_v,periodic_R,periodic_T1,periodic_stability,periodic_multiplier,periodic_pp_omega1,periodic_reason"
    }
}

/// The CSV fields of one outcome for [`csv_header`] (empty where there is no
/// periodic turn; the reason then).
pub fn csv_fields(o: &Outcome, planar: bool) -> String {
    let f = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x}"));
    match o {
        Ok(p) => {
            let mu = p.multipliers.first().map(|m| m[0].hypot(m[1]));
            let mut s = format!(
                ",{},{},{},{},{},{},{},",
                p.omega1,
                p.v,
                f(p.radius),
                f(p.period),
                p.stability.as_str(),
                f(mu),
                p.pp_omega1
            );
            if planar {
                s.push_str(&format!(",{},{}", f(p.u), f(p.beta)));
            }
            s
        }
        Err(e) => {
            let mut s = format!(",,,,,,,,{e}");
            if planar {
                s.push_str(",,");
            }
            s
        }
    }
}
