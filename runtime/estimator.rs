//! State estimation from what the robot sends (`mtc::robot_state::RobotState`, already in the
//! model's convention): the 20 model coordinates and their rates, per-leg contact from the
//! spring deflections, the pelvis velocity from a contact-aided Kalman filter, and the
//! reduced-order state of the paper (CoM relative to the stance contact, θ_c, L).
//!
//! - Orientation: the IMU quaternion as roll, pitch, yaw (`R_WB = Rz Ry Rx`, `mtc::model`),
//!   Euler rates from the gyro (pelvis frame).
//! - Joints: motor positions from the encoders; motor velocities from the 2-tick encoder
//!   difference ([`crate::filter::Diff2`]); shin and tarsus rates as the robot filters them.
//! - Contact force per leg: the vertical ground force `F_z` that balances the two spring
//!   torques (knee spring on the shin, heel spring through the achilles rod) on the leg's
//!   unactuated coordinates (shin, tarsus) in the least-squares sense,
//!   `Jc_z,i F_z = k_knee h_shin δ_i,shin + k_heel h_heel ∂h_heel/∂q_i`, with hysteresis
//!   (`estimator.contact_on_n` / `contact_off_n`).
//! - Pelvis velocity (W): per axis a Kalman filter predicting with the accelerometer
//!   (`v += dt (R_WB a_IMU - g)`) and measuring the stance-leg kinematic velocity
//!   `v_kin = v_base - Jc,lin(q) qd` of every foot in contact (walking: the stance foot only)
//!   (a foot in contact does not move;
//!   the velocity-only form of Bloesch et al. 2013). Position: x, y integrated; z is the height
//!   above the lowest foot in contact (+ the foot capsule radius), the world's ground being
//!   the stance foot's.
//! - θ_c = atan(x_c / z_c) of the CoM relative to the stance foot-line midpoint; L about it
//!   from the model (`mtc::model::angular_momentum`), filtered by `L_{k+1} = L_k + dt m g x_c`
//!   (DESIGN.md, "Angular momentum estimate").
//!
//! Units SI; frames: W world (z up, the yaw the IMU reports), B pelvis.
use crate::controller::EstimateReport;
use crate::filter::Diff2;
use crate::model::{Dynamics, VecQ, NQ};
use crate::robot::{SPRING_HEEL, SPRING_KNEE};
use crate::robot_state::{RobotState, LEG_JOINTS};
use crate::Stance;
use nalgebra::{Matrix3, Vector3};

/// Foot capsule radius (m): the ground is this far below the foot line (`mtc::model::Feet`).
pub const FOOT_RADIUS: f64 = 0.0168;
/// Gravity (m/s²), as in the model.
pub const G: f64 = 9.81;
/// Model coordinate of a leg joint.
#[inline]
pub fn coord(leg: usize, joint: usize) -> usize {
    6 + LEG_JOINTS * leg + joint
}

/// Noise and thresholds of the estimator (from `mtc::controller::Config`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorConfig {
    /// Contact on above (N).
    pub contact_on_n: f64,
    /// Contact off below (N).
    pub contact_off_n: f64,
    /// Accelerometer process noise (m/s²/sqrt(Hz)).
    pub accel_noise: f64,
    /// Kinematic velocity measurement noise (m/s).
    pub kin_noise: f64,
    /// L filter process and measurement noise (N m s).
    pub l_noise: [f64; 2],
    /// Motor velocity low-pass (Hz).
    pub motor_velocity_hz: f64,
    /// Total mass used in the L prediction (kg).
    pub mass: f64,
}

/// The estimator (all state inline; no allocation).
#[derive(Debug, Clone, Copy)]
pub struct Estimator {
    cfg: EstimatorConfig,
    dt: f64,
    diff: [[Diff2; 5]; 2],
    /// Coordinates (20).
    pub q: VecQ,
    /// Rates (20).
    pub qd: VecQ,
    v: [f64; 3],
    p_var: [f64; 3],
    pos: [f64; 3],
    l: [f64; 2],
    l_var: [f64; 2],
    l_init: bool,
    contact: [bool; 2],
    force: [f64; 2],
    init: bool,
    report: EstimateReport,
}

/// Roll, pitch, yaw (`R = Rz(yaw) Ry(pitch) Rx(roll)`) of a unit quaternion `[w, x, y, z]`.
pub fn rpy_of_quat(q: [f64; 4]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let n = (w * w + x * x + y * y + z * z).sqrt().max(1e-9);
    let (w, x, y, z) = (w / n, x / n, y / n, z / n);
    let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    let pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
    let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    [roll, pitch, yaw]
}

