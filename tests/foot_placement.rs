//! Lateral foot placement: the generated tables against the direct method, the direct method
//! against Gong and Grizzle's closed form, clamping, NaN handling, symmetry, no allocation.
use mtc::Fault;
use mtc_tools::foot_placement::bench::{random_query, Rng};
use mtc_tools::foot_placement::lut::{lut, Lut};
use mtc_tools::foot_placement::{direct, direct_at, LateralModel, Query, N_EULER};
use mtc_tools::gait::{GaitLibrary, Stance};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

// ---- allocation counter (per thread, so parallel tests do not disturb each other) ----
struct Counting;
thread_local! { static ALLOCS: Cell<usize> = const { Cell::new(0) }; }
// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(p, l) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;
fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

fn root() -> std::path::PathBuf {
    mtc_tools::project::root()
}

/// Terrains with a trajectories/ file (all must have a compiled table in a full build).
fn terrains() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join("trajectories"))
        .map(|rd| {
            rd.flatten()
                .filter_map(|e| {
                    let p = e.path();
                    (p.extension().is_some_and(|x| x == "json")).then(|| p.file_stem().unwrap().to_string_lossy().to_string())
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn library(terrain: &str) -> (GaitLibrary, String) {
    let rel = format!("trajectories/{terrain}.json");
    let lib: GaitLibrary = serde_json::from_str(&std::fs::read_to_string(root().join(&rel)).unwrap()).unwrap();
    (lib, rel)
}

/// (terrain gait, model, table) for every gait of every terrain of trajectories/ (each has its
/// own table in the terrain's registry). Fails when a terrain has no compiled registry in a full
/// build, or when there is none at all.
fn cases() -> Vec<(String, LateralModel, Lut<'static>)> {
    let mut out = Vec::new();
    let all_compiled = std::env::var_os("MTC_TERRAINS").is_none();
    for t in terrains() {
        let (lib, rel) = library(&t);
        let models = LateralModel::all_of(&lib, &rel).unwrap();
        match mtc::terrain::find(&t) {
            Ok(tr) => {
                assert_eq!(tr.gaits.len(), models.len(), "{t}: one table per grid gait");
                for (k, (m, g)) in models.into_iter().zip(tr.gaits).enumerate() {
                    out.push((format!("{t}[{k}]"), m, Lut::of(&g.footplace).expect("valid table")));
                }
            }
            Err(e) => assert!(!all_compiled, "{e}"),
        }
    }
    assert!(!out.is_empty(), "no terrain with a compiled table: nothing checked (trajectories/ empty?)");
    out
}

#[test]
fn table_constants_match_the_model_of_the_gait_file() {
    for (t, m, l) in cases() {
        let p = l.params;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
        assert!(close(p.mass, m.mass) && close(p.g, m.g), "{t}: mass/g");
        assert!(close(p.step_time, m.step_time) && close(p.step_width, m.step_width), "{t}: T/W");
        assert!(close(p.h_bar, m.h_bar) && close(p.l_bar, m.l_bar), "{t}: H_bar/l_bar");
        assert!(close(p.y1, m.y1) && close(p.y2, m.y2), "{t}: y1/y2");
        assert!(close(p.p_z, m.p_z) && close(p.zdot_minus, m.zdot_minus), "{t}: p_z/zdot-");
        assert_eq!(p.n_euler, N_EULER as f64, "{t}: Euler sub-steps differ from the runtime's");
        assert_eq!(p.gait_index, m.gait_index as f64, "{t}: different gait picked");
        assert!(close(l.axes[2][l.axes[2].len() - 1], m.step_time), "{t}: time axis must span the step");
    }
}

#[test]
fn table_nodes_equal_the_direct_model() {
    // At the nodes the interpolation is exact: this isolates "same model" from resolution.
    for (t, m, l) in cases() {
        let mut worst: f64 = 0.0;
        for &y in l.axes[0] {
            for &yd in l.axes[1] {
                for &tl in l.axes[2] {
                    let (a, c) = l.interpolate(y, yd, tl);
                    assert!(!c);
                    let (l1, l2, lm) = m.predict(y, yd, tl);
                    for (x, e) in a.iter().zip([l1, l2, lm]) {
                        worst = worst.max((x - e).abs() / (1.0 + e.abs()));
                    }
                }
            }
        }
        eprintln!("{t}: max relative node difference table vs direct {worst:.2e}");
        assert!(worst < 1e-9, "{t}: table nodes differ from the Rust model by {worst:e}");
    }
}

#[test]
fn lut_matches_direct_within_2mm_over_random_points() {
    let n = 10_000;
    for (t, m, l) in cases() {
        let mut rng = Rng::new(42);
        let (mut worst, mut at, mut worst_l) = (0.0f64, None, 0.0f64);
        for _ in 0..n {
            let q = random_query(&mut rng, &l);
            let a = lut(&l, &q).unwrap();
            let d = direct(&m, &q).unwrap();
            assert!(!a.clamped && !d.clamped, "{t}: random point outside the table: {q:?}");
            let e = (a.y_des - d.y_des).abs();
            if e > worst {
                worst = e;
                at = Some(q);
            }
            assert!((a.l_des - d.l_des).abs() < 1e-9, "{t}: L_des differs");
            worst_l = worst_l.max((a.l_pred - d.l_pred).abs());
        }
        eprintln!(
            "{t}: {n} random points, max |y_des lut - direct| = {:.4} mm at {at:?}; max |L_pred diff| = {worst_l:.4} N m s",
            worst * 1e3
        );
        // L_pred (about 10 N m s nominal) is interpolated from the same table: 0.1 N m s is ~1 %.
        assert!(worst_l < 0.1, "{t}: L_pred LUT error {worst_l} N m s");
        assert!(worst < 2e-3, "{t}: LUT error {worst} m > 2 mm at {at:?}");
    }
}

#[test]
fn lut_clamps_outside_the_table_and_says_so() {
    for (t, _m, l) in cases() {
        let ax = l.axes;
        let (y0, y1) = (ax[0][0], ax[0][ax[0].len() - 1]);
        let (v0, v1) = (ax[1][0], ax[1][ax[1].len() - 1]);
        let tt = ax[2][ax[2].len() - 1];
        let base = Query { stance: Stance::Right, y: 0.5 * (y0 + y1), ydot: 0.5 * (v0 + v1), time_left: 0.5 * tt, vy: 0.1 };
        assert!(!lut(&l, &base).unwrap().clamped, "{t}: inside must not be clamped");
        for (out, face) in [
            (Query { y: y1 + 0.3, ..base }, Query { y: y1, ..base }),
            (Query { y: y0 - 0.3, ..base }, Query { y: y0, ..base }),
            (Query { ydot: v0 - 2.0, ..base }, Query { ydot: v0, ..base }),
            (Query { time_left: tt + 0.2, ..base }, Query { time_left: tt, ..base }),
            (Query { time_left: -0.1, ..base }, Query { time_left: 0.0, ..base }),
            (Query { stance: Stance::Left, y: -(y1 + 0.3), ..base }, Query { stance: Stance::Left, y: -y1, ..base }),
        ] {
            let a = lut(&l, &out).unwrap();
            let b = lut(&l, &face).unwrap();
            assert!(a.clamped, "{t}: {out:?} must be reported clamped");
            assert!(!b.clamped, "{t}: the face point {face:?} is inside");
            assert!((a.y_des - b.y_des).abs() < 1e-12, "{t}: clamped value must equal the face value");
        }
    }
}

#[test]
fn nan_and_inf_inputs_give_an_error_value() {
    for (t, m, l) in cases() {
        let base = Query { stance: Stance::Left, y: -0.1, ydot: 0.2, time_left: 0.1, vy: 0.0 };
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (q, field) in [
                (Query { y: bad, ..base }, "y"),
                (Query { ydot: bad, ..base }, "ydot"),
                (Query { time_left: bad, ..base }, "time_left"),
                (Query { vy: bad, ..base }, "vy"),
            ] {
                assert_eq!(lut(&l, &q), Err(Fault::FootPlacementInput(field)), "{t}: lut {field}={bad}");
                assert_eq!(direct(&m, &q), Err(Fault::FootPlacementInput(field)), "{t}: direct {field}={bad}");
            }
        }
    }
}

#[test]
fn left_stance_is_the_mirror_of_right_stance() {
    for (t, m, l) in cases() {
        let r = Query { stance: Stance::Right, y: 0.12, ydot: -0.2, time_left: 0.17, vy: 0.15 };
        let lq = Query { stance: Stance::Left, y: -0.12, ydot: 0.2, time_left: 0.17, vy: -0.15 };
        for (a, b) in [(lut(&l, &r).unwrap(), lut(&l, &lq).unwrap()), (direct(&m, &r).unwrap(), direct(&m, &lq).unwrap())] {
            assert_eq!(a.y_des, -b.y_des, "{t}");
            assert_eq!(a.l_pred, -b.l_pred, "{t}");
            assert!(a.y_des > 0.0, "{t}: right stance places the left foot to the left");
        }
    }
}

#[test]
fn evaluation_allocates_nothing() {
    for (t, m, l) in cases() {
        let mut rng = Rng::new(7);
        let qs: Vec<Query> = (0..200).map(|_| random_query(&mut rng, &l)).collect();
        let before = allocs();
        let mut acc = 0.0;
        for q in &qs {
            acc += lut(&l, q).unwrap().y_des + direct(&m, q).unwrap().y_des;
            let _ = lut(&l, &Query { y: f64::NAN, ..*q });
        }
        assert_eq!(allocs(), before, "{t}: evaluation allocated");
        assert!(acc.is_finite());
    }
}

// ---------------- the known case: constant height, Gong and Grizzle's closed form ----------------

const M: f64 = 31.9;
const G: f64 = 9.81;
const H: f64 = 0.9;
const T: f64 = 0.35;
const W: f64 = 0.27;

/// A one-gait library with a constant pendulum length r_c = H and theta_c = 0 (so z_c = H,
/// zdot- = 0), p_z = 0, through the same JSON path as real gait files.
fn constant_library() -> GaitLibrary {
    let n = 36;
    let t: Vec<f64> = (0..n).map(|i| T * i as f64 / (n - 1) as f64).collect();
    let st = serde_json::json!({"theta_c": 0.0, "L": 0.0, "r_c": H, "rdot_c": 0.0, "thetadot_c": 0.0});
    let dom = |s: &str| serde_json::json!({"stance": s, "outputs": ["p_st_sw_y"], "coefficients": [[0.0, W]]});
    serde_json::from_value(serde_json::json!({
        "format": "mtc-gait/1", "name": "const", "terrain": {"kind": "flat"}, "grid": {"axes": []},
        "gaits": [{"velocity": [], "step_time": T, "phase": {"variable": "time", "t0": 0.0, "tf": T},
                   "bezier_degree": 1, "right": dom("right"), "left": dom("left"),
                   "orbit": {"mass": M, "g": G, "t": t, "r_c": vec![H; n], "theta_c": vec![0.0; n], "L": vec![0.0; n],
                             "impact": {"minus": st, "plus": st, "p_st_sw": [0.3, 0.0]}}}],
        "provenance": {"source": "test", "sha256": "0", "tool": "test", "source_format": "mtc-template"}
    }))
    .unwrap()
}

/// Gong and Grizzle's closed form (DESIGN.md), written independently of the module: right
/// stance, u = -L_x the momentum in the y_dot-positive sense. Returns (y_des, L_x pred).
fn closed_form(y: f64, ydot: f64, tl: f64, vy: f64) -> (f64, f64) {
    let l = (G / H).sqrt();
    let u = M * H * ydot; // u = -L_x = m H ydot at constant height
    let y_f = (l * tl).cosh() * y + (l * tl).sinh() * u / (M * H * l);
    let u_f = M * H * l * (l * tl).sinh() * y + (l * tl).cosh() * u;
    // Desired L_x at the end of the next (left) step: -m H v_y + 1/2 m H W l tanh(l T/2).
    let lx_des = -M * H * vy + 0.5 * M * H * W * l * (l * T / 2.0).tanh();
    // Next step from y+ = y_f - p, u+ = u_f (L invariant at impact on flat ground, zdot = 0):
    // u_end = m H l sinh(lT) (y_f - p) + cosh(lT) u_f = -lx_des  ->  p
    let p = y_f - (-lx_des - (l * T).cosh() * u_f) / (M * H * l * (l * T).sinh());
    (p, -u_f)
}

fn queries() -> Vec<Query> {
    let mut v = Vec::new();
    for (i, &(y, yd, tl, vy)) in
        [(0.135, -0.24, 0.35, 0.0), (0.05, 0.3, 0.2, 0.2), (0.3, -0.7, 0.1, -0.4), (-0.1, 0.9, 0.33, 0.45), (0.2, 0.0, 0.0, 0.0)]
            .iter()
            .enumerate()
    {
        let stance = if i % 2 == 0 { Stance::Right } else { Stance::Left };
        let s = if stance == Stance::Right { 1.0 } else { -1.0 };
        v.push(Query { stance, y: s * y, ydot: s * yd, time_left: tl, vy: s * vy });
    }
    v
}

#[test]
fn constant_height_matches_gong_grizzle_closed_form_to_1e6() {
    // Forward Euler is first order: f(h) = f* + C h + O(h^2). Richardson extrapolation
    // 2 f(h/2) - f(h) removes the C h term; at N = 1e5 sub-steps (h ~ 3.5 us) the remaining
    // O(h^2) term is ~(l h)^2 ~ 1e-10 relative, far below 1e-6. The model (dynamics, momentum
    // transfer, L_des, mirror) is therefore exactly Gong and Grizzle's when H is constant.
    let lib = constant_library();
    let base = LateralModel::from_library(&lib, "const").unwrap();
    assert_eq!(base.zdot_minus, 0.0);
    let (m1, m2) = (base.clone().with_substeps(100_000), base.clone().with_substeps(200_000));
    for q in queries() {
        let s = if q.stance == Stance::Right { 1.0 } else { -1.0 };
        let (p_cf, l_cf) = closed_form(s * q.y, s * q.ydot, q.time_left, s * q.vy);
        let (a, b) = (direct(&m1, &q).unwrap(), direct(&m2, &q).unwrap());
        let y_rich = 2.0 * b.y_des - a.y_des;
        let l_rich = 2.0 * b.l_pred - a.l_pred;
        eprintln!("{q:?}: y_des {y_rich:.9} vs closed form {:.9}; L_pred {l_rich:.9} vs {:.9}", s * p_cf, s * l_cf);
        assert!((y_rich - s * p_cf).abs() < 1e-6, "y_des {y_rich} vs closed form {}", s * p_cf);
        assert!((l_rich - s * l_cf).abs() < 1e-6, "L_pred {l_rich} vs closed form {}", s * l_cf);
    }
}

#[test]
fn euler_converges_at_first_order_and_production_step_is_close() {
    let base = LateralModel::from_library(&constant_library(), "const").unwrap();
    let q = queries()[0];
    let (p_cf, _) = closed_form(q.y, q.ydot, q.time_left, q.vy);
    let err = |n: usize| (direct(&base.clone().with_substeps(n), &q).unwrap().y_des - p_cf).abs();
    let (e1, e2) = (err(1000), err(2000));
    eprintln!("Euler error vs closed form: N=1000 {e1:.3e} m, N=2000 {e2:.3e} m, ratio {:.3}; N={N_EULER} {:.3e} m", e1 / e2, err(N_EULER));
    assert!((e1 / e2 - 2.0).abs() < 0.1, "first-order convergence expected, ratio {}", e1 / e2);
    // The production step: a model error (not a LUT error), a few mm at most.
    assert!(err(N_EULER) < 5e-3, "N_EULER={N_EULER}: {} m from the closed form", err(N_EULER));
}

#[test]
fn direct_clamps_time_left_to_the_step() {
    let m = LateralModel::from_library(&constant_library(), "const").unwrap();
    let q = Query { stance: Stance::Right, y: 0.1, ydot: -0.2, time_left: T + 0.1, vy: 0.0 };
    let a = direct(&m, &q).unwrap();
    let b = direct(&m, &Query { time_left: T, ..q }).unwrap();
    assert!(a.clamped && !b.clamped);
    assert_eq!(a.y_des, b.y_des);
}

#[test]
fn placer_holds_the_last_good_placement_and_counts() {
    use mtc::foot_placement::{Placer, Status};
    for tr in mtc::terrain::TERRAINS {
        let t = tr.name;
        let mut p = Placer::new(tr).unwrap();
        let w = Lut::of(&tr.gaits[tr.representative()].footplace).unwrap().params.step_width;
        let bad = Query { stance: Stance::Right, y: f64::NAN, ydot: 0.0, time_left: 0.1, vy: 0.0 };
        let (a, s) = p.step(&bad);
        assert_eq!(s, Status::Held(Fault::FootPlacementInput("y")));
        assert_eq!(a.y_des, w, "{t}: safe value before any good query is W");
        let good = Query { stance: Stance::Left, y: -0.1, ydot: 0.1, time_left: 0.2, vy: 0.0 };
        let (g, s) = p.step(&good);
        assert_eq!(s, Status::Ok);
        let (h, s) = p.step(&Query { ydot: f64::INFINITY, ..good });
        assert_eq!(s, Status::Held(Fault::FootPlacementInput("ydot")));
        assert_eq!(h.y_des, g.y_des, "{t}: holds the last good placement");
        let (_, s) = p.step(&Query { y: -5.0, ..good });
        assert_eq!(s, Status::Clamped);
        assert_eq!((p.errors, p.clamps), (2, 1));
        assert_eq!(p.set_velocity([f64::NAN, 0.0]), Err(Fault::FootPlacementInput("velocity")));
    }
}

/// After a fault the held placement is put on the side of the *current* stance: a bad left-stance
/// query after a good right-stance one returns the mirrored value (-|y_des|, the swing foot to
/// the right), and the other way round; the magnitude is the last good one.
#[test]
fn placer_mirrors_the_held_placement_to_the_current_stance() {
    use mtc::foot_placement::{Placer, Status};
    for tr in mtc::terrain::TERRAINS {
        let t = tr.name;
        let mut p = Placer::new(tr).unwrap();
        let right = Query { stance: Stance::Right, y: 0.1, ydot: -0.1, time_left: 0.2, vy: 0.0 };
        let (g, s) = p.step(&right);
        assert_eq!(s, Status::Ok, "{t}");
        assert!(g.y_des > 0.05, "{t}: a right-stance placement is to the left: {}", g.y_des);
        let (h, s) = p.step(&Query { stance: Stance::Left, y: f64::NAN, ..right });
        assert_eq!(s, Status::Held(Fault::FootPlacementInput("y")), "{t}");
        assert_eq!(h.y_des, -g.y_des, "{t}: held on the left stance's side (mirrored)");
        assert_eq!((h.l_pred, h.l_des), (g.l_pred, g.l_des), "{t}: the rest is held as it was");
        let left = Query { stance: Stance::Left, y: -0.1, ydot: 0.1, time_left: 0.2, vy: 0.0 };
        let (g, s) = p.step(&left);
        assert_eq!(s, Status::Ok, "{t}");
        assert!(g.y_des < -0.05, "{t}: a left-stance placement is to the right: {}", g.y_des);
        let (h, _) = p.step(&Query { stance: Stance::Right, time_left: f64::NAN, ..left });
        assert_eq!(h.y_des, -g.y_des, "{t}: held on the right stance's side (mirrored)");
        let (h, _) = p.step(&Query { stance: Stance::Left, time_left: f64::NAN, ..left });
        assert_eq!(h.y_des, g.y_des, "{t}: same stance, same side");
        assert_eq!(p.errors, 3, "{t}");
    }
}

/// The placer interpolates the grid gaits' placements by the commanded velocity, as the direct
/// method does with the same weights: on a library with a velocity grid, midway between two
/// grid speeds it differs from both ends and matches the interpolated direct placements.
#[test]
fn placer_interpolates_across_the_velocity_grid_like_direct() {
    use mtc::foot_placement::Placer;
    let mut checked = 0;
    for tr in mtc::terrain::TERRAINS.iter().filter(|t| t.axes.first().is_some_and(|a| a.values.len() >= 2)) {
        let (lib, rel) = library(tr.name);
        let models = LateralModel::all_of(&lib, &rel).unwrap();
        let vs = tr.axes[0].values;
        let mut p = Placer::new(tr).unwrap();
        let q = Query { stance: Stance::Right, y: 0.12, ydot: -0.2, time_left: 0.25, vy: 0.05 };
        let mut at = |vx: f64| {
            p.set_velocity([vx, 0.0]).unwrap();
            let l = p.place(&q).unwrap();
            let w = tr.weights([vx, 0.0]).unwrap();
            (l, direct_at(&models, &w, &q).unwrap())
        };
        let (lo, hi, mid) = (at(vs[0]), at(vs[1]), at(0.5 * (vs[0] + vs[1])));
        for (l, d) in [lo, hi, mid] {
            assert!((l.y_des - d.y_des).abs() < 2e-3, "{}: lut {} vs direct {}", tr.name, l.y_des, d.y_des);
        }
        assert!((mid.0.y_des - 0.5 * (lo.0.y_des + hi.0.y_des)).abs() < 1e-12, "{}: linear in the weights", tr.name);
        assert!((lo.0.y_des - hi.0.y_des).abs() > 1e-6, "{}: the two grid gaits place alike: nothing interpolated", tr.name);
        assert!(at(vs[0] - 1.0).0.clamped, "{}: a command outside the grid is clamped and says so", tr.name);
        checked += 1;
    }
    if std::env::var_os("MTC_TERRAINS").is_none() {
        assert!(checked > 0, "no terrain with a velocity grid (flat has one)");
    }
}

/// With a lateral velocity axis, the left stance at command `(vx, vy)` is the mirror image of the
/// right stance at `(vx, -vy)` (the gaits' left step is the mirror of the right step at `-vy`, as in
/// `mtc::gait_table`): the placement of a left query equals the negated placement of its mirrored
/// right query under the mirrored command, and differs from the one under the same command.
#[test]
fn placer_left_stance_uses_the_gaits_at_the_mirrored_lateral_command() {
    use mtc::foot_placement::Placer;
    let mut checked = 0;
    for tr in mtc::terrain::TERRAINS.iter().filter(|t| t.axes.len() == 2) {
        let mut p = Placer::new(tr).unwrap();
        let vy = tr.axes[1].values.iter().copied().fold(0.0, f64::max) * 0.8;
        let left = Query { stance: Stance::Left, y: -0.1, ydot: 0.15, time_left: 0.2, vy };
        let right = Query { stance: Stance::Right, y: 0.1, ydot: -0.15, time_left: 0.2, vy: -vy };
        p.set_velocity([0.5, vy]).unwrap();
        let l = p.place(&left).unwrap();
        let same = p.place(&Query { stance: Stance::Right, ..right }).unwrap();
        p.set_velocity([0.5, -vy]).unwrap();
        let r = p.place(&right).unwrap();
        assert!((l.y_des + r.y_des).abs() < 1e-12, "{}: left {} vs mirrored right {}", tr.name, l.y_des, r.y_des);
        assert!((l.l_des + r.l_des).abs() < 1e-9, "{}: L_des {} vs {}", tr.name, l.l_des, r.l_des);
        assert!((l.y_des + same.y_des).abs() > 1e-3, "{}: the gaits at +vy and -vy place alike: nothing checked", tr.name);
        checked += 1;
    }
    if std::env::var_os("MTC_TERRAINS").is_none() {
        assert!(checked > 0, "no terrain with a lateral velocity axis (flat has one)");
    }
}

#[test]
fn malformed_views_and_models_give_errors_not_panics() {
    for (t, m, l) in cases() {
        let q = Query { stance: Stance::Right, y: 0.1, ydot: 0.0, time_left: 0.2, vy: 0.0 };
        // a view whose public axes were edited after Lut::new: no node found, a degenerate line
        for k in 0..3 {
            let mut bad = l;
            bad.axes[k] = &[];
            assert_eq!(lut(&bad, &q), Err(Fault::FootPlacementDegenerate), "{t}: empty axis {k}");
            let one = [0.0];
            bad.axes[k] = &one;
            assert!(lut(&bad, &q).is_err(), "{t}: one-node axis {k}");
        }
        let mut bad = l;
        bad.data = &bad.data[..bad.data.len() / 2];
        let _ = lut(&bad, &q); // half the data: whatever it answers, it must not panic
                               // a model whose sampled H(t) was emptied, or with zero Euler sub-steps
        let mut mm = m.clone();
        mm.t.clear();
        mm.h.clear();
        mm.hdot.clear();
        assert!(direct(&mm, &q).is_err(), "{t}: empty model");
        let mut mm = m.clone();
        mm.n_euler = 0;
        assert!(direct(&mm, &q).is_ok(), "{t}: zero sub-steps are taken as one");
    }
}

/// The pieces both methods share (so the lut-vs-direct comparisons cannot see a bug in them),
/// against DESIGN.md's formulas worked by hand: `L_des = -m H v_y + ½ m H W l tanh(l T/2)`, the
/// line solve `y = y1 + (L_des - L1)(y2 - y1)/(L2 - L1)`, the left-stance mirror, the NaN check.
#[test]
fn shared_formulas_by_hand() {
    use mtc::foot_placement::{check, l_des, mirror, solve_line};
    let (m, h, w, t, vy) = (30.0f64, 0.9f64, 0.2, 0.4, 0.3);
    let l = (9.81 / h).sqrt();
    let want = -m * h * vy + 0.5 * m * h * w * l * (l * t / 2.0).tanh();
    assert!((l_des(m, h, l, w, t, vy) - want).abs() < 1e-12);
    assert!((l_des(m, h, l, w, t, 0.0) - 27.0 * 0.2 * l * (0.2 * l).tanh() / 2.0).abs() < 1e-12);
    // (0.1, 2) and (0.3, 6): L = 5 at 0.1 + 3 * 0.2 / 4 = 0.25
    assert!((solve_line(0.1, 0.3, 2.0, 6.0, 5.0).unwrap() - 0.25).abs() < 1e-15);
    assert!((solve_line(0.3, 0.1, 6.0, 2.0, 5.0).unwrap() - 0.25).abs() < 1e-15);
    assert_eq!(solve_line(0.1, 0.3, 2.0, 2.0, 5.0), Err(Fault::FootPlacementDegenerate));
    assert_eq!(solve_line(0.1, 0.3, 0.0, 1e-9, 5.0), Err(Fault::FootPlacementDegenerate), "|L2 - L1| <= 1e-9");
    assert_eq!(solve_line(0.1, 0.3, 0.0, -1e-9, 5.0), Err(Fault::FootPlacementDegenerate));
    assert!(solve_line(0.1, 0.3, 0.0, 2e-9, 5.0).is_ok() && solve_line(0.1, 0.3, 0.0, -2e-9, 5.0).is_ok());
    assert_eq!(solve_line(0.1, 0.3, 2.0, f64::NAN, 5.0), Err(Fault::FootPlacementDegenerate));
    assert_eq!(solve_line(0.1, 0.3, 2.0, 6.0, f64::INFINITY), Err(Fault::FootPlacementInput("y_des")));
    let q = Query { stance: Stance::Left, y: 0.1, ydot: -0.2, time_left: 0.3, vy: 0.4 };
    assert_eq!(mirror(&q), (-0.1, 0.2, -0.4, -1.0));
    assert_eq!(mirror(&Query { stance: Stance::Right, ..q }), (0.1, -0.2, 0.4, 1.0));
    assert_eq!(check(&q), Ok(()));
    for (k, name) in ["y", "ydot", "time_left", "vy"].into_iter().enumerate() {
        let mut b = q;
        *[&mut b.y, &mut b.ydot, &mut b.time_left, &mut b.vy][k] = if k % 2 == 0 { f64::NAN } else { f64::NEG_INFINITY };
        assert_eq!(check(&b), Err(Fault::FootPlacementInput(name)));
    }
}

/// The table's bracket takes the uniform-spacing estimate and corrects it by one node (its guard
/// against rounding). `Lut::new` accepts any strictly increasing axis, so an axis one node off
/// uniform exercises both corrections: values of `y²` (not reproduced by extrapolating from a
/// wrong cell) at y = 0.6 on [0, 0.9, 1] (estimate one too high) and y = 0.4 on [0, 0.1, 1]
/// (one too low), interpolated by hand in the right cell.
#[test]
fn table_bracket_corrects_an_estimate_one_node_off() {
    use mtc::foot_placement::lut::Lut;
    let params = [30.0, 9.81, 0.4, 0.2, 0.9, 3.3, 0.18, 0.22, 100.0, 0.02, -0.5, 0.5, 0.0, 0.0, 0.0];
    for (ax, y, want) in [([0.0, 0.9, 1.0], 0.6, 0.6 / 0.9 * 0.81), ([0.0, 0.1, 1.0], 0.4, 0.01 + (0.3 / 0.9) * (1.0 - 0.01))] {
        let (ydot, tl) = ([0.0, 1.0], [0.0, 1.0]);
        // [iy][iydot][it][channel]: L1 = y², L2 = 1 + y², L⁻ = 0
        let mut data = Vec::new();
        for yv in ax {
            for _ in 0..4 {
                data.extend([yv * yv, 1.0 + yv * yv, 0.0]);
            }
        }
        let t = Lut::new([&ax, &ydot, &tl], &data, &params).expect("a valid view");
        assert_eq!(t.bytes(), 3 * 2 * 2 * 3 * 8, "3 x 2 x 2 nodes, 3 channels of f64");
        let (v, clamped) = t.interpolate(y, 0.5, 0.5);
        assert!((v[0] - want).abs() < 1e-12 && (v[1] - 1.0 - want).abs() < 1e-12 && !clamped, "axis {ax:?} at {y}: {v:?}, want {want}");
    }
}

/// The placer's accessors and blend: the table of each interpolated gait (none past the used
/// ones), and every output (`y_des`, `L_pred`, `L_des`) the weighted sum of the tables' own.
#[test]
fn placer_tables_and_every_output_blended() {
    use mtc::foot_placement::Placer;
    for tr in mtc::terrain::TERRAINS {
        let p = Placer::new(tr).unwrap();
        let t0 = p.table(0).expect("the representative gait's table");
        assert_eq!(t0.params, Lut::of(&tr.gaits[tr.representative()].footplace).unwrap().params, "{}", tr.name);
        assert!(p.table(4).is_none());
        let q = Query { stance: Stance::Right, y: 0.08, ydot: -0.15, time_left: 0.22, vy: 0.1 };
        let got = p.place(&q).unwrap();
        let own = lut(t0, &q).unwrap();
        // at the representative command the weight is all on its gait
        assert!((got.y_des - own.y_des).abs() < 1e-12 && (got.l_pred - own.l_pred).abs() < 1e-12, "{}", tr.name);
        assert!((got.l_des - own.l_des).abs() < 1e-12 && own.l_pred != 0.0 && own.l_des != 0.0, "{}", tr.name);
    }
}
