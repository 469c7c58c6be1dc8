//! Terrain specs (`flat`, `march`, `incline:DEG`, `stairs:RISExRUN`) to and from [`Terrain`], and the
//! ground they describe.
//!
//! Ground geometry is given relative to the stance contact point, sagittal plane of the heading
//! frame: x forward, z up (m). Stairs: the stance foot stands at the middle of its tread, tread k
//! spans `x ∈ [(k - 1/2) run, (k + 1/2) run]` at height `k rise`.
use super::format::Terrain;
use crate::error::{Error, Result};

impl Terrain {
    /// Parses a command-line spec: `flat`, `march`, `incline:DEG` (degrees, within ±90),
    /// `stairs:RISExRUN` (metres, RUN > 0), `unknown`. Errors name the spec and what is expected.
    pub fn parse_spec(spec: &str) -> std::result::Result<Terrain, String> {
        let bad = |why: &str| format!("terrain {spec:?}: {why} (expected flat, march, incline:DEG or stairs:RISExRUN)");
        let num = |s: &str, what: &str| {
            s.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| bad(&format!("{what} {s:?} is not a number")))
        };
        let (kind, arg) = match spec.split_once(':') {
            Some((k, a)) => (k.trim(), Some(a)),
            None => (spec.trim(), None),
        };
        match (kind, arg) {
            ("flat", None) => Ok(Terrain::Flat),
            ("march", None) => Ok(Terrain::March),
            ("unknown", None) => Ok(Terrain::Unknown),
            ("incline", Some(a)) => {
                let deg = num(a, "angle")?;
                if deg.abs() >= 90.0 {
                    return Err(bad("the angle must be within (-90, 90) degrees"));
                }
                Ok(Terrain::Incline { deg })
            }
            ("stairs", Some(a)) => {
                let (r, u) = a.split_once(['x', 'X']).ok_or_else(|| bad("stairs need RISExRUN, e.g. stairs:0.20x0.25"))?;
                let (rise, run) = (num(r, "rise")?, num(u, "run")?);
                if run <= 0.0 {
                    return Err(bad("the run must be positive"));
                }
                Ok(Terrain::Stairs { rise, run })
            }
            _ => Err(bad("unknown terrain")),
        }
    }

    /// The spec string that [`Terrain::parse_spec`] reads back to the same terrain.
    pub fn spec(&self) -> String {
        match self {
            Terrain::Flat => "flat".into(),
            Terrain::March => "march".into(),
            Terrain::Incline { deg } => format!("incline:{deg}"),
            Terrain::Stairs { rise, run } => format!("stairs:{rise}x{run}"),
            Terrain::Unknown => "unknown".into(),
        }
    }
}

/// [`Terrain::parse_spec`] as a command's bad-input error (`--terrain ...`, exit 2).
pub fn parse_spec(spec: &str) -> Result<Terrain> {
    Terrain::parse_spec(spec).map_err(|e| Error::bad(format!("--{e}")))
}

/// Ground height (m) at horizontal position `x` (m) ahead of the stance contact point.
pub fn ground_z(t: &Terrain, x: f64) -> f64 {
    match t {
        Terrain::Incline { deg } => x * deg.to_radians().tan(),
        Terrain::Stairs { rise, run } => rise * (x / run).round(),
        _ => 0.0,
    }
}

/// Slope angle the ground has under the feet (rad): the incline angle, zero otherwise.
pub fn slope(t: &Terrain) -> f64 {
    match t {
        Terrain::Incline { deg } => deg.to_radians(),
        _ => 0.0,
    }
}
