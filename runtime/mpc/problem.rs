//! Problem data of one MPC tick: terrain constants, runtime parameters, and the stage data
//! (A_k, b_k, x_des, k_imp, ...) evaluated by the generated `mtc_<ident>_mpc_data` C function.
//! The formulation is documented in codegen/mtc_codegen/mpc.py and docs/mpc.md.
use super::registry::{CasadiFn, Entry};
use super::Status;
use crate::impact::{Affine, Nominal};

/// Number of entries of `mtc_<ident>_mpc_consts`.
pub const NCONSTS: usize = 31;
/// Number of parameters of the generated data function.
pub const NP: usize = 11;

/// Terrain constants (from the generated `mtc_<ident>_mpc_consts`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Consts {
    /// Intervals over the horizon.
    pub n: usize,
    /// Step time T (s) = horizon length.
    pub t_step: f64,
    /// Total mass m (kg).
    pub m: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// diag Q on `[θ_c, L]` errors.
    pub q: [f64; 2],
    /// diag Q_imp on the state just after impact.
    pub q_imp: [f64; 2],
    /// Weight H on τ².
    pub h: f64,
    /// Default torque bounds (N m).
    pub u_min: f64,
    /// Default upper torque bound (N m).
    pub u_max: f64,
    /// Time to impact is clamped to `[t_imp_min, T]` (s).
    pub t_imp_min: f64,
    /// The linearized impact map (eqs. thetacPlusImpact, LAplusImpact) of this terrain's orbit.
    pub linearized: Affine,
    /// The nominal orbit at impact.
    pub nominal: Nominal,
}

impl Consts {
    /// Parses the generated constant table (layout: codegen/mtc_codegen/mpc.py `consts_files`).
    pub fn from_table(c: &[f64]) -> Result<Consts, String> {
        if c.len() != NCONSTS {
            return Err(format!("consts table has {} entries, expected {NCONSTS} (regenerate with `mtc gen`)", c.len()));
        }
        if !c.iter().all(|v| v.is_finite()) {
            return Err("consts table: NaN or infinite entry (regenerate with `mtc gen`)".into());
        }
        if c[1] != NP as f64 || c[0] < 1.0 || c[0].fract() != 0.0 {
            return Err("consts table: unexpected N or NP (regenerate with `mtc gen`)".into());
        }
        Ok(Consts {
            n: c[0] as usize,
            t_step: c[2],
            m: c[3],
            g: c[4],
            q: [c[5], c[6]],
            q_imp: [c[7], c[8]],
            h: c[9],
            u_min: c[10],
            u_max: c[11],
            t_imp_min: c[12],
            linearized: Affine { m: [[c[13], c[14]], [c[15], c[16]]], c: [c[17], c[18]] },
            nominal: Nominal {
                minus: [c[19], c[20], c[21], c[22], c[23]],
                plus: [c[24], c[25], c[26], c[27], c[28]],
                p_st_sw: [c[29], c[30]],
                m: c[3],
            },
        })
    }
}

/// What the runtime knows each tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Current θ_c (rad).
    pub theta_c: f64,
    /// Current L about the stance contact (N m s).
    pub l: f64,
    /// Time to the next impact (s), >= 0; clamped to `[t_imp_min, T]` inside.
    pub t_imp: f64,
    /// Torque bounds (N m), `u_min <= u_max`.
    pub u_min: f64,
    /// Upper torque bound (N m).
    pub u_max: f64,
    /// The impact map used inside the horizon, `x⁺ = M x⁻ + c`.
    pub map: Affine,
}

impl Params {
    /// The generated function's parameter vector (layout in codegen/mtc_codegen/mpc.py).
    pub fn vector(&self) -> [f64; NP] {
        let m = &self.map;
        [self.theta_c, self.l, self.t_imp, self.u_min, self.u_max, m.m[0][0], m.m[0][1], m.m[1][0], m.m[1][1], m.c[0], m.c[1]]
    }

