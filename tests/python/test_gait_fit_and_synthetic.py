"""`mtc gait fit` on synthetic samples; the frost-mat importer on a small synthetic file written by
scipy.io.savemat (an independent MAT v5 writer) with only the right stance; the Caltech importer
on a fixture copy without left sides."""
import json

import numpy as np
import pytest
import scipy.io as sio

from gaitcli import bezier, fixture, mtc


def test_fit_recovers_polynomials_and_reports_residuals(tmp_path):
    t = np.linspace(0.0, 0.35, 15)
    s = t / 0.35
    gaits = []
    for vx in (0.0, 0.5):
        y_pitch = 0.1 + vx * s - 0.3 * s**3  # degree 3: exact at degree 4
        y_roll = 0.05 * np.sin(2 * np.pi * s)  # not a polynomial: residual > 0
        gaits.append({"velocity": [vx], "right": {"outputs": ["torso_pitch", "torso_roll"], "t": t.tolist(),
                                                   "y": [y_pitch.tolist(), y_roll.tolist()]}})
    src = tmp_path / "samples.json"
    src.write_text(json.dumps({"format": "mtc-samples/1", "name": "walk", "terrain": {"kind": "incline", "deg": 8},
                               "grid": {"axes": [{"name": "vx", "values": [0.0, 0.5]}]}, "gaits": gaits}))
    out = tmp_path / "fit.json"
    mtc("gait", "fit", src, "--degree", "4", "--fix-ends", "-o", out)
    lib = json.loads(out.read_text())
    assert lib["terrain"] == {"kind": "incline", "deg": 8.0} and lib["provenance"]["source_format"] == "mtc-samples/1"
    g = lib["gaits"][1]
    assert g["step_time"] == pytest.approx(0.35) and g["bezier_degree"] == 4
    r = g["right"]["fit_residual"]
    assert r[0] < 1e-12 and r[1] > 1e-4
    assert g["left"]["relabeled_from"] == "right"
    a = g["right"]["coefficients"]
    assert a[1][0] == pytest.approx(0.0, abs=1e-15) and a[1][-1] == pytest.approx(0.05 * np.sin(2 * np.pi), abs=1e-15)
    for x in (0.1, 0.55, 0.9):
        assert bezier(a[0], x)[0] == pytest.approx(0.1 + 0.5 * x - 0.3 * x**3, abs=1e-12)
    # eval on the fitted library: the relabeled left negates roll, keeps pitch
    e = json.loads(mtc("gait", "eval", out, "--phase", "0.25", "--velocity", "0.5", "--stance", "left", "--json").stdout)
    v = {o["name"]: o for o in e["outputs"]}
    assert v["torso_pitch"]["value"] == pytest.approx(0.1 + 0.125 - 0.3 * 0.25**3, abs=1e-12)
    assert v["torso_pitch"]["d1"] == pytest.approx((0.5 - 0.9 * 0.25**2) / 0.35, abs=1e-10)
    assert v["torso_roll"]["value"] == pytest.approx(-bezier(a[1], 0.25)[0], abs=1e-12)
    assert "fit RMS" in mtc("gait", "show", out).stdout


def cell(items):
    c = np.empty((len(items), 1), dtype=object)
    for k, x in enumerate(items):
        c[k, 0] = x
    return c


def test_synthetic_frost_mat_right_stance_only(tmp_path):
    """A 2-gait raw FROST file with phases RightStance, LeftImpact only; ptime flipped to [t0; tf]."""
    rng = np.random.default_rng(1)
    lib = np.empty((1, 2), dtype=object)
    coeffs = {}
    for k, vx in enumerate((0.5, -0.5)):  # unsorted on purpose
        a = rng.normal(size=(10, 6))
        coeffs[vx] = a
        t = np.linspace(0, 0.4, 5)
        params = cell([{"atime": a.reshape(-1, order="F").reshape(60, 1), "ptime": np.array([[0.0], [0.4]])}, np.zeros((0, 0))])
        states = cell([{"x": rng.normal(size=(22, 5)), "dx": rng.normal(size=(22, 5))}, {"x": np.zeros((22, 1))}])
        opt = {"tspan": cell([t.reshape(1, -1), np.zeros((0, 0))]), "states": states, "params": params}
        lib[0, k] = {"opt": opt, "velocity": np.array([[vx], [0.0]])}
    src = tmp_path / "synthetic.mat"
    sio.savemat(src, {"GaitLibrary": lib}, do_compression=True)
    out = tmp_path / "s.json"
    mtc("gait", "import", src, "-o", out)
    d = json.loads(out.read_text())
    assert d["grid"]["axes"] == [{"name": "vx", "values": [-0.5, 0.5]}]
    for g in d["gaits"]:
        a = coeffs[g["velocity"][0]]
        assert np.array_equal(np.array(g["right"]["coefficients"]), a)
        assert (g["phase"]["t0"], g["phase"]["tf"]) == (0.0, 0.4)
        left = np.array(g["left"]["coefficients"])
        assert g["left"]["relabeled_from"] == "right"
        # rows: left leg 0..4, right leg 5..9; abduction (0, 5) and rotation (1, 6) negate
        sign = np.array([-1, -1, 1, 1, 1] * 2)[:, None]
        assert np.array_equal(left, sign * np.vstack([a[5:], a[:5]]))
    # the same file, uncompressed (plain miMATRIX elements)
    src2 = tmp_path / "plain.mat"
    sio.savemat(src2, {"GaitLibrary": lib}, do_compression=False)
    out2 = tmp_path / "p.json"
    mtc("gait", "import", src2, "-o", out2)
    assert json.loads(out2.read_text())["gaits"] == d["gaits"]


def test_caltech_copy_without_left_sides(tmp_path):
    lines = fixture("caltech-20200927/20200927.yaml").read_text().splitlines(keepends=True)
    kept, skipping = [], False
    for l in lines:
        if l.startswith("    left:"):
            skipping = True
            continue
        if skipping and (l.startswith("- ") or l.startswith("  - ")):
            skipping = False
        if not skipping:
            kept.append(l)
    src = tmp_path / "right_only.yaml"
    src.write_text("".join(kept))
    out = tmp_path / "r.json"
    mtc("gait", "import", src, "--terrain", "flat", "-o", out)
    lib = json.loads(out.read_text())
    full = tmp_path / "full.json"
    mtc("gait", "import", fixture("caltech-20200927/20200927.yaml"), "-o", full)
    ref = json.loads(full.read_text())
    assert len(lib["gaits"]) == 171
    for g, f in zip(lib["gaits"], ref["gaits"]):
        assert g["left"]["relabeled_from"] == "right"
        if g["velocity"][1] == 0.0:  # where the source's own left is an exact mirror
            assert np.allclose(g["left"]["coefficients"], f["left"]["coefficients"], atol=1e-8)
