//! The supervisor of `mtc::controller`: which mode computes the torques, from the user's
//! command, the radio and the faults (DESIGN.md, "Modes and supervisor"; docs/controller.md).
//!
//! - Bad packets (NaN/inf, wrong size, out of range): the last good state is held and the
//!   event counted; `supervisor.bad_input_limit` (3) in a row latch damping.
//! - Silence (no packet for `supervisor.silence_s`, decided by the process): damping.
//! - Safe torque off (radio channel 8 below 1): damping while it lasts and latched after.
//! - A fall (pelvis tilt or height) latches damping.
//! - A latch is released by the next change of the requested mode (an operator action: a new
//!   script entry, a radio switch), once its cause is gone.
//!
//! Radio (`radio.channel[k]`, values in [-1, 1]; a channel whose magnitude is below
//! `radio.deadband` reads 0 and never overrides the command line or the script):
//! channel 0 forward speed (× `radio.velocity_max[0]`), channel 1 lateral speed, channel 6 the
//! mode switch (< -0.5 damping; > 0.5 stand, or with channel 7 > 0.5 walk, channel 7 < -0.5
//! march), channel 8 safe torque off (the robot zeroes the torques itself below 1).
use crate::controller::{Config, DampingReason, Mode, UserCommand};
use crate::robot_state::RobotState;

/// Radio channel of the forward speed.
pub const RADIO_VX: usize = 0;
/// Radio channel of the lateral speed.
pub const RADIO_VY: usize = 1;
/// Radio channel of the mode switch.
pub const RADIO_MODE: usize = 6;
/// Radio channel that selects march / walk with the mode switch up.
pub const RADIO_GAIT: usize = 7;
/// Radio channel of safe torque off.
pub const RADIO_STO: usize = crate::robot::protocol::RADIO_STO_CHANNEL;

/// The command after the radio's overrides (channels reading 0 do not override).
pub fn radio_override(cmd: &UserCommand, s: &RobotState, cfg: &Config) -> UserCommand {
    let ch = |k: usize| {
        let v = s.radio.get(k).copied().unwrap_or(0.0);
        if v.is_finite() && v.abs() >= cfg.radio_deadband {
            v
        } else {
            0.0
        }
    };
    let mut out = *cmd;
    let (vx, vy, m, g) = (ch(RADIO_VX), ch(RADIO_VY), ch(RADIO_MODE), ch(RADIO_GAIT));
    if vx != 0.0 {
        out.velocity[0] = vx * cfg.radio_velocity_max[0];
    }
    if vy != 0.0 {
        out.velocity[1] = vy * cfg.radio_velocity_max[1];
    }
    if m < -0.5 {
        out.mode = Mode::Damping;
    } else if m > 0.5 {
        out.mode = if g > 0.5 {
            Mode::Walk
        } else if g < -0.5 {
            Mode::March
        } else {
            Mode::Stand
        };
    }
    out
}

/// The supervisor's state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Supervisor {
    /// Consecutive bad packets.
    pub bad_streak: u32,
    /// The latched reason (None: not latched).
    pub latch: DampingReason,
    last_requested: Mode,
    /// A fall was detected since start.
    pub fell: bool,
}

impl Supervisor {
    /// Notes a good packet.
    pub fn good(&mut self) {
        self.bad_streak = 0;
    }
    /// Notes a bad packet; true when the streak just reached the limit (latch damping).
    pub fn bad(&mut self, cfg: &Config) -> bool {
        self.bad_streak = self.bad_streak.saturating_add(1);
        f64::from(self.bad_streak) >= cfg.bad_input_limit && self.latch(DampingReason::BadInput)
    }
    /// Latches damping for `why` (the first reason is kept); true when newly latched.
    pub fn latch(&mut self, why: DampingReason) -> bool {
        if self.latch == DampingReason::None {
            self.latch = why;
            true
        } else {
            false
        }
    }
    /// The mode to run for the `requested` one; `cause_active`: the latch's cause still holds
    /// (safe torque off on, packets bad). A change of the requested mode releases a latch
    /// whose cause is gone.
    pub fn mode(&mut self, requested: Mode, cause_active: bool) -> Mode {
        if requested != self.last_requested && !cause_active {
            self.latch = DampingReason::None;
        }
        self.last_requested = requested;
        if self.latch == DampingReason::None {
            requested
        } else {
            Mode::Damping
        }
    }
}
