//! The QP of a [`QpData`] in standard dense form over `z = [x_0..x_N, x_imp, u_0..u_{N−1}]`:
//! `min ½ zᵀPz + qᵀz  s.t.  A_eq z = b_eq,  lb <= z <= ub` (constant term dropped), for
//! independent re-solving (`mtc mpc solve --json`, tests). Offline only: allocates.
use mtc::mpc::problem::QpData;

/// Dense standard form (row-major matrices).
#[derive(Debug, Clone, PartialEq)]
pub struct Standard {
    /// `nz x nz`.
    pub p: Vec<Vec<f64>>,
    /// `nz`.
    pub q: Vec<f64>,
    /// `(2N + 4) x nz`.
    pub a_eq: Vec<Vec<f64>>,
    /// `2N + 4`.
    pub b_eq: Vec<f64>,
    /// `nz` (±inf for states).
    pub lb: Vec<f64>,
    /// `nz`.
    pub ub: Vec<f64>,
    /// Index of `u_0` in z; `u_k` is at `tau_index + k`.
    pub tau_index: usize,
}

/// Builds the standard form of eq. QP for `qp`.
pub fn standard(qp: &QpData) -> Standard {
    let n = qp.n;
    let nz = 2 * (n + 1) + 2 + n;
    let iimp = 2 * (n + 1);
    let iu = iimp + 2;
    let mut p = vec![vec![0.0; nz]; nz];
    let mut q = vec![0.0; nz];
    for k in 1..=n {
        for i in 0..2 {
            p[2 * k + i][2 * k + i] = 2.0 * qp.q[i];
            q[2 * k + i] = -2.0 * qp.q[i] * qp.x_des[k][i];
        }
    }
    for i in 0..2 {
        p[iimp + i][iimp + i] = 2.0 * qp.q_imp[i];
        q[iimp + i] = -2.0 * qp.q_imp[i] * qp.x_imp_des[i];
    }
    for k in 0..n {
        p[iu + k][iu + k] = 2.0 * qp.h;
    }
    let ng = 2 * n + 4;
    let mut a = vec![vec![0.0; nz]; ng];
    let mut b = vec![0.0; ng];
    for i in 0..2 {
        a[i][i] = 1.0;
        b[i] = qp.x0[i];
    }
    for k in 0..n {
        let xs = if k == qp.k_imp { iimp } else { 2 * k };
        for i in 0..2 {
            let r = 2 + 2 * k + i;
            a[r][2 * (k + 1) + i] = 1.0;
            for j in 0..2 {
                a[r][xs + j] -= qp.a[k][i][j];
            }
            a[r][iu + k] = -qp.b[k][i];
        }
    }
    for i in 0..2 {
        let r = 2 + 2 * n + i;
        a[r][iimp + i] = 1.0;
        for j in 0..2 {
            a[r][2 * qp.k_imp + j] = -qp.map.m[i][j];
        }
        b[r] = qp.map.c[i];
    }
    let mut lb = vec![f64::NEG_INFINITY; nz];
    let mut ub = vec![f64::INFINITY; nz];
    for k in 0..n {
        lb[iu + k] = qp.u_min;
        ub[iu + k] = qp.u_max;
    }
    Standard { p, q, a_eq: a, b_eq: b, lb, ub, tau_index: iu }
}
