//! Stance-ankle MPC: the core's riccati solver vs the reference (CasADi generated C, through
//! FFI), bounds, bad inputs, warm start and budget, the stage data against the ALIP
//! discretization and the grid rule, and the orbit interpolated across the velocity grid.
#![allow(clippy::needless_range_loop)] // 2x2 blocks compared entry by entry
mod common;
use mtc::alip;
use mtc::impact::{self, ImpactMap};
use mtc::Fault;
use mtc_tools::mpc::{random_cases, tick_sequence, Mpc, SolverKind, Status, N};

const BAD: Status = Status::Failed(Fault::MpcBadInput);

fn terrains() -> Vec<&'static str> {
    let t: Vec<&str> = mtc::terrain::TERRAINS.iter().map(|e| e.name).collect();
    assert!(!t.is_empty(), "no terrain MPC compiled in (run `mtc gen`; MTC_TERRAINS must include one)");
    t
}

/// >= 1000 random feasible cases on the first terrain (and 150 on every other), incl. active bounds.
#[test]
fn default_matches_reference_on_random_cases() {
    for (i, name) in terrains().into_iter().enumerate() {
        let mut mpc = Mpc::new(name).unwrap();
        let count = if i == 0 { 1000 } else { 150 };
        let cases = random_cases(mpc.consts(), count, 11 + i as u64);
        let (mut worst, mut with_active, mut with_free) = (0.0f64, 0usize, 0usize);
        for (j, p) in cases.iter().enumerate() {
            let sr = mpc.solve(SolverKind::Reference, p);
            assert_eq!(sr, Status::Optimal, "{name} case {j}: reference {sr:?} for {p:?}");
            let tr = mpc.reference.tau.clone();
            let sd = mpc.solve(SolverKind::Riccati, p);
            assert_eq!(sd, Status::Optimal, "{name} case {j}: riccati {sd:?}");
            let td = mpc.core.tau();
            let mut active = false;
            for k in 0..td.len() {
                let d = (td[k] - tr[k]).abs();
                worst = worst.max(d);
                assert!(d <= 1e-6, "{name} case {j} k {k}: default {} vs reference {} (|d| {d:e})", td[k], tr[k]);
                assert!(td[k] >= p.u_min && td[k] <= p.u_max, "{name} case {j}: default tau {} outside bounds", td[k]);
                assert!(tr[k] >= p.u_min - 1e-9 && tr[k] <= p.u_max + 1e-9, "{name} case {j}: reference outside bounds");
                if td[k] == p.u_min || td[k] == p.u_max {
                    active = true;
                }
            }
            if active {
                with_active += 1;
            } else {
                with_free += 1;
            }
            // predicted states agree too (same dynamics)
            for k in 0..=N {
                for c in 0..2 {
                    let (a, b) = (mpc.core.x()[k][c], mpc.reference.x[k][c]);
                    assert!((a - b).abs() <= 1e-6 * (1.0 + a.abs()), "{name} case {j} x[{k}][{c}]: {a} vs {b}");
                }
            }
        }
        eprintln!("{name}: {count} cases, {with_active} with active bounds, max |dtau| {worst:e}");
        assert!(with_active >= count / 5, "{name}: only {with_active} of {count} cases have active bounds");
        assert!(with_free >= count / 10, "{name}: only {with_free} of {count} cases are unconstrained");
    }
}

