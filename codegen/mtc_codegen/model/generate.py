"""Writes generated/model/ (MJCF, licence notice; C of the control model when available)."""
from pathlib import Path

from ..banner import banner, sha256_of
from . import mjcf, paths, sdf
from .licence import ISC


def generate(out):
    out = Path(out)
    path = paths.sdf_path()
    model = sdf.parse(path)
    sha = sha256_of([path])
    out.mkdir(parents=True, exist_ok=True)
    head = "<!--\n" + banner("mtc_codegen.model (codegen/mtc_codegen/model/mjcf.py)", sha, comment="  ") + "\n" + ISC + "-->"
    (out / "cassie.xml").write_text(mjcf.generate(model, head))
    (out / "LICENSE-cassie-description.txt").write_text(banner("mtc_codegen.model", sha, comment="#") + "\n" + ISC)
    return model
