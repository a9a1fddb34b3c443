//! The exact steady turns from the command line: `roots --periodic` (its JSON and
//! table), the note under an averaged table, `sweep --periodic` along a branch
//! against `roots --periodic` point by point, `simulate`'s comparison, and bad
//! input refused before any work (exit 2, naming the flag, no partial file).

use assert_cmd::Command;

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

const BODY: [&str; 4] = ["--mass", "0.3", "--inertia", "1e-3"];

/// Every averaged root carries `periodic` with the documented fields, or `null`
/// beside a reason and the λ reached; the table shows the same turns.
#[test]
fn roots_periodic_json_and_table() {
    let mut args = vec!["roots", "--preset", "tan2010-exp", "--periodic", "--json"];
    args.extend(BODY);
    let v: serde_json::Value = serde_json::from_str(&run_ok(&args)).unwrap();
    assert_eq!(v["periodic_setup"]["M"], 0.3);
    assert_eq!(v["periodic_setup"]["drag"], "square");
    let roots = v["roots"].as_array().unwrap();
    assert_eq!(roots.len(), 4);
    for (i, r) in roots.iter().enumerate() {
        let p = &r["periodic"];
        assert!(p.is_object(), "root {i}: {}", r["periodic_reason"]);
        for key in [
            "omega1",
            "v",
            "R",
            "T1",
            "multipliers",
            "stability",
            "averaged_stability",
            "root",
            "pp_omega1",
            "pp_v",
            "start",
            "residual",
            "map_error",
        ] {
            assert!(p.get(key).is_some(), "root {i}: missing {key}");
        }
        assert_eq!(p["root"], i);
        assert_eq!(p["averaged_stability"], r["stability"]);
        assert!(p["map_error"].as_f64().unwrap() <= 1e-10);
        assert!(r["periodic_reason"].is_null());
        // a forward turn's periodic turn is a few percent off its averaged root, no more
        let (a, b) = (r["omega1"].as_f64().unwrap(), p["omega1"].as_f64().unwrap());
        assert!((b - a).abs() < 0.1 * a.abs() && (b - a).abs() > 1e-4 * a.abs(), "root {i}: {a} vs {b}");
    }
    // the table: the averaged one, then one line per root with the periodic turn
    let mut args = vec!["roots", "--preset", "tan2010-exp", "--periodic"];
    args.extend(BODY);
    let table = run_ok(&args);
    assert!(table.contains("periodic turns of the time-domain model (M = 0.3 kg, J = 0.001 kg·m²"), "{table}");
    let first = format!("{:.6e}", roots[0]["periodic"]["omega1"].as_f64().unwrap());
    assert!(table.contains(&first), "{first} not in {table}");
}

/// A root whose branch folds is `null` with the fold's λ in the JSON and a line
/// saying so in the table.
#[test]
fn a_fold_is_reported_in_json_and_table() {
    let light = ["--mass", "0.001", "--inertia", "3.333e-6"];
    let mut args = vec!["roots", "--preset", "tan2010-exp", "--periodic", "--json"];
    args.extend(light);
    let v: serde_json::Value = serde_json::from_str(&run_ok(&args)).unwrap();
    let r = &v["roots"][0];
    assert!(r["periodic"].is_null());
    assert!(r["periodic_reason"].as_str().unwrap().starts_with("fold at lambda = 0.43"), "{}", r["periodic_reason"]);
    let l = r["periodic_lambda"].as_f64().unwrap();
    assert!(l > 0.43 && l < 0.44);
    let mut args = vec!["roots", "--preset", "tan2010-exp", "--periodic"];
    args.extend(light);
    assert!(run_ok(&args).contains("fold at lambda = 0.43"));
}

/// Without `--periodic` the averaged table gets one note when the body is known and
/// the turn it settles into differs by more than 1 %: the planar body always, the
/// paper's with `--mass`/`--inertia`; none without a body, and none in JSON.
#[test]
fn the_note_under_an_averaged_table() {
    let planar = run_ok(&["roots", "--body", "planar"]);
    let note: Vec<&str> = planar.lines().filter(|l| l.starts_with("note: at this body's inertia")).collect();
    assert_eq!(note.len(), 1, "{planar}");
    assert!(note[0].contains("root 0") && note[0].contains("-54.688 %"), "{}", note[0]);
    let mut args = vec!["roots"];
    args.extend(BODY);
    assert!(run_ok(&args).contains("note: at this body's inertia"));
    assert!(!run_ok(&["roots"]).contains("inertia"));
    assert!(!run_ok(&["roots", "--body", "planar", "--json"]).contains("periodic"));
    // a heavy body: within 1 %, no note
    assert!(!run_ok(&["roots", "--mass", "300", "--inertia", "1"]).contains("note: at this body's inertia"));
}

