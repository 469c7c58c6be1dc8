//! The `lut` method: trilinear interpolation in a generated foot-placement table, then the
//! paper's line solve for `y_des` (see the parent module for the model).
//!
//! Table (right stance): axes `y` (m), `ẏ` (m/s), `time_left` (s), uniform, row-major with the
//! last axis fastest; per node three channels `L1`, `L2`, `L⁻` (N m s). Queries outside the
//! axes are clamped to the nearest face and reported as `clamped`. Allocation-free, no panic.
use super::{check, mirror, solve_line, Placement, Query};
use crate::terrain::FootplaceTable;
use crate::Fault;

/// Names of the table's axes, in order.
pub const AXES: [&str; 3] = ["y", "ydot", "time_left"];
/// Names of the channels, in order.
pub const CHANNELS: [&str; 3] = ["L1", "L2", "L_minus"];
/// Names of the params array, in order (same as the generator's `PARAMS`).
pub const PARAMS: [&str; 15] = [
    "mass",
    "g",
    "step_time",
    "step_width",
    "H_bar",
    "l_bar",
    "y1",
    "y2",
    "n_euler",
    "delta",
    "vy_min",
    "vy_max",
    "gait_index",
    "p_z",
    "zdot_minus",
];

/// Model constants carried by a table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// m (kg).
    pub mass: f64,
    /// g (m/s²).
    pub g: f64,
    /// T (s).
    pub step_time: f64,
    /// W (m).
    pub step_width: f64,
    /// H̄ (m).
    pub h_bar: f64,
    /// l̄ (1/s).
    pub l_bar: f64,
    /// Placement of channel L1 (m).
    pub y1: f64,
    /// Placement of channel L2 (m).
    pub y2: f64,
    /// Euler sub-steps per segment the table was made with.
    pub n_euler: f64,
    /// δ (m).
    pub delta: f64,
    /// Validated commanded v_y range (m/s).
    pub vy_min: f64,
    /// Validated commanded v_y range (m/s).
    pub vy_max: f64,
    /// Gait whose orbit was used.
    pub gait_index: f64,
    /// Vertical stance-to-swing offset at impact (m).
    pub p_z: f64,
    /// CoM vertical velocity before impact (m/s).
    pub zdot_minus: f64,
}

impl Params {
    /// From the generated params array (order [`PARAMS`]).
    pub fn from_slice(p: &[f64]) -> Option<Params> {
        let p: [f64; 15] = p.try_into().ok()?;
        if p.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let [mass, g, step_time, step_width, h_bar, l_bar, y1, y2, n_euler, delta, vy_min, vy_max, gait_index, p_z, zdot_minus] = p;
        Some(Params { mass, g, step_time, step_width, h_bar, l_bar, y1, y2, n_euler, delta, vy_min, vy_max, gait_index, p_z, zdot_minus })
    }
}

/// A borrowed view of one terrain's table.
#[derive(Debug, Clone, Copy)]
pub struct Lut<'a> {
    /// Axes `y`, `ẏ`, `time_left`, each strictly increasing and uniform.
    pub axes: [&'a [f64]; 3],
    /// Values `[iy][iẏ][it][channel]`.
    pub data: &'a [f64],
    /// Model constants.
    pub params: Params,
    /// `½ m H̄ W l̄ tanh(l̄ T/2)`, the v_y-free part of `L_des`.
    l_des0: f64,
    /// `1 / spacing` per axis.
    inv_dx: [f64; 3],
}

/// Bracket on a uniform axis: `(i, t, clamped)`, `x ≈ (1-t) a[i] + t a[i+1]`. `x` finite.
/// An axis of fewer than 2 nodes (only possible by editing a view's public fields after
/// [`Lut::new`]) gives `(usize::MAX, 0, true)`: no node is found and the placement is degenerate.
#[inline]
fn bracket(a: &[f64], inv_dx: f64, x: f64) -> (usize, f64, bool) {
    let n = a.len();
    let (Some(&first), Some(&last)) = (a.first(), a.last()) else {
        return (usize::MAX, 0.0, true);
    };
    if n < 2 {
        return (usize::MAX, 0.0, true);
    }
    if x <= first {
        return (0, 0.0, x < first);
    }
    if x >= last {
        return (n - 2, 1.0, x > last);
    }
    let at = |k: usize| a.get(k).copied().unwrap_or(f64::NAN);
    let mut i = (((x - first) * inv_dx) as usize).min(n - 2);
    // guard against rounding of the uniform estimate
    if x < at(i) && i > 0 {
        i -= 1;
    } else if x >= at(i + 1) && i + 2 < n {
        i += 1;
    }
    (i, (x - at(i)) / (at(i + 1) - at(i)), false)
}

