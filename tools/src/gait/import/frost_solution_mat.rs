//! A single FROST solution saved as loose variables (`frost-solution-mat`): `params`,
//! `states`, `tspan` (and `inputs`, not read) at the top level of the MAT-file, not inside a
//! `GaitLibrary` cell; cells with one entry per phase, as in [`super::frost_mat`]: two phases
//! (stance, impact: right stance only, left relabeled) or four; 22 states.
//!
//! The file does not carry its speed. It is `--velocity VX[,VY]`, else read from a file name
//! ending in `NNdms` (decimetres per second: `00dms.mat` = 0 m/s, `05dms.mat` = 0.5 m/s,
//! `12dms.mat` = 1.2 m/s), else the import is refused. `ptime`'s tf (e.g. 0.40010) may differ
//! slightly from the end of `tspan` (0.40000); the phase is `ptime`'s.
use super::frost_mat::solution;
use super::Points;
use crate::mat5::MatFile;

/// Imports the solution at `velocity` (`[vx]` or `[vx, vy]`, m/s).
pub fn import(m: &MatFile, velocity: &[f64]) -> Result<Points, String> {
    let var = |n: &str| m.var(n).ok_or_else(|| format!("no variable {n} (a single FROST solution has params, states, tspan)"));
    let g = solution(&var("params")?, &var("tspan")?, &var("states")?, velocity.to_vec())?;
    let names: &[&str] = if velocity.len() == 1 { &["vx"] } else { &["vx", "vy"] };
    Ok(Points::new(names, vec![g], "params"))
}

/// The speed a file name states: `..NNdms` = NN decimetres per second, as `[vx]` (m/s).
pub fn velocity_from_name(stem: &str) -> Option<Vec<f64>> {
    let s = stem.to_ascii_lowercase();
    let head = s.strip_suffix("dms")?;
    let digits: String = head.chars().rev().take_while(|c| c.is_ascii_digit()).collect::<Vec<_>>().into_iter().rev().collect();
    if digits.is_empty() {
        return None;
    }
    let dm: f64 = digits.parse().ok()?;
    Some(vec![dm / 10.0])
}
