//! Numerical building blocks that know nothing of fish: quadrature rules (shared
//! verbatim with the generator, which bakes them into the generated code), the
//! special functions of the curvature tails, and forward-mode jets. Uses `std` and
//! nalgebra only.

pub mod eigen3;
pub mod jet;
pub mod quadrature;
pub mod radau;
pub mod sign_split;
pub mod special;
