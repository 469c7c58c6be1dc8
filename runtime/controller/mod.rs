//! The walking controller's 2 kHz tick: [`Controller::tick`] turns one decoded robot packet
//! (model coordinates, `mtc::robot_state`) and the user's command into the ten motor torques
//! and a [`Report`]. No I/O, no allocation after [`Controller::new`], never panics; every
//! fault is mapped to a safe action and counted (`mtc::supervisor`, docs/controller.md).
//!
//! Per tick: input checks (hold the last good state; 3 bad in a row: damping) → radio
//! overrides → estimator (`mtc::estimator`, model evaluated once) → fall check → mode
//! (`damping`, `stand`, `march`, `walk`) → torques → 20 ms blend after a mode switch →
//! static limits and the motor torque-speed envelope (`mtc::robot::clamp_torque`), always
//! last.
pub mod ankle;
mod config;
pub mod stand;
mod types;
pub mod walk;

pub use config::{Config, ConfigError, Values};
pub use types::{DampingReason, EstimateReport, Events, Mode, Report, UserCommand};

use crate::estimator::{Estimator, EstimatorConfig};
use crate::fault::FaultCounters;
use crate::model::{self, Dynamics, Workspace, NU};
use crate::robot::CONTROL_PERIOD_S;
use crate::robot_state::{Command, RobotState, MOTOR_JOINT};
use crate::supervisor::{radio_override, Supervisor};
use crate::terrain::Terrain;
use crate::{Fault, Stance};

/// The controller (all memory allocated in [`Controller::new`]).
pub struct Controller {
    terrain: &'static Terrain,
    cfg: Config,
    ws: Box<Workspace>,
    dynamics: Box<Dynamics>,
    est: Estimator,
    sup: Supervisor,
    stand: stand::Stand,
    last: RobotState,
    have_state: bool,
    mode: Mode,
    blend_from: [f64; NU],
    blend_t0: f64,
    last_tau: [f64; NU],
    q_m: [f64; NU],
    qd_m: [f64; NU],
    faults: FaultCounters,
    events: Events,
    report: Report,
    silent: bool,
    impact_map: crate::impact::ImpactMap,
    ankle: Option<Box<ankle::Ankle>>,
    walk: Option<walk::Walk>,
    march: Option<walk::Walk>,
    t_mode: f64,
    velocity: [f64; 2],
    last_t: f64,
    leave_at_impact: bool,
    /// Strength estimate (`walk.strength`): needed over modelled static torque while standing.
    strength: f64,
}

impl core::fmt::Debug for Controller {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Controller").field("terrain", &self.terrain.name).field("mode", &self.mode).finish_non_exhaustive()
    }
}

/// Model coordinate of motor `k` (protocol order).
fn motor_coord(k: usize) -> usize {
    model::MOTOR_COORDS.get(k).copied().unwrap_or(0)
}

impl Controller {
    /// A controller for a compiled-in terrain. `Err`: the terrain's data is malformed
    /// (`ModelOutput` never; `GaitInput` for a bad terrain).
    pub fn new(terrain: &'static Terrain, config: Config) -> Result<Controller, Fault> {
        terrain.check().map_err(|_| Fault::GaitInput)?;
        let mass = terrain.gaits.first().map_or(31.9, |g| g.orbit.mass);
        let ecfg = EstimatorConfig {
            contact_on_n: config.contact_on_n,
            contact_off_n: config.contact_off_n,
            accel_noise: config.accel_noise,
            kin_noise: config.kin_noise,
            l_noise: config.l_noise,
            motor_velocity_hz: config.motor_velocity_hz,
            mass,
        };
        Ok(Controller {
            terrain,
            cfg: config,
            ws: Workspace::new(),
            dynamics: Box::default(),
            est: Estimator::new(ecfg, CONTROL_PERIOD_S),
            sup: Supervisor::default(),
            stand: stand::Stand::default(),
            last: RobotState::default(),
            have_state: false,
            mode: Mode::Damping,
            blend_from: [0.0; NU],
            blend_t0: f64::NEG_INFINITY,
            last_tau: [0.0; NU],
            q_m: [0.0; NU],
            qd_m: [0.0; NU],
            faults: FaultCounters::default(),
            events: Events::default(),
            report: Report::default(),
            silent: false,
            impact_map: crate::impact::ImpactMap::Linearized,
            ankle: ankle::Ankle::new(terrain).map(Box::new),
            walk: walk::Walk::new(terrain),
            march: crate::terrain::find("march").ok().and_then(walk::Walk::new).or_else(|| walk::Walk::new(terrain)),
            t_mode: 0.0,
            velocity: [0.0; 2],
            last_t: 0.0,
            leave_at_impact: false,
            strength: 1.0,
        })
    }

