"""`python -m mtc_codegen.model.check [--json] [--n N] [--seed S]`: the control model against MuJoCo.

Run by `mtc model check`. On N random configurations (joint angles inside the SDF limits, tarsus near
the rigid-heel value so the rod closes, random base pose) it maps the 20 control coordinates to
MuJoCo's 35 (solving the closed chains, `cassie.Cassie.closure`), checks MuJoCo's loop-closure
residual there, and compares:
- total mass, the CoM (MuJoCo subtree CoM), the toe and heel points (MuJoCo sites),
- the mass matrix: D(q) against J' M_mj J, with J = d qvel_mj / d qd (central differences of
  MuJoCo's own mj_differentiatePos over the mapping), checked tangent to MuJoCo's loop closures
  (the anchors' velocity Jacobians times J vanish),
- gravity: G against J' qfrc_bias_mj at qd = 0,
- the stance-foot contact Jacobian (5 rows) against MuJoCo's site and body Jacobians mapped by J,
- the nine outputs h0 (eq. h) of both stance legs from MuJoCo's pelvis orientation, joints, CoM and sites,
- Coriolis and gravity: Cqd + G against J' (M_mj qacc_mj + qfrc_bias_mj) for a random qd, with MuJoCo's
  qvel and qacc of the path qpos(q + t qd) (qdd = 0) from Richardson-extrapolated central
  differences (steps 2e-4 and 1e-4).
Errors are relative to the norm of the reference (max over the configurations). Then a zero-torque
drop test: 3 s in MuJoCo from the "stand" keyframe 0.1 m above the ground, max loop-closure violation and finiteness.
The last line printed is `max_rel_error: X` (`--json`: one JSON object with key `max_rel_error`).
"""
import argparse
import json
import sys

import mujoco
import numpy as np

from . import cassie, mujoco_model, names as N
from .sdf import SdfError


def rpy_np(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


class Mapping:
    """Control coordinates (20) -> MuJoCo qpos (35)."""

    def __init__(self, cm, mj):
        self.cm, self.mj = cm, mj
        self.adr = {}
        for s in N.SIDES:
            for j in ["hip_roll", "hip_yaw", "hip_pitch", "knee", "shin", "tarsus", "toe", "heel_spring", "toe_crank", "plantar_rod", "achilles_rod"]:
                jid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, "%s_%s" % (s, j))
                self.adr[(s, j)] = mj.jnt_qposadr[jid]
        self.rod_quat0 = {}
        for s in N.SIDES:
            self.rod_quat0[s] = cm.legs[s].X0["achilles_rod"].R

    def qpos(self, q):
        q = np.asarray(q, dtype=float)
        x = self.mj.qpos0.copy()
        x[0:3] = q[0:3]
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, rpy_np(*q[3:6]).ravel())
        x[3:7] = quat
        for k, s in enumerate(N.SIDES):
            ql = q[6 + 7 * k: 13 + 7 * k]
            for i, c in enumerate(N.LEG_COORDS):
                x[self.adr[(s, c)]] = ql[i]
            phi, th_c, th_r, Rr = (np.array(v).ravel() for v in self.cm.closure[s](ql))
            x[self.adr[(s, "heel_spring")]] = phi[0]
            x[self.adr[(s, "toe_crank")]] = th_c[0]
            x[self.adr[(s, "plantar_rod")]] = th_r[0]
            R_rod = Rr.reshape(3, 3, order="F")
            Rb = self.rod_quat0[s].T @ R_rod
            qb = np.zeros(4)
            mujoco.mju_mat2Quat(qb, Rb.ravel())
            a = self.adr[(s, "achilles_rod")]
            x[a:a + 4] = qb
        return x

    def path_derivatives(self, q, qd, h=2e-4):
        """MuJoCo qvel and qacc along qpos(q + t qd) at t = 0: central differences at steps h and h/2,
        Richardson-extrapolated (error O(h^4) plus rounding)."""
        def at(h):
            xm, x0, xp = self.qpos(q - h * qd), self.qpos(q), self.qpos(q + h * qd)
            vp, vm = np.zeros(self.mj.nv), np.zeros(self.mj.nv)
            mujoco.mj_differentiatePos(self.mj, vp, h, x0, xp)
            mujoco.mj_differentiatePos(self.mj, vm, h, xm, x0)
            return 0.5 * (vp + vm), (vp - vm) / h
        v1, a1 = at(h)
        v2, a2 = at(h / 2)
        return (4 * v2 - v1) / 3, (4 * a2 - a1) / 3

    def jacobian(self, q, eps=1e-6):
        """d qvel_mj / d qd (nv x 20) by central differences of the mapping."""
        J = np.zeros((self.mj.nv, 20))
        for i in range(20):
            dq = np.zeros(20)
            dq[i] = eps
            qp, qm = self.qpos(q + dq), self.qpos(q - dq)
            v = np.zeros(self.mj.nv)
            mujoco.mj_differentiatePos(self.mj, v, 2 * eps, qm, qp)
            J[:, i] = v
        return J


