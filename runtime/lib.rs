//! # mtc: the real-time core of multi-terrain Cassie locomotion
//!
//! What the 2 kHz controller and the robot firmware link: nalgebra and the checked-in generated
//! C only; no serde, clap, file system, processes or printing (the offline toolchain is the
//! `mtc-tools` crate, the command line `mtc-cli`). Layers, each with one public API:
//!
//! - [`Stance`]: which foot is on the ground (one type for every module).
//! - [`bezier`]: FROST Bezier curves, value and time derivatives, allocation-free.
//! - [`interp`]: clamped linear interpolation across a library's velocity grid.
//! - [`foot_placement`]: lateral foot placement from angular momentum (the generated `lut`).
//! - [`cassie_udp`]: Cassie's UDP robot link (`cassie_out_t`, `cassie_user_in_t`), allocation-free.
//! - [`model`]: the 20-DoF Cassie control model (generated C: D, C qd, G, contact, springs, outputs).
//! - [`alip`]: the time-varying ALIP model (eq. newALIP) and its exact ZOH discretization.
//! - [`impact`]: reduced-order impact maps (eqs. LAplus, thetacPlusImpact, LAplusImpact).
//! - [`mpc`]: the stance-ankle MPC per terrain (generated data + the Riccati active-set solver).
//! - [`ffi`]: bindings to the checked-in generated C (compiled by `build.rs`).
//!
//! Conventions: SI units (rad, m, s, N m). Phase `s` in [0, 1] over one step.
//! Frames follow Drake's monogram notation where frames matter (`p_WF`: position of F in W).
pub mod alip;
pub mod bezier;
pub mod cassie_udp;
pub mod ffi;
pub mod foot_placement;
pub mod impact;
pub mod interp;
pub mod model;
pub mod mpc;
mod stance;

pub use stance::Stance;
