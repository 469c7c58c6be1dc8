"""The controller's one conversion at the link (mtc::cassie_udp::decode / encode, through
`mtc sim pack-test out-decode|in-encode`) against the Python spec's (codegen/mtc_codegen/robot.py
`to_model`, from codegen/cassie.yaml): a robot packet at DESIGN.md's nominal standing pose (wire
convention, packed by the simulator's protocol module) decodes to the standing pose in model
coordinates; velocities and torques change by the sign only; out-of-range and NaN readings are
named."""
import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from mtc_codegen import robot
from mtc_sim import protocol as P

ROOT = Path(__file__).resolve().parents[2]
MTC = str(ROOT / "target" / "release" / "mtc")
MOTOR_JOINT = [0, 1, 2, 3, 6]
LEGS = ("left_leg", "right_leg")


def mtc(what, stdin):
    if not os.path.exists(MTC):
        pytest.fail("target/release/mtc missing: run cargo build --release (scripts/test does)")
    return subprocess.run([MTC, "sim", "pack-test", what], input=stdin, capture_output=True, text=True)


def packet(wire_q, wire_qd=None):
    """A cassie_out_t datagram with joint readings `wire_q[leg][joint]` (robot convention)."""
    d = P.zero_out()
    d["vector_nav"]["orientation"] = [1.0, 0.0, 0.0, 0.0]
    d["vector_nav"]["linear_acceleration"] = [0.0, 0.0, 9.81]
    d["radio"]["channel"][8] = 1.0
    wire_qd = wire_qd or [[0.0] * 7, [0.0] * 7]
    for leg, name in enumerate(LEGS):
        L = d[name]
        for m, j in enumerate(MOTOR_JOINT):
            L["drives"][m]["position"] = wire_q[leg][j]
            L["drives"][m]["velocity"] = wire_qd[leg][j]
            L["drives"][m]["torque"] = 10.0 * (m + 1)
        L["shin_position"], L["shin_velocity"] = wire_q[leg][4], wire_qd[leg][4]
        L["tarsus_position"], L["tarsus_velocity"] = wire_q[leg][5], wire_qd[leg][5]
        L["foot_position"], L["foot_velocity"] = wire_q[leg][6], wire_qd[leg][6]
    return bytes([7, 9]) + P.pack_out(d)


def decode(datagram):
    r = mtc("out-decode", datagram.hex())
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def f32(x):
    return float(np.float32(x))


def test_standing_pose_on_the_wire_decodes_to_the_standing_pose_in_model_coordinates():
    rb = robot.load()
    s = decode(packet(rb.stand_wire))
    assert (s["seq"], s["ack"]) == (7, 9)
    for leg in range(2):
        for j in range(7):
            want = rb.to_model(leg, j, f32(rb.stand_wire[leg][j]))
            assert abs(s["q"][leg][j] - want) < 1e-12, (leg, j, s["q"][leg][j], want)
    assert s["out_of_range"] is None
    assert not s["safe_torque_off"]
    # DESIGN.md's facts, independent of the spec file: knee_model = knee_robot + pi/4,
    # tarsus_model = tarsus_robot - 1.0123, left hip yaw negated
    assert abs(s["q"][0][3] - (-1.1997 + math.pi / 4)) < 1e-6
    assert abs(s["q"][1][5] - (1.4267 - 1.0123)) < 1e-6


def test_velocities_and_torques_change_by_the_sign_only():
    rb = robot.load()
    qd = [[0.1 * (j + 1) for j in range(7)], [-0.2 * (j + 1) for j in range(7)]]
    s = decode(packet(rb.stand_wire, qd))
    for leg in range(2):
        for j in range(7):
            assert abs(s["qd"][leg][j] - rb.wire_sign[leg][j] * f32(qd[leg][j])) < 1e-12, (leg, j)
        for m, j in enumerate(MOTOR_JOINT):
            assert s["torque"][5 * leg + m] == rb.wire_sign[leg][j] * 10.0 * (m + 1)
    assert s["qd"][0][1] == -f32(0.2)  # left hip yaw: the SDF's axis is the opposite one


def test_out_of_range_and_nan_readings_are_named():
    rb = robot.load()
    q = [list(r) for r in rb.stand_wire]
    q[0][3] = rb.joint_range[0][3][0] - 0.5  # left knee far below its range
    assert decode(packet(q))["out_of_range"] == "left.knee"
    q = [list(r) for r in rb.stand_wire]
    q[1][5] = float("nan")  # right tarsus
    r = mtc("out-decode", packet(q).hex())
    assert r.returncode == 2 and "right.tarsus" in r.stderr and "NaN" in r.stderr, r.stderr


def test_model_torques_are_encoded_in_the_robots_sign_and_clamped():
    rb = robot.load()
    tau = [1.0, 2.0, 3.0, 4.0, 5.0, -1.0, -2.0, -3.0, -4.0, -5.0]
    r = mtc("in-encode", json.dumps(dict(seq=3, ack=4, torque=tau)))
    assert r.returncode == 0, r.stderr
    hexd, verdict = r.stdout.split()
    seq, ack, *wire = P.parse_command(bytes.fromhex(hexd))
    assert (seq, ack, verdict) == (3, 4, "ok")
    for k, t in enumerate(tau):
        leg, j = divmod(k, 5)
        assert wire[k] == f32(rb.wire_sign[leg][MOTOR_JOINT[j]] * t), k
    assert wire[1] == -2.0  # left hip yaw flips
    big = [500.0] * 10
    hexd, verdict = mtc("in-encode", json.dumps(dict(seq=0, ack=0, torque=big))).stdout.split()
    wire = P.parse_command(bytes.fromhex(hexd))[2:]
    assert verdict == "clamped"
    for k, w in enumerate(wire):
        leg, j = divmod(k, 5)
        assert abs(w) == f32(rb.torque_limit[k]), k


def test_the_simulators_standing_robot_decoded_by_the_runtime_is_the_keyframe():
    """Issue 10's check across the wire: the simulator's first packet (the robot standing, in the
    robot's convention), decoded by the Rust runtime, is the `stand` keyframe in model (SDF)
    coordinates, to encoder resolution, and within the robot's ranges."""
    import mujoco
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from simutil import MODEL, Server

    rb = robot.load()
    m = mujoco.MjModel.from_xml_path(MODEL)
    key = m.key_qpos[m.key("stand").id]
    names = ["hip_roll", "hip_yaw", "hip_pitch", "knee", "shin", "tarsus", "toe"]
    with Server("--scene", "flat") as s:
        first = s.send(np.zeros(10))
        s.stop()
    assert first is not None and len(first) == 699
    d = decode(first)
    assert d["out_of_range"] is None, d["out_of_range"]
    for leg, side in enumerate(("left", "right")):
        for j, n in enumerate(names):
            want = float(key[m.jnt_qposadr[m.joint("%s_%s" % (side, n)).id]])
            # motor encoders (through the gear) or the joint encoders, plus the f32 of the wire
            bits = rb.motor_encoder_bits[5 * leg + MOTOR_JOINT.index(j)] if j in MOTOR_JOINT else rb.joint_encoder_bits[j - 4]
            gear = rb.gear[5 * leg + MOTOR_JOINT.index(j)] if j in MOTOR_JOINT else 1.0
            res = 2 * math.pi / (2 ** bits * gear)
            assert abs(d["q"][leg][j] - want) <= res + 1e-6, (side, n, d["q"][leg][j], want, res)
