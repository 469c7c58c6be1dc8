//! Raw FROST optimization results (UMich `GaitLibrary_v1.mat`).
//!
//! Layout: `GaitLibrary` is a cell of structs `{opt, velocity}`; `velocity = [vx; vy]`.
//! `opt.tspan`, `opt.states`, `opt.params` are cells with one entry per phase, in the order
//! RightStance, LeftImpact, LeftStance, RightImpact (4 phases; a 2-phase file RightStance,
//! LeftImpact gives right stance only and left is made by relabeling). Per stance phase:
//! `params.atime` = 10 joint outputs x (M+1) Bezier coefficients, column-major;
//! `params.ptime` = `[tf; t0]` (flipped `[t0; tf]` is accepted); `tspan` 1xN sample times;
//! `states.x`, `states.dx` 22xN (one column per time) become [`Samples`].
//!
//! The phase comes from `ptime`; `tspan` only gives the samples. The two may differ slightly
//! (single solutions with tf 0.40010 in `ptime` and 0.40000 at the end of `tspan`); more than
//! 1% of the step is refused. [`solution`] reads one solution from its `params`, `tspan`,
//! `states` (also for [`super::frost_solution_mat`], where they are loose variables).
//!
//! Output names (the rows of `atime`, the source's joint outputs, left leg then right):
//! [`OUTPUTS`].
use super::{complete_pair, phase_from_range, rows_col_major, source_domain, Points};
use crate::gait::{Domain, Gait, Samples, Stance};
use crate::mat5::{MatFile, Node};

/// The 10 joint outputs of `atime`, in row order.
pub const OUTPUTS: [&str; 10] = [
    "left_hip_abduction",
    "left_hip_rotation",
    "left_hip_flexion",
    "left_knee",
    "left_toe",
    "right_hip_abduction",
    "right_hip_rotation",
    "right_hip_flexion",
    "right_knee",
    "right_toe",
];

/// Imports the MAT-file's `GaitLibrary`. Errors name the MATLAB path of the bad field.
pub fn import(m: &MatFile) -> Result<Points, String> {
    let lib = m.var("GaitLibrary").ok_or("no variable GaitLibrary")?;
    if lib.is_empty() {
        return Err("GaitLibrary: empty".into());
    }
    let mut gaits = Vec::with_capacity(lib.len());
    for k in 0..lib.len() {
        gaits.push(gait(&lib.cell(k)?)?);
    }
    Ok(Points::new(&["vx", "vy"], gaits, "GaitLibrary"))
}

fn gait(e: &Node) -> Result<Gait, String> {
    let velocity = e.field("velocity")?.vector(2)?.to_vec();
    let opt = e.field("opt")?;
    solution(&opt.field("params")?, &opt.field("tspan")?, &opt.field("states")?, velocity)
}

/// One FROST solution: `params`, `tspan`, `states` cells of 4 phases (or 2: right stance only),
/// at `velocity` (the gait's coordinates).
pub fn solution(params: &Node, tspan: &Node, states: &Node, velocity: Vec<f64>) -> Result<Gait, String> {
    let nph = params.len();
    if nph != 2 && nph != 4 {
        return Err(format!("{}: expected 4 phases (or 2), found {nph}", params.path));
    }
    let stance_phase = |k: usize, stance: Stance| -> Result<(Domain, crate::gait::Phase), String> {
        let p = params.cell(k)?;
        let atime = p.field("atime")?;
        let (_, a) = atime.numbers()?;
        let coefficients = rows_col_major(a, OUTPUTS.len()).map_err(|e| format!("{}: {e}", atime.path))?;
        let pt = p.field("ptime")?;
        let phase = phase_from_range(pt.vector(2)?).map_err(|e| format!("{}: {e}", pt.path))?;
        let ts = tspan.cell(k)?;
        let samples = samples(&ts, &states.cell(k)?)?;
        let (first, last) = (samples.t.first().copied().unwrap_or(phase.t0), samples.t.last().copied().unwrap_or(phase.tf));
        let step = phase.tf - phase.t0;
        if (first - phase.t0).abs() > 0.01 * step || (last - phase.tf).abs() > 0.01 * step {
            return Err(format!(
                "{}: {first}..{last} differs from {}'s range {}..{} by more than 1% of the step",
                ts.path, pt.path, phase.t0, phase.tf
            ));
        }
        let mut d = source_domain(stance, &OUTPUTS, coefficients);
        d.samples = Some(samples);
        Ok((d, phase))
    };
    let (right, phase) = stance_phase(0, Stance::Right)?;
    let left = if nph == 4 { Some(stance_phase(2, Stance::Left)?) } else { None };
    if let Some((l, lp)) = &left {
        if l.coefficients[0].len() != right.coefficients[0].len() {
            return Err(format!("{}: left and right stance have different Bezier degrees", params.path));
        }
        if ((lp.tf - lp.t0) - (phase.tf - phase.t0)).abs() > 1e-9 {
            return Err(format!("{}: left and right stance have different step times", params.path));
        }
    }
    let left = left.map(|(mut l, lp)| {
        l.phase = (lp != phase).then_some(lp);
        l
    });
    let (right, left) = complete_pair(Some(right), left)?;
    Ok(super::gait(velocity, phase, right, left))
}

/// `tspan` 1xN and `states.x`, `states.dx` nxN to samples (one row per time).
fn samples(tspan: &Node, states: &Node) -> Result<Samples, String> {
    let (_, t) = tspan.numbers()?;
    let rows = |name: &str| -> Result<Vec<Vec<f64>>, String> {
        let x = states.field(name)?;
        let (dims, d) = x.numbers()?;
        if dims.len() != 2 || dims[1] != t.len() {
            return Err(format!("{}: expected {} columns (one per tspan sample), found dims {dims:?}", x.path, t.len()));
        }
        let n = dims[0];
        Ok((0..t.len()).map(|c| d[c * n..(c + 1) * n].to_vec()).collect())
    };
    Ok(Samples { coordinates: vec![], t: t.to_vec(), q: rows("x")?, dq: rows("dx")? })
}
