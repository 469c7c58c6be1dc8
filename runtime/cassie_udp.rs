//! Cassie's UDP robot link (DESIGN.md, "Robot link"): `cassie_out_t` (robot -> controller, 697-byte
//! payload) and `cassie_user_in_t` (controller -> robot, 58-byte payload), each behind a 2-byte header
//! `[own sequence number, last sequence number received from the peer]`.
//!
//! Wire format: little-endian, unpadded, every floating-point field as f32. Every offset and size of
//! DESIGN.md is a named constant below. Packing and unpacking work on fixed-size byte arrays, allocate
//! nothing and never panic; a datagram of the wrong size is rejected with [`SizeError`].
//! Units: positions rad (joint side), velocities rad/s, torques N m (joint side), gyro rad/s in the
//! pelvis frame, acceleration m/s^2 in the pelvis frame with gravity included (+9.81 on z at rest),
//! orientation a unit quaternion (w, x, y, z).

/// Header bytes in front of every payload: `[own seq, last received seq]`.
pub const HEADER_LEN: usize = 2;
/// `cassie_out_t` payload size (bytes).
pub const OUT_LEN: usize = 697;
/// `cassie_user_in_t` payload size (bytes).
pub const USER_IN_LEN: usize = 58;
/// Robot-to-controller datagram size (header + `cassie_out_t`).
pub const OUT_DATAGRAM_LEN: usize = HEADER_LEN + OUT_LEN;
/// Controller-to-robot datagram size (header + `cassie_user_in_t`).
pub const USER_IN_DATAGRAM_LEN: usize = HEADER_LEN + USER_IN_LEN;
/// The robot (or simulator) listens here.
pub const ROBOT_PORT: u16 = 25000;
/// The controller conventionally binds here.
pub const CONTROLLER_PORT: u16 = 25001;

/// Motors in `torque[]` order: L hip roll, L hip yaw, L hip pitch, L knee, L toe, then the same for R.
pub const NUM_MOTORS: usize = 10;
/// Drives per leg, in order hip roll, hip yaw, hip pitch, knee, foot (toe).
pub const DRIVES_PER_LEG: usize = 5;
/// Index of each drive within a leg (and within each half of `torque[]`).
pub const HIP_ROLL: usize = 0;
pub const HIP_YAW: usize = 1;
pub const HIP_PITCH: usize = 2;
pub const KNEE: usize = 3;
pub const FOOT: usize = 4;

// ---- cassie_user_in_t (offsets within the payload) ----
/// `torque` f32[10].
pub const USER_IN_TORQUE: usize = 0;
/// `telemetry` i16[9].
pub const USER_IN_TELEMETRY: usize = 40;
pub const NUM_TELEMETRY: usize = 9;

// ---- cassie_out_t (offsets within the payload) ----
pub const OUT_ETHERCAT_STATUS: usize = 0; // i32[6]
pub const OUT_ETHERCAT_NOTIFICATIONS: usize = 24; // i32[21]
pub const OUT_TASK_EXECUTION_TIME: usize = 108; // f32
pub const OUT_OVERLOAD_COUNTER: usize = 112; // u32
pub const OUT_CPU_TEMPERATURE: usize = 116; // f32
pub const OUT_BATTERY_DATA_GOOD: usize = 120; // u8
pub const OUT_BATTERY_STATE_OF_CHARGE: usize = 121; // f32
pub const OUT_BATTERY_VOLTAGE: usize = 125; // f32[12]
pub const OUT_BATTERY_CURRENT: usize = 173; // f32
pub const OUT_BATTERY_TEMPERATURE: usize = 177; // f32[4]
pub const OUT_RADIO_RECEIVER_SIGNAL_GOOD: usize = 193; // u8
pub const OUT_RADIO_MEDULLA_SIGNAL_GOOD: usize = 194; // u8
pub const OUT_RADIO_CHANNEL: usize = 195; // f32[16]
pub const OUT_VN_DATA_GOOD: usize = 259; // u8
pub const OUT_VN_VPE_STATUS: usize = 260; // u16
pub const OUT_VN_PRESSURE: usize = 262; // f32
pub const OUT_VN_TEMPERATURE: usize = 266; // f32
pub const OUT_VN_MAGNETIC_FIELD: usize = 270; // f32[3]
pub const OUT_VN_ANGULAR_VELOCITY: usize = 282; // f32[3]
pub const OUT_VN_LINEAR_ACCELERATION: usize = 294; // f32[3]
pub const OUT_VN_ORIENTATION: usize = 306; // f32[4] w, x, y, z
pub const OUT_PELVIS_MEDULLA_COUNTER: usize = 322; // u8
pub const OUT_PELVIS_MEDULLA_CPU_LOAD: usize = 323; // u16
pub const OUT_PELVIS_BLEEDER_STATE: usize = 325; // u8
pub const OUT_PELVIS_LEFT_REED: usize = 326; // u8
pub const OUT_PELVIS_RIGHT_REED: usize = 327; // u8
pub const OUT_PELVIS_VTM_TEMPERATURE: usize = 328; // f32
pub const OUT_LEFT_LEG: usize = 332; // leg block
pub const OUT_RIGHT_LEG: usize = 510; // leg block
pub const OUT_IS_CALIBRATED: usize = 688; // u8
pub const OUT_MESSAGES: usize = 689; // i16[4]
pub const NUM_RADIO_CHANNELS: usize = 16;
/// Radio channel holding safe torque off: a value `< 1` means the robot zeroes all torques.
pub const RADIO_STO_CHANNEL: usize = 8;

