"""`mtc gait replay` (MuJoCo: compliant springs, real contact, pelvis free; feedforward torque plus
a fixed joint PD): a one-step replay of every shipped gait lands the swing foot near its nominal
landing point without stance slip (bounds below, trajectories/README.md says why the issue's 5 cm
is not reached everywhere), and the same replay without the optimized feedforward torque does not
(the check can fail). The CLI prints its table and refuses a gait without torques."""
import json
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MTC = ROOT / "target" / "release" / "mtc"
pytest.importorskip("mujoco")
FILES = ["march", "flat", "incline-4", "incline-8", "incline-15", "incline-20", "stairs-20x25", "stairs-hw"]
LANDING = 0.05     # m, horizontal (the bound)
SLIP = 0.01        # m: the stance toe and heel sites move less than this during the step
LANDING_EXCEPT = {}  # gait -> bound, see trajectories/README.md


def _cases():
    for f in FILES:
        lib = json.loads((ROOT / "trajectories" / (f + ".json")).read_text())
        for k in range(len(lib["gaits"])):
            yield pytest.param(f, k, id="%s-%d" % (f, k))


@pytest.mark.parametrize("name,k", list(_cases()))
def test_one_step_replay_lands_near_the_nominal_without_slip(name, k):
    from mtc_codegen.gaitopt.replay import Replay
    lib = json.loads((ROOT / "trajectories" / (name + ".json")).read_text())
    r = Replay(lib, k, 1).run()[0]
    bound = LANDING_EXCEPT.get((name, k), LANDING)
    assert not r["fell"]
    assert r["touchdown_t"] is not None, r
    assert r["landing_error"] < bound, r
    assert r["stance_slip"] < SLIP, r
    assert 0.0 < r["peak_spring_deflection"] < 0.35, r   # the springs work, inside their stops


def test_without_the_feedforward_torque_the_step_goes_wrong():
    from mtc_codegen.gaitopt.replay import Replay
    lib = json.loads((ROOT / "trajectories" / "flat.json").read_text())
    k = next(i for i, g in enumerate(lib["gaits"]) if g["velocity"] == [0.5, 0.0])
    good = Replay(lib, k, 1).run()[0]
    bad = Replay(lib, k, 1, ff_scale=0.0).run()[0]
    assert good["landing_error"] < LANDING
    assert bad["fell"] or bad["landing_error"] > 2 * good["landing_error"] + 0.02 or bad["pelvis_drift"] > 2 * good["pelvis_drift"], bad


def test_cli_prints_the_table_and_refuses_a_template(tmp_path):
    p = subprocess.run([str(MTC), "gait", "replay", str(ROOT / "trajectories/march.json"), "--steps", "2", "--plot", str(tmp_path / "r.png")],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = [l for l in p.stdout.splitlines() if l.startswith("| 0 ") or l.startswith("| 1 ")]
    assert len(rows) == 2 and (tmp_path / "r.png").stat().st_size > 1000
    t = tmp_path / "t.json"
    subprocess.run([str(MTC), "gait", "template", "--terrain", "flat", "-o", str(t)], check=True, capture_output=True)
    p = subprocess.run([str(MTC), "gait", "replay", str(t)], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.startswith("mtc: error: ") and "u" in p.stderr
