//! Periodic reduced-order (ALIP) orbit of one right-stance step, for template gaits.
//!
//! Model (eq. newALIP): `θ̇_c = L / (m r_c(t)²)`, `L̇ = m g r_c θ_c + τ`, with r_c(t) a designed
//! Bezier of phase `s = t / T`. Impact (eq. LAplus): the CoM is where it was, seen from the new
//! contact point `P = p_st→sw = [P^x, P^z]`; the angular momentum about the new contact point is
//! conserved through the rigid impact (the ankle cannot deliver an impulse), so
//! `L⁺ = L⁻ + m (P^x ż_c⁻ − P^z ẋ_c⁻)`.
//!
//! Sign note: the paper prints the correction as `+ m (P^z ẋ_c − P^x ż_c)`; with its own
//! `θ̇_c = L / (m r_c²)` (so `L = m (z_c ẋ_c − x_c ż_c)`, positive walking forward) the transfer of
//! angular momentum from contact B to contact A = B + P is `L_A = L_B − m (P × v)_y`, which is the
//! sign used here. The designed orbits make the correction zero at the nominal (the CoM moves
//! along the line `z_c = H + k x_c`, `k = P^z / P^x`, at impact), so they are fixed points of both.
//!
//! Frames: sagittal plane of the heading frame, x forward, z up, origin at the stance contact.
//! `θ_c = atan(x_c / z_c)` (rad), `r_c = |(x_c, z_c)|` (m), L (N m s), τ (N m), t (s).
use crate::bezier;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// What the orbit must do.
#[derive(Debug, Clone)]
pub struct OrbitSpec {
    /// Total mass m (kg).
    pub mass: f64,
    /// Gravity g (m/s²).
    pub g: f64,
    /// Step time T (s).
    pub step_time: f64,
    /// Stance-to-swing contact vector at impact `[P^x, P^z]` (m).
    pub p_st_sw: [f64; 2],
    /// Nominal CoM height H above the stance contact where `x_c = 0` (m).
    pub com_height: f64,
    /// Degree of the r_c Bezier.
    pub degree: usize,
}

/// A periodic orbit.
#[derive(Debug, Clone)]
pub struct Orbit {
    /// r_c Bezier coefficients over phase (m), `degree + 1` of them.
    pub r_c: Vec<f64>,
    /// Sample times (s), 0..T.
    pub t: Vec<f64>,
    /// θ_c at the sample times (rad).
    pub theta_c: Vec<f64>,
    /// L at the sample times (N m s).
    pub l: Vec<f64>,
    /// State just before impact.
    pub minus: State,
    /// State just after impact (about the new contact point).
    pub plus: State,
    /// Max-norm of the periodicity residual `[θ⁺ − θ(0), L⁺ − L(0)]` (rad, N m s).
    pub periodicity: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Reduced-order state with rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// θ_c (rad).
    pub theta_c: f64,
    /// L (N m s).
    pub l: f64,
    /// r_c (m).
    pub r_c: f64,
    /// ṙ_c (m/s).
    pub rdot_c: f64,
    /// θ̇_c (rad/s).
    pub thetadot_c: f64,
}

impl State {
    /// CoM position `[x_c, z_c]` relative to the contact point (m).
    pub fn position(&self) -> [f64; 2] {
        [self.r_c * self.theta_c.sin(), self.r_c * self.theta_c.cos()]
    }
    /// CoM velocity `[ẋ_c, ż_c]` (m/s).
    pub fn velocity(&self) -> [f64; 2] {
        let (s, c) = self.theta_c.sin_cos();
        [self.rdot_c * s + self.r_c * c * self.thetadot_c, self.rdot_c * c - self.r_c * s * self.thetadot_c]
    }
}

/// Reduced-order impact map (eq. LAplus, sign as in the module docs): the state about the new
/// contact point, with `r_c⁺` the geometric distance and `ṙ_c⁺` taken from `rdot_plus` (the
/// designed profile at s = 0).
pub fn impact_map(mass: f64, minus: &State, p: [f64; 2], rdot_plus: f64) -> State {
    let [x, z] = minus.position();
    let [xd, zd] = minus.velocity();
    let (xp, zp) = (x - p[0], z - p[1]);
    let r_plus = xp.hypot(zp);
    // θ⁺ = ±arccos((r⁻ cos θ⁻ − P^z) / r⁺), sign of x⁺: eq. LAplus
    let theta_plus = xp.atan2(zp);
    let l_plus = minus.l + mass * (p[0] * zd - p[1] * xd); // eq. LAplus (sign: module docs)
    State { theta_c: theta_plus, l: l_plus, r_c: r_plus, rdot_c: rdot_plus, thetadot_c: l_plus / (mass * r_plus * r_plus) }
}

