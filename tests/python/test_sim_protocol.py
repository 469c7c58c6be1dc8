"""Cassie UDP protocol: every offset and size of DESIGN.md ("Robot link"), Python <-> Rust round trips."""
import json
import os
import random
import struct
import subprocess

import numpy as np
import pytest

from mtc_sim import protocol as P
from simutil import MTC

# (field path, offset in the cassie_out_t payload, struct code, count): transcribed from DESIGN.md's table
# and leg-block text, independently of protocol.py.
DESIGN_OUT = [
    (("ether_cat_status",), 0, "i", 6), (("ether_cat_notifications",), 24, "i", 21),
    (("task_execution_time",), 108, "f", 1), (("overload_counter",), 112, "I", 1),
    (("cpu_temperature",), 116, "f", 1),
    (("battery", "data_good"), 120, "B", 1), (("battery", "state_of_charge"), 121, "f", 1),
    (("battery", "voltage"), 125, "f", 12), (("battery", "current"), 173, "f", 1),
    (("battery", "temperature"), 177, "f", 4),
    (("radio", "receiver_signal_good"), 193, "B", 1), (("radio", "medulla_signal_good"), 194, "B", 1),
    (("radio", "channel"), 195, "f", 16),
    (("vector_nav", "data_good"), 259, "B", 1), (("vector_nav", "vpe_status"), 260, "H", 1),
    (("vector_nav", "pressure"), 262, "f", 1), (("vector_nav", "temperature"), 266, "f", 1),
    (("vector_nav", "magnetic_field"), 270, "f", 3), (("vector_nav", "angular_velocity"), 282, "f", 3),
    (("vector_nav", "linear_acceleration"), 294, "f", 3), (("vector_nav", "orientation"), 306, "f", 4),
    (("pelvis", "medulla_counter"), 322, "B", 1), (("pelvis", "medulla_cpu_load"), 323, "H", 1),
    (("pelvis", "bleeder_state"), 325, "B", 1), (("pelvis", "left_reed_switch_state"), 326, "B", 1),
    (("pelvis", "right_reed_switch_state"), 327, "B", 1), (("pelvis", "vtm_temperature"), 328, "f", 1),
    (("is_calibrated",), 688, "B", 1), (("messages",), 689, "h", 4),
]
DRIVE_FIELDS = [("status_word", 0, "H"), ("position", 2, "f"), ("velocity", 6, "f"), ("torque", 10, "f"),
                ("drive_temperature", 14, "f"), ("dc_link_voltage", 18, "f"), ("torque_limit", 22, "f"),
                ("gear_ratio", 26, "f")]
LEG_FIELDS = [("shin_position", 150, "f"), ("shin_velocity", 154, "f"), ("tarsus_position", 158, "f"),
              ("tarsus_velocity", 162, "f"), ("foot_position", 166, "f"), ("foot_velocity", 170, "f"),
              ("medulla_counter", 174, "B"), ("medulla_cpu_load", 175, "H"), ("reed_switch_state", 177, "B")]
for _leg, _base in (("left_leg", 332), ("right_leg", 510)):
    for _i in range(5):
        for _n, _o, _c in DRIVE_FIELDS:
            DESIGN_OUT.append(((_leg, "drives", _i, _n), _base + 30 * _i + _o, _c, 1))
    for _n, _o, _c in LEG_FIELDS:
        DESIGN_OUT.append(((_leg, _n), _base + _o, _c, 1))


def _get(d, path):
    for k in path:
        d = d[k]
    return d


def _set(d, path, v):
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = v


def _random_value(rng, code, n):
    def one():
        if code == "f":
            return float(np.float32(rng.uniform(-1000, 1000)))
        lo, hi = {"B": (0, 255), "H": (0, 65535), "h": (-32768, 32767), "i": (-2**31, 2**31 - 1),
                  "I": (0, 2**32 - 1)}[code]
        return rng.randint(lo, hi)
    return [one() for _ in range(n)] if n > 1 else one()


def _f32(v, code):
    """Values as float32 (serde_json prints an f32 in its shortest decimal form)."""
    return np.asarray(v, np.float32).tolist() if code == "f" else v


def random_out(seed):
    rng = random.Random(seed)
    d = P.zero_out()
    for path, _, code, n in DESIGN_OUT:
        _set(d, path, _random_value(rng, code, n))
    return d


