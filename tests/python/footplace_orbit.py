"""A stand-in `mtc-gait/1` library with a smooth reduced-order orbit, for foot-placement tests.

Built from the sagittal ALIP (eq. newALIP, tau = 0) with a smooth pendulum length
r_c(t) = r0 + a cos(2 pi t / T), integrated finely from a symmetric start; only what the
lateral model reads has to be meaningful (t, r_c, theta_c, mass, g, impact.minus, p_st_sw,
step_width).
"""
import json
import math


def orbit_library(name="flat", T=0.4, r0=0.95, a=0.02, step_width=0.26, p_z=0.0, n=41, mass=31.9, g=9.81,
                  constant=False):
    """A one-gait library dict. `constant=True`: r_c = r0, theta_c = 0 (constant CoM height)."""
    ts = [T * i / (n - 1) for i in range(n)]
    if constant:
        rc = [r0] * n
        th = [0.0] * n
        L = [0.0] * n
        rdot, thdot = 0.0, 0.0
    else:
        # fine integration of theta_dot = L/(m r^2), L_dot = m g r sin(theta) from theta(0) = -0.1
        rc, th, L = [], [], []
        theta, Lm = -0.1, mass * r0 * r0 * 0.6
        sub = 200
        dt = T / (n - 1) / sub
        t = 0.0
        for i in range(n):
            rc.append(r0 + a * math.cos(2 * math.pi * t / T))
            th.append(theta)
            L.append(Lm)
            if i == n - 1:
                break
            for _ in range(sub):
                r = r0 + a * math.cos(2 * math.pi * t / T)
                theta, Lm = theta + dt * Lm / (mass * r * r), Lm + dt * mass * g * r * math.sin(theta)
                t += dt
        rdot = -a * 2 * math.pi / T * math.sin(2 * math.pi)
        thdot = L[-1] / (mass * rc[-1] ** 2)
    st = {"theta_c": th[-1], "L": L[-1], "r_c": rc[-1], "rdot_c": rdot, "thetadot_c": thdot}
    dom = lambda s: {"stance": s, "outputs": ["p_st_sw_y"], "coefficients": [[0.0, step_width]]}
    gait = {
        "velocity": [0.0], "step_time": T, "phase": {"variable": "time", "t0": 0.0, "tf": T},
        "bezier_degree": 1, "step_width": step_width, "right": dom("right"), "left": dom("left"),
        "orbit": {"mass": mass, "g": g, "t": ts, "r_c": rc, "theta_c": th, "L": L,
                  "impact": {"minus": st, "plus": dict(st), "p_st_sw": [0.3, p_z]}},
    }
    return {
        "format": "mtc-gait/1", "name": name, "terrain": {"kind": "flat"},
        "grid": {"axes": [{"name": "vx", "values": [0.0]}]}, "gaits": [gait],
        "provenance": {"source": "tests/python/footplace_orbit.py", "sha256": "0" * 64,
                       "tool": "footplace test stand-in", "source_format": "mtc-template"},
    }


def write(path, **kw):
    path.write_text(json.dumps(orbit_library(**kw), indent=1) + "\n")
    return path
