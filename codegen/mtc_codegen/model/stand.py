"""The `stand` keyframe of generated/model/cassie.xml: Cassie standing on flat ground at the nominal
standing pose, springs at their static deflection.

World frame W: z up, the ground is the plane z = 0, gravity -9.81 m/s^2 on z. Angles in the model's
(SDF) convention, the MuJoCo joints' (`mtc_codegen.robot` converts the robot's).

1. Start pose (control model, CasADi Newton): the ten motors at codegen/cassie.yaml's `stand` (DESIGN.md's
   nominal standing pose, robot convention, `robot.stand_model`), shin 0, each tarsus on the rigid
   closure (heel spring at rest, phi = 0), and the pelvis pitch and height that put the left foot line
   level with its capsule on z = 0; the right foot follows (the legs are mirror images, `mirror`).
2. Settle (MuJoCo, this model, its contacts): the ten motor joints held at their angles by joint
   equality constraints, the knee springs (shin) and heel springs free, extra damping on every other
   DoF, for `SETTLE_S`: the static equilibrium on the ground. MuJoCo's friction is soft, so a loaded
   foot creeps (about 1e-5 m/s after the settle); the speed left is reported and must stay below
   `SPEED_TOL`. The achilles rods' spin about their own axis is free (no stiffness, 3.8e-6 kg m^2) and
   left out of that check.
3. Keyframe: that state with the motors snapped to their exact angles (the constraints held them to
   ~1e-7 rad) and the pelvis moved to x = y = 0, rounded to 1e-7; `ctrl` holds the joint-side motor
   torques (N m, protocol order) that hold it (the equality constraints' forces).

The settle is deterministic: a fixed number of MuJoCo steps from a fixed start, rounded to 1e-7.
"""
import casadi as ca
import mujoco
import numpy as np

from .. import robot
from . import names as N

SETTLE_S = 4.0          # simulated settle time (s), a fixed number of steps
SPEED_TOL = 1e-3        # m/s, rad/s: largest speed left after the settle (rod spins excluded)
EXTRA_DAMPING = {"base_lin": 200.0, "base_rot": 20.0, "other": 2.0}   # N s/m, N m s/rad during the settle
ROUND = 7               # decimals kept in the keyframe (1e-7 m, rad: far below the encoders' resolution)


class StandError(RuntimeError):
    """The settle did not converge or the robot did not stay on its feet."""


def start_pose(cm):
    """Control coordinates (20) of step 1 (see the module doc) and the pelvis pitch found (rad)."""
    rb = robot.load()
    x = ca.SX.sym("x", 4)   # base z, base pitch, left tarsus, right tarsus
    q = ca.SX.zeros(20)
    q[2], q[4] = x[0], x[1]
    for leg in range(2):
        for j in range(7):
            q[6 + 7 * leg + j] = rb.stand_model(leg, j)
        q[6 + 7 * leg + 5] = x[2 + leg]
    f = cm.feet(q)
    tl, hl = f[0:3], f[3:6]
    r = ca.vertcat(cm.legs["left"].heel_phi(q[6:13]), cm.legs["right"].heel_phi(q[13:20]), tl[2] - hl[2],
                   0.5 * (tl[2] + hl[2]) - cm.legs["left"].foot_radius)
    guess = [0.95, 0.0, rb.stand_model(0, 5), rb.stand_model(1, 5)]
    sol = np.array(ca.rootfinder("stand", "newton", ca.Function("r", [x], [r]))(ca.DM(guess))).ravel()
    return np.array(ca.Function("q", [x], [q])(sol)).ravel(), float(sol[1])


def _motor_joints():
    return ["%s_%s" % (s, m[0]) for s in N.SIDES for m in N.MOTORS]


