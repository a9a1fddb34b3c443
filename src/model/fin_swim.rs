//! The free-swimming fin in the time domain (docs/fin.md, "The free-swimming
//! fin"): the fin's own dynamics ([`crate::fin`]'s virtual work, its loads from
//! its velocity through the water) integrated together with the free body of
//! [`crate::simulate`], instead of the shape the fin has on a held body.
//!
//! * Fin: the modal coordinates `q` of [`crate::fin`] and their rates, in the body
//!   frame. A point of the fin at `p = (0, −c) + r` from O′ moves through the
//!   water at `V = ṙ + ω1·J·p + U` (`U = (u, v)` the velocity of O′, `J` the
//!   quarter turn `(x, z) ↦ (−z, x)`) with the acceleration
//!   `A = r̈ + 2ω1·J·ṙ + ω̇1·J·p − ω1²·p + U̇ + ω1·J·U`; its normal turns at
//!   `φ̇ + ω1`, so `∂ₜ(V·n) = A·n − (φ̇ + ω1)·V·τ`. The loads and the virtual work
//!   are the anchored fin's with these in place of `ṙ`, `r̈`.
//! * Body: the equations of [`crate::simulate`] (without or with sideslip), the
//!   tail's force and moment the generated Lighthill functions of the gait `fin`
//!   at the fin's *current* shape (the same derivation as every gait, fed at one
//!   phase with `φ` and its time derivatives at the tail's nodes).
//! * The accelerations `(q̈, v̇, ω̇1[, u̇])` enter both linearly: they are solved
//!   together at every evaluation. The fin is stiff (its higher modes, and any fin
//!   at large `E`), so the system is integrated by Radau IIA
//!   ([`crate::radau`]), steps landing on every beat boundary.
//!
//! The fin starts in the periodic state it has on the held body at the shaft's
//! phase 0 (`fishturn fin`'s), the body from the options' initial state.

use nalgebra::{DMatrix, DVector};

use serde::Serialize;

use crate::fin::{
    harmonic_of, mode_shapes, periodic_response_from, Dynamics, FinAccuracy, FinError, Frame, Harmonic, Tolerance,
};
use crate::fin_gait::{fin_params, generated_values, tail_rule, SPEC};
use crate::gait::{GaitSpec, INSTANT_LEN};
use crate::generated::fin as generated;
use crate::quadrature::TabulatedTail;
use crate::radau::{self, Tolerances};
use crate::simulate::{
    at_phase, finish, run_with, without_sideslip, Counts, Model, Options, OptionsError, Segment, Simulation, SlipModel,
    State, Step,
};

/// Why a free-swimming fin cannot be simulated.
#[derive(Debug, Clone, PartialEq)]
pub enum SwimError {
    /// The options ([`Options::check`]).
    Options(OptionsError),
    /// The fin of a stretch (its index) has no periodic response on the held body
    /// to start from.
    Fin(usize, FinError),
    /// Steps per beat outside [`STEPS_PER_BEAT`].
    Steps(usize),
}

impl std::fmt::Display for SwimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SwimError::Options(e) => e.fmt(f),
            SwimError::Fin(0, e) => write!(f, "the fin: {e}"),
            SwimError::Fin(k, e) => write!(f, "the fin of stretch {k} of the schedule: {e}"),
            SwimError::Steps(k) => {
                write!(f, "{k} steps per beat: expected {} to {}", STEPS_PER_BEAT.0, STEPS_PER_BEAT.1)
            }
        }
    }
}

impl std::error::Error for SwimError {}

/// How the free fin is loaded by the water.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FinLoads {
    /// The strip's normal reactive load `−m·∂ₜw·n` and its drag, as `fishturn fin`
    /// loads the held fin (the default).
    #[default]
    Strip,
    /// Lighthill's force, as the body feels it (the paper's eqs. 1–2): the reactive
    /// force `−m·d/dt(w n)` whole, its tangential part `m·w·(φ̇ + ω1)·τ` included,
    /// and the trailing edge's concentrated force `m·(u w n − ½ w² τ)`; the drag
    /// kept. The switch measures what the loads' convective terms do to the free
    /// fin (docs/fin.md, "Lighthill's loads on the free fin").
    Lighthill,
}

