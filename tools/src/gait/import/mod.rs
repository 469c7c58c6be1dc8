//! Importers from the gait files Cassie users have (see `docs/gait-format.md`, "Importers"):
//!
//! - [`frost_mat`]: raw FROST optimization results, MATLAB v5 (UMich `GaitLibrary_v1.mat`).
//! - [`frost_solution_mat`]: one FROST solution saved as loose variables (`00dms.mat`).
//! - [`frost_output_mat`]: output-space libraries, flat or as grid arrays (UMich
//!   `GaitLibrary_output_v1.mat`); [`frost_output_split`]: the same split across files.
//! - [`caltech_yaml`]: the Caltech YAML library (`20200927.yaml`); [`caltech_mat`]: Caltech
//!   libraries saved as MAT (`nested_lib`, and the older 1-D `lib`); shared: [`caltech`].
//!
//! Each importer keeps its source's own output names, converts FROST's phase range
//! `p = [tf, t0]` (or the flipped `[t0, tf]`) to [`Phase`], reads coefficient vectors
//! column-major, makes a missing stance side by [`relabel`](super::relabel::relabel), and
//! returns [`Points`]: gaits with their coordinates (`vx`, `vy`, maybe `height`). [`import`]
//! puts them on a grid ([`grid`]), slices extra axes (`--slice height=0.85`), validates, and
//! records provenance.
use super::{relabel::relabel, Domain, Gait, GaitLibrary, Grid, Phase, Provenance, Stance, Terrain, FORMAT};
use crate::error::{Error, Result};
use crate::mat5::MatFile;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

pub mod caltech;
pub mod caltech_mat;
pub mod caltech_yaml;
pub mod frost_mat;
pub mod frost_output_mat;
pub mod frost_output_split;
pub mod frost_solution_mat;
pub mod grid;

/// Version of the importers, recorded in provenance.
pub const IMPORTER_VERSION: &str = env!("CARGO_PKG_VERSION");

/// A source format (layout).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Raw FROST results (`GaitLibrary` cell of `{opt, velocity}`).
    FrostMat,
    /// One FROST solution as loose variables (`params`, `states`, `tspan`).
    FrostSolutionMat,
    /// Output-space library (`GaitLibrary_output` with `RightStance.HAlpha`...), flat or grid arrays.
    FrostOutputMat,
    /// Output-space library split across files (`..._RightStance_HAlpha.mat`, `..._ct.mat`, ...).
    FrostOutputSplit,
    /// Caltech YAML (`domain` grid of `{vd_x, vd_y, right, left}`).
    CaltechYaml,
    /// Caltech MAT (`nested_lib` cell grid of `{vd_x, vd_y, right, left}`).
    CaltechNestedMat,
    /// Older Caltech MAT (`lib` rows `[vd_x, vd_y, coefficients]`, right stance only).
    CaltechLibMat,
}

