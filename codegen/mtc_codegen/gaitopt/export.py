"""Results out: the mtc-gait/1 library (Bezier fits of eq. h, samples, reduced-order orbit), the UMich
FROST .mat layout, and a plot of joint angles, torques and contact forces over the step."""
import math

import numpy as np

from .bezier import fit

OUTPUTS = ["torso_pitch", "torso_roll", "stance_hip_yaw", "swing_hip_yaw", "r_c",
           "p_st_sw_x", "p_st_sw_y", "p_st_sw_z", "swing_toe_pitch"]


def output_mirror(r):
    """σ per output, h_left(S q) = σ h_right(q), measured on the model (`model.mirror.output_signs`):
    torso roll and the lateral step change sign, the hip yaws (joint angles about the SDF's mirrored
    axes) do not. The left stance's Bezier rows are σ times the mirrored solution's right-stance fits."""
    from ..model.mirror import output_signs
    return output_signs(r.m)


def _f(x):
    return [float(v) for v in np.asarray(x).ravel()]


def reduced_orbit(problem, sol):
    """theta_c, r_c, L (about the stance foot-line midpoint, y axis) along the step, tau = L' - m g r theta."""
    r, N, T = problem.r, problem.N, problem.spec.step_time
    t = np.linspace(0, T, N + 1)
    th, rc, L, rd = [], [], [], []
    for k in range(N + 1):
        q, v = sol["q"][:, k], sol["v"][:, k]
        _, _, toeR, heelR = (np.asarray(x).ravel() for x in problem.f_feet(q))
        mid = (toeR + heelR) / 2
        c = np.asarray(r.com(q)).ravel() - mid
        th.append(math.atan2(c[0], c[2]))
        rc.append(math.hypot(c[0], c[2]))
        L.append(float(np.asarray(r.momentum(q, v, "right")).ravel()[1]))
    th, rc, L = np.array(th), np.array(rc), np.array(L)
    m, g = r.mass, 9.81
    tau = np.gradient(L, t) - m * g * rc * th  # eq. newALIP solved for tau
    rdot = np.gradient(rc, t)
    thdot = np.gradient(th, t)
    _, _, toeR, heelR = (np.asarray(x).ravel() for x in problem.f_feet(sol["q"][:, N]))
    toeL, heelL, _, _ = (np.asarray(x).ravel() for x in problem.f_feet(sol["q"][:, N]))
    p = (toeL + heelL) / 2 - (toeR + heelR) / 2
    st = lambda i: {"theta_c": float(th[i]), "L": float(L[i]), "r_c": float(rc[i]), "rdot_c": float(rdot[i]), "thetadot_c": float(thdot[i])}
    return {"mass": float(m), "g": g, "t": _f(t), "r_c": _f(rc), "theta_c": _f(th), "L": _f(L), "tau": _f(tau),
            "impact": {"minus": st(N), "plus": st(0), "p_st_sw": [float(p[0]), float(p[2])]}}


def outputs_table(problem, sol, degree):
    """Bezier fits (degree M) of the right-stance outputs at the nodes, and their RMS residuals."""
    N = problem.N
    s = np.linspace(0, 1, N + 1)
    H = np.array([np.asarray(problem.r.outputs(sol["q"][:, k], "right")).ravel() for k in range(N + 1)])
    rows, res = [], []
    for i in range(9):
        a, e = fit(s, H[:, i], degree)
        rows.append(_f(a))
        res.append(e)
    return rows, res, H


def motor_mirror(r):
    """10x10 map of motor torques (protocol order L then R) to those of the mirror-image gait: legs
    swapped, roll and yaw-type joints negated (the model's mirror signs)."""
    from .robot import MOTOR_JOINT
    M = np.zeros((10, 10))
    for i, j in enumerate(MOTOR_JOINT):
        M[i, 5 + i] = M[5 + i, i] = r.mirror_sign[j]
    return M


