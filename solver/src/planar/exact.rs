//! The exact number of real solutions, where rounding leaves the floating
//! certificates undecided: the eliminant of a frame in integer arithmetic, and
//! Sturm's theorem on it.
//!
//! The input coefficients are doubles, hence dyadic rationals: each equation times
//! a power of two is an integer quadric, and the frame's shears are multiples of
//! 1/4, so the sheared equations times 16 are integer quadrics in `(t, p, q)`. With
//! `D = det C` and `adj C` in place of `C⁻¹`, the normal form's `A_j`, `B_j` are
//! `D` times the true ones and `D·(adj C · C_j)` is `D²` times the true `C_j`; the
//! eliminant is weighted-homogeneous of weight 8 (`A`, `B` weight 1, `C` weight 2),
//! so the integer eliminant is `D⁸ E(t)`: the same roots, the same signs.
//!
//! **Why a count of the eliminant's real roots bounds the real solutions.** At a
//! solution `(t, p, q)`, `(p, q, 1)` is in the kernel of the matrix `L(t)` of the three
//! linear forms, and `E = det L`. At a simple root `t*` of `E`, `L(t*)` has rank 2
//! (were every 2 × 2 minor zero there, `E = det L` would vanish to second order,
//! its derivative being a combination of them), so its kernel is a line and at most
//! one solution lies over `t*`; that solution is real, since its conjugate lies over
//! `t*` too. Every real solution has a real `t`, a root of `E`. So when every real
//! root of `E` in a set is simple (no real root of `gcd(E, E')` there: a multiple
//! complex root does not matter), the real solutions with `t` in the set number at
//! most the distinct real roots of `E` there, which Sturm's theorem counts exactly. As many real solutions proved in disjoint balls
//! (Newton–Kantorovich, [`super::bezout`]) with `t` in the set are all of them.
//! Unlike Bézout's count, this holds whatever lies at infinity (the zero-bias
//! structure has two solutions there).

use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, Zero};

use super::eliminant::{eliminant, Poly};
use super::{Quadric, LIN, QUAD};

/// `x = m · 2^e` exactly (`x` finite).
fn dyadic(x: f64) -> (i64, i32) {
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i64;
    if exp == 0 {
        (sign * frac, -1074)
    } else {
        (sign * (frac | (1i64 << 52)), exp - 1075)
    }
}

/// The equation times a power of two, with integer coefficients.
fn integer_quadric(q: &Quadric) -> Option<[BigInt; 10]> {
    if q.0.iter().any(|c| !c.is_finite()) {
        return None;
    }
    let parts = q.0.map(dyadic);
    let lowest = parts.iter().filter(|(m, _)| *m != 0).map(|&(_, e)| e).min().unwrap_or(0);
    Some(parts.map(|(m, e)| BigInt::from(m) << ((e - lowest) as usize)))
}

/// `16 P(T y)` for the integer quadric `P` and a frame `T` whose entries are
/// multiples of 1/4: an integer quadric in `y = (t, p, q)`.
fn sheared(c: &[BigInt; 10], t4: &[[i64; 3]; 3]) -> [BigInt; 10] {
    let mut out: [BigInt; 10] = std::array::from_fn(|_| BigInt::zero());
    out[0] = &c[0] * 16;
    for r in 0..3 {
        // 4 c_r (T4 y)_r
        for k in 0..3 {
            if t4[r][k] != 0 {
                out[LIN[k]] += &c[LIN[r]] * (4 * t4[r][k]);
            }
        }
        for s in r..3 {
            // c_rs (T4 y)_r (T4 y)_s
            let crs = &c[QUAD[r][s]];
            if crs.is_zero() {
                continue;
            }
            for k in 0..3 {
                for l in 0..3 {
                    let m = t4[r][k] * t4[s][l];
                    if m != 0 {
                        out[QUAD[k][l]] += crs * m;
                    }
                }
            }
        }
    }
    out
}

