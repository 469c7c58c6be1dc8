//! `mtc model check|show`: the Cassie model against MuJoCo, and its tables.
//!
//! `check` runs `python -m mtc_codegen.model.check` (the CasADi model against MuJoCo on random
//! configurations that satisfy the loop closures, plus a zero-torque drop test), which also exports
//! the configurations with MuJoCo's mapped references; then it evaluates the compiled C model
//! (`mtc::model`) on the same configurations and compares. Last line: `max_rel_error: X`
//! (`--json`: one JSON object holding `max_rel_error`).
use clap::{Args as ClapArgs, Subcommand};
use mtc_tools::error::{Error, Result};
use mtc::model::{self, Kinematics, MatQ, Stance, VecQ, Workspace};
use mtc_tools::project;
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Compare the control model (CasADi and compiled C) with MuJoCo; zero-torque drop test.
    #[command(after_help = "Example:\n  mtc model check            # 200 configurations, table, last line max_rel_error: X\n  mtc model check --json --n 500")]
    Check {
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
        /// Number of random configurations (>= 1).
        #[arg(long, default_value_t = 200)]
        n: usize,
        /// Random seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// The DoF table (index, name, limits), the actuators (gear, limits) and the total mass.
    #[command(after_help = "Example:\n  mtc model show")]
    Show,
}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {
        Cmd::Check { json, n, seed } => check(json, n, seed),
        Cmd::Show => {
            show()
        }
    }
}

fn show() -> Result<()> {
    use std::fmt::Write;
    let i = model::info();
    let mut o = String::new();
    // writing into a String cannot fail
    let _ = writeln!(o, "Cassie control model: {} coordinates, {} motors, total mass {:.3} kg", model::NQ, model::NU, i.total_mass);
    let _ = writeln!(o, "springs: knee (shin) {} N m/rad, heel {} N m/rad (SDF)", i.knee_spring_stiffness, i.heel_spring_stiffness);
    let _ = writeln!(o, "\n{:>3}  {:<16} {:>10} {:>10}", "idx", "coordinate", "lower", "upper");
    let unit = |k: usize| if k < 3 { "m" } else { "rad" };
    for k in 0..model::NQ {
        let f = |x: f64| if x.is_finite() { format!("{x:.4}") } else { "-".to_string() };
        let _ = writeln!(o, "{:>3}  {:<16} {:>10} {:>10}  {}", k, i.coord_names[k], f(i.q_lower[k]), f(i.q_upper[k]), unit(k));
    }
    let _ = writeln!(o, "\n{:>3}  {:<16} {:>5} {:>5} {:>12} {:>12}", "u", "motor", "coord", "gear", "limit N m", "rotor kg m2");
    for k in 0..model::NU {
        let _ = writeln!(
            o,
            "{:>3}  {:<16} {:>5} {:>5} {:>12} {:>12.3e}",
            k, i.motor_names[k], i.motor_coord[k], i.gear_ratio[k], i.torque_limit[k], i.rotor_inertia[k]
        );
    }
    let _ = writeln!(o, "\ntorques are joint-side (UDP protocol order = u order); MuJoCo: generated/model/cassie.xml (gear=1, ctrlrange joint-side)");
    project::emit(&o)
}

#[derive(Deserialize)]
struct Export {
    mass_kg: f64,
    configurations: Vec<Config>,
}

#[derive(Deserialize)]
struct Config {
    q: Vec<f64>,
    qd: Vec<f64>,
    com: Vec<f64>,
    feet: Vec<f64>,
    #[serde(rename = "D")]
    d: Vec<f64>,
    #[serde(rename = "G")]
    g: Vec<f64>,
    #[serde(rename = "CqdG")]
    cqd_g: Vec<f64>,
    contact_left: Vec<f64>,
    contact_right: Vec<f64>,
    outputs_left: Vec<f64>,
    outputs_right: Vec<f64>,
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    let den: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt().max(1e-12);
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    num / den
}

