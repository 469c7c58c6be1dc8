//! `mtc sim ...`: the MuJoCo simulator speaking Cassie's UDP protocol (Python package `sim/mtc_sim`).
//! Each subcommand execs `python -m mtc_sim ...`; `mtc bench sim` drives it over loopback UDP from Rust;
//! `mtc sim run` (cli/src/sim_run.rs) runs it against `mtc run`.
use clap::{Args as ClapArgs, Subcommand};
use mtc::cassie_udp::{self as udp, Header};
use mtc::link::Link;
use mtc_tools::error::{Error, Result};
use mtc_tools::project;
use mtc_tools::wire_json::{OutFrame, UserInFrame};
use std::io::{BufRead, BufReader, Read};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

/// Options shared by `serve` and `drop`: scene, model and perturbations.
#[derive(ClapArgs, Clone)]
pub struct SceneArgs {
    /// Scene name (`mtc sim scenes` lists them).
    #[arg(long, default_value = "flat")]
    pub(crate) scene: String,
    /// Seed for the scene's random terrain and the sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Robot MJCF (default generated/model/cassie.xml).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Motor command delay (ms; default the robot's, codegen/cassie.yaml: 6 ticks = 3 ms).
    #[arg(long)]
    delay_ms: Option<f64>,
    /// IMU noise scale (default 1: the robot's standard deviations, codegen/cassie.yaml; 0: none).
    #[arg(long)]
    noise: Option<f64>,
    /// Hidden model perturbations, seeded: mass=1.1,com_x=0.02,springs=0.8,friction=0.7,torque=0.9,imu_tilt_deg=1
    /// (a value may be LO~HI, drawn from the seed); in the log header, never on the wire.
    #[arg(long, value_name = "KEY=VAL,...", allow_hyphen_values = true)]
    perturb: Vec<String>,
    /// Constant IMU bias scale drawn from the seed (1: gyro 0.002 rad/s, accel 0.05 m/s^2 std).
    #[arg(long, default_value_t = 0.0)]
    bias: f64,
    /// Payload mass strapped on the pelvis (kg).
    #[arg(long, default_value_t = 0.0)]
    payload: f64,
    /// Terrain friction scale.
    #[arg(long, default_value_t = 1.0)]
    friction: f64,
    /// Push on the pelvis: T:FX,FY,FZ:DURATION (s, N in the world frame, s); repeatable.
    #[arg(long, value_name = "T:FX,FY,FZ:DUR", allow_hyphen_values = true)]
    push: Vec<String>,
    /// Safe torque off engaged from T0 to T1 (s; empty T1 = until the end); repeatable.
    #[arg(long, value_name = "T0:T1")]
    sto: Vec<String>,
    /// Start with safe torque off engaged (the --sto windows then release it).
    #[arg(long)]
    sto_on: bool,
    /// Constant radio channel value CH=VAL (VAL in [-1, 1]); repeatable.
    #[arg(long, value_name = "CH=VAL", allow_hyphen_values = true)]
    radio: Vec<String>,
    /// Scene parameter override KEY=VALUE (see `mtc sim scenes`); repeatable.
    #[arg(long, value_name = "KEY=VALUE", allow_hyphen_values = true)]
    param: Vec<String>,
    /// Start at this x (m) on the terrain (height found by a ray) instead of the scene's start pad.
    #[arg(long, allow_hyphen_values = true)]
    spawn_x: Option<f64>,
    /// Hang the robot: pelvis welded to the world at its spawn pose (a test gantry).
    #[arg(long)]
    gantry: bool,
    /// Write the per-step ground truth here (.npz) on exit.
    #[arg(long, value_name = "RUN.npz")]
    pub(crate) log: Option<PathBuf>,
}

