"""`mtc gait show` as text: zeros print without a sign, and a reader that stops early (`| head`)
is not an error. Uses the in-repo trajectories/flat.json, edited in a tmp dir."""
import json
import subprocess

from gaitcli import MTC, ROOT, mtc


def test_signed_zeros_print_as_zero(tmp_path):
    lib = json.loads((ROOT / "trajectories" / "flat.json").read_text())
    row = lib["gaits"][0]["left"]["coefficients"][0]
    row[0], row[1], row[2] = -0.0, -1e-9, -0.25
    f = tmp_path / "z.json"
    f.write_text(json.dumps(lib))
    out = mtc("gait", "show", f, "--gait", "0").stdout
    name = lib["gaits"][0]["left"]["outputs"][0]
    left = out[out.index("left stance"):]
    cells = next(l for l in left.splitlines() if l.split() and l.split()[0] == name).split()[1:]
    assert cells[:3] == ["0.00000", "0.00000", "-0.25000"], cells
    assert "-0.00000" not in out


def test_closed_pipe_is_quiet(tmp_path):
    lib = json.loads((ROOT / "trajectories" / "flat.json").read_text())
    g = lib["gaits"][0]
    g.pop("orbit", None)
    n = 400  # a few hundred kB of tables: more than a pipe buffer holds
    lib["grid"]["axes"] = [{"name": "vx", "values": [0.01 * k for k in range(n)]}]
    lib["gaits"] = [dict(g, velocity=[0.01 * k]) for k in range(n)]
    f = tmp_path / "big.json"
    f.write_text(json.dumps(lib))
    p = subprocess.Popen([str(MTC), "gait", "show", str(f), "--all"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.readline()
    p.stdout.close()  # like `| head -1`
    err = p.stderr.read().decode()
    assert p.wait(timeout=30) == 0, err
    assert "panicked" not in err and err == "", err


def test_odd_provenance_text_does_not_crash_show(tmp_path):
    lib = json.loads((ROOT / "trajectories" / "flat.json").read_text())
    lib["provenance"]["sha256"] = "a" + "\u00e9" * 20  # multi-byte characters across the 16-character cut
    f = tmp_path / "odd.json"
    f.write_text(json.dumps(lib))
    r = mtc("gait", "show", f, check=False)
    # provenance text is free-form: accepted, shown cut at 16 characters (not bytes)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert "sha256 a" + "\u00e9" * 15 + "," in r.stdout
