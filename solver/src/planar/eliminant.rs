//! The elimination of two unknowns from three quadrics: the frame (hidden unknown
//! and shear), the normal form, the eliminant of degree 8 with its rounding scale,
//! the candidates it gives, the certificate's bookkeeping, and the degenerate cases.

use std::ops::{Add, Mul, Sub};

use twofloat::TwoFloat;

use super::polish::{copy_of_double3, solve_3x3, tangency3, Found3, System};
use super::{others, Quadric, Root3, Solution3, Verdict3, LIN, QUAD};
use crate::few::Few;
use crate::univariate::{horner_extended, horner_with_scale, isolate, isolate_by_descartes, max_roots_in, Isolation};
use crate::{solve, Certificate, Quadratic, Verdict};

/// Capacity of the eliminant's root structure (degree ≤ 8; see [`Isolation`]).
const CAP: usize = 32;
/// `|E|` below this fraction of its rounding scale: the sign of `E` is unknown.
const ROUNDING: f64 = 1e-12;
/// The same in double-double arithmetic.
const EXTENDED_ROUNDING: f64 = 1e-26;
/// The rounding error of the eliminant's computation is below about `100 ε` of its
/// magnitude scale; a normal form whose leading block is `I + Δ` adds about
/// `16 |Δ|` (the eliminant of a system perturbed by `Δ`): the scale is inflated by
/// `1 + 16|Δ| / (100 ε)`.
const DELTA_WEIGHT: f64 = 16.0 / (100.0 * f64::EPSILON);
/// Largest width of a cluster, relative to its abscissa (at least 1 in the
/// balanced coordinates), whose parity certifies it: a near-double root's.
const NARROW: f64 = 1e-6;
/// Bézout's number of three quadrics.
const BEZOUT: usize = 8;
/// Conditioning below which a found point may be a pair of close solutions met as
/// one: the Bézout proof starts on both sides of it too.
const SPLIT: f64 = 1e-3;

/// The arithmetic of the eliminant: `f64`, its magnitudes, or double-double.
/// (`Clone`, not `Copy`: the exact count ([`super::exact`]) runs the same eliminant
/// on big integers; for the floating types a clone is a copy.)
pub(super) trait Ring: Clone + Default + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {}
impl<T: Clone + Default + Add<Output = T> + Sub<Output = T> + Mul<Output = T>> Ring for T {}

/// A polynomial in `t` of degree ≤ 8, ascending coefficients.
pub(super) type Poly<T> = [T; 9];

fn padd<T: Ring>(a: &Poly<T>, b: &Poly<T>) -> Poly<T> {
    // (plain loops, not `array::from_fn`: this runs on every orthant of the fish)
    let mut out = a.clone();
    for (o, y) in out.iter_mut().zip(b) {
        *o = o.clone() + y.clone();
    }
    out
}

/// A coefficient with the magnitude of its terms: `(x, m)`. Sums and products act
/// on both, and a difference adds the magnitudes, so that one pass of
/// [`eliminant`] gives its coefficients and their rounding scale.
#[derive(Debug, Clone, Copy, Default)]
struct WithMagnitude(f64, f64);

impl Add for WithMagnitude {
    type Output = WithMagnitude;
    fn add(self, o: WithMagnitude) -> WithMagnitude {
        WithMagnitude(self.0 + o.0, self.1 + o.1)
    }
}

impl Sub for WithMagnitude {
    type Output = WithMagnitude;
    fn sub(self, o: WithMagnitude) -> WithMagnitude {
        WithMagnitude(self.0 - o.0, self.1 + o.1)
    }
}

impl Mul for WithMagnitude {
    type Output = WithMagnitude;
    fn mul(self, o: WithMagnitude) -> WithMagnitude {
        WithMagnitude(self.0 * o.0, self.1 * o.1)
    }
}

/// The product of polynomials of degrees at most `da` and `db` (`da + db ≤ 8`).
#[inline]
fn pmul<T: Ring>(a: &Poly<T>, da: usize, b: &Poly<T>, db: usize) -> Poly<T> {
    let mut out: Poly<T> = std::array::from_fn(|_| T::default());
    for i in 0..=da {
        for j in 0..=db {
            out[i + j] = out[i + j].clone() + a[i].clone() * b[j].clone();
        }
    }
    out
}

/// The eliminant `E(t)` of a normal form (module documentation of `planar`, step 4)
/// with `A_j`, `B_j` of degree 1 and `C_j` of degree 2 in `t` (on
/// [`WithMagnitude`], the magnitudes of its terms alongside).
pub(super) fn eliminant<T: Ring>(a: &[Poly<T>; 3], b: &[Poly<T>; 3], c: &[Poly<T>; 3]) -> Poly<T> {
    let sub = |x: &Poly<T>, y: &Poly<T>| -> Poly<T> {
        let mut out = x.clone();
        for (o, y) in out.iter_mut().zip(y) {
            *o = o.clone() - y.clone();
        }
        out
    };
    let neg = |x: &Poly<T>| -> Poly<T> {
        let mut out = x.clone();
        for o in out.iter_mut() {
            *o = T::default() - o.clone();
        }
        out
    };
    // degrees: A, B 1; C 2; p1, q1, p2, q2 2; r1, r2 3; p3, q3 3; r3 4
    let m = |x: &Poly<T>, dx: usize, y: &Poly<T>, dy: usize| pmul(x, dx, y, dy);
    let [a1, a2, a3] = a;
    let [b1, b2, b3] = b;
    let [c1, c2, c3] = c;
    let p1 = sub(&sub(&m(a2, 1, b2, 1), &m(a3, 1, b1, 1)), c2);
    let q1 = padd(&sub(&padd(&sub(&m(a2, 1, b1, 1), &m(a1, 1, b2, 1)), &m(b2, 1, b2, 1)), &m(b1, 1, b3, 1)), c1);
    let r1 = sub(&padd(&sub(&m(a2, 1, c1, 2), &m(a1, 1, c2, 2)), &m(b2, 1, c2, 2)), &m(b1, 1, c3, 2));
    let p2 = sub(&sub(&padd(&sub(&m(a1, 1, a3, 1), &m(a2, 1, a2, 1)), &m(a2, 1, b3, 1)), &m(a3, 1, b2, 1)), c3);
    let q2 = padd(&sub(&m(a3, 1, b1, 1), &m(a2, 1, b2, 1)), c2);
    let r2 = sub(&padd(&sub(&m(a3, 1, c1, 2), &m(a2, 1, c2, 2)), &m(b3, 1, c2, 2)), &m(b2, 1, c3, 2));
    let p3 = neg(&padd(&m(&p1, 2, a2, 1), &m(&q1, 2, a3, 1)));
    let q3 = sub(&sub(&r1, &m(&p1, 2, b2, 1)), &m(&q1, 2, b3, 1));
    let r3 = neg(&padd(&m(&p1, 2, c2, 2), &m(&q1, 2, c3, 2)));
    let d1 = sub(&m(&q2, 2, &r3, 4), &m(&r2, 3, &q3, 3));
    let d2 = sub(&m(&p2, 2, &r3, 4), &m(&r2, 3, &p3, 3));
    let d3 = sub(&m(&p2, 2, &q3, 3), &m(&q2, 2, &p3, 3));
    padd(&sub(&m(&p1, 2, &d1, 6), &m(&q1, 2, &d2, 6)), &m(&r1, 3, &d3, 5))
}

/// The hidden unknown `a`, its orientation and the shear: `x_a = σ t + s₁ p + s₂ q`,
/// `x_b = p`, `x_c = q` with `(b, c)` the other unknowns in order. In a region
/// where `a` has the sign `σ` and `b`, `c` signs of their own, the shears are chosen
/// with `−σ s₁ x_b ≥ 0`, `−σ s₂ x_c ≥ 0` there (zero for an unrestricted one), so that
/// `t = σ(x_a − s₁ x_b − s₂ x_c) ≥ 0` at every point of the region: only the half-line
/// of the eliminant matters ([`Frame::positive`]).
#[derive(Debug, Clone, Copy)]
struct Frame {
    axis: usize,
    sign: f64,
    s: [f64; 2],
    /// Whether only `t ≥ 0` matters.
    positive: bool,
    /// The origin of `(t, p, q)`: `x = centre + T (t, p, q)` (zero but in a centred
    /// elimination, which conditions an eliminant whose solutions lie far from the
    /// origin against their spread).
    centre: [f64; 3],
}

/// Dyadic shear magnitudes (exact products).
const SHEARS: [[f64; 2]; 6] = [[0.5, 0.25], [0.25, 0.5], [0.5, 0.5], [1.0, 0.5], [0.5, 1.0], [0.25, 0.25]];
/// Signs of the shears where no region fixes them.
const FREE_SIGNS: [[f64; 2]; 6] = [[1.0, 1.0], [-1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0]];

impl Frame {
    /// The frame of hidden unknown `axis` with the `k`-th of [`SHEARS`]: in a region
    /// the orientation and the shears' signs are the region's (the type
    /// documentation), elsewhere [`FREE_SIGNS`].
    fn sheared(axis: usize, region: [i8; 3], k: usize, centre: [f64; 3]) -> Frame {
        let positive = region[axis] != 0;
        let sign = if region[axis] < 0 { -1.0 } else { 1.0 };
        let [b, c] = others(axis);
        let mag = SHEARS[k];
        let s = if positive {
            // −σ s_k x_k ≥ 0 in the region: s_k of the sign of −σ·sign(x_k), zero if x_k is free
            let shear = |m: f64, r: i8| if r == 0 { 0.0 } else { -sign * f64::from(r) * m };
            [shear(mag[0], region[b]), shear(mag[1], region[c])]
        } else {
            [FREE_SIGNS[k][0] * mag[0], FREE_SIGNS[k][1] * mag[1]]
        };
        Frame { axis, sign, s, positive, centre }
    }

