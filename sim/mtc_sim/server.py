"""The UDP server: Cassie's robot side of the link.

* lockstep: each valid command datagram -> one 0.5 ms physics step -> one reply (deterministic). With the
  robot's torque delay the step is made before its command arrives (``Sim.step_ahead``: the torque of
  step k is command k - 6), so the reply leaves as soon as the command is in and the next step runs while
  the controller computes: same bytes, the two processes overlap instead of taking turns;
* realtime: steps at 2 kHz on the wall clock, holds the last command, zeroes it after 10 ms without one,
  and sends a ``cassie_out_t`` every step to the sender of the last valid packet.

Bad input never stops the server: a datagram of the wrong size is dropped (counted ``bad_size``, no step,
no reply); a command with NaN or infinite torques is ignored (counted ``bad_value``: the previous command is
held, the step and the reply still happen, as the link's tick did); finite torques are clamped to the
motor limits (counted ``clamped``). ``progress`` > 0 writes ``mtc sim: t=T s`` on stderr every that many
simulated seconds (``mtc sim run`` shows progress and an ETA from it). SIGINT/SIGTERM end the loop cleanly: the log is flushed, counters are
printed on stderr as ``mtc sim: stats {json}``.
"""
from __future__ import annotations

import json
import math
import signal
import socket
import struct
import sys
import time

import numpy as np

from . import protocol as P
from . import robot_io as IO
from .sim import Sim

LIMITS = tuple(float(x) for x in IO.TAU_LIMIT)
_MIN_LIMIT = min(LIMITS)
_TORQUES = struct.Struct("<%df" % P.NUM_MOTORS)

TIMEOUT_S = 0.010


class _Stop(Exception):
    """Raised by the SIGINT/SIGTERM handler to leave a blocking receive."""


