"""`mtc gait replay`: a gait against physics other than the optimizer's (issue 11).

The MuJoCo model (`sim/mtc_sim`, generated/model/cassie.xml: compliant knee and heel springs,
real contact, the achilles and plantar rods as closures) on the gait's terrain scene. It starts
from the gait's initial state (node 0 of the right-stance samples: base pose and velocity, joint
angles and speeds; the springs undeflected, the rods solved), with the pelvis free, the stance
foot resting on the terrain. Each step k of T seconds plays one stance domain (right, left, right...)
and applies to the ten motor joints

    tau = u_ff(t) + Kp (q_d(t) - q) + Kd (dq_d(t) - dq),   clamped to the motor envelope,

u_ff, q_d, dq_d linear between the samples of the step's domain (the optimized torques and
states), with the fixed gains KP, KD below (per motor: hip roll, hip yaw, hip pitch, knee, toe; the
joint PD gains Cassie's public reinforcement-learning work runs at, e.g. OSU's apex). Nothing else
(no balance feedback): the replay tells how far the nominal itself carries the robot.

Reported, per step: pelvis drift (the pelvis position at the end of the step minus the nominal
one, both relative to that step's stance foot, m), the swing-foot landing error (the swing
foot-line midpoint at its first contact minus its nominal landing point, relative to the stance
foot, horizontal, m; the nominal is the MuJoCo model's own foot sites placed with the gait's final
configuration; `landing_error_on_path`: the same against where the nominal swing foot is at the
actual touchdown time), stance-foot slip (largest horizontal displacement of the stance foot-line
midpoint during single support, m) and twist (its largest yaw change, rad: a line foot resists
yaw only by friction), and the peak spring deflection (knee and heel springs, rad).
"""
import json
import math

import numpy as np

KP = np.array([100.0, 100.0, 88.0, 96.0, 50.0])     # N m / rad
KD = np.array([10.0, 10.0, 8.0, 9.6, 5.0])          # N m s / rad
LEG = ["hip_roll", "hip_yaw", "hip_pitch", "knee", "shin", "tarsus", "toe"]
MOTOR_JOINT = [0, 1, 2, 3, 6]
SIDES = ("left", "right")


def _scene(terrain):
    k = terrain["kind"]
    if k in ("flat", "march"):
        return "flat"
    if k == "incline":
        return "incline-%d" % round(terrain["deg"])
    if k == "stairs":
        for name, p in (("stairs-hw", (0.0635, 0.305)), ("stairs-20x25", (0.20, 0.25))):
            if abs(terrain["rise"] - p[0]) < 1e-6 and abs(terrain["run"] - p[1]) < 1e-6:
                return name
    raise ValueError("terrain %s: no replay scene" % terrain)


