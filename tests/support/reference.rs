//! An independent numerical path to the balance coefficients, straight from
//! eqs. 1–14 of Tan et al. in the *inertial* frame. It shares nothing with the
//! generator: kinematics are written out by hand here, derivatives are exact
//! (nested jets over (a, t) and over (ω1, v)), quadrature rules come from
//! nalgebra's symmetric eigensolver (Golub–Welsch), and the tangent-angle tails
//! are integrated numerically from their tangent (no closed forms, no 1/κ).
//!
//! The balance functions are evaluated as second-order jets in (ω1, v) at a
//! base point (ω1*, 0); since they are exactly quadratic, value, gradient and
//! Hessian give all six monomial coefficients.

#![allow(dead_code)]

use std::f64::consts::PI;

use fishturn::jet::{Jet, Scalar};

type In = Jet<f64>;
type Out = Jet<In>;

/// Body and water parameters (SI).
#[derive(Debug, Clone, Copy)]
pub struct Body {
    pub b: f64,
    pub c: f64,
    pub cd: f64,
    pub rho: f64,
    pub s: f64,
    pub gamma: f64,
    pub f: f64,
}

/// Tail kinematics, written independently of the gait files.
#[derive(Debug, Clone, Copy)]
pub enum Tail {
    /// Rigid tail of length `l`, θ(t) = θb + θ0 sin(ω0 t).
    Rigid { l: f64, theta_b: f64, theta_0: f64 },
    /// Uniform curvature κ(t) = κb + κ0 sin(ω0 t), tangent angle κ a.
    Curvature { l: f64, kappa_b: f64, kappa_0: f64 },
    /// Rigid tail with a second harmonic θ = θb + θ0 sin ω0t + θ2 sin(2ω0t + φ2).
    Harmonic { l: f64, theta_b: f64, theta_0: f64, theta_2: f64, phi_2: f64 },
    /// Tangent angle θ(t) + κ(t) a, θ = θb + θ0 sin ω0t, κ = κb + κ0 sin(ω0t + ψ).
    Composite { l: f64, theta_b: f64, theta_0: f64, kappa_b: f64, kappa_0: f64, psi: f64 },
    /// Two rigid links, angles θk = θk_b + θk_0 sin(ω0t + φk).
    TwoLink { l1: f64, l2: f64, link1: [f64; 3], link2: [f64; 3] },
    /// Any tangent angle `φ = phi(p, a, t, ω0)` (jets in a and t), integrated
    /// numerically from the tangent like the curvature tails.
    Angle { l: f64, phi: AngleFn, p: [f64; 6] },
}

/// A tangent angle `φ(a, t)` from parameters `p`, the arc length `a`, the time
/// `t` and `ω0`, as jets.
pub type AngleFn = fn(&[f64; 6], Out, Out, f64) -> Out;

/// The travelling curvature wave κ = κb + κ0 sin(ω0t − k a) integrated from the
/// base angle: `p = [θb, κb, κ0, k, ..]`. The wave's part
/// `κ0 (cos(s − kx) − cos s)/k` is taken as `κ0 ∫_0^x sin(s − k x') dx'` by a
/// 12-point Gauss rule where `|k x| < 1/2` (where the quotient would cancel) and
/// in closed form elsewhere.
pub fn wave_angle(p: &[f64; 6], x: Out, t: Out, w0: f64) -> Out {
    let (theta_b, kappa_b, kappa_0, wk) = (p[0], p[1], p[2], p[3]);
    let s = t.scale(In::cst(w0));
    let kx = wk * x.v.value();
    let travelling = if kx.abs() < 0.5 {
        let mut sum = k(0.0);
        for (xi, w) in golub_welsch(12) {
            let (sn, _) = (s - x.scale(In::cst(wk * xi))).sin_cos();
            sum = sum + sn.scale(In::cst(w));
        }
        x * sum
    } else {
        let (_, c1) = (s - x.scale(In::cst(wk))).sin_cos();
        let (_, c0) = s.sin_cos();
        (c1 - c0).scale(In::cst(1.0 / wk))
    };
    k(theta_b) + x.scale(In::cst(kappa_b)) + travelling.scale(In::cst(kappa_0))
}

