//! The compiled control model (generated C through mtc::model): shapes, symmetry, identities that
//! must hold for any correct Lagrangian model, derivatives by finite differences, NaN handling,
//! and `mtc model check` end to end against MuJoCo.
mod common;
use mtc::model::{self, Kinematics, MatQ, ModelError, Stance, VecQ, Workspace};
use nalgebra::Cholesky;

/// Deterministic pseudo-random numbers in [lo, hi).
struct Lcg(u64);
impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A configuration where both rods close: tarsus near the rigid four-bar value -(knee + shin).
fn config(r: &mut Lcg) -> VecQ {
    let mut q = VecQ::zeros();
    for i in 0..3 {
        q[i] = r.uniform(-1.0, 1.0);
    }
    q[3] = r.uniform(-0.4, 0.4);
    q[4] = r.uniform(-0.4, 0.4);
    q[5] = r.uniform(-3.0, 3.0);
    for base in [6, 13] {
        q[base] = r.uniform(-0.2, 0.2);
        q[base + 1] = r.uniform(-0.3, 0.3);
        q[base + 2] = r.uniform(-0.5, 1.2);
        q[base + 3] = r.uniform(-1.5, -0.3);
        q[base + 4] = r.uniform(-0.05, 0.05);
        q[base + 5] = -(q[base + 3] + q[base + 4]) + r.uniform(-0.05, 0.05);
        q[base + 6] = r.uniform(-2.2, -0.8);
    }
    q
}

fn velocity(r: &mut Lcg) -> VecQ {
    VecQ::from_fn(|_, _| r.uniform(-1.0, 1.0))
}

/// A function's name, number of inputs, and (rows, cols) of its outputs.
type Expected<'a> = (&'a str, usize, &'a [(usize, usize)]);

#[test]
fn generated_shapes_match_the_wrappers() {
    let expect: &[Expected] = &[
        ("D", 1, &[(20, 20)]),
        ("Cqd", 2, &[(20, 1)]),
        ("G", 1, &[(20, 1)]),
        ("com", 1, &[(3, 1)]),
        ("com_vel", 2, &[(3, 1)]),
        ("feet", 1, &[(12, 1)]),
        ("springs", 2, &[(4, 1), (4, 20), (4, 1)]),
        ("contact_left", 2, &[(5, 20), (5, 1)]),
        ("contact_right", 2, &[(5, 20), (5, 1)]),
        ("outputs_left", 2, &[(9, 1), (9, 20), (9, 1)]),
        ("outputs_right", 2, &[(9, 1), (9, 20), (9, 1)]),
        ("momentum_left", 2, &[(3, 1)]),
        ("momentum_right", 2, &[(3, 1)]),
        (
            "all",
            2,
            &[
                (20, 20),
                (20, 1),
                (3, 1),
                (3, 1),
                (12, 1),
                (4, 1),
                (4, 20),
                (4, 1),
                (5, 20),
                (5, 1),
                (9, 1),
                (9, 20),
                (9, 1),
                (3, 1),
                (5, 20),
                (5, 1),
                (9, 1),
                (9, 20),
                (9, 1),
                (3, 1),
            ],
        ),
    ];
    let got = model::generated_shapes();
    assert_eq!(got.len(), expect.len());
    for ((name, ins, outs), (ename, nin, eouts)) in got.iter().zip(expect) {
        assert_eq!(name, ename);
        assert_eq!(ins.len(), *nin, "{name}: inputs");
        for &(r, c, nnz) in ins {
            assert_eq!((r, c, nnz), (20, 1, 20), "{name}: input must be a dense 20-vector");
        }
        assert_eq!(outs.len(), eouts.len(), "{name}: outputs");
        for (&(r, c, nnz), &(er, ec)) in outs.iter().zip(eouts.iter()) {
            assert_eq!((r, c, nnz), (er, ec, er * ec), "{name}: output must be dense {er}x{ec}");
        }
    }
}

