//! `mtc-samples/1`: sampled output trajectories, the input of `mtc gait fit`, and fitting them
//! into an `mtc-gait/1` library. See `docs/gait-format.md`, "Samples format".
//!
//! ```json
//! {"format": "mtc-samples/1", "name": "walk", "terrain": {"kind": "flat"},
//!  "grid": {"axes": [{"name": "vx", "values": [0.0, 0.5]}]},
//!  "gaits": [{"velocity": [0.0], "t0": 0.0, "tf": 0.4,
//!             "right": {"outputs": ["a", "b"], "t": [0.0, 0.1, ...], "y": [[...], [...]]},
//!             "left": null}, ...]}
//! ```
//! `t0`/`tf` default to the first/last sample time of the right (else left) side; a missing side
//! is made by relabeling. `y` has one row per output, each as long as `t`.
use super::import::{complete_pair, gait, library};
use super::{Domain, GaitLibrary, Grid, Phase, Provenance, Stance, Terrain};
use crate::bezier_fit::{fit, Ends};
use serde::Deserialize;

/// The format tag of a samples file.
pub const SAMPLES_FORMAT: &str = "mtc-samples/1";

/// A samples file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplesFile {
    /// Always [`SAMPLES_FORMAT`].
    pub format: String,
    /// Library name (default: the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Terrain (default unknown).
    #[serde(default)]
    pub terrain: Option<Terrain>,
    /// Velocity grid (default: no axes, one gait).
    #[serde(default)]
    pub grid: Grid,
    /// One entry per grid point, row-major (last axis fastest).
    pub gaits: Vec<SampledGait>,
}

/// Samples of one gait.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampledGait {
    /// Velocity of the grid point (one entry per axis, m/s).
    #[serde(default)]
    pub velocity: Vec<f64>,
    /// Step start time (s); default the first sample time.
    #[serde(default)]
    pub t0: Option<f64>,
    /// Step end time (s); default the last sample time.
    #[serde(default)]
    pub tf: Option<f64>,
    /// Right-stance samples.
    #[serde(default)]
    pub right: Option<SampledDomain>,
    /// Left-stance samples.
    #[serde(default)]
    pub left: Option<SampledDomain>,
}

/// Samples of one stance domain.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampledDomain {
    /// Output names.
    pub outputs: Vec<String>,
    /// Sample times (s), strictly increasing, within [t0, tf].
    pub t: Vec<f64>,
    /// Values, one row per output (rad, m), each `t.len()` long.
    pub y: Vec<Vec<f64>>,
}

fn fit_domain(p: &str, d: &SampledDomain, stance: Stance, phase: &Phase, degree: usize, fix_ends: bool) -> Result<Domain, String> {
    if d.outputs.is_empty() {
        return Err(format!("{p}.outputs: empty"));
    }
    if d.y.len() != d.outputs.len() {
        return Err(format!("{p}.y: expected {} rows (one per output), found {}", d.outputs.len(), d.y.len()));
    }
    if let Some(k) = d.t.iter().position(|x| !x.is_finite()) {
        return Err(format!("{p}.t[{k}]: {} is not finite", d.t[k]));
    }
    if let Some(k) = d.t.windows(2).position(|w| w[1] <= w[0]) {
        return Err(format!("{p}.t[{}]: {} is not greater than {} (times must increase strictly)", k + 1, d.t[k + 1], d.t[k]));
    }
    let span = phase.tf - phase.t0;
    let s: Vec<f64> = d.t.iter().map(|t| (t - phase.t0) / span).collect();
    if let Some(k) = s.iter().position(|x| !(-1e-12..=1.0 + 1e-12).contains(x)) {
        return Err(format!("{p}.t[{k}]: {} outside [t0, tf] = [{}, {}]", d.t[k], phase.t0, phase.tf));
    }
    let s: Vec<f64> = s.into_iter().map(|x| x.clamp(0.0, 1.0)).collect();
    if fix_ends && (s.first() != Some(&0.0) || s.last() != Some(&1.0)) {
        return Err(format!("{p}.t: --fix-ends needs samples at t0 and tf"));
    }
    let mut coefficients = Vec::new();
    let mut resid = Vec::new();
    for (i, row) in d.y.iter().enumerate() {
        let rp = format!("{p}.y[{i}]");
        if row.len() != d.t.len() {
            return Err(format!("{rp}: expected {} values (one per time), found {}", d.t.len(), row.len()));
        }
        if let Some(k) = row.iter().position(|x| !x.is_finite()) {
            return Err(format!("{rp}[{k}]: {} is not finite", row[k]));
        }
        let ends = if fix_ends { Ends { start: row.first().copied(), end: row.last().copied() } } else { Ends::default() };
        let f = fit(&s, row, degree, ends).map_err(|e| format!("{rp}: {e}"))?;
        coefficients.push(f.coeffs);
        resid.push(f.rms);
    }
    Ok(Domain { stance, outputs: d.outputs.clone(), coefficients, phase: None,
        relabeled_from: None, fit_residual: Some(resid), samples: None })
}

/// Fits every domain of `sf` to degree `degree` (optionally fixing the end values to the first
/// and last samples) and returns the library (provenance left for the caller). Errors carry the
/// field path, e.g. `gaits[0].right.y[2]: expected 21 values (one per time), found 20`.
pub fn fit_library(sf: &SamplesFile, degree: usize, fix_ends: bool) -> Result<GaitLibrary, String> {
    if sf.format != SAMPLES_FORMAT {
        return Err(format!("format: expected {SAMPLES_FORMAT:?}, found {:?}", sf.format));
    }
    let mut gaits = Vec::with_capacity(sf.gaits.len());
    for (k, g) in sf.gaits.iter().enumerate() {
        let p = format!("gaits[{k}]");
        let any = g.right.as_ref().or(g.left.as_ref()).ok_or(format!("{p}: neither right nor left given"))?;
        let t0 = g.t0.or(any.t.first().copied()).ok_or(format!("{p}: no samples"))?;
        let tf = g.tf.or(any.t.last().copied()).ok_or(format!("{p}: no samples"))?;
        if !(t0.is_finite() && tf.is_finite() && tf > t0) {
            return Err(format!("{p}: tf = {tf} must be greater than t0 = {t0}"));
        }
        let phase = Phase { variable: "time".into(), t0, tf };
        let r = g.right.as_ref().map(|d| fit_domain(&format!("{p}.right"), d, Stance::Right, &phase, degree, fix_ends)).transpose()?;
        let l = g.left.as_ref().map(|d| fit_domain(&format!("{p}.left"), d, Stance::Left, &phase, degree, fix_ends)).transpose()?;
        let (right, left) = complete_pair(r, l).map_err(|e| format!("{p}: {e}"))?;
        gaits.push(gait(g.velocity.clone(), phase, right, left));
    }
    let mut lib = library(sf.grid.clone(), gaits);
    lib.name = sf.name.clone().unwrap_or_default();
    lib.terrain = sf.terrain.clone().unwrap_or(Terrain::Unknown);
    lib.provenance = Provenance { source: String::new(), sha256: String::new(), tool: String::new(), source_format: SAMPLES_FORMAT.into() };
    super::validate::validate(&lib)?;
    Ok(lib)
}
