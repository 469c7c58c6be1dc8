"""Issue 12: the FROST / Caltech layouts labs have besides the three fixtures. Each layout is
written here with scipy.io.savemat (or by hand where scipy cannot: matbytes.py) from the facts
in the issue and the arrays of the shared fixtures, read at test time (nothing converted from
them is committed), imported with `mtc gait import`, and its Bezier values checked against the
raw arrays, computed here independently, for both stances at several grid points."""
import json
from pathlib import Path

import numpy as np
import pytest
import scipy.io as sio
import yaml

import matbytes
from gaitcli import fails, fixture, mtc

UMICH = "umich-flatground/GaitLibrary_v1.mat"
UMICH_OUT = "umich-flatground/GaitLibrary_output_v1.mat"
CALTECH = "caltech-20200927/20200927.yaml"

NEGATE = {"roll", "yaw", "abduction", "rotation", "y", "vy"}


def mirror(name):
    return "_".join({"left": "right", "right": "left"}.get(t, t) for t in name.split("_"))


def sign(name):
    return -1.0 if NEGATE & set(name.split("_")) else 1.0


def relabeled(names, rows):
    """The other stance from `rows` (one per name), by the relabeling rule written out here."""
    by = dict(zip(names, rows))
    return np.array([sign(n) * np.asarray(by[mirror(n)]) for n in names])


def imported(tmp_path, *args):
    out = tmp_path / ("lib%d.json" % len(list(tmp_path.glob("lib*.json"))))
    r = mtc("gait", "import", *args, "-o", out)
    return json.loads(out.read_text()), r.stderr


def at(lib, *v):
    """The gait of `lib` at grid point v (one value per axis)."""
    for g in lib["gaits"]:
        if np.allclose(g["velocity"], v, atol=1e-12, rtol=0):
            return g
    raise AssertionError("no gait at %r" % (v,))


@pytest.fixture(scope="module")
def caltech():
    y = yaml.load(fixture(CALTECH).read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))["domain"]
    assert (len(y), len(y[0])) == (19, 9)
    return y


@pytest.fixture(scope="module")
def umich():
    return sio.loadmat(fixture(UMICH))["GaitLibrary"]


@pytest.fixture(scope="module")
def umich_out():
    o = sio.loadmat(fixture(UMICH_OUT))["GaitLibrary_output"][0, 0]
    return o["RightStance"][0, 0]["HAlpha"], o["LeftStance"][0, 0]["HAlpha"], o["ct"]


def caltech_rows(side):
    """9 x 7 coefficient rows of a Caltech side, read column-major."""
    return np.asarray(side["aposition"], dtype=float).reshape(7, 9).T


# ---------------------------------------------------------------- layout 1: nested_lib (Caltech MAT)

def nested_cells(y, drop_apbase=lambda i, j: (i + j) % 2 == 0, transpose=False):
    cells = np.empty((9, 19) if transpose else (19, 9), dtype=object)
    for i in range(19):
        for j in range(9):
            p = y[i][j]
            e = {"vd_x": p["vd_x"], "vd_y": p["vd_y"]}
            for s in ("right", "left"):
                d = {"aposition": np.asarray(p[s]["aposition"], float), "pposition": np.asarray(p[s]["pposition"], float)}
                if not drop_apbase(i, j):
                    d["apbase"] = np.asarray(p[s]["apbase"], float)
                d["avelocity"] = np.asarray(p[s]["avelocity"], float)
                e[s] = d
            cells[(j, i) if transpose else (i, j)] = e
    return cells


@pytest.mark.parametrize("transpose", [False, True])
def test_caltech_nested_lib(tmp_path, caltech, transpose):
    f = tmp_path / "caltech_lib.mat"
    sio.savemat(f, {"nested_lib": nested_cells(caltech, transpose=transpose)}, do_compression=True)
    lib, err = imported(tmp_path, f)
    assert "(caltech-nested-mat)" in err and "171 gait(s) on 19 vx x 9 vy" in err
    assert lib["provenance"]["source_format"] == "caltech-nested-mat"
    assert [a["name"] for a in lib["grid"]["axes"]] == ["vx", "vy"]
    assert np.allclose(lib["grid"]["axes"][0]["values"], [r[0]["vd_x"] for r in caltech])
    for i, j in [(0, 0), (3, 7), (10, 4), (18, 8), (12, 1)]:
        p = caltech[i][j]
        g = at(lib, p["vd_x"], p["vd_y"])
        for s in ("right", "left"):
            assert np.array_equal(np.array(g[s]["coefficients"]), caltech_rows(p[s])), (i, j, s)
            t0, tf = p[s]["pposition"]
            ph = g[s].get("phase", g["phase"])
            assert (ph["t0"], ph["tf"]) == (t0, tf)
    assert lib["gaits"][0]["right"]["outputs"][1] == "base_pitch"


