//! The estimator (`mtc::estimator`) against ground truth computed independently: orientation
//! and Euler rates against rotation matrices built here (finite differences for the body
//! rate), and the pelvis velocity of the contact-aided Kalman filter on a robot whose pelvis
//! translates at a known velocity while both feet stay put (joint motion from the model's
//! contact Jacobians, integrated here), fed through the controller's tick as packets.
use mtc::controller::{Config, Controller, UserCommand};
use mtc::estimator::{coord, euler_rates, foot_mid, rotation, rpy_of_quat, Estimator, EstimatorConfig, FOOT_RADIUS, G};
use mtc::model::{self, Dynamics, Kinematics, VecQ, Workspace};
use mtc::robot::{SPRING_HEEL, SPRING_KNEE};
use mtc::robot_state::{to_model, RobotState};
use mtc::Stance;
use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

fn rot(r: f64, p: f64, y: f64) -> Matrix3<f64> {
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

#[test]
#[allow(clippy::needless_range_loop)]
fn orientation_and_euler_rates() {
    for &(r, p, y) in &[(0.1, -0.2, 0.3), (-0.4, 0.3, -2.0), (0.0, 0.05, 3.0), (0.3, -0.6, -0.1)] {
        let m = rot(r, p, y);
        let q = UnitQuaternion::from_matrix(&m);
        let rpy = rpy_of_quat([q.w, q.i, q.j, q.k]);
        assert!((rpy[0] - r).abs() < 1e-9 && (rpy[1] - p).abs() < 1e-9 && (rpy[2] - y).abs() < 1e-9, "{rpy:?}");
        assert!((rotation(rpy) - m).norm() < 1e-9);
        // body rate from R^T dR/dt by central differences of a known Euler-rate motion
        let rates = [0.7, -0.3, 1.1];
        let h = 1e-6;
        let m1 = rot(r - h * rates[0], p - h * rates[1], y - h * rates[2]);
        let m2 = rot(r + h * rates[0], p + h * rates[1], y + h * rates[2]);
        let w = m.transpose() * (m2 - m1) / (2.0 * h);
        let wb = [w[(2, 1)], w[(0, 2)], w[(1, 0)]];
        let e = euler_rates([r, p, y], wb);
        for k in 0..3 {
            assert!((e[k] - rates[k]).abs() < 1e-5, "rates {e:?} vs {rates:?}");
        }
    }
}

/// Leg joint rates that keep both feet still while the pelvis moves at `v` (W) with a fixed
/// orientation, springs rigid: per leg the five motor rates from its foot's contact rows.
#[allow(clippy::needless_range_loop)]
fn joint_rates(ws: &mut Workspace, q: &VecQ, v: Vector3<f64>) -> VecQ {
    let mut qd = VecQ::zeros();
    for k in 0..3 {
        qd[k] = v[k];
    }
    let mut sp = Kinematics::<4>::default();
    model::springs(ws, q, &VecQ::zeros(), &mut sp).unwrap();
    for (leg, st) in [Stance::Left, Stance::Right].into_iter().enumerate() {
        let mut c = Kinematics::<5>::default();
        model::contact(ws, st, q, &VecQ::zeros(), &mut c).unwrap();
        let base = 6 + 7 * leg;
        let (knee, shin, tarsus) = (base + 3, base + 4, base + 5);
        // heel spring row: d(heel)/d(knee) qd_knee + d/d(tarsus) qd_tarsus = 0 (shin still)
        let ratio = -sp.j[(2 * leg + 1, knee)] / sp.j[(2 * leg + 1, tarsus)];
        let cols = [base, base + 1, base + 2, knee, base + 6];
        let mut a = SMatrix::<f64, 5, 5>::zeros();
        for (k, &i) in cols.iter().enumerate() {
            let mut col = c.j.column(i).into_owned();
            if i == knee {
                col += c.j.column(tarsus) * ratio;
            }
            a.set_column(k, &col);
        }
        let rhs: SVector<f64, 5> = -(c.j.fixed_columns::<3>(0) * v);
        let x = a.lu().solve(&rhs).unwrap();
        for (k, &i) in cols.iter().enumerate() {
            qd[i] = x[k];
        }
        qd[tarsus] = ratio * qd[knee];
        qd[shin] = 0.0;
    }
    qd
}

#[test]
#[allow(clippy::needless_range_loop)]
fn pelvis_velocity_from_stance_kinematics_and_the_accelerometer() {
    let terrain = mtc::terrain::find("flat").unwrap_or_else(|_| mtc::terrain::TERRAINS[0]);
    let mut c = Controller::new(terrain, Config::default()).unwrap();
    let mut ws = Workspace::new();
    let mut q = VecQ::zeros();
    q[2] = 0.98;
    for leg in 0..2 {
        for j in 0..7 {
            let w = match j {
                4 => 0.0,
                5 => mtc::robot::STAND_WIRE[leg][5],
                _ => mtc::robot::STAND_WIRE[leg][j],
            };
            q[6 + 7 * leg + j] = to_model(leg, j, w);
        }
    }
    // the pose must evaluate (rods close)
    let mut d = Box::new(Dynamics::default());
    model::evaluate(&mut ws, &q, &VecQ::zeros(), &mut d).unwrap();
    let v = Vector3::new(0.25, -0.08, 0.0);
    let dt = 0.0005;
    let mut last = [0.0; 3];
    for k in 0..1200 {
        let qd = joint_rates(&mut ws, &q, v);
        let mut s = RobotState::default();
        for leg in 0..2 {
            for j in 0..7 {
                s.q[leg][j] = q[6 + 7 * leg + j];
                s.qd[leg][j] = qd[6 + 7 * leg + j];
            }
            s.toe_joint_encoder[leg] = s.q[leg][6];
        }
        s.quat = [1.0, 0.0, 0.0, 0.0];
        s.accel = [0.0, 0.0, 9.81];
        s.radio[8] = 1.0;
        s.calibrated = true;
        // the spring force estimate needs loaded springs: deflect the shins as under the weight
        s.q[0][4] = -0.04;
        s.q[1][4] = -0.04;
        let (_, r) = c.tick(Ok(&s), k as f64 * dt, &UserCommand::default());
        last = r.estimate.pelvis_vel;
        q += qd * dt;
    }
    let err = (Vector3::from(last) - v).norm();
    assert!(err < 0.03, "pelvis velocity {last:?} vs {v:?} (error {err})");
}

// ---------------------------------------------------------------- white box: `Estimator::update`
// A synthetic `Dynamics` (every field the estimator reads set by hand, distinct per leg) and the
// filter steps of runtime/estimator.rs's module doc recomputed here, step by step.

const DT: f64 = 0.002;

fn cfg() -> EstimatorConfig {
    EstimatorConfig {
        contact_on_n: 120.0,
        contact_off_n: 40.0,
        accel_noise: 1.7,
        kin_noise: 0.3,
        l_noise: [3.0, 0.5],
        motor_velocity_hz: 0.0, // no low-pass: the motor rates are the plain 2-tick difference
        mass: 31.0,
    }
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-11 * (1.0 + b.abs()), "{what}: {a} vs {b}");
}

