"""The shipped gait libraries (trajectories/*.json, made by `mtc gait regenerate-all` with the
full-order optimizer) carry what the runtime needs, and their sampled states satisfy the
optimizer's constraints: relabeling periodicity of the positions (q(0) = S (q(T) - shift)), the
landing point, the stance foot at rest and fixed, springs rigid, the post-impact state with the
new stance foot at rest; the Bezier outputs and the reduced-order orbit are what the samples say.
The model checks use the control model (mtc_codegen.model.cassie) through its CasADi functions.
"""
import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
MTC = ROOT / "target" / "release" / "mtc"
OUTPUTS = ["torso_pitch", "torso_roll", "stance_hip_yaw", "swing_hip_yaw", "r_c",
           "p_st_sw_x", "p_st_sw_y", "p_st_sw_z", "swing_toe_pitch"]
MIRRORED = {"torso_roll", "stance_hip_yaw", "swing_hip_yaw", "p_st_sw_y"}
# name: (terrain spec, speeds, step time, step [x, z]) as in trajectories/README.md
SHIPPED = {
    "march": ("march", [0.0], 0.4, lambda v: (0.0, 0.0)),
    "flat": ("flat", [0.3, 0.5], 0.4, lambda v: (v * 0.4, 0.0)),
    "incline-4": ("incline:4", [0.3], 0.4, lambda v: (0.12, 0.12 * math.tan(math.radians(4)))),
    "incline-8": ("incline:8", [0.3], 0.4, lambda v: (0.12, 0.12 * math.tan(math.radians(8)))),
    "incline-15": ("incline:15", [0.3], 0.4, lambda v: (0.12, 0.12 * math.tan(math.radians(15)))),
    "incline-20": ("incline:20", [0.3], 0.4, lambda v: (0.12, 0.12 * math.tan(math.radians(20)))),
    "stairs-20x25": ("stairs:0.2x0.25", [0.5], 0.5, lambda v: (0.25, 0.20)),
    "stairs-hw": ("stairs:0.0635x0.305", [0.61], 0.5, lambda v: (0.305, 0.0635)),
}
TOL = 1e-6  # the optimizer accepts a constraint violation up to 1e-6 (issue #7), it reports ~1e-7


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
    return r, J


