"""`python -m mtc_codegen.gaitopt optimize ...`: run by `mtc gait optimize` (see its --help).

Progress (IPOPT's iteration log included) goes to stderr; the last stdout line is
`solved: violation=X objective=Y iterations=N seconds=S`. Exit 2 with the reason in --error-file
(and on stderr) when there is no feasible gait; nothing is written then.
"""
import argparse
import json
import os
import sys
import time


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def parse_terrain(spec):
    kind, _, arg = spec.partition(":")
    if kind in ("flat", "march") and not arg:
        return {"kind": kind}
    if kind == "incline":
        return {"kind": "incline", "deg": float(arg)}
    if kind == "stairs":
        rise, run = arg.lower().split("x")
        return {"kind": "stairs", "rise": float(rise), "run": float(run)}
    raise ValueError("--terrain %r: expected flat, march, incline:DEG or stairs:RISExRUN" % spec)


def write_atomic(path, data):
    tmp = "%s.tmp%d" % (path, os.getpid())
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def fail(args, msg):
    log("no feasible gait: " + msg)
    if args.error_file:
        with open(args.error_file, "w") as f:
            f.write("no feasible gait: " + msg)
    return 2


def cmd_optimize(args):
    # IPOPT writes its banner and iteration log to stdout: send them to stderr (progress), and keep
    # stdout for the one result line.
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        code, line = _optimize(args)
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
    if line:
        print(line, flush=True)
    return code


def _optimize(args):
    from . import export
    from .problem import Infeasible, Problem, Spec, precheck
    t0 = time.time()
    terrain = parse_terrain(args.terrain)
    if terrain["kind"] == "incline" and terrain["deg"] == int(terrain["deg"]):
        terrain["deg"] = float(terrain["deg"])
    spec = Spec(terrain, args.speed, args.step_time, nodes=args.nodes, degree=args.degree, max_iter=args.max_iter,
                lateral=args.lateral, mu=args.mu)
    pre = ""
    try:
        precheck(spec)
    except Infeasible as e:
        if not args.no_precheck:
            return fail(args, str(e)), None
        log("optimize: %s; solving anyway (--no-precheck)" % e)
        pre = "%s; " % e
    if not args.guess:
        return fail(args, "%s: outside what the template initial guess covers (see the line above)" % args.terrain), None
    with open(args.guess) as f:
        template = json.load(f)["gaits"][0]
    from .robot import Robot
    log("optimize: loading the control model")
    robot = Robot(spec.alpha)
    envelope = None
    if terrain["kind"] == "stairs":
        from .bezier import bezier
        rows = dict(zip(template["right"]["outputs"], template["right"]["coefficients"]))
        envelope = lambda s: (bezier(rows["p_st_sw_x"], s), bezier(rows["p_st_sw_z"], s))
    log("optimize: building the NLP (%d intervals, trapezoidal)" % spec.nodes)
    prob = Problem(robot, spec, envelope)
    log("optimize: %d variables, %d constraints (%.1f s)" % (prob.wv.numel(), prob.gv.numel(), time.time() - t0))
    from .guess import initial_guess, lateral_split
    if args.warm_start:
        import numpy as np
        with np.load(args.warm_start) as z:
            w = {k: z[k] for k in z.files}
        x0 = warm_start(prob, w, lateral_split)
        log("optimize: warm start from %s" % os.path.basename(args.warm_start))
    else:
        x0 = initial_guess(prob, template, log)
    log("optimize: initial guess (%.1f s), violation %.2e" % (time.time() - t0, prob.violation(x0)[0]))
    x, obj, stats = prob.solve(x0)
    viol, worst = prob.violation(x)
    iters = int(stats.get("iter_count", -1))
    status = stats.get("return_status", "?")
    seconds = time.time() - t0
    log("optimize: wall time in " + ", ".join("%s %.1f s" % (k[7:], v) for k, v in sorted(stats.items())
                                              if k.startswith("t_wall_") and isinstance(v, float)))
    log("optimize: IPOPT %s after %d iterations, violation %.2e (worst: %s)" % (status, iters, viol, worst))
    if not stats.get("success", False) or viol > 1e-6:
        return fail(args, "%s%s: IPOPT %s after %d iterations, constraint violation %.2e (worst: %s)"
                    % (pre, args.terrain, status, iters, viol, worst)), None
    sol = prob.unpack(x)
    if args.save_solution:
        import numpy as np
        flat = {k: v for k, v in sol.items() if k != "B"}
        flat.update({"B_" + k: v for k, v in sol.get("B", {}).items()})
        tmp = args.save_solution + ".tmp%d.npz" % os.getpid()
        np.savez(tmp, **flat)
        os.replace(tmp, args.save_solution)
    velocity = [] if spec.lateral == 0.0 else [spec.speed, spec.lateral]
    lib = export.library(prob, sol, args.name, args.command, args.sha256, args.degree, velocity)
    if spec.lateral != 0.0:
        # two gaits, (vx, vy) and its mirror image (vx, -vy): a 1 x 2 grid
        lib["grid"] = {"axes": [{"name": "vx", "values": [spec.speed]}, {"name": "vy", "values": [-abs(spec.lateral), abs(spec.lateral)]}]}
        if spec.lateral > 0:
            lib["gaits"].reverse()
    write_atomic(args.output, (json.dumps(lib, indent=2) + "\n").encode())
    if args.export_frost:
        tmp = args.export_frost + ".tmp%d.mat" % os.getpid()
        export.frost_mat(prob, sol, args.degree, tmp)
        os.replace(tmp, args.export_frost)
    if args.plot:
        export.plot(prob, sol, args.plot)
    return 0, "solved: violation=%.3e objective=%.6g iterations=%d seconds=%.1f" % (viol, obj, iters, seconds)


