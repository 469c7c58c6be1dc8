//! JSON views (serde) of the core's wire types in `mtc::cassie_udp`, for `mtc sim pack-test` and
//! the Python<->Rust protocol round-trip tests. The core carries no serde; these remote
//! definitions mirror its structs field by field (same names, so the JSON keys are the fields').
use mtc::cassie_udp::{Battery, CassieOut, CassieUserIn, Drive, Leg, Pelvis, Radio, VectorNav, NUM_MOTORS, NUM_RADIO_CHANNELS, NUM_TELEMETRY};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

#[derive(Serialize, Deserialize)]
#[serde(remote = "Drive")]
struct DriveDef {
    status_word: u16,
    position: f32,
    velocity: f32,
    torque: f32,
    drive_temperature: f32,
    dc_link_voltage: f32,
    torque_limit: f32,
    gear_ratio: f32,
}

#[derive(Serialize, Deserialize)]
struct DriveW(#[serde(with = "DriveDef")] Drive);

mod drives {
    use super::*;
    pub fn serialize<S: Serializer>(d: &[Drive; 5], s: S) -> Result<S::Ok, S::Error> {
        d.map(DriveW).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[Drive; 5], D::Error> {
        Ok(<[DriveW; 5]>::deserialize(d)?.map(|w| w.0))
    }
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Leg")]
struct LegDef {
    #[serde(with = "drives")]
    drives: [Drive; 5],
    shin_position: f32,
    shin_velocity: f32,
    tarsus_position: f32,
    tarsus_velocity: f32,
    foot_position: f32,
    foot_velocity: f32,
    medulla_counter: u8,
    medulla_cpu_load: u16,
    reed_switch_state: u8,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Battery")]
struct BatteryDef {
    data_good: u8,
    state_of_charge: f32,
    voltage: [f32; 12],
    current: f32,
    temperature: [f32; 4],
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Radio")]
struct RadioDef {
    receiver_signal_good: u8,
    medulla_signal_good: u8,
    channel: [f32; NUM_RADIO_CHANNELS],
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "VectorNav")]
struct VectorNavDef {
    data_good: u8,
    vpe_status: u16,
    pressure: f32,
    temperature: f32,
    magnetic_field: [f32; 3],
    angular_velocity: [f32; 3],
    linear_acceleration: [f32; 3],
    orientation: [f32; 4],
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Pelvis")]
struct PelvisDef {
    medulla_counter: u8,
    medulla_cpu_load: u16,
    bleeder_state: u8,
    left_reed_switch_state: u8,
    right_reed_switch_state: u8,
    vtm_temperature: f32,
}

/// `cassie_out_t` as JSON (`#[serde(with = "CassieOutDef")]` on a field of type [`CassieOut`]).
#[derive(Serialize, Deserialize)]
#[serde(remote = "CassieOut")]
pub struct CassieOutDef {
    ether_cat_status: [i32; 6],
    ether_cat_notifications: [i32; 21],
    task_execution_time: f32,
    overload_counter: u32,
    cpu_temperature: f32,
    #[serde(with = "BatteryDef")]
    battery: Battery,
    #[serde(with = "RadioDef")]
    radio: Radio,
    #[serde(with = "VectorNavDef")]
    vector_nav: VectorNav,
    #[serde(with = "PelvisDef")]
    pelvis: Pelvis,
    #[serde(with = "LegDef")]
    left_leg: Leg,
    #[serde(with = "LegDef")]
    right_leg: Leg,
    is_calibrated: u8,
    messages: [i16; 4],
}

/// `cassie_user_in_t` as JSON (`#[serde(with = "CassieUserInDef")]`).
#[derive(Serialize, Deserialize)]
#[serde(remote = "CassieUserIn")]
pub struct CassieUserInDef {
    torque: [f32; NUM_MOTORS],
    telemetry: [i16; NUM_TELEMETRY],
}

/// A robot-to-controller datagram as JSON: header and payload.
#[derive(Serialize, Deserialize)]
pub struct OutFrame {
    /// Sender's sequence number.
    pub seq: u8,
    /// Last sequence number received from the peer.
    pub ack: u8,
    /// The payload.
    #[serde(with = "CassieOutDef")]
    pub data: CassieOut,
}

/// A controller-to-robot datagram as JSON: header and payload.
#[derive(Serialize, Deserialize)]
pub struct UserInFrame {
    /// Sender's sequence number.
    pub seq: u8,
    /// Last sequence number received from the peer.
    pub ack: u8,
    /// The payload.
    #[serde(with = "CassieUserInDef")]
    pub data: CassieUserIn,
}
