//! The symbolic derivation of the balance coefficients from Lighthill's
//! elongated-body theory (Tan et al., eqs. 1–14), for any body-frame gait.
//!
//! # From the inertial frame to period averages in the body frame
//!
//! With `alpha = w1*t` and `Rot(alpha)` the rotation by `alpha`, eq. 5 reads
//! `X(a,t) = Rot(alpha)·q(a,t)` with `q = (R + x', z')`, so for any body-frame
//! vector field `y(t)`
//!
//! ```text
//! Rot(alpha)^T d/dt (Rot(alpha) y) = ẏ + w1 J y,      J = [[0,-1],[1,0]].
//! ```
//!
//! Hence, in the body frame (everything below is body frame; `p = p'(a,t)`):
//!
//! * velocity      `V = ṗ + w1 J p + v e_z'` with `v = w1 R` (the speed of O' along z'),
//! * tangent       `s = ∂p/∂a` (unit: the spine is inextensible), `i_t = -s`,
//! * normal        `n = i_n = (s_z, -s_x)`,
//! * eqs. 3–4      `u = <V, i_t>`, `w = <V, n>`, affine in `(w1, v)`,
//! * eq. 1         `f = -m (∂_t (w n) + w1 J (w n))`,
//! * eq. 2         `F_L = m (w²/2 i_t - u w n)` at `a = L`,
//! * eq. 12        `tau = ∫ p × f da + p(L) × F_L` (`p × y = p_x y_z - p_z y_x`).
//!
//! All body-frame quantities are `T0`-periodic, so averages of `∂_t(...)` vanish:
//!
//! * `<f_z> = -m w1 <w n_x>`  (the `∂_t(w n_z)` part averages out),
//! * `<p × f> = m <w (ṗ × n) - w1 w (p · n)>` (using `p × ∂_t(w n) = ∂_t(p × w n) - ṗ × w n`
//!   and `p × J y = p · y`).
//!
//! Multiplying eqs. 11 and 14 by `2/m` gives the two balance equations
//!
//! ```text
//! <-2 w1 ∫ w s_z da + [-w² s_z + 2 u w s_x]_{a=L}>                    - (Cd rho S/m) v² = 0
//! <2 ∫ w (ṗ × n - w1 p · n) da + [-w² (p × s) - 2 u w (p × n)]_{a=L}> - (2 gamma/m) w1 = 0
//! ```
//!
//! both exactly quadratic in `(w1, v)`. The generator builds these integrands,
//! expands them and reads off the coefficients of `1, w1, w1², v, w1 v, v²`.
//! Terms `h(q) q̇` with a single time function `q` are exact time derivatives
//! of `H(q)` and average to zero; they are dropped. With several time
//! functions no such term is dropped.

use std::collections::BTreeSet;

use symbolica::atom::{Atom, AtomCore};

use crate::error::CodegenError;
use crate::gait::{Centreline, Gait};
use crate::symbols::{
    self, call, ddot_name, dot_name, parse_checked, reduce_trig, split_power, var, ARC, PHASE, SLIP, SLIP_RATE, SPEED,
    SPEED_RATE, TURN, TURN_RATE,
};

/// One coefficient: `<∫_0^L density da + pointwise>` (+ `constant`).
#[derive(Debug, Clone)]
pub struct Coefficient {
    /// Integrand over the tail, to be integrated numerically (Gauss–Legendre); zero when
    /// the a-integral was done in closed form.
    pub density: Atom,
    /// Time integrand: tip terms plus closed-form a-integrals.
    pub pointwise: Atom,
    /// Constant added after averaging (drag or rotational damping).
    pub constant: Atom,
}

impl Coefficient {
    /// Whether the coefficient is identically zero.
    pub fn is_zero(&self) -> bool {
        self.density.is_zero() && self.pointwise.is_zero() && self.constant.is_zero()
    }
}

/// A time function `q(s)` and its time derivative `q̇ = omega0 dq/ds`.
#[derive(Debug, Clone)]
pub struct TimeFunction {
    /// Name.
    pub name: String,
    /// `q(s)`.
    pub value: Atom,
    /// `dq/dt`.
    pub rate: Atom,
    /// `d²q/dt² = omega0² d²q/ds²`.
    pub accel: Atom,
}

/// Bandwidths of a tangent-angle tail, which size the quadrature rules at run time.
#[derive(Debug, Clone)]
pub enum Bandwidth {
    /// An affine tangent `φ(a, s) = φ0(s) + φ1(s)·a`: extreme values at the ends.
    Affine {
        /// `φ1·L`: the angle turned along the tail (its largest modulus over a beat sizes the tail rule).
        arc: Atom,
        /// `∂φ/∂s` at the tail's base, `φ0̇/ω0` (with the tip value, sizes the time rule).
        time_base: Atom,
        /// `∂φ/∂s` at the tip, `(φ0̇ + φ1̇·L)/ω0`.
        time_tip: Atom,
    },
    /// Any other tangent, sampled over the tail and a beat.
    Nested {
        /// `∂φ/∂s = Σ_r ṙ ∂φ/∂r / ω0` (the time rule).
        time: Atom,
        /// `∂φ/∂a` (with `L`, the angle's rate along the tail).
        arc: Atom,
        /// Per rate source `r`: `∂²φ/∂r∂a` and `∂³φ/∂r∂a²`, whose ratio is how fast the
        /// tail's response to that source oscillates along the tail (the velocity
        /// integrands; for a travelling wave its wave number). The ratio of the first
        /// derivative to `∂φ/∂r` itself would miss a constant part of `∂φ/∂r` (a
        /// travelling wave's `∂φ/∂s` has one) and underestimate it twofold.
        sources: Vec<(Atom, Atom)>,
    },
}

/// Something the tail's angle changes with in time: a time function `q` (rate
/// `q̇`), or the phase `s` itself where a centreline expression uses it (rate
/// `ṡ = ω0`, symbol `sdot`).
#[derive(Debug, Clone)]
pub struct Source {
    /// `q`, or `s`.
    pub name: String,
    /// Its rate symbol's name.
    pub rate: String,
}

/// A tangent-angle tail that is not affine in `a`: its centreline has no closed
/// form, and the emitted code integrates it at the tail nodes (cumulative
/// integrals by an integration matrix; `docs/convergence.md`).
///
/// The integrands of the balance equations use, at a tail node `a`, the symbols
/// `tail_ix = ∫_0^a sin φ da'`, `tail_iz = ∫_0^a cos φ da'` (so `p = (ix, −c − iz)`),
/// `tail_sin = sin φ(a)`, `tail_cos = cos φ(a)`, and per source `r`
/// `tail_ux_r = ∫_0^a ∂φ/∂r cos φ da'`, `tail_uz_r = ∫_0^a ∂φ/∂r sin φ da'` (so that
/// `ṗ = Σ_r ṙ (ux_r, uz_r)`); the tip terms the same symbols with `_tip` (at `a = L`).
#[derive(Debug, Clone)]
pub struct NestedTail {
    /// The tangent angle `φ(a, s)`.
    pub phi: Atom,
    /// `φ(L, s)`.
    pub phi_tip: Atom,
    /// `φ̇ = Σ_r ṙ ∂φ/∂r` (symbol `tail_phidot` at a node; the instantaneous force's
    /// rate of the tangent).
    pub phidot: Atom,
    /// Rate sources and `∂φ/∂r`.
    pub sources: Vec<(Source, Atom)>,
    /// The cumulative integrals `(symbol, integrand)` the balance integrands use
    /// (in the order the emitter evaluates them).
    pub integrals: Vec<(String, Atom)>,
    /// Whether `φ` is tabulated at run time ([`TABULATED`]'s symbols) rather than an
    /// expression: the emitted functions then read it from the caller's table.
    pub tabulated: bool,
}

