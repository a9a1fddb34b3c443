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
use crate::symbols::{self, call, dot_name, parse_checked, reduce_trig, split_power, var, ARC, PHASE, SPEED, TURN};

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
}

/// Bandwidths of a tangent-angle tail `φ(a, s) = φ0(s) + φ1(s)·a`, which size
/// the quadrature rules at run time.
#[derive(Debug, Clone)]
pub struct Bandwidth {
    /// `φ1·L`: the angle turned along the tail (its largest modulus over a beat sizes the tail rule).
    pub arc: Atom,
    /// `∂φ/∂s` at the tail's base, `φ0̇/ω0` (with the tip value, sizes the time rule).
    pub time_base: Atom,
    /// `∂φ/∂s` at the tip, `(φ0̇ + φ1̇·L)/ω0`.
    pub time_tip: Atom,
}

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
    /// Whether exact time derivatives were dropped (single time function).
    pub dropped_total_derivatives: bool,
    /// Whether every time integrand is symmetric about the quarter period,
    /// `f(π − s) = f(s)`: the time functions depend on `s` only through `sin s`,
    /// so their rates change sign under `s → π − s`; the terms of odd total degree
    /// in the rates average to zero and are dropped, and the time rule is folded
    /// onto half a period.
    pub time_symmetric: bool,
    /// Bandwidths for size-adaptive rules (tangent-angle tails only).
    pub bandwidth: Option<Bandwidth>,
}

struct Vec2 {
    x: Atom,
    z: Atom,
}

/// A smooth piece of the centreline: position, unit tangent, velocity, length.
struct Piece {
    p: Vec2,
    tangent: Vec2,
    pdot: Vec2,
    length: Atom,
}

fn dot(p: &Vec2, q: &Vec2) -> Atom {
    &p.x * &q.x + &p.z * &q.z
}

fn cross(p: &Vec2, q: &Vec2) -> Atom {
    &p.x * &q.z - &p.z * &q.x
}

