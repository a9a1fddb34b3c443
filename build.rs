//! Keeps `generated/` in step with `gaits/`: a gait whose recorded input hash
//! differs from the current one is regenerated (this is the only time symbolica
//! runs); an up-to-date tree builds without starting symbolica.

#[path = "src/build_support.rs"]
mod build_support;

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

fn fail(msg: &str) -> ! {
    // cargo shows build-script stderr on failure
    eprintln!("error: {msg}");
    std::process::exit(1);
}

/// Write `text` to `path` through a temporary file and a rename, if it differs.
///
/// The new file's modification time is set to `before` (a moment before this
/// build script started): cargo re-runs a build script when a path it watches is
/// newer than its last run, and the generated files are watched (so that a
/// hand-edited or checked-out file is re-checked), which would otherwise make the
/// build after a regeneration run this script and recompile the library a second time.
fn write_if_changed(path: &Path, text: &str, before: SystemTime) {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return;
    }
    let tmp = path.with_extension("tmp~");
    std::fs::write(&tmp, text).unwrap_or_else(|e| fail(&format!("{}: {e}", tmp.display())));
    // best effort: if the time cannot be set, the only cost is one more rebuild
    let _ = std::fs::File::options().write(true).open(&tmp).and_then(|f| f.set_modified(before));
    std::fs::rename(&tmp, path).unwrap_or_else(|e| fail(&format!("{}: {e}", path.display())));
}

fn main() {
    let before = SystemTime::now() - Duration::from_secs(2);
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    for p in ["gaits", "codegen/src", "codegen/Cargo.toml", "src/quadrature.rs", "src/units.rs", "src/build_support.rs"]
    {
        println!("cargo:rerun-if-changed={p}");
    }
    let gaits = build_support::gait_files(&root).unwrap_or_else(|e| fail(&format!("gaits/: {e}")));
    let generated = root.join("generated");
    let mut names = Vec::new();
    let mut regenerated: Vec<String> = Vec::new();
    for g in &gaits {
        let name = g.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
        if !name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
            || !name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        {
            fail(&format!("{}: gait file names must be lowercase identifiers (a-z, 0-9, _)", g.display()));
        }
        let hash = build_support::input_hash(&root, g).unwrap_or_else(|e| fail(&format!("{}: {e}", g.display())));
        let rs = generated.join(format!("{name}.rs"));
        let md = generated.join(format!("{name}.md"));
        let current = |p: &Path| {
            std::fs::read_to_string(p).ok().and_then(|t| build_support::recorded_hash(&t)).as_deref()
                == Some(hash.as_str())
        };
        if !(current(&rs) && current(&md)) {
            regenerate(&root, g, &name, &hash, &rs, &md, before);
            regenerated.push(name.clone());
        }
        // the generated files themselves (not the directory, whose time changes
        // with every rename into it) are watched, so that a hand-edited or
        // checked-out file is checked again
        println!("cargo:rerun-if-changed={}", rs.display());
        println!("cargo:rerun-if-changed={}", md.display());
        names.push(name);
    }
    println!("cargo:rerun-if-changed={}", generated.join("mod.rs").display());
    write_if_changed(&generated.join("mod.rs"), &build_support::registry_source(&names), before);
    let report = if regenerated.is_empty() {
        "symbolica not started: generated/ is up to date".to_string()
    } else {
        format!("symbolica started: regenerated {}", regenerated.join(", "))
    };
    println!("fishturn: {report}");
    println!("cargo:rustc-env=FISHTURN_CODEGEN_REPORT={report}");
}

#[cfg(feature = "codegen")]
fn regenerate(root: &Path, gait: &Path, name: &str, hash: &str, rs: &Path, md: &Path, before: SystemTime) {
    // Keep symbolica's licence banner off cargo's build-script stdout.
    std::env::set_var("SYMBOLICA_HIDE_BANNER", "1");
    let rel = gait.strip_prefix(root).unwrap_or(gait).to_string_lossy().replace('\\', "/");
    let header = build_support::header(&rel, hash);
    let out = fishturn_codegen::generate(&root.join("gaits/common.toml"), gait, &header)
        .unwrap_or_else(|e| fail(&e.to_string()));
    if out.gait.name != name {
        fail(&format!("{rel}: gait name `{}` must equal the file name `{name}`", out.gait.name));
    }
    std::fs::create_dir_all(rs.parent().expect("generated/ dir")).unwrap_or_else(|e| fail(&e.to_string()));
    write_if_changed(rs, &out.rust, before);
    write_if_changed(md, &out.markdown, before);
}

#[cfg(not(feature = "codegen"))]
fn regenerate(root: &Path, gait: &Path, name: &str, _hash: &str, _rs: &Path, _md: &Path, _before: SystemTime) {
    let rel = gait.strip_prefix(root).unwrap_or(gait).display().to_string();
    fail(&format!(
        "generated/{name}.rs is out of date with {rel} (or the generator changed); \
         build with the default `codegen` feature to regenerate it"
    ));
}