/// Leg `leg`'s vertical contact force `f` from the knee spring alone: contact row `[1, 0]` on
/// (shin, tarsus), no heel deflection, so `F_z = k_knee h_shin` exactly.
fn knee_only(d: &mut Dynamics, leg: usize, h_shin: f64) {
    d.contact[leg].j[(2, coord(leg, 4))] = 1.0;
    d.contact[leg].j[(2, coord(leg, 5))] = 0.0;
    d.springs.h[2 * leg] = h_shin;
    d.springs.h[2 * leg + 1] = 0.0;
}

#[test]
fn foot_mid_is_the_midpoint_of_toe_and_heel_of_each_foot() {
    let mut d = Dynamics::default();
    d.feet.toe_left = Vector3::new(0.3, 0.2, 0.1);
    d.feet.heel_left = Vector3::new(0.1, 0.4, -0.3);
    d.feet.toe_right = Vector3::new(-0.5, -0.2, 0.7);
    d.feet.heel_right = Vector3::new(-0.1, -0.6, 0.1);
    let l = foot_mid(&d, Stance::Left);
    let r = foot_mid(&d, Stance::Right);
    assert!((l - Vector3::new(0.2, 0.3, -0.1)).norm() < 1e-15, "{l}");
    assert!((r - Vector3::new(-0.3, -0.4, 0.4)).norm() < 1e-15, "{r}");
}

