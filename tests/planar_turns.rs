//! Steady turns of the free planar body, checked without the solver's method.
//!
//! The balances are written here again from the equations of motion of
//! docs/planar.md, in physical units (N, N·m) with the `|·|` of the drag terms,
//! from the generated tail averages (themselves checked against the reference's
//! independent derivation in tests/coefficients.rs); their roots are found by
//! total-degree homotopy continuation on each of the 8 orthants
//! (tests/support/homotopy.rs), which shares nothing with the solver's
//! elimination, and the stability classes from finite differences of these
//! balances and the beat-averaged mass matrix.

mod support;

use fishturn::body::{self, Body};
use fishturn::gait::{self, GaitSpec, PLANAR_TERMS};
use fishturn::turns::{Report, Stability, Turn};
use fishturn::Model;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use support::homotopy::{self, End, C};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// A gait point with its planar body, and its balances in physical units.
struct Point {
    gait: &'static GaitSpec,
    values: Vec<f64>,
    body: Body,
    tail: [f64; gait::PLANAR_LEN],
    /// `m/2 = πρb²/8`: the generated averages are `(2/m)·` force.
    hm: f64,
    rho: f64,
    drag: f64,
    gamma: f64,
}

/// The monomials 1, ω1, ω1², v, ω1·v, v², u, ω1·u, v·u, u².
fn monomials([w, v, u]: [f64; 3]) -> [f64; PLANAR_TERMS] {
    [1.0, w, w * w, v, w * v, v * v, u, w * u, v * u, u * u]
}

impl Point {
    fn new(g: &'static GaitSpec, values: Vec<f64>, body: Body) -> Point {
        let p = |k: &str| values[g.index(k).unwrap()];
        let hm = std::f64::consts::PI * p("rho") * p("b") * p("b") / 8.0;
        let tail = (g.planar)(&values);
        let drag = 0.5 * p("rho") * p("S") * p("Cd");
        Point { gait: g, body, tail, hm, rho: p("rho"), drag, gamma: p("gamma"), values }
    }

    /// The tail's mean force or moment of group `k` (0 surge, 1 yaw, 2 sway) at `x`.
    fn tail(&self, k: usize, x: [f64; 3]) -> f64 {
        let c = &self.tail[k * PLANAR_TERMS..(k + 1) * PLANAR_TERMS];
        self.hm * c.iter().zip(monomials(x)).map(|(a, m)| a * m).sum::<f64>()
    }

    /// The three steady balances (sway, surge, yaw) at `x = (ω1, v, u)`:
    /// what is left of `(M + m_x) u̇`, `(M + m_z) v̇`, `(J + J_a) ω̇1` when the
    /// accelerations vanish.
    fn balances(&self, x: [f64; 3]) -> [f64; 3] {
        let [w, v, u] = x;
        let b = &self.body;
        let lateral = 0.5 * self.rho * b.s_lat * (b.c_lat * u.abs() + b.c_l * v.abs()) * u;
        [
            self.tail(2, x) + (b.mass + b.m_z) * w * v - lateral,
            self.tail(0, x) - (b.mass + b.m_x) * w * u - self.drag * v * v.abs(),
            self.tail(1, x) - (b.m_z - b.m_x) * u * v - self.gamma * w - b.c_m * w * w.abs(),
        ]
    }

    /// The size of the terms of each balance at `x` (for a relative residual).
    fn scale(&self, x: [f64; 3]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (k, group) in [(0, 2), (1, 0), (2, 1)] {
            let c = &self.tail[group * PLANAR_TERMS..(group + 1) * PLANAR_TERMS];
            out[k] = self.hm * c.iter().zip(monomials(x)).map(|(a, m)| (a * m).abs()).sum::<f64>();
        }
        out
    }

