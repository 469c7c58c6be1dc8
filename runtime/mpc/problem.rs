//! Problem data of one MPC tick (eq. QP): the terrain's constants at the commanded velocity
//! ([`Consts`], [`OrbitTable`]), the runtime parameters ([`Params`]) and the stage data
//! (A_k, b_k, x_des, k_imp, ...) in fixed-size buffers ([`QpData`], sizes from [`N`]).
//!
//! The stage data is computed here from the terrain's orbit table: the formulation of
//! codegen/mtc_codegen/mpc.py (`Problem.data_function`, its CasADi reference; tests compare the
//! two) and docs/mpc.md:
//!
//! ```text
//! t_imp' = clamp(t_imp, t_imp_min, T),  k_imp = clamp(round(N t_imp' / T), 1, N)
//! dt1 = t_imp' / k_imp (intervals k < k_imp),  dt2 = (T - t_imp') / max(N - k_imp, 1)
//! node k <= k_imp at step time T - t_imp' + k dt1, node k > k_imp at next-step time (k - k_imp) dt2
//! x_des(node) = [θ_c, L](time), r_c of interval k at its midpoint, (A_k, b_k) = ZOH (eq. newALIP)
//! ```
use super::{Status, N};
use crate::alip;
use crate::impact::{Affine, Nominal};
use crate::terrain::ORBIT_GRID;
use crate::Fault;

/// Number of runtime parameters (`Params::vector`).
pub const NP: usize = 11;

/// The terrain's constants at one commanded velocity (the grid gaits interpolated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Consts {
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
    /// Default lower torque bound (N m).
    pub u_min: f64,
    /// Default upper torque bound (N m).
    pub u_max: f64,
    /// Time to impact is clamped to `[t_imp_min, T]` (s).
    pub t_imp_min: f64,
    /// The linearized impact map (eqs. thetacPlusImpact, LAplusImpact) of the (interpolated) orbit.
    pub linearized: Affine,
    /// The (interpolated) nominal orbit at impact.
    pub nominal: Nominal,
}

/// The nominal orbit `[r_c, θ_c, L]` on a uniform grid over one step of duration `t_step`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitTable {
    /// Step time T (s).
    pub t_step: f64,
    /// `[r_c (m), θ_c (rad), L (N m s)]` at `t_i = i T / (ORBIT_GRID - 1)`.
    pub rows: [[f64; 3]; ORBIT_GRID],
}

impl OrbitTable {
    /// Time `t_i` of grid node `i` (numpy `linspace`: `i * step`, the last node exactly T).
    #[inline]
    fn node(&self, i: usize) -> f64 {
        if i + 1 >= ORBIT_GRID {
            self.t_step
        } else {
            i as f64 * (self.t_step / (ORBIT_GRID - 1) as f64)
        }
    }

