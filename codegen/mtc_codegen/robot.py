"""Cassie's robot facts, from the one list `codegen/cassie.yaml`, and the copies generated from it.

`load()` reads and checks the spec and returns a :class:`Robot` with the derived numbers (joint-side
no-load speeds, encoder resolutions, flattened protocol offsets). `mtc gen` runs `generate_global`,
which writes

* `generated/robot/cassie_robot.rs`: Rust constants for the core crate (`include!`d by it);
* `generated/robot/cassie_robot.json`: the same facts for the simulator and other Python users.

Both open with the DO-NOT-EDIT banner (generator, sha256 of `codegen/cassie.yaml`).
Bad input (a missing key, a wrong shape, fields that do not tile a struct) raises :class:`SpecError`
naming the key.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .banner import banner, sha256_of

SPEC = Path(__file__).resolve().parent.parent / "cassie.yaml"
GENERATOR = "mtc_codegen.robot"
PRIMITIVES = {"u8": 1, "u16": 2, "i16": 2, "i32": 4, "u32": 4, "f32": 4}
LEGS = ("left", "right")
MOTOR_NAMES = ("hip_roll", "hip_yaw", "hip_pitch", "knee", "toe")
JOINT_NAMES = ("hip_roll", "hip_yaw", "hip_pitch", "knee", "shin", "tarsus", "toe")


class SpecError(ValueError):
    """The robot spec is malformed (message: `codegen/cassie.yaml: key: problem`)."""


def _err(key, msg):
    return SpecError("%s: %s: %s" % (SPEC.name if SPEC else "cassie.yaml", key, msg))


@dataclass
class Robot:
    """Cassie's facts, both legs, protocol order (L then R) where a list has 10 entries."""

    raw: dict
    gear: list            # (10,) motor gear ratios
    torque_limit: list    # (10,) joint-side N m
    no_load_speed: list   # (10,) joint-side rad/s at which the torque limit reaches 0 (w_max / gear)
    motor_encoder_bits: list  # (10,) bits per motor revolution
    rotor_inertia: list   # (10,) kg m^2, motor side
    joint_encoder_bits: list  # (3,) shin, tarsus, toe: bits per joint revolution
    wire_sign: list       # [leg][joint] (2 x 7): wire = sign * model + offset
    wire_offset: list     # [leg][joint] (2 x 7), rad
    joint_range: list     # [leg][joint] -> [lo, hi] in the wire convention (rad)
    stand_wire: list      # [leg][joint] nominal standing pose, wire convention (rad)
    outputs: list
    protocol: dict = field(default_factory=dict)

    def to_wire(self, leg: int, joint: int, model_angle: float) -> float:
        return self.wire_sign[leg][joint] * model_angle + self.wire_offset[leg][joint]

    def to_model(self, leg: int, joint: int, wire_angle: float) -> float:
        return (wire_angle - self.wire_offset[leg][joint]) * self.wire_sign[leg][joint]

    def range_model(self, leg: int, joint: int):
        """Joint range in the model (SDF) convention, [lo, hi]."""
        lo, hi = (self.to_model(leg, joint, v) for v in self.joint_range[leg][joint])
        return [min(lo, hi), max(lo, hi)]

    def stand_model(self, leg: int, joint: int) -> float:
        return self.to_model(leg, joint, self.stand_wire[leg][joint])

    def speed_limit(self, k: int, w_joint: float) -> float:
        """Joint-side torque limit (N m) of motor k (protocol order) at joint speed w (rad/s)."""
        t = self.torque_limit[k]
        return min(t, max(0.0, 2.0 * t * (1.0 - abs(w_joint) / self.no_load_speed[k])))


def _need(d, key, where):
    if not isinstance(d, dict) or key not in d:
        raise _err(where + key, "missing")
    return d[key]


def _num(v, where):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _err(where, "expected a finite number, found %r" % (v,))
    return float(v)


def _pair(v, where):
    if not isinstance(v, list) or len(v) != 2:
        raise _err(where, "expected [left, right]")
    return v


