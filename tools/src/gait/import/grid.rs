//! Putting imported gaits on a grid, describing point sets that are not one, and slicing
//! extra axes (walking height) away.
//!
//! An importer gives each gait's coordinates in `Gait::velocity`, one per named axis (`vx`,
//! `vy` in m/s, `height` in m). [`grid`] makes the axes the sorted distinct values (within
//! [`TOL`]) and orders the gaits row-major, last axis fastest; descending or shuffled source
//! order does not matter. [`slice`] removes an axis by linear interpolation at one value (the
//! same weights the runtime uses across vx and vy), [`drop_constant`] removes axes with one
//! value. `mtc-gait/1` holds at most the axes `vx`, `vy` ([`check_velocity_axes`]).
use crate::gait::{Axis, Domain, Gait, Phase};

/// Two coordinates closer than this are the same grid value.
pub const TOL: f64 = 1e-9;

/// The axes `mtc-gait/1` (and the runtime's interpolation) knows, in order.
pub const VELOCITY_AXES: [&str; 2] = ["vx", "vy"];

/// Gaits on a grid: one axis per coordinate name (constant ones included, with one value).
#[derive(Debug, Clone)]
pub struct Gridded {
    /// Axes, each strictly increasing.
    pub axes: Vec<Axis>,
    /// Row-major over `axes` (last fastest); `velocity` snapped to the axis values.
    pub gaits: Vec<Gait>,
}

fn fmt(x: f64) -> String {
    let r = (x * 1e6).round() / 1e6;
    format!("{}", r + 0.0)
}

fn point(names: &[String], v: &[f64]) -> String {
    if names.len() == 1 {
        return format!("{} = {}", names[0], fmt(v[0]));
    }
    format!("({}) = ({})", names.join(", "), v.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", "))
}

fn distinct(mut vals: Vec<f64>) -> Vec<f64> {
    vals.sort_by(f64::total_cmp);
    vals.dedup_by(|a, b| (*a - *b).abs() < TOL);
    vals
}

fn find(axis: &[f64], x: f64) -> Option<usize> {
    axis.iter().position(|v| (v - x).abs() < TOL)
}

/// Checks that `pts` (one coordinate per entry of `names` each) are a complete grid, each
/// point once: the checks of [`grid`] without the gaits (for importers that need the grid
/// before building gaits, e.g. to find mirrored points).
pub fn check_points(names: &[String], pts: &[Vec<f64>]) -> Result<(), String> {
    let gaits = pts
        .iter()
        .map(|v| Gait {
            velocity: v.clone(),
            step_time: 1.0,
            phase: Phase { variable: "time".into(), t0: 0.0, tf: 1.0 },
            bezier_degree: 0,
            step_width: None,
            right: empty(crate::gait::Stance::Right),
            left: empty(crate::gait::Stance::Left),
            orbit: None,
        })
        .collect();
    grid(names, gaits).map(|_| ())
}

fn empty(stance: crate::gait::Stance) -> Domain {
    Domain { stance, outputs: vec![], coefficients: vec![], phase: None, relabeled_from: None, fit_residual: None, samples: None }
}

/// Puts `gaits` (coordinates in `velocity`, one per entry of `names`) on a complete grid.
/// Errors: a non-finite coordinate, two gaits at one point, or points that are not a grid
/// (the message says what shape they are instead, see [`describe_points`]).
pub fn grid(names: &[String], mut gaits: Vec<Gait>) -> Result<Gridded, String> {
    if gaits.is_empty() {
        return Err("no gaits".into());
    }
    for (k, g) in gaits.iter().enumerate() {
        if g.velocity.len() != names.len() {
            return Err(format!("gait {}: {} coordinates, expected {} ({})", k + 1, g.velocity.len(), names.len(), names.join(", ")));
        }
        if let Some(x) = g.velocity.iter().find(|x| !x.is_finite()) {
            return Err(format!("gait {}: coordinate {x} is not finite", k + 1));
        }
    }
    let axes: Vec<Axis> = names
        .iter()
        .enumerate()
        .map(|(i, n)| Axis { name: n.clone(), values: distinct(gaits.iter().map(|g| g.velocity[i]).collect()) })
        .collect();
    let index = |v: &[f64]| -> usize {
        let mut i = 0;
        for (a, x) in axes.iter().zip(v) {
            i = i * a.values.len() + find(&a.values, *x).unwrap_or(0);
        }
        i
    };
    gaits.sort_by_key(|g| index(&g.velocity));
    for w in gaits.windows(2) {
        if index(&w[0].velocity) == index(&w[1].velocity) {
            return Err(format!("two gaits at {}", point(names, &w[0].velocity)));
        }
    }
    let n: usize = axes.iter().map(|a| a.values.len()).product();
    if gaits.len() != n {
        let pts: Vec<Vec<f64>> = gaits.iter().map(|g| g.velocity.clone()).collect();
        return Err(format!("velocity points are not a grid: {}", describe_points(names, &pts)));
    }
    for g in &mut gaits {
        for (a, x) in axes.iter().zip(g.velocity.iter_mut()) {
            *x = a.values[find(&a.values, *x).unwrap_or(0)];
        }
    }
    Ok(Gridded { axes, gaits })
}