#[test]
fn bad_inputs_give_a_status() {
    let name = terrains()[0];
    let mut mpc = Mpc::new(name).unwrap();
    let good = mpc.params(-0.1, 12.0, 0.2, ImpactMap::Linearized, None);
    for kind in [SolverKind::Riccati, SolverKind::Reference] {
        assert_eq!(mpc.solve(kind, &good), Status::Optimal);
        let mut p = good;
        p.theta_c = f64::NAN;
        assert_eq!(mpc.solve(kind, &p), BAD, "NaN theta");
        assert!(mpc.tau(kind).iter().all(|&t| t == 0.0), "tau zeroed on bad input");
        let mut p = good;
        p.l = f64::INFINITY;
        assert_eq!(mpc.solve(kind, &p), BAD, "inf L");
        let mut p = good;
        p.t_imp = -0.01;
        assert_eq!(mpc.solve(kind, &p), BAD, "negative time to impact");
        let mut p = good;
        p.t_imp = f64::NAN;
        assert_eq!(mpc.solve(kind, &p), BAD, "NaN time to impact");
        let mut p = good;
        p.map.m[1][0] = f64::NAN;
        assert_eq!(mpc.solve(kind, &p), BAD, "NaN impact map");
        let mut p = good;
        p.u_min = 10.0;
        p.u_max = -10.0;
        assert_eq!(mpc.solve(kind, &p), Status::Failed(Fault::MpcInfeasible), "empty bounds");
        // zero time to impact and beyond the step are clamped, still solvable
        let mut p = good;
        p.t_imp = 0.0;
        assert_eq!(mpc.solve(kind, &p), Status::Optimal, "t_imp = 0");
        p.t_imp = 10.0;
        assert_eq!(mpc.solve(kind, &p), Status::Optimal, "t_imp > T");
        // equal bounds: tau is pinned
        let mut p = good;
        p.u_min = 3.0;
        p.u_max = 3.0;
        assert_eq!(mpc.solve(kind, &p), Status::Optimal, "u_min == u_max");
        assert!(mpc.tau(kind).iter().all(|&t| (t - 3.0).abs() < 1e-9));
    }
}

/// The generated data (C from CasADi) against the Rust ZOH of eq. newALIP and the grid rule.
#[test]
fn generated_stage_data_matches_alip_zoh_and_grid() {
    for name in terrains() {
        let mut mpc = Mpc::new(name).unwrap();
        let c = *mpc.consts();
        for &t_imp in &[0.0005, 0.013, 0.1, 0.2, 0.333, c.t_step, 2.0 * c.t_step] {
            let p = mpc.params(0.0, 0.0, t_imp, ImpactMap::Linearized, None);
            assert_eq!(mpc.eval_data(&p), Ok(()));
            let qp = mpc.qp();
            let n = qp.n();
            let tc = t_imp.clamp(c.t_imp_min, c.t_step);
            let kimp = ((n as f64 * tc / c.t_step + 0.5).floor() as usize).clamp(1, n);
            assert_eq!(qp.k_imp(), kimp, "{name} t_imp {t_imp}");
            let pre: f64 = qp.dt()[..kimp].iter().sum();
            let all: f64 = qp.dt().iter().sum();
            assert!((pre - tc).abs() < 1e-12, "{name}: intervals before impact sum to {pre}, want {tc}");
            if kimp < n {
                assert!((all - c.t_step).abs() < 1e-12, "{name}: horizon {all}, want one step {}", c.t_step);
            }
            for k in 0..n {
                let (a, b) = alip::zoh(qp.r_c()[k], qp.dt()[k], c.m, c.g);
                for i in 0..2 {
                    assert!((qp.b()[k][i] - b[i]).abs() <= 1e-12 * (1.0 + b[i].abs()), "{name} b[{k}]");
                    for j in 0..2 {
                        assert!((qp.a()[k][i][j] - a[i][j]).abs() <= 1e-12 * (1.0 + a[i][j].abs()), "{name} A[{k}]");
                    }
                }
            }
            // node k_imp is the pre-impact state of the orbit; the impact target is its plus state
            let xm = [c.nominal.minus.theta_c, c.nominal.minus.l];
            assert!((qp.x_des()[kimp][0] - xm[0]).abs() < 1e-9 && (qp.x_des()[kimp][1] - xm[1]).abs() < 1e-6, "{name}: x_des at k_imp");
            assert_eq!(qp.x_imp_des(), [c.nominal.plus.theta_c, c.nominal.plus.l]);
            // r_c of every interval is the orbit's at the interval's midpoint time
            let tnow = c.t_step - tc;
            let mut t0 = 0.0;
            for k in 0..n {
                let tm = if k < kimp { tnow + t0 + 0.5 * qp.dt()[k] } else { t0 - tc + 0.5 * qp.dt()[k] };
                let want = mpc.core.orbit().at(tm.clamp(0.0, c.t_step))[0];
                assert!((qp.r_c()[k] - want).abs() < 1e-9, "{name} t_imp {t_imp}: r_c[{k}] {} vs orbit {want}", qp.r_c()[k]);
                // x_des of node k is the orbit's [θ_c, L] at the node's time (this step's up to
                // the impact, the next step's after it)
                let tn = if k <= kimp { tnow + t0 } else { t0 - tc };
                let want = mpc.core.orbit().at(tn.clamp(0.0, c.t_step));
                for i in 0..2 {
                    let d = (qp.x_des()[k][i] - want[i + 1]).abs();
                    assert!(
                        d < 1e-9 * (1.0 + want[i + 1].abs()),
                        "{name} t_imp {t_imp}: x_des[{k}][{i}] {} vs orbit {}",
                        qp.x_des()[k][i],
                        want[i + 1]
                    );
                }
                t0 += qp.dt()[k];
            }
            let want = mpc.core.orbit().at((if kimp == n { tnow + t0 } else { t0 - tc }).clamp(0.0, c.t_step));
            for i in 0..2 {
                assert!((qp.x_des()[n][i] - want[i + 1]).abs() < 1e-9 * (1.0 + want[i + 1].abs()), "{name} t_imp {t_imp}: x_des[N][{i}]");
            }
            // the weights, bounds, start and map of the parameters and constants, as given
            assert_eq!((qp.q(), qp.q_imp(), qp.h(), qp.m(), qp.g()), (c.q, c.q_imp, c.h, c.m, c.g), "{name}: constants");
            assert_eq!((qp.u_min(), qp.u_max(), qp.x0(), qp.map()), (p.u_min, p.u_max, [p.theta_c, p.l], p.map), "{name}: parameters");
        }
    }
}

