//! Sagittal time-varying ALIP model (eq. newALIP) and its exact zero-order-hold discretization.
//!
//! State `x = [θ_c, L]` (rad, N m s), input `τ` (N m, stance ankle torque about the contact):
//! `θ̇_c = L / (m r_c(t)²)`, `L̇ = m g r_c θ_c + τ`. Per MPC interval `r_c` is frozen at the
//! interval midpoint and the LTI system is discretized exactly: with `w² = g / r`,
//! `A_c² = w² I`, so `A = cosh(w dt) I + sinh(w dt)/w A_c`, `b = [(cosh − 1)/(w² m r²), sinh/w]`.
//! The generated C (codegen/mtc_codegen/alip.py) uses the same formulas; tests compare them.

/// Continuous-time right-hand side of eq. newALIP: `[θ̇_c, L̇]`.
pub fn rhs(x: [f64; 2], tau: f64, r_c: f64, m: f64, g: f64) -> [f64; 2] {
    [x[1] / (m * r_c * r_c), m * g * r_c * x[0] + tau] // eq. newALIP
}

/// Exact ZOH of eq. newALIP with `r_c` frozen over `dt` (s): `(A, b)`, `A` row-major.
pub fn zoh(r_c: f64, dt: f64, m: f64, g: f64) -> ([[f64; 2]; 2], [f64; 2]) {
    let w = (g / r_c).sqrt();
    let e = (w * dt).exp();
    let (ch, sh) = (0.5 * (e + 1.0 / e), 0.5 * (e - 1.0 / e));
    let mr2 = m * r_c * r_c;
    let a = [[ch, sh / w / mr2], [sh / w * m * g * r_c, ch]];
    let b = [(ch - 1.0) / (w * w * mr2), sh / w];
    (a, b)
}
