"""`mtc sim run` as a process manager: Ctrl-C (SIGINT) or SIGTERM stops the simulator and the controller
(no orphans), the logs are still written and the metrics printed on what ran; files of `--log`."""
import os
import signal
import subprocess
import time

import pytest

from simutil import ENV, MTC


def children(pid):
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open("/proc/%s/stat" % d) as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d))
    return out


def alive(pid):
    try:
        with open("/proc/%d/stat" % pid) as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_both_processes_and_still_reports(tmp_path, sig):
    if not os.access(MTC, os.X_OK):
        pytest.fail("%s not built: run cargo build --release" % MTC)
    log = tmp_path / "run.npz"
    p = subprocess.Popen([MTC, "sim", "run", "--scene", "flat", "--duration", "60", "--script", "0:stand",
                          "--log", str(log)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV, text=True)
    try:
        # wait for the first progress line: both processes are running then
        t0 = time.time()
        line = ""
        while "mtc sim run: t = " not in line:
            line = p.stderr.readline()
            assert line or p.poll() is None, "mtc sim run ended early"
            assert time.time() - t0 < 120, "no progress line in 120 s"
        kids = children(p.pid)
        assert len(kids) == 2, "expected the simulator and the controller as children, found %s" % kids
        p.send_signal(sig)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    for k in kids:
        assert not alive(k), "child %d still running after mtc sim run ended" % k
    assert p.returncode == 1, err
    assert "interrupted" in err
    assert "closed loop on flat" in out and "fell: no" in out, out
    assert log.is_file() and (tmp_path / "run.ctrl.mtclog").is_file() and (tmp_path / "run.summary.json").is_file()


def test_bench_tick_replays_a_recorded_log(tmp_path):
    log = tmp_path / "walk.npz"
    p = subprocess.run([MTC, "sim", "run", "--scene", "flat", "--duration", "1", "--script", "0:stand 0.5:walk 0.5,0",
                        "--log", str(log), "--json"], capture_output=True, text=True, env=ENV, timeout=300)
    assert p.returncode == 0, p.stderr
    p = subprocess.run([MTC, "bench", "tick", "--log", str(tmp_path / "walk.ctrl.mtclog"), "--repeat", "2"],
                       capture_output=True, text=True, env=ENV, timeout=300)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.strip().splitlines()
    assert "(2000 ticks" in lines[0], lines[0]
    assert lines[-1].startswith("tick_p99_us: ")
    assert float(lines[-1].split()[-1]) > 0
    p = subprocess.run([MTC, "bench", "tick", "--log", str(log)], capture_output=True, text=True, env=ENV)
    assert p.returncode == 2 and p.stderr.startswith("mtc: error: ") and len(p.stderr.splitlines()) == 1, p.stderr
