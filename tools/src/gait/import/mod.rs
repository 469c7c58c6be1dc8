//! Importers from the gait files Cassie users have (see `docs/gait-format.md`, "Importers"):
//!
//! - [`frost_mat`]: raw FROST optimization results, MATLAB v5 (UMich `GaitLibrary_v1.mat`).
//! - [`frost_output_mat`]: output-space libraries, MATLAB v5 (UMich `GaitLibrary_output_v1.mat`).
//! - [`caltech_yaml`]: the Caltech YAML library (`20200927.yaml`).
//!
//! Each keeps its source's own output names, converts FROST's phase range `p = [tf, t0]` (or the
//! flipped `[t0, tf]`) to [`Phase`], reads coefficient vectors column-major, and makes a missing
//! stance side by [`relabel`](super::relabel::relabel).
use super::{relabel::relabel, Axis, Domain, Gait, GaitLibrary, Grid, Phase, Provenance, Stance, Terrain, FORMAT};
use crate::error::{Error, Result};
use sha2::{Digest, Sha256};
use std::path::Path;

pub mod caltech_yaml;
pub mod frost_mat;
pub mod frost_output_mat;

/// Version of the importers, recorded in provenance.
pub const IMPORTER_VERSION: &str = env!("CARGO_PKG_VERSION");

/// A source format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Raw FROST results (`GaitLibrary` cell of `{opt, velocity}`).
    FrostMat,
    /// Output-space library (`GaitLibrary_output` with `RightStance.HAlpha`...).
    FrostOutputMat,
    /// Caltech YAML (`domain` grid of `{vd_x, vd_y, right, left}`).
    CaltechYaml,
}

impl Format {
    /// Every format, with its command-line name.
    pub const ALL: [(Format, &'static str); 3] =
        [(Format::FrostMat, "frost-mat"), (Format::FrostOutputMat, "frost-output-mat"), (Format::CaltechYaml, "caltech-yaml")];

    /// The command-line name (`frost-mat` ...).
    pub fn name(self) -> &'static str {
        Format::ALL.iter().find(|(f, _)| *f == self).map(|(_, n)| *n).unwrap_or("?")
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> std::result::Result<Format, String> {
        Format::ALL.iter().find(|(_, n)| *n == s).map(|(f, _)| *f).ok_or_else(|| {
            format!("unknown format {s:?} (expected frost-mat, frost-output-mat or caltech-yaml)")
        })
    }
}

/// Guesses the format from the content (MAT header and variable names, else YAML with `domain`).
/// `mat` is the parsed MAT-file when the bytes are one.
fn detect(bytes: &[u8], mat: Option<&crate::mat5::MatFile>) -> std::result::Result<Format, String> {
    if let Some(m) = mat {
        if m.var("GaitLibrary_output").is_some() {
            return Ok(Format::FrostOutputMat);
        }
        if m.var("GaitLibrary").is_some() {
            return Ok(Format::FrostMat);
        }
        let names: Vec<&str> = m.vars.iter().map(|(n, _)| n.as_str()).collect();
        return Err(format!(
            "unknown format: MAT-file without GaitLibrary or GaitLibrary_output (variables: {})",
            names.join(", ")
        ));
    }
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]);
    if head.lines().any(|l| l.trim_end() == "domain:" || l.starts_with("domain:")) {
        return Ok(Format::CaltechYaml);
    }
    Err("unknown format: neither a MATLAB 5.0 MAT-file nor a YAML file with `domain:` (use --format)".into())
}

/// Imports `path`. `format` overrides detection; `terrain` overrides the (usually unknown) terrain.
pub fn import(path: &Path, format: Option<Format>, terrain: Option<Terrain>) -> Result<GaitLibrary> {
    let file = path.display().to_string();
    let bad = |m: String| Error::bad(format!("{file}: {m}"));
    let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    if bytes.is_empty() {
        return Err(bad("empty file".into()));
    }
    let is_mat = bytes.starts_with(b"MATLAB");
    let mat = if is_mat && format != Some(Format::CaltechYaml) { Some(crate::mat5::parse(&bytes).map_err(bad)?) } else { None };
    let fmt = match format {
        Some(f) => f,
        None => detect(&bytes, mat.as_ref()).map_err(bad)?,
    };
    let mut lib = match fmt {
        Format::FrostMat | Format::FrostOutputMat => {
            let m = mat.as_ref().ok_or_else(|| bad(format!("--format {} needs a MATLAB 5.0 MAT-file", fmt.name())))?;
            if fmt == Format::FrostMat { frost_mat::import(m) } else { frost_output_mat::import(m) }
        }
        Format::CaltechYaml => caltech_yaml::import(&bytes),
    }
    .map_err(bad)?;
    lib.name = path.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
    if let Some(t) = terrain {
        lib.terrain = t;
    }
    lib.provenance = Provenance {
        source: path.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_default(),
        sha256: Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect(),
        tool: format!("mtc-import-{} {IMPORTER_VERSION}", fmt.name()),
        source_format: fmt.name().into(),
    };
    super::validate::validate(&lib).map_err(bad)?;
    Ok(lib)
}

