//! Test support shared by the integration tests.
pub mod random;
pub mod reference;