#[test]
fn rpy_of_a_scaled_or_zero_quaternion() {
    // a quaternion of norm 2 (and 0.3) is the rotation of its unit direction
    let (r, p, y) = (0.25, -0.4, 1.2);
    let u = UnitQuaternion::from_matrix(&rot(r, p, y));
    for s in [2.0, 0.3] {
        let rpy = rpy_of_quat([s * u.w, s * u.i, s * u.j, s * u.k]);
        for (a, b) in rpy.iter().zip([r, p, y]) {
            assert!((a - b).abs() < 1e-9, "scale {s}: {rpy:?}");
        }
    }
    // the zero quaternion (a dead IMU) gives a finite orientation, not NaN
    assert!(rpy_of_quat([0.0; 4]).iter().all(|x| x.is_finite()));
}

#[test]
#[allow(clippy::needless_range_loop)]
fn euler_rates_past_ninety_degrees_pitch_and_at_it() {
    // ZYX rates hold for any pitch with cos p != 0; cos p < 0 keeps its sign through the guard
    for &(r, p, y) in &[(0.3, 2.0, -0.5), (-0.2, -2.4, 1.0)] {
        let m = rot(r, p, y);
        let rates = [0.4, -0.9, 0.6];
        let h = 1e-6;
        let m1 = rot(r - h * rates[0], p - h * rates[1], y - h * rates[2]);
        let m2 = rot(r + h * rates[0], p + h * rates[1], y + h * rates[2]);
        let w = m.transpose() * (m2 - m1) / (2.0 * h);
        let e = euler_rates([r, p, y], [w[(2, 1)], w[(0, 2)], w[(1, 0)]]);
        for k in 0..3 {
            assert!((e[k] - rates[k]).abs() < 1e-5, "pitch {p}: {e:?} vs {rates:?}");
        }
    }
    let e = euler_rates([0.1, std::f64::consts::FRAC_PI_2, 0.0], [0.3, 0.2, 0.1]);
    assert!(e.iter().all(|x| x.is_finite()), "{e:?}");
}

#[test]
fn contact_force_balances_knee_and_heel_springs_in_least_squares() {
    let mut d = Dynamics::default();
    // per leg: contact row a on (shin, tarsus), deflections, heel spring gradient s
    let legs = [([0.8, -0.6], 0.03, 0.02, [0.5, 1.3]), ([-0.4, 0.9], -0.05, 0.04, [-0.7, 0.2])];
    for (leg, &(a, h_shin, h_heel, s)) in legs.iter().enumerate() {
        let (is, it) = (coord(leg, 4), coord(leg, 5));
        d.contact[leg].j[(2, is)] = a[0];
        d.contact[leg].j[(2, it)] = a[1];
        d.springs.h[2 * leg] = h_shin;
        d.springs.h[2 * leg + 1] = h_heel;
        d.springs.j[(2 * leg + 1, is)] = s[0];
        d.springs.j[(2 * leg + 1, it)] = s[1];
    }
    let mut e = Estimator::new(cfg(), DT);
    let rep = e.update(&d, [0.0, 0.0, G], None);
    for (leg, &(a, h_shin, h_heel, s)) in legs.iter().enumerate() {
        // generalized spring forces on shin and tarsus, projected on the contact row
        let tau = [SPRING_KNEE * h_shin + SPRING_HEEL * h_heel * s[0], SPRING_HEEL * h_heel * s[1]];
        let f = (a[0] * tau[0] + a[1] * tau[1]) / (a[0] * a[0] + a[1] * a[1]);
        close(rep.contact_force[leg], f, "F_z");
    }
    // the heel spring moves the force: without it leg 0's force is the knee term only
    d.springs.h[1] = 0.0;
    let rep = e.update(&d, [0.0, 0.0, G], None);
    close(rep.contact_force[0], 0.8 * SPRING_KNEE * 0.03, "F_z without the heel spring");
    // a degenerate contact row (|a|² below 1e-9) and a non-finite deflection give 0 N
    d.contact[0].j[(2, coord(0, 4))] = 1e-7;
    d.contact[0].j[(2, coord(0, 5))] = 0.0;
    d.springs.h[2] = f64::NAN;
    let rep = e.update(&d, [0.0, 0.0, G], None);
    assert_eq!(rep.contact_force, [0.0, 0.0]);
    // |a|² exactly at the threshold is degenerate too (the guard is `> 1e-9`)
    let a0 = 1e-9f64.sqrt();
    assert_eq!(a0 * a0, 1e-9);
    d.contact[0].j[(2, coord(0, 4))] = a0;
    let rep = e.update(&d, [0.0, 0.0, G], None);
    assert_eq!(rep.contact_force[0], 0.0);
    // just above it the (huge) least-squares force is returned
    d.contact[0].j[(2, coord(0, 4))] = 1.001 * a0;
    let rep = e.update(&d, [0.0, 0.0, G], None);
    close(rep.contact_force[0], SPRING_KNEE * 0.03 / (1.001 * a0), "F_z just above the threshold");
}

