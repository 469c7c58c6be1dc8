//! `mtc footplace`: lateral foot placement for one state (`lut` or `direct` method), or the
//! table's axes and ranges. Both methods interpolate the grid gaits by the commanded velocity
//! (`--vx`, `--vy`), as the core's `Placer` does.
use clap::{Args as ClapArgs, ValueEnum};
use mtc::foot_placement::Placer;
use mtc::terrain::Terrain;
use mtc_tools::error::{Context, Error, Result};
use mtc_tools::foot_placement::{self, lut, LateralModel, Query};
use mtc_tools::gait::{GaitLibrary, Stance};
use mtc_tools::project;

#[derive(Clone, Copy, ValueEnum)]
pub enum Method {
    /// Trilinear interpolation in the compiled table (generated/<terrain>/footplace.c).
    Lut,
    /// Euler integration of the roll-plane ALIP now, from trajectories/<terrain>.json.
    Direct,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Side {
    Left,
    Right,
}

/// Lateral foot placement y_des (stance-to-swing, m, + left) from the lateral CoM state.
#[derive(ClapArgs)]
#[command(
    after_help = "Examples:\n  mtc footplace --terrain flat --y 0.13 --ydot -0.24 --time-left 0.3 --json\n  mtc footplace --terrain flat --y -0.13 --ydot 0.24 --time-left 0.3 --stance left --method direct --json\n  mtc footplace --terrain flat --ranges --json\n  mtc footplace --terrain stairs-20x25 --plot footplace.png\n\nOutput: y_des (m), L_pred = predicted L_x about the stance contact just before the coming impact\n(N m s), L_des = desired L_x at the end of the next step, clamped = an input was outside the table."
)]
pub struct Args {
    /// Terrain (a trajectories/NAME.json stem).
    #[arg(long, value_name = "NAME")]
    terrain: String,
    /// Lateral CoM position relative to the stance contact (m, + left).
    #[arg(long, allow_negative_numbers = true, required_unless_present_any = ["ranges", "plot"])]
    y: Option<f64>,
    /// Lateral CoM velocity (m/s).
    #[arg(long, allow_negative_numbers = true, required_unless_present_any = ["ranges", "plot"])]
    ydot: Option<f64>,
    /// Time left until the coming impact (s).
    #[arg(long = "time-left", allow_negative_numbers = true, required_unless_present_any = ["ranges", "plot"])]
    time_left: Option<f64>,
    /// Commanded lateral velocity (m/s, + left).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    vy: f64,
    /// Commanded forward velocity (m/s): the grid gaits are interpolated there (clamped at the
    /// grid's edges). Default: the grid gait nearest zero velocity.
    #[arg(long, allow_negative_numbers = true)]
    vx: Option<f64>,
    /// Current stance leg.
    #[arg(long, value_enum, default_value = "right")]
    stance: Side,
    /// Method.
    #[arg(long, value_enum, default_value = "lut")]
    method: Method,
    /// Print the table's axes and ranges instead.
    #[arg(long)]
    ranges: bool,
    /// JSON output.
    #[arg(long)]
    json: bool,
    /// Plot y_des over the step (lut and direct, and their difference) to this PNG instead.
    #[arg(long, value_name = "OUT.png")]
    plot: Option<std::path::PathBuf>,
}

/// The compiled terrain, or a bad-input error naming what is available.
pub fn terrain_of(terrain: &str) -> Result<&'static Terrain> {
    mtc::terrain::find(terrain)
        .map_err(|e| Error::bad(format!("--terrain {terrain}: no foot-placement table compiled into this build ({e})")))
}

/// The commanded velocity `[vx, vy]`: `vx` given, else the representative gait's.
fn command(t: &Terrain, vx: Option<f64>, vy: f64) -> Result<[f64; 2]> {
    let v = [vx.unwrap_or(t.representative_velocity()[0]), vy];
    for (x, flag) in v.iter().zip(["--vx", "--vy"]) {
        if !x.is_finite() {
            return Err(Error::bad(format!("{flag}: not a finite number")));
        }
    }
    Ok(v)
}

/// The compiled placer of a terrain at the commanded velocity.
pub fn placer_of(terrain: &str, v: Option<[f64; 2]>) -> Result<Placer> {
    let t = terrain_of(terrain)?;
    let mut p = Placer::new(t).map_err(|e| Error::failed(format!("--terrain {terrain}: {e}")))?;
    if let Some(v) = v {
        p.set_velocity(v).map_err(|e| Error::bad(format!("--vx/--vy: {e}")))?;
    }
    Ok(p)
}

