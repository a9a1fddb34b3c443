//! The steady-turn map a controller steers by: the forward, stable steady turn of
//! the averaged model (the paper's balance, as `roots` and `design` solve it) as a
//! function of one gait parameter, tabulated once and inverted by interpolation.

use serde::Serialize;

use crate::gait::GaitSpec;
use crate::turns::Turn;

/// Points of the map's table over the actuated parameter's range (odd, so the
/// middle of a symmetric range is a node).
pub const MAP_POINTS: usize = 241;

/// The forward stable branch of the averaged model over one gait parameter:
/// `ω1(p)`, `v(p)`, monotone in `p` over `[param[0], param[n−1]]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurnMap {
    /// Index of the parameter in the gait's vector.
    pub index: usize,
    /// Its name.
    pub name: &'static str,
    /// The parameter's values, increasing.
    pub param: Vec<f64>,
    /// The steady turn rate at each (rad/s), strictly monotone.
    pub omega1: Vec<f64>,
    /// The steady forward speed at each (m/s).
    pub v: Vec<f64>,
    /// Where the table was started: the gait's own value of the parameter.
    pub start: f64,
    /// Whether the branch was cut short of the range asked for (it ends, or stops
    /// being monotone, inside it): the map's ends are then the limits.
    pub cut: bool,
}

/// Why there is no map to steer by.
#[derive(Debug, Clone, PartialEq)]
pub enum MapError {
    /// The averaged model has no forward, stable, valid steady turn at the gait's
    /// value of the parameter.
    NoBranch(&'static str, f64),
    /// The branch turns at one rate only (the parameter does not steer it).
    Flat(&'static str),
}

impl std::fmt::Display for MapError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MapError::NoBranch(name, x) => write!(
                f,
                "the averaged model has no forward stable steady turn at {name} = {x}: there is no branch to steer on \
                 (see `fishturn roots`)"
            ),
            MapError::Flat(name) => {
                write!(f, "the steady turn rate does not change with {name} on the forward stable branch")
            }
        }
    }
}

impl std::error::Error for MapError {}

/// The settling turn (forward, stable, valid) of `roots` nearest to `near`
/// (relative distance in `(ω1, v)`), or the fastest forward one without `near`.
fn settling(roots: &[Turn], near: Option<(f64, f64)>, scale: (f64, f64)) -> Option<(f64, f64)> {
    let ok = roots.iter().filter(|r| r.settles());
    match near {
        None => ok.max_by(|a, b| a.v.total_cmp(&b.v)).map(|r| (r.omega1, r.v)),
        Some((w, v)) => ok.map(|r| (r.omega1, r.v)).min_by(|a, b| {
            let d = |x: &(f64, f64)| ((x.0 - w) / scale.0).powi(2) + ((x.1 - v) / scale.1).powi(2);
            d(a).total_cmp(&d(b))
        }),
    }
}

/// The steady turns of the paper's model, or of the planar body `body`.
fn turns_of(g: &GaitSpec, values: &[f64], body: Option<&crate::body::Body>) -> Option<crate::turns::Report> {
    match body {
        None => crate::turns::gait_turns(g, values).ok(),
        Some(b) => crate::planar::gait_turns(g, values, b).ok(),
    }
}

impl TurnMap {
    /// Tabulate the forward stable branch of gait `g` at `values` over parameter
    /// `index` in `[lo, hi]` at [`MAP_POINTS`] equispaced values: from the node
    /// nearest the gait's own value, followed both ways by continuity (the
    /// settling root nearest the last one) until it ends or stops being monotone.
    pub fn build(g: &GaitSpec, values: &[f64], index: usize, range: (f64, f64)) -> Result<TurnMap, MapError> {
        TurnMap::build_for(g, values, index, range, None)
    }

