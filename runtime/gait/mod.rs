//! Gait libraries: the `mtc-gait/1` JSON format (read and written with serde).
//!
//! A library is a grid over commanded velocity (0-D, 1-D in vx, or 2-D in vx, vy) of gaits; each
//! gait holds the two stance domains (right, left) as Bezier coefficient matrices over named
//! virtual-constraint outputs, optional sampled nominal states, and the optional reduced-order
//! nominal orbit the ankle MPC and the impact map are linearized about. See `docs/gait-format.md`.
//!
//! Design without MATLAB: [`terrain`] (specs and ground), [`orbit`] (periodic ALIP orbit),
//! [`template`] (designed outputs, `mtc gait template`).
pub mod format;
pub mod orbit;
pub mod template;
pub mod terrain;

pub use format::*;