def warm_start(prob, w, lateral_split):
    """Initial point from a neighbour's solution (`--save-solution` file of the same node count):
    domain B's arrays are stored with a `B_` prefix; a period-one neighbour seeds both domains."""
    d = {k: w[k] for k in w if not k.startswith("B_")}
    d["width"] = float(d["width"])
    if any(k.startswith("B_") for k in w):
        d["B"] = {k[2:]: w[k] for k in w if k.startswith("B_")}
        d["B"]["width"] = float(d["B"]["width"])
        if "B" not in prob.spec.domains:
            d.pop("B")
    elif "B" in prob.spec.domains:
        d = lateral_split(prob, d)
    if "B" in prob.spec.domains and "B" in d:
        # keep the widths consistent with this spec's vy: centre +- vy T
        c = (d["width"] + d["B"]["width"]) / 2
        d["width"], d["B"]["width"] = c + prob.spec.lateral * prob.spec.step_time, c - prob.spec.lateral * prob.spec.step_time
    return prob.pack(d)


def cmd_stats(args):
    from . import stats
    try:
        rows = stats.stats(args.file)
    except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
        print("mtc: error: %s: %s" % (args.file, e), file=sys.stderr)
        return 2
    if args.gait is not None:
        if not 0 <= args.gait < len(rows):
            print("mtc: error: %s: --gait %d: the file has %d gait(s)" % (args.file, args.gait, len(rows)), file=sys.stderr)
            return 2
        rows = [rows[args.gait]]
    if args.json:
        print(json.dumps([dict(velocity=v, **f) for v, f in rows], indent=1))
    else:
        print(stats.table(rows, os.path.basename(args.file)))
    return 0


