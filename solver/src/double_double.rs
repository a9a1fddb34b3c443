//! Double-double helpers beside [`twofloat`]: its `TwoFloat / TwoFloat` (0.8.4)
//! returns the quotient to about double precision only (`1/3` with a zero low
//! part), which the double-double eliminant's `C⁻¹` cannot afford.

use twofloat::TwoFloat;

/// `a / b` in double-double: three quotient digits, each from the remainder
/// computed in double-double (`TwoFloat × f64` and subtraction are accurate to
/// about `2⁻¹⁰⁴`), so that the quotient's relative error is about that too.
pub(crate) fn div(a: TwoFloat, b: TwoFloat) -> TwoFloat {
    let q1 = a.hi() / b.hi();
    let r = a - b * q1;
    let q2 = r.hi() / b.hi();
    let r = r - b * q2;
    let q3 = r.hi() / b.hi();
    TwoFloat::new_add(q1, q2) + q3
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The residual `q·b − a` of the quotient is within a few `2⁻¹⁰⁶` of `|a|`, for
    /// operands with and without low parts, of either sign and far apart in size.
    #[test]
    fn the_quotient_is_accurate_to_double_double() {
        let dd = TwoFloat::from;
        let cases = [
            (dd(1.0), dd(3.0)),
            (dd(2.0), dd(7.0)),
            (TwoFloat::new_add(1.0, 1e-20), TwoFloat::new_add(3.0, 1e-17)),
            (TwoFloat::new_div(1.0, 7.0), TwoFloat::new_div(3.0, 11.0)),
            (dd(-5e200), dd(3e-5)),
            (dd(1e-100), TwoFloat::new_add(-7e10, 1e-7)),
        ];
        for (a, b) in cases {
            let q = div(a, b);
            let r = q * b - a;
            let rel = (r.hi() + r.lo()).abs() / a.hi().abs();
            assert!(rel <= 1e-31, "{a:?} / {b:?}: residual {rel:e}");
            // (and more than double precision: the low part carries the digits)
            assert!(q.lo() != 0.0 || (q.hi() * b.hi() == a.hi()), "{a:?} / {b:?}");
        }
    }
}
