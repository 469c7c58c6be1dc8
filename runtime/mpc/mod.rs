//! Stance-ankle MPC (paper section "Model Predictive Control using Quadratic Programming";
//! eqs. newALIP, x_error, QP; formulation in docs/mpc.md and codegen/mtc_codegen/mpc.py).
//!
//! Per terrain, generated C gives the problem data of one tick ([`problem::DataEval`]) and the
//! paper's sqpmethod + qrqp solver ([`reference::Reference`]); [`active_set::Solver`] is the
//! `default` solver (Riccati-based active set, same solution, far faster). [`Mpc`] owns the
//! workspaces of one terrain: build it once at set-up, then [`Mpc::solve`] per tick allocates
//! nothing and never panics; the outcome is a [`Status`].
//!
//! Units: θ_c rad, L N m s, τ N m (stance ankle, about the contact point), times s.
pub mod active_set;
pub mod problem;
pub mod reference;
pub mod registry;
pub mod standard;

use crate::impact::{self, Affine, ImpactMap};
use problem::{Consts, DataEval, Params, QpData};

/// Outcome of a solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// KKT conditions hold; `tau` is the optimum.
    Optimal,
    /// Iteration limit; `tau` is the best feasible iterate.
    IterationLimit,
    /// No feasible point (`u_min > u_max`); `tau` is zero.
    Infeasible,
    /// NaN/inf input, negative time to impact, or inconsistent sizes; `tau` is zero.
    BadInput,
    /// Non-finite numbers or a solver failure inside; `tau` is not to be used.
    NumericalError,
}

impl Status {
    /// Lower-case name for JSON and logs.
    pub fn name(self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::IterationLimit => "iteration_limit",
            Status::Infeasible => "infeasible",
            Status::BadInput => "bad_input",
            Status::NumericalError => "numerical_error",
        }
    }
}

/// Which solver to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverKind {
    /// Riccati-based active set ([`active_set`]).
    #[default]
    Default,
    /// CasADi sqpmethod + qrqp generated C ([`reference`]).
    Reference,
}

/// The MPC of one terrain: constants, data evaluation, both solvers' workspaces, the result.
pub struct Mpc {
    /// Terrain name.
    pub name: &'static str,
    /// Terrain constants.
    pub consts: Consts,
    data: DataEval,
    /// The last tick's QP.
    pub qp: QpData,
    /// Default solver (workspace and result).
    pub default: active_set::Solver,
    /// Reference solver (workspace and result).
    pub reference: reference::Reference,
}

impl Mpc {
    /// Set-up (allocates): the MPC of a compiled-in terrain.
    pub fn new(terrain: &str) -> Result<Mpc, String> {
        let e = registry::find(terrain)?;
        let consts = Consts::from_table((e.consts)()).map_err(|m| format!("terrain {terrain:?}: {m}"))?;
        Ok(Mpc {
            name: e.name,
            consts,
            data: DataEval::new(e, consts.n),
            qp: QpData::new(&consts),
            default: active_set::Solver::new(consts.n),
            reference: reference::Reference::new(e, consts.n).map_err(|m| format!("terrain {terrain:?}: {m}"))?,
        })
    }

    /// Parameters with the terrain's default bounds and the given impact map. For
    /// [`ImpactMap::ReducedOrder`] eq. LAplus is linearized at `x_pre` (e.g. the previous tick's
    /// predicted pre-impact state; the nominal θ̄⁻, L̄⁻ when `None`).
    pub fn params(&self, theta_c: f64, l: f64, t_imp: f64, map: ImpactMap, x_pre: Option<[f64; 2]>) -> Params {
        let c = &self.consts;
        let affine: Affine = match map {
            ImpactMap::Linearized => c.linearized,
            ImpactMap::LinearizedLiteral => impact::linearized_literal(&c.nominal),
            ImpactMap::ReducedOrder => {
                let x0 = x_pre.unwrap_or([c.nominal.minus[0], c.nominal.minus[1]]);
                impact::reduced_order_affine(x0, &c.nominal)
            }
        };
        Params { theta_c, l, t_imp, u_min: c.u_min, u_max: c.u_max, map: affine }
    }

    /// One tick: evaluates the data and solves with `kind`. The torque to apply is `tau()[0]`.
    pub fn solve(&mut self, kind: SolverKind, p: &Params) -> Status {
        let s = self.eval_data(p);
        if s != Status::Optimal {
            return s;
        }
        self.solve_data(kind)
    }

    /// First half of [`Mpc::solve`]: evaluates the generated problem data into `self.qp`.
    pub fn eval_data(&mut self, p: &Params) -> Status {
        let s = self.data.eval(p, &mut self.qp);
        if s != Status::Optimal {
            for t in self.default.tau.iter_mut().chain(self.reference.tau.iter_mut()) {
                *t = 0.0;
            }
        }
        s
    }

    /// Second half of [`Mpc::solve`]: solves `self.qp` (as last evaluated) with `kind`.
    pub fn solve_data(&mut self, kind: SolverKind) -> Status {
        match kind {
            SolverKind::Default => self.default.solve(&self.qp),
            SolverKind::Reference => self.reference.solve(&self.qp),
        }
    }

    /// The torque sequence of the last solve by `kind` (N m).
    pub fn tau(&self, kind: SolverKind) -> &[f64] {
        match kind {
            SolverKind::Default => &self.default.tau,
            SolverKind::Reference => &self.reference.tau,
        }
    }

    /// Predicted states `x_0..x_N` of the last solve by `kind`.
    pub fn x(&self, kind: SolverKind) -> &[[f64; 2]] {
        match kind {
            SolverKind::Default => &self.default.x,
            SolverKind::Reference => &self.reference.x,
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