impl SceneArgs {
    pub(crate) fn push_to(&self, c: &mut Command) {
        c.arg("--scene").arg(&self.scene).arg("--seed").arg(self.seed.to_string());
        if let Some(m) = &self.model {
            c.arg("--model").arg(m);
        }
        if let Some(d) = self.delay_ms {
            c.arg("--delay-ms").arg(d.to_string());
        }
        if let Some(n) = self.noise {
            c.arg("--noise").arg(n.to_string());
        }
        c.arg("--bias").arg(self.bias.to_string());
        c.arg("--payload").arg(self.payload.to_string()).arg("--friction").arg(self.friction.to_string());
        for (flag, list) in
            [("--push", &self.push), ("--sto", &self.sto), ("--radio", &self.radio), ("--param", &self.param), ("--perturb", &self.perturb)]
        {
            for v in list {
                c.arg(format!("{flag}={v}"));
            }
        }
        if self.sto_on {
            c.arg("--sto-on");
        }
        if self.gantry {
            c.arg("--gantry");
        }
        if let Some(x) = self.spawn_x {
            c.arg(format!("--spawn-x={x}"));
        }
        if let Some(l) = &self.log {
            c.arg("--log").arg(l);
        }
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Serve Cassie's UDP protocol: cassie_out_t to the last sender, cassie_user_in_t torques in.
    #[command(
        after_help = "Examples:\n  mtc sim serve --scene flat --lockstep\n  mtc sim serve --scene stairs-hw --realtime --log run.npz --push 2:0,80,0:0.2\n  mtc sim serve --scene flat --sto 1:1.5     # safe torque off from 1 s to 1.5 s\n  mtc sim serve --scene flat --seed 3 --perturb mass=1.1,com_x=0.02,springs=0.8,friction=0.7,torque=0.9,imu_tilt_deg=1 --log run.npz"
    )]
    Serve {
        #[command(flatten)]
        scene: SceneArgs,
        /// Address to listen on (port 0 picks a free one; the chosen port is printed on stderr).
        #[arg(long, default_value = "127.0.0.1:25000")]
        bind: String,
        /// One 0.5 ms step per command received, reply after the step (default).
        #[arg(long, conflicts_with = "realtime")]
        lockstep: bool,
        /// Step at 2 kHz on the wall clock, hold the last torque, zero it after 10 ms without a command.
        #[arg(long)]
        realtime: bool,
        /// Stop after this much simulated time (s).
        #[arg(long)]
        duration: Option<f64>,
        /// Spawn height of the robot's lowest point above the ground (m).
        #[arg(long, default_value_t = 0.0)]
        clearance: f64,
    },
    /// Closed loop: the simulator and `mtc run` over loopback UDP, then distance, falls, speed, tracking, toe torques, tick times, estimator errors, faults.
    Run(Box<crate::sim_run::RunArgs>),
    /// List the scenes and their parameters.
    #[command(after_help = "Example:\n  mtc sim scenes\n  mtc sim scenes --json")]
    Scenes {
        #[arg(long)]
        json: bool,
    },
    /// Summarise a ground-truth log: distance, speed, falls, stance-toe torque, impact torque jumps.
    #[command(after_help = "Example:\n  mtc sim metrics run.npz --json")]
    Metrics {
        log: PathBuf,
        #[arg(long)]
        json: bool,
        /// Pelvis height above the terrain under it (m) below which the robot counts as fallen.
        #[arg(long, default_value_t = 0.55)]
        fall_height: f64,
    },
    /// Drop the unpowered robot and report height over time, loop-closure violation, final pose.
    #[command(
        after_help = "Example:\n  mtc sim drop --scene flat --plot drop.png\n  mtc sim drop --scene stairs-hw --spawn-x 1.76 --duration 1 --json"
    )]
    Drop {
        #[command(flatten)]
        scene: SceneArgs,
        /// Simulated time (s).
        #[arg(long, default_value_t = 2.0)]
        duration: f64,
        /// Height of the lowest robot point above the ground at release (m).
        #[arg(long, default_value_t = 0.1)]
        height: f64,
        /// Also plot pelvis height and loop-closure violation over time (PNG).
        #[arg(long, value_name = "FILE.png")]
        plot: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Protocol round trip helper for the tests: JSON <-> datagram hex on stdin/stdout.
    #[command(hide = true)]
    PackTest {
        /// out-pack, out-unpack, in-pack, in-unpack, out-decode (to model coordinates) or
        /// in-encode (model-convention torques to the wire).
        what: String,
    },
}

