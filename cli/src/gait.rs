//! `mtc gait ...`: gait library commands. Each variant delegates to a helper function or a
//! file under `gait/`; to add a command: one variant with a doc comment and `after_help`
//! example, one match arm.
use clap::{Args as ClapArgs, Subcommand};
use mtc_tools::error::{Context, Error, Result};
use mtc_tools::gait::import::{import, Format, Options};
use mtc_tools::gait::samples::{fit_library, SamplesFile, SAMPLES_FORMAT};
use mtc_tools::gait::validate::{from_value_with_path, parse_json};
use mtc_tools::gait::{GaitLibrary, Provenance, Stance, Terrain};
use mtc_tools::project::write_atomic;
use std::path::{Path, PathBuf};

mod eval;
mod merge;
mod plot;
mod show;

pub use mtc_tools::gait::load;

#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Import FROST / Caltech gait files (.mat libraries, single solutions, split libraries, .yaml) to mtc-gait/1 JSON.
    #[command(after_help = "Layouts, detected from the content (--format overrides; docs/gait-format.md lists their facts):
  frost-mat           GaitLibrary cell of {opt, velocity} (UMich GaitLibrary_v1.mat)
  frost-solution-mat  one solution as loose params, states, tspan (speed: --velocity, or a name NNdms.mat)
  frost-output-mat    GaitLibrary_output: HAlpha, Velocity, ct; flat list or grid arrays (31x15, 11x11x11)
  frost-output-split  the same split across files: give them all, e.g.
                        GaitLibrary_RightStance_HAlpha.mat GaitLibrary_LeftStance_HAlpha.mat
                        GaitLibrary_ct.mat GaitLibrary_Velocity.mat --slice height=0.85
  caltech-yaml        domain: grid of {vd_x, vd_y, right, left} (20200927.yaml)
  caltech-nested-mat  nested_lib cell grid of the same structs
  caltech-lib-mat     lib rows [vd_x, vd_y, 63 coefficients], right stance only
A grid with an axis besides vx, vy (walking height) imports as one slice: --slice height=0.85
(linear between the two nearest heights). Single gaits combine with mtc gait merge.

