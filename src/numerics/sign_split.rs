//! Integrals of `sign(f)·h` over an interval, `f` and `h` smooth and known at the
//! nodes of a Gauss–Legendre rule: the rule's weights split at the zeros of `f`.
//!
//! A quadratic drag `|V|·V` has a jump in its second derivative where `V` changes
//! sign, so the plain Gauss rule on `|V|V·g` converges only algebraically in its
//! nodes. Written as `sign(V)·(V²g)`, with `V²g` smooth, the integral is
//! `Σ_j W_j (V²g)(ξ_j)` with `W_j = ∫ sign(V̂) ℓ_j`: `V̂` the interpolant of `V` at
//! the nodes, `ℓ_j` their Lagrange polynomials. That is spectrally accurate again,
//! and it is the plain rule wherever `V̂` keeps its sign. [`SignSplit::factors`]
//! gives `W_j / w_j` (`±1` there).
//!
//! Built from the discrete Legendre expansion of the nodes,
//! `ℓ_j(x) = w_j Σ_{k<n} (k + ½) P_k(x_j) P_k(x)` on `[−1, 1]`, and
//! `∫_{−1}^{z} P_k = (P_{k+1} − P_{k−1})(z)/(2k + 1)`, and the barycentric formula
//! for `V̂` at a point: `O(n)` per evaluation of `V̂` and per zero, one `O(n²)`
//! product for the weights.

use super::quadrature::{dot, gauss_legendre};

/// The `n`-point Gauss–Legendre rule's split weights (any interval: the factors do
/// not depend on its length).
#[derive(Debug, Clone)]
pub struct SignSplit {
    n: usize,
    /// The nodes on `[−1, 1]`.
    x: Vec<f64>,
    /// The nodes' barycentric weights, `(−1)^j √((1 − x_j²) w_j)`.
    bary: Vec<f64>,
    /// `P_k(x_j)` at `j·n + k`.
    p: Vec<f64>,
    /// `ℓ_j(−1)` and `ℓ_j(1)`: the interpolant's values at the ends.
    ends: [Vec<f64>; 2],
}

/// `P_0 … P_n` at `x` into `out` (length `n + 1`).
fn legendre_into(x: f64, out: &mut [f64]) {
    out[0] = 1.0;
    if out.len() > 1 {
        out[1] = x;
    }
    for k in 2..out.len() {
        let kf = k as f64;
        out[k] = ((2.0 * kf - 1.0) * x * out[k - 1] - (kf - 1.0) * out[k - 2]) / kf;
    }
}

impl SignSplit {
    /// The split for the `n`-point rule of [`gauss_legendre`].
    pub fn new(n: usize) -> SignSplit {
        let rule = gauss_legendre(n);
        let x: Vec<f64> = rule.node.iter().map(|&xi| 2.0 * xi - 1.0).collect();
        let w: Vec<f64> = rule.weight.iter().map(|w| 2.0 * w).collect();
        let mut p = vec![0.0; n * n];
        let mut row = vec![0.0; n + 1];
        for (j, &xj) in x.iter().enumerate() {
            legendre_into(xj, &mut row);
            p[j * n..(j + 1) * n].copy_from_slice(&row[..n]);
        }
        let mut ends = [vec![0.0; n], vec![0.0; n]];
        for j in 0..n {
            for k in 0..n {
                let c = w[j] * (k as f64 + 0.5) * p[j * n + k];
                // P_k(1) = 1, P_k(−1) = (−1)^k
                ends[1][j] += c;
                ends[0][j] += if k % 2 == 0 { c } else { -c };
            }
        }
        // (ascending nodes: the signs alternate)
        let bary = (0..n)
            .map(|j| {
                let b = ((1.0 - x[j] * x[j]) * w[j]).sqrt();
                if j % 2 == 0 {
                    b
                } else {
                    -b
                }
            })
            .collect();
        SignSplit { n, x, bary, p, ends }
    }

