//! The time-domain model behind the averages: the same Lighthill tail, its force
//! and moment *instantaneous* (nothing averaged), driving a free rigid body that
//! moves along its heading without sideslip. Derivation in `docs/simulation.md`.
//!
//! * Body: mass `M`, yaw inertia `J` about O′; O′ moves at speed `v(t)` along its
//!   heading `ψ(t)`, which turns at `ω1 = ψ̇`; inertial path `ẋ = −v sin ψ`,
//!   `ż = v cos ψ` from `x = z = ψ = 0` (the conventions of eq. 5: on the circle
//!   `ψ = ω1 t`).
//! * Tail: at the phase `s = ω0 t` the generated `instantaneous_with` gives
//!   `(2/m)·F = c(s)·(1, ω1, ω1², v, ω1v, v²) + d(s)·(v̇, ω̇1)` and likewise `(2/m)·τ`;
//!   `d` is the tail's added mass.
//! * Equations of motion: `M v̇ = F − ½ Cd ρ S v|v|` (or `v²`, the averaged model's
//!   drag), `J ω̇1 = τ − γ ω1`, solved for `(v̇, ω̇1)` from the 2 × 2 system at every
//!   evaluation.
//! * With [`Sideslip`] ([`SlipModel`]): O′ may also move at `u` across the heading
//!   against a lateral drag; the tail's lateral force and the `u` terms are the
//!   rest of `instantaneous_with`, the body-frame equations a 3 × 3 system.
//!
//! The phase dependence is tabulated once per run at `N = 2n + 1` equispaced
//! phases (`n` the periodic rule the averaged coefficients use at this point) and
//! evaluated as its trigonometric interpolant, which is exact at the nodes and
//! converges like the periodic rule between them (checked against the direct
//! evaluation in the tests). The integrator is the Dormand–Prince 5(4) pair with
//! its continuous extension, steps landing exactly on every beat boundary.

use std::f64::consts::TAU;

use serde::Serialize;

use crate::gait::{GaitSpec, INSTANT_LEN, INSTANT_PLAIN, INSTANT_TERMS};
use crate::quadrature::OwnedPeriodicRule;
use crate::turns::{Stability, Turn};

/// The tail's instantaneous force coefficients over a beat, as trigonometric
/// interpolants in the phase: `W = 16` the `(2/m)·F`, `(2/m)·τ` coefficients
/// `[c0..c7, C0..C7]` a body without sideslip uses (the default), `W = 39` all of
/// [`GaitSpec::instantaneous_with`] (with the lateral force and the sideslip terms).
#[derive(Debug, Clone)]
pub struct Forcing<const W: usize = 16> {
    /// Number of tabulated phases (odd).
    pub nodes: usize,
    // (the harmonics kept: up to the last above 2e-16 of its coefficient's scale)
    mean: [f64; W],
    /// `(cos, sin)` coefficients of the harmonics 1, 2, … (N − 1)/2.
    harmonics: Vec<([f64; W], [f64; W])>,
}

/// The coefficients a body without sideslip uses, `[c0..c7, C0..C7]`, of the
/// generated instantaneous force and moment.
pub fn without_sideslip(all: &[f64; INSTANT_LEN]) -> [f64; 16] {
    let mut out = [0.0; 16];
    out[..INSTANT_PLAIN].copy_from_slice(&all[..INSTANT_PLAIN]);
    out[INSTANT_PLAIN..].copy_from_slice(&all[INSTANT_TERMS..INSTANT_TERMS + INSTANT_PLAIN]);
    out
}

/// A time rule of one node of weight 1 at phase `s`: the instantaneous values.
pub fn at_phase(s: f64) -> OwnedPeriodicRule {
    OwnedPeriodicRule { phase: vec![s], sin: vec![s.sin()], cos: vec![s.cos()], weight: vec![1.0] }
}

impl Forcing<16> {
    /// Tabulate at `2n + 1` phases, `n` the size of the time rule of the averaged
    /// coefficients at `values` (for the sized gaits, from their time bandwidth).
    pub fn new(g: &GaitSpec, values: &[f64]) -> Forcing {
        let (nt, _) = g.rule_sizes(values);
        Forcing::with_nodes(g, values, 2 * nt + 1)
    }

    /// Tabulate at `nodes` equispaced phases (made odd), the tail by the rule the
    /// averaged coefficients use at `values`.
    pub fn with_nodes(g: &GaitSpec, values: &[f64], nodes: usize) -> Forcing {
        Forcing::tabulate(g, values, nodes, without_sideslip)
    }
}

impl Forcing<INSTANT_LEN> {
    /// All the instantaneous coefficients (sideslip included), at `2n + 1` phases as
    /// [`Forcing::new`].
    pub fn with_sideslip(g: &GaitSpec, values: &[f64]) -> Forcing<INSTANT_LEN> {
        let (nt, _) = g.rule_sizes(values);
        Forcing::tabulate(g, values, 2 * nt + 1, |all| *all)
    }
}

impl Forcing<INSTANT_LEN> {
    /// The coefficients a body without sideslip uses (the same tabulation: the
    /// interpolant is linear in the samples, so this is the [`Forcing::with_nodes`]
    /// of as many phases, with the harmonics the 39 coefficients keep).
    pub fn without_sideslip(&self) -> Forcing {
        Forcing {
            nodes: self.nodes,
            mean: without_sideslip(&self.mean),
            harmonics: self.harmonics.iter().map(|(a, b)| (without_sideslip(a), without_sideslip(b))).collect(),
        }
    }
}

impl<const W: usize> Forcing<W> {
    /// Tabulate `pick` of the generated coefficients at `nodes` equispaced phases
    /// (made odd), the tail by the rule the averaged coefficients use at `values`.
    pub fn tabulate(
        g: &GaitSpec,
        values: &[f64],
        nodes: usize,
        pick: impl Fn(&[f64; INSTANT_LEN]) -> [f64; W],
    ) -> Forcing<W> {
        let n = nodes.max(3) | 1;
        let tail = g.tail_rule(values);
        let grid = crate::quadrature::periodic(n);
        let samples: Vec<[f64; W]> = (0..n)
            .map(|j| {
                let one = OwnedPeriodicRule {
                    phase: vec![grid.phase[j]],
                    sin: vec![grid.sin[j]],
                    cos: vec![grid.cos[j]],
                    weight: vec![1.0],
                };
                pick(&(g.instantaneous_with)(values, &one.as_rule(), &tail.as_rule()))
            })
            .collect();
        let inv = 1.0 / n as f64;
        let mut mean = [0.0; W];
        for f in &samples {
            for k in 0..W {
                mean[k] += f[k] * inv;
            }
        }
        let mut harmonics: Vec<([f64; W], [f64; W])> = (1..=(n - 1) / 2)
            .map(|h| {
                let (mut a, mut b) = ([0.0; W], [0.0; W]);
                for (j, f) in samples.iter().enumerate() {
                    // cos(h s_j), sin(h s_j) exactly from the node table
                    let i = (h * j) % n;
                    let (c, s) = (grid.cos[i], grid.sin[i]);
                    for k in 0..W {
                        a[k] += 2.0 * inv * f[k] * c;
                        b[k] += 2.0 * inv * f[k] * s;
                    }
                }
                (a, b)
            })
            .collect();
        // the harmonics beyond the last one that matters to any coefficient (above
        // the rounding of that coefficient's values, 2e-16 of its largest over the beat) add nothing
        let mut scale = [0.0f64; W];
        for f in &samples {
            for k in 0..W {
                scale[k] = scale[k].max(f[k].abs());
            }
        }
        let matters = |(a, b): &([f64; W], [f64; W])| (0..W).any(|k| a[k].abs() + b[k].abs() > 2e-16 * scale[k]);
        let keep = harmonics.iter().rposition(matters).map_or(0, |i| i + 1);
        harmonics.truncate(keep);
        Forcing { nodes: n, mean, harmonics }
    }

