//! The Sylvester resultant of two conics in one unknown, in `f64` with its
//! magnitude scale, and in double-double arithmetic.

use std::ops::{Add, Mul, Sub};

use twofloat::TwoFloat;

use crate::Quadratic;
/// A polynomial in `u` of degree ≤ 4, ascending coefficients (no allocation).
pub(crate) type Poly = [f64; 5];

/// The arithmetic the resultant is computed in: `f64`, or double-double for the
/// extended-precision pass.
pub(crate) trait Ring: Copy + Default + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {}
impl<T: Copy + Default + Add<Output = T> + Sub<Output = T> + Mul<Output = T>> Ring for T {}

pub(crate) fn pmul<T: Ring>(a: &[T; 5], b: &[T; 5]) -> [T; 5] {
    let mut out = [T::default(); 5];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate().take(5 - i) {
            out[i + j] = out[i + j] + x * y;
        }
    }
    out
}

/// The Sylvester resultant in `v` of `P = a₁v² + b₁(u)v + c₁(u)` and
/// `Q = a₂v² + b₂(u)v + c₂(u)` (coefficients in the order of [`Quadratic`]):
/// `(a₁c₂ − a₂c₁)² − (a₁b₂ − a₂b₁)(b₁c₂ − b₂c₁)`, with `minus` for each `−`
/// (`+` on absolute values gives the magnitude of its terms).
pub(crate) fn sylvester<T: Ring>(p: &[T; 6], q: &[T; 6], minus: impl Fn(T, T) -> T + Copy) -> [T; 5] {
    let poly = |c: &[T]| -> [T; 5] { std::array::from_fn(|k| c.get(k).copied().unwrap_or_default()) };
    let comb = |a: [T; 5], b: [T; 5]| -> [T; 5] { std::array::from_fn(|k| minus(a[k], b[k])) };
    let (a1, b1, c1) = (poly(&[p[5]]), poly(&[p[3], p[4]]), poly(&[p[0], p[1], p[2]]));
    let (a2, b2, c2) = (poly(&[q[5]]), poly(&[q[3], q[4]]), poly(&[q[0], q[1], q[2]]));
    let x = comb(pmul(&a1, &c2), pmul(&a2, &c1));
    let y = comb(pmul(&a1, &b2), pmul(&a2, &b1));
    let z = comb(pmul(&b1, &c2), pmul(&b2, &c1));
    comb(pmul(&x, &x), pmul(&y, &z))
}

/// Resultant in `v` (coefficients of `u⁰..u⁴`) and the magnitude scale of each
/// coefficient (the same computation on absolute values).
pub(crate) fn resultant(p: &Quadratic, q: &Quadratic) -> (Poly, Poly) {
    let r = sylvester(&p.0, &q.0, |a, b| a - b);
    let ra = sylvester(&p.0.map(f64::abs), &q.0.map(f64::abs), |a, b| a + b);
    (r, ra)
}

/// The resultant of `p` and `q` sheared by `t`, in double-double arithmetic: the
/// shear is exact there and each coefficient is accurate to about `1e-30` of its
/// magnitude scale.
pub(crate) fn resultant_extended(p: &Quadratic, q: &Quadratic, t: f64) -> [TwoFloat; 5] {
    let shear = |e: &Quadratic| -> [TwoFloat; 6] {
        let c = &e.0;
        let dd = TwoFloat::from;
        [
            dd(c[0]),
            dd(c[1]),
            dd(c[2]),
            TwoFloat::new_mul(c[1], t) + c[3],
            TwoFloat::new_mul(2.0 * c[2], t) + c[4],
            TwoFloat::new_mul(c[2], t) * t + TwoFloat::new_mul(c[4], t) + c[5],
        ]
    };
    sylvester(&shear(p), &shear(q), |a, b| a - b)
}
