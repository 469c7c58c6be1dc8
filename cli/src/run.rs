//! `mtc run`: the controller process around `mtc::controller::Controller` (docs/controller.md).
//!
//! It sends first (a damping command: the robot answers the sender of the last valid command),
//! then one command per robot packet: a lockstep simulator steps once per command, a real robot
//! (or `mtc sim serve --realtime`) sends at 2 kHz by itself. Only the robot's address is
//! accepted (`mtc::link::Link`); a bad packet (NaN, size) is handed to the tick as `Err` (the
//! controller holds the last good state); no packet within `--timeout-ms` is silence (damping,
//! the command resent). Time: in lockstep the robot's (0.5 ms per packet), with `--realtime`
//! the monotonic clock. At exit (SIGINT/SIGTERM, `--duration`) one JSON line on stdout.
pub mod config;
pub mod log;
pub mod script;

use clap::Args as ClapArgs;
use mtc::controller::{Controller, Mode, UserCommand};
use mtc::link::Link;
use mtc::robot::CONTROL_PERIOD_S;
use mtc::Fault;
use mtc_tools::error::{Error, Result};
use serde_json::json;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(ClapArgs)]
#[command(
    after_help = "Examples:\n  mtc run --robot 127.0.0.1:25000 --bind 127.0.0.1:25001 --timeout-ms 5000 --script \"0:stand\" --duration 10\n  mtc run --robot 10.10.10.3:25000 --realtime --speed 0.5 --script \"0:stand 2:march 4:walk 25:stand\" --log run.mtclog"
)]
pub struct Args {
    /// The robot's (or simulator's) address; packets from any other are ignored.
    #[arg(long, value_name = "ADDR:PORT")]
    robot: String,
    /// Local address to bind.
    #[arg(long, value_name = "ADDR:PORT", default_value = "0.0.0.0:25001")]
    bind: String,
    /// Terrain whose gaits and gains to use (compiled in).
    #[arg(long, default_value = "flat")]
    terrain: String,
    /// Walking velocity VX[,VY] (m/s) for script entries without one and without a script.
    #[arg(long, value_name = "VX[,VY]", allow_hyphen_values = true)]
    speed: Option<String>,
    /// Impact map for the MPC: linearized, linearized-literal or reduced-order.
    #[arg(long, default_value = "linearized")]
    impact_map: String,
    /// Mode script "T:MODE [VX,VY] ..." (times in s since start); default "0:stand".
    #[arg(long)]
    script: Option<String>,
    /// Per-tick binary log (format in docs/controller.md).
    #[arg(long)]
    log: Option<PathBuf>,
    /// Controller configuration (YAML); default config/controller.yaml of the project.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Silence: no packet for this long is damping (ms). Lockstep simulators need more (5000).
    #[arg(long, default_value_t = 10.0)]
    timeout_ms: f64,
    /// Real time: the robot's clock is the wall clock (a real robot, `mtc sim serve --realtime`).
    #[arg(long)]
    realtime: bool,
    /// Stop after this long (s, controller time).
    #[arg(long)]
    duration: Option<f64>,
}

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

fn install_signals() {
    for s in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: on_signal is async-signal-safe (one atomic store); the handler's address
        // outlives the process.
        unsafe {
            libc::signal(s, on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t);
        }
    }
}

/// Tick durations, a histogram in µs (0..MAX).
struct Hist {
    bins: Vec<u64>,
    n: u64,
    max: f64,
}

impl Hist {
    const MAX: usize = 20000;
    fn new() -> Hist {
        Hist { bins: vec![0; Hist::MAX + 1], n: 0, max: 0.0 }
    }
    fn add(&mut self, us: f64) {
        let i = (us.max(0.0) as usize).min(Hist::MAX);
        self.bins[i] += 1;
        self.n += 1;
        self.max = self.max.max(us);
    }
    fn pct(&self, p: f64) -> f64 {
        let want = ((self.n as f64) * p).ceil().max(1.0) as u64;
        let mut acc = 0;
        for (i, c) in self.bins.iter().enumerate() {
            acc += c;
            if acc >= want {
                return i as f64 + 1.0;
            }
        }
        0.0
    }
}

fn parse_map(s: &str) -> Result<mtc::impact::ImpactMap> {
    use mtc::impact::ImpactMap;
    match s {
        "linearized" => Ok(ImpactMap::Linearized),
        "linearized-literal" => Ok(ImpactMap::LinearizedLiteral),
        "reduced-order" => Ok(ImpactMap::ReducedOrder),
        _ => Err(Error::bad(format!("--impact-map {s:?}: expected linearized, linearized-literal or reduced-order"))),
    }
}

