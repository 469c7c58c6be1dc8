//! `mtc gait template | optimize | regenerate-all`: gait design without MATLAB.
use clap::Args as ClapArgs;
use mtc_tools::error::{Error, Result};
use mtc_tools::gait::template::{self, TemplateSpec};
use mtc_tools::gait::terrain;
use mtc_tools::gait::Terrain;
use mtc_tools::project;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `mtc gait template`.
#[derive(ClapArgs)]
pub struct TemplateArgs {
    /// Terrain spec: flat, march, incline:DEG, stairs:RISExRUN (m).
    #[arg(long, value_name = "SPEC")]
    terrain: String,
    /// Forward speed(s) in m/s; several (comma-separated, increasing) make a 1-D vx library.
    /// Default 0.5 flat, 0.3 incline, 0 march, run / step time on stairs.
    #[arg(long, value_name = "V[,V...]", value_delimiter = ',', allow_hyphen_values = true)]
    speed: Vec<f64>,
    /// Step time T in s (default 0.4; 0.5 on stairs, or run / speed when --speed is given).
    #[arg(long, value_name = "T")]
    step_time: Option<f64>,
    /// Lateral step width W in m (default 0.27, the hip spacing).
    #[arg(long, value_name = "W")]
    step_width: Option<f64>,
    /// Bezier degree M of the outputs.
    #[arg(long, default_value_t = 5)]
    degree: usize,
    /// Nominal CoM height above the stance contact in m.
    #[arg(long, value_name = "H", default_value_t = 0.85)]
    com_height: f64,
    /// Swing-foot clearance at mid-step in m.
    #[arg(long, value_name = "C", default_value_t = 0.10)]
    clearance: f64,
    /// Clearance kept above stair edges in m.
    #[arg(long, value_name = "E", default_value_t = 0.04)]
    edge_margin: f64,
    /// Output gait library (mtc-gait/1 JSON); its stem is the library name.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
}

/// Options of `mtc gait regenerate-all`.
#[derive(ClapArgs)]
pub struct RegenerateArgs {
    /// Folder of the shipped libraries.
    #[arg(long, value_name = "DIR", default_value = "trajectories")]
    dir: PathBuf,
    /// Rebuild the template gaits (`mtc gait template`) instead of optimizing.
    #[arg(long)]
    template: bool,
    /// Optimizations run at once (processes).
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Collocation intervals per step.
    #[arg(long, default_value_t = 16)]
    nodes: usize,
    /// Two small solves only (flat 0.5 and 0.25 m/s), written to --dir: checks determinism quickly.
    #[arg(long, conflicts_with = "template")]
    coarse: bool,
    /// Re-solve only the grid points whose key starts with one of these prefixes (e.g. `stairs-hw,incline:20`); the others come from the previous run's results in target/mtc-regenerate.
    #[arg(long, value_name = "PREFIX[,PREFIX...]", conflicts_with = "template")]
    only: Option<String>,
}

/// The shipped libraries: file stem and the `mtc gait template` arguments that make it.
pub const SHIPPED: [(&str, &[&str]); 8] = [
    ("march", &["--terrain", "march"]),
    ("flat", &["--terrain", "flat", "--speed", "0.3,0.5"]),
    ("incline-4", &["--terrain", "incline:4"]),
    ("incline-8", &["--terrain", "incline:8"]),
    ("incline-15", &["--terrain", "incline:15"]),
    ("incline-20", &["--terrain", "incline:20"]),
    ("stairs-20x25", &["--terrain", "stairs:0.20x0.25"]),
    ("stairs-hw", &["--terrain", "stairs:0.0635x0.305"]),
];

fn spec_of(a: &TemplateArgs) -> Result<TemplateSpec> {
    let t = terrain::parse_spec(&a.terrain)?;
    let mut s = TemplateSpec::defaults(t.clone());
    if let Some(w) = a.step_width {
        s.step_width = w;
    }
    s.degree = a.degree;
    s.com_height = a.com_height;
    s.clearance = a.clearance;
    s.edge_margin = a.edge_margin;
    match (t, a.speed.is_empty(), a.step_time) {
        (Terrain::Stairs { run, .. }, false, None) => {
            if a.speed.len() != 1 || a.speed[0] <= 0.0 {
                return Err(Error::bad("--speed: stairs take one positive speed (step time = run / speed)"));
            }
            s.speeds = a.speed.clone();
            s.step_time = run / a.speed[0];
        }
        (Terrain::Stairs { run, .. }, true, Some(tt)) => {
            s.step_time = tt;
            s.speeds = vec![run / tt];
        }
        (_, empty, tt) => {
            if !empty {
                s.speeds = a.speed.clone();
            }
            if let Some(tt) = tt {
                s.step_time = tt;
            }
        }
    }
    Ok(s)
}

