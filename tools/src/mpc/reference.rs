//! The `reference` solver: the paper's configuration, CasADi `sqpmethod` + `qrqp`, as generated C
//! (`mtc_mpc_ref` in generated/mpc/, one for all terrains, compiled by `tools/build.rs`), over
//! the same [`QpData`] as the core's Riccati solver. Its NLP parameter is
//! the tick's problem data (layout in codegen/mtc_codegen/mpc.py `Problem.nlp`), so both solvers
//! solve the identical problem. The NLP's variables are `[x_0..x_N, u_0..u_{N−1}]` (x_imp
//! eliminated, `x_imp = M x_{k_imp} + c`). Buffers are allocated once; a solve allocates nothing.
use mtc::mpc::problem::{CasadiCall, QpData};
use mtc::mpc::Status;

/// Raw bindings to `generated/mpc/` (compiled by `tools/build.rs`).
#[allow(non_camel_case_types, non_snake_case, non_upper_case_globals, dead_code, clippy::all)]
pub mod ffi {
    include!(concat!(env!("OUT_DIR"), "/gen_mpc.rs"));
}

/// `[N, NLP parameter length]` the shared reference solver was generated for.
pub fn consts() -> &'static [f64] {
    // SAFETY: an immutable `static const double[]` defined in the generated mtc_mpc_ref_consts.c.
    unsafe { &*std::ptr::addr_of!(ffi::mtc_mpc_ref_consts) }
}

/// Serializes calls into the generated reference solvers (static solver memory in the C).
static REF_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Length of the NLP parameter vector for `n` intervals.
pub fn npd(n: usize) -> usize {
    2 + 4 * n + 2 * n + 2 * (n + 1) + 2 + (n + 1) + 4 + 2 + 5
}

/// Workspace and result of the reference solver.
pub struct Reference {
    n: usize,
    call: CasadiCall,
    z0: Vec<f64>,
    pd: Vec<f64>,
    lbx: Vec<f64>,
    ubx: Vec<f64>,
    lbg: Vec<f64>,
    ubg: Vec<f64>,
    lam_x0: Vec<f64>,
    lam_g0: Vec<f64>,
    z: Vec<f64>,
    f: [f64; 1],
    g: Vec<f64>,
    lam_x: Vec<f64>,
    lam_g: Vec<f64>,
    lam_p: Vec<f64>,
    /// Optimal torques (N m).
    pub tau: Vec<f64>,
    /// Predicted states `x_0..x_N`.
    pub x: Vec<[f64; 2]>,
    /// State just after impact.
    pub x_imp: [f64; 2],
}

impl Reference {
    /// Buffers for `n` intervals (allocates; call at set-up). Fails when the shared reference
    /// solver was generated for another N.
    pub fn new(n: usize) -> Result<Reference, String> {
        let rc = consts();
        if rc.len() != 2 || rc[0] as usize != n || rc[1] as usize != npd(n) {
            return Err(format!("the reference solver (generated/mpc) is for N = {}, the terrain has N = {n} (regenerate with `mtc gen`)", rc.first().copied().unwrap_or(f64::NAN)));
        }
        let nz = 2 * (n + 1) + n;
        let ng = 2 * n + 2;
        Ok(Reference {
            n,
            call: CasadiCall::new(ffi::mtc_mpc_ref, ffi::mtc_mpc_ref_work),
            z0: vec![0.0; nz],
            pd: vec![0.0; npd(n)],
            lbx: vec![f64::NEG_INFINITY; nz],
            ubx: vec![f64::INFINITY; nz],
            lbg: vec![0.0; ng],
            ubg: vec![0.0; ng],
            lam_x0: vec![0.0; nz],
            lam_g0: vec![0.0; ng],
            z: vec![0.0; nz],
            f: [0.0],
            g: vec![0.0; ng],
            lam_x: vec![0.0; nz],
            lam_g: vec![0.0; ng],
            lam_p: vec![0.0; npd(n)],
            tau: vec![0.0; n],
            x: vec![[0.0; 2]; n + 1],
            x_imp: [0.0; 2],
        })
    }

