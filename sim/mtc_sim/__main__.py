"""``python -m mtc_sim serve|scenes|metrics|drop|closed-loop``: run by ``mtc sim ...`` (runtime/bin/mtc/sim.rs).

Bad input prints one line ``mtc: error: ...`` and exits 2; nothing half-written is left behind.
"""
from __future__ import annotations

import argparse
import json
import os
import sys


class BadInput(Exception):
    pass


def _floats(s, n, what):
    try:
        v = [float(x) for x in s.split(",")]
    except ValueError:
        raise BadInput("%s: %r: expected %d comma-separated numbers" % (what, s, n))
    if len(v) != n:
        raise BadInput("%s: %r: expected %d comma-separated numbers" % (what, s, n))
    return v


def _push(s):
    from .sim import Push
    parts = s.split(":")
    if len(parts) != 3:
        raise BadInput("--push %r: expected T:FX,FY,FZ:DURATION (s, N, s)" % s)
    t = _floats(parts[0], 1, "--push time")[0]
    f = _floats(parts[1], 3, "--push force")
    dur = _floats(parts[2], 1, "--push duration")[0]
    if dur <= 0 or t < 0:
        raise BadInput("--push %r: time must be >= 0 and duration > 0" % s)
    return Push(t, tuple(f), dur)


def _window(s):
    a, _, b = s.partition(":")
    try:
        t0, t1 = float(a), float(b) if b else float("inf")
    except ValueError:
        raise BadInput("--sto %r: expected T0:T1 (seconds; T1 may be empty for 'until the end')" % s)
    if t1 <= t0:
        raise BadInput("--sto %r: T1 must be after T0" % s)
    return (t0, t1)


def _kv(s, what):
    k, eq, v = s.partition("=")
    if not eq:
        raise BadInput("%s %r: expected KEY=VALUE" % (what, s))
    return k, v


def _options(a):
    from .sim import Options
    from . import model
    from .scenes import SCENES
    if a.scene not in SCENES:
        raise BadInput("--scene %r: unknown scene (known: %s; see `mtc sim scenes`)" % (a.scene, ", ".join(SCENES)))
    path = a.model or model.default_model_path()
    if not os.path.isfile(path):
        raise BadInput("%s: robot model not found (run `mtc gen` or pass --model FILE)" % path)
    radio = {}
    for s in a.radio:
        k, v = _kv(s, "--radio")
        try:
            ch, val = int(k), float(v)
        except ValueError:
            raise BadInput("--radio %r: expected CHANNEL=VALUE" % s)
        if not 0 <= ch < 16 or not -1 <= val <= 1:
            raise BadInput("--radio %r: channel 0..15, value in [-1, 1]" % s)
        radio[ch] = val
    params = dict(_kv(s, "--param") for s in a.param)
    from . import perturb
    try:
        pert = {}
        for s in a.perturb:
            pert.update(perturb.parse(s))
    except perturb.BadPerturb as e:
        raise BadInput(str(e))
    for name, v, lo in (("--delay-ms", a.delay_ms, 0), ("--noise", a.noise, 0), ("--bias", a.bias, 0),
                        ("--payload", a.payload, 0), ("--friction", a.friction, 1e-6)):
        if not v >= lo:
            raise BadInput("%s %r: must be >= %g" % (name, v, lo))
    o = Options(scene=a.scene, model=path, seed=a.seed, delay_ms=a.delay_ms, noise=a.noise, bias=a.bias,
                payload_kg=a.payload, friction_scale=a.friction, pushes=[_push(s) for s in a.push],
                sto_windows=[_window(s) for s in a.sto], sto_initial=a.sto_on, radio=radio, scene_params=params,
                gantry=a.gantry, clearance=getattr(a, "clearance", 0.0), spawn_x=a.spawn_x, perturb=pert)
    return o


def _bind(s):
    host, _, port = s.rpartition(":")
    try:
        p = int(port)
    except ValueError:
        raise BadInput("--bind %r: expected HOST:PORT" % s)
    if not 0 <= p < 65536 or not host:
        raise BadInput("--bind %r: expected HOST:PORT" % s)
    return host, p


