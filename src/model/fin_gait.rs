//! The gait `fin`: the tail is the rigid shaft, then the passive fin in the
//! periodic shape [`crate::fin`] computes from its stiffness (the body held), so
//! that every command that takes a gait takes `--gait fin`.
//!
//! Its balance coefficients are the generator's: `gaits/fin.toml` declares a
//! tangent angle tabulated at run time, and the symbolic derivation of every
//! tangent-angle gait emits `generated/fin.rs`, whose functions take the angle
//! `φ(a, s)` and its phase derivatives at the nodes of a rule ([`Table`]). This
//! module builds that table — from the fin's response, or from any shape
//! ([`tabulate`]) — on a rule with a panel boundary where the shaft meets the
//! fin (where `∂φ/∂a` jumps), and presents the gait as a [`GaitSpec`].

use std::cell::RefCell;
use std::sync::{Arc as Shared, LazyLock};

use crate::fin::{
    mode_shapes, periodic_response_from, FinAccuracy, FinError, FinParams, ModalInterpolant, Tolerance, FIN_PARAMETERS,
};
use crate::gait::{GaitSpec, OutputSpec, ParamSpec, PresetSpec, INSTANT_LEN, PLANAR_LEN};
use crate::generated::fin as generated;
use crate::quadrature::{cumulative, gauss_legendre, GaussRule, PeriodicRule, TabulatedTail};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The gait's own parameters after the common ones (`b`, `c`, `Cd`, `rho`, `S`,
/// `gamma`, `f`, which the fin shares): the fin's, as [`FIN_PARAMETERS`] declares
/// them, with the film preset's values as defaults and the ranges `--set` checks
/// (a fin of 1e20 Pa is rigid to 1e-9).
const OWN_RANGES: [(&str, f64, f64); 10] = [
    ("L", 1e-3, 1.0),
    ("theta_b", -60.0 * DEG, 60.0 * DEG),
    ("theta_0", 0.0, 60.0 * DEG),
    ("E", 1e3, 1e21),
    ("thickness", 1e-6, 0.05),
    ("rho_fin", 0.0, 20000.0),
    ("C_D", 0.0, 10.0),
    ("eta", 0.0, 10.0),
    ("shaft", 0.0, 0.5),
    ("C_A", 0.01, 2.0),
];

static OWN: LazyLock<Vec<ParamSpec>> = LazyLock::new(|| {
    let film = FinParams::preset("film").expect("the film preset").values();
    OWN_RANGES
        .iter()
        .map(|&(name, min, max)| {
            let i = FinParams::index(name).expect("a fin parameter");
            let q = &FIN_PARAMETERS[i];
            ParamSpec { name: q.name, unit: q.unit, default: film[i], min, max, description: q.description }
        })
        .collect()
});

/// Index of the gait's `L` (the first after the common parameters).
const COMMON: usize = generated::NPARAMS - 1;

/// Index of the span `b` among the generated parameters.
const SPAN: usize = 0;

static PARAMETERS: LazyLock<Vec<ParamSpec>> =
    LazyLock::new(|| generated::PARAMETERS[..COMMON].iter().chain(OWN.iter()).copied().collect());

/// The presets: the common ones with the transparency film of section IV
/// (`fishturn fin --preset film`; estimates), on the shaft motion of Fig. 13.
static PRESETS: LazyLock<Vec<PresetSpec>> = LazyLock::new(|| {
    generated::PRESETS
        .iter()
        .map(|p| {
            let mut values: Vec<f64> = p.values[..COMMON].to_vec();
            let length = p.values[COMMON];
            values.extend(OWN.iter().map(|q| q.default));
            values[COMMON] = length;
            let description: &'static str = Box::leak(
                format!(
                    "{} with the transparency-film fin (E, thickness, density: estimates; docs/fin.md)",
                    p.description
                )
                .into_boxed_str(),
            );
            PresetSpec { name: p.name, description, values: Vec::leak(values) }
        })
        .collect()
});

