"""The 20-DoF control model of Cassie as CasADi Functions, built from the SDF.

    from mtc_codegen.model import cassie
    m = cassie.load()                  # parses the installed SDF, builds the Functions (about 1 s)
    D = m.D(q)                         # 20x20 mass matrix (casadi.DM; also callable on MX/SX)
    m.Cqd(q, qd), m.G(q), m.contact["left"](q, qd), m.outputs["right"](q, qd), ...
    m.Bmat                             # 20x10 numpy actuation matrix

Coordinates q (20), `names.COORDS`:
  0-2   base_x, base_y, base_z: pelvis origin in the world frame W (m)
  3-5   base_roll, base_pitch, base_yaw: R_WB = Rz(yaw) Ry(pitch) Rx(roll) (rad)
  6-12  left  hip_roll, hip_yaw, hip_pitch, knee, shin, tarsus, toe (rad; SDF joint angles)
  13-19 right hip_roll, hip_yaw, hip_pitch, knee, shin, tarsus, toe
qd = time derivative of q (Euler-angle rates for the base). W: z up, gravity -9.81 on z.

Joint angles are those of the SDF (zero = the SDF pose; signs = the SDF axes); the MuJoCo model
(generated/model/cassie.xml) uses the same angles, so its joint positions map 1:1.

The closed chains are solved exactly (closed form, no iteration), per leg:
- heel spring deflection `phi(knee, shin, tarsus)`: the achilles rod (ball at the hip-pitch end, length
  from the SDF) must reach its pin on the heel spring; the pin turns on a circle about the heel-spring
  axis; A cos(phi) + B sin(phi) = C, solved by atan2/acos on the branch through the SDF pose (phi = 0).
  The paper's spring constraints hold phi = 0 (heel rigid) and shin = 0 (knee spring rigid).
- foot crank and plantar rod angles from the toe angle (the plantar four-bar, nearly a parallelogram).
- the achilles rod orientation: the minimal rotation taking its SDF direction to the current one
  (its spin about its own axis is free in MuJoCo and carries 3.8e-6 kg m^2; the model fixes it so).
Every body of the SDF (23, rods and crank included) enters D, G, the CoM and the momentum, so the model
agrees with the MuJoCo model mapped through the closures (`mtc model check`).

Functions (all casadi.Function; inputs q (20), qd (20), outputs dense):
  D(q) 20x20; Cqd(q, qd) 20 = C(q, qd) qd; G(q) 20; (eq. EOM: D qdd + C qd + G = B u + J' lambda)
  B() 20x10 (motor torques u in protocol order, joint side; also `Bmat`, numpy)
  com(q) 3 p_WCoM; com_vel(q, qd) 3 v_WCoM
  contact_{left,right}(q, qd) -> (Jc 5x20, Jcdqd 5): line foot, rows: velocity of the foot-line
      midpoint in W (3), the foot's angular velocity along the two foot-frame axes normal to the line (2)
  springs(q, qd) -> (hs 4, Js 4x20, Jsdqd 4): [left shin, left phi, right shin, right phi]
  outputs_{left,right}(q, qd) -> (h0 9, Jh 9x20, Jhdqd 9): eq. h for that stance leg, order PAPER_OUTPUTS
  momentum_{left,right}(q, qd) -> L 3: angular momentum about the stance foot-line midpoint, W axes
  feet(q) -> 12: toe_L, heel_L, toe_R, heel_R in W (points on the foot line, the capsule axis; the
      ground touches 0.0168 m below them)
  closure_{left,right}(q_leg 7) -> (phi, crank, plantar, R_rod 9 (column-major, in the hip-pitch
      frame)): MuJoCo's passive joints (Python only)
  all(q, qd) -> everything above in one pass (names `all_names`; "bias" = C qd + G); the runtime's
      per-tick call (`mtc::model::evaluate`)
  quantities(q, qd, g) -> dict of MX expressions (for building your own Functions, e.g. in an NLP)

Structure (DESIGN.md "Keep generated C compact"): one SX Function per leg, `mtc_model_leg_<side>`
(kinematics, body Jacobians from the joint axes and closure gradients, the leg's 13x13 kinetic-energy
matrix on the pelvis twist and its joints, Newton-Euler bias, one forward sweep for every Jdot qd);
the public MX Functions call it once per leg and assemble the floating base and the world-frame
quantities with small matrix algebra.
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import mjcf, names as N, paths, sdf as sdfmod

GRAVITY = 9.81
LEG_BODIES = [b for b, _, _ in N.LEG_TREE]
MOTOR_LEG_INDEX = [0, 1, 2, 3, 6]  # motors among the 7 leg coordinates
TOE_REF = -1.5                     # rad, mid-range toe where the plantar four-bar branch is chosen


def skew(v):
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


def vee(S):
    return ca.vertcat(S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]) * 0.5


def rot(axis, th):
    """Rotation by th about the unit axis (numeric axis; Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return ca.DM.eye(3) + ca.sin(th) * ca.DM(K) + (1 - ca.cos(th)) * ca.DM(K @ K)


def rpy(r, p, y):
    Rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(r), -ca.sin(r)), ca.horzcat(0, ca.sin(r), ca.cos(r)))
    Ry = ca.vertcat(ca.horzcat(ca.cos(p), 0, ca.sin(p)), ca.horzcat(0, 1, 0), ca.horzcat(-ca.sin(p), 0, ca.cos(p)))
    Rz = ca.vertcat(ca.horzcat(ca.cos(y), -ca.sin(y), 0), ca.horzcat(ca.sin(y), ca.cos(y), 0), ca.horzcat(0, 0, 1))
    return ca.mtimes([Rz, Ry, Rx])


