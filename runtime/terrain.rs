//! The generated per-terrain registry: for every terrain of `trajectories/` compiled into this
//! build, and for every gait of its velocity grid, the nominal orbit the stance-ankle MPC is
//! built on, the lateral foot-placement table and the compiled gait table (the paper's nine
//! outputs). Pure data, written by `codegen/mtc_codegen/terrain.py` (`mtc gen`) into
//! `generated/<terrain>/terrain.rs` and included by `build.rs`; `MTC_TERRAINS=a,b` compiles
//! only those terrains, and [`find`] reports the others as not compiled in.
//!
//! One rule for every consumer (MPC, foot placement, gait table): the gaits are interpolated
//! linearly across the library's velocity grid by the commanded velocity ([`Terrain::weights`],
//! clamped at the grid's edges; `mtc::interp`).
//!
//! Units: s, m, rad, kg, N m s. The orbit is that of the right-stance step (sagittal, left is the
//! same); the Bezier table is the right stance, left derived by [`crate::gait_table`].
use crate::impact::{Affine, ImpactState, Nominal};
use crate::interp::{weights_1d, weights_2d, Weights};
use core::fmt;

/// Samples of the uniform orbit grid over one step (`codegen/mtc_codegen/mpc.py` `NGRID`).
pub const ORBIT_GRID: usize = 201;

/// A terrain: its velocity grid, MPC settings and one [`Gait`] per grid point.
#[derive(Debug)]
pub struct Terrain {
    /// Name (the `trajectories/` stem), e.g. `incline-8`.
    pub name: &'static str,
    /// Velocity grid axes (0, 1 or 2: `vx`, then `vy`), each strictly increasing (m/s).
    pub axes: &'static [Axis],
    /// Stance-ankle MPC settings (codegen/mpc.yaml).
    pub mpc: MpcConfig,
    /// One gait per grid point, row-major (last axis fastest).
    pub gaits: &'static [Gait],
}

/// One velocity grid axis.
#[derive(Debug)]
pub struct Axis {
    /// `vx` or `vy`.
    pub name: &'static str,
    /// Grid values (m/s), strictly increasing.
    pub values: &'static [f64],
}

/// The MPC's settings of a terrain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MpcConfig {
    /// Intervals over the horizon (= `mtc::mpc::N`).
    pub n: usize,
    /// diag Q on `[θ_c, L]` errors (1/rad², 1/(N m s)²).
    pub q: [f64; 2],
    /// diag Q_imp on the state just after impact.
    pub q_imp: [f64; 2],
    /// Weight H on τ² (1/(N m)²).
    pub h: f64,
    /// Default lower torque bound (N m).
    pub u_min: f64,
    /// Default upper torque bound (N m).
    pub u_max: f64,
    /// Time to impact is clamped to `[t_imp_min, T]` (s).
    pub t_imp_min: f64,
}

/// One gait of the grid.
#[derive(Debug)]
pub struct Gait {
    /// Commanded velocity of this grid point, one entry per axis (m/s).
    pub velocity: &'static [f64],
    /// Step time T (s).
    pub step_time: f64,
    /// Reduced-order nominal orbit.
    pub orbit: Orbit,
    /// Lateral foot-placement table ([`crate::foot_placement::lut`]).
    pub footplace: FootplaceTable,
    /// Bezier coefficients of the paper's nine outputs ([`crate::gait_table`]).
    pub outputs: BezierTable,
}

/// Reduced-order (ALIP) nominal orbit of one right-stance step.
#[derive(Debug)]
pub struct Orbit {
    /// Total mass m (kg).
    pub mass: f64,
    /// Gravity g (m/s²).
    pub g: f64,
    /// Just before impact, about the old stance foot.
    pub minus: ImpactState,
    /// Just after impact, about the new stance foot.
    pub plus: ImpactState,
    /// Stance-to-swing foot vector at impact `[P^x, P^z]` (m).
    pub p_st_sw: [f64; 2],
    /// The generator's linearized impact map (eqs. thetacPlusImpact, LAplusImpact) of this
    /// orbit, for cross-checking `mtc::impact::linearized`.
    pub linearized: Affine,
    /// `[r_c, θ_c, L]` at `t_i = i T / (ORBIT_GRID - 1)`.
    pub table: &'static [[f64; 3]; ORBIT_GRID],
}

impl Orbit {
    /// The orbit at impact in the impact maps' form.
    pub fn nominal(&self) -> Nominal {
        Nominal { minus: self.minus, plus: self.plus, p_st_sw: self.p_st_sw, m: self.mass }
    }
}

/// A foot-placement table (layout in `mtc::foot_placement::lut`).
#[derive(Debug)]
pub struct FootplaceTable {
    /// Axes `y` (m), `ẏ` (m/s), `time_left` (s), uniform.
    pub axes: [&'static [f64]; 3],
    /// Model constants, order `mtc::foot_placement::lut::PARAMS`.
    pub params: [f64; 15],
    /// `[iy][iẏ][it][L1, L2, L⁻]` (N m s).
    pub data: &'static [f64],
}

/// Bezier coefficients of the right stance, rows in `mtc::robot::OUTPUTS` order.
#[derive(Debug)]
pub struct BezierTable {
    /// Degree M (at most `mtc::bezier::MAX_DEGREE`).
    pub degree: usize,
    /// `9 x (M + 1)` row-major (rad, m).
    pub right: &'static [f64],
}

/// A terrain that is not compiled into this build (or does not exist); `Display` lists those
/// that are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotCompiled<'a>(pub &'a str);

impl fmt::Display for NotCompiled<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "terrain {:?}: not compiled in (compiled: ", self.0)?;
        if TERRAINS.is_empty() {
            f.write_str("none")?;
        }
        for (i, t) in TERRAINS.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(t.name)?;
        }
        f.write_str("; build with MTC_TERRAINS unset or including it, after `mtc gen`)")
    }
}

