//! `mtc sim run`: the closed loop as two processes over real UDP on loopback: the simulator
//! (`python -m mtc_sim serve --lockstep`, a free port) and the controller (`mtc run`, this same
//! binary), stopped together at the end, on an error of either, and on Ctrl-C/SIGTERM (forwarded
//! as SIGTERM, so both write their logs; SIGKILL after a grace period; `PR_SET_PDEATHSIG` makes the
//! kernel end them if this process dies). Then the metrics (`python -m mtc_sim closed-loop`, see
//! `sim/mtc_sim/closed_loop.py`) from the simulator's ground-truth log, the controller's log and
//! the controller's exit summary.
//!
//! Files: with `--log RUN.npz` the ground truth is `RUN.npz`, the controller's log `RUN.ctrl.mtclog` (docs/controller.md)
//! and the two exit summaries `RUN.summary.json`; without it they go to a temporary folder that is
//! removed at the end.
use crate::sim::SceneArgs;
use clap::Args as ClapArgs;
use mtc_tools::error::{Error, Result};
use mtc_tools::project;
use std::io::{BufRead, BufReader, Read};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Set by the SIGINT/SIGTERM handler.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// How long a child gets to write its log after SIGTERM before SIGKILL.
const GRACE: Duration = Duration::from_secs(20);

/// How long the simulator gets to finish by itself (its last steps and its log) once the
/// controller has ended normally.
const FINISH: Duration = Duration::from_secs(180);

/// Wall time without one simulated second of progress after which the run counts as stuck (a
/// controller that stopped sending: the lockstep simulator waits for ever) and is stopped.
const STALL: Duration = Duration::from_secs(300);

#[derive(ClapArgs)]
#[command(
    after_help = "Examples:\n  mtc sim run --scene flat --duration 3 --script \"0:stand\"\n  mtc sim run --scene flat --duration 4 --script \"0:stand 1:march 2:walk 0.5,0\" --log /tmp/walk.npz --plot /tmp/walk.png --json\n  mtc sim run --scene flat --gantry --duration 2 --script \"0:stand 0.5:march\""
)]
pub struct RunArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Simulated time (s).
    #[arg(long, default_value_t = 10.0)]
    duration: f64,
    /// The controller's script, e.g. "0:stand 2:march 4:walk 0.5,0 25:stand" (times in s); see `mtc run --help`.
    #[arg(long)]
    script: Option<String>,
    /// Commanded velocity VX[,VY] (m/s; `mtc run --speed`).
    #[arg(long, value_name = "VX[,VY]", allow_hyphen_values = true)]
    speed: Option<String>,
    /// Impact map of the MPC (`mtc run --impact-map`: linearized, linearized-literal, reduced-order).
    #[arg(long)]
    impact_map: Option<String>,
    /// The controller's terrain (default: the scene's name when a terrain of that name is compiled in, else flat).
    #[arg(long)]
    terrain: Option<String>,
    /// Controller configuration (YAML; default config/controller.yaml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// One more argument for `mtc run` (repeatable, passed as is after the ones above).
    #[arg(long, value_name = "ARG", allow_hyphen_values = true)]
    controller_arg: Vec<String>,
    /// Print the metrics as one JSON object.
    #[arg(long)]
    json: bool,
    /// Plot outputs vs references and the toe torques around impacts (PNG).
    #[arg(long, value_name = "OUT.png")]
    plot: Option<PathBuf>,
}

/// The controller's terrain for a scene: the scene's own when compiled in, else flat ground.
fn terrain_of(scene: &str) -> &str {
    if mtc::terrain::find(scene).is_ok() {
        scene
    } else {
        "flat"
    }
}

/// The files of one run.
struct Files {
    truth: PathBuf,
    ctrl: PathBuf,
    summary: PathBuf,
    tmp: Option<PathBuf>,
}

impl Files {
    fn new(log: Option<&Path>) -> Result<Files> {
        match log {
            Some(p) => {
                let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
                if !dir.is_dir() {
                    return Err(Error::bad(format!("--log {}: folder {} does not exist", p.display(), dir.display())));
                }
                let stem = p.with_extension("");
                let with = |ext: &str| PathBuf::from(format!("{}.{ext}", stem.display()));
                Ok(Files { truth: p.to_path_buf(), ctrl: with("ctrl.mtclog"), summary: with("summary.json"), tmp: None })
            }
            None => {
                let dir = std::env::temp_dir().join(format!("mtc-sim-run-{}", std::process::id()));
                std::fs::create_dir_all(&dir).map_err(|e| Error::failed(format!("{}: {e}", dir.display())))?;
                Ok(Files { truth: dir.join("truth.npz"), ctrl: dir.join("ctrl.mtclog"), summary: dir.join("summary.json"), tmp: Some(dir) })
            }
        }
    }
}