impl Lut<'static> {
    /// The view of a registry table (`mtc::terrain`), checked like [`Lut::new`].
    pub fn of(t: &'static FootplaceTable) -> Option<Lut<'static>> {
        Lut::new(t.axes, t.data, &t.params)
    }
}

impl<'a> Lut<'a> {
    /// A view, checking shapes (each axis >= 2 nodes, strictly increasing; data length).
    pub fn new(axes: [&'a [f64]; 3], data: &'a [f64], params: &[f64]) -> Option<Lut<'a>> {
        let params = Params::from_slice(params)?;
        let mut inv_dx = [0.0; 3];
        let mut len = CHANNELS.len();
        for (k, a) in axes.iter().enumerate() {
            if a.len() < 2 || a.iter().zip(a.iter().skip(1)).any(|(x, y)| y.is_nan() || y <= x) || a.iter().any(|x| !x.is_finite()) {
                return None;
            }
            let (Some(first), Some(last), Some(inv)) = (a.first(), a.last(), inv_dx.get_mut(k)) else {
                return None;
            };
            *inv = (a.len() - 1) as f64 / (last - first);
            len *= a.len();
        }
        if data.len() != len || data.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let p = params;
        let l_des0 = super::l_des(p.mass, p.h_bar, p.l_bar, p.step_width, p.step_time, 0.0);
        Some(Lut { axes, data, params, l_des0, inv_dx })
    }

    /// Size of the table values in bytes.
    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(self.data)
    }

    /// Trilinear interpolation of the three channels at a right-stance state; `(values, clamped)`.
    #[inline]
    pub fn interpolate(&self, y: f64, ydot: f64, time_left: f64) -> ([f64; 3], bool) {
        let (i, u, c0) = bracket(self.axes[0], self.inv_dx[0], y);
        let (j, v, c1) = bracket(self.axes[1], self.inv_dx[1], ydot);
        let (k, w, c2) = bracket(self.axes[2], self.inv_dx[2], time_left);
        let (n1, n2) = (self.axes[1].len(), self.axes[2].len());
        let nc = CHANNELS.len();
        let mut out = [0.0; 3];
        for (di, wi) in [(0, 1.0 - u), (1, u)] {
            for (dj, wj) in [(0, 1.0 - v), (1, v)] {
                for (dk, wk) in [(0, 1.0 - w), (1, w)] {
                    let wgt = wi * wj * wk;
                    // checked arithmetic and `get` keep this panic-free even on a malformed view
                    let base = i
                        .checked_add(di)
                        .and_then(|x| x.checked_mul(n1)?.checked_add(j.checked_add(dj)?))
                        .and_then(|x| x.checked_mul(n2)?.checked_add(k.checked_add(dk)?))
                        .and_then(|x| x.checked_mul(nc));
                    if let Some(s) = base.and_then(|b| self.data.get(b..b.checked_add(nc)?)) {
                        for (o, v) in out.iter_mut().zip(s) {
                            *o += wgt * v;
                        }
                    }
                }
            }
        }
        (out, c0 || c1 || c2)
    }
}

/// The `lut` method. Allocation-free; NaN/inf inputs give an error; inputs outside the table
/// are clamped and reported.
pub fn lut(t: &Lut<'_>, q: &Query) -> Result<Placement, Fault> {
    check(q)?;
    let (y, yd, vy, s) = mirror(q);
    let ([l1, l2, lm], clamped) = t.interpolate(y, yd, q.time_left);
    let p = &t.params;
    let ld = t.l_des0 - p.mass * p.h_bar * vy;
    let y_des = solve_line(p.y1, p.y2, l1, l2, ld)?;
    Ok(Placement { y_des: s * y_des, l_pred: s * lm, l_des: s * ld, clamped })
}
