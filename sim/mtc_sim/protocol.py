"""Cassie's UDP robot link (DESIGN.md, "Robot link"), Python side; same layout as runtime/cassie_udp.rs.

The layout (every struct, field offset, type and size) is read from ``protocol.structs`` of
``generated/robot/cassie_robot.json`` (from ``codegen/cassie.yaml``): the offsets exist once.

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

from . import robot as R

_CODES = {"u8": "B", "u16": "H", "i16": "h", "i32": "i", "u32": "I", "f32": "f"}
_STRUCTS = R.PROTOCOL["structs"]


def _layout(name):
    """The layout of struct ``name`` from the JSON: (field, offset, code, count) for numbers (count 0 =
    a scalar), (field, offset, sub-layout, count, block size) for nested structs (count 0 = one block)."""
    out = []
    for fname, off, typ, count in _STRUCTS[name]["fields"]:
        if typ in _CODES:
            out.append((fname, off, _CODES[typ], count))
        else:
            out.append((fname, off, _layout(typ), count, _STRUCTS[typ]["size"]))
    return out


def _offset(struct, *path):
    """Byte offset of a field path (``_offset("cassie_out_t", "radio", "channel")``) from the JSON."""
    off = 0
    for f in path:
        row = next(r for r in _STRUCTS[struct]["fields"] if r[0] == f)
        off += row[1]
        struct = row[2]
    return off


HEADER_LEN = R.PROTOCOL["header_len"]
OUT_LEN = _STRUCTS["cassie_out_t"]["size"]
USER_IN_LEN = _STRUCTS["cassie_user_in_t"]["size"]
OUT_DATAGRAM_LEN = HEADER_LEN + OUT_LEN
USER_IN_DATAGRAM_LEN = HEADER_LEN + USER_IN_LEN
ROBOT_PORT = R.PROTOCOL["robot_port"]
CONTROLLER_PORT = R.PROTOCOL["controller_port"]

NUM_MOTORS = len(R.GEAR)
DRIVES_PER_LEG = NUM_MOTORS // 2
MOTOR_NAMES = tuple(R.RAW["motor_names"])
NUM_RADIO_CHANNELS = next(r[3] for r in _STRUCTS["radio"]["fields"] if r[0] == "channel")
RADIO_STO_CHANNEL = R.PROTOCOL["radio_sto_channel"]  # channel[8] < 1: safe torque off

# cassie_user_in_t
USER_IN_TORQUE = _offset("cassie_user_in_t", "torque")  # f32[10]
USER_IN_TELEMETRY = _offset("cassie_user_in_t", "telemetry")  # i16[9]
NUM_TELEMETRY = next(r[3] for r in _STRUCTS["cassie_user_in_t"]["fields"] if r[0] == "telemetry")

# cassie_out_t (offsets within the payload)
OUT_TASK_EXECUTION_TIME = _offset("cassie_out_t", "task_execution_time")
OUT_BATTERY = _offset("cassie_out_t", "battery")
OUT_RADIO = _offset("cassie_out_t", "radio")
OUT_RADIO_CHANNEL = _offset("cassie_out_t", "radio", "channel")
OUT_VECTOR_NAV = _offset("cassie_out_t", "vector_nav")
OUT_VN_ANGULAR_VELOCITY = _offset("cassie_out_t", "vector_nav", "angular_velocity")
OUT_VN_LINEAR_ACCELERATION = _offset("cassie_out_t", "vector_nav", "linear_acceleration")
OUT_VN_ORIENTATION = _offset("cassie_out_t", "vector_nav", "orientation")
OUT_LEFT_LEG = _offset("cassie_out_t", "left_leg")
OUT_RIGHT_LEG = _offset("cassie_out_t", "right_leg")
OUT_IS_CALIBRATED = _offset("cassie_out_t", "is_calibrated")

# leg block
LEG_LEN = _STRUCTS["leg"]["size"]
DRIVE_LEN = _STRUCTS["drive"]["size"]
DRIVE_STATUS_WORD = _offset("drive", "status_word")
DRIVE_POSITION = _offset("drive", "position")  # then velocity, torque, driveTemperature, dcLinkVoltage, torqueLimit, gearRatio (f32)
LEG_JOINTS = _offset("leg", "shin_position")  # shin pos, shin vel, tarsus pos, tarsus vel, foot pos, foot vel (f32)

DRIVE_LAYOUT = _layout("drive")
LEG_LAYOUT = _layout("leg")
OUT_LAYOUT = _layout("cassie_out_t")
USER_IN_LAYOUT = _layout("cassie_user_in_t")


def _check_views():
    """The numpy views of :class:`OutBuffer` assume runs of adjacent f32 fields: check them on the layout."""
    drive = [r[0] for r in _STRUCTS["drive"]["fields"]]
    f = {r[0]: (r[1], r[2]) for r in _STRUCTS["drive"]["fields"]}
    run = drive[drive.index("position"):]
    assert [f[n] for n in run] == [(DRIVE_POSITION + 4 * k, "f32") for k in range(len(run))] and len(run) == 7, run
    leg = {r[0]: (r[1], r[2]) for r in _STRUCTS["leg"]["fields"]}
    names = ["shin_position", "shin_velocity", "tarsus_position", "tarsus_velocity", "foot_position", "foot_velocity"]
    assert [leg[n] for n in names] == [(LEG_JOINTS + 4 * k, "f32") for k in range(6)], names
    assert OUT_VN_LINEAR_ACCELERATION == OUT_VN_ANGULAR_VELOCITY + 12 and OUT_VN_ORIENTATION == OUT_VN_ANGULAR_VELOCITY + 24
    assert OUT_RIGHT_LEG == OUT_LEFT_LEG + LEG_LEN


_check_views()

_INTS = {"B", "H", "h", "i", "I"}


def _blocks(entry, base):
    """(index or None, offset) of each block of a nested-struct entry."""
    _, off, _, count, size = entry
    if count:
        return [(i, base + off + i * size) for i in range(count)]
    return [(None, base + off)]


def _fields(layout, base=0):
    """Flattened (path, offset, code, count) of a layout (for offset tables and tests)."""
    for entry in layout:
        if len(entry) == 5:
            for i, b in _blocks(entry, base):
                for p, o, c, n in _fields(entry[2], b):
                    yield ((entry[0],) if i is None else (entry[0], i)) + p, o, c, n
        else:
            name, off, code, n = entry
            yield (name,), base + off, code, n


def _unpack(layout, buf: bytes, base: int = 0) -> dict:
    out = {}
    for entry in layout:
        if len(entry) == 5:
            blocks = [_unpack(entry[2], buf, b) for _, b in _blocks(entry, base)]
            out[entry[0]] = blocks if entry[3] else blocks[0]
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
        if len(entry) == 5:
            blocks = _blocks(entry, base)
            if entry[3]:
                if len(v) != len(blocks):
                    raise ValueError("%s%s: expected %d blocks" % (where, name, len(blocks)))
                for i, b in blocks:
                    _pack_into(entry[2], buf, v[i], b, "%s%s[%d]." % (where, name, i))
            else:
                _pack_into(entry[2], buf, v, blocks[0][1], where + name + ".")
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


_TORQUE = struct.Struct("<BB%df" % NUM_MOTORS)
assert USER_IN_TORQUE == 0 and HEADER_LEN == 2  # _TORQUE reads header + torques in one go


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
