//! Marching and walking: the paper's nine outputs (eq. h) tracked with collocated motor PD
//! on output-space IK targets, over the constrained (rigid-spring, stance-foot) kinematics.
//!
//! Per tick, stance leg `st`, phase `s = (t - t_step) / T` (time-based):
//! - `y = h0(q)` (`mtc::model::outputs`), `h_d(s, v)` from the gait table (eq. y), with the
//!   error at the start of the step blended out over the first half (`y_d += e0 (1 - b(2s))`),
//!   each output scaled and offset (`walk.output_scale`, `walk.output_offset`: today's gaits
//!   walk on near-straight legs with a 0.35 m swing height and a rolling torso), `p^y`
//!   toward the lateral foot-placement table's `y_des` (`mtc::foot_placement::Placer`), `p^x`
//!   toward the sagittal ALIP placement ([`sagittal_placement`], `walk.sagittal`; or the gait's
//!   plus `walk.alip_gain` times the CoM speed error). Both aim at the commanded velocity plus
//!   `walk.position_gain` times the pelvis position error against a reference that starts at
//!   the end of the weight shift and integrates the command (bounded drift when marching).
//! - Constrained kinematics: with the stance foot (5), its roll about the line locked (1) and
//!   the four springs (4) held, `A qd = 0`; the independent rates are the 10 motors,
//!   `qd_D = -A_D⁻¹ A_I qd_I`, so `ẏ = J_I qd_I` (9 x 10).
//! - IK: `δ = J_9⁻¹ (y_d - y)` over the nine motors other than the stance toe, each clamped
//!   to `walk.max_correction`; `τ = K_P δ + K_D (J_9⁻¹ ẏ_d - qd_m) + u_g` per motor
//!   (collocated, decoupled), `u_g` the single-support static torques (least squares).
//! - Stance toe: `walk.toe`: a fraction of the static torque plus `k (L_des - L_y)` within the
//!   foot's CoP window; with `walk.mpc` 1 the controller replaces it by the MPC's torque
//!   (`super::ankle`), this law being the fallback.
//! - Impact: the swing leg's spring force above `walk.touchdown_n` after mid-step, or
//!   `s > walk.phase_timeout`: the stance switches, the estimator relabels.
use super::{Config, EstimateReport};
use crate::estimator::G;
use crate::foot_placement::{Placer, Query};
use crate::gait_table::{GaitTable, NUM_OUTPUTS};
use crate::model::{self, Dynamics, VecQ, NQ, NU};
use crate::pbc::{pbc, Pbc, PbcIn};
use crate::terrain::Terrain;
use crate::Stance;
use nalgebra::{SMatrix, SVector};

/// Independent coordinates: the ten motors (protocol order).
const INDEP: [usize; 10] = [6, 7, 8, 9, 12, 13, 14, 15, 16, 19];
/// Dependent coordinates: the floating base and the springs' joints (shin, tarsus).
const DEP: [usize; 10] = [0, 1, 2, 3, 4, 5, 10, 11, 17, 18];

/// Output indices (`mtc::robot::OUTPUTS`).
const STANCE_YAW: usize = 2;
const SWING_YAW: usize = 3;
const P_X: usize = 5;
const P_Y: usize = 6;
const P_Z: usize = 7;