def test_caltech_nested_lib_missing_side_is_mirrored(tmp_path, caltech):
    """A cell without `left` gets the right stance of the mirrored point (vx, -vy), relabeled."""
    cells = nested_cells(caltech)
    i, j = 6, 2  # vd_y = -0.2; mirror is j = 6
    del cells[i, j]["left"]
    f = tmp_path / "caltech_lib.mat"
    sio.savemat(f, {"nested_lib": cells}, do_compression=True)
    lib, _ = imported(tmp_path, f)
    p, q = caltech[i][j], caltech[i][8 - j]
    assert q["vd_y"] == pytest.approx(-p["vd_y"])
    g = at(lib, p["vd_x"], p["vd_y"])
    names = g["right"]["outputs"]
    assert g["left"]["relabeled_from"] == "right"
    assert np.allclose(np.array(g["left"]["coefficients"]), relabeled(names, caltech_rows(q["right"])), atol=1e-15)
    assert np.array_equal(np.array(g["right"]["coefficients"]), caltech_rows(p["right"]))


def test_caltech_nested_lib_nested_cells(tmp_path, caltech):
    """`nested_lib{i}{j}`: a cell of cells reads the same."""
    cells = nested_cells(caltech)
    outer = np.empty((19, 1), dtype=object)
    for i in range(19):
        inner = np.empty((1, 9), dtype=object)
        for j in range(9):
            inner[0, j] = cells[i, j]
        outer[i, 0] = inner
    f = tmp_path / "caltech_lib.mat"
    sio.savemat(f, {"nested_lib": outer}, do_compression=True)
    lib, _ = imported(tmp_path, f)
    p = caltech[4][5]
    assert np.array_equal(np.array(at(lib, p["vd_x"], p["vd_y"])["left"]["coefficients"]), caltech_rows(p["left"]))


def test_caltech_nested_lib_corrupt(tmp_path, caltech):
    cells = nested_cells(caltech)
    del cells[2, 3]["right"]["pposition"]
    bad = tmp_path / "nopp.mat"
    sio.savemat(bad, {"nested_lib": cells}, do_compression=True)
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "nopp.mat", "nested_lib{3,4}.right", 'no field "pposition"')
    cells = nested_cells(caltech)
    cells[5, 5]["left"]["aposition"] = cells[5, 5]["left"]["aposition"][:62]
    bad = tmp_path / "short.mat"
    sio.savemat(bad, {"nested_lib": cells}, do_compression=True)
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "short.mat", "nested_lib{6,6}.left.aposition", "62 coefficients")
    cells = nested_cells(caltech)
    cells[0, 1]["right"]["aposition"][10] = np.nan
    bad = tmp_path / "nan.mat"
    sio.savemat(bad, {"nested_lib": cells}, do_compression=True)
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "nan.mat", "nested_lib{1,2}.right.aposition", "NaN")
    cells = nested_cells(caltech)
    cells[7, 0] = cells[7, 1]  # two points at one velocity
    bad = tmp_path / "dup.mat"
    sio.savemat(bad, {"nested_lib": cells}, do_compression=True)
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "dup.mat", "nested_lib", "two gaits at (vx, vy) = (0.1, -0.3)")


# ---------------------------------------------------------------- layout 2: lib (older 1-D Caltech)

def lib_rows(y, j=4):
    """One row per gait at vd_y = y[.][j]: aposition [vd_x, vd_y, 63], pposition [vx, vy, tf, t0]."""
    a = np.array([[p["vd_x"], p["vd_y"], *p["right"]["aposition"]] for p in (r[j] for r in y)])
    pp = np.array([[p["vd_x"], p["vd_y"], 0.35, 0.0] for p in (r[j] for r in y)])
    return a, pp


@pytest.mark.parametrize("shape", ["struct-array", "matrix-fields"])
def test_caltech_lib_1d(tmp_path, caltech, shape):
    a, pp = lib_rows(caltech)
    assert caltech[0][4]["vd_y"] == 0.0 and a.shape == (19, 65)
    order = np.random.default_rng(3).permutation(19)  # stored in any order
    a, pp = a[order], pp[order]
    if shape == "struct-array":
        s = np.zeros((19, 1), dtype=[("aposition", object), ("pposition", object)])
        for k in range(19):
            s[k, 0] = (a[k][None, :], pp[k][None, :])
        var = s
    else:
        var = {"aposition": a, "pposition": pp}
    f = tmp_path / "old_lib.mat"
    sio.savemat(f, {"lib": var})
    lib, err = imported(tmp_path, f)
    assert "(caltech-lib-mat)" in err and "19 gait(s) on 19 vx" in err
    assert [ax["name"] for ax in lib["grid"]["axes"]] == ["vx"]
    assert np.allclose(lib["grid"]["axes"][0]["values"], sorted(r[4]["vd_x"] for r in caltech))
    for i in (0, 5, 11, 18):
        p = caltech[i][4]
        g = at(lib, p["vd_x"])
        right = caltech_rows(p["right"])
        assert np.array_equal(np.array(g["right"]["coefficients"]), right)
        names = g["right"]["outputs"]
        assert g["left"]["relabeled_from"] == "right"
        assert np.allclose(np.array(g["left"]["coefficients"]), relabeled(names, right), atol=1e-15)
        assert g["step_time"] == pytest.approx(0.35) and (g["phase"]["t0"], g["phase"]["tf"]) == (0.0, 0.35)


