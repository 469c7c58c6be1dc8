"""Every `mtc ...` line in the code blocks of README.md, sim/README.md and docs/*.md, and in the
`--help` examples of the gait, footplace, sim and bench commands, runs as written, exits 0 and
prints what its documentation says (`check_output`: the JSON keys, a value range, the headline last
line, the file it writes); a documented command without such a check fails the test (a README
whose examples do not work is a bug).

The lines run in order in a temporary folder, so files they write land there: `/tmp/` becomes the
temporary folder, repository paths (`docs/examples/...`, `trajectories/...`) and `../shared` are made
absolute. `mtc sim serve` is started on a free port (`--bind 127.0.0.1:0` added: the default 25000 may
be taken on a shared machine), stopped with SIGINT once it serves, and must exit 0 (its `--log` is then
read by the `metrics` line). Lines that read `../shared/fixtures` skip with a message when it is absent,
and so do the lines that read their outputs."""
import glob
import json
import math
import os
import re
import shlex
import signal
import subprocess
import time

import pytest

from gaitcli import MTC, ROOT, shared

DOCS = ["README.md", "sim/README.md"] + sorted(os.path.relpath(p, ROOT) for p in glob.glob(str(ROOT / "docs" / "*.md")))


def doc_commands():
    """(doc, line) for every `mtc ...` line of a fenced code block, comments dropped, first occurrence."""
    seen, out = set(), []
    for doc in DOCS:
        text = (ROOT / doc).read_text()
        for block in re.findall(r"```[a-z]*\n(.*?)```", text, re.S):
            for line in block.splitlines():
                cmd = line.split(" #")[0].strip()
                if cmd.startswith("mtc ") and cmd not in seen:
                    seen.add(cmd)
                    out.append((doc, cmd))
    return out


#: `--help` examples of these subcommands run too (issues 2, 3, 4, 5, 6; `gen`, `model check` and the
#: gait design commands are slow or write into the repository).
HELP = [["gait", "import"], ["gait", "merge"], ["gait", "show"], ["gait", "fit"], ["gait", "eval"], ["gait", "plot"], ["footplace"],
        ["bench", "footplace"], ["bench", "sim"], ["sim", "serve"], ["sim", "scenes"], ["sim", "metrics"],
        ["sim", "drop"], ["mpc", "solve"], ["bench", "mpc"], ["model", "show"], ["sim", "run"], ["bench", "tick"]]


def help_commands():
    """(`mtc SUB --help`, line) for every `mtc ...` line after `Example` in the help of HELP."""
    out = []
    for sub in HELP:
        text = subprocess.run([str(MTC), *sub, "--help"], capture_output=True, text=True).stdout
        ex = text[text.find("Example"):] if "Example" in text else ""
        out += [("mtc %s --help" % " ".join(sub), l.split(" #")[0].strip()) for l in ex.splitlines()
                if l.startswith("  mtc ")]
    return out


def test_the_docs_show_commands():
    cmds = [c for _, c in doc_commands()]
    assert len(cmds) >= 15, cmds
    for sub in ("gait import", "gait show", "gait eval", "gait fit", "gait plot", "footplace", "bench footplace",
                "sim serve", "sim metrics", "sim drop", "sim scenes", "bench sim"):
        assert any(c.startswith("mtc " + sub) for c in cmds), sub


def _args(cmd, tmp):
    sh = shared()
    args = []
    for tok in shlex.split(cmd)[1:]:
        if tok.startswith("../shared/"):
            tok = str(sh / tok[len("../shared/"):]) if sh else tok
        elif tok.startswith("/tmp/"):
            tok = str(tmp / tok[len("/tmp/"):])
        elif "/" in tok and (ROOT / tok).exists():
            tok = str(ROOT / tok)
        args.append(tok)
    return args


def _serve(args, tmp):
    p = subprocess.Popen([str(MTC), *args, "--bind", "127.0.0.1:0"], cwd=tmp, stderr=subprocess.PIPE, text=True)
    try:
        line = p.stderr.readline()
        assert "serving" in line, line + p.stderr.read()
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        rest = p.communicate(timeout=60)[1]
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, line + rest


def _opt(args, flag, default=None):
    return args[args.index(flag) + 1] if flag in args else default


def _last(out, key):
    """The number of the headline last line `key: X`."""
    lines = out.strip().splitlines()
    assert lines and lines[-1].startswith(key + ": "), "last line is not `%s: X`: %r" % (key, lines[-1:] )
    return float(lines[-1].split(": ", 1)[1])


def _file(args, tmp, flag):
    f = _opt(args, flag)
    return f if os.path.isabs(f) else str(tmp / f)


