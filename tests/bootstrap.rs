//! `generated/` is current with `gaits/` and the generator (prost's "bootstrap"
//! test, without symbolica: the byte-for-byte regeneration check runs in
//! `codegen/tests/symbolic.rs`), and this build did not start symbolica.

#[path = "../src/build_support.rs"]
mod build_support;

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_generated_file_records_the_current_input_hash() {
    let gaits = build_support::gait_files(root()).unwrap();
    assert!(gaits.len() >= 2, "the built-in gaits are missing");
    let mut names = Vec::new();
    let mut tabulated = Vec::new();
    for g in &gaits {
        let name = g.file_stem().unwrap().to_string_lossy().to_string();
        tabulated.push(build_support::is_tabulated(g).unwrap());
        let hash = build_support::input_hash(root(), g).unwrap();
        for ext in ["rs", "md"] {
            let path = root().join(format!("generated/{name}.{ext}"));
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(
                build_support::recorded_hash(&text).as_deref(),
                Some(hash.as_str()),
                "{} is stale: run `cargo build` (default features) and commit generated/",
                path.display()
            );
        }
        names.push(name);
    }
    let registry = std::fs::read_to_string(root().join("generated/mod.rs")).unwrap();
    assert_eq!(
        registry,
        build_support::registry_source(&names, &tabulated),
        "generated/mod.rs does not list exactly the gait files"
    );
    // and the registry the library was built with has exactly these gaits
    let built: Vec<&str> = fishturn::gait::gaits().iter().map(|g| g.name).collect();
    assert_eq!(built, names.iter().map(String::as_str).collect::<Vec<_>>());
}

/// The build script records whether it started symbolica. On an untouched tree
/// (a fresh clone, CI) it must not have: the checked-in code was used as is.
/// After editing a gait file, the first build regenerates and this test fails
/// once, saying so; the next build (with the regenerated files) passes.
#[test]
fn an_up_to_date_tree_builds_without_starting_symbolica() {
    assert_eq!(
        fishturn::BUILD_CODEGEN_REPORT,
        "symbolica not started: generated/ is up to date",
        "the build that produced this test regenerated code; commit generated/ and rebuild"
    );
}

#[test]
fn changing_a_gait_file_changes_its_hash() {
    let gaits = build_support::gait_files(root()).unwrap();
    let dir = std::env::temp_dir().join(format!("fishturn-bootstrap-{}", std::process::id()));
    for sub in ["gaits", "codegen/src", "src"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    for f in build_support::generator_inputs(root()).unwrap() {
        let to = dir.join(f.strip_prefix(root()).unwrap());
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(&f, to).unwrap();
    }
    let g = &gaits[0];
    let copy = dir.join("gaits").join(g.file_name().unwrap());
    std::fs::copy(g, &copy).unwrap();
    let h0 = build_support::input_hash(&dir, &copy).unwrap();
    assert_eq!(h0, build_support::input_hash(root(), g).unwrap(), "the hash depends only on the inputs' contents");
    let mut text = std::fs::read_to_string(&copy).unwrap();
    text.push_str("\n# a comment\n");
    std::fs::write(&copy, text).unwrap();
    assert_ne!(h0, build_support::input_hash(&dir, &copy).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}
