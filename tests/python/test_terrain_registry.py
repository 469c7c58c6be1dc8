"""The per-terrain registry `generated/<terrain>/terrain.rs` (mtc_codegen.terrain): a terrain gets
the MPC orbit, the foot-placement table and the gait table of every grid gait, or `mtc gen`
fails with one line naming what is missing; the gait table holds the paper's nine outputs in the
spec's order (codegen/cassie.yaml) and the left stance is the mirror of the right."""
import copy
import json
import re
from pathlib import Path

import numpy as np
import pytest

from mtc_codegen import mpc, robot, terrain

ROOT = Path(__file__).resolve().parents[2]
FLAT = ROOT / "trajectories" / "flat.json"


def gen_fails(lib, tmp_path, capsys):
    gait = tmp_path / "flat.json"
    gait.write_text(json.dumps(lib))
    with pytest.raises(SystemExit) as e:
        terrain.generate_terrain(gait, tmp_path, "flat")
    assert e.value.code == 2
    assert not (tmp_path / "terrain.rs").exists()
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("mtc gen: error: trajectories/flat.json: "), err
    return err


def test_missing_output_fails_naming_it(tmp_path, capsys):
    lib = json.loads(FLAT.read_text())
    for g in lib["gaits"]:
        for side in ("right", "left"):
            d = g[side]
            k = d["outputs"].index("swing_toe_pitch")
            del d["outputs"][k], d["coefficients"][k]
    err = gen_fails(lib, tmp_path, capsys)
    # the first gait checked (left stance against the right stance of its mirror-velocity partner) is named
    assert re.search(r"gaits\[\d+\]\.(left|right)\.outputs: no 'swing_toe_pitch'", err), err


def test_left_stance_that_is_not_the_mirror_fails(tmp_path, capsys):
    lib = json.loads(FLAT.read_text())
    d = lib["gaits"][1]["left"]
    d["coefficients"][d["outputs"].index("torso_roll")][2] += 0.01
    err = gen_fails(lib, tmp_path, capsys)
    assert "gaits[1].left: output 'torso_roll' is not the mirror" in err, err


def test_bad_orbit_times_fail(tmp_path, capsys):
    lib = json.loads(FLAT.read_text())
    o = lib["gaits"][0]["orbit"]
    o["t"] = [t + 0.1 for t in o["t"]]
    err = gen_fails(lib, tmp_path, capsys)
    assert "gaits[0].orbit.t: must run from 0 to step_time" in err, err


def registry_blocks(text):
    return re.findall(r"    Gait \{\n(.*?)\n    \},", text, re.S)


def test_registry_holds_each_gaits_orbit_and_outputs_in_spec_order(tmp_path):
    terrain.generate_terrain(FLAT, tmp_path, "flat")
    text = (tmp_path / "terrain.rs").read_text()
    lib = json.loads(FLAT.read_text())
    names = robot.load().outputs
    blocks = registry_blocks(text)
    assert len(blocks) == len(lib["gaits"]) == int(np.prod([len(a["values"]) for a in lib["grid"]["axes"]])) >= 2
    for k, (b, g) in enumerate(zip(blocks, lib["gaits"])):
        # orbit table: mpc.orbit_grid of this gait's orbit, NGRID rows
        rows = re.search(r"table: &\[\n(.*?)\n            \],", b, re.S).group(1)
        got = np.array([[float(v) for v in r.strip().strip("[],").split(",")] for r in rows.splitlines()])
        _, want = mpc.orbit_grid(g["orbit"], g["step_time"])
        assert got.shape == (mpc.NGRID, 3)
        np.testing.assert_array_equal(got, want)
        # gait table: right-stance rows in the spec's output order
        body = re.search(r"outputs: BezierTable \{\n\s*degree: (\d+),\n\s*right: &\[\n(.*?)\n\s*\],", b, re.S)
        coeffs = np.array([[float(v) for v in r.strip().rstrip(",").split(",")] for r in body.group(2).splitlines()])
        assert int(body.group(1)) == g["bezier_degree"]
        dom = g["right"]
        for i, n in enumerate(names):
            np.testing.assert_array_equal(coeffs[i], dom["coefficients"][dom["outputs"].index(n)], err_msg=n)
    # the two grid gaits differ (so interpolating across the grid means something)
    assert blocks[0] != blocks[1]


def test_mirror_signs_are_the_models():
    """σ (h_left(S q) = σ h_right(q)), which `mtc gen` checks the libraries against and the runtime
    mirrors with, against the optimizer's own mirror map: the left-stance samples of the march are
    the right-stance ones through gaitopt's S (joint signs found from the feet's kinematics there), so
    the model's outputs at them must be σ times the right stance's, node by node."""
    from mtc_codegen.model import cassie, mirror, paths, sdf
    sigma = np.array(terrain.output_mirror())
    names = robot.load().outputs
    assert len(sigma) == len(names) and set(np.abs(sigma)) == {1.0}
    cm = cassie.Cassie(sdf.load(paths.sdf_path()))
    np.testing.assert_array_equal(sigma, mirror.output_signs(cm))
    g = json.loads((ROOT / "trajectories" / "march.json").read_text())["gaits"][0]
    zero = np.zeros(20)
    worst = 0.0
    for qr, ql in zip(g["right"]["samples"]["q"], g["left"]["samples"]["q"]):
        hr = np.asarray(cm.outputs["right"](np.array(qr), zero)[0]).ravel()
        hl = np.asarray(cm.outputs["left"](np.array(ql), zero)[0]).ravel()
        worst = max(worst, float(np.abs(hl - sigma * hr).max()))
    assert worst < 2e-3, worst   # the SDF's pose rounding: 0.14 mm at the feet
    # torso roll and the lateral step flip; the hip yaws (SDF axes mirrored) do not
    assert dict(zip(names, sigma))["p_st_sw_y"] == -1.0 and dict(zip(names, sigma))["torso_roll"] == -1.0