def rigid_tarsus(cm, s, ql):
    """Tarsus angle with the heel spring at rest (phi = 0), by Newton on the exact closure."""
    f = cm.legs[s].heel_phi
    import casadi as ca
    x = ca.SX.sym("x", 7)
    F = ca.Function("f", [x], [f(x), ca.jacobian(f(x), x)[5]])
    q = np.array(ql, dtype=float)
    q[5] = -q[3] - q[4]   # rigid four-bar: within 2e-4 rad of tarsus = -(knee + shin) (SDF angles)
    for _ in range(30):
        v, d = (float(z) for z in F(q))
        q[5] -= v / d
        if abs(v) < 1e-13:
            break
    return q[5]


def sample(cm, mj, rng):
    """A random configuration inside the joint limits with the rods closable."""
    q = np.zeros(20)
    q[0:3] = rng.uniform(-1, 1, 3)
    q[3:6] = rng.uniform([-0.5, -0.5, -np.pi], [0.5, 0.5, np.pi])
    for k, s in enumerate(N.SIDES):
        for _ in range(100):
            ql = np.zeros(7)
            for i, c in enumerate(N.LEG_COORDS):
                jid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, "%s_%s" % (s, c))
                lo, hi = mj.jnt_range[jid]
                ql[i] = rng.uniform(lo, hi)
            ql[3] = rng.uniform(-1.6, 0.0)          # knee: the rod closes over this part of the range
            ql[4] = rng.uniform(-0.1, 0.1)          # knee spring deflection
            ql[5] = rigid_tarsus(cm, s, ql) + rng.uniform(-0.1, 0.1)   # heel spring deflection
            if np.isfinite(ql).all() and np.isfinite(np.array(cm.legs[s].closure_fn(ql))).all():
                break
        else:
            raise RuntimeError("sample: no closable configuration of the %s leg in 100 draws" % s)
        q[6 + 7 * k: 13 + 7 * k] = ql
    return q


def eq_violation(mj, d):
    """Max distance between the two anchors of the connect constraints (m)."""
    out = 0.0
    for i in range(mj.neq):
        b1, b2 = mj.eq_obj1id[i], mj.eq_obj2id[i]
        p1 = d.xpos[b1] + d.xmat[b1].reshape(3, 3) @ mj.eq_data[i, 0:3]
        p2 = d.xpos[b2] + d.xmat[b2].reshape(3, 3) @ mj.eq_data[i, 3:6]
        out = max(out, float(np.linalg.norm(p1 - p2)))
    return out


def worse(a, b):
    """max(a, b) with NaN counted as inf."""
    return float("inf") if not np.isfinite(b) else max(a, float(b))


def closure_velocity(mj, d, J):
    """Max over the connect constraints of |(J_anchor1 - J_anchor2) J| (m/s per unit qd): zero when
    the mapped velocities are tangent to MuJoCo's loop closures."""
    out = 0.0
    j1, j2 = np.zeros((3, mj.nv)), np.zeros((3, mj.nv))
    for i in range(mj.neq):
        b1, b2 = mj.eq_obj1id[i], mj.eq_obj2id[i]
        p1 = d.xpos[b1] + d.xmat[b1].reshape(3, 3) @ mj.eq_data[i, 0:3]
        p2 = d.xpos[b2] + d.xmat[b2].reshape(3, 3) @ mj.eq_data[i, 3:6]
        mujoco.mj_jac(mj, d, j1, None, p1, b1)
        mujoco.mj_jac(mj, d, j2, None, p2, b2)
        out = worse(out, np.abs((j1 - j2) @ J).max())
    return out


