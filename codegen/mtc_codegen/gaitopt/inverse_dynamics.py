"""Inverse dynamics of the control model without the mass matrix: ID(q, qd, qdd) = D qdd + C qd + G.

Newton-Euler over the model's bodies (`mtc_codegen.model.cassie`, same geometry, closures and
Jacobians): every body's COM acceleration and angular acceleration in the pelvis frame B,
    a_c = a_O + dw x c + w x (w x c) + 2 w x (Jc qd) + Jcdot qd + Jc qdd,
    alpha = dw + w x (Jw qd) + Jwdot qd + Jw qdd,
with a_O = R_WB' qdd[0:3] the pelvis-origin acceleration and dw = E qdd[3:6] + Edot qd[3:6], gives
the generalized force J_c' m (a_c - g) + J_w' (I alpha + w x I w) (eq. EOM); rotor inertias add
armature x qdd on their joints. O(bodies): no 20x20 D(q) and no C(q, qd) product is formed, so
its derivatives (the gait NLP's Jacobian and Hessian) are smaller. Units SI, q as in the model.
"""
import casadi as ca

from mtc_codegen.model import cassie as C


def _leg_id(geo):
    """Generalized inertial + gravity force of one leg on [v_B (3), w_B (3), qd_leg (7)] (13)."""
    q, qd, qdd = ca.SX.sym("q", 7), ca.SX.sym("qd", 7), ca.SX.sym("qdd", 7)
    wB, dwB, gB = ca.SX.sym("w_B", 3), ca.SX.sym("dw_B", 3), ca.SX.sym("g_B", 3)
    bodies = geo.bodies(q)
    vel = []
    for b in C.LEG_BODIES:
        _, _, _, Jc, Jw = bodies[b]
        vel += [ca.mtimes(Jc, qd), ca.mtimes(Jw, qd)]
    acc = ca.jtimes(ca.vertcat(*vel), q, qd)      # Jdot qd of every body
    Q = ca.SX.zeros(13)
    for k, b in enumerate(C.LEG_BODIES):
        _, R, c, Jc, Jw = bodies[b]
        bd = geo.body[b]
        Q += C.body_bias(c, R, Jc, Jw, acc[6 * k:6 * k + 3] + ca.mtimes(Jc, qdd), acc[6 * k + 3:6 * k + 6] + ca.mtimes(Jw, qdd),
                         qd, wB, dwB, gB, bd.mass, bd.inertia)
    for i, a in enumerate(geo.armature):
        if a:
            Q[6 + i] += a * qdd[i]
    return ca.Function("leg_id_%s" % geo.side, [q, qd, qdd, wB, dwB, gB], [Q])


def inverse_dynamics(model):
    """SX Function ID(q, qd, qdd) -> 20 for a `cassie.Cassie` model."""
    legs = {s: _leg_id(model.legs[s]) for s in ("left", "right")}
    q, qd, qdd = ca.SX.sym("q", 20), ca.SX.sym("qd", 20), ca.SX.sym("qdd", 20)
    R = C.rpy(q[3], q[4], q[5])
    E = model._E(q)
    wB = ca.mtimes(E, qd[3:6])
    dwB = ca.jtimes(wB, q, qd) + ca.mtimes(E, qdd[3:6])
    # gravity minus the pelvis-origin acceleration, in B (the body-frame Newton-Euler above)
    gB = ca.mtimes(R.T, ca.DM([0, 0, -C.GRAVITY]) - qdd[0:3])
    pb = model.pelvis
    Qp = C.body_bias(ca.DM(pb.com), ca.DM.eye(3), ca.DM.zeros(3, 0), ca.DM.zeros(3, 0), ca.DM.zeros(3), ca.DM.zeros(3),
                     ca.DM.zeros(0), wB, dwB, gB, pb.mass, pb.inertia)
    QL = legs["left"](q[6:13], qd[6:13], qdd[6:13], wB, dwB, gB)
    QR = legs["right"](q[13:20], qd[13:20], qdd[13:20], wB, dwB, gB)
    T6 = ca.diagcat(R.T, E)                                    # [v_B; w_B] = T6 qd[0:6]
    tau = ca.vertcat(ca.mtimes(T6.T, Qp + QL[0:6] + QR[0:6]), QL[6:13], QR[6:13])
    return ca.Function("mtc_gaitopt_id", [q, qd, qdd], [tau], ["q", "qd", "qdd"], ["tau"], {"cse": True})
