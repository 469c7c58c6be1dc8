//! The controller's tick (`mtc::controller`) on hand-made robot states: start-up damping, the
//! stand torques' physics, the supervisor's fault rules (bad input held, three in a row →
//! damping, silence, safe torque off, fall, radio), and a property test: random (also NaN and
//! out-of-range) inputs never panic the tick and never exceed the torque-speed envelope.
use mtc::controller::stand::{gravity_torques, nominal_motors, Stand};
use mtc::controller::{Config, Controller, DampingReason, EstimateReport, Events, Mode, UserCommand};
use mtc::estimator::FOOT_RADIUS;
use mtc::model::{self, Dynamics, VecQ, Workspace};
use mtc::robot::speed_limit;
use mtc::robot_state::RobotState;
use mtc::Fault;
use nalgebra::{DMatrix, DVector};

#[path = "common/standing.rs"]
mod standing;
use standing::{standing, terrain};

const STAND: UserCommand = UserCommand { mode: Mode::Stand, velocity: [0.0, 0.0] };
const DT: f64 = 0.0005;

fn controller() -> Controller {
    Controller::new(terrain(), Config::default()).unwrap()
}

#[test]
fn damping_until_the_first_good_packet_then_stand() {
    let mut c = controller();
    assert_eq!(c.first_command().torque, [0.0; 10]);
    let (cmd, r) = c.tick(Err(Fault::NanField("left.knee")), 0.0, &STAND);
    assert_eq!(r.mode, Mode::Damping);
    assert_eq!(cmd.torque, [0.0; 10]);
    let s = standing();
    let mut r = r;
    let mut cmd = cmd;
    for k in 1..200 {
        (cmd, r) = c.tick(Ok(&s), k as f64 * DT, &STAND);
    }
    assert_eq!(r.mode, Mode::Stand);
    assert!(r.input_ok);
    // half the weight (31.9 kg) on each leg: the knees carry tens of N m (the model's keyframe
    // holds it with 43.5 N m), the same sign on both legs
    for k in [3, 8] {
        assert!((20.0..80.0).contains(&cmd.torque[k]), "knee torque {} = {}", k, cmd.torque[k]);
    }
    // the spring-force estimate: together the robot's weight (31.9 kg, DESIGN.md) within 15 %
    let f: f64 = r.estimate.contact_force.iter().sum();
    assert!((f - 31.9 * 9.81).abs() < 0.15 * 31.9 * 9.81, "contact forces {:?}", r.estimate.contact_force);
    assert_eq!(r.estimate.contact, [true, true]);
    assert!((r.estimate.rpy[1] - 0.0425).abs() < 1e-9);
}

#[test]
fn a_bad_packet_holds_the_last_good_state_three_in_a_row_damp() {
    let mut c = controller();
    let s = standing();
    let mut t = 0.0;
    for _ in 0..100 {
        c.tick(Ok(&s), t, &STAND);
        t += DT;
    }
    for i in 0..2 {
        let (cmd, r) = c.tick(Err(Fault::NanField("left.knee")), t, &STAND);
        t += DT;
        assert_eq!(r.mode, Mode::Stand, "bad packet {i} must be held");
        assert!(cmd.torque[3] > 10.0, "held state still stands");
        assert_eq!(r.events.held, i + 1);
    }
    let (_, r) = c.tick(Err(Fault::BadPacketSize { expected: 697, got: 3 }), t, &STAND);
    assert_eq!(r.mode, Mode::Damping);
    assert_eq!(r.damping_reason, DampingReason::BadInput);
    assert_eq!(r.events.bad_input_damping, 1);
    assert_eq!(r.faults.of(Fault::NanField("")), 2);
    // good packets again: stays damping until the requested mode changes
    let (_, r) = c.tick(Ok(&s), t, &STAND);
    assert_eq!(r.mode, Mode::Damping);
    c.tick(Ok(&s), t + DT, &UserCommand::default());
    let (_, r) = c.tick(Ok(&s), t + 2.0 * DT, &STAND);
    assert_eq!(r.mode, Mode::Stand);
}

