"""`mtc sim metrics` on a hand-made log with known answers, and its bad-input handling."""
import json
import os
import subprocess

import numpy as np
import pytest

from mtc_sim import metrics
from simutil import MTC

DT = 0.0005


def synthetic(path=None):
    n = 2000  # 1 s
    t = (np.arange(n) + 1) * DT
    pos = np.zeros((n, 3))
    pos[:, 0] = 0.5 * t  # walks 0.5 m/s along x
    pos[:, 2] = np.where(t < 0.8, 0.9, 0.3)  # falls at t = 0.8
    fc = np.zeros((n, 2), bool)
    fc[:, 1] = True  # right foot always down
    fc[:, 0] = (t < 0.3) | (t >= 0.5)  # left: lifts at 0.3, touches down at 0.5 (one impact)
    tau = np.zeros((n, 10))
    tau[:, 9] = 5.0
    tau[:, 4] = np.where(fc[:, 0], 5.0, 1.0)
    k0 = int(np.argmax(t >= 0.5))
    tau[k0:k0 + 5, 4] = 12.0  # impact spike: 11 N m above the swing value just before
    log = dict(t=t, dt=np.array(DT), pelvis_pos=pos, ground_z=np.zeros(n), body_contact=np.zeros(n, bool),
               foot_contact=fc, torque=tau)
    if path:
        np.savez(path, **log)
    return log


def test_known_answers():
    r = metrics.compute(synthetic())
    assert r["distance"] == pytest.approx(0.5 * (1.0 - DT), rel=1e-9)
    assert r["mean_speed"] == pytest.approx(0.5, rel=1e-3)
    assert r["falls"] == 1 and r["first_fall_t"] == pytest.approx(0.8, abs=DT)
    assert r["stance_toe_torque_max"] == 12.0
    assert r["stance_toe_torque_p99"] == 5.0
    assert r["impacts"] == 1
    assert r["impact_list"][0]["leg"] == "left" and r["impact_list"][0]["t"] == pytest.approx(0.5, abs=DT)
    assert r["impact_toe_torque_jump_max"] == pytest.approx(11.0)


def test_body_contact_counts_as_fall():
    log = synthetic()
    log["pelvis_pos"][:, 2] = 0.9
    log["body_contact"][1000:1010] = True
    log["body_contact"][1500:1501] = True
    r = metrics.compute(log)
    assert r["falls"] == 2 and r["first_fall_t"] == pytest.approx(0.5005, abs=DT)


def test_cli_json_and_bad_input(tmp_path):
    p = tmp_path / "run.npz"
    synthetic(p)
    out = subprocess.run([MTC, "sim", "metrics", str(p), "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["falls"] == 1
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    empty = tmp_path / "empty.npz"
    log = synthetic()
    np.savez(empty, **{k: (v[:0] if np.ndim(v) else v) for k, v in log.items()})
    for f in (bad, tmp_path / "missing.npz", empty):
        out = subprocess.run([MTC, "sim", "metrics", str(f)], capture_output=True, text=True)
        assert out.returncode == 2
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("mtc: error: ") and str(f) in lines[0]


def test_serve_bad_arguments_exit_2(tmp_path):
    for args in (["--scene", "moon"], ["--push", "1:2:3"], ["--bind", "nohost"], ["--sto", "2:1"],
                 ["--log", str(tmp_path / "no" / "such" / "dir.npz")], ["--param", "nope=1"],
                 ["--model", str(tmp_path / "none.xml")]):
        out = subprocess.run([MTC, "sim", "serve", *args], capture_output=True, text=True, timeout=60)
        assert out.returncode == 2, args
        assert out.stderr.startswith("mtc: error: ") and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert not os.path.exists(tmp_path / "no")
    out = subprocess.run([MTC, "sim", "drop", "--scene", "flat", "--param", "nope=1"], capture_output=True, text=True)
    assert out.returncode == 2 and "nope" in out.stderr


@pytest.mark.parametrize("field,value", [
    ("pelvis_pos", np.zeros(2000)),           # 1-D instead of (N, 3)
    ("torque", np.zeros((1999, 10))),         # one step short
    ("foot_contact", np.zeros((2000, 3))),    # three feet
    ("dt", np.array([DT, DT])),               # not one number
    ("dt", np.array(0.0)),                    # not positive
    ("t", np.zeros((2000, 1))),               # 2-D time
])
def test_cli_wrong_shapes_are_bad_input(tmp_path, field, value):
    log = synthetic()
    log[field] = value
    p = tmp_path / "shape.npz"
    np.savez(p, **log)
    out = subprocess.run([MTC, "sim", "metrics", str(p), "--json"], capture_output=True, text=True)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mtc: error: ") and ("field %s:" % field) in lines[0], lines
    assert out.stdout == ""
