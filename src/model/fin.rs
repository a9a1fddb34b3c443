//! The passive flexible fin on the servo shaft (docs/fin.md): an inextensible,
//! unshearable elastic strip clamped at the end of a rigid shaft that turns as
//! `θ(t) = θb + θ0·sin ω0t` about a fixed joint, loaded by the water's normal force
//! of strip theory (added mass and drag), its periodic shape found directly.
//!
//! **Model.** Arclength `s ∈ [0, L]` from the fin's root, tangent angle
//! `φ(s,t) = θ(t) + α(s,t)` with `α(0,t) = 0`; positions in the body frame of the
//! conventions (`τ(φ) = (sin φ, −cos φ)` down the tail, `n = dτ/dφ = (cos φ, sin φ)`),
//! `r(s,t) = J + ℓs·τ(θ) + ∫₀ˢ τ(φ) dσ` with no small-deflection approximation.
//! Loads per length `q = −[m·∂ₜV + ½ρ·C_D·b·|V|V]·n` with `V = ∂ₜr·n`, `m = πρb²/4`;
//! bending moment `M = EI·(∂ₛα + η·∂ₛ∂ₜα)`; the virtual work
//! `∫₀ᴸ [(μ∂ₜₜr − q)·δr + M·∂ₛδα] ds = 0` for every `δα` with `δα(0) = 0`.
//!
//! **Discretisation.** Galerkin in space: `∂ₛα = Σ_k q_k(t)·P_{k−1}(2s/L − 1)`
//! (Legendre polynomials, so `α(L)/L = q_1` is the mean curvature and the
//! bending stiffness is diagonal, `EI·L/(2k − 1)`), the load integrals on an
//! `n`-point Gauss–Legendre rule with its exact integration matrix for the
//! integrals from the root, the drag's `|V|V = sign(V)·V²` with the rule's weights
//! split at the zeros of `V` along the fin ([`SignSplit`]). Fourier collocation in time: `q_k` at `M` equispaced
//! phases of one beat, derivatives by the trigonometric differentiation matrices,
//! the virtual-work residual zero at every phase, solved by Newton's method on all
//! `N·M` unknowns at once (continuation in the amplitude `θ0` when the full one
//! fails), so the periodic state is found without integrating any transient.

use nalgebra::{DMatrix, DVector};

use crate::numerics::sign_split::SignSplit;
use crate::quadrature::{cumulative, gauss_legendre};
use crate::units::parse_value;

/// A parameter of the fin (`--set NAME=VALUE`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinParam {
    /// Identifier.
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// One line of description.
    pub description: &'static str,
    /// What a value must be.
    pub bound: Bound,
}

/// The values a fin parameter may take (every one finite).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// An angle within ±180°.
    Angle,
    /// An amplitude: from 0 to 180°.
    Amplitude,
    /// Greater than zero.
    Positive,
    /// Zero or more.
    NonNegative,
}

/// The fin's parameters, in the order of [`FinParams::values`].
pub const FIN_PARAMETERS: [FinParam; NFIN] = [
    FinParam { name: "theta_b", unit: "rad", description: "bias of the shaft angle", bound: Bound::Angle },
    FinParam { name: "theta_0", unit: "rad", description: "amplitude of the shaft angle", bound: Bound::Amplitude },
    FinParam { name: "f", unit: "Hz", description: "beat frequency", bound: Bound::Positive },
    FinParam { name: "L", unit: "m", description: "fin length (root to tip)", bound: Bound::Positive },
    FinParam { name: "b", unit: "m", description: "fin span (the depth of the strip)", bound: Bound::Positive },
    FinParam {
        name: "E",
        unit: "Pa",
        description: "Young's modulus of the fin (1e20: rigid to 1e-9)",
        bound: Bound::Positive,
    },
    FinParam { name: "thickness", unit: "m", description: "fin thickness h", bound: Bound::Positive },
    FinParam { name: "rho_fin", unit: "kg/m^3", description: "density of the fin material", bound: Bound::NonNegative },
    FinParam {
        name: "C_D",
        unit: "1",
        description: "normal drag coefficient of the strip (its shape only; the body's is Cd)",
        bound: Bound::NonNegative,
    },
    FinParam { name: "eta", unit: "s", description: "Kelvin-Voigt time of the material", bound: Bound::NonNegative },
    FinParam {
        name: "shaft",
        unit: "m",
        description: "rigid shaft from the joint to the fin's root (the tail is shaft + L)",
        bound: Bound::NonNegative,
    },
    FinParam { name: "rho", unit: "kg/m^3", description: "density of the water", bound: Bound::Positive },
    FinParam {
        name: "C_A",
        unit: "1",
        description:
            "added-mass coefficient: the strip's virtual mass per length is C_A*pi*rho*b^2/4 (1: strip theory)",
        bound: Bound::Positive,
    },
];

/// How many parameters a fin has ([`FIN_PARAMETERS`]).
pub const NFIN: usize = 13;

/// A named fin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinPreset {
    /// Name (`--preset`).
    pub name: &'static str,
    /// What it is and where its values come from.
    pub description: &'static str,
    /// The values, in the order of [`FIN_PARAMETERS`].
    pub values: [f64; NFIN],
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The fins of the paper's section IV on the tan2010-exp servo motion of Fig. 13
/// (θb = 20°, θ0 = 22.5°, 2 Hz): the transparency film and the carbon foil, both
/// 5.3 cm × 1.7 cm. Material values are estimates (docs/fin.md gives the sources).
pub const FIN_PRESETS: [FinPreset; 2] = [
    FinPreset {
        name: "film",
        description: "3M transparency film (polyester, PET): E ≈ 4 GPa, h ≈ 0.1 mm, ρ ≈ 1390 kg/m³ (estimates)",
        values: [20.0 * DEG, 22.5 * DEG, 2.0, 0.053, 0.017, 4.0e9, 1.0e-4, 1390.0, 2.0, 0.0, 0.0, 1000.0, 1.0],
    },
    FinPreset {
        name: "carbon",
        description: "carbon-fibre foil: E ≈ 70 GPa, h ≈ 0.5 mm, ρ ≈ 1550 kg/m³ (estimates)",
        values: [20.0 * DEG, 22.5 * DEG, 2.0, 0.053, 0.017, 7.0e10, 5.0e-4, 1550.0, 2.0, 0.0, 0.0, 1000.0, 1.0],
    },
];

/// The fin and its servo motion, SI units.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FinParams {
    /// Bias of the shaft angle (rad).
    pub theta_b: f64,
    /// Amplitude of the shaft angle (rad).
    pub theta_0: f64,
    /// Beat frequency (Hz).
    pub f: f64,
    /// Fin length (m).
    #[serde(rename = "L")]
    pub length: f64,
    /// Fin span (m).
    pub b: f64,
    /// Young's modulus (Pa).
    #[serde(rename = "E")]
    pub young: f64,
    /// Thickness (m).
    pub thickness: f64,
    /// Density of the fin (kg/m³).
    pub rho_fin: f64,
    /// Normal drag coefficient.
    #[serde(rename = "C_D")]
    pub drag: f64,
    /// Kelvin–Voigt time (s).
    pub eta: f64,
    /// Rigid shaft length (m).
    pub shaft: f64,
    /// Density of the water (kg/m³).
    pub rho: f64,
    /// Added-mass coefficient: the strip's virtual mass per length is `C_A·πρb²/4`
    /// (1, the default: Lighthill's strip theory; below 1, a three-dimensional
    /// correction for a fin only a few spans long).
    #[serde(rename = "C_A")]
    pub added_mass_coefficient: f64,
}

/// What is wrong with a fin or why its periodic response was not found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FinError {
    /// No preset of that name.
    #[error("unknown fin preset `{name}`; the presets are: {choices}")]
    UnknownPreset {
        /// What was asked for.
        name: String,
        /// The valid names.
        choices: String,
    },
    /// No parameter of that name.
    #[error("unknown fin parameter `{name}`; the parameters are: {choices}")]
    UnknownParameter {
        /// What was asked for.
        name: String,
        /// The valid names.
        choices: String,
    },
    /// A setting is not `KEY=VALUE`.
    #[error("`{text}` is not KEY=VALUE (for example thickness=0.1e-3)")]
    NotKeyValue {
        /// The text.
        text: String,
    },
    /// A value that is not allowed.
    #[error("`{name}` = {value}: {expected}")]
    BadValue {
        /// Parameter.
        name: String,
        /// The value (SI), or the text that is not a number.
        value: String,
        /// What it must be.
        expected: String,
    },
    /// An accuracy setting out of range.
    #[error("{0}")]
    BadAccuracy(String),
    /// A point of a response curve failed.
    #[error("{0}")]
    AtPoint(String),
    /// Newton's method found no periodic state.
    #[error("no periodic response found: {0}")]
    NotConverged(String),
}

impl FinParams {
    /// A preset.
    pub fn preset(name: &str) -> Result<FinParams, FinError> {
        FIN_PRESETS.iter().find(|p| p.name == name).map(|p| FinParams::from_values(&p.values)).ok_or_else(|| {
            FinError::UnknownPreset {
                name: name.into(),
                choices: FIN_PRESETS.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
            }
        })
    }

    /// From values in the order of [`FIN_PARAMETERS`] (unchecked: see [`FinParams::check`]).
    pub fn from_values(v: &[f64; NFIN]) -> FinParams {
        FinParams {
            theta_b: v[0],
            theta_0: v[1],
            f: v[2],
            length: v[3],
            b: v[4],
            young: v[5],
            thickness: v[6],
            rho_fin: v[7],
            drag: v[8],
            eta: v[9],
            shaft: v[10],
            rho: v[11],
            added_mass_coefficient: v[12],
        }
    }

    /// The values in the order of [`FIN_PARAMETERS`].
    pub fn values(&self) -> [f64; NFIN] {
        [
            self.theta_b,
            self.theta_0,
            self.f,
            self.length,
            self.b,
            self.young,
            self.thickness,
            self.rho_fin,
            self.drag,
            self.eta,
            self.shaft,
            self.rho,
            self.added_mass_coefficient,
        ]
    }

    /// The index of a parameter by name.
    pub fn index(name: &str) -> Result<usize, FinError> {
        FIN_PARAMETERS.iter().position(|p| p.name == name).ok_or_else(|| FinError::UnknownParameter {
            name: name.into(),
            choices: FIN_PARAMETERS.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
        })
    }

    /// Sets parameter `i` to `x`, checking it.
    pub fn set_value(&mut self, i: usize, x: f64) -> Result<(), FinError> {
        check_value(i, x)?;
        let mut v = self.values();
        v[i] = x;
        *self = FinParams::from_values(&v);
        Ok(())
    }

    /// Applies one `KEY=VALUE` setting (angles may carry `deg`).
    pub fn set(&mut self, setting: &str) -> Result<(), FinError> {
        let (key, val) = setting.split_once('=').ok_or_else(|| FinError::NotKeyValue { text: setting.into() })?;
        let i = FinParams::index(key.trim())?;
        let x = parse_value(val).map_err(|message| FinError::BadValue {
            name: key.trim().into(),
            value: val.trim().into(),
            expected: message,
        })?;
        self.set_value(i, x)
    }

    /// Checks every value.
    pub fn check(&self) -> Result<(), FinError> {
        self.values().iter().enumerate().try_for_each(|(i, &x)| check_value(i, x))
    }

    /// ω0 = 2πf (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.f
    }

    /// Mass per length of the fin μ = ρ_fin·b·h (kg/m).
    pub fn mu(&self) -> f64 {
        self.rho_fin * self.b * self.thickness
    }

    /// Bending stiffness EI = E·b·h³/12 (N·m²).
    pub fn ei(&self) -> f64 {
        self.young * self.b * self.thickness.powi(3) / 12.0
    }

    /// Virtual mass per length m = C_A·πρb²/4 (kg/m).
    pub fn added_mass(&self) -> f64 {
        self.added_mass_coefficient * std::f64::consts::PI * self.rho * self.b * self.b / 4.0
    }
}

