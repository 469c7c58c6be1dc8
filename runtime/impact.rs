//! Reduced-order impact maps of the sagittal ALIP state `x = [θ_c, L]` (paper section
//! "Developing an Impact Map by Linearizing over a Nominal Trajectory").
//!
//! `−` just before impact (about the old stance foot), `+` just after (about the new one);
//! `P = p_st→sw = [P^x, P^z]` (m), stance-to-swing foot vector at impact, sagittal plane.
//! Point mass: `x_c = r sin θ`, `z_c = r cos θ`, `L = m r² θ̇` (eq. newALIP).
//!
//! - [`reduced_order`]: the earlier nonlinear map, eq. LAplus (the arccos one).
//! - [`linearized`]: the paper's map, eqs. thetacPlusImpact and LAplusImpact, as the affine map
//!   `x⁺ = M x⁻ + c` that the MPC uses.
//! - [`linearized_literal`]: the same equations exactly as printed (no δθ̇⁻ term), for comparison.
//! - [`reduced_order_affine`]: eq. LAplus linearized at a given pre-impact state, so the MPC can
//!   run with the earlier map (selectable, [`ImpactMap`]) and show the torque-spike difference.
//!
//! Sign of the momentum transfer. With eq. newALIP's `θ̇ = L/(m r²)` and `θ = atan(x/z)`, L is
//! `m (z ẋ − x ż)` about the contact; moving the reference point by `P` gives
//! `L⁺ = L⁻ − m (P^z ẋ − P^x ż)`. Eq. LAplus prints `+` for that correction, which contradicts
//! eq. newALIP; every map here uses the physical sign [`TRANSFER_SIGN`] (as do the template
//! orbits, `mtc::gait::orbit::impact_map`, and the codegen). Written below with `σ = TRANSFER_SIGN`.
//!
//! The same formulas are in codegen/mtc_codegen/impact.py (the generated constants).

/// σ: the sign of the momentum-transfer term `m (P^z ẋ − P^x ż)` in the L line (see the module doc).
pub const TRANSFER_SIGN: f64 = -1.0;

/// Which impact map the MPC uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ImpactMap {
    /// eqs. thetacPlusImpact, LAplusImpact, linearized about the nominal orbit (the paper's new map).
    #[default]
    Linearized,
    /// eq. LAplus (arccos), linearized at the predicted pre-impact state each tick.
    ReducedOrder,
    /// eqs. thetacPlusImpact, LAplusImpact exactly as printed in the paper: [`Linearized`]
    /// without the δθ̇⁻ term (`M11 = 1`), see [`linearized_literal`].
    ///
    /// [`Linearized`]: ImpactMap::Linearized
    LinearizedLiteral,
}

/// The reduced-order state at an impact, with its rates (one side of it).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImpactState {
    /// θ_c (rad).
    pub theta_c: f64,
    /// L about the stance contact (N m s).
    pub l: f64,
    /// r_c (m).
    pub r_c: f64,
    /// ṙ_c (m/s).
    pub rdot_c: f64,
    /// θ̇_c (rad/s).
    pub thetadot_c: f64,
}

impl ImpactState {
    /// The MPC state `[θ_c, L]`.
    pub fn x(&self) -> [f64; 2] {
        [self.theta_c, self.l]
    }
    /// The fields in order θ_c, L, r_c, ṙ_c, θ̇_c.
    pub fn to_array(&self) -> [f64; 5] {
        [self.theta_c, self.l, self.r_c, self.rdot_c, self.thetadot_c]
    }
    /// `self + w other` field by field (for interpolating orbits).
    pub fn add_scaled(&self, w: f64, o: &ImpactState) -> ImpactState {
        ImpactState {
            theta_c: self.theta_c + w * o.theta_c,
            l: self.l + w * o.l,
            r_c: self.r_c + w * o.r_c,
            rdot_c: self.rdot_c + w * o.rdot_c,
            thetadot_c: self.thetadot_c + w * o.thetadot_c,
        }
    }
}