Examples:
  mtc gait import ../shared/fixtures/frost/umich-flatground/GaitLibrary_v1.mat --terrain flat -o /tmp/umich.json
  mtc gait import ../shared/fixtures/frost/caltech-20200927/20200927.yaml -o /tmp/caltech.json")]
    Import {
        /// The source file(s): one .mat or .yaml, or the parts of a library split across files.
        #[arg(required = true, num_args = 1..)]
        files: Vec<PathBuf>,
        /// Override detection: frost-mat, frost-solution-mat, frost-output-mat, frost-output-split, caltech-yaml, caltech-nested-mat or caltech-lib-mat.
        #[arg(long, value_parser = Format::parse)]
        format: Option<Format>,
        /// Terrain the gaits are for (flat, march, incline:DEG, stairs:RISExRUN); default unknown.
        #[arg(long, value_parser = Terrain::parse_spec)]
        terrain: Option<Terrain>,
        /// Commanded velocity VX[,VY] (m/s) of a single solution that does not carry its speed.
        #[arg(long, value_parser = parse_velocity, allow_hyphen_values = true)]
        velocity: Option<Velocity>,
        /// Import the slice NAME=VALUE of a grid with extra axes (e.g. height=0.85, metres), linear between grid values.
        #[arg(long, value_parser = parse_slice)]
        slice: Vec<(String, f64)>,
        /// Output mtc-gait/1 JSON (written atomically; nothing is written on error).
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Merge gait libraries (e.g. single gaits imported with --velocity) into one grid library.
    #[command(after_help = "Each gait's velocity is read by axis name (no vy axis: vy = 0). Refuses two gaits at one
velocity, grid holes (naming a missing point), and differing outputs, Bezier degrees or terrains.
Typical: single FROST solutions 00dms.mat, 05dms.mat, 10dms.mat, each imported to JSON, then merged.

Example:
  mtc gait template --terrain flat --speed 0.3,0.6 -o /tmp/slow.json
  mtc gait template --terrain flat --speed 0.9,1.2 -o /tmp/fast.json
  mtc gait merge /tmp/slow.json /tmp/fast.json -o /tmp/walk.json")]
    Merge(merge::MergeArgs),
    /// Print a library's tables: terrain, step time, degree, outputs, grid, fit residuals.
    #[command(
        after_help = "Example:\n  mtc gait show /tmp/umich.json\n  mtc gait show /tmp/caltech.json --gait 85\n  mtc gait show /tmp/umich.json --json"
    )]
    Show {
        /// A gait library in mtc-gait/1 JSON.
        file: PathBuf,
        /// Print the library as JSON instead of tables.
        #[arg(long)]
        json: bool,
        /// Print the coefficient tables of gait INDEX (row-major grid index) instead of the one nearest zero velocity.
        #[arg(long, conflicts_with = "all")]
        gait: Option<usize>,
        /// Print the coefficient tables of every gait.
        #[arg(long)]
        all: bool,
    },
    /// Fit sampled output trajectories (mtc-samples/1 JSON) with Bezier curves of degree M.
    #[command(after_help = "Example:\n  mtc gait fit docs/examples/samples.json --degree 5 --fix-ends -o /tmp/fitted.json")]
    Fit {
        /// Samples in mtc-samples/1 JSON (see docs/gait-format.md).
        file: PathBuf,
        /// Bezier degree M.
        #[arg(long)]
        degree: usize,
        /// Fix each curve's end values to the first and last samples.
        #[arg(long)]
        fix_ends: bool,
        /// Terrain (overrides the samples file's).
        #[arg(long, value_parser = Terrain::parse_spec)]
        terrain: Option<Terrain>,
        /// Output mtc-gait/1 JSON.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Evaluate the desired outputs (value, d/dt, d2/dt2) at a phase and velocity, interpolated across the grid.
    #[command(after_help = "Example:\n  mtc gait eval /tmp/caltech.json --phase 0.5 --velocity 0.3,0.1 --stance left --json")]
    Eval(eval::EvalArgs),
    /// Plot each output over the phase (both stances) to a PNG.
    #[command(
        after_help = "Example:\n  mtc gait plot /tmp/umich.json -o /tmp/umich.png\n  mtc gait plot /tmp/caltech.json --velocity 0.5,0 -o /tmp/caltech.png"
    )]
    Plot(plot::PlotArgs),
    /// Design a template gait library (no optimization): outputs of eq. h and a periodic ALIP orbit.
    #[command(
        after_help = "Examples:\n  mtc gait template --terrain flat --speed 0.3,0.5 -o trajectories/flat.json\n  mtc gait template --terrain stairs:0.20x0.25 -o trajectories/stairs-20x25.json"
    )]
    Template(crate::gait_design::TemplateArgs),
    /// Optimize a full-order periodic gait (direct collocation, CasADi + IPOPT).
    #[command(after_help = "Example:\n  mtc gait optimize --terrain flat --speed 0.5 -o /tmp/flat-opt.json --plot /tmp/flat-opt.png")]
    Optimize(crate::gait_design::OptimizeArgs),
    /// Rebuild every shipped library in trajectories/: optimized over the velocity grids (parallel, warm-started), or the template gaits.
    #[command(after_help = "Grid: flat vx -0.5..1.0 x vy -0.3..0.3 (march = (0, 0)), inclines 4/8/15/20 deg at vx 0.2/0.35/0.5,
stairs at step times 0.4/0.45/0.5 s; the 22 deg wet slope (mu 0.35) is solved once and reported infeasible.
Progress: a bar with ETA and each solve's constraint violation on stderr; the summary on stdout.

Examples:
  mtc gait regenerate-all
  mtc gait regenerate-all --coarse --dir /tmp/coarse
  mtc gait regenerate-all --template")]
    RegenerateAll(crate::gait_design::RegenerateArgs),
    /// Figures a controller must track: pelvis height, stance knee, speeds and torques against the motor envelope, toe torque, clearance, step, CoT.
    #[command(after_help = "Works on optimized mtc-gait/1 files (samples with torques) and on raw FROST libraries (.mat with states).

Examples:
  mtc gait stats trajectories/flat.json --gait 22
  mtc gait stats ../shared/fixtures/frost/umich-flatground/GaitLibrary_v1.mat --json")]
    Stats(StatsArgs),
    /// Replay a gait in MuJoCo (compliant springs, real contact, pelvis free): feedforward torque plus a fixed joint PD.
    #[command(after_help = "Reports per step the swing-foot landing error, pelvis drift, stance-foot slip and peak spring deflection
(codegen/mtc_codegen/gaitopt/replay.py states the gains and the definitions).

