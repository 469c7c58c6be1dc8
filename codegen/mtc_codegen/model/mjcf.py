"""Writes the MuJoCo model (MJCF) of the full Cassie mechanism from the parsed SDF.

The tree (per leg): hip_roll -> hip_yaw -> hip_pitch -> {achilles_rod (ball), knee -> shin -> tarsus ->
{heel_spring, toe_crank -> plantar_rod, foot}}. Two loops per leg are closed by `connect` equality
constraints at the SDF's closing joints: achilles rod end to heel spring (SDF revolute
`*-achilles-spring-joint`) and plantar rod end to foot (SDF ball `*-plantar-foot-joint`). The rod spin
about its own axis is free (its inertia about that axis is 3.8e-6 kg m^2).

Contacts: every collision geom touches the terrain (contype bit 1; terrain geoms have conaffinity 1).
The shin, tarsus and foot geoms also collide across the legs (DESIGN.md "Motors and sensors"): class
`collision_left` has contype 1|2 and conaffinity 4, `collision_right` contype 1|4 and conaffinity 2, so
a left geom meets a right one, never one of its own leg, the pelvis or the hips.

The IMU site `imu` sits where codegen/cassie.yaml puts the VectorNav (pelvis frame, axes aligned).

Joint angles are the SDF's: zero = the SDF pose, axes and limits from the SDF. Springs are joint
stiffness (`stiffness`, `springref` 0). Motors use the joint-side convention: `gear="1"`, ctrl and
ctrlrange in joint-side N m (what the UDP protocol carries); the gear ratio is kept as the custom
numeric `mtc_gear_ratio`, and the rotor inertia enters as `armature` = rotor inertia * gear^2.

No meshes in the file (so it loads anywhere and holds no machine paths): `mtc_codegen.model.mujoco_model.load`
adds the visual meshes of the installed package when present.
"""
import numpy as np

from . import names as N

TIMESTEP = 0.0005
PELVIS_HEIGHT = 1.15        # m, pelvis height of qpos0 (SDF: 1.01 with the straight legs below the ground)
LEG_COLLIDERS = ("shin", "tarsus", "foot")   # bodies whose geoms collide with the other leg's (DESIGN.md)
EQ_SOLREF = (0.001, 1.0)
EQ_SOLIMP = (0.99, 0.999, 0.001)


def f(x):
    """Deterministic number format (10 significant digits, no -0; |x| < 1e-15, rounding noise, is 0)."""
    x = float(x)
    s = "%.10g" % (0.0 if abs(x) < 1e-15 else x)
    return "0" if s in ("-0", "0") else s


def fv(v):
    return " ".join(f(x) for x in v)


def mat2quat(R):
    """Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix."""
    R = np.asarray(R)
    t = np.trace(R)
    if t > 0:
        s = np.sqrt(t + 1.0) * 2
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k]) * 2
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def link(sdf, s, body):
    return sdf.links[N.BODY_SDF[body].format(s=s)]


def sdf_joint(sdf, s, jname):
    return sdf.joint(N.JOINT_SDF[jname].format(s=s))


def closures(sdf, s):
    """The two loop closures of leg `s`: list of (body1, anchor in body1, body2, anchor in body2)."""
    out = []
    for jn, b1, b2 in (("{s}-achilles-spring-joint", "achilles_rod", "heel_spring"),
                       ("{s}-plantar-foot-joint", "plantar_rod", "foot")):
        j = sdf.joint(jn.format(s=s))
        # the SDF joint frame lives in the child link; express the point in both bodies
        child = sdf.links[j.child]
        p_M = (child.X_M * j.X_C).p
        L1, L2 = link(sdf, s, b1), link(sdf, s, b2)
        out.append((b1, L1.X_M.inv().apply(p_M), b2, L2.X_M.inv().apply(p_M)))
    return out


def foot_line(sdf, s):
    """(toe point, heel point, radius) of the line foot in the foot frame: the ends of the SDF foot cylinder.

    The toe is the end farther from the foot (toe) joint axis.
    """
    foot = link(sdf, s, "foot")
    c = foot.collisions[0]
    axis = c.pose.R[:, 2]
    a, b = c.pose.p + 0.5 * c.length * axis, c.pose.p - 0.5 * c.length * axis
    if np.linalg.norm(a) < np.linalg.norm(b):
        a, b = b, a
    return a, b, c.radius


