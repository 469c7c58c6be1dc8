//! The Cassie UDP link over real loopback: datagrams packed by one socket, unpacked by the other,
//! header bookkeeping on both ends, wrong sizes rejected.
use mtc::cassie_udp::*;
use std::net::UdpSocket;
use std::time::Duration;

fn pair() -> (UdpSocket, UdpSocket) {
    let a = UdpSocket::bind("127.0.0.1:0").unwrap();
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    a.connect(b.local_addr().unwrap()).unwrap();
    b.connect(a.local_addr().unwrap()).unwrap();
    for s in [&a, &b] {
        s.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    }
    (a, b)
}

#[test]
fn out_and_user_in_cross_loopback_unchanged() {
    let (ctrl, robot) = pair();
    let (mut cs, mut rs) = (SeqState::default(), SeqState::default());
    let mut rx = [0u8; 2048];
    for k in 0..300u32 {
        let mut u = CassieUserIn::default();
        for (i, t) in u.torque.iter_mut().enumerate() {
            *t = (k as f32) * 0.5 - i as f32;
        }
        u.telemetry[8] = k as i16;
        let mut d = [0u8; USER_IN_DATAGRAM_LEN];
        pack_user_in_datagram(cs.next_header(), &u, &mut d);
        ctrl.send(&d).unwrap();
        let n = robot.recv(&mut rx).unwrap();
        let (h, got) = unpack_user_in_datagram(&rx[..n]).unwrap();
        assert_eq!(got, u);
        rs.on_receive(h);

        let mut o = CassieOut::default();
        o.left_leg.drives[KNEE].position = -1.2 + k as f32 * 1e-3;
        o.right_leg.drives[FOOT].gear_ratio = 50.0;
        o.vector_nav.orientation = [1.0, 0.0, 0.0, 0.0];
        o.vector_nav.linear_acceleration = [0.0, 0.0, 9.81];
        o.radio.channel[RADIO_STO_CHANNEL] = if k % 2 == 0 { 1.0 } else { -1.0 };
        o.messages[0] = -(k as i16);
        let mut d = [0u8; OUT_DATAGRAM_LEN];
        let hdr = rs.next_header();
        assert_eq!(hdr.ack, (k % 256) as u8); // echoes the controller's sequence number
        pack_out_datagram(hdr, &o, &mut d);
        robot.send(&d).unwrap();
        let n = ctrl.recv(&mut rx).unwrap();
        assert_eq!(n, 699);
        let (h, got) = unpack_out_datagram(&rx[..n]).unwrap();
        assert_eq!(got, o);
        assert_eq!(got.safe_torque_off(), k % 2 == 1);
        cs.on_receive(h);
    }
    assert_eq!((cs.gaps, rs.gaps), (0, 0));
    assert_eq!(cs.next_seq, (300 % 256) as u8);
}

#[test]
fn wrong_sized_datagrams_are_rejected() {
    let (a, b) = pair();
    let mut rx = [0u8; 2048];
    for len in [0usize, 1, 59, 61, 698, 700] {
        a.send(&vec![0u8; len]).unwrap();
        let n = b.recv(&mut rx).unwrap();
        assert_eq!(n, len);
        assert!(unpack_user_in_datagram(&rx[..n]).is_err());
        assert!(unpack_out_datagram(&rx[..n]).is_err());
    }
}

#[test]
fn nan_radio_means_safe_torque_off() {
    let mut o = CassieOut::default();
    o.radio.channel[RADIO_STO_CHANNEL] = f32::NAN;
    assert!(o.safe_torque_off());
    o.radio.channel[RADIO_STO_CHANNEL] = 0.999;
    assert!(o.safe_torque_off());
    o.radio.channel[RADIO_STO_CHANNEL] = 1.0;
    assert!(!o.safe_torque_off());
}

// ---- the conversion to model coordinates (DESIGN.md's facts as literals, independent of the
// generated constants) and the link over real loopback ----

