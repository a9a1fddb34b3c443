//! `fishturn fin` as a user runs it: the JSON against the library, the shape file,
//! the frequency response, bad input (exit 2, the parameter named, no files).

use assert_cmd::Command;
use fishturn::fin::{natural_frequencies, periodic_response, FinAccuracy, FinParams};

fn fishturn() -> Command {
    Command::cargo_bin("fishturn").unwrap()
}

fn run_ok(args: &[&str]) -> String {
    let out = fishturn().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_json_is_the_librarys_response() {
    let v: serde_json::Value =
        serde_json::from_str(&run_ok(&["fin", "--set", "thickness=0.12e-3", "--set", "f=1.5", "--json"])).unwrap();
    let mut p = FinParams::preset("film").unwrap();
    p.set("thickness=0.12e-3").unwrap();
    p.set("f=1.5").unwrap();
    let r = periodic_response(&p).unwrap();
    let c = r.curvature();
    assert_eq!(v["curvature"]["amplitude"].as_f64().unwrap(), c.amplitude);
    assert_eq!(v["curvature"]["phase"].as_f64().unwrap(), c.phase);
    assert_eq!(v["curvature"]["bias"].as_f64().unwrap(), c.bias);
    assert_eq!(v["curvature"]["max"].as_f64().unwrap(), r.max_curvature());
    assert_eq!(v["shaft_torque"].as_f64().unwrap(), r.shaft_torque().amplitude);
    assert_eq!(v["power"].as_f64().unwrap(), r.power);
    let f0 = natural_frequencies(&p, &FinAccuracy::default(), 1).unwrap()[0];
    assert_eq!(v["resonance_hz"].as_f64().unwrap(), f0);
    assert!(v["tip"]["excursion"].as_f64().unwrap() > 0.0);
}

#[test]
fn the_shape_file_holds_the_fin_over_one_beat() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("shape.csv");
    let svg = dir.path().join("fin.svg");
    run_ok(&["fin", "--out", csv.to_str().unwrap(), "--plot", svg.to_str().unwrap()]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,s,x,z,alpha"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let p = FinParams::preset("film").unwrap();
    assert_eq!(rows.len(), FinAccuracy::default().time_nodes * 41);
    for row in &rows {
        // the root at the joint (no shaft), clamped; every point within L of it
        if row[1] == 0.0 {
            assert!(row[2].abs() < 1e-15 && row[3].abs() < 1e-15 && row[4] == 0.0, "{row:?}");
        }
        assert!(row[2].hypot(row[3]) <= row[1] * (1.0 + 1e-12) + 1e-15, "{row:?}");
        assert!(row[0] >= 0.0 && row[0] < 1.0 / p.f);
    }
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn a_frequency_response_is_a_table_json_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("response.csv");
    let text = run_ok(&["fin", "--vary", "f=0.5:2.5:0.5", "--out", csv.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    let data = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(data.lines().count(), 6);
    for (k, (point, line)) in points.iter().zip(data.lines().skip(1)).enumerate() {
        let f = 0.5 + 0.5 * k as f64;
        assert!((point["value"].as_f64().unwrap() - f).abs() < 1e-12);
        // continued from the previous point, the same state as solved from rest
        let mut p = FinParams::preset("film").unwrap();
        p.set(&format!("f={f}")).unwrap();
        let alone = periodic_response(&p).unwrap().curvature().amplitude;
        let got = point["curvature"]["amplitude"].as_f64().unwrap();
        assert!((got - alone).abs() < 1e-9 * alone, "f = {f}: {got} against {alone}");
        let fields: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(fields[2], got);
    }
    let table = run_ok(&["fin", "--vary", "f=1:2:1"]);
    assert!(table.contains("amplitude 1/m") && table.lines().count() >= 5, "{table}");
}

#[test]
fn bad_input_exits_2_naming_what_is_wrong_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("shape.csv");
    for (args, named) in [
        (vec!["--set", "E=0"], "`E`"),
        (vec!["--set", "thickness=-1e-4"], "`thickness`"),
        (vec!["--set", "C_D=-2"], "`C_D`"),
        (vec!["--set", "shaft=nan"], "`shaft`"),
        (vec!["--set", "stiffness=3"], "stiffness"),
        (vec!["--preset", "rubber"], "rubber"),
        (vec!["--vary", "f=2:1:0.1"], "--vary"),
        (vec!["--vary", "E=-1:1:1"], "`E`"),
        (vec!["--time-nodes", "33"], "time nodes"),
        (vec!["--set", "C_D=0", "--set", "f=0.9902393", "--set", "theta_0=30deg"], "damping"),
    ] {
        let mut all = vec!["fin", "--out", csv.to_str().unwrap()];
        all.extend(args.iter().copied());
        let out = fishturn().args(&all).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(named), "{args:?}: {err}");
        assert!(!csv.exists(), "{args:?} left a file");
    }
    let out = fishturn().args(["fin", "--out", "/no/such/dir/shape.csv"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn simulate_gait_fin_integrates_the_free_fin_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let args =
        ["simulate", "--gait", "fin", "--preset", "tan2010-exp", "--body", "planar", "--duration", "2", "--json"];
    let mut with_out: Vec<&str> = args.to_vec();
    let csv_arg = csv.display().to_string();
    with_out.extend(["--out", &csv_arg]);
    let v: serde_json::Value = serde_json::from_str(&run_ok(&with_out)).unwrap();
    let fin = &v["summary"]["fin"];
    assert_eq!(fin["free"], true);
    assert_eq!(fin["steps_per_beat"].as_u64().unwrap() as usize, fishturn::fin_swim::DEFAULT_STEPS_PER_BEAT);
    // the held curvature is fishturn fin's at the gait's default point
    let p = fishturn::fin_gait::fin_params(&fishturn::fin_gait::SPEC.preset("tan2010-exp").unwrap());
    let held = periodic_response(&p).unwrap().curvature();
    assert_eq!(fin["held_curvature"]["amplitude"].as_f64().unwrap(), held.amplitude);
    assert!(fin["curvature"]["amplitude"].as_f64().unwrap() > 0.0);
    // the trajectory carries the free fin's curvature
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.lines().next().unwrap().ends_with(",u,curvature"), "{}", text.lines().next().unwrap());
    // with --anchored-fin the shape is prescribed: no fin dynamics, another run
    let mut anchored: Vec<&str> = args.to_vec();
    anchored.push("--anchored-fin");
    let a: serde_json::Value = serde_json::from_str(&run_ok(&anchored)).unwrap();
    assert_eq!(a["summary"]["fin"]["free"], false);
    assert_ne!(a["summary"]["mean_omega1"], v["summary"]["mean_omega1"]);
    // with --fin-loads lighthill the free fin is loaded as the body is: another run, said so
    assert_eq!(fin["loads"], "strip");
    let mut lighthill: Vec<&str> = args.to_vec();
    lighthill.extend(["--fin-loads", "lighthill"]);
    let l: serde_json::Value = serde_json::from_str(&run_ok(&lighthill)).unwrap();
    assert_eq!(l["summary"]["fin"]["loads"], "lighthill");
    assert_ne!(l["summary"]["mean_omega1"], v["summary"]["mean_omega1"]);
    lighthill.pop();
    lighthill.push("strip");
    let s: serde_json::Value = serde_json::from_str(&run_ok(&lighthill)).unwrap();
    assert_eq!(s["summary"], v["summary"], "--fin-loads strip is the default");
    let table: Vec<&str> =
        args.iter().copied().filter(|a| *a != "--json").chain(["--fin-loads", "lighthill"]).collect();
    let table = run_ok(&table);
    assert!(table.contains("Radau IIA steps per beat, Lighthill's loads)"), "{table}");
}

#[test]
fn follow_gait_fin_steers_the_free_fin_and_says_so() {
    let args = [
        "follow",
        "--gait",
        "fin",
        "--preset",
        "tan2010-exp",
        "--body",
        "planar",
        "--heading",
        "90",
        "--duration",
        "2",
        "--json",
    ];
    let v: serde_json::Value = serde_json::from_str(&run_ok(&args)).unwrap();
    assert_eq!(v["fin"]["free"], true);
    assert_eq!(v["fin"]["steps_per_beat"].as_u64().unwrap() as usize, fishturn::fin_swim::DEFAULT_STEPS_PER_BEAT);
    assert_eq!(v["fin"]["loads"], "strip");
    let mut lighthill: Vec<&str> = args.to_vec();
    lighthill.extend(["--fin-loads", "lighthill"]);
    let l: serde_json::Value = serde_json::from_str(&run_ok(&lighthill)).unwrap();
    assert_eq!(l["fin"]["loads"], "lighthill");
    assert_ne!(l["summary"]["final_error"], v["summary"]["final_error"]);
    let mut anchored: Vec<&str> = args.to_vec();
    anchored.push("--anchored-fin");
    let a: serde_json::Value = serde_json::from_str(&run_ok(&anchored)).unwrap();
    assert_eq!(a["fin"]["free"], false);
    assert_ne!(a["summary"]["final_error"], v["summary"]["final_error"]);
    // other gaits have no fin
    let rigid: Vec<&str> = args.iter().map(|&a| if a == "fin" { "rigid" } else { a }).collect();
    let r: serde_json::Value = serde_json::from_str(&run_ok(&rigid)).unwrap();
    assert!(r["fin"].is_null());
}

#[test]
fn simulate_s_and_follow_s_fin_flags_are_checked_before_any_work() {
    for command in ["simulate", "follow"] {
        for (args, needle) in [
            (
                &["simulate", "--mass", "0.1", "--inertia", "1e-4", "--anchored-fin"][..],
                "--anchored-fin: only with --gait fin",
            ),
            (
                &["simulate", "--mass", "0.1", "--inertia", "1e-4", "--fin-steps", "64"],
                "--fin-steps: only with --gait fin",
            ),
            (
                &["simulate", "--gait", "fin", "--body", "planar", "--fin-steps", "8"],
                "--fin-steps 8: expected 16 to 8192",
            ),
            (
                &["simulate", "--gait", "fin", "--body", "planar", "--fin-steps", "64", "--anchored-fin"],
                "--fin-steps: the anchored fin",
            ),
            (
                &["simulate", "--mass", "0.1", "--inertia", "1e-4", "--fin-loads", "lighthill"],
                "--fin-loads: only with --gait fin",
            ),
            (
                &["simulate", "--gait", "fin", "--body", "planar", "--fin-loads", "lighthill", "--anchored-fin"],
                "--fin-loads: the anchored fin",
            ),
            (&["simulate", "--gait", "fin", "--body", "planar", "--fin-loads", "convective"], "--fin-loads"),
        ] {
            let mut args: Vec<&str> = args.to_vec();
            args[0] = command;
            if command == "follow" {
                args.extend(["--heading", "90"]);
            }
            let out = fishturn().args(&args).output().unwrap();
            assert_eq!(out.status.code(), Some(2), "{args:?}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(needle), "{args:?}: {err}");
        }
    }
}
