//! The steady turn of a measured trajectory: centre, radius with its standard
//! error, turn rate, period and speed, from tracked positions `(t, x, y)` and
//! optionally the heading. Method in `docs/calibration.md`:
//!
//! 1. an algebraic circle fit (Taubin's, by Chernov's Newton iteration on its
//!    characteristic polynomial) for the start — unlike Kåsa's it is not biased
//!    towards small circles on short arcs;
//! 2. geometric least squares (distances to the circle) by Levenberg–Marquardt,
//!    optionally with a robust loss (Huber or Cauchy, by iteratively reweighted
//!    least squares with the scale from the median absolute deviation);
//! 3. the curvature's significance against a straight line (total least
//!    squares): below 3σ the path is reported as straight swimming;
//! 4. the turn rate from the heading (least-squares slope of the unwrapped
//!    heading against time) or, without one, from the angle swept about the
//!    fitted centre against time.
//!
//! Signs follow the model: ω1 > 0 counter-clockwise in the (x, y) plane (x to the
//! right, y up; with `simulate`'s output, y is its z), and R = v/ω1 is signed
//! with ω1 for a fish swimming forward.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, Owned};
use serde::Serialize;

/// A measured trajectory.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Time (s), strictly increasing.
    pub t: Vec<f64>,
    /// Position x (m).
    pub x: Vec<f64>,
    /// Position y (m).
    pub y: Vec<f64>,
    /// Heading (rad, counter-clockwise positive), if measured.
    pub heading: Option<Vec<f64>>,
}

/// The loss of the geometric fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Loss {
    /// Plain least squares.
    #[default]
    Linear,
    /// Huber's loss (quadratic within 1.345 robust standard deviations, linear beyond).
    Huber,
    /// Cauchy's loss (scale 2.385 robust standard deviations): outliers weigh ~nothing.
    Cauchy,
}

/// Where a heading of zero points: the heading column's convention.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum HeadingZero {
    /// Along +y, as `simulate` writes its heading ψ: the body's axis points along
    /// `(−sin ψ, cos ψ)`.
    #[default]
    Y,
    /// Along +x: the body's axis points along `(cos h, sin h)` (a tracker's angle
    /// from the x-axis).
    X,
}

/// Options of [`track`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Options {
    /// Drop the points with `t < t0 + skip` (the start-up transient), s.
    pub skip: f64,
    /// Loss of the geometric fit.
    pub loss: Loss,
    /// The heading column's zero direction.
    pub heading_zero: HeadingZero,
}

/// The drift (sideslip) angle of a trajectory with a heading: the angle
/// `β = atan2(u, v)` from the body's axis to the velocity of the tracked point,
/// positive towards the body's x′ (clockwise from the heading, seen from +z as
/// the (x, y) plane is drawn), as in the planar body's turns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Drift {
    /// Mean drift angle over the points used (rad).
    pub mean: f64,
    /// Its standard error (rad), by batch means: the points split into `batches`
    /// contiguous batches whose means' spread gives it, which allows for the
    /// correlation of neighbouring samples (a beat's oscillation).
    pub se: f64,
    /// Number of batches.
    pub batches: usize,
    /// Whether the body's axis points into the turn (towards the centre, its
    /// velocity outwards: `β·ω1 > 0`); `None` when straight.
    pub into_turn: Option<bool>,
}

/// Why a trajectory cannot be tracked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// Fewer than three points (after `skip`).
    #[error("{0} point(s) after --skip: a circle needs at least three")]
    TooFewPoints(usize),
    /// The positions do not span a line.
    #[error("all points coincide: no path to fit")]
    NoPath,
}