    /// Selects the impact map the MPC's post-impact reference goes through.
    pub fn set_impact_map(&mut self, map: crate::impact::ImpactMap) {
        self.impact_map = map;
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// The terrain.
    pub fn terrain(&self) -> &'static Terrain {
        self.terrain
    }

    /// The last report.
    pub fn report(&self) -> &Report {
        &self.report
    }

    /// One 2 kHz step. `input`: `Ok(&state)` for a valid decoded packet, `Err(fault)` for a bad
    /// one (NaN, size, out of range...); `t`: monotonic seconds. No I/O, no allocation, never
    /// panics.
    pub fn tick(&mut self, input: Result<&RobotState, Fault>, t: f64, cmd: &UserCommand) -> (Command, Report) {
        self.silent = false;
        let good = match input {
            Ok(s) => match s.check() {
                Ok(()) => {
                    self.last = *s;
                    self.have_state = true;
                    self.sup.good();
                    true
                }
                Err(f) => {
                    self.faults.count(f);
                    false
                }
            },
            Err(f) => {
                self.faults.count(f);
                false
            }
        };
        if !good {
            self.events.held = self.events.held.saturating_add(1);
            if self.sup.bad(&self.cfg) {
                self.events.bad_input_damping = self.events.bad_input_damping.saturating_add(1);
            }
        }
        let requested = if self.have_state { radio_override(cmd, &self.last, &self.cfg) } else { *cmd };
        let sto = self.have_state && self.last.safe_torque_off;
        if sto {
            self.events.safe_torque_off = self.events.safe_torque_off.saturating_add(1);
            self.sup.latch(types::DampingReason::SafeTorqueOff);
        }
        // estimator (only on fresh data; a held state keeps the last estimate)
        if good {
            self.est.measure(&self.last);
            for k in 0..NU {
                let i = motor_coord(k);
                if let (Some(q), Some(v)) = (self.q_m.get_mut(k), self.qd_m.get_mut(k)) {
                    *q = self.est.q.get(i).copied().unwrap_or(0.0);
                    *v = self.est.qd.get(i).copied().unwrap_or(0.0);
                }
            }
            match model::evaluate(&mut self.ws, &self.est.q, &self.est.qd, &mut self.dynamics) {
                Ok(()) => {
                    let st = match self.mode {
                        Mode::March | Mode::Walk if self.report.s > 0.0 => Some(self.report.stance),
                        _ => None,
                    };
                    self.est.update(&self.dynamics, self.last.accel, st);
                }
                Err(f) => {
                    self.faults.count(f);
                    self.sup.latch(types::DampingReason::Model);
                }
            }
        }
        // fall: tilt or pelvis height, while the robot is controlled
        let e = *self.est.report();
        if self.have_state && self.mode != Mode::Damping {
            let [roll, pitch, _] = e.rpy;
            let tilt = (roll.cos() * pitch.cos()).clamp(-1.0, 1.0).acos();
            if tilt > self.cfg.fall_tilt_rad || e.pelvis_pos[2] < self.cfg.fall_height_m {
                if !self.sup.fell {
                    self.events.fall = self.events.fall.saturating_add(1);
                }
                self.sup.fell = true;
                self.sup.latch(types::DampingReason::Fall);
            }
        }
        let cause = sto || !good;
        let mut mode = self.sup.mode(requested.mode, cause);
        if !self.have_state {
            mode = Mode::Damping;
        }
        // march / walk only from standing (after its ramp); stand first otherwise
        if matches!(mode, Mode::March | Mode::Walk) && self.mode == Mode::Damping {
            mode = Mode::Stand;
        }
        if matches!(mode, Mode::March | Mode::Walk) && self.mode == Mode::Stand && t - self.t_mode < self.cfg.stand_ramp_s {
            mode = Mode::Stand;
        }
        // leaving march / walk for stand: at the next impact
        let stepping = matches!(self.mode, Mode::March | Mode::Walk);
        if stepping && mode == Mode::Stand {
            mode = self.mode;
            self.leave_at_impact = true;
        } else {
            self.leave_at_impact = false;
        }
        // the velocity command, acceleration-limited
        let target = if requested.mode == Mode::Walk { requested.velocity } else { [0.0; 2] };
        let dt = (t - self.last_t).clamp(0.0, 0.01);
        self.last_t = t;
        for ((v, g), a) in self.velocity.iter_mut().zip(target).zip(self.cfg.walk_accel_limit) {
            if g.is_finite() {
                *v += (g - *v).clamp(-a * dt, a * dt);
            }
        }
        if mode != self.mode {
            self.enter(mode, t);
        }
        self.report.mpc_status = 0; // set again when the MPC runs this tick
        self.report.mpc_tau = 0.0;
        let raw = match mode {
            Mode::Damping => self.damping(),
            Mode::Stand => self.stand_torques(t, None),
            Mode::March | Mode::Walk => self.step_torques(mode, t),
        };
        let mode = self.mode;
        let tau = self.finish(raw, t, mode);
        self.report.velocity = self.velocity;
        self.report_tick(t, mode, requested.mode, good, tau)
    }

