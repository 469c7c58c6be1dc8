"""Cassie's motors and sensors as the robot has them, between MuJoCo and the ``cassie_out_t`` packet.

Every number of the robot comes from ``generated/robot/cassie_robot.json`` (:mod:`mtc_sim.robot`;
DESIGN.md "Motors and sensors"); the filter designs below are the simulator's, stated here.

Motors (joint side, torque order L hip roll, yaw, pitch, knee, toe, then R):

* delay: the command received at tick k is applied at tick k + ``TORQUE_DELAY_TICKS`` (6 ticks = 3 ms);
* speed-dependent limit: ``limit = clamp(2 tau_max (1 - |w| / w0), 0, tau_max)``, w the joint speed and
  w0 the joint-side no-load speed (full torque up to w0 / 2, zero at w0), applied to the delayed command;
* safe torque off (radio channel 8 < 1): zero torque;
* ``strength`` (a hidden perturbation, 1 = nominal) scales the torque the joint gets; the drive still
  reports the torque it was asked for (the ``torque`` field is the limited, delayed command).

Encoders, on the 16 channels of :mod:`mtc_sim.wire` (10 motors, then L/R shin, tarsus, foot), in the
robot's convention (converted first, then quantized, as the robot counts):

* positions quantized to the encoder resolution: motor encoders 13 bits per motor revolution (hip roll,
  yaw, pitch, knee) and 18 bits (foot motor), i.e. ``2 pi / (2^bits gear)`` at the joint; joint encoders
  18 bits per revolution (shin, tarsus), 13 bits (foot);
* drive (motor) velocities: a 9-tap FIR of the quantized positions, the least-squares slope of the last
  9 samples: ``v_k = sum_i h_i p_(k-i)``, ``h_i = (4 - i) / (60 dt)``, i = 0..8 (exact on ramps, group
  delay 4 ticks = 2 ms; ``FIR_TAPS``);
* joint velocities (shin, tarsus, foot): a second-order IIR, the Butterworth low-pass at
  ``IIR_CUTOFF_HZ`` = 100 Hz (bilinear transform, prewarped, at 2 kHz) of the backward difference
  ``(p_k - p_(k-1)) / dt``; ``|H(e^jw)|^2 = 1 / (1 + (tan(w dt / 2) / tan(pi fc dt))^4)``, unit DC gain.

IMU (VectorNav, at the model's ``imu`` site: pelvis frame, see codegen/cassie.yaml): orientation
quaternion (w, x, y, z, world to IMU frame) as MuJoCo computes it; gyro (rad/s) and accelerometer
(specific force, m/s^2; +9.81 on z upright at rest) in the IMU frame, plus white Gaussian noise of the
robot's standard deviations (5e-4 rad/s, 1e-2 m/s^2) times ``noise`` (default 1), a constant bias drawn
from the seed times ``bias`` (``BIAS_STD``, default 0), saturated at +-34.9 rad/s and +-157 m/s^2.
"""
from __future__ import annotations

import math

import numpy as np

from . import protocol as P
from . import robot as R
from . import wire

GEAR = R.GEAR
TAU_LIMIT = R.TAU_LIMIT
NO_LOAD_SPEED = R.NO_LOAD_SPEED
FULL_TORQUE_SPEED = NO_LOAD_SPEED / 2  # joint rad/s up to which the full torque is available
_ALL_TRUE = np.ones(len(NO_LOAD_SPEED), bool).tobytes()  # a bool array of the 10 motors, all True, as bytes
STATUS_OPERATION_ENABLED = 0x0637
FIR_TAPS = 9
# the per-tick ufuncs, one global lookup each (the tick is a few dozen calls on small preallocated arrays)
_abs, _add, _mul, _rint, _le = np.absolute, np.add, np.multiply, np.rint, np.less_equal
_min, _max = np.minimum, np.maximum
IIR_CUTOFF_HZ = 100.0
BIAS_STD = {"gyro": 0.002, "accel": 0.05}  # per unit of --bias (the simulator's choice)
NOISE_BATCH = 256  # IMU noise drawn for this many ticks at a time (the same numbers as one draw per tick)


def speed_limit(w: np.ndarray) -> np.ndarray:
    """Joint-side torque limit (N m) of the 10 motors at joint speeds ``w`` (rad/s)."""
    return np.clip(2 * TAU_LIMIT * (1 - np.abs(w) / NO_LOAD_SPEED), 0.0, TAU_LIMIT)


