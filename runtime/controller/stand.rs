//! Standing: both feet on the ground, the motors held at a posture target by collocated PD
//! (per motor, decoupled by leg) on top of the model's static torques (gravity compensated
//! through both legs), with the pelvis height and orientation held by the posture.
//!
//! Gravity compensation: the minimum-norm solution of the static equations under both feet's
//! line contacts (2 x 5) and the four springs held (4), `G(q) = B u + Jᵀ λ`
//! (`x = W Aᵀ (A W Aᵀ)⁻¹ G`, `A = [B, Jᵀ]`, W weighting forces against torques).
//! Posture target: the nominal standing pose (`mtc::robot::STAND_WIRE`, converted to the
//! model's convention), reached from the pose at entry by a smooth ramp (`stand.ramp_s`).
use super::{Config, EstimateReport};
use crate::model::{self, Dynamics, NQ, NU};
use crate::robot::STAND_WIRE;
use crate::robot_state::{to_model, MOTOR_JOINT};
use nalgebra::{SMatrix, SVector};

/// Unknowns of the static problem: 10 torques, 10 contact and 4 spring forces.
const NX: usize = NU + 14;

/// The nominal standing pose's motor positions (model convention), protocol order.
pub fn nominal_motors() -> [f64; NU] {
    let mut q = [0.0; NU];
    for (k, o) in q.iter_mut().enumerate() {
        let (leg, m) = (k / 5, k % 5);
        let j = MOTOR_JOINT.get(m).copied().unwrap_or(0);
        let w = STAND_WIRE.get(leg).and_then(|l| l.get(j)).copied().unwrap_or(0.0);
        *o = to_model(leg, j, w);
    }
    q
}

/// Static torques holding the robot on both feet (N m, protocol order) while the legs push
/// the pelvis with the extra generalized force `f_base` (base coordinates: force in W, moments
/// about roll, pitch, yaw): the minimum-norm solution of `B u + Jᵀ λ = bias + [f_base; 0]`.
/// `None` if the system is singular or not finite.
pub fn gravity_torques(d: &Dynamics, f_base: &[f64; 6]) -> Option<[f64; NU]> {
    let mut a = SMatrix::<f64, NQ, NX>::zeros();
    a.fixed_view_mut::<NQ, NU>(0, 0).copy_from(&model::actuation());
    a.fixed_view_mut::<NQ, 5>(0, NU).copy_from(&d.contact[0].j.transpose());
    a.fixed_view_mut::<NQ, 5>(0, NU + 5).copy_from(&d.contact[1].j.transpose());
    a.fixed_view_mut::<NQ, 4>(0, NU + 10).copy_from(&d.springs.j.transpose());
    // weights: forces (N) are cheap against torques (N m) so the feet carry the weight
    let mut w = SVector::<f64, NX>::repeat(1.0);
    for (i, x) in w.iter_mut().enumerate() {
        if i >= NU {
            *x = 100.0;
        }
    }
    let aw = a * SMatrix::<f64, NX, NX>::from_diagonal(&w);
    let m = aw * a.transpose();
    let chol = m.cholesky()?;
    let mut rhs = d.bias;
    for (r, f) in rhs.iter_mut().zip(f_base) {
        *r += f;
    }
    let y = chol.solve(&rhs);
    let x = aw.transpose() * y;
    let mut u = [0.0; NU];
    for (o, v) in u.iter_mut().zip(x.iter()) {
        *o = *v;
    }
    u.iter().all(|v| v.is_finite()).then_some(u)
}

/// The stand controller's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stand {
    entry: [f64; NU],
    t_entry: f64,
    nominal: [f64; NU],
    gravity: [f64; NU],
    yaw: f64,
    f_base: [f64; 6],
}

impl Default for Stand {
    fn default() -> Self {
        Stand { entry: [0.0; NU], t_entry: 0.0, nominal: nominal_motors(), gravity: [0.0; NU], yaw: 0.0, f_base: [0.0; 6] }
    }
}