impl Format {
    /// Every format, with its command-line name.
    pub const ALL: [(Format, &'static str); 7] = [
        (Format::FrostMat, "frost-mat"),
        (Format::FrostSolutionMat, "frost-solution-mat"),
        (Format::FrostOutputMat, "frost-output-mat"),
        (Format::FrostOutputSplit, "frost-output-split"),
        (Format::CaltechYaml, "caltech-yaml"),
        (Format::CaltechNestedMat, "caltech-nested-mat"),
        (Format::CaltechLibMat, "caltech-lib-mat"),
    ];

    /// The command-line name (`frost-mat` ...).
    pub fn name(self) -> &'static str {
        Format::ALL.iter().find(|(f, _)| *f == self).map(|(_, n)| *n).unwrap_or("?")
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> std::result::Result<Format, String> {
        Format::ALL.iter().find(|(_, n)| *n == s).map(|(f, _)| *f).ok_or_else(|| {
            let all = Format::ALL.iter().map(|(_, n)| *n).collect::<Vec<_>>().join(", ");
            format!("unknown format {s:?} (expected one of {all})")
        })
    }
}

/// The MAT-file variables that identify each single-file MAT layout, in detection order.
const MAT_LAYOUTS: [(&str, Format); 4] = [
    ("GaitLibrary_output", Format::FrostOutputMat),
    ("GaitLibrary", Format::FrostMat),
    ("nested_lib", Format::CaltechNestedMat),
    ("lib", Format::CaltechLibMat),
];

/// Variables of a loose single solution.
const SOLUTION_VARS: [&str; 3] = ["params", "states", "tspan"];

/// What an importer read: gaits whose `velocity` holds one coordinate per name in `names`
/// (`vx`, `vy` in m/s; `height` in m), not yet on a grid. `origin` names the source of the
/// coordinates in grid errors (`GaitLibrary_output.Velocity`, `domain`).
#[derive(Debug, Clone)]
pub struct Points {
    /// Coordinate names.
    pub names: Vec<String>,
    /// The gaits, coordinates in `velocity`.
    pub gaits: Vec<Gait>,
    /// Where the coordinates come from, for messages.
    pub origin: String,
}

impl Points {
    /// Points from names, gaits and origin.
    pub fn new(names: &[&str], gaits: Vec<Gait>, origin: &str) -> Points {
        Points { names: names.iter().map(|s| s.to_string()).collect(), gaits, origin: origin.into() }
    }
}

/// What `mtc gait import` may be told besides the files.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Override layout detection.
    pub format: Option<Format>,
    /// Terrain the gaits are for (the files do not say).
    pub terrain: Option<Terrain>,
    /// `--velocity VX[,VY]` (m/s) for a file that does not carry its speed.
    pub velocity: Option<Vec<f64>>,
    /// `--slice NAME=VALUE`: remove grid axis NAME at VALUE (e.g. `height` = 0.85 m).
    pub slice: Vec<(String, f64)>,
}

/// Guesses the layout from the content (MAT variables, else YAML with `domain`). `mat` is the
/// parsed MAT-file when the bytes are one. Errors say which layouts were tried.
fn detect(path: &Path, bytes: &[u8], mat: Option<&MatFile>) -> std::result::Result<Format, String> {
    if let Some(m) = mat {
        if let Some((_, f)) = MAT_LAYOUTS.iter().find(|(v, _)| m.var(v).is_some()) {
            return Ok(*f);
        }
        if SOLUTION_VARS.iter().all(|v| m.var(v).is_some()) {
            return Ok(Format::FrostSolutionMat);
        }
        if let Some(p) = frost_output_split::part(path, m) {
            let s = frost_output_split::PARTS.iter().find(|(q, _)| *q == p).map(|(_, s)| *s).unwrap_or("?");
            return Err(format!(
                "one part ({s}) of an output library split across files: import the parts together, \
                 mtc gait import X_RightStance_HAlpha.mat X_LeftStance_HAlpha.mat X_ct.mat X_Velocity.mat -o OUT.json"
            ));
        }
        let names: Vec<&str> = m.vars.iter().map(|(n, _)| n.as_str()).filter(|n| !n.is_empty()).collect();
        let tried = MAT_LAYOUTS.iter().map(|(v, f)| format!("{v} ({})", f.name())).collect::<Vec<_>>().join(", ");
        let objects = m.objects();
        let obj = if objects.is_empty() {
            String::new()
        } else {
            let classes: Vec<&str> = objects.iter().map(|(_, c)| c.as_str()).collect();
            format!("; it {} (at {})", crate::mat5::objects_message(&classes), objects[0].0)
        };
        return Err(format!(
            "unknown format: MAT-file with none of the gait library layouts (tried {tried}, params + states + tspan (frost-solution-mat)); variables: {}{obj}",
            names.join(", ")
        ));
    }
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]);
    if head.lines().any(|l| l.trim_end() == "domain:" || l.starts_with("domain:")) {
        return Ok(Format::CaltechYaml);
    }
    Err("unknown format: neither a MATLAB 5.0 MAT-file nor a YAML file with `domain:` (use --format)".into())
}

