"""The simulator's robot I/O pieces on their own (sim/mtc_sim/robot_io.py), with DESIGN.md's motor numbers
written here: the speed-dependent torque limit, safe torque off, the hidden strength perturbation, the
static packet fields (gear ratios, torque limits, a CiA 402 "operation enabled" status word)."""
import math

import numpy as np
import pytest

from mtc_sim import protocol as P
from mtc_sim import robot_io as IO

GEAR = np.array([25, 25, 16, 16, 50] * 2, float)
TAU_MAX = np.array([112.5, 112.5, 195.2, 195.2, 45.0] * 2)
W0 = np.array([2900, 2900, 1300, 1300, 5500] * 2) * 2 * math.pi / 60 / GEAR  # no-load speed, joint side


@pytest.mark.parametrize("frac,want", [(0.0, 1.0), (0.5, 1.0), (0.6, 0.8), (0.75, 0.5), (1.0, 0.0), (1.3, 0.0)])
def test_speed_limit_is_designs_envelope(frac, want):
    # DESIGN.md: limit = clamp(2 tau_max (1 - |w| / w0), 0, tau_max): full up to w0 / 2, zero from w0
    for sgn in (1, -1):
        assert IO.speed_limit(sgn * frac * W0) == pytest.approx(want * TAU_MAX, abs=1e-9)


def test_safe_torque_off_zeroes_applied_and_reported_torque():
    mm = IO.MotorModel(delay_ticks=0)
    cmd = np.linspace(-30, 30, 10)
    assert mm.apply(cmd, np.zeros(10), False) == pytest.approx(cmd)
    tau = mm.apply(cmd, np.zeros(10), True)
    assert np.all(tau == 0.0) and np.all(mm.reported == 0.0)


def test_strength_scales_the_applied_torque_not_the_reported_one():
    cmd = np.array([10.0, -20.0, 30.0, -40.0, 5.0] * 2)
    for strength in (0.0, 0.5, 1.0, 1.5, 2.0):
        mm = IO.MotorModel(delay_ticks=0, strength=strength)
        tau = mm.apply(cmd, np.zeros(10), False).copy()
        assert mm.reported == pytest.approx(cmd)
        assert tau == pytest.approx(strength * cmd)


def test_delay_line_of_n_ticks():
    for n in (0, 1, 3, 6):
        mm = IO.MotorModel(delay_ticks=n)
        out = [mm.apply(np.full(10, float(k + 1)), np.zeros(10), False)[0] for k in range(12)]
        assert out == [0.0] * n + [float(k + 1) for k in range(12 - n)], n
    mm = IO.MotorModel(delay_ticks=-3)  # a negative delay is no delay
    assert mm.apply(np.full(10, 2.0), np.zeros(10), False)[0] == 2.0


def test_static_fields_of_the_packet():
    out = P.OutBuffer()
    IO.fill_static(out)
    assert out.drives[:, :, 5].ravel() == pytest.approx(TAU_MAX.astype(np.float32))
    assert out.drives[:, :, 6].ravel() == pytest.approx(GEAR)
    # CiA 402 status word: (word & 0x6F) == 0x27 is "operation enabled"
    assert np.all((out.status_words & 0x6F) == 0x27)


def test_static_fields_at_designs_offsets():
    import struct
    out = P.OutBuffer()
    IO.fill_static(out)
    b = bytes(out.buf)[P.HEADER_LEN:]
    # DESIGN.md offsets: battery dataGood u8 120, stateOfCharge f32 121, voltage f32[12] 125;
    # radio signal good u8 193, 194; vectorNav dataGood u8 259; isCalibrated u8 688
    assert b[120] == 1 and b[193] == 1 and b[194] == 1 and b[259] == 1 and b[688] == 1, "healthy, calibrated robot"
    soc = struct.unpack_from("<f", b, 121)[0]
    assert 0.0 < soc <= 1.0, soc  # a fraction
    cells = struct.unpack_from("<12f", b, 125)
    assert all(3.3 <= v <= 4.2 for v in cells), cells  # Li-ion cells, neither flat nor overcharged
    # every drive: a DC link voltage of a 48 V-class pack, a temperature below the derating range
    for leg in range(2):
        for d in range(5):
            temp, volt = struct.unpack_from("<2f", b, (332, 510)[leg] + 30 * d + 14)
            assert 40.0 <= volt <= 60.0 and 0.0 < temp < 80.0, (leg, d, temp, volt)


def test_imu_bias_is_constant_small_and_scales_with_its_factor():
    raw = lambda: np.array([0.0] * 6 + [1.0, 0.0, 0.0, 0.0])
    reads = []
    for factor in (1.0, 2.0):
        imu = IO.Imu(noise=0.0, bias=factor, rng=np.random.default_rng(7))
        a, b = imu.read(raw())[:6].copy(), imu.read(raw())[:6].copy()
        assert np.array_equal(a, b), "a constant bias"
        reads.append(a)
    assert reads[1] == pytest.approx(2.0 * reads[0]) and np.all(reads[0] != 0.0)
    # the simulator's documented BIAS_STD per unit: 0.002 rad/s (gyro), 0.05 m/s^2 (accel): within 5 sigma
    assert np.all(np.abs(reads[0][:3]) < 5 * 0.002) and np.all(np.abs(reads[0][3:]) < 5 * 0.05)
    imu = IO.Imu(noise=0.0, bias=0.0, rng=np.random.default_rng(7))
    assert np.all(imu.read(raw())[:6] == 0.0), "no noise, no bias: the raw values"


def test_joint_to_model_is_designs_conversion_per_joint():
    from mtc_sim import wire
    # DESIGN.md: wire = sign * SDF + offset; knee offset -pi/4, tarsus +1.0123, the left hip yaw negated
    # (joints in order hip roll, yaw, pitch, knee, shin, tarsus, foot)
    for leg in (0, 1):
        assert wire.joint_to_model(leg, 3, -1.2) == pytest.approx(-1.2 + math.pi / 4, abs=1e-12)
        assert wire.joint_to_model(leg, 5, 1.4267) == pytest.approx(1.4267 - 1.0123, abs=1e-12)
        assert wire.joint_to_model(leg, 2, 0.4973) == pytest.approx(0.4973, abs=1e-15)
    assert wire.joint_to_model(0, 1, 0.2) == pytest.approx(-0.2) and wire.joint_to_model(1, 1, 0.2) == pytest.approx(0.2)
    q = np.linspace(-1.0, 1.0, 16)
    qw, vw = wire.to_wire(q, 2 * q)
    back, vb = wire.to_model(qw, vw)
    assert back == pytest.approx(q, abs=1e-12) and vb == pytest.approx(2 * q, abs=1e-12)


def test_speed_limit_with_mixed_joint_speeds():
    # some joints fast, some at rest: each joint gets its own envelope (the slow ones tau_max, not more)
    mm = IO.MotorModel(delay_ticks=0)
    w = np.array([0.0, 0.75, 0.0, 0.9, 0.2] * 2) * W0
    got = mm.apply(np.full(10, 1000.0), w, False)
    want = np.clip(2 * TAU_MAX * (1 - np.abs(w) / W0), 0.0, TAU_MAX)
    assert got == pytest.approx(want, abs=1e-9)
