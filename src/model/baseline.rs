//! The baseline fishturn is measured against: the straightforward runtime
//! approach without code generation, as the paper's MATLAB `fsolve` scripts
//! did it. At every trial (ω1, v) it averages Lighthill's force and moment
//! numerically from eqs. 1–14 in the inertial frame (exact (a, t) derivatives
//! with [`Jet`]s, Gauss–Legendre over the tail, the periodic rule over a beat)
//! and it solves the two balance equations by Newton's method from a start
//! guess with a finite-difference Jacobian. It finds one root per start guess.
//!
//! Only for the benchmarks (`benches/fishturn.rs`); the product uses the
//! generated coefficients.

use std::f64::consts::PI;

use crate::jet::{Jet, Scalar};
use crate::quadrature::{gauss_legendre, OwnedGaussRule};
use crate::special::chord;

type J = Jet<f64>;

/// Tail kinematics of the baseline.
#[derive(Debug, Clone, Copy)]
pub enum Tail {
    /// Rigid tail: θ = θb + θ0 sin ω0t.
    Rigid {
        /// Bias.
        theta_b: f64,
        /// Amplitude.
        theta_0: f64,
    },
    /// Uniform curvature: κ = κb + κ0 sin ω0t.
    Curvature {
        /// Bias.
        kappa_b: f64,
        /// Amplitude.
        kappa_0: f64,
    },
}

/// Body, water and tail length (SI).
#[derive(Debug, Clone, Copy)]
pub struct Body {
    /// Tail length.
    pub l: f64,
    /// Tail width.
    pub b: f64,
    /// Distance from O' to the tail base.
    pub c: f64,
    /// Drag coefficient.
    pub cd: f64,
    /// Water density.
    pub rho: f64,
    /// Wetted area.
    pub s: f64,
    /// Rotational damping.
    pub gamma: f64,
    /// Tail-beat frequency.
    pub f: f64,
}

/// The baseline solver with its quadrature.
pub struct Baseline {
    tail: Tail,
    body: Body,
    nt: usize,
    gauss: OwnedGaussRule,
}

impl Baseline {
    /// `nt` time nodes, `na` Gauss nodes over the tail.
    pub fn new(tail: Tail, body: Body, nt: usize, na: usize) -> Self {
        Baseline { tail, body, nt, gauss: gauss_legendre(na) }
    }

    fn centreline(&self, a: J, t: J) -> (J, J) {
        let w0 = 2.0 * PI * self.body.f;
        let (s, _) = t.scale(w0).sin_cos();
        match self.tail {
            Tail::Rigid { theta_b, theta_0 } => {
                let (st, ct) = (J::cst(theta_b) + s.scale(theta_0)).sin_cos();
                (a * st, J::cst(-self.body.c) - a * ct)
            }
            Tail::Curvature { kappa_b, kappa_0 } => {
                // x' = (1 - cos κa)/κ = a S0(κa), z' = -c - sin(κa)/κ = -c - a C0(κa), with
                // the jets of S0, C0 from their derivatives S0' = C1, C0' = -S1
                let kappa = J::cst(kappa_b) + s.scale(kappa_0);
                let x = kappa * a;
                let h = chord(x.v);
                // second derivatives: S0'' = C1' = -S2, C0'' = -S1' = -C2, with C2, S2 by quadrature-free identities
                let c2 = if x.v.abs() < 1e-3 { 1.0 / 3.0 - x.v * x.v / 10.0 } else { (h.sin - 2.0 * h.s1) / x.v };
                let s2 = if x.v.abs() < 1e-3 { x.v / 4.0 } else { (-h.cos + 2.0 * h.c1) / x.v };
                let s0 = x.chain(h.s0, h.c1, -s2);
                let c0 = x.chain(h.c0, -h.s1, -c2);
                (a * s0, J::cst(-self.body.c) - a * c0)
            }
        }
    }

    /// The two balance functions `(F, G)` at `(ω1, v)` in the paper's normalisation.
    pub fn balance(&self, w1: f64, v: f64) -> (f64, f64) {
        let bd = &self.body;
        let r = v / w1;
        let m = PI * bd.rho * bd.b * bd.b / 4.0;
        let t0 = 1.0 / bd.f;
        let (mut fz_avg, mut tau_avg) = (0.0, 0.0);
        for j in 0..self.nt {
            let tj = t0 * j as f64 / self.nt as f64;
            let t = J::var2(tj);
            let (sa, ca) = t.scale(w1).sin_cos();
            let point = |aval: f64| {
                let a = J::var1(aval);
                let (xp, zp) = self.centreline(a, t);
                let x = ca.scale(r) + ca * xp - sa * zp;
                let z = sa.scale(r) + sa * xp + ca * zp;
                (x, z, xp.v, zp.v)
            };
            let (sa0, ca0) = (sa.v, ca.v);
            let (mut fx, mut fz, mut tau) = (0.0, 0.0, 0.0);
            for (&xi, &wi) in self.gauss.node.iter().zip(&self.gauss.weight) {
                let (x, z, xb, zb) = point(bd.l * xi);
                let (xa, za, xt, zt) = (x.d1, z.d1, x.d2, z.d2);
                let w = xt * za - zt * xa;
                let wt = x.d22 * za + xt * z.d12 - z.d22 * xa - zt * x.d12;
                let fxa = -(wt * za + w * z.d12);
                let fza = -(wt * -xa + w * -x.d12);
                let wl = wi * bd.l;
                fx += fxa * wl;
                fz += fza * wl;
                tau += ((-sa0 * fxa + ca0 * fza) * xb - (ca0 * fxa + sa0 * fza) * zb) * wl;
            }
            let (x, z, xb, zb) = point(bd.l);
            let (xa, za, xt, zt) = (x.d1, z.d1, x.d2, z.d2);
            let u = -xt * xa - zt * za;
            let w = xt * za - zt * xa;
            let flx = 0.5 * w * w * -xa - u * w * za;
            let flz = 0.5 * w * w * -za + u * w * xa;
            tau += (-sa0 * flx + ca0 * flz) * xb - (ca0 * flx + sa0 * flz) * zb;
            fz_avg += -sa0 * (fx + flx) + ca0 * (fz + flz);
            tau_avg += tau;
        }
        let n = self.nt as f64;
        (2.0 * fz_avg / n - bd.cd * bd.rho * bd.s / m * v * v, 2.0 * tau_avg / n - 2.0 * bd.gamma / m * w1)
    }

    /// Newton's method with a forward-difference Jacobian from `(w1, v)`, at most 50 steps.
    pub fn solve_from(&self, mut w1: f64, mut v: f64) -> Option<(f64, f64)> {
        for _ in 0..50 {
            let (f, g) = self.balance(w1, v);
            let hw = 1e-7 * (1.0 + w1.abs());
            let hv = 1e-7 * (1.0 + v.abs());
            let (fw, gw) = self.balance(w1 + hw, v);
            let (fv, gv) = self.balance(w1, v + hv);
            let (j11, j12, j21, j22) = ((fw - f) / hw, (fv - f) / hv, (gw - g) / hw, (gv - g) / hv);
            let det = j11 * j22 - j12 * j21;
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            let dw = (f * j22 - j12 * g) / det;
            let dv = (j11 * g - j21 * f) / det;
            w1 -= dw;
            v -= dv;
            if dw.abs() <= 1e-13 * (1.0 + w1.abs()) && dv.abs() <= 1e-13 * (1.0 + v.abs()) {
                return Some((w1, v));
            }
        }
        None
    }
}
