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
import functools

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


def coordinate_signs(cm):
    """Per leg coordinate (order `names.LEG_COORDS`) the sign s with: left angle a <-> right angle
    s a is the mirror image, found from the control model's forward kinematics (the feet), not
    assumed: the SDF's axes decide it (its hip yaw axes are mirrored, so a mirrored hip yaw keeps
    its sign). The shin (knee spring, no foot motion of its own at zero) mirrors like the knee."""
    signs = []
    for i, c in enumerate(N.LEG_COORDS):
        if c == "shin":
            signs.append(None)
            continue
        qa, best = np.zeros(20), None
        qa[2], qa[6 + i] = 1.0, 0.2
        fl = np.asarray(cm.feet(qa)).ravel()
        for s in (1.0, -1.0):
            qb = np.zeros(20)
            qb[2], qb[13 + i] = 1.0, 0.2 * s
            fr = np.asarray(cm.feet(qb)).ravel()
            # feet = [toe_L, heel_L, toe_R, heel_R] (W): right's must be left's with y negated
            err = float(np.abs(fr[6:12] - fl[0:6] * np.tile([1.0, -1.0, 1.0], 2)).max())
            if best is None or err < best[0]:
                best = (err, s)
        if best[0] > 1e-3:   # the SDF rounds its poses (1e-4 rad): 0.14 mm measured
            raise RuntimeError("mirror: leg coordinate %s has no mirror image (error %.2e m)" % (c, best[0]))
        signs.append(best[1])
    signs[N.LEG_COORDS.index("shin")] = signs[N.LEG_COORDS.index("knee")]
    return np.array(signs)


def coordinate_matrix(cm, signs=None):
    """20 x 20 S with q_mirror = S q: base y, roll, yaw negated, the legs swapped with
    `coordinate_signs` (R_WB = Rz Ry Rx mirrored by diag(1, -1, 1) on both sides); `signs`, when
    given, are those signs already measured."""
    Sq = np.zeros((20, 20))
    for i, s in enumerate([1, -1, 1, -1, 1, -1]):
        Sq[i, i] = s
    for i, s in enumerate(coordinate_signs(cm) if signs is None else signs):
        Sq[6 + i, 13 + i] = Sq[13 + i, 6 + i] = s
    return Sq


def output_signs(cm):
    """The nine signs σ with h_left(S q) = σ h_right(q) (eq. h under the sagittal mirror), measured on
    the model at a generic pose: -1 for torso roll and the lateral step, +1 for the hip yaws (raw SDF
    joint angles, whose axes are mirrored). Raises if an output is not its own mirror up to sign."""
    rng = np.random.default_rng(7)
    q = np.zeros(20)
    q[0:6] = [0.1, 0.05, 0.95, 0.04, 0.06, 0.08]
    q[6:20] = rng.uniform(-0.1, 0.1, 14)
    for side in (6, 13):
        # a walking pose (the four-bar closes only near tarsus = -knee); shin (spring) at rest
        q[side + 2] += 0.5
        q[side + 3] -= 0.6
        q[side + 4], q[side + 5] = 0.0, -q[side + 3]
        q[side + 6] -= 1.6
    Sq = coordinate_matrix(cm)
    zero = np.zeros(20)
    hr = np.asarray(cm.outputs["right"](q, zero)[0]).ravel()
    hl = np.asarray(cm.outputs["left"](Sq @ q, zero)[0]).ravel()
    out = []
    for k, (a, b) in enumerate(zip(hr, hl)):
        s = 1.0 if abs(b - a) <= abs(b + a) else -1.0
        if not (np.isfinite(a) and np.isfinite(b)) or abs(a) < 1e-3 or abs(b - s * a) > 1e-3 * max(1.0, abs(a)):
            raise RuntimeError("mirror: output %d is not mirrored up to sign (%.6g vs %.6g)" % (k, a, b))
        out.append(s)
    return np.array(out)


@functools.lru_cache(maxsize=None)
def model_output_signs():
    """`output_signs` of the control model built from the pinned SDF (once per process)."""
    from . import cassie, paths, sdf
    return tuple(float(v) for v in output_signs(cassie.Cassie(sdf.load(paths.sdf_path()))))
