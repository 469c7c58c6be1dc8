//! Output-space FROST libraries (UMich `GaitLibrary_output_v1.mat` and its grid-array and
//! split-file variants, see [`super::frost_output_split`]).
//!
//! Layout: `GaitLibrary_output.RightStance.HAlpha` and `.LeftStance.HAlpha`; `Velocity`;
//! `ct` = 1 / step time (phase `tau = t * ct`, t0 = 0, tf = 1/ct), either at the top or only
//! per stance (`RightStance.ct`, `LeftStance.ct`, which must agree). The gaits form an array of
//! grid dimensions `n1 x n2 ...` (a flat list G, or e.g. 31x15, or 11x11x11), MATLAB
//! column-major:
//! - `Velocity` is `R x n1 x n2 ...` with R = 2 (`[vx; vy]` per gait, m/s) or 3
//!   (`[vx; vy; height]`, height in m);
//! - `HAlpha` is `n1 x n2 ... x 10 x (M+1)` (gait x output x coefficient) or
//!   `n1 x n2 ... x 10(M+1)` (each gait's 10 x (M+1) matrix column-major), the same memory;
//! - `ct` has one value per gait, any shape.
//!
//! Gaits are then gridded by their velocity values, so axes stored in descending order (the vy
//! of some files) come out increasing. A missing stance is the other one at the mirrored
//! velocity `(vx, -vy)`, relabeled.
//!
//! Output names (rows per leg, left leg then right): [`OUTPUTS`].
use super::{gait, source_domain, Points};
use crate::gait::relabel::relabel;
use crate::gait::{Domain, Phase, Stance};
use crate::mat5::{MatFile, Node};

/// The 10 outputs of `HAlpha`, in order.
pub const OUTPUTS: [&str; 10] = [
    "left_abduction",
    "left_rotation",
    "left_leg_angle",
    "left_leg_length",
    "left_toe",
    "right_abduction",
    "right_rotation",
    "right_leg_angle",
    "right_leg_length",
    "right_toe",
];

/// One numeric array and where it came from (`GaitLibrary_output.ct`, `x_ct.mat: ct`).
pub struct Arr<'a> {
    /// Source path for messages.
    pub path: String,
    /// MATLAB dimensions.
    pub dims: &'a [usize],
    /// Column-major data, finite.
    pub data: &'a [f64],
}

impl<'a> Arr<'a> {
    /// The numeric array at `n` (finite values only).
    pub fn of(n: &Node<'a>) -> Result<Arr<'a>, String> {
        let (dims, data) = n.numbers()?;
        Ok(Arr { path: n.path.clone(), dims, data })
    }
}

/// The arrays of an output library, wherever they were read from.
pub struct Arrays<'a> {
    /// `Velocity`, `R x grid`.
    pub velocity: Arr<'a>,
    /// `ct`: one array, or one per stance (right, left) that must agree.
    pub ct: Vec<Arr<'a>>,
    /// `RightStance.HAlpha`, when given.
    pub right: Option<Arr<'a>>,
    /// `LeftStance.HAlpha`, when given.
    pub left: Option<Arr<'a>>,
}

fn dims_str(d: &[usize]) -> String {
    d.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("x")
}

/// Imports `GaitLibrary_output`. Errors name the MATLAB path of the bad field.
pub fn import(m: &MatFile) -> Result<Points, String> {
    let lib = m.var("GaitLibrary_output").ok_or("no variable GaitLibrary_output")?;
    let velocity = Arr::of(&lib.field("Velocity")?)?;
    let side = |name: &str| -> Result<Option<Node>, String> {
        if lib.has_field(name) {
            Ok(Some(lib.field(name)?))
        } else {
            Ok(None)
        }
    };
    let (rs, ls) = (side("RightStance")?, side("LeftStance")?);
    let ct = if lib.has_field("ct") {
        vec![Arr::of(&lib.field("ct")?)?]
    } else {
        let per: Vec<&Node> = [&rs, &ls].into_iter().flatten().filter(|s| s.has_field("ct")).collect();
        if per.is_empty() {
            return Err(
                "GaitLibrary_output: no field \"ct\" (1/step time), neither at the top nor as RightStance.ct / LeftStance.ct".into()
            );
        }
        per.iter().map(|s| Arr::of(&s.field("ct")?)).collect::<Result<_, _>>()?
    };
    fn h<'a>(s: &Option<Node<'a>>) -> Result<Option<Arr<'a>>, String> {
        s.as_ref().map(|s| Arr::of(&s.field("HAlpha")?)).transpose()
    }
    let (right, left) = (h(&rs)?, h(&ls)?);
    if right.is_none() && left.is_none() {
        return Err("GaitLibrary_output: neither RightStance nor LeftStance given".into());
    }
    points(&Arrays { velocity, ct, right, left }, "GaitLibrary_output")
}