def solve_trig(A, B, C, psi0, sign, k):
    """A cos(x) + B sin(x) = C on the branch x = psi + sign*acos(C/rho) - 2 pi k, psi kept near psi0
    (rho = sqrt(A^2 + B^2); psi = atan2(B, A) unwrapped about psi0, so no branch cut near the SDF pose)."""
    rho = ca.sqrt(A * A + B * B)
    c0, s0 = np.cos(psi0), np.sin(psi0)
    psi = psi0 + ca.atan2(B * c0 - A * s0, A * c0 + B * s0)
    # no clamping: where the rod cannot close (|C/rho| > 1) the result is NaN, which the runtime reports
    return psi + sign * ca.acos(C / rho) - 2 * np.pi * k


def branch(A, B, C, target=0.0):
    """Branch (psi0, sign, k) of solve_trig that gives the root nearest `target` for numeric A, B, C."""
    psi0 = float(np.arctan2(B, A))
    al = float(np.arccos(np.clip(C / np.hypot(A, B), -1, 1)))
    best = None
    for sg in (1.0, -1.0):
        x = psi0 + sg * al
        k = round(x / (2 * np.pi))
        k = round((x - target) / (2 * np.pi))
        r = abs(x - 2 * np.pi * k - target)
        if best is None or r < best[0]:
            best = (r, sg, k)
    return psi0, best[1], best[2]


@dataclass
class Body:
    name: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray


class LegGeometry:
    """Numeric constants of one leg, read from the SDF (frames relative to the MuJoCo parent body)."""

    def __init__(self, sdf, side):
        self.side = side
        self.X0, self.axis, self.jpos, self.body = {}, {}, {}, {}
        parentX = {"pelvis": sdf.links["pelvis"].X_M}
        for b, parent, j in N.LEG_TREE:
            L = mjcf.link(sdf, side, b)
            parentX[b] = L.X_M
            self.X0[b] = parentX[parent].inv() * L.X_M
            sj = mjcf.sdf_joint(sdf, side, j)
            self.axis[b], self.jpos[b] = sj.axis, sj.X_C.p
            self.body[b] = Body(b, L.inertial.mass, L.inertial.com, L.inertial.inertia)
        (_, self.rod_end_R, _, self.rod_end_H), (_, self.pl_end_R, _, self.pl_end_F) = mjcf.closures(sdf, side)
        self.rod_len = float(np.linalg.norm(self.rod_end_R))
        self.toe, self.heel, self.foot_radius = mjcf.foot_line(sdf, side)
        ln = self.toe - self.heel
        self.line = ln / np.linalg.norm(ln)
        # two foot-frame unit vectors normal to the line (the constrained rotation axes)
        t = np.array([0.0, 0.0, 1.0])   # the toe joint axis, normal to the line in the SDF
        t = t - t.dot(self.line) * self.line
        self.n1 = t / np.linalg.norm(t)
        self.n2 = np.cross(self.line, self.n1)
        arm = dict((m[0], mjcf.armature(m)) for m in N.MOTORS)
        self.armature = [arm.get(c, 0.0) for c in N.LEG_COORDS]
        self.branches = None
        self.branches = self._branches()

    # ---- symbolic kinematics (SX or MX) -------------------------------------------------------
    def joint_tf(self, b, th):
        """(p, R) of body b in its parent for joint angle th."""
        X = self.X0[b]
        Rj = rot(self.axis[b], th)
        jp = self.jpos[b]
        p = ca.DM(X.p) + ca.mtimes(ca.DM(X.R), ca.DM(jp) - ca.mtimes(Rj, ca.DM(jp)))
        return p, ca.mtimes(ca.DM(X.R), Rj)

    def _heel_coeffs(self, q):
        """(A, B, C) of the heel-spring closure in the tarsus frame, and the ball centre b_T."""
        knee, shin, tarsus = q[3], q[4], q[5]
        chain = [self.joint_tf("knee", knee), self.joint_tf("shin", shin), self.joint_tf("tarsus", tarsus)]
        p, R = ca.DM.zeros(3), ca.DM.eye(3)
        for pj, Rj in chain:
            p, R = p + ca.mtimes(R, pj), ca.mtimes(R, Rj)
        # X_P_T = (p, R); the ball centre is the rod's origin in the hip-pitch frame
        bP = ca.DM(self.X0["achilles_rod"].p)
        bT = ca.mtimes(R.T, bP - p)
        X = self.X0["heel_spring"]
        a, r = self.axis["heel_spring"], self.rod_end_H
        rpar = a.dot(r) * a
        u = ca.DM(X.R @ (r - rpar))
        w = ca.DM(X.R @ np.cross(a, r))
        d = ca.DM(X.p + X.R @ rpar) - bT
        A = 2 * ca.dot(d, u)
        B = 2 * ca.dot(d, w)
        C = self.rod_len ** 2 - ca.dot(d, d) - ca.dot(u, u)
        return A, B, C, (p, R), bT

    def _crank_coeffs(self, q):
        toe = q[6]
        pF, RF = self.joint_tf("foot", toe)
        F = pF + ca.mtimes(RF, ca.DM(self.pl_end_F))
        Xc = self.X0["toe_crank"]
        a = Xc.R @ self.axis["toe_crank"]
        r = self.X0["plantar_rod"].p            # rod pivot in the crank frame
        ac = self.axis["toe_crank"]
        rpar = ac.dot(r) * ac
        u = ca.DM(Xc.R @ (r - rpar))
        w = ca.DM(Xc.R @ np.cross(ac, r))
        c0 = ca.DM(Xc.p + Xc.R @ rpar)
        dd = F - c0
        d = dd - ca.dot(dd, ca.DM(a)) * ca.DM(a)
        aR = self.axis["plantar_rod"]
        rr = self.pl_end_R - aR.dot(self.pl_end_R) * aR
        A = -2 * ca.dot(d, u)
        B = -2 * ca.dot(d, w)
        C = float(rr.dot(rr)) - ca.dot(d, d) - ca.dot(u, u)
        return A, B, C, F

    def _branches(self):
        """The assembly branches of the two closures. Heel: the root through the SDF pose (phi = 0).
        Plantar four-bar: the SDF pose is its flat, singular configuration (crank, rod and foot
        collinear), where the parallelogram and the crossed branch meet; the branch is chosen at
        mid-range toe (-1.5 rad) as the parallelogram one (crank angle = toe angle within 1e-2)."""
        z = ca.DM.zeros(7)
        A, B, C = (float(x) for x in self._heel_coeffs(z)[:3])
        hb = branch(A, B, C)
        zr = ca.DM.zeros(7)
        zr[6] = TOE_REF
        A, B, C = (float(x) for x in self._crank_coeffs(zr)[:3])
        return hb, branch(A, B, C, TOE_REF)

    def heel_phi(self, q):
        A, B, C, _, _ = self._heel_coeffs(q)
        return solve_trig(A, B, C, *self.branches[0])

    def closure(self, q):
        """Passive angles of the closed chains: phi (heel), crank, plantar rod, and the rod rotation."""
        A, B, C, (pPT, RPT), bT = self._heel_coeffs(q)
        phi = solve_trig(A, B, C, *self.branches[0])
        pH, RH = self.joint_tf("heel_spring", phi)
        endT = pH + ca.mtimes(RH, ca.DM(self.rod_end_H))
        e = ca.mtimes(RPT, endT - bT) / self.rod_len          # rod direction in the hip-pitch frame
        R0 = self.X0["achilles_rod"].R
        e0 = ca.DM(R0 @ self.rod_end_R / self.rod_len)
        v = ca.cross(e0, e)
        c = ca.dot(e0, e)
        K = skew(v)
        Rmin = ca.DM.eye(3) + K + ca.mtimes(K, K) / (1 + c)
        R_rod = ca.mtimes(Rmin, ca.DM(R0))                   # rod in the hip-pitch frame
        # crank and plantar rod
        A, B, C, F = self._crank_coeffs(q)
        th_c = solve_trig(A, B, C, *self.branches[1])
        pC, RC = self.joint_tf("toe_crank", th_c)
        XR = self.X0["plantar_rod"]
        P = pC + ca.mtimes(RC, ca.DM(XR.p))
        Rr0 = ca.mtimes(RC, ca.DM(XR.R))                     # rod frame at plantar angle 0, in tarsus
        vR = ca.mtimes(Rr0.T, F - P)
        aR = self.axis["plantar_rod"]
        rr = self.pl_end_R - aR.dot(self.pl_end_R) * aR
        vR = vR - ca.dot(vR, ca.DM(aR)) * ca.DM(aR)
        th_r = ca.atan2(ca.dot(ca.DM(aR), ca.cross(ca.DM(rr), vR)), ca.dot(ca.DM(rr), vR))
        return phi, th_c, th_r, R_rod

    def bodies(self, q):
        """Per leg body, in the pelvis frame B, for symbolic leg coordinates q (SX, 7):
        (p, R, c, Jc, Jw): origin, orientation, COM, and the COM-velocity and angular-velocity
        Jacobians wrt q (3x7), from the joint axes on the body's path and the closure gradients.
        `self.paths[b]`: that path, [(axis in B, point on the axis in B, d angle / d q (1x7))]."""
        self.paths = {}
        phi, th_c, th_r, R_rod = self.closure(q)
        dq = {k: ca.DM.eye(7)[k, :] for k in range(7)}
        ang = {"hip_roll": (q[0], dq[0]), "hip_yaw": (q[1], dq[1]), "hip_pitch": (q[2], dq[2]),
               "knee": (q[3], dq[3]), "shin": (q[4], dq[4]), "tarsus": (q[5], dq[5]),
               "heel_spring": (phi, ca.jacobian(phi, q)), "toe_crank": (th_c, ca.jacobian(th_c, q)),
               "plantar_rod": (th_r, ca.jacobian(th_r, q)), "foot": (q[6], dq[6])}
        pose = {"pelvis": (ca.DM.zeros(3), ca.DM.eye(3), [])}
        out = {}
        for b, parent, _ in N.LEG_TREE:
            pp, Rp, path = pose[parent]
            if b == "achilles_rod":
                pj, Rj = ca.DM(self.X0[b].p), R_rod
                p, R = pp + ca.mtimes(Rp, pj), ca.mtimes(Rp, Rj)
                c = p + ca.mtimes(R, ca.DM(self.body[b].com))
                out[b] = (p, R, c, ca.jacobian(c, q), rot_jacobian(R, q))
                continue
            th, dth = ang[b]
            pj, Rj = self.joint_tf(b, th)
            p, R = pp + ca.mtimes(Rp, pj), ca.mtimes(Rp, Rj)
            a_B = ca.mtimes(R, ca.DM(self.axis[b]))
            o_B = p + ca.mtimes(R, ca.DM(self.jpos[b]))
            path = path + [(a_B, o_B, dth)]
            pose[b] = (p, R, path)
            c = p + ca.mtimes(R, ca.DM(self.body[b].com))
            Jc = sum((ca.mtimes(ca.cross(a, c - o), d) for a, o, d in path), ca.SX.zeros(3, 7))
            Jw = sum((ca.mtimes(a, d) for a, o, d in path), ca.SX.zeros(3, 7))
            out[b] = (p, R, c, Jc, Jw)
            self.paths[b] = path
        return out


