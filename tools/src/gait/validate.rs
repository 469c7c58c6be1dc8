//! Loading and checking `mtc-gait/1` files. Errors name the file and the field path, e.g.
//! `trajectories/x.json: gaits[3].right.coefficients[2]: expected 6 values, found 5`.
//!
//! Checks: the format tag; grid axes non-empty, finite and strictly increasing, with distinct
//! names; `gaits.len()` = product of the axis lengths; per gait: `velocity` has one entry per
//! axis and equals its grid point, `step_time > 0` and equals `phase.tf - phase.t0`, degree
//! at most [`MAX_DEGREE`]; per domain: the stance leg, one coefficient row per output and
//! `degree + 1` values per row, same outputs in both domains, `fit_residual` one per output;
//! samples: times strictly increasing, one q and dq row per time, rows of equal length; the
//! orbit: equal lengths, strictly increasing times; no NaN or infinity anywhere.
use super::{Domain, GaitLibrary, NominalOrbit, Samples, Stance, FORMAT};
use crate::bezier::MAX_DEGREE;
use crate::error::{Error, Result};
use std::path::Path;

/// Reads, parses and validates a library file.
pub fn load(path: &Path) -> Result<GaitLibrary> {
    let file = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| Error::bad(format!("{file}: cannot read: {e}")))?;
    if text.trim().is_empty() {
        return Err(Error::bad(format!("{file}: empty file")));
    }
    let v: serde_json::Value = parse_json(&text).map_err(|e| Error::bad(format!("{file}: {e}")))?;
    match v.get("format").and_then(|f| f.as_str()) {
        Some(FORMAT) => {}
        Some(other) => return Err(Error::bad(format!("{file}: format: expected {FORMAT:?}, found {other:?}"))),
        None => return Err(Error::bad(format!("{file}: format: missing (expected {FORMAT:?})"))),
    }
    let lib: GaitLibrary = from_value_with_path(v).map_err(|e| Error::bad(format!("{file}: {e}")))?;
    validate(&lib).map_err(|e| Error::bad(format!("{file}: {e}")))?;
    Ok(lib)
}

/// Parses JSON text; a NaN or Infinity literal (not JSON, but written by some tools) is
/// reported as a non-finite number at its line and column.
pub fn parse_json(text: &str) -> std::result::Result<serde_json::Value, String> {
    serde_json::from_str(text).map_err(|e| {
        let (l, c) = (e.line(), e.column());
        let rest = text.lines().nth(l.saturating_sub(1)).and_then(|line| line.get(c.saturating_sub(1)..)).unwrap_or("");
        let rest = rest.trim_start_matches('-');
        if ["NaN", "Infinity", "inf", "nan"].iter().any(|t| rest.starts_with(t)) {
            format!("line {l} column {c}: {} is not a finite number", &rest[..rest.find([',', ']', '}', ' ']).unwrap_or(rest.len())])
        } else {
            format!("not JSON: {e}")
        }
    })
}

/// Deserializes a JSON value, naming the field path of a missing or mistyped field
/// (`gaits[2].right: missing field `stance``).
pub fn from_value_with_path<T: serde::de::DeserializeOwned>(v: serde_json::Value) -> std::result::Result<T, String> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let p = e.path().to_string();
        let inner = e.into_inner().to_string();
        if p == "." { inner } else { format!("{p}: {inner}") }
    })
}

fn finite(path: &str, xs: &[f64]) -> std::result::Result<(), String> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(k) => Err(format!("{path}[{k}]: {} is not finite", xs[k])),
        None => Ok(()),
    }
}

fn increasing(path: &str, xs: &[f64]) -> std::result::Result<(), String> {
    finite(path, xs)?;
    match xs.windows(2).position(|w| w[1] <= w[0]) {
        Some(k) => Err(format!("{path}[{}]: {} is not greater than the previous {} (must increase strictly)", k + 1, xs[k + 1], xs[k])),
        None => Ok(()),
    }
}

