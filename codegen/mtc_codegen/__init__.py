"""mtc codegen: the CasADi side of mtc (QP and model code generation), run by `mtc gen`.

Pinned to CasADi 3.8.2 (see codegen/requirements.txt). Every generated file opens with a
DO-NOT-EDIT banner naming the generator and the sha256 of its inputs, and has no timestamps.
"""

__version__ = "0.1.0"
