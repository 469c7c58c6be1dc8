//! The stance-ankle MPC offline: both solvers side by side (the core's Riccati active set and the
//! paper's CasADi sqpmethod + qrqp [`reference`]), the dense standard form of the QP
//! ([`standard`]) and deterministic random cases for tests and benchmarks.
//!
//! Units: θ_c rad, L N m s, τ N m (stance ankle, about the contact point), times s.
pub mod reference;
pub mod standard;

use mtc::impact::ImpactMap;
use mtc::mpc::problem::{Consts, Params, QpData};
pub use mtc::mpc::Status;

/// Which solver to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverKind {
    /// The core's Riccati-based active set ([`mtc::mpc::active_set`]).
    #[default]
    Default,
    /// CasADi sqpmethod + qrqp generated C ([`reference`]).
    Reference,
}

/// The MPC of one terrain with both solvers: the core's [`mtc::mpc::Mpc`] (data evaluation and
/// the Riccati solver) and the reference solver's workspace.
pub struct Mpc {
    /// The core MPC (constants, the last QP, the Riccati solver).
    pub core: mtc::mpc::Mpc,
    /// Reference solver (workspace and result).
    pub reference: reference::Reference,
}

impl Mpc {
    /// Set-up (allocates): the MPC of a compiled-in terrain.
    pub fn new(terrain: &str) -> Result<Mpc, String> {
        let core = mtc::mpc::Mpc::new(terrain)?;
        let reference = reference::Reference::new(core.consts.n).map_err(|m| format!("terrain {terrain:?}: {m}"))?;
        Ok(Mpc { core, reference })
    }

    /// Terrain name.
    pub fn name(&self) -> &'static str {
        self.core.name
    }

    /// Terrain constants.
    pub fn consts(&self) -> &Consts {
        &self.core.consts
    }

    /// The last evaluated QP.
    pub fn qp(&self) -> &QpData {
        &self.core.qp
    }

    /// See [`mtc::mpc::Mpc::params`].
    pub fn params(&self, theta_c: f64, l: f64, t_imp: f64, map: ImpactMap, x_pre: Option<[f64; 2]>) -> Params {
        self.core.params(theta_c, l, t_imp, map, x_pre)
    }

    /// One tick: evaluates the data and solves with `kind`.
    pub fn solve(&mut self, kind: SolverKind, p: &Params) -> Status {
        let s = self.eval_data(p);
        if s != Status::Optimal {
            return s;
        }
        self.solve_data(kind)
    }

    /// Evaluates the generated problem data (both solvers' torques zeroed when it fails).
    pub fn eval_data(&mut self, p: &Params) -> Status {
        let s = self.core.eval_data(p);
        if s != Status::Optimal {
            self.reference.tau.iter_mut().for_each(|t| *t = 0.0);
        }
        s
    }

    /// Solves the last evaluated QP with `kind`.
    pub fn solve_data(&mut self, kind: SolverKind) -> Status {
        match kind {
            SolverKind::Default => self.core.solve_data(),
            SolverKind::Reference => self.reference.solve(&self.core.qp),
        }
    }

    /// The torque sequence of the last solve by `kind` (N m).
    pub fn tau(&self, kind: SolverKind) -> &[f64] {
        match kind {
            SolverKind::Default => self.core.tau(),
            SolverKind::Reference => &self.reference.tau,
        }
    }

    /// Predicted states `x_0..x_N` of the last solve by `kind`.
    pub fn x(&self, kind: SolverKind) -> &[[f64; 2]] {
        match kind {
            SolverKind::Default => self.core.x(),
            SolverKind::Reference => &self.reference.x,
        }
    }

    /// Predicted state just after impact of the last solve by `kind`.
    pub fn x_imp(&self, kind: SolverKind) -> [f64; 2] {
        match kind {
            SolverKind::Default => self.core.default.x_imp,
            SolverKind::Reference => self.reference.x_imp,
        }
    }
}

/// Deterministic random feasible cases around the nominal orbit (for tests and benchmarks):
/// θ_c and L perturbed about the orbit's pre-impact/post-impact range, time to impact in
/// `[0, 1.1 T]`, and in about a third of the cases tighter torque bounds so bounds are active.
/// Allocates (offline use).
pub fn random_cases(c: &Consts, count: usize, seed: u64) -> Vec<Params> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut rnd = move || {
        // xorshift64*
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(2685821657736338717) >> 11) as f64 / (1u64 << 53) as f64
    };
    let (tp, tm) = (c.nominal.plus[0], c.nominal.minus[0]);
    let (lp, lm) = (c.nominal.plus[1], c.nominal.minus[1]);
    (0..count)
        .map(|i| {
            let t_imp = 1.1 * c.t_step * rnd();
            let frac = (1.0 - t_imp / c.t_step).clamp(0.0, 1.0);
            let theta = tp + (tm - tp) * frac + 0.15 * (2.0 * rnd() - 1.0);
            let l = lp + (lm - lp) * frac + 10.0 * (2.0 * rnd() - 1.0);
            let (u_min, u_max) = if i % 3 == 0 { (-5.0 - 20.0 * rnd(), 5.0 + 20.0 * rnd()) } else { (c.u_min, c.u_max) };
            Params { theta_c: theta, l, t_imp, u_min, u_max, map: c.linearized }
        })
        .collect()
}
