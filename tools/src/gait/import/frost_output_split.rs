//! An output-space library split across files (`frost-output-split`), one array per file:
//! `GaitLibrary_RightStance_HAlpha.mat`, `GaitLibrary_LeftStance_HAlpha.mat` (either may be
//! missing, then relabeled), `GaitLibrary_ct.mat`, `GaitLibrary_Velocity.mat`. The arrays are
//! those of [`super::frost_output_mat`] (e.g. HAlpha 11x11x11x60 = a 3-D grid of 10 outputs x
//! 6 coefficients column-major per gait, `Velocity` 3x11x11x11 = `[vx; vy; height]`).
//!
//! A file's part is told by its name's ending (`RightStance_HAlpha`, `LeftStance_HAlpha`, `ct`,
//! `Velocity`, case-insensitive), else by a variable name with that ending. The array is the
//! variable with that ending, else the file's only variable.
use super::frost_output_mat::{points as arrays_points, Arr, Arrays};
use super::Points;
use crate::mat5::MatFile;
use std::path::Path;

/// The parts, in the order of [`PARTS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// `..._RightStance_HAlpha`
    Right,
    /// `..._LeftStance_HAlpha`
    Left,
    /// `..._ct`
    Ct,
    /// `..._Velocity`
    Velocity,
}

/// The name endings of the parts.
pub const PARTS: [(Part, &str); 4] =
    [(Part::Right, "RightStance_HAlpha"), (Part::Left, "LeftStance_HAlpha"), (Part::Ct, "ct"), (Part::Velocity, "Velocity")];

fn ends(name: &str, suffix: &str) -> bool {
    let (n, s) = (name.to_ascii_lowercase(), suffix.to_ascii_lowercase());
    n == s || n.ends_with(&format!("_{s}")) || n.ends_with(&format!(".{s}"))
}

/// The part a file holds, from its name or its variables.
pub fn part(path: &Path, m: &MatFile) -> Option<Part> {
    let stem = path.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
    PARTS
        .iter()
        .find(|(_, s)| ends(&stem, s))
        .or_else(|| PARTS.iter().find(|(_, s)| m.vars.iter().any(|(n, _)| ends(n, s))))
        .map(|(p, _)| *p)
}

fn suffix(p: Part) -> &'static str {
    PARTS.iter().find(|(q, _)| *q == p).map(|(_, s)| *s).unwrap_or("?")
}

/// Imports the parts. `files` are (file name for messages, its path, parsed file). Errors start
/// with the file they concern.
pub fn import(files: &[(String, &Path, MatFile)]) -> Result<Points, String> {
    let all = files.iter().map(|f| f.0.as_str()).collect::<Vec<_>>().join(", ");
    let mut got: Vec<(Part, usize)> = Vec::new();
    for (k, (name, path, m)) in files.iter().enumerate() {
        let p = part(path, m).ok_or_else(|| {
            format!(
                "{name}: not a part of a split library (its name or a variable should end in _RightStance_HAlpha, \
                 _LeftStance_HAlpha, _ct or _Velocity); to combine single gaits, import each and use mtc gait merge"
            )
        })?;
        if let Some((_, j)) = got.iter().find(|(q, _)| *q == p) {
            return Err(format!("{name}: gives {} again (so does {})", suffix(p), files[*j].0));
        }
        got.push((p, k));
    }
    let find = |p: Part| got.iter().find(|(q, _)| *q == p).map(|(_, k)| *k);
    for need in [Part::Ct, Part::Velocity] {
        if find(need).is_none() {
            return Err(format!("{all}: no file gives {} (a split library needs ..._{}.mat)", suffix(need), suffix(need)));
        }
    }
    if find(Part::Right).is_none() && find(Part::Left).is_none() {
        return Err(format!("{all}: no file gives RightStance_HAlpha or LeftStance_HAlpha"));
    }
    let arr = |p: Part| -> Result<Option<Arr>, String> {
        let Some(k) = find(p) else { return Ok(None) };
        let (name, _, m) = &files[k];
        let s = suffix(p);
        let var = m.vars.iter().find(|(n, _)| ends(n, s)).or(if m.vars.len() == 1 { m.vars.first() } else { None }).ok_or_else(|| {
            let vs = m.vars.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ");
            format!("{name}: no variable ending in {s} and not exactly one variable (variables: {vs})")
        })?;
        let node = m.var(&var.0).ok_or_else(|| format!("{name}: no variable {}", var.0))?;
        let mut a = Arr::of(&node).map_err(|e| format!("{name}: {e}"))?;
        a.path = format!("{name}: {}", a.path);
        Ok(Some(a))
    };
    let velocity = arr(Part::Velocity)?.ok_or("no Velocity")?;
    let ct = vec![arr(Part::Ct)?.ok_or("no ct")?];
    let (right, left) = (arr(Part::Right)?, arr(Part::Left)?);
    arrays_points(&Arrays { velocity, ct, right, left }, &all)
}
