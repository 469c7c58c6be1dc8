"""Safety of `mtc run` over real loopback UDP against the real simulator (MuJoCo, in this process, see
robot_loop.py) and the compiled core: a NaN packet is held and three in a row switch to damping;
silence switches to damping within the silence time (10 ms by default); a packet from another address
is ignored and counted; safe torque off on the radio (channel 8) switches to damping.

The controller reports its mode in every command's telemetry (telemetry[0]: 0 damping, 1 stand, 2
march, 3 walk; telemetry[1] why damping; docs/controller.md), which is what the robot sees.
"""
import math
import struct
import time

import numpy as np
import pytest

from mtc_sim import protocol as P

from robot_loop import Loop, corrupt_float, foreign_sender, mode_of, skip_unless_built

DAMPING, STAND = 0, 1
REASON_SILENCE, REASON_BAD_INPUT, REASON_STO = 1, 2, 4  # mtc::controller::DampingReason::index


@pytest.fixture(autouse=True)
def _built():
    skip_unless_built()


def _stand(L, n=400):
    L.run(n)
    assert mode_of(L.commands[-1]) == STAND, "not standing after %d ticks: telemetry %s" % (n, L.commands[-1][2])


def test_nan_packet_is_held_and_three_in_a_row_switch_to_damping(tmp_path):
    nan = corrupt_float(P.OUT_VN_ORIENTATION)  # the IMU quaternion's w
    with Loop(tmp_path, "--timeout-ms", "5000", "--script", "0:stand") as L:
        _stand(L)
        before = L.commands[-1][1]
        L.run(1, corrupt_at={0}, corrupt=nan)  # reply 400 is NaN
        L.run(1)  # commands[401]: the answer to the NaN packet
        held = L.commands[-1]
        assert mode_of(held) == STAND, "one NaN packet left stand: telemetry %s" % (held[2],)
        assert np.all(np.isfinite(held[1]))
        # held: the torques stay those of the last good state (within what one tick changes)
        assert np.abs(held[1] - before).max() < 0.2 * np.abs(before).max() + 1.0
        L.run(3, corrupt_at={0, 1, 2}, corrupt=nan)  # three NaN replies in a row
        L.run(1)
        after = L.commands[-1]
        assert mode_of(L.commands[-3]) == STAND, "two NaN packets already damped: %s" % (L.commands[-3][2],)
        assert mode_of(after) == DAMPING, "three NaN packets in a row did not damp: telemetry %s" % (after[2],)
        assert after[2][1] == REASON_BAD_INPUT
        code, summary, err = L.stop()
    assert code == 0, err
    assert summary["faults"]["nan_field"] >= 4, summary
    assert summary["events"]["held"] >= 1 and summary["events"]["bad_input_damping"] == 1, summary


def _silence_once(tmp_path):
    """One attempt: None when the robot side itself was late by more than the silence time during
    the short warm-up (preemption on a loaded machine: the controller then rightly damps early)."""
    with Loop(tmp_path, "--script", "0:stand") as L:  # the default silence time: 10 ms
        L.run(40)
        if mode_of(L.commands[-1]) != STAND:
            assert L.commands[-1][2][1] == REASON_SILENCE, "not standing: telemetry %s" % (L.commands[-1][2],)
            L.stop()
            return None
        # the controller's answer to the last reply, then the robot goes silent
        assert L.receive() is not None
        t_last = time.monotonic()
        silent = []
        while time.monotonic() - t_last < 0.2:
            tau = L.receive(timeout=0.25)
            if tau is not None:
                silent.append(L.commands[-1])
        code, summary, err = L.stop()
    assert code == 0, err
    if any(c[2][1] == REASON_SILENCE for c in L.commands[:41]) or (silent and silent[0][0] - t_last < 0.005):
        return None  # a silence of the loaded machine before ours: its damping command was queued already
    return t_last, silent, summary


def test_silence_switches_to_damping_within_10_ms(tmp_path):
    for attempt in range(8):
        d = tmp_path / str(attempt)
        d.mkdir()
        r = _silence_once(d)
        if r is not None:
            break
    else:
        pytest.fail("in 8 attempts the robot side was always late by more than 10 ms during a 20 ms warm-up, "
                    "or a command came within 5 ms of the last packet")
    t_last, silent, summary = r
    assert silent, "no command during 200 ms of silence"
    first = silent[0]
    dt_ms = (first[0] - t_last) * 1e3
    assert dt_ms >= 9.0, "damping %.1f ms after the last packet, before the 10 ms silence time" % dt_ms
    assert dt_ms < 100.0, "the first command after silence came %.1f ms after the last packet" % dt_ms
    assert all(mode_of(c) == DAMPING for c in silent), [c[2] for c in silent]
    assert first[2][1] == REASON_SILENCE
    assert summary["events"]["silence"] >= 1, summary
    print("first damping command %.1f ms after the last packet" % dt_ms)


def test_packet_from_another_address_is_ignored_and_counted(tmp_path):
    with Loop(tmp_path, "--timeout-ms", "5000", "--script", "0:stand") as L:
        _stand(L, 200)
        # a well-formed packet from another port claiming the robot lies on its side (a fall if taken)
        spoof = L.packet()
        struct.pack_into("<4f", spoof, P.HEADER_LEN + P.OUT_VN_ORIENTATION, math.cos(0.785), math.sin(0.785), 0.0, 0.0)
        ctrl_port = L.peer[1]
        s = foreign_sender(ctrl_port, spoof)
        L.run(400)
        assert all(mode_of(c) == STAND for c in L.commands[200:]), "a spoofed packet changed the mode"
        s.settimeout(0.05)
        with pytest.raises(OSError):
            s.recv(2048)  # the controller never answers the spoofer
        s.close()
        code, summary, err = L.stop()
    assert code == 0, err
    assert summary["link"]["faults"]["foreign_sender"] == 1, summary
    assert summary["link"]["received"] == 600, summary


def test_safe_torque_off_on_the_radio_switches_to_damping(tmp_path):
    # the simulator engages safe torque off from 0.1 s (radio channel 8 = -1 in the packets)
    with Loop(tmp_path, "--timeout-ms", "5000", "--script", "0:stand", sto_windows=[(0.1, float("inf"))]) as L:
        L.run(400)
        t_sto = int(round(0.1 / 0.0005))
        assert all(mode_of(c) == STAND for c in L.commands[5:t_sto]), "not standing before safe torque off"
        after = L.commands[t_sto + 2:]
        assert all(mode_of(c) == DAMPING for c in after), [c[2] for c in after[:5]]
        assert after[0][2][1] == REASON_STO
        assert not L.sim.applied.any(), "the simulator applied torque with safe torque off engaged"
        code, summary, err = L.stop()
    assert code == 0, err
    assert summary["events"]["safe_torque_off"] > 0, summary