/// Checks a library; the error is `field.path: problem`.
pub fn validate(lib: &GaitLibrary) -> std::result::Result<(), String> {
    if lib.format != FORMAT {
        return Err(format!("format: expected {FORMAT:?}, found {:?}", lib.format));
    }
    for (i, a) in lib.grid.axes.iter().enumerate() {
        let p = format!("grid.axes[{i}].values");
        if a.values.is_empty() {
            return Err(format!("{p}: empty"));
        }
        increasing(&p, &a.values)?;
        if lib.grid.axes[..i].iter().any(|b| b.name == a.name) {
            return Err(format!("grid.axes[{i}].name: {:?} appears twice", a.name));
        }
    }
    if lib.grid.axes.len() > 2 {
        return Err(format!("grid.axes: {} axes, at most 2 (vx, vy)", lib.grid.axes.len()));
    }
    let n = lib.grid_len();
    if lib.gaits.len() != n {
        return Err(format!("gaits: expected {n} gaits (the grid's points), found {}", lib.gaits.len()));
    }
    let first = lib.gaits.first().map(|g| &g.right.outputs);
    for (k, g) in lib.gaits.iter().enumerate() {
        let p = format!("gaits[{k}]");
        if g.velocity.len() != lib.grid.axes.len() {
            return Err(format!("{p}.velocity: expected {} values (one per grid axis), found {}", lib.grid.axes.len(), g.velocity.len()));
        }
        finite(&format!("{p}.velocity"), &g.velocity)?;
        // row-major, last axis fastest
        let mut rem = k;
        for (ai, a) in lib.grid.axes.iter().enumerate().rev() {
            let want = a.values[rem % a.values.len()];
            rem /= a.values.len();
            if (g.velocity[ai] - want).abs() > 1e-9 {
                return Err(format!("{p}.velocity[{ai}]: {} but the grid point is {want} (gaits are row-major, last axis fastest)", g.velocity[ai]));
            }
        }
        if !(g.step_time.is_finite() && g.step_time > 0.0) {
            return Err(format!("{p}.step_time: {} (must be > 0)", g.step_time));
        }
        finite(&format!("{p}.phase"), &[g.phase.t0, g.phase.tf])?;
        if g.phase.variable != "time" {
            return Err(format!("{p}.phase.variable: expected \"time\", found {:?}", g.phase.variable));
        }
        if ((g.phase.tf - g.phase.t0) - g.step_time).abs() > 1e-9 * g.step_time.max(1.0) {
            return Err(format!("{p}.phase: tf - t0 = {} differs from step_time {}", g.phase.tf - g.phase.t0, g.step_time));
        }
        if g.bezier_degree > MAX_DEGREE {
            return Err(format!("{p}.bezier_degree: {} (at most {MAX_DEGREE})", g.bezier_degree));
        }
        if let Some(w) = g.step_width {
            finite(&format!("{p}.step_width"), &[w])?;
        }
        for (d, name, stance) in [(&g.right, "right", Stance::Right), (&g.left, "left", Stance::Left)] {
            domain(&format!("{p}.{name}"), d, stance, g.bezier_degree)?;
            if let Some(ph) = &d.phase {
                finite(&format!("{p}.{name}.phase"), &[ph.t0, ph.tf])?;
                if ((ph.tf - ph.t0) - g.step_time).abs() > 1e-9 * g.step_time.max(1.0) {
                    return Err(format!("{p}.{name}.phase: tf - t0 = {} differs from step_time {}", ph.tf - ph.t0, g.step_time));
                }
            }
        }
        if g.left.outputs != g.right.outputs {
            return Err(format!("{p}.left.outputs: differ from {p}.right.outputs"));
        }
        if Some(&g.right.outputs) != first {
            return Err(format!("{p}.right.outputs: differ from gaits[0].right.outputs"));
        }
        if let Some(o) = &g.orbit {
            orbit(&format!("{p}.orbit"), o)?;
        }
    }
    Ok(())
}

fn domain(p: &str, d: &Domain, stance: Stance, degree: usize) -> std::result::Result<(), String> {
    if d.stance != stance {
        let n = |s: Stance| if s == Stance::Right { "right" } else { "left" };
        return Err(format!("{p}.stance: expected {}, found {}", n(stance), n(d.stance)));
    }
    if d.outputs.is_empty() {
        return Err(format!("{p}.outputs: empty"));
    }
    if d.coefficients.len() != d.outputs.len() {
        return Err(format!("{p}.coefficients: expected {} rows (one per output), found {}", d.outputs.len(), d.coefficients.len()));
    }
    for (i, row) in d.coefficients.iter().enumerate() {
        let rp = format!("{p}.coefficients[{i}]");
        if row.len() != degree + 1 {
            return Err(format!("{rp}: expected {} values, found {}", degree + 1, row.len()));
        }
        finite(&rp, row)?;
    }
    if let Some(r) = &d.fit_residual {
        if r.len() != d.outputs.len() {
            return Err(format!("{p}.fit_residual: expected {} values, found {}", d.outputs.len(), r.len()));
        }
        finite(&format!("{p}.fit_residual"), r)?;
    }
    if let Some(s) = &d.samples {
        samples(&format!("{p}.samples"), s)?;
    }
    Ok(())
}

fn samples(p: &str, s: &Samples) -> std::result::Result<(), String> {
    increasing(&format!("{p}.t"), &s.t)?;
    for (name, rows) in [("q", &s.q), ("dq", &s.dq)] {
        if rows.len() != s.t.len() {
            return Err(format!("{p}.{name}: expected {} rows (one per time), found {}", s.t.len(), rows.len()));
        }
        let w = if s.coordinates.is_empty() { rows.first().map_or(0, |r| r.len()) } else { s.coordinates.len() };
        for (i, r) in rows.iter().enumerate() {
            if r.len() != w {
                return Err(format!("{p}.{name}[{i}]: expected {w} values, found {}", r.len()));
            }
            finite(&format!("{p}.{name}[{i}]"), r)?;
        }
    }
    Ok(())
}

fn orbit(p: &str, o: &NominalOrbit) -> std::result::Result<(), String> {
    finite(&format!("{p}.mass"), &[o.mass, o.g])?;
    increasing(&format!("{p}.t"), &o.t)?;
    let n = o.t.len();
    let mut series = vec![("r_c", &o.r_c), ("theta_c", &o.theta_c), ("L", &o.l)];
    if let Some(t) = &o.tau {
        series.push(("tau", t));
    }
    for (name, v) in series {
        if v.len() != n {
            return Err(format!("{p}.{name}: expected {n} values (one per time), found {}", v.len()));
        }
        finite(&format!("{p}.{name}"), v)?;
    }
    let i = &o.impact;
    for (name, s) in [("minus", &i.minus), ("plus", &i.plus)] {
        finite(&format!("{p}.impact.{name}"), &[s.theta_c, s.l, s.r_c, s.rdot_c, s.thetadot_c])?;
    }
    finite(&format!("{p}.impact.p_st_sw"), &i.p_st_sw)
}
