"""Bad inputs to `mtc gait ...`: one clear error line naming the file and the problem, exit 2,
no output file left. Corrupted inputs are made in tmp dirs from fixture copies (never committed)
or synthetically."""
import json
import math

import numpy as np
import pytest
import scipy.io as sio

from gaitcli import fails, fixture, mtc

UMICH = "umich-flatground/GaitLibrary_v1.mat"
UMICH_OUT = "umich-flatground/GaitLibrary_output_v1.mat"
CALTECH = "caltech-20200927/20200927.yaml"


@pytest.fixture(scope="module")
def good_json(tmp_path_factory):
    out = tmp_path_factory.mktemp("good") / "umich.json"
    mtc("gait", "import", fixture(UMICH), "-o", out)
    return json.loads(out.read_text())


@pytest.mark.parametrize("cut", [0, 60, 127, 128, 200, 5000, 300000, -1])
def test_truncated_mat(tmp_path, cut):
    b = fixture(UMICH).read_bytes()
    bad = tmp_path / "trunc.mat"
    bad.write_bytes(b[: len(b) + cut if cut < 0 else cut])
    w = "empty file" if cut == 0 else "truncated"
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], str(bad), w)


def test_empty_files(tmp_path):
    for name in ["empty.mat", "empty.yaml", "empty.json"]:
        (tmp_path / name).write_text("")
    fails(tmp_path, ["gait", "import", tmp_path / "empty.mat", "-o", "{out}"], "empty.mat: empty file")
    fails(tmp_path, ["gait", "import", tmp_path / "empty.yaml", "-o", "{out}"], "empty.yaml: empty file")
    fails(tmp_path, ["gait", "show", tmp_path / "empty.json"], "empty.json: empty file")
    fails(tmp_path, ["gait", "fit", tmp_path / "empty.json", "--degree", "3", "-o", "{out}"], "empty.json: empty file")


def test_yaml_missing_key(tmp_path):
    text = fixture(CALTECH).read_text()
    bad = tmp_path / "nokey.yaml"
    bad.write_text(text.replace("pposition:", "pXosition:", 1))
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "nokey.yaml", "domain[0][0].right", "missing field `pposition`")


def test_yaml_wrong_shape(tmp_path):
    lines = fixture(CALTECH).read_text().splitlines(keepends=True)
    # drop the first coefficient of the first aposition list (63 -> 62 values)
    i = next(k for k, l in enumerate(lines) if "aposition: [" in l)
    lines[i] = lines[i].replace("aposition: [", "aposition: [", 1)
    head, rest = lines[i].split("[", 1)
    lines[i] = head + "[" + rest.split(",", 1)[1].lstrip()
    bad = tmp_path / "shape.yaml"
    bad.write_text("".join(lines))
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "shape.yaml", "domain[0][0].right.aposition", "62 coefficients")


def test_unknown_format(tmp_path):
    (tmp_path / "notes.txt").write_text("hello: world\n")
    fails(tmp_path, ["gait", "import", tmp_path / "notes.txt", "-o", "{out}"], "notes.txt", "unknown format")
    other = tmp_path / "other.mat"
    sio.savemat(other, {"something": np.eye(2)})
    fails(tmp_path, ["gait", "import", other, "-o", "{out}"], "other.mat", "unknown format", "something")
    # a wrong --format override is a clear error too
    fails(tmp_path, ["gait", "import", fixture(UMICH), "--format", "frost-output-mat", "-o", "{out}"],
          "GaitLibrary_v1.mat", "no variable GaitLibrary_output")
    fails(tmp_path, ["gait", "import", fixture(CALTECH), "--format", "frost-mat", "-o", "{out}"], "needs a MATLAB 5.0 MAT-file")


def test_mat_wrong_shape_and_nan(tmp_path):
    o = sio.loadmat(fixture(UMICH_OUT))["GaitLibrary_output"][0, 0]
    h = o["RightStance"][0, 0]["HAlpha"]
    base = {"Velocity": o["Velocity"], "ct": o["ct"]}
    bad = tmp_path / "shape.mat"
    sio.savemat(bad, {"GaitLibrary_output": dict(base, RightStance={"HAlpha": h[:, :9, :]})}, do_compression=True)
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "shape.mat", "GaitLibrary_output.RightStance.HAlpha", "expected 9x10x(M+1)")
    h2 = h.copy()
    h2[3, 2, 1] = math.nan
    bad = tmp_path / "nan.mat"
    sio.savemat(bad, {"GaitLibrary_output": dict(base, RightStance={"HAlpha": h2})}, do_compression=True)
    fails(tmp_path, ["gait", "import", bad, "-o", "{out}"], "nan.mat", "HAlpha", "is NaN")