/// `sweep --periodic` continues each branch along the swept parameter: its rows
/// equal `roots --periodic` at the same points (the λ continuation from each root)
/// to the beat map's accuracy, planar body included.
#[test]
fn a_periodic_sweep_agrees_with_roots_point_by_point() {
    for body in ["paper", "planar"] {
        let mut sweep = vec!["sweep", "--body", body, "--vary", "theta_b=10deg:30deg:5deg", "--periodic"];
        let mut roots_base = vec!["roots", "--body", body, "--periodic", "--json"];
        if body == "paper" {
            sweep.extend(BODY);
            roots_base.extend(BODY);
        }
        let csv = run_ok(&sweep);
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(String::from).collect()).collect();
        let mut compared = 0;
        for deg in [10, 20, 30] {
            let set = format!("theta_b={deg}deg");
            let mut args = roots_base.clone();
            args.extend(["--set", set.as_str()]);
            let v: serde_json::Value = serde_json::from_str(&run_ok(&args)).unwrap();
            let x = (deg as f64).to_radians();
            for r in v["roots"].as_array().unwrap() {
                let Some(p) = r["periodic"].as_object() else { continue };
                let w = r["omega1"].as_f64().unwrap();
                let row = rows
                    .iter()
                    .find(|row| {
                        (row[0].parse::<f64>().unwrap() - x).abs() < 1e-12
                            && (row[col("omega1")].parse::<f64>().unwrap() - w).abs() <= 1e-12 * w.abs()
                    })
                    .unwrap_or_else(|| panic!("{body}: no sweep row at {deg} deg for omega1 {w}"));
                let got: f64 = row[col("periodic_omega1")].parse().unwrap();
                let want = p["omega1"].as_f64().unwrap();
                assert!((got - want).abs() <= 1e-8 * want.abs(), "{body} {deg} deg: {got} vs {want}");
                assert_eq!(row[col("periodic_stability")], p["stability"].as_str().unwrap());
                compared += 1;
            }
        }
        assert!(compared >= 4, "{body}: {compared} turns compared");
    }
}

/// `simulate` compares its cycle means with the periodic turn of the nearest root:
/// a settled run agrees with it to the accuracy of both (here 1e-7), in the table
/// and in JSON; with the planar body its note no longer says the averaged model has
/// no sideslip.
#[test]
fn simulate_compares_with_the_periodic_turn() {
    let text = run_ok(&[
        "simulate",
        "--mass",
        "0.3",
        "--inertia",
        "1e-3",
        "--initial",
        "root=0",
        "--duration",
        "1000",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let s = &v["summary"];
    let (sim, exact) = (s["mean_omega1"].as_f64().unwrap(), s["periodic"]["omega1"].as_f64().unwrap());
    assert!((sim - exact).abs() <= 1e-7 * exact.abs(), "{sim} vs {exact}");
    let table = run_ok(&["simulate", "--body", "planar", "--initial", "root=0", "--duration", "100"]);
    assert!(table.contains("periodic turn") && !table.contains("the averaged model has no sideslip"), "{table}");
}

/// Bad input: exit 2 before any work, naming the flag and what was expected.
#[test]
fn bad_periodic_input_is_refused() {
    for (args, words) in [
        (vec!["roots", "--periodic"], vec!["--periodic", "--mass", "--inertia"]),
        (vec!["roots", "--periodic", "--mass", "0.3"], vec!["--inertia"]),
        (vec!["roots", "--periodic", "--mass", "-1", "--inertia", "1e-3"], vec!["--mass", "positive"]),
        (vec!["roots", "--periodic", "--mass", "0.3", "--inertia", "0"], vec!["--inertia", "positive"]),
        (vec!["roots", "--periodic", "--mass", "nan", "--inertia", "1e-3"], vec!["--mass"]),
        (
            vec!["roots", "--body", "planar", "--periodic", "--mass", "0.3", "--inertia", "1e-3"],
            vec!["--body planar", "M"],
        ),
        (vec!["roots", "--drag", "abs"], vec!["--drag", "--periodic"]),
        (vec!["roots", "--periodic-accuracy", "1e-8"], vec!["--periodic-accuracy", "--periodic"]),
        (
            vec!["roots", "--periodic", "--mass", "0.3", "--inertia", "1e-3", "--periodic-accuracy", "1e-20"],
            vec!["--periodic-accuracy", "accuracy"],
        ),
        (vec!["roots", "--body", "planar", "--periodic", "--drag", "abs"], vec!["--drag", "planar"]),
        (vec!["sweep", "--vary", "theta_b=0:0.4:0.2", "--mass", "0.3", "--inertia", "1e-3"], vec!["--periodic"]),
        (vec!["sweep", "--vary", "theta_b=0:0.4:0.2", "--periodic"], vec!["--mass"]),
        (vec!["design", "--target", "R=-0.3", "--free", "theta_b", "--periodic"], vec!["--mass"]),
        (vec!["fit", "--data", "docs/calibration/turns.csv", "--free", "Cd", "--periodic"], vec!["--mass"]),
    ] {
        let e = run_err(&args);
        for w in words {
            assert!(e.contains(w), "{args:?}: `{w}` not in {e}");
        }
    }
    // no partial output file
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let out_s = out.to_str().unwrap();
    run_err(&["sweep", "--vary", "theta_b=0:0.4:0.2", "--periodic", "--out", out_s]);
    assert!(!out.exists());
}
