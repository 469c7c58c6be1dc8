"""Metrics of one closed-loop run (``mtc sim run``): the simulator's ground-truth log (:mod:`mtc_sim.log`),
the controller's per-tick log (``mtc run --log``, docs/controller.md) and the exit summaries of both.

Alignment: the simulator's row k describes t_k = k dt, the state of the k-th reply; the controller's
ticks that had a valid packet are taken in order, the i-th such tick being row i (loopback in lockstep
loses nothing; a tick without a valid packet, e.g. the first send, is not aligned).

Metrics (SI units; W the world frame, z up):

* ``distance_m``: horizontal pelvis displacement first to last row; ``drift_m``: the largest horizontal
  excursion of the pelvis from its start (stand/march); ``fell`` / ``fell_at_s``: the first entry into the
  fallen state (:mod:`mtc_sim.metrics`: pelvis below ``fall_height`` above the terrain, or a non-foot
  body on it);
* ``ground_gain_m``: height gained by the terrain under the pelvis (stairs, slopes);
* ``segments``: per script item, the command and the true mean velocity over its last 2 s;
* ``mean_speed_mps``: mean of the true pelvis velocity along the command's direction over the ticks in
  ``walk`` (over the whole run when it never walks), ``commanded_speed_mps`` the mean of the controller's
  ramped command over the same ticks; ``speed_window_s`` their length;
* ``tracking_rms``: RMS of y - y_d per output (names ``OUTPUTS``) over the ticks in march/walk;
* ``toe_torque_p99_nm``: p99 of |applied toe torque| of feet in contact (ground truth);
  ``toe_torque_jump_nm``: at each true touchdown, max |tau_toe(t) - tau_toe(t_impact^-)| over 20 ms
  (``max``, ``mean``, ``count``);
* ``tick_us``: p50/p99/max of the controller's tick durations (from its log, else its summary);
  ``tick_p99_us`` the p99;
* ``estimator_rms``: RMS error of the controller's estimates against the truth on aligned rows:
  ``pelvis_vel`` (m/s, |v_est - v_true| over x, y, z, W) and ``pelvis_vel_x``/``_y``/``_z`` after the
  first ``SETTLE_S`` = 0.5 s (the filter's start-up; ``pelvis_vel_from_start`` includes it), all of them
  over the rows before the first fall (a fallen robot's estimate is not judged), ``L_y``
  (sagittal angular momentum about the stance foot's toe-heel midpoint, N m s), ``L_x`` (lateral),
  ``theta_c`` (atan(x_c / z_c) of the CoM relative to that point, rad), in ticks where a stance is defined;
* ``faults``: the controller's fault counters and events, the link's statistics and the simulator's.
"""
from __future__ import annotations

import json
import math

import numpy as np

from . import metrics as GT

#: The nine virtual constraints (eq. h; DESIGN.md "The controller"), the order of y in the log.
OUTPUTS = ("torso_pitch", "torso_roll", "stance_hip_yaw", "swing_hip_yaw", "r_c", "p_st_sw_x", "p_st_sw_y",
           "p_st_sw_z", "swing_toe_pitch")
MODES = ("damping", "stand", "march", "walk")
TOE = (4, 9)
IMPACT_WINDOW_S = 0.02
SETTLE_S = 0.5  # the estimator's start-up, left out of its pelvis-velocity RMS (reported apart)