fn check_value(i: usize, x: f64) -> Result<(), FinError> {
    let p = &FIN_PARAMETERS[i];
    let bad =
        |expected: &str| FinError::BadValue { name: p.name.into(), value: format!("{x}"), expected: expected.into() };
    if !x.is_finite() {
        return Err(bad("must be a finite number"));
    }
    let pi = std::f64::consts::PI;
    match p.bound {
        Bound::Angle if x.abs() > pi => Err(bad("must be within ±180deg")),
        Bound::Amplitude if !(0.0..=pi).contains(&x) => Err(bad("must be from 0 to 180deg")),
        Bound::Positive if x <= 0.0 => Err(bad(&format!("must be positive ({})", p.unit))),
        Bound::NonNegative if x < 0.0 => Err(bad(&format!("must not be negative ({})", p.unit))),
        _ => Ok(()),
    }
}

/// The discretisation's sizes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FinAccuracy {
    /// Legendre modes of the curvature `N`.
    pub modes: usize,
    /// Gauss nodes along the fin.
    pub arc_nodes: usize,
    /// Collocation phases per beat `M` (even).
    pub time_nodes: usize,
}

impl Default for FinAccuracy {
    fn default() -> Self {
        FinAccuracy { modes: 8, arc_nodes: 24, time_nodes: 96 }
    }
}

impl FinAccuracy {
    /// Checks the sizes.
    pub fn check(&self) -> Result<(), FinError> {
        if !(1..=40).contains(&self.modes) {
            return Err(FinError::BadAccuracy(format!("modes = {}: expected 1 to 40", self.modes)));
        }
        if self.arc_nodes < self.modes + 2 || self.arc_nodes > 400 {
            return Err(FinError::BadAccuracy(format!(
                "arc nodes = {}: expected {} (modes + 2) to 400",
                self.arc_nodes,
                self.modes + 2
            )));
        }
        if self.time_nodes < 8 || !self.time_nodes.is_multiple_of(2) || self.time_nodes > 1024 {
            return Err(FinError::BadAccuracy(format!(
                "time nodes = {}: expected an even number from 8 to 1024",
                self.time_nodes
            )));
        }
        Ok(())
    }
}

/// The fixed pieces of the discretisation along the fin.
#[derive(Debug, Clone)]
struct Arc {
    n: usize,
    nq: usize,
    /// Gauss weights scaled to `[0, L]`.
    w: Vec<f64>,
    /// `C[j][i]` (row-major): `∫₀^{s_j} ℓ_i`, scaled to `[0, L]`.
    c: Vec<f64>,
    /// `C` and `Cᵀ` as matrices, for products with many columns at once.
    cm: DMatrix<f64>,
    cmt: DMatrix<f64>,
    /// `ψ_k(s_j)` at `j·n + k`.
    psi: Vec<f64>,
    /// The stiffness's diagonal `L/(2k − 1)`.
    stiff: Vec<f64>,
    /// The rule's weights split at the zeros of the normal velocity (the drag's).
    split: &'static SignSplit,
}

/// Legendre polynomials `P_0 … P_n` at `x`.
fn legendre_all(n: usize, x: f64) -> Vec<f64> {
    let mut p = vec![1.0; n + 1];
    if n >= 1 {
        p[1] = x;
    }
    for k in 2..=n {
        let kf = k as f64;
        p[k] = ((2.0 * kf - 1.0) * x * p[k - 1] - (kf - 1.0) * p[k - 2]) / kf;
    }
    p
}

/// `ψ_k(s) = ∫₀ˢ P_{k−1}(2σ/L − 1) dσ`, `k = 1..=n`, at `x = 2s/L − 1`.
fn psi_at(n: usize, x: f64, length: f64) -> Vec<f64> {
    let p = legendre_all(n, x);
    (1..=n)
        .map(
            |k| {
                if k == 1 {
                    0.5 * length * (x + 1.0)
                } else {
                    0.5 * length * (p[k] - p[k - 2]) / (2.0 * k as f64 - 1.0)
                }
            },
        )
        .collect()
}

/// Tables computed once per size (at most one per size the accuracy allows).
type SizeCache<T> = std::sync::Mutex<Vec<(usize, &'static T)>>;

/// The entry of `cache` for `size`, made by `make` the first time.
fn cached<T>(cache: &'static SizeCache<T>, size: usize, make: impl FnOnce() -> T) -> &'static T {
    let mut entries = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&(_, r)) = entries.iter().find(|(m, _)| *m == size) {
        return r;
    }
    let r: &'static T = Box::leak(Box::new(make()));
    entries.push((size, r));
    r
}

/// A Gauss–Legendre rule on `[0, 1]`: nodes, weights, integration matrix
/// ([`cumulative`]) and the split for the drag ([`SignSplit`]).
type ArcRule = (Vec<f64>, Vec<f64>, Vec<f64>, SignSplit);

/// The Gauss–Legendre rule on `[0, 1]` with `nq` nodes and what goes with it.
fn arc_rule(nq: usize) -> &'static ArcRule {
    static RULES: SizeCache<ArcRule> = std::sync::Mutex::new(Vec::new());
    cached(&RULES, nq, || {
        let g = gauss_legendre(nq);
        (g.node, g.weight, cumulative(nq), SignSplit::new(nq))
    })
}

impl Arc {
    fn new(length: f64, acc: &FinAccuracy) -> Arc {
        let (n, nq) = (acc.modes, acc.arc_nodes);
        let (node, weight, cumul, split) = arc_rule(nq);
        let w = weight.iter().map(|w| w * length).collect();
        let c: Vec<f64> = cumul.iter().map(|c| c * length).collect();
        let mut psi = vec![0.0; nq * n];
        for (j, &xi) in node.iter().enumerate() {
            psi[j * n..(j + 1) * n].copy_from_slice(&psi_at(n, 2.0 * xi - 1.0, length));
        }
        let stiff = (1..=n).map(|k| length / (2.0 * k as f64 - 1.0)).collect();
        let cm = DMatrix::from_row_slice(nq, nq, &c);
        let cmt = cm.transpose();
        Arc { n, nq, w, c, cm, cmt, psi, stiff, split }
    }

    /// `out_j = Σ_i C_ji·v_i` for two components.
    fn integrate_from_root(&self, v: &[[f64; 2]], out: &mut [[f64; 2]]) {
        for (j, o) in out.iter_mut().enumerate() {
            let row = &self.c[j * self.nq..(j + 1) * self.nq];
            let (mut x, mut z) = (0.0, 0.0);
            for (ci, vi) in row.iter().zip(v) {
                x += ci * vi[0];
                z += ci * vi[1];
            }
            *o = [x, z];
        }
    }

    /// `out_i = Σ_j w_j·C_ji·v_j` (the integral of `v` from `s_i` to the tip's side,
    /// the adjoint of [`Arc::integrate_from_root`]).
    fn integrate_adjoint(&self, v: &[[f64; 2]], out: &mut [[f64; 2]]) {
        out.iter_mut().for_each(|o| *o = [0.0; 2]);
        for (j, (vj, wj)) in v.iter().zip(&self.w).enumerate() {
            let row = &self.c[j * self.nq..(j + 1) * self.nq];
            let (gx, gz) = (wj * vj[0], wj * vj[1]);
            for (o, ci) in out.iter_mut().zip(row) {
                o[0] += ci * gx;
                o[1] += ci * gz;
            }
        }
    }
}

/// The state of the fin at one phase, and what the loads do there.
#[derive(Debug, Clone, Default)]
struct Local {
    /// The virtual-work residual per mode.
    residual: Vec<f64>,
    /// The shaft torque about the joint (N·m).
    torque: f64,
    /// The power the water's drag and the material's damping take out (W).
    dissipation: f64,
    /// The tip's position (body frame).
    tip: [f64; 2],
}

/// The motion of the body the fin's joint is on, in the body frame x′–z′
/// (docs/fin.md, "The free-swimming fin"): O′ moves at `(u, v)` and turns at `ω1`;
/// the joint is at `(0, −c)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Frame {
    /// `c`, from O′ to the joint (m).
    pub offset: f64,
    /// `(u, v)` (m/s).
    pub velocity: [f64; 2],
    /// `(u̇, v̇)` (m/s²).
    pub acceleration: [f64; 2],
    /// `ω1` (rad/s).
    pub omega: f64,
    /// `ω̇1` (rad/s²).
    pub omega_dot: f64,
    /// The fin loaded as the body is, by Lighthill's force (the paper's eqs. 1–2):
    /// `−m·d/dt(w n)` whole, its tangential part `m·w·(φ̇ + ω1)·τ` included, and the
    /// trailing edge's `m·(u w n − ½ w² τ)` (`u = V·τ`, `w = V·n` at the tip),
    /// instead of the strip's normal load alone (docs/fin.md, "Lighthill's loads").
    pub lighthill: bool,
}

/// Scratch space for [`Model::local`].
#[derive(Debug, Clone)]
struct Scratch {
    n: Vec<[f64; 2]>,
    r: Vec<[f64; 2]>,
    bk: Vec<[f64; 2]>,
    tau: Vec<[f64; 2]>,
    phid: Vec<f64>,
    a: Vec<[f64; 2]>,
    b: Vec<[f64; 2]>,
    rt: Vec<[f64; 2]>,
    rtt: Vec<[f64; 2]>,
    g: Vec<[f64; 2]>,
    big_g: Vec<[f64; 2]>,
    /// The second rates of the tangent angle `φ̈`.
    phidd: Vec<f64>,
    /// The points' velocity `ṙ` and acceleration `r̈` with the shaft's (and the
    /// body's) parts, the normal velocity `V` and the normal load `m·V̇ + d·σ·V²`
    /// (`d|V|V` with the split rule's factor `σ`).
    vel: Vec<[f64; 2]>,
    acc: Vec<[f64; 2]>,
    normal_velocity: Vec<f64>,
    normal_load: Vec<f64>,
    /// The drag's sign factors `σ_j` (`d·σ_j·V_j²` for `d|V|V`: the rule split at the
    /// zeros of `V`, [`SignSplit`]) and their scratch.
    sign: Vec<f64>,
    split_work: Vec<f64>,
    /// The trailing edge's force on the fin (Lighthill's loads; zero otherwise).
    tip_force: [f64; 2],
}

impl Scratch {
    fn new(nq: usize) -> Scratch {
        let v = vec![[0.0; 2]; nq];
        Scratch {
            n: v.clone(),
            r: v.clone(),
            bk: Vec::new(),
            tau: v.clone(),
            phid: vec![0.0; nq],
            a: v.clone(),
            b: v.clone(),
            rt: v.clone(),
            rtt: v.clone(),
            g: v.clone(),
            big_g: v.clone(),
            phidd: vec![0.0; nq],
            vel: v.clone(),
            acc: v,
            normal_velocity: vec![0.0; nq],
            normal_load: vec![0.0; nq],
            sign: vec![0.0; nq],
            split_work: Vec::new(),
            tip_force: [0.0; 2],
        }
    }
}

#[derive(Debug, Clone)]
struct Model {
    p: FinParams,
    arc: Arc,
    mu: f64,
    m: f64,
    ei: f64,
    drag: f64,
    /// Fraction of the shaft's amplitude (continuation).
    amplitude: f64,
}

impl Model {
    fn new(p: FinParams, acc: &FinAccuracy) -> Model {
        Model {
            arc: Arc::new(p.length, acc),
            mu: p.mu(),
            m: p.added_mass(),
            ei: p.ei(),
            drag: 0.5 * p.rho * p.drag * p.b,
            p,
            amplitude: 1.0,
        }
    }

    /// The shaft angle and its first two derivatives at time `t`.
    fn shaft(&self, t: f64) -> [f64; 3] {
        let w = self.p.omega();
        let a = self.amplitude * self.p.theta_0;
        let (s, c) = (w * t).sin_cos();
        [self.p.theta_b + a * s, a * w * c, -a * w * w * s]
    }

    /// The residual, torque and dissipation at one phase from the modal
    /// coordinates and their rates.
    #[cfg(test)]
    fn local(&self, t: f64, q: &[f64], qd: &[f64], qdd: &[f64], ws: &mut Scratch, out: &mut Local) {
        self.local_in(t, q, qd, qdd, None, ws, out)
    }