    /// The beat averages of the coefficients (for `W = 16` the averaged model's,
    /// with the tail's mean added mass in entries 6, 7, 14, 15).
    pub fn mean(&self) -> [f64; W] {
        self.mean
    }

    /// Number of harmonics evaluated.
    pub fn harmonics(&self) -> usize {
        self.harmonics.len()
    }

    /// The coefficients at phase `s` (for `W = 16`: `[c0..c7, C0..C7]`).
    #[inline]
    pub fn at(&self, s: f64) -> [f64; W] {
        let (sn, cs) = s.sin_cos();
        let mut out = self.mean;
        let (mut ch, mut sh) = (cs, sn);
        for (a, b) in &self.harmonics {
            for k in 0..W {
                out[k] += a[k] * ch + b[k] * sh;
            }
            let next = ch * cs - sh * sn;
            sh = sh * cs + ch * sn;
            ch = next;
        }
        out
    }
}

/// How the body's drag depends on its speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Drag {
    /// `½ Cd ρ S v|v|`: opposes the motion either way.
    Abs,
    /// `½ Cd ρ S v²`: the averaged model's drag (differs from `Abs` only for `v < 0`).
    Square,
}

/// The rigid body the tail drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Mass `M` (kg).
    pub mass: f64,
    /// Yaw moment of inertia `J` about O′ (kg·m²).
    pub inertia: f64,
}

/// What to simulate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The body.
    pub body: Body,
    /// Initial speed `v` (m/s) and turn rate `ω1` (rad/s).
    pub initial: (f64, f64),
    /// Simulated time (s).
    pub duration: f64,
    /// Interval of the trajectory's samples (s).
    pub sample: f64,
    /// Drag law.
    pub drag: Drag,
    /// Relative tolerance of the integrator (its absolute tolerances are this times
    /// the scales `c` for positions, `c·f` for speeds, 1 rad, `f` for turn rates).
    pub tolerance: f64,
    /// `None`: O′ moves along the heading (the averaged model's assumption); `Some`:
    /// the body may also slip sideways against a lateral drag.
    pub sideslip: Option<Sideslip>,
}

/// A body that may slip sideways — the free planar body of [`crate::planar`], the
/// same body for the time domain and the averages: O′ moves at `u` across its
/// heading (along x′) as well as `v` along it, by Kirchhoff's equations in the body
/// frame with the body's added masses,
/// `(M + m_x) u̇ − (M + m_z) ω1 v = F_x − ½ρS_lat(C_lat|u| + C_L|v|) u`,
/// `(M + m_z) v̇ + (M + m_x) ω1 u = F − D`,
/// `(J + J_a) ω̇1 + (m_z − m_x) u v = τ − γ ω1 − C_M ω1|ω1|`
/// (the tail's forces with its added mass in all three accelerations). With no added
/// mass, lift or quadratic damping it is the averaged model's body, free to slip
/// against a lateral drag alone (`--sideslip S_lat=A,C_lat=C`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Sideslip {
    /// Lateral area `S_lat` (m²).
    pub area: f64,
    /// Cross-flow drag coefficient `C_lat`.
    pub coefficient: f64,
    /// Lift slope `C_L` of a drift angle.
    pub lift: f64,
    /// The body's added masses `[m_x, m_z]` (kg) and added yaw inertia `J_a` (kg·m²).
    pub added: [f64; 3],
    /// Quadratic yaw damping `C_M` (N·m·s²).
    pub yaw_damping: f64,
    /// Initial lateral velocity `u` (m/s).
    pub initial_u: f64,
}

impl Sideslip {
    /// The sideslip of the planar body `b` (its mass and inertia go in [`Body`]).
    pub fn of(b: &crate::body::Body, initial_u: f64) -> Sideslip {
        Sideslip {
            area: b.s_lat,
            coefficient: b.c_lat,
            lift: b.c_l,
            added: [b.m_x, b.m_z, b.j_a],
            yaw_damping: b.c_m,
            initial_u,
        }
    }
}

/// Default relative tolerance: cycle means within ~1e-9 relative of those at a
/// tolerance a hundred times tighter (docs/simulation.md).
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// Most trajectory samples a run may produce.
pub const MAX_SAMPLES: f64 = 1e7;

/// A problem with the options, found before any work.
#[derive(Debug, Clone, PartialEq)]
pub enum OptionsError {
    /// A quantity that must be positive and finite is not.
    NotPositive(&'static str, f64),
    /// A quantity that must be non-negative and finite is not.
    Negative(&'static str, f64),
    /// An initial state component is not finite.
    NotFinite(&'static str),
    /// The run would produce more samples than [`MAX_SAMPLES`].
    TooManySamples(f64),
    /// The run is shorter than one beat: no cycle means.
    ShorterThanABeat(f64),
}

impl std::fmt::Display for OptionsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OptionsError::NotPositive(what, x) => write!(f, "{what} must be positive and finite, got {x}"),
            OptionsError::Negative(what, x) => write!(f, "{what} must be non-negative and finite, got {x}"),
            OptionsError::NotFinite(what) => write!(f, "the initial {what} is not finite"),
            OptionsError::TooManySamples(n) => write!(
                f,
                "the run would write {n:.3e} samples (at most {MAX_SAMPLES:.0e}): shorten the duration or lengthen the sample interval"
            ),
            OptionsError::ShorterThanABeat(beat) => {
                write!(f, "the duration must cover at least one tail beat ({beat} s) for cycle means")
            }
        }
    }
}

impl std::error::Error for OptionsError {}

impl Options {
    /// The planar body of a run with sideslip (its mass and inertia, added masses,
    /// lateral drag, lift and yaw damping); `None` without sideslip.
    pub fn planar_body(&self) -> Option<crate::body::Body> {
        self.sideslip.map(|s| crate::body::Body {
            mass: self.body.mass,
            inertia: self.body.inertia,
            m_x: s.added[0],
            m_z: s.added[1],
            j_a: s.added[2],
            s_lat: s.area,
            c_lat: s.coefficient,
            c_l: s.lift,
            c_m: s.yaw_damping,
        })
    }

    /// Check the options for a gait beating at `f` Hz.
    pub fn check(&self, f: f64) -> Result<(), OptionsError> {
        for (what, x) in [
            ("the mass", self.body.mass),
            ("the inertia", self.body.inertia),
            ("the duration", self.duration),
            ("the sample interval", self.sample),
            ("the tolerance", self.tolerance),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(OptionsError::NotPositive(what, x));
            }
        }
        if !self.initial.0.is_finite() {
            return Err(OptionsError::NotFinite("speed v"));
        }
        if !self.initial.1.is_finite() {
            return Err(OptionsError::NotFinite("turn rate omega1"));
        }
        if let Some(slip) = self.sideslip {
            for (what, x) in
                [("the lateral area S_lat", slip.area), ("the lateral drag coefficient C_lat", slip.coefficient)]
            {
                if !(x.is_finite() && x > 0.0) {
                    return Err(OptionsError::NotPositive(what, x));
                }
            }
            for (what, x) in [
                ("the lift slope C_L", slip.lift),
                ("the added mass m_x", slip.added[0]),
                ("the added mass m_z", slip.added[1]),
                ("the added inertia J_a", slip.added[2]),
                ("the quadratic yaw damping C_M", slip.yaw_damping),
            ] {
                if !(x.is_finite() && x >= 0.0) {
                    return Err(OptionsError::Negative(what, x));
                }
            }
            if !slip.initial_u.is_finite() {
                return Err(OptionsError::NotFinite("lateral velocity u"));
            }
        }
        let n = self.duration / self.sample + 1.0;
        if n > MAX_SAMPLES {
            return Err(OptionsError::TooManySamples(n));
        }
        if self.duration * f < 1.0 - 1e-9 {
            return Err(OptionsError::ShorterThanABeat(1.0 / f));
        }
        Ok(())
    }
}

