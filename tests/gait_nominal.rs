//! The gaits against the model, state by state: at every optimizer node the shipped files carry
//! (`samples`: q of the step, right stance and left stance), the model's outputs `h(q)` (eq. h,
//! `mtc::model::outputs`) must meet the desired outputs at that time as closely as the fit does
//! (RMS over the nodes within the file's `fit_residual`), both for the file's Bezier rows and for
//! the compiled table the controller evaluates (`GaitTable`, whose left stance is the right's
//! mirror by the model's σ). A wrong mirror sign shows here as an error of twice the output
//! (the hip yaws, 0.05-0.1 rad, were negated in the left stance before σ came from the model).
use mtc::bezier;
use mtc::gait_table::GaitTable;
use mtc::model::{self, Dynamics, VecQ, Workspace, NQ};
use mtc::Stance;

/// Bound on the RMS over the nodes of `h(q) - h_d`: `RATIO` times the file's own `fit_residual`
/// (the optimizer's h minus its Bezier fit, computed in Python) plus `SLACK` (rad, m), room for
/// the compiled model (measured: 1.000 on the angles, up to 1.4 on r_c and p_st_sw_y, whose
/// residuals are about 1e-4 m, so the slack decides there); a sign
/// error is 0.05-0.2.
const RATIO: f64 = 1.2;
const SLACK: f64 = 1e-4;

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().expect("number")
}

#[test]
fn model_outputs_at_the_nodes_equal_the_desired_outputs() {
    let mut ws = Workspace::new();
    let mut d = Box::<Dynamics>::default();
    let mut checked = 0;
    for terrain in mtc::terrain::TERRAINS {
        let path = format!("{}/trajectories/{}.json", env!("CARGO_MANIFEST_DIR"), terrain.name);
        let lib: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).expect(&path)).expect(&path);
        let mut table = GaitTable::new(terrain).expect("table");
        let mut worst = [0.0f64; 9];
        for g in lib["gaits"].as_array().expect("gaits") {
            let v: Vec<f64> = g["velocity"].as_array().expect("velocity").iter().map(f).collect();
            let cmd = [v.first().copied().unwrap_or(0.0), v.get(1).copied().unwrap_or(0.0)];
            table.set_velocity(cmd).expect("velocity");
            let t_step = f(&g["step_time"]);
            for (key, st) in [("right", Stance::Right), ("left", Stance::Left)] {
                let dom = &g[key];
                assert_eq!(dom["stance"], key);
                let rows: Vec<Vec<f64>> = dom["coefficients"]
                    .as_array()
                    .expect("rows")
                    .iter()
                    .map(|r| r.as_array().expect("row").iter().map(f).collect())
                    .collect();
                let resid: Vec<f64> = dom["fit_residual"].as_array().expect("fit_residual").iter().map(f).collect();
                let s = &dom["samples"];
                let ts = s["t"].as_array().expect("t");
                let (mut sq_file, mut sq_tab) = ([0.0f64; 9], [0.0f64; 9]);
                for (k, t) in ts.iter().map(f).enumerate() {
                    let mut q = VecQ::zeros();
                    for i in 0..NQ {
                        q[i] = f(&s["q"][k][i]);
                    }
                    model::evaluate(&mut ws, &q, &VecQ::zeros(), &mut d).expect("model");
                    let h = d.outputs_of(st).h;
                    let tab = table.eval(st, t / t_step).expect("table");
                    for i in 0..9 {
                        let file = bezier::eval(&rows[i], t / t_step).y;
                        sq_file[i] += (h[i] - file).powi(2);
                        sq_tab[i] += (h[i] - tab[i].y).powi(2);
                    }
                    checked += 1;
                }
                let n = ts.len() as f64;
                for i in 0..9 {
                    let (rf, rt) = ((sq_file[i] / n).sqrt(), (sq_tab[i] / n).sqrt());
                    worst[i] = worst[i].max(rf.max(rt) / resid[i].max(1e-9));
                    let name = mtc::robot::OUTPUTS[i];
                    assert!(
                        rf.max(rt) <= RATIO * resid[i] + SLACK,
                        "{path}: gait v {cmd:?} {key} stance: {name}: RMS of h(q) - h_d over the nodes {rf:.5} (file), {rt:.5} (table), fit residual {:.5}",
                        resid[i]
                    );
                }
            }
        }
        eprintln!("{}: largest RMS(h - h_d) / fit residual per output {:?}", terrain.name, worst);
    }
    assert!(checked >= 40 * 17, "{checked} nodes");
}
