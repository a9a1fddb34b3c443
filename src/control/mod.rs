//! Turning on command: closed-loop runs of the time-domain model
//! ([`crate::simulate`]) with a controller that changes one gait parameter once
//! per tail beat. Derivation, gains and studies in `docs/control.md`.
//!
//! * [`map`] — the steady-turn map of the averaged model over the actuated
//!   parameter (the forward stable branch), the controller's feedforward;
//! * [`follow`] — the tasks (heading, turn rate, circle, waypoints with
//!   line-of-sight guidance), the controller (feedforward from the map plus
//!   feedback on the heading or course error, PI with rate damping and
//!   anti-windup, gains placed on the linearised yaw model) and the run's
//!   summary (settling, overshoot, cross-track errors, saturation).
//!
//! Uses the model layer ([`crate::turns`], [`crate::simulate`]) and nothing of
//! the analyses, files or figures.

pub mod follow;
pub mod map;
