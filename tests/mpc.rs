//! Stance-ankle MPC: default vs reference (both compiled generated C, called through FFI),
//! bounds, bad inputs, and the generated stage data against the Rust ALIP discretization.
#![allow(clippy::needless_range_loop)] // 2x2 blocks compared entry by entry
mod common;
use mtc::alip;
use mtc::impact::{self, ImpactMap};
use mtc::mpc::registry;
use mtc_tools::mpc::{random_cases, Mpc, SolverKind, Status};

fn terrains() -> Vec<&'static str> {
    let t: Vec<&str> = registry::TERRAINS.iter().map(|e| e.name).collect();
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
            let sd = mpc.solve(SolverKind::Default, p);
            assert_eq!(sd, Status::Optimal, "{name} case {j}: default {sd:?}");
            let td = &mpc.core.default.tau;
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
            for k in 0..mpc.core.default.x.len() {
                for c in 0..2 {
                    let (a, b) = (mpc.core.default.x[k][c], mpc.reference.x[k][c]);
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
    for kind in [SolverKind::Default, SolverKind::Reference] {
        assert_eq!(mpc.solve(kind, &good), Status::Optimal);
        let mut p = good;
        p.theta_c = f64::NAN;
        assert_eq!(mpc.solve(kind, &p), Status::BadInput, "NaN theta");
        assert!(mpc.tau(kind).iter().all(|&t| t == 0.0), "tau zeroed on bad input");
        let mut p = good;
        p.l = f64::INFINITY;
        assert_eq!(mpc.solve(kind, &p), Status::BadInput, "inf L");
        let mut p = good;
        p.t_imp = -0.01;
        assert_eq!(mpc.solve(kind, &p), Status::BadInput, "negative time to impact");
        let mut p = good;
        p.t_imp = f64::NAN;
        assert_eq!(mpc.solve(kind, &p), Status::BadInput, "NaN time to impact");
        let mut p = good;
        p.map.m[1][0] = f64::NAN;
        assert_eq!(mpc.solve(kind, &p), Status::BadInput, "NaN impact map");
        let mut p = good;
        p.u_min = 10.0;
        p.u_max = -10.0;
        assert_eq!(mpc.solve(kind, &p), Status::Infeasible, "empty bounds");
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
            assert_eq!(mpc.eval_data(&p), Status::Optimal);
            let qp = &mpc.core.qp;
            let n = qp.n;
            let tc = t_imp.clamp(c.t_imp_min, c.t_step);
            let kimp = ((n as f64 * tc / c.t_step + 0.5).floor() as usize).clamp(1, n);
            assert_eq!(qp.k_imp, kimp, "{name} t_imp {t_imp}");
            let pre: f64 = qp.dt[..kimp].iter().sum();
            let all: f64 = qp.dt.iter().sum();
            assert!((pre - tc).abs() < 1e-12, "{name}: intervals before impact sum to {pre}, want {tc}");
            if kimp < n {
                assert!((all - c.t_step).abs() < 1e-12, "{name}: horizon {all}, want one step {}", c.t_step);
            }
            for k in 0..n {
                let (a, b) = alip::zoh(qp.r_c[k], qp.dt[k], c.m, c.g);
                for i in 0..2 {
                    assert!((qp.b[k][i] - b[i]).abs() <= 1e-12 * (1.0 + b[i].abs()), "{name} b[{k}]");
                    for j in 0..2 {
                        assert!((qp.a[k][i][j] - a[i][j]).abs() <= 1e-12 * (1.0 + a[i][j].abs()), "{name} A[{k}]");
                    }
                }
            }
            // node k_imp is the pre-impact state of the orbit; the impact target is its plus state
            let xm = [c.nominal.minus[0], c.nominal.minus[1]];
            assert!((qp.x_des[kimp][0] - xm[0]).abs() < 1e-9 && (qp.x_des[kimp][1] - xm[1]).abs() < 1e-6, "{name}: x_des at k_imp");
            assert_eq!(qp.x_imp_des, [c.nominal.plus[0], c.nominal.plus[1]]);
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

/// The generated linearized-map constants (Python) equal the Rust implementation.
#[test]
fn generated_impact_constants_match_runtime() {
    for name in terrains() {
        let mpc = Mpc::new(name).unwrap();
        let lin = impact::linearized(&mpc.consts().nominal);
        let g = mpc.consts().linearized;
        for i in 0..2 {
            assert!((lin.c[i] - g.c[i]).abs() < 1e-9 * (1.0 + g.c[i].abs()), "{name} c[{i}]");
            for j in 0..2 {
                assert!((lin.m[i][j] - g.m[i][j]).abs() < 1e-9 * (1.0 + g.m[i][j].abs()), "{name} M[{i}][{j}]");
            }
        }
    }
}

#[test]
fn unknown_terrain_is_a_clear_error() {
    let e = Mpc::new("no-such-terrain").err().expect("must fail");
    assert!(e.contains("no-such-terrain") && e.contains("compiled"), "{e}");
}

/// The earlier map (eq. LAplus linearized at a pre-impact state) runs through both solvers alike.
#[test]
fn reduced_order_map_in_the_horizon() {
    let name = terrains()[0];
    let mut mpc = Mpc::new(name).unwrap();
    let c = *mpc.consts();
    let x_pre = [c.nominal.minus[0] + 0.02, c.nominal.minus[1] - 1.0];
    let p = mpc.params(c.nominal.plus[0] + 0.03, c.nominal.plus[1] + 2.0, 0.6 * c.t_step, ImpactMap::ReducedOrder, Some(x_pre));
    assert_ne!(p.map, c.linearized);
    assert_eq!(mpc.solve(SolverKind::Reference, &p), Status::Optimal);
    let tr = mpc.reference.tau.clone();
    assert_eq!(mpc.solve(SolverKind::Default, &p), Status::Optimal);
    let d = tr.iter().zip(&mpc.core.default.tau).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(d <= 1e-6, "max |dtau| {d}");
    // the post-impact prediction is eq. LAplus's tangent at x_pre applied to the pre-impact state
    let xi = p.map.apply(mpc.core.default.x[mpc.core.qp.k_imp]);
    assert_eq!(xi, mpc.core.default.x_imp);
    // ... and it honours eq. LAplus itself: exact at x_pre, and at the predicted pre-impact
    // state (here about 0.03 rad, 1 N m s from x_pre) off the nonlinear map only to second order
    let at_pre = (p.map.apply(x_pre), impact::reduced_order(x_pre, &c.nominal));
    assert!((at_pre.0[0] - at_pre.1[0]).abs() < 1e-9 && (at_pre.0[1] - at_pre.1[1]).abs() < 1e-7, "{at_pre:?}");
    let xk = mpc.core.default.x[mpc.core.qp.k_imp];
    let nl = impact::reduced_order(xk, &c.nominal);
    let d = ((xk[0] - x_pre[0]).abs(), (xk[1] - x_pre[1]).abs());
    assert!(d.0 > 0.01 || d.1 > 0.3, "the prediction should move away from x_pre ({d:?})");
    let e = ((mpc.core.default.x_imp[0] - nl[0]).abs(), (mpc.core.default.x_imp[1] - nl[1]).abs());
    let d2 = d.0 * d.0 + (d.1 / 30.0) * (d.1 / 30.0); // theta and L/30 on a par (L about 30 theta)
    assert!(e.1 < 10.0 * d2, "x_imp {:?} vs eq. LAplus {nl:?} at {xk:?} (x_pre {x_pre:?})", mpc.core.default.x_imp);
    // theta line: second order, i.e. halving the step from x_pre quarters the error. (A fixed
    // constant does not fit every orbit: eq. LAplus's theta line -acos((r- cos th - P^z)/r+) is a
    // hyperbola in th with curvature ~1/|th+| at th = 0, where the optimized orbits impact.)
    let half = [(x_pre[0] + xk[0]) / 2.0, (x_pre[1] + xk[1]) / 2.0];
    let e_half = (p.map.apply(half)[0] - impact::reduced_order(half, &c.nominal)[0]).abs();
    let ratio = e.0 / e_half;
    assert!(e.0 < 1e-12 || (3.0..5.5).contains(&ratio), "theta error {} at {xk:?}, {e_half} at half the step: ratio {ratio}, not second order", e.0);
}

/// `QpData`'s fields are public: a QP whose vectors do not have the terrain's sizes, or whose
/// impact node is out of range, is `BadInput` with tau zeroed for both solvers and for the data
/// evaluation, never an out-of-bounds panic.
#[test]
fn wrongly_sized_qp_is_bad_input_not_a_panic() {
    let name = terrains()[0];
    let mut mpc = Mpc::new(name).unwrap();
    let good = mpc.params(-0.1, 12.0, 0.2, ImpactMap::Linearized, None);
    assert_eq!(mpc.eval_data(&good), Status::Optimal);
    let qp0 = mpc.core.qp.clone();
    let n = qp0.n;
    type Breaker = fn(&mut mtc::mpc::problem::QpData);
    let breakers: [(&str, Breaker); 7] = [
        ("a one longer", |q| q.a.push([[1.0, 0.0], [0.0, 1.0]])),
        ("b one shorter", |q| {
            q.b.pop();
        }),
        ("x_des emptied", |q| q.x_des.clear()),
        ("dt one longer", |q| q.dt.push(0.01)),
        ("n larger than the vectors", |q| q.n += 1),
        ("k_imp zero", |q| q.k_imp = 0),
        ("k_imp beyond N", |q| q.k_imp = q.n + 1),
    ];
    for (what, brk) in breakers {
        for kind in [SolverKind::Default, SolverKind::Reference] {
            // a good solve first, so a zeroed tau is the solver's doing
            mpc.core.qp = qp0.clone();
            assert_eq!(mpc.solve_data(kind), Status::Optimal, "{what}: good QP");
            assert!(mpc.tau(kind).iter().any(|&t| t != 0.0), "{what}: the good solve has a nonzero torque");
            brk(&mut mpc.core.qp);
            assert_eq!(mpc.solve_data(kind), Status::BadInput, "{what}: {kind:?}");
            assert!(mpc.tau(kind).iter().all(|&t| t == 0.0), "{what}: {kind:?} tau zeroed");
            assert_eq!(mpc.tau(kind).len(), n);
        }
        if what.starts_with('k') {
            continue; // eval_data writes k_imp itself
        }
        mpc.core.qp = qp0.clone();
        brk(&mut mpc.core.qp);
        assert_eq!(mpc.eval_data(&good), Status::BadInput, "{what}: eval_data");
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
    let p = mpc.params(c.nominal.plus[0] + 0.03, c.nominal.plus[1] + 2.0, 0.6 * c.t_step, ImpactMap::LinearizedLiteral, None);
    assert_eq!(p.map, impact::linearized_literal(&c.nominal));
    assert_eq!(p.map.m[1][1], 1.0);
    assert_eq!(mpc.solve(SolverKind::Reference, &p), Status::Optimal);
    let tr = mpc.reference.tau.clone();
    assert_eq!(mpc.solve(SolverKind::Default, &p), Status::Optimal);
    assert_eq!(mpc.core.qp.map, p.map);
    let d = tr.iter().zip(&mpc.core.default.tau).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(d <= 1e-6, "max |dtau| {d}");
}

/// A corrupt constant table is refused at set-up with a message, never a zero-sized MPC.
#[test]
fn corrupt_consts_table_is_refused() {
    use mtc::mpc::problem::{Consts, NCONSTS};
    let good = (registry::find(terrains()[0]).unwrap().consts)().to_vec();
    assert!(Consts::from_table(&good).is_ok());
    assert!(Consts::from_table(&good[..NCONSTS - 1]).unwrap_err().contains("entries"));
    for (i, v) in [(0, f64::NAN), (0, 0.0), (0, 2.5), (1, 12.0), (7, f64::INFINITY)] {
        let mut t = good.clone();
        t[i] = v;
        let e = Consts::from_table(&t).expect_err("must refuse");
        assert!(e.contains("regenerate"), "{e}");
    }
}
