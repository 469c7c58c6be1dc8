"""Scenes: every one builds with the real robot, is deterministic for a seed, has the documented geometry,
and a short passive drop on it is stable. Also the perturbations that change the model."""
import math
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from mtc_sim import drop, model, scenes
from mtc_sim import wire
from mtc_sim.sim import Options, Push, Sim
from biped_fixture import write_biped
from simutil import ENV, MODEL

PAPER_SCENES = ["flat", "incline-4", "incline-8", "incline-15", "incline-20", "wet-slope-22", "stairs-hw",
                "stairs-20x25", "sand", "gravel", "rocks", "playground", "walkway", "treadmill-incline"]
RANDOM_SCENES = ["wet-slope-22", "sand", "gravel", "rocks", "playground"]


def test_scene_list_is_the_papers():
    assert list(scenes.SCENES) == PAPER_SCENES
    out = subprocess.run([sys.executable, "-m", "mtc_sim", "scenes"], capture_output=True, text=True, env=ENV)
    assert out.returncode == 0
    listed = [l.split()[0] for l in out.stdout.splitlines() if l and not l.startswith(" ")]
    assert listed == PAPER_SCENES


def ray_z(m, d, x, y=0.0):
    """Terrain height at (x, y) by a ray from above (terrain geom group only)."""
    groups = np.zeros(6, np.uint8)
    groups[scenes.TERRAIN_GROUP] = 1
    gid = np.zeros(1, np.int32)
    dist = mujoco.mj_ray(m, d, np.array([x, y, 5.0]), np.array([0, 0, -1.0]), groups, 1, -1, gid)
    return 5.0 - dist


def built(name, seed=0, **kw):
    m, rob = model.build(MODEL, name, seed, **kw)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d, rob


@pytest.mark.parametrize("deg", [4, 8, 15, 20])
def test_incline_angle(deg):
    m, d, _ = built("incline-%d" % deg)
    assert ray_z(m, d, 0.5) == pytest.approx(0.0, abs=1e-6)
    slope = (ray_z(m, d, 3.0) - ray_z(m, d, 2.0)) / 1.0
    assert math.degrees(math.atan(slope)) == pytest.approx(deg, abs=0.01)


@pytest.mark.parametrize("name,rise,run", [("stairs-hw", 0.0635, 0.305), ("stairs-20x25", 0.20, 0.25)])
def test_stairs_geometry(name, rise, run):
    m, d, _ = built(name)
    heights = [ray_z(m, d, 1.0 + (k + 0.5) * run) for k in range(5)]
    assert heights == pytest.approx([rise * (k + 1) for k in range(5)], abs=1e-6)
    assert ray_z(m, d, 0.5) == pytest.approx(0.0, abs=1e-6)
    assert ray_z(m, d, 1.0 + 5 * run + 1.0) == pytest.approx(5 * rise, abs=1e-6)  # landing


def test_wet_slope_is_steep_slippery_uneven():
    m, d, _ = built("wet-slope-22")
    xs = np.linspace(2.0, 8.0, 61)
    z = np.array([ray_z(m, d, x, 0.3) for x in xs])
    fit = np.polyfit(xs, z, 1)
    assert math.degrees(math.atan(fit[0])) == pytest.approx(22.0, abs=1.0)
    assert 0.003 < np.std(z - np.polyval(fit, xs)) < 0.05  # bumps of centimetres
    g = m.geom("terrain_wet_slope").id
    assert m.geom_friction[g, 0] < 0.5 and m.geom_priority[g] > 0  # terrain decides the contact friction


def test_belts_move():
    m, d, _ = built("walkway")
    assert m.geom_surfacevel[m.geom("terrain_belt").id][0] == pytest.approx(0.5)
    m, d, _ = built("treadmill-incline")
    assert m.geom_surfacevel[m.geom("terrain_belt").id][0] == pytest.approx(-0.5)
    assert (ray_z(m, d, 1.0) - ray_z(m, d, 0.0)) == pytest.approx(math.tan(math.radians(8)), abs=1e-3)


def hold(s, kp=400.0, kd=8.0):
    """Joint-side torques that keep the motors at the stand keyframe (its ctrl: the holding torques, plus PD)."""
    k = mujoco.mj_name2id(s.m, mujoco.mjtObj.mjOBJ_KEY, "stand")
    q0 = s.m.key_qpos[k][s.rob.motor_qadr]
    # in the model's joints, sent as the wire's torques (the robot's joint convention)
    return wire.torque_to_wire(s.m.key_ctrl[k] + kp * (q0 - s.d.qpos[s.rob.motor_qadr]) - kd * s.d.qvel[s.rob.motor_dadr])


def test_belt_carries_a_standing_robot():
    # on the walkway the feet of the standing robot move with the belt (0.5 m/s); on flat ground they stay
    def feet_x(scene, **params):
        s = Sim(Options(scene=scene, model=MODEL, delay_ms=0, scene_params=params))
        site = s.m.site("left_toe").id
        x0 = s.d.site_xpos[site][0]
        for _ in range(400):
            s.step(hold(s))
        return (s.d.site_xpos[site][0] - x0) / 0.2

    assert feet_x("walkway", x0=-3.0) > 0.35  # the belt from behind the spawn point: under the robot
    assert abs(feet_x("walkway")) < 0.02  # by default the robot starts on the still landing before the belt
    assert abs(feet_x("flat")) < 0.02


