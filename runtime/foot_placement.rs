//! Lateral foot placement from angular momentum (paper, section "Lateral Stabilization of the
//! Robot"; Gong and Grizzle's one-step-ahead angular-momentum controller, extended to the
//! time-varying ALIP). Cassie's ankles have no roll actuation, so the lateral (roll-plane)
//! momentum is steered only by where the swing foot lands.
//!
//! Two methods with the same model and the same answer (within 2 mm over the operating range,
//! checked by `tests/foot_placement.rs`):
//! - `direct` (in mtc-tools, `mtc_tools::foot_placement::direct`): Euler-integrates the model
//!   now (about 300 Euler steps), the reference.
//! - [`lut::lut`]: trilinear interpolation in a table generated offline by
//!   `codegen/mtc_codegen/footplace.py` (same model, same Euler steps), one per gait of the
//!   terrain's velocity grid, in the terrain's registry (`mtc::terrain`,
//!   `generated/<terrain>/terrain.rs`).
//! - [`Placer`]: the per-tick wrapper for the control loop: the placements of the grid gaits
//!   interpolated by the commanded velocity (the same rule as the MPC's orbit), never fails
//!   (holds the last good placement on bad input), counts errors and clamps.
//!
//! # Frames, signs, units
//! Heading frame of the stance foot: x forward, y left, z up. `y` (m) is the lateral position
//! of the CoM relative to the stance contact point, `ẏ` (m/s) its rate. `L` (N m s) is the
//! angular momentum about the stance contact point about +x (`L_x`, right-handed), as in
//! DESIGN.md's `L_x des = -m H v_y ± ½ m H W l tanh(l T/2)`. The model is written for right
//! stance (swing = left foot, placement `p > 0` to the left); left stance is its mirror image
//! (`y, ẏ, v_y, L, p` change sign), see [`mirror`].
//!
//! # Model: roll-plane time-varying ALIP
//! Roll-plane polar coordinates of the CoM about the stance contact, `φ = atan(y/z)`,
//! `ρ = sqrt(y² + z²)`. For the whole robot, `L̇_x = -m g y` exactly (gravity is the only
//! external moment about +x: a line foot along x carries no roll moment). Neglecting the
//! centroidal momentum, `L_x = -m ρ² φ̇`; with small `φ` (`y = ρ φ`, `ρ ≈ z`) this is eq. newALIP
//! with `τ = 0` in the roll plane:
//!
//! ```text
//! φ̇ = -L / (m H(t)²),   L̇ = -m g H(t) φ,   y = H φ            // eq. newALIP (roll plane)
//! ```
//!
//! `H(t) = z_c(t) = r_c(t) cos θ_c(t)`, the CoM height above the stance contact along the
//! terrain's nominal orbit (`gaits[i].orbit`, time shifted to start at 0), linearly
//! interpolated between the orbit samples (numpy `interp` semantics, clamped at the ends). We
//! use the height rather than the sagittal length `r_c`: the roll-plane pendulum is the
//! projection of the leg on the y-z plane, whose length is `z_c` to first order; for an orbit
//! of constant `r_c` and `θ_c = 0` both coincide. `Ḣ(t)` (only used to turn the measured `ẏ`
//! into `L`) is interpolated linearly between central differences of the samples (one-sided at
//! the ends), so it is continuous. Each grid gait has its own table from its own orbit;
//! [`Placer`] interpolates their placements (`y_des`, `L_pred`, `L_des`) with the grid weights
//! of the commanded velocity.
//!
//! # Step-to-step prediction (what the placement changes)
//! 1. Now: `t₀ = T - time_left`, `φ₀ = y / H(t₀)`, `L₀ = -m H(t₀) ẏ + m y Ḣ(t₀)`
//!    (`L_x = m (y ż - z ẏ)` for the CoM as point mass).
//! 2. Integrate `[t₀, T]` -> `φ⁻, L⁻`; `y⁻ = H(T) φ⁻`, `ẏ⁻ = -L⁻/(m H(T)) + y⁻ ż⁻/H(T)`, with
//!    `ż⁻ = ṙ_c cos θ_c - r_c sin θ_c θ̇_c` from `orbit.impact.minus`. `L⁻` is Gong and
//!    Grizzle's `L̂(T⁻)`, reported as `L_pred`. The placement does not change it.
//! 3. Impact with lateral placement `p` (stance-to-swing foot, m) and vertical offset
//!    `p_z = orbit.impact.p_st_sw[1]`: the CoM relative to the new contact is `y⁺ = y⁻ - p`,
//!    and the momentum about the new contact is `L⁺ = L⁻ + ((p_old - p_new) × m v)_x`
//!    `= L⁻ + m (p_z ẏ⁻ - p ż⁻)` (angular momentum transfer between contact points; no impulsive
//!    moment about the new contact, as in eq. LAplus).
//! 4. Integrate the next step `[0, T]` (same `H(t)`: the left step is the mirror of the right)
//!    from `φ⁺ = y⁺ / H(0)`, `L⁺` -> `L_end(p)`, the momentum at the impact after the next step.
//!
//! Forward Euler with [`N_EULER`] equal sub-steps per segment, node `k` at `t_a + k h`,
//! `h = (t_b - t_a)/N`: `φ ← φ - h L/(m H_k²)`, `L ← L - h m g H_k φ` (simultaneous).
//!
//! # Placement (paper steps 1-3)
//! `L1 = L_end(y1)`, `L2 = L_end(y2)` for the nearby placements `y1,2 = W ∓ δ` ([`DELTA`]).
//! The desired momentum at the end of the next (left-stance) step is
//! `L_des = -m H̄ v_y + ½ m H̄ W l̄ tanh(l̄ T/2)`, `l̄ = sqrt(g/H̄)`, `H̄` the time mean of `H`
//! (DESIGN.md; W the step width, `gait.step_width` or `|p_st_sw_y|` at s = 1). `L_des` on the
//! line through `(y1, L1)`, `(y2, L2)`: `y_des = y1 + (L_des - L1)(y2 - y1)/(L2 - L1)`.
//! The model is linear, so the line is exact, and `y_des` is affine in `y`, `ẏ` and `v_y` for
//! a fixed `time_left`: that is why the table needs few nodes in `y`, `ẏ` and none in `v_y`.
//!
//! # Known case (constant H)
//! With `H` constant, `ż⁻ = 0`, `p_z = 0`, steps 2 and 4 are Gong and Grizzle's closed form
//! (`l = sqrt(g/H)`, `u = -L`): `u_f = m H l sinh(lT) y + cosh(lT) u`,
//! `y_f = cosh(lT) y + sinh(lT) u/(m H l)`; `tests/foot_placement.rs` checks the Euler
//! prediction against it to 1e-6.
pub mod lut;

