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

import mujoco
import numpy as np

from . import model as M
from . import perturb as PT
from . import protocol as P
from . import robot as R
from . import robot_io as IO
from . import wire
from .log import Log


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
        self.enc = IO.Encoders(self.dt)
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
        self.cmd = np.zeros(P.NUM_MOTORS)  # the received command in the model's joints
        self._cmd_model = np.zeros(P.NUM_MOTORS)
        self.steps = 0
        self._qm = self.rob.motor_qadr
        self._dm = self.rob.motor_dadr
        self._q16 = np.concatenate([self._qm, self.rob.enc_qadr.ravel()])
        dr, lj = self.out.drives, self.out.leg_joints  # views into the packet, made once
        self._v_pos, self._v_vel, self._v_tau = dr[:, :, 0], dr[:, :, 1], dr[:, :, 2]
        self._v_jpos, self._v_jvel = lj[:, 0::2], lj[:, 1::2]
        r = self.rob  # IMU gyro, accel, quat are contiguous in the packet (282, 294, 306 -> 282..322)
        self._imu = np.concatenate([np.arange(r.imu_gyro, r.imu_gyro + 3), np.arange(r.imu_accel, r.imu_accel + 3),
                                    np.arange(r.imu_quat, r.imu_quat + 4)])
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
        d = self.d
        t = d.time
        self.cmd = wire.torque_to_model(cmd, out=self._cmd_model)
        sto = self.sto(t)
        q16 = d.qpos[self._q16]  # the encoders see the state the torque is applied to (t_k)
        self.applied = self.motors.apply(self.cmd, d.qvel[self._dm], sto)
        d.qfrc_applied[self._dm] = self.applied
        if self.o.pushes:
            self._pushes(t)
        if self.log is not None:
            self._state_k = (t, d.qpos.copy(), d.qvel.copy())
        mujoco.mj_step(self.m, d)  # sensors, contacts, kinematics of t_k; then integrates to t_k + dt
        self.steps += 1
        self.out.radio[P.RADIO_STO_CHANNEL] = -1.0 if sto else 1.0
        self.refresh_sensors(q16)
        if self.log is not None:
            self.log.record(self, sto)

    def refresh_sensors(self, q16):
        """Writes encoders, drive torques and the IMU into the packet (q16: model positions of the 16
        encoder channels; the IMU from MuJoCo's sensordata)."""
        out = self.out
        p, v = self.enc.read(q16)
        self._v_pos[...] = p[:10].reshape(2, 5)
        self._v_vel[...] = v[:10].reshape(2, 5)
        self._v_tau[...] = wire.torque_to_wire(self.motors.reported).reshape(2, 5)
        self._v_jpos[...] = p[10:].reshape(2, 3)
        self._v_jvel[...] = v[10:].reshape(2, 3)
        out.imu[:] = self.imu.read(self.d.sensordata[self._imu])

    def close(self):
        if self.log is not None:
            self.log.save()
            self.log = None
