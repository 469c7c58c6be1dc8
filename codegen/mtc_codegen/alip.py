"""The sagittal time-varying ALIP model (eq. newALIP) and its exact zero-order-hold discretization.

State x = [theta_c (rad), L (N m s)], input tau (N m, stance ankle torque about the contact point):

    theta_c_dot = L / (m r_c(t)^2)                      # eq. newALIP
    L_dot       = m g r_c(t) theta_c + tau

Discretization used by the MPC (both solvers, the runtime and the `"qp"` JSON): per interval k of
length dt_k, r_c is frozen at the interval midpoint r_k and the resulting LTI system is discretized
exactly (zero-order hold on tau). With w^2 = g / r_k the continuous matrix A_c = [[0, 1/(m r^2)],
[m g r, 0]] satisfies A_c^2 = w^2 I, so

    A_k = cosh(w dt) I + sinh(w dt)/w A_c
    b_k = [ (cosh(w dt) - 1) / (w^2 m r^2),  sinh(w dt) / w ]^T .

`zoh` works on floats (numpy) and on CasADi symbols alike.
"""
import math


def zoh(r, dt, m, g, lib=math):
    """Exact ZOH of eq. newALIP with r_c frozen at `r` (m) over `dt` (s): (A 2x2 nested lists, b 2)."""
    w = lib.sqrt(g / r)
    e = lib.exp(w * dt)  # one exp instead of cosh and sinh
    ch = 0.5 * (e + 1.0 / e)
    sh = 0.5 * (e - 1.0 / e)
    mr2 = m * r * r
    A = [[ch, sh / w / mr2], [sh / w * m * g * r, ch]]
    b = [(ch - 1.0) / (w * w * mr2), sh / w]
    return A, b


def rhs(x, tau, r, m, g):
    """Continuous right-hand side of eq. newALIP (floats)."""
    return [x[1] / (m * r * r), m * g * r * x[0] + tau]
