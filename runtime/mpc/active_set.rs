//! The `riccati` solver: the QP of [`QpData`] (eq. QP) solved exactly by an active-set method on
//! the input bounds whose every subproblem is one Riccati sweep (O(N), ~2 kflop).
//!
//! The impact is folded into the stage model: stage `k_imp` becomes
//! `x_{k+1} = A_k M x_k + b_k u_k + A_k c` and node `k_imp` carries the extra cost
//! `(M x + c − x_imp_des)ᵀ Q_imp (M x + c − x_imp_des)`. With some inputs fixed at bounds, the
//! equality-constrained subproblem is an LQ problem with affine terms: backward Riccati sweep
//! (value function `xᵀ P_k x + 2 p_kᵀ x`), forward rollout, and the gradient of the cost in each
//! fixed input `g_k = 2 (H u_k + b_kᵀ (P_{k+1} x_{k+1} + p_{k+1}))` (the bound multiplier).
//!
//! 1. Primal-dual active set (Hintermüller-Ito-Kunisch): next set from `u_k − g_k / (2 S_k)`
//!    against the bounds, until the set repeats; the result is then checked against the full KKT
//!    conditions (free inputs inside the bounds, multipliers with the right sign).
//! 2. If that does not settle in [`PDAS_ITERS`], a primal active-set method (feasible iterates,
//!    one bound added or dropped per iteration, finite termination for strictly convex QPs)
//!    finishes from the projected iterate.
//!
//! Warm start and budget ([`Solver::solve_with`]): phase 1 may start from the last solve's
//! active set instead of the unconstrained solution (between 0.5 ms ticks the set rarely
//! changes, so one or two sweeps confirm it), and the total number of Riccati sweeps is capped;
//! when the cap is reached the current iterate is clamped into the bounds and re-simulated
//! (a feasible point of the QP) and the status is [`Status::BudgetExhausted`].
//!
//! Fixed-size workspace ([`N`] intervals), no allocation and no panic; failures are
//! [`Status::Failed`] with `tau` zeroed.
// 2x2 block algebra reads better with explicit indices
#![allow(clippy::needless_range_loop)]
use super::problem::QpData;
use super::{Status, N};
use crate::Fault;

/// Iterations of the primal-dual active-set phase.
pub const PDAS_ITERS: usize = 30;
/// Iterations of the primal active-set fallback.
pub const PRIMAL_ITERS: usize = 6 * N + 20;
/// Riccati sweeps of an unbounded solve ([`Solver::solve`]): both phases in full.
pub const FULL_BUDGET: usize = PDAS_ITERS + PRIMAL_ITERS;
/// Tolerance on the KKT conditions, relative to the gradient scale.
const TOL: f64 = 1e-11;

type M2 = [[f64; 2]; 2];
type V2 = [f64; 2];