fn file_name(p: &Path) -> String {
    p.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| p.display().to_string())
}

fn sha256_hex(b: &[u8]) -> String {
    Sha256::digest(b).iter().map(|x| format!("{x:02x}")).collect()
}

/// sha256 of several files: of the lines `SHA256  NAME` (as `sha256sum` prints them) sorted by
/// name. One file: the sha256 of its bytes.
pub fn sha256_of_files(files: &[(String, String)]) -> String {
    if let [(_, h)] = files {
        return h.clone();
    }
    let mut v: Vec<&(String, String)> = files.iter().collect();
    v.sort();
    sha256_hex(v.iter().map(|(n, h)| format!("{h}  {n}\n")).collect::<String>().as_bytes())
}

/// Imports one file, or an output library split across several. Errors start with the file.
pub fn import(files: &[PathBuf], o: &Options) -> Result<GaitLibrary> {
    match files {
        [] => Err(Error::bad("mtc gait import: no input file")),
        [one] => import_one(one, o),
        many => import_split(many, o),
    }
}

fn read(path: &Path) -> Result<Vec<u8>> {
    let bad = |m: String| Error::bad(format!("{}: {m}", path.display()));
    let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    if bytes.is_empty() {
        return Err(bad("empty file".into()));
    }
    Ok(bytes)
}

fn import_one(path: &Path, o: &Options) -> Result<GaitLibrary> {
    let file = path.display().to_string();
    let bad = |m: String| Error::bad(format!("{file}: {m}"));
    let bytes = read(path)?;
    let is_mat = bytes.starts_with(b"MATLAB");
    let mat = if is_mat && o.format != Some(Format::CaltechYaml) { Some(crate::mat5::parse(&bytes).map_err(bad)?) } else { None };
    let fmt = match o.format {
        Some(f) => f,
        None => detect(path, &bytes, mat.as_ref()).map_err(bad)?,
    };
    let stem = path.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
    let mut notes = Vec::new();
    if let Some(n) = mat.as_ref().map(|m| m.unterminated_streams).filter(|n| *n > 0) {
        notes.push(format!("{n} compressed element(s) without the zlib end marker or checksum"));
    }
    if o.velocity.is_some() && fmt != Format::FrostSolutionMat {
        return Err(bad(format!(
            "--velocity: this file ({}) carries its own velocities; --velocity is for single solutions (frost-solution-mat)",
            fmt.name()
        )));
    }
    let m = || mat.as_ref().ok_or_else(|| bad(format!("--format {} needs a MATLAB 5.0 MAT-file", fmt.name())));
    let points = match fmt {
        Format::FrostMat => frost_mat::import(m()?),
        Format::FrostOutputMat => frost_output_mat::import(m()?),
        Format::CaltechNestedMat => caltech_mat::import_nested(m()?),
        Format::CaltechLibMat => caltech_mat::import_lib(m()?),
        Format::CaltechYaml => caltech_yaml::import(&bytes),
        Format::FrostOutputSplit => Err(
            "--format frost-output-split: a split library is several files: X_RightStance_HAlpha.mat [X_LeftStance_HAlpha.mat] X_ct.mat X_Velocity.mat".into(),
        ),
        Format::FrostSolutionMat => {
            let v = match (&o.velocity, frost_solution_mat::velocity_from_name(&stem)) {
                (Some(v), _) => v.clone(),
                (None, Some(v)) => {
                    notes.push(format!("vx = {} m/s from the file name", v[0]));
                    v
                }
                (None, None) => {
                    return Err(bad("a single FROST solution does not carry its speed, nor does the file name (NNdms): give --velocity VX[,VY] (m/s)".into()))
                }
            };
            frost_solution_mat::import(m()?, &v)
        }
    }
    .map_err(bad)?;
    let hashes = vec![(file_name(path), sha256_hex(&bytes))];
    finish(points, o, fmt, stem, hashes, notes).map_err(bad)
}