impl From<[f64; 5]> for ImpactState {
    /// From `[θ_c, L, r_c, ṙ_c, θ̇_c]`.
    fn from(a: [f64; 5]) -> ImpactState {
        let [theta_c, l, r_c, rdot_c, thetadot_c] = a;
        ImpactState { theta_c, l, r_c, rdot_c, thetadot_c }
    }
}

/// The nominal orbit at impact (from the gait's `orbit.impact`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nominal {
    /// Just before impact, about the old stance foot (θ̄_c⁻, L̄⁻, r_c⁻, ṙ_c⁻, θ̄̇_c⁻).
    pub minus: ImpactState,
    /// Just after impact, about the new stance foot.
    pub plus: ImpactState,
    /// `[P^x, P^z]` (m).
    pub p_st_sw: [f64; 2],
    /// Total mass m (kg).
    pub m: f64,
}

/// Affine impact map `x⁺ = M x⁻ + c`, `M` row-major.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    /// 2x2 matrix, row-major.
    pub m: [[f64; 2]; 2],
    /// Offset (rad, N m s).
    pub c: [f64; 2],
}

impl Affine {
    /// `M x + c`.
    pub fn apply(&self, x: [f64; 2]) -> [f64; 2] {
        [self.m[0][0] * x[0] + self.m[0][1] * x[1] + self.c[0], self.m[1][0] * x[0] + self.m[1][1] * x[1] + self.c[1]]
    }
}

/// eq. LAplus: `θ⁺ = ±arccos((r⁻ cos θ⁻ − P^z)/r⁺)`,
/// `L⁺ = L⁻ + σ m [P^z (r⁻ cos θ⁻ θ̇⁻ + ṙ⁻ sin θ⁻) − P^x (−r⁻ sin θ⁻ θ̇⁻ + ṙ⁻ cos θ⁻)]`.
///
/// The arccos is in [0, π] while θ⁺ < 0 for forward walking: we take the sign of θ̄⁺ (negative
/// when θ̄⁺ = 0). r⁻, ṙ⁻, r⁺ are the nominal values (the outputs regulate r_c), θ̇⁻ = L⁻/(m r⁻²).
/// The arccos argument is clamped to [−1, 1].
pub fn reduced_order(x_minus: [f64; 2], n: &Nominal) -> [f64; 2] {
    let (th, l) = (x_minus[0], x_minus[1]);
    let (rm, rdm, rp) = (n.minus.r_c, n.minus.rdot_c, n.plus.r_c);
    let [px, pz] = n.p_st_sw;
    let arg = ((rm * th.cos() - pz) / rp).clamp(-1.0, 1.0);
    let sign = if n.plus.theta_c > 0.0 { 1.0 } else { -1.0 };
    let th_p = sign * arg.acos(); // eq. LAplus, theta line
    let thd = l / (n.m * rm * rm);
    let xdot = rm * th.cos() * thd + rdm * th.sin();
    let zdot = -rm * th.sin() * thd + rdm * th.cos();
    [th_p, l + TRANSFER_SIGN * n.m * (pz * xdot - px * zdot)] // eq. LAplus, L line (σ)
}