fn smooth(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// `smooth`'s first and second derivatives (zero outside (0, 1)).
fn smooth_d(x: f64) -> (f64, f64) {
    if x > 0.0 && x < 1.0 {
        (6.0 * x * (1.0 - x), 6.0 - 12.0 * x)
    } else {
        (0.0, 0.0)
    }
}

/// `J_I` (9 x 10): output rates from the motor rates under the constraints: the stance foot
/// (5), its roll about the foot line locked (the stance leg does not roll: `ω_roll + σ ω_hip_roll
/// = 0`, σ the hip roll axis' sign against the pelvis roll from the contact Jacobian), the four
/// springs held.
pub fn constrained(d: &Dynamics, st: Stance) -> Option<SMatrix<f64, 9, 10>> {
    let c = d.contact_of(st);
    let hip_roll = 6 + 7 * st.index();
    let mut a = SMatrix::<f64, 10, NQ>::zeros();
    a.fixed_rows_mut::<5>(0).copy_from(&c.j);
    let (jr, jh) = (c.j.get((1, 3)).copied().unwrap_or(1.0), c.j.get((1, hip_roll)).copied().unwrap_or(1.0));
    let sigma = if jr * jh >= 0.0 { 1.0 } else { -1.0 };
    if let Some(x) = a.get_mut((5, 3)) {
        *x = 1.0;
    }
    if let Some(x) = a.get_mut((5, hip_roll)) {
        *x = sigma;
    }
    a.fixed_rows_mut::<4>(6).copy_from(&d.springs.j);
    let mut ad = SMatrix::<f64, 10, 10>::zeros();
    let mut ai = SMatrix::<f64, 10, 10>::zeros();
    for (k, &i) in DEP.iter().enumerate() {
        ad.set_column(k, &a.column(i));
    }
    for (k, &i) in INDEP.iter().enumerate() {
        ai.set_column(k, &a.column(i));
    }
    let g = -(ad.lu().solve(&ai)?);
    let o = d.outputs_of(st);
    let mut jd = SMatrix::<f64, 9, 10>::zeros();
    let mut ji = SMatrix::<f64, 9, 10>::zeros();
    for (k, &i) in DEP.iter().enumerate() {
        jd.set_column(k, &o.j.column(i));
    }
    for (k, &i) in INDEP.iter().enumerate() {
        ji.set_column(k, &o.j.column(i));
    }
    let j = ji + jd * g;
    j.iter().all(|x| x.is_finite()).then_some(j)
}

/// Sagittal one-step-ahead ALIP placement (DESIGN.md, Gong and Grizzle's closed form, constant
/// `H`): the CoM `x` (m) and `L` (N m s, about the stance contact, +y) now, `time_left` and the
/// step time `period` (s), the desired `L` at the end of the next step `l_des`; the stance-to-swing
/// `p_x` (m) whose next step ends at `l_des` (`None` on non-finite input).
pub fn sagittal_placement(x: f64, l: f64, h: f64, m: f64, time_left: f64, period: f64, l_des: f64) -> Option<f64> {
    let w = (G / h).sqrt();
    let mhw = m * h * w;
    let (c1, s1) = ((w * time_left).cosh(), (w * time_left).sinh());
    let x_minus = c1 * x + s1 / mhw * l; // x_f = cosh(l T) x_c + sinh(l T) L/(m H l)
    let l_minus = mhw * s1 * x + c1 * l; // L_f = m H l sinh(l T) x_c + cosh(l T) L
    let (c2, s2) = ((w * period).cosh(), (w * period).sinh());
    // L_end = m H l sinh(l T) (x⁻ - p) + cosh(l T) L⁻ = l_des, solved for p (x⁺ = x⁻ - p, L⁺ = L⁻)
    let p = x_minus + (c2 * l_minus - l_des) / (mhw * s2);
    (p.is_finite() && mhw * s2 > 0.0).then_some(p)
}

/// Single-support static torques: least squares of `B u + Jᵀ λ = bias` under the stance foot
/// and the springs (the lateral roll is not balanced statically: the residual).
pub fn single_support_torques(d: &Dynamics, st: Stance) -> Option<[f64; NU]> {
    let mut a = SMatrix::<f64, NQ, 19>::zeros();
    a.fixed_view_mut::<NQ, NU>(0, 0).copy_from(&model::actuation());
    a.fixed_view_mut::<NQ, 5>(0, NU).copy_from(&d.contact_of(st).j.transpose());
    a.fixed_view_mut::<NQ, 4>(0, NU + 5).copy_from(&d.springs.j.transpose());
    let m = a.transpose() * a + SMatrix::<f64, 19, 19>::identity() * 1e-6;
    let x = m.cholesky()?.solve(&(a.transpose() * d.bias));
    let mut u = [0.0; NU];
    for (o, v) in u.iter_mut().zip(x.iter()) {
        *o = *v;
    }
    u.iter().all(|v| v.is_finite()).then_some(u)
}

/// What one walking tick computed (for the report).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WalkOut {
    /// Torques (N m, protocol order).
    pub tau: [f64; NU],
    /// Outputs y.
    pub y: [f64; NUM_OUTPUTS],
    /// References y_d.
    pub y_d: [f64; NUM_OUTPUTS],
    /// Phase.
    pub s: f64,
    /// Stance.
    pub stance: Stance,
    /// An impact happened this tick (stance switched).
    pub impact: bool,
    /// The impact was the phase time-out.
    pub timeout: bool,
    /// Still shifting the weight before the first step (the stand controller runs).
    pub shifting: bool,
    /// Foot placement held its last value.
    pub footplace_held: bool,
    /// The stance toe motor (protocol index) and its CoP window `[-toe_lim, toe_lim]` (N m).
    pub toe: usize,
    /// Half-width of the stance toe's CoP window (N m).
    pub toe_lim: f64,
    /// Time to the nominal end of the step (s, >= 0).
    pub time_left: f64,
    /// With `walk.pbc`: `∂τ_k/∂τ_toe` of the nine other motors (zero otherwise), for a caller that
    /// replaces the stance toe's torque (the MPC).
    pub toe_sens: [f64; NU],
}

