//! Parameter sweeps: every real steady turn at every point of a 1-D range or
//! 2-D grid, with roots tracked into branches along the first swept parameter.
//!
//! Points are solved in parallel chunks (rayon) and tracked and emitted in
//! order, so the output does not depend on the number of threads and memory
//! stays constant however long the sweep. Tracking a chunk overlaps with
//! solving the next, so the serial part does not limit the speed-up.

use rayon::prelude::*;

use crate::gait::{parse_value, ParamError};
use crate::model::Model;
use crate::turns::Turn;

/// One swept parameter: its index in the gait's parameter vector and its
/// equispaced values `start + k·step`, `k < count` (generated on the fly, so a
/// sweep of any length needs constant memory).
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Parameter name.
    pub key: String,
    /// Index into the parameter vector.
    pub index: usize,
    /// First value (SI).
    pub start: f64,
    /// Step (SI, positive).
    pub step: f64,
    /// Number of values.
    pub count: usize,
    /// Explicit values (any order, any spacing) instead of `start + k·step`;
    /// `count` is then their number.
    pub values: Option<std::sync::Arc<[f64]>>,
}

impl Vary {
    /// A sweep over explicit `values` of parameter `index` (named `key`).
    pub fn list(key: &str, index: usize, values: Vec<f64>) -> Vary {
        let count = values.len();
        Vary {
            key: key.into(),
            index,
            start: values.first().copied().unwrap_or(0.0),
            step: 0.0,
            count,
            values: Some(values.into()),
        }
    }

    /// The `k`-th value.
    pub fn value(&self, k: usize) -> f64 {
        match &self.values {
            Some(v) => v[k],
            None => self.start + self.step * k as f64,
        }
    }
}

/// Largest number of points of one swept parameter.
pub const MAX_STEPS: usize = 100_000_000;

/// Parse `START:STOP:STEP` (each number with an optional `deg`/`rad` suffix) into
/// `(start, step, count)`, at most `most` points.
pub fn parse_range(range: &str, most: usize) -> Result<(f64, f64, usize), String> {
    let parts: Vec<&str> = range.split(':').collect();
    if parts.len() != 3 {
        return Err("expected START:STOP:STEP, for example theta_b=0deg:40deg:1deg".into());
    }
    let (start, stop, step) = (parse_value(parts[0])?, parse_value(parts[1])?, parse_value(parts[2])?);
    if step.is_nan() || step <= 0.0 {
        return Err(format!("the step must be positive, got {step}"));
    }
    if stop < start {
        return Err(format!("STOP ({stop}) is below START ({start})"));
    }
    let n = ((stop - start) / step + 1e-9).floor() + 1.0;
    if n > most as f64 {
        return Err(format!("{n} steps is more than the {most} allowed"));
    }
    Ok((start, step, n as usize))
}

/// Parse `KEY=START:STOP:STEP` (each number with an optional `deg`/`rad` suffix);
/// `KEY` any parameter of the model, the planar body's included.
pub fn parse_vary(g: &Model, text: &str) -> Result<Vary, ParamError> {
    let (key, range) = text.split_once('=').ok_or_else(|| ParamError::NotKeyValue { text: text.into() })?;
    let key = key.trim();
    let index = g.require(key)?;
    let (start, step, count) =
        parse_range(range, MAX_STEPS).map_err(|message| ParamError::BadNumber { key: text.to_string(), message })?;
    let vary = Vary { key: key.into(), index, start, step, count, values: None };
    for x in [vary.value(0), vary.value(vary.count - 1)] {
        g.check(index, x)?;
    }
    Ok(vary)
}

/// One output row: a root at a sweep point, with its branch.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Value of the first swept parameter.
    pub x: f64,
    /// Value of the second swept parameter, for a 2-D grid.
    pub y: Option<f64>,
    /// Branch id: a branch is followed along the first swept parameter and, in a
    /// 2-D grid, carried from the first point of one line to the first point of
    /// the next (so that a branch keeps its id across the grid where it spans it).
    pub branch: usize,
    /// The steady turn.
    pub turn: Turn,
    /// `appears` on the first point of a branch that starts inside the range,
    /// `vanishes` on the last point of one that ends inside it (a fold).
    pub event: Option<&'static str>,
    /// Whether the roots at this point are certified complete (see
    /// [`crate::turns::Report::certified`]).
    pub certified: bool,
}

