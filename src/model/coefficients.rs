//! The balance coefficients of a gait at a parameter point.

use serde::Serialize;

use crate::gait::GaitSpec;

/// The 6 + 6 coefficients of the two balance equations, in the paper's
/// normalisation (both equations multiplied by `2/m`, `m = πρb²/4`) and
/// monomial order `1, ω1, ω1², v, ω1·v, v²` with `v = ω1·R`:
///
/// ```text
/// a0 + a1 ω1 + a2 ω1² + a3 v + a4 ω1 v + a5 v² = 0   (tangential force, eq. 11)
/// A0 + A1 ω1 + A2 ω1² + A3 v + A4 ω1 v + A5 v² = 0   (moment, eq. 14)
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Coefficients {
    /// Force-balance coefficients `a0..a5`.
    pub a: [f64; 6],
    /// Moment-balance coefficients `A0..A5`.
    #[serde(rename = "A")]
    pub big_a: [f64; 6],
}

impl Coefficients {
    /// Split the generated 12-vector.
    pub fn from_array(x: [f64; 12]) -> Self {
        let mut a = [0.0; 6];
        let mut big_a = [0.0; 6];
        a.copy_from_slice(&x[..6]);
        big_a.copy_from_slice(&x[6..]);
        Coefficients { a, big_a }
    }

    /// Evaluate the force balance at `(ω1, v)`.
    pub fn force(&self, w1: f64, v: f64) -> f64 {
        eval(&self.a, w1, v)
    }

    /// Evaluate the moment balance at `(ω1, v)`.
    pub fn moment(&self, w1: f64, v: f64) -> f64 {
        eval(&self.big_a, w1, v)
    }
}

fn eval(c: &[f64; 6], w1: f64, v: f64) -> f64 {
    c[0] + c[1] * w1 + c[2] * w1 * w1 + c[3] * v + c[4] * w1 * v + c[5] * v * v
}

/// Coefficients of `gait` at the parameter vector `values` (one value per
/// parameter, in the gait's order).
///
/// # Panics
/// If `values` does not have one entry per parameter.
pub fn coefficients(gait: &GaitSpec, values: &[f64]) -> Coefficients {
    assert_eq!(values.len(), gait.parameters.len(), "one value per parameter of gait `{}`", gait.name);
    Coefficients::from_array((gait.coefficients)(values))
}
