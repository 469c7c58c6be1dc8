"""scripts/mutants stays working (it is not run by scripts/test: a full run takes hours): its --list
mode names every module, and its token-level Python mutator, on a toy module with a weak test,
kills what the test checks, reports the survivor it cannot see and restores the file."""
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "mutants"

TOY = '''def clamp01(x):
    return max(0.0, min(1.0, x))


def before(a, b):
    return a < b
'''

TOY_TEST = '''from toy import before, clamp01


def test_clamp01():
    assert clamp01(-0.5) == 0.0 and clamp01(0.25) == 0.25 and clamp01(3.0) == 1.0


def test_before():
    assert before(1, 2) and not before(3, 2)  # never a == b: `<` -> `<=` survives
'''


def run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, str(SCRIPT), *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_list_mode_names_the_modules_and_counts_the_python_mutants():
    r = run("--list", "--python-only")
    assert r.returncode == 0, r.stderr
    for name in ("robot_io", "wire", "impact_py", "alip_py"):
        line = next(l for l in r.stdout.splitlines() if l.startswith(name + ":"))
        assert int(line.split()[1]) > 5, line
    assert r.stdout.strip().splitlines()[-1].startswith("total: ")
    bad = run("--module", "no_such_module")
    assert bad.returncode == 2 and "unknown module" in bad.stderr


def test_token_mutator_on_a_toy_module(tmp_path):
    (tmp_path / "toy.py").write_text(TOY)
    (tmp_path / "test_toy.py").write_text(TOY_TEST)
    r = run("--out", str(tmp_path / "out"), "--py-target", str(tmp_path / "toy.py"), "--py-tests", "test_toy.py", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.strip().splitlines()
    survivors = [l for l in lines if l.startswith("SURVIVOR")]
    # the weak test cannot tell < from <=; everything else it sees: both clamps dropped, the
    # comparison flipped the other way is fine too (it is `<` -> `<=` only), constants moved
    assert survivors == ["SURVIVOR toy.py: before: `return a < b`: replace < with <="], survivors
    assert any("drop the clamp max" in l for l in lines) is False  # killed mutants are not printed
    score = float(lines[-1].removeprefix("mutation_score: "))
    killed = next(l for l in lines if l.startswith("toy "))
    n_killed = int(killed.split("killed")[1].split()[0])
    assert n_killed >= 6 and abs(score - n_killed / (n_killed + 1)) < 1e-3, (killed, score)
    assert (tmp_path / "toy.py").read_text() == TOY, "the mutated file is restored"
    # --iterate runs only what the last run did not kill, and counts the rest as killed
    again = run("--out", str(tmp_path / "out"), "--iterate", "--py-target", str(tmp_path / "toy.py"), "--py-tests", "test_toy.py",
                cwd=tmp_path)
    assert again.returncode == 0, again.stdout + again.stderr
    assert "toy: toy.py, 1 mutants" in again.stdout, again.stdout
    assert again.stdout.strip().splitlines()[-1] == lines[-1]
