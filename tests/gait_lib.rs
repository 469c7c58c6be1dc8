//! Gait libraries on synthetic data: relabeling rules, validation messages, grid evaluation,
//! terrain specs, samples fitting.
use mtc::bezier::{eval as bez, Eval};
use mtc_tools::gait::eval::{blend, eval, eval_blended, Blended, EvalError};
use mtc_tools::gait::import::{grid_gaits, library, phase_from_range, rows_col_major};
use mtc_tools::gait::relabel::{mirror_name, mirror_sign, relabel};
use mtc_tools::gait::samples::{fit_library, SamplesFile};
use mtc_tools::gait::validate::validate;
use mtc_tools::gait::*;

fn domain(stance: Stance, outputs: &[&str], rows: Vec<Vec<f64>>) -> Domain {
    Domain {
        stance,
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        coefficients: rows,
        phase: None,
        relabeled_from: None,
        fit_residual: None,
        samples: None,
    }
}

fn gait(v: Vec<f64>, step: f64, scale: f64) -> Gait {
    let names = ["base_roll", "stance_leg_length"];
    let rows = vec![vec![0.1 * scale, 0.2 * scale, 0.3 * scale], vec![0.8, 0.7 + scale, 0.8]];
    let right = domain(Stance::Right, &names, rows.clone());
    let left = relabel(&right).unwrap();
    Gait {
        velocity: v,
        step_time: step,
        phase: Phase { variable: "time".into(), t0: 0.0, tf: step },
        bezier_degree: 2,
        step_width: None,
        right,
        left,
        orbit: None,
    }
}

fn lib_1d() -> GaitLibrary {
    let gaits = vec![gait(vec![-0.5, 0.0], 0.4, 1.0), gait(vec![0.5, 0.0], 0.3, 3.0), gait(vec![0.0, 0.0], 0.35, 2.0)];
    let (grid, gaits) = grid_gaits(gaits).unwrap();
    library(grid, gaits)
}

#[test]
fn relabel_rule_table() {
    assert_eq!(mirror_name("left_hip_abduction"), "right_hip_abduction");
    assert_eq!(mirror_name("right_toe"), "left_toe");
    assert_eq!(mirror_name("stance_hip_yaw"), "stance_hip_yaw");
    assert_eq!(mirror_name("p_st_sw_y"), "p_st_sw_y");
    assert_eq!(mirror_name("r_c"), "r_c");
    for n in ["base_roll", "swing_hip_yaw", "left_hip_abduction", "right_rotation", "p_st_sw_y", "torso_roll"] {
        assert_eq!(mirror_sign(n), -1.0, "{n}");
    }
    for n in ["base_pitch", "stance_leg_length", "left_knee", "p_st_sw_x", "swing_toe_pitch", "r_c"] {
        assert_eq!(mirror_sign(n), 1.0, "{n}");
    }
}

#[test]
fn relabel_swaps_legs_and_negates_lateral_outputs() {
    let names = ["left_hip_abduction", "left_knee", "right_hip_abduction", "right_knee"];
    let right = domain(Stance::Right, &names, vec![vec![1.0, 2.0], vec![3.0, 4.0], vec![5.0, 6.0], vec![7.0, 8.0]]);
    let left = relabel(&right).unwrap();
    assert_eq!(left.stance, Stance::Left);
    assert_eq!(left.relabeled_from, Some(Stance::Right));
    assert_eq!(left.outputs, right.outputs);
    assert_eq!(left.coefficients, vec![vec![-5.0, -6.0], vec![7.0, 8.0], vec![-1.0, -2.0], vec![3.0, 4.0]]);
    // relabeling twice gives the original back
    let back = relabel(&left).unwrap();
    assert_eq!(back.coefficients, right.coefficients);
    // a name without a mirror is an error
    let lonely = domain(Stance::Right, &["left_knee"], vec![vec![1.0]]);
    assert!(relabel(&lonely).unwrap_err().contains("no output \"right_knee\""));
}

#[test]
fn relabel_negated_zero_is_positive_zero() {
    let right = domain(Stance::Right, &["stance_hip_yaw", "r_c"], vec![vec![0.0, 0.0, 1.0], vec![0.0, 0.9, 0.9]]);
    let left = relabel(&right).unwrap();
    assert_eq!(left.coefficients[0], vec![0.0, 0.0, -1.0]);
    assert!(left.coefficients[0][..2].iter().all(|a| a.is_sign_positive()), "{:?}", left.coefficients[0]);
}