/// The right-hand side: tail forcing, body and drag.
#[derive(Debug, Clone)]
pub struct Model {
    /// The tail's instantaneous force and moment.
    pub forcing: Forcing,
    half_m: f64,
    half_drag: f64,
    gamma: f64,
    omega0: f64,
    body: Body,
    drag: Drag,
}

impl Model {
    /// The model of gait `g` at `values` with the given body and drag law.
    pub fn new(g: &GaitSpec, values: &[f64], body: Body, drag: Drag) -> Model {
        Model::with_forcing(g, values, body, drag, Forcing::new(g, values))
    }

    /// The model with a forcing tabulated already (the sideslip model's, projected).
    fn with_forcing(g: &GaitSpec, values: &[f64], body: Body, drag: Drag, forcing: Forcing) -> Model {
        let p = |k: &str| values[g.index(k).expect("a common parameter")];
        let m = std::f64::consts::PI * p("rho") * p("b") * p("b") / 4.0;
        Model {
            forcing,
            half_m: 0.5 * m,
            half_drag: 0.5 * p("Cd") * p("rho") * p("S"),
            gamma: p("gamma"),
            omega0: TAU * p("f"),
            body,
            drag,
        }
    }

    /// `(v̇, ω̇1)` at time `t` in state `(v, ω1)`.
    #[inline]
    pub fn accelerations(&self, t: f64, v: f64, w1: f64) -> (f64, f64) {
        let c = self.forcing.at(self.omega0 * t);
        let ([r1, r2], mt) = self.forces(&c, v, w1);
        // (M − (m/2) c6) v̇ − (m/2) c7 ω̇1 = r1;  −(m/2) C6 v̇ + (J − (m/2) C7) ω̇1 = r2
        let (a11, a12) = (self.body.mass - mt[0][0], -mt[0][1]);
        let (a21, a22) = (-mt[1][0], self.body.inertia - mt[1][1]);
        let det = a11 * a22 - a12 * a21;
        ((r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det)
    }

    /// The equations of motion at the tail's coefficients `c` (at some phase) and
    /// state `(v, ω1)`, split as `diag(M, J)·(v̇, ω̇1) = r + M_t·(v̇, ω̇1)`: the
    /// right-hand side `r` (tail force and moment at zero acceleration, drag,
    /// damping) and the tail's added mass `M_t`, rows surge and yaw.
    #[inline]
    pub(crate) fn forces(&self, c: &[f64; 16], v: f64, w1: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        let mono = [1.0, w1, w1 * w1, v, w1 * v, v * v];
        let (mut f0, mut t0) = (0.0, 0.0);
        for k in 0..6 {
            f0 += c[k] * mono[k];
            t0 += c[8 + k] * mono[k];
        }
        let hm = self.half_m;
        let drag = match self.drag {
            Drag::Abs => self.half_drag * v * v.abs(),
            Drag::Square => self.half_drag * v * v,
        };
        ([hm * f0 - drag, hm * t0 - self.gamma * w1], [[hm * c[6], hm * c[7]], [hm * c[14], hm * c[15]]])
    }

    /// `∂r/∂(v, ω1)` of [`Model::forces`] (rows surge, yaw).
    #[inline]
    pub(crate) fn force_gradient(&self, c: &[f64; 16], v: f64, w1: f64) -> [[f64; 2]; 2] {
        let hm = self.half_m;
        let d_drag = match self.drag {
            Drag::Abs => 2.0 * self.half_drag * v.abs(),
            Drag::Square => 2.0 * self.half_drag * v,
        };
        [
            [hm * (c[3] + c[4] * w1 + 2.0 * c[5] * v) - d_drag, hm * (c[1] + 2.0 * c[2] * w1 + c[4] * v)],
            [hm * (c[11] + c[12] * w1 + 2.0 * c[13] * v), hm * (c[9] + 2.0 * c[10] * w1 + c[12] * v) - self.gamma],
        ]
    }

    /// The body's mass `M` and inertia `J` (without the tail's added mass).
    pub fn body(&self) -> Body {
        self.body
    }

    /// The drag law.
    pub fn drag(&self) -> Drag {
        self.drag
    }

    /// The tail's angular beat frequency `ω0 = 2πf` (rad/s).
    pub fn omega0(&self) -> f64 {
        self.omega0
    }

    /// The linearisation `A` of the beat-averaged dynamics of this body about the
    /// steady turn `(ω1, v)`: `(δv̇, δω̇1) = A·(δv, δω1)` with
    /// `M̄ (v̇, ω̇1) = (F̄ − D, τ̄ − γ ω1)`, `M̄` the body's mass and inertia plus,
    /// with `added_mass`, the tail's mean added mass.
    pub fn linearisation(&self, v: f64, w1: f64, added_mass: bool) -> [[f64; 2]; 2] {
        let c = &self.forcing.mean;
        let hm = self.half_m;
        // Jacobian of the averaged right-hand side with respect to (v, ω1)
        let [[j11, j12], [j21, j22]] = self.force_gradient(c, v, w1);
        let k = if added_mass { hm } else { 0.0 };
        let (m11, m12) = (self.body.mass - k * c[6], -k * c[7]);
        let (m21, m22) = (-k * c[14], self.body.inertia - k * c[15]);
        let det_m = m11 * m22 - m12 * m21;
        [
            [(m22 * j11 - m12 * j21) / det_m, (m22 * j12 - m12 * j22) / det_m],
            [(m11 * j21 - m21 * j11) / det_m, (m11 * j22 - m21 * j12) / det_m],
        ]
    }

    /// The stability of the steady turn `(ω1, v)` of the beat-averaged dynamics of
    /// this body (the eigenvalues of [`Model::linearisation`]). Unlike
    /// [`crate::turns::stability`], which knows no body, the answer is never
    /// `depends_on_inertia`; with `added_mass = false` it is the class for
    /// `M̄ = diag(M, J)`, to show where the tail's added mass changes it.
    pub fn body_class(&self, v: f64, w1: f64, added_mass: bool) -> Stability {
        let [[a11, a12], [a21, a22]] = self.linearisation(v, w1, added_mass);
        let det = a11 * a22 - a12 * a21;
        let trace = a11 + a22;
        let scale = (a11 * a22).abs() + (a12 * a21).abs();
        if scale == 0.0 || det.abs() <= 1e-10 * scale {
            Stability::Marginal
        } else if det < 0.0 {
            Stability::Saddle
        } else if trace.abs() <= 1e-10 * (a11.abs() + a22.abs()) {
            Stability::Marginal
        } else if trace < 0.0 {
            Stability::Stable
        } else {
            Stability::Unstable
        }
    }

    /// The state's rate: `y = (x, z, ψ, v, ω1, distance)`.
    #[inline]
    pub fn rate(&self, t: f64, y: &[f64; 6]) -> [f64; 6] {
        let (sp, cp) = y[2].sin_cos();
        let (vd, wd) = self.accelerations(t, y[3], y[4]);
        [-y[3] * sp, y[3] * cp, y[4], vd, wd, y[3]]
    }
}

/// The right-hand side of a body that may slip sideways ([`Sideslip`]).
#[derive(Debug, Clone)]
pub struct SlipModel {
    /// The tail's instantaneous force, moment and lateral force.
    pub forcing: Forcing<INSTANT_LEN>,
    /// The same body without sideslip (its forcing projected from `forcing`): the
    /// constants, and the averaged model's classes for the summary.
    pub plain: Model,
    slip: Sideslip,
    half_rho_lateral: f64,
}

impl SlipModel {
    /// The model of gait `g` at `values` with the given body, drag law and lateral drag.
    pub fn new(g: &GaitSpec, values: &[f64], body: Body, drag: Drag, slip: Sideslip) -> SlipModel {
        let forcing = Forcing::with_sideslip(g, values);
        let plain = Model::with_forcing(g, values, body, drag, forcing.without_sideslip());
        let rho = values[g.index("rho").expect("a common parameter")];
        SlipModel { forcing, plain, slip, half_rho_lateral: 0.5 * rho * slip.area }
    }