fn standing_out() -> CassieOut {
    // DESIGN.md's nominal standing pose, robot convention: roll, yaw, pitch, knee, shin, tarsus, foot
    let stand = [0.0045f32, 0.0, 0.4973, -1.1997, 0.0, 1.4267, -1.5968];
    let mut o = CassieOut::default();
    o.vector_nav.orientation = [1.0, 0.0, 0.0, 0.0];
    o.radio.channel[RADIO_STO_CHANNEL] = 1.0;
    for (leg, l) in [&mut o.left_leg, &mut o.right_leg].into_iter().enumerate() {
        let roll = if leg == 0 { stand[0] } else { -stand[0] };
        for (m, j) in [0usize, 1, 2, 3, 6].into_iter().enumerate() {
            l.drives[m].position = if j == 0 { roll } else { stand[j] };
            l.drives[m].velocity = 0.5;
        }
        (l.shin_position, l.tarsus_position, l.foot_position) = (stand[4], stand[5], stand[6]);
        l.tarsus_velocity = -0.25;
    }
    o
}

fn datagram(h: Header, o: &CassieOut) -> [u8; OUT_DATAGRAM_LEN] {
    let mut d = [0u8; OUT_DATAGRAM_LEN];
    pack_out_datagram(h, o, &mut d);
    d
}

#[test]
fn decode_converts_the_robots_angles_to_the_models() {
    let s = decode(&datagram(Header { seq: 4, ack: 2 }, &standing_out())).unwrap();
    let (pi4, tarsus_offset) = (std::f64::consts::FRAC_PI_4, 1.0123);
    for leg in 0..2 {
        assert!((s.q[leg][3] - (-1.1997f32 as f64 + pi4)).abs() < 1e-12, "knee_model = knee_robot + pi/4");
        assert!((s.q[leg][5] - (1.4267f32 as f64 - tarsus_offset)).abs() < 1e-12, "tarsus_model = tarsus_robot - 1.0123");
        assert_eq!(s.q[leg][2], 0.4973f32 as f64, "hip pitch equal");
        assert_eq!(s.q[leg][6], -1.5968f32 as f64, "toe equal");
        assert_eq!(s.qd[leg][3], 0.5, "knee velocity equal");
        assert_eq!(s.qd[leg][5], -0.25);
    }
    assert_eq!(s.q[0][0], 0.0045f32 as f64);
    assert_eq!(s.q[1][0], -0.0045f32 as f64);
    assert_eq!(s.qd[0][1], -0.5, "left hip yaw negated");
    assert_eq!(s.qd[1][1], 0.5, "right hip yaw equal");
    assert_eq!(s.header, Header { seq: 4, ack: 2 });
    assert_eq!(s.check(), Ok(()), "the standing pose is within the robot's ranges");
    // the model's coordinate vector: legs at 6..13 and 13..20
    let (mut q, mut qd) = ([0.0; 20], [0.0; 20]);
    s.joints_into(&mut q, &mut qd);
    assert_eq!(q[9], s.q[0][3]);
    assert_eq!(q[13 + 5], s.q[1][5]);
    assert_eq!(qd[7], -0.5);
}

#[test]
fn decode_names_nan_and_range_faults() {
    let mut o = standing_out();
    o.right_leg.tarsus_position = f32::NAN;
    assert_eq!(decode(&datagram(Header::default(), &o)), Err(mtc::Fault::NanField("right.tarsus")));
    let mut o = standing_out();
    o.vector_nav.angular_velocity[2] = f32::INFINITY;
    assert_eq!(decode(&datagram(Header::default(), &o)), Err(mtc::Fault::NanField("vector_nav.angular_velocity")));
    let mut o = standing_out();
    o.left_leg.drives[KNEE].position = -0.2; // past the knee's range [-2.8623, -0.6458]
    assert_eq!(decode(&datagram(Header::default(), &o)).unwrap().check(), Err(mtc::Fault::OutOfRange("left.knee")));
    let mut o = standing_out();
    o.vector_nav.orientation = [0.5, 0.0, 0.0, 0.0];
    assert_eq!(decode(&datagram(Header::default(), &o)).unwrap().check(), Err(mtc::Fault::OutOfRange("vector_nav.orientation")));
    assert_eq!(decode(&[0u8; 10]), Err(mtc::Fault::BadPacketSize { expected: OUT_DATAGRAM_LEN, got: 10 }));
}

