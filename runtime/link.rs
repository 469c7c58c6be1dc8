//! The controller's end of the robot link (DESIGN.md, "Robot link"): one UDP socket, the robot's
//! address, sequence numbers, lost packets and delay. The controller sends first (the robot
//! answers the sender of the last valid command); datagrams from any other address are dropped
//! and counted ([`Fault::ForeignSender`]), as are datagrams of the wrong size or with NaN
//! readings. Every datagram goes through [`crate::cassie_udp::decode`] / [`encode`], so the
//! controller only ever sees model coordinates.
//!
//! ```no_run
//! use mtc::cassie_udp::Command;
//! use mtc::link::Link;
//! use std::time::Duration;
//! let mut link = Link::connect("127.0.0.1:25001", "127.0.0.1:25000", Duration::from_millis(10)).unwrap();
//! let mut cmd = Command::default();
//! loop {
//!     link.send(&cmd).ok(); // every failure is counted in link.stats().faults
//!     if let Ok(state) = link.receive(Duration::from_micros(400)) {
//!         cmd.torque[3] = -5.0 * state.qd[0][3]; // ... the controller's tick
//!     }
//! }
//! ```
//!
//! Set-up ([`Link::connect`]) binds and configures the socket; after it, [`Link::send`],
//! [`Link::poll`] and [`Link::receive`] allocate nothing, never panic and never block longer
//! than asked (nonblocking socket, a bounded spin, then a read timeout). Times are the
//! monotonic clock's.
use crate::cassie_udp::{decode, encode, Command, RobotState, SeqState, OUT_DATAGRAM_LEN, USER_IN_DATAGRAM_LEN};
use crate::fault::FaultCounters;
use crate::Fault;
use std::io::ErrorKind;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::{Duration, Instant};

/// How long [`Link::receive`] spins (yielding) before it blocks in the kernel, by default.
pub const SPIN: Duration = Duration::from_micros(200);

/// Counters of one link (all saturating or wrapping, allocation-free).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinkStats {
    /// Commands sent.
    pub sent: u64,
    /// Valid datagrams received from the robot.
    pub received: u64,
    /// Robot datagrams missed (gaps in its sequence numbers).
    pub lost: u32,
    /// Valid datagrams whose `ack` is not the last command's sequence number (a late or
    /// reordered answer).
    pub stale: u64,
    /// Round trip (last command sent to its answer) of the last valid datagram (s).
    pub delay_last: f64,
    /// Largest round trip seen (s).
    pub delay_max: f64,
    /// Sum of the round trips (s), for the mean (`delay_sum / received`).
    pub delay_sum: f64,
    /// Every fault by kind (wrong sizes, NaN fields, out-of-range readings, timeouts, foreign
    /// senders, socket errors).
    pub faults: FaultCounters,
}

impl LinkStats {
    /// Mean round trip (s), 0 before the first answer.
    pub fn delay_mean(&self) -> f64 {
        if self.received == 0 {
            0.0
        } else {
            self.delay_sum / self.received as f64
        }
    }
}

/// The controller's end of the link.
#[derive(Debug)]
pub struct Link {
    sock: UdpSocket,
    robot: SocketAddr,
    seq: SeqState,
    last_sent_seq: u8,
    sent_at: Option<Instant>,
    last_valid: Option<Instant>,
    timeout: Duration,
    spin: Duration,
    rx: [u8; 2048],
    tx: [u8; USER_IN_DATAGRAM_LEN],
    state: RobotState,
    range: Result<(), Fault>,
    stats: LinkStats,
}

impl Link {
    /// Binds `bind` (port 0: any free one) and talks to `robot` only. `timeout`: how long
    /// without a valid datagram counts as [`Fault::Timeout`] ([`Link::timed_out`]).
    pub fn connect(bind: impl ToSocketAddrs, robot: impl ToSocketAddrs, timeout: Duration) -> std::io::Result<Link> {
        let robot = robot
            .to_socket_addrs()?
            .next()
            .ok_or_else(|| std::io::Error::new(ErrorKind::InvalidInput, "robot address resolves to nothing"))?;
        let sock = UdpSocket::bind(bind)?;
        sock.set_nonblocking(true)?;
        Ok(Link {
            sock,
            robot,
            seq: SeqState::default(),
            last_sent_seq: 0,
            sent_at: None,
            last_valid: None,
            timeout,
            spin: SPIN,
            rx: [0; 2048],
            tx: [0; USER_IN_DATAGRAM_LEN],
            state: RobotState::default(),
            range: Ok(()),
            stats: LinkStats::default(),
        })
    }

    /// How long [`Link::receive`] polls before blocking (default [`SPIN`]).
    pub fn set_spin(&mut self, spin: Duration) {
        self.spin = spin;
    }

