//! Output-space FROST libraries (UMich `GaitLibrary_output_v1.mat`).
//!
//! Layout: `GaitLibrary_output.RightStance.HAlpha` and `.LeftStance.HAlpha`, each
//! `G x n_out x (M+1)` (gait x output x coefficient, MATLAB column-major); `Velocity` 2xG
//! (`[vx; vy]` per gait); `ct` 1xG = 1 / step time. Phase: `tau = t * ct`, t0 = 0, tf = 1/ct.
//! Either stance may be missing; it is then made by relabeling.
//!
//! Output names (rows per leg, left leg then right): [`OUTPUTS`].
use super::{complete_pair, gait, grid_gaits, library, source_domain};
use crate::gait::{Domain, GaitLibrary, Phase, Stance};
use crate::mat5::MatFile;

/// The 10 outputs of `HAlpha`, in order.
pub const OUTPUTS: [&str; 10] = [
    "left_abduction",
    "left_rotation",
    "left_leg_angle",
    "left_leg_length",
    "left_toe",
    "right_abduction",
    "right_rotation",
    "right_leg_angle",
    "right_leg_length",
    "right_toe",
];

/// Imports `GaitLibrary_output`. Errors name the MATLAB path of the bad field.
pub fn import(m: &MatFile) -> Result<GaitLibrary, String> {
    let lib = m.var("GaitLibrary_output").ok_or("no variable GaitLibrary_output")?;
    let vel = lib.field("Velocity")?;
    let (vdims, v) = vel.numbers()?;
    if vdims.len() != 2 || vdims[0] != 2 || vdims[1] == 0 {
        return Err(format!("{}: expected 2xG (vx; vy per gait), found dims {vdims:?}", vel.path));
    }
    let g = vdims[1];
    let ct = lib.field("ct")?;
    let ct = ct.vector(g).map_err(|e| format!("{e} (one per gait)"))?.to_vec();
    if let Some(k) = ct.iter().position(|c| *c <= 0.0) {
        return Err(format!("GaitLibrary_output.ct: element {} is {} (1/step time must be > 0)", k + 1, ct[k]));
    }
    type Side<'a> = Option<(String, Vec<usize>, &'a [f64])>;
    let side = |name: &str| -> Result<Side, String> {
        let has = matches!(lib.v, crate::mat5::Value::Struct { fields, .. } if fields.iter().any(|f| f == name));
        if !has {
            return Ok(None);
        }
        let h = lib.field(name)?.field("HAlpha")?;
        let (dims, data) = h.numbers()?;
        if dims.len() != 3 || dims[0] != g || dims[1] != OUTPUTS.len() || dims[2] < 1 {
            return Err(format!("{}: expected {g}x{}x(M+1) (gait x output x coefficient), found dims {dims:?}", h.path, OUTPUTS.len()));
        }
        Ok(Some((h.path.clone(), dims.to_vec(), data)))
    };
    let (rs, ls) = (side("RightStance")?, side("LeftStance")?);
    if let (Some((_, a, _)), Some((lp, b, _))) = (&rs, &ls) {
        if a != b {
            return Err(format!("{lp}: dims {b:?} differ from RightStance's {a:?}"));
        }
    }
    let domain = |s: &Side, stance: Stance, k: usize| -> Option<Domain> {
        s.as_ref().map(|(_, dims, data)| {
            let (gn, no, nc) = (dims[0], dims[1], dims[2]);
            let coefficients = (0..no).map(|i| (0..nc).map(|j| data[k + gn * (i + no * j)]).collect()).collect();
            source_domain(stance, &OUTPUTS, coefficients)
        })
    };
    let mut gaits = Vec::with_capacity(g);
    for k in 0..g {
        let (right, left) = complete_pair(domain(&rs, Stance::Right, k), domain(&ls, Stance::Left, k))
            .map_err(|e| format!("GaitLibrary_output: {e}"))?;
        let step = 1.0 / ct[k];
        gaits.push(gait(vec![v[2 * k], v[2 * k + 1]], Phase { variable: "time".into(), t0: 0.0, tf: step }, right, left));
    }
    let (grid, gaits) = grid_gaits(gaits)?;
    Ok(library(grid, gaits))
}
