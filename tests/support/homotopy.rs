//! Total-degree homotopy continuation for three quadrics in three unknowns: an
//! independent way to every isolated complex solution (at most Bézout's 8), with
//! nothing in common with the solver's elimination.
//!
//! The start system `G(x) = (x² − 1, y² − 1, z² − 1)` has the 8 solutions
//! `(±1, ±1, ±1)`; `H(x, t) = (1 − t)·γ·G(x) + t·F(x)` with a random complex `γ`
//! (the "gamma trick": for all but finitely many `γ` on the unit circle the paths
//! stay regular for `t ∈ [0, 1)`) deforms them into the solutions of `F` at
//! `t = 1`, or sends them to infinity. Each path is tracked by a fourth-order
//! Runge–Kutta predictor on `dx/dt = −H_x⁻¹ H_t` and Newton's corrector with an
//! adaptive step, and its end point polished by Newton on `F`.
#![allow(dead_code)]

use nalgebra::{Complex, Matrix3, Vector3};

/// A complex number.
pub type C = Complex<f64>;

/// Where a path ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// A solution of `F` (Newton-polished).
    Finite([C; 3]),
    /// The path diverged: a solution at infinity.
    Infinite,
    /// The tracker gave up (step below its floor with the point still moderate).
    Failed,
}

/// The value and gradient of a quadric on the monomials
/// `1, x, x², y, xy, y², z, xz, yz, z²` at a complex point.
fn eval(q: &[f64; 10], p: &[C; 3]) -> (C, [C; 3]) {
    let [x, y, z] = *p;
    let r = |k: usize| C::new(q[k], 0.0);
    let value = r(0)
        + r(1) * x
        + r(2) * x * x
        + r(3) * y
        + r(4) * x * y
        + r(5) * y * y
        + r(6) * z
        + r(7) * x * z
        + r(8) * y * z
        + r(9) * z * z;
    let two = C::new(2.0, 0.0);
    let grad = [
        r(1) + two * r(2) * x + r(4) * y + r(7) * z,
        r(3) + r(4) * x + two * r(5) * y + r(8) * z,
        r(6) + r(7) * x + r(8) * y + two * r(9) * z,
    ];
    (value, grad)
}

fn norm(p: &[C; 3]) -> f64 {
    p.iter().map(|c| c.norm()).fold(0.0, f64::max)
}

struct Tracker<'a> {
    f: &'a [[f64; 10]; 3],
    gamma: C,
    max_step: f64,
}