fn exec(mut c: Command) -> Result<()> {
    let e = c.exec();
    Err(Error::failed(format!("cannot run {}: {e} (run scripts/setup)", project::python().display())))
}

pub fn run(a: Args) -> Result<()> {
    let mut c = project::python_module("mtc_sim");
    match a.cmd {
        Cmd::Serve { scene, bind, lockstep: _, realtime, duration, clearance } => {
            c.arg("serve");
            scene.push_to(&mut c);
            c.arg("--clearance").arg(clearance.to_string());
            c.arg("--bind").arg(bind).arg(if realtime { "--realtime" } else { "--lockstep" });
            if let Some(d) = duration {
                c.arg("--duration").arg(d.to_string());
            }
            exec(c)
        }
        Cmd::Scenes { json } => {
            c.arg("scenes");
            if json {
                c.arg("--json");
            }
            exec(c)
        }
        Cmd::Metrics { log, json, fall_height } => {
            c.arg("metrics").arg(log).arg("--fall-height").arg(fall_height.to_string());
            if json {
                c.arg("--json");
            }
            exec(c)
        }
        Cmd::Drop { scene, duration, height, plot, json } => {
            c.arg("drop");
            scene.push_to(&mut c);
            c.arg("--duration").arg(duration.to_string()).arg("--height").arg(height.to_string());
            if let Some(p) = plot {
                c.arg("--plot").arg(p);
            }
            if json {
                c.arg("--json");
            }
            exec(c)
        }
        Cmd::PackTest { what } => pack_test(&what),
        Cmd::Run(r) => crate::sim_run::run(*r),
    }
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

fn unhex(s: &str) -> Result<Vec<u8>> {
    let s = s.trim();
    if s.len() % 2 != 0 {
        return Err(Error::bad("stdin: odd number of hex digits"));
    }
    (0..s.len() / 2).map(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).map_err(|_| Error::bad("stdin: not hex"))).collect()
}

fn pack_test(what: &str) -> Result<()> {
    let mut input = String::new();
    std::io::stdin().read_to_string(&mut input).map_err(|e| Error::failed(format!("stdin: {e}")))?;
    let bad = |e: serde_json::Error| Error::bad(format!("stdin: {e}"));
    let size = |e: mtc::Fault| Error::bad(format!("stdin: {e}"));
    match what {
        "out-pack" => {
            let f: OutFrame = serde_json::from_str(&input).map_err(bad)?;
            let mut d = [0u8; udp::OUT_DATAGRAM_LEN];
            udp::pack_out_datagram(Header { seq: f.seq, ack: f.ack }, &f.data, &mut d);
            println!("{}", hex(&d));
        }
        "out-unpack" => {
            let (h, s) = udp::unpack_out_datagram(&unhex(&input)?).map_err(size)?;
            println!("{}", serde_json::to_string(&OutFrame { seq: h.seq, ack: h.ack, data: s }).map_err(bad)?);
        }
        "in-pack" => {
            let f: UserInFrame = serde_json::from_str(&input).map_err(bad)?;
            let mut d = [0u8; udp::USER_IN_DATAGRAM_LEN];
            udp::pack_user_in_datagram(Header { seq: f.seq, ack: f.ack }, &f.data, &mut d);
            println!("{}", hex(&d));
        }
        "in-unpack" => {
            let (h, u) = udp::unpack_user_in_datagram(&unhex(&input)?).map_err(size)?;
            println!("{}", serde_json::to_string(&UserInFrame { seq: h.seq, ack: h.ack, data: u }).map_err(bad)?);
        }
        "out-decode" => {
            // the controller's view: the robot's convention decoded into model coordinates
            let s = udp::decode(&unhex(&input)?).map_err(size)?;
            println!("{}", mtc_tools::wire_json::robot_state_json(&s));
        }
        "in-encode" => {
            let f: mtc_tools::wire_json::CommandFrame = serde_json::from_str(&input).map_err(bad)?;
            let mut d = [0u8; udp::USER_IN_DATAGRAM_LEN];
            let cmd = udp::Command { torque: f.torque, telemetry: f.telemetry };
            let clamped = udp::encode(&cmd, Header { seq: f.seq, ack: f.ack }, &mut d).map_err(size)?;
            println!("{} {}", hex(&d), if clamped { "clamped" } else { "ok" });
        }
        _ => {
            return Err(Error::bad(format!(
                "pack-test {what:?}: expected out-pack, out-unpack, in-pack, in-unpack, out-decode or in-encode"
            )))
        }
    }
    Ok(())
}