    /// [`TurnMap::build`] from the steady turns of the free planar body `body`
    /// (`None`: the paper's model).
    pub fn build_for(
        g: &GaitSpec,
        values: &[f64],
        index: usize,
        (lo, hi): (f64, f64),
        body: Option<&crate::body::Body>,
    ) -> Result<TurnMap, MapError> {
        let name = g.parameters[index].name;
        let start = values[index].clamp(lo, hi);
        let n = MAP_POINTS;
        let grid: Vec<f64> = (0..n).map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64).collect();
        let k0 = ((start - lo) / (hi - lo) * (n - 1) as f64).round() as usize;
        let mut vals = values.to_vec();
        let mut at = |x: f64, near: Option<(f64, f64)>, scale: (f64, f64)| {
            vals[index] = x;
            let report = turns_of(g, &vals, body)?;
            settling(&report.roots, near, scale)
        };
        let first = at(grid[k0], None, (1.0, 1.0)).ok_or(MapError::NoBranch(name, grid[k0]))?;
        // relative distances: the turn rate against the fastest the table is likely
        // to hold, the speed against the straight speed
        let scale = (first.1.abs().max(1e-9) / 0.05, first.1.abs().max(1e-9));
        let mut up: Vec<(f64, f64, f64)> = vec![(grid[k0], first.0, first.1)];
        let mut cut = false;
        for &x in &grid[k0 + 1..] {
            let last = *up.last().expect("the start");
            match at(x, Some((last.1, last.2)), scale) {
                Some((w, v)) => up.push((x, w, v)),
                None => {
                    cut = true;
                    break;
                }
            }
        }
        let mut down: Vec<(f64, f64, f64)> = Vec::new();
        for k in (0..k0).rev() {
            let last = down.last().copied().unwrap_or(up[0]);
            match at(grid[k], Some((last.1, last.2)), scale) {
                Some((w, v)) => down.push((grid[k], w, v)),
                None => {
                    cut = true;
                    break;
                }
            }
        }
        down.reverse();
        down.extend(up);
        let rows = down;
        // the monotone stretch through the start
        let s = rows.iter().position(|r| r.0 == grid[k0]).expect("the start is a row");
        let dir = |i: usize| (rows[i + 1].1 - rows[i].1).signum();
        let sense = if s + 1 < rows.len() {
            dir(s)
        } else if s > 0 {
            dir(s - 1)
        } else {
            0.0
        };
        if sense == 0.0 {
            return Err(MapError::Flat(name));
        }
        let mut a = s;
        while a > 0 && dir(a - 1) == sense {
            a -= 1;
        }
        let mut b = s;
        while b + 1 < rows.len() && dir(b) == sense {
            b += 1;
        }
        cut |= a > 0 || b + 1 < rows.len();
        let rows = &rows[a..=b];
        Ok(TurnMap {
            index,
            name,
            param: rows.iter().map(|r| r.0).collect(),
            omega1: rows.iter().map(|r| r.1).collect(),
            v: rows.iter().map(|r| r.2).collect(),
            start,
            cut,
        })
    }

    /// The parameter's range the map covers.
    pub fn range(&self) -> (f64, f64) {
        (self.param[0], *self.param.last().expect("a non-empty map"))
    }

    /// The steady turn rates at the map's ends, `(lowest, highest)`.
    pub fn rate_range(&self) -> (f64, f64) {
        let (a, b) = (self.omega1[0], *self.omega1.last().expect("a non-empty map"));
        (a.min(b), a.max(b))
    }

    /// The steady path curvatures `ω1/v` (1/m) at the map's ends, `(lowest, highest)`.
    pub fn curvature_range(&self) -> (f64, f64) {
        let k = self.curvatures();
        let (a, b) = (k[0], *k.last().expect("a non-empty map"));
        (a.min(b), a.max(b))
    }

    fn curvatures(&self) -> Vec<f64> {
        self.omega1.iter().zip(&self.v).map(|(w, v)| w / v).collect()
    }

    /// The parameter value whose steady turn rate is `w` (piecewise-linear
    /// inverse of the table), and whether `w` is beyond the map's rates (then
    /// the end that comes nearest).
    pub fn param_for_rate(&self, w: f64) -> (f64, bool) {
        invert(&self.param, &self.omega1, w)
    }

    /// The parameter value whose steady path has curvature `kappa = 1/R`, and
    /// whether it is beyond the map (the curvature must be monotone over the map,
    /// else the nearest end is given and reported as saturated).
    pub fn param_for_curvature(&self, kappa: f64) -> (f64, bool) {
        let k = self.curvatures();
        let mono = k.windows(2).all(|w| w[1] > w[0]) || k.windows(2).all(|w| w[1] < w[0]);
        if !mono {
            // fall back on the rate at the straight speed
            return self.param_for_rate(kappa * self.v[self.v.len() / 2]);
        }
        invert(&self.param, &k, kappa)
    }

    /// The steady turn rate at parameter value `p` (linear interpolation, held
    /// at the ends).
    pub fn rate_at(&self, p: f64) -> f64 {
        interpolate(&self.param, &self.omega1, p)
    }

    /// The steady speed at parameter value `p`.
    pub fn speed_at(&self, p: f64) -> f64 {
        interpolate(&self.param, &self.v, p)
    }

    /// `dω1/dp` at the parameter value where the turn rate is nearest zero (or at
    /// `p` itself): the gain the feedback is scaled by.
    pub fn slope_at(&self, p: f64) -> f64 {
        let n = self.param.len();
        let i = self.param.partition_point(|&x| x < p).clamp(1, n - 1);
        (self.omega1[i] - self.omega1[i - 1]) / (self.param[i] - self.param[i - 1])
    }

    /// The parameter value of straight swimming (turn rate zero) if the map
    /// reaches it.
    pub fn neutral(&self) -> Option<f64> {
        let (lo, hi) = self.rate_range();
        (lo <= 0.0 && hi >= 0.0).then(|| self.param_for_rate(0.0).0)
    }
}

/// The averaged model's straight swimming speed over the beat frequency, at a
/// fixed bias: the feedforward of a speed held by the frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedMap {
    /// The frequencies (Hz), increasing.
    pub frequency: Vec<f64>,
    /// The forward speed of the settling turn at each (m/s), increasing.
    pub speed: Vec<f64>,
}

