"""The gait NLP: one right-stance domain, rigid impact of the left foot, relabeling to left stance.

Direct collocation, trapezoidal, N intervals of h = T/N over the step. At node k the decision
variables are q_k, v_k (20 each), accelerations a_k (20), motor torques u_k (10, joint side), the
multipliers lambda_k (5 stance contact, in the terrain frame S, N; 4 springs, N m) and, per interval,
gamma_k (9) that projects the position defect onto the constraint manifold (Posa, Kuindersma and
Tedrake 2016), so that the constraints hold at position and velocity level at every node without
over-constraining the discretization:

    D(q_k) a_k + C(q_k, v_k) v_k + G(q_k) = B u_k + J(q_k)^T lambda_k          (EOM, every node)
    q_{k+1} = q_k + h/2 (v_k + v_{k+1}) + J(q_{k+1})^T gamma_k                 (trapezoid + projection)
    v_{k+1} = v_k + h/2 (a_k + a_{k+1})
    phi(q_k) = phi_1,  J(q_k) v_k = 0   for k >= 1                              (stance foot, springs)

Impact at s = 1 (left foot lands): D (v^+ - v_N) = J_new^T Lambda, J_new v^+ = 0, with J_new the
left-foot contact and spring Jacobians. Relabeling: q_0 = S (q_N - shift), v_0 = S v^+ (S: mirror
matrix of `robot.Robot`, shift: the landing point), a symmetric period-one gait.

Inequalities (issue 11; docs/gait-optimization.md lists each with its source): the robot's motor
torque-speed envelope at every node (80% of it, `_envelope`), joint ranges 0.15 rad inside the
stops and the stance knee 0.3 rad inside its extension stop (variable bounds, `Robot.range_lo/hi`),
stance toe torque +-10 N m, toe and heel normal forces each >= a quarter of the total (unilateral,
centre of pressure in the middle half of the foot), friction pyramid |F_x|, |F_y| <= mu F_z on the
stance forces and on the impact impulse, the old stance foot leaves the ground after impact,
pelvis height 0.85-1.05 m (above the stance foot; on stairs above the pitch line, `Spec.pelvis_slope`), torso pitch and roll and the hip yaws within 0.1 rad of the template's,
swing clearance (flat and inclines: toe and heel in [0.06 x 4 s (1 - s), 0.15] m above the terrain
plane; stairs: above the template's swing curve less 0.02 m and behind it, above the start tread
only at lift-off, `_lift_off_nodes`; at touch-down, nodes N-2 and N-1, >= 0.05 m above the
landing tread's edge height, the heel past that edge at N-1). Objective: integral of
|u|^2 dt, plus W_DU x the integral of |du/dt|^2, W_LAM x the node-to-node change of the contact
forces squared, W_WIDTH (w - WIDTH_NOMINAL)^2. Lateral velocity vy != 0: two right-stance domains
A, B (B the mirror image of the left step), relabeling A -> B -> A, w_A - w_B = 2 vy T.

Derivatives (`jac_g`, `hess_lag`): every per-node constraint is a stage, an SX Function of a few
decision variables (the dynamics residual of (q, v, a, u, lambda), the collocation, the stance and
impact constraints...). Its exact Jacobian and Hessian are SX Functions built once per stage Function
(about 1 s for the dynamics) and evaluated at every node, their values placed at that node's indices;
CasADi's AD handles the remaining (linear or one-off) constraints. Letting CasADi differentiate the
whole MX graph instead builds forward-over-reverse derivatives of the dynamics with many directions
(minutes and GBs for 16 intervals).
"""
import math

import casadi as ca
import numpy as np

from .inverse_dynamics import inverse_dynamics
from .robot import LEG, VELOCITY_LIMIT

LEG_KNEE = LEG.index("knee")
# The nominal uses at most this fraction of the motor envelope (torque at every speed), leaving the
# rest to the feedback controller; and no motor joint turns faster than SPEED_FRACTION of its
# zero-torque speed (so at least half the torque is left at the peak speed).
ENVELOPE_FRACTION = 0.8
SPEED_FRACTION = 0.75
# Step width regularisation (m, 1/m^2): the minimum-torque gait otherwise sits on the narrow end
# of the range; W_WIDTH (w - WIDTH_NOMINAL)^2 per step (about the hip spacing, UMich's 0.26-0.28 m).
WIDTH_NOMINAL = 0.25
W_WIDTH = 2e4
# Stairs: the swing toe and heel stay behind the template's swing curve, x_W <= x_template + this (m).
STAIRS_BEHIND = 0.03
# Stairs, touch-down: at node N-1 the swing heel is this far past the landing tread's edge (m), so
# that the foot crosses that edge between nodes N-2 and N-1, both at least Spec.edge_clearance
# above the edge's height, and comes down onto its tread in the last interval (without it the heel
# crossed the edge between N-1 and N, measured 0.040 and 0.042 m above it on 0.20 x 0.25 stairs).
STAIRS_LANDING_MARGIN = 0.01
# Stairs: the swing toe (left toe of the right-stance domain) is held this much further inside its
# range at the nodes (rad): between the nodes (cubic Hermite) it passed the 0.15 rad margin by up to
# 0.024 rad before the step's touch-down, more than tests/python/test_shipped_gaits.py allows (0.015).
STAIRS_SWING_TOE_MARGIN = 0.03


