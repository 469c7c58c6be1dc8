"""`mtc gait import` on the three real FROST fixtures, checked against numbers read
independently with scipy.io.loadmat and PyYAML; `mtc gait eval` against a Python Bezier."""
import json

import numpy as np
import pytest
import scipy.io as sio
import yaml

from gaitcli import bezier, fixture, mtc

UMICH = "umich-flatground/GaitLibrary_v1.mat"
UMICH_OUT = "umich-flatground/GaitLibrary_output_v1.mat"
CALTECH = "caltech-20200927/20200927.yaml"

NEGATE = {"roll", "yaw", "abduction", "rotation", "y", "vy"}


def mirror(name):
    return "_".join({"left": "right", "right": "left"}.get(t, t) for t in name.split("_"))


def sign(name):
    return -1.0 if NEGATE & set(name.split("_")) else 1.0


def imported(tmp_path_factory, rel, *extra):
    src = fixture(rel)
    out = tmp_path_factory.mktemp("imp") / "out.json"
    mtc("gait", "import", src, "-o", out, *extra)
    return src, json.loads(out.read_text()), out


@pytest.fixture(scope="module")
def umich(tmp_path_factory):
    return imported(tmp_path_factory, UMICH, "--terrain", "flat")


@pytest.fixture(scope="module")
def umich_out(tmp_path_factory):
    return imported(tmp_path_factory, UMICH_OUT)


@pytest.fixture(scope="module")
def caltech(tmp_path_factory):
    return imported(tmp_path_factory, CALTECH)


def test_frost_mat_matches_scipy(umich):
    src, lib, _ = umich
    m = sio.loadmat(src)["GaitLibrary"]
    assert lib["format"] == "mtc-gait/1" and lib["terrain"] == {"kind": "flat"}
    assert lib["provenance"]["source"] == "GaitLibrary_v1.mat" and lib["provenance"]["source_format"] == "frost-mat"
    assert len(lib["provenance"]["sha256"]) == 64
    assert [a["name"] for a in lib["grid"]["axes"]] == ["vx"]
    assert np.allclose(lib["grid"]["axes"][0]["values"], np.arange(-1, 1.001, 0.25))
    assert len(lib["gaits"]) == 9
    by_vx = {}
    for k in range(m.shape[1]):
        e = m[0, k]
        by_vx[round(float(e["velocity"][0, 0].ravel()[0]), 6)] = e["opt"][0, 0][0, 0]
    for g in lib["gaits"]:
        opt = by_vx[round(g["velocity"][0], 6)]
        assert g["bezier_degree"] == 5 and len(g["right"]["outputs"]) == 10
        for side, ph in (("right", 0), ("left", 2)):
            p = opt["params"][ph, 0][0, 0]
            atime = p["atime"].ravel()
            a = atime.reshape(6, 10).T  # column-major 10 x 6
            assert np.array_equal(np.array(g[side]["coefficients"]), a)
            tf, t0 = p["ptime"].ravel()
            assert (g["phase"]["t0"], g["phase"]["tf"]) == (t0, tf)
            assert g["step_time"] == pytest.approx(tf - t0)
            s = g[side]["samples"]
            assert np.array_equal(s["t"], opt["tspan"][ph, 0].ravel())
            x = opt["states"][ph, 0][0, 0]["x"]
            assert np.array(s["q"]).shape == (21, 22)
            assert np.array_equal(np.array(s["q"]), x.T)
            assert np.array_equal(np.array(s["dq"]), opt["states"][ph, 0][0, 0]["dx"].T)