/// Gauss nodes per panel of the tail's rule for the Lighthill coefficients (the
/// shaft's panel and the fin's; docs/fin.md, "The gait `fin`").
const TAIL_NODES: usize = 32;

/// The gait `fin` as every command sees it.
pub static SPEC: LazyLock<GaitSpec> = LazyLock::new(|| GaitSpec {
    name: generated::NAME,
    description: "rigid shaft then the passive flexible fin in its periodic shape, computed from its stiffness \
                  (E, thickness, rho_fin, C_D, eta; the body held; docs/fin.md)",
    parameters: PARAMETERS.as_slice(),
    presets: PRESETS.as_slice(),
    time_nodes: FinAccuracy::default().time_nodes,
    time_folded: false,
    arc_nodes: TAIL_NODES,
    nested: true,
    coefficients: coefficients_dyn,
    coefficients_with,
    instantaneous_with: instantaneous_with_dyn,
    planar: planar_dyn,
    planar_with: planar_with_dyn,
    bandwidths: None,
    shape_check: Some(shape_check),
    outputs: &OUTPUTS,
});

fn shape_check(values: &[f64]) -> Result<(), String> {
    check(values).map_err(|e| e.to_string())
}

/// The fin's parameters at a parameter vector of the gait.
pub fn fin_params(values: &[f64]) -> FinParams {
    let v = |name: &str| values[PARAMETERS.iter().position(|p| p.name == name).expect("a parameter of the gait")];
    FinParams {
        theta_b: v("theta_b"),
        theta_0: v("theta_0"),
        f: v("f"),
        length: v("L"),
        b: v("b"),
        young: v("E"),
        thickness: v("thickness"),
        rho_fin: v("rho_fin"),
        drag: v("C_D"),
        eta: v("eta"),
        shaft: v("shaft"),
        rho: v("rho"),
        added_mass_coefficient: v("C_A"),
    }
}

/// The fin, its periodic response's modal coordinates over the beat, and what the
/// servo and the fin see of it.
pub type State = (FinParams, ModalInterpolant, Loads);

/// The figures of a fin's periodic response that [`SPEC`]'s outputs report
/// (those of `fishturn fin`, [`crate::fin::FinSummary`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loads {
    /// The shaft torque's fundamental amplitude (N·m).
    pub shaft_torque: f64,
    /// The largest |shaft torque| over the beat (N·m).
    pub shaft_torque_max: f64,
    /// Mean power in at the shaft (W).
    pub power: f64,
    /// The largest |κ̄| = |α(L)|/L over the beat (1/m).
    pub curvature_max: f64,
}

impl Loads {
    fn of(r: &crate::fin::FinResponse) -> Loads {
        Loads {
            shaft_torque: r.shaft_torque().amplitude,
            shaft_torque_max: r.shaft_torque_max(),
            power: r.power,
            curvature_max: r.max_curvature(),
        }
    }
}

/// The gait's outputs: the anchored fin's loads at the point (the bias `θb` turns
/// the whole fin and changes none of them).
static OUTPUTS: [OutputSpec; 4] = [
    OutputSpec {
        name: "shaft_torque_max",
        unit: "N*m",
        description: "largest |torque| about the servo axis that drives the fin over the beat (the rigid \
                      shaft's own water load not included)",
        value: |v| response(v).ok().map(|s| s.2.shaft_torque_max),
    },
    OutputSpec {
        name: "shaft_torque",
        unit: "N*m",
        description: "fundamental amplitude of that torque",
        value: |v| response(v).ok().map(|s| s.2.shaft_torque),
    },
    OutputSpec {
        name: "power",
        unit: "W",
        description: "mean power the servo puts into the fin",
        value: |v| response(v).ok().map(|s| s.2.power),
    },
    OutputSpec {
        name: "curvature_max",
        unit: "1/m",
        description: "largest mean curvature |α(L)|/L of the fin over the beat",
        value: |v| response(v).ok().map(|s| s.2.curvature_max),
    },
];

/// The fins a thread solved last, and what came of each.
type Cached = Vec<(FinParams, Result<Shared<State>, FinError>)>;