fn import_split(paths: &[PathBuf], o: &Options) -> Result<GaitLibrary> {
    let names = paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
    if let Some(f) = o.format.filter(|f| *f != Format::FrostOutputSplit) {
        return Err(Error::bad(format!("{names}: --format {} reads one file; several files are read as frost-output-split", f.name())));
    }
    if o.velocity.is_some() {
        return Err(Error::bad(format!("{names}: --velocity: a split library carries its own velocities")));
    }
    let mut files = Vec::with_capacity(paths.len());
    let mut hashes = Vec::new();
    for p in paths {
        let bytes = read(p)?;
        let m = crate::mat5::parse(&bytes).map_err(|e| Error::bad(format!("{}: {e}", p.display())))?;
        hashes.push((file_name(p), sha256_hex(&bytes)));
        files.push((p.display().to_string(), p.as_path(), m));
    }
    let points = frost_output_split::import(&files).map_err(Error::bad)?;
    // the name: the stems' common start, without a trailing `_` (GaitLibrary_ct -> GaitLibrary)
    let stems: Vec<String> = paths.iter().map(|p| p.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default()).collect();
    let mut common = stems[0].clone();
    for s in &stems[1..] {
        let n = common.chars().zip(s.chars()).take_while(|(a, b)| a == b).count();
        common = common.chars().take(n).collect();
    }
    let common = common.trim_end_matches(['_', '-', '.']).to_string();
    finish(points, o, Format::FrostOutputSplit, common, hashes, vec![]).map_err(|e| {
        // errors that already start with the file they concern keep just that file
        if paths.iter().any(|p| e.starts_with(&format!("{}: ", p.display()))) {
            Error::bad(e)
        } else {
            Error::bad(format!("{names}: {e}"))
        }
    })
}

/// Grid, slice, validate; name, terrain and provenance.
fn finish(
    p: Points,
    o: &Options,
    fmt: Format,
    name: String,
    hashes: Vec<(String, String)>,
    mut notes: Vec<String>,
) -> std::result::Result<GaitLibrary, String> {
    let origin = p.origin.clone();
    let mut g = grid::grid(&p.names, p.gaits).map_err(|e| format!("{origin}: {e}"))?;
    for (axis, value) in &o.slice {
        let (s, note) = grid::slice(g, axis, *value)?;
        g = s;
        notes.push(format!("slice {note}"));
    }
    let g = grid::drop_constant(g);
    grid::check_velocity_axes(&g).map_err(|e| format!("{origin}: {e}"))?;
    let mut lib = library(Grid { axes: g.axes }, g.gaits);
    lib.name = name;
    if let Some(t) = &o.terrain {
        lib.terrain = t.clone();
    }
    let mut tool = format!("mtc-import-{} {IMPORTER_VERSION}", fmt.name());
    for n in &notes {
        tool.push_str("; ");
        tool.push_str(n);
    }
    lib.provenance = Provenance {
        source: hashes.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" + "),
        sha256: sha256_of_files(&hashes),
        tool,
        source_format: fmt.name().into(),
    };
    super::validate::validate(&lib)?;
    Ok(lib)
}

/// Puts gaits (each with velocity `[vx, vy]`) on a grid ([`grid::grid`]); an axis with one
/// value is dropped (a constant vy gives a 1-D grid in vx) when there is more than one gait.
/// Gaits come back row-major, vy fastest.
pub fn grid_gaits(gaits: Vec<Gait>) -> std::result::Result<(Grid, Vec<Gait>), String> {
    let g = grid::drop_constant(grid::grid(&["vx".into(), "vy".into()], gaits)?);
    Ok((Grid { axes: g.axes }, g.gaits))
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

/// FROST phase range `p` (either `[tf, t0]` or flipped `[t0, tf]`) to a [`Phase`]: the larger
/// value is tf. Errors when the two are equal or not finite.
pub fn phase_from_range(p: &[f64]) -> std::result::Result<Phase, String> {
    match p {
        [a, b] if a.is_finite() && b.is_finite() && a != b => Ok(Phase { variable: "time".into(), t0: a.min(*b), tf: a.max(*b) }),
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
