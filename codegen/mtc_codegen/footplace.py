"""Lateral foot-placement look-up table (paper, section "Lateral Stabilization of the Robot").

Writes `generated/<terrain>/footplace.h` (human-readable header: model, axes, ranges, layout,
accessor declarations) and `footplace.c` (the table as `static const double` arrays plus
accessors `mtc_<ident>_footplace_*`), compiled by build.rs into `mtc::ffi::<ident>`.

The model is the SAME as the Rust `direct` method in `runtime/foot_placement.rs` (read its module
doc for the derivation); this file mirrors it operation by operation, vectorised over table nodes:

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
import json
import math
import sys
from pathlib import Path

import numpy as np

from .banner import banner, sha256_of

GENERATOR = "mtc_codegen.footplace 0.1.0"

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


def model_of(lib, where="gait"):
    """The lateral model's constants from a parsed gait library (dict). Raises FootplaceError."""
    gi = pick_gait(lib)
    if gi is None:
        raise FootplaceError("%s: gaits[*].orbit: no gait has a nominal orbit" % where)
    g = lib["gaits"][gi]
    o = g["orbit"]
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


def _num(x):
    r = repr(float(x))
    return r if ("." in r or "e" in r or "n" in r) else r + ".0"


def _arr(name, values, per_line=6, indent="    "):
    vals = [_num(v) for v in values]
    lines = [indent + ", ".join(vals[i:i + per_line]) + "," for i in range(0, len(vals), per_line)]
    return "static const double %s[%d] = {\n%s\n};\n" % (name, len(vals), "\n".join(lines))


def render(md, terrain, sha, where):
    ident = terrain.replace("-", "_")
    pre = "mtc_%s_footplace" % ident
    PRE = pre.upper()
    ban_c = banner(GENERATOR, sha)
    ban_h = ban_c
    n_t, mid_err = choose_n_t(md)
    ax = axes(md, n_t)
    tab = table(md, n_t)
    nbytes = tab.size * 8
    if not np.all(np.isfinite(tab)):
        raise FootplaceError("%s: foot-placement table has non-finite entries" % where)
    hdr = []
    hdr.append(ban_h)
    hdr.append("/* Lateral foot-placement look-up table, terrain `%s` (paper: Lateral Stabilization).\n" % terrain)
    hdr.append(" *\n * Model: roll-plane time-varying ALIP (see runtime/foot_placement.rs), right stance,\n")
    hdr.append(" * orbit of gaits[%d] (smallest |velocity|), forward Euler, %d sub-steps per segment.\n" % (md["gait_index"], N_EULER))
    hdr.append(" * m = %s kg, g = %s m/s^2, T = %s s, W = %s m, Hbar = %s m, lbar = %s 1/s,\n" % (
        _num(md["mass"]), _num(md["g"]), _num(md["T"]), _num(md["W"]), _num(md["H_bar"]), _num(md["l_bar"])))
    hdr.append(" * p_z = %s m, zdot- = %s m/s, placements y1 = %s m, y2 = %s m.\n *\n" % (
        _num(md["p_z"]), _num(md["zdot_minus"]), _num(md["y1"]), _num(md["y2"])))
    hdr.append(" * Axes (uniform, row-major, last fastest; then %d channels %s):\n" % (len(CHANNELS), ", ".join(CHANNELS)))
    for k, (n, a, u) in enumerate(ax):
        hdr.append(" *   %d %-10s %3d nodes  [%s, %s] %s\n" % (k, n, len(a), _num(a[0]), _num(a[-1]), u))
    hdr.append(" * y: lateral CoM position relative to the stance contact (+ left), ydot its rate,\n")
    hdr.append(" * time_left: time to the coming impact. Channels (N m s, L_x about +x forward):\n")
    hdr.append(" * L1, L2: predicted L_x at the end of the NEXT step for placements y1, y2;\n")
    hdr.append(" * L_minus: predicted L_x about the current stance contact just before the coming impact.\n")
    hdr.append(" * Not an axis: commanded v_y, validated over [%s, %s] m/s (enters through L_des).\n" % (_num(VY_RANGE[0]), _num(VY_RANGE[1])))
    hdr.append(" * Left stance: mirror (y, ydot, v_y, outputs negated).\n")
    hdr.append(" * Resolution: time_left nodes = first of %s with the largest y_des interpolation\n" % (N_T_CANDIDATES,))
    hdr.append(" * error at the cell midpoints < %s mm: %.3f mm here (y_des is affine in y, ydot, v_y).\n" % (
        _num(MIDPOINT_TOL * 1e3), mid_err * 1e3))
    hdr.append(" * Table size: %d doubles = %d bytes.\n */\n" % (tab.size, nbytes))
    guard = "%s_H" % PRE
    hdr.append("#ifndef %s\n#define %s\n\n" % (guard, guard))
    hdr.append("#define %s_N_Y %d\n#define %s_N_YDOT %d\n#define %s_N_T %d\n#define %s_N_CHANNELS %d\n" % (
        PRE, N_Y, PRE, N_YDOT, PRE, n_t, PRE, len(CHANNELS)))
    hdr.append("#define %s_N_PARAMS %d\n\n" % (PRE, len(PARAMS)))
    hdr.append("/* 1 when this build has a table for the terrain. */\nint %s_available(void);\n" % pre)
    hdr.append("/* Axis k (0 y, 1 ydot, 2 time_left); *n receives its length. NULL for other k. */\n")
    hdr.append("const double *%s_axis(int k, int *n);\n" % pre)
    hdr.append("/* Table values [iy][iydot][it][channel]; *n receives the count. */\n")
    hdr.append("const double *%s_data(int *n);\n" % pre)
    hdr.append("/* Model constants, in order: %s. */\n" % ", ".join(PARAMS))
    hdr.append("const double *%s_params(int *n);\n\n#endif\n" % pre)

    c = []
    c.append(ban_c)
    c.append("/* Lateral foot-placement table for terrain `%s`; see footplace.h. */\n" % terrain)
    c.append('#include "footplace.h"\n\n')
    for k, (n, a, u) in enumerate(ax):
        c.append("/* axis %d: %s (%s) */\n" % (k, n, u))
        c.append(_arr("%s_axis_%s" % (pre, n), a))
    c.append("/* params: %s */\n" % ", ".join(PARAMS))
    c.append(_arr("%s_params_v" % pre, params(md), per_line=4))
    c.append("/* data[iy][iydot][it][L1, L2, L_minus]; one line per time_left node */\n")
    c.append("static const double %s_data_v[%d] = {\n" % (pre, tab.size))
    ay, ayd, at = (a[1] for a in ax)
    for i in range(N_Y):
        for j in range(N_YDOT):
            c.append("    /* y = %s, ydot = %s */\n" % (_num(ay[i]), _num(ayd[j])))
            for k in range(n_t):
                c.append("    %s,\n" % ", ".join(_num(v) for v in tab[i, j, k]))
    c.append("};\n\n")
    c.append("int %s_available(void) { return 1; }\n\n" % pre)
    c.append("const double *%s_axis(int k, int *n) {\n" % pre)
    for k, (n, a, u) in enumerate(ax):
        c.append("    if (k == %d) { *n = %d; return %s_axis_%s; }\n" % (k, len(a), pre, n))
    c.append("    *n = 0;\n    return 0;\n}\n\n")
    c.append("const double *%s_data(int *n) { *n = %d; return %s_data_v; }\n\n" % (pre, tab.size, pre))
    c.append("const double *%s_params(int *n) { *n = %d; return %s_params_v; }\n" % (pre, len(PARAMS), pre))
    return "".join(hdr), "".join(c), nbytes, n_t, mid_err


