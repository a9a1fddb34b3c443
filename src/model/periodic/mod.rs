//! Exact steady turns: the periodic orbits of the time-domain model
//! ([`crate::simulate`]) that the averaged steady turns become once the body has
//! its own mass. Method, checks and studies: `docs/periodic.md`.
//!
//! A steady turn of the time-domain model is a periodic orbit of the body's
//! velocities over one tail beat — `(v, ω1)` for the paper's body, `(u, v, ω1)`
//! for the free planar body — from beat phase 0; heading and position drop out
//! (the path is then a circle through the beat-start positions). It is found by
//! shooting: Newton's method on the beat map, whose Jacobian comes from the
//! variational equations integrated with the orbit.
//!
//! # Which orbit belongs to which averaged root
//!
//! The body's mass matrix `M_b` (`diag(M, J)`; `diag(M + m_x, M + m_z, J + J_a)`
//! for the planar body) is divided by `λ` in the acceleration terms only:
//! `(M_b/λ − M_t(t))·ẏ = r(t, y)`, with the tail's added mass `M_t` and every
//! velocity term in `r` (centripetal and Munk included) unchanged, so that the
//! averaged balances are the same for every `λ`. As `λ → 0` the body is infinitely
//! heavy, its velocities are constant through the beat and the averaged root is
//! exact; `λ = 1` is the body itself. Writing `y = y0 + λ·w`,
//!
//! ```text
//! (M_b − λ M_t(t))·ẇ = r(t, y0 + λ w),   w(0) = 0,
//! ```
//!
//! the scaled beat map `G(y0, λ) = w(T0) = (y(T0) − y0)/λ` is smooth down to and
//! including `λ = 0`, where it is `T0·M_b⁻¹·r̄(y0)`: the averaged balance. Its
//! zeros `(y0, λ)` form branches that start at the averaged roots; each is followed
//! from `λ = 0` by pseudo-arclength continuation to `λ = 1`. A branch that turns
//! back in `λ` (a fold) or runs off to unbounded velocities is reported as such
//! with the `λ` it reached ([`Failure`]), never replaced by another orbit.
//!
//! The monodromy matrix of the beat map at `λ` is `Φ = I + λ·∂G/∂y0`; its
//! eigenvalues are the Floquet multipliers.

mod report;

use std::f64::consts::TAU;

use serde::Serialize;

use crate::gait::INSTANT_LEN;
use crate::simulate::{dp_stages, integrate, Drag, Model as PaperModel, SlipModel, State, Step, DP_NODES};
use crate::turns::{Stability, Turn, MAX_BEAT_RATIO, STRAIGHT_RADIUS};

pub use report::{annotate, body_line, insert, settling_note, setup_json, table, Outcome};

/// Default accuracy of the beat map: its error, estimated by integrating it again
/// at a tolerance a hundred times tighter, relative to the state's scale.
pub const DEFAULT_ACCURACY: f64 = 1e-10;

/// The most accurate beat map asked for (double precision leaves no more).
pub const MIN_ACCURACY: f64 = 1e-13;

/// A Floquet multiplier within this distance of the unit circle is marginal.
pub const MARGINAL_MULTIPLIER: f64 = 1e-8;

/// The body's dynamics as the continuation needs them: `diag(M_b)·ẏ = r + M_t·ẏ`,
/// with the tail's phase dependence in coefficients `Coeffs` evaluated apart (a
/// beat's grid tabulates them once).
pub trait Plant<const N: usize>: Sync {
    /// The tail's coefficients at one instant.
    type Coeffs: Copy + Send + Sync;
    /// The tail beat `T0 = 1/f` (s).
    fn beat(&self) -> f64;
    /// The body's mass matrix (diagonal), without the tail's added mass.
    fn body_mass(&self) -> [f64; N];
    /// The tail's coefficients at time `t` (phase `2πf·t`).
    fn coeffs(&self, t: f64) -> Self::Coeffs;
    /// At the coefficients `c` and state `y`: the right-hand side `r`, the tail's
    /// added mass `M_t` and, with `gradient`, `∂r/∂y` (else zeros).
    fn eval(&self, c: &Self::Coeffs, y: &[f64; N], gradient: bool) -> Parts<N>;
    /// Where `ω1`, `v` and (planar body) `u` are in the state.
    fn layout(&self) -> Layout;
    /// Error scales of the state's components (m/s, rad/s).
    fn scales(&self) -> [f64; N];
    /// Whether the averaged steady state `y` is the heavy-body limit of this plant's
    /// orbits (not with `v|v|` drag on the paper's body when `v < 0`).
    fn is_limit(&self, _y: &[f64; N]) -> bool {
        true
    }
    /// The state components whose sign enters the right-hand side through `|·|`
    /// (the drags `v|v|`, `u|u|`, `ω1|ω1|`, the lift's `|v|`): where one changes sign
    /// within a beat the right-hand side is not smooth, and the grids put a step
    /// boundary there.
    fn kinks(&self) -> Vec<usize> {
        Vec::new()
    }
}

/// What [`Plant::eval`] returns.
#[derive(Debug, Clone, Copy)]
pub struct Parts<const N: usize> {
    /// Right-hand side at zero acceleration.
    pub r: [f64; N],
    /// The tail's added mass.
    pub mt: [[f64; N]; N],
    /// `∂r/∂y`.
    pub ry: [[f64; N]; N],
}

/// Where the velocities are in a plant's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Index of `ω1`.
    pub omega1: usize,
    /// Index of `v`.
    pub v: usize,
    /// Index of `u` (the planar body).
    pub u: Option<usize>,
}

/// `f` and the length scale `c` (at least 1 mm) of a gait point.
fn common_scales(g: &crate::gait::GaitSpec, values: &[f64]) -> (f64, f64) {
    let f = values[g.index("f").expect("a common parameter")];
    let ell = values[g.index("c").expect("a common parameter")].max(1e-3);
    (f, ell)
}

/// The paper's body: state `(v, ω1)`.
#[derive(Debug, Clone)]
pub struct PaperPlant {
    /// The time-domain model (its body and drag law).
    pub model: PaperModel,
    beat: f64,
    scales: [f64; 2],
}

impl PaperPlant {
    /// The paper's body driven by gait `g` at `values`, with `body` and `drag`.
    pub fn new(g: &crate::gait::GaitSpec, values: &[f64], body: crate::simulate::Body, drag: Drag) -> PaperPlant {
        let model = PaperModel::new(g, values, body, drag);
        let (f, ell) = common_scales(g, values);
        PaperPlant { model, beat: 1.0 / f, scales: [ell * f, f] }
    }
}

impl Plant<2> for PaperPlant {
    type Coeffs = [f64; 16];
    fn beat(&self) -> f64 {
        self.beat
    }
    fn body_mass(&self) -> [f64; 2] {
        let b = self.model.body();
        [b.mass, b.inertia]
    }
    #[inline]
    fn coeffs(&self, t: f64) -> [f64; 16] {
        self.model.forcing.at(self.model.omega0() * t)
    }
    #[inline]
    fn eval(&self, c: &[f64; 16], y: &[f64; 2], gradient: bool) -> Parts<2> {
        let (r, mt) = self.model.forces(c, y[0], y[1]);
        let ry = if gradient { self.model.force_gradient(c, y[0], y[1]) } else { [[0.0; 2]; 2] };
        Parts { r, mt, ry }
    }
    fn layout(&self) -> Layout {
        Layout { omega1: 1, v: 0, u: None }
    }
    fn scales(&self) -> [f64; 2] {
        self.scales
    }
    fn is_limit(&self, y: &[f64; 2]) -> bool {
        !(self.model.drag() == Drag::Abs && y[0] < 0.0)
    }
    fn kinks(&self) -> Vec<usize> {
        if self.model.drag() == Drag::Abs {
            vec![0]
        } else {
            Vec::new()
        }
    }
}