/// What a sweep reports, in order: implemented by the CLI's writers, the paper
/// studies and the Python binding.
pub trait Observer {
    /// A finished row (rows are released one point late, once the branch
    /// continuation is known).
    fn row(&mut self, row: &Row) -> std::io::Result<()>;
    /// A fold: a branch appears or vanishes.
    fn fold(&mut self, _fold: &Fold) {}
    /// A point whose roots could not be certified complete (it may have no row).
    fn uncertified(&mut self, _x: f64, _y: Option<f64>) {}
    /// The number of points done so far; an error stops the sweep (an interrupt).
    fn progress(&mut self, _done: u64) -> std::io::Result<()> {
        Ok(())
    }
}

/// A fold: a branch that appears or vanishes between two sweep points.
#[derive(Debug, Clone, PartialEq)]
pub struct Fold {
    /// Branch id.
    pub branch: usize,
    /// `appears` or `vanishes`.
    pub kind: &'static str,
    /// Estimated parameter value (midpoint of the two points around it).
    pub at: f64,
    /// Second parameter, for a 2-D grid.
    pub y: Option<f64>,
}

/// Largest relative distance for continuing a branch (the step-size guard).
pub const CONTINUATION_GUARD: f64 = 0.6;

/// A root's state `(ω1, v, u)` (`u = 0` without sideslip).
type State = [f64; 3];

fn state(t: &Turn) -> State {
    [t.omega1, t.v, t.planar.map_or(0.0, |p| p.u)]
}

struct Branch {
    id: usize,
    last: State,
    prev: Option<State>,
    rows_pending: Option<Row>,
}

/// Relative distance between two `(ω1, v, u)` states; `floor` keeps it meaningful
/// near zero (the largest magnitude among the roots compared).
fn distance(a: State, b: State, floor: State) -> f64 {
    let d = |k: usize| (a[k] - b[k]).abs() / (a[k].abs() + b[k].abs() + floor[k] + 1e-300);
    d(0).max(d(1)).max(d(2))
}

/// A sweep point as the tracker sees it.
#[derive(Clone, Copy)]
struct Point {
    x: f64,
    prev_x: Option<f64>,
    y: Option<f64>,
    certified: bool,
}

/// Rows and folds finished at a point (buffers reused from point to point).
#[derive(Default)]
struct Out {
    rows: Vec<Row>,
    folds: Vec<Fold>,
}

/// Tracks roots along one line of a sweep. The work buffers are kept between
/// points (tracking runs serially, beside the parallel solving, so it must be cheap).
struct Tracker {
    branches: Vec<Branch>,
    first: bool,
    pred: Vec<State>,
    pairs: Vec<(f64, usize, usize)>,
    branch_of: Vec<Option<usize>>,
    taken: Vec<bool>,
    new_index: Vec<usize>,
    next: Vec<Branch>,
}

impl Tracker {
    /// A tracker for a new line; `seeds` are the branches `(id, state)` at the first
    /// point of the previous line, which roots at this line's first point continue.
    fn new(seeds: &[(usize, State)]) -> Self {
        Tracker {
            branches: seeds.iter().map(|&(id, last)| Branch { id, last, prev: None, rows_pending: None }).collect(),
            first: true,
            pred: Vec::new(),
            pairs: Vec::new(),
            branch_of: Vec::new(),
            taken: Vec::new(),
            new_index: Vec::new(),
            next: Vec::new(),
        }
    }

