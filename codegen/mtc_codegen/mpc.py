"""Stance-ankle MPC codegen (paper section "Model Predictive Control using Quadratic Programming").

- The formulation of the problem data of one tick as a CasADi Function (`Problem.data_function`,
  per gait of a terrain). The runtime computes the same data in Rust (`mtc::mpc`, runtime/mpc/)
  from the orbit table and settings that `mtc_codegen.terrain` writes into each terrain's
  registry (`generated/<terrain>/terrain.rs`); tests compare the two. No per-terrain C.
- generated/mpc/`mtc_mpc_ref.c/.h` (once, `generate_global`): CasADi `nlpsol` sqpmethod + qrqp
  (the paper's configuration) over the same problem, parametrized by the tick's problem data
  (so one solver serves all terrains), `mtc_mpc_ref(x0, p, lbx, ubx, lbg, ubg, lam_x0, lam_g0)
  -> (x, f, g, lam_x, lam_g, lam_p)`: the `reference` solver, compiled into mtc-tools.
- generated/mpc/`mtc_mpc_ref_consts.c/.h`: `[N, length of the NLP parameter vector]`;
  generated/mpc/`mpc_sizes.rs`: `N` for the core (its fixed-size MPC buffers).

## The QP (eqs. newALIP, x_error, QP)

State x = [theta_c, L], input u = tau (stance ankle torque, N m). Runtime parameters, NP = 11:

    p = [theta_c0, L0, t_imp, u_min, u_max, M00, M01, M10, M11, c0, c1]

t_imp is the time to the next impact (s), clamped to [t_imp_min, T] (T = step time; negative or
NaN inputs are rejected by the runtime before any call). (M, c) is the affine impact map
x+ = M x- + c (the paper's linearized map, eqs. thetacPlusImpact/LAplusImpact, whose constants are in
mpc_consts, or any other affine map the runtime chooses, e.g. eq. LAplus linearized at a point).

Horizon: one step (duration T) of N intervals, with the impact on a node:

    k_imp = clamp(round(N t_imp / T), 1, N)
    intervals k <  k_imp: dt1 = t_imp / k_imp            (rest of the current step, t_now = T - t_imp)
    intervals k >= k_imp: dt2 = (T - t_imp) / (N - k_imp) (start of the next step, from its t = 0)

Node k <= k_imp has step time t_now + k dt1 (node k_imp is the pre-impact state, t = T); node
k > k_imp has next-step time (k - k_imp) dt2. x_des(node) = orbit(theta_c, L at that time) (linear
interpolation of the gait's nominal orbit); x_imp_des = the orbit's impact.plus state. r_c of
interval k is the orbit's r_c at the interval midpoint (the orbit is resampled on a uniform
grid of NGRID = 201 points, linear interpolation); A_k, b_k its exact ZOH (alip.py).

Decision vector (multiple shooting), nz = 2(N+1) + 2 + N:

    z = [x_0, ..., x_N, x_imp, u_0, ..., u_{N-1}]

    min  sum_{k=0}^{N-1} H u_k^2 + sum_{k=1}^{N} x'_k^T Q x'_k + x'_imp^T Q_imp x'_imp   (eq. QP)
    s.t. x_0 = [theta_c0, L0]
         x_{k+1} = A_k xs_k + b_k u_k,  xs_k = x_imp if k == k_imp else x_k
         x_imp = M x_{k_imp} + c
         u_min <= u_k <= u_max

with x' = x - x_des, x'_imp = x_imp - x_imp_des (eq. x_error). When k_imp = N the impact state is
only penalized (no interval follows it). Q_imp > Q: the state just after impact weighs most.
"""
import math
from pathlib import Path

import casadi as ca
import yaml

from . import banner as bn
from .alip import zoh
from .impact import linearized

NP = 11
NGRID = 201  # uniform resampling of the orbit for the generated lookup
GENERATOR = "mtc_codegen.mpc"
HERE = Path(__file__).resolve().parent
CONFIG = HERE.parent / "mpc.yaml"
SOURCES = [HERE / "mpc.py", HERE / "alip.py", HERE / "impact.py"]


def config(terrain):
    cfg = yaml.safe_load(CONFIG.read_text())
    c = dict(cfg["default"])
    c.update(cfg.get(terrain) or {})
    return c


def orbit_of(lib, gi=0):
    """The nominal orbit and step time of gait `gi` of the library."""
    g = lib["gaits"][gi]
    if g.get("orbit") is None:
        raise ValueError("gaits[%d].orbit: missing (the MPC needs the nominal orbit)" % gi)
    return g["orbit"], float(g["step_time"])


def orbit_grid(o, T):
    """The orbit resampled on NGRID uniform times over [0, T] (numpy linear interpolation of the
    file's samples): (times, rows [r_c, theta_c, L]). The runtime's stage data (mtc::mpc) looks
    it up by phase; `Problem` builds the same lookup as a CasADi interpolant."""
    import numpy as np
    t = [float(v) for v in o["t"]]
    if abs(t[0]) > 1e-9 or abs(t[-1] - T) > 1e-6:
        raise ValueError("orbit.t: must run from 0 to step_time %g" % T)
    tg = np.linspace(0.0, T, NGRID)
    cols = [np.interp(tg, t, [float(v) for v in o[key]]) for key in ("r_c", "theta_c", "L")]
    return tg, np.vstack(cols).T


