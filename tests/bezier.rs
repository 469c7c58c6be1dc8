//! Bezier identities and grid interpolation.
use mtc::bezier::{derivative_coeffs, eval, BezierSet, Eval};
use mtc::interp::{weights_1d, weights_2d};

fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Direct sum of the definition, independent of the de Casteljau code under test.
fn direct(a: &[f64], s: f64) -> f64 {
    let m = a.len() - 1;
    (0..=m).map(|j| a[j] * binom(m, j) * s.powi(j as i32) * (1.0 - s).powi((m - j) as i32)).sum()
}

const A: [f64; 6] = [0.3, -1.2, 2.5, 0.7, -0.4, 1.9];

#[test]
fn end_points_are_first_and_last_coefficients() {
    assert_eq!(eval(&A, 0.0).y, A[0]);
    assert!((eval(&A, 1.0).y - A[5]).abs() < 1e-15);
}

#[test]
fn value_matches_definition() {
    for k in 0..=20 {
        let s = k as f64 / 20.0;
        assert!((eval(&A, s).y - direct(&A, s)).abs() < 1e-12, "s={s}");
    }
}

#[test]
fn derivative_is_degree_m_minus_1_curve_of_scaled_differences() {
    let mut d = [0.0; 5];
    assert_eq!(derivative_coeffs(&A, &mut d), 5);
    let mut dd = [0.0; 4];
    derivative_coeffs(&d, &mut dd);
    for k in 0..=10 {
        let s = k as f64 / 10.0;
        let e = eval(&A, s);
        assert!((e.d1 - direct(&d, s)).abs() < 1e-12);
        assert!((e.d2 - direct(&dd, s)).abs() < 1e-11);
        // and against central differences of the definition
        let h = 1e-5;
        let fd = (direct(&A, s + h) - direct(&A, s - h)) / (2.0 * h);
        assert!((e.d1 - fd).abs() < 1e-6);
    }
}

#[test]
fn time_derivatives_scale_with_step_time() {
    let set = BezierSet::new(&A, 1, 5).unwrap();
    let mut out = [Eval::default(); 1];
    assert!(set.eval_into(0.3, 0.4, &mut out));
    let e = eval(&A, 0.3);
    assert!((out[0].d1 - e.d1 / 0.4).abs() < 1e-12);
    assert!((out[0].d2 - e.d2 / 0.16).abs() < 1e-10);
    assert!(BezierSet::new(&A, 2, 5).is_none());
}

#[test]
fn grid_weights_clamp_and_interpolate() {
    let ax = [-1.0, 0.0, 0.5, 1.0];
    let w = weights_1d(&ax, 0.25);
    assert_eq!((w.index[0], w.index[1]), (1, 2));
    assert!((w.weight[1] - 0.5).abs() < 1e-15 && !w.clamped);
    let w = weights_1d(&ax, 3.0);
    assert!(w.clamped && w.index[1] == 3 && w.weight[1] == 1.0);
    let w = weights_1d(&ax, -3.0);
    assert!(w.clamped && w.index[0] == 0 && w.weight[0] == 1.0);
    let ay = [-0.4, 0.0, 0.4];
    let w = weights_2d(&ax, &ay, 0.75, 0.2);
    // f(x, y) = 2x + 3y is reproduced exactly by bilinear weights
    let f = |i: usize| 2.0 * ax[i / 3] + 3.0 * ay[i % 3];
    let v: f64 = (0..4).map(|k| w.weight[k] * f(w.index[k])).sum();
    assert!((v - (1.5 + 0.6)).abs() < 1e-12 && !w.clamped);
    let w = weights_2d(&ax, &ay, 0.75, 9.0);
    assert!(w.clamped);
}