/// The free planar body: state `(u, v, ω1)`.
#[derive(Debug, Clone)]
pub struct PlanarPlant {
    /// The time-domain model of the body that may slip sideways.
    pub model: SlipModel,
    beat: f64,
    scales: [f64; 3],
}

impl PlanarPlant {
    /// The planar body `body` driven by gait `g` at `values` (its drag `v|v|`, as
    /// in its averages).
    pub fn new(g: &crate::gait::GaitSpec, values: &[f64], body: &crate::body::Body) -> PlanarPlant {
        PlanarPlant::with_drag(g, values, body, Drag::Abs)
    }

    /// [`PlanarPlant::new`] with the surge drag law `drag`.
    pub fn with_drag(g: &crate::gait::GaitSpec, values: &[f64], body: &crate::body::Body, drag: Drag) -> PlanarPlant {
        let sim_body = crate::simulate::Body { mass: body.mass, inertia: body.inertia };
        let slip = crate::simulate::Sideslip::of(body, 0.0);
        let model = SlipModel::new(g, values, sim_body, drag, slip);
        let (f, ell) = common_scales(g, values);
        PlanarPlant { model, beat: 1.0 / f, scales: [ell * f, ell * f, f] }
    }
}

impl Plant<3> for PlanarPlant {
    type Coeffs = [f64; INSTANT_LEN];
    fn beat(&self) -> f64 {
        self.beat
    }
    fn body_mass(&self) -> [f64; 3] {
        self.model.body_mass()
    }
    #[inline]
    fn coeffs(&self, t: f64) -> [f64; INSTANT_LEN] {
        self.model.forcing.at(self.model.plain.omega0() * t)
    }
    #[inline]
    fn eval(&self, c: &[f64; INSTANT_LEN], y: &[f64; 3], gradient: bool) -> Parts<3> {
        let (r, mt) = self.model.forces(c, *y);
        let ry = if gradient { self.model.force_gradient(c, *y) } else { [[0.0; 3]; 3] };
        Parts { r, mt, ry }
    }
    fn layout(&self) -> Layout {
        Layout { omega1: 2, v: 1, u: Some(0) }
    }
    fn scales(&self) -> [f64; 3] {
        self.scales
    }
    fn is_limit(&self, y: &[f64; 3]) -> bool {
        // the planar averages are v|v|: a backward root is no limit of v² drag
        !(self.model.plain.drag() == Drag::Square && y[1] < 0.0)
    }
    fn kinks(&self) -> Vec<usize> {
        let m = &self.model;
        let (lateral, lift, yaw) = m.sign_terms();
        let mut k = Vec::new();
        if lateral {
            k.push(0);
        }
        if lift || m.plain.drag() == Drag::Abs {
            k.push(1);
        }
        if yaw {
            k.push(2);
        }
        k
    }
}

/// LU factors of a small matrix with partial pivoting (`None` if singular).
struct Lu<const N: usize> {
    a: [[f64; N]; N],
    piv: [usize; N],
}

impl<const N: usize> Lu<N> {
    #[inline]
    fn new(mut a: [[f64; N]; N]) -> Option<Lu<N>> {
        let mut piv = [0usize; N];
        for k in 0..N {
            let mut p = k;
            for i in k + 1..N {
                if a[i][k].abs() > a[p][k].abs() {
                    p = i;
                }
            }
            if a[p][k] == 0.0 || !a[p][k].is_finite() {
                return None;
            }
            a.swap(k, p);
            piv[k] = p;
            let pivot = a[k];
            for row in a.iter_mut().skip(k + 1) {
                let l = row[k] / pivot[k];
                row[k] = l;
                for (x, p) in row.iter_mut().zip(&pivot).skip(k + 1) {
                    *x -= l * p;
                }
            }
        }
        Some(Lu { a, piv })
    }

    #[inline]
    fn solve(&self, mut b: [f64; N]) -> [f64; N] {
        for k in 0..N {
            b.swap(k, self.piv[k]);
            for i in k + 1..N {
                b[i] -= self.a[i][k] * b[k];
            }
        }
        for k in (0..N).rev() {
            for j in k + 1..N {
                b[k] -= self.a[k][j] * b[j];
            }
            b[k] /= self.a[k][k];
        }
        b
    }
}

/// `diag(mb) − λ·mt`.
#[inline]
fn scaled_mass<const N: usize>(mb: &[f64; N], mt: &[[f64; N]; N], lambda: f64) -> [[f64; N]; N] {
    let mut m = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            m[i][j] = -lambda * mt[i][j];
        }
        m[i][i] += mb[i];
    }
    m
}

/// One beat cut into Dormand–Prince steps, with the plant's coefficients at every
/// node of every step: integrating on it evaluates no forcing. The beat map on a
/// fixed grid is a smooth function of the start and of `λ`, and the variational
/// equations integrated on the same grid give its exact derivatives, so Newton's
/// method on it converges quadratically.
struct Grid<C> {
    /// `(t, h)` of each step.
    steps: Vec<(f64, f64)>,
    /// The coefficients at `t` and at `t + c·h` for the nodes `c2..c5`.
    nodes: Vec<[C; 5]>,
    /// At the end of the beat.
    end: C,
}

impl<C: Copy> Grid<C> {
    /// `m` equal steps over the beat of `p`.
    fn uniform<const N: usize, P: Plant<N, Coeffs = C>>(p: &P, m: usize) -> Grid<C> {
        let beat = p.beat();
        let h = beat / m as f64;
        let steps: Vec<(f64, f64)> =
            (0..m).map(|k| (k as f64 * h, if k + 1 == m { beat - k as f64 * h } else { h })).collect();
        Grid::tabulate(p, steps)
    }

    /// The coefficients at the nodes of `steps`.
    fn tabulate<const N: usize, P: Plant<N, Coeffs = C>>(p: &P, steps: Vec<(f64, f64)>) -> Grid<C> {
        let nodes = steps
            .iter()
            .map(|&(t, h)| {
                let [a, b, c, d] = DP_NODES.map(|cn| p.coeffs(t + cn * h));
                [p.coeffs(t), a, b, c, d]
            })
            .collect();
        Grid { steps, nodes, end: p.coeffs(p.beat()) }
    }

    /// The grid with a step boundary at every time of `cuts` (sorted) that falls
    /// inside a step: the cut steps' pieces tabulated anew, the others kept.
    fn split<const N: usize, P: Plant<N, Coeffs = C>>(&self, p: &P, cuts: &[f64]) -> (Grid<C>, usize) {
        let mut steps = Vec::with_capacity(self.steps.len() + cuts.len());
        let mut nodes = Vec::with_capacity(self.steps.len() + cuts.len());
        let mut tabulated = 0;
        for (k, &(t, h)) in self.steps.iter().enumerate() {
            let inside: Vec<f64> = cuts.iter().copied().filter(|&c| c > t + 1e-9 * h && c < t + h - 1e-9 * h).collect();
            if inside.is_empty() {
                steps.push((t, h));
                nodes.push(self.nodes[k]);
                continue;
            }
            let mut a = t;
            for b in inside.into_iter().chain(std::iter::once(t + h)) {
                let piece = (a, b - a);
                let [n1, n2, n3, n4] = DP_NODES.map(|cn| p.coeffs(piece.0 + cn * piece.1));
                let n0 = if a == t { self.nodes[k][0] } else { p.coeffs(a) };
                nodes.push([n0, n1, n2, n3, n4]);
                tabulated += 5;
                steps.push(piece);
                a = b;
            }
        }
        (Grid { steps, nodes, end: self.end }, tabulated)
    }

    /// Integrate `y′ = rate(c, y)` over the grid from `y0`; `step` sees each step
    /// with its continuous extension. `None` if the state became non-finite.
    fn run<const A: usize>(
        &self,
        rate: impl Fn(&C, &State<A>) -> State<A>,
        y0: State<A>,
        mut step: impl FnMut(&Step<A>),
    ) -> Option<State<A>> {
        let mut y = y0;
        let mut k1 = rate(&self.nodes[0][0], &y);
        for (k, &(t, h)) in self.steps.iter().enumerate() {
            let end = self.nodes.get(k + 1).map_or(&self.end, |n| &n[0]);
            let nodes = &self.nodes[k];
            let (y1, ks) = dp_stages(|i, z| rate(if i < 4 { &nodes[i + 1] } else { end }, z), h, &y, &k1);
            if !y1.iter().all(|x| x.is_finite()) {
                return None;
            }
            step(&Step::dense(t, h, h, &y, &y1, &ks));
            y = y1;
            k1 = ks[6];
        }
        Some(y)
    }
}

