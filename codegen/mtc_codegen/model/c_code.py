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
