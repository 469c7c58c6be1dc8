"""The simulator's robot side bit for bit against a recorded run: every reply datagram of the server's
lockstep loop (command parsing, NaN / wrong-size / clamped commands, motor delay, speed limit, strength,
safe torque off, encoder quantization, velocity filters, IMU noise, bias and saturation, packet layout)
equals the one recorded in ``data/sim_golden.json`` before the per-step code was made faster.

MuJoCo's step is replaced by a stand-in (plain float arithmetic on ``qpos``/``qvel``/``sensordata``, fed
by the applied torques) so that the recording holds on any machine: what is compared is the simulator's
Python I/O around the physics, not the physics. ``python tests/python/test_sim_golden.py --write``
re-records (only ever from a code path known to be right: the recording is the reference)."""
import mtc_codegen  # noqa: F401 (the CPU-neutral NumPy settings, as conftest.py, for --write)
import hashlib
import json
import math
import os
import struct
import sys

import mujoco
import numpy as np
import pytest

from mtc_sim import protocol as P
from mtc_sim import robot_io as IO
from mtc_sim.server import Server
from mtc_sim.sim import Options, Push, Sim

FIXTURE = os.path.join(os.path.dirname(__file__), "data", "sim_golden.json")
STEPS = 600
BLOCK = 50  # one digest per this many replies: a failure names the first block that differs

CASES = {
    # the defaults: noise 1, no bias, full strength, no safe torque off
    "plain": dict(seed=5),
    # bias, weak motors, safe torque off windows, a radio channel, a push (no effect on the stand-in)
    "perturbed": dict(seed=7, bias=1.0, perturb={"torque": (0.9, 0.9)}, sto_windows=[(0.05, 0.08), (0.2, 0.21)],
                      radio={3: 0.5}, pushes=[Push(0.1, (10.0, 0.0, 0.0), 0.05)]),
}


