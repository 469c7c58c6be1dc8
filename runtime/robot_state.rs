//! The controller's side of the one joint-angle conversion at the link: [`decode`] reads a
//! robot-to-controller datagram into a [`RobotState`] in the control model's coordinates (the
//! SDF angles of `mtc::model`), [`encode`] writes model-convention torques as a
//! controller-to-robot datagram ([`from_wire`]: the conversion alone, on an unpacked
//! `cassie_out_t`). Re-exported by `mtc::cassie_udp`.
//!
//! Wire (robot, Agility) convention per leg and joint (`mtc::robot::WIRE_SIGN`, `WIRE_OFFSET`,
//! from `codegen/cassie.yaml`): `wire = sign * model + offset` for positions, `wire = sign *
//! model` for velocities and torques (sign ±1). Joints per leg in [`crate::robot::LEG_JOINTS`]
//! order: hip roll, hip yaw, hip pitch, knee (the five motors' drive positions, toe from its
//! motor), shin and tarsus (joint encoders). Positions rad, velocities rad/s, torques N m
//! (joint side), IMU in the pelvis frame.
use crate::cassie_udp::{unpack_out_datagram, CassieOut, Header, Leg, USER_IN_DATAGRAM_LEN};
use crate::model::NQ;
use crate::robot::{IMU_ACCEL_SATURATION, IMU_GYRO_SATURATION, JOINT_RANGE_WIRE, TORQUE_LIMIT, WIRE_OFFSET, WIRE_SIGN};
use crate::Fault;

/// Joints per leg ([`crate::robot::LEG_JOINTS`]).
pub const LEG_JOINTS: usize = 7;
/// The same: leg coordinates per leg of `mtc::model`.
pub const LEG_NQ: usize = LEG_JOINTS;
/// Index within [`crate::robot::LEG_JOINTS`] of each of a leg's five motors (hip roll, hip
/// yaw, hip pitch, knee, toe).
pub const MOTOR_JOINT: [usize; 5] = [0, 1, 2, 3, 6];
/// Index of the shin (knee spring) and tarsus joints.
const SHIN: usize = 4;
const TARSUS: usize = 5;
/// A joint reading this far outside the robot's joint range (rad) is out of range.
pub const RANGE_MARGIN: f64 = 0.1;
/// A joint speed above this (rad/s) is out of range (a plausibility bound: the motors' no-load
/// speeds are 8.5-12.1 rad/s joint side, springs ring faster at impacts).
pub const MAX_JOINT_SPEED: f64 = 100.0;

/// What the robot reports, in model coordinates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RobotState {
    /// Leg joint angles `[leg][joint]` (left, right; [`crate::robot::LEG_JOINTS`] order), model
    /// (SDF) convention (rad): the values of `mtc::model` coordinates 6..13 and 13..20.
    pub q: [[f64; LEG_JOINTS]; 2],
    /// Their rates (rad/s).
    pub qd: [[f64; LEG_JOINTS]; 2],
    /// Toe angle from the 13-bit joint encoder (the toe in `q` is the motor's, finer), model
    /// convention, per leg (rad).
    pub toe_joint_encoder: [f64; 2],
    /// Measured joint-side motor torques, model sign, protocol order (N m).
    pub torque: [f64; 10],
    /// Gyro, pelvis frame (rad/s).
    pub gyro: [f64; 3],
    /// Specific force, pelvis frame, gravity included (+9.81 on z at rest) (m/s²).
    pub accel: [f64; 3],
    /// Pelvis orientation quaternion `[w, x, y, z]` (unit).
    pub quat: [f64; 4],
    /// Radio channels in [-1, 1].
    pub radio: [f64; 16],
    /// The radio asks for safe torque off (the robot zeroes all torques).
    pub safe_torque_off: bool,
    /// The robot reports its encoders calibrated.
    pub calibrated: bool,
    /// The datagram's header.
    pub header: Header,
}

impl RobotState {
    /// Writes the leg joints into the model's coordinate and velocity vectors (indices 6..20;
    /// the floating base 0..6 is left to the estimator).
    pub fn joints_into(&self, q: &mut [f64; NQ], qd: &mut [f64; NQ]) {
        for (leg, (ql, qdl)) in self.q.iter().zip(&self.qd).enumerate() {
            for (j, (a, b)) in ql.iter().zip(qdl).enumerate() {
                let i = 6 + LEG_JOINTS * leg + j;
                if let (Some(x), Some(v)) = (q.get_mut(i), qd.get_mut(i)) {
                    *x = *a;
                    *v = *b;
                }
            }
        }
    }