/// Integrates eq. newALIP with τ = 0 over one step with classic RK4, `n` steps, from `(θ0, L0)`.
/// Returns the samples `(t, θ, L)` at the `n + 1` grid times.
pub fn integrate(spec: &OrbitSpec, r_c: &[f64], theta0: f64, l0: f64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (m, g, tf) = (spec.mass, spec.g, spec.step_time);
    let f = |t: f64, th: f64, l: f64| {
        let r = bezier::eval(r_c, t / tf).y;
        (l / (m * r * r), m * g * r * th) // eq. newALIP
    };
    let h = tf / n as f64;
    let (mut ts, mut th, mut ls) = (vec![0.0], vec![theta0], vec![l0]);
    let (mut x, mut l) = (theta0, l0);
    for k in 0..n {
        let t = k as f64 * h;
        let k1 = f(t, x, l);
        let k2 = f(t + h / 2.0, x + h / 2.0 * k1.0, l + h / 2.0 * k1.1);
        let k3 = f(t + h / 2.0, x + h / 2.0 * k2.0, l + h / 2.0 * k2.1);
        let k4 = f(t + h, x + h * k3.0, l + h * k3.1);
        x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        l += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        ts.push((k + 1) as f64 * h);
        th.push(x);
        ls.push(l);
    }
    *ts.last_mut().unwrap() = tf;
    (ts, th, ls)
}

/// The state at sample `i` of an integration.
fn state_at(spec: &OrbitSpec, r_c: &[f64], s: f64, theta: f64, l: f64) -> State {
    let e = bezier::eval(r_c, s).in_time(spec.step_time);
    State { theta_c: theta, l, r_c: e.y, rdot_c: e.d1, thetadot_c: l / (spec.mass * e.y * e.y) }
}

/// RK4 steps per Bezier-degree unit; the residual sampling points fall on the grid.
const STEPS_PER_SEGMENT: usize = 120;

/// Residuals of the orbit conditions for unknowns `u = [θ0, L0, a_0..a_M]`.
fn residuals(spec: &OrbitSpec, u: &[f64]) -> Vec<f64> {
    let m = spec.degree;
    let (theta0, l0, a) = (u[0], u[1], &u[2..]);
    let [px, pz] = spec.p_st_sw;
    let k = if px.abs() > 1e-9 { pz / px } else { 0.0 };
    let h = spec.com_height;
    // M-1 segments so that s = j/(M-1) are grid points; the height conditions use them.
    let seg = m - 1;
    let n = STEPS_PER_SEGMENT * seg;
    let (_, th, ls) = integrate(spec, a, theta0, l0, n);
    let mut res = Vec::with_capacity(m + 3);
    // Height on the line z_c = H + k x_c at s = j/(M-1), j = 0..M-1 (M points).
    for j in 0..=seg {
        let i = j * STEPS_PER_SEGMENT;
        let st = state_at(spec, a, j as f64 / seg as f64, th[i], ls[i]);
        let [x, z] = st.position();
        res.push(z - h - k * x);
    }
    let minus = state_at(spec, a, 1.0, th[n], ls[n]);
    // Moving along the line at impact: ż = k ẋ (makes the impact correction of L vanish).
    let [xd, zd] = minus.velocity();
    res.push(zd - k * xd);
    let plus = impact_map(spec.mass, &minus, spec.p_st_sw, 0.0);
    res.push(plus.theta_c - theta0);
    res.push((plus.l - l0) / (spec.mass * h)); // scaled to m/s like the others
    res
}

/// Least-squares Bezier fit of degree `m` to samples `(s_i, y_i)`.
pub fn fit_bezier(s: &[f64], y: &[f64], m: usize) -> Vec<f64> {
    let mut b = [0.0; bezier::MAX_DEGREE + 1];
    let a = DMatrix::from_fn(s.len(), m + 1, |i, j| {
        bezier::bernstein(m, s[i], &mut b);
        b[j]
    });
    let rhs = DVector::from_column_slice(y);
    let ata = a.transpose() * &a;
    let atb = a.transpose() * rhs;
    ata.lu().solve(&atb).map(|v| v.iter().copied().collect()).unwrap_or_else(|| vec![f64::NAN; m + 1])
}

