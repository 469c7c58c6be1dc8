//! Terrain spec strings (`flat`, `march`, `incline:DEG`, `stairs:RISExRUN`) to and from [`Terrain`].
use super::Terrain;

impl Terrain {
    /// Parses a command-line spec: `flat`, `march`, `incline:DEG` (degrees), `stairs:RISExRUN` (metres),
    /// `unknown`. Errors name the spec and what is expected.
    pub fn parse_spec(spec: &str) -> Result<Terrain, String> {
        let bad = |why: &str| format!("terrain {spec:?}: {why} (expected flat, march, incline:DEG or stairs:RISExRUN)");
        let num = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
        match spec.split_once(':') {
            None => match spec {
                "flat" => Ok(Terrain::Flat),
                "march" => Ok(Terrain::March),
                "unknown" => Ok(Terrain::Unknown),
                _ => Err(bad("unknown kind")),
            },
            Some(("incline", d)) => num(d).map(|deg| Terrain::Incline { deg }).ok_or_else(|| bad("DEG is not a number")),
            Some(("stairs", rr)) => {
                let (a, b) = rr.split_once('x').ok_or_else(|| bad("missing x between RISE and RUN"))?;
                match (num(a), num(b)) {
                    (Some(rise), Some(run)) if run > 0.0 => Ok(Terrain::Stairs { rise, run }),
                    _ => Err(bad("RISE and RUN must be numbers, RUN > 0")),
                }
            }
            Some(_) => Err(bad("unknown kind")),
        }
    }

    /// The spec string of this terrain (inverse of [`Terrain::parse_spec`]).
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
