"""Stand-in gait libraries for the MPC work until designed gaits land (issue 7).

`python -m mtc_codegen.standin --out trajectories` writes `trajectories/<terrain>.json`
(mtc-gait/1) for march, flat, incline-4/8/15/20, stairs-20x25, stairs-hw. Each holds one gait
whose nominal orbit comes from the ALIP model itself (eq. newALIP, tau = 0) with a smooth
pendulum length r_c(t) = r_c+ + dr * smoothstep(t/T), chosen (with theta_c+, L+) so that

    r- sin(theta-) - r+ sin(theta+) = step length     (CoM advance = P^x)
    r- cos(theta-) - r+ cos(theta+) = P^z             (eq. rcminuscos, h = step rise)
    L+ = eq. LAplus(L-, ...)                          (periodic through the impact)

The designed outputs are minimal (constant torso and hip yaws, r_c, and a swing-foot path) and
marked `mtc-standin` in provenance: these are NOT robot gaits.
"""
import argparse
import json
import math
from pathlib import Path

import numpy as np
from scipy.optimize import fsolve

from .alip import rhs
from .impact import reduced_order

M_TOTAL = 31.9
G = 9.81
T_STEP = 0.4
N_SAMPLES = 101
DEGREE = 5
TOOL = "mtc-standin 0.1.0"

# name -> (terrain json, forward speed m/s or None for stairs, rise m, run m)
TERRAINS = {
    "march": ({"kind": "march"}, 0.0, None),
    "flat": ({"kind": "flat"}, 0.5, None),
    "incline-4": ({"kind": "incline", "deg": 4.0}, 0.4, None),
    "incline-8": ({"kind": "incline", "deg": 8.0}, 0.4, None),
    "incline-15": ({"kind": "incline", "deg": 15.0}, 0.3, None),
    "incline-20": ({"kind": "incline", "deg": 20.0}, 0.3, None),
    "stairs-20x25": ({"kind": "stairs", "rise": 0.20, "run": 0.25}, None, (0.20, 0.25)),
    "stairs-hw": ({"kind": "stairs", "rise": 0.0635, "run": 0.305}, None, (0.0635, 0.305)),
}


def smoothstep(s):
    return 3 * s * s - 2 * s ** 3


def smoothstep_d(s):
    return 6 * s - 6 * s * s


def integrate(theta0, L0, r_p, dr, T=T_STEP, n=N_SAMPLES, sub=20):
    """RK4 of eq. newALIP with tau = 0; returns t, r, theta, L sampled at n points."""
    t = np.linspace(0.0, T, n)
    r_of = lambda tt: r_p + dr * smoothstep(tt / T)
    th, L = [theta0], [L0]
    x = [theta0, L0]
    for i in range(n - 1):
        h = (t[i + 1] - t[i]) / sub
        for j in range(sub):
            tt = t[i] + j * h
            k1 = rhs(x, 0.0, r_of(tt), M_TOTAL, G)
            x2 = [x[0] + h / 2 * k1[0], x[1] + h / 2 * k1[1]]
            k2 = rhs(x2, 0.0, r_of(tt + h / 2), M_TOTAL, G)
            x3 = [x[0] + h / 2 * k2[0], x[1] + h / 2 * k2[1]]
            k3 = rhs(x3, 0.0, r_of(tt + h / 2), M_TOTAL, G)
            x4 = [x[0] + h * k3[0], x[1] + h * k3[1]]
            k4 = rhs(x4, 0.0, r_of(tt + h), M_TOTAL, G)
            x = [x[0] + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                 x[1] + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])]
        th.append(x[0])
        L.append(x[1])
    return t, np.array([r_of(tt) for tt in t]), np.array(th), np.array(L)


