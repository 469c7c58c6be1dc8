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
    for strength in (0.5, 1.0, 1.5):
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