    /// The range checks of the robot's physics: every joint within its range (wire convention,
    /// `mtc::robot::JOINT_RANGE_WIRE`, ± [`RANGE_MARGIN`]), joint speeds below
    /// [`MAX_JOINT_SPEED`], gyro and accelerometer within their saturation, a unit quaternion
    /// (norm within 0.1), radio channels in [-1, 1]. The first failing field is named.
    pub fn check(&self) -> Result<(), Fault> {
        let legs = self.q.iter().zip(&self.qd).zip(JOINT_RANGE_WIRE.iter().zip([LEFT_NAMES, RIGHT_NAMES]));
        for (leg, ((ql, qdl), (ranges, names))) in legs.enumerate() {
            for (j, (((&x, &v), &[lo, hi]), n)) in ql.iter().zip(qdl).zip(ranges).zip(names).enumerate() {
                let w = to_wire(leg, j, x);
                let ok = (lo - RANGE_MARGIN..=hi + RANGE_MARGIN).contains(&w) && (0.0..=MAX_JOINT_SPEED).contains(&v.abs());
                if !ok {
                    return Err(Fault::OutOfRange(n));
                }
            }
        }
        if !self.gyro.iter().all(|w| w.abs() <= IMU_GYRO_SATURATION * 1.001) {
            return Err(Fault::OutOfRange("vector_nav.angular_velocity"));
        }
        if !self.accel.iter().all(|a| a.abs() <= IMU_ACCEL_SATURATION * 1.001) {
            return Err(Fault::OutOfRange("vector_nav.linear_acceleration"));
        }
        let n2: f64 = self.quat.iter().map(|x| x * x).sum();
        if !(0.0..=0.1).contains(&(n2.sqrt() - 1.0).abs()) {
            return Err(Fault::OutOfRange("vector_nav.orientation"));
        }
        if !self.radio.iter().all(|c| c.abs() <= 1.0 + 1e-6) {
            return Err(Fault::OutOfRange("radio.channel"));
        }
        Ok(())
    }
}

/// Field names of the legs' joints for faults.
const LEFT_NAMES: [&str; LEG_JOINTS] =
    ["left.hip_roll", "left.hip_yaw", "left.hip_pitch", "left.knee", "left.shin", "left.tarsus", "left.toe"];
const RIGHT_NAMES: [&str; LEG_JOINTS] =
    ["right.hip_roll", "right.hip_yaw", "right.hip_pitch", "right.knee", "right.shin", "right.tarsus", "right.toe"];

#[inline]
fn sign(leg: usize, j: usize) -> f64 {
    WIRE_SIGN.get(leg).and_then(|s| s.get(j)).copied().unwrap_or(1.0)
}
#[inline]
fn offset(leg: usize, j: usize) -> f64 {
    WIRE_OFFSET.get(leg).and_then(|s| s.get(j)).copied().unwrap_or(0.0)
}

/// Model (SDF) angle to wire (robot) angle of joint `j` of `leg` (0 left, 1 right).
#[inline]
pub fn to_wire(leg: usize, j: usize, model: f64) -> f64 {
    sign(leg, j) * model + offset(leg, j)
}

/// Wire (robot) angle to model (SDF) angle (the inverse of [`to_wire`]; the sign is ±1).
#[inline]
pub fn to_model(leg: usize, j: usize, wire: f64) -> f64 {
    sign(leg, j) * (wire - offset(leg, j))
}

fn check(name: &'static str, x: f32) -> Result<(), Fault> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Fault::NanField(name))
    }
}

/// The NaN/inf check of what [`from_wire`] reads (radio channels excepted: NaN there means safe
/// torque off).
fn check_finite(o: &CassieOut) -> Result<(), Fault> {
    for (l, names) in [(&o.left_leg, &LEFT_NAMES), (&o.right_leg, &RIGHT_NAMES)] {
        for (d, &j) in l.drives.iter().zip(&MOTOR_JOINT) {
            let n = names.get(j).copied().unwrap_or("leg");
            check(n, d.position)?;
            check(n, d.velocity)?;
            check(n, d.torque)?;
        }
        let [_, _, _, _, shin, tarsus, toe] = names;
        for (n, x) in [
            (shin, l.shin_position),
            (shin, l.shin_velocity),
            (tarsus, l.tarsus_position),
            (tarsus, l.tarsus_velocity),
            (toe, l.foot_position),
        ] {
            check(n, x)?;
        }
    }
    let vn = &o.vector_nav;
    for (n, xs) in [
        ("vector_nav.angular_velocity", &vn.angular_velocity[..]),
        ("vector_nav.linear_acceleration", &vn.linear_acceleration[..]),
        ("vector_nav.orientation", &vn.orientation[..]),
    ] {
        for &x in xs {
            check(n, x)?;
        }
    }
    Ok(())
}