/// The carangiform wave φ = θb + (αb + αt a/L) sin(ω0t − k a): `p = [θb, αb, αt, k, L, ..]`.
pub fn carangiform_angle(p: &[f64; 6], x: Out, t: Out, w0: f64) -> Out {
    let (theta_b, alpha_b, alpha_t, wk, l) = (p[0], p[1], p[2], p[3], p[4]);
    let (sn, _) = (t.scale(In::cst(w0)) - x.scale(In::cst(wk))).sin_cos();
    let amplitude = k(alpha_b) + x.scale(In::cst(alpha_t / l));
    k(theta_b) + amplitude * sn
}

impl Tail {
    fn length(&self) -> f64 {
        match *self {
            Tail::Rigid { l, .. }
            | Tail::Curvature { l, .. }
            | Tail::Harmonic { l, .. }
            | Tail::Composite { l, .. }
            | Tail::Angle { l, .. } => l,
            Tail::TwoLink { l1, l2, .. } => l1 + l2,
        }
    }

    /// Points where the centreline is not smooth (the a-quadrature is split there).
    fn joints(&self) -> Vec<f64> {
        match *self {
            Tail::TwoLink { l1, .. } => vec![l1],
            _ => vec![],
        }
    }
}

/// Quadrature sizes of the reference.
#[derive(Debug, Clone, Copy)]
pub struct Config {
    /// Time nodes over one period.
    pub nt: usize,
    /// Gauss nodes over the tail.
    pub na: usize,
    /// Gauss nodes for integrating the tangent (tangent-angle tails).
    pub ninner: usize,
    /// Base point ω1* of the jets (rad/s), nonzero so that R = v/ω1 is defined.
    pub w1: f64,
}

impl Default for Config {
    fn default() -> Self {
        Config { nt: 96, na: 40, ninner: 40, w1: 0.37 }
    }
}

/// Gauss–Legendre nodes and weights on [0, 1] by Golub–Welsch (nalgebra).
pub fn golub_welsch(n: usize) -> Vec<(f64, f64)> {
    let mut j = nalgebra::DMatrix::<f64>::zeros(n, n);
    for k in 1..n {
        let kf = k as f64;
        let beta = kf / (4.0 * kf * kf - 1.0).sqrt();
        j[(k, k - 1)] = beta;
        j[(k - 1, k)] = beta;
    }
    let eig = nalgebra::SymmetricEigen::new(j);
    let mut out: Vec<(f64, f64)> =
        (0..n).map(|i| ((eig.eigenvalues[i] + 1.0) / 2.0, eig.eigenvectors[(0, i)].powi(2))).collect();
    out.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap());
    out
}

fn sc(x: Out) -> (Out, Out) {
    x.sin_cos()
}

fn k(x: f64) -> Out {
    Out::cst(x)
}

/// Body-frame centreline p'(a, t) as jets in (a, t).
fn centreline(tail: &Tail, body: &Body, a: Out, t: Out, inner: &[(f64, f64)]) -> (Out, Out) {
    let w0 = 2.0 * PI * body.f;
    match *tail {
        Tail::Rigid { theta_b, theta_0, .. } => {
            let (s, _) = sc(t.scale(In::cst(w0)));
            let theta = k(theta_b) + s.scale(In::cst(theta_0));
            let (st, ct) = sc(theta);
            (a * st, k(-body.c) - a * ct)
        }
        Tail::Curvature { kappa_b, kappa_0, .. } => {
            let (s, _) = sc(t.scale(In::cst(w0)));
            let kappa = k(kappa_b) + s.scale(In::cst(kappa_0));
            tangent_angle(body, a, inner, |x| kappa * x)
        }
        Tail::Harmonic { theta_b, theta_0, theta_2, phi_2, .. } => {
            let (s1, _) = sc(t.scale(In::cst(w0)));
            let (s2, _) = sc(t.scale(In::cst(2.0 * w0)) + k(phi_2));
            let theta = k(theta_b) + s1.scale(In::cst(theta_0)) + s2.scale(In::cst(theta_2));
            let (st, ct) = sc(theta);
            (a * st, k(-body.c) - a * ct)
        }
        Tail::Composite { theta_b, theta_0, kappa_b, kappa_0, psi, .. } => {
            let (s1, _) = sc(t.scale(In::cst(w0)));
            let (s2, _) = sc(t.scale(In::cst(w0)) + k(psi));
            let theta = k(theta_b) + s1.scale(In::cst(theta_0));
            let kappa = k(kappa_b) + s2.scale(In::cst(kappa_0));
            tangent_angle(body, a, inner, |x| theta + kappa * x)
        }
        Tail::Angle { phi, p, .. } => tangent_angle(body, a, inner, |x| phi(&p, x, t, w0)),
        Tail::TwoLink { l1, link1, link2, .. } => {
            let angle = |p: [f64; 3]| {
                let (s, _) = sc(t.scale(In::cst(w0)) + k(p[2]));
                k(p[0]) + s.scale(In::cst(p[1]))
            };
            let (s1, c1) = sc(angle(link1));
            if a.v.value() <= l1 {
                (a * s1, k(-body.c) - a * c1)
            } else {
                let (s2, c2) = sc(angle(link2));
                let r = a - k(l1);
                (s1.scale(In::cst(l1)) + r * s2, k(-body.c) - c1.scale(In::cst(l1)) - r * c2)
            }
        }
    }
}

