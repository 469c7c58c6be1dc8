"""Cassie's UDP robot link (DESIGN.md, "Robot link"), Python side; same layout as runtime/cassie_udp.rs.

Each datagram is a 2-byte header ``[own seq (u8, wrapping), last seq received from the peer]`` and a
payload: ``cassie_out_t`` (697 bytes, robot -> controller) or ``cassie_user_in_t`` (58 bytes,
controller -> robot). Little-endian, unpadded, float fields as float32.

Field names are the snake_case names of the Rust structs, so a JSON dump of ``mtc::cassie_udp::CassieOut``
(serde) and :func:`unpack_out` give the same nested dict.

Two ways to fill a packet:

* :func:`pack_out` / :func:`unpack_out`: struct-based, field by field from/to nested dicts (reference).
* :class:`OutBuffer`: numpy views straight into a reusable ``bytearray`` (what the simulator uses per step).
"""
from __future__ import annotations

import struct

import numpy as np

HEADER_LEN = 2
OUT_LEN = 697
USER_IN_LEN = 58
OUT_DATAGRAM_LEN = HEADER_LEN + OUT_LEN
USER_IN_DATAGRAM_LEN = HEADER_LEN + USER_IN_LEN
ROBOT_PORT = 25000
CONTROLLER_PORT = 25001

NUM_MOTORS = 10
DRIVES_PER_LEG = 5
MOTOR_NAMES = ("hip_roll", "hip_yaw", "hip_pitch", "knee", "toe")
NUM_RADIO_CHANNELS = 16
RADIO_STO_CHANNEL = 8  # channel[8] < 1: safe torque off

# cassie_user_in_t
USER_IN_TORQUE = 0  # f32[10]
USER_IN_TELEMETRY = 40  # i16[9]
NUM_TELEMETRY = 9

# cassie_out_t (offsets within the payload)
OUT_ETHERCAT_STATUS = 0
OUT_ETHERCAT_NOTIFICATIONS = 24
OUT_TASK_EXECUTION_TIME = 108
OUT_OVERLOAD_COUNTER = 112
OUT_CPU_TEMPERATURE = 116
OUT_BATTERY = 120
OUT_RADIO = 193
OUT_RADIO_CHANNEL = 195
OUT_VECTOR_NAV = 259
OUT_VN_ANGULAR_VELOCITY = 282
OUT_VN_LINEAR_ACCELERATION = 294
OUT_VN_ORIENTATION = 306
OUT_PELVIS = 322
OUT_LEFT_LEG = 332
OUT_RIGHT_LEG = 510
OUT_IS_CALIBRATED = 688
OUT_MESSAGES = 689

# leg block
LEG_LEN = 178
DRIVE_LEN = 30
DRIVE_STATUS_WORD = 0
DRIVE_POSITION = 2  # then velocity, torque, driveTemperature, dcLinkVoltage, torqueLimit, gearRatio (f32)
LEG_JOINTS = 150  # shin pos, shin vel, tarsus pos, tarsus vel, foot pos, foot vel (f32)
LEG_MEDULLA_COUNTER = 174
LEG_MEDULLA_CPU_LOAD = 175
LEG_REED_SWITCH_STATE = 177