/// What shape a set of distinct points has when it is not a complete grid, one line:
/// `31 points on the line vx = vy`, or the grid their values span and the points missing.
pub fn describe_points(names: &[String], pts: &[Vec<f64>]) -> String {
    let n = pts.len();
    let axes: Vec<Vec<f64>> = (0..names.len()).map(|i| distinct(pts.iter().map(|p| p[i]).collect())).collect();
    let varying: Vec<usize> = (0..names.len()).filter(|&i| axes[i].len() > 1).collect();
    if n >= 3 && varying.len() >= 2 {
        // collinear? direction from the two points farthest apart along the first varying axis
        let (a, b) = (varying[0], varying[1]);
        let lo = pts.iter().min_by(|p, q| p[a].total_cmp(&q[a])).cloned().unwrap_or_default();
        let hi = pts.iter().max_by(|p, q| p[a].total_cmp(&q[a])).cloned().unwrap_or_default();
        let d: Vec<f64> = hi.iter().zip(&lo).map(|(h, l)| h - l).collect();
        let scale = d.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-12);
        let on_line = pts.iter().all(|p| {
            let s = (p[a] - lo[a]) / d[a];
            p.iter().zip(&lo).zip(&d).all(|((x, l), dd)| (x - (l + s * dd)).abs() < 1e-6 * scale.max(1.0))
        });
        if on_line && varying.len() == 2 && names.len() == 2 {
            let slope = d[b] / d[a];
            let icpt = lo[b] - slope * lo[a];
            let (x, y) = (&names[a], &names[b]);
            let line = if icpt.abs() < 1e-9 && (slope - 1.0).abs() < 1e-9 {
                format!("{x} = {y}")
            } else if icpt.abs() < 1e-9 && (slope + 1.0).abs() < 1e-9 {
                format!("{y} = -{x}")
            } else {
                format!("{y} = {} {x} + {}", fmt(slope), fmt(icpt))
            };
            return format!("{n} points on the line {line} (a grid needs every combination of the {x} and {y} values)");
        }
        if on_line {
            return format!("{n} points on a line through {} and {}", point(names, &lo), point(names, &hi));
        }
    }
    let total: usize = axes.iter().map(|a| a.len()).product();
    let shape = axes.iter().zip(names).map(|(a, nm)| format!("{} {nm}", a.len())).collect::<Vec<_>>().join(" x ");
    if total > 1_000_000 {
        return format!("{n} points scattered over {shape} distinct values");
    }
    // which grid points are taken (by their index tuples), then the ones that are not
    let taken: std::collections::HashSet<Vec<usize>> =
        pts.iter().map(|q| q.iter().zip(&axes).map(|(x, a)| find(a, *x).unwrap_or(0)).collect()).collect();
    let mut missing = Vec::new();
    let mut idx = vec![0usize; names.len()];
    'all: loop {
        if !taken.contains(&idx) {
            missing.push(idx.iter().zip(&axes).map(|(i, a)| a[*i]).collect::<Vec<f64>>());
        }
        for k in (0..idx.len()).rev() {
            idx[k] += 1;
            if idx[k] < axes[k].len() {
                continue 'all;
            }
            idx[k] = 0;
        }
        break;
    }
    let first = missing.iter().take(3).map(|p| point(names, p)).collect::<Vec<_>>().join(", ");
    format!(
        "{n} points, but their values span a {shape} grid of {total}: {} missing, e.g. {first}{}",
        missing.len(),
        if missing.len() > 3 { ", ..." } else { "" }
    )
}

