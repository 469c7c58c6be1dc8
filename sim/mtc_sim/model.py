"""The robot model in a scene: loads the Cassie MJCF (``generated/model/cassie.xml``), finds its joints
by name, adds the IMU, the payload and the terrain, and compiles one ``MjModel``.

Names looked up (``left_``/``right_`` prefix, ``_joint`` suffix or ``-`` spelling also accepted):
motors ``hip_roll``, ``hip_yaw``, ``hip_pitch``, ``knee``, ``toe``; joint encoders ``shin`` (knee spring),
``tarsus`` (ankle), and the toe joint itself (Cassie's foot encoder); the floating base on body ``pelvis``.
Torques go to the motor joints as joint-side generalized forces (``qfrc_applied``); actuators of the
file, if any, stay at zero control. Feet: robot bodies whose name contains ``toe`` or ``foot``.
The physics step is 0.5 ms (2 kHz), the robot's control period.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import mujoco
import numpy as np

from . import scenes

DT = 0.0005
MOTOR_ROLES = ("hip_roll", "hip_yaw", "hip_pitch", "knee", "toe")
ENCODER_ROLES = ("shin", "tarsus", "toe")  # leg block +150: shin, tarsus, foot (toe joint)
ALIASES = {
    "hip_roll": ("hip_roll", "hip_abduction", "roll"),
    "hip_yaw": ("hip_yaw", "hip_rotation", "yaw"),
    "hip_pitch": ("hip_pitch", "hip_flexion", "pitch"),
    "knee": ("knee",),
    "toe": ("toe", "foot"),
    "shin": ("shin", "knee_spring", "knee_shin"),
    "tarsus": ("tarsus", "ankle", "shin_tarsus"),
}
SIDES = ("left", "right")
PELVIS_NAMES = ("pelvis", "base", "torso")


def default_model_path() -> str:
    root = os.environ.get("MTC_ROOT") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    return os.path.join(root, "generated", "model", "cassie.xml")


def _joint_candidates(side, role):
    for a in ALIASES[role]:
        for base in ("%s_%s" % (side, a), "%s-%s" % (side, a.replace("_", "-"))):
            yield base
            yield base + "_joint"
            yield base + "-joint"


def find_joint(m: mujoco.MjModel, side: str, role: str) -> int:
    names = {m.joint(i).name: i for i in range(m.njnt)}
    for c in _joint_candidates(side, role):
        if c in names:
            return names[c]
    raise KeyError("no %s %s joint (tried %s)" % (side, role, ", ".join(list(_joint_candidates(side, role))[:4])))


@dataclass
class Robot:
    """Indices into the compiled model (everything the simulator reads or writes per step)."""
    motor_jnt: np.ndarray  # (10,) joint ids, torque order
    motor_qadr: np.ndarray
    motor_dadr: np.ndarray
    enc_qadr: np.ndarray  # (2, 3) shin, tarsus, toe
    enc_dadr: np.ndarray
    pelvis: int  # body id
    base_qadr: int  # freejoint qpos address (pos 3, quat 4)
    base_dadr: int
    robot_body: np.ndarray  # (nbody,) bool
    geom_foot_side: np.ndarray  # (ngeom,) -1 not a foot, 0 left, 1 right
    geom_robot: np.ndarray  # (ngeom,) bool
    geom_terrain: np.ndarray  # (ngeom,) bool
    imu_quat: int  # sensordata addresses
    imu_gyro: int
    imu_accel: int
    payload_kg: float
    spawn: scenes.Spawn


def _find_pelvis(spec: mujoco.MjSpec):
    for n in PELVIS_NAMES:
        b = spec.body(n)
        if b is not None:
            return b
    for b in spec.worldbody.bodies:
        if b.joints and b.joints[0].type == mujoco.mjtJoint.mjJNT_FREE:
            return b
    raise KeyError("no pelvis body (named pelvis, or a free body under the world)")


def build(robot_xml: str, scene: str, seed: int = 0, overrides: dict | None = None,
          payload_kg: float = 0.0, friction_scale: float = 1.0, gantry: bool = False):
    """Compiles robot + scene. Returns (MjModel, Robot). Raises KeyError/ValueError on bad input."""
    if not os.path.isfile(robot_xml):
        raise FileNotFoundError("%s: robot model not found (run `mtc gen`, or pass --model)" % robot_xml)
    spec = mujoco.MjSpec.from_file(robot_xml)
    spec.option.timestep = DT
    for g in list(spec.worldbody.geoms):  # the scene brings its own ground
        spec.delete(g)
    pelvis = _find_pelvis(spec)
    if not pelvis.joints or pelvis.joints[0].type != mujoco.mjtJoint.mjJNT_FREE:
        raise ValueError("%s: body %s has no free joint" % (robot_xml, pelvis.name))
    pelvis.sleep = mujoco.mjtSleepPolicy.mjSLEEP_NEVER
    site = spec.site("imu")  # the model's VectorNav site, else the pelvis origin
    if site is None:
        site = pelvis.add_site()
        site.name = "imu"
    for kind, name in ((mujoco.mjtSensor.mjSENS_FRAMEQUAT, "mtc_imu_quat"),
                       (mujoco.mjtSensor.mjSENS_GYRO, "mtc_imu_gyro"),
                       (mujoco.mjtSensor.mjSENS_ACCELEROMETER, "mtc_imu_accel")):
        s = spec.add_sensor()
        s.name, s.type = name, kind
        s.objtype, s.objname = mujoco.mjtObj.mjOBJ_SITE, site.name
    if payload_kg > 0:  # a 0.2 m box strapped on top of the pelvis
        b = pelvis.add_body()
        b.name = "mtc_payload"
        b.pos = [0.0, 0.0, 0.1]
        g = b.add_geom()
        g.name = "mtc_payload_geom"
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = [0.1, 0.1, 0.05]
        g.mass = payload_kg
        g.contype, g.conaffinity = 0, 0
    if gantry:  # the pelvis welded to the world where it spawns (set by place()), like a test gantry
        e = spec.add_equality()
        e.name = "mtc_gantry"
        e.type = mujoco.mjtEq.mjEQ_WELD
        e.objtype = mujoco.mjtObj.mjOBJ_BODY
        e.name1, e.name2 = "world", pelvis.name
    spawn = scenes.build_terrain(spec, scene, seed, overrides)
    for g in spec.geoms:  # terrain decides the contact parameters (friction, solref, solimp)
        if g.name.startswith(("terrain_", "loose_")):
            g.priority = 1
    m = spec.compile()

    motor = [find_joint(m, s, r) for s in SIDES for r in MOTOR_ROLES]
    enc = [[find_joint(m, s, r) for r in ENCODER_ROLES] for s in SIDES]
    pid = m.body(pelvis.name).id
    base_j = m.body_jntadr[pid]
    robot_body = np.zeros(m.nbody, bool)
    for b in range(1, m.nbody):
        r = b
        while r != 0 and r != pid:
            r = m.body_parentid[r]
        robot_body[b] = r == pid
    foot_side = -np.ones(m.ngeom, int)
    geom_robot = robot_body[m.geom_bodyid]
    geom_terrain = np.zeros(m.ngeom, bool)
    for gi in range(m.ngeom):
        name = m.geom(gi).name
        geom_terrain[gi] = name.startswith(("terrain_", "loose_"))
        if geom_robot[gi]:
            b = m.geom_bodyid[gi]
            while b != 0:  # the geom belongs to a foot if it or an ancestor below the hip is a foot body
                bn = m.body(b).name.lower()
                if "toe" in bn or "foot" in bn:
                    side = 0 if "left" in bn else 1 if "right" in bn else -1
                    foot_side[gi] = side
                    break
                b = m.body_parentid[b]
    if friction_scale != 1.0:
        m.geom_friction[geom_terrain, 0] *= friction_scale
    adr = lambda n: int(m.sensor_adr[m.sensor(n).id])
    jq = lambda j: int(m.jnt_qposadr[j])
    jd = lambda j: int(m.jnt_dofadr[j])
    rob = Robot(
        motor_jnt=np.array(motor), motor_qadr=np.array([jq(j) for j in motor]),
        motor_dadr=np.array([jd(j) for j in motor]),
        enc_qadr=np.array([[jq(j) for j in e] for e in enc]), enc_dadr=np.array([[jd(j) for j in e] for e in enc]),
        pelvis=pid, base_qadr=jq(base_j), base_dadr=jd(base_j), robot_body=robot_body,
        geom_foot_side=foot_side, geom_robot=geom_robot, geom_terrain=geom_terrain,
        imu_quat=adr("mtc_imu_quat"), imu_gyro=adr("mtc_imu_gyro"), imu_accel=adr("mtc_imu_accel"),
        payload_kg=payload_kg, spawn=spawn)
    return m, rob


def stand_angles() -> dict:
    """{role: (left, right)} of the nominal standing pose in the model's (SDF) angles: codegen/cassie.yaml's
    ``stand`` (robot convention) through :mod:`mtc_sim.wire`'s inverse. For models without a ``stand`` key."""
    from . import robot as R
    from .wire import joint_to_model
    return {role: tuple(joint_to_model(leg, j, R.STAND_WIRE[leg, j]) for leg in (0, 1))
            for j, role in enumerate(R.LEG_JOINTS)}