impl FinLoads {
    /// Every value, by name.
    pub const ALL: [(&'static str, FinLoads); 2] = [("strip", FinLoads::Strip), ("lighthill", FinLoads::Lighthill)];

    /// The value named `name` (`strip`, `lighthill`).
    pub fn parse(name: &str) -> Option<FinLoads> {
        FinLoads::ALL.iter().find(|(n, _)| *n == name).map(|&(_, l)| l)
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        FinLoads::ALL.iter().find(|(_, l)| *l == self).map_or("strip", |&(n, _)| n)
    }
}

/// The right-hand side of the free-swimming fin and its body at one point of the
/// gait `fin`.
#[derive(Debug, Clone)]
pub struct FreeFin {
    fin: Dynamics,
    /// The fin's discretisation (the held fin's, adapted as `fishturn fin`
    /// adapts it).
    accuracy: FinAccuracy,
    n: usize,
    omega0: f64,
    theta: (f64, f64),
    offset: f64,
    /// Water's density.
    rho: f64,
    /// `C_A` (the generated functions' normalisation, [`crate::fin_gait::normalised`]).
    added_mass_coefficient: f64,
    x: [f64; generated::NPARAMS],
    node: Vec<f64>,
    weight: Vec<f64>,
    columns: Vec<f64>,
    /// The tail nodes on the shaft (the first ones).
    shaft_nodes: usize,
    /// `ψ_k` at the fin's tail nodes, `(i − shaft_nodes)·n + k`, and at the tip.
    shapes: Vec<f64>,
    tip: Vec<f64>,
    /// The body without sideslip (with it, `slip`'s own projection).
    plain: Model,
    slip: Option<SlipModel>,
    /// The fin's state on the held body at phase 0: `(q, q̇)`.
    start: (Vec<f64>, Vec<f64>),
    /// The mean curvature of the fin's periodic motion on the held body
    /// (`fishturn fin`'s), and its number of phases.
    held: (Harmonic, usize),
    /// Scratch: the table at one phase.
    phi: Vec<f64>,
    phis: Vec<f64>,
    phiss: Vec<f64>,
    phi_tip: f64,
    /// How the fin is loaded.
    loads: FinLoads,
}

impl FreeFin {
    /// The model at the gait `fin`'s `values` on the body of `opts` (its mass,
    /// inertia, drag law and sideslip).
    pub fn new(values: &[f64], opts: &Options) -> Result<FreeFin, FinError> {
        let p = fin_params(values);
        p.check()?;
        let response = periodic_response_from(&p, &FinAccuracy::default(), None, Tolerance::default())?;
        let acc = response.accuracy;
        let held = (response.curvature(), acc.time_nodes);
        let (q0, qs0, _) = response.interpolant().at(0.0);
        let start = (q0, qs0.iter().map(|x| x * p.omega()).collect());
        Ok(FreeFin::build(values, opts, acc, start, held))
    }

    /// The model at other `values` of the gait `fin` (a controller's new command,
    /// [`crate::follow`]) in this model's discretisation, so that the fin's modal
    /// state carries over; its held start and curvature stay this model's.
    pub fn retarget(&self, values: &[f64], opts: &Options) -> Result<FreeFin, FinError> {
        fin_params(values).check()?;
        Ok(FreeFin { loads: self.loads, ..FreeFin::build(values, opts, self.accuracy, self.start.clone(), self.held) })
    }

    /// The model with the fin loaded by `loads` ([`FinLoads`]; the strip's by
    /// default).
    pub fn with_loads(self, loads: FinLoads) -> FreeFin {
        FreeFin { loads, ..self }
    }

    /// How the fin is loaded ([`FreeFin::with_loads`]).
    pub fn loads(&self) -> FinLoads {
        self.loads
    }

    fn build(
        values: &[f64],
        opts: &Options,
        acc: FinAccuracy,
        start: (Vec<f64>, Vec<f64>),
        held: (Harmonic, usize),
    ) -> FreeFin {
        let g: &GaitSpec = &SPEC;
        let p = fin_params(values);
        let fin = Dynamics::new(p, &acc);
        let n = fin.modes();
        let omega0 = p.omega();
        let m = g.arc_nodes;
        let (node, weight, columns) = tail_rule(p.shaft, p.length, m);
        let shaft_nodes = if p.shaft > 0.0 { m } else { 0 };
        let total = p.shaft + p.length;
        let shapes =
            node[shaft_nodes..].iter().flat_map(|x| mode_shapes(n, x * total - p.shaft, p.length)).collect::<Vec<_>>();
        let tip = mode_shapes(n, p.length, p.length);
        let (plain, slip) = match opts.sideslip {
            None => (Model::new(g, values, opts.body, opts.drag), None),
            Some(s) => {
                let sm = SlipModel::new(g, values, opts.body, opts.drag, s);
                (sm.plain.clone(), Some(sm))
            }
        };
        let offset = values[g.index("c").expect("a common parameter")];
        let nodes = node.len();
        FreeFin {
            fin,
            accuracy: acc,
            n,
            omega0,
            theta: (p.theta_b, p.theta_0),
            offset,
            added_mass_coefficient: p.added_mass_coefficient,
            rho: p.rho,
            x: generated_values(values),
            node,
            weight,
            columns,
            shaft_nodes,
            shapes,
            tip,
            plain,
            slip,
            start,
            held,
            phi: vec![0.0; nodes],
            phis: vec![0.0; nodes],
            phiss: vec![0.0; nodes],
            phi_tip: 0.0,
            loads: FinLoads::Strip,
        }
    }

    /// The beat frequency `f` (Hz).
    pub fn f(&self) -> f64 {
        self.omega0 / std::f64::consts::TAU
    }

    /// The number of the fin's modes.
    pub fn modes(&self) -> usize {
        self.n
    }

    /// The fin's state `(q, q̇)` on the held body at the shaft's phase 0.
    pub fn held_start(&self) -> (&[f64], &[f64]) {
        (&self.start.0, &self.start.1)
    }

    /// The body model without sideslip (the anchored fin's forcing, for the
    /// summary's classes).
    pub fn plain(&self) -> &Model {
        &self.plain
    }

    /// The body's state's length: 6 without sideslip, 8 with it.
    pub fn body_len(&self) -> usize {
        if self.slip.is_some() {
            8
        } else {
            6
        }
    }

    /// The tail's instantaneous coefficients at phase `s` from the table.
    fn tail_coefficients(&self, s: f64) -> [f64; INSTANT_LEN] {
        let m = self.phi.len();
        let tip = self.phi_tip;
        let tail = TabulatedTail {
            node: &self.node,
            weight: &self.weight,
            columns: &self.columns,
            phi: &self.phi[..m],
            phis: &self.phis[..m],
            phiss: &self.phiss[..m],
            phi_tip: std::slice::from_ref(&tip),
        };
        let c = generated::instantaneous_with(&self.x, &at_phase(s).as_rule(), &tail);
        c.map(|x| x * self.added_mass_coefficient)
    }

    /// The body's equations at the coefficients `c` and velocities `(u, v, ω1)`:
    /// the right-hand side and the tail's added mass, in the unknowns
    /// `(v̇, ω̇1)` or, with sideslip, `(u̇, v̇, ω̇1)`.
    fn body_forces(&self, c: &[f64; INSTANT_LEN], (u, v, w1): (f64, f64, f64)) -> (Vec<f64>, Vec<Vec<f64>>) {
        match &self.slip {
            None => {
                let (r, mt) = self.plain.forces(&without_sideslip(c), v, w1);
                (r.to_vec(), mt.iter().map(|row| row.to_vec()).collect())
            }
            Some(sm) => {
                let (r, mt) = sm.forces(c, [u, v, w1]);
                (r.to_vec(), mt.iter().map(|row| row.to_vec()).collect())
            }
        }
    }

    /// The table at one phase: `φ` and its phase derivatives at the tail's nodes
    /// from the shaft's angle `th` (with its first two time derivatives) and the
    /// fin's `q`, `q̇`, without the fin's accelerations.
    fn fill_table(&mut self, th: [f64; 3], q: &[f64], qd: &[f64]) {
        let n = self.n;
        let w0 = self.omega0;
        for i in 0..self.phi.len() {
            let (mut al, mut ald) = (0.0, 0.0);
            if i >= self.shaft_nodes {
                let psi = &self.shapes[(i - self.shaft_nodes) * n..(i - self.shaft_nodes + 1) * n];
                for k in 0..n {
                    al += psi[k] * q[k];
                    ald += psi[k] * qd[k];
                }
            }
            self.phi[i] = th[0] + al;
            self.phis[i] = (th[1] + ald) / w0;
            self.phiss[i] = th[2] / (w0 * w0);
        }
        self.phi_tip = th[0] + self.tip.iter().zip(q).map(|(p, q)| p * q).sum::<f64>();
    }

    /// The tail's force `(F_x, F_z)` and moment `τ` about O′ (N, N·m) per unit
    /// `q̈_l`, at the table's shape: Lighthill's reactive force `−m·d/dt(w·i_n)`
    /// has `q̈` only in `∂ₜw`, through `∂ₜₜp′ = ∫₀ᵃ ψ_l n dσ`, so the column is
    /// `−m ∫ (∂ₜₜp′·n) n da` and its moment (the end terms have no accelerations).
    /// The same derivation as the generated functions', by hand; checked against
    /// them (the unit tests).
    fn force_columns(&self) -> Vec<[f64; 3]> {
        let n = self.n;
        let nn = self.node.len();
        let total = self.x[generated::NPARAMS - 1];
        let m = std::f64::consts::PI * self.rho * self.x[0] * self.x[0] / 4.0;
        let normal: Vec<[f64; 2]> = self
            .phi
            .iter()
            .map(|p| {
                let (s, c) = p.sin_cos();
                [c, s]
            })
            .collect();
        // p′ at the nodes: (0, −c) + ∫ τ(φ)
        let col = |i: usize, j: usize| self.columns[i * nn + j] * total;
        let pos: Vec<[f64; 2]> = (0..nn)
            .map(|j| {
                let (mut x, mut z) = (0.0, -self.offset);
                for (i, ni) in normal.iter().enumerate() {
                    let c = col(i, j);
                    x += c * ni[1];
                    z -= c * ni[0];
                }
                [x, z]
            })
            .collect();
        let mut out = vec![[0.0; 3]; n];
        let mut b = vec![[0.0; 2]; n];
        for j in 0..nn {
            // B_l(a_j) = ∫₀^{a_j} ψ_l n (zero on the shaft)
            b.iter_mut().for_each(|x| *x = [0.0; 2]);
            for (k, psi) in self.shapes.chunks(n).enumerate() {
                let i = self.shaft_nodes + k;
                let c = col(i, j);
                if c == 0.0 {
                    continue;
                }
                let ni = normal[i];
                let (cx, cz) = (c * ni[0], c * ni[1]);
                for (bl, p) in b.iter_mut().zip(psi) {
                    bl[0] += p * cx;
                    bl[1] += p * cz;
                }
            }
            let nj = normal[j];
            let wj = -m * self.weight[j] * total;
            for (o, bl) in out.iter_mut().zip(&b) {
                let w = wj * (bl[0] * nj[0] + bl[1] * nj[1]);
                let (gx, gz) = (w * nj[0], w * nj[1]);
                o[0] += gx;
                o[1] += gz;
                o[2] += pos[j][0] * gz - pos[j][1] * gx;
            }
        }
        out
    }

    /// [`FreeFin::force_columns`] from the generated functions instead, by
    /// differences of the table's `φ̈` (exact up to rounding: the force is affine
    /// in it), in the same units.
    #[cfg(test)]
    fn force_columns_generated(&mut self, s: f64) -> Vec<[f64; 3]> {
        let n = self.n;
        let hq = 1e6 * self.omega0 * self.omega0 / self.x[generated::NPARAMS - 1];
        let base = self.phiss.clone();
        let c0 = self.tail_coefficients(s);
        // m/2 of the gait's b (the generated span is b·√C_A)
        let hm = 0.5 * std::f64::consts::PI * self.rho * self.x[0] * self.x[0] / self.added_mass_coefficient / 4.0;
        let f = |c: &[f64; INSTANT_LEN]| {
            let k = crate::gait::INSTANT_TERMS;
            // the constant monomials of F_x, F and τ (φ̈ multiplies no body velocity)
            [hm * c[2 * k], hm * c[0], hm * c[k]]
        };
        let f0 = f(&c0);
        (0..n)
            .map(|l| {
                let w2 = self.omega0 * self.omega0;
                for (k, psi) in self.shapes.chunks(n).enumerate() {
                    let i = self.shaft_nodes + k;
                    self.phiss[i] = base[i] + psi[l] * hq / w2;
                }
                let fl = f(&self.tail_coefficients(s));
                self.phiss.copy_from_slice(&base);
                [(fl[0] - f0[0]) / hq, (fl[1] - f0[1]) / hq, (fl[2] - f0[2]) / hq]
            })
            .collect()
    }

    /// The rate of the state `y` at time `t`: the body's state as
    /// [`crate::simulate`] has it (`(x, z, ψ, v, ω1, ∫v)`, with sideslip
    /// `(x, z, ψ, v, ω1, ∫v, u, ∫u)`), then `q`, then `q̇`. `None` where the
    /// accelerations' system is singular or the state not finite.
    pub fn rate(&mut self, t: f64, y: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        let off = self.body_len();
        let slip = self.slip.is_some();
        let nb = if slip { 3 } else { 2 };
        let (u, v, w1) = (if slip { y[6] } else { 0.0 }, y[3], y[4]);
        let (q, qd) = (&y[off..off + n], &y[off + n..off + 2 * n]);
        let s = self.omega0 * t;
        let (sn, cs) = s.sin_cos();
        let (tb, t0) = self.theta;
        // the shaft's angle and its time derivatives
        let w0 = self.omega0;
        let th = [tb + t0 * sn, t0 * w0 * cs, -t0 * w0 * w0 * sn];
        // the fin: its residual at zero accelerations, and its columns in q̈ and
        // in the body's accelerations (the equations are affine in both)
        let frame = Frame {
            offset: self.offset,
            velocity: [u, v],
            acceleration: [0.0; 2],
            omega: w1,
            omega_dot: 0.0,
            lighthill: self.loads == FinLoads::Lighthill,
        };
        let zero = vec![0.0; n];
        let r0 = self.fin.residual(t, q, qd, &zero, Some(&frame)).0.to_vec();
        let (mqq, mqb) = self.fin.acceleration_columns(Some(&frame));
        let size = n + nb;
        let mut a = DMatrix::<f64>::zeros(size, size);
        let mut b = DVector::<f64>::zeros(size);
        let body_acc = |j: usize| if slip { j } else { j + 1 };
        for k in 0..n {
            for l in 0..n {
                a[(k, l)] = mqq[k * n + l];
            }
            for j in 0..nb {
                a[(k, n + j)] = mqb[k * 3 + body_acc(j)];
            }
            b[k] = -r0[k];
        }
        // the body: the tail's Lighthill force at the fin's current shape, in the
        // phase derivatives the generated functions take
        self.fill_table(th, q, qd);
        let c0 = self.tail_coefficients(s);
        let (f0, mt) = self.body_forces(&c0, (u, v, w1));
        let mass: Vec<f64> = match &self.slip {
            None => vec![self.plain.body().mass, self.plain.body().inertia],
            Some(sm) => sm.body_mass().to_vec(),
        };
        for i in 0..nb {
            for j in 0..nb {
                a[(n + i, n + j)] = if i == j { mass[i] } else { 0.0 } - mt[i][j];
            }
            b[n + i] = f0[i];
        }
        // the force's columns in q̈ (φ̈ = θ̈ + Σψ_l q̈_l enters it linearly)
        let g = self.force_columns();
        for (l, col) in g.iter().enumerate() {
            for i in 0..nb {
                a[(n + i, l)] = -col[if slip { i } else { i + 1 }];
            }
        }
        let acc = a.lu().solve(&b)?;
        let (sp, cp) = y[2].sin_cos();
        let mut out = vec![0.0; off + 2 * n];
        if slip {
            let (ud, vd, wd) = (acc[n], acc[n + 1], acc[n + 2]);
            out[..8].copy_from_slice(&[-v * sp + u * cp, v * cp + u * sp, w1, vd, wd, v, ud, u]);
        } else {
            let (vd, wd) = (acc[n], acc[n + 1]);
            out[..6].copy_from_slice(&[-v * sp, v * cp, w1, vd, wd, v]);
        }
        out[off..off + n].copy_from_slice(qd);
        for k in 0..n {
            out[off + n + k] = acc[k];
        }
        out.iter().all(|x| x.is_finite()).then_some(out)
    }
}

/// Steps of the Radau IIA integrator per beat by default: the cycle means
/// within about 1e-7 relative of the step-converged ones (docs/fin.md's table).
pub const DEFAULT_STEPS_PER_BEAT: usize = 128;

/// Fewest and most steps per beat.
pub const STEPS_PER_BEAT: (usize, usize) = (16, 8192);

/// One of the fin's run options of `simulate` and `follow`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinOption {
    /// Prescribe the held fin's shape instead of integrating the fin.
    Anchored,
    /// The free fin's steps per beat.
    Steps,
    /// The free fin's loads.
    Loads,
}

/// Why a run's fin options do not go together ([`free_fin_options`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinOptionError {
    /// A fin option on a run whose gait is not the fin.
    NotTheFin(FinOption),
    /// Steps or loads with the anchored fin, which has no dynamics of its own.
    Anchored(FinOption),
    /// Steps per beat outside [`STEPS_PER_BEAT`].
    Steps(usize),
}