#[test]
fn encode_writes_the_robots_sign_and_clamps() {
    let mut d = [0u8; USER_IN_DATAGRAM_LEN];
    let cmd = Command { torque: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0], telemetry: [3; 9] };
    assert_eq!(encode(&cmd, Header { seq: 1, ack: 2 }, &mut d), Ok(false));
    let (h, u) = unpack_user_in_datagram(&d).unwrap();
    assert_eq!(h, Header { seq: 1, ack: 2 });
    assert_eq!(u.torque, [10.0, -10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0], "left hip yaw flips");
    assert_eq!(u.telemetry, [3; 9]);
    let big = Command { torque: [-1000.0; 10], telemetry: [0; 9] };
    assert_eq!(encode(&big, Header::default(), &mut d), Ok(true));
    let (_, u) = unpack_user_in_datagram(&d).unwrap();
    assert_eq!(u.torque[2], -195.2, "hip pitch at its limit");
    assert_eq!(u.torque[1], 112.5, "left hip yaw: limit, flipped");
    assert_eq!(u.torque[4], -45.0, "toe at its limit");
    let mut nan = cmd;
    nan.torque[7] = f64::NAN;
    assert_eq!(encode(&nan, Header::default(), &mut d), Err(mtc::Fault::NanField("torque")));
    assert_eq!(unpack_user_in_datagram(&d).unwrap().1.torque, [0.0; 10], "a NaN command sends zero torque");
}

