//! Second-order truncated Taylor arithmetic in two variables ("jets"), generic
//! over the coefficient type so that jets can be nested: exact first and second
//! derivatives without finite differences.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// What the reference computation needs of a number type.
pub trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// A constant.
    fn cst(x: f64) -> Self;
    /// sine and cosine.
    fn sin_cos(self) -> (Self, Self);
    /// The value part (for nested jets: the innermost value).
    fn value(self) -> f64;
}

impl Scalar for f64 {
    fn cst(x: f64) -> Self {
        x
    }
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    fn value(self) -> f64 {
        self
    }
}

/// `f(x0 + h)` to second order in `h = (h1, h2)`: value, gradient, Hessian.
#[derive(Debug, Clone, Copy)]
pub struct Jet<T> {
    /// Value.
    pub v: T,
    /// ∂/∂h1.
    pub d1: T,
    /// ∂/∂h2.
    pub d2: T,
    /// ∂²/∂h1².
    pub d11: T,
    /// ∂²/∂h1∂h2.
    pub d12: T,
    /// ∂²/∂h2².
    pub d22: T,
}

impl<T: Scalar> Jet<T> {
    /// A constant.
    pub fn constant(v: T) -> Self {
        let z = T::cst(0.0);
        Jet { v, d1: z, d2: z, d11: z, d12: z, d22: z }
    }
    /// The first variable at value `v`.
    pub fn var1(v: T) -> Self {
        Jet { d1: T::cst(1.0), ..Self::constant(v) }
    }
    /// The second variable at value `v`.
    pub fn var2(v: T) -> Self {
        Jet { d2: T::cst(1.0), ..Self::constant(v) }
    }
    /// Compose with a scalar function given its value and first two derivatives at `self.v`.
    pub fn chain(self, h0: T, h1: T, h2: T) -> Self {
        Jet {
            v: h0,
            d1: h1 * self.d1,
            d2: h1 * self.d2,
            d11: h2 * self.d1 * self.d1 + h1 * self.d11,
            d12: h2 * self.d1 * self.d2 + h1 * self.d12,
            d22: h2 * self.d2 * self.d2 + h1 * self.d22,
        }
    }
    /// Multiply by a coefficient.
    pub fn scale(self, k: T) -> Self {
        Jet { v: self.v * k, d1: self.d1 * k, d2: self.d2 * k, d11: self.d11 * k, d12: self.d12 * k, d22: self.d22 * k }
    }
}

impl<T: Scalar> Add for Jet<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Jet {
            v: self.v + o.v,
            d1: self.d1 + o.d1,
            d2: self.d2 + o.d2,
            d11: self.d11 + o.d11,
            d12: self.d12 + o.d12,
            d22: self.d22 + o.d22,
        }
    }
}

impl<T: Scalar> Sub for Jet<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Jet {
            v: self.v - o.v,
            d1: self.d1 - o.d1,
            d2: self.d2 - o.d2,
            d11: self.d11 - o.d11,
            d12: self.d12 - o.d12,
            d22: self.d22 - o.d22,
        }
    }
}

impl<T: Scalar> Neg for Jet<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Jet { v: -self.v, d1: -self.d1, d2: -self.d2, d11: -self.d11, d12: -self.d12, d22: -self.d22 }
    }
}

impl<T: Scalar> Mul for Jet<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let two = T::cst(2.0);
        Jet {
            v: self.v * o.v,
            d1: self.d1 * o.v + self.v * o.d1,
            d2: self.d2 * o.v + self.v * o.d2,
            d11: self.d11 * o.v + two * self.d1 * o.d1 + self.v * o.d11,
            d12: self.d12 * o.v + self.d1 * o.d2 + self.d2 * o.d1 + self.v * o.d12,
            d22: self.d22 * o.v + two * self.d2 * o.d2 + self.v * o.d22,
        }
    }
}

impl<T: Scalar> Div for Jet<T> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let inv = T::cst(1.0) / o.v;
        let inv2 = inv * inv;
        self * o.chain(inv, -inv2, T::cst(2.0) * inv2 * inv)
    }
}

impl<T: Scalar> Scalar for Jet<T> {
    fn cst(x: f64) -> Self {
        Jet::constant(T::cst(x))
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }
    fn value(self) -> f64 {
        self.v.value()
    }
}