def _check_out(path, what):
    if path:
        d = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(d):
            raise BadInput("%s %s: folder %s does not exist" % (what, path, d))


def _build(f):
    """Runs f, mapping bad scene parameters and unusable models to one-line bad-input errors."""
    try:
        return f()
    except KeyError as e:
        raise BadInput("--param: %s" % (e.args[0] if e.args else e))
    except (ValueError, FileNotFoundError) as e:
        raise BadInput(str(e).strip().splitlines()[0] if str(e).strip() else repr(e))


def cmd_serve(a):
    from .server import Server
    from .sim import Sim
    o = _options(a)
    bind = _bind(a.bind)
    _check_out(a.log, "--log")
    sim = _build(lambda: Sim(o, a.log))
    try:
        srv = Server(sim, bind, "realtime" if a.realtime else "lockstep", a.duration, a.progress)
    except OSError as e:
        raise BadInput("--bind %s: %s" % (a.bind, e))
    srv.serve()


def cmd_scenes(a):
    from .scenes import SCENES
    if a.json:
        print(json.dumps({n: dict(summary=s.summary, params=s.params) for n, s in SCENES.items()}, indent=1))
        return
    for n, s in SCENES.items():
        print("%-18s %s" % (n, s.summary))
        if s.params:
            print("%-18s   %s" % ("", ", ".join("%s=%s" % kv for kv in s.params.items())))


def cmd_metrics(a):
    from . import metrics
    if not os.path.isfile(a.log):
        raise BadInput("%s: no such file" % a.log)
    try:
        log = metrics.load(a.log)
    except ValueError as e:
        raise BadInput(str(e))
    except Exception as e:  # not an npz at all
        raise BadInput("%s: not an mtc sim log (%s)" % (a.log, e))
    try:
        r = metrics.compute(log, fall_height=a.fall_height)
    except ValueError as e:
        raise BadInput("%s: %s" % (a.log, e))
    if a.json:
        print(json.dumps(r, indent=1))
        return
    for k, v in r.items():
        if k != "impact_list":
            print("%-30s %s" % (k, "%.4g" % v if isinstance(v, float) else v))


def cmd_closed_loop(a):
    from . import closed_loop as CL
    from . import metrics
    try:
        truth = metrics.load(a.log)
    except ValueError as e:
        raise BadInput(str(e))
    ctrl = None
    if a.ctrl and os.path.isfile(a.ctrl):
        try:
            ctrl = CL.load_ctrl(a.ctrl)
        except Exception as e:  # a log cut short by a kill
            sys.stderr.write("mtc sim run: controller log %s unreadable (%s); metrics from the ground truth only\n"
                             % (a.ctrl, e))
    elif a.ctrl:
        sys.stderr.write("mtc sim run: no controller log at %s; metrics from the ground truth only\n" % a.ctrl)
    summary = None
    if a.summary and os.path.isfile(a.summary):
        with open(a.summary) as f:
            summary = json.load(f)
    r = CL.compute(truth, ctrl, summary, fall_height=a.fall_height, script=a.script, speed=a.speed)
    r["scene"] = str(truth["scene"])
    r["seed"] = int(truth["seed"])
    r["terrain"] = a.terrain
    if a.files:
        r["files"] = dict(truth=a.log, ctrl=a.ctrl, summary=a.summary)
    if a.plot:
        _check_out(a.plot, "--plot")
        CL.plot(truth, ctrl, r, a.plot)
        r["plot"] = a.plot
    if a.json:
        print(json.dumps(r, indent=1))
        return
    print("closed loop on %s (seed %d, controller terrain %s):" % (r["scene"], r["seed"], a.terrain))
    print(CL.report_text(r))
    if a.files:
        print("logs: ground truth %s, controller %s, summaries %s" % (a.log, a.ctrl, a.summary))
    if a.plot:
        print("plot: %s" % a.plot)


