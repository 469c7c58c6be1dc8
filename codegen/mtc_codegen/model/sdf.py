"""Reads the Cassie SDF (SDF 1.6) of `example-robot-data` into plain frames and joints.

Conventions of SDF 1.6 used here (and only these):
- a link's `<pose>` is the link frame in the model frame (the robot's zero configuration),
- a joint's `<pose>` is the joint frame in the child link's frame,
- an `<axis><xyz>` is expressed in the joint frame,
- `rpy` is fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll).

Errors (missing file, XML syntax, a missing field) raise `SdfError` with one line naming the file
and the element; `mtc gen` prints it and exits 2. `load` = `parse` + the mirror correction of the
right foot and plantar rod (module `mirror`); the generator and the control model use `load`.
"""
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


class SdfError(Exception):
    """Bad or missing SDF input (one line: file, element, problem)."""


def rpy_matrix(r, p, y):
    """R = Rz(y) Ry(p) Rx(r) (SDF/URDF fixed-axis rpy)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


@dataclass
class Pose:
    """A rigid transform: p (3,) and R (3, 3); maps child coordinates to parent coordinates."""
    p: np.ndarray
    R: np.ndarray

    @staticmethod
    def identity():
        return Pose(np.zeros(3), np.eye(3))

    def __mul__(self, o):
        return Pose(self.p + self.R @ o.p, self.R @ o.R)

    def inv(self):
        return Pose(-self.R.T @ self.p, self.R.T)

    def apply(self, x):
        return self.p + self.R @ np.asarray(x)


@dataclass
class Inertial:
    mass: float
    com: np.ndarray       # (3,) in the link frame, m
    inertia: np.ndarray   # (3, 3) about the COM, axes of the link frame, kg m^2


@dataclass
class Collision:
    name: str
    pose: Pose            # in the link frame
    kind: str             # "sphere" | "cylinder"
    radius: float
    length: float = 0.0   # cylinders: along the local z axis


@dataclass
class Visual:
    name: str
    mesh: str             # file name inside the package's meshes/ folder
    scale: tuple          # (sx, sy, sz)
    rgba: tuple


@dataclass
class Link:
    name: str
    X_M: Pose             # link frame in the model frame at the zero configuration
    inertial: Inertial
    collisions: list = field(default_factory=list)
    visuals: list = field(default_factory=list)


@dataclass
class Joint:
    name: str
    kind: str             # "revolute" | "ball"
    parent: str
    child: str
    X_C: Pose             # joint frame in the child link frame
    axis: np.ndarray      # (3,) unit, in the child link frame
    lower: float = None
    upper: float = None
    damping: float = 0.0
    stiffness: float = 0.0
    spring_ref: float = 0.0


@dataclass
class Sdf:
    path: Path
    links: dict
    joints: list
    mirror_fixes: list = field(default_factory=list)   # [(link, deg)] set by `load` (see `mirror`)

    def joint(self, name):
        for j in self.joints:
            if j.name == name:
                return j
        raise SdfError("%s: joint %r: missing" % (self.path, name))

    def total_mass(self):
        return sum(l.inertial.mass for l in self.links.values())


def _floats(text, n, where):
    try:
        v = [float(x) for x in (text or "").split()]
    except ValueError:
        raise SdfError("%s: not %d numbers: %r" % (where, n, text))
    if len(v) != n:
        raise SdfError("%s: expected %d numbers, got %r" % (where, n, text))
    return v


def _pose(el, where):
    if el is None:
        return Pose.identity()
    v = _floats(el.text, 6, where + "/pose")
    return Pose(np.array(v[:3]), rpy_matrix(*v[3:]))


def _req(el, tag, where):
    c = el.find(tag)
    if c is None:
        raise SdfError("%s: missing <%s>" % (where, tag))
    return c


def _num(el, tag, where, default=None):
    c = el.find(tag)
    if c is None or c.text is None:
        if default is None:
            raise SdfError("%s: missing <%s>" % (where, tag))
        return default
    try:
        return float(c.text)
    except ValueError:
        raise SdfError("%s/%s: not a number: %r" % (where, tag, c.text))


def load(path):
    """`parse`, then the right leg's link frames made the mirror of the left ones where the SDF is
    off by more than `mirror.TOLERANCE_DEG` (`mirror.correct`; the fixes are in `mirror_fixes`).
    What the generator and the control model use."""
    from . import mirror
    model = parse(path)
    model.mirror_fixes = mirror.correct(model)
    return model


def parse(path):
    """Parses the SDF at `path` into an `Sdf` as written; raises `SdfError` (one line) on bad input."""
    path = Path(path)
    if not path.is_file():
        raise SdfError("%s: SDF file not found (install example-robot-data==6.0.0: scripts/setup)" % path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise SdfError("%s: malformed XML: %s" % (path, e))
    model = root.find("model")
    if root.tag != "sdf" or model is None:
        raise SdfError("%s: not an SDF file with a <model>" % path)
    links = {}
    for le in model.findall("link"):
        name = le.get("name")
        w = "%s: link %r" % (path.name, name)
        X = _pose(le.find("pose"), w)
        ie = _req(le, "inertial", w)
        ii = _req(ie, "inertia", w + "/inertial")
        wi = w + "/inertial/inertia"
        ixx, iyy, izz = (_num(ii, t, wi) for t in ("ixx", "iyy", "izz"))
        ixy, ixz, iyz = (_num(ii, t, wi, 0.0) for t in ("ixy", "ixz", "iyz"))
        ip = _pose(ie.find("pose"), w + "/inertial")
        I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        I = ip.R @ I @ ip.R.T
        mass = _num(ie, "mass", w + "/inertial")
        if not mass > 0:
            raise SdfError("%s/inertial/mass: must be > 0, got %r" % (w, mass))
        link = Link(name, X, Inertial(mass, ip.p, I))
        for ce in le.findall("collision"):
            wc = w + "/collision %r" % ce.get("name")
            g = _req(ce, "geometry", wc)
            cp = _pose(ce.find("pose"), wc)
            if g.find("sphere") is not None:
                link.collisions.append(Collision(ce.get("name"), cp, "sphere", _num(g.find("sphere"), "radius", wc)))
            elif g.find("cylinder") is not None:
                cy = g.find("cylinder")
                link.collisions.append(Collision(ce.get("name"), cp, "cylinder", _num(cy, "radius", wc), _num(cy, "length", wc)))
        for ve in le.findall("visual"):
            m = ve.find("geometry/mesh")
            if m is None:
                continue
            uri = (m.findtext("uri") or "").strip()
            sc = tuple(_floats(m.findtext("scale"), 3, w + "/visual/scale")) if m.find("scale") is not None else (1.0, 1.0, 1.0)
            amb = ve.findtext("material/ambient")
            rgba = tuple(_floats(amb, 4, w + "/visual/material/ambient")) if amb else (0.7, 0.7, 0.7, 1.0)
            link.visuals.append(Visual(ve.get("name"), os.path.basename(uri), sc, rgba))
        links[name] = link
    if not links:
        raise SdfError("%s: no <link> in <model>" % path)
    joints = []
    for je in model.findall("joint"):
        name = je.get("name")
        w = "%s: joint %r" % (path.name, name)
        kind = je.get("type")
        if kind not in ("revolute", "ball"):
            raise SdfError("%s: unsupported type %r" % (w, kind))
        parent = (je.findtext("parent") or "").strip()
        child = (je.findtext("child") or "").strip()
        for role, ln in (("parent", parent), ("child", child)):
            if ln not in links:
                raise SdfError("%s/%s: unknown link %r" % (w, role, ln))
        X = _pose(je.find("pose"), w)
        ax = je.find("axis")
        axis = np.array(_floats(ax.findtext("xyz"), 3, w + "/axis/xyz")) if ax is not None else np.array([0.0, 0.0, 1.0])
        nrm = np.linalg.norm(axis)
        if not nrm > 0:
            raise SdfError("%s/axis/xyz: zero axis" % w)
        j = Joint(name, kind, parent, child, X, X.R @ (axis / nrm))
        if ax is not None:
            lim = ax.find("limit")
            if lim is not None:
                j.lower = _num(lim, "lower", w + "/axis/limit")
                j.upper = _num(lim, "upper", w + "/axis/limit")
            dyn = ax.find("dynamics")
            if dyn is not None:
                j.damping = _num(dyn, "damping", w + "/axis/dynamics", 0.0)
                j.stiffness = _num(dyn, "spring_stiffness", w + "/axis/dynamics", 0.0)
                j.spring_ref = _num(dyn, "spring_reference", w + "/axis/dynamics", 0.0)
        joints.append(j)
    return Sdf(path, links, joints)
