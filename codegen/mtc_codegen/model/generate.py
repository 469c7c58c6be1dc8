"""Writes generated/model/ (MJCF, licence notice; C of the control model when available)."""
from pathlib import Path

from .. import robot
from ..banner import banner, sha256_of
from . import c_code, cassie, mjcf, paths, sdf, stand
from .licence import ISC


def generate(out):
    out = Path(out)
    path = paths.sdf_path()
    model = sdf.load(path)   # the SDF, right foot and plantar rod mirrored from the left (see mirror.py)
    sha = sha256_of([path, robot.SPEC])
    out.mkdir(parents=True, exist_ok=True)
    head = "<!--\n" + banner("mtc_codegen.model (codegen/mtc_codegen/model/mjcf.py)", sha, comment="  ") + "\n" + ISC + "-->"
    cm = cassie.Cassie(model)
    xml = mjcf.generate(model, head)
    q, ctrl, rep = stand.keyframe(cm, xml)
    note = ("stand: the nominal standing pose (codegen/cassie.yaml), settled on z = 0 (model/stand.py): pelvis z %s m, "
            "shin %s %s rad, heel spring %s %s rad; ctrl: the motor torques (N m) that hold it"
            % tuple(mjcf.f(round(v, 4)) for v in stand.summary(xml, q)))
    (out / "cassie.xml").write_text(mjcf.add_keyframe(xml, "stand", q, ctrl, note))
    (out / "LICENSE-cassie-description.txt").write_text(banner("mtc_codegen.model", sha, comment="#") + "\n" + ISC)
    c_code.generate(cm, out, sha)
    return model
