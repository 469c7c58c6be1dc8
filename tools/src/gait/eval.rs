//! Evaluating a loaded library at a commanded velocity and phase, allocation-free (for the
//! 2 kHz loop): blend the coefficient matrices of the neighbouring grid gaits with the clamped
//! interpolation weights of [`crate::interp`] into a caller-provided buffer, then evaluate the
//! Bezier curves with time derivatives (`d/dt = (1/T) d/ds`, T the blended step time).
//!
//! Call [`blend`] when the velocity command changes (or every tick; it is O(outputs x degree)),
//! then [`eval_blended`] per tick. A library loaded through [`super::validate::load`] has
//! consistent shapes; these functions still check buffer sizes and finiteness and report
//! failures as [`EvalError`] instead of panicking.
use super::{GaitLibrary, Stance};
use crate::bezier::{BezierSet, Eval, MAX_DEGREE};
use crate::interp::{weights_1d, weights_2d, Weights};

/// Why an evaluation failed (the caller maps it to its safe action).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalError {
    /// The library has no gaits.
    Empty,
    /// A buffer is shorter than outputs x (degree + 1) (or than the number of outputs).
    BufferTooSmall,
    /// `velocity` has fewer entries than the grid has axes.
    VelocityDims,
    /// A NaN or infinite input (velocity or phase).
    NonFinite,
    /// The Bezier degree exceeds [`MAX_DEGREE`] or gaits differ in shape.
    Shape,
}

/// Blended coefficients for one stance at one velocity (row-major in the caller's buffer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blended {
    /// Number of outputs (rows).
    pub n_out: usize,
    /// Bezier degree M (columns - 1).
    pub degree: usize,
    /// Blended step time T (s).
    pub step_time: f64,
    /// True when the velocity lay outside the grid and was clamped to its edge.
    pub clamped: bool,
}

/// Interpolation weights for `velocity` (one entry per grid axis; extra entries ignored).
pub fn weights(lib: &GaitLibrary, velocity: &[f64]) -> Result<Weights, EvalError> {
    let axes = &lib.grid.axes;
    if velocity.len() < axes.len() {
        return Err(EvalError::VelocityDims);
    }
    if velocity[..axes.len()].iter().any(|v| !v.is_finite()) {
        return Err(EvalError::NonFinite);
    }
    Ok(match axes.len() {
        0 => Weights { index: [0; 4], weight: [1.0, 0.0, 0.0, 0.0], len: 1, clamped: false },
        1 => weights_1d(&axes[0].values, velocity[0]),
        _ => weights_2d(&axes[0].values, &axes[1].values, velocity[0], velocity[1]),
    })
}

/// Blends the `stance` coefficient matrices at `velocity` into `coeffs` (row-major,
/// `n_out * (degree + 1)` used). Clamped at the grid's edges.
pub fn blend(lib: &GaitLibrary, stance: Stance, velocity: &[f64], coeffs: &mut [f64]) -> Result<Blended, EvalError> {
    let g0 = lib.gaits.first().ok_or(EvalError::Empty)?;
    let (n_out, degree) = (g0.domain(stance).outputs.len(), g0.bezier_degree);
    let cols = degree + 1;
    if degree > MAX_DEGREE {
        return Err(EvalError::Shape);
    }
    if coeffs.len() < n_out * cols {
        return Err(EvalError::BufferTooSmall);
    }
    let w = weights(lib, velocity)?;
    let out = &mut coeffs[..n_out * cols];
    out.iter_mut().for_each(|x| *x = 0.0);
    let mut step_time = 0.0;
    for k in 0..w.len {
        let wk = w.weight[k];
        if wk == 0.0 {
            continue;
        }
        let g = lib.gaits.get(w.index[k]).ok_or(EvalError::Shape)?;
        let d = g.domain(stance);
        if g.bezier_degree != degree || d.coefficients.len() != n_out {
            return Err(EvalError::Shape);
        }
        for (i, row) in d.coefficients.iter().enumerate() {
            if row.len() != cols {
                return Err(EvalError::Shape);
            }
            for (o, a) in out[i * cols..(i + 1) * cols].iter_mut().zip(row) {
                *o += wk * a;
            }
        }
        step_time += wk * g.step_time;
    }
    Ok(Blended { n_out, degree, step_time, clamped: w.clamped })
}

/// Evaluates blended coefficients at phase `s` (clamped to [0, 1]) into `out[..n_out]`:
/// value, d/dt and d²/dt² per output.
pub fn eval_blended(b: &Blended, coeffs: &[f64], s: f64, out: &mut [Eval]) -> Result<(), EvalError> {
    if !s.is_finite() {
        return Err(EvalError::NonFinite);
    }
    let n = b.n_out * (b.degree + 1);
    let set = BezierSet::new(coeffs.get(..n).ok_or(EvalError::BufferTooSmall)?, b.n_out, b.degree).ok_or(EvalError::Shape)?;
    if !(b.step_time.is_finite() && b.step_time > 0.0) {
        return Err(EvalError::NonFinite);
    }
    if set.eval_into(s, b.step_time, out) {
        Ok(())
    } else {
        Err(EvalError::BufferTooSmall)
    }
}

/// [`blend`] then [`eval_blended`]: desired outputs of `stance` at `velocity` and phase `s`.
pub fn eval(lib: &GaitLibrary, stance: Stance, velocity: &[f64], s: f64, coeffs: &mut [f64], out: &mut [Eval]) -> Result<Blended, EvalError> {
    let b = blend(lib, stance, velocity, coeffs)?;
    eval_blended(&b, coeffs, s, out)?;
    Ok(b)
}