/// eqs. thetacPlusImpact, LAplusImpact as `x⁺ = x̄⁺ + M (x⁻ − x̄⁻)`.
///
/// θ line (eq. thetacPlusImpact): `M00 = r⁻ sin θ̄⁻ / (r⁺ sin θ̄⁺)`. When `|r⁺ sin θ̄⁺| < 1e-6`
/// (stepping in place) the cos-linearization is degenerate and we use the same geometry's
/// horizontal line `x_c⁺ = x_c⁻ − P^x`: `M00 = r⁻ cos θ̄⁻ / (r⁺ cos θ̄⁺)`.
///
/// L line (eq. LAplusImpact). As written it reads
/// `L⁺ = L̄_B⁻ + δL⁻ − L̄_A⁺ + m[bracket linearized in δθ⁻] + L̄⁺`; the bracket's zeroth-order part
/// equals `L̄_A⁺ − L̄_B⁻` (eq. LAplusLinearization), so `L̄_B⁻`, `−L̄_A⁺` and it cancel, leaving
/// `L⁺ = L̄⁺ + δL⁻ + σ m[P^z(−r⁻ sin θ̄⁻ θ̄̇⁻ + ṙ⁻ cos θ̄⁻) − P^x(−r⁻ cos θ̄⁻ θ̄̇⁻ − ṙ⁻ sin θ̄⁻)] δθ⁻`.
/// eq. LAplusLinearizationError also perturbs θ̇⁻, which eq. LAplusImpact drops; with
/// `δθ̇⁻ = δL⁻/(m r⁻²)` (eq. newALIP) it adds `σ (P^z cos θ̄⁻ + P^x sin θ̄⁻)/r⁻ · δL⁻`. We keep that
/// term, so this is the exact first-order expansion of eq. LAplus about the nominal (tests check
/// the δ² error); the paper's literal form is this with `M11 = 1`.
pub fn linearized(n: &Nominal) -> Affine {
    let (tm, lm, rm, rdm, thdm) = (n.minus.theta_c, n.minus.l, n.minus.r_c, n.minus.rdot_c, n.minus.thetadot_c);
    let (tp, lp, rp) = (n.plus.theta_c, n.plus.l, n.plus.r_c);
    let [px, pz] = n.p_st_sw;
    let den = rp * tp.sin();
    let m00 = if den.abs() > 1e-6 {
        rm * tm.sin() / den // eq. thetacPlusImpact
    } else {
        rm * tm.cos() / (rp * tp.cos())
    };
    let m10 = TRANSFER_SIGN * n.m * (pz * (-rm * tm.sin() * thdm + rdm * tm.cos()) - px * (-rm * tm.cos() * thdm - rdm * tm.sin())); // eq. LAplusImpact
    let m11 = 1.0 + TRANSFER_SIGN * (pz * tm.cos() + px * tm.sin()) / rm; // δθ̇⁻ term of eq. LAplusLinearizationError
    let m = [[m00, 0.0], [m10, m11]];
    Affine { m, c: [tp - m00 * tm, lp - m10 * tm - m11 * lm] }
}

/// eqs. thetacPlusImpact, LAplusImpact as printed: the θ line of [`linearized`], and the L line
/// `L⁺ = L̄⁺ + δL⁻ + σ m[P^z(−r⁻ sin θ̄⁻ θ̄̇⁻ + ṙ⁻ cos θ̄⁻) − P^x(−r⁻ cos θ̄⁻ θ̄̇⁻ − ṙ⁻ sin θ̄⁻)] δθ⁻`
/// (θ̇⁻ held at its nominal, so `M11 = 1`; σ as everywhere here, the one deviation from the print). First-order accurate in δθ⁻ only.
pub fn linearized_literal(n: &Nominal) -> Affine {
    let mut a = linearized(n);
    let (tm, lm, lp) = (n.minus.theta_c, n.minus.l, n.plus.l);
    a.m[1][1] = 1.0; // eq. LAplusImpact: dL⁻ enters with coefficient one
    a.c[1] = lp - a.m[1][0] * tm - lm;
    a
}

/// eq. LAplus linearized at the pre-impact state `x0` (Jacobian by central differences of the
/// closed form, steps 1e-6 rad and 1e-4 N m s): the affine map the MPC uses with
/// [`ImpactMap::ReducedOrder`]. Exact at `x0`.
#[expect(clippy::indexing_slicing, reason = "2x2 central differences: i, j in 0..2 on [_; 2] arrays")]
pub fn reduced_order_affine(x0: [f64; 2], n: &Nominal) -> Affine {
    let f0 = reduced_order(x0, n);
    let h = [1e-6, 1e-4];
    let mut m = [[0.0; 2]; 2];
    for j in 0..2 {
        let mut xp = x0;
        let mut xm = x0;
        xp[j] += h[j];
        xm[j] -= h[j];
        let (fp, fm) = (reduced_order(xp, n), reduced_order(xm, n));
        for i in 0..2 {
            m[i][j] = (fp[i] - fm[i]) / (2.0 * h[j]);
        }
    }
    let c = [f0[0] - m[0][0] * x0[0] - m[0][1] * x0[1], f0[1] - m[1][0] * x0[0] - m[1][1] * x0[1]];
    Affine { m, c }
}
