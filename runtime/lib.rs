//! # mtc: the real-time core of multi-terrain Cassie locomotion
//!
//! What the 2 kHz controller and the robot firmware link: nalgebra and the checked-in generated
//! C only; no serde, clap, file system, processes or printing (the offline toolchain is the
//! `mtc-tools` crate, the command line `mtc-cli`). Layers, each with one public API:
//!
//! - [`Stance`]: which foot is on the ground (one type for every module).
//! - [`Fault`]: the one real-time failure type, [`fault::FaultCounters`] to count them.
//! - [`robot`]: Cassie's facts (motors, encoders, wire convention, ranges, protocol layout),
//!   generated from `codegen/cassie.yaml`.
//! - [`cassie_udp`]: Cassie's UDP robot link: the wire structs, and [`cassie_udp::decode`] /
//!   [`cassie_udp::encode`] between the wire (robot angles) and model coordinates.
//! - [`link`]: the controller's UDP client (robot address, sequence numbers, loss, delay).
//! - [`model`]: the 20-DoF Cassie control model (generated C: D, C qd, G, contact, springs, outputs).
//! - [`terrain`]: the generated per-terrain registry (MPC orbit, foot-placement and gait tables
//!   per grid gait), interpolated by the commanded velocity.
//! - [`mpc`]: the stance-ankle MPC (stage data from the orbit, Riccati active set with warm
//!   start and budget).
//! - [`pbc`]: passivity-based control of the nine outputs (eq. y_law) under the stance-foot and
//!   spring constraints.
//! - [`foot_placement`]: lateral foot placement from angular momentum (the generated `lut`).
//! - [`gait_table`]: the compiled gait tables (desired outputs of eq. h).
//! - [`alip`]: the time-varying ALIP model (eq. newALIP) and its exact ZOH discretization.
//! - [`impact`]: reduced-order impact maps (eqs. LAplus, thetacPlusImpact, LAplusImpact).
//! - [`bezier`], [`interp`]: FROST Bezier curves; clamped interpolation across velocity grids.
//! - [`controller`]: the 2 kHz tick (`Controller::tick`), with [`estimator`], [`supervisor`]
//!   and [`filter`].
//! - [`ffi`]: bindings to the checked-in generated C (compiled by `build.rs`).
//!
//! Every tick-time entry point allocates nothing, never panics and checks its inputs for
//! NaN/inf, reporting a [`Fault`] (`tests/alloc.rs` counts allocations over all of them).
//!
//! Conventions: SI units (rad, m, s, N m). Phase `s` in [0, 1] over one step.
//! Frames follow Drake's monogram notation where frames matter (`p_WF`: position of F in W).
// The real-time rules, enforced: no unwrap/expect/panic, no unchecked indexing (or a justified
// local `#[expect]` on a small fixed-size kernel), every unsafe block documented.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing, clippy::undocumented_unsafe_blocks)
)]
pub mod alip;
pub mod bezier;
pub mod cassie_udp;
pub mod controller;
pub mod estimator;
pub mod fault;
pub mod ffi;
pub mod filter;
pub mod foot_placement;
pub mod gait_table;
pub mod impact;
pub mod interp;
pub mod link;
pub mod model;
pub mod mpc;
pub mod pbc;
pub mod robot;
pub mod robot_state;
mod stance;
pub mod supervisor;
pub mod terrain;

pub use fault::Fault;
pub use stance::Stance;
