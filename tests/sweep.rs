//! `fishturn sweep` and `fishturn paper` as a user runs them.

use assert_cmd::Command;

fn fishturn() -> Command {
    Command::cargo_bin("fishturn").unwrap()
}

fn ok(args: &[&str]) -> String {
    let out = fishturn().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn tmpdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("fishturn-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn parallel_sweep_equals_serial_byte_for_byte() {
    let args = ["sweep", "--preset", "tan2010-exp", "--vary", "theta_b=0deg:40deg:0.25deg"];
    let one = ok(&[&args[..], &["--threads", "1"]].concat());
    let two = ok(&[&args[..], &["--threads", "2"]].concat());
    let many = ok(&[&args[..], &["--threads", "7"]].concat());
    assert!(one.lines().count() > 400);
    assert_eq!(one, two);
    assert_eq!(one, many);
}

#[test]
fn sweep_rows_agree_with_roots_at_the_same_point() {
    let csv = ok(&["sweep", "--vary", "theta_b=10deg:30deg:10deg", "--set", "f=1.5"]);
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "theta_b,branch,omega1,v,R,T1,physical,direction,stability,residual,certified,beat_ratio,valid,event"
    );
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(String::from).collect()).collect();
    for deg in [10, 20, 30] {
        let x = (deg as f64).to_radians();
        let json: serde_json::Value =
            serde_json::from_str(&ok(&["roots", "--json", "--set", "f=1.5", "--set", &format!("theta_b={deg}deg")]))
                .unwrap();
        let roots = json["roots"].as_array().unwrap();
        let at: Vec<&Vec<String>> = rows.iter().filter(|r| (r[0].parse::<f64>().unwrap() - x).abs() < 1e-12).collect();
        assert_eq!(at.len(), roots.len(), "bias {deg}°");
        assert_eq!(json["certified"], true);
        assert!(at.iter().all(|row| row[10] == "true"), "bias {deg}°: {at:?}");
        for r in roots {
            let w = r["omega1"].as_f64().unwrap();
            assert!(
                at.iter().any(|row| row[2].parse::<f64>().unwrap() == w),
                "omega1 {w} at {deg}° missing from the sweep"
            );
        }
    }
}

#[test]
fn jsonl_and_grid_output() {
    let text = ok(&["sweep", "--vary", "theta_b=10deg:20deg:5deg", "--vary", "f=1:2:0.5", "--format", "jsonl"]);
    let mut points = std::collections::BTreeSet::new();
    for l in text.lines() {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        for k in [
            "theta_b",
            "f",
            "branch",
            "omega1",
            "v",
            "R",
            "T1",
            "physical",
            "direction",
            "stability",
            "residual",
            "event",
        ] {
            assert!(v.get(k).is_some(), "{k} missing in {l}");
        }
        points.insert((v["theta_b"].as_f64().unwrap().to_bits(), v["f"].as_f64().unwrap().to_bits()));
    }
    assert_eq!(points.len(), 9, "a 3 x 3 grid");
}