/// Run the derivation for a validated gait.
pub fn derive(gait: &Gait) -> Result<Derivation, CodegenError> {
    let params: BTreeSet<String> = gait.parameters.iter().map(|p| p.name.clone()).collect();

    // Time functions of the phase s.
    let mut time_allowed = params.clone();
    time_allowed.insert(PHASE.into());
    let omega0 = var(symbols::OMEGA0);
    let s = var(PHASE).get_symbol().expect("symbol");
    let mut time = Vec::new();
    for (name, loc) in &gait.time {
        let value = parse_checked(loc, &format!("time function `{name}`"), &time_allowed)?;
        check_periodic(gait, name, loc, &value)?;
        let rate = (&omega0 * value.derivative(s)).expand();
        time.push(TimeFunction { name: name.clone(), value, rate });
    }
    for t in &time {
        if params.contains(&dot_name(&t.name)) || gait.time.iter().any(|(n, _)| *n == dot_name(&t.name)) {
            return Err(CodegenError::at(
                &gait.length,
                format!("the name `{}` is reserved for the rate of `{}`", dot_name(&t.name), t.name),
            ));
        }
    }

    let length = parse_checked(&gait.length, "centreline length", &params)?;

    let mut shape_allowed = params.clone();
    shape_allowed.insert(ARC.into());
    for t in &time {
        shape_allowed.insert(t.name.clone());
    }

    let a = var(ARC);
    let a_sym = a.get_symbol().expect("symbol");
    let c = var("c");
    let rate_of = |e: &Atom| -> Atom {
        // chain rule through the time functions: d/dt e(q(t)) = sum_q de/dq q̇
        let mut out = Atom::num(0);
        for t in &time {
            let q = var(&t.name).get_symbol().expect("symbol");
            out += e.derivative(q) * var(&dot_name(&t.name));
        }
        out
    };

    let mut kinematics = Vec::new();
    let mut bandwidth = None;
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
                let sx = px.derivative(a_sym);
                let sz = pz.derivative(a_sym);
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
                let p = Vec2 { x: px, z: pz };
                let pdot = Vec2 { x: rate_of(&p.x), z: rate_of(&p.z) };
                let pre = if segments.len() == 1 { String::new() } else { format!("segment {}: ", i + 1) };
                kinematics.push((format!("{pre}x'"), p.x.clone()));
                kinematics.push((format!("{pre}z'"), p.z.clone()));
                pieces.push(Piece { p, tangent: Vec2 { x: sx, z: sz }, pdot, length: len });
            }
            (pieces, false)
        }
        Centreline::Tangent(loc) => {
            let phi = parse_checked(loc, "centreline tangent", &shape_allowed)?;
            let phi1 = phi.derivative(a_sym).expand();
            if !phi1.derivative(a_sym).expand().is_zero() {
                return Err(CodegenError::at(
                    loc,
                    "centreline tangent: the tangent angle must be affine in `a` (phi0(t) + phi1(t)*a); \
                     for other shapes give the centreline in closed form",
                ));
            }
            let phi0 = phi.replace(a.to_pattern()).with(Atom::num(0).to_pattern()).expand();
            let xarg = (&phi1 * &a).expand();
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
            let px = (&a * &k0s).expand();
            let pz = (-&c - &a * &k0c).expand();
            // ṗ = ∫_0^a (phi0dot + phi1dot a') (cos phi, sin phi) da'
            let phi0dot = rate_of(&phi0);
            let phi1dot = rate_of(&phi1);
            let a2 = &a * &a;
            let pdx = (&phi0dot * &a * &k0c + &phi1dot * &a2 * &k1c).expand();
            let pdz = (&phi0dot * &a * &k0s + &phi1dot * &a2 * &k1s).expand();
            let inv_omega0 = Atom::num(1) / var(symbols::OMEGA0);
            bandwidth = Some(Bandwidth {
                arc: (&phi1 * &length).expand(),
                time_base: (&phi0dot * &inv_omega0).expand(),
                time_tip: ((&phi0dot + &phi1dot * &length) * &inv_omega0).expand(),
            });
            kinematics.push(("\\varphi".into(), phi.clone()));
            kinematics.push(("x'".into(), px.clone()));
            kinematics.push(("z'".into(), pz.clone()));
            kinematics.push(("\\dot x'".into(), pdx.clone()));
            kinematics.push(("\\dot z'".into(), pdz.clone()));
            (
                vec![Piece {
                    p: Vec2 { x: px, z: pz },
                    tangent: Vec2 { x: sx, z: sz },
                    pdot: Vec2 { x: pdx, z: pdz },
                    length: length.clone(),
                }],
                true,
            )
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

    let single = time.len() == 1;
    let dots: Vec<String> = time.iter().map(|t| dot_name(&t.name)).collect();
    let finish = |e: &Atom| -> Atom {
        let r = reduce_trig(e);
        if single {
            drop_total_derivatives(&r, &dots[0])
        } else {
            r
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
            let tip_at_l = tip_c[k].replace(a.to_pattern()).with(pieces[last].length.to_pattern());
            let mut pointwise = finish(&tip_at_l.expand());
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
    // Quarter-period symmetry: if every time function depends on s only through
    // sin s, then s → π − s leaves them unchanged and reverses every rate, so a
    // term of odd total degree in the rates is odd under the reflection and
    // averages to zero exactly; it is dropped, and the even rest is folded.
    let time_symmetric = time.iter().all(|t| symbols::only_through_sin(t.value.as_view(), PHASE))
        && force
            .iter()
            .chain(moment.iter())
            .all(|c| rate_parity_known(&c.pointwise, &dots) && rate_parity_known(&c.density, &dots));
    if time_symmetric {
        for c in force.iter_mut().chain(moment.iter_mut()) {
            c.pointwise = drop_odd_in_rates(&c.pointwise, &dots);
            c.density = drop_odd_in_rates(&c.density, &dots);
        }
    }

    let needs_gauss = force.iter().chain(moment.iter()).any(|c| !c.density.is_zero());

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
    })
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

/// A time function must have period 2π in the phase `s`: checked at sample
/// phases, at the default parameter values and at every preset.
fn check_periodic(
    gait: &Gait,
    name: &str,
    loc: &crate::error::Located<String>,
    value: &Atom,
) -> Result<(), CodegenError> {
    let vectors = std::iter::once(gait.parameters.iter().map(|p| p.default).collect::<Vec<_>>())
        .chain(gait.presets.iter().map(|p| p.values.clone()));
    for values in vectors {
        for k in 0..7 {
            let s0 = 0.37 + 0.9 * k as f64;
            let at = |s: f64| {
                symbols::eval_f64(value.as_view(), &|n: &str| {
                    if n == PHASE {
                        Some(s)
                    } else {
                        gait.parameters.iter().position(|p| p.name == n).map(|i| values[i])
                    }
                })
            };
            let (Some(q0), Some(q1)) = (at(s0), at(s0 + std::f64::consts::TAU)) else {
                return Err(CodegenError::at(loc, format!("time function `{name}` cannot be evaluated at s = {s0}")));
            };
            if !q0.is_finite() || (q1 - q0).abs() > 1e-9 * (1.0 + q0.abs()) {
                return Err(CodegenError::at(
                    loc,
                    format!("time function `{name}` is not periodic with period 2*pi in s: {q0} at s = {s0}, {q1} one period later"),
                ));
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