@pytest.mark.parametrize(
    "edit, words",
    [
        (lambda d: d["gaits"][3]["right"]["coefficients"][2].pop(), ["gaits[3].right.coefficients[2]: expected 6 values, found 5"]),
        (lambda d: d["gaits"][1]["left"]["coefficients"][0].__setitem__(2, math.nan), ["is not a finite number"]),
        (lambda d: d["gaits"][2]["right"]["samples"]["t"].__setitem__(5, 0.0), ["gaits[2].right.samples.t[5]", "increase strictly"]),
        (lambda d: d["grid"]["axes"][0]["values"].reverse(), ["grid.axes[0].values[1]", "increase strictly"]),
        (lambda d: d["gaits"][0].__setitem__("step_time", -0.4), ["gaits[0].step_time", "must be > 0"]),
        (lambda d: d["gaits"].pop(), ["gaits: expected 9 gaits"]),
        (lambda d: d["gaits"][4]["right"].pop("stance"), ["gaits[4].right: missing field `stance`"]),
        (lambda d: d.__setitem__("format", "mtc-gait/0"), ["format: expected \"mtc-gait/1\""]),
    ],
)
def test_bad_library_json(tmp_path, good_json, edit, words):
    d = json.loads(json.dumps(good_json))
    edit(d)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))  # Python writes NaN literally: not JSON, reported as non-finite
    fails(tmp_path, ["gait", "show", bad], "bad.json", *words)
    fails(tmp_path, ["gait", "eval", bad, "--phase", "0.5", "--json"], "bad.json", *words)
    png = tmp_path / "p.png"
    fails(tmp_path, ["gait", "plot", bad, "-o", png], "bad.json", *words)
    assert not png.exists()


def test_eval_phase_out_of_range(tmp_path, good_json):
    f = tmp_path / "g.json"
    f.write_text(json.dumps(good_json))
    fails(tmp_path, ["gait", "eval", f, "--phase", "1.5", "--json"], "--phase 1.5", "[0, 1]")
    fails(tmp_path, ["gait", "show", f, "--gait", "99"], "--gait 99")


def test_bad_samples(tmp_path):
    t = [0.0, 0.1, 0.2, 0.3, 0.4]
    good = {"format": "mtc-samples/1", "gaits": [{"right": {"outputs": ["a"], "t": t, "y": [[0, 1, 2, 3, 4]]}}]}
    cases = [
        (lambda d: d["gaits"][0]["right"]["t"].__setitem__(2, 0.05), ["gaits[0].right.t[2]", "increase strictly"]),
        (lambda d: d["gaits"][0]["right"]["y"][0].pop(), ["gaits[0].right.y[0]: expected 5 values"]),
        (lambda d: d["gaits"][0]["right"].pop("y"), ["gaits[0].right: missing field `y`"]),
        (lambda d: d.__setitem__("format", "other"), ["format: expected \"mtc-samples/1\""]),
    ]
    for k, (edit, words) in enumerate(cases):
        d = json.loads(json.dumps(good))
        edit(d)
        f = tmp_path / ("s%d.json" % k)
        f.write_text(json.dumps(d))
        fails(tmp_path, ["gait", "fit", f, "--degree", "2", "-o", "{out}"], f.name, *words)
    f = tmp_path / "ok.json"
    f.write_text(json.dumps(good))
    fails(tmp_path, ["gait", "fit", f, "--degree", "7", "-o", "{out}"], "cannot determine")


@pytest.mark.parametrize("args", [
    ["gait", "fit", "docs/examples/samples.json", "--degree", "5", "-o", "{missing}/fit.json"],
    ["gait", "plot", "trajectories/flat.json", "-o", "{missing}/flat.png"],
])
def test_output_into_a_missing_folder_is_bad_input(tmp_path, args):
    missing = tmp_path / "no" / "such"
    r = mtc(*[a.format(missing=missing) for a in args], check=False)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines[-1].startswith("mtc: error: ") and "does not exist" in lines[-1], r.stderr
    assert [l for l in lines if l.startswith("mtc: error")] == [lines[-1]], r.stderr
    assert not (tmp_path / "no").exists()


@pytest.mark.parametrize("args,words", [
    (["gait", "eval", "trajectories/flat.json", "--phase", "0.5", "--velocity", "x", "--json"], "--velocity"),
    (["gait", "eval", "trajectories/flat.json", "--phase", "0.5", "--stance", "up", "--json"], "--stance"),
    (["footplace", "--terrain", "flat", "--json"], "--time-left"),
    (["gait", "nosuch"], "nosuch"),
])
def test_usage_errors_are_one_line_exit_2(args, words):
    r = mtc(*args, check=False)
    assert r.returncode == 2 and r.stdout == "", r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mtc: error: ") and words in lines[0], r.stderr