/// The library of a terrain, from trajectories/<terrain>.json.
fn library_of(terrain: &str) -> Result<(GaitLibrary, String)> {
    let rel = format!("trajectories/{terrain}.json");
    let path = project::root().join(&rel);
    let text = std::fs::read_to_string(&path).map_err(|e| Error::bad(format!("{rel}: cannot read: {e}")))?;
    let lib: GaitLibrary = serde_json::from_str(&text).bad_in(&rel)?;
    Ok((lib, rel))
}

/// The direct-method model of a terrain's representative gait, from trajectories/<terrain>.json.
pub fn model_of(terrain: &str) -> Result<LateralModel> {
    let (lib, rel) = library_of(terrain)?;
    LateralModel::from_library(&lib, &rel)
}

/// The direct method at the commanded velocity: every grid gait's model and the grid weights.
fn direct_of(terrain: &str, v: [f64; 2]) -> Result<(Vec<LateralModel>, mtc::interp::Weights)> {
    let (lib, rel) = library_of(terrain)?;
    let models = LateralModel::all_of(&lib, &rel)?;
    let w = mtc_tools::gait::eval::weights(&lib, &v[..lib.grid.axes.len()]).map_err(|e| Error::bad(format!("{rel}: --vx/--vy: {e:?}")))?;
    Ok((models, w))
}

fn num(x: f64) -> serde_json::Value {
    serde_json::Value::from(x)
}

