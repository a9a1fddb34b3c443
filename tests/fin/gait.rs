//! The gait `fin`: the generated tabulated-angle functions against the generated
//! closed paths of other gaits (a rigid fin is the rigid tail; a uniform curvature
//! fed through the table is `composite`), and the gait through the commands.

use fishturn::coefficients::coefficients;
use fishturn::fin_gait::{tabulate, SPEC};
use fishturn::gait;
use fishturn::quadrature::periodic;

fn fin_point(preset: &str, settings: &[&str]) -> Vec<f64> {
    let g = &*SPEC;
    let mut v = g.preset(preset).unwrap();
    for s in settings {
        g.set(&mut v, s).unwrap();
    }
    v
}

/// The relative distance of two coefficient vectors (to the larger's scale).
fn distance(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().chain(b).fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

#[test]
fn a_fin_as_stiff_as_1e20_pa_is_the_rigid_tail() {
    let rigid = gait::find("rigid").unwrap();
    // (with an added-mass coefficient the tail's virtual mass is C_A·πρb²/4: the rigid
    // tail of span b·√C_A)
    for (preset, settings) in [
        ("tan2010-exp", &["E=1e20"][..]),
        ("tan2010-sim", &["E=1e20", "theta_b=35deg", "theta_0=15deg", "f=1.5"]),
        ("tan2010-exp", &["E=1e20", "C_A=0.49"]),
    ] {
        let v = fin_point(preset, settings);
        let mut r = rigid.preset(preset).unwrap();
        for name in ["b", "c", "Cd", "rho", "S", "gamma", "f", "L", "theta_b", "theta_0"] {
            r[rigid.index(name).unwrap()] = v[SPEC.index(name).unwrap()];
        }
        r[rigid.index("b").unwrap()] *= v[SPEC.index("C_A").unwrap()].sqrt();
        let (cf, cr) = ((SPEC.coefficients)(&v), coefficients(rigid, &r));
        // (the gait's normalisation divides by m/2 of its own b: C_A times the rigid tail's)
        let ca = v[SPEC.index("C_A").unwrap()];
        let (cf, cr): (Vec<f64>, Vec<f64>) = (cf.to_vec(), cr.a.iter().chain(&cr.big_a).map(|c| c * ca).collect());
        assert!(distance(&cf, &cr) < 1e-9, "{preset} {settings:?}: {cf:?} against {cr:?}");
        let planar_r: Vec<f64> = (rigid.planar)(&r).iter().map(|c| c * ca).collect();
        let planar = distance(&(SPEC.planar)(&v), &planar_r);
        assert!(planar < 1e-9, "{preset}: planar averages {planar:e} apart");
        // the planar body's steady turns: its own terms and the tail's in one normalisation
        let body = fishturn::body::preset("tan2010-exp").unwrap().body;
        let planar_f = fishturn::planar::gait_turns(&SPEC, &v, &body).unwrap().roots;
        let planar_r = fishturn::planar::gait_turns(rigid, &r, &body).unwrap().roots;
        assert_eq!(planar_f.len(), planar_r.len(), "{preset} {settings:?}: planar roots");
        for (a, b) in planar_f.iter().zip(&planar_r) {
            assert!((a.omega1 - b.omega1).abs() < 1e-8 * b.omega1.abs().max(1e-3), "planar {a:?} against {b:?}");
            assert!((a.v - b.v).abs() < 1e-8 * b.v.abs().max(1e-3), "planar {a:?} against {b:?}");
        }
        let roots_f = fishturn::turns::gait_turns(&SPEC, &v).unwrap().roots;
        let roots_r = fishturn::turns::gait_turns(rigid, &r).unwrap().roots;
        assert_eq!(roots_f.len(), roots_r.len());
        for (a, b) in roots_f.iter().zip(&roots_r) {
            assert!((a.omega1 - b.omega1).abs() < 1e-9 * b.omega1.abs().max(1e-3), "{a:?} against {b:?}");
            assert!((a.v - b.v).abs() < 1e-9 * b.v.abs().max(1e-3), "{a:?} against {b:?}");
        }
    }
}

#[test]
fn a_uniform_curvature_through_the_table_is_composite() {
    // the run-time path (a table of φ = θ(s) + κ(s)·a at the rule's nodes, the
    // generated tabulated functions) against composite's generated closed path
    let composite = gait::find("composite").unwrap();
    for (preset, settings) in [
        ("tan2010-exp", &[][..]),
        ("tan2010-sim", &["kappa_b=3", "kappa_0=-8", "psi=40deg", "theta_b=10deg"]),
        ("tan2010-exp", &["kappa_b=-5", "kappa_0=25", "psi=-120deg", "theta_0=40deg"]),
    ] {
        let mut x = composite.preset(preset).unwrap();
        for s in settings {
            composite.set(&mut x, s).unwrap();
        }
        let p = |name: &str| x[composite.index(name).unwrap()];
        let (tb, t0, kb, k0, psi) = (p("theta_b"), p("theta_0"), p("kappa_b"), p("kappa_0"), p("psi"));
        let time = periodic(96);
        let table = tabulate(
            &time.as_rule(),
            0.0,
            p("L"),
            32,
            |s| [tb + t0 * s.sin(), t0 * s.cos(), -t0 * s.sin()],
            |_, a, _, s| [(kb + k0 * (s + psi).sin()) * a, k0 * (s + psi).cos() * a, -k0 * (s + psi).sin() * a],
        );
        let mut tab = [0.0; fishturn::generated::fin::NPARAMS];
        for (k, spec) in fishturn::generated::fin::PARAMETERS.iter().enumerate() {
            tab[k] = p(spec.name);
        }
        let got = fishturn::generated::fin::coefficients_with(&tab, &time.as_rule(), &table.tail());
        let want = coefficients(composite, &x);
        let want: Vec<f64> = want.a.iter().chain(&want.big_a).copied().collect();
        assert!(distance(&got, &want) < 1e-10, "{preset} {settings:?}: {got:?} against {want:?}");
        let got = fishturn::generated::fin::planar_with(&tab, &time.as_rule(), &table.tail());
        let want = (composite.planar)(&x);
        assert!(distance(&got, &want) < 1e-10, "{preset} {settings:?}: planar");
        // the instantaneous forces at a phase, added mass included
        for s in [0.3, 2.0, 4.5] {
            let one = fishturn::quadrature::OwnedPeriodicRule {
                phase: vec![s],
                sin: vec![s.sin()],
                cos: vec![s.cos()],
                weight: vec![1.0],
            };
            let table = tabulate(
                &one.as_rule(),
                0.0,
                p("L"),
                32,
                |s| [tb + t0 * s.sin(), t0 * s.cos(), -t0 * s.sin()],
                |_, a, _, s| [(kb + k0 * (s + psi).sin()) * a, k0 * (s + psi).cos() * a, -k0 * (s + psi).sin() * a],
            );
            let got = fishturn::generated::fin::instantaneous_with(&tab, &one.as_rule(), &table.tail());
            let want = (composite.instantaneous_with)(&x, &one.as_rule(), &composite.tail_rule(&x).as_rule());
            assert!(distance(&got, &want) < 1e-10, "{preset} {settings:?} s = {s}: instantaneous");
        }
    }
}

#[test]
fn a_shaft_is_the_first_part_of_the_tail() {
    // a rigid fin on a shaft of length ℓs is a rigid tail of length ℓs + L
    let rigid = gait::find("rigid").unwrap();
    let v = fin_point("tan2010-exp", &["E=1e20", "shaft=0.02", "L=0.04"]);
    let mut r = rigid.preset("tan2010-exp").unwrap();
    for name in ["b", "c", "Cd", "rho", "S", "gamma", "f", "theta_b", "theta_0"] {
        r[rigid.index(name).unwrap()] = v[SPEC.index(name).unwrap()];
    }
    r[rigid.index("L").unwrap()] = 0.06;
    let cr = coefficients(rigid, &r);
    let cr: Vec<f64> = cr.a.iter().chain(&cr.big_a).copied().collect();
    let cf = (SPEC.coefficients)(&v);
    assert!(distance(&cf, &cr) < 1e-9, "{cf:?} against {cr:?}");
}

#[test]
fn the_fin_gait_runs_through_the_commands() {
    use assert_cmd::Command;
    let run = |args: &[&str]| {
        let out = Command::cargo_bin("fishturn").unwrap().args(args).output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).to_string(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let (code, json, err) = run(&["roots", "--gait", "fin", "--preset", "tan2010-exp", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let roots = v["roots"].as_array().unwrap();
    assert!(!roots.is_empty());
    let report = fishturn::turns::gait_turns(&SPEC, &SPEC.preset("tan2010-exp").unwrap()).unwrap();
    assert_eq!(roots[0]["omega1"].as_f64().unwrap(), report.roots[0].omega1);
    let (code, _, err) = run(&["roots", "--gait", "fin", "--preset", "tan2010-exp", "--body", "planar"]);
    assert_eq!(code, Some(0), "{err}");
    let (code, out, err) =
        run(&["sweep", "--gait", "fin", "--preset", "tan2010-exp", "--vary", "thickness=0.1e-3:0.3e-3:0.1e-3"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.lines().count() >= 4, "{out}");
    // a fin without a periodic response is refused before any work, naming why
    let (code, _, err) =
        run(&["roots", "--gait", "fin", "--set", "C_D=0", "--set", "f=0.99", "--set", "theta_0=50deg"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("fin"), "{err}");
}

#[test]
fn its_instantaneous_forces_average_to_its_steady_balance() {
    // the generator's instantaneous path (nothing dropped as an exact derivative,
    // second phase derivatives of the table used) against its averaged one (exact
    // derivatives dropped), through the same table of the fin's response
    use fishturn::gait::INSTANT_TERMS;
    use fishturn::quadrature::gauss_legendre;
    for (preset, settings) in [("tan2010-exp", &[][..]), ("tan2010-sim", &["shaft=0.015", "eta=2e-3", "f=1.5"])] {
        let v = fin_point(preset, settings);
        let time = periodic(192);
        let tail = gauss_legendre(32);
        let steady = fishturn::fin_gait::coefficients_with(&v, &time.as_rule(), &tail.as_rule());
        let inst = (SPEC.instantaneous_with)(&v, &time.as_rule(), &tail.as_rule());
        let p = |k: &str| v[SPEC.index(k).unwrap()];
        let m = std::f64::consts::PI * p("rho") * p("b") * p("b") / 4.0;
        for eq in 0..2 {
            let s = &steady[eq * 6..eq * 6 + 6];
            let scale = s.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for k in 0..6 {
                let constant = match (eq, k) {
                    (0, 5) => -p("Cd") * p("rho") * p("S") / m,
                    (1, 1) => -2.0 * p("gamma") / m,
                    _ => 0.0,
                };
                let e = (inst[eq * INSTANT_TERMS + k] + constant - s[k]).abs() / scale;
                assert!(e <= 1e-11, "{preset} {settings:?}: coefficient {eq}/{k}: {e:.1e} of the scale");
            }
        }
    }
}

/// The row of `docs/paper/<file>` that `pick` finds, as a lookup by column name.
fn paper_row(file: &str, pick: impl Fn(&[f64]) -> bool) -> impl Fn(&str) -> f64 {
    let path = format!("{}/docs/paper/{file}", env!("CARGO_MANIFEST_DIR"));
    let csv = std::fs::read_to_string(&path).unwrap();
    let header: Vec<String> = csv.lines().next().unwrap().split(',').map(String::from).collect();
    let row: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect::<Vec<f64>>())
        .find(|r| pick(r))
        .unwrap_or_else(|| panic!("{file}: no such row"));
    let file = file.to_string();
    move |name: &str| row[header.iter().position(|h| h == name).unwrap_or_else(|| panic!("{file}: no column {name}"))]
}

/// The `paper` fin studies' tables are the commands' turns: the Fig. 12 setting's
/// 2 Hz row (`docs/paper/fin_fig12.csv`, regenerated byte for byte by
/// `tests/figures.rs`) against `roots --gait rigid|fin` on the paper's body and
/// `roots --periodic` on the planar body.
#[test]
fn the_paper_fin_tables_are_the_roots_commands() {
    use assert_cmd::Command;
    let col = paper_row("fin_fig12.csv", |r| r[0] == 2.0);
    let settled = |args: &[&str], periodic: bool| -> (f64, f64) {
        let out = Command::cargo_bin("fishturn").unwrap().args(args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let r = v["roots"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["physical"] == true && r["stability"] == "stable")
            .unwrap();
        let t = if periodic { &r["periodic"] } else { r };
        (t["R"].as_f64().unwrap(), t["T1"].as_f64().unwrap())
    };
    for gait in ["rigid", "fin"] {
        let name = if gait == "rigid" { "rigid" } else { "film" };
        let base = ["roots", "--gait", gait, "--preset", "tan2010-exp", "--json"];
        assert_eq!(settled(&base, false), (col(&format!("R_{name}")), col(&format!("T1_{name}"))), "{gait}");
        let planar: Vec<&str> = base.iter().copied().chain(["--body", "planar", "--periodic"]).collect();
        assert_eq!(
            settled(&planar, true),
            (col(&format!("R_{name}_periodic")), col(&format!("T1_{name}_periodic"))),
            "{gait}, periodic"
        );
    }
    // the thickness map's point of the preset (0.1 mm, 2 Hz) is fig12's, averaged and periodic
    let at = paper_row("fin_map.csv", |r| (r[0] - 1e-4).abs() < 1e-12 && r[1] == 2.0);
    for (m, f) in [
        ("R_film", "R_film"),
        ("T1_film", "T1_film"),
        ("R_rigid", "R_rigid"),
        ("R_film_periodic", "R_film_periodic"),
        ("T1_film_periodic", "T1_film_periodic"),
        ("T1_rigid_periodic", "T1_rigid_periodic"),
    ] {
        assert_eq!(at(m), col(f), "fin_map.csv's {m} against fin_fig12.csv's {f}");
    }
    let (r, t) = (at("T1_rigid_periodic"), at("T1_film_periodic"));
    assert_eq!(at("rel_T1_periodic"), (t - r) / r);
}
