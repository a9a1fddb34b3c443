//! Steady turns of the free planar body: O′ moves at `(u, v)` in the body frame
//! (`u` the sway across the heading, `v` the surge), the heading turns at `ω1`, and
//! on a steady turn all three are constant. Derivation and conventions:
//! `docs/planar.md`.
//!
//! Kirchhoff's equations of the body with the fluid's kinetic energy
//! `T = ½(M + m_x)u² + ½(M + m_z)v² + ½(J + J_a)ω1²`, in the body frame
//! (`J` the rotation by +90°, x′ → z′):
//!
//! ```text
//! (M + m_x) u̇ − (M + m_z) ω1 v = F_x − ½ρ S_lat (C_lat |u| + C_L |v|) u
//! (M + m_z) v̇ + (M + m_x) ω1 u = F_z − ½ρ S Cd v|v|
//! (J + J_a) ω̇1 + (m_z − m_x) u v = τ − γ ω1 − C_M ω1|ω1|
//! ```
//!
//! with the tail's reactive force `F_x`, `F_z` and moment `τ` (its own added mass
//! in them, through `u̇, v̇, ω̇1`). At a steady turn the period averages of the tail
//! are the generated [`GaitSpec::planar`] coefficients; multiplied by `2/m` like the
//! paper's balances, each equation is quadratic in `(ω1, v, u)` on every orthant of
//! the signs in the `|·|` terms. [`steady_turns`] solves each orthant's three
//! quadrics with [`fishturn_solver::planar::solve3`] and keeps the roots that lie in
//! their own orthant.
//!
//! # Stability
//!
//! Beat-averaged, `M̄ (u̇, v̇, ω̇1) = (m/2)·(sway, surge, yaw)` with the mass matrix
//! `M̄ = diag(M + m_x, M + m_z, J + J_a)` less the tail's mean added mass. A steady
//! turn is stable if every eigenvalue of `M̄⁻¹ (m/2) ∂(sway, surge, yaw)/∂(u, v, ω1)`
//! has a negative real part, unstable if every one has a positive real part, a
//! saddle if the signs are mixed, marginal if one is zero within `1e-10` of the
//! largest; the body is known, so there is no `depends_on_inertia`.

use fishturn_solver::planar::{balance3, describe3, refine3, solve3_scaled_in, Quadric, Verdict3};
use fishturn_solver::{Certificate, SolveError};
use serde::Serialize;

use crate::body::Body;
use crate::gait::{GaitSpec, PLANAR_TERMS};
use crate::turns::{certificate_name, Direction, Report, Stability, Turn, MAX_BEAT_RATIO, STRAIGHT_RADIUS};

/// The tail's period averages at constant `(ω1, v, u)`, in the paper's
/// normalisation (×2/m), on the monomials of [`crate::gait::PLANAR_MONOMIALS`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TailAverages {
    /// Surge (force along the heading): `F0..F9`.
    pub surge: [f64; PLANAR_TERMS],
    /// Yaw (moment about O′): `G0..G9`.
    pub yaw: [f64; PLANAR_TERMS],
    /// Sway (lateral force along x′): `L0..L9`.
    pub sway: [f64; PLANAR_TERMS],
    /// Mean added mass of the tail: rows surge, yaw, sway; columns the coefficients
    /// of `u̇, v̇, ω̇1`.
    pub added_mass: [[f64; 3]; 3],
}

impl TailAverages {
    /// From the generated [`GaitSpec::planar`] array.
    pub fn from_array(x: &[f64; crate::gait::PLANAR_LEN]) -> TailAverages {
        let group = |k: usize| -> [f64; PLANAR_TERMS] { std::array::from_fn(|i| x[k * PLANAR_TERMS + i]) };
        let m = |r: usize| -> [f64; 3] { std::array::from_fn(|i| x[3 * PLANAR_TERMS + 3 * r + i]) };
        TailAverages { surge: group(0), yaw: group(1), sway: group(2), added_mass: [m(0), m(1), m(2)] }
    }
}

/// The water and the paper's body constants a planar balance needs besides the
/// body: `m = πρb²/4` and the surge drag and linear yaw damping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Common {
    /// Tail width `b` (m).
    pub b: f64,
    /// Water density `ρ` (kg/m³).
    pub rho: f64,
    /// Surge drag coefficient `Cd`.
    pub cd: f64,
    /// Wetted area `S` (m²).
    pub s: f64,
    /// Linear yaw damping `γ` (N·m·s).
    pub gamma: f64,
}

