"""Stance-ankle MPC: the compiled solvers (through `mtc mpc solve --json`) against an independent
solve of the printed QP (qpOASES through CasADi), the JSON's standard form against its own stage
data, the runtime's stage data against the Python CasADi formulation (at each grid gait and
interpolated between them), impact maps, determinism."""
import json
import math
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from mtc_codegen import impact, mpc

ROOT = Path(__file__).resolve().parents[2]
MTC = ROOT / "target" / "release" / "mtc"
TERRAIN = "flat"


def solve(theta, L, t_imp, solver="default", extra=()):
    if not MTC.exists():
        pytest.skip("needs target/release/mtc (cargo build --release)")
    cmd = [str(MTC), "mpc", "solve", "--terrain", TERRAIN, "--theta", repr(theta), "--momentum", repr(L),
           "--time-to-impact", repr(t_imp), "--solver", solver, "--json", *extra]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode == 2 and "not compiled in" in out.stderr:
        pytest.skip("terrain %s not compiled into this build (MTC_TERRAINS)" % TERRAIN)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


CASES = [
    (-0.05, 10.0, 0.35, ()),
    (0.02, 14.0, 0.2, ()),
    (-0.15, 25.0, 0.3, ()),  # far off: bounds active
    (0.1, 4.0, 0.05, ("--u-min", "-10", "--u-max", "12")),
    (-0.1, 9.0, 0.39, ("--u-min", "-3", "--u-max", "3")),
    (0.07, 9.6, 0.0, ()),
]


def independent_qp(std):
    P = np.array(std["P"]); q = np.array(std["q"])
    A = np.array(std["A_eq"]); b = np.array(std["b_eq"])
    inf = 1e20
    lb = np.array([-inf if v is None else v for v in std["lb"]])
    ub = np.array([inf if v is None else v for v in std["ub"]])
    z = ca.SX.sym("z", P.shape[0])
    qp = {"x": z, "f": 0.5 * ca.mtimes([z.T, ca.DM(P), z]) + ca.dot(ca.DM(q), z), "g": ca.mtimes(ca.DM(A), z)}
    S = ca.qpsol("S", "qpoases", qp, {"printLevel": "none", "error_on_fail": True})
    r = S(lbg=b, ubg=b, lbx=lb, ubx=ub)
    return np.array(r["x"]).ravel()


@pytest.mark.parametrize("theta,L,t_imp,extra", CASES)
@pytest.mark.parametrize("solver", ["default", "reference"])
def test_solution_matches_independent_qp(theta, L, t_imp, extra, solver):
    d = solve(theta, L, t_imp, solver, extra)
    assert d["status"] == "optimal"
    std = d["qp"]["standard"]
    z = independent_qp(std)
    i = std["tau_index"]
    n = d["qp"]["N"]
    tau_ind = z[i:i + n]
    tau = np.array(d["tau"])
    assert np.max(np.abs(tau - tau_ind)) < 1e-6, (solver, np.max(np.abs(tau - tau_ind)))
    # the default never leaves the bounds; qrqp's result may by round-off
    slack = 0.0 if solver == "default" else 1e-9
    assert np.all(tau >= d["qp"]["u_min"] - slack) and np.all(tau <= d["qp"]["u_max"] + slack)
    x = np.array(d["x"])
    assert np.max(np.abs(x.ravel() - z[:2 * (n + 1)])) < 1e-5 * (1 + np.max(np.abs(x)))


def test_some_cases_have_active_bounds():
    active = 0
    for theta, L, t_imp, extra in CASES:
        d = solve(theta, L, t_imp, "default", extra)
        tau = np.array(d["tau"])
        active += int(np.any(np.isclose(tau, d["qp"]["u_min"])) or np.any(np.isclose(tau, d["qp"]["u_max"])))
    assert active >= 2