def test_caltech_lib_corrupt(tmp_path, caltech):
    a, pp = lib_rows(caltech)
    bad = tmp_path / "wide.mat"
    sio.savemat(bad, {"lib": {"aposition": a, "pposition": pp[:, :3]}})
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "wide.mat", "lib.pposition", "expected rows of 4 values, found 19x3")
    pp2 = pp.copy()
    pp2[4, 0] += 0.05
    bad = tmp_path / "vel.mat"
    sio.savemat(bad, {"lib": {"aposition": a, "pposition": pp2}})
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "vel.mat", "lib.pposition(5,:)", "differs from aposition's")
    a2 = a.copy()
    a2[2, 30] = np.inf
    bad = tmp_path / "inf.mat"
    sio.savemat(bad, {"lib": {"aposition": a2, "pposition": pp}})
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "inf.mat", "lib.aposition", "is inf")
    bad = tmp_path / "nopp.mat"
    sio.savemat(bad, {"lib": {"aposition": a}})
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "nopp.mat", 'lib: no field "pposition"')


# ---------------------------------------------------------------- layout 3: grid-array output library

VX31 = np.linspace(-1.0, 1.0, 31)
VY15 = np.linspace(0.35, -0.35, 15)  # stored descending, as in the files


def grid_arrays(umich_out):
    """HAlpha 31x15x10x6 per stance, Velocity 2x31x15, ct 31x15: each gait a fixture gait
    (cycled) shifted by its grid position, so that every grid point differs."""
    hr, hl, ct = umich_out
    R, L = np.empty((31, 15, 10, 6)), np.empty((31, 15, 10, 6))
    for i in range(31):
        for j in range(15):
            R[i, j] = hr[i % 9] + 1e-3 * i - 2e-3 * j
            L[i, j] = hl[i % 9] - 1e-3 * i + 3e-3 * j
    V = np.empty((2, 31, 15))
    V[0], V[1] = np.meshgrid(VX31, VY15, indexing="ij")
    C = 2.5 + 0.05 * np.arange(31)[:, None] + 0.01 * np.arange(15)[None, :]
    assert C.shape == (31, 15) and ct.ravel()[0] == 2.5
    return R, L, V, C


@pytest.mark.parametrize("ct_where", ["top", "per-stance"])
def test_output_grid_arrays(tmp_path, umich_out, ct_where):
    R, L, V, C = grid_arrays(umich_out)
    if ct_where == "top":
        o = {"RightStance": {"HAlpha": R}, "LeftStance": {"HAlpha": L}, "Velocity": V, "ct": C}
    else:
        o = {"RightStance": {"HAlpha": R, "ct": C}, "LeftStance": {"HAlpha": L, "ct": C}, "Velocity": V}
    f = tmp_path / "GaitLibrary_output_grid.mat"
    sio.savemat(f, {"GaitLibrary_output": o}, do_compression=True)
    lib, err = imported(tmp_path, f)
    assert "(frost-output-mat)" in err and "465 gait(s) on 31 vx x 15 vy" in err
    ax = lib["grid"]["axes"]
    assert [a["name"] for a in ax] == ["vx", "vy"]
    assert np.allclose(ax[0]["values"], VX31) and np.allclose(ax[1]["values"], VY15[::-1])
    assert np.all(np.diff(ax[1]["values"]) > 0)
    for i, j in [(0, 0), (30, 14), (7, 3), (15, 7), (22, 12)]:
        g = at(lib, V[0, i, j], V[1, i, j])
        assert lib["gaits"].index(g) == i * 15 + (14 - j)  # row-major, vy ascending
        assert np.array_equal(np.array(g["right"]["coefficients"]), R[i, j])
        assert np.array_equal(np.array(g["left"]["coefficients"]), L[i, j])
        assert g["step_time"] == pytest.approx(1.0 / C[i, j], rel=1e-15)


def test_output_grid_arrays_missing_left_is_mirrored(tmp_path, umich_out):
    R, _, V, C = grid_arrays(umich_out)
    f = tmp_path / "right_only.mat"
    sio.savemat(f, {"GaitLibrary_output": {"RightStance": {"HAlpha": R}, "Velocity": V, "ct": C}}, do_compression=True)
    lib, _ = imported(tmp_path, f)
    names = lib["gaits"][0]["right"]["outputs"]
    for i, j in [(4, 2), (20, 7), (30, 13)]:
        g = at(lib, V[0, i, j], V[1, i, j])
        assert g["left"]["relabeled_from"] == "right"
        # the mirror of (vx, vy) is (vx, -vy): column 14 - j of the descending vy axis
        assert np.allclose(np.array(g["left"]["coefficients"]), relabeled(names, R[i, 14 - j]), atol=1e-15)


