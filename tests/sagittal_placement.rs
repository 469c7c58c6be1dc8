//! The sagittal ALIP placement (`mtc::controller::walk::sagittal_placement`) against a forward
//! Euler integration of the constant-height ALIP (`ẋ = L/(m H)`, `L̇ = m g x`, DESIGN.md): the
//! rest of this step, the switch to the new contact (`x⁺ = x⁻ - p`, `L⁺ = L⁻`), the next step;
//! `L` at its end must be the desired one.
use mtc::controller::walk::sagittal_placement;

const M: f64 = 31.9;
const G: f64 = 9.81;

/// Euler steps of the constant-height ALIP over `t` (s) from `(x, L)`.
fn integrate(mut x: f64, mut l: f64, h: f64, t: f64) -> (f64, f64) {
    let n = 200_000;
    let dt = t / n as f64;
    for _ in 0..n {
        let (dx, dl) = (l / (M * h), M * G * x);
        x += dt * dx;
        l += dt * dl;
    }
    (x, l)
}

fn l_end(x: f64, l: f64, h: f64, time_left: f64, period: f64, p: f64) -> f64 {
    let (xm, lm) = integrate(x, l, h, time_left);
    integrate(xm - p, lm, h, period).1
}

#[test]
fn the_next_step_ends_at_the_desired_momentum() {
    let h = 0.9;
    for &(x, l, time_left, period, l_des) in &[
        (0.0, 0.0, 0.2, 0.39, 0.0),
        (0.05, 2.0, 0.3, 0.39, 0.0),
        (-0.03, -4.0, 0.1, 0.4, 0.0),
        (0.1, 15.0, 0.25, 0.39, 14.0), // walking at about 0.5 m/s (m H v)
        (0.0, 5.0, 0.0, 0.35, -3.0),
    ] {
        let p = sagittal_placement(x, l, h, M, time_left, period, l_des).expect("finite input");
        let got = l_end(x, l, h, time_left, period, p);
        assert!((got - l_des).abs() < 0.01, "x {x} L {l} t {time_left}: p {p} ends at L {got}, not {l_des}");
    }
}

#[test]
fn moving_forward_steps_forward_and_at_rest_in_place() {
    let rest = sagittal_placement(0.0, 0.0, 0.9, M, 0.2, 0.39, 0.0).expect("finite");
    assert!(rest.abs() < 1e-12, "{rest}");
    let fwd = sagittal_placement(0.0, 3.0, 0.9, M, 0.2, 0.39, 0.0).expect("finite");
    let back = sagittal_placement(0.0, -3.0, 0.9, M, 0.2, 0.39, 0.0).expect("finite");
    assert!(fwd > 0.0 && back < 0.0, "{fwd} {back}");
}

#[test]
fn non_finite_input_is_none() {
    assert!(sagittal_placement(f64::NAN, 0.0, 0.9, M, 0.2, 0.39, 0.0).is_none());
    assert!(sagittal_placement(0.0, f64::INFINITY, 0.9, M, 0.2, 0.39, 0.0).is_none());
    assert!(sagittal_placement(0.0, 0.0, 0.9, M, 0.2, 0.0, 0.0).is_none());
}
