"""Gait optimizer pieces (codegen/mtc_codegen/gaitopt) on the real control model: the relabeling
mirror map found from forward kinematics, the inverse-kinematics initial guess, the constraint
count of the collocation (10 free inputs per node, as Cassie has 10 motors), the infeasible-spec
pre-check. (A converging solve is not tested here yet: see the issue notes.)"""
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]

cassie = pytest.importorskip("mtc_codegen.model.cassie")


@pytest.fixture(scope="module")
def robot():
    from mtc_codegen.gaitopt.robot import Robot
    return Robot()


def test_mirror_map_swaps_the_feet_and_is_an_involution(robot):
    S = robot.mirror_matrix()
    assert np.allclose(S @ S, np.eye(20))
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = np.zeros(20)
        q[2] = 1.0
        q[3:6] = rng.normal(0, 0.1, 3)
        q[6:] = rng.normal(0, 0.15, 14)
        q[[10, 17]] = 0.0
        # heel spring rigid: the achilles loop closes only with tarsus = -(knee + shin) (docs/model.md)
        q[11], q[18] = -(q[9] + q[10]), -(q[16] + q[17])
        f = np.asarray(robot.m.feet(q)).ravel()
        fm = np.asarray(robot.m.feet(S @ q)).ravel()
        flip = np.array([1.0, -1.0, 1.0])
        # toe_L, heel_L, toe_R, heel_R: the mirrored right foot is where the left one was, y negated.
        # The SDF's legs differ by a few mm (plantar-rod and foot poses), hence the tolerance.
        for a, b in [(0, 6), (3, 9), (6, 0), (9, 3)]:
            assert np.abs(fm[a:a + 3] - flip * f[b:b + 3]).max() < 4e-3
        c, cm = (np.asarray(robot.m.com(x)).ravel() for x in (q, S @ q))
        assert np.abs(cm - flip * c).max() < 1e-3


def test_initial_guess_stands_on_the_right_foot_and_follows_the_template(robot, tmp_path):
    from mtc_codegen.gaitopt.guess import inverse_kinematics
    out = tmp_path / "t.json"
    subprocess.run([str(ROOT / "target/release/mtc"), "gait", "template", "--terrain", "flat", "--speed", "0.5", "-o", str(out)],
                   check=True, capture_output=True)
    gait = json.loads(out.read_text())["gaits"][0]
    Q = inverse_kinematics(robot, gait, 4, log=lambda m: None)
    from mtc_codegen.gaitopt.bezier import bezier
    for k in range(5):
        q = Q[:, k]
        toeR, heelR = (np.asarray(x).ravel() for x in robot.feet_W(q)["right"])
        assert abs(toeR[2]) < 1e-7 and abs(heelR[2]) < 1e-7
        assert np.abs((toeR + heelR)[:2] / 2).max() < 1e-7
        assert np.abs(np.asarray(robot.springs(q)).ravel()).max() < 1e-7
        h0 = np.asarray(robot.outputs(q, "right")).ravel()
        hd = np.array([bezier(r, k / 4) for r in gait["right"]["coefficients"]])
        assert np.abs(h0 - hd).max() < 5e-3, (k, h0 - hd)


def test_each_interval_adds_ten_free_inputs(robot):
    """Variables minus equalities grows by exactly 10 per interval, Cassie's 10 motors: a new node
    brings q, v, a, u, lambda and gamma (88 unknowns) and 78 equalities (collocation 40, dynamics 20,
    stance contact and springs at position and velocity level 18)."""
    from mtc_codegen.gaitopt.problem import Problem, Spec
    free = []
    for N in (3, 4):
        p = Problem(robot, Spec({"kind": "flat"}, 0.5, 0.4, nodes=N))
        assert p.wv.numel() == (N + 1) * 79 + N * 9 + 20 + 9 + 1
        free.append(p.wv.numel() - int(np.sum(p.lbg == p.ubg)))
    assert free[1] - free[0] == 10


def test_incline_60_is_reported_infeasible_before_solving():
    from mtc_codegen.gaitopt.problem import Infeasible, Spec, precheck
    with pytest.raises(Infeasible, match="friction"):
        precheck(Spec({"kind": "incline", "deg": 60.0}, 0.3, 0.4))
    precheck(Spec({"kind": "incline", "deg": 20.0}, 0.3, 0.4))


