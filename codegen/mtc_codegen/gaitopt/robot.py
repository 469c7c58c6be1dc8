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
# Joint-space velocity bound (rad/s) of the joints without a motor (springs, tarsus) and of the
# floating base: an assumption of ours (the SDF has none). Motor joints have the envelope below.
VELOCITY_LIMIT = 15.0
# Index in the leg block of the joint each of a leg's five motors drives (hip roll, yaw, pitch, knee, toe).
MOTOR_JOINT = [0, 1, 2, 3, 6]
# Margins inside the robot's hard stops (rad), issue 11: every joint 0.15, the stance knee 0.3 from
# its extension stop (a straight stance leg is singular: the pendulum length cannot be regulated).
RANGE_MARGIN = 0.15
STANCE_KNEE_MARGIN = 0.30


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
        self._robot_facts()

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

    def _robot_facts(self):
        """The robot's joint ranges and motor envelope (codegen/cassie.yaml, DESIGN.md "Motors and
        sensors"), in the model's convention.

        `range_lo/hi` (20): the robot's ranges (wire convention converted, intersected with the SDF's)
        moved RANGE_MARGIN inside; `stance_knee_hi`: the knee's extension stop (its upper bound in the
        model convention, wire -0.6458 rad) minus STANCE_KNEE_MARGIN. `no_load` (10): joint-side speed
        at which the motor's torque reaches zero; the envelope is
        |u| <= min(u_max, 2 u_max (1 - |w| / w_max)) (full torque up to w_max / 2)."""
        from mtc_codegen import robot as facts
        rb = facts.load()
        lo, hi = self.lower.copy(), self.upper.copy()
        self.hard_lo, self.hard_hi = lo.copy(), hi.copy()
        for leg in range(2):
            for j in range(7):
                a, b = rb.range_model(leg, j)
                i = 6 + 7 * leg + j
                self.hard_lo[i], self.hard_hi[i] = max(lo[i], a), min(hi[i], b)
        self.range_lo, self.range_hi = self.hard_lo + RANGE_MARGIN, self.hard_hi - RANGE_MARGIN
        self.range_lo[0:6], self.range_hi[0:6] = lo[0:6], hi[0:6]
        knee = LEG.index("knee")
        self.knee_stop = rb.range_model(1, knee)[1]
        self.stance_knee_hi = self.knee_stop - STANCE_KNEE_MARGIN
        self.no_load = np.asarray(rb.no_load_speed, float)
        self.motor_coord = np.array([6 + 7 * leg + j for leg in range(2) for j in MOTOR_JOINT])
        self.facts = rb

    def envelope_limit(self, k, w):
        """Torque limit (N m, joint side) of motor k at joint speed w (rad/s): DESIGN.md's envelope."""
        t = self.torque_limit[k]
        return np.minimum(t, np.maximum(0.0, 2.0 * t * (1.0 - np.abs(w) / self.no_load[k])))

    # ---- relabeling -------------------------------------------------------------------------
    def _mirror_signs(self):
        """Per leg coordinate the sign s with: left angle a  <->  right angle s a is the mirror image,
        measured on the model (`model.mirror.coordinate_signs`)."""
        from mtc_codegen.model import mirror
        return mirror.coordinate_signs(self.m)

    def mirror_matrix(self):
        """20x20 S with q_mirror = S q: y, roll, yaw negated, legs swapped (`model.mirror.coordinate_matrix`)."""
        from mtc_codegen.model import mirror
        return mirror.coordinate_matrix(self.m, self.mirror_sign)
