//! Least-squares Bezier fitting: exact for polynomials of degree <= M, end constraints hold,
//! residuals are reported, degenerate inputs are refused.
use mtc::bezier::eval;
use mtc_tools::bezier_fit::{fit, Ends};

/// A polynomial in the power basis (independent of the Bernstein code under test).
fn poly(c: &[f64], s: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, a| acc * s + a)
}

fn phases(n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 / (n - 1) as f64).collect()
}

#[test]
fn polynomials_up_to_degree_m_are_fitted_exactly() {
    let s = phases(21);
    for m in 1..=8 {
        for p in 0..=m {
            let c: Vec<f64> = (0..=p).map(|k| ((k * 7 + m) % 5) as f64 - 1.7).collect();
            let y: Vec<f64> = s.iter().map(|&x| poly(&c, x)).collect();
            let f = fit(&s, &y, m, Ends::default()).unwrap();
            assert!(f.rms < 1e-10, "m={m} p={p} rms={}", f.rms);
            // the fitted curve reproduces the polynomial between the samples too
            for k in 0..=37 {
                let x = k as f64 / 37.0;
                assert!((eval(&f.coeffs, x).y - poly(&c, x)).abs() < 1e-9, "m={m} p={p} s={x}");
            }
        }
    }
}

#[test]
fn known_bezier_is_recovered() {
    let a = [0.3, -1.2, 2.5, 0.7, -0.4, 1.9];
    let s = phases(15);
    let y: Vec<f64> = s.iter().map(|&x| eval(&a, x).y).collect();
    let f = fit(&s, &y, 5, Ends::default()).unwrap();
    for (u, v) in f.coeffs.iter().zip(&a) {
        assert!((u - v).abs() < 1e-10);
    }
}

#[test]
fn end_constraints_hold_and_cost_residual() {
    // a degree-4 polynomial fitted at degree 2: not exact, so constraints change the result
    let s = phases(30);
    let c = [0.2, 1.0, -3.0, 2.0, 1.5];
    let y: Vec<f64> = s.iter().map(|&x| poly(&c, x)).collect();
    let free = fit(&s, &y, 2, Ends::default()).unwrap();
    let ends = Ends { start: Some(y[0]), end: Some(*y.last().unwrap()) };
    let fixed = fit(&s, &y, 2, ends).unwrap();
    assert_eq!(fixed.coeffs[0], y[0]);
    assert_eq!(fixed.coeffs[2], *y.last().unwrap());
    assert!((eval(&fixed.coeffs, 1.0).y - y[29]).abs() < 1e-12);
    assert!(free.rms > 1e-3, "the free fit is not exact");
    assert!(fixed.rms >= free.rms - 1e-15, "constraints cannot lower the least-squares residual");
    // only the start fixed
    let one = fit(&s, &y, 3, Ends { start: Some(5.0), end: None }).unwrap();
    assert_eq!(one.coeffs[0], 5.0);
    // the residual is the RMS of the misfit, recomputed here from the definition
    let rms = (s.iter().zip(&y).map(|(&x, v)| (eval(&free.coeffs, x).y - v).powi(2)).sum::<f64>() / 30.0).sqrt();
    assert!((rms - free.rms).abs() < 1e-12);
}

#[test]
fn constrained_fit_is_exact_when_constraints_agree_with_data() {
    let s = phases(11);
    let c = [1.0, -2.0, 0.5, 3.0];
    let y: Vec<f64> = s.iter().map(|&x| poly(&c, x)).collect();
    let f = fit(&s, &y, 5, Ends { start: Some(y[0]), end: Some(y[10]) }).unwrap();
    assert!(f.rms < 1e-10, "{}", f.rms);
}

#[test]
fn degenerate_inputs_are_refused() {
    let s = [0.0, 0.5, 0.5, 1.0];
    let y = [1.0, 2.0, 2.0, 3.0];
    assert!(fit(&s, &y, 5, Ends::default()).unwrap_err().contains("distinct sample phases"));
    assert!(fit(&s, &y[..3], 2, Ends::default()).unwrap_err().contains("4 phases but 3 values"));
    assert!(fit(&[0.0, 1.5], &[1.0, 2.0], 1, Ends::default()).unwrap_err().contains("outside [0, 1]"));
    assert!(fit(&[0.0, 1.0], &[f64::NAN, 2.0], 1, Ends::default()).unwrap_err().contains("not finite"));
    // with both ends fixed, samples at the ends say nothing about the inner coefficients:
    // 3 distinct phases (one inside) cannot determine the 3 free ones of degree 4
    let e = fit(&[0.0, 0.5, 1.0], &[1.0, 0.0, 1.0], 4, Ends { start: Some(1.0), end: Some(1.0) }).unwrap_err();
    assert!(e.contains("rank-deficient"), "{e}");
    // but 3 inner phases do
    assert!(fit(&[0.0, 0.25, 0.5, 0.75, 1.0], &[1.0, 0.5, 0.0, 0.5, 1.0], 4, Ends { start: Some(1.0), end: Some(1.0) }).is_ok());
}
