"""Writes generated/model/ (MJCF, licence notice; C of the control model when available)."""
from pathlib import Path

from ..banner import banner, sha256_of
from . import c_code, cassie, mjcf, paths, sdf
from .licence import ISC


def generate(out):
    out = Path(out)
    path = paths.sdf_path()
    model = sdf.parse(path)
    sha = sha256_of([path])
    out.mkdir(parents=True, exist_ok=True)
    head = "<!--\n" + banner("mtc_codegen.model (codegen/mtc_codegen/model/mjcf.py)", sha, comment="  ") + "\n" + ISC + "-->"
    cm = cassie.Cassie(model)
    xml = mjcf.generate(model, head)
    (out / "cassie.xml").write_text(mjcf.add_keyframe(xml, "stand", stand_qpos(cm, xml)))
    (out / "LICENSE-cassie-description.txt").write_text(banner("mtc_codegen.model", sha, comment="#") + "\n" + ISC)
    c_code.generate(cm, out, sha)
    return model


def stand_qpos(cm, xml):
    """MuJoCo qpos of `cassie.stand_pose` (closures solved by the control model)."""
    import mujoco
    from .check import Mapping
    mj = mujoco.MjModel.from_xml_string(xml)
    return Mapping(cm, mj).qpos(cassie.stand_pose(cm))
