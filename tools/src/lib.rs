//! # mtc-tools: the offline half of mtc
//!
//! Everything the `mtc` command needs that must not be in the real-time core (`mtc`): serde,
//! files, processes, allocation-heavy set-up. Layers:
//!
//! - [`error`]: the offline error type (bad input, exit 2, or failure, exit 1).
//! - [`gait`]: the `mtc-gait/1` gait library format (serde), importers, templates, evaluation.
//! - [`bezier_fit`]: least-squares Bezier fitting with end-point constraints.
//! - [`mat5`]: a small MATLAB v5 MAT-file reader (for the FROST importers).
//! - [`foot_placement`]: the roll-plane model from a library and the `direct` method; benchmark.
//! - [`mpc`]: both MPC solvers side by side (the reference sqpmethod + qrqp lives here).
//! - [`wire_json`]: JSON views of the core's UDP wire types.
//! - [`project`]: the project root, the `.venv` Python, atomic writes, running the Python tools.
pub mod bezier_fit;
pub mod error;
pub mod foot_placement;
pub mod gait;
pub mod mat5;
pub mod mpc;
pub mod project;
pub mod wire_json;

pub(crate) use mtc::bezier;
pub(crate) use mtc::interp;