    /// `(u̇, v̇, ω̇1)` at time `t` in state `(u, v, ω1)`: the 3 × 3 system of the
    /// body-frame equations with the tail's added mass, solved by Cramer's rule.
    #[inline]
    pub fn accelerations(&self, t: f64, u: f64, v: f64, w1: f64) -> [f64; 3] {
        let c = self.forcing.at(self.plain.omega0 * t);
        let (r, mt) = self.forces(&c, [u, v, w1]);
        let mb = self.body_mass();
        let mut a = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] = if i == j { mb[i] - mt[i][j] } else { -mt[i][j] };
            }
        }
        let det3 = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let det = det3(&a);
        let mut out = [0.0; 3];
        for (j, o) in out.iter_mut().enumerate() {
            let mut aj = a;
            for i in 0..3 {
                aj[i][j] = r[i];
            }
            *o = det3(&aj) / det;
        }
        out
    }

    /// Which `|·|` terms the body's forces have: the cross-flow drag's `|u|`, the
    /// lift's `|v|`, the quadratic yaw damping's `|ω1|` (with a non-zero coefficient).
    pub(crate) fn sign_terms(&self) -> (bool, bool, bool) {
        let sl = &self.slip;
        (sl.coefficient * sl.area > 0.0, sl.lift * sl.area > 0.0, sl.yaw_damping > 0.0)
    }

    /// The body's mass matrix in `(u̇, v̇, ω̇1)`, without the tail's added mass:
    /// `diag(M + m_x, M + m_z, J + J_a)`.
    #[inline]
    pub(crate) fn body_mass(&self) -> [f64; 3] {
        let (mass, inertia) = (self.plain.body.mass, self.plain.body.inertia);
        let [mx, mz, ja] = self.slip.added;
        [mass + mx, mass + mz, inertia + ja]
    }

    /// The equations of motion at the tail's coefficients `c` (at some phase) and
    /// state `x = (u, v, ω1)`, split as `diag(body_mass)·ẋ = r + M_t·ẋ`: the
    /// right-hand side `r` (the tail's forces at zero acceleration, the body's
    /// drag, lift and damping, the centripetal and Munk terms) and the tail's added
    /// mass `M_t`, rows sway, surge, yaw.
    #[inline]
    pub(crate) fn forces(&self, c: &[f64; INSTANT_LEN], x: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let [u, v, w1] = x;
        let n = INSTANT_TERMS;
        // the monomials without the accelerations (slots 6, 7, 12)
        let mono = [1.0, w1, w1 * w1, v, w1 * v, v * v, 0.0, 0.0, u, w1 * u, v * u, u * u, 0.0];
        let (mut f0, mut t0, mut x0) = (0.0, 0.0, 0.0);
        for k in 0..n {
            f0 += c[k] * mono[k];
            t0 += c[n + k] * mono[k];
            x0 += c[2 * n + k] * mono[k];
        }
        let pm = &self.plain;
        let hm = pm.half_m;
        let mass = pm.body.mass;
        let drag = match pm.drag {
            Drag::Abs => pm.half_drag * v * v.abs(),
            Drag::Square => pm.half_drag * v * v,
        };
        let sl = &self.slip;
        let lateral = self.half_rho_lateral * (sl.coefficient * u.abs() + sl.lift * v.abs()) * u;
        let [mx, mz, _] = sl.added;
        // unknowns (u̇, v̇, ω̇1); coefficient slots 12, 6, 7
        let (x, f, m) = (&c[2 * n..], &c[..n], &c[n..2 * n]);
        let mt = [
            [hm * x[12], hm * x[6], hm * x[7]],
            [hm * f[12], hm * f[6], hm * f[7]],
            [hm * m[12], hm * m[6], hm * m[7]],
        ];
        let r = [
            hm * x0 - lateral + (mass + mz) * w1 * v,
            hm * f0 - drag - (mass + mx) * w1 * u,
            hm * t0 - pm.gamma * w1 - sl.yaw_damping * w1 * w1.abs() - (mz - mx) * u * v,
        ];
        (r, mt)
    }

    /// `∂r/∂(u, v, ω1)` of [`SlipModel::forces`] (rows sway, surge, yaw).
    #[inline]
    pub(crate) fn force_gradient(&self, c: &[f64; INSTANT_LEN], x: [f64; 3]) -> [[f64; 3]; 3] {
        let [u, v, w1] = x;
        let n = INSTANT_TERMS;
        // ∂/∂(u, v, ω1) of the monomials 1, ω1, ω1², v, ω1v, v², –, –, u, ω1u, vu, u², –
        let grad = |q: &[f64]| {
            [
                q[8] + q[9] * w1 + q[10] * v + 2.0 * q[11] * u,
                q[3] + q[4] * w1 + 2.0 * q[5] * v + q[10] * u,
                q[1] + 2.0 * q[2] * w1 + q[4] * v + q[9] * u,
            ]
        };
        // rows: sway (slots 2n..), surge (0..), yaw (n..)
        let mut g = [grad(&c[2 * n..3 * n]), grad(&c[..n]), grad(&c[n..2 * n])];
        let pm = &self.plain;
        let hm = pm.half_m;
        for row in g.iter_mut() {
            for e in row.iter_mut() {
                *e *= hm;
            }
        }
        let mass = pm.body.mass;
        let sl = &self.slip;
        let [mx, mz, _] = sl.added;
        let hl = self.half_rho_lateral;
        let sign_v = if v < 0.0 { -1.0 } else { 1.0 };
        // sway: − ½ρS_lat(C_lat|u| + C_L|v|)u + (M + m_z) ω1 v
        g[0][0] -= hl * (2.0 * sl.coefficient * u.abs() + sl.lift * v.abs());
        g[0][1] += -hl * sl.lift * sign_v * u + (mass + mz) * w1;
        g[0][2] += (mass + mz) * v;
        // surge: − D(v) − (M + m_x) ω1 u
        g[1][0] -= (mass + mx) * w1;
        g[1][1] -= match pm.drag {
            Drag::Abs => 2.0 * pm.half_drag * v.abs(),
            Drag::Square => 2.0 * pm.half_drag * v,
        };
        g[1][2] -= (mass + mx) * u;
        // yaw: − γ ω1 − C_M ω1|ω1| − (m_z − m_x) u v
        g[2][0] -= (mz - mx) * v;
        g[2][1] -= (mz - mx) * u;
        g[2][2] -= pm.gamma + 2.0 * sl.yaw_damping * w1.abs();
        g
    }

    /// The state's rate: `y = (x, z, ψ, v, ω1, ∫v, u, ∫u)`.
    #[inline]
    pub fn rate(&self, t: f64, y: &[f64; 8]) -> [f64; 8] {
        let (sp, cp) = y[2].sin_cos();
        let [ud, vd, wd] = self.accelerations(t, y[6], y[3], y[4]);
        [-y[3] * sp + y[6] * cp, y[3] * cp + y[6] * sp, y[4], vd, wd, y[3], ud, y[6]]
    }
}

// Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, Solving ODEs I, table 5.2) and
// the continuous extension of order 4 (Shampine 1986, as in `dopri5`).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The state `(x, z, ψ, v, ω1, distance)` of a body without sideslip; with it
/// `(x, z, ψ, v, ω1, ∫v, u, ∫u)`.
pub type State<const N: usize = 6> = [f64; N];

fn axpy<const N: usize>(y: &State<N>, terms: &[(f64, &State<N>)]) -> State<N> {
    let mut out = *y;
    for (c, k) in terms {
        for i in 0..N {
            out[i] += c * k[i];
        }
    }
    out
}

/// The stages of one Dormand–Prince 5(4) step of length `h` from `y` with
/// `k1 = y′` there: `rate(i, y)` is the right-hand side at the step's `i`-th later
/// node (0–3 the nodes `c2..c5`, 4 the end for `k6`, 5 the end for `k7`). Returns
/// the fifth-order solution at the end and `[k1, …, k7]` (`k2` unused by the
/// solution and the error estimate, but kept for the numbering).
#[inline]
pub(crate) fn dp_stages<const N: usize>(
    mut rate: impl FnMut(usize, &State<N>) -> State<N>,
    hh: f64,
    y: &State<N>,
    k1: &State<N>,
) -> (State<N>, [State<N>; 7]) {
    let k1 = *k1;
    let k2 = rate(0, &axpy(y, &[(hh * A21, &k1)]));
    let k3 = rate(1, &axpy(y, &[(hh * A31, &k1), (hh * A32, &k2)]));
    let k4 = rate(2, &axpy(y, &[(hh * A41, &k1), (hh * A42, &k2), (hh * A43, &k3)]));
    let k5 = rate(3, &axpy(y, &[(hh * A51, &k1), (hh * A52, &k2), (hh * A53, &k3), (hh * A54, &k4)]));
    let k6 = rate(4, &axpy(y, &[(hh * A61, &k1), (hh * A62, &k2), (hh * A63, &k3), (hh * A64, &k4), (hh * A65, &k5)]));
    let y1 = axpy(y, &[(hh * A71, &k1), (hh * A73, &k3), (hh * A74, &k4), (hh * A75, &k5), (hh * A76, &k6)]);
    let k7 = rate(5, &y1);
    (y1, [k1, k2, k3, k4, k5, k6, k7])
}

/// The nodes `c2..c5` of the Dormand–Prince pair (fractions of a step).
pub(crate) const DP_NODES: [f64; 4] = [C2, C3, C4, C5];

/// One accepted step with its continuous extension.
#[derive(Debug, Clone, Copy)]
pub struct Step<const N: usize = 6> {
    /// Start of the step.
    pub t: f64,
    /// Length.
    pub h: f64,
    r: [State<N>; 5],
}

impl<const N: usize> Step<N> {
    /// The step from `t` of length `h` (its stages computed with length `hh`, the
    /// same up to a step landing on a boundary) from `y` to `y1` with the stages `k`
    /// of [`dp_stages`]: the continuous extension of order 4 (Shampine 1986).
    #[inline]
    pub(crate) fn dense(t: f64, h: f64, hh: f64, y: &State<N>, y1: &State<N>, k: &[State<N>; 7]) -> Step<N> {
        let [k1, _, k3, k4, k5, k6, k7] = k;
        let mut r = [[0.0; N]; 5];
        for i in 0..N {
            let dy = y1[i] - y[i];
            let bspl = hh * k1[i] - dy;
            r[0][i] = y[i];
            r[1][i] = dy;
            r[2][i] = bspl;
            r[3][i] = dy - hh * k7[i] - bspl;
            r[4][i] = hh * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        Step { t, h, r }
    }

    /// The step from `t` of length `h` whose dense output is the cubic through
    /// `y[0]`, `y[1]`, `y[2]`, `y[3]` at the fractions `0, c1, c2, 1` of it (the
    /// collocation polynomial of an implicit Runge–Kutta step).
    pub(crate) fn from_cubic(t: f64, h: f64, y: &[State<N>; 4], (c1, c2): (f64, f64)) -> Step<N> {
        // p(θ) = r0 + θ r1 + θ(1−θ)(r2 + θ r3) spans the cubics
        let mut r = [[0.0; N]; 5];
        for i in 0..N {
            r[0][i] = y[0][i];
            r[1][i] = y[3][i] - y[0][i];
            let d = |c: f64, p: f64| (p - y[0][i] - c * r[1][i]) / (c * (1.0 - c));
            let (d1, d2) = (d(c1, y[1][i]), d(c2, y[2][i]));
            r[3][i] = (d1 - d2) / (c1 - c2);
            r[2][i] = d1 - c1 * r[3][i];
        }
        Step { t, h, r }
    }

    /// The state at `t` in `[self.t, self.t + self.h]`.
    pub fn at(&self, t: f64) -> State<N> {
        let th = ((t - self.t) / self.h).clamp(0.0, 1.0);
        let th1 = 1.0 - th;
        let r = &self.r;
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
        out
    }
}

/// Counts of the integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Evaluations of the right-hand side.
    pub evaluations: u64,
}

/// Integrate `y' = rate(t, y)` from `y0` at `t = 0` to `t_end` by Dormand–Prince
/// 5(4), landing on every multiple of `beat`; `step` sees every accepted step
/// (with its continuous extension), `boundary` the state at each beat boundary.
/// Error per step below 1 in the norm of `dopri5` with absolute tolerances
/// `tol·scale` and relative tolerance `tol`.
///
/// Returns the counts and, if the solution blew up before `t_end` (the state
/// became non-finite, or the step size fell below `1e-10·beat`: the quadratic
/// balance admits finite-time blow-up away from a stable turn), the time reached.
pub fn integrate<const N: usize>(
    rate: impl Fn(f64, &State<N>) -> State<N>,
    y0: State<N>,
    t_end: f64,
    beat: f64,
    (tol, scale): (f64, State<N>),
    mut step: impl FnMut(&Step<N>),
    mut boundary: impl FnMut(usize, f64, &State<N>),
) -> (Counts, Option<f64>) {
    let mut counts = Counts::default();
    let mut t = 0.0;
    let mut y = y0;
    let mut k1 = rate(t, &y);
    counts.evaluations += 1;
    let mut h = beat / 32.0;
    let mut beat_index = 1usize;
    let mut rejected_last = false;
    let mut facold = 1e-4f64;
    while t < t_end {
        if h.is_nan() || h < 1e-10 * beat || !y.iter().all(|x| x.is_finite()) {
            return (counts, Some(t));
        }
        let next_boundary = (beat_index as f64 * beat).min(t_end);
        let (h_try, lands) = if t + h >= next_boundary - 1e-12 * beat { (next_boundary - t, true) } else { (h, false) };
        let hh = h_try;
        let t1 = if lands { next_boundary } else { t + hh };
        let [stage_t2, stage_t3, stage_t4, stage_t5] = [C2, C3, C4, C5].map(|c| t + c * hh);
        let (y1, k) = dp_stages(|i, y| rate([stage_t2, stage_t3, stage_t4, stage_t5, t + hh, t1][i], y), hh, &y, &k1);
        counts.evaluations += 6;
        let mut err = 0.0;
        for i in 0..N {
            let [s1, _, s3, s4, s5, s6, s7] = &k;
            let e = hh * (E1 * s1[i] + E3 * s3[i] + E4 * s4[i] + E5 * s5[i] + E6 * s6[i] + E7 * s7[i]);
            let sc = tol * (scale[i] + y[i].abs().max(y1[i].abs()));
            err += (e / sc) * (e / sc);
        }
        let err = (err / N as f64).sqrt();
        // step-size control with the stabilising (PI) factor of `dopri5`: β = 0.04
        let fac11 = err.powf(0.2 - 0.04 * 0.75);
        let fac = (fac11 / facold.powf(0.04) / 0.9).clamp(0.1, 5.0);
        if err <= 1.0 {
            step(&Step::dense(t, t1 - t, hh, &y, &y1, &k));
            counts.steps += 1;
            t = t1;
            y = y1;
            k1 = k[6];
            if lands && next_boundary == beat_index as f64 * beat {
                boundary(beat_index, t, &y);
                beat_index += 1;
            }
            let proposal = if rejected_last { (hh / fac).min(hh) } else { hh / fac };
            // a step cut short to land keeps the proposal unless its error says smaller
            h = if lands { h.min(proposal.max(hh)) } else { proposal };
            facold = err.max(1e-4);
            rejected_last = false;
        } else {
            counts.rejected += 1;
            h = hh / (fac11 / 0.9).min(5.0);
            rejected_last = true;
        }
    }
    (counts, None)
}

