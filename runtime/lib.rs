//! # mtc: multi-terrain Cassie locomotion runtime
//!
//! The runtime half of mtc: everything the 2 kHz controller and the offline CLI share.
//! Layers, each with one public API:
//!
//! - [`gait`]: the `mtc-gait/1` gait library format (serde), grids of Bezier gaits.
//! - [`bezier`]: FROST Bezier curves, value and time derivatives, allocation-free.
//! - [`bezier_fit`]: least-squares Bezier fitting with end-point constraints (offline).
//! - [`mat5`]: a small MATLAB v5 MAT-file reader (for the FROST importers).
//! - [`interp`]: clamped linear interpolation across a library's velocity grid.
//! - [`foot_placement`]: lateral foot placement from angular momentum (`direct`, `lut`).
//! - [`cassie_udp`]: Cassie's UDP robot link (`cassie_out_t`, `cassie_user_in_t`), allocation-free.
//! - [`model`]: the 20-DoF Cassie control model (generated C: D, C qd, G, contact, springs, outputs).
//! - [`alip`]: the time-varying ALIP model (eq. newALIP) and its exact ZOH discretization.
//! - [`impact`]: reduced-order impact maps (eqs. LAplus, thetacPlusImpact, LAplusImpact).
//! - [`mpc`]: the stance-ankle MPC per terrain (generated data + default and reference solvers).
//! - [`ffi`]: bindings to the checked-in generated C (compiled by `build.rs`).
//!
//! Conventions: SI units (rad, m, s, N m). Phase `s` in [0, 1] over one step.
//! Frames follow Drake's monogram notation where frames matter (`p_WF`: position of F in W).
pub mod alip;
pub mod bezier;
pub mod bezier_fit;
pub mod cassie_udp;
pub mod error;
pub mod ffi;
pub mod foot_placement;
pub mod gait;
pub mod impact;
pub mod interp;
pub mod mat5;
pub mod model;
pub mod mpc;
pub mod project;
