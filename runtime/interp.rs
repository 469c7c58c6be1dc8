//! Linear interpolation across a gait library's velocity grid (1-D, or bilinear 2-D), clamped
//! at the edges. The result is a short list of (gait index, weight) pairs, allocation-free, that
//! the caller uses to blend coefficient matrices: `a = Σ_k w_k a_k`.

/// At most four (index, weight) pairs; weights sum to 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Gait indices into the library's row-major grid (last axis fastest).
    pub index: [usize; 4],
    /// Weights, one per index.
    pub weight: [f64; 4],
    /// How many pairs are used.
    pub len: usize,
    /// True when a query coordinate lay outside the grid and was clamped.
    pub clamped: bool,
}

/// Bracket of `x` on a strictly increasing axis: `(i, t)` with `x ≈ (1-t) v[i] + t v[i+1]`,
/// clamped to the ends; `clamped` is set when `x` was outside. A single-point axis gives `(0, 0)`.
pub fn bracket(axis: &[f64], x: f64) -> (usize, f64, bool) {
    let n = axis.len();
    let (Some(&first), Some(&last)) = (axis.first(), axis.last()) else {
        return (0, 0.0, false);
    };
    if n == 1 {
        return (0, 0.0, x != first);
    }
    if x.is_nan() || x <= first {
        return (0, 0.0, x.is_nan() || x < first);
    }
    if x >= last {
        return (n - 2, 1.0, x > last);
    }
    let at = |k: usize| axis.get(k).copied().unwrap_or(f64::NAN);
    let mut i = 0;
    while i + 2 < n && x >= at(i + 1) {
        i += 1;
    }
    (i, (x - at(i)) / (at(i + 1) - at(i)), false)
}

/// Weights on a 1-D grid.
pub fn weights_1d(axis: &[f64], x: f64) -> Weights {
    let (i, t, clamped) = bracket(axis, x);
    let j = (i + 1).min(axis.len().saturating_sub(1));
    Weights { index: [i, j, 0, 0], weight: [1.0 - t, t, 0.0, 0.0], len: 2, clamped }
}

/// Bilinear weights on a 2-D grid, row-major with `ay` the fast axis (index = ix * ay.len() + iy).
pub fn weights_2d(ax: &[f64], ay: &[f64], x: f64, y: f64) -> Weights {
    let (i, t, cx) = bracket(ax, x);
    let (j, u, cy) = bracket(ay, y);
    let i1 = (i + 1).min(ax.len().saturating_sub(1));
    let j1 = (j + 1).min(ay.len().saturating_sub(1));
    let ny = ay.len();
    Weights {
        index: [i * ny + j, i * ny + j1, i1 * ny + j, i1 * ny + j1],
        weight: [(1.0 - t) * (1.0 - u), (1.0 - t) * u, t * (1.0 - u), t * u],
        len: 4,
        clamped: cx || cy,
    }
}

/// Blends equally long slices: `out = Σ_k w_k src(index_k)`. `src` maps a gait index to its data.
pub fn blend<'a>(w: &Weights, mut src: impl FnMut(usize) -> &'a [f64], out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    for (&i, &wk) in w.index.iter().zip(&w.weight).take(w.len) {
        if wk == 0.0 {
            continue;
        }
        for (o, v) in out.iter_mut().zip(src(i)) {
            *o += wk * v;
        }
    }
}