/// ZOH of eq. newALIP against a fine RK4 integration of the continuous model (r_c constant).
#[test]
fn zoh_matches_rk4() {
    let (m, g, r, dt, tau) = (31.9, 9.81, 0.9, 0.01, 7.0);
    let (a, b) = alip::zoh(r, dt, m, g);
    let mut x = [0.05, 3.0];
    let x0 = x;
    let steps = 1000;
    let h = dt / steps as f64;
    for _ in 0..steps {
        let k1 = alip::rhs(x, tau, r, m, g);
        let k2 = alip::rhs([x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]], tau, r, m, g);
        let k3 = alip::rhs([x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]], tau, r, m, g);
        let k4 = alip::rhs([x[0] + h * k3[0], x[1] + h * k3[1]], tau, r, m, g);
        for i in 0..2 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    for i in 0..2 {
        let z = a[i][0] * x0[0] + a[i][1] * x0[1] + b[i] * tau;
        assert!((z - x[i]).abs() < 1e-10 * (1.0 + x[i].abs()), "ZOH {z} vs RK4 {}", x[i]);
    }
}

/// The generated linearized-map constants (Python, per grid gait) equal the Rust implementation.
#[test]
fn generated_impact_constants_match_runtime() {
    for t in mtc::terrain::TERRAINS {
        for (k, g) in t.gaits.iter().enumerate() {
            let lin = impact::linearized(&g.orbit.nominal());
            let gm = g.orbit.linearized;
            for i in 0..2 {
                assert!((lin.c[i] - gm.c[i]).abs() < 1e-9 * (1.0 + gm.c[i].abs()), "{}[{k}] c[{i}]", t.name);
                for j in 0..2 {
                    assert!((lin.m[i][j] - gm.m[i][j]).abs() < 1e-9 * (1.0 + gm.m[i][j].abs()), "{}[{k}] M[{i}][{j}]", t.name);
                }
            }
        }
    }
}

#[test]
fn unknown_terrain_is_a_clear_error() {
    let e = Mpc::new("no-such-terrain").err().expect("must fail");
    assert!(e.contains("no-such-terrain") && e.contains("compiled"), "{e}");
    for t in terrains() {
        assert!(e.contains(t), "the message lists the compiled terrains: {e}");
    }
}

