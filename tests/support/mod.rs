//! Test support shared by the integration tests.
pub mod homotopy;
pub mod random;
pub mod reference;
pub mod timedomain;