/// Finds the periodic orbit by Newton shooting on `[θ0, L0, r_c coefficients]`, starting from the
/// linear inverted pendulum on the line `z_c = H + k x_c` (symmetric step, closed form).
pub fn solve(spec: &OrbitSpec) -> Result<Orbit> {
    let m = spec.degree;
    if m < 2 || m > bezier::MAX_DEGREE {
        return Err(Error::bad(format!("--degree {m}: must be in 2..={}", bezier::MAX_DEGREE)));
    }
    let (t_step, h, mass) = (spec.step_time, spec.com_height, spec.mass);
    let [px, pz] = spec.p_st_sw;
    let k = if px.abs() > 1e-9 { pz / px } else { 0.0 };
    // Initial guess: LIP x'' = (g/H) x, symmetric x(0) = -P/2, x(T) = P/2.
    let w = (spec.g / h).sqrt();
    let x0 = -px / 2.0;
    let xd0 = w * (px / 2.0) * (1.0 + (w * t_step).cosh()) / (w * t_step).sinh();
    let ns = 60;
    let s: Vec<f64> = (0..=ns).map(|i| i as f64 / ns as f64).collect();
    let r: Vec<f64> = s
        .iter()
        .map(|&si| {
            let t = si * t_step;
            let x = x0 * (w * t).cosh() + xd0 / w * (w * t).sinh();
            x.hypot(h + k * x)
        })
        .collect();
    let mut u = vec![x0.atan2(h + k * x0), mass * h * xd0];
    u.extend(fit_bezier(&s, &r, m));
    let nu = u.len();
    let mut f = residuals(spec, &u);
    let norm = |v: &[f64]| v.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let mut iterations = 0;
    let mut stalled = false;
    while norm(&f) > 1e-12 && iterations < 50 && !stalled {
        iterations += 1;
        let mut jac = DMatrix::zeros(nu, nu);
        for j in 0..nu {
            let d = 1e-7 * u[j].abs().max(1e-2);
            let (mut up, mut um) = (u.clone(), u.clone());
            up[j] += d;
            um[j] -= d;
            let (fp, fm) = (residuals(spec, &up), residuals(spec, &um));
            for i in 0..nu {
                jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * d);
            }
        }
        let step = jac
            .lu()
            .solve(&DVector::from_column_slice(&f))
            .ok_or_else(|| Error::bad("no periodic orbit: singular shooting Jacobian (check speed, step time, terrain)"))?;
        // Damped: halve until the residual decreases.
        let mut alpha = 1.0;
        loop {
            let trial: Vec<f64> = u.iter().zip(step.iter()).map(|(a, d)| a - alpha * d).collect();
            let ft = residuals(spec, &trial);
            if ft.iter().all(|x| x.is_finite()) && norm(&ft) < norm(&f) {
                u = trial;
                f = ft;
                break;
            }
            alpha /= 2.0;
            if alpha < 1e-6 && norm(&f) <= 1e-10 {
                stalled = true; // at round-off level
                break;
            }
            if alpha < 1e-6 {
                return Err(Error::bad(format!("no periodic orbit found (residual {:.2e}); check speed, step time, terrain", norm(&f))));
            }
        }
    }
    if norm(&f) > 1e-9 {
        return Err(Error::bad(format!("no periodic orbit found (residual {:.2e} after {iterations} Newton steps)", norm(&f))));
    }
    let a = u[2..].to_vec();
    let n = STEPS_PER_SEGMENT * (m - 1);
    let (t, theta_c, l) = integrate(spec, &a, u[0], u[1], n);
    let minus = state_at(spec, &a, 1.0, theta_c[n], l[n]);
    let rdot0 = bezier::eval(&a, 0.0).in_time(t_step).d1;
    let plus = impact_map(mass, &minus, spec.p_st_sw, rdot0);
    let periodicity = (plus.theta_c - u[0]).abs().max((plus.l - u[1]).abs());
    Ok(Orbit { r_c: a, t, theta_c, l, minus, plus, periodicity, iterations })
}