#[test]
fn link_accepts_only_the_robot_and_tracks_sequence_loss_and_delay() {
    use mtc::link::Link;
    use mtc::Fault;
    let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
    let intruder = UdpSocket::bind("127.0.0.1:0").unwrap();
    robot.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    let mut link = Link::connect("127.0.0.1:0", robot.local_addr().unwrap(), Duration::from_millis(30)).unwrap();
    let ctrl = link.local_addr().unwrap();
    assert_eq!(link.stats().delay_mean(), 0.0, "no answer yet: mean round trip 0");
    assert!(matches!(link.poll(), Ok(None)), "nothing waiting: no datagram, no fault");
    let o = standing_out();
    let mut rx = [0u8; 128];
    // the controller sends first; the robot answers the sender of the command
    let cmd = Command { torque: [1.0; 10], telemetry: [0; 9] };
    link.send(&cmd).unwrap();
    let (n, from) = robot.recv_from(&mut rx).unwrap();
    assert_eq!((n, from), (USER_IN_DATAGRAM_LEN, ctrl));
    let (h, u) = unpack_user_in_datagram(&rx[..n]).unwrap();
    assert_eq!((h.seq, u.torque[1]), (0, -1.0));
    // a foreign sender and a wrong-sized datagram are dropped and counted; the robot's answer is taken
    intruder.send_to(&datagram(Header { seq: 99, ack: 0 }, &o), ctrl).unwrap();
    robot.send_to(&[0u8; 100], ctrl).unwrap();
    robot.send_to(&datagram(Header { seq: 10, ack: 0 }, &o), ctrl).unwrap();
    let s = *link.receive(Duration::from_secs(2)).unwrap();
    assert_eq!(s.header.seq, 10);
    assert_eq!(link.state().header.seq, 10, "the state is the last valid datagram's");
    let q = *link.seq();
    assert_eq!((q.next_seq, q.last_received, q.received_any, q.gaps), (1, 10, true, 0));
    assert!((s.q[0][3] - (-1.1997f32 as f64 + std::f64::consts::FRAC_PI_4)).abs() < 1e-12);
    let st = *link.stats();
    assert_eq!(st.faults.of(Fault::ForeignSender), 1);
    assert_eq!(st.faults.of(Fault::BadPacketSize { expected: 0, got: 0 }), 1);
    assert!(st.delay_last > 0.0 && st.delay_max >= st.delay_last);
    // two robot datagrams lost (11, 12), then 13; its ack is stale (the command was seq 1)
    link.send(&cmd).unwrap();
    robot.recv_from(&mut rx).unwrap();
    robot.send_to(&datagram(Header { seq: 13, ack: 0 }, &o), ctrl).unwrap();
    link.receive(Duration::from_secs(2)).unwrap();
    assert_eq!(link.stats().lost, 2);
    assert_eq!(link.stats().stale, 1, "the second answer carried ack 0 after command 1 was sent");
    assert_eq!(link.stats().received, 2);
    assert_eq!(link.stats().faults.of(Fault::Socket), 0, "waiting for a datagram is not a socket fault");
    // the mean round trip of the two answers: between the smallest and the largest
    let st = *link.stats();
    let first = st.delay_sum - st.delay_last;
    assert!(st.delay_mean() > 0.0 && st.delay_mean() <= st.delay_max, "mean {} max {}", st.delay_mean(), st.delay_max);
    assert!(st.delay_mean() >= first.min(st.delay_last), "mean {} below both round trips", st.delay_mean());
    assert!((st.delay_mean() - 0.5 * st.delay_sum).abs() <= 1e-15, "mean of two");
    // an out-of-range reading is kept (the supervisor decides) but counted
    let mut far = o;
    far.left_leg.drives[KNEE].position = 1.0;
    robot.send_to(&datagram(Header { seq: 14, ack: 1 }, &far), ctrl).unwrap();
    link.receive(Duration::from_secs(2)).unwrap();
    assert_eq!(link.range(), Err(Fault::OutOfRange("left.knee")));
    assert_eq!(link.stats().faults.of(Fault::OutOfRange("")), 1);
    assert_eq!(link.stats().stale, 1, "this answer acknowledged the last command (1)");
    // poll: the next datagram without blocking (it is on its way: polled until it is there)
    robot.send_to(&datagram(Header { seq: 15, ack: 1 }, &o), ctrl).unwrap();
    let t = std::time::Instant::now();
    let mut got = None;
    while got.is_none() && t.elapsed() < Duration::from_secs(2) {
        got = link.poll().unwrap().map(|s| s.header.seq);
    }
    assert_eq!(got, Some(15));
    assert!(matches!(link.poll(), Ok(None)));
    assert_eq!(link.seq().last_received, 15);
    // silence: a receive timeout, and the link timeout after 30 ms
    assert_eq!(link.receive(Duration::from_millis(3)).unwrap_err(), Fault::Timeout);
    std::thread::sleep(Duration::from_millis(40));
    assert!(link.timed_out(std::time::Instant::now()));
}