#[test]
fn phase_range_either_order_and_column_major_rows() {
    let p = phase_from_range(&[0.4, 0.0]).unwrap();
    assert_eq!((p.t0, p.tf), (0.0, 0.4));
    assert_eq!(phase_from_range(&[0.0, 0.4]).unwrap(), p);
    assert!(phase_from_range(&[0.4, 0.4]).is_err());
    // 2 outputs x 3 coefficients stored column-major
    assert_eq!(rows_col_major(&[1.0, 10.0, 2.0, 20.0, 3.0, 30.0], 2).unwrap(), vec![vec![1.0, 2.0, 3.0], vec![10.0, 20.0, 30.0]]);
    assert!(rows_col_major(&[1.0; 7], 2).is_err());
}

#[test]
fn grid_is_built_sorted_and_1d_when_vy_is_constant() {
    let lib = lib_1d();
    assert_eq!(lib.grid.axes.len(), 1);
    assert_eq!(lib.grid.axes[0].values, vec![-0.5, 0.0, 0.5]);
    assert_eq!(lib.gaits[1].velocity, vec![0.0]);
    assert_eq!(lib.gaits[1].step_time, 0.35);
    validate(&lib).unwrap();
    // a 2x2 grid with one point missing is refused
    let g = vec![gait(vec![0.0, 0.0], 0.4, 1.0), gait(vec![1.0, 0.0], 0.4, 1.0), gait(vec![0.0, 1.0], 0.4, 1.0)];
    let e = grid_gaits(g).unwrap_err();
    assert!(e.contains("not a grid") && e.contains("1 missing, e.g. (vx, vy) = (1, 1)"), "{e}");
}

#[test]
fn validation_names_the_field() {
    let mut l = lib_1d();
    l.gaits[2].right.coefficients[1].pop();
    assert_eq!(validate(&l).unwrap_err(), "gaits[2].right.coefficients[1]: expected 3 values, found 2");
    let mut l = lib_1d();
    l.gaits[0].left.coefficients[0][1] = f64::NAN;
    assert_eq!(validate(&l).unwrap_err(), "gaits[0].left.coefficients[0][1]: NaN is not finite");
    let mut l = lib_1d();
    l.grid.axes[0].values = vec![-0.5, 0.5, 0.0];
    assert!(validate(&l).unwrap_err().starts_with("grid.axes[0].values[2]: 0 is not greater"));
    let mut l = lib_1d();
    l.gaits[1].step_time = 0.0;
    assert!(validate(&l).unwrap_err().starts_with("gaits[1].step_time: 0 (must be > 0)"));
    let mut l = lib_1d();
    l.gaits.pop();
    assert_eq!(validate(&l).unwrap_err(), "gaits: expected 3 gaits (the grid's points), found 2");
    let mut l = lib_1d();
    l.gaits[0].velocity = vec![];
    assert!(validate(&l).unwrap_err().starts_with("gaits[0].velocity: expected 1 values"));
    let mut l = lib_1d();
    l.gaits[0].right.samples = Some(Samples { coordinates: vec![], t: vec![0.0, 0.2, 0.1], q: vec![vec![0.0]; 3], dq: vec![vec![0.0]; 3] });
    assert!(validate(&l).unwrap_err().starts_with("gaits[0].right.samples.t[2]"));
}