/// Removes axis `name` by linear interpolation at `value` between its two neighbouring values
/// (exactly the gaits of a grid value when `value` is one). Errors when the axis does not
/// exist or `value` lies outside it.
pub fn slice(g: Gridded, name: &str, value: f64) -> Result<(Gridded, String), String> {
    let Some(ax) = g.axes.iter().position(|a| a.name == name) else {
        let names = g.axes.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", ");
        return Err(format!("--slice {name}={}: no axis {name:?} (axes: {names})", fmt(value)));
    };
    let vals = &g.axes[ax].values;
    let (lo, hi) = (vals[0], vals[vals.len() - 1]);
    if !value.is_finite() || value < lo - TOL || value > hi + TOL {
        return Err(format!("--slice {name}={}: outside the grid's {name} values {}..{}", fmt(value), fmt(lo), fmt(hi)));
    }
    let (i, t, note) = match find(vals, value) {
        Some(i) => (i, 0.0, format!("{name}={} (a grid value)", fmt(vals[i]))),
        None => {
            let i = vals.windows(2).position(|w| value > w[0] && value < w[1]).unwrap_or(0);
            let t = (value - vals[i]) / (vals[i + 1] - vals[i]);
            (i, t, format!("{name}={} (linear between {} and {})", fmt(value), fmt(vals[i]), fmt(vals[i + 1])))
        }
    };
    let stride: usize = g.axes[ax + 1..].iter().map(|a| a.values.len()).product();
    let len = vals.len();
    let mut axes = g.axes.clone();
    axes.remove(ax);
    let n: usize = axes.iter().map(|a| a.values.len()).product();
    let mut gaits = Vec::with_capacity(n);
    for k in 0..n {
        // k = outer * stride + inner over the remaining axes; the sliced axis sits between
        let (outer, inner) = (k / stride, k % stride);
        let at = |j: usize| (outer * len + j) * stride + inner;
        let mut out = if t == 0.0 { g.gaits[at(i)].clone() } else { blend(&g.gaits[at(i)], &g.gaits[at(i + 1)], t)? };
        out.velocity.remove(ax);
        gaits.push(out);
    }
    Ok((Gridded { axes, gaits }, note))
}

/// `(1 - t) a + t b`: coefficients, step time and phase blended as the runtime blends across
/// the grid; samples, orbit and fit residuals (which do not blend) are dropped.
fn blend(a: &Gait, b: &Gait, t: f64) -> Result<Gait, String> {
    let mix = |x: f64, y: f64| (1.0 - t) * x + t * y;
    if a.bezier_degree != b.bezier_degree {
        return Err(format!("gaits at {:?} and {:?} have different Bezier degrees", a.velocity, b.velocity));
    }
    let phase = |p: &Phase, q: &Phase| Phase { variable: p.variable.clone(), t0: mix(p.t0, q.t0), tf: mix(p.tf, q.tf) };
    let domain = |x: &Domain, y: &Domain, pa: &Phase, pb: &Phase| -> Result<Domain, String> {
        if x.outputs != y.outputs || x.coefficients.len() != y.coefficients.len() {
            return Err(format!("gaits at {:?} and {:?} have different outputs", a.velocity, b.velocity));
        }
        let coefficients =
            x.coefficients.iter().zip(&y.coefficients).map(|(r, s)| r.iter().zip(s).map(|(u, v)| mix(*u, *v)).collect()).collect();
        let own = match (&x.phase, &y.phase) {
            (None, None) => None,
            (p, q) => Some(phase(p.as_ref().unwrap_or(pa), q.as_ref().unwrap_or(pb))),
        };
        Ok(Domain {
            stance: x.stance,
            outputs: x.outputs.clone(),
            coefficients,
            phase: own,
            relabeled_from: if x.relabeled_from == y.relabeled_from { x.relabeled_from } else { None },
            fit_residual: None,
            samples: None,
        })
    };
    let ph = phase(&a.phase, &b.phase);
    Ok(Gait {
        velocity: a.velocity.clone(),
        step_time: ph.tf - ph.t0,
        right: domain(&a.right, &b.right, &a.phase, &b.phase)?,
        left: domain(&a.left, &b.left, &a.phase, &b.phase)?,
        phase: ph,
        bezier_degree: a.bezier_degree,
        step_width: match (a.step_width, b.step_width) {
            (Some(x), Some(y)) => Some(mix(x, y)),
            _ => None,
        },
        orbit: None,
    })
}

/// Drops axes with a single value (a constant vy gives a 1-D grid in vx), unless there is
/// only one gait: a single gait keeps its coordinates (its speed).
pub fn drop_constant(mut g: Gridded) -> Gridded {
    if g.gaits.len() <= 1 {
        return g;
    }
    let keep: Vec<bool> = g.axes.iter().map(|a| a.values.len() > 1).collect();
    g.axes.retain(|a| a.values.len() > 1);
    for gait in &mut g.gaits {
        let mut k = keep.iter();
        gait.velocity.retain(|_| *k.next().unwrap_or(&true));
    }
    g
}

/// Refuses axes other than `vx`, `vy` (in that order): they need `--slice NAME=VALUE`.
pub fn check_velocity_axes(g: &Gridded) -> Result<(), String> {
    let extra: Vec<&Axis> = g.axes.iter().filter(|a| !VELOCITY_AXES.contains(&a.name.as_str())).collect();
    if let Some(a) = extra.first() {
        let all = g
            .axes
            .iter()
            .map(|a| format!("{} {}..{} ({})", a.name, fmt(a.values[0]), fmt(a.values[a.values.len() - 1]), a.values.len()))
            .collect::<Vec<_>>();
        return Err(format!(
            "{}-D grid ({}); mtc-gait/1 holds a grid over vx and vy only: import a slice with --slice {}=VALUE",
            g.axes.len(),
            all.join(", "),
            a.name
        ));
    }
    Ok(())
}