    /// `BadInput` for NaN/inf anywhere or a negative time to impact, `Infeasible` for
    /// `u_min > u_max`, else `Optimal` (= fine).
    pub fn check(&self) -> Status {
        if !self.vector().iter().all(|v| v.is_finite()) || self.t_imp < 0.0 {
            return Status::BadInput;
        }
        if self.u_min > self.u_max {
            return Status::Infeasible;
        }
        Status::Optimal
    }
}

/// The QP of one tick (eq. QP), stage by stage. Sizes fixed at construction (N from Consts).
#[derive(Debug, Clone, PartialEq)]
pub struct QpData {
    /// Intervals.
    pub n: usize,
    /// Initial state `[θ_c, L]` (rad, N m s).
    pub x0: [f64; 2],
    /// `A_k` (row-major), k = 0..N-1.
    pub a: Vec<[[f64; 2]; 2]>,
    /// `b_k`, k = 0..N-1.
    pub b: Vec<[f64; 2]>,
    /// Interval lengths (s).
    pub dt: Vec<f64>,
    /// r_c per interval (m).
    pub r_c: Vec<f64>,
    /// Desired state per node, k = 0..N (from the nominal orbit).
    pub x_des: Vec<[f64; 2]>,
    /// Desired state just after impact.
    pub x_imp_des: [f64; 2],
    /// Node of the (pre-)impact state, 1..=N.
    pub k_imp: usize,
    /// Impact map `x_imp = M x_{k_imp} + c`.
    pub map: Affine,
    /// Torque bounds (N m).
    pub u_min: f64,
    /// Upper torque bound (N m).
    pub u_max: f64,
    /// diag Q on `[θ_c, L]` errors (1/rad², 1/(N m s)²).
    pub q: [f64; 2],
    /// diag Q_imp.
    pub q_imp: [f64; 2],
    /// Weight H on τ² (1/(N m)²).
    pub h: f64,
    /// Mass (kg) (for the record; A_k, b_k already contain it).
    pub m: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl QpData {
    /// Zeroed data sized for `c.n` intervals.
    pub fn new(c: &Consts) -> QpData {
        let n = c.n;
        QpData {
            n,
            x0: [0.0; 2],
            a: vec![[[0.0; 2]; 2]; n],
            b: vec![[0.0; 2]; n],
            dt: vec![0.0; n],
            r_c: vec![0.0; n],
            x_des: vec![[0.0; 2]; n + 1],
            x_imp_des: [0.0; 2],
            k_imp: n,
            map: c.linearized,
            u_min: c.u_min,
            u_max: c.u_max,
            q: c.q,
            q_imp: c.q_imp,
            h: c.h,
            m: c.m,
            g: c.g,
        }
    }

    /// True when every per-stage vector has the sizes of `n` intervals (`a`, `b`, `dt`, `r_c`:
    /// N; `x_des`: N + 1), `self.n == n` and `1 <= k_imp <= N`. The fields are public, so the
    /// solvers check this before indexing (a mismatch is `BadInput`, never a panic).
    pub fn sizes_ok(&self, n: usize) -> bool {
        self.buffers_ok(n) && (1..=n).contains(&self.k_imp)
    }

    /// The size part of [`QpData::sizes_ok`] (without `k_imp`).
    pub fn buffers_ok(&self, n: usize) -> bool {
        self.n == n
            && self.a.len() == n
            && self.b.len() == n
            && self.dt.len() == n
            && self.r_c.len() == n
            && self.x_des.len() == n + 1
    }
}

/// Buffers for calling a CasADi-generated function without allocating.
pub struct CasadiCall {
    f: CasadiFn,
    arg: Vec<*const f64>,
    res: Vec<*mut f64>,
    iw: Vec<i64>,
    w: Vec<f64>,
}

impl CasadiCall {
    /// Sizes the buffers from the function's work query (allocates; call at set-up).
    pub fn new(f: CasadiFn, work: super::registry::CasadiWork) -> CasadiCall {
        let (mut a, mut r, mut iw, mut w) = (0i64, 0i64, 0i64, 0i64);
        // SAFETY: the work query only writes the four integers.
        unsafe { work(&mut a, &mut r, &mut iw, &mut w) };
        CasadiCall {
            f,
            arg: vec![std::ptr::null(); a.max(1) as usize],
            res: vec![std::ptr::null_mut(); r.max(1) as usize],
            iw: vec![0; iw.max(1) as usize],
            w: vec![0.0; w.max(1) as usize],
        }
    }

