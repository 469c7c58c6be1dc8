//! Stance-ankle MPC (paper section "Model Predictive Control using Quadratic Programming";
//! eqs. newALIP, x_error, QP; formulation in docs/mpc.md and codegen/mtc_codegen/mpc.py).
//!
//! Per terrain, generated C gives the problem data of one tick ([`problem::DataEval`]);
//! [`active_set::Solver`] is the `riccati` solver (Riccati-based active set). The paper's
//! sqpmethod + qrqp solver (`reference`, same solution, far slower) lives in mtc-tools
//! (`mtc_tools::mpc`), not in the core. [`Mpc`] owns the workspaces of one terrain: build it
//! once at set-up, then [`Mpc::solve`] per tick allocates nothing and never panics; the outcome
//! is a [`Status`].
//!
//! Units: θ_c rad, L N m s, τ N m (stance ankle, about the contact point), times s.
pub mod active_set;
pub mod problem;
pub mod registry;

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

/// The MPC of one terrain: constants, data evaluation, the solver's workspace, the result.
pub struct Mpc {
    /// Terrain name.
    pub name: &'static str,
    /// Terrain constants.
    pub consts: Consts,
    data: DataEval,
    /// The last tick's QP.
    pub qp: QpData,
    /// The Riccati active-set solver (workspace and result).
    pub default: active_set::Solver,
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

    /// One tick: evaluates the data and solves. The torque to apply is `tau()[0]`.
    pub fn solve(&mut self, p: &Params) -> Status {
        let s = self.eval_data(p);
        if s != Status::Optimal {
            return s;
        }
        self.solve_data()
    }

    /// First half of [`Mpc::solve`]: evaluates the generated problem data into `self.qp`.
    pub fn eval_data(&mut self, p: &Params) -> Status {
        let s = self.data.eval(p, &mut self.qp);
        if s != Status::Optimal {
            for t in self.default.tau.iter_mut() {
                *t = 0.0;
            }
        }
        s
    }

    /// Second half of [`Mpc::solve`]: solves `self.qp` (as last evaluated).
    pub fn solve_data(&mut self) -> Status {
        self.default.solve(&self.qp)
    }

    /// The torque sequence of the last solve (N m).
    pub fn tau(&self) -> &[f64] {
        &self.default.tau
    }

    /// Predicted states `x_0..x_N` of the last solve.
    pub fn x(&self) -> &[[f64; 2]] {
        &self.default.x
    }
}