#[test]
fn info_matches_the_rust_constants() {
    let i = model::info();
    assert_eq!(i.coord_names, model::COORDS);
    assert_eq!(i.motor_names, model::MOTORS);
    assert_eq!(i.motor_coord, model::MOTOR_COORDS);
    assert_eq!(i.gear_ratio, model::GEAR);
    assert_eq!(i.torque_limit, model::TORQUE_LIMIT);
    assert!((i.total_mass - 31.9).abs() < 1.5, "mass {}", i.total_mass);
    assert_eq!((i.knee_spring_stiffness, i.heel_spring_stiffness), (1500.0, 1250.0));
    let b = model::actuation();
    for (k, &c) in model::MOTOR_COORDS.iter().enumerate() {
        assert_eq!(b.column(k).sum(), 1.0);
        assert_eq!(b[(c, k)], 1.0);
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_total_mass_on_the_base() {
    let mut ws = Workspace::new();
    let mut r = Lcg(1);
    let mass = model::info().total_mass;
    for _ in 0..20 {
        let q = config(&mut r);
        let mut d = MatQ::zeros();
        model::mass_matrix(&mut ws, &q, &mut d).unwrap();
        assert!((d - d.transpose()).abs().max() < 1e-12);
        assert!(Cholesky::new(d).is_some(), "D not positive definite");
        for k in 0..3 {
            assert!((d[(k, k)] - mass).abs() < 1e-9);
        }
    }
}

#[test]
fn coriolis_satisfies_the_energy_identity_and_gravity_is_the_potential_gradient() {
    // qd' C qd = 1/2 qd' Ddot qd (Lagrange), G = d(m g z_CoM)/dq
    let mut ws = Workspace::new();
    let mut r = Lcg(2);
    let mass = model::info().total_mass;
    let h = 1e-6;
    for _ in 0..10 {
        let q = config(&mut r);
        let qd = velocity(&mut r);
        let (mut dp, mut dm) = (MatQ::zeros(), MatQ::zeros());
        model::mass_matrix(&mut ws, &(q + qd * h), &mut dp).unwrap();
        model::mass_matrix(&mut ws, &(q - qd * h), &mut dm).unwrap();
        let ddot = (dp - dm) / (2.0 * h);
        let mut c = VecQ::zeros();
        model::coriolis(&mut ws, &q, &qd, &mut c).unwrap();
        let lhs = qd.dot(&c);
        let rhs = 0.5 * qd.dot(&(ddot * qd));
        assert!((lhs - rhs).abs() < 1e-6 * (1.0 + rhs.abs()), "{lhs} vs {rhs}");
        let mut g = VecQ::zeros();
        model::gravity(&mut ws, &q, &mut g).unwrap();
        for k in 0..model::NQ {
            let mut e = VecQ::zeros();
            e[k] = h;
            let up = model::com(&mut ws, &(q + e)).unwrap()[2];
            let dn = model::com(&mut ws, &(q - e)).unwrap()[2];
            let fd = mass * 9.81 * (up - dn) / (2.0 * h);
            assert!((g[k] - fd).abs() < 1e-5 * (1.0 + fd.abs()), "G[{k}] {} vs {fd}", g[k]);
        }
    }
}

#[test]
fn jacobians_and_jdot_qd_by_differences() {
    let mut ws = Workspace::new();
    let mut r = Lcg(3);
    let h = 1e-6;
    for _ in 0..5 {
        let q = config(&mut r);
        let qd = velocity(&mut r);
        for st in [Stance::Left, Stance::Right] {
            let (mut k, mut kp, mut km) = (Kinematics::<9>::default(), Kinematics::<9>::default(), Kinematics::<9>::default());
            model::outputs(&mut ws, st, &q, &qd, &mut k).unwrap();
            model::outputs(&mut ws, st, &(q + qd * h), &qd, &mut kp).unwrap();
            model::outputs(&mut ws, st, &(q - qd * h), &qd, &mut km).unwrap();
            let hd = (kp.h - km.h) / (2.0 * h);
            assert!((hd - k.j * qd).abs().max() < 1e-6, "outputs J");
            let jdqd = (kp.j - km.j) / (2.0 * h) * qd;
            assert!((jdqd - k.jdqd).abs().max() < 1e-5, "outputs Jdot qd");
            let (mut c, mut cp, mut cm) = (Kinematics::<5>::default(), Kinematics::<5>::default(), Kinematics::<5>::default());
            model::contact(&mut ws, st, &q, &qd, &mut c).unwrap();
            model::contact(&mut ws, st, &(q + qd * h), &qd, &mut cp).unwrap();
            model::contact(&mut ws, st, &(q - qd * h), &qd, &mut cm).unwrap();
            assert!(((cp.j - cm.j) / (2.0 * h) * qd - c.jdqd).abs().max() < 1e-5, "contact Jdot qd");
            // the contact midpoint moves with the feet: rows 0-2 are d/dt of the toe-heel midpoint
            let fp = model::feet(&mut ws, &(q + qd * h)).unwrap();
            let fm = model::feet(&mut ws, &(q - qd * h)).unwrap();
            let mid = |f: &model::Feet| match st {
                Stance::Left => (f.toe_left + f.heel_left) * 0.5,
                Stance::Right => (f.toe_right + f.heel_right) * 0.5,
            };
            let v = (mid(&fp) - mid(&fm)) / (2.0 * h);
            assert!((v - (c.j * qd).fixed_rows::<3>(0)).abs().max() < 1e-6, "contact rows 0-2");
        }
        let (mut s, mut sp, mut sm) = (Kinematics::<4>::default(), Kinematics::<4>::default(), Kinematics::<4>::default());
        model::springs(&mut ws, &q, &qd, &mut s).unwrap();
        model::springs(&mut ws, &(q + qd * h), &qd, &mut sp).unwrap();
        model::springs(&mut ws, &(q - qd * h), &qd, &mut sm).unwrap();
        assert!(((sp.h - sm.h) / (2.0 * h) - s.j * qd).abs().max() < 1e-6, "springs J");
        assert!(((sp.j - sm.j) / (2.0 * h) * qd - s.jdqd).abs().max() < 1e-5, "springs Jdot qd");
        let v = model::com_velocity(&mut ws, &q, &qd).unwrap();
        let fd = (model::com(&mut ws, &(q + qd * h)).unwrap() - model::com(&mut ws, &(q - qd * h)).unwrap()) / (2.0 * h);
        assert!((v - fd).abs().max() < 1e-7);
    }
}

#[test]
fn evaluate_all_equals_the_single_functions() {
    let mut ws = Workspace::new();
    let mut r = Lcg(6);
    let q = config(&mut r);
    let qd = velocity(&mut r);
    let mut all = model::Dynamics::default();
    model::evaluate(&mut ws, &q, &qd, &mut all).unwrap();
    let mut d = MatQ::zeros();
    model::mass_matrix(&mut ws, &q, &mut d).unwrap();
    let (mut c, mut g) = (VecQ::zeros(), VecQ::zeros());
    model::coriolis(&mut ws, &q, &qd, &mut c).unwrap();
    model::gravity(&mut ws, &q, &mut g).unwrap();
    assert!((all.d - d).abs().max() < 1e-12);
    assert!((all.bias - (c + g)).abs().max() < 1e-9);
    assert_eq!(all.feet, model::feet(&mut ws, &q).unwrap());
    assert!((all.com - model::com(&mut ws, &q).unwrap()).abs().max() < 1e-14);
    assert!((all.com_vel - model::com_velocity(&mut ws, &q, &qd).unwrap()).abs().max() < 1e-12);
    let mut s = Kinematics::<4>::default();
    model::springs(&mut ws, &q, &qd, &mut s).unwrap();
    assert!((all.springs.j - s.j).abs().max() < 1e-12 && (all.springs.jdqd - s.jdqd).abs().max() < 1e-12);
    for st in [Stance::Left, Stance::Right] {
        let mut k5 = Kinematics::<5>::default();
        model::contact(&mut ws, st, &q, &qd, &mut k5).unwrap();
        assert!((all.contact_of(st).j - k5.j).abs().max() < 1e-12);
        assert!((all.contact_of(st).jdqd - k5.jdqd).abs().max() < 1e-10);
        let mut k9 = Kinematics::<9>::default();
        model::outputs(&mut ws, st, &q, &qd, &mut k9).unwrap();
        assert!((all.outputs_of(st).h - k9.h).abs().max() < 1e-12);
        assert!((all.outputs_of(st).j - k9.j).abs().max() < 1e-12);
        assert!((all.outputs_of(st).jdqd - k9.jdqd).abs().max() < 1e-10);
        let l = model::angular_momentum(&mut ws, st, &q, &qd).unwrap();
        assert!((all.momentum[st as usize] - l).abs().max() < 1e-10);
    }
}

#[test]
fn momentum_about_a_point_changes_with_the_point() {
    // L_p = L_o + (o - p) x P: with the feet at different points, L_left - L_right = (p_R - p_L) x P
    let mut ws = Workspace::new();
    let mut r = Lcg(4);
    let q = config(&mut r);
    let qd = velocity(&mut r);
    let ll = model::angular_momentum(&mut ws, Stance::Left, &q, &qd).unwrap();
    let lr = model::angular_momentum(&mut ws, Stance::Right, &q, &qd).unwrap();
    let f = model::feet(&mut ws, &q).unwrap();
    let pl = (f.toe_left + f.heel_left) * 0.5;
    let pr = (f.toe_right + f.heel_right) * 0.5;
    let p = model::com_velocity(&mut ws, &q, &qd).unwrap() * model::info().total_mass;
    assert!((ll - lr - (pr - pl).cross(&p)).abs().max() < 1e-9);
}

#[test]
fn non_finite_input_is_an_error_not_a_panic() {
    let mut ws = Workspace::new();
    let mut q = config(&mut Lcg(5));
    q[9] = f64::NAN;
    let mut d = MatQ::zeros();
    assert_eq!(model::mass_matrix(&mut ws, &q, &mut d), Err(ModelError::ModelInput));
    let mut q = config(&mut Lcg(5));
    let mut qd = VecQ::zeros();
    qd[0] = f64::INFINITY;
    let mut c = VecQ::zeros();
    assert_eq!(model::coriolis(&mut ws, &q, &qd, &mut c), Err(ModelError::ModelInput));
    assert_eq!(model::com(&mut ws, &VecQ::repeat(f64::NEG_INFINITY)), Err(ModelError::ModelInput));
    // finite inputs whose outputs overflow (Coriolis terms ~ qd², qd = 1e200): an output error
    let q0 = config(&mut Lcg(5));
    assert_eq!(model::coriolis(&mut ws, &q0, &VecQ::repeat(1e200), &mut c), Err(ModelError::ModelOutput));
    // the error leaves a usable workspace
    q[9] = -1.0;
    assert!(model::gravity(&mut ws, &q, &mut c).is_ok());
}

#[test]
fn mtc_model_check_against_mujoco() {
    let out = std::process::Command::new(common::mtc_bin())
        .args(["model", "check", "--n", "25", "--seed", "11"])
        .output()
        .expect("run mtc model check");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "mtc model check failed:\n{text}\n{}", String::from_utf8_lossy(&out.stderr));
    let last = text.lines().last().unwrap_or("");
    let x: f64 = last.strip_prefix("max_rel_error: ").expect("last line").parse().unwrap();
    assert!(x < 1e-6, "{last}");
    assert!(text.contains("compiled C model"), "{text}");
    assert!(text.contains("drop test"), "{text}");
}

#[test]
fn mtc_model_check_json_and_show() {
    let out = std::process::Command::new(common::mtc_bin())
        .args(["model", "check", "--json", "--n", "5"])
        .output()
        .expect("run mtc model check --json");
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let mx = v["max_rel_error"].as_f64().unwrap();
    assert!(mx < 1e-6);
    assert!(v["compiled_c_vs_mujoco"]["rel_error"]["mass_matrix"].as_f64().unwrap() <= mx);
    let drop = v["casadi_vs_mujoco"]["drop_test"]["max_closure_violation_m"].as_f64().unwrap();
    assert!(drop < 1e-3 && drop > 0.0);
    let show = std::process::Command::new(common::mtc_bin()).args(["model", "show"]).output().unwrap();
    assert!(show.status.success());
    let text = String::from_utf8_lossy(&show.stdout);
    for name in model::COORDS.iter().chain(model::MOTORS.iter()) {
        assert!(text.contains(name), "{name} missing:\n{text}");
    }
    assert!(text.contains(&format!("total mass {:.3} kg", model::info().total_mass)));
    let bad = std::process::Command::new(common::mtc_bin()).args(["model", "check", "--n", "0"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&bad.stderr).lines().count(), 1);
}

/// One source of truth: the MuJoCo model the simulator loads (generated/model/cassie.xml) and
/// the compiled model's tables carry the gears, torque limits, rotor inertias and spring
/// stiffnesses of `mtc::robot` (codegen/cassie.yaml).
#[test]
fn mujoco_xml_and_model_tables_match_the_robot_facts() {
    use mtc::robot;
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/generated/model/cassie.xml")).unwrap();
    let attr = |tag: &str, key: &str| -> Option<String> {
        let i = tag.find(&format!(" {key}=\""))? + key.len() + 3;
        Some(tag[i..].split('"').next()?.to_string())
    };
    let nums = |s: &str| -> Vec<f64> { s.split_whitespace().map(|x| x.parse().unwrap()).collect() };
    let motors: Vec<&str> = xml.split("<motor ").skip(1).map(|t| t.split("/>").next().unwrap()).collect();
    assert_eq!(motors.len(), robot::NUM_MOTORS, "one MuJoCo motor per Cassie motor");
    for (k, m) in motors.iter().enumerate() {
        let (leg, joint) = (if k < 5 { "left" } else { "right" }, robot::MOTOR_NAMES[k % 5]);
        assert_eq!(attr(m, "joint").unwrap(), format!("{leg}_{joint}"), "motor {k}: protocol order");
        assert_eq!(nums(&attr(m, "gear").unwrap()), vec![1.0], "motor {k}: joint-side torques (gear 1)");
        assert_eq!(nums(&attr(m, "ctrlrange").unwrap()), vec![-robot::TORQUE_LIMIT[k], robot::TORQUE_LIMIT[k]], "motor {k}: ctrlrange");
    }
    let gear = xml.split("name=\"mtc_gear_ratio\"").nth(1).and_then(|t| attr(t, "data")).expect("mtc_gear_ratio numeric");
    assert_eq!(nums(&gear), robot::GEAR.to_vec());
    let i = model::info();
    assert_eq!(i.gear_ratio, robot::GEAR);
    assert_eq!(i.torque_limit, robot::TORQUE_LIMIT);
    assert_eq!(i.rotor_inertia, robot::ROTOR_INERTIA);
    assert_eq!((i.knee_spring_stiffness, i.heel_spring_stiffness), (robot::SPRING_KNEE, robot::SPRING_HEEL));
    // the envelope: full torque to half the no-load speed, zero from it
    for k in 0..robot::NUM_MOTORS {
        let w0 = robot::NO_LOAD_SPEED[k];
        assert_eq!(robot::speed_limit(k, 0.4 * w0), robot::TORQUE_LIMIT[k]);
        assert!((robot::speed_limit(k, -0.75 * w0) - 0.5 * robot::TORQUE_LIMIT[k]).abs() < 1e-9);
        assert_eq!(robot::speed_limit(k, 1.1 * w0), 0.0);
        assert_eq!(robot::clamp_torque(k, 1e4, 0.0), robot::TORQUE_LIMIT[k]);
        assert_eq!(robot::clamp_torque(k, f64::NAN, 0.0), 0.0);
    }
    assert_eq!(robot::speed_limit(10, 0.0), 0.0, "no such motor: no torque");
}