    /// Assign the roots at `x` to branches; appends the rows finished here (in
    /// branch order) and the folds to `out`.
    fn step(&mut self, at: Point, turns: &[Turn], next_id: &mut usize, out: &mut Out) {
        let Point { x, prev_x, y, certified } = at;
        let Out { rows, folds } = out;
        let first_row = rows.len();
        // predicted states by linear extrapolation
        self.pred.clear();
        self.pred.extend(self.branches.iter().map(|b| match b.prev {
            Some(p) => std::array::from_fn(|k| 2.0 * b.last[k] - p[k]),
            None => b.last,
        }));
        let mut floor = [0.0f64; 3];
        for st in self.branches.iter().map(|b| b.last).chain(turns.iter().map(state)) {
            floor = std::array::from_fn(|k| floor[k].max(st[k].abs()));
        }
        self.pairs.clear();
        for (bi, p) in self.pred.iter().enumerate() {
            for (ri, t) in turns.iter().enumerate() {
                let here = state(t);
                let d = distance(*p, here, floor).min(distance(self.branches[bi].last, here, floor));
                if d <= CONTINUATION_GUARD {
                    self.pairs.push((d, bi, ri));
                }
            }
        }
        self.pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        self.branch_of.clear();
        self.branch_of.resize(turns.len(), None);
        self.taken.clear();
        self.taken.resize(self.branches.len(), false);
        for &(_, bi, ri) in &self.pairs {
            if !self.taken[bi] && self.branch_of[ri].is_none() {
                self.taken[bi] = true;
                self.branch_of[ri] = Some(bi);
            }
        }
        // branches without a root here end: flush their pending row as `vanishes`;
        // matched branches continue, and their pending row is now final
        self.new_index.clear();
        self.next.clear();
        for (bi, mut b) in self.branches.drain(..).enumerate() {
            self.new_index.push(self.next.len());
            if self.taken[bi] {
                if let Some(r) = b.rows_pending.take() {
                    rows.push(r);
                }
                self.next.push(b);
            } else if !self.first {
                if let Some(mut r) = b.rows_pending.take() {
                    r.event = Some("vanishes");
                    rows.push(r);
                }
                let at = prev_x.map_or(x, |p| 0.5 * (p + x));
                folds.push(Fold { branch: b.id, kind: "vanishes", at, y });
            }
            // (a seed from the previous line that no root here continues just ends)
        }
        for (ri, t) in turns.iter().enumerate() {
            let state = state(t);
            match self.branch_of[ri] {
                Some(bi) => {
                    let b = &mut self.next[self.new_index[bi]];
                    // a seed's state is from the previous line, not a step along x:
                    // no extrapolation from it
                    b.prev = if self.first { None } else { Some(b.last) };
                    b.last = state;
                    b.rows_pending = Some(Row { x, y, branch: b.id, turn: *t, event: None, certified });
                }
                None => {
                    let id = *next_id;
                    *next_id += 1;
                    let event = if self.first { None } else { Some("appears") };
                    if !self.first {
                        let at = prev_x.map_or(x, |p| 0.5 * (p + x));
                        folds.push(Fold { branch: id, kind: "appears", at, y });
                    }
                    self.next.push(Branch {
                        id,
                        last: state,
                        prev: None,
                        rows_pending: Some(Row { x, y, branch: id, turn: *t, event, certified }),
                    });
                }
            }
        }
        self.next.sort_by_key(|b| b.id);
        std::mem::swap(&mut self.branches, &mut self.next);
        self.first = false;
        rows[first_row..].sort_by_key(|r| r.branch);
    }

    /// The branches and their states: after the first point, the seeds of the next line.
    fn states(&self) -> Vec<(usize, State)> {
        self.branches.iter().map(|b| (b.id, b.last)).collect()
    }

    /// End of the line: flush pending rows.
    fn finish(&mut self) -> Vec<Row> {
        let mut rows: Vec<Row> = self.branches.iter_mut().filter_map(|b| b.rows_pending.take()).collect();
        rows.sort_by_key(|r| r.branch);
        self.branches.clear();
        rows
    }
}

/// An [`Observer`] that keeps everything in memory.
#[derive(Debug, Clone, Default)]
pub struct Collected {
    /// Every row, in order.
    pub rows: Vec<Row>,
    /// Every fold.
    pub folds: Vec<Fold>,
    /// The points `(x, y)` whose roots are not certified complete.
    pub uncertified: Vec<(f64, Option<f64>)>,
}

impl Observer for Collected {
    fn row(&mut self, row: &Row) -> std::io::Result<()> {
        self.rows.push(row.clone());
        Ok(())
    }
    fn fold(&mut self, fold: &Fold) {
        self.folds.push(fold.clone());
    }
    fn uncertified(&mut self, x: f64, y: Option<f64>) {
        self.uncertified.push((x, y));
    }
}