// ---- leg block (offsets within it) ----
pub const LEG_LEN: usize = 178;
pub const DRIVE_LEN: usize = 30;
pub const DRIVE_STATUS_WORD: usize = 0; // u16
pub const DRIVE_POSITION: usize = 2; // f32
pub const DRIVE_VELOCITY: usize = 6; // f32
pub const DRIVE_TORQUE: usize = 10; // f32
pub const DRIVE_TEMPERATURE: usize = 14; // f32
pub const DRIVE_DC_LINK_VOLTAGE: usize = 18; // f32
pub const DRIVE_TORQUE_LIMIT: usize = 22; // f32
pub const DRIVE_GEAR_RATIO: usize = 26; // f32
pub const LEG_SHIN_POSITION: usize = 150; // f32
pub const LEG_SHIN_VELOCITY: usize = 154;
pub const LEG_TARSUS_POSITION: usize = 158;
pub const LEG_TARSUS_VELOCITY: usize = 162;
pub const LEG_FOOT_POSITION: usize = 166;
pub const LEG_FOOT_VELOCITY: usize = 170;
pub const LEG_MEDULLA_COUNTER: usize = 174; // u8
pub const LEG_MEDULLA_CPU_LOAD: usize = 175; // u16
pub const LEG_REED_SWITCH_STATE: usize = 177; // u8

/// A datagram of the wrong size (it is dropped, as the robot does).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SizeError {
    pub expected: usize,
    pub got: usize,
}

impl std::fmt::Display for SizeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "datagram of {} bytes, expected {}", self.got, self.expected)
    }
}

/// The 2-byte datagram header.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Header {
    /// The sender's own sequence number (wrapping).
    pub seq: u8,
    /// The last sequence number the sender received from its peer.
    pub ack: u8,
}

/// Sequence-number bookkeeping of one end of the link: own counter, last received, lost packets.
#[derive(Debug, Clone, Copy, Default)]
pub struct SeqState {
    /// Next own sequence number to send.
    pub next_seq: u8,
    /// Last sequence number received from the peer.
    pub last_received: u8,
    /// Whether anything has been received yet.
    pub received_any: bool,
    /// Peer packets missed (gaps in the peer's sequence numbers), wrapping.
    pub gaps: u32,
}

impl SeqState {
    /// The header for the next outgoing datagram; advances the own counter.
    pub fn next_header(&mut self) -> Header {
        let h = Header { seq: self.next_seq, ack: self.last_received };
        self.next_seq = self.next_seq.wrapping_add(1);
        h
    }
    /// Records a received header; counts skipped sequence numbers.
    pub fn on_receive(&mut self, h: Header) {
        if self.received_any {
            let d = h.seq.wrapping_sub(self.last_received);
            if d > 1 && d < 128 {
                self.gaps = self.gaps.wrapping_add(u32::from(d - 1));
            }
        }
        self.last_received = h.seq;
        self.received_any = true;
    }
}

/// Controller-to-robot command (`cassie_user_in_t`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CassieUserIn {
    /// Joint-side motor torques (N m), order L roll, yaw, pitch, knee, toe, then R.
    pub torque: [f32; NUM_MOTORS],
    /// Free telemetry words shown on the robot's operator tools.
    pub telemetry: [i16; NUM_TELEMETRY],
}

