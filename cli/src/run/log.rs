//! The `mtc run --log FILE` format (docs/controller.md): one header line, then one record per
//! tick of little-endian f64.
//!
//! Header: `MTCLOG 1 <json>\n`, the JSON `{"columns": [...], "record_f64": N, "dt": 0.0005,
//! "terrain": ..., "config": {...}}`. Then records of `N` f64 each, in `columns` order (numpy:
//! `np.frombuffer(body, "<f8").reshape(-1, N)`). The `raw.*` columns are the decoded input of the
//! tick (`mtc::robot_state::RobotState`, model convention) and `input_fault` the fault kind of a
//! bad input (-1: good), so [`read`] + [`state_of`] replay the exact inputs (`mtc bench tick`).
use mtc::controller::{Report, UserCommand};
use mtc::fault::{FaultCounters, KIND_NAMES};
use mtc::robot_state::RobotState;
use mtc::Fault;
use std::io::{BufWriter, Write};

/// Column names, in record order.
pub fn columns() -> Vec<String> {
    let mut c: Vec<String> = Vec::new();
    let mut push = |s: &str| c.push(s.to_string());
    for s in ["t", "tick_us", "input_ok", "input_fault", "mode", "requested", "damping_reason", "stance", "s", "vx", "vy"] {
        push(s);
    }
    for s in ["cmd.mode", "cmd.vx", "cmd.vy"] {
        push(s);
    }
    let names = mtc::robot::OUTPUTS;
    for n in names {
        push(&format!("y.{n}"));
    }
    for n in names {
        push(&format!("y_d.{n}"));
    }
    for n in mtc::model::MOTORS {
        push(&format!("tau.{n}"));
    }
    push("mpc_status");
    push("mpc_tau");
    for (g, k) in [("pelvis_pos", 3), ("pelvis_vel", 3), ("rpy", 3), ("com_rel", 3), ("com_vel", 3), ("l", 2)] {
        for i in 0..k {
            push(&format!("est.{g}.{}", ["x", "y", "z"][i]));
        }
    }
    push("est.theta_c");
    push("est.contact_force.left");
    push("est.contact_force.right");
    push("est.contact.left");
    push("est.contact.right");
    push("fell");
    for n in KIND_NAMES {
        push(&format!("faults.{n}"));
    }
    for (n, _) in mtc::controller::Events::default().named() {
        push(&format!("events.{n}"));
    }
    for (leg, ln) in ["left", "right"].iter().enumerate() {
        let _ = leg;
        for j in mtc::robot::LEG_JOINTS {
            push(&format!("raw.q.{ln}.{j}"));
        }
    }
    for ln in ["left", "right"] {
        for j in mtc::robot::LEG_JOINTS {
            push(&format!("raw.qd.{ln}.{j}"));
        }
    }
    for ln in ["left", "right"] {
        push(&format!("raw.toe_joint_encoder.{ln}"));
    }
    for n in mtc::model::MOTORS {
        push(&format!("raw.torque.{n}"));
    }
    for a in ["x", "y", "z"] {
        push(&format!("raw.gyro.{a}"));
    }
    for a in ["x", "y", "z"] {
        push(&format!("raw.accel.{a}"));
    }
    for a in ["w", "x", "y", "z"] {
        push(&format!("raw.quat.{a}"));
    }
    for k in 0..16 {
        push(&format!("raw.radio.{k}"));
    }
    for s in ["raw.safe_torque_off", "raw.calibrated", "raw.seq", "raw.ack"] {
        push(s);
    }
    c
}

/// The fault kind of a bad input, -1 for a good one.
pub fn fault_code(input: &Result<&RobotState, Fault>) -> f64 {
    match input {
        Ok(_) => -1.0,
        Err(f) => f.kind() as f64,
    }
}

/// One record.
pub fn record(out: &mut Vec<f64>, r: &Report, tick_us: f64, input: &Result<&RobotState, Fault>, cmd: &UserCommand) {
    out.clear();
    let b = |x: bool| if x { 1.0 } else { 0.0 };
    out.extend_from_slice(&[
        r.t,
        tick_us,
        b(r.input_ok),
        fault_code(input),
        f64::from(r.mode.index()),
        f64::from(r.requested.index()),
        f64::from(r.damping_reason.index()),
        r.stance.index() as f64,
        r.s,
        r.velocity[0],
        r.velocity[1],
        f64::from(cmd.mode.index()),
        cmd.velocity[0],
        cmd.velocity[1],
    ]);
    out.extend_from_slice(&r.y);
    out.extend_from_slice(&r.y_d);
    out.extend_from_slice(&r.tau);
    out.push(f64::from(r.mpc_status));
    out.push(r.mpc_tau);
    let e = &r.estimate;
    for g in [&e.pelvis_pos, &e.pelvis_vel, &e.rpy, &e.com_rel, &e.com_vel] {
        out.extend_from_slice(g);
    }
    out.extend_from_slice(&e.l);
    out.push(e.theta_c);
    out.extend_from_slice(&e.contact_force);
    out.push(b(e.contact[0]));
    out.push(b(e.contact[1]));
    out.push(b(r.fell));
    out.extend(r.faults.all().iter().map(|&c| f64::from(c)));
    out.extend(r.events.named().iter().map(|&(_, c)| f64::from(c)));
    let s = match input {
        Ok(s) => **s,
        Err(_) => RobotState::default(),
    };
    for l in &s.q {
        out.extend_from_slice(l);
    }
    for l in &s.qd {
        out.extend_from_slice(l);
    }
    out.extend_from_slice(&s.toe_joint_encoder);
    out.extend_from_slice(&s.torque);
    out.extend_from_slice(&s.gyro);
    out.extend_from_slice(&s.accel);
    out.extend_from_slice(&s.quat);
    out.extend_from_slice(&s.radio);
    out.extend_from_slice(&[b(s.safe_torque_off), b(s.calibrated), f64::from(s.header.seq), f64::from(s.header.ack)]);
}

