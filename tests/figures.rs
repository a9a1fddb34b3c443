//! The figures the README and docs/ show are what their commands produce: every
//! `fishturn ...` line of `docs/figures/regenerate.sh` is run with its outputs
//! (the arguments of `--out` and `--plot` under `docs/`) moved to a scratch directory, and each file it
//! writes must equal the committed one byte for byte. A figure edited by hand, or
//! a change of the program that changes a figure, fails here until the script is
//! run again.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The argument lists of the script's `fishturn` lines: those of the quick tier,
/// or (`exhaustive`) those marked `# exhaustive tier`, which take minutes.
fn commands(exhaustive: bool) -> Vec<Vec<String>> {
    let script = std::fs::read_to_string(root().join("docs/figures/regenerate.sh")).unwrap();
    script
        .lines()
        .filter_map(|l| l.trim().strip_prefix("fishturn "))
        .filter(|rest| rest.contains("# exhaustive tier") == exhaustive)
        .map(|rest| rest.split('#').next().unwrap().split_whitespace().map(str::to_string).collect())
        .collect()
}

/// Every file under `dir` (a file itself, or a directory's files), relative to it.
fn files(dir: &Path) -> Vec<PathBuf> {
    if dir.is_file() {
        return vec![PathBuf::new()];
    }
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| p.strip_prefix(dir).unwrap().to_path_buf())
        .collect();
    out.sort();
    out
}

#[test]
fn every_figure_is_what_its_command_produces() {
    let compared = compare(commands(false));
    assert!(compared >= 10, "{compared} files compared");
}

#[test]
#[ignore = "exhaustive tier: the script's lines marked so (the free-swimming fin's study, minutes)"]
fn every_slow_figure_is_what_its_command_produces() {
    let compared = compare(commands(true));
    assert!(compared >= 3, "{compared} files compared");
}

/// Runs each command with its outputs in a scratch directory and compares every
/// file it writes with the committed one; the number compared.
fn compare(cmds: Vec<Vec<String>>) -> usize {
    assert!(!cmds.is_empty(), "docs/figures/regenerate.sh has no such fishturn lines");
    let scratch = tempfile::tempdir().unwrap();
    let mut compared = 0;
    for args in cmds {
        let mut outputs = Vec::new();
        // the outputs (the files after --out and --plot) go to the scratch directory;
        // inputs under docs/ (a waypoint file) are read where they are
        let moved: Vec<String> = args
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let output = i > 0 && matches!(args[i - 1].as_str(), "--out" | "--plot");
                if output && a.starts_with("docs/") {
                    let to = scratch.path().join(a);
                    std::fs::create_dir_all(to.parent().unwrap()).unwrap();
                    outputs.push((root().join(a), to.clone()));
                    to.display().to_string()
                } else {
                    a.clone()
                }
            })
            .collect();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_fishturn")).args(&moved).output().unwrap();
        assert!(out.status.success(), "fishturn {args:?}: {}", String::from_utf8_lossy(&out.stderr));
        for (committed, produced) in outputs {
            for rel in files(&produced) {
                let (a, b) = (committed.join(&rel), produced.join(&rel));
                let (a, b) = if rel.as_os_str().is_empty() { (committed.clone(), produced.clone()) } else { (a, b) };
                let want = std::fs::read(&a)
                    .unwrap_or_else(|e| panic!("{}: {e} (run docs/figures/regenerate.sh)", a.display()));
                assert!(
                    want == std::fs::read(&b).unwrap(),
                    "{} is not what `fishturn {}` produces: run docs/figures/regenerate.sh and commit",
                    a.display(),
                    args.join(" ")
                );
                compared += 1;
            }
        }
    }
    compared
}