    /// The command to send before the first packet (the process sends first): zero torques
    /// (damping with no state yet). Counts nothing.
    pub fn first_command(&self) -> Command {
        Command::default()
    }

    /// Called by the process when no packet came for a while (silence): damping. With no fresh
    /// velocity the damping torque is zero (the robot is passive until packets return).
    pub fn silence(&mut self, t: f64) -> (Command, Report) {
        if !self.silent {
            self.events.silence = self.events.silence.saturating_add(1);
            self.faults.count(Fault::Timeout);
        }
        self.silent = true;
        self.sup.latch(types::DampingReason::Silence);
        if self.mode != Mode::Damping {
            self.enter(Mode::Damping, t);
        }
        let requested = self.report.requested;
        self.report_tick(t, Mode::Damping, requested, false, [0.0; NU])
    }

    fn enter(&mut self, mode: Mode, t: f64) {
        self.blend_from = self.last_tau;
        self.blend_t0 = if mode == Mode::Damping { f64::NEG_INFINITY } else { t };
        let from = self.mode;
        match mode {
            Mode::Stand => self.stand.enter(&self.q_m, t, self.est.report()),
            Mode::March | Mode::Walk => {
                let (this, other) = if mode == Mode::Walk { (&mut self.walk, &self.march) } else { (&mut self.march, &self.walk) };
                if let Some(w) = this.as_mut() {
                    w.set_strength(if self.cfg.walk_strength > 0.5 { self.strength } else { 1.0 });
                    match (from, other) {
                        (Mode::March | Mode::Walk, Some(o)) => w.continue_from(o),
                        _ => w.enter(t, Stance::Left, self.est.report().rpy[2]),
                    }
                }
                if !matches!(from, Mode::March | Mode::Walk) {
                    if let Some(a) = self.ankle.as_mut() {
                        a.reset();
                    }
                    self.stand.enter(&self.q_m, t, self.est.report());
                }
            }
            Mode::Damping => {}
        }
        self.t_mode = t;
        self.mode = mode;
    }

