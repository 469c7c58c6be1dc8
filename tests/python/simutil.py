"""Helpers for the simulator tests: start `python -m mtc_sim serve` on a free loopback port, talk UDP."""
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODEL = os.path.join(ROOT, "generated", "model", "cassie.xml")
MTC = os.path.join(ROOT, "target", "release", "mtc")
ENV = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "codegen") + ":" + os.path.join(ROOT, "sim"))

# The nine outputs in the order of `model::outputs` (eq. h).
OUTPUTS = ["torso_pitch", "torso_roll", "stance_hip_yaw", "swing_hip_yaw", "r_c",
           "p_st_sw_x", "p_st_sw_y", "p_st_sw_z", "swing_toe_pitch"]


def model_output_mirror():
    """σ per output (h_left(S q) = σ h_right(q)), as the generator measured it on the model and the
    runtime compiles it (generated/model/mtc_model_info.c)."""
    with open(os.path.join(ROOT, "generated", "model", "mtc_model_info.c")) as f:
        txt = f.read()
    m = re.search(r"mtc_model_output_mirror\[9\] = \{([^}]*)\}", txt)
    return dict(zip(OUTPUTS, (float(x) for x in m.group(1).split(","))))


class Server:
    """A running simulator; ``send(torques)`` -> reply datagram (or None on timeout)."""

    def __init__(self, *args):
        cmd = [sys.executable, "-m", "mtc_sim", "serve", "--bind", "127.0.0.1:0", *args]
        self.p = subprocess.Popen(cmd, stderr=subprocess.PIPE, env=ENV, text=True)
        line = self.p.stderr.readline()
        m = re.search(r"serving \S+ on 127\.0\.0\.1:(\d+)", line)
        if not m:
            self.p.kill()
            raise RuntimeError("server did not start: %r %s" % (line, self.p.stderr.read()))
        self.port = int(m.group(1))
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(5.0)
        self.seq = 0

    def raw(self, data, timeout=5.0):
        self.sock.settimeout(timeout)
        self.sock.sendto(data, ("127.0.0.1", self.port))
        try:
            return self.sock.recv(4096)
        except socket.timeout:
            return None

    def send(self, torques, timeout=5.0):
        d = struct.pack("<BB10f9h", self.seq & 0xFF, 0, *[float(t) for t in torques], *([0] * 9))
        self.seq += 1
        return self.raw(d, timeout)

    def stop(self, sig=signal.SIGTERM, timeout=20.0):
        """Signals the server; returns (exit code, stats dict or None)."""
        self.p.send_signal(sig)
        try:
            _, err = self.p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            raise
        self.sock.close()
        m = re.search(r"mtc sim: stats (\{.*\})", err)
        import json
        return self.p.returncode, (json.loads(m.group(1)) if m else None)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait()
