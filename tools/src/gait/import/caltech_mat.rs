//! Caltech gait libraries saved as MATLAB v5 files (the same data as [`super::caltech_yaml`]).
//!
//! - `caltech-nested-mat`: variable `nested_lib`, a cell grid (e.g. 28x9 or 19x11; vd_x outer,
//!   vd_y inner; nested cells `nested_lib{i}{j}` and struct arrays are read too). Each element
//!   is the struct of a YAML `domain` entry: `vd_x`, `vd_y`, `right` / `left` with `aposition`
//!   (63 = 9 x 7 column-major, any shape of 63 values), `pposition` (`[t0, tf]` or `[tf, t0]`).
//!   Other fields (`apbase`, which some files lack, `avelocity`, ...) are not read. A missing or
//!   empty side is relabeled from the mirrored point.
//! - `caltech-lib-mat`: the older 1-D library, variable `lib`: a struct array with one element
//!   per gait, or one struct whose fields have one row per gait: `aposition` rows
//!   `[vd_x, vd_y, 63 coefficients]`, `pposition` rows `[vx, vy, tf, t0]` (tf 0.35 s). Right
//!   stance only; left is relabeled.
//!
//! The points are then gridded by velocity, whatever their storage order.
use super::caltech::{points, side, Point, SideData};
use super::Points;
use crate::gait::Stance;
use crate::mat5::{MatFile, Node, Value};

/// Imports `nested_lib`.
pub fn import_nested(m: &MatFile) -> Result<Points, String> {
    let lib = m.var("nested_lib").ok_or("no variable nested_lib")?;
    let mut elems = Vec::new();
    flatten(&lib, &mut elems, 0)?;
    if elems.is_empty() {
        return Err("nested_lib: empty".into());
    }
    let mut pts = Vec::with_capacity(elems.len());
    for (e, i) in &elems {
        let v = [e.field_at(*i, "vd_x")?.scalar()?, e.field_at(*i, "vd_y")?.scalar()?];
        let s = |name: &str, st: Stance| -> Result<SideData, String> {
            if !e.has_field(name) {
                return Ok(None);
            }
            let n = e.field_at(*i, name)?;
            if n.is_empty() {
                return Ok(None);
            }
            let a = n.field("aposition")?;
            let p = n.field("pposition")?;
            side(&n.path, a.numbers()?.1, p.numbers()?.1, st)
        };
        let (right, left) = (s("right", Stance::Right)?, s("left", Stance::Left)?);
        let at = if e.len() == 1 { e.path.clone() } else { format!("{}({})", e.path, i + 1) };
        pts.push(Point { at, v, right, left });
    }
    points(pts, "nested_lib")
}

/// The grid's elements as (struct node, element index): cells (nested or not) down to
/// structs; struct arrays element by element.
fn flatten<'a>(n: &Node<'a>, out: &mut Vec<(Node<'a>, usize)>, depth: usize) -> Result<(), String> {
    match n.v {
        Value::Cell { .. } if depth < 3 => {
            for i in 0..n.len() {
                flatten(&n.cell(i)?, out, depth + 1)?;
            }
            Ok(())
        }
        Value::Struct { items, .. } => {
            out.extend((0..items.len()).map(|i| (n.clone(), i)));
            Ok(())
        }
        Value::Object { class, .. } => Err(format!("{}: {}", n.path, crate::mat5::objects_message(&[class]))),
        _ => Err(format!("{}: expected a cell grid of structs {{vd_x, vd_y, right, left}}, found {}", n.path, n.v.describe())),
    }
}

/// Imports `lib` (rows `[vd_x, vd_y, coefficients]`, right stance only).
pub fn import_lib(m: &MatFile) -> Result<Points, String> {
    let lib = m.var("lib").ok_or("no variable lib")?;
    if !matches!(lib.v, Value::Struct { .. }) {
        return Err(format!("lib: expected a struct array with fields aposition, pposition, found {}", lib.v.describe()));
    }
    let mut pts = Vec::new();
    for e in 0..lib.len() {
        let a = lib.field_at(e, "aposition")?;
        let p = lib.field_at(e, "pposition")?;
        let arows = rows(&a, None)?;
        let prows = rows(&p, Some(4))?;
        if prows.len() != arows.len() {
            return Err(format!("{}: {} rows, but {} has {}", p.path, prows.len(), a.path, arows.len()));
        }
        let multi = arows.len() > 1;
        for (r, (ar, pr)) in arows.iter().zip(&prows).enumerate() {
            let at = |n: &Node| if multi { format!("{}({},:)", n.path, r + 1) } else { n.path.clone() };
            if ar.len() < 3 {
                return Err(format!("{}: {} values, expected [vd_x, vd_y, coefficients]", at(&a), ar.len()));
            }
            let v = [ar[0], ar[1]];
            if (pr[0] - v[0]).abs() > 1e-9 || (pr[1] - v[1]).abs() > 1e-9 {
                let f = |x: f64| format!("{}", (x * 1e9).round() / 1e9 + 0.0);
                return Err(format!(
                    "{}: velocity ({}, {}) differs from aposition's ({}, {})",
                    at(&p),
                    f(pr[0]),
                    f(pr[1]),
                    f(v[0]),
                    f(v[1])
                ));
            }
            let name = at(&a);
            let path = name.strip_suffix(".aposition").unwrap_or(&name).to_string();
            let right = side(&path, &ar[2..], &pr[2..], Stance::Right)?;
            pts.push(Point { at: path, v, right, left: None });
        }
    }
    points(pts, "lib")
}

/// Rows of a numeric array: a vector is one row; an R x C matrix (R > 1) is R rows of C.
/// `width` fixes the row length.
fn rows(n: &Node, width: Option<usize>) -> Result<Vec<Vec<f64>>, String> {
    let (dims, d) = n.numbers()?;
    let (r, c) = if dims.len() == 2 && dims[0] > 1 && dims[1] > 1 { (dims[0], dims[1]) } else { (1, d.len()) };
    if let Some(w) = width {
        if c != w {
            let ds = dims.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("x");
            return Err(format!("{}: expected rows of {w} values, found {ds}", n.path));
        }
    }
    Ok((0..r).map(|i| (0..c).map(|j| d[i + r * j]).collect()).collect())
}