/// p'(a) = (0, -c) + ∫_0^a (sin φ(a'), -cos φ(a')) da', by Gauss–Legendre in a' = a ξ.
fn tangent_angle(body: &Body, a: Out, inner: &[(f64, f64)], phi: impl Fn(Out) -> Out) -> (Out, Out) {
    let mut x = k(0.0);
    let mut z = k(0.0);
    for &(xi, w) in inner {
        let (sp, cp) = sc(phi(a.scale(In::cst(xi))));
        x = x + sp.scale(In::cst(w));
        z = z - cp.scale(In::cst(w));
    }
    (a * x, k(-body.c) + a * z)
}

/// The tail's force along the heading and moment about O′ at time `tj` on the
/// circle (eq. 5, constant ω1 and v), divided by m, in the body frame, as jets in
/// (ω1, v); `ga` the tail rule, `inner` the rule of the centreline's integral.
fn body_frame_at(
    tail: &Tail,
    body: &Body,
    tj: f64,
    (w1, v): (In, In),
    ga: &[(f64, f64)],
    inner: &[(f64, f64)],
) -> (In, In) {
    let (fz, tau, _) = body_frame_slipping_at(tail, body, tj, (w1, v, In::cst(0.0)), ga, inner);
    (fz, tau)
}

/// The tail's force along the heading, moment about O′ and lateral force at time
/// `tj` of a steady turn with sideslip, divided by m, in the body frame, as jets:
/// the heading turns at `w1` (ψ = ω1 t) and O′ moves at `(u, v)` in the body frame,
/// so that `dX0/dt = Rot(ω1 t)(u, v)` integrates to `X0 = Rot(ω1 t)(v, −u)/ω1` (a
/// circle about the origin; with `u = 0` eq. 5's), and the tail is at
/// `X = Rot(ω1 t)((v, −u)/ω1 + p′(a, t))`.
fn body_frame_slipping_at(
    tail: &Tail,
    body: &Body,
    tj: f64,
    (w1, v, u): (In, In, In),
    ga: &[(f64, f64)],
    inner: &[(f64, f64)],
) -> (In, In, In) {
    let (rx, rz) = (v / w1, -(u / w1));
    let l = tail.length();
    let t = Out::var2(In::cst(tj));
    let alpha = Out::constant(w1) * t;
    let (sa, ca) = sc(alpha);
    let (sa0, ca0) = (sa.v, ca.v);
    // state at one point a of the tail: inertial X, Z jets and body-frame x', z'
    let point = |aval: f64| {
        let a = Out::var1(In::cst(aval));
        let (xp, zp) = centreline(tail, body, a, t, inner);
        let (bx, bz) = (Out::constant(rx) + xp, Out::constant(rz) + zp);
        let x = ca * bx - sa * bz;
        let z = sa * bx + ca * bz;
        (x, z, xp.v, zp.v)
    };
    // eqs. 3-4 and the pieces of eq. 1, 2 (all divided by m)
    let kinematics = |x: Out, z: Out| {
        let (xa, za, xt, zt, xat, zat, xtt, ztt) = (x.d1, z.d1, x.d2, z.d2, x.d12, z.d12, x.d22, z.d22);
        let it = (-xa, -za);
        let inn = (za, -xa);
        let u = xt * it.0 + zt * it.1;
        let w = xt * inn.0 + zt * inn.1;
        let wt = xtt * za + xt * zat - ztt * xa - zt * xat;
        let int = (zat, -xat);
        (it, inn, u, w, wt, int)
    };
    let mut fx = In::cst(0.0);
    let mut fz = In::cst(0.0);
    let mut tau = In::cst(0.0);
    for &(aval, wl) in ga {
        let (x, z, xb, zb) = point(aval);
        let (_, inn, _, w, wt, int) = kinematics(x, z);
        // f/m = -d/dt (w i_n)
        let fxa = -(wt * inn.0 + w * int.0);
        let fza = -(wt * inn.1 + w * int.1);
        let wl = In::cst(wl);
        fx = fx + fxa * wl;
        fz = fz + fza * wl;
        // eq. 7 and 12: body-frame density and its moment about O'
        let fxb = ca0 * fxa + sa0 * fza;
        let fzb = -sa0 * fxa + ca0 * fza;
        tau = tau + (fzb * xb - fxb * zb) * wl;
    }
    // eq. 2 at the tip
    let (x, z, xb, zb) = point(l);
    let (it, inn, u, w, _, _) = kinematics(x, z);
    let half = In::cst(0.5);
    let flx = half * w * w * it.0 - u * w * inn.0;
    let flz = half * w * w * it.1 - u * w * inn.1;
    let flxb = ca0 * flx + sa0 * flz;
    let flzb = -sa0 * flx + ca0 * flz;
    tau = tau + flzb * xb - flxb * zb;
    // eq. 9: the total force in the body frame
    let fzb_total = -sa0 * (fx + flx) + ca0 * (fz + flz);
    let fxb_total = ca0 * (fx + flx) + sa0 * (fz + flz);
    (fzb_total, tau, fxb_total)
}