# (name, offset, struct code, count (0 = scalar)) or (name, offset, sub-layout)
DRIVE_LAYOUT = [
    ("status_word", 0, "H", 0),
    ("position", 2, "f", 0),
    ("velocity", 6, "f", 0),
    ("torque", 10, "f", 0),
    ("drive_temperature", 14, "f", 0),
    ("dc_link_voltage", 18, "f", 0),
    ("torque_limit", 22, "f", 0),
    ("gear_ratio", 26, "f", 0),
]
LEG_LAYOUT = [
    ("drives", 0, [DRIVE_LAYOUT] * DRIVES_PER_LEG),
    ("shin_position", 150, "f", 0),
    ("shin_velocity", 154, "f", 0),
    ("tarsus_position", 158, "f", 0),
    ("tarsus_velocity", 162, "f", 0),
    ("foot_position", 166, "f", 0),
    ("foot_velocity", 170, "f", 0),
    ("medulla_counter", 174, "B", 0),
    ("medulla_cpu_load", 175, "H", 0),
    ("reed_switch_state", 177, "B", 0),
]
OUT_LAYOUT = [
    ("ether_cat_status", 0, "i", 6),
    ("ether_cat_notifications", 24, "i", 21),
    ("task_execution_time", 108, "f", 0),
    ("overload_counter", 112, "I", 0),
    ("cpu_temperature", 116, "f", 0),
    ("battery", 120, [
        ("data_good", 0, "B", 0),
        ("state_of_charge", 1, "f", 0),
        ("voltage", 5, "f", 12),
        ("current", 53, "f", 0),
        ("temperature", 57, "f", 4),
    ]),
    ("radio", 193, [
        ("receiver_signal_good", 0, "B", 0),
        ("medulla_signal_good", 1, "B", 0),
        ("channel", 2, "f", 16),
    ]),
    ("vector_nav", 259, [
        ("data_good", 0, "B", 0),
        ("vpe_status", 1, "H", 0),
        ("pressure", 3, "f", 0),
        ("temperature", 7, "f", 0),
        ("magnetic_field", 11, "f", 3),
        ("angular_velocity", 23, "f", 3),
        ("linear_acceleration", 35, "f", 3),
        ("orientation", 47, "f", 4),
    ]),
    ("pelvis", 322, [
        ("medulla_counter", 0, "B", 0),
        ("medulla_cpu_load", 1, "H", 0),
        ("bleeder_state", 3, "B", 0),
        ("left_reed_switch_state", 4, "B", 0),
        ("right_reed_switch_state", 5, "B", 0),
        ("vtm_temperature", 6, "f", 0),
    ]),
    ("left_leg", OUT_LEFT_LEG, LEG_LAYOUT),
    ("right_leg", OUT_RIGHT_LEG, LEG_LAYOUT),
    ("is_calibrated", 688, "B", 0),
    ("messages", 689, "h", 4),
]
USER_IN_LAYOUT = [("torque", 0, "f", 10), ("telemetry", 40, "h", 9)]

_INTS = {"B", "H", "h", "i", "I"}


def _fields(layout, base=0):
    """Flattened (path, offset, code, count) of a layout (for offset tables and tests)."""
    for entry in layout:
        if len(entry) == 3:
            name, off, sub = entry
            if sub and isinstance(sub[0], list):  # array of blocks (drives)
                for i, s in enumerate(sub):
                    for p, o, c, n in _fields(s, base + off + i * DRIVE_LEN):
                        yield (name, i) + p, o, c, n
            else:
                for p, o, c, n in _fields(sub, base + off):
                    yield (name,) + p, o, c, n
        else:
            name, off, code, n = entry
            yield (name,), base + off, code, n


def _unpack(layout, buf: bytes, base: int = 0) -> dict:
    out = {}
    for entry in layout:
        if len(entry) == 3:
            name, off, sub = entry
            if sub and isinstance(sub[0], list):
                out[name] = [_unpack(s, buf, base + off + i * DRIVE_LEN) for i, s in enumerate(sub)]
            else:
                out[name] = _unpack(sub, buf, base + off)
        else:
            name, off, code, n = entry
            v = struct.unpack_from("<%d%s" % (max(n, 1), code), buf, base + off)
            out[name] = list(v) if n else v[0]
    return out


def _pack_into(layout, buf: bytearray, values: dict, base: int = 0, where: str = ""):
    for entry in layout:
        name = entry[0]
        if name not in values:
            raise ValueError("%s%s: missing" % (where, name))
        v = values[name]
        if len(entry) == 3:
            _, off, sub = entry
            if sub and isinstance(sub[0], list):
                if len(v) != len(sub):
                    raise ValueError("%s%s: expected %d blocks" % (where, name, len(sub)))
                for i, s in enumerate(sub):
                    _pack_into(s, buf, v[i], base + off + i * DRIVE_LEN, "%s%s[%d]." % (where, name, i))
            else:
                _pack_into(sub, buf, v, base + off, where + name + ".")
        else:
            _, off, code, n = entry
            if n:
                if len(v) != n:
                    raise ValueError("%s%s: expected %d values, got %d" % (where, name, n, len(v)))
                struct.pack_into("<%d%s" % (n, code), buf, base + off, *v)
            else:
                struct.pack_into("<" + code, buf, base + off, v)


