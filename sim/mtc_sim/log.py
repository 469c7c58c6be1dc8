"""Ground truth per physics step, written as one ``.npz`` (atomically: temporary file, then rename).

Row k is the instant the packet of step k describes (t_k, the state the torque of step k was applied
to; see :mod:`mtc_sim.sim`). World frame W (z up), pelvis frame P (the pelvis body's); SI units.

* ``t`` (N,) s;
* pelvis: ``pelvis_pos`` (N, 3) p_WP; ``pelvis_quat`` (N, 4) w, x, y, z of R_WP; ``pelvis_vel`` (N, 3)
  v_WP in W and ``pelvis_vel_local`` in P (m/s); ``pelvis_angvel`` (N, 3) w_WP in P and
  ``pelvis_angvel_world`` in W (rad/s); ``ground_z`` (N,) terrain height under the pelvis (m, ray cast);
* ``q_model``, ``qd_model`` (N, 20): the 20-DoF control model's coordinates in the model (SDF) convention,
  ``mtc::model::COORDS`` order (names in ``coords``): base x, y, z (p_WP, m), roll, pitch, yaw
  (R_WP = Rz(yaw) Ry(pitch) Rx(roll), rad), then per leg hip roll, hip yaw, hip pitch, knee, shin,
  tarsus, toe (rad); ``qd_model`` their time derivatives (base: v_WP, Euler-angle rates);
* ``com_pos``, ``com_vel`` (N, 3): the robot's centre of mass in W (m, m/s);
* ``foot_contact`` (N, 2) bool L, R; ``foot_force`` (N, 2) normal force (N) and ``foot_force_world``
  (N, 2, 3) the total contact force the terrain exerts on each foot, in W (N); ``body_contact`` (N,)
  bool: a non-foot robot body touches the terrain; ``leg_contact`` (N,) bool: the legs touch each other;
* ``qpos`` (N, nq_robot), ``qvel`` (N, nv_robot): the robot's MuJoCo coordinates (names in ``qpos_names``);
* ``joint_q``, ``joint_v`` (N, 16): the 10 motor joints then L shin, tarsus, toe, R shin, tarsus, toe
  (true, model convention);
* ``torque_cmd`` (N, 10) the received command in the model's joints (the wire's torques carry the robot's joint
  convention, see :mod:`mtc_sim.wire`), ``torque`` (N, 10) applied after delay, limits, strength
  and STO (N m); ``sto`` (N,) bool;
* header: ``scene``, ``seed``, ``dt``, ``options`` (JSON: delay, noise, bias, payload, friction, gantry),
  ``perturb`` (JSON: the hidden perturbations as realized, ``{}`` when none), ``coords``,
  ``motor_names``, ``joint_names``.
"""
from __future__ import annotations

import json
import math
import os

import mujoco
import numpy as np

CHUNK = 20000
COORDS = ["base_x", "base_y", "base_z", "base_roll", "base_pitch", "base_yaw"] + [
    "%s_%s" % (s, c) for s in ("left", "right") for c in ("hip_roll", "hip_yaw", "hip_pitch", "knee", "shin", "tarsus", "toe")]
LEG_ROLES = ("hip_roll", "hip_yaw", "hip_pitch", "knee", "shin", "tarsus", "toe")