def test_output_grid_arrays_corrupt(tmp_path, umich_out):
    R, L, V, C = grid_arrays(umich_out)
    base = {"RightStance": {"HAlpha": R}, "LeftStance": {"HAlpha": L}, "Velocity": V, "ct": C}

    def write(name, **o):
        f = tmp_path / name
        sio.savemat(f, {"GaitLibrary_output": dict(base, **o)}, do_compression=True)
        return f

    fails(tmp_path, ["gait", "import", write("shape.mat", RightStance={"HAlpha": R[:, :, :9]}), "-o", "{out}"],
          "shape.mat", "GaitLibrary_output.RightStance.HAlpha", "expected 31x15x10x(M+1)", "found dims [31, 15, 9, 6]")
    fails(tmp_path, ["gait", "import", write("ct.mat", ct=C[:, :14]), "-o", "{out}"],
          "ct.mat", "GaitLibrary_output.ct", "expected 465 values (one per gait, 31x15), found 434 (31x14)")
    L2 = L.copy()
    L2[3, 4, 5, 2] = np.nan
    fails(tmp_path, ["gait", "import", write("nan.mat", LeftStance={"HAlpha": L2}), "-o", "{out}"],
          "nan.mat", "GaitLibrary_output.LeftStance.HAlpha", "is NaN")
    o = {"RightStance": {"HAlpha": R}, "Velocity": V}
    f = tmp_path / "noct.mat"
    sio.savemat(f, {"GaitLibrary_output": o}, do_compression=True)
    fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "noct.mat", 'no field "ct"', "RightStance.ct / LeftStance.ct")
    o = {"RightStance": {"HAlpha": R, "ct": C}, "LeftStance": {"HAlpha": L, "ct": C * 1.1}, "Velocity": V}
    f = tmp_path / "ct2.mat"
    sio.savemat(f, {"GaitLibrary_output": o}, do_compression=True)
    fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "ct2.mat", "LeftStance.ct: element 1 is 2.75", "same step time")


def test_velocity_points_not_a_grid_say_their_shape(tmp_path, umich_out):
    hr, hl, _ = umich_out
    R = np.stack([hr[k % 9] for k in range(31)])
    v = np.linspace(-0.3, 0.3, 31)
    f = tmp_path / "line.mat"
    sio.savemat(f, {"GaitLibrary_output": {"RightStance": {"HAlpha": R}, "Velocity": np.vstack([v, v]), "ct": np.full((1, 31), 2.5)}})
    fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "line.mat", "GaitLibrary_output.Velocity",
          "not a grid: 31 points on the line vx = vy")
    # a grid with a hole: 3 x 3 values, 8 points
    vx, vy = np.meshgrid([0.0, 0.5, 1.0], [-0.1, 0.0, 0.1], indexing="ij")
    V = np.vstack([vx.ravel(), vy.ravel()])[:, :8]
    f = tmp_path / "hole.mat"
    sio.savemat(f, {"GaitLibrary_output": {"RightStance": {"HAlpha": R[:8]}, "Velocity": V, "ct": np.full((1, 8), 2.5)}})
    fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "hole.mat",
          "8 points, but their values span a 3 vx x 3 vy grid of 9: 1 missing, e.g. (vx, vy) = (1, 0.1)")


# ---------------------------------------------------------------- layout 4: loose single solutions

def write_solution(path, umich, k, tf=0.40010):
    """Gait k of the raw UMich library as a single solution: loose params, states, tspan,
    inputs with two phases (right stance, left impact); ptime's tf set to `tf`."""
    opt = umich[0, k]["opt"][0, 0][0, 0]
    p0 = opt["params"][0, 0].copy()
    p0["ptime"][0, 0] = np.array([[tf], [0.0]])
    def cell(a, b):
        c = np.empty((2, 1), dtype=object)
        c[0, 0], c[1, 0] = a, b
        return c

    impact = np.zeros((0, 0))  # the fixture's impact params: an empty struct scipy cannot write back
    sio.savemat(path, {
        "params": cell(p0, impact),
        "states": cell(opt["states"][0, 0], opt["states"][1, 0]),
        "tspan": cell(opt["tspan"][0, 0], opt["tspan"][1, 0]),
        "inputs": cell(opt["inputs"][0, 0], opt["inputs"][1, 0]),
    }, do_compression=True)
    return opt


def umich_vx(umich, k):
    return float(umich[0, k]["velocity"][0, 0].ravel()[0])