/// The symbols of a tabulated tangent angle at a tail node and time node: `φ`,
/// `∂φ/∂s`, `∂²φ/∂s²` (`s` the phase), and `φ` at the tip.
pub const TABULATED: [&str; 4] = ["tab_phi", "tab_phis", "tab_phiss", "tab_phi_tip"];

/// Result of the derivation for one gait.
#[derive(Debug, Clone)]
pub struct Derivation {
    /// Tail length expression.
    pub length: Atom,
    /// Time functions.
    pub time: Vec<TimeFunction>,
    /// Whether some coefficient needs Gauss–Legendre quadrature over `a`.
    pub needs_gauss: bool,
    /// Force-balance coefficients `a0..a5`.
    pub force: Vec<Coefficient>,
    /// Moment-balance coefficients `A0..A5`.
    pub moment: Vec<Coefficient>,
    /// Kinematics used (for the documentation): `(name, expression)`.
    pub kinematics: Vec<(String, Atom)>,
    /// Whether exact time derivatives were dropped (a single time function, and the
    /// centreline does not use the phase).
    pub dropped_total_derivatives: bool,
    /// Whether every time integrand is symmetric about the quarter period,
    /// `f(π − s) = f(s)`: the time functions depend on `s` only through `sin s`,
    /// so their rates change sign under `s → π − s`; the terms of odd total degree
    /// in the rates average to zero and are dropped, and the time rule is folded
    /// onto half a period.
    pub time_symmetric: bool,
    /// Bandwidths for size-adaptive rules (tangent-angle tails only).
    pub bandwidth: Option<Bandwidth>,
    /// The rate sources: the time functions, and the phase `s` if the centreline uses it.
    pub sources: Vec<Source>,
    /// A tangent angle that is not affine in `a` (nested integrals at the tail nodes).
    pub nested: Option<NestedTail>,
    /// The instantaneous force along the heading at a phase, `(2/m) F`, of a body
    /// that may also slip sideways at `u`: the 13 coefficients of
    /// `1, w1, w1², v, w1 v, v², v̇, ẇ1, u, w1 u, v u, u², u̇` (`INSTANT_MONOMIALS`;
    /// nothing averaged, nothing dropped; no drag). Without sideslip the first 8.
    pub instant_force: Vec<Coefficient>,
    /// The instantaneous moment about O′, `(2/m) τ`, likewise (no damping).
    pub instant_moment: Vec<Coefficient>,
    /// The instantaneous lateral force (along x′), `(2/m) F_x`, likewise (no drag).
    pub instant_lateral: Vec<Coefficient>,
    /// The nested integrals the instantaneous coefficients use (they also need the
    /// second time derivatives of the centreline).
    pub instant_nested: Option<NestedTail>,
    /// The period averages, at constant `(w1, v, u)`, of the tail's force along the
    /// heading, moment about O′ and lateral force (`(2/m)·<F_z>`, `(2/m)·<τ>`,
    /// `(2/m)·<F_x>`) of a body that may slip sideways at `u`: 30 coefficients, ten per
    /// balance, of [`PLANAR_MONOMIALS`], then the 9 mean added-mass coefficients
    /// (per balance those of `u̇, v̇, ẇ1` of the instantaneous force, averaged). Tail
    /// only: no drag, no damping, no body. Exact time derivatives and terms odd in the
    /// rates are dropped as for the paper's 12 (the averages are the same).
    pub planar: Vec<Coefficient>,
    /// The nested integrals the planar averages use.
    pub planar_nested: Option<NestedTail>,
}

struct Vec2 {
    x: Atom,
    z: Atom,
}

/// A smooth piece of the centreline: position, unit tangent, velocity,
/// acceleration, the tangent's rate, length.
struct Piece {
    p: Vec2,
    tangent: Vec2,
    pdot: Vec2,
    pddot: Vec2,
    tangent_dot: Vec2,
    length: Atom,
}

fn dot(p: &Vec2, q: &Vec2) -> Atom {
    &p.x * &q.x + &p.z * &q.z
}

fn cross(p: &Vec2, q: &Vec2) -> Atom {
    &p.x * &q.z - &p.z * &q.x
}

/// The tail-node symbols of a nested tail: `tail_<what>` at a node, `tail_<what>_tip` at `a = L`.
fn node_symbol(what: &str, tip: bool) -> String {
    if tip {
        format!("tail_{what}_tip")
    } else {
        format!("tail_{what}")
    }
}

/// `∂e/∂x` through [`symbols::derivative`], with the gait file location for errors.
fn d(e: &Atom, x: &str, loc: &crate::error::Located<String>) -> Result<Atom, CodegenError> {
    symbols::derivative(e.as_view(), x).map(|r| r.expand()).map_err(|m| CodegenError::at(loc, m))
}

