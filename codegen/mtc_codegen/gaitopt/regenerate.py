"""`mtc gait regenerate-all`: the shipped gait libraries over their velocity grids (issue 11).

The grid (`grid()`): flat ground vx in {-0.5 ... 1.0} x vy in {-0.3 ... 0.3} (march is its (0, 0)
entry, shipped alone as march.json), inclines 4, 8, 15, 20 deg at vx 0.2, 0.35, 0.5, the two stairs
at step times 0.4, 0.45, 0.5 s, and the 22 deg wet slope (mu 0.35), which has no gait: tan 22 deg =
0.404 > 0.35, the robot cannot even stand there; it is still solved once to show that IPOPT finds
no feasible point, and listed as infeasible.

Every solve is one `python -m mtc_codegen.gaitopt optimize` process; a solve with a `parent` starts
from the parent's solution (warm start: a neighbouring grid point), the others from the template
gait (`mtc gait template`). A lateral point vy > 0 is one period-two solve that gives (vx, vy) and
its mirror image (vx, -vy). Up to `jobs` solves run at once; a solve starts when its parent is done,
and its inputs never depend on the schedule, so the output is the same byte for byte on every run.
Progress on stderr: a bar, the ETA, each finished solve's constraint violation.
"""
import hashlib
import json
import os
import subprocess
import sys
import time

FLAT_VX = [-0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0]
FLAT_VY = [-0.3, -0.15, 0.0, 0.15, 0.3]
INCLINES = [4, 8, 15, 20]
INCLINE_VX = [0.2, 0.35, 0.5]
STAIRS = [("stairs-20x25", 0.20, 0.25), ("stairs-hw", 0.0635, 0.305)]
STAIR_T = [0.4, 0.45, 0.5]
# Stairs are solved as a chain over the step times (0.5 s from the template, 0.45 s warm-started
# from 0.5 s, 0.4 s from 0.45 s). Stairs 0.20 x 0.25 was unreachable while the pelvis band was
# measured above the stance foot (>= 0.85 m above it put the pelvis >= 1.05 m above the trailing
# foot at the impact, beyond the leg's reach); measured above the stairs' pitch line
# (`Spec.pelvis_slope`) it is solved like the other stairs.
STAIRS_UNREACHABLE = set()
# Stairs points whose solve does not converge (solved every run; its IPOPT verdict is reported as
# expected, and the point is left out of the library: trajectories/README.md "Infeasible points").
STAIRS_NOT_CONVERGED = {"stairs-20x25:0.4"}
# Stairs points that converge but are not shipped, with the reason (not solved).
STAIRS_LEFT_OUT = {"stairs-hw:0.4": "converges (62 iterations, violation 1e-7) but its one-step replay misses the "
                                    "0.08 m on-path bound: 0.084 m (touchdown 25 ms early, springs 0.18 rad)"}
# Grid points not solved, with the reason (the solved demonstration point of each shows IPOPT's verdict).
NOT_SOLVED = [("wet:22:0.2", "as wet:22:0.35: tan 22 deg = 0.404 > mu 0.35, the robot cannot stand there"),
              ("wet:22:0.5", "as wet:22:0.35: tan 22 deg = 0.404 > mu 0.35, the robot cannot stand there")]
WET = 22
WET_MU = 0.35
FLAT_T = 0.4
INCLINE_T = 0.4
# Template gait used as the initial guess (`mtc gait template`): CoM 0.72 m above the stance foot
# (pelvis about 0.97 m, the bent-knee height), 0.09 m swing clearance; on stairs 0.09 m over the
# edges (the optimizer keeps the swing foot at most 0.02 m below the template's curve).
TEMPLATE = ["--com-height", "0.72", "--clearance", "0.09"]
STAIR_EDGE = ["--edge-margin", "0.09"]


class Job:
    def __init__(self, key, terrain, vx, T, vy=0.0, mu=0.6, parent=None, lib=None, expect_infeasible=False, max_iter=1000):
        self.key, self.terrain, self.vx, self.T, self.vy, self.mu = key, terrain, vx, T, vy, mu
        self.parent, self.lib, self.expect_infeasible, self.max_iter = parent, lib, expect_infeasible, max_iter
        self.cost = 2.5 if vy else 1.0   # relative solve time, for the ETA

    def command(self, nodes):
        c = "mtc gait optimize --terrain %s --speed %s --step-time %s" % (self.terrain, _g(self.vx), _g(self.T))
        if self.vy:
            c += " --lateral %s" % _g(self.vy)
        if self.mu != 0.6:
            c += " --mu %s" % _g(self.mu)
        c += " --nodes %d" % nodes
        if self.parent:
            c += " (warm start: %s)" % self.parent
        return c


