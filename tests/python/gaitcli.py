"""Helpers for the `mtc gait` tests: paths, running the built binary, reading fixtures."""
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MTC = ROOT / "target" / "release" / "mtc"


def shared():
    p = Path(os.environ.get("MTC_SHARED", ROOT.parent / "shared"))
    return p if p.is_dir() else None


def fixture(rel):
    """A file under ../shared/fixtures/frost, or skip (the fixtures live outside the repository)."""
    s = shared()
    if s is None or not (s / "fixtures" / "frost" / rel).is_file():
        pytest.skip("needs ../shared/fixtures/frost/%s (the real FROST fixtures, not in the repository)" % rel)
    return s / "fixtures" / "frost" / rel


def mtc(*args, check=True):
    if not MTC.is_file():
        pytest.fail("target/release/mtc is not built (scripts/test builds it)")
    r = subprocess.run([str(MTC), *map(str, args)], capture_output=True, text=True, cwd=ROOT)
    if check and r.returncode != 0:
        raise AssertionError("mtc %s failed (%d): %s" % (" ".join(map(str, args)), r.returncode, r.stderr))
    return r


def fails(tmp_path, args, *words):
    """Runs mtc (`{out}` in args becomes tmp_path/out.json) and checks the bad-input contract:
    exit 2, one stderr line `mtc: error: ...` holding every word, no output and no temporary
    file left in tmp_path. Returns the line."""
    out = tmp_path / "out.json"
    args = [str(a).replace("{out}", str(out)) for a in args]
    before = set(tmp_path.iterdir())
    r = mtc(*args, check=False)
    assert r.returncode == 2, (args, r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mtc: error: "), r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not out.exists()
    assert set(tmp_path.iterdir()) == before, "a temporary file was left behind"
    return lines[0]


def bezier(a, s):
    """Value, d/ds and d2/ds2 of a FROST Bezier curve, from the definition (math.comb)."""
    from math import comb

    m = len(a) - 1

    def b(k, j, x):
        return comb(k, j) * x**j * (1 - x) ** (k - j) if 0 <= j <= k else 0.0

    y = sum(a[j] * b(m, j, s) for j in range(m + 1))
    d1 = m * sum((a[j + 1] - a[j]) * b(m - 1, j, s) for j in range(m))
    d2 = m * (m - 1) * sum((a[j + 2] - 2 * a[j + 1] + a[j]) * b(m - 2, j, s) for j in range(m - 1))
    return y, d1, d2
