//! Least-squares fitting of sampled trajectories to FROST Bezier curves of degree M (offline).
//!
//! Given samples `(s_k, y_k)`, `s_k ∈ [0, 1]`, find `a ∈ R^(M+1)` minimizing `Σ_k (B(s_k) a - y_k)²`
//! with `B_j(s) = C(M,j) s^j (1-s)^(M-j)`, optionally subject to end-point constraints
//! `y(0) = y_0` and/or `y(1) = y_1`. Because `B(0) = e_0` and `B(1) = e_M`, the constraints fix
//! `a_0` and `a_M`: the null space of the constraint matrix is spanned by the free coefficients,
//! so the constrained problem is solved exactly by eliminating them (the null-space method)
//! and solving the reduced least-squares problem by SVD. Polynomials of degree <= M are fitted
//! exactly (the Bernstein polynomials span them).
use crate::bezier::{bernstein, MAX_DEGREE};
use nalgebra::{DMatrix, DVector};

/// Result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Bezier coefficients `a_0 ..= a_M`.
    pub coeffs: Vec<f64>,
    /// RMS residual `sqrt(mean((y(s_k) - y_k)²))` over the samples.
    pub rms: f64,
}

/// Optional fixed end values.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Ends {
    /// Value at s = 0, when fixed.
    pub start: Option<f64>,
    /// Value at s = 1, when fixed.
    pub end: Option<f64>,
}

/// Fits `y` sampled at phases `s` with a degree-`degree` Bezier curve. Errors when the inputs
/// are inconsistent, not finite, or there are too few distinct samples for the free coefficients.
pub fn fit(s: &[f64], y: &[f64], degree: usize, ends: Ends) -> Result<Fit, String> {
    if s.len() != y.len() {
        return Err(format!("{} phases but {} values", s.len(), y.len()));
    }
    if degree > MAX_DEGREE {
        return Err(format!("degree {degree} above the maximum {MAX_DEGREE}"));
    }
    if let Some(k) = s.iter().chain(y).position(|x| !x.is_finite()) {
        return Err(format!("sample {} is not finite", k % s.len().max(1)));
    }
    if let Some(k) = s.iter().position(|x| !(0.0..=1.0).contains(x)) {
        return Err(format!("sample {k}: phase {} outside [0, 1]", s[k]));
    }
    let m = degree;
    if m == 0 && ends.start.is_some() && ends.end.is_some() && ends.start != ends.end {
        return Err("degree 0 cannot take different start and end values".into());
    }
    // fixed coefficients (a_0, a_M) and the free ones
    let mut fixed: Vec<Option<f64>> = vec![None; m + 1];
    if let Some(v) = ends.start {
        fixed[0] = Some(v);
    }
    if let Some(v) = ends.end {
        fixed[m] = Some(v);
    }
    let free: Vec<usize> = (0..=m).filter(|&j| fixed[j].is_none()).collect();
    let mut distinct: Vec<f64> = s.to_vec();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    if distinct.len() < free.len() {
        return Err(format!(
            "{} distinct sample phases cannot determine {} free coefficients of degree {m}",
            distinct.len(),
            free.len()
        ));
    }
    let n = s.len();
    let mut b = [0.0; MAX_DEGREE + 1];
    let mut a_red = DMatrix::<f64>::zeros(n, free.len());
    let mut rhs = DVector::<f64>::zeros(n);
    for k in 0..n {
        bernstein(m, s[k], &mut b);
        let mut r = y[k];
        for j in 0..=m {
            if let Some(v) = fixed[j] {
                r -= b[j] * v;
            }
        }
        rhs[k] = r;
        for (c, &j) in free.iter().enumerate() {
            a_red[(k, c)] = b[j];
        }
    }
    let mut coeffs: Vec<f64> = fixed.iter().map(|f| f.unwrap_or(0.0)).collect();
    if !free.is_empty() {
        let svd = a_red.svd(true, true);
        let smax = svd.singular_values.max();
        let smin = svd.singular_values.min();
        if smin.is_nan() || smin <= 1e-12 * smax.max(1e-300) {
            return Err(format!("samples do not determine a degree-{m} curve (rank-deficient)"));
        }
        let z = svd.solve(&rhs, 0.0).map_err(|e| format!("least-squares solve failed: {e}"))?;
        for (c, &j) in free.iter().enumerate() {
            coeffs[j] = z[c];
        }
    }
    let mut ss = 0.0;
    for k in 0..n {
        bernstein(m, s[k], &mut b);
        let v: f64 = (0..=m).map(|j| b[j] * coeffs[j]).sum();
        ss += (v - y[k]).powi(2);
    }
    let rms = if n > 0 { (ss / n as f64).sqrt() } else { 0.0 };
    Ok(Fit { coeffs, rms })
}