#[test]
fn eval_interpolates_and_clamps() {
    let lib = lib_1d();
    let mut c = [0.0; 6];
    let mut out = [Eval::default(); 2];
    // halfway between vx = 0 (scale 2, T 0.35) and vx = 0.5 (scale 3, T 0.3)
    let b = eval(&lib, Stance::Right, &[0.25], 0.4, &mut c, &mut out).unwrap();
    assert!((b.step_time - 0.325).abs() < 1e-12 && !b.clamped);
    let a = [0.25, 0.5, 0.75];
    let want = bez(&a, 0.4);
    assert!((out[0].y - want.y).abs() < 1e-12);
    assert!((out[0].d1 - want.d1 / 0.325).abs() < 1e-12);
    assert!((out[0].d2 - want.d2 / (0.325 * 0.325)).abs() < 1e-9);
    // left stance: base_roll is negated
    eval(&lib, Stance::Left, &[0.25], 0.4, &mut c, &mut out).unwrap();
    assert!((out[0].y + want.y).abs() < 1e-12);
    // clamped beyond the edge: equals the edge gait
    let b = blend(&lib, Stance::Right, &[9.0], &mut c).unwrap();
    assert!(b.clamped && b.step_time == 0.3);
    assert!(c[..3].iter().zip([0.3, 0.6, 0.9]).all(|(u, v)| (u - v).abs() < 1e-12));
    // errors instead of panics
    assert_eq!(blend(&lib, Stance::Right, &[f64::NAN], &mut c).unwrap_err(), EvalError::NonFinite);
    assert_eq!(blend(&lib, Stance::Right, &[0.0], &mut c[..5]).unwrap_err(), EvalError::BufferTooSmall);
    assert_eq!(blend(&lib, Stance::Right, &[], &mut c).unwrap_err(), EvalError::VelocityDims);
    assert_eq!(eval(&lib, Stance::Right, &[0.0], 0.5, &mut c, &mut out[..1]).unwrap_err(), EvalError::BufferTooSmall);
    // a NaN phase, or a blended step time that is not a finite positive time
    let b = blend(&lib, Stance::Right, &[0.0], &mut c).unwrap();
    assert_eq!(eval_blended(&b, &c, f64::NAN, &mut out).unwrap_err(), EvalError::NonFinite);
    for t in [0.0, f64::INFINITY, f64::NAN] {
        let bad = Blended { step_time: t, ..b };
        assert_eq!(eval_blended(&bad, &c, 0.5, &mut out).unwrap_err(), EvalError::NonFinite, "step time {t}");
    }
}

#[test]
fn terrain_specs_round_trip() {
    for (s, t) in [
        ("flat", Terrain::Flat),
        ("march", Terrain::March),
        ("incline:8", Terrain::Incline { deg: 8.0 }),
        ("stairs:0.2x0.25", Terrain::Stairs { rise: 0.2, run: 0.25 }),
    ] {
        assert_eq!(Terrain::parse_spec(s).unwrap(), t);
        assert_eq!(Terrain::parse_spec(&t.spec()).unwrap(), t);
    }
    for bad in ["hill", "incline:", "incline:abc", "stairs:0.2", "stairs:0.2x0"] {
        assert!(Terrain::parse_spec(bad).is_err(), "{bad}");
    }
}

#[test]
fn samples_fit_to_library_with_relabeled_left() {
    // y = 0.1 + s^2 on the right side only; degree 3 fits exactly
    let t: Vec<f64> = (0..=10).map(|k| 0.04 * k as f64).collect();
    let y0: Vec<f64> = t.iter().map(|x| 0.1 + (x / 0.4).powi(2)).collect();
    let y1: Vec<f64> = t.iter().map(|x| (x / 0.4) * 0.5).collect();
    let json = serde_json::json!({
        "format": "mtc-samples/1", "terrain": {"kind": "flat"},
        "gaits": [{"right": {"outputs": ["torso_roll", "r_c"], "t": t, "y": [y0, y1]}}]
    });
    let sf: SamplesFile = serde_json::from_value(json.clone()).unwrap();
    let lib = fit_library(&sf, 3, true).unwrap_or_else(|e| panic!("{e}"));
    let g = &lib.gaits[0];
    assert_eq!((g.step_time, g.bezier_degree), (0.4, 3));
    assert!(g.right.fit_residual.as_ref().unwrap().iter().all(|r| *r < 1e-12));
    assert_eq!(g.left.relabeled_from, Some(Stance::Right));
    assert!((bez(&g.right.coefficients[0], 0.5).y - 0.35).abs() < 1e-12);
    assert!((bez(&g.left.coefficients[0], 0.5).y + 0.35).abs() < 1e-12);
    assert!((bez(&g.left.coefficients[1], 0.5).y - 0.25).abs() < 1e-12);
    // a short row is named
    let mut bad = json;
    bad["gaits"][0]["right"]["y"][1].as_array_mut().unwrap().pop();
    let sf: SamplesFile = serde_json::from_value(bad).unwrap();
    assert_eq!(fit_library(&sf, 3, false).unwrap_err(), "gaits[0].right.y[1]: expected 11 values (one per time), found 10");
}