def cmd_replay(args):
    from . import replay
    if args.steps < 1 or args.steps > 50:
        print("mtc: error: --steps %d: must be within 1..=50" % args.steps, file=sys.stderr)
        return 2
    try:
        k, vel, res = replay.replay(args.file, args.gait, args.steps, args.plot)
    except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
        print("mtc: error: %s: %s" % (args.file, e), file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({"gait": k, "velocity": vel, "steps": res}, indent=1))
        return 0
    print("%s gait %d (velocity %s), PD gains Kp %s, Kd %s (hip roll, yaw, pitch, knee, toe)"
          % (os.path.basename(args.file), k, vel, [float(x) for x in replay.KP], [float(x) for x in replay.KD]))
    print("| step | stance | touchdown (s) | landing error (m) | on the nominal path (m) | nominal travel after touchdown (m) "
          "| pelvis drift (m) | stance slip (m) | stance twist (rad) | peak spring deflection (rad) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in res:
        td = "-" if r["touchdown_t"] is None else "%.4f" % r["touchdown_t"]
        print("| %d | %s | %s | %.3f | %.3f | %.3f | %.3f | %.4f | %.3f | %.3f |%s" % (
            r["step"], r["stance"], td, r["landing_error"], r["landing_error_on_path"], r["nominal_travel_after_touchdown"],
            r["pelvis_drift"], r["stance_slip"], r["stance_twist"], r["peak_spring_deflection"], " fell" if r["fell"] else ""))
    if args.plot:
        print("plot: %s" % args.plot)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mtc_codegen.gaitopt")
    sub = ap.add_subparsers(dest="cmd", required=True)
    o = sub.add_parser("optimize")
    o.add_argument("--terrain", required=True)
    o.add_argument("--speed", type=float, required=True)
    o.add_argument("--step-time", type=float, required=True)
    o.add_argument("--nodes", type=int, default=16)
    o.add_argument("--degree", type=int, default=5)
    o.add_argument("--max-iter", type=int, default=1000)
    o.add_argument("--guess", help="template gait library (mtc gait template) for the initial guess")
    o.add_argument("--name", required=True)
    o.add_argument("--command", default="")
    o.add_argument("--sha256", default="")
    o.add_argument("-o", "--output", required=True)
    o.add_argument("--export-frost")
    o.add_argument("--plot")
    o.add_argument("--error-file")
    o.add_argument("--lateral", type=float, default=0.0, help="lateral velocity vy (m/s); nonzero: period-two gait")
    o.add_argument("--mu", type=float, default=0.6, help="friction coefficient")
    o.add_argument("--warm-start", help="initial point: a --save-solution file of a neighbouring solve")
    o.add_argument("--save-solution", help="write the solution (npz) for warm starts")
    o.add_argument("--no-precheck", action="store_true", help="solve even when the pre-check finds the spec infeasible")
    st = sub.add_parser("stats")
    st.add_argument("file")
    st.add_argument("--gait", type=int)
    st.add_argument("--json", action="store_true")
    rp = sub.add_parser("replay")
    rp.add_argument("file")
    rp.add_argument("--gait", type=int)
    rp.add_argument("--steps", type=int, default=1)
    rp.add_argument("--plot")
    rp.add_argument("--json", action="store_true")
    rg = sub.add_parser("regenerate")
    rg.add_argument("--dir", required=True)
    rg.add_argument("--mtc", required=True, help="the mtc binary (for `mtc gait template`)")
    rg.add_argument("--jobs", type=int, default=2)
    rg.add_argument("--nodes", type=int, default=16)
    rg.add_argument("--coarse", action="store_true", help="two small solves only (determinism test)")
    rg.add_argument("--only", help="comma-separated key prefixes to re-solve (others: earlier results in --work)")
    rg.add_argument("--work", help="folder of the per-solve files (default target/mtc-regenerate)")
    args = ap.parse_args(argv)
    if args.cmd == "regenerate":
        from . import regenerate
        return regenerate.main(args)
    if args.cmd == "optimize":
        return cmd_optimize(args)
    if args.cmd == "stats":
        return cmd_stats(args)
    if args.cmd == "replay":
        return cmd_replay(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