/// One sample of the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Inertial x of O′ (m).
    pub x: f64,
    /// Inertial z of O′ (m).
    pub z: f64,
    /// Heading ψ (rad).
    pub heading: f64,
    /// Speed along the heading (m/s).
    pub v: f64,
    /// Turn rate (rad/s).
    pub omega1: f64,
    /// Lateral velocity of O′ across the heading (m/s), with sideslip only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<f64>,
}

/// The averaged model's steady turn nearest to the cycle means, and how far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Nearest {
    /// Index of the root in the order `roots` lists them.
    pub index: usize,
    /// The steady turn.
    pub root: Turn,
    /// `(simulated − steady)/steady` of ω1.
    pub rel_omega1: f64,
    /// Of v.
    pub rel_v: f64,
    /// Of R (`None` for straight swimming).
    #[serde(rename = "rel_R")]
    pub rel_radius: Option<f64>,
    /// Of T1.
    #[serde(rename = "rel_T1")]
    pub rel_period: Option<f64>,
}

/// What a run found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Simulated time (s): the requested duration, or the time reached when the
    /// motion blew up.
    pub duration: f64,
    /// Whether the motion blew up (left every bounded state in finite time, as the
    /// quadratic balance allows away from a stable turn) before the duration.
    pub blew_up: bool,
    /// Whole beats simulated.
    pub beats: usize,
    /// Whole beats the cycle means are over (the last ones).
    pub beats_averaged: usize,
    /// Heading change over those beats divided by their duration (rad/s).
    pub mean_omega1: f64,
    /// Mean speed along the heading over those beats (m/s): without sideslip the
    /// distance along the path over their duration.
    pub mean_v: f64,
    /// `mean_v / mean_omega1` (m), `None` when not turning; with sideslip the path's
    /// mean speed `±hypot(mean_v, mean_u)` (the sign of `mean_v`) over `mean_omega1`.
    #[serde(rename = "R")]
    pub radius: Option<f64>,
    /// `2π / |mean_omega1|` (s).
    #[serde(rename = "T1")]
    pub period: Option<f64>,
    /// Peak-to-peak ω1 within the last beat (rad/s).
    pub pp_omega1: f64,
    /// Peak-to-peak v within the last beat (m/s).
    pub pp_v: f64,
    /// Whether the last two beats' means of ω1 and v differ by less than 1e-6 relative.
    pub settled: bool,
    /// The larger relative change of the two beat means between the last two beats.
    pub last_change: f64,
    /// Drag law.
    pub drag: Drag,
    /// With sideslip: the lateral drag and what the body's slip did (`None` without).
    pub sideslip: Option<SlipSummary>,
    /// The averaged model's nearest steady turn (`None` if it has none).
    pub nearest: Option<Nearest>,
    /// The nearest root's stability for this body (its mass and inertia plus the
    /// tail's mean added mass; see [`Model::body_class`]).
    pub body_stability: Option<Stability>,
    /// Integration counts.
    pub counts: Counts,
    /// Tabulated phases of the tail's forcing.
    pub forcing_nodes: usize,
}

/// What a body that may slip sideways did (over the same beats as the cycle means).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlipSummary {
    /// Lateral area `S_lat` (m²).
    #[serde(rename = "S_lat")]
    pub area: f64,
    /// Lateral drag coefficient `C_lat`.
    #[serde(rename = "C_lat")]
    pub coefficient: f64,
    /// Mean lateral velocity `u` of O′ (m/s; positive towards +x′).
    pub mean_u: f64,
    /// Peak-to-peak `u` within the last beat (m/s).
    pub pp_u: f64,
    /// The mean drift (sideslip) angle `atan2(mean_u, mean_v)` (rad): the angle of
    /// O′'s mean velocity from the heading.
    pub drift_angle: f64,
}

/// The means of one beat.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BeatMean {
    /// End of the beat (s).
    pub t: f64,
    /// Heading change over the beat divided by its duration (rad/s).
    pub omega1: f64,
    /// Distance along the path over the beat divided by its duration (m/s).
    pub v: f64,
}

/// A run: the trajectory's samples and its summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Samples at `0, sample, 2·sample, …` up to the duration.
    pub samples: Vec<Sample>,
    /// The means of every whole beat.
    pub beats: Vec<BeatMean>,
    /// Summary.
    pub summary: Summary,
    /// The stretches of the run at one gait each (one without a schedule).
    pub segments: Vec<Segment>,
}

/// How many whole beats the cycle means average over (the last ones, at most 10).
pub const BEATS_AVERAGED: usize = 10;

/// A change of gait parameters during a run: one row of a gait schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    /// When it is asked for (s). It takes effect at the first beat boundary at or
    /// after this time (a servo changes its stroke between strokes): the beat's
    /// phase is continuous, the tail's forcing switches to the new gait's there.
    pub t: f64,
    /// What it sets: the index of a gait parameter ([`GaitSpec::index`]) and its value.
    pub set: Vec<(usize, f64)>,
}

/// A stretch of a run at one gait, from a beat boundary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segment {
    /// Start (s): 0, or the beat boundary at which a change took effect.
    pub start: f64,
    /// Whole beats of the stretch (`None` for the last, which runs to the end).
    pub beats: Option<usize>,
    /// The gait's values over the stretch.
    pub values: Vec<f64>,
}

/// A gait schedule that cannot be run, found before any work.
#[derive(Debug, Clone, PartialEq)]
pub enum ScheduleError {
    /// A change's time is negative or not finite (its position in the schedule).
    BadTime(usize, f64),
    /// A change's time is not after the one before it.
    NotIncreasing(usize, f64, f64),
    /// A change names no parameter of the gait (its position, the index).
    UnknownParameter(usize, usize),
    /// A value outside its parameter's declared range (the gait's message).
    OutOfRange(usize, String),
}

impl std::fmt::Display for ScheduleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ScheduleError::BadTime(i, t) => write!(f, "change {i}: the time {t} is not a finite non-negative number"),
            ScheduleError::NotIncreasing(i, t, before) => {
                write!(f, "change {i}: the time {t} s does not come after the previous change's {before} s")
            }
            ScheduleError::UnknownParameter(i, k) => write!(f, "change {i}: no gait parameter has index {k}"),
            ScheduleError::OutOfRange(i, why) => write!(f, "change {i}: {why}"),
        }
    }
}

impl std::error::Error for ScheduleError {}