impl Drop for Files {
    fn drop(&mut self) {
        if let Some(d) = &self.tmp {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

/// A child process that dies with us (`PR_SET_PDEATHSIG`).
fn spawn(mut c: Command, what: &str) -> Result<Child> {
    // SAFETY: prctl(PR_SET_PDEATHSIG) is async-signal-safe and touches no memory of the parent;
    // it only asks the kernel to send SIGTERM to the child when this process exits.
    unsafe {
        c.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
            Ok(())
        });
    }
    c.spawn().map_err(|e| Error::failed(format!("cannot start {what}: {e}")))
}

fn terminate(c: &Child) {
    // SAFETY: kill(2) on the pid of our own child (not yet reaped, so the pid is still ours).
    unsafe {
        libc::kill(c.id() as libc::pid_t, libc::SIGTERM);
    }
}

/// Waits for `c` until `deadline`, then SIGKILLs it.
fn reap(c: &mut Child, deadline: Instant) -> Option<ExitStatus> {
    loop {
        if let Ok(Some(s)) = c.try_wait() {
            return Some(s);
        }
        if Instant::now() >= deadline {
            let _ = c.kill();
            return c.wait().ok();
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The simulator's port from its ready line `mtc sim: serving SCENE on HOST:PORT (MODE)`.
fn ready_port(line: &str) -> Option<u16> {
    let rest = line.trim().strip_prefix("mtc sim: serving ")?;
    let addr = rest.split(" on ").nth(1)?.split_whitespace().next()?;
    addr.rsplit(':').next()?.parse().ok()
}

pub fn run(a: RunArgs) -> Result<()> {
    if !(a.duration > 0.0 && a.duration.is_finite()) {
        return Err(Error::bad(format!("--duration {}: must be a positive number of seconds", a.duration)));
    }
    for (flag, p) in [("--plot", &a.plot), ("--config", &a.config)] {
        if let Some(p) = p {
            let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            if flag == "--plot" && !dir.is_dir() {
                return Err(Error::bad(format!("--plot {}: folder {} does not exist", p.display(), dir.display())));
            }
            if flag == "--config" && !p.is_file() {
                return Err(Error::bad(format!("--config {}: no such file", p.display())));
            }
        }
    }
    let terrain = a.terrain.clone().unwrap_or_else(|| terrain_of(&a.scene.scene).to_string());
    let files = Files::new(a.scene.log.as_deref())?;
    for f in [&files.truth, &files.ctrl, &files.summary] {
        let _ = std::fs::remove_file(f); // no stale log of an earlier run read as this one's
    }
    // SAFETY: installs a handler that only stores to an atomic (async-signal-safe).
    unsafe {
        libc::signal(libc::SIGINT, on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t);
        libc::signal(libc::SIGTERM, on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t);
    }

    // the simulator, lockstep on a free port
    let mut sim_cmd = project::python_module("mtc_sim");
    sim_cmd.arg("serve");
    let mut scene = a.scene.clone();
    scene.log = Some(files.truth.clone());
    scene.push_to(&mut sim_cmd);
    sim_cmd.args(["--bind", "127.0.0.1:0", "--lockstep", "--progress", "1"]);
    sim_cmd.arg("--duration").arg(a.duration.to_string());
    sim_cmd.stderr(Stdio::piped()).stdout(Stdio::null()).stdin(Stdio::null());
    let t_wall = Instant::now();
    let mut sim = spawn(sim_cmd, "the simulator (run scripts/setup)")?;
    let mut err = BufReader::new(sim.stderr.take().ok_or_else(|| Error::failed("simulator: no stderr"))?);
    let mut line = String::new();
    let mut refused: Option<String> = None;
    let port = loop {
        line.clear();
        let n = err.read_line(&mut line).unwrap_or(0);
        if n == 0 {
            let st = reap(&mut sim, Instant::now() + GRACE);
            return Err(match (st.and_then(|s| s.code()), refused) {
                (Some(2), Some(m)) => Error::bad(m),
                (Some(2), None) => Error::bad("the simulator refused its options"),
                _ => Error::failed("the simulator exited before serving (see above)"),
            });
        }
        if let Some(m) = line.trim_end().strip_prefix("mtc: error: ") {
            refused = Some(m.to_string());
            continue;
        }
        if let Some(p) = ready_port(&line) {
            break p;
        }
        eprint!("{line}");
    };
    // the rest of the simulator's stderr: progress lines shown, its stats kept
    let sim_stats = Arc::new(Mutex::new(None::<String>));
    let stats_in = Arc::clone(&sim_stats);
    let progress_ms = Arc::new(std::sync::atomic::AtomicU64::new(0)); // wall ms of the last progress line
    let progress_in = Arc::clone(&progress_ms);
    let duration = a.duration;
    let err_thread = std::thread::spawn(move || {
        for l in err.lines().map_while(std::result::Result::ok) {
            if let Some(j) = l.strip_prefix("mtc sim: stats ") {
                if let Ok(mut s) = stats_in.lock() {
                    *s = Some(j.to_string());
                }
            } else if let Some(t) = l.strip_prefix("mtc sim: t=").and_then(|r| r.trim_end_matches(" s").parse::<f64>().ok()) {
                let wall = t_wall.elapsed().as_secs_f64();
                progress_in.store(t_wall.elapsed().as_millis() as u64, Ordering::SeqCst);
                let eta = if t > 0.0 { wall * (duration - t).max(0.0) / t } else { 0.0 };
                eprintln!("mtc sim run: t = {t:.1} / {duration:.1} s simulated, {wall:.0} s wall, ETA {eta:.0} s");
            } else {
                eprintln!("{l}");
            }
        }
    });

    // the controller
    let exe = std::env::current_exe().map_err(|e| Error::failed(format!("cannot find the mtc binary: {e}")))?;
    let mut ctrl_cmd = Command::new(exe);
    ctrl_cmd.arg("run").arg("--robot").arg(format!("127.0.0.1:{port}")).args(["--bind", "127.0.0.1:0"]);
    ctrl_cmd.args(["--timeout-ms", "5000", "--terrain", &terrain]).arg("--log").arg(&files.ctrl);
    // the robot's clock in lockstep: packet k is t = k * 0.5 ms; the simulator answers
    // duration / 0.5 ms commands, so the controller stops after its last packet (half a tick early
    // against rounding) instead of waiting for one more (a silence)
    ctrl_cmd.arg(format!("--duration={}", a.duration - 0.5 * mtc::robot::CONTROL_PERIOD_S));
    for (flag, v) in [("--script", &a.script), ("--speed", &a.speed), ("--impact-map", &a.impact_map)] {
        if let Some(v) = v {
            ctrl_cmd.arg(format!("{flag}={v}"));
        }
    }
    if let Some(c) = &a.config {
        ctrl_cmd.arg("--config").arg(c);
    }
    ctrl_cmd.args(&a.controller_arg);
    ctrl_cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).stdin(Stdio::null());
    let mut ctrl = match spawn(ctrl_cmd, "the controller (mtc run)") {
        Ok(c) => c,
        Err(e) => {
            terminate(&sim);
            reap(&mut sim, Instant::now() + GRACE);
            return Err(e);
        }
    };
    let mut out = ctrl.stdout.take().ok_or_else(|| Error::failed("controller: no stdout"))?;
    let out_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    // the controller's stderr passed through, except its one bad-input line (reported as ours)
    let cerr = BufReader::new(ctrl.stderr.take().ok_or_else(|| Error::failed("controller: no stderr"))?);
    let ctrl_refused = Arc::new(Mutex::new(None::<String>));
    let refused_in = Arc::clone(&ctrl_refused);
    let cerr_thread = std::thread::spawn(move || {
        for l in cerr.lines().map_while(std::result::Result::ok) {
            match l.strip_prefix("mtc: error: ") {
                Some(m) => {
                    if let Ok(mut r) = refused_in.lock() {
                        *r = Some(m.to_string());
                    }
                }
                None => eprintln!("{l}"),
            }
        }
    });

    // The controller stops by itself after the simulated duration (its --duration, on the robot's
    // clock), the simulator too (it then writes its log: it is given FINISH for that before a
    // SIGTERM, which would kill it while it writes). A failed controller, a simulator that ended,
    // a signal or a stall end the other at once.
    let (mut sim_st, mut ctrl_st) = (None, None);
    let (mut sim_term, mut ctrl_term): (Option<Instant>, Option<Instant>) = (None, None);
    let mut sim_wait: Option<Instant> = None;
    let mut interrupted = false;
    let mut stalled = false;
    while sim_st.is_none() || ctrl_st.is_none() {
        if sim_st.is_none() {
            sim_st = sim.try_wait().ok().flatten();
        }
        if ctrl_st.is_none() {
            ctrl_st = ctrl.try_wait().ok().flatten();
        }
        if INTERRUPTED.load(Ordering::SeqCst) && !interrupted {
            interrupted = true;
            eprintln!("mtc sim run: interrupted, stopping the simulator and the controller");
        }
        let since = t_wall.elapsed().saturating_sub(Duration::from_millis(progress_ms.load(Ordering::SeqCst)));
        if !interrupted && sim_wait.is_none() && since > STALL {
            stalled = true;
            interrupted = true;
            eprintln!("mtc sim run: no simulated progress for {} s (is the controller sending?), stopping both", STALL.as_secs());
        }
        let now = Instant::now();
        let stop_ctrl = interrupted || sim_st.is_some();
        if stop_ctrl && ctrl_st.is_none() && ctrl_term.is_none() {
            terminate(&ctrl);
            ctrl_term = Some(now);
        }
        if ctrl_st.is_some() && sim_st.is_none() && sim_wait.is_none() {
            let ok = ctrl_st.and_then(|s| s.code()) == Some(0);
            sim_wait = Some(if ok && !interrupted { now + FINISH } else { now });
        }
        let stop_sim = interrupted || sim_wait.is_some_and(|w| now >= w);
        if stop_sim && sim_st.is_none() && sim_term.is_none() {
            terminate(&sim);
            sim_term = Some(now);
        }
        if let Some(t) = ctrl_term.filter(|t| ctrl_st.is_none() && now >= *t + GRACE) {
            ctrl_st = reap(&mut ctrl, t + GRACE);
        }
        if let Some(t) = sim_term.filter(|t| sim_st.is_none() && now >= *t + GRACE) {
            sim_st = reap(&mut sim, t + GRACE);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = err_thread.join();
    let _ = cerr_thread.join();
    let ctrl_out = out_thread.join().unwrap_or_default();
    let ctrl_refused = ctrl_refused.lock().ok().and_then(|s| s.clone());
    let sim_stats = sim_stats.lock().ok().and_then(|s| s.clone());
    let ctrl_summary = ctrl_out.lines().rev().find(|l| l.trim_start().starts_with('{')).map(str::to_string);
    match (ctrl_st.and_then(|s| s.code()), ctrl_refused) {
        (Some(2), m) => return Err(Error::bad(format!("mtc run: {}", m.unwrap_or_else(|| "refused its options".into())))),
        (Some(c), Some(m)) if c != 0 => eprintln!("mtc sim run: the controller failed: {m}"),
        _ => {}
    }
    let summary = format!(
        "{{\"controller\": {}, \"simulator\": {}, \"controller_exit\": {}, \"simulator_exit\": {}, \"interrupted\": {}, \"wall_s\": {}}}",
        ctrl_summary.as_deref().unwrap_or("null"),
        sim_stats.as_deref().unwrap_or("null"),
        ctrl_st.and_then(|s| s.code()).map_or("null".to_string(), |c| c.to_string()),
        sim_st.and_then(|s| s.code()).map_or("null".to_string(), |c| c.to_string()),
        interrupted,
        t_wall.elapsed().as_secs_f64()
    );
    project::write_atomic(&files.summary, summary.as_bytes())?;
    if !files.truth.is_file() {
        return Err(Error::failed("the simulator wrote no ground-truth log (see above)"));
    }

    // the metrics
    let mut m = project::python_module("mtc_sim");
    m.arg("closed-loop").arg(&files.truth).arg("--ctrl").arg(&files.ctrl).arg("--summary").arg(&files.summary);
    m.arg("--terrain").arg(&terrain);
    if let Some(s) = &a.script {
        m.arg(format!("--script={s}"));
    }
    if let Some(s) = &a.speed {
        m.arg(format!("--speed={s}"));
    }
    if a.json {
        m.arg("--json");
    }
    if let Some(p) = &a.plot {
        m.arg("--plot").arg(p);
    }
    if files.tmp.is_none() {
        m.arg("--files");
    }
    let st = m.status().map_err(|e| Error::failed(format!("cannot run the metrics ({}): {e}", project::python().display())))?;
    if !st.success() {
        return Err(Error::failed("the metrics failed (see above)"));
    }
    if stalled {
        return Err(Error::failed(format!("stopped: no simulated progress for {} s", STALL.as_secs())));
    }
    if interrupted {
        return Err(Error::failed("interrupted"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ready_line() {
        assert_eq!(ready_port("mtc sim: serving flat on 127.0.0.1:40123 (lockstep)\n"), Some(40123));
        assert_eq!(ready_port("mtc sim: t=1.0 s"), None);
    }
}