/// The steady turn (or straight swimming) of a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackReport {
    /// Points used (after `skip`).
    pub points: usize,
    /// Time spanned by them (s).
    pub duration: f64,
    /// Whether the path is straight within its noise (curvature below 3σ).
    pub straight: bool,
    /// Significance of the curvature against a straight line, in standard
    /// deviations: `sqrt((SS_line − SS_circle)/σ²)`.
    pub curvature_sigma: f64,
    /// Centre of the fitted circle (m); `None` when straight.
    pub centre: Option<[f64; 2]>,
    /// Standard errors of the centre (m).
    pub se_centre: Option<[f64; 2]>,
    /// Signed radius R = v/ω1 (m); `None` when straight.
    #[serde(rename = "R")]
    pub radius: Option<f64>,
    /// Standard error of R (m).
    #[serde(rename = "se_R")]
    pub se_radius: Option<f64>,
    /// Turn rate ω1 (rad/s, counter-clockwise positive); 0 when straight without a heading.
    pub omega1: f64,
    /// Standard error of ω1 (rad/s).
    pub se_omega1: f64,
    /// Turning period 2π/|ω1| (s); `None` when straight.
    #[serde(rename = "T1")]
    pub period: Option<f64>,
    /// Standard error of T1 (s).
    #[serde(rename = "se_T1")]
    pub se_period: Option<f64>,
    /// Speed along the path (m/s).
    pub speed: f64,
    /// Standard error of the speed (m/s).
    pub se_speed: f64,
    /// Root-mean-square distance of the points from the fitted circle (or line), m.
    pub residual_rms: f64,
    /// Angle swept about the centre by the points used (rad, unsigned); 0 when straight.
    pub arc: f64,
    /// Where ω1 comes from: `heading` or `swept_angle` (or `none`, straight without heading).
    pub rate_from: &'static str,
    /// Points the robust loss weighted below one half.
    pub outliers: usize,
    /// The drift angle, when the trajectory has a heading.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drift: Option<Drift>,
}