use crate::interp::Weights;
use crate::terrain::{BadTerrain, Terrain};
use crate::{Fault, Stance};

/// Forward-Euler sub-steps per integrated segment (same as the generator's `N_EULER`).
pub const N_EULER: usize = 100;
/// Half-distance between the two nearby placements `y1,2 = W ∓ δ` (m).
pub const DELTA: f64 = 0.02;

/// One foot-placement query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// Current stance leg.
    pub stance: Stance,
    /// Lateral CoM position relative to the stance contact (m, + left).
    pub y: f64,
    /// Its rate (m/s).
    pub ydot: f64,
    /// Time left until the coming impact (s).
    pub time_left: f64,
    /// Commanded lateral velocity (m/s, + left).
    pub vy: f64,
}

/// The answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Lateral stance-to-swing placement for the coming impact (m, + left).
    pub y_des: f64,
    /// Predicted L_x about the current stance contact just before the coming impact (N m s).
    pub l_pred: f64,
    /// Desired L_x at the end of the next step (N m s).
    pub l_des: f64,
    /// An input lay outside the table (or `time_left` outside `[0, T]`) and was clamped.
    pub clamped: bool,
}

/// Checks every input for NaN/inf.
pub fn check(q: &Query) -> Result<(), Fault> {
    for (v, n) in [(q.y, "y"), (q.ydot, "ydot"), (q.time_left, "time_left"), (q.vy, "vy")] {
        if !v.is_finite() {
            return Err(Fault::FootPlacementInput(n));
        }
    }
    Ok(())
}