    /// [`Model::local`] on a body that moves ([`Frame`]; `None`: held): the fin's
    /// velocity through the water and its acceleration take the body's.
    #[allow(clippy::too_many_arguments)]
    fn local_in(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        frame: Option<&Frame>,
        ws: &mut Scratch,
        out: &mut Local,
    ) {
        let arc = &self.arc;
        self.kinematics(t, q, qd, qdd, ws);
        arc.integrate_from_root(&ws.a, &mut ws.rt);
        arc.integrate_from_root(&ws.b, &mut ws.rtt);
        if frame.is_some() {
            arc.integrate_from_root(&ws.tau, &mut ws.r);
        }
        self.loads(t, frame, ws, out);
        arc.integrate_adjoint(&ws.g, &mut ws.big_g);
        ws.tip_force = [0.0; 2];
        if let Some(fr) = frame.filter(|f| f.lighthill) {
            // the trailing edge's force: a point load at s = L, which adds −F·w_i to
            // the load integrated from the tip at every node (w_i = ∫ ℓ_i)
            let f = self.trailing_edge(t, q[0], fr, ws);
            for (g, w) in ws.big_g.iter_mut().zip(&arc.w) {
                g[0] -= w * f[0];
                g[1] -= w * f[1];
            }
            ws.tip_force = f;
        }
        self.project(t, q, qd, ws, out);
    }

    /// The first stage of [`Model::local_in`]: the tangent angle and its rates at
    /// the nodes, the normal and the tangent, and what is integrated from the root
    /// for the velocity (`a = n φ̇`) and the acceleration (`b = n φ̈ − τ φ̇²`).
    fn kinematics(&self, t: f64, q: &[f64], qd: &[f64], qdd: &[f64], ws: &mut Scratch) {
        let arc = &self.arc;
        let (n, nq) = (arc.n, arc.nq);
        let [th, thd, thdd] = self.shaft(t);
        for j in 0..nq {
            let psi = &arc.psi[j * n..(j + 1) * n];
            let (mut al, mut ald, mut aldd) = (0.0, 0.0, 0.0);
            for k in 0..n {
                al += psi[k] * q[k];
                ald += psi[k] * qd[k];
                aldd += psi[k] * qdd[k];
            }
            let (phi, phid, phidd) = (th + al, thd + ald, thdd + aldd);
            let (s, c) = phi.sin_cos();
            ws.n[j] = [c, s];
            ws.tau[j] = [s, -c];
            ws.phid[j] = phid;
            ws.phidd[j] = phidd;
            ws.a[j] = [c * phid, s * phid];
            ws.b[j] = [c * phidd - s * phid * phid, s * phidd + c * phid * phid];
        }
    }

    /// Lighthill's trailing-edge force `m·(u w n − ½ w² τ)` at the tip on a moving
    /// body (`q1` the first modal coordinate: `α(L) = L·q1`, the other modes vanish
    /// at the tip), after [`Model::loads`]: the tip's velocity through the water
    /// from `∫ n φ̇` and its position from `∫ τ` over the whole fin.
    fn trailing_edge(&self, t: f64, q1: f64, fr: &Frame, ws: &Scratch) -> [f64; 2] {
        let arc = &self.arc;
        let [th, thd, _] = self.shaft(t);
        let (sth, cth) = th.sin_cos();
        let ls = self.p.shaft;
        let (mut vx, mut vz) = (ls * thd * cth, ls * thd * sth);
        let (mut px, mut pz) = (ls * sth, -fr.offset - ls * cth);
        for j in 0..arc.nq {
            vx += arc.w[j] * ws.a[j][0];
            vz += arc.w[j] * ws.a[j][1];
            px += arc.w[j] * ws.tau[j][0];
            pz += arc.w[j] * ws.tau[j][1];
        }
        let w = fr.omega;
        let [u0, v0] = fr.velocity;
        let vel = [vx - w * pz + u0, vz + w * px + v0];
        let (s, c) = (th + self.p.length * q1).sin_cos();
        let (n, tau) = ([c, s], [s, -c]);
        let (ut, wn) = (vel[0] * tau[0] + vel[1] * tau[1], vel[0] * n[0] + vel[1] * n[1]);
        let m = self.m;
        [m * (ut * wn * n[0] - 0.5 * wn * wn * tau[0]), m * (ut * wn * n[1] - 0.5 * wn * wn * tau[1])]
    }

    /// The second stage, after `ws.rt = ∫a`, `ws.rtt = ∫b` (and on a moving body
    /// `ws.r = ∫τ`): the points' velocity and acceleration through the water, the
    /// load per length `g` and the power the drag takes out.
    fn loads(&self, t: f64, frame: Option<&Frame>, ws: &mut Scratch, out: &mut Local) {
        let arc = &self.arc;
        let nq = arc.nq;
        let [th, thd, thdd] = self.shaft(t);
        let (sth, cth) = th.sin_cos();
        let (n_th, tau_th) = ([cth, sth], [sth, -cth]);
        let ls = self.p.shaft;
        if let Some(fr) = frame {
            // the points' positions from O′: (0, −c) + ℓs·τ(θ) + ∫τ(φ)
            for r in ws.r.iter_mut() {
                *r = [r[0] + ls * tau_th[0], r[1] - fr.offset + ls * tau_th[1]];
            }
        }
        let mut dissipation = 0.0;
        for j in 0..nq {
            let mut rt = [ws.rt[j][0] + ls * thd * n_th[0], ws.rt[j][1] + ls * thd * n_th[1]];
            let mut rtt = [
                ws.rtt[j][0] + ls * (thdd * n_th[0] - thd * thd * tau_th[0]),
                ws.rtt[j][1] + ls * (thdd * n_th[1] - thd * thd * tau_th[1]),
            ];
            let (nj, tj) = (ws.n[j], ws.tau[j]);
            let mut spin = ws.phid[j];
            if let Some(fr) = frame {
                // body-frame components, J(x, z) = (−z, x): the velocity through the
                // water V = ṙ + ω1·J·p + U and the acceleration
                // A = r̈ + 2ω1·J·ṙ + ω̇1·J·p − ω1²·p + U̇ + ω1·J·U
                let p = ws.r[j];
                let (w, wd) = (fr.omega, fr.omega_dot);
                let [u, v] = fr.velocity;
                let [ud, vd] = fr.acceleration;
                let acc = [
                    rtt[0] - 2.0 * w * rt[1] - wd * p[1] - w * w * p[0] + ud - w * v,
                    rtt[1] + 2.0 * w * rt[0] + wd * p[0] - w * w * p[1] + vd + w * u,
                ];
                rt = [rt[0] - w * p[1] + u, rt[1] + w * p[0] + v];
                rtt = acc;
                // the normal turns at φ̇ + ω1 through the water
                spin += w;
            }
            let v = rt[0] * nj[0] + rt[1] * nj[1];
            let vd = rtt[0] * nj[0] + rtt[1] * nj[1] - spin * (rt[0] * tj[0] + rt[1] * tj[1]);
            // (V̇ for now: the drag's factors need V at every node)
            (ws.vel[j], ws.acc[j], ws.normal_velocity[j], ws.normal_load[j]) = (rt, rtt, v, vd);
        }
        // d|V|V = σ·d·V², the rule split where V changes sign along the fin
        arc.split.factors(&ws.normal_velocity, &mut ws.sign, &mut ws.split_work);
        let lighthill = frame.is_some_and(|f| f.lighthill);
        for j in 0..nq {
            let (v, nj, rtt) = (ws.normal_velocity[j], ws.n[j], ws.acc[j]);
            let drag = self.drag * ws.sign[j] * v * v;
            let normal = self.m * ws.normal_load[j] + drag;
            ws.normal_load[j] = normal;
            ws.g[j] = [self.mu * rtt[0] + normal * nj[0], self.mu * rtt[1] + normal * nj[1]];
            if lighthill {
                // −m·w·∂ₜn = m·w·(φ̇ + ω1)·τ is a load: g = μA − q takes it with a minus
                let spin = ws.phid[j] + frame.map_or(0.0, |f| f.omega);
                let tj = ws.tau[j];
                let k = self.m * v * spin;
                ws.g[j][0] -= k * tj[0];
                ws.g[j][1] -= k * tj[1];
            }
            dissipation += arc.w[j] * drag * v;
        }
        out.dissipation = dissipation;
    }

    /// The last stage, after `ws.big_g`, the load integrated from the tip: the
    /// residual per mode, the shaft torque, the material's dissipation and the tip.
    fn project(&self, t: f64, q: &[f64], qd: &[f64], ws: &Scratch, out: &mut Local) {
        let arc = &self.arc;
        let (n, nq) = (arc.n, arc.nq);
        let th = self.shaft(t)[0];
        let (sth, cth) = th.sin_cos();
        let (n_th, tau_th) = ([cth, sth], [sth, -cth]);
        let ls = self.p.shaft;
        out.residual.resize(n, 0.0);
        out.residual.iter_mut().for_each(|r| *r = 0.0);
        let mut torque = 0.0;
        for i in 0..nq {
            let proj = ws.n[i][0] * ws.big_g[i][0] + ws.n[i][1] * ws.big_g[i][1];
            torque += proj;
            let psi = &arc.psi[i * n..(i + 1) * n];
            for (r, p) in out.residual.iter_mut().zip(psi) {
                *r += p * proj;
            }
        }
        // (the trailing edge's force moves with the fin's root on the shaft's link)
        let (mut gx, mut gz) = (-ws.tip_force[0], -ws.tip_force[1]);
        for j in 0..nq {
            gx += arc.w[j] * ws.g[j][0];
            gz += arc.w[j] * ws.g[j][1];
        }
        torque += ls * (n_th[0] * gx + n_th[1] * gz);
        let mut dissipation = out.dissipation;
        for k in 0..n {
            out.residual[k] += self.ei * arc.stiff[k] * (q[k] + self.p.eta * qd[k]);
            dissipation += self.ei * self.p.eta * arc.stiff[k] * qd[k] * qd[k];
        }
        let (mut x, mut z) = (ls * tau_th[0], ls * tau_th[1]);
        for j in 0..nq {
            x += arc.w[j] * ws.tau[j][0];
            z += arc.w[j] * ws.tau[j][1];
        }
        out.torque = torque;
        out.dissipation = dissipation;
        out.tip = [x, z];
    }
}