/// Gaits from the arrays (see the module docs for their shapes).
pub fn points(a: &Arrays, origin: &str) -> Result<Points, String> {
    let vd = a.velocity.dims;
    if vd.len() < 2 || !(vd[0] == 2 || vd[0] == 3) || vd[1..].contains(&0) {
        return Err(format!(
            "{}: expected 2xG, 2 x n1 x n2 ... ([vx; vy] per gait) or 3 x ... ([vx; vy; height]), found dims {vd:?}",
            a.velocity.path
        ));
    }
    let rows = vd[0];
    let grid = &vd[1..];
    let g: usize = grid.iter().product();
    let names: &[&str] = if rows == 2 { &["vx", "vy"] } else { &["vx", "vy", "height"] };
    if grid.iter().filter(|d| **d > 1).count() > rows {
        return Err(format!(
            "{}: {rows} rows ([vx; vy]) for a {} grid: a 3-D grid needs a third row ([vx; vy; height] per gait)",
            a.velocity.path,
            dims_str(grid)
        ));
    }
    // step time per gait, from ct (one per gait)
    for c in &a.ct {
        if c.data.len() != g {
            return Err(format!(
                "{}: expected {g} values (one per gait, {}), found {} ({})",
                c.path,
                dims_str(grid),
                c.data.len(),
                dims_str(c.dims)
            ));
        }
        if let Some(k) = c.data.iter().position(|x| *x <= 0.0) {
            return Err(format!("{}: element {} is {} (1/step time must be > 0)", c.path, k + 1, c.data[k]));
        }
    }
    if let [r, l] = &a.ct[..] {
        if let Some(k) = (0..g).find(|&k| (r.data[k] - l.data[k]).abs() > 1e-9 * r.data[k].abs().max(1.0)) {
            return Err(format!(
                "{}: element {k1} is {}, but {} element {k1} is {} (both stances need the same step time)",
                l.path,
                l.data[k],
                r.path,
                r.data[k],
                k1 = k + 1
            ));
        }
    }
    let ct = a.ct[0].data;
    let n_out = OUTPUTS.len();
    let coef = |h: &Arr| -> Result<usize, String> {
        let d = h.dims;
        let want = format!("{}x{n_out}x(M+1) (gait x output x coefficient) or {}x{n_out}(M+1)", dims_str(grid), dims_str(grid));
        let bad = || format!("{}: expected {want}, found dims {d:?}", h.path);
        if d.len() < grid.len() + 1 || d[..grid.len()] != *grid {
            return Err(bad());
        }
        match d[grid.len()..] {
            [o, c] if o == n_out && c >= 1 => Ok(c),
            [oc] if oc >= n_out && oc % n_out == 0 => Ok(oc / n_out),
            _ => Err(bad()),
        }
    };
    let (nc_r, nc_l) = (a.right.as_ref().map(coef).transpose()?, a.left.as_ref().map(coef).transpose()?);
    if let (Some(r), Some(l), Some(lp)) = (nc_r, nc_l, a.left.as_ref()) {
        if r != l {
            return Err(format!(
                "{}: dims {:?} differ from RightStance's {:?}",
                lp.path,
                lp.dims,
                a.right.as_ref().map(|x| x.dims).unwrap_or(&[])
            ));
        }
    }
    let domain = |h: &Option<Arr>, stance: Stance, k: usize| -> Option<Domain> {
        h.as_ref().map(|h| {
            let nc = h.data.len() / (g * n_out);
            let coefficients = (0..n_out).map(|i| (0..nc).map(|j| h.data[k + g * (i + n_out * j)]).collect()).collect();
            source_domain(stance, &OUTPUTS, coefficients)
        })
    };
    let v = |k: usize| -> Vec<f64> { a.velocity.data[rows * k..rows * (k + 1)].to_vec() };
    let names_s: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    super::grid::check_points(&names_s, &(0..g).map(v).collect::<Vec<_>>()).map_err(|e| format!("{}: {e}", a.velocity.path))?;
    // the mirrored point (vx, -vy, same height), for a missing stance
    let mirror = |k: usize| -> Option<usize> {
        let p = v(k);
        (0..g).find(|&j| {
            let q = v(j);
            (q[0] - p[0]).abs() < 1e-9 && (q[1] + p[1]).abs() < 1e-9 && q[2..].iter().zip(&p[2..]).all(|(x, y)| (x - y).abs() < 1e-9)
        })
    };
    let mut gaits = Vec::with_capacity(g);
    for (k, ck) in ct.iter().enumerate() {
        let (right, left) = match (domain(&a.right, Stance::Right, k), domain(&a.left, Stance::Left, k)) {
            (Some(r), Some(l)) => (r, l),
            (r, l) => {
                let have_right = r.is_some();
                let j = mirror(k).ok_or_else(|| {
                    format!(
                        "{}: {} stance missing and no gait at the mirrored velocity of {:?} to relabel",
                        a.velocity.path,
                        if have_right { "left" } else { "right" },
                        v(k)
                    )
                })?;
                let src = if have_right { domain(&a.right, Stance::Right, j) } else { domain(&a.left, Stance::Left, j) };
                let m = relabel(&src.ok_or("no stance")?).map_err(|e| format!("{origin}: {e}"))?;
                if have_right {
                    (r.ok_or("no stance")?, m)
                } else {
                    (m, l.ok_or("no stance")?)
                }
            }
        };
        let step = 1.0 / ck;
        gaits.push(gait(v(k), Phase { variable: "time".into(), t0: 0.0, tf: step }, right, left));
    }
    Ok(Points::new(names, gaits, &a.velocity.path))
}