/// A quadrature rule as (node, weight) pairs.
type Rule = Vec<(f64, f64)>;

/// The tail rule on the smooth pieces of the tail and the inner rule.
fn rules(tail: &Tail, cfg: &Config) -> (Rule, Rule) {
    let l = tail.length();
    // Gauss–Legendre on each smooth piece [b_i, b_{i+1}] of [0, L]
    let mut breaks = vec![0.0];
    breaks.extend(tail.joints());
    breaks.push(l);
    let unit = golub_welsch(cfg.na);
    let ga: Vec<(f64, f64)> = breaks
        .windows(2)
        .flat_map(|w| unit.iter().map(move |&(x, g)| (w[0] + (w[1] - w[0]) * x, g * (w[1] - w[0]))))
        .collect();
    (ga, golub_welsch(cfg.ninner))
}

/// The 12 coefficients `[a0..a5, A0..A5]` in the paper's normalisation.
pub fn coefficients(tail: &Tail, body: &Body, cfg: &Config) -> [f64; 12] {
    let w1 = In::var1(cfg.w1);
    let v = In::var2(0.0);
    let m = PI * body.rho * body.b * body.b / 4.0;
    let t0 = 1.0 / body.f;
    let (ga, inner) = rules(tail, cfg);
    let mut fz_avg = In::cst(0.0);
    let mut tau_avg = In::cst(0.0);
    for j in 0..cfg.nt {
        let tj = t0 * j as f64 / cfg.nt as f64;
        let (fz, tau) = body_frame_at(tail, body, tj, (w1, v), &ga, &inner);
        fz_avg = fz_avg + fz;
        tau_avg = tau_avg + tau;
    }
    let inv_n = In::cst(1.0 / cfg.nt as f64);
    let two = In::cst(2.0);
    // (2/m)(F̄_t - Cd ρ S v²/2) and (2/m)(τ̄ - γ ω1), with F and τ already divided by m
    let g_force = two * fz_avg * inv_n - In::cst(body.cd * body.rho * body.s / m) * v * v;
    let g_moment = two * tau_avg * inv_n - In::cst(2.0 * body.gamma / m) * w1;
    let mut out = [0.0; 12];
    out[..6].copy_from_slice(&monomials(g_force, cfg.w1));
    out[6..].copy_from_slice(&monomials(g_moment, cfg.w1));
    out
}