/// The eliminant in the frame `x = T (t, p, q)` exactly, up to a positive factor;
/// `None` if `T` is not a multiple of 1/4 or the leading block is singular.
fn integer_eliminant(eqs: &[Quadric; 3], t: &[[f64; 3]; 3]) -> Option<Vec<BigInt>> {
    let mut t4 = [[0i64; 3]; 3];
    for r in 0..3 {
        for k in 0..3 {
            let v = 4.0 * t[r][k];
            if v != v.round() || v.abs() > 64.0 {
                return None;
            }
            t4[r][k] = v as i64;
        }
    }
    let s: Vec<[BigInt; 10]> =
        eqs.iter().map(|e| integer_quadric(e).map(|c| sheared(&c, &t4))).collect::<Option<_>>()?;
    // the leading block: coefficients of p², pq, q²
    let c: [[&BigInt; 3]; 3] = std::array::from_fn(|i| [&s[i][5], &s[i][8], &s[i][9]]);
    let cof = |r: usize, k: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        c[r1][k1] * c[r2][k2] - c[r1][k2] * c[r2][k1]
    };
    let d: BigInt = (0..3).map(|k| c[0][k] * cof(0, k)).sum();
    if d.is_zero() {
        return None;
    }
    // adj C: adj[k][r] = cofactor (r, k)
    let adj: [[BigInt; 3]; 3] = std::array::from_fn(|k| std::array::from_fn(|r| cof(r, k)));
    let part = |idx: &[usize], factor: &BigInt| -> [Poly<BigInt>; 3] {
        std::array::from_fn(|j| {
            let mut out: Poly<BigInt> = std::array::from_fn(|_| BigInt::zero());
            for (k, &m) in idx.iter().enumerate() {
                out[k] = (0..3).map(|i| &adj[j][i] * &s[i][m]).sum::<BigInt>() * factor;
            }
            out
        })
    };
    let one = BigInt::one();
    let (a, b, cc) = (part(&[3, 4], &one), part(&[6, 7], &one), part(&[0, 1, 2], &d));
    let e = eliminant(&a, &b, &cc);
    let mut e: Vec<BigInt> = e.into_iter().collect();
    while e.last().is_some_and(|x| x.is_zero()) {
        e.pop();
    }
    (!e.is_empty()).then_some(e)
}

/// `p` divided by the gcd of its coefficients (a positive factor).
fn primitive(mut p: Vec<BigInt>) -> Vec<BigInt> {
    // the smallest coefficients first, and no further once the gcd is 1 (the usual
    // end, and the gcd's cost is in the long coefficients)
    let mut order: Vec<usize> = (0..p.len()).filter(|&k| !p[k].is_zero()).collect();
    order.sort_by_key(|&k| p[k].bits());
    let mut g = BigInt::zero();
    for k in order {
        g = g.gcd(&p[k]);
        if g.is_one() {
            return p;
        }
    }
    if !g.is_zero() && !g.is_one() {
        for c in &mut p {
            *c /= &g;
        }
    }
    p
}

/// The remainder of `a` by `b` times a positive factor (a pseudo-remainder with the
/// sign of `lc(b)^(δ+1)` taken out), trimmed.
fn positive_remainder(a: &[BigInt], b: &[BigInt]) -> Vec<BigInt> {
    let mut r: Vec<BigInt> = a.to_vec();
    let lb = b.last().expect("nonzero divisor");
    let db = b.len() - 1;
    let mut steps = 0usize;
    while r.len() > db && !r.is_empty() {
        let lr = r.last().unwrap().clone();
        let shift = r.len() - 1 - db;
        for c in &mut r {
            *c *= lb;
        }
        for (k, bk) in b.iter().enumerate() {
            r[shift + k] -= &lr * bk;
        }
        r.pop();
        steps += 1;
        while r.last().is_some_and(|x| x.is_zero()) {
            r.pop();
        }
    }
    // r = lb^steps · (a mod b): undo a negative factor
    if lb.is_negative() && steps % 2 == 1 {
        for c in &mut r {
            *c = -c.clone();
        }
    }
    primitive(r)
}

