//! `mtc gait merge`: one grid library from several `mtc-gait/1` files (typically single gaits
//! imported with `--velocity`). Each gait's commanded velocity is read by axis name (`vx`,
//! `vy`; a library without a `vy` axis is at vy = 0; one without axes does not say its speed
//! and is refused); the gaits must fill a vx (x vy) grid, once each, and agree in outputs,
//! Bezier degree and (known) terrain.
use super::import::grid::{describe_points, drop_constant, grid, TOL, VELOCITY_AXES};
use super::import::{library, sha256_of_files};
use super::{GaitLibrary, Grid, Provenance, Terrain};

/// One input: its file name (for messages and provenance), sha256 of its bytes, the library.
pub struct Input {
    /// File name as given.
    pub name: String,
    /// sha256 of the file's bytes (hex).
    pub sha256: String,
    /// The loaded, validated library.
    pub lib: GaitLibrary,
}

fn fmt(x: f64) -> String {
    format!("{}", ((x * 1e6).round() / 1e6) + 0.0)
}

/// Merges the inputs. Errors name the file concerned (`b.json: outputs differ from a.json's`),
/// or the duplicate or missing grid points.
pub fn merge(inputs: &[Input]) -> Result<GaitLibrary, String> {
    let first = inputs.first().ok_or("no input files")?;
    let g0 = first.lib.gaits.first().ok_or_else(|| format!("{}: no gaits", first.name))?;
    let has_vy = inputs.iter().any(|i| i.lib.grid.axes.iter().any(|a| a.name == "vy"));
    let names: Vec<String> = VELOCITY_AXES.iter().take(if has_vy { 2 } else { 1 }).map(|s| s.to_string()).collect();
    let mut terrain = Terrain::Unknown;
    let mut terrain_from = String::new();
    let mut gaits = Vec::new();
    let mut owner: Vec<(Vec<f64>, &str)> = Vec::new();
    for inp in inputs {
        let lib = &inp.lib;
        if lib.grid.axes.is_empty() {
            return Err(format!(
                "{}: no velocity grid axes, so its gait's speed is unknown (import single solutions with --velocity VX[,VY])",
                inp.name
            ));
        }
        if let Some(a) = lib.grid.axes.iter().find(|a| !VELOCITY_AXES.contains(&a.name.as_str())) {
            return Err(format!("{}: grid axis {:?} is not vx or vy", inp.name, a.name));
        }
        if lib.terrain != Terrain::Unknown {
            if terrain != Terrain::Unknown && terrain != lib.terrain {
                return Err(format!("{}: terrain {} differs from {terrain_from}'s {}", inp.name, lib.terrain.spec(), terrain.spec()));
            }
            if terrain == Terrain::Unknown {
                terrain = lib.terrain.clone();
                terrain_from = inp.name.clone();
            }
        }
        for g in &lib.gaits {
            if g.right.outputs != g0.right.outputs {
                return Err(format!(
                    "{}: outputs [{}] differ from {}'s [{}]",
                    inp.name,
                    g.right.outputs.join(", "),
                    first.name,
                    g0.right.outputs.join(", ")
                ));
            }
            if g.bezier_degree != g0.bezier_degree {
                return Err(format!("{}: Bezier degree {} differs from {}'s {}", inp.name, g.bezier_degree, first.name, g0.bezier_degree));
            }
            let coord = |n: &str| lib.grid.axes.iter().position(|a| a.name == n).map_or(0.0, |k| g.velocity[k]);
            let v: Vec<f64> = names.iter().map(|n| coord(n)).collect();
            if let Some((_, other)) = owner.iter().find(|(w, _)| w.iter().zip(&v).all(|(a, b)| (a - b).abs() < TOL)) {
                let at = names.iter().zip(&v).map(|(n, x)| format!("{n} = {}", fmt(*x))).collect::<Vec<_>>().join(", ");
                let who = if *other == inp.name {
                    format!("{other} has two gaits")
                } else {
                    format!("{other} and {} both have a gait", inp.name)
                };
                return Err(format!("{who} at {at}"));
            }
            owner.push((v.clone(), &inp.name));
            let mut g = g.clone();
            g.velocity = v;
            gaits.push(g);
        }
    }
    let pts: Vec<Vec<f64>> = gaits.iter().map(|g| g.velocity.clone()).collect();
    let gridded = grid(&names, gaits).map_err(|e| {
        if e.starts_with("velocity points are not a grid") {
            format!("the gaits do not fill a velocity grid: {}", describe_points(&names, &pts))
        } else {
            e
        }
    })?;
    let g = drop_constant(gridded);
    let mut lib = library(Grid { axes: g.axes }, g.gaits);
    lib.terrain = terrain;
    let mut formats: Vec<&str> = Vec::new();
    for i in inputs {
        if !formats.contains(&i.lib.provenance.source_format.as_str()) {
            formats.push(&i.lib.provenance.source_format);
        }
    }
    let base = |n: &str| std::path::Path::new(n).file_name().map_or(n.to_string(), |s| s.to_string_lossy().to_string());
    let hashes: Vec<(String, String)> = inputs.iter().map(|i| (base(&i.name), i.sha256.clone())).collect();
    lib.provenance = Provenance {
        source: hashes.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" + "),
        sha256: sha256_of_files(&hashes),
        tool: format!("mtc-gait-merge {}", env!("CARGO_PKG_VERSION")),
        source_format: format!("merge of {}", formats.join(", ")),
    };
    super::validate::validate(&lib)?;
    Ok(lib)
}
