"""Generates the C of the control model (`generated/model/mtc_model.{c,h}`) with CasADi 3.8.2.

One CasADi CodeGenerator holds every Function of `cassie.Cassie.functions()`; the leg Functions
(`mtc_model_leg_{left,right}_{M,bias,kin}`) are emitted once as static C functions called by the
public ones, all symbols carry the `mtc_model_` prefix. Dense double inputs and outputs,
column-major (CasADi's convention), no dynamic memory: callers size the work arrays with
`<name>_work`.
"""
import tempfile
from pathlib import Path

import casadi as ca

from ..banner import banner

NAME = "mtc_model"


def generate(model, out, sha):
    """Writes out/mtc_model.c and out/mtc_model.h (deterministic for the same model)."""
    out = Path(out)
    cg = ca.CodeGenerator(NAME + ".c", {"with_header": True, "casadi_int": "long long int"})
    for f in model.functions():
        cg.add(f)
    with tempfile.TemporaryDirectory() as td:
        cg.generate(td + "/")
        for ext in ("c", "h"):
            text = (Path(td) / ("%s.%s" % (NAME, ext))).read_text()
            head = banner("mtc_codegen.model (codegen/mtc_codegen/model/c_code.py, CasADi %s)" % ca.__version__, sha)
            (out / ("%s.%s" % (NAME, ext))).write_text(head + text)
    # work sizes, as #defines bindgen turns into Rust consts (the Rust API preallocates with them)
    fs = model.functions()
    lines = [banner("mtc_codegen.model (codegen/mtc_codegen/model/c_code.py)", sha),
             "/* Largest work-array sizes over the mtc_model_* functions (see <name>_work). */",
             "#ifndef MTC_MODEL_SIZES_H", "#define MTC_MODEL_SIZES_H",
             "#define MTC_MODEL_SZ_ARG %d" % max(f.sz_arg() for f in fs),
             "#define MTC_MODEL_SZ_RES %d" % max(f.sz_res() for f in fs),
             "#define MTC_MODEL_SZ_IW %d" % max(max(f.sz_iw() for f in fs), 1),
             "#define MTC_MODEL_SZ_W %d" % max(f.sz_w() for f in fs),
             "#endif", ""]
    (out / (NAME + "_sizes.h")).write_text("\n".join(lines))
    write_info(model, out, sha)


def cnum(x):
    if x == float("inf"):
        return "INFINITY"
    if x == float("-inf"):
        return "-INFINITY"
    return repr(float(x))


def write_info(model, out, sha):
    """mtc_model_info.{c,h}: names, limits, motors and mass of the control model as C constants."""
    from . import mirror, mjcf, names as N
    lo, hi = [], []
    for c in N.COORDS:
        if c.startswith("base_"):
            lo.append(float("-inf"))
            hi.append(float("inf"))
            continue
        side, j = c.split("_", 1)
        sj = mjcf.sdf_joint(model.sdf, side, j)
        lo.append(sj.lower)
        hi.append(sj.upper)
    motors = [(s, m) for s in N.SIDES for m in N.MOTORS]
    shin = mjcf.sdf_joint(model.sdf, "left", "shin").stiffness
    heel = mjcf.sdf_joint(model.sdf, "left", "heel_spring").stiffness
    arr = lambda v: "{" + ", ".join(cnum(x) for x in v) + "}"   # noqa: E731
    strs = lambda v: "{" + ", ".join('"%s"' % x for x in v) + "}"   # noqa: E731
    h = [banner("mtc_codegen.model (codegen/mtc_codegen/model/c_code.py)", sha),
         "/* Facts of the control model (see mtc_model.h); arrays in coordinate or protocol order. */",
         "#ifndef MTC_MODEL_INFO_H", "#define MTC_MODEL_INFO_H",
         "#define MTC_MODEL_NQ 20", "#define MTC_MODEL_NU 10",
         "extern const char* const mtc_model_coord_names[20];",
         "extern const double mtc_model_q_lower[20];",
         "extern const double mtc_model_q_upper[20];",
         "extern const char* const mtc_model_motor_names[10];",
         "extern const int mtc_model_motor_coord[10];",
         "extern const double mtc_model_gear_ratio[10];",
         "extern const double mtc_model_torque_limit[10];",
         "extern const double mtc_model_rotor_inertia[10];",
         "extern const double mtc_model_total_mass;",
         "extern const double mtc_model_knee_spring_stiffness;",
         "extern const double mtc_model_heel_spring_stiffness;",
         "/* sigma with h_left(S q) = sigma h_right(q): the outputs (eq. h) under the sagittal mirror */",
         "extern const double mtc_model_output_mirror[9];",
         "#endif", ""]
    cc = [banner("mtc_codegen.model (codegen/mtc_codegen/model/c_code.py)", sha),
          "#include <math.h>", '#include "mtc_model_info.h"',
          "const char* const mtc_model_coord_names[20] = %s;" % strs(N.COORDS),
          "const double mtc_model_q_lower[20] = %s;" % arr(lo),
          "const double mtc_model_q_upper[20] = %s;" % arr(hi),
          "const char* const mtc_model_motor_names[10] = %s;" % strs(["%s_%s" % (s, m[0]) for s, m in motors]),
          "const int mtc_model_motor_coord[10] = {%s};" % ", ".join(str(N.COORDS.index("%s_%s" % (s, m[0]))) for s, m in motors),
          "const double mtc_model_gear_ratio[10] = %s;" % arr([m[1] for _, m in motors]),
          "const double mtc_model_torque_limit[10] = %s;" % arr([m[2] for _, m in motors]),
          "const double mtc_model_rotor_inertia[10] = %s;" % arr([m[3] for _, m in motors]),
          "const double mtc_model_total_mass = %s;" % cnum(model.mass),
          "const double mtc_model_knee_spring_stiffness = %s;" % cnum(shin),
          "const double mtc_model_heel_spring_stiffness = %s;" % cnum(heel),
          "const double mtc_model_output_mirror[9] = %s;" % arr(mirror.output_signs(model)), ""]
    (out / (NAME + "_info.h")).write_text("\n".join(h))
    (out / (NAME + "_info.c")).write_text("\n".join(cc))