/// The planar body's averages `[F0..F9, G0..G9, L0..L9]` (surge, yaw, sway) of
/// 1, ω1, ω1², v, ω1·v, v², u, ω1·u, v·u, u² of the tail alone (no drag, no damping),
/// then its mean added mass `[Fu, Fv, Fw, Gu, Gv, Gw, Lu, Lv, Lw]`, in the paper's
/// normalisation. The period averages of the forces on a steady turn with sideslip
/// are taken as jets in two of the three unknowns at a time — (ω1, v) at u = 0,
/// (ω1, u) at v = `cfg.w1`·c, (v, u) at ω1 = `cfg.w1` — each exactly quadratic, so
/// value, gradient and Hessian give every coefficient; the added mass from the
/// free body's forces at unit accelerations ([`free_body_slipping`], linear in them).
pub fn planar(tail: &Tail, body: &Body, cfg: &Config) -> [f64; 39] {
    let t0 = 1.0 / body.f;
    let (ga, inner) = rules(tail, cfg);
    let average = |w1: In, v: In, u: In| {
        let (mut f, mut g, mut l) = (In::cst(0.0), In::cst(0.0), In::cst(0.0));
        for j in 0..cfg.nt {
            let tj = t0 * j as f64 / cfg.nt as f64;
            let (fz, tau, fx) = body_frame_slipping_at(tail, body, tj, (w1, v, u), &ga, &inner);
            (f, g, l) = (f + fz, g + tau, l + fx);
        }
        let k = In::cst(2.0 / cfg.nt as f64);
        [f * k, g * k, l * k]
    };
    let w = cfg.w1;
    let vstar = cfg.w1 * body.c;
    // jets: value, first and second derivatives at the base point
    let a = average(In::var1(w), In::var2(0.0), In::cst(0.0));
    let b = average(In::var1(w), In::cst(vstar), In::var2(0.0));
    let c = average(In::cst(w), In::var1(0.0), In::var2(0.0));
    let mut out = [0.0; 39];
    for eq in 0..3 {
        let o = &mut out[10 * eq..10 * eq + 10];
        // (ω1, v) at u = 0: the paper's six
        o[..6].copy_from_slice(&monomials(a[eq], w));
        // (ω1, u) at v*: the ω1·u and u² coefficients
        let (bj, cj) = (b[eq], c[eq]);
        o[7] = bj.d12;
        o[9] = bj.d22 / 2.0;
        // (v, u) at ω1 = w: v·u, and the u coefficient there is F6 + F7 w
        o[8] = cj.d12;
        o[6] = cj.d2 - o[7] * w;
    }
    // mean added mass: the reactive force is linear in the accelerations
    let mut mass = [0.0; 9];
    for j in 0..cfg.nt {
        let tj = t0 * j as f64 / cfg.nt as f64;
        let state = [0.1 * vstar, vstar, w];
        let base = free_body_slipping(tail, body, cfg, tj, [state[0], state[1], state[2], 0.0, 0.0, 0.0]);
        for (k, unit) in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].iter().enumerate() {
            let f = free_body_slipping(tail, body, cfg, tj, [state[0], state[1], state[2], unit[0], unit[1], unit[2]]);
            // free_body_slipping returns [F, τ, F_x]
            for (eq, idx) in [(0, 0), (1, 1), (2, 2)] {
                mass[3 * eq + k] += (f[idx] - base[idx]) / cfg.nt as f64;
            }
        }
    }
    out[30..].copy_from_slice(&mass);
    out
}

/// The instantaneous `(2/m)·F` and `(2/m)·τ` of the tail at time `t` on the circle
/// (constant ω1 and v, so no added-mass terms): the monomial coefficients
/// `[c0..c5, C0..C5]` of 1, ω1, ω1², v, ω1·v, v² (`cfg.nt` unused).
pub fn instantaneous(tail: &Tail, body: &Body, cfg: &Config, t: f64) -> [f64; 12] {
    let w1 = In::var1(cfg.w1);
    let v = In::var2(0.0);
    let (ga, inner) = rules(tail, cfg);
    let (fz, tau) = body_frame_at(tail, body, t, (w1, v), &ga, &inner);
    let two = In::cst(2.0);
    let mut out = [0.0; 12];
    out[..6].copy_from_slice(&monomials(two * fz, cfg.w1));
    out[6..].copy_from_slice(&monomials(two * tau, cfg.w1));
    out
}