/// Run the derivation for a validated gait.
pub fn derive(gait: &Gait) -> Result<Derivation, CodegenError> {
    let params: BTreeSet<String> = gait.parameters.iter().map(|p| p.name.clone()).collect();

    // Time functions of the phase s.
    let mut time_allowed = params.clone();
    time_allowed.insert(PHASE.into());
    let omega0 = var(symbols::OMEGA0);
    let mut time = Vec::new();
    for (name, loc) in &gait.time {
        let value = parse_checked(loc, &format!("time function `{name}`"), &time_allowed)?;
        check_periodic(gait, &format!("time function `{name}`"), loc, &value, &[], &[])?;
        let rate = (&omega0 * d(&value, PHASE, loc)?).expand();
        let accel = (&omega0 * d(&rate, PHASE, loc)?).expand();
        time.push(TimeFunction { name: name.clone(), value, rate, accel });
    }
    for t in &time {
        for derived in [dot_name(&t.name), ddot_name(&t.name)] {
            if params.contains(&derived) || gait.time.iter().any(|(n, _)| *n == derived) {
                return Err(CodegenError::at(
                    &gait.length,
                    format!("the name `{derived}` is reserved for a time derivative of `{}`", t.name),
                ));
            }
        }
    }

    let length = parse_checked(&gait.length, "centreline length", &params)?;

    // centreline expressions: parameters, a, the time functions and the phase s
    let mut shape_allowed = params.clone();
    shape_allowed.insert(ARC.into());
    shape_allowed.insert(PHASE.into());
    for t in &time {
        shape_allowed.insert(t.name.clone());
    }
    let shape_texts: Vec<&crate::error::Located<String>> = match &gait.centreline {
        Centreline::ClosedForm(segments) => segments.iter().flat_map(|sg| [&sg.x, &sg.z]).collect(),
        Centreline::Tangent(loc) => vec![loc],
        Centreline::Tabulated => vec![],
    };
    let tabulated = gait.centreline == Centreline::Tabulated;
    if tabulated && !gait.time.is_empty() {
        return Err(CodegenError::at(
            &gait.length,
            "a tabulated tangent angle depends on time through the phase only: no [time] functions".to_string(),
        ));
    }
    let uses_phase = tabulated
        || shape_texts
            .iter()
            .any(|loc| loc.value.split(|c: char| !c.is_ascii_alphanumeric() && c != '_').any(|w| w == PHASE));
    // rate sources: every time function, and s where the centreline uses it
    let mut sources: Vec<Source> =
        time.iter().map(|t| Source { name: t.name.clone(), rate: dot_name(&t.name) }).collect();
    if uses_phase {
        sources.push(Source { name: PHASE.into(), rate: dot_name(PHASE) });
    }

    let a = var(ARC);
    let c = var("c");
    let rate_of = |e: &Atom, loc: &crate::error::Located<String>| -> Result<Atom, CodegenError> {
        // chain rule through the sources: d/dt e = sum_r de/dr r-dot
        let mut out = Atom::num(0);
        for src in &sources {
            out += d(e, &src.name, loc)? * var(&src.rate);
        }
        Ok(out.expand())
    };
    // d/dt of an expression in the sources and their rates (linear in the rates):
    // through the sources, and through the rates into the second derivatives
    // (the phase has none: ṡ = omega0 is constant)
    let accel_of = |e: &Atom, loc: &crate::error::Located<String>| -> Result<Atom, CodegenError> {
        let mut out = Atom::num(0);
        for src in &sources {
            out += d(e, &src.name, loc)? * var(&src.rate);
            if src.name != PHASE {
                out += d(e, &src.rate, loc)? * var(&ddot_name(&src.name));
            }
        }
        Ok(out.expand())
    };

    let mut kinematics = Vec::new();
    let mut bandwidth = None;
    let mut nested = None;
    let (pieces, needs_gauss) = match &gait.centreline {
        Centreline::ClosedForm(segments) => {
            let mut pieces = Vec::new();
            let mut previous_end: Option<(Atom, Atom)> = None;
            for (i, seg) in segments.iter().enumerate() {
                let what = |c: &str| {
                    if segments.len() == 1 {
                        format!("centreline {c}")
                    } else {
                        format!("centreline segment {}, {c}", i + 1)
                    }
                };
                let px = parse_checked(&seg.x, &what("x"), &shape_allowed)?;
                let pz = parse_checked(&seg.z, &what("z"), &shape_allowed)?;
                let len = parse_checked(&seg.length, &what("length"), &params)?;
                for (e, loc) in [(&px, &seg.x), (&pz, &seg.z)] {
                    check_shape(gait, &time, loc, e)?;
                }
                let sx = d(&px, ARC, &seg.x)?;
                let sz = d(&pz, ARC, &seg.z)?;
                // inextensible: |∂p'/∂a|² = 1
                let stretch = reduce_trig(&(&sx * &sx + &sz * &sz - Atom::num(1)));
                if !stretch.is_zero() {
                    return Err(CodegenError::at(
                        &seg.x,
                        format!(
                            "{}: the centreline is not inextensible: |dp'/da|^2 - 1 = {stretch} does not vanish",
                            what("(x, z)")
                        ),
                    ));
                }
                let at = |e: &Atom, val: &Atom| e.replace(a.to_pattern()).with(val.to_pattern()).expand();
                if let Some((ex, ez)) = &previous_end {
                    let gap = reduce_trig(&(at(&px, &Atom::num(0)) - ex)) + reduce_trig(&(at(&pz, &Atom::num(0)) - ez));
                    if !reduce_trig(&gap).is_zero() {
                        return Err(CodegenError::at(
                            &seg.x,
                            format!("{}: the segment does not start where the previous one ends", what("(x, z)")),
                        ));
                    }
                }
                previous_end = Some((at(&px, &len), at(&pz, &len)));
                let pdot = Vec2 { x: rate_of(&px, &seg.x)?, z: rate_of(&pz, &seg.z)? };
                let pddot = Vec2 { x: accel_of(&pdot.x, &seg.x)?, z: accel_of(&pdot.z, &seg.z)? };
                let tangent_dot = Vec2 { x: d(&pdot.x, ARC, &seg.x)?, z: d(&pdot.z, ARC, &seg.z)? };
                let p = Vec2 { x: px, z: pz };
                let pre = if segments.len() == 1 { String::new() } else { format!("segment {}: ", i + 1) };
                kinematics.push((format!("{pre}x'"), p.x.clone()));
                kinematics.push((format!("{pre}z'"), p.z.clone()));
                pieces.push(Piece { p, tangent: Vec2 { x: sx, z: sz }, pdot, pddot, tangent_dot, length: len });
            }
            (pieces, false)
        }
        Centreline::Tangent(loc) => {
            let phi = parse_checked(loc, "centreline tangent", &shape_allowed)?;
            check_shape(gait, &time, loc, &phi)?;
            let phi1 = d(&phi, ARC, loc)?;
            let affine = !uses_phase && d(&phi1, ARC, loc)?.is_zero();
            if affine {
                let (piece, bw) =
                    affine_tangent(&phi, &phi1, &a, &c, &length, loc, &rate_of, &accel_of, &mut kinematics)?;
                bandwidth = Some(bw);
                (vec![piece], true)
            } else {
                // the phase separated from the arc length: sin(s − k a) = sin s cos(k a) − ...
                let phi = symbols::expand_phase_trig(&phi);
                let phi1 = d(&phi, ARC, loc)?;
                let phi_tip = phi.replace(var(ARC).to_pattern()).with(length.to_pattern()).expand();
                let deriv = |e: &Atom, x: &str| d(e, x, loc);
                let tangent = Tangent { phi: &phi, phi1: Some(&phi1), phi_tip, deriv: &deriv };
                let (piece, tail, bw) = nested_tangent(&tangent, &sources, &c, &length, loc, &mut kinematics)?;
                bandwidth = bw;
                nested = Some(tail);
                (vec![piece], true)
            }
        }
        Centreline::Tabulated => {
            let loc = &gait.length;
            let [phi, phis, phiss, phi_tip] = TABULATED.map(var);
            // d/ds through the table: φ → ∂φ/∂s → ∂²φ/∂s² (nothing differentiates further)
            let deriv = |e: &Atom, x: &str| -> Result<Atom, CodegenError> {
                let mut out = d(e, x, loc)?;
                if x == PHASE {
                    out += d(e, TABULATED[0], loc)? * &phis + d(e, TABULATED[1], loc)? * &phiss;
                    if !d(e, TABULATED[2], loc)?.is_zero() {
                        return Err(CodegenError::at(loc, "internal: a third phase derivative of a tabulated angle"));
                    }
                }
                Ok(out.expand())
            };
            let tangent = Tangent { phi: &phi, phi1: None, phi_tip, deriv: &deriv };
            let (piece, mut tail, _) = nested_tangent(&tangent, &sources, &c, &length, loc, &mut kinematics)?;
            tail.tabulated = true;
            nested = Some(tail);
            (vec![piece], true)
        }
    };

    let w1 = var(TURN);
    let v = var(SPEED);
    let two = Atom::num(2);
    // per piece: (force density, force tip, moment density, moment tip)
    let integrands = |pc: &Piece| {
        let (p, tangent, pdot) = (&pc.p, &pc.tangent, &pc.pdot);
        let n = Vec2 { x: tangent.z.clone(), z: -&tangent.x };
        // w = <V, n>, u = <V, -s>, V = ṗ + w1 J p + v e_z, J p = (-p_z, p_x)
        let jp = Vec2 { x: -&p.z, z: p.x.clone() };
        let w = dot(pdot, &n) + &w1 * dot(&jp, &n) + &v * &n.z;
        let u = -(dot(pdot, tangent) + &w1 * dot(&jp, tangent) + &v * &tangent.z);
        let force_density = -(&two * &w1 * &w * &n.x);
        let force_tip = -(&w * &w * &tangent.z) + &two * &u * &w * &tangent.x;
        let moment_density = &two * &w * cross(pdot, &n) - &two * &w1 * &w * dot(p, &n);
        let moment_tip = -(&w * &w * cross(p, tangent)) - &two * &u * &w * cross(p, &n);
        (force_density, force_tip, moment_density, moment_tip)
    };
    let per_piece: Vec<_> = pieces.iter().map(integrands).collect();
    // the instantaneous force, moment and lateral force (×2/m), nothing averaged,
    // of a body that may also slip sideways (velocity u along x′):
    // f = −m (∂t(w n) + w1 J (w n)), ∂t(w n) = ẇ n + w ṅ,
    // ẇ = <p̈ + ẇ1 J p + w1 J ṗ + u̇ e_x + v̇ e_z, n> + <V, ṅ>, V = ṗ + w1 J p + u e_x + v e_z;
    // at the tip (eq. 2) (2/m) F_L = −w² t − 2 u_t w n with u_t = −<V, t>
    let w1dot = var(TURN_RATE);
    let vdot = var(SPEED_RATE);
    let slip = var(SLIP);
    let slipdot = var(SLIP_RATE);
    let instant = |pc: &Piece| {
        let (p, tangent, pdot, pddot) = (&pc.p, &pc.tangent, &pc.pdot, &pc.pddot);
        let n = Vec2 { x: tangent.z.clone(), z: -&tangent.x };
        let ndot = Vec2 { x: pc.tangent_dot.z.clone(), z: -&pc.tangent_dot.x };
        let jp = Vec2 { x: -&p.z, z: p.x.clone() };
        let jpdot = Vec2 { x: -&pdot.z, z: pdot.x.clone() };
        let velocity = Vec2 { x: &pdot.x + &w1 * &jp.x + &slip, z: &pdot.z + &w1 * &jp.z + &v };
        let w = dot(&velocity, &n);
        let ut = -dot(&velocity, tangent);
        let wdot = dot(pddot, &n)
            + &w1dot * dot(&jp, &n)
            + &w1 * dot(&jpdot, &n)
            + &vdot * &n.z
            + &slipdot * &n.x
            + dot(&velocity, &ndot);
        let force_density = -(&two * (&wdot * &n.z + &w * &ndot.z + &w1 * &w * &n.x));
        let moment_density = -(&two * (&wdot * cross(p, &n) + &w * cross(p, &ndot) + &w1 * &w * dot(p, &n)));
        let lateral_density = -(&two * (&wdot * &n.x + &w * &ndot.x - &w1 * &w * &n.z));
        let force_tip = -(&w * &w * &tangent.z) - &two * &ut * &w * &n.z;
        let moment_tip = -(&w * &w * cross(p, tangent)) - &two * &ut * &w * cross(p, &n);
        let lateral_tip = -(&w * &w * &tangent.x) - &two * &ut * &w * &n.x;
        [(force_density, force_tip), (moment_density, moment_tip), (lateral_density, lateral_tip)]
    };
    let instant_per_piece: Vec<_> = pieces.iter().map(instant).collect();
    // the averaged integrands of a body that may slip sideways: as the paper's, with
    // V = ṗ + w1 J p + u e_x + v e_z, and the lateral force
    // <f_x> = −m <∂t(w n_x) − w1 w n_z> = m w1 <w n_z> (the derivative averages out)
    let planar_integrands = |pc: &Piece| {
        let (p, tangent, pdot) = (&pc.p, &pc.tangent, &pc.pdot);
        let n = Vec2 { x: tangent.z.clone(), z: -&tangent.x };
        let jp = Vec2 { x: -&p.z, z: p.x.clone() };
        let velocity = Vec2 { x: &pdot.x + &w1 * &jp.x + &slip, z: &pdot.z + &w1 * &jp.z + &v };
        let w = dot(&velocity, &n);
        let ut = -dot(&velocity, tangent);
        let force_density = -(&two * &w1 * &w * &n.x);
        let force_tip = -(&w * &w * &tangent.z) - &two * &ut * &w * &n.z;
        let moment_density = &two * &w * cross(pdot, &n) - &two * &w1 * &w * dot(p, &n);
        let moment_tip = -(&w * &w * cross(p, tangent)) - &two * &ut * &w * cross(p, &n);
        let lateral_density = &two * &w1 * &w * &n.z;
        let lateral_tip = -(&w * &w * &tangent.x) - &two * &ut * &w * &n.x;
        [(force_density, force_tip), (moment_density, moment_tip), (lateral_density, lateral_tip)]
    };
    let planar_per_piece: Vec<_> = pieces.iter().map(planar_integrands).collect();

    // h(q) q̇ averages to zero for a time function q (∮ h dq over its closed path),
    // not for the phase: ∫ h(s) ṡ dt = ∫_0^{2π} h(s) ds
    let single = sources.len() == 1 && sources[0].name != PHASE;
    let dots: Vec<String> = sources.iter().map(|s| s.rate.clone()).collect();
    let finish = |e: &Atom| -> Atom {
        let r = reduce_trig(e);
        if single {
            drop_total_derivatives(&r, &dots[0])
        } else {
            r
        }
    };
    // the tip terms of a nested tail: the node symbols at a = L
    let to_tip = |e: &Atom| -> Atom {
        match &nested {
            None => e.replace(a.to_pattern()).with(pieces[pieces.len() - 1].length.to_pattern()),
            Some(tail) => {
                let mut out = e.clone();
                let names = tail.integrals.iter().map(|(n, _)| n.clone()).chain(["tail_sin".into(), "tail_cos".into()]);
                for name in names {
                    out = out.replace(var(&name).to_pattern()).with(var(&format!("{name}_tip")).to_pattern());
                }
                out
            }
        }
    };

    let rho = var("rho");
    let m = var("m");
    let mut force = Vec::new();
    let mut moment = Vec::new();
    let last = pieces.len() - 1;
    for (eq, out, constant_at) in [(0usize, &mut force, 5usize), (1usize, &mut moment, 1usize)] {
        let tip = if eq == 0 { &per_piece[last].1 } else { &per_piece[last].3 };
        let tip_c = by_monomial(&tip.expand());
        let dens_c: Vec<Vec<Atom>> =
            per_piece.iter().map(|ig| by_monomial(&(if eq == 0 { &ig.0 } else { &ig.2 }).expand())).collect();
        for k in 0..6 {
            let mut pointwise = finish(&to_tip(&tip_c[k]).expand());
            let mut density = Atom::num(0);
            for (pc, dc) in pieces.iter().zip(&dens_c) {
                let d = finish(&dc[k]);
                if !needs_gauss && is_polynomial_in_arc(&d) {
                    // closed-form a-integral of a polynomial in a
                    pointwise = finish(&(pointwise + integrate_polynomial(&d, &pc.length)?).expand());
                } else if pieces.len() == 1 {
                    density = d;
                } else {
                    return Err(CodegenError::at(
                        &gait.length,
                        "a piecewise centreline must be polynomial in `a` on every segment (its integrals are done in closed form)",
                    ));
                }
            }
            let constant = if k == constant_at {
                if constant_at == 5 {
                    -(var("Cd") * &rho * var("S")) / &m
                } else {
                    -(&two * var("gamma")) / &m
                }
            } else {
                Atom::num(0)
            };
            out.push(Coefficient { density, pointwise, constant });
        }
    }
    // the instantaneous coefficients: the densities and tip terms above, no exact
    // derivative dropped, no drag or damping
    let mut instant_force = Vec::new();
    let mut instant_moment = Vec::new();
    let mut instant_lateral = Vec::new();
    for (eq, out) in [(0usize, &mut instant_force), (1usize, &mut instant_moment), (2usize, &mut instant_lateral)] {
        let tip_c = by_instant_monomial(&instant_per_piece[last][eq].1.expand());
        let dens_c: Vec<Vec<Atom>> =
            instant_per_piece.iter().map(|ig| by_instant_monomial(&ig[eq].0.expand())).collect();
        for k in 0..INSTANT_MONOMIALS.len() {
            let mut pointwise = reduce_trig(&to_tip(&tip_c[k]).expand());
            let mut density = Atom::num(0);
            for (pc, dc) in pieces.iter().zip(&dens_c) {
                let d = reduce_trig(&dc[k]);
                if !needs_gauss && is_polynomial_in_arc(&d) {
                    pointwise = reduce_trig(&(pointwise + integrate_polynomial(&d, &pc.length)?).expand());
                } else if pieces.len() == 1 {
                    density = d;
                } else {
                    return Err(CodegenError::at(
                        &gait.length,
                        "a piecewise centreline must be polynomial in `a` on every segment (its integrals are done in closed form)",
                    ));
                }
            }
            out.push(Coefficient { density, pointwise, constant: Atom::num(0) });
        }
    }

    // the planar averages: the averaged integrands with sideslip by monomial, exact
    // derivatives dropped as for the 12; then the mean added mass, from the
    // instantaneous coefficients of the accelerations (geometry alone: nothing to drop)
    let mut planar = Vec::new();
    for eq in 0..3 {
        let tip_c = by_planar_monomial(&planar_per_piece[last][eq].1.expand());
        let dens_c: Vec<Vec<Atom>> = planar_per_piece.iter().map(|ig| by_planar_monomial(&ig[eq].0.expand())).collect();
        for k in 0..PLANAR_MONOMIALS.len() {
            let mut pointwise = finish(&to_tip(&tip_c[k]).expand());
            let mut density = Atom::num(0);
            for (pc, dc) in pieces.iter().zip(&dens_c) {
                let d = finish(&dc[k]);
                if !needs_gauss && is_polynomial_in_arc(&d) {
                    pointwise = finish(&(pointwise + integrate_polynomial(&d, &pc.length)?).expand());
                } else if pieces.len() == 1 {
                    density = d;
                } else {
                    return Err(CodegenError::at(
                        &gait.length,
                        "a piecewise centreline must be polynomial in `a` on every segment (its integrals are done in closed form)",
                    ));
                }
            }
            planar.push(Coefficient { density, pointwise, constant: Atom::num(0) });
        }
    }
    for group in [&instant_force, &instant_moment, &instant_lateral] {
        // u̇, v̇, ẇ1: slots 12, 6, 7 of INSTANT_MONOMIALS
        for k in [12, 6, 7] {
            planar.push(group[k].clone());
        }
    }

    // Quarter-period symmetry: if every time function depends on s only through
    // sin s (and no centreline expression on s itself), then s → π − s leaves
    // them unchanged and reverses every rate, so a term of odd total degree in the
    // rates is odd under the reflection and averages to zero exactly; it is
    // dropped, and the even rest is folded.
    let time_symmetric = !uses_phase
        && time.iter().all(|t| symbols::only_through_sin(t.value.as_view(), PHASE))
        && force
            .iter()
            .chain(moment.iter())
            .chain(planar.iter())
            .all(|c| rate_parity_known(&c.pointwise, &dots) && rate_parity_known(&c.density, &dots));
    if time_symmetric {
        for c in force.iter_mut().chain(moment.iter_mut()).chain(planar.iter_mut()) {
            c.pointwise = drop_odd_in_rates(&c.pointwise, &dots);
            c.density = drop_odd_in_rates(&c.density, &dots);
        }
    }

    let needs_gauss = force.iter().chain(moment.iter()).chain(planar.iter()).any(|c| !c.density.is_zero());
    // a nested tail keeps only the integrals the coefficients use
    let prune = |tail: &NestedTail, coefs: &[&Coefficient]| {
        let used = |name: &str| {
            coefs.iter().any(|c| {
                symbols::mentions(c.density.as_view(), name)
                    || symbols::mentions(c.pointwise.as_view(), &format!("{name}_tip"))
            })
        };
        let mut t = tail.clone();
        t.integrals.retain(|(n, _)| used(n));
        t
    };
    let instant_nested = nested.as_ref().map(|t| {
        prune(t, &instant_force.iter().chain(instant_moment.iter()).chain(instant_lateral.iter()).collect::<Vec<_>>())
    });
    let planar_nested = nested.as_ref().map(|t| prune(t, &planar.iter().collect::<Vec<_>>()));
    let nested = nested.as_ref().map(|t| prune(t, &force.iter().chain(moment.iter()).collect::<Vec<_>>()));

    Ok(Derivation {
        length,
        time,
        needs_gauss,
        force,
        moment,
        kinematics,
        dropped_total_derivatives: single,
        time_symmetric,
        bandwidth,
        sources,
        nested,
        instant_force,
        instant_moment,
        instant_lateral,
        instant_nested,
        planar,
        planar_nested,
    })
}