/// The stretches of a run of `duration` seconds at `values` with `changes`: each
/// change takes effect at the first beat boundary (of the gait then beating) at
/// or after its time — within `1e-9` of a beat counts as on it —, later changes at
/// the same boundary overriding earlier ones; changes that would take effect at or
/// after the end of the run have none. Times must increase; values must be in
/// their parameters' ranges.
pub fn segments(
    g: &GaitSpec,
    values: &[f64],
    changes: &[Change],
    duration: f64,
) -> Result<Vec<Segment>, ScheduleError> {
    let fi = g.index("f").expect("a common parameter");
    let mut out = vec![Segment { start: 0.0, beats: None, values: values.to_vec() }];
    let mut before = f64::NEG_INFINITY;
    for (i, c) in changes.iter().enumerate() {
        if !(c.t.is_finite() && c.t >= 0.0) {
            return Err(ScheduleError::BadTime(i, c.t));
        }
        if c.t <= before {
            return Err(ScheduleError::NotIncreasing(i, c.t, before));
        }
        before = c.t;
        for &(k, x) in &c.set {
            if k >= g.parameters.len() {
                return Err(ScheduleError::UnknownParameter(i, k));
            }
            g.check(k, x).map_err(|e| ScheduleError::OutOfRange(i, e.to_string()))?;
        }
    }
    for c in changes {
        let last = out.last_mut().expect("at least one stretch");
        let f = last.values[fi];
        // the first boundary at or after c.t, counted in whole beats of this stretch
        let beat = 1.0 / f;
        let beats = ((c.t - last.start) * f - 1e-9).ceil().max(0.0);
        let at = last.start + beats * beat;
        if at >= duration * (1.0 - 1e-12) {
            break;
        }
        if beats == 0.0 {
            for &(k, x) in &c.set {
                last.values[k] = x;
            }
            continue;
        }
        last.beats = Some(beats as usize);
        let mut next = last.values.clone();
        for &(k, x) in &c.set {
            next[k] = x;
        }
        out.push(Segment { start: at, beats: None, values: next });
    }
    Ok(out)
}

/// The gait parameters a schedule sets (indices, in order, each once).
pub fn scheduled_parameters(changes: &[Change]) -> Vec<usize> {
    let mut k: Vec<usize> = changes.iter().flat_map(|c| c.set.iter().map(|&(i, _)| i)).collect();
    k.sort_unstable();
    k.dedup();
    k
}

impl Simulation {
    /// The gait's values in effect at time `t` (a change is in effect from the
    /// boundary where it takes effect on).
    pub fn values_at(&self, t: f64) -> &[f64] {
        let k = self.segments.iter().rposition(|s| s.start <= t * (1.0 + 1e-12)).unwrap_or(0);
        &self.segments[k].values
    }
}

/// Simulate gait `g` at `values`.
pub fn simulate(g: &GaitSpec, values: &[f64], opts: &Options) -> Result<Simulation, OptionsError> {
    let one = [Segment { start: 0.0, beats: None, values: values.to_vec() }];
    simulate_segments(g, &one, opts)
}

/// Simulate gait `g` through the stretches of a schedule ([`segments`]): each
/// from the state the one before it reached, its forcing tabulated for its own
/// gait, its phase starting at its first beat boundary; the integrator restarts at
/// every change. The summary is the last stretch's (its cycle means, its gait's
/// nearest averaged root).
pub fn simulate_segments(g: &GaitSpec, segs: &[Segment], opts: &Options) -> Result<Simulation, OptionsError> {
    let fi = g.index("f").expect("a common parameter");
    let ci = g.index("c").expect("a common parameter");
    opts.check(segs[0].values[fi])?;
    for s in &segs[1..] {
        let f = s.values[fi];
        if !(f.is_finite() && f > 0.0) {
            return Err(OptionsError::NotPositive("the frequency f", f));
        }
    }
    let last = segs.last().expect("at least one stretch");
    let (v0, w0) = opts.initial;
    match opts.sideslip {
        None => {
            let models: Vec<Model> = segs.iter().map(|s| Model::new(g, &s.values, opts.body, opts.drag)).collect();
            let scales: Vec<State<6>> = segs
                .iter()
                .map(|s| {
                    let (f, ell) = (s.values[fi], s.values[ci].max(1e-3));
                    [ell, ell, 1.0, ell * f, f, ell]
                })
                .collect();
            let y0 = [0.0, 0.0, 0.0, v0, w0, 0.0];
            let run = run(opts, segs, fi, |k, t, y| models[k].rate(t, y), y0, &scales);
            Ok(finish(g, &last.values, opts, models.last().expect("a model per stretch"), run, segs))
        }
        Some(slip) => {
            let models: Vec<SlipModel> =
                segs.iter().map(|s| SlipModel::new(g, &s.values, opts.body, opts.drag, slip)).collect();
            let scales: Vec<State<8>> = segs
                .iter()
                .map(|s| {
                    let (f, ell) = (s.values[fi], s.values[ci].max(1e-3));
                    [ell, ell, 1.0, ell * f, f, ell, ell * f, ell]
                })
                .collect();
            let y0 = [0.0, 0.0, 0.0, v0, w0, 0.0, slip.initial_u, 0.0];
            let run = run(opts, segs, fi, |k, t, y| models[k].rate(t, y), y0, &scales);
            let model = &models.last().expect("a model per stretch").plain;
            Ok(finish(g, &last.values, opts, model, run, segs))
        }
    }
}

/// What the integration of one run left: samples, beat boundaries, the steps of
/// the last whole beat (or of the beat reached), counts.
pub(crate) struct Run<const N: usize> {
    samples: Vec<(f64, State<N>)>,
    boundaries: Vec<(f64, State<N>)>,
    reached: (f64, State<N>),
    last_beat: Vec<Step<N>>,
    counts: Counts,
    blew_up: Option<f64>,
}

/// The integration through the stretches `segs`, stretch `k`'s right-hand side
/// `rate(k, t, y)` at its own time `t` (zero at its start, a beat boundary) and its
/// error scales `scales[k]`; samples, boundaries and steps in the run's time.
fn run<const N: usize>(
    opts: &Options,
    segs: &[Segment],
    fi: usize,
    rate: impl Fn(usize, f64, &State<N>) -> State<N>,
    y0: State<N>,
    scales: &[State<N>],
) -> Run<N> {
    run_with(opts, segs, fi, y0, |k, y, end, beat, step, boundary| {
        integrate(|t, y| rate(k, t, y), y, end, beat, (opts.tolerance, scales[k]), step, boundary)
    })
}

/// [`run`] with any integrator of the stretches.
pub(crate) fn run_with<const N: usize>(
    opts: &Options,
    segs: &[Segment],
    fi: usize,
    y0: State<N>,
    mut stretch: impl FnMut(
        usize,
        State<N>,
        f64,
        f64,
        &mut dyn FnMut(&Step<N>),
        &mut dyn FnMut(usize, f64, &State<N>),
    ) -> (Counts, Option<f64>),
) -> Run<N> {
    let n_samples = (opts.duration / opts.sample * (1.0 + 1e-12)).floor() as usize + 1;
    let mut samples = Vec::with_capacity(n_samples);
    // the steps of the beat in progress and of the last whole beat
    let (mut current, mut previous): (Vec<Step<N>>, Vec<Step<N>>) = (Vec::new(), Vec::new());
    let mut boundaries: Vec<(f64, State<N>)> = vec![(0.0, y0)];
    let mut reached = (0.0, y0);
    samples.push((0.0, y0));
    let mut counts = Counts::default();
    let mut blew_up = None;
    let mut y = y0;
    for (k, seg) in segs.iter().enumerate() {
        let beat = 1.0 / seg.values[fi];
        let start = seg.start;
        // a stretch ends exactly on its last beat boundary (the next one's start)
        let end_here = seg.beats.map_or(opts.duration - start, |m| m as f64 * beat);
        let mut next_boundary = 1usize;
        let (c, b) = stretch(
            k,
            y,
            end_here,
            beat,
            &mut |st| {
                let end = start + (st.t + st.h);
                while samples.len() < n_samples {
                    let ts = samples.len() as f64 * opts.sample;
                    if ts > end * (1.0 + 1e-14) {
                        break;
                    }
                    samples.push((ts, st.at(ts - start)));
                }
                current.push(Step { t: start + st.t, ..*st });
                reached = (end, st.at(st.t + st.h));
                // (steps land exactly on the boundaries)
                if st.t + st.h == next_boundary as f64 * beat {
                    std::mem::swap(&mut current, &mut previous);
                    current.clear();
                    next_boundary += 1;
                }
            },
            &mut |_, t, y| boundaries.push((start + t, *y)),
        );
        counts.steps += c.steps;
        counts.rejected += c.rejected;
        counts.evaluations += c.evaluations;
        if let Some(t) = b {
            blew_up = Some(start + t);
            break;
        }
        // the next stretch from the state at this one's last boundary
        y = boundaries.last().map_or(reached.1, |b| b.1);
    }
    // the last sample may fall a rounding step past the end
    if blew_up.is_none() {
        while samples.len() < n_samples {
            let ts = (samples.len() as f64 * opts.sample).min(opts.duration);
            let y = current.last().or(previous.last()).map_or(y0, |s| s.at(ts));
            samples.push((ts, y));
        }
    }
    let last_beat = if boundaries.len() == 1 { current } else { previous };
    Run { samples, boundaries, reached, last_beat, counts, blew_up }
}

