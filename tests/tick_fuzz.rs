//! Property test of the tick (`mtc::controller::Controller`): whatever arrives in the packets
//! (random bytes, random sizes, valid packets with random fields overwritten by any float incl.
//! NaN/inf/huge/subnormal, random decoded states) and whatever the user commands (any mode, any
//! velocity), the tick never panics, every torque it returns is finite, within the motor's
//! static limit and within the torque-speed envelope (`mtc::robot::speed_limit`) at the
//! controller's own motor speeds. A deterministic PRNG (xorshift64*) makes every case
//! reproducible: a failure prints the case number and seed.
use mtc::cassie_udp::{self as udp, CassieOut, Header};
use mtc::controller::{Config, Controller, Mode, UserCommand};
use mtc::robot::{speed_limit, NUM_MOTORS, TORQUE_LIMIT};
use mtc::robot_state::RobotState;
use mtc::Fault;

/// xorshift64* (Vigna 2016): small, deterministic, good enough to spread cases.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Any float: NaN, +-inf, huge, subnormal, zero, or a plausible number.
    fn any_f64(&mut self) -> f64 {
        match self.below(10) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => f64::from_bits(self.next()),
            4 => 1e300 * (self.unit() - 0.5),
            5 => f64::MIN_POSITIVE * self.unit(),
            6 => 0.0,
            _ => 20.0 * (self.unit() - 0.5),
        }
    }
    fn any_f32(&mut self) -> f32 {
        match self.below(6) {
            0 => f32::from_bits(self.next() as u32),
            _ => self.any_f64() as f32,
        }
    }
}

fn terrain() -> &'static mtc::terrain::Terrain {
    mtc::terrain::find("flat").ok().or_else(|| mtc::terrain::TERRAINS.first().copied()).expect("no terrain compiled in")
}

/// The robot standing at the nominal pose (wire convention, as the robot sends it).
fn standing_packet() -> CassieOut {
    let mut o = CassieOut::default();
    o.vector_nav.orientation = [1.0, 0.0, 0.0, 0.0];
    o.vector_nav.linear_acceleration = [0.0, 0.0, 9.81];
    o.radio.channel[udp::RADIO_STO_CHANNEL] = 1.0;
    for (leg, l) in [&mut o.left_leg, &mut o.right_leg].into_iter().enumerate() {
        let w = mtc::robot::STAND_WIRE[leg];
        for (m, d) in l.drives.iter_mut().enumerate() {
            d.position = w[udp::MOTOR_JOINT[m]] as f32;
        }
        l.shin_position = w[4] as f32;
        l.tarsus_position = w[5] as f32;
        l.foot_position = w[6] as f32;
    }
    o
}

fn any_mode(r: &mut Rng) -> Mode {
    Mode::ALL[r.below(Mode::ALL.len())]
}

/// Checks one command: finite, static limits, envelope at the controller's motor speeds.
fn check(ctrl: &Controller, tau: &[f64; NUM_MOTORS], case: usize, what: &str) {
    let w = ctrl.motor_velocities();
    for k in 0..NUM_MOTORS {
        let t = tau[k];
        assert!(t.is_finite(), "case {case} ({what}): torque {k} = {t}");
        assert!(t.abs() <= TORQUE_LIMIT[k] + 1e-9, "case {case} ({what}): |torque {k}| = {t} > limit {}", TORQUE_LIMIT[k]);
        let env = speed_limit(k, w[k]);
        assert!(t.abs() <= env + 1e-9, "case {case} ({what}): |torque {k}| = {t} > envelope {env} at {} rad/s", w[k]);
    }
}

/// One controller through `n` ticks of `make(case, rng) -> input`, with random commands.
/// Returns how many ticks computed torques in each mode (damping, stand, march, walk), so a test
/// can check that it reached beyond the safe state.
fn fuzz(seed: u64, n: usize, what: &str, mut make: impl FnMut(&mut Rng) -> Result<RobotState, Fault>) -> [usize; 4] {
    let mut modes = [0usize; 4];
    let mut r = Rng(seed);
    // the stance-ankle MPC on (walk.mpc 1): its path and the toe law's (the fallback) both run
    let mut ctrl = Controller::new(terrain(), Config { walk_mpc: 1.0, ..Config::default() }).expect("controller for the flat terrain");
    let mut cmd = UserCommand { mode: Mode::Stand, velocity: [0.0, 0.0] };
    let mut t = 0.0;
    for case in 0..n {
        if r.below(50) == 0 {
            cmd = UserCommand { mode: any_mode(&mut r), velocity: [4.0 * (r.unit() - 0.5), 2.0 * (r.unit() - 0.5)] };
        }
        t += 0.0005;
        let input = make(&mut r);
        let (c, rep) = if r.below(100) == 0 { ctrl.silence(t) } else { ctrl.tick(input.as_ref().map_err(|e| *e), t, &cmd) };
        check(&ctrl, &c.torque, case, what);
        assert_eq!(c.torque, rep.tau, "case {case} ({what}): the report's torques are not the command's");
        modes[usize::from(rep.mode.index()).min(3)] += 1;
    }
    eprintln!("{what}: ticks per mode (damping, stand, march, walk) {modes:?}");
    modes
}