/// The time derivative of a centreline expression (the chain rule over the rate
/// sources), with the expression's location for errors.
type RateOf<'a> = dyn Fn(&Atom, &crate::error::Located<String>) -> Result<Atom, CodegenError> + 'a;

/// The closed-form path of an affine tangent `φ = φ0 + φ1·a`, through the stable
/// moments `C0, S0, C1, S1` of `x = φ1·a`.
#[allow(clippy::too_many_arguments)]
fn affine_tangent(
    phi: &Atom,
    phi1: &Atom,
    a: &Atom,
    c: &Atom,
    length: &Atom,
    loc: &crate::error::Located<String>,
    rate_of: &RateOf<'_>,
    accel_of: &RateOf<'_>,
    kinematics: &mut Vec<(String, Atom)>,
) -> Result<(Piece, Bandwidth), CodegenError> {
    let phi0 = phi.replace(a.to_pattern()).with(Atom::num(0).to_pattern()).expand();
    let xarg = (phi1 * a).expand();
    let f = |n: &str| call(n, &xarg);
    let (sin0, cos0) = if phi0.is_zero() { (Atom::num(0), Atom::num(1)) } else { (phi0.sin(), phi0.cos()) };
    let (chs, chc) = (f("chsin"), f("chcos"));
    let (c0, s0, c1, s1) = (f("chc0"), f("chs0"), f("chc1"), f("chs1"));
    // s = (sin(phi0 + X), -cos(phi0 + X)), X = phi1*a
    let sx = (&sin0 * &chc + &cos0 * &chs).expand();
    let sz = (-(&cos0 * &chc - &sin0 * &chs)).expand();
    // p = (0,-c) + ∫_0^a s da' = (0,-c) + a (sin phi0 C0 + cos phi0 S0, -(cos phi0 C0 - sin phi0 S0))
    let k0c = &cos0 * &c0 - &sin0 * &s0;
    let k0s = &sin0 * &c0 + &cos0 * &s0;
    let k1c = &cos0 * &c1 - &sin0 * &s1;
    let k1s = &sin0 * &c1 + &cos0 * &s1;
    let px = (a * &k0s).expand();
    let pz = (-c - a * &k0c).expand();
    // ṗ = ∫_0^a (phi0dot + phi1dot a') (cos phi, sin phi) da'
    let phi0dot = rate_of(&phi0, loc)?;
    let phi1dot = rate_of(phi1, loc)?;
    let a2 = a * a;
    let pdx = (&phi0dot * a * &k0c + &phi1dot * &a2 * &k1c).expand();
    let pdz = (&phi0dot * a * &k0s + &phi1dot * &a2 * &k1s).expand();
    // p̈ = ∫_0^a [φ̈ (cos φ, sin φ) + φ̇² (−sin φ, cos φ)] da', φ̇ = φ0̇ + φ1̇ a', the
    // second moment through C2, S2
    let (c2, s2) = (f("chc2"), f("chs2"));
    let k2c = &cos0 * &c2 - &sin0 * &s2;
    let k2s = &sin0 * &c2 + &cos0 * &s2;
    let phi0ddot = accel_of(&phi0dot, loc)?;
    let phi1ddot = accel_of(&phi1dot, loc)?;
    let a3 = &a2 * a;
    let two = Atom::num(2);
    let sq0 = &phi0dot * &phi0dot;
    let cross01 = &two * &phi0dot * &phi1dot;
    let sq1 = &phi1dot * &phi1dot;
    let pddx = (&phi0ddot * a * &k0c + &phi1ddot * &a2 * &k1c
        - (&sq0 * a * &k0s + &cross01 * &a2 * &k1s + &sq1 * &a3 * &k2s))
        .expand();
    let pddz =
        (&phi0ddot * a * &k0s + &phi1ddot * &a2 * &k1s + (&sq0 * a * &k0c + &cross01 * &a2 * &k1c + &sq1 * &a3 * &k2c))
            .expand();
    // ṡ = φ̇ (cos φ, sin φ) = φ̇ (−s_z, s_x)
    let phidot = &phi0dot + &phi1dot * a;
    let tangent_dot = Vec2 { x: (-(&phidot * &sz)).expand(), z: (&phidot * &sx).expand() };
    let inv_omega0 = Atom::num(1) / var(symbols::OMEGA0);
    let bandwidth = Bandwidth::Affine {
        arc: (phi1 * length).expand(),
        time_base: (&phi0dot * &inv_omega0).expand(),
        time_tip: ((&phi0dot + &phi1dot * length) * &inv_omega0).expand(),
    };
    kinematics.push(("\\varphi".into(), phi.clone()));
    kinematics.push(("x'".into(), px.clone()));
    kinematics.push(("z'".into(), pz.clone()));
    kinematics.push(("\\dot x'".into(), pdx.clone()));
    kinematics.push(("\\dot z'".into(), pdz.clone()));
    let piece = Piece {
        p: Vec2 { x: px, z: pz },
        tangent: Vec2 { x: sx, z: sz },
        pdot: Vec2 { x: pdx, z: pdz },
        pddot: Vec2 { x: pddx, z: pddz },
        tangent_dot,
        length: length.clone(),
    };
    Ok((piece, bandwidth))
}

