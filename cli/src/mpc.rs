//! `mtc mpc solve`: one stance-ankle MPC solve for a terrain and state, printing the torques,
//! the predicted states and the QP it solved (for independent re-solving), and the
//! `mtc bench mpc` benchmark (reference vs default on the same inputs).
use clap::{Args as ClapArgs, Subcommand, ValueEnum};
use mtc_tools::error::{Error, Result};
use mtc::impact::ImpactMap;
use mtc_tools::mpc::{standard::standard, Mpc, SolverKind, Status};
use mtc_tools::project::emit;
use serde_json::json;
use std::time::Instant;

#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Solve the MPC once and print tau, x, status, solve time and the QP.
    #[command(after_help = "Example:\n  mtc mpc solve --terrain flat --theta -0.1 --momentum 15 --time-to-impact 0.3 --solver default --json")]
    Solve(SolveArgs),
}

#[derive(Clone, Copy, ValueEnum)]
enum SolverArg {
    Reference,
    Default,
}

#[derive(Clone, Copy, ValueEnum)]
enum MapArg {
    /// eqs. thetacPlusImpact, LAplusImpact (the paper's new map).
    Linearized,
    /// eq. LAplus (arccos), linearized at the nominal pre-impact state.
    ReducedOrder,
    /// eqs. thetacPlusImpact, LAplusImpact exactly as printed (no d theta_dot term).
    LinearizedLiteral,
}

#[derive(ClapArgs)]
struct SolveArgs {
    /// Terrain (compiled in; see the error for the list).
    #[arg(long)]
    terrain: String,
    /// Current CoM angle θ_c (rad).
    #[arg(long, allow_hyphen_values = true)]
    theta: f64,
    /// Current angular momentum L about the stance contact (N m s).
    #[arg(long, allow_hyphen_values = true)]
    momentum: f64,
    /// Time to the next impact (s), >= 0.
    #[arg(long, allow_hyphen_values = true)]
    time_to_impact: f64,
    /// Solver.
    #[arg(long, value_enum, default_value = "default")]
    solver: SolverArg,
    /// Impact map inside the horizon.
    #[arg(long, value_enum, default_value = "linearized")]
    impact_map: MapArg,
    /// Lower torque bound (N m); default from codegen/mpc.yaml.
    #[arg(long, allow_hyphen_values = true)]
    u_min: Option<f64>,
    /// Upper torque bound (N m); default from codegen/mpc.yaml.
    #[arg(long, allow_hyphen_values = true)]
    u_max: Option<f64>,
    /// Print JSON (with the full QP) instead of a summary.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {
        Cmd::Solve(s) => solve(s),
    }
}

fn m2(m: &[[f64; 2]; 2]) -> serde_json::Value {
    json!([[m[0][0], m[0][1]], [m[1][0], m[1][1]]])
}

fn solve(a: SolveArgs) -> Result<()> {
    let mut mpc = Mpc::new(&a.terrain).map_err(Error::bad)?;
    let map = match a.impact_map {
        MapArg::Linearized => ImpactMap::Linearized,
        MapArg::ReducedOrder => ImpactMap::ReducedOrder,
        MapArg::LinearizedLiteral => ImpactMap::LinearizedLiteral,
    };
    let mut p = mpc.params(a.theta, a.momentum, a.time_to_impact, map, None);
    if let Some(v) = a.u_min {
        p.u_min = v;
    }
    if let Some(v) = a.u_max {
        p.u_max = v;
    }
    let kind = match a.solver {
        SolverArg::Reference => SolverKind::Reference,
        SolverArg::Default => SolverKind::Default,
    };
    let t0 = Instant::now();
    let status = mpc.solve(kind, &p);
    let us = t0.elapsed().as_secs_f64() * 1e6;
    if status == Status::BadInput {
        return Err(Error::bad(format!(
            "--theta/--momentum/--time-to-impact/--u-min/--u-max: bad input (status {}): values must be finite and time to impact >= 0",
            status.name()
        )));
    }
    let tau = mpc.tau(kind).to_vec();
    let x: Vec<[f64; 2]> = mpc.x(kind).to_vec();
    if !a.json {
        return emit(&format!(
            "terrain {} solver {} status {} solve_us {:.1}\nk_imp {} tau[0] {:.6} N m\n",
            mpc.name(),
            kind_name(kind),
            status.name(),
            us,
            mpc.qp().k_imp,
            tau[0]
        ));
    }
    let qp = mpc.qp();
    let stages: Vec<serde_json::Value> =
        (0..qp.n).map(|k| json!({"dt": qp.dt[k], "r_c": qp.r_c[k], "A": m2(&qp.a[k]), "b": qp.b[k]})).collect();
    let st = standard(qp);
    let x_imp = mpc.x_imp(kind);
    let out = json!({
        "terrain": mpc.name(),
        "solver": kind_name(kind),
        "status": status.name(),
        "solve_us": us,
        "tau": tau,
        "x": x,
        "x_imp": x_imp,
        "qp": {
            "N": qp.n,
            "x0": qp.x0,
            "stages": stages,
            "impact": {"node": qp.k_imp, "M": m2(&qp.map.m), "c": qp.map.c},
            "x_des": qp.x_des,
            "x_imp_des": qp.x_imp_des,
            "Q": [[qp.q[0], 0.0], [0.0, qp.q[1]]],
            "Q_imp": [[qp.q_imp[0], 0.0], [0.0, qp.q_imp[1]]],
            "H": qp.h,
            "u_min": qp.u_min,
            "u_max": qp.u_max,
            "m": qp.m,
            "g": qp.g,
            "standard": {
                "note": "min 1/2 z'Pz + q'z s.t. A_eq z = b_eq, lb <= z <= ub; z = [x_0..x_N, x_imp, u_0..u_{N-1}]; null bound = unbounded",
                "P": st.p, "q": st.q, "A_eq": st.a_eq, "b_eq": st.b_eq,
                "lb": st.lb.iter().map(|v| if v.is_finite() { json!(v) } else { json!(null) }).collect::<Vec<_>>(),
                "ub": st.ub.iter().map(|v| if v.is_finite() { json!(v) } else { json!(null) }).collect::<Vec<_>>(),
                "tau_index": st.tau_index,
            },
        },
    });
    let mut text = serde_json::to_string(&out).map_err(|e| Error::failed(e.to_string()))?;
    text.push('\n');
    emit(&text)
}