/// The free fin a run of gait `gait` asks for, its options checked together:
/// `Some((steps per beat, loads as given))` when the gait is the fin and the fin
/// is not anchored (steps default to [`DEFAULT_STEPS_PER_BEAT`]), `None` when
/// nothing is to be integrated. The loads are passed through untouched (`L` is
/// the caller's spelling of them, parsed or not), so that each front end reports
/// a conflict before its own parse error.
///
/// The order of the checks: a fin option on another gait, then steps or loads
/// with the anchored fin, then the range of the steps.
pub fn free_fin_options<L>(
    gait: &str,
    anchored: bool,
    steps: Option<usize>,
    loads: Option<L>,
) -> Result<Option<(usize, Option<L>)>, FinOptionError> {
    let given =
        [(FinOption::Anchored, anchored), (FinOption::Steps, steps.is_some()), (FinOption::Loads, loads.is_some())];
    if gait != SPEC.name {
        return match given.iter().find(|(_, g)| *g) {
            Some(&(option, _)) => Err(FinOptionError::NotTheFin(option)),
            None => Ok(None),
        };
    }
    if anchored {
        return match given[1..].iter().find(|(_, g)| *g) {
            Some(&(option, _)) => Err(FinOptionError::Anchored(option)),
            None => Ok(None),
        };
    }
    let steps = steps.unwrap_or(DEFAULT_STEPS_PER_BEAT);
    if !(STEPS_PER_BEAT.0..=STEPS_PER_BEAT.1).contains(&steps) {
        return Err(FinOptionError::Steps(steps));
    }
    Ok(Some((steps, loads)))
}