/// The generated registries, one module per compiled terrain (see `build.rs`).
#[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
pub mod generated {
    include!(concat!(env!("OUT_DIR"), "/terrains.rs"));
}

/// Every terrain compiled into this build, sorted by name.
pub static TERRAINS: &[&Terrain] = generated::ALL;

/// The compiled terrain `name`.
pub fn find(name: &str) -> Result<&'static Terrain, NotCompiled<'_>> {
    TERRAINS.iter().copied().find(|t| t.name == name).ok_or(NotCompiled(name))
}

/// A compiled-in terrain's data that does not hold what the core relies on (only possible with
/// a hand-edited `generated/`): the field that is wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BadTerrain(pub &'static str);

impl fmt::Display for BadTerrain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "generated terrain data: {} (regenerate with `mtc gen`)", self.0)
    }
}

fn finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

impl Terrain {
    /// Checks what the runtime relies on: a complete grid of strictly increasing axes, finite
    /// numbers, positive step times and masses, orbit heights above 0.1 m, one Bezier degree
    /// within `MAX_DEGREE` with nine rows, foot-placement tables that make a valid view.
    pub fn check(&self) -> Result<(), BadTerrain> {
        let count: usize = self.axes.iter().map(|a| a.values.len()).product();
        if self.axes.len() > 2 || self.gaits.is_empty() || count != self.gaits.len() {
            return Err(BadTerrain("gaits: do not fill the velocity grid"));
        }
        if self
            .axes
            .iter()
            .any(|a| a.values.is_empty() || !finite(a.values) || a.values.iter().zip(a.values.iter().skip(1)).any(|(x, y)| y <= x))
        {
            return Err(BadTerrain("axes: not strictly increasing"));
        }
        let c = &self.mpc;
        if c.n != crate::mpc::N || !finite(&[c.q[0], c.q[1], c.q_imp[0], c.q_imp[1], c.h, c.u_min, c.u_max, c.t_imp_min]) || c.h <= 0.0 {
            return Err(BadTerrain("mpc: N differs from mtc::mpc::N, or a non-finite or non-positive weight"));
        }
        let degree = self.gaits.first().map_or(0, |g| g.outputs.degree);
        for g in self.gaits {
            let o = &g.orbit;
            if g.velocity.len() != self.axes.len() || !finite(g.velocity) {
                return Err(BadTerrain("gaits[*].velocity: one finite value per axis"));
            }
            if !(g.step_time.is_finite() && g.step_time > 0.0 && o.mass > 0.0 && o.g > 0.0) {
                return Err(BadTerrain("gaits[*]: step time, mass and g must be > 0"));
            }
            if !(finite(&o.minus.to_array())
                && finite(&o.plus.to_array())
                && finite(&o.p_st_sw)
                && o.table.iter().all(|r| finite(r) && r[0] > 0.1))
            {
                return Err(BadTerrain("gaits[*].orbit: non-finite, or r_c <= 0.1 m"));
            }
            if g.outputs.degree != degree
                || degree > crate::bezier::MAX_DEGREE
                || g.outputs.right.len() != 9 * (degree + 1)
                || !finite(g.outputs.right)
            {
                return Err(BadTerrain("gaits[*].outputs: one degree <= MAX_DEGREE, 9 rows"));
            }
            if crate::foot_placement::lut::Lut::of(&g.footplace).is_none() {
                return Err(BadTerrain("gaits[*].footplace: not a valid table"));
            }
        }
        Ok(())
    }

    /// Interpolation weights of the grid gaits at the commanded velocity `v = [vx, vy]` (m/s;
    /// entries beyond the grid's axes do not move the weights), clamped at the edges. A NaN or
    /// infinite entry (even of an axis the grid does not have) gives `None`.
    pub fn weights(&self, v: [f64; 2]) -> Option<Weights> {
        if !v.iter().all(|x| x.is_finite()) {
            return None;
        }
        Some(match self.axes {
            [] => Weights { index: [0; 4], weight: [1.0, 0.0, 0.0, 0.0], len: 1, clamped: false },
            [ax] => weights_1d(ax.values, v[0]),
            [ax, ay, ..] => weights_2d(ax.values, ay.values, v[0], v[1]),
        })
    }

    /// The grid gait nearest zero velocity (ties: the lowest index): the default command.
    pub fn representative(&self) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, g) in self.gaits.iter().enumerate() {
            let n: f64 = g.velocity.iter().map(|v| v * v).sum();
            if n < best.1 {
                best = (i, n);
            }
        }
        best.0
    }

    /// The velocity of [`Terrain::representative`] as `[vx, vy]` (zeros for missing axes).
    pub fn representative_velocity(&self) -> [f64; 2] {
        let mut v = [0.0; 2];
        if let Some(g) = self.gaits.get(self.representative()) {
            for (o, x) in v.iter_mut().zip(g.velocity) {
                *o = *x;
            }
        }
        v
    }
}
