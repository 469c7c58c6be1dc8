//! The real-time rule "a tick allocates nothing" for the whole controller
//! (`mtc::controller::Controller`): a counting global allocator (per thread) around every tick
//! from the first one after `Controller::new`: standing on good packets, every mode asked for
//! (stand, march, walk at a few speeds, damping), NaN inputs (held, then damping), out-of-range
//! states, silence, safe torque off; with the stance-ankle MPC off and on (`walk.mpc`). (tests/alloc.rs
//! counts the core's other entry points.)
use mtc::cassie_udp::{self as udp, CassieOut, Header};
use mtc::controller::{Config, Controller, Mode, UserCommand};
use mtc::Fault;
use std::hint::black_box;

#[path = "common/counting.rs"]
mod counting;
use counting::allocs_of;
#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

#[test]
fn the_counter_counts() {
    assert!(allocs_of(|| drop(black_box(vec![1u8; 64]))) >= 1);
}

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

#[test]
fn every_tick_allocates_nothing() {
    for mpc in [0.0, 1.0] {
        ticks_allocate_nothing(Config { walk_mpc: mpc, ..Config::default() });
    }
}

fn ticks_allocate_nothing(cfg: Config) {
    let terrain = mtc::terrain::find("flat").ok().or_else(|| mtc::terrain::TERRAINS.first().copied()).expect("a terrain");
    let mut ctrl = Box::new(Controller::new(terrain, cfg).expect("controller"));
    let mut o = standing_packet();
    let mut d = [0u8; udp::OUT_DATAGRAM_LEN];
    // (mode, velocity, ticks): stand past its 1 s ramp, march past the 1.5 s weight shift into
    // single support (where the MPC runs)
    let plan: [(Mode, [f64; 2], u32); 7] = [
        (Mode::Stand, [0.0, 0.0], 2200),
        (Mode::March, [0.0, 0.0], 4000),
        (Mode::Walk, [0.5, 0.0], 800),
        (Mode::Walk, [1.0, 0.2], 800),
        (Mode::Walk, [-0.3, -0.2], 800),
        (Mode::Stand, [0.0, 0.0], 800),
        (Mode::Damping, [0.0, 0.0], 800),
    ];
    let mut t = 0.0;
    let mut ticks = 0usize;
    let mut mpc_ran = 0usize;
    let n = allocs_of(|| {
        // first without faults (they latch damping: the robot would never step), then with
        for (p, &(mode, velocity, n)) in plan.iter().chain(&plan).enumerate() {
            let faults = p >= plan.len();
            let cmd = UserCommand { mode, velocity };
            for k in 0..n {
                t += 0.0005;
                // a little motion so the estimator and the gait see changing inputs
                let wob = 0.01 * (f64::from(k) * 0.01).sin();
                o.left_leg.drives[udp::KNEE].position = (mtc::robot::STAND_WIRE[0][3] + wob) as f32;
                o.vector_nav.angular_velocity = [wob as f32, 0.0, 0.0];
                o.radio.channel[udp::RADIO_STO_CHANNEL] = if p % plan.len() == 5 && k > 700 { -1.0 } else { 1.0 };
                udp::pack_out_datagram(Header { seq: k as u8, ack: k as u8 }, &o, &mut d);
                let input = udp::decode(&d);
                let (_, r) = black_box(ctrl.tick(input.as_ref().map_err(|e| *e), t, &cmd));
                mpc_ran += usize::from(matches!(r.mpc_status, 1 | 2));
                ticks += 1;
                if faults && k % 97 == 0 {
                    // a NaN packet, three in a row, an out-of-range state, silence
                    black_box(ctrl.tick(Err(Fault::NanField("left.knee")), t, &cmd));
                    if k % 3 == 0 {
                        for _ in 0..3 {
                            black_box(ctrl.tick(Err(Fault::NanField("left.knee")), t, &cmd));
                        }
                    }
                    let mut bad = input.unwrap_or_default();
                    bad.q[0][3] = 10.0;
                    black_box(ctrl.tick(Ok(&bad), t, &cmd));
                    black_box(ctrl.silence(t));
                    ticks += 6;
                }
            }
        }
    });
    assert!(ticks > 5000);
    assert_eq!(n, 0, "{n} allocations over {ticks} ticks (walk.mpc {})", cfg.walk_mpc);
    // with the MPC on, it really ran (single support), else never
    assert_eq!(mpc_ran > 500, cfg.walk_mpc > 0.5, "MPC solves: {mpc_ran}");
}