/// A run of the free-swimming fin: the body's motion as every simulation has it,
/// and what the fin did.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeSwim {
    /// The body's trajectory, beat means and summary (its nearest steady turn the
    /// gait `fin`'s, the fin's shape on the held body).
    pub simulation: Simulation,
    /// The fin.
    pub fin: FinMotion,
}

/// What the free fin did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FinMotion {
    /// Integrator steps per beat.
    pub steps_per_beat: usize,
    /// How the fin was loaded.
    pub loads: FinLoads,
    /// Modes of the fin's discretisation (the held fin's, adapted as `fishturn
    /// fin` adapts them).
    pub modes: usize,
    /// The mean curvature `κ̄ = α(L)/L` over the last whole beat (or what was
    /// reached): bias, fundamental amplitude and phase to θ, extremes (1/m, rad).
    pub curvature: Harmonic,
    /// The same on the held body (`fishturn fin`), the shape the gait `fin`
    /// prescribes.
    pub held_curvature: Harmonic,
    /// `κ̄` at each trajectory sample (1/m).
    #[serde(skip)]
    pub samples: Vec<f64>,
}

/// Simulate the gait `fin` with the fin free through the stretches of a
/// schedule (as [`crate::simulate::simulate_segments`]), `steps` equal Radau
/// IIA steps per beat: the fin's state carries over from stretch to stretch. The
/// summary's nearest steady turn is the gait `fin`'s (the fin's shape on the held
/// body), so that its relative differences are the cost of that assumption
/// together with the averaging's. The fin is loaded by `loads`.
pub fn simulate_segments(
    segs: &[Segment],
    opts: &Options,
    steps: usize,
    loads: FinLoads,
) -> Result<FreeSwim, SwimError> {
    let g: &GaitSpec = &SPEC;
    let fi = g.index("f").expect("a common parameter");
    opts.check(segs[0].values[fi]).map_err(SwimError::Options)?;
    if !(STEPS_PER_BEAT.0..=STEPS_PER_BEAT.1).contains(&steps) {
        return Err(SwimError::Steps(steps));
    }
    for s in &segs[1..] {
        let f = s.values[fi];
        if !(f.is_finite() && f > 0.0) {
            return Err(SwimError::Options(OptionsError::NotPositive("the frequency f", f)));
        }
    }
    let mut models = Vec::with_capacity(segs.len());
    for (k, s) in segs.iter().enumerate() {
        models.push(FreeFin::new(&s.values, opts).map_err(|e| SwimError::Fin(k, e))?.with_loads(loads));
    }
    let (v0, w0) = opts.initial;
    Ok(match opts.sideslip {
        None => run_free::<6>(g, segs, opts, &mut models, [0.0, 0.0, 0.0, v0, w0, 0.0], steps),
        Some(slip) => {
            run_free::<8>(g, segs, opts, &mut models, [0.0, 0.0, 0.0, v0, w0, 0.0, slip.initial_u, 0.0], steps)
        }
    })
}

/// The error scales of a stretch's state: the body's as [`crate::simulate`]
/// takes them, the fin's `θ0/L` (at least `0.1/L`) for `q` and `ω0` times that
/// for `q̇`.
fn scales(values: &[f64], body: usize, n: usize) -> Vec<f64> {
    let g: &GaitSpec = &SPEC;
    let f = values[g.index("f").expect("a common parameter")];
    let ell = values[g.index("c").expect("a common parameter")].max(1e-3);
    let p = fin_params(values);
    let qs = p.theta_0.max(0.1) / p.length;
    let mut out = vec![ell, ell, 1.0, ell * f, f, ell, ell * f, ell];
    out.truncate(body);
    out.extend(std::iter::repeat_n(qs, n));
    out.extend(std::iter::repeat_n(qs * p.omega(), n));
    out
}

/// The integrator's tolerances for a stretch at `values`: the error scales of
/// [`scales`], `steps` equal steps per beat.
fn tolerances(values: &[f64], body: usize, n: usize, tolerance: f64, beat: f64, steps: usize) -> Tolerances {
    Tolerances {
        relative: tolerance,
        absolute: scales(values, body, n).iter().map(|s| s * tolerance).collect(),
        min_step: 1e-10 * beat,
        first_step: beat / steps as f64,
        fixed_steps: Some(steps),
    }
}

/// One beat (or its first `span`) of the free fin `model` at `values` and its
/// body, from the body's state `y` and the fin's `(q, q̇)` in `fin`, by `steps`
/// equal Radau IIA steps per beat of length `beat`; the shaft at phase 0 at the
/// start. `step` sees the body's motion over every step; `fin` is left at the
/// state reached. The counts, and the time the integration failed at, if it did.
/// A closed loop ([`crate::follow`]) calls it once per beat, the model
/// [`FreeFin::retarget`]ed to each beat's command.
#[allow(clippy::too_many_arguments)]
pub fn integrate_beat<const N: usize>(
    model: &mut FreeFin,
    values: &[f64],
    y: &State<N>,
    fin: &mut (Vec<f64>, Vec<f64>),
    (span, beat): (f64, f64),
    tolerance: f64,
    steps: usize,
    step: &mut dyn FnMut(&Step<N>),
) -> (Counts, Option<f64>) {
    integrate_free(model, values, y, fin, (span, beat), tolerance, steps, |_, st| step(st), |_, _, _| {})
}