#[test]
fn out_and_plot_files_are_written() {
    let d = tmpdir("sweep-out");
    let csv = d.join("fig.csv");
    let svg = d.join("fig.svg");
    let png = d.join("fig.png");
    ok(&[
        "sweep",
        "--vary",
        "theta_b=0deg:40deg:2deg",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    ok(&[
        "sweep",
        "--vary",
        "theta_b=0deg:40deg:2deg",
        "--out",
        d.join("fig.jsonl").to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(std::fs::read_to_string(&csv).unwrap().starts_with("theta_b,branch"));
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("<svg") && s.contains("turning radius") && s.contains("theta_b [deg]"));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let j = std::fs::read_to_string(d.join("fig.jsonl")).unwrap();
    assert!(serde_json::from_str::<serde_json::Value>(j.lines().next().unwrap()).is_ok());
    // nothing else (no temporary files) is left behind
    let mut names: Vec<String> =
        std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
    names.sort();
    assert_eq!(names, ["fig.csv", "fig.jsonl", "fig.png", "fig.svg"]);
}

#[test]
fn bad_sweeps_exit_2_and_create_no_file() {
    let d = tmpdir("sweep-bad");
    let out = d.join("out.csv");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--vary", "theta_b=0deg:40deg"], "START:STOP:STEP"),
        (vec!["--vary", "theta_b=0:1:0"], "step must be positive"),
        (vec!["--vary", "theta_b=1:0:0.1"], "below START"),
        (vec!["--vary", "theta_b=0:nan:0.1"], "finite"),
        (vec!["--vary", "theta_b=0deg:90deg:1deg"], "outside its range"),
        (vec!["--vary", "f=0:2:0.5"], "outside its range"),
        (vec!["--vary", "L=-1:1:0.5"], "outside its range"),
        (vec!["--vary", "beta=0:1:0.1"], "unknown parameter"),
        (vec!["--vary", "theta_b=0:0.5:0.1", "--plot", "fig.pdf"], ".svg or .png"),
        (vec!["--vary", "theta_b=0:0.5:0.1", "--vary", "f=1:2:0.5", "--plot", "fig.svg"], "1-D sweeps"),
        (vec!["--vary", "theta_b=0:0.5:0.1", "--threads", "0"], "--threads"),
        (vec!["--gait", "eel", "--vary", "theta_b=0:0.5:0.1"], "curvature, fin, harmonic, rigid"),
    ] {
        let mut full = vec!["sweep", "--out", o];
        full.extend(args.iter().copied());
        let res = fishturn().args(&full).output().unwrap();
        let err = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(2), "{full:?}: {err}");
        assert!(err.contains(needle), "{full:?}: `{err}` should mention `{needle}`");
        assert!(std::fs::read_dir(&d).unwrap().next().is_none(), "{full:?} left a file behind");
    }
    // an unwritable output directory is an error too, and leaves nothing
    let res = fishturn()
        .args(["sweep", "--vary", "theta_b=0:0.5:0.1", "--out", d.join("missing/dir/out.csv").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!res.status.success());
    assert!(String::from_utf8_lossy(&res.stderr).contains("--out"));
}

/// On the committed `docs/paper`, which `tests/figures.rs` regenerates byte for byte
/// with `fishturn paper` (running the studies once in the quick tier, not twice).
#[test]
fn paper_writes_every_promised_file_and_fig4_radius_decreases() {
    let d = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/paper");
    let summary = std::fs::read_to_string(d.join("summary.md")).unwrap();
    for f in [
        "fig4",
        "fig5",
        "fig8",
        "fig9",
        "comparison",
        "averaging",
        "planar_fig4",
        "planar_fig8",
        "fin_fig11",
        "fin_fig12",
        "fin_fig13",
        "fin_map",
    ] {
        let csv = std::fs::read_to_string(d.join(format!("{f}.csv"))).unwrap();
        assert!(csv.lines().count() > 10, "{f}.csv");
        let svg = std::fs::read_to_string(d.join(format!("{f}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{f}.svg");
    }
    let svg = std::fs::read_to_string(d.join("fin_map_periodic.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("periodic turn"), "fin_map_periodic.svg");
    assert!(summary.contains("In the exact periodic turn of the planar body"), "{summary}");
    assert!(summary.contains("Fig. 4") && summary.contains("differs from the paper"));
    assert!(summary.contains("(i) At 2 Hz") && summary.contains("(iii) The maximum curvature"), "{summary}");
    // the spinning forward branch of the robot's tail is named as outside the model
    assert!(summary.contains("Outside the averaged model: forward branch"), "{summary}");
    // the averaging study: simulated cycle means a few percent from the averaged roots
    assert!(summary.contains("Averaging study") && summary.contains("every run settled"), "{summary}");
    let avg = std::fs::read_to_string(d.join("averaging.csv")).unwrap();
    let mut n = 0;
    for l in avg.lines().skip(1) {
        let c: Vec<f64> = l.split(',').take(9).map(|x| x.parse().unwrap()).collect();
        assert_eq!(c[5], (c[3] - c[1]) / c[1], "{l}");
        assert_eq!(c[6], (c[4] - c[2]) / c[2], "{l}");
        assert!(c[6].abs() > 1e-3 && c[6].abs() < 0.3, "{l}");
        n += 1;
    }
    assert_eq!(n, 20);
    // the planar studies: the paper's columns equal the paper's own turns, and the
    // planar body drifts outwards (β of the sign of ω1, here θb > 0 turns clockwise)
    assert!(
        summary.contains("Fig. 4 with the free planar body") && summary.contains("Fig. 8 with the free planar body")
    );
    let g = fishturn::gait::find("rigid").unwrap();
    for (f, preset) in [("planar_fig4", "tan2010-sim"), ("planar_fig8", "tan2010-exp")] {
        let csv = std::fs::read_to_string(d.join(format!("{f}.csv"))).unwrap();
        assert_eq!(
            csv.lines().next().unwrap(),
            "theta_b,R_paper,T1_paper,R_planar,T1_planar,u_planar,beta_planar,v_planar"
        );
        let mut with_beta = 0;
        for l in csv.lines().skip(1) {
            let c: Vec<&str> = l.split(',').collect();
            let theta: f64 = c[0].parse().unwrap();
            let mut v = g.preset(preset).unwrap();
            v[g.index("theta_b").unwrap()] = theta;
            let root = fishturn::turns::gait_turns(g, &v).unwrap().roots.into_iter().find(|t| t.settles()).unwrap();
            assert_eq!(c[1].parse::<f64>().unwrap(), root.radius.unwrap(), "{f}: {l}");
            if !c[6].is_empty() {
                let (beta, r): (f64, f64) = (c[6].parse().unwrap(), c[3].parse().unwrap());
                assert!(beta * r > 0.0, "{f}: {l}");
                with_beta += 1;
            }
        }
        assert!(with_beta >= 70, "{f}: {with_beta}");
    }
    // Fig. 4: the forward-swimming branch's |R| decreases with the bias
    let csv = std::fs::read_to_string(d.join("fig4.csv")).unwrap();
    let mut forward: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|c| c[6] == "true" && !c[4].is_empty())
        .map(|c| (c[0].parse().unwrap(), c[4].parse::<f64>().unwrap().abs()))
        .collect();
    forward.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(forward.len() >= 70);
    assert!(forward.windows(2).all(|w| w[1].1 < w[0].1), "|R| must decrease with the bias");
}

#[test]
fn grid_lines_keep_the_branch_ids_of_the_line_before() {
    // two roots at every point of this grid (no folds): the forward-swimming turn must
    // carry one id over every line of the second parameter, the backward one another
    let text = ok(&["sweep", "--vary", "theta_b=10deg:30deg:5deg", "--vary", "f=1:2:0.25"]);
    let mut ids: std::collections::BTreeMap<bool, std::collections::BTreeSet<String>> = Default::default();
    let mut lines = 0;
    for l in text.lines().skip(1) {
        let r: Vec<&str> = l.split(',').collect();
        ids.entry(r[7] == "true").or_default().insert(r[2].to_string());
        lines += 1;
    }
    assert_eq!(lines, 5 * 5 * 2, "{text}");
    assert_eq!(ids.len(), 2, "{text}");
    for (physical, set) in &ids {
        assert_eq!(set.len(), 1, "physical={physical}: ids {set:?} across the grid\n{text}");
    }
}

/// The CSV's floats are shortest round-trip forms: parsing a field gives exactly
/// the f64 the library computed, for every column, at irregular points of every
/// gait (the grid's steps are not round numbers).
#[test]
fn csv_values_parse_back_to_the_library_values() {
    use fishturn::sweep::{self, Collected};
    for g in fishturn::gait::gaits() {
        let p = g.parameters.iter().find(|p| p.name.ends_with("_b")).unwrap();
        let (lo, hi) = if p.unit == "rad" { (-0.61, 0.67) } else { (-13.3, 17.9) };
        let step = (hi - lo) / 37.3;
        let vary = format!("{}={lo}:{hi}:{step}", p.name);
        let text =
            ok(&["sweep", "--gait", g.name, "--preset", "tan2010-exp", "--vary", &vary, "--vary", "f=0.7:2.9:0.37"]);
        let base = g.preset("tan2010-exp").unwrap();
        let varies = [
            sweep::parse_vary(&fishturn::Model::paper(g), &vary).unwrap(),
            sweep::parse_vary(&fishturn::Model::paper(g), "f=0.7:2.9:0.37").unwrap(),
        ];
        let mut c = Collected::default();
        sweep::run(&fishturn::Model::paper(g), &base, &varies, &mut c).unwrap();
        let lines: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(lines.len(), c.rows.len(), "{}", g.name);
        let opt = |s: &str| (!s.is_empty()).then(|| s.parse::<f64>().unwrap());
        for (l, r) in lines.iter().zip(&c.rows) {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f[0].parse::<f64>().unwrap(), r.x, "{l}");
            assert_eq!(f[1].parse::<f64>().unwrap(), r.y.unwrap(), "{l}");
            assert_eq!(f[2].parse::<usize>().unwrap(), r.branch, "{l}");
            assert_eq!(f[3].parse::<f64>().unwrap(), r.turn.omega1, "{l}");
            assert_eq!(f[4].parse::<f64>().unwrap(), r.turn.v, "{l}");
            assert_eq!(opt(f[5]), r.turn.radius, "{l}");
            assert_eq!(opt(f[6]), r.turn.period, "{l}");
            assert_eq!(f[10].parse::<f64>().unwrap(), r.turn.residual, "{l}");
            assert_eq!(opt(f[12]), r.turn.beat_ratio, "{l}");
        }
    }
}