#[test]
fn contact_hysteresis_per_leg_with_the_thresholds_exactly() {
    let c = cfg();
    // heights at which the knee-only force is exactly the thresholds (the estimator's product)
    let (off, on) = (c.contact_off_n / SPRING_KNEE, c.contact_on_n / SPRING_KNEE);
    let mut t = c;
    t.contact_off_n = SPRING_KNEE * off;
    t.contact_on_n = SPRING_KNEE * on;
    let mid = 0.5 * (off + on);
    // (left h_shin, right h_shin, expected contact) starting from [true, true]
    let steps = [
        (mid, mid, [true, true]),        // between: stays
        (off, mid, [true, true]),        // exactly the off threshold: not below, stays on
        (0.5 * off, mid, [false, true]), // below off: off
        (mid, 0.5 * off, [false, false]),
        (on, mid, [false, false]), // exactly the on threshold: not above, stays off
        (1.5 * on, mid, [true, false]),
        (mid, 1.5 * on, [true, true]),
        (-on, mid, [false, true]), // pulled (negative force)
    ];
    let mut e = Estimator::new(t, DT);
    let mut d = Dynamics::default();
    for (k, &(hl, hr, want)) in steps.iter().enumerate() {
        knee_only(&mut d, 0, hl);
        knee_only(&mut d, 1, hr);
        let rep = e.update(&d, [0.0, 0.0, G], None);
        assert_eq!(rep.contact, want, "step {k}");
        assert_eq!(e.contact(), want, "step {k}");
        assert_eq!(*e.report(), rep, "step {k}");
        close(rep.contact_force[0], SPRING_KNEE * hl, "left force");
        close(rep.contact_force[1], SPRING_KNEE * hr, "right force");
    }
}

/// A robot state whose IMU reports `rpy` (and nothing else moves).
fn imu_state(rpy: [f64; 3]) -> RobotState {
    let u = UnitQuaternion::from_matrix(&rot(rpy[0], rpy[1], rpy[2]));
    RobotState { quat: [u.w, u.i, u.j, u.k], ..RobotState::default() }
}

/// The velocity filter of the module doc, per axis: predict `v += dt a_W` (from the second
/// tick; `a_W = R_WB a_IMU - g`), `P += σ_a² dt`; with `n` feet measured, `z` = the mean of
/// their `v_base - J_c,lin qd`, gain `P / (P + σ_kin² / n)`, `v += K (z - v)`, `P *= 1 - K`.
struct VelocityKf {
    v: [f64; 3],
    p: f64,
    init: bool,
}

impl VelocityKf {
    fn step(&mut self, a_w: Vector3<f64>, vf: &[Vector3<f64>]) {
        let c = cfg();
        let vb = self.v;
        let n = vf.len() as f64;
        self.p += c.accel_noise * c.accel_noise * DT;
        let p = self.p;
        let gain = p / (p + c.kin_noise * c.kin_noise / n);
        for k in 0..3 {
            if self.init {
                self.v[k] += DT * a_w[k];
            }
            if !vf.is_empty() {
                let z = vf.iter().map(|f| vb[k] - f[k]).sum::<f64>() / n;
                self.v[k] += gain * (z - self.v[k]);
            }
        }
        if !vf.is_empty() {
            self.p *= 1.0 - gain;
        }
        self.init = true;
    }
}

