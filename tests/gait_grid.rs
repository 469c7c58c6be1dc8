//! Gridding imported gaits (`mtc_tools::gait::import::grid`): any storage order to row-major,
//! point sets that are not grids described by their shape, slicing an extra axis (walking
//! height) by linear interpolation, and merging libraries.
use mtc_tools::gait::import::grid::{check_velocity_axes, describe_points, drop_constant, grid, slice};
use mtc_tools::gait::import::{gait, library, source_domain};
use mtc_tools::gait::merge::{merge, Input};
use mtc_tools::gait::*;

fn g(v: &[f64], a: f64, step: f64) -> Gait {
    let names = ["base_roll", "stance_leg_length"];
    let right = source_domain(Stance::Right, &names, vec![vec![a, 2.0 * a, -a], vec![0.9, 0.8 + a, 0.9]]);
    let left = source_domain(Stance::Left, &names, vec![vec![-a, -2.0 * a, a], vec![0.9, 0.8 + a, 0.9]]);
    gait(v.to_vec(), Phase { variable: "time".into(), t0: 0.0, tf: step }, right, left)
}

fn names(n: &[&str]) -> Vec<String> {
    n.iter().map(|s| s.to_string()).collect()
}

#[test]
fn grid_sorts_any_order_row_major() {
    // vy stored descending, vx shuffled
    let mut gs = Vec::new();
    for vx in [0.5, -0.5, 0.0] {
        for vy in [0.2, 0.0, -0.2] {
            gs.push(g(&[vx, vy], vx * 10.0 + vy, 0.4));
        }
    }
    let r = grid(&names(&["vx", "vy"]), gs).unwrap();
    assert_eq!(r.axes[0].values, vec![-0.5, 0.0, 0.5]);
    assert_eq!(r.axes[1].values, vec![-0.2, 0.0, 0.2]);
    for (k, x) in r.gaits.iter().enumerate() {
        let want = [r.axes[0].values[k / 3], r.axes[1].values[k % 3]];
        assert_eq!(x.velocity, want);
        assert_eq!(x.right.coefficients[0][0], want[0] * 10.0 + want[1]);
    }
}

#[test]
fn point_sets_that_are_not_grids_say_their_shape() {
    let n = names(&["vx", "vy"]);
    let line: Vec<Vec<f64>> = (0..31).map(|k| vec![k as f64 * 0.1 - 1.5, k as f64 * 0.1 - 1.5]).collect();
    assert!(describe_points(&n, &line).starts_with("31 points on the line vx = vy"), "{}", describe_points(&n, &line));
    let anti: Vec<Vec<f64>> = (0..5).map(|k| vec![k as f64, -(k as f64)]).collect();
    assert!(describe_points(&n, &anti).starts_with("5 points on the line vy = -vx"));
    let other: Vec<Vec<f64>> = (0..4).map(|k| vec![k as f64, 0.5 * k as f64 + 0.1]).collect();
    assert!(describe_points(&n, &other).starts_with("4 points on the line vy = 0.5 vx + 0.1"), "{}", describe_points(&n, &other));
    let holes = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![2.0, 0.0], vec![0.0, 1.0], vec![2.0, 1.0]];
    assert_eq!(describe_points(&n, &holes), "5 points, but their values span a 3 vx x 2 vy grid of 6: 1 missing, e.g. (vx, vy) = (1, 1)");
    let gs: Vec<Gait> = holes.iter().map(|v| g(v, 0.1, 0.4)).collect();
    let e = grid(&n, gs).unwrap_err();
    assert!(e.starts_with("velocity points are not a grid: 5 points"), "{e}");
    let e = grid(&n, vec![g(&[0.0, 0.0], 0.1, 0.4), g(&[0.0, 1e-12], 0.2, 0.4)]).unwrap_err();
    assert_eq!(e, "two gaits at (vx, vy) = (0, 0)");
}

fn three_d() -> Vec<Gait> {
    let mut gs = Vec::new();
    for vx in [0.0, 1.0] {
        for vy in [-0.1, 0.1] {
            for (k, h) in [0.65, 0.8, 1.0].iter().enumerate() {
                gs.push(g(&[vx, vy, *h], vx + vy + k as f64, 0.3 + 0.05 * k as f64));
            }
        }
    }
    gs
}