#[test]
fn an_out_of_range_state_is_a_bad_packet() {
    let mut c = controller();
    let s = standing();
    c.tick(Ok(&s), 0.0, &STAND);
    let mut bad = s;
    bad.q[0][3] = 3.0; // knee far outside its range
    let (_, r) = c.tick(Ok(&bad), DT, &STAND);
    assert!(!r.input_ok);
    assert_eq!(r.faults.of(Fault::OutOfRange("")), 1);
}

#[test]
fn silence_damps_with_zero_torque_and_is_counted_once() {
    let mut c = controller();
    let s = standing();
    for k in 0..50 {
        c.tick(Ok(&s), k as f64 * DT, &STAND);
    }
    let (cmd, r) = c.silence(0.04);
    assert_eq!(cmd.torque, [0.0; 10]);
    assert_eq!(r.mode, Mode::Damping);
    assert_eq!(r.damping_reason, DampingReason::Silence);
    let (_, r) = c.silence(0.05);
    assert_eq!(r.events.silence, 1);
    assert_eq!(r.faults.of(Fault::Timeout), 1);
}

#[test]
fn safe_torque_off_and_a_fall_latch_damping() {
    let mut c = controller();
    let mut s = standing();
    c.tick(Ok(&s), 0.0, &STAND);
    s.safe_torque_off = true;
    s.radio[8] = -1.0;
    let (_, r) = c.tick(Ok(&s), DT, &STAND);
    assert_eq!((r.mode, r.damping_reason), (Mode::Damping, DampingReason::SafeTorqueOff));

    let mut c = controller();
    let mut s = standing();
    for k in 0..20 {
        c.tick(Ok(&s), k as f64 * DT, &STAND);
    }
    let a: f64 = 1.0; // pelvis rolled 1 rad
    s.quat = [(a / 2.0).cos(), (a / 2.0).sin(), 0.0, 0.0];
    let (_, r) = c.tick(Ok(&s), 0.02, &STAND);
    let (_, r2) = c.tick(Ok(&s), 0.0205, &STAND);
    assert!(r.fell && r2.mode == Mode::Damping, "{:?} {:?}", r.mode, r2.mode);
    assert_eq!(r2.damping_reason, DampingReason::Fall);
    assert_eq!(r2.events.fall, 1);
}

#[test]
fn radio_channels_at_zero_do_not_override_and_the_mode_switch_does() {
    let mut c = controller();
    let mut s = standing();
    for k in 0..10 {
        let (_, r) = c.tick(Ok(&s), k as f64 * DT, &STAND);
        assert_eq!(r.requested, Mode::Stand);
    }
    s.radio[6] = -1.0;
    let (_, r) = c.tick(Ok(&s), 0.01, &STAND);
    assert_eq!((r.requested, r.mode), (Mode::Damping, Mode::Damping));
}

/// A small deterministic generator (xorshift).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pick(&mut self, lo: f64, hi: f64) -> f64 {
        let u = self.next();
        if u < 0.01 {
            f64::NAN
        } else if u < 0.02 {
            f64::INFINITY
        } else {
            lo + (hi - lo) * self.next()
        }
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn random_inputs_never_panic_nor_exceed_the_torque_envelope() {
    let mut c = controller();
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let base = standing();
    let modes = [Mode::Damping, Mode::Stand, Mode::March, Mode::Walk];
    for k in 0..4000 {
        let mut s = base;
        let amp = if k % 500 < 250 { 0.02 } else { 2.0 };
        for leg in 0..2 {
            for j in 0..7 {
                s.q[leg][j] += amp * (rng.pick(-1.0, 1.0));
                s.qd[leg][j] = 20.0 * amp * rng.pick(-1.0, 1.0);
            }
        }
        for g in &mut s.gyro {
            *g = amp * rng.pick(-5.0, 5.0);
        }
        for (a, b) in s.accel.iter_mut().zip([0.0, 0.0, 9.81]) {
            *a = b + amp * rng.pick(-20.0, 20.0);
        }
        for x in &mut s.quat[1..] {
            *x += 0.1 * amp * rng.pick(-1.0, 1.0);
        }
        s.radio[k % 16] = rng.pick(-1.2, 1.2);
        let cmd = UserCommand { mode: modes[(k / 700) % 4], velocity: [rng.pick(-1.0, 2.0), rng.pick(-0.5, 0.5)] };
        let input = if rng.next() < 0.05 { Err(Fault::NanField("x")) } else { Ok(&s) };
        let (out, r) = if k % 997 == 0 { c.silence(k as f64 * DT) } else { c.tick(input, k as f64 * DT, &cmd) };
        for (m, tau) in out.torque.iter().enumerate() {
            assert!(tau.is_finite(), "tick {k}: torque {m} not finite");
            let w = c.motor_velocities()[m];
            assert!(tau.abs() <= speed_limit(m, w) + 1e-9, "tick {k}: motor {m} torque {tau} beyond the envelope at {w} rad/s");
        }
        assert_eq!(r.tau, out.torque);
    }
}

