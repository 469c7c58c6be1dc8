//! `mtc gait ...`: gait library commands.
use clap::{Subcommand, Args as ClapArgs};
use mtc::error::{Error, Result};
use mtc::gait::{GaitLibrary, FORMAT};
use std::path::{Path, PathBuf};

#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Print a library's tables: terrain, step time, degree, outputs, grid, fit residuals.
    ///
    /// Example: mtc gait show trajectories/flat.json
    #[command(after_help = "Example:\n  mtc gait show trajectories/flat.json\n  mtc gait show trajectories/flat.json --json")]
    Show {
        /// A gait library in mtc-gait/1 JSON.
        file: PathBuf,
        /// Print the library as JSON instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Design a template gait library (no optimization): outputs of eq. h and a periodic ALIP orbit.
    #[command(after_help = "Examples:\n  mtc gait template --terrain flat --speed 0.3,0.5 -o trajectories/flat.json\n  mtc gait template --terrain stairs:0.20x0.25 -o trajectories/stairs-20x25.json")]
    Template(crate::gait_design::TemplateArgs),
    /// Optimize a full-order periodic gait (direct collocation, CasADi + IPOPT).
    #[command(after_help = "Example:\n  mtc gait optimize --terrain flat --speed 0.5 -o /tmp/flat-opt.json --plot /tmp/flat-opt.png")]
    Optimize(crate::gait_design::OptimizeArgs),
    /// Rebuild every shipped library in trajectories/ (the template gaits).
    #[command(after_help = "Example:\n  mtc gait regenerate-all")]
    RegenerateAll(crate::gait_design::RegenerateArgs),
}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {
        Cmd::Show { file, json } => show(&file, json),
        Cmd::Template(a) => crate::gait_design::template(a),
        Cmd::Optimize(a) => crate::gait_design::optimize(a),
        Cmd::RegenerateAll(a) => crate::gait_design::regenerate_all(a),
    }
}

/// Reads and checks an mtc-gait/1 file.
pub fn load(path: &Path) -> Result<GaitLibrary> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::bad(format!("{}: cannot read: {e}", path.display())))?;
    let lib: GaitLibrary =
        serde_json::from_str(&text).map_err(|e| Error::bad(format!("{}: not an {FORMAT} file: {e}", path.display())))?;
    if lib.format != FORMAT {
        return Err(Error::bad(format!("{}: field format: expected {FORMAT:?}, found {:?}", path.display(), lib.format)));
    }
    Ok(lib)
}

fn show(path: &Path, json: bool) -> Result<()> {
    let lib = load(path)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&lib).map_err(|e| Error::failed(e.to_string()))?);
        return Ok(());
    }
    println!("{}: {} ({:?}), {} gait(s)", path.display(), lib.name, lib.terrain, lib.gaits.len());
    for g in &lib.gaits {
        println!("  velocity {:?}  step time {:.3} s  degree {}", g.velocity, g.step_time, g.bezier_degree);
        for d in [&g.right, &g.left] {
            println!("    {:?} stance", d.stance);
            for (name, row) in d.outputs.iter().zip(&d.coefficients) {
                let cells: Vec<String> = row.iter().map(|v| format!("{v:9.4}")).collect();
                println!("      {name:<18} {}", cells.join(" "));
            }
        }
    }
    Ok(())
}