/// The sign of `p` at `+∞`, `−∞` or `0⁺`.
fn sign_at(p: &[BigInt], at: At) -> i8 {
    let lead = |c: &BigInt| if c.is_negative() { -1 } else { 1 };
    match at {
        At::PlusInfinity => lead(p.last().unwrap()),
        At::MinusInfinity => lead(p.last().unwrap()) * if (p.len() - 1) % 2 == 1 { -1 } else { 1 },
        At::ZeroPlus => lead(p.iter().find(|c| !c.is_zero()).unwrap()),
    }
}

#[derive(Clone, Copy)]
enum At {
    PlusInfinity,
    MinusInfinity,
    ZeroPlus,
}

/// The number of distinct real roots of `e` on `t ≥ 0` (`positive`) or on the whole
/// line, if every one of them is simple; `None` if a multiple root is real there.
/// (Sturm's sequence ends in `gcd(e, e')`; its sign variations count the distinct
/// real roots whatever the multiplicities, since dividing the sequence by the gcd
/// leaves them unchanged where the gcd does not vanish. The gcd's roots are the
/// multiple ones: a complex one does not matter.)
fn simple_real_roots(e: Vec<BigInt>, positive: bool) -> Option<usize> {
    if e.len() == 1 {
        return Some(0);
    }
    let derivative: Vec<BigInt> = e.iter().enumerate().skip(1).map(|(k, c)| c * k).collect();
    let mut seq = vec![primitive(e), primitive(derivative)];
    loop {
        let n = seq.len();
        let r = positive_remainder(&seq[n - 2], &seq[n - 1]);
        if r.is_empty() {
            break;
        }
        // Sturm: the negated remainder
        seq.push(r.into_iter().map(|c| -c).collect());
    }
    // a multiple root where the roots count refuses; elsewhere (complex, or t < 0 on
    // the half-line) it does not matter
    let gcd = seq.last().unwrap();
    if gcd.len() > 1 && simple_real_roots(gcd.clone(), positive)? > 0 {
        return None;
    }
    let changes = |at: At| {
        let signs: Vec<i8> = seq.iter().map(|p| sign_at(p, at)).collect();
        signs.windows(2).filter(|w| w[0] != w[1]).count()
    };
    let from = if positive { At::ZeroPlus } else { At::MinusInfinity };
    let at_zero = positive && seq[0][0].is_zero();
    Some(changes(from) - changes(At::PlusInfinity) + usize::from(at_zero))
}

/// A frame's eliminant, computed once in integer arithmetic: what the exact
/// certificate and the extra Bézout starts use.
pub(crate) struct Exact {
    /// The number of distinct real roots where they count (`t ≥ 0` when
    /// `positive`, else anywhere) if each of them is simple: then the number of real
    /// solutions there is at most this (module documentation).
    pub(crate) real_roots: Option<usize>,
    /// The coefficients rounded to doubles (scaled by a power of two into range).
    pub(crate) rounded: Vec<f64>,
}

