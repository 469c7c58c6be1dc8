//! Passivity-based control of the nine virtual constraints (eq. y_law).
//!
//! The closed loop in output coordinates is `D̄ ë + (C̄ + K_D) ė + K_P e = 0`, `e = y - y_d`
//! (eq. y), with `D̄` the inertia the outputs see under the stance-foot (5) and spring (4)
//! constraints. With `D̄ - 2 C̄` skew the storage `V = ½ ėᵀ D̄ ė + ½ eᵀ K_P e` has
//! `V̇ = -ėᵀ K_D ė` (passivity). We take the symmetric choice `C̄ = ½ dD̄/dt`, with `dD̄/dt`
//! differenced between ticks of the same stance (zero at the first tick of a step).
//!
//! Dynamics (model coordinates, 20 DoF; `B` the actuation, `λ` the 9 constraint forces):
//! - `D q̈ + b = B u + J_cᵀ λ`, `J_c q̈ + J̇_c q̇ = 0`, `J_c` (9 x 20) the stance foot and springs;
//! - eliminating λ: `q̈ = N (B u - b) - D⁻¹ J_cᵀ Λ_c J̇_c q̇`, `Λ_c = (J_c D⁻¹ J_cᵀ)⁻¹`,
//!   `N = D⁻¹ - D⁻¹ J_cᵀ Λ_c J_c D⁻¹` (20 x 20, the constrained inverse inertia, rank 11);
//! - outputs: `ÿ = J_y q̈ + J̇_y q̇ = A u + b₀`, `A = J_y N B` (9 x 10); `D̄ = (J_y N J_yᵀ)⁻¹`.
//!
//! Single support leaves 11 DoF for 10 motors: the nine outputs take nine motors, the stance toe
//! torque is given (the ankle MPC's or the toe law's) and the roll about the foot line is left to
//! lateral foot placement. So the torque is `u₉ = A₉⁻¹ (ÿ_des - b₀ - a_toe τ_toe)` with
//! `ÿ_des = ÿ_d - D̄⁻¹ ((C̄ + K_D) ė + K_P e)`, and [`PbcOut::toe_sens`] = `-A₉⁻¹ a_toe` tells the
//! caller how the nine change when it replaces `τ_toe` afterwards.
//!
//! Cost: one 20 x 20 Cholesky and about 30 kflop per tick; no allocation.
use crate::model::{self, Dynamics, VecQ, NQ, NU};
use crate::Stance;
use nalgebra::{SMatrix, SVector};

/// Number of controlled outputs (eq. h).
pub const NY: usize = 9;

type Mat9 = SMatrix<f64, NY, NY>;
type Vec9 = SVector<f64, NY>;

/// What the PBC needs besides the model: the references, their rates and the gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PbcIn {
    /// Stance leg (selects the contact Jacobian and the outputs).
    pub stance: Stance,
    /// References y_d (rad, m; order `mtc::robot::OUTPUTS`).
    pub y_d: [f64; NY],
    /// dy_d/dt.
    pub yd_dot: [f64; NY],
    /// d²y_d/dt².
    pub yd_ddot: [f64; NY],
    /// Diagonal K_P (N m/rad or N/m, per output).
    pub kp: [f64; NY],
    /// Diagonal K_D (N m s/rad or N s/m, per output).
    pub kd: [f64; NY],
    /// Largest |e| per output fed to K_P (rad or m; saturates the spring, not the damper).
    pub e_max: f64,
    /// The stance toe's torque (N m, joint side), fixed before the solve.
    pub tau_toe: f64,
    /// Time (s), for dD̄/dt.
    pub t: f64,
}

/// The torques and what the caller needs to adjust them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PbcOut {
    /// Motor torques (N m, joint side, protocol order); the stance toe's is `tau_toe`.
    pub u: [f64; NU],
    /// `∂u_k / ∂τ_toe` (zero at the toe itself): the nine's change per N m of toe torque.
    pub toe_sens: [f64; NU],
    /// Output rates ẏ = J_y q̇.
    pub y_dot: [f64; NY],
    /// Diagonal of D̄ (kg, kg m²): the inertia each output sees.
    pub dbar_diag: [f64; NY],
}

/// The PBC's memory between ticks: the last D̄ (for C̄ = ½ dD̄/dt).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pbc {
    dbar: Mat9,
    t: f64,
    stance: Stance,
    valid: bool,
}

impl Default for Pbc {
    fn default() -> Self {
        Pbc { dbar: Mat9::zeros(), t: 0.0, stance: Stance::Left, valid: false }
    }
}

impl Pbc {
    /// Forgets D̄ (after an impact or a mode change: the outputs are new functions).
    pub fn reset(&mut self) {
        self.valid = false;
    }
}

/// The stance toe motor (protocol index) for a stance leg.
pub fn toe_motor(st: Stance) -> usize {
    5 * st.index() + 4
}

