"""Lateral foot-placement look-up table (paper, section "Lateral Stabilization of the Robot").

The model and the table of one gait; `mtc_codegen.terrain` writes one table per gait of the
velocity grid into the terrain's registry `generated/<terrain>/terrain.rs` (read by
`mtc::foot_placement::lut`).

The model is the SAME as the Rust `direct` method in `tools/src/foot_placement/mod.rs` (derivation
in the module doc of `runtime/foot_placement.rs`); this file mirrors it operation by operation,
vectorised over table nodes:

  roll-plane time-varying ALIP (eq. newALIP with tau = 0, roll plane), right stance,
      phi_dot = -L / (m H(t)^2),  L_dot = -m g H(t) phi,   y = H phi
  H(t) = r_c(t) cos(theta_c(t)) sampled on the orbit, linear interpolation (np.interp semantics);
  Hdot(t): central differences at the samples (one-sided at the ends), linearly interpolated.
  Forward Euler, N_EULER equal sub-steps on each segment [t_a, t_b], node k at t_a + k h.
  Input state: phi0 = y / H(t0), L0 = -m H(t0) ydot + m y Hdot(t0), t0 = T - time_left.
  Impact with placement p (lateral stance-to-swing, m):
      y+ = y- - p,  L+ = L- + m (p_z ydot- - p zdot-)                       (momentum transfer)
  Next step: integrate [0, T] from phi+ = y+ / H(0), L+ -> L_end(p).
  Table channels per node: L1 = L_end(y1), L2 = L_end(y2), L_minus = L- (y1,2 = W -/+ DELTA).
  Runtime: L_des = -m Hbar v_y + 0.5 m Hbar W lbar tanh(lbar T / 2)  (next stance = left),
           y_des = y1 + (L_des - L1) (y2 - y1) / (L2 - L1).
"""
import math

import numpy as np


#: Forward-Euler sub-steps per integrated segment (current step rest, next step). Same in Rust.
N_EULER = 100
#: Half-distance between the two nearby placements y1 = W - DELTA, y2 = W + DELTA (m).
DELTA = 0.02
#: Table axes (right stance): lateral CoM position y relative to the stance contact (m),
#: its rate ydot (m/s), time left in the step (s, 0 .. T). y and ydot ranges are absolute.
Y_RANGE = (-0.15, 0.45)
YDOT_RANGE = (-1.0, 1.0)
N_Y = 4
N_YDOT = 5
#: Candidate time_left node counts; the generator takes the first whose largest y_des
#: interpolation error at the cell midpoints (all y, ydot nodes) is below MIDPOINT_TOL.
N_T_CANDIDATES = (21, 41, 61, 81, 121, 161, 241)
MIDPOINT_TOL = 0.5e-3
#: Commanded lateral velocity range the table is validated over (not an axis: v_y enters only
#: through L_des, on which y_des depends linearly).
VY_RANGE = (-0.5, 0.5)

#: Names of the params array, in order (Rust reads them by these indices).
PARAMS = [
    "mass", "g", "step_time", "step_width", "H_bar", "l_bar", "y1", "y2", "n_euler",
    "delta", "vy_min", "vy_max", "gait_index", "p_z", "zdot_minus",
]
CHANNELS = ["L1", "L2", "L_minus"]


class FootplaceError(ValueError):
    """Bad gait input for the foot-placement model."""


def pick_gait(lib):
    """Index of the gait whose commanded velocity has the smallest norm, among gaits with an orbit
    (ties: lowest index). The Rust model uses the same rule."""
    best, best_n = None, None
    for i, g in enumerate(lib["gaits"]):
        if not g.get("orbit"):
            continue
        n = math.sqrt(sum(float(v) * float(v) for v in g.get("velocity", [])))
        if best is None or n < best_n:
            best, best_n = i, n
    return best


def step_width(g):
    """W (m): `step_width` if given, else |p_st_sw_y| at the end of the right-stance Bezier
    (its last coefficient, s = 1)."""
    w = g.get("step_width")
    if w is not None:
        return abs(float(w))
    dom = g["right"]
    if "p_st_sw_y" in dom["outputs"]:
        row = dom["coefficients"][dom["outputs"].index("p_st_sw_y")]
        return abs(float(row[-1]))
    return None


def hdot_nodes(t, h):
    """Central differences at interior samples, one-sided at the ends."""
    n = len(t)
    d = np.empty(n)
    d[0] = (h[1] - h[0]) / (t[1] - t[0])
    d[n - 1] = (h[n - 1] - h[n - 2]) / (t[n - 1] - t[n - 2])
    for i in range(1, n - 1):
        d[i] = (h[i + 1] - h[i - 1]) / (t[i + 1] - t[i - 1])
    return d


