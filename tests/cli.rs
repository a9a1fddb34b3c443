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

/// A JSON array of numbers as `solve` takes it: comma-separated, exact.
fn joined(a: &serde_json::Value) -> String {
    a.as_array().unwrap().iter().map(|x| format!("{:e}", x.as_f64().unwrap())).collect::<Vec<_>>().join(",")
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
    let join = |k: &str| joined(&c[k]);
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
fn solve_matches_roots_for_the_planar_body_and_refuses_mixed_flags() {
    let point = ["--body", "planar", "--preset", "tan2010-exp", "--set", "theta_b=25deg", "--set", "C_lat=2"];
    let c: serde_json::Value =
        serde_json::from_str(&run_ok(&[&["coeffs", "--json"][..], &point[..]].concat())).unwrap();
    let join = |k: &str| joined(&c[k]);
    let (f, g, l, added) = (join("F"), join("G"), join("L"), join("added"));
    let args = [
        "solve",
        "--body",
        "planar",
        "--preset",
        "tan2010-exp",
        "--set",
        "C_lat=2",
        "--F",
        &f,
        "--G",
        &g,
        "--L",
        &l,
        "--added",
        &added,
        "--f",
        "2",
        "--json",
    ];
    let solved: serde_json::Value = serde_json::from_str(&run_ok(&args)).unwrap();
    let roots: serde_json::Value =
        serde_json::from_str(&run_ok(&[&["roots", "--json"][..], &point[..]].concat())).unwrap();
    let (s, r) = (solved["roots"].as_array().unwrap(), roots["roots"].as_array().unwrap());
    assert!(!s.is_empty());
    assert_eq!(s.len(), r.len());
    for (x, y) in s.iter().zip(r) {
        for key in ["omega1", "v", "u", "eigenvalues", "stability", "beat_ratio"] {
            assert_eq!(x[key], y[key], "{key}");
        }
    }
    for (args, words) in [
        (vec!["solve", "--body", "planar", "--F", &f, "--G", &g], vec!["--L", "required"]),
        (vec!["solve", "--body", "planar", "--F", "1,2", "--G", &g, "--L", &l], vec!["--F", "ten"]),
        (
            vec!["solve", "--body", "planar", "--F", &f, "--G", &g, "--L", &l, "--set", "theta_b=1"],
            vec!["theta_b", "tail"],
        ),
        (vec!["solve", "--body", "planar", "--F", &f, "--G", &g, "--L", &l, "--set", "M=-2"], vec!["M", "range"]),
        (vec!["solve", "--body", "planar", "--a", "1,2,3,4,5,6"], vec!["--a", "--F"]),
        (vec!["solve", "--a", "1,0,-1,0,0,-1", "--A", "0,1,0,0,0,0", "--F", &f], vec!["--F", "planar"]),
    ] {
        let err = run_err(&args);
        for w in words {
            assert!(err.contains(w), "{args:?}: `{w}` not in: {err}");
        }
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

#[test]
fn roots_carry_the_beat_ratio_and_list_the_settling_turns_first() {
    // tan2010-exp at 30° bias: a forward saddle spinning faster than the beat
    let v: serde_json::Value =
        serde_json::from_str(&run_ok(&["roots", "--json", "--preset", "tan2010-exp", "--set", "theta_b=30deg"]))
            .unwrap();
    let roots = v["roots"].as_array().unwrap();
    let w0 = std::f64::consts::TAU * 2.0;
    for r in roots {
        let ratio = r["beat_ratio"].as_f64().unwrap();
        assert_eq!(ratio, r["omega1"].as_f64().unwrap().abs() / w0, "{r}");
        assert_eq!(r["valid"].as_bool().unwrap(), ratio <= fishturn::turns::MAX_BEAT_RATIO, "{r}");
    }
    assert!(roots.iter().any(|r| r["physical"] == true && r["valid"] == false), "{roots:?}");
    let first = &roots[0];
    assert!(first["physical"] == true && first["stability"] == "stable" && first["valid"] == true, "{first}");
    assert!(run_ok(&["roots", "--preset", "tan2010-exp", "--set", "theta_b=30deg"]).contains("valid = NO"));
    // bare coefficients know no beat, unless told
    let c: serde_json::Value =
        serde_json::from_str(&run_ok(&["coeffs", "--json", "--preset", "tan2010-exp", "--set", "theta_b=30deg"]))
            .unwrap();
    let join = |k: &str| joined(&c[k]);
    let bare: serde_json::Value =
        serde_json::from_str(&run_ok(&["solve", "--a", &join("a"), "--A", &join("A"), "--json"])).unwrap();
    assert!(bare["roots"].as_array().unwrap().iter().all(|r| r["beat_ratio"].is_null() && r["valid"].is_null()));
    let told: serde_json::Value =
        serde_json::from_str(&run_ok(&["solve", "--a", &join("a"), "--A", &join("A"), "--f", "2", "--json"])).unwrap();
    let told = told["roots"].as_array().unwrap();
    assert_eq!(told.len(), roots.len());
    for (x, y) in told.iter().zip(roots) {
        assert_eq!(x["beat_ratio"], y["beat_ratio"]);
        assert_eq!(x["omega1"], y["omega1"]);
    }
}

#[test]
fn simulate_reports_the_cycle_means_and_writes_the_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let svg = dir.path().join("run.svg");
    let text = run_ok(&[
        "simulate",
        "--mass",
        "0.3",
        "--inertia",
        "1e-3",
        "--initial",
        "root=0",
        "--duration",
        "40",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let s = &v["summary"];
    for key in ["duration", "beats_averaged", "mean_omega1", "mean_v", "R", "T1", "pp_omega1", "pp_v", "settled"] {
        assert!(s.get(key).is_some(), "missing {key} in {s}");
    }
    let near = &s["nearest"];
    assert_eq!(near["index"], 0);
    for key in ["rel_omega1", "rel_v", "rel_R", "rel_T1"] {
        // the robot-sized body: a few percent from the averaged root, not zero, not far
        let x = near[key].as_f64().unwrap().abs();
        assert!(x > 1e-4 && x < 0.2, "{key} = {x}");
    }
    let traj = std::fs::read_to_string(&csv).unwrap();
    let mut lines = traj.lines();
    assert_eq!(lines.next(), Some("t,x,z,heading,v,omega1"));
    // 40 s at 1/8 of a 1-s beat: 321 samples from t = 0
    assert_eq!(lines.clone().count(), 321);
    let first: Vec<f64> = lines.next().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(&first[..4], &[0.0, 0.0, 0.0, 0.0]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    let table = run_ok(&["simulate", "--mass", "0.3", "--inertia", "1e-3", "--duration", "20"]);
    assert!(table.contains("cycle means") && table.contains("settled"), "{table}");
}

#[test]
fn simulate_refuses_bad_input_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.csv");
    let o = out.to_str().unwrap();
    let body = ["simulate", "--mass", "0.3", "--inertia", "1e-3"];
    let with = |extra: &[&str]| -> Vec<String> { body.iter().chain(extra).map(|s| s.to_string()).collect() };
    let err = |args: Vec<String>| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        run_err(&a)
    };
    let e = run_err(&["simulate", "--mass", "0", "--inertia", "1e-3", "--out", o]);
    assert!(e.contains("--mass") && e.contains("positive"), "{e}");
    let e = run_err(&["simulate", "--mass", "0.3", "--inertia", "-1", "--out", o]);
    assert!(e.contains("--inertia") && e.contains("positive"), "{e}");
    let e = err(with(&["--initial", "root=7", "--out", o]));
    assert!(e.contains("root=7") && e.contains("steady turn"), "{e}");
    let e = err(with(&["--initial", "speed=3"]));
    assert!(e.contains("--initial") && e.contains("speed"), "{e}");
    let e = err(with(&["--duration", "inf", "--out", o]));
    assert!(e.contains("--duration") && e.contains("finite"), "{e}");
    let e = err(with(&["--duration", "1e9", "--out", o]));
    assert!(e.contains("sample"), "{e}");
    let e = err(with(&["--out", "/nonexistent-dir/t.csv"]));
    assert!(e.contains("--out") && e.contains("does not exist"), "{e}");
    let e = err(with(&["--out", "t.txt"]));
    assert!(e.contains("--out") && e.contains(".csv"), "{e}");
    let e = err(with(&["--tolerance", "0"]));
    assert!(e.contains("--tolerance"), "{e}");
    assert!(!out.exists(), "an output file was written by a refused run");
}

#[test]
fn simulate_with_sideslip_reports_the_slip_and_writes_u() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let jsonl = dir.path().join("run.jsonl");
    let args = |out: &str| {
        vec![
            "simulate".to_string(),
            "--mass".into(),
            "0.3".into(),
            "--inertia".into(),
            "1e-3".into(),
            "--initial".into(),
            "v=0.07,omega1=-0.1,u=-0.01".into(),
            "--sideslip".into(),
            "S_lat=0.01,C_lat=1".into(),
            "--duration".into(),
            "10".into(),
            "--out".into(),
            out.into(),
            "--json".into(),
        ]
    };
    let text = run_ok(&args(csv.to_str().unwrap()).iter().map(String::as_str).collect::<Vec<_>>());
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["initial"]["u"], -0.01);
    let slip = &v["summary"]["sideslip"];
    assert_eq!(slip["S_lat"], 0.01);
    assert_eq!(slip["C_lat"], 1.0);
    for key in ["mean_u", "pp_u", "drift_angle"] {
        assert!(slip[key].is_f64(), "missing {key} in {slip}");
    }
    // a turn to the right (omega1 < 0): the body slips outward, to −x′
    assert!(slip["mean_u"].as_f64().unwrap() < 0.0, "{slip}");
    let traj = std::fs::read_to_string(&csv).unwrap();
    let mut lines = traj.lines();
    assert_eq!(lines.next(), Some("t,x,z,heading,v,omega1,u"));
    let first: Vec<f64> = lines.next().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(first, [0.0, 0.0, 0.0, 0.0, 0.07, -0.1, -0.01]);
    run_ok(&args(jsonl.to_str().unwrap()).iter().map(String::as_str).collect::<Vec<_>>());
    let line: serde_json::Value =
        serde_json::from_str(std::fs::read_to_string(&jsonl).unwrap().lines().next().unwrap()).unwrap();
    assert_eq!(line["u"], -0.01);
    // without sideslip: no slip in the summary, no u column
    let plain = run_ok(&["simulate", "--mass", "0.3", "--inertia", "1e-3", "--duration", "5", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&plain).unwrap();
    assert!(v["summary"]["sideslip"].is_null() && v["initial"].get("u").is_none(), "{v}");
    let table = run_ok(&[
        "simulate",
        "--mass",
        "0.3",
        "--inertia",
        "1e-3",
        "--duration",
        "5",
        "--sideslip",
        "C_lat=2,S_lat=0.02",
    ]);
    assert!(table.contains("sideslip (S_lat = 0.02 m², C_lat = 2)") && table.contains("drift angle"), "{table}");
}

#[test]
fn simulate_refuses_bad_sideslip_input_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.csv");
    let o = out.to_str().unwrap();
    let err = |extra: &[&str]| {
        let mut a = vec!["simulate", "--mass", "0.3", "--inertia", "1e-3", "--out", o];
        a.extend_from_slice(extra);
        run_err(&a)
    };
    let e = err(&["--sideslip", "S_lat=0.01"]);
    assert!(e.contains("--sideslip") && e.contains("C_lat is missing"), "{e}");
    let e = err(&["--sideslip", "S_lat=0.01,C_lat=0"]);
    assert!(e.contains("--sideslip") && e.contains("C_lat must be positive"), "{e}");
    let e = err(&["--sideslip", "S_lat=-1,C_lat=1"]);
    assert!(e.contains("S_lat must be positive"), "{e}");
    let e = err(&["--sideslip", "S_lat=0.01,C_lat=1,C_d=3"]);
    assert!(e.contains("unknown key `C_d`") && e.contains("S_lat, C_lat"), "{e}");
    let e = err(&["--sideslip", "S_lat=0.01,C_lat=nan"]);
    assert!(e.contains("not finite"), "{e}");
    let e = err(&["--sideslip", "S_lat=0.01,S_lat=0.02,C_lat=1"]);
    assert!(e.contains("twice"), "{e}");
    let e = err(&["--initial", "v=0.1,u=0.01"]);
    assert!(e.contains("--initial") && e.contains("needs --sideslip"), "{e}");
    assert!(!out.exists(), "an output file was written by a refused run");
}

#[test]
fn track_reads_a_simulated_trajectory_and_refuses_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim.csv");
    let s: serde_json::Value = serde_json::from_str(&run_ok(&[
        "simulate",
        "--mass",
        "0.3",
        "--inertia",
        "1e-3",
        "--initial",
        "root=0",
        "--duration",
        "300",
        "--out",
        sim.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&run_ok(&[
        "track",
        "--data",
        sim.to_str().unwrap(),
        "--columns",
        "t,x,z,heading",
        "--skip",
        "150",
        "--json",
    ]))
    .unwrap();
    let tr = &v["tracks"][0];
    // the fitted circle of the simulated path against the simulation's cycle means
    let (r, r_sim) = (tr["R"].as_f64().unwrap(), s["summary"]["R"].as_f64().unwrap());
    assert!(((r - r_sim) / r_sim).abs() < 1e-3, "R {r} vs {r_sim}");
    assert_eq!(tr["rate_from"], "heading");
    assert_eq!(tr["straight"], false);
    // several files: one row each, in order
    let v: serde_json::Value = serde_json::from_str(&run_ok(&[
        "track",
        "--data",
        sim.to_str().unwrap(),
        "--data",
        sim.to_str().unwrap(),
        "--columns",
        "t,x,z",
        "--skip",
        "150",
        "--json",
    ]))
    .unwrap();
    let tracks = v["tracks"].as_array().unwrap();
    assert_eq!(tracks.len(), 2);
    assert_eq!(tracks[0]["R"], tracks[1]["R"]);
    assert_eq!(tracks[0]["rate_from"], "swept_angle");

    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let cases = [
        ("nocol.csv", "t,x\n0,1\n1,2\n2,3\n", vec!["no column `y`"]),
        ("word.csv", "t,x,y\n0,1,2\n1,abc,3\n2,3,4\n", vec![":3", "column 2 (x)", "not a number"]),
        ("nan.csv", "t,x,y\n0,1,2\n1,NaN,3\n2,3,4\n", vec![":3", "column 2 (x)", "finite"]),
        ("two.csv", "t,x,y\n0,1,2\n1,2,3\n", vec!["three"]),
        ("time.csv", "t,x,y\n0,1,2\n1,2,3\n1,3,4\n", vec![":4", "column 1 (t)", "does not increase"]),
        ("ragged.csv", "t,x,y\n0,1,2\n1,2\n", vec![":3", "2 fields"]),
        ("empty.csv", "", vec!["empty file"]),
    ];
    for (name, text, wants) in cases {
        let p = write(name, text);
        let e = run_err(&["track", "--data", &p]);
        assert!(e.contains(name), "{name}: {e}");
        for w in wants {
            assert!(e.contains(w), "{name}: `{w}` not in {e}");
        }
    }
    let e = run_err(&["track", "--data", "/nonexistent/run.csv"]);
    assert!(e.contains("cannot read"), "{e}");
    let good = sim.to_str().unwrap();
    let e = run_err(&["track", "--data", good, "--columns", "t,x"]);
    assert!(e.contains("--columns"), "{e}");
    let e = run_err(&["track", "--data", good, "--columns", "t,x,z", "--skip", "-1"]);
    assert!(e.contains("--skip"), "{e}");
}

#[test]
fn fit_recovers_the_parameters_of_noiseless_data_and_refuses_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    // noiseless measurements of the tan2010-exp tail at Cd = 0.2, gamma = 4e-4, from `roots`
    let mut text = String::from("theta_b,f,R,T1\n");
    for deg in [10, 20, 30] {
        for f in ["1.5", "2"] {
            let v: serde_json::Value = serde_json::from_str(&run_ok(&[
                "roots",
                "--json",
                "--preset",
                "tan2010-exp",
                "--set",
                &format!("theta_b={deg}deg"),
                "--set",
                &format!("f={f}"),
                "--set",
                "Cd=0.2",
                "--set",
                "gamma=4e-4",
            ]))
            .unwrap();
            let r = &v["roots"][0];
            text.push_str(&format!("{deg}deg,{f},{:e},{:e}\n", r["R"].as_f64().unwrap(), r["T1"].as_f64().unwrap()));
        }
    }
    let data = dir.path().join("turns.csv");
    std::fs::write(&data, &text).unwrap();
    let d = data.to_str().unwrap();
    let plot = dir.path().join("fit.svg");
    let v: serde_json::Value = serde_json::from_str(&run_ok(&[
        "fit",
        "--preset",
        "tan2010-exp",
        "--data",
        d,
        "--free",
        "Cd,gamma",
        "--plot",
        plot.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    let est = &v["fit"]["estimates"];
    assert!((est[0]["value"].as_f64().unwrap() / 0.2 - 1.0).abs() < 1e-8, "{est}");
    assert!((est[1]["value"].as_f64().unwrap() / 4e-4 - 1.0).abs() < 1e-8, "{est}");
    assert!(std::fs::read_to_string(&plot).unwrap().contains("<svg"));
    assert!(run_ok(&["fit", "--preset", "tan2010-exp", "--data", d, "--free", "Cd"]).contains("std. error"));

    let write = |name: &str, body: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        p.to_str().unwrap().to_string()
    };
    let fit_err = |file: &str, free: &str| {
        let out = dir.path().join("never.svg");
        let e = run_err(&[
            "fit",
            "--preset",
            "tan2010-exp",
            "--data",
            file,
            "--free",
            free,
            "--plot",
            out.to_str().unwrap(),
        ]);
        assert!(!out.exists(), "a refused fit wrote its figure");
        e
    };
    let cases = [
        ("unknown.csv", "theta_b,speed,R\n20deg,1,0.3\n", "Cd", vec!["column 2 (speed)", "neither a parameter"]),
        ("range.csv", "theta_b,R\n90deg,0.3\n", "Cd", vec![":2", "column 1 (theta_b)", "outside its range"]),
        ("word.csv", "theta_b,R\n20deg,abc\n", "Cd", vec![":2", "column 2 (R)", "not a number"]),
        ("nan.csv", "theta_b,R\n20deg,NaN\n", "Cd", vec![":2", "finite"]),
        ("sigma.csv", "theta_b,R,sigma_R\n20deg,-0.3,-0.01\n", "Cd", vec![":2", "column 3 (sigma_R)", "positive"]),
        ("none.csv", "theta_b,f\n20deg,2\n", "Cd", vec!["no measured column"]),
        ("few.csv", "theta_b,R\n20deg,-0.3\n", "Cd,gamma", vec!["underdetermined"]),
        ("still.csv", "theta_b,theta_0,R\n20deg,0,-0.3\n", "Cd", vec!["line 2", "no forward-swimming turn"]),
        ("set.csv", "theta_b,R\n20deg,-0.3\n30deg,-0.2\n", "Cd,theta_b", vec!["theta_b", "both free and set"]),
    ];
    for (name, body, free, wants) in cases {
        let p = write(name, body);
        let e = fit_err(&p, free);
        for w in wants {
            assert!(e.contains(w), "{name}: `{w}` not in {e}");
        }
    }
    let e = run_err(&["fit", "--data", d, "--free", "Cdx"]);
    assert!(e.contains("--free") && e.contains("Cdx") && e.contains("gamma"), "{e}");
    let e = run_err(&["fit", "--data", d, "--free", "Cd", "--plot", "fit.txt"]);
    assert!(e.contains("--plot"), "{e}");
}

#[test]
fn design_round_trips_through_roots_and_refuses_bad_requests() {
    let v: serde_json::Value = serde_json::from_str(&run_ok(&[
        "design",
        "--preset",
        "tan2010-exp",
        "--target",
        "R=-0.3",
        "--free",
        "theta_b",
        "--json",
    ]))
    .unwrap();
    let designs = v["report"]["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 1, "{designs:?}");
    let theta = designs[0]["values"][0].as_f64().unwrap();
    let roots: serde_json::Value = serde_json::from_str(&run_ok(&[
        "roots",
        "--json",
        "--preset",
        "tan2010-exp",
        "--set",
        &format!("theta_b={theta:e}"),
    ]))
    .unwrap();
    let hit = roots["roots"]
        .as_array()
        .unwrap()
        .iter()
        .any(|r| r["physical"] == true && r["R"].as_f64().is_some_and(|x| ((x + 0.3) / 0.3).abs() <= 1e-9));
    assert!(hit, "{roots}");
    // unreachable: exit 0, no design, and a clear line
    let t = run_ok(&["design", "--preset", "tan2010-exp", "--target", "|R|=0.001", "--free", "theta_b"]);
    assert!(t.contains("no forward-swimming turn in the range gives |R| = 0.001"), "{t}");
    for (args, want) in [
        (vec!["--target", "R=0", "--free", "theta_b"], "R=0"),
        (vec!["--target", "T1=-3", "--free", "theta_b"], "T1=-3"),
        (vec!["--target", "X=3", "--free", "theta_b"], "unknown quantity"),
        (vec!["--target", "R=abc", "--free", "theta_b"], "not a number"),
        (vec!["--target", "R=0.3", "--free", "nope"], "nope"),
        (vec!["--target", "R=0.3,T1=20", "--free", "theta_b"], "two targets"),
        (vec!["--target", "R=0.3", "--free", "theta_b=50deg:10deg"], "LO < HI"),
        (vec!["--target", "R=0.3", "--free", "theta_b=0deg:90deg"], "outside its range"),
        (vec!["--target", "R=0.3,R=0.2", "--free", "theta_b,f"], "a radius and a period"),
        (vec!["--target", "R=0.3", "--free", "theta_b,theta_b"], "twice"),
        (vec!["--target", "R=0.3", "--free", "theta_b", "--points", "3"], "--points"),
    ] {
        let mut a = vec!["design", "--preset", "tan2010-exp"];
        a.extend(args.iter());
        let e = run_err(&a);
        assert!(e.contains(want), "{args:?}: `{want}` not in {e}");
    }
}

#[test]
fn the_planar_body_reports_the_sideslip_and_refuses_bad_bodies() {
    // the paper's JSON is unchanged: no planar fields
    let paper: serde_json::Value = serde_json::from_str(&run_ok(&["roots", "--json"])).unwrap();
    assert!(paper["roots"][0].get("u").is_none());
    let text = run_ok(&["roots", "--body", "planar", "--set", "theta_b=20deg", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["certified"], true);
    let roots = v["roots"].as_array().unwrap();
    assert!(!roots.is_empty());
    for r in roots {
        for key in ["omega1", "v", "u", "beta", "speed", "eigenvalues", "stability", "R"] {
            assert!(r.get(key).is_some(), "missing {key} in {r}");
        }
        let (w, sv, u) = (r["omega1"].as_f64().unwrap(), r["v"].as_f64().unwrap(), r["u"].as_f64().unwrap());
        assert_eq!(r["beta"].as_f64().unwrap(), u.atan2(sv));
        // R from the path's speed, signed as the paper's v / w1
        let radius = r["R"].as_f64().unwrap();
        assert!((radius.abs() - u.hypot(sv) / w.abs()).abs() <= 1e-15 * radius.abs());
        assert_eq!(r["eigenvalues"].as_array().unwrap().len(), 3);
    }
    // the table gains u and the drift angle
    let table = run_ok(&["roots", "--body", "planar"]);
    assert!(table.lines().next().unwrap().contains("u [m/s]") && table.contains("beta [deg]"));
    // a body parameter by --set; a spheroid by its length and diameter
    let other = run_ok(&["roots", "--body", "planar", "--set", "theta_b=20deg", "--set", "C_lat=3", "--json"]);
    assert_ne!(text, other);
    run_ok(&["roots", "--body", "planar", "--set", "spheroid=0.16x0.05"]);
    // the presets list the bodies with the source of each value
    let presets = run_ok(&["presets"]);
    assert!(presets.contains("planar bodies") && presets.contains("Lamb") && presets.contains("Hoerner"));
    // sweep: u, beta and speed columns
    let csv = run_ok(&["sweep", "--body", "planar", "--vary", "theta_b=0:0.4:0.2"]);
    assert!(csv.lines().next().unwrap().ends_with(",u,beta,speed"), "{}", csv.lines().next().unwrap());
    // bad input: exit 2, naming the flag or parameter and what was expected
    for (args, words) in [
        (vec!["roots", "--body", "round"], vec!["--body", "paper", "planar"]),
        (vec!["roots", "--body", "planar", "--set", "M=-1"], vec!["M", "range"]),
        (vec!["roots", "--body", "planar", "--set", "C_lat=nan"], vec!["C_lat"]),
        (vec!["roots", "--body", "planar", "--set", "S_lat=inf"], vec!["S_lat"]),
        (vec!["roots", "--body", "planar", "--set", "spheroid=0.05x0.16"], vec!["spheroid", "diameter"]),
        (vec!["roots", "--body", "planar", "--set", "spheroid=0.16"], vec!["spheroid", "LENGTHxDIAMETER"]),
        (vec!["roots", "--body", "planar", "--body-preset", "nope"], vec!["--body-preset", "nope", "tan2010-sim"]),
        (vec!["roots", "--body-preset", "tan2010-sim"], vec!["--body-preset", "planar"]),
        (vec!["roots", "--set", "C_lat=1"], vec!["C_lat", "--body planar"]),
        (vec!["simulate", "--body", "planar", "--mass", "0.3"], vec!["--mass", "planar"]),
        (vec!["simulate", "--body", "planar", "--sideslip", "S_lat=0.01,C_lat=1"], vec!["--sideslip", "planar"]),
    ] {
        let err = run_err(&args);
        for w in words {
            assert!(err.contains(w), "{args:?}: `{w}` not in: {err}");
        }
    }
}

/// A gait schedule from a file and from `--step`: the trajectory carries the
/// scheduled parameter, changed at the beat boundaries the changes took effect at,
/// and `--json` lists the stretches; bad schedules are refused naming the line,
/// column or flag, exit 2, no output file.
#[test]
fn simulate_follows_a_gait_schedule_and_refuses_bad_ones() {
    let dir = tempfile::tempdir().unwrap();
    let sched = dir.path().join("s.csv");
    std::fs::write(&sched, "t,theta_b\n0,10deg\n# a comment\n20,-10deg\n").unwrap();
    let out = dir.path().join("t.csv");
    let (s, o) = (sched.to_str().unwrap(), out.to_str().unwrap());
    let body = ["simulate", "--mass", "0.3", "--inertia", "1e-3", "--duration", "40"];
    let with = |extra: &[&str]| -> Vec<String> { body.iter().chain(extra).map(|s| s.to_string()).collect() };
    let args = with(&["--schedule", s, "--step", "30.4:theta_b=5deg", "--out", o, "--json"]);
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let json: serde_json::Value = serde_json::from_str(&run_ok(&a)).unwrap();
    let stretches = json["schedule"].as_array().unwrap();
    let starts: Vec<f64> = stretches.iter().map(|x| x["start"].as_f64().unwrap()).collect();
    // f = 1 Hz at the preset: the step asked at 30.4 s takes effect at 31 s
    assert_eq!(starts, [0.0, 20.0, 31.0], "{json}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "t,x,z,heading,v,omega1,theta_b");
    let deg = std::f64::consts::PI / 180.0;
    for line in lines {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let expected = if f[0] < 20.0 {
            10.0 * deg
        } else if f[0] < 31.0 {
            -10.0 * deg
        } else {
            5.0 * deg
        };
        assert!((f[6] - expected).abs() < 1e-15, "t = {}: theta_b {} (expected {expected})", f[0], f[6]);
    }
    std::fs::remove_file(&out).unwrap();
    for (file, flag, needles) in [
        ("t,theta_b\n0,0.1\n5,0.2\n5,0.3\n", None, vec!["s.csv:4", "column 1 (t)", "does not come after"]),
        ("t,thetab\n0,0.1\n", None, vec!["column 2 (thetab)", "not a parameter"]),
        ("t,theta_b\n0,7\n", None, vec!["s.csv:2", "column 2 (theta_b)", "range"]),
        ("t,theta_b\n-1,0.1\n", None, vec!["s.csv:2", "negative"]),
        ("t,theta_b\n0,0.1\n", Some("4:theta_b=nan"), vec!["--step", "theta_b"]),
        ("t,theta_b\n0,0.1\n", Some("0:theta_b=0.2"), vec!["--step", "already"]),
    ] {
        std::fs::write(&sched, file).unwrap();
        let mut extra = vec!["--schedule", s, "--out", o];
        if let Some(step) = flag {
            extra.extend(["--step", step]);
        }
        let args = with(&extra);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let e = run_err(&a);
        for n in needles {
            assert!(e.contains(n), "{file:?} {flag:?}: `{n}` not in {e}");
        }
        assert!(!out.exists(), "an output file was written by a refused run");
    }
}

#[test]
fn follow_steers_to_a_heading_and_refuses_bad_input_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    let o = out.to_str().unwrap();
    let body = ["follow", "--preset", "tan2010-exp", "--mass", "0.3", "--inertia", "1e-3"];
    let with = |extra: &[&str]| -> Vec<String> { body.iter().chain(extra).map(|s| s.to_string()).collect() };
    let args = with(&["--heading", "90", "--duration", "40", "--out", o, "--json"]);
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let json: serde_json::Value = serde_json::from_str(&run_ok(&a)).unwrap();
    let s = &json["summary"];
    assert!(s["settling_beats"].as_u64().unwrap() <= 20, "{json}");
    assert!(s["overshoot"].as_f64().unwrap() < 0.1, "{json}");
    assert_eq!(json["controller"]["designed"], true);
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().next().unwrap(), "t,x,z,heading,v,omega1,theta_b,reference");
    // the last heading is the target's
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert!((last[3] - std::f64::consts::FRAC_PI_2).abs() < 2f64.to_radians(), "{last:?}");
    std::fs::remove_file(&out).unwrap();
    let wp = dir.path().join("wp.csv");
    std::fs::write(&wp, "x,z\n0,2\n0,2.1\n").unwrap();
    let w = wp.to_str().unwrap();
    for (extra, needles) in [
        (vec!["--waypoints", w], vec!["--waypoints", "wp.csv:3", "column 1 (x)", "closer than the fish can turn"]),
        (vec!["--heading", "inf"], vec!["--heading", "finite"]),
        (vec!["--heading", "90", "--limits", "-2:1"], vec!["--limits", "range"]),
        (vec!["--heading", "90", "--actuate", "theta_x"], vec!["--actuate", "theta_x", "theta_b"]),
        (vec!["--circle", "0"], vec!["--circle", "non-zero"]),
        (vec!["--heading", "90", "--gains", "kp=-1"], vec!["--gains", "non-negative"]),
        (vec!["--heading", "90", "--map-set", "Cd=-1"], vec!["--map-set", "Cd"]),
        (vec!["--heading", "90", "--turn-rate", "0.1"], vec!["--heading", "--turn-rate"]),
        (vec!["--heading", "90", "--speed", "-0.1"], vec!["--speed", "positive"]),
        (vec!["--heading", "90", "--speed", "0.1", "--frequency-limits", "0:3"], vec!["--frequency-limits", "range"]),
        (vec!["--heading", "90", "--speed", "0.1", "--actuate", "f"], vec!["--speed", "both steer"]),
        (vec!["--heading", "90", "--map", "planar"], vec!["--map planar", "--body planar"]),
        (vec!["--heading", "90", "--map", "exact"], vec!["--map exact", "paper", "planar"]),
    ] {
        let mut e = extra.clone();
        e.extend(["--out", o]);
        let args = with(&e);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let err = run_err(&a);
        for n in needles {
            assert!(err.contains(n), "{extra:?}: `{n}` not in {err}");
        }
        assert!(!out.exists(), "{extra:?} left {o}");
    }
}

/// `fit --json` → `roots|sweep|design --uncertainty`: the fit's estimates are used,
/// each turn carries its bands, and a calibration for another model, or a
/// parameter both fitted and set, swept or designed, is refused before any work.
#[test]
fn uncertainty_from_a_fit_reaches_roots_sweep_and_design() {
    let dir = tempfile::tempdir().unwrap();
    let fit = dir.path().join("fit.json");
    let text = run_ok(&[
        "fit",
        "--preset",
        "tan2010-exp",
        "--data",
        "docs/calibration/turns.csv",
        "--free",
        "Cd,gamma",
        "--json",
    ]);
    std::fs::write(&fit, &text).unwrap();
    let f = fit.to_str().unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        (v["gait"].as_str(), v["preset"].as_str(), v["body"].as_str()),
        (Some("rigid"), Some("tan2010-exp"), Some("paper"))
    );
    let cd = v["fit"]["estimates"][0]["value"].as_f64().unwrap();

    let r: serde_json::Value =
        serde_json::from_str(&run_ok(&["roots", "--preset", "tan2010-exp", "--uncertainty", f, "--json"])).unwrap();
    assert_eq!(r["calibration"]["parameters"], serde_json::json!(["Cd", "gamma"]));
    assert_eq!(r["calibration"]["estimates"][0].as_f64(), Some(cd));
    // the turns are those at the estimates
    let at = run_ok(&[
        "roots",
        "--preset",
        "tan2010-exp",
        "--set",
        &format!("Cd={cd:e}"),
        "--set",
        &format!("gamma={:e}", v["fit"]["estimates"][1]["value"].as_f64().unwrap()),
        "--json",
    ]);
    let at: serde_json::Value = serde_json::from_str(&at).unwrap();
    let (t, t0) = (&r["roots"][0], &at["roots"][0]);
    assert_eq!(t["R"], t0["R"]);
    let band = &t["uncertainty"]["R"];
    let (se, lo, hi) = (band["se"].as_f64().unwrap(), band["lo"].as_f64().unwrap(), band["hi"].as_f64().unwrap());
    let radius = t["R"].as_f64().unwrap();
    assert!(se > 0.0 && se < 0.05 * radius.abs() && lo < radius && radius < hi, "{band}");
    assert!((hi - lo - 2.0 * 1.959963984540054 * se).abs() < 1e-12);
    let table = run_ok(&["roots", "--preset", "tan2010-exp", "--uncertainty", f]);
    assert!(table.contains("uncertainty from") && table.contains("95 % bands"), "{table}");
    let p = run_ok(&["roots", "--preset", "tan2010-exp", "--uncertainty", f, "--probability", "|R|<0.3", "--json"]);
    let p: serde_json::Value = serde_json::from_str(&p).unwrap();
    let chance = p["roots"][0]["uncertainty"]["probability"]["|R|<0.3"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&chance));
    let e = run_err(&["roots", "--preset", "tan2010-exp", "--uncertainty", f, "--probability", "|R|<abc"]);
    assert!(e.contains("--probability") && e.contains("not a number"), "{e}");
    let e = run_err(&["roots", "--preset", "tan2010-exp", "--probability", "|R|<0.3"]);
    assert!(e.contains("--uncertainty"), "{e}");

    let csv = run_ok(&["sweep", "--preset", "tan2010-exp", "--uncertainty", f, "--vary", "theta_b=10deg:30deg:10deg"]);
    let header = csv.lines().next().unwrap();
    assert!(header.ends_with(",se_R,R_lo,R_hi,se_T1,T1_lo,T1_hi"), "{header}");
    let cols: Vec<&str> = header.split(',').collect();
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let se_r: f64 = first[cols.iter().position(|c| *c == "se_R").unwrap()].parse().unwrap();
    assert!(se_r > 0.0);
    let svg = dir.path().join("band.svg");
    run_ok(&[
        "sweep",
        "--preset",
        "tan2010-exp",
        "--uncertainty",
        f,
        "--vary",
        "theta_b=10deg:30deg:1deg",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("95 % band"));

    let d = run_ok(&[
        "design",
        "--preset",
        "tan2010-exp",
        "--uncertainty",
        f,
        "--target",
        "R=-0.3",
        "--free",
        "theta_b",
        "--tolerance",
        "1%",
    ]);
    assert!(d.contains("P(R within ±3.000e-3) = "), "{d}");
    // two free parameters, one target: every point of every curve gets its probability
    let j = run_ok(&[
        "design",
        "--preset",
        "tan2010-exp",
        "--uncertainty",
        f,
        "--target",
        "T1=30",
        "--free",
        "theta_b,f",
        "--points",
        "32",
        "--json",
    ]);
    let j: serde_json::Value = serde_json::from_str(&j).unwrap();
    let (curves, chances) = (j["report"]["curves"].as_array().unwrap(), j["uncertainty"]["curves"].as_array().unwrap());
    assert!(!curves.is_empty() && curves.len() == chances.len());
    for (c, p) in curves.iter().zip(chances) {
        assert_eq!(c.as_array().unwrap().len(), p.as_array().unwrap().len());
        assert!(p.as_array().unwrap().iter().all(|x| x.as_f64().is_some_and(|x| (0.0..=1.0).contains(&x))));
    }

    // refusals, exit 2, each naming what is wrong
    let e = run_err(&["roots", "--preset", "tan2010-sim", "--uncertainty", f]);
    assert!(e.contains("--uncertainty") && e.contains("preset `tan2010-exp`"), "{e}");
    let e = run_err(&["roots", "--gait", "curvature", "--preset", "tan2010-exp", "--uncertainty", f]);
    assert!(e.contains("gait `rigid`"), "{e}");
    let e = run_err(&["roots", "--preset", "tan2010-exp", "--uncertainty", f, "--set", "Cd=0.3"]);
    assert!(e.contains("--set Cd=0.3") && e.contains("estimated in"), "{e}");
    let e = run_err(&["sweep", "--preset", "tan2010-exp", "--uncertainty", f, "--vary", "gamma=1e-4:2e-4:1e-4"]);
    assert!(e.contains("--vary") && e.contains("`gamma`"), "{e}");
    let e = run_err(&["design", "--preset", "tan2010-exp", "--uncertainty", f, "--target", "R=-0.3", "--free", "Cd"]);
    assert!(e.contains("--free") && e.contains("`Cd`"), "{e}");
    let e = run_err(&[
        "design",
        "--preset",
        "tan2010-exp",
        "--uncertainty",
        f,
        "--target",
        "R=-0.3",
        "--free",
        "theta_b",
        "--tolerance",
        "-1",
    ]);
    assert!(e.contains("--tolerance"), "{e}");
    let e = run_err(&["roots", "--uncertainty", dir.path().join("none.json").to_str().unwrap()]);
    assert!(e.contains("--uncertainty") && e.contains("none.json"), "{e}");
    // a fit without a covariance (as many values as free parameters, no sigmas)
    let mut no_cov = v.clone();
    no_cov["fit"]["covariance"] = serde_json::json!([[null, null], [null, null]]);
    std::fs::write(&fit, no_cov.to_string()).unwrap();
    let e = run_err(&["roots", "--preset", "tan2010-exp", "--uncertainty", f]);
    assert!(e.contains("`Cd` has no covariance entry"), "{e}");
}

/// The calibration the band figure uses (docs/figures/regenerate.sh) is what `fit --json`
/// writes today, byte for byte.
#[test]
fn the_documented_calibration_is_current() {
    let now = run_ok(&[
        "fit",
        "--preset",
        "tan2010-exp",
        "--data",
        "docs/calibration/few-turns.csv",
        "--free",
        "Cd,gamma",
        "--json",
    ]);
    let committed = std::fs::read_to_string("docs/calibration/few-turns-fit.json").unwrap();
    assert_eq!(now, committed, "run docs/figures/regenerate.sh");
}