    /// The local address (to learn the port after binding port 0).
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.sock.local_addr()
    }

    /// The robot's address.
    pub fn robot(&self) -> SocketAddr {
        self.robot
    }

    /// Counters.
    pub fn stats(&self) -> &LinkStats {
        &self.stats
    }

    /// The last valid state received (zeros before the first).
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// The range check of the last valid state ([`RobotState::check`]; counted as
    /// [`Fault::OutOfRange`] but the state is kept: the supervisor decides).
    pub fn range(&self) -> Result<(), Fault> {
        self.range
    }

    /// Sequence-number bookkeeping.
    pub fn seq(&self) -> &SeqState {
        &self.seq
    }

    /// Whether no valid datagram arrived within the timeout (since the first command was sent).
    pub fn timed_out(&self, now: Instant) -> bool {
        match (self.last_valid, self.sent_at) {
            (Some(t), _) => now.duration_since(t) > self.timeout,
            (None, Some(t)) => now.duration_since(t) > self.timeout,
            (None, None) => false,
        }
    }

    /// Sends one command (model convention; [`encode`] clamps to the static torque limits and
    /// sends zero torque for a NaN command). Returns whether a torque was clamped.
    pub fn send(&mut self, cmd: &Command) -> Result<bool, Fault> {
        let h = self.seq.next_header();
        let r = encode(cmd, h, &mut self.tx);
        if let Err(f) = r {
            self.stats.faults.count(f);
        }
        // the delay runs from the command's send (the reply may arrive before send_to returns)
        let t = Instant::now();
        match self.sock.send_to(&self.tx, self.robot) {
            Ok(_) => {
                self.last_sent_seq = h.seq;
                self.sent_at = Some(t);
                self.stats.sent = self.stats.sent.saturating_add(1);
                r
            }
            Err(_) => Err(self.stats.faults.count(Fault::Socket)),
        }
    }

    /// One datagram if one is waiting (nonblocking). `Ok(None)`: nothing there. An invalid
    /// datagram is counted and reported as `Err` (and dropped; the last valid state stays).
    pub fn poll(&mut self) -> Result<Option<&RobotState>, Fault> {
        match self.sock.recv_from(&mut self.rx) {
            Ok((n, from)) => self.accept(n, from).map(|()| Some(&self.state)),
            Err(e) if e.kind() == ErrorKind::WouldBlock => Ok(None),
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => Err(self.stats.faults.count(Fault::Socket)),
            Err(_) => Err(self.stats.faults.count(Fault::Socket)),
        }
    }

    /// Waits up to `wait` for the next valid datagram: polls (yielding the CPU) for at most
    /// the spin time ([`SPIN`] by default), then blocks in the kernel with a read timeout for the rest. Invalid datagrams
    /// are counted and skipped. `Err(Timeout)` (counted) when none arrived in time; the last
    /// invalid datagram's fault is not returned then, only counted.
    pub fn receive(&mut self, wait: Duration) -> Result<&RobotState, Fault> {
        let t0 = Instant::now();
        loop {
            if let Ok(Some(_)) = self.poll() {
                return Ok(&self.state);
            }
            let spent = t0.elapsed();
            if spent >= wait {
                return Err(self.stats.faults.count(Fault::Timeout));
            }
            if spent < self.spin {
                std::thread::yield_now();
                continue;
            }
            // block for the rest (read timeout; Some(0) is not allowed, so at least 1 us)
            let rest = (wait - spent).max(Duration::from_micros(1));
            if self.sock.set_nonblocking(false).is_err() || self.sock.set_read_timeout(Some(rest)).is_err() {
                return Err(self.stats.faults.count(Fault::Socket));
            }
            let r = self.sock.recv_from(&mut self.rx);
            if self.sock.set_nonblocking(true).is_err() {
                return Err(self.stats.faults.count(Fault::Socket));
            }
            match r {
                Ok((n, from)) => {
                    if self.accept(n, from).is_ok() {
                        return Ok(&self.state);
                    }
                }
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
                Err(_) => return Err(self.stats.faults.count(Fault::Socket)),
            }
        }
    }

    /// Checks and decodes a received datagram of `n` bytes from `from`.
    fn accept(&mut self, n: usize, from: SocketAddr) -> Result<(), Fault> {
        if from != self.robot {
            return Err(self.stats.faults.count(Fault::ForeignSender));
        }
        let d = self.rx.get(..n).unwrap_or(&[]);
        if n != OUT_DATAGRAM_LEN {
            return Err(self.stats.faults.count(Fault::BadPacketSize { expected: OUT_DATAGRAM_LEN, got: n }));
        }
        let s = match decode(d) {
            Ok(s) => s,
            Err(f) => return Err(self.stats.faults.count(f)),
        };
        let now = Instant::now();
        let before = self.seq.gaps;
        self.seq.on_receive(s.header);
        self.stats.lost = self.stats.lost.saturating_add(self.seq.gaps.wrapping_sub(before));
        if s.header.ack != self.last_sent_seq {
            self.stats.stale = self.stats.stale.saturating_add(1);
        }
        if let Some(t) = self.sent_at {
            let d = now.duration_since(t).as_secs_f64();
            self.stats.delay_last = d;
            self.stats.delay_max = self.stats.delay_max.max(d);
            self.stats.delay_sum += d;
        }
        self.stats.received = self.stats.received.saturating_add(1);
        self.range = s.check();
        if let Err(f) = self.range {
            self.stats.faults.count(f);
        }
        self.state = s;
        self.last_valid = Some(now);
        Ok(())
    }
}
