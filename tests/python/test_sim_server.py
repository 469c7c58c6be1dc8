"""The simulator over real loopback UDP with the real MuJoCo and generated/model/cassie.xml: lockstep
determinism, sensors and drive blocks, motor delay and limits, safe torque off, bad datagrams, realtime
timeout, clean shutdown with the log flushed.

Timing (sim/README.md): reply k and log row k describe the robot at t_k = k dt, the state the torque of
step k was applied to; the log's joints are in the model (SDF) convention, the wire in the robot's."""
import math
import os
import signal
import struct
import time

import numpy as np
import pytest

from mtc_sim import protocol as P
from simutil import MODEL, Server

GEAR = [25, 25, 16, 16, 50] * 2
LIMIT = [112.5, 112.5, 195.2, 195.2, 45.0] * 2  # DESIGN.md, "Cassie facts"
MOTOR_CPR = [2 ** 13] * 4 + [2 ** 18]  # DESIGN.md, "Motors and sensors": counts per motor revolution
MOTOR_CPR = MOTOR_CPR * 2
# DESIGN.md "Joint angles on the wire are the robot's": wire = sign * model + offset, per leg joint
# (motors hip roll, yaw, pitch, knee, toe; then shin, tarsus, foot)
SIGN = [1, -1, 1, 1, 1] + [1] * 5 + [1] * 6
OFFSET = [0, 0, 0, -math.pi / 4, 0] * 2 + [0, 1.0123, 0] * 2


def drive(reply, k, field):
    """Drive field of motor k from a raw reply datagram (offsets from DESIGN.md)."""
    leg, i = divmod(k, 5)
    off = 2 + (332 if leg == 0 else 510) + 30 * i + {"position": 2, "velocity": 6, "torque": 10,
                                                      "torque_limit": 22, "gear_ratio": 26}[field]
    return struct.unpack_from("<f", reply, off)[0]


def radio(reply, ch):
    return struct.unpack_from("<f", reply, 2 + 195 + 4 * ch)[0]


def commands(n):
    t = np.arange(n) * 0.0005
    return [20 * np.sin(2 * np.pi * 3 * t[k] + np.arange(10)) for k in range(n)]


def run_lockstep(tmp_path, name, seed, cmds, *extra):
    log = str(tmp_path / name)
    with Server("--scene", "rocks", "--lockstep", "--seed", str(seed), "--log", log, *extra) as s:
        replies = [s.send(c) for c in cmds]
        code, stats = s.stop()
    assert code == 0 and stats["steps"] == len(cmds)
    return replies, dict(np.load(log))


def test_lockstep_is_deterministic(tmp_path):
    cmds = commands(300)
    r1, l1 = run_lockstep(tmp_path, "a.npz", 3, cmds, "--noise", "1")
    r2, l2 = run_lockstep(tmp_path, "b.npz", 3, cmds, "--noise", "1")
    assert all(r is not None and len(r) == 699 for r in r1)
    assert [r[2:] for r in r1] == [r[2:] for r in r2]
    assert l1.keys() == l2.keys() and l1["t"].size == 300
    for k in l1:
        assert np.array_equal(l1[k], l2[k]), k
    r3, _ = run_lockstep(tmp_path, "c.npz", 4, cmds, "--noise", "1")  # other seed: other noise and stones
    assert [r[2:] for r in r3] != [r[2:] for r in r1]


def test_header_sequence_numbers(tmp_path):
    with Server("--scene", "flat") as s:
        s.seq = 250
        got = [s.send(np.zeros(10)) for _ in range(8)]
        s.stop()
    assert [g[0] for g in got] == list(range(8))  # own sequence, from 0
    assert [g[1] for g in got] == [(250 + k) & 0xFF for k in range(8)]  # last received, wrapping