/// Where the components `kinks` of the state `y0 + λ·w(t)` change sign over the
/// steps' continuous extensions (`w` the first `N` components): each sign change
/// of one of a step's four quarters, located by bisection; sorted.
fn crossings<const N: usize, const A: usize>(
    steps: &[Step<A>],
    y0: &[f64; N],
    lambda: f64,
    kinks: &[usize],
) -> Vec<f64> {
    let mut out = Vec::new();
    for st in steps {
        for &i in kinks {
            let f = |t: f64| y0[i] + lambda * st.at(t)[i];
            for q in 0..4 {
                let (mut a, mut b) = (st.t + st.h * q as f64 / 4.0, st.t + st.h * (q + 1) as f64 / 4.0);
                let (mut fa, fb) = (f(a), f(b));
                if fa == 0.0 || fa.signum() == fb.signum() {
                    continue;
                }
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    let fm = f(m);
                    if fm == 0.0 {
                        a = m;
                        b = m;
                        break;
                    }
                    if fm.signum() == fa.signum() {
                        a = m;
                        fa = fm;
                    } else {
                        b = m;
                    }
                }
                out.push(0.5 * (a + b));
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// The scaled equations with their variational equations at `(y0, λ)`: `A = N +
/// N² + N` components (`w`, `∂w/∂y0` row-major, `∂w/∂λ`) at coefficients `c`.
#[inline]
fn augmented<const N: usize, const A: usize, P: Plant<N>>(
    p: &P,
    mb: &[f64; N],
    y0: &[f64; N],
    lambda: f64,
    c: &P::Coeffs,
    z: &State<A>,
) -> State<A> {
    let mut y = *y0;
    for i in 0..N {
        y[i] += lambda * z[i];
    }
    let parts = p.eval(c, &y, true);
    let mut out = [0.0; A];
    let Some(lu) = Lu::new(scaled_mass(mb, &parts.mt, lambda)) else {
        return [f64::NAN; A];
    };
    let a = lu.solve(parts.r);
    out[..N].copy_from_slice(&a);
    // Ẇ = m⁻¹·ry·(I + λW), column by column
    for j in 0..N {
        let mut col = [0.0; N];
        for (i, ci) in col.iter_mut().enumerate() {
            let mut s = parts.ry[i][j];
            for k in 0..N {
                s += lambda * parts.ry[i][k] * z[N + k * N + j];
            }
            *ci = s;
        }
        let col = lu.solve(col);
        for i in 0..N {
            out[N + i * N + j] = col[i];
        }
    }
    // ẇλ = m⁻¹·(mt·a + ry·(w + λ wλ))
    let mut b = [0.0; N];
    for (i, bi) in b.iter_mut().enumerate() {
        let mut s = 0.0;
        for k in 0..N {
            s += parts.mt[i][k] * a[k] + parts.ry[i][k] * (z[k] + lambda * z[N + N * N + k]);
        }
        *bi = s;
    }
    let b = lu.solve(b);
    out[N + N * N..].copy_from_slice(&b);
    out
}

/// The scaled beat map and its derivatives at one point.
#[derive(Debug, Clone, Copy)]
struct MapValue<const N: usize> {
    /// `G(y0, λ) = w(T0)`.
    g: [f64; N],
    /// `∂G/∂y0`.
    gy: [[f64; N]; N],
    /// `∂G/∂λ`.
    gl: [f64; N],
}

fn unpack<const N: usize, const A: usize>(z: &State<A>) -> MapValue<N> {
    let mut m = MapValue { g: [0.0; N], gy: [[0.0; N]; N], gl: [0.0; N] };
    for i in 0..N {
        m.g[i] = z[i];
        m.gl[i] = z[N + N * N + i];
        for j in 0..N {
            m.gy[i][j] = z[N + i * N + j];
        }
    }
    m
}

/// The error scales of the augmented state.
fn augmented_scale<const N: usize, const A: usize>(sc: &[f64; N]) -> State<A> {
    let mut scale = [0.0; A];
    for i in 0..N {
        scale[i] = sc[i];
        scale[N + N * N + i] = sc[i];
        for j in 0..N {
            scale[N + i * N + j] = sc[i] / sc[j];
        }
    }
    scale
}

/// How a continuation is run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Accuracy of the beat map at the reported orbits (relative to the state's
    /// scale): [`DEFAULT_ACCURACY`].
    pub accuracy: f64,
    /// Equal Dormand–Prince steps per beat along the branch between the reported
    /// orbits (the branch only has to be followed there; each reported orbit is
    /// converged on a grid of its own, adapted to `accuracy`).
    pub path_steps: usize,
}

impl Default for Options {
    fn default() -> Options {
        Options { accuracy: DEFAULT_ACCURACY, path_steps: 16 }
    }
}

/// Why an averaged root has no periodic turn at the body's inertia.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Failure {
    /// The branch turns back in `λ` before reaching the body's inertia (a fold at
    /// `λ`): no periodic orbit continues this root there.
    Fold {
        /// The largest `λ` reached.
        lambda: f64,
    },
    /// The velocities grow without bound along the branch (or the beat's
    /// integration blows up) at `λ`.
    Diverged {
        /// The `λ` reached.
        lambda: f64,
    },
    /// Newton's method stopped converging at every step size tried, at `λ`.
    Stalled {
        /// The `λ` reached.
        lambda: f64,
    },
    /// The averaged root is a multiple root (its balance Jacobian singular): no
    /// single branch starts there.
    Singular,
    /// With `v|v|` drag, a root that swims backwards is not a steady state of the
    /// heavy-body limit (the averaged model's drag is `v²`).
    NotALimit,
}

impl Failure {
    /// The `λ` the continuation reached (`None` if it could not start).
    pub fn lambda(&self) -> Option<f64> {
        match *self {
            Failure::Fold { lambda } | Failure::Diverged { lambda } | Failure::Stalled { lambda } => Some(lambda),
            Failure::Singular | Failure::NotALimit => None,
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Fold { lambda } => write!(f, "fold at lambda = {lambda:.4}"),
            Failure::Diverged { lambda } => write!(f, "diverged at lambda = {lambda:.4}"),
            Failure::Stalled { lambda } => write!(f, "Newton stalled at lambda = {lambda:.4}"),
            Failure::Singular => write!(f, "multiple averaged root: no branch starts there"),
            Failure::NotALimit => write!(f, "backward root: not a limit with v|v| drag"),
        }
    }
}

/// A periodic orbit converged at a reported `λ`, with the grid it was converged on.
pub struct Orbit<const N: usize, C> {
    /// The state at beat phase 0.
    pub y0: [f64; N],
    /// The inertia scale (1: the body itself).
    pub lambda: f64,
    /// `∂G/∂y0` there (the monodromy is `I + λ·gy`).
    gy: [[f64; N]; N],
    /// `λ·|G|` on the grid, relative to the state's scale: `|P(y0) − y0|`.
    residual: f64,
    /// `λ·|G|` integrated at a tenth of the grid's tolerance: the beat map's error.
    map_error: f64,
    /// Continuation steps taken to get here.
    steps: usize,
    /// Evaluations of the forcing.
    evaluations: u64,
    grid: Grid<C>,
}

/// The scale of the continuation's variables: the root's own size, at least a
/// tenth of the plant's error scale.
fn variable_scale<const N: usize>(p: &impl Plant<N>, root: &[f64; N]) -> [f64; N] {
    let sc = p.scales();
    let l = p.layout();
    let speed = root[l.v].hypot(l.u.map_or(0.0, |k| root[k]));
    let mut s = [0.0; N];
    for (i, si) in s.iter_mut().enumerate() {
        *si = if i == l.omega1 { root[i].abs().max(0.1 * sc[i]) } else { speed.max(0.1 * sc[i]) };
    }
    s
}

/// Largest component of the state, relative to the variables' scale, before the
/// branch counts as diverged.
const DIVERGED: f64 = 1e3;

/// The integration tolerance that gives the beat map `accuracy` (measured, docs/periodic.md).
fn tolerance_for(accuracy: f64) -> f64 {
    0.5 * accuracy
}

/// The continuation's workspace on one branch.
struct Branch<'a, const N: usize, const A: usize, P: Plant<N>> {
    p: &'a P,
    mb: [f64; N],
    s: [f64; N],
    evaluations: u64,
}

