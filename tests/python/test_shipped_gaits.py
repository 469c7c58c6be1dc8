"""The shipped gait libraries (trajectories/*.json, made by `mtc gait regenerate-all` with the
full-order optimizer over velocity grids) carry what the runtime needs, and their sampled states
satisfy the optimizer's constraints: relabeling periodicity (period one, or period two for lateral
gaits), the landing point, the stance foot at rest and fixed, springs rigid, the post-impact state
with the new stance foot at rest; the Bezier outputs and the reduced-order orbit are what the
samples say. And (issue 11) every gait, at its nodes and at 10 points between nodes (the
velocity and torque linear, position the cubic Hermite curve of the node positions and velocities), stays inside the
robot's motor torque-speed envelope, the joint ranges with margins (0.15 rad; the stance knee
0.3 rad from its extension stop), the stance toe torque band (+-10 N m) and the swing clearance
band (flat and inclines 0.06-0.15 m at mid-swing; stairs >= 0.05 m over every edge along the foot).
The model checks use the control model (mtc_codegen.model.cassie) through its CasADi functions;
the robot facts come from codegen/cassie.yaml (mtc_codegen.robot), not from the optimizer.
"""
import json
import math
import subprocess
from pathlib import Path

import simutil

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
MTC = ROOT / "target" / "release" / "mtc"
OUTPUTS = simutil.OUTPUTS
MIRROR = simutil.model_output_mirror()
FLAT_VX = [-0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0]
FLAT_VY = [-0.3, -0.15, 0.0, 0.15, 0.3]
INCLINE_VX = [0.2, 0.35, 0.5]
STAIR_T = [0.5, 0.45, 0.4]
# name: terrain, {axis: values}, step time of gait (velocity), step [x, z] of gait (velocity)
SHIPPED = {
    "march": ({"kind": "march"}, None, lambda v: 0.4, lambda v: (0.0, 0.0)),
    "flat": ({"kind": "flat"}, {"vx": FLAT_VX, "vy": FLAT_VY}, lambda v: 0.4, lambda v: (v[0] * 0.4, 0.0)),
    "stairs-hw": ({"kind": "stairs", "rise": 0.0635, "run": 0.305}, {"vx": [0.305 / T for T in STAIR_T]},
                  lambda v: 0.305 / v[0], lambda v: (0.305, 0.0635)),
    "stairs-20x25": ({"kind": "stairs", "rise": 0.20, "run": 0.25}, {"vx": [0.25 / T for T in STAIR_T]},
                     lambda v: 0.25 / v[0], lambda v: (0.25, 0.20)),
}
for _d in (4, 8, 15, 20):
    SHIPPED["incline-%d" % _d] = ({"kind": "incline", "deg": float(_d)}, {"vx": INCLINE_VX}, lambda v: 0.4,
                                  lambda v, d=_d: (v[0] * 0.4, v[0] * 0.4 * math.tan(math.radians(d))))
# Points the optimizer could not solve (trajectories/README.md lists them): none may be missing
# silently; a library with a hole lists the axis value left out here.
# stairs-20x25 T = 0.4 s: not converged, IPOPT Infeasible_Problem_Detected after 630 iterations,
# constraint violation 2.9e-3 (worst: gauge), warm-started from T = 0.45 s (whose gait is on the knee
# speed bound, 0.75 of the envelope, and on the torque envelope, hip pitch 0.80).
# stairs-hw T = 0.4 s: converges, but its one-step replay misses the 0.08 m on-path bound (0.084 m;
# regenerate.STAIRS_LEFT_OUT, not solved).
LEFT_OUT = {("stairs-20x25", "vx"): [0.25 / 0.4], ("stairs-hw", "vx"): [0.305 / 0.4]}
# Libraries with no feasible point under issue 11's constraints: kept from the previous optimizer,
# listed in trajectories/README.md and in regenerate.STAIRS_UNREACHABLE (test below). None now.
NOT_REGENERATED = set()
TOL = 1e-6  # the optimizer accepts a constraint violation up to 1e-6, it reports ~1e-7
# Between nodes (10 points per interval, position cubic Hermite): joint angles may pass a node's bound
# by the curvature of the interpolant, at most this much (rad, m; measured: 0.011 rad, stairs-hw
# swing hip roll; the bounds hold exactly at the nodes, where the optimizer imposes them).
BETWEEN = {"range": 0.015, "clearance": 0.005}