def test_sensors_and_drive_blocks(tmp_path):
    log = str(tmp_path / "s.npz")
    with Server("--scene", "flat", "--noise", "0", "--log", log) as s:
        reps = [s.send(np.zeros(10)) for _ in range(8000)]  # 4 s: fallen and at rest
        s.stop()
    L = np.load(log)
    last = reps[-1]
    true = L["joint_q"][-1]  # model convention, the instant of the last reply
    for k in range(10):
        assert drive(last, k, "gear_ratio") == GEAR[k]
        assert drive(last, k, "torque_limit") == pytest.approx(LIMIT[k])
        # encoder counts: the joint-side wire position is an integer number of 2 pi / (cpr gear), up to
        # the float32 rounding of the wire (a quarter count for the 18-bit foot motor)
        res = 2 * math.pi / (MOTOR_CPR[k] * GEAR[k])
        pos = drive(last, k, "position")
        counts = pos / res
        assert abs(counts - round(counts)) <= 0.02 + abs(float(np.spacing(np.float32(pos)))) / res, k
        assert drive(last, k, "position") == pytest.approx(SIGN[k] * true[k] + OFFSET[k], abs=res)
    # leg block +150: shin, tarsus, foot encoders equal the true joints within one count
    for leg, base in ((0, 332), (1, 510)):
        shin, _, tarsus, _, foot, _ = struct.unpack_from("<6f", last, 2 + base + 150)
        want = [SIGN[10 + 3 * leg + j] * true[10 + 3 * leg + j] + OFFSET[10 + 3 * leg + j] for j in range(3)]
        assert [shin, tarsus] == pytest.approx(want[:2], abs=2 * math.pi / 2 ** 18 + 1e-6)
        assert foot == pytest.approx(want[2], abs=2 * math.pi / 2 ** 13)
    gyro = struct.unpack_from("<3f", last, 2 + 282)
    acc = np.array(struct.unpack_from("<3f", last, 2 + 294))
    quat = np.array(struct.unpack_from("<4f", last, 2 + 306))
    assert np.linalg.norm(acc) == pytest.approx(9.81, abs=0.3)  # at rest (after the fall): gravity only
    assert np.abs(gyro).max() < 0.2
    assert np.dot(quat, L["pelvis_quat"][-1]) ** 2 == pytest.approx(1.0, abs=1e-5)
    # the accelerometer reads gravity in the pelvis frame: R_WP^T (0, 0, 9.81)
    w, x, y, z = L["pelvis_quat"][-1]
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    assert acc == pytest.approx(R.T @ [0, 0, 9.81], abs=0.3)
    assert radio(last, 8) == 1.0  # safe torque off not engaged


def test_gantry_holds_the_pelvis_and_the_imu_reads_plus_g(tmp_path):
    # pelvis welded to the world (feet 5 cm off the ground): at rest the accelerometer reads gravity in the
    # pelvis frame (+9.81 on z when level; the standing pose leans forward a little), no noise asked for
    log = str(tmp_path / "g.npz")
    with Server("--scene", "flat", "--gantry", "--clearance", "0.05", "--noise", "0", "--log", log) as s:
        reps = [s.send(np.zeros(10)) for _ in range(400)]
        s.stop()
    L = np.load(log)
    acc = np.array(struct.unpack_from("<3f", reps[-1], 2 + 294))
    quat = np.array(struct.unpack_from("<4f", reps[-1], 2 + 306))
    assert np.abs(L["pelvis_pos"] - L["pelvis_pos"][0]).max() < 1e-3  # held
    assert np.dot(quat, L["pelvis_quat"][0]) ** 2 == pytest.approx(1.0, abs=1e-6)
    w, x, y, z = quat
    g_P = 9.81 * np.array([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])  # R^T e_z g
    assert acc == pytest.approx(g_P, abs=0.02)
    assert acc[2] > 9.7


def test_motor_delay_and_limits(tmp_path):
    log = str(tmp_path / "d.npz")
    cmd = np.array([500.0, -500.0, 10.0, 0, 0, 0, 0, 0, 0, -300.0])
    with Server("--scene", "flat", "--log", log) as s:  # the default delay: the robot's 6 ticks
        reps = [s.send(np.zeros(10)) for _ in range(20)] + [s.send(cmd) for _ in range(20)]
        _, stats = s.stop()
    L = np.load(log)
    tau = L["torque"]
    assert np.all(tau[:26] == 0)  # command from step 20 applies 6 steps (3 ms) later
    assert tau[26, 2] == pytest.approx(10.0)
    assert abs(tau[26, 0]) <= 112.5 and abs(tau[26, 9]) <= 45.0 and tau[26, 0] > 100
    assert L["torque_cmd"][30, 0] == 112.5 and L["torque_cmd"][30, 9] == -45.0  # clamped on receipt
    assert stats["clamped"] == 20
    # the drive torque field reports the applied torque
    assert drive(reps[-1], 2, "torque") == pytest.approx(tau[-1, 2], rel=1e-6)


def test_safe_torque_off_window(tmp_path):
    log = str(tmp_path / "sto.npz")
    cmd = np.full(10, 5.0)
    with Server("--scene", "flat", "--delay-ms", "0", "--sto", "0.02:0.04", "--log", log) as s:
        reps = [s.send(cmd) for _ in range(120)]
        s.stop()
    L = np.load(log)
    t = L["t"]  # the instant each reply describes: step k starts at k dt
    assert t == pytest.approx(np.arange(120) * 0.0005)
    on = (t > 0.02 - 1e-9) & (t < 0.04 - 1e-9)
    ch8 = np.array([radio(r, 8) for r in reps])
    assert np.all(ch8[on] < 1) and np.all(ch8[~on] == 1)
    assert np.all(L["torque"][L["sto"]] == 0) and L["sto"].sum() == 40 and np.array_equal(L["sto"], on)
    assert np.all(L["torque"][~L["sto"]][:, 2] == 5.0)
    assert np.all(L["torque_cmd"][:, 2] == 5.0)


def test_safe_torque_off_at_start_released_by_window(tmp_path):
    log = str(tmp_path / "sto2.npz")
    with Server("--scene", "flat", "--delay-ms", "0", "--sto-on", "--sto", "0.01:", "--log", log) as s:
        reps = [s.send(np.full(10, 3.0)) for _ in range(40)]
        s.stop()
    L = np.load(log)
    assert radio(reps[0], 8) < 1 and radio(reps[-1], 8) == 1
    assert np.all(L["torque"][:19] == 0) and np.all(L["torque"][21:, 0] == 3.0)