impl Common {
    /// From a gait's parameter vector (its common parameters).
    pub fn of(g: &GaitSpec, values: &[f64]) -> Common {
        let p = |k: &str| values[g.index(k).expect("a common parameter")];
        Common { b: p("b"), rho: p("rho"), cd: p("Cd"), s: p("S"), gamma: p("gamma") }
    }

    /// The virtual mass per unit length `m = πρb²/4`.
    pub fn m(&self) -> f64 {
        std::f64::consts::PI * self.rho * self.b * self.b / 4.0
    }
}

/// The three balances of the planar body at one gait point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance {
    /// The tail's averages.
    pub tail: TailAverages,
    /// The water and the paper's body constants.
    pub common: Common,
    /// The body.
    pub body: Body,
}

/// Unknowns in the solver's order: `(ω1, v, u)`.
const W: usize = 0;
const V: usize = 1;
const U: usize = 2;

impl Balance {
    /// The balances of gait `g` at `values` with `body`.
    pub fn new(g: &GaitSpec, values: &[f64], body: Body) -> Balance {
        assert_eq!(values.len(), g.parameters.len(), "one value per parameter of gait `{}`", g.name);
        Balance { tail: TailAverages::from_array(&(g.planar)(values)), common: Common::of(g, values), body }
    }

    /// The three quadrics `[surge, yaw, sway]` in `(ω1, v, u)` on the orthant of the
    /// signs `s = (sign ω1, sign v, sign u)`, in the paper's normalisation.
    pub fn system(&self, s: [f64; 3]) -> [Quadric; 3] {
        let (c, b) = (&self.common, &self.body);
        let k = 2.0 / c.m();
        let (mut surge, mut yaw, mut sway) = (self.tail.surge, self.tail.yaw, self.tail.sway);
        // monomials 1, w, w², v, wv, v², u, wu, vu, u²
        surge[7] -= k * (b.mass + b.m_x);
        surge[5] -= 0.5 * k * c.rho * c.s * c.cd * s[V];
        yaw[8] -= k * (b.m_z - b.m_x);
        yaw[1] -= k * c.gamma;
        yaw[2] -= k * b.c_m * s[W];
        sway[4] += k * (b.mass + b.m_z);
        sway[9] -= 0.5 * k * c.rho * b.s_lat * b.c_lat * s[U];
        sway[8] -= 0.5 * k * c.rho * b.s_lat * b.c_l * s[V];
        [Quadric(surge), Quadric(yaw), Quadric(sway)]
    }

    /// Which signs matter: `ω1` with quadratic yaw damping, `v` with surge drag or
    /// lift, `u` with cross-flow drag.
    fn relevant(&self) -> [bool; 3] {
        let (c, b) = (&self.common, &self.body);
        [b.c_m > 0.0, c.cd * c.s > 0.0 || b.c_l * b.s_lat > 0.0, b.c_lat * b.s_lat > 0.0]
    }

    /// The beat-averaged mass matrix in `(u̇, v̇, ω̇1)`, rows sway, surge, yaw: the
    /// body's mass, inertia and added masses less the tail's mean added mass.
    pub fn mass_matrix(&self) -> [[f64; 3]; 3] {
        let (b, hm) = (&self.body, 0.5 * self.common.m());
        let [fm, gm, lm] = self.tail.added_mass;
        [
            [b.mass + b.m_x - hm * lm[0], -hm * lm[1], -hm * lm[2]],
            [-hm * fm[0], b.mass + b.m_z - hm * fm[1], -hm * fm[2]],
            [-hm * gm[0], -hm * gm[1], b.inertia + b.j_a - hm * gm[2]],
        ]
    }

    /// The linearisation `A` of the beat-averaged dynamics about `(ω1, v, u)`:
    /// `d/dt (δu, δv, δω1) = A (δu, δv, δω1)`.
    pub fn linearisation(&self, x: [f64; 3]) -> [[f64; 3]; 3] {
        let s = x.map(|c| if c < 0.0 { -1.0 } else { 1.0 });
        let [surge, yaw, sway] = self.system(s);
        let hm = 0.5 * self.common.m();
        // gradients in (w, v, u), reordered to (u, v, w)
        let row = |q: &Quadric| {
            let g = q.grad(x);
            [hm * g[U], hm * g[V], hm * g[W]]
        };
        let jac = [row(&sway), row(&surge), row(&yaw)];
        let m = nalgebra::Matrix3::from_fn(|i, j| self.mass_matrix()[i][j]);
        let j = nalgebra::Matrix3::from_fn(|i, k| jac[i][k]);
        let a = m.lu().solve(&j).unwrap_or_else(|| nalgebra::Matrix3::from_element(f64::NAN));
        std::array::from_fn(|i| std::array::from_fn(|k| a[(i, k)]))
    }

