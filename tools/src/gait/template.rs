//! Template gaits: designed virtual-constraint outputs (eq. h) plus the periodic reduced-order
//! orbit (eq. newALIP, eq. LAplus), without any optimization.
//!
//! Outputs of the right-stance domain ([`PAPER_OUTPUTS`], Bezier over phase `s = t / T`):
//! - `torso_pitch` (rad, absolute, positive leaning forward = rotation about +y, y to the left):
//!   0, or a forward lean of a quarter of the slope on inclines;
//! - `torso_roll`, `stance_hip_yaw`, `swing_hip_yaw` (rad): 0;
//! - `r_c` (m): the pendulum length of the orbit, designed so that the CoM moves along the line
//!   `z_c = H + k x_c` over the stance foot (k = slope of the step, H the CoM height);
//! - `p_st_sw_x`, `p_st_sw_z` (m, heading frame, from the stance contact to the swing contact):
//!   from the previous footstep `(-P^x, -P^z)` to the next `(P^x, P^z)` with zero horizontal
//!   velocity at both ends, a clearance bump scaled until the foot (a segment of ± half its
//!   length, parallel to the ground) clears the terrain and its stair edges, and a small downward
//!   velocity at touchdown;
//! - `p_st_sw_y` (m): the step width W (left foot to the left of the right stance foot);
//! - `swing_toe_pitch` (rad, absolute, same sign as torso pitch): follows the slope (`-angle` on
//!   an incline, the toe up the slope), 0 on flat ground and stairs.
//!
//! The left-stance domain is the mirror image: each output times the model's σ (torso roll and `p_st_sw_y` negated).
use super::format::*;
use super::orbit::{self, OrbitSpec};
use super::terrain;
use crate::bezier;
use crate::error::{Error, Result};

/// Total mass of Cassie (kg): the sum of the 23 link masses in `cassie_v2.sdf` of the PyPI
/// package example-robot-data 6.0.0 (robots/cassie_description; pelvis 10.33 kg, each leg 11.305 kg).
/// `tests/python/test_template_gaits.py` recomputes it from the SDF.
pub const CASSIE_MASS: f64 = 32.94;

/// Standard gravity (m/s²).
pub const G: f64 = 9.81;

/// Half the distance between the hip-roll joints in `cassie_v2.sdf` (y = ±0.135 m): the default step width is twice it.
pub const DEFAULT_STEP_WIDTH: f64 = 0.27;

/// Design parameters of a template library.
#[derive(Debug, Clone)]
pub struct TemplateSpec {
    /// Terrain.
    pub terrain: Terrain,
    /// Forward speeds (m/s), one gait each; more than one makes a 1-D `vx` grid (strictly increasing).
    pub speeds: Vec<f64>,
    /// Step time T (s).
    pub step_time: f64,
    /// Step width W (m).
    pub step_width: f64,
    /// Bezier degree M.
    pub degree: usize,
    /// Nominal CoM height H above the stance contact (m).
    pub com_height: f64,
    /// Swing-foot clearance at mid-step above the ground under it (m).
    pub clearance: f64,
    /// Clearance kept above stair edges (m).
    pub edge_margin: f64,
    /// Half the foot length used for clearance checks (m).
    pub foot_half_length: f64,
    /// Total mass (kg).
    pub mass: f64,
}

impl TemplateSpec {
    /// Defaults for a terrain: step time 0.4 s (0.5 s on stairs), speed 0.5 m/s on flat ground,
    /// 0.3 m/s on inclines, 0 marching, run / T on stairs.
    pub fn defaults(terrain: Terrain) -> TemplateSpec {
        let step_time = if matches!(terrain, Terrain::Stairs { .. }) { 0.5 } else { 0.4 };
        let speed = match terrain {
            Terrain::Flat | Terrain::Unknown => 0.5,
            Terrain::March => 0.0,
            Terrain::Incline { .. } => 0.3,
            Terrain::Stairs { run, .. } => run / step_time,
        };
        TemplateSpec {
            terrain,
            speeds: vec![speed],
            step_time,
            step_width: DEFAULT_STEP_WIDTH,
            degree: 5,
            com_height: 0.85,
            clearance: 0.10,
            edge_margin: 0.04,
            foot_half_length: 0.08,
            mass: CASSIE_MASS,
        }
    }
}