/// Run a sweep of `gait` around `base` values, reporting rows, folds, uncertified
/// points and progress to `observer`, in order. Roots are computed in parallel
/// chunks, and each chunk is tracked and reported (on the calling thread) while the
/// next one is being solved (in the current rayon pool).
pub fn run(model: &Model, base: &[f64], varies: &[Vary], observer: &mut impl Observer) -> std::io::Result<()> {
    let first = &varies[0];
    let ys: Vec<Option<f64>> = match varies.get(1) {
        Some(v) => (0..v.count).map(|k| Some(v.value(k))).collect(),
        None => vec![None],
    };
    let mut next_id = 0usize;
    let mut done = 0u64;
    // points per chunk: large enough that the pool's threads rarely sleep and wake
    // between chunks (2048: 1.51x on 2 cores, 16384: 1.73x, measured over 10^6 points),
    // small enough to keep memory flat (a few MB of roots in flight)
    const CHUNK: usize = 16384;
    // the roots at each point of a chunk, and whether they are certified complete
    type Solved = Vec<(Vec<Turn>, bool)>;
    let solve_chunk = |xs: &[f64], y: Option<f64>| -> Solved {
        // one parameter vector per rayon job, not per point
        xs.par_iter()
            .map_init(
                || base.to_vec(),
                |v, &x| {
                    v[first.index] = x;
                    if let (Some(yv), Some(second)) = (y, varies.get(1)) {
                        v[second.index] = yv;
                    }
                    // (finite coefficients: the solver's only error cannot occur)
                    model.turns(v).map_or((Vec::new(), false), |r| (r.roots, r.certified))
                },
            )
            .collect()
    };
    let mut out = Out::default();
    let mut seeds = Vec::new();
    for y in ys {
        let mut tracker = Tracker::new(&seeds);
        let mut prev_x = None;
        // the chunk solved last round, waiting to be tracked
        let mut pending: Option<(Vec<f64>, Solved)> = None;
        let mut chunk_starts = (0..first.count).step_by(CHUNK);
        loop {
            let next_chunk: Option<Vec<f64>> = chunk_starts
                .next()
                .map(|start| (start..(start + CHUNK).min(first.count)).map(|k| first.value(k)).collect());
            if next_chunk.is_none() && pending.is_none() {
                break;
            }
            let mut solved: Solved = Vec::new();
            let mut tracked: std::io::Result<()> = Ok(());
            rayon::in_place_scope(|scope| {
                if let Some(xs) = &next_chunk {
                    let solved = &mut solved;
                    let solve_chunk = &solve_chunk;
                    scope.spawn(move |_| *solved = solve_chunk(xs, y));
                }
                if let Some((xs, points)) = pending.take() {
                    tracked = (|| {
                        for (&x, (turns, certified)) in xs.iter().zip(&points) {
                            out.rows.clear();
                            out.folds.clear();
                            let first_point = prev_x.is_none();
                            let at = Point { x, prev_x, y, certified: *certified };
                            tracker.step(at, turns, &mut next_id, &mut out);
                            if first_point {
                                seeds = tracker.states();
                            }
                            for r in &out.rows {
                                observer.row(r)?;
                            }
                            out.folds.iter().for_each(|f| observer.fold(f));
                            if !certified {
                                observer.uncertified(x, y);
                            }
                            prev_x = Some(x);
                        }
                        done += xs.len() as u64;
                        observer.progress(done)
                    })();
                }
            });
            tracked?;
            pending = next_chunk.map(|xs| (xs, solved));
        }
        for r in tracker.finish() {
            observer.row(&r)?;
        }
    }
    Ok(())
}

/// CSV header for a sweep; `planar`: the planar body's columns `u,beta,speed` at the end.
pub fn csv_header(varies: &[Vary], planar: bool) -> String {
    let mut h = varies[0].key.clone();
    if let Some(v) = varies.get(1) {
        h.push(',');
        h.push_str(&v.key);
    }
    h.push_str(",branch,omega1,v,R,T1,physical,direction,stability,residual,certified,beat_ratio,valid,event");
    if planar {
        h.push_str(",u,beta,speed");
    }
    h
}

/// One CSV line for a row (SI units; empty fields for R and T1 when straight).
pub fn csv_line(r: &Row) -> String {
    let mut s = String::with_capacity(160);
    CsvWriter::default().push(&mut s, r);
    s
}