fn name_of(path: &Path) -> Result<String> {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .ok_or_else(|| Error::bad(format!("{}: not a file name", path.display())))
}

/// `mtc gait template`.
pub fn template(a: TemplateArgs) -> Result<()> {
    let t0 = Instant::now();
    let spec = spec_of(&a)?;
    let name = name_of(&a.output)?;
    let mut cmd = format!("mtc gait template --terrain {}", spec.terrain.spec());
    if spec.speeds.len() > 1 || !a.speed.is_empty() {
        let v: Vec<String> = spec.speeds.iter().map(|v| v.to_string()).collect();
        cmd += &format!(" --speed {}", v.join(","));
    }
    cmd += &format!(
        " --step-time {} --step-width {} --degree {} --com-height {} --clearance {}",
        spec.step_time, spec.step_width, spec.degree, spec.com_height, spec.clearance
    );
    if spec.edge_margin != 0.04 {
        cmd += &format!(" --edge-margin {}", spec.edge_margin);
    }
    let (lib, res) = template::design_library(&spec, &name, &cmd)?;
    let json = serde_json::to_string_pretty(&lib).map_err(|e| Error::failed(e.to_string()))? + "\n";
    project::write_atomic(&a.output, json.as_bytes())?;
    for (g, r) in lib.gaits.iter().zip(&res) {
        let o = g.orbit.as_ref().expect("template gaits carry an orbit");
        eprintln!(
            "{name}: v={:?} T={} s step=[{:.4}, {:.4}] m  theta0={:.4} rad L0={:.3} N m s  periodicity residual {:.1e}",
            g.velocity, g.step_time, o.impact.p_st_sw[0], o.impact.p_st_sw[1], o.theta_c[0], o.l[0], r
        );
    }
    eprintln!("wrote {} ({} gait(s)) in {:.3} s", a.output.display(), lib.gaits.len(), t0.elapsed().as_secs_f64());
    Ok(())
}

/// `mtc gait regenerate-all`: rebuilds every shipped library in `--dir`, optimized over the
/// velocity grids (`regenerate_grid`) or, with `--template`, as template gaits.
pub fn regenerate_all(a: RegenerateArgs) -> Result<()> {
    use clap::Parser;
    #[derive(Parser)]
    struct P {
        #[command(flatten)]
        t: TemplateArgs,
    }
    let t0 = Instant::now();
    std::fs::create_dir_all(&a.dir).map_err(|e| Error::failed(format!("{}: {e}", a.dir.display())))?;
    if !a.template {
        return regenerate_grid(&a);
    }
    for (name, args) in SHIPPED {
        let out = a.dir.join(format!("{name}.json"));
        let mut argv = vec!["template".to_string()];
        argv.extend(args.iter().map(|s| s.to_string()));
        argv.extend(["-o".to_string(), out.display().to_string()]);
        let p = P::try_parse_from(argv).map_err(|e| Error::failed(format!("shipped gait {name}: {e}")))?;
        template(p.t)?;
    }
    println!("regenerated {} libraries (template) in {:.1} s", SHIPPED.len(), t0.elapsed().as_secs_f64());
    Ok(())
}