/// The walking controller's state.
#[derive(Debug, Clone, Copy)]
pub struct Walk {
    gait: GaitTable,
    placer: Option<Placer>,
    stance: Stance,
    t_step: f64,
    t_enter: f64,
    e0: [f64; NUM_OUTPUTS],
    need_e0: bool,
    shifting: bool,
    velocity: [f64; 2],
    gravity: [f64; NU],
    mass: f64,
    /// Reference pelvis position `[x, y]` (m, W) and the time it was last advanced (s).
    pos_ref: [f64; 2],
    t_ref: f64,
    /// Pelvis yaw at entry (rad).
    yaw_ref: f64,
    /// The PBC's memory (`walk.pbc`).
    pbc: Pbc,
    /// Scale of the model torques (`walk.strength`; 1 nominal).
    strength: f64,
    /// Per leg `[left, right]`: the sign of d(foot yaw)/d(hip yaw), measured on the model.
    yaw_sign: [f64; 2],
}

/// Per leg `[left, right]` the sign of d(foot yaw)/d(hip yaw) (W, about z), measured on the model's
/// feet: the hip yaw axes are mirror images, so one leg's hip yaw turns its foot against the angle
/// (the left here). The rotation of the foot line toe - heel under +0.1 rad of hip yaw, standing pose.
fn hip_yaw_signs() -> [f64; 2] {
    let mut ws = model::Workspace::new();
    let mut signs = [1.0, -1.0];
    let q0 = VecQ::from_fn(|i, _| if i == 2 { 1.0 } else { 0.0 });
    let line = |ws: &mut model::Workspace, q: &VecQ, st: Stance| {
        model::feet(ws, q).ok().map(|f| match st {
            Stance::Left => f.toe_left - f.heel_left,
            Stance::Right => f.toe_right - f.heel_right,
        })
    };
    for (st, sign) in [Stance::Left, Stance::Right].into_iter().zip(signs.iter_mut()) {
        let k = model::MOTOR_COORDS.get(5 * st.index() + 1).copied().unwrap_or(0); // hip yaw
        let mut q1 = q0;
        if let Some(v) = q1.get_mut(k) {
            *v += 0.1;
        }
        if let (Some(a), Some(b)) = (line(&mut ws, &q0, st), line(&mut ws, &q1, st)) {
            let z = a.x * b.y - a.y * b.x;
            if z.is_finite() && z != 0.0 {
                *sign = z.signum();
            }
        }
    }
    signs
}

impl Walk {
    /// For a terrain's gait table (`None` if its data is malformed).
    pub fn new(terrain: &'static Terrain) -> Option<Walk> {
        let gait = GaitTable::new(terrain).ok()?;
        Some(Walk {
            gait,
            placer: Placer::new(terrain).ok(),
            stance: Stance::Left,
            t_step: 0.0,
            t_enter: 0.0,
            e0: [0.0; NUM_OUTPUTS],
            need_e0: true,
            shifting: true,
            velocity: [0.0; 2],
            gravity: [0.0; NU],
            mass: model::info().total_mass,
            pos_ref: [0.0; 2],
            t_ref: 0.0,
            yaw_ref: 0.0,
            pbc: Pbc::default(),
            strength: 1.0,
            yaw_sign: hip_yaw_signs(),
        })
    }