    /// The balances on the orthant of signs `s` as quadrics in `(ω1, v, u)`, in
    /// the solver's monomial order (1, ω1, ω1², v, ω1·v, v², u, ω1·u, v·u, u²).
    fn orthant(&self, s: [f64; 3]) -> [[f64; 10]; 3] {
        let b = &self.body;
        let group = |k: usize| -> [f64; 10] { std::array::from_fn(|i| self.hm * self.tail[k * PLANAR_TERMS + i]) };
        let (mut sway, mut surge, mut yaw) = (group(2), group(0), group(1));
        let half = 0.5 * self.rho * b.s_lat;
        sway[4] += b.mass + b.m_z;
        sway[9] -= half * b.c_lat * s[2];
        sway[8] -= half * b.c_l * s[1];
        surge[7] -= b.mass + b.m_x;
        surge[5] -= self.drag * s[1];
        yaw[8] -= b.m_z - b.m_x;
        yaw[1] -= self.gamma;
        yaw[2] -= b.c_m * s[0];
        [sway, surge, yaw]
    }

    /// The beat-averaged mass matrix in `(u̇, v̇, ω̇1)` (rows sway, surge, yaw):
    /// the body's, less the tail's mean added mass (which the generated averages
    /// give as the force per unit acceleration, rows surge, yaw, sway).
    fn mass_matrix(&self) -> nalgebra::Matrix3<f64> {
        let b = &self.body;
        let added = |row: usize, col: usize| self.hm * self.tail[3 * PLANAR_TERMS + 3 * row + col];
        let own = [b.mass + b.m_x, b.mass + b.m_z, b.inertia + b.j_a];
        // our rows sway, surge, yaw are the generated rows 2, 0, 1
        let rows = [2, 0, 1];
        nalgebra::Matrix3::from_fn(|i, j| if i == j { own[i] } else { 0.0 } - added(rows[i], j))
    }

    /// The eigenvalues of the linearised beat-averaged dynamics at `x`, by central
    /// differences of [`Point::balances`] (steps 1e-6 of each coordinate's scale).
    fn eigenvalues(&self, x: [f64; 3]) -> Vec<nalgebra::Complex<f64>> {
        // state (u, v, ω1); balances are functions of (ω1, v, u)
        let mut jac = nalgebra::Matrix3::zeros();
        let size = x.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        for (col, k) in [2usize, 1, 0].into_iter().enumerate() {
            let h = 1e-6 * x[k].abs().max(1e-3 * size);
            let (mut p, mut q) = (x, x);
            p[k] += h;
            q[k] -= h;
            let (fp, fq) = (self.balances(p), self.balances(q));
            for row in 0..3 {
                jac[(row, col)] = (fp[row] - fq[row]) / (2.0 * h);
            }
        }
        let a = self.mass_matrix().try_inverse().unwrap() * jac;
        a.complex_eigenvalues().iter().copied().collect()
    }
}

/// A random body about `base`: masses, areas and coefficients over decades.
fn random_body(base: &Body, rng: &mut ChaCha8Rng) -> Body {
    let decade = |rng: &mut ChaCha8Rng, lo: f64, hi: f64| 10f64.powf(rng.gen_range(lo..hi));
    let mut b = *base;
    b.mass *= decade(rng, -1.0, 1.0);
    b.inertia *= decade(rng, -1.0, 1.0);
    b.m_x *= decade(rng, -1.0, 1.0);
    b.m_z *= decade(rng, -1.0, 1.0);
    b.j_a *= decade(rng, -1.0, 1.0);
    b.s_lat *= decade(rng, -0.5, 0.5);
    b.c_lat = decade(rng, -1.0, 2.0);
    b.c_l *= rng.gen_range(0.0..3.0);
    b.c_m = if rng.gen_bool(0.5) {
        0.0
    } else {
        body::cross_flow_yaw_damping(0.14, 0.03, 1000.0, b.c_lat) * decade(rng, -1.0, 1.0)
    };
    b
}