def load(name):
    return json.loads((ROOT / "trajectories" / (name + ".json")).read_text())


def gaits():
    for name in SHIPPED:
        lib = load(name)
        for i, g in enumerate(lib["gaits"]):
            yield pytest.param(name, lib, i, g, id="%s-%d" % (name, i))


def bezier(a, s):
    a = np.asarray(a, float)
    m = len(a) - 1
    return sum(a[j] * math.comb(m, j) * s**j * (1 - s) ** (m - j) for j in range(m + 1))


@pytest.fixture(scope="module")
def model():
    pytest.importorskip("mtc_codegen.model.cassie")
    import casadi as ca
    from mtc_codegen.gaitopt.robot import Robot

    r = Robot()
    q = ca.SX.sym("q", 20)
    feet = r.m.feet(q)
    J = ca.Function("Jfeet", [q], [ca.jacobian(feet, q)])
    F = ca.Function("feet", [q], [feet]).expand()
    return r, J, F


@pytest.fixture(scope="module")
def facts():
    from mtc_codegen import robot
    return robot.load()


def test_every_shipped_library_covers_its_grid():
    for name, (terrain, axes, _, _) in SHIPPED.items():
        lib = load(name)
        assert lib["format"] == "mtc-gait/1" and lib["name"] == name
        assert lib["terrain"] == terrain, name
        assert lib["provenance"]["source_format"] == "mtc-optimize", name
        src = lib["provenance"]["source"]
        assert "mtc gait optimize --terrain" in src
        if axes is None:
            assert lib["grid"]["axes"] == [] and len(lib["gaits"]) == 1
        else:
            want = [{"name": k, "values": [v for v in vals if v not in LEFT_OUT.get((name, k), [])]} for k, vals in axes.items()]
            assert [a["name"] for a in lib["grid"]["axes"]] == [a["name"] for a in want]
            for a, w in zip(lib["grid"]["axes"], want):
                assert np.allclose(a["values"], w["values"], atol=1e-12), (name, a, w)
            n = int(np.prod([len(a["values"]) for a in want]))
            assert len(lib["gaits"]) == n
            # row-major over the grid, last axis fastest
            pts = [list(p) for p in np.array(np.meshgrid(*[a["values"] for a in lib["grid"]["axes"]], indexing="ij")).reshape(len(want), -1).T]
            assert np.allclose([g["velocity"] for g in lib["gaits"]], pts, atol=1e-12), name
        r = subprocess.run([str(MTC), "gait", "show", str(ROOT / "trajectories" / (name + ".json"))], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr


def test_unregenerated_libraries_are_the_documented_infeasible_ones():
    from mtc_codegen.gaitopt import regenerate
    readme = (ROOT / "trajectories" / "README.md").read_text()
    shipped = {p.stem for p in (ROOT / "trajectories").glob("*.json")}
    assert shipped == set(SHIPPED) | NOT_REGENERATED
    for name in NOT_REGENERATED:
        assert name in regenerate.STAIRS_UNREACHABLE
        assert "`%s.json`" % name in readme and "no feasible gait" in readme
        assert any(k.startswith(name) for k, _ in regenerate.NOT_SOLVED)


def test_march_is_the_flat_grids_zero_entry():
    flat, march = load("flat"), load("march")
    g0 = next(g for g in flat["gaits"] if g["velocity"] == [0.0, 0.0])
    assert march["gaits"][0]["right"] == g0["right"] and march["gaits"][0]["orbit"] == g0["orbit"]


def _vel(lib, g):
    return g["velocity"] if g["velocity"] else [0.0]


def _mirror_partner(lib, g):
    """The gait at (vx, -vy) (itself when vy = 0 or no vy axis)."""
    names = [a["name"] for a in lib["grid"]["axes"]]
    if "vy" not in names:
        return g
    v = list(g["velocity"])
    v[1] = -v[1]
    return next(h for h in lib["gaits"] if np.allclose(h["velocity"], v))


@pytest.mark.parametrize("name,lib,i,g", list(gaits()))
def test_gait_carries_what_the_runtime_needs(name, lib, i, g):
    _, _, Tof, step = SHIPPED[name]
    v = _vel(lib, g)
    T = Tof(v)
    px, pz = step(v)
    assert abs(g["step_time"] - T) < 1e-9
    assert g["phase"] == {"variable": "time", "t0": 0.0, "tf": g["step_time"]}
    M = g["bezier_degree"]
    assert M == 5
    assert math.isfinite(g["step_width"]) and 0.12 - TOL <= g["step_width"] <= 0.40 + TOL
    for d, stance in [(g["right"], "right"), (g["left"], "left")]:
        assert d["stance"] == stance and d["outputs"] == OUTPUTS
        assert len(d["coefficients"]) == 9
        assert all(len(row) == M + 1 and all(math.isfinite(x) for x in row) for row in d["coefficients"])
        s = d["samples"]
        assert len(s["coordinates"]) == 20 and len(s["q"]) == len(s["t"]) == len(s["dq"]) == len(s["u"]) >= 5
        assert s["t"][0] == 0.0 and abs(s["t"][-1] - T) < 1e-9
        assert all(len(x) == 20 and all(math.isfinite(y) for y in x) for x in s["q"] + s["dq"])
        assert all(len(x) == 10 and all(math.isfinite(y) for y in x) for x in s["u"])
    # left(vx, vy) is the mirror image of right(vx, -vy) (period one: of right itself)
    partner = _mirror_partner(lib, g)
    if partner is g:
        assert g["left"]["relabeled_from"] == "right"
    R, L = dict(zip(OUTPUTS, partner["right"]["coefficients"])), dict(zip(OUTPUTS, g["left"]["coefficients"]))
    for k in OUTPUTS:
        assert L[k] == [MIRROR[k] * x + 0.0 for x in R[k]], k
    R = dict(zip(OUTPUTS, g["right"]["coefficients"]))
    o = g["orbit"]
    n = len(o["t"])
    assert n >= 5 and o["t"][0] == 0.0 and abs(o["t"][-1] - T) < 1e-9
    assert all(len(o[k]) == n and all(math.isfinite(x) for x in o[k]) for k in ["r_c", "theta_c", "L", "tau"])
    assert 30.0 < o["mass"] < 35.0 and o["g"] == 9.81
    for key, idx in [("minus", -1), ("plus", 0)]:
        st = o["impact"][key]
        assert set(st) == {"theta_c", "L", "r_c", "rdot_c", "thetadot_c"}
        assert st["theta_c"] == o["theta_c"][idx] and st["L"] == o["L"][idx] and st["r_c"] == o["r_c"][idx]
    assert np.allclose(o["impact"]["p_st_sw"], [px, pz], atol=TOL), (o["impact"]["p_st_sw"], px, pz)
    res = dict(zip(OUTPUTS, g["right"]["fit_residual"]))
    assert abs(bezier(R["p_st_sw_x"], 1.0) - px) < 1e-3 + 3 * res["p_st_sw_x"]
    assert abs(bezier(R["p_st_sw_z"], 1.0) - pz) < 1e-3 + 3 * res["p_st_sw_z"]
    if v[0] > 0.1:
        assert o["L"][0] > 0 and o["L"][-1] > 0, "forward walking: positive momentum about the stance foot"


def _domains(r, lib, g):
    """Both steps of the gait as right-stance solutions: (q, dq, u, width) of the right domain and
    of the left one mirrored back (S q_left; motor torques swapped and signed)."""
    S = r.mirror_matrix()
    from mtc_codegen.gaitopt.export import motor_mirror
    Mu = motor_mirror(r)
    out = []
    partner = _mirror_partner(lib, g)
    for d, mirror, w in ((g["right"], False, g["step_width"]), (g["left"], True, partner["step_width"])):
        s = d["samples"]
        q, dq, u = np.array(s["q"]), np.array(s["dq"]), np.array(s["u"])
        if mirror:
            q, dq, u = q @ S.T, dq @ S.T, u @ Mu.T
        out.append((np.array(s["t"]), q, dq, u, w))
    return out


@pytest.mark.parametrize("name,lib,i,g", list(gaits()))
def test_samples_satisfy_the_optimizer_constraints(model, name, lib, i, g):
    r, J, F = model
    S = r.mirror_matrix()
    px, pz = g["orbit"]["impact"]["p_st_sw"]
    doms = _domains(r, lib, g)
    T = g["step_time"]
    vy = g["velocity"][1] if len(g["velocity"]) > 1 else 0.0
    assert doms[0][4] - doms[1][4] == pytest.approx(2 * vy * T, abs=TOL), "w_A - w_B = 2 vy T"
    for a, (t, q, dq, u, W) in enumerate(doms):
        N = len(q) - 1
        nxt = doms[(a + 1) % 2][1]
        # Relabeling periodicity: the next step's node 0 is this one's end, mirrored.
        assert np.abs(nxt[0] - S @ (q[N] - np.r_[px, W, pz, np.zeros(17)])).max() < TOL
        feet = lambda x: np.asarray(F(x)).ravel()
        f1 = feet(q[1])
        assert np.abs((f1[6:9] + f1[9:12])[:2] / 2).max() < TOL, "gauge"
        for k in range(1, N + 1):
            fk = feet(q[k])
            assert np.abs(fk[6:12] - f1[6:12]).max() < 1e-5, "stance foot fixed at node %d" % k
            assert np.abs(np.asarray(r.springs(q[k])).ravel()).max() < 1e-5, "springs rigid at node %d" % k
            vR = (np.asarray(J(q[k])) @ dq[k])[6:12]
            assert np.abs(vR).max() < 1e-5, "stance foot at rest at node %d: %s" % (k, vR)
        fN = feet(q[N])
        assert np.abs((fN[0:3] + fN[3:6]) / 2 - [px, W, pz]).max() < TOL, "landing point"
        vL = (np.asarray(J(q[N])) @ (S @ doms[(a + 1) % 2][2][0]))[0:6]
        assert np.abs(vL).max() < 1e-5, vL
    s = g["right"]["samples"]
    q = np.array(s["q"])
    N = len(q) - 1
    H = np.array([np.asarray(r.outputs(x, "right")).ravel() for x in q])
    ph = np.linspace(0, 1, N + 1)
    for j, (row, e) in enumerate(zip(g["right"]["coefficients"], g["right"]["fit_residual"])):
        rms = math.sqrt(np.mean((bezier(row, ph) - H[:, j]) ** 2))
        assert abs(rms - e) < 1e-9 + 1e-6 * e, (OUTPUTS[j], rms, e)
        assert e < 0.05, (OUTPUTS[j], e)
    o = g["orbit"]
    for k in range(N + 1):
        fk = np.asarray(F(q[k])).ravel()
        c = np.asarray(r.com(q[k])).ravel() - (fk[6:9] + fk[9:12]) / 2
        assert abs(math.atan2(c[0], c[2]) - o["theta_c"][k]) < 1e-9
        assert abs(math.hypot(c[0], c[2]) - o["r_c"][k]) < 1e-9


def _between(t, q, dq, u, n=10):
    """Nodes and n points inside every interval: v, u linear, q the cubic Hermite curve through
    q_k, q_k+1 with slopes v_k, v_k+1."""
    pts = []
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        for j in range(n + 1):
            x = j / (n + 1)
            h00, h10, h01, h11 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x, -2 * x**3 + 3 * x**2, x**3 - x**2
            qk = h00 * q[k] + h10 * h * dq[k] + h01 * q[k + 1] + h11 * h * dq[k + 1]
            pts.append((t[k] + x * h, j == 0, qk, dq[k] + (dq[k + 1] - dq[k]) * x, u[k] + (u[k + 1] - u[k]) * x))
    pts.append((t[-1], True, q[-1], dq[-1], u[-1]))
    return pts


def _edge_heights(toe, heel, rise, run):
    """Height of the foot line above each stair edge under it (edges at x = -run/2 (z 0), +run/2 (z rise))."""
    out = []
    for xe, top in ((-run / 2, 0.0), (run / 2, rise)):
        lo, hi = sorted([toe[0], heel[0]])
        if lo <= xe <= hi and hi > lo:
            out.append(heel[2] + (toe[2] - heel[2]) * (xe - heel[0]) / (toe[0] - heel[0]) - top)
    return out


@pytest.mark.parametrize("name,lib,i,g", list(gaits()))
def test_gait_stays_inside_the_robot_limits_at_and_between_nodes(model, facts, name, lib, i, g):
    r, _, F = model
    tmax, w0 = np.asarray(facts.torque_limit), np.asarray(facts.no_load_speed)
    lo = np.array([facts.range_model(leg, j)[0] for leg in range(2) for j in range(7)]) + 0.15
    hi = np.array([facts.range_model(leg, j)[1] for leg in range(2) for j in range(7)]) - 0.15
    knee_stop = facts.range_model(1, 3)[1]       # the right knee's extension stop (model convention)
    assert facts.to_wire(1, 3, knee_stop) == pytest.approx(-0.6458)
    motor = np.array([6 + 7 * leg + j for leg in range(2) for j in (0, 1, 2, 3, 6)])
    terrain = lib["terrain"]
    alpha = math.radians(terrain.get("deg", 0.0)) if terrain["kind"] == "incline" else 0.0
    ca_, sa = math.cos(alpha), math.sin(alpha)
    for t, q, dq, u, _ in _domains(r, lib, g):
        T = t[-1]
        mid_swing = []
        for tk, node, qk, vk, uk in _between(t, q, dq, u):
            slack = 1e-6 if node else BETWEEN["range"]
            w = vk[motor]
            lim = np.minimum(tmax, np.maximum(0.0, 2 * tmax * (1 - np.abs(w) / w0)))
            assert np.all(np.abs(uk) <= lim + 1e-6), ("envelope", tk, np.abs(uk) - lim)
            assert np.all(qk[6:] >= lo - slack) and np.all(qk[6:] <= hi + slack), ("range", tk, qk[6:] - lo, hi - qk[6:])
            assert qk[13 + 3] <= knee_stop - 0.3 + slack, ("stance knee", tk, qk[16])
            assert abs(uk[9]) <= 10 + 1e-6, ("stance toe torque", tk, uk[9])
            f = np.asarray(F(qk)).ravel()
            toe, heel = f[0:3], f[3:6]
            if terrain["kind"] == "stairs":
                if 0 < tk < T:
                    for e in _edge_heights(toe, heel, terrain["rise"], terrain["run"]):
                        assert e >= 0.05 - (1e-6 if node else BETWEEN["clearance"]), ("edge clearance", tk, e)
            else:
                # heights above the terrain plane through the stance foot (S frame)
                zs = [-sa * p[0] + ca_ * p[2] for p in (toe, heel)]
                assert max(zs) <= 0.15 + (1e-6 if node else BETWEEN["clearance"]), ("clearance above 0.15 m", tk, zs)
                if abs(tk - T / 2) < 1e-9:
                    mid_swing = zs
        if terrain["kind"] != "stairs":
            assert mid_swing and min(mid_swing) >= 0.06 - 1e-6, ("mid-swing clearance", mid_swing)
