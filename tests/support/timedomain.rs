//! An independent time-domain model for the tests: the accelerations of the free
//! body (with or without sideslip) from the reference's inertial-frame forces
//! ([`super::reference`], no generated coefficients, no tabulated forcing), each
//! body's equations written out here and solved by hand, and classical
//! Runge–Kutta with fixed steps.
#![allow(dead_code)]

use fishturn::gait;
use fishturn::simulate::{Body, Drag};

use super::reference::{self, Config, Tail};

/// `(v̇, ω̇1)` of the free body by the reference alone: the inertial-frame force
/// and moment straight from eqs. 1–2 (`reference::free_body`, which is linear in
/// the accelerations: read off by evaluating at three of them), the 2 × 2 system
/// solved by hand.
pub fn reference_accelerations(tail: &Tail, body: &reference::Body, fish: Body, t: f64, v: f64, w1: f64) -> [f64; 2] {
    reference_accelerations_with(tail, body, fish, Drag::Abs, t, v, w1)
}

/// [`reference_accelerations`] with the drag law `drag` (`v|v|` or `v²`).
pub fn reference_accelerations_with(
    tail: &Tail,
    body: &reference::Body,
    fish: Body,
    drag: Drag,
    t: f64,
    v: f64,
    w1: f64,
) -> [f64; 2] {
    let cfg = Config { nt: 1, na: 12, ninner: 12, w1: 0.37 };
    let f = |vd: f64, wd: f64| reference::free_body(tail, body, &cfg, t, [v, w1, vd, wd]);
    let (base, dv, dw) = (f(0.0, 0.0), f(1.0, 0.0), f(0.0, 1.0));
    let hm = 0.5 * std::f64::consts::PI * body.rho * body.b * body.b / 4.0;
    let speed = if drag == Drag::Abs { v.abs() } else { v };
    let r1 = hm * base[0] - 0.5 * body.cd * body.rho * body.s * v * speed;
    let r2 = hm * base[1] - body.gamma * w1;
    let (a11, a12) = (fish.mass - hm * (dv[0] - base[0]), -hm * (dw[0] - base[0]));
    let (a21, a22) = (-hm * (dv[1] - base[1]), fish.inertia - hm * (dw[1] - base[1]));
    let det = a11 * a22 - a12 * a21;
    [(r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det]
}

/// The body's lateral forces and added masses for [`reference_accelerations_slipping`].
#[derive(Clone, Copy)]
pub struct Lateral {
    pub area: f64,
    pub c_lat: f64,
    pub c_l: f64,
    /// `[m_x, m_z, J_a]`
    pub added: [f64; 3],
    pub c_m: f64,
}

impl Lateral {
    /// The minimal model: cross-flow drag alone.
    pub fn drag(area: f64, c_lat: f64) -> Lateral {
        Lateral { area, c_lat, c_l: 0.0, added: [0.0; 3], c_m: 0.0 }
    }
}

/// `(u̇, v̇, ω̇1)` of a free body that slips sideways, by the reference alone: its
/// inertial-frame force, moment and lateral force (`reference::free_body_slipping`,
/// linear in the accelerations: read off at four of them), Kirchhoff's equations
/// for the body with its added masses written out here (heading 0 at `t`: the
/// impulse `P = ((M + m_x) u, (M + m_z) v)` changes as `Ṗ + ω1 × P`, the angular
/// impulse with the Munk moment `u P_z − v P_x`), the 3 × 3 system solved by
/// Gaussian elimination with partial pivoting.
pub fn reference_accelerations_slipping(
    tail: &Tail,
    body: &reference::Body,
    fish: Body,
    lateral: Lateral,
    t: f64,
    [u, v, w1]: [f64; 3],
) -> [f64; 3] {
    let cfg = Config { nt: 1, na: 12, ninner: 12, w1: 0.37 };
    let f = |acc: [f64; 3]| reference::free_body_slipping(tail, body, &cfg, t, [u, v, w1, acc[0], acc[1], acc[2]]);
    let base = f([0.0; 3]);
    let unit = [f([1.0, 0.0, 0.0]), f([0.0, 1.0, 0.0]), f([0.0, 0.0, 1.0])];
    let hm = 0.5 * std::f64::consts::PI * body.rho * body.b * body.b / 4.0;
    // rows: lateral (x), along the heading (z), yaw; the reference returns [F_z, τ, F_x]
    let row_of = [2usize, 0, 1];
    let [m_x, m_z, j_a] = lateral.added;
    let inertia = [fish.mass + m_x, fish.mass + m_z, fish.inertia + j_a];
    let (px, pz) = ((fish.mass + m_x) * u, (fish.mass + m_z) * v);
    let mut a = [[0.0; 4]; 3];
    for (i, &r) in row_of.iter().enumerate() {
        for j in 0..3 {
            a[i][j] = if i == j { inertia[i] } else { 0.0 } - hm * (unit[j][r] - base[r]);
        }
    }
    let drag = 0.5 * body.cd * body.rho * body.s * v * v.abs();
    let side = 0.5 * body.rho * lateral.area * (lateral.c_lat * u.abs() + lateral.c_l * v.abs()) * u;
    // ω1 × P = ω1 (−P_z, P_x)
    a[0][3] = hm * base[2] - side + w1 * pz;
    a[1][3] = hm * base[0] - drag - w1 * px;
    a[2][3] = hm * base[1] - body.gamma * w1 - lateral.c_m * w1 * w1.abs() - (u * pz - v * px);
    for col in 0..3 {
        let p = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap();
        a.swap(col, p);
        let pivot = a[col];
        for row in a.iter_mut().skip(col + 1) {
            let m = row[col] / pivot[col];
            for (x, p) in row.iter_mut().zip(pivot).skip(col) {
                *x -= m * p;
            }
        }
    }
    let mut x = [0.0; 3];
    for i in (0..3).rev() {
        x[i] = (a[i][3] - (i + 1..3).map(|j| a[i][j] * x[j]).sum::<f64>()) / a[i][i];
    }
    x
}

/// Classical Runge–Kutta with `n` fixed steps per beat over `beats` beats of
/// `y' = acc(t, y)`, returning `y` at every quarter beat.
pub fn rk4<const N: usize>(
    acc: &dyn Fn(f64, [f64; N]) -> [f64; N],
    y0: [f64; N],
    beat: f64,
    beats: usize,
    n: usize,
) -> Vec<[f64; N]> {
    let h = beat / n as f64;
    let step = |y: [f64; N], k: [f64; N], c: f64| std::array::from_fn(|j| y[j] + c * k[j]);
    let mut y = y0;
    let mut out = vec![y];
    for i in 0..beats * n {
        let t = i as f64 * h;
        let k1 = acc(t, y);
        let k2 = acc(t + h / 2.0, step(y, k1, h / 2.0));
        let k3 = acc(t + h / 2.0, step(y, k2, h / 2.0));
        let k4 = acc(t + h, step(y, k3, h));
        for j in 0..N {
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        if (i + 1) % (n / 4) == 0 {
            out.push(y);
        }
    }
    out
}

/// The preset's reference body and rigid tail.
pub fn reference_rigid(g: &gait::GaitSpec, v: &[f64]) -> (reference::Body, Tail) {
    let p = |k: &str| v[g.index(k).unwrap()];
    let body =
        reference::Body { b: p("b"), c: p("c"), cd: p("Cd"), rho: p("rho"), s: p("S"), gamma: p("gamma"), f: p("f") };
    (body, Tail::Rigid { l: p("L"), theta_b: p("theta_b"), theta_0: p("theta_0") })
}

/// The beat map of `y' = acc(t, y)` from `y0`: classical Runge–Kutta at `n` and
/// `2n` steps per beat, Richardson-extrapolated.
pub fn beat_map<const N: usize>(
    acc: &dyn Fn(f64, [f64; N]) -> [f64; N],
    y0: [f64; N],
    beat: f64,
    n: usize,
) -> [f64; N] {
    let coarse = *rk4(acc, y0, beat, 1, n).last().expect("a beat");
    let fine = *rk4(acc, y0, beat, 1, 2 * n).last().expect("a beat");
    std::array::from_fn(|j| fine[j] + (fine[j] - coarse[j]) / 15.0)
}

/// The monodromy matrix of [`beat_map`] at `y0` by central differences of step
/// `delta[j]` in each component.
pub fn monodromy<const N: usize>(
    acc: &dyn Fn(f64, [f64; N]) -> [f64; N],
    y0: [f64; N],
    beat: f64,
    n: usize,
    delta: [f64; N],
) -> [[f64; N]; N] {
    let mut phi = [[0.0; N]; N];
    for j in 0..N {
        let mut plus = y0;
        let mut minus = y0;
        plus[j] += delta[j];
        minus[j] -= delta[j];
        let (a, b) = (beat_map(acc, plus, beat, n), beat_map(acc, minus, beat, n));
        for i in 0..N {
            phi[i][j] = (a[i] - b[i]) / (2.0 * delta[j]);
        }
    }
    phi
}