    fn others(&self) -> [usize; 2] {
        others(self.axis)
    }

    /// `T` with `x = T·(t, p, q)`.
    fn matrix(&self) -> [[f64; 3]; 3] {
        let [b, c] = self.others();
        let mut t = [[0.0; 3]; 3];
        t[self.axis][0] = self.sign;
        t[self.axis][1] = self.s[0];
        t[self.axis][2] = self.s[1];
        t[b][1] = 1.0;
        t[c][2] = 1.0;
        t
    }

    fn hidden(&self, x: [f64; 3]) -> f64 {
        let [b, c] = self.others();
        let d: [f64; 3] = std::array::from_fn(|k| x[k] - self.centre[k]);
        self.sign * (d[self.axis] - self.s[0] * d[b] - self.s[1] * d[c])
    }

    fn point(&self, t: f64, p: f64, q: f64) -> [f64; 3] {
        let [b, c] = self.others();
        let mut x = self.centre;
        x[self.axis] += self.sign * t + self.s[0] * p + self.s[1] * q;
        x[b] += p;
        x[c] += q;
        x
    }

    /// The exact certificate ([`super::exact`]) in this frame: every proved real
    /// ball whose `t` lies where the frame counts (`t ≥ 0` in a region, else
    /// anywhere), as many as the integer eliminant's real roots there, each decided
    /// in or out of the region; the roots, polished, and the exact eliminant's
    /// degree (Bézout's number less the solutions at infinity), if so.
    fn exact_count(
        &self,
        eqs: &System,
        real: &[([f64; 3], f64)],
        region: [i8; 3],
        exact: &ExactCell,
    ) -> Option<(Vec<Root3>, usize)> {
        // |Δt| ≤ (1 + |s₁| + |s₂|) r over a ball of radius r (max norm), and the
        // rounding of t's own computation
        let width = 1.0 + self.s[0].abs() + self.s[1].abs();
        let mut counted = 0;
        for &(x, r) in real {
            let t = self.hidden(x);
            let size = x.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            let reach = width * r * 1.001 + 4.0 * f64::EPSILON * width * size;
            if !self.positive || t > reach {
                counted += 1;
            } else if t >= -reach {
                // a ball across t = 0: neither counted nor excluded
                return None;
            }
            if !decided_in_region(x, r, region) {
                return None;
            }
        }
        let exact = self.exact(eqs, exact)?;
        if exact.real_roots? != counted {
            return None;
        }
        Some((polished(eqs, real), exact.rounded.len() - 1))
    }

    /// This frame's exact eliminant ([`super::exact`]), computed once into `cell`;
    /// `None` about a centre (its frame is not dyadic).
    fn exact<'a>(&self, eqs: &System, cell: &'a ExactCell) -> Option<&'a super::exact::Exact> {
        if self.centre != [0.0; 3] {
            return None;
        }
        cell.get_or_init(|| super::exact::exact(eqs, &self.matrix(), self.positive)).as_ref()
    }

    fn same(&self, other: &Frame) -> bool {
        self.axis == other.axis && self.sign == other.sign && self.s == other.s && self.centre == other.centre
    }

    /// A quadric in `(t, p, q)`: the frame's substitution, by the formulas of a shear
    /// after the unknowns are put in the order `(a, b, c)`; with `abs`, the same on
    /// absolute values (the magnitudes of the new coefficients' terms).
    fn substitute(&self, e: &Quadric, abs: bool) -> Quadric {
        let [b, c] = self.others();
        let a = self.axis;
        let f = |v: f64| if abs { v.abs() } else { v };
        let e = &translated(e, self.centre, abs);
        // coefficient of x_i x_j, of x_i, in the quadric's order
        let lin = |i: usize| f(e.0[LIN[i]]);
        let quad = |i: usize, j: usize| f(e.0[QUAD[i][j]]);
        let (sg, s1, s2) = (f(self.sign), f(self.s[0]), f(self.s[1]));
        let (la, lb, lc) = (lin(a), lin(b), lin(c));
        let (aa, ab, ac, bb, bc, cc) = (quad(a, a), quad(a, b), quad(a, c), quad(b, b), quad(b, c), quad(c, c));
        Quadric([
            f(e.0[0]),
            sg * la,
            aa,
            lb + s1 * la,
            sg * (ab + 2.0 * s1 * aa),
            bb + s1 * ab + s1 * s1 * aa,
            lc + s2 * la,
            sg * (ac + 2.0 * s2 * aa),
            bc + s2 * ab + s1 * ac + 2.0 * s1 * s2 * aa,
            cc + s2 * ac + s2 * s2 * aa,
        ])
    }
}

/// `e(centre + x)`: the constant its value at the centre, the linear part its
/// gradient there; with `abs`, the magnitudes of those terms.
fn translated(e: &Quadric, centre: [f64; 3], abs: bool) -> Quadric {
    if centre == [0.0; 3] {
        return *e;
    }
    let c = &e.0;
    let [x, y, z] = centre;
    let mut out = *e;
    if abs {
        let a = |v: f64| v.abs();
        out.0[0] = e.magnitude(centre);
        out.0[1] = a(c[1]) + a(2.0 * c[2] * x) + a(c[4] * y) + a(c[7] * z);
        out.0[3] = a(c[3]) + a(c[4] * x) + a(2.0 * c[5] * y) + a(c[8] * z);
        out.0[6] = a(c[6]) + a(c[7] * x) + a(c[8] * y) + a(2.0 * c[9] * z);
        for k in [2, 4, 5, 7, 8, 9] {
            out.0[k] = a(c[k]);
        }
    } else {
        let g = e.grad(centre);
        out.0[0] = e.eval(centre);
        out.0[1] = g[0];
        out.0[3] = g[1];
        out.0[6] = g[2];
    }
    out
}

/// `e(centre + x)` with its constant and linear coefficients computed in
/// double-double and rounded once.
fn translated_exactly(e: &Quadric, centre: [f64; 3]) -> Quadric {
    let dd = TwoFloat::from;
    let c = &e.0;
    let [x, y, z] = centre.map(dd);
    let value = dd(c[0])
        + x * (dd(c[1]) + dd(c[2]) * x + dd(c[4]) * y + dd(c[7]) * z)
        + y * (dd(c[3]) + dd(c[5]) * y + dd(c[8]) * z)
        + z * (dd(c[6]) + dd(c[9]) * z);
    let two = dd(2.0);
    let gx = dd(c[1]) + two * dd(c[2]) * x + dd(c[4]) * y + dd(c[7]) * z;
    let gy = dd(c[3]) + dd(c[4]) * x + two * dd(c[5]) * y + dd(c[8]) * z;
    let gz = dd(c[6]) + dd(c[7]) * x + dd(c[8]) * y + two * dd(c[9]) * z;
    let f = |v: TwoFloat| v.hi() + v.lo();
    let mut out = *e;
    out.0[0] = f(value);
    out.0[1] = f(gx);
    out.0[3] = f(gy);
    out.0[6] = f(gz);
    out
}

/// The equations in a frame, and `C⁻¹` with its conditioning `|Δ|` (see
/// [`inverse`]) for their coefficients of `p², pq, q²`; `None` if `C` is singular.
fn sheared_with_inverse(eqs: &System, f: &Frame) -> Option<(System, [[f64; 3]; 3], f64)> {
    let sheared = eqs.map(|e| f.substitute(&e, false));
    let c: [[f64; 3]; 3] = std::array::from_fn(|i| [sheared[i].0[5], sheared[i].0[8], sheared[i].0[9]]);
    inverse(&c).map(|(w, delta)| (sheared, w, delta))
}

/// `C⁻¹` and its conditioning `|Δ| = max|C⁻¹C − I|` (with the rounding of that
/// product); `None` if singular.
#[allow(clippy::needless_range_loop)]
fn inverse(c: &[[f64; 3]; 3]) -> Option<([[f64; 3]; 3], f64)> {
    let mut w = [[0.0; 3]; 3];
    for (j, col) in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].iter().enumerate() {
        let x = solve_3x3(c, *col)?;
        for i in 0..3 {
            w[i][j] = x[i];
        }
    }
    let mut delta = 0.0f64;
    for j in 0..3 {
        for k in 0..3 {
            let prod: f64 = (0..3).map(|i| w[j][i] * c[i][k]).sum();
            let mag: f64 = (0..3).map(|i| (w[j][i] * c[i][k]).abs()).sum();
            let id = if j == k { 1.0 } else { 0.0 };
            delta = delta.max((prod - id).abs() + 2.0 * f64::EPSILON * mag);
        }
    }
    delta.is_finite().then_some((w, delta))
}

/// The equations in a frame and the inverse of their leading block.
type Sheared = (System, [[f64; 3]; 3]);

/// The frame of hidden unknown `axis` whose leading block is best conditioned, and
/// that conditioning, with the equations in it and the leading block's inverse
/// (`None`: no frame has a regular block). In a region (`region[axis] ≠ 0`) the
/// orientation and the shears' signs are the region's and only `t ≥ 0` matters;
/// elsewhere any signs.
fn frame(eqs: &System, axis: usize, region: [i8; 3], centre: [f64; 3]) -> (Frame, f64, Option<Sheared>) {
    let region = if centre == [0.0; 3] { region } else { [0; 3] };
    let (positive, sign) = (region[axis] != 0, if region[axis] < 0 { -1.0 } else { 1.0 });
    let mut best = (Frame { axis, sign, s: [0.0; 2], positive, centre }, f64::INFINITY, None);
    for k in 0..SHEARS.len() {
        let f = Frame::sheared(axis, region, k, centre);
        if let Some((sheared, w, delta)) = sheared_with_inverse(eqs, &f) {
            if delta < best.1 {
                best = (f, delta, Some((sheared, w)));
            }
        }
        // well conditioned already: no need to look further
        if best.1 < 1e-14 {
            return best;
        }
    }
    if !best.1.is_finite() || best.1 > 1e-10 {
        // the unsheared frame, if it is better (a region keeps its half-line)
        let f = Frame { axis, sign, s: [0.0; 2], positive, centre };
        if let Some((sheared, w, delta)) = sheared_with_inverse(eqs, &f) {
            if delta < best.1 {
                best = (f, delta, Some((sheared, w)));
            }
        }
    }
    best
}

