//! The three-stage Radau IIA method (order 5, L-stable) for stiff systems
//! `y′ = f(t, y)`, with simplified Newton iterations, an embedded error estimate
//! of order 3 filtered as in Hairer & Wanner's RADAU5, and the collocation
//! polynomial as dense output. Steps land exactly on every multiple of a given
//! period.
//!
//! Hairer & Wanner, *Solving Ordinary Differential Equations II*, §IV.8. Unlike
//! RADAU5 the Newton matrix `I − h·(A ⊗ J)` is factored as it stands (a `3N × 3N`
//! LU decomposition, cheap for the tens of unknowns it is used for here) instead of
//! in the eigenbasis of `A`, and the Jacobian `J` is taken by forward differences.
//!
//! The error estimate: `ŷ₁ = y₀ + h(γ₀ f(t₀, y₀) + Σ b̂ᵢ f(Yᵢ))` with `γ₀` the
//! reciprocal of `A⁻¹`'s real eigenvalue and `b̂` fixed by the order-3 conditions on
//! the nodes `0, c₁, c₂, 1`; the estimate is `(I − hγ₀J)⁻¹(ŷ₁ − y₁)`, which stays
//! bounded on stiff components where `ŷ₁ − y₁` alone does not.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

const SQ6: f64 = 2.449_489_742_783_178;

/// The nodes `c₁, c₂, c₃ = 1`.
pub const NODES: [f64; 3] = [(4.0 - SQ6) / 10.0, (4.0 + SQ6) / 10.0, 1.0];

/// The Butcher matrix of Radau IIA of order 5.
fn butcher() -> Matrix3<f64> {
    Matrix3::new(
        (88.0 - 7.0 * SQ6) / 360.0,
        (296.0 - 169.0 * SQ6) / 1800.0,
        (-2.0 + 3.0 * SQ6) / 225.0,
        (296.0 + 169.0 * SQ6) / 1800.0,
        (88.0 + 7.0 * SQ6) / 360.0,
        (-2.0 - 3.0 * SQ6) / 225.0,
        (16.0 - SQ6) / 36.0,
        (16.0 + SQ6) / 36.0,
        1.0 / 9.0,
    )
}

/// The constants of the error estimate: `γ₀` and the weights `e` with
/// `ŷ₁ − y₁ = hγ₀ f(t₀, y₀) + Σ eⱼ zⱼ` (`zⱼ = Yⱼ − y₀`).
fn estimate_constants(a: &Matrix3<f64>) -> (f64, Vector3<f64>) {
    let a_inv = a.try_inverse().expect("Radau IIA's matrix is invertible");
    // the real eigenvalue of A⁻¹ (the other two are complex)
    let real = a_inv
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im.abs() < 1e-9)
        .map(|z| z.re)
        .next()
        .expect("A⁻¹ has one real eigenvalue");
    let g0 = 1.0 / real;
    // b̂₁c₁^{k−1} + b̂₂c₂^{k−1} + b̂₃ = 1/k − [k = 1]·γ₀, k = 1, 2, 3
    let [c1, c2, _] = NODES;
    let v = Matrix3::new(1.0, 1.0, 1.0, c1, c2, 1.0, c1 * c1, c2 * c2, 1.0);
    let bhat = v.try_inverse().expect("distinct nodes") * Vector3::new(1.0 - g0, 0.5, 1.0 / 3.0);
    let b = Vector3::new(a[(2, 0)], a[(2, 1)], a[(2, 2)]);
    // h·Σ(b̂ᵢ − bᵢ)Fᵢ = Σⱼ [(b̂ − b)ᵀA⁻¹]ⱼ zⱼ
    let e = a_inv.transpose() * (bhat - b);
    (g0, e)
}