#[inline]
fn mv(a: &M2, x: &V2) -> V2 {
    [a[0][0] * x[0] + a[0][1] * x[1], a[1][0] * x[0] + a[1][1] * x[1]]
}
#[inline]
fn mtv(a: &M2, x: &V2) -> V2 {
    [a[0][0] * x[0] + a[1][0] * x[1], a[0][1] * x[0] + a[1][1] * x[1]]
}
#[inline]
fn mm(a: &M2, b: &M2) -> M2 {
    [
        [a[0][0] * b[0][0] + a[0][1] * b[1][0], a[0][0] * b[0][1] + a[0][1] * b[1][1]],
        [a[1][0] * b[0][0] + a[1][1] * b[1][0], a[1][0] * b[0][1] + a[1][1] * b[1][1]],
    ]
}
#[inline]
fn mtm(a: &M2, b: &M2) -> M2 {
    // aᵀ b
    [
        [a[0][0] * b[0][0] + a[1][0] * b[1][0], a[0][0] * b[0][1] + a[1][0] * b[1][1]],
        [a[0][1] * b[0][0] + a[1][1] * b[1][0], a[0][1] * b[0][1] + a[1][1] * b[1][1]],
    ]
}
#[inline]
fn dot(a: &V2, b: &V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Workspace and result of the `riccati` solver (fixed size, about 12 kB).
#[derive(Debug, Clone)]
pub struct Solver {
    at: [M2; N],
    d: [V2; N],
    ww: [M2; N + 1],
    wv: [V2; N + 1],
    pm: [M2; N + 1],
    pv: [V2; N + 1],
    kf: [V2; N],
    kff: [f64; N],
    s: [f64; N],
    /// −1 fixed at u_min, +1 fixed at u_max, 0 free.
    set: [i8; N],
    next: [i8; N],
    grad: [f64; N],
    ufeas: [f64; N],
    tau: [f64; N],
    x: [V2; N + 1],
    x_imp: V2,
    iterations: usize,
    budget: usize,
    /// `set` holds a usable active set of the last solve (for a warm start).
    warm: bool,
}

impl Default for Solver {
    fn default() -> Self {
        Solver::new()
    }
}

impl Solver {
    /// A zeroed workspace.
    pub fn new() -> Solver {
        Solver {
            at: [[[0.0; 2]; 2]; N],
            d: [[0.0; 2]; N],
            ww: [[[0.0; 2]; 2]; N + 1],
            wv: [[0.0; 2]; N + 1],
            pm: [[[0.0; 2]; 2]; N + 1],
            pv: [[0.0; 2]; N + 1],
            kf: [[0.0; 2]; N],
            kff: [0.0; N],
            s: [0.0; N],
            set: [0; N],
            next: [0; N],
            grad: [0.0; N],
            ufeas: [0.0; N],
            tau: [0.0; N],
            x: [[0.0; 2]; N + 1],
            x_imp: [0.0; 2],
            iterations: 0,
            budget: FULL_BUDGET,
            warm: false,
        }
    }

    /// Optimal (or budget-limited feasible) torques `τ_0..τ_{N−1}` of the last solve (N m).
    pub fn tau(&self) -> &[f64; N] {
        &self.tau
    }
    /// Predicted states `x_0..x_N` (`x_{k_imp}` is the pre-impact state).
    pub fn x(&self) -> &[V2; N + 1] {
        &self.x
    }
    /// Predicted state just after impact.
    pub fn x_imp(&self) -> V2 {
        self.x_imp
    }
    /// Riccati sweeps used by the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }
    /// Inputs at a bound in the last solution (its active set).
    pub fn active(&self) -> usize {
        self.set.iter().filter(|&&v| v != 0).count()
    }

    /// Solves the QP of `qp` from a cold start with the full budget ([`FULL_BUDGET`]).
    pub fn solve(&mut self, qp: &QpData) -> Status {
        self.solve_with(qp, false, FULL_BUDGET)
    }

    /// Solves with at most `max_sweeps` Riccati sweeps (at least 1), starting phase 1 from the
    /// last solve's active set when `warm` (and one is available), else from the unconstrained
    /// solution. Never panics, never allocates; `Failed` (tau zeroed) for NaN/inf bounds or
    /// state, empty bounds or a non-positive weight H.
    pub fn solve_with(&mut self, qp: &QpData, warm: bool, max_sweeps: usize) -> Status {
        let s = self.run(qp, warm, max_sweeps.max(1));
        self.warm = s.usable();
        if !self.warm {
            self.zero();
        }
        s
    }

    fn exhausted(&self) -> bool {
        self.iterations >= self.budget
    }

    /// The budget ran out: clamp the current iterate into the bounds, re-simulate.
    #[expect(
        clippy::indexing_slicing,
        reason = "fixed [_; N] / [_; N + 1] workspace indexed by k in 0..N or 0..=N, and k_imp in 1..=N (a QpData invariant)"
    )]
    fn give_up(&mut self, qp: &QpData) -> Status {
        self.finish(qp);
        for (k, v) in self.set.iter_mut().enumerate() {
            let u = self.tau[k];
            *v = if u <= qp.u_min {
                -1
            } else if u >= qp.u_max {
                1
            } else {
                0
            };
        }
        Status::BudgetExhausted
    }

    #[expect(
        clippy::indexing_slicing,
        reason = "fixed [_; N] / [_; N + 1] workspace indexed by k in 0..N or 0..=N, and k_imp in 1..=N (a QpData invariant)"
    )]
    fn run(&mut self, qp: &QpData, warm: bool, budget: usize) -> Status {
        let n = N;
        self.iterations = 0;
        self.budget = budget;
        if !(qp.u_min.is_finite() && qp.u_max.is_finite() && qp.x0.iter().all(|v| v.is_finite())) {
            return Status::Failed(Fault::MpcBadInput);
        }
        if qp.u_min > qp.u_max {
            return Status::Failed(Fault::MpcInfeasible);
        }
        if qp.h.is_nan() || qp.h <= 0.0 {
            return Status::Failed(Fault::MpcBadInput);
        }
        self.stage_model(qp);
        // Phase 1: primal-dual active set from the unconstrained solution (or the last set).
        if !(warm && self.warm) {
            self.set = [0; N];
        }
        let mut settled = false;
        for _ in 0..PDAS_ITERS {
            if !self.eqp(qp, false) {
                return Status::Failed(Fault::MpcNumerical);
            }
            let scale = self.grad_scale(qp);
            for k in 0..n {
                let v = self.tau[k] - self.grad[k] / (2.0 * self.s[k]);
                let lo = qp.u_min + TOL * (1.0 + qp.u_min.abs());
                let hi = qp.u_max - TOL * (1.0 + qp.u_max.abs());
                self.next[k] = match self.set[k] {
                    // stay at a bound while its multiplier has the right sign (with tolerance)
                    -1 if self.grad[k] >= -TOL * scale => -1,
                    1 if self.grad[k] <= TOL * scale => 1,
                    _ if v < lo => -1,
                    _ if v > hi => 1,
                    _ => 0,
                };
            }
            if self.next == self.set && self.kkt_ok(qp) {
                settled = true;
                break;
            }
            if self.exhausted() {
                return self.give_up(qp);
            }
            std::mem::swap(&mut self.set, &mut self.next);
        }
        if settled {
            self.finish(qp);
            return Status::Optimal;
        }
        self.primal_active_set(qp)
    }

    /// Zeroes the torques (the safe result of a failed solve) and forgets the active set.
    pub fn zero(&mut self) {
        self.tau = [0.0; N];
        self.warm = false;
    }

    /// Impact folded into the stages; node weights `W_k`, `w_k` (cost `xᵀWx + 2wᵀx`).
    #[expect(
        clippy::indexing_slicing,
        reason = "fixed [_; N] / [_; N + 1] workspace indexed by k in 0..N or 0..=N, and k_imp in 1..=N (a QpData invariant)"
    )]
    fn stage_model(&mut self, qp: &QpData) {
        let n = N;
        let q = [[qp.q[0], 0.0], [0.0, qp.q[1]]];
        let qi = [[qp.q_imp[0], 0.0], [0.0, qp.q_imp[1]]];
        for k in 0..n {
            if k == qp.k_imp {
                self.at[k] = mm(&qp.a[k], &qp.map.m);
                self.d[k] = mv(&qp.a[k], &qp.map.c);
            } else {
                self.at[k] = qp.a[k];
                self.d[k] = [0.0; 2];
            }
        }
        self.ww[0] = [[0.0; 2]; 2];
        self.wv[0] = [0.0; 2];
        for k in 1..=n {
            self.ww[k] = q;
            let xd = qp.x_des[k];
            self.wv[k] = [-qp.q[0] * xd[0], -qp.q[1] * xd[1]];
        }
        let k = qp.k_imp;
        let m = &qp.map.m;
        let mqm = mtm(m, &mm(&qi, m));
        let e = [qp.map.c[0] - qp.x_imp_des[0], qp.map.c[1] - qp.x_imp_des[1]];
        let mqe = mtv(m, &mv(&qi, &e));
        for i in 0..2 {
            for j in 0..2 {
                self.ww[k][i][j] += mqm[i][j];
            }
            self.wv[k][i] += mqe[i];
        }
    }

    /// One equality-constrained solve with `set` fixed (at the bound, or at `ufeas` when
    /// `at_ufeas`): fills tau, x, grad, s. False on non-finite numbers.
    #[expect(
        clippy::indexing_slicing,
        reason = "fixed [_; N] / [_; N + 1] workspace indexed by k in 0..N or 0..=N, and k_imp in 1..=N (a QpData invariant)"
    )]
    fn eqp(&mut self, qp: &QpData, at_ufeas: bool) -> bool {
        self.iterations += 1;
        let n = N;
        self.pm[n] = self.ww[n];
        self.pv[n] = self.wv[n];
        for k in (0..n).rev() {
            let a = self.at[k];
            let b = qp.b[k];
            let d = self.d[k];
            let pn = self.pm[k + 1];
            let pnv = self.pv[k + 1];
            let pb = mv(&pn, &b);
            let s = qp.h + dot(&b, &pb);
            self.s[k] = s;
            let apa = mtm(&a, &mm(&pn, &a));
            let (mut pk, mut pvk);
            if self.set[k] != 0 {
                let u = if at_ufeas {
                    self.ufeas[k]
                } else if self.set[k] < 0 {
                    qp.u_min
                } else {
                    qp.u_max
                };
                self.kff[k] = u;
                self.kf[k] = [0.0; 2];
                let xn = [b[0] * u + d[0], b[1] * u + d[1]];
                let e2 = mv(&pn, &xn);
                pk = apa;
                pvk = mtv(&a, &[e2[0] + pnv[0], e2[1] + pnv[1]]);
            } else {
                if s.is_nan() || s <= 0.0 {
                    return false;
                }
                let e = mv(&pn, &d);
                let e = [e[0] + pnv[0], e[1] + pnv[1]];
                let apb = mtv(&a, &pb);
                let be = dot(&b, &e);
                self.kf[k] = [-apb[0] / s, -apb[1] / s];
                self.kff[k] = -be / s;
                pk = apa;
                for i in 0..2 {
                    for j in 0..2 {
                        pk[i][j] -= apb[i] * apb[j] / s;
                    }
                }
                let ae = mtv(&a, &e);
                pvk = [ae[0] - apb[0] * be / s, ae[1] - apb[1] * be / s];
            }
            for i in 0..2 {
                for j in 0..2 {
                    pk[i][j] += self.ww[k][i][j];
                }
                pvk[i] += self.wv[k][i];
            }
            self.pm[k] = pk;
            self.pv[k] = pvk;
        }
        self.x[0] = qp.x0;
        for k in 0..n {
            let x = self.x[k];
            let u = if self.set[k] != 0 { self.kff[k] } else { dot(&self.kf[k], &x) + self.kff[k] };
            self.tau[k] = u;
            let ax = mv(&self.at[k], &x);
            let b = qp.b[k];
            self.x[k + 1] = [ax[0] + b[0] * u + self.d[k][0], ax[1] + b[1] * u + self.d[k][1]];
        }
        let mut ok = true;
        for k in 0..n {
            let b = qp.b[k];
            let v = mv(&self.pm[k + 1], &self.x[k + 1]);
            let lam = [v[0] + self.pv[k + 1][0], v[1] + self.pv[k + 1][1]];
            self.grad[k] = 2.0 * (qp.h * self.tau[k] + dot(&b, &lam));
            ok &= self.grad[k].is_finite() && self.tau[k].is_finite();
        }
        ok
    }

    #[expect(
        clippy::indexing_slicing,
        reason = "fixed [_; N] / [_; N + 1] workspace indexed by k in 0..N or 0..=N, and k_imp in 1..=N (a QpData invariant)"
    )]
    fn grad_scale(&self, qp: &QpData) -> f64 {
        let mut s: f64 = 1.0;
        for k in 0..N {
            s = s.max(2.0 * self.s[k] * (qp.u_max - qp.u_min).abs().max(1.0));
        }
        s
    }

    /// Full KKT check of the current iterate: free inputs within bounds, multipliers' signs.
    #[expect(
        clippy::indexing_slicing,
        reason = "fixed [_; N] / [_; N + 1] workspace indexed by k in 0..N or 0..=N, and k_imp in 1..=N (a QpData invariant)"
    )]
    fn kkt_ok(&self, qp: &QpData) -> bool {
        let scale = self.grad_scale(qp);
        let ut = TOL * (1.0 + qp.u_min.abs().max(qp.u_max.abs()));
        (0..N).all(|k| match self.set[k] {
            0 => self.tau[k] >= qp.u_min - ut && self.tau[k] <= qp.u_max + ut,
            -1 => self.grad[k] >= -TOL * scale,
            _ => self.grad[k] <= TOL * scale,
        })
    }

    /// Clamps tau into the bounds (removes round-off) and re-simulates x and x_imp.
    #[expect(
        clippy::indexing_slicing,
        reason = "fixed [_; N] / [_; N + 1] workspace indexed by k in 0..N or 0..=N, and k_imp in 1..=N (a QpData invariant)"
    )]
    fn finish(&mut self, qp: &QpData) {
        self.x[0] = qp.x0;
        for k in 0..N {
            let u = self.tau[k].clamp(qp.u_min, qp.u_max);
            self.tau[k] = u;
            let xs = if k == qp.k_imp { qp.map.apply(self.x[k]) } else { self.x[k] };
            let ax = mv(&qp.a[k], &xs);
            self.x[k + 1] = [ax[0] + qp.b[k][0] * u, ax[1] + qp.b[k][1] * u];
        }
        self.x_imp = qp.map.apply(self.x[qp.k_imp]);
    }

    /// Phase 2: primal active set from the projection of the current iterate.
    #[expect(
        clippy::indexing_slicing,
        reason = "fixed [_; N] / [_; N + 1] workspace indexed by k in 0..N or 0..=N, and k_imp in 1..=N (a QpData invariant)"
    )]
    fn primal_active_set(&mut self, qp: &QpData) -> Status {
        let n = N;
        for k in 0..n {
            let u = self.tau[k].clamp(qp.u_min, qp.u_max);
            self.ufeas[k] = u;
            self.set[k] = if u <= qp.u_min {
                -1
            } else if u >= qp.u_max {
                1
            } else {
                0
            };
        }
        for _ in 0..PRIMAL_ITERS {
            if self.exhausted() {
                self.tau = self.ufeas;
                return self.give_up(qp);
            }
            // EQP with the working set fixed at its current (bound) values.
            if !self.eqp(qp, true) {
                return Status::Failed(Fault::MpcNumerical);
            }
            // Step p = tau - ufeas on the free inputs.
            let mut alpha: f64 = 1.0;
            let mut block = usize::MAX;
            let mut pmax: f64 = 0.0;
            for k in 0..n {
                if self.set[k] != 0 {
                    continue;
                }
                let p = self.tau[k] - self.ufeas[k];
                pmax = pmax.max(p.abs());
                if p < 0.0 {
                    let a = (qp.u_min - self.ufeas[k]) / p;
                    if a < alpha {
                        alpha = a;
                        block = k;
                    }
                } else if p > 0.0 {
                    let a = (qp.u_max - self.ufeas[k]) / p;
                    if a < alpha {
                        alpha = a;
                        block = k;
                    }
                }
            }
            let ut = TOL * (1.0 + qp.u_min.abs().max(qp.u_max.abs()));
            if pmax <= ut {
                // Stationary on the working set: drop the worst multiplier, or done.
                let scale = self.grad_scale(qp);
                let mut worst = usize::MAX;
                let mut wv = TOL * scale;
                for k in 0..n {
                    let viol = match self.set[k] {
                        -1 => -self.grad[k],
                        1 => self.grad[k],
                        _ => 0.0,
                    };
                    if viol > wv {
                        wv = viol;
                        worst = k;
                    }
                }
                if worst == usize::MAX {
                    for k in 0..n {
                        if self.set[k] == 0 {
                            self.ufeas[k] = self.tau[k];
                        }
                    }
                    self.tau = self.ufeas;
                    self.finish(qp);
                    return Status::Optimal;
                }
                self.set[worst] = 0;
                continue;
            }
            for k in 0..n {
                if self.set[k] == 0 {
                    self.ufeas[k] += alpha * (self.tau[k] - self.ufeas[k]);
                }
            }
            if block != usize::MAX {
                let sgn = if (self.ufeas[block] - qp.u_min).abs() <= (qp.u_max - self.ufeas[block]).abs() { -1 } else { 1 };
                self.set[block] = sgn;
                self.ufeas[block] = if sgn < 0 { qp.u_min } else { qp.u_max };
            }
        }
        self.tau = self.ufeas;
        self.give_up(qp)
    }
}

