//! Gait libraries: the `mtc-gait/1` JSON format (read and written with serde).
//!
//! A library is a grid over commanded velocity (0-D, 1-D in vx, or 2-D in vx, vy) of gaits; each
//! gait holds the two stance domains (right, left) as Bezier coefficient matrices over named
//! virtual-constraint outputs, optional sampled nominal states, and the optional reduced-order
//! nominal orbit the ankle MPC and the impact map are linearized about. See `docs/gait-format.md`.
//!
//! - [`format`]: the data model; [`terrain`]: terrain spec strings and ground geometry.
//! - [`validate`]: loading with shape/NaN/monotonicity checks.
//! - [`import`]: FROST `.mat` and Caltech YAML / MAT importers; [`relabel`]: left from right
//!   stance; [`merge`]: one grid library from several files (`mtc gait merge`).
//! - [`samples`]: the `mtc-samples/1` input of `mtc gait fit`.
//! - [`eval`]: allocation-free evaluation across the velocity grid for the runtime.
//! - Design without MATLAB: [`orbit`] (periodic ALIP orbit), [`template`] (designed outputs,
//!   `mtc gait template`).
pub mod eval;
pub mod format;
pub mod import;
pub mod merge;
pub mod orbit;
pub mod relabel;
pub mod samples;
pub mod template;
pub mod terrain;
pub mod validate;

pub use format::*;
pub use validate::load;
