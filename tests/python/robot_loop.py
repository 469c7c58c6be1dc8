"""The robot's side of a closed loop for the safety tests: the real simulator (``mtc_sim.Sim``, MuJoCo)
in this process, on a real loopback UDP socket, against a real ``mtc run`` process (the compiled core).
The test drives the exchange step by step, so it can corrupt one packet (NaN), go silent, send a
packet from another address, or engage safe torque off, and read back every command the controller sent.

This is the lockstep server of ``mtc_sim.server`` (one step per command, reply to the sender) with the
exchange unrolled; nothing is replaced by a stand-in.
"""
import json
import os
import socket
import struct
import subprocess
import time

import numpy as np

from mtc_sim import protocol as P
from mtc_sim import robot as R
from mtc_sim.sim import Options, Sim

from simutil import MODEL, MTC, ENV

TORQUE_FMT = "<10f"


class Loop:
    def __init__(self, tmp_path, *ctrl_args, scene="flat", sto=False, **opts):
        self.sim = Sim(Options(scene=scene, model=MODEL, **opts))
        if sto:
            self.sim.out.radio[P.RADIO_STO_CHANNEL] = -1.0
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.log = str(tmp_path / "ctrl.mtclog")
        self.cmd = [MTC, "run", "--robot", "127.0.0.1:%d" % self.port, "--bind", "127.0.0.1:0",
                    "--terrain", "flat", "--log", self.log, *ctrl_args]
        self.p = subprocess.Popen(self.cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV, text=True)
        self.peer = None
        self.seq = 0
        self.rx_seq = 0
        # (wall time, torques (10,) wire convention, telemetry (9,)) of every command received; the
        # controller's telemetry[0] is its mode (0 damping, 1 stand, 2 march, 3 walk), [1] why damping
        # (docs/controller.md)
        self.commands = []
        self.steps = 0

    # ------------------------------------------------------------ the exchange
    def receive(self, timeout=10.0):
        """The next command datagram: its torques (wire convention), or None on timeout."""
        self.sock.settimeout(timeout)
        try:
            data, addr = self.sock.recvfrom(2048)
        except socket.timeout:
            return None
        now = time.monotonic()
        assert len(data) == P.USER_IN_DATAGRAM_LEN, "command datagram of %d bytes" % len(data)
        self.peer = addr
        self.rx_seq = data[0]
        tau = np.array(struct.unpack_from(TORQUE_FMT, data, P.HEADER_LEN + P.USER_IN_TORQUE))
        tel = struct.unpack_from("<9h", data, P.HEADER_LEN + P.USER_IN_TELEMETRY)
        self.commands.append((now, tau, tel))
        return tau

    def packet(self):
        """The datagram of the current state (header set), as bytes (a copy one can corrupt)."""
        self.sim.out.set_header(self.seq, self.rx_seq)
        self.seq = (self.seq + 1) & 0xFF
        return bytearray(self.sim.out.buf)

    def step(self, tau, corrupt=None):
        """One lockstep step with the controller's torques; then the reply (``corrupt(buf)`` may change it)."""
        cmd = np.where(np.isfinite(tau), tau, 0.0)
        self.sim.step(np.clip(cmd, -P_LIMIT, P_LIMIT))
        self.steps += 1
        d = self.packet()
        if corrupt is not None:
            corrupt(d)
        self.sock.sendto(bytes(d), self.peer)

    def run(self, n, corrupt_at=None, corrupt=None):
        """n exchanges (receive, step, reply); the replies at indices in ``corrupt_at`` are corrupted."""
        out = []
        for i in range(n):
            tau = self.receive()
            assert tau is not None, "the controller stopped sending (stderr: %s)" % self.stderr_now()
            out.append(tau)
            self.step(tau, corrupt if corrupt_at and i in corrupt_at else None)
        return out

    def stderr_now(self):
        if self.p.poll() is None:
            return "(running)"
        return self.p.stderr.read()

    # ------------------------------------------------------------ the end
    def stop(self, timeout=20.0):
        """SIGTERM to the controller; returns (exit code, its JSON summary (dict or None), stderr)."""
        if self.p.poll() is None:
            self.p.terminate()
        try:
            out, err = self.p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            out, err = self.p.communicate()
        self.sock.close()
        self.sim.close()
        summary = None
        for line in reversed(out.splitlines()):
            if line.strip().startswith("{"):
                summary = json.loads(line)
                break
        return self.p.returncode, summary, err

    def ctrl_log(self):
        from mtc_sim.closed_loop import load_ctrl
        return load_ctrl(self.log)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait()
        self.sock.close()


P_LIMIT = R.TAU_LIMIT  # the motors' static limits (generated/robot/cassie_robot.json); the simulator clamps too


def mode_of(command):
    """The mode the controller reports in a command's telemetry (0 damping, 1 stand, 2 march, 3 walk)."""
    return command[2][0]


def knee_torque(tau):
    """|knee torque| of both legs (N m) of a command (torque order L hip roll, yaw, pitch, knee, toe, then R)."""
    return np.abs(np.asarray(tau)[[3, 8]])


def corrupt_float(offset, value=float("nan")):
    """A corruption that writes one float32 at payload offset ``offset``."""
    def f(buf):
        struct.pack_into("<f", buf, P.HEADER_LEN + offset, value)
    return f


def foreign_sender(port, datagram):
    """Sends ``datagram`` to 127.0.0.1:port from a fresh socket (another address: another port)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.sendto(bytes(datagram), ("127.0.0.1", port))
    return s


def skip_unless_built():
    import pytest
    if not os.access(MTC, os.X_OK):
        pytest.fail("%s not built: run cargo build --release" % MTC)
