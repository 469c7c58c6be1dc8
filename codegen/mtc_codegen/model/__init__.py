"""The Cassie model: MuJoCo MJCF for simulation and the 20-DoF CasADi control model.

Generator (`mtc gen`): `generate_global(root, out_dir)` writes `out_dir/model/`:
- `cassie.xml`: the MuJoCo model of the full mechanism (see `mjcf`), no meshes (load it with
  `mtc_codegen.model.mujoco_model.load()` to get the visual meshes of the installed package),
- `LICENSE-cassie-description.txt`: the ISC notice of the description.

Control model (Python): `from mtc_codegen.model import cassie; m = cassie.load(); m.D(q)` (see `cassie`).
"""
import sys

from .sdf import SdfError


def generate_global(root, out_dir):
    from . import generate
    try:
        generate.generate(out_dir / "model")
    except SdfError as e:
        print("mtc gen: error: %s" % e, file=sys.stderr)
        sys.exit(2)