def _samples(r, sol, t, mirror):
    S, Mu = r.mirror_matrix(), motor_mirror(r)
    if mirror:
        return {"coordinates": r.coords, "t": t, "q": [_f(S @ c) for c in sol["q"].T], "dq": [_f(S @ c) for c in sol["v"].T],
                "u": [_f(Mu @ c) for c in sol["u"].T]}
    return {"coordinates": r.coords, "t": t, "q": [_f(c) for c in sol["q"].T], "dq": [_f(c) for c in sol["v"].T],
            "u": [_f(c) for c in sol["u"].T]}


def gait(problem, right, left, degree, velocity):
    """One mtc-gait/1 gait: right stance from the right-stance solution `right`, left stance the
    mirror image of the right-stance solution `left` (the same one for a period-one gait).
    Samples carry the motor torques `u` (N m, joint side, protocol order) besides q, dq."""
    sp, r = problem.spec, problem.r
    rows, res, _ = outputs_table(problem, right, degree)
    lrows, lres, _ = outputs_table(problem, left, degree)
    mirrored = [[float(sg * v) + 0.0 for v in row] for sg, row in zip(output_mirror(r), lrows)]
    T = sp.step_time
    t = _f(np.linspace(0, T, problem.N + 1))
    ld = {"stance": "left", "outputs": OUTPUTS, "coefficients": mirrored}
    if left is right:
        ld["relabeled_from"] = "right"
    ld.update({"fit_residual": _f(lres), "samples": _samples(r, left, t, True)})
    return {
        "velocity": list(velocity),
        "step_time": T,
        "phase": {"variable": "time", "t0": 0.0, "tf": T},
        "bezier_degree": degree,
        "step_width": right["width"],
        "right": {"stance": "right", "outputs": OUTPUTS, "coefficients": rows, "fit_residual": _f(res),
                  "samples": _samples(r, right, t, False)},
        "left": ld,
        "orbit": reduced_orbit(problem, right),
    }


def library(problem, sol, name, command, sha, degree, velocity=()):
    """The library of one solve: one gait (period one), or two (period two: (vx, vy) and its mirror
    image (vx, -vy), domains A and B swapped), each with `velocity` (vy negated for the second)."""
    sp = problem.spec
    if "B" in sol:
        v2 = list(velocity)
        if len(v2) > 1:
            v2[1] = -v2[1]
        gaits = [gait(problem, sol, sol["B"], degree, velocity), gait(problem, sol["B"], sol, degree, v2)]
    else:
        gaits = [gait(problem, sol, sol, degree, velocity)]
    return {"format": "mtc-gait/1", "name": name, "terrain": sp.terrain, "grid": {"axes": []}, "gaits": gaits,
            "provenance": {"source": command, "sha256": sha, "tool": "mtc-gait-optimize 0.2.0 (casadi %s, ipopt)" % _casadi_version(),
                           "source_format": "mtc-optimize"}}


def _casadi_version():
    import casadi
    return casadi.__version__