def cmd_drop(a):
    from . import drop
    o = _options(a)
    _check_out(a.log, "--log")
    if not a.duration > 0 or not a.height >= 0:
        raise BadInput("--duration must be > 0 and --height >= 0")
    sys.stderr.write("mtc sim drop: %s, %.2f s\n" % (o.scene, a.duration))
    _check_out(a.plot, "--plot")
    r = _build(lambda: drop.run(o, a.duration, a.height, a.log, a.plot))
    if a.json:
        print(json.dumps(r, indent=1))
        return
    print("drop on %s (seed %d) from %.2f m, %.2f s:" % (r["scene"], r["seed"], r["drop_height"], r["duration"]))
    print("  pelvis z (m): " + "  ".join("t=%s %.3f" % kv for kv in r["pelvis_z"].items()))
    print("  pelvis z min %.3f, final %.3f" % (r["pelvis_z_min"], r["pelvis_z_final"]))
    print("  loop-closure violation: max %.2e m, final %.2e m" % (r["loop_closure_violation_max"],
                                                                 r["loop_closure_violation_final"]))
    print("  final pose: pos %s m, roll/pitch/yaw %s deg" % (
        " ".join("%.3f" % v for v in r["final_pos"]), " ".join("%.1f" % v for v in r["final_rpy_deg"])))
    print("  max base speed %.2f m/s, MuJoCo warnings %s" % (r["max_base_speed"], r["mujoco_warnings"] or "none"))
    if a.plot:
        print("  plot: %s" % a.plot)
    print("stable: %s" % ("yes" if r["stable"] else "NO"))
    if not r["stable"]:
        sys.exit(1)


def _common(p):
    from .sim import Options
    p.add_argument("--scene", default="flat")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--model", default="")
    p.add_argument("--delay-ms", type=float, default=Options.delay_ms)  # the robot's: 6 ticks
    p.add_argument("--noise", type=float, default=Options.noise)  # the robot's IMU noise
    p.add_argument("--perturb", action="append", default=[])
    p.add_argument("--bias", type=float, default=0.0)
    p.add_argument("--payload", type=float, default=0.0)
    p.add_argument("--friction", type=float, default=1.0)
    p.add_argument("--push", action="append", default=[])
    p.add_argument("--sto", action="append", default=[])
    p.add_argument("--sto-on", action="store_true")
    p.add_argument("--radio", action="append", default=[])
    p.add_argument("--param", action="append", default=[])
    p.add_argument("--log", default=None)
    p.add_argument("--gantry", action="store_true")
    p.add_argument("--clearance", type=float, default=0.0)
    p.add_argument("--spawn-x", type=float, default=None)


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise BadInput(message)


def main(argv=None):
    ap = _Parser(prog="mtc sim")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    s = sub.add_parser("serve")
    _common(s)
    s.add_argument("--bind", default="127.0.0.1:25000")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--lockstep", action="store_true")
    g.add_argument("--realtime", action="store_true")
    s.add_argument("--duration", type=float, default=None)
    s.add_argument("--progress", type=float, default=0.0)  # simulated s between progress lines on stderr
    s = sub.add_parser("scenes")
    s.add_argument("--json", action="store_true")
    s = sub.add_parser("metrics")
    s.add_argument("log")
    s.add_argument("--json", action="store_true")
    s.add_argument("--fall-height", type=float, default=0.55)
    s = sub.add_parser("closed-loop")
    s.add_argument("log")
    s.add_argument("--ctrl", default=None)
    s.add_argument("--summary", default=None)
    s.add_argument("--terrain", default="flat")
    s.add_argument("--script", default=None)
    s.add_argument("--speed", default=None)
    s.add_argument("--fall-height", type=float, default=0.55)
    s.add_argument("--plot", default=None)
    s.add_argument("--json", action="store_true")
    s.add_argument("--files", action="store_true")
    s = sub.add_parser("drop")
    _common(s)
    s.add_argument("--duration", type=float, default=2.0)
    s.add_argument("--height", type=float, default=0.1)
    s.add_argument("--plot", default=None)
    s.add_argument("--json", action="store_true")
    try:
        a = ap.parse_args(argv)
        {"serve": cmd_serve, "scenes": cmd_scenes, "metrics": cmd_metrics, "drop": cmd_drop,
         "closed-loop": cmd_closed_loop}[a.cmd](a)
    except BadInput as e:
        sys.stderr.write("mtc: error: %s\n" % e)
        sys.exit(2)
    except BrokenPipeError:  # output piped into head & co.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(0)


if __name__ == "__main__":
    main()