    fn stand_torques(&mut self, t: f64, com_target: Option<[f64; 2]>) -> [f64; NU] {
        let r = self.est.qd.fixed_rows::<3>(3);
        let rates = [r.x, r.y, r.z];
        let e = *self.est.report();
        let mut cfg = self.cfg;
        if let Some(c) = com_target {
            cfg.stand_com_offset = c;
        }
        let tau = self.stand.torques(&cfg, &self.dynamics, &e, rates, &self.q_m, &self.qd_m, t);
        if com_target.is_none() && self.mode == Mode::Stand && t - self.t_mode > cfg.walk_strength_tau {
            self.update_strength(&tau);
        }
        tau
    }

    /// The strength estimate (`walk.strength`): while standing (after `walk.strength_tau` s), the hip pitch and
    /// knee torques commanded over the model's static ones, low-passed over `walk.strength_tau`.
    fn update_strength(&mut self, tau: &[f64; NU]) {
        let g = self.stand.gravity();
        let (mut num, mut den) = (0.0, 0.0);
        for k in [2usize, 3, 7, 8] {
            num += tau.get(k).copied().unwrap_or(0.0).abs();
            den += (self.cfg.stand_gravity * g.get(k).copied().unwrap_or(0.0)).abs();
        }
        let [lo, hi] = self.cfg.walk_strength_range;
        if den > 1.0 && num.is_finite() && lo <= hi {
            let a = (CONTROL_PERIOD_S / self.cfg.walk_strength_tau.max(CONTROL_PERIOD_S)).min(1.0);
            self.strength = (self.strength + a * (num / den - self.strength)).clamp(lo, hi);
        }
    }

    fn step_torques(&mut self, mode: Mode, t: f64) -> [f64; NU] {
        let v = if mode == Mode::Walk { self.velocity } else { [0.0; 2] };
        let w = if mode == Mode::Walk { self.walk.as_mut() } else { self.march.as_mut() };
        let Some(w) = w else {
            return self.stand_torques(t, None);
        };
        w.set_velocity(v);
        if w.shifting(&self.cfg, t) {
            let target = w.shift_target(&self.cfg, &self.dynamics, t);
            self.report.stance = w.stance();
            self.report.s = 0.0;
            return self.stand_torques(t, Some(target));
        }
        let e = *self.est.report();
        match w.tick(&self.cfg, &self.dynamics, &e, &self.est.qd, &self.qd_m, t) {
            Some(mut o) => {
                // walk.mpc 1: march and walk, 2: walk only (the march keeps the toe law)
                let mpc = self.cfg.walk_mpc;
                if mpc > 0.5 && (mpc <= 1.5 || mode == Mode::Walk) {
                    // the stance toe from the MPC (eq. QP), the toe law as the fallback
                    let out = match self.ankle.as_mut() {
                        Some(a) => {
                            if o.impact {
                                a.reset();
                            }
                            let x = ankle::AnkleIn {
                                velocity: v,
                                theta_c: e.theta_c,
                                l: e.l[1],
                                t_imp: o.time_left,
                                lim: o.toe_lim,
                                h: e.com_rel[2],
                            };
                            a.solve(&self.cfg, &x, self.impact_map)
                        }
                        None => ankle::AnkleOut { status: 3, tau: None },
                    };
                    self.report.mpc_status = out.status;
                    self.report.mpc_tau = out.tau.unwrap_or(0.0);
                    match (out.tau, o.tau.get(o.toe).copied()) {
                        (Some(u), Some(old)) => {
                            let u = u.clamp(-o.toe_lim.abs(), o.toe_lim.abs());
                            // the PBC's nine follow the new toe torque (zero sensitivities otherwise)
                            for (x, s) in o.tau.iter_mut().zip(o.toe_sens.iter()) {
                                *x += s * (u - old);
                            }
                            if let Some(x) = o.tau.get_mut(o.toe) {
                                *x = u;
                            }
                        }
                        _ => self.events.mpc_fallback = self.events.mpc_fallback.saturating_add(1),
                    }
                }
                if o.impact {
                    self.events.impacts = self.events.impacts.saturating_add(1);
                    if o.timeout {
                        self.events.impact_timeouts = self.events.impact_timeouts.saturating_add(1);
                    }
                    self.est.relabel();
                    self.blend_from = self.last_tau;
                    self.blend_t0 = t;
                    if self.leave_at_impact {
                        self.enter(Mode::Stand, t);
                    }
                }
                if o.footplace_held {
                    self.events.footplace_held = self.events.footplace_held.saturating_add(1);
                }
                let r = &mut self.report;
                r.stance = o.stance;
                r.s = o.s;
                r.y = o.y;
                r.y_d = o.y_d;
                o.tau
            }
            None => {
                self.faults.count(Fault::ModelOutput);
                self.stand_torques(t, None)
            }
        }
    }

