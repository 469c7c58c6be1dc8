//! # mtc: multi-terrain Cassie locomotion runtime
//!
//! The runtime half of mtc: everything the 2 kHz controller and the offline CLI share.
//! Layers, each with one public API:
//!
//! - [`gait`]: the `mtc-gait/1` gait library format (serde), grids of Bezier gaits.
//! - [`bezier`]: FROST Bezier curves, value and time derivatives, allocation-free.
//! - [`interp`]: clamped linear interpolation across a library's velocity grid.
//! - [`alip`]: the time-varying ALIP model (eq. newALIP) and its exact ZOH discretization.
//! - [`impact`]: reduced-order impact maps (eqs. LAplus, thetacPlusImpact, LAplusImpact).
//! - [`mpc`]: the stance-ankle MPC per terrain (generated data + default and reference solvers).
//! - [`ffi`]: bindings to the checked-in generated C (compiled by `build.rs`).
//!
//! Conventions: SI units (rad, m, s, N m). Phase `s` in [0, 1] over one step.
//! Frames follow Drake's monogram notation where frames matter (`p_WF`: position of F in W).
pub mod alip;
pub mod bezier;
pub mod error;
pub mod ffi;
pub mod gait;
pub mod impact;
pub mod interp;
pub mod mpc;
pub mod project;