/// A corrector's outcome.
struct Corrected<const N: usize> {
    x: [f64; N],
    lambda: f64,
    map: MapValue<N>,
    iterations: usize,
}

impl<'a, const N: usize, const A: usize, P: Plant<N>> Branch<'a, N, A, P> {
    fn new(p: &'a P, scale_root: &[f64; N]) -> Self {
        Branch { p, mb: p.body_mass(), s: variable_scale(p, scale_root), evaluations: 0 }
    }

    fn unscale(&self, x: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| x[i] * self.s[i])
    }

    /// The beat map and its derivatives on `grid`.
    fn map(&self, grid: &Grid<P::Coeffs>, y0: &[f64; N], lambda: f64) -> Option<MapValue<N>> {
        let (p, mb) = (self.p, &self.mb);
        let z = grid.run(|c, z| augmented::<N, A, P>(p, mb, y0, lambda, c, z), [0.0; A], |_| {})?;
        Some(unpack(&z))
    }

    /// Where the kinks of the right-hand side fall along the orbit from `y0` on `grid`.
    fn kinks_on(&self, grid: &Grid<P::Coeffs>, y0: &[f64; N], lambda: f64, kinks: &[usize]) -> Option<Vec<f64>> {
        let (p, mb) = (self.p, &self.mb);
        let rate = |c: &P::Coeffs, z: &State<N>| {
            let mut y = *y0;
            for i in 0..N {
                y[i] += lambda * z[i];
            }
            let parts = p.eval(c, &y, false);
            Lu::new(scaled_mass(mb, &parts.mt, lambda)).map_or([f64::NAN; N], |lu| lu.solve(parts.r))
        };
        let mut steps: Vec<Step<N>> = Vec::with_capacity(grid.steps.len());
        grid.run(rate, [0.0; N], |st| steps.push(*st))?;
        Some(crossings(&steps, y0, lambda, kinks))
    }

    /// The beat map by the adaptive integrator at `tol`, with the grid it took (the
    /// forcing evaluated on the accepted steps kept for it). `None` on a blow-up.
    fn adaptive(&mut self, y0: &[f64; N], lambda: f64, tol: f64) -> Option<(MapValue<N>, Grid<P::Coeffs>)> {
        let (p, mb) = (self.p, &self.mb);
        let beat = p.beat();
        // every evaluation's coefficients; an accepted step's are its last six
        let memo: std::cell::RefCell<Vec<(f64, P::Coeffs)>> = std::cell::RefCell::new(Vec::with_capacity(64));
        let first = p.coeffs(0.0);
        let mut nodes: Vec<[P::Coeffs; 5]> = Vec::new();
        let mut steps: Vec<(f64, f64)> = Vec::new();
        let mut start = first;
        let mut aligned = true;
        let rate = |t: f64, z: &State<A>| {
            let c = if t == 0.0 { first } else { p.coeffs(t) };
            memo.borrow_mut().push((t, c));
            augmented::<N, A, P>(p, mb, y0, lambda, &c, z)
        };
        let mut end = None;
        let (counts, blew) = integrate(
            rate,
            [0.0; A],
            beat,
            beat,
            (tol, augmented_scale::<N, A>(&self.s)),
            |st| {
                let mut m = memo.borrow_mut();
                let n = m.len();
                if n >= 6 {
                    let times_ok = DP_NODES
                        .iter()
                        .enumerate()
                        .all(|(i, c)| (m[n - 6 + i].0 - (st.t + c * st.h)).abs() <= 1e-9 * st.h)
                        && (m[n - 1].0 - (st.t + st.h)).abs() <= 1e-9 * st.h;
                    aligned &= times_ok;
                    nodes.push([start, m[n - 6].1, m[n - 5].1, m[n - 4].1, m[n - 3].1]);
                    start = m[n - 1].1;
                } else {
                    aligned = false;
                }
                steps.push((st.t, st.h));
                m.clear();
            },
            |_, _, z| end = Some(*z),
        );
        self.evaluations += counts.evaluations;
        if blew.is_some() {
            return None;
        }
        let z = end?;
        if !z.iter().all(|x| x.is_finite()) {
            return None;
        }
        let grid = if aligned {
            Grid { steps, nodes, end: start }
        } else {
            self.evaluations += 5 * steps.len() as u64 + 1;
            Grid::tabulate(p, steps)
        };
        Some((unpack(&z), grid))
    }

    /// Scaled residual and Jacobian `[F_x | F_λ]` (`N × (N+1)`, row-major).
    fn scaled(&self, m: &MapValue<N>) -> ([f64; N], Vec<f64>) {
        let f: [f64; N] = std::array::from_fn(|i| m.g[i] / self.s[i]);
        let mut jac = vec![0.0; N * (N + 1)];
        for i in 0..N {
            for j in 0..N {
                jac[i * (N + 1) + j] = m.gy[i][j] * self.s[j] / self.s[i];
            }
            jac[i * (N + 1) + N] = m.gl[i] / self.s[i];
        }
        (f, jac)
    }

    /// The unit tangent at a point: the null vector of `[F_x | F_λ]`, on the side of
    /// `previous` (bordered with it).
    fn tangent(&self, m: &MapValue<N>, previous: &[f64]) -> Option<Vec<f64>> {
        let (_, jac) = self.scaled(m);
        let n = N + 1;
        let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
        for i in 0..N {
            for j in 0..n {
                a[(i, j)] = jac[i * n + j];
            }
        }
        for j in 0..n {
            a[(N, j)] = previous[j];
        }
        let mut b = nalgebra::DVector::<f64>::zeros(n);
        b[N] = 1.0;
        let t = a.lu().solve(&b)?;
        let norm = t.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        let t: Vec<f64> = t.iter().map(|x| x / norm).collect();
        let dot: f64 = t.iter().zip(previous).map(|(a, b)| a * b).sum();
        Some(if dot < 0.0 { t.iter().map(|x| -x).collect() } else { t })
    }

    /// One Newton correction from the map `m` at `(x, λ)`: at fixed `λ` (`plane =
    /// None`), else on the hyperplane through `xp` normal to `t`.
    fn newton_step(
        &self,
        m: &MapValue<N>,
        x: &[f64; N],
        lambda: f64,
        plane: Option<(&[f64], &[f64])>,
    ) -> Option<Vec<f64>> {
        let n = N + 1;
        let (f, jac) = self.scaled(m);
        let delta: Vec<f64> = match plane {
            None => {
                let a = nalgebra::DMatrix::<f64>::from_fn(N, N, |i, j| jac[i * n + j]);
                let b = nalgebra::DVector::<f64>::from_fn(N, |i, _| -f[i]);
                let mut d: Vec<f64> = a.lu().solve(&b)?.iter().copied().collect();
                d.push(0.0);
                d
            }
            Some((t, xp)) => {
                let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
                for i in 0..N {
                    for j in 0..n {
                        a[(i, j)] = jac[i * n + j];
                    }
                }
                let mut b = nalgebra::DVector::<f64>::zeros(n);
                let mut along = 0.0;
                for j in 0..n {
                    a[(N, j)] = t[j];
                    let here = if j < N { x[j] } else { lambda };
                    along += t[j] * (here - xp[j]);
                }
                for i in 0..N {
                    b[i] = -f[i];
                }
                b[N] = -along;
                a.lu().solve(&b)?.iter().copied().collect()
            }
        };
        delta.iter().all(|d| d.is_finite()).then_some(delta)
    }

    /// Newton's method on `grid` from `(x, λ)`, from the map `first` there if given.
    /// Converged when the scaled correction is below `tol_x`. On the branch (with
    /// `plane`) the corrector must contract by half at every step and its first
    /// correction stay within the step, so that it cannot jump to a neighbouring
    /// branch; at a fixed `λ` (the landing at a reported orbit, from a point on the
    /// branch) it may contract more slowly — near a fold the Jacobian is nearly
    /// singular — but must contract.
    #[allow(clippy::too_many_arguments)]
    fn correct(
        &mut self,
        grid: &Grid<P::Coeffs>,
        mut x: [f64; N],
        mut lambda: f64,
        plane: Option<(&[f64], &[f64])>,
        tol_x: f64,
        max_iter: usize,
        step: f64,
        mut first: Option<MapValue<N>>,
    ) -> Option<Corrected<N>> {
        let mut last = f64::INFINITY;
        for it in 0..max_iter {
            let m = match first.take() {
                Some(m) => m,
                None => {
                    self.evaluations += 6 * grid.steps.len() as u64;
                    self.map(grid, &self.unscale(&x), lambda)?
                }
            };
            let delta = self.newton_step(&m, &x, lambda, plane)?;
            let size = delta.iter().fold(0.0f64, |s, d| s.max(d.abs()));
            let rate = if plane.is_some() { 0.5 } else { 0.9 };
            if it > 0 && size > rate * last.max(tol_x) {
                return None;
            }
            if plane.is_some() && it == 0 && size > step.max(1e-3) {
                return None;
            }
            last = size;
            for i in 0..N {
                x[i] += delta[i];
            }
            lambda += delta[N];
            if size <= tol_x {
                return Some(Corrected { x, lambda, map: m, iterations: it + 1 });
            }
            if x.iter().any(|c| c.abs() > DIVERGED) {
                return None;
            }
        }
        None
    }

    /// Converge the orbit near `x` at `λ` to the beat map's `accuracy`: Newton's
    /// method on the grid the adaptive integrator takes from `x`, then the map's
    /// error from a tenth of its tolerance (and a tighter grid while it exceeds
    /// `accuracy`).
    fn converge(&mut self, x: [f64; N], lambda: f64, accuracy: f64, steps: usize) -> Option<Orbit<N, P::Coeffs>> {
        let kinks = self.p.kinks();
        let mut tol = tolerance_for(accuracy);
        let mut x = x;
        for _ in 0..3 {
            let (m0, mut grid) = self.adaptive(&self.unscale(&x), lambda, tol)?;
            let mut first = Some(m0);
            let mut cuts: Vec<f64> = Vec::new();
            let mut c;
            // Newton's method on the grid, a step boundary at every kink of the orbit
            // (found again on the converged orbit until the kinks stay put)
            let mut rounds = 0;
            loop {
                c = self.correct(&grid, x, lambda, None, 1e-13, 24, 0.0, first.take())?;
                x = c.x;
                if kinks.is_empty() {
                    break;
                }
                let here = self.kinks_on(&grid, &self.unscale(&x), lambda, &kinks)?;
                let beat = self.p.beat();
                let settled =
                    here.len() == cuts.len() && here.iter().zip(&cuts).all(|(a, b)| (a - b).abs() <= 1e-12 * beat);
                if settled || rounds == 4 {
                    break;
                }
                rounds += 1;
                let (split, tabulated) = grid.split(self.p, &here);
                self.evaluations += tabulated as u64;
                grid = split;
                cuts = here;
            }
            let y = self.unscale(&c.x);
            // the last iterate's map: its residual bounds the converged point's (whose
            // correction was below 1e-13), its Jacobian is the monodromy's to that
            let m = c.map;
            let residual = (0..N).map(|i| lambda * m.g[i].abs() / self.s[i]).fold(0.0, f64::max);
            let fine = self.fine_map(&y, lambda, 0.3 * tol, &cuts)?;
            let map_error = (0..N).map(|i| lambda * fine[i].abs() / self.s[i]).fold(0.0, f64::max);
            if map_error <= accuracy || tol <= 1e-15 {
                return Some(Orbit {
                    y0: y,
                    lambda,
                    gy: m.gy,
                    residual,
                    map_error,
                    steps,
                    evaluations: self.evaluations,
                    grid,
                });
            }
            tol *= 0.1;
        }
        None
    }

    /// `G(y0, λ)` alone at `tol` (the map's error check): by the adaptive
    /// integrator, or, with kinks at `cuts`, on its steps cut there.
    fn fine_map(&mut self, y0: &[f64; N], lambda: f64, tol: f64, cuts: &[f64]) -> Option<[f64; N]> {
        let (p, mb) = (self.p, &self.mb);
        let accel = |c: &P::Coeffs, z: &State<N>| {
            let mut y = *y0;
            for i in 0..N {
                y[i] += lambda * z[i];
            }
            let parts = p.eval(c, &y, false);
            Lu::new(scaled_mass(mb, &parts.mt, lambda)).map_or([f64::NAN; N], |lu| lu.solve(parts.r))
        };
        let rate = |t: f64, z: &State<N>| accel(&p.coeffs(t), z);
        let beat = p.beat();
        let mut end = None;
        let mut steps: Vec<(f64, f64)> = Vec::new();
        let (counts, blew) = integrate(
            rate,
            [0.0; N],
            beat,
            beat,
            (tol, self.s),
            |st| steps.push((st.t, st.h)),
            |_, _, z| end = Some(*z),
        );
        self.evaluations += counts.evaluations;
        if blew.is_some() {
            return None;
        }
        if !cuts.is_empty() {
            let grid = Grid::tabulate(p, steps);
            let (grid, _) = grid.split(p, cuts);
            self.evaluations += 6 * grid.steps.len() as u64;
            end = grid.run(accel, [0.0; N], |_| {});
        }
        end.filter(|z: &[f64; N]| z.iter().all(|x| x.is_finite()))
    }
}

