//! Stance-ankle MPC (paper section "Model Predictive Control using Quadratic Programming";
//! eqs. newALIP, x_error, QP; formulation in docs/mpc.md and codegen/mtc_codegen/mpc.py).
//!
//! [`Mpc`] owns everything of one terrain: its registry entry (`mtc::terrain`), the constants and
//! orbit table interpolated at the commanded velocity ([`Mpc::set_velocity`]), the stage data of
//! the last tick ([`problem::QpData`], computed in Rust from the orbit table) and the `riccati`
//! solver ([`active_set::Solver`], a Riccati-based active set with warm start and an iteration
//! budget). Build it once at set-up (no allocation at all: fixed-size buffers of [`N`]
//! intervals), then per tick [`Mpc::solve`] (cold) or [`Mpc::solve_warm`] (from the last
//! active set, within a budget): no allocation, no panic, the outcome is a [`Status`].
//! The paper's sqpmethod + qrqp solver (`reference`, same solution, far slower, behind a lock)
//! lives in mtc-tools (`mtc_tools::mpc`), not in the core.
//!
//! Units: θ_c rad, L N m s, τ N m (stance ankle, about the contact point), times s.
pub mod active_set;
pub mod problem;

include!(concat!(env!("CARGO_MANIFEST_DIR"), "/generated/mpc/mpc_sizes.rs"));

use crate::impact::{self, Affine, ImpactMap, ImpactState, Nominal};
use crate::terrain::{Terrain, ORBIT_GRID};
use crate::Fault;
use problem::{Consts, OrbitTable, Params, QpData};

/// Outcome of a solve, for the supervisor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// KKT conditions hold: `tau` is the optimum.
    Optimal,
    /// The iteration budget ran out: `tau` is a feasible (clamped into the bounds) input
    /// sequence and `x` its simulated states, not the optimum. Usable; the next tick's warm
    /// start continues from its active set.
    BudgetExhausted,
    /// No usable result (`tau` is zero: no ankle torque): bad input, empty bounds, or
    /// non-finite numbers.
    Failed(Fault),
}

impl Status {
    /// Lower-case name for JSON and logs: `optimal`, `iteration_limit`, `bad_input`,
    /// `infeasible`, `numerical_error` (the names `mtc mpc solve` has always printed).
    pub fn name(self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::BudgetExhausted => "iteration_limit",
            Status::Failed(Fault::MpcInfeasible) => "infeasible",
            Status::Failed(Fault::MpcNumerical) => "numerical_error",
            Status::Failed(_) => "bad_input",
        }
    }

    /// Whether `tau` may be applied (optimal, or the budget's feasible result).
    pub fn usable(self) -> bool {
        matches!(self, Status::Optimal | Status::BudgetExhausted)
    }
}

/// The MPC of one terrain.
#[derive(Debug, Clone)]
pub struct Mpc {
    terrain: &'static Terrain,
    velocity: [f64; 2],
    consts: Consts,
    orbit: OrbitTable,
    qp: QpData,
    solver: active_set::Solver,
}

impl Mpc {
    /// The MPC of a compiled-in terrain, at its representative command (the grid gait nearest
    /// zero velocity). `Err` names the problem when the terrain's data is malformed
    /// ([`Terrain::check`]).
    pub fn new(terrain: &'static Terrain) -> Result<Mpc, crate::terrain::BadTerrain> {
        terrain.check()?;
        let c = terrain.mpc;
        let z = Nominal { minus: ImpactState::default(), plus: ImpactState::default(), p_st_sw: [0.0; 2], m: 1.0 };
        let consts = Consts {
            t_step: 1.0,
            m: 1.0,
            g: 9.81,
            q: c.q,
            q_imp: c.q_imp,
            h: c.h,
            u_min: c.u_min,
            u_max: c.u_max,
            t_imp_min: c.t_imp_min,
            linearized: impact::linearized(&z),
            nominal: z,
        };
        let mut mpc = Mpc {
            terrain,
            velocity: [0.0; 2],
            consts,
            orbit: OrbitTable { t_step: 1.0, rows: [[0.0; 3]; ORBIT_GRID] },
            qp: QpData::new(&consts),
            solver: active_set::Solver::new(),
        };
        mpc.set_velocity(terrain.representative_velocity()).map_err(|_| crate::terrain::BadTerrain("gaits: no representative gait"))?;
        Ok(mpc)
    }