# ------------------------------------------------------------------ the controller's log
def load_ctrl(path: str) -> dict:
    """The controller's log (``mtc run --log``, docs/controller.md: a line ``MTCLOG 1 {json header}``, then
    records of ``record_f64`` little-endian f64 in the header's ``columns`` order) as a dict: every column
    by its name, plus the groups ``y``, ``y_d`` (N, 9), ``tau`` (N, 10), ``velocity`` (N, 2; the ramped
    command), ``est_pelvis_vel`` (N, 3), ``est_l`` (N, 2), ``est_theta_c``, ``mode``, ``stance``,
    ``input_ok``, ``tick_us``, ``t`` (N,), and ``header``."""
    with open(path, "rb") as f:
        data = f.read()
    nl = data.find(b"\n")
    if nl < 0 or not data.startswith(b"MTCLOG 1 "):
        raise ValueError("%s: not an mtc run log (no MTCLOG 1 header)" % path)
    head = json.loads(data[len(b"MTCLOG 1 "):nl].decode())
    cols = list(head["columns"])
    n = len(cols)
    body = data[nl + 1:]
    m = len(body) // (8 * n)  # a log cut short keeps its whole records
    a = np.frombuffer(body[:m * 8 * n], "<f8").reshape(m, n)
    c = {name: a[:, i] for i, name in enumerate(cols)}

    def group(prefix, names=None):
        keys = [k for k in cols if k.startswith(prefix)] if names is None else [prefix + x for x in names]
        return np.stack([c[k] for k in keys], axis=1) if keys and all(k in c for k in keys) else None

    out = dict(c)
    out["header"] = head
    out["output_names"] = [k[2:] for k in cols if k.startswith("y.")]
    out["y"], out["y_d"], out["tau"] = group("y."), group("y_d."), group("tau.")
    out["velocity"] = group("", ["vx", "vy"])
    out["est_pelvis_vel"] = group("est.pelvis_vel.", "xyz")
    out["est_l"] = group("est.l.", "xy")
    out["est_theta_c"] = c.get("est.theta_c")
    return {k: v for k, v in out.items() if v is not None}


def _get(c: dict, *names):
    for n in names:
        if n in c:
            return np.asarray(c[n])
    return None


def _outputs(ctrl):
    return tuple(ctrl.get("output_names") or OUTPUTS)


# ------------------------------------------------------------------ ground truth of L and theta_c
class Kinematics:
    """The robot alone (generated/model/cassie.xml) to evaluate the true foot points, L and theta_c
    from the log's robot coordinates ``qpos``/``qvel`` (names ``qpos_names``)."""

    def __init__(self, names):
        import mujoco
        from . import model as M
        self.mj = mujoco
        self.m = mujoco.MjModel.from_xml_path(M.default_model_path())
        self.d = mujoco.MjData(self.m)
        m = self.m
        qadr, dadr = [], []
        names = [str(n) for n in names]
        by_name = {}
        for j in range(m.njnt):
            nq = {0: 7, 1: 4}.get(int(m.jnt_type[j]), 1)
            nv = {0: 6, 1: 3}.get(int(m.jnt_type[j]), 1)
            for k in range(nq):
                by_name[m.joint(j).name + ("[%d]" % k if nq > 1 else "")] = m.jnt_qposadr[j] + k
            by_name.setdefault("__dof__" + m.joint(j).name, (m.jnt_dofadr[j], nv))
        for n in names:
            if n not in by_name:
                raise ValueError("ground truth: robot coordinate %s not in the robot model" % n)
            qadr.append(by_name[n])
        self.qadr = np.array(qadr)
        # velocities: the log's qvel follows the same joints in order
        seen = []
        for n in names:
            j = n.split("[")[0]
            if j not in seen:
                seen.append(j)
        for j in seen:
            a, nv = by_name["__dof__" + j]
            dadr.extend(range(a, a + nv))
        self.dadr = np.array(dadr)
        self.sites = [[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "%s_%s" % (s, p)) for p in ("toe", "heel")]
                      for s in ("left", "right")]
        if min(min(x) for x in self.sites) < 0:
            raise ValueError("robot model: left/right toe and heel sites not found")
        self.pelvis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
        self.mass = float(m.body_subtreemass[self.pelvis])

    def at(self, qpos, qvel):
        """(foot midpoints (2, 3), CoM (3,), CoM velocity (3,), angular momentum about the CoM (3,)), W."""
        mj, m, d = self.mj, self.m, self.d
        d.qpos[self.qadr] = qpos
        d.qvel[self.dadr] = qvel
        mj.mj_kinematics(m, d)
        mj.mj_comPos(m, d)
        mj.mj_comVel(m, d)
        mj.mj_subtreeVel(m, d)
        feet = np.array([(d.site_xpos[a] + d.site_xpos[b]) / 2 for a, b in self.sites])
        return feet, d.subtree_com[self.pelvis].copy(), d.subtree_linvel[self.pelvis].copy(), \
            d.subtree_angmom[self.pelvis].copy()


