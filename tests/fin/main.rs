//! The passive flexible fin (`fishturn::fin`, docs/fin.md) against what is known
//! of it by other means: the clamped–free Euler–Bernoulli beam's natural
//! frequencies, the linear beam's forced response in closed form (a continuous
//! solution, not the Galerkin one), the rigid strip's torque in closed form, the
//! energy balance over a beat, and the discretisation's convergence.

// the command line's `fishturn fin` and the gait `fin`, in this binary (one link
// instead of three in the quick tier)
mod cli;
mod design;
mod follow;
mod gait;
mod swim;

use fishturn::fin::{
    natural_frequencies, periodic_response, periodic_response_from, FinAccuracy, FinError, FinParams, Tolerance,
};
use nalgebra::{Complex, DMatrix, DVector};

/// The largest difference of two runs' states `[x, z, heading, v, omega1, u]`,
/// in units of the fin's offset `c` and the frequency `f` (`tests/fin/follow.rs`,
/// `tests/fin/swim.rs`).
fn worst_gap(a: &[[f64; 6]], b: &[[f64; 6]], c: f64, f: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = [c, c, 1.0, c * f, f, c * f];
    a.iter().zip(b).flat_map(|(a, b)| (0..6).map(move |i| (a[i] - b[i]).abs() / scale[i])).fold(0.0, f64::max)
}

const FINE: FinAccuracy = FinAccuracy { modes: 16, arc_nodes: 40, time_nodes: 16 };

fn film() -> FinParams {
    FinParams::preset("film").unwrap()
}

fn with(settings: &[&str]) -> FinParams {
    let mut p = film();
    for s in settings {
        p.set(s).unwrap();
    }
    p
}

/// βL of a natural frequency: ω² (μ + m) = EI β⁴, m = C_A·πρb²/4 and μ = ρ_fin·b·h
/// from their definitions.
fn beta_l(p: &FinParams, hz: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * hz;
    let m = p.added_mass_coefficient * std::f64::consts::PI * p.rho * p.b * p.b / 4.0;
    let (mu, ei) = (p.rho_fin * p.b * p.thickness, p.young * p.b * p.thickness.powi(3) / 12.0);
    (w * w * (mu + m) / ei).powf(0.25) * p.length
}

#[test]
fn the_first_two_natural_frequencies_are_the_clamped_free_beams() {
    for p in
        [film(), FinParams::preset("carbon").unwrap(), with(&["shaft=0.02", "L=0.08", "b=0.03"]), with(&["C_A=0.6"])]
    {
        let f = natural_frequencies(&p, &FINE, 2).unwrap();
        // the roots of 1 + cos βL cosh βL = 0
        for (got, want) in
            [beta_l(&p, f[0]), beta_l(&p, f[1])].iter().zip([1.875_104_068_711_961, 4.694_091_132_974_175])
        {
            assert!((got - want).abs() < 1e-6 * want, "βL {got} against {want}");
        }
    }
}

/// The complex amplitude of `κ̄ = α(L)/L` for `θ = θb + θ0 sin ωt` of the linear
/// Euler–Bernoulli beam with Kelvin–Voigt damping and the added mass, no drag:
/// `(μ + m)(w_tt + (ℓs + s)θ_tt) + EI(1 + η∂t) w'''' = 0`, clamped at the root,
/// free at the tip, solved exactly in `cos, sin, cosh, sinh βs`.
fn linear_beam(p: &FinParams) -> Complex<f64> {
    let w = p.omega();
    let theta = Complex::new(p.theta_0, 0.0);
    let beta4 = Complex::new((p.mu() + p.added_mass()) * w * w, 0.0) / (Complex::new(1.0, w * p.eta) * p.ei());
    let beta = beta4.powf(0.25);
    let bl = beta * p.length;
    let (c, s, ch, sh) = (bl.cos(), bl.sin(), bl.cosh(), bl.sinh());
    let one = Complex::new(1.0, 0.0);
    let zero = Complex::new(0.0, 0.0);
    // W = −(ℓs + s)Θ + A cos βs + B sin βs + C cosh βs + D sinh βs
    let m =
        DMatrix::from_row_slice(4, 4, &[one, zero, one, zero, zero, beta, zero, beta, -c, -s, ch, sh, s, -c, sh, ch]);
    let rhs = DVector::from_row_slice(&[theta * p.shaft, theta, zero, zero]);
    let x = m.lu().solve(&rhs).unwrap();
    let slope = -theta + beta * (-x[0] * s + x[1] * c + x[2] * sh + x[3] * ch);
    slope / p.length
}