/// `mtc bench sim`: lockstep over loopback UDP with a PD controller in this process.
#[derive(ClapArgs)]
#[command(after_help = "Example:\n  mtc bench sim\n  mtc bench sim --steps 10000 --scene flat")]
pub struct BenchArgs {
    /// Timed lockstep steps (0.5 ms each), after 200 warm-up steps.
    #[arg(long, default_value_t = 6000)]
    steps: usize,
    #[arg(long, default_value = "flat")]
    scene: String,
    /// Robot MJCF (default generated/model/cassie.xml).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Independent runs (a fresh simulator each); the last line reports the best (on a shared VM
    /// the host's speed varies from run to run: `mj_step` alone 46-76 us on ours).
    #[arg(long, default_value_t = 5)]
    repeat: usize,
    /// Poll for the reply this long (us) before blocking, like a controller that spins between ticks.
    #[arg(long, default_value_t = 200)]
    spin_us: u64,
}

pub fn bench(a: BenchArgs) -> Result<()> {
    if a.steps < 100 || a.repeat == 0 {
        return Err(Error::bad("--steps must be >= 100 and --repeat >= 1"));
    }
    let mut factors = Vec::new();
    for r in 0..a.repeat {
        eprintln!("mtc bench sim: run {}/{}", r + 1, a.repeat);
        factors.push(bench_once(&a)?);
    }
    let list: Vec<String> = factors.iter().map(|f| format!("{f:.2}")).collect();
    let best = factors.iter().cloned().fold(0.0, f64::max);
    let mut sorted = factors.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    println!(
        "realtime factors of the {} runs: {} (median {median:.2}; the machine is shared: the best run is the least disturbed)",
        a.repeat,
        list.join(", ")
    );
    println!("realtime_factor: {best:.2}");
    Ok(())
}