/// Checks the spec; errors name the option.
fn check(spec: &TemplateSpec) -> Result<()> {
    let t = spec.step_time;
    if !(t.is_finite() && (0.15..=1.5).contains(&t)) {
        return Err(Error::bad(format!("--step-time {t}: must be within 0.15..1.5 s")));
    }
    if spec.speeds.is_empty() || spec.speeds.iter().any(|v| !v.is_finite()) {
        return Err(Error::bad("--speed: give one or more finite speeds (m/s)"));
    }
    if spec.speeds.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::bad("--speed: a speed grid must be strictly increasing"));
    }
    for &v in &spec.speeds {
        if (v * t).abs() > 0.7 {
            return Err(Error::bad(format!("--speed {v}: step length {:.2} m exceeds 0.7 m at step time {t} s", v * t)));
        }
        match spec.terrain {
            Terrain::March if v != 0.0 => return Err(Error::bad(format!("--speed {v}: march is stepping in place, speed 0"))),
            Terrain::Stairs { run, .. } if ((v * t) - run).abs() > 1e-9 => {
                return Err(Error::bad(format!("--speed {v}: on stairs one step per tread: speed = run / step time = {}", run / t)))
            }
            _ => {}
        }
    }
    if !(spec.degree >= 4 && spec.degree <= bezier::MAX_DEGREE) {
        return Err(Error::bad(format!("--degree {}: must be within 4..={}", spec.degree, bezier::MAX_DEGREE)));
    }
    if !(spec.step_width.is_finite() && (0.0..=0.6).contains(&spec.step_width)) {
        return Err(Error::bad(format!("--step-width {}: must be within 0..0.6 m", spec.step_width)));
    }
    if !(spec.com_height.is_finite() && (0.5..=1.2).contains(&spec.com_height)) {
        return Err(Error::bad(format!("--com-height {}: must be within 0.5..1.2 m", spec.com_height)));
    }
    if !(spec.clearance.is_finite() && (0.0..=0.4).contains(&spec.clearance)) {
        return Err(Error::bad(format!("--clearance {}: must be within 0..0.4 m", spec.clearance)));
    }
    match spec.terrain {
        Terrain::Incline { deg } if deg.abs() > 30.0 => {
            Err(Error::bad(format!("--terrain incline:{deg}: template gaits go up to 30 degrees")))
        }
        Terrain::Stairs { rise, run } if !(rise.abs() <= 0.3 && (0.15..=0.6).contains(&run)) => {
            Err(Error::bad(format!("--terrain stairs:{rise}x{run}: template gaits need |rise| <= 0.3 m and run in 0.15..0.6 m")))
        }
        Terrain::Unknown => Err(Error::bad("--terrain: unknown terrain")),
        _ => Ok(()),
    }
}

/// Stance-to-swing contact vector at impact `[P^x, P^z]` (m) for speed `v`.
pub fn step_vector(terrain: &Terrain, v: f64, step_time: f64) -> [f64; 2] {
    match terrain {
        Terrain::Stairs { rise, run } => [*run, *rise],
        t => {
            let px = v * step_time;
            [px, terrain::ground_z(t, px)]
        }
    }
}