/// Track the steady turn of `traj`. The caller has checked that the columns are
/// finite and the time strictly increasing (see `Trajectory::check`).
pub fn track(traj: &Trajectory, opts: &Options) -> Result<TrackReport, TrackError> {
    let t0 = traj.t.first().copied().unwrap_or(0.0);
    let keep: Vec<usize> = (0..traj.t.len()).filter(|&i| traj.t[i] >= t0 + opts.skip).collect();
    let n = keep.len();
    if n < 3 {
        return Err(TrackError::TooFewPoints(n));
    }
    let t: Vec<f64> = keep.iter().map(|&i| traj.t[i]).collect();
    let x: Vec<f64> = keep.iter().map(|&i| traj.x[i]).collect();
    let y: Vec<f64> = keep.iter().map(|&i| traj.y[i]).collect();
    let heading: Option<Vec<f64>> = traj.heading.as_ref().map(|h| keep.iter().map(|&i| h[i]).collect());

    let line = line_fit(&x, &y).ok_or(TrackError::NoPath)?;
    let mut weights = vec![1.0; n];
    let start = taubin(&x, &y);
    let mut circle = start.and_then(|c| geometric(&x, &y, &weights, c));
    let mut outliers = 0;
    if opts.loss != Loss::Linear {
        for _ in 0..8 {
            let Some(c) = circle else { break };
            let d: Vec<f64> = (0..n).map(|i| distance(&x, &y, i, c)).collect();
            let scale = robust_scale(&d);
            if scale == 0.0 {
                break;
            }
            for (w, di) in weights.iter_mut().zip(&d) {
                let u = di.abs() / scale;
                *w = match opts.loss {
                    Loss::Huber => {
                        if u <= 1.345 {
                            1.0
                        } else {
                            1.345 / u
                        }
                    }
                    Loss::Cauchy => 1.0 / (1.0 + (u / 2.385).powi(2)),
                    Loss::Linear => 1.0,
                };
            }
            let next = geometric(&x, &y, &weights, c);
            let moved = match (next, circle) {
                (Some(a), Some(b)) => ((a[0] - b[0]).hypot(a[1] - b[1]) + (a[2] - b[2]).abs()) / b[2],
                _ => 0.0,
            };
            circle = next.or(circle);
            if moved < 1e-12 {
                break;
            }
        }
        outliers = weights.iter().filter(|w| **w < 0.5).count();
    }
    // the line's weighted sum of squares, with the circle's weights (so the test compares like with like)
    let wsum: f64 = weights.iter().sum();
    let ss_line = line_ss(&x, &y, &weights, &line);
    let duration = t[n - 1] - t[0];
    let heading_rate = heading.as_ref().map(|h| slope(&t, &unwrap(h)));

    // the circle's weighted sum of squares and the curvature's significance against the line
    let dof = n as f64 - 3.0;
    let (ss_circle, z) = circle.map_or((ss_line, 0.0), |c| {
        let ss: f64 = (0..n).map(|i| weights[i] * distance(&x, &y, i, c).powi(2)).sum();
        let sigma2 = if dof > 0.0 { ss / dof } else { 0.0 };
        let z = if sigma2 > 0.0 {
            ((ss_line - ss).max(0.0) / sigma2).sqrt()
        } else if ss_line > ss {
            f64::INFINITY
        } else {
            0.0
        };
        (ss, z)
    });
    let turning = circle.filter(|_| z >= 3.0).and_then(|c| {
        let sigma2 = if dof > 0.0 { ss_circle / dof } else { 0.0 };
        // covariance of (cx, cy, r): σ² (JᵀWJ)⁻¹
        let mut jtj = Matrix3::zeros();
        for i in 0..n {
            let (dx, dy) = (x[i] - c[0], y[i] - c[1]);
            let rho = dx.hypot(dy);
            let g = [-dx / rho, -dy / rho, -1.0];
            for a in 0..3 {
                for b in 0..3 {
                    jtj[(a, b)] += weights[i] * g[a] * g[b];
                }
            }
        }
        let cov = jtj.try_inverse()? * sigma2;
        Some((c, cov))
    });

    let rms = |ss: f64| (ss / wsum).sqrt();
    match turning {
        Some((c, cov)) => {
            // angle swept about the centre
            let theta: Vec<f64> = (0..n).map(|i| (y[i] - c[1]).atan2(x[i] - c[0])).collect();
            let theta = unwrap(&theta);
            let swept = slope(&t, &theta);
            let (w, se_w, from) = match heading_rate {
                Some((w, se)) => (w, se, "heading"),
                None => (swept.0, swept.1, "swept_angle"),
            };
            let r = c[2];
            let se_r = cov[(2, 2)].max(0.0).sqrt();
            let period = std::f64::consts::TAU / w.abs();
            let speed = r * w.abs();
            let rel = ((se_r / r).powi(2) + (se_w / w).powi(2)).sqrt();
            // the velocity is tangent to the circle, in the sense the points go round it
            let sense = swept.0.signum();
            let velocity: Vec<f64> = theta.iter().map(|a| a + sense * std::f64::consts::FRAC_PI_2).collect();
            let drift = heading.as_ref().map(|h| drift(h, &velocity, opts.heading_zero, Some(w)));
            Ok(TrackReport {
                points: n,
                duration,
                straight: false,
                curvature_sigma: z,
                centre: Some([c[0], c[1]]),
                se_centre: Some([cov[(0, 0)].max(0.0).sqrt(), cov[(1, 1)].max(0.0).sqrt()]),
                radius: Some(r * w.signum()),
                se_radius: Some(se_r),
                omega1: w,
                se_omega1: se_w,
                period: Some(period),
                se_period: Some(period * se_w / w.abs()),
                speed,
                se_speed: speed * rel,
                residual_rms: rms(ss_circle),
                arc: (theta[n - 1] - theta[0]).abs(),
                rate_from: from,
                outliers,
                drift,
            })
        }
        None => {
            // straight: the speed is the slope of the distance along the line against time
            let s: Vec<f64> =
                (0..n).map(|i| (x[i] - line.mean[0]) * line.dir[0] + (y[i] - line.mean[1]) * line.dir[1]).collect();
            let (v, se_v) = slope(&t, &s);
            let (w, se_w, from) = heading_rate.map_or((0.0, 0.0, "none"), |(w, se)| (w, se, "heading"));
            let along = line.dir[1].atan2(line.dir[0]) + if v < 0.0 { std::f64::consts::PI } else { 0.0 };
            let drift = heading.as_ref().map(|h| drift(h, &vec![along; n], opts.heading_zero, None));
            Ok(TrackReport {
                points: n,
                duration,
                straight: true,
                curvature_sigma: z,
                centre: None,
                se_centre: None,
                radius: None,
                se_radius: None,
                omega1: w,
                se_omega1: se_w,
                period: None,
                se_period: None,
                speed: v.abs(),
                se_speed: se_v,
                residual_rms: rms(ss_line),
                arc: 0.0,
                rate_from: from,
                outliers,
                drift,
            })
        }
    }
}