    /// Enters at `t` (from standing, pelvis yaw `yaw`): first the weight shift onto `first` stance.
    pub fn enter(&mut self, t: f64, first: Stance, yaw: f64) {
        self.yaw_ref = if yaw.is_finite() { yaw } else { 0.0 };
        self.stance = first;
        self.t_enter = t;
        self.t_step = t;
        self.shifting = true;
        self.need_e0 = true;
        self.pbc.reset();
    }

    /// Sets the scale of the model torques (the controller's strength estimate; non-finite: 1).
    pub fn set_strength(&mut self, s: f64) {
        self.strength = if s.is_finite() { s } else { 1.0 };
    }

    /// The stance leg.
    pub fn stance(&self) -> Stance {
        self.stance
    }

    /// Whether still shifting the weight (then the caller runs the stand controller with
    /// [`Walk::shift_target`]).
    pub fn shifting(&self, cfg: &Config, t: f64) -> bool {
        self.shifting && t - self.t_enter < cfg.walk_shift[1]
    }

    /// The CoM target offset `[x, y]` relative to the feet's midpoint during the weight shift.
    pub fn shift_target(&self, cfg: &Config, d: &Dynamics, t: f64) -> [f64; 2] {
        let st = crate::estimator::foot_mid(d, self.stance);
        let mid = (crate::estimator::foot_mid(d, Stance::Left) + crate::estimator::foot_mid(d, Stance::Right)) * 0.5;
        let a = smooth((t - self.t_enter) / cfg.walk_shift[1].max(1e-3));
        [cfg.stand_com_offset[0], a * cfg.walk_shift[0] * (st.y - mid.y)]
    }

    /// Sets the (ramped) velocity command.
    pub fn set_velocity(&mut self, v: [f64; 2]) {
        if v != self.velocity && self.gait.set_velocity(v).is_ok() {
            if let Some(p) = self.placer.as_mut() {
                let _ = p.set_velocity(v);
            }
            self.velocity = v;
        }
    }

    /// Continues the stepping of `other` (march <-> walk): same stance and step clock.
    pub fn continue_from(&mut self, other: &Walk) {
        self.stance = other.stance;
        self.t_step = other.t_step;
        self.t_enter = other.t_enter;
        self.shifting = other.shifting;
        self.e0 = other.e0;
        self.need_e0 = true;
        self.pos_ref = other.pos_ref;
        self.t_ref = other.t_ref;
        self.yaw_ref = other.yaw_ref;
    }

    /// The velocity to aim at: the command plus the position error's correction, clamped to
    /// `walk.position_max`; advances the reference by the command (held within reach).
    fn aim(&mut self, cfg: &Config, e: &EstimateReport, t: f64) -> [f64; 2] {
        let dt = (t - self.t_ref).clamp(0.0, 0.01);
        self.t_ref = t;
        let mut v = self.velocity;
        let vmax = cfg.walk_position_max.max(0.0);
        for (((vk, r), &gain), &pos) in v.iter_mut().zip(self.pos_ref.iter_mut()).zip(&cfg.walk_position_gain).zip(&e.pelvis_pos) {
            *r += *vk * dt;
            let reach = if gain > 0.0 { vmax / gain } else { 0.0 };
            *r = pos + (*r - pos).clamp(-reach, reach);
            if !r.is_finite() {
                *r = pos;
            }
            let c = (gain * (*r - pos)).clamp(-vmax, vmax);
            if c.is_finite() {
                *vk += c;
            }
        }
        v
    }