/// The decoder reads every drive's velocity and torque (and the joint encoders') at DESIGN.md's
/// byte offsets: a datagram written byte by byte here (2-byte header, `cassie_out_t` with the leg
/// blocks at 332 and 510, drives of 30 bytes: status u16, then f32 position +2, velocity +6,
/// torque +10, ...; joint encoders at +150), with a distinct non-zero value in every field, so a
/// swapped or shifted offset shows. Signs: DESIGN.md's wire convention (left hip yaw negated).
#[test]
fn decode_reads_drive_velocity_and_torque_at_the_design_offsets() {
    let mut d = [0u8; 2 + 697];
    d[0] = 3;
    d[1] = 1;
    let put = |d: &mut [u8], off: usize, v: f32| d[2 + off..2 + off + 4].copy_from_slice(&v.to_le_bytes());
    put(&mut d, 195 + 4 * 8, 1.0); // radio channel 8: not safe torque off
    put(&mut d, 306, 1.0); // orientation w
    let vel = |leg: usize, i: usize| 0.5 + i as f32 + 10.0 * leg as f32; // rad/s
    let tau = |leg: usize, i: usize| -(2.0 + 3.0 * i as f32) - 20.0 * leg as f32; // N m
    for (leg, base) in [(0usize, 332usize), (1, 510)] {
        for i in 0..5 {
            let p = base + 30 * i;
            d[2 + p..2 + p + 2].copy_from_slice(&0x0637u16.to_le_bytes());
            put(&mut d, p + 2, 0.01 * i as f32); // position
            put(&mut d, p + 6, vel(leg, i));
            put(&mut d, p + 10, tau(leg, i));
            put(&mut d, p + 14, 40.0); // drive temperature
            put(&mut d, p + 18, 48.0); // DC link voltage
            put(&mut d, p + 22, 100.0 + i as f32); // torque limit
            put(&mut d, p + 26, 16.0 + i as f32); // gear ratio
        }
        put(&mut d, base + 150, 0.02); // shin position
        put(&mut d, base + 154, 1.25 + leg as f32); // shin velocity
        put(&mut d, base + 158, 1.4267); // tarsus position
        put(&mut d, base + 162, -2.5 - leg as f32); // tarsus velocity
        put(&mut d, base + 166, -1.5); // foot position
        put(&mut d, base + 170, 7.0); // foot velocity
    }
    let (h, o) = unpack_out_datagram(&d).unwrap();
    assert_eq!(h, Header { seq: 3, ack: 1 });
    for (leg, l) in [&o.left_leg, &o.right_leg].into_iter().enumerate() {
        for i in 0..5 {
            let dr = &l.drives[i];
            assert_eq!((dr.velocity, dr.torque), (vel(leg, i), tau(leg, i)), "leg {leg} drive {i}");
            assert_eq!((dr.status_word, dr.position), (0x0637, 0.01 * i as f32), "leg {leg} drive {i}");
            assert_eq!((dr.drive_temperature, dr.dc_link_voltage), (40.0, 48.0), "leg {leg} drive {i}");
            assert_eq!((dr.torque_limit, dr.gear_ratio), (100.0 + i as f32, 16.0 + i as f32), "leg {leg} drive {i}");
        }
        assert_eq!((l.shin_velocity, l.tarsus_velocity, l.foot_velocity), (1.25 + leg as f32, -2.5 - leg as f32, 7.0));
        assert_eq!((l.shin_position, l.tarsus_position, l.foot_position), (0.02, 1.4267, -1.5));
    }
    // and into model coordinates: motor rates at joints roll, yaw, pitch, knee, toe (0, 1, 2, 3, 6),
    // torques in protocol order; the left hip yaw's sign flipped, everything else equal
    let s = decode(&d).unwrap();
    for leg in 0..2 {
        for (i, j) in [0usize, 1, 2, 3, 6].into_iter().enumerate() {
            let sign = if leg == 0 && i == 1 { -1.0 } else { 1.0 };
            assert_eq!(s.qd[leg][j], sign * vel(leg, i) as f64, "leg {leg} joint {j} rate");
            assert_eq!(s.torque[5 * leg + i], sign * tau(leg, i) as f64, "leg {leg} motor {i} torque");
        }
        assert_eq!(s.qd[leg][4], 1.25 + leg as f64, "shin rate");
        assert_eq!(s.qd[leg][5], -2.5 - leg as f64, "tarsus rate");
    }
    assert!(!s.safe_torque_off);
}