/// Largest `|t|` (balanced coordinates) at which an eliminant whose every other
/// coefficient is lost to rounding must still have a certain sign for its roots to
/// count as at infinity.
const FAR: f64 = 1024.0;

/// Whether the eliminant keeps a certain sign, that of its leading kept term, from
/// beyond its roots out to [`FAR`] (on both sides, or the positive one): its
/// coefficients taken as zero (below rounding) are uncertain, and their uncertainty
/// grows faster with `|t|` than the kept terms, so roots they govern must lie
/// beyond `FAR`, where they count as at infinity.
fn far_certain(c: &[f64], scale: &Poly<f64>, threshold: f64, positive: bool, value: impl Fn(f64) -> f64) -> bool {
    let n = c.len() - 1;
    let lead = c[n];
    // a bound beyond every root of the kept polynomial (Cauchy)
    let mut b = c[..n].iter().fold(0.0f64, |m, x| m.max((x / lead).abs())) + 1.0;
    let sides: &[f64] = if positive { &[1.0] } else { &[1.0, -1.0] };
    loop {
        for &side in sides {
            let t = side * b;
            let v = value(t);
            let want = if side > 0.0 || n.is_multiple_of(2) { lead } else { -lead };
            if v.abs() <= threshold * horner_with_scale(&[], scale, t).1 || (v < 0.0) != (want < 0.0) {
                return false;
            }
        }
        if b >= FAR {
            return true;
        }
        b = (4.0 * b).min(FAR);
    }
}

/// A critical point of the eliminant is only located to rounding: the true minimum
/// of `|E|` can lie next to it, and touch zero (a double root) where `|E|` at the
/// computed point is small but certain. With `δ` the critical point's uncertainty
/// (`E'` there and the rounding of `E'`, over `E''`), `|E|` there must exceed its own
/// rounding plus `|E'|δ + |E''|δ²` for the minimum to be certainly away from zero;
/// else the critical point becomes a narrow cluster of even parity, out to where the
/// sign is certain on both sides — found (a double root, counting two) or not
/// certified. `c` is the kept eliminant, `scale` its rounding scale's polynomial.
fn near_doubles<const N: usize>(
    iso: &mut Isolation<N>,
    c: &[f64],
    scale: &Poly<f64>,
    eval: impl Fn(f64) -> (f64, f64),
    threshold: f64,
) {
    let n = c.len() - 1;
    let mut d1 = [0.0; 9];
    let mut s1 = [0.0; 9];
    for k in 1..=n {
        d1[k - 1] = k as f64 * c[k];
    }
    for k in 1..9 {
        s1[k - 1] = k as f64 * scale[k];
    }
    let critical: Vec<f64> = iso.critical.as_slice().to_vec();
    for tc in critical {
        let (f, s) = eval(tc);
        let inside = |x: f64| iso.clusters.as_slice().iter().any(|cl| cl.lo <= x && x <= cl.hi);
        if f.abs() <= threshold * s || inside(tc) {
            continue;
        }
        let (e1, e2) = crate::univariate::horner(&d1[..n.max(1)], tc);
        let s1v = horner_with_scale(&[], &s1, tc).1;
        let delta = (e1.abs() + 1e-14 * s1v) / e2.abs().max(f64::MIN_POSITIVE);
        if f.abs() > 1e-10 * s || f.abs() > threshold * s + e1.abs() * delta + e2.abs() * delta * delta {
            continue;
        }
        let mut w = delta.max(1e-15 * tc.abs().max(f64::MIN_POSITIVE));
        let certain = |x: f64| {
            let (g, sg) = eval(x);
            g.abs() > threshold * sg && (g < 0.0) == (f < 0.0)
        };
        let mut ok = false;
        for _ in 0..60 {
            if certain(tc - w) && certain(tc + w) {
                ok = true;
                break;
            }
            w *= 4.0;
        }
        if !ok {
            iso.unsure = true;
            continue;
        }
        iso.clusters.try_push(crate::univariate::Cluster { lo: tc - w, hi: tc + w, odd: false });
        iso.doubtful.try_push(tc);
    }
    // (a cluster or abscissa lost to a full list: not certain)
    iso.unsure |= iso.clusters.lost || iso.doubtful.lost;
}

/// The root structure of an eliminant that is the constant `e0` within rounding:
/// no root, if its sign is certain out to [`FAR`] (the dropped coefficients'
/// rounding included); else nothing is certain.
fn constant_isolation(e0: f64, scale: &Poly<f64>, threshold: f64) -> Isolation<CAP> {
    let mut iso = Isolation::default();
    let s = horner_with_scale(&[], scale, FAR).1;
    iso.unsure = e0.abs() <= threshold * s;
    iso
}

/// The root structure of the double eliminant `r` (of degree ≥ 0) by the knots:
/// [`isolate`], the sign out to [`FAR`] and the near-double critical points.
fn double_isolation(r: &[f64], scale: &Poly<f64>, positive: bool) -> Isolation<CAP> {
    if r.len() == 1 {
        return constant_isolation(r[0], scale, ROUNDING);
    }
    let eval = |u: f64| horner_with_scale(r, scale, u);
    let mut iso = isolate(r, scale, eval, ROUNDING, positive);
    iso.unsure |= !far_certain(r, scale, ROUNDING, positive, |u| eval(u).0);
    near_doubles(&mut iso, r, scale, eval, ROUNDING);
    iso
}

/// Where an accepted point lies in the root structure of an elimination.
enum Region {
    Simple(usize),
    Cluster(usize),
    None,
}

/// The sheared equations, the normal form, the eliminant and its root structure.
struct Elimination {
    frame: Frame,
    /// The equations in `(t, p, q)`.
    sheared: System,
    /// The normal form's `A_j`, `B_j`, `C_j` (degrees 1, 1, 2 in `t`).
    nf: NormalForm<f64>,
    /// Magnitude scale of the eliminant's coefficients.
    scale: Poly<f64>,
    degree: usize,
    iso: Isolation<CAP>,
    /// The eliminant's coefficients (rounded from double-double in an extended
    /// elimination): the Bézout certificate's starts.
    coefficients: Poly<f64>,
}

/// A normal form's `A_j`, `B_j`, `C_j` as polynomials in `t`.
type NormalForm<T> = ([Poly<T>; 3], [Poly<T>; 3], [Poly<T>; 3]);

/// The normal form of `sheared` by `w` (`C⁻¹`), in the arithmetic of `T`; `lift`
/// turns a coefficient into `T` (its magnitude for the scale).
fn normal_form<T: Ring + Copy>(sheared: &System, w: &[[T; 3]; 3], lift: impl Fn(f64) -> T) -> NormalForm<T> {
    // monomials in (t, p, q): 1, t, t², p, tp, p², q, tq, pq, q²
    // (plain loops: `array::from_fn`'s closures are not always inlined, and this runs
    // on every orthant of the fish)
    let part = |idx: &[usize]| -> [Poly<T>; 3] {
        let mut out = [[T::default(); 9]; 3];
        for (j, o) in out.iter_mut().enumerate() {
            for i in 0..3 {
                for (k, &m) in idx.iter().enumerate() {
                    o[k] = o[k] + w[j][i] * lift(sheared[i].0[m]);
                }
            }
        }
        out
    };
    (part(&[3, 4]), part(&[6, 7]), part(&[0, 1, 2]))
}

impl Elimination {
    /// The elimination with hidden unknown `axis` (in `region`, see [`frame`]);
    /// `None` if the eliminant vanishes identically (a common component) or no frame
    /// has a regular leading block. `Err(())` if, in a region, the region is
    /// certainly free of solutions (Descartes: the eliminant's coefficients on the
    /// half-line have one certain sign).
    fn new(eqs: &System, axis: usize, region: [i8; 3]) -> Result<Option<Box<Elimination>>, ()> {
        Elimination::centred(eqs, axis, region, [0.0; 3], false)
    }

    /// [`Elimination::new`], isolating by Descartes' rule where it can
    /// ([`isolate_by_descartes`]; the fallbacks isolate again by the knots,
    /// [`Elimination::with_knots`]).
    fn first(eqs: &System, axis: usize, region: [i8; 3]) -> Result<Option<Box<Elimination>>, ()> {
        Elimination::centred(eqs, axis, region, [0.0; 3], true)
    }

    /// The same elimination with the knots' isolation (critical points, clusters,
    /// doubtful abscissae: what the exhaustive pass needs), if it was isolated by
    /// Descartes' rule.
    fn with_knots(&self) -> Elimination {
        let iso = if self.iso.by_descartes {
            double_isolation(&self.coefficients[..=self.degree], &self.scale, self.frame.positive)
        } else {
            self.iso
        };
        Elimination { iso, ..*self }
    }