#[test]
fn velocity_filter_steps_match_the_hand_computed_kalman_filter() {
    let rpy = [0.2, -0.15, 0.9];
    let accel = [0.7, -0.4, 10.3];
    let a_w = rot(rpy[0], rpy[1], rpy[2]) * Vector3::from(accel) - Vector3::new(0.0, 0.0, G);
    let mut d = Dynamics::default();
    // contact Jacobians (linear rows) that differ per leg and per axis
    for leg in 0..2 {
        for r in 0..3 {
            for i in 0..20 {
                d.contact[leg].j[(r, i)] = ((1 + leg) as f64 * 0.37 * (r + 1) as f64 + 0.11 * i as f64).sin();
            }
        }
    }
    // the force rows (z on shin and tarsus) as every tick sets them below
    knee_only(&mut d, 0, 0.0);
    knee_only(&mut d, 1, 0.0);
    let mut qd = VecQ::zeros();
    for i in 0..20 {
        qd[i] = 0.3 * (0.7 * i as f64).cos();
    }
    let vf = |leg: usize| {
        Vector3::new(
            (0..20).map(|i| d.contact[leg].j[(0, i)] * qd[i]).sum(),
            (0..20).map(|i| d.contact[leg].j[(1, i)] * qd[i]).sum(),
            (0..20).map(|i| d.contact[leg].j[(2, i)] * qd[i]).sum(),
        )
    };
    let (f0, f1) = (vf(0), vf(1));
    let mut e = Estimator::new(cfg(), DT);
    let mut kf = VelocityKf { v: [0.0; 3], p: 1.0, init: false };
    // (stance, left loaded, right loaded): both feet, one stance foot, the stance foot off the
    // ground, no foot (predict only), the other stance
    let (on, off) = (0.1, 0.01); // knee deflections: 150 N above the on threshold, 15 N below off
    let plan = [
        (None, on, on),
        (None, on, on),
        (Some(Stance::Right), on, on),
        (Some(Stance::Left), on, on),
        (Some(Stance::Left), off, on),
        (None, off, off),
        (None, off, on),
        (Some(Stance::Right), on, on),
        (None, on, on),
    ];
    for (k, &(stance, hl, hr)) in plan.iter().enumerate() {
        let mut s = imu_state(rpy);
        s.accel = accel;
        e.measure(&s);
        e.qd = qd;
        knee_only(&mut d, 0, hl);
        knee_only(&mut d, 1, hr);
        let rep = e.update(&d, accel, stance);
        let mut feet = Vec::new();
        for (leg, f) in [f0, f1].into_iter().enumerate() {
            let used = stance.is_none_or(|st| st.index() == leg);
            if used && rep.contact[leg] {
                feet.push(f);
            }
        }
        kf.step(a_w, &feet);
        for i in 0..3 {
            close(rep.pelvis_vel[i], kf.v[i], &format!("tick {k} v[{i}] ({} feet)", feet.len()));
        }
    }
    assert_eq!(e.contact(), [true, true]);
}

#[test]
fn non_finite_accelerometer_or_kinematics_skip_their_step() {
    let mut d = Dynamics::default();
    knee_only(&mut d, 0, 0.1);
    knee_only(&mut d, 1, 0.1);
    for i in 0..3 {
        d.contact[0].j[(i, 6 + i)] = 1.0;
    }
    let mut e = Estimator::new(cfg(), DT);
    let mut qd = VecQ::zeros();
    qd[6] = -0.5; // left foot moves at -0.5 m/s on x relative to the pelvis: v_kin x = 0.5
    e.measure(&imu_state([0.0; 3]));
    e.qd = qd;
    let v1 = e.update(&d, [0.0, 0.0, G], Some(Stance::Left)).pelvis_vel;
    assert!(v1[0] > 0.1, "{v1:?}");
    // a NaN accelerometer: no prediction, the measurement still applies (P grew by σ_a² dt)
    let c = cfg();
    let p1 = 1.0 + c.accel_noise * c.accel_noise * DT;
    let p1 = p1 * (1.0 - p1 / (p1 + c.kin_noise * c.kin_noise));
    let p2 = p1 + c.accel_noise * c.accel_noise * DT;
    let g2 = p2 / (p2 + c.kin_noise * c.kin_noise);
    e.measure(&imu_state([0.0; 3]));
    e.qd = qd;
    let v2 = e.update(&d, [f64::NAN, 0.0, G], Some(Stance::Left)).pelvis_vel;
    close(v2[0], v1[0] + g2 * ((v1[0] + 0.5) - v1[0]), "x after a NaN accelerometer");
    // NaN joint rates: the prediction only (the accelerometer says +1 m/s² on x)
    e.measure(&imu_state([0.0; 3]));
    qd[6] = f64::NAN;
    e.qd = qd;
    let v3 = e.update(&d, [1.0, 0.0, G], Some(Stance::Left)).pelvis_vel;
    close(v3[0], v2[0] + DT * 1.0, "x after NaN kinematics");
    close(v3[1], v2[1], "y after NaN kinematics");
}

