//! Lateral foot placement offline: the roll-plane model of a terrain built from its gait library
//! ([`LateralModel`]) and the `direct` method that integrates it now (the reference the
//! generated look-up table of the core, `mtc::foot_placement::lut`, is checked against), plus
//! the benchmark ([`bench`]). The model, frames and units are documented in the core's
//! `mtc::foot_placement` (runtime/foot_placement.rs).
pub mod bench;

pub use mtc::foot_placement::*;

use crate::error::{Error, Result};
use crate::gait::GaitLibrary;

/// The roll-plane model of one terrain: constants and the sampled `H(t)`. Built once offline
/// (allocates); evaluated allocation-free by [`direct`].
#[derive(Debug, Clone, PartialEq)]
pub struct LateralModel {
    /// Total mass m (kg).
    pub mass: f64,
    /// Gravity g (m/s²).
    pub g: f64,
    /// Step time T (s).
    pub step_time: f64,
    /// Step width W (m).
    pub step_width: f64,
    /// Time mean of H (m).
    pub h_bar: f64,
    /// `sqrt(g / H̄)` (1/s).
    pub l_bar: f64,
    /// Nearby placements (m).
    pub y1: f64,
    /// Nearby placements (m).
    pub y2: f64,
    /// Vertical stance-to-swing offset at impact (m).
    pub p_z: f64,
    /// CoM vertical velocity just before impact (m/s).
    pub zdot_minus: f64,
    /// Index of the gait whose orbit is used.
    pub gait_index: usize,
    /// Euler sub-steps per segment.
    pub n_euler: usize,
    /// Orbit sample times, from 0 (s).
    pub t: Vec<f64>,
    /// CoM height H at the samples (m).
    pub h: Vec<f64>,
    /// Ḣ at the samples (m/s), central differences.
    pub hdot: Vec<f64>,
}

impl LateralModel {
    /// The model of the gait nearest zero velocity that has an orbit (ties: the lowest index)
    /// of a gait library (`where_` names the file in errors).
    pub fn from_library(lib: &GaitLibrary, where_: &str) -> Result<Self> {
        let mut best: Option<(usize, f64)> = None;
        for (i, g) in lib.gaits.iter().enumerate() {
            if g.orbit.is_none() {
                continue;
            }
            let n = g.velocity.iter().map(|v| v * v).sum::<f64>().sqrt();
            if best.map_or(true, |(_, b)| n < b) {
                best = Some((i, n));
            }
        }
        let (gi, _) = best.ok_or_else(|| Error::bad(format!("{where_}: gaits[*].orbit: no gait has a nominal orbit")))?;
        Self::from_gait(lib, gi, where_)
    }

    /// The models of every grid gait, row-major (what the registry's tables were made from).
    pub fn all_of(lib: &GaitLibrary, where_: &str) -> Result<Vec<Self>> {
        (0..lib.gaits.len()).map(|k| Self::from_gait(lib, k, where_)).collect()
    }