/// A tangent angle for [`nested_tangent`]: the angle, `∂φ/∂a` where it is an
/// expression (for the bandwidths), its value at the tip, and the derivative by a
/// source.
struct Tangent<'a> {
    phi: &'a Atom,
    phi1: Option<&'a Atom>,
    phi_tip: Atom,
    deriv: &'a dyn Fn(&Atom, &str) -> Result<Atom, CodegenError>,
}

/// The nested path of any other tangent: the integrands in the tail-node symbols
/// of [`NestedTail`].
fn nested_tangent(
    tangent: &Tangent<'_>,
    sources: &[Source],
    c: &Atom,
    length: &Atom,
    loc: &crate::error::Located<String>,
    kinematics: &mut Vec<(String, Atom)>,
) -> Result<(Piece, NestedTail, Option<Bandwidth>), CodegenError> {
    let (phi, deriv) = (tangent.phi, tangent.deriv);
    let node = |what: &str| var(&node_symbol(what, false));
    let (sin_phi, cos_phi) = (phi.sin(), phi.cos());
    let mut integrals = vec![("tail_ix".to_string(), sin_phi.clone()), ("tail_iz".to_string(), cos_phi.clone())];
    let mut with_g = Vec::new();
    let mut bw_sources = Vec::new();
    let (mut pdx, mut pdz) = (Atom::num(0), Atom::num(0));
    let (mut pddx, mut pddz) = (Atom::num(0), Atom::num(0));
    let mut phidot = Atom::num(0);
    for src in sources {
        let g = deriv(phi, &src.name)?;
        if g.is_zero() {
            continue;
        }
        let (ux, uz) = (format!("ux_{}", src.name), format!("uz_{}", src.name));
        integrals.push((node_symbol(&ux, false), (&g * &cos_phi).expand()));
        integrals.push((node_symbol(&uz, false), (&g * &sin_phi).expand()));
        pdx += var(&src.rate) * node(&ux);
        pdz += var(&src.rate) * node(&uz);
        if src.name != PHASE {
            pddx += var(&ddot_name(&src.name)) * node(&ux);
            pddz += var(&ddot_name(&src.name)) * node(&uz);
        }
        phidot += var(&src.rate) * &g;
        if tangent.phi1.is_some() {
            let dg = d(&g, ARC, loc)?;
            let ddg = d(&dg, ARC, loc)?;
            bw_sources.push((dg, ddg));
        }
        with_g.push((src.clone(), g));
    }
    // p̈ = Σ_r r̈ U^(r) + Σ_{r,r'} ṙ ṙ' V^(r r'), V^(r r') = ∫ (∂²φ/∂r∂r' (cos, sin) + ∂φ/∂r ∂φ/∂r' (−sin, cos)):
    // the second-order integrals, used only by the instantaneous force
    for (i, (ri, gi)) in with_g.iter().enumerate() {
        for (rj, gj) in with_g.iter().skip(i) {
            let h = deriv(gi, &rj.name)?;
            let prod = gi * gj;
            let (vx, vz) = (format!("vx_{}_{}", ri.name, rj.name), format!("vz_{}_{}", ri.name, rj.name));
            integrals.push((node_symbol(&vx, false), (&h * &cos_phi - &prod * &sin_phi).expand()));
            integrals.push((node_symbol(&vz, false), (&h * &sin_phi + &prod * &cos_phi).expand()));
            let weight = if ri.name == rj.name { Atom::num(1) } else { Atom::num(2) };
            pddx += &weight * var(&ri.rate) * var(&rj.rate) * node(&vx);
            pddz += &weight * var(&ri.rate) * var(&rj.rate) * node(&vz);
        }
    }
    let piece = Piece {
        p: Vec2 { x: node("ix"), z: -c - node("iz") },
        tangent: Vec2 { x: node("sin"), z: -node("cos") },
        pdot: Vec2 { x: pdx, z: pdz },
        pddot: Vec2 { x: pddx.expand(), z: pddz.expand() },
        // ṡ = φ̇ (cos φ, sin φ), φ̇ at the node kept as its own symbol
        tangent_dot: Vec2 { x: (node("phidot") * node("cos")).expand(), z: (node("phidot") * node("sin")).expand() },
        length: length.clone(),
    };
    let inv_omega0 = Atom::num(1) / var(symbols::OMEGA0);
    let mut time_rate = Atom::num(0);
    for (src, g) in &with_g {
        time_rate += g * var(&src.rate);
    }
    let bandwidth = tangent.phi1.map(|phi1| Bandwidth::Nested {
        time: (time_rate * inv_omega0).expand(),
        arc: phi1.clone(),
        sources: bw_sources,
    });
    let phi_tip = tangent.phi_tip.clone();
    kinematics.push(("\\varphi".into(), phi.clone()));
    for (src, g) in &with_g {
        kinematics
            .push((format!("\\partial\\varphi/\\partial {}", crate::symbols::symbol_latex(&src.name, &[])), g.clone()));
    }
    let tail =
        NestedTail { phi: phi.clone(), phi_tip, phidot: phidot.expand(), sources: with_g, integrals, tabulated: false };
    Ok((piece, tail, bandwidth))
}