/// The summary of a run (`N = 6` without sideslip, `8` with it).
pub(crate) fn finish<const N: usize>(
    g: &GaitSpec,
    values: &[f64],
    opts: &Options,
    model: &Model,
    run: Run<N>,
    segs: &[Segment],
) -> Simulation {
    let f = values[g.index("f").expect("a common parameter")];
    let ell = values[g.index("c").expect("a common parameter")].max(1e-3);
    let slip = opts.sideslip.is_some();
    debug_assert_eq!(N, if slip { 8 } else { 6 }, "the state of a run with or without sideslip");
    let Run { samples, boundaries, reached, last_beat, counts, blew_up } = run;
    let w = boundaries.len() - 1;
    let k = BEATS_AVERAGED.min(w);
    // means of (ω1, v, u) between two states
    let span = |(ti, yi): (f64, State<N>), (tj, yj): (f64, State<N>)| {
        let dt = tj - ti;
        ((yj[2] - yi[2]) / dt, (yj[5] - yi[5]) / dt, if slip { (yj[7] - yi[7]) / dt } else { 0.0 })
    };
    // over the last whole beats; a run that blew up within its first beat: up to there
    let (mean_omega1, mean_v, mean_u) =
        if w == 0 { span(boundaries[0], reached) } else { span(boundaries[w - k], boundaries[w]) };
    let (settled, last_change) = if w >= 2 && blew_up.is_none() {
        let (w1a, va, ua) = span(boundaries[w - 2], boundaries[w - 1]);
        let (w1b, vb, ub) = span(boundaries[w - 1], boundaries[w]);
        let change_w = (w1b - w1a).abs() / (w1b.abs() + 1e-9 * TAU * f);
        let speed = vb.hypot(ub);
        let change_v = (vb - va).abs().max((ub - ua).abs()) / (speed + 1e-9 * ell * f);
        let change = change_w.max(change_v);
        (change < 1e-6, change)
    } else {
        (false, f64::INFINITY)
    };
    // peak-to-peak within the last whole beat (or what was reached), from the
    // continuous extension at 256 points
    let (t_lo, t_hi) = if w == 0 { (0.0, reached.0) } else { (boundaries[w - 1].0, boundaries[w].0) };
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut i = 0;
    for j in 0..=256 {
        let t = t_lo + (t_hi - t_lo) * j as f64 / 256.0;
        while i + 1 < last_beat.len() && last_beat[i].t + last_beat[i].h < t {
            i += 1;
        }
        if let Some(st) = last_beat.get(i) {
            let y = st.at(t);
            for (q, idx) in [3, 4, if slip { 6 } else { 3 }].into_iter().enumerate() {
                lo[q] = lo[q].min(y[idx]);
                hi[q] = hi[q].max(y[idx]);
            }
        }
    }
    // the path's radius: its speed over the turn rate, on the side of the turn
    let path_speed = if slip { mean_v.signum() * mean_v.hypot(mean_u) } else { mean_v };
    let turning = mean_omega1 != 0.0 && (path_speed / mean_omega1).abs() <= crate::turns::STRAIGHT_RADIUS;
    let radius = turning.then(|| path_speed / mean_omega1);
    // the averaged model of the same body: the planar body's steady turns with sideslip
    let planar_body = opts.planar_body();
    let nearest = nearest_root(g, values, mean_omega1, mean_v, planar_body.as_ref()).map(|mut n| {
        if slip {
            n.rel_radius = n.root.radius.zip(radius).map(|(r, s)| (s - r) / r);
        }
        n
    });
    let sideslip = opts.sideslip.map(|s| SlipSummary {
        area: s.area,
        coefficient: s.coefficient,
        mean_u,
        pp_u: hi[2] - lo[2],
        drift_angle: mean_u.atan2(mean_v),
    });
    let summary = Summary {
        duration: blew_up.unwrap_or(opts.duration),
        blew_up: blew_up.is_some(),
        beats: w,
        beats_averaged: k,
        mean_omega1,
        mean_v,
        radius,
        period: turning.then(|| TAU / mean_omega1.abs()),
        pp_omega1: hi[1] - lo[1],
        pp_v: hi[0] - lo[0],
        settled,
        last_change,
        drag: opts.drag,
        sideslip,
        // (the planar root's stability is already the body's own, its 3 × 3 linearisation)
        body_stability: nearest.as_ref().map(|n| {
            if planar_body.is_some() {
                n.root.stability
            } else {
                model.body_class(n.root.v, n.root.omega1, true)
            }
        }),
        nearest,
        counts,
        forcing_nodes: model.forcing.nodes,
    };
    let beats = (1..boundaries.len())
        .map(|i| {
            let (w1, v, _) = span(boundaries[i - 1], boundaries[i]);
            BeatMean { t: boundaries[i].0, omega1: w1, v }
        })
        .collect();
    let samples = samples
        .into_iter()
        .map(|(t, y)| Sample { t, x: y[0], z: y[1], heading: y[2], v: y[3], omega1: y[4], u: slip.then(|| y[6]) })
        .collect();
    Simulation { samples, beats, summary, segments: segs.to_vec() }
}

/// The steady turn of the averaged model nearest to `(ω1, v)` (each coordinate
/// relative to the root's own size), with the relative differences: the paper's
/// model, or with `body` the planar body's steady turns.
pub fn nearest_root(
    g: &GaitSpec,
    values: &[f64],
    w1: f64,
    v: f64,
    body: Option<&crate::body::Body>,
) -> Option<Nearest> {
    let report = match body {
        None => crate::turns::gait_turns(g, values).ok()?,
        Some(b) => crate::planar::gait_turns(g, values, b).ok()?,
    };
    let rel = |sim: f64, root: f64| (sim - root) / root;
    let dist = |r: &Turn| {
        let sw = r.omega1.abs().max(1e-12);
        let sv = r.v.abs().max(1e-12);
        ((w1 - r.omega1) / sw).powi(2) + ((v - r.v) / sv).powi(2)
    };
    let (index, root) = report.roots.iter().enumerate().min_by(|a, b| dist(a.1).total_cmp(&dist(b.1)))?;
    let sim_r = (w1 != 0.0).then(|| v / w1);
    Some(Nearest {
        index,
        root: *root,
        rel_omega1: rel(w1, root.omega1),
        rel_v: rel(v, root.v),
        rel_radius: root.radius.zip(sim_r).map(|(r, s)| rel(s, r)),
        rel_period: root.period.zip(sim_r).map(|(p, _)| rel(TAU / w1.abs(), p)),
    })
}