/// How many fins each thread keeps ([`response`]).
const KEPT: usize = 16;

/// The fin's periodic response at a parameter vector of the gait, cached per
/// thread (every coefficient function of one point asks for it, and a sweep
/// comes back to the same fin). The bias `θb` only turns the whole fin (still
/// water, the body held: docs/fin.md), so fins that differ in it alone share one
/// response, solved at `θb = 0`.
pub fn response(values: &[f64]) -> Result<Shared<State>, FinError> {
    thread_local! {
        static LAST: RefCell<Cached> = const { RefCell::new(Vec::new()) };
    }
    let mut p = fin_params(values);
    p.check()?;
    p.theta_b = 0.0;
    LAST.with(|last| {
        let mut last = last.borrow_mut();
        if let Some(k) = last.iter().position(|(q, _)| *q == p) {
            let hit = last.remove(k);
            let r = hit.1.clone();
            last.push(hit);
            return r;
        }
        let r = periodic_response_from(&p, &FinAccuracy::default(), None, Tolerance::default())
            .map(|r| Shared::new((p, r.interpolant(), Loads::of(&r))));
        if last.len() == KEPT {
            drop(last.remove(0));
        }
        last.push((p, r.clone()));
        r
    })
}

/// The tail's angle at the nodes of a rule over the beat and along the tail, as
/// `generated::fin` takes it ([`Table::tail`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Nodes on `[0, 1]` of the tail's length.
    pub node: Vec<f64>,
    /// Weights, summing to 1.
    pub weight: Vec<f64>,
    /// The rule's integration matrix, column-major, in fractions of the length.
    pub columns: Vec<f64>,
    /// `φ`, `∂φ/∂s`, `∂²φ/∂s²` at `[j·n + i]` (time node `j`, tail node `i`).
    pub phi: Vec<f64>,
    /// See [`Table::phi`].
    pub phis: Vec<f64>,
    /// See [`Table::phi`].
    pub phiss: Vec<f64>,
    /// `φ` at the tip per time node.
    pub phi_tip: Vec<f64>,
}

impl Table {
    /// The borrowed form the generated functions take.
    pub fn tail(&self) -> TabulatedTail<'_> {
        TabulatedTail {
            node: &self.node,
            weight: &self.weight,
            columns: &self.columns,
            phi: &self.phi,
            phis: &self.phis,
            phiss: &self.phiss,
            phi_tip: &self.phi_tip,
        }
    }
}

/// A Gauss rule of `m` nodes on each of the shaft `[0, ℓs]` and the fin
/// `[ℓs, ℓs + L]` (one panel without a shaft), on `[0, 1]` of `ℓs + L`, with its
/// integration matrix (column-major): `(nodes, weights, columns)`.
pub fn tail_rule(shaft: f64, fin: f64, m: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    type Rule = (Vec<f64>, Vec<f64>, Vec<f64>);
    type Keyed = Option<((u64, u64, usize), Rule)>;
    thread_local! {
        // the last rule built: a time-domain tabulation asks for the same one at every phase
        static LAST: RefCell<Keyed> = const { RefCell::new(None) };
    }
    let key = (shaft.to_bits(), fin.to_bits(), m);
    if let Some(rule) = LAST.with(|l| l.borrow().as_ref().filter(|(k, _)| *k == key).map(|(_, r)| r.clone())) {
        return rule;
    }
    let rule = build_tail_rule(shaft, fin, m);
    LAST.with(|l| *l.borrow_mut() = Some((key, rule.clone())));
    rule
}