def test_single_solution_speed_from_name_then_merge(tmp_path, umich):
    ks = {"00dms.mat": 4, "05dms.mat": 6, "10dms.mat": 8}  # vx = 0, 0.5, 1
    jsons = []
    for name, k in ks.items():
        opt = write_solution(tmp_path / name, umich, k)
        lib, err = imported(tmp_path, tmp_path / name)
        jsons.append(tmp_path / ("lib%d.json" % (len(jsons))))
        assert "(frost-solution-mat [vx = %g m/s from the file name])" % umich_vx(umich, k) in err
        assert lib["grid"]["axes"] == [{"name": "vx", "values": [umich_vx(umich, k)]}]
        g = lib["gaits"][0]
        a = opt["params"][0, 0]["atime"][0, 0].ravel().reshape(6, 10).T  # column-major 10 x 6
        assert np.array_equal(np.array(g["right"]["coefficients"]), a)
        assert np.allclose(np.array(g["left"]["coefficients"]), relabeled(g["right"]["outputs"], a), atol=1e-15)
        assert g["left"]["relabeled_from"] == "right"
        assert g["step_time"] == pytest.approx(0.40010, abs=1e-15)  # ptime's tf, not tspan's 0.4
        assert g["right"]["samples"]["t"][-1] == 0.4
        assert np.array_equal(np.array(g["right"]["samples"]["q"]), opt["states"][0, 0][0, 0]["x"].T)
    out = tmp_path / "merged.json"
    r = mtc("gait", "merge", *jsons, "--terrain", "flat", "-o", out)
    assert "3 gait(s) on 3 vx" in r.stderr
    m = json.loads(out.read_text())
    assert m["name"] == "merged" and m["terrain"] == {"kind": "flat"}
    assert m["grid"]["axes"] == [{"name": "vx", "values": [0.0, 0.5, 1.0]}]
    assert m["provenance"]["source"] == "lib0.json + lib1.json + lib2.json"
    for g, k in zip(m["gaits"], ks.values()):
        a = umich[0, k]["opt"][0, 0][0, 0]["params"][0, 0]["atime"][0, 0].ravel().reshape(6, 10).T
        assert np.array_equal(np.array(g["right"]["coefficients"]), a)
    # the merged library evaluates between its gaits like any other
    e = json.loads(mtc("gait", "eval", out, "--phase", "0.5", "--velocity", "0.25", "--json").stdout)
    assert len(e["outputs"]) == 10


def test_single_solution_velocity_option_and_refusals(tmp_path, umich):
    f = tmp_path / "solution.mat"
    write_solution(f, umich, 5)
    fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "solution.mat", "does not carry its speed", "--velocity VX[,VY]")
    lib, _ = imported(tmp_path, f, "--velocity", "0.25,-0.1")
    assert [a["name"] for a in lib["grid"]["axes"]] == ["vx", "vy"] and lib["gaits"][0]["velocity"] == [0.25, -0.1]
    fails(tmp_path, ["gait", "import", f, "--velocity", "fast", "-o", "{out}"], "--velocity")
    fails(tmp_path, ["gait", "import", fixture(UMICH), "--velocity", "0.5", "-o", "{out}"],
          "GaitLibrary_v1.mat", "carries its own velocities")
    # tspan far from ptime's range is refused (0.4001 vs 0.4 is not)
    write_solution(f, umich, 5, tf=0.8)
    fails(tmp_path, ["gait", "import", f, "--velocity", "0.25", "-o", "{out}"], "solution.mat", "tspan{1}", "1% of the step")
    opt = umich[0, 5]["opt"][0, 0][0, 0]
    g = tmp_path / "nostates.mat"
    def cell(a, b):
        c = np.empty((2, 1), dtype=object)
        c[0, 0], c[1, 0] = a, b
        return c

    sio.savemat(g, {"params": cell(opt["params"][0, 0], np.zeros((0, 0))),
                    "states": cell(opt["states"][0, 0], opt["states"][1, 0]),
                    "tspan": cell(opt["tspan"][0, 0][:, :20], opt["tspan"][1, 0])})
    fails(tmp_path, ["gait", "import", g, "--velocity", "0", "-o", "{out}"], "nostates.mat", "states{1}.x", "expected 20 columns")
    # a missing field and a NaN in the coefficients
    p0 = opt["params"][0, 0]
    noatime = np.zeros((1, 1), dtype=[("ptime", object)])
    noatime[0, 0] = (p0["ptime"][0, 0],)
    sio.savemat(g, {"params": cell(noatime, np.zeros((0, 0))), "states": cell(opt["states"][0, 0], opt["states"][1, 0]),
                    "tspan": cell(opt["tspan"][0, 0], opt["tspan"][1, 0])})
    fails(tmp_path, ["gait", "import", g, "--velocity", "0", "-o", "{out}"], "nostates.mat", 'params{1}: no field "atime"')
    nan = p0.copy()
    nan["atime"][0, 0] = nan["atime"][0, 0].copy()
    nan["atime"][0, 0][7, 0] = np.nan
    sio.savemat(g, {"params": cell(nan, np.zeros((0, 0))), "states": cell(opt["states"][0, 0], opt["states"][1, 0]),
                    "tspan": cell(opt["tspan"][0, 0], opt["tspan"][1, 0])})
    fails(tmp_path, ["gait", "import", g, "--velocity", "0", "-o", "{out}"], "nostates.mat", "params{1}.atime: element 8 is NaN")
    # without tspan it is no known layout; forcing the layout names the variable
    sio.savemat(g, {"params": cell(p0, np.zeros((0, 0))), "states": cell(opt["states"][0, 0], opt["states"][1, 0])})
    fails(tmp_path, ["gait", "import", g, "--velocity", "0", "-o", "{out}"], "nostates.mat", "unknown format", "variables: params, states")
    fails(tmp_path, ["gait", "import", g, "--format", "frost-solution-mat", "--velocity", "0", "-o", "{out}"],
          "nostates.mat", "no variable tspan")