#[test]
#[allow(clippy::needless_range_loop)]
fn pelvis_position_integrates_x_y_and_sits_above_the_lowest_contact_foot() {
    let mut d = Dynamics::default();
    d.feet.toe_left = Vector3::new(0.1, 0.1, 0.12);
    d.feet.heel_left = Vector3::new(-0.1, 0.1, 0.08); // mid z 0.10
    d.feet.toe_right = Vector3::new(0.1, -0.1, 0.02);
    d.feet.heel_right = Vector3::new(-0.1, -0.1, 0.06); // mid z 0.04
    let mut e = Estimator::new(cfg(), DT);
    let mut pos = [0.0, 0.0, 1.0];
    // (left, right loaded, accelerometer x, the pelvis height in q)
    let plan =
        [(true, true, 0.0, 0.9), (true, false, 3.0, 0.95), (false, true, 3.0, 0.85), (false, false, -2.0, 0.0), (false, false, 1.0, 0.0)];
    for (k, &(l, r, ax, base_z)) in plan.iter().enumerate() {
        knee_only(&mut d, 0, if l { 0.1 } else { 0.0 });
        knee_only(&mut d, 1, if r { 0.1 } else { 0.0 });
        e.measure(&imu_state([0.0; 3]));
        // what measure put in q: the last position estimate
        for i in 0..3 {
            close(e.q[i], pos[i], &format!("tick {k}: q[{i}] from the last estimate"));
        }
        e.q[2] = base_z;
        e.qd = VecQ::zeros();
        let rep = e.update(&d, [ax, 0.5, G + 1.5], None);
        pos[0] += DT * rep.pelvis_vel[0];
        pos[1] += DT * rep.pelvis_vel[1];
        let low = [(l, 0.10), (r, 0.04)].iter().filter(|x| x.0).map(|x| x.1).fold(f64::INFINITY, f64::min);
        pos[2] = if low.is_finite() { base_z - low + FOOT_RADIUS } else { pos[2] + DT * rep.pelvis_vel[2] };
        for i in 0..3 {
            close(rep.pelvis_pos[i], pos[i], &format!("tick {k} pos[{i}]"));
        }
    }
    assert!(e.report().pelvis_vel[0] != 0.0 && e.report().pelvis_vel[2] != 0.0);
}

