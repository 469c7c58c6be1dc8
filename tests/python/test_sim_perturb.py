"""Hidden model perturbations (``--perturb``): they change the physics, are reproducible per seed, go into
the ground-truth log header and never onto the wire."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from mtc_sim import perturb
from mtc_sim.sim import Options, Sim
from simutil import ENV, MODEL, MTC, Server

ALL = "mass=1.1,com_x=0.02,springs=0.8,friction=0.7,torque=0.9,imu_tilt_deg=1"


def sim(spec="", **kw):
    kw.setdefault("noise", 0.0)
    return Sim(Options(scene="flat", model=MODEL, perturb=perturb.parse(spec), **kw))


def test_each_perturbation_changes_the_model():
    a, b = sim(), sim(ALL)
    p = a.rob.pelvis
    assert b.m.body_subtreemass[p] == pytest.approx(1.1 * a.m.body_subtreemass[p], rel=1e-12)
    assert b.m.body_inertia[p] == pytest.approx(1.1 * a.m.body_inertia[p], rel=1e-12)
    assert b.m.body_ipos[p, 0] == pytest.approx(a.m.body_ipos[p, 0] + 0.02)
    for n in ("left_shin", "right_shin", "left_heel_spring", "right_heel_spring"):
        assert b.m.jnt_stiffness[b.m.joint(n).id] == pytest.approx(0.8 * a.m.jnt_stiffness[a.m.joint(n).id])
    for n in ("terrain_floor", "left_foot_collision", "right_foot_collision"):
        assert b.m.geom_friction[b.m.geom(n).id, 0] == pytest.approx(0.7 * a.m.geom_friction[a.m.geom(n).id, 0])
    assert b.m.geom_friction[b.m.geom("pelvis_collision").id, 0] == a.m.geom_friction[a.m.geom("pelvis_collision").id, 0]
    assert b.motors.strength == 0.9
    # the IMU frame is turned by 1 deg
    qa, qb = a.m.site_quat[a.m.site("imu").id], b.m.site_quat[b.m.site("imu").id]
    assert math.degrees(2 * math.acos(min(1.0, abs(float(np.dot(qa, qb)))))) == pytest.approx(1.0, abs=1e-9)


def test_physics_changes_but_the_wire_does_not_say_how():
    a, b = sim(), sim(ALL)
    static = np.ones(699, bool)  # bytes that never depend on the state: everything but the sensor fields
    for base in (2 + 332, 2 + 510):
        for i in range(5):
            static[base + 30 * i + 2: base + 30 * i + 14] = False  # drive position, velocity, torque
        static[base + 150: base + 174] = False  # shin, tarsus, foot position and velocity
    static[2 + 282: 2 + 322] = False  # gyro, accelerometer, orientation
    static[:2] = False
    cmd = np.zeros(10)
    cmd[[3, 8]] = 40.0
    za, zb = [], []
    for k in range(400):
        a.step(cmd)
        b.step(cmd)
        ra, rb = np.frombuffer(bytes(a.out.buf), np.uint8), np.frombuffer(bytes(b.out.buf), np.uint8)
        assert np.array_equal(ra[static], rb[static]), k  # torque limits, gear ratios, status: nominal
        # the drives report the torque they were asked for, not the 90 % the joints got
        assert b.out.drives[0, 3, 2] == pytest.approx(a.out.drives[0, 3, 2])
        assert b.applied[3] == pytest.approx(0.9 * b.motors.reported[3])
        za.append(a.d.qpos[2])
        zb.append(b.d.qpos[2])
    assert b.applied[3] == pytest.approx(0.9 * 40.0) and a.applied[3] == 40.0
    assert abs(za[-1] - zb[-1]) > 1e-3  # heavier, weaker, softer: it moves differently
    # with a 1 deg IMU tilt the gravity reading turns by 1 deg (robot on the gantry, at rest)
    c, d = sim(gantry=True, clearance=0.1), sim("imu_tilt_deg=1", gantry=True, clearance=0.1)
    for _ in range(50):
        c.step(np.zeros(10))
        d.step(np.zeros(10))
    ga, gb = c.out.accel.astype(float), d.out.accel.astype(float)
    ang = math.degrees(math.acos(ga @ gb / np.linalg.norm(ga) / np.linalg.norm(gb)))
    # a turn by th about n moves a vector g by phi: cos phi = cos th + (1 - cos th) (n . g/|g|)^2
    n, th = np.array(d.perturbation["imu_tilt_axis"]), math.radians(1.0)
    phi = math.degrees(math.acos(math.cos(th) + (1 - math.cos(th)) * (n @ ga / np.linalg.norm(ga)) ** 2))
    assert phi > 0.2 and ang == pytest.approx(phi, abs=0.01)
    assert np.linalg.norm(gb) == pytest.approx(np.linalg.norm(ga), rel=1e-4)  # turned, not scaled


def test_reproducible_per_seed_and_in_the_log_header(tmp_path):
    spec = "mass=0.9~1.1,imu_tilt_deg=2,springs=0.7~1.3"
    a, b, c = sim(spec, seed=5), sim(spec, seed=5), sim(spec, seed=6)
    assert a.perturbation == b.perturbation and a.perturbation != c.perturbation
    assert np.array_equal(a.m.body_mass, b.m.body_mass) and not np.array_equal(a.m.body_mass, c.m.body_mass)
    masses = list(a.perturbation["mass"].values())
    assert 0.9 <= min(masses) < max(masses) <= 1.1  # one draw per link
    assert a.perturbation["imu_tilt_axis"] != c.perturbation["imu_tilt_axis"]
    log = str(tmp_path / "p.npz")
    with Server("--scene", "flat", "--seed", "5", "--perturb", spec, "--log", log) as s:
        for _ in range(10):
            s.send(np.zeros(10))
        s.stop()
    head = json.loads(str(np.load(log)["perturb"]))
    assert head["mass"] == a.perturbation["mass"] and head["imu_tilt_axis"] == a.perturbation["imu_tilt_axis"]
    assert head["spec"]["springs"] == [0.7, 1.3]
    L = np.load(log)
    assert json.loads(str(L["options"]))["noise"] == 1.0  # the robot's IMU noise by default


@pytest.mark.parametrize("bad,msg", [("mass=abc", "expected a number or LO~HI"), ("weight=2", "unknown key"),
                                     ("mass=0", "must be > 0"), ("springs=1.2~0.8", "LO <= HI"),
                                     ("torque", "expected KEY=VALUE")])
def test_bad_perturbations_are_one_line_errors(bad, msg):
    r = subprocess.run([sys.executable, "-m", "mtc_sim", "serve", "--perturb", bad, "--bind", "127.0.0.1:0",
                        "--duration", "0.001"], capture_output=True, text=True, env=ENV, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mtc: error: --perturb") and msg in lines[0], r.stderr


def test_mtc_sim_passes_perturb_through():
    if not os.path.exists(MTC):
        pytest.fail("target/release/mtc missing: run cargo build --release (scripts/test does)")
    r = subprocess.run([MTC, "sim", "drop", "--perturb", "mass=abc", "--duration", "0.01"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and "mtc: error: --perturb mass=abc" in r.stderr
    r = subprocess.run([MTC, "sim", "drop", "--perturb", ALL, "--duration", "0.05", "--json"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["stable"]
    h = subprocess.run([MTC, "sim", "serve", "--help"], capture_output=True, text=True)
    assert "--perturb" in h.stdout and "imu_tilt_deg" in h.stdout
