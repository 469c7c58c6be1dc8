//! The real-time rule "a tick allocates nothing", counted: a counting global allocator (per
//! thread, so parallel tests do not disturb each other) around every tick-time entry point of
//! the core, after set-up: model evaluation, the MPC (stage data, cold, warm and budget-limited
//! solves, a new velocity command), foot placement (placer, lut, new command), the gait table
//! (evaluation, new command), the UDP codec (decode, encode) and the link (send, receive over
//! real loopback), the torque envelope and the fault counters. Each entry point also runs on bad
//! input (NaN), whose path must not allocate either.
use mtc::cassie_udp::{self as udp, CassieOut, Command, Header};
use mtc::foot_placement::{lut, Placer, Query};
use mtc::gait_table::GaitTable;
use mtc::impact::ImpactMap;
use mtc::link::Link;
use mtc::model::{self, Dynamics, VecQ, Workspace};
use mtc::mpc::Mpc;
use mtc::{Fault, Stance};
use std::hint::black_box;
use std::net::UdpSocket;
use std::time::Duration;

#[path = "common/counting.rs"]
mod counting;
use counting::allocs_of;
#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

/// The counter itself works (a check that can fail).
#[test]
fn the_counter_counts() {
    assert!(allocs_of(|| drop(black_box(vec![1u8; 64]))) >= 1);
    assert_eq!(
        allocs_of(|| {
            black_box([1u8; 64]);
        }),
        0
    );
}

fn terrain() -> &'static mtc::terrain::Terrain {
    mtc::terrain::TERRAINS.first().copied().expect("no terrain compiled in (run `mtc gen`)")
}

/// A configuration with the springs and four-bars consistent (the model's nominal stand, in
/// model coordinates).
fn stand_q() -> VecQ {
    let mut q = VecQ::zeros();
    q[2] = 1.0;
    for leg in 0..2 {
        for j in 0..7 {
            q[6 + 7 * leg + j] = udp::to_model(leg, j, mtc::robot::STAND_WIRE[leg][j]);
        }
    }
    q
}

/// A robot packet at the nominal standing pose (wire convention, as the robot sends it).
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
fn model_evaluation_allocates_nothing() {
    let mut ws = Workspace::new();
    let mut out = Box::new(Dynamics::default());
    let (q, qd) = (stand_q(), VecQ::from_element(0.1));
    model::evaluate(&mut ws, &q, &qd, &mut out).expect("the standing pose evaluates");
    let mut bad = q;
    bad[9] = f64::NAN;
    let n = allocs_of(|| {
        for _ in 0..50 {
            black_box(model::evaluate(&mut ws, &q, &qd, &mut out)).unwrap();
        }
        assert_eq!(model::evaluate(&mut ws, &bad, &qd, &mut out), Err(Fault::ModelInput));
    });
    assert_eq!(n, 0, "model::evaluate allocated");
}

#[test]
fn mpc_allocates_nothing() {
    let mut mpc = Box::new(Mpc::new(terrain()).unwrap());
    let c = *mpc.consts();
    let cases: Vec<_> = (0..40)
        .map(|i| {
            let f = i as f64 / 40.0;
            mpc.params(
                c.nominal.plus.theta_c + 0.1 * (f - 0.5),
                c.nominal.plus.l + 20.0 * (f - 0.5),
                f * c.t_step,
                ImpactMap::Linearized,
                None,
            )
        })
        .collect();
    let mut bad = cases[0];
    bad.l = f64::NAN;
    let v = terrain().representative_velocity();
    let n = allocs_of(|| {
        for p in &cases {
            black_box(mpc.solve(p));
            black_box(mpc.solve_warm(p, 6));
            black_box(mpc.solve_with(p, false, 1));
            black_box(mpc.eval_data(p)).unwrap();
            black_box(mpc.solve_data());
        }
        let p = mpc.params(0.0, 10.0, 0.2, ImpactMap::ReducedOrder, Some([0.01, 12.0]));
        black_box(mpc.solve(&p));
        assert_eq!(mpc.solve(&bad), mtc::mpc::Status::Failed(Fault::MpcBadInput));
        mpc.set_velocity([v[0] + 0.05, v[1]]).unwrap();
        assert_eq!(mpc.set_velocity([f64::NAN, 0.0]), Err(Fault::MpcBadInput));
    });
    assert_eq!(n, 0, "the MPC allocated");
}

#[test]
fn foot_placement_allocates_nothing() {
    let t = terrain();
    let mut p = Placer::new(t).unwrap();
    let table = lut::Lut::of(&t.gaits[0].footplace).unwrap();
    let qs: Vec<Query> = (0..100)
        .map(|i| Query {
            stance: if i % 2 == 0 { Stance::Right } else { Stance::Left },
            y: 0.1,
            ydot: -0.2,
            time_left: 0.003 * i as f64,
            vy: 0.1,
        })
        .collect();
    let bad = Query { y: f64::NAN, ..qs[0] };
    let n = allocs_of(|| {
        for q in &qs {
            black_box(p.step(q));
            black_box(p.place(q)).unwrap();
            black_box(lut::lut(&table, q)).unwrap();
        }
        assert!(matches!(p.step(&bad).1, mtc::foot_placement::Status::Held(_)));
        p.set_velocity([0.45, 0.0]).unwrap();
        assert!(p.set_velocity([0.0, f64::INFINITY]).is_err());
    });
    assert_eq!(n, 0, "foot placement allocated");
}