/// The drift angle from the heading `h` and the velocity's direction `velocity`
/// (angles from +x) at each point; `omega1` the turn rate when turning.
fn drift(h: &[f64], velocity: &[f64], zero: HeadingZero, omega1: Option<f64>) -> Drift {
    let offset = match zero {
        HeadingZero::Y => std::f64::consts::FRAC_PI_2,
        HeadingZero::X => 0.0,
    };
    let wrap = |a: f64| a - std::f64::consts::TAU * (a / std::f64::consts::TAU).round();
    let beta: Vec<f64> = h.iter().zip(velocity).map(|(h, p)| wrap(h + offset - p)).collect();
    // about the circular mean, so that angles near ±π do not average to 0
    let (s, c) = beta.iter().fold((0.0, 0.0), |(s, c), b| (s + b.sin(), c + b.cos()));
    let centre = s.atan2(c);
    let beta: Vec<f64> = beta.iter().map(|b| centre + wrap(b - centre)).collect();
    let n = beta.len();
    let mean = beta.iter().sum::<f64>() / n as f64;
    let batches = (n / 8).clamp(1, 10);
    let se = if batches >= 2 {
        let size = n / batches;
        let means: Vec<f64> =
            (0..batches).map(|k| beta[k * size..(k + 1) * size].iter().sum::<f64>() / size as f64).collect();
        let m = means.iter().sum::<f64>() / batches as f64;
        let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (batches - 1) as f64;
        (var / batches as f64).sqrt()
    } else {
        let var = beta.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n.max(2) - 1) as f64;
        (var / n as f64).sqrt()
    };
    Drift { mean, se, batches, into_turn: omega1.map(|w| mean * w > 0.0) }
}

/// Distance of point `i` from the circle `c = (cx, cy, r)` (signed: outside > 0).
fn distance(x: &[f64], y: &[f64], i: usize, c: [f64; 3]) -> f64 {
    (x[i] - c[0]).hypot(y[i] - c[1]) - c[2]
}

/// 1.4826 × the median absolute deviation from the median.
fn robust_scale(d: &[f64]) -> f64 {
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        }
    };
    let m = med(&mut d.to_vec());
    1.4826 * med(&mut d.iter().map(|x| (x - m).abs()).collect())
}

/// Unwrap an angle sequence (no jump of more than π between neighbours).
fn unwrap(a: &[f64]) -> Vec<f64> {
    let out = Vec::with_capacity(a.len());
    let mut shift = 0.0f64;
    let mut out: Vec<f64> = out;
    for (i, &x) in a.iter().enumerate() {
        if i > 0 {
            let d = x + shift - out[i - 1];
            shift -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
        }
        out.push(x + shift);
    }
    out
}

/// Least-squares slope of `y` against `t` and its standard error.
fn slope(t: &[f64], y: &[f64]) -> (f64, f64) {
    let n = t.len() as f64;
    let tm = t.iter().sum::<f64>() / n;
    let ym = y.iter().sum::<f64>() / n;
    let stt: f64 = t.iter().map(|t| (t - tm).powi(2)).sum();
    let sty: f64 = t.iter().zip(y).map(|(t, y)| (t - tm) * (y - ym)).sum();
    let b = sty / stt;
    let ss: f64 = t.iter().zip(y).map(|(t, y)| (y - ym - b * (t - tm)).powi(2)).sum();
    let se = if n > 2.0 { (ss / (n - 2.0) / stt).sqrt() } else { 0.0 };
    (b, se)
}

/// A straight line through the points (total least squares).
struct Line {
    mean: [f64; 2],
    dir: [f64; 2],
}

fn line_fit(x: &[f64], y: &[f64]) -> Option<Line> {
    let n = x.len() as f64;
    let (xm, ym) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxx += (a - xm) * (a - xm);
        syy += (b - ym) * (b - ym);
        sxy += (a - xm) * (b - ym);
    }
    if sxx + syy == 0.0 {
        return None;
    }
    // principal direction of the scatter matrix
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    Some(Line { mean: [xm, ym], dir: [angle.cos(), angle.sin()] })
}

fn line_ss(x: &[f64], y: &[f64], w: &[f64], l: &Line) -> f64 {
    let nrm = [-l.dir[1], l.dir[0]];
    (0..x.len()).map(|i| w[i] * ((x[i] - l.mean[0]) * nrm[0] + (y[i] - l.mean[1]) * nrm[1]).powi(2)).sum()
}

