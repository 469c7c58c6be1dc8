"""Ground truth per physics step, written as one ``.npz`` (atomically: temporary file, then rename).

Arrays (N steps; world frame W, pelvis frame P; SI units):

* ``t`` (N,) s; ``pelvis_pos`` (N, 3) p_WP m; ``pelvis_quat`` (N, 4) w, x, y, z; ``pelvis_vel`` (N, 3) m/s in W;
  ``pelvis_angvel`` (N, 3) rad/s in P; ``ground_z`` (N,) terrain height under the pelvis (m, ray cast);
* ``qpos`` (N, nq_robot), ``qvel`` (N, nv_robot): the robot's MuJoCo coordinates (names in ``qpos_names``);
* ``joint_q``, ``joint_v`` (N, 16): the 10 motor joints then L shin, tarsus, toe, R shin, tarsus, toe (true);
* ``torque_cmd`` (N, 10) the received command, ``torque`` (N, 10) applied after delay, limits and STO (N m);
* ``foot_contact`` (N, 2) bool L, R; ``foot_force`` (N, 2) normal force N; ``body_contact`` (N,) bool: a
  non-foot robot body touches the terrain; ``sto`` (N,) bool;
* metadata: ``scene``, ``seed``, ``dt``, ``motor_names``, ``joint_names``.
"""
from __future__ import annotations

import os

import mujoco
import numpy as np

CHUNK = 20000


class Log:
    def __init__(self, path, sim):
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
        self.meta = dict(scene=sim.o.scene, seed=sim.o.seed, dt=sim.dt)
        self.cols = {
            "t": (), "pelvis_pos": (3,), "pelvis_quat": (4,), "pelvis_vel": (3,), "pelvis_angvel": (3,),
            "ground_z": (), "qpos": (self.qadr.size,), "qvel": (self.dadr.size,), "joint_q": (16,),
            "joint_v": (16,), "torque_cmd": (10,), "torque": (10,), "foot_contact": (2,), "foot_force": (2,),
            "body_contact": (), "sto": (),
        }
        self.chunks = []
        self.n = 0
        self._new_chunk()
        self.groups = np.zeros(6, np.uint8)
        self.groups[5] = 1  # terrain geom group (scenes.TERRAIN_GROUP)
        self.geomid = np.zeros(1, np.int32)
        self.f6 = np.zeros(6)

    def _new_chunk(self):
        self.cur = {k: np.zeros((CHUNK,) + s) for k, s in self.cols.items()}
        self.chunks.append(self.cur)
        self.i = 0

    def record(self, sim, sto):
        if self.i == CHUNK:
            self._new_chunk()
        m, d, rob, c, i = sim.m, sim.d, sim.rob, self.cur, self.i
        a, v = rob.base_qadr, rob.base_dadr
        c["t"][i] = d.time
        c["pelvis_pos"][i] = d.qpos[a:a + 3]
        c["pelvis_quat"][i] = d.qpos[a + 3:a + 7]
        c["pelvis_vel"][i] = d.qvel[v:v + 3]
        c["pelvis_angvel"][i] = d.qvel[v + 3:v + 6]
        p = d.qpos[a:a + 3].copy()
        p[2] += 0.05
        dist = mujoco.mj_ray(m, d, p, np.array([0.0, 0.0, -1.0]), self.groups, 1, -1, self.geomid)
        c["ground_z"][i] = p[2] - dist if dist >= 0 else np.nan
        c["qpos"][i] = d.qpos[self.qadr]
        c["qvel"][i] = d.qvel[self.dadr]
        c["joint_q"][i] = d.qpos[self.jq]
        c["joint_v"][i] = d.qvel[self.jd]
        c["torque_cmd"][i] = sim.cmd
        c["torque"][i] = sim.applied
        c["sto"][i] = sto
        nc = d.ncon
        fc = c["foot_contact"][i]
        ff = c["foot_force"][i]
        fc[:] = 0
        ff[:] = 0
        c["body_contact"][i] = 0
        if nc:
            g = d.contact.geom[:nc]
            terr = rob.geom_terrain[g]
            side = rob.geom_foot_side[g]
            robot = rob.geom_robot[g]
            for k in np.nonzero((robot[:, 0] & terr[:, 1]) | (robot[:, 1] & terr[:, 0]))[0]:
                s = side[k, 0] if robot[k, 0] else side[k, 1]
                if s < 0:
                    c["body_contact"][i] = 1
                else:
                    mujoco.mj_contactForce(m, d, int(k), self.f6)
                    fc[s] = 1
                    ff[s] += self.f6[0]
        self.i += 1
        self.n += 1

    def arrays(self):
        out = {}
        for k in self.cols:
            parts = [ch[k] for ch in self.chunks[:-1]] + [self.cur[k][:self.i]]
            out[k] = np.concatenate(parts) if parts else np.zeros((0,) + self.cols[k])
        for k in ("foot_contact", "body_contact", "sto"):
            out[k] = out[k].astype(bool)
        return out

    def save(self):
        """Writes the log (atomically). Safe to call more than once."""
        arr = self.arrays()
        arr.update({k: np.array(v) for k, v in self.meta.items()})
        arr["qpos_names"] = np.array(self.qnames)
        arr["joint_names"] = np.array(self.jnames)
        d = os.path.dirname(os.path.abspath(self.path))
        tmp = os.path.join(d, ".%s.tmp%d" % (os.path.basename(self.path), os.getpid()))
        with open(tmp, "wb") as f:
            np.savez_compressed(f, **arr)
        os.replace(tmp, self.path)


def _nq(m, j):
    return {0: 7, 1: 4}.get(int(m.jnt_type[j]), 1)


def _nv(m, j):
    return {0: 6, 1: 3}.get(int(m.jnt_type[j]), 1)