/// Follow the branch of the averaged root `root` (a state of `p`'s layout) from
/// `λ = 0` through every `λ` of `targets` (increasing, positive), returning the
/// orbit at each, or why the branch ends before the next one. The orbits at the
/// targets are converged to the beat map's `opts.accuracy`.
pub fn continue_root<const N: usize, const A: usize, P: Plant<N>>(
    p: &P,
    root: &[f64; N],
    targets: &[f64],
    opts: &Options,
) -> (Vec<Orbit<N, P::Coeffs>>, Option<Failure>) {
    let mut br = Branch::<N, A, P>::new(p, root);
    let n = N + 1;
    let path = Grid::uniform(p, opts.path_steps.max(4));
    br.evaluations += 5 * path.steps.len() as u64 + 1;
    let path_x = 1e-6;
    let mut out = Vec::with_capacity(targets.len());
    // the heavy-body limit: the averaged root, corrected on the path's grid
    let x0: [f64; N] = std::array::from_fn(|i| root[i] / br.s[i]);
    let Some(start) = br.correct(&path, x0, 0.0, None, 1e-10, 8, 0.0, None) else {
        return (out, Some(Failure::Singular));
    };
    let mut e_lambda = vec![0.0; n];
    e_lambda[N] = 1.0;
    let Some(mut t) = br.tangent(&start.map, &e_lambda) else {
        return (out, Some(Failure::Singular));
    };
    let (mut x, mut lambda) = (start.x, 0.0);
    let (h_min, h_max) = (1e-6, 1.0);
    let mut h = 0.3;
    let mut steps = 0usize;
    let mut target = 0usize;
    let mut lambda_max = 0.0f64;
    let here = |x: &[f64; N], lambda: f64, j: usize| if j < N { x[j] } else { lambda };
    while target < targets.len() {
        steps += 1;
        if steps > 2000 {
            return (out, Some(Failure::Stalled { lambda }));
        }
        let goal = targets[target];
        // landing on the target: correct at that λ from the predictor cut there
        if t[N] > 0.0 && lambda + h * t[N] >= goal {
            let cut = (goal - lambda) / t[N];
            let guess: [f64; N] = std::array::from_fn(|i| x[i] + cut * t[i]);
            match br.correct(&path, guess, goal, None, path_x, 8, cut, None) {
                Some(c) => {
                    let Some(orbit) = br.converge(c.x, goal, opts.accuracy, steps) else {
                        return (out, Some(Failure::Stalled { lambda: goal }));
                    };
                    out.push(orbit);
                    let Some(tn) = br.tangent(&c.map, &t) else {
                        return (out, Some(Failure::Stalled { lambda: goal }));
                    };
                    x = c.x;
                    lambda = goal;
                    lambda_max = lambda_max.max(goal);
                    t = tn;
                    target += 1;
                    continue;
                }
                None => {
                    h = 0.5 * cut.min(h);
                    if h < h_min {
                        return (out, Some(Failure::Stalled { lambda }));
                    }
                    continue;
                }
            }
        }
        let xp: Vec<f64> = (0..n).map(|j| here(&x, lambda, j) + h * t[j]).collect();
        let xpa: [f64; N] = std::array::from_fn(|i| xp[i]);
        let outcome = br.correct(&path, xpa, xp[N], Some((&t, &xp)), path_x, 7, h, None);
        let accepted = outcome.and_then(|c| {
            let tn = br.tangent(&c.map, &t)?;
            let cos: f64 = tn.iter().zip(&t).map(|(a, b)| a * b).sum();
            (cos >= 0.9 || h <= 4.0 * h_min).then_some((c, tn))
        });
        match accepted {
            None => {
                h *= 0.5;
                if h < h_min {
                    let diverged = x.iter().any(|c| c.abs() > 0.5 * DIVERGED);
                    return (
                        out,
                        Some(if diverged { Failure::Diverged { lambda } } else { Failure::Stalled { lambda } }),
                    );
                }
            }
            Some((c, tn)) => {
                if c.x.iter().any(|v| v.abs() > DIVERGED) {
                    return (out, Some(Failure::Diverged { lambda: c.lambda }));
                }
                if tn[N] <= 0.0 {
                    // λ turned back: the fold's λ from the cubic through both ends
                    let fold = fold_lambda(lambda, t[N], c.lambda, tn[N], h);
                    return (out, Some(Failure::Fold { lambda: fold.max(lambda_max).max(c.lambda) }));
                }
                x = c.x;
                lambda = c.lambda;
                lambda_max = lambda_max.max(lambda);
                t = tn;
                h = match c.iterations {
                    0..=2 => (2.0 * h).min(h_max),
                    3 => (1.4 * h).min(h_max),
                    4 => h,
                    _ => 0.6 * h,
                };
            }
        }
    }
    (out, None)
}