/// Checks of a centreline expression beyond its symbols: no division by a
/// parameter whose declared range includes zero (or by `a`, zero at the tail's
/// base), and periodic in time where it uses the phase `s`.
fn check_shape(
    gait: &Gait,
    time: &[TimeFunction],
    loc: &crate::error::Located<String>,
    e: &Atom,
) -> Result<(), CodegenError> {
    if let Some(name) = divisor_through_zero(e.as_view(), gait) {
        let why = match gait.parameters.iter().find(|p| p.name == name) {
            Some(p) => format!("whose declared range [{}, {}] includes zero", p.min, p.max),
            None => "which is zero at the tail's base".to_string(),
        };
        return Err(CodegenError::at(
            loc,
            format!(
                "centreline: division by `{name}`, {why} (write the expression in a form that stays finite, \
                 e.g. with sinc(x) = sin(x)/x, or narrow the range)"
            ),
        ));
    }
    if symbols::mentions(e.as_view(), PHASE) {
        check_periodic(gait, "centreline", loc, e, time, &[0.0, 0.037, 0.1])?;
    }
    Ok(())
}

/// A symbol that a negative power divides by and that can be zero: `a`, or a
/// parameter whose range includes zero.
fn divisor_through_zero(v: symbolica::atom::AtomView<'_>, gait: &Gait) -> Option<String> {
    use symbolica::atom::AtomView;
    let can_vanish =
        |name: &str| name == ARC || gait.parameters.iter().any(|p| p.name == name && p.min <= 0.0 && p.max >= 0.0);
    match v {
        AtomView::Num(_) | AtomView::Var(_) => None,
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            let negative = matches!(e, AtomView::Num(n) if matches!(n.get_coeff_view(),
                symbolica::coefficient::CoefficientView::Natural(k, _, 0, _) if k < 0));
            if negative {
                let mut names = Vec::new();
                collect_vars(b, &mut names);
                if let Some(n) = names.into_iter().find(|n| can_vanish(n)) {
                    return Some(n);
                }
            }
            divisor_through_zero(b, gait).or_else(|| divisor_through_zero(e, gait))
        }
        AtomView::Fun(f) => f.iter().find_map(|x| divisor_through_zero(x, gait)),
        AtomView::Mul(m) => m.iter().find_map(|x| divisor_through_zero(x, gait)),
        AtomView::Add(m) => m.iter().find_map(|x| divisor_through_zero(x, gait)),
    }
}

