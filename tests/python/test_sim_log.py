"""The ground-truth log (sim/README.md, mtc_sim/log.py) against independent references: the control
model (CasADi, codegen) for the 20 coordinates' CoM, finite differences for the rates, the robot's
weight for the contact forces."""
import json

import numpy as np
import pytest

from mtc_codegen.model import cassie, names
from mtc_sim import wire
from mtc_sim.sim import Options, Push, Sim
from simutil import MODEL


def hold(s, kp=400.0, kd=8.0):
    k = s.m.key("stand").id
    q0 = s.m.key_qpos[k][s.rob.motor_qadr]
    # in the model's joints, sent as the wire's torques (the robot's joint convention)
    return wire.torque_to_wire(s.m.key_ctrl[k] + kp * (q0 - s.d.qpos[s.rob.motor_qadr]) - kd * s.d.qvel[s.rob.motor_dadr])


def R_of_rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return (np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]) @ np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
            @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]]))


def R_of_quat(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """0.4 s standing (held), then unpowered with a sideways push: a moving, falling robot."""
    path = str(tmp_path_factory.mktemp("log") / "run.npz")
    s = Sim(Options(scene="flat", model=MODEL, delay_ms=0, pushes=[Push(0.4, (0.0, 150.0, 0.0), 0.1)]), path)
    for k in range(1400):
        s.step(hold(s) if k < 800 else np.zeros(10))
    mass = float(s.m.body_subtreemass[s.rob.pelvis])
    s.close()
    return dict(np.load(path)), mass


def test_header(run):
    L, _ = run
    assert list(L["coords"]) == names.COORDS  # the control model's coordinate order
    assert json.loads(str(L["perturb"])) == {}
    assert json.loads(str(L["options"]))["delay_ms"] == 0
    assert str(L["scene"]) == "flat" and float(L["dt"]) == 0.0005
    assert L["t"] == pytest.approx(np.arange(L["t"].size) * 0.0005)


def test_model_coordinates_and_frames(run):
    L, _ = run
    q, qd = L["q_model"], L["qd_model"]
    names_q = list(L["qpos_names"])
    for i, c in enumerate(names.COORDS[6:]):
        assert np.array_equal(q[:, 6 + i], L["qpos"][:, names_q.index(c)])  # SDF angles = MuJoCo's joints
    assert np.array_equal(q[:, :3], L["pelvis_pos"])
    for k in range(0, q.shape[0], 97):
        R = R_of_quat(L["pelvis_quat"][k])
        assert R_of_rpy(*q[k, 3:6]) == pytest.approx(R, abs=1e-12)
        assert L["pelvis_vel_local"][k] == pytest.approx(R.T @ L["pelvis_vel"][k], abs=1e-12)
        assert L["pelvis_angvel_world"][k] == pytest.approx(R @ L["pelvis_angvel"][k], abs=1e-12)
    # qd_model is the time derivative of q_model. MuJoCo's integrator moves positions with the new
    # velocity (q_k+1 = q_k + dt v_k+1): joints and base position are the backward difference exactly, the
    # Euler-angle rates (integrated on the quaternion) to O(dt)
    bd = (q[1:] - q[:-1]) / 0.0005
    moving = slice(800, 1399)
    pos = list(range(3)) + list(range(6, 20))
    assert qd[1:][moving][:, pos] == pytest.approx(bd[moving][:, pos], abs=1e-6)
    rates = np.abs(qd[1:][moving, 3:6])
    assert np.abs(qd[1:][moving, 3:6] - bd[moving, 3:6]).max() < 1e-2 * (1 + rates.max())
    assert rates.max() > 0.3  # it did rotate


def test_com_against_the_control_model(run):
    L, _ = run
    cm = cassie.load()
    for k in (0, 500, 1000, 1300):
        assert np.array(cm.com(L["q_model"][k])).ravel() == pytest.approx(L["com_pos"][k], abs=1e-5)
        assert np.array(cm.com_vel(L["q_model"][k], L["qd_model"][k])).ravel() == pytest.approx(L["com_vel"][k], abs=1e-3)


def test_contact_forces_carry_the_standing_robot(run):
    L, mass = run
    standing = slice(200, 800)
    assert L["foot_contact"][standing].all() and not L["body_contact"][standing].any()
    f = L["foot_force_world"][standing].sum(axis=1)  # both feet, W
    assert f[:, 2].mean() == pytest.approx(mass * 9.81, rel=0.01)
    assert np.abs(f[:, :2]).max() < 0.05 * mass * 9.81
    assert L["foot_force"][standing].sum(axis=1).mean() == pytest.approx(mass * 9.81, rel=0.01)
    assert (L["foot_force_world"][standing, :, 2] > 0.3 * mass * 9.81 / 2).all()  # each foot carries its share
    assert L["pelvis_vel"][900:, 1].max() > 0.1  # the push (+y) moved it