fn build_tail_rule(shaft: f64, fin: f64, m: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let g = gauss_legendre(m);
    let w = cumulative(m);
    let total = shaft + fin;
    let panels: Vec<(f64, f64)> =
        if shaft > 0.0 { vec![(0.0, shaft / total), (shaft / total, fin / total)] } else { vec![(0.0, 1.0)] };
    let n = m * panels.len();
    let (mut node, mut weight, mut columns) = (Vec::with_capacity(n), Vec::with_capacity(n), vec![0.0; n * n]);
    for (p, &(start, width)) in panels.iter().enumerate() {
        for i in 0..m {
            node.push(start + width * g.node[i]);
            weight.push(width * g.weight[i]);
        }
        for i in 0..m {
            let row = p * m + i;
            // the panels before: their whole weights
            for (q, &(_, wq)) in panels.iter().enumerate().take(p) {
                for j in 0..m {
                    columns[(q * m + j) * n + row] = wq * g.weight[j];
                }
            }
            for j in 0..m {
                columns[(p * m + j) * n + row] = width * w[i * m + j];
            }
        }
    }
    (node, weight, columns)
}

/// The table of a shaft of length `shaft` at angle `θ(s)` followed by a fin of
/// length `fin` bent by `α` from the shaft, on `time`'s phases and
/// [`tail_rule`]`(shaft, fin, m)`: `theta(s)` and `alpha(node, σ, j, s)` give each
/// value with its first two phase derivatives (`σ` from the fin's root, at the
/// rule's tail node `node` or, with `None`, at the tip; `j` the phase's index).
pub fn tabulate(
    time: &PeriodicRule<'_>,
    shaft: f64,
    fin: f64,
    m: usize,
    theta: impl Fn(f64) -> [f64; 3],
    alpha: impl Fn(Option<usize>, f64, usize, f64) -> [f64; 3],
) -> Table {
    let (node, weight, columns) = tail_rule(shaft, fin, m);
    let total = shaft + fin;
    let n = node.len();
    let nt = time.phase.len();
    let (mut phi, mut phis, mut phiss) = (vec![0.0; nt * n], vec![0.0; nt * n], vec![0.0; nt * n]);
    let mut phi_tip = vec![0.0; nt];
    for (j, &s) in time.phase.iter().enumerate() {
        let th = theta(s);
        for (i, &x) in node.iter().enumerate() {
            let al = if shaft > 0.0 && i < m { [0.0; 3] } else { alpha(Some(i), x * total - shaft, j, s) };
            phi[j * n + i] = th[0] + al[0];
            phis[j * n + i] = th[1] + al[1];
            phiss[j * n + i] = th[2] + al[2];
        }
        phi_tip[j] = th[0] + alpha(None, fin, j, s)[0];
    }
    Table { node, weight, columns, phi, phis, phiss, phi_tip }
}

/// The shaft's angle `θb + θ0 sin s` and its phase derivatives.
fn shaft_angle(p: &FinParams) -> impl Fn(f64) -> [f64; 3] + '_ {
    |s: f64| {
        let (sn, cs) = s.sin_cos();
        [p.theta_b + p.theta_0 * sn, p.theta_0 * cs, -p.theta_0 * sn]
    }
}

/// The table of the fin's periodic response at `values` on `time`, `m` Gauss
/// nodes per panel; `None` when the response is not found.
pub fn table(values: &[f64], time: &PeriodicRule<'_>, m: usize) -> Option<(Table, [f64; generated::NPARAMS])> {
    let state = response(values).ok()?;
    let (p, modes) = (&fin_params(values), &state.1);
    let n = modes.modes();
    let interpolated: Vec<_> = time.phase.iter().map(|&s| modes.at(s)).collect();
    // the mode shapes at the rule's nodes (the shaft's unused) and at the tip
    let (nodes, _, _) = tail_rule(p.shaft, p.length, m);
    let total = p.shaft + p.length;
    let shapes: Vec<Vec<f64>> = nodes.iter().map(|x| mode_shapes(n, x * total - p.shaft, p.length)).collect();
    let tip = mode_shapes(n, p.length, p.length);
    let table = tabulate(time, p.shaft, p.length, m, shaft_angle(p), |node, _, j, _| {
        let (q, qs, qss) = &interpolated[j];
        let psi = node.map_or(&tip, |i| &shapes[i]);
        let dot = |c: &[f64]| psi.iter().zip(c).map(|(a, b)| a * b).sum::<f64>();
        [dot(q), dot(qs), dot(qss)]
    });
    Some((table, generated_values(values)))
}

