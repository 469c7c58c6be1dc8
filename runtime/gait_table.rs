//! The compiled gait table of a terrain: the desired outputs `h_d` (eq. h) of the paper's nine
//! virtual constraints, in the order of [`crate::robot::OUTPUTS`] (= [`crate::model::outputs`]),
//! from the Bezier coefficients in the terrain's registry (`mtc::terrain`), interpolated across
//! the velocity grid by the commanded velocity (the same rule as the MPC and foot placement).
//!
//! The registry holds the right stance only; the left stance at `(vx, vy)` is the mirror of the
//! right stance at `(vx, −vy)`, output `i` times `σ_i` = [`crate::model::Info::output_mirror`]
//! (the model's own mirror, measured by the generator: torso roll and the lateral step change
//! sign; the hip yaws, raw joint angles about mirrored axes, do not). Values in rad and m, derivatives per second (`d/dt = (1/T) d/ds`).
//!
//! Set-up with [`GaitTable::new`], [`GaitTable::set_velocity`] when the command changes, then
//! [`GaitTable::eval`] per tick: no allocation, no panic.
use crate::bezier::{eval, Eval, MAX_DEGREE};
use crate::terrain::{BadTerrain, Terrain};
use crate::{Fault, Stance};

/// Number of outputs (eq. h).
pub const NUM_OUTPUTS: usize = 9;

/// Coefficients of both stances at one command.
#[derive(Debug, Clone, Copy)]
pub struct GaitTable {
    terrain: &'static Terrain,
    signs: [f64; NUM_OUTPUTS],
    degree: usize,
    /// `[stance index][output][j]`, the first `degree + 1` entries used.
    coeffs: [[[f64; MAX_DEGREE + 1]; NUM_OUTPUTS]; 2],
    step_time: [f64; 2],
    clamped: bool,
}

impl GaitTable {
    /// The table of a compiled-in terrain at its representative command (checks the data once).
    pub fn new(terrain: &'static Terrain) -> Result<GaitTable, BadTerrain> {
        terrain.check()?;
        let signs = crate::model::info().output_mirror;
        let degree = terrain.gaits.first().map_or(0, |g| g.outputs.degree);
        let mut t =
            GaitTable { terrain, signs, degree, coeffs: [[[0.0; MAX_DEGREE + 1]; NUM_OUTPUTS]; 2], step_time: [0.0; 2], clamped: false };
        t.set_velocity(terrain.representative_velocity()).map_err(|_| BadTerrain("gaits: no representative gait"))?;
        Ok(t)
    }

    /// Blends the grid gaits at the commanded velocity `[vx, vy]` (m/s, clamped at the grid's
    /// edges). NaN/inf: `GaitInput`, nothing changed.
    pub fn set_velocity(&mut self, v: [f64; 2]) -> Result<(), Fault> {
        let cols = self.degree + 1;
        let mut coeffs = [[[0.0; MAX_DEGREE + 1]; NUM_OUTPUTS]; 2];
        let mut step_time = [0.0; 2];
        let mut clamped = false;
        for st in Stance::BOTH {
            // the left stance is the mirror of the right one at (vx, -vy)
            let (vq, sign) = match st {
                Stance::Right => (v, [1.0; NUM_OUTPUTS]),
                Stance::Left => ([v[0], -v[1]], self.signs),
            };
            let w = self.terrain.weights(vq).ok_or(Fault::GaitInput)?;
            clamped |= w.clamped;
            let (Some(out), Some(t)) = (coeffs.get_mut(st.index()), step_time.get_mut(st.index())) else {
                return Err(Fault::GaitInput);
            };
            for (&i, &wk) in w.index.iter().zip(&w.weight).take(w.len) {
                if wk == 0.0 {
                    continue;
                }
                let g = self.terrain.gaits.get(i).ok_or(Fault::GaitInput)?;
                *t += wk * g.step_time;
                for ((row, src), s) in out.iter_mut().zip(g.outputs.right.chunks_exact(cols)).zip(sign) {
                    for (o, a) in row.iter_mut().zip(src) {
                        *o += wk * s * a;
                    }
                }
            }
        }
        self.coeffs = coeffs;
        self.step_time = step_time;
        self.clamped = clamped;
        Ok(())
    }

    /// Bezier degree M.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Step time T (s) at the command.
    pub fn step_time(&self, stance: Stance) -> f64 {
        self.step_time.get(stance.index()).copied().unwrap_or(f64::NAN)
    }

    /// Whether the last command lay outside the grid (and was clamped to its edge).
    pub fn clamped(&self) -> bool {
        self.clamped
    }

    /// The blended coefficients of one output (`degree + 1` values).
    pub fn coefficients(&self, stance: Stance, output: usize) -> &[f64] {
        self.coeffs.get(stance.index()).and_then(|c| c.get(output)).and_then(|r| r.get(..self.degree + 1)).unwrap_or(&[])
    }

    /// Desired outputs of `stance` at phase `s` (clamped to [0, 1]): value, d/dt, d²/dt², order
    /// [`crate::robot::OUTPUTS`]. NaN/inf phase: `GaitInput`.
    pub fn eval(&self, stance: Stance, s: f64) -> Result<[Eval; NUM_OUTPUTS], Fault> {
        if !s.is_finite() {
            return Err(Fault::GaitInput);
        }
        let t = self.step_time(stance);
        if !(t.is_finite() && t > 0.0) {
            return Err(Fault::GaitInput);
        }
        let s = s.clamp(0.0, 1.0);
        let mut out = [Eval::default(); NUM_OUTPUTS];
        for (k, o) in out.iter_mut().enumerate() {
            *o = eval(self.coefficients(stance, k), s).in_time(t);
        }
        Ok(out)
    }
}
