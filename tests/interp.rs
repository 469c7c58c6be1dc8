//! Velocity-grid interpolation (runtime/interp.rs) at asymmetric points, against blends
//! computed by hand here: a transposed axis, a swapped weight or a wrong bracket changes the
//! answer (at t = u = 0.5 most of those would not).
use mtc::interp::{blend, bracket, weights_1d, weights_2d, Weights};

/// Weight per gait index (order-free), over a grid of `n` gaits.
fn per_index(w: &Weights, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    for k in 0..w.len {
        out[w.index[k]] += w.weight[k];
    }
    out
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
}

#[test]
fn weights_2d_at_x_0_6_y_0_1_is_the_hand_computed_bilinear_blend() {
    // x axis 0, 1, 2 (slow), y axis 0, 0.5 (fast): index = ix * 2 + iy
    let (ax, ay) = ([0.0, 1.0, 2.0], [0.0, 0.5]);
    let w = weights_2d(&ax, &ay, 0.6, 0.1);
    // t = 0.6 on [0, 1], u = 0.1 / 0.5 = 0.2 on [0, 0.5]:
    // (0,0): 0.4 * 0.8 = 0.32, (0,1): 0.4 * 0.2 = 0.08, (1,0): 0.6 * 0.8 = 0.48, (1,1): 0.6 * 0.2 = 0.12
    let want = [0.32, 0.08, 0.48, 0.12, 0.0, 0.0];
    let got = per_index(&w, 6);
    assert!(close(&got, &want), "weights per gait {got:?}, want {want:?}");
    assert!(!w.clamped);
    // a bilinear function is reproduced exactly: f = 1 + 2x + 3y + 5xy at (0.6, 0.1) = 2.8
    let f: Vec<f64> = (0..6).map(|i| ax[i / 2] * (2.0 + 5.0 * ay[i % 2]) + 1.0 + 3.0 * ay[i % 2]).collect();
    let mut out = [0.0];
    blend(&w, |i| std::slice::from_ref(&f[i]), &mut out);
    assert!((out[0] - 2.8).abs() < 1e-12, "blend {} vs 2.8", out[0]);
}

#[test]
fn weights_2d_on_a_non_square_grid_in_an_inner_cell() {
    // 3 x 4 grid; x = 1.25 in [1, 2] (t = 0.25), y = 0.9 in [0.6, 1.0] (u = 0.75)
    let (ax, ay) = ([0.0, 1.0, 2.0], [0.0, 0.3, 0.6, 1.0]);
    let w = weights_2d(&ax, &ay, 1.25, 0.9);
    let mut want = [0.0; 12];
    want[4 + 2] = 0.75 * 0.25; // (1, 2)
    want[4 + 3] = 0.75 * 0.75; // (1, 3)
    want[8 + 2] = 0.25 * 0.25; // (2, 2)
    want[8 + 3] = 0.25 * 0.75; // (2, 3)
    let got = per_index(&w, 12);
    assert!(close(&got, &want), "weights per gait {got:?}, want {want:?}");
    // clamped on one axis only: y above the grid -> the last column, x still interpolated
    let w = weights_2d(&ax, &ay, 0.6, 7.0);
    let mut want = [0.0; 12];
    want[3] = 0.4;
    want[4 + 3] = 0.6;
    assert!(close(&per_index(&w, 12), &want) && w.clamped);
    let w = weights_2d(&ax, &ay, -3.0, 0.45);
    let mut want = [0.0; 12];
    want[1] = 0.5;
    want[2] = 0.5;
    assert!(close(&per_index(&w, 12), &want) && w.clamped);
}

#[test]
fn weights_1d_and_bracket_off_the_midpoint() {
    let ax = [-1.0, 0.0, 0.5, 1.0];
    // x = 0.1 in [0, 0.5]: t = 0.2
    let (i, t, c) = bracket(&ax, 0.1);
    assert_eq!((i, c), (1, false));
    assert!((t - 0.2).abs() < 1e-15);
    let w = weights_1d(&ax, 0.1);
    assert!(close(&per_index(&w, 4), &[0.0, 0.8, 0.2, 0.0]));
    // on a node: all the weight on it
    let w = weights_1d(&ax, 0.5);
    assert!(close(&per_index(&w, 4), &[0.0, 0.0, 1.0, 0.0]) && !w.clamped);
    // the ends are not clamped, just past them is
    assert!(!bracket(&ax, -1.0).2 && !bracket(&ax, 1.0).2);
    assert!(bracket(&ax, -1.0 - 1e-9).2 && bracket(&ax, 1.0 + 1e-9).2);
    assert!(bracket(&ax, f64::NAN).2);
    // above the grid: the last cell (n - 2) at t = 1, every index inside the grid even where the
    // weight is 0 (callers look every index up: the placer's and the MPC's tables)
    assert_eq!(bracket(&ax, 3.0), (2, 1.0, true));
    assert_eq!(bracket(&ax, 1.0), (2, 1.0, false));
    let w = weights_1d(&ax, 3.0);
    assert_eq!((w.index[0], w.index[1]), (2, 3));
    let w = weights_2d(&ax, &[0.0, 0.5, 1.0], 5.0, 5.0);
    assert!(w.index.iter().take(w.len).all(|&i| i < 12), "{w:?}");
    assert_eq!(w.index, [2 * 3 + 1, 2 * 3 + 2, 3 * 3 + 1, 3 * 3 + 2]);
    // a long axis, x in its last cells: the bracket walks all the way
    let long = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    for (x, i, t) in [(4.5, 4, 0.5), (5.25, 5, 0.25), (3.0, 3, 0.0), (0.75, 0, 0.75)] {
        let (bi, bt, c) = bracket(&long, x);
        assert!(bi == i && (bt - t).abs() < 1e-15 && !c, "x {x}: ({bi}, {bt}), want ({i}, {t})");
    }
    assert_eq!(bracket(&long, 9.0), (5, 1.0, true), "above a 7-point axis: its last cell");
    assert_eq!(bracket(&[0.0, 1.0, 2.0], 9.0), (1, 1.0, true), "above a 3-point axis: its last cell");
    // one-point axis: everything at index 0, clamped unless exactly on it
    assert_eq!(bracket(&[0.3], 0.3), (0, 0.0, false));
    assert_eq!(bracket(&[0.3], 0.4), (0, 0.0, true));
    assert_eq!(bracket(&[], 0.4), (0, 0.0, false));
}

#[test]
fn blend_skips_nothing_but_zero_weights_and_clears_the_output() {
    let w = Weights { index: [0, 2, 1, 0], weight: [0.25, 0.75, 0.0, 0.0], len: 3, clamped: false };
    let data = [[1.0, 10.0], [1e300, f64::NAN], [3.0, -2.0]];
    let mut out = [99.0, 99.0];
    blend(&w, |i| &data[i][..], &mut out);
    // 0.25 [1, 10] + 0.75 [3, -2] = [2.5, 1]; gait 1 has weight 0 and is not read
    assert!(close(&out, &[2.5, 1.0]), "{out:?}");
}