    /// The eigenvalues `(re, im)` of [`Balance::linearisation`], by real part
    /// ([`crate::numerics::eigen3`]).
    pub fn eigenvalues(&self, x: [f64; 3]) -> [[f64; 2]; 3] {
        crate::numerics::eigen3::eigenvalues(&self.linearisation(x))
    }
}

/// The stability class of eigenvalues (module documentation).
pub fn classify(ev: &[[f64; 2]; 3]) -> Stability {
    let size = ev.iter().map(|e| e[0].hypot(e[1])).fold(0.0f64, f64::max);
    if !size.is_finite() {
        return Stability::Marginal;
    }
    let tol = 1e-10 * size;
    if size == 0.0 || ev.iter().any(|e| e[0].abs() <= tol) {
        Stability::Marginal
    } else if ev.iter().all(|e| e[0] < 0.0) {
        Stability::Stable
    } else if ev.iter().all(|e| e[0] > 0.0) {
        Stability::Unstable
    } else {
        Stability::Saddle
    }
}

/// What the free planar body adds to a steady turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanarTurn {
    /// Sway velocity `u` (m/s): O′'s velocity across the heading, along x′.
    pub u: f64,
    /// Drift angle `β = atan2(u, v)` (rad): from the heading to O′'s velocity,
    /// positive towards x′.
    pub beta: f64,
    /// Speed of O′ along its path, `√(u² + v²)` (m/s).
    pub speed: f64,
    /// Eigenvalues `[re, im]` of the body's beat-averaged linearisation, by real part.
    pub eigenvalues: [[f64; 2]; 3],
}

/// How far a certificate is from the direct one (for the weakest of several).
fn rank(c: Certificate) -> u8 {
    match c {
        Certificate::Direct => 0,
        Certificate::Exhaustive => 1,
        Certificate::SecondElimination => 2,
        Certificate::ExtendedPrecision => 3,
        Certificate::Bezout => 4,
        Certificate::ExactCount => 5,
        Certificate::Uncertified => 6,
    }
}

/// A point of the list being built: a root, its residual and conditioning, the
/// signs of the orthant it was found in (NaN where it lies on every orthant's
/// boundary), and how many roots it stands for (1, or a cluster's count).
#[derive(Debug, Clone, Copy)]
struct Listed {
    x: [f64; 3],
    residual: f64,
    conditioning: f64,
    signs: [f64; 3],
    cluster: usize,
}

/// A root an orthant's solve reported, in that orthant.
#[derive(Debug, Clone, Copy)]
struct Found {
    x: [f64; 3],
    residual: f64,
    conditioning: f64,
    multiple: bool,
    signs: [f64; 3],
}

impl Balance {
    /// Whether the balances admit straight swimming for every `v`: the tail's mean
    /// moment and lateral force vanish identically on the line `ω1 = u = 0` (their
    /// coefficients of `1, v, v²` exactly zero, as at zero bias), where the body's
    /// terms vanish too.
    pub fn admits_straight(&self) -> bool {
        let t = &self.tail;
        [0, 3, 5].iter().all(|&k| t.yaw[k] == 0.0 && t.sway[k] == 0.0)
    }

