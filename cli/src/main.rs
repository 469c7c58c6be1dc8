//! `mtc`: the offline command-line tool (gait import and design, code generation, benchmarks,
//! simulation, the closed loop). Every subcommand prints one clear line and exits 2 on bad input.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod bench;
mod bench_tick;
mod footplace;
mod gait;
mod gait_design;
mod gen;
mod model;
mod mpc;
mod run;
mod sim;
mod sim_run;

/// mtc: multi-terrain Cassie locomotion toolchain.
#[derive(Parser)]
#[command(name = "mtc", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Gait libraries: import FROST files, show, fit, evaluate, plot.
    Gait(gait::Args),
    /// Benchmarks (medians, ratios against the reference in the same run).
    Bench(bench::Args),
    /// Stance-ankle MPC: solve once for a terrain and state (torques, predicted states, the QP).
    Mpc(mpc::Args),
    /// Regenerate generated/ from trajectories/ (C code, tables), or --check it.
    Gen(gen::Args),
    /// Lateral foot placement from angular momentum (lut or direct method), or the table's ranges.
    Footplace(footplace::Args),
    /// MuJoCo simulator speaking Cassie's UDP protocol: serve, scenes, metrics, drop.
    Sim(sim::Args),
    /// The Cassie model: `check` against MuJoCo, `show` its coordinates and motors.
    Model(model::Args),
    /// The walking controller on a robot or simulator over Cassie's UDP protocol.
    Run(run::Args),
}

/// Command-line usage errors as one line `mtc: error: ...` with exit 2, like every other bad input
/// (clap's own layout spreads them over several lines). Help, version, and the help shown for a
/// missing subcommand keep clap's layout.
fn parse() -> std::result::Result<Cli, ExitCode> {
    use clap::error::ErrorKind;
    match Cli::try_parse() {
        Ok(c) => Ok(c),
        Err(e) if !e.use_stderr() || e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        Err(e) => {
            let text = e.to_string();
            let body: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty())
                .collect();
            let msg = body.join(" ");
            eprintln!("mtc: error: {} (see --help)", msg.strip_prefix("error: ").unwrap_or(&msg));
            Err(ExitCode::from(2))
        }
    }
}

fn main() -> ExitCode {
    let cli = match parse() {
        Ok(c) => c,
        Err(code) => return code,
    };
    let r = match cli.cmd {
        Cmd::Bench(a) => bench::run(a),
        Cmd::Gait(a) => gait::run(a),
        Cmd::Gen(a) => gen::run(a),
        Cmd::Footplace(a) => footplace::run(a),
        Cmd::Sim(a) => sim::run(a),
        Cmd::Model(a) => model::run(a),
        Cmd::Mpc(a) => mpc::run(a),
        Cmd::Run(a) => run::run(a),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("mtc: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
