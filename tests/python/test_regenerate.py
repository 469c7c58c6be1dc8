"""`mtc gait regenerate-all` is deterministic and shows its progress: two runs of its coarse set
(two flat solves, the second warm-started from the first, two processes) write byte-identical
libraries, and stderr carries a progress bar with the ETA and each solve's constraint violation.
About 1-2 min (two solves, twice)."""
import json
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MTC = ROOT / "target" / "release" / "mtc"
pytest.importorskip("mtc_codegen.model.cassie")


def test_coarse_regeneration_is_byte_identical_and_reports_progress(tmp_path):
    outs = []
    for run in ("a", "b"):
        d = tmp_path / run
        p = subprocess.run([str(MTC), "gait", "regenerate-all", "--coarse", "--dir", str(d)], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr[-2000:]
        bars = [l for l in p.stderr.splitlines() if l.startswith("[")]
        assert len(bars) == 2, p.stderr[-2000:]
        for l in bars:
            assert re.search(r"ETA +\d+ s", l) and re.search(r"violation=\d\.\d+e-0[6-9]", l), l
        assert "regenerated 2 solves over 2 processes" in p.stdout
        outs.append((d / "flat.json").read_bytes())
    assert outs[0] == outs[1]
    lib = json.loads(outs[0])
    assert lib["grid"]["axes"] == [{"name": "vx", "values": [0.25, 0.5]}, {"name": "vy", "values": [0.0]}]
    assert "(warm start: flat:0.5,0)" in lib["provenance"]["source"]