class MotorModel:
    """Delay line, torque limits, safe torque off, strength. ``apply(cmd, w, sto)`` -> applied torque (10,);
    ``reported`` holds what the drives report (before the strength scale). A caller may instead write the
    command into ``slot`` (the delay line's next slot, a view) and call ``tick(w, sto)``."""

    def __init__(self, delay_ticks: int = R.TORQUE_DELAY_TICKS, strength: float = 1.0):
        self.n = max(0, int(delay_ticks))
        self.line = np.zeros((self.n + 1, P.NUM_MOTORS))
        self._rows = list(self.line)  # the ring's slots as views, made once
        self.k = 0
        self.slot = self._rows[0]
        self.strength = float(strength)
        self.reported = np.zeros(P.NUM_MOTORS)
        self.tau = np.zeros(P.NUM_MOTORS)
        self._w = np.zeros(P.NUM_MOTORS)
        self._slow = np.zeros(P.NUM_MOTORS, bool)
        self._slope = 2 * TAU_LIMIT / NO_LOAD_SPEED
        self._two_limit = 2 * TAU_LIMIT
        self._neg_limit = -TAU_LIMIT
        self._hot = (self._rows, self._w, self._slow, self.reported, self.tau, self._slope, self._two_limit,
                     self._neg_limit)  # what tick uses, fetched in one go

    def apply(self, cmd: np.ndarray, w: np.ndarray, sto: bool) -> np.ndarray:
        """The torque applied this tick (a buffer reused every call)."""
        self.slot[...] = cmd
        return self.tick(w, sto)

    def tick(self, w: np.ndarray, sto: bool) -> np.ndarray:
        """:meth:`apply` with the command already in ``slot``. Returns ``tau``, or ``reported`` itself when
        the strength is 1 (the same numbers); the caller must not write into it."""
        rows, lim, slow, rep, tau, slope, two_limit, neg_limit = self._hot
        k = self.k = self.k + 1 if self.k < self.n else 0  # (k + 1) mod (n + 1)
        old = self.slot = rows[k]  # the command from n ticks ago (the oldest slot), overwritten next tick
        if sto:
            rep.fill(0.0)
            tau.fill(0.0)
            return tau
        _abs(w, lim)
        _le(lim, FULL_TORQUE_SPEED, slow)
        if slow.tobytes() == _ALL_TRUE:  # below every knee of the curve: the static limit only
            _min(old, TAU_LIMIT, out=rep)
            _max(rep, neg_limit, out=rep)
        else:  # limit = clamp(2 tau_max - (2 tau_max / w0) |w|, 0, tau_max)
            _mul(lim, slope, lim)
            np.subtract(two_limit, lim, lim)
            _min(lim, TAU_LIMIT, out=lim)
            _max(lim, 0.0, out=lim)
            _min(old, lim, out=rep)
            np.negative(lim, lim)
            _max(rep, lim, out=rep)
        if self.strength == 1.0:
            return rep
        _mul(rep, self.strength, tau)
        return tau


def fir_taps(dt: float) -> np.ndarray:
    """h_i (i = 0 newest .. 8 oldest) of the drive-velocity FIR: least-squares slope of 9 samples."""
    i = np.arange(FIR_TAPS)
    c = (FIR_TAPS - 1) / 2
    return (c - i) / (np.sum((i - c) ** 2) * dt)


def butterworth2(fc: float, dt: float):
    """(b0, b1, b2, a1, a2) of the second-order Butterworth low-pass at fc (Hz), bilinear, prewarped."""
    K = math.tan(math.pi * fc * dt)
    n = 1.0 / (1.0 + math.sqrt(2.0) * K + K * K)
    b0 = K * K * n
    return b0, 2 * b0, b0, 2 * (K * K - 1) * n, (1 - math.sqrt(2.0) * K + K * K) * n


