"""One simulated Cassie in a scene: ``Sim.step(torque)`` advances 0.5 ms and refreshes the ``cassie_out_t``
datagram in ``Sim.out``. Perturbations (pushes, payload, friction, noise, latency, safe torque off, the
hidden model perturbations of :mod:`mtc_sim.perturb`) come from :class:`Options`. Everything is
deterministic for a seed (MuJoCo is deterministic on one machine; noise, scenes and perturbations draw
from generators seeded with it).

Timing: the packet written by step k describes the robot at the start of that step (time t_k = k dt,
the state the torque of step k was applied to): encoders, IMU and contacts all of that instant. Before
the first step ``Sim.out`` holds the spawn state (the standing pose).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from time import perf_counter

import mujoco
import numpy as np

from . import model as M
from . import perturb as PT
from . import protocol as P
from . import robot as R
from . import robot_io as IO
from . import wire
from .log import Log

_mul = np.multiply


@dataclass
class Push:
    """A force (N, world frame) on the pelvis from ``t`` for ``duration`` seconds."""
    t: float
    force: tuple
    duration: float


@dataclass
class Options:
    scene: str = "flat"
    model: str = ""
    seed: int = 0
    delay_ms: float = R.TORQUE_DELAY_TICKS * R.CONTROL_PERIOD_S * 1e3  # the robot's: 6 ticks = 3 ms
    noise: float = 1.0  # IMU noise, in units of the robot's standard deviations (0: none)
    bias: float = 0.0
    payload_kg: float = 0.0
    friction_scale: float = 1.0
    pushes: list = field(default_factory=list)
    sto_windows: list = field(default_factory=list)  # [(t0, t1)] seconds with safe torque off engaged
    sto_initial: bool = False  # safe torque off engaged outside the windows too (inverts them)
    radio: dict = field(default_factory=dict)  # channel -> constant value
    scene_params: dict = field(default_factory=dict)
    clearance: float = 0.0  # spawn height of the lowest robot point above the ground (m)
    gantry: bool = False  # pelvis welded to the world at the spawn pose
    spawn_x: float | None = None  # start at this x (m) on the terrain instead of the scene's spawn point
    perturb: dict = field(default_factory=dict)  # perturb.parse(...) of --perturb: hidden model changes


class Sim:
    def __init__(self, o: Options, log_path: str | None = None):
        self.o = o
        self.m, self.rob = M.build(o.model or M.default_model_path(), o.scene, o.seed, o.scene_params,
                                   o.payload_kg, o.friction_scale, o.gantry)
        self.d = mujoco.MjData(self.m)
        self.perturbation = PT.apply(self.m, self.rob, o.perturb, o.seed) if o.perturb else {}
        if o.perturb:
            PT.set_const(self.m, self.d)
        if o.spawn_x is not None:
            self.rob.spawn = M.terrain_spawn(self.m, self.d, o.spawn_x)
        M.place(self.m, self.d, self.rob, o.clearance)
        self.dt = self.m.opt.timestep
        self.motors = IO.MotorModel(int(round(o.delay_ms * 1e-3 / self.dt)), self.perturbation.get("torque", 1.0))
        # the per-step packet values, float64, in one buffer: encoder positions (16) and velocities (16),
        # drive torques (10), IMU (10: see _imu_stage); refresh_sensors writes them into the datagram in one scatter
        self._stage = np.zeros(52)
        self._stage32 = np.zeros(52, np.float32)
        self._stage_bytes = self._stage32.view(np.uint8)
        self.enc = IO.Encoders(self.dt, self._stage[0:16], self._stage[16:32])
        self._st_tau, self._st_imu = self._stage[32:42], self._stage[42:52]
        self.rng = np.random.default_rng(o.seed + 1)
        self.imu = IO.Imu(o.noise, o.bias, self.rng)
        self.out = P.OutBuffer()
        IO.fill_static(self.out)
        self._sto_const = None if o.sto_windows else o.sto_initial
        self.out.radio[:] = 0.0
        for ch, v in o.radio.items():
            self.out.radio[int(ch)] = v
        self.out.radio[P.RADIO_STO_CHANNEL] = -1.0 if self.sto(0.0) else 1.0
        self.applied = np.zeros(P.NUM_MOTORS)
        self.cmd = self.motors.slot  # the received command in the model's joints (the delay line holds it)
        self.steps = 0
        self.mj_step_s = 0.0  # wall time spent in mj_step (s), for the server's stats
        self._qm = self.rob.motor_qadr
        self._dm = self.rob.motor_dadr
        self._q16 = np.concatenate([self._qm, self.rob.enc_qadr.ravel()])
        d = self.d  # MjData's arrays are views on memory that lives as long as d: fetched once
        self._qpos, self._qvel, self._qfrc = d.qpos, d.qvel, d.qfrc_applied
        self._imu_src, imu_order = _imu_stage(self.rob, d.sensordata)
        self._imu_block = not isinstance(self._imu_src, tuple)
        self._stage_to_packet = _packet_bytes(self.out, imu_order)
        g = 4 if imu_order[0] == "quat" else 0
        self._imu_x = self._st_imu[g:g + 6]  # gyro (3) then accel (3)
        self._packet = np.frombuffer(self.out.buf, np.uint8)
        self._sto_radio = self.out.radio[P.RADIO_STO_CHANNEL:P.RADIO_STO_CHANNEL + 1]
        self._hot = (self._qpos, self._qvel, self._qfrc, self._q16, self._dm)  # what step uses, fetched in one go
        self._hot_sensors = (self._st_tau, self._st_imu, self._imu_src, self._imu_x, self._stage, self._stage32,
                             self._packet, self._stage_to_packet, self._stage_bytes)
        self._push_on = False
        self.log = Log(log_path, self) if log_path else None
        self._state_k = None
        self.refresh_sensors(self.d.qpos[self._q16])

    # ---------------------------------------------------------------- inputs
    def sto(self, t: float) -> bool:
        """Safe torque off engaged at time t (s)."""
        if self._sto_const is not None:
            return self._sto_const
        inside = any(a <= t < b for a, b in self.o.sto_windows)
        return inside != self.o.sto_initial

    def _pushes(self, t: float):
        f = np.zeros(3)
        for p in self.o.pushes:
            if p.t <= t < p.t + p.duration:
                f += p.force
        on = bool(f.any())
        if on or self._push_on:
            self.d.xfrc_applied[self.rob.pelvis, :3] = f
        self._push_on = on

    # ---------------------------------------------------------------- one 0.5 ms step
    def step(self, cmd: np.ndarray):
        """Advances one physics step with the (already finite, clamped) joint-side torque command of
        the wire (the robot's joint convention; converted to the model's joints here)."""
        self.cmd = _mul(cmd, wire.TORQUE_SIGN, self.motors.slot)  # wire.torque_to_model, into the delay line
        self._advance()

    def step_ahead(self):
        """:meth:`step` before its command has arrived: with a torque delay of n >= 1 ticks the torque
        applied in step k is the command of step k - n, so the step (and its packet) does not depend on
        command k. :meth:`put_command` then writes that command into the delay line (and the log's row):
        the same physics and packets as ``step(cmd)``, bit for bit. A lockstep server steps ahead while the
        controller computes its next command."""
        if self.motors.n < 1:
            raise ValueError("step_ahead needs a torque delay of at least one tick")
        self.cmd = self.motors.slot  # command k goes here; the delay line reads it n ticks later
        self._advance()

    def put_command(self, cmd: np.ndarray):
        """The command of the step made by :meth:`step_ahead` (already finite and clamped, the wire's joints)."""
        _mul(cmd, wire.TORQUE_SIGN, self.cmd)
        if self.log is not None:
            self.log.patch_cmd(self.cmd)

    def drop_ahead(self):
        """Forgets, in the log, a step made by :meth:`step_ahead` whose command never came (the run ended)."""
        if self.log is not None:
            self.log.drop_last()

    def _advance(self):
        d = self.d
        t = d.time
        mm = self.motors
        qpos, qvel, qfrc, q16i, dm = self._hot
        sto = self._sto_const if self._sto_const is not None else self.sto(t)
        q16 = qpos[q16i]  # the encoders see the state the torque is applied to (t_k)
        self.applied = mm.tick(qvel[dm], sto)
        qfrc[dm] = self.applied
        if self.o.pushes:
            self._pushes(t)
        if self.log is not None:
            self._state_k = (t, d.qpos.copy(), d.qvel.copy())
        t0 = perf_counter()
        mujoco.mj_step(self.m, d)  # sensors, contacts, kinematics of t_k; then integrates to t_k + dt
        self.mj_step_s += perf_counter() - t0
        self.steps += 1
        self._sto_radio[0] = -1.0 if sto else 1.0
        self.refresh_sensors(q16)
        if self.log is not None:
            self.log.record(self, sto)

    def refresh_sensors(self, q16):
        """Writes encoders, drive torques and the IMU into the packet (q16: model positions of the 16
        encoder channels; the IMU from MuJoCo's sensordata)."""
        st_tau, st_imu, imu_src, imu_x, stage, stage32, packet, to_packet, stage_bytes = self._hot_sensors
        self.enc.read(q16)  # into stage[0:32]
        _mul(self.motors.reported, wire.TORQUE_SIGN, st_tau)  # wire.torque_to_wire
        if self._imu_block:  # a view of sensordata's IMU block
            st_imu[...] = imu_src
        else:  # sensordata, indices of gyro, accel, quat
            imu_src[0].take(imu_src[1], out=st_imu)
        self.imu.read6(imu_x)
        stage32[...] = stage  # float64 -> float32 as the packet's fields take them
        packet[to_packet] = stage_bytes

    def close(self):
        if self.log is not None:
            self.log.save()
            self.log = None


def _imu_stage(rob, sensordata):
    """Where the stage's 10 IMU values come from: a view of sensordata when MuJoCo keeps the quaternion,
    gyro and accelerometer in one block with gyro and accelerometer adjacent (one copy per step), else
    (sensordata, indices of gyro, accel, quat). And the stage's order of the three."""
    q, g, a = rob.imu_quat, rob.imu_gyro, rob.imu_accel
    if a == g + 3 and q == g - 4:
        return sensordata[q:q + 10], ["quat", "gyro", "accel"]
    if a == g + 3 and q == a + 3:
        return sensordata[g:g + 10], ["gyro", "accel", "quat"]
    idx = np.concatenate([np.arange(g, g + 3), np.arange(a, a + 3), np.arange(q, q + 4)])
    return (sensordata, idx), ["gyro", "accel", "quat"]


def _packet_bytes(out: P.OutBuffer, imu_order) -> np.ndarray:
    """Byte offsets in ``out.buf`` of the staged float32 values (Sim._stage's order: encoder positions,
    velocities, drive torques, IMU in ``imu_order``), four per value: the stage's bytes scatter into the
    datagram in one go. The offsets are those of OutBuffer's views (the layout from the JSON)."""
    base = np.frombuffer(out.buf, np.uint8).ctypes.data

    def offsets(view):  # byte offset of each element of a float32 view of out.buf
        return (view.ctypes.data - base) + (np.indices(view.shape) * np.array(view.strides).reshape(
            (-1,) + (1,) * view.ndim)).sum(axis=0).ravel()

    dr, lj = out.drives, out.leg_joints
    imu = {"gyro": out.gyro, "accel": out.accel, "quat": out.quat}
    f = np.concatenate([offsets(dr[:, :, 0]), offsets(lj[:, 0::2]), offsets(dr[:, :, 1]), offsets(lj[:, 1::2]),
                        offsets(dr[:, :, 2])] + [offsets(imu[k]) for k in imu_order])
    assert f.size == 52 and np.unique(f).size == 52
    return (f[:, None] + np.arange(4)).ravel()