Examples:
  mtc gait replay trajectories/flat.json --gait 22
  mtc gait replay trajectories/incline-8.json --steps 4 --plot /tmp/replay.png")]
    Replay {
        /// An optimized gait library (mtc-gait/1 JSON with torques in its samples).
        file: PathBuf,
        /// Gait INDEX (row-major grid index); default the one nearest zero velocity.
        #[arg(long)]
        gait: Option<usize>,
        /// Steps to play (right stance first), 1..=50.
        #[arg(long, default_value_t = 1)]
        steps: usize,
        /// Plot pelvis height, swing foot height and spring deflections to a PNG.
        #[arg(long, value_name = "OUT.png")]
        plot: Option<PathBuf>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// Options of `mtc gait stats`.
#[derive(ClapArgs)]
struct StatsArgs {
    /// An optimized gait library (mtc-gait/1 JSON) or a raw FROST GaitLibrary .mat.
    file: PathBuf,
    /// Only gait INDEX (row-major grid index).
    #[arg(long)]
    gait: Option<usize>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {
        Cmd::Import { files, format, terrain, velocity, slice, out } => {
            import_cmd(&files, &Options { format, terrain, velocity: velocity.map(|v| v.0), slice }, &out)
        }
        Cmd::Merge(m) => merge::run(m),
        Cmd::Show { file, json, gait, all } => show::show(&file, json, gait, all),
        Cmd::Fit { file, degree, fix_ends, terrain, out } => fit_cmd(&file, degree, fix_ends, terrain, &out),
        Cmd::Eval(e) => eval::run(e),
        Cmd::Plot(p) => plot::run(p),
        Cmd::Template(a) => crate::gait_design::template(a),
        Cmd::Optimize(a) => crate::gait_design::optimize(a),
        Cmd::RegenerateAll(a) => crate::gait_design::regenerate_all(a),
        Cmd::Stats(StatsArgs { file, gait, json }) => {
            let mut extra = Vec::new();
            if let Some(k) = gait {
                extra.extend(["--gait".to_string(), k.to_string()]);
            }
            if json {
                extra.push("--json".into());
            }
            python_gait_cmd("stats", &file, &extra)
        }
        Cmd::Replay { file, gait, steps, plot, json } => {
            let mut extra = vec!["--steps".to_string(), steps.to_string()];
            if let Some(k) = gait {
                extra.extend(["--gait".to_string(), k.to_string()]);
            }
            if let Some(p) = plot {
                extra.extend(["--plot".to_string(), p.display().to_string()]);
            }
            if json {
                extra.push("--json".into());
            }
            python_gait_cmd("replay", &file, &extra)
        }
    }
}

/// `mtc gait stats | replay`: `python -m mtc_codegen.gaitopt stats | replay FILE ARGS`
/// (codegen/mtc_codegen/gaitopt/stats.py, replay.py); its `mtc: error:` line becomes ours.
fn python_gait_cmd(sub: &str, file: &Path, extra: &[String]) -> Result<()> {
    if !file.is_file() {
        return Err(Error::bad(format!("{}: no such file", file.display())));
    }
    let mut cmd = mtc_tools::project::python_module("mtc_codegen.gaitopt");
    cmd.arg(sub).arg(file).args(extra);
    let out = cmd
        .stderr(std::process::Stdio::piped())
        .output()
        .map_err(|e| Error::failed(format!("cannot run {}: {e} (run scripts/setup)", mtc_tools::project::python().display())))?;
    print!("{}", String::from_utf8_lossy(&out.stdout));
    let err = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => Ok(()),
        Some(2) => {
            let line = err.lines().rev().find(|l| l.starts_with("mtc: error: ")).unwrap_or("mtc: error: failed");
            Err(Error::bad(line.trim_start_matches("mtc: error: ").to_string()))
        }
        _ => Err(Error::failed(format!("{sub} failed: {}", err.trim()))),
    }
}

/// Writes a library as pretty JSON, atomically.
pub fn write_library(lib: &GaitLibrary, out: &Path) -> Result<()> {
    let text = serde_json::to_string_pretty(lib).map_err(|e| Error::failed(format!("{}: {e}", out.display())))?;
    write_atomic(out, (text + "\n").as_bytes())
}