    fn zero(&mut self) {
        for t in self.tau.iter_mut() {
            *t = 0.0;
        }
    }

    /// Solves; `BadInput` (tau zeroed) when `qp` is not sized for this N or holds NaN/inf
    /// bounds or state, `Infeasible` (tau zeroed) for `u_min > u_max`; `NumericalError` when
    /// the solver fails or its result violates the constraints.
    pub fn solve(&mut self, qp: &QpData) -> Status {
        let n = self.n;
        if !(qp.sizes_ok(n) && qp.u_min.is_finite() && qp.u_max.is_finite() && qp.x0.iter().all(|v| v.is_finite())) {
            self.zero();
            return Status::BadInput;
        }
        if qp.u_min > qp.u_max {
            self.zero();
            return Status::Infeasible;
        }
        let mut o = 0;
        let mut put = |pd: &mut [f64], v: f64| {
            pd[o] = v;
            o += 1;
        };
        let pd = &mut self.pd;
        put(pd, qp.x0[0]);
        put(pd, qp.x0[1]);
        for a in &qp.a {
            // column-major 2x2 blocks
            put(pd, a[0][0]);
            put(pd, a[1][0]);
            put(pd, a[0][1]);
            put(pd, a[1][1]);
        }
        for b in &qp.b {
            put(pd, b[0]);
            put(pd, b[1]);
        }
        for x in &qp.x_des {
            put(pd, x[0]);
            put(pd, x[1]);
        }
        put(pd, qp.x_imp_des[0]);
        put(pd, qp.x_imp_des[1]);
        for k in 0..=n {
            put(pd, if k == qp.k_imp { 1.0 } else { 0.0 });
        }
        put(pd, qp.map.m[0][0]);
        put(pd, qp.map.m[0][1]);
        put(pd, qp.map.m[1][0]);
        put(pd, qp.map.m[1][1]);
        put(pd, qp.map.c[0]);
        put(pd, qp.map.c[1]);
        put(pd, qp.q[0]);
        put(pd, qp.q[1]);
        put(pd, qp.q_imp[0]);
        put(pd, qp.q_imp[1]);
        put(pd, qp.h);
        let iu = 2 * (n + 1);
        for k in 0..n {
            self.lbx[iu + k] = qp.u_min;
            self.ubx[iu + k] = qp.u_max;
        }
        for v in self.z0.iter_mut() {
            *v = 0.0;
        }
        let rc = {
            let ins: [&[f64]; 8] = [&self.z0, &self.pd, &self.lbx, &self.ubx, &self.lbg, &self.ubg, &self.lam_x0, &self.lam_g0];
            let mut outs: [&mut [f64]; 6] = [&mut self.z, &mut self.f, &mut self.g, &mut self.lam_x, &mut self.lam_g, &mut self.lam_p];
            // The generated sqpmethod keeps its solver struct in static memory (one slot,
            // CASADI_MAX_NUM_THREADS = 1): calls from several threads must not overlap.
            let _guard = REF_LOCK.lock().unwrap_or_else(|e| e.into_inner());
            self.call.call(&ins, &mut outs)
        };
        for k in 0..=n {
            self.x[k] = [self.z[2 * k], self.z[2 * k + 1]];
        }
        self.x_imp = qp.map.apply(self.x[qp.k_imp]);
        for k in 0..n {
            self.tau[k] = self.z[iu + k];
        }
        let gmax = self.g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let finite = self.z.iter().all(|v| v.is_finite());
        let scale = 1.0 + qp.x0[1].abs() + qp.u_max.abs().max(qp.u_min.abs());
        let in_bounds = self.tau.iter().all(|&t| t >= qp.u_min - 1e-9 * scale && t <= qp.u_max + 1e-9 * scale);
        if rc != 0 || !finite || gmax.is_nan() || gmax > 1e-6 * scale || !in_bounds {
            return Status::NumericalError;
        }
        Status::Optimal
    }
}
