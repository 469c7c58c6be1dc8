//! Impact maps against the paper's equations (eqs. rcminuscos, LAplus, thetacPlusImpact,
//! LAplusImpact), including the first-order agreement of the linearized map (error ~ delta²).
use mtc::impact::{linearized, reduced_order, reduced_order_affine, Nominal};

/// A nominal that is consistent with eq. LAplus: plus = LAplus(minus), built from geometry.
fn nominal() -> Nominal {
    let m: f64 = 31.9;
    let (tm, rm, rdm, lm): (f64, f64, f64, f64) = (0.13, 0.92, 0.05, 14.0);
    let thdm = lm / (m * rm * rm);
    let (px, pz): (f64, f64) = (0.27, 0.06);
    // geometry: new stance foot at P; CoM about it
    let (xc, zc) = (rm * tm.sin() - px, rm * tm.cos() - pz);
    let rp = (xc * xc + zc * zc).sqrt();
    let tp = (xc / zc).atan();
    let xdot = rm * tm.cos() * thdm + rdm * tm.sin();
    let zdot = -rm * tm.sin() * thdm + rdm * tm.cos();
    // momentum about the new contact from its definition, L = m (z xdot - x zdot) (eq. newALIP's sign)
    let lp = m * (zc * xdot - xc * zdot);
    assert!((m * (rm * tm.cos() * xdot - rm * tm.sin() * zdot) - lm).abs() < 1e-9); // L- about the old contact
    Nominal { minus: [tm, lm, rm, rdm, thdm].into(), plus: [tp, lp, rp, 0.0, lp / (m * rp * rp)].into(), p_st_sw: [px, pz], m }
}

#[test]
fn reduced_order_is_eq_laplus() {
    let n = nominal();
    // at the nominal it reproduces the geometric plus state (angle from eq. rcminuscos with the
    // sign of the nominal, momentum from the transfer of L to the new contact point)
    let xp = reduced_order([n.minus.theta_c, n.minus.l], &n);
    assert!((xp[0] - n.plus.theta_c).abs() < 1e-12, "{} vs {}", xp[0], n.plus.theta_c);
    assert!((xp[1] - n.plus.l).abs() < 1e-10);
    // eq. rcminuscos holds for a perturbed state: r- cos th- = r+ cos th+ + h
    let th = n.minus.theta_c + 0.03;
    let xp = reduced_order([th, n.minus.l], &n);
    assert!((n.minus.r_c * th.cos() - (n.plus.r_c * xp[0].cos() + n.p_st_sw[1])).abs() < 1e-12);
    // L line: the momentum about the new contact, m ((z - P^z) xdot - (x - P^x) zdot), with
    // xdot/zdot by differentiating x = r sin th, z = r cos th
    let (l, rm, rdm) = (16.0, n.minus.r_c, n.minus.rdot_c);
    let thd = l / (n.m * rm * rm);
    let h = 1e-6;
    let pos = |s: f64| ((rm + rdm * s) * (th + thd * s).sin(), (rm + rdm * s) * (th + thd * s).cos());
    let (a, b) = (pos(h), pos(-h));
    let (xdot, zdot) = ((a.0 - b.0) / (2.0 * h), (a.1 - b.1) / (2.0 * h));
    let (x, z) = pos(0.0);
    let want = n.m * ((z - n.p_st_sw[1]) * xdot - (x - n.p_st_sw[0]) * zdot);
    let got = reduced_order([th, l], &n)[1];
    assert!((got - want).abs() < 1e-6, "{got} vs {want}");
}

#[test]
fn linearized_is_eqs_thetacplus_laplusimpact() {
    let n = nominal();
    let a = linearized(&n);
    let (tm, rm, rp, tp) = (n.minus.theta_c, n.minus.r_c, n.plus.r_c, n.plus.theta_c);
    // eq. thetacPlusImpact: theta+ = (r- sin th-)/(r+ sin th+) dtheta- + th+
    let d = 0.01;
    let x = a.apply([tm + d, n.minus.l]);
    assert!((x[0] - ((rm * tm.sin()) / (rp * tp.sin()) * d + tp)).abs() < 1e-14);
    // at the nominal: x+ = nominal plus
    let x = a.apply([tm, n.minus.l]);
    assert!((x[0] - tp).abs() < 1e-12 && (x[1] - n.plus.l).abs() < 1e-10);
    // eq. LAplusImpact's dtheta- coefficient (paper's expression, theta_dot held at nominal)
    let (rdm, thdm) = (n.minus.rdot_c, n.minus.thetadot_c);
    let [px, pz] = n.p_st_sw;
    // the printed bracket, with the physical transfer sign (-1, see runtime/impact.rs)
    let coef = -n.m * (pz * (-rm * tm.sin() * thdm + rdm * tm.cos()) - px * (-rm * tm.cos() * thdm - rdm * tm.sin()));
    assert!((a.m[1][0] - coef).abs() < 1e-12);
}