fn collect_vars(v: symbolica::atom::AtomView<'_>, out: &mut Vec<String>) {
    use symbolica::atom::AtomView;
    match v {
        AtomView::Num(_) => {}
        AtomView::Var(x) => out.push(x.get_symbol().get_stripped_name().to_string()),
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            collect_vars(b, out);
            collect_vars(e, out);
        }
        AtomView::Fun(f) => f.iter().for_each(|x| collect_vars(x, out)),
        AtomView::Mul(m) => m.iter().for_each(|x| collect_vars(x, out)),
        AtomView::Add(m) => m.iter().for_each(|x| collect_vars(x, out)),
    }
}

/// Total degree of a term in the rate symbols `dots`, if it is polynomial in them.
fn rate_degree(term: symbolica::atom::AtomView<'_>, dots: &[String]) -> Option<u32> {
    let mut degree = 0;
    for d in dots {
        degree += split_power(term, d)?.0;
    }
    Some(degree)
}

/// Whether an expanded integrand does not mention the phase directly and is
/// polynomial in the rates (so the parity of each term is known).
fn rate_parity_known(e: &Atom, dots: &[String]) -> bool {
    !symbols::mentions(e.as_view(), PHASE)
        && symbols::terms(e.as_view()).iter().all(|&t| rate_degree(t, dots).is_some())
}

/// The terms of even total degree in the rates.
fn drop_odd_in_rates(e: &Atom, dots: &[String]) -> Atom {
    let mut out = Atom::num(0);
    for term in symbols::terms(e.as_view()) {
        if rate_degree(term, dots).is_some_and(|k| k % 2 == 0) {
            out += term.to_owned();
        }
    }
    out
}

