//! The one real-time failure type of the core: every module's tick-time entry point reports what
//! went wrong as a [`Fault`], and [`FaultCounters`] counts them by kind (allocation-free), so the
//! supervisor can map each to its safe action and the log can show how often it happened.
//!
//! Field names in `NanField` / `OutOfRange` / `BadInput` are static strings naming the input (e.g.
//! `"left_leg.knee.position"`, `"time_left"`), so a fault costs nothing to create or copy.
use core::fmt;

/// What went wrong in one call of a core entry point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    // ---- control model (mtc::model) ----
    /// A model input (q, qd) is NaN or infinite.
    ModelInput,
    /// The generated model produced NaN/inf or failed (e.g. a rod that cannot close).
    ModelOutput,
    // ---- stance-ankle MPC (mtc::mpc) ----
    /// NaN/inf parameters, a negative time to impact or a non-positive weight.
    MpcBadInput,
    /// Empty torque bounds (`u_min > u_max`).
    MpcInfeasible,
    /// Non-finite numbers inside the solver.
    MpcNumerical,
    // ---- lateral foot placement (mtc::foot_placement) ----
    /// An input (named) is NaN or infinite.
    FootPlacementInput(&'static str),
    /// The placement does not move the predicted momentum (`L2 == L1`).
    FootPlacementDegenerate,
    // ---- gait tables (mtc::gait_table) ----
    /// A NaN/inf phase or velocity command.
    GaitInput,
    // ---- robot link (mtc::cassie_udp, mtc::link) ----
    /// A datagram of the wrong size (it is dropped).
    BadPacketSize {
        /// The size the protocol defines (bytes).
        expected: usize,
        /// The size received.
        got: usize,
    },
    /// A field of a received packet is NaN or infinite.
    NanField(&'static str),
    /// A field of a received packet is outside its physical range.
    OutOfRange(&'static str),
    /// No valid packet from the robot within the timeout.
    Timeout,
    /// A datagram from an address other than the robot's (ignored).
    ForeignSender,
    /// The socket reported an error other than "would block" (send or receive).
    Socket,
}

impl Fault {
    /// Number of kinds (the length of [`FaultCounters`]).
    pub const KINDS: usize = 14;

    /// A dense index per kind, `0..KINDS` (the payload is ignored).
    pub fn kind(&self) -> usize {
        match self {
            Fault::ModelInput => 0,
            Fault::ModelOutput => 1,
            Fault::MpcBadInput => 2,
            Fault::MpcInfeasible => 3,
            Fault::MpcNumerical => 4,
            Fault::FootPlacementInput(_) => 5,
            Fault::FootPlacementDegenerate => 6,
            Fault::GaitInput => 7,
            Fault::BadPacketSize { .. } => 8,
            Fault::NanField(_) => 9,
            Fault::OutOfRange(_) => 10,
            Fault::Timeout => 11,
            Fault::ForeignSender => 12,
            Fault::Socket => 13,
        }
    }

    /// Short snake_case name of the kind (for logs and JSON), `KIND_NAMES[self.kind()]`.
    pub fn name(&self) -> &'static str {
        KIND_NAMES.get(self.kind()).copied().unwrap_or("?")
    }
}

/// Names of the kinds, by [`Fault::kind`].
pub const KIND_NAMES: [&str; Fault::KINDS] = [
    "model_input",
    "model_output",
    "mpc_bad_input",
    "mpc_infeasible",
    "mpc_numerical",
    "foot_placement_input",
    "foot_placement_degenerate",
    "gait_input",
    "bad_packet_size",
    "nan_field",
    "out_of_range",
    "timeout",
    "foreign_sender",
    "socket",
];

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::ModelInput => f.write_str("model input is NaN or infinite"),
            Fault::ModelOutput => f.write_str("model output is NaN or infinite (rods cannot close?)"),
            Fault::MpcBadInput => f.write_str("MPC: NaN/inf input, negative time to impact or bad weight"),
            Fault::MpcInfeasible => f.write_str("MPC: empty torque bounds (u_min > u_max)"),
            Fault::MpcNumerical => f.write_str("MPC: non-finite numbers in the solver"),
            Fault::FootPlacementInput(n) => write!(f, "foot placement: input {n} is not finite"),
            Fault::FootPlacementDegenerate => f.write_str("foot placement: L2 == L1, placement has no effect on L"),
            Fault::GaitInput => f.write_str("gait table: NaN or infinite phase or velocity"),
            Fault::BadPacketSize { expected, got } => write!(f, "datagram of {got} bytes, expected {expected}"),
            Fault::NanField(n) => write!(f, "packet field {n} is NaN or infinite"),
            Fault::OutOfRange(n) => write!(f, "packet field {n} is out of range"),
            Fault::Timeout => f.write_str("no valid packet from the robot within the timeout"),
            Fault::ForeignSender => f.write_str("datagram from an address other than the robot's"),
            Fault::Socket => f.write_str("socket error"),
        }
    }
}

/// How often each kind of [`Fault`] happened (saturating counters, allocation-free).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FaultCounters {
    counts: [u32; Fault::KINDS],
}

impl FaultCounters {
    /// Counts one fault; returns it (so `return Err(counters.count(f))` reads naturally).
    pub fn count(&mut self, f: Fault) -> Fault {
        if let Some(c) = self.counts.get_mut(f.kind()) {
            *c = c.saturating_add(1);
        }
        f
    }
    /// How often faults of `f`'s kind happened.
    pub fn of(&self, f: Fault) -> u32 {
        self.counts.get(f.kind()).copied().unwrap_or(0)
    }
    /// All counters by [`Fault::kind`] (names in [`KIND_NAMES`]).
    pub fn all(&self) -> &[u32; Fault::KINDS] {
        &self.counts
    }
    /// Sum over all kinds.
    pub fn total(&self) -> u64 {
        self.counts.iter().map(|&c| u64::from(c)).sum()
    }
}