    /// The model of gait `gi` of a library.
    pub fn from_gait(lib: &GaitLibrary, gi: usize, where_: &str) -> Result<Self> {
        let gait = lib.gaits.get(gi).ok_or_else(|| Error::bad(format!("{where_}: gaits[{gi}]: no such gait")))?;
        let o = gait.orbit.as_ref().ok_or_else(|| Error::bad(format!("{where_}: gaits[{gi}].orbit: missing")))?;
        let n = o.t.len();
        if n < 2 || o.r_c.len() != n || o.theta_c.len() != n {
            return Err(Error::bad(format!("{where_}: gaits[{gi}].orbit: t, r_c, theta_c need equal lengths >= 2")));
        }
        if !o.t.iter().all(|x| x.is_finite()) || o.t.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::bad(format!("{where_}: gaits[{gi}].orbit.t: not strictly increasing")));
        }
        let h: Vec<f64> = o.r_c.iter().zip(&o.theta_c).map(|(r, th)| r * th.cos()).collect();
        if h.iter().any(|x| !(x.is_finite() && *x > 0.1)) {
            return Err(Error::bad(format!("{where_}: gaits[{gi}].orbit: CoM height r_c cos(theta_c) must be > 0.1 m")));
        }
        let w = match gait.step_width {
            Some(w) => Some(w.abs()),
            None => {
                let d = &gait.right;
                d.outputs.iter().position(|s| s == "p_st_sw_y").and_then(|k| d.coefficients.get(k)).and_then(|r| r.last()).map(|v| v.abs())
            }
        };
        let w = w.filter(|w| *w > 0.0 && *w < 1.5).ok_or_else(|| {
            Error::bad(format!("{where_}: gaits[{gi}].step_width: missing or out of (0, 1.5) m, and no p_st_sw_y output"))
        })?;
        let t: Vec<f64> = o.t.iter().map(|x| x - o.t[0]).collect();
        let mi = &o.impact.minus;
        let zdot_minus = mi.rdot_c * mi.theta_c.cos() - mi.r_c * mi.theta_c.sin() * mi.thetadot_c;
        Self::from_samples(o.mass, o.g, t, h, w, o.impact.p_st_sw[1], zdot_minus, gi)
            .map_err(|e| Error::bad(format!("{where_}: gaits[{gi}].orbit: {e}")))
    }

    /// The model from sampled heights `h` at times `t` (from 0 to T), step width `w`.
    #[allow(clippy::too_many_arguments)]
    pub fn from_samples(mass: f64, g: f64, t: Vec<f64>, h: Vec<f64>, w: f64, p_z: f64, zdot_minus: f64, gait_index: usize) -> Result<Self> {
        let n = t.len();
        if n < 2 || h.len() != n || t[0] != 0.0 {
            return Err(Error::bad("t and H need equal lengths >= 2 and t[0] = 0"));
        }
        for (v, name) in [(mass, "mass"), (g, "g"), (w, "step_width"), (p_z, "p_z"), (zdot_minus, "zdot_minus")] {
            if !v.is_finite() {
                return Err(Error::bad(format!("{name} is not finite")));
            }
        }
        if !(mass > 0.0 && g > 0.0) {
            return Err(Error::bad("mass and g must be > 0"));
        }
        let mut hdot = vec![0.0; n];
        hdot[0] = (h[1] - h[0]) / (t[1] - t[0]);
        hdot[n - 1] = (h[n - 1] - h[n - 2]) / (t[n - 1] - t[n - 2]);
        for i in 1..n - 1 {
            hdot[i] = (h[i + 1] - h[i - 1]) / (t[i + 1] - t[i - 1]);
        }
        let step_time = t[n - 1];
        let mut area = 0.0;
        for i in 0..n - 1 {
            area += (h[i + 1] + h[i]) * 0.5 * (t[i + 1] - t[i]);
        }
        let h_bar = area / step_time;
        Ok(LateralModel {
            mass,
            g,
            step_time,
            step_width: w,
            h_bar,
            l_bar: (g / h_bar).sqrt(),
            y1: w - DELTA,
            y2: w + DELTA,
            p_z,
            zdot_minus,
            gait_index,
            n_euler: N_EULER,
            t,
            h,
            hdot,
        })
    }

    /// The same model with another number of Euler sub-steps per segment (tests, studies).
    pub fn with_substeps(mut self, n: usize) -> Self {
        self.n_euler = n.max(1);
        self
    }

    /// Desired L_x at the end of the next (left-stance, for a right-stance query) step.
    pub fn l_des(&self, vy: f64) -> f64 {
        l_des(self.mass, self.h_bar, self.l_bar, self.step_width, self.step_time, vy)
    }

    /// Linear interpolation of `v` (H or Ḣ samples) at `t`, clamped; `cur` is a forward-only
    /// segment cursor (reset it to 0 for a new, earlier `t`).
    #[inline]
    fn sample(&self, v: &[f64], t: f64, cur: &mut usize) -> f64 {
        let ts = &self.t;
        let n = ts.len();
        if n == 0 || v.len() < n {
            return f64::NAN; // a malformed model (public fields edited): NaN, then a `direct` error
        }
        if t <= ts[0] {
            return v[0];
        }
        if t >= ts[n - 1] {
            return v[n - 1];
        }
        while *cur + 2 < n && t >= ts[*cur + 1] {
            *cur += 1;
        }
        let j = *cur;
        let slope = (v[j + 1] - v[j]) / (ts[j + 1] - ts[j]);
        slope * (t - ts[j]) + v[j]
    }

    /// Forward Euler of eq. newALIP (roll plane) over `[t_a, t_b]`, `n_euler` steps.
    #[inline]
    fn integrate(&self, t_a: f64, t_b: f64, mut phi: f64, mut l: f64) -> (f64, f64) {
        let (m, g) = (self.mass, self.g);
        let n = self.n_euler.max(1);
        let h = (t_b - t_a) / n as f64;
        let mut cur = 0;
        for k in 0..n {
            let tk = t_a + k as f64 * h;
            let hk = self.sample(&self.h, tk, &mut cur);
            let phi1 = phi - h * l / (m * hk * hk); // eq. newALIP (roll plane)
            l -= h * m * g * hk * phi;
            phi = phi1;
        }
        (phi, l)
    }

    /// Right-stance prediction: `(L1, L2, L⁻)` for the state `y`, `ẏ` with `time_left` in
    /// `[0, T]` (steps 1-4 of the module doc).
    pub fn predict(&self, y: f64, ydot: f64, time_left: f64) -> (f64, f64, f64) {
        let m = self.mass;
        let t0 = self.step_time - time_left;
        let mut cur = 0;
        let h0 = self.sample(&self.h, t0, &mut cur);
        let mut cur = 0;
        let hd0 = self.sample(&self.hdot, t0, &mut cur);
        let phi0 = y / h0;
        let l0 = -m * h0 * ydot + m * y * hd0;
        let (phi_m, l_m) = self.integrate(t0, self.step_time, phi0, l0);
        let ht = self.h.last().copied().unwrap_or(f64::NAN);
        let h_first = self.h.first().copied().unwrap_or(f64::NAN);
        let y_m = ht * phi_m;
        let yd_m = -l_m / (m * ht) + y_m * self.zdot_minus / ht;
        let mut out = [0.0; 2];
        for (o, p) in out.iter_mut().zip([self.y1, self.y2]) {
            let y_p = y_m - p;
            let l_p = l_m + m * (self.p_z * yd_m - p * self.zdot_minus); // momentum transfer
            *o = self.integrate(0.0, self.step_time, y_p / h_first, l_p).1;
        }
        (out[0], out[1], l_m)
    }
}