def _quat_rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r / 2), math.sin(r / 2), math.cos(p / 2), math.sin(p / 2), math.cos(y / 2), math.sin(y / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def _E(r, p):
    """w_B = E d/dt(roll, pitch, yaw) (the control model's base convention, R = Rz Ry Rx)."""
    return np.array([[1, 0, -math.sin(p)], [0, math.cos(r), math.sin(r) * math.cos(p)], [0, -math.sin(r), math.cos(r) * math.cos(p)]])


class Replay:
    def __init__(self, lib, gait_index, steps=1, ff_scale=1.0, spring_comp=True):
        import mujoco
        from mtc_sim import model as M
        self.mj = mujoco
        self.lib, self.gait = lib, lib["gaits"][gait_index]
        self.steps = steps
        self.ff_scale = ff_scale   # 1: the optimized feedforward (tests use 0 to show it matters)
        self.spring_comp = spring_comp
        self.scene = _scene(lib["terrain"])
        self.m, self.rob = M.build(M.default_model_path(), self.scene)
        self.d = mujoco.MjData(self.m)
        m = self.m
        jid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)
        self.jq = {}
        self.jv = {}
        for side in SIDES:
            for c in LEG + ["heel_spring"]:
                j = jid("%s_%s" % (side, c))
                self.jq["%s_%s" % (side, c)] = m.jnt_qposadr[j]
                self.jv["%s_%s" % (side, c)] = m.jnt_dofadr[j]
        self.motor_dof = np.array([self.jv["%s_%s" % (s, LEG[j])] for s in SIDES for j in MOTOR_JOINT])
        self.motor_q = np.array([self.jq["%s_%s" % (s, LEG[j])] for s in SIDES for j in MOTOR_JOINT])
        self.site = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n) for n in ("left_toe", "left_heel", "right_toe", "right_heel")}
        from mtc_codegen import robot as facts
        rb = facts.load()
        self.tmax, self.w0 = np.asarray(rb.torque_limit), np.asarray(rb.no_load_speed)
        self.a = self.rob.base_qadr
        self.va = self.rob.base_dadr

    # ---- state ---------------------------------------------------------------------------
    def _set(self, q, dq, shift):
        """qpos, qvel from 20 model coordinates (+ shift of the base), rods and cranks solved."""
        mj, m, d = self.mj, self.m, self.d
        from mtc_sim import model as M
        d.qpos[:] = M.initial_qpos(m)
        d.qpos[self.a:self.a + 3] = q[0:3] + shift
        d.qpos[self.a + 3:self.a + 7] = _quat_rpy(*q[3:6])
        for k, side in enumerate(SIDES):
            for j, c in enumerate(LEG):
                d.qpos[self.jq["%s_%s" % (side, c)]] = q[6 + 7 * k + j]
            d.qpos[self.jq["%s_heel_spring" % side]] = 0.0
        held = set(range(self.va, self.va + 6)) | {self.jv[k] for k in self.jv}
        free = np.array(sorted(set(range(m.nv)) - held))
        M.solve_closures(m, d, free)
        # velocities: base (world linear, body angular), joints; the rods' from J_eq qvel = 0
        v = np.zeros(m.nv)
        v[self.va:self.va + 3] = dq[0:3]
        v[self.va + 3:self.va + 6] = _E(q[3], q[4]) @ dq[3:6]
        for k, side in enumerate(SIDES):
            for j, c in enumerate(LEG):
                v[self.jv["%s_%s" % (side, c)]] = dq[6 + 7 * k + j]
        jac = m.opt.jacobian
        m.opt.jacobian = mj.mjtJacobian.mjJAC_DENSE
        mj.mj_forward(m, d)
        rows = d.efc_type[:d.nefc] == mj.mjtConstraint.mjCNSTR_EQUALITY
        J = d.efc_J[:d.nefc * m.nv].reshape(d.nefc, m.nv)[rows]
        m.opt.jacobian = jac
        if J.size:
            hv = np.array(sorted(held))
            v[free] = -np.linalg.lstsq(J[:, free], J[:, hv] @ v[hv], rcond=None)[0]
        d.qvel[:] = v
        mj.mj_forward(m, d)

    def _sites(self):
        return {n: self.d.site_xpos[i].copy() for n, i in self.site.items()}

    def _foot_contact(self, side):
        d, rob = self.d, self.rob
        for i in range(d.ncon):
            c = d.contact[i]
            for a, b in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
                if rob.geom_foot_side[a] == side and rob.geom_terrain[b]:
                    return True
        return False

    def _lowest_foot(self, side):
        """Lowest z of a foot's collision geoms (corners of their bounding boxes)."""
        m, d = self.m, self.d
        z = math.inf
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
        for g in np.nonzero(self.rob.geom_foot_side == side)[0]:
            c, h = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
            pts = (c + signs * h) @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
            z = min(z, float(pts[:, 2].min()))
        return z

    # ---- run -----------------------------------------------------------------------------
    def run(self):
        from mtc_sim import model as M
        mj, m, d = self.mj, self.m, self.d
        g = self.gait
        T = g["step_time"]
        dom0 = g["right"]["samples"]
        q0, dq0 = np.asarray(dom0["q"][0]), np.asarray(dom0["dq"][0])
        # place: the stance (right) foot-line midpoint on the scene's terrain at x_s, resting on it
        x_s = {"flat": 0.0}.get(self.scene, None)
        if x_s is None:
            sc = __import__("mtc_sim.scenes", fromlist=["SCENES"]).SCENES[self.scene].params
            if self.scene.startswith("incline"):
                x_s = sc["start_x"] + 1.5
            else:
                x_s = sc["start_x"] + 1.5 * sc["run"]   # middle of the first step's tread... of step 1
        self._set(q0, dq0, np.zeros(3))
        s = self._sites()
        mid = (s["right_toe"] + s["right_heel"]) / 2
        shift = np.array([x_s - mid[0], -mid[1], 0.0])
        self._set(q0, dq0, shift)
        mj.mj_kinematics(m, d)
        mj.mj_forward(m, d)
        gz = M.terrain_height(m, d, *((self._sites()["right_toe"] + self._sites()["right_heel"]) / 2)[:2])
        shift[2] += gz - self._lowest_foot(1)
        self._set(q0, dq0, shift)
        self.t_log, self.z_log, self.zd_log, self.spring_log, self.sw_log = [], [], [], [], []
        out = []
        nsub = int(round(T / M.DT))
        for k in range(self.steps):
            stance = "right" if k % 2 == 0 else "left"
            swing = "left" if stance == "right" else "right"
            sd = g[stance]["samples"]
            ts, Qd, DQd, Ud = (np.asarray(sd[n], float) for n in ("t", "q", "dq", "u"))
            s0 = self._sites()
            st0 = (s0[stance + "_toe"] + s0[stance + "_heel"]) / 2
            # the nominal landing and pelvis at the end, relative to the stance foot (MuJoCo's own sites)
            nom_land, nom_pelvis = self._nominal(Qd[-1], stance)
            slip, twist, land, land_t = 0.0, 0.0, None, None
            e0 = s0[stance + "_toe"] - s0[stance + "_heel"]
            yaw0 = math.atan2(e0[1], e0[0])
            peak = 0.0
            for i in range(nsub):
                t = i * M.DT
                qd = np.array([np.interp(t, ts, Qd[:, c]) for c in range(20)])
                vd = np.array([np.interp(t, ts, DQd[:, c]) for c in range(20)])
                uff = np.array([np.interp(t, ts, Ud[:, c]) for c in range(10)])
                idx = np.array([6 + 7 * leg + j for leg in range(2) for j in MOTOR_JOINT])
                q = d.qpos[self.motor_q].copy()
                if self.spring_comp:
                    # knee motors track knee + shin (the rigid model's knee): the knee spring's
                    # deflection is taken out by the motor, as the gait assumed a rigid spring
                    q[[3, 8]] += d.qpos[[self.jq["left_shin"], self.jq["right_shin"]]]
                w = d.qvel[self.motor_dof]
                tau = self.ff_scale * uff + np.tile(KP, 2) * (qd[idx] - q) + np.tile(KD, 2) * (vd[idx] - w)
                lim = np.minimum(self.tmax, np.maximum(0.0, 2 * self.tmax * (1 - np.abs(w) / self.w0)))
                tau = np.clip(tau, -lim, lim)
                d.qfrc_applied[:] = 0
                d.qfrc_applied[self.motor_dof] = tau
                mj.mj_step(m, d)
                s = self._sites()
                if land is None:   # single support: until the swing foot lands
                    mid = (s[stance + "_toe"] + s[stance + "_heel"]) / 2
                    slip = max(slip, float(np.linalg.norm((mid - st0)[:2])))
                    e = s[stance + "_toe"] - s[stance + "_heel"]
                    twist = max(twist, abs(math.atan2(e[1], e[0]) - yaw0))
                for side in SIDES:
                    peak = max(peak, abs(d.qpos[self.jq[side + "_shin"]]), abs(d.qpos[self.jq[side + "_heel_spring"]]))
                if land is None and i > nsub // 3 and self._foot_contact(0 if swing == "left" else 1):
                    land = (s[swing + "_toe"] + s[swing + "_heel"]) / 2 - st0
                    land_t = t
                self.t_log.append(k * T + t)
                self.z_log.append(d.qpos[self.a + 2])
                self.spring_log.append([d.qpos[self.jq[sd_ + "_shin"]] for sd_ in SIDES] + [d.qpos[self.jq[sd_ + "_heel_spring"]] for sd_ in SIDES])
                self.sw_log.append(min(s[swing + "_toe"][2], s[swing + "_heel"][2]))
            s = self._sites()
            pelvis = d.qpos[self.a:self.a + 3] - st0
            if land is None:   # no contact within the step: where the foot is at its end
                land = (s[swing + "_toe"] + s[swing + "_heel"]) / 2 - st0
            tt = T if land_t is None else land_t
            q_at = np.array([np.interp(tt, ts, Qd[:, c]) for c in range(20)])
            path_land, _ = self._nominal(q_at, stance)
            out.append({"step": k, "stance": stance,
                        "pelvis_drift": float(np.linalg.norm(pelvis - nom_pelvis)),
                        "pelvis_drift_xyz": [float(x) for x in pelvis - nom_pelvis],
                        "landing_error": float(np.linalg.norm((land - nom_land)[:2])),
                        "landing_error_xy": [float(x) for x in (land - nom_land)[:2]],
                        "landing_error_on_path": float(np.linalg.norm((land - path_land)[:2])),
                        "nominal_travel_after_touchdown": float(np.linalg.norm((nom_land - path_land)[:2])),
                        "touchdown_t": land_t, "stance_slip": float(slip), "stance_twist": float(twist), "peak_spring_deflection": float(peak),
                        "fell": bool(d.qpos[self.a + 2] - st0[2] < 0.55)})
            if out[-1]["fell"]:
                break
        return out

    def _nominal(self, qN, stance):
        """Nominal landing point (swing foot-line midpoint) and pelvis at the end of the step,
        relative to the stance foot-line midpoint: the MuJoCo model's sites at the gait's final
        configuration (a separate MjData: the simulation state is untouched)."""
        mj, m = self.mj, self.m
        dd = mj.MjData(m)
        dd.qpos[:] = self.d.qpos
        dd.qpos[self.a:self.a + 3] = qN[0:3]
        dd.qpos[self.a + 3:self.a + 7] = _quat_rpy(*qN[3:6])
        for k, side in enumerate(SIDES):
            for j, c in enumerate(LEG):
                dd.qpos[self.jq["%s_%s" % (side, c)]] = qN[6 + 7 * k + j]
        mj.mj_kinematics(m, dd)
        s = {n: dd.site_xpos[i].copy() for n, i in self.site.items()}
        swing = "left" if stance == "right" else "right"
        st = (s[stance + "_toe"] + s[stance + "_heel"]) / 2
        sw = (s[swing + "_toe"] + s[swing + "_heel"]) / 2
        return sw - st, qN[0:3] - st

    def plot(self, path, results):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
        t = np.array(self.t_log)
        ax[0].plot(t, self.z_log)
        ax[0].set_ylabel("pelvis z (m)")
        ax[1].plot(t, self.sw_log)
        ax[1].set_ylabel("swing foot lowest site z (m)")
        sp = np.array(self.spring_log)
        for i, n in enumerate(["L knee spring", "R knee spring", "L heel spring", "R heel spring"]):
            ax[2].plot(t, sp[:, i], label=n)
        ax[2].legend(fontsize=7)
        ax[2].set_ylabel("spring deflection (rad)")
        ax[2].set_xlabel("t (s)")
        fig.suptitle("mtc gait replay: %s gait %s, landing error %s m" % (self.lib["name"], self.gait["velocity"],
                                                                          ", ".join("%.3f" % r["landing_error"] for r in results)))
        fig.tight_layout()
        fig.savefig(path, dpi=90)


def replay(path, gait=None, steps=1, plot=None):
    with open(path) as f:
        lib = json.load(f)
    if gait is None:
        d = [sum(v * v for v in g["velocity"]) for g in lib["gaits"]]
        gait = int(np.argmin(d))
    if not 0 <= gait < len(lib["gaits"]):
        raise ValueError("--gait %d: the file has %d gait(s)" % (gait, len(lib["gaits"])))
    for side in ("right", "left"):
        s = lib["gaits"][gait][side].get("samples")
        if not s or "u" not in s:
            raise ValueError("gaits[%d].%s.samples: no motor torques `u` (replay needs an optimized gait)" % (gait, side))
    r = Replay(lib, gait, steps)
    res = r.run()
    if plot:
        r.plot(plot, res)
    return gait, lib["gaits"][gait]["velocity"], res