/// A random gait point of `name` (one of rigid, curvature, wave) about its preset.
fn random_gait(g: &'static GaitSpec, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let preset = if rng.gen_bool(0.5) { "tan2010-sim" } else { "tan2010-exp" };
    let mut v = g.preset(preset).unwrap();
    let mut set = |k: &str, x: f64| v[g.index(k).unwrap()] = x;
    set("f", rng.gen_range(0.5..3.0));
    set("L", rng.gen_range(0.04..0.15));
    match g.name {
        "rigid" => {
            set("theta_b", rng.gen_range(-45.0..45.0) * DEG);
            set("theta_0", rng.gen_range(5.0..40.0) * DEG);
        }
        "curvature" => {
            set("kappa_b", rng.gen_range(-15.0..15.0));
            set("kappa_0", rng.gen_range(2.0..12.0));
        }
        "wave" => {
            set("theta_b", rng.gen_range(-20.0..20.0) * DEG);
            set("kappa_b", rng.gen_range(-10.0..10.0));
            set("kappa_0", rng.gen_range(2.0..10.0));
            set("k", rng.gen_range(5.0..60.0));
        }
        other => panic!("no random point for {other}"),
    }
    v
}

/// The homotopy's real roots of the planar balances, each in its own orthant
/// (deduplicated), and the number of paths the tracker lost.
fn homotopy_roots(p: &Point, rng: &mut ChaCha8Rng) -> (Vec<[f64; 3]>, usize) {
    // unknowns in units of the beat (ω1 / ω0) and of the tail's speed (v / ω0 L)
    let f = p.values[p.gait.index("f").unwrap()];
    let l = p.values[p.gait.index("L").unwrap()];
    let w0 = std::f64::consts::TAU * f;
    let unit = [w0, w0 * l, w0 * l];
    let mut roots: Vec<[f64; 3]> = Vec::new();
    let mut failed = 0;
    for orthant in 0..8 {
        let s: [f64; 3] = std::array::from_fn(|k| if orthant >> k & 1 == 1 { -1.0 } else { 1.0 });
        let eqs = p.orthant(s);
        let scaled: [[f64; 10]; 3] = std::array::from_fn(|i| {
            let e: [f64; 10] = std::array::from_fn(|m| {
                let [a, b, c] = fishturn_solver::planar::EXPONENTS[m];
                eqs[i][m] * unit[0].powi(a as i32) * unit[1].powi(b as i32) * unit[2].powi(c as i32)
            });
            let big = e.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            e.map(|c| c / big)
        });
        let angle = rng.gen_range(0.0..std::f64::consts::TAU);
        for end in homotopy::solve(&scaled, C::new(angle.cos(), angle.sin())) {
            match end {
                End::Finite(z) => {
                    let size = z.iter().map(|c| c.norm()).fold(1.0, f64::max);
                    if z.iter().any(|c| c.im.abs() > 1e-7 * size) {
                        continue;
                    }
                    let x: [f64; 3] = std::array::from_fn(|k| z[k].re * unit[k]);
                    let inside = (0..3).all(|k| x[k] * s[k] >= -1e-12 * unit[k]);
                    if inside && !roots.iter().any(|r| same(r, &x, &unit)) {
                        roots.push(x);
                    }
                }
                End::Infinite => {}
                End::Failed => failed += 1,
            }
        }
    }
    (roots, failed)
}

fn same(a: &[f64; 3], b: &[f64; 3], unit: &[f64; 3]) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= 1e-7 * unit[k])
}

fn point_of(t: &Turn) -> [f64; 3] {
    [t.omega1, t.v, t.planar.expect("a planar turn").u]
}