def body_mass_matrix(c, R, Jc, Jw, mass, inertia):
    """Contribution of one body to the mass matrix on [v_B, w_B, qd_leg] (pelvis frame).

    c, R: COM and orientation in B; Jc, Jw: their Jacobians wrt the leg coordinates (3xn).
    """
    Jl = ca.horzcat(ca.DM.eye(3), -skew(c), Jc)
    Ja = ca.horzcat(ca.DM.zeros(3, 3), ca.DM.eye(3), Jw)
    Ib = ca.mtimes([R, ca.DM(inertia), R.T])
    return mass * ca.mtimes(Jl.T, Jl) + ca.mtimes([Ja.T, Ib, Ja])


def body_bias(c, R, Jc, Jw, Jcdqd, Jwdqd, qd, wB, dwB, gB, mass, inertia):
    """Generalized inertial and gravity force of one body on [v_B, w_B, qd_leg] at qdd = 0.

    Newton-Euler in B components (B rotates with w_B, its origin has zero acceleration when
    qdd = 0): a_c = dw x c + w x (w x c) + 2 w x (Jc qd) + Jcdot qd, alpha = dw + w x (Jw qd) + Jwdot qd.
    """
    n = Jc.shape[1]
    vrel = ca.mtimes(Jc, qd) if n else ca.DM.zeros(3)
    wrel = ca.mtimes(Jw, qd) if n else ca.DM.zeros(3)
    a = ca.cross(dwB, c) + ca.cross(wB, ca.cross(wB, c)) + 2 * ca.cross(wB, vrel) + Jcdqd - gB
    w = wB + wrel
    al = dwB + ca.cross(wB, wrel) + Jwdqd
    Ib = ca.mtimes([R, ca.DM(inertia), R.T])
    f = mass * a
    nmt = ca.mtimes(Ib, al) + ca.cross(w, ca.mtimes(Ib, w))
    Jl = ca.horzcat(ca.DM.eye(3), -skew(c), Jc)
    Ja = ca.horzcat(ca.DM.zeros(3, 3), ca.DM.eye(3), Jw)
    return ca.mtimes(Jl.T, f) + ca.mtimes(Ja.T, nmt)


def rot_jacobian(R, q):
    """Angular-velocity Jacobian (in the frame R is expressed in) of R(q): columns vee(dR/dq_i R')."""
    dR = ca.jacobian(ca.vec(R), q)
    cols = [vee(ca.mtimes(ca.reshape(dR[:, i], 3, 3), R.T)) for i in range(q.shape[0])]
    return ca.horzcat(*cols)


LEG_OUTPUTS = ["M", "Q", "p_foot", "R_foot", "J_foot", "a_foot", "h", "J_h", "a_h", "phi", "J_phi", "a_phi"]


