"""The closed-loop metrics (sim/mtc_sim/closed_loop.py) on logs whose answers are known by
construction, and the ground truth of L / theta_c on the real simulator's log (the robot-only
kinematics must reproduce the simulator's own CoM and CoM velocity, row by row)."""
import numpy as np
import pytest

from mtc_sim import closed_loop as CL
from mtc_sim.sim import Options, Sim

from simutil import MODEL


def test_script_items_and_velocities():
    assert CL.parse_script("0:stand 2:march 4:walk 0.5,0.1 25:stand") == [
        (0.0, "stand", [0.0, 0.0]), (2.0, "march", [0.0, 0.0]), (4.0, "walk", [0.5, 0.1]), (25.0, "stand", [0.0, 0.0])]
    assert CL.parse_script("0:walk:0.3", None) == [(0.0, "walk", [0.3, 0.0])]
    assert CL.parse_script("1:walk", "0.7,-0.1") == [(1.0, "walk", [0.7, -0.1])]
    with pytest.raises(ValueError):
        CL.parse_script("x:stand")


def synthetic(n=4000, dt=0.0005):
    """1 s standing then 1 s walking at 0.4 m/s along x; the controller's log 'tracks' with a constant
    error of 0.1 on every output in walk and estimates vx 0.05 too high."""
    t = np.arange(n) * dt
    walk = t >= 1.0
    vx = np.where(walk, 0.4, 0.0)
    x = np.cumsum(vx) * dt
    truth = dict(t=t, dt=np.array(dt), pelvis_pos=np.c_[x, np.zeros(n), np.full(n, 0.98)], ground_z=np.zeros(n),
                 body_contact=np.zeros(n, bool), foot_contact=np.ones((n, 2), bool), torque=np.zeros((n, 10)),
                 pelvis_vel=np.c_[vx, np.zeros(n), np.zeros(n)])
    ctrl = dict(t=t + dt, input_ok=np.ones(n), mode=np.where(walk, 3.0, 1.0), stance=np.zeros(n),
                y=np.where(walk[:, None], 0.1, 0.0) + np.zeros((n, 9)), y_d=np.zeros((n, 9)),
                velocity=np.c_[np.where(walk, 0.5, 0.0), np.zeros(n)], tick_us=np.linspace(10, 110, n),
                est_pelvis_vel=np.c_[vx + 0.05, np.zeros(n), np.zeros(n)])
    ctrl["est_pelvis_vel"][:500, 0] += 1.0  # a start-up transient over the first 0.25 s
    return truth, ctrl


def test_metrics_of_a_synthetic_run():
    truth, ctrl = synthetic()
    r = CL.compute(truth, ctrl, None, script="0:stand 1:walk 0.5,0", reduced=False)
    assert r["fell"] is False and r["fell_at_s"] is None
    assert r["distance_m"] == pytest.approx(0.4, abs=1e-3)
    assert r["mean_speed_mps"] == pytest.approx(0.4) and r["commanded_speed_mps"] == pytest.approx(0.5)
    assert r["speed_window_s"] == pytest.approx(1.0, abs=1e-3)
    assert r["mode_time_s"]["walk"] == pytest.approx(1.0, abs=1e-3) and r["final_mode"] == "walk"
    assert all(v == pytest.approx(0.1) for v in r["tracking_rms"].values()) and len(r["tracking_rms"]) == 9
    assert r["estimator_rms"]["pelvis_vel_x"] == pytest.approx(0.05) and r["estimator_rms"]["pelvis_vel_y"] == 0
    assert r["estimator_rms"]["pelvis_vel_from_start"] > 0.3  # the start-up is reported apart
    assert r["tick_p99_us"] == pytest.approx(109.0, abs=0.1)
    seg = r["segments"]
    assert [s["mode"] for s in seg] == ["stand", "walk"] and seg[1]["true_velocity"][0] == pytest.approx(0.4)
    assert seg[1]["error"] == pytest.approx(0.1)


def test_a_fall_is_reported_with_its_time():
    truth, ctrl = synthetic()
    truth["pelvis_pos"][3000:, 2] = 0.3  # below the fall height from 1.5 s
    r = CL.compute(truth, ctrl, None, reduced=False)
    assert r["fell"] and r["fell_at_s"] == pytest.approx(1.5)


def test_true_com_of_the_robot_model_matches_the_simulator(tmp_path):
    # the unpowered robot dropped from 5 cm: everything moves
    sim = Sim(Options(scene="flat", model=MODEL, clearance=0.05), str(tmp_path / "gt.npz"))
    for _ in range(400):
        sim.step(np.zeros(10))
    sim.close()
    z = np.load(tmp_path / "gt.npz")
    truth = {k: z[k] for k in z.files}
    kin = CL.Kinematics(truth["qpos_names"])
    for k in (0, 150, 399):
        feet, c, v, _ = kin.at(truth["qpos"][k], truth["qvel"][k])
        assert np.allclose(c, truth["com_pos"][k], atol=1e-9), (k, c, truth["com_pos"][k])
        assert np.allclose(v, truth["com_vel"][k], atol=1e-9), (k, v, truth["com_vel"][k])
        assert np.all(np.abs(feet[:, 2] - truth["pelvis_pos"][k, 2]) > 0.5)  # the feet are a leg below the pelvis
    rows = np.array([0, 399])
    red = CL.true_reduced(truth, rows, np.array([0, 1]))
    feet, c, _, _ = kin.at(truth["qpos"][0], truth["qvel"][0])
    assert red[0, 2] == pytest.approx(np.arctan2(c[0] - feet[0, 0], c[2] - feet[0, 2]))
    assert np.abs(red[0, :2]).max() < 1e-9  # at rest at release: no angular momentum
    assert np.abs(red[1, :2]).max() > 1e-4  # moving after 0.2 s
