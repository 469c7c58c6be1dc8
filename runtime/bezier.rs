//! FROST Bezier curves: `y(s) = Σ_j a_j C(M,j) s^j (1-s)^(M-j)`, phase `s ∈ [0, 1]`.
//!
//! Time derivatives use `ds/dt = 1/T` (T the step time): `ẏ = y'(s)/T`, `ÿ = y''(s)/T²`.
//! Everything here is allocation-free (stack buffers of [`MAX_DEGREE`]` + 1`), for the 2 kHz loop.

/// Highest degree the runtime evaluates.
pub const MAX_DEGREE: usize = 20;

/// Value and first and second derivative of one output.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Eval {
    /// y
    pub y: f64,
    /// first derivative (per phase, or per second after [`Eval::in_time`])
    pub d1: f64,
    /// second derivative
    pub d2: f64,
}

impl Eval {
    /// Converts phase derivatives to time derivatives for a step of duration `t_step` seconds.
    pub fn in_time(self, t_step: f64) -> Eval {
        Eval { y: self.y, d1: self.d1 / t_step, d2: self.d2 / (t_step * t_step) }
    }
}

/// Bernstein basis of degree `m` at `s` into `out[..=m]`: `out[j] = C(m,j) s^j (1-s)^(m-j)`.
/// De Casteljau's triangle, so no binomials and no powers. `m` above [`MAX_DEGREE`] is taken as
/// `MAX_DEGREE` (the buffer's size; [`eval`] refuses such curves before calling this).
#[expect(clippy::indexing_slicing, reason = "de Casteljau on a [_; MAX_DEGREE + 1] buffer, indices 0..=m with m clamped to MAX_DEGREE")]
pub fn bernstein(m: usize, s: f64, out: &mut [f64; MAX_DEGREE + 1]) {
    let m = m.min(MAX_DEGREE);
    out[0] = 1.0;
    let u = 1.0 - s;
    for k in 1..=m {
        out[k] = s * out[k - 1];
        for j in (1..k).rev() {
            out[j] = u * out[j] + s * out[j - 1];
        }
        out[0] *= u;
    }
}

/// Evaluates one curve with coefficients `a` (degree `a.len() - 1`) at phase `s`:
/// value and first and second derivatives with respect to `s`. `s` is not clamped.
/// Returns NaN fields when `a` is empty or longer than `MAX_DEGREE + 1`.
#[expect(clippy::indexing_slicing, reason = "j + 2 <= m = a.len() - 1 <= MAX_DEGREE, checked at the top")]
pub fn eval(a: &[f64], s: f64) -> Eval {
    if a.is_empty() || a.len() > MAX_DEGREE + 1 {
        return Eval { y: f64::NAN, d1: f64::NAN, d2: f64::NAN };
    }
    let m = a.len() - 1;
    let mut b = [0.0; MAX_DEGREE + 1];
    bernstein(m, s, &mut b);
    let y = (0..=m).map(|j| a[j] * b[j]).sum();
    let d1 = if m >= 1 {
        bernstein(m - 1, s, &mut b);
        m as f64 * (0..m).map(|j| (a[j + 1] - a[j]) * b[j]).sum::<f64>()
    } else {
        0.0
    };
    let d2 = if m >= 2 {
        bernstein(m - 2, s, &mut b);
        (m * (m - 1)) as f64 * (0..m - 1).map(|j| (a[j + 2] - 2.0 * a[j + 1] + a[j]) * b[j]).sum::<f64>()
    } else {
        0.0
    };
    Eval { y, d1, d2 }
}

/// Coefficients of the derivative curve (degree M-1): `out[j] = M (a[j+1] - a[j])`.
/// Returns the number written (`a.len() - 1`, or 0 for a constant, or 0 and nothing written
/// when `out` is shorter than `a.len() - 1`).
pub fn derivative_coeffs(a: &[f64], out: &mut [f64]) -> usize {
    let m = a.len().saturating_sub(1);
    if out.len() < m {
        return 0;
    }
    for (o, (x1, x0)) in out.iter_mut().zip(a.iter().skip(1).zip(a)) {
        *o = m as f64 * (x1 - x0);
    }
    m
}

/// A set of outputs sharing one degree: a row-major `n_out x (degree + 1)` coefficient matrix.
#[derive(Debug, Clone, Copy)]
pub struct BezierSet<'a> {
    /// Row-major coefficients, `n_out * (degree + 1)` long.
    pub coeffs: &'a [f64],
    /// Number of outputs (rows).
    pub n_out: usize,
    /// Degree M (columns - 1).
    pub degree: usize,
}

impl<'a> BezierSet<'a> {
    /// Wraps a row-major matrix; `None` when the length does not match or the degree is too high.
    pub fn new(coeffs: &'a [f64], n_out: usize, degree: usize) -> Option<Self> {
        (coeffs.len() == n_out * (degree + 1) && degree <= MAX_DEGREE).then_some(BezierSet { coeffs, n_out, degree })
    }

    /// Row `i` of the coefficient matrix; empty when `i >= n_out` (so [`eval`] gives NaN).
    pub fn row(&self, i: usize) -> &'a [f64] {
        let c = self.degree + 1;
        self.coeffs.get(i * c..(i + 1) * c).unwrap_or(&[])
    }

    /// Evaluates every output at phase `s` (clamped to [0, 1]) with time derivatives for a step of
    /// `t_step` seconds, into `out[..n_out]`. Returns `false` (and writes nothing) when `out` is too
    /// short or `t_step` is not a finite positive time; a NaN `s` gives NaN values.
    pub fn eval_into(&self, s: f64, t_step: f64, out: &mut [Eval]) -> bool {
        if out.len() < self.n_out || !(t_step.is_finite() && t_step > 0.0) {
            return false;
        }
        let s = s.clamp(0.0, 1.0);
        for (i, o) in out.iter_mut().take(self.n_out).enumerate() {
            *o = eval(self.row(i), s).in_time(t_step);
        }
        true
    }
}