    /// The straight-swimming roots `(0, v, 0)` where [`Balance::admits_straight`]:
    /// the surge balance alone, a quadratic in `v` on each half-line of `v`'s sign
    /// (the drag `v|v|`), solved in closed form. Empty where the surge balance
    /// vanishes identically on the line (a curve of solutions).
    fn straight_roots(&self, v_matters: bool) -> Vec<[f64; 3]> {
        let signs: &[f64] = if v_matters { &[1.0, -1.0] } else { &[1.0] };
        let mut out: Vec<[f64; 3]> = Vec::new();
        for &sv in signs {
            let [surge, _, _] = self.system([1.0, sv, 1.0]);
            let (c, b, a) = (surge.0[0], surge.0[3], surge.0[5]);
            let roots: Vec<f64> = if a != 0.0 {
                let disc = b * b - 4.0 * a * c;
                if disc < 0.0 {
                    Vec::new()
                } else {
                    // without cancellation: the larger root, the other from the product
                    let q = -0.5 * (b + disc.sqrt().copysign(b));
                    if q == 0.0 {
                        vec![0.0]
                    } else {
                        vec![q / a, c / q]
                    }
                }
            } else if b != 0.0 {
                vec![-c / b]
            } else {
                Vec::new()
            };
            for v in roots {
                // one Newton step with the residual in double-double: v to rounding
                let v = {
                    use twofloat::TwoFloat;
                    let (tv, ta, tb, tc) = (TwoFloat::from(v), TwoFloat::from(a), TwoFloat::from(b), TwoFloat::from(c));
                    let q = tc + (tb + ta * tv) * tv;
                    let d = b + 2.0 * a * v;
                    if d != 0.0 {
                        v - (q.hi() + q.lo()) / d
                    } else {
                        v
                    }
                };
                if !v_matters || v * sv >= 0.0 {
                    let p = [0.0, v, 0.0];
                    if !out.contains(&p) {
                        out.push(p);
                    }
                }
            }
        }
        out
    }
}

