//! Tests that run symbolica. Symbolica without a licence key allows one
//! symbolica thread per user at a time, so this binary has no test harness:
//! `main` runs every check one after another on the main thread.
//!
//! * bootstrap (prost style): regenerating every gait reproduces the checked-in
//!   `generated/` files byte for byte, and generation is deterministic;
//! * bad gait files are refused with the file, the line and the problem.

#[path = "../../src/build_support.rs"]
mod build_support;

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace root").to_path_buf()
}

type Check = (&'static str, fn() -> Result<(), String>);

fn main() {
    std::env::set_var("SYMBOLICA_HIDE_BANNER", "1");
    let checks: &[Check] = &[
        ("generated_code_is_current", generated_code_is_current),
        ("generation_is_deterministic", generation_is_deterministic),
        ("bad_gait_files_are_refused_with_file_line_and_problem", bad_gait_files_are_refused),
    ];
    let mut failed = 0;
    for (name, check) in checks {
        match check() {
            Ok(()) => println!("test {name} ... ok"),
            Err(e) => {
                failed += 1;
                println!("test {name} ... FAILED\n{e}");
            }
        }
    }
    println!("\n{} passed, {failed} failed", checks.len() - failed);
    if failed > 0 {
        std::process::exit(1);
    }
}

fn generate(gait: &Path) -> Result<fishturn_codegen::Generated, String> {
    let root = root();
    let hash = build_support::input_hash(&root, gait).map_err(|e| e.to_string())?;
    let rel = gait.strip_prefix(&root).unwrap_or(gait).to_string_lossy().replace('\\', "/");
    fishturn_codegen::generate(&root.join("gaits/common.toml"), gait, &build_support::header(&rel, &hash))
        .map_err(|e| e.to_string())
}

fn generated_code_is_current() -> Result<(), String> {
    let root = root();
    let gaits = build_support::gait_files(&root).map_err(|e| e.to_string())?;
    if gaits.is_empty() {
        return Err("no gait files found".into());
    }
    for g in gaits {
        let out = generate(&g)?;
        let name = g.file_stem().unwrap().to_string_lossy().to_string();
        for (ext, text) in [("rs", &out.rust), ("md", &out.markdown)] {
            let path = root.join(format!("generated/{name}.{ext}"));
            let on_disk = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            if &on_disk != text {
                let _ = std::fs::write(std::env::temp_dir().join(format!("fishturn-expected-{name}.{ext}")), text);
                return Err(format!(
                    "{} is not what the generator produces from {}: run `cargo build` and commit generated/",
                    path.display(),
                    g.display()
                ));
            }
        }
    }
    Ok(())
}

fn generation_is_deterministic() -> Result<(), String> {
    let root = root();
    for g in build_support::gait_files(&root).map_err(|e| e.to_string())? {
        let (a, b) = (generate(&g)?, generate(&g)?);
        if a.rust != b.rust || a.markdown != b.markdown {
            return Err(format!("two generations of {} differ", g.display()));
        }
    }
    Ok(())
}

const GOOD: &str = r#"name = "probe"
description = "a test gait"

[[parameter]]
name = "L"
unit = "m"
default = 0.08
range = [0.001, 1.0]

[[parameter]]
name = "theta_b"
unit = "rad"
default = "10deg"
range = ["-60deg", "60deg"]

[time]
theta = "theta_b + sin(s)/10"

[centreline]
length = "L"
x = "a*sin(theta)"
z = "-c - a*cos(theta)"
"#;

fn bad_gait_files_are_refused() -> Result<(), String> {
    let root = root();
    let common = root.join("gaits/common.toml");
    let dir = std::env::temp_dir().join(format!("fishturn-codegen-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    // the good file generates
    let good = dir.join("probe.toml");
    std::fs::write(&good, GOOD).map_err(|e| e.to_string())?;
    fishturn_codegen::generate(&common, &good, &[]).map_err(|e| format!("the good probe gait failed: {e}"))?;
    // so does a tangent angle that is not affine in `a` (a nested tail), with the
    // phase inside the centreline and the sinc function
    let wave = GOOD.replace(
        "x = \"a*sin(theta)\"\nz = \"-c - a*cos(theta)\"",
        "tangent = \"theta + a^2*sin(s - 3*a)/L + a*sinc(a*theta_b)\"",
    );
    std::fs::write(&good, &wave).map_err(|e| e.to_string())?;
    let out =
        fishturn_codegen::generate(&common, &good, &[]).map_err(|e| format!("the nested probe gait failed: {e}"))?;
    if !out.rust.contains("const NESTED: bool = true;") {
        return Err("the nested probe gait was not generated as a nested tail".into());
    }

    let cases: &[(&str, String, &str, Option<usize>)] = &[
        ("syntax error", GOOD.replace("[time]", "[time"), "", Some(16)),
        (
            "unknown symbol",
            GOOD.replace("theta_b + sin(s)/10", "theta_b + beta*sin(s)"),
            "unknown symbol `beta`",
            Some(17),
        ),
        ("unknown function", GOOD.replace("sin(s)/10", "sinh(s)/10"), "unknown function `sinh`", Some(17)),
        ("unparsable expression", GOOD.replace("a*sin(theta)", "a*sin(theta"), "cannot parse", Some(21)),
        ("parameter without unit", GOOD.replacen("unit = \"m\"\n", "", 1), "has no `unit`", Some(5)),
        ("parameter without range", GOOD.replacen("range = [0.001, 1.0]\n", "", 1), "has no `range", Some(5)),
        ("default outside range", GOOD.replace("default = 0.08", "default = 2.0"), "outside its range", Some(7)),
        ("duplicate parameter", GOOD.replace("name = \"theta_b\"", "name = \"L\""), "declared twice", Some(11)),
        (
            "parameter clashing with a common one",
            GOOD.replace("name = \"theta_b\"", "name = \"rho\""),
            "declared twice",
            Some(11),
        ),
        ("reserved name", GOOD.replace("name = \"theta_b\"", "name = \"omega0\""), "reserved", Some(11)),
        ("decimal literal", GOOD.replace("sin(s)/10", "0.1*sin(s)"), "only integer and rational literals", Some(17)),
        (
            "centreline incomplete",
            GOOD.replace("z = \"-c - a*cos(theta)\"\n", ""),
            "needs `length` with either both `x` and `z`",
            Some(19),
        ),
        (
            "not periodic",
            GOOD.replace("theta_b + sin(s)/10", "theta_b + s/10"),
            "not periodic with period 2*pi",
            Some(17),
        ),
        (
            "wrong period",
            GOOD.replace("theta_b + sin(s)/10", "theta_b + sin(s/2)/10"),
            "not periodic with period 2*pi",
            Some(17),
        ),
        ("not inextensible", GOOD.replace("a*sin(theta)", "2*a*sin(theta)"), "not inextensible", Some(21)),
        (
            "name differs from the file (duplicate names)",
            GOOD.replace("name = \"probe\"", "name = \"rigid\""),
            "must equal the file name",
            Some(1),
        ),
        (
            "segments that do not join",
            GOOD.replace(
                "[centreline]\nlength = \"L\"\nx = \"a*sin(theta)\"\nz = \"-c - a*cos(theta)\"",
                "[[centreline.segment]]\nlength = \"L\"\nx = \"a*sin(theta)\"\nz = \"-c - a*cos(theta)\"\n\
                 [[centreline.segment]]\nlength = \"L\"\nx = \"a*sin(theta)\"\nz = \"-c - a*cos(theta)\"",
            ),
            "does not start where the previous one ends",
            Some(25),
        ),
        (
            "tangent not periodic in time",
            GOOD.replace("x = \"a*sin(theta)\"\nz = \"-c - a*cos(theta)\"", "tangent = \"theta + a*s\""),
            "not periodic with period 2*pi",
            Some(21),
        ),
        (
            "tangent dividing by a parameter that can be zero",
            GOOD.replace("x = \"a*sin(theta)\"\nz = \"-c - a*cos(theta)\"", "tangent = \"theta + a*sin(s)/theta_b\""),
            "division by `theta_b`, whose declared range",
            Some(21),
        ),
        (
            "tangent dividing by a",
            GOOD.replace("x = \"a*sin(theta)\"\nz = \"-c - a*cos(theta)\"", "tangent = \"theta + sin(a*s)/a\""),
            "division by `a`",
            Some(21),
        ),
        (
            "unknown function in the tangent",
            GOOD.replace("x = \"a*sin(theta)\"\nz = \"-c - a*cos(theta)\"", "tangent = \"theta + tanh(a)\""),
            "unknown function `tanh`",
            Some(21),
        ),
        (
            "parameter with the generator's prefix",
            GOOD.replace("name = \"theta_b\"", "name = \"tail_x\""),
            "reserved",
            Some(11),
        ),
        ("unknown key", GOOD.replace("[time]", "colour = \"red\"\n[time]"), "unknown field `colour`", Some(16)),
    ];
    let mut problems = Vec::new();
    for (what, text, needle, line) in cases {
        let path = dir.join("probe.toml");
        std::fs::write(&path, text).map_err(|e| e.to_string())?;
        match fishturn_codegen::generate(&common, &path, &[]) {
            Ok(_) => problems.push(format!("{what}: accepted")),
            Err(e) => {
                let msg = e.to_string();
                let want_loc = match line {
                    Some(l) => format!("{}:{l}:", path.display()),
                    None => format!("{}:", path.display()),
                };
                if !msg.starts_with(&want_loc) || !msg.contains(needle) {
                    problems
                        .push(format!("{what}: message `{msg}` should start with `{want_loc}` and contain `{needle}`"));
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}
