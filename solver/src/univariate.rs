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
}

impl<const N: usize> Default for Isolation<N> {
    fn default() -> Self {
        Isolation {
            simple: Few::new(),
            clusters: Few::new(),
            doubtful: Few::new(),
            critical: Few::new(),
            unsure: false,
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
        return 2f64.powi(e.ceil().clamp(-1000.0, 1000.0) as i32);
    }
    let e = field - 1022; // y < 2^e
    let j = j as i32;
    let k = (e.div_euclid(j) + i32::from(e.rem_euclid(j) != 0)).clamp(-1000, 1000);
    f64::from_bits(((k + 1023) as u64) << 52)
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
}
