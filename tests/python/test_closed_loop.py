"""The closed loop as a user runs it: `mtc sim run` (the simulator in lockstep and `mtc run` as two
processes over loopback UDP, the simulator's defaults: motor envelope, 3 ms delay, encoder
quantization, IMU noise; the robot starts standing), judged on the simulator's ground truth.

Short runs for CI on flat ground: 3 s standing, 4 s in march mode (the weight shift, then stepping),
4 s walking after 2 s of march, the estimator against the ground truth, and PBC tracking on the
gantry; and 9 s of march on the campaign's "+" robot (heavier, weaker motors), 8 s of walk on its "-" robot holding the heading. Bounds are the issue's pass criteria scaled to the shorter runs (stand: drift < 5 cm; march: drift < 0.5 m; walk: speed within 30 % of 0.5 m/s over
the walking ticks, since the ramp takes part of a 4 s window).
"""
import json
import os
import subprocess

import numpy as np
import pytest

from simutil import ENV, MTC


def sim_run(*args, timeout=600):
    if not os.access(MTC, os.X_OK):
        pytest.fail("%s not built: run cargo build --release" % MTC)
    p = subprocess.run([MTC, "sim", "run", "--json", *args], capture_output=True, text=True, env=ENV, timeout=timeout)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout)


@pytest.fixture(scope="module")
def stand():
    return sim_run("--scene", "flat", "--duration", "3", "--script", "0:stand")


@pytest.fixture(scope="module")
def march():
    # 4 s in march mode: the 1.5 s weight shift (walk.shift) and then about 2.5 s of stepping
    return sim_run("--scene", "flat", "--duration", "5", "--script", "0:stand 1:march")


@pytest.fixture(scope="module")
def walk():
    # 4 s in walk mode after 2 s of march (the weight shift and stepping in place), as the campaign row
    return sim_run("--scene", "flat", "--duration", "7", "--script", "0:stand 1:march 3:walk 0.5,0")


def test_stands_3_s_without_falling_or_drifting(stand):
    r = stand
    assert not r["fell"], "fell at %s s" % r["fell_at_s"]
    assert r["drift_m"] < 0.05, r["drift_m"]
    assert r["final_mode"] == "stand", r.get("mode_time_s")
    assert r["mode_time_s"]["stand"] > 2.9
    assert r["min_pelvis_height_m"] > 0.8, r["min_pelvis_height_m"]
    for k in ("distance_m", "fell", "fell_at_s", "mean_speed_mps", "tick_p99_us", "faults", "tracking_rms",
              "toe_torque_jump_nm", "estimator_rms"):
        assert k in r, k
    assert r["tick_p99_us"] > 0
    print("stand 3 s: drift %.4f m, tick p99 %.0f us" % (r["drift_m"], r["tick_p99_us"]))


def test_estimator_pelvis_velocity_while_standing(stand):
    e = stand["estimator_rms"]
    assert e["pelvis_vel"] < 0.05, e


def test_marches_4_s_without_falling(march):
    r = march
    assert r["mode_time_s"]["march"] > 0, "the controller never marched"
    assert not r["fell"], "fell at %s s" % r["fell_at_s"]
    assert r["drift_m"] < 0.5, r["drift_m"]
    assert r["mode_time_s"]["march"] > 3.9, r["mode_time_s"]
    assert r["toe_torque_jump_nm"]["count"] >= 4, "fewer than 4 touchdowns in 4 s of marching"
    assert max(r["tracking_rms"].values()) < 0.2, r["tracking_rms"]
    print("march: drift %.3f m, %d impacts, tracking %s" % (r["drift_m"], r["toe_torque_jump_nm"]["count"],
                                                           r["tracking_rms"]))


def test_walks_4_s_at_half_a_metre_per_second(walk):
    r = walk
    assert r["mode_time_s"]["walk"] > 0, "the controller never walked"
    assert not r["fell"], "fell at %s s" % r["fell_at_s"]
    assert r["mode_time_s"]["walk"] > 2.9, r["mode_time_s"]
    assert abs(r["mean_speed_mps"] - 0.5) < 0.15, (r["mean_speed_mps"], r["commanded_speed_mps"])
    assert r["distance_m"] > 0.8, r["distance_m"]
    print("walk: %.3f m, %.3f m/s vs %.3f" % (r["distance_m"], r["mean_speed_mps"], r["commanded_speed_mps"]))


def test_estimator_against_ground_truth_while_walking(walk):
    assert walk["mode_time_s"]["walk"] > 0, "the controller never walked"
    e = walk["estimator_rms"]
    assert e["pelvis_vel"] < 0.1, e  # aim 0.05 m/s (issue 13)
    assert e["theta_c"] < 0.05, e
    assert e["L_y"] < 3.0, e  # N m s; m H v is about 14 at 0.5 m/s
    print("estimator RMS while walking: %s" % e)