/// The largest `λ` of the cubic Hermite interpolant of `λ(s)` on `[0, h]` with
/// values `l0`, `l1` and slopes `d0 > 0`, `d1 ≤ 0`.
fn fold_lambda(l0: f64, d0: f64, l1: f64, d1: f64, h: f64) -> f64 {
    let mut best = l0.max(l1);
    for k in 1..64 {
        let u = k as f64 / 64.0;
        let (u2, u3) = (u * u, u * u * u);
        let (h00, h10, h01, h11) = (2.0 * u3 - 3.0 * u2 + 1.0, u3 - 2.0 * u2 + u, -2.0 * u3 + 3.0 * u2, u3 - u2);
        best = best.max(h00 * l0 + h10 * h * d0 + h01 * l1 + h11 * h * d1);
    }
    best
}

/// Continue an orbit of a neighbouring gait point: Newton's method at `λ` from
/// `guess` on `p` (the sweeps' step along the swept parameter). `None` if it does
/// not converge (the caller then continues in `λ` from the averaged root).
pub fn refine<const N: usize, const A: usize, P: Plant<N>>(
    p: &P,
    guess: &[f64; N],
    scale_root: &[f64; N],
    lambda: f64,
    opts: &Options,
) -> Option<Orbit<N, P::Coeffs>> {
    let mut br = Branch::<N, A, P>::new(p, scale_root);
    let x0: [f64; N] = std::array::from_fn(|i| guess[i] / br.s[i]);
    br.converge(x0, lambda, opts.accuracy, 0)
}

/// A periodic steady turn: the orbit's cycle means and what it does within the beat.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodicTurn {
    /// Cycle mean of the turn rate: the heading's change over a beat divided by the beat (rad/s).
    pub omega1: f64,
    /// Cycle mean of the speed along the heading (m/s).
    pub v: f64,
    /// Cycle mean of the sway velocity (m/s; the planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<f64>,
    /// Mean drift angle `atan2(mean u, mean v)` (rad; the planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// Signed radius of the circle through the beat-start positions (m), from the
    /// beat's rotation and chord, signed as `v/ω1`; `None` when straight.
    #[serde(rename = "R")]
    pub radius: Option<f64>,
    /// `2π/|mean ω1|` (s); `None` when straight.
    #[serde(rename = "T1")]
    pub period: Option<f64>,
    /// `|mean ω1|/ω0`.
    pub beat_ratio: f64,
    /// `beat_ratio ≤` [`MAX_BEAT_RATIO`].
    pub valid: bool,
    /// Whether the mean speed is forward.
    pub physical: bool,
    /// Peak-to-peak ω1 within the beat (rad/s).
    pub pp_omega1: f64,
    /// Peak-to-peak v within the beat (m/s).
    pub pp_v: f64,
    /// Peak-to-peak u within the beat (m/s; the planar body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pp_u: Option<f64>,
    /// The Floquet multipliers of the beat map `[re, im]`, by modulus (largest first).
    pub multipliers: Vec<[f64; 2]>,
    /// Stable if every multiplier lies inside the unit circle, unstable if every one
    /// outside, a saddle if some inside and some outside, marginal if one is within
    /// [`MARGINAL_MULTIPLIER`] of it.
    pub stability: Stability,
    /// The averaged root's stability class (beside it, for comparison).
    pub averaged_stability: Stability,
    /// Index of the averaged root it continues (in the order `roots` lists them).
    pub root: usize,
    /// The state at beat phase 0: `(v, ω1)`, or `(u, v, ω1)` for the planar body.
    pub start: Vec<f64>,
    /// `|P(y0) − y0|` of the beat map `P`, relative to the state's scale.
    pub residual: f64,
    /// Estimated error of the beat map (its value at the tolerance used against a
    /// hundred times tighter), relative to the state's scale.
    pub map_error: f64,
    /// The inertia scale of this orbit (1: the body itself).
    pub lambda: f64,
    /// Continuation steps from the averaged root (0 when continued from a neighbour).
    pub steps: usize,
    /// Evaluations of the right-hand side (the beat maps and their Jacobians).
    pub evaluations: u64,
}

/// The stability of Floquet multipliers.
pub fn floquet_class(multipliers: &[[f64; 2]]) -> Stability {
    let moduli: Vec<f64> = multipliers.iter().map(|m| m[0].hypot(m[1])).collect();
    if moduli.iter().any(|r| !r.is_finite() || (r - 1.0).abs() <= MARGINAL_MULTIPLIER) {
        Stability::Marginal
    } else if moduli.iter().all(|&r| r < 1.0) {
        Stability::Stable
    } else if moduli.iter().all(|&r| r > 1.0) {
        Stability::Unstable
    } else {
        Stability::Saddle
    }
}