    /// The eliminant in the best-conditioned frame of `axis`, its roots not
    /// isolated (`iso` empty, `degree` Bézout's): the start of [`Elimination::centred`],
    /// and, where every coefficient is lost to rounding, still a source of starts
    /// for the Bézout certificate (its companion's eigenvalues). `None` if no frame
    /// has a regular leading block.
    fn raw(eqs: &System, axis: usize, region: [i8; 3], centre: [f64; 3]) -> Option<Box<Elimination>> {
        let (frame, delta, Some((sheared, w))) = frame(eqs, axis, region, centre) else { return None };
        let magnitude = eqs.map(|e| frame.substitute(&e, true));
        let nf = normal_form(&sheared, &w, |x| x);
        let wabs = w.map(|r| r.map(f64::abs));
        let mag = normal_form(&magnitude, &wabs, |x| x);
        // the eliminant and the magnitudes of its terms in one pass
        let pair = |v: &[Poly<f64>; 3], m: &[Poly<f64>; 3]| -> [Poly<WithMagnitude>; 3] {
            let mut out = [[WithMagnitude::default(); 9]; 3];
            for j in 0..3 {
                for k in 0..9 {
                    out[j][k] = WithMagnitude(v[j][k], m[j][k]);
                }
            }
            out
        };
        let both = eliminant(&pair(&nf.0, &mag.0), &pair(&nf.1, &mag.1), &pair(&nf.2, &mag.2));
        let inflate = 1.0 + DELTA_WEIGHT * delta;
        let (mut coefficients, mut scale) = ([0.0; 9], [0.0; 9]);
        for k in 0..9 {
            coefficients[k] = both[k].0;
            scale[k] = both[k].1 * inflate;
        }
        Some(Box::new(Elimination {
            frame,
            sheared,
            nf,
            scale,
            degree: BEZOUT,
            iso: Isolation::default(),
            coefficients,
        }))
    }

    /// [`Elimination::new`] about `centre` (on the whole line unless it is the origin);
    /// with `quick`, by Descartes' rule where it answers.
    fn centred(
        eqs: &System,
        axis: usize,
        region: [i8; 3],
        centre: [f64; 3],
        quick: bool,
    ) -> Result<Option<Box<Elimination>>, ()> {
        // (the elimination is large, some 4 kB: it is boxed and changed in place, not moved)
        let Some(mut elim) = Elimination::raw(eqs, axis, region, centre) else { return Ok(None) };
        let (e, scale) = (elim.coefficients, elim.scale);
        // a coefficient is zero when it is below the rounding noise of its computation
        let Some(degree) = (0..=BEZOUT).rev().find(|&k| e[k].abs() > 1e-13 * scale[k]) else {
            // every coefficient within the rounding of double arithmetic (a large
            // cancellation, or a badly conditioned leading block): the elimination in
            // double-double, if its coefficients stand out of its own rounding
            return Ok(elim.extended(eqs).map(Box::new));
        };
        let r = &e[..=degree];
        if elim.frame.positive {
            // Descartes on t ≥ 0: every coefficient of certain sign, all the same
            let certain = |k: usize| e[k].abs() > ROUNDING * scale[k] || (e[k] == 0.0 && scale[k] == 0.0);
            // (every coefficient, the dropped ones too: a coefficient lost to rounding
            // may have either sign; a plain loop, this runs for every orthant)
            let (mut all_certain, mut any_positive, mut any_negative) = (true, false, false);
            for (k, &ek) in e.iter().enumerate() {
                all_certain &= certain(k);
                any_positive |= ek > 0.0;
                any_negative |= ek < 0.0;
            }
            if all_certain && e[0] != 0.0 && !(any_positive && any_negative) {
                return Err(());
            }
            // a root within rounding of t = 0: the whole line
            if !certain(0) || e[0] == 0.0 {
                elim.frame.positive = false;
            }
        }
        // on the half-line with every coefficient kept, Descartes' rule first (it
        // proves simple, separated roots at a tenth of the knots' cost)
        elim.degree = degree;
        let positive = elim.frame.positive;
        if !(quick && positive && degree == BEZOUT && isolate_by_descartes(&e, &scale, ROUNDING, &mut elim.iso)) {
            elim.iso = double_isolation(r, &scale, positive);
        }
        if degree < BEZOUT {
            // a coefficient lost to rounding is at infinity only if it vanishes in
            // double-double too (a structural zero); else it was a cancelled one, and the
            // double-double eliminant is the one to use
            return Ok(Some(elim.extended(eqs).map(Box::new).unwrap_or(elim)));
        }
        Ok(Some(elim))
    }

    /// The same elimination in double-double arithmetic: the frame's transformation,
    /// the normal form (with `C⁻¹` from double-double solves) and the eliminant.
    fn extended(&self, eqs: &System) -> Option<Elimination> {
        let exact = self.extended_coefficients(eqs)?;
        self.extended_from(exact)
    }