def armature(motor):
    return motor[3] * motor[1] ** 2


def inertial_xml(inertial):
    I = inertial.inertia
    return '<inertial pos="%s" mass="%s" fullinertia="%s"/>' % (
        fv(inertial.com), f(inertial.mass), fv([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]))


def geom_class(s, body):
    """Collision class of a geom on `body` of leg `s` (None: the pelvis)."""
    return "collision_%s" % s if s and body in LEG_COLLIDERS else "collision"


def geom_xml(c, name, cls="collision"):
    if c.kind == "sphere":
        return '<geom name="%s" class="%s" type="sphere" pos="%s" size="%s"/>' % (name, cls, fv(c.pose.p), f(c.radius))
    a = c.pose.R[:, 2] * 0.5 * c.length
    return '<geom name="%s" class="%s" type="capsule" fromto="%s" size="%s"/>' % (
        name, cls, fv(list(c.pose.p - a) + list(c.pose.p + a)), f(c.radius))


def generate(sdf, header):
    """The MJCF text (deterministic). `header` is the XML comment block (banner, licence)."""
    motors = {m[0]: m for m in N.MOTORS}
    o = [header]
    o.append('<mujoco model="cassie">')
    o.append('  <compiler angle="radian" autolimits="true"/>')
    o.append('  <option timestep="%s" integrator="implicitfast" cone="elliptic"/>' % f(TIMESTEP))
    o.append('  <default>')
    o.append('    <geom contype="0" conaffinity="0" group="3" friction="1 0.005 0.0001"/>')
    o.append('    <default class="collision"><geom contype="1" conaffinity="0" group="3" rgba="0.5 0.5 0.6 0.4" condim="4" solref="0.005 1"/>')
    o.append('      <default class="collision_left"><geom contype="3" conaffinity="4"/></default>')
    o.append('      <default class="collision_right"><geom contype="5" conaffinity="2"/></default>')
    o.append('    </default>')
    o.append('    <default class="visual"><geom contype="0" conaffinity="0" group="1" density="0"/></default>')
    o.append('    <equality solref="%s" solimp="%s"/>' % (fv(EQ_SOLREF), fv(EQ_SOLIMP)))
    o.append('  </default>')
    o.append('  <custom>')
    o.append('    <numeric name="mtc_gear_ratio" data="%s"/>' % fv([m[1] for s in N.SIDES for m in N.MOTORS]))
    o.append('    <numeric name="mtc_torque_limit" data="%s"/>' % fv([m[2] for s in N.SIDES for m in N.MOTORS]))
    o.append('    <numeric name="mtc_rotor_inertia" data="%s"/>' % fv([m[3] for s in N.SIDES for m in N.MOTORS]))
    o.append('  </custom>')
    o.append('  <worldbody>')
    o.append('    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>')
    # the ground contact of the robot's collision class (and of mtc_sim's hard terrain): solref 0.005 1, condim 4
    o.append('    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="1" group="0" rgba="0.6 0.65 0.7 1" condim="4" solref="0.005 1"/>')
    pel = sdf.links["pelvis"]
    o.append('    <body name="pelvis" pos="0 0 %s">' % f(PELVIS_HEIGHT))
    o.append('      <freejoint name="pelvis"/>')
    o.append('      ' + inertial_xml(pel.inertial))
    from .. import robot
    o.append('      <site name="imu" pos="%s"/>' % fv(robot.load().raw["imu"]["position"]))
    for c in pel.collisions:
        o.append('      ' + geom_xml(c, "pelvis_collision"))
    for s in N.SIDES:
        o.extend(leg_xml(sdf, s, motors))
    o.append('    </body>')
    o.append('  </worldbody>')
    o.append('  <equality>')
    for s in N.SIDES:
        for b1, a1, b2, a2 in closures(sdf, s):
            o.append('    <connect name="%s_%s_closure" body1="%s_%s" body2="%s_%s" anchor="%s"/>' % (s, b1, s, b1, s, b2, fv(a1)))
    o.append('  </equality>')
    o.append('  <actuator>')
    for s in N.SIDES:
        for m in N.MOTORS:
            o.append('    <motor name="%s_%s_motor" joint="%s_%s" gear="1" ctrlrange="%s %s"/>' % (s, m[0], s, m[0], f(-m[2]), f(m[2])))
    o.append('  </actuator>')
    o.append('  <sensor>')
    o.append('    <framequat name="pelvis_orientation" objtype="site" objname="imu"/>')
    o.append('    <gyro name="pelvis_gyro" site="imu"/>')
    o.append('    <accelerometer name="pelvis_accel" site="imu"/>')
    for s in N.SIDES:
        for m in N.MOTORS:
            o.append('    <jointpos name="%s_%s_motor_pos" joint="%s_%s"/>' % (s, m[0], s, m[0]))
            o.append('    <jointvel name="%s_%s_motor_vel" joint="%s_%s"/>' % (s, m[0], s, m[0]))
        for j in N.JOINT_ENCODERS:
            o.append('    <jointpos name="%s_%s_pos" joint="%s_%s"/>' % (s, j, s, j))
            o.append('    <jointvel name="%s_%s_vel" joint="%s_%s"/>' % (s, j, s, j))
    o.append('  </sensor>')
    o.append('</mujoco>')
    return "\n".join(o) + "\n"