def test_marches_on_a_heavier_weaker_robot():
    # The "+" perturbation of the campaign (mass 1.1, springs 0.8, friction 0.8, motors 0.9, IMU tilt
    # 1 deg), seed 2: without the strength estimate (walk.strength 0) this march fell at 7.7 s.
    r = sim_run("--scene", "flat", "--duration", "10", "--script", "0:stand 1:march", "--seed", "2",
                "--perturb=mass=1.1,springs=0.8,friction=0.8,torque=0.9,imu_tilt_deg=1")
    assert r["mode_time_s"]["march"] > 8.9, r["mode_time_s"]
    assert not r["fell"], "fell at %s s" % r["fell_at_s"]
    assert r["drift_m"] < 0.5, r["drift_m"]
    print("perturbed march 9 s: drift %.3f m" % r["drift_m"])


def test_walk_holds_its_heading(tmp_path):
    # The "-" perturbation of the campaign (mass 0.9, springs 1.2, friction 1.2, motors 1.1, IMU tilt
    # -1 deg), seed 0, 8 s of walking. The true pelvis yaw (the simulator's log) over the last 3 s is
    # within 0.1 rad of the yaw at the march's entry (1 s, the yaw hold's reference), and within 0.2 rad
    # all along: with the swing hip-yaw correction of the same sign on both legs (the left hip yaw turns
    # its foot against the angle) it had drifted -0.35 rad by 8.5 s.
    log = tmp_path / "run.npz"
    r = sim_run("--scene", "flat", "--duration", "11", "--script", "0:stand 1:march 3:walk 0.5,0", "--seed", "0",
                "--perturb=mass=0.9,springs=1.2,friction=1.2,torque=1.1,imu_tilt_deg=-1", "--log", str(log))
    assert not r["fell"], "fell at %s s" % r["fell_at_s"]
    d = np.load(log)
    w, x, y, z = d["pelvis_quat"].T
    yaw = np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    t = d["t"]
    y0 = yaw[np.searchsorted(t, 1.0)]
    late = np.abs(yaw[t >= 8.0] - y0).max()
    walking = np.abs(yaw[t >= 3.0] - y0).max()
    assert late < 0.1, "pelvis yaw %.3f rad off its entry yaw after 5 s of walking" % late
    assert walking < 0.2, "pelvis yaw %.3f rad off its entry yaw while walking" % walking
    print("heading: max |yaw - yaw(1 s)| %.3f rad over the walk, %.3f over its last 3 s" % (walking, late))
    # walk.yaw_friction: the stance hip yaw's torque within 0.3 F_z l (l, the foot's half length plus
    # its radius, below 0.12 m), away from the 20 ms torque blend after each touchdown
    from mtc_sim.closed_loop import load_ctrl
    c = load_ctrl(str(log.with_suffix(".ctrl.mtclog")))
    st = c["stance"].astype(int)
    change = np.r_[0, np.flatnonzero(np.diff(st) != 0) + 1]
    since = c["t"] - c["t"][change[np.searchsorted(change, np.arange(len(st)), side="right") - 1]]
    walk = (c["mode"] == 3) & (since > 0.03)
    assert walk.sum() > 10000, walk.sum()
    rows = np.flatnonzero(walk)
    tau_yaw = c["tau"][rows, 5 * st[rows] + 1]
    fz = np.where(st[rows] == 0, c["est.contact_force.left"][rows], c["est.contact_force.right"][rows])
    over = np.abs(tau_yaw) - (0.3 * np.maximum(fz, 0.0) * 0.12 + 1e-6)
    assert over.max() <= 0.0, "stance hip yaw %.2f N m over its friction bound" % over.max()


def test_pbc_tracks_the_swing_outputs_on_the_gantry():
    r = sim_run("--scene", "flat", "--gantry", "--duration", "3", "--script", "0:stand 0.5:march")
    assert r["mode_time_s"]["march"] > 0, "the controller never marched"
    tr = r["tracking_rms"]
    assert tr, "no march ticks"
    for k in ("p_st_sw_x", "p_st_sw_y", "p_st_sw_z"):
        assert tr[k] < 0.03, tr  # m
    assert tr["swing_toe_pitch"] < 0.1, tr  # rad
    print("gantry tracking RMS: %s" % tr)


def test_bad_input_is_one_error_line():
    p = subprocess.run([MTC, "sim", "run", "--duration", "-1"], capture_output=True, text=True, env=ENV)
    assert p.returncode == 2
    assert p.stderr.strip().startswith("mtc: error: ") and len(p.stderr.strip().splitlines()) == 1, p.stderr
    p = subprocess.run([MTC, "sim", "run", "--scene", "nowhere", "--duration", "1"], capture_output=True, text=True,
                       env=ENV)
    assert p.returncode == 2, p.stderr
    assert "nowhere" in p.stderr