/// Output-space quantities under the constraints: `(A, b₀, D̄⁻¹)`, `ÿ = A u + b₀`, for the
/// model evaluated at `(q, q̇)` in `d` (`None` if a factorization fails).
pub fn output_dynamics(d: &Dynamics, st: Stance) -> Option<(SMatrix<f64, NY, NU>, Vec9, Mat9)> {
    let mut jc = SMatrix::<f64, 9, NQ>::zeros();
    let mut jcdqd = SVector::<f64, 9>::zeros();
    let c = d.contact_of(st);
    jc.fixed_rows_mut::<5>(0).copy_from(&c.j);
    jc.fixed_rows_mut::<4>(5).copy_from(&d.springs.j);
    jcdqd.fixed_rows_mut::<5>(0).copy_from(&c.jdqd);
    jcdqd.fixed_rows_mut::<4>(5).copy_from(&d.springs.jdqd);
    let chol = d.d.cholesky()?;
    let x = chol.solve(&jc.transpose()); // D⁻¹ J_cᵀ (20 x 9)
    let lc = (jc * x).cholesky()?; // Λ_c⁻¹ = J_c D⁻¹ J_cᵀ
    let o = d.outputs_of(st);
    let jy = o.j;
    let jy_dinv = chol.solve(&jy.transpose()).transpose(); // J_y D⁻¹ (9 x 20)
    let jy_x = jy * x; // J_y D⁻¹ J_cᵀ (9 x 9)
                       // J_y N = J_y D⁻¹ - J_y D⁻¹ J_cᵀ Λ_c J_c D⁻¹
    let jy_n = jy_dinv - jy_x * lc.solve(&x.transpose());
    let a = jy_n * model::actuation();
    let b0 = -(jy_n * d.bias) - jy_x * lc.solve(&jcdqd) + o.jdqd;
    let minv = jy_n * jy.transpose(); // D̄⁻¹
    let ok = a.iter().chain(b0.iter()).chain(minv.iter()).all(|v| v.is_finite());
    ok.then_some((a, b0, minv))
}

/// One PBC tick (eq. y_law) for the model evaluated in `d` at the estimator's `(q, q̇)`.
pub fn pbc(mem: &mut Pbc, d: &Dynamics, qd: &VecQ, x: &PbcIn) -> Option<PbcOut> {
    let st = x.stance;
    let (a, b0, minv) = output_dynamics(d, st)?;
    let dbar = minv.cholesky()?.inverse();
    let o = d.outputs_of(st);
    let y_dot: Vec9 = o.j * qd;
    let mut e = Vec9::zeros();
    let mut e_dot = Vec9::zeros();
    let mut ydd = Vec9::zeros();
    let mut kp = Vec9::zeros();
    let mut kd = Vec9::zeros();
    for k in 0..NY {
        let get = |v: &[f64; NY]| v.get(k).copied().unwrap_or(0.0);
        let lim = x.e_max.abs();
        if let (Some(ek), Some(edk), Some(yk), Some(yv), Some(pk), Some(dk)) =
            (e.get_mut(k), e_dot.get_mut(k), ydd.get_mut(k), o.h.get(k), kp.get_mut(k), kd.get_mut(k))
        {
            *ek = (yv - get(&x.y_d)).clamp(-lim, lim); // e = y - y_d (eq. y)
            *edk = y_dot.get(k).copied().unwrap_or(0.0) - get(&x.yd_dot);
            *yk = get(&x.yd_ddot);
            *pk = get(&x.kp);
            *dk = get(&x.kd);
        }
    }
    // C̄ = ½ dD̄/dt over the last tick of the same stance
    let dt = x.t - mem.t;
    let cbar = if mem.valid && mem.stance == st && dt > 0.0 && dt < 0.005 { (dbar - mem.dbar) * (0.5 / dt) } else { Mat9::zeros() };
    mem.dbar = dbar;
    mem.t = x.t;
    mem.stance = st;
    mem.valid = true;
    // ÿ_des = ÿ_d - D̄⁻¹ ((C̄ + K_D) ė + K_P e)  (eq. y_law)
    let force = cbar * e_dot + kd.component_mul(&e_dot) + kp.component_mul(&e);
    let ydd_des = ydd - minv * force;
    let toe = toe_motor(st);
    let mut a9 = Mat9::zeros();
    let mut cols = [0usize; NY];
    for (c, k) in (0..NU).filter(|&k| k != toe).enumerate() {
        if let Some(slot) = cols.get_mut(c) {
            *slot = k;
        }
        if c < NY {
            a9.set_column(c, &a.column(k));
        }
    }
    let a_toe = a.column(toe).into_owned();
    let lu = a9.lu();
    let u9 = lu.solve(&(ydd_des - b0 - a_toe * x.tau_toe))?;
    let s9 = -lu.solve(&a_toe)?;
    let mut out = PbcOut::default();
    for ((&k, &u), &s) in cols.iter().zip(u9.iter()).zip(s9.iter()) {
        if let (Some(o), Some(os)) = (out.u.get_mut(k), out.toe_sens.get_mut(k)) {
            *o = u;
            *os = s;
        }
    }
    if let Some(o) = out.u.get_mut(toe) {
        *o = x.tau_toe;
    }
    for (k, (yo, dd)) in out.y_dot.iter_mut().zip(out.dbar_diag.iter_mut()).enumerate() {
        *yo = y_dot.get(k).copied().unwrap_or(0.0);
        *dd = dbar.get((k, k)).copied().unwrap_or(0.0);
    }
    let ok = out.u.iter().chain(out.toe_sens.iter()).all(|v| v.is_finite());
    ok.then_some(out)
}
