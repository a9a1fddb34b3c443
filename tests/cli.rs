//! The `fishturn` binary, as a user runs it.

use assert_cmd::Command;
use fishturn::coefficients::coefficients;
use fishturn::gait;

fn fishturn() -> Command {
    Command::cargo_bin("fishturn").unwrap()
}

fn run_ok(args: &[&str]) -> String {
    let out = fishturn().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn run_err(args: &[&str]) -> String {
    let out = fishturn().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?} should exit 2; stdout {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn coeffs_json_round_trips_to_the_library_values() {
    for g in gait::gaits() {
        let text = run_ok(&["coeffs", "--gait", g.name, "--json"]);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["gait"], g.name);
        let c = coefficients(g, &g.preset("tan2010-sim").unwrap());
        for k in 0..6 {
            assert_eq!(v["a"][k].as_f64().unwrap(), c.a[k]);
            assert_eq!(v["A"][k].as_f64().unwrap(), c.big_a[k]);
        }
    }
}

#[test]
fn set_overrides_with_units() {
    let a = run_ok(&["coeffs", "--json", "--set", "theta_b=30deg"]);
    let b = run_ok(&["coeffs", "--json", "--set", &format!("theta_b={}", 30f64.to_radians())]);
    assert_eq!(a, b);
    let c = run_ok(&["coeffs", "--json", "--set", "theta_b=0.5rad"]);
    assert_ne!(a, c);
}

#[test]
fn roots_json_has_the_documented_fields() {
    let text = run_ok(&["roots", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let roots = v["roots"].as_array().unwrap();
    assert!(!roots.is_empty());
    for r in roots {
        for key in ["omega1", "v", "R", "T1", "physical", "direction", "stability", "residual"] {
            assert!(r.get(key).is_some(), "missing {key} in {r}");
        }
    }
    assert!(roots.iter().any(|r| r["physical"] == true));
    // straight swimming: R is null
    let text = run_ok(&["roots", "--json", "--set", "theta_b=0"]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["roots"]
        .as_array()
        .unwrap()
        .iter()
        .any(|r| r["R"].is_null() && r["direction"] == "straight" && r["physical"] == true));
}

#[test]
fn solve_matches_roots_on_the_same_coefficients() {
    let c: serde_json::Value = serde_json::from_str(&run_ok(&["coeffs", "--json"])).unwrap();
    let join = |k: &str| {
        c[k].as_array().unwrap().iter().map(|x| format!("{:e}", x.as_f64().unwrap())).collect::<Vec<_>>().join(",")
    };
    let solved: serde_json::Value =
        serde_json::from_str(&run_ok(&["solve", "--a", &join("a"), "--A", &join("A"), "--json"])).unwrap();
    let roots: serde_json::Value = serde_json::from_str(&run_ok(&["roots", "--json"])).unwrap();
    let (s, r) = (solved["roots"].as_array().unwrap(), roots["roots"].as_array().unwrap());
    assert_eq!(s.len(), r.len());
    for (x, y) in s.iter().zip(r) {
        assert_eq!(x["omega1"], y["omega1"]);
        assert_eq!(x["v"], y["v"]);
    }
}

#[test]
fn tables_and_listings() {
    let t = run_ok(&["roots"]);
    assert!(t.contains("omega1 [rad/s]") && t.contains("stable"));
    let g = run_ok(&["gaits"]);
    for name in ["rigid", "curvature", "theta_b", "kappa_0", "Hz"] {
        assert!(g.contains(name), "{name} missing from `fishturn gaits`");
    }
    let p = run_ok(&["presets"]);
    assert!(p.contains("tan2010-sim") && p.contains("tan2010-exp"));
    assert!(run_ok(&["coeffs"]).contains("a0 ="));
}

#[test]
fn bad_input_names_the_flag_and_exits_2() {
    let e = run_err(&["roots", "--gait", "eel"]);
    assert!(e.contains("--gait") && e.contains("eel") && e.contains("rigid") && e.contains("curvature"), "{e}");
    let e = run_err(&["roots", "--preset", "nope"]);
    assert!(e.contains("--preset") && e.contains("tan2010-sim"), "{e}");
    let e = run_err(&["coeffs", "--set", "thetab=3"]);
    assert!(e.contains("--set") && e.contains("thetab") && e.contains("theta_b"), "{e}");
    let e = run_err(&["coeffs", "--set", "theta_b"]);
    assert!(e.contains("KEY=VALUE"), "{e}");
    let e = run_err(&["coeffs", "--set", "theta_b=abc"]);
    assert!(e.contains("not a number"), "{e}");
    let e = run_err(&["coeffs", "--set", "f=NaN"]);
    assert!(e.contains("f") && e.contains("finite"), "{e}");
    let e = run_err(&["coeffs", "--set", "L=-1"]);
    assert!(e.contains("outside its range"), "{e}");
    let e = run_err(&["coeffs", "--set", "f=0"]);
    assert!(e.contains("outside its range"), "{e}");
    let e = run_err(&["coeffs", "--set", "theta_b=90deg"]);
    assert!(e.contains("theta_b") && e.contains("outside its range"), "{e}");
    let e = run_err(&["solve", "--a", "1,2,3", "--A", "1,2,3,4,5,6"]);
    assert!(e.contains("--a") && e.contains("six"), "{e}");
    let e = run_err(&["solve", "--a", "1,2,3,4,5,inf", "--A", "1,2,3,4,5,6"]);
    assert!(e.contains("--a") && e.contains("finite"), "{e}");
    let e = run_err(&["frobnicate"]);
    assert!(e.contains("frobnicate"), "{e}");
}
