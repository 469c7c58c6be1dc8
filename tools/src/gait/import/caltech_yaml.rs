//! The Caltech YAML gait library (`jpreher/cassie_controllers`, `gaits/20200927.yaml`).
//!
//! Layout: `domain` is a list (vd_x, outer) of lists (vd_y, inner) of
//! `{vd_x, vd_y, right: {...}, left: {...}}`. Per side: `aposition` = 9 outputs x (M+1)
//! coefficients, column-major (63 = 9 x 7, degree 6); `pposition` = `[t0, tf]` (flipped
//! relative to FROST's `[tf, t0]`; either order is accepted). A side may be missing; it is
//! then made by relabeling. Other keys (`apbase`, `avelocity`, `addq`, `af`, `au`, `x0`) are
//! not imported. The left stance of this file runs over `pposition = [0.4, 0.8]` after the right
//! over `[0, 0.4]`: it keeps its own range in [`Domain::phase`]. Its left stance at `(vx, vy)`
//! is the relabeled right stance at `(vx, -vy)` (the lateral velocity mirrors too).
//!
//! Output names (the source's stance/swing-relative outputs, in order): [`OUTPUTS`].
use super::{gait, grid_gaits, library, phase_from_range, rows_col_major, source_domain};
use crate::gait::relabel::relabel;
use crate::gait::{Domain, GaitLibrary, Phase, Stance};
use serde::Deserialize;

/// The 9 outputs of `aposition`, in row order.
pub const OUTPUTS: [&str; 9] = [
    "base_roll",
    "base_pitch",
    "stance_hip_yaw",
    "stance_leg_length",
    "swing_leg_length",
    "swing_leg_pitch",
    "swing_hip_roll",
    "swing_hip_yaw",
    "swing_foot_heel_minus_toe",
];

#[derive(Deserialize)]
struct File {
    domain: Vec<Vec<Point>>,
}

#[derive(Deserialize)]
struct Point {
    vd_x: f64,
    vd_y: f64,
    #[serde(default)]
    right: Option<Side>,
    #[serde(default)]
    left: Option<Side>,
}

#[derive(Deserialize)]
struct Side {
    aposition: Vec<f64>,
    pposition: Vec<f64>,
}

type SideData = Option<(Domain, Phase)>;

fn side(at: &str, s: &Option<Side>, stance: Stance, name: &str) -> Result<SideData, String> {
    let Some(s) = s else { return Ok(None) };
    let path = format!("{at}.{name}");
    if let Some(k) = s.aposition.iter().position(|x| !x.is_finite()) {
        return Err(format!("{path}.aposition[{k}]: {} is not finite", s.aposition[k]));
    }
    let coefficients = rows_col_major(&s.aposition, OUTPUTS.len()).map_err(|e| format!("{path}.aposition: {e}"))?;
    let phase = phase_from_range(&s.pposition).map_err(|e| format!("{path}.pposition: {e}"))?;
    Ok(Some((source_domain(stance, &OUTPUTS, coefficients), phase)))
}

/// Imports the YAML text. Errors name the YAML path (`domain[i][j].right.aposition`).
/// A missing side at `(vx, vy)` is the other side at the mirrored point `(vx, -vy)`, relabeled.
pub fn import(bytes: &[u8]) -> Result<GaitLibrary, String> {
    let f: File = serde_yaml::from_slice(bytes).map_err(|e| format!("not a Caltech gait YAML: {e}"))?;
    let mut pts: Vec<(String, [f64; 2], SideData, SideData)> = Vec::new();
    for (i, row) in f.domain.iter().enumerate() {
        for (j, p) in row.iter().enumerate() {
            let at = format!("domain[{i}][{j}]");
            if !p.vd_x.is_finite() || !p.vd_y.is_finite() {
                return Err(format!("{at}: vd_x/vd_y not finite"));
            }
            let r = side(&at, &p.right, Stance::Right, "right")?;
            let l = side(&at, &p.left, Stance::Left, "left")?;
            if r.is_none() && l.is_none() {
                return Err(format!("{at}: neither right nor left given"));
            }
            if let (Some((rd, rp)), Some((ld, lp))) = (&r, &l) {
                if rd.coefficients[0].len() != ld.coefficients[0].len() {
                    return Err(format!("{at}: right and left have different Bezier degrees"));
                }
                if ((rp.tf - rp.t0) - (lp.tf - lp.t0)).abs() > 1e-9 {
                    return Err(format!("{at}: right and left have different step times"));
                }
            }
            pts.push((at, [p.vd_x, p.vd_y], r, l));
        }
    }
    if pts.is_empty() {
        return Err("domain: no gaits".into());
    }
    let mirror = |v: [f64; 2], right: bool| -> Option<Domain> {
        pts.iter()
            .find(|p| (p.1[0] - v[0]).abs() < 1e-9 && (p.1[1] + v[1]).abs() < 1e-9)
            .and_then(|p| if right { p.2.as_ref() } else { p.3.as_ref() })
            .map(|x| x.0.clone())
    };
    let mut gaits = Vec::with_capacity(pts.len());
    for (at, v, r, l) in &pts {
        let Some(phase) = r.as_ref().or(l.as_ref()).map(|x| x.1.clone()) else {
            return Err(format!("{at}: neither right nor left given"));
        };
        let relabeled = |have: &SideData, from_right: bool| -> Result<Domain, String> {
            match have {
                Some((d, p)) => {
                    let mut d = d.clone();
                    d.phase = (*p != phase).then(|| p.clone());
                    Ok(d)
                }
                None => {
                    let src = mirror(*v, from_right).ok_or(format!(
                        "{at}: {} side missing and no {} side at the mirrored velocity ({}, {}) to relabel",
                        if from_right { "left" } else { "right" },
                        if from_right { "right" } else { "left" },
                        v[0],
                        -v[1]
                    ))?;
                    relabel(&src).map_err(|e| format!("{at}: {e}"))
                }
            }
        };
        let right = relabeled(r, false)?;
        let left = relabeled(l, true)?;
        gaits.push(gait(v.to_vec(), phase, right, left));
    }
    let (grid, gaits) = grid_gaits(gaits).map_err(|e| format!("domain: {e}"))?;
    Ok(library(grid, gaits))
}
