//! The PBC (eq. y_law, runtime/pbc.rs) against a dense solve written here from the module doc:
//! the torques it returns, put into the constrained equations of motion solved as one KKT system
//! `[D -J_cᵀ; J_c 0] [q̈; λ] = [B u - b; -J̇_c q̇]`, give output accelerations that close
//! `D̄ ë + (C̄ + K_D) ė + K_P e = 0`, with D̄ from the same dense solve.
use mtc::model::{self, Dynamics, VecQ, Workspace, NQ, NU};
use mtc::pbc::{output_dynamics, pbc, toe_motor, Pbc, PbcIn, NY};
use mtc::robot_state::to_model;
use mtc::Stance;
use nalgebra::{DMatrix, DVector};

#[path = "common/standing.rs"]
mod common_standing;
use common_standing::wire_angle;

/// A single-support-like pose: standing, the right leg's hip pitch and knee bent (swing),
/// with some joint rates so the velocity terms are not zero.
fn pose(rates: bool) -> (Box<Dynamics>, VecQ) {
    let mut q = VecQ::zeros();
    q[2] = 0.98;
    q[4] = 0.0425;
    for leg in 0..2 {
        for j in 0..7 {
            q[6 + 7 * leg + j] = to_model(leg, j, wire_angle(leg, j));
        }
    }
    q[6 + 7 + 2] += 0.3;
    q[6 + 7 + 3] -= 0.4;
    let mut qd = VecQ::zeros();
    if rates {
        for i in 0..NQ {
            qd[i] = 0.3 * ((i as f64) * 1.7).sin();
        }
    }
    let mut d = Box::<Dynamics>::default();
    model::evaluate(&mut Workspace::new(), &q, &qd, &mut d).unwrap();
    (d, qd)
}

/// The KKT solve: q̈ for torques `u` under the stance foot and springs.
fn forward(d: &Dynamics, st: Stance, u: &[f64; NU], qd: &VecQ) -> DVector<f64> {
    let n = NQ + 9;
    let c = d.contact_of(st);
    let mut k = DMatrix::<f64>::zeros(n, n);
    let mut rhs = DVector::<f64>::zeros(n);
    for i in 0..NQ {
        for j in 0..NQ {
            k[(i, j)] = d.d[(i, j)];
        }
        rhs[i] = -d.bias[i];
    }
    let b = model::actuation();
    for i in 0..NQ {
        for m in 0..NU {
            rhs[i] += b[(i, m)] * u[m];
        }
    }
    for r in 0..9 {
        for j in 0..NQ {
            let v = if r < 5 { c.j[(r, j)] } else { d.springs.j[(r - 5, j)] };
            k[(NQ + r, j)] = v;
            k[(j, NQ + r)] = -v;
        }
        rhs[NQ + r] = -if r < 5 { c.jdqd[r] } else { d.springs.jdqd[r - 5] };
    }
    let _ = qd;
    let x = k.lu().solve(&rhs).unwrap();
    x.rows(0, NQ).into_owned()
}

/// D̄⁻¹ = J_y N J_yᵀ with N the top-left block of the KKT matrix's inverse.
fn dbar_inv_dense(d: &Dynamics, st: Stance) -> DMatrix<f64> {
    let n = NQ + 9;
    let c = d.contact_of(st);
    let mut k = DMatrix::<f64>::zeros(n, n);
    for i in 0..NQ {
        for j in 0..NQ {
            k[(i, j)] = d.d[(i, j)];
        }
    }
    for r in 0..9 {
        for j in 0..NQ {
            let v = if r < 5 { c.j[(r, j)] } else { d.springs.j[(r - 5, j)] };
            k[(NQ + r, j)] = v;
            k[(j, NQ + r)] = -v;
        }
    }
    let inv = k.try_inverse().unwrap();
    let nmat = inv.view((0, 0), (NQ, NQ)).into_owned();
    let o = d.outputs_of(st);
    let jy = DMatrix::from_fn(NY, NQ, |i, j| o.j[(i, j)]);
    &jy * nmat * jy.transpose()
}