/// Clearance of the swing foot (m) at horizontal `x`, height `z` above the stance contact, and
/// what it must at least be there.
fn clearance_at(spec: &TemplateSpec, x: f64, z: f64, p: [f64; 2]) -> (f64, f64) {
    match spec.terrain {
        // The foot lies parallel to the slope: measure above the slope line.
        Terrain::Incline { deg } => (z - x * deg.to_radians().tan(), 0.0),
        Terrain::Stairs { run, .. } => {
            let h = spec.foot_half_length;
            let (lo, hi) = (x - h, x + h);
            let g = terrain::ground_z(&spec.terrain, lo).max(terrain::ground_z(&spec.terrain, hi));
            // Treads the foot starts and ends on: [-P - run/2, -P + run/2] and [P - run/2, P + run/2].
            let within = |c: f64| lo >= c - run / 2.0 - 1e-12 && hi <= c + run / 2.0 + 1e-12;
            let need = if within(-p[0]) || within(p[0]) { 0.0 } else { spec.edge_margin };
            (z - g, need)
        }
        _ => (z, 0.0),
    }
}

/// Swing foot x and z Bezier coefficients for step vector `p`, clearing the terrain.
fn swing_xz(spec: &TemplateSpec, p: [f64; 2]) -> Result<(Vec<f64>, Vec<f64>)> {
    let m = spec.degree;
    // σ_j: 0, 0, linear ..., 1, 1 (zero velocity at lift-off and touchdown).
    // On stairs the middle is steeper (the foot rises before it moves over the edges).
    let (j0, span) = if matches!(spec.terrain, Terrain::Stairs { .. }) { (1.5, m as f64 - 3.0) } else { (1.0, m as f64 - 2.0) };
    let sigma: Vec<f64> = (0..=m).map(|j| ((j as f64 - j0) / span).clamp(0.0, 1.0)).collect();
    let x: Vec<f64> = sigma.iter().map(|s| -p[0] + 2.0 * p[0] * s).collect();
    let base: Vec<f64> = sigma.iter().map(|s| -p[1] + 2.0 * p[1] * s).collect();
    // Bump: lift at j = 1, 1 inside, 0.3 at j = M-1 (downward velocity at touchdown), 0 at ends.
    // On stairs the lift is steeper (full weight at j = 1) to clear the stance tread's edge early.
    let lift = if matches!(spec.terrain, Terrain::Stairs { .. }) { 1.0 } else { 0.3 };
    let beta: Vec<f64> = (0..=m)
        .map(|j| {
            if j == 0 || j == m {
                0.0
            } else if j == 1 {
                lift
            } else if j == m - 1 {
                0.3
            } else {
                1.0
            }
        })
        .collect();
    let z_of = |h: f64| -> Vec<f64> { base.iter().zip(&beta).map(|(b, w)| b + h * w).collect() };
    let ok = |z: &[f64]| -> bool {
        let n = 400;
        (0..=n).all(|i| {
            let s = i as f64 / n as f64;
            let (xs, zs) = (bezier::eval(&x, s).y, bezier::eval(z, s).y);
            let (c, need) = clearance_at(spec, xs, zs, p);
            c >= need - 1e-9
        }) && {
            let (c, _) = clearance_at(spec, bezier::eval(&x, 0.5).y, bezier::eval(z, 0.5).y, p);
            c >= spec.clearance - 1e-9
        }
    };
    let mut h = spec.clearance.max(0.01) / 2.0;
    for _ in 0..300 {
        let z = z_of(h);
        if ok(&z) {
            return Ok((x, z));
        }
        h *= 1.03;
    }
    Err(Error::bad(format!("--terrain {}: no swing-foot curve clears the terrain", spec.terrain.spec())))
}

/// Mirrors a right-stance output row to left stance: times the model's σ of that output
/// ([`mtc::model::Info::output_mirror`]).
fn mirror(sigma: f64, row: &[f64]) -> Vec<f64> {
    row.iter().map(|v| sigma * v + 0.0).collect()
}

