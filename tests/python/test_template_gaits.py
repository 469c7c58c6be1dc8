"""Template gaits (made into a temporary folder by `mtc gait regenerate-all --template`, the
`mtc gait template` arguments of the shipped set; trajectories/ holds optimized gaits), checked independently
of the Rust code: the ALIP orbit is re-integrated with scipy from the file's initial state, the
impact is recomputed from the definition of angular momentum about the new contact point, and
the swing-foot curves are checked against the terrain geometry.
"""
import json
import atexit
import math
import shutil
import subprocess
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import simutil

import numpy as np
import pytest
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[2]
MTC = ROOT / "target" / "release" / "mtc"
_TEMPLATES = []
SHIPPED = ["march", "flat", "incline-4", "incline-8", "incline-15", "incline-20", "stairs-20x25", "stairs-hw"]
OUTPUTS = simutil.OUTPUTS
MIRROR = simutil.model_output_mirror()
FOOT_HALF = 0.08  # m, the foot half-length the design claims to clear with


def bezier(a, s, d=0):
    """Value (d=0) or phase derivative (d=1) by the Bernstein sum of the definition."""
    a = np.asarray(a, float)
    m = len(a) - 1
    s = np.asarray(s, float)
    if d == 1:
        return sum(m * (a[j + 1] - a[j]) * math.comb(m - 1, j) * s**j * (1 - s) ** (m - 1 - j) for j in range(m))
    return sum(a[j] * math.comb(m, j) * s**j * (1 - s) ** (m - j) for j in range(m + 1))