/// Formats CSV lines of rows: every float in its shortest round-trip form
/// (`zmij`, Schubfach: parsing it back gives the same f64), the point's parameter values
/// formatted once per point rather than once per row.
#[derive(Default)]
pub struct CsvWriter {
    float: zmij::Buffer,
    x: Option<(u64, String)>,
    y: Option<(u64, String)>,
}

impl CsvWriter {
    /// Append the CSV line of `r` (no newline) to `out`.
    ///
    /// Every label is pushed as a literal of its own length (a `match` per field), so
    /// the compiler copies it inline; only the floats' texts are copies of variable
    /// length (a call to `memcpy` each, which dominated the labels' cost).
    pub fn push(&mut self, out: &mut String, r: &Row) {
        use crate::turns::{Direction as D, Stability as S};
        let cached = |slot: &mut Option<(u64, String)>, float: &mut zmij::Buffer, v: f64| match slot {
            Some((bits, _)) if *bits == v.to_bits() => {}
            Some((bits, text)) => {
                *bits = v.to_bits();
                text.clear();
                text.push_str(float.format(v));
            }
            None => *slot = Some((v.to_bits(), float.format(v).to_owned())),
        };
        cached(&mut self.x, &mut self.float, r.x);
        out.push_str(self.x.as_ref().map_or("", |c| c.1.as_str()));
        if let Some(y) = r.y {
            cached(&mut self.y, &mut self.float, y);
            out.push(',');
            out.push_str(self.y.as_ref().map_or("", |c| c.1.as_str()));
        }
        let t = &r.turn;
        out.push(',');
        match u8::try_from(r.branch) {
            Ok(b) if b < 10 => out.push(char::from(b'0' + b)),
            _ => out.push_str(itoa::Buffer::new().format(r.branch)),
        }
        let mut f = |out: &mut String, v: Option<f64>| {
            out.push(',');
            match v {
                Some(v) if v.is_finite() => out.push_str(self.float.format_finite(v)),
                Some(v) => out.push_str(self.float.format(v)),
                None => {}
            }
        };
        f(out, Some(t.omega1));
        f(out, Some(t.v));
        f(out, t.radius);
        f(out, t.period);
        match t.physical {
            true => out.push_str(",true,"),
            false => out.push_str(",false,"),
        }
        match t.direction {
            D::Straight => out.push_str("straight,"),
            D::TowardBias => out.push_str("toward_bias,"),
            D::AwayFromBias => out.push_str("away_from_bias,"),
            D::Ccw => out.push_str("ccw,"),
            D::Cw => out.push_str("cw,"),
        }
        match t.stability {
            S::Stable => out.push_str("stable"),
            S::Unstable => out.push_str("unstable"),
            S::Saddle => out.push_str("saddle"),
            S::DependsOnInertia => out.push_str("depends_on_inertia"),
            S::Marginal => out.push_str("marginal"),
        }
        f(out, Some(t.residual));
        match r.certified {
            true => out.push_str(",true"),
            false => out.push_str(",false"),
        }
        f(out, t.beat_ratio);
        match t.valid {
            Some(true) => out.push_str(",true,"),
            Some(false) => out.push_str(",false,"),
            None => out.push_str(",,"),
        }
        match r.event {
            Some("appears") => out.push_str("appears"),
            Some("vanishes") => out.push_str("vanishes"),
            Some(e) => out.push_str(e),
            None => {}
        }
        if let Some(p) = t.planar {
            f(out, Some(p.u));
            f(out, Some(p.beta));
            f(out, Some(p.speed));
        }
    }
}

/// Rows waiting to be written as CSV: collected as the sweep releases them and
/// formatted in the worker threads (blocks of rows, one [`CsvWriter`] each, so
/// the bytes are the same for any number of threads) when flushed — the CLI
/// flushes after every chunk (in `Observer::progress`).
#[derive(Default)]
pub struct CsvRows {
    pending: Vec<Row>,
    // one text buffer per block, kept between flushes (no fresh pages per chunk)
    blocks: Vec<String>,
    // on one thread: formatted at once into `direct` (no copy of the row)
    direct: Option<(CsvWriter, String)>,
}

impl CsvRows {
    /// Keep a row for the next flush (in a pool of one thread: format it now).
    pub fn push(&mut self, r: &Row) {
        if self.direct.is_none() && self.pending.is_empty() && rayon::current_num_threads() == 1 {
            self.direct = Some((CsvWriter::default(), String::new()));
        }
        match &mut self.direct {
            Some((w, s)) => {
                w.push(s, r);
                s.push('\n');
            }
            None => self.pending.push(r.clone()),
        }
    }