/// An expression of the phase `s` (a time function, or a centreline expression
/// using `s`) must have period 2π in `s`: checked at sample phases, at the default
/// parameter values and at every preset, with the time functions `time` evaluated
/// at the same phase and `a` at each of `arcs` (metres).
fn check_periodic(
    gait: &Gait,
    what: &str,
    loc: &crate::error::Located<String>,
    value: &Atom,
    time: &[TimeFunction],
    arcs: &[f64],
) -> Result<(), CodegenError> {
    let vectors = std::iter::once(gait.parameters.iter().map(|p| p.default).collect::<Vec<_>>())
        .chain(gait.presets.iter().map(|p| p.values.clone()));
    let arcs = if arcs.is_empty() { &[0.0][..] } else { arcs };
    for values in vectors {
        for &arc in arcs {
            for k in 0..7 {
                let s0 = 0.37 + 0.9 * k as f64;
                let at = |s: f64| {
                    let param = |n: &str| gait.parameters.iter().position(|p| p.name == n).map(|i| values[i]);
                    let base = |n: &str| {
                        if n == PHASE {
                            Some(s)
                        } else if n == ARC {
                            Some(arc)
                        } else {
                            param(n)
                        }
                    };
                    symbols::eval_f64(value.as_view(), &|n: &str| {
                        base(n).or_else(|| {
                            let t = time.iter().find(|t| t.name == n)?;
                            symbols::eval_f64(t.value.as_view(), &base)
                        })
                    })
                };
                let (Some(q0), Some(q1)) = (at(s0), at(s0 + std::f64::consts::TAU)) else {
                    return Err(CodegenError::at(loc, format!("{what} cannot be evaluated at s = {s0}")));
                };
                if !q0.is_finite() || (q1 - q0).abs() > 1e-9 * (1.0 + q0.abs()) {
                    return Err(CodegenError::at(
                        loc,
                        format!(
                            "{what} is not periodic with period 2*pi in s: {q0} at s = {s0}, {q1} one period later"
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Coefficients of `1, w1, w1², v, w1 v, v²` of an expanded polynomial in `(w1, v)`.
fn by_monomial(e: &Atom) -> Vec<Atom> {
    let mut out = vec![Atom::num(0); 6];
    for term in symbols::terms(e.as_view()) {
        let mut i = 0;
        let mut j = 0;
        let mut rest = Atom::num(1);
        for f in symbols::factors(term) {
            if let Some(k) = symbols::power_of(f, TURN) {
                i += k;
            } else if let Some(k) = symbols::power_of(f, SPEED) {
                j += k;
            } else {
                rest *= f.to_owned();
            }
        }
        let idx = match (i, j) {
            (0, 0) => 0,
            (1, 0) => 1,
            (2, 0) => 2,
            (0, 1) => 3,
            (1, 1) => 4,
            (0, 2) => 5,
            _ => unreachable!("the balance integrands are quadratic in (w1, v) by construction"),
        };
        out[idx] = &out[idx] + rest;
    }
    out
}

/// The monomials of the instantaneous force and moment, in the order of their
/// coefficients: the averaged model's six, the accelerations of a body without
/// sideslip, then what its lateral velocity `u` adds (the runtime's
/// `gait::INSTANT_MONOMIALS` names the same order; the generated code does not
/// depend on the names, only on the order, which the free-body test checks).
const INSTANT_MONOMIALS: [&str; 13] =
    ["1", "w1", "w1^2", "v", "w1*v", "v^2", "vdot", "w1dot", "u", "w1*u", "v*u", "u^2", "udot"];

/// Coefficients of [`INSTANT_MONOMIALS`] of an expanded expression quadratic in
/// `(w1, v, u)` and linear in the accelerations `(v̇, ẇ1, u̇)` (which appear only
/// alone).
fn by_instant_monomial(e: &Atom) -> Vec<Atom> {
    let mut out = vec![Atom::num(0); INSTANT_MONOMIALS.len()];
    for term in symbols::terms(e.as_view()) {
        let (mut i, mut j, mut k) = (0, 0, 0);
        let mut rate = None;
        let mut rest = Atom::num(1);
        for f in symbols::factors(term) {
            if let Some(p) = symbols::power_of(f, TURN) {
                i += p;
            } else if let Some(p) = symbols::power_of(f, SPEED) {
                j += p;
            } else if let Some(p) = symbols::power_of(f, SLIP) {
                k += p;
            } else if let Some(r) =
                [SPEED_RATE, TURN_RATE, SLIP_RATE].iter().position(|n| symbols::power_of(f, n) == Some(1))
            {
                assert!(rate.is_none(), "internal: the accelerations appear linearly");
                rate = Some(r);
            } else {
                rest *= f.to_owned();
            }
        }
        let idx = match (rate, i, j, k) {
            (None, 0, 0, 0) => 0,
            (None, 1, 0, 0) => 1,
            (None, 2, 0, 0) => 2,
            (None, 0, 1, 0) => 3,
            (None, 1, 1, 0) => 4,
            (None, 0, 2, 0) => 5,
            (Some(0), 0, 0, 0) => 6,
            (Some(1), 0, 0, 0) => 7,
            (None, 0, 0, 1) => 8,
            (None, 1, 0, 1) => 9,
            (None, 0, 1, 1) => 10,
            (None, 0, 0, 2) => 11,
            (Some(2), 0, 0, 0) => 12,
            _ => unreachable!(
                "the instantaneous force is quadratic in (w1, v, u), the accelerations alone, by construction"
            ),
        };
        out[idx] = &out[idx] + rest;
    }
    out
}

/// The monomials of the planar body's averaged balances, in the order of their
/// coefficients (the runtime's `gait::PLANAR_MONOMIALS` names the same order): the
/// paper's six, then what the lateral velocity `u` adds.
pub const PLANAR_MONOMIALS: [&str; 10] = ["1", "w1", "w1^2", "v", "w1*v", "v^2", "u", "w1*u", "v*u", "u^2"];

/// Coefficients of [`PLANAR_MONOMIALS`] of an expanded polynomial in `(w1, v, u)`
/// of degree at most two.
fn by_planar_monomial(e: &Atom) -> Vec<Atom> {
    let mut out = vec![Atom::num(0); PLANAR_MONOMIALS.len()];
    for term in symbols::terms(e.as_view()) {
        let (mut i, mut j, mut k) = (0, 0, 0);
        let mut rest = Atom::num(1);
        for f in symbols::factors(term) {
            if let Some(p) = symbols::power_of(f, TURN) {
                i += p;
            } else if let Some(p) = symbols::power_of(f, SPEED) {
                j += p;
            } else if let Some(p) = symbols::power_of(f, SLIP) {
                k += p;
            } else {
                rest *= f.to_owned();
            }
        }
        let idx = match (i, j, k) {
            (0, 0, 0) => 0,
            (1, 0, 0) => 1,
            (2, 0, 0) => 2,
            (0, 1, 0) => 3,
            (1, 1, 0) => 4,
            (0, 2, 0) => 5,
            (0, 0, 1) => 6,
            (1, 0, 1) => 7,
            (0, 1, 1) => 8,
            (0, 0, 2) => 9,
            _ => unreachable!("the planar balance integrands are quadratic in (w1, v, u) by construction"),
        };
        out[idx] = &out[idx] + rest;
    }
    out
}

/// Drop the terms that are linear in the single time-function rate `qdot`:
/// `h(q) q̇ = d/dt H(q)` averages to zero over a period.
fn drop_total_derivatives(e: &Atom, qdot: &str) -> Atom {
    let mut out = Atom::num(0);
    for term in symbols::terms(e.as_view()) {
        match split_power(term, qdot) {
            Some((1, _)) => {}
            _ => out += term.to_owned(),
        }
    }
    out
}

/// `∫_0^L e da` for an expanded polynomial in `a`.
fn integrate_polynomial(e: &Atom, length: &Atom) -> Result<Atom, CodegenError> {
    let mut out = Atom::num(0);
    for term in symbols::terms(e.as_view()) {
        let (k, rest) = split_power(term, ARC).ok_or_else(|| CodegenError::Gait {
            file: Default::default(),
            line: None,
            message: format!("internal: term `{term}` is not polynomial in a"),
        })?;
        out += rest * length.pow(Atom::num(k as i64 + 1)) / Atom::num(k as i64 + 1);
    }
    Ok(out)
}

/// Whether every term of the expanded expression is polynomial in `a`.
pub fn is_polynomial_in_arc(e: &Atom) -> bool {
    symbols::terms(e.as_view()).iter().all(|t| split_power(*t, ARC).is_some())
}
