"""One generated registry per terrain: `generated/<terrain>/terrain.rs`, pure Rust data.

For every gait of `trajectories/<terrain>.json` (row-major over the library's velocity grid) it
holds what the real-time core needs, all from the same gait:

- the nominal orbit for the stance-ankle MPC (mtc::mpc): `[r_c, theta_c, L]` resampled on
  `mpc.NGRID` uniform times over the step (`mpc.orbit_grid`), mass, g, the impact states just
  before/after and P = p_st->sw, and this generator's linearized impact map (eqs.
  thetacPlusImpact, LAplusImpact) for the cross-check against the Rust one;
- the lateral foot-placement look-up table (mtc::foot_placement; model in `footplace.py`);
- the compiled gait table (mtc::gait_table): the right-stance Bezier coefficients of the paper's
  nine outputs in the order of `codegen/cassie.yaml` `outputs` (= mtc::robot::OUTPUTS, the order
  of mtc::model::outputs); the left stance is derived (mirror, see `check_mirror`).

plus the terrain's MPC settings (codegen/mpc.yaml). The runtime interpolates all three across the
velocity grid by the commanded velocity (one rule; mtc::terrain). The data types are the core's
(`runtime/terrain.rs`); `build.rs` includes this file as `mtc::terrain::generated::<ident>` and lists
the compiled terrains. A terrain that lacks any part (an orbit, a step width, one of the nine
outputs, a mirror-symmetric left stance) fails `mtc gen` with one line naming the file and field.
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

from . import footplace, impact, mpc, robot
from .banner import banner, sha256_of

GENERATOR = "mtc_codegen.terrain"
HERE = Path(__file__).resolve().parent
SOURCES = [HERE / "terrain.py", HERE / "mpc.py", HERE / "alip.py", HERE / "impact.py", HERE / "footplace.py"]


class TerrainError(ValueError):
    """What a terrain's library lacks (message: `trajectories/x.json: field: problem`)."""


def output_mirror():
    """σ per output (order of `mtc::model::outputs`): h_left(S q) = σ h_right(q), measured on the
    control model (`model.mirror.output_signs`, the runtime's `mtc_model_output_mirror`)."""
    from .model import mirror
    return mirror.model_output_signs()


def _num(x):
    r = repr(float(x))
    if r in ("nan", "inf", "-inf"):
        raise TerrainError("non-finite value %r" % r)
    return r if ("." in r or "e" in r) else r + ".0"


def _list(xs, per_line=0, indent=""):
    vals = [_num(v) for v in xs]
    if not per_line:
        return "[" + ", ".join(vals) + "]"
    rows = [indent + "    " + ", ".join(vals[i:i + per_line]) + "," for i in range(0, len(vals), per_line)]
    return "[\n" + "\n".join(rows) + "\n" + indent + "]"


def outputs_of(dom, names, where):
    """Coefficient rows of `names`, in that order, from a domain; TerrainError when one is missing."""
    rows = []
    for n in names:
        if n not in dom["outputs"]:
            raise TerrainError("%s.outputs: no %r (the compiled gait table needs the paper's nine outputs %s)" % (
                where, n, ", ".join(names)))
        rows.append([float(v) for v in dom["coefficients"][dom["outputs"].index(n)]])
    return rows


def mirror_index(lib, k):
    """Index of the grid gait at the mirrored velocity (vx, -vy) (k itself without a vy axis)."""
    axes = lib["grid"]["axes"]
    names = [a["name"] for a in axes]
    if "vy" not in names:
        return k
    v = list(lib["gaits"][k]["velocity"])
    v[names.index("vy")] = -v[names.index("vy")]
    for j, g in enumerate(lib["gaits"]):
        if all(abs(a - b) < 1e-9 for a, b in zip(g["velocity"], v)):
            return j
    return None