def leg_xml(sdf, s, motors):
    children = {}
    for body, parent, joint in N.LEG_TREE:
        children.setdefault(parent, []).append((body, joint))
    out = []

    def emit(body, joint, parent_X, depth):
        ind = "  " * depth
        L = link(sdf, s, body)
        X = parent_X.inv() * L.X_M
        out.append('%s<body name="%s_%s" pos="%s" quat="%s">' % (ind, s, body, fv(X.p), fv(mat2quat(X.R))))
        j = sdf_joint(sdf, s, joint)
        jn = "%s_%s" % (s, joint)
        if j.kind == "ball":
            # the SDF ball is declared with parent and child swapped; its centre is the rod's origin
            out.append('%s  <joint name="%s" type="ball" damping="%s"/>' % (ind, jn, f(j.damping)))
        else:
            attrs = ['name="%s"' % jn, 'type="hinge"', 'axis="%s"' % fv(j.axis), 'pos="%s"' % fv(j.X_C.p)]
            if j.lower is not None:
                attrs.append('range="%s %s"' % (f(j.lower), f(j.upper)))
            if j.damping:
                attrs.append('damping="%s"' % f(j.damping))
            if j.stiffness:
                attrs.append('stiffness="%s" springref="%s"' % (f(j.stiffness), f(j.spring_ref)))
            if joint in motors:
                attrs.append('armature="%s"' % f(armature(motors[joint])))
            out.append('%s  <joint %s/>' % (ind, " ".join(attrs)))
        out.append('%s  %s' % (ind, inertial_xml(L.inertial)))
        for k, c in enumerate(L.collisions):
            if body == "foot":
                toe, heel, r = foot_line(sdf, s)
                out.append('%s  <geom name="%s_foot_collision" class="%s" type="capsule" fromto="%s" size="%s"/>' % (
                    ind, s, geom_class(s, body), fv(list(heel) + list(toe)), f(r)))
                out.append('%s  <site name="%s_toe" pos="%s"/>' % (ind, s, fv(toe)))
                out.append('%s  <site name="%s_heel" pos="%s"/>' % (ind, s, fv(heel)))
            else:
                out.append('%s  %s' % (ind, geom_xml(c, "%s_%s_collision%s" % (s, body, "" if k == 0 else k), geom_class(s, body))))
        for body2, joint2 in children.get(body, []):
            emit(body2, joint2, L.X_M, depth + 1)
        out.append('%s</body>' % ind)

    pel = sdf.links["pelvis"].X_M
    for body, joint in children["pelvis"]:
        emit(body, joint, pel, 3)
    return out


def add_keyframe(xml, name, qpos, ctrl=None, note=None):
    """The MJCF with a <keyframe> holding `qpos` (and `ctrl`; `note` as a comment) before </mujoco>."""
    c = "" if ctrl is None else ' ctrl="%s"' % fv(ctrl)
    n = "" if note is None else "    <!-- %s -->\n" % note
    key = '  <keyframe>\n%s    <key name="%s" qpos="%s"%s/>\n  </keyframe>\n' % (n, name, fv(qpos), c)
    return xml.replace("</mujoco>\n", key + "</mujoco>\n")