/// The query as seen by the right-stance model (left stance mirrored), and the output sign.
pub fn mirror(q: &Query) -> (f64, f64, f64, f64) {
    match q.stance {
        Stance::Right => (q.y, q.ydot, q.vy, 1.0),
        Stance::Left => (-q.y, -q.ydot, -q.vy, -1.0),
    }
}

/// DESIGN.md's desired lateral momentum at the end of the next step (next stance = left for a
/// right-stance query): `-m H v_y + ½ m H W l tanh(l T/2)`.
pub fn l_des(m: f64, h: f64, l: f64, w: f64, t: f64, vy: f64) -> f64 {
    -m * h * vy + 0.5 * m * h * w * l * (l * t / 2.0).tanh()
}

/// `L_des` on the line through `(y1, L1)`, `(y2, L2)`: the placement.
#[inline]
pub fn solve_line(y1: f64, y2: f64, l1: f64, l2: f64, l_des: f64) -> Result<f64, Fault> {
    let d = l2 - l1;
    if d.is_nan() || d.abs() <= 1e-9 {
        return Err(Fault::FootPlacementDegenerate);
    }
    let y = y1 + (l_des - l1) * (y2 - y1) / d;
    if y.is_finite() {
        Ok(y)
    } else {
        Err(Fault::FootPlacementInput("y_des"))
    }
}

/// The command whose grid gaits a stance's placement interpolates: right stance `v`, left stance
/// `(v_x, -v_y)` (its step is the mirror image of the right step there; queries are mirrored by
/// [`mirror`]). The one rule for [`Placer`] and the direct method's callers.
pub fn grid_velocity(st: Stance, v: [f64; 2]) -> [f64; 2] {
    match st {
        Stance::Right => v,
        Stance::Left => [v[0], -v[1]],
    }
}

/// What one [`Placer::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// A fresh placement from in-range inputs.
    Ok,
    /// A fresh placement, but an input (or the velocity command) was clamped to the table (grid).
    Clamped,
    /// The inputs were rejected; the last good placement was returned (safe value).
    Held(Fault),
}

