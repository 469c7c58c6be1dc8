//! `mtc gait eval`: desired outputs at one phase and velocity, via the runtime's allocation-free
//! [`mtc_tools::gait::eval`].
use super::{load, parse_stance, parse_velocity};
use clap::Args;
use mtc::bezier::Eval;
use mtc_tools::error::{Error, Result};
use mtc_tools::gait::{eval, Stance};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Args)]
pub struct EvalArgs {
    /// A gait library in mtc-gait/1 JSON.
    file: PathBuf,
    /// Phase s in [0, 1] over the step.
    #[arg(long, allow_hyphen_values = true)]
    phase: f64,
    /// Commanded velocity VX[,VY] (m/s); default 0 on every grid axis. Clamped at the grid's edges.
    #[arg(long, value_parser = parse_velocity, allow_hyphen_values = true)]
    velocity: Option<super::Velocity>,
    /// Stance leg: right or left.
    #[arg(long, value_parser = parse_stance, default_value = "right")]
    stance: Stance,
    /// Print JSON: {"phase", "stance", "outputs": [{"name", "value", "d1", "d2"}]}.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Out<'a> {
    phase: f64,
    stance: &'a str,
    outputs: Vec<OutRow<'a>>,
}

#[derive(Serialize)]
struct OutRow<'a> {
    name: &'a str,
    value: f64,
    d1: f64,
    d2: f64,
}

pub fn run(a: EvalArgs) -> Result<()> {
    let f = a.file.display().to_string();
    if !(0.0..=1.0).contains(&a.phase) {
        return Err(Error::bad(format!("--phase {}: must be in [0, 1]", a.phase)));
    }
    let lib = load(&a.file)?;
    let naxes = lib.grid.axes.len();
    let mut v = a.velocity.clone().map(|v| v.0).unwrap_or_default();
    if v.len() > naxes && v[naxes..].iter().any(|x| *x != 0.0) {
        return Err(Error::bad(format!("{f}: --velocity has {} values but the grid has {naxes} axes", v.len())));
    }
    v.resize(naxes, 0.0);
    let g0 = &lib.gaits[0];
    let n = g0.right.outputs.len();
    let mut coeffs = vec![0.0; n * (g0.bezier_degree + 1)];
    let mut out = vec![Eval::default(); n];
    let b = eval::eval(&lib, a.stance, &v, a.phase, &mut coeffs, &mut out)
        .map_err(|e| Error::bad(format!("{f}: cannot evaluate: {e:?}")))?;
    let stance = if a.stance == Stance::Right { "right" } else { "left" };
    let names = &g0.domain(a.stance).outputs;
    if b.clamped {
        eprintln!("mtc gait eval: velocity {v:?} outside the grid, clamped to its edge");
    }
    if a.json {
        let o = Out {
            phase: a.phase,
            stance,
            outputs: names.iter().zip(&out).map(|(name, e)| OutRow { name, value: e.y, d1: e.d1, d2: e.d2 }).collect(),
        };
        println!("{}", to_spaced_json(&o)?);
    } else {
        println!("{f}: {stance} stance, phase {}, velocity {v:?}, step time {:.4} s", a.phase, b.step_time);
        println!("  {:<28} {:>12} {:>12} {:>12}", "output", "value", "d/dt", "d2/dt2");
        for (name, e) in names.iter().zip(&out) {
            println!("  {name:<28} {:>12.6} {:>12.6} {:>12.4}", e.y, e.d1, e.d2);
        }
    }
    Ok(())
}

/// One-line JSON with `", "` and `": "` separators (the layout Python's `json.dumps` prints).
fn to_spaced_json<T: Serialize>(v: &T) -> Result<String> {
    struct Spaced;
    impl serde_json::ser::Formatter for Spaced {
        fn begin_array_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
            if first { Ok(()) } else { w.write_all(b", ") }
        }
        fn begin_object_key<W: ?Sized + std::io::Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
            if first { Ok(()) } else { w.write_all(b", ") }
        }
        fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
            w.write_all(b": ")
        }
    }
    let mut buf = Vec::new();
    v.serialize(&mut serde_json::Serializer::with_formatter(&mut buf, Spaced)).map_err(|e| Error::failed(e.to_string()))?;
    String::from_utf8(buf).map_err(|e| Error::failed(e.to_string()))
}