def test_compliant_terrains_are_soft_and_loose():
    m, d, _ = built("sand")
    g = m.geom("terrain_sand").id
    assert m.geom_solref[g, 0] >= 0.02  # soft: long contact time constant
    m, d, _ = built("gravel")
    loose = [b for b in range(m.nbody) if m.body(b).name.startswith("loose_")]
    assert len(loose) > 100 and all(m.body_jntnum[b] == 1 for b in loose)


@pytest.mark.parametrize("name", RANDOM_SCENES)
def test_scenes_are_deterministic_for_a_seed(name):
    a, _, _ = built(name, 7)
    b, _, _ = built(name, 7)
    c, _, _ = built(name, 8)
    same = lambda x, y: (np.array_equal(x.geom_pos, y.geom_pos) and np.array_equal(x.body_pos, y.body_pos)
                         and np.array_equal(x.hfield_data, y.hfield_data) and np.array_equal(x.geom_size, y.geom_size))
    assert same(a, b)
    assert not same(a, c)


# where to drop the robot so that it lands on the scene's feature (None: the scene's own spawn point)
DROP_AT = {"incline-4": 3.0, "incline-8": 3.0, "incline-15": 3.0, "incline-20": 3.0, "wet-slope-22": 4.0,
           "stairs-hw": 1.0 + 2.5 * 0.305, "stairs-20x25": 1.0 + 2.5 * 0.25, "gravel": 1.0, "rocks": 2.0,
           "playground": 4.0}


@pytest.mark.parametrize("name", PAPER_SCENES)
def test_passive_drop_is_stable(name):
    o = Options(scene=name, model=MODEL, spawn_x=DROP_AT.get(name))
    r = drop.run(o, duration=0.4, height=0.05)
    assert r["stable"], r
    assert r["loop_closure_violation_final"] < 1e-3
    assert r["pelvis_z_final"] < r["pelvis_z"]["0.00"] - 0.05  # it fell (unpowered) ...
    ground = ray_z(*built(name)[:2], r["final_pos"][0], r["final_pos"][1])
    assert r["final_pos"][2] > ground  # ... onto the terrain, not through it


def test_other_model_with_same_names(tmp_path):
    # the scene machinery works with any model using the joint names (here a small test biped)
    path = write_biped(tmp_path / "biped.xml")
    r = drop.run(Options(scene="stairs-hw", model=path), duration=0.3, height=0.05)
    assert r["stable"]


def test_payload_and_friction_scale():
    m0, _, rob0 = built("flat")
    m1, _, rob1 = built("flat", payload_kg=10.0, friction_scale=0.5)
    assert m1.body_subtreemass[rob1.pelvis] - m0.body_subtreemass[rob0.pelvis] == pytest.approx(10.0)
    g = m0.geom("terrain_floor").id
    assert m1.geom_friction[g, 0] == pytest.approx(0.5 * m0.geom_friction[g, 0])


def test_push_moves_the_pelvis():
    def run(pushes):
        s = Sim(Options(scene="flat", model=MODEL, delay_ms=0, pushes=pushes))
        for _ in range(300):
            s.step(np.zeros(10))
        return s.d.qpos[1], s.d.qvel[1]

    y0, _ = run([])
    y1, vy1 = run([Push(0.0, (0.0, 300.0, 0.0), 0.1)])
    assert y1 - y0 > 0.02 and vy1 > 0.2


def test_speed_dependent_torque_limit():
    # robot on the gantry, full toe torque: the toe spins up and the applied torque follows DESIGN.md's
    # curve, limit = clamp(2 tau_max (1 - |w_motor| / w_max), 0, tau_max), foot motor 5500 rpm no-load,
    # gear 50: joint side full torque to 5.76 rad/s, zero at 11.52 rad/s
    s = Sim(Options(scene="flat", model=MODEL, delay_ms=0, gantry=True, clearance=0.1))
    cmd = np.zeros(10)
    cmd[4] = -45.0
    w0 = 5500 * 2 * math.pi / 60 / 50
    seen = []
    for _ in range(200):
        w = s.d.qvel[s.rob.motor_dadr[4]]  # speed when the torque is applied
        s.step(cmd)
        seen.append((abs(w), -s.applied[4]))
    seen = np.array(seen)
    expect = np.clip(2 * 45.0 * (1 - seen[:, 0] / w0), 0.0, 45.0)
    assert seen[:, 0].max() > 0.75 * w0  # it did get into the falling part of the curve
    assert (seen[:, 1] < 45.0 - 1.0).sum() > 10
    assert seen[:, 1] == pytest.approx(expect, abs=1e-9)


def test_imu_noise_and_bias():
    def gyro(**kw):
        s = Sim(Options(scene="flat", model=MODEL, gantry=True, clearance=0.1, **kw))
        g = []
        for _ in range(400):
            s.step(np.zeros(10))
            g.append(s.out.gyro.copy())
        return np.array(g[100:])

    clean, noisy, biased = gyro(noise=0.0), gyro(noise=10.0, seed=1), gyro(noise=0.0, bias=10.0, seed=1)
    assert np.abs(clean).max() < 1e-3
    assert 0.0045 < np.std(noisy - clean) < 0.0055  # the robot's 5e-4 rad/s per unit of --noise
    off = (biased - clean).mean(axis=0)
    assert np.linalg.norm(off) > 0.005 and np.std(biased - clean, axis=0).max() < 1e-4  # constant offset, no noise
