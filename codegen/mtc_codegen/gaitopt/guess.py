"""The default initial guess: inverse kinematics of a template gait (`mtc gait template`).

At each node s_k the configuration q_k best matches the template's nine outputs (eq. h) and its CoM
angle theta_c, with the right foot flat at the origin and the springs rigid (a small NLP per node,
warm-started from the previous node). Velocities and accelerations are finite differences;
torques and multipliers the least-squares solution of the equations of motion.
"""
import casadi as ca
import numpy as np

from .bezier import bezier


def nominal_pose(robot):
    """A standing pose of the control model: knees bent, feet under the hips."""
    q = np.zeros(20)
    q[2] = 1.0
    return q


def template_targets(gait, s):
    """Template outputs (right stance) and x_c at phase s."""
    rows = gait["right"]["coefficients"]
    hd = np.array([bezier(r, s) for r in rows])
    o = gait["orbit"]
    t = s * gait["step_time"]
    th = np.interp(t, o["t"], o["theta_c"])
    rc = np.interp(t, o["t"], o["r_c"])
    return hd, rc * np.sin(th)


def inverse_kinematics(robot, gait, nodes, log=print, bounds=None):
    qm = ca.MX.sym("q", 20)
    tR, hR = robot.feet_W(qm)["right"]
    kin = ca.Function("kin", [qm], [robot.outputs(qm, "right"), robot.com(qm), tR, hR, robot.springs(qm)]).expand()
    q = ca.SX.sym("q", 20)
    h0, com, toeR, heelR, springs = kin(q)
    midR = (toeR + heelR) / 2
    hd = ca.SX.sym("hd", 9)
    xc = ca.SX.sym("xc")
    qprev = ca.SX.sym("qp", 20)
    wts = ca.DM([10, 10, 10, 10, 10, 10, 10, 10, 3])
    cost = ca.sumsqr(ca.sqrt(wts) * (h0 - hd)) + 10 * (com[0] - midR[0] - xc) ** 2 + 1e-3 * ca.sumsqr(q[6:] - qprev[6:])
    tS, hS = robot.to_S(toeR), robot.to_S(heelR)
    g = ca.vertcat(tS[2], hS[2], midR[0], midR[1], toeR[1] - heelR[1], springs)
    solver = ca.nlpsol("ik", "ipopt", {"x": q, "f": cost, "g": g, "p": ca.vertcat(hd, xc, qprev)},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-10, "ipopt.max_iter": 200})
    lo, hi = (robot.lower.copy(), robot.upper.copy()) if bounds is None else bounds
    Q = []
    qk = nominal_pose(robot)
    for k in range(nodes + 1):
        s = k / nodes
        hdk, xck = template_targets(gait, s)
        res = solver(x0=qk, p=np.r_[hdk, xck, qk], lbx=lo, ubx=hi, lbg=0, ubg=0)
        qk = np.asarray(res["x"]).ravel()
        err = np.asarray(kin(qk)[0]).ravel() - hdk
        Q.append(qk)
        log("guess: node %2d/%d  IK output error %.1e" % (k, nodes, np.abs(err).max()))
    return np.array(Q).T


def initial_guess(problem, gait, log=print):
    r, N, h = problem.r, problem.N, problem.h
    a = problem._offset["q0"]
    bounds = (problem.lbw[a:a + 20].copy(), problem.ubw[a:a + 20].copy())
    bounds[0][0:3], bounds[1][0:3] = -5.0, 5.0   # the pelvis band is left to the NLP: IK matches the template
    Q = inverse_kinematics(r, gait, N, log, bounds)
    V = np.gradient(Q, h, axis=1)
    A = np.gradient(V, h, axis=1)
    U = np.zeros((10, N + 1))
    Lm = np.zeros((9, N + 1))
    B = r.B
    for k in range(N + 1):
        D, H = (np.asarray(x) for x in problem.f_dyn(Q[:, k], V[:, k]))
        _, J = problem.f_phi(Q[:, k])
        M = np.hstack([B, np.asarray(J).T])
        sol = np.linalg.lstsq(M, D @ A[:, k] + H.ravel(), rcond=None)[0]
        U[:, k] = np.clip(sol[:10], -r.torque_limit, r.torque_limit)
        Lm[:, k] = sol[10:]
    S = r.mirror_matrix()
    toeL, heelL, _, _ = problem.f_feet(Q[:, N])
    width = float((np.asarray(toeL).ravel()[1] + np.asarray(heelL).ravel()[1]) / 2)
    lo, hi = problem.spec.step_width
    d = {"q": Q, "v": V, "a": A, "u": U, "lam": Lm, "gamma": np.zeros((9, N)),
         "vplus": S @ V[:, 0], "Lambda": np.zeros(9), "width": float(np.clip(width, lo, hi))}
    return problem.pack(lateral_split(problem, d))


def lateral_split(problem, d):
    """A period-one guess d made into a period-two one (domain B a copy, widths w +- vy T)."""
    sp = problem.spec
    if "B" not in sp.domains:
        return d
    lo, hi = sp.step_width
    w = float(np.clip(d["width"], lo + abs(sp.lateral) * sp.step_time, hi - abs(sp.lateral) * sp.step_time))
    a = dict(d, width=w + sp.lateral * sp.step_time)
    a["B"] = dict(d, width=w - sp.lateral * sp.step_time)
    return a