class FakeStep:
    """Stands in for mujoco.mj_step: velocities driven by the applied joint torques, kicks above the
    torque-speed knee, positions integrated, IMU readings that reach the saturation now and then."""

    def __init__(self, sim):
        r = sim.rob
        self.qadr = np.concatenate([r.motor_qadr, r.enc_qadr.ravel()])
        self.dadr = np.concatenate([r.motor_dadr, r.enc_dadr.ravel()])
        self.w0 = np.concatenate([IO.NO_LOAD_SPEED, np.full(6, 30.0)])
        self.imu = np.concatenate([np.arange(r.imu_gyro, r.imu_gyro + 3), np.arange(r.imu_accel, r.imu_accel + 3),
                                   np.arange(r.imu_quat, r.imu_quat + 4)])
        self.k = 0

    def __call__(self, m, d):
        k = self.k = self.k + 1
        w = d.qvel[self.dadr]
        w[:10] += d.qfrc_applied[self.dadr[:10]] * 0.02
        w[10:] += w[[3, 4, 4, 8, 9, 9]] * 0.001
        w *= 0.98
        if k % 37 == 0:  # a kick of one channel past the knee of its torque-speed curve
            i = (k // 37) % 16
            w[i] = (0.8 if k % 74 else -0.9) * self.w0[i]
        d.qvel[self.dadr] = w
        d.qpos[self.qadr] += w * m.opt.timestep
        x = (k % 101) / 101.0
        d.sensordata[self.imu] = [3 * x - 1, 0.5 - x, 40 * x - 2 if k % 53 else 50.0,
                                  0.3, -9.0 * x, 9.81 + (200.0 if k % 61 == 0 else x), 0.99, 0.1 * x, -0.05, 0.02]
        d.time += m.opt.timestep


class FakeSocket:
    """The server's socket: a closed-loop controller (PD on the reply's drive positions) plus bad packets."""

    def __init__(self, server, steps):
        self.server, self.steps, self.k, self.replies = server, steps, 0, []
        self.hold = None  # the drive positions of the first reply: the pose the PD holds

    def settimeout(self, t):
        pass

    def close(self):
        pass

    def recvfrom(self, n):
        k = self.k
        self.k += 1
        if k >= self.steps:
            self.server.stop = True
            raise OSError("done")
        if k % 41 == 7:
            return b"\x00" * 10, ("fake", 1)  # wrong size: dropped, no step, no reply
        if k % 43 == 11:
            tau = [float("nan")] + [1.0] * 9  # NaN: the previous command held
        elif k % 47 == 13:
            tau = [500.0, -500.0, 250.0, -250.0, 100.0] * 2  # beyond every limit: clamped
        elif not self.replies:
            tau = [0.0] * 10
        else:
            pv = [struct.unpack_from("<2f", self.replies[-1], 2 + (P.OUT_LEFT_LEG, P.OUT_RIGHT_LEG)[i // 5]
                                     + (i % 5) * P.DRIVE_LEN + P.DRIVE_POSITION) for i in range(10)]
            if self.hold is None:
                self.hold = [p for p, _ in pv]
            tau = [-80.0 * (p - h - 0.1 * math.sin(0.01 * k + i)) - 2.0 * v
                   for i, ((p, v), h) in enumerate(zip(pv, self.hold))]
        return P.command_datagram(k, 0, tau), ("fake", 1)

    def sendto(self, data, addr):
        self.replies.append(bytes(data))


def run(case: str, steps: int = STEPS, ahead: bool = True, log: str | None = None):
    """The reply datagrams of the server over ``steps`` received datagrams of the case."""
    mp = pytest.MonkeyPatch()
    try:
        sim = Sim(Options(scene="flat", **CASES[case]), log)
        mp.setattr(mujoco, "mj_step", FakeStep(sim))
        srv = Server(sim, ("127.0.0.1", 0), "lockstep", step_ahead=ahead)
        srv.sock.close()
        srv.sock = FakeSocket(srv, steps)
        srv.serve()
    finally:
        mp.undo()
    return srv.sock.replies


def digests(replies):
    return [hashlib.sha256(b"".join(replies[i:i + BLOCK])).hexdigest() for i in range(0, len(replies), BLOCK)]


def record():
    return {c: {"replies": len(r), "digests": digests(r), "first": r[0].hex(), "last": r[-1].hex()}
            for c, r in ((c, run(c)) for c in CASES)}


@pytest.mark.parametrize("case", sorted(CASES))
def test_replies_equal_the_recording_bit_for_bit(case):
    with open(FIXTURE) as f:
        want = json.load(f)[case]
    got = run(case)
    assert len(got) == want["replies"]
    assert got[0].hex() == want["first"]
    for b, (g, w) in enumerate(zip(digests(got), want["digests"])):
        assert g == w, "replies %d..%d differ from the recording" % (b * BLOCK, (b + 1) * BLOCK - 1)
    assert got[-1].hex() == want["last"]


@pytest.mark.parametrize("case", sorted(CASES))
def test_stepping_ahead_changes_nothing(case, tmp_path):
    # the server steps before the command arrives (the torque delay makes the step independent of it):
    # the replies and every logged array equal those of step-after-receive, row for row
    logs = [str(tmp_path / ("%s.npz" % ahead)) for ahead in (False, True)]
    plain, early = (run(case, 300, ahead, log) for ahead, log in zip((False, True), logs))
    assert len(plain) == len(early) > 250 and plain == early
    a, b = (np.load(p) for p in logs)
    assert sorted(a.files) == sorted(b.files) and "torque_cmd" in a.files
    for k in a.files:
        assert a[k].shape == b[k].shape and a[k].tobytes() == b[k].tobytes(), k
    assert len(a["t"]) == len(plain)  # no row for the step made ahead whose command never came
    assert np.abs(a["torque_cmd"]).max() > 1.0  # the commands were logged, not left at zero


def test_stats_line_splits_the_step(capsys):
    # `mtc bench sim` reads these: the step with sensors, mj_step inside it, the loop's CPU time
    run("plain")
    line = [l for l in capsys.readouterr().err.splitlines() if l.startswith("mtc sim: stats ")]
    st = json.loads(line[-1][len("mtc sim: stats "):])
    assert st["steps"] == st["received"] > 0 and st["bad_size"] > 0
    assert 0 < st["mj_step_us_per_step"] <= st["physics_us_per_step"]  # mj_step is timed inside the step
    assert st["cpu_us_per_step"] >= 0


def test_the_stand_in_exercises_every_branch():
    # the recording is only worth something if the run visits the branches it claims to
    replies = run("perturbed")
    sto = [struct.unpack_from("<f", r, 2 + P.OUT_RADIO_CHANNEL + 4 * P.RADIO_STO_CHANNEL)[0] for r in replies]
    assert -1.0 in sto and 1.0 in sto
    gyro = np.array([struct.unpack_from("<3f", r, 2 + P.OUT_VN_ANGULAR_VELOCITY) for r in replies])
    accel = np.array([struct.unpack_from("<3f", r, 2 + P.OUT_VN_LINEAR_ACCELERATION) for r in replies])
    assert np.isclose(np.abs(gyro).max(), float(IO.R.IMU["gyro_saturation"]), rtol=1e-6)
    assert np.isclose(np.abs(accel).max(), float(IO.R.IMU["accel_saturation"]), rtol=1e-6)
    assert len(replies) < STEPS  # wrong-size datagrams got no reply


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    os.makedirs(os.path.dirname(FIXTURE), exist_ok=True)
    with open(FIXTURE, "w") as f:
        json.dump(record(), f, indent=1)
        f.write("\n")
    print("wrote", FIXTURE)
