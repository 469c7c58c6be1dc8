"""One simulated Cassie in a scene: ``Sim.step(torque)`` advances 0.5 ms and refreshes the ``cassie_out_t``
datagram in ``Sim.out``. Perturbations (pushes, payload, friction, noise, latency, safe torque off) come
from :class:`Options`. Everything is deterministic for a seed (MuJoCo is deterministic on one machine;
noise and scenes draw from generators seeded with it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from . import model as M
from . import protocol as P
from . import robot_io as IO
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
    delay_ms: float = 3.0
    noise: float = 0.0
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


class Sim:
    def __init__(self, o: Options, log_path: str | None = None):
        self.o = o
        self.m, self.rob = M.build(o.model or M.default_model_path(), o.scene, o.seed, o.scene_params,
                                   o.payload_kg, o.friction_scale, o.gantry)
        self.d = mujoco.MjData(self.m)
        if o.spawn_x is not None:
            self.rob.spawn = M.terrain_spawn(self.m, self.d, o.spawn_x)
        M.place(self.m, self.d, self.rob, o.clearance)
        self.dt = self.m.opt.timestep
        self.motors = IO.MotorModel(self.dt, o.delay_ms)
        self.enc = IO.Encoders(self.dt)
        self.out = P.OutBuffer()
        IO.fill_static(self.out)
        self._sto_const = None if o.sto_windows else o.sto_initial
        self.out.radio[:] = 0.0
        for ch, v in o.radio.items():
            self.out.radio[int(ch)] = v
        self.out.radio[P.RADIO_STO_CHANNEL] = -1.0 if self.sto(0.0) else 1.0
        self.rng = np.random.default_rng(o.seed + 1)
        self.gyro_bias = self.rng.normal(0, IO.BIAS_STD["gyro"], 3) * o.bias
        self.accel_bias = self.rng.normal(0, IO.BIAS_STD["accel"], 3) * o.bias
        self.applied = np.zeros(P.NUM_MOTORS)
        self.cmd = np.zeros(P.NUM_MOTORS)
        self.steps = 0
        self.log = Log(log_path, self) if log_path else None
        self._qm = self.rob.motor_qadr
        self._dm = self.rob.motor_dadr
        self._q16 = np.concatenate([self._qm, self.rob.enc_qadr.ravel()])
        dr, lj = self.out.drives, self.out.leg_joints  # views into the packet, made once
        self._v_pos, self._v_vel, self._v_tau = dr[:, :, 0], dr[:, :, 1], dr[:, :, 2]
        self._v_jpos, self._v_jvel = lj[:, 0::2], lj[:, 1::2]
        r = self.rob  # IMU quat, gyro, accel are contiguous in the packet (306, 282, 294 -> 282..322)
        self._imu = np.concatenate([np.arange(r.imu_gyro, r.imu_gyro + 3), np.arange(r.imu_accel, r.imu_accel + 3),
                                    np.arange(r.imu_quat, r.imu_quat + 4)])
        self._push_on = False
        self.refresh_sensors()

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
        """Advances one physics step with the (already finite, clamped) joint-side torque command."""
        d = self.d
        t = d.time
        self.cmd = cmd
        sto = self.sto(t)
        self.applied = self.motors.apply(cmd, d.qvel[self._dm], sto)
        d.qfrc_applied[self._dm] = self.applied
        if self.o.pushes:
            self._pushes(t)
        mujoco.mj_step(self.m, d)
        self.steps += 1
        self.out.radio[P.RADIO_STO_CHANNEL] = -1.0 if self.sto(d.time) else 1.0
        self.refresh_sensors()
        if self.log is not None:
            self.log.record(self, sto)

    def refresh_sensors(self):
        d, out, rob = self.d, self.out, self.rob
        p, v = self.enc.read(d.qpos[self._q16])
        self._v_pos[...] = p[:10].reshape(2, 5)
        self._v_vel[...] = v[:10].reshape(2, 5)
        self._v_tau[...] = self.applied.reshape(2, 5)
        self._v_jpos[...] = p[10:].reshape(2, 3)
        self._v_jvel[...] = v[10:].reshape(2, 3)
        sd = d.sensordata
        if self.o.noise > 0 or self.o.bias > 0:
            q = sd[rob.imu_quat:rob.imu_quat + 4]
            g = sd[rob.imu_gyro:rob.imu_gyro + 3] + self.gyro_bias
            a = sd[rob.imu_accel:rob.imu_accel + 3] + self.accel_bias
            n = self.o.noise
            if n > 0:
                r = self.rng.standard_normal(10)
                q = q + r[:4] * IO.NOISE_STD["quat"] * n
                q = q / math.sqrt(float(q @ q))
                g = g + r[4:7] * IO.NOISE_STD["gyro"] * n
                a = a + r[7:10] * IO.NOISE_STD["accel"] * n
            out.quat[:] = q
            out.gyro[:] = g
            out.accel[:] = a
        else:
            out.imu[:] = sd[self._imu]

    def close(self):
        if self.log is not None:
            self.log.save()
            self.log = None