/// One lockstep run: simulated time / wall time.
fn bench_once(a: &BenchArgs) -> Result<f64> {
    let fail = |what: &str, e: std::io::Error| Error::failed(format!("{what}: {e}"));
    let warm = 200usize;
    let total = warm + a.steps;
    let mut c = project::python_module("mtc_sim");
    c.arg("serve").arg("--scene").arg(&a.scene).arg("--lockstep").arg("--bind").arg("127.0.0.1:0");
    c.arg("--duration").arg(format!("{}", total as f64 * 0.0005));
    if let Some(m) = &a.model {
        c.arg("--model").arg(m);
    }
    let mut child = c.stderr(Stdio::piped()).spawn().map_err(|e| fail("cannot start the simulator", e))?;
    let mut err = BufReader::new(child.stderr.take().ok_or_else(|| Error::failed("no stderr"))?);
    let mut line = String::new();
    let port = loop {
        line.clear();
        if err.read_line(&mut line).map_err(|e| fail("simulator", e))? == 0 {
            let _ = child.wait();
            return Err(Error::failed("the simulator exited before serving (see above)"));
        }
        if let Some(p) = line.trim().strip_prefix("mtc sim: serving ").and_then(|r| r.split(':').nth(1)) {
            break p
                .split_whitespace()
                .next()
                .unwrap_or("")
                .parse::<u16>()
                .map_err(|_| Error::failed(format!("bad ready line {line:?}")))?;
        }
        eprint!("{line}");
    };
    let mut link = Link::connect("127.0.0.1:0", ("127.0.0.1", port), Duration::from_secs(5)).map_err(|e| fail("bind", e))?;
    link.set_spin(Duration::from_micros(a.spin_us));
    let mut cmd = udp::Command::default();
    // the pose to hold, in model coordinates (decoded from the robot's convention by the link)
    let mut q0: Option<[[f64; 7]; 2]> = None;
    let mut rtt = Vec::with_capacity(a.steps);
    let (kp, kd) = (100.0, 4.0);
    let mut t_start = Instant::now();
    for k in 0..total {
        if k == warm {
            t_start = Instant::now();
        }
        link.send(&cmd).map_err(|e| Error::failed(format!("send: {e}")))?;
        let s = *link.receive(Duration::from_secs(5)).map_err(|e| Error::failed(format!("no reply from the simulator: {e}")))?;
        if k >= warm {
            rtt.push(link.stats().delay_last);
        }
        let q0 = *q0.get_or_insert(s.q);
        for (i, t) in cmd.torque.iter_mut().enumerate() {
            let (leg, j) = (i / 5, udp::MOTOR_JOINT[i % 5]);
            *t = kp * (q0[leg][j] - s.q[leg][j]) - kd * s.qd[leg][j];
        }
    }
    let wall = t_start.elapsed().as_secs_f64();
    let mut stats = String::new();
    let _ = child.wait();
    let _ = err.read_to_string(&mut stats);
    let stats = stats
        .lines()
        .find_map(|l| l.strip_prefix("mtc sim: stats "))
        .and_then(|j| serde_json::from_str::<serde_json::Value>(j).ok())
        .unwrap_or_default();
    let (physics, cpu, mj) =
        (stats["physics_us_per_step"].as_f64(), stats["cpu_us_per_step"].as_f64(), stats["mj_step_us_per_step"].as_f64());
    rtt.sort_by(|a, b| a.total_cmp(b));
    let sim_time = a.steps as f64 * 0.0005;
    println!("scene: {}  steps: {}  simulated: {:.2} s  wall: {:.3} s", a.scene, a.steps, sim_time, wall);
    println!("round trip (send, step, reply): median {:.1} us, p99 {:.1} us", rtt[rtt.len() / 2] * 1e6, rtt[rtt.len() * 99 / 100] * 1e6);
    if let Some(p) = physics {
        println!("simulator step incl. sensors (server side): {p:.1} us, {:.0}% of the round trip", 100.0 * p * 1e-6 / rtt[rtt.len() / 2]);
    }
    if let (Some(p), Some(m)) = (physics, mj) {
        // a ratio of two times measured in the same run: less sensitive to the machine's load than either
        println!("of which mj_step {m:.1} us; step / mj_step: {:.2} (the motor, encoder and IMU models: {:.1} us)", p / m, p - m);
    }
    if let Some(c) = cpu {
        // CPU time, not wall time: less sensitive to the other processes of a shared machine
        println!("cpu_us_per_step (simulator process, user + system, incl. its UDP calls): {c:.1}");
    }
    let st = link.stats();
    println!(
        "lost replies: {}; stale replies (ack not the last command): {}; link faults: {} (out of range: {}, as the robot's joint ranges)",
        st.lost,
        st.stale,
        st.faults.total(),
        st.faults.of(mtc::Fault::OutOfRange(""))
    );
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "machine load average (1 min): {} on {} cores; from the median round trip: {:.2}x",
        load.split_whitespace().next().unwrap_or("?"),
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0),
        0.0005 / rtt[rtt.len() / 2]
    );
    println!("run realtime factor: {:.2}", sim_time / wall);
    Ok(sim_time / wall)
}