#[test]
fn a_small_motion_is_the_linear_beams_forced_response() {
    for settings in [
        &["theta_0=1e-5", "C_D=0", "eta=2e-3"][..],
        &["theta_0=1e-5", "C_D=0", "eta=5e-3", "shaft=0.015", "f=0.7"],
        &["theta_0=1e-5", "C_D=0", "eta=1e-3", "f=3", "thickness=0.2e-3"],
    ] {
        let p = with(settings);
        let r = periodic_response_from(
            &p,
            &FinAccuracy { modes: 14, arc_nodes: 32, time_nodes: 16 },
            None,
            Tolerance::default(),
        )
        .unwrap();
        let want = linear_beam(&p);
        let got = r.curvature();
        // relative to θ0/L: the nonlinear terms are of relative size θ0² = 1e-10
        assert!(
            (got.amplitude - want.norm()).abs() < 1e-6 * want.norm(),
            "{settings:?}: amplitude {} against {}",
            got.amplitude,
            want.norm()
        );
        let dphase = (got.phase - want.arg() + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!(dphase.abs() < 1e-6, "{settings:?}: phase {} against {}", got.phase, want.arg());
    }
}

#[test]
fn a_rigid_strip_takes_the_torque_of_its_closed_form() {
    // E = 1e20: the deflection falls as 1/E; the torque about the joint of a
    // rigid strip of length ℓs + L from the joint... of the fin's part [ℓs, ℓs + L]:
    // T = θ''·(μ + m)·∫(ℓs + s)² ds + ½ρC_D b·θ'|θ'|·∫(ℓs + s)³ ds
    for settings in [&["E=1e20"][..], &["E=1e20", "shaft=0.02", "theta_0=40deg", "f=1.3"]] {
        let p = with(settings);
        let r = periodic_response(&p).unwrap();
        let (a, b) = (p.shaft, p.shaft + p.length);
        let i2 = (b.powi(3) - a.powi(3)) / 3.0;
        let i3 = (b.powi(4) - a.powi(4)) / 4.0;
        let w = p.omega();
        let drag = 0.5 * p.rho * p.drag * p.b;
        let scale = r.torque.iter().fold(0.0f64, |m, t| m.max(t.abs()));
        for (t, torque) in r.time.iter().zip(&r.torque) {
            let thd = p.theta_0 * w * (w * t).cos();
            let thdd = -p.theta_0 * w * w * (w * t).sin();
            let want = thdd * (p.mu() + p.added_mass()) * i2 + drag * thd * thd.abs() * i3;
            assert!((torque - want).abs() < 1e-9 * scale, "{settings:?} t = {t}: torque {torque} against {want}");
        }
        let tip = r.mean_curvature().iter().fold(0.0f64, |m, k| m.max(k.abs())) * p.length;
        assert!(tip < 1e-9, "{settings:?}: the rigid strip bends {tip} rad");
    }
}

#[test]
fn over_a_beat_the_shaft_puts_in_what_drag_and_damping_take_out() {
    for settings in [
        &[][..],
        &["eta=3e-3"],
        &["shaft=0.02", "C_D=1.2"],
        &["theta_0=45deg", "f=1", "thickness=0.15e-3"],
        &["f=0.6", "eta=1e-3", "theta_b=0deg"],
    ] {
        let p = with(settings);
        let r = periodic_response(&p).unwrap();
        assert!(r.power > 0.0);
        assert!(
            (r.power - r.dissipation).abs() < 1e-8 * r.power,
            "{settings:?}: power in {} against dissipated {}",
            r.power,
            r.dissipation
        );
    }
}

#[test]
fn the_bias_only_turns_the_fin() {
    // still water and no body: rotating the whole picture changes nothing but the angle
    let a = periodic_response(&with(&["theta_b=0deg"])).unwrap();
    let b = periodic_response(&with(&["theta_b=35deg"])).unwrap();
    for (x, y) in a.modes.iter().zip(&b.modes) {
        assert!((x - y).abs() < 1e-9 * 20.0, "{x} against {y}");
    }
    assert!(b.curvature().bias.abs() < 1e-9);
}

fn within_1e_5_of_a_finer_discretisation(settings: &[&str], finer: FinAccuracy) {
    let p = with(settings);
    let coarse = periodic_response(&p).unwrap();
    let fine = periodic_response_from(&p, &finer, None, Tolerance::default()).unwrap();
    let figures = |r: &fishturn::fin::FinResponse| {
        let c = r.curvature();
        let tip = r.tip_lateral();
        [c.amplitude, c.phase, r.max_curvature(), r.shaft_torque().amplitude, r.power, tip.max - tip.min]
    };
    for (k, (x, y)) in figures(&coarse).iter().zip(figures(&fine)).enumerate() {
        assert!((x - y).abs() <= 1e-5 * y.abs(), "{settings:?}: figure {k}: {x} at the default, {y} at {finer:?}");
    }
}

#[test]
fn the_default_discretisation_is_within_1e_5_of_a_finer_one() {
    within_1e_5_of_a_finer_discretisation(&[], FinAccuracy { modes: 10, arc_nodes: 40, time_nodes: 144 });
}

#[test]
#[ignore = "exhaustive tier: three fins against a discretisation twice as fine in time (about a minute)"]
fn the_default_discretisation_is_within_1e_5_of_the_limit() {
    for settings in [
        &[][..],
        &["f=1", "theta_0=40deg"],
        &["shaft=0.01", "eta=2e-3", "f=3"],
        &["C_D=1.2", "f=0.5"],
        // folded to 2.5 rad: the default adapts to more modes
        &["f=2", "theta_0=50deg", "thickness=0.05e-3", "C_D=1.2", "eta=2e-3", "shaft=0.01"],
    ] {
        within_1e_5_of_a_finer_discretisation(settings, FinAccuracy { modes: 12, arc_nodes: 48, time_nodes: 192 });
    }
}

#[test]
fn bad_fins_are_refused_by_name() {
    let mut p = film();
    for (setting, name) in [
        ("E=0", "E"),
        ("thickness=-1e-4", "thickness"),
        ("L=0", "L"),
        ("b=-0.01", "b"),
        ("C_D=-1", "C_D"),
        ("eta=-1e-3", "eta"),
        ("shaft=-0.01", "shaft"),
        ("E=inf", "E"),
        ("f=nan", "f"),
    ] {
        let e = p.set(setting).unwrap_err();
        assert!(e.to_string().contains(&format!("`{name}`")), "{setting}: {e}");
    }
    assert!(matches!(p.set("stiffness=3"), Err(FinError::UnknownParameter { .. })));
    assert!(matches!(FinParams::preset("paper"), Err(FinError::UnknownPreset { .. })));
}

#[test]
fn an_undamped_fin_at_resonance_is_not_reported() {
    let p = film();
    let f0 = natural_frequencies(&p, &FinAccuracy::default(), 1).unwrap()[0];
    let q = with(&["C_D=0", "eta=0", &format!("f={f0}")]);
    let e = periodic_response(&q).unwrap_err();
    assert!(matches!(e, FinError::NotConverged(_)), "{e}");
    assert!(e.to_string().contains("damping"), "{e}");
}

#[test]
fn a_large_deflection_is_the_state_continued_from_rest() {
    // θ0 = 50° on a 0.05 mm film: the tip turns about 1.8 rad from the shaft; the
    // state reported is the one continued in θ0 from rest, balanced in energy
    let p = with(&["theta_0=50deg", "thickness=0.05e-3", "C_D=1.2", "f=2"]);
    let r = periodic_response(&p).unwrap();
    let tip = r.mean_curvature().iter().fold(0.0f64, |m, k| m.max(k.abs())) * p.length;
    assert!(tip > fishturn::fin::MAX_TIP_ANGLE, "tip {tip}");
    assert!((r.power - r.dissipation).abs() < 1e-8 * r.power);
    let index = FinParams::index("theta_0").unwrap();
    let steps: Vec<f64> = (1..=10).map(|k| (5.0 * k as f64).to_radians()).collect();
    let curve = fishturn::fin::response_curve(&p, &FinAccuracy::default(), index, &steps).unwrap();
    let last = curve.last().unwrap();
    let scale = r.modes.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (a, b) in r.modes.iter().zip(&last.modes) {
        assert!((a - b).abs() < 1e-8 * scale, "{a} against {b}");
    }
}

#[test]
fn a_strip_folded_far_gets_more_modes() {
    // the last of eight modes is 0.065 of the largest: four more at a time until it is
    // below fin::MODE_TAIL of it; the film's default keeps its eight
    let p = with(&["f=2", "theta_0=50deg", "thickness=0.05e-3", "C_D=1.2", "eta=2e-3", "shaft=0.01"]);
    let r = periodic_response(&p).unwrap();
    let n = r.n_modes();
    assert!(n > FinAccuracy::default().modes, "{n} modes");
    assert!(r.accuracy.arc_nodes >= 4 * n);
    let size = |k: usize| r.modes.iter().skip(k).step_by(n).fold(0.0f64, |m, x| m.max(x.abs()));
    let largest = (0..n).map(size).fold(0.0, f64::max);
    assert!(size(n - 1) <= fishturn::fin::MODE_TAIL * largest);
    assert!((r.power - r.dissipation).abs() < 1e-8 * r.power);
    assert_eq!(periodic_response(&film()).unwrap().n_modes(), FinAccuracy::default().modes);
}