/// Tolerances and limits of [`integrate`].
#[derive(Debug, Clone)]
pub struct Tolerances {
    /// Relative tolerance.
    pub relative: f64,
    /// Absolute tolerance per component.
    pub absolute: Vec<f64>,
    /// Steps below this length count as a failure.
    pub min_step: f64,
    /// The first step tried.
    pub first_step: f64,
    /// `Some(k)`: `k` equal steps per period, no error control (a step whose
    /// Newton iteration fails is halved until it converges; corrections that
    /// stall below 1e-9 of the state's scale, the right-hand side's rounding,
    /// count as converged, so that the steps do not depend on it). For stiff systems
    /// whose fast oscillations are to be damped, not followed: an L-stable step
    /// much longer than their periods removes them (`|R(iωh)| → 0`).
    pub fixed_steps: Option<usize>,
}

/// One accepted step: the collocation polynomial through `(t, y₀)` and the three
/// stages.
#[derive(Debug, Clone)]
pub struct Step {
    /// Start.
    pub t: f64,
    /// Length.
    pub h: f64,
    /// The state at the start and at the nodes `c₁ h`, `c₂ h`, `h`.
    pub y: [DVector<f64>; 4],
}

impl Step {
    /// The collocation polynomial (cubic) at `t` in `[self.t, self.t + self.h]`
    /// (and beyond, extrapolated).
    pub fn at(&self, t: f64) -> DVector<f64> {
        let th = (t - self.t) / self.h;
        let x = [0.0, NODES[0], NODES[1], 1.0];
        let mut out = DVector::zeros(self.y[0].len());
        for i in 0..4 {
            let mut l = 1.0;
            for j in 0..4 {
                if j != i {
                    l *= (th - x[j]) / (x[i] - x[j]);
                }
            }
            out.axpy(l, &self.y[i], 1.0);
        }
        out
    }
}

/// Counts of an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error too large, or Newton did not converge).
    pub rejected: u64,
    /// Evaluations of the right-hand side (the Jacobian's included).
    pub evaluations: u64,
    /// Jacobians taken.
    pub jacobians: u64,
}

/// Why an integration stopped early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// The state or the right-hand side became non-finite, or the step fell below
    /// the minimum, at this time.
    Failed(f64),
}