#[test]
fn gait_table_allocates_nothing() {
    let mut g = GaitTable::new(terrain()).unwrap();
    let n = allocs_of(|| {
        for i in 0..=100 {
            let s = i as f64 / 100.0;
            black_box(g.eval(Stance::Right, s)).unwrap();
            black_box(g.eval(Stance::Left, s)).unwrap();
        }
        assert_eq!(g.eval(Stance::Left, f64::NAN), Err(Fault::GaitInput));
        g.set_velocity([0.42, 0.1]).unwrap();
        assert_eq!(g.set_velocity([f64::NAN, 0.0]), Err(Fault::GaitInput));
    });
    assert_eq!(n, 0, "the gait table allocated");
}

#[test]
fn codec_and_envelope_allocate_nothing() {
    let o = standing_packet();
    let mut d = [0u8; udp::OUT_DATAGRAM_LEN];
    udp::pack_out_datagram(Header { seq: 3, ack: 1 }, &o, &mut d);
    let mut nan = d;
    nan[2 + udp::OUT_LEFT_LEG + udp::KNEE * udp::DRIVE_LEN + udp::DRIVE_POSITION..][..4].copy_from_slice(&f32::NAN.to_le_bytes());
    let mut tx = [0u8; udp::USER_IN_DATAGRAM_LEN];
    let cmd = Command { torque: [1.0; 10], telemetry: [0; 9] };
    let bad = Command { torque: [f64::NAN; 10], telemetry: [0; 9] };
    let mut faults = mtc::fault::FaultCounters::default();
    let n = allocs_of(|| {
        for _ in 0..100 {
            black_box(udp::decode(black_box(&d))).unwrap();
            black_box(udp::encode(&cmd, Header::default(), &mut tx)).unwrap();
        }
        let e = udp::decode(&nan).unwrap_err();
        assert_eq!(e, Fault::NanField("left.knee"));
        faults.count(e);
        assert_eq!(udp::decode(&d[..100]), Err(Fault::BadPacketSize { expected: udp::OUT_DATAGRAM_LEN, got: 100 }));
        assert!(udp::encode(&bad, Header::default(), &mut tx).is_err());
        for k in 0..10 {
            black_box(mtc::robot::clamp_torque(k, 500.0, 3.0 * k as f64));
        }
        black_box(udp::decode(&d).unwrap().check()).unwrap();
    });
    assert_eq!(n, 0, "the codec allocated");
    assert_eq!(faults.of(Fault::NanField("")), 1);
}

#[test]
fn link_send_and_receive_allocate_nothing() {
    let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
    robot.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    let mut link = Link::connect("127.0.0.1:0", robot.local_addr().unwrap(), Duration::from_millis(50)).unwrap();
    let ctrl = link.local_addr().unwrap();
    let o = standing_packet();
    let mut out = [0u8; udp::OUT_DATAGRAM_LEN];
    let mut rx = [0u8; 128];
    let cmd = Command::default();
    // one round trip as set-up (first use of the sockets)
    link.send(&cmd).unwrap();
    robot.recv_from(&mut rx).unwrap();
    udp::pack_out_datagram(Header { seq: 0, ack: 0 }, &o, &mut out);
    robot.send_to(&out, ctrl).unwrap();
    link.receive(Duration::from_secs(2)).unwrap();
    let mut n = 0;
    for k in 1..30u8 {
        n += allocs_of(|| {
            link.send(&cmd).unwrap();
        });
        let (_, from) = robot.recv_from(&mut rx).unwrap();
        assert_eq!(from, ctrl);
        udp::pack_out_datagram(Header { seq: k, ack: k }, &o, &mut out);
        robot.send_to(&out, ctrl).unwrap();
        n += allocs_of(|| {
            let s = link.receive(Duration::from_secs(2)).unwrap();
            assert_eq!(s.header.seq, k);
        });
    }
    // nothing arrives: a timeout, counted, no allocation either
    n += allocs_of(|| assert_eq!(link.receive(Duration::from_millis(2)), Err(Fault::Timeout)));
    assert_eq!(n, 0, "the link allocated");
    assert_eq!(link.stats().received, 30);
    assert_eq!(link.stats().faults.of(Fault::Timeout), 1);
}

#[test]
fn controller_tick_allocates_nothing() {
    use mtc::controller::{Config, Controller, Mode, UserCommand};
    let mut c = Controller::new(terrain(), Config::default()).unwrap();
    let good = udp::decode(&{
        let mut d = [0u8; udp::OUT_DATAGRAM_LEN];
        udp::pack_out_datagram(Header::default(), &standing_packet(), &mut d);
        d
    })
    .unwrap();
    let stand = UserCommand { mode: Mode::Stand, velocity: [0.0; 2] };
    let walk = UserCommand { mode: Mode::Walk, velocity: [0.5, 0.0] };
    c.tick(Ok(&good), 0.0, &stand);
    let n = allocs_of(|| {
        for k in 1..400 {
            let t = k as f64 * 0.0005;
            let cmd = if k < 200 { stand } else { walk };
            black_box(c.tick(Ok(&good), t, &cmd));
        }
        black_box(c.tick(Err(Fault::NanField("x")), 0.3, &stand));
        black_box(c.silence(0.31));
        black_box(c.tick(Ok(&good), 0.32, &UserCommand::default()));
    });
    assert_eq!(n, 0, "Controller::tick allocated");
}
