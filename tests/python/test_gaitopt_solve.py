"""A short, coarse `mtc gait optimize` (flat, 3 intervals) converges, and its result is checked
independently of the NLP: the equations of motion with the exported torques and forces, the
stance-foot and spring constraints, friction and unilateral forces, torque limits, the landing
point, and periodicity after the impact (recomputed here by a linear solve of the rigid impact)
and the relabeling. About 20 s (the exact Hessian is assembled per stage, `Problem.hess_lag`)."""
import json
import os
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import scipy.io as sio

ROOT = Path(__file__).resolve().parents[2]
pytest.importorskip("mtc_codegen.model.cassie")


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    d = tmp_path_factory.mktemp("opt")
    out, mat = d / "flat-coarse.json", d / "flat-coarse.mat"
    t0 = time.time()
    p = subprocess.run([str(ROOT / "target/release/mtc"), "gait", "optimize", "--terrain", "flat", "--speed", "0.4",
                        "--nodes", "3", "--max-iter", "300", "-o", str(out), "--export-frost", str(mat)],
                       capture_output=True, text=True, env=dict(os.environ, MTC_ROOT=str(ROOT)))
    assert p.returncode == 0, p.stderr[-3000:]
    last = p.stdout.strip().splitlines()[-1]
    print("coarse solve: %s (%.0f s wall)" % (last, time.time() - t0))
    return json.loads(out.read_text()), sio.loadmat(str(mat)), last


@pytest.fixture(scope="module")
def robot():
    from mtc_codegen.gaitopt.robot import Robot
    return Robot()


def test_reports_the_solve_on_its_last_line(solved):
    _, _, last = solved
    assert last.startswith("solved: violation=")
    fields = dict(kv.split("=") for kv in last.split()[1:])
    assert float(fields["violation"]) <= 1e-6
    assert int(fields["iterations"]) > 0 and float(fields["objective"]) > 0


def _stance(mat):
    opt = mat["GaitLibrary"][0, 0]["opt"][0, 0]
    st = opt["states"][0, 0][0, 0]
    inp = opt["inputs"][0, 0][0, 0]
    imp = opt["states"][0, 0][1, 0]
    return st["x"][0, 0], st["dx"][0, 0], st["ddx"][0, 0], inp["u"][0, 0], inp["fRightToeBottom"][0, 0], inp["fqfixed"][0, 0], imp


def test_equations_of_motion_and_constraints_hold_at_every_node(solved, robot):
    import casadi as ca
    _, mat, _ = solved
    X, DX, DDX, U, F, FQ, _ = _stance(mat)
    q = ca.MX.sym("q", 20)
    phi = ca.vertcat(robot.contact_pos(q, "right"), robot.springs(q))
    Jf = ca.Function("J", [q], [phi, ca.jacobian(phi, q)])
    n = X.shape[1]
    phi1 = np.asarray(Jf(X[:, 1])[0]).ravel()
    for k in range(n):
        qk, vk = X[:, k], DX[:, k]
        D = np.asarray(robot.m.D(qk))
        H = np.asarray(robot.m.Cqd(qk, vk)).ravel() + np.asarray(robot.m.G(qk)).ravel()
        ph, J = (np.asarray(x) for x in Jf(qk))
        lam = np.r_[F[:, k], FQ[:, k]]
        res = D @ DDX[:, k] + H - robot.B @ U[:, k] - J.T @ lam
        assert np.abs(res).max() < 1e-5 * max(1.0, np.abs(H).max()), (k, np.abs(res).max())
        assert np.all(np.abs(U[:, k]) <= robot.torque_limit + 1e-6)
        Fz = F[2, k] + F[4, k]
        assert F[2, k] > -1e-6 and F[4, k] > -1e-6 and Fz > -1e-6
        assert abs(F[0, k]) <= 0.6 * Fz + 1e-6 and abs(F[1, k] + F[3, k]) <= 0.6 * Fz + 1e-6
        if k >= 1:
            ph = ph.ravel()
            assert abs(ph[2]) < 1e-6 and abs(ph[4]) < 1e-6, "stance toe and heel on the ground"
            assert np.abs(ph[5:9]).max() < 1e-6, "springs rigid"
            assert np.abs(ph[[0, 1, 3]] - phi1[[0, 1, 3]]).max() < 1e-6, "stance foot does not slip"
            assert np.abs(J.ravel().reshape(9, 20) @ vk).max() < 1e-6


def test_periodic_after_impact_and_relabeling(solved, robot):
    import casadi as ca
    lib, mat, _ = solved
    X, DX, _, _, _, _, imp = _stance(mat)
    qN, vN = X[:, -1], DX[:, -1]
    q = ca.MX.sym("q", 20)
    phiL = ca.vertcat(robot.contact_pos(q, "left"), robot.springs(q))
    JL = np.asarray(ca.Function("J", [q], [ca.jacobian(phiL, q)])(qN))
    D = np.asarray(robot.m.D(qN))
    # Rigid impact as a linear solve: [D -J'; J 0] [v+; Lambda] = [D v-; 0].
    K = np.block([[D, -JL.T], [JL, np.zeros((9, 9))]])
    sol = np.linalg.lstsq(K, np.r_[D @ vN, np.zeros(9)], rcond=None)[0]
    vplus = sol[:20]
    assert np.abs(vplus - imp["dxn"][0, 0].ravel()).max() < 1e-5
    toeL, heelL = (np.asarray(x).ravel() for x in robot.feet_W(qN)["left"])
    toeR, heelR = (np.asarray(x).ravel() for x in robot.feet_W(qN)["right"])
    mid = (toeL + heelL) / 2
    assert abs(mid[0] - (toeR + heelR)[0] / 2 - 0.4 * 0.4) < 1e-6, "step length = speed x step time"
    assert abs(toeL[2]) < 1e-6 and abs(heelL[2]) < 1e-6, "lands flat on the ground"
    S = robot.mirror_matrix()
    shift = np.r_[mid, np.zeros(17)]
    assert np.abs(S @ (qN - shift) - X[:, 0]).max() < 1e-6
    assert np.abs(S @ vplus - DX[:, 0]).max() < 1e-5
    g = lib["gaits"][0]
    assert g["right"]["outputs"][4] == "r_c" and len(g["right"]["coefficients"][0]) == 6
    assert g["left"]["relabeled_from"] == "right"
    o = g["orbit"]
    assert o["impact"]["p_st_sw"][0] == pytest.approx(0.16, abs=1e-6)