#[cfg(test)]
mod dense_tests;

#[cfg(test)]
mod tests {
    //! White-box checks of the optimality test [`Solver::kkt_ok`] that phase 1 ends on: on its own
    //! a loosened bound there changes no torque (phase 1's next set already keeps free inputs in
    //! the bounds), so only a direct check shows it.
    use super::*;
    use crate::impact::Affine;

    /// A QP with identity dynamics, no input effect, bounds `[lo, hi]` (the data the check reads).
    fn qp(lo: f64, hi: f64) -> QpData {
        QpData {
            x0: [0.0; 2],
            a: [[[1.0, 0.0], [0.0, 1.0]]; N],
            b: [[0.0; 2]; N],
            dt: [0.0; N],
            r_c: [0.0; N],
            x_des: [[0.0; 2]; N + 1],
            x_imp_des: [0.0; 2],
            k_imp: N,
            map: Affine { m: [[1.0, 0.0], [0.0, 1.0]], c: [0.0; 2] },
            u_min: lo,
            u_max: hi,
            q: [1.0; 2],
            q_imp: [1.0; 2],
            h: 1.0,
            m: 30.0,
            g: 9.81,
        }
    }

    /// An iterate with every input free at 0, multipliers 0, `S_k = 0` (gradient scale 1).
    fn iterate() -> Solver {
        let mut s = Solver::new();
        s.set = [0; N];
        s.grad = [0.0; N];
        s.tau = [0.0; N];
        s
    }

