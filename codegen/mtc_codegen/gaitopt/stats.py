"""`mtc gait stats`: figures of a gait a controller has to track on the robot (issue 11).

Per gait, over its right-stance step (the left one is its mirror image, or for FROST files the same
step relabeled), from the sampled states (q, dq) and motor torques:

- pelvis height: pelvis z above the stance foot-line midpoint (ours; the stance foot is at the
  origin) or above FROST's ground z = 0 (our model's foot points, placed with FROST's joint angles,
  sit 1.2 cm above it), m; CoM height likewise;
- stance knee range in the robot's (wire) convention, rad (extension stop -0.6458);
- peak motor joint speed as a ratio of the motor's zero-torque speed (DESIGN.md "Motors and
  sensors": 12.1, 8.5, 11.5 rad/s), and which motor; peak knee speed, rad/s;
- peak torque as a ratio of the speed-dependent limit min(u_max, 2 u_max (1 - |w| / w_max));
- stance toe torque range (N m, joint side);
- swing clearance: highest point of the swing foot's lower end (min of toe and heel z) above the
  stance foot (both by our model's kinematics), m; step length and width at the end of the step (swing minus stance foot-line
  midpoints, m); CoM height range above the stance foot, m;
- cost of transport: integral of sum_i |u_i w_i| dt over the step / (m g d), d the step length
  (mechanical, positive and negative work counted; none when marching).

Inputs: an mtc-gait/1 library whose samples carry `u` (our optimized gaits), or the UMich raw FROST
library (`GaitLibrary_v1.mat`: `states.x`, `dx` 22 x 21, `inputs.u` 10 x 21). The FROST layout, read
from the file (../shared/fixtures/README.md): base x, y, z and three angles (3 and 5 flip sign at the
relabeling, 4 is the pitch), then per leg (left at 6, right at 14) a coordinate that is zero in every
sample, hip roll, hip yaw, hip pitch, knee, shin, tarsus, toe, in the robot's convention; `inputs.u`
are motor-side torques (joint side = gear x u: the stance toe then carries about 0.5 N m as the
issue quotes), order left (roll, yaw, pitch, knee, toe) then right.
"""
import json
import math

import numpy as np

STANCE_TOE = 9          # right toe motor (protocol order)
KNEE = 3


def _facts():
    from mtc_codegen import robot
    return robot.load()


def _kin():
    """CasADi Functions of the control model: feet (toe L, heel L, toe R, heel R), CoM."""
    import casadi as ca
    from mtc_codegen.model import cassie
    m = cassie.load()
    q = ca.MX.sym("q", 20)
    return ca.Function("kin", [q], [m.feet(q), m.com(q)]).expand(), m.mass


def frost_to_model(x, rb):
    """A UMich 22-coordinate state (robot convention) as our 20 model coordinates."""
    q = np.zeros(20)
    q[0:6] = x[0:6]
    for leg, a in enumerate((6, 14)):
        for j in range(7):
            q[6 + 7 * leg + j] = rb.to_model(leg, j, x[a + 1 + j])
    return q


def _figures(rb, kin, mass, t, Q, DQ, U, knee_wire, ground=None):
    """The figures of one right-stance step: Q, DQ (n x 20, model), U (n x 10, joint side)."""
    from .robot import MOTOR_JOINT
    coords = np.array([6 + 7 * leg + j for leg in range(2) for j in MOTOR_JOINT])
    W = DQ[:, coords]
    w0 = np.asarray(rb.no_load_speed)
    tmax = np.asarray(rb.torque_limit)
    lim = np.minimum(tmax, np.maximum(0.0, 2 * tmax * (1 - np.abs(W) / w0)))
    speed_ratio = np.abs(W) / w0
    torque_ratio = np.where(lim > 0, np.abs(U) / np.maximum(lim, 1e-12), np.where(np.abs(U) > 0, np.inf, 0.0))
    motor = ["hip_roll", "hip_yaw", "hip_pitch", "knee", "toe"]
    mnames = ["left_" + n for n in motor] + ["right_" + n for n in motor]
    feet, com = [], []
    for q in Q:
        f, c = kin(q)
        feet.append(np.asarray(f).ravel())
        com.append(np.asarray(c).ravel())
    feet, com = np.array(feet), np.array(com)
    mid_st = (feet[:, 6:9] + feet[:, 9:12]) / 2
    foot = mid_st[0][2]
    ground = foot if ground is None else ground
    low_sw = np.minimum(feet[:, 2], feet[:, 5])
    mid_sw_end = (feet[-1, 0:3] + feet[-1, 3:6]) / 2
    step = mid_sw_end - mid_st[-1]
    P = np.abs(U * W).sum(axis=1)
    work = float(np.sum((P[1:] + P[:-1]) / 2 * np.diff(t)))
    d = abs(step[0])
    iw, iu = np.unravel_index(np.argmax(speed_ratio), speed_ratio.shape), np.unravel_index(np.argmax(torque_ratio), torque_ratio.shape)
    return {
        "pelvis_height": [float((Q[:, 2] - ground).min()), float((Q[:, 2] - ground).max())],
        "stance_knee_robot": [float(knee_wire.min()), float(knee_wire.max())],
        "peak_speed_ratio": float(speed_ratio.max()), "peak_speed_motor": mnames[iw[1]],
        "peak_knee_speed": float(np.abs(W[:, [KNEE, 5 + KNEE]]).max()),
        "peak_hip_pitch_speed": float(np.abs(W[:, [2, 7]]).max()),
        "peak_torque_ratio": float(torque_ratio.max()), "peak_torque_motor": mnames[iu[1]],
        "stance_toe_torque": [float(U[:, STANCE_TOE].min()), float(U[:, STANCE_TOE].max())],
        "swing_clearance": float((low_sw - foot).max()),
        "step_length": float(step[0]), "step_width": float(step[1]),
        "com_height": [float((com[:, 2] - ground).min()), float((com[:, 2] - ground).max())],
        "cost_of_transport": (work / (mass * 9.81 * d)) if d > 1e-3 else None,
    }


