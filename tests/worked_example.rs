//! The worked examples of `docs/write-your-own-gait.md`, performed for real: in a
//! scratch copy of the repository, add `docs/examples/heave.toml` and
//! `docs/examples/anguilliform.toml` to `gaits/`, run `cargo build` (which
//! regenerates with symbolica — the only symbolica user in this test binary, on
//! the build script's one thread), and use the new gaits at once in `gaits`,
//! `coeffs`, `roots` and `sweep`.
//!
//! The scratch build has its own target directories (`target/worked-example/target`,
//! and `target/worked-example/codegen` for the generator it builds), kept between
//! runs: cargo's artifact names of a workspace's crates do not depend on where the
//! workspace is, so a scratch copy building into the repository's own target
//! directory would leave artifacts that the repository's next build takes for its
//! own — it did, once: a solver change went unnoticed by `cargo build` until a
//! `cargo clean`. Its binary is named `fishturn-worked-example` all the same.

use std::path::{Path, PathBuf};
use std::process::Command;

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let (src, dst) = (e.path(), to.join(e.file_name()));
        if e.file_type().unwrap().is_dir() {
            copy_tree(&src, &dst);
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}

fn run(bin: &Path, args: &[&str]) -> String {
    let out = Command::new(bin).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
#[ignore = "exhaustive tier (cargo test -- --include-ignored): a scratch build of the whole repository, ~3 min"]
fn the_documented_example_gait_builds_and_is_usable_at_once() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let work = root.join("target/worked-example");
    let copy = work.join("repo");
    let _ = std::fs::remove_dir_all(&copy);
    std::fs::create_dir_all(&copy).unwrap();
    for f in ["Cargo.lock", "build.rs"] {
        std::fs::copy(root.join(f), copy.join(f)).unwrap();
    }
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let bin_target = "[[bin]]\nname = \"fishturn\"\n";
    assert!(manifest.contains(bin_target), "Cargo.toml no longer declares the `fishturn` binary as expected");
    std::fs::write(
        copy.join("Cargo.toml"),
        manifest.replace(bin_target, "[[bin]]\nname = \"fishturn-worked-example\"\n"),
    )
    .unwrap();
    // the scratch build's own target directories (see the module documentation)
    let target = work.join("target");
    for d in [".cargo", "src", "codegen", "solver", "gaits", "generated", "assets", "benches", "tests", "examples"] {
        copy_tree(&root.join(d), &copy.join(d));
    }
    for gait in ["heave", "anguilliform"] {
        std::fs::copy(root.join(format!("docs/examples/{gait}.toml")), copy.join(format!("gaits/{gait}.toml")))
            .unwrap();
    }

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--offline", "--quiet", "--bin", "fishturn-worked-example"])
        .current_dir(&copy)
        .env("CARGO_TARGET_DIR", &target)
        .env("FISHTURN_CODEGEN_TARGET_DIR", work.join("codegen"))
        .env("SYMBOLICA_HIDE_BANNER", "1")
        .status()
        .unwrap();
    assert!(status.success(), "cargo build of the scratch copy failed");
    for ext in ["rs", "md"] {
        let text = std::fs::read_to_string(copy.join(format!("generated/heave.{ext}"))).unwrap();
        assert!(text.contains("input-hash: "), "generated/heave.{ext} has no header");
    }
    assert!(std::fs::read_to_string(copy.join("generated/mod.rs")).unwrap().contains("pub mod heave;"));

    let bin = target.join("debug/fishturn-worked-example");
    let gaits = run(&bin, &["gaits"]);
    assert!(gaits.contains("heave") && gaits.contains("h_0") && gaits.contains("psi"), "{gaits}");
    assert!(run(&bin, &["presets"]).contains("heave"));
    let json: serde_json::Value =
        serde_json::from_str(&run(&bin, &["coeffs", "--gait", "heave", "--set", "h_0=0.01", "--json"])).unwrap();
    assert_eq!(json["gait"], "heave");
    // two time functions: the rate-linear coefficients are computed, not dropped
    assert!(json["a"][3].as_f64().unwrap() != 0.0 || json["A"][3].as_f64().unwrap() != 0.0);
    // without heave it is the rigid tail
    let still: serde_json::Value =
        serde_json::from_str(&run(&bin, &["coeffs", "--gait", "heave", "--set", "h_0=0", "--json"])).unwrap();
    let rigid: serde_json::Value = serde_json::from_str(&run(&bin, &["coeffs", "--gait", "rigid", "--json"])).unwrap();
    for key in ["a", "A"] {
        for k in 0..6 {
            let (x, y) = (still[key][k].as_f64().unwrap(), rigid[key][k].as_f64().unwrap());
            assert!((x - y).abs() <= 1e-15 * (1.0 + y.abs()), "{key}{k}: {x} vs {y}");
        }
    }
    let roots = run(&bin, &["roots", "--gait", "heave", "--set", "psi=0deg"]);
    assert!(roots.contains("omega1"));
    let csv = run(&bin, &["sweep", "--gait", "heave", "--vary", "h_0=0:0.02:0.005"]);
    assert!(csv.starts_with("h_0,branch,") && csv.lines().count() > 5, "{csv}");

    // a tangent angle of any form (a nested tail), its wave given by two time
    // functions: with a uniform amplitude (g = 0) it is the built-in carangiform
    // gait, which writes the same wave with the phase inside the centreline
    let nested = std::fs::read_to_string(copy.join("generated/anguilliform.md")).unwrap();
    assert!(nested.contains("\\int_0^a \\sin\\varphi"), "the nested integrals are published as integrals");
    let coeffs = |args: &[&str]| -> serde_json::Value { serde_json::from_str(&run(&bin, args)).unwrap() };
    let body = ["--set", "theta_b=15deg", "--set", "k=60", "--set", "L=0.1"];
    let mut a = vec!["coeffs", "--gait", "anguilliform", "--set", "alpha=12deg", "--set", "g=0", "--json"];
    a.extend(body);
    let mut c = vec!["coeffs", "--gait", "carangiform", "--set", "alpha_b=12deg", "--set", "alpha_t=0", "--json"];
    c.extend(body);
    let (a, c) = (coeffs(&a), coeffs(&c));
    for key in ["a", "A"] {
        let scale = (0..6).map(|k| c[key][k].as_f64().unwrap().abs()).fold(0.0, f64::max);
        for k in 0..6 {
            let (x, y) = (a[key][k].as_f64().unwrap(), c[key][k].as_f64().unwrap());
            assert!((x - y).abs() <= 1e-13 * scale, "{key}{k}: anguilliform {x} vs carangiform {y}");
        }
    }
    let roots = run(&bin, &["roots", "--gait", "anguilliform", "--json"]);
    assert!(roots.contains("\"certified\":true"), "{roots}");
}