/// Eigenvalues `[re, im]` of a 2 × 2 or 3 × 3 matrix, largest modulus first.
fn eigenvalues<const N: usize>(a: &[[f64; N]; N]) -> Vec<[f64; 2]> {
    let mut ev: Vec<[f64; 2]> = match N {
        2 => {
            let (tr, det) = (a[0][0] + a[1][1], a[0][0] * a[1][1] - a[0][1] * a[1][0]);
            let disc = 0.25 * tr * tr - det;
            if disc >= 0.0 {
                // the larger root without cancellation, the other from the product
                let r1 = 0.5 * tr + disc.sqrt().copysign(tr);
                let r2 = if r1 != 0.0 { det / r1 } else { 0.0 };
                vec![[r1, 0.0], [r2, 0.0]]
            } else {
                let im = (-disc).sqrt();
                vec![[0.5 * tr, im], [0.5 * tr, -im]]
            }
        }
        3 => {
            let m: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| a[i][j]));
            crate::numerics::eigen3::eigenvalues(&m).to_vec()
        }
        _ => unreachable!("the plants have two or three velocities"),
    };
    ev.sort_by(|x, y| y[0].hypot(y[1]).total_cmp(&x[0].hypot(x[1])).then(y[1].total_cmp(&x[1])));
    ev
}

/// The cycle means and within-beat ranges of the orbit: the orbit integrated once
/// more on its grid, with the heading and the path.
pub fn describe<const N: usize, P: Plant<N>>(
    p: &P,
    orbit: &Orbit<N, P::Coeffs>,
    averaged: &Turn,
    root_index: usize,
) -> PeriodicTurn {
    let l = p.layout();
    let lambda = orbit.lambda;
    let y0 = orbit.y0;
    let mb = p.body_mass();
    // (w, ψ, x, z, ∫y): at most 3 + 3 + 3 components, in a fixed array of 9
    const S: usize = 9;
    let rate = |c: &P::Coeffs, z: &State<S>| -> State<S> {
        let mut y = y0;
        for i in 0..N {
            y[i] += lambda * z[i];
        }
        let parts = p.eval(c, &y, false);
        let mut out = [0.0; S];
        let a = Lu::new(scaled_mass(&mb, &parts.mt, lambda)).map_or([f64::NAN; N], |lu| lu.solve(parts.r));
        out[..N].copy_from_slice(&a);
        let (v, w1, u) = (y[l.v], y[l.omega1], l.u.map_or(0.0, |k| y[k]));
        let (sp, cp) = z[N].sin_cos();
        out[N] = w1;
        out[N + 1] = -v * sp + u * cp;
        out[N + 2] = v * cp + u * sp;
        for i in 0..N {
            out[N + 3 + i] = y[i];
        }
        out
    };
    let beat = p.beat();
    let mut steps: Vec<Step<S>> = Vec::with_capacity(orbit.grid.steps.len());
    let end = orbit.grid.run(rate, [0.0; S], |st| steps.push(*st)).unwrap_or([f64::NAN; S]);
    let mean = |i: usize| end[N + 3 + i] / beat;
    let (w1, v) = (mean(l.omega1), mean(l.v));
    let u = l.u.map(mean);
    // within the beat, from the continuous extension at 256 points
    let mut lo = [f64::INFINITY; N];
    let mut hi = [f64::NEG_INFINITY; N];
    let mut k = 0;
    for j in 0..=256 {
        let t = beat * j as f64 / 256.0;
        while k + 1 < steps.len() && steps[k].t + steps[k].h < t {
            k += 1;
        }
        if let Some(st) = steps.get(k) {
            let z = st.at(t);
            for i in 0..N {
                let yi = y0[i] + lambda * z[i];
                lo[i] = lo[i].min(yi);
                hi[i] = hi[i].max(yi);
            }
        }
    }
    // the circle through the beat-start positions: chord |d| under the rotation Δψ
    let dpsi = end[N];
    let chord = end[N + 1].hypot(end[N + 2]);
    let sign = if v * w1 < 0.0 { -1.0 } else { 1.0 };
    let half = (0.5 * dpsi).sin().abs();
    let radius = (half > 0.0).then(|| sign * chord / (2.0 * half)).filter(|r| r.abs() <= STRAIGHT_RADIUS);
    let period = radius.map(|_| TAU / w1.abs());
    // the monodromy I + λ·∂G/∂y0
    let mut phi = orbit.gy;
    for (i, row) in phi.iter_mut().enumerate() {
        for e in row.iter_mut() {
            *e *= lambda;
        }
        row[i] += 1.0;
    }
    let multipliers = eigenvalues(&phi);
    let omega0 = TAU / beat;
    PeriodicTurn {
        omega1: w1,
        v,
        u,
        beta: u.map(|u| u.atan2(v)),
        radius,
        period,
        beat_ratio: w1.abs() / omega0,
        valid: w1.abs() / omega0 <= MAX_BEAT_RATIO,
        physical: v > 0.0,
        pp_omega1: hi[l.omega1] - lo[l.omega1],
        pp_v: hi[l.v] - lo[l.v],
        pp_u: l.u.map(|k| hi[k] - lo[k]),
        stability: floquet_class(&multipliers),
        multipliers,
        averaged_stability: averaged.stability,
        root: root_index,
        start: y0.to_vec(),
        residual: orbit.residual,
        map_error: orbit.map_error,
        lambda,
        steps: orbit.steps,
        evaluations: orbit.evaluations,
    }
}

/// The state of an averaged turn in a plant's layout.
pub fn root_state<const N: usize>(p: &impl Plant<N>, t: &Turn) -> [f64; N] {
    let l = p.layout();
    let mut y = [0.0; N];
    y[l.omega1] = t.omega1;
    y[l.v] = t.v;
    if let Some(k) = l.u {
        y[k] = t.planar.map_or(0.0, |p| p.u);
    }
    y
}

/// The periodic turn of the averaged root `turn` (number `index` in its list) at
/// the body's own inertia, or why there is none.
pub fn periodic_turn<const N: usize, const A: usize, P: Plant<N>>(
    p: &P,
    turn: &Turn,
    index: usize,
    opts: &Options,
) -> Result<PeriodicTurn, Failure> {
    let root = root_state(p, turn);
    if !p.is_limit(&root) {
        return Err(Failure::NotALimit);
    }
    let (orbits, failure) = continue_root::<N, A, P>(p, &root, &[1.0], opts);
    match (orbits.first(), failure) {
        (Some(o), _) => Ok(describe(p, o, turn, index)),
        (None, Some(f)) => Err(f),
        (None, None) => Err(Failure::Stalled { lambda: 0.0 }),
    }
}

/// What the periodic turns of a gait point need beyond the model's parameters:
/// the paper's body has no mass in them (the planar body carries its own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// The paper's body: its mass and inertia (`None` for the planar body).
    pub body: Option<crate::simulate::Body>,
    /// The paper's body's drag law: [`Drag::Square`], the averaged model's, by
    /// default (the planar body's drag is `v|v|`, as in its averages).
    pub drag: Drag,
    /// The continuation's accuracy and path.
    pub options: Options,
}

impl Setup {
    /// The paper's body of mass `mass` and inertia `inertia` with the averaged
    /// model's drag, or (both `None`) the planar body's own.
    pub fn new(body: Option<crate::simulate::Body>) -> Setup {
        Setup { body, drag: Drag::Square, options: Options::default() }
    }
}

/// A problem with what the periodic turns were asked with, found before any work.
#[derive(Debug, Clone, PartialEq)]
pub enum SetupError {
    /// The paper's body needs its mass and inertia.
    MissingBody,
    /// The planar body has its own mass and inertia.
    BodyGiven,
    /// A quantity that must be positive and finite is not.
    NotPositive(&'static str, f64),
    /// The accuracy is outside `[MIN_ACCURACY, 1e-4]`.
    Accuracy(f64),
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SetupError::MissingBody => write!(
                f,
                "the periodic turns need the body's mass and inertia: give them (the paper's body has none of its own), or use the planar body"
            ),
            SetupError::BodyGiven => {
                write!(f, "the planar body's own mass and inertia are used (set them as its parameters M and J)")
            }
            SetupError::NotPositive(what, x) => write!(f, "{what} must be positive and finite, got {x}"),
            SetupError::Accuracy(a) => {
                write!(f, "the beat map's accuracy must be within [{MIN_ACCURACY:e}, 1e-4], got {a:e}")
            }
        }
    }
}