class Encoders:
    """Quantized positions and filtered velocities of the 16 channels (see the module doc), in the
    robot's convention. ``read(q_model)`` -> (positions (16,), velocities (16,)), buffers reused (``p``
    and ``v`` when given: e.g. views into a larger buffer)."""

    def __init__(self, dt: float, p: np.ndarray | None = None, v: np.ndarray | None = None):
        self.dt = dt
        self.res = R.RESOLUTION.copy()
        self.inv_res = 1.0 / self.res
        self.p = np.zeros(16) if p is None else p
        self.v = np.zeros(16) if v is None else v
        self.hist = np.zeros((FIR_TAPS, 16))  # ring of quantized positions, newest at index t % 9
        self._hist_rows = list(self.hist)
        self.t = 0
        h = fir_taps(dt)
        b0, b1, b2, a1, a2 = butterworth2(IIR_CUTOFF_HZ, dt)
        self.iir = (b0, b1, b2, a1, a2)
        # v_k = sum_i c_i p_(k-i) - a1 y_(k-1) - a2 y_(k-2) on the joint channels, c = conv(b, [1, -1]) / dt
        c = np.zeros(FIR_TAPS)
        c[:4] = np.array([b0, b1 - b0, b2 - b1, -b2]) / dt
        taps = np.stack([h, c])  # (2, 9): drive FIR, joint IIR's position part
        # column j of W[t % 9]: the weights of the sample in ring slot j
        self.W = np.array([taps[:, (n - np.arange(FIR_TAPS)) % FIR_TAPS] for n in range(FIR_TAPS)])
        self._W_rows = list(self.W)
        self._m = np.zeros((2, 16))
        self._m_drv, self._m_jnt = self._m[0, :10], self._m[1, 10:]
        self._v_drv = self.v[:10]
        self.y = np.zeros((2, 6))  # the joint channels' last two outputs, ring (newest at t % 2)
        self._y_rows = list(self.y)
        self.ay = np.array([[-a1, -a2], [-a2, -a1]])  # weights of ring slots (0, 1) when the newest is slot 0 / 1
        self._ay_rows = list(self.ay)
        self._ay_y = np.zeros(6)
        self._yv = self.v[10:]
        self._first = True
        self._hot = (self.p, self.v, self.inv_res, self.res, self.hist, self._hist_rows, self._W_rows, self._m,
                     self._v_drv, self._m_drv, self.y, self._y_rows, self._ay_rows, self._ay_y, self._yv,
                     self._m_jnt)  # what read uses, fetched in one go

    def read(self, q_model: np.ndarray):
        p, v, inv_res, res, hist, hist_rows, W_rows, m, v_drv, m_drv, y, y_rows, ay_rows, ay_y, yv, m_jnt = self._hot
        _mul(q_model, wire.SIGN, p)  # wire.to_wire: sign * q + offset
        _add(p, wire.OFFSET, p)
        _mul(p, inv_res, p)
        _rint(p, p)
        _mul(p, res, p)
        if self._first:  # at rest before the first sample
            hist[:] = p
            self._first = False
        t = self.t = self.t + 1
        j = t % FIR_TAPS
        hist_rows[j][...] = p
        W_rows[j].dot(hist, m)  # (2, 16): FIR on every channel, IIR taps on every channel
        v_drv[...] = m_drv  # v[:10] = m[0, :10]: the drives' FIR
        k = t & 1
        ay_rows[1 - k].dot(y, ay_y)  # slot 1-k holds y_(k-1), slot k holds y_(k-2)
        _add(m_jnt, ay_y, yv)  # v[10:] = m[1, 10:] + ...: the joints' IIR
        y_rows[k][...] = yv
        return p, v


class Imu:
    """MuJoCo's IMU sensors (gyro 3, accel 3, quat 4: the packet's order from offset 282) -> packet values."""

    def __init__(self, noise: float, bias: float, rng: np.random.Generator):
        g, a = float(R.IMU["gyro_noise_std"]), float(R.IMU["accel_noise_std"])
        self.std = np.array([g] * 3 + [a] * 3) * noise
        self.sat = np.array([float(R.IMU["gyro_saturation"])] * 3 + [float(R.IMU["accel_saturation"])] * 3)
        self._neg_sat = -self.sat
        self.bias = np.concatenate([rng.normal(0, BIAS_STD["gyro"], 3), rng.normal(0, BIAS_STD["accel"], 3)]) * bias
        self.rng = rng
        self.noisy = noise > 0
        self.biased = bias > 0
        # the noise of NOISE_BATCH ticks drawn and scaled at once: the same numbers, in the same order, as one
        # standard_normal(6) per tick (the generator fills an array draw by draw; only the IMU draws from it)
        self._noise = np.zeros((NOISE_BATCH, 6))
        self._noise_rows = list(self._noise)
        self._i = NOISE_BATCH

    def read(self, raw10: np.ndarray) -> np.ndarray:
        """raw10 (a fresh array: modified in place) -> the 10 packet values."""
        self.read6(raw10[:6])
        return raw10

    def read6(self, x: np.ndarray):
        """Gyro and accelerometer (6,): noise, bias and saturation, in place."""
        if self.noisy:
            i = self._i
            if i == NOISE_BATCH:
                self.rng.standard_normal(out=self._noise)
                _mul(self._noise, self.std, self._noise)
                i = 0
            _add(x, self._noise_rows[i], x)
            self._i = i + 1
        if self.biased:
            _add(x, self.bias, x)
        _min(x, self.sat, out=x)
        _max(x, self._neg_sat, out=x)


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
