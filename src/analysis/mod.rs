//! What is built on the model: sweeps of any gait parameter with branch tracking
//! ([`sweep`]), the steady turn of tracked trajectories ([`track`]), calibration
//! of parameters on measured turns ([`fit`]) and the inverse problem, the gaits
//! that give a wanted turn ([`design`]) and the uncertainty of a prediction from a
//! calibration's covariance ([`uncertainty`]), the periodic turns along a sweep's
//! branches ([`periodic_sweep`]), and many gait points or runs at
//! once for campaigns ([`batch`]). Uses [`crate::model`] and
//! [`crate::numerics`], and data tables from [`crate::io::data`].

pub mod batch;
pub mod design;
pub mod fit;
pub mod periodic_sweep;
pub mod sweep;
pub mod track;
pub mod uncertainty;
