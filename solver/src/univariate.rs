//! Real roots of a univariate polynomial with a rounding scale: isolation by the
//! knots (critical points, found recursively, and a root bound), simple roots by
//! safeguarded Newton, clusters where the sign is uncertain.

use twofloat::TwoFloat;

use crate::few::Few;
/// `|R|` below this fraction of its rounding scale at a critical point: a near-double
/// root, whose abscissa gets every candidate.
pub(crate) const NEAR_DOUBLE: f64 = 1e-10;

/// A simple root `u` of the resultant, alone in `[lo, hi]`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Bracket {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) u: f64,
}

/// An interval `[lo, hi]` around critical points where `|R|` is within rounding of
/// zero: it holds an unknown number of roots, odd or even as `R` changes sign across it.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Cluster {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) odd: bool,
}

/// The real-root structure of a resultant (see the module documentation, step 4),
/// in lists of capacity `N`: 10 for the conics' resultants (degree ≤ 4), 32 for the
/// planar solver's eliminants (degree ≤ 8).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Isolation<const N: usize> {
    /// Roots between two knots of certain sign.
    pub(crate) simple: Few<Bracket, N>,
    /// Regions of uncertain sign.
    pub(crate) clusters: Few<Cluster, N>,
    /// Abscissae that get every candidate: roots and knots in clusters, near-double
    /// critical points.
    pub(crate) doubtful: Few<f64, N>,
    /// Every real critical point (the exhaustive pass).
    pub(crate) critical: Few<f64, N>,
    /// The outermost knots' signs are not certain (the resultant is rounding noise
    /// everywhere): nothing is certain.
    pub(crate) unsure: bool,
    /// From [`isolate_by_descartes`]: the simple roots alone, proved; no clusters,
    /// doubtful abscissae or critical points (a caller that needs them, the
    /// exhaustive pass, isolates again by [`isolate`]).
    pub(crate) by_descartes: bool,
}

impl<const N: usize> Default for Isolation<N> {
    fn default() -> Self {
        Isolation {
            simple: Few::new(),
            clusters: Few::new(),
            doubtful: Few::new(),
            critical: Few::new(),
            unsure: false,
            by_descartes: false,
        }
    }
}

/// Relative size above which a coefficient's sign is taken as robust for Descartes'
/// rule: far beyond any rounding of its computation.
const ROBUST: f64 = 1e-8;

/// Descartes' count of sign variations of `c` when every coefficient's sign is
/// robust (each non-zero coefficient above [`ROBUST`] of its scale, each zero one
/// with a zero scale); then it is exact for the true polynomial too: 0 means no
/// positive root, 1 exactly one (simple). `None` when a sign is in doubt.
pub(crate) fn descartes(c: &[f64], scale: &[f64]) -> Option<usize> {
    let mut last: Option<bool> = None;
    let mut changes = 0;
    for (k, &x) in c.iter().enumerate() {
        if x == 0.0 {
            if scale[k] != 0.0 {
                return None;
            }
            continue;
        }
        if x.abs() <= ROBUST * scale[k] {
            return None;
        }
        let p = x > 0.0;
        if last.is_some_and(|q| q != p) {
            changes += 1;
        }
        last = Some(p);
    }
    Some(changes)
}