/// [`integrate_beat`] over `span` (any number of beats), `step` shown the
/// integrator's step (the fin's modes in it) with the body's, `boundary` the
/// index, time and body's state of every beat boundary reached: the one
/// integration of the free fin that `simulate` and `follow` share.
#[allow(clippy::too_many_arguments)]
fn integrate_free<const N: usize>(
    model: &mut FreeFin,
    values: &[f64],
    y: &State<N>,
    fin: &mut (Vec<f64>, Vec<f64>),
    (span, beat): (f64, f64),
    tolerance: f64,
    steps: usize,
    mut step: impl FnMut(&radau::Step, &Step<N>),
    mut boundary: impl FnMut(usize, f64, &State<N>),
) -> (Counts, Option<f64>) {
    let n = model.modes();
    let mut y0: Vec<f64> = y.to_vec();
    y0.extend(&fin.0);
    y0.extend(&fin.1);
    let tol = tolerances(values, N, n, tolerance, beat, steps);
    let body = |y: &DVector<f64>| -> State<N> { std::array::from_fn(|i| y[i]) };
    let [c1, c2, _] = radau::NODES;
    let mut end: Option<DVector<f64>> = None;
    let (counts, stop) = radau::integrate(
        |t, y| model.rate(t, y.as_slice()).map(DVector::from_vec),
        DVector::from_vec(y0),
        span,
        beat,
        &tol,
        |st| {
            let ys = [body(&st.y[0]), body(&st.y[1]), body(&st.y[2]), body(&st.y[3])];
            step(st, &Step::from_cubic(st.t, st.h, &ys, (c1, c2)));
            end = Some(st.y[3].clone());
        },
        |i, t, y| boundary(i, t, &body(y)),
    );
    if let Some(y) = end {
        *fin = (y.rows(N, n).iter().copied().collect(), y.rows(N + n, n).iter().copied().collect());
    }
    let c = Counts { steps: counts.steps, rejected: counts.rejected, evaluations: counts.evaluations };
    (c, stop.map(|radau::Stop::Failed(t)| t))
}

fn run_free<const N: usize>(
    g: &GaitSpec,
    segs: &[Segment],
    opts: &Options,
    models: &mut [FreeFin],
    y0: State<N>,
    steps: usize,
) -> FreeSwim {
    let fi = g.index("f").expect("a common parameter");
    let n_samples = (opts.duration / opts.sample * (1.0 + 1e-12)).floor() as usize + 1;
    // the fin's state at the end of the stretch before
    let mut carry: Option<(Vec<f64>, Vec<f64>)> = None;
    let mut curvature = vec![models[0].start.0[0]];
    // the steps of the beat in progress and of the last whole one (run time)
    let (mut current, mut previous): (Vec<radau::Step>, Vec<radau::Step>) = (Vec::new(), Vec::new());
    let mut last_beat_start = 0.0;
    let run = run_with(opts, segs, fi, y0, |k, yb, end, beat, step, boundary| {
        let model = &mut models[k];
        let n = model.modes();
        let start = segs[k].start;
        let mut fin = match carry.take() {
            // a schedule that changes the modes' number starts the fin afresh
            Some(fin) if fin.0.len() == n => fin,
            _ => model.start.clone(),
        };
        let mut next_boundary = 1usize;
        let run = integrate_free(
            model,
            &segs[k].values,
            &yb,
            &mut fin,
            (end, beat),
            opts.tolerance,
            steps,
            |st, body_step| {
                step(body_step);
                let t_end = start + st.t + st.h;
                while curvature.len() < n_samples {
                    let ts = curvature.len() as f64 * opts.sample;
                    if ts > t_end * (1.0 + 1e-14) {
                        break;
                    }
                    curvature.push(st.at(ts - start)[N]);
                }
                current.push(radau::Step { t: start + st.t, ..st.clone() });
                if st.t + st.h == next_boundary as f64 * beat {
                    std::mem::swap(&mut current, &mut previous);
                    current.clear();
                    last_beat_start = start + (next_boundary - 1) as f64 * beat;
                    next_boundary += 1;
                }
            },
            |i, t, y| boundary(i, t, y),
        );
        carry = Some(fin);
        run
    });
    let last = segs.last().expect("at least one stretch");
    let model = models.last().expect("a model per stretch");
    // κ̄ over the last whole beat (or the steps reached), at the held fin's phases
    let (beat_steps, t0) = if previous.is_empty() { (&current, 0.0) } else { (&previous, last_beat_start) };
    let beat = 1.0 / last.values[fi];
    let mut i = 0;
    let phases = model.held.1;
    let beat_curvature: Vec<f64> = (0..phases)
        .map(|j| {
            let t = t0 + beat * j as f64 / phases as f64;
            while i + 1 < beat_steps.len() && beat_steps[i].t + beat_steps[i].h < t {
                i += 1;
            }
            beat_steps.get(i).map_or(f64::NAN, |s| s.at(t)[N])
        })
        .collect();
    while curvature.len() < n_samples {
        curvature.push(*curvature.last().expect("the first sample"));
    }
    let fin = FinMotion {
        steps_per_beat: steps,
        loads: models[0].loads(),
        modes: model.modes(),
        curvature: harmonic_of(&beat_curvature),
        held_curvature: model.held.0,
        samples: curvature,
    };
    FreeSwim { simulation: finish(g, &last.values, opts, model.plain(), run, segs), fin }
}

/// The periodic turn of the free-swimming fin: the beat-periodic state of the
/// body's velocities and the fin's modal state together.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FreeTurn {
    /// Cycle mean of the turn rate: the heading's change over a beat over the beat (rad/s).
    pub omega1: f64,
    /// Cycle mean of the speed along the heading (m/s).
    pub v: f64,
    /// Cycle mean of the sway velocity (m/s; with sideslip).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<f64>,
    /// Signed radius of the circle through the beat-start positions (m), signed as
    /// `v/ω1`; `None` when straight.
    #[serde(rename = "R")]
    pub radius: Option<f64>,
    /// `2π/|mean ω1|` (s); `None` when straight.
    #[serde(rename = "T1")]
    pub period: Option<f64>,
    /// The fin's mean curvature over the beat.
    pub curvature: Harmonic,
    /// The same on the held body.
    pub held_curvature: Harmonic,
    /// The beat map's Floquet multipliers `(re, im)`, largest modulus first (the
    /// heading and position, on which the motion does not depend, left out).
    pub multipliers: Vec<[f64; 2]>,
    /// Every multiplier inside the unit circle.
    pub stable: bool,
    /// Newton iterations.
    pub iterations: usize,
    /// Beats integrated in all (the Jacobians' included).
    pub beats: usize,
    /// The beat map's last residual relative to the scales: the body's velocities'
    /// (below [`BODY_TOLERANCE`], or [`STALL_TOLERANCE`] where Newton stalls) and the
    /// fin's modal state's (below [`FIN_TOLERANCE`]).
    pub residual: [f64; 2],
}