def template_dir():
    """The template set, made once per session into a temporary folder."""
    if not _TEMPLATES:
        if not MTC.is_file():
            pytest.fail("target/release/mtc is not built (scripts/test builds it)")
        d = Path(tempfile.mkdtemp(prefix="mtc-template-gaits-"))
        r = subprocess.run([str(MTC), "gait", "regenerate-all", "--template", "--dir", str(d)], capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 0, r.stderr
        atexit.register(shutil.rmtree, d, True)
        _TEMPLATES.append(d)
    return _TEMPLATES[0]


def load(name):
    p = template_dir() / (name + ".json")
    return json.loads(p.read_text())


def gaits():
    for name in SHIPPED:
        lib = load(name)
        for i, g in enumerate(lib["gaits"]):
            yield pytest.param(lib, g, id="%s-%d" % (name, i))


def rows(domain):
    return dict(zip(domain["outputs"], domain["coefficients"]))


def ground(terrain, x):
    if terrain["kind"] == "incline":
        return x * math.tan(math.radians(terrain["deg"]))
    if terrain["kind"] == "stairs":
        return terrain["rise"] * np.round(np.asarray(x) / terrain["run"])
    return 0.0 * np.asarray(x)


def test_every_library_is_shipped_with_the_terrain_it_names():
    expect = {
        "march": {"kind": "march"}, "flat": {"kind": "flat"},
        "incline-4": {"kind": "incline", "deg": 4.0}, "incline-8": {"kind": "incline", "deg": 8.0},
        "incline-15": {"kind": "incline", "deg": 15.0}, "incline-20": {"kind": "incline", "deg": 20.0},
        "stairs-20x25": {"kind": "stairs", "rise": 0.20, "run": 0.25},
        "stairs-hw": {"kind": "stairs", "rise": 0.0635, "run": 0.305},
    }
    for name, terrain in expect.items():
        lib = load(name)
        assert lib["format"] == "mtc-gait/1" and lib["name"] == name
        assert lib["terrain"] == terrain, name
    flat = load("flat")
    assert flat["grid"]["axes"][0]["name"] == "vx"
    assert flat["grid"]["axes"][0]["values"] == [0.3, 0.5]
    assert [g["velocity"] for g in flat["gaits"]] == [[0.3], [0.5]]


def test_mass_is_the_total_of_the_public_cassie_description():
    sdf = list((ROOT / ".venv").resolve().glob("lib/python*/site-packages/cmeel.prefix/share/example-robot-data/robots/cassie_description/robots/cassie_v2.sdf"))
    if not sdf:
        pytest.skip("needs example-robot-data 6.0.0 in .venv (scripts/setup)")
    total = sum(float(l.find("inertial/mass").text) for l in ET.parse(sdf[0]).iter("link") if l.find("inertial/mass") is not None)
    assert 31.0 < total < 34.0
    for name in SHIPPED:
        for g in load(name)["gaits"]:
            assert abs(g["orbit"]["mass"] - total) < 1e-9, name


@pytest.mark.parametrize("lib,g", list(gaits()))
def test_orbit_is_periodic_through_the_impact_map(lib, g):
    o = g["orbit"]
    m, grav, T = o["mass"], o["g"], g["step_time"]
    a_r = rows(g["right"])["r_c"]
    r = lambda t: bezier(a_r, t / T)
    rdot = lambda t: bezier(a_r, t / T, 1) / T

    def f(t, x):  # eq. newALIP, tau = 0
        return [x[1] / (m * r(t) ** 2), m * grav * r(t) * x[0]]

    th0, L0 = o["theta_c"][0], o["L"][0]
    sol = solve_ivp(f, (0.0, T), [th0, L0], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    # The file's samples are the orbit.
    ts = np.asarray(o["t"])
    assert ts[0] == 0.0 and abs(ts[-1] - T) < 1e-12
    np.testing.assert_allclose(sol.sol(ts)[0], o["theta_c"], atol=1e-7)
    np.testing.assert_allclose(sol.sol(ts)[1], o["L"], atol=1e-6)
    np.testing.assert_allclose(r(ts), o["r_c"], atol=1e-12)
    thm, Lm = sol.y[0, -1], sol.y[1, -1]
    rm, rdm, thdm = r(T), rdot(T), Lm / (m * r(T) ** 2)
    x, z = rm * math.sin(thm), rm * math.cos(thm)
    vx = rdm * math.sin(thm) + rm * math.cos(thm) * thdm
    vz = rdm * math.cos(thm) - rm * math.sin(thm) * thdm
    assert abs(Lm - m * (z * vx - x * vz)) < 1e-9 * max(1, abs(Lm))  # L is the momentum about the contact
    px, pz = o["impact"]["p_st_sw"]
    # About the new contact: same CoM, angular momentum about it conserved by the impact.
    xp, zp = x - px, z - pz
    th_plus = math.atan2(xp, zp)
    L_plus = m * (zp * vx - xp * vz)
    assert abs(th_plus - th0) < 1e-6, (th_plus, th0)
    assert abs(L_plus - L0) < 1e-6, (L_plus, L0)
    assert abs(math.hypot(xp, zp) - r(0.0)) < 1e-6
    # The paper's printed sign for the correction gives the same answer: the correction is zero.
    assert abs(m * (pz * vx - px * vz)) < 1e-6
    # The file's impact states agree.
    mi, pl = o["impact"]["minus"], o["impact"]["plus"]
    for key, val in [("theta_c", thm), ("L", Lm), ("r_c", rm), ("rdot_c", rdm), ("thetadot_c", thdm)]:
        assert abs(mi[key] - val) < 1e-6, key
    for key, val in [("theta_c", th0), ("L", L0), ("r_c", r(0.0)), ("rdot_c", rdot(0.0)), ("thetadot_c", L0 / (m * r(0.0) ** 2))]:
        assert abs(pl[key] - val) < 1e-6, key


@pytest.mark.parametrize("lib,g", list(gaits()))
def test_swing_foot_lands_on_the_terrain_and_clears_it(lib, g):
    t = lib["terrain"]
    R = rows(g["right"])
    o = g["orbit"]
    px, pz = o["impact"]["p_st_sw"]
    ax, az = R["p_st_sw_x"], R["p_st_sw_z"]
    # Starts on the previous footstep, lands on the next, at the terrain's height there.
    assert abs(bezier(ax, 1.0) - px) < 1e-12 and abs(bezier(ax, 0.0) + px) < 1e-12
    assert abs(bezier(az, 1.0) - ground(t, px)) < 1e-12
    assert abs(bezier(az, 0.0) - ground(t, -px)) < 1e-12
    if t["kind"] == "stairs":
        assert abs(px - t["run"]) < 1e-12 and abs(pz - t["rise"]) < 1e-12
    elif lib["grid"]["axes"]:
        assert abs(px - g["velocity"][0] * g["step_time"]) < 1e-12
    assert abs(pz - ground(t, px)) < 1e-12
    # Touchdown moves down onto the ground, not sideways into it.
    assert bezier(az, 1.0, 1) < 0
    s = np.linspace(0, 1, 1001)
    x, z = bezier(ax, s), bezier(az, s)
    if t["kind"] == "stairs":
        # The whole foot (+- half length) stays above every tread under it.
        clear = z - np.maximum(ground(t, x - FOOT_HALF), ground(t, x + FOOT_HALF))
        assert clear.min() > -1e-9
        # Over the edges (foot not on its start or goal tread) at least 3 cm.
        run = t["run"]
        on_start = (x + FOOT_HALF <= -px + run / 2) & (x - FOOT_HALF >= -px - run / 2)
        on_goal = (x + FOOT_HALF <= px + run / 2) & (x - FOOT_HALF >= px - run / 2)
        assert clear[~on_start & ~on_goal].min() > 0.03
    else:
        clear = z - ground(t, x)
        assert clear.min() > -1e-9
    assert clear[500] >= 0.05  # mid-step
    assert (clear[100:901] > 0).all()


@pytest.mark.parametrize("lib,g", list(gaits()))
def test_outputs_are_valid_bezier_tables_and_left_is_the_mirror(lib, g):
    M = g["bezier_degree"]
    assert M == 5
    slope = math.radians(lib["terrain"].get("deg", 0.0))
    for d, stance in [(g["right"], "right"), (g["left"], "left")]:
        assert d["stance"] == stance and d["outputs"] == OUTPUTS
        assert len(d["coefficients"]) == 9
        assert all(len(row) == M + 1 and all(math.isfinite(v) for v in row) for row in d["coefficients"])
    R, L = rows(g["right"]), rows(g["left"])
    assert g["left"]["relabeled_from"] == "right"
    for k in OUTPUTS:
        assert L[k] == [MIRROR[k] * v for v in R[k]], k
    for k in ["torso_roll", "stance_hip_yaw", "swing_hip_yaw"]:
        assert max(abs(v) for v in R[k]) == 0.0, k
    assert all(abs(v + slope) < 1e-12 for v in R["swing_toe_pitch"])  # toe up the slope
    assert all(0.0 <= v <= abs(slope) / 2 + 1e-12 for v in R["torso_pitch"])  # upright or a slight lean
    assert all(abs(v - g["step_width"]) < 1e-12 for v in R["p_st_sw_y"]) and g["step_width"] > 0
    s = np.linspace(0, 1, 101)
    rc = bezier(R["r_c"], s)
    assert (rc > 0.7).all() and (rc < 1.1).all()
    assert g["phase"] == {"variable": "time", "t0": 0.0, "tf": g["step_time"]}