/// The one root of `c` in `(0, b]`, where `c(0)` and `c(b)` differ in sign and
/// there is exactly one root: geometric bisection between the bounds on the
/// positive roots' size (a root of `c` is at least `1/bound` of the reversed
/// polynomial) until they are within a factor 4, then safeguarded Newton. (Newton
/// from far away crawls on a polynomial of high degree.)
fn positive_root_in(c: &[f64], b: f64, f0: f64) -> f64 {
    let n = c.len() - 1;
    let mut rev = [0.0; 16];
    for k in 0..=n {
        rev[k] = c[n - k];
    }
    let mut lo = if c[0] != 0.0 { 1.0 / root_bound(&rev[..=n], &[]) } else { 0.0 };
    let mut hi = b;
    if !(lo > 0.0 && lo < hi) {
        return bracketed_root_geometric(c, 0.0, b, f0, 0.5 * b);
    }
    let neg0 = f0 < 0.0;
    for _ in 0..64 {
        if hi <= 4.0 * lo {
            break;
        }
        let mid = (lo * hi).sqrt();
        let f = horner(c, mid).0;
        if f == 0.0 {
            return mid;
        }
        if (f < 0.0) == neg0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let flo = horner(c, lo).0;
    bracketed_root(c, lo, hi, if flo == 0.0 { f0 } else { flo }, (lo * hi).sqrt())
}

/// Real-root structure of the polynomial `c` (ascending coefficients, degree
/// 1..=8 with `N` large enough — see [`Isolation`] — leading one non-zero), whose
/// accurate value at `u` is `eval(u).0` with an error below `threshold·eval(u).1`
/// (the rounding scale); `scale` is that scale's polynomial in `|u|` (for the
/// derivatives). With `positive`, on the half-line `u ≥ 0` only (its first knot is
/// 0, whose sign the caller has made sure is certain).
#[inline]
pub(crate) fn isolate<const N: usize>(
    c: &[f64],
    scale: &[f64],
    eval: impl Fn(f64) -> (f64, f64),
    threshold: f64,
    positive: bool,
) -> Isolation<N> {
    let n = c.len() - 1;
    let mut iso = Isolation::default();
    if positive {
        // Descartes with robust signs: no positive root, or exactly one (simple),
        // bracketed by 0 and the root bound without any critical point
        match descartes(c, scale) {
            Some(0) => return iso,
            Some(1) => {
                let mut b = root_bound(c, &[]);
                for _ in 0..8 {
                    let (f, s) = eval(b);
                    if f.abs() > threshold * s {
                        break;
                    }
                    b *= 2.0;
                }
                let ((f0, s0), (fb, sb)) = (eval(0.0), eval(b));
                if f0.abs() > threshold * s0 && fb.abs() > threshold * sb && (f0 < 0.0) != (fb < 0.0) {
                    iso.simple.try_push(Bracket { lo: 0.0, hi: b, u: positive_root_in(c, b, f0) });
                    return iso;
                }
            }
            _ => {}
        }
    }
    // knots: critical points (near-double ones of the derivatives included, so that
    // no pair of close critical points is lost) and the bound on the roots
    let mut d = [0.0; N];
    let mut ds = [0.0; N];
    for k in 1..=n {
        d[k - 1] = k as f64 * c[k];
        ds[k - 1] = k as f64 * scale[k];
    }
    let crit: Few<f64, N> = if n >= 2 { real_roots(&d[..n], &ds[..n], NEAR_DOUBLE, positive) } else { Few::new() };
    // the outer knots, beyond every root, moved out (a little) until the leading
    // term dominates the rounding there
    let bound = root_bound(c, crit.as_slice());
    let outer = |sign: f64| {
        let mut b = sign * bound;
        for _ in 0..8 {
            let (f, s) = eval(b);
            if f.abs() > threshold * s {
                break;
            }
            b *= 2.0;
        }
        b
    };
    let mut knots: Few<f64, N> = Few::new();
    knots.try_push(if positive { 0.0 } else { outer(-1.0) });
    crit.as_slice().iter().filter(|&&e| !positive || e > 0.0).for_each(|&e| {
        knots.try_push(e);
        iso.critical.try_push(e);
    });
    knots.try_push(outer(1.0));
    let nk = knots.len;
    let k = &knots.items;
    let mut f = [0.0; N];
    let mut certain = [false; N];
    let mut near = [false; N];
    for i in 0..nk {
        let (fi, s) = eval(k[i]);
        f[i] = fi;
        certain[i] = f[i].abs() > threshold * s;
        near[i] = f[i].abs() <= NEAR_DOUBLE * s;
        // a critical point bounds a monotone piece only as well as it is known: where
        // c' may vanish anywhere within a radius of it, c must keep its sign there.
        // (In an isolation whose values are far more precise than the knots — the
        // double-double eliminant's, its knots from its rounding to doubles — a pair of
        // critical points merged by that rounding hides a dip the values can see; in
        // double the values are as uncertain as the knots, and the dip within it.)
        if threshold < PRECISE_VALUES && certain[i] && i > 0 && i < nk - 1 {
            let limit = 0.5 * (k[i] - k[i - 1]).min(k[i + 1] - k[i]);
            certain[i] = critical_spread(&d[..n], &ds[..n], threshold, k[i], limit)
                .is_some_and(|spread| f[i].abs() > threshold * s + spread);
        }
    }
    iso.unsure = !certain[0] || !certain[nk - 1];
    // a list too short for the knots (near-double critical points multiply with each
    // derivative of an eliminant that is rounding noise over a wide range) lost one:
    // the monotone pieces are not known, and nothing is certain
    iso.unsure |= crit.lost || knots.lost;
    let sign_change = |a: f64, b: f64| a != 0.0 && b != 0.0 && (a < 0.0) != (b < 0.0);
    let root_in = |w: usize| root_between(c, &d[..n], &k[..nk], w, (f[w - 1], f[w]), positive);
    let mut w = 1;
    while w < nk {
        if w < nk - 1 && !certain[w] {
            // a run of uncertain knots w..end, between the certain knots w - 1 and end
            let start = w - 1;
            let mut end = w;
            while end < nk - 1 && !certain[end] {
                end += 1;
            }
            for i in start + 1..=end {
                if sign_change(f[i - 1], f[i]) {
                    iso.doubtful.try_push(root_in(i));
                }
                if i < end {
                    iso.doubtful.try_push(k[i]);
                }
            }
            iso.clusters.try_push(Cluster { lo: k[start], hi: k[end], odd: sign_change(f[start], f[end]) });
            w = end + 1;
        } else {
            if sign_change(f[w - 1], f[w]) {
                iso.simple.try_push(Bracket { lo: k[w - 1], hi: k[w], u: root_in(w) });
            }
            if w < nk - 1 && near[w] {
                iso.doubtful.try_push(k[w]);
            }
            w += 1;
        }
    }
    iso.unsure |= iso.simple.lost || iso.clusters.lost || iso.doubtful.lost || iso.critical.lost;
    iso
}

/// An isolation's sign threshold below which its values are more precise than its
/// knots (found in double arithmetic): the double-double eliminants' (`1e-26`).
const PRECISE_VALUES: f64 = 1e-20;

/// How far a polynomial may move from its value at its computed critical point `e`
/// while its derivative `d` (rounding scale `ds`) may vanish: the radius `r` about
/// `e` beyond which `d` has a certain sign on both sides (its uncertainty
/// `threshold` of `ds` and its own rounding; by doubling, from the Newton estimate),
/// times a bound on `|d|` over `[e − r, e + r]` (its Taylor coefficients at `e`,
/// absolutely). A simple critical point is known to rounding and moves the value by
/// nothing that matters; a near-double one (a pair of close critical points that
/// rounding merged, or none), by as much as the polynomial's dip between them.
/// `None` where `d` is not certain within `limit`.
fn critical_spread(d: &[f64], ds: &[f64], threshold: f64, e: f64, limit: f64) -> Option<f64> {
    const SPREAD_TERMS: usize = 16;
    let uncertain = |t: f64| {
        let (v, s) = horner_with_scale(d, ds, t);
        let a = d.iter().rev().fold(0.0, |m, x| m * t.abs() + x.abs());
        (v, threshold * s + 64.0 * f64::EPSILON * a)
    };
    let (v0, u0) = uncertain(e);
    let d2 = horner(d, e).1;
    let floor = 1e-16 * e.abs().max(1.0);
    let mut r = if d2 != 0.0 { (v0.abs() + u0) / d2.abs() } else { floor }.max(floor);
    loop {
        // (NaN, from an infinite bound, is not within the limit either)
        if r.is_nan() || r > limit {
            return None;
        }
        let ((vl, ul), (vr, ur)) = (uncertain(e - r), uncertain(e + r));
        if vl.abs() > ul && vr.abs() > ur {
            break;
        }
        r *= 2.0;
    }
    // |d| on the interval: its Taylor coefficients at e (synthetic division, on the
    // stack: this runs at every knot), absolutely
    let n = d.len();
    if n > SPREAD_TERMS {
        return None;
    }
    let mut t = [0.0; SPREAD_TERMS];
    t[..n].copy_from_slice(d);
    for k in 0..n {
        for j in (k..n - 1).rev() {
            t[j] += e * t[j + 1];
        }
    }
    let bound = t[..n].iter().rev().fold(0.0, |m, x| m * r + x.abs()) + uncertain(e.abs() + r).1;
    Some(r * bound * (1.0 + 1e-10))
}

/// Most intervals [`isolate_by_descartes`] examines before it leaves the
/// isolation to [`isolate`].
const DESCARTES_INTERVALS: usize = 48;
/// Deepest bisection of [`isolate_by_descartes`] (its narrowest interval is
/// `B·2^−DESCARTES_DEPTH`).
const DESCARTES_DEPTH: u32 = 40;

/// Most pieces waiting in [`isolate_by_descartes`]'s stack (it needs one more per
/// level of bisection below the first; the first few levels suffice where it answers).
const STACK: usize = 16;

/// Degree of the polynomials [`isolate_by_descartes`] takes (the planar eliminants').
const DD: usize = 8;

/// `p(z + 1)` for `p(z)` (ascending coefficients), for a polynomial and its bound
/// side by side (`[value, bound]` pairs): a Taylor shift by one.
#[inline(always)]
fn shift_by_one(p: &mut [[f64; 2]; DD + 1]) {
    for k in 0..DD {
        for j in (k..DD).rev() {
            p[j][0] += p[j + 1][0];
            p[j][1] += p[j + 1][1];
        }
    }
}

/// A polynomial on the dyadic interval `[a, a + h]` of [`isolate_by_descartes`]:
/// `q(z) = c(a + h z)` side by side with the same transformation of the bound
/// (`[value, bound]` pairs), and its depth.
#[derive(Clone, Copy, Default)]
struct Piece {
    a: f64,
    h: f64,
    q: [[f64; 2]; DD + 1],
    depth: u32,
}

/// Sign variations of the values of `[value, bound]` pairs, each sign proved
/// against `(tol + 32 ε (levels + 2))·bound` (exact zeros of a zero bound are
/// structural); `None` if a sign is not proved ([`isolate_by_descartes`]).
#[inline(always)]
fn proved_variations(v: &[[f64; 2]; DD + 1], tol: f64, levels: u32) -> Option<usize> {
    let margin = (tol + 32.0 * f64::EPSILON * f64::from(levels + 2)) * (1.0 + 1e-12);
    let mut proved = true;
    let mut last = 0i32;
    let mut changes = 0;
    for &[x, s] in v {
        proved &= (x == 0.0 && s == 0.0) || x.abs() > margin * s + 1e-300;
        let sign = i32::from(x > 0.0) - i32::from(x < 0.0);
        changes += usize::from(sign * last < 0);
        if sign != 0 {
            last = sign;
        }
    }
    proved.then_some(changes)
}

/// The real roots of `c` (degree 8, ascending) on `t ≥ 0` by Descartes' rule of
/// signs on intervals (bisection, as in the Vincent–Collins–Akritas method), each
/// sign proved for every polynomial whose coefficients lie within `tol · scale[k]`
/// of `c`'s, written to `iso` (which must be empty) — or `false`, and the caller
/// isolates by [`isolate`].
///
/// On `[a, a + h]`, with `q(z) = c(a + h z)`, the polynomial
/// `R(y) = (1 + y)⁸ q(1/(1 + y))` has as many positive roots as `c` has in
/// `(a, a + h)` up to an even number, and exactly as many when its coefficients
/// show 0 or 1 sign variations; its first coefficient is `c(a + h)`, its last
/// `c(a)`. The halves are `q(z/2)` (exact: powers of two) and that shifted by one.
/// Every coefficient met is a sum of `c`'s with non-negative weights (for `a ≥ 0`);
/// the same operations on `max(scale, |c|)` bound both the coefficients'
/// uncertainty (times `tol`) and the rounding of the shifts (`32 ε` a shift, one
/// per level and one for the test, twice the standard bound). A sign is proved
/// when the coefficient exceeds that bound (and an absolute `1e-300` for
/// underflow); one that is not ends the attempt. The intervals are dyadic, `[0, B]`
/// with `B` a power of two above the root bound, and `[B, ∞)` must show no
/// variation (the Taylor coefficients at `B`; a bound four times larger is tried
/// up to three times). `B` must lie in `[1e-10, 1e10]` and every non-zero bound be
/// at least `1e-100` of the largest, so that no product underflows (a bound
/// computed as zero is then a structural zero). An interval with one variation brackets a simple root (found by
/// safeguarded Newton); with none, it is free of roots; with more, it is halved, at
/// most [`DESCARTES_INTERVALS`] intervals and [`DESCARTES_DEPTH`] levels deep.
///
/// Where it answers, its answer is a proof for the true polynomial: no sign is
/// uncertain and no root is left unbracketed, so there is no cluster and no
/// near-double critical point to examine. It answers where the roots on the
/// half-line are simple and not too close, at a fraction of the knots' cost.
pub(crate) fn isolate_by_descartes<const N: usize>(
    c: &[f64; DD + 1],
    scale: &[f64; DD + 1],
    tol: f64,
    iso: &mut Isolation<N>,
) -> bool {
    if c[DD] == 0.0 {
        return false;
    }
    // coefficients normalised by a power of two (signs and ratios unchanged), and
    // their bound max(scale, |c|)
    let top = (0..=DD).fold(0.0f64, |m, k| m.max(scale[k].max(c[k].abs())));
    if !(top.is_finite() && top > 0.0) {
        return false;
    }
    let norm = crate::scaling::pow2_near(top);
    let cs: [[f64; 2]; DD + 1] = std::array::from_fn(|k| [c[k] / norm, scale[k].max(c[k].abs()) / norm]);
    // no product may underflow to zero, or a bound computed as zero would not mean
    // a structural zero: every non-zero bound at least 1e-100 (normalised), and
    // B within [1e-10, 1e10] below, so that every term is above 1e-100·(1e-10·2⁻⁴⁰)⁸
    if cs.iter().any(|&[_, s]| s != 0.0 && s < 1e-100) {
        return false;
    }
    // (a quarter of twice Fujiwara's bound: the bound is loose, and each level of
    // bisection it saves costs more than a tail that fails)
    let bound = 0.25 * root_bound(c, &[]);
    if !(bound.is_finite() && bound > 1e-10 && bound < 1e10) {
        return false;
    }
    let mut b = f64::from_bits(bound.to_bits() & (0x7ff << 52));
    if b < bound {
        b *= 2.0;
    }
    // [B, ∞) free of roots: every Taylor coefficient at B of one proved sign
    let mut tail_free = false;
    for _ in 0..4 {
        let mut v = cs;
        for k in 0..DD {
            for j in (k..DD).rev() {
                v[j][0] += b * v[j + 1][0];
                v[j][1] += b * v[j + 1][1];
            }
        }
        if !(v.iter().flatten().all(|x| x.is_finite())) {
            return false;
        }
        if proved_variations(&v, tol, 0) == Some(0) {
            tail_free = true;
            break;
        }
        b *= 4.0;
    }
    if !tail_free || b > 1e10 {
        return false;
    }
    // q(z) = c(B z): powers of two, exact
    let mut first = Piece { a: 0.0, h: b, q: cs, depth: 0 };
    let mut bk = 1.0;
    for k in 0..=DD {
        first.q[k][0] *= bk;
        first.q[k][1] *= bk;
        bk *= b;
    }
    // a stack of pieces, the left one on top: the brackets come sorted
    let mut stack: Few<Piece, STACK> = Few::new();
    stack.push(first);
    let mut examined = 0;
    while stack.len > 0 {
        stack.len -= 1;
        let p = stack.items[stack.len];
        examined += 1;
        // (no piece overflows: the bound's pieces are at most 2⁸ times its values on
        // [0, B], and B ≤ 1e10 on coefficients normalised to 1)
        if examined > DESCARTES_INTERVALS {
            iso.simple = Few::new();
            return false;
        }
        // R(y) = (1 + y)⁸ q(1/(1 + y)): reversed, shifted by one
        let mut v = p.q;
        v.reverse();
        shift_by_one(&mut v);
        let Some(changes) = proved_variations(&v, tol, p.depth) else {
            iso.simple = Few::new();
            return false;
        };
        match changes {
            0 => {}
            1 => {
                // (one variation: the end values are proved, of opposite signs)
                // (from the chord: q(0) = c(a), q(1) = c(a + h) = R(0))
                let hi = p.a + p.h;
                let (f_lo, f_hi) = (p.q[0][0], v[0][0]);
                let start = p.a + p.h * (f_lo / (f_lo - f_hi));
                let start = if start > p.a && start < hi { start } else { 0.5 * (p.a + hi) };
                let u = bracketed_root(c, p.a, hi, f_lo, start);
                iso.simple.try_push(Bracket { lo: p.a, hi, u });
            }
            _ => {
                if p.depth >= DESCARTES_DEPTH || stack.len + 2 > STACK {
                    iso.simple = Few::new();
                    return false;
                }
                // the halves: q(z/2) and q((z + 1)/2)
                let mut left = Piece { a: p.a, h: 0.5 * p.h, depth: p.depth + 1, ..p };
                let mut half = 1.0;
                for k in 0..=DD {
                    left.q[k][0] *= half;
                    left.q[k][1] *= half;
                    half *= 0.5;
                }
                let mut right = Piece { a: p.a + left.h, ..left };
                shift_by_one(&mut right.q);
                stack.push(right);
                stack.push(left);
            }
        }
    }
    if iso.simple.lost {
        iso.simple = Few::new();
        return false;
    }
    iso.by_descartes = true;
    true
}

/// The root of `c` between the knots `knots[w − 1]` and `knots[w]`, where `c` is
/// monotone and changes sign (`f_lo`, `f_hi` its values there; `d` its derivative):
/// safeguarded Newton from the quadratic model at an adjacent critical point (the
/// one with the smaller `|c|`), or from the centroid of the roots if neither end is one.
/// With `geometric`, on `lo ≥ 0`: bisection by geometric means (see [`bracketed_root`]).
pub(crate) fn root_between(
    c: &[f64],
    d: &[f64],
    knots: &[f64],
    w: usize,
    (f_lo, f_hi): (f64, f64),
    geometric: bool,
) -> f64 {
    let n = c.len() - 1;
    let (lo, hi) = (knots[w - 1], knots[w]);
    let from_crit = |e: f64, fe: f64, toward: f64| {
        let curvature = horner(d, e).1;
        let h = (-2.0 * fe / curvature).sqrt();
        (h.is_finite(), e + h.copysign(toward - e))
    };
    let lo_crit = w > 1;
    let hi_crit = w < knots.len() - 1;
    let guess = match (lo_crit, hi_crit) {
        (true, true) if f_lo.abs() <= f_hi.abs() => from_crit(lo, f_lo, hi),
        (_, true) => from_crit(hi, f_hi, lo),
        (true, false) => from_crit(lo, f_lo, hi),
        (false, false) => (true, -c[n - 1] / (n as f64 * c[n])),
    };
    let start = if guess.0 && guess.1 > lo && guess.1 < hi { guess.1 } else { 0.5 * (lo + hi) };
    if geometric {
        bracketed_root_geometric(c, lo, hi, f_lo, start)
    } else {
        bracketed_root(c, lo, hi, f_lo, start)
    }
}

/// Twice Fujiwara's bound on the moduli of the roots of `c`, and at least twice
/// the largest critical point (and `1e-60`): a knot beyond every root.
pub(crate) fn root_bound(c: &[f64], crit: &[f64]) -> f64 {
    let n = c.len() - 1;
    let lead = c[n].abs();
    let mut bound = 0.0f64;
    for (k, ck) in c.iter().enumerate().take(n) {
        let y = ck.abs() / lead * if k == 0 { 0.5 } else { 1.0 };
        let r = match n - k {
            1 => y,
            2 if n <= 4 => y.sqrt(),
            3 if n <= 4 => y.cbrt(),
            4 if n <= 4 => y.sqrt().sqrt(),
            // (the conics' resultants, degree ≤ 4, keep their exact roots above; for the
            // planar eliminants a power of two above y^(1/j): a bound need not be tight)
            j => pow2_above_root(y, j),
        };
        bound = bound.max(r);
    }
    let mut bound = 2.0 * bound;
    for &e in crit {
        bound = bound.max(2.0 * e.abs());
    }
    // (only a polynomial whose lower coefficients vanish has a tiny bound: keep the
    // outer knots where its values are normal numbers)
    bound.max(1e-60)
}

/// A power of two at or above `y^(1/j)` (at most twice it), from the exponent
/// bits alone: `y < 2^e` gives `y^(1/j) < 2^⌈e/j⌉`. `0` for `y = 0`.
fn pow2_above_root(y: f64, j: usize) -> f64 {
    if y == 0.0 {
        return 0.0;
    }
    let field = ((y.to_bits() >> 52) & 0x7ff) as i32;
    if field == 0 || field == 0x7ff {
        // subnormal or not finite: rare, by logarithms
        let e = (y.log2() + 0.1) / j as f64;
        return crate::scaling::pow2(e.ceil().clamp(-1000.0, 1000.0) as i32);
    }
    let e = field - 1022; // y < 2^e
    let j = j as i32;
    let k = (e.div_euclid(j) + i32::from(e.rem_euclid(j) != 0)).clamp(-1000, 1000);
    crate::scaling::pow2(k)
}

/// `c(x)` in double-double by Horner's scheme, rounded (its sign is right).
pub(crate) fn horner_extended(c: &[TwoFloat], x: f64) -> f64 {
    let mut f = TwoFloat::from(0.0);
    for &ck in c.iter().rev() {
        f = f * x + ck;
    }
    f.hi() + f.lo()
}

/// `c(x)` and `s(|x|)` by Horner's scheme in one loop (ascending coefficients;
/// `s` may be longer than `c`): a value and its rounding scale, whose two
/// dependency chains then overlap.
#[inline]
pub(crate) fn horner_with_scale(c: &[f64], s: &[f64], x: f64) -> (f64, f64) {
    let ax = x.abs();
    let (mut f, mut m) = (0.0, 0.0);
    for k in (0..s.len()).rev() {
        f = f * x + c.get(k).copied().unwrap_or(0.0);
        m = m * ax + s[k];
    }
    (f, m)
}

/// `c(x)` and `c'(x)` by Horner's scheme (ascending coefficients).
#[inline]
pub(crate) fn horner(c: &[f64], x: f64) -> (f64, f64) {
    let mut f = 0.0;
    let mut d = 0.0;
    for &ck in c.iter().rev() {
        d = d * x + f;
        f = f * x + ck;
    }
    (f, d)
}

/// Every real root of a polynomial with ascending coefficients `c` (leading
/// coefficient non-zero, degree below `N`), sorted, plus its near-double roots (for the
/// critical points of the resultant, and recursively of its derivatives).
///
/// Roots are isolated by the real roots of the derivative (recursively): `c` is
/// monotone between consecutive critical points, so each interval with a sign
/// change holds exactly one root, found by Newton's method safeguarded by
/// bisection. A critical point where `|c|` is within `near_double` of the
/// rounding scale `scale(|x|)` is a (near-)double root that rounding may have
/// lifted off zero; it is returned too, for the caller to verify. With `positive`,
/// only the roots (and near-double roots) at or above 0.
pub(crate) fn real_roots<const N: usize>(c: &[f64], scale: &[f64], near_double: f64, positive: bool) -> Few<f64, N> {
    let n = c.len() - 1;
    let mut out = Few::new();
    let keep = |x: f64| !positive || x >= 0.0;
    if positive && n >= 3 {
        // Descartes with robust signs (see [`descartes`]): no positive root, or one
        match descartes(c, scale) {
            Some(0) => return out,
            Some(1) => {
                let b = root_bound(c, &[]);
                let (f0, fb) = (horner(c, 0.0).0, horner(c, b).0);
                if f0 == 0.0 {
                    out.try_push(0.0);
                } else if (f0 < 0.0) != (fb < 0.0) {
                    out.try_push(positive_root_in(c, b, f0));
                }
                return out;
            }
            _ => {}
        }
    }
    match n {
        0 => return out,
        1 => {
            let x = -c[0] / c[1];
            if keep(x) {
                out.try_push(x);
            }
            return out;
        }
        2 => {
            let mut r = quadratic_roots(c[2], c[1], c[0]);
            r.items[..r.len].sort_by(f64::total_cmp);
            r.as_slice().iter().filter(|&&x| keep(x)).for_each(|&x| out.try_push(x));
            if r.len == 0 {
                // a vertex just above zero is a near-double root
                let e = -c[1] / (2.0 * c[2]);
                if keep(e) {
                    push_near_double(&mut out, c, scale, near_double, e);
                }
            }
            return out;
        }
        _ => {}
    }
    // derivative of the polynomial and of its rounding scale
    let mut d = [0.0; N];
    let mut ds = [0.0; N];
    for k in 1..=n {
        d[k - 1] = k as f64 * c[k];
        ds[k - 1] = k as f64 * scale[k];
    }
    // near-double roots of the derivative are knots too: a pair of close critical
    // points that rounding turned complex would otherwise break the monotonicity
    let crit: Few<f64, N> = real_roots(&d[..n], &ds[..n], near_double, positive);
    let bound = root_bound(c, crit.as_slice());
    let mut knots: Few<f64, N> = Few::new();
    knots.try_push(if positive { 0.0 } else { -bound });
    crit.as_slice().iter().filter(|&&e| !positive || e > 0.0).for_each(|&e| knots.try_push(e));
    knots.try_push(bound);
    // (a lost critical point or knot is lost for the caller too)
    out.lost = crit.lost || knots.lost;
    let (knots, nk) = (knots.as_slice(), knots.len);
    let mut f_lo = horner(c, knots[0]).0;
    for w in 1..nk {
        let (lo, hi) = (knots[w - 1], knots[w]);
        let f_hi = horner(c, hi).0;
        if f_lo == 0.0 {
            // a zero at a critical point was taken below, when that knot was the upper end
            if w == 1 {
                out.try_push(lo);
            }
        } else if f_hi != 0.0 && (f_lo < 0.0) != (f_hi < 0.0) {
            out.try_push(root_between(c, &d[..n], knots, w, (f_lo, f_hi), positive));
        }
        if w < nk - 1 {
            // knots[w] is a critical point
            if f_hi == 0.0 {
                out.try_push(hi);
            } else {
                push_near_double(&mut out, c, scale, near_double, hi);
            }
        } else if f_hi == 0.0 {
            out.try_push(hi);
        }
        f_lo = f_hi;
    }
    out
}

pub(crate) fn push_near_double<const N: usize>(
    out: &mut Few<f64, N>,
    c: &[f64],
    scale: &[f64],
    near_double: f64,
    e: f64,
) {
    if near_double > 0.0 {
        let (f, s) = horner_with_scale(c, scale, e);
        if f.abs() <= near_double * s {
            out.try_push(e);
        }
    }
}

/// The root of `c` in `[lo, hi]`, where `c` is monotone and changes sign
/// (`f_lo = c(lo)`): Newton's method from `start`, with a bisection whenever a step would
/// leave the bracket; at most 200 steps. Once a step is below `1e-10` of the
/// iterate the next error is below rounding, and that step is the last. (Critical
/// points need this accuracy too: at a tangency the critical point is the
/// resultant's double root, and where it lies decides what is certain around it.)
pub(crate) fn bracketed_root(c: &[f64], mut lo: f64, mut hi: f64, f_lo: f64, start: f64) -> f64 {
    let neg_lo = f_lo < 0.0;
    let mut x = start;
    for _ in 0..200 {
        let (f, d) = horner(c, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == neg_lo {
            lo = x;
        } else {
            hi = x;
        }
        let step = f / d;
        let next = x - step;
        // quadratic convergence: after a step this small the next error is below rounding
        if step.abs() <= 1e-10 * x.abs() {
            return next.clamp(lo, hi);
        }
        if d != 0.0 && next > lo && next < hi {
            x = next;
        } else {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                return x;
            }
            x = mid;
        }
    }
    x
}

/// [`bracketed_root`] for the planar eliminants' half-lines: its bisections are by
/// geometric means where the bracket spans decades.
pub(crate) fn bracketed_root_geometric(c: &[f64], mut lo: f64, mut hi: f64, f_lo: f64, start: f64) -> f64 {
    let neg_lo = f_lo < 0.0;
    let mut x = start;
    for _ in 0..200 {
        let (f, d) = horner(c, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == neg_lo {
            lo = x;
        } else {
            hi = x;
        }
        let step = f / d;
        let next = x - step;
        // quadratic convergence: after a step this small the next error is below rounding
        if step.abs() <= 1e-10 * x.abs() {
            return next.clamp(lo, hi);
        }
        if d != 0.0 && next > lo && next < hi {
            x = next;
        } else {
            // on a bracket in [0, ∞) spanning decades, the geometric mean (from 0:
            // a thousandth of the upper end) halves the decades, not the length
            let mid = if lo > 0.0 && hi > 4.0 * lo {
                (lo * hi).sqrt()
            } else if lo == 0.0 && hi > 0.0 && x > 1e-3 * hi {
                1e-3 * hi
            } else {
                0.5 * (lo + hi)
            };
            if mid <= lo || mid >= hi {
                return x;
            }
            x = mid;
        }
    }
    x
}

/// Real roots of `a v² + b v + c` (any of `a`, `b` may vanish), computed without cancellation.
pub(crate) fn quadratic_roots(a: f64, b: f64, c: f64) -> Few<f64, 2> {
    let m = a.abs().max(b.abs()).max(c.abs());
    if m == 0.0 {
        return Few::new();
    }
    let (a, b, c) = (a / m, b / m, c / m);
    if a.abs() <= 1e-14 * (b.abs() + c.abs()) {
        return if b != 0.0 { Few::from_slice(&[-c / b]) } else { Few::new() };
    }
    let disc = b * b - 4.0 * a * c;
    let tol = 1e-10 * (b * b + (4.0 * a * c).abs());
    if disc < -tol {
        return Few::new();
    }
    let d = disc.max(0.0).sqrt();
    let qv = -0.5 * (b + b.signum() * d);
    if qv == 0.0 {
        return Few::from_slice(&[0.0]);
    }
    Few::from_slice(&[qv / a, c / qv])
}

/// An upper bound on the number of roots, counted with multiplicity, of the
/// polynomial `c` (ascending) in `[lo, hi]`, where `c`'s computed coefficients are
/// within `tol · scale[j]` of the true ones: the smallest `k` for which the `k`-th
/// derivative has a certain sign on the whole interval (Rolle: then `c` has at most
/// `k` roots there), from the Taylor coefficients at the midpoint. `c.len() − 1` (the
/// degree) when none is certain.
///
/// A cluster of the eliminant that holds one double solution is certified by it
/// only if this bound is 2: two double solutions on one abscissa of the hidden
/// unknown make a fourfold root, which a parity count would not see.
pub(crate) fn max_roots_in(c: &[f64], scale: &[f64], lo: f64, hi: f64, tol: f64) -> usize {
    let n = c.len() - 1;
    let (m, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    // Taylor coefficients at m (repeated synthetic division), of the value, of its
    // error bound (the scale shifted to |m|) and of the shift's own rounding
    let shift = |p: &[f64], at: f64| -> Vec<f64> {
        let mut q = p.to_vec();
        for k in 0..q.len() {
            for j in (k..q.len() - 1).rev() {
                q[j] += at * q[j + 1];
            }
        }
        q
    };
    let t = shift(c, m);
    let s: Vec<f64> = shift(&(0..=n).map(|j| scale.get(j).copied().unwrap_or(0.0)).collect::<Vec<_>>(), m.abs());
    let a = shift(&c.iter().map(|x| x.abs()).collect::<Vec<_>>(), m.abs());
    let err = |j: usize| tol * s[j] + 64.0 * f64::EPSILON * a[j];
    let binom = |j: usize, k: usize| (0..k).fold(1.0, |b, i| b * (j - i) as f64 / (i + 1) as f64);
    for k in 1..n {
        let rest: f64 = (k + 1..=n).map(|j| binom(j, k) * (t[j].abs() + err(j)) * h.powi((j - k) as i32)).sum();
        if t[k].abs() - err(k) > rest * (1.0 + 1e-12) {
            return k;
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spread of a critical point: at a pair of critical points `±δ` that
    /// rounding cannot separate (the derivative `3t² − 3δ²` uncertain about 0), at
    /// least the polynomial's dip `2δ³` between them; at a simple one, nothing that
    /// matters; where the derivative is uncertain out to the limit, none.
    #[test]
    fn a_merged_pair_of_critical_points_spreads_the_value_by_its_dip() {
        for delta in [1e-9f64, 1e-7, 1e-5] {
            // p(t) = t³ − 3δ² t: p(±δ) = ∓2δ³
            let d = [-3.0 * delta * delta, 0.0, 3.0];
            // an uncertainty of the derivative's coefficients far above 3δ²
            let ds = [1.0, 1.0, 3.0];
            let threshold = 1e3 * 3.0 * delta * delta;
            let spread = critical_spread(&d, &ds, threshold, 0.0, 1.0).unwrap();
            assert!(spread >= 2.0 * delta.powi(3), "δ = {delta}: spread {spread:e}");
            // (and within what the uncertainty allows: r ~ √(threshold), |p'| ~ threshold)
            assert!(spread <= 100.0 * threshold.powf(1.5), "δ = {delta}: spread {spread:e}");
        }
        // a simple critical point of t² + 1
        let spread = critical_spread(&[0.0, 2.0], &[0.0, 2.0], 1e-12, 0.0, 1.0).unwrap();
        assert!(spread <= 1e-20, "{spread:e}");
        // a derivative uncertain everywhere within the limit
        assert_eq!(critical_spread(&[0.0, 0.0, 1e-20], &[1.0, 1.0, 1.0], 1e-12, 0.0, 1e-3), None);
    }

    /// An eliminant met in the planar solver's tests (degree 8, roots out to ~40):
    /// with a rounding scale far above its coefficients every critical point of every
    /// derivative is a near-double one, and the knots outgrow a list (of 16 here; of
    /// 32, the planar solver's, once the eliminant's own near-double clusters join
    /// them). A lost knot must withdraw the certificate, not drop a monotone piece
    /// silently (the outer knots are certain at this threshold: only the loss can).
    #[test]
    fn knots_lost_to_a_full_list_make_the_isolation_unsure() {
        let c: [f64; 9] = [
            -104.12622729606768,
            1225.7778614163428,
            -2197.97024031504,
            -3960.0429835614036,
            -1268.034458997069,
            -111.79045489981527,
            -4.268382997035162,
            -0.07550506078360257,
            -0.0005094264608488271,
        ];
        let mut lost_somewhere = false;
        for inflate in [1.0, 1e3, 1e6, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15] {
            let scale: Vec<f64> = c.iter().map(|x| x.abs() * inflate).collect();
            let eval = |u: f64| horner_with_scale(&c, &scale, u);
            let iso: Isolation<16> = isolate(&c, &scale, eval, 1e-25, false);
            let lost = iso.simple.lost || iso.clusters.lost || iso.doubtful.lost || iso.critical.lost;
            let crit: Few<f64, 16> = {
                let d: Vec<f64> = (1..c.len()).map(|k| k as f64 * c[k]).collect();
                let ds: Vec<f64> = (1..c.len()).map(|k| k as f64 * scale[k]).collect();
                real_roots(&d, &ds, NEAR_DOUBLE, false)
            };
            lost_somewhere |= lost || crit.lost;
            if lost || crit.lost {
                assert!(iso.unsure, "inflate {inflate}: a list lost a value but the isolation is certain");
            }
        }
        assert!(lost_somewhere, "no scale made the knots outgrow the list: the test checks nothing");
    }

    /// The bound on the roots in an interval: exact multiplicities where the data
    /// are exact, the degree where nothing is certain.
    #[test]
    fn roots_in_an_interval_are_bounded_by_the_first_certain_derivative() {
        // (t − 1)²(t − 3): a double root at 1, a simple one at 3
        let c = [-3.0, 7.0, -5.0, 1.0];
        let tiny = [1e-30; 4];
        assert_eq!(max_roots_in(&c, &tiny, 1.0 - 1e-9, 1.0 + 1e-9, 1.0), 2);
        assert_eq!(max_roots_in(&c, &tiny, 3.0 - 1e-9, 3.0 + 1e-9, 1.0), 1);
        // (t − 1)⁴(t + 2) = t⁵ − 2t⁴ − 2t³ + 8t² − 7t + 2
        let c = [2.0, -7.0, 8.0, -2.0, -2.0, 1.0];
        let tiny = [1e-30; 6];
        assert_eq!(max_roots_in(&c, &tiny, 1.0 - 1e-9, 1.0 + 1e-9, 1.0), 4);
        // a wide interval holding both the fourfold root and −2: the degree
        assert_eq!(max_roots_in(&c, &tiny, -3.0, 2.0, 1.0), 5);
        // coefficients lost to rounding everywhere: nothing certain, the degree
        assert_eq!(max_roots_in(&c, &[1e3; 6], 1.0 - 1e-9, 1.0 + 1e-9, 1.0), 5);
    }

    /// `Π (t − r)` for the real roots and `Π (t² − 2 Re z t + |z|²)` for the complex
    /// pairs, with the magnitudes of every term (the rounding scale): the
    /// coefficients are within `16 ε` of that scale of the exact product's, far
    /// below the `1e-12` the tests allow, so the exact roots are the true ones.
    fn product(real: &[f64], pairs: &[(f64, f64)]) -> ([f64; 9], [f64; 9]) {
        let mut c = vec![1.0];
        let mut s = vec![1.0];
        let mut times = |f: &[f64]| {
            let mut nc = vec![0.0; c.len() + f.len() - 1];
            let mut ns = vec![0.0; c.len() + f.len() - 1];
            for i in 0..c.len() {
                for (j, &fj) in f.iter().enumerate() {
                    nc[i + j] += c[i] * fj;
                    ns[i + j] += s[i] * fj.abs();
                }
            }
            c = nc;
            s = ns;
        };
        for &r in real {
            times(&[-r, 1.0]);
        }
        for &(re, im) in pairs {
            times(&[re * re + im * im, -2.0 * re, 1.0]);
        }
        assert_eq!(c.len(), 9);
        (std::array::from_fn(|k| c[k]), std::array::from_fn(|k| s[k]))
    }

    /// Where the Descartes isolation answers, its brackets are the positive roots,
    /// one each, with the root found inside; on simple, separated roots it answers
    /// (the seeds cover roots from 1e-3 to 1e3, of either sign, and complex pairs).
    #[test]
    fn the_descartes_isolation_brackets_exactly_the_positive_roots() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut answered, mut cases) = (0, 0);
        for _ in 0..2_000 {
            let pairs_n = (uniform() * 3.0) as usize;
            let real_n = 8 - 2 * pairs_n;
            // magnitudes over six decades, either sign, at least 1 % apart
            let mut real: Vec<f64> = Vec::new();
            while real.len() < real_n {
                let r = 10f64.powf(uniform() * 6.0 - 3.0) * if uniform() < 0.5 { -1.0 } else { 1.0 };
                if real.iter().all(|&x: &f64| (x - r).abs() > 0.01 * r.abs().max(x.abs())) {
                    real.push(r);
                }
            }
            let pairs: Vec<(f64, f64)> = (0..pairs_n).map(|_| (uniform() * 4.0 - 2.0, 0.1 + uniform() * 2.0)).collect();
            let (c, scale) = product(&real, &pairs);
            cases += 1;
            let mut iso: Isolation<32> = Isolation::default();
            if !isolate_by_descartes(&c, &scale, 1e-12, &mut iso) {
                assert_eq!(iso.simple.len, 0, "a refusal left brackets behind");
                continue;
            }
            answered += 1;
            assert!(iso.by_descartes && !iso.unsure && iso.clusters.len == 0 && iso.doubtful.len == 0);
            let mut positive: Vec<f64> = real.iter().copied().filter(|&r| r > 0.0).collect();
            positive.sort_by(f64::total_cmp);
            let brackets = iso.simple.as_slice();
            assert_eq!(brackets.len(), positive.len(), "roots {real:?}: brackets {brackets:?}");
            for (b, &r) in brackets.iter().zip(&positive) {
                assert!(b.lo < r && r < b.hi, "root {r} not in its bracket {b:?}");
                assert!((b.u - r).abs() <= 1e-8 * r, "root {r} found as {}", b.u);
            }
        }
        assert!(answered * 10 >= cases * 9, "answered {answered} of {cases}: the fast path is not taken");
    }

    /// A double root, or a pair of complex roots within rounding of one, on the
    /// half-line: no sign around it is provable, so the Descartes isolation leaves
    /// the case to the knots; a close pair of simple roots is bracketed or left too.
    #[test]
    fn the_descartes_isolation_leaves_near_double_roots_to_the_knots() {
        for (real, pairs) in [
            (vec![1.0, 1.0, -2.0, 3.0, 0.5, -0.25], vec![(0.3, 1.0)]),
            (vec![-1.0, 2.0, 3.0, 0.5, -0.25, 7.0], vec![(1.5, 1e-9)]),
            (vec![0.125, 0.125, 0.125, 4.0, 5.0, 6.0, -1.0, -2.0], vec![]),
        ] {
            let (c, scale) = product(&real, &pairs);
            let mut iso: Isolation<32> = Isolation::default();
            assert!(!isolate_by_descartes(&c, &scale, 1e-12, &mut iso), "{real:?} {pairs:?}");
        }
        // a coefficient whose terms could underflow in the transformations: declined
        let (mut c, mut scale) = product(&[1.0, 2.0, 3.0, 4.0, -1.0, -2.0, -3.0, -4.0], &[]);
        c[3] = 1e-120;
        scale[3] = 1e-120;
        let mut iso: Isolation<32> = Isolation::default();
        assert!(!isolate_by_descartes(&c, &scale, 1e-12, &mut iso));
        // two simple roots 1e-9 apart: either both bracketed or no answer
        let (c, scale) = product(&[1.0, 1.0 + 1e-9, -2.0, 3.0, 0.5, -0.25, 9.0, 10.0], &[]);
        let mut iso: Isolation<32> = Isolation::default();
        if isolate_by_descartes(&c, &scale, 1e-12, &mut iso) {
            assert_eq!(iso.simple.len, 6);
        }
    }
}