def render_stub(terrain, sha, reason):
    """Files for a terrain without a usable orbit: same API, `_available()` returns 0."""
    ident = terrain.replace("-", "_")
    pre = "mtc_%s_footplace" % ident
    guard = "%s_H" % pre.upper()
    h = banner(GENERATOR, sha) + (
        "/* No lateral foot-placement table for terrain `%s`: %s. */\n"
        "#ifndef %s\n#define %s\n\nint %s_available(void);\n"
        "const double *%s_axis(int k, int *n);\nconst double *%s_data(int *n);\n"
        "const double *%s_params(int *n);\n\n#endif\n" % (terrain, reason, guard, guard, pre, pre, pre, pre))
    c = banner(GENERATOR, sha) + (
        '#include "footplace.h"\n\n/* %s */\nint %s_available(void) { return 0; }\n'
        "const double *%s_axis(int k, int *n) { (void)k; *n = 0; return 0; }\n"
        "const double *%s_data(int *n) { *n = 0; return 0; }\n"
        "const double *%s_params(int *n) { *n = 0; return 0; }\n" % (reason, pre, pre, pre, pre))
    return h, c


def generate_terrain(gait_path, out_dir, terrain):
    gait_path = Path(gait_path)
    where = "trajectories/%s" % gait_path.name
    lib = json.loads(gait_path.read_text())
    sha = sha256_of([gait_path])
    if pick_gait(lib) is None:
        print("gen: footplace %s: no gait has a nominal orbit; writing an unavailable table" % terrain,
              file=sys.stderr)
        h, c = render_stub(terrain, sha, "no gait in %s has a nominal orbit" % where)
    else:
        try:
            md = model_of(lib, where)
            h, c, nbytes, n_t, mid_err = render(md, terrain, sha, where)
        except (FootplaceError, KeyError, TypeError) as e:
            print("mtc gen: error: %s" % (e if isinstance(e, FootplaceError) else "%s: field %s: missing or wrong type" % (where, e)),
                  file=sys.stderr)
            sys.exit(2)
        print("gen: footplace %s: %d time_left nodes, midpoint error %.3f mm, table %d bytes" % (
            terrain, n_t, mid_err * 1e3, nbytes), file=sys.stderr)
    Path(out_dir, "footplace.h").write_text(h)
    Path(out_dir, "footplace.c").write_text(c)