def test_sizes():
    assert (P.OUT_LEN, P.USER_IN_LEN, P.OUT_DATAGRAM_LEN, P.USER_IN_DATAGRAM_LEN) == (697, 58, 699, 60)
    covered = sum(struct.calcsize("<%d%s" % (n, c)) for _, _, c, n in DESIGN_OUT)
    assert covered == 697  # the table covers every byte exactly once (no padding)
    spans = sorted((o, o + struct.calcsize("<%d%s" % (n, c))) for _, o, c, n in DESIGN_OUT)
    assert all(a[1] == b[0] for a, b in zip(spans, spans[1:])) and spans[0][0] == 0 and spans[-1][1] == 697


def test_every_design_offset_python():
    d = random_out(1)
    buf = P.pack_out(d)
    assert len(buf) == 697
    for path, off, code, n in DESIGN_OUT:
        raw = struct.unpack_from("<%d%s" % (n, code), buf, off)
        want = _get(d, path)
        assert list(raw) == (want if n > 1 else [want]), path
    assert P.unpack_out(buf) == d


def test_out_buffer_views_land_at_design_offsets():
    ob = P.OutBuffer()
    ob.drives[1, 4, 6] = 50.0  # right foot gear ratio
    ob.drives[0, 3, 0] = -1.25  # left knee position
    ob.leg_joints[1, 3] = 0.5  # right tarsus velocity
    ob.imu[:] = np.arange(10)  # gyro, accel, quat
    ob.status_words[0, 1] = 0x0637
    ob.set_header(3, 4)
    b = bytes(ob.buf)
    assert b[:2] == bytes([3, 4])
    p = b[2:]
    assert struct.unpack_from("<f", p, 510 + 4 * 30 + 26)[0] == 50.0
    assert struct.unpack_from("<f", p, 332 + 3 * 30 + 2)[0] == -1.25
    assert struct.unpack_from("<f", p, 510 + 162)[0] == 0.5
    assert struct.unpack_from("<3f", p, 282) == (0, 1, 2)
    assert struct.unpack_from("<4f", p, 306) == (6, 7, 8, 9)
    assert struct.unpack_from("<H", p, 332 + 30)[0] == 0x0637


def test_user_in_layout():
    d = P.command_datagram(5, 6, [float(i) - 4.5 for i in range(10)])
    assert len(d) == 60 and d[:2] == bytes([5, 6])
    assert struct.unpack_from("<10f", d, 2) == tuple(float(i) - 4.5 for i in range(10))
    assert P.parse_command(d)[:3] == (5, 6, -4.5)
    assert P.parse_command(d[:-1]) is None and P.parse_command(d + b"\0") is None
    u = P.unpack_user_in(d[2:])
    assert u["telemetry"] == [0] * 9
    with pytest.raises(ValueError):
        P.unpack_out(bytes(696))


def _mtc(what, stdin):
    if not os.path.exists(MTC):
        pytest.fail("target/release/mtc missing: run cargo build --release (scripts/test does)")
    return subprocess.run([MTC, "sim", "pack-test", what], input=stdin, capture_output=True, text=True)


@pytest.mark.parametrize("seed", [1, 2])
def test_rust_python_round_trip_out(seed):
    d = random_out(seed)
    wire = bytes([seed, 200 + seed]) + P.pack_out(d)
    r = _mtc("out-unpack", wire.hex())  # Python packs, Rust unpacks
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)
    assert (got["seq"], got["ack"]) == (seed, 200 + seed)
    for path, _, code, n in DESIGN_OUT:
        assert _f32(_get(got["data"], path), code) == _f32(_get(d, path), code), path
    r = _mtc("out-pack", r.stdout)  # Rust packs it back: identical bytes
    assert r.returncode == 0, r.stderr
    assert bytes.fromhex(r.stdout.strip()) == wire


def test_rust_python_round_trip_user_in():
    tau = [float(np.float32(x)) for x in np.linspace(-190.5, 44.25, 10)]
    tel = list(range(-4, 5))
    r = _mtc("in-pack", json.dumps(dict(seq=255, ack=7, data=dict(torque=tau, telemetry=tel))))
    assert r.returncode == 0, r.stderr
    wire = bytes.fromhex(r.stdout.strip())
    assert len(wire) == 60 and wire[:2] == bytes([255, 7])
    u = P.unpack_user_in(wire[2:])
    assert u == dict(torque=tau, telemetry=tel)
    r = _mtc("in-unpack", wire.hex())
    assert _f32(json.loads(r.stdout)["data"]["torque"], "f") == _f32(tau, "f")


def test_rust_rejects_wrong_sizes():
    for what, n in (("out-unpack", 698), ("out-unpack", 700), ("in-unpack", 59), ("in-unpack", 61)):
        r = _mtc(what, bytes(n).hex())
        assert r.returncode == 2, (what, n)
        assert "expected %d" % (699 if what == "out-unpack" else 60) in r.stderr