pub fn run(a: Args) -> Result<()> {
    let terrain = mtc::terrain::find(&a.terrain).map_err(|e| Error::bad(format!("--terrain: {e}")))?;
    let velocity = match &a.speed {
        Some(s) => script::parse_velocity(s).ok_or_else(|| Error::bad(format!("--speed {s:?}: expected VX[,VY] in m/s")))?,
        None => [0.0, 0.0],
    };
    let map = parse_map(&a.impact_map)?;
    let entries = script::parse(a.script.as_deref().unwrap_or("0:stand"), velocity)?;
    let cfg_path = a.config.clone().unwrap_or_else(|| mtc_tools::project::root().join("config/controller.yaml"));
    let cfg =
        if a.config.is_some() || cfg_path.exists() { config::load(&cfg_path, terrain.name)? } else { mtc::controller::Config::default() };
    if !(a.timeout_ms.is_finite() && a.timeout_ms > 0.0) {
        return Err(Error::bad("--timeout-ms: expected a number > 0"));
    }
    if let Some(d) = a.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::bad("--duration: expected a number > 0 (s)"));
        }
    }
    let timeout = Duration::from_secs_f64(a.timeout_ms / 1000.0);
    let mut ctrl = Controller::new(terrain, cfg).map_err(|e| Error::bad(format!("--terrain {}: {e}", terrain.name)))?;
    ctrl.set_impact_map(map);
    let mut link =
        Link::connect(&a.bind, &a.robot, timeout).map_err(|e| Error::bad(format!("--robot {} / --bind {}: {e}", a.robot, a.bind)))?;
    let mut writer = match &a.log {
        Some(p) => {
            let header = json!({
                "columns": log::columns(), "record_f64": log::columns().len(), "dt": CONTROL_PERIOD_S,
                "terrain": terrain.name, "robot": a.robot, "realtime": a.realtime, "script": a.script, "impact_map": a.impact_map,
            });
            Some(log::Writer::create(p, &header).map_err(|e| Error::bad(format!("--log {}: {e}", p.display())))?)
        }
        None => None,
    };
    install_signals();
    eprintln!(
        "mtc run: controlling {} from {} (terrain {}, {})",
        a.robot,
        link.local_addr().map(|x| x.to_string()).unwrap_or_default(),
        terrain.name,
        if a.realtime { "realtime" } else { "lockstep" }
    );

    let fallback = UserCommand { mode: Mode::Damping, velocity };
    let wall0 = Instant::now();
    let mut hist = Hist::new();
    let mut ticks: u64 = 0;
    let mut n_packets: u64 = 0;
    let mut last_rx = Instant::now();
    let mut last_report = *ctrl.report();
    // sends first: damping (zero torques before any state)
    let _ = link.send(&ctrl.first_command());
    let mut log_err: Option<std::io::Error> = None;
    loop {
        if STOP.load(Ordering::SeqCst) {
            break;
        }
        let t = if a.realtime { wall0.elapsed().as_secs_f64() } else { n_packets as f64 * CONTROL_PERIOD_S };
        if a.duration.is_some_and(|d| t >= d) {
            break;
        }
        // wait for the next packet (polling with short sleeps; bad ones are handed to the tick)
        let got: Option<std::result::Result<(), Fault>> = match link.poll() {
            Ok(Some(_)) => Some(Ok(())),
            Ok(None) => None,
            Err(Fault::ForeignSender) | Err(Fault::Socket) => None,
            Err(f) => Some(Err(f)),
        };
        let Some(got) = got else {
            if last_rx.elapsed() > timeout {
                let (cmd, r) = ctrl.silence(t);
                let _ = link.send(&cmd);
                last_report = r;
                last_rx = Instant::now();
            } else {
                std::thread::sleep(Duration::from_micros(20));
            }
            continue;
        };
        last_rx = Instant::now();
        // lockstep: packet k describes the robot at k * 0.5 ms (the first is the spawn state)
        let t = if a.realtime { wall0.elapsed().as_secs_f64() } else { n_packets as f64 * CONTROL_PERIOD_S };
        n_packets += 1;
        let user = script::at(&entries, t, fallback);
        let state = *link.state();
        let input = got.map(|()| &state);
        let t0 = Instant::now();
        let (cmd, r) = ctrl.tick(input, t, &user);
        let us = t0.elapsed().as_secs_f64() * 1e6;
        let _ = link.send(&cmd);
        hist.add(us);
        ticks += 1;
        last_report = r;
        if let Some(w) = writer.as_mut() {
            if let Err(e) = w.push(&r, us, &input, &user) {
                log_err.get_or_insert(e);
            }
        }
    }
    // safe exit: one zero-torque command
    let _ = link.send(&mtc::robot_state::Command::default());
    if let Some(w) = writer {
        if let Some(e) = log_err {
            return Err(Error::failed(format!("--log: {e}")));
        }
        w.finish().map_err(|e| Error::failed(format!("--log: {e}")))?;
    }
    let s = link.stats();
    let r = &last_report;
    let mut events = serde_json::Map::new();
    for (n, c) in r.events.named() {
        events.insert(n.to_string(), c.into());
    }
    let summary = json!({
        "ticks": ticks,
        "t_s": r.t,
        "tick_us": {"p50": hist.pct(0.5), "p99": hist.pct(0.99), "max": hist.max},
        "tick_p99_us": hist.pct(0.99),
        "mode": r.mode.name(),
        "damping_reason": r.damping_reason.name(),
        "fell": r.fell,
        "faults": log::faults_json(&r.faults),
        "events": events,
        "link": {"sent": s.sent, "received": s.received, "lost": s.lost, "stale": s.stale,
                 "delay_mean_s": s.delay_mean(), "delay_max_s": s.delay_max, "faults": log::faults_json(&s.faults)},
        "pelvis_pos": r.estimate.pelvis_pos,
    });
    println!("{summary}");
    Ok(())
}
