//! fishturn: steady turning of tail-actuated robotic fish.
//!
//! The balance coefficients `a0..a5`, `A0..A5` of Tan et al.'s steady-turning
//! model are derived symbolically at build time (crate `fishturn-codegen`,
//! from `gaits/*.toml`) and emitted as plain Rust into `generated/`; this
//! library exposes them ([`coefficients`]) and solves the balance equations for
//! every steady turn with [`fishturn_solver`].

#![warn(missing_docs)]

pub mod baseline;
pub mod coefficients;
pub mod data;
pub mod design;
pub mod fit;
pub mod gait;
pub mod jet;
pub mod plot;
pub mod quadrature;
pub mod simulate;
pub mod special;
pub mod sweep;
pub mod track;
pub mod turns;
pub mod units;

/// Code generated from `gaits/*.toml` (do not edit; see `build.rs`).
#[path = "../generated/mod.rs"]
#[allow(missing_docs, clippy::all, clippy::pedantic)]
#[rustfmt::skip]
pub mod generated;

/// What the build script did about `generated/` in the build that produced this library.
pub const BUILD_CODEGEN_REPORT: &str = env!("FISHTURN_CODEGEN_REPORT");