def settle(xml, qpos0):
    """Step 2: (qpos, holding torques (10), report dict). `xml` is the model without the keyframe."""
    spec = mujoco.MjSpec.from_string(xml)
    targets = {}
    mj0 = spec.compile()
    for jn in _motor_joints():
        targets[jn] = float(qpos0[mj0.jnt_qposadr[mj0.joint(jn).id]])
        e = spec.add_equality()
        e.name, e.type, e.objtype, e.name1 = "hold_" + jn, mujoco.mjtEq.mjEQ_JOINT, mujoco.mjtObj.mjOBJ_JOINT, jn
        data = np.zeros(len(e.data))
        data[0] = targets[jn]
        e.data = data
        e.solref = [0.001, 1.0]
        e.solimp = [0.9999, 0.9999, 0.001, 0.5, 2.0]
    m = spec.compile()
    d = mujoco.MjData(m)
    motor_dof = [int(m.jnt_dofadr[m.joint(jn).id]) for jn in _motor_joints()]
    base = int(m.jnt_dofadr[m.joint("pelvis").id])
    extra = np.full(m.nv, EXTRA_DAMPING["other"])
    extra[base:base + 3] = EXTRA_DAMPING["base_lin"]
    extra[base + 3:base + 6] = EXTRA_DAMPING["base_rot"]
    extra[motor_dof] = 0.0
    m.dof_damping[:] += extra
    d.qpos[:] = qpos0
    mujoco.mj_forward(m, d)
    steps = int(round(SETTLE_S / m.opt.timestep))
    for _ in range(steps):
        mujoco.mj_step(m, d)
    spin = np.zeros(m.nv, bool)
    for j in range(m.njnt):
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            spin[m.jnt_dofadr[j]:m.jnt_dofadr[j] + 3] = True
    left = float(np.abs(d.qvel[~spin]).max())
    if not left < SPEED_TOL:
        raise StandError("stand: no static equilibrium after %.1f s of settling (speed left %.2e)" % (SETTLE_S, left))
    mujoco.mj_forward(m, d)
    hold = np.zeros(10)
    eq_rows = d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    for i, jn in enumerate(_motor_joints()):
        eid = m.equality("hold_" + jn).id
        rows = np.nonzero(eq_rows & (d.efc_id[:d.nefc] == eid))[0]
        # a joint equality's Jacobian row is +1 on the joint's dof: its force is the torque that holds it
        hold[i] = float(d.efc_force[rows].sum())
    q = d.qpos.copy()
    snap = max(abs(q[m.jnt_qposadr[m.joint(jn).id]] - t) for jn, t in targets.items())
    for jn, t in targets.items():
        q[m.jnt_qposadr[m.joint(jn).id]] = t
    a = int(m.jnt_qposadr[m.joint("pelvis").id])
    q[a:a + 2] = 0.0
    contacts = [d.contact[i] for i in range(d.ncon)]
    rep = dict(settle_s=float(d.time), motor_snap=float(snap), speed_left=left,
               penetration=float(max((-c.dist for c in contacts), default=0.0)), contacts=len(contacts),
               floor_only=all(m.geom(c.geom[0]).name == "floor" or m.geom(c.geom[1]).name == "floor" for c in contacts))
    return np.round(q, ROUND), np.round(hold, 4), rep


def keyframe(cm, xml):
    """(qpos, ctrl, report) of the `stand` keyframe (see the module doc)."""
    q20, pitch0 = start_pose(cm)
    from .check import Mapping
    mj = mujoco.MjModel.from_xml_string(xml)
    q, hold, rep = settle(xml, Mapping(cm, mj).qpos(q20))
    if rep["contacts"] < 2 or not rep["floor_only"]:
        raise StandError("stand: the settled robot touches the ground with %d contacts (floor only: %s)"
                         % (rep["contacts"], rep["floor_only"]))
    rep["start_pitch"] = pitch0
    rep["start_z"] = float(q20[2])
    return q, hold, rep


def summary(xml, q):
    """(pelvis z, left shin, right shin, left heel spring, right heel spring) of a MuJoCo qpos."""
    m = mujoco.MjModel.from_xml_string(xml)
    at = lambda n: float(q[m.jnt_qposadr[m.joint(n).id]])
    return (float(q[m.jnt_qposadr[m.joint("pelvis").id] + 2]), at("left_shin"), at("right_shin"),
            at("left_heel_spring"), at("right_heel_spring"))