def true_reduced(truth: dict, rows: np.ndarray, stance: np.ndarray):
    """True (L_x, L_y, theta_c) about the stance foot midpoint at the given rows (stance 0 left, 1 right)."""
    kin = Kinematics(truth["qpos_names"])
    out = np.zeros((rows.size, 3))
    for i, (k, s) in enumerate(zip(rows, stance)):
        feet, c, v, Lc = kin.at(truth["qpos"][k], truth["qvel"][k])
        p = feet[int(s)]
        r = c - p
        L = Lc + kin.mass * np.cross(r, v)  # L about p = L about the CoM + m (c - p) x v_c
        out[i] = (L[0], L[1], math.atan2(r[0], r[2]))
    return out


# ------------------------------------------------------------------ metrics
def _ground_gain(truth):
    """Height gained by the terrain under the pelvis, first to last row (m; stairs, slopes)."""
    g = np.asarray(truth["ground_z"], float)
    g = g[np.isfinite(g)]
    return float(g[-1] - g[0]) if g.size else 0.0


def _rms(x):
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x * x))) if x.size else None


def _commanded(script: str | None, speed: str | None):
    """The velocity of the first walk command of the script, else --speed, else None."""
    v = None
    if speed:
        v = [float(x) for x in speed.split(",")] + [0.0]
    if script:
        parts = script.replace(":", " ").split()
        for i, w in enumerate(parts):
            if w == "walk" and i + 1 < len(parts):
                try:
                    v = [float(x) for x in parts[i + 1].split(",")] + [0.0]
                except ValueError:
                    pass
                break
    return None if v is None else v[:2]


def parse_script(script: str | None, speed: str | None = None):
    """[(t0, mode, [vx, vy])] of a script "0:stand 2:march 4:walk 0.5,0 25:stand" (times in s); a walk
    without a velocity takes --speed (else 0.5 m/s, mtc run's default is not known here: 0)."""
    if not script:
        return []
    base = [float(x) for x in speed.split(",")] + [0.0] if speed else [0.0, 0.0]
    out = []
    for tok in script.split():
        if ":" in tok:
            t, _, mode = tok.partition(":")
            mode, _, vel = mode.partition(":")
            try:
                v = list(base[:2]) if not vel else ([float(x) for x in vel.split(",")] + [0.0])[:2]
                out.append([float(t), mode, v if mode == "walk" else [0.0, 0.0]])
            except ValueError:
                raise ValueError("--script: %r: expected TIME:MODE[:VX,VY]" % tok)
        elif out and out[-1][1] == "walk":
            v = [float(x) for x in tok.split(",")] + [0.0]
            out[-1][2] = v[:2]
    return [tuple(x) for x in out]


def segments(truth: dict, script: str | None, speed: str | None, settle_s: float = 2.0):
    """Per script item: its window, the command, and the true mean pelvis velocity (W, x y) over the
    window's last ``settle_s`` seconds (the speed "after each ramp")."""
    items = parse_script(script, speed)
    t = np.asarray(truth["t"])
    v = np.asarray(truth["pelvis_vel"])[:, :2]
    end = float(t[-1]) if t.size else 0.0
    out = []
    for i, (t0, mode, cmd) in enumerate(items):
        t1 = items[i + 1][0] if i + 1 < len(items) else end
        sel = (t >= max(t0, t1 - settle_s)) & (t < t1)
        vm = v[sel].mean(axis=0) if sel.any() else np.full(2, np.nan)
        out.append(dict(t0=t0, t1=t1, mode=mode, command=cmd, true_velocity=[float(x) for x in vm],
                        error=float(np.linalg.norm(vm - np.asarray(cmd))) if sel.any() else None))
    return out


