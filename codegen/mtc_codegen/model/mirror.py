"""The right leg as the mirror image of the left: the check of the parsed SDF and its one correction.

Cassie is left-right symmetric, and so is Agility's own model: its right foot and right plantar rod sit
in the same frames relative to the tarsus and foot crank as the left ones. The SDF (`cassie_v2.sdf` of
example-robot-data 6.0.0) is mirror-symmetric too, link by link, in positions, masses, CoMs and
inertias, except for two link orientations: `right-plantar-rod` and `right-foot` have
`<pose> ... 1.5708 1.364 0</pose>` where every other tarsus-side link of both legs (and the left
ones) has pitch 1.3439. That 0.0201 rad (1.15 deg) turns the right foot, its collision line and its
plantar-rod pin about the toe-joint axis: at equal toe angles the right foot is 1.15 deg off the left.

Mirror (world frame W, SDF zero configuration): `S = diag(1, -1, 1)`; a right link frame mirrors the
left one when `p_R = S p_L` and `R_R = S R_L D` for a diagonal D of +-1 (the link's own mirrored axis;
the geometry inside the right links is the left's with that axis negated). `check` measures, per link
pair, `|p_R - S p_L|` and the angle of `D R_L' S R_R` (identity when mirrored). `correct` gives any right
link whose angle exceeds `TOLERANCE_DEG` (the SDF's rpy are rounded to 1e-4 rad, which alone gives up to
0.1 deg) the left link's orientation relative to its parent in the leg's tree, mirrored:
`R_R := R_Rp D_p (R_Lp' R_L) D` (so the right foot sits on the right tarsus exactly as the left foot on
the left one, the joint axes staying parallel), and returns what it changed. Positions and everything
inside the links (joint poses, inertials, collisions) stay as the SDF has them.
"""
import numpy as np

from . import names as N
from .sdf import Pose

S = np.diag([1.0, -1.0, 1.0])
TOLERANCE_DEG = 0.5


def _angle_deg(E):
    return float(np.degrees(np.arccos(np.clip((np.trace(E) - 1.0) / 2.0, -1.0, 1.0))))


def check(sdf):
    """Per left/right link pair: (suffix, position error m, orientation error deg, D diagonal)."""
    out = []
    for name, L in sorted(sdf.links.items()):
        if not name.startswith("left-"):
            continue
        R = sdf.links.get("right-" + name[len("left-"):])
        if R is None:
            continue
        M = L.X_M.R.T @ S @ R.X_M.R
        D = np.diag(np.where(np.diag(M) >= 0, 1.0, -1.0))
        out.append((name[len("left-"):], float(np.linalg.norm(R.X_M.p - S @ L.X_M.p)), _angle_deg(D @ M), np.diag(D)))
    return out


def correct(sdf):
    """Makes every right link frame beyond TOLERANCE_DEG the mirror of the left one (in place).
    Returns [(link, angle before (deg))] of the links changed."""
    D = {suffix: np.diag(d) for suffix, _, _, d in check(sdf)}
    parent = {}
    for body, pbody, _ in N.LEG_TREE:
        link, plink = N.BODY_SDF[body].format(s="left")[len("left-"):], N.BODY_SDF.get(pbody)
        parent[link] = None if plink is None else plink.format(s="left")[len("left-"):]
    fixed = []
    for suffix, _, ang, _ in check(sdf):
        if ang <= TOLERANCE_DEG:
            continue
        L, R = sdf.links["left-" + suffix], sdf.links["right-" + suffix]
        ps = parent.get(suffix)
        if ps is None:  # a link on the pelvis: mirrored in the world
            R_new = S @ L.X_M.R @ D[suffix]
        else:
            Lp, Rp = sdf.links["left-" + ps], sdf.links["right-" + ps]
            R_new = Rp.X_M.R @ D[ps] @ (Lp.X_M.R.T @ L.X_M.R) @ D[suffix]
        R.X_M = Pose(R.X_M.p.copy(), R_new)
        fixed.append(("right-" + suffix, ang))
    return fixed
