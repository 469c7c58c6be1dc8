//! Bezier identities and grid interpolation.
use mtc::bezier::{bernstein, derivative_coeffs, eval, BezierSet, Eval, MAX_DEGREE};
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
    // the scaled differences, written out here rather than taken from the code under test
    let want = [5.0 * (-1.2 - 0.3), 5.0 * (2.5 + 1.2), 5.0 * (0.7 - 2.5), 5.0 * (-0.4 - 0.7), 5.0 * (1.9 + 0.4)];
    for j in 0..5 {
        assert!((d[j] - want[j]).abs() < 1e-12, "d[{j}] = {} vs {}", d[j], want[j]);
    }
    let mut dd = [0.0; 4];
    assert_eq!(derivative_coeffs(&d, &mut dd), 4);
    for k in 0..=10 {
        let s = k as f64 / 10.0;
        let e = eval(&A, s);
        assert!((e.d1 - direct(&d, s)).abs() < 1e-12);
        assert!((e.d2 - direct(&dd, s)).abs() < 1e-11);
        // and against central differences of the definition
        let h = 1e-5;
        let fd = (direct(&A, s + h) - direct(&A, s - h)) / (2.0 * h);
        assert!((e.d1 - fd).abs() < 1e-6);
        let h = 1e-4;
        let fdd = (direct(&A, s + h) - 2.0 * direct(&A, s) + direct(&A, s - h)) / (h * h);
        assert!((e.d2 - fdd).abs() < 1e-4, "s={s}: d2 {} vs {}", e.d2, fdd);
    }
}