/// FROST phase range `p` (either `[tf, t0]` or flipped `[t0, tf]`) to a [`Phase`]: the larger
/// value is tf. Errors when the two are equal or not finite.
pub fn phase_from_range(p: &[f64]) -> std::result::Result<Phase, String> {
    match p {
        [a, b] if a.is_finite() && b.is_finite() && a != b => {
            Ok(Phase { variable: "time".into(), t0: a.min(*b), tf: a.max(*b) })
        }
        _ => Err(format!("expected a phase range of 2 distinct finite values, found {p:?}")),
    }
}

/// Splits a column-major `n_out x (M+1)` vector into rows; errors when the length is not a multiple.
pub fn rows_col_major(v: &[f64], n_out: usize) -> std::result::Result<Vec<Vec<f64>>, String> {
    if n_out == 0 || v.len() % n_out != 0 || v.len() < n_out {
        return Err(format!("{} coefficients are not {n_out} outputs x (degree + 1)", v.len()));
    }
    let cols = v.len() / n_out;
    Ok((0..n_out).map(|i| (0..cols).map(|j| v[i + n_out * j]).collect()).collect())
}

/// A stance domain as its source gives it: the source's own output names and coefficient rows;
/// no own phase, residuals or samples (set them on the result when the source has them).
pub fn source_domain(stance: Stance, outputs: &[&str], coefficients: Vec<Vec<f64>>) -> Domain {
    Domain {
        stance,
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        coefficients,
        phase: None,
        relabeled_from: None,
        fit_residual: None,
        samples: None,
    }
}

/// A gait from its two domains: step time `tf - t0` of `phase`, degree from the coefficient rows
/// (0 for a domain without outputs; validation refuses those), no step width or orbit.
pub fn gait(velocity: Vec<f64>, phase: Phase, right: Domain, left: Domain) -> Gait {
    Gait {
        velocity,
        step_time: phase.tf - phase.t0,
        bezier_degree: right.coefficients.first().map_or(0, |r| r.len().saturating_sub(1)),
        phase,
        step_width: None,
        right,
        left,
        orbit: None,
    }
}

/// A domain pair where either side may be missing: the missing one is made by relabeling.
pub fn complete_pair(right: Option<Domain>, left: Option<Domain>) -> std::result::Result<(Domain, Domain), String> {
    match (right, left) {
        (Some(r), Some(l)) => Ok((r, l)),
        (Some(r), None) => Ok((r.clone(), relabel(&r)?)),
        (None, Some(l)) => Ok((relabel(&l)?, l)),
        (None, None) => Err("neither right nor left stance given".into()),
    }
}

/// Puts gaits (each with velocity `[vx, vy]`) on a grid: axes are the distinct values (within
/// 1e-9); an axis with one value is dropped, so a constant vy gives a 1-D grid in vx. The grid
/// must be complete (one gait per point). Gaits come back row-major, vy fastest.
pub fn grid_gaits(mut gaits: Vec<Gait>) -> std::result::Result<(Grid, Vec<Gait>), String> {
    let names = ["vx", "vy"];
    let mut axes: Vec<Axis> = Vec::new();
    let mut keep = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let mut vals: Vec<f64> = gaits.iter().map(|g| g.velocity[k]).collect();
        vals.sort_by(f64::total_cmp);
        vals.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        if vals.len() > 1 {
            axes.push(Axis { name: (*name).into(), values: vals });
            keep.push(k);
        }
    }
    let n: usize = axes.iter().map(|a| a.values.len()).product();
    if gaits.len() != n {
        return Err(format!("{} gaits do not fill the {} points of the velocity grid", gaits.len(), n));
    }
    let index = |g: &Gait| -> usize {
        let mut i = 0;
        for (a, &k) in axes.iter().zip(&keep) {
            let j = a.values.iter().position(|v| (v - g.velocity[k]).abs() < 1e-9).unwrap_or(0);
            i = i * a.values.len() + j;
        }
        i
    };
    gaits.sort_by_key(|g| index(g));
    for w in gaits.windows(2) {
        if index(&w[0]) == index(&w[1]) {
            return Err(format!("two gaits at velocity {:?}", w[0].velocity));
        }
    }
    for g in &mut gaits {
        // snap to the axis values and keep one entry per grid axis
        g.velocity = axes
            .iter()
            .zip(&keep)
            .map(|(a, &k)| *a.values.iter().find(|v| (**v - g.velocity[k]).abs() < 1e-9).unwrap_or(&g.velocity[k]))
            .collect();
    }
    Ok((Grid { axes }, gaits))
}

/// A library shell (name and provenance are filled in by [`import`]).
pub fn library(grid: Grid, gaits: Vec<Gait>) -> GaitLibrary {
    GaitLibrary {
        format: FORMAT.into(),
        name: String::new(),
        terrain: Terrain::Unknown,
        grid,
        gaits,
        provenance: Provenance { source: String::new(), sha256: String::new(), tool: String::new(), source_format: String::new() },
    }
}