def _layout(structs):
    """Checks every struct's fields tile it exactly; returns {struct: [(name, off, type, count, size)]}."""
    out = {}

    def size_of(t, where):
        if t in PRIMITIVES:
            return PRIMITIVES[t]
        if t in structs:
            return int(_need(structs[t], "size", "protocol.structs.%s." % t))
        raise _err(where, "unknown type %r" % t)

    for name, s in structs.items():
        where = "protocol.structs.%s" % name
        size = int(_need(s, "size", where + "."))
        fields = _need(s, "fields", where + ".")
        pos = 0
        rows = []
        for i, f in enumerate(fields):
            fw = "%s.fields[%d]" % (where, i)
            if not isinstance(f, list) or len(f) != 4:
                raise _err(fw, "expected [name, offset, type, count]")
            fname, off, typ, count = f
            if off != pos:
                raise _err(fw, "%s at offset %s, expected %d (fields must tile the struct)" % (fname, off, pos))
            n = size_of(typ, fw) * max(int(count), 1)
            rows.append((fname, int(off), typ, int(count), n))
            pos += n
        if pos != size:
            raise _err(where, "fields cover %d bytes, size is %d" % (pos, size))
        out[name] = rows
    return out


def load(path: Path | None = None) -> Robot:
    """Reads and checks the spec (default `codegen/cassie.yaml`)."""
    p = Path(path) if path else SPEC
    try:
        raw = yaml.safe_load(p.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise SpecError("%s: %s" % (p, e)) from None
    if _need(raw, "version", "") != 1:
        raise _err("version", "expected 1")
    motors = _need(raw, "motors", "")
    if [m.get("name") for m in motors] != list(MOTOR_NAMES):
        raise _err("motors", "expected the five motors %s in this order" % (MOTOR_NAMES,))
    per = {k: [_num(_need(m, k, "motors.%s." % m["name"]), "motors.%s.%s" % (m["name"], k)) for m in motors]
           for k in ("gear", "torque_limit", "no_load_rpm", "encoder_bits", "rotor_inertia")}
    gear = per["gear"] * 2
    no_load = [rpm * 2 * math.pi / 60.0 / g for rpm, g in zip(per["no_load_rpm"], per["gear"])] * 2
    joints = _need(raw, "joints", "")
    if [j.get("name") for j in joints] != list(JOINT_NAMES):
        raise _err("joints", "expected the seven joints %s in this order" % (JOINT_NAMES,))
    sign = [[0.0] * 7 for _ in LEGS]
    offset = [[0.0] * 7 for _ in LEGS]
    rng = [[None] * 7 for _ in LEGS]
    stand = [[0.0] * 7 for _ in LEGS]
    for k, j in enumerate(joints):
        w = "joints.%s." % j["name"]
        s = _pair(_need(j, "sign", w), w + "sign")
        o = _pair(_need(j, "offset", w), w + "offset")
        r = _pair(_need(j, "range", w), w + "range")
        st = _pair(_need(j, "stand", w), w + "stand")
        for leg in range(2):
            sign[leg][k] = _num(s[leg], w + "sign")
            if sign[leg][k] not in (1.0, -1.0):
                raise _err(w + "sign", "expected 1 or -1")
            offset[leg][k] = _num(o[leg], w + "offset")
            lo, hi = (_num(x, w + "range") for x in _pair(r[leg], w + "range"))
            if not lo < hi:
                raise _err(w + "range", "expected lo < hi")
            rng[leg][k] = [lo, hi]
            stand[leg][k] = _num(st[leg], w + "stand")
    enc = _need(raw, "joint_encoders", "")
    if [e.get("name") for e in enc] != ["shin", "tarsus", "toe"]:
        raise _err("joint_encoders", "expected shin, tarsus, toe")
    outputs = _need(raw, "outputs", "")
    if not (isinstance(outputs, list) and len(outputs) == 9):
        raise _err("outputs", "expected the nine outputs of eq. h")
    proto = _need(raw, "protocol", "")
    structs = _need(proto, "structs", "protocol.")
    layout = _layout(structs)
    for need in ("cassie_out_t", "cassie_user_in_t"):
        if need not in layout:
            raise _err("protocol.structs." + need, "missing")
    for k in ("torque_delay_ticks", "control_period_s", "stand_pelvis_height", "springs", "imu"):
        _need(raw, k, "")
    return Robot(
        raw=raw,
        gear=gear,
        torque_limit=per["torque_limit"] * 2,
        no_load_speed=no_load,
        motor_encoder_bits=[int(b) for b in per["encoder_bits"]] * 2,
        rotor_inertia=per["rotor_inertia"] * 2,
        joint_encoder_bits=[int(_num(e.get("bits"), "joint_encoders.bits")) for e in enc],
        wire_sign=sign,
        wire_offset=offset,
        joint_range=rng,
        stand_wire=stand,
        outputs=list(outputs),
        protocol=dict(layout=layout, **{k: v for k, v in proto.items() if k != "structs"}),
    )


# ---------------------------------------------------------------------------------------------
# Emitters


def _r(x):
    """Deterministic Rust/JSON float literal (shortest round-trip repr, always with a dot)."""
    s = repr(float(x))
    return s if ("." in s or "e" in s or "inf" in s or "nan" in s) else s + ".0"


def _arr(xs):
    return "[" + ", ".join(_r(x) for x in xs) + "]"


def rust_source(rb: Robot, sha: str) -> str:
    L = []
    w = L.append
    w(banner(GENERATOR, sha, "//").rstrip("\n"))
    w("// Cassie's facts from codegen/cassie.yaml (the single source of truth; DESIGN.md). Protocol order")
    w("// within a leg: hip roll, hip yaw, hip pitch, knee, toe; left leg first.")
    w("")
    w("/// Motors (both legs).")
    w("pub const NUM_MOTORS: usize = 10;")
    w("/// Motor names within a leg, protocol order.")
    w("pub const MOTOR_NAMES: [&str; 5] = [%s];" % ", ".join('"%s"' % n for n in MOTOR_NAMES))
    w("/// Gear ratios, protocol order.")
    w("pub const GEAR: [f64; 10] = %s;" % _arr(rb.gear))
    w("/// Joint-side torque limits (N m), protocol order.")
    w("pub const TORQUE_LIMIT: [f64; 10] = %s;" % _arr(rb.torque_limit))
    w("/// Joint-side no-load speed (rad/s): the speed-dependent limit `clamp(2 tau_max (1 - |w| / w0), 0,")
    w("/// tau_max)` reaches zero here, full torque up to half of it. Protocol order.")
    w("pub const NO_LOAD_SPEED: [f64; 10] = %s;" % _arr(rb.no_load_speed))
    w("/// Motor encoder bits per motor revolution, protocol order.")
    w("pub const MOTOR_ENCODER_BITS: [u32; 10] = [%s];" % ", ".join(str(b) for b in rb.motor_encoder_bits))
    w("/// Rotor inertia (kg m^2, motor side), protocol order.")
    w("pub const ROTOR_INERTIA: [f64; 10] = %s;" % _arr(rb.rotor_inertia))
    w("/// Torque delay of the motor model (ticks of the control period).")
    w("pub const TORQUE_DELAY_TICKS: usize = %d;" % int(rb.raw["torque_delay_ticks"]))
    w("/// Control period (s).")
    w("pub const CONTROL_PERIOD_S: f64 = %s;" % _r(rb.raw["control_period_s"]))
    w("/// Joint encoder bits per joint revolution: shin, tarsus, toe.")
    w("pub const JOINT_ENCODER_BITS: [u32; 3] = [%s];" % ", ".join(str(b) for b in rb.joint_encoder_bits))
    w("/// The leg's joints in control-model order (7 coordinates per leg of `mtc::model`).")
    w("pub const LEG_JOINTS: [&str; 7] = [%s];" % ", ".join('"%s"' % n for n in JOINT_NAMES))
    w("/// Wire (robot) angle = WIRE_SIGN * model (SDF) angle + WIRE_OFFSET, per [leg][joint].")
    w("pub const WIRE_SIGN: [[f64; 7]; 2] = [%s];" % ", ".join(_arr(r) for r in rb.wire_sign))
    w("/// See [`WIRE_SIGN`] (rad).")
    w("pub const WIRE_OFFSET: [[f64; 7]; 2] = [%s];" % ", ".join(_arr(r) for r in rb.wire_offset))
    w("/// The robot's joint ranges in the wire convention, [leg][joint] = [lo, hi] (rad).")
    w("pub const JOINT_RANGE_WIRE: [[[f64; 2]; 7]; 2] = [%s];"
      % ", ".join("[" + ", ".join(_arr(p) for p in leg) + "]" for leg in rb.joint_range))
    w("/// Nominal standing pose in the wire convention, [leg][joint] (rad).")
    w("pub const STAND_WIRE: [[f64; 7]; 2] = [%s];" % ", ".join(_arr(r) for r in rb.stand_wire))
    w("/// Nominal standing pelvis height (m).")
    w("pub const STAND_PELVIS_HEIGHT: f64 = %s;" % _r(rb.raw["stand_pelvis_height"]))
    w("/// Knee spring stiffness (N m/rad).")
    w("pub const SPRING_KNEE: f64 = %s;" % _r(rb.raw["springs"]["knee"]))
    w("/// Heel spring stiffness (N m/rad).")
    w("pub const SPRING_HEEL: f64 = %s;" % _r(rb.raw["springs"]["heel"]))
    imu = rb.raw["imu"]
    w("/// IMU position in the pelvis frame (m), axes aligned with the pelvis.")
    w("pub const IMU_POSITION: [f64; 3] = %s;" % _arr(imu["position"]))
    w("/// Gyro noise standard deviation (rad/s) and saturation (rad/s).")
    w("pub const IMU_GYRO_NOISE_STD: f64 = %s;" % _r(imu["gyro_noise_std"]))
    w("pub const IMU_GYRO_SATURATION: f64 = %s;" % _r(imu["gyro_saturation"]))
    w("/// Accelerometer noise standard deviation (m/s^2) and saturation (m/s^2).")
    w("pub const IMU_ACCEL_NOISE_STD: f64 = %s;" % _r(imu["accel_noise_std"]))
    w("pub const IMU_ACCEL_SATURATION: f64 = %s;" % _r(imu["accel_saturation"]))
    w("/// The paper's nine outputs (eq. h), order of `mtc::model::outputs` and the gait tables.")
    w("pub const OUTPUTS: [&str; 9] = [%s];" % ", ".join('"%s"' % n for n in rb.outputs))
    w("")
    pr = rb.protocol
    w("/// The UDP link (DESIGN.md \"Robot link\"): ports, header, and every struct's field offsets (bytes).")
    w("pub mod protocol {")
    w("    /// The robot listens here.")
    w("    pub const ROBOT_PORT: u16 = %d;" % pr["robot_port"])
    w("    /// The controller conventionally binds here.")
    w("    pub const CONTROLLER_PORT: u16 = %d;" % pr["controller_port"])
    w("    /// Header bytes `[own seq, last received seq]` before every payload.")
    w("    pub const HEADER_LEN: usize = %d;" % pr["header_len"])
    w("    /// Radio channel of safe torque off (value < 1: torques zeroed).")
    w("    pub const RADIO_STO_CHANNEL: usize = %d;" % pr["radio_sto_channel"])
    lay = pr["layout"]
    for sname in lay:
        w("    /// `%s`: offsets within the struct (bytes), `*_LEN` element counts of arrays." % sname)
        w("    pub mod %s {" % sname)
        size = sum(r[4] for r in lay[sname])
        w("        /// Size in bytes.")
        w("        pub const SIZE: usize = %d;" % size)
        for name, off, typ, count, _ in lay[sname]:
            w("        /// `%s`: %s%s." % (name, typ, "[%d]" % count if count else ""))
            w("        pub const %s: usize = %d;" % (name.upper(), off))
            if count:
                w("        pub const %s_LEN: usize = %d;" % (name.upper(), count))
        w("    }")
    w("}")
    return "\n".join(L) + "\n"


def json_source(rb: Robot, sha: str) -> str:
    lay = rb.protocol["layout"]
    doc = {
        "_generated": banner(GENERATOR, sha, "").replace("\n ", "\n").strip().splitlines(),
        "motor_names": list(MOTOR_NAMES),
        "gear": rb.gear,
        "torque_limit": rb.torque_limit,
        "no_load_speed": rb.no_load_speed,
        "motor_encoder_bits": rb.motor_encoder_bits,
        "rotor_inertia": rb.rotor_inertia,
        "torque_delay_ticks": int(rb.raw["torque_delay_ticks"]),
        "control_period_s": float(rb.raw["control_period_s"]),
        "joint_encoder_names": ["shin", "tarsus", "toe"],
        "joint_encoder_bits": rb.joint_encoder_bits,
        "leg_joints": list(JOINT_NAMES),
        "wire_sign": rb.wire_sign,
        "wire_offset": rb.wire_offset,
        "joint_range_wire": rb.joint_range,
        "stand_wire": rb.stand_wire,
        "stand_pelvis_height": float(rb.raw["stand_pelvis_height"]),
        "springs": {k: float(v) for k, v in rb.raw["springs"].items()},
        "imu": rb.raw["imu"],
        "outputs": rb.outputs,
        "protocol": {
            "robot_port": rb.protocol["robot_port"],
            "controller_port": rb.protocol["controller_port"],
            "header_len": rb.protocol["header_len"],
            "radio_sto_channel": rb.protocol["radio_sto_channel"],
            "structs": {s: {"size": sum(r[4] for r in rows),
                            "fields": [[n, o, t, c] for n, o, t, c, _ in rows]} for s, rows in lay.items()},
        },
    }
    return json.dumps(doc, indent=1, sort_keys=False) + "\n"


def generate_global(root: Path, out_dir: Path):
    rb = load()
    sha = sha256_of([SPEC])
    d = Path(out_dir) / "robot"
    d.mkdir(parents=True, exist_ok=True)
    (d / "cassie_robot.rs").write_text(rust_source(rb, sha))
    (d / "cassie_robot.json").write_text(json_source(rb, sha))
