//! The stance-ankle MPC in the walking loop (`walk.mpc` 1; `mtc::mpc`, docs/mpc.md): per
//! single-support tick, the orbit at the ramped command, `x_0 = [θ_c, L_y]` from the estimator,
//! the time to impact, the selected impact map and the CoP window as the torque bounds, one
//! warm-started solve within `walk.mpc_sweeps`; `tau()[0]` is the stance toe torque (model sign:
//! the toe motor's torque acts on the robot as the ankle torque τ of eq. newALIP, measured in
//! closed loop, docs/controller.md).
//!
//! Reference: the controller's gaits walk with the CoM over the foot-line midpoint on average (the
//! ALIP placement's orbit, θ_c symmetric about 0), the gait's orbit is offset (its step mean of
//! θ_c is -0.048 rad on flat at 0 and 0.5 m/s, r_c 0.92 m against the robot's 0.86 m). With
//! `walk.mpc_recenter` 1 the measured θ_c is shifted by the orbit's step mean before the solve, so
//! the MPC tracks the orbit's shape and L about the robot's mean; the orbit's L is scaled by
//! `walk.mpc_l_scale` (0: the CoM height over the orbit's mean r_c, L ∝ r for one speed).
use super::Config;
use crate::impact::ImpactMap;
use crate::mpc::{Mpc, Status, N};
use crate::terrain::Terrain;

/// Smallest time to impact handed to the MPC (s): past the nominal step the impact is "now".
pub const T_IMP_FLOOR: f64 = 0.005;

/// The controller's MPC and what it keeps between ticks.
#[derive(Debug, Clone)]
pub struct Ankle {
    mpc: Mpc,
    velocity: [f64; 2],
    ready: bool,
    theta_mean: f64,
    r_mean: f64,
    /// The step's θ_c shift (`walk.mpc_recenter` 2), `None` until the step's first solve.
    step_shift: Option<f64>,
    x_pre: Option<[f64; 2]>,
}

/// What one tick hands the MPC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnkleIn {
    /// The ramped command `[vx, vy]` (m/s; march: 0).
    pub velocity: [f64; 2],
    /// Estimated θ_c (rad).
    pub theta_c: f64,
    /// Estimated L_y about the stance contact (N m s).
    pub l: f64,
    /// Time to the nominal impact (s; raised to [`T_IMP_FLOOR`]).
    pub t_imp: f64,
    /// The torque window `[-lim, lim]` (N m, the stance foot's CoP window).
    pub lim: f64,
    /// The CoM height over the stance contact (m; for `walk.mpc_l_scale` 0).
    pub h: f64,
}

/// One tick's outcome: the report's code (1 optimal, 2 budget, 3 failed) and the torque
/// (`None`: fall back to the toe law).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnkleOut {
    /// `Report::mpc_status` code.
    pub status: u8,
    /// `tau()[0]` (N m) when usable.
    pub tau: Option<f64>,
}

impl Ankle {
    /// The MPC of `terrain` (`None` if its data is malformed). Allocates nothing after this.
    pub fn new(terrain: &'static Terrain) -> Option<Ankle> {
        let mpc = Mpc::new(terrain).ok()?;
        Some(Ankle { mpc, velocity: [f64::NAN; 2], ready: false, theta_mean: 0.0, r_mean: 1.0, step_shift: None, x_pre: None })
    }

    /// The orbit's step mean of θ_c (rad) at the last command.
    pub fn theta_mean(&self) -> f64 {
        self.theta_mean
    }

    /// The MPC (for tests and tools).
    pub fn mpc(&self) -> &Mpc {
        &self.mpc
    }

    /// Forgets the warm start's pre-impact prediction (a new step or mode).
    pub fn reset(&mut self) {
        self.x_pre = None;
        self.step_shift = None;
    }

    /// One solve for the tick's [`AnkleIn`] with the impact map `map`.
    pub fn solve(&mut self, cfg: &Config, x: &AnkleIn, map: ImpactMap) -> AnkleOut {
        const FAILED: AnkleOut = AnkleOut { status: 3, tau: None };
        let AnkleIn { velocity: v, theta_c, l, t_imp, lim, h } = *x;
        if v != self.velocity || !self.ready {
            self.ready = self.mpc.set_velocity(v).is_ok();
            self.velocity = v;
            let rows = &self.mpc.orbit().rows;
            let n = rows.len().max(1) as f64;
            self.theta_mean = rows.iter().map(|r| r[1]).sum::<f64>() / n;
            self.r_mean = rows.iter().map(|r| r[0]).sum::<f64>() / n;
        }
        let budget = cfg.walk_mpc_sweeps;
        if !self.ready || budget.is_nan() || budget < 1.0 {
            return FAILED; // no orbit, or no sweep allowed (budget 0): the toe law
        }
        let t_imp = t_imp.max(T_IMP_FLOOR);
        let shift = if cfg.walk_mpc_recenter > 1.5 {
            // the orbit's θ_c at this time of the step, less the measured θ_c at the step's first solve
            let orbit = self.mpc.orbit();
            let s = orbit.at(orbit.t_step - t_imp.min(orbit.t_step))[1] - theta_c;
            *self.step_shift.get_or_insert(if s.is_finite() { s } else { 0.0 })
        } else if cfg.walk_mpc_recenter > 0.5 {
            self.theta_mean
        } else {
            0.0
        };
        // the robot's L_y is compared with the orbit's scaled by k: the MPC sees L / k
        let k = if cfg.walk_mpc_l_scale > 0.0 { cfg.walk_mpc_l_scale } else { h / self.r_mean };
        let l = if k.is_finite() && k > 0.1 { l / k } else { l };
        let mut p = self.mpc.params(theta_c + shift, l, t_imp, map, self.x_pre);
        if lim.is_finite() {
            p.u_min = p.u_min.max(-lim.abs()); // u_min <= u_k <= u_max (eq. QP), within the CoP window
            p.u_max = p.u_max.min(lim.abs());
        }
        let status = self.mpc.solve_warm(&p, budget.min(1000.0) as usize);
        let code = match status {
            Status::Optimal => 1,
            Status::BudgetExhausted => 2,
            Status::Failed(_) => 3,
        };
        let tau = self.mpc.tau().first().copied().filter(|u| u.is_finite());
        if !status.usable() || tau.is_none() {
            self.x_pre = None;
            return FAILED;
        }
        let k = self.mpc.qp().k_imp().min(N);
        self.x_pre = self.mpc.x().get(k).copied().filter(|x| x.iter().all(|v| v.is_finite()));
        AnkleOut { status: code, tau }
    }
}
