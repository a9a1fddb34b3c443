//! `fishturn-codegen`: regenerate `generated/` from `gaits/`.
//!
//! fishturn's build script runs this binary (a separate `cargo run` with its own
//! target directory) only when a gait file or the generator changed, so that a
//! build of an up-to-date tree neither compiles nor starts symbolica. The gaits
//! are generated one after another on this process's one thread (symbolica without
//! a licence key allows one symbolica thread per user at a time).
//!
//! ```text
//! fishturn-codegen --root DIR [--mtime UNIX_SECONDS]
//! ```
//!
//! **Every** gait `DIR/gaits/NAME.toml` (with `DIR/gaits/common.toml`) is generated,
//! in the order of the file names, whichever one changed: symbolica orders the terms
//! of an expression by when its symbols were first seen in the process, so one
//! canonical order of generation makes each file the same whichever gait triggered
//! the run (and the same as the regeneration test's, which generates them all in
//! that order). Generating all seven built-in gaits takes about a second. Each is
//! written to `DIR/generated/NAME.rs` and `DIR/generated/NAME.md`, each through a
//! temporary file and a rename, only if its text changed; `--mtime` sets the
//! written files' modification time (the build script passes a moment before it
//! started, so that cargo does not see the files as newer than its own run).
//! Errors (a bad gait file: file, line and problem) go to stderr, exit code 1.

#[path = "../../src/build_support.rs"]
mod build_support;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, SystemTime};

fn usage() -> String {
    "usage: fishturn-codegen --root DIR [--mtime UNIX_SECONDS]".to_string()
}

fn run() -> Result<(), String> {
    let mut root: Option<PathBuf> = None;
    let mut mtime: Option<SystemTime> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--root" => root = Some(args.next().ok_or_else(usage)?.into()),
            "--mtime" => {
                let s: f64 = args.next().ok_or_else(usage)?.parse().map_err(|_| usage())?;
                mtime = Some(SystemTime::UNIX_EPOCH + Duration::from_secs_f64(s));
            }
            _ => return Err(format!("unexpected argument `{a}`\n{}", usage())),
        }
    }
    let root = root.ok_or_else(usage)?;
    let files = build_support::gait_files(&root).map_err(|e| format!("{}: {e}", root.join("gaits").display()))?;
    let gaits: Vec<String> =
        files.iter().filter_map(|f| f.file_stem().and_then(|s| s.to_str()).map(str::to_string)).collect();
    // Keep symbolica's licence banner off stdout.
    std::env::set_var("SYMBOLICA_HIDE_BANNER", "1");
    for name in &gaits {
        let gait = root.join("gaits").join(format!("{name}.toml"));
        let hash = build_support::input_hash(&root, &gait).map_err(|e| format!("{}: {e}", gait.display()))?;
        let rel = format!("gaits/{name}.toml");
        let out =
            fishturn_codegen::generate(&root.join("gaits/common.toml"), &gait, &build_support::header(&rel, &hash))
                .map_err(|e| e.to_string())?;
        if out.gait.name != *name {
            return Err(format!("{rel}: gait name `{}` must equal the file name `{name}`", out.gait.name));
        }
        let dir = root.join("generated");
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        build_support::write_if_changed(&dir.join(format!("{name}.rs")), &out.rust, mtime)?;
        build_support::write_if_changed(&dir.join(format!("{name}.md")), &out.markdown, mtime)?;
        eprintln!("fishturn-codegen: generated {name}");
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