def test_standard_form_matches_stage_data():
    """Rebuild eq. QP from "stages", "impact", "x_des", weights; compare with "standard"."""
    d = solve(-0.05, 10.0, 0.27)
    qp = d["qp"]
    n = qp["N"]
    nz = 2 * (n + 1) + 2 + n
    iimp, iu = 2 * (n + 1), 2 * (n + 1) + 2
    Q, Qi, H = np.array(qp["Q"]), np.array(qp["Q_imp"]), qp["H"]
    P = np.zeros((nz, nz)); q = np.zeros(nz)
    for k in range(1, n + 1):
        P[2 * k:2 * k + 2, 2 * k:2 * k + 2] = 2 * Q
        q[2 * k:2 * k + 2] = -2 * Q @ np.array(qp["x_des"][k])
    P[iimp:iimp + 2, iimp:iimp + 2] = 2 * Qi
    q[iimp:iimp + 2] = -2 * Qi @ np.array(qp["x_imp_des"])
    for k in range(n):
        P[iu + k, iu + k] = 2 * H
    kimp = qp["impact"]["node"]
    rows, rhs = [], []
    for i in range(2):
        r = np.zeros(nz); r[i] = 1; rows.append(r); rhs.append(qp["x0"][i])
    for k, st in enumerate(qp["stages"]):
        A, b = np.array(st["A"]), np.array(st["b"])
        src = iimp if k == kimp else 2 * k
        for i in range(2):
            r = np.zeros(nz); r[2 * (k + 1) + i] = 1; r[src:src + 2] -= A[i]; r[iu + k] = -b[i]
            rows.append(r); rhs.append(0.0)
    M, c = np.array(qp["impact"]["M"]), np.array(qp["impact"]["c"])
    for i in range(2):
        r = np.zeros(nz); r[iimp + i] = 1; r[2 * kimp:2 * kimp + 2] -= M[i]; rows.append(r); rhs.append(c[i])
    std = qp["standard"]
    assert np.allclose(P, std["P"], atol=0, rtol=1e-15)
    assert np.allclose(q, std["q"], atol=1e-12)
    assert np.allclose(np.array(rows), std["A_eq"], atol=1e-14)
    assert np.allclose(rhs, std["b_eq"], atol=1e-14)
    # every stage is the exact ZOH of eq. newALIP at its r_c (independent formula, scipy expm)
    from scipy.linalg import expm
    m, g = qp["m"], qp["g"]
    for st in qp["stages"]:
        r, dt = st["r_c"], st["dt"]
        Ac = np.array([[0, 1 / (m * r * r)], [m * g * r, 0]])
        E = expm(np.block([[Ac, np.array([[0], [1]])], [np.zeros((1, 3))]]) * dt)
        assert np.allclose(E[:2, :2], st["A"], rtol=1e-11, atol=1e-13)
        assert np.allclose(E[:2, 2], st["b"], rtol=1e-11, atol=1e-15)
    assert abs(sum(st["dt"] for st in qp["stages"]) - 0.4) < 1e-12 or kimp == n


def test_generated_data_matches_python_formulation():
    """The runtime's stage data (Rust, mtc::mpc, through the CLI) equals the CasADi formulation."""
    d = solve(0.03, 11.0, 0.123)
    lib = json.loads((ROOT / "trajectories" / (TERRAIN + ".json")).read_text())
    # without --velocity the runtime takes the grid gait nearest zero velocity (the first such)
    gi = min(range(len(lib["gaits"])), key=lambda k: sum(v * v for v in lib["gaits"][k]["velocity"]))
    prob = mpc.Problem(lib, mpc.config(TERRAIN), TERRAIN.replace("-", "_"), gi)
    qp = d["qp"]
    M, c = qp["impact"]["M"], qp["impact"]["c"]
    p = [0.03, 11.0, 0.123, qp["u_min"], qp["u_max"], M[0][0], M[0][1], M[1][0], M[1][1], c[0], c[1]]
    out = prob.data_function()(p)
    A, b, xd = np.array(out[0]), np.array(out[1]), np.array(out[2])
    for k, st in enumerate(qp["stages"]):
        assert np.allclose(A[:, 2 * k:2 * k + 2], st["A"], rtol=1e-13, atol=1e-15)
        assert np.allclose(b[:, k], st["b"], rtol=1e-13, atol=1e-16)
    assert np.allclose(xd.T, qp["x_des"], rtol=1e-13, atol=1e-13)
    assert int(out[4]) == qp["impact"]["node"]
    Ml, cl = mpc.impact_constants(lib["gaits"][gi]["orbit"])
    assert np.allclose(Ml, M) and np.allclose(cl, c)


