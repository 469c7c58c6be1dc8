"""Evaluation of a ground-truth log (see :mod:`mtc_sim.log`).

* ``distance``: horizontal displacement of the pelvis, first to last step (m); ``path_length`` along the
  way; ``mean_speed`` = distance / duration (m/s);
* ``falls``: entries into the fallen state: pelvis height above the terrain under it below
  ``fall_height`` (m), or a non-foot robot body touching the terrain; ``first_fall_t`` (s);
* ``stance_toe_torque_max`` / ``_p99``: |applied toe torque| of legs whose foot is in contact (N m);
* ``impacts``: a foot touching down after at least ``swing_min`` s in the air; for each, the toe torque
  jump of that leg: max |tau(t) - tau(t_impact^-)| over ``impact_window`` s (N m).
"""
from __future__ import annotations

import numpy as np

TOE = (4, 9)


def compute(log: dict, fall_height: float = 0.55, swing_min: float = 0.05, impact_window: float = 0.02) -> dict:
    t = np.asarray(log["t"])
    n = t.size
    if n == 0:
        raise ValueError("log has no steps")
    dt = float(log["dt"])
    p = np.asarray(log["pelvis_pos"])
    xy = p[:, :2]
    dist = float(np.linalg.norm(xy[-1] - xy[0]))
    path = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum())
    dur = float(t[-1] - t[0]) + dt
    gz = np.asarray(log["ground_z"])
    gz = np.where(np.isfinite(gz), gz, 0.0)
    height = p[:, 2] - gz
    fallen = (height < fall_height) | np.asarray(log["body_contact"], bool)
    entries = np.nonzero(fallen & ~np.concatenate([[False], fallen[:-1]]))[0]
    fc = np.asarray(log["foot_contact"], bool)
    tau = np.asarray(log["torque"])
    stance = np.concatenate([np.abs(tau[fc[:, s], TOE[s]]) for s in (0, 1)])
    impacts = []
    w = max(1, int(round(impact_window / dt)))
    air_min = max(1, int(round(swing_min / dt)))
    for s in (0, 1):
        c = fc[:, s]
        air = 0
        for k in range(n):
            if not c[k]:
                air += 1
                continue
            if air >= air_min and k > 0:
                before = tau[k - 1, TOE[s]]
                jump = float(np.abs(tau[k:k + w, TOE[s]] - before).max())
                impacts.append(dict(t=float(t[k]), leg="left" if s == 0 else "right", toe_torque_jump=jump))
            air = 0
    impacts.sort(key=lambda e: e["t"])
    jumps = [e["toe_torque_jump"] for e in impacts]
    return dict(
        steps=int(n), duration=dur, distance=dist, path_length=path, mean_speed=dist / dur,
        displacement=[float(v) for v in (xy[-1] - xy[0])],
        falls=int(entries.size), first_fall_t=float(t[entries[0]]) if entries.size else None,
        min_pelvis_height=float(height.min()), fall_height=fall_height,
        stance_toe_torque_max=float(stance.max()) if stance.size else 0.0,
        stance_toe_torque_p99=float(np.percentile(stance, 99)) if stance.size else 0.0,
        impacts=len(impacts), impact_toe_torque_jump_max=max(jumps) if jumps else 0.0,
        impact_toe_torque_jump_mean=float(np.mean(jumps)) if jumps else 0.0, impact_list=impacts,
    )


def load(path: str) -> dict:
    try:
        z = np.load(path, allow_pickle=False)
    except Exception as e:
        raise ValueError("%s: not an mtc sim log (%s)" % (path, str(e).split(".")[0]))
    if not hasattr(z, "files"):
        raise ValueError("%s: not an mtc sim log (a bare array, not an .npz)" % path)
    with z:
        need = ("t", "dt", "pelvis_pos", "ground_z", "body_contact", "foot_contact", "torque")
        missing = [k for k in need if k not in z.files]
        if missing:
            raise ValueError("%s: not an mtc sim log: missing %s" % (path, ", ".join(missing)))
        log = {k: z[k] for k in z.files}
    check(log, path)
    return log


#: Per-step arrays :func:`compute` reads and their shape after the step axis (see :mod:`mtc_sim.log`).
SHAPES = {"t": (), "pelvis_pos": (3,), "ground_z": (), "body_contact": (), "foot_contact": (2,), "torque": (10,)}


def check(log: dict, path: str) -> None:
    """Raises ValueError naming the field when an array has the wrong shape or ``dt`` is not a positive number."""
    dt = np.asarray(log["dt"])
    if dt.shape != () or not np.issubdtype(dt.dtype, np.number) or not float(dt) > 0:
        raise ValueError("%s: field dt: expected one positive number (s), found shape %s" % (path, dt.shape))
    n = np.shape(log["t"])[0] if np.ndim(log["t"]) == 1 else None
    for k, tail in SHAPES.items():
        a = np.asarray(log[k])
        if n is None or a.shape != (n,) + tail or not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
            want = "(%s)" % ", ".join(["N"] + [str(x) for x in tail])
            raise ValueError("%s: field %s: expected numbers of shape %s (N steps), found %s %s"
                             % (path, k, want, a.dtype, a.shape))