fn leg_from_wire(leg: usize, l: &Leg, s: &mut RobotState) {
    let (Some(q), Some(qd), Some(tau), Some(toe)) =
        (s.q.get_mut(leg), s.qd.get_mut(leg), s.torque.get_mut(5 * leg..5 * leg + 5), s.toe_joint_encoder.get_mut(leg))
    else {
        return; // never: leg is 0 or 1
    };
    for ((d, &j), t) in l.drives.iter().zip(&MOTOR_JOINT).zip(tau.iter_mut()) {
        if let (Some(qj), Some(qdj)) = (q.get_mut(j), qd.get_mut(j)) {
            *qj = to_model(leg, j, f64::from(d.position));
            *qdj = sign(leg, j) * f64::from(d.velocity);
            *t = sign(leg, j) * f64::from(d.torque);
        }
    }
    for (j, pos, vel) in [(SHIN, l.shin_position, l.shin_velocity), (TARSUS, l.tarsus_position, l.tarsus_velocity)] {
        if let (Some(qj), Some(qdj)) = (q.get_mut(j), qd.get_mut(j)) {
            *qj = to_model(leg, j, f64::from(pos));
            *qdj = sign(leg, j) * f64::from(vel);
        }
    }
    *toe = to_model(leg, 6, f64::from(l.foot_position));
}

/// The one wire -> model conversion of an unpacked `cassie_out_t` (no checks; [`decode`] is
/// this plus the size and NaN checks, and what the link uses). NaN radio channels read as -1
/// (safe torque off).
pub fn from_wire(o: &CassieOut) -> RobotState {
    let mut s = RobotState::default();
    leg_from_wire(0, &o.left_leg, &mut s);
    leg_from_wire(1, &o.right_leg, &mut s);
    let vn = &o.vector_nav;
    s.gyro = vn.angular_velocity.map(f64::from);
    s.accel = vn.linear_acceleration.map(f64::from);
    s.quat = vn.orientation.map(f64::from);
    s.radio = o.radio.channel.map(|c| if c.is_finite() { f64::from(c) } else { -1.0 });
    s.safe_torque_off = o.safe_torque_off();
    s.calibrated = o.is_calibrated != 0;
    s
}

/// Decodes a robot-to-controller datagram (header + `cassie_out_t`) into model coordinates.
/// `BadPacketSize` for a datagram of the wrong size, `NanField` for a NaN/inf joint, torque or
/// IMU reading. Ranges are not checked here ([`RobotState::check`]: an out-of-range reading is
/// still the robot's state, the supervisor decides). Allocation-free.
pub fn decode(d: &[u8]) -> Result<RobotState, Fault> {
    let (header, o) = unpack_out_datagram(d)?;
    check_finite(&o)?;
    Ok(RobotState { header, ..from_wire(&o) })
}

/// What the controller sends: joint-side motor torques in model convention (N m, protocol
/// order) and the free telemetry words.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Command {
    /// Torques, protocol order, model sign (N m).
    pub torque: [f64; 10],
    /// Telemetry words shown on the robot's operator tools.
    pub telemetry: [i16; 9],
}

/// Encodes `cmd` as a controller-to-robot datagram with header `h`: torques to the wire sign,
/// clamped to the static limits (`mtc::robot::TORQUE_LIMIT`; the speed-dependent envelope,
/// `mtc::robot::clamp_torque`, is the controller's). Returns whether a torque was clamped.
/// A NaN/inf torque sends all-zero torques and returns `NanField("torque")` (the datagram is
/// still written: zero torque is the safe command). Allocation-free.
pub fn encode(cmd: &Command, h: Header, d: &mut [u8; USER_IN_DATAGRAM_LEN]) -> Result<bool, Fault> {
    let mut u = crate::cassie_udp::CassieUserIn { torque: [0.0; 10], telemetry: cmd.telemetry };
    let bad = cmd.torque.iter().any(|t| !t.is_finite());
    let mut clamped = false;
    if !bad {
        for (k, ((w, &t), &lim)) in u.torque.iter_mut().zip(&cmd.torque).zip(&TORQUE_LIMIT).enumerate() {
            let (leg, m) = (k / 5, k % 5);
            let tc = t.clamp(-lim, lim);
            clamped |= tc != t;
            *w = (sign(leg, MOTOR_JOINT.get(m).copied().unwrap_or(0)) * tc) as f32;
        }
    }
    crate::cassie_udp::pack_user_in_datagram(h, &u, d);
    if bad {
        Err(Fault::NanField("torque"))
    } else {
        Ok(clamped)
    }
}