def _closed_q(rng):
    """A random configuration on the achilles loop (springs rigid: shin = 0, tarsus = -(knee + shin))."""
    q = np.zeros(20)
    q[2] = 1.0
    q[3:6] = rng.normal(0, 0.1, 3)
    q[6:] = rng.normal(0, 0.15, 14)
    q[[10, 17]] = 0.0
    q[11], q[18] = -(q[9] + q[10]), -(q[16] + q[17])
    return q


def test_assembled_jacobian_and_hessian_match_casadi_ad(robot):
    """The per-stage constraint Jacobian and Lagrangian Hessian handed to IPOPT (`jac_g`, `hess_lag`)
    equal directional derivatives of the full NLP taken by CasADi's own AD (forward mode over the
    MX graph, forward over reverse for the Hessian), at a random point, in random directions; and the
    dynamics residual equals D a + C qd + G - B u - J' lambda from the model's public Functions."""
    import casadi as ca
    from mtc_codegen.gaitopt.problem import Problem, Spec
    p = Problem(robot, Spec({"kind": "flat"}, 0.5, 0.4, nodes=2))
    rng = np.random.default_rng(7)
    lo, hi = np.maximum(p.lbw, -1.0), np.minimum(p.ubw, 1.0)
    x = lo + (hi - lo) * rng.random(p._nw)
    for name, _, a, b in p.names:
        if name.startswith("q"):
            x[a:b] = _closed_q(rng)
    lam_g = rng.normal(size=p._ng)
    d = rng.normal(size=p._nw)
    g, J = (np.asarray(v) for v in p.jac_g()(x, []))
    dd = ca.MX.sym("d", p._nw)
    Jd_ad = np.asarray(ca.Function("Jd", [p.wv, dd], [ca.jtimes(p.gv, p.wv, dd)])(x, d)).ravel()
    assert np.abs(J @ d - Jd_ad).max() < 1e-8 * max(1.0, np.abs(Jd_ad).max())
    lf = ca.MX.sym("lf")
    lg = ca.MX.sym("lg", p._ng)
    L = lf * p.obj + ca.dot(lg, p.gv)
    Hd_ad = np.asarray(ca.Function("Hd", [p.wv, lf, lg, dd], [ca.jtimes(ca.gradient(L, p.wv), p.wv, dd)])(x, 0.7, lam_g, d)).ravel()
    Hu = np.asarray(ca.densify(p.hess_lag()(x, [], 0.7, lam_g)))
    H = Hu + np.triu(Hu, 1).T
    assert np.abs(H @ d - Hd_ad).max() < 1e-8 * max(1.0, np.abs(Hd_ad).max())
    # the stage residual against the model's own D, Cqd, G (MX Functions, not the expanded ones)
    for _ in range(3):
        q, v, a = _closed_q(rng), rng.normal(size=20), rng.normal(size=20)
        u, lam = rng.normal(size=10), rng.normal(size=9)
        _, Jc = p.f_phi(q)
        ref = (np.asarray(robot.m.D(q)) @ a + np.asarray(robot.m.Cqd(q, v)).ravel() + np.asarray(robot.m.G(q)).ravel()
               - robot.B @ u - np.asarray(Jc).T @ lam)
        res = np.asarray(p.f_res(np.r_[q, v, a, u, lam])).ravel()
        assert np.abs(res - ref).max() < 1e-9 * max(1.0, np.abs(ref).max())


def test_newton_euler_inverse_dynamics_equals_the_model_mass_matrix_form(robot):
    """ID(q, qd, qdd) of gaitopt.inverse_dynamics (Newton-Euler, no D) equals D qdd + C qd + G of
    the model's public Functions on random states on the closure loop."""
    from mtc_codegen.gaitopt.inverse_dynamics import inverse_dynamics
    ID = inverse_dynamics(robot.m)
    rng = np.random.default_rng(11)
    for _ in range(6):
        q, qd, qdd = _closed_q(rng), rng.normal(0, 2, 20), rng.normal(0, 20, 20)
        ref = np.asarray(robot.m.D(q)) @ qdd + np.asarray(robot.m.Cqd(q, qd)).ravel() + np.asarray(robot.m.G(q)).ravel()
        got = np.asarray(ID(q, qd, qdd)).ravel()
        assert np.abs(got - ref).max() < 1e-9 * max(1.0, np.abs(ref).max()), np.abs(got - ref).max()
