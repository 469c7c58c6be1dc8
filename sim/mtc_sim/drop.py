"""Passive drop: the unpowered robot (zero torque) released from its standing pose, a little above the
ground; reports pelvis height over time, loop-closure violation, final pose, and whether the simulation
stayed stable (finite state, no MuJoCo warnings, bounded speeds)."""
from __future__ import annotations

import math

import mujoco
import numpy as np

from . import model as M
from .sim import Options, Sim

MARKS = (0.0, 0.05, 0.1, 0.2, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0)


def run(o: Options, duration: float = 2.0, height: float = 0.1, log_path: str | None = None,
        plot_path: str | None = None) -> dict:
    o.clearance = height
    o.delay_ms = 0.0
    sim = Sim(o, log_path)
    m, d, rob = sim.m, sim.d, sim.rob
    zero = np.zeros(10)
    n = int(round(duration / sim.dt))
    z = np.zeros(n + 1)
    viol = np.zeros(n + 1)
    a = rob.base_qadr
    z[0] = d.qpos[a + 2]
    viol[0] = M.equality_violation(m, d)
    vmax = 0.0
    for k in range(1, n + 1):
        sim.step(zero)
        z[k] = d.qpos[a + 2]
        viol[k] = M.equality_violation(m, d)
        vmax = max(vmax, float(np.abs(d.qvel[rob.base_dadr:rob.base_dadr + 3]).max()))
    sim.close()
    q = d.qpos[a + 3:a + 7]
    w, x, y, zq = q
    roll = math.atan2(2 * (w * x + y * zq), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - zq * x))))
    yaw = math.atan2(2 * (w * zq + x * y), 1 - 2 * (y * y + zq * zq))
    warnings = {mujoco.mjtWarning(i).name: int(d.warning[i].number) for i in range(len(d.warning))
                if d.warning[i].number}
    finite = bool(np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all())
    if plot_path:
        plot(plot_path, np.arange(n + 1) * sim.dt, z, viol, o.scene)
    marks = {("%.2f" % t): float(z[min(n, int(round(t / sim.dt)))]) for t in MARKS if t <= duration + 1e-9}
    return dict(
        scene=o.scene, seed=o.seed, duration=duration, drop_height=height,
        pelvis_z=marks, pelvis_z_min=float(z.min()), pelvis_z_final=float(z[-1]),
        loop_closure_violation_max=float(viol.max()), loop_closure_violation_final=float(viol[-1]),
        final_pos=[float(v) for v in d.qpos[a:a + 3]], final_rpy_deg=[math.degrees(v) for v in (roll, pitch, yaw)],
        max_base_speed=vmax, mujoco_warnings=warnings,
        stable=bool(finite and not warnings and vmax < 20.0 and viol[-1] < 1e-3),
    )


def plot(path: str, t, z, viol, scene: str):
    """Pelvis height and loop-closure violation over time (PNG, written atomically)."""
    import os
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    a.plot(t, z)
    a.set_ylabel("pelvis z (m)")
    a.set_title("passive drop on %s" % scene)
    b.semilogy(t, np.maximum(viol, 1e-12))
    b.set_ylabel("loop-closure violation (m)")
    b.set_xlabel("t (s)")
    fig.tight_layout()
    d = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(d, ".%s.tmp%d.png" % (os.path.basename(path), os.getpid()))
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    os.replace(tmp, path)