def check_mirror(lib, names, where):
    """The left stance must be the mirror of the right one: left(vx, vy) = σ right(vx, -vy)
    (so the runtime stores the right stance only)."""
    for k, g in enumerate(lib["gaits"]):
        j = mirror_index(lib, k)
        if j is None:
            raise TerrainError("%s: gaits[%d].velocity: the grid has no gait at the mirrored velocity (vx, -vy); "
                               "the compiled gait table derives the left stance from it" % (where, k))
        right = outputs_of(lib["gaits"][j]["right"], names, "%s: gaits[%d].right" % (where, j))
        left = outputs_of(g["left"], names, "%s: gaits[%d].left" % (where, k))
        for n, s, r, l in zip(names, output_mirror(), right, left):
            err = max(abs(s * a - b) for a, b in zip(r, l))
            if err > 1e-9 * (1.0 + max(abs(b) for b in l)):
                raise TerrainError("%s: gaits[%d].left: output %r is not the mirror of gaits[%d].right's (|diff| %.3g); "
                                   "the compiled gait table derives the left stance" % (where, k, n, j, err))


def gait_rust(lib, k, names, cfg, where, lines):
    g = lib["gaits"][k]
    w = "%s: gaits[%d]" % (where, k)
    if not g.get("orbit"):
        raise TerrainError("%s.orbit: missing (the MPC and foot placement need the nominal orbit)" % w)
    o, T = mpc.orbit_of(lib, k)
    try:
        _, rows = mpc.orbit_grid(o, T)
    except ValueError as e:
        raise TerrainError("%s.%s" % (w, e))
    imp = o["impact"]
    M, c = impact.linearized(imp["minus"], imp["plus"], imp["p_st_sw"], float(o["mass"]))
    keys = ("theta_c", "L", "r_c", "rdot_c", "thetadot_c")
    try:
        md = footplace.model_of(lib, where, k)
    except footplace.FootplaceError as e:
        raise TerrainError(str(e))
    n_t, mid_err = footplace.choose_n_t(md)
    ax = footplace.axes(md, n_t)
    tab = footplace.table(md, n_t)
    if not np.all(np.isfinite(tab)):
        raise TerrainError("%s: foot-placement table has non-finite entries" % w)
    coeff = outputs_of(g["right"], names, w + ".right")
    deg = int(g["bezier_degree"])
    I = "        "
    lines.append("    Gait {")
    lines.append("        velocity: &%s," % _list(g["velocity"]))
    lines.append("        step_time: %s," % _num(T))
    lines.append("        orbit: Orbit {")
    lines.append("            mass: %s," % _num(o["mass"]))
    lines.append("            g: %s," % _num(o["g"]))
    for side in ("minus", "plus"):
        st = imp[side]
        lines.append("            %s: ImpactState { theta_c: %s, l: %s, r_c: %s, rdot_c: %s, thetadot_c: %s }," % (
            side, *[_num(st[q]) for q in keys]))
    lines.append("            p_st_sw: %s," % _list(imp["p_st_sw"]))
    lines.append("            linearized: Affine { m: [%s, %s], c: %s }," % (_list(M[0]), _list(M[1]), _list(c)))
    lines.append("            // [r_c (m), theta_c (rad), L (N m s)] at t = i T / (ORBIT_GRID - 1)")
    lines.append("            table: &[")
    for r in rows:
        lines.append("                %s," % _list(r))
    lines.append("            ],")
    lines.append("        },")
    lines.append("        // gait %d: %d time_left nodes, y_des midpoint interpolation error %.3f mm" % (k, n_t, mid_err * 1e3))
    lines.append("        footplace: FootplaceTable {")
    for name, a, unit in ax:
        lines.append("            // %s (%s), %d nodes" % (name, unit, len(a)))
    lines.append("            axes: [&%s, &%s, &%s]," % tuple(_list(a) for _, a, _ in ax))
    lines.append("            // %s" % ", ".join(footplace.PARAMS))
    lines.append("            params: %s," % _list(footplace.params(md)))
    lines.append("            // [iy][iydot][it][L1, L2, L_minus] (N m s), one line per time_left node")
    lines.append("            data: &[")
    for i in range(tab.shape[0]):
        for j in range(tab.shape[1]):
            for q in range(tab.shape[2]):
                lines.append("                %s," % ", ".join(_num(v) for v in tab[i, j, q]))
    lines.append("            ],")
    lines.append("        },")
    lines.append("        // right stance, rows: %s" % ", ".join(names))
    lines.append("        outputs: BezierTable {")
    lines.append("            degree: %d," % deg)
    lines.append("            right: &[")
    for r in coeff:
        if len(r) != deg + 1:
            raise TerrainError("%s.right.coefficients: rows of %d values, bezier_degree %d" % (w, len(r), deg))
        lines.append("                %s" % ", ".join(_num(v) for v in r) + ",")
    lines.append("            ],")
    lines.append("        },")
    lines.append("    },")
    return n_t, tab.size


