//! The walking controller's pieces (`mtc::controller::walk`) white box, against what is computed
//! here from runtime/controller/walk.rs's module doc: the weight shift, the phase and the impact
//! rule, the references of the plain outputs and the yaw hold, the Raibert term, the stance
//! toe's CoP window, the constrained output Jacobian (a dense null-space solve) and the
//! single-support statics (a dense regularized least squares), on the model at a standing pose.
use mtc::controller::walk::{constrained, single_support_torques, Walk};
use mtc::controller::{Config, EstimateReport};
use mtc::estimator::{foot_mid, FOOT_RADIUS};
use mtc::foot_placement::{Placer, Query};
use mtc::gait_table::GaitTable;
use mtc::model::{self, Dynamics, VecQ, Workspace};
use mtc::robot_state::to_model;
use mtc::Stance;
use nalgebra::{DMatrix, DVector, Vector3};

#[path = "common/standing.rs"]
mod common_standing;
use common_standing::{terrain, wire_angle};

/// The model at the nominal standing pose (springs at their static deflection), pelvis 0.98 m.
fn standing() -> Box<Dynamics> {
    let mut q = VecQ::zeros();
    q[2] = 0.98;
    q[4] = 0.0425;
    for leg in 0..2 {
        for j in 0..7 {
            q[6 + 7 * leg + j] = to_model(leg, j, wire_angle(leg, j));
        }
    }
    let mut d = Box::<Dynamics>::default();
    model::evaluate(&mut Workspace::new(), &q, &VecQ::zeros(), &mut d).unwrap();
    d
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

#[test]
#[allow(clippy::needless_range_loop)]
fn weight_shift_window_and_target() {
    let cfg = Config::default();
    let mut d = Dynamics::default();
    d.feet.toe_left = Vector3::new(0.1, 0.15, 0.0);
    d.feet.heel_left = Vector3::new(-0.1, 0.11, 0.0); // mid y 0.13
    d.feet.toe_right = Vector3::new(0.1, -0.10, 0.0);
    d.feet.heel_right = Vector3::new(-0.1, -0.12, 0.0); // mid y -0.11
    let mut w = Walk::new(terrain()).unwrap();
    w.enter(2.0, Stance::Right, 0.0);
    let [frac, dur] = cfg.walk_shift;
    for x in [0.0, 0.2, 0.5, 0.9] {
        let t = 2.0 + x * dur;
        assert!(w.shifting(&cfg, t), "x {x}");
        let [tx, ty] = w.shift_target(&cfg, &d, t);
        // toward the right foot: a fraction of its offset from the feet's midpoint (y 0.01)
        assert_eq!(tx, cfg.stand_com_offset[0]);
        let want = smoothstep(x) * frac * (-0.11 - 0.01);
        assert!((ty - want).abs() < 1e-12, "x {x}: {ty} vs {want}");
    }
    assert!(!w.shifting(&cfg, 2.0 + 1.01 * dur));
    // the first tick ends the shift even inside its window
    let ds = standing();
    w.tick(&cfg, &ds, &EstimateReport::default(), &VecQ::zeros(), &[0.0; 10], 2.1).unwrap();
    assert!(!w.shifting(&cfg, 2.1));
}

fn estimate() -> EstimateReport {
    EstimateReport { com_rel: [0.01, 0.0, 0.9], contact_force: [150.0, 150.0], ..EstimateReport::default() }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn phase_impact_on_swing_force_after_the_touchdown_phase_or_on_the_timeout() {
    let cfg = Config::default();
    let d = standing();
    let gait = GaitTable::new(terrain()).unwrap();
    let mut w = Walk::new(terrain()).unwrap();
    w.enter(0.0, Stance::Left, 0.0);
    let mut e = estimate();
    e.contact_force = [300.0, 0.0];
    let tick = |w: &mut Walk, e: &EstimateReport, t: f64| w.tick(&cfg, &d, e, &VecQ::zeros(), &[0.0; 10], t).unwrap();
    let o = tick(&mut w, &e, 1.0); // ends the shift: the step starts
    assert_eq!((o.s, o.stance, o.impact), (0.0, Stance::Left, false));
    let period = gait.step_time(Stance::Left);
    assert!(period > 0.0);
    let at = |s: f64| 1.0 + s * period;
    let o = tick(&mut w, &e, at(0.3));
    assert!((o.s - 0.3).abs() < 1e-9 && !o.impact, "{o:?}");
    // a loaded swing foot before the touchdown phase is not an impact; after it, it is
    e.contact_force = [300.0, 1.5 * cfg.walk_touchdown_n];
    let o = tick(&mut w, &e, at(cfg.walk_touchdown_phase - 0.05));
    assert!(!o.impact && o.stance == Stance::Left);
    let o = tick(&mut w, &e, at(cfg.walk_touchdown_phase + 0.05));
    assert!(o.impact && !o.timeout && o.stance == Stance::Right && o.s == 0.0, "{o:?}");
    assert_eq!(w.stance(), Stance::Right);
    // the right stance's step: no touchdown force, past the time-out
    let t1 = at(cfg.walk_touchdown_phase + 0.05);
    let p_r = gait.step_time(Stance::Right);
    e.contact_force = [0.0, 300.0];
    let o = tick(&mut w, &e, t1 + (cfg.walk_phase_timeout - 0.05) * p_r);
    assert!(!o.impact && (o.s - (cfg.walk_phase_timeout - 0.05)).abs() < 1e-9, "{o:?}");
    let o = tick(&mut w, &e, t1 + (cfg.walk_phase_timeout + 0.05) * p_r);
    assert!(o.impact && o.timeout && o.stance == Stance::Left, "{o:?}");
}

/// The sign of a leg's foot yaw change (about W z, the foot line toe - heel) for +0.05 rad of its
/// hip yaw, from the model's feet at a standing-like pose.
fn foot_yaw_sign(leg: Stance) -> f64 {
    let mut ws = mtc::model::Workspace::new();
    let mut q = VecQ::zeros();
    q[2] = 1.0;
    let yaw = |ws: &mut mtc::model::Workspace, q: &VecQ| {
        let f = mtc::model::feet(ws, q).unwrap();
        let v = if leg == Stance::Left { f.toe_left - f.heel_left } else { f.toe_right - f.heel_right };
        v.y.atan2(v.x)
    };
    let a = yaw(&mut ws, &q);
    q[mtc::model::MOTOR_COORDS[5 * leg.index() + 1]] += 0.05;
    let b = yaw(&mut ws, &q);
    assert!((b - a).abs() > 0.04, "the hip yaw turns the foot: {a} -> {b}");
    (b - a).signum()
}

#[test]
#[allow(clippy::needless_range_loop)]
fn plain_output_references_yaw_hold_raibert_term_and_stance_toe() {
    let cfg = Config { walk_foot_placement: 0.0, walk_sagittal: 0.0, walk_alip_gain: 0.6, walk_yaw_gain: [0.4, 0.5], ..Config::default() };
    let d = standing();
    let gait = GaitTable::new(terrain()).unwrap();
    let mut w = Walk::new(terrain()).unwrap();
    w.enter(0.0, Stance::Left, 0.1);
    let mut e = estimate();
    e.rpy[2] = 0.1;
    let z = [0.0; 10];
    let o0 = w.tick(&cfg, &d, &e, &VecQ::zeros(), &z, 1.0).unwrap();
    // past half the step the start error is faded out (1 - smooth(2 s) = 0)
    let s = 0.75;
    let t = 1.0 + s * gait.step_time(Stance::Left);
    e.rpy[2] = 0.1 + 0.2; // yawed 0.2 rad from the entry yaw
    e.com_vel = [0.3, 0.0, 0.0];
    e.l = [0.0, 10.0];
    e.contact_force = [40.0, 0.0]; // a light stance foot: the toe's CoP window binds
    let o = w.tick(&cfg, &d, &e, &VecQ::zeros(), &z, t).unwrap();
    assert!(!o.impact && (o.s - s).abs() < 1e-9);
    let ev = gait.eval(Stance::Left, s).unwrap();
    let h = &d.outputs_of(Stance::Left).h;
    for k in 0..9 {
        let mut want = cfg.walk_output_scale[k] * ev[k].y + cfg.walk_output_offset[k];
        match k {
            // stance yaw: turn the pelvis back; swing yaw: land at the entry yaw; each by its leg's
            // d(foot yaw)/d(hip yaw) sign (the hip yaw axes are mirror images)
            2 => want = h[2] + foot_yaw_sign(Stance::Left) * (0.4 * 0.2f64).clamp(-0.3, 0.3),
            3 => want += -foot_yaw_sign(Stance::Right) * (0.5 * 0.2f64).clamp(-0.3, 0.3),
            5 => want += smoothstep(s) * (cfg.walk_alip_gain * 0.3f64).clamp(-0.4, 0.4), // p_x, Raibert
            7 => want += cfg.walk_swing_z_end * smoothstep((s - 0.5) * 2.0),             // p_z
            _ => {}
        }
        assert!((o.y_d[k] - want).abs() < 1e-9, "output {k}: {} vs {want}", o.y_d[k]);
        assert_eq!(o.y[k], h[k]);
    }
    assert!(o0.y_d.iter().zip(&o0.y).all(|(a, b)| (a - b).abs() < 1e-12), "at s = 0 y_d = y");
    // stance toe (motor 4): c u_g + k (L_des - L_y), L_des = m z_c v_aim = 0, within c F_z l/2
    let u_g = single_support_torques(&d, Stance::Left).unwrap();
    let [c, k_l] = cfg.walk_toe;
    let free = c * u_g[4] + k_l * (0.0 - 10.0);
    let half = 0.5 * (d.feet.toe_left - d.feet.heel_left).norm() + FOOT_RADIUS;
    let lim = cfg.stand_cop_margin * 40.0 * half;
    assert!(free.abs() > lim, "the window binds: {free} vs {lim}");
    assert!((o.tau[4] - free.clamp(-lim, lim)).abs() < 1e-9, "toe {} vs {free} within ±{lim}", o.tau[4]);
    e.contact_force = [1e5, 0.0];
    let o = w.tick(&cfg, &d, &e, &VecQ::zeros(), &z, t).unwrap();
    assert!((o.tau[4] - free).abs() < 1e-9, "toe {} vs {free}", o.tau[4]);
}

/// The constraint rows of the module doc: stance foot (5), roll about the foot line locked
/// (`ω_roll + σ ω_hip_roll = 0`), the four springs.
fn constraint_rows(d: &Dynamics, st: Stance) -> DMatrix<f64> {
    let c = d.contact_of(st);
    let hip_roll = 6 + 7 * st.index();
    let sigma = if c.j[(1, 3)] * c.j[(1, hip_roll)] >= 0.0 { 1.0 } else { -1.0 };
    let mut a = DMatrix::<f64>::zeros(10, 20);
    for i in 0..20 {
        for r in 0..5 {
            a[(r, i)] = c.j[(r, i)];
        }
        for r in 0..4 {
            a[(6 + r, i)] = d.springs.j[(r, i)];
        }
    }
    a[(5, 3)] = 1.0;
    a[(5, hip_roll)] = sigma;
    a
}

#[test]
#[allow(clippy::needless_range_loop)]
fn constrained_jacobian_is_the_output_rate_on_the_constraint_null_space() {
    let motors = model::MOTOR_COORDS;
    let dep: Vec<usize> = (0..20).filter(|i| !motors.contains(i)).collect();
    let base = standing();
    let mut flipped = base.clone();
    // the other sign of σ: the hip-roll entry of the stance foot's lateral row negated
    for st in Stance::BOTH {
        let hr = 6 + 7 * st.index();
        flipped.contact[st.index()].j[(1, hr)] *= -1.0;
    }
    for d in [&base, &flipped] {
        for st in Stance::BOTH {
            let j = constrained(d, st).unwrap();
            let a = constraint_rows(d, st);
            let ad = DMatrix::from_fn(10, 10, |r, k| a[(r, dep[k])]);
            for (k, &m) in motors.iter().enumerate() {
                // qd = e_m on the motors, the dependent rates from A qd = 0
                let rhs = DVector::from_fn(10, |r, _| -a[(r, m)]);
                let qd_d = ad.clone().lu().solve(&rhs).unwrap();
                let mut qd = VecQ::zeros();
                qd[m] = 1.0;
                for (x, &i) in qd_d.iter().zip(&dep) {
                    qd[i] = *x;
                }
                let ydot = d.outputs_of(st).j * qd;
                for r in 0..9 {
                    assert!((j[(r, k)] - ydot[r]).abs() < 1e-8 * (1.0 + ydot[r].abs()), "{st:?} J[{r},{k}] {} vs {}", j[(r, k)], ydot[r]);
                }
            }
        }
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn single_support_torques_are_the_regularized_least_squares_statics() {
    let d = standing();
    for st in Stance::BOTH {
        let u = single_support_torques(&d, st).unwrap();
        // min |B u + J_cᵀ λ + J_sᵀ μ - bias|² + 1e-6 |x|², densely
        let mut a = DMatrix::<f64>::zeros(20, 19);
        for k in 0..10 {
            a[(model::MOTOR_COORDS[k], k)] = 1.0;
        }
        for i in 0..20 {
            for r in 0..5 {
                a[(i, 10 + r)] = d.contact_of(st).j[(r, i)];
            }
            for r in 0..4 {
                a[(i, 15 + r)] = d.springs.j[(r, i)];
            }
        }
        let b = DVector::from_fn(20, |i, _| d.bias[i]);
        let m = a.transpose() * &a + DMatrix::<f64>::identity(19, 19) * 1e-6;
        let x = m.lu().solve(&(a.transpose() * b)).unwrap();
        for k in 0..10 {
            assert!((u[k] - x[k]).abs() < 1e-6 * (1.0 + x[k].abs()), "{st:?} motor {k}: {} vs {}", u[k], x[k]);
        }
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn aim_sagittal_placement_and_the_ik_torques() {
    let cfg = Config::default();
    let d = standing();
    let v = [0.1, 0.0];
    let mut gait = GaitTable::new(terrain()).unwrap();
    gait.set_velocity(v).unwrap();
    let mut w = Walk::new(terrain()).unwrap();
    w.set_velocity(v);
    w.enter(0.0, Stance::Left, 0.0);
    let mut e = estimate();
    e.com_rel = [0.02, 0.0, 0.9];
    e.l = [0.0, 1.5];
    let z = [0.0; 10];
    w.tick(&cfg, &d, &e, &VecQ::zeros(), &z, 1.0).unwrap(); // ends the shift: x reference 0
    let period = gait.step_time(Stance::Left);
    let (ta, tb) = (1.0 + 0.74 * period, 1.0 + 0.74 * period + 0.001);
    e.pelvis_pos[0] = 0.1; // ahead of the reference: the aim drops below the command
    w.tick(&cfg, &d, &e, &VecQ::zeros(), &z, ta).unwrap();
    let o = w.tick(&cfg, &d, &e, &VecQ::zeros(), &z, tb).unwrap();
    // the aim: the reference advances by v dt (dt capped at 0.01 s) within reach of the pelvis,
    // plus gain times the position error, capped at walk.position_max
    let (gain, vmax) = (cfg.walk_position_gain[0], cfg.walk_position_max);
    let mut r = 0.0;
    let mut aim = 0.0;
    for dt in [0.01, tb - ta] {
        r += v[0] * dt;
        r = 0.1 + (r - 0.1f64).clamp(-vmax / gain, vmax / gain);
        aim = v[0] + (gain * (r - 0.1)).clamp(-vmax, vmax);
    }
    // sagittal placement toward L_y = m H v_aim at the step's end, relative to the gait's p_x
    let m = model::info().total_mass;
    let s = (tb - 1.0) / period;
    let h = 0.9;
    let p = mtc::controller::walk::sagittal_placement(0.02, 1.5, h, m, (1.0 - s) * period, period, m * h * aim).unwrap();
    let nominal = cfg.walk_output_scale[5] * gait.eval(Stance::Left, 1.0).unwrap()[5].y + cfg.walk_output_offset[5];
    assert!((p - nominal).abs() < 0.4, "the placement is not at its cap: {p} vs {nominal}");
    let ev = gait.eval(Stance::Left, s).unwrap();
    let want = cfg.walk_output_scale[5] * ev[5].y + cfg.walk_output_offset[5] + smoothstep(s) * (p - nominal);
    assert!((o.y_d[5] - want).abs() < 1e-9, "p_x reference {} vs {want}", o.y_d[5]);
    // lateral placement toward the table's y_des (a fresh placer asked the same), from the
    // gait's p_y at the step's end; the lateral aim: the reference is the pelvis less the weight
    // shift's offset (`walk.shift[0]` of the stance foot's from the feet's midpoint)
    let mid = (foot_mid(&d, Stance::Left) + foot_mid(&d, Stance::Right)) * 0.5;
    let r_y = 0.0 - cfg.walk_shift[0] * (foot_mid(&d, Stance::Left).y - mid.y);
    let aim_y = v[1]
        + (cfg.walk_position_gain[1] * r_y.clamp(-vmax / cfg.walk_position_gain[1], vmax / cfg.walk_position_gain[1])).clamp(-vmax, vmax);
    let mut placer = Placer::new(terrain()).unwrap();
    placer.set_velocity(v).unwrap();
    let q = Query { stance: Stance::Left, y: e.com_rel[1], ydot: e.com_vel[1], time_left: (1.0 - s) * period, vy: aim_y };
    let (pl, _) = placer.step(&q);
    let end_y = gait.eval(Stance::Left, 1.0).unwrap()[6].y;
    let want = cfg.walk_output_scale[6] * ev[6].y + cfg.walk_output_offset[6] + smoothstep(s) * (pl.y_des - end_y);
    assert!(pl.y_des.is_finite() && aim_y != 0.0);
    assert!((o.y_d[6] - want).abs() < 1e-9, "p_y reference {} vs {want} (y_des {})", o.y_d[6], pl.y_des);
    // IK: δ = J_9⁻¹ (K ∘ (y_d - y)), τ = K_P clamp(δ) + K_D J_9⁻¹ ẏ_d + u_g (motor rates 0)
    let j = constrained(&d, Stance::Left).unwrap();
    let cols: Vec<usize> = (0..10).filter(|&k| k != 4).collect();
    let j9 = DMatrix::from_fn(9, 9, |r, c| j[(r, cols[c])]);
    let err = DVector::from_fn(9, |k, _| cfg.walk_output_gain[k] * (o.y_d[k] - o.y[k]));
    let yd_dot = DVector::from_fn(9, |k, _| cfg.walk_output_scale[k] * ev[k].d1);
    let delta = j9.clone().lu().solve(&err).unwrap();
    let vdes = j9.lu().solve(&yd_dot).unwrap();
    let u_g = single_support_torques(&d, Stance::Left).unwrap();
    for (c, &k) in cols.iter().enumerate() {
        let dq = delta[c].clamp(-cfg.walk_max_correction, cfg.walk_max_correction);
        let want = cfg.walk_kp[k % 5] * dq + cfg.walk_kd[k % 5] * vdes[c] + u_g[k];
        assert!((o.tau[k] - want).abs() < 1e-6 * (1.0 + want.abs()), "motor {k}: {} vs {want}", o.tau[k]);
    }
    // the stance toe's momentum term uses the same aim: k (m z_c v_aim - L_y)
    let [c0, k_l] = cfg.walk_toe;
    let free = c0 * u_g[4] + k_l * (m * 0.9 * aim - 1.5);
    let half = 0.5 * (d.feet.toe_left - d.feet.heel_left).norm() + FOOT_RADIUS;
    let lim = cfg.stand_cop_margin * 150.0 * half;
    assert!((o.tau[4] - free.clamp(-lim, lim)).abs() < 1e-9 && free.abs() < lim, "toe {} vs {free}", o.tau[4]);
}

#[test]
fn no_position_correction_and_no_reach_do_not_panic() {
    // walk.position_gain 0 and walk.position_max 0: no correction, the reference held at the pelvis
    let cfg = Config { walk_position_gain: [0.0, 0.0], walk_position_max: 0.0, ..Config::default() };
    let d = standing();
    let mut w = Walk::new(terrain()).unwrap();
    w.enter(0.0, Stance::Left, 0.0);
    let z = [0.0; 10];
    for t in [1.0, 1.1, 1.2] {
        let o = w.tick(&cfg, &d, &estimate(), &VecQ::zeros(), &z, t).unwrap();
        assert!(o.tau.iter().all(|x| x.is_finite()));
    }
}