def leg_function(geo):
    """`mtc_model_leg_<side>(q7, qd7, w_B, dw_B, g_B)`: everything of one leg, in the pelvis frame B,
    from one pass over its kinematics (outputs `LEG_OUTPUTS`):

    M 13x13: the leg's kinetic-energy matrix on [v_B (3), w_B (3), qd_leg (7)] (v_B: pelvis-origin
        velocity, w_B: pelvis angular velocity, in B), rotor inertia included.
    Q 13: generalized inertial + gravity forces at qdd = 0 on the same velocities (dw_B: pelvis angular
        acceleration at qdd = 0, g_B: gravity in B).
    `mtc_model_leg_<side>_kin(q7) -> (p_foot 3, R_foot 3x3, h 3)`: foot pose, h = sum m c (kg m).
    """
    q = ca.SX.sym("q", 7)
    qd = ca.SX.sym("qd", 7)
    wB, dwB, gB = ca.SX.sym("w_B", 3), ca.SX.sym("dw_B", 3), ca.SX.sym("g_B", 3)
    bodies = geo.bodies(q)
    M = ca.SX.zeros(13, 13)
    h = ca.SX.zeros(3)
    vel = []
    for b in LEG_BODIES:
        p, R, c, Jc, Jw = bodies[b]
        bd = geo.body[b]
        M += body_mass_matrix(c, R, Jc, Jw, bd.mass, bd.inertia)
        vel += [ca.mtimes(Jc, qd), ca.mtimes(Jw, qd)]
        h += bd.mass * c
    # the foot origin, on the toe axis, and the heel-spring deflection
    pf = bodies["foot"][0]
    Jvf = sum((ca.mtimes(ca.cross(a, pf - o), d) for a, o, d in geo.paths["foot"]), ca.SX.zeros(3, 7))
    phi0 = geo.heel_phi(q)
    vel += [ca.mtimes(Jvf, qd), ca.mtimes(ca.jacobian(phi0, q), qd)]
    # one forward sweep for every Jdot qd (shares the chain's derivatives)
    acc = ca.jtimes(ca.vertcat(*vel), q, qd)
    nb = 6 * len(LEG_BODIES)
    af = ca.vertcat(acc[nb:nb + 3], acc[6 * LEG_BODIES.index("foot") + 3:6 * LEG_BODIES.index("foot") + 6])
    aphi = acc[nb + 3]
    Q = ca.SX.zeros(13)
    for k, b in enumerate(LEG_BODIES):
        p, R, c, Jc, Jw = bodies[b]
        bd = geo.body[b]
        Q += body_bias(c, R, Jc, Jw, acc[6 * k:6 * k + 3], acc[6 * k + 3:6 * k + 6], qd, wB, dwB, gB, bd.mass, bd.inertia)
    for i, a in enumerate(geo.armature):
        if a:
            M[6 + i, 6 + i] += a
    M = ca.triu(M) + ca.triu(M, False).T   # symmetric by construction: only the upper triangle is computed
    pf, Rf, _, _, Jw = bodies["foot"]
    Jv = sum((ca.mtimes(ca.cross(a, pf - o), d) for a, o, d in geo.paths["foot"]), ca.SX.zeros(3, 7))
    Jf = ca.vertcat(Jv, Jw)
    Jh = sum((geo.body[b].mass * bodies[b][3] for b in LEG_BODIES), ca.SX.zeros(3, 7))
    ah = sum((geo.body[b].mass * acc[6 * k:6 * k + 3] for k, b in enumerate(LEG_BODIES)), ca.SX.zeros(3))
    phi = geo.heel_phi(q)
    Jphi = ca.jacobian(phi, q)
    outs = [M, Q, pf, Rf, Jf, af, h, Jh, ah, phi, Jphi, aphi]
    return ca.Function("mtc_model_leg_%s" % geo.side, [q, qd, wB, dwB, gB], outs,
                       ["q", "qd", "w_B", "dw_B", "g_B"], LEG_OUTPUTS, {"cse": True})


class Signal:
    """A world-frame quantity x(q) with its Jacobian J (rows x 20) and Jdot qd (at qdd = 0)."""

    def __init__(self, x, J, a):
        self.x, self.J, self.a = x, J, a


def public_function(name, ins, outs, in_names, out_names):
    """A Function of the public API: dense outputs (the C writes full column-major arrays)."""
    return ca.Function(name, ins, [ca.densify(o) for o in outs], in_names, out_names)