impl Model {
    /// The residual's derivatives at one phase of a held body, `∂R_k/∂q_l`,
    /// `∂R_k/∂q̇_l` and `∂R_k/∂q̈_l` at `k·n + l` of `d[0]`, `d[1]`, `d[2]`, exactly
    /// (the derivative of the discrete residual of [`Model::local`]).
    ///
    /// A mode's coordinate `q_l` turns every point by `δφ = ψ_l` (its rate `q̇_l`:
    /// `δφ̇ = ψ_l`, its acceleration `q̈_l`: `δφ̈ = ψ_l`), with `δn = −τ δφ`,
    /// `δτ = n δφ`. The strip's `δa = δ(n φ̇)` and `δb = δ(n φ̈ − τ φ̇²)` are integrated
    /// from the root for `δṙ`, `δr̈` (all directions in one matrix product), then
    /// `δV = δṙ·n − (ṙ·τ) δφ`, `δV̇ = δr̈·n − (r̈·τ) δφ − (ṙ·τ) δφ̇ − φ̇ (δṙ·τ + V δφ)`,
    /// `δg = μ δr̈ + (m δV̇ + 2d|V| δV) n − N τ δφ`, and
    /// `δR_k = ∫ δg·B_k − ∫ ψ_k δφ τ·G` with `B_k = ∫₀ˢ ψ_k n` and `G` the load
    /// integrated from the tip.
    ///
    /// `ws` holds the evaluation of [`Model::local_in`] (held) at the state.
    /// `work` holds the products' matrices between calls (their structural zeros
    /// stay zero).
    fn derivatives(&self, ws: &Scratch, work: &mut [DMatrix<f64>; 3], d: [&mut [f64]; 3]) {
        let arc = &self.arc;
        let (n, nq) = (arc.n, arc.nq);
        let (mu, m, drag) = (self.mu, self.m, self.drag);
        // columns (x, z) per mode l: B_l = C(ψ_l n), which is δṙ of q̇_l and δr̈ of q̈_l;
        // E_l = C(−τ φ̇ ψ_l), δṙ of q_l and half δr̈ of q̇_l; F_l = C((−τ φ̈ − n φ̇²) ψ_l),
        // δr̈ of q_l
        let [src, left, right] = work;
        if src.shape() != (nq, 6 * n) {
            *src = DMatrix::zeros(nq, 6 * n);
            *left = DMatrix::zeros(4 * nq, n);
            *right = DMatrix::zeros(4 * nq, 3 * n);
        }
        {
            let src = src.as_mut_slice();
            for j in 0..nq {
                let (nj, tj) = (ws.n[j], ws.tau[j]);
                let (pd, pdd) = (ws.phid[j], ws.phidd[j]);
                let e = [-tj[0] * pd, -tj[1] * pd];
                let f = [-tj[0] * pdd - nj[0] * pd * pd, -tj[1] * pdd - nj[1] * pd * pd];
                for l in 0..n {
                    let p = arc.psi[j * n + l];
                    let cols = [nj[0], nj[1], e[0], e[1], f[0], f[1]];
                    for (i, v) in cols.into_iter().enumerate() {
                        src[(2 * n * (i / 2) + 2 * l + i % 2) * nq + j] = v * p;
                    }
                }
            }
        }
        let int = &arc.cm * &*src;
        let int = int.as_slice();
        // column c of the product, pair (x, z) of mode l, at node j
        let at =
            |c: usize, l: usize, j: usize| [int[(2 * n * c + 2 * l) * nq + j], int[(2 * n * c + 2 * l + 1) * nq + j]];
        // every block as one product `Lᵀ·R` over the nodes, L = [B_x; B_z; B·n; ψ]
        // (4nq × n) and R's columns the directions: q_l at 2l and q̇_l at 2l + 1 (their
        // w·δg against B; q_l also −τ·G·ψ_l against ψ), q̈_l at 2n + l (μ w B_l
        // against B, m w B_l·n against B·n)
        let rows = 4 * nq;
        let (left, right) = (left.as_mut_slice(), right.as_mut_slice());
        for j in 0..nq {
            let (nj, tj) = (ws.n[j], ws.tau[j]);
            let (rt, rtt) = (ws.vel[j], ws.acc[j]);
            let (v, load, w, pd) = (ws.normal_velocity[j], ws.normal_load[j], arc.w[j], ws.phid[j]);
            let rt_tau = rt[0] * tj[0] + rt[1] * tj[1];
            let rtt_tau = rtt[0] * tj[0] + rtt[1] * tj[1];
            let tg = tj[0] * ws.big_g[j][0] + tj[1] * ws.big_g[j][1];
            // (the zeros' motion does not enter: the split's integrand V² is zero there)
            let damping = 2.0 * drag * ws.sign[j] * v;
            let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
            // w·δg from δr̈, δV, δV̇ and δφ
            let load_of = |drtt: [f64; 2], dv: f64, dvd: f64, dphi: f64| {
                let dn = m * dvd + damping * dv;
                [
                    w * (mu * drtt[0] + dn * nj[0] - load * tj[0] * dphi),
                    w * (mu * drtt[1] + dn * nj[1] - load * tj[1] * dphi),
                ]
            };
            for l in 0..n {
                let p = arc.psi[j * n + l];
                let (b, e, f) = (at(0, l, j), at(1, l, j), at(2, l, j));
                let bn = dot(b, nj);
                let col = |c: usize| c * rows;
                (left[l * rows + j], left[l * rows + nq + j]) = (b[0], b[1]);
                (left[l * rows + 2 * nq + j], left[l * rows + 3 * nq + j]) = (bn, p);
                right[col(2 * n + l) + j] = mu * w * b[0];
                right[col(2 * n + l) + nq + j] = mu * w * b[1];
                right[col(2 * n + l) + 2 * nq + j] = m * w * bn;
                right[col(2 * l) + 3 * nq + j] = -tg * p;
                // q_l: δφ = ψ_l, δṙ = E_l, δr̈ = F_l
                let dv = dot(e, nj) - rt_tau * p;
                let dvd = dot(f, nj) - rtt_tau * p - pd * (dot(e, tj) + v * p);
                let g = load_of(f, dv, dvd, p);
                (right[col(2 * l) + j], right[col(2 * l) + nq + j]) = (g[0], g[1]);
                // q̇_l: δφ̇ = ψ_l, δṙ = B_l, δr̈ = 2 E_l
                let dvd = 2.0 * dot(e, nj) - rt_tau * p - pd * dot(b, tj);
                let g = load_of([2.0 * e[0], 2.0 * e[1]], bn, dvd, 0.0);
                (right[col(2 * l + 1) + j], right[col(2 * l + 1) + nq + j]) = (g[0], g[1]);
            }
        }
        let (left, right) = (&work[1], &work[2]);
        let all = left.transpose() * right;
        let [dq, dqd, dqdd] = d;
        for k in 0..n {
            for l in 0..n {
                dq[k * n + l] = all[(k, 2 * l)];
                dqd[k * n + l] = all[(k, 2 * l + 1)];
                dqdd[k * n + l] = all[(k, 2 * n + l)];
            }
        }
        for k in 0..n {
            dq[k * n + k] += self.ei * arc.stiff[k];
            dqd[k * n + k] += self.ei * self.p.eta * arc.stiff[k];
        }
    }
}

/// The fin's equations at one instant, for a time-domain model that integrates
/// them ([`crate::fin_swim`]): the virtual-work residual per mode of given modal
/// coordinates, rates and accelerations, on a held or a moving body.
#[derive(Debug, Clone)]
pub(crate) struct Dynamics {
    model: Model,
    ws: Scratch,
    out: Local,
}

impl Dynamics {
    /// The fin `p` in the discretisation `acc`.
    pub(crate) fn new(p: FinParams, acc: &FinAccuracy) -> Dynamics {
        let model = Model::new(p, acc);
        let ws = Scratch::new(model.arc.nq);
        Dynamics { model, ws, out: Local::default() }
    }

    /// The number of modes.
    pub(crate) fn modes(&self) -> usize {
        self.model.arc.n
    }

    /// The residual's derivatives in the accelerations at the state of the last
    /// [`Dynamics::residual`] (in which it is affine): `∂R_k/∂q̈_l` at `k·n + l`
    /// and `∂R_k/∂(u̇, v̇, ω̇1)` at `k·3 + j` (zero on a held body, `frame = None`).
    ///
    /// `q̈_l` moves every point by `∂r̈/∂q̈_l = ∫₀ˢ ψ_l n dσ` (the shaft's angle is
    /// prescribed), the body's accelerations by `(1, 0)`, `(0, 1)` and `J·p`; each
    /// loads the strip with `μ·δA + m·(δA·n)·n` (the normal drag and the rest of
    /// `∂ₜV` do not depend on them), projected as the residual is.
    pub(crate) fn acceleration_columns(&mut self, frame: Option<&Frame>) -> (Vec<f64>, Vec<f64>) {
        let model = &self.model;
        let arc = &model.arc;
        let (n, nq) = (arc.n, arc.nq);
        let ws = &mut self.ws;
        let (mu, m) = (model.mu, model.m);
        // B_k(s_j) = ∫₀^{s_j} ψ_k n: the displacement of mode k's acceleration, which
        // is also the residual's projection (R_k = ∫ g·B_k), so that the columns are
        // the quadratic forms ∫ μ B_k·δA + m (B_k·n)(δA·n)
        // (all modes in one matrix product: ψ_k n's components at columns 2k, 2k + 1)
        let src = DMatrix::from_fn(nq, 2 * n, |j, c| arc.psi[j * n + c / 2] * ws.n[j][c % 2]);
        let int = &arc.cm * src;
        let bk = &mut ws.bk;
        bk.resize(n * nq, [0.0; 2]);
        for k in 0..n {
            for j in 0..nq {
                bk[k * nq + j] = [int[(j, 2 * k)], int[(j, 2 * k + 1)]];
            }
        }
        let mut mqq = vec![0.0; n * n];
        let mut mqb = vec![0.0; n * 3];
        let mut bn = vec![0.0; n * nq];
        for k in 0..n {
            for j in 0..nq {
                let (b, nj) = (bk[k * nq + j], ws.n[j]);
                bn[k * nq + j] = b[0] * nj[0] + b[1] * nj[1];
            }
        }
        for k in 0..n {
            for l in k..n {
                let mut x = 0.0;
                for j in 0..nq {
                    let (a, b) = (bk[k * nq + j], bk[l * nq + j]);
                    x += arc.w[j] * (mu * (a[0] * b[0] + a[1] * b[1]) + m * bn[k * nq + j] * bn[l * nq + j]);
                }
                mqq[k * n + l] = x;
                mqq[l * n + k] = x;
            }
        }
        if frame.is_some() {
            for k in 0..n {
                let mut x = [0.0; 3];
                for j in 0..nq {
                    let (a, nj, p) = (bk[k * nq + j], ws.n[j], ws.r[j]);
                    let wn = m * bn[k * nq + j];
                    // δA = (1, 0), (0, 1), J·p = (−p_z, p_x)
                    let dirs = [[1.0, 0.0], [0.0, 1.0], [-p[1], p[0]]];
                    for (xi, d) in x.iter_mut().zip(dirs) {
                        *xi += arc.w[j] * (mu * (a[0] * d[0] + a[1] * d[1]) + wn * (d[0] * nj[0] + d[1] * nj[1]));
                    }
                }
                mqb[k * 3..k * 3 + 3].copy_from_slice(&x);
            }
        }
        (mqq, mqb)
    }

    /// The residual per mode at time `t` (the shaft's phase `ω0 t`), and the shaft
    /// torque (N·m).
    pub(crate) fn residual(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        frame: Option<&Frame>,
    ) -> (&[f64], f64) {
        self.model.local_in(t, q, qd, qdd, frame, &mut self.ws, &mut self.out);
        (&self.out.residual, self.out.torque)
    }
}

/// The trigonometric differentiation matrices on `m` equispaced points of
/// `[0, 2π)` (`m` even; Trefethen, *Spectral Methods in MATLAB*, ch. 3).
fn differentiation(m: usize) -> &'static (Vec<f64>, Vec<f64>) {
    static TABLES: SizeCache<(Vec<f64>, Vec<f64>)> = std::sync::Mutex::new(Vec::new());
    cached(&TABLES, m, || differentiation_matrices(m))
}

fn differentiation_matrices(m: usize) -> (Vec<f64>, Vec<f64>) {
    let h = 2.0 * std::f64::consts::PI / m as f64;
    let mut d1 = vec![0.0; m * m];
    let mut d2 = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..m {
            if i == j {
                d2[i * m + j] = -std::f64::consts::PI.powi(2) / (3.0 * h * h) - 1.0 / 6.0;
                continue;
            }
            let k = (i as i64 - j as i64).rem_euclid(m as i64) as f64;
            let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            let x = 0.5 * k * h;
            d1[i * m + j] = 0.5 * sign / x.tan();
            d2[i * m + j] = -0.5 * sign / (x.sin() * x.sin());
        }
    }
    (d1, d2)
}

/// The local derivatives of the residual at every phase: `d[0]` by `q`, `d[1]` by
/// `q̇`, `d[2]` by `q̈`, `N × N` row-major per phase.
#[derive(Debug, Clone)]
struct Blocks {
    n: usize,
    m: usize,
    d: [Vec<f64>; 3],
}

/// The linear solve of a Newton step: GMRES on the collocation matrix (applied
/// from its local blocks), preconditioned by its time average — block-diagonal in
/// the harmonics, `P̄ + ihω Q̄ − h²ω² S̄` per harmonic `h` — and, should GMRES not
/// converge, the dense LU factorisation.
struct Linear {
    blocks: Blocks,
    precond: Option<Preconditioner>,
    dense: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
}

impl Linear {
    fn new(col: &Collocation<'_>, blocks: Blocks) -> Linear {
        let precond = Preconditioner::new(&blocks, col.model.p.omega());
        Linear { blocks, precond, dense: None }
    }

    /// The step for `rhs`, the linear system solved to `tol` of `rhs` (an inexact
    /// Newton step far from the solution, a precise one near it).
    fn solve(&mut self, col: &Collocation<'_>, rhs: &[f64], tol: f64) -> Option<Vec<f64>> {
        if self.dense.is_none() {
            if let Some(pc) = &self.precond {
                if let Some(x) = gmres(|v| col.apply(&self.blocks, v), |v| pc.apply(&col.fourier, v), rhs, tol, 60, 600)
                {
                    return Some(x);
                }
            }
            self.dense = Some(col.assemble(&self.blocks).lu());
        }
        let rhs = DVector::from_column_slice(rhs);
        self.dense.as_ref()?.solve(&rhs).map(|x| x.iter().copied().collect())
    }
}

