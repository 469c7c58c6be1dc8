"""The generator's ALIP model and impact maps on their own (codegen/mtc_codegen/alip.py, impact.py),
against eq. newALIP and eq. LAplus written out here: the right-hand side, its exact ZOH against a
fine RK4 integration of it, the stepping-in-place branch of the linearized map, the sign and the
clamp of eq. LAplus's arccos. (test_mpc.py compares the same code with the runtime's.)"""
import math

import pytest

from mtc_codegen import alip, impact

M, G = 31.9, 9.81


def test_rhs_is_eq_newalip():
    x, tau, r = [0.1, 5.0], 2.0, 0.9
    # theta_dot = L / (m r^2), L_dot = m g r theta + tau
    assert alip.rhs(x, tau, r, M, G) == pytest.approx([5.0 / (M * 0.81), M * G * 0.9 * 0.1 + 2.0], rel=1e-15)
    assert alip.rhs([0.0, 0.0], -3.0, r, M, G) == [0.0, -3.0]


@pytest.mark.parametrize("r,dt", [(0.9, 0.01), (0.75, 0.04), (1.0, 0.002)])
def test_zoh_is_the_exact_discretization_of_rhs(r, dt):
    A, b = alip.zoh(r, dt, M, G)

    def rk4(x, tau, steps=400):
        h = dt / steps
        for _ in range(steps):
            k1 = alip.rhs(x, tau, r, M, G)
            k2 = alip.rhs([x[i] + h / 2 * k1[i] for i in range(2)], tau, r, M, G)
            k3 = alip.rhs([x[i] + h / 2 * k2[i] for i in range(2)], tau, r, M, G)
            k4 = alip.rhs([x[i] + h * k3[i] for i in range(2)], tau, r, M, G)
            x = [x[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(2)]
        return x

    for x0, tau in [([0.1, 0.0], 0.0), ([0.0, 10.0], 0.0), ([0.0, 0.0], 5.0), ([-0.05, 12.0], -8.0)]:
        want = rk4(x0, tau)
        got = [A[i][0] * x0[0] + A[i][1] * x0[1] + b[i] * tau for i in range(2)]
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12), (x0, tau)


def nominal():
    tm, rm, rdm, lm = 0.13, 0.92, 0.05, 14.0
    thdm = lm / (M * rm * rm)
    px, pz = 0.27, 0.06
    xc, zc = rm * math.sin(tm) - px, rm * math.cos(tm) - pz
    rp, tp = math.hypot(xc, zc), math.atan(xc / zc)
    minus = dict(theta_c=tm, L=lm, r_c=rm, rdot_c=rdm, thetadot_c=thdm)
    plus = dict(theta_c=tp, L=12.0, r_c=rp, rdot_c=0.0, thetadot_c=0.0)
    return minus, plus, (px, pz)


def test_linearized_theta_line_when_stepping_in_place():
    minus, plus, P = nominal()
    plus["theta_c"] = 0.0  # r+ sin(theta+) = 0: the horizontal line x_c+ = x_c- - P^x
    Mm, c = impact.linearized(minus, plus, P, M)
    want = minus["r_c"] * math.cos(minus["theta_c"]) / plus["r_c"]
    assert Mm[0][0] == pytest.approx(want, rel=1e-14)
    assert Mm[0][0] * minus["theta_c"] + c[0] == pytest.approx(0.0, abs=1e-14)  # through the nominal
    plus["theta_c"] = math.asin(2e-6 / plus["r_c"])  # just above the 1e-6 threshold: eq. thetacPlusImpact
    Mm, _ = impact.linearized(minus, plus, P, M)
    assert Mm[0][0] == pytest.approx(minus["r_c"] * math.sin(minus["theta_c"]) / 2e-6, rel=1e-9)
    plus["theta_c"] = -math.asin(2e-6 / plus["r_c"])  # and below -1e-6
    Mm, _ = impact.linearized(minus, plus, P, M)
    assert Mm[0][0] == pytest.approx(-minus["r_c"] * math.sin(minus["theta_c"]) / 2e-6, rel=1e-9)


def test_linearized_l_line_coefficients():
    minus, plus, P = nominal()
    Mm, c = impact.linearized(minus, plus, P, M)
    tm, rm, rdm, thdm = minus["theta_c"], minus["r_c"], minus["rdot_c"], minus["thetadot_c"]
    px, pz = P
    # sigma = -1: L+ = L- - m (P^z xdot - P^x zdot), linearized in theta- (M10) and L- (M11)
    m10 = -M * (pz * (-rm * math.sin(tm) * thdm + rdm * math.cos(tm)) - px * (-rm * math.cos(tm) * thdm - rdm * math.sin(tm)))
    m11 = 1.0 - (pz * math.cos(tm) + px * math.sin(tm)) / rm
    assert Mm[0][1] == 0.0
    assert Mm[1][0] == pytest.approx(m10, rel=1e-13) and Mm[1][1] == pytest.approx(m11, rel=1e-13)
    assert c[1] == pytest.approx(plus["L"] - m10 * tm - m11 * minus["L"], rel=1e-13)


def test_reduced_order_sign_and_clamp():
    minus, plus, P = nominal()
    args = (minus["theta_c"], minus["L"], minus["r_c"], minus["rdot_c"])
    arg = (minus["r_c"] * math.cos(minus["theta_c"]) - P[1]) / plus["r_c"]
    th, _ = impact.reduced_order(*args, plus["r_c"], P, M, -1.0)
    assert th == pytest.approx(-math.acos(arg), rel=1e-14)
    th, _ = impact.reduced_order(*args, plus["r_c"], P, M, 1.0)
    assert th == pytest.approx(math.acos(arg), rel=1e-14)
    # an impossible geometry: the argument is clamped to [-1, 1] (theta+ = 0 or -pi), never NaN
    th, L = impact.reduced_order(*args, 0.5, P, M, -1.0)
    assert th == 0.0 and math.isfinite(L)
    th, _ = impact.reduced_order(*args, plus["r_c"], (P[0], 3.0), M, -1.0)
    assert th == pytest.approx(-math.pi, rel=1e-14)
    # the L line: L+ = L- + sigma m (P^z xdot - P^x zdot), sigma = -1, xdot and zdot from theta_dot- = L-/(m r-^2)
    tm, lm, rm, rdm = args
    thd = lm / (M * rm * rm)
    xdot = rm * math.cos(tm) * thd + rdm * math.sin(tm)
    zdot = -rm * math.sin(tm) * thd + rdm * math.cos(tm)
    _, L = impact.reduced_order(*args, plus["r_c"], P, M, -1.0)
    assert L == pytest.approx(lm - M * (P[1] * xdot - P[0] * zdot), rel=1e-14)


def test_reduced_order_default_sign_is_negative():
    # the default: theta_c+ < 0, the forward-walking case (the module doc)
    minus, plus, P = nominal()
    th, _ = impact.reduced_order(minus["theta_c"], minus["L"], minus["r_c"], minus["rdot_c"], plus["r_c"], P, M)
    assert th < 0.0