/// Linearized map = nonlinear eq. LAplus to first order: the error shrinks as delta².
#[test]
fn linearized_error_shrinks_as_delta_squared() {
    let n = nominal();
    let a = linearized(&n);
    for dir in [[1.0, 0.0], [0.0, 40.0], [1.0, -30.0], [-1.0, 25.0]] {
        let mut prev = f64::NAN;
        for i in 0..5 {
            let d = 0.04 / 2f64.powi(i);
            let x = [n.minus.theta_c + d * dir[0], n.minus.l + d * dir[1]];
            let (lin, non) = (a.apply(x), reduced_order(x, &n));
            let err = ((lin[0] - non[0]) * 100.0).hypot(lin[1] - non[1]);
            if i > 0 && err > 1e-9 {
                let ratio = prev / err;
                assert!((3.5..4.6).contains(&ratio), "dir {dir:?} delta {d}: error ratio {ratio} (want ~4)");
            }
            prev = err;
        }
        let dmin = 0.04 / 16.0;
        assert!(prev / (dmin * dmin) < 500.0, "dir {dir:?}: error {prev} at delta {dmin} is not O(delta^2)");
    }
    // the paper's literal L line (no d theta_dot term) is only first-order accurate in dL
    let x = [n.minus.theta_c, n.minus.l + 1.0];
    let lit = a.apply(x)[1] - (a.m[1][1] - 1.0) * 1.0;
    assert!((lit - reduced_order(x, &n)[1]).abs() > 1e-3, "the d theta_dot term matters (else remove it)");
}

#[test]
fn reduced_order_affine_is_tangent() {
    let n = nominal();
    let x0 = [n.minus.theta_c + 0.02, n.minus.l - 2.0];
    let a = reduced_order_affine(x0, &n);
    let (y, f) = (a.apply(x0), reduced_order(x0, &n));
    assert!((y[0] - f[0]).abs() < 1e-9 && (y[1] - f[1]).abs() < 1e-7);
    let x1 = [x0[0] + 1e-3, x0[1] + 0.1];
    let (y, f) = (a.apply(x1), reduced_order(x1, &n));
    assert!((y[0] - f[0]).abs() < 1e-5 && (y[1] - f[1]).abs() < 1e-3);
}

/// The paper's map exactly as printed (eqs. thetacPlusImpact, LAplusImpact): same theta line,
/// L line `L+ = L_bar+ + dL- + coef dtheta-` with the paper's bracket as the coefficient.
#[test]
fn linearized_literal_is_the_printed_equations() {
    use mtc::impact::linearized_literal;
    let n = nominal();
    let a = linearized_literal(&n);
    let (tm, lm, rm, rdm, thdm) = (n.minus.theta_c, n.minus.l, n.minus.r_c, n.minus.rdot_c, n.minus.thetadot_c);
    let (tp, lp, rp) = (n.plus.theta_c, n.plus.l, n.plus.r_c);
    let [px, pz] = n.p_st_sw;
    // the printed bracket, with the physical transfer sign (-1, see runtime/impact.rs)
    let coef = -n.m * (pz * (-rm * tm.sin() * thdm + rdm * tm.cos()) - px * (-rm * tm.cos() * thdm - rdm * tm.sin()));
    for (dth, dl) in [(0.0, 0.0), (0.01, 0.0), (0.0, 2.0), (-0.02, -1.5)] {
        let x = a.apply([tm + dth, lm + dl]);
        let want = [tp + rm * tm.sin() / (rp * tp.sin()) * dth, lp + dl + coef * dth];
        assert!((x[0] - want[0]).abs() < 1e-12 && (x[1] - want[1]).abs() < 1e-10, "{x:?} vs {want:?}");
    }
    // it differs from the kept-term map only in the dL coefficient
    let k = linearized(&n);
    assert_eq!((a.m[0], a.m[1][0], a.c[0]), (k.m[0], k.m[1][0], k.c[0]));
    assert!((a.m[1][1] - 1.0).abs() == 0.0 && (k.m[1][1] - 1.0).abs() > 1e-3);
}