/// The real discrete Fourier transform on `M` phases (`M` even; `realfft`), for
/// an `N × M` matrix of modes stored a column per phase: the modes' spectra, their
/// time derivatives (the trigonometric interpolant's, as
/// [`differentiation_matrices`]), and back.
struct Fourier {
    m: usize,
    forward: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    backward: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
}

type Spectrum = Vec<nalgebra::Complex<f64>>;

impl Fourier {
    fn new(m: usize) -> Fourier {
        thread_local! {
            static PLANNER: std::cell::RefCell<realfft::RealFftPlanner<f64>> =
                std::cell::RefCell::new(realfft::RealFftPlanner::new());
        }
        PLANNER.with_borrow_mut(|p| Fourier { m, forward: p.plan_fft_forward(m), backward: p.plan_fft_inverse(m) })
    }

    /// The harmonics `h = 0 ..= M/2` of each of the `n` modes of `x`,
    /// `Σ_j x_j e^{−2πihj/M}`, mode by mode (`M/2 + 1` each).
    fn spectra(&self, n: usize, x: &[f64]) -> Spectrum {
        let (m, harmonics) = (self.m, self.m / 2 + 1);
        let mut out = vec![nalgebra::Complex::new(0.0, 0.0); n * harmonics];
        let mut row = vec![0.0; m];
        let mut scratch = self.forward.make_scratch_vec();
        for (k, spectrum) in out.chunks_exact_mut(harmonics).enumerate() {
            for (i, v) in row.iter_mut().enumerate() {
                *v = x[i * n + k];
            }
            self.forward.process_with_scratch(&mut row, spectrum, &mut scratch).expect("the transform's sizes");
        }
        out
    }

    /// The samples (a column per phase) of the `n` modes with the harmonics
    /// `spectrum` ([`Fourier::spectra`]'s inverse; the imaginary parts at
    /// `h = 0` and `M/2` do not enter).
    fn samples(&self, n: usize, spectrum: &mut [nalgebra::Complex<f64>]) -> Vec<f64> {
        let (m, harmonics) = (self.m, self.m / 2 + 1);
        let mut out = vec![0.0; n * m];
        let mut row = vec![0.0; m];
        let mut scratch = self.backward.make_scratch_vec();
        let scale = 1.0 / m as f64;
        for (k, sp) in spectrum.chunks_exact_mut(harmonics).enumerate() {
            sp[0].im = 0.0;
            sp[harmonics - 1].im = 0.0;
            self.backward.process_with_scratch(sp, &mut row, &mut scratch).expect("the transform's sizes");
            for (i, v) in row.iter().enumerate() {
                out[i * n + k] = v * scale;
            }
        }
        out
    }

    /// The first and second time derivatives of the `n` modes of `x` at the
    /// angular frequency `omega`: `ihω` and `−h²ω²` on the harmonics, the first
    /// without the `M/2` harmonic (as the differentiation matrices).
    fn rates(&self, n: usize, x: &[f64], omega: f64) -> (Vec<f64>, Vec<f64>) {
        let harmonics = self.m / 2 + 1;
        let mut first = self.spectra(n, x);
        let mut second = first.clone();
        for (k, (a, b)) in first.iter_mut().zip(second.iter_mut()).enumerate() {
            let h = k % harmonics;
            let hw = h as f64 * omega;
            *a = if h + 1 == harmonics {
                nalgebra::Complex::new(0.0, 0.0)
            } else {
                nalgebra::Complex::new(-hw * a.im, hw * a.re)
            };
            *b *= -hw * hw;
        }
        (self.samples(n, &mut first), self.samples(n, &mut second))
    }
}

/// The time-averaged collocation operator, inverted harmonic by harmonic.
struct Preconditioner {
    n: usize,
    m: usize,
    /// `B_h⁻¹` for `h = 0 ..= M/2`.
    inverse: Vec<DMatrix<nalgebra::Complex<f64>>>,
}

impl Preconditioner {
    fn new(b: &Blocks, omega: f64) -> Option<Preconditioner> {
        use nalgebra::Complex;
        let (n, m) = (b.n, b.m);
        let mean = |w: usize| {
            DMatrix::from_fn(n, n, |k, l| (0..m).map(|i| b.d[w][i * n * n + k * n + l]).sum::<f64>() / m as f64)
        };
        let (p, q, s) = (mean(0), mean(1), mean(2));
        let mut inverse = Vec::with_capacity(m / 2 + 1);
        for h in 0..=m / 2 {
            let hw = h as f64 * omega;
            let rate = if 2 * h == m { 0.0 } else { hw };
            let bh = DMatrix::from_fn(n, n, |k, l| Complex::new(p[(k, l)] - hw * hw * s[(k, l)], rate * q[(k, l)]));
            inverse.push(bh.try_inverse()?);
        }
        Some(Preconditioner { n, m, inverse })
    }

    /// `B⁻¹ r`: the discrete Fourier transform of each mode's samples, the
    /// harmonics' blocks, the inverse transform.
    fn apply(&self, fourier: &Fourier, r: &[f64]) -> Vec<f64> {
        let (n, harmonics) = (self.n, self.m / 2 + 1);
        let mut spectrum = fourier.spectra(n, r);
        let mut rh = DVector::<nalgebra::Complex<f64>>::zeros(n);
        for (h, inverse) in self.inverse.iter().enumerate() {
            for k in 0..n {
                rh[k] = spectrum[k * harmonics + h];
            }
            let xh = inverse * &rh;
            for k in 0..n {
                spectrum[k * harmonics + h] = xh[k];
            }
        }
        fourier.samples(n, &mut spectrum)
    }
}

/// Restarted GMRES for `A x = b` with right preconditioning `A M⁻¹ u = b`,
/// `x = M⁻¹ u`, to `‖b − A x‖ ≤ tol·‖b‖`; `None` if it does not get there in
/// `max_iter` iterations.
fn gmres(
    a: impl Fn(&[f64]) -> Vec<f64>,
    precond: impl Fn(&[f64]) -> Vec<f64>,
    b: &[f64],
    tol: f64,
    restart: usize,
    max_iter: usize,
) -> Option<Vec<f64>> {
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
    let bnorm = norm(b);
    let len = b.len();
    let mut x = vec![0.0; len];
    if bnorm == 0.0 {
        return Some(x);
    }
    let mut done = 0;
    while done < max_iter {
        let ax = a(&x);
        let r: Vec<f64> = b.iter().zip(&ax).map(|(bi, ai)| bi - ai).collect();
        let beta = norm(&r);
        if !beta.is_finite() {
            return None;
        }
        if beta <= tol * bnorm {
            return Some(x);
        }
        let mut basis: Vec<Vec<f64>> = vec![r.iter().map(|v| v / beta).collect()];
        let mut hess: Vec<Vec<f64>> = Vec::new();
        let (mut cs, mut sn) = (Vec::<f64>::new(), Vec::<f64>::new());
        let mut g = vec![beta];
        let mut k = 0;
        while k < restart && done < max_iter {
            let z = precond(&basis[k]);
            let mut w = a(&z);
            let mut col = vec![0.0; k + 2];
            for (i, v) in basis.iter().enumerate() {
                col[i] = dot(&w, v);
                for (wj, vj) in w.iter_mut().zip(v) {
                    *wj -= col[i] * vj;
                }
            }
            col[k + 1] = norm(&w);
            for i in 0..k {
                let t = cs[i] * col[i] + sn[i] * col[i + 1];
                col[i + 1] = -sn[i] * col[i] + cs[i] * col[i + 1];
                col[i] = t;
            }
            let rho = col[k].hypot(col[k + 1]);
            if rho == 0.0 || !rho.is_finite() {
                return None;
            }
            let (c, s) = (col[k] / rho, col[k + 1] / rho);
            cs.push(c);
            sn.push(s);
            col[k] = rho;
            col[k + 1] = 0.0;
            g.push(-s * g[k]);
            g[k] *= c;
            hess.push(col);
            // (a zero w is a happy breakdown: the residual is zero and the loop ends)
            let wnorm = norm(&w);
            basis.push(w.iter().map(|v| if wnorm > 0.0 { v / wnorm } else { 0.0 }).collect());
            k += 1;
            done += 1;
            if g[k].abs() <= tol * bnorm {
                break;
            }
        }
        // the least-squares solution of the Hessenberg system, then x += M⁻¹ V y
        let mut y = vec![0.0; k];
        for i in (0..k).rev() {
            let mut t = g[i];
            for (j, yj) in y.iter().enumerate().skip(i + 1) {
                t -= hess[j][i] * yj;
            }
            y[i] = t / hess[i][i];
        }
        let mut u = vec![0.0; len];
        for (yi, v) in y.iter().zip(&basis) {
            for (uj, vj) in u.iter_mut().zip(v) {
                *uj += yi * vj;
            }
        }
        for (xj, zj) in x.iter_mut().zip(precond(&u)) {
            *xj += zj;
        }
    }
    let ax = a(&x);
    let r = norm(&b.iter().zip(&ax).map(|(bi, ai)| bi - ai).collect::<Vec<f64>>());
    // (the last Newton steps ask for 1e-12, which rounding may not allow where the
    // harmonics reach far, M of several hundred: measured 2.5e-12 after 600
    // iterations at M = 288; 1e-10 still makes a Newton step exact to its
    // tolerance, and the dense LU took 100 times longer)
    (r <= tol.max(GMRES_FLOOR) * bnorm).then_some(x)
}

/// The relative residual a GMRES solve that used all its iterations is still
/// taken at ([`gmres`]).
const GMRES_FLOOR: f64 = 1e-10;

/// The fin's periodic response over one beat.
#[derive(Debug, Clone)]
pub struct FinResponse {
    /// The fin and its motion.
    pub params: FinParams,
    /// The discretisation.
    pub accuracy: FinAccuracy,
    /// The collocation phases' times (s), `M` of them over one beat from θ's zero phase.
    pub time: Vec<f64>,
    /// The modal coordinates `q_k(t_i)` at `i·N + k` (1/m).
    pub modes: Vec<f64>,
    /// The shaft torque at each phase (N·m), positive in the sense of θ.
    pub torque: Vec<f64>,
    /// The tip's position at each phase (body frame, m; `x` lateral).
    pub tip: Vec<[f64; 2]>,
    /// The mean power the shaft puts in (W).
    pub power: f64,
    /// The mean power drag and damping take out (W).
    pub dissipation: f64,
    /// Newton iterations in all (every continuation step included).
    pub iterations: usize,
}

/// A periodic signal's bias, fundamental (`bias + amplitude·sin(ω0t + phase)`) and extremes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Harmonic {
    /// The mean.
    pub bias: f64,
    /// The fundamental's amplitude.
    pub amplitude: f64,
    /// The fundamental's phase relative to `sin ω0t` (rad, in (−π, π]).
    pub phase: f64,
    /// The largest value over the beat.
    pub max: f64,
    /// The smallest value over the beat.
    pub min: f64,
}

/// The bias, fundamental and extremes of a periodic signal from `m` (even)
/// equispaced samples over one period from phase 0, as `fishturn fin` reports
/// them.
pub fn harmonic_of(samples: &[f64]) -> Harmonic {
    Trig::new(samples).harmonic()
}

/// The trigonometric interpolant of `m` equispaced samples over one period.
#[derive(Debug, Clone)]
struct Trig {
    /// `(a_k, b_k)`: `f = a_0 + Σ a_k cos kx + b_k sin kx` (the Nyquist term halved).
    coef: Vec<(f64, f64)>,
}

impl Trig {
    fn new(samples: &[f64]) -> Trig {
        let m = samples.len();
        let h = 2.0 * std::f64::consts::PI / m as f64;
        // cos and sin of k·i·h are those of ((k·i) mod m)·h: one table
        let table: Vec<(f64, f64)> = (0..m).map(|j| (j as f64 * h).sin_cos()).collect();
        let coef = (0..=m / 2)
            .map(|k| {
                let (mut a, mut b) = (0.0, 0.0);
                for (i, &f) in samples.iter().enumerate() {
                    let (s, c) = table[(k * i) % m];
                    a += f * c;
                    b += f * s;
                }
                let scale = if k == 0 || 2 * k == m { 1.0 / m as f64 } else { 2.0 / m as f64 };
                (a * scale, b * scale)
            })
            .collect();
        Trig { coef }
    }