class Cassie:
    """The control model: CasADi Functions (see the module doc) and the numbers they were built from."""

    def __init__(self, sdf):
        self.sdf = sdf
        self.legs = {s: LegGeometry(sdf, s) for s in N.SIDES}
        self.leg = {s: leg_function(self.legs[s]) for s in N.SIDES}
        pel = sdf.links["pelvis"].inertial
        self.pelvis = Body("pelvis", pel.mass, pel.com, pel.inertia)
        self.mass = float(sdf.total_mass())
        self.nq = 20
        self._build()

    @staticmethod
    def _leg_q(q, s):
        i = 6 if s == "left" else 13
        return q[i:i + 7]

    @staticmethod
    def _E(q):
        """w_B = E(q) d/dt(roll, pitch, yaw): pelvis angular velocity in B."""
        r, p = q[3], q[4]
        return ca.vertcat(ca.horzcat(1, 0, -ca.sin(p)),
                          ca.horzcat(0, ca.cos(r), ca.sin(r) * ca.cos(p)),
                          ca.horzcat(0, -ca.sin(r), ca.cos(r) * ca.cos(p)))

    def _cols(self, blocks):
        """3x20 Jacobian from {"base": 3x6, "left": 3x7, "right": 3x7} (missing = 0)."""
        z = {"base": ca.MX.zeros(3, 6), "left": ca.MX.zeros(3, 7), "right": ca.MX.zeros(3, 7)}
        z.update(blocks)
        return ca.horzcat(z["base"], z["left"], z["right"])

    def quantities(self, q, qd, g):
        """Every model quantity as MX expressions of q, qd with one call of each leg Function.

        g: gravity (m/s^2) in the bias; pass qd = 0 and/or g = 0 for the parts that need them zero.
        """
        X = {}
        R = rpy(q[3], q[4], q[5])
        E = self._E(q)
        wB = ca.mtimes(E, qd[3:6])
        dwB = ca.jtimes(wB, q, qd)   # dE/dt * d(rpy)/dt: the pelvis angular acceleration at qdd = 0
        gB = ca.mtimes(R.T, ca.DM([0, 0, -1])) * g
        k = {s: dict(zip(LEG_OUTPUTS, self.leg[s](self._leg_q(q, s), self._leg_q(qd, s), wB, dwB, gB))) for s in N.SIDES}
        pb = self.pelvis
        # mass matrix: D = T' M_B T, M_B on [v_B, w_B, qd_joints]
        Mp = body_mass_matrix(ca.DM(pb.com), ca.DM.eye(3), ca.DM.zeros(3, 0), ca.DM.zeros(3, 0), pb.mass, pb.inertia)
        ML, MR = k["left"]["M"], k["right"]["M"]
        Z = ca.MX.zeros(7, 7)
        Mb = ca.vertcat(ca.horzcat(Mp + ML[0:6, 0:6] + MR[0:6, 0:6], ML[0:6, 6:13], MR[0:6, 6:13]),
                        ca.horzcat(ML[6:13, 0:6], ML[6:13, 6:13], Z),
                        ca.horzcat(MR[6:13, 0:6], Z, MR[6:13, 6:13]))
        Z3 = ca.MX.zeros(3, 3)
        T6 = ca.vertcat(ca.horzcat(R.T, Z3), ca.horzcat(Z3, E))     # [v_B; w_B] = T6 qd[0:6]
        tMbj = ca.mtimes(T6.T, Mb[0:6, 6:20])
        X["D"] = ca.vertcat(ca.horzcat(ca.mtimes([T6.T, Mb[0:6, 0:6], T6]), tMbj), ca.horzcat(tMbj.T, Mb[6:20, 6:20]))
        # bias C qd + g G: Newton-Euler over the bodies at qdd = 0
        Qb = body_bias(ca.DM(pb.com), ca.DM.eye(3), ca.DM.zeros(3, 0), ca.DM.zeros(3, 0), ca.DM.zeros(3), ca.DM.zeros(3),
                       ca.DM.zeros(0), wB, dwB, gB, pb.mass, pb.inertia)
        QL, QR = k["left"]["Q"], k["right"]["Q"]
        X["bias"] = ca.vertcat(ca.mtimes(T6.T, Qb + QL[0:6] + QR[0:6]), QL[6:13], QR[6:13])

        def point(y, Jy, ay):
            """World point x = p + R y, y in B with per-leg Jacobians Jy {side: 3x7}, Jdot qd ay (B)."""
            yd = sum((ca.mtimes(Jy[s], self._leg_q(qd, s)) for s in Jy), ca.MX.zeros(3))
            J = self._cols(dict({"base": ca.horzcat(ca.MX.eye(3), -ca.mtimes([R, skew(y), E]))},
                                **{s: ca.mtimes(R, Jy[s]) for s in Jy}))
            a = ca.mtimes(R, ca.cross(dwB, y) + ca.cross(wB, ca.cross(wB, y)) + 2 * ca.cross(wB, yd) + ay)
            return Signal(q[0:3] + ca.mtimes(R, y), J, a)

        def foot_point(s, r):
            Rf, Jf, af = k[s]["R_foot"], k[s]["J_foot"], k[s]["a_foot"]
            rB = ca.mtimes(Rf, ca.DM(r))
            wr = ca.mtimes(Jf[3:6, :], self._leg_q(qd, s))
            ay = af[0:3] + ca.cross(af[3:6], rB) + ca.cross(wr, ca.cross(wr, rB))
            return point(k[s]["p_foot"] + rB, {s: Jf[0:3, :] - ca.mtimes(skew(rB), Jf[3:6, :])}, ay)

        hB = pb.mass * ca.DM(pb.com) + k["left"]["h"] + k["right"]["h"]
        com = point(hB / self.mass, {s: k[s]["J_h"] / self.mass for s in N.SIDES}, (k["left"]["a_h"] + k["right"]["a_h"]) / self.mass)
        X["com"], X["com_vel"] = com.x, ca.mtimes(com.J, qd)
        pts = {s: {n: foot_point(s, r) for n, r in (("toe", self.legs[s].toe), ("heel", self.legs[s].heel),
                                                    ("mid", 0.5 * (self.legs[s].toe + self.legs[s].heel)))} for s in N.SIDES}
        X["feet"] = ca.vertcat(*[pts[s][n].x for s in N.SIDES for n in ("toe", "heel")])
        # momentum: spatial momentum about the pelvis origin in B is M_B[0:6, :] V
        mu = ca.mtimes(Mb[0:6, :], ca.vertcat(ca.mtimes(T6, qd[0:6]), qd[6:20]))
        P_W, L_O = ca.mtimes(R, mu[0:3]), ca.mtimes(R, mu[3:6])
        for s in N.SIDES:
            g_ = self.legs[s]
            mid = pts[s]["mid"]
            # line foot: midpoint velocity (3) and the foot's angular velocity along n1, n2 (foot frame)
            Rf, Jf, af = k[s]["R_foot"], k[s]["J_foot"], k[s]["a_foot"]
            wr = ca.mtimes(Jf[3:6, :], self._leg_q(qd, s))
            N2 = ca.mtimes(ca.DM(np.vstack([g_.n1, g_.n2])), Rf.T)          # rows n_i' Rf'
            legcols = {s: ca.mtimes(N2, Jf[3:6, :]), ("right" if s == "left" else "left"): ca.MX.zeros(2, 7)}
            Jrot = ca.horzcat(ca.MX.zeros(2, 3), ca.mtimes(N2, E), legcols["left"], legcols["right"])
            arot = ca.mtimes(N2, dwB + af[3:6] + ca.cross(wB + wr, wr))
            X["contact_J_" + s], X["contact_a_" + s] = ca.vertcat(mid.J, Jrot), ca.vertcat(mid.a, arot)
            # the paper's outputs (eq. h) for stance s, by the chain rule over world signals
            sw = "right" if s == "left" else "left"
            i_st, i_sw = (6, 13) if s == "left" else (13, 6)
            sig = [Signal(q, ca.MX.eye(20), ca.MX.zeros(20)), com, mid, pts[sw]["mid"], pts[sw]["toe"], pts[sw]["heel"]]
            Zs, Zd = ca.MX.sym("z", 35), ca.MX.sym("zd", 35)
            zq, zc, zm, zs, zt, zh = Zs[0:20], Zs[20:23], Zs[23:26], Zs[26:29], Zs[29:32], Zs[32:35]
            dv = zt - zh
            hz = ca.vertcat(zq[4], zq[3], zq[i_st + 1], zq[i_sw + 1], ca.norm_2(zc - zm), zs - zm,
                            ca.atan2(-dv[2], ca.sqrt(dv[0] ** 2 + dv[1] ** 2)))  # eq. h
            aux = ca.Function("mtc_model_h0_%s" % s, [Zs, Zd], [hz, ca.jacobian(hz, Zs), ca.jtimes(ca.jtimes(hz, Zs, Zd), Zs, Zd)])
            zJ = ca.vertcat(*[x.J for x in sig])
            h0, Hz, second = aux(ca.vertcat(*[x.x for x in sig]), ca.mtimes(zJ, qd))
            X["h_" + s], X["h_J_" + s], X["h_a_" + s] = h0, ca.mtimes(Hz, zJ), ca.mtimes(Hz, ca.vertcat(*[x.a for x in sig])) + second
            X["L_" + s] = L_O + ca.cross(q[0:3] - mid.x, P_W)
        kl, kr = k["left"], k["right"]
        e = ca.DM.eye(20)
        X["springs"] = ca.vertcat(q[10], kl["phi"], q[17], kr["phi"])
        X["springs_J"] = ca.vertcat(e[10, :], ca.horzcat(ca.MX.zeros(1, 6), kl["J_phi"], ca.MX.zeros(1, 7)),
                                    e[17, :], ca.horzcat(ca.MX.zeros(1, 13), kr["J_phi"]))
        X["springs_a"] = ca.vertcat(0, kl["a_phi"], 0, kr["a_phi"])
        return X

    def _build(self):
        q = ca.MX.sym("q", 20)
        qd = ca.MX.sym("qd", 20)
        z = ca.MX.zeros(20)
        A = self.quantities(q, qd, GRAVITY)     # everything (the runtime's one call per tick)
        V = self.quantities(q, qd, 0.0)         # velocity terms, no gravity
        P = self.quantities(q, z, 0.0)          # position terms
        F = lambda name, ins, outs, inn, outn: public_function("mtc_model_" + name, ins, outs, inn, outn)  # noqa: E731
        self.D = F("D", [q], [P["D"]], ["q"], ["D"])
        self.Cqd = F("Cqd", [q, qd], [V["bias"]], ["q", "qd"], ["Cqd"])
        self.G = F("G", [q], [self.quantities(q, z, GRAVITY)["bias"]], ["q"], ["G"])
        self.com = F("com", [q], [P["com"]], ["q"], ["p_WCoM"])
        self.com_vel = F("com_vel", [q, qd], [V["com_vel"]], ["q", "qd"], ["v_WCoM"])
        self.feet = F("feet", [q], [P["feet"]], ["q"], ["p_W"])
        self.springs = F("springs", [q, qd], [V["springs"], V["springs_J"], V["springs_a"]], ["q", "qd"], ["h", "J", "Jdqd"])
        self.contact, self.outputs, self.momentum = {}, {}, {}
        for s in N.SIDES:
            self.contact[s] = F("contact_" + s, [q, qd], [V["contact_J_" + s], V["contact_a_" + s]], ["q", "qd"], ["J", "Jdqd"])
            self.outputs[s] = F("outputs_" + s, [q, qd], [V["h_" + s], V["h_J_" + s], V["h_a_" + s]], ["q", "qd"], ["h", "J", "Jdqd"])
            self.momentum[s] = F("momentum_" + s, [q, qd], [V["L_" + s]], ["q", "qd"], ["L_W"])
        names = ["D", "bias", "com", "com_vel", "feet", "springs", "springs_J", "springs_a"] + \
            ["%s%s" % (n, s) for s in N.SIDES for n in ("contact_J_", "contact_a_", "h_", "h_J_", "h_a_", "L_")]
        self.all_names = names
        self.all = F("all", [q, qd], [A[n] for n in names], ["q", "qd"], names)
        Bm = np.zeros((20, 10))
        for i, s in enumerate(N.SIDES):
            for j, li in enumerate(MOTOR_LEG_INDEX):
                Bm[6 + 7 * i + li, 5 * i + j] = 1.0
        self.Bmat = Bm
        self.B = ca.Function("mtc_model_B", [], [ca.DM(Bm)], [], ["B"])
        self.closure = {}
        ql = ca.SX.sym("q", 7)
        for s in N.SIDES:
            phi, c, r, Rr = self.legs[s].closure(ql)
            self.closure[s] = public_function("mtc_model_closure_%s" % s, [ql], [phi, c, r, ca.vec(Rr)], ["q_leg"], ["phi", "crank", "plantar", "R_rod"])
            self.legs[s].closure_fn = ca.Function("closure_vec", [ql], [ca.vertcat(phi, c, r, ca.vec(Rr))])

    def functions(self):
        """Every Function to generate as C, in a fixed order."""
        fs = [self.D, self.Cqd, self.G, self.com, self.com_vel, self.feet, self.springs]
        for s in N.SIDES:
            fs += [self.contact[s], self.outputs[s], self.momentum[s]]
        return fs + [self.all]


