//! The Caltech YAML gait library (`jpreher/cassie_controllers`, `gaits/20200927.yaml`).
//!
//! Layout: `domain` is a list (vd_x, outer) of lists (vd_y, inner) of
//! `{vd_x, vd_y, right: {aposition, pposition, ...}, left: {...}}`; the sides as in
//! [`super::caltech`]. Other keys (`apbase`, `avelocity`, `addq`, `af`, `au`, `x0`) are not
//! imported.
use super::caltech::{points, side, Point};
use super::Points;
use crate::gait::Stance;
use serde::Deserialize;

#[derive(Deserialize)]
struct File {
    domain: Vec<Vec<YamlPoint>>,
}

#[derive(Deserialize)]
struct YamlPoint {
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

/// Imports the YAML text. Errors name the YAML path (`domain[i][j].right.aposition`).
pub fn import(bytes: &[u8]) -> Result<Points, String> {
    let f: File = serde_yaml::from_slice(bytes).map_err(|e| format!("not a Caltech gait YAML: {e}"))?;
    let mut pts = Vec::new();
    for (i, row) in f.domain.iter().enumerate() {
        for (j, p) in row.iter().enumerate() {
            let at = format!("domain[{i}][{j}]");
            let s = |x: &Option<Side>, st: Stance, name: &str| match x {
                Some(x) => side(&format!("{at}.{name}"), &x.aposition, &x.pposition, st),
                None => Ok(None),
            };
            let (right, left) = (s(&p.right, Stance::Right, "right")?, s(&p.left, Stance::Left, "left")?);
            pts.push(Point { at, v: [p.vd_x, p.vd_y], right, left });
        }
    }
    points(pts, "domain")
}