fn import_cmd(files: &[PathBuf], o: &Options, out: &Path) -> Result<()> {
    let t = std::time::Instant::now();
    let lib = import(files, o)?;
    let dt = t.elapsed();
    write_library(&lib, out)?;
    let grid = lib.grid.axes.iter().map(|a| format!("{} {}", a.values.len(), a.name)).collect::<Vec<_>>().join(" x ");
    let notes = lib.provenance.tool.split_once("; ").map(|(_, n)| format!(" [{n}]")).unwrap_or_default();
    eprintln!(
        "mtc gait import: {} ({}{notes}): {} gait(s) on {}, {} outputs, degree {}, imported in {:.1} ms -> {}",
        files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(" + "),
        lib.provenance.source_format,
        lib.gaits.len(),
        if grid.is_empty() { "no grid".to_string() } else { grid },
        lib.gaits[0].right.outputs.len(),
        lib.gaits[0].bezier_degree,
        dt.as_secs_f64() * 1e3,
        out.display()
    );
    Ok(())
}

fn fit_cmd(file: &Path, degree: usize, fix_ends: bool, terrain: Option<Terrain>, out: &Path) -> Result<()> {
    let f = file.display();
    let bytes = std::fs::read(file).map_err(|e| Error::bad(format!("{f}: cannot read: {e}")))?;
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(Error::bad(format!("{f}: empty file")));
    }
    let text = String::from_utf8_lossy(&bytes);
    let v = parse_json(&text).bad_in(&f)?;
    if v.get("format").and_then(|x| x.as_str()) != Some(SAMPLES_FORMAT) {
        return Err(Error::bad(format!(
            "{f}: format: expected {SAMPLES_FORMAT:?}, found {}",
            v.get("format").map_or("nothing".into(), |x| x.to_string())
        )));
    }
    let sf: SamplesFile = from_value_with_path(v).bad_in(&f)?;
    let mut lib = fit_library(&sf, degree, fix_ends).bad_in(&f)?;
    if lib.name.is_empty() {
        lib.name = file.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
    }
    if let Some(t) = terrain {
        lib.terrain = t;
    }
    lib.provenance = Provenance {
        source: file.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_default(),
        sha256: sha256_hex(&bytes),
        tool: format!("mtc-gait-fit {}", env!("CARGO_PKG_VERSION")),
        source_format: "mtc-samples/1".into(),
    };
    write_library(&lib, out)?;
    let worst =
        lib.gaits.iter().flat_map(|g| [&g.right, &g.left]).flat_map(|d| d.fit_residual.iter().flatten()).fold(0.0f64, |a, &b| a.max(b));
    eprintln!("mtc gait fit: {} gait(s), degree {degree}, worst RMS residual {worst:.3e} -> {}", lib.gaits.len(), out.display());
    Ok(())
}

fn sha256_hex(b: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(b).iter().map(|x| format!("{x:02x}")).collect()
}

/// Index of the gait nearest zero velocity (the representative gait of a library).
pub fn representative(lib: &GaitLibrary) -> usize {
    let d = |k: usize| lib.gaits[k].velocity.iter().map(|v| v * v).sum::<f64>();
    (0..lib.gaits.len()).min_by(|&a, &b| d(a).total_cmp(&d(b))).unwrap_or(0)
}

/// Parses `right` or `left`.
pub fn parse_stance(s: &str) -> std::result::Result<Stance, String> {
    match s {
        "right" => Ok(Stance::Right),
        "left" => Ok(Stance::Left),
        _ => Err(format!("stance {s:?}: expected right or left")),
    }
}

/// A `--velocity VX[,VY]` value (m/s).
#[derive(Debug, Clone, PartialEq)]
pub struct Velocity(pub Vec<f64>);

/// Parses `NAME=VALUE` (a `--slice`).
pub fn parse_slice(s: &str) -> std::result::Result<(String, f64), String> {
    match s.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => match v.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok((n.trim().to_string(), x)),
            _ => Err(format!("slice {s:?}: VALUE must be a finite number (NAME=VALUE, e.g. height=0.85)")),
        },
        _ => Err(format!("slice {s:?}: expected NAME=VALUE, e.g. height=0.85")),
    }
}

/// Parses `VX[,VY]`.
pub fn parse_velocity(s: &str) -> std::result::Result<Velocity, String> {
    let v: std::result::Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if !v.is_empty() && v.len() <= 2 && v.iter().all(|x| x.is_finite()) => Ok(Velocity(v)),
        _ => Err(format!("velocity {s:?}: expected VX or VX,VY (m/s)")),
    }
}