    /// Linear interpolation at `t` (s), the cell found by exact lookup on the uniform grid and
    /// clamped to the first/last cell (CasADi's 'exact' lookup mode; `mpc.py`).
    #[inline]
    pub fn at(&self, t: f64) -> [f64; 3] {
        let step = self.node(1) - self.node(0);
        let fi = ((t - self.node(0)) / step).floor();
        let i = if fi.is_nan() || fi < 0.0 { 0 } else { (fi as usize).min(ORBIT_GRID - 2) };
        let (t0, t1) = (self.node(i), self.node(i + 1));
        let w1 = (t - t0) / (t1 - t0);
        let w0 = 1.0 - w1;
        match (self.rows.get(i), self.rows.get(i + 1)) {
            (Some(a), Some(b)) => [w0 * a[0] + w1 * b[0], w0 * a[1] + w1 * b[1], w0 * a[2] + w1 * b[2]],
            _ => [f64::NAN; 3],
        }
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
    /// The parameter vector of the formulation (layout of codegen/mtc_codegen/mpc.py).
    pub fn vector(&self) -> [f64; NP] {
        let m = &self.map;
        [self.theta_c, self.l, self.t_imp, self.u_min, self.u_max, m.m[0][0], m.m[0][1], m.m[1][0], m.m[1][1], m.c[0], m.c[1]]
    }

    /// `MpcBadInput` for NaN/inf anywhere or a negative time to impact, `MpcInfeasible` for
    /// `u_min > u_max`.
    pub fn check(&self) -> Result<(), Fault> {
        if !self.vector().iter().all(|v| v.is_finite()) || self.t_imp < 0.0 {
            return Err(Fault::MpcBadInput);
        }
        if self.u_min > self.u_max {
            return Err(Fault::MpcInfeasible);
        }
        Ok(())
    }
}

/// The QP of one tick (eq. QP), stage by stage, in fixed-size buffers. Filled only by
/// [`QpData::fill`] (so its sizes and `1 <= k_imp <= N` always hold); read through the accessors.
#[derive(Debug, Clone, PartialEq)]
pub struct QpData {
    pub(super) x0: [f64; 2],
    pub(super) a: [[[f64; 2]; 2]; N],
    pub(super) b: [[f64; 2]; N],
    pub(super) dt: [f64; N],
    pub(super) r_c: [f64; N],
    pub(super) x_des: [[f64; 2]; N + 1],
    pub(super) x_imp_des: [f64; 2],
    pub(super) k_imp: usize,
    pub(super) map: Affine,
    pub(super) u_min: f64,
    pub(super) u_max: f64,
    pub(super) q: [f64; 2],
    pub(super) q_imp: [f64; 2],
    pub(super) h: f64,
    pub(super) m: f64,
    pub(super) g: f64,
}

impl QpData {
    /// Zeroed data (identity dynamics, impact at the last node) with the weights of `c`.
    pub fn new(c: &Consts) -> QpData {
        QpData {
            x0: [0.0; 2],
            a: [[[1.0, 0.0], [0.0, 1.0]]; N],
            b: [[0.0; 2]; N],
            dt: [0.0; N],
            r_c: [0.0; N],
            x_des: [[0.0; 2]; N + 1],
            x_imp_des: [0.0; 2],
            k_imp: N,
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

    /// Intervals (= [`N`]).
    pub fn n(&self) -> usize {
        N
    }
    /// Initial state `[θ_c, L]` (rad, N m s).
    pub fn x0(&self) -> [f64; 2] {
        self.x0
    }
    /// `A_k` (row-major), k = 0..N-1.
    pub fn a(&self) -> &[[[f64; 2]; 2]; N] {
        &self.a
    }
    /// `b_k`, k = 0..N-1.
    pub fn b(&self) -> &[[f64; 2]; N] {
        &self.b
    }
    /// Interval lengths (s).
    pub fn dt(&self) -> &[f64; N] {
        &self.dt
    }
    /// r_c per interval (m).
    pub fn r_c(&self) -> &[f64; N] {
        &self.r_c
    }
    /// Desired state per node, k = 0..N (from the nominal orbit).
    pub fn x_des(&self) -> &[[f64; 2]; N + 1] {
        &self.x_des
    }
    /// Desired state just after impact.
    pub fn x_imp_des(&self) -> [f64; 2] {
        self.x_imp_des
    }
    /// Node of the (pre-)impact state, `1..=N`.
    pub fn k_imp(&self) -> usize {
        self.k_imp
    }
    /// Impact map `x_imp = M x_{k_imp} + c`.
    pub fn map(&self) -> Affine {
        self.map
    }
    /// Lower torque bound (N m).
    pub fn u_min(&self) -> f64 {
        self.u_min
    }
    /// Upper torque bound (N m).
    pub fn u_max(&self) -> f64 {
        self.u_max
    }
    /// diag Q on `[θ_c, L]` errors (1/rad², 1/(N m s)²).
    pub fn q(&self) -> [f64; 2] {
        self.q
    }
    /// diag Q_imp.
    pub fn q_imp(&self) -> [f64; 2] {
        self.q_imp
    }
    /// Weight H on τ² (1/(N m)²).
    pub fn h(&self) -> f64 {
        self.h
    }
    /// Mass (kg) (for the record; A_k, b_k already contain it).
    pub fn m(&self) -> f64 {
        self.m
    }
    /// Gravity (m/s²).
    pub fn g(&self) -> f64 {
        self.g
    }

    /// Fills the stage data for `p` from the orbit and constants (module doc). Allocation-free;
    /// on error (bad `p`, non-finite data) the previous contents may be partly overwritten and
    /// must not be solved.
    pub fn fill(&mut self, c: &Consts, orbit: &OrbitTable, p: &Params) -> Result<(), Fault> {
        p.check()?;
        let t = c.t_step;
        let tim = p.t_imp.max(c.t_imp_min).min(t);
        let kimp = (N as f64 * tim / t + 0.5).floor().max(1.0).min(N as f64);
        let dt1 = tim / kimp;
        let dt2 = (t - tim) / (N as f64 - kimp).max(1.0);
        let tnow = t - tim;
        let clamp_t = |x: f64| x.max(0.0).min(t);
        for (k, (((a, b), dt), rc)) in self.a.iter_mut().zip(self.b.iter_mut()).zip(self.dt.iter_mut()).zip(self.r_c.iter_mut()).enumerate()
        {
            let kf = k as f64;
            let pre = kf < kimp;
            let d = if pre { dt1 } else { dt2 };
            let tm = if pre { tnow + (kf + 0.5) * dt1 } else { (kf - kimp + 0.5) * dt2 };
            let r = orbit.at(clamp_t(tm))[0];
            let (ak, bk) = alip::zoh(r, d, c.m, c.g); // eq. newALIP, exact ZOH
            *a = ak;
            *b = bk;
            *dt = d;
            *rc = r;
        }
        for (k, xd) in self.x_des.iter_mut().enumerate() {
            let kf = k as f64;
            let tk = if kf <= kimp { clamp_t(tnow + kf * dt1) } else { clamp_t((kf - kimp) * dt2) };
            let v = orbit.at(tk);
            *xd = [v[1], v[2]];
        }
        self.x_imp_des = [c.nominal.plus.theta_c, c.nominal.plus.l];
        self.k_imp = kimp as usize;
        self.x0 = [p.theta_c, p.l];
        self.map = p.map;
        self.u_min = p.u_min;
        self.u_max = p.u_max;
        self.q = c.q;
        self.q_imp = c.q_imp;
        self.h = c.h;
        self.m = c.m;
        self.g = c.g;
        let finite = self.a.iter().all(|a| a.iter().flatten().all(|v| v.is_finite()))
            && self.b.iter().flatten().chain(self.x_des.iter().flatten()).chain(&self.dt).chain(&self.r_c).all(|v| v.is_finite())
            && self.x_imp_des.iter().all(|v| v.is_finite());
        if !finite || !(1..=N).contains(&self.k_imp) {
            return Err(Fault::MpcNumerical);
        }
        Ok(())
    }
}

impl From<Fault> for Status {
    fn from(f: Fault) -> Status {
        Status::Failed(f)
    }
}