    /// The interpolant of `f` at `z` (barycentric, `O(n)`).
    fn eval(&self, f: &[f64], z: f64) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for ((&x, &l), &fj) in self.x.iter().zip(&self.bary).zip(f) {
            let d = z - x;
            if d == 0.0 {
                return fj;
            }
            let t = l / d;
            num += t * fj;
            den += t;
        }
        num / den
    }

    /// The zero of `f`'s interpolant in `(a, b)`, where its values `fa`, `fb` have
    /// opposite signs: regula falsi with the Illinois halving, to 1e-14 or to a
    /// value within `tiny` of zero (the
    /// integrand `V²·g` is zero at the zero, so an error `δz` moves the integral by
    /// `O(δz³)`).
    fn zero(&self, f: &[f64], (mut a, mut b): (f64, f64), (mut fa, mut fb): (f64, f64), tiny: f64) -> f64 {
        let mut side = 0i8;
        for _ in 0..200 {
            let z = if fa != fb { (a * fb - b * fa) / (fb - fa) } else { 0.5 * (a + b) };
            let z = if z > a && z < b { z } else { 0.5 * (a + b) };
            if b - a <= 1e-14 {
                return z;
            }
            let v = self.eval(f, z);
            if v.abs() <= tiny {
                return z;
            }
            if (v < 0.0) == (fa < 0.0) {
                (a, fa) = (z, v);
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                (b, fb) = (z, v);
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
            if (b - a) <= 1e-14 {
                return 0.5 * (a + b);
            }
        }
        0.5 * (a + b)
    }

    /// The factors `W_j / w_j` for the values `f` at the nodes (`W_j = ∫ sign(f̂) ℓ_j`
    /// over the interval, `w_j = ∫ ℓ_j` the rule's weight), into `out`; `work` is
    /// scratch. Returns the number of zeros of `f̂` the split found (0: every factor
    /// is `±1`, `f̂`'s sign). A zero is found between two of the values
    /// `f̂(−1), f(x_0), …, f(x_{n−1}), f̂(1)` of opposite signs (values within 1e-13
    /// of the largest do not count at the ends); the sign of `f̂` may change twice
    /// between two neighbours unnoticed, where `f̂` is small.
    pub fn factors(&self, f: &[f64], out: &mut [f64], work: &mut Vec<f64>) -> usize {
        let n = self.n;
        assert!(f.len() == n && out.len() == n, "split: {} values, {} factors for {n} nodes", f.len(), out.len());
        let scale = f.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let tiny = 1e-13 * scale;
        let end = |e: &[f64]| {
            let v = dot(e, f);
            if v.abs() <= tiny {
                0.0
            } else {
                v
            }
        };
        let (left, right) = (end(&self.ends[0]), end(&self.ends[1]));
        // W_j/w_j = σ_r + Σ_i 2σ_{i−1} Ĩ_j(z_i) over the zeros z_i, Ĩ_j(z) = ∫_{−1}^{z} ℓ_j / w_j
        //   = ½(z + 1) + ½ Σ_{k≥1} P_k(x_j) (P_{k+1}(z) − P_{k−1}(z)): the zeros' sums
        // first (`D_k`, `O(n)` each), then one product with `P`
        work.resize(2 * n + 1, 0.0);
        let (pz, sums) = work.split_at_mut(n + 1);
        sums.iter_mut().for_each(|d| *d = 0.0);
        let mut constant = 0.0;
        let mut last: Option<(f64, f64)> = None;
        let (mut first, mut sign, mut count) = (0.0, 0.0, 0);
        let samples = std::iter::once((-1.0, left))
            .chain(self.x.iter().copied().zip(f.iter().copied()))
            .chain(std::iter::once((1.0, right)));
        for (x, v) in samples {
            if v == 0.0 {
                continue;
            }
            match last {
                None => (first, sign) = (v.signum(), v.signum()),
                Some((xl, vl)) if (vl < 0.0) != (v < 0.0) => {
                    let z = self.zero(f, (xl, x), (vl, v), 1e-15 * scale);
                    legendre_into(z, pz);
                    constant += sign * (z + 1.0);
                    for (k, d) in sums.iter_mut().enumerate().skip(1) {
                        *d += sign * (pz[k + 1] - pz[k - 1]);
                    }
                    sign = -sign;
                    count += 1;
                }
                _ => {}
            }
            last = Some((x, v));
        }
        if count == 0 {
            // one sign throughout
            out.iter_mut().for_each(|o| *o = if first == 0.0 { 1.0 } else { first });
            return 0;
        }
        for (j, o) in out.iter_mut().enumerate() {
            *o = sign + constant + dot(&self.p[j * n..(j + 1) * n], sums);
        }
        count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `∫₀¹ sign(cos(a·ξ + b)) e^ξ dξ` in closed form, the zeros of the cosine
    /// listed exactly: an independent value for the split rule.
    fn exact(a: f64, b: f64) -> f64 {
        let pi = std::f64::consts::PI;
        let mut cuts = vec![0.0];
        let mut k = ((b - pi / 2.0) / pi).floor() as i64;
        loop {
            let z = ((k as f64 + 0.5) * pi - b) / a;
            if z >= 1.0 {
                break;
            }
            if z > 0.0 {
                cuts.push(z);
            }
            k += 1;
        }
        cuts.push(1.0);
        cuts.windows(2)
            .map(|w| {
                let mid = 0.5 * (w[0] + w[1]);
                (a * mid + b).cos().signum() * (w[1].exp() - w[0].exp())
            })
            .sum()
    }

    /// The split rule integrates `sign(f)·h` to rounding where the plain rule
    /// converges algebraically; without a zero it is the plain rule.
    #[test]
    fn the_split_weights_integrate_across_the_zeros() {
        for (a, b, zeros) in [(3.0, 0.2, 1usize), (7.0, -0.4, 2), (2.0, 0.0, 1), (1.0, 0.1, 0), (5.0, 1.2, 2)] {
            let want = exact(a, b);
            for n in [24usize, 32] {
                let rule = gauss_legendre(n);
                let split = SignSplit::new(n);
                let f: Vec<f64> = rule.node.iter().map(|&x| (a * x + b).cos()).collect();
                let (mut s, mut c) = (vec![0.0; n], Vec::new());
                assert_eq!(split.factors(&f, &mut s, &mut c), zeros, "zeros of cos({a}ξ + {b})");
                let got: f64 = rule.node.iter().zip(&rule.weight).zip(&s).map(|((x, w), s)| w * s * x.exp()).sum();
                let plain: f64 =
                    rule.node.iter().zip(&rule.weight).zip(&f).map(|((x, w), f)| w * f.signum() * x.exp()).sum();
                assert!((got - want).abs() < 1e-13, "{n} nodes, cos({a}ξ + {b}): {got} against {want}");
                if zeros > 0 {
                    // (the plain rule's error is of the order of a weight)
                    assert!((plain - want).abs() > 1e-5, "{n}: plain {plain} against {want}");
                } else {
                    assert!(s.iter().all(|&s| s == 1.0), "no zero: the plain rule");
                }
            }
        }
    }
}