    #[test]
    fn free_inputs_pass_exactly_up_to_the_bounds() {
        let q = qp(-20.0, 20.0);
        assert!(iterate().kkt_ok(&q), "everything free at 0 inside [-20, 20]");
        // (input, value, accepted): on the bound yes, 1e-6 N m past it no (the tolerance is
        // 1e-11 (1 + 20) N m), nor 0.5 or 1.5 N m past it
        let cases = [
            (0, 20.0, true),
            (N - 1, -20.0, true),
            (1, 19.999_999, true),
            (2, 20.0 + 1e-6, false),
            (3, -20.0 - 1e-6, false),
            (4, 20.5, false),
            (5, -20.5, false),
            (N - 1, 21.5, false),
        ];
        for (k, u, want) in cases {
            let mut s = iterate();
            s.tau[k] = u;
            assert_eq!(s.kkt_ok(&q), want, "free input {k} at {u} N m in [-20, 20]");
        }
        // the same with asymmetric bounds (a tightened upper bound)
        let q = qp(-30.0, 4.0);
        let mut s = iterate();
        s.tau[7] = 4.0 + 1e-6;
        assert!(!s.kkt_ok(&q), "4 + 1e-6 N m above the upper bound 4");
        s.tau[7] = 4.0;
        assert!(s.kkt_ok(&q));
    }

    #[test]
    fn inputs_at_a_bound_need_a_multiplier_of_the_right_sign() {
        let q = qp(-20.0, 20.0);
        // at the lower bound: the cost must not decrease when the input rises (grad >= 0)
        // at the upper bound: nor when it falls (grad <= 0); tolerance 1e-11 x scale 1
        for (set, grad, want) in [(-1, 5.0, true), (-1, 0.0, true), (-1, -1e-3, false), (1, -5.0, true), (1, 1e-3, false), (1, 0.0, true)] {
            let mut s = iterate();
            s.set[4] = set;
            s.tau[4] = if set < 0 { -20.0 } else { 20.0 };
            s.grad[4] = grad;
            assert_eq!(s.kkt_ok(&q), want, "input at bound {set} with gradient {grad}");
        }
    }
}
