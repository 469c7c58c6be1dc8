"""The 20-DoF control model of Cassie as CasADi Functions, built from the SDF.

    from mtc_codegen.model import cassie
    m = cassie.load()                  # parses the installed SDF, builds the Functions (about 1 s)
    D = m.D(q)                         # 20x20 mass matrix (casadi.DM; also callable on MX/SX)
    m.Cqd(q, qd), m.G(q), m.contact(q, qd, stance), ...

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
  B() 20x10 (motor torques u in protocol order, joint side)
  com(q) 3 p_WCoM; com_vel(q, qd) 3 v_WCoM
  contact_{left,right}(q, qd) -> (Jc 5x20, Jcdqd 5): line foot, rows: velocity of the foot-line
      midpoint in W (3), the foot's angular velocity along the two foot-frame axes normal to the line (2)
  springs(q, qd) -> (hs 4, Js 4x20, Jsdqd 4): [left shin, left phi, right shin, right phi]
  outputs_{left,right}(q, qd) -> (h0 9, Jh 9x20, Jhdqd 9): eq. h for that stance leg, order PAPER_OUTPUTS
  momentum_{left,right}(q, qd) -> L 3: angular momentum about the stance foot-line midpoint, W axes
  feet(q) -> 12: toe_L, heel_L, toe_R, heel_R in W (points on the foot line, the capsule axis; the
      ground touches 0.0168 m below them)
  closure_{left,right}(q_leg 7) -> (phi, crank, plantar, rod quaternion 4): MuJoCo's passive joints
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import mjcf, names as N, paths, sdf as sdfmod

GRAVITY = 9.81
LEG_BODIES = [b for b, _, _ in N.LEG_TREE]
MOTOR_LEG_INDEX = [0, 1, 2, 3, 6]  # motors among the 7 leg coordinates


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
    """A cos(x) + B sin(x) = C on the branch x = psi + sign*acos(C/rho) - 2 pi k, psi kept near psi0."""
    rho = ca.sqrt(A * A + B * B)
    c0, s0 = np.cos(psi0), np.sin(psi0)
    psi = psi0 + ca.atan2(B * c0 - A * s0, A * c0 + B * s0)
    return psi + sign * ca.acos(ca.fmin(ca.fmax(C / rho, -1), 1)) - 2 * np.pi * k


def branch(A, B, C):
    """Branch (psi0, sign, k) of solve_trig that gives the root nearest 0 for numeric A, B, C."""
    psi0 = float(np.arctan2(B, A))
    al = float(np.arccos(np.clip(C / np.hypot(A, B), -1, 1)))
    best = None
    for sg in (1.0, -1.0):
        x = psi0 + sg * al
        k = round(x / (2 * np.pi))
        r = abs(x - 2 * np.pi * k)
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
        z = ca.DM.zeros(7)
        A, B, C = (float(x) for x in self._heel_coeffs(z)[:3])
        hb = branch(A, B, C)
        A, B, C = (float(x) for x in self._crank_coeffs(z)[:3])
        return hb, branch(A, B, C)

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
        """Pose (p, R) of every leg body in the pelvis frame B for leg coordinates q (7)."""
        phi, th_c, th_r, R_rod = self.closure(q)
        ang = {"hip_roll": q[0], "hip_yaw": q[1], "hip_pitch": q[2], "knee": q[3], "shin": q[4],
               "tarsus": q[5], "heel_spring": phi, "toe_crank": th_c, "plantar_rod": th_r, "foot": q[6]}
        pose = {"pelvis": (ca.DM.zeros(3), ca.DM.eye(3))}
        for b, parent, _ in N.LEG_TREE:
            pp, Rp = pose[parent]
            if b == "achilles_rod":
                pj, Rj = ca.DM(self.X0[b].p), R_rod
            else:
                pj, Rj = self.joint_tf(b, ang[b])
            pose[b] = (pp + ca.mtimes(Rp, pj), ca.mtimes(Rp, Rj))
        return pose


def body_mass_matrix(c, R, Jc, Jw, mass, inertia):
    """Contribution of one body to the mass matrix on [v_B, w_B, qd_leg] (pelvis frame).

    c, R: COM and orientation in B; Jc, Jw: their Jacobians wrt the leg coordinates (3xn).
    """
    n = Jc.shape[1]
    Jl = ca.horzcat(ca.DM.eye(3), -skew(c), Jc)
    Ja = ca.horzcat(ca.DM.zeros(3, 3), ca.DM.eye(3), Jw)
    Ib = ca.mtimes([R, ca.DM(inertia), R.T])
    return mass * ca.mtimes(Jl.T, Jl) + ca.mtimes([Ja.T, Ib, Ja])


def rot_jacobian(R, q):
    """Angular-velocity Jacobian (in the frame R is expressed in) of R(q): columns vee(dR/dq_i R')."""
    dR = ca.jacobian(ca.vec(R), q)
    cols = [vee(ca.mtimes(ca.reshape(dR[:, i], 3, 3), R.T)) for i in range(q.shape[0])]
    return ca.horzcat(*cols)


def leg_function(geo):
    """`mtc_model_leg_<side>(q7) -> (M 13x13, h 3, p_foot 3, R_foot 3x3)`, all in the pelvis frame.

    M: the leg's kinetic-energy matrix on [v_B (3), w_B (3), qd_leg (7)] (v_B: pelvis-origin velocity,
    w_B: pelvis angular velocity, both in B), rotor inertia included; h = sum m c (kg m).
    """
    q = ca.SX.sym("q", 7)
    pose = geo.bodies(q)
    M = ca.SX.zeros(13, 13)
    h = ca.SX.zeros(3)
    for b in LEG_BODIES:
        p, R = pose[b]
        bd = geo.body[b]
        c = p + ca.mtimes(R, ca.DM(bd.com))
        M += body_mass_matrix(c, R, ca.jacobian(c, q), rot_jacobian(R, q), bd.mass, bd.inertia)
        h += bd.mass * c
    for i, a in enumerate(geo.armature):
        if a:
            M[6 + i, 6 + i] += a
    pf, Rf = pose["foot"]
    return ca.Function("mtc_model_leg_%s" % geo.side, [q], [M, h, pf, Rf], ["q"], ["M", "h", "p_foot", "R_foot"])


class Cassie:
    """The control model: CasADi Functions (see the module doc) and the numbers they were built from."""

    def __init__(self, sdf):
        self.sdf = sdf
        self.legs = {s: LegGeometry(sdf, s) for s in N.SIDES}
        self.leg_fn = {s: leg_function(self.legs[s]) for s in N.SIDES}
        pel = sdf.links["pelvis"].inertial
        self.pelvis = Body("pelvis", pel.mass, pel.com, pel.inertia)
        self.mass = float(sdf.total_mass())
        self.nq = 20
        self._build()

    # ---- helpers on MX ----------------------------------------------------------------------
    def _leg_q(self, q, s):
        i = 6 if s == "left" else 13
        return q[i:i + 7]

    def _frames(self, q):
        """World pose of the base, and per leg the leg Function outputs."""
        R = rpy(q[3], q[4], q[5])
        legs = {s: self.leg_fn[s](self._leg_q(q, s)) for s in N.SIDES}
        return q[0:3], R, legs

    def _Mbody(self, legs):
        pb = self.pelvis
        Mp = body_mass_matrix(ca.DM(pb.com), ca.DM.eye(3), ca.DM.zeros(3, 0), ca.DM.zeros(3, 0), pb.mass, pb.inertia)
        ML, MR = legs["left"][0], legs["right"][0]
        top = Mp + ML[0:6, 0:6] + MR[0:6, 0:6]
        Z = ca.MX.zeros(7, 7)
        return ca.vertcat(
            ca.horzcat(top, ML[0:6, 6:13], MR[0:6, 6:13]),
            ca.horzcat(ML[6:13, 0:6], ML[6:13, 6:13], Z),
            ca.horzcat(MR[6:13, 0:6], Z, MR[6:13, 6:13]))

    @staticmethod
    def _T(q, R):
        """V = T(q) qd with V = [v_B, w_B, qd_joints] (pelvis-frame twist)."""
        r, p = q[3], q[4]
        E = ca.vertcat(ca.horzcat(1, 0, -ca.sin(p)),
                       ca.horzcat(0, ca.cos(r), ca.sin(r) * ca.cos(p)),
                       ca.horzcat(0, -ca.sin(r), ca.cos(r) * ca.cos(p)))
        Z3 = ca.MX.zeros(3, 3)
        top = ca.vertcat(ca.horzcat(R.T, Z3), ca.horzcat(Z3, E))
        return top

    def _h_B(self, legs):
        return self.pelvis.mass * ca.DM(self.pelvis.com) + legs["left"][1] + legs["right"][1]

    def _foot_points(self, q, R, legs, s):
        """(toe, heel, mid) in W and R_WF."""
        g = self.legs[s]
        pf, Rf = legs[s][2], legs[s][3]
        pts = [q[0:3] + ca.mtimes(R, pf + ca.mtimes(Rf, ca.DM(x))) for x in (g.toe, g.heel, 0.5 * (g.toe + g.heel))]
        return pts[0], pts[1], pts[2], ca.mtimes(R, Rf)

    def _build(self):
        q = ca.MX.sym("q", 20)
        qd = ca.MX.sym("qd", 20)
        p, R, legs = self._frames(q)
        Mb = self._Mbody(legs)
        T6 = self._T(q, R)
        Mbb, Mbj, Mjj = Mb[0:6, 0:6], Mb[0:6, 6:20], Mb[6:20, 6:20]
        tMbj = ca.mtimes(T6.T, Mbj)
        D = ca.vertcat(ca.horzcat(ca.mtimes([T6.T, Mbb, T6]), tMbj), ca.horzcat(tMbj.T, Mjj))  # D = T' M_B T
        self.D = ca.Function("mtc_model_D", [q], [D], ["q"], ["D"])
        # C(q, qd) qd = d/dt(D qd)|qdd=0 - dT/dq  (Lagrange), by AD through the leg Functions
        Dq = self.D(q)
        Dqd = ca.mtimes(Dq, qd)
        Cqd = ca.jtimes(Dqd, q, qd) - ca.gradient(0.5 * ca.dot(qd, Dqd), q)
        self.Cqd = ca.Function("mtc_model_Cqd", [q, qd], [Cqd], ["q", "qd"], ["Cqd"])
        hB = self._h_B(legs)
        com = p + ca.mtimes(R, hB) / self.mass
        U = GRAVITY * self.mass * com[2]
        self.G = ca.Function("mtc_model_G", [q], [ca.gradient(U, q)], ["q"], ["G"])
        self.com = ca.Function("mtc_model_com", [q], [com], ["q"], ["p_WCoM"])
        vcom = ca.jtimes(com, q, qd)
        self.com_vel = ca.Function("mtc_model_com_vel", [q, qd], [vcom], ["q", "qd"], ["v_WCoM"])
        Bm = np.zeros((20, 10))
        for k, s in enumerate(N.SIDES):
            for i, li in enumerate(MOTOR_LEG_INDEX):
                Bm[6 + 7 * k + li, 5 * k + i] = 1.0
        self.Bmat = Bm
        self.B = ca.Function("mtc_model_B", [], [ca.DM(Bm)], [], ["B"])
        feet = {s: self._foot_points(q, R, legs, s) for s in N.SIDES}
        self.feet = ca.Function("mtc_model_feet", [q], [ca.vertcat(feet["left"][0], feet["left"][1], feet["right"][0], feet["right"][1])], ["q"], ["p_W"])
        # momentum: spatial momentum about the pelvis origin in B: M_B[0:6, :] V
        V = ca.vertcat(ca.mtimes(T6, qd[0:6]), qd[6:20])
        mu = ca.mtimes(Mb[0:6, :], V)
        P_W, L_O = ca.mtimes(R, mu[0:3]), ca.mtimes(R, mu[3:6])
        self.contact, self.outputs, self.momentum = {}, {}, {}
        for s in N.SIDES:
            toe, heel, mid, RWF = feet[s]
            g = self.legs[s]
            v = ca.jtimes(mid, q, qd)
            # angular velocity of the foot in W from dR/dt R'
            Rd = ca.reshape(ca.jtimes(ca.vec(RWF), q, qd), 3, 3)
            wF = ca.mtimes(RWF.T, vee(ca.mtimes(Rd, RWF.T)))       # in the foot frame
            vel = ca.vertcat(v, ca.dot(ca.DM(g.n1), wF), ca.dot(ca.DM(g.n2), wF))
            self._add_vel(self.contact, s, "contact", vel, q, qd)
            sw = "right" if s == "left" else "left"
            toe_s, heel_s, mid_s, _ = feet[sw]
            i_st, i_sw = (6, 13) if s == "left" else (13, 6)
            dv = toe_s - heel_s
            h0 = ca.vertcat(q[4], q[3], q[i_st + 1], q[i_sw + 1], ca.norm_2(com - mid), mid_s - mid,
                            ca.atan2(-dv[2], ca.sqrt(dv[0] ** 2 + dv[1] ** 2)))  # eq. h
            self._add_pos(self.outputs, s, "outputs", h0, q, qd)
            L = L_O + ca.cross(p - mid, P_W)
            self.momentum[s] = ca.Function("mtc_model_momentum_%s" % s, [q, qd], [L], ["q", "qd"], ["L_W"])
        hs = ca.vertcat(q[10], self.legs["left"].heel_phi(q[6:13]), q[17], self.legs["right"].heel_phi(q[13:20]))
        self._add_pos(self.__dict__, None, "springs", hs, q, qd)
        self.closure = {}
        ql = ca.SX.sym("q", 7)
        for s in N.SIDES:
            phi, c, r, Rr = self.legs[s].closure(ql)
            self.closure[s] = ca.Function("mtc_model_closure_%s" % s, [ql], [phi, c, r, ca.vec(Rr)], ["q_leg"], ["phi", "crank", "plantar", "R_rod"])

    def _add_vel(self, store, s, name, vel, q, qd):
        J = ca.jacobian(vel, qd)
        Jdqd = ca.jtimes(vel, q, qd)
        store[s] = ca.Function("mtc_model_%s_%s" % (name, s), [q, qd], [J, Jdqd], ["q", "qd"], ["J", "Jdqd"])

    def _add_pos(self, store, s, name, h, q, qd):
        J = ca.jacobian(h, q)
        Jdqd = ca.jtimes(ca.jtimes(h, q, qd), q, qd)
        fname = "mtc_model_%s" % name + ("_%s" % s if s else "")
        f = ca.Function(fname, [q, qd], [h, J, Jdqd], ["q", "qd"], ["h", "J", "Jdqd"])
        if s is None:
            store[name] = f
        else:
            store[s] = f

    def functions(self):
        """Every Function to generate as C, in a fixed order."""
        fs = [self.D, self.Cqd, self.G, self.B, self.com, self.com_vel, self.feet, self.springs]
        for s in N.SIDES:
            fs += [self.contact[s], self.outputs[s], self.momentum[s]]
        return fs


def load(path=None):
    """Parses the SDF (default: the installed package's cassie_v2.sdf) and builds the model."""
    return Cassie(sdfmod.parse(path or paths.sdf_path()))