    /// The eliminant's coefficients in double-double arithmetic.
    #[allow(clippy::needless_range_loop)]
    fn extended_coefficients(&self, eqs: &System) -> Option<Poly<TwoFloat>> {
        let dd = TwoFloat::from;
        let t = self.frame.matrix();
        // the transformation in double-double: A' = Mᵀ A M, M = diag(1, T)
        let sheared_dd: [[TwoFloat; 10]; 3] = eqs.map(|e| {
            let a = translated(&e, self.frame.centre, false).matrix();
            let mut m = [[dd(0.0); 4]; 4];
            m[0][0] = dd(1.0);
            for i in 0..3 {
                for j in 0..3 {
                    m[i + 1][j + 1] = dd(t[i][j]);
                }
            }
            let mut out = [[dd(0.0); 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    let mut s = dd(0.0);
                    for k in 0..4 {
                        for l in 0..4 {
                            s += m[k][i] * dd(a[k][l]) * m[l][j];
                        }
                    }
                    out[i][j] = s;
                }
            }
            let two = dd(2.0);
            [
                out[0][0],
                two * out[0][1],
                out[1][1],
                two * out[0][2],
                two * out[1][2],
                out[2][2],
                two * out[0][3],
                two * out[1][3],
                two * out[2][3],
                out[3][3],
            ]
        });
        // C and its inverse in double-double (Cramer's rule)
        let c: [[TwoFloat; 3]; 3] = std::array::from_fn(|i| [sheared_dd[i][5], sheared_dd[i][8], sheared_dd[i][9]]);
        let det = |m: &[[TwoFloat; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(&c);
        if d.hi() == 0.0 {
            return None;
        }
        let mut w = [[dd(0.0); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let mut m = c;
                for (k, row) in m.iter_mut().enumerate() {
                    row[j] = if k == i { dd(1.0) } else { dd(0.0) };
                }
                // (C⁻¹)[j][i] = det(C with column j replaced by e_i) / det C
                w[j][i] = crate::double_double::div(det(&m), d);
            }
        }
        let part = |idx: &[usize]| -> [Poly<TwoFloat>; 3] {
            std::array::from_fn(|j| {
                let mut out = [dd(0.0); 9];
                for i in 0..3 {
                    for (k, &m) in idx.iter().enumerate() {
                        out[k] += w[j][i] * sheared_dd[i][m];
                    }
                }
                out
            })
        };
        let (a, b, cc) = (part(&[3, 4]), part(&[6, 7]), part(&[0, 1, 2]));
        Some(eliminant(&a, &b, &cc))
    }

    /// [`Elimination::extended`]'s part before the isolation.
    fn extended_from(&self, exact: Poly<TwoFloat>) -> Option<Elimination> {
        let degree = (0..=BEZOUT).rev().find(|&k| exact[k].hi().abs() > EXTENDED_ROUNDING * self.scale[k])?;
        let rounded: Poly<f64> = std::array::from_fn(|k| exact[k].hi() + exact[k].lo());
        let r = &rounded[..=degree];
        let iso = if degree == 0 {
            constant_isolation(rounded[0], &self.scale, EXTENDED_ROUNDING)
        } else {
            let scale = |u: f64| horner_with_scale(&[], &self.scale, u).1;
            let value = |u: f64| horner_extended(&exact[..=degree], u);
            let mut iso = isolate(r, &self.scale, |u| (value(u), scale(u)), EXTENDED_ROUNDING, self.frame.positive);
            iso.unsure |= !far_certain(r, &self.scale, EXTENDED_ROUNDING, self.frame.positive, value);
            near_doubles(&mut iso, r, &self.scale, |u| (value(u), scale(u)), EXTENDED_ROUNDING);
            iso
        };
        Some(Elimination { degree, iso, coefficients: rounded, ..*self })
    }

    /// Starting points for the Bézout certificate ([`super::bezout`]): the complex
    /// roots of the eliminant (its companion matrix's eigenvalues), each lifted by
    /// the kernel of the linear forms at that `t`.
    fn complex_starts(&self) -> Vec<[nalgebra::Complex<f64>; 3]> {
        self.starts_from(&self.coefficients[..=self.degree], false)
    }

    /// [`Self::complex_starts`] from the eliminant `e` of this frame (ascending); with
    /// `conics`, each real root also lifted through the sheared conics.
    fn starts_from(&self, e: &[f64], conics: bool) -> Vec<[nalgebra::Complex<f64>; 3]> {
        use nalgebra::Complex;
        let d = e.len() - 1;
        if d == 0 || e[d] == 0.0 {
            return vec![];
        }
        let companion = nalgebra::DMatrix::from_fn(d, d, |i, j| {
            if i == 0 {
                -e[d - 1 - j] / e[d]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        // (nalgebra's `complex_eigenvalues` iterates until convergence, without a
        // limit: the companion of a near-even sextic, roots in ± pairs, kept its
        // shifted QR going for 16 s (`solver/tests/planar.rs`,
        // `a_companion_whose_qr_iteration_stalls_ends`); a limit of 100 iterations
        // per eigenvalue, and no starts — no Bézout certificate — when it is not met)
        if companion.iter().any(|x| !x.is_finite()) {
            return vec![];
        }
        let Some(schur) = nalgebra::linalg::Schur::try_new(companion, f64::EPSILON, 100 * d) else {
            return vec![];
        };
        let roots = schur.complex_eigenvalues();
        let at = |p: &Poly<f64>, t: Complex<f64>| p.iter().rev().fold(Complex::from(0.0), |acc, &c| acc * t + c);
        let (a, b, c) = &self.nf;
        let mut out = Vec::with_capacity(d);
        for &t in roots.iter() {
            let [a1, a2, a3] = [at(&a[0], t), at(&a[1], t), at(&a[2], t)];
            let [b1, b2, b3] = [at(&b[0], t), at(&b[1], t), at(&b[2], t)];
            let [c1, c2, c3] = [at(&c[0], t), at(&c[1], t), at(&c[2], t)];
            let p1 = a2 * b2 - a3 * b1 - c2;
            let q1 = a2 * b1 - a1 * b2 + b2 * b2 - b1 * b3 + c1;
            let r1 = a2 * c1 - a1 * c2 + b2 * c2 - b1 * c3;
            let p2 = a1 * a3 - a2 * a2 + a2 * b3 - a3 * b2 - c3;
            let q2 = a3 * b1 - a2 * b2 + c2;
            let r2 = a3 * c1 - a2 * c2 + b3 * c2 - b2 * c3;
            let p3 = -(p1 * a2 + q1 * a3);
            let q3 = r1 - p1 * b2 - q1 * b3;
            let r3 = -(p1 * c2 + q1 * c3);
            let l = [[p1, q1, r1], [p2, q2, r2], [p3, q3, r3]];
            let cross = |u: &[Complex<f64>; 3], v: &[Complex<f64>; 3]| {
                [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            };
            let best = [(0, 1), (0, 2), (1, 2)]
                .iter()
                .map(|&(i, j)| cross(&l[i], &l[j]))
                .max_by(|u, v| u[2].norm().total_cmp(&v[2].norm()));
            let Some(k) = best else { continue };
            if k[2].norm() == 0.0 {
                continue;
            }
            let (p, q) = (k[0] / k[2], k[1] / k[2]);
            // x = centre + T (t, p, q)
            let tm = self.frame.matrix();
            let x: [Complex<f64>; 3] = std::array::from_fn(|r| {
                Complex::from(self.frame.centre[r]) + t * tm[r][0] + p * tm[r][1] + q * tm[r][2]
            });
            if x.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
                out.push(x);
            }
            // with `conics`, at a real root also every real intersection of two of the
            // sheared conics there: the kernel lifts through the normal form, which a
            // badly conditioned leading block spoils, the conics do not (for the exact
            // eliminants' roots, the last starts)
            if conics && t.im.abs() <= 1e-8 * t.norm() && t.re.is_finite() {
                self.every_candidate(t.re, |x| out.push(x.map(Complex::from)));
            }
        }
        out
    }

    /// The three linear forms `(p_k, q_k, r_k)` at `t` (module documentation, step 4).
    fn rows(&self, t: f64) -> [[f64; 3]; 3] {
        let at = |p: &Poly<f64>| horner_with_scale(p, &[0.0; 9], t).0;
        let (a, b, c) = &self.nf;
        let [a1, a2, a3] = [at(&a[0]), at(&a[1]), at(&a[2])];
        let [b1, b2, b3] = [at(&b[0]), at(&b[1]), at(&b[2])];
        let [c1, c2, c3] = [at(&c[0]), at(&c[1]), at(&c[2])];
        let p1 = a2 * b2 - a3 * b1 - c2;
        let q1 = a2 * b1 - a1 * b2 + b2 * b2 - b1 * b3 + c1;
        let r1 = a2 * c1 - a1 * c2 + b2 * c2 - b1 * c3;
        let p2 = a1 * a3 - a2 * a2 + a2 * b3 - a3 * b2 - c3;
        let q2 = a3 * b1 - a2 * b2 + c2;
        let r2 = a3 * c1 - a2 * c2 + b3 * c2 - b2 * c3;
        let p3 = -(p1 * a2 + q1 * a3);
        let q3 = r1 - p1 * b2 - q1 * b3;
        let r3 = -(p1 * c2 + q1 * c3);
        [[p1, q1, r1], [p2, q2, r2], [p3, q3, r3]]
    }

    /// The one solution at a simple root `t`: `(p, q, 1)` spans the kernel of the
    /// linear forms, from the best-conditioned pair; `None` where every pair is
    /// ill-conditioned (two solutions share `t`).
    fn kernel(&self, t: f64) -> Option<[f64; 3]> {
        let l = self.rows(t);
        let cross = |a: &[f64; 3], b: &[f64; 3]| {
            [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        };
        let norm = |a: &[f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let mut best = (0.0, [0.0; 3]);
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let k = cross(&l[i], &l[j]);
            let size = norm(&l[i]) * norm(&l[j]);
            let quality = if size > 0.0 { k[2].abs() / size } else { 0.0 };
            if quality > best.0 {
                best = (quality, k);
            }
        }
        let (quality, k) = best;
        (quality > 1e-6).then(|| self.frame.point(t, k[0] / k[2], k[1] / k[2]))
    }

    /// Every real intersection of two of the conics `P_i(t, ·, ·)`, as points: the
    /// first pair whose solution set is finite, else every pair's.
    fn every_candidate(&self, t: f64, mut each: impl FnMut([f64; 3])) {
        let conic = |e: &Quadric| {
            let c = &e.0;
            Quadratic([c[0] + t * (c[1] + t * c[2]), c[3] + c[4] * t, c[5], c[6] + c[7] * t, c[8], c[9]])
        };
        let conics = self.sheared.map(|e| conic(&e));
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let Ok(sol) = solve(&conics[i], &conics[j]) else { continue };
            for r in &sol.roots {
                each(self.frame.point(t, r.x, r.y));
            }
            if matches!(sol.verdict, Verdict::Isolated { .. }) {
                return;
            }
        }
    }

    /// Every candidate at every root and critical point of the eliminant.
    fn exhaust(&self, mut each: impl FnMut([f64; 3])) {
        let iso = &self.iso;
        let ts = iso.simple.as_slice().iter().map(|b| b.u).chain(iso.doubtful.as_slice().iter().copied());
        for t in ts.chain(iso.critical.as_slice().iter().copied()) {
            self.every_candidate(t, &mut each);
        }
    }

    fn region(&self, x: [f64; 3]) -> Region {
        let t = self.frame.hidden(x);
        let within = |lo: f64, hi: f64| lo <= t && t <= hi;
        if let Some(i) = self.iso.simple.as_slice().iter().position(|b| within(b.lo, b.hi)) {
            Region::Simple(i)
        } else if let Some(j) = self.iso.clusters.as_slice().iter().position(|c| within(c.lo, c.hi)) {
            Region::Cluster(j)
        } else {
            Region::None
        }
    }

    /// The roots among the accepted points, by region, and whether they account for
    /// every real root of the eliminant (see the module documentation, step 8).
    /// A simple root marked `outside` is known to lie outside the region: it needs no point.
    fn assemble(&self, eqs: &System, found: &Found3, outside: &[bool]) -> (Vec<Root3>, bool) {
        const NONE: usize = usize::MAX;
        let iso = &self.iso;
        let points = found.points.as_slice();
        let worst = |r: &Root3| r.residual[0].max(r.residual[1]).max(r.residual[2]);
        let mut simple = [NONE; CAP];
        let mut cluster_of = [NONE; 16];
        let mut stray: Few<usize, 16> = Few::new();
        for (i, r) in points.iter().enumerate() {
            match self.region(r.point()) {
                Region::Simple(b) => {
                    if simple[b] == NONE || worst(r) < worst(&points[simple[b]]) {
                        simple[b] = i;
                    }
                }
                Region::Cluster(j) => cluster_of[i] = j,
                // (on the half-line's other side the isolation says nothing)
                Region::None if !self.frame.positive || self.frame.hidden(r.point()) >= 0.0 => stray.try_push(i),
                Region::None => {}
            }
        }
        let mut certified = !iso.unsure && !found.overflow;
        let mut roots = Vec::with_capacity(8);
        // a verified solution whose abscissa is on the isolated line, in no bracket
        // and no cluster, is a root of the eliminant the isolation did not see (a double root of the
        // double-double eliminant judged of certain sign, seen in the double class):
        // the isolation is wrong there, so nothing is certain; the point is kept
        if stray.len > 0 || stray.lost {
            certified = false;
            for &i in stray.as_slice() {
                if !roots.iter().any(|s| super::polish::same3(s, &points[i])) {
                    roots.push(points[i]);
                }
            }
        }
        for (b, &i) in simple[..iso.simple.len].iter().enumerate() {
            match i {
                NONE if outside.get(b).copied().unwrap_or(false) => {}
                NONE => certified = false,
                i => roots.push(Root3 { multiple: false, ..points[i] }),
            }
        }
        // (the double eliminant, for the bound on each cluster's roots: computed once,
        // and only when there is a cluster)
        let e: Poly<f64> = if iso.clusters.len > 0 { eliminant(&self.nf.0, &self.nf.1, &self.nf.2) } else { [0.0; 9] };
        for (j, c) in iso.clusters.as_slice().iter().enumerate() {
            let first = roots.len();
            let refined = |r: &Root3| match (!r.multiple).then(|| tangency3(eqs, r)).flatten() {
                Some(t) => Root3 { multiple: true, ..t },
                None => *r,
            };
            let mut here: Few<Root3, 16> = Few::new();
            points.iter().enumerate().filter(|&(i, _)| cluster_of[i] == j).for_each(|(_, r)| here.push(refined(r)));
            here.items[..here.len].sort_by_key(|r| !r.multiple);
            for r in here.as_slice() {
                match roots[first..].iter_mut().find(|s| super::polish::same3(s, r) || copy_of_double3(s, r)) {
                    Some(s) if !s.multiple && (r.multiple || worst(r) < worst(s)) => *s = *r,
                    Some(_) => {}
                    None => roots.push(*r),
                }
            }
            let count: usize = roots[first..].iter().map(|r| if r.multiple { 2 } else { 1 }).sum();
            // an empty cluster is not known free of real solutions; and a cluster's
            // parity says how many solutions it holds only where it is the narrow
            // neighbourhood of a near-double root, not a stretch of the line where
            // the eliminant is lost to rounding
            let narrow = c.hi - c.lo <= NARROW * c.lo.abs().max(c.hi.abs()).max(1.0);
            if (count % 2 == 1) != c.odd || count == 0 || !narrow {
                certified = false;
            } else {
                // and the points found must be as many as the eliminant's roots there
                // can be: two double solutions on one abscissa (a fourfold root) have
                // the parity of one (the double eliminant bounds it: its coefficients
                // are within ROUNDING of the scale, whichever isolation was used)
                if count < max_roots_in(&e[..=self.degree], &self.scale, c.lo, c.hi, ROUNDING) {
                    certified = false;
                }
            }
        }
        (roots, certified)
    }
}

/// Whether two equations are proportional (or one is zero): `|p·q|² ≥ |p|²|q|²`
/// within `1e-26` (the cross products below `1e-13` of `|p||q|`).
fn proportional(p: &Quadric, q: &Quadric) -> bool {
    let (mut pp, mut qq, mut pq) = (0.0, 0.0, 0.0);
    for i in 0..10 {
        pp += p.0[i] * p.0[i];
        qq += q.0[i] * q.0[i];
        pq += p.0[i] * q.0[i];
    }
    pp == 0.0 || qq == 0.0 || pp * qq - pq * pq <= 1e-26 * pp * qq
}

fn closed(roots: Vec<Root3>, verdict: Verdict3, certificate: Certificate) -> Solution3 {
    Solution3 { roots, verdict, certificate }
}

/// The axes to hide, in order of preference: the region's restricted ones first
/// (each gives a half-line), then the others.
fn axes(region: [i8; 3]) -> [usize; 3] {
    let mut a = [0, 1, 2];
    a.sort_by_key(|&k| region[k] == 0);
    a
}

/// A frame's exact eliminant, computed when first needed.
type ExactCell = std::cell::OnceCell<Option<super::exact::Exact>>;

/// The proved real solutions, each polished in its own ball (simple and distinct
/// from the others by the proof: never merged, however close two are).
fn polished(eqs: &System, real: &[([f64; 3], f64)]) -> Vec<Root3> {
    real.iter().map(|&(x, r)| super::polish::polish_in_ball(eqs, x, r)).collect()
}

/// Whether every point of the ball of radius `r` (max norm) about `x` is on the same
/// side of the region's boundary as [`in_region`] draws it (within its margin).
fn decided_in_region(x: [f64; 3], r: f64, region: [i8; 3]) -> bool {
    let size = x.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    // over the ball, the size varies by at most r, the margin by 1e-13 r
    let slack = r + 1e-13 * (size + r);
    (0..3).all(|k| region[k] == 0 || (x[k] * f64::from(region[k]) + 1e-13 * size).abs() > slack * 1.001)
}

/// Whether `x` is in the closed region (a coordinate of the wrong sign within
/// `1e-13` of the point's size counts as on the boundary).
pub(crate) fn in_region(x: [f64; 3], region: [i8; 3]) -> bool {
    in_region_within(x, region, 1e-13)
}

/// [`in_region`] with the boundary's width `margin` (relative to the point's size).
fn in_region_within(x: [f64; 3], region: [i8; 3], margin: f64) -> bool {
    let size = x.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    (0..3).all(|k| region[k] == 0 || x[k] * f64::from(region[k]) >= -margin * size)
}

/// Solve the normalised, balanced system in `region` (signs of the unknowns, 0 for
/// one that may have either): every root there.
///
/// A region whose own answer is not certified takes the whole space's, if that is:
/// a complete list of every real solution, kept where it lies in the region, is
/// complete for the region too. (In the constructed cases the region's
/// certificates failed mostly where a solution lies on the region's boundary — a
/// root of the eliminant at the end of its half-line — or where the region holds
/// none, while the whole space certified.)
pub(crate) fn solve_scaled(eqs: &System, region: [i8; 3]) -> Solution3 {
    let mut sol = solve_all(eqs, region, 0);
    if !sol.certified() && region != [0; 3] {
        let whole = solve_all(eqs, [0; 3], 0);
        if whole.certified() {
            sol = whole;
        }
    }
    sol.roots.retain(|r| in_region(r.point(), region));
    sol
}

/// `depth` 0 for the system itself; inside a centred solve ([`solve_centred`]),
/// which does not centre again, [`CANDIDATES`] or [`FULL`].
fn solve_all(eqs: &System, region: [i8; 3], depth: u8) -> Solution3 {
    // degenerate structure first
    let zero = eqs.iter().filter(|e| e.is_zero()).count();
    if eqs.iter().any(|e| !e.is_zero() && e.is_constant()) {
        return closed(vec![], Verdict3::Inconsistent, Certificate::Direct);
    }
    let pairs = [(0, 1), (0, 2), (1, 2)].map(|(i, j)| proportional(&eqs[i], &eqs[j]));
    if zero >= 2 || pairs.iter().all(|&p| p) {
        return closed(vec![], Verdict3::Surface, Certificate::Direct);
    }
    if zero == 1 || pairs.iter().any(|&p| p) {
        return closed(vec![], Verdict3::Curve, Certificate::Direct);
    }
    if let Some(sol) = plane(eqs) {
        return sol;
    }
    let order = axes(region);
    let first = match Elimination::first(eqs, order[0], region) {
        Err(()) => return closed(vec![], Verdict3::Isolated { at_infinity: 0 }, Certificate::Direct),
        Ok(Some(e)) => e,
        // the eliminant lost to rounding (solutions far from the origin against their
        // spread), or no regular frame: about a centre near the solutions
        Ok(None) => return second_only(eqs, region, order, depth),
    };
    let verdict = Verdict3::Isolated { at_infinity: BEZOUT.saturating_sub(first.degree) };
    let mut found = Found3::default();
    // a simple root whose one solution is clearly outside the region (a coordinate of
    // the wrong sign beyond 1e-6 of its size, far beyond the kernel's error) needs
    // no polishing: it is accounted for, and not a root here
    let mut outside = [false; CAP];
    for (i, b) in first.iso.simple.as_slice().iter().enumerate() {
        match first.kernel(b.u) {
            Some(x) if !in_region_within(x, region, 1e-6) => outside[i] = true,
            Some(x) => found.polish(eqs, x),
            None => first.every_candidate(b.u, |x| found.polish(eqs, x)),
        }
    }
    for &t in first.iso.doubtful.as_slice() {
        first.every_candidate(t, |x| found.polish(eqs, x));
    }
    let (roots, certified) = first.assemble(eqs, &found, &outside);
    if certified {
        return closed(roots, verdict, Certificate::Direct);
    }
    look_again(eqs, &first, found, verdict, region, order, depth)
}

/// The fallbacks of the certificate, each with every root found so far.
#[cold]
#[inline(never)]
fn look_again(
    eqs: &System,
    first: &Elimination,
    mut found: Found3,
    verdict: Verdict3,
    region: [i8; 3],
    order: [usize; 3],
    depth: u8,
) -> Solution3 {
    let first = &first.with_knots();
    first.exhaust(|x| found.polish(eqs, x));
    let (roots, certified) = first.assemble(eqs, &found, &[]);
    if certified {
        return closed(roots, verdict, Certificate::Exhaustive);
    }
    if depth == CANDIDATES {
        return uncertified(eqs, std::iter::once(first), &found, verdict);
    }
    let mut others: Vec<Box<Elimination>> = Vec::new();
    for &axis in &order[1..] {
        match Elimination::new(eqs, axis, region) {
            // another hidden unknown finds the region empty
            Err(()) => return closed(vec![], verdict, Certificate::SecondElimination),
            Ok(Some(e)) => others.push(e),
            Ok(None) => {}
        }
    }
    for e in &others {
        e.exhaust(|x| found.polish(eqs, x));
    }
    // every elimination's assembly of the points found, the first certified
    let second = |found: &Found3| {
        others.iter().map(|e| &**e).chain(std::iter::once(first)).find_map(|e| {
            let (roots, certified) = e.assemble(eqs, found, &[]);
            certified.then(|| closed(roots, verdict, Certificate::SecondElimination))
        })
    };
    if let Some(sol) = second(&found) {
        return sol;
    }
    // the system moved to the centre of the points found (or near a solution) and
    // scaled to their spread: candidates, where solutions lie far from the origin
    // against their spread (its certificate is not the original's: the move rounds,
    // and a double root of the original need not survive that rounding as a real one)
    if depth == 0 && add_centred(eqs, &mut found, CANDIDATES) {
        if let Some(sol) = second(&found) {
            return sol;
        }
    }
    let extended = first.extended(eqs);
    if let Some(e) = &extended {
        e.exhaust(|x| found.polish(eqs, x));
        let (roots, certified) = e.assemble(eqs, &found, &[]);
        if certified {
            let verdict = Verdict3::Isolated { at_infinity: BEZOUT.saturating_sub(e.degree) };
            return closed(roots, verdict, Certificate::ExtendedPrecision);
        }
    }
    // Bézout: the eight complex solutions, each proved in a ball of its own
    let frames: Vec<&Elimination> = std::iter::once(first).chain(others.iter().map(|e| &**e)).collect();
    let counting = Counting::new(&frames, order, region);
    let prover = eliminant_prover(eqs, &frames, &extended);
    if let Some(sol) = proved_complete(eqs, prover.clone(), found_starts(eqs, &found), &frames, &counting, region) {
        return sol;
    }
    // the solutions of a block structure the mix of the equations hides (`super::block`)
    let block = if depth == 0 { super::block::starts(eqs) } else { Vec::new() };
    if !block.is_empty() {
        let mut starts = found_starts(eqs, &found);
        starts.extend(block);
        if let Some(sol) = proved_complete(eqs, prover.clone(), starts, &frames, &counting, region) {
            return sol;
        }
    }
    // the last resort: the centred solve with every fallback of its own (its Bézout
    // proves close pairs of solutions far from the origin, well apart about their
    // centre, whose points the starts then hold)
    if depth == 0 && add_centred(eqs, &mut found, FULL) {
        if let Some(sol) = second(&found) {
            return sol;
        }
        let starts = found_starts(eqs, &found);
        if let Some(sol) = proved_complete(eqs, prover, starts, &frames, &counting, region) {
            return sol;
        }
    }
    uncertified(eqs, std::iter::once(first).chain(others.iter().map(|e| &**e)).chain(extended.iter()), &found, verdict)
}

/// [`solve_all`]'s `depth` in a centred solve: its first elimination's candidates only.
const CANDIDATES: u8 = 1;
/// [`solve_all`]'s `depth` in a centred solve: every fallback of its own.
const FULL: u8 = 2;

/// The roots of the system moved to the centre of the points found (or near a
/// solution, [`newton_centre`]) and scaled to their spread, solved at `depth`,
/// polished into `found`; whether the centred solve gave an answer.
fn add_centred(eqs: &System, found: &mut Found3, depth: u8) -> bool {
    let centre = centroid(found).unwrap_or_else(|| newton_centre(eqs));
    let Some(sol) = solve_centred(eqs, centre, spread(found), depth) else { return false };
    for r in &sol.roots {
        found.polish(eqs, r.point());
    }
    true
}

/// The Bézout prover fed the first of its starts: the eliminants' complex roots
/// (`frames`' and the extended one's); every round of a case goes on from it.
fn eliminant_prover(eqs: &System, frames: &[&Elimination], extended: &Option<Elimination>) -> super::bezout::Prover {
    let mut prover = super::bezout::Prover::new(eqs);
    for e in frames.iter().copied().chain(extended.iter()) {
        prover.add(eqs, &e.complex_starts());
    }
    prover
}

/// The Bézout certificate's starts after the eliminants' ([`eliminant_prover`]):
/// every verified point and both sides of every nearly singular one.
fn found_starts(eqs: &System, found: &Found3) -> Vec<[nalgebra::Complex<f64>; 3]> {
    // every real point already verified: a companion's eigenvalues are only
    // starts, and two of them may lead Newton to one solution while another is
    // never reached (the proof is the same whatever the start)
    let mut starts: Vec<[nalgebra::Complex<f64>; 3]> =
        found.points.as_slice().iter().map(|r| r.point().map(nalgebra::Complex::from)).collect();
    // and both sides of every nearly singular one: a pair of close solutions that
    // Newton's method met as one point
    for r in found.points.as_slice().iter().filter(|r| r.conditioning < SPLIT) {
        starts.extend(super::bezout::split_starts(eqs, r.point()));
    }
    starts
}

/// Not certified: every root an elimination accepts.
fn uncertified<'a>(
    eqs: &System,
    eliminations: impl Iterator<Item = &'a Elimination>,
    found: &Found3,
    verdict: Verdict3,
) -> Solution3 {
    let mut roots: Vec<Root3> = Vec::new();
    for e in eliminations {
        for r in e.assemble(eqs, found, &[]).0 {
            if !roots.iter().any(|s| super::polish::same3(s, &r)) {
                roots.push(r);
            }
        }
    }
    closed(roots, verdict, Certificate::Uncertified)
}

/// The frames of the exact certificate, each with its exact eliminant computed at
/// most once in a case, whatever the Bézout calls and rounds (and only when the frames before it
/// do not count): the eliminations', then the two unequal shears of every hidden
/// unknown, then its other shears (an eliminant with a multiple root does not
/// count, and two solutions that share `t` in one frame — the zero-bias
/// structure's mirror pairs (x, y, z), (−x, y, −z) where s₁x + s₂z = 0, or two
/// solutions of short dyadic coordinates — need not in another; one case in 10⁶
/// shared a `t` in each of the first six).
struct Counting {
    frames: Vec<Frame>,
    exact: Vec<ExactCell>,
}

impl Counting {
    /// The frames of `eliminations` (first, in their order), then the shears.
    fn new(eliminations: &[&Elimination], order: [usize; 3], region: [i8; 3]) -> Counting {
        let mut frames: Vec<Frame> = eliminations.iter().map(|e| e.frame).collect();
        for ks in [0..2, 2..SHEARS.len()] {
            for axis in order {
                for k in ks.clone() {
                    let f = Frame::sheared(axis, region, k, [0.0; 3]);
                    if !frames.iter().any(|g| g.same(&f)) {
                        frames.push(f);
                    }
                }
            }
        }
        let exact = frames.iter().map(|_| ExactCell::new()).collect();
        Counting { frames, exact }
    }
}

/// The certificates independent of the eliminant's rounding ([`Certificate::Bezout`],
/// then [`Certificate::ExactCount`]) for every solution Newton's method reaches
/// from `prover`'s starts and then `starts` and proves in a ball of its own; with
/// more starts if not (both sides of every nearly singular solution proved, the
/// exact eliminants' roots).
/// `frames` are the eliminations whose exact eliminants give starts, the first of
/// `counting`'s frames.
fn proved_complete(
    eqs: &System,
    mut prover: super::bezout::Prover,
    mut starts: Vec<[nalgebra::Complex<f64>; 3]>,
    frames: &[&Elimination],
    counting: &Counting,
    region: [i8; 3],
) -> Option<Solution3> {
    // all eight: whether a solution is at infinity cannot be told from an eliminant
    // coefficient that is merely small against its (pessimistic) scale
    let count = BEZOUT;
    let Counting { frames: counting, exact } = counting;
    // the certificates of a set of proved balls: Bézout's count, then the exact one
    let certified = |balls: Option<&[super::bezout::Ball]>| -> Option<Solution3> {
        let balls = balls?;
        if let Some(real) = super::bezout::certify(balls, count) {
            // a ball that reaches across the region's boundary (as `in_region` draws it)
            // holds a solution that may be inside or outside: not decided
            if real.iter().all(|&(x, r)| decided_in_region(x, r, region)) {
                let verdict = Verdict3::Isolated { at_infinity: BEZOUT - count };
                return Some(closed(polished(eqs, &real), verdict, Certificate::Bezout));
            }
        }
        // the exact count: as many real solutions proved as the integer eliminant of
        // a frame has real roots where they count (`super::exact`)
        let real = super::bezout::real(balls);
        let (roots, degree) =
            counting.iter().zip(exact).find_map(|(f, cell)| f.exact_count(eqs, &real, region, cell))?;
        let verdict = Verdict3::Isolated { at_infinity: BEZOUT.saturating_sub(degree) };
        Some(closed(roots, verdict, Certificate::ExactCount))
    };
    // each round's starts are the last round's and more: the prover goes on from
    // where it was (the balls are those of the whole list)
    prover.add(eqs, &starts);
    if let Some(sol) = certified(prover.balls()) {
        return Some(sol);
    }
    // both sides of every nearly singular solution proved (one reached from a
    // complex start whose close partner nothing reached), and starts from the exact
    // eliminants, rounded (the floating ones' roots may be lost to rounding, and a
    // solution without a start is never proved)
    starts.clear();
    for (x, _) in super::bezout::real(prover.balls()?) {
        if super::polish::describe3(eqs, x).conditioning < SPLIT {
            starts.extend(super::bezout::split_starts(eqs, x));
        }
    }
    for (e, cell) in frames.iter().zip(exact) {
        if let Some(x) = e.frame.exact(eqs, cell) {
            starts.extend(e.starts_from(&x.rounded, true));
        }
    }
    prover.add(eqs, &starts);
    if let Some(sol) = certified(prover.balls()) {
        return Some(sol);
    }
    // the solutions no start reached: starts by deflation of the ones proved
    let more = super::bezout::deflation_starts(eqs, prover.balls()?, count);
    if more.is_empty() {
        return None;
    }
    prover.add(eqs, &more);
    certified(prover.balls())
}

/// A centre near a solution: the best point of Newton's method from the origin
/// and from the corners of the unit cube (the balanced coordinates' scale).
fn newton_centre(eqs: &System) -> [f64; 3] {
    let mut best = ([0.0; 3], f64::INFINITY);
    let starts =
        (0..9)
            .map(|k| if k == 0 { [0.0; 3] } else { [0, 1, 2].map(|b| if (k - 1) >> b & 1 == 1 { 1.0 } else { -1.0 }) });
    for x0 in starts {
        if let Some((x, r)) = super::polish::newton3(eqs, x0) {
            let worst = r[0].max(r[1]).max(r[2]);
            if worst < best.1 {
                best = (x, worst);
            }
            if worst < 1e-12 {
                break;
            }
        }
    }
    best.0
}

/// The system moved to `centre` (`x = centre + y`), normalised and scaled again
/// (to `spread`, else balanced), solved on the whole line, its roots polished on the
/// original system: candidates for the original's eliminations.
fn solve_centred(eqs: &System, centre: [f64; 3], spread: Option<[f64; 3]>, depth: u8) -> Option<Solution3> {
    if centre == [0.0; 3] || !centre.iter().all(|c| c.is_finite()) {
        return None;
    }
    // the translation in double-double, rounded once: the moved system is within
    // rounding of its own coefficients (smaller than the original's) of the exact move
    let moved = eqs.map(|e| super::normalise3(&translated_exactly(&e, centre)));
    // the unknowns scaled to the points' spread where there are points, else balanced
    let s = spread.map_or_else(|| super::balance3(&moved), |d| d.map(crate::scaling::pow2_near));
    let scaled = moved.map(|e| e.scaled(s));
    let sol = solve_all(&scaled, [0; 3], depth);
    // a degenerate verdict of the moved system (its balance may hide small terms)
    // says nothing of the original's
    if !matches!(sol.verdict, Verdict3::Isolated { .. }) {
        return None;
    }
    let mut found = Found3::default();
    for r in &sol.roots {
        found.polish(eqs, std::array::from_fn(|k| centre[k] + s[k] * r.point()[k]));
    }
    let certified = sol.certified() && found.points.len == sol.roots.len() && !found.overflow;
    let certificate = if certified { Certificate::SecondElimination } else { Certificate::Uncertified };
    Some(closed(found.points.as_slice().to_vec(), sol.verdict, certificate))
}

/// The points' spread per unknown (half the range, at least `1e-3` of their size),
/// if there are two or more.
fn spread(found: &Found3) -> Option<[f64; 3]> {
    let p = found.points.as_slice();
    (p.len() >= 2).then(|| {
        std::array::from_fn(|k| {
            let (lo, hi) = p
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(r.point()[k]), b.max(r.point()[k])));
            (0.5 * (hi - lo)).max(1e-3 * lo.abs().max(hi.abs())).max(f64::MIN_POSITIVE)
        })
    })
}

/// The mean of the points found, if any.
fn centroid(found: &Found3) -> Option<[f64; 3]> {
    let p = found.points.as_slice();
    (!p.is_empty()).then(|| std::array::from_fn(|k| p.iter().map(|r| r.point()[k]).sum::<f64>() / p.len() as f64))
}

/// No first elimination (its eliminant vanishes identically, or no frame of the
/// first unknown is regular): the other unknowns, with the fallbacks of
/// [`look_again`] where the first of them does not certify; else a common component.
#[cold]
fn second_only(eqs: &System, region: [i8; 3], order: [usize; 3], depth: u8) -> Solution3 {
    for &axis in &order[1..] {
        match Elimination::new(eqs, axis, region) {
            Err(()) => return closed(vec![], Verdict3::Isolated { at_infinity: 0 }, Certificate::SecondElimination),
            Ok(Some(e)) => {
                let mut found = Found3::default();
                e.exhaust(|x| found.polish(eqs, x));
                let (roots, certified) = e.assemble(eqs, &found, &[]);
                let verdict = Verdict3::Isolated { at_infinity: BEZOUT.saturating_sub(e.degree) };
                if certified {
                    return closed(roots, verdict, Certificate::SecondElimination);
                }
                // this unknown first, then the others in their order
                let mut again = [axis; 3];
                for (slot, a) in again[1..].iter_mut().zip(order.into_iter().filter(|&a| a != axis)) {
                    *slot = a;
                }
                return look_again(eqs, &e, found, verdict, region, again, depth);
            }
            Ok(None) => {}
        }
    }
    // no elimination at all (every eliminant lost to rounding, in double-double
    // too): their roots still place Bézout's starts, and the exact eliminants count
    let lost: Vec<Box<Elimination>> =
        order.iter().filter_map(|&a| Elimination::raw(eqs, a, region, [0.0; 3])).collect();
    let starts = lost.iter().flat_map(|e| e.complex_starts()).collect();
    let frames: Vec<&Elimination> = lost.iter().map(|e| &**e).collect();
    let (prover, counting) = (super::bezout::Prover::new(eqs), Counting::new(&frames, order, region));
    if let Some(sol) = proved_complete(eqs, prover, starts, &frames, &counting, region) {
        return sol;
    }
    closed(vec![], Verdict3::Curve, Certificate::Uncertified)
}

/// A combination of the equations without quadratic part (the quadratic parts are
/// linearly dependent): a plane (or a constant), substituted into two others, which
/// the conic solver finishes. `None` when the quadratic parts are independent.
fn plane(eqs: &System) -> Option<Solution3> {
    const QUAD: [usize; 6] = [2, 4, 5, 7, 8, 9];
    let m = nalgebra::SMatrix::<f64, 3, 6>::from_fn(|i, k| eqs[i].0[QUAD[k]]);
    // the quick test: the Gram matrix of the quadratic parts well away from singular
    let g = m * m.transpose();
    let diagonal = g[(0, 0)] * g[(1, 1)] * g[(2, 2)];
    if diagonal > 0.0 && g.determinant() > 1e-18 * diagonal {
        return None;
    }
    let svd = m.transpose().svd(false, true);
    let v_t = svd.v_t?;
    // the right singular vector of mᵀ for the smallest singular value
    let (k, _) = svd.singular_values.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1))?;
    let lambda = [v_t[(k, 0)], v_t[(k, 1)], v_t[(k, 2)]];
    let combo: [f64; 10] = std::array::from_fn(|c| (0..3).map(|i| lambda[i] * eqs[i].0[c]).sum());
    // a plane only if the combination's quadratic part vanishes within the rounding
    // of its terms (nearly dependent quadratic parts are not a plane)
    // (relative to the system's quadratic scale — λ is a unit vector — not to the
    // combination's own terms, which a λ of rounding size would make tiny)
    let terms = (0..3).map(|i| QUAD.iter().fold(0.0f64, |m, &k| m.max(eqs[i].0[k].abs()))).fold(0.0, f64::max);
    if QUAD.iter().any(|&k| combo[k].abs() > 1e-13 * terms) {
        return None;
    }
    let lin = [combo[1], combo[3], combo[6]];
    let lin_size = lin.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let total = (0..10).map(|c| (0..3).map(|i| (lambda[i] * eqs[i].0[c]).abs()).sum::<f64>()).fold(0.0, f64::max);
    if lin_size <= 1e-12 * total {
        // a constant combination: no solution unless it vanishes (dependent equations)
        let verdict = if combo[0].abs() <= 1e-12 * total { Verdict3::Curve } else { Verdict3::Inconsistent };
        let certificate = if verdict == Verdict3::Curve { Certificate::Uncertified } else { Certificate::Direct };
        return Some(closed(vec![], verdict, certificate));
    }
    // x_a = −(c0 + Σ_{k≠a} c_k x_k)/c_a
    let a = (0..3).max_by(|&i, &j| lin[i].abs().total_cmp(&lin[j].abs()))?;
    let others: Vec<usize> = (0..3).filter(|&i| i != a).collect();
    let mut map = [[0.0; 4]; 4];
    map[0][0] = 1.0;
    map[a + 1][0] = -combo[0] / lin[a];
    for (col, &k) in others.iter().enumerate() {
        map[a + 1][col + 1] = -lin[k] / lin[a];
        map[k + 1][col + 1] = 1.0;
    }
    // the two equations least like the combination
    let drop = (0..3).max_by(|&i, &j| lambda[i].abs().total_cmp(&lambda[j].abs()))?;
    let keep: Vec<usize> = (0..3).filter(|&i| i != drop).collect();
    let conic = |e: &Quadric| {
        let am = e.matrix();
        let mut out = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                out[i][j] = (0..4).map(|k| (0..4).map(|l| map[k][i] * am[k][l] * map[l][j]).sum::<f64>()).sum();
            }
        }
        let q = Quadric::from_matrix(&out).0;
        Quadratic([q[0], q[1], q[2], q[3], q[4], q[5]])
    };
    let sol = solve(&conic(&eqs[keep[0]]), &conic(&eqs[keep[1]])).ok()?;
    let at = |p: f64, q: f64| {
        let mut x = [0.0; 3];
        x[a] = map[a + 1][0] + map[a + 1][1] * p + map[a + 1][2] * q;
        x[others[0]] = p;
        x[others[1]] = q;
        x
    };
    let mut found = Found3::default();
    for r in &sol.roots {
        found.polish(eqs, at(r.x, r.y));
    }
    let verdict = match sol.verdict {
        Verdict::Isolated { at_infinity } => Verdict3::Isolated { at_infinity: at_infinity + 4 },
        Verdict::Curve | Verdict::SharedLine { .. } => Verdict3::Curve,
        Verdict::Inconsistent => Verdict3::Inconsistent,
    };
    let certificate = if found.points.len == sol.roots.len() { sol.certificate } else { Certificate::Uncertified };
    Some(closed(found.points.as_slice().to_vec(), verdict, certificate))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(x − a)(x − b)` etc. mixed: the eliminant vanishes at the hidden coordinate
    /// of every solution and has degree 8.
    #[test]
    fn the_eliminant_vanishes_at_the_solutions() {
        // eight solutions: the corners of a box, mixed by an invertible matrix
        let f = |r: [f64; 2], k: usize| {
            let mut c = [0.0; 10];
            let (lin, sq) = match k {
                0 => (1, 2),
                1 => (3, 5),
                _ => (6, 9),
            };
            c[0] = r[0] * r[1];
            c[lin] = -(r[0] + r[1]);
            c[sq] = 1.0;
            c
        };
        let base = [f([1.0, -2.0], 0), f([0.5, 3.0], 1), f([-1.5, 0.25], 2)];
        let mix = [[1.0, 0.5, -0.25], [0.25, 1.0, 0.5], [-0.5, 0.25, 1.0]];
        let eqs: System =
            std::array::from_fn(|i| Quadric(std::array::from_fn(|c| (0..3).map(|j| mix[i][j] * base[j][c]).sum())));
        let e = Elimination::new(&eqs, 0, [0; 3]).unwrap().expect("an elimination");
        assert_eq!(e.degree, 8);
        let full = eliminant(&e.nf.0, &e.nf.1, &e.nf.2);
        let ep = &full[..];
        for x in [1.0, -2.0] {
            for y in [0.5, 3.0] {
                for z in [-1.5, 0.25] {
                    let t = e.frame.hidden([x, y, z]);
                    let (v, s) = horner_with_scale(ep, &e.scale, t);
                    assert!(v.abs() <= 1e-12 * s, "E({t}) = {v:e}, scale {s:e}");
                }
            }
        }
    }
}