    /// Interpolates the grid gaits' orbits (tables, step time, impact states) at the commanded
    /// velocity `v = [vx, vy]` (m/s, clamped at the grid's edges; entries beyond the grid's axes
    /// ignored), and recomputes the linearized impact map of the result. O(ORBIT_GRID),
    /// allocation-free; call when the command changes. NaN/inf: `MpcBadInput`, nothing changed.
    pub fn set_velocity(&mut self, v: [f64; 2]) -> Result<(), Fault> {
        let w = self.terrain.weights(v).ok_or(Fault::MpcBadInput)?;
        let mut rows = [[0.0; 3]; ORBIT_GRID];
        let (mut t_step, mut m, mut g) = (0.0, 0.0, 0.0);
        let (mut minus, mut plus, mut p) = (ImpactState::default(), ImpactState::default(), [0.0; 2]);
        for (&i, &wk) in w.index.iter().zip(&w.weight).take(w.len) {
            let Some(gait) = self.terrain.gaits.get(i) else { return Err(Fault::MpcBadInput) };
            if wk == 0.0 {
                continue;
            }
            let o = &gait.orbit;
            for (r, s) in rows.iter_mut().zip(o.table.iter()) {
                for (a, b) in r.iter_mut().zip(s) {
                    *a += wk * b;
                }
            }
            t_step += wk * gait.step_time;
            m += wk * o.mass;
            g += wk * o.g;
            minus = minus.add_scaled(wk, &o.minus);
            plus = plus.add_scaled(wk, &o.plus);
            p[0] += wk * o.p_st_sw[0];
            p[1] += wk * o.p_st_sw[1];
        }
        let nominal = Nominal { minus, plus, p_st_sw: p, m };
        self.orbit = OrbitTable { t_step, rows };
        self.consts.t_step = t_step;
        self.consts.m = m;
        self.consts.g = g;
        self.consts.nominal = nominal;
        self.consts.linearized = impact::linearized(&nominal);
        self.velocity = v;
        Ok(())
    }

    /// Terrain name.
    pub fn name(&self) -> &'static str {
        self.terrain.name
    }
    /// The terrain's registry entry.
    pub fn terrain(&self) -> &'static Terrain {
        self.terrain
    }
    /// The commanded velocity of the last [`Mpc::set_velocity`].
    pub fn velocity(&self) -> [f64; 2] {
        self.velocity
    }
    /// Constants at the commanded velocity.
    pub fn consts(&self) -> &Consts {
        &self.consts
    }
    /// The orbit table at the commanded velocity.
    pub fn orbit(&self) -> &OrbitTable {
        &self.orbit
    }
    /// The last tick's QP.
    pub fn qp(&self) -> &QpData {
        &self.qp
    }
    /// The solver (workspace and last result).
    pub fn solver(&self) -> &active_set::Solver {
        &self.solver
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
                let x0 = x_pre.unwrap_or([c.nominal.minus.theta_c, c.nominal.minus.l]);
                impact::reduced_order_affine(x0, &c.nominal)
            }
        };
        Params { theta_c, l, t_imp, u_min: c.u_min, u_max: c.u_max, map: affine }
    }

    /// One tick, cold start and the full budget: evaluates the data and solves. The torque to
    /// apply is `tau()[0]` when the status is [`Status::usable`].
    pub fn solve(&mut self, p: &Params) -> Status {
        match self.eval_data(p) {
            Ok(()) => self.solver.solve(&self.qp),
            Err(f) => Status::Failed(f),
        }
    }

    /// One tick warm-started from the last solve's active set, at most `max_sweeps` Riccati
    /// sweeps (>= 1; about 1-2 us each). [`Status::BudgetExhausted`] returns a feasible result.
    pub fn solve_warm(&mut self, p: &Params, max_sweeps: usize) -> Status {
        self.solve_with(p, true, max_sweeps)
    }

    /// One tick with an explicit start (`warm`: from the last active set, else cold) and budget
    /// of `max_sweeps` Riccati sweeps (>= 1).
    pub fn solve_with(&mut self, p: &Params, warm: bool, max_sweeps: usize) -> Status {
        match self.eval_data(p) {
            Ok(()) => self.solver.solve_with(&self.qp, warm, max_sweeps),
            Err(f) => Status::Failed(f),
        }
    }

    /// First half of [`Mpc::solve`]: the stage data for `p` into [`Mpc::qp`]. On error the
    /// solver's torques are zeroed (and the QP must not be solved).
    pub fn eval_data(&mut self, p: &Params) -> Result<(), Fault> {
        let r = self.qp.fill(&self.consts, &self.orbit, p);
        if r.is_err() {
            self.solver.zero();
        }
        r
    }

    /// Second half of [`Mpc::solve`]: solves the QP as last evaluated (cold, full budget).
    pub fn solve_data(&mut self) -> Status {
        self.solver.solve(&self.qp)
    }

    /// The torque sequence of the last solve (N m).
    pub fn tau(&self) -> &[f64; N] {
        self.solver.tau()
    }

    /// Predicted states `x_0..x_N` of the last solve.
    pub fn x(&self) -> &[[f64; 2]; N + 1] {
        self.solver.x()
    }

    /// Predicted state just after impact of the last solve.
    pub fn x_imp(&self) -> [f64; 2] {
        self.solver.x_imp()
    }
}