def _pack(layout, size: int, values: dict) -> bytes:
    buf = bytearray(size)
    _pack_into(layout, buf, values)
    return bytes(buf)


def unpack_out(payload: bytes) -> dict:
    """cassie_out_t payload (697 bytes) -> nested dict (Rust serde names)."""
    if len(payload) != OUT_LEN:
        raise ValueError("cassie_out_t: %d bytes, expected %d" % (len(payload), OUT_LEN))
    return _unpack(OUT_LAYOUT, payload)


def pack_out(values: dict) -> bytes:
    """Nested dict (as from :func:`unpack_out`) -> cassie_out_t payload."""
    return _pack(OUT_LAYOUT, OUT_LEN, values)


def unpack_user_in(payload: bytes) -> dict:
    if len(payload) != USER_IN_LEN:
        raise ValueError("cassie_user_in_t: %d bytes, expected %d" % (len(payload), USER_IN_LEN))
    return _unpack(USER_IN_LAYOUT, payload)


def pack_user_in(values: dict) -> bytes:
    return _pack(USER_IN_LAYOUT, USER_IN_LEN, values)


def zero_out() -> dict:
    """A cassie_out_t dict with every field zero."""
    return unpack_out(bytes(OUT_LEN))


_TORQUE = struct.Struct("<BB10f")


def parse_command(datagram: bytes):
    """Controller datagram -> (seq, ack, torques tuple) or None when its size is wrong."""
    if len(datagram) != USER_IN_DATAGRAM_LEN:
        return None
    return _TORQUE.unpack_from(datagram, 0)


def command_datagram(seq: int, ack: int, torque) -> bytes:
    """Controller-side helper: header + cassie_user_in_t with zero telemetry."""
    buf = bytearray(USER_IN_DATAGRAM_LEN)
    _TORQUE.pack_into(buf, 0, seq & 0xFF, ack & 0xFF, *[float(t) for t in torque])
    return bytes(buf)


class OutBuffer:
    """A reusable robot-to-controller datagram (header + cassie_out_t) with numpy views on its fields.

    ``drives[leg, drive, k]`` are the seven f32 of each drive (k: position, velocity, torque,
    driveTemperature, dcLinkVoltage, torqueLimit, gearRatio); ``leg_joints[leg, k]`` the six f32 at +150.
    Writing a view writes float32 bytes into ``buf``; ``bytes(buf)`` or ``buf`` goes on the wire.
    """

    def __init__(self):
        self.buf = bytearray(OUT_DATAGRAM_LEN)
        b, h = self.buf, HEADER_LEN

        def f32(off, shape, strides=None):
            return np.ndarray(shape, dtype="<f4", buffer=b, offset=h + off, strides=strides)

        self.radio = f32(OUT_RADIO_CHANNEL, (NUM_RADIO_CHANNELS,))
        self.gyro = f32(OUT_VN_ANGULAR_VELOCITY, (3,))
        self.accel = f32(OUT_VN_LINEAR_ACCELERATION, (3,))
        self.quat = f32(OUT_VN_ORIENTATION, (4,))
        self.imu = f32(OUT_VN_ANGULAR_VELOCITY, (10,))  # gyro, accel, quat: contiguous 282..322
        self.drives = f32(OUT_LEFT_LEG + DRIVE_POSITION, (2, DRIVES_PER_LEG, 7), (LEG_LEN, DRIVE_LEN, 4))
        self.leg_joints = f32(OUT_LEFT_LEG + LEG_JOINTS, (2, 6), (LEG_LEN, 4))
        self.status_words = np.ndarray((2, DRIVES_PER_LEG), dtype="<u2", buffer=b,
                                       offset=h + OUT_LEFT_LEG + DRIVE_STATUS_WORD, strides=(LEG_LEN, DRIVE_LEN))
        self.task_time = f32(OUT_TASK_EXECUTION_TIME, (1,))

    def set_header(self, seq: int, ack: int):
        self.buf[0] = seq & 0xFF
        self.buf[1] = ack & 0xFF

    def set_u8(self, off: int, v: int):
        self.buf[HEADER_LEN + off] = v & 0xFF

    def set_struct(self, off: int, fmt: str, *v):
        struct.pack_into(fmt, self.buf, HEADER_LEN + off, *v)