/// The homotopy's roots against fishturn's at one point; returns whether the two
/// sets agree (`false` only when the homotopy lost a path).
fn compare(p: &Point, report: &Report, rng: &mut ChaCha8Rng, what: &str) -> bool {
    // a lost path is tracked again from the start with another gamma (up to three times)
    let (mut reference, mut failed) = homotopy_roots(p, rng);
    for _ in 0..3 {
        if failed == 0 {
            break;
        }
        (reference, failed) = homotopy_roots(p, rng);
    }
    let f = p.values[p.gait.index("f").unwrap()];
    let l = p.values[p.gait.index("L").unwrap()];
    let w0 = std::f64::consts::TAU * f;
    let unit = [w0, w0 * l, w0 * l];
    assert!(report.certified, "{what}: not certified ({})", report.certificate);
    // every root fishturn reports solves the balances written here
    for t in &report.roots {
        let x = point_of(t);
        let (r, sc) = (p.balances(x), p.scale(x));
        for k in 0..3 {
            assert!(
                r[k].abs() <= 1e-10 * sc[k].max(1e-300),
                "{what}: fishturn's root {x:?} leaves balance {k}: {r:?} of {sc:?}"
            );
        }
    }
    // every real root the homotopy finds is one of fishturn's
    for x in &reference {
        assert!(
            report.roots.iter().any(|t| same(&point_of(t), x, &unit)),
            "{what}: the homotopy's root {x:?} is missing from {:?}",
            report.roots.iter().map(point_of).collect::<Vec<_>>()
        );
    }
    if failed > 0 {
        return false;
    }
    // and, with every path tracked, fishturn has no root the homotopy does not
    for t in &report.roots {
        let x = point_of(t);
        assert!(
            reference.iter().any(|r| same(r, &x, &unit)),
            "{what}: fishturn's root {x:?} is not among the homotopy's {reference:?}"
        );
    }
    true
}

/// The stability class fishturn reports against the finite-difference one.
fn check_stability(p: &Point, t: &Turn, what: &str) {
    let ev = p.eigenvalues(point_of(t));
    let size = ev.iter().map(|e| e.norm()).fold(0.0f64, f64::max);
    if ev.iter().any(|e| e.re.abs() <= 1e-5 * size) {
        return; // too close to marginal for a finite difference to call
    }
    let want = if ev.iter().all(|e| e.re < 0.0) {
        Stability::Stable
    } else if ev.iter().all(|e| e.re > 0.0) {
        Stability::Unstable
    } else {
        Stability::Saddle
    };
    assert_eq!(t.stability, want, "{what}: at {:?} eigenvalues {ev:?}", point_of(t));
}

fn run(points_per_gait: usize, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for name in ["rigid", "curvature", "wave"] {
        let g = gait::find(name).unwrap();
        let model = Model::planar(g);
        let (mut agreed, mut roots, mut forward) = (0, 0, 0);
        for i in 0..points_per_gait {
            let gv = random_gait(g, &mut rng);
            let base = body::preset(if rng.gen_bool(0.5) { "tan2010-sim" } else { "tan2010-exp" }).unwrap().body;
            let b = random_body(&base, &mut rng);
            let mut values = gv.clone();
            values.extend(b.values());
            let report = model.turns(&values).unwrap();
            let p = Point::new(g, gv, b);
            let what = format!("{name} #{i} ({values:?})");
            if compare(&p, &report, &mut rng, &what) {
                agreed += 1;
            }
            for t in &report.roots {
                check_stability(&p, t, &what);
            }
            roots += report.roots.len();
            forward += report.roots.iter().filter(|t| t.physical).count();
        }
        println!(
            "{name}: {points_per_gait} points, {roots} roots ({forward} forward); the homotopy tracked every path and found the same set at {agreed}"
        );
        assert!(
            agreed * 100 >= points_per_gait * 99,
            "{name}: the homotopy lost paths at too many points ({agreed} of {points_per_gait})"
        );
    }
}

#[test]
fn planar_roots_equal_the_homotopys_on_random_gait_points_and_bodies() {
    run(40, 0x9a1a_0001);
}

#[test]
#[ignore = "exhaustive tier (cargo test -- --include-ignored): 1000 points per gait"]
fn planar_roots_equal_the_homotopys_on_a_thousand_points_per_gait() {
    run(1000, 0x9a1a_0002);
}