def _png(path):
    with open(path, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n", "%s is not a PNG" % path


def _gait_file(path):
    lib = json.loads(open(path).read())
    assert lib["format"] == "mtc-gait/1" and lib["gaits"], path
    return lib


def _finite(*xs):
    return all(isinstance(x, (int, float)) and math.isfinite(x) for x in xs)


def check_output(args, out, err, tmp):
    """What the documentation promises each command prints or writes. Returns False when no
    rule covers the command (the caller fails on that)."""
    sub = " ".join(a for a in args[:2] if not a.startswith("-"))
    js = "--json" in args
    if sub in ("gait import", "gait fit", "gait template"):
        f = _file(args, tmp, "-o")
        _gait_file(f)
        assert os.path.basename(f) in err, "the progress line names the file written: %s" % err
    elif sub == "gait merge":
        inputs = [a for a in args[2:] if a.endswith(".json") and a != _opt(args, "-o")]
        merged = _gait_file(_file(args, tmp, "-o"))
        assert len(merged["gaits"]) == sum(len(_gait_file(f)["gaits"]) for f in inputs), "one gait per input gait"
    elif sub == "gait regenerate-all":
        d = _file(args, tmp, "--dir")
        libs = sorted(glob.glob(os.path.join(d, "*.json")))
        if "--coarse" in args:  # two flat solves, one library
            assert [os.path.basename(f) for f in libs] == ["flat.json"], libs
            assert re.search(r"regenerated 2 solves over \d+ processes in [\d.]+ s \(0 failed", out), out[-300:]
        else:
            assert len(libs) == 8, libs  # the shipped set: march, flat, four inclines, two stairs
        for f in libs:
            _gait_file(f)
    elif sub == "gait optimize":
        lib = _gait_file(_file(args, tmp, "-o"))
        last = out.strip().splitlines()[-1]
        assert last.startswith("solved: violation=") and float(last.split()[1].split("=")[1]) <= 1e-6, last
        if _opt(args, "--lateral") not in (None, "0"):
            assert len(lib["gaits"]) == 2 and [a["name"] for a in lib["grid"]["axes"]] == ["vx", "vy"]
    elif sub == "gait stats" and js:
        rows = json.loads(out)
        assert rows and all({"pelvis_height", "stance_knee_robot", "peak_speed_ratio", "peak_torque_ratio", "stance_toe_torque",
                             "swing_clearance", "step_length", "step_width", "com_height", "cost_of_transport"} <= set(r) for r in rows)
    elif sub == "gait stats":
        assert "| v (m/s) | pelvis h (m) | stance knee, robot (rad) |" in out, out[:300]
        assert len([l for l in out.splitlines() if l.startswith("| ") and not l.startswith("| v")]) >= 1
    elif sub == "gait replay":
        assert re.search(r"^\| 0 \| right \| [\d.]+ \| [\d.]+ \|", out, re.M), out[-500:]
        if "--plot" in args:
            _png(_file(args, tmp, "--plot"))
    elif sub == "gait show" and js:
        assert json.loads(out)["format"] == "mtc-gait/1"
    elif sub == "gait show":
        for key in ("terrain", "step time", "degree", "outputs", "gaits"):
            assert "  %s" % key in out, key
        k = _opt(args, "--gait")
        assert k is None or ("gait [%s]" % k) in out, out[:500]
    elif sub == "gait eval":
        d = json.loads(out)
        assert d["phase"] == float(_opt(args, "--phase")) and d["stance"] == _opt(args, "--stance", "right")
        assert d["outputs"] and all(set(o) == {"name", "value", "d1", "d2"} and _finite(o["value"], o["d1"], o["d2"]) for o in d["outputs"])
    elif sub == "gait plot":
        _png(_file(args, tmp, "-o"))
    elif sub == "gen":
        assert re.fullmatch(r"generated/ is up to date \(\d+ files\)", out.strip().splitlines()[-1]), out[-300:]
    elif sub == "mpc solve" and js:
        d = json.loads(out)
        assert d["status"] == "optimal" and d["solver"] in ("riccati", "reference"), (d["status"], d["solver"])
        assert d["terrain"] == _opt(args, "--terrain") and len(d["tau"]) == d["qp"]["N"] == 50
        lo, hi = float(_opt(args, "--u-min", d["qp"]["u_min"])), float(_opt(args, "--u-max", d["qp"]["u_max"]))
        assert all(lo - 1e-6 <= t <= hi + 1e-6 for t in d["tau"]), "tau outside [u_min, u_max]"
        assert len(d["x"]) == 51 and set(d["qp"]) >= {"stages", "impact", "x_des", "standard"}
    elif sub == "mpc solve":
        first = out.splitlines()[0]
        assert re.fullmatch(r"terrain %s solver (riccati|reference) status optimal solve_us [\d.]+" % _opt(args, "--terrain"), first), first
        assert re.search(r"tau\[0\] -?[\d.]+ N m", out), out
    elif sub == "bench mpc":
        assert _last(out, "speedup") > 1.0
        assert "warm-started" in out and "not optimal: reference 0, riccati 0" in out, out
    elif sub == "model show":
        assert out.startswith("Cassie control model: 20 coordinates, 10 motors"), out[:200]
    elif sub == "model check":
        assert _last(out, "max_rel_error") <= 1e-6
    elif sub == "footplace" and "--ranges" in args:
        d = json.loads(out)
        assert [a["name"] for a in d["axes"]] == ["y", "ydot", "time_left"] and all(a["min"] < a["max"] for a in d["axes"])
        assert d["terrain"] == _opt(args, "--terrain") and d["step_width"] > 0
    elif sub == "footplace" and "--plot" in args:
        _png(_file(args, tmp, "--plot"))
    elif sub == "footplace":
        d = json.loads(out)
        assert set(d) == {"y_des", "L_pred", "L_des", "clamped"} and _finite(d["y_des"], d["L_pred"], d["L_des"])
        side = -1.0 if _opt(args, "--stance") == "left" else 1.0
        assert 0.02 < side * d["y_des"] < 0.8, "placement on the swing side, within a leg's reach: %s" % d
    elif sub == "bench footplace":
        assert _last(out, "lut_ns") > 0
    elif sub == "bench sim":
        assert _last(out, "realtime_factor") > 0
        assert "lost replies: 0" in out, out
        assert re.search(r"step / mj_step: [\d.]+", out) and re.search(r"cpu_us_per_step .*: [\d.]+", out), out
    elif sub == "sim scenes":
        names = list(json.loads(out)) if js else [l.split()[0] for l in out.splitlines() if l and not l[0].isspace()]
        assert {"flat", "stairs-hw"} <= set(names), names
    elif sub == "sim drop" and js:
        d = json.loads(out)
        assert d["scene"] == _opt(args, "--scene") and _finite(d["pelvis_z_min"]) and d["loop_closure_violation_max"] < 1e-2
    elif sub == "sim drop":
        assert out.strip().splitlines()[-1] == "stable: yes", out[-300:]
        if "--plot" in args:
            _png(_file(args, tmp, "--plot"))
    elif sub == "sim run" and js:
        d = json.loads(out)
        for k in ("distance_m", "fell", "fell_at_s", "mean_speed_mps", "tick_p99_us", "faults", "tracking_rms",
                  "toe_torque_jump_nm", "estimator_rms"):
            assert k in d, k
        assert abs(d["duration_s"] - float(_opt(args, "--duration", 10))) < 0.01 and _finite(d["distance_m"], d["drift_m"])
        assert d["tick_p99_us"] > 0 and d["faults"]["link"]["lost"] == 0, d["faults"]
    elif sub == "sim run":
        assert out.startswith("closed loop on %s" % _opt(args, "--scene", "flat")), out[:300]
        for key in ("distance", "fell:", "mean speed", "tracking RMS", "toe torque p99", "tick p50", "estimator RMS"):
            assert key in out, key
    elif sub == "bench tick":
        assert _last(out, "tick_p99_us") > 0
    elif sub == "sim metrics":
        d = json.loads(out)
        assert d["steps"] > 0 and d["duration"] > 0 and _finite(d["distance"], d["min_pelvis_height"])
    else:
        return False
    return True


def test_every_doc_command_runs(tmp_path):
    if not MTC.is_file():
        pytest.fail("target/release/mtc is not built (scripts/test builds it)")
    missing, skipped = set(), []
    seen = set()
    for doc, cmd in doc_commands() + help_commands():
        if cmd in seen:
            continue
        seen.add(cmd)
        args = _args(cmd, tmp_path)
        needs = [a for a in args if a.startswith("../shared/") or a in missing]
        if needs:
            skipped.append(cmd)
            if "-o" in args:
                missing.add(args[args.index("-o") + 1])
            continue
        if args[:2] == ["sim", "serve"]:
            _serve(args, tmp_path)
            continue
        r = subprocess.run([str(MTC), *args], cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, "%s: `%s` failed (%d): %s" % (doc, cmd, r.returncode, r.stderr.strip()[-500:])
        try:
            covered = check_output(args, r.stdout, r.stderr, tmp_path)
        except (AssertionError, KeyError, ValueError, IndexError) as e:
            raise AssertionError("%s: `%s` printed what its documentation does not promise: %r\n%s" % (doc, cmd, e, r.stdout[-800:]))
        assert covered, "%s: `%s`: no output check for this command (add one to check_output)" % (doc, cmd)
        for a in args:  # every output a command names exists afterwards
            if a.endswith((".png", ".json", ".npz")) and not a.startswith(str(ROOT)):
                assert os.path.exists(a if os.path.isabs(a) else tmp_path / a), "%s: `%s` did not write %s" % (doc, cmd, a)
    if skipped:
        pytest.skip("needs ../shared/fixtures (the real FROST fixtures): did not run %s" % "; ".join(skipped))