class Spec:
    """Options of one optimization (SI units). terrain: dict as in mtc-gait/1 (`kind`, `deg`, ...).

    speed: forward vx (m/s); lateral: vy (m/s, y to the left). vy = 0 is a period-one gait (left
    stance the mirror image of right stance); vy != 0 a period-two gait (two right-stance domains,
    the second the mirror image of the left step, widths w_A - w_B = 2 vy T).
    clearance: swing foot (toe and heel) height band at mid-swing on flat ground and inclines (m);
    edge_clearance: over stair edges, along the whole foot (m); pelvis: pelvis height band above the
    ground under the robot (m): the stance foot's plane on flat ground and inclines, the stairs'
    pitch line on stairs (`pelvis_slope`); step_width: range of the lateral step width (m); weights: see `Problem`."""

    def __init__(self, terrain, speed, step_time, nodes=16, degree=5, mu=0.6, clearance=(0.06, 0.15),
                 step_width=(0.12, 0.40), max_iter=1000, tol=1e-6, hessian="exact", lateral=0.0,
                 pelvis=(0.85, 1.05), edge_clearance=0.05, toe_torque=10.0):
        self.terrain, self.speed, self.step_time = terrain, speed, step_time
        self.nodes, self.degree, self.mu, self.clearance = nodes, degree, mu, clearance
        self.step_width, self.max_iter, self.tol, self.hessian = step_width, max_iter, tol, hessian
        self.lateral, self.pelvis, self.edge_clearance, self.toe_torque = lateral, pelvis, edge_clearance, toe_torque

    @property
    def alpha(self):
        return math.radians(self.terrain.get("deg", 0.0)) if self.terrain["kind"] == "incline" else 0.0

    @property
    def domains(self):
        """Right-stance domains solved: ["A"] (period one) or ["A", "B"] (period two, vy != 0)."""
        return ["A", "B"] if self.lateral != 0.0 else ["A"]

    @property
    def pelvis_slope(self):
        """Slope of the line the pelvis band is measured from, through the stance foot (z = slope x, W).

        Flat ground and inclines: 0, the band is above the stance foot (as the slope's surface is under
        the pelvis too, within the pelvis' few cm ahead of or behind the foot). Stairs: rise / run,
        the pitch line through the tread centres (the stance foot stands on a tread centre, its edges
        at x = -+run/2): the running mean over one run of the stair surface under the pelvis
        (surface minus line is a zero-mean sawtooth on every tread), a continuous stand-in for the
        ground under the robot that is invariant under the step's shift (run, rise), so the band
        means the same at both ends of the step. Measured from the stance foot instead, the pelvis is
        >= 0.85 + rise above the trailing foot at the impact, out of the leg's reach on 0.20 m risers
        (trajectories/README.md)."""
        t = self.terrain
        return t["rise"] / t["run"] if t["kind"] == "stairs" else 0.0

    def step(self):
        """Landing point of the swing foot-line midpoint relative to the stance one, [x, z] (m, W)."""
        k = self.terrain["kind"]
        if k == "stairs":
            return self.terrain["run"], self.terrain["rise"]
        px = self.speed * self.step_time
        return px, px * math.tan(self.alpha)


class Infeasible(Exception):
    """No feasible gait: the message says why."""


def precheck(spec):
    """Reasons the spec cannot have a gait, found without solving."""
    if spec.terrain["kind"] == "incline" and math.tan(abs(spec.alpha)) >= spec.mu:
        raise Infeasible("incline %g deg needs a friction coefficient of at least tan(%g deg) = %.2f to stand; mu = %.2f"
                         % (spec.terrain["deg"], spec.terrain["deg"], math.tan(abs(spec.alpha)), spec.mu))


