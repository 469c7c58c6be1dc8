"""Every `mtc ...` line in the code blocks of README.md, sim/README.md and docs/*.md, and in the
`--help` examples of the gait, footplace, sim and bench commands, runs as written and exits 0 (a
README whose examples do not work is a bug).

The lines run in order in a temporary folder, so files they write land there: `/tmp/` becomes the
temporary folder, repository paths (`docs/examples/...`, `trajectories/...`) and `../shared` are made
absolute. `mtc sim serve` is started on a free port (`--bind 127.0.0.1:0` added: the default 25000 may
be taken on a shared machine), stopped with SIGINT once it serves, and must exit 0 (its `--log` is then
read by the `metrics` line). Lines that read `../shared/fixtures` skip with a message when it is absent,
and so do the lines that read their outputs."""
import glob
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
        ["sim", "drop"], ["mpc", "solve"], ["bench", "mpc"], ["model", "show"]]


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
        for a in args:  # every output a command names exists afterwards
            if a.endswith((".png", ".json", ".npz")) and not a.startswith(str(ROOT)):
                assert os.path.exists(a if os.path.isabs(a) else tmp_path / a), "%s: `%s` did not write %s" % (doc, cmd, a)
    if skipped:
        pytest.skip("needs ../shared/fixtures (the real FROST fixtures): did not run %s" % "; ".join(skipped))