/// Every steady turn of the planar body of `balance`; `bias` and `omega0` as for
/// [`crate::turns::steady_turns`]. Each orthant of the signs that matter is solved
/// as three quadrics; a root counts only in its own orthant, where the quadrics are
/// the true balances. A root on an orthant boundary (a coordinate exactly zero,
/// as the solver reports one zero within rounding, or within `1e-13` of the root's
/// size on the wrong side) belongs to both orthants, where both systems agree: it
/// is kept once — two reports merge only where they are the same point to rounding
/// (4 ulp), or one ill-conditioned root that both report on the boundary their
/// orthants share, within its uncertainty; each is refined by Newton's method with
/// double-double residuals first where it lies near a boundary, so that distinct
/// roots however close stay apart.
///
/// Where the balances admit straight swimming ([`Balance::admits_straight`]), the
/// straight roots are found on their own (the surge balance in `v`, exact `ω1 = u =
/// 0`), whatever the conditioning of the turning roots around them; a reported
/// point near that line is refined, and taken for the straight root if it converges
/// to it, for a turning root if it converges off the line inside its orthant, and
/// dropped if it converges outside (a root of the orthant's system that is not a
/// steady turn). A point the solver reported as a multiple root stands for a
/// cluster: if it resolves into fewer distinct roots than two, the cluster cannot
/// be separated in double precision, the point carries its count
/// ([`Turn::cluster`]) and the report is not certified. The report is certified
/// when every orthant's solution is and every cluster is resolved.
pub fn steady_turns(balance: &Balance, bias: f64, omega0: Option<f64>) -> Result<Report, SolveError> {
    let relevant = balance.relevant();
    let axes: Vec<usize> = (0..3).filter(|&k| relevant[k]).collect();
    let mut found: Vec<Found> = Vec::new();
    let mut worst_certificate = Certificate::Direct;
    let mut verdict = "isolated";
    let mut at_infinity = 0;
    // one balance of the unknowns for every orthant (their systems differ in a few terms)
    let scaling = balance3(&balance.system([1.0; 3]));
    for mask in 0..(1usize << axes.len()) {
        let (mut s, mut region) = ([1.0; 3], [0i8; 3]);
        for (bit, &k) in axes.iter().enumerate() {
            let negative = mask >> bit & 1 == 1;
            s[k] = if negative { -1.0 } else { 1.0 };
            region[k] = if negative { -1 } else { 1 };
        }
        let sol = solve3_scaled_in(&balance.system(s), region, scaling)?;
        if rank(sol.certificate) > rank(worst_certificate) {
            worst_certificate = sol.certificate;
        }
        match sol.verdict {
            Verdict3::Isolated { at_infinity: n } => at_infinity = at_infinity.max(n),
            Verdict3::Curve => verdict = "curve",
            Verdict3::Surface => verdict = "surface",
            Verdict3::Inconsistent => {}
        }
        for r in &sol.roots {
            let x = r.point();
            let size = x.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            if axes.iter().all(|&k| x[k] * s[k] >= -1e-13 * size) {
                let residual = r.residual[0].max(r.residual[1]).max(r.residual[2]);
                found.push(Found { x, residual, conditioning: r.conditioning, multiple: r.multiple, signs: s });
            }
        }
    }
    let inside = |x: &[f64; 3], s: &[f64; 3]| {
        let size = x.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        axes.iter().all(|&k| x[k] * s[k] >= -1e-13 * size)
    };
    let size_of = |x: &[f64; 3]| x.iter().fold(f64::MIN_POSITIVE, |m, c| m.max(c.abs()));
    let describe = |x: [f64; 3], s: [f64; 3]| {
        let r = describe3(&balance.system(s), x);
        (x, r.residual[0].max(r.residual[1]).max(r.residual[2]), r.conditioning)
    };
    let mut points: Vec<Listed> = Vec::new();
    let mut unresolved = false;
    let straight = balance.admits_straight().then(|| balance.straight_roots(relevant[V]));
    if let Some(line) = &straight {
        for &q in line {
            let s = [1.0, if q[V] < 0.0 { -1.0 } else { 1.0 }, 1.0];
            let (x, residual, conditioning) = describe(q, s);
            // (on the line: in every orthant of its v)
            points.push(Listed { x, residual, conditioning, signs: [f64::NAN, s[V], f64::NAN], cluster: 1 });
        }
    }
    // the same point to rounding (two reports of a root on an orthant boundary)
    let same = |a: &[f64; 3], b: &[f64; 3]| {
        let size = size_of(a).max(size_of(b));
        (0..3).all(|k| (a[k] - b[k]).abs() <= 4.0 * f64::EPSILON * size)
    };
    // the reports of one orthant that fall onto each straight root (more than one: a
    // cluster that refinement could not separate)
    let mut onto: Vec<([f64; 3], [f64; 3], usize)> = Vec::new();
    // clusters on the line: the straight root that stands for one, and at least how many
    let mut line_clusters: Vec<([f64; 3], usize)> = Vec::new();
    for f in &found {
        let mut cluster = if f.multiple { 2 } else { 1 };
        let size = size_of(&f.x);
        let near_line = |x: &[f64; 3]| x[W].abs() <= 1e-6 * size && x[U].abs() <= 1e-6 * size;
        let near_boundary = axes.iter().any(|&k| f.x[k].abs() <= 1e-6 * size);
        let eqs = balance.system(f.signs);
        let x = match &straight {
            Some(line) if near_line(&f.x) => {
                let y = refine3(&eqs, f.x);
                let on_line = |x: &[f64; 3]| x[W].abs() <= 1e-15 * size && x[U].abs() <= 1e-15 * size;
                // the line roots the point may stand for: within its uncertainty, from
                // its conditioning (the rounding of the coordinates over it)
                let radius = (1e-15 / f.conditioning.max(1e-300)).min(1e-3) * size;
                let nearby = line.iter().filter(|q| (0..3).all(|k| (q[k] - f.x[k]).abs() <= radius.max(1e-12 * size)));
                let mut stands_for = nearby.count();
                let nearest = |y: &[f64; 3]| {
                    line.iter().min_by(|a, b| (a[V] - y[V]).abs().total_cmp(&(b[V] - y[V]).abs())).copied()
                };
                let kept = if on_line(&y) {
                    if let Some(q) = nearest(&y) {
                        match onto.iter_mut().find(|o| o.0 == q && o.1 == f.signs) {
                            Some(o) => o.2 += 1,
                            None => onto.push((q, f.signs, 1)),
                        }
                    }
                    None
                } else if inside(&y, &f.signs) {
                    stands_for += 1;
                    Some(y)
                } else {
                    None
                };
                if f.multiple && stands_for < 2 {
                    unresolved = true;
                } else {
                    // resolved: the roots it stood for are each simple
                    cluster = 1;
                }
                match kept {
                    Some(y) => y,
                    None => {
                        // (a cluster the straight root stands for)
                        if let (true, Some(q)) = (cluster > 1, nearest(&y)) {
                            line_clusters.push((q, cluster));
                        }
                        continue;
                    }
                }
            }
            _ if near_boundary => {
                let y = refine3(&eqs, f.x);
                if inside(&y, &f.signs) && y.iter().all(|c| c.is_finite()) {
                    y
                } else {
                    f.x
                }
            }
            _ => f.x,
        };
        let (x, residual, conditioning) =
            if x == f.x { (f.x, f.residual, f.conditioning) } else { describe(x, f.signs) };
        // a root on the boundary of two orthants, found in both: the same point to
        // rounding, or — ill-conditioned — within its uncertainty where both reports
        // lie on the boundary they share
        let on_boundary = |y: &[f64; 3], k: usize| y[k].abs() <= 1e-13 * size_of(y);
        let duplicate = |p: &Listed| {
            if same(&p.x, &x) {
                return true;
            }
            // (the axes the two orthants differ in: both points on that boundary)
            let mut shared = axes.iter().copied().filter(|&k| p.signs[k] != f.signs[k]).peekable();
            if shared.peek().is_none() {
                return false;
            }
            let radius =
                (1e-15 / conditioning.min(p.conditioning).max(1e-300)).min(1e-6) * size_of(&x).max(size_of(&p.x));
            shared.all(|k| on_boundary(&x, k) && on_boundary(&p.x, k))
                && (0..3).all(|k| (p.x[k] - x[k]).abs() <= radius)
        };
        match points.iter_mut().find(|p| duplicate(p)) {
            Some(p) if residual < p.residual => {
                *p = Listed { x, residual, conditioning, signs: f.signs, cluster: p.cluster.max(cluster) }
            }
            Some(p) => p.cluster = p.cluster.max(cluster),
            None => points.push(Listed { x, residual, conditioning, signs: f.signs, cluster }),
        }
    }
    // two or more reports of one orthant onto one straight root: a cluster of as many
    for o in onto.iter().filter(|o| o.2 > 1) {
        unresolved = true;
        line_clusters.push((o.0, o.2));
    }
    for (q, n) in line_clusters {
        if let Some(p) = points.iter_mut().find(|p| p.x == q) {
            p.cluster = p.cluster.max(n);
        }
    }
    let mut roots: Vec<Turn> = points
        .iter()
        .map(|p| Turn {
            cluster: (p.cluster > 1).then_some(p.cluster),
            ..turn(balance, p.x, p.residual, p.conditioning, bias, omega0)
        })
        .collect();
    roots.sort_by(|a, b| b.settles().cmp(&a.settles()).then(b.v.total_cmp(&a.v)).then(a.omega1.total_cmp(&b.omega1)));
    let certified = worst_certificate != Certificate::Uncertified && !unresolved;
    Ok(Report {
        roots,
        verdict,
        at_infinity,
        certified,
        certificate: if certified { certificate_name(worst_certificate) } else { "uncertified" },
    })
}

