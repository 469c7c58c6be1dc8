"""Seeded model perturbations for robustness work: ``--perturb mass=1.1,com_x=0.02,springs=0.8,...``.

They change the simulated robot, never what it reports about itself: the packets carry the nominal drive
torque limits and gear ratios, the drives report the torque they were asked for (not the weaker one
they produced), and the numbers themselves go only into the ground-truth log header (``perturb``).

| key | meaning | nominal |
|---|---|---|
| ``mass`` | scale of every robot link's mass and inertia (not a ``--payload``) | 1 |
| ``com_x`` | pelvis CoM offset along the pelvis x axis (m) | 0 |
| ``springs`` | scale of the knee (shin) and heel spring stiffness | 1 |
| ``friction`` | scale of the foot and terrain sliding friction | 1 |
| ``torque`` | motor strength: scale of the torque every joint gets | 1 |
| ``imu_tilt_deg`` | IMU mount misalignment (deg) about an axis drawn from the seed | 0 |

A value is a number, or ``LO~HI``: drawn uniformly from the seed (``mass``: one draw per link). The
draws use their own generator seeded by ``--seed``, so the same seed gives the same robot; the realized
values (per-link mass scales, the tilt axis) are in the log header.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

KEYS = {"mass": 1.0, "com_x": 0.0, "springs": 1.0, "friction": 1.0, "torque": 1.0, "imu_tilt_deg": 0.0}
POSITIVE = ("mass", "springs", "friction", "torque")


class BadPerturb(ValueError):
    pass


def parse(s: str) -> dict:
    """``"mass=1.1,com_x=0.02"`` -> {key: (lo, hi)} (lo == hi for a number). Raises BadPerturb."""
    out = {}
    for part in [p for p in s.split(",") if p.strip()]:
        k, eq, v = part.partition("=")
        k = k.strip()
        if not eq:
            raise BadPerturb("--perturb %r: expected KEY=VALUE (keys: %s)" % (part, ", ".join(KEYS)))
        if k not in KEYS:
            raise BadPerturb("--perturb %s: unknown key (known: %s)" % (k, ", ".join(KEYS)))
        lo, tilde, hi = v.partition("~")
        try:
            a = float(lo)
            b = float(hi) if tilde else a
        except ValueError:
            raise BadPerturb("--perturb %s=%s: expected a number or LO~HI" % (k, v))
        if not (math.isfinite(a) and math.isfinite(b)) or b < a:
            raise BadPerturb("--perturb %s=%s: expected finite numbers, LO <= HI" % (k, v))
        if k in POSITIVE and not a > 0:
            raise BadPerturb("--perturb %s=%s: must be > 0" % (k, v))
        out[k] = (a, b)
    return out


def _draw(rng, lohi, n=None):
    lo, hi = lohi
    if lo == hi:
        return lo if n is None else np.full(n, lo)
    return float(rng.uniform(lo, hi)) if n is None else rng.uniform(lo, hi, n)


def apply(m: mujoco.MjModel, rob, spec: dict, seed: int) -> dict:
    """Applies the perturbations to the compiled model (in place). Returns the realized values (for the
    log header); ``torque`` is returned for the motor model, which applies it."""
    rng = np.random.default_rng([int(seed), 0x9E7])
    rec = {"spec": {k: list(v) for k, v in spec.items()}}
    if "mass" in spec:
        bodies = [b for b in range(m.nbody) if rob.robot_body[b] and m.body(b).name != "mtc_payload"]
        s = _draw(rng, spec["mass"], len(bodies))
        m.body_mass[bodies] *= s
        m.body_inertia[bodies] *= s[:, None]
        rec["mass"] = {m.body(b).name: float(x) for b, x in zip(bodies, s)}
    if "com_x" in spec:
        dx = _draw(rng, spec["com_x"])
        m.body_ipos[rob.pelvis, 0] += dx
        rec["com_x"] = dx
    if "springs" in spec:
        s = _draw(rng, spec["springs"])
        j = [j for j in range(m.njnt) if rob.robot_body[m.jnt_bodyid[j]] and m.jnt_stiffness[j] > 0]
        m.jnt_stiffness[j] *= s
        rec["springs"] = s
        rec["spring_joints"] = [m.joint(k).name for k in j]
    if "friction" in spec:
        s = _draw(rng, spec["friction"])
        g = rob.geom_terrain | (rob.geom_foot_side >= 0)
        m.geom_friction[g, 0] *= s
        rec["friction"] = s
    rec["torque"] = _draw(rng, spec["torque"]) if "torque" in spec else 1.0
    if "imu_tilt_deg" in spec:
        deg = _draw(rng, spec["imu_tilt_deg"])
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "imu")
        dq = np.concatenate([[math.cos(math.radians(deg) / 2)], math.sin(math.radians(deg) / 2) * axis])
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, m.site_quat[sid].copy(), dq)  # rotated about the axis in the IMU's own frame
        m.site_quat[sid] = q
        rec["imu_tilt_deg"] = deg
        rec["imu_tilt_axis"] = [float(x) for x in axis]
    return rec


def set_const(m: mujoco.MjModel, d: mujoco.MjData):
    """Recomputes MuJoCo's derived constants after mass changes (subtree masses, inverse weights)."""
    mujoco.mj_setConst(m, d)