/// The tail's `(2/m)·F` along the heading and `(2/m)·τ` about O′ at time `tj` of
/// a free body without sideslip: [`free_body_slipping`] with `u = u̇ = 0`.
pub fn free_body(tail: &Tail, body: &Body, cfg: &Config, tj: f64, [v, w1, vdot, w1dot]: [f64; 4]) -> [f64; 2] {
    let [f, tau, _] = free_body_slipping(tail, body, cfg, tj, [0.0, v, w1, 0.0, vdot, w1dot]);
    [f, tau]
}

/// The tail's `(2/m)·F` along the heading, `(2/m)·τ` about O′ and `(2/m)·F_x`
/// across the heading at time `tj` of a free body whose O′ moves at `u` across and
/// `v` along its heading, turning at `w1`, with accelerations `udot`, `vdot`,
/// `w1dot` (body-frame components) at that instant: the inertial position
/// `X = X0(t) + Rot(ψ(t))·p′(a, t)` with, about `tj` (heading 0 there),
/// `ψ = w1 τ + w1dot τ²/2` and
/// `X0 = (u, v) τ + (udot − v w1, vdot + u w1) τ²/2`, `τ = t − tj` (exact to the
/// second order in time, all the reactive force needs), and the force straight
/// from eqs. 1–2 in the inertial frame.
pub fn free_body_slipping(
    tail: &Tail,
    body: &Body,
    cfg: &Config,
    tj: f64,
    [u, v, w1, udot, vdot, w1dot]: [f64; 6],
) -> [f64; 3] {
    let (ga, inner) = rules(tail, cfg);
    let l = tail.length();
    let t = Out::var2(In::cst(tj));
    let tau = t - k(tj);
    let half = In::cst(0.5);
    let psi = tau.scale(In::cst(w1)) + (tau * tau).scale(half * In::cst(w1dot));
    let (sp, cp) = sc(psi);
    let x0 = tau.scale(In::cst(u)) + (tau * tau).scale(half * In::cst(udot - v * w1));
    let z0 = tau.scale(In::cst(v)) + (tau * tau).scale(half * In::cst(vdot + u * w1));
    let point = |aval: f64| {
        let a = Out::var1(In::cst(aval));
        let (xp, zp) = centreline(tail, body, a, t, &inner);
        let x = x0 + cp * xp - sp * zp;
        let z = z0 + sp * xp + cp * zp;
        (x, z, xp.v, zp.v)
    };
    let kinematics = |x: Out, z: Out| {
        let (xa, za, xt, zt, xat, zat, xtt, ztt) = (x.d1, z.d1, x.d2, z.d2, x.d12, z.d12, x.d22, z.d22);
        let it = (-xa, -za);
        let inn = (za, -xa);
        let u = xt * it.0 + zt * it.1;
        let w = xt * inn.0 + zt * inn.1;
        let wt = xtt * za + xt * zat - ztt * xa - zt * xat;
        let int = (zat, -xat);
        (it, inn, u, w, wt, int)
    };
    // at tj the body frame is the inertial one (heading 0)
    let (mut fx, mut fz, mut moment) = (In::cst(0.0), In::cst(0.0), In::cst(0.0));
    for &(aval, wl) in &ga {
        let (x, z, xb, zb) = point(aval);
        let (_, inn, _, w, wt, int) = kinematics(x, z);
        let fxa = -(wt * inn.0 + w * int.0);
        let fza = -(wt * inn.1 + w * int.1);
        let wl = In::cst(wl);
        fx = fx + fxa * wl;
        fz = fz + fza * wl;
        moment = moment + (fza * xb - fxa * zb) * wl;
    }
    let (x, z, xb, zb) = point(l);
    let (it, inn, u, w, _, _) = kinematics(x, z);
    let flx = half * w * w * it.0 - u * w * inn.0;
    let flz = half * w * w * it.1 - u * w * inn.1;
    moment = moment + flz * xb - flx * zb;
    fz = fz + flz;
    fx = fx + flx;
    [2.0 * fz.v, 2.0 * moment.v, 2.0 * fx.v]
}

/// Monomial coefficients of a quadratic from its jet at (ω*, 0).
fn monomials(g: In, w: f64) -> [f64; 6] {
    let c2 = g.d11 / 2.0;
    let c4 = g.d12;
    let c5 = g.d22 / 2.0;
    let c1 = g.d1 - 2.0 * c2 * w;
    let c3 = g.d2 - c4 * w;
    let c0 = g.v - c1 * w - c2 * w * w;
    [c0, c1, c2, c3, c4, c5]
}
