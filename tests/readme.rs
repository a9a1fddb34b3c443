//! The README's console blocks are run: every `$ fishturn ...` line, its output
//! compared with the lines under it (trycmd, as clap's own README checks are), so
//! that the README cannot drift from the program. `...` on a line of its own
//! skips lines, `? 2` is an expected exit code. `TRYCMD=overwrite cargo test
//! --test readme` rewrites the outputs after a deliberate change.

#[test]
fn readme_console_blocks_print_what_they_show() {
    trycmd::TestCases::new().register_bin("fishturn", trycmd::cargo::cargo_bin("fishturn")).case("README.md");
}