impl Stand {
    /// Enters standing from the motor positions `q_m` at time `t`.
    pub fn enter(&mut self, q_m: &[f64; NU], t: f64, e: &EstimateReport) {
        self.entry = *q_m;
        self.t_entry = t;
        self.yaw = e.rpy[2];
    }

    /// The pelvis wrench of the balance terms (CoM over the feet, height, orientation), ramped
    /// in with the posture.
    fn balance(&self, cfg: &Config, e: &EstimateReport, rates: [f64; 3], a: f64) -> [f64; 6] {
        let [kx, dx, ky, dy] = cfg.stand_com_pd;
        let [kz, dz] = cfg.stand_height_pd;
        let [ko, d_o] = cfg.stand_orientation_pd;
        let [kw, dw] = cfg.stand_yaw_pd;
        let [ox, oy] = cfg.stand_com_offset;
        let [roll, pitch, yaw] = e.rpy;
        let h_entry = cfg.stand_height;
        let f = [
            kx * (ox - e.com_rel[0]) - dx * e.com_vel[0],
            ky * (oy - e.com_rel[1]) - dy * e.com_vel[1],
            kz * (h_entry - e.pelvis_pos[2]) - dz * e.pelvis_vel[2],
            ko * (0.0 - roll) - d_o * rates[0],
            ko * (cfg.stand_pitch - pitch) - d_o * rates[1],
            kw * (self.yaw - yaw) - dw * rates[2],
        ];
        f.map(|x| if x.is_finite() { a * x } else { 0.0 })
    }

    /// Torques (N m, protocol order) at motor positions `q_m` and velocities `qd_m`.
    /// `rates`: the pelvis Euler rates (rad/s).
    #[allow(clippy::too_many_arguments)]
    pub fn torques(
        &mut self,
        cfg: &Config,
        d: &Dynamics,
        e: &EstimateReport,
        rates: [f64; 3],
        q_m: &[f64; NU],
        qd_m: &[f64; NU],
        t: f64,
    ) -> [f64; NU] {
        let a = if cfg.stand_ramp_s > 0.0 { ((t - self.t_entry) / cfg.stand_ramp_s).clamp(0.0, 1.0) } else { 1.0 };
        let a = a * a * (3.0 - 2.0 * a); // smoothstep
        self.f_base = self.balance(cfg, e, rates, a);
        if let Some(g) = gravity_torques(d, &self.f_base) {
            self.gravity = g;
        }
        let mut tau = [0.0; NU];
        for (k, o) in tau.iter_mut().enumerate() {
            let m = k % 5;
            let (kp, kd) = (cfg.stand_kp.get(m).copied().unwrap_or(0.0), cfg.stand_kd.get(m).copied().unwrap_or(0.0));
            let e0 = self.entry.get(k).copied().unwrap_or(0.0);
            let target = e0 + a * (self.nominal.get(k).copied().unwrap_or(e0) - e0);
            let q = q_m.get(k).copied().unwrap_or(0.0);
            let v = qd_m.get(k).copied().unwrap_or(0.0);
            *o = kp * (target - q) - kd * v + cfg.stand_gravity * self.gravity.get(k).copied().unwrap_or(0.0);
        }
        // the toe torque within the foot's CoP window: |τ| <= c F_z l/2
        for (leg, k) in [(0usize, 4usize), (1, 9)] {
            let (toe, heel) = if leg == 0 { (d.feet.toe_left, d.feet.heel_left) } else { (d.feet.toe_right, d.feet.heel_right) };
            let half = 0.5 * (toe - heel).norm() + crate::estimator::FOOT_RADIUS;
            let fz = e.contact_force.get(leg).copied().unwrap_or(0.0).max(0.0);
            let lim = cfg.stand_cop_margin * fz * half;
            if let Some(o) = tau.get_mut(k) {
                *o = o.clamp(-lim, lim);
            }
        }
        tau
    }

    /// The last gravity-compensation torques.
    pub fn gravity(&self) -> &[f64; NU] {
        &self.gravity
    }
}