def quat_to_R(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def rpy_of(R):
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return (math.atan2(R[2, 1], R[2, 2]), math.asin(max(-1.0, min(1.0, -R[2, 0]))), math.atan2(R[1, 0], R[0, 0]))


def euler_rates(rpy, w_P):
    """d(roll, pitch, yaw)/dt from the body angular velocity w_P (pelvis frame), R = Rz Ry Rx."""
    r, p, _ = rpy
    sr, cr, tp, cp = math.sin(r), math.cos(r), math.tan(p), math.cos(p)
    wx, wy, wz = w_P
    return (wx + sr * tp * wy + cr * tp * wz, cr * wy - sr * wz, (sr * wy + cr * wz) / cp)


class Log:
    def __init__(self, path, sim):
        from . import model as M
        self.path = path
        m, rob = sim.m, sim.rob
        jnt_robot = [j for j in range(m.njnt) if rob.robot_body[m.jnt_bodyid[j]]]
        self.qadr = np.concatenate([np.arange(m.jnt_qposadr[j], m.jnt_qposadr[j] + _nq(m, j)) for j in jnt_robot])
        self.dadr = np.concatenate([np.arange(m.jnt_dofadr[j], m.jnt_dofadr[j] + _nv(m, j)) for j in jnt_robot])
        self.qnames = [m.joint(j).name + ("[%d]" % k if _nq(m, j) > 1 else "")
                       for j in jnt_robot for k in range(_nq(m, j))]
        self.jq = np.concatenate([rob.motor_qadr, rob.enc_qadr.ravel()])
        self.jd = np.concatenate([rob.motor_dadr, rob.enc_dadr.ravel()])
        self.jnames = [m.joint(j).name for j in rob.motor_jnt] + \
            ["%s_%s" % (s, r) for s in ("left", "right") for r in ("shin", "tarsus", "toe_encoder")]
        legs = [[M.find_joint(m, s, r) for r in LEG_ROLES] for s in M.SIDES]
        self.leg_q = np.array([m.jnt_qposadr[j] for leg in legs for j in leg])
        self.leg_d = np.array([m.jnt_dofadr[j] for leg in legs for j in leg])
        o = sim.o
        self.meta = dict(scene=o.scene, seed=o.seed, dt=sim.dt, coords=np.array(COORDS),
                         options=json.dumps(dict(delay_ms=o.delay_ms, noise=o.noise, bias=o.bias, payload_kg=o.payload_kg,
                                                 friction_scale=o.friction_scale, gantry=o.gantry, clearance=o.clearance)),
                         perturb=json.dumps(sim.perturbation, sort_keys=True))
        self.cols = {
            "t": (), "pelvis_pos": (3,), "pelvis_quat": (4,), "pelvis_vel": (3,), "pelvis_vel_local": (3,),
            "pelvis_angvel": (3,), "pelvis_angvel_world": (3,), "ground_z": (), "q_model": (20,), "qd_model": (20,),
            "com_pos": (3,), "com_vel": (3,), "qpos": (self.qadr.size,), "qvel": (self.dadr.size,), "joint_q": (16,),
            "joint_v": (16,), "torque_cmd": (10,), "torque": (10,), "foot_contact": (2,), "foot_force": (2,),
            "foot_force_world": (2, 3), "body_contact": (), "leg_contact": (), "sto": (),
        }
        self.chunks = []
        self.n = 0
        self._new_chunk()
        self.groups = np.zeros(6, np.uint8)
        self.groups[5] = 1  # terrain geom group (scenes.TERRAIN_GROUP)
        self.geomid = np.zeros(1, np.int32)
        self.f6 = np.zeros(6)
        self.frame = np.zeros(9)

    def _new_chunk(self):
        self.cur = {k: np.zeros((CHUNK,) + s) for k, s in self.cols.items()}
        self.chunks.append(self.cur)
        self.i = 0

    def record(self, sim, sto):
        """Called after ``mj_step``: MuJoCo's derived quantities (contacts, forces, CoM) are those of
        t_k; the state (qpos, qvel) is the copy ``sim._state_k`` made before the step."""
        if self.i == CHUNK:
            self._new_chunk()
        m, d, rob, c, i = sim.m, sim.d, sim.rob, self.cur, self.i
        t, qpos, qvel = sim._state_k
        a, v = rob.base_qadr, rob.base_dadr
        c["t"][i] = t
        quat = qpos[a + 3:a + 7]
        R = quat_to_R(quat)
        c["pelvis_pos"][i] = qpos[a:a + 3]
        c["pelvis_quat"][i] = quat
        c["pelvis_vel"][i] = qvel[v:v + 3]
        c["pelvis_vel_local"][i] = R.T @ qvel[v:v + 3]
        w_P = qvel[v + 3:v + 6]
        c["pelvis_angvel"][i] = w_P
        c["pelvis_angvel_world"][i] = R @ w_P
        rpy = rpy_of(R)
        qm, qdm = c["q_model"][i], c["qd_model"][i]
        qm[:3] = qpos[a:a + 3]
        qm[3:6] = rpy
        qm[6:] = qpos[self.leg_q]
        qdm[:3] = qvel[v:v + 3]
        qdm[3:6] = euler_rates(rpy, w_P)
        qdm[6:] = qvel[self.leg_d]
        c["com_pos"][i] = d.subtree_com[rob.pelvis]
        mujoco.mj_subtreeVel(m, d)
        c["com_vel"][i] = d.subtree_linvel[rob.pelvis]
        p = qpos[a:a + 3].copy()
        p[2] += 0.05
        dist = mujoco.mj_ray(m, d, p, np.array([0.0, 0.0, -1.0]), self.groups, 1, -1, self.geomid)
        c["ground_z"][i] = p[2] - dist if dist >= 0 else np.nan
        c["qpos"][i] = qpos[self.qadr]
        c["qvel"][i] = qvel[self.dadr]
        c["joint_q"][i] = qpos[self.jq]
        c["joint_v"][i] = qvel[self.jd]
        c["torque_cmd"][i] = sim.cmd
        c["torque"][i] = sim.applied
        c["sto"][i] = sto
        nc = d.ncon
        fc, ff, fw = c["foot_contact"][i], c["foot_force"][i], c["foot_force_world"][i]
        fc[:] = 0
        ff[:] = 0
        fw[:] = 0
        c["body_contact"][i] = 0
        c["leg_contact"][i] = 0
        if nc:
            g = d.contact.geom[:nc]
            terr = rob.geom_terrain[g]
            side = rob.geom_foot_side[g]
            robot = rob.geom_robot[g]
            if (robot[:, 0] & robot[:, 1]).any():
                c["leg_contact"][i] = 1
            for k in np.nonzero((robot[:, 0] & terr[:, 1]) | (robot[:, 1] & terr[:, 0]))[0]:
                s = side[k, 0] if robot[k, 0] else side[k, 1]
                if s < 0:
                    c["body_contact"][i] = 1
                else:
                    mujoco.mj_contactForce(m, d, int(k), self.f6)  # in the contact frame, on geom 1 from geom 0
                    fc[s] = 1
                    ff[s] += self.f6[0]
                    f_W = d.contact.frame[k].reshape(3, 3).T @ self.f6[:3]  # rows of frame: normal, tangents
                    fw[s] += f_W if robot[k, 1] else -f_W  # the force on the robot's geom
        self.i += 1
        self.n += 1

    def arrays(self):
        out = {}
        for k in self.cols:
            parts = [ch[k] for ch in self.chunks[:-1]] + [self.cur[k][:self.i]]
            out[k] = np.concatenate(parts) if parts else np.zeros((0,) + self.cols[k])
        for k in ("foot_contact", "body_contact", "leg_contact", "sto"):
            out[k] = out[k].astype(bool)
        return out

    def patch_cmd(self, cmd):
        """The received command of the last row, when it arrived after its step (Sim.step_ahead)."""
        self.cur["torque_cmd"][self.i - 1] = cmd

    def drop_last(self):
        """Removes the last row (a step made ahead whose command never came)."""
        self.i -= 1

    def save(self):
        """Writes the log (atomically). Safe to call more than once."""
        arr = self.arrays()
        arr.update({k: np.array(v) for k, v in self.meta.items()})
        arr["qpos_names"] = np.array(self.qnames)
        arr["joint_names"] = np.array(self.jnames)
        arr["motor_names"] = np.array(self.jnames[:10])
        d = os.path.dirname(os.path.abspath(self.path))
        tmp = os.path.join(d, ".%s.tmp%d" % (os.path.basename(self.path), os.getpid()))
        with open(tmp, "wb") as f:
            np.savez_compressed(f, **arr)
        os.replace(tmp, self.path)


def _nq(m, j):
    return {0: 7, 1: 4}.get(int(m.jnt_type[j]), 1)


def _nv(m, j):
    return {0: 6, 1: 3}.get(int(m.jnt_type[j]), 1)