#[test]
fn reduced_order_state_and_the_angular_momentum_filter() {
    let c = cfg();
    let [lq, lr] = c.l_noise;
    let mut d = Dynamics::default();
    d.feet.toe_left = Vector3::new(0.12, 0.14, 0.01);
    d.feet.heel_left = Vector3::new(-0.08, 0.10, 0.03);
    d.feet.toe_right = Vector3::new(0.20, -0.12, 0.0);
    d.feet.heel_right = Vector3::new(0.02, -0.16, 0.04);
    d.com_vel = Vector3::new(0.4, -0.1, 0.05);
    let mut e = Estimator::new(c, DT);
    let (mut l, mut var) = ([0.0; 2], [0.0; 2]);
    // (stance, CoM, L about left, L about right, relabel before the tick)
    let plan = [
        (Some(Stance::Left), [0.05, 0.02, 0.9], [1.5, -4.0], [2.5, 6.0], false),
        (Some(Stance::Left), [0.07, -0.01, 0.92], [1.0, -3.0], [2.0, 5.0], false),
        (Some(Stance::Left), [0.09, -0.03, 0.91], [0.5, -2.0], [3.0, 4.0], false),
        (Some(Stance::Right), [0.10, -0.04, 0.9], [0.2, -1.0], [3.5, 7.0], true),
        (Some(Stance::Right), [0.12, -0.05, 0.88], [0.1, -0.5], [4.0, 8.0], false),
        (None, [0.11, 0.0, 0.9], [1.0, 2.0], [3.0, -6.0], true),
        (None, [0.13, 0.01, 0.9], [1.2, 2.2], [3.1, -6.1], false),
    ];
    let mid = |v: [Vector3<f64>; 2]| (v[0] + v[1]) * 0.5;
    let (ml, mr) = ((d.feet.toe_left + d.feet.heel_left) * 0.5, (d.feet.toe_right + d.feet.heel_right) * 0.5);
    for (k, &(stance, com, lm_l, lm_r, relabel)) in plan.iter().enumerate() {
        d.com = Vector3::from(com);
        d.momentum = [Vector3::new(lm_l[0], lm_l[1], 9.0), Vector3::new(lm_r[0], lm_r[1], -9.0)];
        if relabel {
            e.relabel();
        }
        let (p, lm) = match stance {
            Some(Stance::Left) => (ml, d.momentum[0]),
            Some(Stance::Right) => (mr, d.momentum[1]),
            None => (mid([ml, mr]), mid(d.momentum)),
        };
        let rel = d.com - p;
        let rep = e.update(&d, [0.0, 0.0, G], stance);
        for i in 0..3 {
            close(rep.com_rel[i], rel[i], &format!("tick {k} com_rel[{i}]"));
            close(rep.com_vel[i], d.com_vel[i], "com_vel");
        }
        close(rep.theta_c, (rel.x / rel.z).atan(), "theta_c"); // z_c > 0
                                                               // L_dot = r x (0, 0, -m g): (-m g y_c, m g x_c) (DESIGN.md, "Angular momentum estimate")
        let ldot = [-c.mass * G * rel.y, c.mass * G * rel.x];
        for i in 0..2 {
            if k == 0 || relabel {
                l[i] = lm[i];
                var[i] = lr * lr;
            } else {
                l[i] += DT * ldot[i];
                var[i] += lq * lq * DT;
                let g = var[i] / (var[i] + lr * lr);
                l[i] += g * (lm[i] - l[i]);
                var[i] *= 1.0 - g;
            }
            close(rep.l[i], l[i], &format!("tick {k} L[{i}]"));
        }
    }
}

#[test]
fn measure_fills_the_model_coordinates_and_rates() {
    let mut e = Estimator::new(cfg(), DT);
    let rpy = [0.1, -0.2, 0.4];
    let gyro = [0.3, -0.5, 0.8];
    let x0 = |leg: usize, j: usize| 0.1 * (j as f64 + 1.0) * if leg == 0 { 1.0 } else { -1.3 };
    let rate = |leg: usize, j: usize| 0.2 + 0.3 * j as f64 + 0.7 * leg as f64;
    for t in 0..4 {
        let mut s = imu_state(rpy);
        s.gyro = gyro;
        for leg in 0..2 {
            for j in 0..7 {
                s.q[leg][j] = x0(leg, j) + rate(leg, j) * DT * t as f64;
                s.qd[leg][j] = -rate(leg, j); // the robot's rates: used for shin and tarsus only
            }
        }
        e.measure(&s);
        let rates = euler_rates(rpy, gyro);
        for k in 0..3 {
            assert!((e.q[3 + k] - rpy[k]).abs() < 1e-12 && (e.qd[3 + k] - rates[k]).abs() < 1e-12);
        }
        assert_eq!(e.report().rpy, [e.q[3], e.q[4], e.q[5]]);
        for leg in 0..2 {
            for j in 0..7 {
                let i = 6 + 7 * leg + j;
                assert_eq!(coord(leg, j), i);
                assert_eq!(e.q[i], s.q[leg][j], "q[{i}]");
                let motor = j != 4 && j != 5;
                // motors: the encoder difference (0, then one tick, then two ticks back)
                let want = if !motor {
                    s.qd[leg][j]
                } else if t == 0 {
                    0.0
                } else {
                    rate(leg, j)
                };
                assert!((e.qd[i] - want).abs() < 1e-9, "t {t} qd[{i}] {} vs {want}", e.qd[i]);
            }
        }
    }
}
