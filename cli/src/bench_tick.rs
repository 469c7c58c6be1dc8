//! `mtc bench tick`: the controller's tick (`mtc::controller::Controller::tick`) replayed on the
//! inputs recorded from a walk (the `raw.*` columns of an `mtc run --log` file, docs/controller.md),
//! in this process, timed tick by tick; prints p50/p99/max per run and, last, `tick_p99_us: X`
//! (the median of the runs' wall-clock p99; each run also shows the tick's thread CPU time, which
//! leaves out the preemption of a shared machine). Without `--log` it records its own walk first, deterministically:
//! `mtc sim run --scene flat --seed 0 --duration 8 --script "0:stand 1:march 2:walk 0.5,0"` (a
//! temporary folder). A figure, never an assertion: the target is p99 <= 100 us.
use clap::Args as ClapArgs;
use mtc::controller::{Controller, Mode, UserCommand};
use mtc_tools::error::{Error, Result};
use mtc_tools::project;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::run::{config, log};

/// The walk `mtc bench tick` records when no `--log` is given.
pub const WALK_SCRIPT: &str = "0:stand 1:march 2:walk 0.5,0";

#[derive(ClapArgs)]
#[command(
    after_help = "Examples:\n  mtc sim run --scene flat --duration 4 --script \"0:stand 1:march 2:walk 0.5,0\" --log /tmp/walk.npz --plot /tmp/walk.png --json\n  mtc bench tick --log /tmp/walk.ctrl.mtclog"
)]
pub struct TickArgs {
    /// A controller log (`mtc run --log`, or RUN.ctrl.mtclog of `mtc sim run --log RUN.npz`); without it an 8 s walk is recorded first.
    #[arg(long, value_name = "FILE")]
    log: Option<PathBuf>,
    /// Replays of the whole log (each with a fresh controller).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Controller configuration (YAML; default config/controller.yaml).
    #[arg(long)]
    config: Option<PathBuf>,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// This thread's CPU time (s): what the tick costs without the preemption a shared machine adds.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec into the valid, exclusively borrowed `ts`.
    unsafe {
        libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts);
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn record_walk(dir: &Path) -> Result<PathBuf> {
    let exe = std::env::current_exe().map_err(|e| Error::failed(format!("cannot find the mtc binary: {e}")))?;
    let truth = dir.join("walk.npz");
    eprintln!("mtc bench tick: recording a walk (mtc sim run --scene flat --seed 0 --duration 8 --script \"{WALK_SCRIPT}\")");
    let st = std::process::Command::new(exe)
        .args(["sim", "run", "--scene", "flat", "--seed", "0", "--duration", "8", "--json"])
        .arg(format!("--script={WALK_SCRIPT}"))
        .arg("--log")
        .arg(&truth)
        .stdout(std::process::Stdio::null())
        .status()
        .map_err(|e| Error::failed(format!("cannot run mtc sim run: {e}")))?;
    let ctrl = dir.join("walk.ctrl.mtclog");
    if !st.success() || !ctrl.is_file() {
        return Err(Error::failed("mtc sim run did not record a controller log (see above)"));
    }
    Ok(ctrl)
}

pub fn run(a: TickArgs) -> Result<()> {
    if a.repeat == 0 {
        return Err(Error::bad("--repeat must be >= 1"));
    }
    let tmp = std::env::temp_dir().join(format!("mtc-bench-tick-{}", std::process::id()));
    let path = match &a.log {
        Some(p) => p.clone(),
        None => {
            std::fs::create_dir_all(&tmp).map_err(|e| Error::failed(format!("{}: {e}", tmp.display())))?;
            record_walk(&tmp)?
        }
    };
    let r = replay(&path, &a);
    if a.log.is_none() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    r
}

fn replay(path: &Path, a: &TickArgs) -> Result<()> {
    let lg = log::read(path)?;
    let head = std::fs::read(path).map_err(|e| Error::bad(format!("{}: {e}", path.display())))?;
    let nl = head.iter().position(|&b| b == b'\n').unwrap_or(0);
    let header: serde_json::Value = std::str::from_utf8(&head[..nl])
        .ok()
        .and_then(|h| h.strip_prefix("MTCLOG 1 "))
        .and_then(|j| serde_json::from_str(j).ok())
        .unwrap_or(serde_json::Value::Null);
    let terrain_name = header["terrain"].as_str().unwrap_or("flat").to_string();
    let terrain = mtc::terrain::find(&terrain_name).map_err(|e| Error::bad(format!("{}: terrain: {e}", path.display())))?;
    let col = |name: &str| lg.col(name).ok_or_else(|| Error::bad(format!("{}: no column {name} (not an mtc run log?)", path.display())));
    let (c_t, c_fault, c_mode, c_vx, c_vy, raw0) =
        (col("t")?, col("input_fault")?, col("cmd.mode")?, col("cmd.vx")?, col("cmd.vy")?, col("raw.q.left.hip_roll")?);
    let cfg_path = a.config.clone().unwrap_or_else(|| project::root().join("config/controller.yaml"));
    let cfg =
        if a.config.is_some() || cfg_path.exists() { config::load(&cfg_path, terrain.name)? } else { mtc::controller::Config::default() };
    let recs: Vec<&[f64]> = lg.records().collect();
    if recs.is_empty() {
        return Err(Error::bad(format!("{}: no ticks", path.display())));
    }
    // the inputs, decoded once (the replay times the tick alone)
    let inputs: Vec<_> = recs.iter().map(|r| log::state_of(r, raw0, r[c_fault])).collect();
    let cmds: Vec<UserCommand> = recs
        .iter()
        .map(|r| UserCommand { mode: Mode::ALL.get(r[c_mode] as usize).copied().unwrap_or(Mode::Damping), velocity: [r[c_vx], r[c_vy]] })
        .collect();
    let walking = cmds.iter().filter(|c| c.mode == Mode::Walk).count();
    println!(
        "log: {} ({} ticks, {:.2} s; {} with walk asked for; terrain {})",
        path.display(),
        recs.len(),
        recs.len() as f64 * mtc::robot::CONTROL_PERIOD_S,
        walking,
        terrain.name
    );
    let mut p99s = Vec::new();
    for k in 0..a.repeat {
        let mut ctrl = Box::new(Controller::new(terrain, cfg).map_err(|e| Error::failed(format!("controller: {e}")))?);
        let mut us = Vec::with_capacity(recs.len());
        let mut by_mode: [Vec<f64>; 4] = Default::default();
        let mut cpu = Vec::with_capacity(recs.len());
        for ((r, input), cmd) in recs.iter().zip(&inputs).zip(&cmds) {
            let c0 = thread_cpu_s();
            let t0 = Instant::now();
            let (_, rep) = black_box(ctrl.tick(input.as_ref().map_err(|e| *e), r[c_t], cmd));
            let d = t0.elapsed().as_secs_f64() * 1e6;
            cpu.push((thread_cpu_s() - c0) * 1e6);
            us.push(d);
            by_mode[usize::from(rep.mode.index()).min(3)].push(d);
        }
        us.sort_by(f64::total_cmp);
        let (p50, p99, max) = (percentile(&us, 0.5), percentile(&us, 0.99), us[us.len() - 1]);
        let mut modes = String::new();
        for (m, v) in Mode::ALL.iter().zip(by_mode.iter_mut()) {
            if !v.is_empty() {
                v.sort_by(f64::total_cmp);
                modes += &format!("; {} {} ticks p50 {:.1} p99 {:.1}", m.name(), v.len(), percentile(v, 0.5), percentile(v, 0.99));
            }
        }
        cpu.sort_by(f64::total_cmp);
        println!(
            "run {}/{}: tick p50 {p50:.1} us, p99 {p99:.1} us, max {max:.1} us (thread CPU time: p50 {:.1}, p99 {:.1}, max {:.1}){modes}",
            k + 1,
            a.repeat,
            percentile(&cpu, 0.5),
            percentile(&cpu, 0.99),
            cpu[cpu.len() - 1]
        );
        p99s.push(p99);
    }
    p99s.sort_by(f64::total_cmp);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "machine load average (1 min): {} on {} cores (shared machine: preemption shows in max)",
        load.split_whitespace().next().unwrap_or("?"),
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0)
    );
    println!("tick_p99_us: {:.1}", p99s[p99s.len() / 2]);
    Ok(())
}