def test_every_shipped_library_is_optimized_with_the_template_speeds_and_step_times():
    for name, (spec, speeds, T, _) in SHIPPED.items():
        lib = load(name)
        assert lib["format"] == "mtc-gait/1" and lib["name"] == name
        assert lib["provenance"]["source_format"] == "mtc-optimize", name
        src = lib["provenance"]["source"]
        for v in speeds:
            assert "mtc gait optimize --terrain %s --speed %s --step-time %s" % (spec, v if v else 0, T) in src, (name, src)
        assert len(lib["gaits"]) == len(speeds)
        if len(speeds) > 1:
            assert lib["grid"]["axes"] == [{"name": "vx", "values": speeds}]
            assert [g["velocity"] for g in lib["gaits"]] == [[v] for v in speeds]
        else:
            assert lib["grid"]["axes"] == [] and lib["gaits"][0]["velocity"] == []
        r = subprocess.run([str(MTC), "gait", "show", str(ROOT / "trajectories" / (name + ".json"))], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("name,lib,i,g", list(gaits()))
def test_gait_carries_what_the_runtime_needs(name, lib, i, g):
    spec, speeds, T, step = SHIPPED[name]
    px, pz = step(speeds[i])
    assert abs(g["step_time"] - T) < 1e-12
    assert g["phase"] == {"variable": "time", "t0": 0.0, "tf": T}
    M = g["bezier_degree"]
    assert M == 5
    assert math.isfinite(g["step_width"]) and 0.1 < g["step_width"] < 0.4
    for d, stance in [(g["right"], "right"), (g["left"], "left")]:
        assert d["stance"] == stance and d["outputs"] == OUTPUTS
        assert len(d["coefficients"]) == 9
        assert all(len(row) == M + 1 and all(math.isfinite(v) for v in row) for row in d["coefficients"])
        s = d["samples"]
        assert len(s["coordinates"]) == 20 and len(s["q"]) == len(s["t"]) == len(s["dq"]) >= 5
        assert s["t"][0] == 0.0 and abs(s["t"][-1] - T) < 1e-12
        assert all(len(x) == 20 and all(math.isfinite(v) for v in x) for x in s["q"] + s["dq"])
    assert g["left"]["relabeled_from"] == "right"
    R, L = dict(zip(OUTPUTS, g["right"]["coefficients"])), dict(zip(OUTPUTS, g["left"]["coefficients"]))
    for k in OUTPUTS:
        assert L[k] == [(-v if k in MIRRORED else v) for v in R[k]], k
    o = g["orbit"]
    n = len(o["t"])
    assert n >= 5 and o["t"][0] == 0.0 and abs(o["t"][-1] - T) < 1e-12
    assert all(len(o[k]) == n and all(math.isfinite(v) for v in o[k]) for k in ["r_c", "theta_c", "L", "tau"])
    assert 30.0 < o["mass"] < 35.0 and o["g"] == 9.81
    # The impact states are the orbit's ends: minus at t = T, plus (relabeled) at t = 0.
    for key, end, idx in [("minus", "theta_c", -1), ("plus", "theta_c", 0)]:
        st = o["impact"][key]
        assert set(st) == {"theta_c", "L", "r_c", "rdot_c", "thetadot_c"}
        assert st["theta_c"] == o["theta_c"][idx] and st["L"] == o["L"][idx] and st["r_c"] == o["r_c"][idx]
        assert all(math.isfinite(v) for v in st.values())
    assert np.allclose(o["impact"]["p_st_sw"], [px, pz], atol=TOL), (o["impact"]["p_st_sw"], px, pz)
    # The swing-foot outputs land where the orbit says (up to the fit residual).
    res = dict(zip(OUTPUTS, g["right"]["fit_residual"]))
    assert abs(bezier(R["p_st_sw_x"], 1.0) - px) < 1e-3 + 3 * res["p_st_sw_x"]
    assert abs(bezier(R["p_st_sw_z"], 1.0) - pz) < 1e-3 + 3 * res["p_st_sw_z"]
    if name != "march":
        assert o["L"][0] > 0 and o["L"][-1] > 0, "forward walking: positive momentum about the stance foot"


@pytest.mark.parametrize("name,lib,i,g", list(gaits()))
def test_samples_satisfy_the_optimizer_constraints(model, name, lib, i, g):
    r, J = model
    S = r.mirror_matrix()
    s = g["right"]["samples"]
    q, dq = np.array(s["q"]), np.array(s["dq"])
    N = len(q) - 1
    W = g["step_width"]
    px, pz = g["orbit"]["impact"]["p_st_sw"]
    # Relabeling periodicity of the positions: q(0) = S (q(T) - [px, W, pz, 0...]).
    shift = np.r_[px, W, pz, np.zeros(17)]
    assert np.abs(q[0] - S @ (q[N] - shift)).max() < TOL
    # The left samples are the mirror of the right ones.
    assert np.abs(np.array(g["left"]["samples"]["q"]) - q @ S.T).max() < 1e-12
    feet = lambda x: np.asarray(r.m.feet(x)).ravel()  # toe_L, heel_L, toe_R, heel_R (W)
    f1 = feet(q[1])
    midR1 = (f1[6:9] + f1[9:12]) / 2
    assert np.abs(midR1[:2]).max() < TOL, "gauge: stance foot-line midpoint at the origin"
    for k in range(1, N + 1):
        fk = feet(q[k])
        assert np.abs(fk[6:12] - f1[6:12]).max() < 1e-5, "stance foot fixed at node %d" % k
        assert np.abs(np.asarray(r.springs(q[k])).ravel()).max() < 1e-5, "springs rigid at node %d" % k
        vR = (np.asarray(J(q[k])) @ dq[k])[6:12]
        assert np.abs(vR).max() < 1e-5, "stance foot at rest at node %d: %s" % (k, vR)
    # Landing: swing (left) foot-line midpoint at (px, W, pz).
    fN = feet(q[N])
    midL = (fN[0:3] + fN[3:6]) / 2
    assert np.abs(midL - [px, W, pz]).max() < TOL
    # Node 0's velocity is the relabeled post-impact velocity v+ = S dq(0) (S is an involution):
    # with it the new stance (left) foot is at rest at q(T). (Checked before relabeling: the SDF's
    # legs are mirror images only to a few mm, so at q(0) the right foot moves by ~3 mm/s.)
    vplus = S @ dq[0]
    vL = (np.asarray(J(q[N])) @ vplus)[0:6]
    assert np.abs(vL).max() < 1e-5, vL
    # The Bezier outputs fit the outputs of the samples with the recorded residuals.
    H = np.array([np.asarray(r.outputs(x, "right")).ravel() for x in q])
    ph = np.linspace(0, 1, N + 1)
    for j, (row, e) in enumerate(zip(g["right"]["coefficients"], g["right"]["fit_residual"])):
        rms = math.sqrt(np.mean((bezier(row, ph) - H[:, j]) ** 2))
        assert abs(rms - e) < 1e-9 + 1e-6 * e, (OUTPUTS[j], rms, e)
        assert e < 0.05, (OUTPUTS[j], e)  # degree 5: stairs swing toe pitch fits to 0.042 rad RMS
    # The reduced-order orbit: CoM about the stance foot-line midpoint of the samples.
    o = g["orbit"]
    for k in range(N + 1):
        fk = feet(q[k])
        c = np.asarray(r.com(q[k])).ravel() - (fk[6:9] + fk[9:12]) / 2
        assert abs(math.atan2(c[0], c[2]) - o["theta_c"][k]) < 1e-9
        assert abs(math.hypot(c[0], c[2]) - o["r_c"][k]) < 1e-9
