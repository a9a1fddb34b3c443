//! Eigenvalues of a real 3 × 3 matrix from its characteristic polynomial: a
//! closed-form cubic (Cardano with one real root, the trigonometric form with
//! three), each root polished by Newton's method on the cubic, the complex pair
//! from the deflated quadratic. A few hundred flops against a general Schur
//! decomposition's thousands; accurate to rounding relative to the matrix's
//! size for eigenvalues that are not (nearly) multiple, where any method's
//! eigenvalues are ill-conditioned anyway.

/// The eigenvalues `[re, im]` of `a`, sorted by real part, then imaginary part.
pub fn eigenvalues(a: &[[f64; 3]; 3]) -> [[f64; 2]; 3] {
    // λ³ + p λ² + q λ + r
    let tr = a[0][0] + a[1][1] + a[2][2];
    let minors = a[0][0] * a[1][1] - a[0][1] * a[1][0] + a[0][0] * a[2][2] - a[0][2] * a[2][0] + a[1][1] * a[2][2]
        - a[1][2] * a[2][1];
    let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    let mut out = cubic_roots(-tr, minors, -det);
    out.sort_by(|x, y| x[0].total_cmp(&y[0]).then(x[1].total_cmp(&y[1])));
    out
}

/// The roots `[re, im]` of `λ³ + p λ² + q λ + r`.
pub fn cubic_roots(p: f64, q: f64, r: f64) -> [[f64; 2]; 3] {
    let f = |x: f64| ((x + p) * x + q) * x + r;
    let df = |x: f64| (3.0 * x + 2.0 * p) * x + q;
    let newton = |mut x: f64| {
        for _ in 0..3 {
            let d = df(x);
            if d == 0.0 {
                break;
            }
            let next = x - f(x) / d;
            if !next.is_finite() || f(next).abs() >= f(x).abs() {
                break;
            }
            x = next;
        }
        x
    };
    // depressed: λ = μ − p/3, μ³ + a μ + b
    let s = p / 3.0;
    let a = q - p * s;
    let b = r - s * q + 2.0 * s * s * s;
    let disc = (b / 2.0) * (b / 2.0) + (a / 3.0) * (a / 3.0) * (a / 3.0);
    if disc > 0.0 || a >= 0.0 {
        // one real root (or a triple one): Cardano without cancellation
        let w = -(b / 2.0) - (b / 2.0).signum() * disc.max(0.0).sqrt();
        let u = w.cbrt();
        let mu = if u != 0.0 { u - a / (3.0 * u) } else { 0.0 };
        let x = newton(mu - s);
        // the other two from λ² + (p + x) λ + (q + x (p + x))
        let (c1, c0) = (p + x, q + x * (p + x));
        let d = c1 * c1 - 4.0 * c0;
        if d < 0.0 {
            let (re, im) = (-c1 / 2.0, (-d).sqrt() / 2.0);
            [[x, 0.0], [re, -im], [re, im]]
        } else {
            let t = -0.5 * (c1 + c1.signum() * d.sqrt());
            let (y, z) = if t != 0.0 { (t, c0 / t) } else { (0.0, 0.0) };
            [[x, 0.0], [newton(y), 0.0], [newton(z), 0.0]]
        }
    } else {
        // three real roots: the trigonometric form
        let m = 2.0 * (-a / 3.0).sqrt();
        let arg = (3.0 * b / (a * m)).clamp(-1.0, 1.0);
        let theta = arg.acos() / 3.0;
        let root = |k: f64| newton(m * (theta - k * std::f64::consts::TAU / 3.0).cos() - s);
        [[root(0.0), 0.0], [root(1.0), 0.0], [root(2.0), 0.0]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against nalgebra's Schur decomposition on random matrices of real and
    /// complex spectra, over magnitudes.
    #[test]
    fn eigenvalues_match_the_schur_decomposition() {
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut complex = 0;
        for case in 0..20_000 {
            let scale = 10f64.powi(case % 7 - 3);
            let a: [[f64; 3]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| scale * next()));
            let m = nalgebra::Matrix3::from_fn(|i, j| a[i][j]);
            let mut want: Vec<[f64; 2]> = m.complex_eigenvalues().iter().map(|c| [c.re, c.im]).collect();
            want.sort_by(|x, y| x[0].total_cmp(&y[0]).then(x[1].total_cmp(&y[1])));
            let got = eigenvalues(&a);
            let size = want.iter().map(|e| e[0].hypot(e[1])).fold(0.0, f64::max);
            // closest pairs of eigenvalues: their separation conditions both answers
            let gap = (0..3)
                .flat_map(|i| (i + 1..3).map(move |j| (i, j)))
                .map(|(i, j)| (want[i][0] - want[j][0]).hypot(want[i][1] - want[j][1]))
                .fold(f64::INFINITY, f64::min);
            if gap < 1e-3 * size {
                continue;
            }
            complex += usize::from(want.iter().any(|e| e[1] != 0.0));
            for (g, w) in got.iter().zip(&want) {
                let err = (g[0] - w[0]).hypot(g[1].abs() - w[1].abs());
                assert!(err <= 1e-9 * size, "case {case}: {got:?} vs {want:?}");
            }
        }
        assert!(complex > 5000, "{complex}");
    }

    #[test]
    fn cubic_roots_of_known_cubics() {
        // (λ − 1)(λ − 2)(λ + 3) = λ³ − 7λ + 6
        let mut r = cubic_roots(0.0, -7.0, 6.0);
        r.sort_by(|a, b| a[0].total_cmp(&b[0]));
        for (g, w) in r.iter().zip([-3.0, 1.0, 2.0]) {
            assert!((g[0] - w).abs() < 1e-14 && g[1] == 0.0, "{r:?}");
        }
        // (λ + 1)(λ² + 2λ + 5): −1, −1 ± 2i
        let r = cubic_roots(3.0, 7.0, 5.0);
        assert!(r.iter().any(|e| (e[0] + 1.0).abs() < 1e-14 && e[1] == 0.0), "{r:?}");
        assert!(
            r.iter().filter(|e| (e[0] + 1.0).abs() < 1e-14 && (e[1].abs() - 2.0).abs() < 1e-14).count() == 2,
            "{r:?}"
        );
        // a triple root at 0
        assert_eq!(cubic_roots(0.0, 0.0, 0.0), [[0.0, 0.0]; 3]);
    }
}