#[test]
fn random_bytes_never_panic_nor_exceed_limits() {
    let mut buf = vec![0u8; udp::OUT_DATAGRAM_LEN + 64];
    let _ = fuzz(0x9e37_79b9_7f4a_7c15, 4000, "random bytes", |r| {
        let n = if r.below(4) == 0 { r.below(buf.len()) } else { udp::OUT_DATAGRAM_LEN };
        for b in buf.iter_mut().take(n) {
            *b = r.next() as u8;
        }
        udp::decode(&buf[..n])
    });
}

#[test]
fn corrupted_fields_of_a_standing_packet_never_panic_nor_exceed_limits() {
    let base = standing_packet();
    let mut d = [0u8; udp::OUT_DATAGRAM_LEN];
    let mut seq = 0u8;
    let modes = fuzz(12345, 6000, "corrupted standing packet", |r| {
        udp::pack_out_datagram(Header { seq, ack: seq }, &base, &mut d);
        seq = seq.wrapping_add(1);
        // overwrite 1-3 random aligned f32 slots of the payload with any float
        for _ in 0..1 + r.below(3) {
            let off = udp::HEADER_LEN + 4 * r.below((udp::OUT_DATAGRAM_LEN - udp::HEADER_LEN) / 4);
            d[off..off + 4].copy_from_slice(&r.any_f32().to_le_bytes());
        }
        udp::decode(&d)
    });
    assert!(modes[1] + modes[2] + modes[3] > 1000, "the controller hardly left damping: {modes:?}");
}

#[test]
fn random_decoded_states_never_panic_nor_exceed_limits() {
    let good = udp::decode(&{
        let mut d = [0u8; udp::OUT_DATAGRAM_LEN];
        udp::pack_out_datagram(Header::default(), &standing_packet(), &mut d);
        d
    })
    .expect("the standing packet decodes");
    let modes = fuzz(777, 6000, "random decoded state", |r| {
        let mut s = good;
        match r.below(8) {
            // near the stand: small random offsets and rates (the controller acts)
            0..=5 => {
                let big = r.below(4) == 0;
                for leg in 0..2 {
                    for j in 0..7 {
                        s.q[leg][j] += if big { 0.3 } else { 0.05 } * (r.unit() - 0.5);
                        s.qd[leg][j] = if big { 40.0 } else { 4.0 } * (r.unit() - 0.5);
                    }
                }
                for i in 0..3 {
                    s.gyro[i] = if big { 4.0 } else { 0.4 } * (r.unit() - 0.5);
                    s.accel[i] += if big { 4.0 } else { 0.4 } * (r.unit() - 0.5);
                }
            }
            // any value in any field
            _ => {
                let k = r.below(14 + 14 + 3 + 3 + 4 + 16 + 2);
                let v = r.any_f64();
                match k {
                    0..=13 => s.q[k / 7][k % 7] = v,
                    14..=27 => s.qd[(k - 14) / 7][(k - 14) % 7] = v,
                    28..=30 => s.gyro[k - 28] = v,
                    31..=33 => s.accel[k - 31] = v,
                    34..=37 => s.quat[k - 34] = v,
                    38..=53 => s.radio[k - 38] = v,
                    _ => s.toe_joint_encoder[k - 54] = v,
                }
            }
        }
        if r.below(400) == 0 {
            s.safe_torque_off = true;
        }
        Ok(s)
    });
    assert!(modes[1] + modes[2] + modes[3] > 1000, "the controller hardly left damping: {modes:?}");
}

/// The checks can fail: a command over the limit is caught (guards the test itself).
#[test]
#[should_panic(expected = "limit")]
fn the_check_catches_a_torque_over_the_limit() {
    let ctrl = Controller::new(terrain(), Config::default()).unwrap();
    let mut tau = [0.0; NUM_MOTORS];
    tau[3] = TORQUE_LIMIT[3] * 1.5;
    check(&ctrl, &tau, 0, "guard");
}
