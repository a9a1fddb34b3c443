//! Test support shared by the integration tests.
pub mod jet;
pub mod reference;