/// `RobotState::check` at the edges of every range, DESIGN.md's numbers written here: joint
/// ranges (robot convention) ± RANGE_MARGIN, joint speeds up to 100 rad/s, gyro 34.9 rad/s and
/// accelerometer 157 m/s² saturation (+0.1 %), unit quaternion (norm within 0.1), radio in [-1, 1].
#[test]
#[allow(clippy::approx_constant)] // DESIGN.md's hip yaw range, +-0.3927, as printed there
fn check_accepts_up_to_each_range_edge_and_names_the_first_field_past_it() {
    use mtc::Fault::OutOfRange;
    let s0 = decode(&datagram(Header::default(), &standing_out())).unwrap();
    assert_eq!(s0.check(), Ok(()));
    let (m, e, pi4) = (RANGE_MARGIN, 1e-4, std::f64::consts::FRAC_PI_4);
    // (leg, joint, model angle, expected): hip pitch [-0.8727, 1.3963] (model = wire), right hip
    // roll [-0.3927, 0.2618] (mirrored), knee [-2.8623, -0.6458] (model = wire + pi/4), left hip
    // yaw +-0.3927 (model = -wire)
    let cases: [(usize, usize, f64, Result<(), mtc::Fault>); 10] = [
        (0, 2, 1.3963 + m - e, Ok(())),
        (0, 2, 1.3963 + m + e, Err(OutOfRange("left.hip_pitch"))),
        (0, 2, -0.8727 - m + e, Ok(())),
        (0, 2, -0.8727 - m - e, Err(OutOfRange("left.hip_pitch"))),
        (1, 0, 0.2618 + m - e, Ok(())),
        (1, 0, 0.2618 + m + e, Err(OutOfRange("right.hip_roll"))),
        (1, 3, -0.6458 + m - e + pi4, Ok(())),
        (1, 3, -0.6458 + m + e + pi4, Err(OutOfRange("right.knee"))),
        (1, 3, -2.8623 - m - e + pi4, Err(OutOfRange("right.knee"))),
        (0, 1, -(0.3927 + m + e), Err(OutOfRange("left.hip_yaw"))),
    ];
    for (leg, j, q, want) in cases {
        let mut s = s0;
        s.q[leg][j] = q;
        assert_eq!(s.check(), want, "leg {leg} joint {j} at {q}");
    }
    for (v, want) in
        [(100.0, Ok(())), (-100.0, Ok(())), (100.01, Err(OutOfRange("right.tarsus"))), (-100.01, Err(OutOfRange("right.tarsus")))]
    {
        let mut s = s0;
        s.qd[1][5] = v;
        assert_eq!(s.check(), want, "tarsus rate {v}");
    }
    for (k, f, want) in [(0.9995, 1, true), (1.0015, 1, false), (0.9995, -1, true), (1.0015, -1, false)] {
        let mut s = s0;
        s.gyro[2] = f as f64 * 34.9 * k;
        assert_eq!(s.check().is_ok(), want, "gyro {}", s.gyro[2]);
        assert!(want || s.check() == Err(OutOfRange("vector_nav.angular_velocity")));
        let mut s = s0;
        s.accel[0] = f as f64 * 157.0 * k;
        assert_eq!(s.check().is_ok(), want, "accel {}", s.accel[0]);
        assert!(want || s.check() == Err(OutOfRange("vector_nav.linear_acceleration")));
    }
    for (w, want) in [(1.09, true), (1.11, false), (0.91, true), (0.89, false)] {
        let mut s = s0;
        s.quat = [0.0, 0.0, w * 0.6, w * 0.8];
        assert_eq!(s.check().is_ok(), want, "quaternion norm {w}");
        assert!(want || s.check() == Err(OutOfRange("vector_nav.orientation")));
    }
    for (c, want) in [(1.0, true), (-1.0, true), (1.00001, false), (-1.00001, false)] {
        let mut s = s0;
        s.radio[15] = c;
        assert_eq!(s.check().is_ok(), want, "radio {c}");
        assert!(want || s.check() == Err(OutOfRange("radio.channel")));
    }
}