impl std::error::Error for SetupError {}

/// The time-domain model of a gait point whose periodic turns are wanted: the
/// paper's body or the planar one.
#[derive(Debug, Clone)]
pub enum Exact {
    /// The paper's body: state `(v, ω1)`.
    Paper(Box<PaperPlant>),
    /// The planar body: state `(u, v, ω1)`.
    Planar(Box<PlanarPlant>),
}

impl Exact {
    /// The time-domain model of `model` at `values` with `setup`'s body, checked.
    pub fn new(model: &crate::Model, values: &[f64], setup: &Setup) -> Result<Exact, SetupError> {
        let a = setup.options.accuracy;
        if !(a.is_finite() && (MIN_ACCURACY..=1e-4).contains(&a)) {
            return Err(SetupError::Accuracy(a));
        }
        let g = model.gait;
        let gv = model.gait_values(values);
        match (model.body_of(values), setup.body) {
            (Some(_), Some(_)) => Err(SetupError::BodyGiven),
            (Some(b), None) => Ok(Exact::Planar(Box::new(PlanarPlant::new(g, gv, &b)))),
            (None, None) => Err(SetupError::MissingBody),
            (None, Some(b)) => {
                for (what, x) in [("the mass", b.mass), ("the inertia", b.inertia)] {
                    if !(x.is_finite() && x > 0.0) {
                        return Err(SetupError::NotPositive(what, x));
                    }
                }
                Ok(Exact::Paper(Box::new(PaperPlant::new(g, gv, b, setup.drag))))
            }
        }
    }

    /// The periodic turn of the averaged root `turn` (number `index` of its list),
    /// continued in the body's inertia from the heavy-body limit.
    pub fn turn(&self, turn: &Turn, index: usize, opts: &Options) -> Result<PeriodicTurn, Failure> {
        match self {
            Exact::Paper(p) => periodic_turn::<2, 8, _>(p.as_ref(), turn, index, opts),
            Exact::Planar(p) => periodic_turn::<3, 15, _>(p.as_ref(), turn, index, opts),
        }
    }

    /// The periodic turn of every root of `report` (in parallel), in its order.
    pub fn turns(&self, report: &crate::turns::Report, opts: &Options) -> Vec<Result<PeriodicTurn, Failure>> {
        use rayon::prelude::*;
        report.roots.par_iter().enumerate().map(|(i, t)| self.turn(t, i, opts)).collect()
    }

    /// The periodic turn of the averaged root `turn` continued from `from`, the
    /// periodic turn of the same branch at a neighbouring gait point: Newton's
    /// method from its start. `None` if it does not converge there.
    pub fn continued(&self, from: &PeriodicTurn, turn: &Turn, index: usize, opts: &Options) -> Option<PeriodicTurn> {
        match self {
            Exact::Paper(p) => {
                let p = p.as_ref();
                let guess = [*from.start.first()?, *from.start.get(1)?];
                let o = refine::<2, 8, _>(p, &guess, &root_state(p, turn), 1.0, opts)?;
                Some(PeriodicTurn { steps: 0, ..describe(p, &o, turn, index) })
            }
            Exact::Planar(p) => {
                let guess = [*from.start.first()?, *from.start.get(1)?, *from.start.get(2)?];
                let p = p.as_ref();
                let o = refine::<3, 15, _>(p, &guess, &root_state(p, turn), 1.0, opts)?;
                Some(PeriodicTurn { steps: 0, ..describe(p, &o, turn, index) })
            }
        }
    }

    /// Follow the branch of `turn` through the inertia scales `lambdas`
    /// (increasing, positive): the periodic turn at each reached, and why the
    /// branch ends if it ends before the last (the averaging studies).
    pub fn along(
        &self,
        turn: &Turn,
        index: usize,
        lambdas: &[f64],
        opts: &Options,
    ) -> (Vec<PeriodicTurn>, Option<Failure>) {
        fn go<const N: usize, const A: usize, P: Plant<N>>(
            p: &P,
            turn: &Turn,
            index: usize,
            lambdas: &[f64],
            opts: &Options,
        ) -> (Vec<PeriodicTurn>, Option<Failure>) {
            let root = root_state(p, turn);
            if !p.is_limit(&root) {
                return (Vec::new(), Some(Failure::NotALimit));
            }
            let (orbits, failure) = continue_root::<N, A, P>(p, &root, lambdas, opts);
            (orbits.iter().map(|o| describe(p, o, turn, index)).collect(), failure)
        }
        match self {
            Exact::Paper(p) => go::<2, 8, _>(p.as_ref(), turn, index, lambdas, opts),
            Exact::Planar(p) => go::<3, 15, _>(p.as_ref(), turn, index, lambdas, opts),
        }
    }
}

impl Exact {
    /// The periodic turn of the averaged root `turn` (number `index` of its list)
    /// on the branch that `from` — the periodic turn of the same averaged branch at
    /// a neighbouring gait point — is on: continued from it by Newton's method, or,
    /// when there is no `from`, when Newton's method fails, when the orbit moved by
    /// more than `guard` relative to its size or when the number of multipliers
    /// outside the unit circle changed (a bifurcation between the two points, where
    /// the neighbour's branch may not be this root's), continued in λ from the root.
    pub fn follow(
        &self,
        turn: &Turn,
        index: usize,
        from: Option<&PeriodicTurn>,
        guard: f64,
        opts: &Options,
    ) -> Result<PeriodicTurn, Failure> {
        let outside = |p: &PeriodicTurn| p.multipliers.iter().filter(|m| m[0].hypot(m[1]) > 1.0).count();
        if let Some(prev) = from {
            if let Some(p) = self.continued(prev, turn, index, opts) {
                let moved = |a: f64, b: f64| (a - b).abs() / (a.abs() + b.abs() + 1e-300);
                let near = moved(p.omega1, prev.omega1) <= guard && moved(p.v, prev.v) <= guard;
                if near && outside(&p) == outside(prev) {
                    return Ok(p);
                }
            }
        }
        self.turn(turn, index, opts)
    }
}

impl PeriodicTurn {
    /// The periodic turn as a [`Turn`] (for the branch tracking, designs and
    /// figures that work on turns): its cycle means, radius, period and Floquet
    /// stability in place of the averaged root `root`'s, the rest kept.
    pub fn as_turn(&self, root: &Turn) -> Turn {
        Turn {
            omega1: self.omega1,
            v: self.v,
            radius: self.radius,
            period: self.period,
            physical: self.physical,
            stability: self.stability,
            beat_ratio: Some(self.beat_ratio),
            valid: Some(self.valid),
            planar: root.planar.map(|p| crate::planar::PlanarTurn {
                u: self.u.unwrap_or(p.u),
                beta: self.beta.unwrap_or(p.beta),
                speed: self.v.hypot(self.u.unwrap_or(0.0)),
                ..p
            }),
            ..*root
        }
    }
}

/// The periodic turn of the averaged root a simulation's cycle means are nearest
/// to (`summary.nearest`), with the simulation's body and drag law — what the
/// simulation should settle into if it settles there. `values` are the gait's
/// (the last stretch's, with a schedule); `None` without a nearest root.
pub fn of_simulation(
    g: &'static crate::gait::GaitSpec,
    values: &[f64],
    opts: &crate::simulate::Options,
    summary: &crate::simulate::Summary,
) -> Option<Outcome> {
    let nearest = summary.nearest.as_ref()?;
    let options = Options::default();
    let exact = match opts.planar_body() {
        None => Exact::Paper(Box::new(PaperPlant::new(g, values, opts.body, opts.drag))),
        Some(body) => Exact::Planar(Box::new(PlanarPlant::with_drag(g, values, &body, opts.drag))),
    };
    Some(exact.turn(&nearest.root, nearest.index, &options))
}