def keyframe_id(m: mujoco.MjModel) -> int:
    for name in ("stand", "home", "standing"):
        k = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, name)
        if k >= 0:
            return k
    return -1


def initial_qpos(m: mujoco.MjModel) -> np.ndarray:
    """The standing pose: keyframe ``stand``/``home`` if the model has one (generated/model/cassie.xml's
    ``stand``: standing on z = 0, springs at their static deflection), else :func:`stand_angles` with the
    loop closures left to :func:`place`."""
    k = keyframe_id(m)
    if k >= 0:
        return m.key_qpos[k].copy()
    q = m.qpos0.copy()
    st = stand_angles()
    for leg, side in enumerate(SIDES):
        for role, v in st.items():
            try:
                j = find_joint(m, side, role)
            except KeyError:
                continue
            q[m.jnt_qposadr[j]] = v[leg]
        for name, v in (("toe_crank", st["toe"][leg]), ("plantar_rod", -st["toe"][leg])):  # four-bar initial guess
            j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "%s_%s" % (side, name))
            if j >= 0:
                q[m.jnt_qposadr[j]] = v
    return q


def solve_closures(m, d, free_dof, iters=50, tol=1e-9):
    """Solves the equality constraints (achilles and plantar rod closures) for the dofs ``free_dof`` by
    damped Gauss-Newton on the constraint residual (``efc_pos`` of the equality rows); other joints keep
    their positions. Returns the remaining violation (m)."""
    jac = m.opt.jacobian
    m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    try:
        for _ in range(iters):
            mujoco.mj_forward(m, d)
            rows = d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
            r = d.efc_pos[:d.nefc][rows]
            if r.size == 0 or np.abs(r).max() < tol:
                break
            J = d.efc_J[:d.nefc * m.nv].reshape(d.nefc, m.nv)[rows][:, free_dof]
            dv = np.zeros(m.nv)
            dv[free_dof] = -np.linalg.solve(J.T @ J + 1e-6 * np.eye(J.shape[1]), J.T @ r)
            n = np.linalg.norm(dv)
            if n > 0.2:  # trust region: stay on the branch near the initial guess
                dv *= 0.2 / n
            mujoco.mj_integratePos(m, d.qpos, dv, 1.0)
    finally:
        m.opt.jacobian = jac
    d.qvel[:] = 0
    mujoco.mj_forward(m, d)
    return equality_violation(m, d)