/// The decoded input of a record (`Err` with a fault of the logged kind for a bad input),
/// from the `raw.*` columns starting at `raw0` (the index of `raw.q.left.hip_roll`).
#[allow(dead_code)] // for the replay of `mtc bench tick`
pub fn state_of(rec: &[f64], raw0: usize, input_fault: f64) -> std::result::Result<RobotState, Fault> {
    if input_fault >= 0.0 {
        return Err(match input_fault as usize {
            0 => Fault::ModelInput,
            8 => Fault::BadPacketSize { expected: mtc::cassie_udp::OUT_DATAGRAM_LEN, got: 0 },
            10 => Fault::OutOfRange("replay"),
            11 => Fault::Timeout,
            _ => Fault::NanField("replay"),
        });
    }
    let mut it = rec.iter().skip(raw0).copied();
    let mut s = RobotState::default();
    let mut next = || it.next().unwrap_or(0.0);
    for l in s.q.iter_mut().chain(s.qd.iter_mut()) {
        for x in l.iter_mut() {
            *x = next();
        }
    }
    for x in
        s.toe_joint_encoder.iter_mut().chain(&mut s.torque).chain(&mut s.gyro).chain(&mut s.accel).chain(&mut s.quat).chain(&mut s.radio)
    {
        *x = next();
    }
    s.safe_torque_off = next() != 0.0;
    s.calibrated = next() != 0.0;
    s.header.seq = next() as u8;
    s.header.ack = next() as u8;
    Ok(s)
}

/// A log being written.
pub struct Writer {
    w: BufWriter<std::fs::File>,
    tmp: std::path::PathBuf,
    path: std::path::PathBuf,
    rec: Vec<f64>,
    bytes: Vec<u8>,
}

impl Writer {
    /// Creates `path` (written to `path.tmp`, renamed by [`Writer::finish`]).
    pub fn create(path: &std::path::Path, header: &serde_json::Value) -> std::io::Result<Writer> {
        let tmp = path.with_extension("tmp");
        let f = std::fs::File::create(&tmp)?;
        let mut w = BufWriter::with_capacity(1 << 20, f);
        writeln!(w, "MTCLOG 1 {header}")?;
        Ok(Writer { w, tmp, path: path.to_path_buf(), rec: Vec::with_capacity(512), bytes: Vec::with_capacity(4096) })
    }
    /// Appends one tick.
    pub fn push(&mut self, r: &Report, tick_us: f64, input: &Result<&RobotState, Fault>, cmd: &UserCommand) -> std::io::Result<()> {
        record(&mut self.rec, r, tick_us, input, cmd);
        self.bytes.clear();
        for x in &self.rec {
            self.bytes.extend_from_slice(&x.to_le_bytes());
        }
        self.w.write_all(&self.bytes)
    }
    /// Flushes and renames into place.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.w.flush()?;
        drop(self.w);
        std::fs::rename(&self.tmp, &self.path)
    }
}

/// A log read back: columns and records.
#[allow(dead_code)] // for the replay of `mtc bench tick`
pub struct Log {
    /// Column names.
    pub columns: Vec<String>,
    /// Records, `columns.len()` values each.
    pub data: Vec<f64>,
}

#[allow(dead_code)] // for the replay of `mtc bench tick`
impl Log {
    /// Index of a column.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
    /// Records.
    pub fn records(&self) -> std::slice::ChunksExact<'_, f64> {
        self.data.chunks_exact(self.columns.len().max(1))
    }
}

/// Reads a log written by [`Writer`].
#[allow(dead_code)] // for the replay of `mtc bench tick`
pub fn read(path: &std::path::Path) -> mtc_tools::error::Result<Log> {
    use mtc_tools::error::Error;
    let bytes = std::fs::read(path).map_err(|e| Error::bad(format!("{}: {e}", path.display())))?;
    let nl = bytes.iter().position(|&b| b == b'\n').ok_or_else(|| Error::bad(format!("{}: not an mtc run log", path.display())))?;
    let head = std::str::from_utf8(&bytes[..nl]).map_err(|_| Error::bad(format!("{}: not an mtc run log", path.display())))?;
    let json = head.strip_prefix("MTCLOG 1 ").ok_or_else(|| Error::bad(format!("{}: not an mtc run log (MTCLOG 1)", path.display())))?;
    let h: serde_json::Value = serde_json::from_str(json).map_err(|e| Error::bad(format!("{}: header: {e}", path.display())))?;
    let columns: Vec<String> =
        h["columns"].as_array().map(|a| a.iter().filter_map(|c| c.as_str().map(String::from)).collect()).unwrap_or_default();
    let body = &bytes[nl + 1..];
    if columns.is_empty() || body.len() % (8 * columns.len()) != 0 {
        return Err(Error::bad(format!("{}: truncated records", path.display())));
    }
    let data = body.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect();
    Ok(Log { columns, data })
}

/// Counters as JSON `{name: count}` (non-zero ones and all names).
pub fn faults_json(f: &FaultCounters) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for (n, c) in KIND_NAMES.iter().zip(f.all()) {
        m.insert((*n).to_string(), (*c).into());
    }
    serde_json::Value::Object(m)
}