/// Mirror symmetry: the tail mirrored (every bias `*_b` negated; the amplitudes'
/// sign is a half-period shift) mirrors every steady turn, `(ω1, v, u)` →
/// `(−ω1, v, −u)`, with the same stability.
#[test]
fn mirrored_gaits_turn_the_other_way_with_the_same_stability() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x9a1a_0003);
    let mut compared = 0;
    for name in ["rigid", "curvature", "wave"] {
        let g = gait::find(name).unwrap();
        let model = Model::planar(g);
        for _ in 0..20 {
            let gv = random_gait(g, &mut rng);
            let b = random_body(&body::preset("tan2010-sim").unwrap().body, &mut rng);
            let mut values = gv.clone();
            values.extend(b.values());
            let mut mirrored = values.clone();
            for (k, p) in g.parameters.iter().enumerate() {
                if p.name.ends_with("_b") {
                    mirrored[k] = -mirrored[k];
                }
            }
            let (a, m) = (model.turns(&values).unwrap(), model.turns(&mirrored).unwrap());
            assert_eq!(a.roots.len(), m.roots.len(), "{name} {values:?}");
            for t in &a.roots {
                let [w, v, u] = point_of(t);
                let size = w.abs().max(v.abs()).max(u.abs());
                let image = m
                    .roots
                    .iter()
                    .find(|s| {
                        let [w2, v2, u2] = point_of(s);
                        (w2 + w).abs().max((v2 - v).abs()).max((u2 + u).abs()) <= 1e-10 * size
                    })
                    .unwrap_or_else(|| panic!("{name}: no mirror image of {:?} in {:?}", point_of(t), m.roots));
                assert_eq!(image.stability, t.stability, "{name} {values:?}");
                assert_eq!(image.physical, t.physical);
                compared += 1;
            }
        }
    }
    assert!(compared > 60, "{compared}");
}

/// The paper's model is the limit of a body that cannot slip: as the cross-flow
/// drag grows the planar body's forward turn approaches the paper's, the sideslip
/// and the turn-rate gap shrinking like C_lat^(−1/2) (a lateral force balanced by
/// a drag quadratic in u); at the preset's ordinary C_lat it is not negligible.
#[test]
fn the_planar_turn_tends_to_the_papers_as_the_body_stops_slipping() {
    let g = gait::find("rigid").unwrap();
    let planar = Model::planar(g);
    let mut values = planar.point("tan2010-sim", None).unwrap();
    planar.set(&mut values, "theta_b=20deg").unwrap();
    let stable = |r: &Report| *r.roots.iter().find(|t| t.physical && t.stability == Stability::Stable).unwrap();
    let paper = stable(&Model::paper(g).turns(&values[..g.parameters.len()]).unwrap());
    let mut rows = Vec::new();
    for c in [1.2f64, 1e2, 1e3, 1e4, 1e5, 1e6] {
        planar.set(&mut values, &format!("C_lat={c}")).unwrap();
        let t = stable(&planar.turns(&values).unwrap());
        let gap = (t.omega1 - paper.omega1).abs() / paper.omega1.abs();
        rows.push((c, gap, t.planar.unwrap().u.abs()));
    }
    println!("C_lat, |w1 - w1_paper|/|w1_paper|, |u|: {rows:?}");
    // at an ordinary cross-flow drag the assumption costs most of the turn rate
    assert!(rows[0].1 > 0.05, "{rows:?}");
    for w in rows[2..].windows(2) {
        let slope = |a: f64, b: f64| (b / a).ln() / (w[1].0 / w[0].0).ln();
        let (sg, su) = (slope(w[0].1, w[1].1), slope(w[0].2, w[1].2));
        assert!((-0.56..=-0.44).contains(&sg) && (-0.56..=-0.44).contains(&su), "slopes {sg}, {su}: {rows:?}");
    }
    assert!(rows[5].1 < 5e-3, "{rows:?}");
}