/// The generated functions' parameters at a point of the gait: the common ones,
/// the tail's length `ℓs + L`, and the span `b·√C_A`.
pub(crate) fn generated_values(values: &[f64]) -> [f64; generated::NPARAMS] {
    let p = fin_params(values);
    let mut x = [0.0; generated::NPARAMS];
    x[..COMMON].copy_from_slice(&values[..COMMON]);
    x[COMMON] = p.shaft + p.length;
    // the added-mass coefficient acts on the tail's reactive force too: the generated
    // functions see the strip's virtual mass πρb²/4 through `b` alone, so `b·√C_A`
    x[SPAN] *= p.added_mass_coefficient.sqrt();
    x
}

/// A generated tabulated function (`coefficients_with`, `instantaneous_with`,
/// `planar_with`) at `values` through the fin's table on `time` and, per panel, as
/// many Gauss nodes as `gauss` has (the default without one); NaN where the fin has
/// no periodic response.
fn through_table<const N: usize>(
    values: &[f64],
    time: &PeriodicRule<'_>,
    gauss: Option<&GaussRule<'_>>,
    f: fn(&[f64; generated::NPARAMS], &PeriodicRule<'_>, &TabulatedTail<'_>) -> [f64; N],
) -> [f64; N] {
    let m = gauss.map_or(TAIL_NODES, |g| g.node.len().max(2));
    match table(values, time, m) {
        Some((t, x)) => normalised(values, f(&x, time, &t.tail())),
        None => [f64::NAN; N],
    }
}

/// The generated functions' outputs at [`generated_values`] in the paper's
/// normalisation of this gait: they come divided by `m′/2`, `m′ = C_A·πρb²/4`
/// the virtual mass of the span `b·√C_A`, and every other part of fishturn (the
/// body's terms of the planar balance, the time-domain model) divides by `m/2`,
/// `m = πρb²/4` of the gait's `b`: so times `C_A` (the steady turns of the paper's
/// balance, homogeneous in its coefficients, are the same either way).
pub(crate) fn normalised<const N: usize>(values: &[f64], mut out: [f64; N]) -> [f64; N] {
    let ca = fin_params(values).added_mass_coefficient;
    if ca != 1.0 {
        out.iter_mut().for_each(|c| *c *= ca);
    }
    out
}

/// The 12 balance coefficients at `values` with `time` and, per panel, as many
/// Gauss nodes as `gauss` has (NaN where the fin has no periodic response).
pub fn coefficients_with(values: &[f64], time: &PeriodicRule<'_>, gauss: &GaussRule<'_>) -> [f64; 12] {
    through_table(values, time, Some(gauss), generated::coefficients_with)
}

fn default_time() -> crate::quadrature::OwnedPeriodicRule {
    crate::quadrature::periodic(FinAccuracy::default().time_nodes)
}

fn coefficients_dyn(values: &[f64]) -> [f64; 12] {
    through_table(values, &default_time().as_rule(), None, generated::coefficients_with)
}

fn instantaneous_with_dyn(values: &[f64], time: &PeriodicRule<'_>, gauss: &GaussRule<'_>) -> [f64; INSTANT_LEN] {
    through_table(values, time, Some(gauss), generated::instantaneous_with)
}

fn planar_dyn(values: &[f64]) -> [f64; PLANAR_LEN] {
    through_table(values, &default_time().as_rule(), None, generated::planar_with)
}

fn planar_with_dyn(values: &[f64], time: &PeriodicRule<'_>, gauss: &GaussRule<'_>) -> [f64; PLANAR_LEN] {
    through_table(values, time, Some(gauss), generated::planar_with)
}

/// Whether the fin has a periodic response at `values` (the reason if not): the
/// commands check it before any work, since the coefficient functions can only
/// return NaN.
pub fn check(values: &[f64]) -> Result<(), FinError> {
    response(values).map(|_| ())
}