def frost_mat(problem, sol, degree, path):
    """The UMich FROST GaitLibrary layout (see ../shared/fixtures/README.md): a 1x1 cell of
    {opt, velocity}; opt.tspan/states/inputs/params are 4x1 cells RightStance, LeftImpact, LeftStance,
    RightImpact. Differences, stated: our 20 coordinates (not FROST's 22), `atime` holds our nine
    outputs of eq. h (9 x (M+1), column-major), `fRightToeBottom` our 5 line-foot multipliers
    (toe x y z, heel y z in the terrain frame), `fqfixed` the 4 spring multipliers; no `ffourBar`
    (the four-bar is solved in closed form in our model)."""
    import scipy.io as sio
    N, T = problem.N, problem.spec.step_time
    S = problem.r.mirror_matrix()
    rows, _, _ = outputs_table(problem, sol, degree)
    A = np.array(rows)
    Al = np.array([[sg * v for v in row] for sg, row in zip(output_mirror(problem.r), rows)])
    tspan = np.linspace(0, T, N + 1).reshape(1, -1)
    q, v, a = sol["q"], sol["v"], sol["a"]
    _, _, toeR, heelR = (np.asarray(x).ravel() for x in problem.f_feet(q[:, -1]))
    toeL, heelL, _, _ = (np.asarray(x).ravel() for x in problem.f_feet(q[:, -1]))
    shift = np.zeros((20, 1))
    shift[0:3, 0] = (toeL + heelL) / 2        # the left stance domain starts where the right one ended

    def stance(qq, vv, aa, uu, ll, foot, atime):
        st = {"x": qq, "dx": vv, "ddx": aa}
        inp = {"u": uu, "fqfixed": ll[5:9], foot: ll[0:5]}
        par = {"atime": atime.reshape(-1, 1, order="F"), "ptime": np.array([[T], [0.0]])}
        return st, inp, par

    stR = stance(q, v, a, sol["u"], sol["lam"], "fRightToeBottom", A)
    U = sol["u"]
    Ul = motor_mirror(problem.r) @ U  # motors: left block then right block, swapped by relabeling
    ql = S @ q + shift
    stL = stance(ql, S @ v, S @ a, Ul, sol["lam"], "fLeftToeBottom", Al)
    vp = sol["vplus"].reshape(-1, 1)
    impL = {"x": q[:, -1:], "dx": v[:, -1:], "xn": q[:, -1:], "dxn": vp}
    impR = {"x": ql[:, -1:], "dx": (S @ v)[:, -1:], "xn": ql[:, -1:], "dxn": S @ vp}
    Lam = sol["Lambda"]
    tsp = np.empty((4, 1), dtype=object)
    sts = np.empty((4, 1), dtype=object)
    ins = np.empty((4, 1), dtype=object)
    pars = np.empty((4, 1), dtype=object)
    for i, (ts, st, inp, par) in enumerate([
            (tspan, stR[0], stR[1], stR[2]),
            (np.zeros((0, 0)), impL, {"fqfixed": Lam[5:9].reshape(-1, 1), "fLeftToeBottom": Lam[0:5].reshape(-1, 1)}, np.zeros((1, 1))),
            (tspan, stL[0], stL[1], stL[2]),
            (np.zeros((0, 0)), impR, {"fqfixed": Lam[5:9].reshape(-1, 1), "fRightToeBottom": Lam[0:5].reshape(-1, 1)}, np.zeros((1, 1)))]):
        tsp[i, 0], sts[i, 0], ins[i, 0], pars[i, 0] = ts, st, inp, par
    sp = problem.spec
    opt = {"tspan": tsp, "states": sts, "inputs": ins, "params": pars}
    vel = np.array([[0.0 if sp.speed is None else sp.speed], [0.0]])
    lib = np.empty((1, 1), dtype=object)
    lib[0, 0] = {"opt": opt, "velocity": vel}
    sio.savemat(path, {"GaitLibrary": lib}, do_compression=True)


def plot(problem, sol, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    r, T, N = problem.r, problem.spec.step_time, problem.N
    t = np.linspace(0, T, N + 1)
    fig, ax = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    for i in range(6, 20):
        if r.coords[i].endswith("shin"):
            continue
        ax[0].plot(t, sol["q"][i], label=r.coords[i], ls="-" if i < 13 else "--")
    ax[0].set_ylabel("joint angle (rad)")
    ax[0].legend(ncol=4, fontsize=7)
    names = ["L hip roll", "L hip yaw", "L hip pitch", "L knee", "L toe", "R hip roll", "R hip yaw", "R hip pitch", "R knee", "R toe"]
    for i in range(10):
        ax[1].plot(t, sol["u"][i], label=names[i], ls="-" if i < 5 else "--")
    ax[1].set_ylabel("motor torque, joint side (N m)")
    ax[1].legend(ncol=5, fontsize=7)
    lam = sol["lam"]
    ax[2].plot(t, lam[0], label="F_x (toe)")
    ax[2].plot(t, lam[1] + lam[3], label="F_y")
    ax[2].plot(t, lam[2], label="F_z toe")
    ax[2].plot(t, lam[4], label="F_z heel")
    ax[2].plot(t, lam[2] + lam[4], label="F_z total")
    ax[2].set_ylabel("stance ground force, terrain frame (N)")
    ax[2].set_xlabel("time in the right-stance step (s)")
    ax[2].legend(ncol=3, fontsize=7)
    fig.suptitle("mtc gait optimize: %s" % problem.spec.terrain)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