def render(lib, terrain, sha, where, cfg, names):
    if not lib.get("gaits"):
        raise TerrainError("%s: gaits: empty" % where)
    N = int(cfg["N"])
    if N != int(mpc.config("default")["N"]):
        raise TerrainError("codegen/mpc.yaml: %s.N: %d differs from default.N %d (one N for every terrain and the reference solver)"
                           % (terrain, N, int(mpc.config("default")["N"])))
    check_mirror(lib, names, where)
    degs = {int(g["bezier_degree"]) for g in lib["gaits"]}
    if len(degs) != 1:
        raise TerrainError("%s: gaits[*].bezier_degree: differ across the grid (%s)" % (where, sorted(degs)))
    axes = lib["grid"]["axes"]
    if len(axes) > 2:
        raise TerrainError("%s: grid.axes: at most two (vx, vy)" % where)
    L = [banner(GENERATOR, sha)]
    L.append("// The registry of terrain `%s` (from %s): per gait of the velocity grid the MPC orbit, the" % (terrain, where))
    L.append("// foot-placement table and the compiled gait table; types in runtime/terrain.rs.")
    L.append("use crate::impact::{Affine, ImpactState};")
    L.append("use crate::terrain::{BezierTable, FootplaceTable, Gait, MpcConfig, Orbit, Terrain};")
    L.append("")
    L.append("/// Terrain `%s`." % terrain)
    L.append("pub static TERRAIN: Terrain = Terrain {")
    L.append("    name: %s," % json.dumps(terrain))
    L.append("    axes: &[%s]," % ", ".join("crate::terrain::Axis { name: %s, values: &%s }" % (json.dumps(a["name"]), _list(a["values"])) for a in axes))
    L.append("    mpc: MpcConfig { n: %d, q: %s, q_imp: %s, h: %s, u_min: %s, u_max: %s, t_imp_min: %s }," % (
        N, _list(cfg["Q"]), _list(cfg["Q_imp"]), _num(cfg["H"]), _num(cfg["u_min"]), _num(cfg["u_max"]), _num(cfg["t_imp_min"])))
    L.append("    gaits: GAITS,")
    L.append("};")
    L.append("")
    L.append("const GAITS: &[Gait] = &[")
    stats = []
    for k in range(len(lib["gaits"])):
        stats.append(gait_rust(lib, k, names, cfg, where, L))
    L.append("];")
    return "\n".join(L) + "\n", stats


def generate_terrain(gait_path, out_dir, terrain):
    gait_path, out_dir = Path(gait_path), Path(out_dir)
    where = "trajectories/%s" % gait_path.name
    sha = sha256_of([gait_path, mpc.CONFIG, robot.SPEC] + SOURCES)
    try:
        lib = json.loads(gait_path.read_text())
        names = robot.load().outputs
        text, stats = render(lib, terrain, sha, where, mpc.config(terrain), names)
    except TerrainError as e:
        print("mtc gen: error: %s" % e, file=sys.stderr)
        sys.exit(2)
    except (KeyError, TypeError, IndexError) as e:
        print("mtc gen: error: %s: field %s: missing or wrong type" % (where, e), file=sys.stderr)
        sys.exit(2)
    (out_dir / "terrain.rs").write_text(text)
    print("gen: terrain %s: %d gait(s), foot-placement nodes %s" % (
        terrain, len(stats), ", ".join("%d x 3" % n for _, n in stats)), file=sys.stderr)
