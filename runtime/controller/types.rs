//! What goes in and out of [`super::Controller::tick`] besides the robot's state: the user's
//! command ([`UserCommand`], [`Mode`]) and the per-tick [`Report`] (`Copy`, for logs and
//! metrics), with the controller's own event counters ([`Events`]).
use crate::fault::FaultCounters;
use crate::Stance;

/// The controller's modes (DESIGN.md, "Modes and supervisor").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Motor damping only (start-up and the safe state).
    #[default]
    Damping,
    /// Both feet on the ground, pelvis height and orientation held, gravity compensated.
    Stand,
    /// Stepping in place (the walking controller at zero speed).
    March,
    /// Walking at the commanded velocity.
    Walk,
}

impl Mode {
    /// Every mode, in index order.
    pub const ALL: [Mode; 4] = [Mode::Damping, Mode::Stand, Mode::March, Mode::Walk];

    /// Lower-case name (`damping`, `stand`, `march`, `walk`), as in scripts and logs.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Damping => "damping",
            Mode::Stand => "stand",
            Mode::March => "march",
            Mode::Walk => "walk",
        }
    }

    /// Parses [`Mode::name`].
    pub fn from_name(s: &str) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.name() == s)
    }

    /// Dense index (0 damping .. 3 walk), the log's code.
    pub fn index(self) -> u8 {
        self as u8
    }
}

/// What the user asks for (command line, script or radio).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UserCommand {
    /// Requested mode.
    pub mode: Mode,
    /// Requested pelvis velocity `[vx, vy]` (m/s, heading frame) for `walk`.
    pub velocity: [f64; 2],
}

/// Why the controller is in damping although another mode was asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DampingReason {
    /// Not latched: damping because it was asked for (or at start-up).
    #[default]
    None,
    /// No packet for longer than the silence limit.
    Silence,
    /// Too many bad packets in a row.
    BadInput,
    /// A fall was detected (tilt or pelvis height).
    Fall,
    /// The radio asked for safe torque off.
    SafeTorqueOff,
    /// The model failed on the state (counted as a model fault).
    Model,
}

impl DampingReason {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            DampingReason::None => "none",
            DampingReason::Silence => "silence",
            DampingReason::BadInput => "bad_input",
            DampingReason::Fall => "fall",
            DampingReason::SafeTorqueOff => "safe_torque_off",
            DampingReason::Model => "model",
        }
    }
    /// Dense index (log code).
    pub fn index(self) -> u8 {
        self as u8
    }
}

/// The controller's own events, counted (saturating). Input faults (NaN, sizes, ranges, model,
/// MPC) are in [`Report::faults`] by [`crate::Fault`] kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Events {
    /// Silences (calls of `silence`) that switched to damping.
    pub silence: u32,
    /// Bad packets whose last good state was held.
    pub held: u32,
    /// Bad-packet streaks that switched to damping.
    pub bad_input_damping: u32,
    /// Falls detected.
    pub fall: u32,
    /// Ticks with safe torque off asked by the radio.
    pub safe_torque_off: u32,
    /// MPC solves that fell back to the nominal toe torque.
    pub mpc_fallback: u32,
    /// Foot-placement queries that held the last placement.
    pub footplace_held: u32,
    /// Ticks where a torque was limited by the motor envelope or the static limit.
    pub torque_limited: u32,
    /// Impacts (stance switches).
    pub impacts: u32,
    /// Impacts forced by the phase time-out.
    pub impact_timeouts: u32,
    /// Ticks where a joint guard (range) acted.
    pub joint_guard: u32,
}

impl Events {
    /// Names and values, for logs and JSON.
    pub fn named(&self) -> [(&'static str, u32); 11] {
        [
            ("silence", self.silence),
            ("held", self.held),
            ("bad_input_damping", self.bad_input_damping),
            ("fall", self.fall),
            ("safe_torque_off", self.safe_torque_off),
            ("mpc_fallback", self.mpc_fallback),
            ("footplace_held", self.footplace_held),
            ("torque_limited", self.torque_limited),
            ("impacts", self.impacts),
            ("impact_timeouts", self.impact_timeouts),
            ("joint_guard", self.joint_guard),
        ]
    }
}

/// The estimator's state as reported.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EstimateReport {
    /// Pelvis position estimate p_WP (m; x, y odometry, z above the stance foot's ground).
    pub pelvis_pos: [f64; 3],
    /// Pelvis linear velocity v_WP (m/s, W), Kalman filter.
    pub pelvis_vel: [f64; 3],
    /// Pelvis roll, pitch, yaw (rad, from the IMU).
    pub rpy: [f64; 3],
    /// CoM relative to the stance foot-line midpoint (m, W).
    pub com_rel: [f64; 3],
    /// CoM velocity (m/s, W).
    pub com_vel: [f64; 3],
    /// Angular momentum about the stance contact `[L_x, L_y]` (N m s, W), filtered.
    pub l: [f64; 2],
    /// Sagittal CoM angle θ_c = atan(x_c / z_c) (rad).
    pub theta_c: f64,
    /// Vertical force estimated from the spring deflections per leg (N).
    pub contact_force: [f64; 2],
    /// Contact per leg (with hysteresis).
    pub contact: [bool; 2],
}

/// What one tick did (`Copy`: the process logs it).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Report {
    /// Time of the tick (s, the process's monotonic clock).
    pub t: f64,
    /// The mode that computed the torques.
    pub mode: Mode,
    /// The mode asked for.
    pub requested: Mode,
    /// Why damping was latched (`None` when not).
    pub damping_reason: DampingReason,
    /// Stance leg (walk/march; `Left` in stand and damping).
    pub stance: Stance,
    /// Phase s of the step in [0, 1.2] (0 outside walk/march).
    pub s: f64,
    /// Outputs h0(q) (eq. h), order `mtc::robot::OUTPUTS` (walk/march; zeros otherwise).
    pub y: [f64; 9],
    /// Desired outputs h_d.
    pub y_d: [f64; 9],
    /// Commanded torques, model sign, protocol order (N m), after every limit.
    pub tau: [f64; 10],
    /// The velocity command after the ramps `[vx, vy]` (m/s).
    pub velocity: [f64; 2],
    /// MPC status code: 0 not run, 1 optimal, 2 budget exhausted, 3 failed (fallback).
    pub mpc_status: u8,
    /// Stance toe torque from the MPC (N m; 0 when not run).
    pub mpc_tau: f64,
    /// The estimator.
    pub estimate: EstimateReport,
    /// Input and solver faults by kind.
    pub faults: FaultCounters,
    /// The controller's events.
    pub events: Events,
    /// A fall was detected (latched).
    pub fell: bool,
    /// The input of this tick was a good packet (false: held or silence).
    pub input_ok: bool,
}