fn kind_name(k: SolverKind) -> &'static str {
    match k {
        SolverKind::Default => "default",
        SolverKind::Reference => "reference",
    }
}

/// `mtc bench mpc`: median and p99 of both solvers on the same random feasible inputs.
pub fn bench(terrain: &str, cases: usize, json_out: bool) -> Result<()> {
    if cases == 0 {
        return Err(Error::bad("--cases: must be at least 1"));
    }
    let mut mpc = Mpc::new(terrain).map_err(Error::bad)?;
    let inputs = mtc_tools::mpc::random_cases(mpc.consts(), cases, 7);
    let mut tr = Vec::with_capacity(cases);
    let mut td = Vec::with_capacity(cases);
    let mut tdata = Vec::with_capacity(cases);
    let mut tsolve = Vec::with_capacity(cases);
    let mut maxdiff: f64 = 0.0;
    // cases a solver did not solve to optimality (their torques are left out of max |delta tau|)
    let (mut bad_ref, mut bad_def) = (0usize, 0usize);
    let mut tau_ref = vec![0.0; mpc.consts().n];
    eprintln!("bench mpc: {terrain}, {cases} cases");
    for p in &inputs {
        let t0 = Instant::now();
        let sr = mpc.solve(SolverKind::Reference, p);
        tr.push(t0.elapsed().as_secs_f64() * 1e6);
        tau_ref.copy_from_slice(mpc.tau(SolverKind::Reference));
        let t0 = Instant::now();
        let sd = mpc.solve(SolverKind::Default, p);
        td.push(t0.elapsed().as_secs_f64() * 1e6);
        // the default's two halves, timed separately on a second run of the same case
        let t0 = Instant::now();
        let _ = mpc.eval_data(p);
        let t1 = Instant::now();
        let _ = mpc.solve_data(SolverKind::Default);
        tdata.push((t1 - t0).as_secs_f64() * 1e6);
        tsolve.push(t1.elapsed().as_secs_f64() * 1e6);
        bad_ref += usize::from(sr != Status::Optimal);
        bad_def += usize::from(sd != Status::Optimal);
        if sr == Status::Optimal && sd == Status::Optimal {
            for (a, b) in tau_ref.iter().zip(mpc.tau(SolverKind::Default)) {
                maxdiff = maxdiff.max((a - b).abs());
            }
        }
    }
    let (rm, r99) = med_p99(&mut tr);
    let (dm, d99) = med_p99(&mut td);
    let (datam, _) = med_p99(&mut tdata);
    let (solvem, _) = med_p99(&mut tsolve);
    let speedup = rm / dm;
    let mut o = if json_out {
        json!({"terrain": terrain, "cases": cases, "reference_us": {"median": rm, "p99": r99},
               "default_us": {"median": dm, "p99": d99, "data_median": datam, "solver_median": solvem}, "max_abs_dtau": maxdiff,
               "not_optimal": {"reference": bad_ref, "default": bad_def}, "speedup": speedup})
        .to_string()
            + "\n"
    } else {
        format!(
            "terrain {terrain}, {cases} random feasible cases (same inputs for both solvers; each solve includes the data evaluation)\n\
             reference (sqpmethod+qrqp): median {rm:.2} us, p99 {r99:.2} us\n\
             default (riccati active set): median {dm:.3} us, p99 {d99:.3} us (data {datam:.3} us + solver {solvem:.3} us)\n\
             max |delta tau| {maxdiff:.3e} N m; not optimal: reference {bad_ref}, default {bad_def} of {cases}\n"
        )
    };
    o += &format!("speedup: {speedup:.1}\n");
    emit(&o)
}

fn med_p99(v: &mut [f64]) -> (f64, f64) {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    (v[n / 2], v[((n as f64) * 0.99) as usize].min(v[n - 1]))
}
