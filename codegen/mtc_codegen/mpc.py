"""Stance-ankle MPC codegen (paper section "Model Predictive Control using Quadratic Programming").

Per terrain this writes into generated/<terrain>/ (all symbols prefixed `mtc_<ident>_mpc_`):

- `mtc_<ident>_mpc_data.c/.h`: `mtc_<ident>_mpc_data(p) -> (A, b, x_des, x_imp_des, k_imp, dt, r_c, sel)`,
  the problem data of one tick (used by both solvers through runtime/mpc/): plain C transcribed
  from the CasADi Function `Problem.data_function` (the formulation's reference; tests compare
  the compiled C against it), with the uniform-grid orbit lookup inline.
- generated/mpc/`mtc_mpc_ref.c/.h` (once, `generate_global`): CasADi `nlpsol` sqpmethod + qrqp
  (the paper's configuration) over the same problem, parametrized by the tick's problem data
  (so one solver serves all terrains), `mtc_mpc_ref(x0, p, lbx, ubx, lbg, ubg, lam_x0, lam_g0)
  -> (x, f, g, lam_x, lam_g, lam_p)`: the `reference` solver.
- `mpc_consts.c/.h`: sizes, weights, default bounds, step time, m, g, nominal impact states and the
  linearized impact map constants (`mtc_<ident>_mpc_consts`, layout in the header).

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


def orbit_of(lib):
    """The nominal orbit of the library's first gait (the one at the grid's first point)."""
    g = lib["gaits"][0]
    if g.get("orbit") is None:
        raise ValueError("gaits[0].orbit: missing (the MPC needs the nominal orbit)")
    return g["orbit"], float(g["step_time"])


class Problem:
    """The CasADi expressions of the QP data for one terrain (shared by both solvers)."""

    def __init__(self, lib, cfg, ident):
        o, T = orbit_of(lib)
        self.o, self.T, self.cfg, self.ident = o, T, cfg, ident
        N = self.N = int(cfg["N"])
        m, g = float(o["mass"]), float(o["g"])
        self.m, self.g = m, g
        t = [float(v) for v in o["t"]]
        if abs(t[0]) > 1e-9 or abs(t[-1] - T) > 1e-6:
            raise ValueError("gaits[0].orbit.t: must run from 0 to step_time %g" % T)
        # The orbit resampled on a uniform grid (NGRID points, numpy linear interpolation of the
        # file's samples) so the generated lookup is O(1) ('exact' mode); one interpolant with
        # three outputs [r_c, theta_c, L] shares the lookup.
        import numpy as np
        tg = np.linspace(0.0, T, NGRID)
        cols = [np.interp(tg, t, [float(v) for v in o[key]]) for key in ("r_c", "theta_c", "L")]
        vals = np.vstack(cols).T.ravel()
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


def consts_files(prob, ident, sha):
    cfg, o = prob.cfg, prob.o
    M, c = impact_constants(o)
    imp = o["impact"]
    mi, pl = imp["minus"], imp["plus"]
    vals = [
        ("N", prob.N), ("NP", NP), ("T", prob.T), ("m", prob.m), ("g", prob.g),
        ("Q0", cfg["Q"][0]), ("Q1", cfg["Q"][1]), ("Qimp0", cfg["Q_imp"][0]), ("Qimp1", cfg["Q_imp"][1]),
        ("H", cfg["H"]), ("u_min", cfg["u_min"]), ("u_max", cfg["u_max"]), ("t_imp_min", cfg["t_imp_min"]),
        ("M00", M[0][0]), ("M01", M[0][1]), ("M10", M[1][0]), ("M11", M[1][1]), ("c0", c[0]), ("c1", c[1]),
        ("minus_theta_c", mi["theta_c"]), ("minus_L", mi["L"]), ("minus_r_c", mi["r_c"]),
        ("minus_rdot_c", mi["rdot_c"]), ("minus_thetadot_c", mi["thetadot_c"]),
        ("plus_theta_c", pl["theta_c"]), ("plus_L", pl["L"]), ("plus_r_c", pl["r_c"]),
        ("plus_rdot_c", pl["rdot_c"]), ("plus_thetadot_c", pl["thetadot_c"]),
        ("P_x", imp["p_st_sw"][0]), ("P_z", imp["p_st_sw"][1]),
    ]
    pre = "mtc_%s_mpc_" % ident
    n = len(vals)
    h = bn.banner(GENERATOR, sha) + "#ifndef %sCONSTS_H\n#define %sCONSTS_H\n" % (pre.upper(), pre.upper())
    h += "/* Constants of the %s MPC; index: name. Units SI (s, kg, m/s^2, rad, N m s, N m). */\n" % ident
    for i, (k, v) in enumerate(vals):
        h += "#define %sC_%s %d\n" % (pre.upper(), k.upper(), i)
    h += "#define %sNCONSTS %d\n" % (pre.upper(), n)
    h += "extern const double %sconsts[%d];\n#endif\n" % (pre, n)
    src = bn.banner(GENERATOR, sha) + '#include "mpc_consts.h"\n'
    src += "const double %sconsts[%d] = {\n" % (pre, n)
    for k, v in vals:
        src += "  %s, /* %s */\n" % (_fmt(v), k)
    src += "};\n"
    return h, src


def data_c(prob, sha):
    """The data function as plain C, a line-by-line transcription of `Problem.data_function`
    (same formulas, same operation order; tests compare the two). CasADi's generated version
    of the same Function spends most of its time in the generic n-D interpolation routine; this
    one does the uniform-grid lookup inline (about 4x faster)."""
    ident, N, T, m, g = prob.ident, prob.N, prob.T, prob.m, prob.g
    name = "mtc_%s_mpc_data" % ident
    cfg = prob.cfg
    r = lambda v: repr(float(v))
    ng = len(prob.tg)
    h = bn.banner(GENERATOR, sha)
    h += "#ifndef %s_H\n#define %s_H\n" % (name.upper(), name.upper())
    h += "/* %s(p[11]) -> (A[2x%d], b[2x%d], x_des[2x%d], x_imp_des[2], k_imp, dt[%d], r_c[%d], sel[%d]),\n" % (name, 2 * N, N, N + 1, N, N, N + 1)
    h += " * dense, column-major; CasADi calling convention (arg, res, iw, w, mem), returns 0 on success,\n"
    h += " * 1 on non-finite parameters. Formulation: codegen/mtc_codegen/mpc.py, docs/mpc.md. */\n"
    h += "int %s(const double** arg, double** res, long long* iw, double* w, int mem);\n" % name
    h += "int %s_work(long long* sz_arg, long long* sz_res, long long* sz_iw, long long* sz_w);\n" % name
    h += "#endif\n"
    c = bn.banner(GENERATOR, sha)
    c += "#include <math.h>\n#include \"%s.h\"\n\n" % name
    c += "/* nominal orbit on a uniform grid: t, then rows [r_c, theta_c, L] */\n"
    c += "static const double GRID[%d] = {\n" % ng
    c += "".join("  %s,\n" % r(v) for v in prob.tg) + "};\n"
    c += "static const double ORBIT[%d] = {\n" % (3 * ng)
    vals = list(prob.orbit_table)
    c += "".join("  %s, %s, %s,\n" % (r(vals[3 * i]), r(vals[3 * i + 1]), r(vals[3 * i + 2])) for i in range(ng)) + "};\n\n"
    c += """static void orbit(double t, double* v) {
  /* linear interpolation, index by exact lookup on the uniform grid (CasADi 'exact' mode) */
  long i = (long)floor((t - GRID[0]) / (GRID[1] - GRID[0]));
  if (i < 0) i = 0;
  if (i > %(ng2)d) i = %(ng2)d;
  double w1 = (t - GRID[i]) / (GRID[i + 1] - GRID[i]);
  double w0 = 1.0 - w1;
  for (int j = 0; j < 3; ++j) v[j] = w0 * ORBIT[3 * i + j] + w1 * ORBIT[3 * (i + 1) + j];
}