impl Tracker<'_> {
    /// `H` and `H_x` at `(p, t)`.
    fn h(&self, p: &[C; 3], t: f64) -> (Vector3<C>, Matrix3<C>) {
        let (s, u) = (C::new(t, 0.0), self.gamma * (1.0 - t));
        let mut hv = Vector3::zeros();
        let mut hx = Matrix3::zeros();
        for i in 0..3 {
            let (fv, fg) = eval(&self.f[i], p);
            let gv = p[i] * p[i] - C::new(1.0, 0.0);
            hv[i] = u * gv + s * fv;
            for j in 0..3 {
                let gg = if i == j { p[i] * 2.0 } else { C::new(0.0, 0.0) };
                hx[(i, j)] = u * gg + s * fg[j];
            }
        }
        (hv, hx)
    }

    /// `dx/dt = −H_x⁻¹ H_t`, `H_t = F − γG`.
    fn tangent(&self, p: &[C; 3], t: f64) -> Option<[C; 3]> {
        let (_, hx) = self.h(p, t);
        let mut ht = Vector3::zeros();
        for i in 0..3 {
            let (fv, _) = eval(&self.f[i], p);
            ht[i] = fv - self.gamma * (p[i] * p[i] - C::new(1.0, 0.0));
        }
        let d = hx.lu().solve(&ht)?;
        Some([-d[0], -d[1], -d[2]])
    }

    /// Newton's corrector at `t`: `Some` if the predicted point was close (its
    /// first correction at most 1e-4 of its size) and Newton converged in three
    /// steps: a prediction that needs more may have come near another path.
    fn correct(&self, mut p: [C; 3], t: f64) -> Option<[C; 3]> {
        for iteration in 0..3 {
            let (hv, hx) = self.h(&p, t);
            let d = hx.lu().solve(&hv)?;
            let step = d.iter().map(|c| c.norm()).fold(0.0, f64::max);
            for k in 0..3 {
                p[k] -= d[k];
            }
            let size = 1.0 + norm(&p);
            if !step.is_finite() || iteration == 0 && step > 1e-4 * size {
                return None;
            }
            if step <= 1e-11 * size {
                return Some(p);
            }
        }
        None
    }

    fn rk4(&self, p: &[C; 3], t: f64, h: f64) -> Option<[C; 3]> {
        let add = |a: &[C; 3], k: &[C; 3], c: f64| -> [C; 3] { std::array::from_fn(|i| a[i] + k[i] * c) };
        let k1 = self.tangent(p, t)?;
        let k2 = self.tangent(&add(p, &k1, h / 2.0), t + h / 2.0)?;
        let k3 = self.tangent(&add(p, &k2, h / 2.0), t + h / 2.0)?;
        let k4 = self.tangent(&add(p, &k3, h), t + h)?;
        Some(std::array::from_fn(|i| p[i] + (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (h / 6.0)))
    }

    fn track(&self, start: [C; 3]) -> End {
        let (mut p, mut t, mut h) = (start, 0.0f64, 0.2 * self.max_step);
        let mut successes = 0;
        while t < 1.0 {
            let step = h.min(1.0 - t);
            let next = t + step;
            match self.rk4(&p, t, step).and_then(|q| self.correct(q, next)) {
                Some(q) if norm(&q) < 1e9 => {
                    // reject a step that jumped far (a possible path switch)
                    if norm(&q) > 10.0 * (1.0 + norm(&p)) && step > 1e-6 {
                        h = step / 2.0;
                        continue;
                    }
                    p = q;
                    t = next;
                    successes += 1;
                    if successes >= 3 {
                        h = (2.0 * h).min(self.max_step);
                        successes = 0;
                    }
                }
                Some(_) => return End::Infinite,
                None => {
                    h = step / 2.0;
                    successes = 0;
                    if h < 1e-14 {
                        return if norm(&p) > 1e4 { End::Infinite } else { End::Failed };
                    }
                }
            }
            if 1.0 - t < 1e-7 && norm(&p) > 1e5 {
                return End::Infinite;
            }
        }
        polish(self.f, p).map_or(if norm(&p) > 1e4 { End::Infinite } else { End::Failed }, End::Finite)
    }
}

/// Newton on `F` itself from `p`.
pub fn polish(f: &[[f64; 10]; 3], mut p: [C; 3]) -> Option<[C; 3]> {
    for _ in 0..50 {
        let mut fv = Vector3::zeros();
        let mut fx = Matrix3::zeros();
        for i in 0..3 {
            let (v, g) = eval(&f[i], &p);
            fv[i] = v;
            for j in 0..3 {
                fx[(i, j)] = g[j];
            }
        }
        let d = fx.lu().solve(&fv)?;
        for k in 0..3 {
            p[k] -= d[k];
        }
        if d.iter().map(|c| c.norm()).fold(0.0, f64::max) <= 1e-14 * (1.0 + norm(&p)) {
            return Some(p);
        }
    }
    None
}

/// Every path's end for the three quadrics `f` (monomials as in [`eval`]), with
/// the random `gamma` (|gamma| = 1 is customary). Two paths that end at the same
/// solution are a sign that one jumped onto another (a double solution is not
/// expected of a random point): then every path is tracked again with a smaller
/// largest step, down to below 1/1000 of `t`'s range.
pub fn solve(f: &[[f64; 10]; 3], gamma: C) -> Vec<End> {
    let one = C::new(1.0, 0.0);
    let mut max_step = 0.05;
    loop {
        let tracker = Tracker { f, gamma, max_step };
        let ends: Vec<End> = (0..8)
            .map(|k| {
                let s = |bit: usize| if k >> bit & 1 == 1 { -one } else { one };
                tracker.track([s(0), s(1), s(2)])
            })
            .collect();
        let finite: Vec<[C; 3]> =
            ends.iter().filter_map(|e| if let End::Finite(z) = e { Some(*z) } else { None }).collect();
        let coincide = finite.iter().enumerate().any(|(i, a)| {
            finite[i + 1..].iter().any(|b| (0..3).all(|k| (a[k] - b[k]).norm() <= 1e-8 * (1.0 + norm(a))))
        });
        if !coincide || max_step < 1e-3 {
            return if coincide { ends.into_iter().map(|_| End::Failed).collect() } else { ends };
        }
        max_step /= 4.0;
    }
}