/// Integrate `y′ = f(t, y)` from `y0` at `t = 0` to `t_end`, landing on every
/// multiple of `period`; `step` sees every accepted step, `boundary` the index and
/// state of every period boundary reached. `f` returns `None` where the
/// right-hand side does not exist (the step is then rejected and shortened).
pub fn integrate(
    mut f: impl FnMut(f64, &DVector<f64>) -> Option<DVector<f64>>,
    y0: DVector<f64>,
    t_end: f64,
    period: f64,
    tol: &Tolerances,
    mut step: impl FnMut(&Step),
    mut boundary: impl FnMut(usize, f64, &DVector<f64>),
) -> (Counts, Option<Stop>) {
    let n = y0.len();
    let a = butcher();
    let (g0, e) = estimate_constants(&a);
    let mut counts = Counts::default();
    let mut t = 0.0;
    let mut y = y0;
    let scale = |y0: &DVector<f64>, y1: &DVector<f64>| -> DVector<f64> {
        DVector::from_fn(n, |i, _| tol.absolute[i] + tol.relative * y0[i].abs().max(y1[i].abs()))
    };
    let norm = |v: &DVector<f64>, sc: &DVector<f64>| -> f64 {
        (v.iter().zip(sc.iter()).map(|(x, s)| (x / s) * (x / s)).sum::<f64>() / n as f64).sqrt()
    };
    // Newton's stopping test in units of the tolerance: RADAU5's, but never below
    // 1e-12 of the state's scale (the right-hand side is not more accurate)
    let fnewt = (10.0 * f64::EPSILON / tol.relative).max(0.03f64.min(tol.relative.sqrt())).max(1e-12 / tol.relative);
    // the right-hand side's rounding, in the same units: its accelerations are
    // solved from cancelling terms (measured for the free fin at 50° deflections:
    // stalled corrections of 1e-11 to 1.5e-10 of the state's scale)
    let floor = 1e-9 / tol.relative;
    let Some(mut f0) = f(t, &y) else { return (counts, Some(Stop::Failed(0.0))) };
    counts.evaluations += 1;
    let mut jac: Option<DMatrix<f64>> = None;
    let fixed = tol.fixed_steps.map(|k| period / k.max(1) as f64);
    let mut h = fixed.unwrap_or(tol.first_step).min(period);
    let mut beat_index = 1usize;
    let mut last: Option<Step> = None;
    let mut fresh_jacobian;
    let mut newton: Option<(f64, nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>)> = None;
    let mut rejected_last = false;
    while t < t_end {
        if h.is_nan() || h < tol.min_step || !y.iter().all(|x| x.is_finite()) {
            return (counts, Some(Stop::Failed(t)));
        }
        // the Jacobian by forward differences, when there is none
        fresh_jacobian = false;
        if jac.is_none() {
            let mut j = DMatrix::zeros(n, n);
            let mut yp = y.clone();
            for c in 0..n {
                let keep = yp[c];
                let d = (f64::EPSILON.sqrt() * keep.abs().max(tol.absolute[c] / tol.relative)).max(1e-300);
                yp[c] = keep + d;
                let d = yp[c] - keep;
                let Some(fp) = f(t, &yp) else { return (counts, Some(Stop::Failed(t))) };
                counts.evaluations += 1;
                yp[c] = keep;
                j.set_column(c, &((fp - &f0) / d));
            }
            counts.jacobians += 1;
            jac = Some(j);
            fresh_jacobian = true;
        }
        let j = jac.as_ref().expect("a Jacobian");
        let next_boundary = (beat_index as f64 * period).min(t_end);
        let lands = t + h >= next_boundary - 1e-12 * period;
        let hh = if lands { next_boundary - t } else { h };
        let t1 = if lands { next_boundary } else { t + hh };
        // Newton matrix I − h(A ⊗ J), factored again only for a new J or h
        if fresh_jacobian || newton.as_ref().is_none_or(|(h0, _)| *h0 != hh) {
            let mut big = DMatrix::<f64>::identity(3 * n, 3 * n);
            for r in 0..3 {
                for c in 0..3 {
                    let k = hh * a[(r, c)];
                    let mut block = big.view_mut((r * n, c * n), (n, n));
                    block -= j * k;
                }
            }
            newton = Some((hh, big.lu()));
        }
        let lu = &newton.as_ref().expect("a Newton matrix").1;
        // starting values: the last step's collocation polynomial, extrapolated
        let mut z: Vec<DVector<f64>> = match &last {
            Some(s) => NODES.iter().map(|c| s.at(t + c * hh) - &y).collect(),
            None => vec![DVector::zeros(n); 3],
        };
        let sc = scale(&y, &y);
        let mut converged = false;
        let mut previous_norm = f64::INFINITY;
        let mut rate: f64 = 1.0;
        let mut slow = false;
        let mut last_correction = f64::INFINITY;
        for iteration in 0..8 {
            let mut fz = Vec::with_capacity(3);
            for (i, c) in NODES.iter().enumerate() {
                match f(t + c * hh, &(&y + &z[i])) {
                    Some(v) if v.iter().all(|x| x.is_finite()) => fz.push(v),
                    _ => break,
                }
            }
            counts.evaluations += fz.len() as u64;
            if fz.len() < 3 {
                last_correction = f64::INFINITY;
                break;
            }
            // residual −Z + h(A ⊗ I)F
            let mut rhs = DVector::zeros(3 * n);
            for r in 0..3 {
                let mut block = -&z[r];
                for c in 0..3 {
                    block.axpy(hh * a[(r, c)], &fz[c], 1.0);
                }
                rhs.rows_mut(r * n, n).copy_from(&block);
            }
            let Some(dz) = lu.solve(&rhs) else { break };
            let mut dn = 0.0f64;
            for (r, zr) in z.iter_mut().enumerate() {
                let d = dz.rows(r * n, n).into_owned();
                dn = dn.max(norm(&d, &sc));
                *zr += d;
            }
            last_correction = dn;
            if iteration > 0 {
                rate = dn / previous_norm;
                if rate >= 0.99 {
                    break;
                }
                if rate > 0.5 {
                    slow = true;
                }
            }
            previous_norm = dn;
            let eta = if iteration == 0 { 1.0 } else { rate / (1.0 - rate) };
            if eta * dn <= fnewt || dn == 0.0 {
                converged = true;
                break;
            }
        }
        // with fixed steps, corrections that stop contracting (or contract
        // slowly) within the right-hand side's rounding are converged as far as
        // it lets them be: halving the step would not help, its rounding being
        // the same, and would make the step sequence, and so the map over a
        // period, depend on rounding
        if !converged && fixed.is_some() && last_correction <= floor {
            converged = true;
        }
        if !converged {
            counts.rejected += 1;
            rejected_last = true;
            // a Newton failure with an old Jacobian: a fresh one first
            if !fresh_jacobian {
                jac = None;
            } else {
                h = hh * 0.5;
            }
            last = None;
            continue;
        }
        let y1 = &y + &z[2];
        // the next step's length: back towards the fixed step after a halving,
        // or as the embedded error estimate proposes
        let next_h = match fixed {
            Some(hf) => (2.0 * hh).min(hf),
            None => {
                // the embedded estimate, filtered by (I − hγ₀J)⁻¹
                let mut diff = &f0 * (hh * g0);
                for (jz, zj) in z.iter().enumerate() {
                    diff.axpy(e[jz], zj, 1.0);
                }
                let filter = (DMatrix::<f64>::identity(n, n) - j * (hh * g0)).lu();
                let est = filter.solve(&diff).unwrap_or_else(|| diff.clone());
                let mut err = norm(&est, &scale(&y, &y1));
                // after a rejection (and at the first step) RADAU5's second
                // estimate, with f at y₀ + est: a stiff component's transient,
                // which the L-stable step damps, no longer counts as error
                if err >= 1.0 && (rejected_last || counts.steps == 0) {
                    if let Some(fe) = f(t, &(&y + &est)) {
                        counts.evaluations += 1;
                        let mut diff2 = fe * (hh * g0);
                        for (jz, zj) in z.iter().enumerate() {
                            diff2.axpy(e[jz], zj, 1.0);
                        }
                        if let Some(est2) = filter.solve(&diff2) {
                            err = norm(&est2, &scale(&y, &y1));
                        }
                    }
                }
                let fac = (0.9 * err.max(1e-10).powf(-0.25)).clamp(0.2, 5.0);
                if !(err <= 1.0 && y1.iter().all(|x| x.is_finite())) {
                    counts.rejected += 1;
                    rejected_last = true;
                    h = hh * fac.min(0.5);
                    continue;
                }
                let proposal = hh * fac;
                if lands {
                    h.min(proposal.max(hh))
                } else {
                    proposal
                }
            }
        };
        // accept the step
        let Some(f1) = f(t1, &y1).filter(|_| y1.iter().all(|x| x.is_finite())) else {
            if fixed.is_some() {
                return (counts, Some(Stop::Failed(t)));
            }
            counts.rejected += 1;
            h = hh * 0.5;
            continue;
        };
        counts.evaluations += 1;
        let st = Step { t, h: t1 - t, y: [y.clone(), &y + &z[0], &y + &z[1], y1.clone()] };
        step(&st);
        counts.steps += 1;
        t = t1;
        y = y1;
        f0 = f1;
        if lands && next_boundary == beat_index as f64 * period {
            boundary(beat_index, t, &y);
            beat_index += 1;
        }
        h = next_h;
        last = Some(st);
        rejected_last = false;
        // a Jacobian that made Newton slow is renewed
        if slow {
            jac = None;
        }
    }
    (counts, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tol(n: usize, rel: f64) -> Tolerances {
        Tolerances { relative: rel, absolute: vec![rel; n], min_step: 1e-12, first_step: 1e-3, fixed_steps: None }
    }

    #[test]
    fn the_error_estimate_is_of_order_three() {
        // ŷ₁ is exact for cubics' derivatives of degree ≤ 2: y′ = 3t² from y = 0
        let a = butcher();
        let (g0, e) = estimate_constants(&a);
        assert!((g0 * 3.637_834_252_744_496 - 1.0).abs() < 1e-12, "γ₀ = {g0}");
        // with exact stages of y = t^k the estimate vanishes for k ≤ 3 (h = 1)
        for k in 1..=3 {
            let z: Vec<f64> = NODES.iter().map(|c| c.powi(k)).collect();
            let f0 = if k == 1 { 1.0 } else { 0.0 };
            let d = g0 * f0 + e[0] * z[0] + e[1] * z[1] + e[2] * z[2];
            assert!(d.abs() < 1e-12, "t^{k}: {d}");
        }
        let z: Vec<f64> = NODES.iter().map(|c| c.powi(4)).collect();
        assert!((e[0] * z[0] + e[1] * z[1] + e[2] * z[2]).abs() > 1e-3, "order 3, not 4");
    }

    #[test]
    fn fixed_steps_are_not_halved_for_a_right_hand_side_s_rounding() {
        // y′ = −y with a deterministic noise of 1.5e-8 relative on f (a hash of
        // y's bits; the free fin's accelerations carry about 1e-10 of their
        // scale at large deflections): the corrections stall within it, which is
        // converged, not a failure
        let noisy = |_: f64, y: &DVector<f64>| {
            let bits = y[0].to_bits().wrapping_mul(0x9e37_79b9_7f4a_7c15);
            let noise = ((bits >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 3e-8;
            Some(DVector::from_element(1, -y[0] * (1.0 + noise)))
        };
        let mut t = tol(1, 1e-10);
        t.fixed_steps = Some(64);
        let mut end = 0.0;
        let (counts, stop) =
            integrate(noisy, DVector::from_element(1, 1.0), 1.0, 1.0, &t, |_| {}, |_, _, y| end = y[0]);
        assert_eq!(stop, None);
        assert_eq!((counts.steps, counts.rejected), (64, 0), "{counts:?}");
        assert!((end - (-1f64).exp()).abs() < 1e-9, "{end}");
    }

    #[test]
    fn a_stiff_linear_system_is_integrated_to_its_tolerance() {
        // y₁′ = −1000(y₁ − cos t) − sin t (solution cos t), y₂′ = −y₂ + y₁
        let f = |t: f64, y: &DVector<f64>| {
            Some(DVector::from_vec(vec![-1000.0 * (y[0] - t.cos()) - t.sin(), -y[1] + y[0]]))
        };
        let exact2 = |t: f64| 0.5 * (t.cos() + t.sin()) + 0.5 * (-t).exp();
        for rel in [1e-6, 1e-10] {
            let mut last = (0.0, DVector::zeros(2));
            let (counts, stop) = integrate(
                f,
                DVector::from_vec(vec![1.0, 1.0]),
                5.0,
                1.0,
                &tol(2, rel),
                |_| {},
                |_, t, y| last = (t, y.clone()),
            );
            assert_eq!(stop, None);
            assert_eq!(last.0, 5.0);
            let err = (last.1[0] - 5f64.cos()).abs().max((last.1[1] - exact2(5.0)).abs());
            assert!(err < 200.0 * rel, "rel {rel}: error {err:e} after {counts:?}");
            // stiff: far fewer steps than an explicit method's 1000·5/3.3
            assert!(counts.steps < 1000, "{counts:?}");
        }
    }

    #[test]
    fn dense_output_interpolates_within_a_step() {
        let f = |_: f64, y: &DVector<f64>| Some(DVector::from_vec(vec![y[1], -y[0]]));
        let mut worst = 0.0f64;
        integrate(
            f,
            DVector::from_vec(vec![0.0, 1.0]),
            3.0,
            1.0,
            &tol(2, 1e-10),
            |s| {
                let tm = s.t + 0.37 * s.h;
                worst = worst.max((s.at(tm)[0] - tm.sin()).abs());
            },
            |_, _, _| {},
        );
        assert!(worst < 1e-8, "{worst:e}");
    }
}