class Problem:
    """The CasADi expressions of the QP data of one gait of a terrain (gait `gi`, default the
    first): the formulation the runtime's Rust stage data (`mtc::mpc`) is tested against."""

    def __init__(self, lib, cfg, ident, gi=0):
        o, T = orbit_of(lib, gi)
        self.o, self.T, self.cfg, self.ident = o, T, cfg, ident
        N = self.N = int(cfg["N"])
        m, g = float(o["mass"]), float(o["g"])
        self.m, self.g = m, g
        # The orbit resampled on a uniform grid (NGRID points) so the lookup is O(1) ('exact'
        # mode); one interpolant with three outputs [r_c, theta_c, L] shares the lookup.
        tg, rows = orbit_grid(o, T)
        vals = rows.ravel()
        self.tg, self.orbit_table = tg, vals
        orb = ca.interpolant(ident + "_orbit", "linear", [tg.tolist()], vals.tolist(), {"lookup_mode": ["exact"]})
        ir = lambda tt: orb(tt)[0]
        p = self.p = ca.SX.sym("p", NP)
        tim = ca.fmin(ca.fmax(p[2], float(cfg["t_imp_min"])), T)
        kimp = ca.fmin(ca.fmax(ca.floor(N * tim / T + 0.5), 1), N)
        dt1 = tim / kimp
        dt2 = (T - tim) / ca.fmax(N - kimp, 1)
        tnow = T - tim
        clampT = lambda x: ca.fmin(ca.fmax(x, 0.0), T)
        A, b, dts, rcs, xd, sel = [], [], [], [], [], []
        for k in range(N):
            pre = k < kimp
            dt = ca.if_else(pre, dt1, dt2)
            tm = ca.if_else(pre, tnow + (k + 0.5) * dt1, (k - kimp + 0.5) * dt2)
            r = ir(clampT(tm))
            Ak, bk = zoh(r, dt, m, g, lib=ca)
            A.append(ca.horzcat(ca.vertcat(Ak[0][0], Ak[1][0]), ca.vertcat(Ak[0][1], Ak[1][1])))
            b.append(ca.vertcat(bk[0], bk[1]))
            dts.append(dt)
            rcs.append(r)
        for k in range(N + 1):
            tk = ca.if_else(k <= kimp, clampT(tnow + k * dt1), clampT((k - kimp) * dt2))
            v = orb(tk)
            xd.append(ca.vertcat(v[1], v[2]))
            sel.append(k == kimp)
        self.A, self.b, self.xd, self.sel = A, b, xd, sel
        self.dt, self.rc, self.kimp = dts, rcs, kimp
        pl = o["impact"]["plus"]
        self.ximp_des = ca.DM([pl["theta_c"], pl["L"]])
        self.Q = ca.diag(ca.DM(cfg["Q"]))
        self.Qimp = ca.diag(ca.DM(cfg["Q_imp"]))
        self.H = float(cfg["H"])
        self.M = ca.reshape(p[5:9], 2, 2).T  # p[5:9] row-major
        self.c = p[9:11]

    def data_function(self):
        N = self.N
        name = "mtc_%s_mpc_data" % self.ident
        return ca.Function(
            name, [self.p],
            [ca.horzcat(*self.A), ca.horzcat(*self.b), ca.horzcat(*self.xd), self.ximp_des,
             self.kimp, ca.vertcat(*self.dt), ca.vertcat(*self.rc), ca.vertcat(*self.sel)],
            ["p"], ["A", "b", "x_des", "x_imp_des", "k_imp", "dt", "r_c", "sel"])

    @staticmethod
    def nlp_of(N):
        """The reference NLP (it is the QP) over z = [x_0..x_N, u_0..u_{N-1}], with
        x_imp = M x_{k_imp} + c eliminated (keeps the KKT system banded for qrqp; the same QP as
        the one over [x_0..x_N, x_imp, u] with the impact equality, see the module doc).

        Its parameter vector is the tick's problem data (output of the data function), so the
        reference and the default solver solve the identical problem:
        pd = [x_init (2), A (2x2N, column-major), b (2N), x_des (2(N+1)), x_imp_des (2),
              sel (N+1, 1 at k_imp), M (4, row-major), c (2), diag Q (2), diag Q_imp (2), H (1)].
        Nothing in it is terrain-specific, so one reference solver serves every terrain with
        the same N (generated once into generated/mpc/).
        """
        X = ca.SX.sym("X", 2, N + 1)
        U = ca.SX.sym("U", N)
        z = ca.vertcat(ca.vec(X), U)
        pd = ca.SX.sym("pd", npd(N))
        o = 0
        x_init = pd[o:o + 2]; o += 2
        A = ca.reshape(pd[o:o + 4 * N], 2, 2 * N); o += 4 * N
        b = ca.reshape(pd[o:o + 2 * N], 2, N); o += 2 * N
        xd = ca.reshape(pd[o:o + 2 * (N + 1)], 2, N + 1); o += 2 * (N + 1)
        xid = pd[o:o + 2]; o += 2
        sel = pd[o:o + N + 1]; o += N + 1
        M = ca.reshape(pd[o:o + 4], 2, 2).T; o += 4
        c = pd[o:o + 2]; o += 2
        Q = ca.diag(pd[o:o + 2]); o += 2
        Qimp = ca.diag(pd[o:o + 2]); o += 2
        H = pd[o]; o += 1
        assert o == npd(N)
        f = 0
        for k in range(N):
            f += H * U[k] ** 2
        for k in range(1, N + 1):
            e = X[:, k] - xd[:, k]
            f += ca.mtimes([e.T, Q, e])
            ei = ca.mtimes(M, X[:, k]) + c - xid  # x_imp - x_imp_des if k == k_imp
            f += sel[k] * ca.mtimes([ei.T, Qimp, ei])
        g = [X[:, 0] - x_init]
        for k in range(N):
            # xs_k = x_imp = M x_k + c at k == k_imp, else x_k (banded: x_imp eliminated)
            xs = X[:, k] + sel[k] * (ca.mtimes(M, X[:, k]) + c - X[:, k])
            g.append(X[:, k + 1] - (ca.mtimes(A[:, 2 * k:2 * k + 2], xs) + b[:, k] * U[k]))
        return {"x": z, "p": pd, "f": f, "g": ca.vertcat(*g)}

    @staticmethod
    def reference_solver(N):
        opts = {
            "qpsol": "qrqp",
            "qpsol_options": {"print_iter": False, "print_header": False, "print_info": False,
                              "error_on_fail": False},
            "print_time": False,
            "print_header": False,
            "print_iteration": False,
            "print_status": False,
            "error_on_fail": False,
            "tol_pr": 1e-10,
            "tol_du": 1e-10,
            "max_iter": 20,
        }
        return ca.nlpsol("mtc_mpc_ref", "sqpmethod", Problem.nlp_of(N), opts)


