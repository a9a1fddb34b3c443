//! The fish: what a gait is and its generated coefficients ([`gait`],
//! [`coefficients`]), the body ([`body`]), the model a command works with — a gait
//! and the body it drives, with one parameter vector ([`Model`]) — the steady turns
//! of the paper's model ([`turns`]) and of the free planar body ([`planar`]), the time-domain model
//! ([`simulate`]), and the naive baseline the benchmarks compare against
//! ([`baseline`]). Uses [`crate::numerics`], the generated code and the solver crate;
//! nothing of the analyses, files or figures.

pub mod baseline;
pub mod body;
pub mod coefficients;
pub mod fin;
pub mod fin_gait;
pub mod fin_swim;
pub mod gait;
pub mod periodic;
pub mod planar;
mod point;
pub mod simulate;
pub mod turns;

pub use point::{BodyModel, Model, SPHEROID_KEY};