#[test]
fn config_fields_set_by_name() {
    let mut cfg = Config::default();
    assert!(Config::FIELDS.iter().any(|(n, k)| *n == "stand.kp" && *k == 5));
    cfg.set("stand.kp", &[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
    assert_eq!(cfg.stand_kp, [1.0, 2.0, 3.0, 4.0, 5.0]);
    cfg.set("supervisor.blend_s", &[0.03]).unwrap();
    assert_eq!(cfg.blend_s, 0.03);
    assert!(cfg.set("stand.kp", &[1.0]).is_err());
    assert!(cfg.set("stand.nope", &[1.0]).is_err());
    assert!(cfg.set("supervisor.blend_s", &[f64::NAN]).is_err());
}

/// The radio's overrides (runtime/supervisor.rs module doc): channels 0/1 scale the speed limits,
/// channel 6 picks damping (< -0.5) or, above 0.5, stand / walk (channel 7 > 0.5) / march
/// (channel 7 < -0.5); a channel inside the deadband (or NaN) overrides nothing.
#[test]
fn radio_overrides_mode_and_speed_outside_the_deadband() {
    use mtc::supervisor::{radio_override, RADIO_GAIT, RADIO_MODE, RADIO_VX, RADIO_VY};
    let mut cfg = Config::default();
    cfg.set("radio.velocity_max", &[2.0, 0.3]).unwrap(); // no factor of 1: a product shows
    let cmd = UserCommand { mode: Mode::Stand, velocity: [0.2, -0.1] };
    let with = |ch: &[(usize, f64)]| {
        let mut s = RobotState::default();
        for &(k, v) in ch {
            s.radio[k] = v;
        }
        radio_override(&cmd, &s, &cfg)
    };
    assert_eq!(with(&[]), cmd, "all channels 0: the command as given");
    let small = 0.5 * cfg.radio_deadband;
    assert_eq!(with(&[(RADIO_VX, small), (RADIO_VY, -small), (RADIO_MODE, -small)]), cmd, "inside the deadband");
    assert_eq!(with(&[(RADIO_VX, f64::NAN), (RADIO_MODE, f64::NAN)]), cmd, "NaN reads 0");
    let v = with(&[(RADIO_VX, 0.5), (RADIO_VY, -0.25)]).velocity;
    assert!((v[0] - 0.5 * cfg.radio_velocity_max[0]).abs() < 1e-12 && (v[1] + 0.25 * cfg.radio_velocity_max[1]).abs() < 1e-12, "{v:?}");
    let mode = |m: f64, g: f64| with(&[(RADIO_MODE, m), (RADIO_GAIT, g)]).mode;
    assert_eq!(mode(-0.8, 0.0), Mode::Damping);
    assert_eq!(mode(-0.3, 0.0), Mode::Stand, "between -0.5 and 0.5: the command's mode");
    assert_eq!(mode(-0.5, 0.0), Mode::Stand, "exactly -0.5 is not below it");
    assert_eq!(mode(0.5, 0.9), Mode::Stand, "exactly 0.5 is not above it");
    assert_eq!(mode(0.8, 0.0), Mode::Stand);
    assert_eq!(mode(0.8, 0.9), Mode::Walk);
    assert_eq!(mode(0.8, 0.5), Mode::Stand, "gait exactly 0.5: stand");
    assert_eq!(mode(0.8, -0.9), Mode::March);
    assert_eq!(mode(0.8, -0.5), Mode::Stand, "gait exactly -0.5: stand");
    let walk = UserCommand { mode: Mode::Walk, velocity: [0.0; 2] };
    let mut s = RobotState::default();
    s.radio[RADIO_MODE] = 0.8;
    assert_eq!(radio_override(&walk, &s, &cfg).mode, Mode::Stand, "mode switch up, gait centred: stand over the command's walk");
}

/// A good packet ends a streak of bad ones: the limit counts bad packets in a row.
#[test]
fn a_good_packet_resets_the_bad_streak() {
    use mtc::supervisor::Supervisor;
    let cfg = Config::default();
    let mut sup = Supervisor::default();
    assert!(cfg.bad_input_limit >= 2.0);
    for _ in 0..(cfg.bad_input_limit as u32 - 1) {
        assert!(!sup.bad(&cfg));
    }
    sup.good();
    assert_eq!(sup.bad_streak, 0);
    assert!(!sup.bad(&cfg), "one bad packet after a good one does not latch");
    assert_eq!(sup.latch, DampingReason::None);
}

// ---------------------------------------------------------------- mode logic, damping, blend
// (the controller's module doc: damping, stand before march/walk, the 20 ms blend, the limits)

const WALK: UserCommand = UserCommand { mode: Mode::Walk, velocity: [0.05, -0.03] };

/// The standing state with the ten motors moving at `rate(k)` rad/s (protocol order) since t = 0.
fn moving(t: f64, rate: impl Fn(usize) -> f64) -> RobotState {
    let mut s = standing();
    for k in 0..10 {
        let (leg, j) = (k / 5, Controller::motor_joint(k));
        s.q[leg][j] += rate(k) * t;
    }
    s.toe_joint_encoder = [s.q[0][6], s.q[1][6]];
    s
}

#[test]
fn debug_names_the_terrain_and_the_mode() {
    let text = format!("{:?}", controller());
    assert!(text.starts_with("Controller") && text.contains(terrain().name) && text.contains("Damping"), "{text}");
}

#[test]
#[allow(clippy::needless_range_loop)]
fn damping_torque_opposes_the_motor_velocity_and_the_stand_entry_starts_from_it() {
    let mut c = controller();
    let cfg = *c.config();
    let rate = |k: usize| 0.4 * (k as f64 - 4.5) / 4.5;
    let damp = UserCommand::default();
    let mut last = [0.0; 10];
    for n in 0..100 {
        let t = n as f64 * DT;
        let (cmd, r) = c.tick(Ok(&moving(t, rate)), t, &damp);
        assert_eq!(r.mode, Mode::Damping);
        last = cmd.torque;
    }
    for k in 0..10 {
        // the 2-tick encoder difference of a ramp is its rate (the low-pass settled)
        assert!((c.motor_velocities()[k] - rate(k)).abs() < 1e-6, "motor {k}: {} vs {}", c.motor_velocities()[k], rate(k));
        let want = -cfg.damping_kd[k % 5] * rate(k);
        assert!((last[k] - want).abs() < 1e-5 && want != 0.0, "motor {k}: damping {} vs {want}", last[k]);
    }
    // the first stand tick is the blend's start: exactly the last damping torque
    let t = 100.0 * DT;
    let (cmd, r) = c.tick(Ok(&moving(t, rate)), t, &STAND);
    assert_eq!(r.mode, Mode::Stand);
    assert_eq!(cmd.torque, last);
}

#[test]
fn saturated_torques_are_counted() {
    // a 0.01 rad posture error asks for 1000 N m
    let cfg = Config { stand_kp: [1e5; 5], stand_ramp_s: 0.01, ..Config::default() };
    let mut c = Controller::new(terrain(), cfg).unwrap();
    let mut s = standing();
    s.q[0][3] += 0.01;
    let mut r = c.tick(Ok(&s), 0.0, &STAND).1;
    assert_eq!(r.events.torque_limited, 0, "damping at zero speed");
    for n in 1..400 {
        r = c.tick(Ok(&s), n as f64 * DT, &STAND).1;
    }
    assert!(r.events.torque_limited > 0);
    assert!(r.tau[3].abs() <= speed_limit(3, 0.0) + 1e-9);
}

#[test]
fn a_low_pelvis_is_a_fall() {
    let cfg = Config { fall_height_m: 2.0, ..Config::default() }; // the standing pelvis (about 0.9 m) is below it
    let mut c = Controller::new(terrain(), cfg).unwrap();
    let s = standing();
    let (_, r) = c.tick(Ok(&s), 0.0, &STAND);
    assert!(!r.fell && r.estimate.pelvis_pos[2] < 2.0);
    c.tick(Ok(&s), DT, &STAND);
    let (_, r) = c.tick(Ok(&s), 2.0 * DT, &STAND);
    assert!(r.fell && r.mode == Mode::Damping && r.damping_reason == DampingReason::Fall, "{r:?}");
    // at the default 0.55 m the same robot stands
    let mut c = controller();
    for n in 0..3 {
        let (_, r) = c.tick(Ok(&s), n as f64 * DT, &STAND);
        assert!(!r.fell && r.mode == Mode::Stand);
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn walk_starts_from_stand_after_its_ramp_with_an_acceleration_limited_velocity() {
    let mut c = controller();
    let cfg = *c.config();
    let s = standing();
    let mut v = [0.0f64; 2];
    let ramp_ticks = (cfg.stand_ramp_s / DT) as usize;
    for n in 0..ramp_ticks + 400 {
        let t = n as f64 * DT;
        let (_, r) = c.tick(Ok(&s), t, &WALK);
        let want = if n < ramp_ticks { Mode::Stand } else { Mode::Walk };
        if n < ramp_ticks - 1 || n > ramp_ticks + 1 {
            assert_eq!(r.mode, want, "tick {n} (t = {t})");
        }
        // v += clamp(v_cmd - v, ±a dt), dt since the last tick (0 on the first)
        let dt = if n == 0 { 0.0 } else { DT };
        for i in 0..2 {
            v[i] += (WALK.velocity[i] - v[i]).clamp(-cfg.walk_accel_limit[i] * dt, cfg.walk_accel_limit[i] * dt);
            assert!((r.velocity[i] - v[i]).abs() < 1e-12, "tick {n}: velocity {:?} vs {v:?}", r.velocity);
        }
    }
    for i in 0..2 {
        assert!((c.report().velocity[i] - WALK.velocity[i]).abs() < 1e-15);
    }
}

// ---------------------------------------------------------------- stand: statics and balance

/// The model evaluated at the standing state's joints, pelvis 0.98 m up, pitched 0.0425.
fn standing_dynamics() -> Box<Dynamics> {
    let s = standing();
    let mut q = VecQ::zeros();
    q[2] = 0.98;
    q[4] = 0.0425;
    for leg in 0..2 {
        for j in 0..7 {
            q[6 + 7 * leg + j] = s.q[leg][j];
        }
    }
    let mut d = Box::<Dynamics>::default();
    model::evaluate(&mut Workspace::new(), &q, &VecQ::zeros(), &mut d).unwrap();
    d
}

/// `x = W Aᵀ (A W Aᵀ)⁻¹ (bias + [f; 0])`, `A = [B, J_cLᵀ, J_cRᵀ, J_sᵀ]`, W = 1 on the torques,
/// 100 on the forces (stand.rs module doc), computed densely here.
fn min_norm_torques(d: &Dynamics, f: &[f64; 6]) -> ([f64; 10], f64) {
    let mut a = DMatrix::<f64>::zeros(20, 24);
    for k in 0..10 {
        a[(model::MOTOR_COORDS[k], k)] = 1.0;
    }
    for i in 0..20 {
        for r in 0..5 {
            a[(i, 10 + r)] = d.contact[0].j[(r, i)];
            a[(i, 15 + r)] = d.contact[1].j[(r, i)];
        }
        for r in 0..4 {
            a[(i, 20 + r)] = d.springs.j[(r, i)];
        }
    }
    let w = DMatrix::from_diagonal(&DVector::from_fn(24, |i, _| if i < 10 { 1.0 } else { 100.0 }));
    let mut rhs = DVector::from_fn(20, |i, _| d.bias[i]);
    for i in 0..6 {
        rhs[i] += f[i];
    }
    let y = (&a * &w * a.transpose()).lu().solve(&rhs).unwrap();
    let x = &w * a.transpose() * y;
    let residual = (&a * &x - &rhs).norm();
    (core::array::from_fn(|k| x[k]), residual)
}

#[test]
#[allow(clippy::needless_range_loop)]
fn gravity_torques_are_the_weighted_minimum_norm_static_solution() {
    let d = standing_dynamics();
    for f in [[0.0; 6], [30.0, -20.0, 50.0, 10.0, -5.0, 2.0]] {
        let u = gravity_torques(&d, &f).unwrap();
        let (want, residual) = min_norm_torques(&d, &f);
        assert!(residual < 1e-6, "the static equations hold: {residual}");
        for k in 0..10 {
            assert!((u[k] - want[k]).abs() < 1e-6 * (1.0 + want[k].abs()), "f {f:?} motor {k}: {} vs {}", u[k], want[k]);
        }
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn stand_torques_are_the_ramped_posture_pd_plus_the_balanced_statics() {
    let d = standing_dynamics();
    let cfg = Config { stand_height_pd: [400.0, 30.0], ..Config::default() }; // every gain not 0 nor 1 (default height gains are 0)
    let mut e = EstimateReport { rpy: [0.02, 0.06, 0.1], ..EstimateReport::default() };
    let mut st = Stand::default();
    let nominal = nominal_motors();
    let entry: [f64; 10] = core::array::from_fn(|k| nominal[k] + 0.02 * (k as f64 - 4.0));
    st.enter(&entry, 1.0, &e);
    e.rpy = [0.03, 0.01, 0.25];
    e.com_rel = [0.04, -0.03, 0.9];
    e.com_vel = [0.2, -0.1, 0.05];
    e.pelvis_pos = [0.0, 0.0, 0.95];
    e.pelvis_vel = [0.0, 0.0, -0.2];
    e.contact_force = [0.0, 1e6]; // the left toe has no CoP window, the right one all of it
    let rates = [0.3, -0.2, 0.1];
    let q_m: [f64; 10] = core::array::from_fn(|k| nominal[k] - 0.01 * k as f64);
    let qd_m: [f64; 10] = core::array::from_fn(|k| 0.1 * (k as f64 - 5.0));
    let ([kx, dx, ky, dy], [kz, dz], [ko, d_o], [kw, dw]) =
        (cfg.stand_com_pd, cfg.stand_height_pd, cfg.stand_orientation_pd, cfg.stand_yaw_pd);
    let f = [
        kx * (cfg.stand_com_offset[0] - e.com_rel[0]) - dx * e.com_vel[0],
        ky * (cfg.stand_com_offset[1] - e.com_rel[1]) - dy * e.com_vel[1],
        kz * (cfg.stand_height - e.pelvis_pos[2]) - dz * e.pelvis_vel[2],
        -ko * e.rpy[0] - d_o * rates[0],
        ko * (cfg.stand_pitch - e.rpy[1]) - d_o * rates[1],
        kw * (0.1 - e.rpy[2]) - dw * rates[2],
    ];
    // half way through the ramp (smoothstep(1/2) = 1/2) and after it
    for (t, a) in [(1.0 + 0.5 * cfg.stand_ramp_s, 0.5), (1.0 + 2.0 * cfg.stand_ramp_s, 1.0)] {
        let tau = st.torques(&cfg, &d, &e, rates, &q_m, &qd_m, t);
        let (g, _) = min_norm_torques(&d, &f.map(|x| a * x));
        for k in 0..10 {
            assert!((st.gravity()[k] - g[k]).abs() < 1e-6 * (1.0 + g[k].abs()), "t {t} gravity {k}: {} vs {}", st.gravity()[k], g[k]);
            let target = entry[k] + a * (nominal[k] - entry[k]);
            let want = if k == 4 { 0.0 } else { cfg.stand_kp[k % 5] * (target - q_m[k]) - cfg.stand_kd[k % 5] * qd_m[k] + g[k] };
            assert!((tau[k] - want).abs() < 1e-6 * (1.0 + want.abs()), "t {t} motor {k}: {} vs {want}", tau[k]);
        }
    }
    // a light right foot: its toe torque within the CoP window |τ| <= c F_z (|toe - heel| / 2 + r)
    e.contact_force = [0.0, 2.0];
    let t = 1.0 + 2.0 * cfg.stand_ramp_s;
    let tau = st.torques(&cfg, &d, &e, rates, &q_m, &qd_m, t);
    let (g, _) = min_norm_torques(&d, &f);
    let free = cfg.stand_kp[4] * (nominal[9] - q_m[9]) - cfg.stand_kd[4] * qd_m[9] + g[9];
    let half = 0.5 * (d.feet.toe_right - d.feet.heel_right).norm() + FOOT_RADIUS;
    let lim = cfg.stand_cop_margin * 2.0 * half;
    assert!(free.abs() > lim, "the window binds: {free} vs {lim}");
    assert!((tau[9] - free.clamp(-lim, lim)).abs() < 1e-9, "right toe {} vs ±{lim}", tau[9]);
}

#[test]
fn mode_names_and_event_names_round_trip() {
    for m in Mode::ALL {
        assert_eq!(Mode::from_name(m.name()), Some(m));
    }
    assert_eq!(Mode::from_name("run"), None);
    let ev = Events {
        silence: 1,
        held: 2,
        bad_input_damping: 3,
        fall: 4,
        safe_torque_off: 5,
        mpc_fallback: 6,
        footplace_held: 7,
        torque_limited: 8,
        impacts: 9,
        impact_timeouts: 10,
        joint_guard: 11,
    };
    let names = [
        "silence",
        "held",
        "bad_input_damping",
        "fall",
        "safe_torque_off",
        "mpc_fallback",
        "footplace_held",
        "torque_limited",
        "impacts",
        "impact_timeouts",
        "joint_guard",
    ];
    for (k, (n, v)) in ev.named().into_iter().enumerate() {
        assert_eq!((n, v), (names[k], k as u32 + 1));
    }
}

/// Ticks a controller on the standing state with `cmd` from t = 0 for `n` ticks; the last report.
fn run(cmd: &UserCommand, n: usize) -> (Controller, mtc::controller::Report) {
    let mut c = controller();
    let s = standing();
    let mut r = c.tick(Ok(&s), 0.0, cmd).1;
    for k in 1..n {
        r = c.tick(Ok(&s), k as f64 * DT, cmd).1;
    }
    (c, r)
}

#[test]
#[allow(clippy::needless_range_loop)]
fn the_walk_velocity_reaches_the_gait_references() {
    // stand ramp 1 s, weight shift 1.5 s, then 0.3 s of stepping
    let n = 5600;
    let (_, r0) = run(&UserCommand { mode: Mode::Walk, velocity: [0.0, 0.0] }, n);
    let (_, r1) = run(&UserCommand { mode: Mode::Walk, velocity: [0.3, 0.0] }, n);
    assert_eq!((r0.mode, r1.mode), (Mode::Walk, Mode::Walk));
    assert!(r0.s > 0.0 && r1.s > 0.0, "stepping: {} {}", r0.s, r1.s);
    let diff: f64 = r0.y_d.iter().zip(&r1.y_d).map(|(a, b)| (a - b).abs()).sum();
    assert!(diff > 1e-3, "the references at 0.3 m/s equal those at 0: {:?} vs {:?}", r1.y_d, r0.y_d);
}

#[test]
#[allow(clippy::needless_range_loop)]
fn entering_walk_from_stand_restarts_the_stand_ramp() {
    // 30 ms after entering walk (the blend is over) the weight shift runs the stand controller
    // from a fresh ramp: the same torques as 30 ms after entering stand from damping (the
    // balance wrench ramped in from 0 in both; the shift's CoM target has barely moved)
    let ramp = (Config::default().stand_ramp_s / DT) as usize;
    let (c, r) = run(&UserCommand { mode: Mode::Walk, velocity: [0.0, 0.0] }, ramp + 62);
    assert_eq!(r.mode, Mode::Walk);
    let (_, fresh) = run(&STAND, 61);
    assert_eq!(fresh.mode, Mode::Stand);
    let _ = c;
    for k in 0..10 {
        assert!((r.tau[k] - fresh.tau[k]).abs() < 0.05, "motor {k}: {} vs {}", r.tau[k], fresh.tau[k]);
    }
}