    /// Calls the function; `inputs`/`outputs` are dense buffers of the generated sizes.
    /// Returns the function's return code (0 = success).
    pub fn call(&mut self, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> i32 {
        if inputs.len() > self.arg.len() || outputs.len() > self.res.len() {
            return -1;
        }
        for (slot, x) in self.arg.iter_mut().zip(inputs.iter()) {
            *slot = x.as_ptr();
        }
        for (slot, y) in self.res.iter_mut().zip(outputs.iter_mut()) {
            *slot = y.as_mut_ptr();
        }
        // SAFETY: buffers sized by the function's own work query; inputs/outputs have the
        // function's dense sizes (checked by the callers' constructors).
        unsafe { (self.f)(self.arg.as_mut_ptr(), self.res.as_mut_ptr(), self.iw.as_mut_ptr(), self.w.as_mut_ptr(), 0) }
    }
}

/// Evaluates `mtc_<ident>_mpc_data` into a [`QpData`] without allocating.
pub struct DataEval {
    call: CasadiCall,
    a: Vec<f64>,
    b: Vec<f64>,
    xd: Vec<f64>,
    xid: [f64; 2],
    kimp: [f64; 1],
    dt: Vec<f64>,
    rc: Vec<f64>,
    sel: Vec<f64>,
}

impl DataEval {
    /// Buffers for terrain `e` with `n` intervals.
    pub fn new(e: &Entry, n: usize) -> DataEval {
        DataEval {
            call: CasadiCall::new(e.data, e.data_work),
            a: vec![0.0; 4 * n],
            b: vec![0.0; 2 * n],
            xd: vec![0.0; 2 * (n + 1)],
            xid: [0.0; 2],
            kimp: [0.0],
            dt: vec![0.0; n],
            rc: vec![0.0; n],
            sel: vec![0.0; n + 1],
        }
    }

    /// Fills `qp` for `p`. `BadInput` if `p` is bad or `qp` is not sized for this terrain's N,
    /// `NumericalError` if the data is not finite.
    pub fn eval(&mut self, p: &Params, qp: &mut QpData) -> Status {
        let s = p.check();
        if s != Status::Optimal {
            return s;
        }
        if !qp.buffers_ok(self.dt.len()) {
            return Status::BadInput;
        }
        let pv = p.vector();
        let rc = {
            let mut outs: [&mut [f64]; 8] = [
                &mut self.a,
                &mut self.b,
                &mut self.xd,
                &mut self.xid,
                &mut self.kimp,
                &mut self.dt,
                &mut self.rc,
                &mut self.sel,
            ];
            self.call.call(&[&pv], &mut outs)
        };
        if rc != 0 {
            return Status::NumericalError;
        }
        let n = qp.n;
        for k in 0..n {
            let a = &self.a[4 * k..4 * k + 4]; // column-major 2x2 block
            qp.a[k] = [[a[0], a[2]], [a[1], a[3]]];
            qp.b[k] = [self.b[2 * k], self.b[2 * k + 1]];
            qp.dt[k] = self.dt[k];
            qp.r_c[k] = self.rc[k];
        }
        for k in 0..=n {
            qp.x_des[k] = [self.xd[2 * k], self.xd[2 * k + 1]];
        }
        qp.x_imp_des = self.xid;
        let k = self.kimp[0];
        if !(k >= 1.0 && k <= n as f64) {
            return Status::NumericalError;
        }
        qp.k_imp = k as usize;
        qp.x0 = [p.theta_c, p.l];
        qp.map = p.map;
        qp.u_min = p.u_min;
        qp.u_max = p.u_max;
        let finite = self.a.iter().chain(&self.b).chain(&self.xd).chain(&self.xid).chain(&self.dt).chain(&self.rc).all(|v| v.is_finite());
        if !finite {
            return Status::NumericalError;
        }
        Status::Optimal
    }
}
