"""Cassie's sensors and motors as the robot has them, between MuJoCo and the ``cassie_out_t`` packet.

Motors (joint side, torque order L hip roll, yaw, pitch, knee, toe, then R):

* gear ratios 25, 25, 16, 16, 50; torque limits 112.5, 112.5, 195.2, 195.2, 45 N m (DESIGN.md);
* speed-dependent limit: full torque up to ``W_KNEE`` (joint rad/s), falling linearly to zero at ``W_MAX``
  (estimates for Cassie's motors: rotor knee/no-load speeds of about 200/400 rad/s for roll/yaw and 190/320
  rad/s for pitch/knee, 300/500 rad/s for the toe motor, divided by the gear);
* command delay ``delay_ms`` (default 3 ms: six 0.5 ms steps), applied before the limits;
* safe torque off (radio channel 8 < 1): zero torque while it is on.

Sensors:

* motor encoders: joint-side position quantized to ``2 pi / (MOTOR_CPR * gear)``; velocity = first-order
  low-pass (``VEL_CUTOFF_HZ``) of the finite difference of the quantized position, like the drives' filter;
* joint encoders shin, tarsus, foot: quantized to ``2 pi / JOINT_CPR``, same velocity filter;
* IMU at the model's ``imu`` site: orientation (w, x, y, z, world to pelvis), gyro (rad/s, pelvis frame),
  accelerometer (specific force, m/s^2, pelvis frame; +9.81 z at rest), plus optional Gaussian noise
  (``noise`` scales ``NOISE_STD``) and a constant bias drawn from the seed (``bias`` scales ``BIAS_STD``).
"""
from __future__ import annotations

import math

import numpy as np

from . import protocol as P

GEAR = np.array([25.0, 25.0, 16.0, 16.0, 50.0] * 2)
TAU_LIMIT = np.array([112.5, 112.5, 195.2, 195.2, 45.0] * 2)
W_KNEE = np.array([200.0, 200.0, 190.0, 190.0, 300.0] * 2) / GEAR  # joint rad/s
W_MAX = np.array([400.0, 400.0, 320.0, 320.0, 500.0] * 2) / GEAR
MOTOR_CPR = 8192
JOINT_CPR = 2 ** 18
VEL_CUTOFF_HZ = 100.0
STATUS_OPERATION_ENABLED = 0x0637
NOISE_STD = {"gyro": 0.005, "accel": 0.05, "quat": 0.001}  # per unit of --noise
BIAS_STD = {"gyro": 0.002, "accel": 0.05}  # per unit of --bias


def speed_limit(w: np.ndarray) -> np.ndarray:
    """Joint-side torque limit (N m) at joint speeds ``w`` (rad/s)."""
    f = np.clip((W_MAX - np.abs(w)) / (W_MAX - W_KNEE), 0.0, 1.0)
    return TAU_LIMIT * f


class MotorModel:
    """Delay line, torque limits and safe torque off. ``apply(cmd, w, sto)`` -> applied torque (10,)."""

    def __init__(self, dt: float, delay_ms: float = 3.0):
        self.n = max(0, int(round(delay_ms * 1e-3 / dt)))
        self.line = np.zeros((self.n + 1, P.NUM_MOTORS))
        self.k = 0
        self.tau = np.zeros(P.NUM_MOTORS)
        self._w = np.zeros(P.NUM_MOTORS)
        self._slope = TAU_LIMIT / (W_MAX - W_KNEE)

    def apply(self, cmd: np.ndarray, w: np.ndarray, sto: bool) -> np.ndarray:
        """The torque applied this step (a buffer reused every call)."""
        line = self.line
        line[self.k] = cmd
        self.k = (self.k + 1) % line.shape[0]
        tau = self.tau
        if sto:
            tau[:] = 0.0
            return tau
        lim = self._w
        np.abs(w, out=lim)  # speed_limit(w), without temporaries
        if (lim <= W_KNEE).all():  # below every knee speed: only the (receipt-side) static limit
            np.minimum(line[self.k], TAU_LIMIT, out=tau)
            np.maximum(tau, -TAU_LIMIT, out=tau)
            return tau
        np.subtract(W_MAX, lim, out=lim)
        np.multiply(lim, self._slope, out=lim)
        np.minimum(lim, TAU_LIMIT, out=lim)
        np.maximum(lim, 0.0, out=lim)
        np.minimum(line[self.k], lim, out=tau)  # the command from n steps ago (the oldest slot)
        np.negative(lim, out=lim)
        np.maximum(tau, lim, out=tau)
        return tau


class Encoders:
    """Quantized positions and filtered velocities of 16 encoders: the 10 motors (resolution
    ``2 pi / (MOTOR_CPR * gear)``), then L shin, tarsus, foot, R shin, tarsus, foot (``2 pi / JOINT_CPR``)."""

    def __init__(self, dt: float):
        self.res = np.concatenate([2 * math.pi / (MOTOR_CPR * GEAR), np.full(6, 2 * math.pi / JOINT_CPR)])
        self.dt = dt
        self.alpha = 1.0 - math.exp(-2 * math.pi * VEL_CUTOFF_HZ * dt)
        self.p = np.zeros(16)
        self.prev = None
        self.v = np.zeros(16)
        self._d = np.zeros(16)

    def read(self, q: np.ndarray):
        """True joint positions (16,) -> (quantized positions, filtered velocities), buffers reused."""
        p, dd = self.p, self._d
        np.divide(q, self.res, out=p)
        np.rint(p, out=p)
        np.multiply(p, self.res, out=p)
        if self.prev is None:
            self.prev = p.copy()
        else:  # v <- (1 - a) v + a (p - prev) / dt
            np.subtract(p, self.prev, out=dd)
            dd *= self.alpha / self.dt
            self.v *= 1.0 - self.alpha
            self.v += dd
            self.prev[:] = p
        return p, self.v


def fill_static(out: P.OutBuffer):
    """Fields that do not change: drive gear ratios, torque limits, status, temperatures, battery."""
    out.drives[:, :, 5] = TAU_LIMIT.reshape(2, 5)
    out.drives[:, :, 6] = GEAR.reshape(2, 5)
    out.drives[:, :, 3] = 40.0  # drive temperature, deg C
    out.drives[:, :, 4] = 48.0  # DC link voltage, V
    out.status_words[:] = STATUS_OPERATION_ENABLED
    out.set_struct(P.OUT_BATTERY, "<Bf", 1, 0.9)
    out.set_struct(P.OUT_BATTERY + 5, "<12f", *([4.0] * 12))
    out.set_struct(P.OUT_RADIO, "<BB", 1, 1)
    out.set_struct(P.OUT_VECTOR_NAV, "<BHff", 1, 2, 101.3, 30.0)
    out.set_u8(P.OUT_IS_CALIBRATED, 1)