/// Max relative errors of the compiled model against the exported MuJoCo references.
fn compiled_errors(ex: &Export) -> std::result::Result<BTreeMap<&'static str, f64>, String> {
    let mut ws = Workspace::new();
    let mut e: BTreeMap<&'static str, f64> = BTreeMap::new();
    let mut up = |k: &'static str, v: f64| {
        let x = e.entry(k).or_insert(0.0);
        *x = x.max(v);
    };
    up("mass", rel(&[model::info().total_mass], &[ex.mass_kg]));
    let bad = |w: &str, err: model::ModelError| format!("compiled model, {w}: {err}");
    for c in &ex.configurations {
        if c.q.len() != model::NQ || c.qd.len() != model::NQ {
            return Err("export: q or qd is not of length 20".into());
        }
        let q = VecQ::from_column_slice(&c.q);
        let qd = VecQ::from_column_slice(&c.qd);
        let mut d = MatQ::zeros();
        model::mass_matrix(&mut ws, &q, &mut d).map_err(|x| bad("D", x))?;
        up("mass_matrix", rel(d.as_slice(), &c.d));
        let mut g = VecQ::zeros();
        model::gravity(&mut ws, &q, &mut g).map_err(|x| bad("G", x))?;
        up("gravity", rel(g.as_slice(), &c.g));
        let mut cq = VecQ::zeros();
        model::coriolis(&mut ws, &q, &qd, &mut cq).map_err(|x| bad("Cqd", x))?;
        up("coriolis_gravity", rel((cq + g).as_slice(), &c.cqd_g));
        let p = model::com(&mut ws, &q).map_err(|x| bad("com", x))?;
        up("com", rel(p.as_slice(), &c.com));
        let f = model::feet(&mut ws, &q).map_err(|x| bad("feet", x))?;
        let fv: Vec<f64> = [f.toe_left, f.heel_left, f.toe_right, f.heel_right].iter().flat_map(|v| v.iter().copied()).collect();
        up("feet", rel(&fv, &c.feet));
        let z = VecQ::zeros();
        for (st, cref, oref) in [(Stance::Left, &c.contact_left, &c.outputs_left), (Stance::Right, &c.contact_right, &c.outputs_right)] {
            let mut k5 = Kinematics::<5>::default();
            model::contact(&mut ws, st, &q, &z, &mut k5).map_err(|x| bad("contact", x))?;
            up("contact_jacobian", rel(k5.j.as_slice(), cref));
            let mut k9 = Kinematics::<9>::default();
            model::outputs(&mut ws, st, &q, &z, &mut k9).map_err(|x| bad("outputs", x))?;
            up("outputs", rel(k9.h.as_slice(), oref));
        }
    }
    Ok(e)
}

fn check(json: bool, n: usize, seed: u64) -> Result<()> {
    if n == 0 {
        return Err(Error::bad("mtc model check: --n: must be >= 1"));
    }
    let root = project::root();
    let _ = std::fs::create_dir_all(root.join("target"));
    let tmp = root.join("target").join(format!("mtc-model-check-{}.json", std::process::id()));
    let mut cmd = project::python_module("mtc_codegen.model.check");
    cmd.arg("--n").arg(n.to_string()).arg("--seed").arg(seed.to_string()).arg("--export").arg(&tmp);
    if json {
        cmd.arg("--json");
    }
    // progress passed through; the tool's `mtc model check: error: ...` becomes our one error line
    let (status, stdout, error_line) = project::run_tool(&mut cmd, "mtc model check: error: ", true)
        .map_err(|e| Error::failed(format!("cannot run {}: {e} (run scripts/setup)", project::python().display())))?;
    let py_ok = status.success();
    if status.code() == Some(2) {
        let _ = std::fs::remove_file(&tmp);
        let msg = error_line.unwrap_or_else(|| "bad model input (see the lines above)".into());
        return Err(Error::bad(format!("mtc model check: {msg}")));
    }
    let text = String::from_utf8_lossy(&stdout).to_string();
    let exported = std::fs::read_to_string(&tmp);
    let _ = std::fs::remove_file(&tmp);
    let exported = exported.map_err(|e| Error::failed(format!("mtc model check: the Python check wrote no export ({e}); its output:\n{text}")))?;
    let ex: Export = serde_json::from_str(&exported).map_err(|e| Error::failed(format!("mtc model check: export: {e}")))?;
    let ce = compiled_errors(&ex).map_err(Error::failed)?;
    let py_max = text
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("max_rel_error: ").and_then(|x| x.trim().parse::<f64>().ok()));
    let py_json: Option<serde_json::Value> = if json { serde_json::from_str(text.trim()).ok() } else { None };
    let py_max = py_max.or_else(|| py_json.as_ref().and_then(|v| v["max_rel_error"].as_f64())).unwrap_or(f64::INFINITY);
    let c_max = ce.values().copied().fold(0.0, f64::max);
    let mx = py_max.max(c_max);
    if json {
        let v = serde_json::json!({
            "casadi_vs_mujoco": py_json,
            "compiled_c_vs_mujoco": { "rel_error": ce, "max_rel_error": c_max },
            "max_rel_error": mx,
        });
        project::emit(&(serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"))?;
    } else {
        use std::fmt::Write;
        let mut o = String::from("== CasADi model vs MuJoCo (python -m mtc_codegen.model.check)\n");
        for l in text.lines().filter(|l| !l.starts_with("max_rel_error")) {
            let _ = writeln!(o, "{l}");
        }
        let _ = writeln!(o, "== compiled C model (mtc::model) vs MuJoCo, same {} configurations", ex.configurations.len());
        for (k, v) in &ce {
            let _ = writeln!(o, "{k:<17} max rel error {v:.3e}");
        }
        let _ = writeln!(o, "max_rel_error: {mx:.3e}");
        project::emit(&o)?;
    }
    if !py_ok {
        return Err(Error::failed("mtc model check: the MuJoCo side failed (drop test or loop closure, see above)"));
    }
    if mx.is_nan() || mx > 1e-6 {
        return Err(Error::failed(format!("mtc model check: max_rel_error {mx:.3e} above the 1e-6 target")));
    }
    Ok(())
}