/// Every field of `cassie_out_t` set to its own value: it lands at DESIGN.md's byte offset
/// (checked for every group, the last element of each array) and the payload unpacks to the
/// same struct, so no field is packed or read at another's place.
#[test]
fn every_out_field_lands_at_its_design_offset_and_round_trips() {
    let mut n = 0.0f32;
    let mut next = || {
        n += 1.0;
        n
    };
    let mut o = CassieOut::default();
    o.ether_cat_status.iter_mut().for_each(|x| *x = next() as i32);
    o.ether_cat_notifications.iter_mut().for_each(|x| *x = -(next() as i32));
    (o.task_execution_time, o.overload_counter, o.cpu_temperature) = (next(), next() as u32, next());
    let b = &mut o.battery;
    (b.data_good, b.state_of_charge) = (next() as u8, next());
    b.voltage.iter_mut().for_each(|x| *x = next());
    b.current = next();
    b.temperature.iter_mut().for_each(|x| *x = next());
    (o.radio.receiver_signal_good, o.radio.medulla_signal_good) = (next() as u8, next() as u8);
    o.radio.channel.iter_mut().for_each(|x| *x = next() / 100.0);
    let v = &mut o.vector_nav;
    (v.data_good, v.vpe_status, v.pressure, v.temperature) = (next() as u8, next() as u16, next(), next());
    v.magnetic_field.iter_mut().chain(&mut v.angular_velocity).chain(&mut v.linear_acceleration).for_each(|x| *x = next());
    v.orientation.iter_mut().for_each(|x| *x = next());
    let p = &mut o.pelvis;
    (p.medulla_counter, p.medulla_cpu_load, p.bleeder_state) = (next() as u8, next() as u16, next() as u8);
    (p.left_reed_switch_state, p.right_reed_switch_state, p.vtm_temperature) = (next() as u8, next() as u8, next());
    for l in [&mut o.left_leg, &mut o.right_leg] {
        for d in l.drives.iter_mut() {
            d.status_word = next() as u16;
            for f in [&mut d.position, &mut d.velocity, &mut d.torque, &mut d.drive_temperature, &mut d.dc_link_voltage] {
                *f = next();
            }
            (d.torque_limit, d.gear_ratio) = (next(), next());
        }
        for f in [&mut l.shin_position, &mut l.shin_velocity, &mut l.tarsus_position, &mut l.tarsus_velocity, &mut l.foot_position] {
            *f = next();
        }
        l.foot_velocity = next();
        (l.medulla_counter, l.medulla_cpu_load, l.reed_switch_state) = (next() as u8, next() as u16, next() as u8);
    }
    o.is_calibrated = next() as u8;
    o.messages.iter_mut().for_each(|x| *x = -(next() as i16));
    let mut b = [0u8; OUT_LEN];
    pack_out(&o, &mut b);
    let f = |off: usize| f32::from_le_bytes(b[off..off + 4].try_into().unwrap());
    let i = |off: usize| i32::from_le_bytes(b[off..off + 4].try_into().unwrap());
    let h = |off: usize| u16::from_le_bytes(b[off..off + 2].try_into().unwrap());
    assert_eq!((i(20), i(24 + 80)), (o.ether_cat_status[5], o.ether_cat_notifications[20]));
    assert_eq!(
        (f(108), u32::from_le_bytes(b[112..116].try_into().unwrap()), f(116)),
        (o.task_execution_time, o.overload_counter, o.cpu_temperature)
    );
    let bt = &o.battery;
    assert_eq!(
        (b[120], f(121), f(125 + 44), f(173), f(177 + 12)),
        (bt.data_good, bt.state_of_charge, bt.voltage[11], bt.current, bt.temperature[3])
    );
    assert_eq!((b[193], b[194], f(195 + 60)), (o.radio.receiver_signal_good, o.radio.medulla_signal_good, o.radio.channel[15]));
    let vn = &o.vector_nav;
    assert_eq!(
        (b[259], h(260), f(262), f(266), f(270 + 8)),
        (vn.data_good, vn.vpe_status, vn.pressure, vn.temperature, vn.magnetic_field[2])
    );
    assert_eq!((f(282 + 8), f(294 + 8), f(306 + 12)), (vn.angular_velocity[2], vn.linear_acceleration[2], vn.orientation[3]));
    let pv = &o.pelvis;
    assert_eq!(
        (b[322], h(323), b[325], b[326], b[327], f(328)),
        (
            pv.medulla_counter,
            pv.medulla_cpu_load,
            pv.bleeder_state,
            pv.left_reed_switch_state,
            pv.right_reed_switch_state,
            pv.vtm_temperature
        )
    );
    for (base, l) in [(332, &o.left_leg), (510, &o.right_leg)] {
        let d = &l.drives[4];
        assert_eq!(
            (h(base + 120), f(base + 120 + 2), f(base + 120 + 14), f(base + 120 + 18)),
            (d.status_word, d.position, d.drive_temperature, d.dc_link_voltage)
        );
        assert_eq!((f(base + 150), f(base + 166), f(base + 170)), (l.shin_position, l.foot_position, l.foot_velocity));
        assert_eq!((b[base + 174], h(base + 175), b[base + 177]), (l.medulla_counter, l.medulla_cpu_load, l.reed_switch_state));
    }
    assert_eq!((b[688], i16::from_le_bytes(b[689 + 6..697].try_into().unwrap())), (o.is_calibrated, o.messages[3]));
    assert_eq!(unpack_out(&b).unwrap(), o);
    assert_eq!(n as usize, 6 + 21 + 3 + 19 + 18 + 17 + 6 + 2 * (5 * 8 + 6 + 3) + 1 + 4, "every field got its own value");
}