def test_merge_refuses_duplicates_holes_and_mismatches(tmp_path, umich, caltech):
    libs = {}
    for name, k, v in [("a", 4, "0,0"), ("b", 6, "0.5,0"), ("c", 4, "0,0.1"), ("d", 6, "0,0")]:
        write_solution(tmp_path / (name + ".mat"), umich, k)
        libs[name] = tmp_path / (name + ".json")
        mtc("gait", "import", tmp_path / (name + ".mat"), "--velocity", v, "-o", libs[name])
    fails(tmp_path, ["gait", "merge", libs["a"], libs["b"], libs["d"], "-o", "{out}"],
          "a.json and", "d.json both have a gait at vx = 0, vy = 0")
    fails(tmp_path, ["gait", "merge", libs["a"], libs["b"], libs["c"], "-o", "{out}"],
          "do not fill a velocity grid", "3 points", "1 missing, e.g. (vx, vy) = (0.5, 0.1)")
    a, pp = lib_rows(caltech)
    f = tmp_path / "old.mat"
    sio.savemat(f, {"lib": {"aposition": a, "pposition": pp}})
    other = tmp_path / "old.json"
    mtc("gait", "import", f, "-o", other)
    fails(tmp_path, ["gait", "merge", libs["a"], other, "-o", "{out}"], "old.json: outputs [base_roll", "differ from")
    fails(tmp_path, ["gait", "merge", libs["a"], tmp_path / "missing.json", "-o", "{out}"], "missing.json", "cannot read")
    m = tmp_path / "ab.json"
    mtc("gait", "merge", libs["a"], libs["b"], "-o", m)
    assert [x["name"] for x in json.loads(m.read_text())["grid"]["axes"]] == ["vx"]  # vy = 0 everywhere


# ---------------------------------------------------------------- layout 5: split files, 3-D grid

VX11, VY11, H11 = np.linspace(-1, 1, 11), np.linspace(-0.3, 0.3, 11), np.linspace(0.65, 1.0, 11)


def split_files(tmp_path, umich_out, names=("RightStance_HAlpha", "LeftStance_HAlpha", "ct", "Velocity")):
    hr, hl, _ = umich_out
    R, L = np.empty((11, 11, 11, 60)), np.empty((11, 11, 11, 60))
    for i in range(11):
        for j in range(11):
            for k in range(11):
                # 10 outputs x 6 coefficients, column-major per gait
                R[i, j, k] = (hr[(i + j) % 9] + 1e-3 * i + 2e-3 * j + 5e-2 * k).ravel(order="F")
                L[i, j, k] = (hl[(i + k) % 9] - 1e-3 * i + 3e-3 * j - 4e-2 * k).ravel(order="F")
    V = np.empty((3, 11, 11, 11))
    V[0], V[1], V[2] = np.meshgrid(VX11, VY11, H11, indexing="ij")
    C = 2.5 + 2.5 * (np.arange(1331).reshape(11, 11, 11) % 97) / 96.0  # 2.5 .. 5
    arrays = dict(zip(("RightStance_HAlpha", "LeftStance_HAlpha", "ct", "Velocity"), (R, L, C, V)))
    paths = []
    for part in names:
        p = tmp_path / ("GaitLibrary_%s.mat" % part)
        var = "GaitLibrary_" + part if part == "RightStance_HAlpha" else part.split("_")[-1]
        sio.savemat(p, {var: arrays[part]}, do_compression=True)
        paths.append(p)
    return paths, R, L, C, V


def test_split_library_3d_needs_a_slice(tmp_path, umich_out):
    paths, *_ = split_files(tmp_path, umich_out)
    fails(tmp_path, ["gait", "import", *paths, "-o", "{out}"], "GaitLibrary_Velocity.mat: Velocity",
          "3-D grid (vx -1..1 (11), vy -0.3..0.3 (11), height 0.65..1 (11))", "--slice height=VALUE")
    fails(tmp_path, ["gait", "import", *paths, "--slice", "height=1.2", "-o", "{out}"], "--slice height=1.2", "outside", "0.65..1")
    fails(tmp_path, ["gait", "import", *paths, "--slice", "width=1", "-o", "{out}"], 'no axis "width"')
    fails(tmp_path, ["gait", "import", *paths, "--slice", "height", "-o", "{out}"], "NAME=VALUE")
    fails(tmp_path, ["gait", "import", paths[0], "-o", "{out}"], "GaitLibrary_RightStance_HAlpha.mat", "split across files")
    fails(tmp_path, ["gait", "import", *paths[:3], "-o", "{out}"], "no file gives Velocity")
    fails(tmp_path, ["gait", "import", paths[0], paths[2], paths[3], fixture(UMICH_OUT), "-o", "{out}"],
          "GaitLibrary_output_v1.mat: not a part of a split library", "mtc gait merge")