/// Taubin's algebraic circle fit (Newton's method on its characteristic
/// polynomial, after N. Chernov, *Circular and Linear Regression*, 2010).
/// `None` when the points are (numerically) collinear.
pub fn taubin(x: &[f64], y: &[f64]) -> Option<[f64; 3]> {
    let n = x.len() as f64;
    let (xm, ym) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut mxx, mut myy, mut mxy, mut mxz, mut myz, mut mzz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (xi, yi) = (a - xm, b - ym);
        let zi = xi * xi + yi * yi;
        mxy += xi * yi;
        mxx += xi * xi;
        myy += yi * yi;
        mxz += xi * zi;
        myz += yi * zi;
        mzz += zi * zi;
    }
    let (mxx, myy, mxy, mxz, myz, mzz) = (mxx / n, myy / n, mxy / n, mxz / n, myz / n, mzz / n);
    let mz = mxx + myy;
    let cov_xy = mxx * myy - mxy * mxy;
    let var_z = mzz - mz * mz;
    let a3 = 4.0 * mz;
    let a2 = -3.0 * mz * mz - mzz;
    let a1 = var_z * mz + 4.0 * cov_xy * mz - mxz * mxz - myz * myz;
    let a0 = mxz * (mxz * myy - myz * mxy) + myz * (myz * mxx - mxz * mxy) - var_z * cov_xy;
    let (a22, a33) = (a2 + a2, a3 + a3 + a3);
    let mut xn = 0.0f64;
    let mut yn = f64::INFINITY;
    for _ in 0..100 {
        let yold = yn;
        yn = a0 + xn * (a1 + xn * (a2 + xn * a3));
        if yn.abs() > yold.abs() {
            xn = 0.0;
            break;
        }
        let dy = a1 + xn * (a22 + xn * a33);
        let xold = xn;
        xn = xold - yn / dy;
        if ((xn - xold) / xn).abs() < 1e-14 {
            break;
        }
        if xn < 0.0 {
            xn = 0.0;
            break;
        }
    }
    let det = xn * xn - xn * mz + cov_xy;
    let cx = (mxz * (myy - xn) - myz * mxy) / det / 2.0;
    let cy = (myz * (mxx - xn) - mxz * mxy) / det / 2.0;
    let r = (cx * cx + cy * cy + mz).sqrt();
    let out = [cx + xm, cy + ym, r];
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// Geometric least squares from `start`, weighted; `None` if it fails.
fn geometric(x: &[f64], y: &[f64], w: &[f64], start: [f64; 3]) -> Option<[f64; 3]> {
    let problem = CircleProblem { x, y, w, p: DVector::from_row_slice(&start) };
    let (done, report) = LevenbergMarquardt::new().with_patience(200).minimize(problem);
    let p = done.p;
    (report.termination.was_successful()
        || matches!(report.termination, levenberg_marquardt::TerminationReason::LostPatience))
    .then(|| [p[0], p[1], p[2].abs()])
    .filter(|c| c.iter().all(|v| v.is_finite()))
}

struct CircleProblem<'a> {
    x: &'a [f64],
    y: &'a [f64],
    w: &'a [f64],
    p: DVector<f64>,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for CircleProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, p: &DVector<f64>) {
        self.p.copy_from(p);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let c = [self.p[0], self.p[1], self.p[2]];
        Some(DVector::from_iterator(
            self.x.len(),
            (0..self.x.len()).map(|i| self.w[i].sqrt() * distance(self.x, self.y, i, c)),
        ))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.x.len();
        let mut j = DMatrix::zeros(n, 3);
        for i in 0..n {
            let (dx, dy) = (self.x[i] - self.p[0], self.y[i] - self.p[1]);
            let rho = dx.hypot(dy);
            let s = self.w[i].sqrt();
            if rho > 0.0 {
                j[(i, 0)] = -s * dx / rho;
                j[(i, 1)] = -s * dy / rho;
            }
            j[(i, 2)] = -s;
        }
        Some(j)
    }
}

impl Trajectory {
    /// Read a trajectory from a data table: columns `t, x, y` and optionally a
    /// heading, named in `columns` (`[t, x, y]` and `heading`). Every value must be
    /// finite and the time strictly increasing; errors name the line and column.
    pub fn from_table(
        table: &crate::data::Table,
        columns: [&str; 3],
        heading: Option<&str>,
    ) -> Result<Trajectory, crate::data::DataError> {
        let [ct, cx, cy] = [table.column(columns[0])?, table.column(columns[1])?, table.column(columns[2])?];
        let ch = heading.map(|h| table.column(h)).transpose()?;
        let t = table.numbers(ct)?;
        for i in 1..t.len() {
            if t[i] <= t[i - 1] {
                return Err(table.error_at(
                    i,
                    ct,
                    format!("time {} does not increase (the line before has {})", t[i], t[i - 1]),
                ));
            }
        }
        let traj = Trajectory {
            x: table.numbers(cx)?,
            y: table.numbers(cy)?,
            heading: ch.map(|c| table.numbers(c)).transpose()?,
            t,
        };
        if traj.t.len() < 3 {
            return Err(crate::data::DataError {
                path: table.path.clone(),
                line: None,
                column: None,
                message: format!("{} data row(s): a circle needs at least three points", traj.t.len()),
            });
        }
        Ok(traj)
    }
}