def library_stats(path):
    """Figures of every gait of an mtc-gait/1 file (samples with `u`); [(velocity, figures)]."""
    with open(path) as f:
        lib = json.load(f)
    rb = _facts()
    kin, mass = _kin()
    out = []
    for k, g in enumerate(lib["gaits"]):
        s = g["right"].get("samples")
        if not s or "u" not in s:
            raise ValueError("%s: gaits[%d].right.samples: no motor torques `u` (stats need an optimized gait's samples)" % (path, k))
        t, Q, DQ, U = (np.asarray(s[n], float) for n in ("t", "q", "dq", "u"))
        knee = np.array([rb.to_wire(1, KNEE, v) for v in Q[:, 6 + 7 + KNEE]])
        out.append((g["velocity"], _figures(rb, kin, mass, t, Q, DQ, U, knee)))
    return out


def frost_stats(path):
    """Figures of every gait of a raw FROST library (UMich GaitLibrary_v1.mat)."""
    import scipy.io as sio
    m = sio.loadmat(path)
    if "GaitLibrary" not in m:
        raise ValueError("%s: no GaitLibrary cell (stats read raw FROST libraries with states)" % path)
    rb = _facts()
    kin, mass = _kin()
    gear = np.asarray(rb.gear)
    out = []
    L = m["GaitLibrary"]
    for k in range(L.size):
        g = L.flat[k]
        vel = [float(v) for v in np.asarray(g["velocity"][0, 0]).ravel()]
        opt = g["opt"][0, 0]
        st = opt["states"][0, 0][0, 0]
        x, dx = st["x"][0, 0], st["dx"][0, 0]
        u = opt["inputs"][0, 0][0, 0]["u"][0, 0]
        t = np.asarray(opt["tspan"][0, 0][0, 0], float).ravel()
        Q = np.array([frost_to_model(x[:, i], rb) for i in range(x.shape[1])])
        DQ = np.zeros_like(Q)
        for i in range(x.shape[1]):
            DQ[i, 0:6] = dx[0:6, i]
            for leg, a in enumerate((6, 14)):
                for j in range(7):
                    DQ[i, 6 + 7 * leg + j] = rb.wire_sign[leg][j] * dx[a + 1 + j, i]
        U = (u * gear[:, None]).T
        # motor torques in the model's sign: the wire sign of each motor's joint
        from .robot import MOTOR_JOINT
        sign = np.array([rb.wire_sign[leg][j] for leg in range(2) for j in MOTOR_JOINT])
        out.append((vel, _figures(rb, kin, mass, t, Q, DQ, U * sign, x[14 + 1 + KNEE, :], ground=0.0)))
    return out


def stats(path):
    return frost_stats(path) if str(path).endswith(".mat") else library_stats(path)


def _r(a):
    return "%.2f..%.2f" % tuple(a)


def table(rows, name):
    lines = ["%s: per gait (right-stance step)" % name,
             "| v (m/s) | pelvis h (m) | stance knee, robot (rad) | peak speed / envelope | peak knee speed (rad/s) | peak torque / limit "
             "| stance toe torque (N m) | swing clearance (m) | step length, width (m) | CoM h (m) | CoT |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for v, f in rows:
        cot = "-" if f["cost_of_transport"] is None else "%.2f" % f["cost_of_transport"]
        lines.append("| %s | %s | %s | %.2f (%s) | %.1f | %.2f (%s) | %s | %.3f | %.3f, %.3f | %s | %s |" % (
            ", ".join("%g" % x for x in v) or "-", _r(f["pelvis_height"]), _r(f["stance_knee_robot"]), f["peak_speed_ratio"],
            f["peak_speed_motor"], f["peak_knee_speed"], f["peak_torque_ratio"], f["peak_torque_motor"],
            "%.1f..%.1f" % tuple(f["stance_toe_torque"]), f["swing_clearance"], f["step_length"], f["step_width"], _r(f["com_height"]), cot))
    return "\n".join(lines)