/// The exact eliminant of `eqs` in the frame `x = T (t, p, q)` (entries multiples
/// of 1/4); `None` if there is none (a singular leading block, `E ≡ 0`).
pub(crate) fn exact(eqs: &[Quadric; 3], t: &[[f64; 3]; 3], positive: bool) -> Option<Exact> {
    use num_traits::ToPrimitive;
    let e = integer_eliminant(eqs, t)?;
    let bits = e.iter().map(|c| c.bits()).max().unwrap_or(0);
    let shift = bits.saturating_sub(900) as usize;
    let rounded = e.iter().map(|c| (c >> shift).to_f64()).collect::<Option<_>>()?;
    Some(Exact { real_roots: simple_real_roots(e, positive), rounded })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ints(c: &[i64]) -> Vec<BigInt> {
        c.iter().map(|&x| BigInt::from(x)).collect()
    }

    #[test]
    fn sturm_counts_distinct_real_roots() {
        // (t − 1)(t − 2)(t + 3)(t² + 1) = t⁵ − 0 t⁴ − 6 t³ + 6 t² ... built by product
        let mul = |a: &[i64], b: &[i64]| {
            let mut out = vec![0i64; a.len() + b.len() - 1];
            for (i, x) in a.iter().enumerate() {
                for (j, y) in b.iter().enumerate() {
                    out[i + j] += x * y;
                }
            }
            out
        };
        let p = mul(&mul(&mul(&[-1, 1], &[-2, 1]), &[3, 1]), &[1, 0, 1]);
        assert_eq!(simple_real_roots(ints(&p), false), Some(3));
        assert_eq!(simple_real_roots(ints(&p), true), Some(2));
        // a root at zero counts on the half-line
        let z = mul(&p, &[0, 1]);
        assert_eq!(simple_real_roots(ints(&z), true), Some(3));
        assert_eq!(simple_real_roots(ints(&z), false), Some(4));
        // a negative leading coefficient
        let n: Vec<i64> = p.iter().map(|c| -c).collect();
        assert_eq!(simple_real_roots(ints(&n), false), Some(3));
        // a double real root is refused
        let d = mul(&p, &[-1, 1]);
        assert_eq!(simple_real_roots(ints(&d), false), None);
        // a double root where the roots do not count is not (t = −3 on the half-line)
        let h = mul(&p, &[3, 1]);
        assert_eq!(simple_real_roots(ints(&h), false), None);
        assert_eq!(simple_real_roots(ints(&h), true), Some(2));
        // nor is a double complex pair: the real roots are still simple
        let c = mul(&p, &[1, 0, 1]);
        assert_eq!(simple_real_roots(ints(&c), false), Some(3));
        assert_eq!(simple_real_roots(ints(&c), true), Some(2));
        // a double root at zero counts on the half-line: refused
        let zz = mul(&mul(&p, &[0, 1]), &[0, 1]);
        assert_eq!(simple_real_roots(ints(&zz), true), None);
        // a triple real root among a double complex pair
        let t3 = mul(&mul(&mul(&c, &[-5, 1]), &[-5, 1]), &[-5, 1]);
        assert_eq!(simple_real_roots(ints(&t3), false), None);
        // no real root
        assert_eq!(simple_real_roots(ints(&[5, 0, 1]), false), Some(0));
    }

    #[test]
    fn doubles_are_split_exactly() {
        for x in [1.0, -0.375, 3.0e-310, 1.0e300, f64::MIN_POSITIVE, 0.1] {
            let (m, e) = dyadic(x);
            assert_eq!(m as f64 * 2f64.powi(e), x, "{x}");
        }
    }

    /// The product system `(x − 1)(x − 2)`, `(y − 3)(y + 1)`, `(z − 0.5)(z + 4)`
    /// mixed: eight real solutions, in any frame.
    #[test]
    fn a_product_system_has_its_eight_real_solutions() {
        let f = [
            Quadric([2.0, -3.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            Quadric([-3.0, 0.0, 0.0, -2.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),
            Quadric([-2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.5, 0.0, 0.0, 1.0]),
        ];
        let mix =
            |a: f64, b: f64, c: f64| Quadric(std::array::from_fn(|k| a * f[0].0[k] + b * f[1].0[k] + c * f[2].0[k]));
        let eqs = [mix(1.0, 2.0, -1.0), mix(0.5, -1.0, 3.0), mix(2.0, 1.0, 1.0)];
        let t = [[1.0, 0.5, 0.25], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(exact(&eqs, &t, false).and_then(|e| e.real_roots), Some(8));
        // t = x − y/2 − z/4 ≥ 0 at four of them: x ∈ {1, 2}, y ∈ {3, −1}, z ∈ {0.5, −4}
        let mut n = 0;
        for x in [1.0, 2.0] {
            for y in [3.0, -1.0] {
                for z in [0.5, -4.0] {
                    n += usize::from(x - 0.5 * y - 0.25 * z >= 0.0);
                }
            }
        }
        assert_eq!(exact(&eqs, &t, true).and_then(|e| e.real_roots), Some(n));
    }
}
