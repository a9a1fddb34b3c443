//! fishturn-codegen: the build-time generator of fishturn's balance coefficients.
//!
//! Gait file (`gaits/*.toml`) → symbolic derivation ([`derive`](mod@derive), with symbolica)
//! → Rust module with precomputed quadrature ([`emit`]) and a Markdown page of
//! the formulas ([`latex`]).
//!
//! This is the only fishturn crate that links symbolica. Symbolica without a
//! licence key allows one symbolica thread per user at a time, so everything
//! here runs on the calling thread, and callers must not run two generations
//! concurrently (the build script runs them one after another).

pub mod derive;
pub mod emit;
pub mod error;
pub mod gait;
pub mod latex;
#[path = "../../src/numerics/quadrature.rs"]
pub mod quadrature;
pub mod symbols;
#[path = "../../src/io/units.rs"]
pub mod units;

use std::path::Path;

pub use error::CodegenError;
pub use gait::Gait;

/// The generated files of one gait.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The validated gait.
    pub gait: Gait,
    /// Rust module source (formatted).
    pub rust: String,
    /// Markdown page of the coefficient formulas.
    pub markdown: String,
}

/// Validate a gait file (no symbolica involved).
pub fn load(common: &Path, gait: &Path) -> Result<Gait, CodegenError> {
    Gait::load(common, gait)
}

/// Derive and emit the code and formulas of one gait. `header` lines are put
/// at the top of both files (the build script records its input hash there).
pub fn generate(common: &Path, gait_file: &Path, header: &[String]) -> Result<Generated, CodegenError> {
    let gait = Gait::load(common, gait_file)?;
    let derivation = derive::derive(&gait)?;
    let rust = emit::emit(&emit::EmitInput {
        gait: &gait,
        derivation: &derivation,
        time_nodes: gait.quadrature.time,
        arc_nodes: gait.quadrature.arc,
        header: header.to_vec(),
    });
    let markdown = latex::markdown(&gait, &derivation, header, gait.quadrature.time, gait.quadrature.arc);
    Ok(Generated { gait, rust, markdown })
}