def test_bad_datagrams_are_counted_and_survived(tmp_path):
    log = str(tmp_path / "bad.npz")
    with Server("--scene", "flat", "--delay-ms", "0", "--log", log) as s:
        assert s.send(np.full(10, 2.0)) is not None
        assert s.raw(b"\x00" * 10, timeout=0.3) is None  # wrong size: dropped, no step, no reply
        assert s.raw(b"\x00" * 61, timeout=0.3) is None
        assert s.raw(os.urandom(700), timeout=0.3) is None
        nan = s.send([float("nan")] + [1.0] * 9)  # NaN: ignored, previous command held
        inf = s.send([float("inf")] * 10)
        garbage = s.raw(bytes([9, 9]) + os.urandom(58))  # right size, random bytes: values clamped or ignored
        ok = s.send(np.full(10, 4.0))
        code, stats = s.stop()
    assert nan is not None and inf is not None and garbage is not None and ok is not None
    assert code == 0
    assert stats["bad_size"] == 3 and stats["bad_value"] >= 2 and stats["steps"] == 5
    L = np.load(log)
    assert L["t"].size == 5
    # the log holds model-convention torques: the wire's left hip yaw is negated (DESIGN.md)
    sign = np.array([1, -1, 1, 1, 1, 1, 1, 1, 1, 1])
    assert np.all(L["torque"][1] == 2.0 * sign) and np.all(L["torque"][2] == 2.0 * sign)  # NaN and inf: held
    assert np.all(np.isfinite(L["torque"])) and np.all(np.abs(L["torque"][3]) <= np.array(LIMIT))
    assert np.all(L["torque"][4] == 4.0 * sign)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_clean_shutdown_flushes_log(tmp_path, sig):
    log = tmp_path / "run.npz"
    with Server("--scene", "flat", "--log", str(log)) as s:
        for _ in range(123):
            s.send(np.zeros(10))
        code, stats = s.stop(sig)
    assert code == 0 and stats["steps"] == 123
    L = np.load(log)
    assert L["t"].size == 123 and L["t"][-1] == pytest.approx(122 * 0.0005)  # row k: the state at k dt
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".")]  # no temporary file left


def test_realtime_holds_then_zeroes_after_timeout(tmp_path):
    log = str(tmp_path / "rt.npz")
    with Server("--scene", "flat", "--realtime", "--delay-ms", "0", "--log", log) as s:
        s.sock.settimeout(2.0)
        first = s.send(np.full(10, 7.0))  # one command, then silence
        time.sleep(0.25)
        code, stats = s.stop()
    assert first is not None and code == 0
    L = np.load(log)
    cmd = L["torque_cmd"][:, 0]
    k = np.nonzero(cmd == 7.0)[0]
    assert k.size > 0  # held for a while ...
    assert np.all(cmd[k[-1] + 1:] == 0) and cmd[-1] == 0  # ... then zeroed (10 ms without a command)
    assert L["t"].size > 50 and stats["steps"] == L["t"].size


def test_fuzzed_datagrams_never_crash_it():
    rng = np.random.default_rng(5)
    with Server("--scene", "flat") as s:
        n60 = 0
        for k in range(600):
            n = 60 if k % 3 == 0 else int(rng.integers(0, 800))
            n60 += n == 60
            s.sock.sendto(rng.bytes(n), ("127.0.0.1", s.port))
            if n == 60:
                assert s.sock.recv(4096) is not None  # right size: stepped and answered
        assert s.send(np.zeros(10)) is not None
        code, stats = s.stop()
    assert code == 0
    assert stats["received"] == n60 + 1 and stats["bad_size"] == 600 - n60 and stats["steps"] == n60 + 1


def test_realtime_replies_go_to_the_last_valid_sender():
    import socket
    with Server("--scene", "flat", "--realtime") as s:
        b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        b.bind(("127.0.0.1", 0))
        b.settimeout(2.0)
        assert s.send(np.zeros(10), timeout=2.0) is not None  # A talks: the stream comes to A
        b.sendto(b"\x00" * 59, ("127.0.0.1", s.port))  # B's bad-size datagram does not take the stream
        time.sleep(0.05)
        s.sock.settimeout(0.5)
        assert len(s.sock.recv(4096)) == 699
        b.sendto(P.command_datagram(0, 0, np.zeros(10)), ("127.0.0.1", s.port))  # B: valid
        assert len(b.recv(4096)) == 699
        time.sleep(0.05)
        s.sock.setblocking(False)
        while True:  # drain what A got before the switch
            try:
                s.sock.recv(4096)
            except BlockingIOError:
                break
        time.sleep(0.05)
        with pytest.raises(BlockingIOError):
            s.sock.recv(4096)  # nothing new for A
        assert len(b.recv(4096)) == 699
        b.close()
        s.stop()