/// One motor drive (30 bytes on the wire).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Drive {
    pub status_word: u16,
    /// Joint-side position (rad), from the motor encoder.
    pub position: f32,
    /// Joint-side velocity (rad/s), filtered.
    pub velocity: f32,
    /// Joint-side torque applied (N m).
    pub torque: f32,
    pub drive_temperature: f32,
    pub dc_link_voltage: f32,
    /// Joint-side torque limit (N m).
    pub torque_limit: f32,
    pub gear_ratio: f32,
}

/// One leg block (178 bytes on the wire).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Leg {
    /// Drives in order hip roll, hip yaw, hip pitch, knee, foot (index with [`HIP_ROLL`]...).
    pub drives: [Drive; DRIVES_PER_LEG],
    /// Knee-spring (shin) deflection (rad) and its rate (rad/s), joint encoder.
    pub shin_position: f32,
    pub shin_velocity: f32,
    /// Tarsus (ankle) joint angle (rad) and rate (rad/s), joint encoder.
    pub tarsus_position: f32,
    pub tarsus_velocity: f32,
    /// Foot (toe) joint angle (rad) and rate (rad/s), joint encoder.
    pub foot_position: f32,
    pub foot_velocity: f32,
    pub medulla_counter: u8,
    pub medulla_cpu_load: u16,
    pub reed_switch_state: u8,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Battery {
    pub data_good: u8,
    pub state_of_charge: f32,
    pub voltage: [f32; 12],
    pub current: f32,
    pub temperature: [f32; 4],
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Radio {
    pub receiver_signal_good: u8,
    pub medulla_signal_good: u8,
    /// Channels in [-1, 1]; `channel[RADIO_STO_CHANNEL] < 1` means safe torque off.
    pub channel: [f32; NUM_RADIO_CHANNELS],
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VectorNav {
    pub data_good: u8,
    pub vpe_status: u16,
    pub pressure: f32,
    pub temperature: f32,
    pub magnetic_field: [f32; 3],
    /// Gyro (rad/s), pelvis frame.
    pub angular_velocity: [f32; 3],
    /// Specific force (m/s^2), pelvis frame, gravity included (+9.81 z at rest).
    pub linear_acceleration: [f32; 3],
    /// Pelvis orientation quaternion w, x, y, z.
    pub orientation: [f32; 4],
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pelvis {
    pub medulla_counter: u8,
    pub medulla_cpu_load: u16,
    pub bleeder_state: u8,
    pub left_reed_switch_state: u8,
    pub right_reed_switch_state: u8,
    pub vtm_temperature: f32,
}

/// Robot-to-controller state (`cassie_out_t`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CassieOut {
    pub ether_cat_status: [i32; 6],
    pub ether_cat_notifications: [i32; 21],
    pub task_execution_time: f32,
    pub overload_counter: u32,
    pub cpu_temperature: f32,
    pub battery: Battery,
    pub radio: Radio,
    pub vector_nav: VectorNav,
    pub pelvis: Pelvis,
    pub left_leg: Leg,
    pub right_leg: Leg,
    pub is_calibrated: u8,
    pub messages: [i16; 4],
}

impl CassieOut {
    /// Whether the radio asks for safe torque off (`channel[8] < 1`, NaN counts as off).
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // on purpose: NaN compares false, so NaN means off
    pub fn safe_torque_off(&self) -> bool {
        !(self.radio.channel[RADIO_STO_CHANNEL] >= 1.0)
    }
}

// ---- little-endian field access on fixed arrays (offsets are constants within bounds) ----
macro_rules! rw {
    ($get:ident, $put:ident, $t:ty, $n:expr) => {
        #[inline]
        fn $get(b: &[u8], o: usize) -> $t {
            let mut a = [0u8; $n];
            a.copy_from_slice(&b[o..o + $n]);
            <$t>::from_le_bytes(a)
        }
        #[inline]
        fn $put(b: &mut [u8], o: usize, v: $t) {
            b[o..o + $n].copy_from_slice(&v.to_le_bytes());
        }
    };
}
rw!(get_f32, put_f32, f32, 4);
rw!(get_i32, put_i32, i32, 4);
rw!(get_u32, put_u32, u32, 4);
rw!(get_u16, put_u16, u16, 2);
rw!(get_i16, put_i16, i16, 2);

fn get_f32s<const N: usize>(b: &[u8], o: usize) -> [f32; N] {
    let mut a = [0f32; N];
    for (i, x) in a.iter_mut().enumerate() {
        *x = get_f32(b, o + 4 * i);
    }
    a
}
fn put_f32s(b: &mut [u8], o: usize, v: &[f32]) {
    for (i, x) in v.iter().enumerate() {
        put_f32(b, o + 4 * i, *x);
    }
}

fn pack_leg(leg: &Leg, b: &mut [u8], o: usize) {
    for (i, d) in leg.drives.iter().enumerate() {
        let p = o + i * DRIVE_LEN;
        put_u16(b, p + DRIVE_STATUS_WORD, d.status_word);
        put_f32(b, p + DRIVE_POSITION, d.position);
        put_f32(b, p + DRIVE_VELOCITY, d.velocity);
        put_f32(b, p + DRIVE_TORQUE, d.torque);
        put_f32(b, p + DRIVE_TEMPERATURE, d.drive_temperature);
        put_f32(b, p + DRIVE_DC_LINK_VOLTAGE, d.dc_link_voltage);
        put_f32(b, p + DRIVE_TORQUE_LIMIT, d.torque_limit);
        put_f32(b, p + DRIVE_GEAR_RATIO, d.gear_ratio);
    }
    put_f32(b, o + LEG_SHIN_POSITION, leg.shin_position);
    put_f32(b, o + LEG_SHIN_VELOCITY, leg.shin_velocity);
    put_f32(b, o + LEG_TARSUS_POSITION, leg.tarsus_position);
    put_f32(b, o + LEG_TARSUS_VELOCITY, leg.tarsus_velocity);
    put_f32(b, o + LEG_FOOT_POSITION, leg.foot_position);
    put_f32(b, o + LEG_FOOT_VELOCITY, leg.foot_velocity);
    b[o + LEG_MEDULLA_COUNTER] = leg.medulla_counter;
    put_u16(b, o + LEG_MEDULLA_CPU_LOAD, leg.medulla_cpu_load);
    b[o + LEG_REED_SWITCH_STATE] = leg.reed_switch_state;
}

fn unpack_leg(b: &[u8], o: usize) -> Leg {
    let mut leg = Leg::default();
    for (i, d) in leg.drives.iter_mut().enumerate() {
        let p = o + i * DRIVE_LEN;
        *d = Drive {
            status_word: get_u16(b, p + DRIVE_STATUS_WORD),
            position: get_f32(b, p + DRIVE_POSITION),
            velocity: get_f32(b, p + DRIVE_VELOCITY),
            torque: get_f32(b, p + DRIVE_TORQUE),
            drive_temperature: get_f32(b, p + DRIVE_TEMPERATURE),
            dc_link_voltage: get_f32(b, p + DRIVE_DC_LINK_VOLTAGE),
            torque_limit: get_f32(b, p + DRIVE_TORQUE_LIMIT),
            gear_ratio: get_f32(b, p + DRIVE_GEAR_RATIO),
        };
    }
    leg.shin_position = get_f32(b, o + LEG_SHIN_POSITION);
    leg.shin_velocity = get_f32(b, o + LEG_SHIN_VELOCITY);
    leg.tarsus_position = get_f32(b, o + LEG_TARSUS_POSITION);
    leg.tarsus_velocity = get_f32(b, o + LEG_TARSUS_VELOCITY);
    leg.foot_position = get_f32(b, o + LEG_FOOT_POSITION);
    leg.foot_velocity = get_f32(b, o + LEG_FOOT_VELOCITY);
    leg.medulla_counter = b[o + LEG_MEDULLA_COUNTER];
    leg.medulla_cpu_load = get_u16(b, o + LEG_MEDULLA_CPU_LOAD);
    leg.reed_switch_state = b[o + LEG_REED_SWITCH_STATE];
    leg
}

/// Packs a `cassie_out_t` payload.
pub fn pack_out(s: &CassieOut, b: &mut [u8; OUT_LEN]) {
    for (i, v) in s.ether_cat_status.iter().enumerate() {
        put_i32(b, OUT_ETHERCAT_STATUS + 4 * i, *v);
    }
    for (i, v) in s.ether_cat_notifications.iter().enumerate() {
        put_i32(b, OUT_ETHERCAT_NOTIFICATIONS + 4 * i, *v);
    }
    put_f32(b, OUT_TASK_EXECUTION_TIME, s.task_execution_time);
    put_u32(b, OUT_OVERLOAD_COUNTER, s.overload_counter);
    put_f32(b, OUT_CPU_TEMPERATURE, s.cpu_temperature);
    b[OUT_BATTERY_DATA_GOOD] = s.battery.data_good;
    put_f32(b, OUT_BATTERY_STATE_OF_CHARGE, s.battery.state_of_charge);
    put_f32s(b, OUT_BATTERY_VOLTAGE, &s.battery.voltage);
    put_f32(b, OUT_BATTERY_CURRENT, s.battery.current);
    put_f32s(b, OUT_BATTERY_TEMPERATURE, &s.battery.temperature);
    b[OUT_RADIO_RECEIVER_SIGNAL_GOOD] = s.radio.receiver_signal_good;
    b[OUT_RADIO_MEDULLA_SIGNAL_GOOD] = s.radio.medulla_signal_good;
    put_f32s(b, OUT_RADIO_CHANNEL, &s.radio.channel);
    let vn = &s.vector_nav;
    b[OUT_VN_DATA_GOOD] = vn.data_good;
    put_u16(b, OUT_VN_VPE_STATUS, vn.vpe_status);
    put_f32(b, OUT_VN_PRESSURE, vn.pressure);
    put_f32(b, OUT_VN_TEMPERATURE, vn.temperature);
    put_f32s(b, OUT_VN_MAGNETIC_FIELD, &vn.magnetic_field);
    put_f32s(b, OUT_VN_ANGULAR_VELOCITY, &vn.angular_velocity);
    put_f32s(b, OUT_VN_LINEAR_ACCELERATION, &vn.linear_acceleration);
    put_f32s(b, OUT_VN_ORIENTATION, &vn.orientation);
    let p = &s.pelvis;
    b[OUT_PELVIS_MEDULLA_COUNTER] = p.medulla_counter;
    put_u16(b, OUT_PELVIS_MEDULLA_CPU_LOAD, p.medulla_cpu_load);
    b[OUT_PELVIS_BLEEDER_STATE] = p.bleeder_state;
    b[OUT_PELVIS_LEFT_REED] = p.left_reed_switch_state;
    b[OUT_PELVIS_RIGHT_REED] = p.right_reed_switch_state;
    put_f32(b, OUT_PELVIS_VTM_TEMPERATURE, p.vtm_temperature);
    pack_leg(&s.left_leg, b, OUT_LEFT_LEG);
    pack_leg(&s.right_leg, b, OUT_RIGHT_LEG);
    b[OUT_IS_CALIBRATED] = s.is_calibrated;
    for (i, v) in s.messages.iter().enumerate() {
        put_i16(b, OUT_MESSAGES + 2 * i, *v);
    }
}

/// Unpacks a `cassie_out_t` payload; wrong size rejected.
pub fn unpack_out(b: &[u8]) -> Result<CassieOut, SizeError> {
    if b.len() != OUT_LEN {
        return Err(SizeError { expected: OUT_LEN, got: b.len() });
    }
    let mut s = CassieOut::default();
    for (i, v) in s.ether_cat_status.iter_mut().enumerate() {
        *v = get_i32(b, OUT_ETHERCAT_STATUS + 4 * i);
    }
    for (i, v) in s.ether_cat_notifications.iter_mut().enumerate() {
        *v = get_i32(b, OUT_ETHERCAT_NOTIFICATIONS + 4 * i);
    }
    s.task_execution_time = get_f32(b, OUT_TASK_EXECUTION_TIME);
    s.overload_counter = get_u32(b, OUT_OVERLOAD_COUNTER);
    s.cpu_temperature = get_f32(b, OUT_CPU_TEMPERATURE);
    s.battery = Battery {
        data_good: b[OUT_BATTERY_DATA_GOOD],
        state_of_charge: get_f32(b, OUT_BATTERY_STATE_OF_CHARGE),
        voltage: get_f32s(b, OUT_BATTERY_VOLTAGE),
        current: get_f32(b, OUT_BATTERY_CURRENT),
        temperature: get_f32s(b, OUT_BATTERY_TEMPERATURE),
    };
    s.radio = Radio {
        receiver_signal_good: b[OUT_RADIO_RECEIVER_SIGNAL_GOOD],
        medulla_signal_good: b[OUT_RADIO_MEDULLA_SIGNAL_GOOD],
        channel: get_f32s(b, OUT_RADIO_CHANNEL),
    };
    s.vector_nav = VectorNav {
        data_good: b[OUT_VN_DATA_GOOD],
        vpe_status: get_u16(b, OUT_VN_VPE_STATUS),
        pressure: get_f32(b, OUT_VN_PRESSURE),
        temperature: get_f32(b, OUT_VN_TEMPERATURE),
        magnetic_field: get_f32s(b, OUT_VN_MAGNETIC_FIELD),
        angular_velocity: get_f32s(b, OUT_VN_ANGULAR_VELOCITY),
        linear_acceleration: get_f32s(b, OUT_VN_LINEAR_ACCELERATION),
        orientation: get_f32s(b, OUT_VN_ORIENTATION),
    };
    s.pelvis = Pelvis {
        medulla_counter: b[OUT_PELVIS_MEDULLA_COUNTER],
        medulla_cpu_load: get_u16(b, OUT_PELVIS_MEDULLA_CPU_LOAD),
        bleeder_state: b[OUT_PELVIS_BLEEDER_STATE],
        left_reed_switch_state: b[OUT_PELVIS_LEFT_REED],
        right_reed_switch_state: b[OUT_PELVIS_RIGHT_REED],
        vtm_temperature: get_f32(b, OUT_PELVIS_VTM_TEMPERATURE),
    };
    s.left_leg = unpack_leg(b, OUT_LEFT_LEG);
    s.right_leg = unpack_leg(b, OUT_RIGHT_LEG);
    s.is_calibrated = b[OUT_IS_CALIBRATED];
    for (i, v) in s.messages.iter_mut().enumerate() {
        *v = get_i16(b, OUT_MESSAGES + 2 * i);
    }
    Ok(s)
}

/// Packs a `cassie_user_in_t` payload.
pub fn pack_user_in(u: &CassieUserIn, b: &mut [u8; USER_IN_LEN]) {
    put_f32s(b, USER_IN_TORQUE, &u.torque);
    for (i, v) in u.telemetry.iter().enumerate() {
        put_i16(b, USER_IN_TELEMETRY + 2 * i, *v);
    }
}

/// Unpacks a `cassie_user_in_t` payload; wrong size rejected.
pub fn unpack_user_in(b: &[u8]) -> Result<CassieUserIn, SizeError> {
    if b.len() != USER_IN_LEN {
        return Err(SizeError { expected: USER_IN_LEN, got: b.len() });
    }
    let mut u = CassieUserIn { torque: get_f32s(b, USER_IN_TORQUE), ..Default::default() };
    for (i, v) in u.telemetry.iter_mut().enumerate() {
        *v = get_i16(b, USER_IN_TELEMETRY + 2 * i);
    }
    Ok(u)
}

fn split_header(d: &[u8], payload: usize) -> Result<(Header, &[u8]), SizeError> {
    if d.len() != HEADER_LEN + payload {
        return Err(SizeError { expected: HEADER_LEN + payload, got: d.len() });
    }
    Ok((Header { seq: d[0], ack: d[1] }, &d[HEADER_LEN..]))
}

/// Writes the header into the first two bytes of `d`; returns the payload part.
fn put_header(h: Header, d: &mut [u8]) -> &mut [u8] {
    if let Some(([seq, ack], rest)) = d.split_first_chunk_mut::<HEADER_LEN>() {
        (*seq, *ack) = (h.seq, h.ack);
        rest
    } else {
        &mut []
    }
}

/// Packs a full robot-to-controller datagram (header + `cassie_out_t`).
pub fn pack_out_datagram(h: Header, s: &CassieOut, d: &mut [u8; OUT_DATAGRAM_LEN]) {
    if let Some(p) = put_header(h, d).first_chunk_mut::<OUT_LEN>() {
        pack_out(s, p); // in place: always taken, the sizes are constants
    }
}

/// Unpacks a robot-to-controller datagram; wrong size rejected.
pub fn unpack_out_datagram(d: &[u8]) -> Result<(Header, CassieOut), SizeError> {
    let (h, p) = split_header(d, OUT_LEN)?;
    Ok((h, unpack_out(p)?))
}

/// Packs a full controller-to-robot datagram (header + `cassie_user_in_t`).
pub fn pack_user_in_datagram(h: Header, u: &CassieUserIn, d: &mut [u8; USER_IN_DATAGRAM_LEN]) {
    if let Some(p) = put_header(h, d).first_chunk_mut::<USER_IN_LEN>() {
        pack_user_in(u, p); // in place: always taken, the sizes are constants
    }
}

/// Unpacks a controller-to-robot datagram; wrong size rejected.
pub fn unpack_user_in_datagram(d: &[u8]) -> Result<(Header, CassieUserIn), SizeError> {
    let (h, p) = split_header(d, USER_IN_LEN)?;
    Ok((h, unpack_user_in(p)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_sizes_add_up() {
        // leg: five 30-byte drives (u16 + 7 f32), six f32, u8, u16, u8
        assert_eq!(DRIVE_LEN, 2 + 7 * 4);
        assert_eq!(LEG_LEN, 5 * DRIVE_LEN + 6 * 4 + 1 + 2 + 1);
        assert_eq!(OUT_RIGHT_LEG, OUT_LEFT_LEG + LEG_LEN);
        assert_eq!(OUT_IS_CALIBRATED, OUT_RIGHT_LEG + LEG_LEN);
        assert_eq!(OUT_LEN, OUT_MESSAGES + 4 * 2);
        assert_eq!(USER_IN_LEN, USER_IN_TELEMETRY + NUM_TELEMETRY * 2);
    }

    #[test]
    fn header_sequence_and_gaps() {
        let mut s = SeqState::default();
        assert_eq!(s.next_header(), Header { seq: 0, ack: 0 });
        s.on_receive(Header { seq: 254, ack: 0 });
        s.on_receive(Header { seq: 1, ack: 0 }); // 255 and 0 missed
        assert_eq!(s.gaps, 2);
        assert_eq!(s.next_header(), Header { seq: 1, ack: 1 });
        s.next_seq = 255;
        assert_eq!(s.next_header().seq, 255);
        assert_eq!(s.next_header().seq, 0);
    }

    #[test]
    fn wrong_sizes_rejected() {
        assert!(unpack_out(&[0u8; OUT_LEN - 1]).is_err());
        assert!(unpack_out_datagram(&[0u8; OUT_LEN]).is_err());
        assert_eq!(
            unpack_user_in_datagram(&[0u8; 61]),
            Err(SizeError { expected: USER_IN_DATAGRAM_LEN, got: 61 })
        );
        assert!(unpack_user_in(&[0u8; USER_IN_LEN]).is_ok());
    }

    #[test]
    fn user_in_bytes_at_design_offsets() {
        let mut u = CassieUserIn::default();
        u.torque[9] = 1.5;
        u.telemetry[8] = -2;
        let mut d = [0u8; USER_IN_DATAGRAM_LEN];
        pack_user_in_datagram(Header { seq: 7, ack: 9 }, &u, &mut d);
        assert_eq!(&d[..2], &[7, 9]);
        assert_eq!(&d[2 + 36..2 + 40], &1.5f32.to_le_bytes());
        assert_eq!(&d[2 + 56..2 + 58], &(-2i16).to_le_bytes());
        assert_eq!(unpack_user_in_datagram(&d).unwrap(), (Header { seq: 7, ack: 9 }, u));
    }

    #[test]
    fn out_bytes_at_design_offsets() {
        let mut s = CassieOut::default();
        s.radio.channel[8] = 0.5;
        s.vector_nav.orientation = [1.0, 0.0, 0.0, 0.25];
        s.right_leg.drives[FOOT].gear_ratio = 50.0;
        s.right_leg.reed_switch_state = 3;
        s.messages[3] = 77;
        let mut b = [0u8; OUT_LEN];
        pack_out(&s, &mut b);
        assert_eq!(&b[195 + 32..195 + 36], &0.5f32.to_le_bytes());
        assert_eq!(&b[306 + 12..306 + 16], &0.25f32.to_le_bytes());
        assert_eq!(&b[510 + 4 * 30 + 26..510 + 4 * 30 + 30], &50f32.to_le_bytes());
        assert_eq!(b[510 + 177], 3);
        assert_eq!(&b[695..697], &77i16.to_le_bytes());
        assert!(s.safe_torque_off());
        assert_eq!(unpack_out(&b).unwrap(), s);
    }
}