    /// `f(x)`, the harmonics' cosines and sines by the angle-addition recurrence
    /// from one `sin_cos` (its rounding grows as `k·ε`: 1e-14 at the harmonics used).
    fn eval(&self, x: f64) -> f64 {
        let (s1, c1) = x.sin_cos();
        let (mut s, mut c) = (0.0, 1.0);
        let mut sum = 0.0;
        for &(a, b) in &self.coef {
            sum += a * c + b * s;
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
        sum
    }

    /// The extreme of `sign·f` over the period, by a fine scan (each point once)
    /// and golden sections.
    fn extreme(&self, sign: f64) -> f64 {
        let fine = 16 * self.coef.len().max(4);
        let h = 2.0 * std::f64::consts::PI / fine as f64;
        let best =
            (0..fine).map(|i| (i, sign * self.eval(i as f64 * h))).max_by(|a, b| a.1.total_cmp(&b.1)).map(|(i, _)| i);
        let x0 = best.unwrap_or(0) as f64 * h;
        let (mut a, mut b) = (x0 - h, x0 + h);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..60 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if sign * self.eval(c) > sign * self.eval(d) {
                b = d;
            } else {
                a = c;
            }
        }
        let (mid, grid) = (self.eval(0.5 * (a + b)), self.eval(x0));
        if sign * mid >= sign * grid {
            mid
        } else {
            grid
        }
    }

    fn harmonic(&self) -> Harmonic {
        let (a1, b1) = self.coef.get(1).copied().unwrap_or((0.0, 0.0));
        // a1·cos + b1·sin = A·sin(x + ψ): A cos ψ = b1, A sin ψ = a1
        let hi = self.extreme(1.0);
        let lo = self.extreme(-1.0);
        Harmonic { bias: self.coef[0].0, amplitude: a1.hypot(b1), phase: a1.atan2(b1), max: hi, min: lo }
    }
}

/// What `fishturn fin --json` reports of a response (and Python's `fishturn.fin`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FinSummary {
    /// The fin and its motion.
    pub params: FinParams,
    /// Bending stiffness EI (N·m²).
    #[serde(rename = "EI")]
    pub ei: f64,
    /// Fin mass per length (kg/m).
    pub mu: f64,
    /// Virtual mass per length (kg/m).
    pub m: f64,
    /// The mean curvature `κ̄ = α(L)/L`: bias, fundamental amplitude and phase to θ, max |κ̄| (1/m, rad).
    pub curvature: CurvatureSummary,
    /// The first natural frequency in still water (Hz).
    pub resonance_hz: f64,
    /// The first natural frequencies in still water (Hz).
    pub natural_hz: Vec<f64>,
    /// The tip's lateral position over the beat (m).
    pub tip: TipSummary,
    /// The shaft torque's fundamental amplitude (N·m).
    pub shaft_torque: f64,
    /// The largest |shaft torque| over the beat (N·m).
    pub shaft_torque_max: f64,
    /// Mean power in at the shaft (W).
    pub power: f64,
    /// Mean power out to drag and damping (W).
    pub dissipation: f64,
    /// The discretisation.
    pub accuracy: FinAccuracy,
    /// Newton iterations.
    pub iterations: usize,
}

/// The mean curvature's figures in a [`FinSummary`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CurvatureSummary {
    /// Mean over the beat (1/m).
    pub bias: f64,
    /// Fundamental amplitude (1/m).
    pub amplitude: f64,
    /// Fundamental phase relative to θ (rad).
    pub phase: f64,
    /// Largest |κ̄| (1/m).
    pub max: f64,
}

/// The tip's figures in a [`FinSummary`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TipSummary {
    /// Smallest lateral position (m).
    pub x_min: f64,
    /// Largest lateral position (m).
    pub x_max: f64,
    /// Half the range (m).
    pub excursion: f64,
}

/// The modal coordinates as trigonometric interpolants over the beat: their
/// values and first two derivatives in the phase `s = ω0 t` at any phase.
#[derive(Debug, Clone)]
pub struct ModalInterpolant {
    modes: Vec<Trig>,
}

impl ModalInterpolant {
    /// The number of modes.
    pub fn modes(&self) -> usize {
        self.modes.len()
    }

    /// `q_k`, `∂q_k/∂s`, `∂²q_k/∂s²` at phase `s` (the Nyquist term kept in the
    /// values and the second derivative, dropped from the first, as the
    /// collocation's differentiation matrices do).
    pub fn at(&self, s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let harmonics = self.modes.first().map_or(0, |t| t.coef.len());
        let trig: Vec<(f64, f64)> = (0..harmonics).map(|h| (h as f64 * s).sin_cos()).collect();
        let nyquist = harmonics.saturating_sub(1);
        let mut out = (vec![0.0; self.modes.len()], vec![0.0; self.modes.len()], vec![0.0; self.modes.len()]);
        for (k, t) in self.modes.iter().enumerate() {
            let (mut q, mut qs, mut qss) = (0.0, 0.0, 0.0);
            for (h, (&(a, b), &(sn, cs))) in t.coef.iter().zip(&trig).enumerate() {
                let hf = h as f64;
                q += a * cs + b * sn;
                if h != nyquist || h == 0 {
                    qs += hf * (b * cs - a * sn);
                }
                qss -= hf * hf * (a * cs + b * sn);
            }
            out.0[k] = q;
            out.1[k] = qs;
            out.2[k] = qss;
        }
        out
    }
}

/// `ψ_k(σ)`, `k = 1..=n`, for a fin of length `length` (`α(σ) = Σ q_k ψ_k(σ)`).
pub fn mode_shapes(n: usize, sigma: f64, length: f64) -> Vec<f64> {
    psi_at(n, 2.0 * sigma / length - 1.0, length)
}

impl FinResponse {
    /// The figures `fishturn fin` reports, with the natural frequencies (Hz) of
    /// [`natural_frequencies`].
    pub fn summary(&self, natural: &[f64]) -> FinSummary {
        let c = self.curvature();
        let tip = self.tip_lateral();
        let torque = self.shaft_torque();
        FinSummary {
            params: self.params,
            ei: self.params.ei(),
            mu: self.params.mu(),
            m: self.params.added_mass(),
            curvature: CurvatureSummary {
                bias: c.bias,
                amplitude: c.amplitude,
                phase: c.phase,
                max: c.max.abs().max(c.min.abs()),
            },
            resonance_hz: natural.first().copied().unwrap_or(f64::NAN),
            natural_hz: natural.to_vec(),
            tip: TipSummary { x_min: tip.min, x_max: tip.max, excursion: 0.5 * (tip.max - tip.min) },
            shaft_torque: torque.amplitude,
            shaft_torque_max: self.shaft_torque_max(),
            power: self.power,
            dissipation: self.dissipation,
            accuracy: self.accuracy,
            iterations: self.iterations,
        }
    }

    /// The modal coordinates' interpolants over the beat.
    pub fn interpolant(&self) -> ModalInterpolant {
        let n = self.n_modes();
        ModalInterpolant {
            modes: (0..n)
                .map(|k| Trig::new(&self.modes.iter().skip(k).step_by(n).copied().collect::<Vec<_>>()))
                .collect(),
        }
    }

    /// The number of modes `N`.
    pub fn n_modes(&self) -> usize {
        self.accuracy.modes
    }

    /// The mean curvature `κ̄(t) = α(L,t)/L` at each phase (1/m): the first modal coordinate.
    pub fn mean_curvature(&self) -> Vec<f64> {
        self.modes.iter().step_by(self.n_modes()).copied().collect()
    }

    /// The mean curvature's bias, fundamental and extremes (1/m, rad).
    pub fn curvature(&self) -> Harmonic {
        Trig::new(&self.mean_curvature()).harmonic()
    }

    /// The largest |κ̄| over the beat (1/m).
    pub fn max_curvature(&self) -> f64 {
        let h = self.curvature();
        h.max.abs().max(h.min.abs())
    }

    /// The shaft torque's mean, fundamental and extremes (N·m).
    pub fn shaft_torque(&self) -> Harmonic {
        Trig::new(&self.torque).harmonic()
    }

    /// The largest |shaft torque| over the beat (N·m).
    pub fn shaft_torque_max(&self) -> f64 {
        let t = self.shaft_torque();
        t.max.abs().max(t.min.abs())
    }

    /// The tip's lateral position `x` over the beat (m).
    pub fn tip_lateral(&self) -> Harmonic {
        Trig::new(&self.tip.iter().map(|t| t[0]).collect::<Vec<_>>()).harmonic()
    }

    /// The bending angle `α(s, t_i)` at phase `i` (rad).
    pub fn alpha(&self, i: usize, s: f64) -> f64 {
        let n = self.n_modes();
        let psi = psi_at(n, 2.0 * s / self.params.length - 1.0, self.params.length);
        psi.iter().zip(&self.modes[i * n..(i + 1) * n]).map(|(p, q)| p * q).sum()
    }

    /// The fin's shape at phase `i` at `points` equispaced arclengths from root to
    /// tip: `(s, x, z, α)`, positions in the body frame relative to the joint.
    pub fn shape(&self, i: usize, points: usize) -> Vec<[f64; 4]> {
        let p = &self.params;
        let th = p.theta_b + p.theta_0 * (p.omega() * self.time[i]).sin();
        let rule = gauss_legendre(self.accuracy.arc_nodes);
        (0..points)
            .map(|j| {
                let s = p.length * j as f64 / (points - 1).max(1) as f64;
                let (mut x, mut z) = (p.shaft * th.sin(), -p.shaft * th.cos());
                for (xi, w) in rule.node.iter().zip(&rule.weight) {
                    let phi = th + self.alpha(i, xi * s);
                    x += w * s * phi.sin();
                    z -= w * s * phi.cos();
                }
                [s, x, z, self.alpha(i, s)]
            })
            .collect()
    }
}

/// The first `count` natural frequencies (Hz) of the fin linearised about
/// `α = 0` in still water: lateral mass μ + m per length, no rotary inertia, the
/// shaft held (a clamped–free Euler–Bernoulli beam in the Galerkin basis).
pub fn natural_frequencies(p: &FinParams, acc: &FinAccuracy, count: usize) -> Result<Vec<f64>, FinError> {
    p.check()?;
    acc.check()?;
    let arc = Arc::new(p.length, acc);
    let (n, nq) = (arc.n, arc.nq);
    // Ψ_k(s_j) = ∫₀^{s_j} ψ_k: the lateral deflection of mode k
    let mut big_psi = vec![0.0; nq * n];
    for j in 0..nq {
        for i in 0..nq {
            let c = arc.c[j * nq + i];
            for k in 0..n {
                big_psi[j * n + k] += c * arc.psi[i * n + k];
            }
        }
    }
    let lateral = p.mu() + p.added_mass();
    let mass = DMatrix::from_fn(n, n, |k, l| {
        lateral * (0..nq).map(|j| arc.w[j] * big_psi[j * n + k] * big_psi[j * n + l]).sum::<f64>()
    });
    let chol = mass
        .cholesky()
        .ok_or_else(|| FinError::NotConverged("the modal mass matrix is not positive definite".into()))?;
    let l_inv = chol.l().try_inverse().ok_or_else(|| FinError::NotConverged("singular modal mass".into()))?;
    let stiff = DMatrix::from_fn(n, n, |k, l| if k == l { p.ei() * arc.stiff[k] } else { 0.0 });
    let b = &l_inv * stiff * l_inv.transpose();
    let b = (&b + b.transpose()) * 0.5;
    let mut w2: Vec<f64> = b.symmetric_eigen().eigenvalues.iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    Ok(w2.iter().take(count).map(|&x| x.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)).collect())
}

