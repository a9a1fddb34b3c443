//! Input and output: data tables with errors that name file, line and column
//! ([`data`]), values with units (`20deg`; [`units`], shared verbatim with the
//! generator), and figures ([`plot`]). Uses the model's types to draw them; the
//! model does not use this layer (but for [`units::parse_value`], re-exported by
//! [`crate::gait`]).

pub mod data;
pub mod plot;
pub mod units;