/// The `direct` method: integrates the model now. Allocation-free; `time_left` outside
/// `[0, T]` is clamped (and reported); NaN/inf inputs give an error.
pub fn direct(model: &LateralModel, q: &Query) -> std::result::Result<Placement, mtc::Fault> {
    check(q)?;
    let (y, yd, vy, s) = mirror(q);
    let tl = q.time_left.clamp(0.0, model.step_time);
    let clamped = tl != q.time_left;
    let (l1, l2, lm) = model.predict(y, yd, tl);
    let ld = model.l_des(vy);
    let y_des = solve_line(model.y1, model.y2, l1, l2, ld)?;
    if !lm.is_finite() {
        return Err(mtc::Fault::FootPlacementInput("L_pred"));
    }
    Ok(Placement { y_des: s * y_des, l_pred: s * lm, l_des: s * ld, clamped })
}

/// The `direct` placements of the grid gaits interpolated with grid weights `w` (those of the
/// command `mtc::foot_placement::grid_velocity(q.stance, v)`, the core Placer's rule), `models` one per grid
/// gait ([`LateralModel::all_of`]). `clamped` also reports a velocity outside the grid.
pub fn direct_at(models: &[LateralModel], w: &mtc::interp::Weights, q: &Query) -> std::result::Result<Placement, mtc::Fault> {
    let mut out = Placement { y_des: 0.0, l_pred: 0.0, l_des: 0.0, clamped: w.clamped };
    for (&i, &wk) in w.index.iter().zip(&w.weight).take(w.len) {
        if wk == 0.0 {
            continue;
        }
        let p = direct(models.get(i).ok_or(mtc::Fault::FootPlacementDegenerate)?, q)?;
        out.y_des += wk * p.y_des;
        out.l_pred += wk * p.l_pred;
        out.l_des += wk * p.l_des;
        out.clamped |= p.clamped;
    }
    Ok(out)
}