fn plot(terrain: &str, out: &std::path::Path) -> Result<()> {
    use std::io::Write;
    let dir = out.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    if !dir.is_dir() {
        return Err(Error::bad(format!("--plot {}: folder {} does not exist", out.display(), dir.display())));
    }
    let tr = terrain_of(terrain)?;
    let v = tr.representative_velocity();
    let placer = placer_of(terrain, Some(v))?;
    let (models, weights) = direct_of(terrain, v)?;
    let t = *placer.table(0).ok_or_else(|| Error::failed("no table"))?;
    let w = t.params.step_width;
    let l = t.params.l_bar;
    let tt = t.params.step_time;
    let yd0 = -l * w / 2.0 * (l * tt / 2.0).tanh();
    let n = 201;
    let tl: Vec<f64> = (0..n).map(|i| tt * i as f64 / (n - 1) as f64).collect();
    let mut curves = Vec::new();
    for (label, y, yd, vy) in [
        ("nominal start state", w / 2.0, yd0, 0.0),
        ("y+5cm, v_y 0.3", w / 2.0 + 0.05, yd0, 0.3),
        ("ydot-0.4", w / 2.0, yd0 - 0.4, 0.0),
        ("edge y=0.44, ydot=0.95", 0.44, 0.95, -0.5),
    ] {
        let mut a = Vec::new();
        let mut d = Vec::new();
        for &x in &tl {
            let q = Query { stance: Stance::Right, y, ydot: yd, time_left: x, vy };
            a.push(placer.place(&q).map_err(|e| Error::failed(e.to_string()))?.y_des);
            d.push(foot_placement::direct_at(&models, &weights, &q).map_err(|e| Error::failed(e.to_string()))?.y_des);
        }
        curves.push(serde_json::json!({"label": label, "lut": a, "direct": d}));
    }
    let data = serde_json::json!({"terrain": terrain, "time_left": tl, "curves": curves});
    let mut cmd = project::python_module("mtc_codegen.plot_footplace");
    cmd.arg(out).stdin(std::process::Stdio::piped());
    let mut child =
        cmd.spawn().map_err(|e| Error::failed(format!("cannot run {}: {e} (run scripts/setup)", project::python().display())))?;
    child
        .stdin
        .take()
        .ok_or_else(|| Error::failed("plot: no stdin"))?
        .write_all(data.to_string().as_bytes())
        .map_err(|e| Error::failed(format!("plot: {e}")))?;
    let st = child.wait().map_err(|e| Error::failed(format!("plot: {e}")))?;
    if !st.success() {
        return Err(Error::failed(format!("plot: python exited with {st}")));
    }
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    if let Some(out) = &a.plot {
        return plot(&a.terrain, out);
    }
    let tr = terrain_of(&a.terrain)?;
    let v = command(tr, a.vx, a.vy)?;
    if a.ranges {
        let placer = placer_of(&a.terrain, Some(v))?;
        let t = *placer.table(0).ok_or_else(|| Error::failed("no table"))?;
        let units = ["m", "m/s", "s"];
        let axes: Vec<serde_json::Value> = (0..3)
            .map(|k| {
                let ax = t.axes[k];
                serde_json::json!({"name": lut::AXES[k], "unit": units[k], "min": ax[0], "max": ax[ax.len() - 1], "n": ax.len()})
            })
            .collect();
        let p = t.params;
        let v = serde_json::json!({
            "terrain": a.terrain, "stance": "right (left mirrored)", "axes": axes, "channels": lut::CHANNELS,
            "vy_range": [p.vy_min, p.vy_max], "step_time": p.step_time, "step_width": p.step_width,
            "placements": [p.y1, p.y2], "bytes": t.bytes(), "gaits": tr.gaits.len(), "velocity": v,
        });
        if a.json {
            println!("{v}");
        } else {
            for ax in &axes {
                println!(
                    "{}: [{}, {}] {}, {} nodes",
                    ax["name"].as_str().unwrap_or(""),
                    ax["min"],
                    ax["max"],
                    ax["unit"].as_str().unwrap_or(""),
                    ax["n"]
                );
            }
            println!("vy: [{}, {}] m/s (not an axis)\ntable: {} bytes", p.vy_min, p.vy_max, t.bytes());
        }
        return Ok(());
    }
    let q = Query {
        stance: match a.stance {
            Side::Left => Stance::Left,
            Side::Right => Stance::Right,
        },
        y: a.y.unwrap_or(f64::NAN),
        ydot: a.ydot.unwrap_or(f64::NAN),
        time_left: a.time_left.unwrap_or(f64::NAN),
        vy: a.vy,
    };
    let r = match a.method {
        Method::Lut => placer_of(&a.terrain, Some(v))?.place(&q),
        Method::Direct => {
            let (models, w) = direct_of(&a.terrain, mtc::foot_placement::grid_velocity(q.stance, v))?;
            foot_placement::direct_at(&models, &w, &q)
        }
    };
    let p = r.map_err(|e| match e {
        // an input: name its flag (`time_left` -> `--time-left`)
        mtc::Fault::FootPlacementInput(f @ ("y" | "ydot" | "time_left" | "vy")) => {
            Error::bad(format!("--{}: not a finite number", f.replace('_', "-")))
        }
        _ => Error::bad(format!("--y/--ydot/--time-left/--vy: {e}")),
    })?;
    if a.json {
        println!("{}", serde_json::json!({"y_des": num(p.y_des), "L_pred": num(p.l_pred), "L_des": num(p.l_des), "clamped": p.clamped}));
    } else {
        println!("y_des: {:.6} m\nL_pred: {:.6} N m s\nL_des: {:.6} N m s\nclamped: {}", p.y_des, p.l_pred, p.l_des, p.clamped);
    }
    Ok(())
}

/// `mtc bench footplace`: median ns per evaluation of both methods; last line `lut_ns: X`.
pub fn bench(terrain: Option<String>, per_batch: usize, batches: usize) -> Result<()> {
    let terrain = match terrain {
        Some(t) => t,
        None => {
            let av: Vec<&str> = mtc::terrain::TERRAINS.iter().map(|t| t.name).collect();
            let t = if av.contains(&"flat") { "flat" } else { av.first().copied().unwrap_or("flat") };
            t.to_string()
        }
    };
    let tr = terrain_of(&terrain)?;
    let t = lut::Lut::of(&tr.gaits[tr.representative()].footplace).ok_or_else(|| Error::failed("malformed table"))?;
    let model = model_of(&terrain)?;
    let r = mtc_tools::foot_placement::bench::run(&model, &t, per_batch.max(1), batches.max(1));
    println!("footplace bench: terrain {terrain}, {} random queries x {} batches, median ns per evaluation", r.per_batch, r.batches);
    println!("direct_ns: {:.1}", r.direct_ns);
    println!("ratio direct/lut: {:.1}", r.direct_ns / r.lut_ns);
    println!("lut_ns: {:.1}", r.lut_ns);
    Ok(())
}
