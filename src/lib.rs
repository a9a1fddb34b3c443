//! fishturn: steady turning of tail-actuated robotic fish.
//!
//! The balance coefficients of Tan et al.'s steady-turning model — the paper's
//! twelve `a0..a5`, `A0..A5`, and the thirty of a free planar body that may slip
//! sideways — are derived symbolically at build time (crate `fishturn-codegen`,
//! from `gaits/*.toml`) and emitted as plain Rust into `generated/`; this library
//! exposes them, solves the balance equations for every steady turn with
//! [`fishturn_solver`], simulates the fish in time, and fits, sweeps and designs.
//!
//! The modules are grouped by layer; each layer may use the ones above it only:
//!
//! * [`numerics`] — quadrature rules, special functions, jets (no fish);
//! * [`model`] — the fish: gaits and their generated coefficients, the body, the
//!   steady turns of the paper's model and of the planar body, the time-domain model;
//! * [`analysis`] — what is built on the model: sweeps with branch tracking, circle
//!   fits of tracked runs, calibration, design;
//! * [`control`] — turning on command: the steady-turn map as feedforward, heading
//!   and path controllers run in closed loop on the time-domain model;
//! * [`io`] — data files, units, figures.
//!
//! The command line (`src/commands/`) and the Python package call these modules;
//! nothing here knows of either. Every module is also re-exported at the crate root
//! (`fishturn::gait` is `fishturn::model::gait`).

#![warn(missing_docs)]

pub mod analysis;
pub mod control;
pub mod io;
pub mod model;
pub mod numerics;

pub use analysis::{batch, design, fit, periodic_sweep, sweep, track, uncertainty};
pub use control::{follow, map as turn_map};
pub use io::{data, plot, units};
pub use model::{
    baseline, body, coefficients, fin, fin_gait, fin_swim, gait, periodic, planar, simulate, turns, BodyModel, Model,
};
pub use numerics::{jet, quadrature, radau, special};

/// Code generated from `gaits/*.toml` (do not edit; see `build.rs`).
#[path = "../generated/mod.rs"]
#[allow(missing_docs, clippy::all, clippy::pedantic)]
#[rustfmt::skip]
pub mod generated;

/// What the build script did about `generated/` in the build that produced this library.
pub const BUILD_CODEGEN_REPORT: &str = env!("FISHTURN_CODEGEN_REPORT");