@pytest.mark.parametrize("height", [0.86, 0.85])
def test_split_library_slice(tmp_path, umich_out, height):
    paths, R, L, C, V = split_files(tmp_path, umich_out)
    lib, err = imported(tmp_path, *paths, "--slice", "height=%g" % height, "--terrain", "flat")
    assert "(frost-output-split [slice height=" in err and "121 gait(s) on 11 vx x 11 vy" in err
    assert lib["name"] == "GaitLibrary" and lib["provenance"]["source"].count(" + ") == 3
    ax = lib["grid"]["axes"]
    assert [a["name"] for a in ax] == ["vx", "vy"] and np.allclose(ax[0]["values"], VX11) and np.allclose(ax[1]["values"], VY11)
    k = np.searchsorted(H11, height - 1e-9)  # H11[k-1] < height <= H11[k]
    exact = abs(H11[k] - height) < 1e-9
    t = 0.0 if exact else (height - H11[k - 1]) / (H11[k] - H11[k - 1])
    lo = k if exact else k - 1
    for i, j in [(0, 0), (10, 10), (3, 8), (5, 5)]:
        g = at(lib, VX11[i], VY11[j])
        for side, H in (("right", R), ("left", L)):
            a0 = H[i, j, lo].reshape(6, 10).T
            want = a0 if exact else (1 - t) * a0 + t * H[i, j, lo + 1].reshape(6, 10).T
            got = np.array(g[side]["coefficients"])
            if exact:
                assert np.array_equal(got, want), side
            else:
                assert np.allclose(got, want, atol=1e-14, rtol=0), side
        st = 1 / C[i, j, lo] if exact else (1 - t) / C[i, j, lo] + t / C[i, j, lo + 1]
        assert g["step_time"] == pytest.approx(st, rel=1e-14)
        assert 0.2 <= g["step_time"] <= 0.4


def test_split_library_right_only_and_corrupt(tmp_path, umich_out):
    paths, R, _, C, V = split_files(tmp_path, umich_out, names=("RightStance_HAlpha", "ct", "Velocity"))
    lib, _ = imported(tmp_path, *paths, "--slice", "height=0.65")
    g = at(lib, VX11[2], VY11[3])
    names = g["right"]["outputs"]
    assert np.allclose(np.array(g["left"]["coefficients"]), relabeled(names, R[2, 11 - 1 - 3, 0].reshape(6, 10).T), atol=1e-15)
    sio.savemat(paths[1], {"ct": C[:, :, :10]})
    fails(tmp_path, ["gait", "import", *paths, "--slice", "height=0.65", "-o", "{out}"],
          "GaitLibrary_ct.mat: ct", "expected 1331 values (one per gait, 11x11x11), found 1210")
    sio.savemat(paths[1], {"ct": C})
    R2 = R.copy()
    R2[1, 2, 3, 4] = np.nan
    sio.savemat(paths[0], {"GaitLibrary_RightStance_HAlpha": R2})
    fails(tmp_path, ["gait", "import", *paths, "--slice", "height=0.65", "-o", "{out}"],
          "GaitLibrary_RightStance_HAlpha.mat: GaitLibrary_RightStance_HAlpha", "is NaN")
    sio.savemat(paths[0], {"GaitLibrary_RightStance_HAlpha": R[..., :59]})
    fails(tmp_path, ["gait", "import", *paths, "--slice", "height=0.65", "-o", "{out}"],
          "expected 11x11x11x10x(M+1)", "found dims [11, 11, 11, 59]")
    sio.savemat(paths[0], {"a": R, "b": R})
    fails(tmp_path, ["gait", "import", *paths, "--slice", "height=0.65", "-o", "{out}"],
          "GaitLibrary_RightStance_HAlpha.mat: no variable ending in RightStance_HAlpha", "variables: a, b")
    sio.savemat(paths[0], {"GaitLibrary_RightStance_HAlpha": R})
    sio.savemat(paths[2], {"Velocity": V[:2]})  # [vx; vy] only: 11 gaits at each point
    fails(tmp_path, ["gait", "import", *paths, "-o", "{out}"], "GaitLibrary_Velocity.mat: Velocity",
          "2 rows ([vx; vy]) for a 11x11x11 grid", "third row")


# ---------------------------------------------------------------- layout 6: zlib without end marker / checksum