#[test]
fn slicing_height_interpolates_linearly_and_keeps_grid_values_exact() {
    let n = names(&["vx", "vy", "height"]);
    let full = grid(&n, three_d()).unwrap();
    let e = check_velocity_axes(&full).unwrap_err();
    assert!(e.starts_with("3-D grid (vx 0..1 (2), vy -0.1..0.1 (2), height 0.65..1 (3))") && e.contains("--slice height=VALUE"), "{e}");
    // a grid value: exactly those gaits, samples and all
    let (s, note) = slice(full.clone(), "height", 0.8).unwrap();
    assert_eq!(note, "height=0.8 (a grid value)");
    assert_eq!(s.axes.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), ["vx", "vy"]);
    for x in &s.gaits {
        let want = g(&[x.velocity[0], x.velocity[1]], x.velocity[0] + x.velocity[1] + 1.0, 0.35);
        assert_eq!(x.right.coefficients, want.right.coefficients);
        assert_eq!(x.step_time, 0.35);
    }
    // between 0.8 and 1.0: t = 0.25
    let (s, note) = slice(full.clone(), "height", 0.85).unwrap();
    assert_eq!(note, "height=0.85 (linear between 0.8 and 1)");
    for x in &s.gaits {
        let a = x.velocity[0] + x.velocity[1] + 1.25;
        assert!((x.right.coefficients[0][1] - 2.0 * a).abs() < 1e-12);
        assert!((x.left.coefficients[1][1] - (0.8 + a)).abs() < 1e-12);
        assert!((x.step_time - (0.75 * 0.35 + 0.25 * 0.4)).abs() < 1e-12);
        assert!((x.phase.tf - x.step_time).abs() < 1e-15);
    }
    check_velocity_axes(&s).unwrap();
    assert!(slice(full.clone(), "height", 1.2).unwrap_err().contains("outside the grid's height values 0.65..1"));
    assert!(slice(full, "speed", 1.0).unwrap_err().contains("no axis \"speed\" (axes: vx, vy, height)"));
}

#[test]
fn constant_axes_drop_unless_single_gait() {
    let n = names(&["vx", "vy"]);
    let r = drop_constant(grid(&n, vec![g(&[0.0, 0.0], 0.1, 0.4), g(&[0.5, 0.0], 0.2, 0.4)]).unwrap());
    assert_eq!(r.axes.len(), 1);
    assert_eq!(r.gaits[1].velocity, vec![0.5]);
    let r = drop_constant(grid(&n, vec![g(&[0.5, 0.1], 0.1, 0.4)]).unwrap());
    assert_eq!(r.axes.len(), 2);
    assert_eq!(r.gaits[0].velocity, vec![0.5, 0.1]);
}

fn single(v: &[f64], a: f64, terrain: Terrain) -> Input {
    let n: Vec<&str> = ["vx", "vy"][..v.len()].to_vec();
    let r = drop_constant(grid(&names(&n), vec![g(v, a, 0.4)]).unwrap());
    let mut lib = library(Grid { axes: r.axes }, r.gaits);
    lib.terrain = terrain;
    lib.provenance.source_format = "frost-solution-mat".into();
    Input { name: format!("v{a}.json"), sha256: format!("{a}"), lib }
}

#[test]
fn merge_builds_a_grid_and_refuses_duplicates_holes_and_conflicts() {
    let m = merge(&[single(&[0.5], 2.0, Terrain::Flat), single(&[0.0], 1.0, Terrain::Unknown)]).unwrap();
    assert_eq!(m.grid.axes.len(), 1);
    assert_eq!(m.grid.axes[0].values, vec![0.0, 0.5]);
    assert_eq!(m.gaits[1].right.coefficients[0][0], 2.0);
    assert_eq!(m.terrain, Terrain::Flat);
    assert_eq!(m.provenance.source, "v2.json + v1.json");
    assert_eq!(m.provenance.source_format, "merge of frost-solution-mat");
    // 2-D, one without vy (vy = 0)
    let m = merge(&[
        single(&[0.0], 1.0, Terrain::Flat),
        single(&[0.0, 0.1], 2.0, Terrain::Flat),
        single(&[0.5, 0.0], 3.0, Terrain::Flat),
        single(&[0.5, 0.1], 4.0, Terrain::Flat),
    ])
    .unwrap();
    assert_eq!(m.grid.axes.iter().map(|a| a.values.clone()).collect::<Vec<_>>(), vec![vec![0.0, 0.5], vec![0.0, 0.1]]);
    let e = merge(&[single(&[0.0], 1.0, Terrain::Flat), single(&[0.0, 0.0], 2.0, Terrain::Flat)]).unwrap_err();
    assert_eq!(e, "v1.json and v2.json both have a gait at vx = 0, vy = 0");
    let e = merge(&[single(&[0.0, 0.0], 1.0, Terrain::Flat), single(&[0.5, 0.1], 2.0, Terrain::Flat)]).unwrap_err();
    assert!(
        e.starts_with("the gaits do not fill a velocity grid: 2 points, but their values span a 2 vx x 2 vy grid of 4: 2 missing"),
        "{e}"
    );
    let e = merge(&[single(&[0.0], 1.0, Terrain::Flat), single(&[0.5], 2.0, Terrain::March)]).unwrap_err();
    assert!(e.starts_with("v2.json: terrain march differs from v1.json's flat"), "{e}");
    let mut none = single(&[0.5], 3.0, Terrain::Flat);
    none.lib.grid.axes.clear();
    none.lib.gaits[0].velocity.clear();
    let e = merge(&[single(&[0.0], 1.0, Terrain::Flat), none]).unwrap_err();
    assert!(e.starts_with("v3.json: no velocity grid axes, so its gait's speed is unknown"), "{e}");
    let mut b = single(&[0.5], 2.0, Terrain::Flat);
    b.lib.gaits[0].right.outputs[0] = "torso_roll".into();
    b.lib.gaits[0].left.outputs[0] = "torso_roll".into();
    let e = merge(&[single(&[0.0], 1.0, Terrain::Flat), b]).unwrap_err();
    assert!(e.starts_with("v2.json: outputs [torso_roll, stance_leg_length] differ from v1.json's"), "{e}");
}