class Server:
    def __init__(self, sim: Sim, bind: tuple, mode: str, duration: float | None = None, progress: float = 0.0,
                 step_ahead: bool = True):
        self.sim = sim
        self.step_ahead = step_ahead  # lockstep: step before the command arrives when the torque delay allows
        self.progress = progress  # simulated seconds between "mtc sim: t=..." lines on stderr (0: none)
        self._next_progress = progress
        self.mode = mode
        self.duration = duration
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(bind)
        self.addr = self.sock.getsockname()
        self.peer = None
        self.stop = False
        self._blocking = False
        self._last = False  # the step just made reaches --duration
        self.seq = 0
        self.rx_seq = 0
        self.held = np.zeros(P.NUM_MOTORS)
        self.stats = dict(steps=0, received=0, bad_size=0, bad_value=0, clamped=0, timeouts=0, overruns=0,
                          physics_s=0.0)

    def _on_signal(self, signum, frame):
        self.stop = True
        if self._blocking:
            raise _Stop()  # wakes a blocking recvfrom (handlers run between bytecodes, never inside a step)

    def _accept(self, data: bytes, addr) -> bool:
        """Validates one datagram; updates the held command and the peer. False when dropped."""
        st = self.stats
        if len(data) != P.USER_IN_DATAGRAM_LEN:
            st["bad_size"] += 1
            return False
        st["received"] += 1
        self.peer = addr
        self.rx_seq = data[0]
        tau = _TORQUES.unpack_from(data, P.HEADER_LEN + P.USER_IN_TORQUE)
        if not math.isfinite(sum(tau)):  # float32 torques: a sum of finite ones is finite, NaN or inf is not
            st["bad_value"] += 1
            return True
        c = self.held
        c[:] = tau
        if max(tau) > _MIN_LIMIT or min(tau) < -_MIN_LIMIT:  # none above the smallest limit: none clamped
            if any(abs(x) > lim for x, lim in zip(tau, LIMITS)):
                st["clamped"] += 1
                np.clip(c, -IO.TAU_LIMIT, IO.TAU_LIMIT, out=c)
        return True

    def _reply(self):
        buf = self.sim.out.buf  # the header: own sequence number, last one received
        buf[0] = self.seq
        buf[1] = self.rx_seq
        self.seq = (self.seq + 1) & 0xFF
        try:
            self.sock.sendto(buf, self.peer)
        except OSError:
            pass

    def _step(self, cmd):
        t0 = time.perf_counter()
        self.sim.step(cmd)
        self._stepped(t0)

    def _step_ahead(self):
        t0 = time.perf_counter()
        self.sim.step_ahead()
        self._stepped(t0)

    def _stepped(self, t0):
        self.stats["physics_s"] += time.perf_counter() - t0
        self.stats["steps"] += 1
        if self.progress > 0 and self.sim.d.time >= self._next_progress - 1e-9:
            self._next_progress += self.progress
            sys.stderr.write("mtc sim: t=%.1f s\n" % self.sim.d.time)
            sys.stderr.flush()
        if self.duration is not None and self.sim.d.time >= self.duration - 1e-9:
            self._last = True  # the loop stops after this step's reply (lockstep) or now (realtime)

    def serve(self):
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            sys.stderr.write("mtc sim: serving %s on %s:%d (%s)\n" % (self.sim.o.scene, self.addr[0], self.addr[1],
                                                                     self.mode))
            sys.stderr.flush()
            cpu0 = time.process_time()
            if self.mode == "lockstep":
                self._lockstep()
            else:
                self._realtime()
            self.stats["cpu_s"] = time.process_time() - cpu0
        finally:
            # the log is written with our handlers still in place: a second SIGINT/SIGTERM while it
            # is written only sets `stop` (nothing is blocking then), it does not kill the process
            self._blocking = False
            self.sock.close()
            self.sim.close()
            for s, h in old.items():
                signal.signal(s, h)
            st = dict(self.stats)
            st["physics_us_per_step"] = 1e6 * st.pop("physics_s") / max(1, st["steps"])
            st["mj_step_us_per_step"] = 1e6 * self.sim.mj_step_s / max(1, self.sim.steps)
            if "cpu_s" in st:  # the process's CPU time (user + system) in the loop, per step
                st["cpu_us_per_step"] = 1e6 * st.pop("cpu_s") / max(1, st["steps"])
            st["sim_time"] = self.sim.d.time
            sys.stderr.write("mtc sim: stats %s\n" % json.dumps(st))
            sys.stderr.flush()

    def _lockstep(self):
        """One step and one reply per valid command. With the robot's torque delay (n >= 1 ticks) the step
        a command answers does not depend on that command (Sim.step_ahead): the step is made before the
        command arrives, the reply goes out as soon as it does, and the next step runs while the
        controller computes. Without a delay: step, then reply."""
        sock = self.sock
        sock.settimeout(None)  # one blocking recvfrom per step; a signal raises _Stop out of it
        recv = sock.recvfrom
        sim = self.sim
        ahead = self.step_ahead and sim.motors.n >= 1
        pending = False  # a step made ahead, waiting for its command
        try:
            if ahead:
                self._step_ahead()
                pending = True
            self._blocking = True
            while not self.stop:
                try:
                    data, addr = recv(2048)
                except OSError:
                    continue
                self._blocking = False
                if self._accept(data, addr):
                    if ahead:
                        sim.put_command(self.held)  # the step it answers is made already
                        pending = False
                    else:
                        self._step(self.held)
                    self._reply()
                    if self._last:
                        self.stop = True
                    elif ahead:
                        self._step_ahead()
                        pending = True
                self._blocking = True
        except _Stop:
            pass
        finally:
            self._blocking = False
            if pending:  # the run ended between a step made ahead and its command: the log forgets it
                sim.drop_ahead()
                self.stats["steps"] -= 1

    def _realtime(self):
        sock = self.sock
        sock.setblocking(False)
        dt = self.sim.dt
        last_cmd = -math.inf
        t_next = time.perf_counter()
        while not self.stop:
            while True:  # drain everything that arrived
                try:
                    data, addr = sock.recvfrom(2048)
                except (BlockingIOError, InterruptedError):
                    break
                except OSError:
                    break
                if self._accept(data, addr):
                    last_cmd = time.perf_counter()
            now = time.perf_counter()
            if now - last_cmd > TIMEOUT_S:
                if last_cmd != -math.inf and self.held.any():
                    self.stats["timeouts"] += 1
                self.held[:] = 0.0
            self._step(self.held)
            if self.peer is not None:
                self._reply()
            if self._last:
                break
            t_next += dt
            wait = t_next - time.perf_counter()
            if wait > 0.0003:
                time.sleep(wait - 0.0002)
            while time.perf_counter() < t_next:
                pass
            if time.perf_counter() - t_next > 0.005:  # fell behind by more than 10 steps: resync
                self.stats["overruns"] += 1
                t_next = time.perf_counter()
