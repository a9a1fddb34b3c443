//! The worked calibration of `docs/calibration.md` is real and current: its
//! synthetic data are regenerated here (seeded) and must equal the checked-in
//! files, and every command output quoted in the document must be what the
//! commands print now. `FISHTURN_BLESS=1 cargo test --test calibration`
//! rewrites the data files and prints the outputs to paste.

#[path = "support/random.rs"]
mod random;
use random::gauss;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use fishturn::gait;
use fishturn::simulate::{simulate, Body, Drag, Options, DEFAULT_TOLERANCE};
use fishturn::turns::gait_turns;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/calibration")
}

/// The "robot" of the example: the tan2010-exp rigid tail with Cd = 0.2 and
/// γ = 4e-4 (the values the calibration must find).
fn truth() -> Vec<f64> {
    let g = gait::find("rigid").unwrap();
    let mut v = g.preset("tan2010-exp").unwrap();
    v[g.index("Cd").unwrap()] = 0.2;
    v[g.index("gamma").unwrap()] = 4e-4;
    v
}

/// A tracked run: 120 s of the time-domain model from rest at 20° bias (body
/// 0.3 kg, 1e-3 kg·m²), sampled at 10 Hz, with 2 mm of tracking noise.
fn run_csv() -> String {
    let g = gait::find("rigid").unwrap();
    let mut v = truth();
    v[g.index("theta_b").unwrap()] = 20f64.to_radians();
    let opts = Options {
        body: Body { mass: 0.3, inertia: 1e-3 },
        initial: (0.0, 0.0),
        duration: 120.0,
        sample: 0.1,
        drag: Drag::Abs,
        tolerance: DEFAULT_TOLERANCE,
        sideslip: None,
    };
    let sim = simulate(g, &v, &opts).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut s = String::from("# synthetic: fishturn simulate (tan2010-exp, Cd=0.2, gamma=4e-4, theta_b=20deg, M=0.3 kg, J=1e-3 kg m^2) + 2 mm noise\nt,x,y\n");
    for p in &sim.samples {
        s.push_str(&format!("{:.1},{:.5},{:.5}\n", p.t, p.x + 2e-3 * gauss(&mut rng), p.z + 2e-3 * gauss(&mut rng)));
    }
    s
}

/// Twelve experiments: R and T1 of the averaged model at the truth, bias 10°…35°
/// at 1.5 and 2 Hz, with 2 % noise and the stated sigmas.
fn turns_csv() -> String {
    let g = gait::find("rigid").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut s = String::from(
        "# synthetic: fishturn roots (tan2010-exp, Cd=0.2, gamma=4e-4) + 2 % noise\ntheta_b,f,R,sigma_R,T1,sigma_T1\n",
    );
    for deg in [10, 15, 20, 25, 30, 35] {
        for f in [1.5, 2.0] {
            let mut v = truth();
            v[g.index("theta_b").unwrap()] = (deg as f64).to_radians();
            v[g.index("f").unwrap()] = f;
            let t = gait_turns(g, &v).unwrap().roots[0];
            let (r, t1) = (t.radius.unwrap(), t.period.unwrap());
            let (mr, mt) = (r * (1.0 + 0.02 * gauss(&mut rng)), t1 * (1.0 + 0.02 * gauss(&mut rng)));
            s.push_str(&format!("{deg}deg,{f},{mr:.5},{:.5},{mt:.4},{:.4}\n", 0.02 * r.abs(), 0.02 * t1));
        }
    }
    s
}

fn run(args: &[&str]) -> String {
    let out =
        Command::cargo_bin("fishturn").unwrap().current_dir(env!("CARGO_MANIFEST_DIR")).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_worked_calibration_is_current() {
    let bless = std::env::var_os("FISHTURN_BLESS").is_some();
    for (name, text) in [("run.csv", run_csv()), ("turns.csv", turns_csv())] {
        let path = dir().join(name);
        if bless {
            std::fs::write(&path, &text).unwrap();
        }
        let have = std::fs::read_to_string(&path).unwrap();
        assert_eq!(have, text, "docs/calibration/{name} is not what the generator makes: FISHTURN_BLESS=1 to rewrite");
    }
    let commands: [&[&str]; 3] = [
        &["track", "--data", "docs/calibration/run.csv", "--skip", "60"],
        &["fit", "--preset", "tan2010-exp", "--data", "docs/calibration/turns.csv", "--free", "Cd,gamma"],
        &[
            "design",
            "--preset",
            "tan2010-exp",
            "--set",
            "Cd=0.2014",
            "--set",
            "gamma=3.984e-4",
            "--target",
            "R=-0.25",
            "--free",
            "theta_b",
        ],
    ];
    if bless {
        let fig = ["--plot", "docs/calibration/fit.svg"];
        run(&[commands[1], &fig].concat());
    }
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/calibration.md")).unwrap();
    for args in commands {
        let out = run(args);
        if bless {
            println!("$ fishturn {}\n{out}", args.join(" "));
        }
        let quoted = format!("$ fishturn {}\n{out}", args.join(" "));
        assert!(bless || doc.contains(&quoted), "docs/calibration.md does not quote the current output of\n{quoted}");
    }
}