fn input(st: Stance, d: &Dynamics) -> PbcIn {
    let o = d.outputs_of(st);
    let mut y_d = [0.0; NY];
    let mut yd_dot = [0.0; NY];
    let mut yd_ddot = [0.0; NY];
    for k in 0..NY {
        y_d[k] = o.h[k] + 0.02 * (k as f64 - 4.0) / 4.0; // errors of ±2 cm / rad
        yd_dot[k] = 0.1 * ((k as f64) * 0.9).cos();
        yd_ddot[k] = 0.5 * ((k as f64) * 1.3).sin();
    }
    PbcIn {
        stance: st,
        y_d,
        yd_dot,
        yd_ddot,
        kp: [400.0, 300.0, 200.0, 150.0, 3000.0, 800.0, 800.0, 900.0, 50.0],
        kd: [40.0, 30.0, 10.0, 8.0, 300.0, 60.0, 60.0, 70.0, 3.0],
        e_max: 1.0,
        tau_toe: 3.0,
        t: 1.0,
    }
}

#[test]
fn dbar_matches_the_dense_kkt_inverse() {
    let (d, _) = pose(true);
    for st in [Stance::Left, Stance::Right] {
        let (_, _, minv) = output_dynamics(&d, st).unwrap();
        let dense = dbar_inv_dense(&d, st);
        let scale = dense.amax();
        for i in 0..NY {
            for j in 0..NY {
                assert!((minv[(i, j)] - dense[(i, j)]).abs() < 1e-8 * scale, "{st:?} ({i},{j}): {} vs {}", minv[(i, j)], dense[(i, j)]);
            }
        }
        // symmetric positive definite: an inertia
        assert!(dense.clone().cholesky().is_some(), "{st:?}: D̄⁻¹ not positive definite");
    }
}

#[test]
fn torques_close_the_loop_of_eq_y_law_in_the_constrained_dynamics() {
    let (d, qd) = pose(true);
    for st in [Stance::Left, Stance::Right] {
        let x = input(st, &d);
        let mut mem = Pbc::default();
        let out = pbc(&mut mem, &d, &qd, &x).unwrap();
        assert_eq!(out.u[toe_motor(st)], x.tau_toe);
        let qdd = forward(&d, st, &out.u, &qd);
        let o = d.outputs_of(st);
        let dbar = dbar_inv_dense(&d, st).try_inverse().unwrap();
        // ë, ė, e from the dense dynamics; C̄ = 0 on the first tick
        let mut resid = DVector::<f64>::zeros(NY);
        let mut e = DVector::<f64>::zeros(NY);
        let mut ed = DVector::<f64>::zeros(NY);
        let mut edd = DVector::<f64>::zeros(NY);
        for k in 0..NY {
            let ydot: f64 = (0..NQ).map(|j| o.j[(k, j)] * qd[j]).sum();
            let ydd: f64 = (0..NQ).map(|j| o.j[(k, j)] * qdd[j]).sum::<f64>() + o.jdqd[k];
            assert!((ydot - out.y_dot[k]).abs() < 1e-10);
            e[k] = o.h[k] - x.y_d[k];
            ed[k] = ydot - x.yd_dot[k];
            edd[k] = ydd - x.yd_ddot[k];
        }
        let m = &dbar * &edd;
        for k in 0..NY {
            resid[k] = m[k] + x.kd[k] * ed[k] + x.kp[k] * e[k];
        }
        let size: f64 = (0..NY).map(|k| (x.kp[k] * e[k]).abs()).fold(0.0, f64::max);
        assert!(resid.amax() < 1e-6 * size, "{st:?}: residual {resid} (force scale {size})");
        // the swing leg's and the stance hip's torques are not trivial
        assert!(out.u.iter().filter(|v| v.abs() > 1e-3).count() >= 8, "{:?}", out.u);
    }
}