static double clampT(double x) { return fmin(fmax(x, 0.0), %(T)s); }

int %(name)s_work(long long* sz_arg, long long* sz_res, long long* sz_iw, long long* sz_w) {
  if (sz_arg) *sz_arg = 1;
  if (sz_res) *sz_res = 8;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int %(name)s(const double** arg, double** res, long long* iw, double* w, int mem) {
  (void)iw; (void)w; (void)mem;
  const double* p = arg[0];
  for (int i = 0; i < 11; ++i) if (!isfinite(p[i])) return 1;
  const double T = %(T)s, m = %(m)s, g = %(g)s;
  double tim = fmin(fmax(p[2], %(tmin)s), T);
  double kimp = fmin(fmax(floor(%(N)d * tim / T + 0.5), 1.0), %(N)d);
  double dt1 = tim / kimp;
  double dt2 = (T - tim) / fmax(%(N)d - kimp, 1.0);
  double tnow = T - tim;
  double v[3];
  for (int k = 0; k < %(N)d; ++k) {
    int pre = k < kimp;
    double dt = pre ? dt1 : dt2;
    double tm = pre ? tnow + (k + 0.5) * dt1 : (k - kimp + 0.5) * dt2;
    orbit(clampT(tm), v);
    double r = v[0];
    /* exact ZOH of eq. newALIP with r_c frozen (alip.zoh) */
    double wn = sqrt(g / r);
    double e = exp(wn * dt);
    double ch = 0.5 * (e + 1.0 / e);
    double sh = 0.5 * (e - 1.0 / e);
    double mr2 = m * r * r;
    if (res[0]) {
      res[0][4 * k + 0] = ch;
      res[0][4 * k + 1] = sh / wn * m * g * r;
      res[0][4 * k + 2] = sh / wn / mr2;
      res[0][4 * k + 3] = ch;
    }
    if (res[1]) {
      res[1][2 * k + 0] = (ch - 1.0) / (wn * wn * mr2);
      res[1][2 * k + 1] = sh / wn;
    }
    if (res[5]) res[5][k] = dt;
    if (res[6]) res[6][k] = r;
  }
  for (int k = 0; k <= %(N)d; ++k) {
    double tk = k <= kimp ? clampT(tnow + k * dt1) : clampT((k - kimp) * dt2);
    orbit(tk, v);
    if (res[2]) {
      res[2][2 * k + 0] = v[1];
      res[2][2 * k + 1] = v[2];
    }
    if (res[7]) res[7][k] = k == kimp ? 1.0 : 0.0;
  }
  if (res[3]) {
    res[3][0] = %(xi0)s;
    res[3][1] = %(xi1)s;
  }
  if (res[4]) res[4][0] = kimp;
  return 0;
}
""" % {"ng2": ng - 2, "T": r(T), "m": r(m), "g": r(g), "name": name, "N": N, "tmin": r(cfg["t_imp_min"]),
       "xi0": r(prob.ximp_des[0]), "xi1": r(prob.ximp_des[1])}
    return h, c


def generate_terrain(gait_path, out_dir, terrain):
    import json
    gait_path, out_dir = Path(gait_path), Path(out_dir)
    lib = json.loads(gait_path.read_text())
    ident = terrain.replace("-", "_")
    sha = bn.sha256_of([gait_path, CONFIG] + SOURCES)
    cfg = config(terrain)
    prob = Problem(lib, cfg, ident)
    h, src = data_c(prob, sha)
    (out_dir / ("mtc_%s_mpc_data.h" % ident)).write_text(h)
    (out_dir / ("mtc_%s_mpc_data.c" % ident)).write_text(src)
    h, src = consts_files(prob, ident, sha)
    (out_dir / "mpc_consts.h").write_text(h)
    (out_dir / "mpc_consts.c").write_text(src)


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
