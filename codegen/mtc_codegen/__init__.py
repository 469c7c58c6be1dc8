"""mtc codegen: the CasADi side of mtc (QP and model code generation), run by `mtc gen`.

Pinned to CasADi 3.8.2 (see codegen/requirements.txt). Every generated file opens with a
DO-NOT-EDIT banner naming the generator and the sha256 of its inputs, and has no timestamps.
"""

import os as _os
import sys as _sys

__version__ = "0.1.0"

# Machine-independent numbers: OpenBLAS picks a CPU-specific dgemm kernel (Haswell/Zen vs
# SkylakeX) and NumPy dispatches AVX-512 loops where it can; their last bits differ, and the
# generated constants with them (seen: `mtc gen --check` stale on an AMD machine for files made
# on an Intel one). Pin the plain SSE3 kernel, one thread, and NumPy's AVX2 (X86_V3) level. These
# only take effect before NumPy loads, so they are set here, by the package that imports it, and
# they override the caller's environment: a machine that exports OPENBLAS_CORETYPE=Haswell
# (seen) otherwise makes other constants. ("Prescott" is not in the kernel list of the
# scipy-openblas build NumPy ships; the build maps it to its plain "Katmai" SSE kernel, the same
# on every x86-64.)
CPU_NEUTRAL_ENV = {
    "OPENBLAS_CORETYPE": "Prescott",
    "OPENBLAS_NUM_THREADS": "1",
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
}
if "numpy" not in _sys.modules:
    for _k, _v in CPU_NEUTRAL_ENV.items():
        _os.environ[_k] = _v