def _g(x):
    return "%g" % x


def grid(coarse=False):
    """The solves, in a fixed order; `coarse`: two small ones (for tests of determinism)."""
    if coarse:
        return [Job("flat:0.5,0", "flat", 0.5, FLAT_T, lib="flat"), Job("flat:0.25,0", "flat", 0.25, FLAT_T, parent="flat:0.5,0", lib="flat")]
    jobs = []
    chain = {0.5: None, 0.25: 0.5, 0.0: 0.25, -0.25: 0.0, -0.5: -0.25, 0.75: 0.5, 1.0: 0.75}
    for vx in [0.5, 0.25, 0.75, 0.0, 1.0, -0.25, -0.5]:
        p = chain[vx]
        jobs.append(Job("flat:%g,0" % vx, "flat", vx, FLAT_T, parent=None if p is None else "flat:%g,0" % p, lib="flat"))
    for vx in FLAT_VX:
        jobs.append(Job("flat:%g,0.15" % vx, "flat", vx, FLAT_T, vy=0.15, parent="flat:%g,0" % vx, lib="flat"))
        jobs.append(Job("flat:%g,0.3" % vx, "flat", vx, FLAT_T, vy=0.3, parent="flat:%g,0.15" % vx, lib="flat"))
    prev = None
    for d in INCLINES:
        mid = "incline:%g:0.35" % d
        jobs.append(Job(mid, "incline:%g" % d, 0.35, INCLINE_T, parent=prev, lib="incline-%d" % d))
        for vx in (0.2, 0.5):
            jobs.append(Job("incline:%g:%g" % (d, vx), "incline:%g" % d, vx, INCLINE_T, parent=mid, lib="incline-%d" % d))
        prev = mid
    for name, rise, run in STAIRS:
        spec = "stairs:%gx%g" % (rise, run)
        if name in STAIRS_UNREACHABLE:
            # one solve shows IPOPT finds no gait; the other step times share the impact geometry
            jobs.append(Job("%s:0.5" % name, spec, run / 0.5, 0.5, lib=name, expect_infeasible=True, max_iter=150))
            continue
        p = None
        for T in (0.5, 0.45, 0.4):
            k = "%s:%g" % (name, T)
            if k in STAIRS_LEFT_OUT:
                continue
            jobs.append(Job(k, spec, run / T, T, parent=p, lib=name, expect_infeasible=k in STAIRS_NOT_CONVERGED))
            p = k
    jobs.append(Job("wet:%g:0.35" % WET, "incline:%d" % WET, 0.35, INCLINE_T, mu=WET_MU, expect_infeasible=True, max_iter=200))
    return jobs


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def _bar(done, total, width=30):
    n = int(round(width * done / total)) if total else width
    return "[" + "#" * n + "-" * (width - n) + "]"


def _base(work, key):
    return os.path.join(work, key.replace(":", "_").replace(",", "_"))