/// Per-tick foot placement of one terrain for the control loop: the `lut` placements of the
/// grid gaits next to the commanded velocity, interpolated with the grid weights (at most four
/// tables), holding the last good placement on bad input, counting errors and clamps.
/// Allocation-free after [`Placer::new`] (which allocates nothing either).
#[derive(Debug, Clone, Copy)]
pub struct Placer {
    terrain: &'static Terrain,
    /// Per stance (`Stance::index`): the grid weights and tables (right at `(v_x, v_y)`, left the
    /// mirror of the right at `(v_x, -v_y)`, as `mtc::gait_table`).
    weights: [Weights; 2],
    luts: [[Option<lut::Lut<'static>>; 4]; 2],
    /// Last good placement (starts at the nominal step width for right stance, W).
    pub last: Placement,
    /// Rejected inputs so far.
    pub errors: u32,
    /// Clamped inputs so far.
    pub clamps: u32,
}

impl Placer {
    /// A placer at the terrain's representative command, whose safe value before the first
    /// good query is the nominal placement `W` (right stance; mirrored to `-W` when a
    /// left-stance query is held). Checks the terrain's data once ([`Terrain::check`]).
    pub fn new(terrain: &'static Terrain) -> Result<Placer, BadTerrain> {
        terrain.check()?;
        let mut p = Placer {
            terrain,
            weights: [Weights { index: [0; 4], weight: [1.0, 0.0, 0.0, 0.0], len: 1, clamped: false }; 2],
            luts: [[None; 4]; 2],
            last: Placement { y_des: 0.0, l_pred: 0.0, l_des: 0.0, clamped: false },
            errors: 0,
            clamps: 0,
        };
        p.set_velocity(terrain.representative_velocity()).map_err(|_| BadTerrain("gaits: no representative gait"))?;
        p.last.y_des = p.table(0).map_or(0.0, |t| t.params.step_width);
        Ok(p)
    }

    /// The commanded velocity `[vx, vy]` (m/s) whose grid gaits are interpolated (clamped at the
    /// grid's edges): right stance the gaits at `(vx, vy)`, left stance (mirrored queries) those at
    /// `(vx, -vy)`, whose right step is the left step's mirror image. NaN/inf:
    /// `FootPlacementInput("velocity")`, nothing changed.
    pub fn set_velocity(&mut self, v: [f64; 2]) -> Result<(), Fault> {
        let mut weights = self.weights;
        let mut luts = [[None; 4]; 2];
        for st in Stance::BOTH {
            let w = self.terrain.weights(grid_velocity(st, v)).ok_or(Fault::FootPlacementInput("velocity"))?;
            let (Some(slots), Some(ws)) = (luts.get_mut(st.index()), weights.get_mut(st.index())) else {
                return Err(Fault::FootPlacementInput("velocity"));
            };
            for (slot, &i) in slots.iter_mut().zip(&w.index).take(w.len) {
                // the terrain was checked in `new`: every table makes a valid view
                *slot = self.terrain.gaits.get(i).and_then(|g| lut::Lut::of(&g.footplace));
                if slot.is_none() {
                    return Err(Fault::FootPlacementInput("velocity"));
                }
            }
            *ws = w;
        }
        self.weights = weights;
        self.luts = luts;
        Ok(())
    }

    /// The right stance's table of the `k`-th interpolated gait (for inspection; `k < 4`).
    pub fn table(&self, k: usize) -> Option<&lut::Lut<'static>> {
        self.table_of(Stance::Right, k)
    }

    /// A stance's table of the `k`-th interpolated gait (`k < 4`).
    pub fn table_of(&self, st: Stance, k: usize) -> Option<&lut::Lut<'static>> {
        self.luts.get(st.index()).and_then(|l| l.get(k)).and_then(|t| t.as_ref())
    }

    /// The placement for `q`: the grid gaits' `lut` placements interpolated by the command.
    pub fn place(&self, q: &Query) -> Result<Placement, Fault> {
        let i = q.stance.index();
        let (Some(luts), Some(weights)) = (self.luts.get(i), self.weights.get(i)) else {
            return Err(Fault::FootPlacementDegenerate);
        };
        let mut out = Placement { y_des: 0.0, l_pred: 0.0, l_des: 0.0, clamped: weights.clamped };
        for (t, &w) in luts.iter().zip(&weights.weight).take(weights.len) {
            if w == 0.0 {
                continue;
            }
            let p = lut::lut(t.as_ref().ok_or(Fault::FootPlacementDegenerate)?, q)?;
            out.y_des += w * p.y_des;
            out.l_pred += w * p.l_pred;
            out.l_des += w * p.l_des;
            out.clamped |= p.clamped;
        }
        Ok(out)
    }

    /// One tick: the placement for `q` and what happened.
    pub fn step(&mut self, q: &Query) -> (Placement, Status) {
        match self.place(q) {
            Ok(p) => {
                self.last = p;
                if p.clamped {
                    self.clamps = self.clamps.saturating_add(1);
                    (p, Status::Clamped)
                } else {
                    (p, Status::Ok)
                }
            }
            Err(e) => {
                self.errors = self.errors.saturating_add(1);
                let mut p = self.last;
                // hold the magnitude, on the side of the current stance
                let side = if q.stance == Stance::Right { 1.0 } else { -1.0 };
                p.y_des = side * p.y_des.abs();
                (p, Status::Held(e))
            }
        }
    }
}
