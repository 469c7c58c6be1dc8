//! What the Caltech gait libraries share (`jpreher/cassie_controllers`; YAML in
//! [`super::caltech_yaml`], MAT in [`super::caltech_mat`]): one point per commanded velocity
//! `(vd_x, vd_y)` with a right and a left stance side. Per side: `aposition` = 9 outputs x (M+1)
//! coefficients, column-major (63 = 9 x 7, degree 6); `pposition` a phase range, `[t0, tf]` in
//! the 2020 YAML (flipped relative to FROST's `[tf, t0]`; either order is accepted).
//!
//! A side may be missing; it is then the other side at the mirrored velocity `(vx, -vy)`,
//! relabeled (the lateral velocity mirrors with the legs). The left stance of the 2020 file runs
//! over `[0.4, 0.8]` after the right over `[0, 0.4]`: it keeps its own range in
//! [`Domain::phase`].
//!
//! Output names (the source's stance/swing-relative outputs, in order): [`OUTPUTS`].
use super::{gait, phase_from_range, rows_col_major, source_domain, Points};
use crate::gait::relabel::relabel;
use crate::gait::{Domain, Phase, Stance};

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

/// One stance side as read: its domain and phase range.
pub type SideData = Option<(Domain, Phase)>;

/// One library point: where it is in the source (for messages), `[vd_x, vd_y]`, right, left.
pub struct Point {
    /// Source path of the point, e.g. `domain[3][2]` or `nested_lib{4,3}`.
    pub at: String,
    /// `[vd_x, vd_y]` (m/s).
    pub v: [f64; 2],
    /// Right stance side, when given.
    pub right: SideData,
    /// Left stance side, when given.
    pub left: SideData,
}

/// A side from its `aposition` coefficients and `pposition` phase range; `path` names the side
/// in messages (`domain[0][0].right`).
pub fn side(path: &str, aposition: &[f64], pposition: &[f64], stance: Stance) -> Result<SideData, String> {
    if let Some(k) = aposition.iter().position(|x| !x.is_finite()) {
        return Err(format!("{path}.aposition[{k}]: {} is not finite", aposition[k]));
    }
    let coefficients = rows_col_major(aposition, OUTPUTS.len()).map_err(|e| format!("{path}.aposition: {e}"))?;
    let phase = phase_from_range(pposition).map_err(|e| format!("{path}.pposition: {e}"))?;
    Ok(Some((source_domain(stance, &OUTPUTS, coefficients), phase)))
}

/// Gaits from the points: checks each point's sides agree in degree and step time, makes a
/// missing side by relabeling the mirrored point's other side. `origin` names the whole
/// (`domain`, `nested_lib`) in grid errors.
pub fn points(pts: Vec<Point>, origin: &str) -> Result<Points, String> {
    if pts.is_empty() {
        return Err(format!("{origin}: no gaits"));
    }
    for p in &pts {
        let at = &p.at;
        if !p.v[0].is_finite() || !p.v[1].is_finite() {
            return Err(format!("{at}: vd_x/vd_y not finite"));
        }
        if p.right.is_none() && p.left.is_none() {
            return Err(format!("{at}: neither right nor left given"));
        }
        if let (Some((rd, rp)), Some((ld, lp))) = (&p.right, &p.left) {
            if rd.coefficients[0].len() != ld.coefficients[0].len() {
                return Err(format!("{at}: right and left have different Bezier degrees"));
            }
            if ((rp.tf - rp.t0) - (lp.tf - lp.t0)).abs() > 1e-9 {
                return Err(format!("{at}: right and left have different step times"));
            }
        }
    }
    let names = ["vx".to_string(), "vy".to_string()];
    super::grid::check_points(&names, &pts.iter().map(|p| p.v.to_vec()).collect::<Vec<_>>()).map_err(|e| format!("{origin}: {e}"))?;
    let mirror = |v: [f64; 2], right: bool| -> Option<Domain> {
        pts.iter()
            .find(|p| (p.v[0] - v[0]).abs() < 1e-9 && (p.v[1] + v[1]).abs() < 1e-9)
            .and_then(|p| if right { p.right.as_ref() } else { p.left.as_ref() })
            .map(|x| x.0.clone())
    };
    let mut gaits = Vec::with_capacity(pts.len());
    for Point { at, v, right: r, left: l } in &pts {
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
    Ok(Points::new(&["vx", "vy"], gaits, origin))
}