def run(out_dir, mtc, jobs=2, nodes=16, coarse=False, work=None, only=None):
    """Solves the grid (with `only`: the keys starting with one of those prefixes; the others are
    taken from the work folder's earlier results) and writes the libraries."""
    t0 = time.time()
    todo = grid(coarse)
    work = work or os.path.join(os.path.dirname(os.path.abspath(out_dir)), "target", "mtc-regenerate")
    os.makedirs(work, exist_ok=True)
    os.makedirs(out_dir, exist_ok=True)
    by_key = {j.key: j for j in todo}
    status = {}            # key -> (ok, line, seconds)
    if only:
        picked = lambda j: any(j.key.startswith(o) for o in only)
        # A library none of whose points is re-solved and that has no earlier result in the work
        # folder is left out: its file in out_dir stays as it is (a fresh tree can re-solve one library).
        keep = {j.lib for j in todo if picked(j) or os.path.exists(_base(work, j.key) + ".line")}
        skipped = sorted({j.lib or j.key for j in todo if j.lib not in keep})
        if skipped:
            log("regenerate: --only: no earlier results for %s in %s: left as they are" % (", ".join(skipped), work))
        todo = [j for j in todo if j.lib in keep]
        by_key = {j.key: j for j in todo}
        for j in todo:
            if not picked(j):
                f = _base(work, j.key) + ".line"
                if not os.path.exists(f):
                    raise SystemExit("regenerate: --only: no earlier result for %s in %s" % (j.key, work))
                with open(f) as fh:
                    line = fh.read()
                status[j.key] = (line.startswith("solved:"), line, 0.0)
    running = {}           # key -> (Popen, t_start, err_file)
    total_cost = sum(j.cost for j in todo if j.key not in status)
    done_cost = 0.0
    env = dict(os.environ)
    ndone0 = len(status)
    while len(status) < len(todo):
        for j in todo:
            if len(running) >= jobs:
                break
            if j.key in status or j.key in running:
                continue
            if j.parent and j.parent not in status:
                continue
            running[j.key] = _start(j, work, mtc, nodes, env, status)
        time.sleep(0.2)
        for k, (p, ts, errf) in list(running.items()):
            if p.poll() is None:
                continue
            out = p.stdout.read().decode()
            p.stdout.close()
            del running[k]
            line = next((l for l in reversed(out.splitlines()) if l.startswith("solved:")), None)
            ok = p.returncode == 0 and line is not None
            if not ok:
                line = open(errf).read().strip() if os.path.exists(errf) else "failed (exit %s)" % p.returncode
            status[k] = (ok, line, time.time() - ts)
            with open(_base(work, k) + ".line", "w") as fh:
                fh.write(line)
            done_cost += by_key[k].cost
            el = time.time() - t0
            eta = el / done_cost * (total_cost - done_cost) if done_cost else 0
            log("%s %d/%d  elapsed %4.0f s  ETA %4.0f s  %s: %s (%.1f s)" % (_bar(done_cost, total_cost), len(status) - ndone0, len(todo) - ndone0, el, eta,
                                                                               k, line, status[k][2]))
    seconds = time.time() - t0
    summary = assemble(todo, status, work, out_dir, coarse)
    summary["seconds"] = seconds
    summary["solves"] = len(todo) - ndone0
    summary["jobs"] = jobs
    return summary


def _start(j, work, mtc, nodes, env, status):
    base = os.path.join(work, j.key.replace(":", "_").replace(",", "_"))
    guess = base + ".guess.json"
    targ = [mtc, "gait", "template", "--terrain", j.terrain, "--speed", _g(j.vx), "--step-time", _g(j.T)] + TEMPLATE
    if j.terrain.startswith("stairs"):
        targ = [mtc, "gait", "template", "--terrain", j.terrain, "--step-time", _g(j.T)] + TEMPLATE + STAIR_EDGE
    subprocess.run(targ + ["-o", guess], check=True, capture_output=True)
    cmd = j.command(nodes)
    argv = [sys.executable, "-m", "mtc_codegen.gaitopt", "optimize", "--terrain", j.terrain, "--speed", repr(j.vx),
            "--step-time", repr(j.T), "--nodes", str(nodes), "--max-iter", str(j.max_iter), "--guess", guess,
            "--name", j.lib or "wet", "--command", cmd, "--sha256", hashlib.sha256(cmd.encode()).hexdigest(),
            "-o", base + ".json", "--save-solution", base + ".npz", "--error-file", base + ".err"]
    for f in (base + ".err", base + ".json", base + ".npz"):
        if os.path.exists(f):
            os.remove(f)
    if j.vy:
        argv += ["--lateral", repr(j.vy)]
    if j.mu != 0.6:
        argv += ["--mu", repr(j.mu)]
    if j.expect_infeasible:
        argv += ["--no-precheck"]
    if j.parent and status[j.parent][0]:
        argv += ["--warm-start", os.path.join(work, j.parent.replace(":", "_").replace(",", "_")) + ".npz"]
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=open(base + ".log", "w"), env=env)
    return p, time.time(), base + ".err"


def _load(work, key):
    with open(os.path.join(work, key.replace(":", "_").replace(",", "_")) + ".json") as f:
        return json.load(f)


def _write(path, lib):
    data = (json.dumps(lib, indent=2) + "\n").encode()
    tmp = path + ".tmp%d" % os.getpid()
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def _library(name, terrain, axes, gaits, commands, tool):
    src = " && ".join(commands)
    return {"format": "mtc-gait/1", "name": name, "terrain": terrain, "grid": {"axes": axes}, "gaits": gaits,
            "provenance": {"source": src, "sha256": hashlib.sha256(src.encode()).hexdigest(), "tool": tool,
                           "source_format": "mtc-optimize"}}