/// The largest residual of the body's velocities over one beat, relative to `c·f`
/// and `f`, at which the free fin's periodic turn counts as found.
pub const BODY_TOLERANCE: f64 = 1e-9;

/// The same of the fin's modal state, relative to `θ0/L` and `ω0·θ0/L`.
pub const FIN_TOLERANCE: f64 = 1e-4;

/// Where Newton's iterates stop improving before [`BODY_TOLERANCE`] (the beat
/// map's smoothness at large deflections), the largest body residual at which the
/// best iterate is taken (and its residual reported).
pub const STALL_TOLERANCE: f64 = 1e-7;

/// Newton iterations allowed.
const MAX_ITERATIONS: usize = 30;

/// The beat map of the periodic state `s` (the body's velocities, then `q`,
/// `q̇`): the state after one beat from `s` at phase 0, and the heading's,
/// distance's and sway's changes over it with the displacement of O′.
fn beat_map<const N: usize>(
    model: &mut FreeFin,
    s: &[f64],
    steps: usize,
    last: Option<&mut Vec<radau::Step>>,
) -> Option<(Vec<f64>, [f64; 5])> {
    let beat = 1.0 / model.f();
    let n = model.modes();
    let slip = N == 8;
    let mut y = vec![0.0; N + 2 * n];
    y[3] = s[0];
    y[4] = s[1];
    let nb = if slip { 3 } else { 2 };
    if slip {
        y[6] = s[2];
    }
    y[N..].copy_from_slice(&s[nb..]);
    let tol = Tolerances {
        relative: 1e-10,
        absolute: vec![1e-10; y.len()],
        min_step: 1e-10 * beat,
        first_step: beat / steps as f64,
        fixed_steps: Some(steps),
    };
    let mut end = None;
    let mut keep = last;
    let (_, stop) = radau::integrate(
        |t, y| model.rate(t, y.as_slice()).map(DVector::from_vec),
        DVector::from_vec(y),
        beat,
        beat,
        &tol,
        |st| {
            if let Some(k) = keep.as_deref_mut() {
                k.push(st.clone());
            }
        },
        |_, _, y| end = Some(y.clone()),
    );
    if stop.is_some() {
        return None;
    }
    let y = end?;
    let mut out = vec![y[3], y[4]];
    if slip {
        out.push(y[6]);
    }
    out.extend(y.rows(N, 2 * n).iter());
    let moved = [y[2], y[5], if slip { y[7] } else { 0.0 }, y[0], y[1]];
    Some((out, moved))
}

/// Why the free fin's periodic turn was not found.
#[derive(Debug, Clone, PartialEq)]
pub enum TurnError {
    /// The fin has no periodic response on the held body to start from.
    Fin(FinError),
    /// Newton's method did not converge (why).
    NotConverged(String),
}

impl std::fmt::Display for TurnError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TurnError::Fin(e) => write!(f, "the fin: {e}"),
            TurnError::NotConverged(why) => write!(f, "the free fin's periodic turn: {why}"),
        }
    }
}

impl std::error::Error for TurnError {}

/// The periodic turn of the free-swimming fin at the gait `fin`'s `values` on the
/// body of `opts` (its mass, inertia, drag law and sideslip; its initial state and
/// duration unused), by Newton's method on the beat map from the body's velocities
/// `start = (v, ω1, u)` (e.g. a periodic turn of the anchored fin) with the fin's
/// held state, `steps` Radau IIA steps per beat; the Jacobian by differences, its
/// columns in parallel, kept while Newton converges fast.
pub fn periodic_turn(
    values: &[f64],
    opts: &Options,
    start: (f64, f64, f64),
    steps: usize,
) -> Result<FreeTurn, TurnError> {
    periodic_turn_of(FreeFin::new(values, opts).map_err(TurnError::Fin)?, start, steps)
}

/// [`periodic_turn`] of a model made already (e.g. [`FreeFin::with_loads`]).
pub fn periodic_turn_of(model: FreeFin, start: (f64, f64, f64), steps: usize) -> Result<FreeTurn, TurnError> {
    match model.slip {
        None => shoot::<6>(model, start, steps),
        Some(_) => shoot::<8>(model, start, steps),
    }
}

fn shoot<const N: usize>(mut model: FreeFin, start: (f64, f64, f64), steps: usize) -> Result<FreeTurn, TurnError> {
    let slip = N == 8;
    let n = model.modes();
    let mut s = vec![start.0, start.1];
    if slip {
        s.push(start.2);
    }
    s.extend(&model.start.0);
    s.extend(&model.start.1);
    let dim = s.len();
    let nb = dim - 2 * n;
    let f = model.f();
    let ell = model.offset.max(1e-3);
    let qs = model.theta.1.max(0.1) / model.x[generated::NPARAMS - 1];
    let scale: Vec<f64> = (0..dim)
        .map(|i| match i {
            i if i < nb => {
                if i == 1 {
                    f
                } else {
                    ell * f
                }
            }
            i if i < nb + n => qs,
            _ => qs * model.omega0,
        })
        .collect();
    let fail = |why: &str| TurnError::NotConverged(why.to_string());
    let mut beats = 0usize;
    // the monodromy, by differences and updated along the steps (Newton's); the
    // Floquet multipliers come from one by differences at the orbit found
    let mut broyden: Option<DMatrix<f64>> = None;
    let mut last_step: Option<(DVector<f64>, DVector<f64>)> = None;
    let mut last_norm = f64::INFINITY;
    let mut best: Option<(f64, f64, Vec<f64>)> = None;
    let mut stalled = 0usize;
    for iteration in 1..=MAX_ITERATIONS {
        let (p, _) =
            beat_map::<N>(&mut model, &s, steps, None).ok_or_else(|| fail("a beat could not be integrated"))?;
        beats += 1;
        let residual = DVector::from_iterator(dim, p.iter().zip(&s).map(|(a, b)| a - b));
        let scaled = |range: std::ops::Range<usize>| range.map(|i| (residual[i] / scale[i]).abs()).fold(0.0, f64::max);
        let (body, fin) = (scaled(0..nb), scaled(nb..dim));
        let norm = body.max(fin);
        // the beat map is smooth to about 1e-5 of the scales in the fin's fast modes
        // (the equations' accelerations are solved from large cancelling terms), far
        // less in the body's velocities, which decide the turn
        if broyden.is_some() && body < BODY_TOLERANCE && fin < FIN_TOLERANCE {
            let j = monodromy::<N>(&model, &s, &p, &scale, steps)?;
            beats += dim;
            return Ok(finish_turn::<N>(&mut model, &s, &j, steps, iteration, beats, (body, fin)));
        }
        // the best iterate so far, and how long since it last halved
        if fin < FIN_TOLERANCE && best.as_ref().is_none_or(|(b, ..)| body < *b) {
            let halved = best.as_ref().is_none_or(|(b, ..)| body < 0.5 * *b);
            best = Some((body, fin, s.clone()));
            if halved {
                stalled = 0;
            }
        }
        if best.is_some() {
            stalled += 1;
        }
        // a fixed point the beat map's smoothness does not let Newton reach to
        // BODY_TOLERANCE (large deflections): the best iterate, if it is within
        // STALL_TOLERANCE, with its residual reported
        if stalled > 4 || iteration == MAX_ITERATIONS {
            if let Some((b, f, sb)) = best.take().filter(|(b, ..)| *b < STALL_TOLERANCE) {
                let (pb, _) = beat_map::<N>(&mut model, &sb, steps, None)
                    .ok_or_else(|| fail("a beat could not be integrated"))?;
                let j = monodromy::<N>(&model, &sb, &pb, &scale, steps)?;
                beats += dim + 1;
                return Ok(finish_turn::<N>(&mut model, &sb, &j, steps, iteration, beats, (b, f)));
            }
            break;
        }
        // Broyden's update of the monodromy from the last step (scaled), which
        // keeps the chord steps quadratic-like away from where it was taken
        if let (Some(b), Some((ds, r_old))) = (broyden.as_mut(), last_step.as_ref()) {
            let w = |i: usize| 1.0 / (scale[i] * scale[i]);
            let dr = &residual - r_old;
            let pred = &*b * ds - ds;
            let den: f64 = (0..dim).map(|i| ds[i] * ds[i] * w(i)).sum();
            if den > 0.0 {
                for r in 0..dim {
                    let e = (dr[r] - pred[r]) / den;
                    for c in 0..dim {
                        b[(r, c)] += e * ds[c] * w(c);
                    }
                }
            }
        }
        if broyden.is_none() || norm > 0.5 * last_norm {
            broyden = Some(monodromy::<N>(&model, &s, &p, &scale, steps)?);
            beats += dim;
        }
        last_norm = norm;
        let j = broyden.as_ref().expect("a Jacobian");
        let a = j - DMatrix::<f64>::identity(dim, dim);
        let step = a.lu().solve(&(-&residual)).ok_or_else(|| fail("the beat map's Newton matrix is singular"))?;
        last_step = Some((step.clone(), residual));
        for (x, d) in s.iter_mut().zip(step.iter()) {
            *x += d;
        }
        if !s.iter().all(|x| x.is_finite()) {
            return Err(fail("Newton's iterate left every bounded state"));
        }
    }
    Err(fail(&format!(
        "no convergence in {MAX_ITERATIONS} Newton iterations (the beat map's fixed point to {STALL_TOLERANCE:e} of the \
         body's scales at worst)"
    )))
}