/// `R_WB` of roll, pitch, yaw.
pub fn rotation(rpy: [f64; 3]) -> Matrix3<f64> {
    let [r, p, y] = rpy;
    let (sr, cr, sp, cp, sy, cy) = (r.sin(), r.cos(), p.sin(), p.cos(), y.sin(), y.cos());
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Euler rates `[roll, pitch, yaw]'` from the body rate ω_B (ZYX; singular at pitch ±90°,
/// guarded).
pub fn euler_rates(rpy: [f64; 3], w: [f64; 3]) -> [f64; 3] {
    let [r, p, _] = rpy;
    let [wx, wy, wz] = w;
    let (sr, cr) = (r.sin(), r.cos());
    let cp = p.cos().abs().max(1e-3).copysign(p.cos());
    let tp = p.sin() / cp;
    [wx + sr * tp * wy + cr * tp * wz, cr * wy - sr * wz, (sr * wy + cr * wz) / cp]
}

#[inline]
fn el<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>, r: usize, c: usize) -> f64 {
    m.get((r, c)).copied().unwrap_or(0.0)
}

#[inline]
fn set(v: &mut VecQ, i: usize, x: f64) {
    if let Some(e) = v.get_mut(i) {
        *e = x;
    }
}

/// Midpoint of a foot line (W).
pub fn foot_mid(d: &Dynamics, leg: Stance) -> Vector3<f64> {
    match leg {
        Stance::Left => (d.feet.toe_left + d.feet.heel_left) * 0.5,
        Stance::Right => (d.feet.toe_right + d.feet.heel_right) * 0.5,
    }
}

impl Estimator {
    /// An estimator at sample time `dt` (s).
    pub fn new(cfg: EstimatorConfig, dt: f64) -> Estimator {
        let d = Diff2::new(dt, cfg.motor_velocity_hz);
        Estimator {
            cfg,
            dt,
            diff: [[d; 5]; 2],
            q: VecQ::zeros(),
            qd: VecQ::zeros(),
            v: [0.0; 3],
            p_var: [1.0; 3],
            pos: [0.0, 0.0, 1.0],
            l: [0.0; 2],
            l_var: [1.0; 2],
            l_init: false,
            contact: [true; 2],
            force: [0.0; 2],
            init: false,
            report: EstimateReport::default(),
        }
    }

    /// First half of a tick: fills [`Estimator::q`] and [`Estimator::qd`] from the robot's
    /// state (joints, IMU orientation and rates, the last pelvis position and velocity), ready
    /// for `mtc::model::evaluate`.
    pub fn measure(&mut self, s: &RobotState) {
        let mut q = VecQ::zeros();
        let mut qd = VecQ::zeros();
        let mut qj = [0.0; NQ];
        let mut qdj = [0.0; NQ];
        s.joints_into(&mut qj, &mut qdj);
        for (i, (a, b)) in qj.iter().zip(&qdj).enumerate().skip(6) {
            set(&mut q, i, *a);
            set(&mut qd, i, *b);
        }
        for (leg, (dl, ql)) in self.diff.iter_mut().zip(&s.q).enumerate() {
            for (d, &j) in dl.iter_mut().zip(&crate::robot_state::MOTOR_JOINT) {
                let x = ql.get(j).copied().unwrap_or(0.0);
                set(&mut qd, coord(leg, j), d.update(x));
            }
        }
        let rpy = rpy_of_quat(s.quat);
        let rates = euler_rates(rpy, s.gyro);
        for k in 0..3 {
            set(&mut q, k, self.pos.get(k).copied().unwrap_or(0.0));
            set(&mut qd, k, self.v.get(k).copied().unwrap_or(0.0));
            set(&mut q, 3 + k, rpy.get(k).copied().unwrap_or(0.0));
            set(&mut qd, 3 + k, rates.get(k).copied().unwrap_or(0.0));
        }
        self.q = q;
        self.qd = qd;
        self.report.rpy = rpy;
    }

    /// Second half: with the model evaluated at ([`Estimator::q`], [`Estimator::qd`]) in `d`,
    /// updates contact, the pelvis velocity filter, height, CoM, θ_c and L about `stance`
    /// (`None`: the midpoint of both feet, for standing). `accel`: the IMU's specific force.
    pub fn update(&mut self, d: &Dynamics, accel: [f64; 3], stance: Option<Stance>) -> EstimateReport {
        // contact forces from the springs
        for leg in 0..2 {
            let (is, it) = (coord(leg, 4), coord(leg, 5));
            let c = match leg {
                0 => &d.contact[0],
                _ => &d.contact[1],
            };
            let h_shin = d.springs.h.get(2 * leg).copied().unwrap_or(0.0);
            let h_heel = d.springs.h.get(2 * leg + 1).copied().unwrap_or(0.0);
            let a = [el(&c.j, 2, is), el(&c.j, 2, it)];
            let b = [
                SPRING_KNEE * h_shin + SPRING_HEEL * h_heel * el(&d.springs.j, 2 * leg + 1, is),
                SPRING_HEEL * h_heel * el(&d.springs.j, 2 * leg + 1, it),
            ];
            let den = a[0] * a[0] + a[1] * a[1];
            let f = if den > 1e-9 { (a[0] * b[0] + a[1] * b[1]) / den } else { 0.0 };
            let f = if f.is_finite() { f } else { 0.0 };
            if let (Some(fo), Some(co)) = (self.force.get_mut(leg), self.contact.get_mut(leg)) {
                *fo = f;
                if *co && f < self.cfg.contact_off_n {
                    *co = false;
                } else if !*co && f > self.cfg.contact_on_n {
                    *co = true;
                }
            }
        }
        // pelvis velocity: predict with the accelerometer, measure the stance-leg kinematics
        let r = rotation(self.report.rpy);
        let a_w = r * Vector3::new(accel[0], accel[1], accel[2]) - Vector3::new(0.0, 0.0, G);
        let q_proc = self.cfg.accel_noise * self.cfg.accel_noise * self.dt;
        let mut v_kin = Vector3::zeros();
        let mut n = 0.0;
        let vb = Vector3::new(self.v[0], self.v[1], self.v[2]);
        for leg in 0..2 {
            // walking: only the stance leg (a landing or lifting foot moves)
            let used = match stance {
                Some(st) => st.index() == leg,
                None => true,
            };
            if !used || !self.contact.get(leg).copied().unwrap_or(false) {
                continue;
            }
            let c = match leg {
                0 => &d.contact[0],
                _ => &d.contact[1],
            };
            let vf = c.j.fixed_rows::<3>(0) * self.qd;
            v_kin += vb - vf;
            n += 1.0;
        }
        let r_meas = self.cfg.kin_noise * self.cfg.kin_noise;
        for k in 0..3 {
            let (Some(v), Some(p)) = (self.v.get_mut(k), self.p_var.get_mut(k)) else { continue };
            let ak = a_w.get(k).copied().unwrap_or(0.0);
            if self.init && ak.is_finite() {
                *v += self.dt * ak;
            }
            *p += q_proc;
            if n > 0.0 {
                let z = v_kin.get(k).copied().unwrap_or(0.0) / n;
                if z.is_finite() {
                    let gain = *p / (*p + r_meas / n);
                    *v += gain * (z - *v);
                    *p *= 1.0 - gain;
                }
            }
            if !v.is_finite() {
                *v = 0.0;
                *p = 1.0;
            }
        }
        // position: x, y integrated; z above the lowest foot in contact
        self.pos[0] += self.dt * self.v[0];
        self.pos[1] += self.dt * self.v[1];
        let base_z = self.q.get(2).copied().unwrap_or(0.0);
        let mut low = f64::INFINITY;
        for (leg, st) in Stance::BOTH.into_iter().enumerate() {
            if self.contact.get(leg).copied().unwrap_or(false) {
                low = low.min(foot_mid(d, st).z);
            }
        }
        if low.is_finite() {
            self.pos[2] = base_z - low + FOOT_RADIUS;
        } else {
            self.pos[2] += self.dt * self.v[2];
        }
        // reduced-order state about the stance contact
        let (p_st, l_model) = match stance {
            Some(st) => (foot_mid(d, st), d.momentum.get(st.index()).copied().unwrap_or_default()),
            None => ((foot_mid(d, Stance::Left) + foot_mid(d, Stance::Right)) * 0.5, (d.momentum[0] + d.momentum[1]) * 0.5),
        };
        let rel = d.com - p_st;
        let m = self.cfg.mass;
        let [lq, lr] = self.cfg.l_noise;
        let meas = [l_model.x, l_model.y];
        let pred = [-m * G * rel.y, m * G * rel.x]; // L_dot = r x (0, 0, -m g), x and y
        for k in 0..2 {
            let (Some(l), Some(var)) = (self.l.get_mut(k), self.l_var.get_mut(k)) else { continue };
            let z = meas.get(k).copied().unwrap_or(0.0);
            if !self.l_init {
                *l = z;
                *var = lr * lr;
                continue;
            }
            *l += self.dt * pred.get(k).copied().unwrap_or(0.0);
            *var += lq * lq * self.dt;
            let gain = *var / (*var + lr * lr);
            if z.is_finite() {
                *l += gain * (z - *l);
                *var *= 1.0 - gain;
            }
            if !l.is_finite() {
                *l = 0.0;
            }
        }
        self.l_init = true;
        self.init = true;
        let rep = &mut self.report;
        rep.pelvis_pos = self.pos;
        rep.pelvis_vel = self.v;
        rep.com_rel = [rel.x, rel.y, rel.z];
        rep.com_vel = [d.com_vel.x, d.com_vel.y, d.com_vel.z];
        rep.l = self.l;
        rep.theta_c = rel.x.atan2(rel.z);
        rep.contact_force = self.force;
        rep.contact = self.contact;
        *rep
    }

    /// Re-initializes L on a stance switch (the new contact), keeping the velocity filter.
    pub fn relabel(&mut self) {
        self.l_init = false;
    }

    /// The last report.
    pub fn report(&self) -> &EstimateReport {
        &self.report
    }

    /// Per-leg contact (hysteresis).
    pub fn contact(&self) -> [bool; 2] {
        self.contact
    }
}
