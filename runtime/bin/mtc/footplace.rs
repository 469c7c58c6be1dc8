//! `mtc footplace`: lateral foot placement for one state (`lut` or `direct` method), or the
//! table's axes and ranges.
use clap::{Args as ClapArgs, ValueEnum};
use mtc::error::{Error, Result};
use mtc::foot_placement::{self, lut, registry, LateralModel, Query};
use mtc::gait::{GaitLibrary, Stance};
use mtc::project;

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
#[command(after_help = "Examples:\n  mtc footplace --terrain flat --y 0.13 --ydot -0.24 --time-left 0.3 --json\n  mtc footplace --terrain flat --y -0.13 --ydot 0.24 --time-left 0.3 --stance left --method direct --json\n  mtc footplace --terrain flat --ranges --json\n\nOutput: y_des (m), L_pred = predicted L_x about the stance contact just before the coming impact\n(N m s), L_des = desired L_x at the end of the next step, clamped = an input was outside the table.")]
pub struct Args {
    /// Terrain (a trajectories/NAME.json stem).
    #[arg(long, value_name = "NAME")]
    terrain: String,
    /// Lateral CoM position relative to the stance contact (m, + left).
    #[arg(long, allow_negative_numbers = true, required_unless_present = "ranges")]
    y: Option<f64>,
    /// Lateral CoM velocity (m/s).
    #[arg(long, allow_negative_numbers = true, required_unless_present = "ranges")]
    ydot: Option<f64>,
    /// Time left until the coming impact (s).
    #[arg(long = "time-left", allow_negative_numbers = true, required_unless_present = "ranges")]
    time_left: Option<f64>,
    /// Commanded lateral velocity (m/s, + left).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    vy: f64,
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
}

/// The compiled table of a terrain, or a bad-input error naming what is available.
pub fn table_of(terrain: &str) -> Result<lut::Lut<'static>> {
    registry::table(terrain).ok_or_else(|| {
        let av: Vec<&str> = registry::available().collect();
        Error::bad(format!(
            "--terrain {terrain}: no foot-placement table compiled into this build (available: {})",
            if av.is_empty() { "none".to_string() } else { av.join(", ") }
        ))
    })
}

/// The direct-method model of a terrain, from trajectories/<terrain>.json.
pub fn model_of(terrain: &str) -> Result<LateralModel> {
    let rel = format!("trajectories/{terrain}.json");
    let path = project::root().join(&rel);
    let text = std::fs::read_to_string(&path).map_err(|e| Error::bad(format!("{rel}: cannot read: {e}")))?;
    let lib: GaitLibrary = serde_json::from_str(&text).map_err(|e| Error::bad(format!("{rel}: {e}")))?;
    LateralModel::from_library(&lib, &rel)
}

fn num(x: f64) -> serde_json::Value {
    serde_json::Value::from(x)
}

pub fn run(a: Args) -> Result<()> {
    if a.ranges {
        let t = table_of(&a.terrain)?;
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
            "placements": [p.y1, p.y2], "bytes": t.bytes(),
        });
        if a.json {
            println!("{v}");
        } else {
            for ax in &axes {
                println!("{}: [{}, {}] {}, {} nodes", ax["name"].as_str().unwrap_or(""), ax["min"], ax["max"], ax["unit"].as_str().unwrap_or(""), ax["n"]);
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
        Method::Lut => lut::lut(&table_of(&a.terrain)?, &q),
        Method::Direct => foot_placement::direct(&model_of(&a.terrain)?, &q),
    };
    let p = r.map_err(|e| Error::bad(format!("--y/--ydot/--time-left/--vy: {e}")))?;
    if a.json {
        println!(
            "{}",
            serde_json::json!({"y_des": num(p.y_des), "L_pred": num(p.l_pred), "L_des": num(p.l_des), "clamped": p.clamped})
        );
    } else {
        println!("y_des: {:.6} m\nL_pred: {:.6} N m s\nL_des: {:.6} N m s\nclamped: {}", p.y_des, p.l_pred, p.l_des, p.clamped);
    }
    Ok(())
}