/// One template gait at forward speed `v`.
pub fn design_gait(spec: &TemplateSpec, v: f64, velocity: Vec<f64>) -> Result<(Gait, f64)> {
    let m = spec.degree;
    let t_step = spec.step_time;
    let p = step_vector(&spec.terrain, v, t_step);
    let orbit = orbit::solve(&OrbitSpec { mass: spec.mass, g: G, step_time: t_step, p_st_sw: p, com_height: spec.com_height, degree: m })?;
    let (x, z) = swing_xz(spec, p)?;
    let slope = terrain::slope(&spec.terrain);
    let constant = |c: f64| vec![c; m + 1];
    let rows: Vec<Vec<f64>> = PAPER_OUTPUTS
        .iter()
        .map(|name| match *name {
            "torso_pitch" => constant(slope / 4.0),
            "torso_roll" | "stance_hip_yaw" | "swing_hip_yaw" => constant(0.0),
            "r_c" => orbit.r_c.clone(),
            "p_st_sw_x" => x.clone(),
            "p_st_sw_y" => constant(spec.step_width),
            "p_st_sw_z" => z.clone(),
            "swing_toe_pitch" => constant(-slope),
            _ => unreachable!("PAPER_OUTPUTS"),
        })
        .collect();
    let outputs: Vec<String> = PAPER_OUTPUTS.iter().map(|s| s.to_string()).collect();
    let left_rows = mtc::model::info().output_mirror.iter().zip(&rows).map(|(&sg, r)| mirror(sg, r)).collect();
    // Keep every 6th RK4 sample: 20 (M - 1) intervals over the step.
    let keep = |v: &[f64]| -> Vec<f64> { v.iter().step_by(6).copied().collect() };
    let t = keep(&orbit.t);
    let r_c = t.iter().map(|ti| bezier::eval(&orbit.r_c, ti / t_step).y).collect();
    let state = |s: &orbit::State| OrbitState { theta_c: s.theta_c, l: s.l, r_c: s.r_c, rdot_c: s.rdot_c, thetadot_c: s.thetadot_c };
    let nominal = NominalOrbit {
        mass: spec.mass,
        g: G,
        tau: Some(vec![0.0; t.len()]),
        r_c,
        theta_c: keep(&orbit.theta_c),
        l: keep(&orbit.l),
        t,
        impact: OrbitImpact { minus: state(&orbit.minus), plus: state(&orbit.plus), p_st_sw: p },
    };
    let gait = Gait {
        velocity,
        step_time: t_step,
        phase: Phase { variable: "time".into(), t0: 0.0, tf: t_step },
        bezier_degree: m,
        step_width: Some(spec.step_width),
        right: Domain {
            stance: Stance::Right,
            outputs: outputs.clone(),
            coefficients: rows,
            relabeled_from: None,
            fit_residual: None,
            samples: None,
            phase: None,
        },
        left: Domain {
            stance: Stance::Left,
            outputs,
            coefficients: left_rows,
            relabeled_from: Some(Stance::Right),
            fit_residual: None,
            samples: None,
            phase: None,
        },
        orbit: Some(nominal),
    };
    Ok((gait, orbit.periodicity))
}

/// A template library; also returns each gait's periodicity residual (max-norm, rad / N m s).
pub fn design_library(spec: &TemplateSpec, name: &str, command: &str) -> Result<(GaitLibrary, Vec<f64>)> {
    check(spec)?;
    let grid =
        if spec.speeds.len() > 1 { Grid { axes: vec![Axis { name: "vx".into(), values: spec.speeds.clone() }] } } else { Grid::default() };
    let mut gaits = Vec::new();
    let mut residuals = Vec::new();
    for &v in &spec.speeds {
        let velocity = if spec.speeds.len() > 1 { vec![v] } else { vec![] };
        let (g, r) = design_gait(spec, v, velocity)?;
        gaits.push(g);
        residuals.push(r);
    }
    use sha2::Digest;
    let sha = sha2::Sha256::digest(format!("{command}\nmass={}\nheight={}", spec.mass, spec.com_height).as_bytes());
    let lib = GaitLibrary {
        format: FORMAT.into(),
        name: name.into(),
        terrain: spec.terrain.clone(),
        grid,
        gaits,
        provenance: Provenance {
            source: command.into(),
            sha256: sha.iter().map(|b| format!("{b:02x}")).collect(),
            tool: format!("mtc-gait-template {}", env!("CARGO_PKG_VERSION")),
            source_format: "mtc-template".into(),
        },
    };
    Ok((lib, residuals))
}