/// eq. LAplus's sign rule for θ⁺ (the arccos is in [0, π]): θ⁺ takes the sign of the nominal θ̄⁺,
/// and is negative when θ̄⁺ is exactly 0, as runtime/impact.rs's doc promises. The magnitude is
/// the arccos of eq. rcminuscos, computed here.
#[test]
fn theta_plus_sign_follows_the_nominal_and_is_negative_at_exactly_zero() {
    let mut n = nominal();
    let x = [n.minus.theta_c + 0.01, n.minus.l];
    let mag = ((n.minus.r_c * x[0].cos() - n.p_st_sw[1]) / n.plus.r_c).acos();
    assert!(mag > 1e-3, "the test needs a non-zero arccos: {mag}");
    for (nominal_plus, want) in [(0.0, -mag), (-0.2, -mag), (1e-12, mag), (0.2, mag), (-0.0, -mag)] {
        n.plus.theta_c = nominal_plus;
        let th = reduced_order(x, &n)[0];
        assert!((th - want).abs() < 1e-12, "nominal theta+ {nominal_plus}: theta+ {th}, want {want}");
    }
}

/// Stepping in place (θ̄⁺ = 0, so `r⁺ sin θ̄⁺ = 0`): eq. thetacPlusImpact's coefficient is
/// degenerate and the θ line is the horizontal one, `M00 = r⁻ cos θ̄⁻ / (r⁺ cos θ̄⁺)`; just off
/// the threshold (|r⁺ sin θ̄⁺| = 1e-5) it is eq. thetacPlusImpact's again.
#[test]
fn linearized_theta_line_when_stepping_in_place() {
    let mut n = nominal();
    n.plus.theta_c = 0.0;
    let a = linearized(&n);
    let want = n.minus.r_c * n.minus.theta_c.cos() / n.plus.r_c;
    assert!((a.m[0][0] - want).abs() < 1e-12, "{} vs {want}", a.m[0][0]);
    assert!((a.c[0] - (0.0 - want * n.minus.theta_c)).abs() < 1e-12, "the map passes through the nominal");
    n.plus.theta_c = (1e-5 / n.plus.r_c).asin();
    let a = linearized(&n);
    let want = n.minus.r_c * n.minus.theta_c.sin() / 1e-5;
    assert!((a.m[0][0] - want).abs() < 1e-6 * want.abs(), "{} vs {want}", a.m[0][0]);
}

/// The arccos argument of eq. LAplus is clamped to [-1, 1]: a pre-impact state whose geometry
/// has no solution gives θ⁺ = 0 (not NaN).
#[test]
fn reduced_order_clamps_the_arccos_argument() {
    let mut n = nominal();
    n.plus.r_c = 0.5; // (r⁻ cos θ⁻ − P^z) / r⁺ ≈ 1.7 > 1
    let x = reduced_order([n.minus.theta_c, n.minus.l], &n);
    assert!(x[0] == 0.0 && x[1].is_finite(), "{x:?}");
    n.p_st_sw[1] = 3.0; // ≈ -4.2 < -1: arccos(-1) = π, on the nominal's (negative) side
    n.plus.theta_c = -0.1;
    let x = reduced_order([n.minus.theta_c, n.minus.l], &n);
    assert!((x[0] + std::f64::consts::PI).abs() < 1e-12, "{x:?}");
}

/// The impact state's helpers: `[θ_c, L]`, the five fields in order, `self + w other` field by
/// field, and back from an array.
#[test]
fn impact_state_helpers_keep_the_field_order() {
    use mtc::impact::ImpactState;
    let a = ImpactState { theta_c: 0.1, l: 12.0, r_c: 0.9, rdot_c: -0.05, thetadot_c: 0.4 };
    let b = ImpactState { theta_c: -0.2, l: 3.0, r_c: 0.1, rdot_c: 0.5, thetadot_c: -2.0 };
    assert_eq!(a.x(), [0.1, 12.0]);
    assert_eq!(a.to_array(), [0.1, 12.0, 0.9, -0.05, 0.4]);
    assert_eq!(ImpactState::from([0.1, 12.0, 0.9, -0.05, 0.4]), a);
    // w = 0.25 and these fields: w * o differs from w + o, w / o, o / w in every field
    let c = a.add_scaled(0.25, &b).to_array();
    let want = [0.1 - 0.05, 12.0 + 0.75, 0.9 + 0.025, -0.05 + 0.125, 0.4 - 0.5];
    for (k, (x, y)) in c.iter().zip(want).enumerate() {
        assert!((x - y).abs() < 1e-15, "field {k}: {x} vs {y}");
    }
}

/// `Affine::apply` is `M x + c` with every entry of M (the impact maps have `M01 = 0`, so they
/// cannot show a wrong first row): a full matrix, worked by hand.
#[test]
fn affine_apply_is_m_x_plus_c() {
    let a = mtc::impact::Affine { m: [[1.0, 2.0], [3.0, 4.0]], c: [5.0, 6.0] };
    // [1*7 + 2*8 + 5, 3*7 + 4*8 + 6]
    assert_eq!(a.apply([7.0, 8.0]), [28.0, 59.0]);
    assert_eq!(a.apply([0.0, 0.0]), [5.0, 6.0]);
}