    /// One tick (after the weight shift).
    // a fixed-size kernel: every index is below 9, 10 or 11, the static sizes of the vectors
    // and matrices indexed (NUM_OUTPUTS = 9 outputs, 9 IK columns)
    #[expect(clippy::indexing_slicing)]
    pub fn tick(&mut self, cfg: &Config, d: &Dynamics, e: &EstimateReport, qd: &VecQ, qd_m: &[f64; NU], t: f64) -> Option<WalkOut> {
        if self.shifting {
            self.shifting = false;
            self.t_step = t;
            self.need_e0 = true;
            // the reference: the pelvis less the weight shift's lateral offset (the feet's midpoint)
            let st = crate::estimator::foot_mid(d, self.stance);
            let mid = (crate::estimator::foot_mid(d, Stance::Left) + crate::estimator::foot_mid(d, Stance::Right)) * 0.5;
            self.pos_ref = [e.pelvis_pos[0], e.pelvis_pos[1] - cfg.walk_shift[0] * (st.y - mid.y)];
            self.t_ref = t;
        }
        let mut out = WalkOut { stance: self.stance, ..WalkOut::default() };
        let period = self.gait.step_time(self.stance);
        if !(period.is_finite() && period > 0.0) {
            return None;
        }
        let mut s = (t - self.t_step) / period;
        // impact: swing spring force after mid-step, or the time-out
        let sw = self.stance.other();
        let f_sw = e.contact_force.get(sw.index()).copied().unwrap_or(0.0);
        if (s > cfg.walk_touchdown_phase && f_sw > cfg.walk_touchdown_n) || s > cfg.walk_phase_timeout {
            out.impact = true;
            out.timeout = s > cfg.walk_phase_timeout;
            self.stance = sw;
            self.t_step = t;
            self.need_e0 = true;
            s = 0.0;
            out.stance = self.stance;
        }
        let st = self.stance;
        let aim = self.aim(cfg, e, t);
        let j = constrained(d, st)?;
        if let Some(g) = single_support_torques(d, st) {
            self.gravity = g.map(|v| self.strength * v);
        }
        let o = d.outputs_of(st);
        let y: SVector<f64, 9> = o.h;
        let ev = self.gait.eval(st, s.min(1.0)).ok()?;
        let mut yd = SVector::<f64, 9>::zeros();
        let mut yd_dot = SVector::<f64, 9>::zeros();
        // the PBC's reference rates include the blends' (the IK's only the gait's, yd_dot)
        let mut yd_dot_all = SVector::<f64, 9>::zeros();
        let mut yd_ddot = SVector::<f64, 9>::zeros();
        let w = 1.0 / period; // ds/dt
        for (k, ev) in ev.iter().enumerate() {
            // y_d = scale * h_d + offset per output (walk.output_scale / output_offset)
            let (a, b) = (cfg.walk_output_scale[k], cfg.walk_output_offset[k]);
            let (mut v, dv) = (a * ev.y + b, a * ev.d1);
            yd_dot_all[k] = dv;
            yd_ddot[k] = a * ev.d2;
            if k == P_Z {
                v += cfg.walk_swing_z_end * smooth((s - 0.5) * 2.0);
                let (d1, d2) = smooth_d((s - 0.5) * 2.0);
                yd_dot_all[k] += cfg.walk_swing_z_end * d1 * 2.0 * w;
                yd_ddot[k] += cfg.walk_swing_z_end * d2 * 4.0 * w * w;
            }
            yd[k] = v;
            yd_dot[k] = dv;
        }
        let (b1, b2) = smooth_d(s); // the placements' blend smooth(s)
        let (b1, b2) = (b1 * w, b2 * w * w);
        // yaw hold: a foot's yaw is the pelvis yaw plus its hip yaw; the stance hip turns the
        // pelvis back toward the entry yaw, the swing foot lands at it
        let e_yaw = (e.rpy[2] - self.yaw_ref).sin().asin();
        if e_yaw.is_finite() {
            let [k_st, k_sw] = cfg.walk_yaw_gain;
            let sign = |leg: Stance| self.yaw_sign.get(leg.index()).copied().unwrap_or(1.0);
            if k_st > 0.0 {
                // the stance foot's yaw ψ + s y is fixed: y_d = y + s k (ψ - ψ_0) turns ψ toward ψ_0
                yd[STANCE_YAW] = y[STANCE_YAW] + sign(st) * (k_st * e_yaw).clamp(-0.3, 0.3);
            }
            // the swing foot lands at ψ + s y_sw: -s k (ψ - ψ_0) of hip yaw turns it toward ψ_0
            yd[SWING_YAW] += -sign(st.other()) * (k_sw * e_yaw).clamp(-0.3, 0.3);
        }
        // both placements measure from the gait's outputs at the end of the step
        let end = self.gait.eval(st, 1.0);
        let time_left = ((1.0 - s) * period).max(0.0);
        // lateral placement: toward the table's y_des over the step
        if cfg.walk_foot_placement > 0.5 {
            if let Some(p) = self.placer.as_mut() {
                let q = Query { stance: st, y: e.com_rel[1], ydot: e.com_vel[1], time_left, vy: aim[1] };
                let (pl, status) = p.step(&q);
                out.footplace_held = matches!(status, crate::foot_placement::Status::Held(_));
                let end = end.as_ref().ok()?;
                let b = smooth(s);
                if let Some(e_py) = end.get(P_Y) {
                    let dy = pl.y_des - e_py.y;
                    yd[P_Y] += b * dy;
                    yd_dot_all[P_Y] += b1 * dy;
                    yd_ddot[P_Y] += b2 * dy;
                }
            }
        }
        // sagittal placement: the ALIP one-step-ahead law toward L_y = m H v_x (DESIGN.md)
        let mut dx = None;
        if cfg.walk_sagittal > 0.5 {
            let h = e.com_rel[2].max(0.3);
            let l_des = self.mass * h * aim[0];
            if let (Some(p), Ok(end)) = (sagittal_placement(e.com_rel[0], e.l[1], h, self.mass, time_left, period, l_des), end.as_ref()) {
                if let Some(ex) = end.get(P_X) {
                    let nominal = cfg.walk_output_scale[P_X] * ex.y + cfg.walk_output_offset[P_X];
                    dx = Some((p - nominal).clamp(-0.4, 0.4));
                }
            }
        } else if cfg.walk_alip_gain != 0.0 {
            // Raibert term: step further along the speed error
            let ev_x = e.com_vel[0] - aim[0];
            if ev_x.is_finite() {
                dx = Some((cfg.walk_alip_gain * ev_x).clamp(-0.4, 0.4));
            }
        }
        if let Some(dx) = dx {
            yd[P_X] += smooth(s) * dx;
            yd_dot_all[P_X] += b1 * dx;
            yd_ddot[P_X] += b2 * dx;
        }
        if self.need_e0 {
            for k in 0..NUM_OUTPUTS {
                self.e0[k] = y[k] - yd[k];
            }
            self.need_e0 = false;
        }
        let fade = 1.0 - smooth(2.0 * s);
        let (f1, f2) = smooth_d(2.0 * s);
        for k in 0..NUM_OUTPUTS {
            yd[k] += fade * self.e0[k];
            yd_dot_all[k] -= f1 * 2.0 * w * self.e0[k];
            yd_ddot[k] -= f2 * 4.0 * w * w * self.e0[k];
        }
        // stance toe: a fraction of the static torque plus the L feedback within the CoP window
        let toe = 5 * st.index() + 4;
        let (toe_p, heel_p) = match st {
            Stance::Left => (d.feet.toe_left, d.feet.heel_left),
            Stance::Right => (d.feet.toe_right, d.feet.heel_right),
        };
        let half = 0.5 * (toe_p - heel_p).norm() + crate::estimator::FOOT_RADIUS;
        let fz = e.contact_force.get(st.index()).copied().unwrap_or(0.0).max(0.0);
        let lim = cfg.stand_cop_margin * fz * half;
        let l_des = self.mass * e.com_rel[2] * aim[0];
        let [c_static, k_l] = cfg.walk_toe;
        let fb = k_l * (l_des - e.l[1]);
        let u_toe = (c_static * self.gravity.get(toe).copied().unwrap_or(0.0) + if fb.is_finite() { fb } else { 0.0 }).clamp(-lim, lim);
        let mut tau = if cfg.walk_pbc > 0.5 {
            // PBC (eq. y_law) of the nine outputs, the stance toe given. walk.pbc 1: the output-space
            // loop as written; 2: its model part only (K_P = K_D = 0: u₉ = A₉⁻¹ (ÿ_d - D̄⁻¹ C̄ ė - b₀ -
            // a_toe τ_toe), C̄ ė kept for passivity), the feedback collocated at the motors
            // (docs/controller.md, "PBC")
            let collocated = cfg.walk_pbc > 1.5;
            let mut x = PbcIn {
                stance: st,
                y_d: [0.0; NUM_OUTPUTS],
                yd_dot: [0.0; NUM_OUTPUTS],
                yd_ddot: [0.0; NUM_OUTPUTS],
                kp: if collocated { [0.0; NUM_OUTPUTS] } else { cfg.walk_pbc_kp },
                kd: if collocated { [0.0; NUM_OUTPUTS] } else { cfg.walk_pbc_kd },
                e_max: cfg.walk_pbc_e_max,
                tau_toe: u_toe,
                t,
            };
            for k in 0..NUM_OUTPUTS {
                x.y_d[k] = yd[k];
                x.yd_dot[k] = yd_dot_all[k];
                x.yd_ddot[k] = yd_ddot[k];
            }
            let p = pbc(&mut self.pbc, d, qd, &x)?;
            out.toe_sens = p.toe_sens;
            let mut u = p.u;
            for (k, o) in u.iter_mut().enumerate() {
                if k != toe {
                    *o *= self.strength;
                }
            }
            if collocated {
                // + K_P δ + K_D (J₉⁻¹ ẏ_d - q̇_m): the IK path's motor PD without its gravity term
                let fb = self.ik_torques(cfg, &j, toe, &y, &yd, &yd_dot, qd_m, u_toe)?;
                for (k, (o, f)) in u.iter_mut().zip(fb).enumerate() {
                    if k != toe {
                        *o += f - self.gravity.get(k).copied().unwrap_or(0.0);
                    }
                }
            }
            u
        } else {
            self.ik_torques(cfg, &j, toe, &y, &yd, &yd_dot, qd_m, u_toe)?
        };
        if cfg.walk_yaw_friction > 0.0 {
            // the stance foot carries at most μ_t F_z ℓ of yaw moment: more turns the foot, not the pelvis
            let m = cfg.walk_yaw_friction * fz * half;
            if let Some(t) = tau.get_mut(5 * st.index() + 1) {
                *t = t.clamp(-m, m);
            }
        }
        out.tau = tau;
        out.toe = toe;
        out.toe_lim = lim;
        out.time_left = time_left;
        for k in 0..NUM_OUTPUTS {
            out.y[k] = y[k];
            out.y_d[k] = yd[k];
        }
        out.s = s;
        Some(out)
    }