/// Every steady turn of the planar body of gait `g` at `values` with `body`.
pub fn gait_turns(g: &GaitSpec, values: &[f64], body: &Body) -> Result<Report, SolveError> {
    let balance = Balance::new(g, values, *body);
    let omega0 = g.index("f").map(|i| std::f64::consts::TAU * values[i]);
    steady_turns(&balance, g.bias_sign(values), omega0)
}

fn turn(balance: &Balance, x: [f64; 3], residual: f64, crossing: f64, bias: f64, omega0: Option<f64>) -> Turn {
    let [w1, v, u] = x;
    let speed = v.hypot(u);
    let beat_ratio = omega0.map(|w0| w1.abs() / w0);
    let straight = w1 == 0.0 || speed / w1.abs() > STRAIGHT_RADIUS;
    // signed as the paper's R = v/ω1: the sign of v·ω1
    let sign = if v * w1 < 0.0 { -1.0 } else { 1.0 };
    let (radius, period) =
        if straight { (None, None) } else { (Some(sign * speed / w1.abs()), Some(std::f64::consts::TAU / w1.abs())) };
    let direction = match radius {
        None => Direction::Straight,
        Some(_) if bias == 0.0 => {
            if w1 > 0.0 {
                Direction::Ccw
            } else {
                Direction::Cw
            }
        }
        Some(r) => {
            if -r.signum() == bias.signum() {
                Direction::TowardBias
            } else {
                Direction::AwayFromBias
            }
        }
    };
    let eigenvalues = balance.eigenvalues(x);
    Turn {
        omega1: w1,
        v,
        radius,
        period,
        physical: v > 0.0,
        direction,
        stability: classify(&eigenvalues),
        residual,
        crossing,
        beat_ratio,
        valid: beat_ratio.map(|r| r <= MAX_BEAT_RATIO),
        cluster: None,
        planar: Some(PlanarTurn { u, beta: u.atan2(v), speed, eigenvalues }),
    }
}
