//! Making one stance domain from the other by relabeling (Cassie is left-right symmetric).
//!
//! The rule works on output names split at `_` into tokens:
//!
//! | token in the name                                   | effect on the mirrored output          |
//! |-----------------------------------------------------|----------------------------------------|
//! | `left` / `right`                                    | swapped: the value comes from the other leg's output |
//! | `roll`, `yaw`, `abduction`, `rotation`, `y`, `vy`   | negated (lateral and about-x/z quantities flip sign) |
//! | `stance`, `swing`, anything else                    | unchanged (already relative to the stance leg) |
//!
//! So with stance/swing-relative names (Caltech, the paper's outputs) the mirrored domain has
//! the same names and the lateral ones negated; with joint names (UMich `left_hip_abduction`...)
//! the rows of the two legs swap and abduction/rotation change sign. Single letters are not
//! side tokens (`r_c` is the pendulum length, not a right-leg output). The output list (and order)
//! of the new domain equals the source's; every name's counterpart must exist.
use super::{Domain, Stance};

/// Tokens whose quantity changes sign under the sagittal mirror.
pub const NEGATED_TOKENS: [&str; 6] = ["roll", "yaw", "abduction", "rotation", "y", "vy"];

/// Name of the output whose value, mirrored, gives output `name`: `left` <-> `right` swapped.
pub fn mirror_name(name: &str) -> String {
    name.split('_')
        .map(|t| match t {
            "left" => "right",
            "right" => "left",
            other => other,
        })
        .collect::<Vec<_>>()
        .join("_")
}

/// Sign applied to a mirrored output: -1 when any token of the name is in [`NEGATED_TOKENS`].
pub fn mirror_sign(name: &str) -> f64 {
    if name.split('_').any(|t| NEGATED_TOKENS.contains(&t)) {
        -1.0
    } else {
        1.0
    }
}

/// The other stance domain, made from `src` by relabeling. In a library with a lateral
/// velocity axis the mirror of the right stance at `(vx, vy)` is the left stance at `(vx, -vy)`:
/// callers pick `src` from the mirrored grid point. Samples are dropped (their
/// coordinate order is not known in general), fit residuals kept (permuted like the outputs).
/// Errors when a name's mirror is not among the outputs.
pub fn relabel(src: &Domain) -> Result<Domain, String> {
    let stance = match src.stance {
        Stance::Right => Stance::Left,
        Stance::Left => Stance::Right,
    };
    let mut coefficients = Vec::with_capacity(src.outputs.len());
    let mut resid = src.fit_residual.as_ref().map(|_| Vec::with_capacity(src.outputs.len()));
    for name in &src.outputs {
        let m = mirror_name(name);
        let k = src
            .outputs
            .iter()
            .position(|o| *o == m)
            .ok_or_else(|| format!("cannot relabel output {name:?}: no output {m:?} to mirror"))?;
        let sign = mirror_sign(name);
        // `+ 0.0` turns the -0.0 of a negated zero into 0.0 (no `-0` in files and tables)
        coefficients.push(src.coefficients[k].iter().map(|a| sign * a + 0.0).collect());
        if let (Some(r), Some(sr)) = (resid.as_mut(), src.fit_residual.as_ref()) {
            r.push(sr[k]);
        }
    }
    Ok(Domain {
        stance,
        outputs: src.outputs.clone(),
        coefficients,
        phase: None,
        relabeled_from: Some(src.stance),
        fit_residual: resid,
        samples: None,
    })
}