    /// Joint-side motor damping.
    fn damping(&self) -> [f64; NU] {
        let mut tau = [0.0; NU];
        for (k, o) in tau.iter_mut().enumerate() {
            let kd = self.cfg.damping_kd.get(k % 5).copied().unwrap_or(0.0);
            *o = -kd * self.qd_m.get(k).copied().unwrap_or(0.0);
        }
        tau
    }

    /// Blend after a switch, then the static limits and the torque-speed envelope.
    fn finish(&mut self, raw: [f64; NU], t: f64, mode: Mode) -> [f64; NU] {
        let mut tau = raw;
        let a = if self.cfg.blend_s > 0.0 { ((t - self.blend_t0) / self.cfg.blend_s).clamp(0.0, 1.0) } else { 1.0 };
        if mode != Mode::Damping && a < 1.0 {
            for (o, f) in tau.iter_mut().zip(&self.blend_from) {
                *o = a * *o + (1.0 - a) * f;
            }
        }
        let mut limited = false;
        for (k, o) in tau.iter_mut().enumerate() {
            let w = self.qd_m.get(k).copied().unwrap_or(0.0);
            let c = crate::robot::clamp_torque(k, *o, w);
            limited |= c != *o;
            *o = c;
        }
        if limited {
            self.events.torque_limited = self.events.torque_limited.saturating_add(1);
        }
        self.last_tau = tau;
        tau
    }

    fn report_tick(&mut self, t: f64, mode: Mode, requested: Mode, good: bool, tau: [f64; NU]) -> (Command, Report) {
        let r = &mut self.report;
        r.t = t;
        r.mode = mode;
        r.requested = requested;
        r.damping_reason = self.sup.latch;
        r.tau = tau;
        r.estimate = *self.est.report();
        r.faults = self.faults;
        r.events = self.events;
        r.fell = self.sup.fell;
        r.input_ok = good;
        if !matches!(mode, Mode::March | Mode::Walk) {
            r.mpc_status = 0;
            r.mpc_tau = 0.0;
            r.stance = Stance::Left;
            r.s = 0.0;
        }
        let mut telemetry = [0i16; 9];
        telemetry[0] = i16::from(mode.index());
        telemetry[1] = i16::from(r.damping_reason.index());
        let cmd = Command { torque: tau, telemetry };
        (cmd, *r)
    }

    /// Motor positions (model convention, protocol order) of the last good state.
    pub fn motor_positions(&self) -> &[f64; NU] {
        &self.q_m
    }

    /// Motor velocities (2-tick encoder difference).
    pub fn motor_velocities(&self) -> &[f64; NU] {
        &self.qd_m
    }

    /// Index of motor `k` within a leg's joints (hip roll, yaw, pitch, knee, toe).
    pub fn motor_joint(k: usize) -> usize {
        MOTOR_JOINT.get(k % 5).copied().unwrap_or(0)
    }
}
