//! Cassie's facts, generated from `codegen/cassie.yaml` (the single source of truth) by `mtc gen`
//! into `generated/robot/cassie_robot.rs` and included here: motors (gear, torque limits,
//! no-load speeds, rotor inertia), encoders, the wire convention of every joint angle, the
//! robot's joint ranges and standing pose, the IMU, the paper's output names, and the UDP
//! protocol layout ([`protocol`]). Arrays over motors are in protocol order (per leg hip roll,
//! hip yaw, hip pitch, knee, toe; left leg first); per-leg joint arrays follow [`LEG_JOINTS`].
//! Units: rad, rad/s, N m, m, s.
#![allow(clippy::excessive_precision, clippy::unreadable_literal, clippy::approx_constant)]
// the generated docs write array types as `f32[3]`
#![allow(rustdoc::broken_intra_doc_links)]
include!(concat!(env!("CARGO_MANIFEST_DIR"), "/generated/robot/cassie_robot.rs"));

/// Speed-dependent torque limit of motor `k` (protocol order) at joint-side speed `w` (rad/s):
/// `clamp(2 tau_max (1 - |w| / w0), 0, tau_max)` (DESIGN.md, "Motors and sensors"; `w0` the
/// joint-side no-load speed). Full torque up to `w0 / 2`, zero from `w0`. A NaN speed or a motor
/// index out of range gives 0 (no torque allowed).
pub fn speed_limit(k: usize, w: f64) -> f64 {
    match (TORQUE_LIMIT.get(k), NO_LOAD_SPEED.get(k)) {
        (Some(&tau), Some(&w0)) if w.is_finite() => (2.0 * tau * (1.0 - w.abs() / w0)).clamp(0.0, tau),
        _ => 0.0,
    }
}

/// Clamps a joint-side torque command of motor `k` into its envelope at speed `w`: within
/// `±`[`speed_limit`]. NaN torques give 0.
pub fn clamp_torque(k: usize, tau: f64, w: f64) -> f64 {
    let lim = speed_limit(k, w);
    if tau.is_nan() {
        0.0
    } else {
        tau.clamp(-lim, lim)
    }
}