def test_output_mat_matches_scipy(umich_out):
    src, lib, _ = umich_out
    o = sio.loadmat(src)["GaitLibrary_output"][0, 0]
    ha_r = o["RightStance"][0, 0]["HAlpha"]
    ha_l = o["LeftStance"][0, 0]["HAlpha"]
    assert ha_r.shape == (9, 10, 6)
    vel = o["Velocity"]
    order = np.argsort(vel[0])
    assert len(lib["gaits"]) == 9
    for g, k in zip(lib["gaits"], order):
        assert g["velocity"] == [pytest.approx(vel[0, k])]
        assert np.array_equal(np.array(g["right"]["coefficients"]), ha_r[k])
        assert np.array_equal(np.array(g["left"]["coefficients"]), ha_l[k])
        assert g["step_time"] == pytest.approx(1.0 / o["ct"][0, k])
    assert lib["gaits"][0]["right"]["outputs"][2] == "left_leg_angle"


def test_caltech_yaml_matches_pyyaml(caltech):
    src, lib, _ = caltech
    y = yaml.load(src.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))["domain"]
    assert (len(y), len(y[0])) == (19, 9)
    axes = lib["grid"]["axes"]
    assert [a["name"] for a in axes] == ["vx", "vy"]
    assert np.allclose(axes[0]["values"], [r[0]["vd_x"] for r in y])
    assert np.allclose(axes[1]["values"], [p["vd_y"] for p in y[0]])
    assert len(lib["gaits"]) == 171
    for i, j in [(0, 0), (6, 4), (10, 2), (18, 8)]:
        g, p = lib["gaits"][i * 9 + j], y[i][j]
        assert g["velocity"] == [pytest.approx(p["vd_x"]), pytest.approx(p["vd_y"])]
        for side in ("right", "left"):
            a = np.array(p[side]["aposition"]).reshape(7, 9).T  # column-major 9 x 7
            assert np.array_equal(np.array(g[side]["coefficients"]), a)
            t0, tf = p[side]["pposition"]  # [t0, tf] in this file; left runs over [0.4, 0.8]
            ph = g[side].get("phase", g["phase"])
            assert (ph["t0"], ph["tf"]) == (t0, tf)
            assert g["step_time"] == pytest.approx(tf - t0)
    assert g["bezier_degree"] == 6
    assert g["right"]["outputs"][0] == "base_roll" and g["right"]["outputs"][-1] == "swing_foot_heel_minus_toe"


@pytest.mark.parametrize("which", ["umich", "umich_out", "caltech"])
def test_sources_left_stance_is_their_right_relabeled(which, request):
    """The relabeling rule (independently written here) reproduces each file's own left stance
    at zero lateral velocity (at vy != 0 the Caltech file's sides are separately optimized)."""
    _, lib, _ = request.getfixturevalue(which)
    checked = 0
    for g in lib["gaits"]:
        if len(g["velocity"]) == 2 and g["velocity"][1] != 0.0:
            continue
        checked += 1
        names = g["right"]["outputs"]
        right = dict(zip(names, g["right"]["coefficients"]))
        for n, row in zip(names, g["left"]["coefficients"]):
            assert np.allclose(row, sign(n) * np.array(right[mirror(n)]), atol=1e-6), (which, n)
    assert checked >= 9


def test_missing_left_side_is_made_by_relabeling(tmp_path, umich_out):
    """A copy of the output library with LeftStance removed (written by scipy) imports with a relabeled left."""
    src, full, _ = umich_out
    o = sio.loadmat(src)["GaitLibrary_output"][0, 0]
    cut = tmp_path / "right_only.mat"
    sio.savemat(cut, {"GaitLibrary_output": {"RightStance": {"HAlpha": o["RightStance"][0, 0]["HAlpha"]},
                                             "Velocity": o["Velocity"], "ct": o["ct"]}}, do_compression=True)
    out = tmp_path / "r.json"
    mtc("gait", "import", cut, "-o", out)
    lib = json.loads(out.read_text())
    for g, f in zip(lib["gaits"], full["gaits"]):
        assert g["left"]["relabeled_from"] == "right" and "relabeled_from" not in g["right"]
        assert np.allclose(g["left"]["coefficients"], f["left"]["coefficients"], atol=1e-6)
    assert "relabeled from right" in mtc("gait", "show", out).stdout