/// The decoded radio and calibration flags: a NaN radio channel reads as -1 (and a NaN channel 8
/// is safe torque off), finite channels pass unchanged; `isCalibrated` non-zero is calibrated.
#[test]
fn decode_radio_nan_and_calibration_flag() {
    let mut o = standing_out();
    o.radio.channel[3] = f32::NAN;
    o.radio.channel[4] = 0.25;
    o.is_calibrated = 1;
    let s = decode(&datagram(Header::default(), &o)).unwrap();
    assert_eq!((s.radio[3], s.radio[4], s.radio[8]), (-1.0, 0.25, 1.0));
    assert!(s.calibrated && !s.safe_torque_off);
    o.radio.channel[RADIO_STO_CHANNEL] = f32::NAN;
    o.is_calibrated = 0;
    let s = decode(&datagram(Header::default(), &o)).unwrap();
    assert_eq!(s.radio[RADIO_STO_CHANNEL], -1.0);
    assert!(!s.calibrated && s.safe_torque_off);
}

/// The link's timeout counts from the first command until an answer: a link that has sent and
/// heard nothing is timed out once the timeout has passed (and not before), one that never sent
/// is not.
#[test]
fn link_times_out_after_a_command_without_answer() {
    use mtc::link::Link;
    let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut slow = Link::connect("127.0.0.1:0", robot.local_addr().unwrap(), Duration::from_secs(3600)).unwrap();
    let mut fast = Link::connect("127.0.0.1:0", robot.local_addr().unwrap(), Duration::from_millis(1)).unwrap();
    std::thread::sleep(Duration::from_millis(5));
    assert!(!fast.timed_out(std::time::Instant::now()), "nothing sent yet: no timeout");
    let cmd = Command::default();
    slow.send(&cmd).unwrap();
    fast.send(&cmd).unwrap();
    std::thread::sleep(Duration::from_millis(5));
    let now = std::time::Instant::now();
    assert!(fast.timed_out(now), "5 ms after the command, timeout 1 ms");
    assert!(!slow.timed_out(now), "5 ms after the command, timeout 1 h");
}