/// The earlier map (eq. LAplus linearized at a pre-impact state) runs through both solvers alike.
#[test]
fn reduced_order_map_in_the_horizon() {
    let name = terrains()[0];
    let mut mpc = Mpc::new(name).unwrap();
    let c = *mpc.consts();
    let x_pre = [c.nominal.minus.theta_c + 0.02, c.nominal.minus.l - 1.0];
    let p = mpc.params(c.nominal.plus.theta_c + 0.03, c.nominal.plus.l + 2.0, 0.6 * c.t_step, ImpactMap::ReducedOrder, Some(x_pre));
    assert_ne!(p.map, c.linearized);
    assert_eq!(mpc.solve(SolverKind::Reference, &p), Status::Optimal);
    let tr = mpc.reference.tau.clone();
    assert_eq!(mpc.solve(SolverKind::Riccati, &p), Status::Optimal);
    let d = tr.iter().zip(mpc.core.tau()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(d <= 1e-6, "max |dtau| {d}");
    // the post-impact prediction is eq. LAplus's tangent at x_pre applied to the pre-impact state
    let xi = p.map.apply(mpc.core.x()[mpc.qp().k_imp()]);
    assert_eq!(xi, mpc.core.x_imp());
    // ... and it honours eq. LAplus itself: exact at x_pre, and at the predicted pre-impact
    // state (here about 0.03 rad, 1 N m s from x_pre) off the nonlinear map only to second order
    let at_pre = (p.map.apply(x_pre), impact::reduced_order(x_pre, &c.nominal));
    assert!((at_pre.0[0] - at_pre.1[0]).abs() < 1e-9 && (at_pre.0[1] - at_pre.1[1]).abs() < 1e-7, "{at_pre:?}");
    let xk = mpc.core.x()[mpc.qp().k_imp()];
    let nl = impact::reduced_order(xk, &c.nominal);
    let d = ((xk[0] - x_pre[0]).abs(), (xk[1] - x_pre[1]).abs());
    assert!(d.0 > 0.01 || d.1 > 0.3, "the prediction should move away from x_pre ({d:?})");
    let x_imp = mpc.core.x_imp();
    let e = ((x_imp[0] - nl[0]).abs(), (x_imp[1] - nl[1]).abs());
    let d2 = d.0 * d.0 + (d.1 / 30.0) * (d.1 / 30.0); // theta and L/30 on a par (L about 30 theta)
    assert!(e.1 < 10.0 * d2, "x_imp {x_imp:?} vs eq. LAplus {nl:?} at {xk:?} (x_pre {x_pre:?})");
    // theta line: second order, i.e. halving the step from x_pre quarters the error, once the
    // step is small enough for the quadratic term to dominate. (A fixed constant does not fit every
    // orbit: eq. LAplus's theta line -acos((r- cos th - P^z)/r+) is a hyperbola in th with curvature
    // ~1/|th+| at th = 0, where the optimized orbits impact, so at the full step higher orders can
    // still be large: there only "at least second order" is asserted.)
    let err_at = |h: f64| {
        let x = [x_pre[0] + h * (xk[0] - x_pre[0]), x_pre[1] + h * (xk[1] - x_pre[1])];
        (p.map.apply(x)[0] - impact::reduced_order(x, &c.nominal)[0]).abs()
    };
    let (e1, e2, e4, e8) = (err_at(1.0), err_at(0.5), err_at(0.25), err_at(0.125));
    assert!((e.0 - e1).abs() <= 1e-12 * (1.0 + e1), "the full step is x_imp's error");
    assert!(
        e1 < 1e-12 || (e1 / e2 >= 3.0 && (3.0..5.5).contains(&(e4 / e8))),
        "theta errors {e1}, {e2}, {e4}, {e8} at steps 1, 1/2, 1/4, 1/8 from x_pre toward {xk:?}: not second order"
    );
}

/// Warm start: on closed-loop tick sequences the warm-started riccati solver reaches the same
/// optimum as a cold start, in fewer Riccati sweeps on average.
#[test]
fn warm_start_matches_cold_and_saves_sweeps() {
    let name = terrains()[0];
    let mut mpc = Mpc::new(name).unwrap();
    let starts = random_cases(mpc.consts(), 30, 5);
    let (mut cold_sweeps, mut warm_sweeps, mut ticks, mut active) = (0, 0, 0, 0);
    for p0 in &starts {
        let seq = tick_sequence(&mut mpc, p0, 30);
        assert!(seq.len() > 1);
        assert_eq!(mpc.core.solve(&seq[0]), Status::Optimal);
        for p in &seq[1..] {
            assert_eq!(mpc.core.solve_warm(p, 1000), Status::Optimal, "{name}: warm, full budget");
            let warm = *mpc.core.tau();
            warm_sweeps += mpc.core.solver().iterations();
            active += usize::from(mpc.core.solver().active() > 0);
            let mut cold = mpc.core.clone();
            assert_eq!(cold.solve(p), Status::Optimal);
            cold_sweeps += cold.solver().iterations();
            ticks += 1;
            for (a, b) in warm.iter().zip(cold.tau()) {
                assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{name}: warm {a} vs cold {b}");
            }
        }
    }
    eprintln!("{name}: {ticks} ticks ({active} with active bounds): {warm_sweeps} warm sweeps, {cold_sweeps} cold");
    assert!(active >= ticks / 10, "too few ticks with active bounds ({active} of {ticks}): warm start barely exercised");
    assert!(warm_sweeps < cold_sweeps, "warm start used {warm_sweeps} sweeps, cold {cold_sweeps}");
}

/// A budget too small for the active set returns `BudgetExhausted` with a feasible result:
/// torques inside the bounds, states that are the dynamics' simulation of them.
#[test]
fn exhausted_budget_gives_a_feasible_clamped_result() {
    let name = terrains()[0];
    let mut mpc = Mpc::new(name).unwrap();
    let mut seen = 0;
    for p in random_cases(mpc.consts(), 60, 3) {
        if mpc.core.solve(&p) != Status::Optimal || mpc.core.solver().iterations() < 3 {
            continue; // an easy case: one or two sweeps solve it
        }
        let s = mpc.core.solve_with(&p, false, 1);
        assert_eq!(s, Status::BudgetExhausted, "{name}: one cold sweep cannot settle a case that needs three");
        assert!(s.usable());
        assert_eq!(mpc.core.solver().iterations(), 1);
        let (qp, tau, x) = (mpc.qp().clone(), *mpc.core.tau(), *mpc.core.x());
        assert!(tau.iter().all(|&t| t >= qp.u_min() && t <= qp.u_max()), "{name}: budget result outside the bounds");
        assert_eq!(x[0], qp.x0());
        for k in 0..N {
            let xs = if k == qp.k_imp() { qp.map().apply(x[k]) } else { x[k] };
            let (a, b) = (qp.a()[k], qp.b()[k]);
            for i in 0..2 {
                let want = a[i][0] * xs[0] + a[i][1] * xs[1] + b[i] * tau[k];
                assert!((x[k + 1][i] - want).abs() <= 1e-9 * (1.0 + want.abs()), "{name}: x[{}] is not the simulation", k + 1);
            }
        }
        seen += 1;
    }
    assert!(seen >= 5, "only {seen} cases needed more than two sweeps");
}

/// The orbit is interpolated across the velocity grid by the commanded velocity: at a grid point
/// it is that gait's, midway the average (tables, step time, impact states), the linearized map
/// is recomputed from the interpolated orbit, and a command outside the grid is clamped.
#[test]
fn orbit_interpolates_across_the_velocity_grid() {
    let mut checked = 0;
    for t in mtc::terrain::TERRAINS.iter().filter(|t| t.gaits.len() >= 2) {
        let mut m = mtc::mpc::Mpc::new(t).unwrap();
        // gaits[0] and gaits[1] are neighbours on the grid's last axis (row-major, last axis fastest)
        let (g0, g1) = (&t.gaits[0], &t.gaits[1]);
        let at = |g: &mtc::terrain::Gait| [g.velocity[0], g.velocity.get(1).copied().unwrap_or(0.0)];
        let (v0, v1) = (at(g0), at(g1));
        let mid = [0.5 * (v0[0] + v1[0]), 0.5 * (v0[1] + v1[1])];
        m.set_velocity(v0).unwrap();
        assert_eq!(&m.orbit().rows, g0.orbit.table);
        m.set_velocity([v0[0] - 5.0, v0[1] - 5.0]).unwrap();
        assert_eq!(&m.orbit().rows, g0.orbit.table, "{}: clamped at the grid's edge", t.name);
        m.set_velocity(mid).unwrap();
        for (i, r) in m.orbit().rows.iter().enumerate() {
            for c in 0..3 {
                let want = 0.5 * (g0.orbit.table[i][c] + g1.orbit.table[i][c]);
                assert!((r[c] - want).abs() <= 1e-12 * (1.0 + want.abs()), "{}: row {i}", t.name);
            }
        }
        let c = *m.consts();
        assert!((c.t_step - 0.5 * (g0.step_time + g1.step_time)).abs() < 1e-15);
        assert!((c.nominal.minus.l - 0.5 * (g0.orbit.minus.l + g1.orbit.minus.l)).abs() < 1e-12);
        // the mass and gravity of the stage model (eq. newALIP) and of the nominal: averaged too
        assert!((c.m - 0.5 * (g0.orbit.mass + g1.orbit.mass)).abs() <= 1e-12 * c.m, "{}: mass {}", t.name, c.m);
        assert!((c.nominal.m - c.m).abs() <= 1e-12 * c.m, "{}: nominal mass {}", t.name, c.nominal.m);
        assert!((c.g - 0.5 * (g0.orbit.g + g1.orbit.g)).abs() <= 1e-12 * c.g, "{}: gravity {}", t.name, c.g);
        for i in 0..2 {
            let want = 0.5 * (g0.orbit.p_st_sw[i] + g1.orbit.p_st_sw[i]);
            assert!((c.nominal.p_st_sw[i] - want).abs() <= 1e-12, "{}: p_st_sw[{i}] {} vs {want}", t.name, c.nominal.p_st_sw[i]);
        }
        assert_eq!((m.name(), m.terrain().name), (t.name, t.name));
        assert_eq!(c.linearized, impact::linearized(&c.nominal));
        let differs = g0.orbit.table.iter().zip(g1.orbit.table.iter()).any(|(a, b)| (a[2] - b[2]).abs() > 1e-6);
        assert!(differs, "{}: the grid gaits' orbits are alike: nothing interpolated", t.name);
        assert_eq!(m.set_velocity([f64::NAN, 0.0]), Err(Fault::MpcBadInput));
        assert_eq!(m.velocity(), mid, "a refused command changes nothing");
        checked += 1;
    }
    if std::env::var_os("MTC_TERRAINS").is_none() {
        assert!(checked > 0, "no terrain with a velocity grid (flat has one)");
    }
}

/// `mtc bench mpc`: the JSON summary and the last line `speedup: X` (no timing asserted, only
/// that both solvers solved every case alike and the ratio is the one of the medians printed).
#[test]
fn bench_mpc_reports_agreement_and_speedup() {
    let name = terrains()[0];
    let out = std::process::Command::new(common::mtc_bin())
        .args(["bench", "mpc", "--terrain", name, "--cases", "40", "--json"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    let v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    let speedup: f64 = lines[1].strip_prefix("speedup: ").expect("last line speedup: X").parse().unwrap();
    let (rm, dm) = (v["reference_us"]["median"].as_f64().unwrap(), v["default_us"]["median"].as_f64().unwrap());
    assert!(rm > 0.0 && dm > 0.0);
    assert!((speedup - rm / dm).abs() <= 0.05 + 1e-3 * speedup, "speedup {speedup} vs medians {rm} / {dm}");
    assert_eq!(v["cases"], 40);
    assert_eq!(v["not_optimal"]["reference"], 0, "{text}");
    assert_eq!(v["not_optimal"]["default"], 0, "{text}");
    assert!(v["max_abs_dtau"].as_f64().unwrap() <= 1e-6, "{text}");
    let w = &v["warm_us"];
    assert!(w["ticks"].as_u64().unwrap() > 0 && w["median"].as_f64().unwrap() > 0.0, "{text}");
    assert!(
        w["mean_sweeps"].as_f64().unwrap() >= 1.0 && w["mean_sweeps"].as_f64().unwrap() <= w["budget_sweeps"].as_f64().unwrap(),
        "{text}"
    );
    assert!(w["max_abs_dtau0_vs_cold"].as_f64().unwrap() <= 1e-6, "{text}");
    // zero cases is bad input, one line, exit 2
    let bad = std::process::Command::new(common::mtc_bin()).args(["bench", "mpc", "--cases", "0"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&bad.stderr).lines().filter(|l| l.contains("error")).count(), 1);
}

/// The paper's literal map runs through both solvers alike and is the map the QP carries.
#[test]
fn literal_linearized_map_in_the_horizon() {
    let name = terrains()[0];
    let mut mpc = Mpc::new(name).unwrap();
    let c = *mpc.consts();
    let p = mpc.params(c.nominal.plus.theta_c + 0.03, c.nominal.plus.l + 2.0, 0.6 * c.t_step, ImpactMap::LinearizedLiteral, None);
    assert_eq!(p.map, impact::linearized_literal(&c.nominal));
    assert_eq!(p.map.m[1][1], 1.0);
    assert_eq!(mpc.solve(SolverKind::Reference, &p), Status::Optimal);
    let tr = mpc.reference.tau.clone();
    assert_eq!(mpc.solve(SolverKind::Riccati, &p), Status::Optimal);
    assert_eq!(mpc.qp().map(), p.map);
    let d = tr.iter().zip(mpc.core.tau()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(d <= 1e-6, "max |dtau| {d}");
}

/// Malformed registry data (only possible by editing generated/) is refused at set-up with the
/// field named, never a panic later.
#[test]
fn malformed_terrain_data_is_refused() {
    use mtc::terrain::{BadTerrain, Terrain};
    let good = mtc::terrain::find(terrains()[0]).unwrap();
    assert_eq!(good.check(), Ok(()));
    let leak = |t: Terrain| -> &'static Terrain { Box::leak(Box::new(t)) };
    let mut mpc_cfg = good.mpc;
    mpc_cfg.h = 0.0;
    let cases: [(&str, &'static Terrain); 3] = [
        ("no gaits", leak(Terrain { name: "x", axes: good.axes, mpc: good.mpc, gaits: &[] })),
        ("zero weight", leak(Terrain { name: "x", axes: good.axes, mpc: mpc_cfg, gaits: good.gaits })),
        (
            "grid mismatch",
            leak(Terrain { name: "x", axes: &[], mpc: good.mpc, gaits: if good.gaits.len() > 1 { good.gaits } else { &[] } }),
        ),
    ];
    for (what, t) in cases {
        let e: BadTerrain = t.check().expect_err(what);
        assert!(!e.0.is_empty(), "{what}");
        assert!(mtc::mpc::Mpc::new(t).is_err(), "{what}: Mpc::new must refuse");
        assert!(mtc::foot_placement::Placer::new(t).is_err(), "{what}: Placer::new must refuse");
        assert!(mtc::gait_table::GaitTable::new(t).is_err(), "{what}: GaitTable::new must refuse");
    }
}

/// Phase 1 (primal-dual active set) settles on its own within [`PDAS_ITERS`] sweeps on the random
/// cases of every terrain, bounds active or not: the slower primal phase 2 is a fallback, not the
/// normal path (a phase 1 that only almost works still gives right torques through phase 2, so
/// only this count shows it). Counts the phase-2 fallbacks (a solve past `PDAS_ITERS` sweeps).
#[test]
fn first_phase_settles_within_its_budget_on_random_cases() {
    use mtc::mpc::active_set::PDAS_ITERS;
    let (mut total, mut fallbacks, mut at_upper, mut at_lower, mut max_sweeps) = (0, 0, 0, 0, 0);
    for (i, name) in terrains().into_iter().enumerate() {
        let mut mpc = Mpc::new(name).unwrap();
        let count = if i == 0 { 600 } else { 150 };
        for p in random_cases(mpc.consts(), count, 21 + i as u64) {
            assert_eq!(mpc.core.solve(&p), Status::Optimal, "{name}");
            let it = mpc.core.solver().iterations();
            max_sweeps = max_sweeps.max(it);
            fallbacks += usize::from(it > PDAS_ITERS);
            at_upper += usize::from(mpc.core.tau().contains(&p.u_max));
            at_lower += usize::from(mpc.core.tau().contains(&p.u_min));
            total += 1;
        }
    }
    eprintln!(
        "{total} cases ({at_upper} at the upper bound, {at_lower} at the lower): {fallbacks} phase-2 fallbacks, max {max_sweeps} sweeps"
    );
    assert!(at_upper >= total / 20 && at_lower >= total / 20, "bounds barely active: {at_upper} upper, {at_lower} lower of {total}");
    assert_eq!(fallbacks, 0, "phase 1 did not settle in {fallbacks} of {total} cases (max {max_sweeps} sweeps)");
}

/// The status names `mtc mpc solve` prints (documented on `Status::name`).
#[test]
fn status_names_are_the_printed_ones() {
    assert_eq!(Status::Optimal.name(), "optimal");
    assert_eq!(Status::BudgetExhausted.name(), "iteration_limit");
    assert_eq!(Status::Failed(Fault::MpcInfeasible).name(), "infeasible");
    assert_eq!(Status::Failed(Fault::MpcBadInput).name(), "bad_input");
    assert_eq!(Status::Failed(Fault::MpcNumerical).name(), "numerical_error");
    // only the optimum and the budget's feasible result may be applied
    assert!(Status::Optimal.usable() && Status::BudgetExhausted.usable());
    for f in [Fault::MpcInfeasible, Fault::MpcBadInput, Fault::MpcNumerical] {
        assert!(!Status::Failed(f).usable(), "{f:?}");
    }
}

/// The orbit table's grid is numpy's `linspace(0, T, ORBIT_GRID)`: node `i` at `i (T / (G − 1))`,
/// the last one exactly `T`; at every node the interpolation returns that row exactly (also
/// for step times where `(G − 1) (T / (G − 1))` rounds away from `T`).
#[test]
fn orbit_table_returns_its_rows_exactly_at_the_linspace_nodes() {
    use mtc::mpc::problem::OrbitTable;
    use mtc::terrain::ORBIT_GRID;
    let g = (ORBIT_GRID - 1) as f64;
    let mut rows = [[0.0; 3]; ORBIT_GRID];
    for (i, r) in rows.iter_mut().enumerate() {
        let x = i as f64;
        *r = [1.0 + 0.5 * x, x * x, -3.0 * x];
    }
    let mut rounded = 0;
    for j in 0..200 {
        let t_step = 0.3 + 0.0037 * j as f64;
        rounded += usize::from(g * (t_step / g) != t_step);
        let o = OrbitTable { t_step, rows };
        for i in 0..ORBIT_GRID {
            let t = if i + 1 == ORBIT_GRID { t_step } else { i as f64 * (t_step / g) };
            assert_eq!(o.at(t), rows[i], "T = {t_step}: node {i} at t = {t}");
        }
    }
    assert!(rounded > 10, "only {rounded} step times where the last node differs from (G - 1) step");
}

/// Stage data that is not finite (an orbit with r_c = 0 gives an infinite ALIP frequency, a NaN
/// in the table a NaN target) is refused by `fill` with `MpcNumerical`, not handed to a solver.
#[test]
fn non_finite_stage_data_is_refused() {
    use mtc::mpc::problem::QpData;
    let mut mpc = mtc::mpc::Mpc::new(mtc::terrain::TERRAINS[0]).unwrap();
    let (c, orbit) = (*mpc.consts(), *mpc.orbit());
    let p = mpc.params(0.0, 0.0, 0.5 * c.t_step, ImpactMap::Linearized, None);
    let mut qp = QpData::new(&c);
    assert_eq!(qp.fill(&c, &orbit, &p), Ok(()));
    for (col, v, what) in [(0, 0.0, "r_c = 0"), (0, f64::NAN, "r_c NaN"), (1, f64::NAN, "theta_c NaN"), (2, f64::INFINITY, "L inf")] {
        let mut bad = orbit;
        for r in bad.rows.iter_mut() {
            r[col] = v;
        }
        assert_eq!(qp.fill(&c, &bad, &p), Err(Fault::MpcNumerical), "{what}");
    }
    assert!(mpc.eval_data(&p).is_ok());
}