/// The monodromy of the beat map at `s` (`p` its image) by forward differences,
/// the columns in parallel: `dim` beats.
fn monodromy<const N: usize>(
    model: &FreeFin,
    s: &[f64],
    p: &[f64],
    scale: &[f64],
    steps: usize,
) -> Result<DMatrix<f64>, TurnError> {
    use rayon::prelude::*;
    let dim = s.len();
    let cols: Vec<Option<Vec<f64>>> = (0..dim)
        .into_par_iter()
        .map(|c| {
            let mut m = model.clone();
            let mut sp = s.to_vec();
            let h = 1e-6 * scale[c];
            sp[c] += h;
            beat_map::<N>(&mut m, &sp, steps, None).map(|(pc, _)| pc.iter().zip(p).map(|(a, b)| (a - b) / h).collect())
        })
        .collect();
    let mut j = DMatrix::zeros(dim, dim);
    for (c, col) in cols.into_iter().enumerate() {
        let col = col.ok_or_else(|| TurnError::NotConverged("a perturbed beat could not be integrated".into()))?;
        for r in 0..dim {
            j[(r, c)] = col[r];
        }
    }
    Ok(j)
}

fn finish_turn<const N: usize>(
    model: &mut FreeFin,
    s: &[f64],
    j: &DMatrix<f64>,
    steps: usize,
    iterations: usize,
    beats: usize,
    (body, fin): (f64, f64),
) -> FreeTurn {
    let f = model.f();
    let beat = 1.0 / f;
    let mut steps_kept = Vec::new();
    let (_, moved) = beat_map::<N>(model, s, steps, Some(&mut steps_kept)).expect("the converged beat integrates");
    let [dpsi, dist, du, dx, dz] = moved;
    let (omega1, v) = (dpsi * f, dist * f);
    let u = (N == 8).then_some(du * f);
    // the circle through the beat-start positions: chord over twice the half-turn's sine
    let chord = dx.hypot(dz);
    let turning = dpsi != 0.0 && (v / omega1).abs() <= crate::turns::STRAIGHT_RADIUS;
    let radius = turning.then(|| (chord / (2.0 * (0.5 * dpsi).sin()).abs()) * (v / omega1).signum());
    let phases = model.held.1;
    let mut i = 0;
    let samples: Vec<f64> = (0..phases)
        .map(|k| {
            let t = beat * k as f64 / phases as f64;
            while i + 1 < steps_kept.len() && steps_kept[i].t + steps_kept[i].h < t {
                i += 1;
            }
            steps_kept[i].at(t)[N]
        })
        .collect();
    let mut multipliers: Vec<[f64; 2]> = j.complex_eigenvalues().iter().map(|z| [z.re, z.im]).collect();
    multipliers.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
    let stable = multipliers.first().is_some_and(|m| m[0].hypot(m[1]) < 1.0);
    FreeTurn {
        omega1,
        v,
        u,
        radius,
        period: turning.then(|| std::f64::consts::TAU / omega1.abs()),
        curvature: harmonic_of(&samples),
        held_curvature: model.held.0,
        multipliers,
        stable,
        iterations,
        beats: beats + 1,
        residual: [body, fin],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::{Body, Drag};

    #[test]
    fn the_fin_s_run_options_are_checked_together_in_order() {
        use FinOption::*;
        use FinOptionError as E;
        fn free(anchored: bool, steps: Option<usize>, loads: Option<&str>) -> Result<Option<(usize, Option<&str>)>, E> {
            free_fin_options(SPEC.name, anchored, steps, loads)
        }
        // another gait: nothing to integrate, and any fin option is the first conflict
        assert_eq!(free_fin_options::<&str>("rigid", false, None, None), Ok(None));
        assert_eq!(free_fin_options("rigid", true, Some(64), Some("x")), Err(E::NotTheFin(Anchored)));
        assert_eq!(free_fin_options("rigid", false, Some(64), Some("x")), Err(E::NotTheFin(Steps)));
        assert_eq!(free_fin_options("rigid", false, None, Some("x")), Err(E::NotTheFin(Loads)));
        // the anchored fin takes neither steps nor loads
        assert_eq!(free(true, None, None), Ok(None));
        assert_eq!(free(true, Some(64), Some("x")), Err(E::Anchored(Steps)));
        assert_eq!(free(true, None, Some("x")), Err(E::Anchored(Loads)));
        // the free fin: the default steps, the range's ends in, beyond them out; loads as given
        assert_eq!(free(false, None, None), Ok(Some((DEFAULT_STEPS_PER_BEAT, None))));
        assert_eq!(free(false, Some(STEPS_PER_BEAT.0), Some("x")), Ok(Some((STEPS_PER_BEAT.0, Some("x")))));
        assert_eq!(free(false, Some(STEPS_PER_BEAT.1), None), Ok(Some((STEPS_PER_BEAT.1, None))));
        assert_eq!(free(false, Some(STEPS_PER_BEAT.0 - 1), None), Err(E::Steps(STEPS_PER_BEAT.0 - 1)));
        assert_eq!(free(false, Some(STEPS_PER_BEAT.1 + 1), Some("x")), Err(E::Steps(STEPS_PER_BEAT.1 + 1)));
    }

    /// A light body's one-second run: the options these tests build their fins with.
    fn light_body() -> Options {
        Options {
            body: Body { mass: 0.1, inertia: 1e-4 },
            initial: (0.0, 0.0),
            duration: 1.0,
            sample: 0.1,
            drag: Drag::Abs,
            tolerance: 1e-10,
            sideslip: None,
        }
    }

    #[test]
    fn the_force_columns_by_hand_are_the_generated_functions() {
        let g: &GaitSpec = &SPEC;
        for settings in [&["f=2", "theta_b=20deg"][..], &["shaft=0.01", "C_A=0.7", "theta_0=40deg"]] {
            let mut v = g.preset("tan2010-exp").unwrap();
            for s in settings {
                g.set(&mut v, s).unwrap();
            }
            let opts = light_body();
            let mut m = FreeFin::new(&v, &opts).unwrap();
            let (q, qd) = (m.start.0.clone(), m.start.1.clone());
            for phase in [0.3f64, 2.0, 4.5] {
                let (tb, t0, w0) = (m.theta.0, m.theta.1, m.omega0);
                let th = [tb + t0 * phase.sin(), t0 * phase.cos() * w0, -t0 * phase.sin() * w0 * w0];
                m.fill_table(th, &q, &qd);
                let by_hand = m.force_columns();
                let generated = m.force_columns_generated(phase);
                let scale = generated.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
                assert!(scale > 0.0);
                for (a, b) in by_hand.iter().zip(&generated) {
                    for k in 0..3 {
                        assert!((a[k] - b[k]).abs() < 1e-9 * scale, "{settings:?} phase {phase}: {a:?} against {b:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_fin_acceleration_columns_are_the_residual_s_differences() {
        let g: &GaitSpec = &SPEC;
        let v = g.preset("tan2010-exp").unwrap();
        let p = fin_params(&v);
        let mut fin = Dynamics::new(p, &FinAccuracy::default());
        let n = fin.modes();
        let q: Vec<f64> = (0..n).map(|k| 3.0 / (1.0 + k as f64)).collect();
        let qd: Vec<f64> = (0..n).map(|k| 20.0 * (k as f64 - 2.0)).collect();
        let zero = vec![0.0; n];
        for lighthill in [false, true] {
            let frame = Frame {
                offset: 0.047,
                velocity: [0.01, 0.05],
                acceleration: [0.0; 2],
                omega: 0.7,
                omega_dot: 0.0,
                lighthill,
            };
            let r0 = fin.residual(0.1, &q, &qd, &zero, Some(&frame)).0.to_vec();
            let (mqq, mqb) = fin.acceleration_columns(Some(&frame));
            let scale = mqq.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let h = 1e3;
            for l in 0..n + 3 {
                let mut qdd = zero.clone();
                let mut fr = frame;
                match l.checked_sub(n) {
                    None => qdd[l] = h,
                    Some(0) => fr.acceleration[0] = h,
                    Some(1) => fr.acceleration[1] = h,
                    Some(_) => fr.omega_dot = h,
                }
                let r = fin.residual(0.1, &q, &qd, &qdd, Some(&fr)).0;
                for k in 0..n {
                    let fd = (r[k] - r0[k]) / h;
                    let col = if l < n { mqq[k * n + l] } else { mqb[k * 3 + l - n] };
                    assert!((fd - col).abs() < 1e-9 * scale.max(col.abs()), "column {l}, mode {k}: {col} against {fd}");
                }
            }
        }
    }

    #[test]
    fn the_fin_s_lighthill_loads_have_the_generated_functions_moment_about_the_joint() {
        // with no drag, no fin mass and no shaft link, the servo's torque under
        // Lighthill's loads is minus their moment about the joint, which the
        // generated functions (the symbolic derivation on the tail's own rule) give
        // independently of the fin's quadrature; the strip's loads miss the
        // tangential and trailing-edge parts
        let g: &GaitSpec = &SPEC;
        let mut vals = g.preset("tan2010-exp").unwrap();
        for s in ["shaft=0", "rho_fin=0", "C_D=0", "theta_b=20deg", "theta_0=30deg", "E=2e9"] {
            g.set(&mut vals, s).unwrap();
        }
        let opts = light_body();
        let mut m = FreeFin::new(&vals, &opts).unwrap();
        let n = m.modes();
        let w0 = m.omega0;
        let nk = crate::gait::INSTANT_TERMS;
        for (t, (u, v, w1), (ud, vd, wd)) in
            [(0.13, (0.012, 0.07, 0.9), (0.3, -0.2, 1.5)), (0.31, (-0.02, 0.11, -0.4), (-0.1, 0.4, -2.0))]
        {
            let s = w0 * t;
            let (tb, t0) = m.theta;
            let th = [tb + t0 * s.sin(), t0 * w0 * s.cos(), -t0 * w0 * w0 * s.sin()];
            let q: Vec<f64> = m.start.0.iter().enumerate().map(|(k, x)| 1.3 * x + 0.2 / (1.0 + k as f64)).collect();
            let qd: Vec<f64> = m.start.1.iter().enumerate().map(|(k, x)| 0.7 * x - 3.0 * k as f64).collect();
            let qdd: Vec<f64> = (0..n).map(|k| 400.0 * (1.0 - k as f64)).collect();
            // the generated functions at this state, the fin's q̈ in the table's φ̈
            m.fill_table(th, &q, &qd);
            for (k, psi) in m.shapes.chunks(n).enumerate() {
                let i = m.shaft_nodes + k;
                m.phiss[i] += psi.iter().zip(&qdd).map(|(p, a)| p * a).sum::<f64>() / (w0 * w0);
            }
            let c = m.tail_coefficients(s);
            let hm = 0.5 * std::f64::consts::PI * m.rho * m.x[0] * m.x[0] / m.added_mass_coefficient / 4.0;
            let mono = [1.0, w1, w1 * w1, v, w1 * v, v * v, vd, wd, u, w1 * u, v * u, u * u, ud];
            let sum = |b: usize| hm * (0..nk).map(|k| c[b * nk + k] * mono[k]).sum::<f64>();
            let (tau, fx) = (sum(1), sum(2));
            let joint = tau - m.offset * fx;
            let mut torque = |lighthill: bool| {
                let frame = Frame {
                    offset: m.offset,
                    velocity: [u, v],
                    acceleration: [ud, vd],
                    omega: w1,
                    omega_dot: wd,
                    lighthill,
                };
                m.fin.residual(t, &q, &qd, &qdd, Some(&frame)).1
            };
            let (on, off) = (torque(true), torque(false));
            assert!(
                (on + joint).abs() < 1e-10 * joint.abs(),
                "t = {t}: the fin's {on:e} against the generated {joint:e}"
            );
            assert!((off + joint).abs() > 1e-3 * joint.abs(), "t = {t}: the strip's {off:e} against {joint:e}");
        }
    }
}