/// The optimized libraries over their velocity grids: `python -m mtc_codegen.gaitopt regenerate`
/// (grid, warm starts, parallel solves, progress bar; `codegen/mtc_codegen/gaitopt/regenerate.py`).
fn regenerate_grid(a: &RegenerateArgs) -> Result<()> {
    if !(1..=8).contains(&a.jobs) {
        return Err(Error::bad(format!("--jobs {}: must be within 1..=8", a.jobs)));
    }
    let exe = std::env::current_exe().map_err(|e| Error::failed(format!("cannot locate the mtc binary: {e}")))?;
    let work = project::root().join("target").join(if a.coarse { "mtc-regenerate-coarse" } else { "mtc-regenerate" });
    let mut cmd = project::python_module("mtc_codegen.gaitopt");
    cmd.arg("regenerate")
        .arg("--dir")
        .arg(&a.dir)
        .arg("--mtc")
        .arg(&exe)
        .args(["--jobs", &a.jobs.to_string(), "--nodes", &a.nodes.to_string()])
        .arg("--work")
        .arg(&work);
    if a.coarse {
        cmd.arg("--coarse");
    }
    if let Some(o) = &a.only {
        cmd.args(["--only", o]);
    }
    let status = cmd.status().map_err(|e| Error::failed(format!("cannot run {}: {e} (run scripts/setup)", project::python().display())))?;
    match status.code() {
        Some(0) => Ok(()),
        _ => Err(Error::failed(format!("regenerate-all: some solves failed ({status}; listed above)"))),
    }
}

/// Options of `mtc gait optimize`.
#[derive(ClapArgs)]
pub struct OptimizeArgs {
    /// Terrain spec: flat, march, incline:DEG, stairs:RISExRUN (m).
    #[arg(long, value_name = "SPEC")]
    terrain: String,
    /// Average forward speed in m/s (default as for `mtc gait template`).
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    speed: Option<f64>,
    /// Step time T in s (default as for `mtc gait template`).
    #[arg(long, value_name = "T")]
    step_time: Option<f64>,
    /// Bezier degree M of the fitted outputs.
    #[arg(long, default_value_t = 5)]
    degree: usize,
    /// Collocation intervals over the step (trapezoidal).
    #[arg(long, default_value_t = 16)]
    nodes: usize,
    /// Lateral velocity vy in m/s (left positive); nonzero makes a period-two gait, written with its mirror image (vx, -vy).
    #[arg(long, value_name = "VY", default_value_t = 0.0, allow_hyphen_values = true)]
    lateral: f64,
    /// Friction coefficient of the ground.
    #[arg(long, default_value_t = 0.6)]
    mu: f64,
    /// IPOPT iteration limit.
    #[arg(long, default_value_t = 1000)]
    max_iter: usize,
    /// Output gait library (mtc-gait/1 JSON); its stem is the library name.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    /// Also write the result in the UMich FROST GaitLibrary .mat layout.
    #[arg(long, value_name = "FILE.mat")]
    export_frost: Option<PathBuf>,
    /// Plot joint angles, torques and contact forces over the step.
    #[arg(long, value_name = "OUT.png")]
    plot: Option<PathBuf>,
}

/// `mtc gait optimize`: full-order direct collocation in Python/CasADi/IPOPT
/// (`codegen/mtc_codegen/gaitopt`), started from the template gait of the same spec.
pub fn optimize(a: OptimizeArgs) -> Result<()> {
    optimize_run(a, false).map(|_| ())
}

