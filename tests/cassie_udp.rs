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