def test_eval_matches_python_bezier(caltech, umich):
    # Caltech at a grid point, left stance
    src, lib, path = caltech
    y = yaml.load(src.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))["domain"]
    p = y[10][2]
    r = json.loads(mtc("gait", "eval", path, "--phase", "0.3", "--velocity", "%r,%r" % (p["vd_x"], p["vd_y"]),
                       "--stance", "left", "--json").stdout)
    assert r["phase"] == 0.3 and r["stance"] == "left"
    assert list(r) == ["phase", "stance", "outputs"] and all(list(o) == ["name", "value", "d1", "d2"] for o in r["outputs"])
    a = np.array(p["left"]["aposition"]).reshape(7, 9).T
    T = p["left"]["pposition"][1] - p["left"]["pposition"][0]
    assert [o["name"] for o in r["outputs"]] == lib["gaits"][0]["right"]["outputs"]
    for o, row in zip(r["outputs"], a):
        v, d1, d2 = bezier(list(row), 0.3)
        assert o["value"] == pytest.approx(v, abs=1e-12)
        assert o["d1"] == pytest.approx(d1 / T, abs=1e-9)
        assert o["d2"] == pytest.approx(d2 / T**2, abs=1e-7)
    # UMich between two grid points (vx = 0.125): linear blend of the scipy-read coefficients
    src, lib, path = umich
    m = sio.loadmat(src)["GaitLibrary"]
    coef = {}
    for k in range(9):
        e = m[0, k]
        vx = float(e["velocity"][0, 0].ravel()[0])
        coef[round(vx, 3)] = e["opt"][0, 0][0, 0]["params"][0, 0][0, 0]["atime"].ravel().reshape(6, 10).T
    a = 0.5 * coef[0.0] + 0.5 * coef[0.25]
    r = json.loads(mtc("gait", "eval", path, "--phase", "0.8", "--velocity", "0.125", "--json").stdout)
    assert r["stance"] == "right"
    for o, row in zip(r["outputs"], a):
        v, d1, d2 = bezier(list(row), 0.8)
        assert o["value"] == pytest.approx(v, abs=1e-12)
        assert o["d1"] == pytest.approx(d1 / 0.4, abs=1e-9)
        assert o["d2"] == pytest.approx(d2 / 0.16, abs=1e-7)
    # clamped beyond the grid edge: equals the edge gait
    r1 = json.loads(mtc("gait", "eval", path, "--phase", "0.5", "--velocity", "5", "--json").stdout)
    r2 = json.loads(mtc("gait", "eval", path, "--phase", "0.5", "--velocity", "1", "--json").stdout)
    assert r1 == r2


def test_show_prints_tables(umich, caltech):
    out = mtc("gait", "show", umich[2]).stdout
    assert "terrain     flat" in out and "grid vx" in out and "left_hip_abduction" in out and "a5" in out
    out = mtc("gait", "show", caltech[2], "--gait", "0").stdout
    assert "gait [0] vx=-0.600 vy=-0.400" in out and "swing_foot_heel_minus_toe" in out and "a6" in out
    assert json.loads(mtc("gait", "show", caltech[2], "--json").stdout)["format"] == "mtc-gait/1"


def test_plot_writes_png(tmp_path, umich):
    png = tmp_path / "u.png"
    mtc("gait", "plot", umich[2], "-o", png)
    b = png.read_bytes()
    assert b.startswith(b"\x89PNG") and len(b) > 20000


def test_output_library_rows_are_left_leg_first(umich, umich_out):
    """Abduction, rotation and toe rows of the output library equal the raw library's joint rows."""
    for ga, gb in zip(umich[1]["gaits"], umich_out[1]["gaits"]):
        assert ga["velocity"] == gb["velocity"]
        for side in ("right", "left"):
            a, b = np.array(ga[side]["coefficients"]), np.array(gb[side]["coefficients"])
            rows = [0, 1, 4, 5, 6, 9]
            assert np.allclose(a[rows], b[rows], atol=1e-6)
