"""Reduced-order impact maps of the sagittal ALIP state x = [theta_c, L] (paper section
"Developing an Impact Map by Linearizing over a Nominal Trajectory").

Notation: `-` just before impact (about the old stance foot A), `+` just after (about the new
stance foot B). P = p_st->sw = [P^x, P^z] (m), stance-to-swing foot vector at impact in the
sagittal plane. Point-mass relations: x_c = r sin(theta), z_c = r cos(theta), L = m r^2 theta_dot.

- `reduced_order`: the earlier nonlinear map, eq. LAplus. Its theta line is arccos(...), which is
  in [0, pi] while theta_c+ < 0 for forward walking; we take the sign of the nominal theta_c+
  (`copysign(arccos(.), theta_bar_plus)`). r_c- , rdot_c- and r_c+ are the nominal values (the
  outputs regulate r_c); theta_dot- = L- / (m r_c-^2) (eq. newALIP).
- `linearized`: the paper's map, eqs. thetacPlusImpact and LAplusImpact, as an affine map
  x+ = x_bar+ + M (x- - x_bar-). See `linearized` for what cancels and what we add.

Sign of the momentum transfer: with eq. newALIP (theta_dot = L/(m r^2), theta = atan(x/z)),
L = m (z xdot - x zdot) about the contact, so moving the reference point by P gives
L+ = L- - m (P^z xdot - P^x zdot). eq. LAplus prints "+", which contradicts eq. newALIP; every map
here uses the physical sign TRANSFER_SIGN = -1 (as runtime/impact.rs and the template orbits do).

The same formulas are in runtime/impact.rs; tests compare the two.
"""
import math

# sigma: sign of the transfer term m (P^z xdot - P^x zdot) in the L line (see the module doc).
TRANSFER_SIGN = -1.0


def reduced_order(theta_m, L_m, r_m, rdot_m, r_p, P, m, theta_sign=-1.0):
    """eq. LAplus. Returns (theta_c+, L+)."""
    Px, Pz = P
    c = (r_m * math.cos(theta_m) - Pz) / r_p
    c = max(-1.0, min(1.0, c))
    th_p = math.copysign(math.acos(c), theta_sign)
    thd_m = L_m / (m * r_m * r_m)
    xdot = r_m * math.cos(theta_m) * thd_m + rdot_m * math.sin(theta_m)
    zdot = -r_m * math.sin(theta_m) * thd_m + rdot_m * math.cos(theta_m)
    L_p = L_m + TRANSFER_SIGN * m * (Pz * xdot - Px * zdot)  # eq. LAplus (sigma)
    return th_p, L_p


def linearized(minus, plus, P, m):
    """eqs. thetacPlusImpact, LAplusImpact as (M 2x2, c 2) with x+ = M x- + c.

    minus/plus: dicts with theta_c, L, r_c, rdot_c, thetadot_c of the nominal orbit at impact.

    theta line (eq. thetacPlusImpact):
        theta+ = theta_bar+ + (r- sin theta_bar-)/(r+ sin theta_bar+) dtheta-
    When |r+ sin theta_bar+| < 1e-6 (stepping in place, theta_bar+ = 0) the cos-linearization is
    degenerate; we then use the same geometry's horizontal line, x_c+ = x_c- - P^x, linearized:
    dtheta+ = (r- cos theta_bar-)/(r+ cos theta_bar+) dtheta-.

    L line (eq. LAplusImpact). Written out, eq. LAplusImpact is
        L+ = L_bar_B- + dL- - L_bar_A+ + m[bracket linearized in dtheta-] + L_bar+,
    whose zeroth-order part m[bracket(theta_bar-)] equals L_bar_A+ - L_bar_B- (eq.
    LAplusLinearization), so L_bar_B-, -L_bar_A+ and the zeroth-order bracket cancel, leaving
        L+ = L_bar+ + dL- + sigma m [P^z (-r- sin th- thd- + rdot- cos th-)
                              - P^x (-r- cos th- thd- - rdot- sin th-)] dtheta-.
    eq. LAplusLinearizationError also perturbs theta_dot- (dropped in eq. LAplusImpact); with
    theta_dot = L/(m r^2) (eq. newALIP) that term is d theta_dot- = dL-/(m r-^2), adding
        m [P^z r- cos th- + P^x r- sin th-] dL-/(m r-^2)
    to L+. We keep it, so the map is the exact first-order expansion of eq. LAplus about the
    nominal (the delta^2 test checks this); the paper's literal form is this with that term removed.
    """
    Px, Pz = P
    tm, rm, rdm, thdm = minus["theta_c"], minus["r_c"], minus["rdot_c"], minus["thetadot_c"]
    tp, rp = plus["theta_c"], plus["r_c"]
    den = rp * math.sin(tp)
    if abs(den) > 1e-6:
        m11 = rm * math.sin(tm) / den  # eq. thetacPlusImpact
    else:
        m11 = rm * math.cos(tm) / (rp * math.cos(tp))
    m21 = TRANSFER_SIGN * m * (Pz * (-rm * math.sin(tm) * thdm + rdm * math.cos(tm))
               - Px * (-rm * math.cos(tm) * thdm - rdm * math.sin(tm)))  # eq. LAplusImpact
    m22 = 1.0 + TRANSFER_SIGN * (Pz * math.cos(tm) + Px * math.sin(tm)) / rm  # d theta_dot- term, see above
    M = [[m11, 0.0], [m21, m22]]
    xm = [tm, minus["L"]]
    c = [tp - m11 * xm[0], plus["L"] - m21 * xm[0] - m22 * xm[1]]
    return M, c