    /// Format the kept rows in parallel (in the current rayon pool) and write
    /// them, in order, to `out`.
    pub fn flush(&mut self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        const BLOCK: usize = 2048;
        if let Some((_, s)) = &mut self.direct {
            out.write_all(s.as_bytes())?;
            s.clear();
        }
        if self.pending.is_empty() {
            return Ok(());
        }
        let n = self.pending.len().div_ceil(BLOCK);
        if self.blocks.len() < n {
            self.blocks.resize_with(n, String::new);
        }
        self.pending.par_chunks(BLOCK).zip(self.blocks[..n].par_iter_mut()).for_each(|(rows, s)| {
            let mut w = CsvWriter::default();
            s.clear();
            for r in rows {
                w.push(s, r);
                s.push('\n');
            }
        });
        self.pending.clear();
        for b in &self.blocks[..n] {
            out.write_all(b.as_bytes())?;
        }
        Ok(())
    }
}

/// One JSON Lines record for a row.
pub fn json_line(r: &Row, varies: &[Vary]) -> String {
    let mut m = serde_json::Map::new();
    m.insert(varies[0].key.clone(), r.x.into());
    if let (Some(y), Some(v)) = (r.y, varies.get(1)) {
        m.insert(v.key.clone(), y.into());
    }
    m.insert("branch".into(), r.branch.into());
    if let Ok(serde_json::Value::Object(t)) = serde_json::to_value(r.turn) {
        m.extend(t);
    }
    m.insert("certified".into(), r.certified.into());
    m.insert("event".into(), r.event.map_or(serde_json::Value::Null, |e| e.into()));
    serde_json::Value::Object(m).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::turns::{Direction, Stability};

    /// The CSV writer spells each label itself (a literal per variant, for speed):
    /// every combination must read back as the enums' own names, with the floats
    /// and empty fields where they belong.
    #[test]
    fn csv_labels_are_the_enums_names_for_every_combination() {
        use Direction::*;
        use Stability::*;
        let turn = |direction, stability, physical, valid: Option<bool>| Turn {
            omega1: -0.25,
            v: 0.125,
            radius: Some(-0.5),
            period: None,
            physical,
            direction,
            stability,
            residual: 3e-17,
            crossing: 1.0,
            beat_ratio: valid.map(|_| 0.0625),
            valid,
            cluster: None,
            planar: None,
        };
        let mut w = CsvWriter::default();
        let mut n = 0;
        for direction in [Straight, TowardBias, AwayFromBias, Ccw, Cw] {
            for stability in [Stable, Unstable, Saddle, DependsOnInertia, Marginal] {
                for (physical, certified) in [(true, false), (false, true)] {
                    for valid in [None, Some(true), Some(false)] {
                        for (branch, event) in [(0, None), (7, Some("appears")), (12, Some("vanishes")), (345, None)] {
                            let y = (branch == 12).then_some(2.5);
                            let row = Row {
                                x: 0.1 * branch as f64,
                                y,
                                branch,
                                turn: turn(direction, stability, physical, valid),
                                event,
                                certified,
                            };
                            let mut line = String::new();
                            w.push(&mut line, &row);
                            let mut f: Vec<&str> = line.split(',').collect();
                            assert_eq!(f.remove(0).parse::<f64>().unwrap(), row.x, "{line}");
                            if let Some(y) = y {
                                assert_eq!(f.remove(0).parse::<f64>().unwrap(), y, "{line}");
                            }
                            let valid_text = valid.map_or(String::new(), |v| v.to_string());
                            let expected = [
                                branch.to_string(),
                                "-0.25".into(),
                                "0.125".into(),
                                "-0.5".into(),
                                String::new(),
                                physical.to_string(),
                                direction.as_str().into(),
                                stability.as_str().into(),
                                "3e-17".into(),
                                certified.to_string(),
                                valid.map_or(String::new(), |_| "0.0625".into()),
                                valid_text,
                                event.unwrap_or("").into(),
                            ];
                            assert_eq!(f, expected, "{line}");
                            n += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(n, 5 * 5 * 2 * 3 * 4);
    }
}