impl SpeedMap {
    /// Tabulate at [`MAP_POINTS`] frequencies over `[lo, hi]` (the settling root
    /// of largest speed at each), kept where the speed increases from the lowest.
    pub fn build(
        g: &GaitSpec,
        values: &[f64],
        fi: usize,
        (lo, hi): (f64, f64),
        body: Option<&crate::body::Body>,
    ) -> Result<SpeedMap, MapError> {
        let n = MAP_POINTS;
        let mut vals = values.to_vec();
        let (mut frequency, mut speed) = (Vec::new(), Vec::new());
        for k in 0..n {
            let f = lo + (hi - lo) * k as f64 / (n - 1) as f64;
            vals[fi] = f;
            let v = turns_of(g, &vals, body).and_then(|r| settling(&r.roots, None, (1.0, 1.0))).map(|(_, v)| v);
            match v {
                Some(v) if speed.last().is_none_or(|&last| v > last) => {
                    frequency.push(f);
                    speed.push(v);
                }
                _ if speed.is_empty() => {}
                _ => break,
            }
        }
        if speed.len() < 2 {
            return Err(MapError::NoBranch("f", lo));
        }
        Ok(SpeedMap { frequency, speed })
    }

    /// The frequency whose straight speed is `v`, and whether `v` is beyond the map.
    pub fn frequency_for(&self, v: f64) -> (f64, bool) {
        invert(&self.frequency, &self.speed, v)
    }

    /// `dv/df` at frequency `f`.
    pub fn slope_at(&self, f: f64) -> f64 {
        let n = self.frequency.len();
        let i = self.frequency.partition_point(|&x| x < f).clamp(1, n - 1);
        (self.speed[i] - self.speed[i - 1]) / (self.frequency[i] - self.frequency[i - 1])
    }

    /// The speeds at the map's ends.
    pub fn range(&self) -> (f64, f64) {
        (self.speed[0], *self.speed.last().expect("a non-empty map"))
    }
}

/// `x` with `y(x) = target` on the monotone table `(xs, ys)`, and whether
/// `target` is outside the table's values (then the nearer end).
pub(crate) fn invert(xs: &[f64], ys: &[f64], target: f64) -> (f64, bool) {
    let n = xs.len();
    if n == 1 {
        return (xs[0], target != ys[0]);
    }
    let increasing = ys[n - 1] > ys[0];
    let (first, last) = (ys[0], ys[n - 1]);
    let below = if increasing { target < first } else { target > first };
    let above = if increasing { target > last } else { target < last };
    if below {
        return (xs[0], true);
    }
    if above {
        return (xs[n - 1], true);
    }
    let i = if increasing { ys.partition_point(|&y| y < target) } else { ys.partition_point(|&y| y > target) }
        .clamp(1, n - 1);
    let t = (target - ys[i - 1]) / (ys[i] - ys[i - 1]);
    (xs[i - 1] + t * (xs[i] - xs[i - 1]), false)
}

/// `y(x)` on the table `(xs, ys)`, `xs` increasing; held at the ends.
pub(crate) fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if x <= xs[0] || n == 1 {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let i = xs.partition_point(|&a| a < x).clamp(1, n - 1);
    let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
    ys[i - 1] + t * (ys[i] - ys[i - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inversion_undoes_interpolation_and_saturates_outside() {
        let xs = [0.0, 1.0, 2.0, 4.0];
        let ys = [0.0, -1.0, -3.0, -4.0];
        for x in [0.0, 0.3, 1.0, 1.7, 3.9] {
            let (back, sat) = invert(&xs, &ys, interpolate(&xs, &ys, x));
            assert!((back - x).abs() < 1e-12 && !sat, "{x} -> {back}");
        }
        assert_eq!(invert(&xs, &ys, 1.0), (0.0, true));
        assert_eq!(invert(&xs, &ys, -5.0), (4.0, true));
    }

    #[test]
    fn the_rigid_tails_map_follows_the_forward_stable_root() {
        let g = crate::gait::find("rigid").unwrap();
        let values = g.preset("tan2010-exp").unwrap();
        let i = g.index("theta_b").unwrap();
        let map = TurnMap::build(g, &values, i, (-1.0, 1.0)).unwrap();
        assert_eq!(map.range(), (-1.0, 1.0));
        // every node is the settling root `roots` lists first at that bias
        for k in [0, 37, 120, 200, 240] {
            let mut v = values.clone();
            v[i] = map.param[k];
            let r = crate::turns::gait_turns(g, &v).unwrap();
            let first = r.roots.iter().find(|t| t.settles()).unwrap();
            assert_eq!((map.omega1[k], map.v[k]), (first.omega1, first.v));
        }
        // straight swimming at zero bias; turning toward the bias (omega1 < 0 for theta_b > 0)
        assert!(map.neutral().unwrap().abs() < 1e-9);
        assert!(map.slope_at(0.0) < 0.0);
    }
}
