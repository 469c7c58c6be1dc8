//! The estimator (`mtc::estimator`) against ground truth computed independently: orientation
//! and Euler rates against rotation matrices built here (finite differences for the body
//! rate), and the pelvis velocity of the contact-aided Kalman filter on a robot whose pelvis
//! translates at a known velocity while both feet stay put (joint motion from the model's
//! contact Jacobians, integrated here), fed through the controller's tick as packets.
use mtc::controller::{Config, Controller, UserCommand};
use mtc::estimator::{euler_rates, rotation, rpy_of_quat};
use mtc::model::{self, Dynamics, Kinematics, VecQ, Workspace};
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
