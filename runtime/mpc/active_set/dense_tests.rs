//! White-box tests of the active-set phases against eq. QP computed densely: the cost by
//! simulation, its gradient by central differences (exact for a quadratic up to round-off) and
//! the KKT conditions of the box-constrained QP on them, independent of the Riccati sweeps.
//! Phase 2 (the primal active-set fallback, [`Solver::primal_active_set`]) is entered directly
//! from chosen start points on the terrain's QPs with tight torque bounds, since phase 1 settles
//! before it on every case the integration tests make; the QP being strictly convex, it must
//! give phase 1's torques. Phase 1's update rule is checked on a QP with one effective input.
use super::*;
use crate::impact::ImpactMap;
use crate::mpc::Mpc;
use crate::terrain::TERRAINS;

/// xorshift64* in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(2685821657736338717) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// `count` QPs of the first terrain around its orbit, torque bounds of 2-40 N m (some
/// asymmetric) or a box narrower than 1 N m so that many inputs sit at a bound, and a few with
/// the default bounds.
fn terrain_qps(count: usize, seed: u64) -> Vec<QpData> {
    let terrain = TERRAINS.first().copied().expect("a terrain is compiled in");
    let mut mpc = Mpc::new(terrain).expect("the terrain's MPC");
    let mut r = Rng(seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407));
    let c = *mpc.consts();
    (0..count)
        .map(|i| {
            let t_imp = r.range(0.0, 1.05 * c.t_step);
            let frac = (1.0 - t_imp / c.t_step).clamp(0.0, 1.0);
            let (tp, tm, lp, lm) = (c.nominal.plus.theta_c, c.nominal.minus.theta_c, c.nominal.plus.l, c.nominal.minus.l);
            let theta = tp + (tm - tp) * frac + r.range(-0.15, 0.15);
            let l = lp + (lm - lp) * frac + r.range(-10.0, 10.0);
            let mut p = mpc.params(theta, l, t_imp, ImpactMap::Linearized, None);
            if i % 5 == 3 {
                // a box narrower than 1 N m, off zero
                p.u_min = r.range(-1.0, 0.5);
                p.u_max = p.u_min + r.range(0.1, 0.9);
            } else if i % 5 != 4 {
                p.u_min = -r.range(2.0, 40.0);
                p.u_max = r.range(2.0, 40.0);
            }
            mpc.eval_data(&p).expect("valid parameters");
            mpc.qp().clone()
        })
        .collect()
}

/// `(x − x_d)ᵀ diag(q) (x − x_d)`.
fn err2(x: [f64; 2], xd: [f64; 2], q: [f64; 2]) -> f64 {
    q[0] * (x[0] - xd[0]).powi(2) + q[1] * (x[1] - xd[1]).powi(2)
}

/// eq. QP's cost of the input sequence `tau` (states simulated from `x0`, impact at `k_imp`).
fn cost(qp: &QpData, tau: &[f64; N]) -> f64 {
    let mut x = qp.x0;
    let mut j = 0.0;
    for k in 0..N {
        if k == qp.k_imp {
            x = qp.map.apply(x); // x_imp = M x_{k_imp} + c
            j += err2(x, qp.x_imp_des, qp.q_imp);
        }
        let (a, b) = (qp.a[k], qp.b[k]);
        x = [a[0][0] * x[0] + a[0][1] * x[1] + b[0] * tau[k], a[1][0] * x[0] + a[1][1] * x[1] + b[1] * tau[k]];
        j += qp.h * tau[k] * tau[k] + err2(x, qp.x_des[k + 1], qp.q);
    }
    if qp.k_imp == N {
        j += err2(qp.map.apply(x), qp.x_imp_des, qp.q_imp);
    }
    j
}

/// ∂cost/∂τ_k by central differences.
fn gradient(qp: &QpData, tau: &[f64; N]) -> [f64; N] {
    let mut g = [0.0; N];
    let h = 1e-3;
    for k in 0..N {
        let (mut up, mut dn) = (*tau, *tau);
        up[k] += h;
        dn[k] -= h;
        g[k] = (cost(qp, &up) - cost(qp, &dn)) / (2.0 * h);
    }
    g
}