/// Runs the optimizer (its `solved:` line to stdout, or to stderr when `quiet`); returns that line.
fn optimize_run(a: OptimizeArgs, quiet: bool) -> Result<Option<String>> {
    let t = terrain::parse_spec(&a.terrain)?;
    let name = name_of(&a.output)?;
    if !(2..=60).contains(&a.nodes) {
        return Err(Error::bad(format!("--nodes {}: must be within 2..=60", a.nodes)));
    }
    if !(a.lateral.is_finite() && a.lateral.abs() <= 1.0) {
        return Err(Error::bad(format!("--lateral {}: must be a finite speed within +-1 m/s", a.lateral)));
    }
    if !(a.mu.is_finite() && a.mu > 0.0 && a.mu <= 2.0) {
        return Err(Error::bad(format!("--mu {}: must be within (0, 2]", a.mu)));
    }
    let mut spec = TemplateSpec::defaults(t.clone());
    // The initial guess as regenerate-all makes it (codegen/mtc_codegen/gaitopt/regenerate.py
    // TEMPLATE, STAIR_EDGE): CoM 0.72 m (bent knees), clearance 0.09 m, 0.09 m over stair edges.
    spec.com_height = 0.72;
    spec.clearance = 0.09;
    spec.edge_margin = 0.09;
    if let Some(v) = a.speed {
        spec.speeds = vec![v];
    }
    if let Some(tt) = a.step_time {
        spec.step_time = tt;
    }
    if let (Terrain::Stairs { run, .. }, Some(v), None) = (&t, a.speed, a.step_time) {
        spec.step_time = run / v;
    }
    if let (Terrain::Stairs { run, .. }, None, Some(tt)) = (&t, a.speed, a.step_time) {
        spec.speeds = vec![run / tt];
    }
    spec.degree = a.degree.max(4);
    let tmp = project::root().join("target").join(format!("mtc-gait-optimize-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| Error::failed(format!("{}: {e}", tmp.display())))?;
    let guess = tmp.join("guess.json");
    let err_file = tmp.join("error.txt");
    // The template is the initial guess; specs it rejects still go to the optimizer's own checks.
    let have_guess = match template::design_library(&spec, "guess", "mtc gait optimize (initial guess)") {
        Ok((lib, _)) => {
            let json = serde_json::to_string(&lib).map_err(|e| Error::failed(e.to_string()))?;
            project::write_atomic(&guess, json.as_bytes())?;
            true
        }
        Err(e) => {
            eprintln!("optimize: no template initial guess ({e})");
            false
        }
    };
    let mut command = format!(
        "mtc gait optimize --terrain {} --speed {} --step-time {} --degree {} --nodes {}",
        t.spec(),
        spec.speeds[0],
        spec.step_time,
        a.degree,
        a.nodes
    );
    if a.lateral != 0.0 {
        command += &format!(" --lateral {}", a.lateral);
    }
    if a.mu != 0.6 {
        command += &format!(" --mu {}", a.mu);
    }
    use sha2::Digest;
    let sha: String = sha2::Sha256::digest(command.as_bytes()).iter().map(|b| format!("{b:02x}")).collect();
    let mut cmd = project::python_module("mtc_codegen.gaitopt");
    cmd.arg("optimize")
        .args(["--terrain", &t.spec()])
        .args(["--speed", &spec.speeds[0].to_string(), "--step-time", &spec.step_time.to_string()])
        .args(["--degree", &a.degree.to_string(), "--nodes", &a.nodes.to_string(), "--max-iter", &a.max_iter.to_string()])
        .args(["--lateral", &a.lateral.to_string(), "--mu", &a.mu.to_string()])
        .args(["--name", &name, "--command", &command, "--sha256", &sha])
        .arg("--error-file")
        .arg(&err_file)
        .arg("-o")
        .arg(&a.output);
    if have_guess {
        cmd.arg("--guess").arg(&guess);
    }
    if let Some(f) = &a.export_frost {
        cmd.arg("--export-frost").arg(f);
    }
    if let Some(f) = &a.plot {
        cmd.arg("--plot").arg(f);
    }
    let status = run_forwarding(&mut cmd, quiet)
        .map_err(|e| Error::failed(format!("cannot run {}: {e} (run scripts/setup)", project::python().display())));
    let reason = std::fs::read_to_string(&err_file).ok();
    let _ = std::fs::remove_dir_all(&tmp);
    let (status, solved) = status?;
    match status.code() {
        Some(0) => Ok(solved),
        Some(2) => Err(Error::bad(reason.unwrap_or_else(|| "no feasible gait (see above)".into()))),
        _ => Err(Error::failed(format!("gait optimization failed ({status})"))),
    }
}

/// Runs `cmd` with its stdout copied line by line to ours (to stderr when `to_stderr`); returns
/// the exit status and the last line starting with `solved:`.
fn run_forwarding(cmd: &mut std::process::Command, to_stderr: bool) -> std::io::Result<(std::process::ExitStatus, Option<String>)> {
    use std::io::BufRead;
    let mut child = cmd.stdout(std::process::Stdio::piped()).spawn()?;
    let mut solved = None;
    if let Some(out) = child.stdout.take() {
        for line in std::io::BufReader::new(out).lines() {
            let line = line?;
            if to_stderr {
                eprintln!("{line}");
            } else {
                println!("{line}");
            }
            if line.starts_with("solved:") {
                solved = Some(line);
            }
        }
    }
    Ok((child.wait()?, solved))
}
