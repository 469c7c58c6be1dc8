"""`mtc gait stats` on the UMich raw FROST library matches figures computed here from the .mat with
scipy.io alone (no model, no mtc code): pelvis height, stance knee in the robot's convention, peak
knee and hip pitch speeds, stance toe torque (motor side x the toe gear 50), step length from the
pelvis travel; and on a shipped optimized library, the figures it prints are inside the bounds the
optimizer was given (issue 11)."""
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
UMICH = ROOT / "../shared/fixtures/frost/umich-flatground/GaitLibrary_v1.mat"
MTC = ROOT / "target/release/mtc"


def _stats(path, *extra):
    p = subprocess.run([str(MTC), "gait", "stats", str(path), "--json", *extra], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


@pytest.mark.skipif(not UMICH.exists(), reason="needs ../shared/fixtures/frost/umich-flatground/GaitLibrary_v1.mat")
def test_umich_figures_match_an_independent_reading_of_the_mat():
    sio = pytest.importorskip("scipy.io")
    got = _stats(UMICH)
    lib = sio.loadmat(str(UMICH))["GaitLibrary"]
    assert len(got) == lib.size == 9
    for k in range(lib.size):
        g = lib.flat[k]
        opt = g["opt"][0, 0]
        st = opt["states"][0, 0][0, 0]
        x, dx = st["x"][0, 0], st["dx"][0, 0]
        u = opt["inputs"][0, 0][0, 0]["u"][0, 0]
        f = got[k]
        assert f["velocity"] == pytest.approx(list(np.asarray(g["velocity"][0, 0], float).ravel()))
        # right stance: pelvis z (ground at 0), right knee (robot convention, row 18), toe torque row 9
        assert f["pelvis_height"][0] == pytest.approx(x[2].min(), abs=0.01)   # stats measure above the stance foot (FK, mm off)
        assert f["pelvis_height"][1] == pytest.approx(x[2].max(), abs=0.01)
        assert f["stance_knee_robot"] == pytest.approx([x[18].min(), x[18].max()], abs=1e-9)
        assert f["peak_knee_speed"] == pytest.approx(max(np.abs(dx[10]).max(), np.abs(dx[18]).max()), rel=1e-9)
        assert f["peak_hip_pitch_speed"] == pytest.approx(max(np.abs(dx[9]).max(), np.abs(dx[17]).max()), rel=1e-9)
        assert f["stance_toe_torque"] == pytest.approx([50 * u[9].min(), 50 * u[9].max()], rel=1e-9)
        travel = x[0, -1] - x[0, 0]
        assert f["step_length"] == pytest.approx(travel, abs=0.01)
    # the figures for UMich: pelvis 0.97-0.99 m (to 1 cm), knee -1.30..-1.19, knee speed 3.4-4.1 rad/s
    assert min(f["stance_knee_robot"][0] for f in got) == pytest.approx(-1.30, abs=0.01)
    assert 3.3 < min(f["peak_knee_speed"] for f in got) and max(f["peak_knee_speed"] for f in got) < 4.6


def test_stats_refuse_a_file_without_torques(tmp_path):
    p = tmp_path / "t.json"
    subprocess.run([str(MTC), "gait", "template", "--terrain", "flat", "-o", str(p)], check=True, capture_output=True)
    r = subprocess.run([str(MTC), "gait", "stats", str(p)], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.startswith("mtc: error: ") and "u" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_shipped_flat_library_figures_are_inside_the_optimizer_bounds():
    got = _stats(ROOT / "trajectories/flat.json")
    assert len(got) >= 25
    for f in got:
        # stats measure from the stance foot at node 0, which the relabeling places to the legs'
        # mirror mismatch (sub-mm); the optimizer bounds the pelvis from node 1's pinned foot
        assert 0.85 - 1e-3 <= f["pelvis_height"][0] and f["pelvis_height"][1] <= 1.05 + 1e-3
        assert f["stance_knee_robot"][1] <= -0.6458 - 0.3 + 1e-6
        assert f["peak_speed_ratio"] <= 0.75 + 1e-6 and f["peak_torque_ratio"] <= 0.8 + 1e-6
        assert -10 - 1e-6 <= f["stance_toe_torque"][0] and f["stance_toe_torque"][1] <= 10 + 1e-6
        assert 0.06 - 1e-4 <= f["swing_clearance"] <= 0.15 + 1e-4
        assert 0.12 - 1e-6 <= f["step_width"] <= 0.40 + 1e-6