def npd(N):
    """Length of the reference NLP's parameter vector (see Problem.nlp)."""
    return 2 + 4 * N + 2 * N + 2 * (N + 1) + 2 + (N + 1) + 4 + 2 + 5


def impact_constants(o):
    imp = o["impact"]
    M, c = linearized(imp["minus"], imp["plus"], imp["p_st_sw"], float(o["mass"]))
    return M, c


def _fmt(v):
    return repr(float(v))


def write_c(fn, out_dir, stem, header_banner):
    """CasADi codegen of `fn` into out_dir/stem.c and .h, with the banner prepended."""
    cg = ca.CodeGenerator(stem + ".c", {"with_header": True, "with_mem": False})
    cg.add(fn)
    tmp = out_dir / ".casadi_tmp"
    tmp.mkdir(exist_ok=True)
    cg.generate(str(tmp) + "/")
    for ext in ("c", "h"):
        text = (tmp / (stem + "." + ext)).read_text()
        (out_dir / (stem + "." + ext)).write_text(header_banner("/*", " */") + text)
        (tmp / (stem + "." + ext)).unlink()
    tmp.rmdir()


def generate_global(root, out_dir):
    """generated/mpc/: the reference solver (sqpmethod + qrqp), shared by all terrains."""
    out = Path(out_dir) / "mpc"
    out.mkdir(parents=True, exist_ok=True)
    N = int(config("default")["N"])
    sha = bn.sha256_of([CONFIG] + SOURCES)
    ban = lambda a, b: "".join("%s %s%s\n" % (a, l[3:], b) for l in bn.banner(GENERATOR, sha).splitlines())
    write_c(Problem.reference_solver(N), out, "mtc_mpc_ref", ban)
    h = bn.banner(GENERATOR, sha) + "#ifndef MTC_MPC_REF_CONSTS_H\n#define MTC_MPC_REF_CONSTS_H\n"
    h += "/* [N, length of the NLP parameter vector] of mtc_mpc_ref */\nextern const double mtc_mpc_ref_consts[2];\n#endif\n"
    (out / "mtc_mpc_ref_consts.h").write_text(h)
    src = bn.banner(GENERATOR, sha) + '#include "mtc_mpc_ref_consts.h"\n'
    src += "const double mtc_mpc_ref_consts[2] = {%d, %d};\n" % (N, npd(N))
    (out / "mtc_mpc_ref_consts.c").write_text(src)
    rs = bn.banner(GENERATOR, sha)
    rs += "/// Intervals over the MPC horizon (codegen/mpc.yaml `N`): the size of the core's fixed MPC buffers;\n"
    rs += "/// every terrain and the reference solver use it.\n"
    rs += "pub const N: usize = %d;\n" % N
    (out / "mpc_sizes.rs").write_text(rs)