    /// Collocated motor PD on IK targets over the nine motors other than the stance toe:
    /// `δ = J_9⁻¹ (y_d - y)` (weighted by `walk.output_gain`, clamped per motor), `τ = K_P δ +
    /// K_D (J_9⁻¹ ẏ_d - q̇_m) + u_g`; the stance toe gets `u_toe`.
    // a fixed-size kernel: every index is below 9 or 10, the static sizes indexed
    #[expect(clippy::indexing_slicing, clippy::too_many_arguments)]
    fn ik_torques(
        &self,
        cfg: &Config,
        j: &SMatrix<f64, 9, 10>,
        toe: usize,
        y: &SVector<f64, 9>,
        yd: &SVector<f64, 9>,
        yd_dot: &SVector<f64, 9>,
        qd_m: &[f64; NU],
        u_toe: f64,
    ) -> Option<[f64; NU]> {
        let mut j9 = SMatrix::<f64, 9, 9>::zeros();
        let mut cols = [0usize; 9];
        let mut c = 0;
        for k in 0..NU {
            if k == toe {
                continue;
            }
            if let Some(slot) = cols.get_mut(c) {
                *slot = k;
            }
            j9.set_column(c, &j.column(k));
            c += 1;
        }
        let lu = j9.lu();
        let mut err = yd - y;
        for (x, g) in err.iter_mut().zip(&cfg.walk_output_gain) {
            *x *= g;
        }
        let delta = lu.solve(&err)?;
        let vdes = lu.solve(yd_dot)?;
        let mut tau = [0.0; NU];
        for (c, &k) in cols.iter().enumerate() {
            let m = k % 5;
            let kp = cfg.walk_kp.get(m).copied().unwrap_or(0.0);
            let kd = cfg.walk_kd.get(m).copied().unwrap_or(0.0);
            let dq = delta[c].clamp(-cfg.walk_max_correction, cfg.walk_max_correction);
            let v = qd_m.get(k).copied().unwrap_or(0.0);
            if let Some(o) = tau.get_mut(k) {
                *o = kp * dq + kd * (vdes[c] - v) + self.gravity.get(k).copied().unwrap_or(0.0);
            }
        }
        if let Some(o) = tau.get_mut(toe) {
            *o = u_toe;
        }
        Some(tau)
    }
}