def design(step, rise, r_p):
    """Solve for (theta+, L+, dr) of a periodic zero-torque orbit; returns the orbit dict."""
    def residual(z):
        th0, L0, dr = z
        t, r, th, L = integrate(th0, L0, r_p, dr)
        thm, Lm, rm = th[-1], L[-1], r[-1]
        px = rm * math.sin(thm) - r_p * math.sin(th0)
        pz = rm * math.cos(thm) - r_p * math.cos(th0)
        _, Lp = reduced_order(thm, Lm, rm, 0.0, r_p, (px, pz), M_TOTAL, th0)
        return [px - step, pz - rise, (Lp - L0) / 10.0]

    if step == 0.0 and rise == 0.0:
        z = np.array([0.0, 0.0, 0.0])
    else:
        th_guess = -math.asin(min(0.9, step / (2 * r_p)))
        L_guess = M_TOTAL * r_p * step / T_STEP
        z, info, ier, msg = fsolve(residual, [th_guess, L_guess, rise], full_output=True, xtol=1e-13)
        if ier != 1 or max(abs(v) for v in residual(z)) > 1e-9:
            raise RuntimeError("stand-in orbit did not converge (step %g rise %g): %s" % (step, rise, msg))
    th0, L0, dr = (float(v) for v in z)
    t, r, th, L = integrate(th0, L0, r_p, dr)
    thm, Lm, rm = float(th[-1]), float(L[-1]), float(r[-1])
    px = rm * math.sin(thm) - r_p * math.sin(th0)
    pz = rm * math.cos(thm) - r_p * math.cos(th0)
    rdot = lambda s: dr * smoothstep_d(s) / T_STEP
    orbit = {
        "mass": M_TOTAL,
        "g": G,
        "t": [float(v) for v in t],
        "r_c": [float(v) for v in r],
        "theta_c": [float(v) for v in th],
        "L": [float(v) for v in L],
        "tau": [0.0] * len(t),
        "impact": {
            "minus": {"theta_c": thm, "L": Lm, "r_c": rm, "rdot_c": rdot(1.0),
                      "thetadot_c": Lm / (M_TOTAL * rm * rm)},
            "plus": {"theta_c": th0, "L": L0, "r_c": r_p, "rdot_c": rdot(0.0),
                     "thetadot_c": L0 / (M_TOTAL * r_p * r_p)},
            "p_st_sw": [px, pz],
        },
    }
    return orbit, dr


def bernstein_fit(s, y, M=DEGREE):
    B = np.array([[math.comb(M, j) * sv ** j * (1 - sv) ** (M - j) for j in range(M + 1)] for sv in s])
    a, *_ = np.linalg.lstsq(B, np.asarray(y), rcond=None)
    return [float(round(v, 12)) for v in a]


def domain(stance, orbit, step, rise, width):
    s = np.linspace(0.0, 1.0, N_SAMPLES)
    sign = 1.0 if stance == "right" else -1.0
    rows = {
        "torso_pitch": [0.0] * (DEGREE + 1),
        "torso_roll": [0.0] * (DEGREE + 1),
        "stance_hip_yaw": [0.0] * (DEGREE + 1),
        "swing_hip_yaw": [0.0] * (DEGREE + 1),
        "r_c": bernstein_fit(s, orbit["r_c"]),
        "p_st_sw_x": bernstein_fit(s, -step + 2 * step * smoothstep(s)),
        "p_st_sw_y": [sign * width] * (DEGREE + 1),
        "p_st_sw_z": bernstein_fit(s, -rise + 2 * rise * smoothstep(s) + 0.08 * np.sin(np.pi * s) ** 2),
        "swing_toe_pitch": [0.0] * (DEGREE + 1),
    }
    d = {"stance": stance, "outputs": list(rows), "coefficients": list(rows.values())}
    if stance == "left":
        d["relabeled_from"] = "right"
    return d


def library(name):
    terrain, speed, stairs = TERRAINS[name]
    if stairs is not None:
        rise, run = stairs
        step = run
    else:
        step = speed * T_STEP
        rise = step * math.tan(math.radians(terrain.get("deg", 0.0)))
    r_p = 0.85 - 0.5 * rise
    orbit, _ = design(step, rise, r_p)
    width = 0.25
    gait = {
        "velocity": [],
        "step_time": T_STEP,
        "phase": {"variable": "time", "t0": 0.0, "tf": T_STEP},
        "bezier_degree": DEGREE,
        "step_width": width,
        "right": domain("right", orbit, step, rise, width),
        "left": domain("left", orbit, step, rise, width),
        "orbit": orbit,
    }
    return {
        "format": "mtc-gait/1",
        "name": name + "-standin",
        "terrain": terrain,
        "grid": {"axes": []},
        "gaits": [gait],
        "provenance": {
            "source": "mtc_codegen.standin (ALIP stand-in, not a robot gait)",
            "sha256": "0" * 64,
            "tool": TOOL,
            "source_format": "mtc-standin",
        },
    }


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mtc_codegen.standin")
    ap.add_argument("--out", required=True)
    ap.add_argument("--terrain", action="append")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in a.terrain or TERRAINS:
        lib = library(name)
        (out / (name + ".json")).write_text(json.dumps(lib, indent=1) + "\n")
        o = lib["gaits"][0]["orbit"]["impact"]
        print("standin: %s theta+ %.4f L+ %.3f P %s" % (name, o["plus"]["theta_c"], o["plus"]["L"],
                                                         [round(v, 4) for v in o["p_st_sw"]]))


if __name__ == "__main__":
    main()