#[test]
fn bad_shapes_and_inputs_give_values_not_panics() {
    // too long a curve, empty curve: NaN
    assert!(eval(&[1.0; MAX_DEGREE + 2], 0.5).y.is_nan());
    assert!(eval(&[], 0.5).d1.is_nan());
    // NaN phase: NaN values
    assert!(eval(&A, f64::NAN).y.is_nan());
    // a degree above the buffer is capped, not an out-of-bounds write
    let mut b = [0.0; MAX_DEGREE + 1];
    bernstein(MAX_DEGREE + 5, 0.5, &mut b);
    assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    // a short output buffer: nothing written
    let mut d = [7.0; 3];
    assert_eq!(derivative_coeffs(&A, &mut d), 0);
    assert_eq!(d, [7.0; 3]);
    // a row past the end is empty (its evaluation NaN)
    let set = BezierSet::new(&A, 1, 5).unwrap();
    assert!(set.row(1).is_empty() && eval(set.row(1), 0.5).y.is_nan());
    // step time zero, negative, NaN or infinite: refused
    let mut out = [Eval::default(); 1];
    for t in [0.0, -0.4, f64::NAN, f64::INFINITY] {
        assert!(!set.eval_into(0.3, t, &mut out), "t_step {t}");
    }
    assert_eq!(out[0], Eval::default());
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

/// The phase is clamped to [0, 1] before evaluation (a late impact holds the end of the step,
/// it does not extrapolate the curves): `eval_into` at 1.2 equals it at 1.0, at -0.3 at 0.0,
/// and both ends are A's end coefficients (where the unclamped curve would be far off).
#[test]
fn eval_into_clamps_the_phase_to_the_step() {
    let set = BezierSet::new(&A, 1, 5).unwrap();
    let at = |s: f64| {
        let mut out = [Eval::default(); 1];
        assert!(set.eval_into(s, 0.4, &mut out));
        out[0]
    };
    assert_eq!(at(1.2), at(1.0));
    assert_eq!(at(7.0), at(1.0));
    assert_eq!(at(-0.3), at(0.0));
    assert!((at(1.2).y - A[5]).abs() < 1e-12 && (at(-0.3).y - A[0]).abs() < 1e-12);
    // the unclamped curve really is elsewhere there (so the equalities above test the clamp)
    assert!((direct(&A, 1.2) - A[5]).abs() > 0.1 && (direct(&A, -0.3) - A[0]).abs() > 0.1);
    // derivatives are the end derivatives: y'(1) = 5 (a5 - a4), per second / 0.4
    assert!((at(1.2).d1 - 5.0 * (1.9 + 0.4) / 0.4).abs() < 1e-9);
}

/// Low degrees, where the derivative terms switch on (degree 0: none, 1: d1, 2: d2), and the
/// highest degree the runtime evaluates (MAX_DEGREE = 20), against the definition.
#[test]
fn degrees_zero_one_two_and_the_maximum() {
    let c = eval(&[0.7], 0.3);
    assert_eq!((c.y, c.d1, c.d2), (0.7, 0.0, 0.0));
    // y = (1-s) a0 + s a1: y' = a1 - a0, y'' = 0
    let l = eval(&[0.5, 2.0], 0.25);
    assert!((l.y - (0.75 * 0.5 + 0.25 * 2.0)).abs() < 1e-15 && (l.d1 - 1.5).abs() < 1e-15 && l.d2 == 0.0, "{l:?}");
    // y = (1-s)^2 a0 + 2 s (1-s) a1 + s^2 a2: y' = 2 ((1-s)(a1-a0) + s(a2-a1)), y'' = 2 (a2 - 2 a1 + a0)
    let (a0, a1, a2, s) = (1.0, -1.0, 4.0, 0.4);
    let q = eval(&[a0, a1, a2], s);
    let y = (1.0 - s) * (1.0 - s) * a0 + 2.0 * s * (1.0 - s) * a1 + s * s * a2;
    assert!((q.y - y).abs() < 1e-14 && (q.d1 - 2.0 * ((1.0 - s) * (a1 - a0) + s * (a2 - a1))).abs() < 1e-14, "{q:?}");
    assert!((q.d2 - 2.0 * (a2 - 2.0 * a1 + a0)).abs() < 1e-13, "{q:?}");
    // degree 20 (21 coefficients) is evaluated, 21 is refused
    let a: Vec<f64> = (0..=MAX_DEGREE).map(|j| ((j * 7) % 5) as f64 - 1.5).collect();
    for k in 0..=10 {
        let s = k as f64 / 10.0;
        assert!((eval(&a, s).y - direct(&a, s)).abs() < 1e-10, "degree 20 at s={s}");
    }
    assert!(BezierSet::new(&a, 1, MAX_DEGREE).is_some());
    assert!(BezierSet::new(&[0.0; MAX_DEGREE + 2], 1, MAX_DEGREE + 1).is_none());
    // derivative coefficients of a constant: none; into an exactly long enough buffer: written
    let mut d = [9.0; 2];
    assert_eq!(derivative_coeffs(&[3.0], &mut d), 0);
    assert_eq!(derivative_coeffs(&[1.0, 2.0, 4.0], &mut d), 2);
    assert_eq!(d, [2.0 * 1.0, 2.0 * 2.0]);
}

/// A set of several outputs: row `i` is the `i`-th block of `degree + 1` coefficients, each
/// output evaluated with its own row, an output buffer exactly `n_out` long is enough.
#[test]
fn sets_of_several_outputs_use_their_own_rows() {
    let coeffs = [0.0, 1.0, 2.0, 10.0, 10.0, -10.0, 5.0, 4.0, 3.0];
    let set = BezierSet::new(&coeffs, 3, 2).unwrap();
    assert_eq!(set.row(1), &coeffs[3..6]);
    assert_eq!(set.row(2), &coeffs[6..9]);
    let mut out = [Eval::default(); 3];
    assert!(set.eval_into(0.3, 0.5, &mut out));
    for (i, o) in out.iter().enumerate() {
        let r = &coeffs[3 * i..3 * i + 3];
        assert!((o.y - direct(r, 0.3)).abs() < 1e-14, "output {i}: {} vs {}", o.y, direct(r, 0.3));
    }
    let mut short = [Eval::default(); 2];
    assert!(!set.eval_into(0.3, 0.5, &mut short), "a buffer shorter than n_out is refused");
    assert!(BezierSet::new(&coeffs, 2, 2).is_none() && BezierSet::new(&coeffs, 3, 3).is_none());
}