#[test]
fn toe_sensitivity_is_the_change_of_the_nine() {
    let (d, qd) = pose(true);
    let st = Stance::Left;
    let x = input(st, &d);
    let a = pbc(&mut Pbc::default(), &d, &qd, &x).unwrap();
    let x2 = PbcIn { tau_toe: x.tau_toe + 2.0, ..x };
    let b = pbc(&mut Pbc::default(), &d, &qd, &x2).unwrap();
    let toe = toe_motor(st);
    let mut moved = 0.0f64;
    for k in 0..NU {
        let want = if k == toe { 2.0 } else { 2.0 * a.toe_sens[k] };
        assert!((b.u[k] - a.u[k] - want).abs() < 1e-8, "motor {k}: {} vs {}", b.u[k] - a.u[k], want);
        moved = moved.max((b.u[k] - a.u[k]).abs() * if k == toe { 0.0 } else { 1.0 });
    }
    assert!(moved > 1e-3, "the toe torque changes nothing in the others");
}

#[test]
fn cbar_is_half_the_rate_of_dbar_within_a_stance_and_zero_after_reset() {
    let (d1, qd) = pose(true);
    // a second configuration 1 ms later along qd
    let mut q = VecQ::zeros();
    q[2] = 0.98;
    q[4] = 0.0425;
    for leg in 0..2 {
        for j in 0..7 {
            q[6 + 7 * leg + j] = to_model(leg, j, wire_angle(leg, j));
        }
    }
    q[6 + 7 + 2] += 0.3;
    q[6 + 7 + 3] -= 0.4;
    let q2 = q + qd * 1e-3;
    let mut d2 = Box::<Dynamics>::default();
    model::evaluate(&mut Workspace::new(), &q2, &qd, &mut d2).unwrap();
    let st = Stance::Left;
    let x1 = input(st, &d1);
    let x2 = PbcIn { t: x1.t + 1e-3, ..input(st, &d2) };
    let mut mem = Pbc::default();
    pbc(&mut mem, &d1, &qd, &x1).unwrap();
    let with = pbc(&mut mem, &d2, &qd, &x2).unwrap();
    mem.reset();
    let without = pbc(&mut mem, &d2, &qd, &x2).unwrap();
    // the difference is A₉⁻¹ D̄⁻¹ C̄ ė, C̄ = ½ (D̄₂ - D̄₁) / dt: check through the dense dynamics
    let qdd_w = forward(&d2, st, &with.u, &qd);
    let qdd_n = forward(&d2, st, &without.u, &qd);
    let o = d2.outputs_of(st);
    let db1 = dbar_inv_dense(&d1, st).try_inverse().unwrap();
    let db2 = dbar_inv_dense(&d2, st).try_inverse().unwrap();
    let cbar = (&db2 - &db1) * (0.5 / 1e-3);
    let mut ed = DVector::<f64>::zeros(NY);
    let mut dydd = DVector::<f64>::zeros(NY);
    for k in 0..NY {
        ed[k] = (0..NQ).map(|j| o.j[(k, j)] * qd[j]).sum::<f64>() - x2.yd_dot[k];
        dydd[k] = (0..NQ).map(|j| o.j[(k, j)] * (qdd_w[j] - qdd_n[j])).sum::<f64>();
    }
    // D̄ Δÿ = -C̄ ė
    let lhs = &db2 * &dydd;
    let rhs = -(&cbar * &ed);
    assert!(rhs.amax() > 1e-4, "C̄ ė is negligible here: {rhs}");
    for k in 0..NY {
        assert!((lhs[k] - rhs[k]).abs() < 1e-3 * rhs.amax() + 1e-9, "output {k}: {} vs {}", lhs[k], rhs[k]);
    }
}

#[test]
fn saturates_the_position_error_and_refuses_nan() {
    let (d, qd) = pose(false);
    let st = Stance::Right;
    let mut x = input(st, &d);
    x.y_d[4] += 5.0; // r_c reference 5 m off
    let small = PbcIn { e_max: 0.05, ..x };
    let big = PbcIn { e_max: 10.0, ..x };
    let a = pbc(&mut Pbc::default(), &d, &qd, &small).unwrap();
    let b = pbc(&mut Pbc::default(), &d, &qd, &big).unwrap();
    let na = a.u.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let nb = b.u.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(nb > 10.0 * na, "saturation had no effect: {na} vs {nb}");
    let mut bad = qd;
    bad[3] = f64::NAN;
    assert!(pbc(&mut Pbc::default(), &d, &bad, &x).is_none());
    println!("D̄ diagonal (right stance, standing-like pose): {:?}", a.dbar_diag);
}
