//! The controller's tick (`mtc::controller`) on hand-made robot states: start-up damping, the
//! stand torques' physics, the supervisor's fault rules (bad input held, three in a row →
//! damping, silence, safe torque off, fall, radio), and a property test: random (also NaN and
//! out-of-range) inputs never panic the tick and never exceed the torque-speed envelope.
use mtc::controller::{Config, Controller, DampingReason, Mode, UserCommand};
use mtc::robot::speed_limit;
use mtc::robot_state::RobotState;
use mtc::Fault;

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