def lowest_robot_point(m, d, rob: Robot) -> float:
    """Lowest z (m) of the robot's collision geoms (corners of their local bounding boxes)."""
    zmin = math.inf
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    for g in np.nonzero(rob.geom_robot & ((m.geom_contype != 0) | (m.geom_conaffinity != 0)))[0]:
        c, h = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
        pts = (c + signs * h) @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
        zmin = min(zmin, float(pts[:, 2].min()))
    return zmin


FOOT_SITES = ("left_toe", "left_heel", "right_toe", "right_heel")


def place(m, d, rob: Robot, clearance: float = 0.0):
    """Resets ``d`` to the standing pose at the spawn point (pelvis above (x, y), heading yaw).

    ``clearance`` 0: standing on the terrain. The ``stand`` keyframe stands in static equilibrium on z = 0,
    so the robot is raised by the highest terrain point under its toe and heel sites (on flat ground: the
    exact equilibrium, contact penetration included; on a slope the uphill end touches). ``clearance`` > 0
    (drops), or a model without those sites: the lowest robot point ``clearance`` above the spawn height."""
    mujoco.mj_resetData(m, d)
    d.qpos[:] = initial_qpos(m)
    sp = rob.spawn
    a = rob.base_qadr
    if m.neq and keyframe_id(m) < 0:
        # hold base, motors, springs; solve the rod balls and cranks, then let the tarsus settle too
        held = set(range(rob.base_dadr, rob.base_dadr + 6)) | set(rob.motor_dadr) | set(rob.enc_dadr[:, 0].tolist())
        held |= set(np.nonzero(~rob.robot_body[m.dof_bodyid])[0].tolist())  # loose terrain bodies
        springs = {int(m.jnt_dofadr[j]) for j in range(m.njnt) if m.jnt_stiffness[j] > 0}
        tarsus = set(rob.enc_dadr[:, 1].tolist())
        solve_closures(m, d, np.array(sorted(set(range(m.nv)) - held - springs - tarsus)))
        solve_closures(m, d, np.array(sorted(set(range(m.nv)) - held - springs)))
    key_z = float(d.qpos[a + 2]) if keyframe_id(m) >= 0 else None
    d.qpos[a:a + 2] = [sp.x, sp.y]
    q = np.zeros(4)
    mujoco.mju_mulQuat(q, np.array([math.cos(sp.yaw / 2), 0, 0, math.sin(sp.yaw / 2)]), d.qpos[a + 3:a + 7].copy())
    d.qpos[a + 3:a + 7] = q
    mujoco.mj_kinematics(m, d)
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n) for n in FOOT_SITES]
    if clearance > 0 or key_z is None or min(sites) < 0:
        d.qpos[a + 2] += sp.z + clearance - lowest_robot_point(m, d, rob)
    else:
        d.qpos[a + 2] = key_z + max(terrain_height(m, d, *d.site_xpos[s][:2]) for s in sites)
    e = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, "mtc_gantry")
    if e >= 0:  # weld the pelvis where it is now: anchor 0, relative pose = pelvis pose in the world
        m.eq_data[e, :3] = 0
        m.eq_data[e, 3:6] = d.qpos[a:a + 3]
        m.eq_data[e, 6:10] = d.qpos[a + 3:a + 7]
        m.eq_data[e, 10] = 1.0
    mujoco.mj_forward(m, d)


def terrain_height(m, d, x: float, y: float = 0.0) -> float:
    """Terrain height (m) at (x, y): a ray from 10 m up that sees only the terrain geom group."""
    groups = np.zeros(6, np.uint8)
    groups[scenes.TERRAIN_GROUP] = 1
    gid = np.zeros(1, np.int32)
    dist = mujoco.mj_ray(m, d, np.array([x, y, 10.0]), np.array([0.0, 0.0, -1.0]), groups, 1, -1, gid)
    if dist < 0:
        raise ValueError("no terrain under x = %g m, y = %g m" % (x, y))
    return 10.0 - dist


def terrain_spawn(m, d, x: float) -> scenes.Spawn:
    """A spawn point at x on the terrain (facing +x)."""
    mujoco.mj_kinematics(m, d)
    return scenes.Spawn(x=x, y=0.0, z=terrain_height(m, d, x))


def equality_violation(m, d) -> float:
    """Largest constraint violation of the model's equality constraints (loop closures), m or rad."""
    rows = d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    gantry = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, "mtc_gantry")
    if gantry >= 0:
        rows &= d.efc_id[:d.nefc] != gantry
    return float(np.abs(d.efc_pos[:d.nefc][rows]).max()) if rows.any() else 0.0
