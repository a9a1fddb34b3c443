//! The fin to cut: `design --gait fin` as a user runs it. A designed thickness put
//! back into `roots` gives the target; the thickness `--minimise T1` finds is the
//! smallest period of an independent scan (`sweep`) and a local minimum; a limit on
//! the servo torque cuts where `fishturn fin` says the torque is the limit.

use assert_cmd::Command;

const RANGE: &str = "thickness=0.1e-3:0.35e-3";

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::cargo_bin("fishturn").unwrap().args(args).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

/// `design --gait fin` on the tan2010-exp robot over [`RANGE`] with 16 scan points
/// and `extra`, as JSON.
fn design(extra: &[&str]) -> serde_json::Value {
    let head = ["design", "--gait", "fin", "--preset", "tan2010-exp", "--free", RANGE, "--points", "16", "--json"];
    json(&head.iter().copied().chain(extra.iter().copied()).collect::<Vec<_>>())
}

/// The forward stable turn of `roots --gait fin` at `thickness`: (R, T1).
fn settled(thickness: f64) -> (f64, f64) {
    let set = format!("thickness={thickness:e}");
    let v = json(&["roots", "--gait", "fin", "--preset", "tan2010-exp", "--set", &set, "--json"]);
    let r = v["roots"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["physical"] == true && r["stability"] == "stable")
        .unwrap_or_else(|| panic!("no forward stable turn at {set}: {v}"));
    (r["R"].as_f64().unwrap(), r["T1"].as_f64().unwrap())
}

#[test]
fn a_designed_thickness_put_back_into_roots_gives_the_target() {
    let v = design(&["--target", "T1=40"]);
    let designs = v["report"]["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 1, "{v}");
    let h = designs[0]["values"][0].as_f64().unwrap();
    let (_, t1) = settled(h);
    assert!((t1 - 40.0).abs() <= 1e-8 * 40.0, "thickness {h}: T1 = {t1}");
}

#[test]
fn the_fastest_turn_minimised_is_the_smallest_of_a_scan_and_a_local_minimum() {
    let v = design(&["--minimise", "T1"]);
    let best = &v["report"]["best"];
    assert_eq!(best["at"], "minimum", "{v}");
    let (h, t1) = (best["design"]["values"][0].as_f64().unwrap(), best["objective"].as_f64().unwrap());
    assert_eq!(settled(h).1, t1);
    // a local minimum on either side
    for x in [h * (1.0 - 1e-3), h * (1.0 + 1e-3)] {
        assert!(settled(x).1 > t1, "T1 at {x} is below the optimum's {t1} at {h}");
    }
    // and no scan point of an independent, finer sweep settles into a faster turn
    let (code, csv, err) =
        run(&["sweep", "--gait", "fin", "--preset", "tan2010-exp", "--vary", "thickness=0.1e-3:0.35e-3:0.01e-3"]);
    assert_eq!(code, Some(0), "{err}");
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, phys, stab) = (col("T1"), col("physical"), col("stability"));
    let mut scanned = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[phys] == "true" && f[stab] == "stable" {
            scanned += 1;
            let t: f64 = f[t].parse().unwrap();
            assert!(t >= t1, "the sweep's {line} turns faster than the optimum {t1} at {h}");
        }
    }
    assert!(scanned >= 20, "{csv}");
}

#[test]
fn a_servo_torque_limit_cuts_where_the_fin_reaches_it() {
    let limit = 1e-3;
    let v = design(&["--minimise", "T1", "--limit", &format!("shaft_torque_max={limit}")]);
    let best = &v["report"]["best"];
    assert_eq!(best["at"]["limit"], "shaft_torque_max", "{v}");
    let h = best["design"]["values"][0].as_f64().unwrap();
    let torque = best["design"]["outputs"]["shaft_torque_max"].as_f64().unwrap();
    assert!(torque <= limit && torque >= limit * (1.0 - 1e-9), "{torque}");
    // `fishturn fin` on the same fin and shaft motion (the tan2010-exp robot's)
    let fin = json(&[
        "fin",
        "--set",
        &format!("thickness={h:e}"),
        "--set",
        "f=2",
        "--set",
        "theta_0=22.5deg",
        "--set",
        "theta_b=20deg",
        "--json",
    ]);
    let gait = fishturn::fin_gait::fin_params(&fishturn::fin_gait::SPEC.preset("tan2010-exp").unwrap());
    for (k, x) in [("L", gait.length), ("b", gait.b), ("f", gait.f), ("theta_0", gait.theta_0)] {
        assert_eq!(fin["params"][k].as_f64(), Some(x), "the fin command's {k} is not the gait's");
    }
    let direct = fin["shaft_torque_max"].as_f64().unwrap();
    assert!((direct - torque).abs() <= 1e-9 * limit, "fin: {direct}, design: {torque}");
    // and the same target design sets aside what is over the limit
    let v = design(&["--target", "T1=20", "--limit", &format!("shaft_torque_max={limit}")]);
    let (kept, aside) = (v["report"]["designs"].as_array().unwrap(), v["report"]["excluded"].as_array().unwrap());
    assert!(!aside.is_empty(), "{v}");
    for d in kept {
        assert!(d["outputs"]["shaft_torque_max"].as_f64().unwrap() <= limit);
    }
    for d in aside {
        assert!(d["outputs"]["shaft_torque_max"].as_f64().unwrap() > limit);
    }
}

#[test]
fn bad_design_input_exits_2_before_any_work() {
    let base = ["design", "--gait", "fin", "--preset", "tan2010-exp"];
    for (args, says) in [
        (vec!["--minimise", "T1", "--free", "thickness,E"], "one free parameter"),
        (vec!["--minimise", "speed", "--free", "thickness"], "--minimise speed"),
        (vec!["--minimise", "T1", "--free", "thickness", "--limit", "torque=1"], "shaft_torque_max"),
        (vec!["--target", "T1=20", "--free", "thickness", "--limit", "power=x"], "--limit power=x"),
        (vec!["--target", "T1=20", "--minimise", "T1", "--free", "thickness"], "cannot be used with"),
    ] {
        let all: Vec<&str> = base.iter().copied().chain(args.iter().copied()).collect();
        let (code, _, err) = run(&all);
        assert_eq!(code, Some(2), "{all:?}: {err}");
        assert!(err.contains(says), "{all:?}: {err}");
    }
    let (code, _, err) =
        run(&["design", "--preset", "tan2010-exp", "--target", "T1=20", "--free", "theta_b", "--limit", "power=1"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no outputs"), "{err}");
}
