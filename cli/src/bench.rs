//! `mtc bench ...`: speed benchmarks. Each reports medians (and ratios against the reference
//! measured in the same run); its last line is the headline figure (`speedup: X`, `lut_ns: X`, ...).
//! Each variant delegates to the module of the part it measures.
use clap::{Args as ClapArgs, Subcommand};
use mtc_tools::error::Result;

use crate::footplace;

#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Lateral foot placement: median time of the direct and lut methods; last line `lut_ns: X`.
    #[command(after_help = "Example:\n  mtc bench footplace --terrain flat")]
    Footplace {
        /// Terrain; default: flat if compiled, else the first with a table.
        #[arg(long, value_name = "NAME")]
        terrain: Option<String>,
        /// Evaluations per timed batch.
        #[arg(long, default_value_t = 2000)]
        per_batch: usize,
        /// Timed batches per method (the median is reported).
        #[arg(long, default_value_t = 21)]
        batches: usize,
    },
    /// Simulator in lockstep over loopback UDP with a PD controller; last line `realtime_factor: X`.
    Sim(crate::sim::BenchArgs),
    /// The controller's tick replayed on the inputs of a recorded walk: p50/p99/max; last line `tick_p99_us: X`.
    Tick(crate::bench_tick::TickArgs),
    /// Stance-ankle MPC: reference (sqpmethod+qrqp) vs default solver, median/p99, speedup.
    #[command(after_help = "Example:\n  mtc bench mpc --terrain flat --cases 1000")]
    Mpc {
        /// Terrain (compiled in).
        #[arg(long, default_value = "flat")]
        terrain: String,
        /// Random feasible cases (same inputs for both solvers).
        #[arg(long, default_value_t = 1000)]
        cases: usize,
        /// JSON summary (the last line stays `speedup: X`).
        #[arg(long)]
        json: bool,
    },
}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {
        Cmd::Footplace { terrain, per_batch, batches } => footplace::bench(terrain, per_batch, batches),
        Cmd::Sim(b) => crate::sim::bench(b),
        Cmd::Tick(t) => crate::bench_tick::run(t),
        Cmd::Mpc { terrain, cases, json } => crate::mpc::bench(&terrain, cases, json),
    }
}
