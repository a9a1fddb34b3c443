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