def compute(truth: dict, ctrl: dict | None, summary: dict | None, fall_height: float = 0.55,
            script: str | None = None, speed: str | None = None, reduced: bool = True) -> dict:
    g = GT.compute(truth, fall_height=fall_height)
    dt = float(truth["dt"])
    t = np.asarray(truth["t"])
    p = np.asarray(truth["pelvis_pos"])
    xy = p[:, :2] - p[0, :2]
    v_true = np.asarray(truth["pelvis_vel"])
    r = dict(
        duration_s=g["duration"], steps=g["steps"], distance_m=g["distance"], displacement_m=g["displacement"],
        drift_m=float(np.linalg.norm(xy, axis=1).max()), ground_gain_m=_ground_gain(truth), fell=g["falls"] > 0, fell_at_s=g["first_fall_t"],
        falls=g["falls"], min_pelvis_height_m=g["min_pelvis_height"],
        toe_torque_p99_nm=g["stance_toe_torque_p99"], toe_torque_max_nm=g["stance_toe_torque_max"],
        toe_torque_jump_nm=dict(max=g["impact_toe_torque_jump_max"], mean=g["impact_toe_torque_jump_mean"],
                                count=g["impacts"]),
        impacts=[dict(t=e["t"], leg=e["leg"], jump_nm=e["toe_torque_jump"]) for e in g["impact_list"]],
    )
    c_sum = (summary or {}).get("controller") or {}
    s_sum = (summary or {}).get("simulator") or {}
    n = t.size
    rows = None
    walk_rows = np.zeros(n, bool)
    cmd_v = None
    if ctrl:
        ok = _get(ctrl, "input_ok")
        m = np.asarray(ctrl["t"]).shape[0]
        idx = np.nonzero(ok.astype(bool))[0] if ok is not None else np.arange(m)
        idx = idx[:n]
        rows = np.arange(idx.size)
        mode = _get(ctrl, "mode")
        if mode is not None:
            mode_al = mode[idx].astype(int)
            walk_rows[rows[mode_al == 3]] = True
            r["mode_time_s"] = {MODES[k]: float(np.sum(mode == k) * dt) for k in range(4)}
            r["final_mode"] = MODES[int(mode[-1])] if mode.size else None
        vel = _get(ctrl, "velocity")
        if vel is not None and walk_rows.any():
            cmd_v = vel[idx][walk_rows[rows]]
        y, yd = _get(ctrl, "y"), _get(ctrl, "y_d")
        if y is not None and yd is not None and mode is not None:
            gait = (mode == 2) | (mode == 3)
            if gait.any():
                e = (y - yd)[gait]
                names = _outputs(ctrl)
                r["tracking_rms"] = {names[j]: _rms(e[:, j]) for j in range(min(len(names), e.shape[1]))}
            else:
                r["tracking_rms"] = {}
        tick = _get(ctrl, "tick_us")
        if tick is not None and tick.size:
            r["tick_us"] = dict(p50=float(np.percentile(tick, 50)), p99=float(np.percentile(tick, 99)),
                                max=float(tick.max()))
        # estimator against ground truth
        est_v = _get(ctrl, "est_pelvis_vel", "estimate_pelvis_vel", "pelvis_vel")
        est = {}
        # the estimator is judged while the robot is up: rows before the first fall
        up = t[rows] < (g["first_fall_t"] if g["first_fall_t"] is not None else np.inf)
        idx, rows = idx[up], rows[up]
        if est_v is not None and rows.size:
            ev_all = est_v[idx] - v_true[rows]
            settled = t[rows] >= t[0] + SETTLE_S
            ev = ev_all[settled] if settled.any() else ev_all
            est["pelvis_vel"] = float(np.sqrt(np.mean(np.sum(ev * ev, axis=1))))
            for j, ax in enumerate("xyz"):
                est["pelvis_vel_" + ax] = _rms(ev[:, j])
            est["pelvis_vel_from_start"] = float(np.sqrt(np.mean(np.sum(ev_all * ev_all, axis=1))))
        est_L = _get(ctrl, "est_l", "estimate_l", "l")
        est_th = _get(ctrl, "est_theta_c", "estimate_theta_c", "theta_c")
        stance = _get(ctrl, "stance")
        if reduced and est_L is not None and est_th is not None and stance is not None and mode is not None:
            sel = np.nonzero(mode[idx] >= 2)[0]
            if sel.size:
                step = max(1, sel.size // 2000)  # at most ~2000 rows of forward kinematics
                sel = sel[::step]
                tr = true_reduced(truth, rows[sel], stance[idx][sel].astype(int))
                est["L_x"] = _rms(est_L[idx][sel, 0] - tr[:, 0])
                est["L_y"] = _rms(est_L[idx][sel, 1] - tr[:, 1])
                est["theta_c"] = _rms(est_th[idx][sel] - tr[:, 2])
        r["estimator_rms"] = est
    else:
        r["tracking_rms"] = {}
        r["estimator_rms"] = {}
    if "tick_us" not in r and c_sum.get("tick_us"):
        r["tick_us"] = c_sum["tick_us"]
    r["tick_p99_us"] = (r.get("tick_us") or {}).get("p99")
    # speed: true pelvis velocity along the command over the walk ticks
    if cmd_v is None:
        cv = _commanded(script, speed)
        cmd_v = None if cv is None else np.tile(cv, (max(1, int(walk_rows.sum())), 1))
    sel = walk_rows if walk_rows.any() else np.ones(n, bool)
    vw = v_true[sel, :2]
    if cmd_v is not None and cmd_v.size:
        cm = cmd_v.mean(axis=0)
        norm = float(np.linalg.norm(cm))
        direction = cm / norm if norm > 1e-9 else np.array([1.0, 0.0])
        r["mean_speed_mps"] = float(np.mean(vw @ direction))
        r["commanded_speed_mps"] = norm
        r["mean_velocity_mps"] = [float(x) for x in vw.mean(axis=0)]
        r["commanded_velocity_mps"] = [float(x) for x in cm]
    else:
        r["mean_speed_mps"] = float(np.linalg.norm(vw.mean(axis=0))) if vw.size else 0.0
        r["commanded_speed_mps"] = 0.0
        r["mean_velocity_mps"] = [float(x) for x in vw.mean(axis=0)] if vw.size else [0.0, 0.0]
    r["speed_window_s"] = float(sel.sum() * dt)
    r["segments"] = segments(truth, script, speed)
    faults = {}
    for k in ("faults", "events", "link"):
        if k in c_sum:
            faults[k] = c_sum[k]
    if s_sum:
        faults["simulator"] = {k: s_sum[k] for k in ("received", "bad_size", "bad_value", "clamped", "timeouts")
                               if k in s_sum}
    r["faults"] = faults
    r["controller_summary"] = c_sum or None
    r["controller_exit"] = (summary or {}).get("controller_exit")
    r["wall_s"] = (summary or {}).get("wall_s")
    return r


def report_text(r: dict) -> str:
    f = lambda v, fmt="%.3f": "n/a" if v is None else fmt % v  # noqa: E731
    lines = [
        "duration %.2f s simulated (%s s wall)" % (r["duration_s"], f(r.get("wall_s"), "%.1f")),
        "distance %.3f m (displacement %s), drift (max excursion) %.3f m" % (
            r["distance_m"], ", ".join("%.3f" % x for x in r["displacement_m"]), r["drift_m"]),
        "fell: %s" % ("yes, at %.3f s (%d falls; min pelvis height %.3f m)" % (r["fell_at_s"], r["falls"],
                                                                           r["min_pelvis_height_m"])
                      if r["fell"] else "no (min pelvis height %.3f m)" % r["min_pelvis_height_m"]),
        "mean speed %.3f m/s vs command %.3f m/s over %.2f s" % (r["mean_speed_mps"], r["commanded_speed_mps"],
                                                                 r["speed_window_s"]),
    ]
    if r.get("mode_time_s"):
        lines.append("time per mode: " + ", ".join("%s %.2f s" % kv for kv in r["mode_time_s"].items()))
    tr = r.get("tracking_rms") or {}
    lines.append("tracking RMS (march/walk): " + (", ".join("%s %s" % (k, f(v, "%.4f")) for k, v in tr.items())
                                                  if tr else "n/a (no march/walk ticks)"))
    j = r["toe_torque_jump_nm"]
    lines.append("toe torque p99 %.2f N m (max %.2f); impact jump max %.2f mean %.2f N m over %d impacts" % (
        r["toe_torque_p99_nm"], r["toe_torque_max_nm"], j["max"], j["mean"], j["count"]))
    tk = r.get("tick_us") or {}
    lines.append("tick p50 %s p99 %s max %s us" % (f(tk.get("p50"), "%.1f"), f(tk.get("p99"), "%.1f"),
                                                   f(tk.get("max"), "%.1f")))
    est = r.get("estimator_rms") or {}
    lines.append("estimator RMS vs ground truth: " + (", ".join("%s %s" % (k, f(v, "%.4f")) for k, v in est.items())
                                                      if est else "n/a"))
    lines.append("faults and events (non-zero): %s" % (", ".join(_nonzero(r.get("faults") or {})) or "none"))
    link = ((r.get("faults") or {}).get("link") or {})
    if link:
        lines.append("link: %s sent, %s received, %s lost, %s stale, delay mean %.3f ms max %.3f ms" % (
            link.get("sent"), link.get("received"), link.get("lost"), link.get("stale"),
            1e3 * (link.get("delay_mean_s") or 0), 1e3 * (link.get("delay_max_s") or 0)))
    return "\n".join(lines)


def _nonzero(d, prefix=""):
    """"name count" of the non-zero counters of a nested dict (delays and totals of the link left out)."""
    out = []
    for k, v in sorted(d.items()):
        if isinstance(v, dict):
            out.extend(_nonzero(v, prefix + k + "."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and v and not k.startswith("delay") \
                and k not in ("sent", "received"):
            out.append("%s%s %s" % (prefix, k, v))
    return out


# ------------------------------------------------------------------ plot
def plot(truth: dict, ctrl: dict | None, r: dict, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(4, 3, figsize=(15, 12))
    axes = ax.ravel()
    dt = float(truth["dt"])
    if ctrl is not None and "y" in ctrl and "y_d" in ctrl:
        tc = np.asarray(ctrl["t"]) if "t" in ctrl else np.arange(ctrl["y"].shape[0]) * dt
        for j in range(9):
            a = axes[j]
            a.plot(tc, ctrl["y"][:, j], label="y")
            a.plot(tc, ctrl["y_d"][:, j], "--", label="y_d")
            a.set_title(_outputs(ctrl)[j])
            a.set_xlabel("t (s)")
        axes[0].legend()
    else:
        for j in range(9):
            axes[j].set_title(OUTPUTS[j] + " (no controller log)")
    t = np.asarray(truth["t"])
    tau = np.asarray(truth["torque"])
    a = axes[9]
    a.plot(t, tau[:, TOE[0]], label="left toe")
    a.plot(t, tau[:, TOE[1]], label="right toe")
    for e in r["impacts"]:
        a.axvline(e["t"], color="k", lw=0.5, alpha=0.4)
    a.set_title("applied toe torque (N m), impacts as lines")
    a.legend()
    a = axes[10]
    w = int(round(0.1 / dt))
    for e in r["impacts"][:40]:
        k = int(round((e["t"] - t[0]) / dt))
        leg = 0 if e["leg"] == "left" else 1
        lo, hi = max(0, k - w), min(t.size, k + w)
        a.plot((np.arange(lo, hi) - k) * dt * 1e3, tau[lo:hi, TOE[leg]], lw=0.8)
    a.set_title("toe torque around impacts (ms from touchdown)")
    a = axes[11]
    a.plot(t, truth["pelvis_vel"][:, 0], label="true vx")
    if ctrl is not None:
        ev = _get(ctrl, "est_pelvis_vel", "estimate_pelvis_vel", "pelvis_vel")
        if ev is not None:
            a.plot(np.arange(ev.shape[0]) * dt, ev[:, 0], label="estimated vx", alpha=0.7)
    a.set_title("pelvis vx (m/s)")
    a.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
