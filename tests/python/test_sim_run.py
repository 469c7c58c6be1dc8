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