/// The KKT conditions of the box-constrained QP at `tau` (inside the bounds; zero gradient on
/// free inputs, gradient pointing out of the box on bound ones); returns the inputs at a bound.
fn assert_kkt(qp: &QpData, tau: &[f64; N], what: &str) -> usize {
    let g = gradient(qp, tau);
    let tol = 1e-6 * (1.0 + g.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    let mut bound = 0;
    for k in 0..N {
        let u = tau[k];
        assert!(u >= qp.u_min && u <= qp.u_max, "{what}: tau[{k}] = {u} outside [{}, {}]", qp.u_min, qp.u_max);
        let ok = if u == qp.u_min {
            g[k] >= -tol
        } else if u == qp.u_max {
            g[k] <= tol
        } else {
            g[k].abs() <= tol
        };
        bound += usize::from(u == qp.u_min || u == qp.u_max);
        assert!(ok, "{what}: tau[{k}] = {u} in [{}, {}] with gradient {} (tol {tol:e})", qp.u_min, qp.u_max, g[k]);
    }
    bound
}

/// Phase 2 alone from `start` (projected into the bounds by it) with `budget` sweeps.
fn phase2(qp: &QpData, start: &[f64; N], budget: usize) -> (Solver, Status) {
    let mut s = Solver::new();
    s.stage_model(qp);
    s.iterations = 0;
    s.budget = budget;
    s.tau = *start;
    let st = s.primal_active_set(qp);
    (s, st)
}

/// Start points: the unconstrained optimum (what phase 1 begins from), zero, every input at
/// one bound or the other, alternating far outside the bounds, and random ones.
fn starts(qp: &QpData, r: &mut Rng) -> Vec<(&'static str, [f64; N])> {
    let mut free = Solver::new();
    free.stage_model(qp);
    free.set = [0; N];
    assert!(free.eqp(qp, false));
    let mut alt = [0.0; N];
    for (k, v) in alt.iter_mut().enumerate() {
        *v = if k % 2 == 0 { 10.0 * qp.u_max } else { 10.0 * qp.u_min };
    }
    let mut rnd = [0.0; N];
    for v in rnd.iter_mut() {
        *v = r.range(qp.u_min - 1.0, qp.u_max + 1.0);
    }
    vec![
        ("unconstrained", free.tau),
        ("zero", [0.0; N]),
        ("all at u_max", [qp.u_max; N]),
        ("all at u_min", [qp.u_min; N]),
        ("alternating outside", alt),
        ("random", rnd),
    ]
}

#[test]
fn phase_two_alone_reaches_the_kkt_point_and_phase_one_s_torques() {
    let mut r = Rng(7);
    let (mut runs, mut bound_total, mut most_sweeps, mut dropped) = (0, 0, 0, 0);
    for (i, qp) in terrain_qps(40, 3).iter().enumerate() {
        let mut cold = Solver::new();
        assert_eq!(cold.solve(qp), Status::Optimal, "case {i}: phase 1");
        for (name, start) in starts(qp, &mut r) {
            let what = format!("case {i} from {name}");
            let (s, st) = phase2(qp, &start, FULL_BUDGET);
            assert_eq!(st, Status::Optimal, "{what}: {} sweeps", s.iterations);
            bound_total += assert_kkt(qp, &s.tau, &what);
            for k in 0..N {
                let (a, b) = (s.tau[k], cold.tau[k]);
                assert!((a - b).abs() <= 1e-8 * (1.0 + b.abs()), "{what}: tau[{k}] {a} vs phase 1's {b}");
            }
            // the result's states are its simulation (finish), the active set its bound inputs
            for k in 0..=N {
                for c in 0..2 {
                    let (a, b) = (s.x[k][c], cold.x[k][c]);
                    assert!((a - b).abs() <= 1e-8 * (1.0 + b.abs()), "{what}: x[{k}][{c}] {a} vs phase 1's {b}");
                }
            }
            for c in 0..2 {
                assert!((s.x_imp[c] - cold.x_imp[c]).abs() <= 1e-8 * (1.0 + cold.x_imp[c].abs()), "{what}: x_imp");
            }
            let at_bound = s.tau.iter().filter(|&&u| u == qp.u_min || u == qp.u_max).count();
            assert!(s.active() <= at_bound, "{what}: {} active, {at_bound} at a bound", s.active());
            // a start that puts every input at a bound must free some of them again
            let start_bound = start.iter().filter(|&&u| u <= qp.u_min || u >= qp.u_max).count();
            dropped += usize::from(start_bound > at_bound);
            most_sweeps = most_sweeps.max(s.iterations);
            runs += 1;
        }
    }
    assert!(bound_total >= runs * 5, "bounds barely active: {bound_total} in {runs} runs");
    assert!(dropped >= runs / 4, "only {dropped} of {runs} runs freed an input");
}

/// With a budget too small, phase 2 returns its current iterate, which is feasible: inside the
/// bounds, its states simulated, its active set the inputs at a bound; and every extra sweep
/// lowers eq. QP's cost or keeps it (a primal method: feasible descent), down to the optimum.
#[test]
fn phase_two_under_a_budget_descends_through_feasible_iterates() {
    let mut r = Rng(11);
    let (mut cut, mut decreased) = (0, 0);
    for (i, qp) in terrain_qps(12, 5).iter().enumerate() {
        for (name, start) in starts(qp, &mut r) {
            let what = format!("case {i} from {name}");
            let (full, st) = phase2(qp, &start, FULL_BUDGET);
            assert_eq!(st, Status::Optimal, "{what}");
            let best = cost(qp, &full.tau);
            let mut clamped = start;
            for u in clamped.iter_mut() {
                *u = u.clamp(qp.u_min, qp.u_max);
            }
            let mut last = cost(qp, &clamped);
            for budget in 1..full.iterations {
                let (s, st) = phase2(qp, &start, budget);
                assert_eq!(st, Status::BudgetExhausted, "{what}: budget {budget} of {}", full.iterations);
                assert_eq!(s.iterations, budget, "{what}");
                let at_bound = s.tau.iter().filter(|&&u| u == qp.u_min || u == qp.u_max).count();
                assert!(s.tau.iter().all(|&u| u >= qp.u_min && u <= qp.u_max), "{what}: budget {budget}: outside the bounds");
                assert_eq!(s.active(), at_bound, "{what}: budget {budget}: active set vs inputs at a bound");
                for k in 0..N {
                    let side = if s.tau[k] == qp.u_min { -1 } else { i8::from(s.tau[k] == qp.u_max) };
                    assert_eq!(s.set[k], side, "{what}: budget {budget}: input {k} at {} kept as bound {}", s.tau[k], s.set[k]);
                }
                let mut x = qp.x0;
                for k in 0..N {
                    assert_eq!(s.x[k], x, "{what}: budget {budget}: x[{k}] is not the simulation");
                    let xs = if k == qp.k_imp { qp.map.apply(x) } else { x };
                    let (a, b) = (qp.a[k], qp.b[k]);
                    x = [a[0][0] * xs[0] + a[0][1] * xs[1] + b[0] * s.tau[k], a[1][0] * xs[0] + a[1][1] * xs[1] + b[1] * s.tau[k]];
                }
                let j = cost(qp, &s.tau);
                let slack = 1e-9 * (1.0 + last.abs());
                assert!(j <= last + slack, "{what}: budget {budget}: cost {j} above the previous {last}");
                assert!(j >= best - slack, "{what}: budget {budget}: cost {j} below the optimum {best}");
                decreased += usize::from(j < last - slack);
                last = j;
                cut += 1;
            }
        }
    }
    assert!(cut >= 100 && decreased >= cut / 4, "{cut} budget-limited runs, {decreased} descents");
}

/// Identity dynamics and map, impact at the last node; only input `j` moves the state
/// (`b_j = [0.02, 1]`): eq. QP is one-dimensional in `u_j` (every other input's optimum is 0).
fn single_input_qp(j: usize, lo: f64, hi: f64) -> QpData {
    let mut b = [[0.0; 2]; N];
    b[j] = [0.02, 1.0];
    QpData {
        x0: [0.1, -2.0],
        a: [[[1.0, 0.0], [0.0, 1.0]]; N],
        b,
        dt: [0.0; N],
        r_c: [0.0; N],
        x_des: [[0.0, 3.0]; N + 1],
        x_imp_des: [0.0, 3.0],
        k_imp: N,
        map: crate::impact::Affine { m: [[1.0, 0.0], [0.0, 1.0]], c: [0.0; 2] },
        u_min: lo,
        u_max: hi,
        q: [200.0, 1.0],
        q_imp: [2000.0, 10.0],
        h: 0.01,
        m: 30.0,
        g: 9.81,
    }
}

/// Phase 1's next set comes from the Newton step `u_k − g_k / (2 S_k)` on each input (`2 S_k`
/// the cost's curvature in `u_k`, the later inputs re-optimized). On a QP with one effective
/// input that step is exact, so a warm start from the wrong bound needs one sweep to free the
/// input (or move it to the right bound) and one to confirm: two sweeps, from either side.
#[test]
fn one_newton_step_frees_an_input_held_at_the_wrong_bound() {
    let j = 10;
    let wide = single_input_qp(j, -10.0, 10.0);
    let e = |u: f64| {
        let mut t = [0.0; N];
        t[j] = u;
        cost(&wide, &t)
    };
    // eq. QP along u_j: J(u) = J(0) + J'(0) u + J''/2 u², from three exact samples
    let (d1, d2) = ((e(1.0) - e(-1.0)) / 2.0, e(1.0) - 2.0 * e(0.0) + e(-1.0));
    let u_star = -d1 / d2;
    assert!(u_star > 1.0 && u_star < 9.0 && d2 > 20.0, "u* = {u_star}, curvature {d2}: want inside [-10, 10], far from 1");
    // (upper bound, optimum, sweeps from free, from the upper bound, from the lower bound)
    for (hi, want, sweeps) in [(10.0, u_star, [1, 2, 2]), (u_star - 1.0, u_star - 1.0, [2, 1, 2])] {
        let qp = single_input_qp(j, -10.0, hi);
        for (from, sweeps) in [(0i8, sweeps[0]), (1, sweeps[1]), (-1, sweeps[2])] {
            let mut s = Solver::new();
            s.set = [0; N];
            s.set[j] = from;
            s.warm = true;
            let st = s.solve_with(&qp, true, FULL_BUDGET);
            let what = format!("bounds [-10, {hi}], input {j} starting at bound {from}");
            assert_eq!(st, Status::Optimal, "{what}");
            assert!((s.tau[j] - want).abs() <= 1e-9 * (1.0 + want.abs()), "{what}: tau = {} want {want}", s.tau[j]);
            assert!(s.tau.iter().enumerate().all(|(k, &u)| k == j || u.abs() <= 1e-12), "{what}: other inputs not 0");
            assert_eq!(s.iterations, sweeps, "{what}: sweeps");
        }
    }
}

/// Phase 2 on the one-input QP: the inputs that do not move the state sit at their optimum 0
/// from the first step on (a zero step for them while input `j` is still moving or blocked):
/// the result is phase 1's from every start, and every iterate on the way is feasible.
#[test]
fn phase_two_leaves_inputs_with_a_zero_step_alone() {
    let j = 10;
    for hi in [10.0, 3.0] {
        let qp = single_input_qp(j, -10.0, hi);
        let mut cold = Solver::new();
        assert_eq!(cold.solve(&qp), Status::Optimal);
        assert_kkt(&qp, &cold.tau, "phase 1");
        // the other inputs start at 0 of either sign: one of them is bit for bit their optimum
        // (`-0 b e / S`), so their step is exactly +0
        for (uj, z) in [0.0, -10.0, 10.0, 2.0].into_iter().flat_map(|u| [(u, 0.0), (u, -0.0)]) {
            let mut start = [z; N];
            start[j] = uj;
            let what = format!("bounds [-10, {hi}], start u_{j} = {uj}, the others {z:?}");
            let (s, st) = phase2(&qp, &start, FULL_BUDGET);
            assert_eq!(st, Status::Optimal, "{what}");
            assert_kkt(&qp, &s.tau, &what);
            for k in 0..N {
                assert!((s.tau[k] - cold.tau[k]).abs() <= 1e-9, "{what}: tau[{k}] {} vs phase 1's {}", s.tau[k], cold.tau[k]);
            }
            // and every iterate on the way is feasible (a budget-limited result)
            for budget in 1..s.iterations {
                let (b, st) = phase2(&qp, &start, budget);
                assert_eq!(st, Status::BudgetExhausted, "{what}: budget {budget}");
                assert!(b.tau.iter().all(|&u| u >= qp.u_min && u <= qp.u_max), "{what}: budget {budget}: {:?}", b.tau);
            }
        }
    }
}

/// A solve that fails (empty or non-finite bounds, a non-positive or NaN weight H, a non-finite
/// state, a non-convex cost) leaves no usable
/// result: the torques are zeroed and the warm start forgets the last active set.
#[test]
fn a_failed_solve_zeroes_the_torques_and_forgets_the_set() {
    let good = single_input_qp(10, -10.0, 3.0);
    let mut bad = [(); 9].map(|_| good.clone());
    bad[0].u_min = 5.0;
    bad[1].h = 0.0;
    bad[2].h = f64::NAN;
    bad[3].x0 = [f64::NAN, 0.0];
    bad[4].u_min = f64::NAN;
    bad[5].u_max = f64::INFINITY;
    bad[6].x0 = [0.0, f64::NEG_INFINITY];
    // negative state weights: the cost is not convex in u_10 (2 S_10 < 0), no minimum
    bad[7].q = [-200.0, -1.0];
    bad[7].q_imp = [-2000.0, -10.0];
    // a finite state so large that the costates overflow: no finite torques
    bad[8].x0 = [1e306, 1e306];
    let mut want = [Fault::MpcBadInput; 9];
    want[0] = Fault::MpcInfeasible;
    want[7] = Fault::MpcNumerical;
    want[8] = Fault::MpcNumerical;
    for (qp, f) in bad.iter().zip(want) {
        let mut s = Solver::new();
        assert_eq!(s.solve(&good), Status::Optimal);
        assert_eq!((s.tau[10], s.active(), s.warm), (3.0, 1, true), "the good solve: input 10 at its upper bound");
        let st = s.solve_with(qp, true, FULL_BUDGET);
        assert_eq!(st, Status::Failed(f));
        assert!(!st.usable());
        assert!(s.tau.iter().all(|&u| u == 0.0), "{f:?}: torques not zeroed");
        assert!(!s.warm, "{f:?}: the active set is still offered to a warm start");
    }
}