/// Options of [`periodic_response_from`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Newton stops when its step, or the error a step leaves as estimated from the
    /// contraction of the last two, is below this relative to the modal
    /// coordinates' size.
    pub step: f64,
    /// Newton iterations allowed per continuation step.
    pub iterations: usize,
    /// Whether more modes are taken where the last one is not small ([`MODE_TAIL`]).
    pub adapt: bool,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance { step: 1e-11, iterations: 40, adapt: true }
    }
}

/// The share of the largest modal coordinate above which the last one asks for
/// [`MODE_STEP`] more modes (and four Gauss nodes per mode along the fin): at the
/// film's default (the last 7.5e-4 of the largest) the figures are within 1e-7 of
/// the limit; a strip folded to 2.5 rad has 0.065 with eight modes and 4.5e-4 error.
pub const MODE_TAIL: f64 = 2e-3;

/// Modes added at a time.
pub const MODE_STEP: usize = 4;

/// The most modes the adaptation goes to.
pub const MAX_ADAPTED_MODES: usize = 20;

/// A tip angle relative to the shaft beyond which a deflection counts as large
/// (rad): a state found from rest with a larger one is taken only from the branch
/// continued in the amplitude from rest, and an undamped fin's is not reported
/// (the undamped response near a resonance).
pub const MAX_TIP_ANGLE: f64 = 1.5;

/// The fin's periodic response at the default discretisation from rest.
pub fn periodic_response(p: &FinParams) -> Result<FinResponse, FinError> {
    periodic_response_from(p, &FinAccuracy::default(), None, Tolerance::default())
}

/// The collocation problem at one amplitude.
struct Collocation<'a> {
    model: Model,
    m: usize,
    d1: &'a [f64],
    d2: &'a [f64],
    /// The transform on the `M` phases (the modes' rates, the preconditioner).
    fourier: Fourier,
    /// Scratch space per phase.
    scratch: std::cell::RefCell<Vec<Scratch>>,
}

impl<'a> Collocation<'a> {
    fn new(model: Model, m: usize, d1: &'a [f64], d2: &'a [f64]) -> Collocation<'a> {
        let scratch = std::cell::RefCell::new(vec![Scratch::new(model.arc.nq); m]);
        Collocation { model, m, d1, d2, fourier: Fourier::new(m), scratch }
    }

    fn times(&self) -> Vec<f64> {
        let period = 1.0 / self.model.p.f;
        (0..self.m).map(|i| period * i as f64 / self.m as f64).collect()
    }

    fn rates(&self, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        self.fourier.rates(self.model.arc.n, x, self.model.p.omega())
    }

    /// [`Model::local`] at every phase, into `self.scratch` and `locals`, the
    /// integrals along the fin of all phases taken as one matrix product each.
    fn evaluate(&self, x: &[f64], xd: &[f64], xdd: &[f64], locals: &mut [Local]) {
        let model = &self.model;
        let (n, nq, m) = (model.arc.n, model.arc.nq, self.m);
        let times = self.times();
        let mut wss = self.scratch.borrow_mut();
        let mut src = DMatrix::<f64>::zeros(nq, 4 * m);
        for (i, ws) in wss.iter_mut().enumerate() {
            let sl = i * n..(i + 1) * n;
            model.kinematics(times[i], &x[sl.clone()], &xd[sl.clone()], &xdd[sl], ws);
            for j in 0..nq {
                (src[(j, 4 * i)], src[(j, 4 * i + 1)]) = (ws.a[j][0], ws.a[j][1]);
                (src[(j, 4 * i + 2)], src[(j, 4 * i + 3)]) = (ws.b[j][0], ws.b[j][1]);
            }
        }
        let int = &model.arc.cm * &src;
        let mut loads = DMatrix::<f64>::zeros(nq, 2 * m);
        for (i, (ws, local)) in wss.iter_mut().zip(locals.iter_mut()).enumerate() {
            for j in 0..nq {
                ws.rt[j] = [int[(j, 4 * i)], int[(j, 4 * i + 1)]];
                ws.rtt[j] = [int[(j, 4 * i + 2)], int[(j, 4 * i + 3)]];
            }
            model.loads(times[i], None, ws, local);
            for j in 0..nq {
                let w = model.arc.w[j];
                (loads[(j, 2 * i)], loads[(j, 2 * i + 1)]) = (w * ws.g[j][0], w * ws.g[j][1]);
            }
        }
        let big_g = &model.arc.cmt * &loads;
        for (i, (ws, local)) in wss.iter_mut().zip(locals.iter_mut()).enumerate() {
            for j in 0..nq {
                ws.big_g[j] = [big_g[(j, 2 * i)], big_g[(j, 2 * i + 1)]];
            }
            let sl = i * n..(i + 1) * n;
            model.project(times[i], &x[sl.clone()], &xd[sl], ws, local);
        }
    }

    fn residual(&self, x: &[f64], locals: &mut [Local]) -> Vec<f64> {
        let n = self.model.arc.n;
        let (xd, xdd) = self.rates(x);
        self.evaluate(x, &xd, &xdd, locals);
        let mut r = vec![0.0; x.len()];
        for (i, local) in locals.iter().enumerate() {
            r[i * n..(i + 1) * n].copy_from_slice(&local.residual);
        }
        r
    }

    /// The local derivatives at every phase, `∂R/∂q`, `∂R/∂q̇`, `∂R/∂q̈`
    /// ([`Model::derivatives`]).
    #[cfg(test)]
    fn blocks(&self, x: &[f64]) -> Blocks {
        let (xd, xdd) = self.rates(x);
        let mut locals = vec![Local::default(); self.m];
        self.evaluate(x, &xd, &xdd, &mut locals);
        self.blocks_of_last_evaluation()
    }

    /// [`Collocation::blocks`] at the state the last [`Collocation::evaluate`]
    /// (or [`Collocation::residual`]) was at, from its kinematics and loads.
    fn blocks_of_last_evaluation(&self) -> Blocks {
        let (n, m) = (self.model.arc.n, self.m);
        let mut out = Blocks { n, m, d: [vec![0.0; m * n * n], vec![0.0; m * n * n], vec![0.0; m * n * n]] };
        let [d0, d1, d2] = &mut out.d;
        let mut work = [DMatrix::zeros(0, 0), DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)];
        for (i, ws) in self.scratch.borrow().iter().enumerate() {
            let nn = i * n * n..(i + 1) * n * n;
            self.model.derivatives(ws, &mut work, [&mut d0[nn.clone()], &mut d1[nn.clone()], &mut d2[nn]]);
        }
        out
    }

    /// [`Collocation::blocks`] by forward differences of the residual (the check of
    /// the exact derivatives).
    #[cfg(test)]
    fn blocks_by_differences(&self, x: &[f64]) -> Blocks {
        let (n, m) = (self.model.arc.n, self.m);
        let w = self.model.p.omega();
        let (xd, xdd) = self.rates(x);
        let times = self.times();
        let mut ws = Scratch::new(self.model.arc.nq);
        let (mut base, mut moved) = (Local::default(), Local::default());
        let length = self.model.p.length;
        let mut out = Blocks { n, m, d: [vec![0.0; m * n * n], vec![0.0; m * n * n], vec![0.0; m * n * n]] };
        for (i, &t) in times.iter().enumerate() {
            let sl = i * n..(i + 1) * n;
            let mut state = [x[sl.clone()].to_vec(), xd[sl.clone()].to_vec(), xdd[sl].to_vec()];
            for which in 0..3 {
                for l in 0..n {
                    let scale = [1.0, w, w * w][which] * 1e-3 / length;
                    let keep = state[which][l];
                    let h = 1e-4 * keep.abs().max(scale);
                    state[which][l] = keep + h;
                    self.model.local(t, &state[0], &state[1], &state[2], &mut ws, &mut moved);
                    state[which][l] = keep - h;
                    self.model.local(t, &state[0], &state[1], &state[2], &mut ws, &mut base);
                    state[which][l] = keep;
                    let block = &mut out.d[which][i * n * n..(i + 1) * n * n];
                    for k in 0..n {
                        block[k * n + l] = (moved.residual[k] - base.residual[k]) / (2.0 * h);
                    }
                }
            }
        }
        out
    }

    /// The Newton matrix assembled densely from the local derivatives.
    fn assemble(&self, b: &Blocks) -> DMatrix<f64> {
        let (n, m) = (self.model.arc.n, self.m);
        let w = self.model.p.omega();
        let mut jac = DMatrix::zeros(n * m, n * m);
        for i in 0..m {
            let nn = i * n * n;
            for j in 0..m {
                let (a, c) = (w * self.d1[i * m + j], w * w * self.d2[i * m + j]);
                for k in 0..n {
                    for l in 0..n {
                        let mut v = a * b.d[1][nn + k * n + l] + c * b.d[2][nn + k * n + l];
                        if i == j {
                            v += b.d[0][nn + k * n + l];
                        }
                        jac[(i * n + k, j * n + l)] = v;
                    }
                }
            }
        }
        jac
    }

    /// The Newton matrix times `v`, from the local derivatives.
    fn apply(&self, b: &Blocks, v: &[f64]) -> Vec<f64> {
        let n = b.n;
        let (vd, vdd) = self.rates(v);
        let mut out = vec![0.0; v.len()];
        let phases = out.chunks_exact_mut(n).zip(v.chunks_exact(n).zip(vd.chunks_exact(n).zip(vdd.chunks_exact(n))));
        let blocks = b.d[0].chunks_exact(n * n).zip(b.d[1].chunks_exact(n * n).zip(b.d[2].chunks_exact(n * n)));
        for ((o, (x, (xd, xdd))), (p, (q, s))) in phases.zip(blocks) {
            let rows = p.chunks_exact(n).zip(q.chunks_exact(n).zip(s.chunks_exact(n)));
            for (ok, (pk, (qk, sk))) in o.iter_mut().zip(rows) {
                let mut acc = 0.0;
                for l in 0..n {
                    acc += pk[l] * x[l] + qk[l] * xd[l] + sk[l] * xdd[l];
                }
                *ok = acc;
            }
        }
        out
    }

    /// Newton's method from `x`; `Ok(iterations)` when the step fell below the tolerance.
    /// `warm`: the local derivatives of a nearby state (a neighbouring point of a
    /// continuation) to start from as a chord matrix (with its own preconditioner);
    /// on success, those of the last matrix used. On success `locals` hold the
    /// phases' evaluation at the returned state.
    fn newton(
        &self,
        x: &mut [f64],
        tol: Tolerance,
        warm: &mut Option<Blocks>,
        locals: &mut [Local],
    ) -> Result<usize, String> {
        let norm = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut r = self.residual(x, locals);
        let first = norm(&r);
        // the Newton matrix is kept while the steps it gives contract the residual
        // tenfold (chord steps); a fresh one otherwise (a warm one is a chord matrix
        // from the start)
        let n = self.model.arc.n;
        let mut lu: Option<Linear> = warm.take().filter(|b| b.n == n && b.m == self.m).map(|b| Linear::new(self, b));
        let mut previous_step = None;
        // whether the scratch holds the evaluation at `x` (not at a rejected trial)
        let mut evaluated_at_x = true;
        for it in 1..=tol.iterations {
            let fresh = lu.is_none();
            if fresh && !evaluated_at_x {
                r = self.residual(x, locals);
            }
            let factors = lu.get_or_insert_with(|| Linear::new(self, self.blocks_of_last_evaluation()));
            let rhs: Vec<f64> = r.iter().map(|v| -v).collect();
            // the linear solve as precise as the residual is small (1e-4 … 1e-12)
            let forcing = (1e-2 * norm(&r) / first.max(f64::MIN_POSITIVE)).clamp(1e-12, 1e-4);
            let step = factors.solve(self, &rhs, forcing).ok_or("the collocation Jacobian is singular")?;

            if step.iter().any(|v| !v.is_finite()) {
                return Err("the Newton step is not finite".into());
            }
            let size = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let step_size = step.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let small = step_size <= tol.step * size.max(f64::MIN_POSITIVE);
            // the error left after a full step, from the contraction of the last two
            // (Hairer and Wanner's estimate ρ/(1 − ρ)·‖Δ‖ for a contracting iteration)
            let contraction = previous_step.map(|p: f64| step_size / p).filter(|&rho| rho < 0.5);
            let settled = contraction.is_some_and(|rho| rho / (1.0 - rho) * step_size <= tol.step * size);
            let r0 = norm(&r);
            let mut lambda = 1.0;
            let mut rejected = false;
            loop {
                let trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, d)| a + lambda * d).collect();
                let rt = self.residual(&trial, locals);
                let nt = norm(&rt);
                if !fresh && nt > 0.1 * r0 && !small {
                    // a chord step that does not contract tenfold: a fresh matrix instead
                    rejected = true;
                    break;
                }
                if nt < r0 || r0 == 0.0 || lambda < 1e-3 || small {
                    if nt > 0.05 * r0 {
                        // keep a matrix only while it contracts twentyfold
                        lu = None;
                    }
                    x.copy_from_slice(&trial);
                    r = rt;
                    break;
                }
                lambda *= 0.5;
            }
            evaluated_at_x = !rejected;
            if rejected {
                lu = None;
                continue;
            }
            // (the contraction is of accepted steps)
            previous_step = Some(step_size);
            if lambda < 1e-3 {
                return Err("Newton's method stalled".into());
            }
            if small || (settled && lambda == 1.0) || (size == 0.0 && norm(&r) == 0.0) {
                *warm = lu.map(|l| l.blocks);
                return Ok(it);
            }
            let tip = (0..self.m).map(|i| x[i * self.model.arc.n].abs()).fold(0.0, f64::max) * self.model.p.length;
            if tip > 4.0 * MAX_TIP_ANGLE {
                return Err(format!("the tip turned {tip:.2} rad from the shaft during Newton's method"));
            }
        }
        Err(format!("no convergence in {} Newton iterations", tol.iterations))
    }
}