def model_of(lib, where="gait", gi=None):
    """The lateral model's constants of gait `gi` (default: `pick_gait`) of a parsed gait library
    (dict). Raises FootplaceError."""
    if gi is None:
        gi = pick_gait(lib)
    if gi is None:
        raise FootplaceError("%s: gaits[*].orbit: no gait has a nominal orbit" % where)
    g = lib["gaits"][gi]
    o = g.get("orbit")
    if not o:
        raise FootplaceError("%s: gaits[%d].orbit: missing (foot placement needs the nominal orbit)" % (where, gi))
    t = np.asarray(o["t"], dtype=float)
    rc = np.asarray(o["r_c"], dtype=float)
    th = np.asarray(o["theta_c"], dtype=float)
    if len(t) < 2 or len(rc) != len(t) or len(th) != len(t):
        raise FootplaceError("%s: gaits[%d].orbit: t, r_c, theta_c need equal lengths >= 2" % (where, gi))
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
        raise FootplaceError("%s: gaits[%d].orbit.t: not strictly increasing" % (where, gi))
    h = rc * np.cos(th)
    if not np.all(np.isfinite(h)) or np.any(h <= 0.1):
        raise FootplaceError("%s: gaits[%d].orbit: CoM height r_c cos(theta_c) must be > 0.1 m" % (where, gi))
    w = step_width(g)
    if w is None or not (0.0 < w < 1.5):
        raise FootplaceError("%s: gaits[%d].step_width: missing or out of (0, 1.5) m, and no p_st_sw_y output" % (where, gi))
    m = float(o["mass"])
    grav = float(o["g"])
    T = float(t[-1] - t[0])
    # Time over the step runs 0 .. T: shift the samples so they start at 0.
    t = t - t[0]
    mi = o["impact"]["minus"]
    zdot_m = float(mi["rdot_c"]) * math.cos(float(mi["theta_c"])) - float(mi["r_c"]) * math.sin(float(mi["theta_c"])) * float(mi["thetadot_c"])
    p_z = float(o["impact"]["p_st_sw"][1])
    # Time average of H (trapezoid), the H of the L_des formula.
    h_bar = float(np.sum((h[1:] + h[:-1]) * 0.5 * np.diff(t)) / T)
    l_bar = math.sqrt(grav / h_bar)
    return {
        "gait_index": gi, "mass": m, "g": grav, "T": T, "t": t, "H": h, "Hdot": hdot_nodes(t, h),
        "W": w, "H_bar": h_bar, "l_bar": l_bar, "p_z": p_z, "zdot_minus": zdot_m,
        "y1": w - DELTA, "y2": w + DELTA,
    }


def integrate(md, t_a, t_b, phi, L):
    """Forward Euler of the roll-plane ALIP over [t_a, t_b] (arrays broadcast), N_EULER steps."""
    m, g = md["mass"], md["g"]
    h = (t_b - t_a) / N_EULER
    for k in range(N_EULER):
        tk = t_a + k * h
        H = np.interp(tk, md["t"], md["H"])
        phi, L = phi - h * L / (m * H * H), L - h * m * g * H * phi  # eq. newALIP (roll plane)
    return phi, L


def predict(md, y, ydot, time_left):
    """(L1, L2, L_minus) for right stance; arrays broadcast."""
    m, T = md["mass"], md["T"]
    t0 = T - time_left
    H0 = np.interp(t0, md["t"], md["H"])
    Hd0 = np.interp(t0, md["t"], md["Hdot"])
    phi = y / H0
    L = -m * H0 * ydot + m * y * Hd0
    phi, L = integrate(md, t0, T, phi, L)
    HT = md["H"][-1]
    ym = HT * phi
    ydm = -L / (m * HT) + ym * md["zdot_minus"] / HT
    out = []
    for p in (md["y1"], md["y2"]):
        yp = ym - p
        Lp = L + m * (md["p_z"] * ydm - p * md["zdot_minus"])  # momentum transfer to the new contact
        _, Le = integrate(md, 0.0, T, yp / md["H"][0], Lp)
        out.append(Le)
    return out[0], out[1], L


def l_des(md, vy):
    """Desired L_x at the end of the next (left-stance) step (DESIGN.md, Gong & Grizzle)."""
    m, H, l, W, T = md["mass"], md["H_bar"], md["l_bar"], md["W"], md["T"]
    return -m * H * vy + 0.5 * m * H * W * l * math.tanh(l * T / 2.0)


def axes(md, n_t):
    return [
        ("y", np.linspace(Y_RANGE[0], Y_RANGE[1], N_Y), "m"),
        ("ydot", np.linspace(YDOT_RANGE[0], YDOT_RANGE[1], N_YDOT), "m/s"),
        ("time_left", np.linspace(0.0, md["T"], n_t), "s"),
    ]


def table(md, n_t):
    """Array shape (N_Y, N_YDOT, n_t, 3): channels L1, L2, L_minus."""
    ay, ayd, at = (a[1] for a in axes(md, n_t))
    Y, YD, TL = np.meshgrid(ay, ayd, at, indexing="ij")
    L1, L2, Lm = predict(md, Y, YD, TL)
    return np.stack([L1, L2, Lm], axis=-1)


def y_des_of(md, L1, L2, vy=0.0):
    return md["y1"] + (l_des(md, vy) - L1) * (md["y2"] - md["y1"]) / (L2 - L1)


def midpoint_error(md, n_t):
    """Largest |y_des(interpolated) - y_des(model)| at the time_left cell midpoints, over all
    y, ydot nodes (y_des is affine in y, ydot and v_y, so only time_left needs resolving)."""
    tab = table(md, n_t)
    ay, ayd, at = (a[1] for a in axes(md, n_t))
    tm = 0.5 * (at[1:] + at[:-1])
    Y, YD, TM = np.meshgrid(ay, ayd, tm, indexing="ij")
    L1, L2, _ = predict(md, Y, YD, TM)
    exact = y_des_of(md, L1, L2)
    mid = 0.5 * (tab[:, :, 1:, :] + tab[:, :, :-1, :])
    interp = y_des_of(md, mid[..., 0], mid[..., 1])
    return float(np.max(np.abs(interp - exact)))


def choose_n_t(md):
    """(n_t, midpoint error): the first candidate meeting MIDPOINT_TOL (else the finest)."""
    for n in N_T_CANDIDATES:
        e = midpoint_error(md, n)
        if e < MIDPOINT_TOL:
            break
    return n, e


def params(md):
    return [
        md["mass"], md["g"], md["T"], md["W"], md["H_bar"], md["l_bar"], md["y1"], md["y2"],
        float(N_EULER), DELTA, VY_RANGE[0], VY_RANGE[1], float(md["gait_index"]), md["p_z"],
        md["zdot_minus"],
    ]
