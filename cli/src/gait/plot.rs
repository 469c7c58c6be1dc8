//! `mtc gait plot`: each output over the phase, right and left stance, as a PNG. Rust evaluates
//! the curves (the runtime's [`mtc_tools::gait::eval`]); `codegen/mtc_codegen/plot_gait.py`
//! (matplotlib, in `.venv`) draws them from JSON on stdin and writes the PNG to stdout; the PNG
//! is then written atomically.
use super::{load, parse_velocity, representative};
use clap::Args;
use mtc::bezier::Eval;
use mtc_tools::error::{Error, Result};
use mtc_tools::gait::{eval, Stance};
use mtc_tools::project::{python_module, write_atomic};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use std::process::Stdio;

#[derive(Args)]
pub struct PlotArgs {
    /// A gait library in mtc-gait/1 JSON.
    file: PathBuf,
    /// Velocity VX[,VY] to plot (interpolated); default the gait nearest zero velocity.
    #[arg(long, value_parser = parse_velocity, allow_hyphen_values = true, conflicts_with = "gait")]
    velocity: Option<super::Velocity>,
    /// Plot grid gait INDEX.
    #[arg(long)]
    gait: Option<usize>,
    /// Output PNG (written atomically).
    #[arg(short, long)]
    out: PathBuf,
}

#[derive(Serialize)]
struct Curve {
    name: String,
    right: Vec<f64>,
    left: Vec<f64>,
}

#[derive(Serialize)]
struct PlotData {
    title: String,
    s: Vec<f64>,
    outputs: Vec<Curve>,
}

/// Number of phase samples per curve.
const N: usize = 201;

pub fn run(a: PlotArgs) -> Result<()> {
    let f = a.file.display().to_string();
    let lib = load(&a.file)?;
    let velocity = match (&a.velocity, a.gait) {
        (Some(v), _) => v.0.clone(),
        (None, Some(k)) => lib.gaits.get(k).ok_or_else(|| Error::bad(format!("--gait {k}: {f} has {} gaits", lib.gaits.len())))?.velocity.clone(),
        (None, None) => lib.gaits[representative(&lib)].velocity.clone(),
    };
    let mut v = velocity.clone();
    v.resize(lib.grid.axes.len().max(v.len()), 0.0);
    let g0 = &lib.gaits[0];
    let n = g0.right.outputs.len();
    let mut coeffs = vec![0.0; n * (g0.bezier_degree + 1)];
    let mut e = vec![Eval::default(); n];
    let s: Vec<f64> = (0..N).map(|k| k as f64 / (N - 1) as f64).collect();
    let mut curves: Vec<Curve> = g0.right.outputs.iter().map(|name| Curve { name: name.clone(), right: vec![], left: vec![] }).collect();
    for stance in [Stance::Right, Stance::Left] {
        let b = eval::blend(&lib, stance, &v, &mut coeffs).map_err(|x| Error::bad(format!("{f}: cannot evaluate: {x:?}")))?;
        for &sk in &s {
            eval::eval_blended(&b, &coeffs, sk, &mut e).map_err(|x| Error::bad(format!("{f}: cannot evaluate: {x:?}")))?;
            for (c, ek) in curves.iter_mut().zip(&e) {
                if stance == Stance::Right { c.right.push(ek.y) } else { c.left.push(ek.y) }
            }
        }
    }
    let vs: Vec<String> = lib.grid.axes.iter().zip(&v).map(|(ax, x)| format!("{}={x:.2}", ax.name)).collect();
    let data = PlotData {
        title: format!("{} ({}), {}, terrain {}", lib.name, lib.provenance.source_format, vs.join(" "), lib.terrain.spec()),
        s,
        outputs: curves,
    };
    let json = serde_json::to_vec(&data).map_err(|x| Error::failed(x.to_string()))?;
    let mut child = python_module("mtc_codegen.plot_gait")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|x| Error::failed(format!("cannot run python (scripts/setup makes .venv): {x}")))?;
    child.stdin.take().map(|mut i| i.write_all(&json)).transpose().map_err(|x| Error::failed(format!("plot_gait: {x}")))?;
    let out = child.wait_with_output().map_err(|x| Error::failed(format!("plot_gait: {x}")))?;
    if !out.status.success() || !out.stdout.starts_with(b"\x89PNG") {
        return Err(Error::failed(format!("plot_gait failed ({})", out.status)));
    }
    write_atomic(&a.out, &out.stdout)?;
    eprintln!("mtc gait plot: {} outputs x 2 stances -> {}", n, a.out.display());
    Ok(())
}