def test_stage_data_at_each_grid_gait_and_between():
    """At a grid velocity the runtime's data is that gait's formulation (every gait of the vy = 0
    row and of one lateral column); midway between two grid vx (and between two vy), its x_des is
    the average of the two gaits' (the orbit interpolated by the command, bilinear on a 2-D grid)."""
    lib = json.loads((ROOT / "trajectories" / (TERRAIN + ".json")).read_text())
    vels = [list(g["velocity"]) + [0.0] * (2 - len(g["velocity"])) for g in lib["gaits"]]
    if len(vels) < 2:
        pytest.skip("%s has one gait" % TERRAIN)
    vxs = sorted({v[0] for v in vels})
    vys = sorted({v[1] for v in vels})
    pick = [i for i, v in enumerate(vels) if v[1] == 0.0 or v[0] == vxs[len(vxs) // 2]]
    arg = lambda v: "%r,%r" % (v[0], v[1])
    xd = {}
    for gi in pick:
        v = vels[gi]
        d = solve(0.03, 11.0, 0.2, extra=("--velocity", arg(v)))
        prob = mpc.Problem(lib, mpc.config(TERRAIN), TERRAIN.replace("-", "_"), gi)
        qp = d["qp"]
        M, c = qp["impact"]["M"], qp["impact"]["c"]
        out = prob.data_function()([0.03, 11.0, 0.2, qp["u_min"], qp["u_max"], M[0][0], M[0][1], M[1][0], M[1][1], c[0], c[1]])
        assert np.allclose(np.array(out[2]).T, qp["x_des"], rtol=1e-13, atol=1e-13), gi
        Ml, cl = mpc.impact_constants(lib["gaits"][gi]["orbit"])
        assert np.allclose(Ml, M) and np.allclose(cl, c)
        xd[tuple(v)] = np.array(qp["x_des"])
    a, b = (vxs[0], 0.0), (vxs[1], 0.0)
    mid = solve(0.03, 11.0, 0.2, extra=("--velocity", arg([0.5 * (a[0] + b[0]), 0.0])))
    assert mid["velocity"][0] == 0.5 * (a[0] + b[0])
    assert np.allclose(mid["qp"]["x_des"], 0.5 * (xd[a] + xd[b]), rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(xd[a] - xd[b])) > 1e-4, "the grid gaits' orbits are alike"
    if len(vys) > 1:
        vx = vxs[len(vxs) // 2]
        a, b = (vx, vys[-2]), (vx, vys[-1])
        mid = solve(0.03, 11.0, 0.2, extra=("--velocity", arg([vx, 0.5 * (a[1] + b[1])])))
        assert np.allclose(mid["qp"]["x_des"], 0.5 * (xd[a] + xd[b]), rtol=1e-12, atol=1e-12)


def test_bad_input_is_exit_2_one_line():
    if not MTC.exists():
        pytest.skip("needs target/release/mtc (cargo build --release)")
    for args in (["--theta", "nan", "--momentum", "1", "--time-to-impact", "0.1"],
                 ["--theta", "0", "--momentum", "1", "--time-to-impact", "-0.1"]):
        out = subprocess.run([str(MTC), "mpc", "solve", "--terrain", TERRAIN, *args], capture_output=True, text=True)
        assert out.returncode == 2, out
        assert out.stdout == "" and len(out.stderr.strip().splitlines()) == 1 and "bad input" in out.stderr


def consistent_nominal():
    m = 31.9
    tm, rm, rdm, lm = 0.13, 0.92, 0.05, 14.0
    thdm = lm / (m * rm * rm)
    px, pz = 0.27, 0.06
    xc, zc = rm * math.sin(tm) - px, rm * math.cos(tm) - pz
    rp, tp = math.hypot(xc, zc), math.atan(xc / zc)
    _, lp = impact.reduced_order(tm, lm, rm, rdm, rp, (px, pz), m, tp)
    minus = dict(theta_c=tm, L=lm, r_c=rm, rdot_c=rdm, thetadot_c=thdm)
    plus = dict(theta_c=tp, L=lp, r_c=rp, rdot_c=0.0, thetadot_c=lp / (m * rp * rp))
    return minus, plus, (px, pz), m


def test_python_linearized_map_is_first_order_of_laplus():
    minus, plus, P, m = consistent_nominal()
    M, c = impact.linearized(minus, plus, P, m)
    M, c = np.array(M), np.array(c)
    nl = lambda x: np.array(impact.reduced_order(x[0], x[1], minus["r_c"], minus["rdot_c"], plus["r_c"], P, m, plus["theta_c"]))
    x0 = np.array([minus["theta_c"], minus["L"]])
    assert np.allclose(M @ x0 + c, nl(x0), atol=1e-10)
    for d in (np.array([1.0, 0.0]), np.array([0.3, 20.0])):
        errs = [np.linalg.norm((M @ (x0 + s * d) + c - nl(x0 + s * d)) * [100, 1]) for s in (0.02, 0.01, 0.005)]
        assert 3.5 < errs[0] / errs[1] < 4.6 and 3.5 < errs[1] / errs[2] < 4.6, errs


def test_global_reference_generation_is_deterministic(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    mpc.generate_global(ROOT, a)
    mpc.generate_global(ROOT, b)
    names = sorted(p.name for p in (a / "mpc").iterdir())
    assert names == ["mpc_sizes.rs", "mtc_mpc_ref.c", "mtc_mpc_ref.h", "mtc_mpc_ref_consts.c", "mtc_mpc_ref_consts.h"]
    for n in names:
        assert (a / "mpc" / n).read_bytes() == (b / "mpc" / n).read_bytes(), n


def test_closed_pipe_is_quiet():
    """`mtc mpc solve --json | head -c 100`: the JSON (the dense standard form, well over a pipe
    buffer) meets a closed pipe; that is no error and no panic."""
    if not MTC.exists():
        pytest.skip("needs target/release/mtc (cargo build --release)")
    cmd = [str(MTC), "mpc", "solve", "--terrain", TERRAIN, "--theta", "0", "--momentum", "10",
           "--time-to-impact", "0.2", "--json"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.read(100)
    p.stdout.close()
    err = p.stderr.read().decode()
    rc = p.wait(timeout=30)
    if rc == 2 and "not compiled in" in err:
        pytest.skip("terrain %s not compiled into this build (MTC_TERRAINS)" % TERRAIN)
    assert rc == 0 and err == "", (rc, err)
