//! The compiled gait tables (mtc::gait_table, from each terrain's registry) against the offline
//! evaluation of the same trajectories/ file (mtc_tools::gait::eval): both stances (the left one
//! derived by the mirror in the core, taken from the file's own left domain offline), across the
//! velocity grid and beyond its edges, outputs in mtc::robot::OUTPUTS order.
use mtc::bezier::Eval;
use mtc::gait_table::{GaitTable, NUM_OUTPUTS};
use mtc::{Fault, Stance};
use mtc_tools::gait::{eval, GaitLibrary};

fn library(name: &str) -> GaitLibrary {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("trajectories").join(format!("{name}.json"));
    mtc_tools::gait::load(&p).unwrap()
}

#[test]
fn compiled_tables_equal_the_offline_evaluation_of_the_file() {
    let mut checked = 0;
    for t in mtc::terrain::TERRAINS {
        let lib = library(t.name);
        let mut table = GaitTable::new(t).unwrap();
        let rows: Vec<usize> =
            mtc::robot::OUTPUTS.iter().map(|n| lib.gaits[0].right.outputs.iter().position(|o| o == n).unwrap()).collect();
        let speeds: Vec<f64> = match t.axes.first() {
            Some(a) => {
                vec![a.values[0] - 0.2, a.values[0], 0.5 * (a.values[0] + a.values[a.values.len() - 1]), a.values[a.values.len() - 1] + 0.3]
            }
            None => vec![0.0],
        };
        let n = lib.gaits[0].right.outputs.len();
        let mut coeffs = vec![0.0; n * (lib.gaits[0].bezier_degree + 1)];
        let mut want = vec![Eval::default(); n];
        for &vx in &speeds {
            table.set_velocity([vx, 0.0]).unwrap();
            for st in [Stance::Right, Stance::Left] {
                for i in 0..=20 {
                    let s = i as f64 / 20.0;
                    let got = table.eval(st, s).unwrap();
                    // the command [vx, 0]: vy = 0 on a 2-D grid
                    let v: Vec<f64> = (0..lib.grid.axes.len()).map(|i| if i == 0 { vx } else { 0.0 }).collect();
                    eval::eval(&lib, st, &v, s, &mut coeffs, &mut want).unwrap();
                    for (k, &r) in rows.iter().enumerate() {
                        let (a, b) = (got[k], want[r]);
                        for (x, y, what) in [(a.y, b.y, "value"), (a.d1, b.d1, "d/dt"), (a.d2, b.d2, "d2/dt2")] {
                            assert!(
                                (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
                                "{} vx {vx} {st:?} s {s} {}: {what} {x} vs {y}",
                                t.name,
                                mtc::robot::OUTPUTS[k]
                            );
                        }
                    }
                    checked += 1;
                }
            }
        }
        assert_eq!(table.clamped(), !t.axes.is_empty(), "{}: the last command lay beyond the grid", t.name);
    }
    assert!(checked >= 42, "{checked}");
}

#[test]
fn left_stance_is_the_mirror_and_bad_input_is_a_fault() {
    let t = mtc::terrain::TERRAINS.first().expect("no terrain compiled in");
    let g = GaitTable::new(t).unwrap();
    let (r, l) = (g.eval(Stance::Right, 0.3).unwrap(), g.eval(Stance::Left, 0.3).unwrap());
    let sigma = mtc::model::info().output_mirror;
    for k in 0..NUM_OUTPUTS {
        assert_eq!(l[k].y, sigma[k] * r[k].y, "{}", mtc::robot::OUTPUTS[k]);
    }
    assert_eq!(g.eval(Stance::Right, f64::NAN), Err(Fault::GaitInput));
    assert_eq!(g.eval(Stance::Right, 7.0).unwrap()[0], g.eval(Stance::Right, 1.0).unwrap()[0], "phase clamped to [0, 1]");
    assert!(g.step_time(Stance::Left) > 0.0);
}
