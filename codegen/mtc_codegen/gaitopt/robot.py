"""The control model (`mtc_codegen.model.cassie`) as the gait optimizer needs it.

Frames: world W (z up, x the walking direction). The terrain frame S is W turned by the slope
angle alpha about y: `p_S = R_y(alpha)^T p_W`, so an incline is the plane z_S = 0 through the stance
contact; on flat ground and stairs S = W. Contact constraints of a line foot (5, eq. holonomic):
toe point (3) and heel point (y, z) in S; their multipliers are the ground forces on those points,
in S (N). Spring constraints (4): knee springs and heel springs held rigid (shin = 0, phi = 0).
"""
import casadi as ca
import numpy as np

LEG = ["hip_roll", "hip_yaw", "hip_pitch", "knee", "shin", "tarsus", "toe"]
# Joint-space velocity bound (rad/s) used for every leg joint: an assumption of ours (the SDF has none).
VELOCITY_LIMIT = 15.0


def _load_model():
    try:
        from mtc_codegen.model import cassie, names
    except ImportError as e:  # the model issue's module is not merged yet
        raise SystemExit("mtc gait optimize: error: the control model mtc_codegen.model.cassie is missing (%s)" % e)
    return cassie.load(), names


class Robot:
    """CasADi expressions builders over q (20), qd (20) for a terrain of slope `alpha` (rad)."""

    def __init__(self, alpha=0.0):
        self.m, self.names = _load_model()
        self.mass = self.m.mass
        self.coords = list(self.names.COORDS)
        self.nq = 20
        self.B = np.asarray(self.m.Bmat)
        ca_, sa = np.cos(alpha), np.sin(alpha)
        self.R_WS = np.array([[ca_, 0, -sa], [0, 1, 0], [sa, 0, ca_]])  # columns: S axes in W
        self.alpha = alpha
        self.torque_limit = np.array([mt[2] for mt in self.names.MOTORS] * 2)
        self.lower, self.upper = self._joint_limits()
        self.mirror_sign = self._mirror_signs()

    # ---- kinematics -------------------------------------------------------------------------
    def feet_W(self, q):
        """dict side -> (toe_W, heel_W) (3 each)."""
        f = self.m.feet(q)
        return {"left": (f[0:3], f[3:6]), "right": (f[6:9], f[9:12])}

    def to_S(self, p):
        return ca.mtimes(self.R_WS.T, p)

    def contact_pos(self, q, side):
        """phi_c (5): toe_S (3), heel_S y, z."""
        toe, heel = self.feet_W(q)[side]
        t, h = self.to_S(toe), self.to_S(heel)
        return ca.vertcat(t, h[1], h[2])

    def springs(self, q):
        return self.m.springs(q, ca.DM.zeros(20))[0]

    def outputs(self, q, side):
        return self.m.outputs[side](q, ca.DM.zeros(20))[0]

    def com(self, q):
        return self.m.com(q)

    def momentum(self, q, qd, side):
        return self.m.momentum[side](q, qd)

    # ---- limits -----------------------------------------------------------------------------
    def _joint_limits(self):
        lo, hi = np.full(20, -np.inf), np.full(20, np.inf)
        lo[0:3], hi[0:3] = -5, 5
        lo[3:6], hi[3:6] = -np.pi / 2, np.pi / 2
        sdf = self.m.sdf
        for k, side in enumerate(("left", "right")):
            for i, c in enumerate(LEG):
                pat = self.names.JOINT_SDF.get(c)
                if pat is None:
                    continue
                j = sdf.joint(pat.format(s=side))
                if j.lower is not None and j.upper is not None and j.lower < j.upper:
                    lo[6 + 7 * k + i], hi[6 + 7 * k + i] = j.lower, j.upper
        return lo, hi

    # ---- relabeling -------------------------------------------------------------------------
    def _mirror_signs(self):
        """Per leg coordinate the sign s with: left angle a  <->  right angle s a is the mirror image.

        Found from the model's forward kinematics (the SDF's axes decide it), not assumed."""
        q0 = np.zeros(20)
        q0[2] = 1.0
        signs = []
        for i in range(7):
            if LEG[i] == "shin":   # spring, held at zero; mirror like the knee
                signs.append(None)
                continue
            qa = q0.copy()
            qa[6 + i] = 0.2
            tl, hl = (np.asarray(x).ravel() for x in self.feet_W(ca.DM(qa))["left"])
            best = None
            for s in (1.0, -1.0):
                qb = q0.copy()
                qb[13 + i] = 0.2 * s
                tr, hr = (np.asarray(x).ravel() for x in self.feet_W(ca.DM(qb))["right"])
                err = np.abs(tr - tl * [1, -1, 1]).max() + np.abs(hr - hl * [1, -1, 1]).max()
                if best is None or err < best[0]:
                    best = (err, s)
            if best[0] > 1e-2:
                raise RuntimeError("mirror map: leg coordinate %s has no mirror image (error %.2e)" % (LEG[i], best[0]))
            signs.append(best[1])
        knee = signs[LEG.index("knee")]
        signs[LEG.index("shin")] = knee
        return np.array(signs)

    def mirror_matrix(self):
        """20x20 S with q_mirror = S q: y, roll, yaw negated, legs swapped with `mirror_sign`."""
        S = np.zeros((20, 20))
        for i, s in enumerate([1, -1, 1, -1, 1, -1]):
            S[i, i] = s
        for i in range(7):
            S[6 + i, 13 + i] = self.mirror_sign[i]
            S[13 + i, 6 + i] = self.mirror_sign[i]
        return S