/// The periodic response with a given discretisation, from a start (`modes` of a
/// response at nearby parameters with the same discretisation, as a continuation
/// does) or from rest.
pub fn periodic_response_from(
    p: &FinParams,
    acc: &FinAccuracy,
    start: Option<&[f64]>,
    tol: Tolerance,
) -> Result<FinResponse, FinError> {
    p.check()?;
    acc.check()?;
    let (d1, d2) = differentiation(acc.time_nodes);
    let mut col = Collocation::new(Model::new(*p, acc), acc.time_nodes, d1, d2);
    let len = acc.modes * acc.time_nodes;
    let mut x = match start {
        Some(s) if s.len() == len => s.to_vec(),
        _ => vec![0.0; len],
    };
    let mut iterations = 0;
    let n = acc.modes;
    let tip_of = |x: &[f64]| (0..acc.time_nodes).map(|i| x[i * n].abs()).fold(0.0, f64::max) * p.length;
    let undamped = p.drag == 0.0 && p.eta == 0.0;
    let mut locals = vec![Local::default(); acc.time_nodes];
    // the local derivatives each continuation step in the amplitude leaves for the next
    let warm = &mut None;
    let direct = col.newton(&mut x, tol, warm, &mut locals);
    // a state found from rest with the tip turned far from the shaft is taken only
    // from the branch continued in the amplitude θ0 from rest (Newton from rest may
    // land elsewhere when the deflection is large); one continued from a
    // neighbouring point (`start`) is on its branch already
    let continue_from_rest = match &direct {
        Ok(it) => {
            iterations += it;
            start.is_none() && tip_of(&x) > MAX_TIP_ANGLE
        }
        Err(_) => true,
    };
    if continue_from_rest {
        let first = match &direct {
            Ok(_) => format!("the tip turned {:.2} rad from the shaft", tip_of(&x)),
            Err(e) => e.clone(),
        };
        x.iter_mut().for_each(|v| *v = 0.0);
        let (mut at, mut dl) = (0.0f64, 0.25f64);
        while at < 1.0 {
            let next = (at + dl).min(1.0);
            col.model.amplitude = next;
            let mut trial = x.clone();
            match col.newton(&mut trial, tol, warm, &mut locals) {
                Ok(it) => {
                    iterations += it;
                    x = trial;
                    at = next;
                    dl = (dl * 1.5).min(0.5);
                }
                Err(e) => {
                    dl *= 0.5;
                    if dl < 1.0 / 256.0 {
                        let hint = if undamped {
                            " (no damping: C_D = 0 and eta = 0, so at a resonance there is no periodic state)"
                        } else {
                            ""
                        };
                        return Err(FinError::NotConverged(format!(
                            "{first} from rest; continuation in theta_0 stopped at {at:.3} of it (the tip turned \
                             {:.2} rad from the shaft): {e}{hint}",
                            tip_of(&x)
                        )));
                    }
                }
            }
        }
    }
    // (the last Newton iteration evaluated the phases at `x`)
    debug_assert!(locals.iter().all(|l| l.residual.iter().all(|v| v.is_finite())));
    let tip_angle = tip_of(&x);
    if undamped && tip_angle > MAX_TIP_ANGLE {
        return Err(FinError::NotConverged(format!(
            "with no damping (C_D = 0 and eta = 0) the tip turns {tip_angle:.2} rad from the shaft: near a resonance \
             the undamped response grows until the strip folds, and such a state is not reported (give C_D or eta)"
        )));
    }
    // more modes where the curvature's last ones are not small (a strip folded far:
    // its Legendre coefficients decay slowly), from this state padded with zeros
    let size = (0..n).map(|k| (0..acc.time_nodes).map(|i| x[i * n + k].abs()).fold(0.0, f64::max));
    let (largest, last) = size.fold((0.0f64, 0.0f64), |(m, _), v| (m.max(v), v));
    if tol.adapt && n + MODE_STEP <= MAX_ADAPTED_MODES && last > MODE_TAIL * largest {
        let finer = FinAccuracy {
            modes: n + MODE_STEP,
            arc_nodes: acc.arc_nodes.max(4 * (n + MODE_STEP)),
            time_nodes: acc.time_nodes,
        };
        let padded: Vec<f64> =
            x.chunks(n).flat_map(|q| q.iter().copied().chain(std::iter::repeat_n(0.0, MODE_STEP))).collect();
        let mut r = periodic_response_from(p, &finer, Some(&padded), tol)?;
        r.iterations += iterations;
        return Ok(r);
    }
    let times = col.times();
    let omega = p.omega();
    let m = acc.time_nodes as f64;
    let power =
        locals.iter().zip(&times).map(|(l, &t)| l.torque * p.theta_0 * omega * (omega * t).cos()).sum::<f64>() / m;
    let dissipation = locals.iter().map(|l| l.dissipation).sum::<f64>() / m;
    Ok(FinResponse {
        params: *p,
        accuracy: *acc,
        time: times,
        torque: locals.iter().map(|l| l.torque).collect(),
        tip: locals.iter().map(|l| l.tip).collect(),
        modes: x,
        power,
        dissipation,
        iterations,
    })
}

/// The start of a continuation step to `v` from the responses `done` at `at`: the
/// Lagrange extrapolation of the last three states (two, one) that share a
/// discretisation, at distinct parameter values.
fn predict(done: &[FinResponse], at: &[f64], v: f64) -> Option<Vec<f64>> {
    let last = done.last()?;
    let usable = done.iter().rev().zip(at.iter().rev()).take(3).take_while(|(r, _)| r.accuracy == last.accuracy);
    let (states, xs): (Vec<&[f64]>, Vec<f64>) = usable.map(|(r, &x)| (r.modes.as_slice(), x)).unzip();
    let distinct = (0..xs.len()).all(|a| (0..a).all(|b| xs[a] != xs[b]));
    let k = if distinct { xs.len() } else { 1 };
    let weight = |a: usize| (0..k).filter(|&b| b != a).map(|b| (v - xs[b]) / (xs[a] - xs[b])).product::<f64>();
    let weights: Vec<f64> = (0..k).map(weight).collect();
    Some((0..last.modes.len()).map(|j| (0..k).map(|a| weights[a] * states[a][j]).sum()).collect())
}

/// The periodic response at each value of parameter `index`, each from the
/// previous ones' states (continuation along the parameter).
pub fn response_curve(
    p: &FinParams,
    acc: &FinAccuracy,
    index: usize,
    values: &[f64],
) -> Result<Vec<FinResponse>, FinError> {
    let mut out: Vec<FinResponse> = Vec::with_capacity(values.len());
    // the previous points' states start the next, in their discretisation (a point
    // that needed more modes keeps them for the rest), extrapolated. Each point
    // takes a fresh Newton matrix: the neighbour's, as a chord matrix, contracts
    // only about twentyfold, and a fresh one after it cost more (measured: 5 %
    // more instructions over the benchmark's 100 points)
    for (i, &v) in values.iter().enumerate() {
        let mut here = *p;
        here.set_value(index, v)?;
        let start = predict(&out, &values[..i], v);
        let acc = out.last().map_or(*acc, |r| r.accuracy);
        let r = periodic_response_from(&here, &acc, start.as_deref(), Tolerance::default())
            .map_err(|e| FinError::AtPoint(format!("at {} = {v}: {e}", FIN_PARAMETERS[index].name)))?;
        out.push(r);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The transform's rates are the differentiation matrices' (which the dense
    /// Newton matrix uses), and its spectra the DFT's sums, on random modes.
    #[test]
    fn the_transform_s_rates_are_the_differentiation_matrices() {
        for (n, m, omega) in [(3usize, 96usize, 4.0 * std::f64::consts::PI), (5, 24, 1.3)] {
            let x: Vec<f64> = (0..n * m).map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0).collect();
            let fourier = Fourier::new(m);
            let (xd, xdd) = fourier.rates(n, &x, omega);
            let (d1, d2) = differentiation_matrices(m);
            let scale = omega * omega * m as f64 * m as f64;
            for k in 0..n {
                for i in 0..m {
                    let (mut a, mut b) = (0.0, 0.0);
                    for j in 0..m {
                        a += omega * d1[i * m + j] * x[j * n + k];
                        b += omega * omega * d2[i * m + j] * x[j * n + k];
                    }
                    assert!((xd[i * n + k] - a).abs() < 1e-12 * scale, "{n} {m}: {} against {a}", xd[i * n + k]);
                    assert!((xdd[i * n + k] - b).abs() < 1e-12 * scale, "{n} {m}: {} against {b}", xdd[i * n + k]);
                }
            }
            let mut spectrum = fourier.spectra(n, &x);
            for (k, h) in [(0, 1), (n - 1, m / 2), (n / 2, 3)] {
                let sum = (0..m).fold(nalgebra::Complex::new(0.0, 0.0), |acc, j| {
                    let phase = -2.0 * std::f64::consts::PI * (h * j) as f64 / m as f64;
                    acc + nalgebra::Complex::new(phase.cos(), phase.sin()) * x[j * n + k]
                });
                assert!((spectrum[k * (m / 2 + 1) + h] - sum).norm() < 1e-12 * m as f64, "{k} {h}");
            }
            let back = fourier.samples(n, &mut spectrum);
            assert!(back.iter().zip(&x).all(|(a, b)| (a - b).abs() < 1e-13), "round trip");
        }
    }

    /// The exact local derivatives equal central differences of the residual at a
    /// deflected state (the film at 2 Hz with a shaft and material damping, its
    /// periodic response: drag of both signs along the fin).
    #[test]
    fn derivatives_match_differences() {
        let mut p = FinParams::preset("film").unwrap();
        p.set("shaft=0.01").unwrap();
        p.set("eta=0.002").unwrap();
        let acc = FinAccuracy { modes: 6, arc_nodes: 24, time_nodes: 16 };
        let r = periodic_response_from(&p, &acc, None, Tolerance::default()).unwrap();
        // (the modes the response adapted to)
        let acc = r.accuracy;
        let (d1, d2) = differentiation(acc.time_nodes);
        let col = Collocation::new(Model::new(p, &acc), acc.time_nodes, d1, d2);
        // away from the periodic state too, where the rates are not its own
        let x: Vec<f64> = r.modes.iter().enumerate().map(|(i, v)| v * (1.0 + 0.3 * (i as f64).sin())).collect();
        let (exact, diff) = (col.blocks(&x), col.blocks_by_differences(&x));
        for w in 0..3 {
            let scale = diff.d[w].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let err = exact.d[w].iter().zip(&diff.d[w]).fold(0.0f64, |a, (e, d)| a.max((e - d).abs()));
            // (central differences: about 2e-8 of rounding at this step)
            assert!(err <= 1e-6 * scale, "block {w}: {err:e} of {scale:e}");
        }
    }
}