@pytest.mark.parametrize("how", ["no-end", "no-checksum"])
def test_zlib_stream_without_end_marker_or_checksum_imports(tmp_path, how):
    src = fixture(UMICH_OUT)
    b = matbytes.recompress(src.read_bytes(), how)
    f = tmp_path / "unterminated.mat"
    f.write_bytes(b)
    # scipy reads such a file (it stops at the declared size), and so must mtc
    o = sio.loadmat(f)["GaitLibrary_output"][0, 0]
    ref = sio.loadmat(src)["GaitLibrary_output"][0, 0]
    assert np.array_equal(o["RightStance"][0, 0]["HAlpha"], ref["RightStance"][0, 0]["HAlpha"])
    lib, err = imported(tmp_path, f)
    assert "compressed element(s) without the zlib end marker or checksum" in err
    h = ref["RightStance"][0, 0]["HAlpha"]
    hl = ref["LeftStance"][0, 0]["HAlpha"]
    for g, k in zip(lib["gaits"], np.argsort(ref["Velocity"][0])):
        assert np.array_equal(np.array(g["right"]["coefficients"]), h[k])
        assert np.array_equal(np.array(g["left"]["coefficients"]), hl[k])


def test_zlib_stream_truly_truncated_is_refused(tmp_path):
    f = tmp_path / "cut.mat"
    f.write_bytes(matbytes.recompress(fixture(UMICH_OUT).read_bytes(), "cut"))
    fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "cut.mat", "corrupt or truncated compressed element",
          "the zlib stream ends early (no end marker or checksum) after", "bytes the element declares")


def scipy_data(name):
    p = Path(sio.__file__).parent / "matlab" / "tests" / "data" / name
    if not p.is_file():
        pytest.skip("needs scipy's own test data %s (scipy.io.matlab/tests/data, in the pinned venv)" % name)
    return p


def test_real_corrupt_zlib_files_are_refused(tmp_path):
    """MATLAB-written files from scipy's test data with a bad checksum / bad deflate data."""
    for name in ["corrupted_zlib_checksum.mat", "corrupted_zlib_data.mat"]:
        fails(tmp_path, ["gait", "import", scipy_data(name), "-o", "{out}"], name, "corrupt or truncated compressed element")


# ---------------------------------------------------------------- layout 7: MATLAB objects

def test_matlab_object_refused_with_its_class(tmp_path, caltech):
    cells = nested_cells(caltech)
    obj = np.zeros((1, 1), dtype=[("coeffValues", object), ("expr", object)])
    obj[0, 0] = (np.arange(7.0), "a*x+b")
    cells[0, 0]["right"]["aposition"] = sio.matlab.MatlabObject(obj, classname="cfit")
    f = tmp_path / "fits.mat"
    sio.savemat(f, {"nested_lib": cells})
    line = fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "fits.mat: nested_lib{1,1}.right.aposition",
                 "contains MATLAB objects (class cfit), which only MATLAB can open")
    assert "save(..., '-v7')" in line


def test_classdef_object_refused_with_its_class(tmp_path):
    """An opaque (classdef, MCOS) object in a struct field: no dimensions element, which the
    reader once reported as `dimensions missing`."""
    right = matbytes.struct1("", [("aposition", matbytes.opaque("", "cfit")), ("pposition", matbytes.double("", [0.0, 0.4]))])
    point = matbytes.struct1("", [("vd_x", matbytes.double("", [0.0])), ("vd_y", matbytes.double("", [0.0])), ("right", right)])
    f = tmp_path / "mcos.mat"
    f.write_bytes(matbytes.file([matbytes.cell("nested_lib", [point])]))
    fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "mcos.mat: nested_lib{1}.right.aposition",
          "contains MATLAB objects (class cfit)")
    g = tmp_path / "toplevel.mat"
    g.write_bytes(matbytes.file([matbytes.opaque("fitresult", "cfit"), matbytes.double("x", [1.0])]))
    fails(tmp_path, ["gait", "import", g, "-o", "{out}"], "toplevel.mat", "unknown format",
          "variables: fitresult, x", "contains MATLAB objects (class cfit)", "at fitresult")


def test_real_matlab_object_file_is_refused_with_its_class(tmp_path):
    """A MATLAB-written file (scipy's test data) holding an old-style object of class `inline`."""
    f = scipy_data("testobject_7.4_GLNX86.mat")
    fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "testobject_7.4_GLNX86.mat", "contains MATLAB objects (class inline)")


# ---------------------------------------------------------------- detection

def test_unknown_mat_names_the_layouts_tried(tmp_path):
    f = tmp_path / "other.mat"
    sio.savemat(f, {"result": np.eye(2)})
    line = fails(tmp_path, ["gait", "import", f, "-o", "{out}"], "other.mat", "unknown format", "variables: result")
    for layout in ["frost-mat", "frost-output-mat", "caltech-nested-mat", "caltech-lib-mat", "frost-solution-mat"]:
        assert layout in line
    fails(tmp_path, ["gait", "import", f, "--format", "caltech-lib-mat", "-o", "{out}"], "other.mat", "no variable lib")