class Problem:
    """The NLP with its variable layout; `solve(guess)` runs IPOPT."""

    def __init__(self, robot, spec, envelope=None):
        self.r, self.spec = robot, spec
        self.envelope = envelope  # (x(s), z(s)) of the template swing curve, for stairs
        self.N = spec.nodes
        self.h = spec.step_time / self.N
        self._build()

    # ---- helpers ----------------------------------------------------------------------------
    def _var(self, name, shape, lb=-np.inf, ub=np.inf):
        v = ca.MX.sym(name, *shape)
        n = v.numel()
        self.w.append(ca.vec(v))
        self.lbw.append(np.broadcast_to(np.asarray(lb, float), (n,)).copy())
        self.ubw.append(np.broadcast_to(np.asarray(ub, float), (n,)).copy())
        self.names.append((name, shape, self._nw, self._nw + n))
        self._offset[name] = self._nw
        self._nw += n
        return v

    def _eq(self, g, tag):
        self._con(g, 0.0, 0.0, tag)

    def _idx(self, v):
        """Indices in w of the entries of a decision-variable symbol `v`."""
        a = self._offset[v.name()]
        return list(range(a, a + v.numel()))

    def _stage(self, F, vs, lb, ub, tag):
        """Constraint lb <= F(z) <= ub, z = vertcat(vs) (decision-variable symbols): a stage whose
        Jacobian and Hessian are F's own SX derivatives (built once per F), placed at z's indices."""
        idx = sum((self._idx(v) for v in vs), [])
        if F.name() not in self._derivs:
            z = ca.SX.sym("z", F.size1_in(0))
            l = ca.SX.sym("l", F.size1_out(0))
            y = F(z)
            self._derivs[F.name()] = (ca.Function(F.name() + "_jac", [z], [ca.jacobian(y, z)]),
                                      ca.Function(F.name() + "_hess", [z, l], [ca.hessian(ca.dot(l, y), z)[0]]))
        self.blocks.append((idx, self._ng, self._ng + F.size1_out(0), self._derivs[F.name()]))
        self._con(F(ca.vertcat(*vs)), lb, ub, tag)

    def _con(self, g, lb, ub, tag):
        g = ca.vec(g)
        n = g.numel()
        self.g.append(g)
        self.lbg.append(np.broadcast_to(np.asarray(lb, float), (n,)).copy())
        self.ubg.append(np.broadcast_to(np.asarray(ub, float), (n,)).copy())
        self.gtags.append((tag, self._ng, self._ng + n))
        self._ng += n

    def _build(self):
        r, sp, N, h = self.r, self.spec, self.N, self.h
        self.w, self.lbw, self.ubw, self.names, self._nw = [], [], [], [], 0
        self.g, self.lbg, self.ubg, self.gtags, self._ng = [], [], [], [], 0
        self.blocks, self._derivs, self._offset = [], {}, {}
        qs = ca.MX.sym("q", 20)
        vs = ca.MX.sym("v", 20)
        # Functions of one node (built once, called N+1 times: compact graphs).
        phi = ca.vertcat(r.contact_pos(qs, "right"), r.springs(qs))
        J = ca.jacobian(phi, qs)
        phiL = ca.vertcat(r.contact_pos(qs, "left"), r.springs(qs))
        JL = ca.jacobian(phiL, qs)
        D = r.m.D(qs)
        H = r.m.Cqd(qs, vs) + r.m.G(qs)
        # Expanded to SX: CasADi's SX virtual machine evaluates these about 100x faster than the MX
        # graphs of the model, and their derivatives are built once, not per node.
        self.f_phi = ca.Function("phi", [qs], [phi, J]).expand()
        self.f_phiL = ca.Function("phiL", [qs], [phiL, JL]).expand()
        self.f_dyn = ca.Function("dyn", [qs, vs], [D, H]).expand()
        toeL, heelL = r.feet_W(qs)["left"]
        toeR, heelR = r.feet_W(qs)["right"]
        self.f_feet = ca.Function("feet", [qs], [toeL, heelL, toeR, heelR]).expand()
        self.f_vfeetR = ca.Function("vfeetR", [qs, vs], [ca.jtimes(r.to_S(toeR), qs, vs), ca.jtimes(r.to_S(heelR), qs, vs)]).expand()
        self.f_out = ca.Function("out", [qs], [r.outputs(qs, "right")]).expand()
        self.f_D = ca.Function("D", [qs], [D]).expand()
        # The dynamics residual of one node as one SX Function of z = (q, v, a, u, lambda) (79),
        # with its own exact Hessian (built once, about 1 s; see `hess_lag`).
        z = ca.SX.sym("z", 79)
        # D a + C v + G by Newton-Euler (`inverse_dynamics`): smaller derivatives than the D, Cqd product
        self.f_id = inverse_dynamics(r.m)
        _, Jz = self.f_phi(z[0:20])
        rz = self.f_id(z[0:20], z[20:40], z[40:60]) - ca.mtimes(ca.DM(r.B), z[60:70]) - ca.mtimes(Jz.T, z[70:79])
        self.f_res = ca.Function("res", [z], [rz])
        # Stage Functions of the other per-node constraints (SX; see `_stage`).
        q2, c = ca.SX.sym("q2", 20), ca.SX.sym("c", 9)
        ph2, J2 = self.f_phi(z[0:20])
        self.f_stance = ca.Function("stance", [z[0:40]], [ca.vertcat(ph2[2], ph2[4], ph2[5:9], ca.mtimes(J2, z[20:40]))])
        phq2, Jq2 = self.f_phi(q2)
        zf = ca.vertcat(z[0:20], q2)
        self.f_fixed = ca.Function("fixed", [zf], [ca.vertcat(ph2[0], ph2[1], ph2[3]) - ca.vertcat(phq2[0], phq2[1], phq2[3])])
        # z = [q_k, v_k, q_k+1, v_k+1, gamma_k]: the trapezoid in q with the projection (see above)
        zc = ca.vertcat(z[0:40], q2, z[40:60], c)
        self.f_colq = ca.Function("colq", [zc], [q2 - z[0:20] - self.h / 2 * (z[20:40] + z[40:60]) - ca.mtimes(Jq2.T, c)])
        self.f_posture = ca.Function("posture", [z[0:20]], [self.f_out(z[0:20])[0:4]])
        # rigid impact, z = [q_N, v_N, v+, Lambda]: D (v+ - v_N) - J_L' Lambda, and J_L v+
        _, JLz = self.f_phiL(z[0:20])
        self.f_impact = ca.Function("impact", [ca.vertcat(z[0:60], c)],
                                    [ca.mtimes(self.f_D(z[0:20]), z[40:60] - z[20:40]) - ca.mtimes(JLz.T, c)])
        self.f_rest = ca.Function("rest", [z[0:40]], [ca.mtimes(JLz, z[20:40])])
        fq = self.f_feet(z[0:20])
        # swing toe and heel: heights in S; on stairs z_W, x_W per point
        self.f_swing = ca.Function("swing", [z[0:20]], [ca.vertcat(r.to_S(fq[0])[2], r.to_S(fq[1])[2])])
        self.f_swing_stairs = ca.Function("swing_stairs", [z[0:20]], [ca.vertcat(fq[0][2], fq[0][0], fq[1][2], fq[1][0])])
        B = ca.DM(r.B)
        S = ca.DM(r.mirror_matrix())

        px, pz = sp.step()
        T = sp.step_time
        doms = sp.domains
        self.D = {}
        for d in doms:
            self.D[d] = self._domain_vars("" if d == "A" else d)
        if len(doms) == 1:
            self.D["A"]["width"] = self._var("width", (1, 1), sp.step_width[0], sp.step_width[1])
        else:
            # Period two: w_A - w_B = 2 vy T (two steps move the feet, and so the pelvis, 2 vy T left).
            for d in doms:
                self.D[d]["width"] = self._var(("" if d == "A" else d) + "width", (1, 1), sp.step_width[0], sp.step_width[1])
            self._eq(self.D["A"]["width"] - self.D["B"]["width"] - 2 * sp.lateral * T, "lateral: w_A - w_B = 2 vy T")
        obj = 0
        for i, d in enumerate(doms):
            obj += self._domain(self.D[d], px, pz)
        # Relabeling: the post-impact state of one domain, seen from the new stance foot and
        # mirrored, is node 0 of the next (of itself when period one).
        for i, d in enumerate(doms):
            nxt = self.D[doms[(i + 1) % len(doms)]]
            cur = self.D[d]
            shift = ca.vertcat(cur["midL"][0], cur["midL"][1], cur["midL"][2], ca.DM.zeros(17))
            self._eq(nxt["Q"][0] - ca.mtimes(S, cur["Q"][N] - shift), "periodic q")
            self._eq(nxt["V"][0] - ca.mtimes(S, cur["vplus"]), "periodic v")
        A = self.D["A"]
        self.Q, self.V, self.A, self.U, self.L, self.Gm = A["Q"], A["V"], A["A"], A["U"], A["L"], A["Gm"]
        self.vplus, self.Lam, self.width = A["vplus"], A["Lambda"], A["width"]
        self.obj = obj / (T * len(doms))
        self.wv = ca.vertcat(*self.w)
        self.gv = ca.vertcat(*self.g)
        self.lbw, self.ubw = np.concatenate(self.lbw), np.concatenate(self.ubw)
        self.lbg, self.ubg = np.concatenate(self.lbg), np.concatenate(self.ubg)
        self.g_fun = ca.Function("g", [self.wv], [self.gv])

    # Weights of the objective (documented in docs/gait-optimization.md): integral of |u|^2 dt
    # (N^2 m^2 s), plus W_DU x the integral of |du/dt|^2 dt (torque rates, smoothing; s^2), plus
    # W_LAM x the node-to-node change of the stance forces squared (removes the trapezoid's
    # alternating multipliers), all divided by the gait's duration.
    W_DU = 1e-4
    W_LAM = 1e-3

    def _domain_vars(self, p):
        """Decision variables of one right-stance domain (names prefixed by `p`), with their bounds:
        the joint ranges with margins (`Robot.range_lo/hi`, the stance (right) knee STANCE_KNEE_MARGIN
        inside its extension stop), the pelvis height band, the stance toe torque band, the motor
        torque limits; joint speeds within the envelope's zero-torque speed."""
        r, sp, N = self.r, self.spec, self.N
        lo, hi = r.range_lo.copy(), r.range_hi.copy()
        knee_r = 6 + 7 + LEG_KNEE
        hi[knee_r] = min(hi[knee_r], r.stance_knee_hi)
        if sp.terrain["kind"] == "stairs":
            toe_l = 6 + LEG.index("toe")
            lo[toe_l], hi[toe_l] = lo[toe_l] + STAIRS_SWING_TOE_MARGIN, hi[toe_l] - STAIRS_SWING_TOE_MARGIN
        if sp.pelvis_slope == 0.0:
            lo[2], hi[2] = sp.pelvis
        # (stairs: the band is a constraint on q_z - slope q_x, in `_domain`)
        vmax = np.full(20, VELOCITY_LIMIT)
        vmax[r.motor_coord] = SPEED_FRACTION * r.no_load
        umax = ENVELOPE_FRACTION * r.torque_limit
        ulo = -umax.copy()
        umax[9], ulo[9] = sp.toe_torque, -sp.toe_torque   # right (stance) toe
        D = {k: [] for k in ("Q", "V", "A", "U", "L", "Gm")}
        for k in range(N + 1):
            D["Q"].append(self._var(p + "q%d" % k, (20, 1), lo, hi))
            D["V"].append(self._var(p + "v%d" % k, (20, 1), -vmax, vmax))
            D["A"].append(self._var(p + "a%d" % k, (20, 1), -200.0, 200.0))
            D["U"].append(self._var(p + "u%d" % k, (10, 1), ulo, umax))
            D["L"].append(self._var(p + "lam%d" % k, (9, 1), -5000.0, 5000.0))
            if k < N:
                D["Gm"].append(self._var(p + "gam%d" % k, (9, 1), -1.0, 1.0))
        D["vplus"] = self._var(p + "vplus", (20, 1), -3 * vmax, 3 * vmax)
        D["Lambda"] = self._var(p + "Lambda", (9, 1), -1000.0, 1000.0)
        D["prefix"] = p
        return D

    def _envelope(self, u, v):
        """|u_i| / f + 2 u_max,i |w_i| / w_max,i <= 2 u_max,i for each motor i (with |u_i| <= f u_max,i,
        the variable bound; f = ENVELOPE_FRACTION): f times DESIGN.md's speed-dependent limit,
        linear in (u, w), 40 inequalities."""
        r = self.r
        w = v[list(r.motor_coord)]
        c = ca.DM(2 * r.torque_limit / r.no_load * ENVELOPE_FRACTION)
        lim = ca.DM(2 * r.torque_limit * ENVELOPE_FRACTION)
        return ca.vertcat(lim - u - c * w, lim - u + c * w, lim + u - c * w, lim + u + c * w)

    def _domain(self, D, px, pz):
        """Constraints of one right-stance domain; returns its objective term (integral over the step)."""
        r, sp, N, h = self.r, self.spec, self.N, self.h
        mu = sp.mu
        Q, V, Acc, U, L, Gm = D["Q"], D["V"], D["A"], D["U"], D["L"], D["Gm"]
        # Node 0 is the relabeled post-impact state: its stance constraints follow from the landing,
        # impact and periodicity constraints. Imposing them again would be redundant, and inconsistent
        # at the mm level because the SDF's legs are not exact mirror images; so the stance foot is
        # pinned from node 1 on, and gamma_0 absorbs the difference.
        obj = 0
        cl_lo, cl_hi = sp.clearance
        for k in range(N + 1):
            q, v, a, u, lam = Q[k], V[k], Acc[k], U[k], L[k]
            self._stage(self.f_res, [q, v, a, u, lam], 0.0, 0.0, "dynamics")
            # Stance foot flat on the terrain, fixed where it is at node 0; springs rigid.
            if k > 0:
                self._stage(self.f_stance, [q, v], 0.0, 0.0, "stance foot height, springs; constraint velocity")
            if k > 1:
                self._stage(self.f_fixed, [q, Q[1]], 0.0, 0.0, "stance foot fixed")
            # Ground force on the stance foot (S frame): toe (x, y, z) + heel (y, z). Unilateral, with
            # the centre of pressure in the middle half of the foot line: toe and heel each carry at
            # least a quarter of the normal force (CoP = heel + F_toe / F_z x foot length).
            Fx, Fy, Fz = lam[0], lam[1] + lam[3], lam[2] + lam[4]
            self._con(ca.vertcat(lam[2] - 0.25 * Fz, lam[4] - 0.25 * Fz), 0.0, np.inf, "unilateral, CoP in the middle half")
            self._con(ca.vertcat(mu * Fz - Fx, mu * Fz + Fx, mu * Fz - Fy, mu * Fz + Fy), 0.0, np.inf, "friction")
            self._con(self._envelope(u, v), 0.0, np.inf, "motor torque-speed envelope")
            wk = 0.5 if k in (0, N) else 1.0
            obj += wk * h * ca.sumsqr(u)
            if k < N:
                # Trapezoidal collocation of a constrained system lets the multipliers alternate
                # from node to node; a small penalty on their differences removes that.
                obj += self.W_LAM * h * ca.sumsqr(L[k + 1][0:5] - lam[0:5])
                obj += self.W_DU * ca.sumsqr(U[k + 1] - u) / h
                q1, v1, a1 = Q[k + 1], V[k + 1], Acc[k + 1]
                self._stage(self.f_colq, [q, v, q1, v1, Gm[k]], 0.0, 0.0, "collocation q")
                self._eq(v1 - v - h / 2 * (a + a1), "collocation v")
            # Posture: torso within 0.1 rad of upright (of the slope's quarter lean on inclines),
            # hip yaws within 0.1 rad; minimum-torque gaits otherwise lean back and twist.
            lean = np.array([sp.alpha / 4, 0, 0, 0])
            self._stage(self.f_posture, [q], lean - 0.1, lean + 0.1, "posture")
            if sp.pelvis_slope != 0.0:
                # pelvis height above the stairs' pitch line under it (`Spec.pelvis_slope`)
                self._con(q[2] - sp.pelvis_slope * q[0], sp.pelvis[0], sp.pelvis[1], "pelvis above the pitch line")
            # Swing foot clearance (interior nodes).
            if 0 < k < N:
                s = k / N
                if sp.terrain["kind"] == "stairs" and self.envelope is not None:
                    # toe and heel above the template's swing curve less 0.02 m (z_W >= ze - 0.02; the
                    # template keeps 0.09 m over the edges, regenerate.STAIR_EDGE) and behind it
                    # (x_W <= xe + 0.03); tests/python/test_shipped_gaits.py checks >= 0.05 m over
                    # every edge along the whole foot line. Lift-off (`_lift_off_nodes`): while being
                    # behind the envelope keeps the foot over its start tread, the floor is that tread
                    # plus the flat-ground rule (cl_lo 4 s (1 - s)).
                    # Touch-down: at nodes N-2 and N-1 toe and heel at least edge_clearance above the
                    # landing tread's edge height, and at N-1 the heel past that edge (instead of
                    # behind the envelope): the foot crosses the edge between N-2 and N-1 and comes
                    # down onto its tread in the last interval.
                    xe, ze = self.envelope(s)
                    zlo = ze - 0.02
                    xhi, heel_lo = xe + STAIRS_BEHIND, -np.inf
                    if k in self._lift_off_nodes():
                        zlo = -sp.terrain["rise"] + cl_lo * 4 * s * (1 - s)
                    if k >= N - 2:
                        zlo = max(zlo, sp.terrain["rise"] + sp.edge_clearance)
                    if k == N - 1:
                        xhi, heel_lo = np.inf, sp.terrain["run"] / 2 + STAIRS_LANDING_MARGIN
                    self._stage(self.f_swing_stairs, [q], [zlo, -np.inf, zlo, heel_lo], [np.inf, xhi, np.inf, xhi],
                                "swing clearance (stairs envelope), behind the envelope")
                else:
                    # toe and heel above cl_lo 4 s (1 - s) (cl_lo at mid-swing) and below cl_hi
                    c = cl_lo * 4 * s * (1 - s)
                    self._stage(self.f_swing, [q], c, cl_hi, "swing clearance band")
        # Gauge: stance foot-line midpoint at the origin, foot along x (from node 1 on, see above).
        _, _, toeR1, heelR1 = self.f_feet(Q[1])
        midR1 = (toeR1 + heelR1) / 2
        self._eq(ca.vertcat(midR1[0], midR1[1], toeR1[1] - heelR1[1]), "gauge")
        # Landing: left foot-line midpoint at (px, width, pz), flat on the terrain, along x.
        qN, vN = Q[N], V[N]
        toeL, heelL, toeR, heelR = self.f_feet(qN)
        midL = (toeL + heelL) / 2
        D["midL"] = midL
        self._eq(ca.vertcat(midL[0] - px, midL[1] - D["width"], midL[2] - pz, toeL[1] - heelL[1]), "landing point")
        tS, hS = r.to_S(toeL), r.to_S(heelL)
        self._eq(ca.vertcat(tS[2] - hS[2]), "landing foot flat")
        # Rigid impact (left contact + springs), and the impulse is unilateral.
        self._stage(self.f_impact, [qN, vN, D["vplus"], D["Lambda"]], 0.0, 0.0, "impact")
        self._stage(self.f_rest, [qN, D["vplus"]], 0.0, 0.0, "impact: new contact at rest")
        self._con(ca.vertcat(D["Lambda"][2], D["Lambda"][4]), 0.0, np.inf, "impact unilateral")
        # The impulse obeys the friction cone too: without it a periodic gait can take from the
        # impacts the tangential momentum the stance friction cannot give (a 22 deg slope at mu 0.35).
        Ix, Iy, Iz = D["Lambda"][0], D["Lambda"][1] + D["Lambda"][3], D["Lambda"][2] + D["Lambda"][4]
        self._con(ca.vertcat(mu * Iz - Ix, mu * Iz + Ix, mu * Iz - Iy, mu * Iz + Iy), 0.0, np.inf, "impact friction")
        vt, vh = self.f_vfeetR(qN, D["vplus"])
        self._con(ca.vertcat(vt[2], vh[2]), 0.0, np.inf, "old stance foot lifts")
        obj += W_WIDTH * (D["width"] - WIDTH_NOMINAL) ** 2 * sp.step_time
        return obj

    def _lift_off_nodes(self):
        """Stairs: the interior nodes 1, 2, ... up to the first at which "behind the envelope"
        (toe x_W <= xe + 0.03) no longer keeps the swing foot entirely over its start tread
        [-3 run / 2, -run / 2] (the stance foot's tread centre at x = 0), i.e. while xe + 0.03 <= -run / 2.

        There no stair edge is under the foot, and the floor of the template curve (less 0.02 m) is
        not needed for the edge clearance. The template curve (`mtc gait template`, lift weight 1 at
        its first Bezier point) rises straight after the impact: on 0.20 x 0.25 stairs at T = 0.5 s
        its floor at node 1 is 0.09 m above the start tread 31 ms after the impact (about 190 m/s^2
        from rest; the hardware stairs: 99 m/s^2 at T = 0.5 s, which solved, 122 and 154 m/s^2 at
        T = 0.45 and 0.4 s, which did not)."""
        if getattr(self, "_lift_off", None) is None:
            run, N = self.spec.terrain["run"], self.N
            nodes = []
            for k in range(1, N):
                xe, _ = self.envelope(k / N)
                if xe + STAIRS_BEHIND > -0.5 * run:
                    break
                nodes.append(k)
            self._lift_off = nodes
        return self._lift_off

    def _rest(self):
        """The constraints outside the stage blocks: [(expression, first index)]."""
        inblock = np.zeros(self._ng, bool)
        for _, a, b, _ in self.blocks:
            inblock[a:b] = True
        return [(g, a) for g, (_, a, b) in zip(self.g, self.gtags) if not inblock[a]]

    @staticmethod
    def _sel(n, m, rows, cols):
        return ca.DM(ca.Sparsity.triplet(n, m, list(rows), list(cols)), 1.0)

    def jac_g(self):
        """Constraint Jacobian (ng x nw), assembled like `hess_lag` from the stages' SX Jacobians."""
        nw, ng = self._nw, self._ng
        rest = self._rest()
        grest = ca.vertcat(*[g for g, _ in rest])
        rows = [a + i for g, a in rest for i in range(g.numel())]
        J = ca.mtimes(self._sel(ng, len(rows), rows, range(len(rows))), ca.jacobian(grest, self.wv))
        for idx, a, b, (fj, _) in self.blocks:
            n = len(idx)
            J = J + ca.mtimes([self._sel(ng, b - a, range(a, b), range(b - a)), fj(self.wv[idx]),
                               self._sel(n, nw, range(n), idx)])
        return ca.Function("nlp_jac_g", [self.wv, ca.MX.sym("p", 0)], [self.gv, J], ["x", "p"], ["g", "jac_g_x"])

    def hess_lag(self):
        """Exact Hessian of the Lagrangian (upper triangle, nw x nw), assembled per stage: each stage's
        Hessian (one SX Function per stage Function, e.g. the dynamics residual of a node's 79
        variables) is evaluated with that stage's multipliers and added at its variables' indices;
        CasADi's own AD does the objective and the remaining (linear or one-off) constraints."""
        nw, ng = self._nw, self._ng
        lam_f, lam_g, p = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng), ca.MX.sym("p", 0)
        rest = self._rest()
        L = lam_f * self.obj + sum(ca.dot(lam_g[a:a + g.numel()], g) for g, a in rest)
        H = ca.triu(ca.hessian(L, self.wv)[0])
        for idx, a, b, (_, fh) in self.blocks:
            P = self._sel(len(idx), nw, range(len(idx)), idx)
            # full block Hessian, upper triangle taken after the scatter (idx need not increase)
            H = H + ca.triu(ca.mtimes([P.T, fh(self.wv[idx], lam_g[a:b]), P]))
        return ca.Function("nlp_hess_l", [self.wv, p, lam_f, lam_g], [ca.triu(H)],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])

    # ---- layout -----------------------------------------------------------------------------
    def unpack(self, x):
        """The solution per domain: a dict of arrays for domain A (q, v, a, u: one column per node,
        lam, gamma, vplus, Lambda, width), with domain B's the same under "B" (period two)."""
        x = np.asarray(x).ravel()
        out = {}
        for name, shape, a, b in self.names:
            out[name] = x[a:b].reshape(shape, order="F")
        N = self.N

        def dom(p):
            st = lambda k_, n: np.hstack([out["%s%s%d" % (p, k_, k)] for k in range(n)])
            return {"q": st("q", N + 1), "v": st("v", N + 1), "a": st("a", N + 1), "u": st("u", N + 1),
                    "lam": st("lam", N + 1), "gamma": st("gam", N), "vplus": out[p + "vplus"].ravel(),
                    "Lambda": out[p + "Lambda"].ravel(), "width": float(out[p + "width"][0, 0])}
        sol = dom("")
        if "B" in self.spec.domains:
            sol["B"] = dom("B")
        return sol

    def pack(self, d):
        """Inverse of `unpack`; a period-two problem takes domain B from d["B"] (default: d itself)."""
        x = np.zeros(self._nw)
        keys = {"q": "q", "v": "v", "a": "a", "u": "u", "lam": "lam", "gam": "gamma"}
        for name, shape, a, b in self.names:
            src = d
            if name.startswith("B"):
                src, name = d.get("B", d), name[1:]
            if name in ("vplus", "Lambda", "width"):
                val = src[name]
            else:
                p = name.rstrip("0123456789")
                k = int(name[len(p):])
                val = src[keys[p]][:, k]
            x[a:b] = np.asarray(val, float).ravel(order="F")
        return x

    def violation(self, x):
        """Max violation of every constraint and bound at x (unscaled), and the worst tag."""
        g = np.asarray(self.g_fun(x)).ravel()
        vg = np.maximum(self.lbg - g, 0) + np.maximum(g - self.ubg, 0)
        x = np.asarray(x).ravel()
        vb = np.maximum(self.lbw - x, 0) + np.maximum(x - self.ubw, 0)
        i = int(np.argmax(vg)) if vg.size else 0
        tag = next((t for t, a, b in self.gtags if a <= i < b), "?")
        return max(vg.max(initial=0), vb.max(initial=0)), tag

    def solve(self, x0, log=None):
        sp = self.spec
        nlp = {"x": self.wv, "f": self.obj, "g": self.gv}
        opts = {"ipopt.max_iter": sp.max_iter, "ipopt.tol": sp.tol, "ipopt.constr_viol_tol": 1e-7,
                "ipopt.print_level": 5, "ipopt.print_frequency_iter": 1, "ipopt.linear_solver": "mumps",
                "ipopt.mu_strategy": "adaptive", "ipopt.nlp_scaling_method": "gradient-based",
                "print_time": False}
        if self.spec.hessian != "exact":
            opts["ipopt.hessian_approximation"] = "limited-memory"
        else:
            opts["hess_lag"] = self.hess_lag()
        opts["jac_g"] = self.jac_g()
        solver = ca.nlpsol("gait", "ipopt", nlp, opts)
        res = solver(x0=x0, lbx=self.lbw, ubx=self.ubw, lbg=self.lbg, ubg=self.ubg)
        stats = solver.stats()
        return np.asarray(res["x"]).ravel(), float(res["f"]), stats