def assemble(todo, status, work, out_dir, coarse):
    """Writes the libraries from the solved points; returns {"failed": [...], "written": [...]}."""
    failed = [(k, status[k][1]) for k in status if not status[k][0] and not (todo and _job(todo, k).expect_infeasible)]
    infeasible = [(k, status[k][1]) for k in status if _job(todo, k).expect_infeasible and not status[k][0]]
    written = []
    ok = lambda k: k in status and status[k][0]
    tool = None
    # flat: vx x vy; a vx column with an unsolved point is left out (the grid must stay rectangular)
    flat = {}
    for j in todo:
        if j.lib == "flat" and ok(j.key):
            lib = _load(work, j.key)
            tool = lib["provenance"]["tool"]
            if j.vy:
                for g in lib["gaits"]:
                    flat[(j.vx, g["velocity"][1])] = (g, j.command(0))
            else:
                g = lib["gaits"][0]
                g["velocity"] = [j.vx, 0.0]
                flat[(j.vx, 0.0)] = (g, j.command(0))
    vys = sorted({vy for _, vy in flat}) if coarse else FLAT_VY
    vxs = [vx for vx in sorted({vx for vx, _ in flat}) if all((vx, vy) in flat for vy in vys)]
    if vxs:
        gaits, cmds = [], []
        for vx in vxs:
            for vy in vys:
                g, c = flat[(vx, vy)]
                gaits.append(g)
                if c not in cmds:
                    cmds.append(c)
        axes = [{"name": "vx", "values": vxs}, {"name": "vy", "values": vys}]
        _write(os.path.join(out_dir, "flat.json"), _library("flat", {"kind": "flat"}, axes, gaits, cmds, tool))
        written.append("flat.json (%d x %d)" % (len(vxs), len(vys)))
        if (0.0, 0.0) in flat:
            g, c = flat[(0.0, 0.0)]
            g = dict(g, velocity=[])
            _write(os.path.join(out_dir, "march.json"), _library("march", {"kind": "march"}, [], [g], [c], tool))
            written.append("march.json")
    for lib_name in sorted({j.lib for j in todo if j.lib and j.lib != "flat"}):
        pts = sorted([j for j in todo if j.lib == lib_name and ok(j.key)], key=lambda j: j.vx)
        if not pts:
            continue
        gaits, cmds = [], []
        for j in pts:
            lib = _load(work, j.key)
            g = lib["gaits"][0]
            g["velocity"] = [j.vx]
            gaits.append(g)
            cmds.append(j.command(0))
            terrain = lib["terrain"]
        axes = [{"name": "vx", "values": [j.vx for j in pts]}]
        _write(os.path.join(out_dir, lib_name + ".json"), _library(lib_name, terrain, axes, gaits, cmds, lib["provenance"]["tool"]))
        written.append("%s.json (%d)" % (lib_name, len(pts)))
    return {"failed": failed, "infeasible": infeasible, "written": written,
            "violations": {k: status[k][1] for k in status if status[k][0]}}


def _job(todo, k):
    return next(j for j in todo if j.key == k)


def main(args):
    s = run(args.dir, args.mtc, jobs=args.jobs, nodes=args.nodes, coarse=args.coarse, work=args.work,
            only=args.only.split(",") if args.only else None)
    for k, v in sorted(s["violations"].items()):
        print("%s: %s" % (k, v))
    for k, why in s["infeasible"]:
        print("infeasible (expected) %s: %s" % (k, why))
    if not args.coarse:
        for k, why in NOT_SOLVED:
            print("infeasible, not solved %s: %s" % (k, why))
        for k, why in sorted(STAIRS_LEFT_OUT.items()):
            print("left out, not solved %s: %s" % (k, why))
    for k, why in s["failed"]:
        print("FAILED %s: %s" % (k, why))
    print("wrote %s" % ", ".join(s["written"]))
    print("regenerated %d solves over %d processes in %.1f s (%d failed, %d infeasible as expected)"
          % (s["solves"], s["jobs"], s["seconds"], len(s["failed"]), len(s["infeasible"])))
    return 0 if not s["failed"] else 1
