"""Loads generated/model/cassie.xml into MuJoCo, adding the installed package's visual meshes.

    from mtc_codegen.model import mujoco_model
    m = mujoco_model.load()               # MjModel, with meshes when example-robot-data is installed
    m = mujoco_model.load(meshes=False)   # physics only

The meshes are visual only (group 1, no contact, no mass): with or without them the physics is the same.
"""
from pathlib import Path

import mujoco

from . import mjcf, names as N, paths, sdf

ROOT = Path(__file__).resolve().parents[3]
XML = ROOT / "generated" / "model" / "cassie.xml"


def spec(xml=XML, meshes=True):
    """The MjSpec of the model, with visual mesh geoms added when the package's meshes are present."""
    s = mujoco.MjSpec.from_file(str(xml))
    md = paths.mesh_dir() if meshes else None
    if md is None:
        return s
    model = sdf.parse(paths.sdf_path())
    s.meshdir = str(md)
    bodies = [("pelvis", "pelvis")] + [("%s_%s" % (sd, b), N.BODY_SDF[b].format(s=sd)) for sd in N.SIDES for b, _, _ in N.LEG_TREE]
    made = set()
    for bname, lname in bodies:
        body = s.body(bname)
        for k, v in enumerate(model.links[lname].visuals):
            mname = "%s_%s" % (v.mesh.rsplit(".", 1)[0].replace("-", "_"), "x".join(mjcf.f(x) for x in v.scale).replace("-", "m"))
            if mname not in made:
                me = s.add_mesh()
                me.name = mname
                me.file = v.mesh
                me.scale = list(v.scale)
                me.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
                made.add(mname)
            g = body.add_geom()
            g.name = "%s_visual%s" % (bname, "" if k == 0 else k)
            g.type = mujoco.mjtGeom.mjGEOM_MESH
            g.meshname = mname
            g.contype = 0
            g.conaffinity = 0
            g.group = 1
            g.density = 0
            g.rgba = list(v.rgba)
    return s


def load(xml=XML, meshes=True):
    """The compiled MjModel (see `spec`)."""
    return spec(xml, meshes).compile()