def load(path=None):
    """Parses the SDF (default: the installed package's cassie_v2.sdf) and builds the model."""
    return Cassie(sdfmod.load(path or paths.sdf_path()))


def stand_pose(m, knee=-1.2):
    """A symmetric standing configuration (20): knees at `knee`, springs at rest (shin 0, heel phi 0),
    feet flat (toe-heel line level), CoM above the foot-line midpoints in x, foot lines 0.0168 m
    (the capsule radius) above z = 0. Newton on hip pitch, tarsus, toe per leg and the base height."""
    x = ca.SX.sym("x", 4)      # hip pitch, tarsus, toe, base z (both legs alike)
    q = ca.SX.zeros(20)
    q[2] = x[3]
    for i in (6, 13):
        q[i + 2], q[i + 3], q[i + 5], q[i + 6] = x[0], knee, x[1], x[2]
    f = m.feet(q)
    tl, hl = f[0:3], f[3:6]
    c = m.com(q)
    r = ca.vertcat(m.legs["left"].heel_phi(q[6:13]), tl[2] - hl[2], c[0] - 0.5 * (tl[0] + hl[0]),
                   0.5 * (tl[2] + hl[2]) - m.legs["left"].foot_radius)
    rf = ca.rootfinder("stand", "newton", ca.Function("r", [x], [r]))
    sol = np.array(rf(ca.DM([0.5, -knee, -1.5, 0.9]))).ravel()
    qn = np.array(ca.Function("q", [x], [q])(sol)).ravel()
    # the right leg: its own rigid tarsus and flat-foot toe (the SDF's legs differ slightly)
    xr = ca.SX.sym("t", 2)
    qr = ca.SX(qn)
    qr[18], qr[19] = xr[0], xr[1]
    fr = m.feet(qr)
    rr = ca.rootfinder("stand_r", "newton", ca.Function("r", [xr], [ca.vertcat(m.legs["right"].heel_phi(qr[13:20]), fr[8] - fr[11])]))
    qn[18:20] = np.array(rr(qn[18:20])).ravel()
    return qn