def rel(a, b):
    """Relative error; NaN or inf anywhere gives inf (so a max over errors cannot hide it)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        return float("inf")
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12))


def compare(cm, mj, n=200, seed=0, progress=True, export=None):
    """Max relative errors (dict); with `export` a list, appends per configuration the MuJoCo-side
    references (q, qd and the mapped MuJoCo quantities) for checking the compiled C."""
    rng = np.random.default_rng(seed)
    mp = Mapping(cm, mj)
    d = mujoco.MjData(mj)
    site = {nm: mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_SITE, nm) for nm in ["left_toe", "left_heel", "right_toe", "right_heel"]}
    pel = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    err = {"mass": rel(cm.mass, float(mj.body_subtreemass[pel])), "com": 0.0, "feet": 0.0, "mass_matrix": 0.0,
           "gravity": 0.0, "coriolis_gravity": 0.0, "contact_jacobian": 0.0,
           "outputs": 0.0, "closure_m": 0.0, "closure_velocity": 0.0}
    M = np.zeros((mj.nv, mj.nv))
    for k in range(n):
        q = sample(cm, mj, rng)
        d.qpos[:] = mp.qpos(q)
        d.qvel[:] = 0
        mujoco.mj_forward(mj, d)
        err["closure_m"] = worse(err["closure_m"], eq_violation(mj, d))
        err["com"] = worse(err["com"], rel(np.array(cm.com(q)).ravel(), d.subtree_com[pel]))
        feet_mj = np.concatenate([d.site_xpos[site[nm]] for nm in ["left_toe", "left_heel", "right_toe", "right_heel"]])
        err["feet"] = worse(err["feet"], rel(np.array(cm.feet(q)).ravel(), feet_mj))
        mujoco.mj_fullM(mj, d, M)
        J = mp.jacobian(q)
        err["closure_velocity"] = worse(err["closure_velocity"], closure_velocity(mj, d, J))
        DJ = J.T @ M @ J
        err["mass_matrix"] = worse(err["mass_matrix"], rel(np.array(cm.D(q)), DJ))
        rec = {"com": d.subtree_com[pel].tolist(), "feet": feet_mj.tolist(), "D": DJ.ravel(order="F").tolist(),
               "G": (J.T @ d.qfrc_bias).tolist()}
        # gravity: MuJoCo's qfrc_bias at qd = 0 is gravity plus nothing else (springs are passive forces)
        err["gravity"] = worse(err["gravity"], rel(np.array(cm.G(q)).ravel(), J.T @ d.qfrc_bias))
        # contact Jacobians and the paper's outputs from MuJoCo's sites and bodies
        mids = {}
        for sd in N.SIDES:
            jt, jh, jr = np.zeros((3, mj.nv)), np.zeros((3, mj.nv)), np.zeros((3, mj.nv))
            mujoco.mj_jacSite(mj, d, jt, None, site[sd + "_toe"])
            mujoco.mj_jacSite(mj, d, jh, None, site[sd + "_heel"])
            fb = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, sd + "_foot")
            mujoco.mj_jacBody(mj, d, None, jr, fb)
            Rf = d.xmat[fb].reshape(3, 3)
            g = cm.legs[sd]
            ref = np.vstack([0.5 * (jt + jh) @ J, np.vstack([g.n1, g.n2]) @ Rf.T @ jr @ J])
            Jc, _ = cm.contact[sd](q, np.zeros(20))
            err["contact_jacobian"] = worse(err["contact_jacobian"], rel(np.array(Jc), ref))
            rec["contact_" + sd] = ref.ravel(order="F").tolist()
            mids[sd] = 0.5 * (d.site_xpos[site[sd + "_toe"]] + d.site_xpos[site[sd + "_heel"]])
        for st, sw in (("left", "right"), ("right", "left")):
            i_st, i_sw = (6, 13) if st == "left" else (13, 6)
            dv = d.site_xpos[site[sw + "_toe"]] - d.site_xpos[site[sw + "_heel"]]
            Rp = d.xmat[pel].reshape(3, 3)
            pitch, roll = np.arcsin(-Rp[2, 0]), np.arctan2(Rp[2, 1], Rp[2, 2])   # R = Rz Ry Rx
            ref = np.concatenate([[pitch, roll, d.qpos[mp.adr[(st, "hip_yaw")]], d.qpos[mp.adr[(sw, "hip_yaw")]],
                                   np.linalg.norm(d.subtree_com[pel] - mids[st])], mids[sw] - mids[st],
                                  [np.arctan2(-dv[2], np.hypot(dv[0], dv[1]))]])
            h0 = np.array(cm.outputs[st](q, np.zeros(20))[0]).ravel()
            err["outputs"] = worse(err["outputs"], rel(h0, ref))
            rec["outputs_" + st] = ref.tolist()
        # Coriolis and gravity along a path q + t qd (qdd = 0): MuJoCo's qvel and qacc by differences
        qd = rng.uniform(-1.5, 1.5, 20)
        v, a = mp.path_derivatives(q, qd)
        d.qvel[:] = v
        mujoco.mj_forward(mj, d)
        mujoco.mj_fullM(mj, d, M)
        ref = J.T @ (M @ a + d.qfrc_bias)
        err["coriolis_gravity"] = worse(err["coriolis_gravity"], rel(np.array(cm.Cqd(q, qd) + cm.G(q)).ravel(), ref))
        if export is not None:
            rec.update({"q": q.tolist(), "qd": qd.tolist(), "CqdG": ref.tolist()})
            export.append(rec)
        if progress and (k + 1) % 50 == 0:
            print("check: %d/%d configurations" % (k + 1, n), file=sys.stderr, flush=True)
    return err


def drop_test(mj, seconds=3.0, height=0.1):
    """Zero torque, from the "stand" keyframe raised by `height`: (max closure violation m, finite)."""
    d = mujoco.MjData(mj)
    mujoco.mj_resetDataKeyframe(mj, d, mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_KEY, "stand"))
    d.qpos[2] += height
    mujoco.mj_forward(mj, d)
    worst = 0.0
    for _ in range(int(seconds / mj.opt.timestep)):
        mujoco.mj_step(mj, d)
        if not np.isfinite(d.qpos).all():
            return worst, False
        worst = worse(worst, eq_violation(mj, d))
    return worst, True


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mtc_codegen.model.check")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--export", metavar="FILE", help="also write the configurations and MuJoCo references (JSON)")
    a = ap.parse_args(argv)
    try:
        cm = cassie.load()
    except SdfError as e:
        print("mtc model check: error: %s" % e, file=sys.stderr)
        return 2
    mj = mujoco_model.load(meshes=False)
    exp = [] if a.export else None
    err = compare(cm, mj, a.n, a.seed, export=exp)
    viol, finite = drop_test(mj)
    res = {"configurations": a.n, "mass_kg": cm.mass, "rel_error": err,
           "drop_test": {"max_closure_violation_m": viol, "finite": finite}}
    rel_keys = ["mass", "com", "feet", "mass_matrix", "gravity", "coriolis_gravity", "contact_jacobian", "outputs"]
    mx = max(err[k] for k in rel_keys)
    res["max_rel_error"] = mx
    if a.export:
        with open(a.export, "w") as fh:
            json.dump({"mass_kg": float(mj.body_subtreemass[1]), "configurations": exp}, fh)
    if a.json:
        print(json.dumps(res, indent=2, sort_keys=True))
    else:
        print("configurations: %d (random, loop closures satisfied)" % a.n)
        print("total mass: %.4f kg" % cm.mass)
        for k in rel_keys:
            print("%-17s max rel error %.3e" % (k, err[k]))
        print("closure residual of the mapped configurations: %.3e m, of their velocities %.3e m/s per unit qd"
              % (err["closure_m"], err["closure_velocity"]))
        print("drop test (3 s, zero torque, from 0.1 m): max loop-closure violation %.3e m, %s" % (viol, "finite" if finite else "NOT FINITE"))
        print("max_rel_error: %.3e" % mx)
    ok = finite and viol < 1e-3 and err["closure_m"] < 1e-6 and err["closure_velocity"] < 1e-6
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
